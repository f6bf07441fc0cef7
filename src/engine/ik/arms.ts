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
import { qfromAxisAngle, qfromYaw, qmul, qrotateXYZ, smoothstep } from './math.ts';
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

/**
 * Writes the elbow pole direction (unit, world) for one arm to out[o..o+2].
 * side: −1 left, +1 right. chestQ: chest rotation. (dx, dy, dz): unit direction shoulder → hand target.
 * handQ: the hand's (controller's) orientation; controllerWeight: share of it in the pole (0 to ignore).
 */
export function elbowHint(
  out: FloatArray, o: number, side: number, chestQ: FloatArray, cqo: number,
  dx: number, dy: number, dz: number,
  handQ: FloatArray, hqo: number, forearmAxis: readonly [number, number, number], controllerWeight: number,
): void {
  // Chest axes: right R, up U, forward F (= −Z at rest).
  qrotateXYZ(out, o, chestQ, cqo, 0, 1, 0);
  const Ux = out[o], Uy = out[o + 1], Uz = out[o + 2];
  qrotateXYZ(out, o, chestQ, cqo, 1, 0, 0);
  const Rx = out[o], Ry = out[o + 1], Rz = out[o + 2];
  qrotateXYZ(out, o, chestQ, cqo, 0, 0, -1);
  const Fx = out[o], Fy = out[o + 1], Fz = out[o + 2];
  const low = smoothstep(0, 1, -(dx * Ux + dy * Uy + dz * Uz));
  const wOut = 0.5 * side, wDown = 1 - 0.4 * low, wBack = 0.3 + 0.9 * low;
  let px = Rx * wOut - Ux * wDown - Fx * wBack;
  let py = Ry * wOut - Uy * wDown - Fy * wBack;
  let pz = Rz * wOut - Uz * wDown - Fz * wBack;
  const pl = Math.hypot(px, py, pz);
  px /= pl; py /= pl; pz /= pl;
  if (controllerWeight > 0) {
    qrotateXYZ(out, o, handQ, hqo, forearmAxis[0], forearmAxis[1], forearmAxis[2]);
    const k = 1 - controllerWeight;
    px = px * k + out[o] * controllerWeight;
    py = py * k + out[o + 1] * controllerWeight;
    pz = pz * k + out[o + 2] * controllerWeight;
  }
  out[o] = px; out[o + 1] = py; out[o + 2] = pz;
}

/**
 * Writes the clavicle's world rotation to outQ[qo..]: the chest rotation, then a lift about the chest's
 * forward axis and a protraction about its up axis, from the hand target relative to the rest shoulder
 * joint (relX/Y/Z, world) over the arm's reach. side: −1 left, +1 right. scratch: ≥ 8 floats.
 */
export function clavicleRotation(
  outQ: FloatArray, qo: number, side: number, chestQ: FloatArray, cqo: number,
  relX: number, relY: number, relZ: number, reach: number, opts: ArmOptions, scratch: FloatArray,
): void {
  qrotateXYZ(scratch, 0, chestQ, cqo, 0, 1, 0);
  const Ux = scratch[0], Uy = scratch[1], Uz = scratch[2];
  qrotateXYZ(scratch, 0, chestQ, cqo, 0, 0, -1);
  const Fx = scratch[0], Fy = scratch[1], Fz = scratch[2];
  const up = (relX * Ux + relY * Uy + relZ * Uz) / reach;
  const fwd = (relX * Fx + relY * Fy + relZ * Fz) / reach;
  const lift = opts.maxClavicleLift * smoothstep(0, 0.8, up);
  const prot = opts.maxClavicleReach * smoothstep(0.3, 1.0, fwd);
  // Left clavicle points −R: +angle about F lifts it, −angle about U brings it forward; mirrored on the right.
  qfromAxisAngle(scratch, 0, Fx, Fy, Fz, -side * lift);
  qmul(outQ, qo, scratch, 0, chestQ, cqo);
  qfromAxisAngle(scratch, 0, Ux, Uy, Uz, side * prot);
  qmul(outQ, qo, scratch, 0, outQ, qo);
}

/**
 * The relaxed hand of an untracked controller: position (outP[po..]) and orientation (outQ[qo..]).
 * (sx, sy, sz): the shoulder joint; yaw: the chest's yaw (the arm hangs with gravity, turned with the
 * chest); len1, len2: upper arm and forearm; height: body height; relaxPitch: the controller's pitch
 * about the chest's right axis that lines its forearm axis up with the relaxed forearm.
 */
export function relaxedHand(
  outP: FloatArray, po: number, outQ: FloatArray, qo: number, side: number,
  sx: number, sy: number, sz: number, yaw: number,
  len1: number, len2: number, height: number, opts: ArmOptions, relaxPitch: number, scratch: FloatArray,
): void {
  const c = Math.cos(yaw), s = Math.sin(yaw);
  const rx = c, rz = -s, fx = -s, fz = -c; // right and forward of the yaw frame
  const a = opts.relaxForearmAngle;
  const out = side * 0.02 * height, down = len1 + len2 * Math.cos(a), fwd = len2 * Math.sin(a) - 0.02 * height;
  outP[po] = sx + rx * out + fx * fwd;
  outP[po + 1] = sy - down;
  outP[po + 2] = sz + rz * out + fz * fwd;
  qfromYaw(scratch, 0, yaw);
  qfromAxisAngle(scratch, 4, 1, 0, 0, relaxPitch);
  qmul(outQ, qo, scratch, 0, scratch, 4);
}

/**
 * The relaxed controller pitch: rotation about +X taking `forearmAxis` to the relaxed forearm direction
 * (wrist → elbow: up and back by relaxForearmAngle from vertical).
 */
export function relaxPitchFor(opts: ArmOptions): number {
  const [, ay, az] = opts.forearmAxis;
  return Math.atan2(Math.sin(opts.relaxForearmAngle), Math.cos(opts.relaxForearmAngle)) - Math.atan2(az, ay);
}
