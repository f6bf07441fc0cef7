// Main-thread side of the engine Worker. The render loop calls post() every XR frame and reads `latest`
// whenever it draws: it never waits for the Worker (latest pose wins). Buffers circulate in a pool, so
// after the first few frames nothing is allocated. A Worker that throws, or stops answering, is replaced
// and given back its database, parameters and body, while the app keeps drawing its IK avatar.
//
// Two ways frames travel (`status.exchange`): 'shared' — when the page is cross-origin isolated, the input
// frame and the latest pose live in shared memory (shared-exchange.ts): post() writes, `latest` reads, no
// message per frame; 'message' — the fallback everywhere else: transferred buffers through postMessage.
// bench/browser measures both (docs/performance.md); shared is the faster at p99, so 'auto' prefers it.
import { IN_TIME, INPUT_FLOATS, type BodyCalibration } from '../engine/types.ts';
import { POSE_FLOATS } from '../engine/skeleton.ts';
import type { EngineParams, FromWorker, LoadStages, ToWorker } from './protocol.ts';
import type { SolverTraceSink } from '../recording/trace.ts';
import { canShareMemory } from './isolation.ts';
import type { Seqlock } from './seqlock.ts';
import {
  createChannels, hasWaitAsync, INPUT_RECORD, IN_FRAME, IN_SENT_AT, IN_SEQ, POSE_RECORD,
  P_ACTIVITY, P_DONE_AT, P_ENGINE_MS, P_FEET, P_HAS_POSE, P_INPUT_TIME, P_MATCH, P_POSE, P_SENT_AT, P_SEQ, P_SPEED,
} from './shared-exchange.ts';

export type Exchange = 'shared' | 'message';

export type EngineState = 'idle' | 'loading' | 'ready' | 'error';

export interface EngineStatus {
  state: EngineState;
  database: string | null;
  windows: number;
  loadMs: number;
  /** The last single-database load's time by stage, in the Worker (undefined for Auto). */
  loadStages?: LoadStages;
  /** The Worker's clock when its module had run: how long the current Worker took to start (ms). */
  bootMs?: number;
  backend: string;
  restarts: number;
  /** How frames travel to the Worker and poses back. */
  exchange: Exchange;
  error?: { code: string; message: string };
}

export interface LatestPose {
  pose: Float32Array;
  matchWeight: number;
  /** The matches' travel speed in their clips (m/s at the user's scale): seated running's pace. */
  matchSpeed: number;
  /** The activity Auto shows, null when one database is loaded. */
  activity: string | null;
  /** Each foot's contact / lock / blend state (engine/foot-lock.ts footStateBits, describeFeet). */
  feet: number;
  engineMs: number;
  /** From post() to the pose being readable on this thread (its message's arrival, or its shared write). */
  latencyMs: number;
  seq: number;
  /** IN_TIME of the input frame this pose answers. */
  inputTime: number;
}

export class EngineError extends Error {
  constructor(readonly code: string, message: string) { super(message); this.name = 'EngineError'; }
}

type Listener = (status: EngineStatus) => void;

/** The activity databases Auto chooses among: name and URL of each. */
export type AutoDatabases = { name: string; url: string }[];

interface Pending { url: string; auto?: AutoDatabases; resolve: (v: { name: string; windows: number; loadMs: number }) => void; reject: (e: Error) => void }

/** Most frames one Worker may hold at once; further input waits in one slot, newest first. */
const MAX_IN_FLIGHT = 2;

export class EngineClient {
  status: EngineStatus = { state: 'idle', database: null, windows: 0, loadMs: 0, backend: '', restarts: 0, exchange: 'message' };

  /** The newest pose the Worker has answered with (null before the first). */
  get latest(): LatestPose | null {
    if (this.shared) this.pollShared();
    return this.latestPose;
  }

  private latestPose: LatestPose | null = null;
  /** While a recording runs: where the Worker's trace batches go (src/recording/trace.ts). */
  private traceSink: Pick<SolverTraceSink, 'engineTrace'> | null = null;
  private traceDone: (() => void) | null = null;
  private shared: { input: Seqlock; pose: Seqlock } | null = null;
  private readonly inRecord = new Float64Array(INPUT_RECORD);
  private readonly poseRecord = new Float64Array(POSE_RECORD);
  private poseVersion = 0;
  private lastPostedSeq = 0;
  private readonly useShared: boolean;

