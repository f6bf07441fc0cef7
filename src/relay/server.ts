// The relay: a headset (the sender) opens a room and streams its records; spectators join the room by
// its short code and get every record. Built on `ws` and mounted on the HTTP(S) server that already
// serves the page (vite-plugin.ts: the Vite dev server, `vite preview`, `npm run serve:quest`), so
// there is no second process and the socket is same-origin (wss:// under HTTPS).
//
// What it guards against (limits in RelayLimits, counted in RelayStats):
//   - a page of another origin opening the socket (the Origin header must match the Host, or an allow-list);
//   - malformed or oversized messages (dropped and counted; the stream format's header is checked, the
//     payload is never parsed except a database event's name, for the room list);
//   - floods (a token bucket per connection for records; excess dropped and counted);
//   - too many rooms, spectators per room, connections (refused with a close code);
//   - a spectator that reads too slowly (its frames are dropped while its socket's buffer is full, so one
//     slow reader never holds up the room).
// A room lives while its sender is connected and for `roomGraceMs` after (a sender reconnecting with
// its token gets the same code back); then the code expires with the room.
import { WebSocketServer, WebSocket, type RawData } from 'ws';
import type { IncomingMessage, ServerResponse } from 'node:http';
import type { Duplex } from 'node:stream';
import { randomBytes } from 'node:crypto';
import { inspectRecord, RecordKind, decodeEvent } from '../stream/format.ts';
import {
  CloseCode, CODE_ALPHABET, CODE_LENGTH, normaliseCode, RELAY_PATH, ROOMS_PATH, TEST_RESTART_PATH,
  type RelayToClient, type RoomInfo,
} from './protocol.ts';

export interface RelayLimits {
  maxRooms: number;
  maxSpectatorsPerRoom: number;
  maxConnections: number;
  /** A binary record larger than this is dropped (the largest legal record is an event of 16 384 bytes). */
  maxRecordBytes: number;
  /** A message larger than this closes the connection (ws's maxPayload; 1009 "message too big"). */
  maxPayloadBytes: number;
  /** Text (control) messages larger than this are dropped. */
  maxControlBytes: number;
  /**
   * Records per second per connection: a token bucket holding one second's worth, so a backlog that Wi-Fi
   * or a stalled frame loop delivers at once still passes while a sustained flood does not.
   */
  maxRecordsPerSecond: number;
  /** A spectator whose socket holds more than this unsent is skipped for frames until it drains. */
  maxBufferedBytes: number;
  /** How long a room (and its code) outlives its sender's connection. */
  roomGraceMs: number;
}

export const DEFAULT_LIMITS: RelayLimits = {
  maxRooms: 32, maxSpectatorsPerRoom: 64, maxConnections: 256,
  maxRecordBytes: 16384, maxPayloadBytes: 65536, maxControlBytes: 1024,
  maxRecordsPerSecond: 150, maxBufferedBytes: 256 * 1024, roomGraceMs: 15000,
};

export interface RelayOptions {
  limits?: Partial<RelayLimits>;
  /** Origins allowed besides the page's own (the Host header's). */
  allowedOrigins?: string[];
  /** Accept connections without an Origin header (non-browser clients: the benchmark, tools). Default true. */
  allowNoOrigin?: boolean;
  /** Serve TEST_RESTART_PATH (the e2e suite's "relay killed and restarted"). */
  testHooks?: boolean;
  /** The relay clock (ms): what senders stamp frames with and spectators measure latency against. */
  clock?: () => number;
}

export interface RelayStats {
  connections: number;
  rooms: number;
  recordsIn: number;
  framesIn: number;
  eventsIn: number;
  /** Deliveries to spectators. */
  delivered: number;
  /** Frames not sent to a spectator whose socket was backed up. */
  dropped: number;
  /** Messages that were not a well-formed record (or control message), or came from a spectator. */
  malformed: number;
  /** Messages over maxRecordBytes / maxControlBytes. */
  oversized: number;
  /** Records over the per-connection rate. */
  rateLimited: number;
  /** Spectators' console messages forwarded to their room's sender. */
  consoleForwarded: number;
  rejectedOrigin: number;
  /** Connections refused: no such room, room full, too many rooms/connections, bad request. */
  refused: number;
  roomsExpired: number;
}

interface Client {
  ws: WebSocket;
  role: 'sender' | 'spectator';
  room: Room | null;
  tokens: number;
  tokensAt: number;
  alive: boolean;
}

