// Same-browser spectating over a BroadcastChannel (the fallback when no relay server is reachable): the
// stream's bytes between tabs of one browser on one machine.
//
// Spectators announce themselves every second; a driving tab sends frames (≤ 30 Hz) only while it has
// heard from a spectator in the last three seconds, so a lone tab sends nothing.
import type { StreamTransport } from './stream-out.ts';
import type { StreamReceiver } from './stream-in.ts';

export const RELAY_CHANNEL = 'coolmoves-relay';
const SEND_INTERVAL_MS = 1000 / 30;
const SPECTATOR_TIMEOUT_MS = 3000;

type Hello = { type: 'hello'; id: string };

/** The sending end: a transport of the play mode's StreamSink. */
export class BroadcastTransport implements StreamTransport {
  private readonly channel: BroadcastChannel | null;
  private lastHello = -Infinity;
  private lastSent = -Infinity;
  /** The latest event of each type, re-sent to a spectator tab the first time it says hello. */
  private readonly events = new Map<number, Uint8Array>();
  private readonly known = new Set<string>();

  constructor() {
    this.channel = typeof BroadcastChannel !== 'undefined' ? new BroadcastChannel(RELAY_CHANNEL) : null;
    if (this.channel) this.channel.onmessage = (e: MessageEvent<Hello>) => {
      if (e.data?.type !== 'hello') return;
      this.lastHello = performance.now();
      if (this.known.has(e.data.id)) return;
      this.known.add(e.data.id);
      for (const b of this.events.values()) this.channel!.postMessage(b);
    };
  }

  wantsFrame(now: number): boolean {
    return !!this.channel && now - this.lastHello <= SPECTATOR_TIMEOUT_MS && now - this.lastSent >= SEND_INTERVAL_MS;
  }

  /** Tabs have different time origins: the wall clock is what they share. */
  clock(now: number): number { return performance.timeOrigin + now; }

  sendFrame(bytes: Uint8Array): void { this.lastSent = performance.now(); this.channel?.postMessage(bytes); }

  sendEvent(bytes: Uint8Array): void {
    this.events.set(bytes[6] | (bytes[7] << 8), bytes.slice());
    this.channel?.postMessage(bytes);
  }

  close(): void { this.channel?.close(); }
}

/** The receiving end: feeds a StreamReceiver with what another tab of this browser sends. */
export class BroadcastListener {
  private readonly channel: BroadcastChannel | null;
  private readonly timer: ReturnType<typeof setInterval> | null = null;
  private readonly id = Math.random().toString(36).slice(2);

  constructor(receiver: StreamReceiver) {
    this.channel = typeof BroadcastChannel !== 'undefined' ? new BroadcastChannel(RELAY_CHANNEL) : null;
    if (!this.channel) return;
    this.channel.onmessage = (e: MessageEvent<unknown>) => { if (e.data instanceof Uint8Array) receiver.receive(e.data); };
    const hello = (): void => this.channel?.postMessage({ type: 'hello', id: this.id } satisfies Hello);
    hello();
    this.timer = setInterval(hello, 1000);
  }

  close(): void { if (this.timer) clearInterval(this.timer); this.channel?.close(); }
}
