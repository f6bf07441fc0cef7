// The evaluation's device model (eval/device.ts): the app's conversion inverted and re-applied, seeded
// noise, the display rate, the Worker's delay and the arm re-solve, the app's calibration.
import { existsSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { describe, expect, it } from 'vitest';
import { createInputFrame, IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME, INPUT_FLOATS } from '../src/engine/types.ts';
import { eyesFromHeadJoint, gripFromWrist, HandSource, writeHand, writeHead, type PoseLike } from '../src/engine/xr-input.ts';
import { J, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IkSolver } from '../src/engine/ik/index.ts';
import { ArmResolver } from '../src/engine/arm-resolve.ts';
import { DEFAULT_DEVICE, DelayedSolver, deviceRecording, GaussianNoise, loadDeviceExtras } from '../eval/device.ts';
import { loadDatabase, ROOT } from '../eval/cli.ts';
import { recordSegment } from '../eval/replay.ts';

const pose = (x: number, y: number, z: number, q: number[]): PoseLike => ({ transform: { position: { x, y, z }, orientation: { x: q[0], y: q[1], z: q[2], w: q[3] } } });
const unit = (q: number[]) => { const n = Math.hypot(...q); return q.map((v) => v / n); };

describe('device model: the app\'s offsets inverted', () => {
  it('eyes and grips built by the inverses come back through writeHead / writeHand to within 1e-6 m', () => {
    let seed = 3;
    const rnd = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647 - 0.5; };
    const f = createInputFrame(), tmp = new Float64Array(3);
    for (let i = 0; i < 200; i++) {
      const head = [rnd(), 1.5 + rnd(), rnd()], q = unit([rnd(), rnd(), rnd(), rnd()]);
      eyesFromHeadJoint(tmp, 0, head[0], head[1], head[2], q[0], q[1], q[2], q[3]);
      writeHead(f, 0, pose(tmp[0], tmp[1], tmp[2], q));
      for (let a = 0; a < 3; a++) expect(Math.abs(f[IN_HEAD_POS + a] - head[a])).toBeLessThan(1e-6);
      // The inverse moves the point: eyes ≠ head joint (the offset is 12 cm).
      expect(Math.hypot(tmp[0] - head[0], tmp[1] - head[1], tmp[2] - head[2])).toBeCloseTo(Math.hypot(0.09, 0.08), 9);
      const wrist = [rnd(), 1 + rnd(), rnd()], g = unit([rnd(), rnd(), rnd(), rnd()]);
      gripFromWrist(tmp, 0, wrist[0], wrist[1], wrist[2], g[0], g[1], g[2], g[3]);
      writeHand(f, 'left', pose(tmp[0], tmp[1], tmp[2], g), HandSource.Grip);
      for (let a = 0; a < 3; a++) expect(Math.abs(f[IN_LEFT_POS + a] - wrist[a])).toBeLessThan(1e-6);
    }
  });

  it('noise is seeded: the same seed gives the same stream, another seed another; σ as asked', () => {
    const a = new GaussianNoise(7), b = new GaussianNoise(7), c = new GaussianNoise(8);
    const xs = Array.from({ length: 20000 }, () => a.next());
    expect(Array.from({ length: 20000 }, () => b.next())).toEqual(xs);
    expect(Array.from({ length: 20000 }, () => c.next())).not.toEqual(xs);
    const m = xs.reduce((s, x) => s + x, 0) / xs.length, sd = Math.sqrt(xs.reduce((s, x) => s + (x - m) ** 2, 0) / xs.length);
    expect(Math.abs(m)).toBeLessThan(0.03);
    expect(sd).toBeGreaterThan(0.97);
    expect(sd).toBeLessThan(1.03);
  });
});

