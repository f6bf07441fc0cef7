// Cross-validation folds over one database (paper 4.1.1).
//
// A fold names the frames replayed as the held-out user (segments of clips) and the windows the engine
// may search (a keep mask over the database's windows, augmented copies included, since every window
// record — whatever its speed factor — carries its clip and subject).
//   crossTrial:   leave one trial out; every clip of the trial is held out, no window of it is searched.
//   crossSubject: leave one subject out; only where the database has two or more subjects.
//   halves:       a database of a single trial (or each trial, where every subject has one) is split in
//                 time into two halves, each held out against the other half of the same trial; the searched windows lie wholly in the other half and at least `guard`
//                 frames away from the held-out half (a window spans frames end − 8·a … end).
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { subjectClips } from '../src/engine/retarget.ts';

export type Protocol = 'crossTrial' | 'crossSubject';
export type Split = 'trial' | 'subject' | 'halves' | 'external';

/** Frames [start, end) of one clip, replayed from a reset. */
export interface Segment { clip: number; start: number; end: number }

export interface Fold {
  protocol: Protocol;
  split: Split;
  /** What is held out: a trial name, a subject id, or `02_05 first half`. */
  name: string;
  /** The held-out subject (an index into meta.subjects), for setBody. */
  subject: number;
  segments: Segment[];
  /** 1 = the window may be searched. */
  keep: Uint8Array;
}

/** Frames in the guard band between a held-out half and the windows searched for it. */
export const HALVES_GUARD = 9;

export function trialsOf(db: MotionDatabase): string[] {
  return [...new Set(db.meta.clips.map((c) => c.trial))];
}

export function subjectsOf(db: MotionDatabase): number[] {
  return [...new Set(db.meta.clips.map((c) => c.subject))].sort((a, b) => a - b);
}

function clipsOfTrial(db: MotionDatabase, trial: string): number[] {
  const out: number[] = [];
  db.meta.clips.forEach((c, i) => { if (c.trial === trial) out.push(i); });
  // Pieces of a trial in time order.
  return out.sort((a, b) => db.meta.clips[a].firstSourceFrame - db.meta.clips[b].firstSourceFrame || a - b);
}

const wholeClip = (db: MotionDatabase, clip: number): Segment => ({ clip, start: 0, end: db.meta.clips[clip].frames });

/** Leave-one-trial-out folds, one per trial (halves when the database has a single trial). */
export function crossTrialFolds(db: MotionDatabase, guard = HALVES_GUARD): Fold[] {
  const trials = trialsOf(db);
  if (trials.length < 2) return trials.length === 1 ? halvesFolds(db, trials[0], guard) : [];
  // Every subject with a single trial (boxing 02 and 144, climbing 143 and 14): leaving a trial out would be
  // leaving its subject out, which crossSubject already does; so each trial keeps the single-trial protocol,
  // its two halves held out against each other and nothing else.
  if (subjectsOf(db).every((s) => new Set(db.meta.clips.filter((c) => c.subject === s).map((c) => c.trial)).size === 1)) {
    return trials.flatMap((t) => halvesFolds(db, t, guard, true));
  }
  return trials.map((trial) => {
    const clips = clipsOfTrial(db, trial);
    const held = new Set(clips);
    const keep = new Uint8Array(db.windows);
    for (let w = 0; w < db.windows; w++) keep[w] = held.has(db.windowClip[w]) ? 0 : 1;
    return {
      protocol: 'crossTrial', split: 'trial', name: trial, subject: db.meta.clips[clips[0]].subject,
      segments: clips.map((c) => wholeClip(db, c)), keep,
    } satisfies Fold;
  });
}

/** Leave-one-subject-out folds (none when the database has fewer than two subjects). */
export function crossSubjectFolds(db: MotionDatabase): Fold[] {
  const subjects = subjectsOf(db);
  if (subjects.length < 2) return [];
  return subjects.map((s) => {
    const keep = new Uint8Array(db.windows);
    for (let w = 0; w < db.windows; w++) keep[w] = db.windowSubject[w] === s ? 0 : 1;
    const segments: Segment[] = subjectClips(db, s).map((i) => wholeClip(db, i));
    return {
      protocol: 'crossSubject', split: 'subject', name: db.meta.subjects[s]?.id ?? String(s), subject: s, segments, keep,
    } satisfies Fold;
  });
}

/**
 * The two halves of one trial in time (its clips laid end to end), each held out against the other.
 * Held-out frames are [0, mid) or [mid, F) of the trial's timeline; the searched windows are those whose
 * every sample lies at least `guard` frames beyond the held-out half.
 */
export function halvesFolds(db: MotionDatabase, trial: string, guard = HALVES_GUARD, onlyThisTrial = false): Fold[] {
  const clips = clipsOfTrial(db, trial);
  const startOf = new Map<number, number>();
  let total = 0;
  for (const c of clips) { startOf.set(c, total); total += db.meta.clips[c].frames; }
  const mid = Math.floor(total / 2);
  const subject = db.meta.clips[clips[0]].subject;
  const segmentsIn = (lo: number, hi: number): Segment[] => {
    const out: Segment[] = [];
    for (const c of clips) {
      const s0 = startOf.get(c)!, n = db.meta.clips[c].frames;
      const a = Math.max(lo, s0), b = Math.min(hi, s0 + n);
      if (b > a) out.push({ clip: c, start: a - s0, end: b - s0 });
    }
    return out;
  };
  const mask = (first: boolean): Uint8Array => {
    const keep = new Uint8Array(db.windows);
    for (let w = 0; w < db.windows; w++) {
      const c = db.windowClip[w];
      const s0 = startOf.get(c);
      if (s0 === undefined) { keep[w] = onlyThisTrial ? 0 : 1; continue; } // another trial's window
      const end = s0 + db.windowFrame[w];
      const begin = s0 + Math.floor(db.windowFrame[w] - (db.meta.windowSize - 1) * db.windowAug[w] + 1e-9);
      // Held-out first half [0, mid): windows must start at mid + guard or later.
      // Held-out second half [mid, total): windows must end at mid − 1 − guard or earlier.
      keep[w] = first ? (begin >= mid + guard ? 1 : 0) : (end <= mid - 1 - guard ? 1 : 0);
    }
    return keep;
  };
  return [
    { protocol: 'crossTrial', split: 'halves', name: `${trial} first half`, subject, segments: segmentsIn(0, mid), keep: mask(true) },
    { protocol: 'crossTrial', split: 'halves', name: `${trial} second half`, subject, segments: segmentsIn(mid, total), keep: mask(false) },
  ];
}

export function foldsFor(db: MotionDatabase, protocol: Protocol): Fold[] {
  return protocol === 'crossTrial' ? crossTrialFolds(db) : crossSubjectFolds(db);
}

/** Frames a fold holds out. */
export const foldFrames = (f: Fold) => f.segments.reduce((n, s) => n + s.end - s.start, 0);
