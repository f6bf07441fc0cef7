// Replaying a database clip as a user: its head and wrists are the input, its full body the ground truth
// (the frames come from the engine's own clip replay, src/engine/replay.ts).
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { INPUT_FLOATS, type PoseSolver } from '../src/engine/types.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { clipInputFrame, clipWorldPose } from '../src/engine/replay.ts';
import { clipSums, type MetricSums } from './metrics.ts';
import type { Segment } from './folds.ts';

/** A held-out segment's input frames and ground truth. */
export interface Recording {
  frames: number;
  /** frames × INPUT_FLOATS. */
  input: Float64Array;
  /** frames × 63 world joint positions. */
  truth: Float32Array;
}

/**
 * The input a headset and two controllers would have given for frames [start, end) of a clip:
 * the head joint's world position and orientation (HEAD), the wrists at head + POSE's hand rows, both
 * hands tracked, time = frame / 90 s; the controllers' orientations are not in the database (identity).
 * The truth is head + POSE for all 21 joints.
 */
export function recordSegment(db: MotionDatabase, seg: Segment): Recording {
  const clip = db.meta.clips[seg.clip];
  const frames = Math.max(0, Math.min(seg.end, clip.frames) - seg.start);
  const input = new Float64Array(frames * INPUT_FLOATS);
  const truth = new Float32Array(frames * POSE_FLOATS);
  for (let t = 0; t < frames; t++) {
    clipInputFrame(db, seg.clip, seg.start + t, input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS));
    clipWorldPose(db, seg.clip, seg.start + t, truth.subarray(t * POSE_FLOATS, (t + 1) * POSE_FLOATS));
  }
  return { frames, input, truth };
}

/** Runs the solver over a recording from a reset; returns the outputs and the total solve() time (ms). */
export function solveRecording(solver: PoseSolver, rec: Recording, out: Float32Array = new Float32Array(rec.frames * POSE_FLOATS)): { poses: Float32Array; ms: number } {
  solver.reset();
  let ms = 0;
  for (let t = 0; t < rec.frames; t++) {
    const input = rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS);
    const pose = out.subarray(t * POSE_FLOATS, (t + 1) * POSE_FLOATS);
    const t0 = performance.now();
    solver.solve(input, pose);
    ms += performance.now() - t0;
  }
  return { poses: out, ms };
}

/** Replays a recording through the solver and scores it. */
export function scoreRecording(solver: PoseSolver, rec: Recording, scratch?: Float32Array): MetricSums {
  const { poses, ms } = solveRecording(solver, rec, scratch && scratch.length >= rec.frames * POSE_FLOATS ? scratch.subarray(0, rec.frames * POSE_FLOATS) : undefined);
  return clipSums(poses, rec.truth, rec.frames, ms);
}