// The device model re-reads the source BVH (wrist orientations, T-pose frames): where the raw mocap is not
// beside the repository (a CI clone elsewhere; it is never committed), these tests cannot run, as in pytest.
const MOCAP = resolve(ROOT, '..', 'shared', 'mocap');
describe.skipIf(!existsSync(MOCAP))('device model on a shipped database (ingest/device.py extras)', () => {
  const d = loadDatabase(join(ROOT, 'public', 'motiondb', 'boxing.cmdb'));
  // (A skipped suite is still collected: load only where the source is there.)
  const extras = existsSync(MOCAP) ? loadDeviceExtras(ROOT, d.file!) : (null as unknown as ReturnType<typeof loadDeviceExtras>);
  const seg = { clip: 0, start: 100, end: 400 };

  it('without noise at 90 Hz the engine sees the mocap head and wrists (float32), with noise they move by ~σ', () => {
    const ideal = recordSegment(d.db, seg);
    const raw = { ...DEFAULT_DEVICE, filter: null }; // the conversion alone (the filter is tested below)
    const clean = deviceRecording(d.db, extras, seg, { ...raw, headNoise: 0, handNoise: 0 });
    expect(clean.frames).toBe(ideal.frames);
    for (let t = 0; t < clean.frames; t++) {
      for (const at of [IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS]) {
        for (let a = 0; a < 3; a++) expect(Math.abs(clean.input[t * INPUT_FLOATS + at + a] - ideal.input[t * INPUT_FLOATS + at + a])).toBeLessThan(2e-6);
      }
      expect(clean.input[t * INPUT_FLOATS + IN_TIME]).toBeCloseTo(t / 90, 9);
    }
    const noisy = deviceRecording(d.db, extras, seg, raw);
    const again = deviceRecording(d.db, extras, seg, raw);
    expect(Array.from(noisy.input)).toEqual(Array.from(again.input)); // reproducible
    let sh = 0, sl = 0;
    for (let t = 0; t < noisy.frames; t++) {
      for (let a = 0; a < 3; a++) {
        sh += (noisy.input[t * INPUT_FLOATS + IN_HEAD_POS + a] - clean.input[t * INPUT_FLOATS + IN_HEAD_POS + a]) ** 2;
        sl += (noisy.input[t * INPUT_FLOATS + IN_LEFT_POS + a] - clean.input[t * INPUT_FLOATS + IN_LEFT_POS + a]) ** 2;
      }
    }
    expect(Math.sqrt(sh / (3 * noisy.frames))).toBeCloseTo(0.001, 3);
    expect(Math.sqrt(sl / (3 * noisy.frames))).toBeCloseTo(0.002, 3);
    // Controllers report the mocap wrist's rotation, not identity.
    expect(Math.abs(noisy.input[IN_LEFT_QUAT + 3] - 1)).toBeGreaterThan(1e-3);
  });

  it('the app\'s input filter takes most of the noise\'s jerk off and follows the motion within millimetres', () => {
    const jerk = (r: { input: Float64Array; frames: number }, at: number) => {
      let s = 0;
      for (let t = 3; t < r.frames; t++) {
        let m = 0;
        for (let a = 0; a < 3; a++) {
          const x = (k: number) => r.input[(t - k) * INPUT_FLOATS + at + a];
          m += (x(0) - 3 * x(1) + 3 * x(2) - x(3)) ** 2;
        }
        s += Math.sqrt(m);
      }
      return s / (r.frames - 3);
    };
    const noisy = deviceRecording(d.db, extras, seg, { ...DEFAULT_DEVICE, filter: null });
    const filtered = deviceRecording(d.db, extras, seg);
    const clean = deviceRecording(d.db, extras, seg, { ...DEFAULT_DEVICE, filter: null, headNoise: 0, handNoise: 0 });
    for (const at of [IN_HEAD_POS, IN_LEFT_POS]) expect(jerk(filtered, at)).toBeLessThan(0.35 * jerk(noisy, at));
    let err = 0;
    for (let t = 0; t < clean.frames; t++) for (let a = 0; a < 3; a++) err += (filtered.input[t * INPUT_FLOATS + IN_LEFT_POS + a] - clean.input[t * INPUT_FLOATS + IN_LEFT_POS + a]) ** 2;
    expect(Math.sqrt(err / (3 * clean.frames))).toBeLessThan(0.01); // a boxer's punches, lag included
  });

  it('a 120 Hz device gives 4/3 the frames and the truth at the same instants', () => {
    const r90 = deviceRecording(d.db, extras, seg, { ...DEFAULT_DEVICE, headNoise: 0, handNoise: 0, filter: null });
    const r120 = deviceRecording(d.db, extras, seg, { ...DEFAULT_DEVICE, rate: 120, headNoise: 0, handNoise: 0, filter: null });
    expect(r120.frames).toBe(Math.floor(((seg.end - seg.start - 1) * 120) / 90) + 1);
    // Frame 4 at 120 Hz is frame 3 at 90 Hz (t = 1/30 s).
    for (let j = 0; j < 63; j++) expect(r120.truth[4 * POSE_FLOATS + j]).toBeCloseTo(r90.truth[3 * POSE_FLOATS + j], 5);
    expect(r120.input[4 * INPUT_FLOATS + IN_HEAD_POS + 1]).toBeCloseTo(r90.input[3 * INPUT_FLOATS + IN_HEAD_POS + 1], 5);
  });

  it('calibrates as the app does: height from the eyes at the T-pose frame, arm span from the held T-pose', () => {
    const r = deviceRecording(d.db, extras, seg);
    expect(r.calibration.heightFrom).toBe('tpose');
    expect(r.calibration.armSpanFrom).toBe('tpose');
    const h = d.db.meta.subjects[0].height;
    expect(Math.abs(r.calibration.body.height - h) / h).toBeLessThan(0.08); // eyes + 0.10 m against the head-top marker
    expect(r.calibration.body.armSpan / r.calibration.body.height).toBeGreaterThan(0.9);
    expect(r.calibration.body.armSpan / r.calibration.body.height).toBeLessThan(1.15);
  });
});

