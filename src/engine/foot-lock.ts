// Foot locking: a foot the matched motion has planted stays where it landed, after Holden's contact
// locking in Motion Matching (orangeduck/Motion-Matching, controller.cpp), written for this engine.
//
// The pose CoolMoves draws is hung from the headset, so every sway of the user's head drags both feet
// across the floor even while the matched clips have them planted. Each foot therefore carries:
//
// - a contact flag: the blended contact weight of the matched windows (their CONT bits under the same
//   inverse-distance weights as the pose), smoothed like the pose, with hysteresis (on above `footLockOn`,
//   off below `footLockOff`);
// - a lock point: when contact starts and the foot has moved slower than `footLockSpeed` for two frames (not on
//   the frame the pose stops it dead, whose jerk the lock-in would inherit), the point where the foot is coming
//   to rest (its position plus a third of a blend time of its velocity, so it decelerates onto the point
//   monotonically); while locked the ankle's world position is held there and the leg is re-solved by the
//   engine's two-bone IK, the knee bending towards the pose's knee; the toes keep the direction they had when
//   the foot landed;
// - release when contact ends, when the lock point is further than `footReleaseDistance` from where the pose
//   wants the foot — less the room the blend back needs for the pose foot's speed, so the released foot keeps
//   its velocity continuous without straying further than that distance —, when the leg cannot reach it (the
//   hip, lowered by the largest hip drop, further from it
//   than `footReleaseReach` × thigh + shin: IK would otherwise leave the ankle short, dragged by the hip),
//   when the head moves faster than `footReleaseSpeed` or turns faster than `footReleaseTurn` (a step, a
//   spin), or when the lock is switched off;
// - inertialization at every switch: the offset between where the foot is and where its new target is, and
//   the difference of their velocities, decay to zero over exactly `footBlendSeconds` by a cubic Hermite
//   curve, so neither a lock nor a release moves the foot by more than its own speed in a frame;
// - the hips drop (at most `footMaxHipDrop`, smoothed) when a locked leg cannot otherwise reach its point;
// - no ankle or toe ends below the floor (y = 0), and no ankle further than the release distance from the
//   pose's (a locked foot the leg cannot reach is released first).
//
// Allocation-free per frame: all state lives in typed arrays; reals travel in fields and arrays.
import { J } from './skeleton.ts';
import { twoBone } from './ik/two-bone.ts';

export interface FootLockParams {
  /** Keep planted feet where they landed. */
  footLock: boolean;
  /** A foot counts as planted in a matched window when its toes are, as well as when its ankle is. */
  footContactToes: boolean;
  /** The smoothed contact weight (0…1) above which a foot locks… */
  footLockOn: number;
  /** …and below which it releases. */
  footLockOff: number;
  /** Release a lock further than this from where the pose wants the foot (m). */
  footReleaseDistance: number;
  /**
   * A lock further than footReleaseDistance from the pose's foot is dragged along at that distance (true) rather
   * than released and blended back (false).
   */
  footLeash: boolean;
  /** Seconds over which a lock or release blends in (inertialization). */
  footBlendSeconds: number;
  /** The hips may drop by up to this (m) so that a locked leg reaches its point. */
  footMaxHipDrop: number;
  /**
   * While locked, the lock point creeps towards where the pose wants the foot at this rate (1/s: the fraction of
   * the gap closed per second), so an error the foot landed with does not stay until the release distance.
   */
  footLockPull: number;
  /** A foot locks only while it moves slower than this horizontally (m/s). */
  footLockSpeed: number;
  /**
   * A locking foot decelerates onto its lock point over at most this distance (m): over the blend time when it
   * is slow, faster when it is fast (the lock-in takes 3 × footLockTravel / speed then).
   */
  footLockTravel: number;
  /**
   * Release a lock the leg cannot reach: the hip (lowered by the largest hip drop) further from the lock point
   * than this × the leg's length (thigh + shin). Infinity: never for reach.
   */
  footReleaseReach: number;
  /** Release both feet while the head moves faster than this horizontally (m/s)… */
  footReleaseSpeed: number;
  /** …or turns faster than this about the vertical (rad/s). */
  footReleaseTurn: number;
}

export const DEFAULT_FOOT_LOCK: FootLockParams = {
  footLock: true, footLeash: false, footContactToes: false, footLockOn: 0.6, footLockOff: 0.4, footReleaseDistance: 0.2, footBlendSeconds: 0.2,
  footMaxHipDrop: 0.03, footLockSpeed: 0.3, footLockTravel: 0.015, footLockPull: 0, footReleaseSpeed: 5, footReleaseTurn: 3,
  footReleaseReach: 1,
};

