// The activity chosen for the user (paper section 6: "generalize our matching approach beyond individual
// categories"). Every activity database keeps its own engine and indexes (one index per database: the
// search already runs per hand and per database, and a joint index would have to renormalise every
// database's features to one scale and rebuild when one is added); each frame, each engine's k matches
// are measured again in one metric shared by all of them (Accentuator.matchDistanceIn: raw features in
// body heights over a pooled per-dimension scale), since each database's own normalised distances are
// in that database's units and cannot be compared.
//
// The rule, per frame (docs/detection.md, "The detector"; every constant chosen on the tuning split):
//   d_a   = log of the mean over the tracked hands of the NEAREST match's shared-metric distance in
//           activity a, or log(missing) when a has no match within the engine's threshold (no match is
//           evidence against a, but bounded: an unbounded one, as before, took a second to forget);
//   S_a  ← S_a + (d_a − S_a)·α,  α = max(1 − e^(−dt/τ), dt/age)   a sliding (exponential) window of τ
//           seconds that starts as the plain mean of the frames seen since the reset (age: their seconds),
//           so the first frames of a short trial are not decided by the very first one;
//   the chosen activity changes to b = argmin S only once S_b < S_chosen − margin has held for `hold`
//           seconds (hysteresis in log distance, i.e. b's matches `margin` relatively nearer).
// For `warmup` seconds of frames with matches after a reset the choice is the argmin itself.
// Why the log: the per-frame distances have heavy tails (one far frame of the right activity outweighed
// many near ones in the mean of raw distances); why the nearest match, not the mean over k: on the
// device-input tuning side it named 89.8 % of the windows right against 84.9 % (docs/detection.md).
import type { MotionDatabase } from './dbtypes.ts';
import { referenceHeight } from './retarget.ts';
import { FEATURE_DIMS } from './features.ts';

export interface DetectionSource {
  /** Per hand (out[at], out[at + 1]): this frame's nearest match's distance in the shared metric, NaN if none. */
  matchDistanceIn(scale: Float32Array, out: Float64Array, at: number): void;
}

export interface DetectorParams {
  /** Time constant of the sliding window (s). */
  tau: number;
  /** The challenger's score (log distance) must be this much below the chosen activity's… */
  margin: number;
  /** …for this long (s). */
  hold: number;
  /** For this long after a reset (s) the choice follows the argmin freely: the first scores are one frame's. */
  warmup: number;
  /** The distance (shared-metric units) an activity without any match this frame counts as. */
  missing: number;
}

/** Chosen on the device-input tuning split (docs/detection.md, "Tuning"; docs/results/tuning.jsonl). */
export const DEFAULT_DETECTOR: DetectorParams = { tau: 0.2, margin: 0.05, hold: 0.25, warmup: 0.5, missing: 15 };

/**
 * Weights of the shared metric's three feature groups (positions, velocities, accelerations: 27 floats
 * each, features.ts): velocity counts 3×. Chosen on the device-input tuning side (docs/detection.md): how
 * fast the hands move tells a punch from an arm swing better than where they are.
 */
export const DETECT_GROUP_WEIGHTS: readonly [number, number, number] = [1, 3, 1];

/**
 * The shared per-dimension scale: each database's normalisation scale in body heights (÷ its reference
 * height), averaged over the databases, then divided by √(its group's weight) so a squared distance
 * weighs the groups by `weights`. A dimension some database switched off (infinite scale) is left out.
 */
export function pooledScale(dbs: readonly MotionDatabase[], weights: readonly number[] = DETECT_GROUP_WEIGHTS): Float32Array {
  const out = new Float32Array(FEATURE_DIMS);
  const group = FEATURE_DIMS / 3;
  for (let i = 0; i < FEATURE_DIMS; i++) {
    let sum = 0;
    for (const db of dbs) {
      const h = referenceHeight(db);
      sum += 0.5 * (db.left.scale[i] + db.right.scale[i]) / h;
    }
    const w = weights[Math.floor(i / group)];
    out[i] = Number.isFinite(sum) && sum > 0 && w > 0 ? sum / dbs.length / Math.sqrt(w) : Infinity;
  }
  return out;
}

// Slots of ActivityDetector.f.
const F_HOLD = 0, F_LAST_T = 1, F_AGE = 2, F_SLOTS = 3;

export class ActivityDetector {
  readonly count: number;
  params: DetectorParams;
  /** The sliding-window score per activity (mean log distance; lower is nearer). */
  readonly score: Float64Array;
  /** This frame's log distance per activity. */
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

  /**
   * How far activity i's score is behind the best other activity's (log distance; > 0: another activity's
   * matches are nearer). NaN before the first frame with matches, −Infinity with a single activity.
   */
  deficit(i: number): number {
    let other = Infinity;
    for (let a = 0; a < this.count; a++) if (a !== i && this.score[a] < other) other = this.score[a];
    return this.score[i] - other;
  }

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
    const missing = Math.log(P.missing > 0 ? P.missing : DEFAULT_DETECTOR.missing);
    let any = false;
    for (let i = 0; i < this.count; i++) {
      sources[i].matchDistanceIn(this.scale, this.hands, 0);
      const l = this.hands[0], r = this.hands[1];
      const lo = l === l, ro = r === r;
      if (lo || ro) any = true;
      const d = lo && ro ? 0.5 * (l + r) : lo ? l : ro ? r : NaN;
      // A zero distance (the user's frames are in the database) stays finite: 1e-4 is far below any real one.
      this.distance[i] = d === d ? Math.log(Math.max(d, 1e-4)) : missing;
    }
    if (!any) return; // nothing tracked or nothing matched anywhere: keep the choice and the scores
    f[F_AGE] += dt;
    const a = Math.max(1 - Math.exp(-dt / Math.max(P.tau, 1e-3)), dt / f[F_AGE]);
    for (let i = 0; i < this.count; i++) {
      const s = this.score[i], d = this.distance[i];
      this.score[i] = s === s ? s + (d - s) * a : d;
    }
    let best = 0;
    for (let i = 1; i < this.count; i++) if (this.score[i] < this.score[best]) best = i;
    if (this.chosenIndex < 0 || f[F_AGE] < P.warmup) { this.chosenIndex = best; return; }
    if (best !== this.chosenIndex && this.score[best] < this.score[this.chosenIndex] - P.margin) {
      if (best !== this.challenger) { this.challenger = best; f[F_HOLD] = 0; }
      f[F_HOLD] += dt;
      if (f[F_HOLD] >= P.hold) { this.chosenIndex = best; this.challenger = -1; f[F_HOLD] = 0; }
    } else {
      this.challenger = -1; f[F_HOLD] = 0;
    }
  }
}
