// The IK baseline solver (src/engine/ik/solver.ts): arms, bone lengths, elbows, hands, body yaw, spine.
import { describe, expect, it } from 'vitest';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../src/engine/skeleton.ts';
import {
  IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_QUAT,
  IN_RIGHT_TRACKED, IN_TIME, createInputFrame, type BodyCalibration, type PoseSolver,
} from '../src/engine/types.ts';
import { IkSolver, boneLengthsForBody, standingHeadHeight } from '../src/engine/ik/index.ts';
import { scriptedFrame } from '../bench/ik.ts';
import { rng } from './helpers/rng.ts';

const DEG = Math.PI / 180;
const HZ = 90;


/** q = yaw about Y · pitch about X (pitch > 0 looks up). */
function yawPitch(yaw: number, pitch = 0): number[] {
  const cy = Math.cos(yaw / 2), sy = Math.sin(yaw / 2), cp = Math.cos(pitch / 2), sp = Math.sin(pitch / 2);
  return [cy * sp, sy * cp, -sy * sp, cy * cp];
}
/** A controller held naturally (grip −Z along the handle, tilted 30° forward of vertical), turned by yaw. */
const grip = (yaw = 0): number[] => yawPitch(yaw, 60 * DEG);

interface Spec { t: number; head?: number[]; yaw?: number; pitch?: number; left?: number[] | null; right?: number[] | null; leftQ?: number[]; rightQ?: number[] }

function frame(s: Spec, f = createInputFrame()): Float64Array {
  f[IN_TIME] = s.t;
  const h = s.head ?? [0, standingHeadHeight(null), 0];
  f.set(h, IN_HEAD_POS);
  f.set(yawPitch(s.yaw ?? 0, s.pitch ?? 0), IN_HEAD_QUAT);
  f[IN_LEFT_TRACKED] = s.left ? 1 : 0;
  f[IN_RIGHT_TRACKED] = s.right ? 1 : 0;
  if (s.left) f.set(s.left, IN_LEFT_POS);
  if (s.right) f.set(s.right, IN_RIGHT_POS);
  f.set(s.leftQ ?? grip(s.yaw ?? 0), IN_LEFT_QUAT);
  f.set(s.rightQ ?? grip(s.yaw ?? 0), IN_RIGHT_QUAT);
  return f;
}

const jp = (p: ArrayLike<number>, j: number): number[] => [p[3 * j], p[3 * j + 1], p[3 * j + 2]];
const sub = (a: number[], b: number[]): number[] => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a: number[], b: number[]): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const len = (a: number[]): number => Math.hypot(a[0], a[1], a[2]);
const angle = (a: number[], b: number[]): number => Math.acos(Math.max(-1, Math.min(1, dot(a, b) / (len(a) * len(b)))));

function maxBoneError(p: Float32Array, lengths: Float32Array): number {
  let m = 0;
  for (let j = 1; j < JOINT_COUNT; j++) {
    const e = Math.abs(len(sub(jp(p, j), jp(p, PARENTS[j]))) - lengths[j]);
    if (!(e <= m)) m = e; // NaN propagates
  }
  return m;
}

/** Elbow offset from the shoulder → hand line (the bend direction, unnormalised). */
function bend(p: Float32Array, upper: number, lower: number, hand: number): number[] {
  const s = jp(p, upper), e = sub(jp(p, lower), s), h = sub(jp(p, hand), s), hl = len(h);
  const u = h.map((v) => v / hl), k = dot(e, u);
  return e.map((v, i) => v - k * u[i]);
}

