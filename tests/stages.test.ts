// The accentuation pipeline's stages, each against a case with a known answer.
import { describe, expect, it } from 'vitest';
import { alignmentWeights, kovarYaw as kovarYawInto, rotateYaw as rotateYawBy } from '../src/engine/align.ts';
import { blendPoses, inverseDistanceWeights, JOINT_DRIVER, DISTANCE_EPSILON } from '../src/engine/blend.ts';
import { ewmaStep as ewmaStepInto, matchWeight as matchWeightInto, MW_STEP_WEIGHT } from '../src/engine/smooth.ts';
import { enforceBoneLengths, limitHingeAngle, setHingeLimit, translateJointTo } from '../src/engine/retarget.ts';
import { J, JOINT_COUNT, LEFT_ARM, PARENTS, POSE_FLOATS, RIGHT_ARM } from '../src/engine/skeleton.ts';
import { rng } from './helpers/rng.ts';

// Number-in, number-out views of the hot-path helpers, which pass reals through arrays.
const kovarYaw = (q: ArrayLike<number>, qo: number, s: ArrayLike<number>, so: number, n: number, c: ArrayLike<number>, centred: boolean) => {
  const out = new Float64Array(1); kovarYawInto(q, qo, s, so, n, c, centred, out, 0); return out[0];
};
const rotateYaw = (src: ArrayLike<number>, so: number, dst: Float64Array, d: number, n: number, theta: number) =>
  rotateYawBy(src, so, dst, d, n, Float64Array.of(theta, 1), 0);
const ewmaStep = (state: Float32Array, cur: ArrayLike<number>, w: number) => ewmaStepInto(state, cur, Float64Array.of(w), 0);
const matchWeight = (dist: number, scale: number, min: number, steps: number) => {
  const a = Float64Array.of(dist, scale, min, steps, 0, 0); matchWeightInto(a); return a[MW_STEP_WEIGHT];
};


/** Two hands' 9-sample head-relative trajectories: 18 xyz points. */
function handTrajectory(rand: () => number): Float64Array {
  const p = new Float64Array(54);
  for (let h = 0; h < 2; h++) {
    const x0 = (h ? 0.25 : -0.25) + 0.1 * rand(), y0 = -0.3 + 0.2 * rand(), z0 = -0.3 * rand();
    const vx = rand() - 0.5, vy = rand() - 0.5, vz = rand() - 0.5;
    for (let i = 0; i < 9; i++) {
      const t = i / 90;
      p.set([x0 + vx * t + 0.3 * t * t, y0 + vy * t, z0 + vz * t - 0.2 * t * t], h * 27 + 3 * i);
    }
  }
  return p;
}

describe('Kovar yaw alignment', () => {
  it('recovers a known yaw within 0.5° from a rotated copy, for either form of the equation', () => {
    const rand = rng(7);
    const c = alignmentWeights(9);
    for (let trial = 0; trial < 200; trial++) {
      const s = handTrajectory(rand);
      const truth = (rand() * 2 - 1) * Math.PI * 0.95;
      const q = new Float64Array(54);
      rotateYaw(s, 0, q, 0, 18, truth);
      for (const centred of [false, true]) {
        const got = kovarYaw(q, 0, s, 0, 18, c, centred);
        const err = Math.abs(Math.atan2(Math.sin(got - truth), Math.cos(got - truth)));
        expect(err * 180 / Math.PI).toBeLessThan(0.5);
      }
    }
  });

  it('still finds the yaw within 0.5° under 5 mm of noise', () => {
    const rand = rng(11);
    const c = alignmentWeights(9);
    const s = handTrajectory(rand);
    const q = new Float64Array(54);
    rotateYaw(s, 0, q, 0, 18, 0.7);
    for (let i = 0; i < 54; i++) q[i] += (rand() - 0.5) * 0.01;
    expect(Math.abs(kovarYaw(q, 0, s, 0, 18, c, false) - 0.7) * 180 / Math.PI).toBeLessThan(0.5);
  });

  it('weights rise in steps of 1/n to 1 at the newest sample', () => {
    const c = alignmentWeights(9);
    expect(c[8]).toBe(1);
    for (let i = 1; i < 9; i++) expect(c[i] - c[i - 1]).toBeCloseTo(1 / 9, 12);
  });
});

describe('inverse-distance blending', () => {
  it('normalised weights sum to one and favour the nearer match', () => {
    const w = new Float64Array(4);
    inverseDistanceWeights([0.5, 1, 2, 4], 4, w);
    expect(w.reduce((a, b) => a + b, 0)).toBeCloseTo(1, 12);
    expect(w[0]).toBeGreaterThan(w[1]);
    expect(w[0] / w[1]).toBeCloseTo((1 + DISTANCE_EPSILON) / (0.5 + DISTANCE_EPSILON), 9);
  });

  it('each arm follows only its own hand, everything else both, half each', () => {
    // Left matches are all pose A (every coordinate 1), right matches pose B (every coordinate 3).
    const nl = 3, nr = 2;
    const left = new Float32Array(nl * POSE_FLOATS).fill(1);
    const right = new Float32Array(nr * POSE_FLOATS).fill(3);
    const wl = new Float64Array(nl), wr = new Float64Array(nr);
    inverseDistanceWeights([1, 2, 3], nl, wl);
    inverseDistanceWeights([1, 5], nr, wr);
    const out = new Float32Array(POSE_FLOATS);
    blendPoses(left, wl, nl, right, wr, nr, out);
    for (let j = 0; j < JOINT_COUNT; j++) {
      const want = LEFT_ARM.includes(j) ? 1 : RIGHT_ARM.includes(j) ? 3 : 2;
      expect(out[3 * j]).toBeCloseTo(want, 6);
      expect(JOINT_DRIVER[j]).toBe(LEFT_ARM.includes(j) ? 0 : RIGHT_ARM.includes(j) ? 1 : 2);
    }
  });

  it('a hand without matches leaves its arm untouched and the body to the other hand', () => {
    const right = new Float32Array(POSE_FLOATS).fill(3);
    const wr = new Float64Array(1);
    inverseDistanceWeights([1], 1, wr);
    const out = new Float32Array(POSE_FLOATS).fill(-7);
    blendPoses(new Float32Array(0), new Float64Array(0), 0, right, wr, 1, out);
    for (let j = 0; j < JOINT_COUNT; j++) expect(out[3 * j]).toBe(LEFT_ARM.includes(j) ? -7 : 3);
  });
});

