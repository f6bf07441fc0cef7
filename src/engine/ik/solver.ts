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
//   5. legs: two-bone hip → ankle onto the (possibly stepping) feet, knees towards the feet's toes; a leg
//      too short for its planted ankle lifts the heel about the toes (the toes stay on the floor);
//   6. arms: clavicle lift, two-bone shoulder → wrist onto the controller, elbow hints (arms.ts); an
//      untracked controller blends (relaxBlendTime) to a relaxed pose relative to the chest, and back onto
//      the controller (trackBlendTime) when tracking returns;
//   7. output: float32 copy; a last guard replaces anything non-finite or > 3 m from the head with the
//      rest pose at the head (it should never trip; state.guardTrips counts it).
// Everything runs in float64 scratch owned by the instance: solve() allocates nothing. Calls inside the
// per-frame path pass only typed arrays and small integers (scalars go through the instance's register
// arrays), because V8 boxes a double passed to or returned from a call it does not inline.
import { J, JOINT_COUNT, POSE_FLOATS } from '../skeleton.ts';
import {
  DEFAULT_BODY, IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS,
  IN_RIGHT_QUAT, IN_RIGHT_TRACKED, IN_TIME, createInputFrame, type BodyCalibration, type PoseSolver,
} from '../types.ts';
import { quat, vec3 } from 'gl-matrix';
import { AXIS_NEG_Z, AXIS_X, headingOf } from './math.ts';
import {
  CL_MAX_LIFT, CL_MAX_REACH, CL_REACH, DEFAULT_ARM, EH_WEIGHT, RH_ANGLE, RH_HEIGHT, RH_LEN1, RH_LEN2, RH_PITCH,
  RH_YAW, clavicleRotation, elbowHint, relaxPitchFor, relaxedHand, type ArmOptions,
} from './arms.ts';
import { BodyYaw, DEFAULT_BODY_YAW, YAW_DT, YAW_HANDS, YAW_HANDS_TRUST, YAW_HEAD, handsHeading, type BodyYawOptions } from './body-yaw.ts';
import {
  DEFAULT_LOCOMOTION, FOOT_LIFT, FOOT_X, FOOT_YAW, FOOT_Z, LOCO_CX, LOCO_CZ, LOCO_DT, LOCO_VX, LOCO_VZ,
  LOCO_YAW, Locomotion, type LocomotionOptions,
} from './locomotion.ts';
import { PROPORTIONS, resolveBody, restOffsets, restOffsetsWithLengths, restPose, restPoseFromOffsets, type ResolvedBody } from './proportions.ts';
import { dbConventionHeight, userBoneLengths } from '../retarget.ts';
import {
  DEFAULT_TORSO, SEG_CHEST, SEG_PELVIS, TORSO_PARAMS, T_BODY_YAW, T_HEAD_YAW, T_MIN_HIPS_Y, T_SPINE_LENGTH,
  T_STANDING_HEAD_Y, T_SUPPORT_X, T_SUPPORT_Z, Torso, type TorsoOptions,
} from './torso.ts';
import { twoBone } from './two-bone.ts';

export interface IkOptions extends LocomotionOptions, TorsoOptions, BodyYawOptions, ArmOptions {
  /** Seconds for a hand to blend from the relaxed pose onto its controller when tracking returns… */
  trackBlendTime: number;
  /** …and from the controller down to the relaxed pose when tracking is lost (slower: a lost hand drifts down, it does not drop). */
  relaxBlendTime: number;
  /** A controller further than this × height from the head is a tracking glitch: treated as untracked. */
  maxHandDistance: number;
  /** Coordinates beyond ±this (metres) are garbage: the last good value is kept. */
  maxCoordinate: number;
  /** Largest heel lift (foot pitch about the toes) to keep the toes planted when a leg is short, radians. */
  maxHeelLift: number;
}

export const DEFAULT_IK: IkOptions = {
  ...DEFAULT_LOCOMOTION, ...DEFAULT_TORSO, ...DEFAULT_BODY_YAW, ...DEFAULT_ARM,
  trackBlendTime: 0.3,
  relaxBlendTime: 0.8,
  maxHandDistance: 1.5,
  maxCoordinate: 1e4,
  maxHeelLift: (50 * Math.PI) / 180,
};

/** Used when IN_TIME is not finite. */
const NOMINAL_DT = 1 / 72;
/** No joint may be further from the head than this (metres); the output guard enforces it. */
export const MAX_JOINT_DISTANCE = 3;

/** Live diagnostics of the last solve (updated in place). */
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

