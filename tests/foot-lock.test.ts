// The foot lock (src/engine/foot-lock.ts) on synthetic stance sequences with known contact: a lock holds,
// a release blends back within the set time, nothing goes below the floor, the knee keeps the pose's side,
// the hips drop only as far as allowed; and a property test over 100,000 random frames with teleports and
// fast turns.
import { describe, expect, it } from 'vitest';
import {
  DEFAULT_FOOT_LOCK, FL_DT, FL_HEAD_SPEED, FL_MIX, FL_STEP_WEIGHT, FL_WEIGHT_L, FL_WEIGHT_R, FL_YAW, FootLock, type FootLockParams,
} from '../src/engine/foot-lock.ts';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { rng } from './helpers/rng.ts';

/** A standing body facing −Z, feet 20 cm apart, knees slightly forward (−Z), world metres. */
function standing(): Float32Array {
  const p = new Float32Array(POSE_FLOATS);
  const set = (j: number, x: number, y: number, z: number) => { p[3 * j] = x; p[3 * j + 1] = y; p[3 * j + 2] = z; };
  set(J.hips, 0, 0.95, 0); set(J.spine, 0, 1.05, 0); set(J.chest, 0, 1.3, 0); set(J.neck, 0, 1.45, 0); set(J.head, 0, 1.55, 0);
  for (const [s, side] of [[-1, 'left'], [1, 'right']] as const) {
    const j = (n: string) => J[`${side}${n}` as keyof typeof J];
    set(j('Shoulder'), 0.05 * s, 1.4, 0); set(j('UpperArm'), 0.18 * s, 1.4, 0); set(j('LowerArm'), 0.2 * s, 1.12, 0); set(j('Hand'), 0.2 * s, 0.88, 0);
    set(j('UpperLeg'), 0.1 * s, 0.9, 0); set(j('LowerLeg'), 0.1 * s, 0.49, -0.04); set(j('Foot'), 0.1 * s, 0.08, 0); set(j('Toes'), 0.1 * s, 0.02, -0.13);
  }
  return p;
}

function boneLengths(p: Float32Array): Float64Array {
  const l = new Float64Array(JOINT_COUNT);
  for (let j = 1; j < JOINT_COUNT; j++) {
    const q = PARENTS[j];
    l[j] = Math.hypot(p[3 * j] - p[3 * q], p[3 * j + 1] - p[3 * q + 1], p[3 * j + 2] - p[3 * q + 2]);
  }
  return l;
}

/** src moved by (dx, dy, dz), each foot then lifted onto the floor as the engine's floorContact leaves it. */
function translate(src: Float32Array, dx: number, dy: number, dz: number, out: Float32Array): void {
  for (let j = 0; j < JOINT_COUNT; j++) { out[3 * j] = src[3 * j] + dx; out[3 * j + 1] = src[3 * j + 1] + dy; out[3 * j + 2] = src[3 * j + 2] + dz; }
  for (const [a, t] of [[J.leftFoot, J.leftToes], [J.rightFoot, J.rightToes]]) {
    const low = Math.min(out[3 * a + 1], out[3 * t + 1]);
    if (low < 0) { out[3 * a + 1] -= low; out[3 * t + 1] -= low; }
  }
}

const REST = standing(), LENGTHS = boneLengths(REST);
const DT = 1 / 90;
const A = (foot: number) => 3 * (foot === 0 ? J.leftFoot : J.rightFoot);
const dist3 = (p: ArrayLike<number>, i: number, q: ArrayLike<number>, k: number) => Math.hypot(p[i] - q[k], p[i + 1] - q[k + 1], p[i + 2] - q[k + 2]);

interface Frame { pose: Float32Array; target: Float32Array; locked: number[]; blending: number[] }

/**
 * Runs the lock over `frames` frames of the standing body moved by `move(t)` (the pose hung from a swaying
 * head), with both feet's contact weight given by `contact(frame)`. Returns every frame's output and input.
 */
