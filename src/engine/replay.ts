// A database clip replayed as a user: its head and wrists become XR input frames and its full body the
// ground truth. The benchmark, the evaluation, the tests and the desktop demo all replay clips this way.
import type { MotionDatabase } from './dbtypes.ts';
import { J, JOINT_COUNT, POSE_FLOATS } from './skeleton.ts';
import {
  IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_QUAT,
  IN_RIGHT_TRACKED, IN_TIME,
} from './types.ts';

/** Writes clip frame `frame` (0-based, within the clip) as an input frame; time = frame / sampleRate + t0. */
export function clipInputFrame(db: MotionDatabase, clip: number, frame: number, out: Float64Array, t0 = 0): void {
  rowInputFrame(db, db.meta.clips[clip].poseOffset + frame, t0 + frame / db.meta.sampleRate, out);
}

/** Writes pose row `row` of db.poses / db.head (a derived, mirrored row too) as an input frame at `time`. */
export function rowInputFrame(db: MotionDatabase, row: number, time: number, out: Float64Array): void {
  const h = row * 7, p = row * POSE_FLOATS;
  out[IN_TIME] = time;
  for (let a = 0; a < 3; a++) {
    out[IN_HEAD_POS + a] = db.head[h + a];
    out[IN_LEFT_POS + a] = db.head[h + a] + db.poses[p + 3 * J.leftHand + a];
    out[IN_RIGHT_POS + a] = db.head[h + a] + db.poses[p + 3 * J.rightHand + a];
  }
  for (let a = 0; a < 4; a++) out[IN_HEAD_QUAT + a] = db.head[h + 3 + a];
  // The database has no wrist orientations; the solvers only use them for the hand joint's own turn.
  out[IN_LEFT_QUAT] = 0; out[IN_LEFT_QUAT + 1] = 0; out[IN_LEFT_QUAT + 2] = 0; out[IN_LEFT_QUAT + 3] = 1;
  out[IN_RIGHT_QUAT] = 0; out[IN_RIGHT_QUAT + 1] = 0; out[IN_RIGHT_QUAT + 2] = 0; out[IN_RIGHT_QUAT + 3] = 1;
  out[IN_LEFT_TRACKED] = 1;
  out[IN_RIGHT_TRACKED] = 1;
}

/** The clip frame's full-body pose in world coordinates (head-relative joints + the head's position). */
export function clipWorldPose(db: MotionDatabase, clip: number, frame: number, out: Float32Array): void {
  rowWorldPose(db, db.meta.clips[clip].poseOffset + frame, out);
}

/** Pose row `row`'s full-body pose in world coordinates. */
export function rowWorldPose(db: MotionDatabase, row: number, out: Float32Array): void {
  const h = row * 7, p = row * POSE_FLOATS;
  for (let j = 0; j < JOINT_COUNT; j++) for (let a = 0; a < 3; a++) out[3 * j + a] = db.poses[p + 3 * j + a] + db.head[h + a];
}

/**
 * Endless replay for benchmarks and demos: step n plays frames [from, to) of the clip forwards, then
 * backwards, and so on, so there is never a jump. Time keeps rising at the database's rate.
 */
export function pingPongFrame(db: MotionDatabase, clip: number, step: number, out: Float64Array, from = 0, to = db.meta.clips[clip].frames): void {
  const frames = Math.max(1, to - from);
  const period = Math.max(1, 2 * (frames - 1));
  const k = step % period;
  const frame = from + (k < frames ? k : period - k);
  clipInputFrame(db, clip, frame, out);
  out[IN_TIME] = step / db.meta.sampleRate;
}

/** Index of the clip with the most frames. */
export function longestClip(db: MotionDatabase): number {
  let best = 0;
  db.meta.clips.forEach((c, i) => { if (c.frames > db.meta.clips[best].frames) best = i; });
  return best;
}
