// The tuning split in the evaluations that search every activity database at once (activity detection and the
// fallback's cross-activity replay): a tune run replays only tune frames and no database — the replayed
// activity's own or any other — searches a window touching an untuned frame. Before, these runs replayed whole
// segments that had any tune frame and searched every database in full, so a tune half of boxing was matched
// against boxing's untuned half, and every activity against the others' untuned trials.
import { join } from 'node:path';
import { describe, expect, it, vi } from 'vitest';
import { loadDatabase, ROOT } from '../eval/cli.ts';
import { dropUntunedWindows, segmentRanges } from '../eval/split.ts';
import type { Segment } from '../eval/folds.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';

/** Every keepWindows() of every engine the evaluations create: which database, which mask. */
const applied: Array<{ db: MotionDatabase; mask: Uint8Array | null }> = [];
vi.mock('../src/engine/session.ts', async (importOriginal) => {
  const m = await importOriginal<typeof import('../src/engine/session.ts')>();
  return {
    ...m,
    createEngine: (db: MotionDatabase, o?: Parameters<typeof m.createEngine>[1]) => {
      const e = m.createEngine(db, o);
      const keep = e.keepWindows.bind(e);
      e.keepWindows = (mask) => { applied.push({ db, mask: mask && Uint8Array.from(mask) }); keep(mask); };
      applied.push({ db, mask: null }); // created searching everything
      return e;
    },
  };
});

const { runDetection } = await import('../eval/detect.ts');
const { runFallback } = await import('../eval/fallback.ts');
const { recordSegment } = await import('../eval/replay.ts');

const dbs = ['boxing', 'running'].map((n) => loadDatabase(join(ROOT, 'public', 'motiondb', `${n}.cmdb`)));
const activityOf = (db: MotionDatabase) => dbs.find((d) => d.db === db)!.activity;

/** Whether a mask (null: every window) searches only tune windows. */
const tuneOnly = (db: MotionDatabase, mask: Uint8Array | null) => {
  const m = mask ?? new Uint8Array(db.windows).fill(1);
  return dropUntunedWindows(db, activityOf(db), Uint8Array.from(m)).every((k, w) => k === m[w]);
};

describe('tune runs of eval --detect', () => {
  for (const [name, run] of [
    ['activity detection', (o: object) => runDetection({ databases: dbs, params: { threshold: Infinity }, ...o })],
    ['fallback replay', (o: object) => runFallback({ databases: dbs, params: { threshold: Infinity }, ...o })],
  ] as const) {
    it(`${name}: replays only tune frames and searches no untuned window in any database`, () => {
      applied.length = 0;
      let replays = 0;
      const activities = new Set<string>();
      // Called as each held-out segment is recorded, just before its replay: what does every engine search now?
      const record = (d: { db: MotionDatabase }, seg: Segment) => {
        replays++;
        activities.add(activityOf(d.db));
        expect(segmentRanges(d.db, activityOf(d.db), seg, 'untuned'), `${activityOf(d.db)} clip ${seg.clip} ${seg.start}–${seg.end}`).toEqual([]);
        const current = new Map<MotionDatabase, Uint8Array | null>();
        for (const a of applied) current.set(a.db, a.mask);
        expect(current.size).toBe(dbs.length);
        for (const [db, mask] of current) expect(tuneOnly(db, mask), `${activityOf(db)} searches an untuned window`).toBe(true);
        return { rec: recordSegment(d.db, seg) };
      };
      run({ split: 'tune', record, maxFramesPerSegment: 12 });
      expect(replays).toBeGreaterThan(0);
      // Boxing (one trial per subject, split in halves) still takes part: its tune halves against the other boxer's.
      expect(activities).toEqual(new Set(['boxing', 'running']));
    });
  }
});
