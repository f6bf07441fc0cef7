// The activity chosen for the user (paper section 6: "generalize our matching approach beyond individual
// categories"). Every activity database keeps its own engine and indexes (one index per database: the
// search already runs per hand and per database, and a joint index would have to renormalise every
// database's features to one scale and rebuild when one is added); each frame, each engine's k matches
// are measured again in one metric shared by all of them (Accentuator.matchDistanceIn: raw features in
// body heights over a pooled per-dimension scale), since each database's own normalised distances are
// in that database's units and cannot be compared.
//
// The rule, per frame:
//   d_a   = mean over the tracked hands of the k matches' mean shared-metric distance in activity a
//           (MISSING when a has no match; the mean over k, not the nearest one: held-out climbing and
//           boxing trials were named right far more often so — a large database always has one near window);
//   S_a  ← S_a + (d_a − S_a)(1 − e^(−dt/τ))      a sliding (exponential) window of τ seconds;
//   the chosen activity changes to b = argmin S only once S_b < (1 − margin) · S_chosen has held for
//   `hold` seconds (hysteresis: a close race never flickers).
// For `warmup` seconds of frames with matches after a reset the choice is the argmin itself, so the
// first frame's noisy scores do not start the hysteresis from the wrong activity.
import type { MotionDatabase } from './dbtypes.ts';
import { referenceHeight } from './retarget.ts';
import { FEATURE_DIMS } from './features.ts';

export interface DetectionSource {
  /** Per hand (out[at], out[at + 1]): this frame's matches' mean distance in the shared metric, NaN if none. */
  matchDistanceIn(scale: Float32Array, out: Float64Array, at: number): void;
}

export interface DetectorParams {
  /** Time constant of the sliding window (s). */
  tau: number;
  /** The challenger must be this fraction nearer than the chosen activity… */
  margin: number;
  /** …for this long (s). */
  hold: number;
  /** For this long after a reset (s) the choice follows the argmin freely: the first scores are one frame's. */
  warmup: number;
}

/** Chosen on the tuning split (docs/evaluation.md, activity detection). */
export const DEFAULT_DETECTOR: DetectorParams = { tau: 0.2, margin: 0.05, hold: 0.25, warmup: 0.5 };

/** The distance an activity without any match counts as (shared-metric units; real ones are ~1–30). */
const MISSING = 1e3;

/**
 * The shared per-dimension scale: each database's normalisation scale in body heights (÷ its reference
 * height), averaged over the databases. A dimension some database switched off (infinite scale) is left out.
 */
export function pooledScale(dbs: readonly MotionDatabase[]): Float32Array {
  const out = new Float32Array(FEATURE_DIMS);
  for (let i = 0; i < FEATURE_DIMS; i++) {
    let sum = 0;
    for (const db of dbs) {
      const h = referenceHeight(db);
      sum += 0.5 * (db.left.scale[i] + db.right.scale[i]) / h;
    }
    out[i] = Number.isFinite(sum) && sum > 0 ? sum / dbs.length : Infinity;
  }
  return out;
}

// Slots of ActivityDetector.f.
const F_HOLD = 0, F_LAST_T = 1, F_AGE = 2, F_SLOTS = 3;

export class ActivityDetector {
  readonly count: number;
  params: DetectorParams;
  /** The sliding-window score per activity (lower is nearer). */
  readonly score: Float64Array;
  /** This frame's distance per activity. */
  readonly distance: Float64Array;
  private readonly scale: Float32Array;
  private readonly hands = new Float64Array(2);
  private readonly f = new Float64Array(F_SLOTS);
  private chosenIndex = -1;
  private challenger = -1;

  constructor(count: number, scale: Float32Array, params: Partial<DetectorParams> = {}) {
    this.count = count;
    this.scale = scale;
    this.params = { ...DEFAULT_DETECTOR, ...params };
    this.score = new Float64Array(count);
    this.distance = new Float64Array(count);
    this.reset();
  }

  /** The chosen activity's index, −1 before the first frame with matches. */
  get chosen(): number { return this.chosenIndex; }

  reset(): void {
    this.chosenIndex = -1; this.challenger = -1;
    this.score.fill(NaN);
    this.f[F_HOLD] = 0; this.f[F_LAST_T] = NaN; this.f[F_AGE] = 0;
  }

  /** Reads this frame's matches of every source (in the detector's order) and updates the choice; the frame's time is clock[at]. */
  update(sources: readonly DetectionSource[], clock: Float64Array, at: number): void {
    const f = this.f, P = this.params;
    const time = clock[at];
    let dt = time - f[F_LAST_T];
    if (!(dt > 0)) dt = 1 / 90;
    if (dt > 0.1) dt = 0.1;
    if (Number.isFinite(time)) f[F_LAST_T] = time;
    const a = 1 - Math.exp(-dt / Math.max(P.tau, 1e-3));
    let any = false;
    for (let i = 0; i < this.count; i++) {
      sources[i].matchDistanceIn(this.scale, this.hands, 0);
      const l = this.hands[0], r = this.hands[1];
      const lo = l === l, ro = r === r;
      const d = lo && ro ? 0.5 * (l + r) : lo ? l : ro ? r : MISSING;
      this.distance[i] = d;
      if (d < MISSING) any = true;
    }
    if (!any) return; // nothing tracked or nothing matched anywhere: keep the choice and the scores
    for (let i = 0; i < this.count; i++) {
      const s = this.score[i], d = this.distance[i];
      this.score[i] = s === s ? s + (d - s) * a : d;
    }
    let best = 0;
    for (let i = 1; i < this.count; i++) if (this.score[i] < this.score[best]) best = i;
    f[F_AGE] += dt;
    if (this.chosenIndex < 0 || f[F_AGE] < P.warmup) { this.chosenIndex = best; return; }
    if (best !== this.chosenIndex && this.score[best] < (1 - P.margin) * this.score[this.chosenIndex]) {
      if (best !== this.challenger) { this.challenger = best; f[F_HOLD] = 0; }
      f[F_HOLD] += dt;
      if (f[F_HOLD] >= P.hold) { this.chosenIndex = best; this.challenger = -1; f[F_HOLD] = 0; }
    } else {
      this.challenger = -1; f[F_HOLD] = 0;
    }
  }
}
