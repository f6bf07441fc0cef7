// The device model: a held-out clip replayed as a headset and two controllers would report it, converted
// by the app's own code (src/engine/xr-input.ts), answered one frame late as the Worker does and brought to
// the current frame by the app's arm re-solve (src/engine/arm-resolve.ts) as src/app/sources/live.ts does,
// after a calibration by the app's own procedure (src/app/modes/play.ts, Calibrate). Nothing of the ground truth reaches the solvers but what a device would measure.
//
//   viewer (eye) pose  = mocap head joint − R_head · EYES_TO_HEAD_JOINT, orientation = the mocap head's
//   grip pose          = mocap wrist − R_grip · GRIP_TO_WRIST, R_grip from the mocap wrist rotation
//                        (ingest/device.py: the database stores no wrist orientation)
//   sampled at --rate (72, 90 or 120 Hz) from the 90 Hz clip (positions linear, orientations nlerp), with
//   seeded Gaussian position noise per sample and axis (σ 1 mm on the viewer, 2 mm on each grip), then
//   writeHead / writeHand(Grip) → the engine's input frame, rounded to float32 and filtered (InputFilter)
//   as src/app/sources/live.ts does before either solver sees it.
//   calibration: height = calibratedHeight(eye height) at a standing frame (the trial's T-pose frame when
//   it has one, else its most upright level-headed frame); arm span = TPoseSpanDetector over the T-pose
//   held for 2 s (the same frame with fresh noise each sample), or none when the trial has no T-pose.
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { J, JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IN_HEAD_POS, IN_HEAD_QUAT, IN_TIME, INPUT_FLOATS, createInputFrame, type BodyCalibration, type PoseSolver } from '../src/engine/types.ts';
import { calibratedHeight, eyesFromHeadJoint, gripFromWrist, HandSource, writeHand, writeHead, type PoseLike } from '../src/engine/xr-input.ts';
import { ArmResolver } from '../src/engine/arm-resolve.ts';
import { TPoseSpanDetector } from '../src/engine/ik/calibration.ts';
import { roundInputToStreamPrecision } from '../src/stream/frame.ts';
import { DEFAULT_INPUT_FILTER, InputFilter, type InputFilterParams } from '../src/engine/input-filter.ts';
import type { Segment } from './folds.ts';
import type { Recording } from './replay.ts';

export interface DeviceOptions {
  /** Display rate, Hz. */
  rate: number;
  /** σ of the viewer's position noise per axis (m). */
  headNoise: number;
  /** σ of each grip's position noise per axis (m). */
  handNoise: number;
  seed: number;
  /** Frames between an input and the Worker's answer to it. */
  delayFrames: number;
  /** The app's input filter (src/engine/input-filter.ts), applied to every frame as the app does; null: none. */
  filter: InputFilterParams | null;
}

export const DEFAULT_DEVICE: DeviceOptions = { rate: 90, headNoise: 0.001, handNoise: 0.002, seed: 1, delayFrames: 1, filter: DEFAULT_INPUT_FILTER };
export const DEVICE_RATES = [72, 90, 120] as const;

/** What ingest/device.py writes for one database. */
export interface DeviceExtras {
  version: number;
  database: string;
  sampleRate: number;
  trials: Record<string, { subject: string; tpose: null | { positions: number[]; headQuat: number[]; leftGrip: number[]; rightGrip: number[] } }>;
  clips: Record<string, { frames: number; leftGrip: number[]; rightGrip: number[] }>;
}

/** How the held-out user was calibrated, as the eval reports it. */
export interface DeviceCalibration {
  body: BodyCalibration;
  heightFrom: 'tpose' | 'standingFrame' | 'truth';
  /** 'tpose': TPoseSpanDetector measured it; 'none': the trial has no T-pose frame; 'rejected': the detector timed out. */
  armSpanFrom: 'tpose' | 'none' | 'rejected' | 'truth';
}

export interface DeviceRecording extends Recording {
  calibration: DeviceCalibration;
}

// ------------------------------------------------------------------------------------ extras (python)

/**
 * The device extras of a database file, computed by `python -m ingest.device` once per database content
 * and cached under .build/eval-cache/ (keyed by the file's SHA-256), so a clean clone computes them once.
 */
export function loadDeviceExtras(root: string, dbFile: string, sourceDir?: string): DeviceExtras {
  const hash = createHash('sha256').update(readFileSync(dbFile)).digest('hex').slice(0, 16);
  const dir = join(root, '.build', 'eval-cache');
  const file = join(dir, `${hash}.device.json`);
  if (!existsSync(file)) {
    mkdirSync(dir, { recursive: true });
    const args = [join(root, 'scripts', 'python.mjs'), '-m', 'ingest.device', dbFile, '--out', file, ...(sourceDir ? ['--source', sourceDir] : [])];
    const r = spawnSync(process.execPath, args, { cwd: root, stdio: ['ignore', 'inherit', 'inherit'] });
    if (r.status !== 0 || !existsSync(file)) throw new Error(`python -m ingest.device ${dbFile} failed (exit ${r.status})`);
  }
  return JSON.parse(readFileSync(file, 'utf8')) as DeviceExtras;
}

