// One controller untracked for seconds: the tracked side keeps its accentuation, the other arm relaxes
// to the IK arm smoothly (no jump when the hand is lost or found), and the body is aligned on the tracked
// hand alone.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine } from '../src/engine/session.ts';
import { clipInputFrame, clipWorldPose } from '../src/engine/replay.ts';
import { J, JOINT_COUNT, LEFT_ARM, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IN_RIGHT_TRACKED, INPUT_FLOATS } from '../src/engine/types.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';

const dbFile = join(__dirname, '..', 'public', 'motiondb', 'boxing.cmdb');
const LOST = 400, FOUND = 700; // right controller untracked for 300 frames (3.3 s)

function dist(a: Float32Array, b: Float32Array, j: number, k = j): number {
  return Math.hypot(a[3 * j] - b[3 * k], a[3 * j + 1] - b[3 * k + 1], a[3 * j + 2] - b[3 * k + 2]);
}

function replay(db: MotionDatabase, lose: boolean, fallbackSeconds?: number) {
  const engine = createEngine(db, { params: fallbackSeconds === undefined ? {} : { fallbackSeconds } });
  engine.excludeClip(0, 0, 800);
  engine.setBody({ height: db.meta.subjects[0].height, armSpan: 0 });
  const input = new Float64Array(INPUT_FLOATS), pose = new Float32Array(POSE_FLOATS), prev = new Float32Array(POSE_FLOATS), truth = new Float32Array(POSE_FLOATS);
  let leftArmErr = 0, n = 0, worstStepAtChange = 0, worstStepSteady = 0;
  const ikRightWrist: number[] = [];
  for (let f = 0; f < 800; f++) {
    clipInputFrame(db, 0, f, input);
    if (lose && f >= LOST && f < FOUND) input[IN_RIGHT_TRACKED] = 0;
    engine.solve(input, pose);
    clipWorldPose(db, 0, f, truth);
    if (f >= LOST + 90 && f < FOUND) {
      for (const j of LEFT_ARM) leftArmErr += dist(pose, truth, j);
      n += LEFT_ARM.length;
      // The relaxed right wrist, relative to the chest.
      ikRightWrist.push(Math.hypot(pose[3 * J.rightHand] - pose[3 * J.chest], pose[3 * J.rightHand + 1] - pose[3 * J.chest + 1], pose[3 * J.rightHand + 2] - pose[3 * J.chest + 2]));
    }
    if (f > 0) {
      let step = 0;
      for (let j = 0; j < JOINT_COUNT; j++) step = Math.max(step, dist(pose, prev, j));
      const nearChange = (f >= LOST && f < LOST + 30) || (f >= FOUND && f < FOUND + 30);
      if (nearChange) worstStepAtChange = Math.max(worstStepAtChange, step);
      else if (f > 100) worstStepSteady = Math.max(worstStepSteady, step);
    }
    prev.set(pose);
  }
  return { leftArm: leftArmErr / Math.max(1, n), worstStepAtChange, worstStepSteady, relaxed: engine.accentuator.armRelaxed(1), ikRightWrist };
}

describe.skipIf(!existsSync(dbFile))('one controller untracked', () => {
  const db = readMotionDatabase(readFileSync(dbFile));
  it('keeps the tracked arm accentuated, relaxes the other, and never jumps when the hand is lost or found', () => {
    const both = replay(db, false), one = replay(db, true), instant = replay(db, true, 1e-3);
    // The tracked left arm is as good as with both hands (within 2 cm mean).
    expect(one.leftArm).toBeLessThan(both.leftArm + 0.02);
    // Losing or finding the hand moves no joint faster than the motion itself does elsewhere in the replay…
    expect(one.worstStepAtChange).toBeLessThan(Math.max(0.06, 1.2 * one.worstStepSteady));
    // …where an instant switch to the IK arm jumps (the glide is what keeps it smooth).
    expect(instant.worstStepAtChange).toBeGreaterThan(one.worstStepAtChange);
    // The relaxed hand hangs still near the body (the IK's holding pose), not wherever it was lost.
    const r = one.ikRightWrist;
    expect(Math.max(...r) - Math.min(...r)).toBeLessThan(0.08);
    expect(one.relaxed).toBeLessThan(0.05); // and it came back once found (1.1 s later: e^(−4))
  });
});
