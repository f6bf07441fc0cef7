// The out-of-activity guard: the fallback to the one-to-one IK pose when the user does something the
// chosen database does not hold. A distance threshold alone cannot tell (docs/evaluation.md, "Fallback"):
// another activity's hand motion is, frame by frame, about as near to some window of every shipped database
// as that database's own held-out trials are. What does tell is the comparison Auto makes: when the
// activity detector (detect.ts), run over every activity database, finds another activity's matches nearer
// than the chosen one's by GUARD_MARGIN (its sliding-window scores, log distance), the input is out of the
// chosen activity, and the avatar glides to the IK pose — and back once the lead is gone. The margin is
// the detector's own doubt left out: with none (the guard following the detector's choice) 9 % of
// in-activity frames fell back on the tuning side, with 0.1 3.4 % (docs/detection.md, "Fallback").
// The glide has the engine's fallback time constant.
import { POSE_FLOATS } from './skeleton.ts';
import type { ActivityDetector } from './detect.ts';

export const GUARD_SECONDS = 0.25;
/** Log-distance lead another activity needs for the guard to fire (chosen on the tuning side). */
export const GUARD_MARGIN = 0.1;

export class OutOfActivityGuard {
  private readonly f = Float64Array.of(0, NaN, GUARD_SECONDS);

  /** 0: the activity's own pose, 1: the IK pose. */
  get weight(): number { return this.f[0]; }

  setSeconds(s: number): void { this.f[2] = Number.isFinite(s) && s > 0 ? s : GUARD_SECONDS; }

  reset(): void { this.f[0] = 0; this.f[1] = NaN; }

  /**
   * One frame for `activity` (time: clock[at]): towards the IK pose while the detector finds another activity's
   * matches nearer than its own by more than GUARD_MARGIN, back towards the activity's pose otherwise.
   */
  update(detector: ActivityDetector, activity: number, clock: Float64Array, at: number): void {
    const out = detector.deficit(activity) > GUARD_MARGIN;
    const f = this.f;
    const time = clock[at];
    let dt = time - f[1];
    if (!(dt > 0)) dt = 1 / 90;
    if (dt > 0.1) dt = 0.1;
    if (Number.isFinite(time)) f[1] = time;
    f[0] += ((out ? 1 : 0) - f[0]) * (1 - Math.exp(-dt / f[2]));
  }

  /** out = pose moved the guard's weight of the way to the IK pose (out may alias pose). */
  mix(pose: Float32Array, ik: Float32Array, out: Float32Array): void {
    const w = this.f[0];
    if (w < 1e-4) { if (out !== pose) out.set(pose); return; }
    for (let i = 0; i < POSE_FLOATS; i++) out[i] = pose[i] + w * (ik[i] - pose[i]);
  }
}
