// The engine Worker: owns the loaded database (or, for Auto, every activity database), the search indexes
// and the accentuation pipeline, and answers every input frame with a pose. Everything here is the same
// engine code that Node runs in the tests, the benchmark and the evaluation; the state kept between
// messages is src/engine/host.ts (shared with the offline re-run of recordings), and this file only adapts
// it to messages. A new database (or Auto) is warmed on the last second of input before it takes over, and
// the shown pose crossfades from the old source to the new one (engine/crossfade.ts).
//
// While a recording runs it also writes the solver trace (src/recording/trace.ts): its starting state,
// every message that changes the engine and every frame, in the order handled here, sent to the page in
// batches — the page cannot know which frames the Worker skipped.
import { fetchMotionDatabase } from '../engine/motiondb.ts';
import { EngineHost } from '../engine/host.ts';
import type { FromWorker, ToWorker } from './protocol.ts';
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { IN_TIME } from '../engine/types.ts';
import { P_ACTIVITY, P_ENGINE_MS, P_FEET, P_HAS_POSE, P_INPUT_TIME, P_MATCH, P_POSE, P_SPEED, serveShared } from './shared-exchange.ts';
import { TraceWriter, type TraceSource } from '../recording/trace.ts';

const scope = self as unknown as { postMessage(m: FromWorker, transfer?: Transferable[]): void; onmessage: ((e: MessageEvent<ToWorker>) => void) | null };

const host = new EngineHost();
/** Where the source in use was loaded from (the trace's starting state names it). */
let sourceFrom: TraceSource = null;
let loadToken = 0;
const FETCH_TIMEOUT_MS = 15000;

// Shared-memory exchange (shared-exchange.ts): the input frame and pose as views into the records.
let stopShared: (() => void) | null = null;
const sharedPose = new Float32Array(POSE_FLOATS);

// The solver trace, while a recording runs.
const TRACE_BATCH_MS = 100;
let trace: TraceWriter | null = null;
let traceTimer: ReturnType<typeof setInterval> | 0 = 0;

function sendTrace(last: boolean): void {
  const records = trace?.take() ?? new Uint8Array(0);
  if (records.length || last) post({ type: 'trace', records, last }, [records.buffer]);
}

function setTracing(on: boolean): void {
  if (on && !trace) {
    trace = new TraceWriter();
    trace.control({ type: 'start', source: host.source ? sourceFrom : null, params: { ...host.params }, body: host.body ? { ...host.body } : null, exclude: { ...host.exclude } });
    traceTimer = setInterval(() => sendTrace(false), TRACE_BATCH_MS);
  } else if (!on && trace) {
    clearInterval(traceTimer);
    sendTrace(true);
    trace = null;
  } else if (!on) post({ type: 'trace', records: new Uint8Array(0), last: true });
}

/** One frame through the host, traced. False when there is no source yet. */
function solveTraced(input: Float64Array, pose: Float32Array): { ok: boolean; engineMs: number } {
  trace?.frame(input);
  const t0 = performance.now();
  const ok = host.solve(input, pose);
  const engineMs = performance.now() - t0;
  if (ok) { trace?.pose(input[IN_TIME], pose, host.matchWeight, engineMs); scheduleUpgrade(); }
  return { ok, engineMs };
}

// The search trees are built after the first answers (EngineHost.upgradeNext): until then the exact
// brute-force scan answers with the same results. One hand's tree per task, each scheduled after an
// answered frame, so the first poses go out before any tree is built (an upgrade queued at load time
// delayed the first pose by its build) and frames run in between. Each build is traced.
let upgradeScheduled = false;
function upgradeOne(): void { upgradeScheduled = false; if (host.upgradeNext()) trace?.control({ type: 'upgrade' }); }
function scheduleUpgrade(): void {
  if (upgradeScheduled || !host.indexPending) return;
  upgradeScheduled = true;
  setTimeout(upgradeOne, 0);
}

function solveShared(input: Float64Array, out: Float64Array): void {
  out[P_INPUT_TIME] = input[IN_TIME];
  const { ok, engineMs } = solveTraced(input, sharedPose);
  const source = host.source;
  if (!ok || !source) { out[P_HAS_POSE] = 0; out[P_MATCH] = 0; out[P_ENGINE_MS] = 0; out[P_SPEED] = 0; out[P_ACTIVITY] = -1; out[P_FEET] = 0; return; }
  out[P_ENGINE_MS] = engineMs;
  out[P_MATCH] = source.solver.matchWeight;
  out[P_SPEED] = host.matchSpeed();
  out[P_FEET] = host.feet();
  out[P_ACTIVITY] = source.auto ? source.auto.chosen : -1;
  out[P_HAS_POSE] = 1;
  out.set(sharedPose, P_POSE);
}

