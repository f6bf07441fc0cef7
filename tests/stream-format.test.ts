// The pose stream's binary format (docs/stream-format.md): round trips, the shared vectors in
// tests/vectors/stream.bin (+ stream.expected.json), the byte layout read back with the spec's literal
// offsets, and every way a record is rejected.
//
// Regenerate the vectors after a deliberate format change (and bump STREAM_VERSION):
//   UPDATE_STREAM_VECTORS=1 npx vitest run tests/stream-format.test.ts
import { describe, expect, it } from 'vitest';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IN_LEFT_TRACKED, IN_RIGHT_TRACKED, INPUT_FLOATS } from '../src/engine/types.ts';
import { createStreamFrame, EngineState, FrameFlag, roundInputToStreamPrecision, type StreamFrame } from '../src/stream/frame.ts';
import {
  decodeEvent, decodeFrame, encodeEvent, encodeFrame, FRAME_BYTES, FrameEncoder, inspectRecord, joinRecords,
  readSentAt, splitRecords, stampSentAt, StreamFormatError, type StreamEvent,
} from '../src/stream/format.ts';

const VECTORS = join(__dirname, 'vectors');

/** The vector frame: every field a distinct, recognisable value. */
function vectorFrame(): StreamFrame {
  const f = createStreamFrame();
  f.seq = 4_000_000_123; f.sentAt = 1_734_500_000_123.25;
  const inp = f.input;
  inp[0] = 3723.123456789012; // an hour into a session: needs float64
  inp.set([0.1, 1.52, -0.2, 0.0436, 0.1305, -0.0057, 0.9905], 1); // head joint, quat
  inp.set([-0.21, 1.31, -0.42, 0.1, 0.2, 0.3, 0.9273618495495703], 8); // left wrist
  inp.set([0.23, 1.29, -0.38, -0.5, 0.5, -0.5, 0.5], 15); // right wrist
  inp[IN_LEFT_TRACKED] = 1; inp[IN_RIGHT_TRACKED] = 0;
  roundInputToStreamPrecision(inp);
  for (let i = 0; i < POSE_FLOATS; i++) {
    f.coolmoves[i] = Math.fround(0.1 + 1.6 * Math.sin(i * 0.37) * (i % 3 === 1 ? 1 : 0.3));
    f.ik[i] = Math.fround(-0.9 + f.coolmoves[i] * 0.99);
  }
  f.flags = FrameFlag.CoolMovesShown | FrameFlag.IkShown | FrameFlag.Mirror | FrameFlag.Headset;
  f.engineState = EngineState.ready;
  f.matchWeight = Math.fround(0.625); f.engineMs = Math.fround(0.231); f.workerLatencyMs = Math.fround(11.5);
  return f;
}

const vectorEvents = (): StreamEvent[] => [
  { type: 'settings', seq: 7, time: 3723.5, wallMs: 1_734_500_000_500, data: { avatars: 'both', legs: true, mirror: false, strength: 0.75 } },
  { type: 'database', seq: 8, time: 3724, wallMs: 1_734_500_001_000, data: { name: 'walk-happy', kind: 'style', activity: 'walk', style: 'happy' } },
  { type: 'calibration', seq: 9, time: 3725.25, wallMs: 1_734_500_002_250, data: { height: 1.72, armSpan: 1.69 } },
];

const plain = (f: StreamFrame) => ({
  seq: f.seq, sentAt: f.sentAt, input: Array.from(f.input), coolmoves: Array.from(f.coolmoves), ik: Array.from(f.ik),
  flags: f.flags, engineState: f.engineState, matchWeight: f.matchWeight, engineMs: f.engineMs, workerLatencyMs: f.workerLatencyMs,
});

if (process.env.UPDATE_STREAM_VECTORS) {
  const f = vectorFrame();
  const records = [encodeFrame(f, 'f32'), encodeFrame(f, 'mm16'), ...vectorEvents().map(encodeEvent)];
  writeFileSync(join(VECTORS, 'stream.bin'), joinRecords(records));
  const mm = decodeFrame(records[1], createStreamFrame());
  writeFileSync(join(VECTORS, 'stream.expected.json'), JSON.stringify({
    version: 1, recordBytes: records.map((r) => r.length), frame: plain(f), frameMm16: plain(mm), events: vectorEvents(),
  }, null, 1) + '\n');
}