describe('IkSolver', () => {
  it('implements PoseSolver and puts the head joint on the input head', () => {
    const s: PoseSolver = new IkSolver();
    const out = new Float32Array(POSE_FLOATS);
    s.reset(); s.setBody({ height: 1.8, armSpan: 0 });
    s.solve(frame({ t: 0, head: [0.3, 1.6, -0.2], yaw: 0.4 }), out);
    expect(jp(out, J.head)).toEqual([Math.fround(0.3), Math.fround(1.6), Math.fround(-0.2)]);
    for (const v of out) expect(Number.isFinite(v)).toBe(true);
  });

  it('hands are within 1 mm of reachable controller targets (random poses, three bodies)', () => {
    const r = rng(21);
    for (const body of [{ height: 1.7, armSpan: 0 }, { height: 1.5, armSpan: 0 }, { height: 1.95, armSpan: 2.05 }]) {
      const s = new IkSolver(body), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
      const L = boneLengthsForBody(body), reachL = L[J.leftLowerArm] + L[J.leftHand], minL = Math.abs(L[J.leftLowerArm] - L[J.leftHand]);
      const headY = standingHeadHeight(body);
      let reachable = 0, worst = 0, n = 0;
      for (let i = 0; i < 20000; i++) {
        const t = i / HZ, yaw = 0.8 * Math.sin(t * 0.3), c = Math.cos(yaw), sn = Math.sin(yaw);
        const head = [0.3 * Math.sin(t * 0.2), headY - 0.25 * Math.max(0, Math.sin(t * 0.15)), 0.2 * Math.cos(t * 0.17)];
        // Wrist targets anywhere in a box around each shoulder (body frame: x right, y up, z back), many
        // of them out of reach on purpose.
        const hand = (sg: number): number[] => {
          const x = sg * (0.18 + (r() - 0.3) * 0.7) * body.height / 1.7, y = (-0.2 + (r() - 0.5) * 0.9) * body.height / 1.7;
          const z = (-0.3 + (r() - 0.6) * 0.7) * body.height / 1.7;
          return [head[0] + x * c + z * sn, head[1] + y, head[2] - x * sn + z * c];
        };
        const left = hand(-1), right = hand(1);
        s.solve(frame({ t, head, yaw, pitch: -0.3 * Math.sin(t), left, right, leftQ: grip(yaw + r()), rightQ: grip(yaw - r()) }, f), out);
        for (const [upper, end, target] of [[J.leftUpperArm, J.leftHand, left], [J.rightUpperArm, J.rightHand, right]] as const) {
          const d = len(sub(target, jp(out, upper)));
          n++;
          if (d < reachL - 1e-4 && d > minL + 1e-4) {
            reachable++;
            worst = Math.max(worst, len(sub(jp(out, end), target)));
          }
        }
      }
      expect(reachable).toBeGreaterThan(0.4 * n); // ≥ 16000 reachable targets per body
      expect(worst).toBeLessThan(1e-3);
    }
  });

  it('unreachable targets give a straight arm pointing at the target, never NaN', () => {
    const s = new IkSolver(), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    const L = boneLengthsForBody(null), reach = L[J.rightLowerArm] + L[J.rightHand];
    const r = rng(22);
    for (let i = 0; i < 2000; i++) {
      // Directions all round the shoulder, 1.1–2.1 m away (up to the floor and beyond).
      const u = [r() - 0.5, r() - 0.5, r() - 0.5], ul = len(u), dist = 1.1 + r();
      const sh = [0.17, 1.38, 0];
      const target = [sh[0] + (u[0] / ul) * dist, sh[1] + (u[1] / ul) * dist, sh[2] + (u[2] / ul) * dist];
      s.solve(frame({ t: i / HZ, right: target, left: [-0.25, 1.1, -0.3] }, f), out);
      for (const v of out) expect(Number.isFinite(v)).toBe(true);
      const a = jp(out, J.rightUpperArm), e = jp(out, J.rightLowerArm), h = jp(out, J.rightHand);
      expect(angle(sub(e, a), sub(h, e))).toBeLessThan(0.1 * DEG); // straight
      expect(angle(sub(h, a), sub(target, a))).toBeLessThan(0.1 * DEG); // pointing at the target
      expect(len(sub(h, a))).toBeCloseTo(reach, 5);
    }
  });

  it('bone lengths are exact after every solve (scripted session, random frames, three bodies)', () => {
    const r = rng(23);
    for (const body of [{ height: 1.7, armSpan: 0 }, { height: 1.55, armSpan: 1.45 }, { height: 2.0, armSpan: 0 }] as BodyCalibration[]) {
      const s = new IkSolver(body), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
      const L = boneLengthsForBody(body);
      let worst = 0;
      for (let i = 0; i < 6000; i++) {
        scriptedFrame(i / HZ, f, body.height);
        // Every 1000 frames, 200 frames of chaos: random head, hands, orientations, tracking.
        if (i % 1000 > 800) {
          for (let k = 1; k < 22; k++) f[k] = (r() - 0.5) * 4 + (k === 2 ? 1.5 : 0);
          f[IN_LEFT_TRACKED] = r() > 0.3 ? 1 : 0; f[IN_RIGHT_TRACKED] = r() > 0.3 ? 1 : 0;
        }
        s.solve(f, out);
        worst = Math.max(worst, maxBoneError(out, L));
      }
      expect(worst).toBeLessThan(1e-5);
      expect(s.state.guardTrips).toBe(0);
    }
  });

  it('elbows point down and out for hands in front of the body', () => {
    const s = new IkSolver(), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    let checked = 0;
    for (let lat = -0.25; lat <= 0.45; lat += 0.05) { // + = outwards from the shoulder, − = across the body
      for (let dy = -0.45; dy <= 0.2; dy += 0.05) {
        for (let fwd = 0.15; fwd <= 0.45; fwd += 0.1) {
          const sh = [-0.17, 1.38, 0];
          const target = [sh[0] - lat, sh[1] + dy, -fwd];
          s.reset();
          s.solve(frame({ t: 0, left: target, right: [0.25, 1.1, -0.3] }, f), out);
          const b = bend(out, J.leftUpperArm, J.leftLowerArm, J.leftHand);
          if (len(b) < 0.02) continue; // nearly straight: no meaningful bend direction
          checked++;
          expect(b[1]).toBeLessThan(0); // down
          if (lat >= 0) expect(-b[0]).toBeGreaterThan(-0.005); // out (left arm: −X), not tucked in
        }
      }
    }
    expect(checked).toBeGreaterThan(300);
  });

  it('no elbow flip when the hand sweeps across the body, up and down, or around', () => {
    const s = new IkSolver(), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    const sweeps: Array<(k: number) => number[]> = [
      (k) => [0.5 - k * 1.1, 1.2, -0.3], // right side → far left, chest height, in front
      (k) => [-0.25, 0.8 + k * 1.2, -0.3], // hip → overhead, in front
      (k) => [-0.17 - 0.55 * Math.sin(k * Math.PI), 1.3, -0.55 * Math.cos(k * Math.PI)], // front → side → back
      (k) => [0.35 - k * 0.9, 1.5, -0.2], // across the face
    ];
    for (const sweep of sweeps) {
      s.reset();
      let prevElbow: number[] | null = null, worstJump = 0;
      for (let i = 0; i <= 200; i++) {
        s.solve(frame({ t: i / HZ, left: sweep(i / 200), right: [0.25, 1.1, -0.3] }, f), out);
        const e = jp(out, J.leftLowerArm);
        if (prevElbow) worstJump = Math.max(worstJump, len(sub(e, prevElbow)));
        prevElbow = e;
      }
      // The hand moves ≤ 1.7 cm per frame here; a flip would swing the elbow by tens of cm.
      expect(worstJump).toBeLessThan(0.04);
    }
  });

  it('the hand orientation comes from the controller', () => {
    const s = new IkSolver(), out = new Float32Array(POSE_FLOATS);
    const q = [0.2, -0.5, 0.3, 0.6], ql = Math.hypot(...q);
    s.solve(frame({ t: 0, left: [-0.25, 1.1, -0.3], right: [0.25, 1.1, -0.3], leftQ: q, rightQ: [0, 0, 0, 2] }), out);
    for (let i = 0; i < 4; i++) expect(s.handQuats[i]).toBeCloseTo(q[i] / ql, 6);
    expect(Array.from(s.handQuats.subarray(4, 8))).toEqual([0, 0, 0, 1]);
  });

  it('body yaw follows a held head turn with stiffness, and ignores a brief glance', () => {
    const out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    // Held turn to 90°.
    let s = new IkSolver();
    let at02 = 0;
    for (let i = 0; i <= 6 * HZ; i++) {
      s.solve(frame({ t: i / HZ, yaw: i === 0 ? 0 : 90 * DEG }, f), out);
      if (i === Math.round(0.2 * HZ)) at02 = s.state.bodyYaw;
    }
    expect(at02 / DEG).toBeLessThan(30); // no snap
    expect(Math.abs(s.state.bodyYaw / DEG - 90)).toBeLessThan(4); // but it gets there
    // A 70° glance for 0.4 s (eased in and out), then back.
    s = new IkSolver();
    let peak = 0;
    for (let i = 0; i <= 5 * HZ; i++) {
      const t = i / HZ, g = t > 0.5 && t < 0.9 ? Math.sin(((t - 0.5) / 0.4) * Math.PI) : 0;
      s.solve(frame({ t, yaw: 70 * DEG * Math.min(1, 2 * g) }, f), out);
      peak = Math.max(peak, Math.abs(s.state.bodyYaw));
    }
    expect(peak / DEG).toBeLessThan(30);
    expect(Math.abs(s.state.bodyYaw / DEG)).toBeLessThan(5);
  });

  it('the hands inform the body yaw', () => {
    const out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    const hy = standingHeadHeight(null) - 0.3;
    const handsAt = (yaw: number) => {
      const c = Math.cos(yaw), sn = Math.sin(yaw), rel = (x: number, z: number) => [x * c + z * sn, hy, -x * sn + z * c];
      return { left: rel(-0.25, -0.35), right: rel(0.25, -0.35) };
    };
    // Head straight ahead, hands turned 40° to the left: the body turns part of the way.
    const s = new IkSolver();
    for (let i = 0; i <= 6 * HZ; i++) s.solve(frame({ t: i / HZ, ...handsAt(40 * DEG) }, f), out);
    expect(s.state.bodyYaw / DEG).toBeGreaterThan(8);
    expect(s.state.bodyYaw / DEG).toBeLessThan(32);
    // Turning head and hands together is followed faster than the head alone.
    const a = new IkSolver(), b = new IkSolver();
    for (let i = 0; i <= 0.6 * HZ; i++) {
      const yaw = i === 0 ? 0 : 80 * DEG;
      a.solve(frame({ t: i / HZ, yaw, ...handsAt(i === 0 ? 0 : yaw) }, f), out);
      b.solve(frame({ t: i / HZ, yaw, ...handsAt(0) }, f), out);
    }
    expect(a.state.bodyYaw).toBeGreaterThan(b.state.bodyYaw + 5 * DEG);
  });

  it('uses real dt: the body turns the same at 30, 72, 90 and 144 Hz', () => {
    const out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    const at = (hz: number): number => {
      const s = new IkSolver();
      for (let i = 0; i <= hz; i++) s.solve(frame({ t: i / hz, yaw: i === 0 ? 0 : 90 * DEG }, f), out);
      return s.state.bodyYaw;
    };
    const ref = at(90);
    for (const hz of [30, 72, 144]) expect(Math.abs(at(hz) - ref) / DEG).toBeLessThan(1);
  });

  it('standing: the spine is upright under the head; looking down flexes the neck and leans the chest a little', () => {
    const s = new IkSolver(), out = new Float32Array(POSE_FLOATS), f = createInputFrame();
    for (let i = 0; i < HZ; i++) s.solve(frame({ t: i / HZ }, f), out);
    const hips0 = jp(out, J.hips);
    expect(Math.hypot(hips0[0], hips0[2])).toBeLessThan(0.01);
    expect(angle(sub(jp(out, J.neck), jp(out, J.chest)), [0, 1, 0])).toBeLessThan(1 * DEG);
    for (let i = HZ; i < 3 * HZ; i++) s.solve(frame({ t: i / HZ, pitch: -60 * DEG }, f), out);
    const chestUp = sub(jp(out, J.neck), jp(out, J.chest));
    const lean = Math.atan2(-chestUp[2], chestUp[1]) / DEG; // forward is −Z
    expect(lean).toBeGreaterThan(3);
    expect(lean).toBeLessThan(30);
    // The skull base stays where the input puts it, so the flexed neck and chest carry the body back a
    // little (as the hips of someone looking at their feet are behind their skull base), not down.
    const hips = jp(out, J.hips);
    expect(hips[2] - hips0[2]).toBeGreaterThan(0);
    expect(hips[2] - hips0[2]).toBeLessThan(0.12);
    expect(Math.abs(hips[1] - hips0[1])).toBeLessThan(0.03);
    expect(s.state.steps).toBe(0);
  });
});