interface Room {
  code: string;
  token: string;
  sender: Client | null;
  spectators: Set<Client>;
  createdAt: number;
  /** The latest frame, sent to a spectator as it joins. */
  lastFrame: Buffer | null;
  /** The latest event of each type, sent to a spectator as it joins. */
  events: Map<number, Buffer>;
  activity: string | null;
  expiry: ReturnType<typeof setTimeout> | null;
  /** Frames in the current and the last whole second, for the room list. */
  fpsCount: number;
  fpsAt: number;
  fps: number;
}

const HEARTBEAT_MS = 10000;

export class Relay {
  readonly limits: RelayLimits;
  readonly stats: RelayStats = {
    connections: 0, rooms: 0, recordsIn: 0, framesIn: 0, eventsIn: 0, delivered: 0, dropped: 0, malformed: 0,
    oversized: 0, rateLimited: 0, consoleForwarded: 0, rejectedOrigin: 0, refused: 0, roomsExpired: 0,
  };
  readonly clock: () => number;
  private readonly wss: WebSocketServer;
  private readonly rooms = new Map<string, Room>();
  private readonly clients = new Set<Client>();
  private readonly heartbeat: ReturnType<typeof setInterval>;
  private downUntil = 0;

  constructor(private readonly opts: RelayOptions = {}) {
    this.limits = { ...DEFAULT_LIMITS, ...opts.limits };
    this.clock = opts.clock ?? (() => performance.timeOrigin + performance.now());
    this.wss = new WebSocketServer({ noServer: true, maxPayload: this.limits.maxPayloadBytes, perMessageDeflate: false, clientTracking: false });
    this.heartbeat = setInterval(() => this.beat(), HEARTBEAT_MS);
    this.heartbeat.unref?.();
  }

  /**
   * For the HTTP server's 'upgrade' event. Returns false (and leaves the socket alone) when the request is
   * not for the relay's path, so other WebSocket users of the same server (Vite's HMR) still get theirs.
   */
  handleUpgrade(req: IncomingMessage, socket: Duplex, head: Buffer): boolean {
    const url = new URL(req.url ?? '/', 'http://x');
    if (url.pathname !== RELAY_PATH) return false;
    if (!this.originAllowed(req)) { this.stats.rejectedOrigin++; return reject(socket, 403, 'Forbidden'), true; }
    if (Date.now() < this.downUntil || this.clients.size >= this.limits.maxConnections) { this.stats.refused++; return reject(socket, 503, 'Service Unavailable'), true; }
    this.wss.handleUpgrade(req, socket, head, (ws) => this.connect(ws, url.searchParams));
    return true;
  }

  /** Connect middleware: the room list (GET ROOMS_PATH) and, with test hooks, the restart. */
  handleHttp = (req: IncomingMessage, res: ServerResponse, next: () => void): void => {
    const path = (req.url ?? '').split('?')[0];
    if (path === ROOMS_PATH && req.method === 'GET') {
      res.setHeader('Content-Type', 'application/json');
      res.setHeader('Cache-Control', 'no-store');
      res.end(JSON.stringify({ rooms: this.roomList() }));
      return;
    }
    if (path === TEST_RESTART_PATH && req.method === 'POST' && this.opts.testHooks) {
      const downMs = Number(new URL(req.url ?? '/', 'http://x').searchParams.get('downMs') ?? 1000);
      this.restart(downMs);
      res.end('restarted');
      return;
    }
    next();
  };

  roomList(): RoomInfo[] {
    const now = this.clock();
    return [...this.rooms.values()].map((r) => ({
      code: r.code, live: !!r.sender, spectators: r.spectators.size, activity: r.activity,
      fps: r.fps, ageSeconds: Math.round((now - r.createdAt) / 1000),
    }));
  }

  /** As if the relay process died and came back: every socket dropped, every room forgotten, refusing for downMs. */
  restart(downMs = 0): void {
    this.downUntil = Date.now() + downMs;
    for (const c of [...this.clients]) c.ws.terminate();
    for (const r of this.rooms.values()) if (r.expiry) clearTimeout(r.expiry);
    this.rooms.clear();
    this.stats.rooms = 0;
  }

  close(): void {
    clearInterval(this.heartbeat);
    this.restart(Infinity);
    this.wss.close();
  }

  // ---- connections ----

  private originAllowed(req: IncomingMessage): boolean {
    const origin = req.headers.origin;
    if (!origin) return this.opts.allowNoOrigin ?? true;
    if (this.opts.allowedOrigins?.includes(origin)) return true;
    try { return new URL(origin).host === req.headers.host; } catch { return false; }
  }