  private worker: Worker | null = null;
  private readonly createWorker: () => Worker;
  private readonly stallMs: number;
  private readonly loadTimeoutMs: number;
  private readonly listeners = { status: new Set<Listener>(), error: new Set<Listener>() };
  private readonly inputPool: Float64Array[] = [];
  private readonly posePool: Float32Array[] = [];
  private readonly waiting = new Float64Array(INPUT_FLOATS);
  private hasWaiting = false;
  private inFlight = 0;
  private seq = 0;
  private nextId = 1;
  private readonly pending = new Map<number, Pending>();
  private params: Partial<EngineParams> = {};
  private body: BodyCalibration | null = null;
  private excluded: { clip: number; from: number; to: number } | null = null;
  private url: string | null = null;
  private auto: AutoDatabases | null = null;
  /** Auto's activities in the Worker's order (its shared pose record names one by index). */
  private autoActivities: string[] | null = null;
  private lastReplyAt = 0;
  private oldestUnansweredAt = 0;

  /**
   * `exchange`: 'auto' (default) uses shared memory where the page is cross-origin isolated and
   * Atomics.waitAsync exists, else messages; 'message' forces messages, 'shared' forces shared memory
   * (throws where SharedArrayBuffer is missing).
   */
  constructor(opts: { createWorker?: () => Worker; stallMs?: number; loadTimeoutMs?: number; exchange?: 'auto' | Exchange } = {}) {
    const want = opts.exchange ?? 'auto';
    if (want === 'shared' && typeof SharedArrayBuffer !== 'function') throw new EngineError('no-shared-memory', 'SharedArrayBuffer is not available here (the page is not cross-origin isolated)');
    this.useShared = want === 'shared' || (want === 'auto' && canShareMemory() && hasWaitAsync());
    this.status.exchange = this.useShared ? 'shared' : 'message';
    this.createWorker = opts.createWorker ??
      (() => new Worker(new URL('./engine.worker.ts', import.meta.url), { type: 'module' }));
    this.stallMs = opts.stallMs ?? 2000;
    this.loadTimeoutMs = opts.loadTimeoutMs ?? 20000;
    this.spawn();
  }

  on(event: 'status' | 'error', cb: Listener): () => void {
    this.listeners[event].add(cb);
    return () => this.listeners[event].delete(cb);
  }

  /** Loads (or switches to) a database. Rejects with an EngineError naming what went wrong. */
  load(url: string): Promise<{ name: string; windows: number; loadMs: number }> {
    this.url = url; this.auto = null;
    return this.request(url, null);
  }

  /** Switches to Auto over these activity databases (the Worker loads them all). */
  loadAuto(databases: AutoDatabases): Promise<{ name: string; windows: number; loadMs: number }> {
    this.auto = databases.map((d) => ({ ...d })); this.url = null;
    return this.request('auto', this.auto);
  }

  private request(url: string, auto: AutoDatabases | null): Promise<{ name: string; windows: number; loadMs: number }> {
    const id = this.nextId++;
    this.setStatus({ state: 'loading', error: undefined });
    return new Promise((resolve, reject) => {
      // An older load still in flight is superseded: its answer is ignored.
      for (const [oldId, p] of this.pending) { this.pending.delete(oldId); p.reject(new EngineError('superseded', `load of ${p.url} superseded by ${url}`)); }
      this.pending.set(id, { url, auto: auto ?? undefined, resolve, reject });
      this.send(auto ? { type: 'auto', id, databases: auto } : { type: 'load', id, url });
      // A Worker that dies mid-load never answers: give up after loadTimeoutMs rather than hang.
      setTimeout(() => {
        const p = this.pending.get(id);
        if (!p) return;
        this.pending.delete(id);
        const e = new EngineError('load-timeout', `loading ${url} took longer than ${this.loadTimeoutMs} ms`);
        this.fail(e.code, e.message);
        p.reject(e);
      }, this.loadTimeoutMs);
    });
  }

  setParams(p: Partial<EngineParams>): void {
    this.params = { ...this.params, ...p };
    this.send({ type: 'params', params: p });
  }

  setBody(body: BodyCalibration): void {
    this.body = { ...body };
    this.send({ type: 'body', body: this.body });
  }

  /**
   * Leaves one clip of the database out of the search (a held-out replay), or only its frames
   * [range.from, range.to) and the windows that overlap them, or nothing (null).
   */
  exclude(clip: number | null, range?: { from: number; to: number }): void {
    this.excluded = clip === null ? null : { clip, from: range?.from ?? 0, to: range?.to ?? Number.MAX_SAFE_INTEGER };
    this.send({ type: 'exclude', ...(this.excluded ?? { clip: null }) });
  }

  reset(): void { this.send({ type: 'reset' }); }

