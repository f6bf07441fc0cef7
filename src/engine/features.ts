// Live featurisation (paper 3.1.2–3.1.3; exact definition in docs/motiondb-format.md "Features").
//
// A hand's feature is 9 samples at the database's 90 Hz of the hand's position relative to the head,
// oldest first, followed by their velocities and accelerations (numpy.gradient at fs = 90): 81 floats.
// The database was built from 90 Hz mocap, but a headset delivers frames at 72, 80, 90, 120 Hz or
// irregularly, so LiveFeaturiser keeps a short history of input frames and resamples it by linear
// interpolation in time at t_now − (8 − i)/90 before computing exactly what the ingest computed.
//
// Arithmetic is float64 throughout (outputs are rounded to float32 once at the end): the velocity and
// acceleration are differences of nearly equal positions, and doing them in float32 would lose about
// three digits relative to the Python ingest.
//
// Frames: "head" (the paper) keeps world axes; "headYaw" turns every sample by the inverse of the head's
// yaw at the last sample. Yaw is the heading of the head's forward vector f = q·(0, 0, −1) projected on the
// XZ plane, yaw = atan2(−f.x, −f.z), a right-handed rotation about +Y: 0 faces −Z, +π/2 faces −X (the head
// turned left). This is ingest/rotations.py `yaw_of_quat`. Turning by the inverse maps the facing to −Z.

import {
  IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME,
} from './types.ts';
import type { HandFeatures, MotionDatabase } from './dbtypes.ts';

export type FloatArray = Float32Array | Float64Array;
export type FeatureFrame = 'head' | 'headYaw';

export const FEATURE_RATE = 90;
export const WINDOW_SAMPLES = 9;
export const FEATURE_DIMS = 9 * WINDOW_SAMPLES;

/**
 * numpy.gradient along time for interleaved xyz samples: n samples of 3 floats from src[srcAt…] to
 * dst[dstAt…]. One-sided first differences at the ends, central differences inside, spacing 1/fs.
 */
function gradient3(src: FloatArray, srcAt: number, dst: FloatArray, dstAt: number, n: number, fs: number): void {
  const half = fs / 2;
  for (let c = 0; c < 3; c++) {
    dst[dstAt + c] = (src[srcAt + 3 + c] - src[srcAt + c]) * fs;
    for (let i = 1; i < n - 1; i++) {
      dst[dstAt + 3 * i + c] = (src[srcAt + 3 * (i + 1) + c] - src[srcAt + 3 * (i - 1) + c]) * half;
    }
    dst[dstAt + 3 * (n - 1) + c] = (src[srcAt + 3 * (n - 1) + c] - src[srcAt + 3 * (n - 2) + c]) * fs;
  }
}

/**
 * One hand's raw feature from its head-relative positions (n samples × xyz, oldest first, n ≥ 2):
 * out[0, 3n) positions, out[3n, 6n) velocities, out[6n, 9n) accelerations. With n = 9: 27 → 81 floats.
 * `out` must not alias `positions`. Velocities are differenced from `positions` itself, so a float32
 * `out` rounds each value once; LiveFeaturiser still passes float64 scratch to match the ingest closely.
 */
export function computeFeature(positions: FloatArray, fs: number, out: FloatArray): void {
  const n3 = positions.length, n = n3 / 3;
  if (n < 2 || n3 % 3 !== 0 || out.length < 3 * n3) {
    throw new RangeError(`computeFeature: ${n3} position floats and ${out.length} outputs; need 3n (n ≥ 2) and 9n`);
  }
  for (let i = 0; i < n3; i++) out[i] = positions[i];
  gradient3(positions, 0, out, n3, n, fs);
  gradient3(out, n3, out, 2 * n3, n, fs);
}

/**
 * f_norm = (f_raw − offset) / scale per dimension, over raw[0, offset.length). A scale of +Infinity
 * (group weight 0) gives 0, as in the database; a scale of 0 (never written by the ingest) gives 0
 * rather than ±Infinity so a degenerate database cannot poison the search with non-finite queries.
 */
export function normaliseFeature(raw: FloatArray, offset: FloatArray, scale: FloatArray, out: FloatArray): void {
  const d = offset.length;
  for (let i = 0; i < d; i++) {
    const s = scale[i];
    out[i] = s !== 0 ? (raw[i] - offset[i]) / s : 0;
  }
}