function post(m: FromWorker, transfer: Transferable[] = []): void { scope.postMessage(m, transfer); }

const fetchDb = (url: string) => fetchMotionDatabase(url, (u) => fetch(u, { signal: AbortSignal.timeout(FETCH_TIMEOUT_MS) }));

async function load(id: number, url: string): Promise<void> {
  const token = ++loadToken;
  const t0 = performance.now();
  try {
    // A server that never finishes the response must not leave the engine loading forever.
    const { db, fetchMs, parseMs } = await fetchDb(url);
    if (token !== loadToken) return; // a newer load superseded this one
    const t1 = performance.now();
    const s = host.useDatabase(db);
    const stages = { fetchMs, readMs: parseMs, engineMs: performance.now() - t1 };
    sourceFrom = { url };
    trace?.control({ type: 'loaded', source: sourceFrom });
    post({ type: 'loaded', id, name: s.name, windows: s.windows, loadMs: performance.now() - t0, buildMs: s.engine!.buildMs, backend: s.backend, stages });
  } catch (err) {
    if (token !== loadToken) return;
    const e = err as { code?: string; message?: string; name?: string };
    post({ type: 'error', id, code: e.code ?? e.name ?? 'load-failed', message: `could not load ${url}: ${e.message ?? String(err)}` });
  }
}

async function loadAuto(id: number, dbs: { name: string; url: string }[]): Promise<void> {
  const token = ++loadToken;
  const t0 = performance.now();
  try {
    if (dbs.length === 0) throw Object.assign(new Error('no activity databases to choose from'), { code: 'no-activities' });
    const loaded = await Promise.all(dbs.map(async (d) => ({ name: d.name, db: (await fetchDb(d.url)).db })));
    if (token !== loadToken) return;
    const s = host.useAuto(loaded);
    sourceFrom = { auto: dbs.map((d) => ({ ...d })) };
    trace?.control({ type: 'loaded', source: sourceFrom });
    const auto = s.auto!;
    post({ type: 'loaded', id, name: 'auto', windows: s.windows, loadMs: performance.now() - t0, buildMs: auto.activities.reduce((n, a) => n + a.session.buildMs, 0), backend: s.backend, activities: loaded.map((l) => l.name) });
  } catch (err) {
    if (token !== loadToken) return;
    const e = err as { code?: string; message?: string; name?: string };
    post({ type: 'error', id, code: e.code ?? e.name ?? 'load-failed', message: `could not load Auto: ${e.message ?? String(err)}` });
  }
}

scope.onmessage = (e: MessageEvent<ToWorker>) => {
  const m = e.data;
  switch (m.type) {
    case 'load': void load(m.id, m.url); break;
    case 'auto': void loadAuto(m.id, m.databases); break;
    case 'params': trace?.control(m); host.setParams(m.params as Record<string, unknown>); break;
    case 'body': trace?.control(m); host.setBody(m.body); break;
    case 'exclude': trace?.control(m); host.setExclude(m); break;
    case 'reset': trace?.control(m); host.reset(); break;
    case 'trace': setTracing(m.on); break;
    case 'shared': stopShared?.(); stopShared = serveShared(m.channels, solveShared); break;
    case 'crash': throw new Error('crash requested by test hook');
    case 'frame': {
      const pose = m.recycle && m.recycle.length === POSE_FLOATS ? m.recycle : new Float32Array(POSE_FLOATS);
      const { ok, engineMs } = solveTraced(m.input, pose);
      const source = host.source;
      if (!ok || !source) { post({ type: 'pose', seq: m.seq, sentAt: m.sentAt, pose: new Float32Array(0), input: m.input, matchWeight: 0, matchSpeed: 0, activity: null, feet: 0, engineMs: 0 }, [m.input.buffer]); return; }
      const auto = source.auto;
      post({ type: 'pose', seq: m.seq, sentAt: m.sentAt, pose, input: m.input, matchWeight: source.solver.matchWeight, matchSpeed: host.matchSpeed(), activity: auto ? auto.chosenName : null, feet: host.feet(), engineMs }, [pose.buffer, m.input.buffer]);
      break;
    }
  }
};
post({ type: 'ready', bootMs: performance.now() });
