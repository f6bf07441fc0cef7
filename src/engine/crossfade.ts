// Crossfading the avatar when its source changes (a new style or activity database, Auto detection
// choosing another activity): the output glides from what was shown to the new source's pose instead of
// jumping. An inertial blend: at the switch, each joint's gap between the last shown pose and the new
// target is taken as an offset, and the offset shrinks to zero along a smoothstep over `seconds`:
//
//   out_t = target_t + (1 − s_t) · gap,   s rising 0 → 1,
//
// so only the new source has to be solved, a second switch in the middle of a fade starts from whatever is
// on screen (no jump either), and the output moves by the target's own motion plus Δs·|gap| per frame.
// That second term is capped at `maxStep` metres for every joint: where the gap is large the fade takes
// longer rather than moving a joint faster than maxStep a frame beyond the target's own motion.
import { POSE_FLOATS, JOINT_COUNT } from './skeleton.ts';

export const DEFAULT_CROSSFADE_SECONDS = 0.5;
/** Most a fade may move any joint in one frame beyond the target's own motion (m). */
export const CROSSFADE_MAX_STEP = 0.05;

// Slots of Crossfade.f.
const F_SECONDS = 0, F_MAX_STEP = 1, F_A = 2, F_S = 3, F_LAST_T = 4, F_GAP = 5, F_SLOTS = 6;

export class Crossfade {
  private readonly f = new Float64Array(F_SLOTS);
  private readonly gap = new Float32Array(POSE_FLOATS);
  private readonly last = new Float32Array(POSE_FLOATS);
  private hasLast = false;
  private pending = false;

  constructor(seconds = DEFAULT_CROSSFADE_SECONDS, maxStep = CROSSFADE_MAX_STEP) {
    this.setSeconds(seconds);
    this.f[F_MAX_STEP] = maxStep > 0 ? maxStep : Infinity;
    this.f[F_S] = 1;
    this.f[F_LAST_T] = NaN;
  }

  /** Fade length (s); 0 switches at once. */
  setSeconds(seconds: number): void { this.f[F_SECONDS] = Number.isFinite(seconds) && seconds > 0 ? Math.min(seconds, 10) : 0; }
  get seconds(): number { return this.f[F_SECONDS]; }
  /** True while a fade is under way (or armed for the next frame). */
  get active(): boolean { return this.pending || this.f[F_S] < 1; }
  /** The fade's progress s (0 just after a switch, 1 when the target is shown unchanged). */
  get progress(): number { return this.pending ? 0 : this.f[F_S]; }

  /** The source changes with the next frame: fade from the pose last shown. */
  begin(): void { if (this.hasLast && this.f[F_SECONDS] > 0) this.pending = true; }

  /** Forget the last shown pose (a reset: the next frame is shown as it is). */
  reset(): void { this.hasLast = false; this.pending = false; this.f[F_S] = 1; this.f[F_LAST_T] = NaN; }

  /**
   * Writes the shown pose for this frame into out: the target, or the target plus the fading gap.
   * The frame's time in seconds is clock[at] (an input frame and IN_TIME: a double passed as an argument
   * would be boxed). out may alias target. Allocation-free.
   */
  apply(target: Float32Array, clock: Float64Array, at: number, out: Float32Array): void {
    const f = this.f;
    const time = clock[at];
    let dt = time - f[F_LAST_T];
    if (!(dt > 0)) dt = 1 / 90;
    if (dt > 0.1) dt = 0.1;
    if (Number.isFinite(time)) f[F_LAST_T] = time;
    if (this.pending) {
      this.pending = false;
      for (let i = 0; i < POSE_FLOATS; i++) this.gap[i] = this.last[i] - target[i];
      let g2 = 0;
      for (let j = 0; j < JOINT_COUNT; j++) {
        const x = this.gap[3 * j], y = this.gap[3 * j + 1], z = this.gap[3 * j + 2];
        const d = x * x + y * y + z * z;
        if (d > g2) g2 = d;
      }
      f[F_GAP] = Math.sqrt(g2);
      f[F_A] = 0; f[F_S] = 0;
      if (!(f[F_GAP] > 0) || !Number.isFinite(f[F_GAP])) f[F_S] = 1;
    }
    if (f[F_S] < 1) {
      f[F_A] = Math.min(1, f[F_A] + dt / Math.max(f[F_SECONDS], 1e-6));
      const a = f[F_A];
      const eased = a * a * (3 - 2 * a);
      // Δs · |gap| ≤ maxStep for the joint with the largest gap.
      const cap = f[F_S] + f[F_MAX_STEP] / f[F_GAP];
      f[F_S] = eased < cap ? eased : cap;
      if (f[F_S] >= 1 - 1e-9) f[F_S] = 1;
    }
    const k = 1 - f[F_S];
    if (k > 0) for (let i = 0; i < POSE_FLOATS; i++) out[i] = target[i] + k * this.gap[i];
    else if (out !== target) out.set(target);
    this.last.set(out);
    this.hasLast = true;
  }
}
