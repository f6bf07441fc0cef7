// The stream's sending end, a sink of the play mode: each frame is encoded once (src/stream/format.ts,
// float32 poses, no allocation) and offered to every transport — the relay's WebSocket, the same-browser
// BroadcastChannel. A transport decides for itself whether to send (someone listening, rate, a socket
// that is backing up); nothing here ever waits, so the headset's frame loop never stalls on the network.
import { encodeEvent, FrameEncoder, type StreamEvent } from '../stream/format.ts';
import type { StreamFrame } from '../stream/frame.ts';
import type { FrameContext, FrameSink } from './core/types.ts';

export interface StreamTransport {
  /** True when sending a frame now would reach someone (cheap; called every frame). */
  wantsFrame(now: number): boolean;
  /** The ms on the transport's shared clock for `now` (the relay's clock; the page's own for BroadcastChannel). */
  clock(now: number): number;
  /** Sends an encoded frame. Must not block; may drop. The bytes are reused after the call: copy to keep. */
  sendFrame(bytes: Uint8Array): void;
  /** Sends an encoded event (rare; a transport should keep the latest of each type for late joiners). */
  sendEvent(bytes: Uint8Array): void;
}

export class StreamSink implements FrameSink {
  readonly transports: StreamTransport[] = [];
  private readonly encoder = new FrameEncoder('f32');
  /** Frames encoded and offered. */
  frames = 0;

  constructor(transports: StreamTransport[] = []) { this.transports.push(...transports); }

  consume(frame: StreamFrame, ctx: FrameContext): void {
    let bytes: Uint8Array | null = null;
    for (const t of this.transports) {
      if (!t.wantsFrame(ctx.now)) continue;
      if (!bytes) { bytes = this.encoder.encode(frame); this.frames++; }
      this.encoder.stamp(t.clock(ctx.now));
      t.sendFrame(bytes);
    }
  }

  event(e: StreamEvent): void {
    const bytes = encodeEvent(e);
    for (const t of this.transports) t.sendEvent(bytes);
  }
}
