// The typed message protocol between the render thread and the engine Worker.
// Frames go in and poses come out as transferred buffers that travel back and forth in a small pool,
// so the steady state allocates nothing on either side and never copies a frame.
import type { BodyCalibration } from '../engine/types.ts';
import type { AccentParams } from '../engine/accentuate.ts';
import type { SharedChannels } from './shared-exchange.ts';

/**
 * The parameters a user changes live: the engine's own (AccentParams, defaults in DEFAULT_ACCENT_PARAMS),
 * the search backend's name ('' keeps the default) and the crossfade time (s) when the source changes.
 */
export type EngineParams = AccentParams & { backend: string; crossfadeSeconds: number };

export type ToWorker =
  | { type: 'load'; id: number; url: string }
  /** Auto: load every activity database and let the detector choose among them (engine/auto.ts). */
  | { type: 'auto'; id: number; databases: { name: string; url: string }[] }
  | { type: 'params'; params: Partial<EngineParams> }
  | { type: 'body'; body: BodyCalibration }
  /** Leave clip `clip` (its frames [from, to) when given) out of the search; null: search everything. */
  | { type: 'exclude'; clip: number | null; from?: number; to?: number }
  | { type: 'reset' }
  /** `input` is a transferred Float64Array(INPUT_FLOATS); `recycle` returns an old pose buffer. */
  | { type: 'frame'; seq: number; sentAt: number; input: Float64Array; recycle: Float32Array | null }
  /** From now on frames arrive and poses leave through shared memory (shared-exchange.ts), not messages. */
  | { type: 'shared'; channels: SharedChannels }
  /** Start (on) or stop writing the solver trace (src/recording/trace.ts) of every message and frame handled. */
  | { type: 'trace'; on: boolean }
  /** Test hook: makes the worker throw from its message handler, as a crash would. */
  | { type: 'crash' };

/** Where a database load's time went, in the Worker (ms): the download, the read (checks and decoding), the engine. */
export interface LoadStages { fetchMs: number; readMs: number; engineMs: number }

export type FromWorker =
  /** `bootMs`: the Worker's own clock when its module had run (from its creation: script fetch, compile, run). */
  | { type: 'ready'; bootMs: number }
  /** `activities`: for Auto, the activities it chooses among. */
  | { type: 'loaded'; id: number; name: string; windows: number; loadMs: number; buildMs: number; backend: string; activities?: string[]; stages?: LoadStages }
  /**
   * `pose` holds POSE_FLOATS joint positions; `input` is the frame's buffer, handed back for reuse;
   * `matchSpeed` the matches' travel speed (m/s, seated running); `activity` the one Auto shows (else null);
   * `feet` the foot lock's state (engine/foot-lock.ts footStateBits).
   */
  | { type: 'pose'; seq: number; sentAt: number; pose: Float32Array; input: Float64Array; matchWeight: number; matchSpeed: number; activity: string | null; feet: number; engineMs: number }
  | { type: 'error'; id: number | null; code: string; message: string }
  /** A batch of trace records (transferred), sent every 100 ms while tracing; `last` when tracing stopped. */
  | { type: 'trace'; records: Uint8Array; last: boolean };
