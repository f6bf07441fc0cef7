// Live featurisation: the feature operator itself, normalisation/PCA, the head-yaw convention, and the
// LiveFeaturiser's resampling and robustness (rates, gaps, bad samples, untracked hands, allocation).
import { describe, expect, it } from 'vitest';
import {
  computeFeature, LiveFeaturiser, normaliseFeature, projectPca, rotateByInverseYaw, yawOfQuat,
  type HandNormalisation,
} from '../src/engine/features.ts';
import {
  createInputFrame, IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME,
} from '../src/engine/types.ts';
import { rng } from './helpers/rng.ts';

const FS = 90;
type V3 = [number, number, number];

/** numpy.gradient written out independently of the implementation, on one scalar series. */
function npGradient(y: number[], fs: number): number[] {
  const n = y.length;
  return y.map((_, i) => (i === 0 ? (y[1] - y[0]) * fs : i === n - 1 ? (y[n - 1] - y[n - 2]) * fs : ((y[i + 1] - y[i - 1]) * fs) / 2));
}

function referenceFeature(p: V3[], fs: number): number[] {
  const out = new Array<number>(81);
  for (let c = 0; c < 3; c++) {
    const pos = p.map((q) => q[c]);
    const vel = npGradient(pos, fs);
    const acc = npGradient(vel, fs);
    for (let i = 0; i < 9; i++) {
      out[3 * i + c] = pos[i];
      out[27 + 3 * i + c] = vel[i];
      out[54 + 3 * i + c] = acc[i];
    }
  }
  return out;
}

/** A deterministic PRNG so failures reproduce. */

function expectClose(actual: ArrayLike<number>, expected: ArrayLike<number>, tol: number, what = ''): void {
  expect(actual.length, `${what} length`).toBe(expected.length);
  let worst = 0, at = -1;
  for (let i = 0; i < expected.length; i++) {
    const d = Math.abs(actual[i] - expected[i]);
    if (!(d <= worst)) { worst = d; at = i; }
  }
  expect(worst, `${what}: max |diff| ${worst} at ${at} (got ${actual[at]}, want ${expected[at]})`).toBeLessThanOrEqual(tol);
}

describe('computeFeature (numpy.gradient operator)', () => {
  it('lays out positions, velocities, accelerations and matches an independent numpy.gradient', () => {
    const r = rng(1);
    const p: V3[] = Array.from({ length: 9 }, () => [r() - 0.5, r() - 0.5, r() - 0.5]);
    const out = new Float64Array(81);
    computeFeature(Float64Array.from(p.flat()), FS, out);
    expectClose(out, referenceFeature(p, FS), 1e-9, 'feature');
    expectClose(out.subarray(0, 27), p.flat(), 0, 'positions');
  });

  it('constant velocity gives that velocity everywhere and zero acceleration', () => {
    const v: V3 = [0.7, -1.2, 0.05], p0: V3 = [0.1, -0.4, -0.3];
    const pos = new Float64Array(27);
    for (let i = 0; i < 9; i++) for (let c = 0; c < 3; c++) pos[3 * i + c] = p0[c] + (v[c] * i) / FS;
    const out = new Float64Array(81);
    computeFeature(pos, FS, out);
    for (let i = 0; i < 9; i++) for (let c = 0; c < 3; c++) {
      expect(out[27 + 3 * i + c]).toBeCloseTo(v[c], 9);
      expect(Math.abs(out[54 + 3 * i + c])).toBeLessThan(1e-9);
    }
  });

  it('p = t² gives v = 2t inside, a = 2 in the interior (one-sided at the ends, as numpy)', () => {
    const pos = new Float64Array(27);
    for (let i = 0; i < 9; i++) { const t = i / FS; pos[3 * i] = t * t; pos[3 * i + 1] = -t * t; }
    const out = new Float64Array(81);
    computeFeature(pos, FS, out);
    for (let i = 1; i < 8; i++) expect(out[27 + 3 * i]).toBeCloseTo((2 * i) / FS, 10);
    expect(out[27]).toBeCloseTo(1 / FS, 10); // (t1² − t0²)·fs
    expect(out[27 + 24]).toBeCloseTo(15 / FS, 10); // (t8² − t7²)·fs
    for (let i = 2; i <= 6; i++) {
      expect(out[54 + 3 * i]).toBeCloseTo(2, 8);
      expect(out[54 + 3 * i + 1]).toBeCloseTo(-2, 8);
      expect(out[54 + 3 * i + 2]).toBe(0);
    }
    expect(out[54 + 3]).toBeCloseTo(1.5, 8); // (v2 − v0)·fs/2 touches the one-sided v0
  });

  it('works into a Float32Array and rejects wrong sizes', () => {
    const pos = Float32Array.from({ length: 27 }, (_, i) => Math.sin(i));
    const out32 = new Float32Array(81), out64 = new Float64Array(81);
    computeFeature(pos, FS, out32);
    computeFeature(pos, FS, out64);
    for (let i = 0; i < 81; i++) expect(Math.abs(out32[i] - out64[i])).toBeLessThanOrEqual(1e-6 * Math.max(1, Math.abs(out64[i])));
    expect(() => computeFeature(new Float32Array(26), FS, out32)).toThrow(RangeError);
    expect(() => computeFeature(pos, FS, new Float32Array(80))).toThrow(RangeError);
  });
});