/** Inputs the caller fills before apply(): time step (s), the head's horizontal speed (m/s), its yaw (rad), the
 * smoothing step weight, and per foot the frame's raw blended contact weight (left, right). */
export const FL_DT = 0, FL_HEAD_SPEED = 1, FL_YAW = 2, FL_STEP_WEIGHT = 3, FL_WEIGHT_L = 4, FL_WEIGHT_R = 5;
/** How much of the pose is CoolMoves's (1) rather than the IK fallback's: a foot locks only on a settled pose. */
export const FL_MIX = 6;

// Per-foot state, STRIDE floats.
const LX = 0, X0 = 3, V0 = 6, T = 9, BLEND = 10, OUT = 11, PF = 14, HAS = 17, TOE = 18, HELD = 21, CW = 24, DES = 25, DUR = 28, SLOW = 29;
const STRIDE = 30;
/** Velocities fed to the inertializer are clamped to this (m/s): a glitch must not fling a foot. */
const MAX_SPEED = 2;

const LEGS = [
  [J.leftUpperLeg, J.leftLowerLeg, J.leftFoot, J.leftToes],
  [J.rightUpperLeg, J.rightLowerLeg, J.rightFoot, J.rightToes],
] as const;

export class FootLock {
  /** Per foot (0 left, 1 right): contact (the hysteresis flag), locked, blending (an offset is decaying). */
  readonly contact = new Uint8Array(2);
  readonly locked = new Uint8Array(2);
  readonly blending = new Uint8Array(2);
  /** Per foot: the smoothed contact weight. */
  readonly weight = new Float64Array(2);
  /** Per foot: where the pose wanted the ankle this frame (x, y, z), before the lock moved it. */
  readonly target = new Float64Array(6);
  /** Locks and releases since reset. */
  locks = 0;
  releases = 0;
  /**
   * Releases since reset by cause: contact ended, too far from the pose's foot, fast head motion, lock off, out
   * of the leg's reach.
   */
  readonly releasedBy = new Int32Array(5);
  /** How far the hips were dropped this frame (m). */
  get hipDrop(): number { return this.f[F_DROP]; }
  /** Inputs (FL_*), filled by the caller each frame. */
  readonly io = new Float64Array(7);

  private readonly s = new Float64Array(2 * STRIDE);
  private readonly f = new Float64Array(F_SLOTS);
  private readonly args = new Float64Array(9);

  reset(): void {
    this.s.fill(0);
    this.contact.fill(0); this.locked.fill(0); this.blending.fill(0); this.weight.fill(0); this.releasedBy.fill(0);
    this.locks = 0; this.releases = 0;
    this.f.fill(0);
    this.f[F_YAW_OK] = 0;
  }

  /**
   * Applies the locks to `pose` (world joint positions, written in place) whose bones have `lengths`
   * (retarget.ts: lengths[j] = |j − parent(j)|), with this.io filled for the frame.
   */
  apply(pose: Float32Array, lengths: Float64Array, p: FootLockParams): void {
    const io = this.io, f = this.f;
    const dt = io[FL_DT] > 0 ? io[FL_DT] : 1 / 90;
    let yawRate = 0;
    if (f[F_YAW_OK] === 1 && Number.isFinite(io[FL_YAW])) {
      let d = io[FL_YAW] - f[F_LAST_YAW];
      d -= 2 * Math.PI * Math.round(d / (2 * Math.PI));
      yawRate = d / dt;
    }
    if (Number.isFinite(io[FL_YAW])) { f[F_LAST_YAW] = io[FL_YAW]; f[F_YAW_OK] = 1; }
    f[F_FAST] = io[FL_HEAD_SPEED] > p.footReleaseSpeed || Math.abs(yawRate) > p.footReleaseTurn ? 1 : 0;
    f[F_DT] = dt;
    for (let foot = 0; foot < 2; foot++) this.decide(pose, lengths, foot, p);
    this.dropHips(pose, lengths, p);
    for (let foot = 0; foot < 2; foot++) this.place(pose, lengths, foot, p);
  }

