// `npm run bench:browser`, the page side. run.mjs calls window.__bench.* through Playwright:
//   engine(url, frames, k): the engine timed inside a module Worker (bench.worker.ts);
//   heap(frames): that Worker runs more frames while run.mjs reads its heap over CDP;
//   client(url, exchange, frames, pageWorkMs): the app's real EngineClient and engine.worker.ts — the
//     time from the database request to the first accentuated pose, and post → pose latency in a
//     requestAnimationFrame loop that posts one replayed input per frame and then keeps the page busy for
//     pageWorkMs (as the app's drawing does), for one frame exchange ('shared' or 'message');
//   frameCosts(url, frames): this thread's render and skinning costs (frame-costs.ts), for the budget table.
import { EngineClient, type Exchange } from '../../src/worker/client.ts';
import { readMotionDatabase } from '../../src/engine/motiondb.ts';
import { INPUT_FLOATS } from '../../src/engine/types.ts';
import { stats, workload } from '../workload.ts';
import type { BenchRequest } from './bench.worker.ts';
import { frameCosts } from './frame-costs.ts';

let benchWorker: Worker | null = null;

function ask(m: BenchRequest): Promise<unknown> {
  benchWorker ??= new Worker(new URL('./bench.worker.ts', import.meta.url), { type: 'module' });
  const w = benchWorker;
  return new Promise((ok, fail) => {
    w.onmessage = (e) => (e.data.ok ? ok(e.data.result) : fail(new Error(e.data.error)));
    w.onerror = (e) => fail(new Error(e.message));
    w.postMessage(m);
  });
}

const nextFrame = () => new Promise<number>((r) => requestAnimationFrame(r));

async function client(url: string, exchange: Exchange, frames: number, pageWorkMs: number) {
  // The replayed input comes from the same database, read here before any timing starts.
  const db = readMotionDatabase(await (await fetch(url)).arrayBuffer());
  const w = workload(db);
  const input = new Float64Array(INPUT_FLOATS);
  const c = new EngineClient({ exchange });
  c.setBody({ height: w.height, armSpan: 0 });
  const latency: number[] = [], engineMs: number[] = [], frameGaps: number[] = [];
  let step = 0, lastSeq = 0, firstPoseMs = NaN, loadMs = NaN, lastRaf = NaN;
  const t0 = performance.now();
  // A query string of its own, so the Worker's request is not answered from the cache the page's read filled.
  c.load(`${url}?first=${Math.random().toString(36).slice(2)}`).then(() => { loadMs = performance.now() - t0; }, () => { /* reported below */ });
  while (latency.length < frames) {
    const t = await nextFrame();
    if (!Number.isNaN(lastRaf)) frameGaps.push(t - lastRaf);
    lastRaf = t;
    if (c.status.state === 'error') throw new Error(`engine: ${c.status.error?.message}`);
    if (performance.now() - t0 > 120_000) throw new Error('client run took over 2 minutes');
    // The app's order: read the newest pose, post this frame's input, draw.
    const l = c.latest;
    if (l && l.seq !== lastSeq) {
      lastSeq = l.seq;
      if (Number.isNaN(firstPoseMs) && l.matchWeight > 0) firstPoseMs = performance.now() - t0;
      if (!Number.isNaN(firstPoseMs)) { latency.push(l.latencyMs); engineMs.push(l.engineMs); }
    }
    w.frame(step++, input);
    c.post(input);
    const busyUntil = performance.now() + pageWorkMs;
    while (performance.now() < busyUntil) { /* the page's own work: drawing */ }
  }
  c.terminate();
  return {
    exchange: c.status.exchange, loadMs, firstPoseMs, pageWorkMs, bootMs: c.status.bootMs ?? NaN, loadStages: c.status.loadStages ?? null,
    latency: stats(latency), engine: stats(engineMs), pageFrame: stats(frameGaps), poses: latency.length,
  };
}

(window as unknown as { __bench: unknown }).__bench = {
  crossOriginIsolated: () => crossOriginIsolated,
  engine: (url: string, frames: number, k: number) => ask({ type: 'frames', url, frames, k }),
  heap: (frames: number) => ask({ type: 'heap', frames }),
  client,
  frameCosts,
};
(window as unknown as { __benchReady: boolean }).__benchReady = true;
