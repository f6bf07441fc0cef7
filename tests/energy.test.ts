// The input-energy rule (src/engine/energy.ts): its thresholds are the midpoints of the shipped style
// databases' own hand speeds, and replaying a style's clip picks that style's mood.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { EnergyMeter, MOOD_THRESHOLDS } from '../src/engine/energy.ts';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { referenceHeight } from '../src/engine/retarget.ts';
import { clipInputFrame } from '../src/engine/replay.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';

const dir = join(__dirname, '..', 'public', 'motiondb');
const have = existsSync(join(dir, 'walk-tired.cmdb'));
const load = (n: string) => readMotionDatabase(readFileSync(join(dir, `${n}.cmdb`)));

/** Mean speed of the newest sample of both hands relative to the head, body heights per second (captured speed windows). */
function styleEnergy(db: MotionDatabase): number {
  const h = referenceHeight(db);
  let s = 0, n = 0;
  for (const hand of [db.left, db.right]) for (let w = 0; w < db.windows; w++) {
    if (db.windowAug[w] !== 1) continue;
    const o = w * hand.dims;
    const v = [51, 52, 53].map((i) => hand.features[o + i] * hand.scale[i] + hand.offset[i]);
    s += Math.hypot(...v) / h; n++;
  }
  return s / n;
}

describe.skipIf(!have)('input-energy moods', () => {
  it('thresholds are the midpoints of the tired, normal and happy styles\' hand speeds', () => {
    for (const fam of Object.keys(MOOD_THRESHOLDS)) {
      const [t, n, h] = ['tired', 'normal', 'happy'].map((s) => styleEnergy(load(`${fam}-${s}`)));
      expect(t).toBeLessThan(n); expect(n).toBeLessThan(h);
      expect(MOOD_THRESHOLDS[fam][0]).toBeCloseTo((t + n) / 2, 1);
      expect(MOOD_THRESHOLDS[fam][1]).toBeCloseTo((n + h) / 2, 1);
    }
  });

  it('a replayed tired walk picks "tired", a happy one "happy", a normal one neither', () => {
    for (const [style, want] of [['tired', 'tired'], ['happy', 'happy'], ['normal', 'normal']] as const) {
      const db = load(`walk-${style}`);
      const m = new EnergyMeter(db.meta.subjects[0].height);
      const input = new Float64Array(INPUT_FLOATS);
      const frames = db.meta.clips[0].frames;
      const votes: Record<string, number> = { tired: 0, normal: 0, happy: 0 };
      for (let f = 0; f < frames; f++) {
        clipInputFrame(db, 0, f, input);
        m.push(input);
        if (f > 180) votes[m.mood('walk')]++;
      }
      const top = Object.entries(votes).sort((a, b) => b[1] - a[1])[0][0];
      expect(top, `${style}: ${JSON.stringify(votes)}`).toBe(want);
    }
  });
});