/** projected[k] = Σ_d (norm[d] − mean[d]) · components[k·D + d], k < pcaDims, D = mean.length. */
export function projectPca(norm: FloatArray, mean: FloatArray, components: FloatArray, pcaDims: number, out: FloatArray): void {
  const d = mean.length;
  for (let k = 0; k < pcaDims; k++) {
    let acc = 0;
    const row = k * d;
    for (let i = 0; i < d; i++) acc += (norm[i] - mean[i]) * components[row + i];
    out[k] = acc;
  }
}

/**
 * Yaw (rad) of the quaternion (x, y, z, w) at q[at…at+3]: atan2(−f.x, −f.z) of its forward vector
 * f = q·(0, 0, −1), written to out[outAt]. Written homogeneously in q so a slightly non-unit quaternion
 * gives the same angle. NaN when the forward vector is (within 1e-6 of) vertical, where no heading exists.
 * The result goes through an array because V8 boxes a double returned from a call it did not inline,
 * and this runs every frame.
 */
export function yawOfQuatAt(q: Float64Array, at: number, out: Float64Array, outAt: number): void {
  // Float64Array only: a call site that also saw Float32Arrays would load boxed numbers.
  const x = q[at], y = q[at + 1], z = q[at + 2], w = q[at + 3];
  // −f = third column of the rotation matrix: (2(xz + yw), 2(yz − xw), w² + z² − x² − y²).
  const sx = 2 * (x * z + y * w), sz = w * w + z * z - x * x - y * y;
  const n2 = x * x + y * y + z * z + w * w;
  // Two stores rather than `c ? atan2 : NaN`: NaN is a global object, and merging it with the float
  // result would box the result on every call.
  if (sx * sx + sz * sz > 1e-12 * n2 * n2) out[outAt] = Math.atan2(sx, sz);
  else out[outAt] = Number.NaN;
}

const yawScratch = new Float64Array(5);
/** yawOfQuatAt for four numbers, returning the yaw (for code off the per-frame path). */
export function yawOfQuat(x: number, y: number, z: number, w: number): number {
  yawScratch[0] = x; yawScratch[1] = y; yawScratch[2] = z; yawScratch[3] = w;
  yawOfQuatAt(yawScratch, 0, yawScratch, 4);
  return yawScratch[4];
}

/** Turns interleaved xyz points in place by the inverse of a yaw about +Y (so that heading maps to −Z). */
export function rotateByInverseYaw(points: FloatArray, yaw: number): void {
  yawScratch[4] = yaw;
  rotateByInverseYawAt(points, yawScratch, 4);
}

/** rotateByInverseYaw with the yaw read from yaws[at] (per-frame code: no double crosses the call). */
export function rotateByInverseYawAt(points: FloatArray, yaws: Float64Array, at: number): void {
  const yaw = yaws[at];
  const c = Math.cos(yaw), s = Math.sin(yaw);
  for (let i = 0; i < points.length; i += 3) {
    const x = points[i], z = points[i + 2];
    // R_y(−yaw) = [[c, 0, −s], [0, 1, 0], [s, 0, c]]
    points[i] = c * x - s * z;
    points[i + 2] = s * x + c * z;
  }
}

/** The normalisation and PCA of one hand (a HandFeatures from the database satisfies it). */
export type HandNormalisation = Pick<HandFeatures, 'offset' | 'scale' | 'pcaDims' | 'pcaMean' | 'pcaComponents'>;

/** One hand's current window. Arrays are allocated once and overwritten by every compute(). */
export interface HandWindow {
  /** 3 × windowSize head-relative positions at the feature rate, oldest first (in the feature frame). */
  positions: Float32Array;
  /** 9 × windowSize raw feature. */
  raw: Float32Array;
  /** Normalised feature: the k-NN query. Equals raw until a normalisation is set. */
  normalised: Float32Array;
  /** PCA projection of the normalised feature (length pcaDims; empty until a normalisation with PCA is set). */
  pca: Float32Array;
  /** Every sample of the window was interpolated from frames in which this hand was tracked. */
  tracked: boolean;
}

export interface LiveFeatures {
  left: HandWindow;
  right: HandWindow;
  /** Time of the newest accepted frame (the window's last sample), seconds; NaN before the first frame. */
  time: number;
  /** At least one frame has been accepted, so the windows hold data. */
  ready: boolean;
  /** The history spans the whole window, so no sample was clamped to the oldest frame. */
  complete: boolean;
  /** Head yaw at the last sample (rad), used when featureFrame is "headYaw". */
  yaw: number;
}

