// The whole per-frame pipeline on real databases: self-reproduction, the strength dial, the fallback,
// determinism and robustness against every kind of bad input a headset can produce.
import { describe, expect, it } from 'vitest';
import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine } from '../src/engine/session.ts';
import { clipInputFrame, clipWorldPose } from '../src/engine/replay.ts';
import { IkSolver, wristsFromArmSpan } from '../src/engine/ik/index.ts';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { dbConventionHeight, HEAD_JOINT_BELOW_HEIGHT, relativeBoneLengths, standingHeadRatio, subjectClips } from '../src/engine/retarget.ts';
import {
  IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME, INPUT_FLOATS,
} from '../src/engine/types.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { rng } from './helpers/rng.ts';
import { pooledScale } from '../src/engine/detect.ts';

const dbDir = join(__dirname, '..', 'public', 'motiondb');
function load(name: string): MotionDatabase {
  return readMotionDatabase(readFileSync(join(dbDir, `${name}.cmdb`)));
}
const haveDbs = existsSync(join(dbDir, 'boxing.cmdb'));

function meanJointError(a: Float32Array, b: Float32Array): number {
  let s = 0;
  for (let j = 0; j < JOINT_COUNT; j++) s += Math.hypot(a[3 * j] - b[3 * j], a[3 * j + 1] - b[3 * j + 1], a[3 * j + 2] - b[3 * j + 2]);
  return s / JOINT_COUNT;
}
function maxDistFromHead(p: Float32Array): number {
  let m = 0;
  for (let j = 0; j < JOINT_COUNT; j++) {
    m = Math.max(m, Math.hypot(p[3 * j] - p[3 * J.head], p[3 * j + 1] - p[3 * J.head + 1], p[3 * j + 2] - p[3 * J.head + 2]));
  }
  return m;
}

type Engine = ReturnType<typeof createEngine>;
/** Only `clip`'s subject searchable (boxing has two boxers): the bones are then the subject's own proportions. */
function keepOwnSubject(engine: Engine, db: MotionDatabase, clip: number): void {
  const keep = new Uint8Array(db.windows);
  for (let w = 0; w < db.windows; w++) keep[w] = db.windowSubject[w] === db.meta.clips[clip].subject ? 1 : 0;
  expect(keep.includes(0)).toBe(true);
  engine.keepWindows(keep);
}
/**
 * Replays a clip through the engine and calls `onEnd(error)` on every frame that ends one of the clip's own
 * windows at the captured speed (the mean joint error against the captured pose); returns how many.
 */
function replayOwnWindowEnds(engine: Engine, db: MotionDatabase, clip: number, onEnd: (error: number) => void): number {
  const ends = new Set<number>();
  for (let w = 0; w < db.windows; w++) if (db.windowClip[w] === clip && db.windowAug[w] === 1) ends.add(db.windowFrame[w]);
  const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS), truth = new Float32Array(POSE_FLOATS);
  let n = 0;
  for (let f = 0; f < db.meta.clips[clip].frames; f++) {
    clipInputFrame(db, clip, f, input);
    engine.solve(input, out);
    if (!ends.has(f)) continue;
    clipWorldPose(db, clip, f, truth);
    onEnd(meanJointError(out, truth)); n++;
  }
  return n;
}

