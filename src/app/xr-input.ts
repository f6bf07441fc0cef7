// The app's side of the XR input: the display rate (measured and chosen). The conversion of XR poses to
// the engine's input frame is engine code (src/engine/xr-input.ts), shared with the evaluation's device
// model; it is re-exported here so the app has one place to import its input handling from.
export * from '../engine/xr-input.ts';

/**
 * Measures the real display rate from successive frame timestamps (ms), robust to the odd dropped
 * frame: an exponential average of the frame interval, ignoring gaps over 250 ms (session paused).
 */
export class RateMeter {
  private last = -1;
  private avgMs = 0;
  /** Frames per second, 0 until two frames were seen. */
  get hz(): number { return this.avgMs > 0 ? 1000 / this.avgMs : 0; }
  reset(): void { this.last = -1; this.avgMs = 0; }
  tick(tMs: number): void {
    if (this.last >= 0) {
      const dt = tMs - this.last;
      if (dt > 0 && dt < 250) this.avgMs = this.avgMs === 0 ? dt : this.avgMs + 0.05 * (dt - this.avgMs);
    }
    this.last = tMs;
  }
}

/**
 * The frame rate to ask a device for. The databases are sampled at 90 Hz and the paper ran at 90 Hz,
 * so 90 is preferred; otherwise the highest rate up to 120, otherwise whatever is offered.
 * `wanted` (e.g. from ?fps=) wins when the device supports it.
 */
export function chooseFrameRate(supported: ArrayLike<number> | null | undefined, wanted = 0): number | null {
  if (!supported || supported.length === 0) return null;
  const rates = Array.from(supported);
  if (wanted > 0 && rates.includes(wanted)) return wanted;
  if (rates.includes(90)) return 90;
  const upTo120 = rates.filter((r) => r <= 120);
  return upTo120.length ? Math.max(...upTo120) : Math.max(...rates);
}
