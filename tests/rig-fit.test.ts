// RigFit (src/engine/rig/fit.ts): a pose on a rig with other proportions reaches the pose's wrists.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { rowInputFrame, rowWorldPose } from '../src/engine/replay.ts';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IN_LEFT_TRACKED, IN_RIGHT_TRACKED, INPUT_FLOATS } from '../src/engine/types.ts';
import { restPose } from '../src/engine/ik/proportions.ts';
import { ROTATION_FLOATS, RotationSolver, forwardKinematics } from '../src/engine/rig/rotations.ts';
import { RigFit } from '../src/engine/rig/fit.ts';

/** A rig with odd proportions (cool_loops-like): arms 0.8×, legs 1.25×, torso 0.9× of the canonical rest. */
function oddRig(): Float64Array {
  const r = restPose({ height: 1.7, armSpan: 0 }, new Float64Array(POSE_FLOATS));
  const off = new Float64Array(POSE_FLOATS);
  for (let j = 1; j < JOINT_COUNT; j++) for (let c = 0; c < 3; c++) off[3 * j + c] = r[3 * j + c] - r[3 * PARENTS[j] + c];
  const k = (j: number) => ([J.leftLowerArm, J.leftHand, J.rightLowerArm, J.rightHand].includes(j) ? 0.8
    : [J.leftLowerLeg, J.leftFoot, J.rightLowerLeg, J.rightFoot].includes(j) ? 1.25 : 0.9);
  const out = new Float64Array(POSE_FLOATS);
  out.set(r.subarray(0, 3));
  for (let j = 1; j < JOINT_COUNT; j++) for (let c = 0; c < 3; c++) out[3 * j + c] = out[3 * PARENTS[j] + c] + off[3 * j + c] * k(j);
  return out;
}

describe('RigFit', () => {
  it('puts an odd rig\'s wrists on the pose\'s wrists wherever its arms reach (boxing, 1000 frames)', () => {
    const db = readMotionDatabase(readFileSync(join(__dirname, '..', 'public', 'motiondb', 'boxing.cmdb')));
    const rig = oddRig();
    const fit = new RigFit(rig);
    const plain = new RotationSolver(rig);
    const pose = new Float32Array(POSE_FLOATS), input = new Float64Array(INPUT_FLOATS);
    const rot = new Float64Array(ROTATION_FLOATS), scratch = new Float64Array(ROTATION_FLOATS);
    const offsets = new Float64Array(POSE_FLOATS), fk = new Float64Array(POSE_FLOATS);
    for (let j = 1; j < JOINT_COUNT; j++) for (let c = 0; c < 3; c++) offsets[3 * j + c] = rig[3 * j + c] - rig[3 * PARENTS[j] + c];
    let reached = 0, worstReached = 0, plainMiss = 0;
    for (let r = 0; r < 1000; r++) {
      rowWorldPose(db, r, pose);
      rowInputFrame(db, r, r / 90, input);
      input[IN_LEFT_TRACKED] = 0; input[IN_RIGHT_TRACKED] = 0;
      expect(fit.solve(pose, input, rot)).toBe(true);
      // The rig posed by the fitted rotations (its own bone offsets, hips on the pose's hips).
      offsets[0] = pose[0]; offsets[1] = pose[1]; offsets[2] = pose[2];
      forwardKinematics(rot, offsets, fk, scratch);
      for (const [s, h] of [[0, J.leftHand], [1, J.rightHand]]) {
        const d = Math.hypot(fk[3 * h] - pose[3 * h], fk[3 * h + 1] - pose[3 * h + 1], fk[3 * h + 2] - pose[3 * h + 2]);
        if (fit.wristMiss[s] < 1e-9) { reached++; worstReached = Math.max(worstReached, d); }
      }
      // Without the fit: the same rig driven by the pose's rotations alone.
      plain.solve(pose, input, rot);
      forwardKinematics(rot, offsets, fk, scratch);
      plainMiss = Math.max(plainMiss, Math.hypot(fk[3 * J.rightHand] - pose[3 * J.rightHand], fk[3 * J.rightHand + 1] - pose[3 * J.rightHand + 1], fk[3 * J.rightHand + 2] - pose[3 * J.rightHand + 2]));
    }
    console.log(`RigFit: ${reached}/2000 wrists reachable, worst ${(worstReached * 1000).toFixed(3)} mm; rotations alone miss by up to ${(plainMiss * 100).toFixed(1)} cm`);
    expect(reached).toBeGreaterThan(1000);
    expect(worstReached).toBeLessThan(0.001);
    expect(plainMiss).toBeGreaterThan(0.03); // the fit is what closes the gap
  });
});
