// The recording container (docs/recording-format.md), the recorder's chunking, and the offline re-run
// (eval/recording.ts): a session simulated in Node — the engine answering only some frames, as the Worker
// does when two are in flight, parameters changed mid-way — re-runs to the recorded poses bit for bit, and
// the comparison does notice a changed parameter or a corrupted answer.
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import {
  decodeRecording, encodeRecord, encodeRecording, HEADER_BYTES, REC, RecordingFormatError, type RecordingMeta,
} from '../src/recording/container.ts';
import { FLUSH_MS, Recorder, type ChunkStore } from '../src/recording/recorder.ts';
import type { RecordingProgress, StoredRecording } from '../src/recording/store.ts';
import { decodeEnginePose, ENGINE_POSE_BYTES, readTrace, TraceWriter } from '../src/recording/trace.ts';
import { TracedSolver } from '../src/recording/traced-solver.ts';
import { EngineHost } from '../src/engine/host.ts';
import { IkSolver } from '../src/engine/ik/index.ts';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { clipInputFrame } from '../src/engine/replay.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';
import { readFileSync } from 'node:fs';
import { evaluateRecording } from '../eval/recording.ts';
import { main as evalMain } from '../eval/cli.ts';

const MOTIONDB = join(import.meta.dirname, '..', 'public', 'motiondb');
const META: RecordingMeta = { name: 'test', created: '2026-12-18T09:00:00.000Z', activity: 'boxing', database: 'boxing', duration: 0, streamVersion: 1, source: 'desktop', app: '0.1.0' };
const tmp = mkdtempSync(join(tmpdir(), 'rec-test-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

/** An in-memory store with the recorder's interface (the page's is IndexedDB, tested end to end). */
class MemoryStore implements ChunkStore {
  row: StoredRecording | null = null;
  chunks: Uint8Array[] = [];
  async create(meta: RecordingMeta): Promise<StoredRecording> {
    this.row = { ...meta, id: 'r1', frames: 0, bytes: 0, chunks: 0, finished: false };
    return this.row;
  }
  async appendChunk(bytes: Uint8Array, p: RecordingProgress): Promise<void> {
    if (bytes.length) { expect(p.chunks - 1).toBe(this.chunks.length); this.chunks.push(bytes); }
    Object.assign(this.row!, p);
  }
  file(): Uint8Array { return encodeRecording({ ...META, duration: this.row!.duration }, this.chunks); }
}

describe('recording container', () => {
  it('round-trips records and metadata, and reports a cut-off last record without reading it', () => {
    const a = encodeRecord(REC.streamFrame, 0.5, Uint8Array.of(1, 2, 3));
    const b = encodeRecord(REC.streamEvent, 1.25, new TextEncoder().encode('{"x":1}'));
    const file = encodeRecording(META, [a, b]);
    const d = decodeRecording(file);
    expect(d.meta).toEqual(META);
    expect(d.truncated).toBe(false);
    expect(d.records.map((r) => [r.kind, r.time, Array.from(r.bytes)])).toEqual([[1, 0.5, [1, 2, 3]], [2, 1.25, Array.from(b.subarray(16))]]);
    const cut = decodeRecording(file.subarray(0, file.length - 2));
    expect(cut.truncated).toBe(true);
    expect(cut.records.length).toBe(1);
  });

  it('refuses a bad magic, an unknown version, an unknown record kind and an oversized record', () => {
    const file = encodeRecording(META, [encodeRecord(REC.streamFrame, 0, Uint8Array.of(9))]);
    const bad = (edit: (f: Uint8Array, v: DataView) => void, re: RegExp) => {
      const f = file.slice(), v = new DataView(f.buffer);
      edit(f, v);
      expect(() => decodeRecording(f)).toThrow(RecordingFormatError);
      expect(() => decodeRecording(f)).toThrow(re);
    };
    const body = file.length - 17;
    bad((f) => { f[0] = 88; }, /magic/);
    bad((_f, v) => v.setUint16(4, 99, true), /version 99/);
    bad((f) => { f[body] = 77; }, /kind 77/);
    bad((_f, v) => v.setUint32(body + 12, 5 << 20, true), /bytes/);
    expect(() => decodeRecording(file.subarray(0, HEADER_BYTES - 1))).toThrow(/shorter/);
  });
});

describe('recorder', () => {
  it('commits a chunk once it is FLUSH_MS old, from the append itself (no timer needed)', async () => {
    let now = 0;
    const store = new MemoryStore();
    const rec = await Recorder.start(store, META, () => now);
    for (let i = 0; i < 10; i++) { now = i * 100; rec.streamFrame(Uint8Array.of(i)); }
    await Promise.resolve(); await new Promise((r) => setTimeout(r, 0));
    // The chunks begun at 0 and 400 ms were committed by the appends at 300 and 700 ms; 800 and 900 wait.
    expect(FLUSH_MS).toBe(250);
    expect(store.chunks.length).toBe(2);
    const crashed = decodeRecording(store.file());
    expect(crashed.records.map((r) => r.bytes[0])).toEqual([0, 1, 2, 3, 4, 5, 6, 7]);
    expect(store.row!.frames).toBe(8);
    expect(store.row!.duration).toBeCloseTo(0.7, 9);
    now = 1000; rec.streamFrame(Uint8Array.of(99));
    await rec.stop();
    const done = decodeRecording(store.file());
    expect(done.records.length).toBe(11);
    expect(done.records[10].time).toBe(1);
    expect(store.row!.finished).toBe(true);
    expect(store.row!.duration).toBe(1);
  });
});

describe('eval --recording (offline re-run)', () => {
  const db = readMotionDatabase(new Uint8Array(readFileSync(join(MOTIONDB, 'boxing.cmdb'))));
  const basketball = readMotionDatabase(new Uint8Array(readFileSync(join(MOTIONDB, 'basketball.cmdb'))));

  /**
   * A session as the app runs it: the IK solves every frame on the page; the Worker solves only some of
   * them (here two of every three: the rest were dropped or overwritten before it woke) and writes its
   * trace with the real TraceWriter, handed over in batches as engine.worker.ts does; a parameter changes
   * mid-way and the database switched (a warmed, crossfaded take-over). Everything goes through the real
   * recorder.
   */
  async function simulate(frames: number): Promise<string> {
    const store = new MemoryStore();
    let now = 0;
    const rec = await Recorder.start(store, META, () => now, 0);
    const trace = new TraceWriter(() => now);
    const url = 'http://127.0.0.1:5173/motiondb/boxing.cmdb';
    // The Worker's state machine (engine/host.ts), as engine.worker.ts runs it.
    const worker = new EngineHost();
    worker.setParams({ strength: 0.8 });
    // Frames solved before recording started: the trace must not depend on them.
    const input = new Float64Array(INPUT_FLOATS), pose = new Float32Array(POSE_FLOATS), ikPose = new Float32Array(POSE_FLOATS);
    const ik = new TracedSolver(new IkSolver());
    ik.setBody({ height: 1.75, armSpan: 0 });
    worker.setBody({ height: 1.75, armSpan: 0 });
    worker.useDatabase(db);
    for (let f = 0; f < 30; f++) { clipInputFrame(db, 0, f, input); worker.solve(input, pose); ik.solve(input, ikPose); }
    trace.control({ type: 'start', source: { url }, params: { strength: 0.8 }, body: { height: 1.75, armSpan: 0 }, exclude: { clip: null } });
    trace.control({ type: 'reset' }); worker.reset();
    ik.startTrace(rec);
    for (let f = 30; f < 30 + frames; f++) {
      now = f * 11;
      clipInputFrame(db, 0, f, input);
      ik.solve(input, ikPose);
      // The Worker builds its deferred search trees between frames, one hand at a time.
      if (f === 50 || f === 51) { if (worker.upgradeNext()) trace.control({ type: 'upgrade' }); }
      if (f === 90) { trace.control({ type: 'params', params: { strength: 0.4 } }); worker.setParams({ strength: 0.4 }); }
      // A database switch mid-recording: the new engine is warmed on the last second and crossfaded in.
      if (f === 110) { worker.useDatabase(basketball); trace.control({ type: 'loaded', source: { url: 'http://127.0.0.1:5173/motiondb/basketball.cmdb' } }); }
      if (f % 3 === 2) continue; // never reached the Worker
      trace.frame(input);
      worker.solve(input, pose);
      trace.pose(input[0], pose, worker.matchWeight, 0.2);
      if (f % 9 === 0) rec.engineTrace(trace.take()!); // a batch every ~100 ms
    }
    const last = trace.take();
    if (last) rec.engineTrace(last);
    await rec.stop();
    const file = join(tmp, `sim-${frames}.cmrec`);
    writeFileSync(file, store.file());
    return file;
  }

  it('re-computes the recorded CoolMoves and IK poses bit for bit, and reports the measures', async () => {
    const file = await simulate(150);
    const r = evaluateRecording(file, { motiondb: MOTIONDB });
    expect(r.database).toBe('basketball'); // the last one loaded
    expect(r.coolmoves.recordedVsRecomputed).toEqual({ compared: 100, unmatched: 0, differing: 0, maxAbs: 0 });
    expect(r.ik.recordedVsRecomputed).toEqual({ compared: 150, unmatched: 0, differing: 0, maxAbs: 0 });
    for (const s of [r.coolmoves, r.ik]) {
      expect(s.jitter).toBeGreaterThan(0);
      expect(s.handErrorMeanCm).toBeGreaterThanOrEqual(0);
      expect(s.handErrorMaxCm).toBeLessThan(20);
      expect(s.frameMsMedian).toBeGreaterThan(0);
    }
    expect(r.coolmoves.recordedEngineMsMedian).toBeCloseTo(0.2, 5);
  });

  it('notices other parameters, and a corrupted answer', async () => {
    const file = await simulate(120);
    const other = evaluateRecording(file, { motiondb: MOTIONDB, params: { strength: 1 } });
    expect(other.coolmoves.recordedVsRecomputed.differing).toBeGreaterThan(50);
    expect(other.ik.recordedVsRecomputed.differing).toBe(0); // the IK has no accentuation parameters

    const bytes = new Uint8Array(readFileSync(file));
    const d = decodeRecording(bytes);
    const answer = d.records.filter((r) => r.kind === REC.enginePose)[40];
    expect(answer.bytes.length).toBe(ENGINE_POSE_BYTES);
    const p = decodeEnginePose(answer);
    new DataView(answer.bytes.buffer, answer.bytes.byteOffset).setFloat32(16 + 4 * 30, p.pose[30] + 1e-4, true);
    const corrupted = join(tmp, 'corrupted.cmrec');
    writeFileSync(corrupted, bytes);
    const c = evaluateRecording(corrupted, { motiondb: MOTIONDB });
    expect(c.coolmoves.recordedVsRecomputed.differing).toBe(1);
    // The CLI (npm run eval -- --recording FILE --expect-identical): exit 0 on the good file, 1 on this one.
    expect(evalMain(['--recording', file, '--expect-identical'])).toBe(0);
    expect(evalMain(['--recording', corrupted, '--expect-identical'])).toBe(1);
    expect(c.coolmoves.recordedVsRecomputed.maxAbs).toBeGreaterThan(5e-5);
    expect(readTrace(d.records).answers.count).toBe(80);
  });
});