describe('the Worker\'s delay and the arm re-solve', () => {
  it('shows the answer to the previous input, brought to this frame by ArmResolver exactly as the app does', () => {
    const inner = new IkSolver(), ref = new IkSolver();
    const delayed = new DelayedSolver(inner, 1), arms = new ArmResolver();
    const frames: Float64Array[] = [];
    for (let t = 0; t < 30; t++) {
      const f = createInputFrame();
      f[IN_TIME] = t / 90;
      f[IN_HEAD_POS] = 0.01 * t; f[IN_HEAD_POS + 1] = 1.5; f[IN_HEAD_QUAT + 3] = 1;
      f[IN_LEFT_POS] = -0.3; f[IN_LEFT_POS + 1] = 1.1 + 0.02 * t; f[IN_LEFT_POS + 2] = -0.3;
      f[IN_RIGHT_POS] = 0.3; f[IN_RIGHT_POS + 1] = 1.1; f[IN_RIGHT_POS + 2] = -0.3 - 0.01 * t;
      f[IN_LEFT_TRACKED] = 1; f[IN_RIGHT_TRACKED] = 1;
      frames.push(f);
    }
    const out = new Float32Array(POSE_FLOATS), prev = new Float32Array(POSE_FLOATS), cur = new Float32Array(POSE_FLOATS), want = new Float32Array(POSE_FLOATS);
    for (let t = 0; t < frames.length; t++) {
      delayed.solve(frames[t], out);
      ref.solve(frames[t], cur);
      arms.remember(frames[t]);
      arms.apply(t === 0 ? cur : prev, frames[t], want, frames[Math.max(0, t - 1)][IN_TIME]);
      expect(Array.from(out)).toEqual(Array.from(want));
      prev.set(cur);
    }
    // The re-solve put the shown wrist on this frame's controller, not on the answered one.
    const last = frames[frames.length - 1];
    expect(Math.hypot(out[3 * J.leftHand] - last[IN_LEFT_POS], out[3 * J.leftHand + 1] - last[IN_LEFT_POS + 1], out[3 * J.leftHand + 2] - last[IN_LEFT_POS + 2])).toBeLessThan(0.045);
  });
});

describe('the arm re-solve keeps standing feet on the floor', () => {
  it('follows the head up and sideways, but not down through the floor', () => {
    const ik = new IkSolver({ height: 1.7, armSpan: 0 });
    const f = createInputFrame(), pose = new Float32Array(POSE_FLOATS), out = new Float32Array(POSE_FLOATS);
    f[IN_HEAD_POS + 1] = 1.5; f[IN_LEFT_TRACKED] = 0; f[IN_RIGHT_TRACKED] = 0;
    for (let t = 0; t < 60; t++) { f[IN_TIME] = t / 90; ik.solve(f, pose); }
    let low = Infinity;
    for (const j of [J.leftFoot, J.leftToes, J.rightFoot, J.rightToes]) low = Math.min(low, pose[3 * j + 1]);
    // Stand the pose exactly on the floor, as the engine's floor contact does.
    for (let i = 1; i < POSE_FLOATS; i += 3) pose[i] -= low;
    const arms = new ArmResolver();
    arms.remember(f);
    const now = Float64Array.from(f);
    now[IN_HEAD_POS + 1] = pose[3 * J.head + 1] - 0.01; now[IN_HEAD_POS] = pose[3 * J.head] + 0.02; // 1 cm down, 2 cm sideways
    arms.apply(pose, now, out, f[IN_TIME]);
    for (const j of [J.leftFoot, J.leftToes, J.rightFoot, J.rightToes]) expect(out[3 * j + 1]).toBeGreaterThanOrEqual(pose[3 * j + 1] - 1e-6);
    expect(out[3 * J.head]).toBeCloseTo(now[IN_HEAD_POS], 6);
    now[IN_HEAD_POS + 1] = pose[3 * J.head + 1] + 0.01; // up: followed exactly
    arms.apply(pose, now, out, f[IN_TIME]);
    expect(out[3 * J.head + 1]).toBeCloseTo(now[IN_HEAD_POS + 1], 6);
    // As the engine leaves it: its floor contact puts the lowest foot at 0 in double precision, and the Float32
    // pose rounds that to a hair below. Still standing: the head's descent does not push the feet down.
    const k = [J.leftFoot, J.leftToes, J.rightFoot, J.rightToes].reduce((a, j) => (pose[3 * j + 1] < pose[3 * a + 1] ? j : a));
    pose[3 * k + 1] = -1e-9;
    now[IN_HEAD_POS + 1] = pose[3 * J.head + 1] - 0.02;
    arms.apply(pose, now, out, f[IN_TIME]);
    for (const j of [J.leftFoot, J.leftToes, J.rightFoot, J.rightToes]) expect(out[3 * j + 1]).toBeGreaterThanOrEqual(Math.min(0, pose[3 * j + 1]) - 1e-6);
  });
});


