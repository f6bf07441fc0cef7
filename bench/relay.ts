// `npm run bench:relay -- [--json FILE] [--spectators N] [--seconds S] [--rate HZ] [--hostile M]`:
// a load test of the spectator relay on loopback, no browser. One sender streams real 632-byte frames
// at 90 Hz to N spectators (default 50) for S seconds (default 60) while a hostile client sends M
// (default 10 000) malformed and oversized messages spread over the run.
//
// The relay runs in a child process (this file with --serve), exactly as the app mounts it (an HTTP
// server, Relay.handleUpgrade / handleHttp), so its RSS is its own; the clients share this process and
// its clock, so a frame's latency is arrival − the sender's stamp on one clock. The same load goes
// first through a bare `ws` broadcast server (no checks, no limits) in the same run: the ratios say
// what the relay's checks cost on this machine, however busy it is.
import { fork } from 'node:child_process';
import { cpus, loadavg } from 'node:os';
import { createServer } from 'node:http';
import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { WebSocket, WebSocketServer } from 'ws';
import { Relay } from '../src/relay/server.ts';
import { createStreamFrame } from '../src/stream/frame.ts';
import { FrameEncoder, FRAME_BYTES, readSentAt, stampSentAt } from '../src/stream/format.ts';

interface Args { json: string | null; spectators: number; seconds: number; rate: number; hostile: number; baselineSeconds: number }

function parseArgs(argv: string[]): Args {
  const a: Args = { json: null, spectators: 50, seconds: 60, rate: 90, hostile: 10000, baselineSeconds: NaN };
  for (let i = 0; i < argv.length; i++) {
    const v = argv[i], n = () => Number(argv[++i]);
    if (v === '--json') a.json = argv[++i];
    else if (v === '--spectators') a.spectators = n();
    else if (v === '--seconds') a.seconds = n();
    else if (v === '--rate') a.rate = n();
    else if (v === '--hostile') a.hostile = n();
    else if (v === '--baseline-seconds') a.baselineSeconds = n();
    else if (v === '--help' || v === '-h') {
      console.log('usage: npm run bench:relay -- [--json FILE] [--spectators N] [--seconds S] [--rate HZ] [--hostile M] [--baseline-seconds B]');
      process.exit(0);
    } else { console.error(`unknown argument ${v}`); process.exit(2); }
  }
  if (!Number.isFinite(a.baselineSeconds)) a.baselineSeconds = Math.min(a.seconds, 15);
  return a;
}

const now = (): number => performance.timeOrigin + performance.now();

// ---- the server side (child process) ----

type ServerKind = 'relay' | 'baseline';
type ToParent = { type: 'ready'; port: number } | { type: 'stats'; rss: number; heapUsed: number; relay: Relay['stats'] | null };

function serve(kind: ServerKind, spectators: number): void {
  const send = (m: ToParent) => process.send!(m);
  let relay: Relay | null = null;
  const http = createServer((req, res) => { if (relay) relay.handleHttp(req, res, () => { res.statusCode = 404; res.end(); }); else { res.statusCode = 404; res.end(); } });
  if (kind === 'relay') {
    relay = new Relay({ limits: { maxSpectatorsPerRoom: Math.max(64, spectators + 1) } });
    http.on('upgrade', (req, socket, head) => { if (!relay!.handleUpgrade(req, socket, head)) socket.destroy(); });
  } else {
    // The baseline: every binary message from anyone goes to everyone else, nothing checked.
    const wss = new WebSocketServer({ server: http, perMessageDeflate: false });
    wss.on('connection', (ws) => {
      ws.send(JSON.stringify({ type: 'welcome', room: 'BASE' }));
      ws.on('message', (d, isBinary) => { if (isBinary) for (const c of wss.clients) if (c !== ws) c.send(d, { binary: true }); });
    });
  }
  http.listen(0, '127.0.0.1', () => send({ type: 'ready', port: (http.address() as { port: number }).port }));
  process.on('message', (m: { type: string }) => {
    if (m.type !== 'stats') return;
    (globalThis as { gc?: () => void }).gc?.();
    const mem = process.memoryUsage();
    send({ type: 'stats', rss: mem.rss, heapUsed: mem.heapUsed, relay: relay ? { ...relay.stats } : null });
  });
}

// ---- the clients (this process) ----

interface Phase {
  kind: ServerKind;
  seconds: number;
  sent: number;
  delivered: number;
  outOfOrder: number;
  p50LatencyMs: number;
  p99LatencyMs: number;
  maxLatencyMs: number;
  rssGrowthMB: number;
  heapGrowthMB: number;
  relay: Relay['stats'] | null;
  hostileSent: number;
}

function open(url: string): Promise<{ ws: WebSocket; welcome: Promise<{ room: string }> }> {
  const ws = new WebSocket(url, { perMessageDeflate: false });
  const welcome = new Promise<{ room: string }>((ok) => ws.on('message', function first(d, isBinary) {
    if (isBinary) return;
    const m = JSON.parse(d.toString());
    if (m.type === 'welcome') { ws.off('message', first); ok(m); }
  }));
  return new Promise((ok, fail) => { ws.once('open', () => ok({ ws, welcome })); ws.once('error', fail); });
}