function run(frames: number, move: (t: number, out: number[]) => void, contact: (f: number) => number, params: Partial<FootLockParams> = {},
  yaw: (t: number) => number = () => 0): Frame[] {
  const fl = new FootLock();
  const p = { ...DEFAULT_FOOT_LOCK, ...params };
  const res: Frame[] = [];
  const m = [0, 0, 0];
  for (let f = 0; f < frames; f++) {
    const t = f * DT;
    move(t, m);
    const target = new Float32Array(POSE_FLOATS);
    translate(REST, m[0], m[1], m[2], target);
    const pose = target.slice();
    fl.io[FL_DT] = DT; fl.io[FL_HEAD_SPEED] = 0.1; fl.io[FL_YAW] = yaw(t); fl.io[FL_STEP_WEIGHT] = 1; fl.io[FL_MIX] = 1;
    fl.io[FL_WEIGHT_L] = contact(f); fl.io[FL_WEIGHT_R] = contact(f);
    fl.apply(pose, LENGTHS, p);
    res.push({ pose, target, locked: [fl.locked[0], fl.locked[1]], blending: [fl.blending[0], fl.blending[1]] });
  }
  return res;
}

/** A sway of the head: 4 cm side to side at 0.5 Hz and a slow 2 cm/s drift forward. */
const sway = (t: number, m: number[]) => { m[0] = 0.04 * Math.sin(Math.PI * t); m[1] = 0; m[2] = -0.02 * t; };

