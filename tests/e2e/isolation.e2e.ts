// Cross-origin isolation in every way the app is served: `vite preview` of a build (the suite's own
// server, global-setup.ts), the dev server of `npm start`, and `npm run serve:quest` in its dev and --build
// modes. Each must answer with COOP same-origin + COEP credentialless, so `crossOriginIsolated` is true and
// the engine's shared-memory exchange is used; a page served without them falls back to postMessage.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser } from 'playwright-core';
import { createServer as createVite } from 'vite';
import { spawn, type ChildProcess } from 'node:child_process';
import { join } from 'node:path';
import { statSync } from 'node:fs';
import { ErrorLog, launch, openPage, ROOT, VIEWPORT } from './helpers.ts';

let browser: Browser;
beforeAll(async () => { browser = await launch(); });
afterAll(async () => { await browser?.close(); });

/** Opens `url`, returns the page's crossOriginIsolated and, when `app`, the engine's exchange once ready. */
async function probe(url: string, app: boolean): Promise<{ isolated: boolean; exchange?: string }> {
  const context = await browser.newContext({ viewport: VIEWPORT, ignoreHTTPSErrors: true });
  try {
    if (!app) {
      // The document's own response headers decide crossOriginIsolated: no need to wait for a dev server to
      // transform every module (slow on a loaded machine).
      const page = await context.newPage();
      await page.goto(url, { waitUntil: 'commit', timeout: 90_000 });
      return { isolated: await page.evaluate(() => crossOriginIsolated) };
    }
    const log = new ErrorLog();
    const page = await openPage(context, url, log, 'isolation');
    await page.waitForFunction(() => (window as any).__coolmoves.snapshot().engine?.state === 'ready', null, { timeout: 30_000 });
    const r = await page.evaluate(() => ({ isolated: crossOriginIsolated, exchange: (window as any).__coolmoves.snapshot().engine?.exchange }));
    // The relay is shared by the suite's files, and two of them restart it on purpose: its handshake errors are not this test's.
    expect(log.errors.filter((e) => !/WebSocket connection to .*\/relay/.test(e))).toEqual([]);
    return r;
  } finally { await context.close(); }
}

/** Starts `node scripts/serve-quest.mjs …` and resolves with its local URL once it prints it. */
function serveQuest(args: string[]): Promise<{ url: string; child: ChildProcess }> {
  return new Promise((ok, fail) => {
    const child = spawn(process.execPath, [join(ROOT, 'scripts', 'serve-quest.mjs'), '--port', '0', ...args], { cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    const timer = setTimeout(() => { child.kill(); fail(new Error(`serve-quest ${args.join(' ')} printed no URL:\n${out}`)); }, 80_000);
    const read = (b: Buffer) => {
      out += b.toString();
      const m = /local: (https:\/\/localhost:\d+\/)/.exec(out);
      if (m) { clearTimeout(timer); ok({ url: m[1], child }); }
    };
    child.stdout!.on('data', read);
    child.stderr!.on('data', read);
    child.once('exit', (code) => { clearTimeout(timer); fail(new Error(`serve-quest exited with ${code}:\n${out}`)); });
  });
}

function stop(child: ChildProcess): Promise<void> {
  return new Promise((ok) => { if (child.exitCode !== null) return ok(); child.once('exit', () => ok()); child.kill('SIGTERM'); });
}

describe('cross-origin isolation', () => {
  it('vite preview of the build (the suite\'s server): isolated, and the engine exchanges frames through shared memory', async () => {
    const r = await probe(`${inject('baseURL')}?aa=0`, true);
    expect(r).toEqual({ isolated: true, exchange: 'shared' });
  });

  it('`npm start` (the Vite dev server with vite.config.ts): isolated', async () => {
    const server = await createVite({ root: ROOT, configFile: join(ROOT, 'vite.config.ts'), logLevel: 'warn', server: { port: 0, strictPort: false } });
    await server.listen();
    try {
      const url = server.resolvedUrls!.local[0];
      expect((await probe(url, false)).isolated).toBe(true);
    } finally { await server.close(); }
  }, 120_000);

  it('`npm run serve:quest` (HTTPS dev server): isolated', async () => {
    const { url, child } = await serveQuest([]);
    try { expect((await probe(url, false)).isolated).toBe(true); } finally { await stop(child); }
  }, 120_000);

  it('`npm run serve:quest -- --build` (HTTPS, built, vite preview): isolated', async () => {
    const { url, child } = await serveQuest(['--build', '--out', join(ROOT, 'test-results', 'serve-quest-dist')]);
    try { expect((await probe(url, false)).isolated).toBe(true); } finally { await stop(child); }
  }, 180_000);
});

describe('binary files are served as binary (src/serve/binary-types.ts)', () => {
  // The compression middleware of `vite preview` gzips whatever it takes for text, an empty type included: the
  // 3.2 MB database then took 145–175 ms to serve instead of 13–28. Node's fetch asks for gzip like a browser.
  const get = (path: string) => fetch(new URL(path, inject('baseURL')), { headers: { 'accept-encoding': 'gzip, deflate, br' } });

  it('the databases and the avatar: their own type, no content encoding, every byte', async () => {
    for (const [path, type] of [['motiondb/basketball.cmdb', 'application/octet-stream'], ['avatars/Godette_vrm_v4.vrm', 'model/gltf-binary']]) {
      const r = await get(`${path}?r=${Math.random()}`);
      expect(r.status).toBe(200);
      expect(r.headers.get('content-type')).toBe(type);
      expect(r.headers.get('content-encoding')).toBeNull();
      const bytes = (await r.arrayBuffer()).byteLength;
      expect(bytes).toBe(statSync(join(ROOT, 'public', path)).size);
    }
  });

  it('while text still is compressed (the check above can fail)', async () => {
    const html = await (await get('')).text();
    const js = /src="([^"]+\.js)"/.exec(html)?.[1];
    expect(js).toBeTruthy();
    const r = await get(js!);
    expect(r.headers.get('content-encoding')).toBe('gzip');
  });
});

