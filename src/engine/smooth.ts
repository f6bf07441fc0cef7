// The paper's match-weighted moving average (3.1.4): p_t = w_t p_t + (1 − w_t) p_{t−1}, where w_t is the
// frame's global match weight. A confident match moves the pose at once; a poor one barely moves it,
// which is what keeps the output from jittering between unrelated neighbours.

// The weight passes through a Float64Array rather than as a number: V8 boxes a double that crosses a call
// it did not inline, and this runs every frame.

/** In place: state ← w · current + (1 − w) · state with w = weight[at]; current is left untouched. */
export function ewmaStep(state: Float32Array, current: ArrayLike<number>, weight: Float64Array, at: number): void {
  const n = state.length;
  const w = weight[at];
  const a = w < 0 ? 0 : w > 1 ? 1 : w;
  const b = 1 - a;
  for (let i = 0; i < n; i++) state[i] = a * current[i] + b * state[i];
}

/** Slots of the array matchWeight reads and writes. */
export const MW_DIST = 0, MW_SCALE = 1, MW_MIN = 2, MW_STEPS = 3, MW_WEIGHT = 4, MW_STEP_WEIGHT = 5;

/**
 * The filter weight from the frame's match quality, in [min, 1]. `dist` is the mean normalised feature
 * distance of the matches that were used; `scale` sets how quickly confidence falls with distance.
 * The paper leaves the mapping open: w = exp(−dist / scale), floored so the pose never freezes; it goes to
 * a[MW_WEIGHT]. A frame rate other than the database's 90 Hz is honoured by converting that per-90-Hz-step
 * weight to the frame's actual step of `steps` (dt · 90): a[MW_STEP_WEIGHT] = 1 − (1 − w)^steps.
 */
export function matchWeight(a: Float64Array): void {
  let w = Math.exp(-a[MW_DIST] / Math.max(a[MW_SCALE], 1e-6));
  if (!(w >= a[MW_MIN])) w = a[MW_MIN];
  if (w > 1) w = 1;
  const st = a[MW_STEPS];
  const steps = st > 0 && Number.isFinite(st) ? Math.min(st, 90) : 1;
  a[MW_WEIGHT] = w;
  a[MW_STEP_WEIGHT] = 1 - Math.pow(1 - w, steps);
}
