// The stream's receiving end, the spectate mode's source: bytes from any transport (the relay's
// WebSocket, a same-browser BroadcastChannel) are decoded and kept, and each rendered frame shows the
// latest one. Events update the state a spectator shows (activity, settings); the latest of each
// type is kept.
import { decodeEvent, decodeFrame, inspectRecord, RecordKind, type EventTypeName, type StreamEvent } from '../stream/format.ts';
import { copyStreamFrame, createStreamFrame, type StreamFrame } from '../stream/frame.ts';
import type { FrameContext, FrameSource } from './core/types.ts';

/** A sender that sent nothing for this long is "quiet". */
const LIVE_MS = 1000;

export class StreamReceiver implements FrameSource {
  readonly latest = createStreamFrame();
  hasFrame = false;
  receivedAt = -Infinity;
  frames = 0;
  /** Records that were not a well-formed frame or event, dropped. */
  malformed = 0;
  readonly events = new Map<EventTypeName, StreamEvent>();
  onEvent: ((e: StreamEvent) => void) | null = null;
  private readonly scratch = createStreamFrame();

  /** Takes one record as it arrived. `now` is performance.now(). */
  receive(bytes: Uint8Array, now = performance.now()): void {
    const kind = inspectRecord(bytes);
    try {
      if (kind === RecordKind.Frame) {
        decodeFrame(bytes, this.scratch);
        copyStreamFrame(this.scratch, this.latest);
        this.hasFrame = true; this.receivedAt = now; this.frames++;
        return;
      }
      if (kind === RecordKind.Event) {
        const e = decodeEvent(bytes);
        this.events.set(e.type, e);
        this.onEvent?.(e);
        return;
      }
    } catch { /* counted below */ }
    this.malformed++;
  }

  /** True when a sender's frame arrived in the last second. */
  live(now = performance.now()): boolean { return now - this.receivedAt < LIVE_MS; }

  next(ctx: FrameContext, out: StreamFrame): boolean {
    if (!this.hasFrame || !this.live(ctx.now)) return false;
    copyStreamFrame(this.latest, out);
    return true;
  }
}
