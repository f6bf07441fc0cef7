// The tuning split, read from eval/split.json (the one file that says which frames may tune parameters).
//
// Every held-out frame is on the "tune" side or the "untuned" side. Tuning runs (`--split tune`) replay only
// tune frames and search only windows that touch no untuned frame, so nothing untuned can reach a choice;
// the report gives every headline number on the untuned side (`untuned` blocks) beside the all-frames one.
// By subject where an activity has more than two subjects, otherwise by trial; a `halves` trial tunes on
// its first half (its clips laid end to end) and is untuned on its second; a trial not in the file is untuned.
import { existsSync, readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import type { Segment } from './folds.ts';

export type SplitName = 'tune' | 'holdout' | 'all';
export type Side = 'tune' | 'untuned';

export interface SplitRule { by: 'subject' | 'trial'; tune: string[]; halves?: string[] }
export interface SplitFile { activities: Record<string, SplitRule> }

function findSplitFile(): string {
  let d = dirname(fileURLToPath(import.meta.url));
  while (!existsSync(join(d, 'eval', 'split.json')) && dirname(d) !== d) d = dirname(d);
  return join(d, 'eval', 'split.json');
}

let cached: SplitFile | null = null;
export function loadSplit(file = findSplitFile()): SplitFile {
  if (!cached || file !== findSplitFile()) cached = JSON.parse(readFileSync(file, 'utf8')) as SplitFile;
  return cached;
}

/** Frame ranges [a, b) of one clip (its own frame numbers). */
export type Ranges = [number, number][];

/** Checks the rule fits the database: an activity of more than two subjects must be split by subject. */
export function checkRule(db: MotionDatabase, activity: string, rule: SplitRule | undefined): void {
  const subjects = new Set(db.meta.clips.map((c) => c.subject)).size;
  if (subjects > 2 && rule && rule.by !== 'subject') {
    throw new Error(`eval/split.json: ${activity} has ${subjects} subjects, so its tuning set must be chosen by subject`);
  }
}

/** The untuned frames of one clip, as ranges of its frames. */
export function untunedRangesOfClip(db: MotionDatabase, activity: string, clip: number, split = loadSplit()): Ranges {
  const rule = split.activities[activity];
  checkRule(db, activity, rule);
  const c = db.meta.clips[clip];
  if (!rule) return [[0, c.frames]];
  if (rule.halves?.includes(c.trial)) {
    // The trial's clips in time order, laid end to end; the second half is untuned.
    const clips = db.meta.clips.map((x, i) => ({ x, i })).filter(({ x }) => x.trial === c.trial)
      .sort((a, b) => a.x.firstSourceFrame - b.x.firstSourceFrame || a.i - b.i);
    const total = clips.reduce((n, { x }) => n + x.frames, 0), mid = Math.floor(total / 2);
    let start = 0;
    for (const { x, i } of clips) { if (i === clip) break; start += x.frames; }
    const a = Math.max(0, mid - start);
    return a >= c.frames ? [] : [[a, c.frames]];
  }
  const key = rule.by === 'subject' ? db.meta.subjects[c.subject]?.id ?? String(c.subject) : c.trial;
  return rule.tune.includes(key) ? [] : [[0, c.frames]];
}

/** The complement of ranges within [0, n). */
export function complement(r: Ranges, n: number): Ranges {
  const out: Ranges = [];
  let at = 0;
  for (const [a, b] of r) { if (a > at) out.push([at, a]); at = Math.max(at, b); }
  if (at < n) out.push([at, n]);
  return out;
}

/** The part of a segment on one side, as ranges of the clip's frames within [seg.start, seg.end). */
export function segmentRanges(db: MotionDatabase, activity: string, seg: Segment, side: Side, split = loadSplit()): Ranges {
  const un = untunedRangesOfClip(db, activity, seg.clip, split);
  const r = side === 'untuned' ? un : complement(un, db.meta.clips[seg.clip].frames);
  const out: Ranges = [];
  for (const [a, b] of r) {
    const lo = Math.max(a, seg.start), hi = Math.min(b, seg.end);
    if (hi > lo) out.push([lo, hi]);
  }
  return out;
}

/**
 * Clears from `keep` every window one of whose samples (end − (windowSize − 1)·a … end, the interpolation
 * floor included) lies on an untuned frame: a tuning run searches nothing untuned. Returns `keep`.
 */
export function dropUntunedWindows(db: MotionDatabase, activity: string, keep: Uint8Array, split = loadSplit()): Uint8Array {
  const ranges = db.meta.clips.map((_, c) => untunedRangesOfClip(db, activity, c, split));
  for (let w = 0; w < db.windows; w++) {
    if (!keep[w]) continue;
    const end = db.windowFrame[w];
    const begin = Math.floor(end - (db.meta.windowSize - 1) * db.windowAug[w] + 1e-9);
    if (ranges[db.windowClip[w]].some(([a, b]) => begin < b && end >= a)) keep[w] = 0;
  }
  return keep;
}

/** Source-frame ranges of a segment → frame ranges of its replay at `rate` (frame k ↔ source seg.start + k·fs/rate). */
export function toReplayFrames(r: Ranges, seg: Segment, fs: number, rate: number, frames: number): Ranges {
  const out: Ranges = [];
  for (const [a, b] of r) {
    const lo = Math.max(0, Math.ceil(((a - seg.start) * rate) / fs - 1e-9)), hi = Math.min(frames, Math.ceil(((b - seg.start) * rate) / fs - 1e-9));
    if (hi > lo) out.push([lo, hi]);
  }
  return out;
}

/**
 * One side of the tuning split for the evaluations that search every activity database at once (activity
 * detection, eval/detect.ts, and the fallback's cross-activity replay, eval/fallback.ts), with the runner's rule:
 * - the held-out segments are cut to the side's frames (each part replayed from a reset, so no frame of
 *   the other side reaches the run even as input); 'all' keeps them whole;
 * - `searchable`: the windows a database may search, `keep` (null: all of them) less, on the tune side, every
 *   window touching an untuned frame — in every database searched, not only the replayed trial's own; null
 *   means all;
 * - the replayed activity's own database searches, for a fold, its mask less the untuned windows. A tune half of a `halves`
 *   trial (boxing's and climbing's, one trial per subject) is held out against the other half of its trial,
 *   which is untuned: on the tune side it is held out against the other trials' tune windows instead (the
 *   other subject's), so these activities still take part in tuning and nothing untuned is searched;
 * - `replayable`: a fold as these evaluations replay it — its segments cut to the side and its own database's
 *   mask — or null when there is nothing to replay or nothing to search (a database of one
 *   trial, or no frame of the fold on this side).
 */
export interface SplitSide {
  searchable(db: MotionDatabase, activity: string, keep: Uint8Array | null): Uint8Array | null;
  replayable(db: MotionDatabase, activity: string, fold: { keep: Uint8Array; segments: Segment[] }): { segments: Segment[]; mask: Uint8Array | null } | null;
  /**
   * Every database's side-wide mask (its searchable windows with no fold held out), applied to its session;
   * returned, so a replay that narrows a session's windows can restore them.
   */
  applyBase(dbs: readonly { db: MotionDatabase; activity: string }[], sessions: readonly { keepWindows(mask: Uint8Array | null): void }[]): (Uint8Array | null)[];
}

export function splitSide(split: SplitName, file = loadSplit()): SplitSide {
  const side: Side = split === 'tune' ? 'tune' : 'untuned';
  const segments = (db: MotionDatabase, activity: string, segs: Segment[]): Segment[] => (split === 'all' ? segs
    : segs.flatMap((seg) => segmentRanges(db, activity, seg, side, file).map(([a, b]) => ({ ...seg, start: a, end: b })))
      .filter((seg) => seg.end - seg.start >= 2));
  const foldSearchable = (db: MotionDatabase, activity: string, fold: { keep: Uint8Array; segments: Segment[] }): Uint8Array | null => {
    const own = searchable(db, activity, fold.keep);
    if (!own || own.some((k) => k)) return own;
    const held = new Set(fold.segments.map((seg) => db.meta.clips[seg.clip].trial));
    const others = new Uint8Array(db.windows);
    for (let w = 0; w < db.windows; w++) others[w] = held.has(db.meta.clips[db.windowClip[w]].trial) ? 0 : 1;
    return searchable(db, activity, others);
  };
  return {
    searchable,
    replayable: (db, activity, fold) => {
      const segs = segments(db, activity, fold.segments), mask = foldSearchable(db, activity, fold);
      return segs.length === 0 || (mask && !mask.some((k) => k)) ? null : { segments: segs, mask };
    },
    applyBase: (dbs, sessions) => dbs.map((d, i) => {
      const m = searchable(d.db, d.activity, null);
      if (m) sessions[i].keepWindows(m);
      return m;
    }),
  };
  function searchable(db: MotionDatabase, activity: string, keep: Uint8Array | null): Uint8Array | null {
    return split !== 'tune' ? keep : dropUntunedWindows(db, activity, keep ? Uint8Array.from(keep) : new Uint8Array(db.windows).fill(1), file);
  }
}
