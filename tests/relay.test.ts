// The relay server (src/relay/server.ts) on a real HTTP server and real `ws` sockets: rooms and codes,
// the Origin check, malformed/oversized/flooding input dropped and counted without disturbing the
// others, limits on rooms and spectators, backpressure, expiry, and a restart.
import { afterEach, describe, expect, it } from 'vitest';
import { createServer, type Server } from 'node:http';
import { WebSocket } from 'ws';
import { Relay, type RelayOptions } from '../src/relay/server.ts';
import { CloseCode, CODE_PATTERN, ROOMS_PATH } from '../src/relay/protocol.ts';
import { createStreamFrame } from '../src/stream/frame.ts';
import { decodeFrame, encodeEvent, encodeFrame, FRAME_BYTES } from '../src/stream/format.ts';

interface Peer {
  ws: WebSocket;
  control: any[];
  binary: Buffer[];
  closed: Promise<{ code: number; reason: string }>;
  status?: number;
}

let servers: Array<{ http: Server; relay: Relay }> = [];
afterEach(async () => {
  for (const s of servers) { s.relay.close(); await new Promise((r) => s.http.close(r)); }
  servers = [];
});

async function start(opts: RelayOptions = {}): Promise<{ relay: Relay; port: number; url: string }> {
  const relay = new Relay(opts);
  const http = createServer((req, res) => relay.handleHttp(req, res, () => { res.statusCode = 404; res.end(); }));
  http.on('upgrade', (req, socket, head) => { if (!relay.handleUpgrade(req, socket, head)) socket.destroy(); });
  await new Promise<void>((r) => http.listen(0, '127.0.0.1', r));
  servers.push({ http, relay });
  const port = (http.address() as { port: number }).port;
  return { relay, port, url: `ws://127.0.0.1:${port}/relay` };
}

function connect(url: string, headers: Record<string, string> = {}): Promise<Peer> {
  const ws = new WebSocket(url, { headers });
  const peer: Peer = { ws, control: [], binary: [], closed: new Promise((r) => ws.on('close', (code, reason) => r({ code, reason: reason.toString() }))) };
  ws.on('message', (d, isBinary) => { if (isBinary) peer.binary.push(d as Buffer); else peer.control.push(JSON.parse(d.toString())); });
  return new Promise((ok, fail) => {
    ws.on('open', () => ok(peer));
    ws.on('unexpected-response', (_req, res) => { peer.status = res.statusCode; ok(peer); });
    ws.on('error', (e) => { if (peer.status === undefined) fail(e); });
  });
}

async function until(pred: () => boolean, ms = 3000): Promise<void> {
  const t0 = Date.now();
  while (!pred()) { if (Date.now() - t0 > ms) throw new Error('timed out'); await new Promise((r) => setTimeout(r, 5)); }
}

const welcome = (p: Peer) => p.control.find((m) => m.type === 'welcome');

function frame(seq: number): Buffer {
  const f = createStreamFrame();
  f.seq = seq; f.input[0] = seq / 90; f.coolmoves[3] = seq * 0.001;
  return Buffer.from(encodeFrame(f));
}

async function room(url: string): Promise<{ sender: Peer; code: string; token: string }> {
  const sender = await connect(`${url}?role=sender`);
  await until(() => !!welcome(sender));
  return { sender, code: welcome(sender).room, token: welcome(sender).token };
}

