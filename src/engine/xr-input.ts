// XR poses → the engine's input frame (src/engine/types.ts, Float64Array(INPUT_FLOATS)).
//
// The solvers and the motion databases speak in skeleton joints, not in devices: the database's
// "head" is the base of the skull and its "hand" is the wrist (docs/motiondb-format.md, Coordinates).
// So the headset's viewer pose (the point between the eyes) and the controllers' poses are moved
// onto those joints here, once, before anything else sees them. The offsets are fixed, in each
// device's own frame, and documented in docs/app.md:
//
//   head joint  = eyes  + R_head · (0, −0.09, +0.08)   9 cm down, 8 cm back (base of the skull)
//   wrist       = grip  + R_grip · (0, +0.035, +0.055) ≈ 6.5 cm behind the fist, along the forearm
//   wrist       = ray   + R_ray  · (0, −0.03, +0.11)   when the browser gives no grip space
//   wrist       = the hand-tracking 'wrist' joint, as is, when the input source is a tracked hand
//
// WebXR's grip space has its origin at the centroid of the closed fist, −Z along the controller's
// handle towards the thumb, +X out of the palm's back (right hand) and +Y towards the wrist. The
// wrist therefore sits behind and "above" the fist in that frame; for IWER's Quest Touch Plus the
// grip offset puts that point 11.3 cm behind and 3 cm below the target-ray origin, which is also
// the target-ray fallback above.
//
// The hand's orientation in the input frame is always the grip frame's (the IK's elbow hint reads
// the forearm direction in it): a target-ray pose is turned by RAY_TO_GRIP_PITCH about its X axis
// (IWER's Quest Touch grip offset is 45°), a hand-tracking wrist joint (−Z to the fingers, +Z up the
// forearm) by WRIST_TO_GRIP_PITCH, so its forearm axis lands on the grip frame's (0, 0.537, 0.844).
//
// This module is plain math (no three.js, no DOM) so the same code runs in the page and in Node: the app
// converts every XR frame with it, and the evaluation's device model (eval/device.ts) builds the poses a
// headset would report by the exact inverses below and converts them back through writeHead/writeHand.
import {
  IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_QUAT,
  IN_RIGHT_TRACKED, IN_TIME,
} from './types.ts';

/** Eyes → base of the skull, in the head's frame (x right, y up, −z forward). Metres. */
export const EYES_TO_HEAD_JOINT: readonly [number, number, number] = [0, -0.09, 0.08];
/** Grip (fist centroid) → wrist, in the grip frame. Metres. */
export const GRIP_TO_WRIST: readonly [number, number, number] = [0, 0.035, 0.055];
/** Target-ray origin → wrist, in the target-ray frame, for input sources with no grip space. Metres. */
export const RAY_TO_WRIST: readonly [number, number, number] = [0, -0.03, 0.11];
/** Rotation about X taking a target-ray orientation to the grip's (radians). */
export const RAY_TO_GRIP_PITCH = Math.PI / 4;
/** Rotation about X taking a hand-tracking wrist joint's orientation to the grip's (radians). */
export const WRIST_TO_GRIP_PITCH = Math.atan2(0.035, 0.055);
/** Standing height = head (eye) height above the floor + this (eyes to the crown). Metres. */
export const CROWN_ABOVE_EYES = 0.1;

/** Which of a hand's spaces a pose came from; decides the offset to the wrist. */
export const HandSource = { None: 0, Grip: 1, TargetRay: 2, Joint: 3 } as const;
export type HandSource = (typeof HandSource)[keyof typeof HandSource];

/**
 * Rotates v by the unit quaternion q (x, y, z, w) and adds it to p: out = p + q·v·q⁻¹.
 * out may alias p. Written out so the per-frame path allocates nothing.
 */
export function offsetByQuat(
  out: Float64Array | Float32Array | number[], o: number,
  px: number, py: number, pz: number,
  qx: number, qy: number, qz: number, qw: number,
  vx: number, vy: number, vz: number,
): void {
  // t = 2 · (q.xyz × v); v' = v + w·t + q.xyz × t
  const tx = 2 * (qy * vz - qz * vy);
  const ty = 2 * (qz * vx - qx * vz);
  const tz = 2 * (qx * vy - qy * vx);
  out[o] = px + vx + qw * tx + (qy * tz - qz * ty);
  out[o + 1] = py + vy + qw * ty + (qz * tx - qx * tz);
  out[o + 2] = pz + vz + qw * tz + (qx * ty - qy * tx);
}

/** Minimal structural view of a WebXR rigid transform, so Node tests can pass plain objects. */
export interface PoseLike {
  transform: {
    position: { x: number; y: number; z: number };
    orientation: { x: number; y: number; z: number; w: number };
  };
  emulatedPosition?: boolean;
}

