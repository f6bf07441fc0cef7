// The IK baseline: a one-to-one full-body avatar from the headset and two controllers, in the spirit of
// RootMotion Final IK's VRIK (the paper's baseline, 4.1.1). Same PoseSolver contract as the accentuation
// engine, so the app (white avatar), the Worker (fallback) and the evaluation (baseline row) swap freely.
//
// Per frame (solve):
//   1. sanitise the input: non-finite or absurd values keep the last good value, a hand with a bad pose
//      counts as untracked; dt is real time, clamped to [0, 1] s;
//   2. body yaw: the head's heading, pulled by the hands, followed with stiffness (body-yaw.ts);
//   3. feet: procedural stepping under the head's floor projection (locomotion.ts);
//   4. spine: hung from the head with exact lengths, leaning over the feet, pelvis following (torso.ts);
//   5. legs: two-bone hip → ankle onto the (possibly stepping) feet, knees towards the feet's toes;
//   6. arms: clavicle lift, two-bone shoulder → wrist onto the controller, elbow hints (arms.ts); an
//      untracked controller blends over trackBlendTime to a relaxed pose relative to the chest;
//   7. output: float32 copy; a last guard replaces anything non-finite or > 3 m from the head with the
//      rest pose at the head (it should never trip; state.guardTrips counts it).
// Everything runs in float64 scratch owned by the instance: solve() allocates nothing.
import { J, JOINT_COUNT, POSE_FLOATS } from '../skeleton.ts';
import {
  DEFAULT_BODY, IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS,
  IN_RIGHT_QUAT, IN_RIGHT_TRACKED, IN_TIME, type BodyCalibration, type PoseSolver,
} from '../types.ts';
import { clamp, expBlend, headingOf, qcopy, qfromYaw, qidentity, qmul, qrotateXYZ, qslerp, smoothstep, yawOfHeading } from './math.ts';
import { DEFAULT_ARM, clavicleRotation, elbowHint, relaxPitchFor, relaxedHand, type ArmOptions } from './arms.ts';
import { BodyYaw, DEFAULT_BODY_YAW, handsHeading, type BodyYawOptions } from './body-yaw.ts';
import { DEFAULT_LOCOMOTION, Locomotion, type LocomotionOptions } from './locomotion.ts';
import { resolveBody, restOffsets, restPose, type ResolvedBody } from './proportions.ts';
import { DEFAULT_TORSO, SEG_CHEST, SEG_PELVIS, Torso, type TorsoOptions } from './torso.ts';
import { solveTwoBoneDir } from './two-bone.ts';

export interface IkOptions extends LocomotionOptions, TorsoOptions, BodyYawOptions, ArmOptions {
  /** Seconds for a hand to blend between its controller and the relaxed pose when tracking changes. */
  trackBlendTime: number;
  /** A controller further than this × height from the head is a tracking glitch: treated as untracked. */
  maxHandDistance: number;
  /** Coordinates beyond ±this (metres) are garbage: the last good value is kept. */
  maxCoordinate: number;
}

export const DEFAULT_IK: IkOptions = {
  ...DEFAULT_LOCOMOTION, ...DEFAULT_TORSO, ...DEFAULT_BODY_YAW, ...DEFAULT_ARM,
  trackBlendTime: 0.3,
  maxHandDistance: 1.5,
  maxCoordinate: 1e4,
};

/** Used when IN_TIME is not finite. */
const NOMINAL_DT = 1 / 72;
/** No joint may be further from the head than this (metres); the output guard enforces it. */
export const MAX_JOINT_DISTANCE = 3;

/** Live diagnostics of the last solve (numbers only, updated in place). */
export class IkState {
  bodyYaw = 0;
  headYaw = 0;
  /** Steps started since reset; teleport snaps since reset. */
  steps = 0;
  snaps = 0;
  leftStepping = false;
  rightStepping = false;
  /** 0 = relaxed, 1 = on the controller. */
  leftTrackedWeight = 0;
  rightTrackedWeight = 0;
  /** Times the output guard replaced a bad pose (should stay 0). */
  guardTrips = 0;
  /** Last frame's dt as used, seconds. */
  dt = 0;
}

