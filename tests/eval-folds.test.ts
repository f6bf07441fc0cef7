// Cross-validation folds: what is held out is never searched.
import { describe, expect, it } from 'vitest';
import { crossSubjectFolds, crossTrialFolds, foldFrames, HALVES_GUARD, halvesFolds } from '../eval/folds.ts';
import { buildIndex, subsetFeatures } from '../src/engine/search/build.ts';
import { syntheticMotionDb } from './fixtures/eval/synthetic-db.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';

const trialOfWindow = (db: MotionDatabase, w: number) => db.meta.clips[db.windowClip[w]].trial;

describe('leave-one-trial-out', () => {
  const db = syntheticMotionDb();

  it('one fold per trial; the keep mask drops exactly the held-out trial\'s windows, augmented copies included', () => {
    const folds = crossTrialFolds(db);
    expect(folds.map((f) => f.name)).toEqual(['01_01', '01_02', '01_03', '02_01', '02_02']);
    for (const f of folds) {
      expect(f.split).toBe('trial');
      let dropped = 0;
      const augs = new Set<number>();
      for (let w = 0; w < db.windows; w++) {
        const held = trialOfWindow(db, w) === f.name;
        expect(f.keep[w]).toBe(held ? 0 : 1);
        if (held) { dropped++; augs.add(db.windowAug[w]); }
      }
      expect(dropped).toBeGreaterThan(0);
      expect([...augs].sort()).toEqual([0.5, 1, 1.5]);
      // The held-out segments are the whole trial.
      expect(f.segments.every((s) => db.meta.clips[s.clip].trial === f.name && s.start === 0 && s.end === db.meta.clips[s.clip].frames)).toBe(true);
    }
  });

  it('a trial cut into several clips is held out as a whole', () => {
    const cut = syntheticMotionDb({ trials: [
      { trial: '05_01', subject: 0, frames: 100, freq: 1, amp: 0.2 },
      { trial: '05_01', subject: 0, frames: 120, freq: 1.1, amp: 0.25 },
      { trial: '05_02', subject: 0, frames: 150, freq: 0.9, amp: 0.3 },
    ] });
    cut.meta.clips[1].firstSourceFrame = 200;
    const f = crossTrialFolds(cut).find((x) => x.name === '05_01')!;
    expect(f.segments.map((s) => s.clip)).toEqual([0, 1]);
    for (let w = 0; w < cut.windows; w++) expect(f.keep[w]).toBe(cut.windowClip[w] === 2 ? 1 : 0);
  });

  it('a search restricted by the mask never returns a held-out window, even for the held-out window\'s own feature', () => {
    const fold = crossTrialFolds(db)[1];
    const { features, rowMap } = subsetFeatures(db.left, fold.keep);
    const index = buildIndex('brute', features, { rowMap });
    const rows = new Int32Array(16), dist = new Float32Array(16);
    for (let w = 0; w < db.windows; w++) {
      if (fold.keep[w]) continue;
      const q = db.left.features.subarray(w * 81, (w + 1) * 81);
      const n = index.query(q, 16, Infinity, rows, dist);
      expect(n).toBe(16);
      for (let i = 0; i < n; i++) expect(fold.keep[rows[i]]).toBe(1);
      expect(dist[0]).toBeGreaterThan(0);
    }
  });
});

describe('leave-one-subject-out', () => {
  it('one fold per subject; never a window of the held-out subject', () => {
    const db = syntheticMotionDb();
    const folds = crossSubjectFolds(db);
    expect(folds.map((f) => f.name)).toEqual(['01', '02']);
    for (const f of folds) {
      expect(f.split).toBe('subject');
      for (let w = 0; w < db.windows; w++) expect(f.keep[w]).toBe(db.windowSubject[w] === f.subject ? 0 : 1);
      const held = f.segments.map((s) => db.meta.clips[s.clip].subject);
      expect(held.every((s) => s === f.subject)).toBe(true);
      expect(f.segments.length).toBe(db.meta.clips.filter((c) => c.subject === f.subject).length);
    }
  });

  it('none where the database has a single subject', () => {
    const db = syntheticMotionDb({ trials: [
      { trial: '07_01', subject: 0, frames: 100, freq: 1, amp: 0.2 },
      { trial: '07_02', subject: 0, frames: 100, freq: 1.2, amp: 0.2 },
    ] });
    expect(crossSubjectFolds(db)).toEqual([]);
    expect(crossTrialFolds(db)).toHaveLength(2);
  });
});

describe('a single trial split into halves', () => {
  const db = syntheticMotionDb({ trials: [{ trial: '02_05', subject: 0, frames: 301, freq: 1.2, amp: 0.3 }], stride: 1 });

  it('is what crossTrialFolds does for a one-trial database', () => {
    const folds = crossTrialFolds(db);
    expect(folds.map((f) => [f.name, f.split])).toEqual([['02_05 first half', 'halves'], ['02_05 second half', 'halves']]);
  });

  it('holds out every frame exactly once and keeps a guard band of 9 frames between held-out frames and searched windows', () => {
    const [a, b] = halvesFolds(db, '02_05');
    expect(HALVES_GUARD).toBe(9);
    expect(a.segments).toEqual([{ clip: 0, start: 0, end: 150 }]);
    expect(b.segments).toEqual([{ clip: 0, start: 150, end: 301 }]);
    expect(foldFrames(a) + foldFrames(b)).toBe(301);
    for (const f of [a, b]) {
      const lo = f.segments[0].start, hi = f.segments[0].end - 1; // held-out frames, inclusive
      let kept = 0, nearest = Infinity;
      for (let w = 0; w < db.windows; w++) {
        // A window's samples span [end − 8a, end]; interpolation touches the frame below its first sample.
        const end = db.windowFrame[w], first = Math.floor(end - 8 * db.windowAug[w] + 1e-9);
        // Frames strictly between the window and the held-out half (−1 when they overlap).
        const gap = first > hi ? first - hi - 1 : end < lo ? lo - end - 1 : -1;
        expect(f.keep[w]).toBe(gap >= HALVES_GUARD ? 1 : 0);
        if (f.keep[w]) { kept++; nearest = Math.min(nearest, gap); }
      }
      expect(kept).toBeGreaterThan(50);
      expect(nearest).toBe(HALVES_GUARD);
    }
  });
});
