// Evaluation metrics (paper 4.1, plus the velocity and jitter measures AvatarPoser and AGRoL report).
//
// Everything is accumulated as sums and counts per held-out clip, so that results merge exactly:
// a fold, an activity or the whole run is the frame-weighted mean over every held-out frame it covers.
// Positions are world joint positions in metres, 63 floats per frame (skeleton.ts order); the errors
// are reported in centimetres.
import { J, JOINT_COUNT, LOWER_BODY, POSE_FLOATS, UPPER_BODY } from '../src/engine/skeleton.ts';
import { FOOT_BLEND_L, FOOT_BLEND_R, FOOT_CONTACT_L, FOOT_CONTACT_R, FOOT_LOCKED_L, FOOT_LOCKED_R } from '../src/engine/foot-lock.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';

/** Frames per second of every replay (the databases' rate). */
export const EVAL_RATE = 90;

/** Two joints closer than this over every frame of a database are one point (m). */
export const SAME_POINT = 0.001;

/**
 * Which joints a database really has: a joint that stays within SAME_POINT of an earlier joint over every
 * frame (a zero-length mapping: CMU's LowerBack at the hips, the shoulders at the chest) is that joint
 * again and is left out; the earlier one stands for both. Derived from the data, so it follows the
 * skeleton mapping as the ingest changes it.
 */
export function distinctJoints(db: MotionDatabase): number[] {
  const F = db.meta.frames ?? db.poses.length / POSE_FLOATS, P = db.poses;
  const out: number[] = [];
  for (let j = 0; j < JOINT_COUNT; j++) {
    let dup = false;
    for (const i of out) {
      let far = false;
      for (let f = 0; f < F && !far; f++) {
        const o = f * POSE_FLOATS;
        const dx = P[o + 3 * j] - P[o + 3 * i], dy = P[o + 3 * j + 1] - P[o + 3 * i + 1], dz = P[o + 3 * j + 2] - P[o + 3 * i + 2];
        far = dx * dx + dy * dy + dz * dz > SAME_POINT * SAME_POINT;
      }
      if (!far) { dup = true; break; }
    }
    if (!dup) out.push(j);
  }
  return out;
}

/** The joint groups the means run over (joint indices). */
export interface JointGroups {
  /** Distinct joints (distinctJoints). */
  distinct: readonly number[];
  /** Distinct joints other than the head (the input) and the wrists (pulled onto the controllers). */
  free: readonly number[];
  /** free ∩ the paper's upper body. */
  upperFree: readonly number[];
  /** Distinct joints of the paper's lower body. */
  lower: readonly number[];
}

export function jointGroups(distinct: readonly number[]): JointGroups {
  const d = new Set(distinct);
  const free = distinct.filter((j) => j !== J.head && j !== J.leftHand && j !== J.rightHand);
  return {
    distinct: [...distinct],
    free,
    upperFree: free.filter((j) => UPPER_BODY.includes(j)),
    lower: LOWER_BODY.filter((j) => d.has(j)),
  };
}

/** Every joint counted (the paper's 21 names): the groups before distinctness. */
export const ALL_JOINTS: JointGroups = jointGroups(Array.from({ length: JOINT_COUNT }, (_, j) => j));

/** A foot joint (ankle or toes) lower than this is below the floor (m; quantisation and float slack). */
export const BELOW_FLOOR = -0.001;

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
  /** Σ over frames of the mean error over distinct / free / upper free joints (m). */
  distinct: number;
  free: number;
  upperFree: number;
  /** Σ over frames of the mean of both wrists' error in the pose before the wrist pull (m), and its frames. */
  rawHand: number;
  rawFrames: number;
  /** Σ over clips of Pearson r of the output's and the truth's ankle heights × frames, and those frames. */
  footCorrLeft: number;
  footCorrRight: number;
  footCorrFrames: number;
  /** Frames with an output ankle or toe below the floor (BELOW_FLOOR). */
  belowFloor: number;
  /**
   * Foot pop: on the frames where a foot's lock state changed (a lock, a release or the end of a blend;
   * engine/foot-lock.ts), the largest jump of its output ankle (m): how far this frame's step differs from the
   * frame before's (|Δp_t − Δp_{t−1}|), so a foot that simply keeps moving does not count, one that is yanked
   * does. footEventStep is the largest plain step |Δp_t| on those frames. Both merged as maxima, not sums;
   * footPopEvents counts the foot-frames looked at.
   */
  footPop: number;
  footEventStep: number;
  footPopEvents: number;
}