const ARM = [
  { sign: -1, shoulder: J.leftShoulder, upper: J.leftUpperArm, lower: J.leftLowerArm, hand: J.leftHand, pos: IN_LEFT_POS, quat: IN_LEFT_QUAT, flag: IN_LEFT_TRACKED },
  { sign: 1, shoulder: J.rightShoulder, upper: J.rightUpperArm, lower: J.rightLowerArm, hand: J.rightHand, pos: IN_RIGHT_POS, quat: IN_RIGHT_QUAT, flag: IN_RIGHT_TRACKED },
] as const;
const LEG = [
  { sign: -1, upper: J.leftUpperLeg, lower: J.leftLowerLeg, foot: J.leftFoot, toes: J.leftToes },
  { sign: 1, upper: J.rightUpperLeg, lower: J.rightLowerLeg, foot: J.rightFoot, toes: J.rightToes },
] as const;

export class IkSolver implements PoseSolver {
  readonly opts: IkOptions;
  readonly state = new IkState();
  /** Bone length from parent per joint for the current body (as boneLengthsForBody), metres. */
  readonly boneLengths = new Float32Array(JOINT_COUNT);
  /** World orientation (x, y, z, w) of the left hand at [0..3] and the right at [4..7], from the last solve. */
  readonly handQuats = new Float32Array(8);

  private body: ResolvedBody = resolveBody(DEFAULT_BODY);
  private readonly off = new Float64Array(POSE_FLOATS);
  private readonly len = new Float64Array(JOINT_COUNT);
  private readonly rest = new Float64Array(POSE_FLOATS);
  private spineLength = 1;
  private standingHeadY = 1;
  private ankleY = 0;
  private readonly relaxPitch: number;

  private readonly loco: Locomotion;
  private readonly torso: Torso;
  private readonly yawFilter: BodyYaw;

  // Temporal state.
  private initialized = false;
  private lastTime = 0;
  private readonly head = new Float64Array(3);
  private readonly headQ = new Float64Array(4);
  private readonly prevHead = new Float64Array(3);
  private velX = 0;
  private velZ = 0;
  private headYaw = 0;
  /** Per side: 1 = on the controller, 0 = relaxed. */
  private readonly trackW = new Float64Array(2);
  /** Per side: the controller's last good position relative to the head in the body-yaw frame, and its orientation relative to the body yaw. */
  private readonly heldRel = new Float64Array(6);
  private readonly heldQRel = new Float64Array(8);
  /** Per side: the last good controller orientation this frame (world). */
  private readonly handQ = new Float64Array(8);

  // Scratch.
  private readonly p = new Float64Array(POSE_FLOATS);
  private readonly live = new Float64Array(6);
  private readonly tracked = new Uint8Array(2);
  private readonly s = new Float64Array(32);
  /** A view of s[24..31], made once (subarray allocates). */
  private readonly s24 = this.s.subarray(24, 32);

  constructor(body: BodyCalibration = DEFAULT_BODY, opts: Partial<IkOptions> = {}) {
    this.opts = { ...DEFAULT_IK, ...opts };
    this.loco = new Locomotion(this.opts);
    this.torso = new Torso(this.opts);
    this.yawFilter = new BodyYaw(this.opts);
    this.relaxPitch = relaxPitchFor(this.opts);
    this.setBody(body);
    this.reset();
  }

  /** The resolved body in use (clamped height, derived arm span). */
  get resolvedBody(): ResolvedBody { return this.body; }

  reset(): void {
    this.initialized = false;
    this.loco.reset();
    const st = this.state;
    st.steps = 0; st.snaps = 0; st.guardTrips = 0; st.leftStepping = false; st.rightStepping = false;
    this.head[0] = 0; this.head[1] = this.standingHeadY; this.head[2] = 0;
    qidentity(this.headQ, 0);
    qidentity(this.handQ, 0); qidentity(this.handQ, 4);
    qidentity(this.heldQRel, 0); qidentity(this.heldQRel, 4);
    this.heldRel.fill(0);
    this.trackW.fill(0);
    this.velX = 0; this.velZ = 0; this.headYaw = 0;
  }

  /** Changes the skeleton's proportions; keeps the temporal state (planted feet stay where they are). */
  setBody(body: BodyCalibration): void {
    this.body = resolveBody(body);
    restOffsets(body, this.off);
    restPose(body, this.rest);
    for (let j = 0; j < JOINT_COUNT; j++) {
      const l = j === 0 ? 0 : Math.hypot(this.off[3 * j], this.off[3 * j + 1], this.off[3 * j + 2]);
      this.len[j] = l;
      this.boneLengths[j] = l;
    }
    this.spineLength = this.len[J.spine] + this.len[J.chest] + this.len[J.neck] + this.len[J.head];
    this.standingHeadY = this.rest[3 * J.head + 1];
    this.ankleY = this.rest[3 * J.leftFoot + 1];
  }

