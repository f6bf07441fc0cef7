// `npm run bench:browser`, the engine side: the same engine code as the app's Worker, timed inside a real
// module Worker in Chromium. One message per phase, answered when done:
//   frames: fetch + read + index the database, then time `frames` replay frames of the engine (whole frame
//           and each stage) interleaved frame by frame with an engine on the exact brute-force backend fed
//           the same input, whose search stage is the ratio's baseline (same queries, same moment, same
//           thread, so a busy machine slows both alike).
//   heap:   run `frames` more frames untimed (the runner reads the Worker's heap over CDP around it).
import { readMotionDatabase } from '../../src/engine/motiondb.ts';
import { createEngine, type EngineSession } from '../../src/engine/session.ts';
import { STAGES } from '../../src/engine/accentuate.ts';
import { POSE_FLOATS } from '../../src/engine/skeleton.ts';
import { INPUT_FLOATS } from '../../src/engine/types.ts';
import { applyWorkload, stats, workload, type Workload } from '../workload.ts';

export type BenchRequest =
  | { type: 'frames'; url: string; frames: number; k: number }
  | { type: 'heap'; frames: number };

const scope = self as unknown as { postMessage(m: unknown): void; onmessage: ((e: MessageEvent<BenchRequest>) => void) | null };
let engine: EngineSession | null = null;
let work: Workload | null = null;
let step = 0;
const input = new Float64Array(INPUT_FLOATS);
const out = new Float32Array(POSE_FLOATS);

async function frames(url: string, n: number, k: number) {
  const t0 = performance.now();
  const buf = await (await fetch(url)).arrayBuffer();
  const t1 = performance.now();
  const db = readMotionDatabase(buf);
  const t2 = performance.now();
  const params = { kLeft: k, kRight: k };
  const e = createEngine(db, { params });
  const t3 = performance.now();
  const brute = createEngine(db, { params, backend: 'brute' });
  const w = workload(db);
  applyWorkload(e, w);
  applyWorkload(brute, w);
  for (let f = 0; f < 500; f++) { w.frame(f, input); e.solve(input, out); brute.solve(input, out); }
  const frameMs = new Float64Array(n), bruteSearch = new Float64Array(n);
  const stageMs = STAGES.map(() => new Float64Array(n));
  const search = STAGES.indexOf('search');
  e.accentuator.profile = true;
  brute.accentuator.profile = true;
  for (let f = 0; f < n; f++) {
    w.frame(500 + f, input);
    const s = performance.now();
    e.solve(input, out);
    frameMs[f] = performance.now() - s;
    for (let i = 0; i < STAGES.length; i++) stageMs[i][f] = e.accentuator.timings[i];
    brute.solve(input, out);
    bruteSearch[f] = brute.accentuator.timings[search];
  }
  e.accentuator.profile = false;
  engine = e; work = w; step = 500 + n;
  return {
    name: db.meta.name, windows: db.windows, k, frames: n, backend: e.backend,
    fetchMs: t1 - t0, readMs: t2 - t1, buildMs: t3 - t2, loadMs: t3 - t0,
    frame: stats(frameMs),
    stages: Object.fromEntries(STAGES.map((s, i) => [s, stats(stageMs[i])])),
    bruteMedianMs: stats(bruteSearch).medianMs, bruteP99Ms: stats(bruteSearch).p99Ms,
    timerResolutionMs: timerResolution(),
  };
}

/** The smallest step performance.now() takes here (5 µs when isolated, 100 µs when not). */
function timerResolution(): number {
  let best = Infinity;
  for (let i = 0; i < 50; i++) {
    const a = performance.now();
    let b = a;
    while (b === a) b = performance.now();
    best = Math.min(best, b - a);
  }
  return best;
}

scope.onmessage = async (ev) => {
  const m = ev.data;
  try {
    if (m.type === 'frames') scope.postMessage({ ok: true, result: await frames(m.url, m.frames, m.k) });
    else {
      for (let f = 0; f < m.frames; f++) { work!.frame(step++, input); engine!.solve(input, out); }
      scope.postMessage({ ok: true, result: { frames: m.frames } });
    }
  } catch (e) {
    scope.postMessage({ ok: false, error: (e as Error).stack ?? String(e) });
  }
};
