// Limb exaggeration (paper 5.3, Fig. 13): a small motion of the user's hands becomes a big one. Each
// tracked hand's offset from its shoulder is multiplied by a gain (1…2) before anything else sees the
// frame, so the matcher searches with the exaggerated hands, the avatar's hands are pulled onto them, and
// the IK avatar, given the same transformed frame, stays a fair comparison.
//
// The shoulders are not tracked: they are placed where the proportions table puts the glenohumeral joints
// under the head joint (ik/proportions.ts: 0.1 H to either side, 0.08 H down), turned with the head's yaw.
// The head's pitch and roll are left out on purpose: nodding must not swing both "shoulders" and with them
// every exaggerated hand.
//
// At gain 1 the frame is copied unchanged, bit for bit (not computed as s + 1·(h − s), which rounds).
import { IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, INPUT_FLOATS } from './types.ts';
import { PROPORTIONS } from './ik/proportions.ts';
import { yawOfQuatAt } from './features.ts';

export const MIN_GAIN = 1;
export const MAX_GAIN = 2;

/** Shoulder offset from the head joint, fractions of height, in the head's yaw frame (left = −x). */
const SHOULDER_SIDE = -PROPORTIONS.leftUpperArm[0];
const SHOULDER_DOWN = PROPORTIONS.head[1] - PROPORTIONS.leftUpperArm[1];

export class Exaggeration {
  /** [gain, height, yaw scratch]: reals in an array, so a frame passes no boxed double. */
  private readonly p = Float64Array.of(1, 1.7, 0);

  get gain(): number { return this.p[0]; }

  /** Gain clamped to 1…2 (a non-finite value is 1); height in metres (the calibrated standing height). */
  set(gain: number, height: number): void {
    this.p[0] = Number.isFinite(gain) ? Math.min(MAX_GAIN, Math.max(MIN_GAIN, gain)) : 1;
    if (Number.isFinite(height) && height > 0.5 && height < 2.6) this.p[1] = height;
  }

  /** Writes the exaggerated frame into out (which may be input itself). Allocation-free. */
  apply(input: Float64Array, out: Float64Array): void {
    if (out !== input) for (let i = 0; i < INPUT_FLOATS; i++) out[i] = input[i];
    const g = this.p[0];
    if (g === 1) return;
    const hx = input[IN_HEAD_POS], hy = input[IN_HEAD_POS + 1], hz = input[IN_HEAD_POS + 2];
    if (!Number.isFinite(hx + hy + hz)) return;
    yawOfQuatAt(input, IN_HEAD_QUAT, this.p, 2);
    const yaw = this.p[2];
    const yw = yaw === yaw ? yaw : 0; // NaN: the head looks straight up or down
    // The head's left (−x at yaw 0) turned by the yaw: R_y(ψ)(−1, 0, 0) = (−cos ψ, 0, sin ψ).
    const lx = -Math.cos(yw), lz = Math.sin(yw);
    const side = SHOULDER_SIDE * this.p[1], sy = hy - SHOULDER_DOWN * this.p[1];
    for (let h = 0; h < 2; h++) {
      if (input[h === 0 ? IN_LEFT_TRACKED : IN_RIGHT_TRACKED] === 0) continue;
      const at = h === 0 ? IN_LEFT_POS : IN_RIGHT_POS;
      const s = h === 0 ? side : -side;
      const sx = hx + s * lx, sz = hz + s * lz;
      out[at] = sx + g * (input[at] - sx);
      out[at + 1] = sy + g * (input[at + 1] - sy);
      out[at + 2] = sz + g * (input[at + 2] - sz);
    }
  }
}
