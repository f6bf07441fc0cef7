// Left–right mirrored copies of a database's windows: a load-time augmentation, as Holden's motion
// matching mirrors its animation database. A left-handed dribble becomes a right-handed one, a stance
// with the left foot forward its opposite; the captured motion is doubled for no capture and no bytes.
//
// The mirror is the reflection x → −x (M = diag(−1, 1, 1)) with the left and right joints swapped. It
// commutes with the feature frames: a head-yaw frame turns by the head's yaw θ, the mirrored head's yaw is
// −θ, and R(−θ)·M = M·R(θ), so a mirrored window's head-relative hand samples, velocities and accelerations
// are the original's with x negated — the other hand's. Its features are therefore derived exactly (up to
// the int16 quantisation of the stored ones) from the stored ones, without the source mocap.
//
// A mirrored window keeps its clip, subject, frame and speed factor: every fold that leaves a clip or a
// subject out leaves its mirrored copies out with it, as it does the speed-augmented ones.
import type { HandFeatures, MotionDatabase } from './dbtypes.ts';
import { JOINT_COUNT, JOINT_NAMES, POSE_FLOATS } from './skeleton.ts';
import { projectPca } from './features.ts';

/** Each joint's mirror partner (the same joint on the body's midline). */
export const MIRROR_JOINT: Int8Array = Int8Array.from(JOINT_NAMES, (name) => {
  const other = name.startsWith('left') ? `right${name.slice(4)}` : name.startsWith('right') ? `left${name.slice(5)}` : name;
  return JOINT_NAMES.indexOf(other as (typeof JOINT_NAMES)[number]);
});

/** Mirrors one pose (joint xyz triples) from src at srcOff to dst at dstOff (must not alias). */
export function mirrorPose(src: ArrayLike<number>, srcOff: number, dst: Float32Array, dstOff: number): void {
  for (let j = 0; j < JOINT_COUNT; j++) {
    const s = srcOff + 3 * MIRROR_JOINT[j], d = dstOff + 3 * j;
    dst[d] = -src[s];
    dst[d + 1] = src[s + 1];
    dst[d + 2] = src[s + 2];
  }
}

/**
 * The mirrored copy of `from`'s normalised features, in `to`'s normalisation (the left hand's features
 * are the mirrored right hand's), appended after n original rows of `to`. Feature dimensions are
 * interleaved xyz (docs/motiondb-format.md), so every third one, from 0, is an x.
 */
function mirroredHand(to: HandFeatures, from: HandFeatures): HandFeatures {
  const n = to.n, d = to.dims, p = to.pcaDims;
  const features = new Float32Array(2 * n * d);
  features.set(to.features.subarray(0, n * d));
  for (let w = 0; w < n; w++) {
    for (let i = 0; i < d; i++) {
      const sign = i % 3 === 0 ? -1 : 1;
      const raw = sign * (from.features[w * d + i] * from.scale[i] + from.offset[i]);
      // An infinite scale is a group weighted 0: its values are 0 whatever the raw feature is.
      features[(n + w) * d + i] = Number.isFinite(to.scale[i]) ? (raw - to.offset[i]) / to.scale[i] : 0;
    }
  }
  // The new rows are projected on the stored basis: the search's bounds hold for any orthonormal basis (and
  // the ingest fitted it to the mirrored rows too).
  const projected = new Float32Array(2 * n * p);
  projected.set(to.projected.subarray(0, n * p));
  for (let w = n; w < 2 * n; w++) {
    projectPca(features.subarray(w * d, (w + 1) * d), to.pcaMean, to.pcaComponents, p, projected.subarray(w * p, (w + 1) * p));
  }
  return { ...to, n: 2 * n, features, projected };
}

/**
 * The database with a mirrored copy of every window appended (window N + w mirrors window w), and every
 * captured frame's mirrored pose and head frame after the F captured frames (rows F … 2F − 1).
 */
export function withMirroredWindows(db: MotionDatabase): MotionDatabase {
  const n = db.windows, f = db.frames;
  const poses = new Float32Array(2 * f * POSE_FLOATS);
  poses.set(db.poses.subarray(0, f * POSE_FLOATS));
  for (let r = 0; r < f; r++) mirrorPose(db.poses, r * POSE_FLOATS, poses, (f + r) * POSE_FLOATS);
  const head = new Float32Array(2 * f * 7);
  head.set(db.head.subarray(0, f * 7));
  for (let r = 0; r < f; r++) {
    const s = r * 7, d = (f + r) * 7, hd = db.head;
    // Position x → −x; orientation M·R·M, the rotation about the mirrored axis −M·a: (qx, −qy, −qz, qw).
    head[d] = -hd[s]; head[d + 1] = hd[s + 1]; head[d + 2] = hd[s + 2];
    head[d + 3] = hd[s + 3]; head[d + 4] = -hd[s + 4]; head[d + 5] = -hd[s + 5]; head[d + 6] = hd[s + 6];
  }
  // Contact bits follow the rows: a mirrored row's left foot is the captured row's right foot.
  let contacts: Uint8Array | null = null;
  if (db.contacts) {
    contacts = new Uint8Array(2 * f);
    contacts.set(db.contacts.subarray(0, f));
    for (let r = 0; r < f; r++) contacts[f + r] = mirrorContactBits(db.contacts[r]);
  }
  const twice = <T extends Int32Array | Float32Array>(a: T, add = 0): T => {
    const out = new (a.constructor as new (len: number) => T)(2 * n);
    out.set(a.subarray(0, n));
    for (let w = 0; w < n; w++) out[n + w] = a[w] + add;
    return out;
  };
  return {
    ...db,
    windows: 2 * n,
    left: mirroredHand(db.left, db.right),
    right: mirroredHand(db.right, db.left),
    windowSubject: twice(db.windowSubject),
    windowClip: twice(db.windowClip),
    windowFrame: twice(db.windowFrame),
    windowAug: twice(db.windowAug),
    windowRow: twice(db.windowRow, f),
    poses,
    head,
    contacts,
  };
}

/** A contact mask with the feet swapped (bits 0, 1 ↔ 2, 3). */
export function mirrorContactBits(v: number): number {
  return ((v & 3) << 2) | ((v >> 2) & 3);
}
