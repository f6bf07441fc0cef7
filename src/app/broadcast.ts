// Same-browser spectating over a BroadcastChannel (the fallback when no relay server is reachable):
// a tab that draws avatars (an XR session, or the desktop demo) shares its StreamFrames with spectator
// tabs of the same browser on the same machine.
//
// Spectators announce themselves every second; a driving tab sends frames (≤ 30 Hz) only while it has
// heard from a spectator in the last three seconds, so a lone tab sends nothing.
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { copyStreamFrame, createStreamFrame, type StreamFrame } from '../stream/frame.ts';
import type { FrameContext, FrameSink, FrameSource } from './core/types.ts';

export const RELAY_CHANNEL = 'coolmoves-relay';
const SEND_INTERVAL_MS = 1000 / 30;
const SPECTATOR_TIMEOUT_MS = 3000;
/** A driving tab that sent nothing for this long is "quiet". */
const LIVE_MS = 1000;

type Msg = { type: 'frame'; frame: StreamFrame } | { type: 'hello'; id: string };

/** The sending end: a sink of the play mode. */
export class BroadcastSink implements FrameSink {
  private readonly channel: BroadcastChannel | null;
  private lastHello = -Infinity;
  private lastSent = -Infinity;

  constructor() {
    this.channel = typeof BroadcastChannel !== 'undefined' ? new BroadcastChannel(RELAY_CHANNEL) : null;
    if (this.channel) this.channel.onmessage = (e: MessageEvent<Msg>) => { if (e.data?.type === 'hello') this.lastHello = performance.now(); };
  }

  get listening(): boolean { return performance.now() - this.lastHello < SPECTATOR_TIMEOUT_MS; }

  consume(frame: StreamFrame, ctx: FrameContext): void {
    const now = ctx.now;
    if (!this.channel || now - this.lastHello > SPECTATOR_TIMEOUT_MS || now - this.lastSent < SEND_INTERVAL_MS) return;
    this.lastSent = now;
    frame.sentAt = now;
    this.channel.postMessage({ type: 'frame', frame } satisfies Msg);
  }

  close(): void { this.channel?.close(); }
}

/** The receiving end: the spectate mode's source (the latest frame while the driving tab is live). */
export class BroadcastSource implements FrameSource {
  readonly latest = createStreamFrame();
  hasFrame = false;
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
      if (m?.type !== 'frame' || !(m.frame?.ik instanceof Float32Array) || m.frame.ik.length !== POSE_FLOATS) return;
      copyStreamFrame(m.frame, this.latest);
      this.hasFrame = true; this.receivedAt = performance.now(); this.frames++;
    };
    const hello = (): void => this.channel?.postMessage({ type: 'hello', id: this.id } satisfies Msg);
    hello();
    this.timer = setInterval(hello, 1000);
  }

  /** True when a driving tab sent something in the last second. */
  get live(): boolean { return performance.now() - this.receivedAt < LIVE_MS; }

  next(_ctx: FrameContext, out: StreamFrame): boolean {
    if (!this.hasFrame || !this.live) return false;
    copyStreamFrame(this.latest, out);
    return true;
  }

  close(): void { if (this.timer) clearInterval(this.timer); this.channel?.close(); }
}
