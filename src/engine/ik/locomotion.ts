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
import { clamp, smoothstep, wrapAngle } from './math.ts';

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

export class Locomotion {
  readonly opts: LocomotionOptions;
  private readonly s = new Float64Array(2 * STRIDE);
  private readonly target = new Float64Array(6); // x, z, yaw per foot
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

  /** Foot `side`'s current position and yaw (animated during a step) and its lift above the floor. */
  footX(side: number): number { return this.s[side * STRIDE + CX]; }
  footZ(side: number): number { return this.s[side * STRIDE + CZ]; }
  footYaw(side: number): number { return this.s[side * STRIDE + CYAW]; }
  footLift(side: number): number { return this.s[side * STRIDE + LIFT]; }
  isStepping(side: number): boolean { return this.s[side * STRIDE + STEPPING] !== 0; }
  /** Planted position (where the foot stands, or will stand when its step lands). */
  plantedX(side: number): number { return this.s[side * STRIDE + PX]; }
  plantedZ(side: number): number { return this.s[side * STRIDE + PZ]; }
  plantedYaw(side: number): number { return this.s[side * STRIDE + PYAW]; }
  /** Midpoint of the feet (the support), x and z. */
  supportX(): number { return 0.5 * (this.s[CX] + this.s[STRIDE + CX]); }
  supportZ(): number { return 0.5 * (this.s[CZ] + this.s[STRIDE + CZ]); }

  private computeTargets(cx: number, cz: number, yaw: number): void {
    const half = 0.5 * this.opts.footDistance;
    // The body's right vector for yaw ψ (yaw 0 faces −Z, right is +X): (cos ψ, −sin ψ) on x, z.
    const rx = Math.cos(yaw), rz = -Math.sin(yaw);
    for (let side = 0; side < 2; side++) {
      const sg = side === LEFT ? -1 : 1;
      this.target[3 * side] = cx + sg * half * rx;
      this.target[3 * side + 1] = cz + sg * half * rz;
      // Toe-out turns the left foot's toes to the left (+yaw) and the right foot's to the right.
      this.target[3 * side + 2] = wrapAngle(yaw - sg * this.opts.toeOut);
    }
  }

  /** Both feet planted at their targets for a body at (cx, cz) with yaw `yaw`. */
  place(cx: number, cz: number, yaw: number): void {
    this.computeTargets(cx, cz, yaw);
    for (let side = 0; side < 2; side++) {
      const b = side * STRIDE, t = this.target;
      this.s[b + PX] = this.s[b + CX] = t[3 * side];
      this.s[b + PZ] = this.s[b + CZ] = t[3 * side + 1];
      this.s[b + PYAW] = this.s[b + CYAW] = t[3 * side + 2];
      this.s[b + LIFT] = 0; this.s[b + STEPPING] = 0; this.s[b + T] = 0;
    }
    this.initialized = true;
  }

  /**
   * Advances by dt seconds for a body centred at (cx, cz) (floor projection) with yaw `yaw`, moving at
   * (vx, vz) m/s (used only to lead the landing spot).
   */
  update(dt: number, cx: number, cz: number, yaw: number, vx: number, vz: number): void {
    if (!this.initialized) { this.place(cx, cz, yaw); return; }
    const o = this.opts, s = this.s, t = this.target;
    this.computeTargets(cx, cz, yaw);

    // Teleport: a target out of walking range snaps both feet.
    for (let side = 0; side < 2; side++) {
      const b = side * STRIDE;
      if (Math.hypot(t[3 * side] - s[b + CX], t[3 * side + 1] - s[b + CZ]) > o.teleportDistance) {
        this.place(cx, cz, yaw);
        this.snaps++;
        return;
      }
    }

    // Lead for the landing spot, clamped (a velocity spike must not throw a foot far ahead).
    let lx = vx * o.predictTime, lz = vz * o.predictTime;
    const ll = Math.hypot(lx, lz);
    if (!(ll <= o.maxPredict)) {
      const k = ll > 0 && Number.isFinite(ll) ? o.maxPredict / ll : 0;
      lx *= k; lz *= k;
    }

    // Advance a step in flight. It tracks the moving target, so it lands where the body is now.
    for (let side = 0; side < 2; side++) {
      const b = side * STRIDE;
      if (!s[b + STEPPING]) continue;
      const tt = Math.min(1, s[b + T] + dt / o.stepDuration);
      s[b + T] = tt;
      const landX = t[3 * side] + lx, landZ = t[3 * side + 1] + lz, landYaw = t[3 * side + 2];
      const e = smoothstep(0, 1, tt);
      s[b + CX] = s[b + SX] + (landX - s[b + SX]) * e;
      s[b + CZ] = s[b + SZ] + (landZ - s[b + SZ]) * e;
      s[b + CYAW] = wrapAngle(s[b + SYAW] + wrapAngle(landYaw - s[b + SYAW]) * e);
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
    let best = -1, bestErr = 1;
    for (let side = 0; side < 2; side++) {
      const b = side * STRIDE;
      const d = Math.hypot(t[3 * side] - s[b + PX], t[3 * side + 1] - s[b + PZ]);
      const a = Math.abs(wrapAngle(t[3 * side + 2] - s[b + PYAW]));
      const over = d > o.stepThreshold || a > o.angleThreshold;
      const err = Math.max(d / o.stepThreshold, a / o.angleThreshold);
      if (over && err >= bestErr) { best = side; bestErr = err; }
    }
    if (best < 0) return;
    const b = best * STRIDE;
    s[b + STEPPING] = 1; s[b + T] = 0;
    s[b + SX] = s[b + CX]; s[b + SZ] = s[b + CZ]; s[b + SYAW] = s[b + CYAW];
    s[b + SDIST] = clamp(Math.hypot(t[3 * best] + lx - s[b + CX], t[3 * best + 1] + lz - s[b + CZ]), 0, 2);
    this.steps++;
  }
}
