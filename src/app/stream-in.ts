// The stream's receiving end, the spectate mode's source: bytes from any transport (the relay's
// WebSocket, a same-browser BroadcastChannel) are decoded into an interpolation buffer, and each rendered
// frame shows the buffer's frame for that moment (~100 ms behind, src/stream/interpolate.ts). It also
// measures what the spectator page shows: delivery latency (arrival on the shared clock − the sender's
// sentAt), the rate frames arrive at, and the latest event of each type (activity, settings).
import { decodeEvent, decodeFrame, inspectRecord, RecordKind, type EventTypeName, type StreamEvent } from '../stream/format.ts';
import { createStreamFrame, type StreamFrame } from '../stream/frame.ts';
import { InterpolationBuffer } from '../stream/interpolate.ts';
import type { FrameContext, FrameSource } from './core/types.ts';

/** A sender that sent nothing for this long is "quiet". */
const LIVE_MS = 1000;

const LATENCY_SAMPLES = 90;

export class StreamReceiver implements FrameSource {
  /** The newest frame as it arrived (not interpolated). */
  readonly latest = createStreamFrame();
  readonly buffer: InterpolationBuffer;
  hasFrame = false;
  /** Median delivery latency over the last 90 frames, ms (NaN before the first). */
  latencyMs = NaN;
  /** Frames that arrived in the last whole second. */
  fps = 0;
  private readonly latencies = new Float64Array(LATENCY_SAMPLES);
  private readonly sorted = new Float64Array(LATENCY_SAMPLES);
  private latencyCount = 0;
  private fpsCount = 0;
  private fpsAt = 0;
  receivedAt = -Infinity;
  frames = 0;
  /** Records that were not a well-formed frame or event, dropped. */
  malformed = 0;
  readonly events = new Map<EventTypeName, StreamEvent>();
  onEvent: ((e: StreamEvent) => void) | null = null;

  /**
   * `clock(now)`: the shared clock's ms for performance.now() = now — the relay's (RelayConnection.relayNow)
   * or, between tabs of one browser, the wall clock (performance.timeOrigin + now).
   */
  constructor(private readonly clock: (now: number) => number = (now) => performance.timeOrigin + now, delayMs?: number) {
    this.buffer = new InterpolationBuffer(64, delayMs);
  }

  /** Takes one record as it arrived. `now` is performance.now(). */
  receive(bytes: Uint8Array, now = performance.now()): void {
    const kind = inspectRecord(bytes);
    try {
      if (kind === RecordKind.Frame) {
        decodeFrame(bytes, this.latest);
        this.buffer.push(this.latest, now);
        this.hasFrame = true; this.receivedAt = now; this.frames++;
        if (this.latest.sentAt > 0) this.addLatency(this.clock(now) - this.latest.sentAt);
        if (now - this.fpsAt >= 1000) { this.fps = this.fpsAt > 0 ? this.fpsCount * 1000 / (now - this.fpsAt) : 0; this.fpsCount = 0; this.fpsAt = now; }
        this.fpsCount++;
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
    return this.buffer.sample(ctx.now, out);
  }

  private addLatency(ms: number): void {
    this.latencies[this.latencyCount++ % LATENCY_SAMPLES] = ms;
    const n = Math.min(this.latencyCount, LATENCY_SAMPLES);
    const s = this.sorted.subarray(0, n);
    s.set(this.latencies.subarray(0, n));
    s.sort();
    this.latencyMs = n % 2 ? s[n >> 1] : (s[n / 2 - 1] + s[n / 2]) / 2;
  }
}