// Scalar state, in one Float64Array (see the class comment on boxing).
const F_LAST_TIME = 0, F_DT = 1, F_VX = 2, F_VZ = 3, F_HEAD_YAW = 4, F_SPINE_LEN = 5, F_STANDING_HEAD_Y = 6,
  F_ANKLE_Y = 7, F_RELAX_PITCH = 8, F_HEIGHT = 9, F_TRACK_W = 10 /* 2 */;
const F_COUNT = 12;
// Registers for the limbs (solveArm, solveLeg).
const R_TMP = 0, R_SHOULDER = 3, R_RELAX_P = 6, R_RELAX_Q = 9, R_LIVE_P = 13, R_LIVE_Q = 16, R_HAND_Q = 20,
  R_SCRATCH = 24 /* 8 */, R_CLAV_Q = 32, R_ARGS = 36 /* 9 */, R_TB = 48 /* 9 */, R_FOOT = 57 /* 4 */;
const R_COUNT = 64;

export class IkSolver implements PoseSolver {
  readonly opts: IkOptions;
  readonly state = new IkState();
  /** Bone length from parent per joint for the current body (as boneLengthsForBody), metres. */
  readonly boneLengths = new Float32Array(JOINT_COUNT);
  /** World orientation (x, y, z, w) of the left hand at [0..3] and the right at [4..7], from the last solve. */
  readonly handQuats = new Float32Array(8);

  private body: ResolvedBody = resolveBody(DEFAULT_BODY);
  private lastBody: BodyCalibration = { ...DEFAULT_BODY };
  private relLengths: Float64Array | null = null;
  private headRatio = 0;
  private readonly userLengths = new Float64Array(JOINT_COUNT);
  private readonly off = new Float64Array(POSE_FLOATS);
  private readonly len = new Float64Array(JOINT_COUNT);
  private readonly rest = new Float64Array(POSE_FLOATS);
  private readonly forearmAxis: Float64Array;

  private readonly loco: Locomotion;
  private readonly torso: Torso;
  private readonly yawFilter: BodyYaw;

  // Temporal state.
  private initialized = false;
  private readonly f = new Float64Array(F_COUNT);
  private readonly head = new Float64Array(3);
  private readonly headQ = new Float64Array(4);
  private readonly prevHead = new Float64Array(3);
  /** Per side: the controller's last good position relative to the head, in the body-yaw frame… */
  private readonly heldRel = new Float64Array(6);
  /** …and its last good orientation relative to the body yaw. */
  private readonly heldQRel = new Float64Array(8);
  /** Per side: the last good controller orientation (world). */
  private readonly handQ = new Float64Array(8);

  // Scratch.
  private readonly p = new Float64Array(POSE_FLOATS);
  private readonly live = new Float64Array(6);
  private readonly tracked = new Uint8Array(2);
  private readonly r = new Float64Array(R_COUNT);
  /** A view of the scratch registers, made once (subarray allocates). */
  private readonly rScratch = this.r.subarray(R_SCRATCH, R_SCRATCH + 8);
  // Views for gl-matrix (which reads whole small arrays), made once.
  private readonly rTmp = this.r.subarray(R_TMP, R_TMP + 3);
  private readonly rScratchQ = this.r.subarray(R_SCRATCH, R_SCRATCH + 4);
  private readonly rLiveQ = this.r.subarray(R_LIVE_Q, R_LIVE_Q + 4);
  private readonly rHandQ = this.r.subarray(R_HAND_Q, R_HAND_Q + 4);
  private readonly rClavQ = this.r.subarray(R_CLAV_Q, R_CLAV_Q + 4);
  private readonly rPole = this.r.subarray(R_TB + 3, R_TB + 6);
  private readonly offV: readonly Float64Array[] = Array.from({ length: JOINT_COUNT }, (_, j) => this.off.subarray(3 * j, 3 * j + 3));
  private readonly handQV: readonly Float64Array[] = [this.handQ.subarray(0, 4), this.handQ.subarray(4, 8)];
  private readonly heldQRelV: readonly Float64Array[] = [this.heldQRel.subarray(0, 4), this.heldQRel.subarray(4, 8)];
  private readonly tp = new Float64Array(TORSO_PARAMS);
  private readonly lio = new Float64Array(6);
  private readonly yio = new Float64Array(4);

  constructor(body: BodyCalibration = DEFAULT_BODY, opts: Partial<IkOptions> = {}) {
    this.opts = { ...DEFAULT_IK, ...opts };
    this.forearmAxis = Float64Array.from(this.opts.forearmAxis);
    this.loco = new Locomotion(this.opts);
    this.torso = new Torso(this.opts);
    this.yawFilter = new BodyYaw(this.opts);
    this.f[F_RELAX_PITCH] = relaxPitchFor(this.opts);
    this.setBody(body);
    this.reset();
    primeOnce();
  }

