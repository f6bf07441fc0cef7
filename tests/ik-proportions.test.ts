// Skeleton proportions, rest pose and calibration (src/engine/ik/proportions.ts, calibration.ts).
import { describe, expect, it } from 'vitest';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../src/engine/skeleton.ts';
import {
  IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME, createInputFrame, type BodyCalibration,
} from '../src/engine/types.ts';
import {
  DEFAULT_SPAN_RATIO, HAND_TIP, IkSolver, MAX_HEIGHT, PROPORTIONS, StandingHeightEstimator, STILL_TAU, TPoseSpanDetector, armSpanFromWrists,
  wristsFromArmSpan,
  boneLengthsForBody, handTipLength, heightFromHeadY, resolveBody, restOffsets, restPose, standingHeadHeight,
} from '../src/engine/ik/index.ts';

const BODIES: BodyCalibration[] = [
  { height: 1.7, armSpan: 0 }, { height: 1.5, armSpan: 0 }, { height: 1.95, armSpan: 2.05 },
  { height: 1.6, armSpan: 1.5 }, { height: 1.0, armSpan: 0 },
];

function dist(p: ArrayLike<number>, i: number, j: number): number {
  return Math.hypot(p[3 * i] - p[3 * j], p[3 * i + 1] - p[3 * j + 1], p[3 * i + 2] - p[3 * j + 2]);
}

describe('ik proportions', () => {
  it('boneLengthsForBody: 21 lengths from parent, root 0, all positive, matching the rest pose', () => {
    for (const b of BODIES) {
      const len = boneLengthsForBody(b), rest = restPose(b, new Float32Array(POSE_FLOATS));
      expect(len).toBeInstanceOf(Float32Array);
      expect(len.length).toBe(JOINT_COUNT);
      expect(len[J.hips]).toBe(0);
      for (let j = 1; j < JOINT_COUNT; j++) {
        expect(len[j]).toBeGreaterThan(0.01);
        expect(Math.abs(dist(rest, j, PARENTS[j]) - len[j])).toBeLessThan(1e-6);
      }
      // Float64Array output too.
      const l64 = boneLengthsForBody(b, new Float64Array(JOINT_COUNT));
      for (let j = 0; j < JOINT_COUNT; j++) expect(l64[j]).toBeCloseTo(len[j], 6);
    }
  });

  it('the default arm span is 1.0 × height and bones scale with height', () => {
    expect(DEFAULT_SPAN_RATIO).toBeCloseTo(1, 12);
    const a = boneLengthsForBody({ height: 1.7, armSpan: 0 }), b = boneLengthsForBody({ height: 1.36, armSpan: 0 });
    for (let j = 1; j < JOINT_COUNT; j++) expect(b[j] / a[j]).toBeCloseTo(0.8, 5);
  });

  it('restPose: standing T-pose facing −Z, left at −X, feet on the floor, head at 0.89 H', () => {
    for (const b of BODIES) {
      const h = resolveBody(b).height, p = restPose(b, new Float64Array(POSE_FLOATS));
      expect(p[3 * J.head + 1]).toBeCloseTo(PROPORTIONS.head[1] * h, 9);
      expect(standingHeadHeight(b)).toBeCloseTo(p[3 * J.head + 1], 9);
      expect(p[3 * J.leftHand]).toBeLessThan(0);
      expect(p[3 * J.rightHand]).toBeGreaterThan(0);
      expect(p[3 * J.leftToes + 2]).toBeLessThan(p[3 * J.leftFoot + 2]); // toes ahead (−Z)
      for (const j of [J.leftFoot, J.rightFoot, J.leftToes, J.rightToes]) {
        expect(p[3 * j + 1]).toBeGreaterThan(0);
        expect(p[3 * j + 1]).toBeLessThan(0.05 * h);
      }
      // Symmetric.
      expect(p[3 * J.rightLowerArm]).toBeCloseTo(-p[3 * J.leftLowerArm], 12);
      // Arms horizontal.
      expect(p[3 * J.leftHand + 1]).toBeCloseTo(p[3 * J.leftUpperArm + 1], 12);
    }
  });

  it('the T-pose arm span (wrists + hand tips) equals the calibrated arm span exactly', () => {
    for (const b of BODIES) {
      const r = resolveBody(b), p = restPose(b, new Float64Array(POSE_FLOATS));
      const span = p[3 * J.rightHand] - p[3 * J.leftHand] + 2 * handTipLength(b);
      expect(span).toBeCloseTo(r.armSpan, 9);
      if (b.armSpan > 0) expect(span).toBeCloseTo(b.armSpan, 9);
    }
  });

  it('arm span scales only the arms', () => {
    const a = boneLengthsForBody({ height: 1.7, armSpan: 0 }), b = boneLengthsForBody({ height: 1.7, armSpan: 1.85 });
    for (let j = 0; j < JOINT_COUNT; j++) {
      const arm = [J.leftLowerArm, J.leftHand, J.rightLowerArm, J.rightHand].includes(j);
      if (arm) expect(b[j]).toBeGreaterThan(a[j] * 1.05);
      else expect(b[j]).toBeCloseTo(a[j], 7);
    }
  });

  it('resolveBody defaults and clamps bad calibrations', () => {
    expect(resolveBody({ height: NaN, armSpan: NaN }).height).toBe(1.7);
    expect(resolveBody({ height: -3, armSpan: 0 }).height).toBe(1.7);
    expect(resolveBody({ height: 9, armSpan: 0 }).height).toBe(MAX_HEIGHT);
    expect(resolveBody({ height: 1.7, armSpan: 0 }).armSpan).toBeCloseTo(1.7, 12);
    expect(resolveBody({ height: 1.7, armSpan: 5 }).armSpan).toBeCloseTo(1.2 * 1.7, 12);
    expect(resolveBody(null).height).toBe(1.7);
    const len = boneLengthsForBody({ height: Infinity, armSpan: -1 });
    for (let j = 0; j < JOINT_COUNT; j++) expect(Number.isFinite(len[j])).toBe(true);
  });

  it('restOffsets are the parent-relative rest pose', () => {
    const b = BODIES[2], p = restPose(b, new Float64Array(POSE_FLOATS)), o = restOffsets(b, new Float64Array(POSE_FLOATS));
    for (let j = 1; j < JOINT_COUNT; j++) {
      for (let c = 0; c < 3; c++) expect(o[3 * j + c]).toBeCloseTo(p[3 * j + c] - p[3 * PARENTS[j] + c], 12);
    }
  });

  it('the solver exposes the same bone lengths', () => {
    const b = BODIES[2], s = new IkSolver(b), len = boneLengthsForBody(b);
    expect(Array.from(s.boneLengths)).toEqual(Array.from(len));
    s.setBody(BODIES[1]);
    expect(Array.from(s.boneLengths)).toEqual(Array.from(boneLengthsForBody(BODIES[1])));
  });
});

