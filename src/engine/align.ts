// Yaw alignment of a matched window to the live input (paper 3.1.4, a variant of Kovar & Gleicher's
// closed form). The hands of the two windows are treated as a temporal point cloud in the head frame and
// the rotation about the vertical axis that best maps the database window onto the input is found in
// closed form, with weights c_i rising over the window so the most recent samples count most.

/** Sample weights c_i: (i + 1) / n, rising in steps of 1/n to 1 at the newest sample. */
export function alignmentWeights(n: number, out = new Float64Array(n)): Float64Array {
  for (let i = 0; i < n; i++) out[i] = (i + 1) / n;
  return out;
}

// Results and real-valued parameters pass through Float64Arrays rather than as numbers: V8 boxes a double
// that crosses a call it did not inline, and these run for every match of every frame.

/**
 * The yaw θ (radians, right-handed about +Y) that rotates the source points s onto the query points q
 * in the least-squares sense, weighted by c. Points are xyz triples; only x and z enter.
 * `centred` subtracts the weighted centroids as Kovar's rigid-transform formula does (the paper's
 * equation); without it the rotation is about the head itself, which is where the poses turn.
 * q and s hold `count` points each, at float offsets qOff / sOff with stride 3; c has `count` weights
 * (it may be shorter and is then repeated: two hands of n samples share one weight ramp).
 * θ is written to out[at].
 */
export function kovarYaw(
  q: ArrayLike<number>, qOff: number, s: ArrayLike<number>, sOff: number,
  count: number, c: ArrayLike<number>, centred: boolean, out: Float64Array, at: number,
): void {
  let sw = 0, sxq = 0, szq = 0, sxs = 0, szs = 0, cross = 0, dot = 0;
  const cn = c.length;
  for (let i = 0; i < count; i++) {
    const w = c[i % cn];
    const xq = q[qOff + 3 * i], zq = q[qOff + 3 * i + 2];
    const xs = s[sOff + 3 * i], zs = s[sOff + 3 * i + 2];
    sw += w; sxq += w * xq; szq += w * zq; sxs += w * xs; szs += w * zs;
    // With R_y(θ) s = (xs cosθ + zs sinθ, −xs sinθ + zs cosθ), the weighted fit maximises
    // cosθ Σ(xq xs + zq zs) + sinθ Σ(xq zs − zq xs).
    cross += w * (xq * zs - zq * xs);
    dot += w * (xq * xs + zq * zs);
  }
  if (centred && sw > 0) {
    cross -= (sxq * szs - szq * sxs) / sw;
    dot -= (sxq * sxs + szq * szs) / sw;
  }
  out[at] = cross === 0 && dot === 0 ? 0 : Math.atan2(cross, dot);
}

/**
 * Rotates `count` xyz points about +Y by θ = rot[at] and scales them by rot[at + 1], from src at srcOff
 * into dst at dstOff (may alias).
 */
export function rotateYaw(
  src: ArrayLike<number>, srcOff: number, dst: Float32Array | Float64Array, dstOff: number,
  count: number, rot: Float64Array, at: number,
): void {
  const scale = rot[at + 1];
  const c = Math.cos(rot[at]) * scale, s = Math.sin(rot[at]) * scale;
  for (let i = 0; i < count; i++) {
    const x = src[srcOff + 3 * i], y = src[srcOff + 3 * i + 1], z = src[srcOff + 3 * i + 2];
    dst[dstOff + 3 * i] = x * c + z * s;
    dst[dstOff + 3 * i + 1] = y * scale;
    dst[dstOff + 3 * i + 2] = -x * s + z * c;
  }
}
