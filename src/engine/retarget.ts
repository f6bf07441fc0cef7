// Fitting a blended database pose to the user's body (paper 3.1.4, last step): bone lengths scaled to
// the user's height, the pose hung under the headset, joint angles limited.
import { JOINT_COUNT, LEFT_ARM, PARENTS, POSE_FLOATS, RIGHT_ARM, J } from './skeleton.ts';
import type { MotionDatabase } from './dbtypes.ts';
import type { BodyCalibration } from './types.ts';
import { wristsFromArmSpan } from './ik/calibration.ts';

/** The clips with the given indices (all when null): what the engine may learn proportions from. */
function selectedClips(db: MotionDatabase, clips: ArrayLike<number> | null) {
  return clips === null ? db.meta.clips : Array.from(clips, (c) => db.meta.clips[c]);
}

/** Indices of the clips that have at least one window `keep` marks (all clips when keep is null). */
export function clipsKept(db: MotionDatabase, keep: Uint8Array | null): Int32Array | null {
  if (keep === null) return null;
  const has = new Uint8Array(db.meta.clips.length);
  for (let w = 0; w < db.windows; w++) if (keep[w]) has[db.windowClip[w]] = 1;
  const out: number[] = [];
  has.forEach((v, c) => { if (v) out.push(c); });
  return Int32Array.from(out);
}

/**
 * Bone lengths as fractions of standing height (parent → joint, 0 for the root), averaged over every
 * frame of every subject in the database (or of the given clips), each subject divided by its own measured
 * height. Multiplied by the user's height it gives the user's skeleton in the database's proportions.
 */
export function relativeBoneLengths(db: MotionDatabase, clips: ArrayLike<number> | null = null): Float64Array {
  const sum = new Float64Array(JOINT_COUNT);
  let frames = 0;
  for (const clip of selectedClips(db, clips)) {
    const h = db.meta.subjects[clip.subject]?.height;
    if (!(h > 0)) continue;
    for (let f = clip.poseOffset; f < clip.poseOffset + clip.frames; f++) {
      const o = f * POSE_FLOATS;
      for (let j = 1; j < JOINT_COUNT; j++) {
        const p = PARENTS[j];
        const dx = db.poses[o + 3 * j] - db.poses[o + 3 * p];
        const dy = db.poses[o + 3 * j + 1] - db.poses[o + 3 * p + 1];
        const dz = db.poses[o + 3 * j + 2] - db.poses[o + 3 * p + 2];
        sum[j] += Math.sqrt(dx * dx + dy * dy + dz * dz) / h;
      }
      frames++;
    }
  }
  if (frames > 0) for (let j = 0; j < JOINT_COUNT; j++) sum[j] /= frames;
  return sum;
}

/** The chest-to-wrist chain of both arms, in the units of `lengths` (a T-pose's wrist-to-wrist distance). */
export function wristSpan(lengths: ArrayLike<number>): number {
  let s = 0;
  for (const j of LEFT_ARM) s += lengths[j];
  for (const j of RIGHT_ARM) s += lengths[j];
  return s;
}

/** The bones whose length a calibrated arm span sets: both arms, clavicle to wrist. */
export const ARM_BONES: readonly number[] = [...LEFT_ARM, ...RIGHT_ARM];

/**
 * The user's bones (metres) in a database's proportions: `rel` (relativeBoneLengths) times `scaleHeight` (the
 * user's height in the database's own height convention, dbConventionHeight; body.height by default), and,
 * when the arm span was calibrated, arms of the user's own length (chest to wrist: half the T-pose wrist
 * distance, wristsFromArmSpan of the calibrated height, as the calibration measured it). The accentuation
 * engine and the evaluation's fair IK baseline both use it.
 */
export function userBoneLengths<T extends Float64Array | Float32Array>(rel: ArrayLike<number>, body: BodyCalibration, out: T, scaleHeight = body.height): T {
  for (let j = 0; j < JOINT_COUNT; j++) out[j] = rel[j] * scaleHeight;
  if (!(body.armSpan > 0)) return out;
  const dbReach = (wristSpan(rel) / 2) * scaleHeight;
  const userReach = wristsFromArmSpan(body.armSpan, body.height) / 2;
  if (!(dbReach > 0 && userReach > 0)) return out;
  const k = userReach / dbReach;
  for (const j of ARM_BONES) out[j] *= k;
  return out;
}

/** Standing height (the app's: eyes + 0.10 m) minus this is the head joint's standing height (eyes − 0.09 m). */
export const HEAD_JOINT_BELOW_HEIGHT = 0.19;

