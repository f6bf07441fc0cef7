// Spine, chest and pelvis from the head, VRIK-style: the head joint is where the headset says; the neck,
// chest, spine and pelvis hang below it, each segment turned by a rotation built from
//   - the body yaw (filtered head yaw, see body-yaw.ts) plus a share of the head's twist relative to it
//     (neck most, pelvis none: the spine twists, the hips stay with the feet);
//   - a lean: the spine leans towards where the head is over the feet (the head moved off the support →
//     most of the offset is a lean, the rest moves the pelvis), forward when crouching, and further forward
//     when the pelvis would otherwise sink below its lowest height;
//   - the chest takes a little of the head's pitch and roll, the neck half way between chest and head.
// Positions come from walking DOWN from the head by the rotated rest offsets, so every spine bone keeps
// its exact rest length and the pelvis simply ends where the chain puts it: crouch and the pelvis
// follows the head down (the legs then bend to reach the planted feet).
import { J } from '../skeleton.ts';
import { quat, vec3 } from 'gl-matrix';
import { AXIS_Y, TWO_PI } from './math.ts';

export interface TorsoOptions {
  /** Share of the head's horizontal offset from the feet taken up by leaning (the rest moves the pelvis). */
  supportLean: number;
  /** Forward lean when deeply crouched, radians. */
  crouchLean: number;
  /** Largest lean from the two above, radians. */
  maxLean: number;
  /** Lowest pelvis height as a fraction of body height; below it the spine bends forward instead. */
  minHipsHeight: number;
  /** Share of the head's pitch and roll the chest takes. */
  chestFollowsHead: number;
  /** Share of the head–body yaw difference each segment takes (the spine's twist). */
  twistSpine: number;
  twistChest: number;
  twistNeck: number;
  /** The head's tilt from vertical that the neck follows at most, radians (an upside-down head cannot fold the neck). */
  maxHeadTilt: number;
}

const DEG = Math.PI / 180;

export const DEFAULT_TORSO: TorsoOptions = {
  supportLean: 0.65,
  crouchLean: 35 * DEG,
  maxLean: 60 * DEG,
  minHipsHeight: 0.16,
  chestFollowsHead: 0.2,
  twistSpine: 0.15,
  twistChest: 0.35,
  twistNeck: 0.7,
  maxHeadTilt: 75 * DEG,
};

/** Offsets of the segment rotations in Torso.q (4 floats each). */
export const SEG_PELVIS = 0;
export const SEG_SPINE = 4;
export const SEG_CHEST = 8;
export const SEG_NECK = 12;

/** Layout of Torso.solve()'s parameter array. */
export const T_BODY_YAW = 0, T_HEAD_YAW = 1, T_SUPPORT_X = 2, T_SUPPORT_Z = 3, T_STANDING_HEAD_Y = 4,
  T_SPINE_LENGTH = 5, T_MIN_HIPS_Y = 6;
export const TORSO_PARAMS = 7;

// Relative lean of the segments (the lumbar spine bends least), applied to the overall lean.
const W_PELVIS = 0.8, W_SPINE = 1.0, W_CHEST = 1.15;
const COS85 = Math.cos(85 * DEG);

export class Torso {
  readonly opts: TorsoOptions;
  /** World rotation of each segment: pelvis, spine, chest, neck (see SEG_*), from the last solve. */
  readonly q = new Float64Array(16);
  /** Views of q per segment (index = SEG_* / 4), made once: gl-matrix reads whole small arrays. */
  readonly seg: readonly Float64Array[] = [0, 4, 8, 12].map((o) => this.q.subarray(o, o + 4));
  // Registers: [0..2] a vector, [3] yaw, [4..7] a quaternion.
  private readonly tmp = new Float64Array(8);
  private readonly tmpQ = this.tmp.subarray(4, 8);
  /** Per-joint views of the rest offsets passed to solve() (rebuilt only if another array is passed). */
  private offViews: Float64Array[] = [];
  private offOf: Float64Array | null = null;

  constructor(opts: Partial<TorsoOptions> = {}) {
    this.opts = { ...DEFAULT_TORSO, ...opts };
  }

