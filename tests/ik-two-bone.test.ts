// The analytic two-bone solver (src/engine/ik/two-bone.ts), also used by the accentuation engine and app.
import { describe, expect, it } from 'vitest';
import { solveTwoBone, solveTwoBoneDir } from '../src/engine/ik/index.ts';
import { rng } from './helpers/rng.ts';


const ROOT = 0, MID = 1, END = 2;
function d(p: ArrayLike<number>, i: number, j: number): number {
  return Math.hypot(p[3 * i] - p[3 * j], p[3 * i + 1] - p[3 * j + 1], p[3 * i + 2] - p[3 * j + 2]);
}
function dT(p: ArrayLike<number>, i: number, t: number[]): number {
  return Math.hypot(p[3 * i] - t[0], p[3 * i + 1] - t[1], p[3 * i + 2] - t[2]);
}
function allFinite(p: ArrayLike<number>): boolean {
  for (let i = 0; i < 9; i++) if (!Number.isFinite(p[i])) return false;
  return true;
}

describe('solveTwoBone', () => {
  it('reaches reachable targets exactly with exact lengths (Float64Array and Float32Array)', () => {
    const r = rng(11);
    for (const Arr of [Float64Array, Float32Array]) {
      const pose = new Arr(9), tol = Arr === Float64Array ? 1e-12 : 2e-6;
      for (let i = 0; i < 5000; i++) {
        pose[0] = r() * 2 - 1; pose[1] = r() * 2; pose[2] = r() * 2 - 1;
        const l1 = 0.1 + r() * 0.4, l2 = 0.1 + r() * 0.4;
        const dist = Math.abs(l1 - l2) + 1e-3 + r() * (l1 + l2 - Math.abs(l1 - l2) - 2e-3);
        const u = [r() - 0.5, r() - 0.5, r() - 0.5], ul = Math.hypot(...u);
        const t = [pose[0] + (u[0] / ul) * dist, pose[1] + (u[1] / ul) * dist, pose[2] + (u[2] / ul) * dist];
        const res = solveTwoBoneDir(pose, ROOT, MID, END, t[0], t[1], t[2], r() - 0.5, r() - 0.5, r() - 0.5, l1, l2);
        expect(dT(pose, END, t)).toBeLessThan(tol * 10);
        expect(res).toBeLessThan(tol * 10);
        expect(Math.abs(d(pose, ROOT, MID) - l1)).toBeLessThan(tol);
        expect(Math.abs(d(pose, MID, END) - l2)).toBeLessThan(tol);
      }
    }
  });

  it('bends towards the hint', () => {
    const r = rng(12), pose = new Float64Array(9);
    for (let i = 0; i < 1000; i++) {
      const t = [0.3 + r() * 0.2, r() * 0.2 - 0.1, r() * 0.2 - 0.1];
      const h = [r() - 0.5, r() - 0.5, r() - 0.5];
      solveTwoBoneDir(pose, ROOT, MID, END, t[0], t[1], t[2], h[0], h[1], h[2], 0.3, 0.3);
      // The middle joint's offset from the root → target axis points the hint's way.
      const tl = Math.hypot(...t), u = t.map((v) => v / tl);
      const m = [pose[3], pose[4], pose[5]], mu = m[0] * u[0] + m[1] * u[1] + m[2] * u[2];
      const hu = h[0] * u[0] + h[1] * u[1] + h[2] * u[2];
      const mp = m.map((v, k) => v - mu * u[k]), hp = h.map((v, k) => v - hu * u[k]);
      if (Math.hypot(...hp) > 0.05) expect(mp[0] * hp[0] + mp[1] * hp[1] + mp[2] * hp[2]).toBeGreaterThan(0);
    }
  });

  it('the point form equals the direction form with (hint − root)', () => {
    const a = Float64Array.of(0.2, 1.4, 0.1, 0, 0, 0, 0, 0, 0), b = Float64Array.from(a);
    solveTwoBone(a, ROOT, MID, END, 0.5, 1.2, -0.3, 0.3, 0.9, 0.2, 0.28, 0.25);
    solveTwoBoneDir(b, ROOT, MID, END, 0.5, 1.2, -0.3, 0.1, -0.5, 0.1, 0.28, 0.25);
    for (let i = 0; i < 9; i++) expect(a[i]).toBeCloseTo(b[i], 12);
  });

  it('unreachable targets: a straight chain pointing at the target', () => {
    const r = rng(13), pose = new Float64Array(9);
    for (let i = 0; i < 1000; i++) {
      const t = [(r() - 0.5) * 10, (r() - 0.5) * 10, (r() - 0.5) * 10];
      if (Math.hypot(...t) < 0.7) continue;
      solveTwoBoneDir(pose, ROOT, MID, END, t[0], t[1], t[2], r() - 0.5, r() - 0.5, r() - 0.5, 0.3, 0.35);
      expect(d(pose, ROOT, MID)).toBeCloseTo(0.3, 12);
      expect(d(pose, MID, END)).toBeCloseTo(0.35, 12);
      expect(d(pose, ROOT, END)).toBeCloseTo(0.65, 12); // straight
      const tl = Math.hypot(...t);
      for (let c = 0; c < 3; c++) expect(pose[6 + c] / 0.65).toBeCloseTo(t[c] / tl, 9); // pointing at it
    }
  });

  it('too-close targets fold the chain, lengths still exact', () => {
    const pose = new Float64Array(9);
    solveTwoBoneDir(pose, ROOT, MID, END, 0.01, 0, 0, 0, -1, 0, 0.3, 0.2);
    expect(d(pose, ROOT, MID)).toBeCloseTo(0.3, 12);
    expect(d(pose, MID, END)).toBeCloseTo(0.2, 12);
    expect(d(pose, ROOT, END)).toBeCloseTo(0.1, 12);
  });

  it('degenerate inputs never give NaN', () => {
    const cases: number[][] = [
      [0, 0, 0, 0, -1, 0], // target on the root
      [0.3, 0, 0, 1, 0, 0], // hint along the chain
      [0, -0.3, 0, 0, -1, 0], // vertical chain, hint along it
      [NaN, 0, 0, 0, -1, 0], [0.3, Infinity, 0, 0, -1, 0], [0.3, 0, 0, NaN, NaN, NaN],
      [0.3, 0, 0, 0, 0, 0], [1e300, 1e300, -1e300, 0, -1, 0], [0.3, 0.1, 0, 1e300, -1e300, 1e300],
    ];
    for (const [tx, ty, tz, hx, hy, hz] of cases) {
      for (const [l1, l2] of [[0.3, 0.25], [0.3, 0.3], [0, 0.2], [0, 0]]) {
        const pose = new Float64Array(9);
        const res = solveTwoBoneDir(pose, ROOT, MID, END, tx, ty, tz, hx, hy, hz, l1, l2);
        expect(allFinite(pose)).toBe(true);
        expect(Number.isNaN(res)).toBe(false);
        expect(d(pose, ROOT, MID)).toBeCloseTo(l1, 9);
        expect(d(pose, MID, END)).toBeCloseTo(l2, 9);
        const p2 = new Float32Array(9);
        solveTwoBone(p2, ROOT, MID, END, tx, ty, tz, hx, hy, hz, l1, l2);
        expect(allFinite(p2)).toBe(true);
      }
    }
  });

  it('works on joints anywhere in a pose array', () => {
    const pose = new Float32Array(63);
    pose[18] = -0.17; pose[19] = 1.38; pose[20] = 0; // leftUpperArm = joint 6
    solveTwoBone(pose, 6, 7, 8, -0.3, 1.0, -0.3, -0.4, 1.1, 0.1, 0.28, 0.24);
    expect(dT(pose, 8, [-0.3, 1.0, -0.3])).toBeLessThan(1e-6);
    expect(pose[22]).toBeLessThan(1.38); // elbow below the shoulder
  });
});
