// Bone lengths and the rest pose of the canonical skeleton for a given body (height, arm span).
//
// One table of human proportions (fractions of standing height, after Drillis & Contini / Winter's
// anthropometric segment table, rounded and adjusted so the arm span defaults to 1.0 × height) defines
// the rest pose; bone lengths are the distances between its joints. The IK baseline, the accentuation
// engine's retargeting and the app's renderer all take their lengths from here so the avatars match.
//
// Rest pose: standing straight, T-pose (arms horizontal, palms down), facing −Z, Y up, feet on the
// floor (y = 0) under the hip joints, the pelvis centred on x = z = 0. The avatar's left is −X.
//
// Arm span is fingertip to fingertip in the T-pose. The fingertips are not joints: the wrist-to-fingertip
// length (HAND_TIP) is only used to make the span exact. A measured span scales the upper arm, forearm and
// hand together (the shoulders stay height-proportional), so restPose's span equals body.armSpan exactly.
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../skeleton.ts';
import type { BodyCalibration } from '../types.ts';
import type { FloatArray } from './math.ts';

/**
 * Rest positions of the left side and the midline, as fractions of height: [x, y, z] (right = mirrored x).
 * Arm joints beyond the shoulder are not listed; they follow from the segment lengths below.
 */
export const PROPORTIONS = {
  hips: [0, 0.565, 0], // centre of the pelvis, a little above the hip joints
  spine: [0, 0.64, 0], // lumbar spine
  chest: [0, 0.735, 0], // thoracic spine
  neck: [0, 0.83, 0], // base of the neck (C7)
  head: [0, 0.89, 0], // base of the skull; the crown is 0.11 H above (≈ 0.19 m for 1.7 m, as the app assumes)
  leftShoulder: [-0.02, 0.815, 0], // sternoclavicular end of the clavicle
  leftUpperArm: [-0.1, 0.81, 0], // glenohumeral joint: shoulders 0.2 H apart
  leftUpperLeg: [-0.053, 0.53, 0], // hip joint (greater trochanter height)
  leftLowerLeg: [-0.053, 0.285, 0], // knee
  leftFoot: [-0.053, 0.039, 0], // ankle
  leftToes: [-0.053, 0.012, -0.075], // ball of the foot
} as const;

/** Nominal arm segments, fractions of height: shoulder→elbow, elbow→wrist, wrist→fingertip. */
export const UPPER_ARM = 0.165;
export const FOREARM = 0.14;
export const HAND_TIP = 0.095;
/** Default arm span / height: 2 · (0.1 + 0.165 + 0.14 + 0.095) = 1.0. */
export const DEFAULT_SPAN_RATIO = 2 * (-PROPORTIONS.leftUpperArm[0] + UPPER_ARM + FOREARM + HAND_TIP);

/** Heights outside this are treated as calibration errors and clamped (metres). */
export const MIN_HEIGHT = 0.9;
export const MAX_HEIGHT = 2.4;
/** Arm span / height is clamped to this range (humans are ≈ 0.95–1.08). */
export const MIN_SPAN_RATIO = 0.85;
export const MAX_SPAN_RATIO = 1.2;

/** A body with every field resolved: finite, clamped, arm span derived when 0. */
export interface ResolvedBody {
  height: number;
  armSpan: number;
  /** Factor on the nominal arm segments (1 for the default span). */
  armScale: number;
}

/** Resolves a calibration: default height 1.7 m when missing, span 1.0 × height when 0, both clamped. */
export function resolveBody(body: BodyCalibration | null | undefined): ResolvedBody {
  let height = body && Number.isFinite(body.height) && body.height > 0 ? body.height : 1.7;
  height = Math.min(MAX_HEIGHT, Math.max(MIN_HEIGHT, height));
  let span = body && Number.isFinite(body.armSpan) && body.armSpan > 0 ? body.armSpan : DEFAULT_SPAN_RATIO * height;
  span = Math.min(MAX_SPAN_RATIO * height, Math.max(MIN_SPAN_RATIO * height, span));
  const shoulderHalf = -PROPORTIONS.leftUpperArm[0] * height;
  const armScale = (span / 2 - shoulderHalf) / ((UPPER_ARM + FOREARM + HAND_TIP) * height);
  return { height, armSpan: span, armScale };
}

function put(out: FloatArray, j: number, x: number, y: number, z: number): void {
  out[3 * j] = x; out[3 * j + 1] = y; out[3 * j + 2] = z;
}

function putMirrored(out: FloatArray, left: number, right: number, p: readonly number[], h: number): void {
  put(out, left, p[0] * h, p[1] * h, p[2] * h);
  put(out, right, -p[0] * h, p[1] * h, p[2] * h);
}

/**
 * Writes the rest pose (world joint positions, POSE_FLOATS floats) for a body: T-pose, facing −Z,
 * feet on the floor. Returns `out`.
 */