  /** Contact hysteresis, lock and release, and this frame's desired ankle position (slots DES). */
  private decide(pose: Float32Array, lengths: Float64Array, foot: number, p: FootLockParams): void {
    const s = this.s, b = foot * STRIDE, a = 3 * LEGS[foot][2], dt = this.f[F_DT];
    const T_ = Math.max(p.footBlendSeconds, 1e-3);
    // Contact weight, smoothed with the pose's own step weight, then hysteresis.
    const raw = this.io[FL_WEIGHT_L + foot];
    const sw = this.io[FL_STEP_WEIGHT];
    const w = s[b + HAS] === 1 && sw >= 0 && sw <= 1 ? s[b + CW] + sw * (raw - s[b + CW]) : raw;
    s[b + CW] = Number.isFinite(w) ? w : 0;
    this.weight[foot] = s[b + CW];
    if (this.contact[foot] === 0 && s[b + CW] > p.footLockOn) this.contact[foot] = 1;
    else if (this.contact[foot] === 1 && s[b + CW] < p.footLockOff) this.contact[foot] = 0;

    const px = pose[a], py = pose[a + 1], pz = pose[a + 2];
    this.target[3 * foot] = px; this.target[3 * foot + 1] = py; this.target[3 * foot + 2] = pz;
    const has = s[b + HAS] === 1;
    // The pose foot's velocity, and where the foot is now under last frame's target and offset.
    let vpx = 0, vpy = 0, vpz = 0;
    if (has) { vpx = (px - s[b + PF]) / dt; vpy = (py - s[b + PF + 1]) / dt; vpz = (pz - s[b + PF + 2]) / dt; }
    s[b + T] += dt;
    this.offset(foot);
    const locked = this.locked[foot] === 1;
    // A lock holds the foot's horizontal position; its height follows the pose's (feet still lift and roll).
    const ox = (locked ? s[b + LX] : px) + this.f[F_OX], oy = py + this.f[F_OY], oz = (locked ? s[b + LX + 2] : pz) + this.f[F_OZ];
    let vx = vpx, vy = vpy, vz = vpz;
    if (has) { vx = (ox - s[b + OUT]) / dt; vy = (oy - s[b + OUT + 1]) / dt; vz = (oz - s[b + OUT + 2]) / dt; }
    const free = !p.footLock || this.f[F_FAST] === 1;
    // Not while the pose is still gliding in from the IK fallback (at start-up): it would lock a foot in passing.
    // Slow for two frames running: a foot the pose stops dead within one frame (a change of matches) has its own
    // jerk on that frame, which a lock taken there would inherit as its lock-in; a frame later it is at rest.
    const slow = vx * vx + vz * vz < p.footLockSpeed * p.footLockSpeed;
    const settled = this.io[FL_MIX] > 0.95 && slow && s[b + SLOW] === 1;
    s[b + SLOW] = slow ? 1 : 0;
    if (!locked && this.contact[foot] === 1 && !free && has && settled) {
      // Lock where the foot comes to rest: with x0 = −v·T/3 and v0 = v the Hermite offset is v·T·(s − 1)³/3,
      // a monotone deceleration onto the point. Horizontal only: the foot keeps its height.
      let hx = vx, hz = vz;
      const hv = Math.sqrt(hx * hx + hz * hz);
      if (hv > MAX_SPEED) { hx *= MAX_SPEED / hv; hz *= MAX_SPEED / hv; }
      // The lock-in lasts the blend time, or less where that would carry the foot further than footLockTravel.
      const dur = hv * T_ > 3 * p.footLockTravel ? Math.max((3 * p.footLockTravel) / hv, 1e-3) : T_;
      s[b + DUR] = dur;
      s[b + LX] = ox + hx * dur / 3; s[b + LX + 1] = oy; s[b + LX + 2] = oz + hz * dur / 3;
      s[b + X0] = -hx * dur / 3; s[b + X0 + 1] = oy - py; s[b + X0 + 2] = -hz * dur / 3;
      s[b + V0] = hx; s[b + V0 + 1] = 0; s[b + V0 + 2] = hz;
      s[b + T] = 0; s[b + BLEND] = 1;
      // The toes keep the direction they had as the foot landed.
      s[b + HELD] = s[b + TOE]; s[b + HELD + 1] = s[b + TOE + 1]; s[b + HELD + 2] = s[b + TOE + 2];
      this.locked[foot] = 1;
      this.locks++;
    } else if (locked) {
      // Creep towards the pose's foot (horizontally; the height follows the pose's, above the floor).
      const k = 1 - Math.exp(-Math.max(0, p.footLockPull) * dt);
      s[b + LX] += k * (px - s[b + LX]); s[b + LX + 2] += k * (pz - s[b + LX + 2]);
      const dx = s[b + LX] - px, dz = s[b + LX + 2] - pz, R = p.footReleaseDistance;
      const d2 = dx * dx + dz * dz;
      // Released early enough for the blend back to carry the foot's velocity difference (the pose's foot moves,
      // the locked one does not) without leaving R: the Hermite curve's velocity term adds up to 4/27 · T · |Δv|.
      const rv = Math.min(Math.sqrt(vpx * vpx + vpz * vpz), MAX_SPEED);
      const Rr = Math.max(0, R - (4 / 27) * T_ * rv);
      const far = p.footLeash ? false : d2 > Rr * Rr;
      const unreachable = !far && this.outOfReach(pose, lengths, foot, p);
      if (p.footLeash && d2 > R * R) {
        // On a leash: the lock point is dragged along, R behind the pose's foot, instead of let go.
        const k = R / Math.sqrt(d2);
        s[b + LX] = px + dx * k; s[b + LX + 2] = pz + dz * k;
      }
      if (this.contact[foot] === 0 || free || far || unreachable) {
        this.releasedBy[!p.footLock ? 3 : this.f[F_FAST] === 1 ? 2 : far ? 1 : unreachable ? 4 : 0]++;
        const f = this.f;
        f[F_CX] = ox; f[F_CY] = oy; f[F_CZ] = oz; f[F_DVX] = vx - vpx; f[F_DVY] = vy - vpy; f[F_DVZ] = vz - vpz;
        this.release(foot, p);
      }
    }
    this.offset(foot);
    if (s[b + BLEND] === 1 && s[b + T] >= s[b + DUR] - 1e-9) s[b + BLEND] = 0; // (n frames of dt can sum to T − ε)
    this.blending[foot] = s[b + BLEND];
    const lk = this.locked[foot] === 1;
    s[b + DES] = (lk ? s[b + LX] : px) + this.f[F_OX];
    s[b + DES + 1] = py + this.f[F_OY];
    s[b + DES + 2] = (lk ? s[b + LX + 2] : pz) + this.f[F_OZ];
    s[b + PF] = px; s[b + PF + 1] = py; s[b + PF + 2] = pz;
  }