describe('match-weighted moving average', () => {
  it('is p_t = w p_t + (1 − w) p_{t−1}', () => {
    const state = Float32Array.from([1, 2, 3]);
    ewmaStep(state, [5, 6, 7], 0.25);
    expect(Array.from(state)).toEqual([2, 3, 4]);
    ewmaStep(state, [0, 0, 0], 1);
    expect(Array.from(state)).toEqual([0, 0, 0]);
    ewmaStep(state, [9, 9, 9], 0);
    expect(Array.from(state)).toEqual([0, 0, 0]);
  });

  it('matches the paper formula over a sequence, and two 45 Hz steps equal one 90 Hz step squared', () => {
    const rand = rng(3);
    const state = new Float32Array(1);
    let ref = 0;
    for (let t = 0; t < 100; t++) {
      const x = rand(), w = rand();
      ewmaStep(state, [x], w);
      ref = w * x + (1 - w) * ref;
      expect(state[0]).toBeCloseTo(ref, 5);
    }
    const w90 = matchWeight(1, 2, 0, 1);
    const w45 = matchWeight(1, 2, 0, 2);
    expect(1 - w45).toBeCloseTo((1 - w90) ** 2, 12);
    expect(matchWeight(1e9, 2, 0.15, 1)).toBeCloseTo(0.15, 12);
    expect(matchWeight(0, 2, 0.15, 1)).toBe(1);
  });
});

describe('retargeting', () => {
  it('bone scaling keeps every bone length exact and the directions unchanged', () => {
    const rand = rng(5);
    const pose = new Float32Array(POSE_FLOATS);
    for (let i = 0; i < POSE_FLOATS; i++) pose[i] = rand() - 0.5;
    const before = pose.slice();
    const lengths = new Float64Array(JOINT_COUNT);
    for (let j = 1; j < JOINT_COUNT; j++) lengths[j] = 0.05 + 0.4 * rand();
    enforceBoneLengths(pose, lengths, new Float32Array(POSE_FLOATS));
    for (let j = 1; j < JOINT_COUNT; j++) {
      const p = PARENTS[j];
      const d = [0, 1, 2].map((a) => pose[3 * j + a] - pose[3 * p + a]);
      const d0 = [0, 1, 2].map((a) => before[3 * j + a] - before[3 * p + a]);
      const len = Math.hypot(...d), len0 = Math.hypot(...d0);
      expect(len).toBeCloseTo(lengths[j], 5);
      for (let a = 0; a < 3; a++) expect(d[a] / len).toBeCloseTo(d0[a] / len0, 5);
    }
    translateJointTo(pose, J.head, Float32Array.from({ length: POSE_FLOATS }, (_, i) => (i === 0 ? 1 : i === 1 ? 2 : i === 2 ? 3 : 0)), 0);
    expect([pose[3 * J.head], pose[3 * J.head + 1], pose[3 * J.head + 2]].map((v) => +v.toFixed(5))).toEqual([1, 2, 3]);
  });

  it('a hinge folded tighter than the limit is opened to it, keeping the bone length', () => {
    const pose = new Float32Array(POSE_FLOATS);
    const a = J.leftUpperArm, b = J.leftLowerArm, c = J.leftHand;
    pose.set([0, 0, 0], 3 * a); pose.set([0.3, 0, 0], 3 * b); pose.set([0.05, 0.01, 0], 3 * c); // ~2° fold
    limitHingeAngle(pose, a, b, c, setHingeLimit(new Float64Array(2), (20 * Math.PI) / 180));
    const u = [0, 1, 2].map((i) => pose[3 * a + i] - pose[3 * b + i]);
    const v = [0, 1, 2].map((i) => pose[3 * c + i] - pose[3 * b + i]);
    const ang = Math.acos((u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (Math.hypot(...u) * Math.hypot(...v)));
    expect(ang * 180 / Math.PI).toBeCloseTo(20, 3);
    expect(Math.hypot(...v)).toBeCloseTo(Math.hypot(0.25, 0.01), 5);
    // An open elbow is left alone.
    pose.set([0.6, 0, 0], 3 * c);
    limitHingeAngle(pose, a, b, c, setHingeLimit(new Float64Array(2), (20 * Math.PI) / 180));
    expect(pose[3 * c]).toBeCloseTo(0.6, 6);
  });
});