  private connect(ws: WebSocket, q: URLSearchParams): void {
    const role = q.get('role');
    const client: Client = { ws, role: role === 'sender' ? 'sender' : 'spectator', room: null, tokens: this.burst(), tokensAt: Date.now(), alive: true };
    if (role !== 'sender' && role !== 'spectator') return this.refuse(client, CloseCode.BadRequest, 'bad-role', 'role must be sender or spectator');
    this.clients.add(client);
    this.stats.connections = this.clients.size;
    ws.on('pong', () => { client.alive = true; });
    ws.on('message', (data, isBinary) => this.message(client, data, isBinary));
    ws.on('close', () => this.disconnect(client));
    ws.on('error', () => { /* 'close' follows */ });
    if (client.role === 'sender') this.joinAsSender(client, normaliseCode(q.get('room')), q.get('token'));
    else this.joinAsSpectator(client, normaliseCode(q.get('room')));
  }

  private joinAsSender(c: Client, code: string | null, token: string | null): void {
    let room = code ? this.rooms.get(code) : undefined;
    if (room && room.token !== token) room = undefined; // someone else's room: this sender gets a new code
    if (!room) {
      if (this.rooms.size >= this.limits.maxRooms) return this.refuse(c, CloseCode.TooManyRooms, 'too-many-rooms', `the relay holds ${this.limits.maxRooms} rooms already`);
      // After a relay restart a sender asks for its old code with its token: it gets it back if it is free.
      const reuse = code && token && !this.rooms.has(code) ? code : null;
      room = this.createRoom(reuse ?? this.freshCode(), reuse && token ? token : randomBytes(12).toString('base64url'));
    }
    if (room.expiry) { clearTimeout(room.expiry); room.expiry = null; }
    if (room.sender && room.sender !== c) room.sender.ws.close(CloseCode.Restart, 'replaced by a newer connection');
    room.sender = c;
    c.room = room;
    this.send(c, { type: 'welcome', role: 'sender', room: room.code, token: room.token, live: true, spectators: room.spectators.size });
    this.peers(room);
  }

  private joinAsSpectator(c: Client, code: string | null): void {
    const room = code ? this.rooms.get(code) : undefined;
    if (!room) return this.refuse(c, CloseCode.NoSuchRoom, 'no-such-room', `no live room ${code ?? '(no code)'}`);
    if (room.spectators.size >= this.limits.maxSpectatorsPerRoom) return this.refuse(c, CloseCode.RoomFull, 'room-full', `room ${room.code} has ${room.spectators.size} spectators`);
    room.spectators.add(c);
    c.room = room;
    this.send(c, { type: 'welcome', role: 'spectator', room: room.code, live: !!room.sender, spectators: room.spectators.size });
    for (const e of room.events.values()) c.ws.send(e, { binary: true });
    if (room.lastFrame) c.ws.send(room.lastFrame, { binary: true });
    this.peers(room);
  }

  private refuse(c: Client, code: number, reason: string, message: string): void {
    this.stats.refused++;
    this.send(c, { type: 'error', code: reason, message });
    c.ws.close(code, reason);
  }

  private disconnect(c: Client): void {
    if (!this.clients.delete(c)) return;
    this.stats.connections = this.clients.size;
    const room = c.room;
    if (!room || !this.rooms.has(room.code)) return;
    if (c.role === 'spectator') room.spectators.delete(c);
    else if (room.sender === c) {
      room.sender = null;
      room.expiry = setTimeout(() => this.expire(room), this.limits.roomGraceMs);
      room.expiry.unref?.();
    }
    this.peers(room);
  }

  private expire(room: Room): void {
    if (room.sender || this.rooms.get(room.code) !== room) return;
    this.rooms.delete(room.code);
    this.stats.rooms = this.rooms.size;
    this.stats.roomsExpired++;
    for (const s of room.spectators) { this.send(s, { type: 'error', code: 'room-expired', message: `room ${room.code} closed` }); s.ws.close(CloseCode.RoomExpired, 'room-expired'); }
  }

  private createRoom(code: string, token: string): Room {
    const room: Room = {
      code, token, sender: null, spectators: new Set(), createdAt: this.clock(), lastFrame: null, events: new Map(),
      activity: null, expiry: null, fpsCount: 0, fpsAt: Date.now(), fps: 0,
    };
    this.rooms.set(code, room);
    this.stats.rooms = this.rooms.size;
    return room;
  }

  private freshCode(): string {
    for (;;) {
      const b = randomBytes(CODE_LENGTH);
      let code = '';
      for (let i = 0; i < CODE_LENGTH; i++) code += CODE_ALPHABET[b[i] % CODE_ALPHABET.length];
      if (!this.rooms.has(code)) return code;
    }
  }

