// Body (pelvis/chest) yaw: follows the head's yaw with stiffness, informed by where the hands are.
//
// People glance sideways without turning the body, so the body must not snap to the head. The target
// is the head yaw, pulled towards the hands' heading (VRIK lets the hands turn the chest: when the user
// really turns, the hands turn with them; when they only glance, the hands stay and hold the body back).
// The body then chases that target in real time:
//   - inside a dead zone (±yawDeadZone) it only creeps (yawCreepTau), so small looks barely move it;
//   - the part of the error beyond the dead zone is chased with yawFollowTau (a 70° glance of 0.4 s turns
//     the body only a fraction of it);
//   - very large errors (beyond ~100°, the user turned round) are chased faster (yawFastTau).
// All frame-rate independent (exponential blends of real dt); the yaw never jumps.
import { expBlend, lerp, smoothstep, wrapAngle, yawOfHeading } from './math.ts';

export interface BodyYawOptions {
  yawDeadZone: number;
  yawCreepTau: number;
  yawFollowTau: number;
  yawFastTau: number;
  /** Largest pull of the hands' heading on the target, 0…1 of its difference from the head yaw. */
  handsYawWeight: number;
}

const DEG = Math.PI / 180;

export const DEFAULT_BODY_YAW: BodyYawOptions = {
  yawDeadZone: 15 * DEG,
  yawCreepTau: 2.5,
  yawFollowTau: 0.8,
  yawFastTau: 0.25,
  handsYawWeight: 0.5,
};

/**
 * Heading of the hands (yaw, radians) from the left and right wrist positions and the head position,
 * and how much to trust it (0…1) in `out[0]`, `out[1]`. Two cues, summed as horizontal vectors:
 * the normal of the left→right line (the chest faces across the hands) and the direction from the head to
 * the hands' midpoint. Short sums (hands together at the head) are unreliable.
 */
export function handsHeading(
  out: Float64Array,
  lx: number, lz: number, rx: number, rz: number, hx: number, hz: number,
): void {
  // up × (right − left) = forward for a left hand at −X and right at +X facing −Z.
  const dx = rx - lx, dz = rz - lz;
  const fx = dz + (0.5 * (lx + rx) - hx), fz = -dx + (0.5 * (lz + rz) - hz);
  const len = Math.hypot(fx, fz);
  out[0] = len > 1e-9 ? yawOfHeading(fx, fz) : 0;
  out[1] = smoothstep(0.1, 0.3, len);
}

export class BodyYaw {
  readonly opts: BodyYawOptions;
  yaw = 0;
  /** The last target (head yaw pulled by the hands). */
  target = 0;

  constructor(opts: Partial<BodyYawOptions> = {}) {
    this.opts = { ...DEFAULT_BODY_YAW, ...opts };
  }

  reset(yaw: number): void {
    this.yaw = wrapAngle(yaw);
    this.target = this.yaw;
  }

  /**
   * Advances by dt for head yaw `headYaw`, and the hands' heading `handsYaw` with trust `handsTrust` (0 when
   * a hand is untracked). Returns the new body yaw.
   */
  update(dt: number, headYaw: number, handsYaw: number, handsTrust: number): number {
    const o = this.opts;
    // Hands behind the head's heading (arms behind the back) say nothing about facing.
    const dh = wrapAngle(handsYaw - headYaw);
    const w = o.handsYawWeight * handsTrust * smoothstep(Math.cos(100 * DEG), Math.cos(60 * DEG), Math.cos(dh));
    this.target = wrapAngle(headYaw + w * dh);
    const e = wrapAngle(this.target - this.yaw), ae = Math.abs(e);
    const tau = lerp(o.yawFollowTau, o.yawFastTau, smoothstep(90 * DEG, 150 * DEG, ae));
    let step = e * expBlend(dt, o.yawCreepTau) + Math.sign(e) * Math.max(0, ae - o.yawDeadZone) * expBlend(dt, tau);
    if (Math.abs(step) > ae) step = e;
    this.yaw = wrapAngle(this.yaw + step);
    return this.yaw;
  }
}