/** Writes the time (seconds) and the head joint from the viewer pose. */
export function writeHead(frame: Float64Array, timeSeconds: number, viewer: PoseLike): void {
  const p = viewer.transform.position, q = viewer.transform.orientation;
  frame[IN_TIME] = timeSeconds;
  offsetByQuat(frame, IN_HEAD_POS, p.x, p.y, p.z, q.x, q.y, q.z, q.w,
    EYES_TO_HEAD_JOINT[0], EYES_TO_HEAD_JOINT[1], EYES_TO_HEAD_JOINT[2]);
  frame[IN_HEAD_QUAT] = q.x; frame[IN_HEAD_QUAT + 1] = q.y; frame[IN_HEAD_QUAT + 2] = q.z; frame[IN_HEAD_QUAT + 3] = q.w;
}

/**
 * Writes one hand's wrist from a pose of the given kind, or marks it untracked.
 * An untracked hand keeps its last written position and orientation (the solvers see the flag and
 * decide what to do; the numbers stay finite and plausible rather than jumping to the origin).
 *
 * A pose whose position is only emulated counts as lost when `emulatedMeansLost` is set. The caller
 * sets it once the same input source has delivered a real (non-emulated) pose: that is a Quest
 * controller that lost optical tracking and now reports an IMU-only, drifting position. A source that
 * never reports anything else (a 3DoF controller, or IWER, which marks every pose emulated) is taken
 * as it is, since its emulated position is all the device will ever give.
 */
export function writeHand(
  frame: Float64Array, side: 'left' | 'right', pose: PoseLike | null | undefined, kind: HandSource,
  emulatedMeansLost = true,
): void {
  const posAt = side === 'left' ? IN_LEFT_POS : IN_RIGHT_POS;
  const quatAt = side === 'left' ? IN_LEFT_QUAT : IN_RIGHT_QUAT;
  const flagAt = side === 'left' ? IN_LEFT_TRACKED : IN_RIGHT_TRACKED;
  if (!pose || (pose.emulatedPosition && emulatedMeansLost) || kind === HandSource.None) { frame[flagAt] = 0; return; }
  const p = pose.transform.position, q = pose.transform.orientation;
  if (!Number.isFinite(p.x + p.y + p.z + q.x + q.y + q.z + q.w)) { frame[flagAt] = 0; return; }
  const v = kind === HandSource.Grip ? GRIP_TO_WRIST : kind === HandSource.TargetRay ? RAY_TO_WRIST : null;
  if (v) offsetByQuat(frame, posAt, p.x, p.y, p.z, q.x, q.y, q.z, q.w, v[0], v[1], v[2]);
  else { frame[posAt] = p.x; frame[posAt + 1] = p.y; frame[posAt + 2] = p.z; }
  const pitch = kind === HandSource.TargetRay ? RAY_TO_GRIP_PITCH : kind === HandSource.Joint ? WRIST_TO_GRIP_PITCH : 0;
  if (pitch === 0) {
    frame[quatAt] = q.x; frame[quatAt + 1] = q.y; frame[quatAt + 2] = q.z; frame[quatAt + 3] = q.w;
  } else {
    // q · R_x(pitch)
    const rx = Math.sin(pitch / 2), rw = Math.cos(pitch / 2);
    frame[quatAt] = q.w * rx + q.x * rw;
    frame[quatAt + 1] = q.y * rw + q.z * rx;
    frame[quatAt + 2] = q.z * rw - q.y * rx;
    frame[quatAt + 3] = q.w * rw - q.x * rx;
  }
  frame[flagAt] = 1;
}

/** Standing height from the eye height measured while the user stands straight. */
export function heightFromEyes(eyeY: number): number {
  return eyeY + CROWN_ABOVE_EYES;
}

/** What the Calibrate button sets: heightFromEyes, kept within 1.0–2.3 m (a press while crouching or on a chair). */
export function calibratedHeight(eyeY: number): number {
  return Math.min(2.3, Math.max(1.0, heightFromEyes(eyeY)));
}

/** True when every number of the frame is finite. */
export function frameIsFinite(frame: Float64Array): boolean {
  for (let i = 0; i < frame.length; i++) if (!Number.isFinite(frame[i])) return false;
  return true;
}


/**
 * The inverse of writeHead's offset: the eye (viewer) position a headset whose head joint is at (hx, hy, hz)
 * with orientation q would report, eyes = head joint − R_head · EYES_TO_HEAD_JOINT. Written to out[o..o+2].
 * The evaluation's device model builds viewer poses with it (eval/device.ts).
 */
export function eyesFromHeadJoint(
  out: Float64Array | Float32Array | number[], o: number, hx: number, hy: number, hz: number,
  qx: number, qy: number, qz: number, qw: number,
): void {
  offsetByQuat(out, o, hx, hy, hz, qx, qy, qz, qw, -EYES_TO_HEAD_JOINT[0], -EYES_TO_HEAD_JOINT[1], -EYES_TO_HEAD_JOINT[2]);
}

/** The inverse of writeHand's grip offset: grip = wrist − R_grip · GRIP_TO_WRIST, written to out[o..o+2]. */
export function gripFromWrist(
  out: Float64Array | Float32Array | number[], o: number, wx: number, wy: number, wz: number,
  qx: number, qy: number, qz: number, qw: number,
): void {
  offsetByQuat(out, o, wx, wy, wz, qx, qy, qz, qw, -GRIP_TO_WRIST[0], -GRIP_TO_WRIST[1], -GRIP_TO_WRIST[2]);
}