  /**
   * Writes hips, spine, chest, neck, both shoulders and both upper legs into `pose`, whose head joint must
   * already hold the head position. `off` holds the rest offsets (proportions.ts restOffsets), `headQ`
   * the head orientation (unit) at hqo, `par` the frame's parameters (T_*; all finite).
   */
  solve(pose: Float64Array, off: Float64Array, headQ: Float64Array, hqo: number, par: Float64Array): void {
    const o = this.opts, tmp = this.tmp;
    if (this.offOf !== off) this.viewOffsets(off);
    const bodyYaw = par[T_BODY_YAW], spineLength = par[T_SPINE_LENGTH], standingHeadY = par[T_STANDING_HEAD_Y];
    const hx = pose[3 * J.head], hy = pose[3 * J.head + 1], hz = pose[3 * J.head + 2];
    const fbx = -Math.sin(bodyYaw), fbz = -Math.cos(bodyYaw);
    const sinMax = Math.sin(o.maxLean);

    // Lean towards the head's offset over the support.
    let lx = ((hx - par[T_SUPPORT_X]) * o.supportLean) / spineLength;
    let lz = ((hz - par[T_SUPPORT_Z]) * o.supportLean) / spineLength;
    let n = Math.sqrt(lx * lx + lz * lz);
    if (n > sinMax) { lx *= sinMax / n; lz *= sinMax / n; }
    // Crouching leans forward (a squat keeps the centre of mass over the feet).
    let d = ((standingHeadY - hy) / standingHeadY - 0.08) / 0.37;
    d = d < 0 ? 0 : d > 1 ? 1 : d;
    const c = Math.sin(o.crouchLean) * d * d * (3 - 2 * d);
    lx += fbx * c; lz += fbz * c;
    n = Math.sqrt(lx * lx + lz * lz);
    if (n > sinMax) { lx *= sinMax / n; lz *= sinMax / n; n = sinMax; }
    // Keep the pelvis above its lowest height: a spine of length L leaning by θ spans L·cos θ vertically.
    const cosNeed = (hy - par[T_MIN_HIPS_Y]) / spineLength;
    if (cosNeed < Math.sqrt(1 - n * n)) {
      const cosT = cosNeed < COS85 ? COS85 : cosNeed > 1 ? 1 : cosNeed, sinT = Math.sqrt(1 - cosT * cosT);
      if (n > 1e-6) { lx *= sinT / n; lz *= sinT / n; } else { lx = fbx * sinT; lz = fbz * sinT; }
    }

    // The head's up vector, its tilt clamped so an upside-down head cannot fold the neck back on itself.
    const qx = headQ[hqo], qy = headQ[hqo + 1], qz = headQ[hqo + 2], qw = headQ[hqo + 3];
    let ux = 2 * (qx * qy - qw * qz), uy = 1 - 2 * (qx * qx + qz * qz), uz = 2 * (qy * qz + qw * qx);
    const cosTilt = Math.cos(o.maxHeadTilt);
    if (uy < cosTilt) {
      const sinTilt = Math.sin(o.maxHeadTilt), hl = Math.sqrt(ux * ux + uz * uz);
      if (hl > 1e-6) { ux *= sinTilt / hl; uz *= sinTilt / hl; } else { ux = fbx * sinTilt; uz = fbz * sinTilt; }
      uy = cosTilt;
    }

    let twist = par[T_HEAD_YAW] - bodyYaw;
    twist -= TWO_PI * Math.round(twist / TWO_PI);
    twist = twist < -Math.PI / 2 ? -Math.PI / 2 : twist > Math.PI / 2 ? Math.PI / 2 : twist;
    tmp[0] = W_PELVIS * lx; tmp[2] = W_PELVIS * lz; tmp[3] = bodyYaw;
    this.segment(SEG_PELVIS);
    tmp[0] = W_SPINE * lx; tmp[2] = W_SPINE * lz; tmp[3] = bodyYaw + o.twistSpine * twist;
    this.segment(SEG_SPINE);
    tmp[0] = W_CHEST * lx + o.chestFollowsHead * ux; tmp[2] = W_CHEST * lz + o.chestFollowsHead * uz;
    tmp[3] = bodyYaw + o.twistChest * twist;
    this.segment(SEG_CHEST);
    // Neck: half way between the chest's up and the head's up.
    vec3.transformQuat(tmp, AXIS_Y, this.seg[SEG_CHEST >> 2]);
    let nx = tmp[0] + ux, ny = tmp[1] + uy, nz = tmp[2] + uz;
    const nl = Math.sqrt(nx * nx + ny * ny + nz * nz);
    if (nl > 1e-6) { nx /= nl; ny /= nl; nz /= nl; } else { nx = tmp[0]; ny = tmp[1]; nz = tmp[2]; }
    tmp[0] = nx; tmp[1] = ny; tmp[2] = nz; tmp[3] = bodyYaw + o.twistNeck * twist;
    this.segmentUp(SEG_NECK);

    // Walk down from the head: each joint = child − (parent segment rotation · child's rest offset).
    this.below(pose, off, J.neck, J.head, SEG_NECK);
    this.below(pose, off, J.chest, J.neck, SEG_CHEST);
    this.below(pose, off, J.spine, J.chest, SEG_SPINE);
    this.below(pose, off, J.hips, J.spine, SEG_PELVIS);
    // And out to the shoulders and hip joints.
    this.above(pose, off, J.leftShoulder, J.chest, SEG_CHEST);
    this.above(pose, off, J.rightShoulder, J.chest, SEG_CHEST);
    this.above(pose, off, J.leftUpperLeg, J.hips, SEG_PELVIS);
    this.above(pose, off, J.rightUpperLeg, J.hips, SEG_PELVIS);
  }