// ---------------------------------------------------------------------------------------------- noise

/** A seeded Gaussian stream (mulberry32 + Box–Muller): the same seed gives the same noise on every run. */
export class GaussianNoise {
  private s: number;
  private spare = NaN;
  constructor(seed: number) { this.s = seed >>> 0; }
  private uniform(): number {
    let t = (this.s = (this.s + 0x6d2b79f5) >>> 0);
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  }
  next(): number {
    if (!Number.isNaN(this.spare)) { const v = this.spare; this.spare = NaN; return v; }
    let u = 0;
    while (u <= 1e-12) u = this.uniform();
    const v = this.uniform(), r = Math.sqrt(-2 * Math.log(u));
    this.spare = r * Math.sin(2 * Math.PI * v);
    return r * Math.cos(2 * Math.PI * v);
  }
}

/** A stable 32-bit seed for one held-out segment (FNV-1a of its name, mixed with the run's seed). */
export function segmentSeed(seed: number, name: string, start: number): number {
  let h = 0x811c9dc5 ^ seed;
  for (const ch of `${name}@${start}`) h = Math.imul(h ^ ch.charCodeAt(0), 0x01000193);
  return h >>> 0;
}

// ---------------------------------------------------------------------------------------------- poses

const viewer: PoseLike = { transform: { position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } }, emulatedPosition: false };
const grip: PoseLike = { transform: { position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } }, emulatedPosition: false };
const tmp = new Float64Array(3);

function setPose(p: PoseLike, x: number, y: number, z: number, q: ArrayLike<number>, qo: number): void {
  const t = p.transform;
  t.position.x = x; t.position.y = y; t.position.z = z;
  t.orientation.x = q[qo]; t.orientation.y = q[qo + 1]; t.orientation.z = q[qo + 2]; t.orientation.w = q[qo + 3];
}

/** Normalised lerp of quaternions a[ao..] → b[bo..] by u (shorter arc) into out[o..]. */
function nlerp(out: Float64Array, o: number, a: ArrayLike<number>, ao: number, b: ArrayLike<number>, bo: number, u: number): void {
  let d = 0;
  for (let i = 0; i < 4; i++) d += a[ao + i] * b[bo + i];
  const s = d < 0 ? -1 : 1;
  let n = 0;
  for (let i = 0; i < 4; i++) { out[o + i] = a[ao + i] * (1 - u) + s * b[bo + i] * u; n += out[o + i] ** 2; }
  n = 1 / Math.sqrt(n);
  for (let i = 0; i < 4; i++) out[o + i] *= n;
}

/**
 * Writes one device frame: the viewer pose from the head joint (hx, hy, hz) and orientation hq[hqo..],
 * the grips from the wrists and grip orientations, each with noise, through the app's writeHead/writeHand.
 */
export function writeDeviceFrame(
  frame: Float64Array, time: number, head: ArrayLike<number>, hq: ArrayLike<number>, hqo: number,
  left: ArrayLike<number>, lq: ArrayLike<number>, lqo: number, right: ArrayLike<number>, rq: ArrayLike<number>, rqo: number,
  noise: GaussianNoise | null, o: DeviceOptions,
): void {
  const n = (s: number) => (noise && s > 0 ? s * noise.next() : 0);
  eyesFromHeadJoint(tmp, 0, head[0], head[1], head[2], hq[hqo], hq[hqo + 1], hq[hqo + 2], hq[hqo + 3]);
  setPose(viewer, tmp[0] + n(o.headNoise), tmp[1] + n(o.headNoise), tmp[2] + n(o.headNoise), hq, hqo);
  writeHead(frame, time, viewer);
  for (const [side, w, q, qo] of [['left', left, lq, lqo], ['right', right, rq, rqo]] as const) {
    gripFromWrist(tmp, 0, w[0], w[1], w[2], q[qo], q[qo + 1], q[qo + 2], q[qo + 3]);
    setPose(grip, tmp[0] + n(o.handNoise), tmp[1] + n(o.handNoise), tmp[2] + n(o.handNoise), q, qo);
    writeHand(frame, side, grip, HandSource.Grip, true);
  }
  // The app rounds every input to float32 before solving (src/app/sources/live.ts), so a recording holds
  // exactly what the engine saw; the eval feeds the engine the same numbers.
  roundInputToStreamPrecision(frame);
}

/**
 * The device recording of a held-out segment: input frames at the device rate (converted by the app's
 * code, with noise), the ground truth at the same instants, and the app's calibration of the user.
 */