  /** The rest pose of the body in use (T-pose, feet on the floor), world joint positions. Read only. */
  get restJoints(): Float64Array { return this.rest; }

  /** The resolved body in use (clamped height, derived arm span). */
  get resolvedBody(): ResolvedBody { return this.body; }

  reset(): void {
    this.initialized = false;
    this.loco.reset();
    const st = this.state, f = this.f;
    st.steps = 0; st.snaps = 0; st.guardTrips = 0; st.leftStepping = false; st.rightStepping = false;
    this.head[0] = 0; this.head[1] = f[F_STANDING_HEAD_Y]; this.head[2] = 0;
    quat.identity(this.headQ);
    quat.identity(this.handQV[0]); quat.identity(this.handQV[1]);
    quat.identity(this.heldQRelV[0]); quat.identity(this.heldQRelV[1]);
    this.heldRel.fill(0);
    f[F_TRACK_W] = 0; f[F_TRACK_W + 1] = 0;
    f[F_VX] = 0; f[F_VZ] = 0; f[F_HEAD_YAW] = 0; f[F_LAST_TIME] = 0; f[F_DT] = 0;
  }

  /** Changes the skeleton's proportions; keeps the temporal state (planted feet stay where they are). */
  setBody(body: BodyCalibration): void {
    this.body = resolveBody(body);
    this.lastBody = { height: body.height, armSpan: body.armSpan };
    if (this.relLengths) {
      // Another skeleton's proportions (setProportions): its bone lengths on the table's directions.
      const b = this.body, hs = dbConventionHeight(b.height, this.headRatio);
      userBoneLengths(this.relLengths, { height: b.height, armSpan: body.armSpan > 0 ? b.armSpan : 0 }, this.userLengths, hs);
      restOffsetsWithLengths(body, this.userLengths, this.off);
      restPoseFromOffsets(this.off, PROPORTIONS.leftFoot[1] * hs, this.rest);
    } else {
      restOffsets(body, this.off);
      restPose(body, this.rest);
    }
    for (let j = 0; j < JOINT_COUNT; j++) {
      const l = j === 0 ? 0 : Math.hypot(this.off[3 * j], this.off[3 * j + 1], this.off[3 * j + 2]);
      this.len[j] = l;
      this.boneLengths[j] = l;
    }
    const f = this.f;
    f[F_SPINE_LEN] = this.len[J.spine] + this.len[J.chest] + this.len[J.neck] + this.len[J.head];
    f[F_STANDING_HEAD_Y] = this.rest[3 * J.head + 1];
    f[F_ANKLE_Y] = this.rest[3 * J.leftFoot + 1];
    f[F_HEIGHT] = this.body.height;
  }

  /**
   * Proportions other than the table's: bone lengths as fractions of standing height (relativeBoneLengths
   * of a motion database), scaled to the calibrated body as the accentuation engine scales them
   * (userBoneLengths), on the table's rest directions, in the database's height convention when its standing
   * head ratio is given (dbConventionHeight, as the engine scales); null returns to the table. Applied at once.
   */
  setProportions(rel: ArrayLike<number> | null, headRatio = 0): void {
    this.relLengths = rel ? Float64Array.from(rel) : null;
    this.headRatio = headRatio;
    this.setBody(this.lastBody);
  }

  solve(input: Float64Array, out: Float32Array): void {
    // A thin sequence of small steps: no arithmetic here, because until V8 optimises a function its
    // double arithmetic allocates, and this, the largest, is optimised last.
    this.readTime(input);
    this.readHead(input);
    this.readHand(input, 0);
    this.readHand(input, 1);
    this.updateHead();
    this.updateTracking();
    this.updateBodyYaw();
    this.updateFeetAndSpine();
    this.solveLeg(0);
    this.solveLeg(1);
    this.solveArm(0);
    this.solveArm(1);
    this.publishState();
    this.write(out);
  }

  // ------------------------------------------------------------------------------------------ body