  solve(input: Float64Array, out: Float32Array): void {
    const o = this.opts, st = this.state, p = this.p, s = this.s;
    const dt = this.readTime(input[IN_TIME]);
    this.readHead(input);
    for (let side = 0; side < 2; side++) this.readHand(input, side);

    // Head yaw; below 0.2 the heading is unreliable (some upside-down orientations), keep the last.
    const hl = headingOf(s, 0, this.headQ, 0);
    if (hl > 0.2) this.headYaw = yawOfHeading(s[0], s[1]);

    if (!this.initialized) {
      this.initialized = true;
      this.yawFilter.reset(this.headYaw);
      this.prevHead.set(this.head);
      this.velX = 0; this.velZ = 0;
      for (let side = 0; side < 2; side++) this.trackW[side] = this.tracked[side];
    }

    // Head velocity on the floor (for landing steps ahead); a jump of > 1 m in a frame is a teleport.
    const mx = this.head[0] - this.prevHead[0], mz = this.head[2] - this.prevHead[2];
    if (Math.hypot(mx, this.head[1] - this.prevHead[1], mz) > 1) { this.velX = 0; this.velZ = 0; }
    else if (dt > 1e-4) {
      const k = expBlend(dt, 0.15);
      this.velX += (mx / dt - this.velX) * k; this.velZ += (mz / dt - this.velZ) * k;
      const v = Math.hypot(this.velX, this.velZ);
      if (v > 3) { this.velX *= 3 / v; this.velZ *= 3 / v; }
    }
    this.prevHead.set(this.head);

    // Tracked weights ramp linearly (so they reach exactly 1 and the hands are then exact).
    for (let side = 0; side < 2; side++) {
      const step = o.trackBlendTime > 0 ? dt / o.trackBlendTime : 1;
      this.trackW[side] = clamp(this.trackW[side] + (this.tracked[side] ? step : -step), 0, 1);
    }

    // Body yaw, informed by the hands when both are tracked.
    const wl = smoothstep(0, 1, this.trackW[0]), wr = smoothstep(0, 1, this.trackW[1]);
    let handsTrust = 0;
    s[0] = this.headYaw;
    if (this.tracked[0] && this.tracked[1]) {
      handsHeading(s, this.live[0], this.live[2], this.live[3], this.live[5], this.head[0], this.head[2]);
      handsTrust = s[1] * wl * wr;
    }
    const bodyYaw = this.yawFilter.update(dt, this.headYaw, s[0], handsTrust);

    // Feet, then the spine over them.
    this.loco.update(dt, this.head[0], this.head[2], bodyYaw, this.velX, this.velZ);
    p[3 * J.head] = this.head[0]; p[3 * J.head + 1] = this.head[1]; p[3 * J.head + 2] = this.head[2];
    this.torso.solve(
      p, this.off, this.headQ, 0, bodyYaw, this.headYaw, this.loco.supportX(), this.loco.supportZ(),
      this.standingHeadY, this.spineLength, o.minHipsHeight * this.body.height,
    );

    for (let side = 0; side < 2; side++) this.solveLeg(side);
    for (let side = 0; side < 2; side++) this.solveArm(side, bodyYaw);

    st.bodyYaw = bodyYaw; st.headYaw = this.headYaw; st.dt = dt;
    st.steps = this.loco.steps; st.snaps = this.loco.snaps;
    st.leftStepping = this.loco.isStepping(0); st.rightStepping = this.loco.isStepping(1);
    st.leftTrackedWeight = this.trackW[0]; st.rightTrackedWeight = this.trackW[1];
    this.write(out);
  }

  // ------------------------------------------------------------------------------------------ input

  private readTime(t: number): number {
    let dt: number;
    if (!this.initialized) dt = 0;
    else if (!Number.isFinite(t)) dt = NOMINAL_DT;
    else dt = clamp(t - this.lastTime, 0, 1);
    this.lastTime = Number.isFinite(t) ? t : this.lastTime + dt;
    return dt;
  }

  private validPos(input: Float64Array, at: number): boolean {
    const m = this.opts.maxCoordinate;
    for (let i = 0; i < 3; i++) {
      const v = input[at + i];
      if (!(v >= -m && v <= m)) return false; // false for NaN too
    }
    return true;
  }

