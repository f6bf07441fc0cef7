// The recording container's shared vector: tests/vectors/tiny.cmrec (a header and one record of every
// kind: the stream vector's first frame and first event, then the solver trace) and
// tests/vectors/tiny.cmrec.expected.json (what a reader must find). Read here and by
// ingest/tests/test_recording_vector.py, an independent Python reader written from
// docs/recording-format.md. Regenerate after a deliberate format change with
//   UPDATE_RECORDING_VECTORS=1 npx vitest run tests/recording-vectors.test.ts
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { decodeRecording, encodeRecord, encodeRecording, REC, type RecordingMeta } from '../src/recording/container.ts';
import { decodeControl, decodeEngineFrame, decodeEnginePose, decodeIkFrame, encodeControl, encodeEngineFrame, encodeEnginePose, encodeIkFrame } from '../src/recording/trace.ts';
import { splitRecords } from '../src/stream/format.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';

const VECTORS = join(import.meta.dirname, 'vectors');
const META: RecordingMeta = { name: 'tiny', created: '2026-12-18T09:00:00.000Z', activity: 'boxing', database: 'boxing', duration: 0.5, streamVersion: 1, source: 'xr', app: '0.1.0' };

function build(): { file: Uint8Array; expected: unknown } {
  const stream = splitRecords(new Uint8Array(readFileSync(join(VECTORS, 'stream.bin'))));
  const input = Float64Array.from({ length: INPUT_FLOATS }, (_, i) => (i === 0 ? 12.5 : i >= 22 ? 1 : Math.fround(0.25 * i - 1.1)));
  const pose = Float32Array.from({ length: POSE_FLOATS }, (_, i) => 0.01 * i - 0.3);
  const control = { type: 'start' as const, source: { url: 'http://127.0.0.1:5173/motiondb/boxing.cmdb' }, params: { strength: 0.75 }, body: { height: 1.72, armSpan: 1.69 }, exclude: { clip: null } };
  const records: Array<[number, number, Uint8Array]> = [
    [REC.engineControl, 0, encodeControl(control)],
    [REC.streamEvent, 0.0625, stream[2]],
    [REC.engineFrame, 0.125, encodeEngineFrame(input)],
    [REC.enginePose, 0.1875, encodeEnginePose(12.5, pose, 0.5, 0.25)],
    [REC.ikFrame, 0.25, encodeIkFrame(input, pose)],
    [REC.streamFrame, 0.5, stream[0]],
  ];
  const file = encodeRecording(META, records.map(([k, t, b]) => encodeRecord(k, t, b)));
  const expected = {
    meta: META,
    records: records.map(([kind, time, b]) => ({ kind, time, length: b.length })),
    control, input: Array.from(input), pose: Array.from(pose), poseInputTime: 12.5, matchWeight: 0.5, engineMs: 0.25,
    streamFrameHex: Buffer.from(stream[0]).toString('hex'),
  };
  return { file, expected };
}

if (process.env.UPDATE_RECORDING_VECTORS) {
  const { file, expected } = build();
  writeFileSync(join(VECTORS, 'tiny.cmrec'), file);
  writeFileSync(join(VECTORS, 'tiny.cmrec.expected.json'), JSON.stringify(expected, null, 1) + '\n');
}

describe('shared vector tests/vectors/tiny.cmrec', () => {
  const bytes = new Uint8Array(readFileSync(join(VECTORS, 'tiny.cmrec')));
  const expected = JSON.parse(readFileSync(join(VECTORS, 'tiny.cmrec.expected.json'), 'utf8'));

  it('is what the writer produces now, byte for byte', () => {
    expect(Buffer.from(build().file).equals(Buffer.from(bytes))).toBe(true);
  });

  it('decodes to the expected metadata, records and trace payloads', () => {
    const d = decodeRecording(bytes);
    expect(d.truncated).toBe(false);
    expect(d.meta).toEqual(expected.meta);
    expect(d.records.map((r) => ({ kind: r.kind, time: r.time, length: r.bytes.length }))).toEqual(expected.records);
    const by = (k: number) => d.records.find((r) => r.kind === k)!;
    expect(decodeControl(by(REC.engineControl))).toEqual(expected.control);
    expect(Array.from(decodeEngineFrame(by(REC.engineFrame)))).toEqual(expected.input);
    const p = decodeEnginePose(by(REC.enginePose));
    expect([p.inputTime, p.matchWeight, p.engineMs]).toEqual([expected.poseInputTime, expected.matchWeight, expected.engineMs]);
    expect(Array.from(p.pose)).toEqual(expected.pose.map(Math.fround));
    const ik = decodeIkFrame(by(REC.ikFrame));
    expect(Array.from(ik.input)).toEqual(expected.input);
    expect(Array.from(ik.pose)).toEqual(expected.pose.map(Math.fround));
    expect(Buffer.from(by(REC.streamFrame).bytes).toString('hex')).toBe(expected.streamFrameHex);
  });
});
