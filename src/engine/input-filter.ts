// Tracking noise off the input, before any solver sees it: a One Euro filter (Casiez, Roussel & Vogel,
// CHI 2012) on the head joint's and each tracked wrist's position.
//
// Everything the avatar does hangs from these three points, and the jitter metric (third differences at
// the display rate) turns a headset's millimetre of white noise into metres per second cubed on every
// joint. The One Euro filter is a first-order low-pass whose cut-off rises with the point's speed:
// standing still, fcMin removes the noise; moving, fc = fcMin + beta·|v| keeps the lag to a few ms.
// Orientations are left as they are (the solvers use the head's for its yaw and the grips' for a hint).
// A hand that is not tracked restarts its filter when it comes back; a jump in time restarts all.
// Allocation-free; the app applies it to every input frame (src/app/sources/live.ts) and the evaluation's
// device model to every device frame (eval/device.ts), so both run the same numbers.
import { IN_HEAD_POS, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME } from './types.ts';

export interface InputFilterParams {
  /** Cut-off at rest (Hz). 0 disables the filter. */
  fcMin: number;
  /** Cut-off increase per m/s of speed (Hz·s/m). */
  beta: number;
  /** Cut-off of the speed estimate itself (Hz). */
  fcSpeed: number;
  /** A time step larger than this (s) restarts the filter. */
  maxGap: number;
}

// Chosen on the tuning split (docs/evaluation.md, "The input filter"): beta 8 keeps the jitter target with margin.
export const DEFAULT_INPUT_FILTER: InputFilterParams = { fcMin: 2, beta: 8, fcSpeed: 1, maxGap: 0.25 };

const POINTS = [IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS] as const;
const FLAGS = [-1, IN_LEFT_TRACKED, IN_RIGHT_TRACKED] as const;

const alpha = (fc: number, dt: number) => 1 - Math.exp(-2 * Math.PI * fc * dt);

export class InputFilter {
  private readonly x = new Float64Array(9); // filtered positions
  private readonly v = new Float64Array(9); // filtered velocities
  private readonly live = new Uint8Array(3);
  private lastT = NaN;

  constructor(public params: InputFilterParams = DEFAULT_INPUT_FILTER) {}

  reset(): void { this.live.fill(0); this.lastT = NaN; }

  /** Filters the frame's head and tracked wrist positions in place. */
  apply(frame: Float64Array): void {
    const P = this.params, t = frame[IN_TIME];
    if (!(P.fcMin > 0)) return;
    const dt = t - this.lastT;
    if (!(dt > 0 && dt <= P.maxGap)) this.live.fill(0); // the first frame, a gap, a repeat or a step back
    this.lastT = t;
    const aSpeed = dt > 0 ? alpha(P.fcSpeed, dt) : 1;
    for (let k = 0; k < 3; k++) {
      const at = POINTS[k], o = 3 * k;
      if (FLAGS[k] >= 0 && frame[FLAGS[k]] === 0) { this.live[k] = 0; continue; }
      if (!this.live[k]) {
        for (let a = 0; a < 3; a++) { this.x[o + a] = frame[at + a]; this.v[o + a] = 0; }
        this.live[k] = 1;
        continue;
      }
      let speed2 = 0;
      for (let a = 0; a < 3; a++) {
        const raw = (frame[at + a] - this.x[o + a]) / dt;
        this.v[o + a] += aSpeed * (raw - this.v[o + a]);
        speed2 += this.v[o + a] * this.v[o + a];
      }
      const k2 = alpha(P.fcMin + P.beta * Math.sqrt(speed2), dt);
      for (let a = 0; a < 3; a++) {
        this.x[o + a] += k2 * (frame[at + a] - this.x[o + a]);
        frame[at + a] = this.x[o + a];
      }
    }
  }
}
