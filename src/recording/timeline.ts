// A recording's stream frames on its time axis, and the playback clock of the desktop replay
// (play/pause, scrub, speed). Replay never interpolates: the frame shown at time t is the last recorded
// frame at or before t, so a replayed pose is the recorded one, bit for bit. Pure TypeScript.
import { REC, type RecordingRecord } from './container.ts';

export interface Timeline {
  /** The stream-frame records, in time order, and their times (s since the recording started). */
  frames: RecordingRecord[];
  times: Float64Array;
  /** The stream-event records. */
  events: RecordingRecord[];
  start: number;
  end: number;
}

export function buildTimeline(records: readonly RecordingRecord[]): Timeline {
  const frames = records.filter((r) => r.kind === REC.streamFrame);
  // The recorder writes in arrival order, so times never decrease; a hand-edited file could: sort, stably.
  for (let i = 1; i < frames.length; i++) if (frames[i].time < frames[i - 1].time) { frames.sort((a, b) => a.time - b.time); break; }
  const times = Float64Array.from(frames, (f) => f.time);
  return {
    frames, times, events: records.filter((r) => r.kind === REC.streamEvent),
    start: frames.length ? times[0] : 0, end: frames.length ? times[times.length - 1] : 0,
  };
}

/** Index of the last frame at or before t (0 before the first; -1 for an empty timeline). */
export function frameIndexAt(times: Float64Array, t: number): number {
  if (times.length === 0) return -1;
  let lo = 0, hi = times.length - 1;
  if (t < times[0]) return 0;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}

export const SPEEDS = [0.25, 0.5, 1, 2] as const;

/** The replay's clock: position in recording seconds, advanced by the render loop's dt × speed. */
export class PlaybackClock {
  position: number;
  playing = true;
  speed = 1;
  /** Start again at the end (the desktop replay loops). */
  loop = true;

  constructor(readonly start: number, readonly end: number) { this.position = start; }

  get duration(): number { return this.end - this.start; }

  advance(dt: number): number {
    if (!this.playing || !(dt > 0)) return this.position;
    this.position += dt * this.speed;
    if (this.position > this.end) {
      if (this.loop && this.duration > 0) this.position = this.start + ((this.position - this.start) % this.duration);
      else { this.position = this.end; this.playing = false; }
    }
    return this.position;
  }

  /** Jumps to `t` (clamped to the recording). */
  seek(t: number): void { this.position = Math.min(this.end, Math.max(this.start, Number.isFinite(t) ? t : this.start)); }
  /** Jumps to a fraction of the recording (the scrub bar). */
  seekFraction(u: number): void { this.seek(this.start + Math.min(1, Math.max(0, u)) * this.duration); }
  get fraction(): number { return this.duration > 0 ? (this.position - this.start) / this.duration : 0; }
}
