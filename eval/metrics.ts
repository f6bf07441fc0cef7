// Evaluation metrics (paper 4.1, plus the velocity and jitter measures AvatarPoser and AGRoL report).
//
// Everything is accumulated as sums and counts per held-out clip, so that results merge exactly:
// a fold, an activity or the whole run is the frame-weighted mean over every held-out frame it covers.
// Positions are world joint positions in metres, 63 floats per frame (skeleton.ts order); the errors
// are reported in centimetres.
import { J, JOINT_COUNT, LOWER_BODY, POSE_FLOATS, UPPER_BODY } from '../src/engine/skeleton.ts';

/** Frames per second of every replay (the databases' rate). */
export const EVAL_RATE = 90;

/** Mergeable sums over held-out frames. */
export interface MetricSums {
  /** Held-out frames. */
  frames: number;
  /** Held-out clips (segments replayed from a reset). */
  clips: number;
  /** Σ over frames of the mean error over each group's joints (m). */
  full: number;
  upper: number;
  lower: number;
  leftHand: number;
  rightHand: number;
  /** Σ over frames of each joint's error (m), JOINT_COUNT values. */
  perJoint: Float64Array;
  /** Σ over clips of (the clip's mean Pearson r over x, y, z) × (the clip's frames), and those frames. */
  corrLeft: number;
  corrRight: number;
  corrFrames: number;
  /** The same correlation on world (not head-relative) hand positions. */
  corrLeftWorld: number;
  corrRightWorld: number;
  /** Σ over frames t ≥ 1 of the mean over joints of |v_pred − v_gt| (m/s), and the count. */
  velErr: number;
  velFrames: number;
  /** Σ over frames t ≥ 3 of the mean over joints of |jerk| (m/s³), predicted and ground truth, and the count. */
  jerk: number;
  gtJerk: number;
  jerkFrames: number;
  /**
   * Foot skate: Σ over frames t ≥ 1 and both ankles where the ground truth's ankle is planted (PLANTED_*)
   * of the output's ankle's horizontal speed (m/s), the same of the truth's, and the count.
   */
  skate: number;
  gtSkate: number;
  skateCount: number;
  /** Σ of solve() wall time (ms) and the frames timed. */
  solveMs: number;
  timedFrames: number;
}

export function emptySums(): MetricSums {
  return {
    frames: 0, clips: 0, full: 0, upper: 0, lower: 0, leftHand: 0, rightHand: 0,
    perJoint: new Float64Array(JOINT_COUNT),
    corrLeft: 0, corrRight: 0, corrFrames: 0, corrLeftWorld: 0, corrRightWorld: 0,
    velErr: 0, velFrames: 0, jerk: 0, gtJerk: 0, jerkFrames: 0, skate: 0, gtSkate: 0, skateCount: 0, solveMs: 0, timedFrames: 0,
  };
}

/** into += from. */
export function mergeSums(into: MetricSums, from: MetricSums): MetricSums {
  for (const k of Object.keys(into) as (keyof MetricSums)[]) {
    if (k === 'perJoint') continue;
    (into[k] as number) += from[k] as number;
  }
  for (let j = 0; j < JOINT_COUNT; j++) into.perJoint[j] += from.perJoint[j];
  return into;
}

/** The reported numbers. Errors in cm, velocity error in cm/s, jitter in m/s³, time in ms per frame. */
export interface Metrics {
  frames: number;
  clips: number;
  fullCm: number;
  upperCm: number;
  lowerCm: number;
  leftHandCm: number;
  rightHandCm: number;
  /** Pearson r of input and output hands (head-relative), per axis, averaged over x, y, z, then over clips by frames. */
  corrLeft: number;
  corrRight: number;
  /** The same on world positions (global translation included, which inflates it). */
  corrLeftWorld: number;
  corrRightWorld: number;
  mpjveCmS: number;
  /** Mean jerk magnitude over joints and frames, m/s³ (AGRoL's `pred_jitter` before its /100). */
  jitter: number;
  gtJitter: number;
  /** Mean horizontal speed of the output's ankles while the truth's are planted, cm/s (foot sliding). */
  footSkateCmS: number;
  /** The truth's own ankle speed in those frames (below PLANTED_SPEED by definition). */
  gtFootSkateCmS: number;
  msPerFrame: number;
  perJointCm: number[];
}

const div = (a: number, b: number) => (b > 0 ? a / b : NaN);
const r4 = (x: number) => (Number.isFinite(x) ? Math.round(x * 1e4) / 1e4 : null);