describe('stream frames', () => {
  it('are far under 1 KB: 632 bytes with float32 poses, 380 with int16 millimetres', () => {
    expect(FRAME_BYTES.f32).toBe(632);
    expect(FRAME_BYTES.mm16).toBe(380);
  });

  it('round-trip exactly with float32 poses (the input time in float64)', () => {
    const f = vectorFrame();
    const back = decodeFrame(encodeFrame(f), createStreamFrame());
    expect(plain(back)).toEqual(plain(f));
  });

  it('round-trip within 0.5 mm with int16 millimetres relative to the head', () => {
    const f = vectorFrame();
    const back = decodeFrame(encodeFrame(f, 'mm16'), createStreamFrame());
    expect(Array.from(back.input)).toEqual(Array.from(f.input));
    for (let i = 0; i < POSE_FLOATS; i++) {
      expect(Math.abs(back.coolmoves[i] - f.coolmoves[i])).toBeLessThanOrEqual(0.0005 + 1e-6);
      expect(Math.abs(back.ik[i] - f.ik[i])).toBeLessThanOrEqual(0.0005 + 1e-6);
    }
  });

  it('FrameEncoder reuses one buffer; stampSentAt rewrites only the sentAt field', () => {
    const enc = new FrameEncoder();
    const f = vectorFrame();
    const a = enc.encode(f), b = enc.encode(f);
    expect(a).toBe(b);
    const before = a.slice();
    stampSentAt(a, 42.5);
    expect(readSentAt(a)).toBe(42.5);
    enc.stamp(43.25);
    expect(readSentAt(a)).toBe(43.25);
    stampSentAt(a, 42.5);
    let changed = 0;
    for (let i = 0; i < a.length; i++) if (a[i] !== before[i]) changed++;
    expect(changed).toBeGreaterThan(0);
    for (let i = 0; i < a.length; i++) if (i < 12 || i >= 20) expect(a[i]).toBe(before[i]);
  });
});

describe('stream events', () => {
  it('round-trip with their JSON payload', () => {
    for (const e of vectorEvents()) expect(decodeEvent(encodeEvent(e))).toEqual(e);
  });

  it('refuse an unknown type and an oversized payload', () => {
    expect(() => encodeEvent({ ...vectorEvents()[0], type: 'nope' as never })).toThrow(/unknown event type/);
    expect(() => encodeEvent({ ...vectorEvents()[0], data: { s: 'x'.repeat(20000) } })).toThrow(/exceeds 16384/);
  });
});

describe('shared vectors (tests/vectors/stream.bin)', () => {
  const bin = new Uint8Array(readFileSync(join(VECTORS, 'stream.bin')));
  const expected = JSON.parse(readFileSync(join(VECTORS, 'stream.expected.json'), 'utf8'));

  it('this encoder writes the committed bytes', () => {
    const f = vectorFrame();
    expect(joinRecords([encodeFrame(f, 'f32'), encodeFrame(f, 'mm16'), ...vectorEvents().map(encodeEvent)])).toEqual(bin);
  });

  it('decode to the expected values', () => {
    const recs = splitRecords(bin);
    expect(recs.map((r) => r.length)).toEqual(expected.recordBytes);
    expect(plain(decodeFrame(recs[0], createStreamFrame()))).toEqual(expected.frame);
    expect(plain(decodeFrame(recs[1], createStreamFrame()))).toEqual(expected.frameMm16);
    expect(recs.slice(2).map(decodeEvent)).toEqual(expected.events);
  });

  it('match the spec\'s byte layout (literal offsets from docs/stream-format.md, not the module\'s constants)', () => {
    const [f32, mm, ev] = splitRecords(bin);
    const dv = new DataView(f32.buffer, f32.byteOffset, f32.byteLength);
    const e = expected.frame;
    expect([f32[0], f32[1], f32[2], f32[3]]).toEqual([0x43, 0x53, 1, 1]);
    expect(dv.getUint16(4, true)).toBe(632);
    expect(dv.getUint16(6, true)).toBe(1 | 2 | 8 | 16 | 32); // shown, shown, mirror, headset, left tracked
    expect(dv.getUint32(8, true)).toBe(e.seq);
    expect(dv.getFloat64(12, true)).toBe(e.sentAt);
    expect(dv.getFloat64(20, true)).toBe(e.input[0]);
    for (let k = 0; k < 7; k++) {
      expect(dv.getFloat32(28 + 4 * k, true)).toBe(e.input[1 + k]);
      expect(dv.getFloat32(56 + 4 * k, true)).toBe(e.input[8 + k]);
      expect(dv.getFloat32(84 + 4 * k, true)).toBe(e.input[15 + k]);
    }
    expect(dv.getUint8(112)).toBe(2);
    expect(dv.getFloat32(116, true)).toBe(e.matchWeight);
    expect(dv.getFloat32(120, true)).toBe(e.engineMs);
    expect(dv.getFloat32(124, true)).toBe(e.workerLatencyMs);
    expect(dv.getFloat32(128, true)).toBe(e.coolmoves[0]);
    expect(dv.getFloat32(128 + 4 * 62, true)).toBe(e.coolmoves[62]);
    expect(dv.getFloat32(128 + 4 * 63, true)).toBe(e.ik[0]);
    const dm = new DataView(mm.buffer, mm.byteOffset, mm.byteLength);
    expect(dm.getUint16(4, true)).toBe(380);
    expect(dm.getUint16(6, true) & 128).toBe(128);
    expect(dm.getInt16(128, true)).toBe(Math.round((e.coolmoves[0] - e.input[1]) * 1000));
    expect(dm.getInt16(128 + 2 * 63 + 2, true)).toBe(Math.round((e.ik[1] - e.input[2]) * 1000));
    const de = new DataView(ev.buffer, ev.byteOffset, ev.byteLength);
    expect([ev[3], de.getUint16(6, true), de.getUint32(8, true), de.getFloat64(12, true), de.getFloat64(20, true)]).toEqual([2, 2, 7, 3723.5, 1_734_500_000_500]);
    expect(JSON.parse(new TextDecoder().decode(ev.subarray(30, 30 + de.getUint16(28, true))))).toEqual(expected.events[0].data);
  });
});

