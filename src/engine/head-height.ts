// A feature group the engine derives at load: the head's height above the floor at the window's last
// frame, as a fraction of the subject's standing height, times a weight. The hands alone cannot tell a
// crouched dribble from a standing one — the head-relative hand paths look alike — and then the legs come
// out straight (the evaluation found its worst trial, 06_13, was exactly that). A headset knows its
// height over the floor, so the search can use it as well.
//
// It is appended to each hand's features as one more dimension (and one more orthonormal PCA component),
// so every search backend stays exact and needs nothing new. The values come from the database's HEAD
// section and subject heights; the .cmdb format carries no extra section for it.
import type { HandFeatures, MotionDatabase } from './dbtypes.ts';
import { windowPoseRow } from './dbtypes.ts';

/** Per window: head height / subject height (the window's last frame). */
export function windowHeadHeights(db: MotionDatabase): Float32Array {
  const out = new Float32Array(db.windows);
  for (let w = 0; w < db.windows; w++) {
    const h = db.meta.subjects[db.windowSubject[w]]?.height;
    out[w] = db.head[windowPoseRow(db, w) * 7 + 1] / (h > 0 ? h : 1.7);
  }
  return out;
}

/**
 * A copy of `hand` with one more dimension, weight × relative head height, appended to every feature row,
 * to the PCA basis (as the unit vector of the new axis, so it stays orthonormal and the PCA distance
 * stays a lower bound of the full one) and to the projection. The normalisation keeps its original
 * length: the caller writes the query's last element itself.
 */
export function withHeadHeight(hand: HandFeatures, heights: Float32Array, weight: number): HandFeatures {
  const { n, dims, pcaDims: p } = hand;
  const D = dims + 1, P = p + 1;
  const features = new Float32Array(n * D), projected = new Float32Array(n * P);
  for (let r = 0; r < n; r++) {
    const v = weight * heights[r];
    features.set(hand.features.subarray(r * dims, (r + 1) * dims), r * D);
    features[r * D + dims] = v;
    projected.set(hand.projected.subarray(r * p, (r + 1) * p), r * P);
    projected[r * P + p] = v;
  }
  const pcaMean = new Float32Array(D);
  pcaMean.set(hand.pcaMean);
  const pcaComponents = new Float32Array(P * D);
  for (let k = 0; k < p; k++) pcaComponents.set(hand.pcaComponents.subarray(k * dims, (k + 1) * dims), k * D);
  pcaComponents[p * D + dims] = 1;
  return { ...hand, dims: D, features, pcaDims: P, pcaMean, pcaComponents, projected };
}