describe('foot lock on synthetic stances', () => {
  const blendFrames = Math.ceil(DEFAULT_FOOT_LOCK.footBlendSeconds / DT);

  it('a planted foot holds its world position within 1 mm while the pose sways under it', () => {
    // Contact from frame 10 to 200; no creep towards the pose (footLockPull 0) so the hold is exact.
    const fr = run(260, sway, (f) => (f >= 10 && f < 200 ? 1 : 0), { footLockPull: 0, footReleaseDistance: 0.2 });
    expect(fr[10].locked).toEqual([1, 1]);
    const settled = 10 + blendFrames + 1;
    for (let foot = 0; foot < 2; foot++) {
      const a = A(foot), ref = fr[settled].pose;
      let worst = 0, poseMoved = 0;
      for (let f = settled; f < 200; f++) {
        worst = Math.max(worst, Math.hypot(fr[f].pose[a] - ref[a], fr[f].pose[a + 2] - ref[a + 2]));
        poseMoved = Math.max(poseMoved, Math.hypot(fr[f].target[a] - fr[settled].target[a], fr[f].target[a + 2] - fr[settled].target[a + 2]));
      }
      expect(worst).toBeLessThan(0.001);
      expect(poseMoved).toBeGreaterThan(0.05); // the pose's own foot slid by more than 5 cm meanwhile
      // The leg still has its bones: the IK moved the knee, not the lengths.
      const f = fr[150].pose, knee = 3 * (foot === 0 ? J.leftLowerLeg : J.rightLowerLeg), hip = 3 * (foot === 0 ? J.leftUpperLeg : J.rightUpperLeg);
      expect(dist3(f, knee, f, hip)).toBeCloseTo(LENGTHS[foot === 0 ? J.leftLowerLeg : J.rightLowerLeg], 5);
      expect(dist3(f, a, f, knee)).toBeCloseTo(LENGTHS[foot === 0 ? J.leftFoot : J.rightFoot], 5);
      // The knee bends the pose's way (forward, −Z) rather than backwards.
      expect(f[knee + 2] - (f[hip + 2] + f[a + 2]) / 2).toBeLessThan(0);
    }
  });

  /** The largest second difference of the left ankle over frames [a, b) (m per frame²): a pop. */
  const jerk = (fr: Frame[], a: number, b: number) => {
    let m = 0;
    for (let f = Math.max(a, 2); f < b; f++) m = Math.max(m, Math.hypot(
      fr[f].pose[A(0)] - 2 * fr[f - 1].pose[A(0)] + fr[f - 2].pose[A(0)],
      fr[f].pose[A(0) + 1] - 2 * fr[f - 1].pose[A(0) + 1] + fr[f - 2].pose[A(0) + 1],
      fr[f].pose[A(0) + 2] - 2 * fr[f - 1].pose[A(0) + 2] + fr[f - 2].pose[A(0) + 2]));
    return m;
  };

  it('a foot the pose stops dead locks a frame later, not on the stop, whose jerk is the pose\'s own', () => {
    // The pose's feet move at 1.8 m/s until frame 30 and stand from there on; contact all along.
    const stop = 30;
    const fr = run(120, (t, m) => { m[0] = 0; m[1] = 0; m[2] = -1.8 * Math.min(t, stop * DT); }, () => 1);
    // Frame 31 is the first slow one (the pose's own stop: 2 cm per frame² there); the lock waits for frame 32.
    expect(fr[stop + 1].locked[0]).toBe(0);
    expect(fr[stop + 2].locked[0]).toBe(1);
    expect(jerk(fr, stop + 2, 120)).toBeLessThan(0.002);
  });

  it('a lock the pose walks away from is released early enough to keep the foot\'s velocity continuous', () => {
    // Standing (locked) for 60 frames, then the pose walks off sideways at 1 m/s; contact all along.
    const fr = run(200, (t, m) => { m[0] = Math.max(0, t - 60 * DT); m[1] = 0; m[2] = 0; }, () => 1, { footReleaseDistance: 0.2 });
    expect(fr[59].locked[0]).toBe(1);
    const rel = fr.findIndex((x, f) => f > 60 && x.locked[0] === 0);
    expect(rel).toBeGreaterThan(60);
    // Released with room for the blend to carry the 1 m/s difference, on the first frame past it (the pose moves
    // 1.1 cm a frame): well before the pose is R away…
    const d = Math.abs(fr[rel].target[A(0)] - fr[rel - 1].pose[A(0)]);
    expect(d).toBeLessThan(0.2 - (4 / 27) * DEFAULT_FOOT_LOCK.footBlendSeconds * 1 + DT + 1e-6);
    // …so the foot sets off smoothly (0.5 cm per frame², the blend's own; a release at R itself, with no room for the velocity, 1.3 cm)
    expect(jerk(fr, rel - 2, 200)).toBeLessThan(0.007);
    for (const x of fr) expect(Math.abs(x.pose[A(0)] - x.target[A(0)])).toBeLessThanOrEqual(0.2 + 1e-6);
  });

  it('without the lock the same foot slides with the pose (the test above can fail)', () => {
    const fr = run(200, sway, (f) => (f >= 10 ? 1 : 0), { footLock: false });
    const a = A(0);
    let moved = 0;
    for (let f = 40; f < 200; f++) moved = Math.max(moved, Math.hypot(fr[f].pose[a] - fr[40].pose[a], fr[f].pose[a + 2] - fr[40].pose[a + 2]));
    expect(moved).toBeGreaterThan(0.05);
  });

  it('a release blends back onto the pose within the set blend time, with no jump', () => {
    for (const footBlendSeconds of [0.1, 0.2, 0.4]) {
      const n = Math.ceil(footBlendSeconds / DT);
      const fr = run(200 + n + 40, sway, (f) => (f >= 10 && f < 200 ? 1 : 0), { footLockPull: 0, footReleaseDistance: 0.2, footBlendSeconds });
      expect(fr[199].locked[0]).toBe(1);
      expect(fr[200].locked[0]).toBe(0);
      const a = A(0);
      expect(dist3(fr[200].pose, a, fr[200].target, a)).toBeGreaterThan(0.01); // it was held away from the pose
      for (let f = 200 + n; f < fr.length; f++) expect(dist3(fr[f].pose, a, fr[f].target, a), `T ${footBlendSeconds} frame ${f - 200}`).toBeLessThan(1e-5);
      let jump = 0, poseStep = 0;
      for (let f = 1; f < fr.length; f++) {
        jump = Math.max(jump, dist3(fr[f].pose, a, fr[f - 1].pose, a));
        poseStep = Math.max(poseStep, dist3(fr[f].target, a, fr[f - 1].target, a));
      }
      // The biggest per-frame step anywhere is the gap spread over the blend (the Hermite curve's peak speed is
      // 1.5 × gap / time) plus the pose's own, never the gap itself.
      const gap = dist3(fr[199].pose, a, fr[199].target, a);
      expect(jump).toBeLessThan((1.5 * gap) / n + poseStep + 1e-4);
      expect(jump).toBeLessThan(gap / 2);
    }
  });

  it('no ankle or toe goes below the floor, locked or not, when the pose sinks to it and rises again', () => {
    const sink = (t: number, m: number[]) => { sway(t, m); m[1] = -0.12 * Math.abs(Math.sin(2 * t)); };
    for (const footLock of [true, false]) {
      const fr = run(400, sink, (f) => ((f >> 6) % 2 === 0 ? 1 : 0), { footLock });
      let low = Infinity;
      for (const { pose } of fr) for (const j of [J.leftFoot, J.leftToes, J.rightFoot, J.rightToes]) low = Math.min(low, pose[3 * j + 1]);
      expect(low).toBeGreaterThanOrEqual(-1e-6);
    }
  });

  /**
   * The standing body, both feet in contact, standing still for 0.2 s (so both lock) and then moving sideways at
   * 0.5 m/s up to `upTo` metres, away from the locked feet; `each` sees every frame's output.
   */
  const moveAway = (upTo: number, frames: number, p: FootLockParams, each: (fl: FootLock, pose: Float32Array) => void): FootLock => {
    const fl = new FootLock();
    for (let f = 0; f < frames; f++) {
      const pose = new Float32Array(POSE_FLOATS);
      translate(REST, Math.min(upTo, Math.max(0, f * DT - 0.2) * 0.5), 0, 0, pose);
      fl.io.set([DT, 0, 0, 1, 1, 1, 1]);
      fl.apply(pose, LENGTHS, p);
      each(fl, pose);
    }
    return fl;
  };

  it('the hips drop, at most footMaxHipDrop, when the body moves away from a locked foot further than the leg reaches', () => {
    // 25 cm sideways in half a second: a straight leg reaches 7 cm sideways at the pose's hip height, 25 cm would
    // need the hips 3.6 cm lower.
    const p = { ...DEFAULT_FOOT_LOCK, footReleaseDistance: 0.3, footLockPull: 0, footReleaseReach: Infinity };
    let maxDrop = 0;
    moveAway(0.25, 120, p, (fl) => { maxDrop = Math.max(maxDrop, fl.hipDrop); });
    expect(maxDrop).toBeGreaterThan(0.02);
    expect(maxDrop).toBeLessThanOrEqual(p.footMaxHipDrop + 1e-12);
    // Without the bound the same motion would have needed more.
    expect(0.824 - Math.sqrt(0.823 ** 2 - 0.25 ** 2)).toBeGreaterThan(p.footMaxHipDrop);
  });

  it('a lock the leg cannot reach (even with the hips dropped) is released, not dragged along by the hip', () => {
    // The body moves 40 cm sideways in 0.8 s, away from the locked feet: beyond the reach of the legs.
    for (const footReleaseReach of [1, Infinity]) {
      const p = { ...DEFAULT_FOOT_LOCK, footReleaseDistance: 0.5, footLockPull: 0, footReleaseReach };
      let dragged = 0, held: number[] | null = null;
      const a = A(0);
      const fl = moveAway(0.4, 150, p, (fl, pose) => {
        if (fl.locked[0] === 1 && fl.blending[0] === 0) {
          held ??= [pose[a], pose[a + 2]];
          // The lock holds x and z; the height is the pose's own (REST's ankle height: the body moves sideways only).
          dragged = Math.max(dragged, Math.hypot(pose[a] - held[0], pose[a + 1] - REST[a + 1], pose[a + 2] - held[1]));
        } else if (fl.locked[0] === 0) held = null;
      });
      if (footReleaseReach === 1) {
        // Released for reach, and while it held, the ankle stayed on its point.
        expect(fl.releasedBy[4]).toBeGreaterThan(0);
        expect(dragged).toBeLessThan(0.001);
      } else {
        // Without the reach release the ankle is left short of its point: the hip drags it along and up.
        expect(fl.releasedBy[4]).toBe(0);
        expect(dragged).toBeGreaterThan(0.05);
      }
    }
  });

  it('a fast turn of the head releases both feet; the contact hysteresis ignores a weight that wobbles between the thresholds', () => {
    const spin = (t: number) => (t > 1 ? (t - 1) * 8 : 0); // 8 rad/s from t = 1 s
    const fr = run(120, sway, () => 1, {}, spin);
    expect(fr[80].locked).toEqual([1, 1]);
    expect(fr[95].locked).toEqual([0, 0]);
    const wobble = run(200, sway, (f) => (f < 10 ? 0 : 0.5 + 0.09 * Math.sin(f)), {}); // never crosses 0.6 from below
    expect(wobble.every((x) => x.locked[0] === 0)).toBe(true);
    const held = run(200, sway, (f) => (f < 10 ? 0 : f < 20 ? 1 : 0.5 + 0.09 * Math.sin(f)), {}); // locked, then never below 0.4
    expect(held.slice(20).every((x) => x.locked[0] === 1)).toBe(true);
  });
});