  /** Head yaw, first-frame setup, and the head's floor velocity. */
  private updateHead(): void {
    const r = this.r, f = this.f, head = this.head, dt = f[F_DT];
    // Head yaw; below 0.2 the heading is unreliable (some upside-down orientations), keep the last.
    headingOf(r, R_TMP, this.headQ, 0);
    if (r[R_TMP + 2] > 0.2) f[F_HEAD_YAW] = Math.atan2(-r[R_TMP], -r[R_TMP + 1]);

    if (!this.initialized) {
      this.initialized = true;
      this.yawFilter.yaw = f[F_HEAD_YAW];
      this.prevHead.set(head);
      f[F_VX] = 0; f[F_VZ] = 0;
      f[F_TRACK_W] = this.tracked[0]; f[F_TRACK_W + 1] = this.tracked[1];
    }

    // Head velocity on the floor (for landing steps ahead); a jump of > 1 m in a frame is a teleport.
    const mx = head[0] - this.prevHead[0], my = head[1] - this.prevHead[1], mz = head[2] - this.prevHead[2];
    if (mx * mx + my * my + mz * mz > 1) { f[F_VX] = 0; f[F_VZ] = 0; }
    else if (dt > 1e-4) {
      const k = 1 - Math.exp(-dt / 0.15);
      let vx = f[F_VX] + (mx / dt - f[F_VX]) * k, vz = f[F_VZ] + (mz / dt - f[F_VZ]) * k;
      const v = Math.sqrt(vx * vx + vz * vz);
      if (v > 3) { vx *= 3 / v; vz *= 3 / v; }
      f[F_VX] = vx; f[F_VZ] = vz;
    }
    this.prevHead.set(head);
  }

  /** Tracked weights ramp linearly (so they reach exactly 1 and the hands are then exact). */
  private updateTracking(): void {
    const o = this.opts, f = this.f, dt = f[F_DT];
    const up = o.trackBlendTime > 0 ? dt / o.trackBlendTime : 1, down = o.relaxBlendTime > 0 ? dt / o.relaxBlendTime : 1;
    for (let side = 0; side < 2; side++) {
      const w = f[F_TRACK_W + side] + (this.tracked[side] ? up : -down);
      f[F_TRACK_W + side] = w < 0 ? 0 : w > 1 ? 1 : w;
    }
  }

  /** Body yaw, informed by the hands when both are tracked. */
  private updateBodyYaw(): void {
    const r = this.r, f = this.f, yio = this.yio, headYaw = f[F_HEAD_YAW];
    yio[YAW_DT] = f[F_DT]; yio[YAW_HEAD] = headYaw; yio[YAW_HANDS] = headYaw; yio[YAW_HANDS_TRUST] = 0;
    if (this.tracked[0] && this.tracked[1]) {
      handsHeading(r, R_TMP, this.live, 0, this.head, 0);
      const wl = f[F_TRACK_W], wr = f[F_TRACK_W + 1];
      yio[YAW_HANDS] = r[R_TMP];
      yio[YAW_HANDS_TRUST] = r[R_TMP + 1] * wl * wl * (3 - 2 * wl) * wr * wr * (3 - 2 * wr);
    }
    this.yawFilter.update(yio);
  }

  /** Feet (stepping under the head), then the spine hung from the head over them. */
  private updateFeetAndSpine(): void {
    const f = this.f, p = this.p, head = this.head, lio = this.lio, tp = this.tp, bodyYaw = this.yawFilter.yaw;
    lio[LOCO_DT] = f[F_DT]; lio[LOCO_CX] = head[0]; lio[LOCO_CZ] = head[2]; lio[LOCO_YAW] = bodyYaw;
    lio[LOCO_VX] = f[F_VX]; lio[LOCO_VZ] = f[F_VZ];
    this.loco.update(lio);
    p[3 * J.head] = head[0]; p[3 * J.head + 1] = head[1]; p[3 * J.head + 2] = head[2];
    this.loco.readSupport(tp, T_SUPPORT_X);
    tp[T_BODY_YAW] = bodyYaw; tp[T_HEAD_YAW] = f[F_HEAD_YAW]; tp[T_STANDING_HEAD_Y] = f[F_STANDING_HEAD_Y];
    tp[T_SPINE_LENGTH] = f[F_SPINE_LEN]; tp[T_MIN_HIPS_Y] = this.opts.minHipsHeight * f[F_HEIGHT];
    this.torso.solve(p, this.off, this.headQ, 0, tp);
  }

  private publishState(): void {
    const st = this.state, f = this.f;
    st.bodyYaw = this.yawFilter.yaw; st.headYaw = f[F_HEAD_YAW]; st.dt = f[F_DT];
    st.steps = this.loco.steps; st.snaps = this.loco.snaps;
    st.leftStepping = this.loco.isStepping(0); st.rightStepping = this.loco.isStepping(1);
    st.leftTrackedWeight = f[F_TRACK_W]; st.rightTrackedWeight = f[F_TRACK_W + 1];
  }

  // ------------------------------------------------------------------------------------------ input

