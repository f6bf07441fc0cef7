// Body calibration from tracking input: the user's height from the headset while they stand straight,
// and the arm span from the wrists while they hold a T-pose. The results go into a BodyCalibration
// for setBody() of either solver. Both conversions invert the proportions table (proportions.ts), so
// a measured body reproduces the measured head height and wrist distance exactly.
import { IN_HEAD_POS, IN_HEAD_QUAT, IN_TIME } from '../types.ts';
import { FOREARM, HAND_TIP, MAX_HEIGHT, MIN_HEIGHT, PROPORTIONS, UPPER_ARM } from './proportions.ts';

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
