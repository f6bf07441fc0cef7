// Seated running (paper 5.3, Fig. 12): the user sits and swings their arms; the avatar stands at the
// user's calibrated standing height and runs (or walks) with the legs the matched clips give it.
//
// It is a transform of the input frame, applied before the solvers (the IK avatar gets the same frame):
//  1. Lift: head and hands go up by (standing head height − seated head height), so the matcher sees a
//     standing user — the head-relative hand features are unchanged, the head-height feature says
//     "standing" — and the pose hung from the lifted head puts the feet on the floor. The lift ramps at
//     LIFT_RATE, so switching the mode on or off glides instead of jumping.
//  2. Travel: the avatar moves along its facing at the matched clips' own speed (setSpeed, the
//     accentuator's matchSpeed, in the user's scale), either on the spot or inside a bounded area. In the
//     area the path is a circle of diameter `areaSize` through the user's seat, tangent to the way they
//     faced when the mode began: the whole frame (head, hands, their orientations) is turned about the
//     circle's centre by the arc run so far, so the avatar's facing turns with the path and the
//     head-yaw-frame features stay the user's: the newest sample exactly, the older ones of the 100 ms
//     window turned by the path's own turn over it (ω = speed / radius; 0.13 rad at 3 m/s on the default
//     5 m circle), as a real runner's on that circle would be. The engine sees a user really running a
//     circle: its world-space leg prediction (smoothLegsInWorld) subtracts that travel like a real one.
//     On the spot the frame is only lifted; the legs are then predicted in the body's frame (the
//     caller turns smoothLegsInWorld off), since no head travel cancels the clips' own.
import { IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_LEFT_QUAT, IN_RIGHT_POS, IN_RIGHT_QUAT, IN_TIME, INPUT_FLOATS } from './types.ts';
import { yawOfQuatAt } from './features.ts';
import { PROPORTIONS } from './ik/proportions.ts';

export type SeatedTravel = 'spot' | 'area';

export interface SeatedParams {
  enabled: boolean;
  /** Head joint height while seated (m), from the seated calibration; 0: the head height when the mode began. */
  seatedHeadY: number;
  /** The user's standing height (m); the standing head joint is at PROPORTIONS.head[1] of it. */
  height: number;
  travel: SeatedTravel;
  /** Diameter of the circle the avatar runs in the bounded area (m). */
  areaSize: number;
}

export const DEFAULT_SEATED: SeatedParams = { enabled: false, seatedHeadY: 0, height: 1.7, travel: 'area', areaSize: 5 };

/** Metres per second the lift may change: 0.5 m in half a second. */
export const LIFT_RATE = 1;
/** A longer gap between frames (s) counts as this much (a paused session does not jump). */
const MAX_DT = 0.1;

// Slots of SeatedMapping.s.
const S_LIFT = 0, S_PHI = 1, S_CX = 2, S_CZ = 3, S_T = 4, S_SPEED = 5, S_START_Y = 6, S_YAW = 7, S_SLOTS = 8;

export class SeatedMapping {
  private params: SeatedParams = { ...DEFAULT_SEATED };
  private readonly s = new Float64Array(S_SLOTS);
  private started = false;

  constructor(p: Partial<SeatedParams> = {}) { this.set(p); this.reset(); }

  get lift(): number { return this.s[S_LIFT]; }
  /** Arc run so far (m) in the bounded area. */
  get travelled(): number { return this.s[S_PHI] * this.params.areaSize / 2; }
  get enabled(): boolean { return this.params.enabled; }

  set(p: Partial<SeatedParams>): void {
    const wasOn = this.params.enabled;
    this.params = { ...this.params, ...p };
    const q = this.params;
    if (!(q.areaSize > 0.5)) q.areaSize = 0.5;
    if (!(q.height > 0.5 && q.height < 2.6)) q.height = DEFAULT_SEATED.height;
    if (!(q.seatedHeadY >= 0)) q.seatedHeadY = 0;
    // A new session of seated running starts its path where the user sits now.
    if (q.enabled && !wasOn) { this.started = false; this.s[S_PHI] = 0; }
  }

  /** The matched clips' horizontal speed, m/s in the user's scale (the accentuator's matchSpeed). */
  setSpeed(speed: number): void { this.s[S_SPEED] = Number.isFinite(speed) && speed > 0 ? Math.min(speed, 12) : 0; }

  reset(): void { this.s.fill(0); this.s[S_T] = NaN; this.started = false; }

  /** Writes the seated frame into out (may be input). Allocation-free. */
  apply(input: Float64Array, out: Float64Array): void {
    if (out !== input) for (let i = 0; i < INPUT_FLOATS; i++) out[i] = input[i];
    const s = this.s, P = this.params;
    const t = input[IN_TIME];
    let dt = t - s[S_T];
    if (!(dt > 0)) dt = 0;
    if (dt > MAX_DT) dt = MAX_DT;
    if (Number.isFinite(t)) s[S_T] = t;
    const hy = input[IN_HEAD_POS + 1];
    if (!Number.isFinite(hy)) return;
    if (P.enabled && !this.started) {
      this.started = true;
      s[S_START_Y] = hy;
      const r = P.areaSize / 2;
      yawOfQuatAt(input, IN_HEAD_QUAT, s, S_YAW);
      const yaw = s[S_YAW] === s[S_YAW] ? s[S_YAW] : 0;
      // The centre lies on the user's left, so the avatar sets off straight ahead and curves left.
      s[S_CX] = input[IN_HEAD_POS] - r * Math.cos(yaw);
      s[S_CZ] = input[IN_HEAD_POS + 2] + r * Math.sin(yaw);
    }
    const seatedY = P.seatedHeadY > 0 ? P.seatedHeadY : s[S_START_Y];
    const target = P.enabled ? Math.max(0, PROPORTIONS.head[1] * P.height - seatedY) : 0;
    const step = LIFT_RATE * dt, d = target - s[S_LIFT];
    s[S_LIFT] += d > step ? step : d < -step ? -step : d;
    const lift = s[S_LIFT];
    out[IN_HEAD_POS + 1] += lift; out[IN_LEFT_POS + 1] += lift; out[IN_RIGHT_POS + 1] += lift;
    if (!P.enabled || P.travel !== 'area') return;
    s[S_PHI] += (s[S_SPEED] * dt) / (P.areaSize / 2);
    if (s[S_PHI] > 2 * Math.PI) s[S_PHI] -= 2 * Math.PI;
    const phi = s[S_PHI], c = Math.cos(phi), sn = Math.sin(phi);
    const cx = s[S_CX], cz = s[S_CZ];
    for (let k = 0; k < 3; k++) {
      const at = k === 0 ? IN_HEAD_POS : k === 1 ? IN_LEFT_POS : IN_RIGHT_POS;
      const x = out[at] - cx, z = out[at + 2] - cz;
      out[at] = cx + x * c + z * sn;
      out[at + 2] = cz - x * sn + z * c;
    }
    // Orientations turn with the path: q' = r ⊗ q with r the yaw φ about +Y.
    const ry = Math.sin(phi / 2), rw = Math.cos(phi / 2);
    for (let k = 0; k < 3; k++) {
      const at = k === 0 ? IN_HEAD_QUAT : k === 1 ? IN_LEFT_QUAT : IN_RIGHT_QUAT;
      const qx = out[at], qy = out[at + 1], qz = out[at + 2], qw = out[at + 3];
      out[at] = rw * qx + ry * qz;
      out[at + 1] = rw * qy + ry * qw;
      out[at + 2] = rw * qz - ry * qx;
      out[at + 3] = rw * qw - ry * qy;
    }
  }
}
