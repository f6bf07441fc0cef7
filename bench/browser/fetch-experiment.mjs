#!/usr/bin/env node
// Why the first pose waits on the download (docs/performance.md, "Where the first pose's time goes"): the
// largest database fetched in headless Chromium from `vite preview` of the build, three times each, with a
// fresh query string every time (a cold request), from the page and from a Worker, with the default HTTP
// cache mode and with `cache: 'no-store'`. Run `npx vite build` first, then `node bench/browser/fetch-experiment.mjs`.
// Its 150–600 ms from a Worker (fifth session) were the server gzipping the untyped file on every request, not
// Chromium: with src/serve/binary-types.ts a cold fetch from a Worker took 32–51 ms (six fetches, session 6). From
// the page it still took 444–742 ms: that page's main thread is busy drawing the app in software, which is why the
// app fetches its databases in the engine Worker (docs/performance.md).
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
const srv = spawn('npx', ['vite', 'preview', '--port', '4198', '--strictPort'], { cwd: new URL('../..', import.meta.url).pathname, stdio: 'ignore' });
await new Promise((r) => setTimeout(r, 4000));
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium', headless: true, args: ['--no-sandbox'] });
const page = await browser.newPage();
await page.goto('http://127.0.0.1:4198/');
const r = await page.evaluate(async () => {
  const url = '/motiondb/basketball.cmdb';
  const out = {};
  const t = async (label, opts) => { const t0 = performance.now(); const b = await (await fetch(`${url}?r=${Math.random()}`, opts)).arrayBuffer(); out[label] = (out[label] ?? []).concat(+(performance.now() - t0).toFixed(1)); return b.byteLength; };
  for (let i = 0; i < 3; i++) { await t('page default'); await t('page no-store', { cache: 'no-store' }); }
  const src = `onmessage = async (e) => { const out = {}; const url = e.data;
    const t = async (label, opts) => { const t0 = performance.now(); const b = await (await fetch(url + '?r=' + Math.random(), opts)).arrayBuffer(); (out[label] ??= []).push(+(performance.now() - t0).toFixed(1)); };
    for (let i = 0; i < 3; i++) { await t('worker default'); await t('worker no-store', { cache: 'no-store' }); }
    postMessage(out); };`;
  const w = new Worker(URL.createObjectURL(new Blob([src], { type: 'text/javascript' })));
  const wr = await new Promise((res) => { w.onmessage = (e) => res(e.data); w.postMessage(new URL(url, location.href).href); });
  return { ...out, ...wr, isolated: crossOriginIsolated };
});
console.log(r);
await browser.close(); srv.kill();
