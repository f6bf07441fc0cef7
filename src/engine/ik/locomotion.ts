// Procedural stepping, after VRIK's locomotion: the feet stay planted on the floor until the body has
// moved or turned away from them, then step, one foot at a time, back under the body.
//
// Each foot has a target: the body centre (the head's floor projection) plus half the foot spacing to its
// side, turned with the body yaw (plus a little toe-out). A foot steps when its target is more than
// `stepThreshold` away or turned more than `angleThreshold` from it, and only while the other foot is
// planted; if both are out, the one further out (relative to its thresholds) goes first. A step lasts
// `stepDuration` seconds of real time, follows the moving target, lands a little ahead when the body is
// moving (velocity prediction, so walking does not lag a full threshold behind), and lifts the foot on an
// arc. A target further than `teleportDistance` (the user teleported, or tracking jumped) moves both feet
// there at once instead of walking.
//
// Works in the horizontal plane only (x, z, yaw); the solver adds the ankle height and the lift.
import { TWO_PI, type FloatArray } from './math.ts';

export interface LocomotionOptions {
  /** Distance between the feet, centre to centre, metres. */
  footDistance: number;
  /** A foot steps when its target is further than this, metres. */
  stepThreshold: number;
  /** …or turned further than this from the foot, radians. */
  angleThreshold: number;
  /** Seconds per step. */
  stepDuration: number;
  /** Highest foot lift during a step, metres. */
  stepHeight: number;
  /** Feet turn outwards by this from the body yaw, radians. */
  toeOut: number;
  /** Targets further than this are snapped to instead of stepped to, metres. */
  teleportDistance: number;
  /** Landing spots lead the target by velocity × this, seconds… */
  predictTime: number;
  /** …by at most this, metres. */
  maxPredict: number;
}

export const DEFAULT_LOCOMOTION: LocomotionOptions = {
  footDistance: 0.3,
  stepThreshold: 0.4,
  angleThreshold: (60 * Math.PI) / 180,
  stepDuration: 0.3,
  stepHeight: 0.08,
  toeOut: (5 * Math.PI) / 180,
  teleportDistance: 1.5,
  predictTime: 0.2,
  maxPredict: 0.25,
};

// Per-foot state, STRIDE floats: planted pose, current (animated) pose, step bookkeeping.
const PX = 0, PZ = 1, PYAW = 2, CX = 3, CZ = 4, CYAW = 5, LIFT = 6, STEPPING = 7, T = 8, SX = 9, SZ = 10, SYAW = 11, SDIST = 12;
const STRIDE = 13;

/** Side index: 0 = left (−X at rest), 1 = right (+X). */
export const LEFT = 0;
export const RIGHT = 1;

/** Layout of the update() input array. */
export const LOCO_DT = 0, LOCO_CX = 1, LOCO_CZ = 2, LOCO_YAW = 3, LOCO_VX = 4, LOCO_VZ = 5;
/** Layout of readFoot()'s output: x, z, yaw, lift above the floor. */
export const FOOT_X = 0, FOOT_Z = 1, FOOT_YAW = 2, FOOT_LIFT = 3;

// Angles are wrapped inline as a − 2π·round(a / 2π) (finite input): a helper returning a double would be
// boxed whenever V8 declines to inline it (see math.ts).

export class Locomotion {
  readonly opts: LocomotionOptions;
  private readonly s = new Float64Array(2 * STRIDE);
  private readonly target = new Float64Array(6); // x, z, yaw per foot
  private readonly io = new Float64Array(6);
  private initialized = false;
  /** Steps started since reset (snaps are not steps). */
  steps = 0;
  /** Teleport snaps since reset. */
  snaps = 0;

  constructor(opts: Partial<LocomotionOptions> = {}) {
    this.opts = { ...DEFAULT_LOCOMOTION, ...opts };
  }

  reset(): void {
    this.initialized = false;
    this.steps = 0;
    this.snaps = 0;
    this.s.fill(0);
  }

  /** Foot `side`'s current pose (animated during a step) into out[o..o+3]: x, z, yaw, lift (see FOOT_*). */
  readFoot(out: FloatArray, o: number, side: number): void {
    const b = side * STRIDE;
    out[o] = this.s[b + CX]; out[o + 1] = this.s[b + CZ]; out[o + 2] = this.s[b + CYAW]; out[o + 3] = this.s[b + LIFT];
  }

  /** Where foot `side` stands, or will stand when its step lands, into out[o..o+2]: x, z, yaw. */
  readPlanted(out: FloatArray, o: number, side: number): void {
    const b = side * STRIDE;
    out[o] = this.s[b + PX]; out[o + 1] = this.s[b + PZ]; out[o + 2] = this.s[b + PYAW];
  }

  /** Midpoint of the feet (the support) into out[o], out[o+1]: x, z. */
  readSupport(out: FloatArray, o: number): void {
    out[o] = 0.5 * (this.s[CX] + this.s[STRIDE + CX]);
    out[o + 1] = 0.5 * (this.s[CZ] + this.s[STRIDE + CZ]);
  }

  isStepping(side: number): boolean { return this.s[side * STRIDE + STEPPING] !== 0; }

  /** Convenience form of update() for tests and tools (the solver uses update()). */
  step(dt: number, cx: number, cz: number, yaw: number, vx = 0, vz = 0): void {
    const io = this.io;
    io[LOCO_DT] = dt; io[LOCO_CX] = cx; io[LOCO_CZ] = cz; io[LOCO_YAW] = yaw; io[LOCO_VX] = vx; io[LOCO_VZ] = vz;
    this.update(io);
  }