describe('normaliseFeature and projectPca', () => {
  it('normalise: (raw − offset) / scale; scale 0 or +∞ gives 0', () => {
    const raw = Float64Array.of(1, 2, 3, 4), off = Float64Array.of(0.5, 1, 3, 2), sc = Float64Array.of(2, 0.5, 0, Infinity);
    const out = new Float64Array(4);
    normaliseFeature(raw, off, sc, out);
    expect(Array.from(out)).toEqual([0.25, 2, 0, 0]);
  });

  it('project: (f − mean) · componentsᵀ', () => {
    const f = Float64Array.of(1, 2, 3), mean = Float64Array.of(1, 1, 1);
    const comp = Float64Array.of(1, 0, 0, 0, Math.SQRT1_2, Math.SQRT1_2); // 2 × 3
    const out = new Float64Array(2);
    projectPca(f, mean, comp, 2, out);
    expect(out[0]).toBeCloseTo(0, 12);
    expect(out[1]).toBeCloseTo(3 * Math.SQRT1_2, 12);
  });
});

describe('head yaw convention (ingest/rotations.py yaw_of_quat)', () => {
  const yawQuat = (th: number): [number, number, number, number] => [0, Math.sin(th / 2), 0, Math.cos(th / 2)];
  const mul = (a: number[], b: number[]): [number, number, number, number] => [
    a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
    a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
    a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
    a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
  ];

  it('0 faces −Z; +π/2 (a left turn about +Y) faces −X', () => {
    expect(yawOfQuat(0, 0, 0, 1)).toBe(0);
    expect(yawOfQuat(...yawQuat(Math.PI / 2))).toBeCloseTo(Math.PI / 2, 12);
    // The forward vector of that quaternion really is −X: rotate (0,0,−1) by it.
    const [x, y, z, w] = yawQuat(Math.PI / 2);
    const fx = -2 * (x * z + y * w), fz = -(1 - 2 * (x * x + y * y));
    expect(fx).toBeCloseTo(-1, 12);
    expect(fz).toBeCloseTo(0, 12);
  });

  it('recovers the yaw through pitch and roll, and from a non-unit quaternion', () => {
    for (const th of [-3, -1.2, -0.3, 0.4, 1.9, 3.1]) {
      const pitch = [Math.sin(0.35), 0, 0, Math.cos(0.35)], roll = [0, 0, Math.sin(-0.2), Math.cos(-0.2)];
      const q = mul(mul(yawQuat(th), pitch), roll);
      expect(yawOfQuat(...q)).toBeCloseTo(th, 10);
      expect(yawOfQuat(q[0] * 1.3, q[1] * 1.3, q[2] * 1.3, q[3] * 1.3)).toBeCloseTo(th, 10);
    }
    expect(yawOfQuat(Math.SQRT1_2, 0, 0, Math.SQRT1_2)).toBeNaN(); // looking straight up: no heading
  });

  it('rotateByInverseYaw maps the facing to −Z', () => {
    for (const th of [-2.5, 0.8, Math.PI / 2]) {
      const p = Float64Array.of(-Math.sin(th), 0.3, -Math.cos(th)); // the forward of yaw th, plus height
      rotateByInverseYaw(p, th);
      expectClose(p, [0, 0.3, -1], 1e-12, 'forward');
    }
  });
});

// ---- LiveFeaturiser ----