  /**
   * Starts the Worker's solver trace into `sink` (a recording) and resets the engine, so the trace begins
   * from a state an offline engine reproduces. The Worker writes it, so it holds exactly the frames it
   * solved, whichever exchange carried them.
   */
  startTrace(sink: Pick<SolverTraceSink, 'engineTrace'>): void {
    this.traceSink = sink;
    this.send({ type: 'trace', on: true });
    this.reset();
  }

  /** Stops the trace; resolves once the Worker's last batch has been handed over (or after 1 s without it). */
  stopTrace(): Promise<void> {
    if (!this.traceSink) return Promise.resolve();
    return new Promise((resolve) => {
      const done = (): void => { clearTimeout(timer); this.traceSink = null; this.traceDone = null; resolve(); };
      const timer = setTimeout(done, 1000);
      this.traceDone = done;
      this.send({ type: 'trace', on: false });
    });
  }

  /** Hands one input frame to the Worker. Copies it, so the caller may reuse its array at once. */
  post(input: Float64Array, now = performance.now()): void {
    if (!this.worker) return;
    this.checkStall(now);
    if (this.status.state !== 'ready') return;
    if (this.shared) { this.postShared(input, now); return; }
    if (this.inFlight >= MAX_IN_FLIGHT) { this.waiting.set(input); this.hasWaiting = true; return; }
    this.dispatch(input, now);
  }

  /** Replaces the Worker now (also used when it crashes or stalls). */
  restart(): void {
    this.worker?.terminate();
    this.worker = null;
    this.inFlight = 0;
    this.hasWaiting = false;
    this.status.restarts++;
    this.spawn();
    // A new Worker traces from its empty start, then gets the configuration below like any message.
    if (this.traceSink) this.send({ type: 'trace', on: true });
    if (this.body) this.send({ type: 'body', body: this.body });
    if (Object.keys(this.params).length) this.send({ type: 'params', params: this.params });
    if (this.excluded !== null) this.send({ type: 'exclude', ...this.excluded });
    const pending = [...this.pending.entries()];
    if (pending.length) for (const [id, p] of pending) this.send(p.auto ? { type: 'auto', id, databases: p.auto } : { type: 'load', id, url: p.url });
    else if (this.auto) { this.setStatus({ state: 'loading' }); this.loadAuto(this.auto).catch(() => { /* reported via status */ }); }
    else if (this.url) { this.setStatus({ state: 'loading' }); this.load(this.url).catch(() => { /* reported via status */ }); }
    this.emit('status');
  }

  terminate(): void { this.worker?.terminate(); this.worker = null; this.setStatus({ state: 'idle' }); }

  /** Test hook: the Worker throws from its handler, as a real crash would. */
  crashForTest(): void { this.send({ type: 'crash' }); }
  /** Test hook: kills the Worker without telling anyone, as a hung or killed thread looks. */
  killForTest(): void { this.worker?.terminate(); }

  private spawn(): void {
    const w = this.createWorker();
    this.worker = w;
    this.lastReplyAt = performance.now();
    this.oldestUnansweredAt = 0;
    this.shared = null;
    if (this.useShared) {
      // Fresh memory for every Worker: a replaced one must not be read (or written) by its successor.
      const { channels, input, pose } = createChannels(performance.timeOrigin);
      this.shared = { input, pose };
      this.poseVersion = 0;
      this.lastPostedSeq = 0;
      w.postMessage({ type: 'shared', channels } satisfies ToWorker);
    }
    w.onmessage = (e: MessageEvent<FromWorker>) => { if (this.worker === w) this.receive(e.data); };
    w.onerror = (e: ErrorEvent) => {
      if (this.worker !== w) return;
      e.preventDefault?.();
      this.fail('worker-crashed', `engine worker crashed: ${e.message || 'unknown error'}`);
      this.restart();
    };
    w.onmessageerror = () => { if (this.worker === w) this.fail('bad-message', 'engine worker sent an unreadable message'); };
  }

  private postShared(input: Float64Array, now: number): void {
    const r = this.inRecord;
    r[IN_SEQ] = ++this.seq; r[IN_SENT_AT] = now;
    r.set(input, IN_FRAME);
    if (this.oldestUnansweredAt === 0) this.oldestUnansweredAt = now;
    this.lastPostedSeq = this.seq;
    this.shared!.input.write(r);
  }

