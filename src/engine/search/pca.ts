// The PCA broad phase shared by the PCA backends: an orthonormal basis, every row's coordinates in it,
// and the same projection for a query without allocating.
//
// Why the coordinates are recomputed here instead of taken from HandFeatures.projected: the stored features are
// int16-quantised at rest while the ingest projected the unquantised ones, and float32 components are only
// orthonormal to ~1e-7. The exact flat-kdtree relies on ||P(x − y)|| ≤ ||x − y|| holding for the very floats
// it searches, so the basis is re-orthonormalised in float64 and the rows are projected from the features the
// index actually holds (n × P × 81 multiply-adds at build time: a few ms).
//
// Optional residual coordinates: the part of a centred row outside the basis, r = c − Σ (c·u_p) u_p, is split
// into `residualBlocks` contiguous blocks of dims and each block's norm is appended as one more coordinate.
// By the reverse triangle inequality |‖r_x[b]‖ − ‖r_y[b]‖| ≤ ‖(r_x − r_y)[b]‖, and the basis part and the
// residual part are orthogonal, so the distance over (PCA coords, residual norms) is still a lower bound of the
// full distance — a tighter one, since it also sees how much energy a row has outside the basis.
import type { HandFeatures } from '../dbtypes.ts';

export interface Projection {
  /** Basis dims used. */
  pcaDims: number;
  /** Residual-norm coordinates appended after the basis coordinates. */
  residualBlocks: number;
  /** pcaDims + residualBlocks. */
  coords: number;
  dims: number;
  mean: Float64Array;
  /** pcaDims × dims, orthonormal to float64 precision. */
  basis: Float64Array;
  /** n × coords, rows in the order of the features. */
  points: Float32Array;
  /** Largest coordinate-vector norm over the rows: scales the float32 rounding margin of the lower bound. */
  maxNorm: number;
}

/** Build the projection from the database's PCA (first pcaDims components), or a fresh PCA when more are asked for. */
export function buildProjection(features: HandFeatures, pcaDims: number, residualBlocks: number): Projection {
  const dims = features.dims;
  let mean: Float64Array, basis: Float64Array;
  if (pcaDims <= features.pcaDims) {
    mean = Float64Array.from(features.pcaMean);
    basis = Float64Array.from(features.pcaComponents.subarray(0, pcaDims * dims));
  } else {
    const pca = principalComponents(features.features, features.n, dims, pcaDims);
    mean = pca.mean; basis = pca.components;
  }
  orthonormalise(basis, pcaDims, dims);
  orthonormalise(basis, pcaDims, dims); // twice: Gram-Schmidt's second pass removes what the first left
  const coords = pcaDims + residualBlocks;
  const proj: Projection = { pcaDims, residualBlocks, coords, dims, mean, basis, points: new Float32Array(features.n * coords), maxNorm: 0 };
  const scratch = new Float64Array(dims);
  const out = new Float64Array(coords);
  for (let r = 0; r < features.n; r++) {
    projectInto(proj, features.features, r * dims, scratch, out);
    let norm = 0;
    for (let j = 0; j < coords; j++) { proj.points[r * coords + j] = out[j]; norm += out[j] * out[j]; }
    if (norm > proj.maxNorm) proj.maxNorm = norm;
  }
  proj.maxNorm = Math.sqrt(proj.maxNorm);
  return proj;
}

/** Coordinates of x[xo … xo+dims) into out[0 … coords); scratch has `dims` floats. Allocates nothing. */
export function projectInto(p: Projection, x: ArrayLike<number>, xo: number, scratch: Float64Array, out: Float64Array): void {
  const dims = p.dims, P = p.pcaDims, basis = p.basis, mean = p.mean;
  for (let d = 0; d < dims; d++) scratch[d] = x[xo + d] - mean[d];
  for (let j = 0; j < P; j++) {
    let s = 0;
    const o = j * dims;
    for (let d = 0; d < dims; d++) s += scratch[d] * basis[o + d];
    out[j] = s;
  }
  const G = p.residualBlocks;
  if (G === 0) return;
  for (let j = 0; j < P; j++) {
    const c = out[j], o = j * dims;
    for (let d = 0; d < dims; d++) scratch[d] -= c * basis[o + d];
  }
  for (let g = 0; g < G; g++) {
    const lo = Math.floor((g * dims) / G), hi = Math.floor(((g + 1) * dims) / G);
    let s = 0;
    for (let d = lo; d < hi; d++) s += scratch[d] * scratch[d];
    out[P + g] = Math.sqrt(s);
  }
}

/**
 * Margin (in distance units) that covers float32 rounding of the stored coordinates: a stored coordinate is
 * within 2^-24 relative of the float64 value, so the computed lower bound can exceed the true one by at most
 * about 2^-24 × maxNorm. A generous factor keeps the bound safe; prune only if lb > kth + margin.
 */
