// Robustness of the IK baseline: garbage input, teleports, lost controllers, frame gaps, a 100k-frame
// property test, and allocation per solve.
import v8 from 'node:v8';
import vm from 'node:vm';
import { describe, expect, it } from 'vitest';
import { J, JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';
import {
  INPUT_FLOATS, IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS,
  IN_RIGHT_QUAT, IN_RIGHT_TRACKED, IN_TIME, createInputFrame,
} from '../src/engine/types.ts';
import { IkSolver, MAX_JOINT_DISTANCE, standingHeadHeight } from '../src/engine/ik/index.ts';
import { benchIk, scriptedFrame } from '../bench/ik.ts';
import { rng } from './helpers/rng.ts';

const DEG = Math.PI / 180;
const HZ = 90;
const HEAD_Y = standingHeadHeight(null);


const jp = (p: ArrayLike<number>, j: number): number[] => [p[3 * j], p[3 * j + 1], p[3 * j + 2]];
const sub = (a: number[], b: number[]): number[] => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const len = (a: number[]): number => Math.hypot(a[0], a[1], a[2]);

/** Largest joint distance from the output head, or Infinity if anything is not finite. */
function spread(p: Float32Array): number {
  let m = 0;
  for (let j = 0; j < JOINT_COUNT; j++) {
    const d = len(sub(jp(p, j), jp(p, J.head)));
    if (!Number.isFinite(d)) return Infinity;
    m = Math.max(m, d);
  }
  return m;
}

/** A plausible standing frame with both controllers in front of the chest. */
function standing(t: number, f = createInputFrame(), x = 0, z = 0): Float64Array {
  f[IN_TIME] = t;
  f[IN_HEAD_POS] = x; f[IN_HEAD_POS + 1] = HEAD_Y; f[IN_HEAD_POS + 2] = z;
  f.set([0, 0, 0, 1], IN_HEAD_QUAT);
  f.set([x - 0.25, 1.1, z - 0.3], IN_LEFT_POS); f.set([x + 0.25, 1.1, z - 0.3], IN_RIGHT_POS);
  f.set([0.5, 0, 0, 0.866], IN_LEFT_QUAT); f.set([0.5, 0, 0, 0.866], IN_RIGHT_QUAT);
  f[IN_LEFT_TRACKED] = 1; f[IN_RIGHT_TRACKED] = 1;
  return f;
}

describe('IK robustness', () => {
  it('NaN, ±Infinity and huge values in any input field never give NaN or a joint > 3 m from the head', () => {
    const bad = [NaN, Infinity, -Infinity, 1e30, -1e30, 1e6, -5e4, 0];
    const out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    for (let field = 0; field < INPUT_FLOATS; field++) {
      for (const v of bad) {
        const s = new IkSolver();
        for (let i = 0; i < 40; i++) {
          standing(i / HZ, f);
          if (i >= 20 && i < 30) f[field] = v; // ten bad frames, then recovery
          s.solve(f, out);
          expect(spread(out)).toBeLessThanOrEqual(MAX_JOINT_DISTANCE);
        }
        expect(s.state.guardTrips).toBe(0);
      }
    }
    // Everything garbage at once, from the very first frame.
    const s = new IkSolver();
    for (let i = 0; i < 50; i++) {
      for (let k = 0; k < INPUT_FLOATS; k++) f[k] = bad[(i + k) % bad.length];
      s.solve(f, out);
      expect(spread(out)).toBeLessThanOrEqual(MAX_JOINT_DISTANCE);
    }
    expect(s.state.guardTrips).toBe(0);
  });

  it('a 5 m head teleport: the body and feet come along at once, nothing stretches', () => {
    const s = new IkSolver(), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    for (let i = 0; i < HZ; i++) s.solve(standing(i / HZ, f), out);
    const steps = s.state.steps;
    for (let i = HZ; i < 3 * HZ; i++) {
      s.solve(standing(i / HZ, f, 3, -4), out); // (3, −4): 5 m away
      expect(spread(out)).toBeLessThanOrEqual(MAX_JOINT_DISTANCE);
      // The feet are under the new head from the teleport frame on.
      for (const j of [J.leftFoot, J.rightFoot]) expect(Math.hypot(out[3 * j] - 3, out[3 * j + 2] + 4)).toBeLessThan(0.3);
      expect(len(sub(jp(out, J.rightHand), [3.25, 1.1, -4.3]))).toBeLessThan(1e-3);
    }
    expect(s.state.snaps).toBe(1);
    expect(s.state.steps).toBe(steps); // a teleport is not a walk
  });

  it('an untracked controller relaxes smoothly to a hanging pose at the chest, and follows the body', () => {
    for (const garbage of ['stale', 'zeros', 'nan'] as const) {
      const s = new IkSolver(), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
      for (let i = 0; i < HZ; i++) {
        standing(i / HZ, f);
        f.set([-0.3, 1.5, -0.45], IN_LEFT_POS); // left hand raised forward
        s.solve(f, out);
      }
      let prev = jp(out, J.leftHand), worstStep = 0;
      const lost = (i: number, x = 0, z = 0) => {
        standing(i / HZ, f, x, z);
        f.set([-0.3, 1.5, -0.45], IN_LEFT_POS);
        f[IN_LEFT_TRACKED] = 0;
        if (garbage === 'zeros') f.set([0, 0, 0, 0, 0, 0, 0], IN_LEFT_POS);
        if (garbage === 'nan') f.fill(NaN, IN_LEFT_POS, IN_LEFT_POS + 7);
        s.solve(f, out);
        const h = jp(out, J.leftHand);
        worstStep = Math.max(worstStep, len(sub(h, prev)));
        prev = h;
      };
      for (let i = HZ; i < 2 * HZ; i++) lost(i);
      // Smooth: no jump (the raised hand drifts down 0.7 m over relaxBlendTime; ≤ 2 cm per frame at 90 Hz).
      expect(worstStep).toBeLessThan(0.02);
      // Relaxed: hanging below the shoulder, close to the body.
      const sh = jp(out, J.leftUpperArm), hand = jp(out, J.leftHand);
      expect(sh[1] - hand[1]).toBeGreaterThan(0.3);
      expect(Math.hypot(hand[0] - sh[0], hand[2] - sh[2])).toBeLessThan(0.3);
      expect(s.state.leftTrackedWeight).toBe(0);
      // Not frozen in space: walk 1 m forward; the hand keeps its place relative to the chest.
      const rel0 = sub(hand, jp(out, J.chest));
      for (let i = 2 * HZ; i < 5 * HZ; i++) lost(i, 0, -Math.min(1, (i - 2 * HZ) / (2 * HZ)));
      const rel1 = sub(jp(out, J.leftHand), jp(out, J.chest));
      expect(len(sub(rel1, rel0))).toBeLessThan(0.05);
      for (const v of out) expect(Number.isFinite(v)).toBe(true);
      // Tracking back: blends in within trackBlendTime (0.3 s), then exact again.
      for (let i = 5 * HZ; i < 5.5 * HZ; i++) {
        standing(i / HZ, f, 0, -1);
        s.solve(f, out);
      }
      expect(len(sub(jp(out, J.leftHand), [-0.25, 1.1, -1.3]))).toBeLessThan(1e-3);
    }
  });

  it('a 1 s gap between frames (and odd clocks) never gives NaN or stretching', () => {
    const s = new IkSolver(), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    for (let i = 0; i < HZ; i++) s.solve(standing(i / HZ, f), out);
    // 1 s later the user is 0.8 m away and turned 90°.
    standing(2, f, 0.8, 0);
    f.set([0, Math.sin(45 * DEG), 0, Math.cos(45 * DEG)], IN_HEAD_QUAT);
    s.solve(f, out);
    expect(s.state.dt).toBe(1);
    expect(spread(out)).toBeLessThanOrEqual(MAX_JOINT_DISTANCE);
    // Then time stands still, runs backwards, is NaN, jumps a day ahead.
    for (const t of [2, 2, 1.5, NaN, NaN, 86400, 86400 + 1 / HZ, -1, 0]) {
      standing(t, f, 0.8, 0);
      s.solve(f, out);
      expect(s.state.dt).toBeGreaterThanOrEqual(0);
      expect(s.state.dt).toBeLessThanOrEqual(1);
      expect(spread(out)).toBeLessThanOrEqual(MAX_JOINT_DISTANCE);
    }
  });

  it('property: 100,000 random frames never give NaN or a joint > 3 m from the head', () => {
    const r = rng(99);
    const bodies = [{ height: 1.7, armSpan: 0 }, { height: 1.0, armSpan: 0 }, { height: 2.3, armSpan: 2.7 }, { height: 1.55, armSpan: 1.4 }];
    const out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    const pick = <T>(a: readonly T[]): T => a[Math.floor(r() * a.length)];
    const garbage = [NaN, Infinity, -Infinity, 1e30, -1e300, 1e5, -1e5, 0, 1e-300];
    let frames = 0, worst = 0;
    for (const body of bodies) {
      const s = new IkSolver(body);
      let t = 0, x = 0, z = 0, y = HEAD_Y, yaw = 0;
      while (frames < 25000 * (bodies.indexOf(body) + 1)) {
        // Segments of 1–300 frames in one of several regimes.
        const mode = pick(['walk', 'walk', 'uniform', 'garbage', 'teleport', 'crouch'] as const);
        const n = 1 + Math.floor(r() * 300);
        const dtMode = pick(['90', '90', 'jitter', 'gap', 'zero', 'back'] as const);
        for (let i = 0; i < n; i++, frames++) {
          t += dtMode === '90' ? 1 / 90 : dtMode === 'jitter' ? r() * 0.05 : dtMode === 'gap' ? r() * 3 : dtMode === 'zero' ? 0 : -r() * 0.1;
          if (mode === 'walk' || mode === 'crouch') {
            x += (r() - 0.5) * 0.05; z += (r() - 0.5) * 0.05; yaw += (r() - 0.5) * 0.2;
            y = mode === 'crouch' ? Math.max(0, y - 0.01) : HEAD_Y + (r() - 0.5) * 0.05;
          } else if (mode === 'teleport' && i === 0) { x = (r() - 0.5) * 100; z = (r() - 0.5) * 100; }
          f[IN_TIME] = t;
          f[IN_HEAD_POS] = x; f[IN_HEAD_POS + 1] = y; f[IN_HEAD_POS + 2] = z;
          for (let k = 0; k < 4; k++) f[IN_HEAD_QUAT + k] = mode === 'uniform' ? r() - 0.5 : k === 1 ? Math.sin(yaw / 2) : k === 3 ? Math.cos(yaw / 2) : (r() - 0.5) * 0.3;
          for (const [pos, quat, flag] of [[IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED], [IN_RIGHT_POS, IN_RIGHT_QUAT, IN_RIGHT_TRACKED]]) {
            const spreadM = mode === 'uniform' ? 6 : 1.6;
            f[pos] = x + (r() - 0.5) * spreadM; f[pos + 1] = y + (r() - 0.7) * spreadM; f[pos + 2] = z + (r() - 0.5) * spreadM;
            for (let k = 0; k < 4; k++) f[quat + k] = r() - 0.5;
            f[flag] = r() < 0.85 ? 1 : r() < 0.5 ? 0 : pick([NaN, 0.5, 2, -1]);
          }
          if (mode === 'uniform') { for (let k = 1; k < 4; k++) f[k] = (r() - 0.5) * 10; }
          if (mode === 'garbage') { for (let k = 0; k < INPUT_FLOATS; k++) if (r() < 0.15) f[k] = pick(garbage); }
          s.solve(f, out);
          const d = spread(out);
          if (!(d <= MAX_JOINT_DISTANCE)) throw new Error(`frame ${frames}: spread ${d} (${mode}, ${dtMode}, body ${body.height})`);
          worst = Math.max(worst, d);
        }
        if (mode === 'garbage' || mode === 'uniform') { x = 0; z = 0; y = HEAD_Y; }
      }
      // The output guard never had to step in: the solver itself stayed sane.
      expect(s.state.guardTrips).toBe(0);
    }
    expect(frames).toBeGreaterThanOrEqual(100000);
    expect(worst).toBeLessThan(MAX_JOINT_DISTANCE);
  });

  it('solve() allocates nothing (steady state, benchIk)', () => {
    // Enable gc() for exact heap figures (node --expose-gc equivalent for this process).
    v8.setFlagsFromString('--expose-gc');
    const g = globalThis as { gc?: () => void };
    const hadGc = !!g.gc;
    if (!hadGc) g.gc = vm.runInNewContext('gc') as () => void;
    try {
      const r = benchIk(20000);
      expect(Number.isFinite(r.medianUs) && r.medianUs > 0).toBe(true);
      expect(r.p99Us).toBeGreaterThanOrEqual(r.medianUs);
      // One boxed double is 16 bytes; the heap reading itself costs a few hundred bytes in all.
      expect(r.allocBytesPerFrame).toBeLessThan(4);
      // The measurement sees a solver that allocates one small array a frame (a negative control).
      const sink: Float64Array[] = [];
      const leaky = () => {
        const s = new IkSolver();
        let i = 0;
        return { reset: () => s.reset(), solve: (f: Float64Array, o: Float32Array) => { s.solve(f, o); sink[i++ & 7] = new Float64Array(2); } };
      };
      expect(benchIk(20000, leaky).allocBytesPerFrame).toBeGreaterThan(16);
    } finally {
      if (!hadGc) delete g.gc;
    }
  });

  it('the scripted benchmark trajectory is realistic: steps happen, hands stay on the controllers', () => {
    const s = new IkSolver(), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    const reach = s.boneLengths[J.rightLowerArm] + s.boneLengths[J.rightHand];
    let worst = 0, reachable = 0, n = 0;
    for (let i = 0; i < 60 * HZ; i++) {
      scriptedFrame(i / HZ, f);
      s.solve(f, out);
      const target = [f[IN_RIGHT_POS], f[IN_RIGHT_POS + 1], f[IN_RIGHT_POS + 2]];
      n++;
      if (len(sub(target, jp(out, J.rightUpperArm))) < reach - 1e-4) {
        reachable++;
        worst = Math.max(worst, len(sub(jp(out, J.rightHand), target)));
      }
    }
    expect(s.state.steps).toBeGreaterThan(2);
    expect(reachable).toBeGreaterThan(0.9 * n);
    expect(worst).toBeLessThan(1e-3);
  });
});