export function deviceRecording(db: MotionDatabase, extras: DeviceExtras, seg: Segment, o: DeviceOptions = DEFAULT_DEVICE): DeviceRecording {
  const clip = db.meta.clips[seg.clip];
  const ex = extras.clips[clip.name];
  if (!ex || ex.frames !== clip.frames) throw new Error(`device extras for ${db.meta.name} lack clip ${clip.name} (stale cache? delete .build/eval-cache)`);
  const fs = db.meta.sampleRate;
  const end = Math.min(seg.end, clip.frames), F = Math.max(0, end - seg.start);
  const frames = F > 0 ? Math.floor(((F - 1) * o.rate) / fs + 1e-9) + 1 : 0;
  const input = new Float64Array(frames * INPUT_FLOATS);
  const truth = new Float32Array(frames * POSE_FLOATS);
  const noise = new GaussianNoise(segmentSeed(o.seed, clip.name, seg.start));
  const hq = new Float64Array(4), lq = new Float64Array(4), rq = new Float64Array(4);
  const head = new Float64Array(3), left = new Float64Array(3), right = new Float64Array(3);
  const filter = o.filter ? new InputFilter(o.filter) : null;
  for (let k = 0; k < frames; k++) {
    const u = (k * fs) / o.rate;
    const i0 = Math.min(Math.floor(u + 1e-9), Math.max(0, F - 2)), a = F > 1 ? u - i0 : 0;
    const r0 = clip.poseOffset + seg.start + i0, r1 = F > 1 ? r0 + 1 : r0;
    const f0 = seg.start + i0, f1 = F > 1 ? f0 + 1 : f0;
    for (let c = 0; c < 3; c++) {
      const h0 = db.head[7 * r0 + c], h1 = db.head[7 * r1 + c];
      head[c] = h0 + a * (h1 - h0);
      const l0 = h0 + db.poses[r0 * POSE_FLOATS + 3 * J.leftHand + c], l1 = h1 + db.poses[r1 * POSE_FLOATS + 3 * J.leftHand + c];
      const q0 = h0 + db.poses[r0 * POSE_FLOATS + 3 * J.rightHand + c], q1 = h1 + db.poses[r1 * POSE_FLOATS + 3 * J.rightHand + c];
      left[c] = l0 + a * (l1 - l0); right[c] = q0 + a * (q1 - q0);
    }
    nlerp(hq, 0, db.head, 7 * r0 + 3, db.head, 7 * r1 + 3, a);
    nlerp(lq, 0, ex.leftGrip, 4 * f0, ex.leftGrip, 4 * f1, a);
    nlerp(rq, 0, ex.rightGrip, 4 * f0, ex.rightGrip, 4 * f1, a);
    const frame = input.subarray(k * INPUT_FLOATS, (k + 1) * INPUT_FLOATS);
    writeDeviceFrame(frame, k / o.rate, head, hq, 0, left, lq, 0, right, rq, 0, noise, o);
    filter?.apply(frame);
    for (let j = 0; j < JOINT_COUNT; j++) {
      for (let c = 0; c < 3; c++) {
        const g0 = db.head[7 * r0 + c] + db.poses[r0 * POSE_FLOATS + 3 * j + c];
        const g1 = db.head[7 * r1 + c] + db.poses[r1 * POSE_FLOATS + 3 * j + c];
        truth[k * POSE_FLOATS + 3 * j + c] = g0 + a * (g1 - g0);
      }
    }
  }
  const calibration = calibrateDevice(extras.trials[clip.trial]?.tpose ?? null, input, frames, noise, o);
  return { frames, input, truth, rate: o.rate, calibration };
}

/** Seconds the simulated user holds the T-pose after pressing Calibrate. */
export const TPOSE_HOLD_SECONDS = 2;

/**
 * The app's calibration of a held-out user (src/app/modes/play.ts, "calibrate"): the height from the eye height at
 * the press, standing straight; then the T-pose detector over the held T-pose. Without a T-pose frame the
 * press happens at the recording's most upright frame whose head is level (the user stands straight to
 * press), and no arm span is measured.
 */
