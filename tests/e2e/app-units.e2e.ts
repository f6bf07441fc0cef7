// Node-side checks of the app layer's plain-math modules (no browser): the XR → input conversion and
// its documented offsets, the frame-rate choice and meter, the arm re-solve that hides the Worker's
// delay, the demo replay against the real boxing database, and the database-list helpers.
// They live in the e2e suite because tests/e2e is the app's test folder; they take milliseconds.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import {
  chooseFrameRate, EYES_TO_HEAD_JOINT, GRIP_TO_WRIST, HandSource, heightFromEyes, RateMeter, RAY_TO_WRIST,
  writeHand, writeHead, type PoseLike,
} from '../../src/app/xr-input.ts';
import { ArmResolver, MAX_HAND_OFFSET } from '../../src/engine/arm-resolve.ts';
import { ClipReplay, chooseReplayClip } from '../../src/app/demo.ts';
import { defaultDatabase, needsAttribution, parseIndex } from '../../src/app/settings.ts';
import { readMotionDatabase } from '../../src/engine/motiondb.ts';
import { restPose } from '../../src/engine/ik/index.ts';
import { J, POSE_FLOATS } from '../../src/engine/skeleton.ts';
import {
  createInputFrame, DEFAULT_BODY, IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS,
  IN_RIGHT_TRACKED, IN_TIME,
} from '../../src/engine/types.ts';
import { ROOT } from './helpers.ts';

const pose = (p: [number, number, number], q: [number, number, number, number] = [0, 0, 0, 1], emulated = false): PoseLike => ({
  transform: { position: { x: p[0], y: p[1], z: p[2] }, orientation: { x: q[0], y: q[1], z: q[2], w: q[3] } },
  emulatedPosition: emulated,
});
const S = Math.SQRT1_2;

describe('xr-input: viewer and controller poses → the engine input frame', () => {
  it('the head joint sits 9 cm below and 8 cm behind the eyes, in the head frame', () => {
    const f = createInputFrame();
    writeHead(f, 12.5, pose([1, 1.6, 2]));
    expect(f[IN_TIME]).toBe(12.5);
    expect([f[IN_HEAD_POS], f[IN_HEAD_POS + 1], f[IN_HEAD_POS + 2]]).toEqual([1 + EYES_TO_HEAD_JOINT[0], 1.6 + EYES_TO_HEAD_JOINT[1], 2 + EYES_TO_HEAD_JOINT[2]]);
    // Turned 90° to the left (about +Y): "behind" is now +X.
    writeHead(f, 0, pose([1, 1.6, 2], [0, S, 0, S]));
    expect(f[IN_HEAD_POS]).toBeCloseTo(1.08, 9);
    expect(f[IN_HEAD_POS + 1]).toBeCloseTo(1.51, 9);
    expect(f[IN_HEAD_POS + 2]).toBeCloseTo(2, 9);
    expect(f[IN_HEAD_QUAT + 1]).toBeCloseTo(S, 9);
  });

  it('grip → wrist, ray → wrist, hand joint as is; orientations in the grip frame', () => {
    const f = createInputFrame();
    writeHand(f, 'left', pose([0.2, 1.3, -0.3]), HandSource.Grip);
    expect([f[IN_LEFT_POS], f[IN_LEFT_POS + 1], f[IN_LEFT_POS + 2]].map((v) => +v.toFixed(9))).toEqual([0.2 + GRIP_TO_WRIST[0], +(1.3 + GRIP_TO_WRIST[1]).toFixed(9), +(-0.3 + GRIP_TO_WRIST[2]).toFixed(9)]);
    expect(f[IN_LEFT_TRACKED]).toBe(1);
    writeHand(f, 'right', pose([0, 1, 0]), HandSource.TargetRay);
    expect(f[IN_RIGHT_POS + 1]).toBeCloseTo(1 + RAY_TO_WRIST[1], 9);
    expect(f[IN_RIGHT_POS + 2]).toBeCloseTo(RAY_TO_WRIST[2], 9);
    writeHand(f, 'left', pose([0.1, 1.1, -0.1], [0, 0, 0, 1]), HandSource.Joint);
    expect([f[IN_LEFT_POS], f[IN_LEFT_POS + 1], f[IN_LEFT_POS + 2]]).toEqual([0.1, 1.1, -0.1]);
    // The joint's orientation is pitched onto the grip convention: a unit quaternion about X.
    expect(f[IN_LEFT_QUAT + 1]).toBe(0);
    expect(Math.hypot(f[IN_LEFT_QUAT], f[IN_LEFT_QUAT + 3])).toBeCloseTo(1, 12);
    expect(f[IN_LEFT_QUAT]).toBeGreaterThan(0);
  });

  it('a lost hand keeps its last values with tracked = 0; emulated positions count as lost only when asked', () => {
    const f = createInputFrame();
    writeHand(f, 'right', pose([0.3, 1.2, -0.2]), HandSource.Grip);
    const kept = f.slice(IN_RIGHT_POS, IN_RIGHT_POS + 3);
    writeHand(f, 'right', null, HandSource.Grip);
    expect(f[IN_RIGHT_TRACKED]).toBe(0);
    expect(f.slice(IN_RIGHT_POS, IN_RIGHT_POS + 3)).toEqual(kept);
    writeHand(f, 'right', pose([0.3, 1.2, -0.2], [0, 0, 0, 1], true), HandSource.Grip, true);
    expect(f[IN_RIGHT_TRACKED]).toBe(0);
    writeHand(f, 'right', pose([0.3, 1.2, -0.2], [0, 0, 0, 1], true), HandSource.Grip, false);
    expect(f[IN_RIGHT_TRACKED]).toBe(1);
    writeHand(f, 'right', pose([NaN, 1, 0]), HandSource.Grip);
    expect(f[IN_RIGHT_TRACKED]).toBe(0);
    writeHand(f, 'right', pose([0, 1, 0]), HandSource.None);
    expect(f[IN_RIGHT_TRACKED]).toBe(0);
  });

  it('height calibration: eye height + 0.1 m', () => {
    expect(heightFromEyes(1.62)).toBeCloseTo(1.72, 12);
  });

  it('frame rate: 90 Hz when offered (the databases are 90 Hz), else the highest up to 120; ?fps= wins', () => {
    expect(chooseFrameRate(new Float32Array([72, 80, 90, 120]))).toBe(90);
    expect(chooseFrameRate([72, 120])).toBe(120);
    expect(chooseFrameRate([72, 144])).toBe(72);
    expect(chooseFrameRate([60])).toBe(60);
    expect(chooseFrameRate([72, 80, 90, 120], 120)).toBe(120);
    expect(chooseFrameRate([72, 90], 120)).toBe(90);
    expect(chooseFrameRate(undefined)).toBeNull();
    const m = new RateMeter();
    for (let i = 0; i < 400; i++) m.tick(i * (1000 / 72) + (i === 200 ? 3 : 0));
    expect(m.hz).toBeGreaterThan(71);
    expect(m.hz).toBeLessThan(73);
  });
});

