// The rotation solver (src/engine/rig/rotations.ts): positions → bone rotations for skinned bodies.
import { describe, expect, it } from 'vitest';
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { quat, vec3 } from 'gl-matrix';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { rowInputFrame, rowWorldPose } from '../src/engine/replay.ts';
import { J, JOINT_COUNT, JOINT_NAMES, PARENTS, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IN_HEAD_QUAT, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_QUAT, IN_RIGHT_TRACKED, INPUT_FLOATS, createInputFrame } from '../src/engine/types.ts';
import { restPose } from '../src/engine/ik/proportions.ts';
import { BRANCH_CHILD, ROTATION_FLOATS, RotationSolver, forwardKinematics } from '../src/engine/rig/rotations.ts';
import { rng } from './helpers/rng.ts';

const DEG = 180 / Math.PI;
const DB_DIR = join(__dirname, '..', 'public', 'motiondb');
const REST = restPose({ height: 1.75, armSpan: 0 }, new Float64Array(POSE_FLOATS));

function angleBetweenQuats(a: ArrayLike<number>, ao: number, b: ArrayLike<number>, bo: number): number {
  const d = Math.abs(a[ao] * b[bo] + a[ao + 1] * b[bo + 1] + a[ao + 2] * b[bo + 2] + a[ao + 3] * b[bo + 3]);
  return 2 * Math.acos(Math.min(1, d)) * DEG;
}

function dirAngle(pose: ArrayLike<number>, c: number, prev: ArrayLike<number>): number {
  const p = PARENTS[c];
  const a = [0, 1, 2].map((k) => pose[3 * c + k] - pose[3 * p + k]);
  const b = [0, 1, 2].map((k) => prev[3 * c + k] - prev[3 * p + k]);
  const la = Math.hypot(...a), lb = Math.hypot(...b);
  if (la < 1e-6 || lb < 1e-6) return 0;
  return Math.acos(Math.max(-1, Math.min(1, (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb)))) * DEG;
}

/** The child whose direction a joint's primary axis follows (single-child parents only). */
const ONLY_CHILD = new Int8Array(JOINT_COUNT).fill(-1);
for (let c = 1; c < JOINT_COUNT; c++) if (!BRANCH_CHILD[c]) ONLY_CHILD[PARENTS[c]] = c;

/** Rotates every joint of `pose` about the point `o` by q, and the head orientation of `input` likewise. */
function rotatePose(pose: Float64Array, input: Float64Array, q: Float64Array, o: number[], outPose: Float64Array, outInput: Float64Array): void {
  const v = new Float64Array(3);
  for (let j = 0; j < JOINT_COUNT; j++) {
    vec3.set(v, pose[3 * j] - o[0], pose[3 * j + 1] - o[1], pose[3 * j + 2] - o[2]);
    vec3.transformQuat(v, v, q);
    outPose[3 * j] = v[0] + o[0]; outPose[3 * j + 1] = v[1] + o[1]; outPose[3 * j + 2] = v[2] + o[2];
  }
  outInput.set(input);
  for (const off of [IN_HEAD_QUAT, IN_LEFT_QUAT, IN_RIGHT_QUAT]) {
    const h = input.subarray(off, off + 4), r = new Float64Array(4);
    quat.multiply(r, q, h);
    outInput.set(r, off);
  }
}

const dbFiles = readdirSync(DB_DIR).filter((f) => f.endsWith('.cmdb')).sort();