export function finalise(s: MetricSums): Metrics {
  const cm = (x: number) => 100 * div(x, s.frames);
  return {
    frames: s.frames,
    clips: s.clips,
    fullCm: cm(s.full),
    upperCm: cm(s.upper),
    lowerCm: cm(s.lower),
    leftHandCm: cm(s.leftHand),
    rightHandCm: cm(s.rightHand),
    corrLeft: div(s.corrLeft, s.corrFrames),
    corrRight: div(s.corrRight, s.corrFrames),
    corrLeftWorld: div(s.corrLeftWorld, s.corrFrames),
    corrRightWorld: div(s.corrRightWorld, s.corrFrames),
    mpjveCmS: 100 * div(s.velErr, s.velFrames),
    jitter: div(s.jerk, s.jerkFrames),
    gtJitter: div(s.gtJerk, s.jerkFrames),
    footSkateCmS: 100 * div(s.skate, s.skateCount),
    gtFootSkateCmS: 100 * div(s.gtSkate, s.skateCount),
    msPerFrame: div(s.solveMs, s.timedFrames),
    perJointCm: Array.from(s.perJoint, (x) => cm(x)),
  };
}

/** Metrics rounded for JSON (NaN → null). */
export function roundMetrics(m: Metrics): Record<string, number | number[] | null> {
  const out: Record<string, number | number[] | null> = {};
  for (const [k, v] of Object.entries(m)) out[k] = Array.isArray(v) ? v.map((x) => r4(x) ?? NaN) : r4(v as number);
  return out;
}

// ------------------------------------------------------------------------------------------ pieces

/** Euclidean distance between joint j of two 63-float poses at float offsets a and b. */
export function jointDistance(p: ArrayLike<number>, a: number, q: ArrayLike<number>, b: number, j: number): number {
  const dx = p[a + 3 * j] - q[b + 3 * j], dy = p[a + 3 * j + 1] - q[b + 3 * j + 1], dz = p[a + 3 * j + 2] - q[b + 3 * j + 2];
  return Math.sqrt(dx * dx + dy * dy + dz * dz);
}

/** Pearson's r of two series (0 when either has no variance). */
export function pearson(a: ArrayLike<number>, b: ArrayLike<number>, n = a.length, stride = 1, aOff = 0, bOff = 0): number {
  let ma = 0, mb = 0;
  for (let i = 0; i < n; i++) { ma += a[aOff + i * stride]; mb += b[bOff + i * stride]; }
  ma /= n; mb /= n;
  let sab = 0, saa = 0, sbb = 0;
  for (let i = 0; i < n; i++) {
    const x = a[aOff + i * stride] - ma, y = b[bOff + i * stride] - mb;
    sab += x * y; saa += x * x; sbb += y * y;
  }
  const d = Math.sqrt(saa * sbb);
  return d > 1e-18 ? sab / d : 0;
}

/** Mean over x, y, z of Pearson's r between two xyz series (n points, interleaved). */
export function axisMeanCorrelation(a: ArrayLike<number>, b: ArrayLike<number>, n: number): number {
  let s = 0;
  for (let k = 0; k < 3; k++) s += pearson(a, b, n, 3, k, k);
  return s / 3;
}

/**
 * Mean per-joint velocity error of a clip: Σ over t ≥ 1 of mean_j |Δpred − Δgt|·fs (m/s), and the count
 * of such frames. `pred` and `gt` hold frames × 63 floats.
 */
export function velocityErrorSum(pred: ArrayLike<number>, gt: ArrayLike<number>, frames: number, fs = EVAL_RATE): [number, number] {
  let sum = 0;
  for (let t = 1; t < frames; t++) {
    const o = t * POSE_FLOATS, p = o - POSE_FLOATS;
    let s = 0;
    for (let j = 0; j < JOINT_COUNT; j++) {
      const i = 3 * j;
      const dx = (pred[o + i] - pred[p + i]) - (gt[o + i] - gt[p + i]);
      const dy = (pred[o + i + 1] - pred[p + i + 1]) - (gt[o + i + 1] - gt[p + i + 1]);
      const dz = (pred[o + i + 2] - pred[p + i + 2]) - (gt[o + i + 2] - gt[p + i + 2]);
      s += Math.sqrt(dx * dx + dy * dy + dz * dz);
    }
    sum += (s / JOINT_COUNT) * fs;
  }
  return [sum, Math.max(0, frames - 1)];
}

/**
 * Jitter of a clip as AvatarPoser and AGRoL define it: the jerk by third differences,
 * (p[t+3] − 3p[t+2] + 3p[t+1] − p[t])·fs³, its magnitude averaged over joints. Returns the sum over the
 * frames − 3 windows (m/s³) and their count.
 */
export function jerkSum(pos: ArrayLike<number>, frames: number, fs = EVAL_RATE): [number, number] {
  const f3 = fs * fs * fs;
  let sum = 0;
  for (let t = 0; t + 3 < frames; t++) {
    const a = t * POSE_FLOATS, b = a + POSE_FLOATS, c = b + POSE_FLOATS, d = c + POSE_FLOATS;
    let s = 0;
    for (let i = 0; i < POSE_FLOATS; i += 3) {
      const x = pos[d + i] - 3 * pos[c + i] + 3 * pos[b + i] - pos[a + i];
      const y = pos[d + i + 1] - 3 * pos[c + i + 1] + 3 * pos[b + i + 1] - pos[a + i + 1];
      const z = pos[d + i + 2] - 3 * pos[c + i + 2] + 3 * pos[b + i + 2] - pos[a + i + 2];
      s += Math.sqrt(x * x + y * y + z * z);
    }
    sum += (s / JOINT_COUNT) * f3;
  }
  return [sum, Math.max(0, frames - 3)];
}

