// The spectator's interpolation buffer: frames arriving unevenly are drawn evenly, ~100 ms late.
import { describe, expect, it } from 'vitest';
import { InterpolationBuffer } from '../src/stream/interpolate.ts';
import { createStreamFrame, FrameFlag, type StreamFrame } from '../src/stream/frame.ts';
import { J } from '../src/engine/skeleton.ts';

/** Frame k of a sender at 90 Hz whose right wrist moves along x at 1 m/s. */
function senderFrame(k: number, out = createStreamFrame()): StreamFrame {
  const t = k / 90;
  out.seq = k; out.input[0] = 100 + t; out.input[15] = t; out.input[23] = 1; out.input[22] = 1;
  out.coolmoves[3 * J.rightHand] = t; out.ik[3 * J.rightHand] = t;
  out.flags = FrameFlag.CoolMovesShown | FrameFlag.IkShown;
  return out;
}

/** Arrivals: 15 ms base delay plus bunching (every third frame held back and delivered with the next). */
const arrival = (k: number): number => (100 + k / 90) * 1000 + 15 + (k % 3 === 0 ? 18 : 0) + (k % 7) * 1.5;

function run(interpolate: boolean): number[] {
  const buf = new InterpolationBuffer();
  const f = createStreamFrame(), out = createStreamFrame();
  const shown: number[] = [];
  let k = 0;
  const latest = createStreamFrame();
  for (let now = arrival(0); now < arrival(0) + 3000; now += 1000 / 72) { // a 72 Hz display
    while (arrival(k) <= now) { buf.push(senderFrame(k, f), arrival(k)); senderFrame(k, latest); k++; }
    if (interpolate) { buf.sample(now, out); shown.push(out.coolmoves[3 * J.rightHand]); } else shown.push(latest.coolmoves[3 * J.rightHand]);
  }
  return shown.slice(30);
}

const steps = (xs: number[]) => xs.slice(1).map((x, i) => x - xs[i]);

describe('interpolation buffer', () => {
  it('draws uneven arrivals as even motion, ~100 ms behind the fastest delivery', () => {
    const smooth = steps(run(true)), raw = steps(run(false));
    const spread = (d: number[]) => Math.max(...d) - Math.min(...d);
    const ideal = 1 / 72; // metres per display frame at 1 m/s
    for (const d of smooth) expect(d).toBeCloseTo(ideal, 6);
    // Without the buffer the same arrivals stutter: steps from 0 to several frames' worth.
    expect(spread(raw)).toBeGreaterThan(2 * ideal);
    const buf = new InterpolationBuffer();
    for (let k = 0; k < 60; k++) buf.push(senderFrame(k), arrival(k));
    const out = createStreamFrame();
    buf.sample(arrival(59), out);
    expect(buf.behindMs).toBeGreaterThan(95);
    expect(buf.behindMs).toBeLessThan(125);
  });

  it('restarts on a jump of the sender\'s clock (a new session or clip) and drops out-of-order frames', () => {
    const buf = new InterpolationBuffer();
    for (let k = 0; k < 20; k++) buf.push(senderFrame(k), arrival(k));
    buf.push(senderFrame(5), arrival(21));
    expect(buf.outOfOrder).toBe(1);
    expect(buf.size).toBe(20);
    const f = senderFrame(0); f.input[0] = 3; // the clock went back 97 s
    buf.push(f, arrival(22));
    expect(buf.size).toBe(1);
    const out = createStreamFrame();
    expect(buf.sample(arrival(22), out)).toBe(true);
    expect(out.input[0]).toBe(3);
  });

  it('an empty buffer shows nothing; a hidden CoolMoves pose is not blended into a shown one', () => {
    const buf = new InterpolationBuffer(), out = createStreamFrame();
    expect(buf.sample(0, out)).toBe(false);
    const a = senderFrame(0); a.flags = FrameFlag.IkShown; a.coolmoves[3 * J.rightHand] = 99;
    buf.push(a, 0); buf.push(senderFrame(9), 100);
    buf.sample(150, out); // halfway between the two (both arrived 100 s before their sender time + delay)
    expect(out.ik[3 * J.rightHand]).toBeCloseTo(0.05, 6);
    expect(out.coolmoves[3 * J.rightHand]).toBe(senderFrame(9).coolmoves[3 * J.rightHand]);
  });
});
