// Replaying a database clip as a user: its head and wrists are the input, its full body the ground truth
// (the frames come from the engine's own clip replay, src/engine/replay.ts).
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { INPUT_FLOATS, type PoseSolver } from '../src/engine/types.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { clipInputFrame, clipWorldPose } from '../src/engine/replay.ts';
import { clipSums, type JointGroups, type MetricSums } from './metrics.ts';
import type { Segment } from './folds.ts';

/** A held-out segment's input frames and ground truth. */
export interface Recording {
  frames: number;
  /** Frames per second of input and truth (default 90, the databases' rate). */
  rate?: number;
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
  return { frames, rate: db.meta.sampleRate, input, truth };
}

/** A solver that can also show its pose before the wrist pull (the engine; the app's delayed path). */
export type RawPoseSolver = PoseSolver & { readonly rawPose?: Float32Array; readonly footState?: number };

/**
 * Runs the solver over a recording from a reset; returns the outputs, the poses before the wrist pull
 * (the outputs for a solver that has none) and the total solve() time (ms).
 */
export function solveRecording(solver: RawPoseSolver, rec: Recording, out: Float32Array = new Float32Array(rec.frames * POSE_FLOATS), raw: Float32Array = new Float32Array(rec.frames * POSE_FLOATS)): { poses: Float32Array; raw: Float32Array; ms: number; footStates: Uint8Array | null } {
  solver.reset();
  const footStates = solver.footState === undefined ? null : new Uint8Array(rec.frames);
  let ms = 0;
  for (let t = 0; t < rec.frames; t++) {
    const input = rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS);
    const pose = out.subarray(t * POSE_FLOATS, (t + 1) * POSE_FLOATS);
    const t0 = performance.now();
    solver.solve(input, pose);
    ms += performance.now() - t0;
    raw.set(solver.rawPose ?? pose, t * POSE_FLOATS);
    if (footStates) footStates[t] = solver.footState ?? 0;
  }
  return { poses: out, raw, ms, footStates };
}

/** Replays a recording through the solver and scores it, frames [from, to) (default all). */
export function scoreRecording(solver: RawPoseSolver, rec: Recording, groups?: JointGroups, ranges?: readonly (readonly [number, number])[]): MetricSums[] {
  const { poses, raw, ms, footStates } = solveRecording(solver, rec);
  return (ranges ?? [[0, rec.frames]]).map(([a, b]) => {
    const P = POSE_FLOATS;
    return clipSums(poses.subarray(a * P, b * P), rec.truth.subarray(a * P, b * P), b - a, { solveMs: (ms * (b - a)) / Math.max(1, rec.frames), fs: rec.rate ?? 90, groups, raw: raw.subarray(a * P, b * P), footStates: footStates?.subarray(a, b) });
  });
}
