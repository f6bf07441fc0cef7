// Arm helpers for the IK baseline: where the elbow bends, how the clavicle lifts, and where an untracked
// hand rests. The arm itself is solveTwoBone (two-bone.ts) from the upper arm to the wrist target.
//
// Elbow hint (a pole direction, in the chest's frame so it bends with the torso):
//   out + down + a little back — elbows down and out, as people hold their arms. As the hand drops below
//   the shoulder the pole swings back (a hand at the hip has its elbow behind, not beside it). Every term
//   changes smoothly with the shoulder → hand direction and the pole never points along the arm for hands
//   in front, across the body, overhead or at the sides, so the elbow does not flip when the hand crosses
//   the body. A share of the pole comes from the controller: the forearm runs from the wrist along a fixed
//   axis of the controller's frame, so twisting the controller swings the elbow like a real wrist does.
// Clavicle: raising the hand above the shoulder lifts the shoulder joint, reaching far forward protracts
// it (VRIK's shoulder rotation); rotations of the clavicle bone, so its length stays exact.
// Untracked hand: a relaxed "holding" pose relative to the chest: upper arm hanging, forearm tilted
// forward, the controller pointing forward and down.
import { quat, vec3 } from 'gl-matrix';
import { AXIS_NEG_Z, AXIS_X, AXIS_Y } from './math.ts';
import type { FloatArray } from './math.ts';

const DEG = Math.PI / 180;

export interface ArmOptions {
  /** Share of the elbow pole that comes from the controller's orientation (0…1). */
  controllerElbowWeight: number;
  /** Wrist → elbow direction in the controller's frame (the app's grip space: +Y towards the wrist, +Z back). */
  forearmAxis: readonly [number, number, number];
  /** Largest clavicle lift (hand overhead) and protraction (hand far forward), radians. */
  maxClavicleLift: number;
  maxClavicleReach: number;
  /** Forearm's forward tilt in the relaxed pose, radians from hanging straight down. */
  relaxForearmAngle: number;
}

export const DEFAULT_ARM: ArmOptions = {
  controllerElbowWeight: 0.25,
  // The app's GRIP_TO_WRIST (0, 0.035, 0.055) normalised: the forearm continues that way from the wrist.
  forearmAxis: [0, 0.537, 0.844],
  maxClavicleLift: 25 * DEG,
  maxClavicleReach: 15 * DEG,
  relaxForearmAngle: 40 * DEG,
};

/** Layout of elbowHint()'s argument array: unit shoulder → hand direction, then the controller's share. */
export const EH_DX = 0, EH_DY = 1, EH_DZ = 2, EH_WEIGHT = 3;

/**
 * Writes the elbow pole direction (world; a direction from the shoulder joint) for one arm to out[0..2].
 * side: −1 left, +1 right. chestQ: chest rotation. args[ao..] (EH_*): the unit direction shoulder →
 * hand target and the share of the controller in the pole (0 to ignore it). handQ: the hand's
 * (controller's) orientation; axis[0..2]: the wrist → elbow direction in the controller's frame.
 * (gl-matrix style: small arrays, callers pass views of their packed registers made once.)
 */
export function elbowHint(
  out: FloatArray, side: number, chestQ: FloatArray, args: FloatArray, ao: number, handQ: FloatArray, axis: FloatArray,
): void {
  const o = 0;
  // Chest axes: right R, up U, forward F (= −Z at rest).
  vec3.transformQuat(out, AXIS_Y, chestQ);
  const Ux = out[o], Uy = out[o + 1], Uz = out[o + 2];
  vec3.transformQuat(out, AXIS_X, chestQ);
  const Rx = out[o], Ry = out[o + 1], Rz = out[o + 2];
  vec3.transformQuat(out, AXIS_NEG_Z, chestQ);
  const Fx = out[o], Fy = out[o + 1], Fz = out[o + 2];
  let low = -(args[ao] * Ux + args[ao + 1] * Uy + args[ao + 2] * Uz);
  low = low < 0 ? 0 : low > 1 ? 1 : low;
  low = low * low * (3 - 2 * low);
  const wOut = 0.5 * side, wDown = 1 - 0.4 * low, wBack = 0.3 + 0.9 * low;
  let px = Rx * wOut - Ux * wDown - Fx * wBack;
  let py = Ry * wOut - Uy * wDown - Fy * wBack;
  let pz = Rz * wOut - Uz * wDown - Fz * wBack;
  const pl = Math.sqrt(px * px + py * py + pz * pz);
  px /= pl; py /= pl; pz /= pl;
  const w = args[ao + EH_WEIGHT];
  if (w > 0) {
    vec3.transformQuat(out, axis, handQ);
    const k = 1 - w;
    px = px * k + out[o] * w; py = py * k + out[o + 1] * w; pz = pz * k + out[o + 2] * w;
  }
  out[o] = px; out[o + 1] = py; out[o + 2] = pz;
}