  /** True when the hip, lowered by the largest hip drop, is further from the lock point than the reach allows. */
  private outOfReach(pose: Float32Array, lengths: Float64Array, foot: number, p: FootLockParams): boolean {
    if (!(p.footReleaseReach < Infinity)) return false;
    const leg = LEGS[foot], h = 3 * leg[0], b = foot * STRIDE, L = lengths;
    const reach = p.footReleaseReach * (L[leg[1]] + L[leg[2]]);
    // The lock's height is the pose's own (this frame's, slot PF is last frame's until decide ends).
    const dx = this.s[b + LX] - pose[h], dz = this.s[b + LX + 2] - pose[h + 2];
    const dy = pose[h + 1] - Math.max(0, p.footMaxHipDrop) - pose[3 * leg[2] + 1];
    return dx * dx + dy * dy + dz * dz > reach * reach;
  }

  /**
   * Back to the pose: the offset from the pose's foot to where the foot is (F_CX…) and the velocity difference
   * (F_DVX…) decay over the blend time. Clamped so the foot never strays further than the release distance
   * from the pose's.
   */
  private release(foot: number, p: FootLockParams): void {
    const s = this.s, f = this.f, b = foot * STRIDE, a = 3 * foot, R = p.footReleaseDistance, T_ = Math.max(p.footBlendSeconds, 1e-3);
    let x = f[F_CX] - this.target[a], y = f[F_CY] - this.target[a + 1], z = f[F_CZ] - this.target[a + 2];
    const d = Math.sqrt(x * x + y * y + z * z);
    if (d > R) { x *= R / d; y *= R / d; z *= R / d; }
    // The Hermite curve's velocity term adds at most 4/27·T·|v0| to the offset: keep the sum within R.
    const room = Math.max(0, R - Math.min(d, R)) / ((4 / 27) * T_);
    let vx = f[F_DVX], vy = f[F_DVY], vz = f[F_DVZ];
    const v = Math.sqrt(vx * vx + vy * vy + vz * vz), vmax = Math.min(MAX_SPEED, room);
    if (v > vmax) { const k = vmax / v; vx *= k; vy *= k; vz *= k; }
    s[b + X0] = x; s[b + X0 + 1] = y; s[b + X0 + 2] = z;
    s[b + V0] = vx; s[b + V0 + 1] = vy; s[b + V0 + 2] = vz;
    s[b + T] = 0; s[b + BLEND] = 1; s[b + DUR] = T_;
    this.locked[foot] = 0;
    this.releases++;
  }