describe('malformed records', () => {
  const good = encodeFrame(vectorFrame());
  const bad = (edit: (b: Uint8Array) => Uint8Array | void): Uint8Array => { const b = good.slice(); return edit(b) ?? b; };
  const cases: Array<[string, Uint8Array]> = [
    ['short', good.subarray(0, 5)],
    ['bad-magic', bad((b) => { b[0] = 0x47; })],
    ['bad-version', bad((b) => { b[2] = 2; })],
    ['bad-kind', bad((b) => { b[3] = 9; })],
    ['bad-length', bad((b) => { b[4] = 0; b[5] = 1; })],
    ['bad-length', good.subarray(0, 600)],
    ['bad-flags', bad((b) => { b[7] = 1; })],
    // mm16 flag on a float32-sized record: the length no longer fits the encoding
    ['bad-length', bad((b) => { b[6] |= 128; })],
  ];
  it.each(cases)('%s is rejected by inspectRecord and decodeFrame', (code, bytes) => {
    expect(inspectRecord(bytes)).toBe(code);
    expect(() => decodeFrame(bytes, createStreamFrame())).toThrow(StreamFormatError);
  });

  it('an event whose payload is not JSON, or not an object, is rejected with a named error', () => {
    const ev = encodeEvent(vectorEvents()[0]);
    const broken = ev.slice(); broken[30] = 0x7b; broken[31] = 0x7b; // "{{…"
    expect(() => decodeEvent(broken)).toThrow(/not UTF-8 JSON/);
    const arr = encodeEvent({ ...vectorEvents()[0], data: [] as never });
    expect(() => decodeEvent(arr)).toThrow(/not a JSON object/);
    const lying = ev.slice(); lying[28] += 1; // payload length disagrees with the record length
    expect(inspectRecord(lying)).toBe('bad-length');
  });

  it('a frame is not an event and vice versa', () => {
    expect(() => decodeEvent(good)).toThrow(/not an event/);
    expect(() => decodeFrame(encodeEvent(vectorEvents()[0]), createStreamFrame())).toThrow(/not a frame/);
  });

  it('splitRecords names the offset of a truncated record', () => {
    const two = joinRecords([good, good]);
    expect(splitRecords(two)).toHaveLength(2);
    expect(() => splitRecords(two.subarray(0, 632 + 300))).toThrow(/offset 632/);
  });

  it('the input frame keeps its size (24 numbers) through the stream', () => {
    expect(createStreamFrame().input.length).toBe(INPUT_FLOATS);
  });
});