  /** Copies a unit quaternion from input[at..] to dst[dOff..] if it is usable; returns whether it was. */
  private readQuat(input: Float64Array, at: number, dst: Float64Array, dOff: number): boolean {
    const x = input[at], y = input[at + 1], z = input[at + 2], w = input[at + 3];
    const l = Math.hypot(x, y, z, w);
    if (!(l > 1e-6 && l < 1e6)) return false; // also rejects NaN and Infinity
    dst[dOff] = x / l; dst[dOff + 1] = y / l; dst[dOff + 2] = z / l; dst[dOff + 3] = w / l;
    return true;
  }

  private readHead(input: Float64Array): void {
    if (this.validPos(input, IN_HEAD_POS)) {
      this.head[0] = input[IN_HEAD_POS]; this.head[1] = input[IN_HEAD_POS + 1]; this.head[2] = input[IN_HEAD_POS + 2];
    }
    this.readQuat(input, IN_HEAD_QUAT, this.headQ, 0);
  }

  private readHand(input: Float64Array, side: number): void {
    const a = ARM[side];
    let ok = input[a.flag] >= 0.5 && this.validPos(input, a.pos);
    if (ok) {
      const dx = input[a.pos] - this.head[0], dy = input[a.pos + 1] - this.head[1], dz = input[a.pos + 2] - this.head[2];
      ok = Math.hypot(dx, dy, dz) <= this.opts.maxHandDistance * this.body.height;
    }
    // A tracked position with an unusable orientation keeps the last orientation.
    if (ok) this.readQuat(input, a.quat, this.handQ, 4 * side);
    this.tracked[side] = ok ? 1 : 0;
    if (ok) for (let i = 0; i < 3; i++) this.live[3 * side + i] = input[a.pos + i];
  }

  // ------------------------------------------------------------------------------------------ limbs

  private solveLeg(side: number): void {
    const g = LEG[side], p = this.p, s = this.s, loco = this.loco;
    const fx = loco.footX(side), fz = loco.footZ(side), fyaw = loco.footYaw(side);
    const ay = this.ankleY + loco.footLift(side);
    // Knee hint: forward between the pelvis's and the foot's facing, and a little out (knees over toes).
    qrotateXYZ(s, 0, this.torso.q, SEG_PELVIS, 0, 0, -1);
    qrotateXYZ(s, 3, this.torso.q, SEG_PELVIS, g.sign, 0, 0);
    const hx = s[0] - Math.sin(fyaw) + 0.2 * s[3], hy = s[1] + 0.2 * s[4], hz = s[2] - Math.cos(fyaw) + 0.2 * s[5];
    solveTwoBoneDir(p, g.upper, g.lower, g.foot, fx, ay, fz, hx, hy, hz, this.len[g.lower], this.len[g.foot]);
    // Toes: the rest ankle → toes offset turned with the foot (stays flat; exact length).
    qfromYaw(s, 6, fyaw);
    qrotateXYZ(s, 0, s, 6, this.off[3 * g.toes], this.off[3 * g.toes + 1], this.off[3 * g.toes + 2]);
    for (let i = 0; i < 3; i++) p[3 * g.toes + i] = p[3 * g.foot + i] + s[i];
  }

