// Procedural stepping and crouching of the IK baseline (src/engine/ik/locomotion.ts, solver legs).
import { describe, expect, it } from 'vitest';
import { J, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_TRACKED, IN_RIGHT_TRACKED, IN_TIME, createInputFrame } from '../src/engine/types.ts';
import { IkSolver, Locomotion, PROPORTIONS, standingHeadHeight } from '../src/engine/ik/index.ts';

const DEG = Math.PI / 180;
const HZ = 90;
const H = 1.7;
const HEAD_Y = standingHeadHeight(null);
const ANKLE_Y = PROPORTIONS.leftFoot[1] * H;
const TOES_Y = PROPORTIONS.leftToes[1] * H;

function frame(t: number, head: number[], yaw = 0, f = createInputFrame()): Float64Array {
  f[IN_TIME] = t;
  f.set(head, IN_HEAD_POS);
  f[IN_HEAD_QUAT] = 0; f[IN_HEAD_QUAT + 1] = Math.sin(yaw / 2); f[IN_HEAD_QUAT + 2] = 0; f[IN_HEAD_QUAT + 3] = Math.cos(yaw / 2);
  f[IN_LEFT_TRACKED] = 0; f[IN_RIGHT_TRACKED] = 0;
  return f;
}

const jp = (p: ArrayLike<number>, j: number): number[] => [p[3 * j], p[3 * j + 1], p[3 * j + 2]];
const sub = (a: number[], b: number[]): number[] => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const len = (a: number[]): number => Math.hypot(a[0], a[1], a[2]);

/** Runs the solver through `seconds` of a head path head(t) (and yaw(t)); calls each(out, t) per frame. */
function run(
  s: IkSolver, t0: number, seconds: number, head: (t: number) => number[], yaw: (t: number) => number = () => 0,
  each?: (out: Float32Array, t: number) => void, hz = HZ,
): Float32Array {
  const out = new Float32Array(POSE_FLOATS), f = createInputFrame();
  const n = Math.round(seconds * hz);
  for (let i = 0; i <= n; i++) {
    const t = t0 + i / hz;
    s.solve(frame(t, head(t - t0), yaw(t - t0), f), out);
    each?.(out, t);
  }
  return out;
}

const ease = (t: number, dur: number): number => { const x = Math.min(1, Math.max(0, t / dur)); return x * x * (3 - 2 * x); };

