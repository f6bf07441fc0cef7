// `eval --detect` on two synthetic activities with a known answer: every held-out trial is named, the
// windows are counted into the confusion matrix, the back-to-back replays switch, and the cross-activity
// replay reports both activities against both databases.
import { describe, expect, it } from 'vitest';
import { runDetection, continuing } from '../eval/detect.ts';
import { runFallback } from '../eval/fallback.ts';
import { detectionTimelineSvg } from '../eval/detection-figure.ts';
import { recordSegment } from '../eval/replay.ts';
import { IN_HEAD_POS, IN_TIME, INPUT_FLOATS } from '../src/engine/types.ts';
import { syntheticMotionDb, type SyntheticTrial } from './fixtures/eval/synthetic-db.ts';

const trials = (freq: number, amp: number, first: number): SyntheticTrial[] => [0, 1, 2].map((i) => (
  { trial: `0${first + i}_01`, subject: i % 2, frames: 240, freq: freq * (1 + 0.05 * i), amp: amp * (1 + 0.05 * i), phase: i }));
const slow = { name: 'slow', activity: 'slow', db: syntheticMotionDb({ name: 'slow', trials: trials(0.6, 0.1, 1) }) };
const fast = { name: 'fast', activity: 'fast', db: syntheticMotionDb({ name: 'fast', trials: trials(2.1, 0.33, 4) }) };
const params = { threshold: Infinity };

describe('eval --detect on synthetic activities', () => {
  it('names every held-out trial, fills the confusion matrix and times the switches', () => {
    const r = runDetection({ databases: [slow, fast], params });
    expect(r.activities).toEqual(['slow', 'fast']);
    expect(r.trials).toHaveLength(6);
    for (const t of r.trials) { expect(t.detected).toBe(t.truth); expect(t.share).toBeGreaterThan(0.9); }
    const windows = r.trials.reduce((n, t) => n + t.windows, 0);
    expect(r.confusion.flat().reduce((a, b) => a + b, 0)).toBe(windows);
    expect(r.accuracy).toBeGreaterThan(0.9);
    expect(r.switches.map((s) => `${s.from}>${s.to}`)).toEqual(['slow>fast', 'fast>slow']);
    for (const s of r.switches) { expect(s.seconds).not.toBeNull(); expect(s.seconds!).toBeLessThan(1.5); }
    expect(r.switchSeconds).toBeGreaterThan(0);
    // The per-frame record behind the timeline figure agrees with the counts.
    for (const t of r.trials) {
      const frames = t.runs.reduce((n, [, f]) => n + f, 0);
      const chosen = t.runs.filter(([a]) => a >= 0).reduce((n, [, f]) => n + f, 0);
      const right = t.runs.filter(([a]) => a === r.activities.indexOf(t.truth)).reduce((n, [, f]) => n + f, 0);
      expect(frames).toBe(240); // every replayed frame, one trial's clip
      expect(chosen).toBe(t.windows);
      expect(right / t.windows).toBeCloseTo(t.share, 12);
      for (let k = 1; k < t.runs.length; k++) expect(t.runs[k][0]).not.toBe(t.runs[k - 1][0]); // one segment: runs alternate
    }
    const svg = detectionTimelineSvg(r, 90, 'test');
    expect(svg.match(/<rect [^>]*height="14"/g)!.length).toBe(r.trials.reduce((n, t) => n + t.runs.length, 0));
    for (const t of r.trials) expect(svg).toContain(t.name);
    expect(svg.startsWith('<svg') && svg.trim().endsWith('</svg>')).toBe(true);
  });

  it('continues the second trial where the first ended, in place and in time', () => {
    const a = recordSegment(slow.db, { clip: 0, start: 0, end: 100 }), b = recordSegment(fast.db, { clip: 0, start: 0, end: 50 });
    const c = continuing(b, a);
    const last = (a.frames - 1) * INPUT_FLOATS;
    expect(c.input[IN_HEAD_POS]).toBeCloseTo(a.input[last + IN_HEAD_POS], 6);
    expect(c.input[IN_HEAD_POS + 2]).toBeCloseTo(a.input[last + IN_HEAD_POS + 2], 6);
    expect(c.input[IN_TIME] - a.input[last + IN_TIME]).toBeCloseTo(1 / 90, 9);
  });

  it('the cross-activity replay falls back out of activity (the guard) and rarely in it', () => {
    const f = runFallback({ databases: [slow, fast], params });
    expect(f.pairs.map((p) => `${p.replayed}>${p.searched}`)).toEqual(['slow>slow', 'slow>fast', 'fast>slow', 'fast>fast']);
    expect(f.inActivity.fallbackShare).toBeLessThan(0.1);
    expect(f.outOfActivity.fallbackShare).toBeGreaterThan(0.8);
    expect(f.outOfActivity.thresholdShare).toBe(0); // no threshold: only the guard can fall back
    for (const p of f.pairs) expect(p.ikFreeCm).toBeGreaterThan(0);
  });
});
