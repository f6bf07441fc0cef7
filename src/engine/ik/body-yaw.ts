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
import { TWO_PI, wrapAngle, type FloatArray } from './math.ts';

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

/** Layout of BodyYaw.update()'s input array. */
export const YAW_DT = 0, YAW_HEAD = 1, YAW_HANDS = 2, YAW_HANDS_TRUST = 3;

const COS100 = Math.cos(100 * DEG), COS60 = Math.cos(60 * DEG);

// Angles are wrapped inline as a − 2π·round(a / 2π) (finite input), not by a helper (boxing; math.ts).

/**
 * Heading of the hands from the wrists and the head: writes its yaw to out[o] and how much to trust it
 * (0…1) to out[o+1]. `hands` holds the left wrist at [ho..ho+2] and the right at [ho+3..ho+5]; `head` the
 * head at [hd..hd+2]. Two cues, summed as horizontal vectors: the normal of the left → right line (the chest
 * faces across the hands) and the direction from the head to the hands' midpoint. Short sums (hands
 * together at the head) are unreliable.
 */
export function handsHeading(out: FloatArray, o: number, hands: FloatArray, ho: number, head: FloatArray, hd: number): void {
  const lx = hands[ho], lz = hands[ho + 2], rx = hands[ho + 3], rz = hands[ho + 5];
  // up × (right − left) = forward for a left hand at −X and right at +X facing −Z.
  const dx = rx - lx, dz = rz - lz;
  const fx = dz + (0.5 * (lx + rx) - head[hd]), fz = -dx + (0.5 * (lz + rz) - head[hd + 2]);
  const len = Math.sqrt(fx * fx + fz * fz);
  out[o] = len > 1e-9 ? Math.atan2(-fx, -fz) : 0;
  const t = Math.min(1, Math.max(0, (len - 0.1) / 0.2));
  out[o + 1] = t * t * (3 - 2 * t);
}

export class BodyYaw {
  readonly opts: BodyYawOptions;
  yaw = 0;
  /** The last target (head yaw pulled by the hands). */
  target = 0;
  private readonly io = new Float64Array(4);

  constructor(opts: Partial<BodyYawOptions> = {}) {
    this.opts = { ...DEFAULT_BODY_YAW, ...opts };
  }

  reset(yaw: number): void {
    this.yaw = wrapAngle(yaw);
    this.target = this.yaw;
  }

  /** Convenience form of update() for tests and tools; returns the new yaw. */
  step(dt: number, headYaw: number, handsYaw = 0, handsTrust = 0): number {
    const io = this.io;
    io[YAW_DT] = dt; io[YAW_HEAD] = headYaw; io[YAW_HANDS] = handsYaw; io[YAW_HANDS_TRUST] = handsTrust;
    this.update(io);
    return this.yaw;
  }

  /**
   * Advances by io[YAW_DT] for head yaw io[YAW_HEAD] and the hands' heading io[YAW_HANDS] with trust
   * io[YAW_HANDS_TRUST] (0 when a hand is untracked). The new body yaw is in `yaw`. Inputs must be finite.
   */
  update(io: Float64Array): void {
    const o = this.opts, dt = io[YAW_DT], headYaw = io[YAW_HEAD];
    // Hands behind the head's heading (arms behind the back) say nothing about facing.
    let dh = io[YAW_HANDS] - headYaw;
    dh -= TWO_PI * Math.round(dh / TWO_PI);
    let f = (Math.cos(dh) - COS100) / (COS60 - COS100);
    f = f < 0 ? 0 : f > 1 ? 1 : f;
    const w = o.handsYawWeight * io[YAW_HANDS_TRUST] * f * f * (3 - 2 * f);
    let target = headYaw + w * dh;
    target -= TWO_PI * Math.round(target / TWO_PI);
    let e = target - this.yaw;
    e -= TWO_PI * Math.round(e / TWO_PI);
    const ae = Math.abs(e);
    let g = (ae - 90 * DEG) / (60 * DEG);
    g = g < 0 ? 0 : g > 1 ? 1 : g;
    const tau = o.yawFollowTau + (o.yawFastTau - o.yawFollowTau) * g * g * (3 - 2 * g);
    const creep = o.yawCreepTau > 0 ? 1 - Math.exp(-dt / o.yawCreepTau) : 1;
    const follow = tau > 0 ? 1 - Math.exp(-dt / tau) : 1;
    let step = e * creep + Math.sign(e) * Math.max(0, ae - o.yawDeadZone) * follow;
    if (Math.abs(step) > ae) step = e;
    this.target = target;
    const y = this.yaw + step;
    this.yaw = y - TWO_PI * Math.round(y / TWO_PI);
  }
}
