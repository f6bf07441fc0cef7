#!/usr/bin/env node
// `npm run bench:browser [-- --json FILE] [--db NAME | --all] [--frames N] [--latency-frames N] [--page-work MS]`
//
// The engine measured where it runs: headless Chromium (playwright-core, /usr/bin/chromium) opens
// bench/browser/index.html from a production Vite build served by `vite preview` with the app's headers
// (vite.config.ts: cross-origin isolated), and, for each database (default: the largest shipped one):
//   - bench.worker.ts times the engine in a module Worker: whole frame and each stage over --frames replay
//     frames, the exact brute-force search of both hands on the same frames (the ratio's baseline), and
//     fetch + read + index time;
//   - the Worker's heap (CDP Runtime.getHeapUsage after a forced GC) before and after 10,000 more frames;
//   - the app's real EngineClient + engine.worker.ts, once per exchange (shared memory, postMessage): the
//     time from the database request to the first accentuated pose, and post → pose latency.
// Every ratio is against a baseline measured in the same page run. Nothing here is asserted by a test.
import { build, preview } from 'vite';
import { chromium } from 'playwright-core';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir, cpus } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const argv = process.argv.slice(2);
const opt = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
if (argv.includes('--help') || argv.includes('-h')) {
  console.log('usage: npm run bench:browser -- [--json FILE] [--db NAME | --all] [--frames N] [--latency-frames N] [--page-work MS] [--k K]');
  process.exit(0);
}
const args = {
  json: opt('--json', null), db: opt('--db', null), all: argv.includes('--all'),
  frames: Number(opt('--frames', 10000)), heapFrames: 10000, latencyFrames: Number(opt('--latency-frames', 600)),
  pageWorkMs: Number(opt('--page-work', 4)), k: opt('--k', null),
};

const index = JSON.parse(readFileSync(join(root, 'public', 'motiondb', 'index.json'), 'utf8'));
let list = index.databases;
if (args.db) list = list.filter((d) => d.name === args.db);
else if (!args.all) list = [list.reduce((a, b) => (b.windows > a.windows ? b : a))];
if (list.length === 0) { console.error(`no database ${args.db} in public/motiondb/index.json`); process.exit(2); }

const outDir = mkdtempSync(join(tmpdir(), 'coolmoves-bench-'));
const configFile = join(root, 'vite.config.ts');
await build({ root, configFile, logLevel: 'warn', build: { outDir, emptyOutDir: true, rollupOptions: { input: { bench: join(root, 'bench', 'browser', 'index.html') } } } });
const server = await preview({ root, configFile, logLevel: 'warn', build: { outDir }, preview: { host: '127.0.0.1', port: 0, strictPort: false, open: false } });
const base = server.resolvedUrls.local[0];
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--no-first-run', '--disable-extensions'],
});

/** The bench Worker's heap over CDP: the browser session attaches to the Worker target and talks through it. */
async function workerHeap(cdp) {
  const { targetInfos } = await cdp.send('Target.getTargets');
  const t = targetInfos.find((x) => x.type === 'worker' && x.url.includes('bench.worker'));
  if (!t) throw new Error(`no bench worker target among ${targetInfos.map((x) => `${x.type} ${x.url}`).join(', ')}`);
  const { sessionId } = await cdp.send('Target.attachToTarget', { targetId: t.targetId, flatten: false });
  let id = 0;
  const pending = new Map();
  const listener = (e) => {
    if (e.sessionId !== sessionId) return;
    const m = JSON.parse(e.message);
    const p = pending.get(m.id);
    if (p) { pending.delete(m.id); m.error ? p.fail(new Error(m.error.message)) : p.ok(m.result); }
  };
  cdp.on('Target.receivedMessageFromTarget', listener);
  const send = (method, params = {}) => new Promise((ok, fail) => {
    const mid = ++id;
    pending.set(mid, { ok, fail });
    cdp.send('Target.sendMessageToTarget', { sessionId, message: JSON.stringify({ id: mid, method, params }) }).catch(fail);
  });
  return {
    async used() { await send('HeapProfiler.collectGarbage'); await send('HeapProfiler.collectGarbage'); return (await send('Runtime.getHeapUsage')).usedSize; },
    async detach() { cdp.off('Target.receivedMessageFromTarget', listener); await cdp.send('Target.detachFromTarget', { sessionId }); },
  };
}