describe('the arm re-solve holds a foot the Worker has locked', () => {
  it('a locked foot is not moved with the head (faded in over HOLD_SECONDS); a free one is', async () => {
    const { FOOT_LOCKED_L } = await import('../src/engine/foot-lock.ts');
    const { HOLD_SECONDS } = await import('../src/engine/arm-resolve.ts');
    const ik = new IkSolver({ height: 1.7, armSpan: 0 });
    const f = createInputFrame(), pose = new Float32Array(POSE_FLOATS), out = new Float32Array(POSE_FLOATS);
    f[IN_HEAD_POS + 1] = 1.5; f[IN_LEFT_TRACKED] = 0; f[IN_RIGHT_TRACKED] = 0;
    for (let t = 0; t < 60; t++) { f[IN_TIME] = t / 90; ik.solve(f, pose); }
    const len = (p: Float32Array, a: number, b: number) => Math.hypot(p[3 * a] - p[3 * b], p[3 * a + 1] - p[3 * b + 1], p[3 * a + 2] - p[3 * b + 2]);
    const arms = new ArmResolver();
    const frames = Math.ceil(HOLD_SECONDS * 90) + 2;
    const now = Float64Array.from(f);
    let firstMove = NaN;
    for (let k = 0; k < frames; k++) {
      // Each frame the head is 2 cm right of the pose the Worker answered with.
      const answered = Float64Array.from(f);
      answered[IN_TIME] = 1 + k / 90;
      arms.remember(answered);
      now.set(answered);
      now[IN_TIME] = answered[IN_TIME] + 1 / 90;
      now[IN_HEAD_POS] = pose[3 * J.head] + 0.02;
      arms.apply(pose, now, out, answered[IN_TIME], FOOT_LOCKED_L);
      if (k === 0) firstMove = out[3 * J.leftFoot] - pose[3 * J.leftFoot];
    }
    // Faded in: at first still mostly moved with the head, at the end held where the Worker put it.
    expect(firstMove).toBeGreaterThan(0.015);
    expect(out[3 * J.leftFoot]).toBeCloseTo(pose[3 * J.leftFoot], 4);
    expect(out[3 * J.leftFoot + 2]).toBeCloseTo(pose[3 * J.leftFoot + 2], 4);
    expect(out[3 * J.leftToes] - out[3 * J.leftFoot]).toBeCloseTo(pose[3 * J.leftToes] - pose[3 * J.leftFoot], 4);
    expect(len(out, J.leftUpperLeg, J.leftLowerLeg)).toBeCloseTo(len(pose, J.leftUpperLeg, J.leftLowerLeg), 4);
    expect(len(out, J.leftLowerLeg, J.leftFoot)).toBeCloseTo(len(pose, J.leftLowerLeg, J.leftFoot), 4);
    // The hip and the free (right) foot moved with the head.
    expect(out[3 * J.leftUpperLeg] - pose[3 * J.leftUpperLeg]).toBeCloseTo(0.02, 5);
    expect(out[3 * J.rightFoot] - pose[3 * J.rightFoot]).toBeCloseTo(0.02, 5);
    // Released (no lock bits): the hold fades out and the foot follows the head again.
    for (let k = 0; k < frames; k++) { now[IN_TIME] += 1 / 90; arms.apply(pose, now, out, NaN, 0); }
    expect(out[3 * J.leftFoot] - pose[3 * J.leftFoot]).toBeCloseTo(0.02, 5);
  });
});