  private readTime(input: Float64Array): void {
    const f = this.f, t = input[IN_TIME];
    let dt: number;
    if (!this.initialized) dt = 0;
    else if (!Number.isFinite(t)) dt = NOMINAL_DT;
    else { dt = t - f[F_LAST_TIME]; dt = dt < 0 ? 0 : dt > 1 ? 1 : dt; }
    f[F_LAST_TIME] = Number.isFinite(t) ? t : f[F_LAST_TIME] + dt;
    f[F_DT] = dt;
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
    const l = Math.sqrt(x * x + y * y + z * z + w * w);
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
      const maxD = this.opts.maxHandDistance * this.f[F_HEIGHT];
      ok = dx * dx + dy * dy + dz * dz <= maxD * maxD;
    }
    // A tracked position with an unusable orientation keeps the last orientation.
    if (ok) this.readQuat(input, a.quat, this.handQ, 4 * side);
    this.tracked[side] = ok ? 1 : 0;
    if (ok) for (let i = 0; i < 3; i++) this.live[3 * side + i] = input[a.pos + i];
  }

  // ------------------------------------------------------------------------------------------ limbs

  private solveLeg(side: number): void {
    const g = LEG[side], p = this.p, r = this.r, off = this.off;
    this.loco.readFoot(r, R_FOOT, side);
    const fyaw = r[R_FOOT + FOOT_YAW], cy = Math.cos(fyaw), sy = Math.sin(fyaw);
    const ffx = -sy, ffz = -cy; // the foot's forward
    let ax = r[R_FOOT + FOOT_X], ay = this.f[F_ANKLE_Y] + r[R_FOOT + FOOT_LIFT], az = r[R_FOOT + FOOT_Z];
    // Toes: the rest ankle → toes offset turned with the foot's yaw (flat on the floor when planted).
    const ox = off[3 * g.toes], oz = off[3 * g.toes + 2];
    const tx = ax + ox * cy + oz * sy, ty = ay + off[3 * g.toes + 1], tz = az - ox * sy + oz * cy;

    // Plant the toes (VRIK's plantFeet): a leg a little too short for its ankle (the head above standing
    // height, or the feet wider than the hips) lifts the heel, pivoting the foot about the toes, up to
    // maxHeelLift. In the foot's vertical plane (forward f, up y) the ankle sits at angle β around the
    // toes; find the angle γ ≤ β at which hip → ankle equals the leg's reach.
    const hipX = p[3 * g.upper], hipY = p[3 * g.upper + 1], hipZ = p[3 * g.upper + 2];
    const reach = (this.len[g.lower] + this.len[g.foot]) * 0.9995, maxLift = this.opts.maxHeelLift;
    const ex0 = hipX - ax, ey0 = hipY - ay, ez0 = hipZ - az;
    if (ex0 * ex0 + ey0 * ey0 + ez0 * ez0 > reach * reach) {
      const vf = (ax - tx) * ffx + (az - tz) * ffz, vy = ay - ty;
      const rr = Math.sqrt(vf * vf + vy * vy), beta = Math.atan2(vy, vf);
      const hx = hipX - tx, hy = hipY - ty, hz = hipZ - tz;
      const hf = hx * ffx + hz * ffz, h2 = hx * hx + hy * hy + hz * hz;
      const k = (h2 + rr * rr - reach * reach) / (2 * rr), rho = Math.sqrt(hf * hf + hy * hy), omega = Math.atan2(hy, hf);
      // k ≥ ρ: out of reach even with the foot pointing at the hip; go as far as the limit allows.
      const kr = k / rho;
      const gamma = kr >= 1 ? omega : omega + Math.acos(kr < -1 ? -1 : kr);
      let lift = beta - gamma;
      lift = lift < 0 ? 0 : lift > maxLift ? maxLift : lift;
      const g2 = beta - lift, c = rr * Math.cos(g2);
      ax = tx + ffx * c; ay = ty + rr * Math.sin(g2); az = tz + ffz * c;
    }

    // Knee hint: forward between the pelvis's and the foot's facing, and a little out (knees over toes).
    const pelvisQ = this.torso.seg[SEG_PELVIS >> 2];
    vec3.transformQuat(this.rTmp, AXIS_NEG_Z, pelvisQ);
    const pfx = r[R_TMP], pfy = r[R_TMP + 1], pfz = r[R_TMP + 2];
    vec3.transformQuat(this.rTmp, AXIS_X, pelvisQ);
    const out = 0.2 * g.sign;
    const tb = R_TB;
    r[tb] = ax; r[tb + 1] = ay; r[tb + 2] = az;
    r[tb + 3] = pfx + ffx + out * r[R_TMP]; r[tb + 4] = pfy + out * r[R_TMP + 1]; r[tb + 5] = pfz + ffz + out * r[R_TMP + 2];
    r[tb + 6] = this.len[g.lower]; r[tb + 7] = this.len[g.foot];
    twoBone(p, g.upper, g.lower, g.foot, r, tb);
    // The toes keep their offset from the ankle as placed (exact length); when the ankle reached its
    // target this puts them back on the toe point.
    p[3 * g.toes] = tx + p[3 * g.foot] - ax;
    p[3 * g.toes + 1] = ty + p[3 * g.foot + 1] - ay;
    p[3 * g.toes + 2] = tz + p[3 * g.foot + 2] - az;
  }

  private solveArm(side: number): void {
    const a = ARM[side], o = this.opts, p = this.p, r = this.r, f = this.f, chestQ = this.torso.seg[SEG_CHEST >> 2];
    const l1 = this.len[a.lower], l2 = this.len[a.hand];
    const bodyYaw = this.yawFilter.yaw;
    // Rest shoulder joint (before the clavicle moves): shoulder + chest · rest clavicle offset.
    vec3.transformQuat(this.rTmp, this.offV[a.upper], chestQ);
    const sx = p[3 * a.shoulder] + r[R_TMP], sy = p[3 * a.shoulder + 1] + r[R_TMP + 1], sz = p[3 * a.shoulder + 2] + r[R_TMP + 2];

    // Relaxed target and orientation, in the chest's yaw.
    vec3.transformQuat(this.rTmp, AXIS_NEG_Z, chestQ);
    const A = R_ARGS;
    r[A] = sx; r[A + 1] = sy; r[A + 2] = sz; r[A + RH_YAW] = Math.atan2(-r[R_TMP], -r[R_TMP + 2]);
    r[A + RH_LEN1] = l1; r[A + RH_LEN2] = l2; r[A + RH_HEIGHT] = f[F_HEIGHT];
    r[A + RH_ANGLE] = o.relaxForearmAngle; r[A + RH_PITCH] = f[F_RELAX_PITCH];
    relaxedHand(r, R_RELAX_P, r, R_RELAX_Q, a.sign, r, A);

    // Live target and orientation: the controller, or where it was last seen relative to the head and
    // body (so a lost hand neither freezes in the world nor jumps).
    const c = Math.cos(bodyYaw), sn = Math.sin(bodyYaw), ch = Math.cos(0.5 * bodyYaw), sh = Math.sin(0.5 * bodyYaw);
    const hr = 3 * side, hq = 4 * side, head = this.head, S = R_SCRATCH;
    if (this.tracked[side]) {
      const rx = this.live[hr] - head[0], ry = this.live[hr + 1] - head[1], rz = this.live[hr + 2] - head[2];
      // Into the body-yaw frame: rotate by −yaw about Y.
      this.heldRel[hr] = rx * c - rz * sn; this.heldRel[hr + 1] = ry; this.heldRel[hr + 2] = rx * sn + rz * c;
      r[S] = 0; r[S + 1] = -sh; r[S + 2] = 0; r[S + 3] = ch;
      quat.multiply(this.heldQRelV[side], this.rScratchQ, this.handQV[side]);
      r[R_LIVE_P] = this.live[hr]; r[R_LIVE_P + 1] = this.live[hr + 1]; r[R_LIVE_P + 2] = this.live[hr + 2];
      for (let i = 0; i < 4; i++) r[R_LIVE_Q + i] = this.handQ[hq + i];
    } else {
      const x = this.heldRel[hr], z = this.heldRel[hr + 2];
      r[R_LIVE_P] = head[0] + x * c + z * sn; r[R_LIVE_P + 1] = head[1] + this.heldRel[hr + 1]; r[R_LIVE_P + 2] = head[2] - x * sn + z * c;
      r[S] = 0; r[S + 1] = sh; r[S + 2] = 0; r[S + 3] = ch;
      quat.multiply(this.rLiveQ, this.rScratchQ, this.heldQRelV[side]);
    }

    // Blend relaxed → live with the tracked weight (smoothstepped: no velocity jump at either end);
    // orientations by normalised lerp on the shorter arc.
    let w = f[F_TRACK_W + side];
    w = w * w * (3 - 2 * w);
    const tx = r[R_RELAX_P] + (r[R_LIVE_P] - r[R_RELAX_P]) * w;
    const ty = r[R_RELAX_P + 1] + (r[R_LIVE_P + 1] - r[R_RELAX_P + 1]) * w;
    const tz = r[R_RELAX_P + 2] + (r[R_LIVE_P + 2] - r[R_RELAX_P + 2]) * w;
    let dot = 0;
    for (let i = 0; i < 4; i++) dot += r[R_RELAX_Q + i] * r[R_LIVE_Q + i];
    const wl = dot < 0 ? -w : w;
    let ql = 0;
    for (let i = 0; i < 4; i++) { const v = r[R_RELAX_Q + i] * (1 - w) + r[R_LIVE_Q + i] * wl; r[R_HAND_Q + i] = v; ql += v * v; }
    ql = ql > 1e-12 ? 1 / Math.sqrt(ql) : 0;
    for (let i = 0; i < 4; i++) { r[R_HAND_Q + i] *= ql; this.handQuats[hq + i] = r[R_HAND_Q + i]; }
    if (ql === 0) { r[R_HAND_Q + 3] = 1; this.handQuats[hq + 3] = 1; }

    // Clavicle, then the shoulder joint it carries.
    r[A] = tx - sx; r[A + 1] = ty - sy; r[A + 2] = tz - sz; r[A + CL_REACH] = l1 + l2;
    r[A + CL_MAX_LIFT] = o.maxClavicleLift; r[A + CL_MAX_REACH] = o.maxClavicleReach;
    clavicleRotation(this.rClavQ, a.sign, chestQ, r, A, this.rScratch);
    vec3.transformQuat(this.rTmp, this.offV[a.upper], this.rClavQ);
    const ux = p[3 * a.shoulder] + r[R_TMP], uy = p[3 * a.shoulder + 1] + r[R_TMP + 1], uz = p[3 * a.shoulder + 2] + r[R_TMP + 2];
    p[3 * a.upper] = ux; p[3 * a.upper + 1] = uy; p[3 * a.upper + 2] = uz;

    // Elbow pole from the chest and the hand's orientation, then the two-bone arm.
    let dx = tx - ux, dy = ty - uy, dz = tz - uz;
    const dl = Math.sqrt(dx * dx + dy * dy + dz * dz);
    if (dl > 1e-9) { dx /= dl; dy /= dl; dz /= dl; } else { dx = 0; dy = -1; dz = 0; }
    r[A] = dx; r[A + 1] = dy; r[A + 2] = dz; r[A + EH_WEIGHT] = o.controllerElbowWeight * w;
    const tb = R_TB;
    elbowHint(this.rPole, a.sign, chestQ, r, A, this.rHandQ, this.forearmAxis);
    r[tb] = tx; r[tb + 1] = ty; r[tb + 2] = tz; r[tb + 6] = l1; r[tb + 7] = l2;
    twoBone(p, a.upper, a.lower, a.hand, r, tb);
  }

  // ------------------------------------------------------------------------------------------ output

  private write(out: Float32Array): void {
    const p = this.p, hx = p[3 * J.head], hy = p[3 * J.head + 1], hz = p[3 * J.head + 2];
    const lim = MAX_JOINT_DISTANCE * MAX_JOINT_DISTANCE;
    let ok = true;
    for (let j = 0; j < JOINT_COUNT && ok; j++) {
      const dx = p[3 * j] - hx, dy = p[3 * j + 1] - hy, dz = p[3 * j + 2] - hz;
      ok = dx * dx + dy * dy + dz * dz <= lim; // false for NaN
    }
    if (!ok) {
      this.state.guardTrips++;
      const rest = this.rest, rx = rest[3 * J.head], ry = rest[3 * J.head + 1], rz = rest[3 * J.head + 2];
      for (let j = 0; j < JOINT_COUNT; j++) {
        p[3 * j] = hx + rest[3 * j] - rx; p[3 * j + 1] = hy + rest[3 * j + 1] - ry; p[3 * j + 2] = hz + rest[3 * j + 2] - rz;
      }
    }
    for (let i = 0; i < POSE_FLOATS; i++) out[i] = p[i];
  }
}