/** The percentile of the head heights over feet-down frames taken as standing upright (tuning split). */
export const STANDING_PERCENTILE = 0.98;

/** Both feet within this of the floor (m): a standing frame for standingHeadRatio. */
const FEET_DOWN = 0.05;

/**
 * A database's head joint height when its subjects stand, as a fraction of their META height: per subject,
 * the STANDING_PERCENTILE of the head joint's height over the frames where both feet are on the floor (upright
 * frames dominate; jumps, rungs and crouches are left out), over the subject's height; frame-weighted over
 * the given clips (all when null). 0 when no frame qualifies. Databases measure "height" differently (CMU's
 * head-top marker, Bandai-Namco's head joint); the head joint is a point both the headset and every
 * database have, so scaling by it compares like with like.
 */
export function standingHeadRatio(db: MotionDatabase, clips: ArrayLike<number> | null = null): number {
  const bySubject = new Map<number, number[]>();
  for (const clip of selectedClips(db, clips)) {
    const h = db.meta.subjects[clip.subject]?.height;
    if (!(h > 0)) continue;
    const ys = bySubject.get(clip.subject) ?? [];
    bySubject.set(clip.subject, ys);
    for (let f = clip.poseOffset; f < clip.poseOffset + clip.frames; f++) {
      const o = f * POSE_FLOATS, hy = db.head[7 * f + 1];
      const l = hy + Math.min(db.poses[o + 3 * J.leftFoot + 1], db.poses[o + 3 * J.leftToes + 1]);
      const r = hy + Math.min(db.poses[o + 3 * J.rightFoot + 1], db.poses[o + 3 * J.rightToes + 1]);
      if (l < FEET_DOWN && r < FEET_DOWN) ys.push(hy / h);
    }
  }
  let sum = 0, n = 0;
  for (const ys of bySubject.values()) {
    if (ys.length === 0) continue;
    ys.sort((a, b) => a - b);
    sum += ys[Math.floor(STANDING_PERCENTILE * (ys.length - 1))] * ys.length;
    n += ys.length;
  }
  return n > 0 ? sum / n : 0;
}

/**
 * The user's height in a database's convention: the user's standing head joint height (height −
 * HEAD_JOINT_BELOW_HEIGHT) over the database's standing head ratio; the height itself when the ratio is unknown.
 */
export function dbConventionHeight(height: number, headRatio: number): number {
  const head = height - HEAD_JOINT_BELOW_HEIGHT;
  return headRatio > 0.5 && headRatio < 1 && head > 0.3 ? head / headRatio : height;
}

/** The clips of one of the database's subjects (META subject index), in clip order. */
export function subjectClips(db: MotionDatabase, subject: number): number[] {
  return db.meta.clips.flatMap((c, i) => (c.subject === subject ? [i] : []));
}

/**
 * The height the app would calibrate (ik/calibration.ts: the standing head joint + HEAD_JOINT_BELOW_HEIGHT) for a
 * database subject of database-convention height `height` whose clips are `clips`: its own standing head joint
 * (standingHeadRatio of its clips × height) plus HEAD_JOINT_BELOW_HEIGHT. A subject never seen standing takes the
 * whole database's ratio, so that dbConventionHeight with that ratio gives `height` back. For replaying
 * database subjects as users (the evaluation's ideal calibration, the benchmarks).
 */
export function appConventionHeight(db: MotionDatabase, height: number, clips: ArrayLike<number>): number {
  const ratio = standingHeadRatio(db, clips) || standingHeadRatio(db);
  return ratio > 0 ? ratio * height + HEAD_JOINT_BELOW_HEIGHT : height;
}

/** The database's reference height: the frame-weighted mean of its subjects' heights. */
export function referenceHeight(db: MotionDatabase, clips: ArrayLike<number> | null = null): number {
  let sum = 0, n = 0;
  for (const clip of selectedClips(db, clips)) {
    const h = db.meta.subjects[clip.subject]?.height;
    if (h > 0) { sum += h * clip.frames; n += clip.frames; }
  }
  return n > 0 ? sum / n : 1.7;
}

/**
 * Rebuilds `pose` in place so every bone has exactly lengths[j], keeping each bone's direction and the
 * root where it was. Parents precede children in the joint order, so one forward pass suffices; the
 * original parent positions are kept in `scratch` (POSE_FLOATS floats) because they are overwritten.
 * A zero-length source bone points straight down.
 */
