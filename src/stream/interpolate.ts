// The spectator's interpolation buffer (as Networked-Aframe does it): remote frames are drawn ~100 ms
// late, interpolated between the two frames that bracket the render time, so frames arriving unevenly
// (Wi-Fi bunches packets) never show as stutter. Pure and allocation-free per frame.
//
// The timeline is the sender's: each frame's input time (the XR frame's display time). The local clock
// is mapped onto it by the smallest (arrival − sender time) among the buffered frames — the frame that
// travelled fastest — so the network's jitter only ever adds to the delay the buffer already absorbs.
import { IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_QUAT, IN_RIGHT_TRACKED, IN_TIME } from '../engine/types.ts';
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { copyStreamFrame, createStreamFrame, FrameFlag, type StreamFrame } from './frame.ts';

/** The render delay behind the freshest delivery, ms. */
export const DEFAULT_DELAY_MS = 100;
/** A jump in the sender's time bigger than this (a new session, a new clip) restarts the buffer. */
const RESET_GAP_MS = 2000;
const QUATS = [IN_HEAD_QUAT, IN_LEFT_QUAT, IN_RIGHT_QUAT];
const WRISTS = [[IN_LEFT_POS, IN_LEFT_TRACKED], [IN_RIGHT_POS, IN_RIGHT_TRACKED]] as const;

export class InterpolationBuffer {
  private readonly frames: StreamFrame[];
  private readonly senderMs: Float64Array;
  private readonly lag: Float64Array;
  private count = 0;
  private head = 0; // index of the oldest
  /** Frames dropped because they arrived out of order (older than the newest). */
  outOfOrder = 0;
  /** How far behind the newest frame the last sample was, ms (≈ the delay at steady state). */
  behindMs = 0;

  constructor(readonly capacity = 64, readonly delayMs = DEFAULT_DELAY_MS) {
    this.frames = Array.from({ length: capacity }, createStreamFrame);
    this.senderMs = new Float64Array(capacity);
    this.lag = new Float64Array(capacity);
  }

  get size(): number { return this.count; }

  clear(): void { this.count = 0; this.head = 0; }

  /** Buffers a copy of `f`, which arrived at local time `arrivalMs`. */
  push(f: StreamFrame, arrivalMs: number): void {
    const t = f.input[IN_TIME] * 1000;
    if (this.count > 0) {
      const newest = this.senderMs[(this.head + this.count - 1) % this.capacity];
      if (t < newest - RESET_GAP_MS || t > newest + RESET_GAP_MS) this.clear();
      else if (t <= newest) { this.outOfOrder++; return; }
    }
    if (this.count === this.capacity) { this.head = (this.head + 1) % this.capacity; this.count--; }
    const i = (this.head + this.count) % this.capacity;
    copyStreamFrame(f, this.frames[i]);
    this.senderMs[i] = t;
    this.lag[i] = arrivalMs - t;
    this.count++;
  }

  /** Writes the frame to show at local time `nowMs` into `out`; false when the buffer is empty. */
  sample(nowMs: number, out: StreamFrame): boolean {
    const n = this.count, cap = this.capacity;
    if (n === 0) return false;
    let minLag = Infinity;
    for (let k = 0; k < n; k++) { const l = this.lag[(this.head + k) % cap]; if (l < minLag) minLag = l; }
    const target = nowMs - minLag - this.delayMs;
    const newestI = (this.head + n - 1) % cap;
    this.behindMs = this.senderMs[newestI] - target;
    if (target >= this.senderMs[newestI] || n === 1) { copyStreamFrame(this.frames[newestI], out); return true; }
    if (target <= this.senderMs[this.head]) { copyStreamFrame(this.frames[this.head], out); return true; }
    let b = 1;
    while (b < n - 1 && this.senderMs[(this.head + b) % cap] < target) b++;
    const ia = (this.head + b - 1) % cap, ib = (this.head + b) % cap;
    const ta = this.senderMs[ia], tb = this.senderMs[ib];
    blend(this.frames[ia], this.frames[ib], tb > ta ? (target - ta) / (tb - ta) : 1, out);
    return true;
  }
}

/** out = a + (b − a)·s for the numbers, the newer frame's flags and state; quaternions normalised-lerped. */
function blend(a: StreamFrame, b: StreamFrame, s: number, out: StreamFrame): void {
  copyStreamFrame(b, out);
  const ai = a.input, bi = b.input, oi = out.input;
  oi[IN_TIME] = ai[IN_TIME] + (bi[IN_TIME] - ai[IN_TIME]) * s;
  for (let i = 1; i < IN_LEFT_TRACKED; i++) oi[i] = ai[i] + (bi[i] - ai[i]) * s;
  for (const q of QUATS) {
    const dot = ai[q] * bi[q] + ai[q + 1] * bi[q + 1] + ai[q + 2] * bi[q + 2] + ai[q + 3] * bi[q + 3];
    const sign = dot < 0 ? -1 : 1;
    let n = 0;
    for (let k = 0; k < 4; k++) { oi[q + k] = ai[q + k] + (sign * bi[q + k] - ai[q + k]) * s; n += oi[q + k] * oi[q + k]; }
    n = Math.sqrt(n) || 1;
    for (let k = 0; k < 4; k++) oi[q + k] /= n;
  }
  // A wrist that is untracked in either frame keeps the newer frame's pose (no sliding from a stale one).
  for (const [pos, flag] of WRISTS) {
    if (ai[flag] && bi[flag]) continue;
    for (let k = 0; k < 7; k++) oi[pos + k] = bi[pos + k];
  }
  lerpPose(a.ik, b.ik, s, out.ik);
  if (a.flags & b.flags & FrameFlag.CoolMovesShown) lerpPose(a.coolmoves, b.coolmoves, s, out.coolmoves);
}

function lerpPose(a: Float32Array, b: Float32Array, s: number, out: Float32Array): void {
  for (let i = 0; i < POSE_FLOATS; i++) out[i] = a[i] + (b[i] - a[i]) * s;
}