const headAt = (t: number): V3 => [0.1 * Math.sin(0.7 * t), 1.6 + 0.03 * Math.sin(1.3 * t), -0.2 * Math.cos(0.5 * t)];
const leftAt = (t: number): V3 => { const h = headAt(t); return [h[0] - 0.25 + 0.2 * Math.sin(2.5 * t), h[1] - 0.5 + 0.15 * Math.cos(2.1 * t), h[2] - 0.2 + 0.1 * Math.sin(1.7 * t)]; };
const rightAt = (t: number): V3 => { const h = headAt(t); return [h[0] + 0.25 + 0.2 * Math.cos(2.3 * t), h[1] - 0.4 + 0.2 * Math.sin(2.4 * t), h[2] - 0.3 + 0.1 * Math.cos(1.9 * t)]; };

function setFrame(f: Float64Array, t: number, head: V3, left: V3, right: V3, lt = 1, rt = 1, yaw = 0): Float64Array {
  f[IN_TIME] = t;
  f.set(head, IN_HEAD_POS);
  f.set([0, Math.sin(yaw / 2), 0, Math.cos(yaw / 2)], IN_HEAD_QUAT);
  f.set(left, IN_LEFT_POS);
  f.set(right, IN_RIGHT_POS);
  f[IN_LEFT_TRACKED] = lt;
  f[IN_RIGHT_TRACKED] = rt;
  return f;
}

const rel = (hand: V3, head: V3): V3 => [hand[0] - head[0], hand[1] - head[1], hand[2] - head[2]];

function analyticWindow(t: number, handAt: (t: number) => V3): number[] {
  const out: number[] = [];
  for (let i = 0; i < 9; i++) { const ti = t - (8 - i) / FS; out.push(...rel(handAt(ti), headAt(ti))); }
  return out;
}

describe('LiveFeaturiser resampling', () => {
  const schedules: [string, (r: () => number) => number][] = [
    ['72 Hz', () => 1 / 72], ['80 Hz', () => 1 / 80], ['90 Hz', () => 1 / 90], ['120 Hz', () => 1 / 120],
    ['irregular 5–20 ms', (r) => 0.005 + 0.015 * r()],
  ];
  for (const [name, step] of schedules) {
    it(`${name} input of an analytic trajectory matches its 90 Hz samples within 1e-4 m`, () => {
      const f = new LiveFeaturiser(), frame = createInputFrame(), r = rng(7);
      let t = 1000, worst = 0, checked = 0;
      while (t < 1003) {
        const out = f.update(setFrame(frame, t, headAt(t), leftAt(t), rightAt(t)));
        if (t > 1000.1) {
          expect(out.complete).toBe(true);
          expect(out.left.tracked && out.right.tracked).toBe(true);
          for (const [hw, handAt] of [[out.left, leftAt], [out.right, rightAt]] as const) {
            const want = analyticWindow(t, handAt);
            for (let d = 0; d < 27; d++) worst = Math.max(worst, Math.abs(hw.positions[d] - want[d]));
          }
          checked++;
        }
        t += step(r);
      }
      expect(checked).toBeGreaterThan(100);
      expect(worst).toBeLessThan(1e-4);
    });
  }

  it('a linear trajectory is reproduced exactly, derivatives included, and the time unit can be ms', () => {
    const f = new LiveFeaturiser({ timeScale: 0.001 }), frame = createInputFrame();
    const vel: V3 = [0.8, -0.3, 1.1];
    const lin = (t: number): V3 => [0.1 + vel[0] * t, -0.5 + vel[1] * t, -0.3 + vel[2] * t];
    let out = f.output;
    // A clock of 50 s in ms; the trajectory starts at 50 s so the hand stays within reach.
    for (let ms = 50_000; ms < 50_300; ms += 1000 / 72) out = f.update(setFrame(frame, ms, [0, 1.6, 0], lin(ms / 1000 - 50), [0.2, 1.1, -0.3]));
    const t = out.time - 50;
    expect(out.complete && out.left.tracked).toBe(true);
    const want: V3[] = Array.from({ length: 9 }, (_, i) => rel(lin(t - (8 - i) / FS), [0, 1.6, 0]));
    expectClose(out.left.raw, referenceFeature(want, FS), 2e-5, 'raw');
    for (let i = 0; i < 9; i++) for (let c = 0; c < 3; c++) {
      expect(out.left.raw[27 + 3 * i + c]).toBeCloseTo(vel[c], 4);
      expect(Math.abs(out.left.raw[54 + 3 * i + c])).toBeLessThan(0.05);
    }
    expect(Array.from(out.right.raw.subarray(27))).toEqual(new Array(54).fill(0));
  });

  it('the window ends at the newest frame exactly and is oldest first', () => {
    const f = new LiveFeaturiser(), frame = createInputFrame();
    let t = 5;
    for (let k = 0; k < 30; k++, t += 1 / 80) f.update(setFrame(frame, t, headAt(t), leftAt(t), rightAt(t)));
    const tl = t - 1 / 80;
    const last = rel(leftAt(tl), headAt(tl));
    expectClose(f.output.left.positions.subarray(24, 27), last, 1e-6, 'newest sample');
    expect(f.output.time).toBe(tl);
  });
});

