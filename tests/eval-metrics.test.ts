// The evaluation metrics on synthetic cases with known answers.
import { describe, expect, it } from 'vitest';
import {
  axisMeanCorrelation, clipSums, emptySums, finalise, jerkSum, footPop, footSkateSum, mergeSums, pearson, standardDeviation, velocityErrorSum,
} from '../eval/metrics.ts';
import { J, JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { FOOT_BLEND_L, FOOT_CONTACT_L, FOOT_LOCKED_L } from '../src/engine/foot-lock.ts';

/** frames × 63 poses: joint j at (0.1·j + f(t)·(1 + 0.1·j), 1 + 0.2·sin(0.3t + j), 0.01·j·t) — varied, smooth motion. */
function motion(frames: number, f: (t: number) => number = (t) => 0.3 * Math.sin(2 * t)): Float64Array {
  const p = new Float64Array(frames * POSE_FLOATS);
  for (let k = 0; k < frames; k++) {
    const t = k / 90;
    for (let j = 0; j < JOINT_COUNT; j++) {
      p[k * POSE_FLOATS + 3 * j] = 0.1 * j + f(t) * (1 + 0.1 * j);
      p[k * POSE_FLOATS + 3 * j + 1] = 1 + 0.2 * Math.sin(0.3 * t + j);
      p[k * POSE_FLOATS + 3 * j + 2] = 0.01 * j * t;
    }
  }
  return p;
}

describe('joint errors', () => {
  it('a constant 5 cm offset of every joint gives 5 cm in every group and both hands', () => {
    const gt = motion(200);
    const pred = gt.slice();
    // 3-4-0 cm: a 5 cm offset that is not along an axis.
    for (let i = 0; i < pred.length; i += 3) { pred[i] += 0.03; pred[i + 1] -= 0.04; }
    const m = finalise(clipSums(pred, gt, 200));
    for (const k of ['fullCm', 'upperCm', 'lowerCm', 'leftHandCm', 'rightHandCm'] as const) expect(m[k]).toBeCloseTo(5, 4);
    for (const e of m.perJointCm) expect(e).toBeCloseTo(5, 4);
    // A constant offset has no velocity error and the same jitter as the truth.
    expect(m.mpjveCmS).toBeCloseTo(0, 3);
    expect(m.jitter).toBeCloseTo(m.gtJitter, 0);
  });

  it('groups are separate: an error on the left leg only shows in lower body and full body', () => {
    const gt = motion(50);
    const pred = gt.slice();
    for (let k = 0; k < 50; k++) pred[k * POSE_FLOATS + 3 * J.leftFoot + 1] += 0.09;
    const m = finalise(clipSums(pred, gt, 50));
    expect(m.upperCm).toBeCloseTo(0, 6);
    expect(m.leftHandCm).toBeCloseTo(0, 6);
    expect(m.lowerCm).toBeCloseTo(9 / 9, 4); // one of 9 lower-body joints
    expect(m.fullCm).toBeCloseTo(9 / 21, 4);
  });

  it('merging clips weights them by frames', () => {
    const gt = motion(100);
    const a = gt.slice(), b = gt.slice(0, 30 * POSE_FLOATS);
    for (let i = 0; i < a.length; i++) a[i] += i % 3 === 0 ? 0.02 : 0; // 2 cm on 100 frames
    const bt = gt.slice(0, 30 * POSE_FLOATS);
    for (let i = 0; i < b.length; i++) b[i] += i % 3 === 0 ? 0.1 : 0; // 10 cm on 30 frames
    const s = mergeSums(mergeSums(emptySums(), clipSums(a, gt, 100)), clipSums(b, bt, 30));
    expect(finalise(s).fullCm).toBeCloseTo((2 * 100 + 10 * 30) / 130, 4);
    expect(finalise(s).frames).toBe(130);
    expect(finalise(s).clips).toBe(2);
  });
});

describe('correlation', () => {
  it('a shifted copy correlates 1; a negated copy −1; Pearson is invariant to offset and scale', () => {
    const a = Array.from({ length: 300 }, (_, i) => Math.sin(i / 17) + 0.3 * Math.cos(i / 5));
    expect(pearson(a, a.map((x) => x + 4.2))).toBeCloseTo(1, 10);
    expect(pearson(a, a.map((x) => 3 * x - 1))).toBeCloseTo(1, 10);
    expect(pearson(a, a.map((x) => -x))).toBeCloseTo(-1, 10);
    expect(pearson(a, a.map(() => 2))).toBe(0); // no variance
  });

  it('the output hands of a shifted skeleton correlate 1 with the input on every axis', () => {
    const gt = motion(180);
    const pred = gt.slice();
    for (let i = 0; i < pred.length; i += 3) { pred[i] += 0.5; pred[i + 2] -= 0.2; }
    const m = finalise(clipSums(pred, gt, 180));
    expect(m.corrLeft).toBeCloseTo(1, 8);
    expect(m.corrRight).toBeCloseTo(1, 8);
    expect(m.corrLeftWorld).toBeCloseTo(1, 8);
  });

  it('averages the three axes', () => {
    const n = 100, a = new Float64Array(3 * n), b = new Float64Array(3 * n);
    for (let i = 0; i < n; i++) {
      const x = Math.sin(i / 7), y = Math.cos(i / 11), z = Math.sin(i / 3);
      a.set([x, y, z], 3 * i);
      b.set([x, -y, 2 * z + 1], 3 * i); // r = 1, −1, 1
    }
    expect(axisMeanCorrelation(a, b, n)).toBeCloseTo(1 / 3, 10);
  });
});

describe('velocity error and jitter', () => {
  it('MPJVE of a constant-velocity drift is the drift speed', () => {
    const gt = motion(120);
    const pred = gt.slice();
    // Every joint drifts at (0.3, 0, 0.4) m/s = 0.5 m/s = 50 cm/s.
    for (let k = 0; k < 120; k++) for (let j = 0; j < JOINT_COUNT; j++) {
      pred[k * POSE_FLOATS + 3 * j] += 0.3 * k / 90;
      pred[k * POSE_FLOATS + 3 * j + 2] += 0.4 * k / 90;
    }
    const [sum, n] = velocityErrorSum(pred, gt, 120);
    expect(n).toBe(119);
    expect((100 * sum) / n).toBeCloseTo(50, 3);
    expect(finalise(clipSums(pred, gt, 120)).mpjveCmS).toBeCloseTo(50, 3);
  });

  it('jitter of a cubic x = c·t³ is its constant jerk 6c (m/s³); a linear or quadratic path has none', () => {
    const frames = 90, c = 2.5;
    const cubic = new Float64Array(frames * POSE_FLOATS), quad = new Float64Array(frames * POSE_FLOATS);
    for (let k = 0; k < frames; k++) {
      const t = k / 90;
      for (let j = 0; j < JOINT_COUNT; j++) {
        cubic[k * POSE_FLOATS + 3 * j + 1] = c * t ** 3 + 0.7 * t;
        quad[k * POSE_FLOATS + 3 * j] = 4 * t * t - t + j;
      }
    }
    const [s, n] = jerkSum(cubic, frames);
    expect(n).toBe(frames - 3);
    expect(s / n).toBeCloseTo(6 * c, 6);
    const [q] = jerkSum(quad, frames);
    expect(q).toBeCloseTo(0, 4);
  });

  it('the ground truth jitter sits beside the prediction\'s', () => {
    const gt = motion(100, (t) => t ** 3);
    const pred = motion(100, (t) => 2 * t ** 3);
    const m = finalise(clipSums(pred, gt, 100));
    // Joint j's jerk is 6·(1 + 0.1·j) (× 2 for the prediction); the mean over j = 0…20 is 6·2.
    expect(m.gtJitter).toBeCloseTo(12, 2);
    expect(m.jitter).toBeCloseTo(24, 2);
  });
});

describe('foot skate', () => {
  /** Ankles at height 0.08 m; the truth's stand still for the first half and walk at 1 m/s after. */
  const walk = (frames: number, predSlide: number) => {
    const gt = new Float64Array(frames * POSE_FLOATS), pred = new Float64Array(frames * POSE_FLOATS);
    for (let k = 0; k < frames; k++) {
      const moving = k >= frames / 2 ? (k - frames / 2) / 90 : 0;
      for (const j of [J.leftFoot, J.rightFoot]) {
        const o = k * POSE_FLOATS + 3 * j;
        gt[o] = moving; gt[o + 1] = 0.08; gt[o + 2] = j === J.leftFoot ? -0.1 : 0.1;
        pred[o] = gt[o] + predSlide * 0.6 * k / 90; pred[o + 1] = 0.08; pred[o + 2] = gt[o + 2] + predSlide * 0.8 * k / 90;
      }
    }
    return { gt, pred };
  };

  it('an output ankle sliding at 0.5 m/s while the truth stands gives 50 cm/s; one that stays put gives the truth\'s 0', () => {
    const { gt, pred } = walk(180, 0.5);
    const [sum, gtSum, n] = footSkateSum(pred, gt, 180);
    // Planted: frames 1 … 90 (the step at frame 90 is still 0 speed), both ankles.
    expect(n).toBe(2 * 90);
    expect((100 * sum) / n).toBeCloseTo(50, 6);
    expect(gtSum).toBe(0);
    expect(finalise(clipSums(pred, gt, 180)).footSkateCmS).toBeCloseTo(50, 6);
    const still = walk(180, 0);
    expect(finalise(clipSums(still.pred, still.gt, 180)).footSkateCmS).toBeCloseTo(0, 9);
  });

  it('counts no frame where the truth\'s ankle moves or is off the floor', () => {
    const { gt, pred } = walk(180, 0.5);
    for (let k = 0; k < 180; k++) for (const j of [J.leftFoot, J.rightFoot]) gt[k * POSE_FLOATS + 3 * j + 1] = 0.4; // a jump
    expect(footSkateSum(pred, gt, 180)[2]).toBe(0);
    expect(finalise(clipSums(pred, gt, 180)).footSkateCmS).toBeNaN();
  });
});

describe('foot pop', () => {
  it('the largest change of an ankle\'s step on a frame where that foot locks, releases or ends a blend; contact alone and other frames do not count; merged as a maximum', () => {
    const F = 7, p = new Float32Array(F * POSE_FLOATS);
    const steps = [0, 0.01, 0.01, 0.06, 0.01, 0.04, 0.04]; // the left ankle's move into each frame (m)
    let x = 0;
    for (let t = 0; t < F; t++) { x += steps[t]; p[t * POSE_FLOATS + 3 * J.leftFoot] = x; p[t * POSE_FLOATS + 3 * J.rightFoot] = 0.5 * t; }
    // Left: contact at 1 (not counted), a jump at 3 (not an event: not counted), lock (+blend) at 4, blend ends at 6.
    const L = FOOT_CONTACT_L, LB = FOOT_CONTACT_L | FOOT_LOCKED_L | FOOT_BLEND_L, LK = FOOT_CONTACT_L | FOOT_LOCKED_L;
    const states = [0, L, L, L, LB, LB, LK];
    const [pop, step, n] = footPop(p, states, F);
    expect(n).toBe(2); // frames 4 and 6
    expect(pop).toBeCloseTo(0.05, 6); // frame 4: 0.01 after 0.06; frame 6: 0.04 after 0.04 is no jump
    expect(step).toBeCloseTo(0.04, 6);
    const a = clipSums(p, p, F, { footStates: states }), b = clipSums(p, p, F, { footStates: [0, 0, 0, 0, 0, 0, LB] });
    expect(finalise(mergeSums(mergeSums(emptySums(), a), b)).footPopCm).toBeCloseTo(5, 4); // the maximum, not a sum
    expect(finalise(clipSums(p, p, F)).footPopCm).toBeNaN(); // a solver without a foot lock
  });
});

describe('spread', () => {
  it('standard deviation', () => {
    expect(standardDeviation([2, 4, 4, 4, 5, 5, 7, 9])).toBeCloseTo(2, 12);
    expect(standardDeviation([])).toBeNaN();
  });
});