export function roundingMargin(p: Projection): number {
  return 1e-6 * (p.maxNorm + 1);
}

/** Modified Gram-Schmidt over the rows of a rows × dims matrix, in place. */
export function orthonormalise(m: Float64Array, rows: number, dims: number): void {
  for (let i = 0; i < rows; i++) {
    const oi = i * dims;
    for (let j = 0; j < i; j++) {
      const oj = j * dims;
      let dot = 0;
      for (let d = 0; d < dims; d++) dot += m[oi + d] * m[oj + d];
      for (let d = 0; d < dims; d++) m[oi + d] -= dot * m[oj + d];
    }
    let norm = 0;
    for (let d = 0; d < dims; d++) norm += m[oi + d] * m[oi + d];
    norm = Math.sqrt(norm);
    if (norm < 1e-12) throw new Error(`PCA component ${i} is degenerate`);
    for (let d = 0; d < dims; d++) m[oi + d] /= norm;
  }
}

/**
 * PCA of n × dims rows: mean and the top `count` eigenvectors of the covariance (cyclic Jacobi on the
 * dims × dims covariance, exact to float64 for the 81 × 81 case in a few ms). Sign fixed so each component's
 * largest-magnitude entry is positive, which makes the result deterministic.
 */
export function principalComponents(x: Float32Array, n: number, dims: number, count: number): { mean: Float64Array; components: Float64Array; variances: Float64Array } {
  const mean = new Float64Array(dims);
  for (let r = 0; r < n; r++) for (let d = 0; d < dims; d++) mean[d] += x[r * dims + d];
  for (let d = 0; d < dims; d++) mean[d] /= Math.max(1, n);
  const cov = new Float64Array(dims * dims);
  const c = new Float64Array(dims);
  for (let r = 0; r < n; r++) {
    for (let d = 0; d < dims; d++) c[d] = x[r * dims + d] - mean[d];
    for (let i = 0; i < dims; i++) {
      const ci = c[i], o = i * dims;
      for (let j = i; j < dims; j++) cov[o + j] += ci * c[j];
    }
  }
  for (let i = 0; i < dims; i++) for (let j = i; j < dims; j++) { cov[i * dims + j] /= Math.max(1, n - 1); cov[j * dims + i] = cov[i * dims + j]; }
  const { values, vectors } = jacobiEigen(cov, dims);
  const order = Array.from(values.keys()).sort((a, b) => values[b] - values[a] || a - b);
  const components = new Float64Array(count * dims);
  const variances = new Float64Array(count);
  for (let k = 0; k < count; k++) {
    const e = order[k];
    variances[k] = values[e];
    let big = 0;
    for (let d = 0; d < dims; d++) if (Math.abs(vectors[d * dims + e]) > Math.abs(big)) big = vectors[d * dims + e];
    const sign = big < 0 ? -1 : 1;
    for (let d = 0; d < dims; d++) components[k * dims + d] = sign * vectors[d * dims + e];
  }
  return { mean, components, variances };
}

/** Eigen-decomposition of a symmetric matrix (cyclic Jacobi). Columns of `vectors` are the eigenvectors. */
export function jacobiEigen(sym: Float64Array, n: number): { values: Float64Array; vectors: Float64Array } {
  const a = Float64Array.from(sym);
  const v = new Float64Array(n * n);
  for (let i = 0; i < n; i++) v[i * n + i] = 1;
  for (let sweep = 0; sweep < 100; sweep++) {
    let off = 0, total = 0;
    for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) { const q = a[i * n + j] * a[i * n + j]; total += q; if (i !== j) off += q; }
    if (off <= 1e-24 * total) break;
    for (let p = 0; p < n - 1; p++) {
      for (let q = p + 1; q < n; q++) {
        const apq = a[p * n + q];
        if (Math.abs(apq) < 1e-300) continue;
        const theta = (a[q * n + q] - a[p * n + p]) / (2 * apq);
        const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const cs = 1 / Math.sqrt(t * t + 1), sn = t * cs;
        for (let k = 0; k < n; k++) {
          const akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = cs * akp - sn * akq;
          a[k * n + q] = sn * akp + cs * akq;
        }
        for (let k = 0; k < n; k++) {
          const apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = cs * apk - sn * aqk;
          a[q * n + k] = sn * apk + cs * aqk;
        }
        for (let k = 0; k < n; k++) {
          const vkp = v[k * n + p], vkq = v[k * n + q];
          v[k * n + p] = cs * vkp - sn * vkq;
          v[k * n + q] = sn * vkp + cs * vkq;
        }
      }
    }
  }
  const values = new Float64Array(n);
  for (let i = 0; i < n; i++) values[i] = a[i * n + i];
  return { values, vectors: v };
}
