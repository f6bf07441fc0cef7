// Hiding the Worker's delay (DESIGN.md "Latency").
//
// The CoolMoves pose arrives from the Worker one frame (or so) after the input it answers, while the
// camera and the controllers are drawn from the current frame's XR poses. Where the user looks
// hardest — their hands — a frame of lag would show. So before drawing, the Worker's pose is
//   1. moved with the head: translated by (current head joint − the pose's head joint), except that feet
//      standing on the floor are not pushed through it, and a foot the Worker's foot lock holds (the
//      footStateBits sent with the pose) is not moved horizontally — the leg is re-solved from the moved hip
//      onto it — so a planted foot does not slide by the head's motion since the answered input; the hold
//      fades in and out over HOLD_SECONDS, so neither a lock nor a release jumps by a head step;
//   2. given back its accentuation: each wrist goes to the *current* wrist target plus the offset
//      the Worker put between its wrist and the input wrist of the frame it answered (clamped, so a
//      wild pose can't carry the hand away from the controller);
//   3. re-solved shoulder → elbow → wrist with the engine's two-bone IK, keeping the pose's own
//      upper- and lower-arm lengths and its elbow direction as the bend hint, so the arm's style survives.
// A hand that is not tracked this frame is left as the Worker made it (the engine already put it
// somewhere sensible); the controller's stale pose is never chased.
//
// Which input frame did the Worker answer? The client's `latest.inputTime` is that frame's time, so the
// remembered input with that time is the one. Without it (an older client) it is found by content: the engine puts the pose's head joint
// at the input's head joint and (with the default handPull of 1) its wrists on the input's wrists, so
// the recent input nearest the pose in head and wrists is the one. When the engine leaves an
// accentuation offset at the wrists this errs towards the input whose wrists are nearest, i.e. it
// can only under-estimate the offset — the hand then sits closer to the controller, never further.
import { IN_HEAD_POS, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME, INPUT_FLOATS } from './types.ts';
import { J, POSE_FLOATS } from './skeleton.ts';
import { solveTwoBone } from './ik/index.ts';
import { FOOT_LOCKED_L, FOOT_LOCKED_R } from './foot-lock.ts';

const LEGS = [
  [J.leftUpperLeg, J.leftLowerLeg, J.leftFoot, J.leftToes, FOOT_LOCKED_L],
  [J.rightUpperLeg, J.rightLowerLeg, J.rightFoot, J.rightToes, FOOT_LOCKED_R],
] as const;
/** Seconds over which a locked foot's hold (not following the head) fades in, and out after its release. */
export const HOLD_SECONDS = 0.1;

/** A pose whose lowest foot point is at most this far below y = 0 (m) stands on the floor. */
export const STANDING_TOLERANCE = 1e-3;

/** Largest accentuation offset carried from the Worker's wrist to the current controller (m). */
export const MAX_HAND_OFFSET = 0.04;
const RING = 12;

const FEET = [J.leftFoot, J.leftToes, J.rightFoot, J.rightToes] as const;

const ARMS = [
  { a: J.leftUpperArm, b: J.leftLowerArm, c: J.leftHand, pos: IN_LEFT_POS, tracked: IN_LEFT_TRACKED },
  { a: J.rightUpperArm, b: J.rightLowerArm, c: J.rightHand, pos: IN_RIGHT_POS, tracked: IN_RIGHT_TRACKED },
] as const;

export class ArmResolver {
  private readonly ring = new Float64Array(RING * INPUT_FLOATS);
  private count = 0;
  /** Head + wrist distance (m) between the pose and the input matched to it, last apply(). */
  matchError = 0;
  /** Frames between the matched input and the newest one, last apply(). */
  framesBehind = 0;

  /** Remember an input frame that was just posted to the Worker. */
  remember(input: Float64Array): void {
    this.ring.set(input.subarray(0, INPUT_FLOATS), (this.count % RING) * INPUT_FLOATS);
    this.count++;
  }

  /** Per foot: how far it is held rather than moved with the head (0…1), and the time of the last apply(). */
  private readonly hold = new Float64Array(2);
  private lastNow = NaN;

  reset(): void { this.count = 0; this.hold.fill(0); this.lastNow = NaN; }