export function enforceBoneLengths(pose: Float32Array, lengths: ArrayLike<number>, scratch: Float32Array): void {
  for (let i = 0; i < POSE_FLOATS; i++) scratch[i] = pose[i]; // (subarray() would allocate a view per call)
  for (let j = 1; j < JOINT_COUNT; j++) {
    const p = PARENTS[j];
    let dx = scratch[3 * j] - scratch[3 * p];
    let dy = scratch[3 * j + 1] - scratch[3 * p + 1];
    let dz = scratch[3 * j + 2] - scratch[3 * p + 2];
    const len = Math.sqrt(dx * dx + dy * dy + dz * dz);
    if (len > 1e-9) { dx /= len; dy /= len; dz /= len; } else { dx = 0; dy = -1; dz = 0; }
    const L = lengths[j];
    pose[3 * j] = pose[3 * p] + dx * L;
    pose[3 * j + 1] = pose[3 * p + 1] + dy * L;
    pose[3 * j + 2] = pose[3 * p + 2] + dz * L;
  }
}

/** Translates the whole pose so that its joint `j` lands on joint `targetJ` of `target`. */
export function translateJointTo(pose: Float32Array, j: number, target: ArrayLike<number>, targetJ: number): void {
  const dx = target[3 * targetJ] - pose[3 * j], dy = target[3 * targetJ + 1] - pose[3 * j + 1], dz = target[3 * targetJ + 2] - pose[3 * j + 2];
  for (let i = 0; i < JOINT_COUNT; i++) { pose[3 * i] += dx; pose[3 * i + 1] += dy; pose[3 * i + 2] += dz; }
}

/** Writes the cos and sin of a hinge limit angle (radians) for limitHingeAngle. */
export function setHingeLimit(out: Float64Array, minAngle: number): Float64Array {
  out[0] = Math.cos(minAngle); out[1] = Math.sin(minAngle);
  return out;
}

/**
 * Keeps the hinge at joint b (between bones a→b and b→c) from folding tighter than a minimum angle, given
 * as [cos, sin] (setHingeLimit): c is turned about b, in the plane of the three joints, until the interior
 * angle is that minimum.
 * Elbows and knees folded flat are the main self-intersection a blend of distant poses can produce.
 */
export function limitHingeAngle(pose: Float32Array, a: number, b: number, c: number, limit: Float64Array): void {
  const ux = pose[3 * a] - pose[3 * b], uy = pose[3 * a + 1] - pose[3 * b + 1], uz = pose[3 * a + 2] - pose[3 * b + 2];
  const vx = pose[3 * c] - pose[3 * b], vy = pose[3 * c + 1] - pose[3 * b + 1], vz = pose[3 * c + 2] - pose[3 * b + 2];
  const lu = Math.sqrt(ux * ux + uy * uy + uz * uz), lv = Math.sqrt(vx * vx + vy * vy + vz * vz);
  if (lu < 1e-9 || lv < 1e-9) return;
  const cos = (ux * vx + uy * vy + uz * vz) / (lu * lv);
  const cm = limit[0], sm = limit[1];
  if (cos <= cm) return; // already open enough
  // Orthonormal basis in the joint plane: e1 along u, e2 the part of v perpendicular to u.
  const e1x = ux / lu, e1y = uy / lu, e1z = uz / lu;
  let px = vx / lv - cos * e1x, py = vy / lv - cos * e1y, pz = vz / lv - cos * e1z;
  let pl = Math.sqrt(px * px + py * py + pz * pz);
  if (pl < 1e-6) {
    // Fully folded: pick any direction perpendicular to u.
    px = -e1y; py = e1x; pz = 0; pl = Math.sqrt(px * px + py * py);
    if (pl < 1e-6) { px = 0; py = -e1z; pz = e1y; pl = Math.sqrt(py * py + pz * pz); }
  }
  px /= pl; py /= pl; pz /= pl;
  pose[3 * c] = pose[3 * b] + lv * (cm * e1x + sm * px);
  pose[3 * c + 1] = pose[3 * b + 1] + lv * (cm * e1y + sm * py);
  pose[3 * c + 2] = pose[3 * b + 2] + lv * (cm * e1z + sm * pz);
}

/** The hinges the engine limits: elbows and knees, [parent, joint, child]. */
export const HINGES: readonly (readonly [number, number, number])[] = [
  [J.leftUpperArm, J.leftLowerArm, J.leftHand],
  [J.rightUpperArm, J.rightLowerArm, J.rightHand],
  [J.leftUpperLeg, J.leftLowerLeg, J.leftFoot],
  [J.rightUpperLeg, J.rightLowerLeg, J.rightFoot],
];
