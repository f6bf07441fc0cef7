// Body calibration from tracking input: the user's height from the headset while they stand straight,
// and the arm span from the wrists while they hold a T-pose. The results go into a BodyCalibration
// for setBody() of either solver. Both conversions invert the proportions table (proportions.ts), so
// a measured body reproduces the measured head height and wrist distance exactly.
import { IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME } from '../types.ts';
import { FOREARM, HAND_TIP, MAX_HEIGHT, MAX_SPAN_RATIO, MIN_HEIGHT, MIN_SPAN_RATIO, PROPORTIONS, UPPER_ARM } from './proportions.ts';

/** Standing height from the head joint's (base of the skull's) height above the floor. */
export function heightFromHeadY(headY: number): number {
  return headY / PROPORTIONS.head[1];
}

/**
 * Arm span (fingertip to fingertip) from the distance between the wrists in a T-pose and the height.
 * In the table the shoulders are height-proportional and the arm segments and hand scale together, so
 * span = d + 2·tip·k·h with k = (span/2 − a·h)/(s·h); solved for span.
 */
export function armSpanFromWrists(wristDistance: number, height: number): number {
  const a = -PROPORTIONS.leftUpperArm[0], s = UPPER_ARM + FOREARM + HAND_TIP, t = HAND_TIP / s;
  return (wristDistance - 2 * t * a * height) / (1 - t);
}

/** The inverse of armSpanFromWrists: the wrist-to-wrist distance in a T-pose of a body with this span. */
export function wristsFromArmSpan(armSpan: number, height: number): number {
  const a = -PROPORTIONS.leftUpperArm[0], s = UPPER_ARM + FOREARM + HAND_TIP, t = HAND_TIP / s;
  return armSpan * (1 - t) + 2 * t * a * height;
}

/**
 * Estimates standing height from a stream of input frames. A frame counts when the head is level
 * (looking within ±20° of the horizon: a bowed head lowers the skull base) and still (< 0.15 m/s over
 * the last frame), so samples taken while the user stands and looks ahead dominate. The estimate is the
 * median of the last `capacity` accepted samples, converted with heightFromHeadY. Allocation-free.
 */
export class StandingHeightEstimator {
  private readonly samples: Float64Array;
  private readonly sorted: Float64Array;
  private count = 0;
  private next = 0;
  private lastT = NaN;
  private lastX = NaN;
  private lastY = NaN;
  private lastZ = NaN;

  /** `minSamples` accepted frames are needed before estimate() answers (≈ 0.5 s at 90 Hz by default). */
  constructor(private readonly capacity = 270, private readonly minSamples = 45) {
    this.samples = new Float64Array(capacity);
    this.sorted = new Float64Array(capacity);
  }

  reset(): void {
    this.count = 0; this.next = 0; this.lastT = NaN;
  }

  /** Accepted samples so far (at most capacity). */
  get samplesAccepted(): number { return this.count; }

  get ready(): boolean { return this.count >= this.minSamples; }

  push(input: Float64Array): void {
    const t = input[IN_TIME], x = input[IN_HEAD_POS], y = input[IN_HEAD_POS + 1], z = input[IN_HEAD_POS + 2];
    const qx = input[IN_HEAD_QUAT], qy = input[IN_HEAD_QUAT + 1], qz = input[IN_HEAD_QUAT + 2], qw = input[IN_HEAD_QUAT + 3];
    if (!(Number.isFinite(t) && Number.isFinite(x) && Number.isFinite(y) && Number.isFinite(z))) return;
    const dt = t - this.lastT, mx = x - this.lastX, my = y - this.lastY, mz = z - this.lastZ;
    const moved = Math.sqrt(mx * mx + my * my + mz * mz);
    this.lastT = t; this.lastX = x; this.lastY = y; this.lastZ = z;
    if (!(dt > 0) || !(moved / dt < 0.15)) return;
    // Vertical part of the view direction −Z rotated by q (unit quaternion expected; normalise to be safe).
    const n2 = qx * qx + qy * qy + qz * qz + qw * qw;
    if (!(n2 > 1e-12) || !Number.isFinite(n2)) return;
    const fy = (-2 * (qy * qz - qw * qx)) / n2;
    if (Math.abs(fy) > Math.sin((20 * Math.PI) / 180)) return;
    const h = heightFromHeadY(y);
    if (!(h >= MIN_HEIGHT && h <= MAX_HEIGHT)) return;
    this.samples[this.next] = y;
    this.next = (this.next + 1) % this.capacity;
    if (this.count < this.capacity) this.count++;
  }

  /** Standing height in metres, or 0 while fewer than minSamples frames were accepted. */
  estimate(): number {
    if (!this.ready) return 0;
    const n = this.count, s = this.sorted;
    for (let i = 0; i < n; i++) s[i] = this.samples[i];
    s.subarray(0, n).sort();
    const med = n % 2 ? s[(n - 1) >> 1] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
    return heightFromHeadY(med);
  }
}

