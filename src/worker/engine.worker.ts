// The engine Worker: owns the loaded database (or, for Auto, every activity database), the search indexes
// and the accentuation pipeline, and answers every input frame with a pose. Everything here is the same
// engine code that Node runs in the tests, the benchmark and the evaluation; this file only adapts it to
// messages. A new database (or Auto) is warmed on the last second of input before it takes over, and the
// shown pose crossfades from the old source to the new one (engine/crossfade.ts).
import { fetchMotionDatabase } from '../engine/motiondb.ts';
import { createEngine, type EngineSession } from '../engine/session.ts';
import { AutoSolver } from '../engine/auto.ts';
import { Crossfade } from '../engine/crossfade.ts';
import { InputHistory } from '../engine/input-history.ts';
import type { FromWorker, ToWorker } from './protocol.ts';
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { IN_TIME, type BodyCalibration } from '../engine/types.ts';
import { P_ACTIVITY, P_ENGINE_MS, P_FEET, P_HAS_POSE, P_INPUT_TIME, P_MATCH, P_POSE, P_SPEED, serveShared } from './shared-exchange.ts';
import { footStateBits } from '../engine/foot-lock.ts';

const scope = self as unknown as { postMessage(m: FromWorker, transfer?: Transferable[]): void; onmessage: ((e: MessageEvent<ToWorker>) => void) | null };

/** What answers frames: one database's engine, or Auto over the activity databases. */
interface Source { solver: EngineSession | AutoSolver; name: string; windows: number; backend: string; auto: AutoSolver | null; engine: EngineSession | null }

let source: Source | null = null;
let params: Record<string, unknown> = {};
let body: BodyCalibration | null = null;
let exclude: { clip: number | null; from?: number; to?: number } = { clip: null };
let loadToken = 0;
const FETCH_TIMEOUT_MS = 15000;
const crossfade = new Crossfade();
const history = new InputHistory(90);
const solved = new Float32Array(POSE_FLOATS);

// Shared-memory exchange (shared-exchange.ts): the input frame and pose as views into the records.
let stopShared: (() => void) | null = null;
const sharedPose = new Float32Array(POSE_FLOATS);

function solveShared(input: Float64Array, out: Float64Array): void {
  out[P_INPUT_TIME] = input[IN_TIME];
  history.push(input);
  if (!source) { out[P_HAS_POSE] = 0; out[P_MATCH] = 0; out[P_ENGINE_MS] = 0; out[P_SPEED] = 0; out[P_ACTIVITY] = -1; out[P_FEET] = 0; return; }
  const t0 = performance.now();
  solveFrame(input, sharedPose);
  out[P_ENGINE_MS] = performance.now() - t0;
  out[P_MATCH] = source.solver.matchWeight;
  out[P_SPEED] = matchSpeed();
  out[P_FEET] = feet();
  out[P_ACTIVITY] = source.auto ? source.auto.chosen : -1;
  out[P_HAS_POSE] = 1;
  out.set(sharedPose, P_POSE);
}

/** The source's pose for this frame, crossfaded from the previous source's while a fade runs. */
function solveFrame(input: Float64Array, pose: Float32Array): void {
  source!.solver.solve(input, solved);
  crossfade.apply(solved, input, IN_TIME, pose);
  scheduleUpgrade();
}

function matchSpeed(): number {
  const s = source!;
  return s.auto ? s.auto.matchSpeed : s.engine!.accentuator.matchSpeed;
}

/** The shown engine's foot-lock state (footStateBits). */
function feet(): number {
  const s = source!;
  return footStateBits((s.auto ? s.auto.accentuator : s.engine!.accentuator).footLock);
}

function post(m: FromWorker, transfer: Transferable[] = []): void { scope.postMessage(m, transfer); }

const fetchDb = (url: string) => fetchMotionDatabase(url, (u) => fetch(u, { signal: AbortSignal.timeout(FETCH_TIMEOUT_MS) }));

function engineFor(db: Awaited<ReturnType<typeof fetchDb>>['db']): EngineSession {
  const { crossfadeSeconds: _c, ...engineParams } = params;
  // The search trees are built after the first answers (deferIndex, scheduleUpgrade below): until then the
  // exact brute-force scan answers with the same results, so the first pose waits for nothing but the read.
  const e = createEngine(db, { params: engineParams, backend: (params.backend as string) || undefined, deferIndex: true });
  if (body) e.setBody(body);
  return e;
}