describe('foot lock property test', () => {
  it('100,000 random frames with teleports, turns and random contacts: no NaN, no ankle further than the release distance from the pose\'s', () => {
    const rand = rng(7);
    for (const footLeash of [true, false]) {
      const fl = new FootLock();
      const p = { ...DEFAULT_FOOT_LOCK, footLeash };
      const pose = new Float32Array(POSE_FLOATS), target = new Float32Array(POSE_FLOATS);
      let x = 0, z = 0, y = 0, yaw = 0, contact = 0, worst = 0, locks = 0, low = Infinity, moving = true;
      for (let f = 0; f < 50_000; f++) {
        const dt = rand() < 0.01 ? rand() * 0.5 : 1 / (60 + rand() * 60);
        const r = rand();
        if (r < 0.002) { x += (rand() - 0.5) * 20; z += (rand() - 0.5) * 20; } // a teleport (no reset)
        else {
          // Spells of standing (a sway of millimetres, where feet lock) between spells of fast random motion.
          if (rand() < 0.02) moving = !moving;
          const m = moving ? 0.05 : 0.004;
          x += (rand() - 0.5) * m; z += (rand() - 0.5) * m;
        }
        y = Math.max(-0.1, Math.min(0.1, y + (rand() - 0.5) * 0.02));
        yaw += rand() < 0.01 ? (rand() - 0.5) * 6 : (rand() - 0.5) * 0.05; // now and then a fast turn
        if (rand() < 0.03) contact = rand();
        translate(REST, x, y, z, target);
        // The pose's legs wobble too: the knee and ankle move within their bones' reach.
        for (const j of [J.leftLowerLeg, J.rightLowerLeg]) target[3 * j + 2] += (rand() - 0.5) * 0.04;
        pose.set(target);
        fl.io[FL_DT] = dt; fl.io[FL_HEAD_SPEED] = rand() < 0.01 ? 10 : rand(); fl.io[FL_YAW] = rand() < 0.001 ? NaN : yaw;
        fl.io[FL_STEP_WEIGHT] = rand(); fl.io[FL_MIX] = rand() < 0.05 ? 0.5 : 1;
        fl.io[FL_WEIGHT_L] = contact; fl.io[FL_WEIGHT_R] = 1 - contact;
        fl.apply(pose, LENGTHS, p);
        for (let i = 0; i < POSE_FLOATS; i++) if (!Number.isFinite(pose[i])) throw new Error(`NaN at frame ${f}`);
        for (let foot = 0; foot < 2; foot++) {
          const a = A(foot);
          // Horizontally (the lock holds x, z; the height is the pose's, lifted where it would be below the floor).
          worst = Math.max(worst, Math.hypot(pose[a] - fl.target[3 * foot], pose[a + 2] - fl.target[3 * foot + 2]));
          low = Math.min(low, pose[a + 1], pose[a + 4]);
        }
        locks = fl.locks;
      }
      expect(locks).toBeGreaterThan(100);
      expect(worst).toBeLessThanOrEqual(p.footReleaseDistance + 1e-5);
      expect(low).toBeGreaterThanOrEqual(-1e-6);
    }
  });
});
