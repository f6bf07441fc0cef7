// Analytic two-bone IK (law of cosines), in place on a pose array. Shared by the arms and legs of the IK
// baseline and usable by the accentuation engine's retargeting and the app.
import type { FloatArray } from './math.ts';

/** Scratch for the scalar wrappers (JS is single-threaded; each wrapper copies its result out at once). */
const ARGS = new Float64Array(9);

/**
 * Places the middle and end joints of a two-bone chain (e.g. upper arm → lower arm → hand) so the end
 * reaches the target, on a pose array where joint j occupies floats 3j..3j+2 (Float32Array or
 * Float64Array). The root joint is read (it must be finite) and never moved.
 *
 * - Bone lengths are exact: |mid − root| = len1 and |end − mid| = len2 (to the array's float precision),
 *   whatever the target.
 * - Reachable targets (|len1 − len2| ≤ distance ≤ len1 + len2) are hit exactly.
 * - Too far: the chain is straight and points at the target. Too close: the chain folds as far as it can
 *   along the root → target direction.
 * - `hint` is a world-space POINT the middle joint bends towards (a bend goal / pole target, e.g. the
 *   current elbow or root + a pole direction): the chain bends in the plane through root, target and
 *   hint, on the hint's side. Only the part of (hint − root) perpendicular to root → target matters. If
 *   the hint is on that line, or not finite, a deterministic perpendicular is used instead, so the result
 *   is always finite.
 * - A non-finite or coincident target keeps the chain straight towards the hint (or −Y).
 *
 * Returns the remaining distance from the end joint to the target (0 when reached; NaN never).
 *
 * Example (arm, bending towards the current elbow):
 *   solveTwoBone(pose, J.leftUpperArm, J.leftLowerArm, J.leftHand, tx, ty, tz,
 *     pose[3 * J.leftLowerArm], pose[3 * J.leftLowerArm + 1], pose[3 * J.leftLowerArm + 2], len1, len2);
 */
export function solveTwoBone(
  pose: FloatArray, rootJ: number, midJ: number, endJ: number,
  tx: number, ty: number, tz: number,
  hx: number, hy: number, hz: number,
  len1: number, len2: number,
): number {
  const r = 3 * rootJ, a = ARGS;
  a[0] = tx; a[1] = ty; a[2] = tz; a[3] = hx - pose[r]; a[4] = hy - pose[r + 1]; a[5] = hz - pose[r + 2];
  a[6] = len1; a[7] = len2;
  twoBone(pose, rootJ, midJ, endJ, a, 0);
  return a[8];
}

/**
 * solveTwoBone with the hint given as a world-space DIRECTION from the root (a pole vector, e.g.
 * elbow − shoulder) instead of a point. Everything else is identical.
 */
export function solveTwoBoneDir(
  pose: FloatArray, rootJ: number, midJ: number, endJ: number,
  tx: number, ty: number, tz: number,
  hx: number, hy: number, hz: number,
  len1: number, len2: number,
): number {
  const a = ARGS;
  a[0] = tx; a[1] = ty; a[2] = tz; a[3] = hx; a[4] = hy; a[5] = hz; a[6] = len1; a[7] = len2;
  twoBone(pose, rootJ, midJ, endJ, a, 0);
  return a[8];
}

/**
 * The array form of solveTwoBoneDir, for per-frame code: args[ao..ao+7] = target x, y, z, hint DIRECTION
 * x, y, z, len1, len2; the residual distance is written to args[ao+8]. No number crosses the call
 * boundary, so nothing is boxed even when V8 does not inline it.
 */
