// The desktop demo: a database clip replayed as if a user were wearing the headset, so the avatars
// move the moment the page opens. The clip's head joint (HEAD) is the input head and its wrists
// (POSE's leftHand/rightHand rows, head-relative) plus the head are the input hands, sampled at the
// render frame's time from the clip's 90 Hz frames (linear interpolation), looping.
//
// The replayed clip is held out: the app asks the engine to leave it out of the search
// (EngineClient.exclude), so what you see is CoolMoves reconstructing a motion it has not seen.
//
// Clips that travel (running across the capture volume) are re-centred: a one-second moving average
// of the head's horizontal path is subtracted from head and hands alike. That leaves every
// head-relative feature exactly as captured and keeps the avatars in the room, running in place.
import type { MotionDatabase } from '../engine/dbtypes.ts';
import { J, POSE_FLOATS } from '../engine/skeleton.ts';
import {
  IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_QUAT,
  IN_RIGHT_TRACKED, IN_TIME,
} from '../engine/types.ts';

const RATE = 90;
const CENTRE_WINDOW = 90;

export interface ReplayClip { index: number; name: string; frames: number }

/**
 * What to replay: the longest clip that holds at most half of the database's frames, held out of the
 * search (boxing: 02_05 against 144_21; climbing: 143_37 against 14_34). A database of a single clip
 * (each Bandai-Namco style) replays the second half of its clip, and only that half (with the windows
 * overlapping it) is left out of the search: the paper's protocol for an activity with a single trial,
 * split in time.
 */
export function chooseReplayClip(db: MotionDatabase): { clip: number; heldOut: boolean; from: number; to: number } {
  const clips = db.meta.clips;
  let best = -1;
  clips.forEach((c, i) => { if (c.frames * 2 <= db.frames && (best < 0 || c.frames > clips[best].frames)) best = i; });
  if (best >= 0 && clips.length >= 2) return { clip: best, heldOut: true, from: 0, to: clips[best].frames };
  let longest = 0;
  clips.forEach((c, i) => { if (c.frames > clips[longest].frames) longest = i; });
  const frames = clips[longest].frames;
  return { clip: longest, heldOut: true, from: Math.floor(frames / 2), to: frames };
}

export class ClipReplay {
  readonly clip: ReplayClip;
  private readonly head: Float32Array; // frames × 7
  private readonly hands: Float32Array; // frames × 6, head-relative
  private readonly centre: Float32Array; // frames × 2 (x, z) to subtract
  private readonly frames: number;
  /** The re-centring offset the last write() subtracted from the clip's x and z (props placed in the
   * clip's world, such as its ladder, move by the same). */
  readonly centreNow = { x: 0, z: 0 };

  /** Replays frames [range.from, range.to) of the clip (all of it by default). */
  constructor(db: MotionDatabase, clipIndex: number, placeAt: { x: number; z: number } = { x: 0, z: 0 },
    range: { from: number; to: number } = { from: 0, to: Number.MAX_SAFE_INTEGER }) {
    const c = db.meta.clips[clipIndex];
    if (!c) throw new Error(`no clip ${clipIndex} in ${db.meta.name}`);
    const first = Math.max(0, Math.min(range.from, c.frames - 1));
    const F = this.frames = Math.max(1, Math.min(range.to, c.frames) - first);
    this.clip = { index: clipIndex, name: c.name, frames: F };
    const start = c.poseOffset + first;
    this.head = db.head.slice(start * 7, (start + F) * 7);
    this.hands = new Float32Array(F * 6);
    for (let f = 0; f < F; f++) {
      const p = (start + f) * POSE_FLOATS;
      for (let a = 0; a < 3; a++) {
        this.hands[6 * f + a] = db.poses[p + 3 * J.leftHand + a];
        this.hands[6 * f + 3 + a] = db.poses[p + 3 * J.rightHand + a];
      }
    }
    // Moving-average path of the head over ±CENTRE_WINDOW/2 frames (prefix sums).
    const sx = new Float64Array(F + 1), sz = new Float64Array(F + 1);
    for (let f = 0; f < F; f++) { sx[f + 1] = sx[f] + this.head[7 * f]; sz[f + 1] = sz[f] + this.head[7 * f + 2]; }
    this.centre = new Float32Array(F * 2);
    const half = CENTRE_WINDOW >> 1;
    for (let f = 0; f < F; f++) {
      const a = Math.max(0, f - half), b = Math.min(F, f + half + 1);
      this.centre[2 * f] = (sx[b] - sx[a]) / (b - a) - placeAt.x;
      this.centre[2 * f + 1] = (sz[b] - sz[a]) / (b - a) - placeAt.z;
    }
  }