/** Layout of clavicleRotation()'s argument array. */
export const CL_RX = 0, CL_RY = 1, CL_RZ = 2, CL_REACH = 3, CL_MAX_LIFT = 4, CL_MAX_REACH = 5;

/**
 * Writes the clavicle's world rotation to outQ: the chest rotation, then a lift about the chest's
 * forward axis and a protraction about its up axis. args[ao..] (CL_*): the hand target relative to the
 * rest shoulder joint (world), the arm's reach, the largest lift and protraction (radians).
 * side: −1 left, +1 right. scratch: ≥ 4 floats, not aliasing outQ.
 */
export function clavicleRotation(
  outQ: FloatArray, side: number, chestQ: FloatArray, args: FloatArray, ao: number, scratch: FloatArray,
): void {
  vec3.transformQuat(scratch, AXIS_Y, chestQ);
  const Ux = scratch[0], Uy = scratch[1], Uz = scratch[2];
  vec3.transformQuat(scratch, AXIS_NEG_Z, chestQ);
  const Fx = scratch[0], Fy = scratch[1], Fz = scratch[2];
  const rx = args[ao], ry = args[ao + 1], rz = args[ao + 2], reach = args[ao + CL_REACH];
  let up = (rx * Ux + ry * Uy + rz * Uz) / reach / 0.8;
  up = up < 0 ? 0 : up > 1 ? 1 : up;
  let fwd = ((rx * Fx + ry * Fy + rz * Fz) / reach - 0.3) / 0.7;
  fwd = fwd < 0 ? 0 : fwd > 1 ? 1 : fwd;
  const lift = args[ao + CL_MAX_LIFT] * up * up * (3 - 2 * up);
  const prot = args[ao + CL_MAX_REACH] * fwd * fwd * (3 - 2 * fwd);
  // Left clavicle points −R: +angle about F lifts it, −angle about U brings it forward; mirrored on the right.
  let h = -0.5 * side * lift, sn = Math.sin(h);
  scratch[0] = Fx * sn; scratch[1] = Fy * sn; scratch[2] = Fz * sn; scratch[3] = Math.cos(h);
  quat.multiply(outQ, scratch, chestQ);
  h = 0.5 * side * prot; sn = Math.sin(h);
  scratch[0] = Ux * sn; scratch[1] = Uy * sn; scratch[2] = Uz * sn; scratch[3] = Math.cos(h);
  quat.multiply(outQ, scratch, outQ);
}

/** Layout of relaxedHand()'s argument array. */
export const RH_SX = 0, RH_SY = 1, RH_SZ = 2, RH_YAW = 3, RH_LEN1 = 4, RH_LEN2 = 5, RH_HEIGHT = 6,
  RH_ANGLE = 7, RH_PITCH = 8;

/**
 * The relaxed hand of an untracked controller: position (outP[po..]) and orientation (outQ[qo..]).
 * args[ao..] (RH_*): the shoulder joint; the chest's yaw (the arm hangs with gravity, turned with the
 * chest); upper arm and forearm lengths; body height; the forearm's forward tilt; the controller's pitch
 * about the chest's right axis that lines its forearm axis up with the relaxed forearm (relaxPitchFor).
 */
export function relaxedHand(
  outP: FloatArray, po: number, outQ: FloatArray, qo: number, side: number, args: FloatArray, ao: number,
): void {
  const yaw = args[ao + RH_YAW], len1 = args[ao + RH_LEN1], len2 = args[ao + RH_LEN2];
  const height = args[ao + RH_HEIGHT], a = args[ao + RH_ANGLE];
  const c = Math.cos(yaw), s = Math.sin(yaw);
  const rx = c, rz = -s, fx = -s, fz = -c; // right and forward of the yaw frame
  const out = side * 0.02 * height, down = len1 + len2 * Math.cos(a), fwd = len2 * Math.sin(a) - 0.02 * height;
  outP[po] = args[ao] + rx * out + fx * fwd;
  outP[po + 1] = args[ao + 1] - down;
  outP[po + 2] = args[ao + 2] + rz * out + fz * fwd;
  // yaw(ψ) · rotX(pitch), multiplied out.
  const hy = 0.5 * yaw, hp = 0.5 * args[ao + RH_PITCH];
  const cy = Math.cos(hy), sy = Math.sin(hy), cp = Math.cos(hp), sp = Math.sin(hp);
  outQ[qo] = cy * sp; outQ[qo + 1] = sy * cp; outQ[qo + 2] = -sy * sp; outQ[qo + 3] = cy * cp;
}

/**
 * The relaxed controller pitch: rotation about +X taking `forearmAxis` to the relaxed forearm direction
 * (wrist → elbow: up and back by relaxForearmAngle from vertical).
 */
export function relaxPitchFor(opts: ArmOptions): number {
  const [, ay, az] = opts.forearmAxis;
  return opts.relaxForearmAngle - Math.atan2(az, ay);
}
