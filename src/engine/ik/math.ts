// Scalar helpers and the few orientation helpers gl-matrix has no counterpart for, for the IK baseline and
// anyone else in the engine. Conventions:
//   - a quaternion is 4 floats x, y, z, w (gl-matrix's order) at (arr, off);
//   - nothing allocates. Two V8 caveats for per-frame code: a double passed to or returned from a call that
//     the optimiser does not inline is boxed (a heap allocation), and Math.hypot is not lowered (it boxes
//     its arguments), so lengths are Math.sqrt of sums. headingOf takes arrays only and is safe anywhere;
//     the ones taking scalar numbers are tiny (clamp, smooth01) or meant for setup and tests.
//   - angles are radians; yaw is a rotation about +Y, and yaw 0 faces −Z (the canonical rest facing).

export type FloatArray = Float32Array | Float64Array;

// ---------------------------------------------------------------------------------------------- scalars

export function clamp(x: number, lo: number, hi: number): number {
  return x < lo ? lo : x > hi ? hi : x;
}

export function lerp(a: number, b: number, t: number): number {
  return a + (b - a) * t;
}

/** Hermite smoothstep of t already in [0, 1] (small enough that V8 always inlines it). */
export function smooth01(t: number): number {
  return t * t * (3 - 2 * t);
}

/** Hermite smoothstep from 0 at e0 to 1 at e1 (e0 < e1). */
export function smoothstep(e0: number, e1: number, x: number): number {
  const t = clamp((x - e0) / (e1 - e0), 0, 1);
  return t * t * (3 - 2 * t);
}

/** Wraps an angle to (−π, π]. Non-finite input gives 0 so a bad angle can never poison a filter. */
export function wrapAngle(a: number): number {
  if (!Number.isFinite(a)) return 0;
  if (a > -Math.PI && a <= Math.PI) return a;
  const twoPi = 2 * Math.PI;
  a -= twoPi * Math.floor((a + Math.PI) / twoPi);
  return a <= -Math.PI ? a + twoPi : a;
}

/**
 * Blend factor of a first-order low-pass filter with time constant tau over a step of dt seconds:
 * x += (target − x) · expBlend(dt, tau). Frame-rate independent, 0 for dt = 0, → 1 for dt ≫ tau.
 */
export function expBlend(dt: number, tau: number): number {
  return tau > 0 ? 1 - Math.exp(-dt / tau) : 1;
}

/** Yaw of a horizontal heading (x, z): 0 for −Z, +π/2 for −X (a left turn seen from above). */
export function yawOfHeading(x: number, z: number): number {
  return Math.atan2(-x, -z);
}

// Vector and quaternion algebra is gl-matrix's (vec3 / quat / mat3 write into `out` arguments, so they do not
// allocate); code with packed registers passes views made once (subarray allocates). Only what gl-matrix
// lacks is here.

/**
 * The heading of an orientation on the XZ plane: the yaw of −Z rotated by q (the rest avatar faces −Z).
 * When q looks nearly straight up or down, −Z has no horizontal part, so the rotated up vector stands
 * in for it (looking down, the top of the head points forward): heading = f_xz − f_y · u_xz, which equals
 * f_xz when level and stays forward through the vertical. Writes the unnormalised heading (x, z) to
 * out[o], out[o+1] and its length to out[o+2], a reliability (1 when level, ≈ 0 only for some upside-down
 * orientations; callers should keep their previous yaw below ~0.2). Yaw = atan2(−x, −z).
 */
export function headingOf(out: FloatArray, o: number, q: FloatArray, qo: number): void {
  const qx = q[qo], qy = q[qo + 1], qz = q[qo + 2], qw = q[qo + 3];
  // f = q · (0, 0, −1) and u = q · (0, 1, 0), written out (columns of the rotation matrix).
  const fx = -2 * (qx * qz + qw * qy), fy = -2 * (qy * qz - qw * qx), fz = -(1 - 2 * (qx * qx + qy * qy));
  const ux = 2 * (qx * qy - qw * qz), uz = 2 * (qy * qz + qw * qx);
  const hx = fx - fy * ux, hz = fz - fy * uz;
  out[o] = hx; out[o + 1] = hz; out[o + 2] = Math.sqrt(hx * hx + hz * hz);
}

// ---------------------------------------------------------------------------------------------- constants

/** Unit axes as arrays, for vec3.transformQuat in allocation-free code. */
export const AXIS_X: Float64Array = Float64Array.of(1, 0, 0);
export const AXIS_Y: Float64Array = Float64Array.of(0, 1, 0);
export const AXIS_NEG_Z: Float64Array = Float64Array.of(0, 0, -1);
export const TWO_PI = 2 * Math.PI;