  /** The foot's current inertialization offset into F_OX…F_OZ and its weight into F_H00. */
  private offset(foot: number): void {
    const s = this.s, b = foot * STRIDE, f = this.f;
    if (s[b + BLEND] !== 1) { f[F_OX] = 0; f[F_OY] = 0; f[F_OZ] = 0; f[F_H00] = 0; return; }
    const T_ = s[b + DUR] > 0 ? s[b + DUR] : 1e-3;
    const u = Math.min(1, s[b + T] / T_);
    const h00 = 2 * u * u * u - 3 * u * u + 1, h10 = (u * u * u - 2 * u * u + u) * T_;
    f[F_OX] = h00 * s[b + X0] + h10 * s[b + V0];
    f[F_OY] = h00 * s[b + X0 + 1] + h10 * s[b + V0 + 1];
    f[F_OZ] = h00 * s[b + X0 + 2] + h10 * s[b + V0 + 2];
    f[F_H00] = h00;
  }

  /** Lowers the hips (and both legs with them) so a locked leg reaches its point, bounded and smoothed. */
  private dropHips(pose: Float32Array, lengths: Float64Array, p: FootLockParams): void {
    const s = this.s, f = this.f;
    let need = 0;
    for (let foot = 0; foot < 2; foot++) {
      if (this.locked[foot] !== 1 && s[foot * STRIDE + BLEND] !== 1) continue;
      const leg = LEGS[foot], h = 3 * leg[0], b = foot * STRIDE + DES;
      const reach = 0.999 * (lengths[leg[1]] + lengths[leg[2]]);
      const dx = s[b] - pose[h], dz = s[b + 2] - pose[h + 2], dy = pose[h + 1] - s[b + 1];
      const horiz = dx * dx + dz * dz;
      if (dx * dx + dy * dy + dz * dz <= reach * reach) continue;
      // The hip height over the point at which the leg reaches it: dy' = √(reach² − horiz).
      const d = horiz < reach * reach ? dy - Math.sqrt(reach * reach - horiz) : p.footMaxHipDrop;
      if (d > need) need = d;
    }
    if (need > p.footMaxHipDrop) need = p.footMaxHipDrop;
    if (!(need > 0)) need = 0;
    // Down at once (a leg that cannot reach would stretch this frame), back up within a blend time: at most
    // footMaxHipDrop per blend time, so no drop outlasts the blend of the release that ended it.
    const up = (Math.max(p.footMaxHipDrop, 0) * f[F_DT]) / Math.max(p.footBlendSeconds, 1e-3);
    f[F_DROP] = need >= f[F_DROP] ? need : Math.max(need, f[F_DROP] - up);
    const d = f[F_DROP];
    if (!(d > 0)) return;
    pose[3 * J.hips + 1] -= d;
    for (let foot = 0; foot < 2; foot++) for (let k = 0; k < 4; k++) pose[3 * LEGS[foot][k] + 1] -= d;
  }

