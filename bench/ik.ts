// IK baseline benchmark: per-solve time and allocation of IkSolver on a scripted, realistic session
// (standing boxer: head bobbing and turning, drifting around so the feet step now and then, alternating
// punches and guards, occasional tracking loss). bench.ts imports benchIk and prints it.
//
// Timing: performance.now() around blocks of BLOCK solves (a single solve is ~µs, below the timer's
// resolution in some runtimes), per-solve time = block time / BLOCK; median and p99 over blocks.
// Allocation: heap growth over a separate untimed pass, after a GC when --expose-gc is on (npm run bench);
// without --expose-gc a collection during the pass can hide allocation, so the figure is a lower bound.
import { IkSolver } from '../src/engine/ik/index.ts';
import {
  INPUT_FLOATS, IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS,
  IN_RIGHT_QUAT, IN_RIGHT_TRACKED, IN_TIME,
} from '../src/engine/types.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';

const BLOCK = 100;
const HZ = 90;

function yawPitchQuat(out: Float64Array, at: number, yaw: number, pitch: number): void {
  // yaw about Y, then pitch about the turned X: q = qYaw · qPitch
  const cy = Math.cos(yaw / 2), sy = Math.sin(yaw / 2), cp = Math.cos(pitch / 2), sp = Math.sin(pitch / 2);
  out[at] = cy * sp; out[at + 1] = sy * cp; out[at + 2] = -sy * sp; out[at + 3] = cy * cp;
}

/**
 * Writes the scripted input frame at time t (seconds) for a user of the given height into `out`
 * (INPUT_FLOATS). Deterministic; allocation-free.
 */
export function scriptedFrame(t: number, out: Float64Array, height = 1.7): void {
  const s = height / 1.7, tau = 2 * Math.PI;
  const yaw = 0.5 * Math.sin(tau * 0.07 * t) + 0.25 * Math.sin(tau * 0.31 * t);
  // Drift around a 0.6 m circle over 40 s, with a boxer's bob and weave.
  const cx = 0.6 * Math.sin(tau * t / 40) + 0.05 * Math.sin(tau * 0.9 * t);
  const cz = 0.6 * (Math.cos(tau * t / 40) - 1);
  const hy = 1.45 * s + 0.03 * s * Math.sin(tau * 1.7 * t) - 0.08 * s * Math.max(0, Math.sin(tau * 0.13 * t));
  out[IN_TIME] = t;
  out[IN_HEAD_POS] = cx; out[IN_HEAD_POS + 1] = hy; out[IN_HEAD_POS + 2] = cz;
  yawPitchQuat(out, IN_HEAD_QUAT, yaw, -0.15 + 0.1 * Math.sin(tau * 0.5 * t));
  const c = Math.cos(yaw), sn = Math.sin(yaw);
  for (let side = 0; side < 2; side++) {
    const sg = side === 0 ? -1 : 1;
    // Punch: extension 0 (guard at the chin) … 1 (arm out), alternating sides at 1.2 punches/s each.
    const ph = tau * 0.6 * t + side * Math.PI;
    const ext = Math.pow(Math.max(0, Math.sin(ph)), 3);
    // Hand in the body frame (x right, y up, z back) relative to the head.
    // Guard at the chin (0.22 m in front), punch to 0.48 m: about 85 % of the arm's reach from the shoulder.
    const lx = sg * (0.17 - 0.08 * ext) * s, ly = (-0.2 + 0.05 * ext) * s, lz = (-0.22 - 0.26 * ext) * s;
    const wx = cx + lx * c + lz * sn, wz = cz - lx * sn + lz * c;
    const pos = side === 0 ? IN_LEFT_POS : IN_RIGHT_POS, quat = side === 0 ? IN_LEFT_QUAT : IN_RIGHT_QUAT;
    out[pos] = wx; out[pos + 1] = hy + ly; out[pos + 2] = wz;
    yawPitchQuat(out, quat, yaw, (60 - 50 * ext) * (Math.PI / 180));
    // A 0.5 s tracking loss of the left controller every 20 s.
    const lost = side === 0 && t % 20 > 12 && t % 20 < 12.5;
    out[side === 0 ? IN_LEFT_TRACKED : IN_RIGHT_TRACKED] = lost ? 0 : 1;
  }
}

function percentile(sorted: Float64Array, q: number): number {
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

/** What benchIk times: the IK solver, or (in its test's negative control) a stand-in. */
export interface IkLike { solve(input: Float64Array, out: Float32Array): void; reset(): void }

export function benchIk(frames = 20000, make: () => IkLike = () => new IkSolver()): { medianUs: number; p99Us: number; allocBytesPerFrame: number } {
  const n = Math.max(BLOCK, Math.floor(frames / BLOCK) * BLOCK);
  const inputs = new Float64Array(n * INPUT_FLOATS);
  for (let i = 0; i < n; i++) scriptedFrame(i / HZ, inputs.subarray(i * INPUT_FLOATS, (i + 1) * INPUT_FLOATS));
  // Views made up front: subarray allocates, and only the solver's allocations should count.
  const views: Float64Array[] = [];
  for (let i = 0; i < n; i++) views.push(inputs.subarray(i * INPUT_FLOATS, (i + 1) * INPUT_FLOATS));
  const out = new Float32Array(POSE_FLOATS);
  const solver = make();

  // Warm up over the whole trajectory, so every code path has type feedback before timing (otherwise the
  // first tracking loss, step or crouch deoptimises mid-measurement), then time blocks.
  for (let pass = 0; pass < 2; pass++) {
    solver.reset();
    for (let i = 0; i < n; i++) solver.solve(views[i], out);
  }
  solver.reset();
  const blocks = new Float64Array(n / BLOCK);
  for (let b = 0; b < blocks.length; b++) {
    const t0 = performance.now();
    for (let i = b * BLOCK; i < (b + 1) * BLOCK; i++) solver.solve(views[i], out);
    blocks[b] = ((performance.now() - t0) * 1000) / BLOCK;
  }
  blocks.sort();

  // Allocation: heap growth across a second, untimed pass. It restarts the session (reset) and runs a few
  // hundred frames before measuring, so one-off JIT work after the reset is not counted as allocation. The
  // rest is measured in two windows and the smaller growth counts: a re-optimisation by the JIT can land in
  // either window once (it did, 8.6 B/frame over one window in a CI run), while a per-frame allocation grows
  // both alike (a single boxed double is 16 B/frame in each).
  const gc = (globalThis as { gc?: () => void }).gc;
  solver.reset();
  const settle = Math.min(500, n >> 2);
  for (let i = 0; i < settle; i++) solver.solve(views[i], out);
  const half = settle + ((n - settle) >> 1);
  let perFrame = Infinity;
  for (const [a, b] of [[settle, half], [half, n]]) {
    gc?.();
    const h0 = process.memoryUsage().heapUsed;
    for (let i = a; i < b; i++) solver.solve(views[i], out);
    const h1 = process.memoryUsage().heapUsed;
    perFrame = Math.min(perFrame, Math.max(0, (h1 - h0) / (b - a)));
  }
  return {
    medianUs: percentile(blocks, 0.5),
    p99Us: percentile(blocks, 0.99),
    allocBytesPerFrame: perFrame,
  };
}
