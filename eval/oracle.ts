// A reference, not a method: for every held-out frame, the one searched database pose that is closest to
// the ground truth. Each candidate is scaled to the held-out subject's height, turned about the head by the
// yaw that best fits the truth's 21 joints (closed form) and hung at the true head. It knows the answer, so
// it shows how far any method that outputs a single database pose per frame could get with this fold's
// database — a floor for the nearest-neighbour part of CoolMoves (a blend can land below it, rarely by much).
import { windowPoseRow, type MotionDatabase } from '../src/engine/dbtypes.ts';
import { J, JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';
import type { Recording } from './replay.ts';

/** The searched poses of a fold: one per distinct pose row (speed copies share it), with its subject's height. */
export interface Candidates { rows: Int32Array; heights: Float64Array }

/** The pose rows (into db.poses) of the windows a keep mask leaves, and each one's subject height. */
export function candidateRows(db: MotionDatabase, keep: Uint8Array): Candidates {
  const height = new Map<number, number>();
  for (let w = 0; w < db.windows; w++) {
    if (!keep[w]) continue;
    height.set(windowPoseRow(db, w), db.meta.subjects[db.windowSubject[w]]?.height ?? 1.7);
  }
  const rows = Int32Array.from([...height.keys()].sort((a, b) => a - b));
  return { rows, heights: Float64Array.from(rows, (r) => height.get(r)!) };
}

/**
 * Writes the oracle's world poses for a recording into `out` (frames × 63). `height` is the held-out
 * subject's; the candidates are candidateRows() of the fold's keep mask.
 */
export function oraclePoses(db: MotionDatabase, { rows, heights }: Candidates, height: number, rec: Recording, out: Float32Array): void {
  if (rows.length === 0) throw new Error('oracle: the fold leaves no database pose to choose from');
  const q = new Float64Array(POSE_FLOATS);
  const P = db.poses;
  for (let t = 0; t < rec.frames; t++) {
    const g = t * POSE_FLOATS;
    const hx = rec.truth[g + 3 * J.head], hy = rec.truth[g + 3 * J.head + 1], hz = rec.truth[g + 3 * J.head + 2];
    for (let j = 0; j < JOINT_COUNT; j++) { q[3 * j] = rec.truth[g + 3 * j] - hx; q[3 * j + 1] = rec.truth[g + 3 * j + 1] - hy; q[3 * j + 2] = rec.truth[g + 3 * j + 2] - hz; }
    let best = Infinity, bestRow = rows[0], bestC = 1, bestS = 0, bestScale = 1;
    for (let i = 0; i < rows.length; i++) {
      const o = rows[i] * POSE_FLOATS, s = height / heights[i];
      // Yaw about the head that best maps the candidate onto the truth (xz least squares).
      let cross = 0, dot = 0;
      for (let j = 0; j < JOINT_COUNT; j++) {
        const xs = P[o + 3 * j] * s, zs = P[o + 3 * j + 2] * s, xq = q[3 * j], zq = q[3 * j + 2];
        cross += xq * zs - zq * xs; dot += xq * xs + zq * zs;
      }
      const th = Math.atan2(cross, dot), c = Math.cos(th), sn = Math.sin(th);
      let e = 0;
      for (let j = 0; j < JOINT_COUNT && e < best; j++) {
        const x = P[o + 3 * j] * s, y = P[o + 3 * j + 1] * s, z = P[o + 3 * j + 2] * s;
        const dx = x * c + z * sn - q[3 * j], dy = y - q[3 * j + 1], dz = -x * sn + z * c - q[3 * j + 2];
        e += Math.sqrt(dx * dx + dy * dy + dz * dz);
      }
      if (e < best) { best = e; bestRow = rows[i]; bestC = c; bestS = sn; bestScale = s; }
    }
    const o = bestRow * POSE_FLOATS;
    for (let j = 0; j < JOINT_COUNT; j++) {
      const x = P[o + 3 * j] * bestScale, y = P[o + 3 * j + 1] * bestScale, z = P[o + 3 * j + 2] * bestScale;
      out[g + 3 * j] = hx + x * bestC + z * bestS;
      out[g + 3 * j + 1] = hy + y;
      out[g + 3 * j + 2] = hz - x * bestS + z * bestC;
    }
  }
}
