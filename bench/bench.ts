// `npm run bench`: the engine's speed and memory on every shipped database, as a table (and --json FILE).
// Every figure that has a target is measured against a baseline in the same run (exact brute force for
// the search), so a slower or busier machine moves both sides together. No test depends on these times.
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { PerformanceObserver } from 'node:perf_hooks';
import { Session } from 'node:inspector';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { createEngine } from '../src/engine/session.ts';
import { DEFAULT_ACCENT_PARAMS, STAGES } from '../src/engine/accentuate.ts';
import { windowHeadHeights, withHeadHeight } from '../src/engine/head-height.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { DEFAULT_BACKEND } from '../src/engine/search/build.ts';
import { benchSearchFolds, leaveOneGroupOut } from './search.ts';
import { benchIk } from './ik.ts';
import { pingPongFrame, longestClip } from '../src/engine/replay.ts';
import { AutoSolver } from '../src/engine/auto.ts';
import { applyWorkload, stats, workload } from './workload.ts';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');

interface Args { json: string | null; frames: number; db: string | null; k: number; quick: boolean; allocSites: number }
function parseArgs(argv: string[]): Args {
  const a: Args = { json: null, frames: 10000, db: null, k: DEFAULT_ACCENT_PARAMS.kLeft, quick: false, allocSites: 0 };
  for (let i = 0; i < argv.length; i++) {
    const v = argv[i];
    if (v === '--json') a.json = argv[++i];
    else if (v === '--frames') a.frames = Number(argv[++i]);
    else if (v === '--db') a.db = argv[++i];
    else if (v === '--k') a.k = Number(argv[++i]);
    else if (v === '--quick') a.quick = true;
    else if (v === '--alloc-sites') a.allocSites = Number(argv[++i]);
    else if (v === '--help' || v === '-h') {
      console.log('usage: npm run bench -- [--json FILE] [--frames N] [--db NAME] [--k K] [--quick: the default and brute backends only in the backend table]\n' +
        '  [--alloc-sites N: print the N call stacks that allocated most in the allocation measurement]');
      process.exit(0);
    } else { console.error(`unknown argument ${v}`); process.exit(2); }
  }
  return a;
}

/**
 * What `fn` allocates, two ways: the garbage collections that happen while it runs, and the bytes V8's
 * sampling heap profiler sees allocated (including objects already collected again), which resolves a
 * few bytes per frame where a GC count only says "none worth collecting yet".
 */
async function measureAllocation(fn: () => void, frames: number, sites = 0): Promise<{ gcs: number; heapGrowthBytes: number; sampledBytes: number; sites: string[] }> {
  const gc = (globalThis as { gc?: () => void }).gc;
  // The forced collection comes first and its report is let through before counting starts, so it is
  // not counted as one of fn's.
  gc?.();
  await new Promise((r) => setTimeout(r, 50));
  let gcs = 0;
  const obs = new PerformanceObserver((list) => { gcs += list.getEntries().length; });
  obs.observe({ entryTypes: ['gc'] });
  const before = process.memoryUsage().heapUsed;
  fn();
  const after = process.memoryUsage().heapUsed;
  await new Promise((r) => setTimeout(r, 50)); // let the observer deliver
  obs.disconnect();

  const session = new Session();
  session.connect();
  const post = <T>(method: string, params: object = {}) =>
    new Promise<T>((res, rej) => session.post(method, params, (err, r) => (err ? rej(err) : res(r as T))));
  await post('HeapProfiler.enable');
  await post('HeapProfiler.startSampling', { samplingInterval: 128, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true });
  fn();
  const { profile } = await post<{ profile: { head: ProfileNode } }>('HeapProfiler.stopSampling');
  session.disconnect();
  let sampledBytes = 0;
  const walk = (n: ProfileNode) => { sampledBytes += n.selfSize; n.children.forEach(walk); };
  walk(profile.head);
  return { gcs, heapGrowthBytes: after - before, sampledBytes, sites: sites > 0 ? allocationSites(profile.head, frames, sites) : [] };
}
interface ProfileNode { selfSize: number; children: ProfileNode[]; callFrame: { functionName: string; url: string; lineNumber: number } }

/**
 * The `n` call stacks (innermost four frames) that allocated most in a sampling heap profile, in bytes per
 * frame: where a "B/frame" figure comes from. A stack whose innermost frame calls a builtin such as Math.sqrt
 * is running unoptimised (optimised code inlines those), which boxes every double it touches.
 */
