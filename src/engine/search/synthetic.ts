// Synthetic hand features for tests and benchmarks while no real database is at hand. Realistic in the way that
// matters for search: smooth hand paths (a few sinusoids per axis, 0.2–3 Hz) give a low intrinsic dimension,
// and ~0.5 mm of per-frame capture jitter makes the acceleration group mostly high-frequency noise, as in mocap.
// Windows, gradients, speed augmentation and normalisation follow docs/motiondb-format.md; the PCA is fitted
// here (pca.ts) like the ingest does.
import type { HandFeatures } from '../dbtypes.ts';
import { principalComponents } from './pca.ts';

export interface SyntheticOptions {
  seed?: number;
  clips?: number;
  /** Seconds per clip. */
  seconds?: number;
  /** Frames between window ends. */
  stride?: number;
  /** Speed factors (1 = as captured). */
  augmentation?: number[];
  pcaDims?: number;
  /** Capture jitter, metres (standard deviation per frame and axis). */
  jitter?: number;
}

export interface SyntheticDatabase {
  features: HandFeatures;
  /** Clip of every row (augmented copies keep their clip). */
  rowClip: Int32Array;
  /** Speed factor of every row. */
  rowAug: Float32Array;
  clips: number;
}

const FS = 90, WIN = 9, DIMS = 81;

/** mulberry32: small, fast, deterministic. */
export function makeRng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function gaussian(rng: () => number): number {
  return Math.sqrt(-2 * Math.log(1 - rng())) * Math.cos(2 * Math.PI * rng());
}

export function syntheticDatabase(opts: SyntheticOptions = {}): SyntheticDatabase {
  const rng = makeRng(opts.seed ?? 1);
  const clips = opts.clips ?? 12, seconds = opts.seconds ?? 20, stride = opts.stride ?? 4;
  const aug = opts.augmentation ?? [0.5, 1, 1.5], pcaDims = opts.pcaDims ?? 12, jitter = opts.jitter ?? 0.0005;
  const rows: number[][] = [];
  const rowClip: number[] = [], rowAug: number[] = [];
  const pos = new Float64Array(WIN * 3), vel = new Float64Array(WIN * 3), acc = new Float64Array(WIN * 3);
  for (let c = 0; c < clips; c++) {
    // A clip: per axis a centre and 4 sinusoids; a motion style shared by the clip, different across clips.
    const frames = Math.round(seconds * FS);
    const centre = [0.3 * gaussian(rng), -0.3 + 0.2 * gaussian(rng), -0.3 + 0.1 * gaussian(rng)];
    const waves: number[][] = [];
    for (let axis = 0; axis < 3; axis++) {
      for (let j = 0; j < 4; j++) {
        const f = 0.2 + 2.8 * rng() ** 2;
        waves.push([axis, (0.04 + 0.2 * rng()) / (1 + f), f, 2 * Math.PI * rng()]);
      }
    }
    const noise = new Float64Array((frames + 2) * 3);
    for (let i = 0; i < noise.length; i++) noise[i] = jitter * gaussian(rng);
    const at = (t: number, axis: number): number => {
      let v = centre[axis];
      for (const [ax, a, f, ph] of waves) if (ax === axis) v += a * Math.sin(2 * Math.PI * f * t + ph);
      const fr = Math.min(frames, Math.max(0, t * FS)), i0 = Math.floor(fr), u = fr - i0;
      return v + (1 - u) * noise[i0 * 3 + axis] + u * noise[(i0 + 1) * 3 + axis];
    };
    for (let end = Math.ceil(1.5 * (WIN - 1)); end < frames; end += stride) {
      const tEnd = end / FS;
      for (const a of aug) {
        for (let i = 0; i < WIN; i++) for (let axis = 0; axis < 3; axis++) pos[i * 3 + axis] = at(tEnd - ((WIN - 1 - i) * a) / FS, axis);
        gradient(pos, vel);
        gradient(vel, acc);
        const row = new Array<number>(DIMS);
        for (let i = 0; i < 27; i++) { row[i] = pos[i]; row[27 + i] = vel[i]; row[54 + i] = acc[i]; }
        rows.push(row); rowClip.push(c); rowAug.push(a);
      }
    }
  }
  return { features: normalise(rows, pcaDims), rowClip: Int32Array.from(rowClip), rowAug: Float32Array.from(rowAug), clips };
}

/** numpy.gradient over the 9 samples of each axis, times fs. */
function gradient(src: Float64Array, dst: Float64Array): void {
  for (let axis = 0; axis < 3; axis++) {
    const g = (i: number) => src[i * 3 + axis];
    dst[axis] = (g(1) - g(0)) * FS;
    for (let i = 1; i < WIN - 1; i++) dst[i * 3 + axis] = ((g(i + 1) - g(i - 1)) * FS) / 2;
    dst[(WIN - 1) * 3 + axis] = (g(WIN - 1) - g(WIN - 2)) * FS;
  }
}

/** Per-dim mean offset, per-group mean-std scale (group weights 1), then a PCA of the normalised rows. */
function normalise(rows: number[][], pcaDims: number): HandFeatures {
  const n = rows.length;
  const offset = new Float32Array(DIMS), scale = new Float32Array(DIMS);
  const mean = new Float64Array(DIMS), sd = new Float64Array(DIMS);
  for (const r of rows) for (let d = 0; d < DIMS; d++) mean[d] += r[d] / n;
  for (const r of rows) for (let d = 0; d < DIMS; d++) sd[d] += (r[d] - mean[d]) ** 2 / n;
  for (let g = 0; g < 3; g++) {
    let s = 0;
    for (let d = g * 27; d < (g + 1) * 27; d++) s += Math.sqrt(sd[d]) / 27;
    for (let d = g * 27; d < (g + 1) * 27; d++) { offset[d] = mean[d]; scale[d] = s; }
  }
  const features = new Float32Array(n * DIMS);
  for (let i = 0; i < n; i++) for (let d = 0; d < DIMS; d++) features[i * DIMS + d] = (rows[i][d] - offset[d]) / scale[d];
  const pca = principalComponents(features, n, DIMS, pcaDims);
  const projected = new Float32Array(n * pcaDims);
  for (let i = 0; i < n; i++) {
    for (let j = 0; j < pcaDims; j++) {
      let s = 0;
      for (let d = 0; d < DIMS; d++) s += (features[i * DIMS + d] - pca.mean[d]) * pca.components[j * DIMS + d];
      projected[i * pcaDims + j] = s;
    }
  }
  return {
    n, dims: DIMS, features, offset, scale, pcaDims,
    pcaMean: Float32Array.from(pca.mean), pcaComponents: Float32Array.from(pca.components), projected,
  };
}

/** Fraction of the total variance the first `count` principal components explain. */
export function explainedVariance(features: HandFeatures, count: number): number {
  const pca = principalComponents(features.features, features.n, features.dims, features.dims);
  let top = 0, all = 0;
  for (let i = 0; i < pca.variances.length; i++) { all += pca.variances[i]; if (i < count) top += pca.variances[i]; }
  return top / all;
}