export interface LiveFeaturiserOptions {
  /** Feature sample rate, Hz (the database's META.sampleRate). Default 90. */
  sampleRate?: number;
  /** Samples per window (META.windowSize). Default 9. */
  windowSize?: number;
  featureFrame?: FeatureFrame;
  /** Input frames kept; must cover the window at the highest input rate. Default 256 (≥ 2.8 kHz). */
  capacity?: number;
  /** Multiplier from IN_TIME units to seconds: 1 for seconds (default), 0.001 for DOMHighResTimeStamp ms. */
  timeScale?: number;
  /** A step in time larger than this (s), forwards or backwards, starts a new history. Default 0.1. */
  maxGap?: number;
  /** Any coordinate beyond ±this (m) is absurd. Default 1000. */
  maxCoordinate?: number;
  /** A "tracked" hand farther than this (m) from the head is treated as untracked. Default 3. */
  maxHandDistance?: number;
}

interface Hand {
  posAt: number;
  trackedAt: number;
  /** Per-frame head-relative positions (world axes), 3 × capacity. */
  rel: Float64Array;
  /** Per-frame tracked flag, capacity. */
  tracked: Uint8Array;
  /** Last tracked head-relative position, held while the hand is untracked (0 before it is ever seen). */
  held: Float64Array;
  pos64: Float64Array;
  raw64: Float64Array;
  norm64: Float64Array;
  out: HandWindow;
  norm: HandNormalisation | null;
}

/**
 * Turns XR input frames (types.ts layout, any rate) into the database's features for both hands.
 * push() takes a frame, compute() writes the current windows, update() does both. Neither allocates:
 * the returned LiveFeatures and its arrays are the same objects on every call.
 */
export class LiveFeaturiser {
  readonly sampleRate: number;
  readonly windowSize: number;
  readonly featureFrame: FeatureFrame;
  readonly capacity: number;
  readonly output: LiveFeatures;
  /** Frames rejected outright (non-finite or absurd time or head). */
  rejectedFrames = 0;
  /** Frames whose time did not advance and was dropped (repeat or small step backwards). */
  staleFrames = 0;
  /** Hand samples flagged tracked but with an unusable position, treated as untracked. */
  rejectedHandSamples = 0;
  /** Histories restarted by a gap or a large step backwards in time. */
  restarts = 0;

  private readonly timeScale: number;
  private readonly maxGap: number;
  private readonly maxCoord: number;
  private readonly maxHandDist2: number;
  private readonly time: Float64Array;
  private readonly yaw: Float64Array;
  private readonly hands: [Hand, Hand];
  private newest = -1;
  private count = 0;
  /** The interpolation weight handed to lerp3. */
  private readonly lerpWeight = new Float64Array(1);
  /** [0]: the last finite heading, held while the head looks straight up or down; [1]: this frame's. */
  private readonly lastYaw = new Float64Array(2);

  constructor(options: LiveFeaturiserOptions = {}) {
    this.sampleRate = options.sampleRate ?? FEATURE_RATE;
    this.windowSize = options.windowSize ?? WINDOW_SAMPLES;
    this.featureFrame = options.featureFrame ?? 'head';
    this.capacity = options.capacity ?? 256;
    this.timeScale = options.timeScale ?? 1;
    this.maxGap = options.maxGap ?? 0.1;
    this.maxCoord = options.maxCoordinate ?? 1000;
    const md = options.maxHandDistance ?? 3;
    this.maxHandDist2 = md * md;
    if (!(this.sampleRate > 0) || !(this.windowSize >= 2) || !(this.capacity >= 2)) {
      throw new RangeError('LiveFeaturiser: sampleRate > 0, windowSize ≥ 2 and capacity ≥ 2 required');
    }
    const cap = this.capacity, w = this.windowSize;
    this.time = new Float64Array(cap);
    this.yaw = new Float64Array(cap);
    const hand = (posAt: number, trackedAt: number): Hand => ({
      posAt, trackedAt,
      rel: new Float64Array(3 * cap),
      tracked: new Uint8Array(cap),
      held: new Float64Array(3),
      pos64: new Float64Array(3 * w),
      raw64: new Float64Array(9 * w),
      norm64: new Float64Array(9 * w),
      out: {
        positions: new Float32Array(3 * w),
        raw: new Float32Array(9 * w),
        normalised: new Float32Array(9 * w),
        pca: new Float32Array(0),
        tracked: false,
      },
      norm: null,
    });
    this.hands = [hand(IN_LEFT_POS, IN_LEFT_TRACKED), hand(IN_RIGHT_POS, IN_RIGHT_TRACKED)];
    this.output = { left: this.hands[0].out, right: this.hands[1].out, time: NaN, ready: false, complete: false, yaw: 0 };
  }

