// The Worker protocol and the main-thread client, in Node: the real worker module runs in an in-process
// stand-in for a Worker (messages cloned with their transfer lists, so buffers really detach), and the
// real client drives it. The browser round trip itself is covered by the app's end-to-end tests.
import { afterEach, beforeAll, describe, expect, it, vi } from 'vitest';
import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { EngineClient } from '../src/worker/client.ts';
import type { FromWorker, ToWorker } from '../src/worker/protocol.ts';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { createEngine } from '../src/engine/session.ts';
import { clipInputFrame } from '../src/engine/replay.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';

const root = join(__dirname, '..');
const TINY = join(root, 'tests', 'vectors', 'tiny.cmdb');

/** Serves files under the repo root for the worker's fetch(); anything else is a 404. */
function fakeFetch(url: string, _init?: RequestInit) {
  const path = join(root, url.replace(/^\/+/, ''));
  if (!existsSync(path)) return Promise.resolve(new Response('not found', { status: 404, statusText: 'Not Found' }));
  return Promise.resolve(new Response(readFileSync(path)));
}

/** An in-process Worker: loads a fresh copy of the worker module bound to its own `self`. */
class InProcessWorker {
  onmessage: ((e: MessageEvent<FromWorker>) => void) | null = null;
  onerror: ((e: ErrorEvent) => void) | null = null;
  onmessageerror: (() => void) | null = null;
  terminated = false;
  private scope: { postMessage: (m: FromWorker, t?: Transferable[]) => void; onmessage: ((e: MessageEvent<ToWorker>) => void) | null };
  readonly ready: Promise<void>;

  constructor() {
    this.scope = {
      onmessage: null,
      postMessage: (m, transfer = []) => {
        const copy = structuredClone(m, { transfer });
        setTimeout(() => { if (!this.terminated) this.onmessage?.({ data: copy } as MessageEvent<FromWorker>); }, 0);
      },
    };
    const prev = (globalThis as { self?: unknown }).self;
    (globalThis as { self?: unknown }).self = this.scope;
    vi.resetModules();
    this.ready = import('../src/worker/engine.worker.ts').then(() => { (globalThis as { self?: unknown }).self = prev; });
  }

  postMessage(m: ToWorker, transfer: Transferable[] = []): void {
    if (this.terminated) return;
    const copy = structuredClone(m, { transfer });
    void this.ready.then(() => setTimeout(() => {
      if (this.terminated) return;
      try { this.scope.onmessage?.({ data: copy } as MessageEvent<ToWorker>); }
      catch (err) { this.onerror?.({ message: (err as Error).message, preventDefault() {} } as ErrorEvent); }
    }, 0));
  }

  terminate(): void { this.terminated = true; }
}