describe('IK locomotion', () => {
  it('standing still for 10 s makes no step, and the feet do not move', () => {
    const s = new IkSolver();
    const first = run(s, 0, 0.1, () => [0, HEAD_Y, 0]);
    const feet0 = [...jp(first, J.leftToes), ...jp(first, J.rightToes)];
    run(s, 0.1, 10, () => [0, HEAD_Y, 0], () => 0, (out) => {
      const feet = [...jp(out, J.leftToes), ...jp(out, J.rightToes)];
      for (let i = 0; i < 6; i++) expect(feet[i]).toBe(feet0[i]);
    });
    expect(s.state.steps).toBe(0);
  });

  it('standing with sway, bobbing and looking around (inside the thresholds) makes no step', () => {
    const s = new IkSolver();
    run(s, 0, 10,
      (t) => [0.12 * Math.sin(t * 1.3) + 0.003 * Math.sin(t * 40), HEAD_Y + 0.03 * Math.sin(t * 5), 0.1 * Math.sin(t * 0.9)],
      (t) => 35 * DEG * Math.sin(t * 0.7));
    expect(s.state.steps).toBe(0);
  });

  for (const [dir, v] of [['sideways', [1, 0, 0]], ['forwards', [0, 0, -1]], ['diagonally', [-Math.SQRT1_2, 0, Math.SQRT1_2]]] as const) {
    it(`a foot steps when its target is more than 0.4 m away (${dir}), not at 0.39 m`, () => {
      for (const [d, expectStep] of [[0.39, false], [0.41, true]] as const) {
        const s = new IkSolver();
        run(s, 0, 4, (t) => { const k = d * ease(t, 1); return [v[0] * k, HEAD_Y, v[2] * k]; });
        if (expectStep) expect(s.state.steps).toBeGreaterThanOrEqual(1);
        else expect(s.state.steps).toBe(0);
      }
    });
  }

  it('a foot steps when turned more than 60°, not at 59°', () => {
    for (const [deg, expectStep] of [[59, false], [61, true]] as const) {
      const s = new IkSolver();
      run(s, 0, 25, () => [0, HEAD_Y, 0], (t) => deg * DEG * ease(t, 0.5));
      if (expectStep) expect(s.state.steps).toBeGreaterThanOrEqual(1);
      else expect(s.state.steps).toBe(0);
    }
  });

  it('the thresholds are exact (Locomotion directly)', () => {
    for (const [d, n] of [[0.399, 0], [0.401, 1]] as const) {
      const l = new Locomotion();
      l.step(0, 0, 0, 0);
      l.step(1 / 90, 0, -d, 0); // both feet's targets move by d
      expect(l.steps).toBe(n);
    }
    for (const [a, n] of [[59.9, 0], [60.1, 1]] as const) {
      const l = new Locomotion({ footDistance: 0 }); // turning in place moves no target
      l.step(0, 0, 0, 0);
      l.step(1 / 90, 0, 0, a * DEG);
      expect(l.steps).toBe(n);
    }
  });

  it('one foot at a time while walking, and the feet keep up', () => {
    const s = new IkSolver();
    let both = 0, lastSide = -1, alternations = 0, starts = 0, prevL = false, prevR = false;
    run(s, 0, 8, (t) => [0, HEAD_Y, -1.0 * Math.min(t, 6)], () => 0, () => {
      const L = s.state.leftStepping, R = s.state.rightStepping;
      if (L && R) both++;
      const started = (L && !prevL) ? 0 : (R && !prevR) ? 1 : -1;
      if (started >= 0) { starts++; if (lastSide >= 0 && started !== lastSide) alternations++; lastSide = started; }
      prevL = L; prevR = R;
    });
    expect(both).toBe(0);
    expect(starts).toBeGreaterThanOrEqual(8);
    expect(alternations).toBeGreaterThanOrEqual(starts - 3); // essentially left, right, left …
    // Stopped at z = −6 for 2 s: both feet near their places under the body.
    const out = run(s, 8.01, 0.5, () => [0, HEAD_Y, -6]);
    for (const j of [J.leftFoot, J.rightFoot]) expect(Math.abs(out[3 * j + 2] + 6)).toBeLessThan(0.4);
  });

  it('walking, a foot that is not stepping keeps its toes planted on average; its ankle rolls with the heel lift', () => {
    // The IK's foot skate in the evaluation (46–62 cm/s while the truth's feet are planted) is its steps not
    // falling on the truth's stances, not planted feet sliding: between its own steps a foot stays put.
    const s = new IkSolver();
    let prev: number[] | null = null, toeMove = 0, toeSum = 0, ankleSum = 0, planted = 0, wasL = true, wasR = true;
    run(s, 0, 8, (t) => [0.04 * Math.sin(t * 6), HEAD_Y + 0.02 * Math.sin(t * 12), -1.0 * Math.min(t, 6)], () => 0, (out) => {
      const cur = [...jp(out, J.leftToes), ...jp(out, J.rightToes), ...jp(out, J.leftFoot), ...jp(out, J.rightFoot)];
      const L = s.state.leftStepping, R = s.state.rightStepping;
      if (prev) for (const [side, still] of [[0, !L && !wasL], [1, !R && !wasR]] as const) {
        if (!still) continue;
        planted++;
        const d = Math.hypot(cur[3 * side] - prev[3 * side], cur[3 * side + 2] - prev[3 * side + 2]);
        toeMove = Math.max(toeMove, d); toeSum += d;
        ankleSum += Math.hypot(cur[6 + 3 * side] - prev[6 + 3 * side], cur[6 + 3 * side + 2] - prev[6 + 3 * side + 2]);
      }
      prev = cur; wasL = L; wasR = R;
    });
    expect(s.state.steps).toBeGreaterThan(8);
    expect(planted).toBeGreaterThan(500);
    // Mean speeds while planted: the toes hold (they slide only in the frames where the leg cannot reach the
    // planted ankle and drags it), the ankle a little more (the heel rolling about the toes).
    const toeCmS = (100 * toeSum * HZ) / planted, ankleCmS = (100 * ankleSum * HZ) / planted;
    console.log(`IK planted feet while walking: toes ${toeCmS.toFixed(2)} cm/s mean (max ${(toeMove * HZ * 100).toFixed(1)} cm/s), ankles ${ankleCmS.toFixed(2)} cm/s over ${planted} foot-frames`);
    expect(toeCmS).toBeLessThan(2);
    // Measured 15 cm/s with this 2 cm head bob: the heel lift (plantFeet) rolls the ankle about the toes, and
    // the evaluation's skate metric, on the ankles, counts that roll (docs/evaluation.md, "Foot lock").
    expect(ankleCmS).toBeLessThan(20);
  });

  it('the feet are placed 0.3 m apart', () => {
    const s = new IkSolver();
    let out = run(s, 0, 0.5, () => [0, HEAD_Y, 0]);
    // (The heel lift pivots each ankle about its toes along the toed-out foot: ≤ 1 mm sideways.)
    expect(Math.abs(out[3 * J.rightFoot] - out[3 * J.leftFoot] - 0.3)).toBeLessThan(1e-3);
    const l = new Locomotion(), planted = new Float64Array(6);
    l.step(0, 0.2, -0.7, 1.1);
    l.readPlanted(planted, 0, 0); l.readPlanted(planted, 3, 1);
    expect(Math.hypot(planted[3] - planted[0], planted[4] - planted[1])).toBeCloseTo(0.3, 12);
    // After side-stepping 1 m to the right, each foot is back within a threshold of its own target
    // (0.15 m either side of the body); no step is taken below the threshold, so not necessarily on it.
    out = run(s, 0.51, 5, (t) => [1.0 * ease(t, 2), HEAD_Y, 0]);
    expect(s.state.steps).toBeGreaterThanOrEqual(2);
    expect(Math.abs(out[3 * J.leftFoot] - (1.0 - 0.15))).toBeLessThan(0.4);
    expect(Math.abs(out[3 * J.rightFoot] - (1.0 + 0.15))).toBeLessThan(0.4);
  });

  it('feet stand on the floor: toes planted, heels within a few mm', () => {
    const s = new IkSolver();
    run(s, 0, 3, (t) => [0.05 * Math.sin(t), HEAD_Y, 0], () => 0, (out) => {
      for (const j of [J.leftToes, J.rightToes]) expect(Math.abs(out[3 * j + 1] - TOES_Y)).toBeLessThan(1e-3);
      for (const j of [J.leftFoot, J.rightFoot]) {
        expect(out[3 * j + 1] - ANKLE_Y).toBeGreaterThan(-1e-3);
        expect(out[3 * j + 1] - ANKLE_Y).toBeLessThan(0.01);
      }
    });
  });

  it('with the head at 1.2 m (seated or crouched, 1.7 m user) the legs bend and the feet stay on the floor', () => {
    const s = new IkSolver();
    const stand = run(s, 0, 1, () => [0, HEAD_Y, 0]);
    const out = run(s, 1.01, 3, (t) => [0, HEAD_Y + (1.2 - HEAD_Y) * ease(t, 1), 0]);
    expect(out[3 * J.head + 1]).toBeCloseTo(1.2, 5);
    for (const [hip, knee, ankle, toes] of [[J.leftUpperLeg, J.leftLowerLeg, J.leftFoot, J.leftToes], [J.rightUpperLeg, J.rightLowerLeg, J.rightFoot, J.rightToes]]) {
      const thigh = sub(jp(out, knee), jp(out, hip)), shank = sub(jp(out, ankle), jp(out, knee));
      const flex = Math.acos((thigh[0] * shank[0] + thigh[1] * shank[1] + thigh[2] * shank[2]) / (len(thigh) * len(shank))) / DEG;
      expect(flex).toBeGreaterThan(45); // knees clearly bent
      expect(out[3 * knee + 2]).toBeLessThan(out[3 * ankle + 2]); // knees forward (−Z), over the feet
      expect(Math.abs(out[3 * ankle + 1] - ANKLE_Y)).toBeLessThan(1e-3); // flat on the floor
      expect(Math.abs(out[3 * toes + 1] - TOES_Y)).toBeLessThan(1e-3);
    }
    expect(stand[3 * J.hips + 1] - out[3 * J.hips + 1]).toBeGreaterThan(0.25); // the pelvis follows down
    expect(s.state.steps).toBe(0);
  });

  it('deep crouch (head at 0.8 m) stays sane: pelvis above the floor, toes planted', () => {
    const s = new IkSolver();
    run(s, 0, 1, () => [0, HEAD_Y, 0]);
    const out = run(s, 1.01, 3, (t) => [0, HEAD_Y + (0.8 - HEAD_Y) * ease(t, 1), 0]);
    expect(out[3 * J.hips + 1]).toBeGreaterThan(0.2);
    for (const j of [J.leftToes, J.rightToes]) expect(Math.abs(out[3 * j + 1] - TOES_Y)).toBeLessThan(1e-3);
  });

  it('standing on tiptoe: a head above standing height lifts the heels, toes stay down', () => {
    const s = new IkSolver();
    const out = run(s, 0, 2, (t) => [0, HEAD_Y + 0.05 * ease(t, 1), 0]);
    for (const j of [J.leftToes, J.rightToes]) expect(Math.abs(out[3 * j + 1] - TOES_Y)).toBeLessThan(1e-3);
    for (const j of [J.leftFoot, J.rightFoot]) expect(out[3 * j + 1] - ANKLE_Y).toBeGreaterThan(0.03);
  });

  it('a step takes the same real time at 30, 90 and 144 Hz', () => {
    for (const hz of [30, 90, 144]) {
      const s = new IkSolver();
      let start = -1, end = -1, first = false;
      run(s, 0, 2, (t) => [t > 0.5 ? 0.5 : 0, HEAD_Y, 0], () => 0, (_, t) => {
        // The first foot's step (the other follows straight after it, so time one foot only).
        const stepping = start < 0 ? s.state.leftStepping || s.state.rightStepping : first ? s.state.rightStepping : s.state.leftStepping;
        if (stepping && start < 0) first = s.state.rightStepping;
        if (stepping && start < 0) start = t;
        if (!stepping && start >= 0 && end < 0) end = t;
      }, hz);
      expect(start).toBeGreaterThan(0);
      expect(Math.abs(end - start - 0.3)).toBeLessThanOrEqual(1 / hz + 1e-9);
    }
  });
});
