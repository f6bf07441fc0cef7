// Vector / quaternion helpers of the IK baseline (src/engine/ik/math.ts).
import { describe, expect, it } from 'vitest';
import {
  expBlend, headingOf, qfromAxisAngle, qfromTo, qfromYaw, qmul, qnormalize, qrotate, qrotateXYZ, qslerp,
  v3cross, v3normalize, wrapAngle, yawOfHeading,
} from '../src/engine/ik/math.ts';
import { rng } from './helpers/rng.ts';

const DEG = Math.PI / 180;


function randomQuat(r: () => number, out = new Float64Array(4)): Float64Array {
  out[0] = r() - 0.5; out[1] = r() - 0.5; out[2] = r() - 0.5; out[3] = r() - 0.5;
  qnormalize(out, 0, out, 0);
  return out;
}

/** Rotation matrix columns applied to v, as an independent reference. */
function rotRef(q: Float64Array, v: number[]): number[] {
  const [x, y, z, w] = q;
  const m = [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
  return m.map((row) => row[0] * v[0] + row[1] * v[1] + row[2] * v[2]);
}

describe('ik math', () => {
  it('qrotate / qrotateXYZ match the rotation matrix', () => {
    const r = rng(1), out = new Float64Array(3), out2 = new Float64Array(3);
    for (let i = 0; i < 200; i++) {
      const q = randomQuat(r), v = [r() - 0.5, r() - 0.5, r() - 0.5];
      qrotateXYZ(out, 0, q, 0, v[0], v[1], v[2]);
      qrotate(out2, 0, q, 0, Float64Array.from(v), 0);
      const ref = rotRef(q, v);
      for (let c = 0; c < 3; c++) { expect(out[c]).toBeCloseTo(ref[c], 12); expect(out2[c]).toBeCloseTo(ref[c], 12); }
    }
  });

  it('qmul composes rotations (b first, then a) and may alias its output', () => {
    const r = rng(2), ab = new Float64Array(4), v = Float64Array.of(0.3, -0.7, 0.2);
    const t1 = new Float64Array(3), t2 = new Float64Array(3);
    for (let i = 0; i < 100; i++) {
      const a = randomQuat(r), b = randomQuat(r, new Float64Array(4));
      qmul(ab, 0, a, 0, b, 0);
      qrotate(t1, 0, ab, 0, v, 0);
      qrotate(t2, 0, b, 0, v, 0); qrotate(t2, 0, a, 0, t2, 0);
      for (let c = 0; c < 3; c++) expect(t1[c]).toBeCloseTo(t2[c], 12);
      qmul(b, 0, a, 0, b, 0); // aliasing
      for (let c = 0; c < 4; c++) expect(b[c]).toBeCloseTo(ab[c], 12);
    }
  });

  it('qfromTo maps a onto b, also for opposite vectors', () => {
    const r = rng(3), q = new Float64Array(4), out = new Float64Array(3);
    for (let i = 0; i < 200; i++) {
      const a = Float64Array.of(r() - 0.5, r() - 0.5, r() - 0.5), b = Float64Array.of(r() - 0.5, r() - 0.5, r() - 0.5);
      v3normalize(a, 0, a, 0); v3normalize(b, 0, b, 0);
      if (i % 10 === 0) { b[0] = -a[0]; b[1] = -a[1]; b[2] = -a[2]; }
      qfromTo(q, 0, a, 0, b, 0);
      qrotate(out, 0, q, 0, a, 0);
      for (let c = 0; c < 3; c++) expect(out[c]).toBeCloseTo(b[c], 9);
    }
  });

  it('qslerp hits its ends, halves the angle and takes the short way', () => {
    const a = new Float64Array(4), b = new Float64Array(4), out = new Float64Array(4);
    qfromYaw(a, 0, 0); qfromYaw(b, 0, 100 * DEG);
    qslerp(out, 0, a, 0, b, 0, 0); expect(out[1]).toBeCloseTo(a[1], 12);
    qslerp(out, 0, a, 0, b, 0, 1); expect(out[1]).toBeCloseTo(b[1], 12);
    qslerp(out, 0, a, 0, b, 0, 0.5);
    const h = new Float64Array(2 + 1);
    headingOf(h, 0, out, 0);
    expect(yawOfHeading(h[0], h[1]) / DEG).toBeCloseTo(50, 9);
    // b negated is the same rotation: the result must still be the 50° one, not a long way round.
    for (let c = 0; c < 4; c++) b[c] = -b[c];
    qslerp(out, 0, a, 0, b, 0, 0.5);
    headingOf(h, 0, out, 0);
    expect(yawOfHeading(h[0], h[1]) / DEG).toBeCloseTo(50, 9);
  });

  it('headingOf gives the yaw of −Z, also looking straight up or down', () => {
    const q = new Float64Array(4), p = new Float64Array(4), h = new Float64Array(3);
    for (const yawDeg of [-170, -90, -30, 0, 45, 90, 179]) {
      for (const pitchDeg of [-90, -60, 0, 30, 89.9, 90]) {
        qfromYaw(q, 0, yawDeg * DEG);
        qfromAxisAngle(p, 0, 1, 0, 0, pitchDeg * DEG);
        qmul(q, 0, q, 0, p, 0);
        headingOf(h, 0, q, 0);
        expect(h[2]).toBeGreaterThan(0.9);
        expect(wrapAngle(yawOfHeading(h[0], h[1]) - yawDeg * DEG)).toBeCloseTo(0, 9);
      }
    }
  });

  it('yaw convention: +90° yaw turns −Z towards −X', () => {
    const q = new Float64Array(4), out = new Float64Array(3);
    qfromYaw(q, 0, 90 * DEG);
    qrotateXYZ(out, 0, q, 0, 0, 0, -1);
    expect(out[0]).toBeCloseTo(-1, 12);
    expect(yawOfHeading(out[0], out[2])).toBeCloseTo(90 * DEG, 12);
  });

  it('wrapAngle wraps to (−π, π] and maps non-finite to 0', () => {
    expect(wrapAngle(3 * Math.PI)).toBeCloseTo(Math.PI, 12);
    expect(wrapAngle(-3 * Math.PI + 0.1)).toBeCloseTo(-Math.PI + 0.1, 12);
    expect(wrapAngle(0.5)).toBe(0.5);
    expect(wrapAngle(NaN)).toBe(0);
    expect(wrapAngle(Infinity)).toBe(0);
  });

  it('expBlend is frame-rate independent', () => {
    // Two steps of dt/2 equal one step of dt.
    let a = 0, b = 0;
    const tau = 0.3;
    a += (1 - a) * expBlend(0.1, tau);
    b += (1 - b) * expBlend(0.05, tau); b += (1 - b) * expBlend(0.05, tau);
    expect(a).toBeCloseTo(b, 12);
    expect(expBlend(0, tau)).toBe(0);
    expect(expBlend(1e9, tau)).toBe(1);
  });

  it('v3cross and v3normalize behave, including the zero vector', () => {
    const out = new Float64Array(3);
    v3cross(out, 0, Float64Array.of(1, 0, 0), 0, Float64Array.of(0, 1, 0), 0);
    expect(Array.from(out)).toEqual([0, 0, 1]);
    expect(v3normalize(out, 0, Float64Array.of(0, 0, 0), 0)).toBe(0);
    expect(Array.from(out)).toEqual([0, 0, 0]);
    expect(v3normalize(out, 0, Float64Array.of(NaN, 0, 0), 0)).toBe(0);
  });
});