const created: InProcessWorker[] = [];
function client(opts: { stallMs?: number; exchange?: 'auto' | 'shared' | 'message' } = {}) {
  return new EngineClient({ createWorker: () => { const w = new InProcessWorker(); created.push(w); return w as unknown as Worker; }, ...opts });
}
const tick = (ms = 5) => new Promise((r) => setTimeout(r, ms));
async function until(cond: () => boolean, what: string, ms = 5000) {
  const t0 = Date.now();
  while (!cond()) { if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${what}`); await tick(); }
}

beforeAll(() => { vi.stubGlobal('fetch', fakeFetch); });
afterEach(() => { for (const w of created.splice(0)) w.terminate(); });

/**
 * Twenty frames of the tiny database through the client, one at a time (each answer awaited, so the worker
 * sees exactly the engine's sequence): every pose equals the engine's own, with its input time and a latency.
 */
async function samePoses(c: EngineClient): Promise<void> {
  const d = readMotionDatabase(readFileSync(TINY));
  const direct = createEngine(d);
  await c.load('tests/vectors/tiny.cmdb');
  const input = new Float64Array(INPUT_FLOATS);
  const want = new Float32Array(POSE_FLOATS);
  for (let f = 0; f < 20; f++) {
    clipInputFrame(d, 0, f, input);
    direct.solve(input, want);
    const before = c.latest?.seq ?? 0;
    c.post(input);
    await until(() => (c.latest?.seq ?? 0) > before, `frame ${f}`);
    expect(Array.from(c.latest!.pose)).toEqual(Array.from(want));
    expect(c.latest!.inputTime).toBe(input[0]);
    expect(c.latest!.latencyMs).toBeGreaterThanOrEqual(0);
  }
}

describe.skipIf(!existsSync(TINY))('engine worker protocol', () => {
  const db = () => readMotionDatabase(readFileSync(TINY));

  it('loads a database and answers frames with poses; latest pose wins and buffers are reused', async () => {
    const c = client();
    const info = await c.load('tests/vectors/tiny.cmdb');
    expect(info.windows).toBe(db().windows);
    expect(c.status.state).toBe('ready');
    // Where the load's time went (the first pose's breakdown in bench:browser): each stage within the whole.
    const st = c.status.loadStages!;
    for (const v of [st.fetchMs, st.readMs, st.engineMs]) { expect(v).toBeGreaterThanOrEqual(0); expect(v).toBeLessThanOrEqual(c.status.loadMs); }
    expect(st.fetchMs + st.readMs + st.engineMs).toBeLessThanOrEqual(c.status.loadMs + 1e-6);
    expect(c.status.bootMs).toBeGreaterThan(0);
    const d = db();
    const input = new Float64Array(INPUT_FLOATS);
    let sent = 0;
    for (let f = 0; f < 40; f++) {
      clipInputFrame(d, 0, f % d.meta.clips[0].frames, input);
      c.post(input); sent++;
      input.fill(NaN); // the client copied the frame: the caller may reuse its array at once
      await tick(1);
    }
    await until(() => (c.latest?.seq ?? 0) >= 10, 'poses');
    const l = c.latest!;
    expect(l.pose.length).toBe(POSE_FLOATS);
    expect(l.pose.every(Number.isFinite)).toBe(true);
    expect(l.latencyMs).toBeGreaterThanOrEqual(0);
    expect(l.seq).toBeLessThanOrEqual(sent);
  });

  it('gives the same pose through the worker as the engine gives directly', async () => {
    await samePoses(client());
  });

  it('a failed load rejects with a typed error, leaves the worker usable, and a good load still works', async () => {
    const c = client();
    await expect(c.load('public/motiondb/no-such.cmdb')).rejects.toMatchObject({ code: expect.any(String) });
    expect(c.status.state).toBe('error');
    expect(c.status.error?.message).toMatch(/no-such\.cmdb/);
    await c.load('tests/vectors/tiny.cmdb');
    expect(c.status.state).toBe('ready');
  });

  it('corrupt bytes give a checksum error, not a hang', async () => {
    const bytes = new Uint8Array(readFileSync(TINY));
    bytes[bytes.length - 3] ^= 0xff;
    vi.stubGlobal('fetch', (url: string) => url.includes('corrupt') ? Promise.resolve(new Response(bytes)) : fakeFetch(url));
    const c = client();
    await expect(c.load('corrupt.cmdb')).rejects.toMatchObject({ code: 'checksum' });
    vi.stubGlobal('fetch', fakeFetch);
  });

  it('a load the worker never answers times out with a typed error instead of hanging', async () => {
    vi.stubGlobal('fetch', (url: string) => url.includes('never') ? new Promise(() => {}) : fakeFetch(url));
    const c = new EngineClient({ createWorker: () => { const w = new InProcessWorker(); created.push(w); return w as unknown as Worker; }, loadTimeoutMs: 100 });
    await expect(c.load('never.cmdb')).rejects.toMatchObject({ code: 'load-timeout' });
    expect(c.status.state).toBe('error');
    vi.stubGlobal('fetch', fakeFetch);
  });

  it('a worker that crashes is replaced and given back its database', async () => {
    const c = client();
    await c.load('tests/vectors/tiny.cmdb');
    const errors: string[] = [];
    c.on('error', (s) => errors.push(s.error!.code));
    c.crashForTest();
    await until(() => c.status.restarts === 1, 'restart');
    expect(errors).toContain('worker-crashed');
    await until(() => c.status.state === 'ready', 'reload after crash');
    expect(c.status.database).toBe(db().meta.name);
    expect(created.length).toBe(2);
  });

  it('Auto loads every activity database given and names the activity it shows', async () => {
    const c = client();
    const info = await c.loadAuto([{ name: 'tiny', url: 'tests/vectors/tiny.cmdb' }, { name: 'boxing', url: 'public/motiondb/boxing.cmdb' }]);
    expect(info.name).toBe('auto');
    const d = db();
    const input = new Float64Array(INPUT_FLOATS);
    for (let f = 0; f < 30; f++) {
      clipInputFrame(d, 0, f % d.meta.clips[0].frames, input);
      const before = c.latest?.seq ?? 0;
      c.post(input);
      await until(() => (c.latest?.seq ?? 0) > before, `frame ${f}`);
    }
    expect(['tiny', 'boxing']).toContain(c.latest!.activity);
    expect(c.latest!.pose.every(Number.isFinite)).toBe(true);
  });

  it('switching database mid-motion crossfades: the first new pose is within 5 cm of the last shown', async () => {
    const box = readMotionDatabase(readFileSync(join(root, 'public', 'motiondb', 'boxing.cmdb')));
    const c = client();
    await c.load('tests/vectors/tiny.cmdb');
    const input = new Float64Array(INPUT_FLOATS);
    const step = async (f: number) => {
      clipInputFrame(box, 0, f, input);
      const before = c.latest?.seq ?? 0;
      c.post(input);
      await until(() => (c.latest?.seq ?? 0) > before, `frame ${f}`);
      return c.latest!.pose.slice();
    };
    let last = new Float32Array(POSE_FLOATS);
    for (let f = 0; f < 60; f++) last = await step(f);
    await c.load('public/motiondb/boxing.cmdb');
    const next = await step(60);
    let worst = 0;
    for (let j = 0; j < POSE_FLOATS / 3; j++) worst = Math.max(worst, Math.hypot(next[3 * j] - last[3 * j], next[3 * j + 1] - last[3 * j + 1], next[3 * j + 2] - last[3 * j + 2]));
    expect(worst).toBeLessThanOrEqual(0.05 + 1e-6);
    // Crossfade 0: the new source shows at once (it differs from the old one by more than 5 cm somewhere).
    c.setParams({ crossfadeSeconds: 0 });
    for (let f = 61; f < 120; f++) last = await step(f);
    await c.load('tests/vectors/tiny.cmdb');
    const jumped = await step(120);
    let jump = 0;
    for (let j = 0; j < POSE_FLOATS / 3; j++) jump = Math.max(jump, Math.hypot(jumped[3 * j] - last[3 * j], jumped[3 * j + 1] - last[3 * j + 1], jumped[3 * j + 2] - last[3 * j + 2]));
    expect(jump).toBeGreaterThan(0.05);
  });

  it('a worker that stops answering is detected and replaced', async () => {
    const c = client({ stallMs: 100 });
    await c.load('tests/vectors/tiny.cmdb');
    const d = db();
    const input = new Float64Array(INPUT_FLOATS);
    clipInputFrame(d, 0, 0, input);
    c.killForTest();
    c.post(input);
    await tick(150);
    c.post(input);
    expect(c.status.restarts).toBe(1);
    await until(() => c.status.state === 'ready', 'reload after stall');
    const before = c.latest?.seq ?? 0;
    c.post(input);
    await until(() => (c.latest?.seq ?? 0) > before, 'pose after restart');
  });
});

describe.skipIf(!existsSync(TINY))('shared-memory exchange (shared-exchange.ts) and its fallback', () => {
  it('through shared memory: the same poses as the engine gives directly, no frame message sent', async () => {
    const c = client({ exchange: 'shared' });
    expect(c.status.exchange).toBe('shared');
    const sent: string[] = [];
    const w = created[created.length - 1];
    const orig = w.postMessage.bind(w);
    w.postMessage = (m: ToWorker, t?: Transferable[]) => { sent.push(m.type); orig(m, t); };
    await samePoses(c);
    expect(sent).not.toContain('frame');
  });

  it('auto picks shared memory only in a cross-origin isolated page', () => {
    expect(client().status.exchange).toBe('message'); // Node: crossOriginIsolated is undefined
    vi.stubGlobal('crossOriginIsolated', true);
    try { expect(client().status.exchange).toBe('shared'); } finally { vi.unstubAllGlobals(); vi.stubGlobal('fetch', fakeFetch); }
  });

  it('falls back to messages when SharedArrayBuffer is missing, even in an isolated page, and still answers', async () => {
    vi.stubGlobal('crossOriginIsolated', true);
    vi.stubGlobal('SharedArrayBuffer', undefined);
    try {
      expect(() => client({ exchange: 'shared' })).toThrow(/SharedArrayBuffer/);
      const c = client();
      expect(c.status.exchange).toBe('message');
      await samePoses(c);
    } finally { vi.unstubAllGlobals(); vi.stubGlobal('fetch', fakeFetch); }
  });
});