function allocationSites(head: ProfileNode, frames: number, n: number): string[] {
  const rows: Array<[number, string]> = [];
  const walk = (node: ProfileNode, stack: string[]) => {
    const c = node.callFrame;
    const here = [...stack, `${c.functionName || '(anonymous)'} ${c.url.split('/').slice(-2).join('/')}:${c.lineNumber + 1}`];
    if (node.selfSize > 0) rows.push([node.selfSize, here.slice(-4).reverse().join(' ← ')]);
    for (const child of node.children) walk(child, here);
  };
  walk(head, []);
  return rows.sort((a, b) => b[0] - a[0]).slice(0, n).map(([bytes, where]) => `${(bytes / frames).toFixed(1).padStart(8)} B/frame  ${where}`);
}

async function benchDatabase(name: string, file: string, args: Args) {
  const bytes = readFileSync(file);
  const t0 = performance.now();
  const db: MotionDatabase = readMotionDatabase(bytes);
  const readMs = performance.now() - t0;
  const t1 = performance.now();
  const engine = createEngine(db, { params: { kLeft: args.k, kRight: args.k } });
  const buildMs = performance.now() - t1;
  const loadMs = readMs + buildMs;

  // The user (workload.ts, shared with bench:browser), and beside the engine one on the exact brute-force
  // backend fed the same frames: its search stage, timed frame by frame interleaved with the engine's, is
  // the whole frame's baseline (the same queries at the same moment, so a busy machine slows both alike).
  const work = workload(db);
  applyWorkload(engine, work);
  const brute = createEngine(db, { params: { kLeft: args.k, kRight: args.k }, backend: 'brute' });
  applyWorkload(brute, work);
  const clip = work.clip;
  const clipReplayFrame = (_d: MotionDatabase, _c: number, step: number, o: Float64Array) => work.frame(step, o);
  const input = new Float64Array(24);
  const out = new Float32Array(POSE_FLOATS);
  const acc = engine.accentuator;

  // Warm up the JIT, then time every frame and every stage.
  for (let f = 0; f < 500; f++) { clipReplayFrame(db, clip, f, input); engine.solve(input, out); brute.solve(input, out); }
  const n = args.frames;
  const frameMs = new Float64Array(n), bruteSearchMs = new Float64Array(n);
  const stageMs = STAGES.map(() => new Float64Array(n));
  const searchStage = STAGES.indexOf('search');
  acc.profile = true;
  brute.accentuator.profile = true;
  for (let f = 0; f < n; f++) {
    clipReplayFrame(db, clip, f + 500, input);
    const s = performance.now();
    engine.solve(input, out);
    frameMs[f] = performance.now() - s;
    for (let i = 0; i < STAGES.length; i++) stageMs[i][f] = acc.timings[i];
    brute.solve(input, out);
    bruteSearchMs[f] = brute.accentuator.timings[searchStage];
  }
  acc.profile = false;
  // Without the profiler's clock reads: whole frames only, batched so the timer's resolution doesn't matter.
  const batch = 100, batches = Math.floor(n / batch);
  const batchMs = new Float64Array(batches);
  for (let b = 0; b < batches; b++) {
    const s = performance.now();
    for (let i = 0; i < batch; i++) { clipReplayFrame(db, clip, b * batch + i, input); engine.solve(input, out); }
    batchMs[b] = (performance.now() - s) / batch;
  }
  // Steady state: V8 re-optimises the last rarely-taken paths over the first tens of thousands of frames.
  for (let f = 0; f < 30000; f++) { clipReplayFrame(db, clip, f, input); engine.solve(input, out); }
  const alloc = await measureAllocation(() => {
    for (let f = 0; f < n; f++) { clipReplayFrame(db, clip, f, input); engine.solve(input, out); }
  }, n, args.allocSites);
  if (alloc.sites.length) console.log(`${name}: where the sampled bytes come from (innermost first)\n${alloc.sites.join('\n')}`);

  // Search backends side by side on this database's real queries, both hands, pooled over folds that
  // hold out one clip each (a query never finds its own windows); a single-clip database is split in
  // halves. An index then holds nearly the whole database, as the app's does.
  const heights = windowHeadHeights(db);
  const weight = DEFAULT_ACCENT_PARAMS.heightWeight;
  const group = new Int32Array(db.windows);
  const single = db.meta.clips.length < 2;
  for (let w = 0; w < db.windows; w++) {
    group[w] = single ? (db.windowFrame[w] * 2 >= db.meta.clips[db.windowClip[w]].frames ? 1 : 0) : db.windowClip[w];
  }
  const groups = [...new Set(group)].sort((a, b) => a - b);
  const maxQ = 300, step = Math.max(1, Math.floor(db.windows / maxQ));
  const folds = [db.left, db.right].flatMap((h) => {
    // The features the engine searches: the hand's, with the head-height group when it is on.
    const hand = weight > 0 ? withHeadHeight(h, heights, weight) : h;
    return leaveOneGroupOut(hand, group, groups, (row) => row % step === 0);
  });
  const search = benchSearchFolds(folds, args.k, args.quick ? { variants: ['brute', 'flat-kdtree'] } : {});
  const queryCount = folds.reduce((n, f) => n + f.queries.length / f.features.dims, 0);
  // The engine's index is the default backend in its default (exact) mode.
  const defaultName = engine.backend || DEFAULT_BACKEND;
  const def = search.find((r) => r.backend === defaultName && r.exact) ?? search.find((r) => r.backend === defaultName) ?? search[0];
  const bruteRow = search.find((r) => r.backend === 'brute')!;

  return {
    name, windows: db.windows, frames: db.frames, clips: db.meta.clips.length,
    heldOutClip: db.meta.clips[clip].name, k: args.k, backend: engine.backend,
    loadMs, readMs, buildMs,
    frame: { ...stats(frameMs), batchedMeanMs: stats(batchMs).medianMs },
    bruteMedianMs: stats(bruteSearchMs).medianMs, frameVsBrute: stats(frameMs).medianMs / stats(bruteSearchMs).medianMs,
    stages: Object.fromEntries(STAGES.map((s, i) => [s, stats(stageMs[i])])),
    alloc: { frames: n, gcs: alloc.gcs, heapGrowthBytes: alloc.heapGrowthBytes, bytesPerFrame: alloc.sampledBytes / n },
    search: {
      backend: def.label ?? def.backend, medianMs: def.medianUs / 1000, p99Ms: def.p99Us / 1000,
      bruteMedianMs: bruteRow.medianUs / 1000, speedupVsBrute: def.speedupVsBrute, recall: def.recall,
      queries: queryCount, folds: folds.length, backends: search,
    },
  };
}