describe('arm re-solve: the Worker pose brought to this frame', () => {
  const body = restPose(DEFAULT_BODY, new Float32Array(POSE_FLOATS));
  const inputFor = (p: Float32Array, dx = 0): Float64Array => {
    const f = createInputFrame();
    for (let a = 0; a < 3; a++) {
      f[IN_HEAD_POS + a] = p[3 * J.head + a];
      f[IN_LEFT_POS + a] = p[3 * J.leftHand + a];
      f[IN_RIGHT_POS + a] = p[3 * J.rightHand + a];
    }
    f[IN_LEFT_POS] += dx;
    f[IN_LEFT_TRACKED] = 1; f[IN_RIGHT_TRACKED] = 1;
    return f;
  };
  const len = (p: Float32Array, a: number, b: number) => Math.hypot(p[3 * a] - p[3 * b], p[3 * a + 1] - p[3 * b + 1], p[3 * a + 2] - p[3 * b + 2]);

  it('wrists go to the current targets, the body follows the head, bone lengths are kept', () => {
    const arms = new ArmResolver();
    const answered = inputFor(body);
    arms.remember(answered);
    // A frame later: the head moved 2 cm forward; the right hand came a quarter of the way in towards
    // the shoulder and moved 3 cm up and forward (a reachable target whatever the rest pose).
    const now = inputFor(body);
    now[IN_HEAD_POS + 2] -= 0.02;
    for (let a = 0; a < 3; a++) now[IN_RIGHT_POS + a] += 0.25 * (body[3 * J.rightUpperArm + a] - body[3 * J.rightHand + a]);
    now[IN_RIGHT_POS + 1] += 0.03; now[IN_RIGHT_POS + 2] -= 0.03;
    arms.remember(now);
    const out = new Float32Array(POSE_FLOATS);
    arms.apply(body, now, out);
    expect(arms.framesBehind).toBe(1);
    expect(out[3 * J.head + 2]).toBeCloseTo(body[3 * J.head + 2] - 0.02, 5);
    expect(out[3 * J.rightHand + 1]).toBeCloseTo(now[IN_RIGHT_POS + 1], 4);
    expect(out[3 * J.rightHand + 2]).toBeCloseTo(now[IN_RIGHT_POS + 2], 4);
    expect(len(out, J.rightUpperArm, J.rightLowerArm)).toBeCloseTo(len(body, J.rightUpperArm, J.rightLowerArm), 5);
    expect(len(out, J.rightLowerArm, J.rightHand)).toBeCloseTo(len(body, J.rightLowerArm, J.rightHand), 5);
  });

  it('keeps the Worker\'s accentuation offset, clamped to MAX_HAND_OFFSET; an untracked arm is left alone', () => {
    const arms = new ArmResolver();
    const worker = body.slice();
    worker[3 * J.leftHand] -= 0.02; // the Worker put the left wrist 2 cm from the input's
    const answered = inputFor(body);
    arms.remember(answered);
    const out = new Float32Array(POSE_FLOATS);
    arms.apply(worker, answered, out);
    expect(out[3 * J.leftHand]).toBeCloseTo(answered[IN_LEFT_POS] - 0.02, 4);

    const far = body.slice();
    far[3 * J.rightHand + 2] -= 0.3; // a wild 30 cm
    arms.apply(far, answered, out);
    const off = Math.hypot(out[3 * J.rightHand] - answered[IN_RIGHT_POS], out[3 * J.rightHand + 1] - answered[IN_RIGHT_POS + 1], out[3 * J.rightHand + 2] - answered[IN_RIGHT_POS + 2]);
    expect(off).toBeLessThanOrEqual(MAX_HAND_OFFSET + 1e-4);

    const lost = inputFor(body, 0.2);
    lost[IN_LEFT_TRACKED] = 0;
    arms.apply(body, lost, out);
    expect(out[3 * J.leftHand]).toBeCloseTo(body[3 * J.leftHand], 5); // not chasing the stale controller
  });
});