  private solveArm(side: number, bodyYaw: number): void {
    const a = ARM[side], o = this.opts, p = this.p, s = this.s, tq = this.torso.q;
    const l1 = this.len[a.lower], l2 = this.len[a.hand], reach = l1 + l2;
    // Rest shoulder joint (before the clavicle moves): shoulder + chest · rest clavicle offset.
    qrotateXYZ(s, 0, tq, SEG_CHEST, this.off[3 * a.upper], this.off[3 * a.upper + 1], this.off[3 * a.upper + 2]);
    const sx = p[3 * a.shoulder] + s[0], sy = p[3 * a.shoulder + 1] + s[1], sz = p[3 * a.shoulder + 2] + s[2];

    // Relaxed target (s[3..5]) and orientation (s[8..11]), in the chest's yaw.
    qrotateXYZ(s, 0, tq, SEG_CHEST, 0, 0, -1);
    const chestYaw = yawOfHeading(s[0], s[2]);
    relaxedHand(s, 3, s, 8, a.sign, sx, sy, sz, chestYaw, l1, l2, this.body.height, o, this.relaxPitch, this.s24);

    // Live target (s[12..14]) and orientation (s[16..19]): the controller, or where it was last seen
    // relative to the head and body (so a lost hand neither freezes in the world nor jumps).
    const c = Math.cos(bodyYaw), sn = Math.sin(bodyYaw);
    const hr = 3 * side, hq = 4 * side;
    if (this.tracked[side]) {
      const rx = this.live[hr] - this.head[0], ry = this.live[hr + 1] - this.head[1], rz = this.live[hr + 2] - this.head[2];
      // Into the body-yaw frame: rotate by −yaw about Y.
      this.heldRel[hr] = rx * c - rz * sn; this.heldRel[hr + 1] = ry; this.heldRel[hr + 2] = rx * sn + rz * c;
      qfromYaw(s, 24, -bodyYaw);
      qmul(this.heldQRel, hq, s, 24, this.handQ, hq);
      s[12] = this.live[hr]; s[13] = this.live[hr + 1]; s[14] = this.live[hr + 2];
      qcopy(s, 16, this.handQ, hq);
    } else {
      const x = this.heldRel[hr], z = this.heldRel[hr + 2];
      s[12] = this.head[0] + x * c + z * sn; s[13] = this.head[1] + this.heldRel[hr + 1]; s[14] = this.head[2] - x * sn + z * c;
      qfromYaw(s, 24, bodyYaw);
      qmul(s, 16, s, 24, this.heldQRel, hq);
    }

    // Blend relaxed → live with the tracked weight (smoothstepped: no velocity jump at either end).
    const w = smoothstep(0, 1, this.trackW[side]);
    const tx = s[3] + (s[12] - s[3]) * w, ty = s[4] + (s[13] - s[4]) * w, tz = s[5] + (s[14] - s[5]) * w;
    qslerp(s, 20, s, 8, s, 16, w);
    for (let i = 0; i < 4; i++) this.handQuats[hq + i] = s[20 + i];

    // Clavicle, then the shoulder joint it carries.
    clavicleRotation(s, 0, a.sign, tq, SEG_CHEST, tx - sx, ty - sy, tz - sz, reach, o, this.s24);
    qrotateXYZ(s, 4, s, 0, this.off[3 * a.upper], this.off[3 * a.upper + 1], this.off[3 * a.upper + 2]);
    const ux = p[3 * a.shoulder] + s[4], uy = p[3 * a.shoulder + 1] + s[5], uz = p[3 * a.shoulder + 2] + s[6];
    p[3 * a.upper] = ux; p[3 * a.upper + 1] = uy; p[3 * a.upper + 2] = uz;

    // Elbow pole from the chest and the hand's orientation, then the two-bone arm.
    let dx = tx - ux, dy = ty - uy, dz = tz - uz;
    const dl = Math.hypot(dx, dy, dz);
    if (dl > 1e-9) { dx /= dl; dy /= dl; dz /= dl; } else { dx = 0; dy = -1; dz = 0; }
    elbowHint(s, 8, a.sign, tq, SEG_CHEST, dx, dy, dz, s, 20, o.forearmAxis, o.controllerElbowWeight * w);
    solveTwoBoneDir(p, a.upper, a.lower, a.hand, tx, ty, tz, s[8], s[9], s[10], l1, l2);
  }

  // ------------------------------------------------------------------------------------------ output

  private write(out: Float32Array): void {
    const p = this.p, hx = p[3 * J.head], hy = p[3 * J.head + 1], hz = p[3 * J.head + 2];
    let ok = true;
    for (let j = 0; j < JOINT_COUNT && ok; j++) {
      const d = Math.hypot(p[3 * j] - hx, p[3 * j + 1] - hy, p[3 * j + 2] - hz);
      ok = d <= MAX_JOINT_DISTANCE; // false for NaN
    }
    if (!ok) {
      this.state.guardTrips++;
      const r = this.rest, rx = r[3 * J.head], ry = r[3 * J.head + 1], rz = r[3 * J.head + 2];
      for (let j = 0; j < JOINT_COUNT; j++) {
        p[3 * j] = hx + r[3 * j] - rx; p[3 * j + 1] = hy + r[3 * j + 1] - ry; p[3 * j + 2] = hz + r[3 * j + 2] - rz;
      }
    }
    for (let i = 0; i < POSE_FLOATS; i++) out[i] = p[i];
  }
}
