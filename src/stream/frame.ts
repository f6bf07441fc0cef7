// The stream frame: everything one rendered frame shows, as plain typed arrays (no three.js, no DOM), so
// the same object is filled by any input source (an XR session, a database clip, a recording, the relay),
// drawn by the app's sinks, and encoded byte for byte by src/stream/format.ts for the relay and the
// recorder. docs/stream-format.md specifies the bytes.
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { createInputFrame, IN_HEAD_POS, IN_LEFT_TRACKED } from '../engine/types.ts';

/** Bits of StreamFrame.flags. */
export const FrameFlag = {
  /** The CoolMoves avatar is drawn (the engine had a fresh pose and the user did not pick IK only). */
  CoolMovesShown: 1,
  /** The IK avatar is drawn. */
  IkShown: 2,
  /** Legs are drawn. */
  Legs: 4,
  /** The mirror is on. */
  Mirror: 8,
  /** The input came from a headset (an XR session), not a replay. */
  Headset: 16,
} as const;

/** StreamFrame.engineState: the engine client's state. */
export const EngineState = { idle: 0, loading: 1, ready: 2, error: 3 } as const;
export type EngineStateName = keyof typeof EngineState;
export const ENGINE_STATE_NAMES: readonly EngineStateName[] = ['idle', 'loading', 'ready', 'error'];

export interface StreamFrame {
  /** The sender's frame counter (wraps at 2³²). */
  seq: number;
  /** When it was sent, ms on the relay's clock (0 when not sent). Receivers measure delivery latency from it. */
  sentAt: number;
  /** The engine's input frame (src/engine/types.ts): time (s), head joint pose, wrist poses, tracked flags. */
  readonly input: Float64Array;
  /** The CoolMoves pose as drawn (after the arm re-solve); meaningful when FrameFlag.CoolMovesShown. */
  readonly coolmoves: Float32Array;
  /** The IK pose. */
  readonly ik: Float32Array;
  flags: number;
  engineState: number;
  /** The engine's mean match weight for the pose (0…1), its solve time and the Worker's round trip (ms). */
  matchWeight: number;
  engineMs: number;
  workerLatencyMs: number;
}

export function createStreamFrame(): StreamFrame {
  return {
    seq: 0, sentAt: 0, input: createInputFrame(),
    coolmoves: new Float32Array(POSE_FLOATS), ik: new Float32Array(POSE_FLOATS),
    flags: 0, engineState: EngineState.idle, matchWeight: 0, engineMs: 0, workerLatencyMs: 0,
  };
}

/**
 * Rounds the input frame's poses (not its time or flags) to float32, the precision the stream stores,
 * so that the input a recording holds is exactly the input the engine saw and a re-run can be compared
 * bit for bit. The change is below 0.25 µm at room scale.
 */
export function roundInputToStreamPrecision(input: Float64Array): void {
  for (let i = IN_HEAD_POS; i < IN_LEFT_TRACKED; i++) input[i] = Math.fround(input[i]);
}

/** Copies every field of `from` into `to` (no allocation). */
export function copyStreamFrame(from: StreamFrame, to: StreamFrame): StreamFrame {
  to.seq = from.seq; to.sentAt = from.sentAt;
  to.input.set(from.input); to.coolmoves.set(from.coolmoves); to.ik.set(from.ik);
  to.flags = from.flags; to.engineState = from.engineState;
  to.matchWeight = from.matchWeight; to.engineMs = from.engineMs; to.workerLatencyMs = from.workerLatencyMs;
  return to;
}