  /** Takes the Worker's newest pose record, if it wrote one since the last look. Allocates nothing once a pose exists. */
  private pollShared(): void {
    const lock = this.shared!.pose;
    if (lock.version() === this.poseVersion) return;
    const v = lock.read(this.poseRecord);
    if (v <= 0) return; // a write kept overlapping: the next look takes it
    this.poseVersion = v;
    const r = this.poseRecord;
    this.lastReplyAt = performance.now();
    this.oldestUnansweredAt = r[P_SEQ] >= this.lastPostedSeq ? 0 : this.lastReplyAt;
    if (r[P_HAS_POSE] !== 1) return;
    let l = this.latestPose;
    if (!l) l = this.latestPose = { pose: new Float32Array(POSE_FLOATS), matchWeight: 0, matchSpeed: 0, activity: null, feet: 0, engineMs: 0, latencyMs: 0, seq: 0, inputTime: NaN };
    for (let i = 0; i < POSE_FLOATS; i++) l.pose[i] = r[P_POSE + i];
    l.matchWeight = r[P_MATCH]; l.engineMs = r[P_ENGINE_MS]; l.latencyMs = r[P_DONE_AT] - r[P_SENT_AT];
    l.matchSpeed = r[P_SPEED];
    l.feet = r[P_FEET];
    const a = r[P_ACTIVITY];
    l.activity = a >= 0 && this.autoActivities ? this.autoActivities[a] ?? null : null;
    l.seq = r[P_SEQ]; l.inputTime = r[P_INPUT_TIME];
  }

  private dispatch(input: Float64Array, now: number): void {
    const buf = this.inputPool.pop() ?? new Float64Array(INPUT_FLOATS);
    buf.set(input);
    const recycle = this.posePool.pop() ?? null;
    const msg: ToWorker = { type: 'frame', seq: ++this.seq, sentAt: now, input: buf, recycle };
    const transfer: Transferable[] = [buf.buffer];
    if (recycle) transfer.push(recycle.buffer);
    if (this.inFlight === 0) this.oldestUnansweredAt = now;
    this.inFlight++;
    this.worker!.postMessage(msg, transfer);
  }

  private receive(m: FromWorker): void {
    const now = performance.now();
    this.lastReplyAt = now;
    switch (m.type) {
      case 'ready': this.status.bootMs = m.bootMs; break;
      case 'loaded': {
        const p = this.pending.get(m.id);
        if (!p) return; // superseded
        this.pending.delete(m.id);
        this.autoActivities = m.activities ?? null;
        this.setStatus({ state: 'ready', database: m.name, windows: m.windows, loadMs: m.loadMs, loadStages: m.stages, backend: m.backend, error: undefined });
        p.resolve({ name: m.name, windows: m.windows, loadMs: m.loadMs });
        break;
      }
      case 'pose': {
        this.inFlight = Math.max(0, this.inFlight - 1);
        this.oldestUnansweredAt = this.inFlight > 0 ? now : 0;
        this.inputPool.push(m.input);
        if (m.pose.length === POSE_FLOATS) {
          if (this.latestPose) this.posePool.push(this.latestPose.pose);
          else this.latestPose = { pose: m.pose, matchWeight: 0, matchSpeed: 0, activity: null, feet: 0, engineMs: 0, latencyMs: 0, seq: 0, inputTime: NaN };
          const l = this.latestPose;
          l.pose = m.pose; l.matchWeight = m.matchWeight; l.matchSpeed = m.matchSpeed; l.activity = m.activity; l.feet = m.feet; l.engineMs = m.engineMs;
          l.latencyMs = now - m.sentAt; l.seq = m.seq; l.inputTime = m.input[IN_TIME];
        }
        if (this.hasWaiting && this.status.state === 'ready') { this.hasWaiting = false; this.dispatch(this.waiting, now); }
        break;
      }
      case 'trace':
        if (m.records.length) this.traceSink?.engineTrace(m.records);
        if (m.last) this.traceDone?.();
        break;
      case 'error': {
        if (m.id !== null) {
          const p = this.pending.get(m.id);
          if (p) { this.pending.delete(m.id); p.reject(new EngineError(m.code, m.message)); }
        }
        this.fail(m.code, m.message);
        break;
      }
    }
  }

  /** A Worker that holds frames unanswered for stallMs is dead or hung: replace it. */
  private checkStall(now: number): void {
    if (this.shared) this.pollShared();
    if ((this.inFlight > 0 || this.shared) && this.oldestUnansweredAt > 0 && now - this.oldestUnansweredAt > this.stallMs) {
      this.fail('worker-stalled', `engine worker did not answer for ${Math.round(now - this.oldestUnansweredAt)} ms`);
      this.restart();
    }
  }

  private fail(code: string, message: string): void {
    this.setStatus({ state: 'error', error: { code, message } });
    this.emit('error');
  }

  private setStatus(s: Partial<EngineStatus>): void {
    Object.assign(this.status, s);
    this.emit('status');
  }

  private emit(event: 'status' | 'error'): void {
    for (const cb of this.listeners[event]) cb(this.status);
  }

  private send(m: ToWorker): void { this.worker?.postMessage(m); }
}