  get durationSeconds(): number { return this.frames / RATE; }

  /** Writes the input frame for time t (seconds since the replay started). */
  write(input: Float64Array, t: number): void {
    const F = this.frames;
    const x = ((t * RATE) % F + F) % F;
    const f0 = Math.floor(x), f1 = f0 + 1 < F ? f0 + 1 : f0, a = x - f0;
    const h = this.head, hd = this.hands, c = this.centre;
    const lerp = (arr: Float32Array, stride: number, k: number): number => arr[stride * f0 + k] * (1 - a) + arr[stride * f1 + k] * a;
    const cx = lerp(c, 2, 0), cz = lerp(c, 2, 1);
    this.centreNow.x = cx; this.centreNow.z = cz;
    const hx = lerp(h, 7, 0) - cx, hy = lerp(h, 7, 1), hz = lerp(h, 7, 2) - cz;
    input[IN_TIME] = t;
    input[IN_HEAD_POS] = hx; input[IN_HEAD_POS + 1] = hy; input[IN_HEAD_POS + 2] = hz;
    // Orientation: normalised lerp (neighbouring 90 Hz frames are close), sign-aligned.
    let qx = h[7 * f0 + 3], qy = h[7 * f0 + 4], qz = h[7 * f0 + 5], qw = h[7 * f0 + 6];
    let rx = h[7 * f1 + 3], ry = h[7 * f1 + 4], rz = h[7 * f1 + 5], rw = h[7 * f1 + 6];
    if (qx * rx + qy * ry + qz * rz + qw * rw < 0) { rx = -rx; ry = -ry; rz = -rz; rw = -rw; }
    qx += (rx - qx) * a; qy += (ry - qy) * a; qz += (rz - qz) * a; qw += (rw - qw) * a;
    const n = Math.hypot(qx, qy, qz, qw) || 1;
    input[IN_HEAD_QUAT] = qx / n; input[IN_HEAD_QUAT + 1] = qy / n; input[IN_HEAD_QUAT + 2] = qz / n; input[IN_HEAD_QUAT + 3] = qw / n;
    for (let k = 0; k < 3; k++) {
      input[IN_LEFT_POS + k] = (k === 0 ? hx : k === 1 ? hy : hz) + lerp(hd, 6, k);
      input[IN_RIGHT_POS + k] = (k === 0 ? hx : k === 1 ? hy : hz) + lerp(hd, 6, 3 + k);
    }
    // The database has no hand orientations; the solvers take positions only from the hands.
    input[IN_LEFT_QUAT] = 0; input[IN_LEFT_QUAT + 1] = 0; input[IN_LEFT_QUAT + 2] = 0; input[IN_LEFT_QUAT + 3] = 1;
    input[IN_RIGHT_QUAT] = 0; input[IN_RIGHT_QUAT + 1] = 0; input[IN_RIGHT_QUAT + 2] = 0; input[IN_RIGHT_QUAT + 3] = 1;
    input[IN_LEFT_TRACKED] = 1; input[IN_RIGHT_TRACKED] = 1;
  }
}

/**
 * Input when no clip is available (the database did not load): a person standing in a boxing
 * guard, breathing and swaying a little. Keeps the IK avatar alive on the desktop.
 */
export function writeIdleInput(input: Float64Array, t: number, height = 1.7): void {
  const headY = height * 0.88;
  const sway = Math.sin(t * 1.3) * 0.02, bob = Math.sin(t * 2.6) * 0.01;
  input[IN_TIME] = t;
  input[IN_HEAD_POS] = sway; input[IN_HEAD_POS + 1] = headY + bob; input[IN_HEAD_POS + 2] = 0;
  input[IN_HEAD_QUAT] = 0; input[IN_HEAD_QUAT + 1] = 0; input[IN_HEAD_QUAT + 2] = 0; input[IN_HEAD_QUAT + 3] = 1;
  const jab = Math.max(0, Math.sin(t * 2.2)) ** 8 * 0.3;
  input[IN_LEFT_POS] = -0.17 + sway; input[IN_LEFT_POS + 1] = headY - 0.2 + bob; input[IN_LEFT_POS + 2] = -0.25 - jab;
  input[IN_RIGHT_POS] = 0.17 + sway; input[IN_RIGHT_POS + 1] = headY - 0.22 + bob; input[IN_RIGHT_POS + 2] = -0.2;
  input[IN_LEFT_QUAT + 3] = 1; input[IN_RIGHT_QUAT + 3] = 1;
  input[IN_LEFT_TRACKED] = 1; input[IN_RIGHT_TRACKED] = 1;
}
