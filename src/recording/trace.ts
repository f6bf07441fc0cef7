// The solver trace: what the two solvers were given and what they answered while a recording ran, so an
// offline re-run (eval/recording.ts) can feed a Node engine exactly the sequence the Worker saw and compare
// bit for bit. The pose stream carries what was drawn (the Worker's pose after the arm re-solve, sampled per
// render frame); it cannot say which input frames the Worker actually solved — the page keeps at most two
// frames in flight, or shares only the newest through memory, so the Worker skips frames — nor what it
// answered. So the engine's part is written by the Worker itself (TraceWriter, engine.worker.ts), in the
// order it handled its messages and frames, and sent to the page in batches; the page's IK is traced on the
// page (traced-solver.ts). Payload layouts: docs/recording-format.md. Pure TypeScript.
import { INPUT_FLOATS, IN_TIME, type BodyCalibration } from '../engine/types.ts';
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { REC, RecordBuffer, type RecordingRecord } from './container.ts';

/** Where the Worker's source came from: one database, Auto over these activity databases, or none yet. */
export type TraceSource = { url: string } | { auto: Array<{ name: string; url: string }> } | null;

/** The Worker's control messages as it handled them (protocol.ts), plus the trace's own markers. */
export type EngineControl =
  /**
   * Tracing started in this Worker, whose source came from `source` and has this configuration; a new
   * Worker (the page replaced a crashed one) starts with nothing.
   */
  | { type: 'start'; source: TraceSource; params: Record<string, unknown>; body: BodyCalibration | null; exclude: { clip: number | null; from?: number; to?: number } }
  /** A load finished: a source from `source` took over (engine/host.ts useDatabase / useAuto). */
  | { type: 'loaded'; source: TraceSource }
  | { type: 'params'; params: Record<string, unknown> }
  | { type: 'body'; body: BodyCalibration }
  | { type: 'exclude'; clip: number | null; from?: number; to?: number }
  | { type: 'reset' }
  /** The Worker built one more deferred search tree here (EngineHost.upgradeNext). */
  | { type: 'upgrade' }
  /** The page's IK solver (the white avatar): reset, and its body. */
  | { type: 'ik-reset' }
  | { type: 'ik-body'; body: BodyCalibration };

/** Where the page's tracing reports (the recorder implements it). */
export interface SolverTraceSink {
  /** An IK control (ik-reset, ik-body). */
  traceControl(c: EngineControl): void;
  /** A frame the page's IK solved, with its output. */
  ikFrame(input: Float64Array, pose: Float32Array): void;
  /** A batch of the Worker's trace records (TraceWriter), their times absolute (ms since 1970, performance.timeOrigin based). */
  engineTrace(records: Uint8Array): void;
}

export const ENGINE_FRAME_BYTES = 8 * INPUT_FLOATS;
export const ENGINE_POSE_BYTES = 16 + 4 * POSE_FLOATS;
export const IK_FRAME_BYTES = 8 * INPUT_FLOATS + 4 * POSE_FLOATS;

export function encodeControl(c: EngineControl): Uint8Array { return new TextEncoder().encode(JSON.stringify(c)); }

/** The encoders write into `out` (a caller's scratch, with `v` a DataView over it: no allocation per frame). */
export function encodeEngineFrame(input: Float64Array, out = new Uint8Array(ENGINE_FRAME_BYTES), v = new DataView(out.buffer, out.byteOffset, ENGINE_FRAME_BYTES)): Uint8Array {
  for (let i = 0; i < INPUT_FLOATS; i++) v.setFloat64(8 * i, input[i], true);
  return out;
}

export function encodeEnginePose(inputTime: number, pose: Float32Array, matchWeight: number, engineMs: number, out = new Uint8Array(ENGINE_POSE_BYTES),
  v = new DataView(out.buffer, out.byteOffset, ENGINE_POSE_BYTES)): Uint8Array {
  v.setFloat64(0, inputTime, true);
  v.setFloat32(8, matchWeight, true);
  v.setFloat32(12, engineMs, true);
  for (let i = 0; i < POSE_FLOATS; i++) v.setFloat32(16 + 4 * i, pose[i], true);
  return out;
}

export function encodeIkFrame(input: Float64Array, pose: Float32Array, out = new Uint8Array(IK_FRAME_BYTES), v = new DataView(out.buffer, out.byteOffset, IK_FRAME_BYTES)): Uint8Array {
  for (let i = 0; i < INPUT_FLOATS; i++) v.setFloat64(8 * i, input[i], true);
  for (let i = 0; i < POSE_FLOATS; i++) v.setFloat32(8 * INPUT_FLOATS + 4 * i, pose[i], true);
  return out;
}

/**
 * The Worker's side: appends the engine's trace records to a growing buffer, stamped with absolute time
 * (performance.timeOrigin + now, ms: comparable across the Worker's and the page's clocks); take() hands
 * the batch over. Appends allocate only when the buffer has to grow.
 */
export class TraceWriter {
  private readonly records = new RecordBuffer(32 * 1024);
  private readonly frameBytes = new Uint8Array(ENGINE_FRAME_BYTES);
  private readonly frameView = new DataView(this.frameBytes.buffer);
  private readonly poseBytes = new Uint8Array(ENGINE_POSE_BYTES);
  private readonly poseView = new DataView(this.poseBytes.buffer);
  constructor(private readonly clock: () => number = () => performance.timeOrigin + performance.now()) {}

  get size(): number { return this.records.size; }