  /** Tells the room's sender and spectators how many watch and whether the sender is there. */
  private peers(room: Room): void {
    const m: RelayToClient = { type: 'peers', spectators: room.spectators.size, live: !!room.sender };
    if (room.sender) this.send(room.sender, m);
    for (const s of room.spectators) this.send(s, m);
  }

  // ---- messages ----

  private message(c: Client, data: RawData, isBinary: boolean): void {
    const buf = Array.isArray(data) ? Buffer.concat(data) : Buffer.isBuffer(data) ? data : Buffer.from(data as ArrayBuffer);
    if (!isBinary) return this.control(c, buf);
    if (buf.length > this.limits.maxRecordBytes) { this.stats.oversized++; return; }
    if (c.role !== 'sender' || !c.room) { this.stats.malformed++; return; }
    const kind = inspectRecord(buf);
    if (typeof kind === 'string') { this.stats.malformed++; return; }
    if (!this.take(c)) { this.stats.rateLimited++; return; }
    const room = c.room;
    this.stats.recordsIn++;
    if (kind === RecordKind.Frame) {
      this.stats.framesIn++;
      room.lastFrame = buf;
      const now = Date.now();
      if (now - room.fpsAt >= 1000) { room.fps = room.fpsCount; room.fpsCount = 0; room.fpsAt = now; }
      room.fpsCount++;
      const max = this.limits.maxBufferedBytes;
      for (const s of room.spectators) {
        if (s.ws.bufferedAmount > max) { this.stats.dropped++; continue; }
        s.ws.send(buf, { binary: true });
        this.stats.delivered++;
      }
      return;
    }
    // An event: checked in full (it is rare), kept for late joiners, never dropped.
    let type: number;
    try {
      const e = decodeEvent(buf);
      if (e.type === 'database' && typeof e.data.name === 'string') room.activity = e.data.name.slice(0, 64);
      type = buf[6] | (buf[7] << 8);
    } catch { this.stats.malformed++; return; }
    this.stats.eventsIn++;
    room.events.set(type, buf);
    for (const s of room.spectators) { s.ws.send(buf, { binary: true }); this.stats.delivered++; }
  }

  private control(c: Client, buf: Buffer): void {
    if (buf.length > this.limits.maxControlBytes) { this.stats.oversized++; return; }
    let m: unknown;
    try { m = JSON.parse(buf.toString('utf8')); } catch { this.stats.malformed++; return; }
    const msg = m as { type?: unknown; t?: unknown };
    if (msg?.type === 'ping' && typeof msg.t === 'number' && Number.isFinite(msg.t)) {
      this.send(c, { type: 'pong', t: msg.t, server: this.clock() });
      return;
    }
    // The study console's back channel: a spectator's small JSON object to the room's sender.
    const body = (m as { body?: unknown }).body;
    if (msg?.type === 'console' && c.role === 'spectator' && c.room && body !== null && typeof body === 'object' && !Array.isArray(body)) {
      if (!this.take(c)) { this.stats.rateLimited++; return; }
      this.stats.consoleForwarded++;
      if (c.room.sender) this.send(c.room.sender, { type: 'console', body: body as Record<string, unknown> });
      return;
    }
    this.stats.malformed++;
  }

  /** One token of the connection's bucket, refilled at maxRecordsPerSecond. */
  private take(c: Client): boolean {
    const now = Date.now(), rate = this.limits.maxRecordsPerSecond;
    c.tokens = Math.min(this.burst(), c.tokens + ((now - c.tokensAt) / 1000) * rate);
    c.tokensAt = now;
    if (c.tokens < 1) return false;
    c.tokens -= 1;
    return true;
  }

  private burst(): number { return Math.max(1, Math.ceil(this.limits.maxRecordsPerSecond)); }

  private send(c: Client, m: RelayToClient): void {
    if (c.ws.readyState === WebSocket.OPEN) c.ws.send(JSON.stringify(m));
  }

  /** Drops connections that stopped answering pings (a headset that walked out of Wi-Fi range). */
  private beat(): void {
    for (const c of this.clients) {
      if (!c.alive) { c.ws.terminate(); continue; }
      c.alive = false;
      c.ws.ping();
    }
  }
}

function reject(socket: Duplex, status: number, text: string): void {
  socket.write(`HTTP/1.1 ${status} ${text}\r\nConnection: close\r\nContent-Length: 0\r\n\r\n`);
  socket.destroy();
}