// The current source's sessions whose trees are still to be built: one hand's index per task, each one
// scheduled after an answered frame, so the first poses go out before any tree is built (measured: an
// upgrade queued at load time delayed the first pose by its build) and frames run in between.
let deferred: EngineSession[] = [];
let upgradeScheduled = false;
/** The first session still waiting for a tree, or null. A plain loop: this runs every frame, allocation-free. */
function pendingSession(): EngineSession | null {
  for (let i = 0; i < deferred.length; i++) if (deferred[i].indexPending) return deferred[i];
  return null;
}
function upgradeOne(): void { upgradeScheduled = false; pendingSession()?.upgradeIndex(); }
function scheduleUpgrade(): void {
  if (upgradeScheduled || pendingSession() === null) return;
  upgradeScheduled = true;
  setTimeout(upgradeOne, 0);
}

/** Makes `next` the source: warmed on the recent input, then faded in from what is on screen. */
function activate(next: Source): void {
  history.replay(next.solver, solved);
  if (source) crossfade.begin();
  source = next;
  deferred = next.auto ? next.auto.activities.map((a) => a.session) : next.engine ? [next.engine] : [];
}

async function load(id: number, url: string): Promise<void> {
  const token = ++loadToken;
  const t0 = performance.now();
  try {
    // A server that never finishes the response must not leave the engine loading forever.
    const { db } = await fetchDb(url);
    if (token !== loadToken) return; // a newer load superseded this one
    const next = engineFor(db);
    if (exclude.clip !== null) next.excludeClip(exclude.clip, exclude.from, exclude.to);
    activate({ solver: next, name: db.meta.name, windows: db.windows, backend: next.backend, auto: null, engine: next });
    post({ type: 'loaded', id, name: db.meta.name, windows: db.windows, loadMs: performance.now() - t0, buildMs: next.buildMs, backend: next.backend });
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
    const auto = new AutoSolver(loaded.map((l) => ({ name: l.name, session: engineFor(l.db) })), { crossfadeSeconds: crossfadeSeconds() });
    const windows = loaded.reduce((n, l) => n + l.db.windows, 0);
    const backend = auto.activities[0].session.backend;
    activate({ solver: auto, name: 'auto', windows, backend, auto, engine: null });
    post({ type: 'loaded', id, name: 'auto', windows, loadMs: performance.now() - t0, buildMs: auto.activities.reduce((s, a) => s + a.session.buildMs, 0), backend, activities: loaded.map((l) => l.name) });
  } catch (err) {
    if (token !== loadToken) return;
    const e = err as { code?: string; message?: string; name?: string };
    post({ type: 'error', id, code: e.code ?? e.name ?? 'load-failed', message: `could not load Auto: ${e.message ?? String(err)}` });
  }
}

function crossfadeSeconds(): number | undefined {
  const s = params.crossfadeSeconds;
  return typeof s === 'number' ? s : undefined;
}

function setParams(p: Record<string, unknown>): void {
  params = { ...params, ...p };
  const { crossfadeSeconds: c, ...rest } = p;
  if (typeof c === 'number') { crossfade.setSeconds(c); source?.auto?.crossfade.setSeconds(c); }
  if (Object.keys(rest).length) source?.solver.setParams(rest);
}

scope.onmessage = (e: MessageEvent<ToWorker>) => {
  const m = e.data;
  switch (m.type) {
    case 'load': void load(m.id, m.url); break;
    case 'auto': void loadAuto(m.id, m.databases); break;
    case 'params': setParams(m.params as Record<string, unknown>); break;
    case 'body': body = m.body; source?.solver.setBody(m.body); break;
    case 'exclude': exclude = m; source?.engine?.excludeClip(m.clip, m.from, m.to); break;
    case 'reset': source?.solver.reset(); history.clear(); crossfade.reset(); break;
    case 'shared': stopShared?.(); stopShared = serveShared(m.channels, solveShared); break;
    case 'crash': throw new Error('crash requested by test hook');
    case 'frame': {
      const pose = m.recycle && m.recycle.length === POSE_FLOATS ? m.recycle : new Float32Array(POSE_FLOATS);
      history.push(m.input);
      if (!source) { post({ type: 'pose', seq: m.seq, sentAt: m.sentAt, pose: new Float32Array(0), input: m.input, matchWeight: 0, matchSpeed: 0, activity: null, feet: 0, engineMs: 0 }, [m.input.buffer]); return; }
      const t0 = performance.now();
      solveFrame(m.input, pose);
      const engineMs = performance.now() - t0;
      const auto = source.auto;
      post({ type: 'pose', seq: m.seq, sentAt: m.sentAt, pose, input: m.input, matchWeight: source.solver.matchWeight, matchSpeed: matchSpeed(), activity: auto ? auto.chosenName : null, feet: feet(), engineMs }, [pose.buffer, m.input.buffer]);
      break;
    }
  }
};
post({ type: 'ready' });