export function emptySums(): MetricSums {
  return {
    frames: 0, clips: 0, full: 0, upper: 0, lower: 0, leftHand: 0, rightHand: 0,
    perJoint: new Float64Array(JOINT_COUNT),
    corrLeft: 0, corrRight: 0, corrFrames: 0, corrLeftWorld: 0, corrRightWorld: 0,
    velErr: 0, velFrames: 0, jerk: 0, gtJerk: 0, jerkFrames: 0, skate: 0, gtSkate: 0, skateCount: 0, solveMs: 0, timedFrames: 0,
    distinct: 0, free: 0, upperFree: 0, rawHand: 0, rawFrames: 0, footCorrLeft: 0, footCorrRight: 0, footCorrFrames: 0, belowFloor: 0, footPop: 0, footEventStep: 0, footPopEvents: 0,
  };
}

/** into += from. */
export function mergeSums(into: MetricSums, from: MetricSums): MetricSums {
  for (const k of Object.keys(into) as (keyof MetricSums)[]) {
    if (k === 'perJoint') continue;
    if (k === 'footPop' || k === 'footEventStep') { into[k] = Math.max(into[k], from[k]); continue; }
    (into[k] as number) += from[k] as number;
  }
  for (let j = 0; j < JOINT_COUNT; j++) into.perJoint[j] += from.perJoint[j];
  return into;
}

/** The reported numbers. Errors in cm, velocity error in cm/s, jitter in m/s³, time in ms per frame. */
export interface Metrics {
  frames: number;
  clips: number;
  /** The paper-comparable mean over all 21 names (duplicates counted), cm; the comparison table only. */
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
  /** Mean over the distinct joints (distinctJoints), cm. */
  distinctCm: number;
  /** Distinct joints other than the head and the wrists: what the engine guessed, cm. */
  freeCm: number;
  upperFreeCm: number;
  /** Both wrists' error in the pose before the wrist pull, cm. */
  rawHandCm: number;
  /** Pearson r over time of the output's and the truth's ankle heights, per clip, frame-weighted. */
  footHeightCorrLeft: number;
  footHeightCorrRight: number;
  /** Frames with an output ankle or toe below the floor. */
  footBelowFloorFrames: number;
  /** The largest jump of an ankle at a lock or release (cm; footPop), NaN where no lock changed. */
  footPopCm: number;
  /** The largest plain per-frame ankle step on those frames (cm). */
  footEventStepCm: number;
  footPopEvents: number;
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
    distinctCm: cm(s.distinct),
    freeCm: cm(s.free),
    upperFreeCm: cm(s.upperFree),
    rawHandCm: 100 * div(s.rawHand, s.rawFrames),
    footHeightCorrLeft: div(s.footCorrLeft, s.footCorrFrames),
    footHeightCorrRight: div(s.footCorrRight, s.footCorrFrames),
    footBelowFloorFrames: s.belowFloor,
    footPopCm: s.footPopEvents > 0 ? 100 * s.footPop : NaN,
    footEventStepCm: s.footPopEvents > 0 ? 100 * s.footEventStep : NaN,
    footPopEvents: s.footPopEvents,
  };
}

