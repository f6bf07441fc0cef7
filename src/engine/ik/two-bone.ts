// Analytic two-bone IK (law of cosines), in place on a pose array. Shared by the arms and legs of the IK
// baseline and usable by the accentuation engine's retargeting.
import type { FloatArray } from './math.ts';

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
  const r = 3 * rootJ;
  return solveTwoBoneDir(pose, rootJ, midJ, endJ, tx, ty, tz, hx - pose[r], hy - pose[r + 1], hz - pose[r + 2], len1, len2);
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
  const r = 3 * rootJ, m = 3 * midJ, e = 3 * endJ;
  const rx = pose[r], ry = pose[r + 1], rz = pose[r + 2];
  if (!(Number.isFinite(hx) && Number.isFinite(hy) && Number.isFinite(hz))) { hx = 0; hy = -1; hz = 0; }
  let targetOk = Number.isFinite(tx) && Number.isFinite(ty) && Number.isFinite(tz);
  let dx = targetOk ? tx - rx : 0, dy = targetOk ? ty - ry : 0, dz = targetOk ? tz - rz : 0;
  let dist = Math.hypot(dx, dy, dz);
  let ux: number, uy: number, uz: number;
  if (dist > 1e-9 && Number.isFinite(dist)) {
    ux = dx / dist; uy = dy / dist; uz = dz / dist;
  } else {
    // No usable direction: point along the hint (or straight down).
    const hl = Math.hypot(hx, hy, hz);
    if (hl > 1e-9) { ux = hx / hl; uy = hy / hl; uz = hz / hl; } else { ux = 0; uy = -1; uz = 0; }
    dist = 0;
    if (!targetOk) { tx = rx; ty = ry; tz = rz; targetOk = true; }
  }

  // Bend direction: the hint without its component along u.
  const h = hx * ux + hy * uy + hz * uz;
  let bx = hx - h * ux, by = hy - h * uy, bz = hz - h * uz;
  let bl = Math.hypot(bx, by, bz);
  if (!(bl > 1e-6 * (Math.hypot(hx, hy, hz) + 1e-9))) {
    // Hint parallel to the chain: cross u with the world axis least aligned with it.
    // (u × Y or u × X: perpendicular to u by construction, length ≥ 0.43.)
    if (Math.abs(uy) < 0.9) { bx = -uz; by = 0; bz = ux; } else { bx = 0; by = uz; bz = -uy; }
    bl = Math.hypot(bx, by, bz);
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
  let el = Math.hypot(ex, ey, ez);
  if (!(el > 1e-12)) { ex = ux; ey = uy; ez = uz; el = 1; }
  const s = len2 / el;
  const px = mx + ex * s, py = my + ey * s, pz = mz + ez * s;
  pose[e] = px; pose[e + 1] = py; pose[e + 2] = pz;
  return Math.hypot(px - tx, py - ty, pz - tz);
}