describe('rotation solver', () => {
  it('finds the shipped databases', () => { expect(dbFiles.length).toBeGreaterThan(2); });

  it.each(dbFiles)('%s: first 1000 frames round-trip within 1 mm, bone directions within 2°, no twist jump > 30°', (file) => {
    const db = readMotionDatabase(readFileSync(join(DB_DIR, file)));
    const solver = new RotationSolver(REST);
    const pose = new Float32Array(POSE_FLOATS), prevPose = new Float32Array(POSE_FLOATS);
    const input = new Float64Array(INPUT_FLOATS);
    const rot = new Float32Array(ROTATION_FLOATS), offsets = new Float64Array(POSE_FLOATS);
    const fk = new Float64Array(POSE_FLOATS), scratch = new Float64Array(ROTATION_FLOATS);
    const prevGlobal = new Float64Array(ROTATION_FLOATS);
    const clipOfRow = new Int32Array(db.poses.length / POSE_FLOATS).fill(-1);
    db.meta.clips.forEach((c, i) => clipOfRow.fill(i, c.poseOffset, c.poseOffset + c.frames));
    const frames = Math.min(1000, db.meta.frames);
    let maxErr = 0, maxDir = 0, maxJump = 0, maxBranch = 0, jumpAt = '';
    for (let r = 0; r < frames; r++) {
      rowWorldPose(db, r, pose);
      rowInputFrame(db, r, r / 90, input);
      // The databases hold no wrist orientations: the hands follow the forearms.
      input[IN_LEFT_TRACKED] = 0; input[IN_RIGHT_TRACKED] = 0;
      const newClip = r === 0 || clipOfRow[r] !== clipOfRow[r - 1];
      if (newClip) solver.reset();
      expect(solver.solve(pose, input, rot)).toBe(true);
      solver.boneOffsets(offsets);
      forwardKinematics(rot, offsets, fk, scratch);
      for (let i = 0; i < POSE_FLOATS; i++) maxErr = Math.max(maxErr, Math.abs(fk[i] - pose[i]));
      const g = solver.global;
      // Bone directions: each single-child bone's rotated rest direction against the measured one.
      const v = new Float64Array(3), rest = new Float64Array(3);
      for (let j = 0; j < JOINT_COUNT; j++) {
        const c = ONLY_CHILD[j];
        if (c < 0) continue;
        const len = Math.hypot(pose[3 * c] - pose[3 * j], pose[3 * c + 1] - pose[3 * j + 1], pose[3 * c + 2] - pose[3 * j + 2]);
        if (len < 1e-4) continue; // a zero-length bone has no direction
        vec3.set(rest, REST[3 * c] - REST[3 * j], REST[3 * c + 1] - REST[3 * j + 1], REST[3 * c + 2] - REST[3 * j + 2]);
        vec3.transformQuat(v, rest, g.subarray(4 * j, 4 * j + 4));
        const cos = (v[0] * (pose[3 * c] - pose[3 * j]) + v[1] * (pose[3 * c + 1] - pose[3 * j + 1]) + v[2] * (pose[3 * c + 2] - pose[3 * j + 2])) / (vec3.length(v) * len);
        maxDir = Math.max(maxDir, Math.acos(Math.min(1, cos)) * DEG);
      }
      // Branch children (leg roots, spine, neck, shoulders) against the mannequin's rest shape: reported only,
      // the data's own pelvis and shoulder girdle differ from it per subject.
      for (let c = 1; c < JOINT_COUNT; c++) {
        if (!BRANCH_CHILD[c]) continue;
        const p = PARENTS[c];
        const len = Math.hypot(pose[3 * c] - pose[3 * p], pose[3 * c + 1] - pose[3 * p + 1], pose[3 * c + 2] - pose[3 * p + 2]);
        if (len < 1e-3) continue;
        vec3.set(rest, REST[3 * c] - REST[3 * p], REST[3 * c + 1] - REST[3 * p + 1], REST[3 * c + 2] - REST[3 * p + 2]);
        vec3.transformQuat(v, rest, g.subarray(4 * p, 4 * p + 4));
        const cos = (v[0] * (pose[3 * c] - pose[3 * p]) + v[1] * (pose[3 * c + 1] - pose[3 * p + 1]) + v[2] * (pose[3 * c + 2] - pose[3 * p + 2])) / (vec3.length(v) * len);
        maxBranch = Math.max(maxBranch, Math.acos(Math.min(1, cos)) * DEG);
      }
      // Continuity: a bone's rotation may change by more than its direction did by 30° at most.
      if (!newClip) {
        for (let j = 0; j < JOINT_COUNT; j++) {
          // A leaf (head, hands, toes) is measured against its parent bone's direction change.
          const c = ONLY_CHILD[j] >= 0 ? ONLY_CHILD[j] : ONLY_CHILD[PARENTS[j]] >= 0 ? ONLY_CHILD[PARENTS[j]] : -1;
          const made = c >= 0 ? dirAngle(pose, c, prevPose) : 0;
          const jump = angleBetweenQuats(g, 4 * j, prevGlobal, 4 * j) - made;
          if (jump > maxJump) { maxJump = jump; jumpAt = `${JOINT_NAMES[j]} at row ${r}`; }
        }
      }
      prevGlobal.set(g);
      prevPose.set(pose);
    }
    console.log(`${file}: ${frames} frames, round trip ${(maxErr * 1000).toFixed(3)} mm, bone directions ${maxDir.toFixed(3)}°, ` +
      `largest rotation change beyond the direction change ${maxJump.toFixed(1)}° (${jumpAt}), branch children vs the rest shape ${maxBranch.toFixed(1)}°`);
    expect(maxErr).toBeLessThan(0.001);
    expect(maxDir).toBeLessThan(2);
    expect(maxJump).toBeLessThan(30);
  });

  for (const [name, axis, about] of [
    ['a 360° turn', [0, 1, 0], 'hips'],
    ['a handstand-like inversion (a full turn about the lateral axis)', [1, 0, 0], 'hips'],
    ['a cartwheel (a full turn about the forward axis)', [0, 0, 1], 'hips'],
  ] as const) {
    it(`is continuous over ${name}: local rotations stay put, no jump`, () => {
      // A natural pose (elbows and knees bent), from the boxing database.
      const db = readMotionDatabase(readFileSync(join(DB_DIR, 'boxing.cmdb')));
      const base32 = new Float32Array(POSE_FLOATS);
      rowWorldPose(db, 200, base32);
      const base = Float64Array.from(base32);
      const input = createInputFrame();
      rowInputFrame(db, 200, 0, input);
      input[IN_LEFT_TRACKED] = 0; input[IN_RIGHT_TRACKED] = 0;
      const solver = new RotationSolver(REST);
      const o = [base[3 * J[about]], base[3 * J[about] + 1], base[3 * J[about] + 2]];
      const q = new Float64Array(4), pose = new Float64Array(POSE_FLOATS), inp = new Float64Array(INPUT_FLOATS);
      const rot = new Float64Array(ROTATION_FLOATS), first = new Float64Array(ROTATION_FLOATS);
      const prevG = new Float64Array(ROTATION_FLOATS);
      let maxStep = 0, maxLocalDrift = 0, maxFootDrift = 0;
      const STEP = 2;
      for (let k = 0; k <= 360 / STEP; k++) {
        quat.setAxisAngle(q, axis as unknown as Float64Array, (k * STEP) / DEG);
        rotatePose(base, input, q, o, pose, inp);
        expect(solver.solve(pose, inp, rot)).toBe(true);
        if (k === 0) first.set(rot);
        else for (let j = 0; j < JOINT_COUNT; j++) maxStep = Math.max(maxStep, angleBetweenQuats(solver.global, 4 * j, prevG, 4 * j));
        for (let j = 1; j < JOINT_COUNT; j++) {
          const d = angleBetweenQuats(rot, 4 * j, first, 4 * j);
          // The feet follow the floor normal while the shins stand upright: they may turn, not jump.
          if (j === J.leftFoot || j === J.rightFoot || j === J.leftToes || j === J.rightToes) maxFootDrift = Math.max(maxFootDrift, d);
          else maxLocalDrift = Math.max(maxLocalDrift, d);
        }
        prevG.set(solver.global);
      }
      console.log(`${name}: largest step of any bone ${maxStep.toFixed(2)}° per ${STEP}° of turn, local drift ${maxLocalDrift.toFixed(3)}° (feet ${maxFootDrift.toFixed(1)}°)`);
      expect(maxLocalDrift).toBeLessThan(0.5);
      expect(maxStep).toBeLessThan(STEP + 10);
      // The sign of every local quaternion stays in one hemisphere through the turn.
      for (let j = 1; j < JOINT_COUNT; j++) {
        expect(rot[4 * j] * first[4 * j] + rot[4 * j + 1] * first[4 * j + 1] + rot[4 * j + 2] * first[4 * j + 2] + rot[4 * j + 3] * first[4 * j + 3], JOINT_NAMES[j]).toBeGreaterThan(0.9);
      }
    });
  }

  it('follows the headset and the controllers: head = headset, hand = grip · constant', () => {
    const solver = new RotationSolver(REST);
    const input = createInputFrame();
    const r = rng(5), q = new Float64Array(4), rot = new Float64Array(ROTATION_FLOATS);
    const pose = Float64Array.from(REST);
    for (let i = 0; i < 50; i++) {
      quat.set(q, r() - 0.5, r() - 0.5, r() - 0.5, r() - 0.5); quat.normalize(q, q);
      input.set(q, IN_HEAD_QUAT);
      const h2 = new Float64Array(4); quat.set(h2, r() - 0.5, r() - 0.5, r() - 0.5, r() - 0.5); quat.normalize(h2, h2);
      input.set(h2, IN_RIGHT_QUAT);
      input[IN_RIGHT_TRACKED] = 1;
      solver.solve(pose, input, rot);
      expect(angleBetweenQuats(solver.global, 4 * J.head, q, 0)).toBeLessThan(1e-3);
      // The right hand's rotation relative to the grip is the same constant every time.
      const rel = new Float64Array(4), inv = new Float64Array(4);
      quat.conjugate(inv, h2); quat.multiply(rel, inv, solver.global.subarray(4 * J.rightHand, 4 * J.rightHand + 4));
      const rel0 = new Float64Array(4);
      if (i === 0) (globalThis as { __rel0?: Float64Array }).__rel0 = Float64Array.from(rel);
      rel0.set((globalThis as { __rel0?: Float64Array }).__rel0!);
      expect(angleBetweenQuats(rel, 0, rel0, 0)).toBeLessThan(1e-3);
    }
    // The grip's forearm axis points from the wrist to the elbow: at a rest hand (fingers along +X for the
    // right hand), the grip's +forearmAxis is −X in the world.
    const g = new Float64Array(4);
    quat.conjugate(g, (globalThis as { __rel0?: Float64Array }).__rel0!); // grip in the hand's rest frame
    const v = vec3.transformQuat(new Float64Array(3), Float64Array.of(0, 0.537, 0.844), g);
    expect(v[0]).toBeLessThan(-0.99);
  });

  it('is NaN-free and unit-length on 100,000 random frames (coincident joints, NaN, huge values, bad quaternions)', () => {
    const solver = new RotationSolver(REST);
    const r = rng(42);
    const pose = new Float64Array(POSE_FLOATS), input = createInputFrame(), rot = new Float64Array(ROTATION_FLOATS);
    rot.fill(0); for (let j = 0; j < JOINT_COUNT; j++) rot[4 * j + 3] = 1;
    let rejected = 0;
    for (let n = 0; n < 100_000; n++) {
      const mode = r();
      for (let i = 0; i < POSE_FLOATS; i++) {
        const u = r();
        pose[i] = mode < 0.3 ? REST[i] + (r() - 0.5) * 0.2 // near the rest pose
          : mode < 0.5 ? (r() - 0.5) * 4 // anywhere
            : mode < 0.6 ? Math.round((r() - 0.5) * 2) * 0.3 // many coincident joints
              : mode < 0.65 ? 0 // everything at one point
                : REST[i] * (r() < 0.5 ? -1 : 1) + (u < 0.001 ? NaN : u < 0.002 ? 1e30 : 0);
      }
      for (let i = IN_HEAD_QUAT; i < IN_RIGHT_QUAT + 4; i++) input[i] = r() < 0.02 ? NaN : r() < 0.02 ? 0 : r() - 0.5;
      input[IN_LEFT_TRACKED] = r() < 0.5 ? 1 : 0; input[IN_RIGHT_TRACKED] = r() < 0.5 ? 1 : 0;
      if (!solver.solve(pose, input, rot)) rejected++;
      for (let j = 0; j < JOINT_COUNT; j++) {
        const l = Math.hypot(rot[4 * j], rot[4 * j + 1], rot[4 * j + 2], rot[4 * j + 3]);
        if (!(Math.abs(l - 1) < 1e-6)) throw new Error(`frame ${n}: joint ${JOINT_NAMES[j]} rotation length ${l}`);
      }
    }
    expect(rejected).toBeGreaterThan(0); // the NaN frames were refused, not drawn
    expect(rejected).toBeLessThan(20_000);
  });
});