/** Metrics rounded for JSON (NaN → null), nested blocks (the `untuned` one) too. */
export function roundMetrics(m: object): Record<string, unknown> {
  const out: Record<string, unknown> = {};
  for (const [k, v] of Object.entries(m)) {
    out[k] = Array.isArray(v) ? v.map((x) => r4(x)) : typeof v === 'object' && v !== null ? roundMetrics(v) : typeof v === 'number' ? r4(v) : v;
  }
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
export function velocityErrorSum(pred: ArrayLike<number>, gt: ArrayLike<number>, frames: number, fs = EVAL_RATE, joints: readonly number[] = ALL_JOINTS.distinct): [number, number] {
  let sum = 0;
  for (let t = 1; t < frames; t++) {
    const o = t * POSE_FLOATS, p = o - POSE_FLOATS;
    let s = 0;
    for (const j of joints) {
      const i = 3 * j;
      const dx = (pred[o + i] - pred[p + i]) - (gt[o + i] - gt[p + i]);
      const dy = (pred[o + i + 1] - pred[p + i + 1]) - (gt[o + i + 1] - gt[p + i + 1]);
      const dz = (pred[o + i + 2] - pred[p + i + 2]) - (gt[o + i + 2] - gt[p + i + 2]);
      s += Math.sqrt(dx * dx + dy * dy + dz * dz);
    }
    sum += (s / joints.length) * fs;
  }
  return [sum, Math.max(0, frames - 1)];
}

/**
 * Jitter of a clip as AvatarPoser and AGRoL define it: the jerk by third differences,
 * (p[t+3] − 3p[t+2] + 3p[t+1] − p[t])·fs³, its magnitude averaged over joints. Returns the sum over the
 * frames − 3 windows (m/s³) and their count.
 */
export function jerkSum(pos: ArrayLike<number>, frames: number, fs = EVAL_RATE, joints: readonly number[] = ALL_JOINTS.distinct): [number, number] {
  const f3 = fs * fs * fs;
  let sum = 0;
  for (let t = 0; t + 3 < frames; t++) {
    const a = t * POSE_FLOATS, b = a + POSE_FLOATS, c = b + POSE_FLOATS, d = c + POSE_FLOATS;
    let s = 0;
    for (const j of joints) {
      const i = 3 * j;
      const x = pos[d + i] - 3 * pos[c + i] + 3 * pos[b + i] - pos[a + i];
      const y = pos[d + i + 1] - 3 * pos[c + i + 1] + 3 * pos[b + i + 1] - pos[a + i + 1];
      const z = pos[d + i + 2] - 3 * pos[c + i + 2] + 3 * pos[b + i + 2] - pos[a + i + 2];
      s += Math.sqrt(x * x + y * y + z * z);
    }
    sum += (s / joints.length) * f3;
  }
  return [sum, Math.max(0, frames - 3)];
}

/** A ground-truth ankle counts as planted below this horizontal speed (m/s) and this height (m). */
export const PLANTED_SPEED = 0.15, PLANTED_HEIGHT = 0.15;

/**
 * The truth's ankle (pose offset `i`, 3 × joint) at frame t: its horizontal speed since frame t − 1 (m/s; 0 at
 * t = 0) when it is planted there — slower than PLANTED_SPEED and lower than PLANTED_HEIGHT — else NaN. The one
 * definition of "planted" for the foot-skate metric and its diagnosis (foot-diag.ts).
 */
export function plantedAnkleSpeed(gt: ArrayLike<number>, t: number, i: number, fs: number): number {
  const o = t * POSE_FLOATS, p = Math.max(0, t - 1) * POSE_FLOATS;
  const gx = gt[o + i] - gt[p + i], gz = gt[o + i + 2] - gt[p + i + 2];
  const gs = Math.sqrt(gx * gx + gz * gz) * fs;
  return gs < PLANTED_SPEED && gt[o + i + 1] < PLANTED_HEIGHT ? gs : NaN;
}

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
      const gs = plantedAnkleSpeed(gt, t, i, fs);
      if (!(gs === gs)) continue;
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

/** What clipSums needs besides the poses. */
export interface ClipOptions {
  /** Total solve() time of the clip (ms). */
  solveMs?: number;
  /** Frames per second of the replay. */
  fs?: number;
  /** The database's joint groups (default: all 21 joints distinct). */
  groups?: JointGroups;
  /** The poses before the wrist pull (frames × 63), for rawHandCm; the output itself when absent. */
  raw?: ArrayLike<number>;
  /** Per frame, the foot lock's state of the pose shown (engine/foot-lock.ts footStateBits), for footPopCm. */
  footStates?: ArrayLike<number>;
}

const mean = (e: Float64Array, js: readonly number[]) => {
  let s = 0;
  for (const j of js) s += e[j];
  return js.length ? s / js.length : 0;
};

/**
 * All metrics of one replayed clip. `pred` and `gt` are frames × 63 world joint positions; the hand
 * correlation is taken between the ground truth's and the output's wrists, head-relative (each relative to
 * its own head) and in world coordinates. Velocity and jitter run over the distinct joints.
 */
export function clipSums(pred: ArrayLike<number>, gt: ArrayLike<number>, frames: number, opts: ClipOptions = {}): MetricSums {
  const s = emptySums();
  if (frames <= 0) return s;
  const fs = opts.fs ?? EVAL_RATE, g = opts.groups ?? ALL_JOINTS, raw = opts.raw ?? pred;
  s.frames = frames;
  s.clips = 1;
  const e = new Float64Array(JOINT_COUNT);
  for (let t = 0; t < frames; t++) {
    const o = t * POSE_FLOATS;
    for (let j = 0; j < JOINT_COUNT; j++) { e[j] = jointDistance(pred, o, gt, o, j); s.perJoint[j] += e[j]; }
    let full = 0;
    for (let j = 0; j < JOINT_COUNT; j++) full += e[j];
    s.full += full / JOINT_COUNT;
    s.upper += mean(e, UPPER_BODY);
    s.lower += mean(e, g.lower);
    s.distinct += mean(e, g.distinct);
    s.free += mean(e, g.free);
    s.upperFree += mean(e, g.upperFree);
    s.leftHand += e[J.leftHand];
    s.rightHand += e[J.rightHand];
    s.rawHand += 0.5 * (jointDistance(raw, o, gt, o, J.leftHand) + jointDistance(raw, o, gt, o, J.rightHand));
    let low = Infinity;
    for (const j of [J.leftFoot, J.leftToes, J.rightFoot, J.rightToes]) low = Math.min(low, pred[o + 3 * j + 1]);
    if (low < BELOW_FLOOR) s.belowFloor++;
  }
  s.rawFrames = frames;
  const a = new Float64Array(3 * frames), b = new Float64Array(3 * frames);
  const corr = (joint: number, rel: boolean) =>
    axisMeanCorrelation(handSeries(gt, frames, joint, rel ? gt : null, a), handSeries(pred, frames, joint, rel ? pred : null, b), frames);
  s.corrLeft = corr(J.leftHand, true) * frames;
  s.corrRight = corr(J.rightHand, true) * frames;
  s.corrLeftWorld = corr(J.leftHand, false) * frames;
  s.corrRightWorld = corr(J.rightHand, false) * frames;
  s.corrFrames = frames;
  // Vertical foot motion: the ankle heights' Pearson r over the clip (0 when either does not move).
  s.footCorrLeft = pearson(pred, gt, frames, POSE_FLOATS, 3 * J.leftFoot + 1, 3 * J.leftFoot + 1) * frames;
  s.footCorrRight = pearson(pred, gt, frames, POSE_FLOATS, 3 * J.rightFoot + 1, 3 * J.rightFoot + 1) * frames;
  s.footCorrFrames = frames;
  [s.velErr, s.velFrames] = velocityErrorSum(pred, gt, frames, fs, g.distinct);
  const [pj, n] = jerkSum(pred, frames, fs, g.distinct);
  const [gj] = jerkSum(gt, frames, fs, g.distinct);
  s.jerk = pj; s.gtJerk = gj; s.jerkFrames = n;
  [s.skate, s.gtSkate, s.skateCount] = footSkateSum(pred, gt, frames, fs);
  if (opts.footStates) [s.footPop, s.footEventStep, s.footPopEvents] = footPop(pred, opts.footStates, frames);
  s.solveMs = opts.solveMs ?? 0;
  s.timedFrames = frames;
  return s;
}

/** Each foot's bits of footStateBits (engine/foot-lock.ts): contact, locked, blending. */
const FOOT_BITS = [FOOT_CONTACT_L | FOOT_LOCKED_L | FOOT_BLEND_L, FOOT_CONTACT_R | FOOT_LOCKED_R | FOOT_BLEND_R];

/**
 * Over the frames t ≥ 2 where a foot's lock or blend state changed from frame t − 1 (a contact flag changing
 * alone moves nothing and is not counted): the largest change of that ankle's per-frame step,
 * |p_t − 2p_{t−1} + p_{t−2}| (m, 3-D: a jump beyond the foot's own motion), the largest plain step |p_t − p_{t−1}|,
 * and how many such foot-frames there were. Inertialization keeps the first near the foot's acceleration × dt².
 */
export function footPop(pred: ArrayLike<number>, states: ArrayLike<number>, frames: number): [number, number, number] {
  let pop = 0, step = 0, n = 0;
  for (let t = 2; t < frames; t++) {
    for (let k = 0; k < 2; k++) {
      const m = FOOT_BITS[k] & ~(k === 0 ? FOOT_CONTACT_L : FOOT_CONTACT_R);
      if ((states[t] & m) === (states[t - 1] & m)) continue;
      const i = 3 * (k === 0 ? J.leftFoot : J.rightFoot), a = t * POSE_FLOATS + i, b = a - POSE_FLOATS, c = b - POSE_FLOATS;
      const x = pred[a] - 2 * pred[b] + pred[c], y = pred[a + 1] - 2 * pred[b + 1] + pred[c + 1], z = pred[a + 2] - 2 * pred[b + 2] + pred[c + 2];
      pop = Math.max(pop, Math.sqrt(x * x + y * y + z * z));
      step = Math.max(step, jointDistance(pred, t * POSE_FLOATS, pred, (t - 1) * POSE_FLOATS, i / 3));
      n++;
    }
  }
  return [pop, step, n];
}

/** Population standard deviation of the values (NaN when empty). */
export function standardDeviation(values: readonly number[]): number {
  const v = values.filter(Number.isFinite);
  if (v.length === 0) return NaN;
  const m = v.reduce((a, b) => a + b, 0) / v.length;
  return Math.sqrt(v.reduce((a, b) => a + (b - m) ** 2, 0) / v.length);
}