describe('LiveFeaturiser robustness', () => {
  const head: V3 = [0, 1.6, 0];
  const feed = (f: LiveFeaturiser, frame: Float64Array, t0: number, n: number, dt: number, handAt: (t: number) => V3) => {
    for (let k = 0; k < n; k++) { const t = t0 + k * dt; f.update(setFrame(frame, t, head, handAt(t), handAt(t))); }
    return t0 + n * dt;
  };
  const moving = (t: number): V3 => [0.3 * t, 1.0, -0.3];

  it('a young history clamps to the oldest frame and reports incomplete', () => {
    const f = new LiveFeaturiser(), frame = createInputFrame();
    expect(f.output.ready).toBe(false);
    let out = f.update(setFrame(frame, 2, head, [0.2, 1, -0.3], [0.2, 1, -0.3]));
    expect(out.ready).toBe(true);
    expect(out.complete).toBe(false);
    for (let i = 0; i < 9; i++) expectClose(out.left.positions.subarray(3 * i, 3 * i + 3), [0.2, -0.6, -0.3], 1e-7, `sample ${i}`);
    expect(Array.from(out.left.raw.subarray(27))).toEqual(new Array(54).fill(0));
    // Three frames at 90 Hz: samples 0..5 are older than the oldest frame and equal it (no extrapolation).
    feed(f, frame, 2 + 1 / 90, 2, 1 / 90, (t) => [0.2 + (t - 2), 1, -0.3]);
    out = f.output;
    expect(out.complete).toBe(false);
    for (let i = 0; i <= 6; i++) expect(out.left.positions[3 * i]).toBeCloseTo(0.2, 6);
    expect(out.left.positions[21]).toBeCloseTo(0.2 + 1 / 90, 6);
    expect(out.left.positions[24]).toBeCloseTo(0.2 + 2 / 90, 6);
    // 89 ms later it is complete.
    feed(f, frame, 2 + 3 / 90, 6, 1 / 90, (t) => [0.2 + (t - 2), 1, -0.3]);
    expect(f.output.complete).toBe(true);
  });

  it('a 1 s gap restarts the history instead of interpolating across it', () => {
    const f = new LiveFeaturiser(), frame = createInputFrame();
    const t = feed(f, frame, 0, 45, 1 / 90, moving);
    const after = t + 1;
    const out = f.update(setFrame(frame, after, head, moving(after), moving(after)));
    expect(f.restarts).toBe(1);
    expect(out.complete).toBe(false);
    for (let i = 0; i < 9; i++) expect(out.left.positions[3 * i]).toBeCloseTo(0.3 * after, 5);
    feed(f, frame, after + 1 / 90, 8, 1 / 90, moving);
    expect(f.output.complete).toBe(true);
    expect(f.output.left.raw[27]).toBeCloseTo(0.3, 4);
  });

  it('non-finite or absurd frames are not pushed; the last good window stays', () => {
    const f = new LiveFeaturiser(), frame = createInputFrame();
    const t = feed(f, frame, 3, 20, 1 / 90, moving);
    const before = Array.from(f.output.left.raw);
    const bad: [string, (fr: Float64Array) => void][] = [
      ['NaN time', (fr) => { fr[IN_TIME] = NaN; }],
      ['infinite time', (fr) => { fr[IN_TIME] = Infinity; }],
      ['NaN head', (fr) => { fr[IN_HEAD_POS + 1] = NaN; }],
      ['absurd head', (fr) => { fr[IN_HEAD_POS] = 1e7; }],
    ];
    for (const [name, spoil] of bad) {
      setFrame(frame, t, head, moving(t), moving(t));
      spoil(frame);
      expect(f.push(frame), name).toBe(false);
      expect(Array.from(f.compute().left.raw), name).toEqual(before);
    }
    expect(f.rejectedFrames).toBe(4);
    // A good frame afterwards is accepted normally.
    expect(f.push(setFrame(frame, t, head, moving(t), moving(t)))).toBe(true);
  });

  it('a tracked hand with a NaN, absurd or out-of-reach position is treated as untracked and held', () => {
    const f = new LiveFeaturiser(), frame = createInputFrame();
    let t = feed(f, frame, 3, 20, 1 / 90, moving);
    const held = rel(moving(t - 1 / 90), head);
    const spoilt: V3[] = [[NaN, 1, 0], [1e9, 1, 0], [5, 1.6, 0]];
    for (const p of spoilt) {
      const out = f.update(setFrame(frame, t, head, p, moving(t)));
      expect(out.left.tracked).toBe(false);
      expect(out.right.tracked).toBe(true);
      expectClose(out.left.positions.subarray(24), held, 1e-6, `held after ${p}`);
      for (let d = 0; d < 81; d++) expect(Number.isFinite(out.left.raw[d])).toBe(true);
      t += 1 / 90;
    }
    expect(f.rejectedHandSamples).toBe(3);
  });

  it('time that repeats or steps back a little is dropped; a big step back restarts', () => {
    const f = new LiveFeaturiser(), frame = createInputFrame();
    const t = feed(f, frame, 3, 20, 1 / 90, moving) - 1 / 90;
    expect(f.push(setFrame(frame, t, head, [9, 9, 9], [9, 9, 9]))).toBe(false); // repeat
    expect(f.push(setFrame(frame, t - 0.004, head, [9, 9, 9], [9, 9, 9]))).toBe(false); // jitter back
    expect(f.staleFrames).toBe(2);
    expect(f.compute().left.positions[24]).toBeCloseTo(0.3 * t, 6);
    expect(f.push(setFrame(frame, t - 5, head, moving(t - 5), moving(t - 5)))).toBe(true); // new clock
    expect(f.restarts).toBe(1);
    expect(f.compute().complete).toBe(false);
    expect(f.output.left.positions[0]).toBeCloseTo(0.3 * (t - 5), 6);
  });

  it('an untracked hand holds its last tracked head-relative position while the head moves', () => {
    const f = new LiveFeaturiser(), frame = createInputFrame();
    let t = 20;
    for (let k = 0; k < 20; k++, t += 1 / 90) f.update(setFrame(frame, t, headAt(t), leftAt(t), rightAt(t)));
    const tLast = t - 1 / 90;
    const held = rel(leftAt(tLast), headAt(tLast));
    for (let k = 0; k < 30; k++, t += 1 / 90) {
      // The controller reports garbage while untracked; it must be ignored.
      const out = f.update(setFrame(frame, t, headAt(t), [0, 0, 0], rightAt(t), 0, 1));
      expect(out.left.tracked).toBe(false);
      expect(out.right.tracked).toBe(true);
    }
    for (let i = 0; i < 9; i++) expectClose(f.output.left.positions.subarray(3 * i, 3 * i + 3), held, 1e-6, `held sample ${i}`);
    for (let d = 27; d < 81; d++) expect(Math.abs(f.output.left.raw[d])).toBeLessThan(1e-3);
    // Tracking comes back: the window is fully tracked again once it no longer touches untracked frames.
    let k = 0;
    for (; k < 20; k++, t += 1 / 90) if (f.update(setFrame(frame, t, headAt(t), leftAt(t), rightAt(t))).left.tracked) break;
    expect(k).toBe(8); // at 90 Hz the 9th tracked frame is the first whose 89 ms window is all tracked
  });

  it('headYaw frame turns the window by the inverse of the head yaw at the last sample', () => {
    const yawF = new LiveFeaturiser({ featureFrame: 'headYaw' }), headF = new LiveFeaturiser(), frame = createInputFrame();
    const th = 1.1, c = Math.cos(th), s = Math.sin(th);
    const local = (t: number): V3 => [0.2 + 0.1 * t, -0.5, -0.3 - 0.05 * t]; // in the head's yaw frame
    let t = 0;
    for (let k = 0; k < 20; k++, t += 1 / 90) {
      const l = local(t), h = headAt(t);
      const world: V3 = [h[0] + c * l[0] + s * l[2], h[1] + l[1], h[2] - s * l[0] + c * l[2]]; // R_y(th)·l
      setFrame(frame, t, h, world, world, 1, 1, th);
      yawF.update(frame);
      headF.update(frame);
    }
    expect(yawF.output.yaw).toBeCloseTo(th, 10);
    const tl = t - 1 / 90;
    expectClose(yawF.output.left.positions.subarray(24), local(tl), 1e-6, 'yaw-frame last sample');
    expect(Math.abs(headF.output.left.positions[24] - local(tl)[0])).toBeGreaterThan(0.05);
  });

  it('normalisation and PCA are applied when set', () => {
    const f = new LiveFeaturiser(), frame = createInputFrame();
    const offset = Float32Array.from({ length: 81 }, (_, i) => 0.01 * i);
    const scale = Float32Array.from({ length: 81 }, (_, i) => (i < 27 ? 0.2 : i < 54 ? 0.5 : 4));
    const pcaComponents = new Float32Array(2 * 81);
    pcaComponents[0] = 1; pcaComponents[81 + 30] = 1;
    const norm: HandNormalisation = { offset, scale, pcaDims: 2, pcaMean: new Float32Array(81).fill(0.1), pcaComponents };
    f.setNormalisation(norm, null);
    let t = 0;
    for (let k = 0; k < 12; k++, t += 1 / 90) f.update(setFrame(frame, t, headAt(t), leftAt(t), rightAt(t)));
    const L = f.output.left;
    for (let d = 0; d < 81; d++) expect(L.normalised[d]).toBeCloseTo((L.raw[d] - offset[d]) / scale[d], 4);
    expect(L.pca.length).toBe(2);
    expect(L.pca[0]).toBeCloseTo(L.normalised[0] - 0.1, 5);
    expect(L.pca[1]).toBeCloseTo(L.normalised[30] - 0.1, 5);
    expect(Array.from(f.output.right.normalised)).toEqual(Array.from(f.output.right.raw));
    expect(() => f.setNormalisation({ ...norm, offset: new Float32Array(80) }, null)).toThrow(RangeError);
  });

  it('does not allocate: 10,000 updates return the same objects and arrays', () => {
    const f = new LiveFeaturiser({ capacity: 64 }), frame = createInputFrame();
    const norm: HandNormalisation = {
      offset: new Float32Array(81), scale: new Float32Array(81).fill(1), pcaDims: 12,
      pcaMean: new Float32Array(81), pcaComponents: new Float32Array(12 * 81).fill(0.1),
    };
    f.setNormalisation(norm, norm);
    const first = f.update(setFrame(frame, 0, headAt(0), leftAt(0), rightAt(0)));
    const arrays = [first.left, first.right].flatMap((h) => [h.positions, h.raw, h.normalised, h.pca]);
    const r = rng(3);
    const run = (n: number, t0: number) => {
      let t = t0;
      for (let k = 0; k < n; k++) {
        t += 0.008 + 0.006 * r();
        frame[IN_TIME] = t;
        frame[IN_LEFT_POS] = 0.2 * Math.sin(t);
        frame[IN_RIGHT_POS + 1] = 1 + 0.2 * Math.cos(t);
        frame[IN_LEFT_TRACKED] = k % 97 < 90 ? 1 : 0;
        if (k % 1000 === 500) frame[IN_HEAD_POS] = NaN; else frame[IN_HEAD_POS] = 0.01 * Math.sin(t);
        const out = f.update(frame);
        if (out !== first || out.left !== first.left) throw new Error('new output object');
      }
      return t;
    };
    const t = run(2000, 0); // warm up so the JIT has settled
    const heap0 = process.memoryUsage().heapUsed;
    run(10_000, t);
    const grown = process.memoryUsage().heapUsed - heap0;
    const now = [f.output.left, f.output.right].flatMap((h) => [h.positions, h.raw, h.normalised, h.pca]);
    now.forEach((a, i) => expect(a).toBe(arrays[i]));
    for (const a of now) for (let i = 0; i < a.length; i++) expect(Number.isFinite(a[i])).toBe(true);
    // Allocating even one 81-float array per frame would grow the heap by > 3 MB here.
    expect(grown).toBeLessThan(1_000_000);
  });
});
