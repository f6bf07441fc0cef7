// A recording's poses at a video's frame times: frame k shows the last recorded stream frame at or before
// from + k / fps (no interpolation — a video frame is a recorded pose). Pure TypeScript.
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { frameIndexAt, type Timeline } from '../recording/timeline.ts';
import type { ClipFrames } from './clip.ts';

/** What the sampler needs of one decoded stream frame. */
export interface PosePair { coolmoves: Float32Array | null; ik: Float32Array }

export interface SampleOptions {
  fps: 30 | 60;
  /** Seconds on the recording's axis (default: its first and last frame). */
  from?: number;
  to?: number;
}

/** Frames in [from, to) at fps: round((to − from) · fps), at least 1. */
export function clipFrameCount(from: number, to: number, fps: number): number {
  return Math.max(1, Math.round((to - from) * fps));
}

export function sampleClip(timeline: Timeline, decode: (index: number) => PosePair, o: SampleOptions): ClipFrames {
  if (timeline.frames.length === 0) throw new Error('the recording has no stream frames to render');
  if (o.fps !== 30 && o.fps !== 60) throw new Error(`fps is 30 or 60, not ${o.fps}`);
  const from = Math.max(timeline.start, o.from ?? timeline.start);
  const to = Math.min(timeline.end, o.to ?? timeline.end);
  if (!(to > from)) throw new Error(`empty range: from ${from.toFixed(3)} s to ${to.toFixed(3)} s (the recording spans ${timeline.start.toFixed(3)}–${timeline.end.toFixed(3)} s)`);
  const count = clipFrameCount(from, to, o.fps);
  const out: ClipFrames = { fps: o.fps, count, coolmoves: new Float32Array(count * POSE_FLOATS), ik: new Float32Array(count * POSE_FLOATS) };
  let last = -1, pair: PosePair | null = null;
  for (let k = 0; k < count; k++) {
    const i = frameIndexAt(timeline.times, from + k / o.fps);
    if (i !== last) { pair = decode(i); last = i; }
    out.ik.set(pair!.ik, k * POSE_FLOATS);
    if (pair!.coolmoves) out.coolmoves.set(pair!.coolmoves, k * POSE_FLOATS);
    else out.coolmoves.fill(NaN, k * POSE_FLOATS, (k + 1) * POSE_FLOATS);
  }
  return out;
}
