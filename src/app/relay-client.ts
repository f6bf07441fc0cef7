// The page's side of the relay (src/relay/): one WebSocket to ws(s)://<this origin>/relay, reopened with
// exponential backoff (0.5 s doubling to 8 s, ±25 % jitter) whenever it closes — a relay restart, a Wi-Fi
// drop — and a clock offset to the relay's clock from ping/pong (the sample with the shortest round trip
// wins), so a sender's sentAt and a spectator's arrival time are on one clock.
//
//   RelaySender      (the headset, a StreamTransport): opens a room, shows its code; sends only while
//                    someone watches, and drops a frame rather than queue it when the socket backs up
//   RelaySpectator   (a spectator page): joins a room by its code and feeds a StreamReceiver
import { CloseCode, RELAY_PATH, ROOMS_PATH, type RelayToClient, type RoomInfo } from '../relay/protocol.ts';
import type { StreamTransport } from './stream-out.ts';

/** Unsent bytes above which a frame is dropped instead of queued (about 25 frames). */
export const MAX_BUFFERED_BYTES = 16 * 1024;
const BACKOFF_MS = [500, 1000, 2000, 4000, 8000];
const PING_MS = 2000;

export type RelayState = 'connecting' | 'open' | 'retrying';

export function relayUrl(params: Record<string, string | null | undefined>): string {
  const u = new URL(RELAY_PATH, location.href);
  u.protocol = location.protocol === 'https:' ? 'wss:' : 'ws:';
  for (const [k, v] of Object.entries(params)) if (v) u.searchParams.set(k, v);
  return u.href;
}

/** The live rooms this page's server relays (for the spectator's room list). */
export async function fetchRooms(): Promise<RoomInfo[]> {
  const r = await fetch(new URL(ROOMS_PATH, location.href), { cache: 'no-store' });
  if (!r.ok) throw new Error(`HTTP ${r.status}`);
  return ((await r.json()) as { rooms: RoomInfo[] }).rooms;
}

/** One WebSocket to the relay that reopens itself. Subclasses say what to ask for and what to do with it. */
export abstract class RelayConnection {
  state: RelayState = 'connecting';
  /** Relay clock − performance.now(), ms (0 until the first pong). */
  clockOffset = 0;
  /** The last refusal or error the relay named ('no-such-room', …), cleared on welcome. */
  error: string | null = null;
  room: string | null = null;
  spectators = 0;
  /** Is the room's sender connected (as the relay last said)? */
  live = false;
  /** Connections opened after the first. */
  reconnects = 0;
  onChange: (() => void) | null = null;
  /** A spectator's console message, forwarded by the relay (senders only). */
  onConsole: ((body: Record<string, unknown>) => void) | null = null;
  protected ws: WebSocket | null = null;
  private attempt = 0;
  private opened = 0;
  private bestRtt = Infinity;
  private retryTimer: ReturnType<typeof setTimeout> | null = null;
  private pingTimer: ReturnType<typeof setInterval> | null = null;
  private closed = false;

  /** The URL to open (asked again at every attempt: the room and token may have changed). */
  protected abstract url(): string;
  protected abstract binary(bytes: Uint8Array): void;
  protected welcome(_m: Extract<RelayToClient, { type: 'welcome' }>): void {}
  protected opened_(): void {}

  /** Call once, after construction. */
  start(): void { this.open(); }

  /** ms on the relay's clock for performance.now() = `now`. */
  relayNow(now = performance.now()): number { return now + this.clockOffset; }

  get bufferedAmount(): number { return this.ws?.bufferedAmount ?? 0; }

  close(): void {
    this.closed = true;
    if (this.retryTimer) clearTimeout(this.retryTimer);
    if (this.pingTimer) clearInterval(this.pingTimer);
    this.ws?.close();
  }

