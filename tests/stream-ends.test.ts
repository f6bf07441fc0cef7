// The app's two ends of the stream, without a browser: StreamSink encodes a frame once for all its
// transports, only for those that want it, stamped on each transport's clock; StreamReceiver decodes,
// counts what it cannot read, keeps the latest event per type, and measures delivery latency.
import { describe, expect, it } from 'vitest';
import { StreamSink, type StreamTransport } from '../src/app/stream-out.ts';
import { StreamReceiver } from '../src/app/stream-in.ts';
import { createStreamFrame } from '../src/stream/frame.ts';
import { decodeEvent, decodeFrame, encodeEvent, encodeFrame, readSentAt } from '../src/stream/format.ts';

class FakeTransport implements StreamTransport {
  frames: Uint8Array[] = [];
  events: Uint8Array[] = [];
  constructor(public wants: boolean, private readonly offset: number) {}
  wantsFrame(): boolean { return this.wants; }
  clock(now: number): number { return now + this.offset; }
  sendFrame(b: Uint8Array): void { this.frames.push(b.slice()); }
  sendEvent(b: Uint8Array): void { this.events.push(b); }
}

const ctx = (now: number) => ({ now, dt: 0, timeMs: now, xrFrame: undefined });

describe('StreamSink', () => {
  it('encodes once, sends to the transports that want a frame, each stamped on its own clock', () => {
    const a = new FakeTransport(true, 1000), b = new FakeTransport(false, 0), c = new FakeTransport(true, -5);
    const sink = new StreamSink([a, b, c]);
    const f = createStreamFrame(); f.seq = 7;
    sink.consume(f, ctx(50));
    expect(sink.frames).toBe(1);
    expect(b.frames).toHaveLength(0);
    expect(readSentAt(a.frames[0])).toBe(1050);
    expect(readSentAt(c.frames[0])).toBe(45);
    expect(decodeFrame(c.frames[0], createStreamFrame()).seq).toBe(7);
    a.wants = false; c.wants = false;
    sink.consume(f, ctx(60));
    expect(sink.frames).toBe(1); // nobody wanted it: not even encoded
  });

  it('events go to every transport', () => {
    const a = new FakeTransport(false, 0), b = new FakeTransport(true, 0);
    new StreamSink([a, b]).event({ type: 'note', seq: 1, time: 2, wallMs: 3, data: { text: 'hi' } });
    expect(decodeEvent(a.events[0]).data).toEqual({ text: 'hi' });
    expect(b.events).toHaveLength(1);
  });
});

describe('StreamReceiver', () => {
  it('decodes frames into its buffer, measures latency on the shared clock, keeps the latest event per type', () => {
    let clockOffset = 500;
    const r = new StreamReceiver((now) => now + clockOffset);
    const seen: string[] = [];
    r.onEvent = (e) => seen.push(String(e.data.name));
    for (let k = 0; k < 10; k++) {
      const f = createStreamFrame(); f.seq = k; f.input[0] = k / 90; f.sentAt = 500 + k * 11; // sent at local k·11 ms
      r.receive(encodeFrame(f), k * 11 + 4 + (k % 2) * 2); // 4 or 6 ms in flight
    }
    expect(r.frames).toBe(10);
    expect(r.latest.seq).toBe(9);
    expect(r.latencyMs).toBe(5); // the median of five 4s and five 6s
    expect(r.buffer.size).toBe(10);
    for (const name of ['boxing', 'running']) r.receive(encodeEvent({ type: 'database', seq: 1, time: 0, wallMs: 0, data: { name } }));
    expect(r.events.get('database')?.data.name).toBe('running');
    expect(seen).toEqual(['boxing', 'running']);
    clockOffset = 0;
  });

  it('counts and drops what is not a record; a quiet sender is not drawn', () => {
    const r = new StreamReceiver();
    r.receive(new Uint8Array([1, 2, 3]));
    const bad = encodeFrame(createStreamFrame()); bad[2] = 7;
    r.receive(bad);
    const badEvent = encodeEvent({ type: 'note', seq: 1, time: 0, wallMs: 0, data: {} }); badEvent[30] = 0xff;
    r.receive(badEvent);
    expect(r.malformed).toBe(3);
    expect(r.frames).toBe(0);
    const out = createStreamFrame();
    expect(r.next(ctx(0), out)).toBe(false);
    r.receive(encodeFrame(createStreamFrame()), 1000);
    expect(r.next(ctx(1010), out)).toBe(true);
    expect(r.next(ctx(2500), out)).toBe(false); // nothing for 1.5 s
  });
});