// ------------------------------------------------------------------------------------------ priming

/**
 * Why: V8 compiles code that never ran as a deoptimisation point. Without priming, the first heel lift at
 * its limit, teleport, tracking loss or garbage frame of a session deoptimises solve() mid-session, and
 * until it is re-optimised (tens to hundreds of ms of background compiling on a busy device) every frame
 * runs interpreted and allocates. So the first IkSolver of a process runs a ~100-frame script that
 * visits those paths on a private instance (≈ 10 ms, interpreted), before anything is optimised.
 * Only type feedback is shared (per function, not per instance); no state is.
 */
let primed = false;
const PRIME_SCENES = 24;
const PRIME_FRAMES_PER_SCENE = 4;

function primeOnce(): void {
  if (primed) return;
  primed = true;
  const s = new IkSolver(), f = createInputFrame(), out = new Float32Array(POSE_FLOATS);
  for (let i = 0; i < PRIME_SCENES * PRIME_FRAMES_PER_SCENE; i++) {
    primeFrame(Math.floor(i / PRIME_FRAMES_PER_SCENE), i % PRIME_FRAMES_PER_SCENE, i, f);
    s.solve(f, out);
    if (i % (4 * PRIME_FRAMES_PER_SCENE) === 4 * PRIME_FRAMES_PER_SCENE - 1) s.reset();
  }
}