  control(c: EngineControl): void { this.append(REC.engineControl, encodeControl(c)); }
  frame(input: Float64Array): void { this.append(REC.engineFrame, encodeEngineFrame(input, this.frameBytes, this.frameView)); }
  pose(inputTime: number, pose: Float32Array, matchWeight: number, engineMs: number): void {
    this.append(REC.enginePose, encodeEnginePose(inputTime, pose, matchWeight, engineMs, this.poseBytes, this.poseView));
  }

  /** The records since the last take (a copy; null when none). */
  take(): Uint8Array | null { return this.records.size ? this.records.take() : null; }

  private append(kind: number, payload: Uint8Array): void { this.records.append(kind, this.clock(), payload); }
}

function need(r: RecordingRecord, n: number, what: string): DataView {
  if (r.bytes.length !== n) throw new Error(`${what} record at t=${r.time.toFixed(3)} s has ${r.bytes.length} bytes, want ${n}`);
  return new DataView(r.bytes.buffer, r.bytes.byteOffset, n);
}

export function decodeControl(r: RecordingRecord): EngineControl {
  const c = JSON.parse(new TextDecoder().decode(r.bytes)) as EngineControl;
  if (!c || typeof c.type !== 'string') throw new Error(`engine control record at t=${r.time.toFixed(3)} s has no type`);
  return c;
}

export function decodeEngineFrame(r: RecordingRecord, out: Float64Array = new Float64Array(INPUT_FLOATS)): Float64Array {
  const v = need(r, ENGINE_FRAME_BYTES, 'engine frame');
  for (let i = 0; i < INPUT_FLOATS; i++) out[i] = v.getFloat64(8 * i, true);
  return out;
}

export function decodeEnginePose(r: RecordingRecord, pose: Float32Array = new Float32Array(POSE_FLOATS)): { inputTime: number; matchWeight: number; engineMs: number; pose: Float32Array } {
  const v = need(r, ENGINE_POSE_BYTES, 'engine pose');
  for (let i = 0; i < POSE_FLOATS; i++) pose[i] = v.getFloat32(16 + 4 * i, true);
  return { inputTime: v.getFloat64(0, true), matchWeight: v.getFloat32(8, true), engineMs: v.getFloat32(12, true), pose };
}

export function decodeIkFrame(r: RecordingRecord, input: Float64Array = new Float64Array(INPUT_FLOATS), pose: Float32Array = new Float32Array(POSE_FLOATS)): { input: Float64Array; pose: Float32Array } {
  const v = need(r, IK_FRAME_BYTES, 'IK frame');
  for (let i = 0; i < INPUT_FLOATS; i++) input[i] = v.getFloat64(8 * i, true);
  for (let i = 0; i < POSE_FLOATS; i++) pose[i] = v.getFloat32(8 * INPUT_FLOATS + 4 * i, true);
  return { input, pose };
}

/** The trace of a recording, decoded into flat arrays (frames × INPUT_FLOATS / POSE_FLOATS). */
export interface SolverTrace {
  /** Engine controls and frames in the order the Worker got them: `frame` indexes engineInputs. */
  engineSteps: Array<{ control: EngineControl } | { frame: number }>;
  engineInputs: Float64Array;
  /** The Worker's answers, in arrival order. */
  answers: { inputTime: Float64Array; matchWeight: Float32Array; engineMs: Float32Array; poses: Float32Array; count: number };
  ikSteps: Array<{ control: EngineControl } | { frame: number }>;
  ikInputs: Float64Array;
  ikPoses: Float32Array;
}

export function readTrace(records: readonly RecordingRecord[]): SolverTrace {
  let nE = 0, nA = 0, nI = 0;
  for (const r of records) {
    if (r.kind === REC.engineFrame) nE++; else if (r.kind === REC.enginePose) nA++; else if (r.kind === REC.ikFrame) nI++;
  }
  const t: SolverTrace = {
    engineSteps: [], engineInputs: new Float64Array(nE * INPUT_FLOATS),
    answers: { inputTime: new Float64Array(nA), matchWeight: new Float32Array(nA), engineMs: new Float32Array(nA), poses: new Float32Array(nA * POSE_FLOATS), count: nA },
    ikSteps: [], ikInputs: new Float64Array(nI * INPUT_FLOATS), ikPoses: new Float32Array(nI * POSE_FLOATS),
  };
  let e = 0, a = 0, k = 0;
  for (const r of records) {
    switch (r.kind) {
      case REC.engineControl: {
        const c = decodeControl(r);
        (c.type === 'ik-reset' || c.type === 'ik-body' ? t.ikSteps : t.engineSteps).push({ control: c });
        break;
      }
      case REC.engineFrame:
        decodeEngineFrame(r, t.engineInputs.subarray(e * INPUT_FLOATS, (e + 1) * INPUT_FLOATS));
        t.engineSteps.push({ frame: e++ });
        break;
      case REC.enginePose: {
        const d = decodeEnginePose(r, t.answers.poses.subarray(a * POSE_FLOATS, (a + 1) * POSE_FLOATS));
        t.answers.inputTime[a] = d.inputTime; t.answers.matchWeight[a] = d.matchWeight; t.answers.engineMs[a] = d.engineMs;
        a++;
        break;
      }
      case REC.ikFrame:
        decodeIkFrame(r, t.ikInputs.subarray(k * INPUT_FLOATS, (k + 1) * INPUT_FLOATS), t.ikPoses.subarray(k * POSE_FLOATS, (k + 1) * POSE_FLOATS));
        t.ikSteps.push({ frame: k++ });
        break;
    }
  }
  return t;
}

/** IN_TIME of engine input frame i. */
export function engineInputTime(t: SolverTrace, i: number): number { return t.engineInputs[i * INPUT_FLOATS + IN_TIME]; }