describe('ik calibration', () => {
  it('heightFromHeadY and armSpanFromWrists invert the proportions', () => {
    for (const b of BODIES) {
      const r = resolveBody(b), p = restPose(b, new Float64Array(POSE_FLOATS));
      expect(heightFromHeadY(p[3 * J.head + 1])).toBeCloseTo(r.height, 9);
      expect(armSpanFromWrists(p[3 * J.rightHand] - p[3 * J.leftHand], r.height)).toBeCloseTo(r.armSpan, 9);
    }
    expect(HAND_TIP).toBeGreaterThan(0);
  });

  it('wristsFromArmSpan inverts armSpanFromWrists', () => {
    for (const [span, h] of [[1.7, 1.7], [1.5, 1.62], [2.1, 1.9]]) {
      expect(armSpanFromWrists(wristsFromArmSpan(span, h), h)).toBeCloseTo(span, 12);
    }
  });

  describe('TPoseSpanDetector', () => {
    /** A frame at time t: head at 1.6 m, wrists at head height − drop, `apart` metres apart, plus a wobble. */
    const frame = (f: Float64Array, t: number, apart: number, drop = 0.2, wobble = 0) => {
      f[IN_TIME] = t;
      f[IN_HEAD_POS] = 0; f[IN_HEAD_POS + 1] = 1.6; f[IN_HEAD_POS + 2] = 0;
      f[IN_LEFT_POS] = -apart / 2 + wobble; f[IN_LEFT_POS + 1] = 1.6 - drop; f[IN_LEFT_POS + 2] = 0;
      f[IN_RIGHT_POS] = apart / 2; f[IN_RIGHT_POS + 1] = 1.6 - drop; f[IN_RIGHT_POS + 2] = 0;
      f[IN_LEFT_TRACKED] = 1; f[IN_RIGHT_TRACKED] = 1;
    };
    const wrists = wristsFromArmSpan(1.74, 1.7);

    it('takes the span from a T-pose held for the hold time, not before', () => {
      const d = new TPoseSpanDetector(0.5, 10), f = createInputFrame();
      d.start(0, 1.7);
      // Arms down for a second (wrists close together, far below the head): nothing.
      for (let i = 0; i < 90; i++) { frame(f, i / 90, 0.45, 0.75); d.push(f); }
      expect(d.state).toBe('waiting');
      let doneAt = -1;
      for (let i = 90; i < 270 && d.state === 'waiting'; i++) { frame(f, i / 90, wrists); d.push(f); doneAt = i; }
      expect(d.state).toBe('done');
      expect((doneAt - 90) / 90).toBeGreaterThanOrEqual(0.5 - 1e-9);
      // The hold starts once the low-passed wrists (STILL_TAU) have settled from the 0.65 m jump: ≈ 0.35 s.
      expect((doneAt - 90) / 90).toBeLessThan(0.5 + 4 * STILL_TAU);
      expect(d.armSpan).toBeCloseTo(1.74, 6);
    });

    it('takes a T-pose held through tracking noise (2 mm white noise per axis on each wrist)', () => {
      // Without the stillness test's low-pass, the noise alone moves a wrist ≈ 0.4 m/s and nothing is taken.
      const d = new TPoseSpanDetector(0.5, 10), f = createInputFrame();
      let seed = 11;
      const gauss = () => {
        let u = 0;
        for (let i = 0; i < 12; i++) { seed = (seed * 16807) % 2147483647; u += seed / 2147483647; }
        return u - 6; // Irwin–Hall: σ 1
      };
      d.start(0, 1.7);
      for (let i = 0; i < 180 && d.state === 'waiting'; i++) {
        frame(f, i / 90, wrists);
        for (const at of [IN_LEFT_POS, IN_RIGHT_POS]) for (let a = 0; a < 3; a++) f[at + a] += 0.002 * gauss();
        d.push(f);
      }
      expect(d.state).toBe('done');
      expect(d.armSpan).toBeCloseTo(1.74, 1);
    });

    it('ignores moving arms, an untracked hand and arms held too low or too close; gives up after the timeout', () => {
      const d = new TPoseSpanDetector(0.5, 3), f = createInputFrame();
      d.start(0, 1.7);
      for (let i = 0; i < 90; i++) { frame(f, i / 90, wrists, 0.2, 0.05 * Math.sin(i / 3)); d.push(f); } // waving
      for (let i = 90; i < 180; i++) { frame(f, i / 90, wrists); f[IN_RIGHT_TRACKED] = i % 20 ? 1 : 0; d.push(f); }
      for (let i = 180; i < 240; i++) { frame(f, i / 90, wrists, 0.6); d.push(f); } // hands at the chest
      for (let i = 240; i < 270; i++) { frame(f, i / 90, 1.0); d.push(f); } // 1.0 m < 0.75 × 1.7 m
      expect(d.state).toBe('waiting');
      for (let i = 270; i < 300; i++) { frame(f, i / 90, 1.0); d.push(f); }
      expect(d.state).toBe('timeout');
      expect(d.armSpan).toBe(0);
      // Idle until started; a fresh start forgets the old run.
      const idle = new TPoseSpanDetector();
      frame(f, 0, wrists); idle.push(f);
      expect(idle.state).toBe('idle');
    });
  });

  it('StandingHeightEstimator: median of level, still head samples', () => {
    const est = new StandingHeightEstimator(1000);
    const f = createInputFrame();
    expect(est.estimate()).toBe(0);
    let seed = 7;
    const noise = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647 - 0.5; };
    const headY = PROPORTIONS.head[1] * 1.83;
    for (let i = 0; i < 400; i++) {
      f[IN_TIME] = i / 90;
      // Standing with a slow ±5 mm sway and 0.2 mm jitter; for a while looking down at the floor and
      // crouching (ignored).
      const lookDown = i % 360 > 300;
      f[IN_HEAD_POS] = 0.0002 * noise();
      f[IN_HEAD_POS + 1] = headY + 0.005 * Math.sin(i / 30) + 0.0002 * noise() - (lookDown ? 0.3 : 0);
      f[IN_HEAD_POS + 2] = 0;
      const a = lookDown ? -60 * Math.PI / 180 : 0;
      f[IN_HEAD_QUAT] = Math.sin(a / 2); f[IN_HEAD_QUAT + 1] = 0; f[IN_HEAD_QUAT + 2] = 0; f[IN_HEAD_QUAT + 3] = Math.cos(a / 2);
      est.push(f);
    }
    expect(est.ready).toBe(true);
    expect(Math.abs(est.estimate() - 1.83)).toBeLessThan(0.01);
    // Moving fast is ignored.
    expect(est.samplesAccepted).toBeGreaterThan(300);
    const before = est.samplesAccepted;
    for (let i = 1; i < 50; i++) { f[IN_TIME] = 400 / 90 + i / 90; f[IN_HEAD_POS] = i * 0.02; est.push(f); }
    expect(est.samplesAccepted).toBe(before);
    // Garbage is ignored.
    f[IN_HEAD_POS + 1] = NaN; est.push(f);
    expect(Number.isFinite(est.estimate())).toBe(true);
  });
});