describe('relay: rooms and codes', () => {
  it('a sender gets a short code; spectators joining by it receive its records byte for byte', async () => {
    const { url, relay } = await start();
    const { sender, code } = await room(url);
    expect(code).toMatch(CODE_PATTERN);
    const a = await connect(`${url}?role=spectator&room=${code}`), b = await connect(`${url}?role=spectator&room=${code.toLowerCase()}`);
    await until(() => !!welcome(a) && !!welcome(b) && sender.control.some((m) => m.type === 'peers' && m.spectators === 2));
    const sent = [frame(1), frame(2), frame(3)];
    for (const f of sent) sender.ws.send(f);
    await until(() => a.binary.length === 3 && b.binary.length === 3);
    expect(a.binary).toEqual(sent);
    expect(decodeFrame(new Uint8Array(b.binary[2]), createStreamFrame()).seq).toBe(3);
    expect(relay.stats.delivered).toBe(6);
  });

  it('a late spectator gets the latest frame and the latest event of each type at once', async () => {
    const { url } = await start();
    const { sender, code } = await room(url);
    const ev = (name: string) => Buffer.from(encodeEvent({ type: 'database', seq: 1, time: 0, wallMs: 0, data: { name } }));
    sender.ws.send(ev('running')); sender.ws.send(ev('boxing')); sender.ws.send(frame(7)); sender.ws.send(frame(8));
    await new Promise((r) => setTimeout(r, 100));
    const late = await connect(`${url}?role=spectator&room=${code}`);
    await until(() => late.binary.length === 2);
    expect(late.binary).toEqual([ev('boxing'), frame(8)]);
  });

  it('an unknown code is refused with no-such-room; the room list shows the live rooms', async () => {
    const { url, port } = await start();
    const { code } = await room(url);
    const p = await connect(`${url}?role=spectator&room=ZZZZ`);
    expect((await p.closed).code).toBe(CloseCode.NoSuchRoom);
    expect(p.control[0]).toMatchObject({ type: 'error', code: 'no-such-room' });
    const list = await (await fetch(`http://127.0.0.1:${port}${ROOMS_PATH}`)).json();
    expect(list.rooms).toEqual([expect.objectContaining({ code, live: true, spectators: 0 })]);
  });

  it('the code expires with its room: a grace period after the sender leaves, then spectators are told and the code is free', async () => {
    const { url, relay } = await start({ limits: { roomGraceMs: 150 } });
    const { sender, code, token } = await room(url);
    const s = await connect(`${url}?role=spectator&room=${code}`);
    await until(() => !!welcome(s));
    sender.ws.close();
    await until(() => s.control.some((m) => m.type === 'peers' && m.live === false));
    // Within the grace period the sender comes back with its token and keeps the code.
    const back = await connect(`${url}?role=sender&room=${code}&token=${token}`);
    await until(() => !!welcome(back));
    expect(welcome(back).room).toBe(code);
    back.ws.close();
    expect((await s.closed).code).toBe(CloseCode.RoomExpired);
    expect(relay.stats.roomsExpired).toBe(1);
    const again = await connect(`${url}?role=spectator&room=${code}`);
    expect((await again.closed).code).toBe(CloseCode.NoSuchRoom);
  });

  it('another sender cannot take a live room without its token', async () => {
    const { url } = await start();
    const { code } = await room(url);
    const thief = await connect(`${url}?role=sender&room=${code}&token=guess`);
    await until(() => !!welcome(thief));
    expect(welcome(thief).room).not.toBe(code);
  });

  it('after a restart (every socket and room gone) a sender reclaims its code with its token', async () => {
    const { url, relay } = await start();
    const { sender, code, token } = await room(url);
    relay.restart();
    expect((await sender.closed).code).toBe(1006);
    const back = await connect(`${url}?role=sender&room=${code}&token=${token}`);
    await until(() => !!welcome(back));
    expect(welcome(back).room).toBe(code);
  });

  it('refuses connections while down after a restart (503)', async () => {
    const { url, relay } = await start();
    relay.restart(5000);
    expect((await connect(`${url}?role=sender`)).status).toBe(503);
  });
});

describe('relay: limits', () => {
  it('spectators per room and rooms are limited, with named refusals', async () => {
    const { url } = await start({ limits: { maxSpectatorsPerRoom: 2, maxRooms: 1 } });
    const { code } = await room(url);
    await connect(`${url}?role=spectator&room=${code}`); await connect(`${url}?role=spectator&room=${code}`);
    const third = await connect(`${url}?role=spectator&room=${code}`);
    expect((await third.closed).code).toBe(CloseCode.RoomFull);
    const second = await connect(`${url}?role=sender`);
    expect((await second.closed).code).toBe(CloseCode.TooManyRooms);
    const bad = await connect(`${url}?role=admin`);
    expect((await bad.closed).code).toBe(CloseCode.BadRequest);
  });

  it('records over the per-connection rate are dropped and counted', async () => {
    const { url, relay } = await start({ limits: { maxRecordsPerSecond: 30 } });
    const { sender, code } = await room(url);
    const s = await connect(`${url}?role=spectator&room=${code}`);
    await until(() => !!welcome(s));
    for (let i = 0; i < 100; i++) sender.ws.send(frame(i));
    await until(() => relay.stats.framesIn + relay.stats.rateLimited === 100);
    expect(relay.stats.rateLimited).toBeGreaterThan(60); // a burst of one second's worth (30), refilled at 30/s
    expect(relay.stats.framesIn).toBeLessThan(40);
  });

  it('a spectator whose socket backs up is skipped (dropped, counted); the sender is not held up', async () => {
    const { url, relay } = await start({ limits: { maxRecordsPerSecond: 1e9, maxBufferedBytes: 64 * 1024 } });
    const { sender, code } = await room(url);
    const slow = await connect(`${url}?role=spectator&room=${code}`);
    const fast = await connect(`${url}?role=spectator&room=${code}`);
    await until(() => !!welcome(slow) && !!welcome(fast));
    (slow.ws as any)._socket.pause(); // reads nothing: the relay's buffer towards it fills
    const n = 20000;
    for (let i = 0; i < n; i++) sender.ws.send(frame(i));
    await until(() => relay.stats.framesIn === n, 20000); // the sender was never held up
    await until(() => relay.stats.delivered + relay.stats.dropped === 2 * n, 20000);
    // Every frame was either sent or dropped, per spectator; the paused one's were dropped once its buffer filled.
    console.log(`backpressure: ${relay.stats.dropped} of ${n} frames to the paused spectator dropped`);
    expect(relay.stats.dropped).toBeGreaterThan(0);
    (slow.ws as any)._socket.resume();
    await until(() => slow.binary.length + fast.binary.length === relay.stats.delivered, 20000);
    expect(slow.binary.length).toBeLessThan(n);
    expect(relay.stats.delivered + relay.stats.dropped).toBe(2 * n);
  });
});