/** 10 000 messages a relay must refuse, of every kind: random bytes, near-misses of a frame, oversized, junk text. */
function hostileMessages(count: number, template: Uint8Array): Array<Buffer | string> {
  const out: Array<Buffer | string> = [];
  let seed = 12345;
  const rnd = () => (seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32;
  for (let i = 0; i < count; i++) {
    const k = i % 6;
    if (k === 0) out.push(Buffer.from(Array.from({ length: 1 + Math.floor(rnd() * 700) }, () => Math.floor(rnd() * 256))));
    else if (k === 1) { const b = Buffer.from(template); b[0] = 0x58; out.push(b); } // bad magic
    else if (k === 2) out.push(Buffer.from(template.subarray(0, 1 + Math.floor(rnd() * (template.length - 1))))); // truncated
    else if (k === 3) { const b = Buffer.from(template); b[2] = 9; out.push(b); } // unknown version
    else if (k === 4) out.push(Buffer.alloc(20000 + Math.floor(rnd() * 20000), 0x43)); // oversized, under ws's hard limit
    else out.push(rnd() < 0.5 ? '{"type":"join","room":' : 'x'.repeat(2000)); // junk and oversized control text
  }
  return out;
}

async function runPhase(kind: ServerKind, args: Args, seconds: number): Promise<Phase> {
  const child = fork(fileURLToPath(import.meta.url), ['--serve', kind, String(args.spectators)], { execArgv: ['--expose-gc'] });
  const fromChild = <T extends ToParent['type']>(type: T) => new Promise<Extract<ToParent, { type: T }>>((ok) => {
    const h = (m: ToParent) => { if (m.type === type) { child.off('message', h); ok(m as Extract<ToParent, { type: T }>); } };
    child.on('message', h);
  });
  const { port } = await fromChild('ready');
  const base = `ws://127.0.0.1:${port}/relay`;
  const N = args.spectators, total = Math.ceil(seconds * args.rate);

  const sender = await open(`${base}?role=sender`);
  const room = (await sender.welcome).room;
  // Every latency sample has its slot before the baseline memory is read.
  const latencies = new Float64Array(N * total);
  let samples = 0, delivered = 0, outOfOrder = 0;
  const spectators = await Promise.all(Array.from({ length: N }, () => open(`${base}?role=spectator&room=${room}`)));
  await Promise.all(spectators.map((s) => s.welcome));
  const lastSeq = new Int32Array(N).fill(-1);
  spectators.forEach((s, i) => s.ws.on('message', (d, isBinary) => {
    if (!isBinary) return;
    const b = d as Buffer;
    if (b.length !== FRAME_BYTES.f32) return;
    const seq = b.readUInt32LE(8);
    if (seq === 0xffffffff) return; // the warm-up frame
    const t = now();
    if (seq <= lastSeq[i]) outOfOrder++;
    lastSeq[i] = seq;
    delivered++;
    if (samples < latencies.length) latencies[samples++] = t - readSentAt(b);
  }));
  const hostile = kind === 'relay' ? await open(`${base}?role=spectator&room=${room}`) : null;
  const hostileSender = kind === 'relay' ? await open(`${base}?role=sender`) : null;
  hostile?.ws.on('message', () => {});

  const enc = new FrameEncoder('f32');
  const frame = createStreamFrame();
  frame.flags = 3; frame.engineState = 2;
  frame.seq = 0xffffffff;
  sender.ws.send(Buffer.from(enc.encode(frame))); // warm-up: connections and buffers in place
  await new Promise((r) => setTimeout(r, 1500));
  child.send({ type: 'stats' });
  const before = await fromChild('stats');

  // The hostile client: its messages spread evenly over the run, alternating its two connections.
  const bad = kind === 'relay' ? hostileMessages(args.hostile, enc.encode(frame).slice()) : [];
  let hostileSent = 0;
  const t0 = now(), period = 1000 / args.rate;
  let sent = 0;
  await new Promise<void>((done) => {
    const tick = (): void => {
      const t = now();
      // Catch up frame by frame if a timer fired late (as a headset's frame loop would keep its rate).
      while (sent < total && t0 + sent * period <= t) {
        frame.seq = sent;
        frame.input[0] = sent / args.rate;
        frame.coolmoves[0] = sent * 1e-3;
        const bytes = enc.encode(frame);
        stampSentAt(bytes, now());
        sender.ws.send(bytes);
        sent++;
      }
      const due = Math.min(bad.length, Math.floor((bad.length * (t - t0)) / (seconds * 1000)));
      while (hostileSent < due) { (hostileSent % 2 ? hostile! : hostileSender!).ws.send(bad[hostileSent]); hostileSent++; }
      if (sent >= total) { while (hostileSent < bad.length) { (hostileSent % 2 ? hostile! : hostileSender!).ws.send(bad[hostileSent]); hostileSent++; } done(); return; }
      setTimeout(tick, Math.max(0, t0 + sent * period - now()));
    };
    tick();
  });
  // Let the last frames land.
  const expected = total * N;
  for (let k = 0; k < 200 && delivered < expected; k++) await new Promise((r) => setTimeout(r, 25));
  await new Promise((r) => setTimeout(r, 300));
  child.send({ type: 'stats' });
  const after = await fromChild('stats');
  for (const c of [sender, ...spectators, hostile, hostileSender]) c?.ws.terminate();
  child.kill();

  const lat = latencies.subarray(0, samples).sort();
  const q = (p: number) => (lat.length ? lat[Math.min(lat.length - 1, Math.floor(p * lat.length))] : NaN);
  const r = (v: number) => Math.round(v * 1000) / 1000;
  return {
    kind, seconds, sent, delivered, outOfOrder,
    p50LatencyMs: r(q(0.5)), p99LatencyMs: r(q(0.99)), maxLatencyMs: r(lat.length ? lat[lat.length - 1] : NaN),
    rssGrowthMB: r((after.rss - before.rss) / 2 ** 20), heapGrowthMB: r((after.heapUsed - before.heapUsed) / 2 ** 20),
    relay: after.relay, hostileSent,
  };
}

async function main(): Promise<void> {
  const args = parseArgs(process.argv.slice(2));
  const loadStart = loadavg()[0];
  console.log(`relay bench: 1 sender at ${args.rate} Hz → ${args.spectators} spectators; baseline (bare ws broadcast) ${args.baselineSeconds} s, then the relay ${args.seconds} s with ${args.hostile} hostile messages`);
  const baseline = await runPhase('baseline', { ...args, hostile: 0 }, args.baselineSeconds);
  console.log(`  baseline: ${baseline.delivered}/${baseline.sent * args.spectators} delivered, p50 ${baseline.p50LatencyMs} ms, p99 ${baseline.p99LatencyMs} ms`);
  const relay = await runPhase('relay', args, args.seconds);
  const s = relay.relay!;
  const expected = relay.sent * args.spectators;
  const result = {
    spectators: args.spectators, rateHz: args.rate, seconds: args.seconds,
    sent: relay.sent, delivered: relay.delivered, dropped: expected - relay.delivered,
    malformedRejected: s.malformed + s.oversized,
    p50LatencyMs: relay.p50LatencyMs, p99LatencyMs: relay.p99LatencyMs, rssGrowthMB: relay.rssGrowthMB,
    expectedDeliveries: expected, outOfOrder: relay.outOfOrder, maxLatencyMs: relay.maxLatencyMs,
    hostileSent: relay.hostileSent, relayHeapGrowthMB: relay.heapGrowthMB, frameBytes: FRAME_BYTES.f32,
    relayStats: s,
    baseline: {
      server: 'bare ws broadcast, no checks', seconds: baseline.seconds, sent: baseline.sent, delivered: baseline.delivered,
      p50LatencyMs: baseline.p50LatencyMs, p99LatencyMs: baseline.p99LatencyMs, rssGrowthMB: baseline.rssGrowthMB,
    },
    ratios: { p50: round(relay.p50LatencyMs / baseline.p50LatencyMs), p99: round(relay.p99LatencyMs / baseline.p99LatencyMs) },
    targets: {
      allDelivered: relay.delivered === expected, p99Within30ms: relay.p99LatencyMs <= 30,
      rssGrowthWithin20MB: relay.rssGrowthMB <= 20, hostileAllRejected: s.malformed + s.oversized === relay.hostileSent,
    },
    node: process.version, machine: { cpus: cpus().length, loadAverage1mStart: round(loadStart), loadAverage1mEnd: round(loadavg()[0]) },
    note: 'loopback; the relay in a child process, clients in this one; the machine may be shared (see machine.loadAverage)',
  };
  console.log(`  relay:    ${result.delivered}/${expected} delivered (${result.dropped} dropped, ${result.outOfOrder} out of order), p50 ${result.p50LatencyMs} ms, p99 ${result.p99LatencyMs} ms (×${result.ratios.p99} the baseline's), RSS +${result.rssGrowthMB} MB`);
  console.log(`  hostile:  ${result.malformedRejected} of ${relay.hostileSent} rejected (malformed ${s.malformed}, oversized ${s.oversized})`);
  console.log(`  machine:  ${result.machine.cpus} CPUs, 1-min load average ${result.machine.loadAverage1mStart} → ${result.machine.loadAverage1mEnd}`);
  console.log(`  targets:  ${Object.entries(result.targets).map(([k, v]) => `${k} ${v ? 'met' : 'MISSED'}`).join(', ')}`);
  if (args.json) { mkdirSync(dirname(resolve(args.json)), { recursive: true }); writeFileSync(args.json, JSON.stringify(result, null, 2) + '\n'); }
}

function round(v: number): number { return Math.round(v * 100) / 100; }

const serveAt = process.argv.indexOf('--serve');
if (serveAt >= 0) serve(process.argv[serveAt + 1] as ServerKind, Number(process.argv[serveAt + 2]));
else main().catch((e) => { console.error(e); process.exit(1); });
