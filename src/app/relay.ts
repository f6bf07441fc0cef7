// Spectator relay: a tab that drives avatars (an XR session, or the desktop demo) shares what it
// draws with spectator tabs (?spectator=1) of the same browser on the same machine, over a
// BroadcastChannel. A headset's own browser is another machine: its session can't be watched this
// way (that would need a network relay, which this app does not have).
//
// Spectators announce themselves every second; a driving tab sends frames (≤ 30 Hz) only while it
// has heard from a spectator in the last three seconds, so a lone tab sends nothing.
import { POSE_FLOATS } from '../engine/skeleton.ts';
import type { AvatarChoice } from './settings.ts';

export const RELAY_CHANNEL = 'coolmoves-relay';
const SEND_INTERVAL_MS = 1000 / 30;
const SPECTATOR_TIMEOUT_MS = 3000;

export interface RelayFrame {
  type: 'frame';
  source: 'xr' | 'demo';
  sentAt: number;
  /** CoolMoves pose (POSE_FLOATS) or null when the engine has none. */
  coolmoves: Float32Array | null;
  ik: Float32Array;
  ikOffset: [number, number, number];
  /** Head (eyes) position + orientation, and the two controllers' ray poses (null: not tracked). */
  head: number[];
  left: number[] | null;
  right: number[] | null;
  avatars: AvatarChoice;
  legs: boolean;
  mirror: boolean;
  database: string | null;
  engine: string;
}

type Msg = RelayFrame | { type: 'hello'; id: string };

export class RelaySender {
  private readonly channel: BroadcastChannel | null;
  private lastHello = -Infinity;
  private lastSent = -Infinity;

  constructor() {
    this.channel = typeof BroadcastChannel !== 'undefined' ? new BroadcastChannel(RELAY_CHANNEL) : null;
    if (this.channel) this.channel.onmessage = (e: MessageEvent<Msg>) => { if (e.data?.type === 'hello') this.lastHello = performance.now(); };
  }

  get listening(): boolean { return performance.now() - this.lastHello < SPECTATOR_TIMEOUT_MS; }

  /** Sends a frame if a spectator is listening and the rate allows; build() is only called then. */
  maybeSend(now: number, build: () => RelayFrame): void {
    if (!this.channel || now - this.lastHello > SPECTATOR_TIMEOUT_MS || now - this.lastSent < SEND_INTERVAL_MS) return;
    this.lastSent = now;
    this.channel.postMessage(build());
  }

  close(): void { this.channel?.close(); }
}

export class RelayReceiver {
  latest: RelayFrame | null = null;
  receivedAt = -Infinity;
  frames = 0;
  private readonly channel: BroadcastChannel | null;
  private readonly timer: ReturnType<typeof setInterval> | null = null;
  private readonly id = Math.random().toString(36).slice(2);

  constructor() {
    this.channel = typeof BroadcastChannel !== 'undefined' ? new BroadcastChannel(RELAY_CHANNEL) : null;
    if (!this.channel) return;
    this.channel.onmessage = (e: MessageEvent<Msg>) => {
      const m = e.data;
      if (m?.type !== 'frame' || !(m.ik instanceof Float32Array) || m.ik.length !== POSE_FLOATS) return;
      this.latest = m; this.receivedAt = performance.now(); this.frames++;
    };
    const hello = (): void => this.channel?.postMessage({ type: 'hello', id: this.id } satisfies Msg);
    hello();
    this.timer = setInterval(hello, 1000);
  }

  /** True when a driving tab sent something in the last second. */
  get live(): boolean { return performance.now() - this.receivedAt < 1000; }

  close(): void { if (this.timer) clearInterval(this.timer); this.channel?.close(); }
}