describe.skipIf(!haveDbs)('accentuation pipeline on the shipped databases', () => {
  it('a trial fed back with k = 1 and its own windows in the database reproduces its poses within 1 cm', () => {
    const db = load('boxing');
    // Without the foot lock: it holds a planted foot still where the captured one creeps a few millimetres, and
    // this test is about the blend reproducing the poses (tests/foot-lock.test.ts tests the lock).
    // The subject's own META height, the database's convention: no head-to-head scaling (headScale is for the app's).
    const engine = createEngine(db, { params: { kLeft: 1, kRight: 1, footLock: false, headScale: false } });
    const clip = 0;
    const c = db.meta.clips[clip];
    // Only this clip's subject searchable, so its own windows reproduce its own poses.
    keepOwnSubject(engine, db, clip);
    engine.setBody({ height: db.meta.subjects[c.subject].height, armSpan: 0 });
    let worst = 0, sum = 0;
    const n = replayOwnWindowEnds(engine, db, clip, (e) => { worst = Math.max(worst, e); sum += e; });
    expect(n).toBeGreaterThan(100);
    expect(sum / n).toBeLessThan(0.002);
    expect(worst).toBeLessThan(0.01);
  });

  it('with head-to-head scaling, a user of the app\'s height convention is searched and scaled as the database subject', () => {
    // The app's height is eyes + 0.10 m, about 5 % above a CMU subject's META height: headScale maps it to the
    // database's convention (dbConventionHeight). The head-height feature and the matched poses' scale must use
    // that height too: on the raw app height the user's head looked 5 % low, so the search preferred crouched
    // windows (boxing cross-subject, docs/evaluation.md), and the poses came out 5 % large.
    const db = load('boxing');
    const engine = createEngine(db, { params: { kLeft: 1, kRight: 1, footLock: false } });
    const clip = 0;
    const c = db.meta.clips[clip];
    keepOwnSubject(engine, db, clip);
    const own = subjectClips(db, c.subject);
    const meta = db.meta.subjects[c.subject].height;
    // The app's height whose database-convention height is exactly the subject's META height.
    const appHeight = standingHeadRatio(db, own) * meta + HEAD_JOINT_BELOW_HEIGHT;
    expect(dbConventionHeight(appHeight, standingHeadRatio(db, own))).toBeCloseTo(meta, 9);
    expect(appHeight / meta).toBeGreaterThan(1.04);
    engine.setBody({ height: appHeight, armSpan: 0 });
    // Auto's match distance (detect.ts) compares the user's features with the database's at the same heights
    // (0.04 on these frames; 0.65 on the raw app height).
    const scale = pooledScale([db]), near = new Float64Array(2);
    let sum = 0, nearSum = 0;
    const n = replayOwnWindowEnds(engine, db, clip, (e) => {
      sum += e;
      engine.accentuator.matchDistanceIn(scale, near, 0);
      nearSum += near[0] + near[1];
    });
    expect(n).toBeGreaterThan(100);
    expect(sum / n).toBeLessThan(0.003);
    expect(nearSum / (2 * n)).toBeLessThan(0.1);
  });

  it('strength 0 is the IK avatar exactly, and strength moves the pose continuously towards CoolMoves', () => {
    const db = load('basketball');
    const ik = new IkSolver();
    const a = createEngine(db, { params: { strength: 0 } });
    const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS), ref = new Float32Array(POSE_FLOATS);
    a.excludeClip(0);
    for (let f = 0; f < 200; f++) {
      clipInputFrame(db, 0, f, input);
      a.solve(input, out);
      ik.solve(input, ref);
      expect(Array.from(out)).toEqual(Array.from(ref));
    }
    const half = createEngine(db, { params: { strength: 0.5 } });
    const full = createEngine(db, { params: { strength: 1 } });
    const ikOnly = createEngine(db, { params: { strength: 0 } });
    const oh = new Float32Array(POSE_FLOATS), of = new Float32Array(POSE_FLOATS), oi = new Float32Array(POSE_FLOATS);
    for (const e of [half, full, ikOnly]) e.excludeClip(0);
    let dHalf = 0, dFull = 0;
    for (let f = 0; f < 200; f++) {
      clipInputFrame(db, 0, f, input);
      half.solve(input, oh); full.solve(input, of); ikOnly.solve(input, oi);
      dHalf += meanJointError(oh, oi); dFull += meanJointError(of, oi);
    }
    expect(dHalf).toBeGreaterThan(0);
    expect(dHalf).toBeLessThan(dFull);
  });

  it('with nothing within the threshold the pose glides to the IK pose, without a jump', () => {
    const db = load('basketball');
    const engine = createEngine(db);
    engine.excludeClip(0);
    const ik = new IkSolver();
    const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS), prev = new Float32Array(POSE_FLOATS), ref = new Float32Array(POSE_FLOATS);
    for (let f = 0; f < 60; f++) { clipInputFrame(db, 0, f, input); engine.solve(input, out); ik.solve(input, ref); }
    expect(meanJointError(out, ref)).toBeGreaterThan(0.01); // CoolMoves differs from IK while it matches
    engine.setParams({ threshold: 1e-6 });
    let biggestStep = 0;
    prev.set(out);
    for (let f = 60; f < 200; f++) {
      clipInputFrame(db, 0, f, input);
      engine.solve(input, out); ik.solve(input, ref);
      // The body moves by the motion itself plus a bounded share of the gap to IK per frame: no jump.
      biggestStep = Math.max(biggestStep, meanJointError(out, prev));
      prev.set(out);
    }
    expect(engine.accentuator.fallback).toBeGreaterThan(0.99);
    expect(meanJointError(out, ref)).toBeLessThan(0.005);
    expect(biggestStep).toBeLessThan(0.06);
  });

  it('leaving out part of a clip drops exactly the windows that read any of those frames', () => {
    const db = load('boxing');
    const engine = createEngine(db);
    const from = 600, to = 900, size = db.meta.windowSize;
    engine.excludeClip(0, from, to);
    const kept = engine.kept!;
    let dropped = 0, slow = 0;
    for (let w = 0; w < db.windows; w++) {
      const f = db.windowFrame[w], a = db.windowAug[w];
      // The frames the window reads, enumerated: both neighbours of each of its samples f − (size − 1 − i)·a.
      const read = new Set<number>();
      for (let i = 0; i < size; i++) { const t = f - (size - 1 - i) * a; read.add(Math.floor(t + 1e-9)); read.add(Math.ceil(t - 1e-9)); }
      if (a === 1.5) { expect(Math.max(...read) - Math.min(...read)).toBe(12); slow++; }
      const overlaps = db.windowClip[w] === 0 && [...read].some((x) => x >= from && x < to);
      expect(kept[w], `window ${w} ending at ${f}, speed ${a}`).toBe(overlaps ? 0 : 1);
      dropped += overlaps ? 1 : 0;
    }
    expect(dropped).toBeGreaterThan(0);
    expect(slow).toBeGreaterThan(0); // the database has 1.5× windows, which reach 12 frames back
    engine.excludeClip(null);
    expect(engine.kept).toBeNull();
  });

  it('a held-out subject lends the engine neither windows nor body proportions', () => {
    const db = load('basketball');
    const engine = createEngine(db, { params: { headScale: false } }); // heights in the database's own convention
    // Keep subject 1's windows only (102): the bones must then have subject 1's proportions.
    const keep = new Uint8Array(db.windows);
    for (let w = 0; w < db.windows; w++) keep[w] = db.windowSubject[w] === 1 ? 1 : 0;
    engine.keepWindows(keep);
    const height = 1.6;
    engine.setBody({ height, armSpan: 0 });
    const clips = subjectClips(db, 1);
    const want = relativeBoneLengths(db, clips);
    const all = relativeBoneLengths(db);
    const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS);
    const subject0 = db.meta.clips.findIndex((c) => c.subject === 0);
    for (let f = 0; f < 60; f++) { clipInputFrame(db, subject0, f, input); engine.solve(input, out); }
    let differs = false;
    for (const j of [J.spine, J.chest, J.neck, J.leftUpperLeg, J.leftLowerLeg, J.rightFoot]) {
      const p = PARENTS[j];
      const len = Math.hypot(out[3 * j] - out[3 * p], out[3 * j + 1] - out[3 * p + 1], out[3 * j + 2] - out[3 * p + 2]);
      expect(len, `bone ${j}`).toBeCloseTo(want[j] * height, 4);
      if (Math.abs(want[j] - all[j]) * height > 1e-3) differs = true;
    }
    expect(differs).toBe(true); // the two subjects' proportions really differ, so the check means something
  });

  it('a calibrated arm span gives the user arms of their own length; the rest of the body keeps the database proportions', () => {
    const db = load('basketball');
    const height = 1.7, input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS);
    const chain = [J.leftShoulder, J.leftUpperArm, J.leftLowerArm, J.leftHand, J.rightShoulder, J.rightUpperArm, J.rightLowerArm, J.rightHand];
    const boneLength = (j: number) => { const p = PARENTS[j]; return Math.hypot(out[3 * j] - out[3 * p], out[3 * j + 1] - out[3 * p + 1], out[3 * j + 2] - out[3 * p + 2]); };
    const reach = (armSpan: number) => {
      const engine = createEngine(db, { params: { headScale: false } }); // the database's own height convention
      engine.excludeClip(0);
      engine.setBody({ height, armSpan });
      for (let f = 0; f < 40; f++) { clipInputFrame(db, 0, f, input); engine.solve(input, out); }
      return { reach: chain.reduce((s, j) => s + boneLength(j), 0) / 2, thigh: boneLength(J.leftLowerLeg), spine: boneLength(J.chest) };
    };
    const none = reach(0);
    const rel = relativeBoneLengths(db, db.meta.clips.flatMap((_, i) => (i === 0 ? [] : [i]))); // clip 0 is held out
    expect(none.reach).toBeCloseTo(chain.reduce((s, j) => s + rel[j], 0) / 2 * height, 4);
    for (const span of [1.55, 1.85]) {
      const r = reach(span);
      // Half the T-pose wrist distance is the chest-to-wrist chain.
      expect(r.reach).toBeCloseTo(wristsFromArmSpan(span, height) / 2, 4);
      expect(r.thigh).toBeCloseTo(none.thigh, 5);
      expect(r.spine).toBeCloseTo(none.spine, 5);
    }
  });

  it('keeps the feet out of the floor when a lower head pulls the matched pose down, bones unchanged', () => {
    const db = load('basketball');
    const lowest = (p: Float32Array) => Math.min(p[3 * J.leftFoot + 1], p[3 * J.leftToes + 1], p[3 * J.rightFoot + 1], p[3 * J.rightToes + 1]);
    const run = (floorContact: boolean) => {
      // The foot lock keeps feet out of the floor too: off here, so that floorContact alone is tested.
      const engine = createEngine(db, { params: { floorContact, footLock: false } });
      engine.excludeClip(0);
      const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS);
      let min = Infinity;
      for (let f = 0; f < 300; f++) {
        clipInputFrame(db, 0, f, input);
        // A user 25 cm lower than the capture (a crouch the database never saw at this height).
        input[IN_HEAD_POS + 1] -= 0.25; input[IN_LEFT_POS + 1] -= 0.25; input[IN_RIGHT_POS + 1] -= 0.25;
        engine.solve(input, out);
        min = Math.min(min, lowest(out));
        for (let j = 1; j < JOINT_COUNT; j++) expect(Number.isFinite(out[3 * j])).toBe(true);
      }
      return min;
    };
    expect(run(false)).toBeLessThan(-0.05);
    expect(run(true)).toBeGreaterThan(-1e-4);
  });

  it('predictive smoothing follows a held-out run more closely than the plain moving average', () => {
    const db = load('running');
    const err = (smoothPredict: boolean) => {
      const engine = createEngine(db, { params: { smoothPredict } });
      let sum = 0, n = 0;
      const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS), truth = new Float32Array(POSE_FLOATS);
      for (const clip of [1, 3, 5]) {
        engine.excludeClip(clip);
        engine.setBody({ height: db.meta.subjects[db.meta.clips[clip].subject].height, armSpan: 0 });
        for (let f = 0; f < db.meta.clips[clip].frames; f++) {
          clipInputFrame(db, clip, f, input);
          engine.solve(input, out);
          clipWorldPose(db, clip, f, truth);
          sum += meanJointError(out, truth); n++;
        }
      }
      return sum / n;
    };
    const plain = err(false), predictive = err(true);
    expect(predictive).toBeLessThan(plain);
  });

  it('predicting the legs in the world (smoothLegsInWorld) follows a held-out subject\'s legs more closely', () => {
    const db = load('running');
    // Leave subject 09 out, replay it against subject 02's windows (the cross-subject case it was made for).
    const held = db.meta.subjects.findIndex((s) => s.id === '09');
    const keep = new Uint8Array(db.windows);
    for (let w = 0; w < db.windows; w++) keep[w] = db.windowSubject[w] === held ? 0 : 1;
    const legErr = (smoothLegsInWorld: boolean) => {
      const engine = createEngine(db, { params: { smoothLegsInWorld } });
      engine.keepWindows(keep);
      const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS), truth = new Float32Array(POSE_FLOATS);
      let sum = 0, n = 0;
      db.meta.clips.forEach((c, clip) => {
        if (c.subject !== held) return;
        engine.reset();
        engine.setBody({ height: db.meta.subjects[held].height, armSpan: 0 });
        for (let f = 0; f < c.frames; f++) {
          clipInputFrame(db, clip, f, input);
          engine.solve(input, out);
          clipWorldPose(db, clip, f, truth);
          for (const j of [J.leftLowerLeg, J.leftFoot, J.rightLowerLeg, J.rightFoot]) {
            sum += Math.hypot(out[3 * j] - truth[3 * j], out[3 * j + 1] - truth[3 * j + 1], out[3 * j + 2] - truth[3 * j + 2]); n++;
          }
        }
      });
      return sum / n;
    };
    const headRelative = legErr(false), world = legErr(true);
    expect(world).toBeLessThan(headRelative - 0.005);
  });

  it('a weaker pull on the legs (smoothLegPull < 1) keeps a held-out boxer\'s planted feet stiller', () => {
    const db = load('boxing');
    const held = 0, subject = db.meta.clips[held].subject;
    const keep = new Uint8Array(db.windows);
    for (let w = 0; w < db.windows; w++) keep[w] = db.windowSubject[w] === subject ? 0 : 1;
    // Mean horizontal ankle speed (m/s) over the frames where the truth's ankle is planted (eval/metrics.ts's rule).
    const skate = (smoothLegPull: number) => {
      const engine = createEngine(db, { params: { smoothLegPull, footLock: false } });
      engine.keepWindows(keep);
      engine.setBody({ height: db.meta.subjects[subject].height, armSpan: 0 });
      const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS), prev = new Float32Array(POSE_FLOATS);
      const truth = new Float32Array(POSE_FLOATS), prevTruth = new Float32Array(POSE_FLOATS);
      let sum = 0, n = 0;
      for (let f = 0; f < db.meta.clips[held].frames; f++) {
        clipInputFrame(db, held, f, input);
        engine.solve(input, out);
        clipWorldPose(db, held, f, truth);
        if (f > 0) {
          for (const j of [J.leftFoot, J.rightFoot]) {
            const i = 3 * j;
            if (!(Math.hypot(truth[i] - prevTruth[i], truth[i + 2] - prevTruth[i + 2]) * 90 < 0.15 && truth[i + 1] < 0.15)) continue;
            sum += Math.hypot(out[i] - prev[i], out[i + 2] - prev[i + 2]) * 90; n++;
          }
        }
        prev.set(out); prevTruth.set(truth);
      }
      expect(n).toBeGreaterThan(500);
      return sum / n;
    };
    const full = skate(1), weak = skate(0.6);
    expect(weak).toBeLessThan(0.9 * full);
  });

  it('running in place under clips that run forward: with the legs\' travel high-pass the feet stay on the floor', () => {
    const db = load('running');
    const clip = 0, c = db.meta.clips[clip];
    // The share of frames (after the first second) with a foot (ankle or toes) within 5 cm of the floor, the
    // head held where it started: the clips' forward travel, left in the legs' world prediction, lifts them off it.
    const grounded = (smoothLegTravelSeconds: number) => {
      const engine = createEngine(db, { params: { smoothLegTravelSeconds } });
      engine.excludeClip(clip);
      engine.setBody({ height: db.meta.subjects[c.subject].height, armSpan: 0 });
      const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS);
      let x0 = 0, z0 = 0, down = 0, n = 0;
      for (let f = 0; f < c.frames; f++) {
        clipInputFrame(db, clip, f, input);
        const hx = input[IN_HEAD_POS], hz = input[IN_HEAD_POS + 2];
        if (f === 0) { x0 = hx; z0 = hz; }
        for (const at of [IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS]) { input[at] -= hx - x0; input[at + 2] -= hz - z0; }
        engine.solve(input, out);
        if (f < 90) continue;
        const low = Math.min(out[3 * J.leftFoot + 1], out[3 * J.leftToes + 1], out[3 * J.rightFoot + 1], out[3 * J.rightToes + 1]);
        if (low < 0.05) down++;
        n++;
      }
      return down / n;
    };
    const highPass = grounded(4), none = grounded(1e9);
    expect(highPass).toBeGreaterThan(0.5);
    expect(highPass).toBeGreaterThan(none + 0.1);
  });

  it('parameters given at construction are clamped like live ones (k within the scratch arrays)', () => {
    const db = load('boxing');
    const engine = createEngine(db, { params: { kLeft: 500, kRight: 0, strength: 7 } });
    expect(engine.accentuator.params.kLeft).toBe(64);
    expect(engine.accentuator.params.kRight).toBe(1);
    expect(engine.accentuator.params.strength).toBe(1);
    const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS);
    for (let f = 0; f < 30; f++) { clipInputFrame(db, 0, f, input); engine.solve(input, out); }
    expect(out.every(Number.isFinite)).toBe(true);
  });

  it('switching headScale live rescales the user at once, as an engine built with that setting would', () => {
    const db = load('running');
    const body = { height: 1.75, armSpan: 0 };
    const live = createEngine(db), off = createEngine(db, { params: { headScale: false } }), on = createEngine(db);
    for (const e of [live, off, on]) e.setBody(body);
    live.setParams({ headScale: false });
    const input = new Float64Array(INPUT_FLOATS), ol = new Float32Array(POSE_FLOATS), oo = new Float32Array(POSE_FLOATS), on2 = new Float32Array(POSE_FLOATS);
    let differs = false;
    for (let f = 0; f < 60; f++) {
      clipInputFrame(db, 1, f, input);
      live.solve(input, ol); off.solve(input, oo); on.solve(input, on2);
      expect(ol).toEqual(oo);
      if (ol.some((v, i) => v !== on2[i])) differs = true;
    }
    expect(differs).toBe(true); // the setting does change the pose, so the equality above says something
  });

  it('is deterministic: two engines fed the same frames give bit-identical poses', () => {
    const db = load('running');
    const a = createEngine(db), b = createEngine(db);
    const input = new Float64Array(INPUT_FLOATS), oa = new Float32Array(POSE_FLOATS), ob = new Float32Array(POSE_FLOATS);
    for (let f = 0; f < db.meta.clips[1].frames; f++) {
      clipInputFrame(db, 1, f, input);
      a.solve(input, oa); b.solve(input, ob);
      expect(oa).toEqual(ob);
    }
  });

  it('survives NaN, Infinity, huge values, frozen and lost controllers, a 5 m teleport and a 1 s gap', () => {
    const db = load('boxing');
    const engine = createEngine(db);
    const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS);
    const clipFrames = db.meta.clips[0].frames;
    const check = (what: string) => {
      expect(out.every(Number.isFinite), what).toBe(true);
      expect(maxDistFromHead(out), what).toBeLessThan(3);
    };
    let t = 0;
    for (let f = 0; f < 900; f++) {
      clipInputFrame(db, 0, f % clipFrames, input);
      t += 1 / 90;
      input[IN_TIME] = t;
      const phase = Math.floor(f / 100);
      if (phase === 1) input[IN_LEFT_POS + (f % 3)] = NaN;
      if (phase === 2) input[IN_RIGHT_POS] = f % 2 ? Infinity : -Infinity;
      if (phase === 3) { input[IN_LEFT_POS] = 1e30; input[IN_HEAD_QUAT] = NaN; }
      if (phase === 4) { input[IN_RIGHT_POS] = 0.3; input[IN_RIGHT_POS + 1] = 1.2; input[IN_RIGHT_POS + 2] = -0.2; } // frozen
      if (phase === 5) { input[IN_LEFT_TRACKED] = 0; input[IN_LEFT_POS] = 0; input[IN_LEFT_POS + 1] = 0; input[IN_LEFT_POS + 2] = 0; }
      if (phase === 6 && f % 100 >= 50) { input[IN_HEAD_POS] += 5; input[IN_LEFT_POS] += 5; input[IN_RIGHT_POS] += 5; }
      if (phase === 7 && f % 100 === 50) { t += 1; input[IN_TIME] = t; }
      if (phase === 8) { input[IN_LEFT_TRACKED] = 0; input[IN_RIGHT_TRACKED] = 0; }
      engine.solve(input, out);
      check(`frame ${f}, phase ${phase}`);
    }
  });

  it('a property test over 100,000 random frames finds no NaN and no joint further than 3 m from the head', () => {
    const db = load('basketball');
    const engine = createEngine(db);
    const rand = rng(42);
    const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS);
    const pick = () => {
      const r = rand();
      if (r < 0.02) return NaN;
      if (r < 0.03) return rand() < 0.5 ? Infinity : -Infinity;
      if (r < 0.04) return (rand() - 0.5) * 1e12;
      return (rand() - 0.5) * 4;
    };
    let t = 0, worst = 0;
    for (let f = 0; f < 100_000; f++) {
      t += rand() < 0.01 ? rand() * 2 : 1 / (72 + rand() * 48);
      input[IN_TIME] = rand() < 0.005 ? NaN : t;
      for (let i = 1; i < 22; i++) input[i] = pick();
      input[IN_HEAD_POS + 1] = 1 + rand();
      input[IN_LEFT_TRACKED] = rand() < 0.9 ? 1 : 0;
      input[IN_RIGHT_TRACKED] = rand() < 0.9 ? 1 : 0;
      engine.solve(input, out);
      for (let i = 0; i < POSE_FLOATS; i++) if (!Number.isFinite(out[i])) throw new Error(`NaN at frame ${f}`);
      worst = Math.max(worst, maxDistFromHead(out));
    }
    expect(worst).toBeLessThan(3);
  }, 240_000); // 100k full frames: ~30 s alone, several times that on a loaded 2-core machine
});
