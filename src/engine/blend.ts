// Inverse-distance blending of the matched, aligned poses (paper 3.1.4). Each arm follows only its own
// hand's matches; every other joint (torso, head, legs) follows both hands, half from each hand's
// normalised weights, so a hand with many close matches cannot drown the other out.
import { JOINT_COUNT, LEFT_ARM, RIGHT_ARM } from './skeleton.ts';

/** Which hand's matches drive each joint: 0 = left only, 1 = right only, 2 = both. */
export const JOINT_DRIVER: Uint8Array = (() => {
  const d = new Uint8Array(JOINT_COUNT).fill(2);
  for (const j of LEFT_ARM) d[j] = 0;
  for (const j of RIGHT_ARM) d[j] = 1;
  return d;
})();

/** Guards 1/d when a match is exact (a query that is itself in the database). */
export const DISTANCE_EPSILON = 1e-3;

/**
 * Normalised inverse-distance weights: w_i = (1 / (d_i + ε)) / Σ_j 1 / (d_j + ε). Writes n weights into out
 * and returns their sum (1, or 0 when n = 0).
 */
export function inverseDistanceWeights(dist: ArrayLike<number>, n: number, out: Float64Array): number {
  let sum = 0;
  for (let i = 0; i < n; i++) { out[i] = 1 / (dist[i] + DISTANCE_EPSILON); sum += out[i]; }
  if (sum <= 0) return 0;
  for (let i = 0; i < n; i++) out[i] /= sum;
  return n > 0 ? 1 : 0;
}

/**
 * Blends aligned candidate poses (63 floats each, head-relative) into `out`.
 * leftPoses holds nl poses and leftW their normalised weights; likewise for the right hand.
 * When one hand has no matches, the shared joints come from the other hand alone and that hand's arm
 * is left as whatever `out` already held (the caller fills it from its fallback).
 */
export function blendPoses(
  leftPoses: Float32Array, leftW: Float64Array, nl: number,
  rightPoses: Float32Array, rightW: Float64Array, nr: number,
  out: Float32Array,
): void {
  const shareL = nl > 0 ? (nr > 0 ? 0.5 : 1) : 0;
  const shareR = nr > 0 ? (nl > 0 ? 0.5 : 1) : 0;
  for (let j = 0; j < JOINT_COUNT; j++) {
    const driver = JOINT_DRIVER[j];
    const wl = driver === 1 ? 0 : driver === 0 ? (nl > 0 ? 1 : 0) : shareL;
    const wr = driver === 0 ? 0 : driver === 1 ? (nr > 0 ? 1 : 0) : shareR;
    if (wl === 0 && wr === 0) continue;
    let x = 0, y = 0, z = 0;
    for (let m = 0; m < nl && wl > 0; m++) {
      const w = leftW[m] * wl, o = m * 63 + 3 * j;
      x += w * leftPoses[o]; y += w * leftPoses[o + 1]; z += w * leftPoses[o + 2];
    }
    for (let m = 0; m < nr && wr > 0; m++) {
      const w = rightW[m] * wr, o = m * 63 + 3 * j;
      x += w * rightPoses[o]; y += w * rightPoses[o + 1]; z += w * rightPoses[o + 2];
    }
    out[3 * j] = x; out[3 * j + 1] = y; out[3 * j + 2] = z;
  }
}
