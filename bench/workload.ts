// The benchmarks' user, shared by `npm run bench` (Node) and `npm run bench:browser` (a module Worker in
// Chromium), so both time the same frames: the database's longest clip replayed with that clip left out of
// the search (a single-clip database replays the second half of its clip with that half left out), ping-
// ponged so it never jumps. And the order statistics both report.
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import type { EngineSession } from '../src/engine/session.ts';
import { longestClip, pingPongFrame } from '../src/engine/replay.ts';
import { appConventionHeight, subjectClips } from '../src/engine/retarget.ts';

export interface Workload {
  clip: number;
  from: number;
  to: number;
  height: number;
  /** Writes replay step `step` as an input frame. Allocation-free. */
  frame(step: number, out: Float64Array): void;
}

export function workload(db: MotionDatabase): Workload {
  const clip = longestClip(db);
  const to = db.meta.clips[clip].frames;
  const from = db.meta.clips.length < 2 ? Math.floor(to / 2) : 0;
  // The replayed subject as the app would have calibrated it (the engine converts the app's height convention).
  const subject = db.meta.clips[clip].subject;
  const height = appConventionHeight(db, db.meta.subjects[subject]?.height ?? 1.7, subjectClips(db, subject));
  return { clip, from, to, height, frame: (step, out) => pingPongFrame(db, clip, step, out, from, to) };
}

/** Leaves the workload's frames out of the engine's search and gives it the replayed subject's height. */
export function applyWorkload(engine: EngineSession, w: Workload): void {
  engine.excludeClip(w.clip, w.from, w.to);
  engine.setBody({ height: w.height, armSpan: 0 });
}

export function quantile(sorted: ArrayLike<number>, q: number): number {
  if (sorted.length === 0) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

export function stats(samples: ArrayLike<number>): { medianMs: number; p99Ms: number; meanMs: number } {
  const s = Float64Array.from(samples).sort();
  let sum = 0; for (const v of s) sum += v;
  return { medianMs: quantile(s, 0.5), p99Ms: quantile(s, 0.99), meanMs: sum / s.length };
}
