// Input source "recording replay": the frames of a recording, at the playback clock's position. The
// frame shown is the last one recorded at or before that time, decoded from its stream bytes into the
// core's frame — nothing is re-solved or interpolated, so the avatars take the recorded poses exactly.
import { decodeFrame } from '../../stream/format.ts';
import type { StreamFrame } from '../../stream/frame.ts';
import { frameIndexAt, PlaybackClock, type Timeline } from '../../recording/timeline.ts';
import type { FrameContext, FrameSource } from '../core/types.ts';

export class RecordingSource implements FrameSource {
  readonly clock: PlaybackClock;
  /** Index of the frame last decoded (-1: none yet). */
  index = -1;
  /** Set by seeks and speed changes, so the next frame is decoded even at the same index. */
  private dirty = true;

  constructor(readonly timeline: Timeline) { this.clock = new PlaybackClock(timeline.start, timeline.end); }

  get frames(): number { return this.timeline.frames.length; }

  next(ctx: FrameContext, out: StreamFrame): boolean {
    if (!this.frames) return false;
    const i = frameIndexAt(this.timeline.times, this.clock.advance(ctx.dt));
    if (i === this.index && !this.dirty) return false;
    decodeFrame(this.timeline.frames[i].bytes, out);
    this.index = i; this.dirty = false;
    return true;
  }

  seek(t: number): void { this.clock.seek(t); this.dirty = true; }
  /** Shows frame i (paused there when `pause`). */
  seekFrame(i: number, pause = true): void {
    const k = Math.max(0, Math.min(this.frames - 1, Math.floor(i)));
    if (pause) this.clock.playing = false;
    this.seek(this.timeline.times[k]);
  }
}