  /** The leg re-solved onto the desired ankle, the toes, the floor, and the guard on the distance to the pose. */
  private place(pose: Float32Array, lengths: Float64Array, foot: number, p: FootLockParams): void {
    const s = this.s, b = foot * STRIDE, leg = LEGS[foot];
    const a = 3 * leg[2], t = 3 * leg[3];
    // The pose's toe vector (its direction from the ankle), before anything moves the ankle.
    const pvx = pose[t] - pose[a], pvy = pose[t + 1] - pose[a + 1], pvz = pose[t + 2] - pose[a + 2];
    const active = this.locked[foot] === 1 || s[b + BLEND] === 1;
    if (active) {
      // Guard: never further than the release distance from where the pose wants the foot.
      let x = s[b + DES] - this.target[3 * foot], y = s[b + DES + 1] - this.target[3 * foot + 1], z = s[b + DES + 2] - this.target[3 * foot + 2];
      const d = Math.sqrt(x * x + y * y + z * z), R = p.footReleaseDistance;
      if (d > R) { x *= R / d; y *= R / d; z *= R / d; }
      const g = this.args;
      g[0] = this.target[3 * foot] + x; g[1] = this.target[3 * foot + 1] + y; g[2] = this.target[3 * foot + 2] + z;
      this.solveLeg(pose, lengths, foot);
    }
    // Toes: the held direction while locked, blending back to the pose's with the release.
    const toeLen = lengths[leg[3]];
    let tx = pvx, ty = pvy, tz = pvz;
    if (active) {
      this.offset(foot);
      const hw = this.locked[foot] === 1 ? 1 : this.f[F_H00];
      tx = pvx + hw * (s[b + HELD] - pvx); ty = pvy + hw * (s[b + HELD + 1] - pvy); tz = pvz + hw * (s[b + HELD + 2] - pvz);
      const l = Math.sqrt(tx * tx + ty * ty + tz * tz);
      if (l > 1e-9 && toeLen > 0) { tx *= toeLen / l; ty *= toeLen / l; tz *= toeLen / l; } else { tx = pvx; ty = pvy; tz = pvz; }
    }
    pose[t] = pose[a] + tx; pose[t + 1] = pose[a + 1] + ty; pose[t + 2] = pose[a + 2] + tz;
    // The floor: lift the foot's lowest point onto it, where this module moved the foot (a foot it left alone
    // is the pose's, and floorContact's business).
    const low = Math.min(pose[a + 1], pose[t + 1]);
    if (low < 0 && (active || this.f[F_DROP] > 0)) {
      const g = this.args;
      g[0] = pose[a]; g[1] = pose[a + 1] - low; g[2] = pose[a + 2];
      this.solveLeg(pose, lengths, foot);
      pose[t] = pose[a] + tx; pose[t + 1] = pose[a + 1] + ty; pose[t + 2] = pose[a + 2] + tz;
      const low2 = Math.min(pose[a + 1], pose[t + 1]);
      if (low2 < 0) { pose[a + 1] -= low2; pose[t + 1] -= low2; } // a leg too short to lift it: the foot itself
    }
    s[b + OUT] = pose[a]; s[b + OUT + 1] = pose[a + 1]; s[b + OUT + 2] = pose[a + 2];
    s[b + TOE] = pose[t] - pose[a]; s[b + TOE + 1] = pose[t + 1] - pose[a + 1]; s[b + TOE + 2] = pose[t + 2] - pose[a + 2];
    s[b + HAS] = 1;
  }

  /** Two-bone IK of hip → knee → ankle onto the point in args[0…2], the knee bending towards the pose's knee. */
  private solveLeg(pose: Float32Array, lengths: Float64Array, foot: number): void {
    const leg = LEGS[foot], h = 3 * leg[0], k = 3 * leg[1], g = this.args;
    g[3] = pose[k] - pose[h]; g[4] = pose[k + 1] - pose[h + 1]; g[5] = pose[k + 2] - pose[h + 2];
    g[6] = lengths[leg[1]]; g[7] = lengths[leg[2]];
    twoBone(pose, leg[0], leg[1], leg[2], g, 0);
  }
}

/** Bits of footStateBits(): per foot its contact flag, lock, and a blend in progress. */
export const FOOT_CONTACT_L = 1, FOOT_LOCKED_L = 2, FOOT_BLEND_L = 4, FOOT_CONTACT_R = 8, FOOT_LOCKED_R = 16, FOOT_BLEND_R = 32;

/** Both feet's state in one small integer (a number crosses the Worker boundary and the shared pose record). */
export function footStateBits(fl: FootLock): number {
  return (fl.contact[0] ? FOOT_CONTACT_L : 0) | (fl.locked[0] ? FOOT_LOCKED_L : 0) | (fl.blending[0] ? FOOT_BLEND_L : 0)
    | (fl.contact[1] ? FOOT_CONTACT_R : 0) | (fl.locked[1] ? FOOT_LOCKED_R : 0) | (fl.blending[1] ? FOOT_BLEND_R : 0);
}

/** "L locked · R free" and the like, for the debug overlay. */
export function describeFeet(bits: number): string {
  const one = (c: number, l: number, b: number) => (bits & l ? 'locked' : bits & b ? 'blending' : bits & c ? 'contact' : 'free');
  return `L ${one(FOOT_CONTACT_L, FOOT_LOCKED_L, FOOT_BLEND_L)} · R ${one(FOOT_CONTACT_R, FOOT_LOCKED_R, FOOT_BLEND_R)}`;
}

// Slots of FootLock.f.
const F_DT = 0, F_FAST = 1, F_LAST_YAW = 2, F_YAW_OK = 3, F_OX = 4, F_OY = 5, F_OZ = 6, F_H00 = 7, F_DROP = 8;
const F_CX = 9, F_CY = 10, F_CZ = 11, F_DVX = 12, F_DVY = 13, F_DVZ = 14, F_SLOTS = 15;
