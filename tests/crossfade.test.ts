// The inertial crossfade (src/engine/crossfade.ts): continuous at the switch, never more than 5 cm a frame
// beyond the target's own motion, exactly the target once done, and continuous through a second switch.
import { describe, expect, it } from 'vitest';
import { Crossfade, CROSSFADE_MAX_STEP } from '../src/engine/crossfade.ts';
import { JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';

/** The time as the crossfade reads it: clock[0]. */
const clock = new Float64Array(1);
const clockAt = (t: number) => { clock[0] = t; return clock; };

/** A moving pose stream: every joint on its own circle, offset by `shift` metres in x. */
function stream(t: number, shift: number, out: Float32Array): Float32Array {
  for (let j = 0; j < JOINT_COUNT; j++) {
    out[3 * j] = shift + 0.3 * Math.cos(3 * t + j);
    out[3 * j + 1] = 0.05 * j + 0.2 * Math.sin(5 * t + 2 * j);
    out[3 * j + 2] = -0.1 * j * shift;
  }
  return out;
}

/** Per frame, the largest |Δout_j| − |Δtarget_j| over the joints: the motion the fade adds. */
function excess(prevOut: Float32Array, out: Float32Array, prevT: Float32Array, target: Float32Array): number {
  let worst = -Infinity;
  for (let j = 0; j < JOINT_COUNT; j++) {
    const o = Math.hypot(out[3 * j] - prevOut[3 * j], out[3 * j + 1] - prevOut[3 * j + 1], out[3 * j + 2] - prevOut[3 * j + 2]);
    const g = Math.hypot(target[3 * j] - prevT[3 * j], target[3 * j + 1] - prevT[3 * j + 1], target[3 * j + 2] - prevT[3 * j + 2]);
    worst = Math.max(worst, o - g);
  }
  return worst;
}

/** Runs source A, switches to B at frame `at` (and to C at `again` if given); returns the worst excess. */
function run(fade: Crossfade, rate: number, shifts: number[], at: number, again = -1, frames = 240) {
  const out = new Float32Array(POSE_FLOATS), prevOut = new Float32Array(POSE_FLOATS);
  const target = new Float32Array(POSE_FLOATS), prevT = new Float32Array(POSE_FLOATS);
  let worst = 0, doneAt = -1, src = 0;
  for (let k = 0; k < frames; k++) {
    const t = k / rate;
    if (k === at || k === again) { fade.begin(); src++; }
    stream(t, shifts[src], target);
    // The same source's motion last frame: what "the target's own motion" means across the switch.
    stream((k - 1) / rate, shifts[src], prevT);
    fade.apply(target, clockAt(t), 0, out);
    if (k > 0) worst = Math.max(worst, excess(prevOut, out, prevT, target));
    if (k >= at && doneAt < 0 && !fade.active) doneAt = k;
    prevOut.set(out);
  }
  return { worst, doneAt, out, target };
}

describe('crossfade', () => {
  it('never moves a joint more than 5 cm a frame beyond the target motion, and ends exactly on the target', () => {
    for (const rate of [72, 90, 120]) {
      for (const gap of [0.1, 0.5, 2, 4]) {
        const fade = new Crossfade(0.5);
        const r = run(fade, rate, [0, gap], 60, -1, 600);
        expect(r.worst).toBeLessThanOrEqual(CROSSFADE_MAX_STEP + 1e-6);
        expect(r.doneAt).toBeGreaterThan(60);
        expect(Array.from(r.out)).toEqual(Array.from(r.target));
        // A small gap fades in the configured time; a large one takes as long as the 5 cm cap needs.
        const seconds = (r.doneAt - 60) / rate;
        if (gap <= 0.5) expect(seconds).toBeCloseTo(0.5, 1);
        else expect(seconds).toBeGreaterThan(0.5);
      }
    }
  });

  it('without the cap a short fade across a wide gap does jump (the cap is what holds the bound)', () => {
    const r = run(new Crossfade(0.05, Infinity), 90, [0, 2], 60);
    expect(r.worst).toBeGreaterThan(0.2);
    const capped = run(new Crossfade(0.05), 90, [0, 2], 60);
    expect(capped.worst).toBeLessThanOrEqual(CROSSFADE_MAX_STEP + 1e-6);
  });

  it('a second switch in the middle of a fade starts from the pose on screen', () => {
    const r = run(new Crossfade(0.5), 90, [0, 1.5, -1], 60, 80);
    expect(r.worst).toBeLessThanOrEqual(CROSSFADE_MAX_STEP + 1e-6);
  });

  it('fade time 0 switches at once, and nothing fades before a first pose was shown', () => {
    const now = new Crossfade(0);
    const a = stream(0, 0, new Float32Array(POSE_FLOATS)), b = stream(0, 1, new Float32Array(POSE_FLOATS)), out = new Float32Array(POSE_FLOATS);
    now.apply(a, clockAt(0), 0, out); now.begin(); now.apply(b, clockAt(1 / 90), 0, out);
    expect(Array.from(out)).toEqual(Array.from(b));
    const fresh = new Crossfade(0.5);
    fresh.begin(); fresh.apply(b, clockAt(0), 0, out);
    expect(Array.from(out)).toEqual(Array.from(b));
    expect(fresh.active).toBe(false);
  });
});