  /** A featuriser matching a database's rate, window and frame, with its normalisation and PCA. */
  static forDatabase(db: MotionDatabase, options: Omit<LiveFeaturiserOptions, 'sampleRate' | 'windowSize' | 'featureFrame'> = {}): LiveFeaturiser {
    const f = new LiveFeaturiser({
      ...options,
      sampleRate: db.meta.sampleRate,
      windowSize: db.meta.windowSize,
      featureFrame: db.meta.featureFrame,
    });
    f.setNormalisation(db.left, db.right);
    return f;
  }

  /** Sets (or with null clears) each hand's normalisation and PCA. Allocates the PCA outputs. */
  setNormalisation(left: HandNormalisation | null, right: HandNormalisation | null): void {
    const d = 9 * this.windowSize;
    [left, right].forEach((n, side) => {
      if (n && (n.offset.length !== d || n.scale.length !== d || n.pcaMean.length !== d || n.pcaComponents.length < n.pcaDims * d)) {
        throw new RangeError(`LiveFeaturiser: ${side ? 'right' : 'left'} normalisation does not match ${d} feature dims`);
      }
      const h = this.hands[side];
      h.norm = n;
      h.out.pca = new Float32Array(n ? n.pcaDims : 0);
    });
    if (this.output.ready) this.compute();
  }

  /** Forgets all history (and held hand positions). */
  reset(): void {
    this.newest = -1;
    this.count = 0;
    this.lastYaw[0] = 0;
    for (const h of this.hands) h.held.fill(0);
    this.output.ready = false;
    this.output.complete = false;
    this.output.time = NaN;
  }

  /** Pushes then computes; returns the (always identical) output object. */
  update(frame: Float64Array): LiveFeatures {
    this.push(frame);
    return this.compute();
  }

  /**
   * Adds one input frame to the history. Returns false when the frame was not used: a non-finite or
   * absurd time or head position (the previous frames stay current), or a time that does not advance.
   */
  push(frame: Float64Array): boolean {
    // Every call comes first, before any real value is live: V8 boxes doubles that live across a call it
    // did not inline, and a frame must allocate nothing.
    const headSane = this.saneAt(frame, IN_HEAD_POS);
    const leftSane = this.saneAt(frame, IN_LEFT_POS), rightSane = this.saneAt(frame, IN_RIGHT_POS);
    yawOfQuatAt(frame, IN_HEAD_QUAT, this.lastYaw, 1);
    const t = frame[IN_TIME] * this.timeScale;
    if (!Number.isFinite(t) || !headSane) {
      this.rejectedFrames++;
      return false;
    }
    const hx = frame[IN_HEAD_POS], hy = frame[IN_HEAD_POS + 1], hz = frame[IN_HEAD_POS + 2];
    if (this.count > 0) {
      const dt = t - this.time[this.newest];
      if (dt > this.maxGap || dt < -this.maxGap) {
        // Interpolating across a long gap would invent a straight-line motion; a big step back is a
        // new clock. Either way the old frames no longer describe the recent past.
        this.count = 0;
        this.restarts++;
      } else if (dt <= 0) {
        this.staleFrames++;
        return false;
      }
    }
    const k = (this.newest + 1) % this.capacity;
    this.newest = k;
    if (this.count < this.capacity) this.count++;
    this.time[k] = t;

    // Looking straight up or down, or a broken quaternion: keep the last heading rather than snap to 0.
    if (Number.isFinite(this.lastYaw[1])) this.lastYaw[0] = this.lastYaw[1];
    this.yaw[k] = this.lastYaw[0];

    for (let side = 0; side < 2; side++) {
      const h = this.hands[side];
      const px = frame[h.posAt] - hx, py = frame[h.posAt + 1] - hy, pz = frame[h.posAt + 2] - hz;
      let ok = frame[h.trackedAt] !== 0;
      if (ok && !((side === 0 ? leftSane : rightSane) && px * px + py * py + pz * pz <= this.maxHandDist2)) {
        this.rejectedHandSamples++;
        ok = false;
      }
      if (ok) {
        h.held[0] = px;
        h.held[1] = py;
        h.held[2] = pz;
      }
      h.rel[3 * k] = h.held[0];
      h.rel[3 * k + 1] = h.held[1];
      h.rel[3 * k + 2] = h.held[2];
      h.tracked[k] = ok ? 1 : 0;
    }
    return true;
  }

