// The out-of-activity guard: the fallback to the one-to-one IK pose when the user does something the
// chosen database does not hold. A distance threshold alone cannot tell (docs/evaluation.md, "Fallback"):
// another activity's hand motion is, frame by frame, about as near to some window of every shipped database
// as that database's own held-out trials are. What does tell is the comparison Auto makes: when, over every
// activity database, another activity's matches are nearer than the chosen one's by GUARD_MARGIN (log
// distance), the input is out of the chosen activity, and the avatar glides to the IK pose — and back once
// the lead is gone.
//
// The evidence is the detector's per-frame log distances (detect.ts `distance`) over a sliding window of its
// own, GUARD_WINDOW_SECONDS = 1 s, rather than round 2's 0.2 s window: in-activity, the fallback fired where a
// trial looked like another activity for a second or two (a boxer dropping the guard at the end of a trial,
// a climber's reach), and a longer window weighs those moments against the rest. On the strict device-input
// tuning side, with the same margin, 4.4 % of the in-activity frames instead of 6.3 % (the guard alone, the
// round-3 detector's distances) while the out-of-activity frames stay at 80 %; the price is noticing later
// (1.5 s after a change of activity instead of 0.7 s). docs/detection.md, "Round 3". The glide has the
// engine's fallback time constant.
import { POSE_FLOATS } from './skeleton.ts';
import type { ActivityDetector } from './detect.ts';

export const GUARD_SECONDS = 0.25;
/** Log-distance lead another activity needs for the guard to fire (chosen on the tuning side). */
export const GUARD_MARGIN = 0.1;
/** Time constant of the guard's sliding window over the detector's log distances (chosen on the tuning side). */
export const GUARD_WINDOW_SECONDS = 1;

// Slots of OutOfActivityGuard.f.
const F_WEIGHT = 0, F_LAST_T = 1, F_GLIDE = 2, F_SEEN = 3, F_AGE = 4, F_SLOTS = 5;

export class OutOfActivityGuard {
  private readonly f = new Float64Array(F_SLOTS);
  /** The sliding-window score per activity (mean log distance since the reset, window GUARD_WINDOW_SECONDS). */
  readonly score: Float64Array;

  /** count: the detector's activities. */
  constructor(count: number) {
    this.score = new Float64Array(count);
    this.f[F_GLIDE] = GUARD_SECONDS;
    this.reset();
  }

  /** 0: the activity's own pose, 1: the IK pose. */
  get weight(): number { return this.f[F_WEIGHT]; }

  setSeconds(s: number): void { this.f[F_GLIDE] = Number.isFinite(s) && s > 0 ? s : GUARD_SECONDS; }

  reset(): void { this.f[F_WEIGHT] = 0; this.f[F_LAST_T] = NaN; this.f[F_SEEN] = 0; this.f[F_AGE] = 0; this.score.fill(NaN); }

  /**
   * How far activity i's score is behind the best other activity's (log distance; > 0: another activity's
   * matches are nearer). NaN before the first frame with matches, −Infinity with a single activity.
   */
  deficit(i: number): number {
    let other = Infinity;
    for (let a = 0; a < this.score.length; a++) if (a !== i && this.score[a] < other) other = this.score[a];
    return this.score[i] - other;
  }

  /**
   * One frame for `activity` (time: clock[at]), after detector.update of the same frame: the frame's log
   * distances join the window; then towards the IK pose while another activity's score is below the
   * activity's by more than GUARD_MARGIN, back towards the activity's pose otherwise.
   */
  update(detector: ActivityDetector, activity: number, clock: Float64Array, at: number): void {
    const f = this.f;
    const time = clock[at];
    let dt = time - f[F_LAST_T];
    if (!(dt > 0)) dt = 1 / 90;
    if (dt > 0.1) dt = 0.1;
    if (Number.isFinite(time)) f[F_LAST_T] = time;
    const frames = detector.frames;
    if (frames < f[F_SEEN]) { f[F_SEEN] = 0; f[F_AGE] = 0; this.score.fill(NaN); } // the detector was reset
    if (frames !== f[F_SEEN]) {
      // A frame with evidence: the same growing-then-sliding window as the detector's (detect.ts).
      f[F_SEEN] = frames;
      f[F_AGE] += dt;
      const a = Math.max(1 - Math.exp(-dt / GUARD_WINDOW_SECONDS), dt / f[F_AGE]);
      const d = detector.distance, s = this.score;
      for (let i = 0; i < s.length; i++) s[i] = s[i] === s[i] ? s[i] + (d[i] - s[i]) * a : d[i];
    }
    const out = this.deficit(activity) > GUARD_MARGIN;
    f[F_WEIGHT] += ((out ? 1 : 0) - f[F_WEIGHT]) * (1 - Math.exp(-dt / f[F_GLIDE]));
  }

  /** out = pose moved the guard's weight of the way to the IK pose (out may alias pose). */
  mix(pose: Float32Array, ik: Float32Array, out: Float32Array): void {
    const w = this.f[F_WEIGHT];
    if (w < 1e-4) { if (out !== pose) out.set(pose); return; }
    for (let i = 0; i < POSE_FLOATS; i++) out[i] = pose[i] + w * (ik[i] - pose[i]);
  }
}