  private computeTargets(io: Float64Array): void {
    const half = 0.5 * this.opts.footDistance, toe = this.opts.toeOut;
    const cx = io[LOCO_CX], cz = io[LOCO_CZ], yaw = io[LOCO_YAW], t = this.target;
    // The body's right vector for yaw ψ (yaw 0 faces −Z, right is +X): (cos ψ, −sin ψ) on x, z.
    const rx = Math.cos(yaw), rz = -Math.sin(yaw);
    // Toe-out turns the left foot's toes to the left (+yaw) and the right foot's to the right.
    const yl = yaw + toe, yr = yaw - toe;
    t[0] = cx - half * rx; t[1] = cz - half * rz; t[2] = yl - TWO_PI * Math.round(yl / TWO_PI);
    t[3] = cx + half * rx; t[4] = cz + half * rz; t[5] = yr - TWO_PI * Math.round(yr / TWO_PI);
  }

  /** Both feet planted at their targets for the body in io (see LOCO_*). */
  place(io: Float64Array): void {
    this.computeTargets(io);
    const s = this.s, t = this.target;
    for (let side = 0; side < 2; side++) {
      const b = side * STRIDE;
      s[b + PX] = s[b + CX] = t[3 * side];
      s[b + PZ] = s[b + CZ] = t[3 * side + 1];
      s[b + PYAW] = s[b + CYAW] = t[3 * side + 2];
      s[b + LIFT] = 0; s[b + STEPPING] = 0; s[b + T] = 0;
    }
    this.initialized = true;
  }

  /**
   * Advances by io[LOCO_DT] seconds for a body centred at (io[LOCO_CX], io[LOCO_CZ]) (its floor
   * projection), yaw io[LOCO_YAW], moving at (io[LOCO_VX], io[LOCO_VZ]) m/s (used only to lead the
   * landing spot). All inputs must be finite (the solver sanitises them).
   */
  update(io: Float64Array): void {
    if (!this.initialized) { this.place(io); return; }
    const o = this.opts, s = this.s, t = this.target, dt = io[LOCO_DT];
    this.computeTargets(io);

    // Teleport: a target out of walking range snaps both feet.
    for (let side = 0; side < 2; side++) {
      const b = side * STRIDE, dx = t[3 * side] - s[b + CX], dz = t[3 * side + 1] - s[b + CZ];
      if (Math.sqrt(dx * dx + dz * dz) > o.teleportDistance) {
        this.place(io);
        this.snaps++;
        return;
      }
    }

    // Lead for the landing spot, clamped (a velocity spike must not throw a foot far ahead).
    let lx = io[LOCO_VX] * o.predictTime, lz = io[LOCO_VZ] * o.predictTime;
    const ll = Math.sqrt(lx * lx + lz * lz);
    if (ll > o.maxPredict) { lx *= o.maxPredict / ll; lz *= o.maxPredict / ll; }

    // Advance a step in flight. It tracks the moving target, so it lands where the body is now.
    for (let side = 0; side < 2; side++) {
      const b = side * STRIDE;
      if (!s[b + STEPPING]) continue;
      // (Snap the last bit: n frames of dt/duration can sum to 0.999… and cost a frame.)
      let tt = s[b + T] + dt / o.stepDuration;
      if (tt > 1 - 1e-9) tt = 1;
      s[b + T] = tt;
      const landX = t[3 * side] + lx, landZ = t[3 * side + 1] + lz, landYaw = t[3 * side + 2];
      const e = tt * tt * (3 - 2 * tt);
      s[b + CX] = s[b + SX] + (landX - s[b + SX]) * e;
      s[b + CZ] = s[b + SZ] + (landZ - s[b + SZ]) * e;
      let dy = landYaw - s[b + SYAW];
      dy -= TWO_PI * Math.round(dy / TWO_PI);
      const cyaw = s[b + SYAW] + dy * e;
      s[b + CYAW] = cyaw - TWO_PI * Math.round(cyaw / TWO_PI);
      const h = Math.min(o.stepHeight, 0.02 + 0.15 * s[b + SDIST]);
      s[b + LIFT] = h * Math.sin(Math.PI * tt);
      // Keep the planted pose at the landing spot so the trigger below compares with where it will stand.
      s[b + PX] = landX; s[b + PZ] = landZ; s[b + PYAW] = landYaw;
      if (tt >= 1) {
        s[b + CX] = landX; s[b + CZ] = landZ; s[b + CYAW] = landYaw;
        s[b + LIFT] = 0; s[b + STEPPING] = 0;
      }
    }

    // Start a step: one foot at a time, the one furthest beyond its thresholds.
    if (s[STEPPING] || s[STRIDE + STEPPING]) return;
    let best = -1, bestErr = 0;
    for (let side = 0; side < 2; side++) {
      const b = side * STRIDE, dx = t[3 * side] - s[b + PX], dz = t[3 * side + 1] - s[b + PZ];
      const d = Math.sqrt(dx * dx + dz * dz);
      let da = t[3 * side + 2] - s[b + PYAW];
      da -= TWO_PI * Math.round(da / TWO_PI);
      const a = Math.abs(da);
      if (!(d > o.stepThreshold || a > o.angleThreshold)) continue;
      const err = Math.max(d / o.stepThreshold, a / o.angleThreshold);
      if (err > bestErr) { best = side; bestErr = err; }
    }
    if (best < 0) return;
    const b = best * STRIDE;
    s[b + STEPPING] = 1; s[b + T] = 0;
    s[b + SX] = s[b + CX]; s[b + SZ] = s[b + CZ]; s[b + SYAW] = s[b + CYAW];
    const sx = t[3 * best] + lx - s[b + CX], sz = t[3 * best + 1] + lz - s[b + CZ];
    s[b + SDIST] = Math.min(2, Math.sqrt(sx * sx + sz * sz));
    this.steps++;
  }
}
