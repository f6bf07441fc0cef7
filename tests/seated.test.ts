// Seated running (src/engine/seated.ts): a seated user's frames lifted to their standing height put the
// avatar's head there and its feet on the floor; the bounded-area travel is a rigid turn of the whole frame
// about the circle's centre, so the features the matcher sees are exactly the user's.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { SeatedMapping, LIFT_RATE } from '../src/engine/seated.ts';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine } from '../src/engine/session.ts';
import { clipInputFrame } from '../src/engine/replay.ts';
import { J, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { PROPORTIONS } from '../src/engine/ik/proportions.ts';
import { LiveFeaturiser } from '../src/engine/features.ts';
import { IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_RIGHT_POS, IN_TIME, INPUT_FLOATS, createInputFrame } from '../src/engine/types.ts';

const dbFile = join(__dirname, '..', 'public', 'motiondb', 'running.cmdb');
const H = 1.75, STAND_Y = PROPORTIONS.head[1] * H, SEAT_Y = 1.15;

function seatedFrame(t: number, out: Float64Array): void {
  out.set(createInputFrame());
  out[IN_TIME] = t;
  out[IN_HEAD_POS + 1] = SEAT_Y;
  const s = 0.25 * Math.sin(2 * Math.PI * 1.4 * t);
  out[IN_LEFT_POS] = -0.2; out[IN_LEFT_POS + 1] = SEAT_Y - 0.45; out[IN_LEFT_POS + 2] = -s;
  out[IN_RIGHT_POS] = 0.2; out[IN_RIGHT_POS + 1] = SEAT_Y - 0.45; out[IN_RIGHT_POS + 2] = s;
  out[22] = 1; out[23] = 1;
}

describe('seated mapping', () => {
  it('lifts head and hands to the standing head height, ramping at LIFT_RATE, and back down when switched off', () => {
    const m = new SeatedMapping({ enabled: true, seatedHeadY: SEAT_Y, height: H, travel: 'spot' });
    const f = new Float64Array(INPUT_FLOATS), out = new Float64Array(INPUT_FLOATS);
    let lastY = NaN;
    for (let k = 0; k < 180; k++) {
      seatedFrame(k / 90, f);
      m.apply(f, out);
      if (k > 0) expect(Math.abs(out[IN_HEAD_POS + 1] - lastY)).toBeLessThanOrEqual(LIFT_RATE / 90 + 1e-9);
      lastY = out[IN_HEAD_POS + 1];
      expect(out[IN_LEFT_POS + 1] - out[IN_HEAD_POS + 1]).toBeCloseTo(f[IN_LEFT_POS + 1] - f[IN_HEAD_POS + 1], 12);
      expect(out[IN_HEAD_POS]).toBe(f[IN_HEAD_POS]);
    }
    expect(out[IN_HEAD_POS + 1]).toBeCloseTo(STAND_Y, 9);
    m.set({ enabled: false });
    for (let k = 180; k < 360; k++) { seatedFrame(k / 90, f); m.apply(f, out); }
    expect(out[IN_HEAD_POS + 1]).toBeCloseTo(SEAT_Y, 9);
  });

  it('runs a circle of the area\'s diameter at the given speed, turning the whole frame so the features do not change', () => {
    const m = new SeatedMapping({ enabled: true, seatedHeadY: SEAT_Y, height: H, travel: 'area', areaSize: 3 });
    m.setSpeed(2);
    const f = new Float64Array(INPUT_FLOATS), out = new Float64Array(INPUT_FLOATS);
    const raw = new LiveFeaturiser({ featureFrame: 'headYaw' }), moved = new LiveFeaturiser({ featureFrame: 'headYaw' });
    let far = 0, maxFeatDiff = 0, maxTurnDiff = 0;
    for (let k = 0; k < 900; k++) {
      seatedFrame(k / 90, f);
      m.apply(f, out);
      far = Math.max(far, Math.hypot(out[IN_HEAD_POS], out[IN_HEAD_POS + 2]));
      const a = raw.update(f), b = moved.update(out);
      // The newest sample is the user's exactly; older ones differ by the path's turn over the window.
      if (k > 10) for (let i = 24; i < 27; i++) maxFeatDiff = Math.max(maxFeatDiff, Math.abs(a.left.raw[i] - b.left.raw[i]), Math.abs(a.right.raw[i] - b.right.raw[i]));
      if (k > 10) for (let i = 0; i < 27; i++) maxTurnDiff = Math.max(maxTurnDiff, Math.abs(a.left.raw[i] - b.left.raw[i]), Math.abs(a.right.raw[i] - b.right.raw[i]));
    }
    // 10 s at 2 m/s on a circle of circumference 3π ≈ 9.42 m: 20 m of arc.
    expect(m.travelled).toBeCloseTo((20 - 2 * 3 * Math.PI) , 1);
    expect(far).toBeLessThanOrEqual(3 + 1e-9); // never beyond the circle's diameter from the seat
    expect(far).toBeGreaterThan(2.9);
    expect(maxFeatDiff).toBeLessThan(2e-5);
    // ω = 2 m/s / 1.5 m over the 89 ms window, on hands ≤ 0.55 m from the head.
    expect(maxTurnDiff).toBeLessThan((2 / 1.5) * (8 / 90) * 0.55);
    // The first step goes straight ahead (−z), the way the user faces.
    const m2 = new SeatedMapping({ enabled: true, seatedHeadY: SEAT_Y, height: H, travel: 'area' });
    m2.setSpeed(3);
    seatedFrame(0, f); m2.apply(f, out);
    seatedFrame(0.05, f); m2.apply(f, out);
    expect(out[IN_HEAD_POS + 2]).toBeLessThan(-0.14);
    expect(Math.abs(out[IN_HEAD_POS])).toBeLessThan(0.01);
    expect(Math.abs(out[IN_HEAD_QUAT + 1])).toBeGreaterThan(0);
  });

  it.skipIf(!existsSync(dbFile))('a seated user swinging the arms of a run gets an avatar at standing height with its feet on the floor', () => {
    const db = readMotionDatabase(readFileSync(dbFile));
    const clip = 0, c = db.meta.clips[clip];
    const subjectH = db.meta.subjects[c.subject].height;
    // The user sits: head and hands 0.45 m lower than in the capture (drop); the standing reference replays the clip as captured.
    const run = (seated: boolean, drop = 0.45) => {
      const engine = createEngine(db);
      engine.setBody({ height: subjectH, armSpan: 0 });
      engine.excludeClip(clip);
      const m = new SeatedMapping({ enabled: seated, seatedHeadY: 0, height: subjectH, travel: 'area' });
      const input = new Float64Array(INPUT_FLOATS), x = new Float64Array(INPUT_FLOATS), pose = new Float32Array(POSE_FLOATS);
      const headYs: number[] = [], lowest: number[] = [];
      let x0 = 0, z0 = 0;
      for (let t = 0; t < c.frames; t++) {
        clipInputFrame(db, clip, t, input);
        for (const at of [IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS]) input[at + 1] -= drop;
        // The seat does not travel: the user's head stays where it is, the mapping moves the avatar.
        const hx = input[IN_HEAD_POS], hz = input[IN_HEAD_POS + 2];
        if (t === 0) { x0 = hx; z0 = hz; }
        for (const at of [IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS]) { input[at] -= hx - x0; input[at + 2] -= hz - z0; }
        if (t === 0 && seated) m.set({ seatedHeadY: input[IN_HEAD_POS + 1] });
        m.apply(input, x);
        engine.solve(x, pose);
        m.setSpeed(engine.accentuator.matchSpeed);
        if (t < 60) continue; // the lift ramps up over the first half second
        headYs.push(pose[3 * J.head + 1]);
        lowest.push(Math.min(pose[3 * J.leftFoot + 1], pose[3 * J.leftToes + 1], pose[3 * J.rightFoot + 1], pose[3 * J.rightToes + 1]));
      }
      return { headYs, lowest, speed: engine.accentuator.matchSpeed };
    };
    const seated = run(true), plain = run(false), standing = run(false, 0);
    const standHead = PROPORTIONS.head[1] * subjectH;
    for (const y of seated.headYs) expect(Math.abs(y - standHead)).toBeLessThan(0.1);
    for (const y of seated.lowest) expect(y).toBeGreaterThan(-1e-3); // never below the floor
    // A foot is on (within 5 cm of) the floor as often as when the same clip is replayed standing: the legs
    // stand and run, not dangle (a run has flight phases, so the reference is the standing replay, not 100 %).
    const grounded = (r: { lowest: number[] }) => r.lowest.filter((y) => y < 0.05).length / r.lowest.length;
    expect(grounded(standing)).toBeGreaterThan(0.5);
    expect(grounded(seated)).toBeGreaterThan(grounded(standing) - 0.05);
    expect(seated.speed).toBeGreaterThan(1); // the matched running clips travel
    // Without the mapping the avatar's head stays at the seated height.
    for (const y of plain.headYs) expect(y).toBeLessThan(standHead - 0.3);
  });
});