export function restPose<T extends FloatArray>(body: BodyCalibration | null | undefined, out: T): T {
  const { height: h, armScale: k } = resolveBody(body);
  const P = PROPORTIONS;
  put(out, J.hips, 0, P.hips[1] * h, 0);
  put(out, J.spine, 0, P.spine[1] * h, 0);
  put(out, J.chest, 0, P.chest[1] * h, 0);
  put(out, J.neck, 0, P.neck[1] * h, 0);
  put(out, J.head, 0, P.head[1] * h, 0);
  putMirrored(out, J.leftShoulder, J.rightShoulder, P.leftShoulder, h);
  putMirrored(out, J.leftUpperArm, J.rightUpperArm, P.leftUpperArm, h);
  const sx = P.leftUpperArm[0] * h, sy = P.leftUpperArm[1] * h;
  putMirrored(out, J.leftLowerArm, J.rightLowerArm, [sx / h - UPPER_ARM * k, sy / h, 0], h);
  putMirrored(out, J.leftHand, J.rightHand, [sx / h - (UPPER_ARM + FOREARM) * k, sy / h, 0], h);
  putMirrored(out, J.leftUpperLeg, J.rightUpperLeg, P.leftUpperLeg, h);
  putMirrored(out, J.leftLowerLeg, J.rightLowerLeg, P.leftLowerLeg, h);
  putMirrored(out, J.leftFoot, J.rightFoot, P.leftFoot, h);
  putMirrored(out, J.leftToes, J.rightToes, P.leftToes, h);
  return out;
}

/**
 * Writes each joint's rest offset from its parent (POSE_FLOATS floats; the root's is its rest position).
 * Returns `out`.
 */
export function restOffsets<T extends FloatArray>(body: BodyCalibration | null | undefined, out: T): T {
  const rest = restPose(body, new Float64Array(POSE_FLOATS));
  for (let j = 0; j < JOINT_COUNT; j++) {
    const p = PARENTS[j];
    for (let c = 0; c < 3; c++) out[3 * j + c] = p < 0 ? rest[3 * j + c] : rest[3 * j + c] - rest[3 * p + c];
  }
  return out;
}

/**
 * Length of each joint's bone from its parent (JOINT_COUNT floats, 0 for the root), in metres.
 * Pass `out` to reuse an array (Float32Array or Float64Array).
 */
export function boneLengthsForBody(body: BodyCalibration | null | undefined): Float32Array;
export function boneLengthsForBody<T extends FloatArray>(body: BodyCalibration | null | undefined, out: T): T;
export function boneLengthsForBody(body: BodyCalibration | null | undefined, out?: FloatArray): FloatArray {
  const o = out ?? new Float32Array(JOINT_COUNT);
  const off = restOffsets(body, new Float64Array(POSE_FLOATS));
  for (let j = 0; j < JOINT_COUNT; j++) {
    o[j] = PARENTS[j] < 0 ? 0 : Math.hypot(off[3 * j], off[3 * j + 1], off[3 * j + 2]);
  }
  return o;
}

/** Head joint (base of the skull) height above the floor when standing straight. */
export function standingHeadHeight(body: BodyCalibration | null | undefined): number {
  return PROPORTIONS.head[1] * resolveBody(body).height;
}

/** Wrist to fingertip for this body (the part of the arm span that is not a bone), metres. */
export function handTipLength(body: BodyCalibration | null | undefined): number {
  const r = resolveBody(body);
  return HAND_TIP * r.armScale * r.height;
}

/**
 * Rest offsets (as restOffsets) with the table's bone directions but the given bone lengths (metres,
 * JOINT_COUNT values, parent → joint): a skeleton in another source's proportions — a motion database's,
 * as the evaluation's fair IK baseline is set up (IkSolver.setProportions). The root keeps the table's
 * rest position; restPoseFromOffsets puts the feet on the floor.
 */
export function restOffsetsWithLengths<T extends FloatArray>(body: BodyCalibration | null | undefined, lengths: ArrayLike<number>, out: T): T {
  restOffsets(body, out);
  for (let j = 1; j < JOINT_COUNT; j++) {
    const x = out[3 * j], y = out[3 * j + 1], z = out[3 * j + 2];
    const l = Math.sqrt(x * x + y * y + z * z);
    const k = l > 1e-9 ? lengths[j] / l : 0;
    out[3 * j] = x * k; out[3 * j + 1] = y * k; out[3 * j + 2] = z * k;
  }
  return out;
}

/**
 * The rest pose (world joint positions) of a set of rest offsets, the root at x = z = 0 and raised so the
 * ankles stand `ankleY` above the floor. Returns `out`.
 */
export function restPoseFromOffsets<T extends FloatArray>(offsets: ArrayLike<number>, ankleY: number, out: T): T {
  for (let j = 0; j < JOINT_COUNT; j++) {
    const p = PARENTS[j];
    for (let c = 0; c < 3; c++) out[3 * j + c] = p < 0 ? 0 : out[3 * p + c] + offsets[3 * j + c];
  }
  const lift = ankleY - 0.5 * (out[3 * J.leftFoot + 1] + out[3 * J.rightFoot + 1]);
  for (let j = 0; j < JOINT_COUNT; j++) out[3 * j + 1] += lift;
  return out;
}
