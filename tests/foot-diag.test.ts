// The foot-lock diagnosis's cost decomposition (eval/foot-diag.ts addOracleFrame) on a hand-built frame, and the
// engine's diagnostic contact input (Accentuator.contactOverride) that its --oracle-engine mode feeds.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { addOracleFrame, COST_CLASSES, COST_GROUPS, emptyOracleCost, mergeOracleCost, stateClass } from '../eval/foot-diag.ts';
import { J, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { FOOT_BLEND_L, FOOT_BLEND_R, FOOT_LOCKED_L, FOOT_LOCKED_R } from '../src/engine/foot-lock.ts';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine } from '../src/engine/session.ts';
import { clipInputFrame } from '../src/engine/replay.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';

const cell = (group: (typeof COST_GROUPS)[number], cls: (typeof COST_CLASSES)[number]) => COST_GROUPS.indexOf(group) * COST_CLASSES.length + COST_CLASSES.indexOf(cls);

describe('foot-diag cost decomposition', () => {
  it('puts each joint\'s (locked − unlocked) error in its group and its foot\'s class, and the held offset\'s β', () => {
    const off = new Float32Array(POSE_FLOATS), locked = new Float32Array(POSE_FLOATS), truth = new Float32Array(POSE_FLOATS);
    const x = (p: Float32Array, j: number, v: number) => { p[3 * j] = v; };
    // The left foot is held 10 cm along x from the pose's, its knee moved 5 cm; the truth's ankle is 2 cm along.
    x(locked, J.leftFoot, 0.1); x(locked, J.leftLowerLeg, 0.05); x(truth, J.leftFoot, 0.02);
    const free = [J.hips, J.leftLowerLeg, J.leftFoot, J.rightFoot];
    const c = emptyOracleCost();
    addOracleFrame(c, free, locked, 0, off, 0, truth, 0, [0, 3], [1, 0]);
    expect(c.frames).toBe(1);
    expect(c.cost[cell('ankles', 'held')]).toBeCloseTo(0.08 - 0.02, 6);
    expect(c.cost[cell('knees', 'held')]).toBeCloseTo(0.05, 6);
    expect(c.cost[cell('hips', 'held')]).toBeCloseTo(0, 9); // the trunk takes the lower class of the two feet
    expect(c.count[cell('ankles', 'free')]).toBe(1); // the right foot, free
    expect(c.cost.reduce((s, v) => s + v, 0)).toBeCloseTo(0.11, 6);
    expect(c.errOff).toBeCloseTo(0.02, 6);
    // β = ⟨d, e⟩ / ⟨d, d⟩ with d = 0.1 and e = truth − pose: ankle 0.02 → 0.2, knee and hips 0.
    expect(c.de[2] / c.dd).toBeCloseTo(0.2, 6);
    expect(c.de[1] / c.dd).toBeCloseTo(0, 9);
    expect([c.held, c.heldPlanted]).toEqual([1, 1]);
    const all = emptyOracleCost();
    mergeOracleCost(all, c); mergeOracleCost(all, c);
    expect(all.frames).toBe(2);
    expect(all.cost[cell('ankles', 'held')]).toBeCloseTo(0.12, 6);
  });

  it('reads a foot\'s class from footStateBits: held, lock-in, release, free', () => {
    expect(stateClass(FOOT_LOCKED_L, 0)).toBe(0);
    expect(stateClass(FOOT_LOCKED_L | FOOT_BLEND_L, 0)).toBe(1);
    expect(stateClass(FOOT_BLEND_R, 1)).toBe(2);
    expect(stateClass(FOOT_LOCKED_R, 0)).toBe(3);
    expect(stateClass(FOOT_LOCKED_R, 1)).toBe(0);
  });
});

const dbFile = join(__dirname, '..', 'public', 'motiondb', 'boxing.cmdb');

describe.skipIf(!existsSync(dbFile))('Accentuator.contactOverride', () => {
  it('replaces the matched windows\' contact weight the foot lock reads', () => {
    const b = readFileSync(dbFile);
    const db = readMotionDatabase(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
    const held = 0, subject = db.meta.clips[held].subject;
    const keep = new Uint8Array(db.windows);
    for (let w = 0; w < db.windows; w++) keep[w] = db.windowSubject[w] === subject ? 0 : 1;
    const locks = (override: Float64Array | null) => {
      const engine = createEngine(db);
      engine.keepWindows(keep);
      engine.setBody({ height: db.meta.subjects[subject].height, armSpan: 0 });
      engine.accentuator.contactOverride = override;
      const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS);
      let weight = 0;
      for (let f = 0; f < 900; f++) { clipInputFrame(db, held, f, input); engine.solve(input, out); weight += engine.accentuator.footLock.weight[0]; }
      return [engine.accentuator.footLock.locks, weight / 900];
    };
    const [own] = locks(null), [never, w0] = locks(new Float64Array([0, 0])), [always, w1] = locks(new Float64Array([1, 1]));
    expect(own).toBeGreaterThan(0); // the boxer's own stances lock
    expect(never).toBe(0);
    expect(w0).toBe(0);
    expect(always).toBeGreaterThan(0);
    expect(w1).toBeGreaterThan(0.95);
  });
});