const results = [];
let isolated = null;
try {
  for (const d of list) {
    const context = await browser.newContext({ viewport: { width: 320, height: 200 } });
    const page = await context.newPage();
    page.on('console', (m) => { if (m.type() === 'error') console.error(`page: ${m.text()}`); });
    page.on('pageerror', (e) => console.error(`page error: ${e.message}`));
    await page.goto(`${base}bench/browser/index.html`);
    await page.waitForFunction(() => window.__benchReady === true);
    isolated = await page.evaluate(() => window.__bench.crossOriginIsolated());
    const url = `/motiondb/${d.file}`;
    const k = args.k === null ? undefined : Number(args.k);
    const engine = await page.evaluate(({ url, n, k }) => window.__bench.engine(url, n, k ?? 20), { url, n: args.frames, k });

    const cdp = await browser.newBrowserCDPSession();
    let heapGrowthBytes = NaN, heapError;
    try {
      const heap = await workerHeap(cdp);
      const before = await heap.used();
      await page.evaluate((n) => window.__bench.heap(n), args.heapFrames);
      const after = await heap.used();
      heapGrowthBytes = after - before;
      await heap.detach();
    } catch (e) { heapError = e.message; }
    await cdp.detach();

    const exchanges = {};
    for (const ex of isolated ? ['shared', 'message'] : ['message']) {
      exchanges[ex] = await page.evaluate(({ url, ex, n, work }) => window.__bench.client(url, ex, n, work), { url, ex, n: args.latencyFrames, work: args.pageWorkMs });
    }
    const page3 = await page.evaluate(({ url, n }) => window.__bench.frameCosts(url, n), { url, n: 600 });
    // The exchange the client keeps is whichever is faster at p99 here.
    const best = Object.values(exchanges).reduce((a, b) => (b.latency.p99Ms < a.latency.p99Ms ? b : a));
    await context.close();
    const r = {
      name: engine.name, windows: engine.windows, k: engine.k, backend: engine.backend, frames: engine.frames,
      frame: engine.frame, stages: engine.stages, bruteMedianMs: engine.bruteMedianMs, bruteP99Ms: engine.bruteP99Ms,
      frameVsBrute: engine.frame.medianMs / engine.bruteMedianMs,
      latency: best.latency, exchange: best.exchange, exchanges,
      loadMs: engine.loadMs, fetchMs: engine.fetchMs, readMs: engine.readMs, buildMs: engine.buildMs,
      firstPoseMs: best.firstPoseMs, heapGrowthBytes, heapFrames: args.heapFrames, ...(heapError ? { heapError } : {}),
      timerResolutionMs: engine.timerResolutionMs, page: page3,
    };
    results.push(r);
    const f = (v, n = 3) => (Number.isFinite(v) ? v.toFixed(n) : String(v));
    console.log(`${r.name.padEnd(20)} ${String(r.windows).padStart(6)} win  frame median ${f(r.frame.medianMs)} ms p99 ${f(r.frame.p99Ms)} ms  brute ${f(r.bruteMedianMs)} ms (frame ${f(r.frameVsBrute, 3)}× brute)  load ${f(r.loadMs, 0)} ms  first pose ${f(r.firstPoseMs, 0)} ms  heap +${r.heapGrowthBytes} B / ${r.heapFrames} frames`);
    for (const [ex, v] of Object.entries(exchanges)) {
      console.log(`${''.padEnd(28)}${ex.padEnd(8)} latency median ${f(v.latency.medianMs)} ms p99 ${f(v.latency.p99Ms)} ms (page frame ${f(v.pageFrame.medianMs, 1)} ms, page work ${v.pageWorkMs} ms, load ${f(v.loadMs, 0)} ms, first pose ${f(v.firstPoseMs, 0)} ms)`);
      const st = v.loadStages;
      console.log(`${''.padEnd(36)}first pose: Worker start ${f(v.bootMs, 0)} ms; in the Worker fetch ${st ? f(st.fetchMs, 0) : '?'}, read ${st ? f(st.readMs, 0) : '?'}, engine ${st ? f(st.engineMs, 0) : '?'} ms`);
    }
    console.log(`${''.padEnd(28)}page thread (median/p99 ms): avatar update ${f(page3.avatarUpdate.medianMs)}/${f(page3.avatarUpdate.p99Ms)}, render (2 views) ${f(page3.render.medianMs)}/${f(page3.render.p99Ms)}, skinning ${f(page3.skinning.medianMs)}/${f(page3.skinning.p99Ms)}`);
    console.log(`${''.padEnd(28)}stages (median/p99 ms): ${Object.entries(r.stages).map(([s, v]) => `${s} ${f(v.medianMs, 4)}/${f(v.p99Ms, 4)}`).join(', ')}`);
  }
} finally {
  await browser.close();
  await server.close();
  rmSync(outDir, { recursive: true, force: true });
}

const largest = results.reduce((a, b) => (b.windows > a.windows ? b : a));
const page = largest.exchanges[largest.exchange].pageFrame.medianMs;
const targets = [
  ['frame median ≤ 0.15× brute force (same run)', largest.frameVsBrute <= 0.15, `${largest.frameVsBrute.toFixed(3)}× (${largest.frame.medianMs.toFixed(3)} / ${largest.bruteMedianMs.toFixed(3)} ms)`],
  ['frame p99 ≤ 1 ms', largest.frame.p99Ms <= 1, `${largest.frame.p99Ms.toFixed(3)} ms`],
  ['latency p99 ≤ 11.1 ms + the page frame', largest.latency.p99Ms <= 11.1 + page, `${largest.latency.p99Ms.toFixed(2)} ms (${largest.exchange}; page frame ${page.toFixed(1)} ms)`],
  ['first accentuated pose ≤ 300 ms after the request', largest.firstPoseMs <= 300, `${largest.firstPoseMs.toFixed(0)} ms (Worker load ${largest.loadMs.toFixed(0)} ms)`],
  ['heap growth over 10k frames ≤ 100 KB', largest.heapGrowthBytes <= 100 * 1024, `${largest.heapGrowthBytes} B`],
  ['cross-origin isolated', isolated === true, String(isolated)],
];
console.log(`\ntargets (${largest.name}, Chromium ${browser.version?.() ?? ''}, ${cpus().length} × ${cpus()[0]?.model ?? '?'})`);
for (const [t, ok, v] of targets) console.log(`  ${ok ? 'met ' : 'MISS'}  ${t}: ${v}`);
if (args.json) {
  mkdirSync(dirname(resolve(args.json)), { recursive: true });
  writeFileSync(args.json, JSON.stringify({
    crossOriginIsolated: isolated, date: new Date().toISOString(), cpus: `${cpus().length} × ${cpus()[0]?.model ?? '?'}`,
    frames: args.frames, latencyFrames: args.latencyFrames, pageWorkMs: args.pageWorkMs, databases: results, largest: largest.name,
    targets: targets.map(([t, ok, v]) => ({ target: t, met: ok, value: v })),
  }, null, 2) + '\n');
  console.log(`\nwrote ${args.json}`);
}
