// The typed message protocol between the render thread and the engine Worker.
// Frames go in and poses come out as transferred buffers that travel back and forth in a small pool,
// so the steady state allocates nothing on either side and never copies a frame.
import type { BodyCalibration } from '../engine/types.ts';
import type { AccentParams } from '../engine/accentuate.ts';
import type { SharedChannels } from './shared-exchange.ts';

/**
 * The parameters a user changes live: the engine's own (AccentParams, defaults in DEFAULT_ACCENT_PARAMS)
 * and the search backend's name ('' keeps the default).
 */
export type EngineParams = AccentParams & { backend: string };

export type ToWorker =
  | { type: 'load'; id: number; url: string }
  | { type: 'params'; params: Partial<EngineParams> }
  | { type: 'body'; body: BodyCalibration }
  /** Leave clip `clip` (its frames [from, to) when given) out of the search; null: search everything. */
  | { type: 'exclude'; clip: number | null; from?: number; to?: number }
  | { type: 'reset' }
  /** `input` is a transferred Float64Array(INPUT_FLOATS); `recycle` returns an old pose buffer. */
  | { type: 'frame'; seq: number; sentAt: number; input: Float64Array; recycle: Float32Array | null }
  /** From now on frames arrive and poses leave through shared memory (shared-exchange.ts), not messages. */
  | { type: 'shared'; channels: SharedChannels }
  /** Test hook: makes the worker throw from its message handler, as a crash would. */
  | { type: 'crash' };

export type FromWorker =
  | { type: 'ready' }
  | { type: 'loaded'; id: number; name: string; windows: number; loadMs: number; buildMs: number; backend: string }
  /** `pose` holds POSE_FLOATS joint positions; `input` is the frame's buffer, handed back for reuse. */
  | { type: 'pose'; seq: number; sentAt: number; pose: Float32Array; input: Float64Array; matchWeight: number; engineMs: number }
  | { type: 'error'; id: number | null; code: string; message: string };
