// Small vec3 / quaternion helpers on typed arrays with offsets, for the IK baseline and anyone else in the
// engine (the accentuation engine's retargeting may reuse them). Conventions:
//   - a vector is 3 floats at (arr, off); a quaternion is 4 floats x, y, z, w at (arr, off);
//   - `out` may alias any input: every function reads all its inputs before writing;
//   - nothing allocates. Two V8 caveats for per-frame code: a double passed to or returned from a call that
//     the optimiser does not inline is boxed (a heap allocation), and Math.hypot is not lowered (it boxes
//     its arguments), so lengths here are Math.sqrt of sums. The array-only helpers (qrotate, qmul, v3*,
//     headingOf) are safe anywhere; the ones taking scalar numbers are tiny (clamp, smooth01) or meant for
//     setup and tests.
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

// ---------------------------------------------------------------------------------------------- vec3

export function v3set(out: FloatArray, o: number, x: number, y: number, z: number): void {
  out[o] = x; out[o + 1] = y; out[o + 2] = z;
}

export function v3copy(out: FloatArray, o: number, a: FloatArray, ao: number): void {
  out[o] = a[ao]; out[o + 1] = a[ao + 1]; out[o + 2] = a[ao + 2];
}

/** out = a + b */
export function v3add(out: FloatArray, o: number, a: FloatArray, ao: number, b: FloatArray, bo: number): void {
  const x = a[ao] + b[bo], y = a[ao + 1] + b[bo + 1], z = a[ao + 2] + b[bo + 2];
  out[o] = x; out[o + 1] = y; out[o + 2] = z;
}

/** out = a − b */
export function v3sub(out: FloatArray, o: number, a: FloatArray, ao: number, b: FloatArray, bo: number): void {
  const x = a[ao] - b[bo], y = a[ao + 1] - b[bo + 1], z = a[ao + 2] - b[bo + 2];
  out[o] = x; out[o + 1] = y; out[o + 2] = z;
}

/** out = a · s */
export function v3scale(out: FloatArray, o: number, a: FloatArray, ao: number, s: number): void {
  out[o] = a[ao] * s; out[o + 1] = a[ao + 1] * s; out[o + 2] = a[ao + 2] * s;
}

/** out = a + b · s */
export function v3addScaled(out: FloatArray, o: number, a: FloatArray, ao: number, b: FloatArray, bo: number, s: number): void {
  const x = a[ao] + b[bo] * s, y = a[ao + 1] + b[bo + 1] * s, z = a[ao + 2] + b[bo + 2] * s;
  out[o] = x; out[o + 1] = y; out[o + 2] = z;
}

/** out = a + (b − a) · t */
export function v3lerp(out: FloatArray, o: number, a: FloatArray, ao: number, b: FloatArray, bo: number, t: number): void {
  const ax = a[ao], ay = a[ao + 1], az = a[ao + 2];
  out[o] = ax + (b[bo] - ax) * t; out[o + 1] = ay + (b[bo + 1] - ay) * t; out[o + 2] = az + (b[bo + 2] - az) * t;
}

export function v3dot(a: FloatArray, ao: number, b: FloatArray, bo: number): number {
  return a[ao] * b[bo] + a[ao + 1] * b[bo + 1] + a[ao + 2] * b[bo + 2];
}

/** out = a × b */
export function v3cross(out: FloatArray, o: number, a: FloatArray, ao: number, b: FloatArray, bo: number): void {
  const ax = a[ao], ay = a[ao + 1], az = a[ao + 2], bx = b[bo], by = b[bo + 1], bz = b[bo + 2];
  out[o] = ay * bz - az * by; out[o + 1] = az * bx - ax * bz; out[o + 2] = ax * by - ay * bx;
}

export function v3len(a: FloatArray, ao: number): number {
  const x = a[ao], y = a[ao + 1], z = a[ao + 2];
  return Math.sqrt(x * x + y * y + z * z);
}

export function v3dist(a: FloatArray, ao: number, b: FloatArray, bo: number): number {
  const x = a[ao] - b[bo], y = a[ao + 1] - b[bo + 1], z = a[ao + 2] - b[bo + 2];
  return Math.sqrt(x * x + y * y + z * z);
}