describe('demo replay and database list', () => {
  const bytes = readFileSync(join(ROOT, 'public', 'motiondb', 'boxing.cmdb'));
  const db = readMotionDatabase(bytes);

  it('input head = HEAD, hands = head + POSE wrists, re-centred horizontally by the same offset', () => {
    const { clip, heldOut, from, to } = chooseReplayClip(db);
    expect(heldOut).toBe(true);
    // A single-clip database replays (and holds out) the second half of its clip.
    if (db.meta.clips.length === 1) expect([from, to]).toEqual([Math.floor(db.meta.clips[0].frames / 2), db.meta.clips[0].frames]);
    const r = new ClipReplay(db, clip);
    const f = createInputFrame();
    const c = db.meta.clips[clip];
    for (const k of [0, 10, 500]) {
      r.write(f, k / 90);
      const row = c.poseOffset + k;
      expect(f[IN_HEAD_POS + 1]).toBeCloseTo(db.head[7 * row + 1], 5);
      for (let a = 0; a < 3; a++) {
        expect(f[IN_LEFT_POS + a] - f[IN_HEAD_POS + a]).toBeCloseTo(db.poses[row * POSE_FLOATS + 3 * J.leftHand + a], 5);
        expect(f[IN_RIGHT_POS + a] - f[IN_HEAD_POS + a]).toBeCloseTo(db.poses[row * POSE_FLOATS + 3 * J.rightHand + a], 5);
      }
      expect(f[IN_LEFT_TRACKED]).toBe(1);
    }
    // It loops.
    r.write(f, c.frames / 90 + 10 / 90);
    const again = f[IN_HEAD_POS + 1];
    r.write(f, 10 / 90);
    expect(again).toBeCloseTo(f[IN_HEAD_POS + 1], 6);
  });

  it('index.json: boxing first; Bandai-Namco databases need the licence line, CMU ones do not', () => {
    const index = parseIndex(JSON.parse(readFileSync(join(ROOT, 'public', 'motiondb', 'index.json'), 'utf8')));
    expect(defaultDatabase(index, null)).toBe('boxing');
    expect(defaultDatabase(index, 'running')).toBe('running');
    expect(defaultDatabase(index, 'nope')).toBe('boxing');
    for (const d of index.databases) expect(needsAttribution(d)).toBe(d.sources?.includes('bandai-namco-1') ?? false);
  });
});