  /**
   * out = the Worker's pose brought to the current frame (see the file comment). `current` is the
   * input frame of this frame. out may not alias pose. `feet`: the foot lock's state that came with the pose
   * (footStateBits; 0 when unknown).
   */
  apply(pose: Float32Array, current: Float64Array, out: Float32Array, answeredTime = NaN, feet = 0): void {
    out.set(pose.subarray(0, POSE_FLOATS));
    const h = 3 * J.head;
    const px = pose[h], py = pose[h + 1], pz = pose[h + 2];

    // The input this pose answered.
    let best = -1, bestD = Infinity;
    const n = Math.min(this.count, RING);
    for (let k = 0; k < n; k++) {
      const slot = ((this.count - 1 - k) % RING) * INPUT_FLOATS;
      if (this.ring[slot + IN_TIME] === answeredTime) { best = k; bestD = 0; break; }
      let d = sq(this.ring, slot + IN_HEAD_POS, pose, h);
      for (const arm of ARMS) if (this.ring[slot + arm.tracked] !== 0) d += sq(this.ring, slot + arm.pos, pose, 3 * arm.c);
      if (d < bestD - 1e-12) { bestD = d; best = k; }
    }
    this.matchError = best >= 0 ? Math.sqrt(bestD) : 0;
    this.framesBehind = best;
    const slot = best >= 0 && this.matchError < 0.3 ? ((this.count - 1 - best) % RING) * INPUT_FLOATS : -1;

    // 1. Follow the head — but never down through the floor: a pose standing on it (the engine's floor
    // contact) keeps its feet there when the head moved down since (descending a ladder, sitting down, or
    // just the headset's tracking noise); the head then sits at most that frame's descent above the camera.
    const sx = current[IN_HEAD_POS] - px, sz = current[IN_HEAD_POS + 2] - pz;
    let sy = current[IN_HEAD_POS + 1] - py;
    let low = Infinity;
    for (const j of FEET) low = Math.min(low, pose[3 * j + 1]);
    // "On the floor" within STANDING_TOLERANCE: the engine's floor contact leaves its lowest foot at 0 in double
    // precision, which the Float32 pose rounds to a hair below (−1e-9). A strict `low >= 0` missed those poses,
    // and the head's descent then pushed their feet into the floor (1,162 of 15,659 shown frames on the tuning side).
    const floor = Math.min(low, 0); // where a standing pose's feet may go: no lower than they already are
    if (low >= -STANDING_TOLERANCE && low + sy < floor) sy = floor - low;
    if (Number.isFinite(sx + sy + sz)) {
      for (let i = 0; i < POSE_FLOATS; i += 3) { out[i] += sx; out[i + 1] += sy; out[i + 2] += sz; }
    }
    this.holdFeet(pose, out, feet, current[IN_TIME], sx, sz);

    // 2 + 3. Each tracked arm to the current controller, with the Worker's accentuation offset.
    for (const arm of ARMS) {
      if (current[arm.tracked] === 0) continue;
      const { a, b, c, pos } = arm;
      let ox = 0, oy = 0, oz = 0;
      if (slot >= 0 && this.ring[slot + arm.tracked] !== 0) {
        ox = pose[3 * c] - this.ring[slot + pos];
        oy = pose[3 * c + 1] - this.ring[slot + pos + 1];
        oz = pose[3 * c + 2] - this.ring[slot + pos + 2];
        const len = Math.sqrt(ox * ox + oy * oy + oz * oz);
        if (len > MAX_HAND_OFFSET) { const k = MAX_HAND_OFFSET / len; ox *= k; oy *= k; oz *= k; }
      }
      const gx = current[pos] + ox, gy = current[pos + 1] + oy, gz = current[pos + 2] + oz;
      if (!Number.isFinite(gx + gy + gz)) continue;
      const upper = dist(pose, a, b), lower = dist(pose, b, c);
      if (!(upper > 1e-4 && lower > 1e-4)) continue;
      // Bend goal: the pose's own elbow (solveTwoBone takes a point; only its offset perpendicular to
      // shoulder → target matters), so the arm keeps its style.
      solveTwoBone(out, a, b, c, gx, gy, gz, out[3 * b], out[3 * b + 1], out[3 * b + 2], upper, lower);
    }
  }

  /** Locked feet held back from the head's horizontal motion (sx, sz) by their hold weight, the legs re-solved. */
  private holdFeet(pose: Float32Array, out: Float32Array, feet: number, now: number, sx: number, sz: number): void {
    let dt = now - this.lastNow;
    this.lastNow = now;
    if (!(dt > 0 && dt < 1)) dt = 1 / 90;
    const step = dt / HOLD_SECONDS;
    for (let k = 0; k < 2; k++) {
      const [hip, knee, ankle, toes, bit] = LEGS[k];
      const h = (feet & bit) !== 0 ? Math.min(1, this.hold[k] + step) : Math.max(0, this.hold[k] - step);
      this.hold[k] = h;
      if (!(h > 0) || !Number.isFinite(sx + sz)) continue;
      const upper = dist(pose, hip, knee), lower = dist(pose, knee, ankle);
      if (!(upper > 1e-4 && lower > 1e-4)) continue;
      const a = 3 * ankle, t = 3 * toes;
      const tx = out[t] - out[a], ty = out[t + 1] - out[a + 1], tz = out[t + 2] - out[a + 2];
      solveTwoBone(out, hip, knee, ankle, out[a] - h * sx, out[a + 1], out[a + 2] - h * sz, out[3 * knee], out[3 * knee + 1], out[3 * knee + 2], upper, lower);
      out[t] = out[a] + tx; out[t + 1] = out[a + 1] + ty; out[t + 2] = out[a + 2] + tz;
    }
  }
}

function dist(p: Float32Array, i: number, j: number): number {
  const dx = p[3 * i] - p[3 * j], dy = p[3 * i + 1] - p[3 * j + 1], dz = p[3 * i + 2] - p[3 * j + 2];
  return Math.sqrt(dx * dx + dy * dy + dz * dz);
}

function sq(a: Float64Array, i: number, p: Float32Array, j: number): number {
  const dx = a[i] - p[j], dy = a[i + 1] - p[j + 1], dz = a[i + 2] - p[j + 2];
  return dx * dx + dy * dy + dz * dz;
}
