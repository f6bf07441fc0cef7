// The recorder: a sink for the pose stream's encoded frames and events and for the solver trace. Records
// are appended to an in-memory chunk as they arrive and the chunk is committed to IndexedDB once it is
// FLUSH_MS old — checked on every append, so a page too busy to run its timers still commits — and by a
// timer (a page that draws nothing) and when the page is hidden. A crash or a closed tab loses at most
// FLUSH_MS, one frame and one commit: under the one second allowed. Nothing here waits on the render
// loop: flushes are chained promises, and the chunk buffer grows by doubling, so appends allocate only
// when it fills.
import { IN_TIME } from '../engine/types.ts';
import { decodeRecords, REC, RecordBuffer, type RecordingMeta } from './container.ts';
import type { RecordingProgress, RecordingStore, StoredRecording } from './store.ts';
import { encodeControl, encodeIkFrame, IK_FRAME_BYTES, type EngineControl, type SolverTraceSink } from './trace.ts';

export const FLUSH_MS = 250;

/** What the recorder needs of a store (RecordingStore in the page). */
export type ChunkStore = Pick<RecordingStore, 'create' | 'appendChunk'>;

export class Recorder implements SolverTraceSink {
  readonly row: StoredRecording;
  /** Stream frames recorded (committed or not). */
  frames = 0;
  /** Chunks committed. */
  committed = 0;
  lastError: string | null = null;
  private readonly chunk = new RecordBuffer();
  private lastTime = 0;
  /** When the chunk being filled got its first record (clock ms), or −1 when empty. */
  private chunkStartedAt = -1;
  /** What the store will hold once the queued commits are done (this recorder is its only writer). */
  private readonly progress: RecordingProgress;
  private readonly t0: number;
  private chain: Promise<void> = Promise.resolve();
  private readonly timer: ReturnType<typeof setInterval>;
  private stopped = false;
  private readonly onHide = (): void => { if (document.visibilityState === 'hidden') void this.flush(); };
  private readonly ikBytes = new Uint8Array(IK_FRAME_BYTES);
  private readonly ikView = new DataView(this.ikBytes.buffer);

  private constructor(private readonly store: ChunkStore, row: StoredRecording, private readonly clock: () => number, private readonly timeOrigin: number) {
    this.row = row;
    this.progress = { id: row.id, frames: 0, bytes: 0, chunks: 0, duration: 0, finished: false };
    this.t0 = clock();
    this.timer = setInterval(() => { void this.flush(); }, FLUSH_MS);
    if (typeof document !== 'undefined') document.addEventListener('visibilitychange', this.onHide);
  }

  /**
   * Creates the recording's row and starts recording; `clock` in ms (performance.now by default) and its
   * origin in absolute ms (performance.timeOrigin), to place the Worker's trace records on the same axis.
   */
  static async start(store: ChunkStore, meta: RecordingMeta, clock: () => number = () => performance.now(), timeOrigin = performance.timeOrigin): Promise<Recorder> {
    const row = await store.create(meta);
    return new Recorder(store, row, clock, timeOrigin);
  }

  get seconds(): number { return this.lastTime; }
  get recording(): boolean { return !this.stopped; }

  // ---- the pose stream (bytes in the stream format, opaque here) ----

  streamFrame(bytes: Uint8Array): void { this.frames++; this.append(REC.streamFrame, bytes); }
  streamEvent(bytes: Uint8Array): void { this.append(REC.streamEvent, bytes); }

  // ---- the solver trace ----

  traceControl(c: EngineControl): void { this.append(REC.engineControl, encodeControl(c)); }
  ikFrame(input: Float64Array, pose: Float32Array): void {
    if (!Number.isFinite(input[IN_TIME])) return;
    this.append(REC.ikFrame, encodeIkFrame(input, pose, this.ikBytes, this.ikView));
  }

  /**
   * A batch of the Worker's trace records: their absolute times (ms) are turned into this recording's
   * seconds and the records appended as they are. A malformed batch is dropped whole and reported.
   */
  engineTrace(records: Uint8Array): void {
    if (this.stopped) return;
    let parsed;
    try { parsed = decodeRecords(records); } catch (e) { this.lastError = `engine trace batch dropped: ${(e as Error).message}`; return; }
    for (const r of parsed.records) this.append(r.kind, r.bytes, (r.time - this.timeOrigin - this.t0) / 1000);
  }

  /** Appends a record at `time` (s; default: now on the recorder's clock). */
  private append(kind: number, payload: Uint8Array, time?: number): void {
    if (this.stopped) return;
    const now = this.clock();
    const t = time ?? (now - this.t0) / 1000;
    if (t > this.lastTime) this.lastTime = t;
    this.chunk.append(kind, t, payload);
    if (this.chunkStartedAt < 0) this.chunkStartedAt = now;
    else if (now - this.chunkStartedAt >= FLUSH_MS) void this.flush();
  }

  /** Commits what has arrived since the last flush (one chunk). Resolves when it is on disk. */
  flush(finished = false): Promise<void> {
    const bytes = this.chunk.take();
    this.chunkStartedAt = -1;
    if (!bytes.length && !finished) return this.chain;
    const p = this.progress;
    if (bytes.length) { p.chunks++; p.bytes += bytes.length; }
    p.frames = this.frames; p.duration = this.lastTime; p.finished ||= finished;
    const snapshot = { ...p };
    this.chain = this.chain.then(() => this.store.appendChunk(bytes, snapshot))
      .then(() => { if (bytes.length) this.committed++; })
      .catch((e: Error) => { this.lastError = e.message; });
    return this.chain;
  }

  /** Stops recording and commits the rest. */
  async stop(): Promise<void> {
    if (this.stopped) return this.chain;
    clearInterval(this.timer);
    if (typeof document !== 'undefined') document.removeEventListener('visibilitychange', this.onHide);
    const done = this.flush(true);
    this.stopped = true;
    await done;
  }
}