export function twoBone(pose: FloatArray, rootJ: number, midJ: number, endJ: number, args: FloatArray, ao: number): void {
  const r = 3 * rootJ, m = 3 * midJ, e = 3 * endJ;
  const rx = pose[r], ry = pose[r + 1], rz = pose[r + 2];
  let tx = args[ao], ty = args[ao + 1], tz = args[ao + 2];
  let hx = args[ao + 3], hy = args[ao + 4], hz = args[ao + 5];
  const len1 = args[ao + 6], len2 = args[ao + 7];
  if (!(Number.isFinite(hx) && Number.isFinite(hy) && Number.isFinite(hz))) { hx = 0; hy = -1; hz = 0; }
  // Only the hint's direction matters: rescale absurd magnitudes so squaring cannot overflow.
  const hm = Math.max(Math.abs(hx), Math.abs(hy), Math.abs(hz));
  if (hm > 1e100) { hx /= hm; hy /= hm; hz /= hm; }
  let targetOk = Number.isFinite(tx) && Number.isFinite(ty) && Number.isFinite(tz);
  const dx = targetOk ? tx - rx : 0, dy = targetOk ? ty - ry : 0, dz = targetOk ? tz - rz : 0;
  const dm = Math.max(Math.abs(dx), Math.abs(dy), Math.abs(dz));
  let dist = dm > 1e100
    ? dm * Math.sqrt((dx / dm) * (dx / dm) + (dy / dm) * (dy / dm) + (dz / dm) * (dz / dm))
    : Math.sqrt(dx * dx + dy * dy + dz * dz);
  const hl = Math.sqrt(hx * hx + hy * hy + hz * hz);
  let ux: number, uy: number, uz: number;
  if (dist > 1e-9 && Number.isFinite(dist)) {
    ux = dx / dist; uy = dy / dist; uz = dz / dist;
  } else {
    // No usable direction: point along the hint (or straight down).
    if (hl > 1e-9) { ux = hx / hl; uy = hy / hl; uz = hz / hl; } else { ux = 0; uy = -1; uz = 0; }
    dist = 0;
    if (!targetOk) { tx = rx; ty = ry; tz = rz; targetOk = true; }
  }

  // Bend direction: the hint without its component along u.
  const h = hx * ux + hy * uy + hz * uz;
  let bx = hx - h * ux, by = hy - h * uy, bz = hz - h * uz;
  let bl = Math.sqrt(bx * bx + by * by + bz * bz);
  if (!(bl > 1e-6 * (hl + 1e-9))) {
    // Hint along the chain: u × Y (or u × X when u is near vertical), perpendicular by construction.
    if (Math.abs(uy) < 0.9) { bx = -uz; by = 0; bz = ux; } else { bx = 0; by = uz; bz = -uy; }
    bl = Math.sqrt(bx * bx + by * by + bz * bz);
  }
  bx /= bl; by /= bl; bz /= bl;

  const reach = len1 + len2, minReach = Math.abs(len1 - len2);
  const c = dist > reach ? reach : dist < minReach ? minReach : dist;
  // Law of cosines: the middle joint's distance along u (a) and away from the axis (k).
  const a = c > 1e-12 ? (len1 * len1 - len2 * len2 + c * c) / (2 * c) : 0;
  const k = Math.sqrt(Math.max(0, len1 * len1 - a * a));
  const mx = rx + ux * a + bx * k, my = ry + uy * a + by * k, mz = rz + uz * a + bz * k;
  pose[m] = mx; pose[m + 1] = my; pose[m + 2] = mz;

  // End joint: towards the (clamped) target point from the middle joint, at exactly len2.
  let ex = rx + ux * c - mx, ey = ry + uy * c - my, ez = rz + uz * c - mz;
  let el = Math.sqrt(ex * ex + ey * ey + ez * ez);
  if (!(el > 1e-12)) { ex = ux; ey = uy; ez = uz; el = 1; }
  const s = len2 / el;
  const px = mx + ex * s, py = my + ey * s, pz = mz + ez * s;
  pose[e] = px; pose[e + 1] = py; pose[e + 2] = pz;
  const rx2 = px - tx, ry2 = py - ty, rz2 = pz - tz;
  args[ao + 8] = Math.sqrt(rx2 * rx2 + ry2 * ry2 + rz2 * rz2);
}
