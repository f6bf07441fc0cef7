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
//   V_a  ← dt·d_a + min(V_a, min_b V_b + switchCost), then V ← V − min V   the cost of the cheapest
//           sequence of activities that ends in a at this frame, each frame costing its activity's log
//           distance (× its seconds) and every change `switchCost` (an online Viterbi over the activities:
//           a hidden Markov model whose per-frame cost is the log distance);
//   the chosen activity is argmin V (kept on a tie). An activity that has been the best for a while leads
//           by at most switchCost; another takes over once its frames have been nearer by that much in
//           sum — a lead of 0.69 (matches half as far) in 0.15 s, one of 0.1 (10 % nearer) in 1 s — so a
//           clear change switches quickly and a few near frames of the wrong activity do not.
// After a reset every V is 0: the first frames decide by their sum, the plain mean.
// Round 2 (docs/detection.md) kept an exponential window (τ 0.2 s) of d with a margin of 0.05 held for
// 0.25 s; with the feature weights below, on the strict device-input tuning side, the sequence cost named
// 86.7 % of the windows right against 83.8 % for that window, and switched faster (docs/detection.md,
// "Round 3").
import type { MotionDatabase } from './dbtypes.ts';
import { referenceHeight } from './retarget.ts';
import { FEATURE_DIMS } from './features.ts';

export interface DetectionSource {
  /** Per hand (out[at], out[at + 1]): this frame's nearest match's distance in the shared metric, NaN if none. */
  matchDistanceIn(scale: Float32Array, out: Float64Array, at: number): void;
}

export interface DetectorParams {
  /** The cost of changing activity (log distance × seconds): the summed lead another activity needs to take over. */
  switchCost: number;
  /** The distance (shared-metric units) an activity without any match this frame counts as. */
  missing: number;
}

/** Chosen on the device-input tuning split (docs/detection.md, "Tuning"; docs/results/tuning.jsonl). */
export const DEFAULT_DETECTOR: DetectorParams = { switchCost: 0.1, missing: 15 };

/**
 * Weights of the shared metric's three feature groups (positions, velocities, accelerations: 27 floats
 * each, features.ts): velocity counts 6× the positions and accelerations. How fast the hands move tells a
 * punch from an arm swing better than where they are, and where they are is much of what tells one
 * subject from another (on the strict tuning side, where boxing and climbing are matched across subjects,
 * 1/3/1 of round 2 named 83.1 % of the windows, ½/3/½ 86.7 %). The scale is not free: the distance an
 * activity without a match counts (`missing`) is absolute, and ½/3/½ (not 1/6/1) is the one tuned with it.
 */
export const DETECT_GROUP_WEIGHTS: readonly [number, number, number] = [0.5, 3, 0.5];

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
const F_LAST_T = 0, F_FRAMES = 1, F_SLOTS = 2;

export class ActivityDetector {
  readonly count: number;
  params: DetectorParams;
  /** Per activity, the cost of the cheapest activity sequence ending in it, less the cheapest's (V above; 0: the best). */
  readonly score: Float64Array;
  /** The last frame with evidence's log distance per activity (d_a above; log(missing) for no match). */
  readonly distance: Float64Array;
  private readonly scale: Float32Array;
  private readonly hands = new Float64Array(2);
  private readonly f = new Float64Array(F_SLOTS);
  private chosenIndex = -1;

  constructor(count: number, scale: Float32Array, params: Partial<DetectorParams> = {}) {
    this.count = count;
    this.scale = scale;
    this.params = { ...DEFAULT_DETECTOR, ...params };
    this.score = new Float64Array(count);
    this.distance = new Float64Array(count);
    this.reset();
  }

  /**
   * Frames with evidence (some match somewhere) since the reset: `distance` is this frame's when it grew
   * in this frame's update (the out-of-activity guard reads it, guard.ts).
   */
  get frames(): number { return this.f[F_FRAMES]; }

  /** The chosen activity's index, −1 before the first frame with matches. */
  get chosen(): number { return this.chosenIndex; }

  reset(): void {
    this.chosenIndex = -1;
    this.score.fill(0);
    this.f[F_LAST_T] = NaN; this.f[F_FRAMES] = 0;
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
    f[F_FRAMES]++;
    const switchCost = P.switchCost >= 0 ? P.switchCost : DEFAULT_DETECTOR.switchCost;
    const score = this.score;
    let best = Infinity;
    for (let i = 0; i < this.count; i++) if (score[i] < best) best = score[i];
    const via = best + switchCost;
    let low = Infinity;
    for (let i = 0; i < this.count; i++) {
      const v = dt * this.distance[i] + (score[i] < via ? score[i] : via);
      score[i] = v;
      if (v < low) low = v;
    }
    let arg = 0;
    for (let i = 0; i < this.count; i++) { score[i] -= low; if (score[i] < score[arg]) arg = i; }
    // Kept on a tie (a 0 shared with another activity): only a strictly cheaper sequence changes the choice.
    if (this.chosenIndex < 0 || score[this.chosenIndex] > 0) this.chosenIndex = arg;
  }
}