/**
 * Auto (engine/auto.ts) over every activity database against the largest database's own engine, on the
 * same replay in the same run: the ratio is what choosing the activity costs; and its allocation.
 */
export async function benchAuto(dir: string, list: { name: string; file: string; kind?: string }[], largest: string, args: Args) {
  const acts = list.filter((d) => d.kind === 'activity');
  if (acts.length < 2) return null;
  const dbs = acts.map((d) => ({ name: d.name, db: readMotionDatabase(readFileSync(join(dir, d.file))) }));
  const main = dbs.find((d) => d.name === largest) ?? dbs[0];
  const auto = new AutoSolver(dbs.map((d) => ({ name: d.name, session: createEngine(d.db) })));
  const single = createEngine(main.db);
  const clip = longestClip(main.db), frames = main.db.meta.clips[clip].frames;
  const from = main.db.meta.clips.length < 2 ? Math.floor(frames / 2) : 0;
  single.excludeClip(clip, from, frames);
  auto.activities.find((a) => a.name === main.name)!.session.excludeClip(clip, from, frames);
  const input = new Float64Array(24), out = new Float32Array(POSE_FLOATS);
  const run = (solver: { solve: (i: Float64Array, o: Float32Array) => void }, n: number, at = 0) => {
    for (let f = 0; f < n; f++) { pingPongFrame(main.db, clip, at + f, input, from, frames); solver.solve(input, out); }
  };
  run(auto, 2000); run(single, 2000);
  const batch = 100, batches = Math.max(1, Math.floor(args.frames / batch));
  const a = new Float64Array(batches), s1 = new Float64Array(batches);
  for (let b = 0; b < batches; b++) {
    let t = performance.now(); run(auto, batch, b * batch); a[b] = (performance.now() - t) / batch;
    t = performance.now(); run(single, batch, b * batch); s1[b] = (performance.now() - t) / batch;
  }
  run(auto, 20000);
  const alloc = await measureAllocation(() => run(auto, args.frames), args.frames);
  const am = stats(a).medianMs, sm = stats(s1).medianMs;
  return { activities: dbs.map((d) => d.name), replay: `${main.name} ${main.db.meta.clips[clip].name}`, autoMs: am, singleMs: sm, ratio: am / sm, gcs: alloc.gcs, bytesPerFrame: alloc.sampledBytes / args.frames };
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const dir = join(root, 'public', 'motiondb');
  const index = JSON.parse(readFileSync(join(dir, 'index.json'), 'utf8')) as { databases: { name: string; file: string }[] };
  const list = index.databases.filter((d) => !args.db || d.name === args.db);
  if (list.length === 0) { console.error(`no database ${args.db} in ${dir}/index.json`); process.exit(2); }
  console.log(`CoolMoves XR benchmark — Node ${process.version}, ${args.frames} frames per database, k = ${args.k}`);
  if (!(globalThis as { gc?: unknown }).gc) console.log('(run with --expose-gc for exact allocation figures; npm run bench does)');
  const results = [];
  for (const d of list) {
    const r = await benchDatabase(d.name, join(dir, d.file), args);
    results.push(r);
    console.log(
      `${r.name.padEnd(20)} ${String(r.windows).padStart(6)} win  frame median ${r.frame.medianMs.toFixed(3)} ms p99 ${r.frame.p99Ms.toFixed(3)} ms (${r.frameVsBrute.toFixed(3)}× brute ${r.bruteMedianMs.toFixed(3)} ms)` +
      `  search ${r.search.backend} ${r.search.medianMs.toFixed(3)} ms (brute ${r.search.bruteMedianMs.toFixed(3)} ms, ${r.search.speedupVsBrute.toFixed(1)}×, recall ${r.search.recall.toFixed(3)})` +
      `  load ${r.loadMs.toFixed(0)} ms  GCs ${r.alloc.gcs}, ${r.alloc.bytesPerFrame.toFixed(1)} B/frame`);
  }
  const ik = benchIk();
  const largest = results.reduce((a, b) => (b.windows > a.windows ? b : a));
  const auto = args.db ? null : await benchAuto(dir, index.databases, largest.name, args);
  if (auto) {
    console.log(`\nAuto over ${auto.activities.join(', ')} (replaying ${auto.replay}): ${auto.autoMs.toFixed(3)} ms a frame, ` +
      `${auto.ratio.toFixed(2)}× the ${largest.name} engine alone (${auto.singleMs.toFixed(3)} ms) in the same run; GCs ${auto.gcs}, ${auto.bytesPerFrame.toFixed(1)} B/frame sampled`);
  }
  console.log('\nLargest database:', largest.name);
  console.log('stage            median ms   p99 ms');
  for (const [s, v] of Object.entries(largest.stages)) console.log(`${s.padEnd(16)} ${v.medianMs.toFixed(4).padStart(9)} ${v.p99Ms.toFixed(4).padStart(8)}`);
  console.log(`${'whole frame'.padEnd(16)} ${largest.frame.medianMs.toFixed(4).padStart(9)} ${largest.frame.p99Ms.toFixed(4).padStart(8)}   (batched mean ${largest.frame.batchedMeanMs.toFixed(4)} ms)`);
  console.log(`${'IK solve'.padEnd(16)} ${(ik.medianUs / 1000).toFixed(4).padStart(9)} ${(ik.p99Us / 1000).toFixed(4).padStart(8)}`);
  console.log('\nsearch backends on', largest.name, `(k = ${args.k}, both hands, ${largest.search.queries} queries over ${largest.search.folds} leave-one-clip-out folds)`);
  console.log('backend                build ms  median µs   p99 µs  recall  vs brute');
  for (const b of largest.search.backends) {
    console.log(`${(b.label ?? b.backend).padEnd(22)} ${b.buildMs.toFixed(1).padStart(8)} ${b.medianUs.toFixed(1).padStart(10)} ${b.p99Us.toFixed(1).padStart(8)} ${b.recall.toFixed(3).padStart(7)} ${b.speedupVsBrute.toFixed(2).padStart(8)}×`);
  }
  const targets = [
    ['frame median ≤ 0.15× the brute-force search of both hands (same frames, same run)', largest.frameVsBrute <= 0.15, `${largest.frameVsBrute.toFixed(3)}× (${largest.frame.medianMs.toFixed(3)} / ${largest.bruteMedianMs.toFixed(3)} ms)`],
    ['frame median ≤ 0.25 ms', largest.frame.medianMs <= 0.25, `${largest.frame.medianMs.toFixed(3)} ms`],
    ['frame p99 ≤ 1 ms', largest.frame.p99Ms <= 1, `${largest.frame.p99Ms.toFixed(3)} ms`],
    ['default search ≥ 5× brute at recall ≥ 0.95', largest.search.speedupVsBrute >= 5 && largest.search.recall >= 0.95, `${largest.search.speedupVsBrute.toFixed(1)}×, recall ${largest.search.recall.toFixed(3)}`],
    ['no allocation per frame (no GC in 10k frames)', largest.alloc.gcs === 0, `${largest.alloc.gcs} GCs, ${largest.alloc.bytesPerFrame.toFixed(1)} bytes/frame sampled`],
    ['load + index build ≤ 300 ms', largest.loadMs <= 300, `${largest.loadMs.toFixed(0)} ms`],
  ] as const;
  console.log('\ntargets (largest database)');
  for (const [t, ok, v] of targets) console.log(`  ${ok ? 'met ' : 'MISS'}  ${t}: ${v}`);
  if (args.json) {
    mkdirSync(dirname(resolve(args.json)), { recursive: true });
    writeFileSync(args.json, JSON.stringify({ node: process.version, frames: args.frames, k: args.k, databases: results, ik, auto, largest: largest.name, targets: targets.map(([t, ok, v]) => ({ target: t, met: ok, value: v })) }, null, 2) + '\n');
    console.log(`\nwrote ${args.json}`);
  }
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main().catch((e) => { console.error(e); process.exit(1); });
