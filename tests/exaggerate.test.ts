// Limb exaggeration (src/engine/exaggerate.ts): gain 1 is the identity bit for bit, through the whole
// engine too; other gains scale each tracked hand's offset from its (yaw-turned) shoulder.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { Exaggeration } from '../src/engine/exaggerate.ts';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine } from '../src/engine/session.ts';
import { clipInputFrame } from '../src/engine/replay.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { PROPORTIONS } from '../src/engine/ik/proportions.ts';
import {
  IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, INPUT_FLOATS, createInputFrame,
} from '../src/engine/types.ts';
import { rng } from './helpers/rng.ts';

const dbFile = join(__dirname, '..', 'public', 'motiondb', 'boxing.cmdb');

function frame(r: () => number): Float64Array {
  const f = createInputFrame();
  for (let i = 0; i < INPUT_FLOATS; i++) f[i] = (r() - 0.5) * 3;
  const yaw = r() * 6.28;
  f[IN_HEAD_QUAT] = 0; f[IN_HEAD_QUAT + 1] = Math.sin(yaw / 2); f[IN_HEAD_QUAT + 2] = 0; f[IN_HEAD_QUAT + 3] = Math.cos(yaw / 2);
  f[IN_LEFT_TRACKED] = 1; f[IN_RIGHT_TRACKED] = 1;
  return f;
}

describe('exaggeration', () => {
  it('gain 1 copies the frame bit for bit', () => {
    const r = rng(3), e = new Exaggeration();
    e.set(1, 1.83);
    for (let k = 0; k < 200; k++) {
      const f = frame(r), out = new Float64Array(INPUT_FLOATS);
      e.apply(f, out);
      expect(Array.from(out)).toEqual(Array.from(f));
    }
  });

  it('scales each tracked hand about its shoulder, turned with the head yaw; an untracked hand is left alone', () => {
    const e = new Exaggeration();
    const H = 1.6;
    e.set(2, H);
    const f = createInputFrame();
    // Head at (1, 1.5, −2), turned left by 90°: its left is +z.
    f[IN_HEAD_POS] = 1; f[IN_HEAD_POS + 1] = 1.5; f[IN_HEAD_POS + 2] = -2;
    f[IN_HEAD_QUAT + 1] = Math.SQRT1_2; f[IN_HEAD_QUAT + 3] = Math.SQRT1_2;
    const side = -PROPORTIONS.leftUpperArm[0] * H, down = (PROPORTIONS.head[1] - PROPORTIONS.leftUpperArm[1]) * H;
    const shoulderL = [1, 1.5 - down, -2 + side];
    f[IN_LEFT_POS] = shoulderL[0] - 0.1; f[IN_LEFT_POS + 1] = shoulderL[1] - 0.2; f[IN_LEFT_POS + 2] = shoulderL[2] + 0.05;
    f[IN_RIGHT_POS] = 0.7; f[IN_RIGHT_POS + 1] = 1; f[IN_RIGHT_POS + 2] = -2.4;
    f[IN_LEFT_TRACKED] = 1; f[IN_RIGHT_TRACKED] = 0;
    const out = new Float64Array(INPUT_FLOATS);
    e.apply(f, out);
    expect(out[IN_LEFT_POS]).toBeCloseTo(shoulderL[0] - 0.2, 9);
    expect(out[IN_LEFT_POS + 1]).toBeCloseTo(shoulderL[1] - 0.4, 9);
    expect(out[IN_LEFT_POS + 2]).toBeCloseTo(shoulderL[2] + 0.1, 9);
    for (const i of [IN_RIGHT_POS, IN_RIGHT_POS + 1, IN_RIGHT_POS + 2, IN_HEAD_POS, IN_HEAD_POS + 1, IN_HEAD_QUAT + 1]) expect(out[i]).toBe(f[i]);
    // Gains outside 1…2 are clamped.
    e.set(5, H); e.apply(f, out);
    expect(out[IN_LEFT_POS]).toBeCloseTo(shoulderL[0] - 0.2, 9);
    e.set(Number.NaN, H); expect(e.gain).toBe(1);
  });

  it.skipIf(!existsSync(dbFile))('gain 1 through the engine gives the same poses, bit for bit, as no exaggeration', () => {
    const db = readMotionDatabase(readFileSync(dbFile));
    const a = createEngine(db), b = createEngine(db);
    const e = new Exaggeration(); e.set(1, 1.7);
    const input = new Float64Array(INPUT_FLOATS), ex = new Float64Array(INPUT_FLOATS);
    const pa = new Float32Array(POSE_FLOATS), pb = new Float32Array(POSE_FLOATS);
    const e2 = new Exaggeration(); e2.set(1.5, 1.7);
    const c = createEngine(db), pc = new Float32Array(POSE_FLOATS);
    let differs = 0;
    for (let t = 0; t < 300; t++) {
      clipInputFrame(db, 0, t, input);
      a.solve(input, pa);
      e.apply(input, ex); b.solve(ex, pb);
      expect(pb).toEqual(pa);
      e2.apply(input, ex); c.solve(ex, pc);
      if (pc.some((v, i) => v !== pa[i])) differs++;
    }
    expect(differs).toBeGreaterThan(250); // and a real gain does change the avatar
  });
});
