// Plain-data contracts between the XR input, the solvers (accentuation engine, IK baseline), the Worker and
// the renderer. Everything is a flat typed array so a frame crosses the Worker boundary as one transfer
// and the per-frame path allocates nothing.

/**
 * One XR frame of tracking input, in a Float64Array of INPUT_FLOATS (time needs float64: a session lasts hours).
 * Positions in metres in the `local-floor` space (Y up, floor at y = 0); quaternions x, y, z, w.
 * The head is the canonical head joint (base of the skull), which the app derives from the headset's
 * viewer pose; the hands are the wrists, derived from the controllers' grip poses (src/engine/xr-input.ts).
 * A tracked flag of 0 means that device's pose is stale or missing this frame.
 */
export const IN_TIME = 0;
export const IN_HEAD_POS = 1;
export const IN_HEAD_QUAT = 4;
export const IN_LEFT_POS = 8;
export const IN_LEFT_QUAT = 11;
export const IN_RIGHT_POS = 15;
export const IN_RIGHT_QUAT = 18;
export const IN_LEFT_TRACKED = 22;
export const IN_RIGHT_TRACKED = 23;
export const INPUT_FLOATS = 24;

export function createInputFrame(): Float64Array {
  const f = new Float64Array(INPUT_FLOATS);
  f[IN_HEAD_QUAT + 3] = 1;
  f[IN_LEFT_QUAT + 3] = 1;
  f[IN_RIGHT_QUAT + 3] = 1;
  return f;
}

/** The user's body, measured at calibration or defaulted. Metres. */
export interface BodyCalibration {
  /** Standing height, floor to the top of the head. */
  height: number;
  /** Fingertip to fingertip with the arms spread; 0 = derive from height (≈ 1.0 × height). */
  armSpan: number;
}

export const DEFAULT_BODY: BodyCalibration = { height: 1.7, armSpan: 0 };

/**
 * A solver turns input frames into full-body poses: world joint positions, POSE_FLOATS floats
 * (see skeleton.ts), written into `out`. The accentuation engine and the IK baseline both implement it,
 * so the app, the Worker and the evaluation can swap them without special cases.
 */
export interface PoseSolver {
  /** Forget all temporal state (filters, planted feet, ring buffers). */
  reset(): void;
  setBody(body: BodyCalibration): void;
  /** Solve one frame. Must never write NaN, whatever the input. */
  solve(input: Float64Array, out: Float32Array): void;
}