/**
 * out = a / |a|. Returns |a|. A zero or non-finite vector is written as (0, 0, 0) and returns 0, so callers
 * can test the return value and choose their own fallback direction.
 */
export function v3normalize(out: FloatArray, o: number, a: FloatArray, ao: number): number {
  const x = a[ao], y = a[ao + 1], z = a[ao + 2];
  const l = Math.sqrt(x * x + y * y + z * z);
  if (!(l > 1e-12) || !Number.isFinite(l)) { out[o] = 0; out[o + 1] = 0; out[o + 2] = 0; return 0; }
  const s = 1 / l;
  out[o] = x * s; out[o + 1] = y * s; out[o + 2] = z * s;
  return l;
}

// ---------------------------------------------------------------------------------------------- quaternions

export function qset(out: FloatArray, o: number, x: number, y: number, z: number, w: number): void {
  out[o] = x; out[o + 1] = y; out[o + 2] = z; out[o + 3] = w;
}

export function qcopy(out: FloatArray, o: number, a: FloatArray, ao: number): void {
  out[o] = a[ao]; out[o + 1] = a[ao + 1]; out[o + 2] = a[ao + 2]; out[o + 3] = a[ao + 3];
}

export function qidentity(out: FloatArray, o: number): void {
  out[o] = 0; out[o + 1] = 0; out[o + 2] = 0; out[o + 3] = 1;
}

/** out = a / |a|. Returns |a|; a zero or non-finite quaternion becomes the identity and returns 0. */
export function qnormalize(out: FloatArray, o: number, a: FloatArray, ao: number): number {
  const x = a[ao], y = a[ao + 1], z = a[ao + 2], w = a[ao + 3];
  const l = Math.sqrt(x * x + y * y + z * z + w * w);
  if (!(l > 1e-12) || !Number.isFinite(l)) { qidentity(out, o); return 0; }
  const s = 1 / l;
  out[o] = x * s; out[o + 1] = y * s; out[o + 2] = z * s; out[o + 3] = w * s;
  return l;
}

/** out = a · b (the rotation b, then a). */
export function qmul(out: FloatArray, o: number, a: FloatArray, ao: number, b: FloatArray, bo: number): void {
  const ax = a[ao], ay = a[ao + 1], az = a[ao + 2], aw = a[ao + 3];
  const bx = b[bo], by = b[bo + 1], bz = b[bo + 2], bw = b[bo + 3];
  out[o] = aw * bx + ax * bw + ay * bz - az * by;
  out[o + 1] = aw * by - ax * bz + ay * bw + az * bx;
  out[o + 2] = aw * bz + ax * by - ay * bx + az * bw;
  out[o + 3] = aw * bw - ax * bx - ay * by - az * bz;
}

/** out = conjugate(a), the inverse of a unit quaternion. */
export function qconj(out: FloatArray, o: number, a: FloatArray, ao: number): void {
  out[o] = -a[ao]; out[o + 1] = -a[ao + 1]; out[o + 2] = -a[ao + 2]; out[o + 3] = a[ao + 3];
}

/** out = q · (x, y, z) · q⁻¹ for a unit quaternion q. */
export function qrotateXYZ(out: FloatArray, o: number, q: FloatArray, qo: number, x: number, y: number, z: number): void {
  const qx = q[qo], qy = q[qo + 1], qz = q[qo + 2], qw = q[qo + 3];
  // t = 2 (q.xyz × v); v' = v + w t + q.xyz × t
  const tx = 2 * (qy * z - qz * y), ty = 2 * (qz * x - qx * z), tz = 2 * (qx * y - qy * x);
  out[o] = x + qw * tx + (qy * tz - qz * ty);
  out[o + 1] = y + qw * ty + (qz * tx - qx * tz);
  out[o + 2] = z + qw * tz + (qx * ty - qy * tx);
}

/**
 * out = q · v · q⁻¹ for a unit quaternion q. Takes only arrays and offsets, so optimised callers pass no
 * boxed doubles even when V8 does not inline it (prefer it to qrotateXYZ in per-frame code).
 */