  private open(): void {
    if (this.closed) return;
    this.state = this.opened > 0 ? 'retrying' : 'connecting';
    let ws: WebSocket;
    try { ws = new WebSocket(this.url()); } catch { this.retry(); return; }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      if (this.opened++ > 0) this.reconnects++;
      this.attempt = 0;
      this.state = 'open';
      this.bestRtt = Infinity;
      this.ping();
      setTimeout(() => this.ping(), 150); setTimeout(() => this.ping(), 400);
      if (this.pingTimer) clearInterval(this.pingTimer);
      this.pingTimer = setInterval(() => this.ping(), PING_MS);
      this.opened_();
      this.onChange?.();
    };
    ws.onmessage = (e: MessageEvent) => {
      if (typeof e.data === 'string') this.control(e.data);
      else this.binary(new Uint8Array(e.data as ArrayBuffer));
    };
    ws.onclose = (e: CloseEvent) => {
      if (this.ws !== ws) return;
      this.ws = null;
      if (this.pingTimer) { clearInterval(this.pingTimer); this.pingTimer = null; }
      if (e.code === CloseCode.NoSuchRoom) this.error = 'no-such-room';
      else if (e.code === CloseCode.RoomExpired) this.error = 'room-expired';
      this.live = false;
      this.retry();
    };
    ws.onerror = () => { /* onclose follows */ };
  }

  private retry(): void {
    if (this.closed) return;
    this.state = 'retrying';
    const base = BACKOFF_MS[Math.min(this.attempt++, BACKOFF_MS.length - 1)];
    this.retryTimer = setTimeout(() => this.open(), base * (0.75 + 0.5 * Math.random()));
    this.onChange?.();
  }

  private ping(): void {
    if (this.ws?.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify({ type: 'ping', t: performance.now() }));
  }

  private control(text: string): void {
    let m: RelayToClient;
    try { m = JSON.parse(text) as RelayToClient; } catch { return; }
    if (m.type === 'pong') {
      const now = performance.now(), rtt = now - m.t;
      // The shortest round trip bounds the offset's error best; an old best is forgotten slowly.
      this.bestRtt *= 1.02;
      if (rtt <= this.bestRtt) { this.bestRtt = rtt; this.clockOffset = m.server + rtt / 2 - now; }
      return;
    }
    if (m.type === 'welcome') { this.error = null; this.room = m.room; this.spectators = m.spectators; this.live = m.live; this.welcome(m); }
    else if (m.type === 'peers') { this.spectators = m.spectators; this.live = m.live; }
    else if (m.type === 'error') this.error = m.code;
    else if (m.type === 'console') { if (m.body && typeof m.body === 'object') this.onConsole?.(m.body); return; }
    this.onChange?.();
  }
}

/** The headset's end: a room of its own, the stream's frames and events into it. */
export class RelaySender extends RelayConnection implements StreamTransport {
  /** Frames not sent because the socket was backing up. */
  dropped = 0;
  sent = 0;
  private token: string | null = null;
  /** The latest event of each type, sent again after every reconnect (a restarted relay knows none). */
  private readonly events = new Map<number, Uint8Array>();

  constructor(private readonly storage: Storage | null = typeof sessionStorage !== 'undefined' ? sessionStorage : null) {
    super();
    // A reload of the page keeps the room's code (the relay gives it back to the same token).
    const saved = this.storage?.getItem('coolmoves-relay-room');
    if (saved) { try { const o = JSON.parse(saved); this.room = o.room; this.token = o.token; } catch { /* a new room */ } }
    this.start();
  }

  protected url(): string { return relayUrl({ role: 'sender', room: this.room, token: this.token }); }
  protected binary(): void { /* a sender gets no records */ }

  protected override welcome(m: Extract<RelayToClient, { type: 'welcome' }>): void {
    this.token = m.token ?? null;
    this.storage?.setItem('coolmoves-relay-room', JSON.stringify({ room: m.room, token: this.token }));
    for (const e of this.events.values()) this.ws?.send(e as Uint8Array<ArrayBuffer>);
  }

  wantsFrame(): boolean {
    if (this.state !== 'open' || this.spectators === 0) return false;
    if (this.bufferedAmount > MAX_BUFFERED_BYTES) { this.dropped++; return false; }
    return true;
  }

  clock(now: number): number { return this.relayNow(now); }

  sendFrame(bytes: Uint8Array): void { this.ws?.send(bytes as Uint8Array<ArrayBuffer>); this.sent++; }

  sendEvent(bytes: Uint8Array): void {
    this.events.set(bytes[6] | (bytes[7] << 8), bytes.slice());
    if (this.state === 'open') this.ws?.send(bytes as Uint8Array<ArrayBuffer>);
  }
}

/** A spectator's end: the records of the room `code`, handed to `receive`. */
export class RelaySpectator extends RelayConnection {
  constructor(code: string, private readonly receive: (bytes: Uint8Array, now: number) => void) {
    super();
    this.room = code;
    this.start();
  }
  protected url(): string { return relayUrl({ role: 'spectator', room: this.room }); }
  protected binary(bytes: Uint8Array): void { this.receive(bytes, performance.now()); }

  /** A small JSON object for the room's sender (the study console); false when the socket is not open. */
  sendConsole(body: Record<string, unknown>): boolean {
    if (this.state !== 'open' || this.ws?.readyState !== WebSocket.OPEN) return false;
    this.ws.send(JSON.stringify({ type: 'console', body }));
    return true;
  }
}