describe('relay: hostile input', () => {
  it('checks the Origin: another site is refused (403); the page\'s own origin and the allow-list pass', async () => {
    const { url, port, relay } = await start({ allowedOrigins: ['https://lab.example'] });
    expect((await connect(`${url}?role=sender`, { Origin: 'https://evil.example' })).status).toBe(403);
    expect(relay.stats.rejectedOrigin).toBe(1);
    const same = await connect(`${url}?role=sender`, { Origin: `http://127.0.0.1:${port}` });
    await until(() => !!welcome(same));
    const listed = await connect(`${url}?role=sender`, { Origin: 'https://lab.example' });
    await until(() => !!welcome(listed));
    const { url: strict } = await start({ allowNoOrigin: false });
    expect((await connect(`${strict}?role=sender`)).status).toBe(403);
  });

  it('malformed and oversized messages are dropped and counted; the room carries on', async () => {
    const { url, relay } = await start({ limits: { maxRecordsPerSecond: 1e9 } });
    const { sender, code } = await room(url);
    const s = await connect(`${url}?role=spectator&room=${code}`);
    await until(() => !!welcome(s));
    const bad = Buffer.from(frame(1)); bad[0] = 0x58;
    const truncated = frame(2).subarray(0, FRAME_BYTES.f32 - 1);
    sender.ws.send(bad); sender.ws.send(truncated); sender.ws.send(Buffer.alloc(3));
    sender.ws.send('not json'); sender.ws.send(JSON.stringify({ type: 'hack' }));
    sender.ws.send(Buffer.alloc(20000, 0x43)); // over maxRecordBytes
    sender.ws.send('x'.repeat(5000)); // over maxControlBytes
    s.ws.send(frame(3)); // spectators may not send records
    sender.ws.send(frame(4));
    await until(() => s.binary.length === 1);
    expect(decodeFrame(new Uint8Array(s.binary[0]), createStreamFrame()).seq).toBe(4);
    expect(relay.stats.malformed).toBe(6);
    expect(relay.stats.oversized).toBe(2);
    expect(sender.ws.readyState).toBe(WebSocket.OPEN);
  });

  it('a message over the hard payload limit closes only that connection (1009)', async () => {
    const { url } = await start({ limits: { maxPayloadBytes: 4096 } });
    const { sender, code } = await room(url);
    const s = await connect(`${url}?role=spectator&room=${code}`);
    await until(() => !!welcome(s));
    const hostile = await connect(`${url}?role=sender`);
    hostile.ws.send(Buffer.alloc(10000));
    expect((await hostile.closed).code).toBe(1009);
    sender.ws.send(frame(9));
    await until(() => s.binary.length === 1);
  });

  it('answers a ping with the relay clock (for the clients\' clock offset)', async () => {
    const { url } = await start({ clock: () => 123456.5 });
    const { sender } = await room(url);
    sender.ws.send(JSON.stringify({ type: 'ping', t: 42 }));
    await until(() => sender.control.some((m) => m.type === 'pong'));
    expect(sender.control.find((m) => m.type === 'pong')).toEqual({ type: 'pong', t: 42, server: 123456.5 });
  });
});

describe('the study console back channel', () => {
  it('forwards a spectator\'s console object to its room\'s sender only; a sender\'s or a malformed one is dropped and counted', async () => {
    const { relay, url } = await start();
    const a = await room(url), b = await room(url);
    const spec = await connect(`${url}?role=spectator&room=${a.code}`);
    await until(() => !!welcome(spec));
    spec.ws.send(JSON.stringify({ type: 'console', body: { kind: 'ack', ids: ['P1:s:0'] } }));
    await until(() => a.sender.control.some((m) => m.type === 'console'));
    expect(a.sender.control.find((m) => m.type === 'console').body).toEqual({ kind: 'ack', ids: ['P1:s:0'] });
    expect(relay.stats.consoleForwarded).toBe(1);
    const malformedBefore = relay.stats.malformed;
    spec.ws.send(JSON.stringify({ type: 'console', body: [1, 2] }));
    spec.ws.send(JSON.stringify({ type: 'console', body: 'x' }));
    a.sender.ws.send(JSON.stringify({ type: 'console', body: { kind: 'ack', ids: [] } })); // a sender has no one to talk back to
    await until(() => relay.stats.malformed === malformedBefore + 3);
    expect(b.sender.control.some((m) => m.type === 'console')).toBe(false);
    expect(spec.control.some((m) => m.type === 'console')).toBe(false);
    // Over maxControlBytes: dropped as oversized.
    const over = relay.stats.oversized;
    spec.ws.send(JSON.stringify({ type: 'console', body: { note: 'x'.repeat(2000) } }));
    await until(() => relay.stats.oversized === over + 1);
    expect(relay.stats.consoleForwarded).toBe(1);
  });
});