/** Time constant of the wrists' low-pass for TPoseSpanDetector's stillness test (s). */
export const STILL_TAU = 0.1;

/**
 * Measures the arm span from a held T-pose, after a calibration press: the user cannot aim at a button
 * with their arms out, so the press arms the detector and the pose is caught when it is held. A frame
 * counts when both hands are tracked, both wrists are level with the shoulders (0.05–0.45 m below the head
 * joint), at least 0.75 × height apart and still (< 0.15 m/s, low-passed so tracking noise does not count as motion); once such frames have run for `holdSeconds`
 * without a break the span is taken from the median wrist distance (armSpanFromWrists). Allocation-free.
 */
export class TPoseSpanDetector {
  private readonly dist: Float64Array;
  private count = 0;
  private heldSince = NaN;
  private deadline = NaN;
  private height = 1.7;
  private readonly last = new Float64Array(7); // t, left xyz, right xyz
  /** 'idle' (not asked), 'waiting' (armed), 'done' (armSpan is set) or 'timeout'. */
  state: 'idle' | 'waiting' | 'done' | 'timeout' = 'idle';
  /** Fingertip-to-fingertip span in metres once state is 'done'. */
  armSpan = 0;

  constructor(private readonly holdSeconds = 0.5, readonly timeoutSeconds = 10, capacity = 256) {
    this.dist = new Float64Array(capacity);
  }

  /** Arms the detector at input time `time` (s) for a user of this height (m). */
  start(time: number, height: number): void {
    this.state = 'waiting';
    this.height = height;
    this.deadline = time + this.timeoutSeconds;
    this.count = 0;
    this.heldSince = NaN;
    this.last.fill(NaN);
    this.armSpan = 0;
  }

  push(input: Float64Array): void {
    if (this.state !== 'waiting') return;
    const t = input[IN_TIME];
    if (!Number.isFinite(t)) return;
    if (t > this.deadline) { this.state = 'timeout'; return; }
    const L = this.last;
    const dt = t - L[0];
    // Stillness from low-passed wrists (time constant STILL_TAU): tracking noise moves a wrist a few mm
    // every frame (2 mm white noise: ≈ 0.4 m/s at 90 Hz, above the threshold), a moving arm keeps its speed.
    const first = !(dt > 0) || !Number.isFinite(L[1]);
    const k = first ? 1 : 1 - Math.exp(-dt / STILL_TAU);
    let movedL = 0, movedR = 0; // squared displacement of each low-passed wrist since the last frame
    for (let a = 0; a < 3; a++) {
      const dl = k * (input[IN_LEFT_POS + a] - L[1 + a]), dr = k * (input[IN_RIGHT_POS + a] - L[4 + a]);
      if (!first) { movedL += dl * dl; movedR += dr * dr; }
      L[1 + a] = first ? input[IN_LEFT_POS + a] : L[1 + a] + dl; L[4 + a] = first ? input[IN_RIGHT_POS + a] : L[4 + a] + dr;
    }
    const still = !first && Math.sqrt(Math.max(movedL, movedR)) < 0.15 * dt;
    L[0] = t;
    const headY = input[IN_HEAD_POS + 1];
    const dyL = headY - input[IN_LEFT_POS + 1], dyR = headY - input[IN_RIGHT_POS + 1];
    const dx = input[IN_LEFT_POS] - input[IN_RIGHT_POS], dy = input[IN_LEFT_POS + 1] - input[IN_RIGHT_POS + 1], dz = input[IN_LEFT_POS + 2] - input[IN_RIGHT_POS + 2];
    const d = Math.sqrt(dx * dx + dy * dy + dz * dz);
    const ok = input[IN_LEFT_TRACKED] !== 0 && input[IN_RIGHT_TRACKED] !== 0
      && dyL >= 0.05 && dyL <= 0.45 && dyR >= 0.05 && dyR <= 0.45
      && d >= 0.75 * this.height && still;
    if (!ok) { this.count = 0; this.heldSince = NaN; return; }
    if (!Number.isFinite(this.heldSince)) this.heldSince = t;
    if (this.count < this.dist.length) this.dist[this.count++] = d;
    if (t - this.heldSince >= this.holdSeconds) {
      const s = this.dist.subarray(0, this.count).sort();
      const n = this.count, med = n % 2 ? s[(n - 1) >> 1] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
      const span = armSpanFromWrists(med, this.height);
      this.armSpan = Math.min(MAX_SPAN_RATIO * this.height, Math.max(MIN_SPAN_RATIO * this.height, span));
      this.state = 'done';
    }
  }
}
