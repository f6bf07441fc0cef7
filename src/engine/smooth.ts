// The paper's match-weighted moving average (3.1.4): p_t = w_t p_t + (1 − w_t) p_{t−1}, where w_t is the
// frame's global match weight. A confident match moves the pose at once; a poor one barely moves it,
// which is what keeps the output from jittering between unrelated neighbours.

/** In place: state ← w · current + (1 − w) · state; current is left untouched. */
export function ewmaStep(state: Float32Array, current: ArrayLike<number>, w: number, n = state.length): void {
  const a = w < 0 ? 0 : w > 1 ? 1 : w;
  const b = 1 - a;
  for (let i = 0; i < n; i++) state[i] = a * current[i] + b * state[i];
}

/**
 * The filter weight from the frame's match quality, in [minWeight, 1]. `meanDist` is the mean normalised
 * feature distance of the matches that were used; `scale` sets how quickly confidence falls with distance.
 * The paper leaves the mapping open: w = exp(−meanDist / scale), floored so the pose never freezes.
 * A frame rate other than the database's 90 Hz is honoured by converting the per-90-Hz-step weight to the
 * actual step: 1 − (1 − w)^(dt · 90).
 */
export function matchWeight(meanDist: number, scale: number, minWeight: number, dtSteps: number): number {
  let w = Math.exp(-meanDist / Math.max(scale, 1e-6));
  if (!(w >= minWeight)) w = minWeight;
  if (w > 1) w = 1;
  const steps = dtSteps > 0 && Number.isFinite(dtSteps) ? Math.min(dtSteps, 90) : 1;
  return 1 - Math.pow(1 - w, steps);
}
