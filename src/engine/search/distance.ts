// Squared L2 distance kernels shared by every backend.
//
// All backends compute a full-feature distance with the SAME arithmetic (same accumulators, same order),
// so exact backends agree with `brute` bit for bit, distance ties included. The loop is unrolled by 9
// (three xyz samples) into three accumulators: on V8 this is ~20% faster than a plain loop because the
// additions no longer form one long dependency chain. Sums are float64 over float32 inputs.
//
// Keep each kernel's argument types fixed (q is always a Float32Array here, a Float64Array in smallWithin):
// V8 specialises element loads on the array types it has seen, and one call with another kind of array
// (kd-tree-javascript passes plain objects to its metric) makes the loads generic, slower and allocating,
// for every backend in the process. Library metrics use their own copy (kdtree-js.ts).
//
// The kernels read their bound from and write their result to a heap's `reg` (see heap.ts: a double passed
// to or returned from a call V8 did not inline is a heap allocation; a Float64Array slot is not).
import { R_IN } from './heap.ts';

/** reg[R_IN] = ||q − x[xo … xo+dims)||², q read from index 0. */
export function sqDist(q: Float32Array, x: Float32Array, xo: number, dims: number, reg: Float64Array): void {
  let s0 = 0, s1 = 0, s2 = 0, i = 0;
  for (; i + 9 <= dims; i += 9) {
    const p = xo + i;
    let a = q[i] - x[p], b = q[i + 1] - x[p + 1], c = q[i + 2] - x[p + 2];
    s0 += a * a; s1 += b * b; s2 += c * c;
    a = q[i + 3] - x[p + 3]; b = q[i + 4] - x[p + 4]; c = q[i + 5] - x[p + 5];
    s0 += a * a; s1 += b * b; s2 += c * c;
    a = q[i + 6] - x[p + 6]; b = q[i + 7] - x[p + 7]; c = q[i + 8] - x[p + 8];
    s0 += a * a; s1 += b * b; s2 += c * c;
  }
  for (; i < dims; i++) { const a = q[i] - x[xo + i]; s0 += a * a; }
  reg[R_IN] = (s0 + s1) + s2;
}

/**
 * sqDist with early abandon against reg[boundSlot]: true (and reg[R_IN] = exactly what sqDist computes) when
 * the distance is within the bound, false as soon as a partial sum exceeds it. Partial sums of non-negative
 * terms never exceed the final sum in floating point (rounding is monotone), so abandoning is exact.
 */
export function sqDistWithin(q: Float32Array, x: Float32Array, xo: number, dims: number, reg: Float64Array, boundSlot: number): boolean {
  const bound = reg[boundSlot];
  let s0 = 0, s1 = 0, s2 = 0, i = 0;
  for (; i + 9 <= dims; i += 9) {
    const p = xo + i;
    let a = q[i] - x[p], b = q[i + 1] - x[p + 1], c = q[i + 2] - x[p + 2];
    s0 += a * a; s1 += b * b; s2 += c * c;
    a = q[i + 3] - x[p + 3]; b = q[i + 4] - x[p + 4]; c = q[i + 5] - x[p + 5];
    s0 += a * a; s1 += b * b; s2 += c * c;
    a = q[i + 6] - x[p + 6]; b = q[i + 7] - x[p + 7]; c = q[i + 8] - x[p + 8];
    s0 += a * a; s1 += b * b; s2 += c * c;
    if ((s0 + s1) + s2 > bound) return false;
  }
  for (; i < dims; i++) { const a = q[i] - x[xo + i]; s0 += a * a; }
  const s = (s0 + s1) + s2;
  reg[R_IN] = s;
  return s <= bound;
}

/**
 * Squared distance in a low-dimensional space (PCA coordinates, a dozen dims) with early abandon against
 * reg[boundSlot]; like sqDistWithin. A plain loop: at this length unrolling does not pay.
 */
export function smallWithin(q: Float64Array, x: Float32Array, xo: number, dims: number, reg: Float64Array, boundSlot: number): boolean {
  const bound = reg[boundSlot];
  let s = 0;
  for (let i = 0; i < dims; i++) {
    const a = q[i] - x[xo + i];
    s += a * a;
    if (s > bound) return false;
  }
  reg[R_IN] = s;
  return true;
}
