// The input-energy meter (paper 5.2: "affect read through other sensors can then be easily transferred to
// the avatar"): how vigorously the user moves their hands picks the "tired" or the "happy" walk or run style
// when the user enables it.
//
// The rule. Energy = the mean speed of the tracked hands relative to the head, in body heights per second,
// averaged over the last TAU seconds (an exponential window). In a family (walk, run) with thresholds
// [low, high]: energy below low picks "tired", above high picks "happy", in between the user's own chosen
// style; leaving a mood needs HYSTERESIS beyond its threshold, so a user hovering at a threshold does not
// flicker between styles. The thresholds are the midpoints between the styles' own mean hand speeds in the
// shipped Bandai-Namco databases (tired↔normal and normal↔happy; tests/energy.test.ts recomputes them).
import { IN_HEAD_POS, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME } from './types.ts';

export type Mood = 'tired' | 'normal' | 'happy';

/** [low, high] energy thresholds per style family, body heights per second. */
export const MOOD_THRESHOLDS: Readonly<Record<string, readonly [number, number]>> = {
  walk: [0.52, 0.87],
  run: [0.87, 0.99],
};

export const ENERGY_TAU = 2;
/** Fraction beyond a threshold needed to leave the mood it set. */
export const HYSTERESIS = 0.05;

// Slots of EnergyMeter.f.
const F_E = 0, F_T = 1, F_H = 2, F_LX = 3, F_RX = 6, F_SLOTS = 9;

export class EnergyMeter {
  private readonly f = new Float64Array(F_SLOTS);
  private hasLast = false;
  private started = false;
  private current: Mood = 'normal';

  constructor(height = 1.7) { this.setHeight(height); this.reset(); }

  setHeight(height: number): void { this.f[F_H] = Number.isFinite(height) && height > 0.5 ? height : 1.7; }

  /** Body heights per second (0 before two frames with a tracked hand). */
  get energy(): number { return this.f[F_E]; }

  reset(): void { this.f[F_E] = 0; this.f[F_T] = NaN; this.hasLast = false; this.started = false; this.current = 'normal'; }

  push(input: Float64Array): void {
    const f = this.f;
    const t = input[IN_TIME], dt = t - f[F_T];
    const hx = input[IN_HEAD_POS], hy = input[IN_HEAD_POS + 1], hz = input[IN_HEAD_POS + 2];
    let speed = 0, hands = 0;
    for (let h = 0; h < 2; h++) {
      const at = h === 0 ? IN_LEFT_POS : IN_RIGHT_POS, slot = h === 0 ? F_LX : F_RX;
      const ok = input[h === 0 ? IN_LEFT_TRACKED : IN_RIGHT_TRACKED] !== 0;
      const x = input[at] - hx, y = input[at + 1] - hy, z = input[at + 2] - hz;
      if (ok && this.hasLast && dt > 0 && dt < 0.1 && Number.isFinite(x + y + z) && Number.isFinite(f[slot])) {
        const dx = x - f[slot], dy = y - f[slot + 1], dz = z - f[slot + 2];
        speed += Math.sqrt(dx * dx + dy * dy + dz * dz) / dt; hands++;
      }
      f[slot] = ok ? x : NaN; f[slot + 1] = y; f[slot + 2] = z;
    }
    this.hasLast = true;
    if (Number.isFinite(t)) f[F_T] = t;
    if (hands === 0) return;
    const e = speed / hands / f[F_H];
    if (!this.started) { f[F_E] = e; this.started = true; return; }
    f[F_E] += (e - f[F_E]) * (1 - Math.exp(-dt / ENERGY_TAU));
  }

  /** The mood the energy picks in `family` ('normal' for a family without thresholds). */
  mood(family: string): Mood {
    const th = MOOD_THRESHOLDS[family];
    if (!th || !this.started) return (this.current = 'normal');
    const e = this.f[F_E], [low, high] = th;
    if (this.current === 'tired' && e < low * (1 + HYSTERESIS)) return 'tired';
    if (this.current === 'happy' && e > high * (1 - HYSTERESIS)) return 'happy';
    this.current = e < low ? 'tired' : e > high ? 'happy' : 'normal';
    return this.current;
  }
}