  /** Per-joint views of `off` (set-up: kept out of solve(), whose optimised code then holds no closure). */
  private viewOffsets(off: Float64Array): void {
    this.offOf = off;
    this.offViews = [];
    for (let j = 0; 3 * j < off.length; j++) this.offViews.push(off.subarray(3 * j, 3 * j + 3));
  }

  /** Segment rotation from the lean tmp[0], tmp[2] and yaw tmp[3]: tilt world up to (lx, √(1−l²), lz), then yaw. */
  private segment(at: number): void {
    const tmp = this.tmp;
    let lx = tmp[0], lz = tmp[2], n = Math.sqrt(lx * lx + lz * lz);
    if (n > 0.995) { lx *= 0.995 / n; lz *= 0.995 / n; n = 0.995; }
    tmp[0] = lx; tmp[1] = Math.sqrt(1 - n * n); tmp[2] = lz;
    this.segmentUp(at);
  }

  /** Segment rotation tilting world up onto the unit vector tmp[0..2], after the yaw tmp[3]. */
  private segmentUp(at: number): void {
    const q = this.seg[at >> 2], tmp = this.tmp, h = 0.5 * tmp[3];
    // rotationTo reads tmp[0..2] only (a vec3 view would be one more array).
    quat.rotationTo(q, AXIS_Y, tmp);
    tmp[4] = 0; tmp[5] = Math.sin(h); tmp[6] = 0; tmp[7] = Math.cos(h);
    quat.multiply(q, q, this.tmpQ);
  }

  /** pose[parent] = pose[child] − R_seg · off[child] */
  private below(pose: Float64Array, off: Float64Array, parent: number, child: number, seg: number): void {
    const t = this.tmp;
    vec3.transformQuat(t, this.offViews[child], this.seg[seg >> 2]);
    pose[3 * parent] = pose[3 * child] - t[0];
    pose[3 * parent + 1] = pose[3 * child + 1] - t[1];
    pose[3 * parent + 2] = pose[3 * child + 2] - t[2];
  }

  /** pose[child] = pose[parent] + R_seg · off[child] */
  private above(pose: Float64Array, off: Float64Array, child: number, parent: number, seg: number): void {
    const t = this.tmp;
    vec3.transformQuat(t, this.offViews[child], this.seg[seg >> 2]);
    pose[3 * child] = pose[3 * parent] + t[0];
    pose[3 * child + 1] = pose[3 * parent + 1] + t[1];
    pose[3 * child + 2] = pose[3 * parent + 2] + t[2];
  }
}