  /** Resamples the history at the feature rate ending at the newest frame and writes both hands' features. */
  compute(): LiveFeatures {
    const out = this.output;
    if (this.count === 0) return out;
    const w = this.windowSize, cap = this.capacity, n = this.count, newest = this.newest;
    const time = this.time, tNow = time[newest], period = 1 / this.sampleRate;
    const L = this.hands[0], R = this.hands[1];
    let complete = true, trackedL = true, trackedR = true;
    // j counts frames back from the newest: frame j is at or after sample time t, frame j + 1 before it.
    let j = 0;
    for (let i = w - 1; i >= 0; i--) {
      const t = tNow - (w - 1 - i) * period;
      while (j + 1 < n && time[(newest - j - 1 + cap) % cap] > t) j++;
      const b = (newest - j + cap) % cap;
      if (j + 1 >= n) {
        // Before the oldest frame (a young history or a restart): hold it, never extrapolate. The
        // newest sample itself always lands here exactly when the history has one frame.
        if (t < time[b] - 1e-9) complete = false;
        copy3(L.rel, b, L.pos64, i);
        copy3(R.rel, b, R.pos64, i);
        trackedL = trackedL && L.tracked[b] === 1;
        trackedR = trackedR && R.tracked[b] === 1;
        continue;
      }
      const a = (newest - j - 1 + cap) % cap;
      const alpha = (t - time[a]) / (time[b] - time[a]);
      const wt = this.lerpWeight;
      wt[0] = alpha;
      lerp3(L.rel, a, b, wt, L.pos64, i);
      lerp3(R.rel, a, b, wt, R.pos64, i);
      // A sample is tracked when every frame that contributes to it was tracked. Weights within 1e-6 of
      // 0 count as none, so a 90 Hz input whose frames coincide with the samples up to rounding only
      // depends on the frames it lands on.
      const usesA = alpha < 1 - 1e-6, usesB = alpha > 1e-6;
      trackedL = trackedL && (!usesA || L.tracked[a] === 1) && (!usesB || L.tracked[b] === 1);
      trackedR = trackedR && (!usesA || R.tracked[a] === 1) && (!usesB || R.tracked[b] === 1);
    }
    const yaw = this.yaw[newest];
    // Indexed loops, not for-of: no iterator objects in the per-frame path.
    for (let side = 0; side < 2; side++) {
      const h = this.hands[side];
      if (this.featureFrame === 'headYaw') rotateByInverseYawAt(h.pos64, this.yaw, newest);
      computeFeature(h.pos64, this.sampleRate, h.raw64);
      const o = h.out;
      for (let d = 0; d < h.pos64.length; d++) o.positions[d] = h.pos64[d];
      for (let d = 0; d < h.raw64.length; d++) o.raw[d] = h.raw64[d];
      if (h.norm) {
        normaliseFeature(h.raw64, h.norm.offset, h.norm.scale, h.norm64);
        for (let d = 0; d < h.norm64.length; d++) o.normalised[d] = h.norm64[d];
        projectPca(h.norm64, h.norm.pcaMean, h.norm.pcaComponents, h.norm.pcaDims, o.pca);
      } else {
        o.normalised.set(o.raw);
      }
    }
    L.out.tracked = trackedL;
    R.out.tracked = trackedR;
    out.time = tNow;
    out.ready = true;
    out.complete = complete;
    out.yaw = yaw;
    return out;
  }

  /** The point a[at…at+2] is finite and within ±maxCoordinate (read in place: no doubles cross the call). */
  private saneAt(a: Float64Array, at: number): boolean {
    const m = this.maxCoord, x = a[at], y = a[at + 1], z = a[at + 2];
    // Written as negated in-range tests so NaN fails too.
    return x >= -m && x <= m && y >= -m && y <= m && z >= -m && z <= m;
  }
}

function copy3(src: Float64Array, frame: number, dst: Float64Array, sample: number): void {
  dst[3 * sample] = src[3 * frame];
  dst[3 * sample + 1] = src[3 * frame + 1];
  dst[3 * sample + 2] = src[3 * frame + 2];
}

/** dst sample = src frame a + (b − a) · w[0]; the weight comes in an array so no double is boxed. */
function lerp3(src: Float64Array, a: number, b: number, w: Float64Array, dst: Float64Array, sample: number): void {
  const alpha = w[0];
  for (let c = 0; c < 3; c++) {
    const pa = src[3 * a + c];
    dst[3 * sample + c] = pa + (src[3 * b + c] - pa) * alpha;
  }
}