export function calibrateDevice(
  tpose: DeviceExtras['trials'][string]['tpose'], input: Float64Array, frames: number, noise: GaussianNoise, o: DeviceOptions,
): DeviceCalibration {
  if (!tpose) {
    let best = -Infinity;
    for (let k = 0; k < frames; k++) {
      const f = k * INPUT_FLOATS;
      const qx = input[f + IN_HEAD_QUAT], qy = input[f + IN_HEAD_QUAT + 1], qz = input[f + IN_HEAD_QUAT + 2], qw = input[f + IN_HEAD_QUAT + 3];
      const fy = -2 * (qy * qz - qw * qx); // vertical part of the view direction
      if (Math.abs(fy) > Math.sin((20 * Math.PI) / 180)) continue;
      eyesFromHeadJoint(tmp, 0, input[f + IN_HEAD_POS], input[f + IN_HEAD_POS + 1], input[f + IN_HEAD_POS + 2], qx, qy, qz, qw);
      if (tmp[1] > best) best = tmp[1];
    }
    return { body: { height: Number.isFinite(best) ? calibratedHeight(best) : 1.7, armSpan: 0 }, heightFrom: 'standingFrame', armSpanFrom: 'none' };
  }
  const P = tpose.positions;
  const head = [P[3 * J.head], P[3 * J.head + 1], P[3 * J.head + 2]];
  const left = [P[3 * J.leftHand], P[3 * J.leftHand + 1], P[3 * J.leftHand + 2]];
  const right = [P[3 * J.rightHand], P[3 * J.rightHand + 1], P[3 * J.rightHand + 2]];
  const frame = createInputFrame();
  writeDeviceFrame(frame, 0, head, tpose.headQuat, 0, left, tpose.leftGrip, 0, right, tpose.rightGrip, 0, noise, o);
  // The press: the eye height of this (noisy) viewer pose.
  const q = tpose.headQuat;
  eyesFromHeadJoint(tmp, 0, frame[IN_HEAD_POS], frame[IN_HEAD_POS + 1], frame[IN_HEAD_POS + 2], q[0], q[1], q[2], q[3]);
  const height = calibratedHeight(tmp[1]);
  const det = new TPoseSpanDetector();
  det.start(0, height);
  const n = Math.round(TPOSE_HOLD_SECONDS * o.rate);
  const filter = o.filter ? new InputFilter(o.filter) : null;
  for (let k = 1; k <= n && det.state === 'waiting'; k++) {
    writeDeviceFrame(frame, k / o.rate, head, tpose.headQuat, 0, left, tpose.leftGrip, 0, right, tpose.rightGrip, 0, noise, o);
    filter?.apply(frame);
    det.push(frame);
  }
  const ok = det.state === 'done';
  return { body: { height, armSpan: ok ? det.armSpan : 0 }, heightFrom: 'tpose', armSpanFrom: ok ? 'tpose' : 'rejected' };
}

// ------------------------------------------------------------------------------- delay and re-solve

/**
 * The app's display path around a solver that runs in the Worker: every input is posted and remembered
 * (ArmResolver.remember), the Worker's answer arrives `delayFrames` later, and the frame shows it brought
 * to the current input by ArmResolver.apply with the answered input's time — src/app/sources/live.ts next().
 * Until the first answer arrives the newest available one is used (the app shows the IK avatar then).
 */
export class DelayedSolver implements PoseSolver {
  private readonly arms = new ArmResolver();
  private readonly poses: Float32Array;
  private readonly times: Float64Array;
  private count = 0;
  /** Per slot: the foot lock's state that came with its pose (footState of the inner solver). */
  private readonly feet: Uint8Array;
  private shownSlot = 0;
  /** The Worker's pose before its wrist pull, for the input of this frame (rawHandCm). */
  readonly rawPose = new Float32Array(POSE_FLOATS);

  constructor(private readonly inner: PoseSolver & { readonly rawPose?: Float32Array; readonly footState?: number }, private readonly delayFrames = 1) {
    this.poses = new Float32Array((delayFrames + 1) * POSE_FLOATS);
    this.times = new Float64Array(delayFrames + 1);
    this.feet = new Uint8Array(delayFrames + 1);
  }

  /** The foot-lock state of the pose shown (engine/foot-lock.ts footStateBits), when the inner solver has one. */
  get footState(): number | undefined { return this.inner.footState === undefined ? undefined : this.feet[this.shownSlot]; }

  reset(): void { this.inner.reset(); this.arms.reset(); this.count = 0; }
  setBody(b: BodyCalibration): void { this.inner.setBody(b); }

  solve(input: Float64Array, out: Float32Array): void {
    const n = this.delayFrames + 1, slot = this.count % n;
    const pose = this.poses.subarray(slot * POSE_FLOATS, (slot + 1) * POSE_FLOATS);
    this.inner.solve(input, pose);
    this.rawPose.set(this.inner.rawPose ?? pose);
    this.times[slot] = input[IN_TIME];
    this.feet[slot] = this.inner.footState ?? 0;
    this.arms.remember(input);
    this.count++;
    // The answer shown now: the one to the input delayFrames ago (or the oldest there is).
    const back = Math.min(this.delayFrames, this.count - 1);
    const s = (this.count - 1 - back) % n;
    this.shownSlot = s;
    this.arms.apply(this.poses.subarray(s * POSE_FLOATS, (s + 1) * POSE_FLOATS), input, out, this.times[s], this.feet[s]);
  }
}
