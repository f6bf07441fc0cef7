// Builds the app once with Vite's JS API into a temp outDir and serves it with `vite preview` on a
// free port, relay included; the URL reaches the test files through Vitest's provide/inject.
import { build, preview, type PreviewServer } from 'vite';
import { mkdtempSync, rmSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import type { TestProject } from 'vitest/node';

declare module 'vitest' {
  export interface ProvidedContext { baseURL: string }
}

const root = resolve(import.meta.dirname, '..', '..');

function freePort(): Promise<number> {
  return new Promise((ok, fail) => {
    const s = createServer();
    s.once('error', fail);
    s.listen(0, '127.0.0.1', () => { const a = s.address(); s.close(() => ok(typeof a === 'object' && a ? a.port : 0)); });
  });
}

export default async function setup(project: TestProject): Promise<() => Promise<void>> {
  const outDir = mkdtempSync(join(tmpdir(), 'coolmoves-e2e-'));
  const t0 = Date.now();
  await build({ root, configFile: join(root, 'vite.config.ts'), logLevel: 'warn', build: { outDir, emptyOutDir: true } });
  const port = await freePort();
  // The relay (src/relay/) is mounted on this preview server by vite.config.ts's plugin, as on every
  // server that serves the page; its test hook (POST /relay/_test/restart) is on for relay.e2e.ts.
  process.env.COOLMOVES_RELAY_TEST_HOOKS = '1';
  const server: PreviewServer = await preview({
    root, configFile: join(root, 'vite.config.ts'), logLevel: 'warn',
    build: { outDir }, preview: { host: '127.0.0.1', port, strictPort: true, open: false },
  });
  const baseURL = `http://127.0.0.1:${port}/`;
  console.log(`e2e: built in ${((Date.now() - t0) / 1000).toFixed(1)} s, serving ${baseURL}`);
  project.provide('baseURL', baseURL);
  return async () => {
    await server.close();
    rmSync(outDir, { recursive: true, force: true });
  };
}