/** A ground-truth ankle counts as planted below this horizontal speed (m/s) and this height (m). */
export const PLANTED_SPEED = 0.15, PLANTED_HEIGHT = 0.15;

/**
 * Foot skate of a clip: over frames t ≥ 1 and both ankles, where the truth's ankle moved horizontally slower
 * than PLANTED_SPEED and stands lower than PLANTED_HEIGHT, the output's ankle's horizontal speed (m/s).
 * Returns [Σ output speed, Σ truth speed, count]. A pose hung from the headset drags planted feet along with
 * the head; the truth's do not move.
 */
export function footSkateSum(pred: ArrayLike<number>, gt: ArrayLike<number>, frames: number, fs = EVAL_RATE): [number, number, number] {
  let sum = 0, gtSum = 0, n = 0;
  for (let t = 1; t < frames; t++) {
    const o = t * POSE_FLOATS, p = o - POSE_FLOATS;
    for (const j of [J.leftFoot, J.rightFoot]) {
      const i = 3 * j;
      const gx = gt[o + i] - gt[p + i], gz = gt[o + i + 2] - gt[p + i + 2];
      const gs = Math.sqrt(gx * gx + gz * gz) * fs;
      if (!(gs < PLANTED_SPEED && gt[o + i + 1] < PLANTED_HEIGHT)) continue;
      const px = pred[o + i] - pred[p + i], pz = pred[o + i + 2] - pred[p + i + 2];
      sum += Math.sqrt(px * px + pz * pz) * fs;
      gtSum += gs;
      n++;
    }
  }
  return [sum, gtSum, n];
}

function handSeries(pose: ArrayLike<number>, frames: number, joint: number, head: ArrayLike<number> | null, out: Float64Array): Float64Array {
  for (let t = 0; t < frames; t++) {
    for (let k = 0; k < 3; k++) {
      out[3 * t + k] = pose[t * POSE_FLOATS + 3 * joint + k] - (head ? head[t * POSE_FLOATS + 3 * J.head + k] : 0);
    }
  }
  return out;
}

/**
 * All metrics of one replayed clip. `pred` and `gt` are frames × 63 world joint positions; the input
 * hands are the ground truth's wrists (the replay feeds exactly those), so the correlation is taken between
 * the ground truth's and the output's wrists, head-relative (each relative to its own head) and in world
 * coordinates. `solveMs` is the clip's total solve() time.
 */
export function clipSums(pred: ArrayLike<number>, gt: ArrayLike<number>, frames: number, solveMs = 0): MetricSums {
  const s = emptySums();
  if (frames <= 0) return s;
  s.frames = frames;
  s.clips = 1;
  const e = new Float64Array(JOINT_COUNT);
  for (let t = 0; t < frames; t++) {
    const o = t * POSE_FLOATS;
    for (let j = 0; j < JOINT_COUNT; j++) { e[j] = jointDistance(pred, o, gt, o, j); s.perJoint[j] += e[j]; }
    let full = 0, up = 0, lo = 0;
    for (let j = 0; j < JOINT_COUNT; j++) full += e[j];
    for (const j of UPPER_BODY) up += e[j];
    for (const j of LOWER_BODY) lo += e[j];
    s.full += full / JOINT_COUNT;
    s.upper += up / UPPER_BODY.length;
    s.lower += lo / LOWER_BODY.length;
    s.leftHand += e[J.leftHand];
    s.rightHand += e[J.rightHand];
  }
  const a = new Float64Array(3 * frames), b = new Float64Array(3 * frames);
  const corr = (joint: number, rel: boolean) =>
    axisMeanCorrelation(handSeries(gt, frames, joint, rel ? gt : null, a), handSeries(pred, frames, joint, rel ? pred : null, b), frames);
  s.corrLeft = corr(J.leftHand, true) * frames;
  s.corrRight = corr(J.rightHand, true) * frames;
  s.corrLeftWorld = corr(J.leftHand, false) * frames;
  s.corrRightWorld = corr(J.rightHand, false) * frames;
  s.corrFrames = frames;
  [s.velErr, s.velFrames] = velocityErrorSum(pred, gt, frames);
  const [pj, n] = jerkSum(pred, frames);
  const [gj] = jerkSum(gt, frames);
  s.jerk = pj; s.gtJerk = gj; s.jerkFrames = n;
  [s.skate, s.gtSkate, s.skateCount] = footSkateSum(pred, gt, frames);
  s.solveMs = solveMs;
  s.timedFrames = frames;
  return s;
}

/** Population standard deviation of the values (NaN when empty). */
export function standardDeviation(values: readonly number[]): number {
  const v = values.filter(Number.isFinite);
  if (v.length === 0) return NaN;
  const m = v.reduce((a, b) => a + b, 0) / v.length;
  return Math.sqrt(v.reduce((a, b) => a + (b - m) ** 2, 0) / v.length);
}