export function qrotate(out: FloatArray, o: number, q: FloatArray, qo: number, v: FloatArray, vo: number): void {
  const qx = q[qo], qy = q[qo + 1], qz = q[qo + 2], qw = q[qo + 3];
  const x = v[vo], y = v[vo + 1], z = v[vo + 2];
  const tx = 2 * (qy * z - qz * y), ty = 2 * (qz * x - qx * z), tz = 2 * (qx * y - qy * x);
  out[o] = x + qw * tx + (qy * tz - qz * ty);
  out[o + 1] = y + qw * ty + (qz * tx - qx * tz);
  out[o + 2] = z + qw * tz + (qx * ty - qy * tx);
}

/** Rotation by `angle` about a unit axis. */
export function qfromAxisAngle(out: FloatArray, o: number, ax: number, ay: number, az: number, angle: number): void {
  const h = 0.5 * angle, s = Math.sin(h);
  out[o] = ax * s; out[o + 1] = ay * s; out[o + 2] = az * s; out[o + 3] = Math.cos(h);
}

/** Rotation by `yaw` about +Y. */
export function qfromYaw(out: FloatArray, o: number, yaw: number): void {
  const h = 0.5 * yaw;
  out[o] = 0; out[o + 1] = Math.sin(h); out[o + 2] = 0; out[o + 3] = Math.cos(h);
}

/**
 * The shortest-arc rotation taking unit vector a onto unit vector b. For opposite vectors it turns π
 * about an axis perpendicular to a (there is no unique answer; this one is at least deterministic).
 */
export function qfromTo(out: FloatArray, o: number, a: FloatArray, ao: number, b: FloatArray, bo: number): void {
  const ax = a[ao], ay = a[ao + 1], az = a[ao + 2], bx = b[bo], by = b[bo + 1], bz = b[bo + 2];
  const d = ax * bx + ay * by + az * bz;
  if (d < -0.999999) {
    // Any perpendicular axis: cross with the world axis least aligned with a.
    let px: number, py: number, pz: number;
    if (Math.abs(ax) < 0.6) { px = 0; py = az; pz = -ay; } else { px = -az; py = 0; pz = ax; }
    const l = Math.sqrt(px * px + py * py + pz * pz) || 1;
    out[o] = px / l; out[o + 1] = py / l; out[o + 2] = pz / l; out[o + 3] = 0;
    return;
  }
  // q = (a × b, 1 + a·b), normalised: the half-angle trick, no trigonometry.
  const cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx, w = 1 + d;
  const l = Math.sqrt(cx * cx + cy * cy + cz * cz + w * w);
  out[o] = cx / l; out[o + 1] = cy / l; out[o + 2] = cz / l; out[o + 3] = w / l;
}

/** Spherical interpolation along the shorter arc; t in [0, 1]. Inputs must be unit quaternions. */
export function qslerp(out: FloatArray, o: number, a: FloatArray, ao: number, b: FloatArray, bo: number, t: number): void {
  const ax = a[ao], ay = a[ao + 1], az = a[ao + 2], aw = a[ao + 3];
  let bx = b[bo], by = b[bo + 1], bz = b[bo + 2], bw = b[bo + 3];
  let c = ax * bx + ay * by + az * bz + aw * bw;
  if (c < 0) { c = -c; bx = -bx; by = -by; bz = -bz; bw = -bw; }
  let s0: number, s1: number;
  if (c > 0.9995) {
    // Nearly parallel: normalised lerp is indistinguishable and avoids dividing by sin ≈ 0.
    s0 = 1 - t; s1 = t;
  } else {
    const th = Math.acos(c), sn = Math.sin(th);
    s0 = Math.sin((1 - t) * th) / sn; s1 = Math.sin(t * th) / sn;
  }
  const x = s0 * ax + s1 * bx, y = s0 * ay + s1 * by, z = s0 * az + s1 * bz, w = s0 * aw + s1 * bw;
  const l = Math.sqrt(x * x + y * y + z * z + w * w) || 1;
  out[o] = x / l; out[o + 1] = y / l; out[o + 2] = z / l; out[o + 3] = w / l;
}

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

/** Unit axes as arrays, for qrotate in allocation-free code. */
export const AXIS_X: Float64Array = Float64Array.of(1, 0, 0);
export const AXIS_Y: Float64Array = Float64Array.of(0, 1, 0);
export const AXIS_NEG_Z: Float64Array = Float64Array.of(0, 0, -1);
export const TWO_PI = 2 * Math.PI;
