// The engine Worker: owns the loaded database, its search indexes and the accentuation pipeline, and
// answers every input frame with a pose. Everything here is the same engine code that Node runs in the
// tests, the benchmark and the evaluation; this file only adapts it to messages.
import { fetchMotionDatabase } from '../engine/motiondb.ts';
import { createEngine, type EngineSession } from '../engine/session.ts';
import type { FromWorker, ToWorker } from './protocol.ts';
import { POSE_FLOATS } from '../engine/skeleton.ts';
import type { BodyCalibration } from '../engine/types.ts';
import { P_ENGINE_MS, P_HAS_POSE, P_INPUT_TIME, P_MATCH, P_POSE, serveShared } from './shared-exchange.ts';
import { IN_TIME } from '../engine/types.ts';

const scope = self as unknown as { postMessage(m: FromWorker, transfer?: Transferable[]): void; onmessage: ((e: MessageEvent<ToWorker>) => void) | null };

let engine: EngineSession | null = null;
let params: Record<string, unknown> = {};
let body: BodyCalibration | null = null;
let exclude: { clip: number | null; from?: number; to?: number } = { clip: null };
let loadToken = 0;
const FETCH_TIMEOUT_MS = 15000;

// Shared-memory exchange (shared-exchange.ts): the input frame and pose as views into the records.
let stopShared: (() => void) | null = null;
const sharedPose = new Float32Array(POSE_FLOATS);

function solveShared(input: Float64Array, out: Float64Array): void {
  out[P_INPUT_TIME] = input[IN_TIME];
  if (!engine) { out[P_HAS_POSE] = 0; out[P_MATCH] = 0; out[P_ENGINE_MS] = 0; return; }
  const t0 = performance.now();
  engine.solve(input, sharedPose);
  out[P_ENGINE_MS] = performance.now() - t0;
  out[P_MATCH] = engine.matchWeight;
  out[P_HAS_POSE] = 1;
  out.set(sharedPose, P_POSE);
}

function post(m: FromWorker, transfer: Transferable[] = []): void { scope.postMessage(m, transfer); }

async function load(id: number, url: string): Promise<void> {
  const token = ++loadToken;
  const t0 = performance.now();
  try {
    // A server that never finishes the response must not leave the engine loading forever.
    const { db } = await fetchMotionDatabase(url, (u) => fetch(u, { signal: AbortSignal.timeout(FETCH_TIMEOUT_MS) }));
    if (token !== loadToken) return; // a newer load superseded this one
    const next = createEngine(db, { params, backend: (params.backend as string) || undefined });
    if (body) next.setBody(body);
    if (exclude.clip !== null) next.excludeClip(exclude.clip, exclude.from, exclude.to);
    engine = next;
    post({ type: 'loaded', id, name: db.meta.name, windows: db.windows, loadMs: performance.now() - t0, buildMs: next.buildMs, backend: next.backend });
  } catch (err) {
    if (token !== loadToken) return;
    const e = err as { code?: string; message?: string; name?: string };
    post({ type: 'error', id, code: e.code ?? e.name ?? 'load-failed', message: `could not load ${url}: ${e.message ?? String(err)}` });
  }
}

scope.onmessage = (e: MessageEvent<ToWorker>) => {
  const m = e.data;
  switch (m.type) {
    case 'load': void load(m.id, m.url); break;
    case 'params': params = { ...params, ...m.params }; engine?.setParams(m.params); break;
    case 'body': body = m.body; engine?.setBody(m.body); break;
    case 'exclude': exclude = m; engine?.excludeClip(m.clip, m.from, m.to); break;
    case 'reset': engine?.reset(); break;
    case 'shared': stopShared?.(); stopShared = serveShared(m.channels, solveShared); break;
    case 'crash': throw new Error('crash requested by test hook');
    case 'frame': {
      const pose = m.recycle && m.recycle.length === POSE_FLOATS ? m.recycle : new Float32Array(POSE_FLOATS);
      if (!engine) { post({ type: 'pose', seq: m.seq, sentAt: m.sentAt, pose: new Float32Array(0), input: m.input, matchWeight: 0, engineMs: 0 }, [m.input.buffer]); return; }
      const t0 = performance.now();
      engine.solve(m.input, pose);
      const engineMs = performance.now() - t0;
      post({ type: 'pose', seq: m.seq, sentAt: m.sentAt, pose, input: m.input, matchWeight: engine.matchWeight, engineMs }, [pose.buffer, m.input.buffer]);
      break;
    }
  }
};
post({ type: 'ready' });
