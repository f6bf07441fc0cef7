// The app's input filter (src/engine/input-filter.ts): noise off a still point, little lag on a moving one,
// a fresh start after a lost hand or a gap in time, off when fcMin is 0.
import { describe, expect, it } from 'vitest';
import { InputFilter, DEFAULT_INPUT_FILTER } from '../src/engine/input-filter.ts';
import { createInputFrame, IN_HEAD_POS, IN_LEFT_POS, IN_LEFT_TRACKED, IN_TIME } from '../src/engine/types.ts';

describe('InputFilter', () => {
  let seed = 5;
  const gauss = () => { let u = 0; for (let i = 0; i < 12; i++) { seed = (seed * 16807) % 2147483647; u += seed / 2147483647; } return u - 6; };

  it('a still head with 1 mm noise comes out within a fraction of that; a 1 m/s hand lags < 2 cm', () => {
    const f = new InputFilter(), fr = createInputFrame();
    fr[IN_LEFT_TRACKED] = 1;
    let still = 0, lag = 0;
    for (let t = 0; t < 900; t++) {
      fr[IN_TIME] = t / 90;
      fr[IN_HEAD_POS + 1] = 1.6 + 0.001 * gauss();
      fr[IN_LEFT_POS] = t / 90; // 1 m/s
      f.apply(fr);
      if (t > 90) { still = Math.max(still, Math.abs(fr[IN_HEAD_POS + 1] - 1.6)); lag = Math.max(lag, t / 90 - fr[IN_LEFT_POS]); }
    }
    expect(still).toBeLessThan(0.0012);
    expect(lag).toBeGreaterThan(0); // it does filter
    expect(lag).toBeLessThan(0.02);
  });

  it('restarts a hand that was lost and every point after a gap; fcMin 0 leaves the frame alone', () => {
    const f = new InputFilter(), fr = createInputFrame();
    fr[IN_LEFT_TRACKED] = 1;
    for (let t = 0; t < 10; t++) { fr[IN_TIME] = t / 90; fr[IN_LEFT_POS] = 0; f.apply(fr); }
    fr[IN_LEFT_TRACKED] = 0; fr[IN_TIME] = 10 / 90; f.apply(fr);
    fr[IN_LEFT_TRACKED] = 1; fr[IN_TIME] = 11 / 90; fr[IN_LEFT_POS] = 0.5; f.apply(fr);
    expect(fr[IN_LEFT_POS]).toBe(0.5); // back where it is, not dragged from where it was lost
    fr[IN_TIME] = 12 / 90; fr[IN_HEAD_POS] = 0; f.apply(fr);
    fr[IN_TIME] = 2; fr[IN_HEAD_POS] = 1; f.apply(fr); // a 1.9 s gap
    expect(fr[IN_HEAD_POS]).toBe(1);
    const off = new InputFilter({ ...DEFAULT_INPUT_FILTER, fcMin: 0 });
    fr[IN_TIME] = 3; fr[IN_HEAD_POS] = 0.3; off.apply(fr);
    fr[IN_TIME] = 3 + 1 / 90; fr[IN_HEAD_POS] = 0.7; off.apply(fr);
    expect(fr[IN_HEAD_POS]).toBe(0.7);
  });
});
