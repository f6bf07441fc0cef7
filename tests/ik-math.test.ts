// The engine's math conventions: gl-matrix for vectors and quaternions (checked here against an independent
// rotation matrix, since the IK and the rotation solver rely on its order and composition), and the few
// helpers gl-matrix lacks (src/engine/ik/math.ts).
import { describe, expect, it } from 'vitest';
import { quat, vec3 } from 'gl-matrix';
import { AXIS_NEG_Z, expBlend, headingOf, wrapAngle, yawOfHeading } from '../src/engine/ik/math.ts';
import { rng } from './helpers/rng.ts';

const DEG = Math.PI / 180;

function randomQuat(r: () => number, out = new Float64Array(4)): Float64Array {
  quat.set(out, r() - 0.5, r() - 0.5, r() - 0.5, r() - 0.5);
  return quat.normalize(out, out) as Float64Array;
}

/** Rotation matrix rows applied to v, as an independent reference. */
function rotRef(q: Float64Array, v: number[]): number[] {
  const [x, y, z, w] = q;
  const m = [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
  return m.map((row) => row[0] * v[0] + row[1] * v[1] + row[2] * v[2]);
}

describe('engine math', () => {
  it('gl-matrix: quaternions are x, y, z, w; transformQuat is the rotation; multiply(a, b) applies b first', () => {
    const r = rng(3), out = new Float64Array(3), ab = new Float64Array(4), t = new Float64Array(3);
    for (let i = 0; i < 200; i++) {
      const a = randomQuat(r), b = randomQuat(r, new Float64Array(4));
      const v = [r() - 0.5, r() - 0.5, r() - 0.5];
      vec3.transformQuat(out, Float64Array.from(v), a);
      const ref = rotRef(a, v);
      for (let k = 0; k < 3; k++) expect(out[k]).toBeCloseTo(ref[k], 12);
      quat.multiply(ab, a, b);
      vec3.transformQuat(out, Float64Array.from(v), ab);
      const ref2 = rotRef(a, rotRef(b, v));
      for (let k = 0; k < 3; k++) expect(out[k]).toBeCloseTo(ref2[k], 12);
      // Aliasing the output is allowed (the IK does it).
      quat.multiply(a, a, b);
      expect(Array.from(a)).toEqual(Array.from(ab));
      // rotationTo maps a unit vector onto another (to float32 precision: its scratch vector is a
      // Float32Array, gl-matrix's default array type).
      const from = vec3.normalize(new Float64Array(3), Float64Array.from([r() - 0.5, r() - 0.5, r() - 0.5]));
      const to = vec3.normalize(new Float64Array(3), Float64Array.from([r() - 0.5, r() - 0.5, r() - 0.5]));
      quat.rotationTo(ab, from, to);
      vec3.transformQuat(t, from, ab);
      for (let k = 0; k < 3; k++) expect(t[k]).toBeCloseTo(to[k], 6);
    }
  });

  it('headingOf gives the yaw of −Z, also looking straight up or down', () => {
    const q = new Float64Array(4), p = new Float64Array(4), h = new Float64Array(3);
    for (const yawDeg of [-170, -90, -30, 0, 45, 90, 179]) {
      for (const pitchDeg of [-90, -60, 0, 30, 89.9, 90]) {
        quat.setAxisAngle(q, [0, 1, 0], yawDeg * DEG);
        quat.setAxisAngle(p, [1, 0, 0], pitchDeg * DEG);
        quat.multiply(q, q, p);
        headingOf(h, 0, q, 0);
        expect(h[2]).toBeGreaterThan(0.9);
        expect(wrapAngle(yawOfHeading(h[0], h[1]) - yawDeg * DEG)).toBeCloseTo(0, 9);
      }
    }
  });

  it('yaw convention: +90° yaw turns −Z towards −X', () => {
    const q = new Float64Array(4), out = new Float64Array(3);
    quat.setAxisAngle(q, [0, 1, 0], 90 * DEG);
    vec3.transformQuat(out, AXIS_NEG_Z, q);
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
});