/** Scene `scene`, frame k of it (global frame i): standing, stepping, turning, crouching, tiptoe, garbage … */
function primeFrame(scene: number, k: number, i: number, f: Float64Array): void {
  const y = 0.89 * 1.7, c = k / PRIME_FRAMES_PER_SCENE;
  f[IN_TIME] = i / 10; // 10 Hz: steps start and land within a scene or two
  f[IN_HEAD_POS] = 0; f[IN_HEAD_POS + 1] = y; f[IN_HEAD_POS + 2] = 0;
  f[IN_HEAD_QUAT] = 0; f[IN_HEAD_QUAT + 1] = 0; f[IN_HEAD_QUAT + 2] = 0; f[IN_HEAD_QUAT + 3] = 1;
  f[IN_LEFT_POS] = -0.25; f[IN_LEFT_POS + 1] = 1.1; f[IN_LEFT_POS + 2] = -0.3;
  f[IN_RIGHT_POS] = 0.25; f[IN_RIGHT_POS + 1] = 1.1; f[IN_RIGHT_POS + 2] = -0.3;
  for (const q of [IN_LEFT_QUAT, IN_RIGHT_QUAT]) { f[q] = 0.5; f[q + 1] = 0; f[q + 2] = 0; f[q + 3] = 0.866; }
  f[IN_LEFT_TRACKED] = 1; f[IN_RIGHT_TRACKED] = 1;
  switch (scene % PRIME_SCENES) {
    case 1: f[IN_HEAD_POS] = 0.6 * c; break; // walk sideways: steps
    case 2: f[IN_HEAD_QUAT + 1] = Math.sin(1.5 * c); f[IN_HEAD_QUAT + 3] = Math.cos(1.5 * c); break; // turn round (to 129°)
    case 3: f[IN_HEAD_POS + 1] = y + 0.3; break; // tiptoe beyond the heel limit
    case 4: f[IN_HEAD_POS + 1] = y + 1.2; break; // far out of reach of the floor
    case 5: f[IN_HEAD_POS + 1] = 0.3 * (1 - c); break; // crouch to the floor
    case 6: f[IN_HEAD_QUAT] = 0.95; f[IN_HEAD_QUAT + 3] = 0.31; break; // upside down
    case 7: f[IN_LEFT_TRACKED] = 0; f[IN_RIGHT_TRACKED] = k < 2 ? 0 : 1; break; // lost, then found
    case 8: f[IN_LEFT_POS + 2] = -1.5; f[IN_RIGHT_POS] = 4; break; // out of reach; a glitch
    case 9: f[IN_LEFT_POS + 1] = 2.1; f[IN_RIGHT_POS + 2] = -0.6; break; // overhead; far forward
    case 10: f[IN_LEFT_POS] = 0.3; f[IN_RIGHT_POS] = -0.3; f[IN_LEFT_POS + 2] = 0.2; break; // crossed, behind
    case 11: f[IN_HEAD_POS] = 5; f[IN_HEAD_POS + 2] = -3; break; // teleport
    case 12: case 18: case 19: f[(7 * k + scene) % 24] = k % 3 === 0 ? NaN : k % 3 === 1 ? Infinity : -1e30; break; // garbage
    case 13: f[IN_TIME] = k % 2 ? NaN : -1; break; // broken clock
    case 14: f[IN_TIME] = i + k; break; // 1 s gaps
    case 15: f[IN_LEFT_QUAT + 3] = 0; f[IN_LEFT_QUAT] = 0; f[IN_RIGHT_TRACKED] = NaN; break; // zero quaternion, NaN flag
    case 16: f[IN_LEFT_POS] = 0; f[IN_LEFT_POS + 1] = y - 0.14; f[IN_LEFT_POS + 2] = 0; break; // hand on the shoulder
    case 17: f[IN_HEAD_POS + 2] = -1.2 * c; f[IN_HEAD_POS + 1] = y - 0.5 * c; break; // lunge forward and down
    // Clamped smoothsteps must also see values strictly between their ends, or V8 speculates integers
    // (a clamp yields the literals 0 and 1) and deoptimises on the first fraction:
    case 20: // hands just above the shoulders, close together: partial clavicle lift, partial hands trust
      f[IN_LEFT_POS] = -0.05; f[IN_LEFT_POS + 1] = 1.5; f[IN_LEFT_POS + 2] = -0.1;
      f[IN_RIGHT_POS] = 0.05; f[IN_RIGHT_POS + 1] = 1.5; f[IN_RIGHT_POS + 2] = -0.1;
      break;
    case 21: // both hands off to the left (≈ 84° from the head's heading): partial hands weight
      f[IN_LEFT_POS] = -0.5; f[IN_LEFT_POS + 2] = 0.1; f[IN_RIGHT_POS] = -0.5; f[IN_RIGHT_POS + 2] = -0.3;
      break;
    default: break; // standing
  }
}
