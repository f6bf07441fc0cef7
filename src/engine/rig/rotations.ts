// Joint positions → bone rotations, so a skinned body (the mannequin, a VRM) can follow a pose that the engine
// only gives as 21 joint positions. Pure, no three.js, allocation-free per frame, built on gl-matrix.
//
// The rig: every bone's rest orientation is the identity in a humanoid rest pose (a T-pose facing −Z, Y up,
// the character's left at −X; VRM's "normalized" bones use the same convention). A bone's global rotation G
// turns its rest frame onto the pose; the local rotation is conj(G_parent)·G. Each G is built from two
// vectors, measured in the pose, and their rest counterparts:
//   primary   P — matched exactly (the bone's direction: joint → its child), and
//   secondary S — fixes the twist about P (only its part perpendicular to P counts).
// Where S has no part perpendicular to P (the plane is undefined: a straight elbow or knee) a fallback takes
// over smoothly: the parent's frame swung by the shortest arc onto P, i.e. no twist relative to the parent.
// It comes from this frame's parent, never from the previous frame, so a still pose cannot drift; its only
// pole is a bone pointing exactly against its rest direction in its parent's frame. Quaternion signs are
// kept in the previous frame's hemisphere.
//
//   hips      P = right − left leg root          S = spine − mid(leg roots)            (the pelvis triangle)
//   spine     P = chest − spine                  S = hips' + chest's lateral axes
//   chest     P = the shoulders' lateral axis    S = neck − spine
//   neck      P = head − neck                    S = the headset's forward
//   head      the headset's orientation
//   shoulder  P = upper arm − shoulder           S = the chest's up
//   upperArm  P = elbow − shoulder joint         S = the forearm's bend (forward at rest)
//   lowerArm  P = wrist − elbow                  S = the upper arm's down + the palm normal (half the pronation)
//   hand      the controller's grip orientation (WebXR grip space; the forearm's own frame if untracked)
//   upperLeg  P = knee − hip                     S = the knee's forward (from the shin)
//   lowerLeg  P = ankle − knee                   S = the thigh's hinge axis (a knee is a hinge)
//   foot      P = toes − ankle                   S = level with the floor (P × up) while the foot is flat-ish and
//                                                    the shin upright, else the ankle's hinge (the shin's lateral)
//   toes      the foot's rotation (the engine has no toe tips)
import { mat3, quat, vec3 } from 'gl-matrix';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../skeleton.ts';
import { IN_HEAD_QUAT, IN_LEFT_QUAT, IN_LEFT_TRACKED, IN_RIGHT_QUAT, IN_RIGHT_TRACKED } from '../types.ts';

type Arr = Float32Array | Float64Array;

/** Floats in one rotation set: x, y, z, w per joint, canonical joint order. */
export const ROTATION_FLOATS = JOINT_COUNT * 4;

/**
 * The WebXR grip frame relative to the hand bone: the forearm runs from the wrist along +forearmAxis of the
 * grip frame (the app's GRIP_TO_WRIST normalised, as the IK's elbow hint uses), and the grip's X axis leaves
 * the back of the right hand and the palm of the left one (WebXR "grip space").
 */
export const GRIP_FOREARM_AXIS: readonly [number, number, number] = [0, 0.537, 0.844];

/** The children whose offset from their parent is not a bone direction (their parent has several children). */
export const BRANCH_CHILD = new Uint8Array(JOINT_COUNT);
for (const j of [J.spine, J.leftUpperLeg, J.rightUpperLeg, J.neck, J.leftShoulder, J.rightShoulder]) BRANCH_CHILD[j] = 1;

/** The sine between S and P from which S alone sets the twist (below it the fallback fades in). */
const PLANE_SINE = 0.3;
/** The same for a bend (an elbow or knee): 30°. A near-straight limb's bend direction is noise. */
const BEND_SINE = 0.5;

function smooth(e0: number, e1: number, x: number): number {
  const t = x <= e0 ? 0 : x >= e1 ? 1 : (x - e0) / (e1 - e0);
  return t * t * (3 - 2 * t);
}

export class RotationSolver {
  /** Global (world) rotation per bone, relative to the rest pose; written by solve(). */
  readonly global = new Float64Array(ROTATION_FLOATS);
  /** Whether the last solve() took each hand's orientation from the controller (else from the forearm). */
  readonly handFromDevice = new Uint8Array(2);

  private readonly g: Float64Array[] = [];
  private readonly restPos = new Float64Array(POSE_FLOATS);
  // Per joint: the rest primary and the rest frame's transpose (rows: P, S⊥, P × S⊥), column-major mat3.
  private readonly restP: Float64Array[] = [];
  private readonly restT: Float64Array[] = [];
  private readonly restS: Float64Array[] = [];
  private readonly gripToHand = [new Float64Array(4), new Float64Array(4)];
  private readonly prevLocal = new Float64Array(ROTATION_FLOATS);
  private hasPrev = false;

  // Scratch (never escapes a call).
  private readonly p = new Float64Array(3);
  private readonly s = new Float64Array(3);
  private readonly f = new Float64Array(3);
  private readonly t = new Float64Array(3);
  private readonly u = new Float64Array(3);
  private readonly a = new Float64Array(3);
  private readonly b = new Float64Array(3);
  private readonly c = new Float64Array(3);
  private readonly m = new Float64Array(9);
  private readonly q = new Float64Array(4);
  private readonly q2 = new Float64Array(4);
  private readonly pose = new Float64Array(POSE_FLOATS);
  private readonly num = new Float64Array(2);

  /**
   * rest: the rest pose's joint positions (POSE_FLOATS; a T-pose facing −Z, the arms along ∓X). Only
   * directions are read from it, so its scale and its bone lengths do not matter.
   */
  constructor(rest: ArrayLike<number>) {
    for (let i = 0; i < POSE_FLOATS; i++) this.restPos[i] = rest[i];
    for (let j = 0; j < JOINT_COUNT; j++) {
      this.g.push(this.global.subarray(4 * j, 4 * j + 4));
      this.restP.push(new Float64Array(3));
      this.restS.push(new Float64Array(3));
      this.restT.push(new Float64Array(9));
    }
    for (let j = 0; j < JOINT_COUNT; j++) quat.identity(this.g[j]);
    // The rest vectors are the rules below evaluated on the rest pose with every frame at the identity;
    // where a rule measures something that is zero at rest (a bend), the rest value is written explicitly.
    const rp = this.restPos;
    const fwd = [0, 0, -1], up = [0, 1, 0], down = [0, -1, 0], right = [1, 0, 0];
    const set = (j: number, P: ArrayLike<number>, S: ArrayLike<number>) => {
      vec3.set(this.restP[j], P[0], P[1], P[2]);
      vec3.set(this.restS[j], S[0], S[1], S[2]);
    };
    const d = (a: number, b: number) => [rp[3 * a] - rp[3 * b], rp[3 * a + 1] - rp[3 * b + 1], rp[3 * a + 2] - rp[3 * b + 2]];
    const add = (x: number[], y: number[]) => [x[0] + y[0], x[1] + y[1], x[2] + y[2]];
    const n = (x: number[]) => { const l = Math.sqrt(x[0] ** 2 + x[1] ** 2 + x[2] ** 2) || 1; return [x[0] / l, x[1] / l, x[2] / l]; };
    const hipsLat = d(J.rightUpperLeg, J.leftUpperLeg);
    const chestLat = add(d(J.rightShoulder, J.leftShoulder), d(J.rightUpperArm, J.leftUpperArm));
    const midLegs = [0, 1, 2].map((c) => 0.5 * (rp[3 * J.leftUpperLeg + c] + rp[3 * J.rightUpperLeg + c]));
    set(J.hips, hipsLat, [rp[3 * J.spine] - midLegs[0], rp[3 * J.spine + 1] - midLegs[1], rp[3 * J.spine + 2] - midLegs[2]]);
    set(J.spine, d(J.chest, J.spine), add(n(hipsLat), n(chestLat)));
    set(J.chest, chestLat, d(J.neck, J.spine));
    set(J.neck, d(J.head, J.neck), fwd);
    set(J.head, fwd, up);
    for (const [sh, ua, la, ha, ul, ll, ft, to] of [
      [J.leftShoulder, J.leftUpperArm, J.leftLowerArm, J.leftHand, J.leftUpperLeg, J.leftLowerLeg, J.leftFoot, J.leftToes],
      [J.rightShoulder, J.rightUpperArm, J.rightLowerArm, J.rightHand, J.rightUpperLeg, J.rightLowerLeg, J.rightFoot, J.rightToes],
    ]) {
      set(sh, d(ua, sh), up);
      set(ua, d(la, ua), fwd);
      set(la, d(ha, la), down);
      set(ha, d(ha, la), down);
      set(ul, d(ll, ul), fwd);
      set(ll, d(ft, ll), right);
      set(ft, d(to, ft), right);
      set(to, d(to, ft), right);
    }
    for (let j = 0; j < JOINT_COUNT; j++) {
      const P = this.restP[j], S = this.restS[j];
      if (vec3.length(P) < 1e-9) vec3.set(P, 0, 1, 0); // a zero-length rest bone: any axis, it is never measured
      vec3.normalize(P, P);
      const k = vec3.dot(S, P);
      vec3.scaleAndAdd(S, S, P, -k);
      if (vec3.length(S) < 1e-6) { vec3.set(S, P[1], P[2], P[0]); vec3.scaleAndAdd(S, S, P, -vec3.dot(S, P)); }
      vec3.normalize(S, S);
      const N = vec3.cross(this.t, P, S);
      // Rows P, S, N: the transpose of the rest frame matrix (column-major storage).
      mat3.set(this.restT[j], P[0], S[0], N[0], P[1], S[1], N[1], P[2], S[2], N[2]);
    }
    // Grip frame → hand bone, per side: the hand bone's rest frame is (fingers ∓X, palm down −Y).
    const fa = GRIP_FOREARM_AXIS;
    for (let side = 0; side < 2; side++) {
      const sign = side === 0 ? -1 : 1;
      // In grip coordinates: fingers = −forearm axis; palm normal (out of the palm) = +X left, −X right.
      const fingers = [-fa[0], -fa[1], -fa[2]], palm = [-sign, 0, 0];
      // R_grip←rest maps rest (fingers (sign, 0, 0), palm (0, −1, 0)) onto the grip-frame vectors.
      this.frameFromPairs(this.gripToHand[side],
        Float64Array.from(n(fingers)), Float64Array.from(palm), Float64Array.from([sign, 0, 0]), Float64Array.from(down));
      // The hand's rotation is grip · gripToHand (rest → grip → world).
    }
    this.reset();
  }

  /** Forget the previous frame (the hemisphere reference). */
  reset(): void {
    this.hasPrev = false;
    for (let j = 0; j < JOINT_COUNT; j++) quat.identity(this.g[j]);
  }

  /**
   * Solves one pose. pose: POSE_FLOATS world joint positions. input: the engine input frame (head and hand
   * orientations, tracked flags), or null (head from the neck, hands from the forearms). out: ROTATION_FLOATS
   * local rotations (x, y, z, w per joint; the root's is its global rotation). Never writes NaN: a pose with
   * a non-finite number leaves `out` as it was and returns false.
   */
  solve(pose: Arr, input: Float64Array | null, out: Arr): boolean {
    const P = this.pose;
    for (let i = 0; i < POSE_FLOATS; i++) {
      const v = pose[i];
      if (!(v - v === 0)) return false; // NaN or ±Infinity
      P[i] = v;
    }
    const g = this.g, p = this.p, s = this.s, a = this.a, b = this.b;

    // Head first: the neck's twist reads it.
    let headOk = false;
    if (input !== null) {
      quat.set(this.q, input[IN_HEAD_QUAT], input[IN_HEAD_QUAT + 1], input[IN_HEAD_QUAT + 2], input[IN_HEAD_QUAT + 3]);
      headOk = this.unitQuat(this.q);
      if (headOk) quat.copy(g[J.head], this.q);
    }

    // Hips: the pelvis triangle.
    this.diff(p, J.rightUpperLeg, J.leftUpperLeg);
    this.diff(a, J.spine, J.leftUpperLeg); this.diff(b, J.spine, J.rightUpperLeg);
    vec3.add(s, a, b); vec3.scale(s, s, 0.5);
    this.frame(J.hips, p, s);

    // Spine: its twist halfway between the pelvis and the shoulders (positions only).
    this.diff(p, J.chest, J.spine);
    this.diff(a, J.rightUpperLeg, J.leftUpperLeg); vec3.normalize(a, a);
    this.chestLateral(b); vec3.normalize(b, b);
    vec3.add(s, a, b);
    this.frame(J.spine, p, s);

    // Chest: the shoulders' lateral axis, up along neck − spine.
    this.chestLateral(p);
    this.diff(s, J.neck, J.spine);
    this.frame(J.chest, p, s);

    // Neck: towards the head, twisted by the headset's heading.
    this.diff(p, J.head, J.neck);
    if (headOk) vec3.transformQuat(s, this.restS[J.neck], g[J.head]); else this.carried(s, J.chest, J.neck);
    this.frame(J.neck, p, s);
    if (!headOk) quat.copy(g[J.head], g[J.neck]);

    for (let side = 0; side < 2; side++) this.arm(side, input, true);
    for (let side = 0; side < 2; side++) this.leg(side);

    // Local rotations, in the previous frame's hemisphere.
    for (let j = 0; j < JOINT_COUNT; j++) this.writeLocal(j, out);
    this.hasPrev = true;
    return true;
  }

  /**
   * Re-solves only the arms below the clavicles (upper arm, forearm, hand) for a pose whose other joints are
   * those of the last solve() (RigFit moves the elbows and wrists of a rig's own skeleton), keeping every
   * other rotation as it was. Writes those joints' local rotations into out.
   */
  resolveArms(pose: Arr, input: Float64Array | null, out: Arr): boolean {
    const P = this.pose;
    for (let i = 0; i < POSE_FLOATS; i++) {
      const v = pose[i];
      if (!(v - v === 0)) return false;
      P[i] = v;
    }
    for (let side = 0; side < 2; side++) {
      this.arm(side, input, false);
      const L = side === 0;
      this.writeLocal(L ? J.leftUpperArm : J.rightUpperArm, out);
      this.writeLocal(L ? J.leftLowerArm : J.rightLowerArm, out);
      this.writeLocal(L ? J.leftHand : J.rightHand, out);
    }
    return true;
  }

  private writeLocal(j: number, out: Arr): void {
    const q = this.q, par = PARENTS[j], g = this.g;
    if (par < 0) quat.copy(q, g[j]);
    else { quat.conjugate(q, g[par]); quat.multiply(q, q, g[j]); }
    quat.normalize(q, q);
    const o = 4 * j, pl = this.prevLocal;
    if (this.hasPrev && q[0] * pl[o] + q[1] * pl[o + 1] + q[2] * pl[o + 2] + q[3] * pl[o + 3] < 0) quat.scale(q, q, -1);
    else if (!this.hasPrev && q[3] < 0) quat.scale(q, q, -1);
    pl[o] = q[0]; pl[o + 1] = q[1]; pl[o + 2] = q[2]; pl[o + 3] = q[3];
    out[o] = q[0]; out[o + 1] = q[1]; out[o + 2] = q[2]; out[o + 3] = q[3];
  }

  /**
   * Each joint's offset from its parent in the parent's rotated frame (POSE_FLOATS; the root's is its world
   * position) for the pose of the last solve(): the rest direction × the measured length for a bone whose
   * direction the rotations carry, the measured offset for a branch child (spine, leg roots, neck,
   * shoulders: their parent's rotation cannot match several children of free length exactly). With these,
   * forwardKinematics(rotations, offsets) gives back the pose.
   */
  boneOffsets(out: Arr): void {
    const P = this.pose, a = this.a, q = this.q;
    out[0] = P[0]; out[1] = P[1]; out[2] = P[2];
    for (let c = 1; c < JOINT_COUNT; c++) {
      const par = PARENTS[c];
      this.diff(a, c, par);
      if (BRANCH_CHILD[c]) {
        quat.conjugate(q, this.g[par]);
        vec3.transformQuat(a, a, q);
      } else {
        const len = vec3.length(a);
        vec3.scale(a, this.restP[par], len);
      }
      out[3 * c] = a[0]; out[3 * c + 1] = a[1]; out[3 * c + 2] = a[2];
    }
  }

  // -------------------------------------------------------------------------------------------- limbs

  private arm(side: number, input: Float64Array | null, clavicle: boolean): void {
    const L = side === 0;
    const sh = L ? J.leftShoulder : J.rightShoulder, ua = L ? J.leftUpperArm : J.rightUpperArm;
    const la = L ? J.leftLowerArm : J.rightLowerArm, ha = L ? J.leftHand : J.rightHand;
    const g = this.g, p = this.p, s = this.s, a = this.a;
    // Hand from the controller, if it is tracked.
    let dev = false;
    if (input !== null && input[L ? IN_LEFT_TRACKED : IN_RIGHT_TRACKED] > 0) {
      const o = L ? IN_LEFT_QUAT : IN_RIGHT_QUAT;
      quat.set(this.q, input[o], input[o + 1], input[o + 2], input[o + 3]);
      if (this.unitQuat(this.q)) { quat.multiply(g[ha], this.q, this.gripToHand[side]); dev = true; }
    }
    this.handFromDevice[side] = dev ? 1 : 0;

    // Clavicle: towards the shoulder joint, up with the chest.
    if (clavicle) {
      this.diff(p, ua, sh);
      this.carried(s, J.chest, sh);
      this.frame(sh, p, s);
    }

    // Upper arm: the forearm's bend sets the twist (a straight arm keeps the clavicle's).
    this.diff(p, la, ua);
    this.diff(s, ha, la);
    this.bendFrame(ua, p, s);

    // Forearm: half the pronation between the upper arm's frame and the palm.
    this.diff(p, ha, la);
    this.carried(s, ua, la);
    if (dev) { vec3.transformQuat(a, DOWN, g[ha]); vec3.add(s, s, a); }
    this.frame(la, p, s);
    if (!dev) quat.copy(g[ha], g[la]);
  }

  private leg(side: number): void {
    const L = side === 0;
    const ul = L ? J.leftUpperLeg : J.rightUpperLeg, ll = L ? J.leftLowerLeg : J.rightLowerLeg;
    const ft = L ? J.leftFoot : J.rightFoot, to = L ? J.leftToes : J.rightToes;
    const g = this.g, p = this.p, s = this.s, a = this.a;
    // Thigh: the knee points where the shin bends away from (a straight leg keeps the pelvis's twist).
    this.diff(p, ll, ul);
    this.diff(s, ft, ll); vec3.negate(s, s);
    this.bendFrame(ul, p, s);
    // Shin: a hinge about the thigh's lateral axis.
    this.diff(p, ft, ll);
    this.carried(s, ul, ll);
    this.frame(ll, p, s);
    // Foot: along ankle → toes; its lateral axis level with the floor while the foot is flat-ish, the shin
    // upright and the level axis close to the ankle's hinge (the shin's lateral axis), else that hinge.
    this.diff(p, to, ft);
    this.carried(s, ll, ft);
    vec3.cross(a, p, UP);
    const pl = vec3.length(p), al = vec3.length(a);
    if (pl > 1e-7 && al > 1e-9) {
      vec3.transformQuat(this.t, UP, g[ll]);
      // Only while the level axis agrees with the hinge: a foot kicked back shows its sole to the sky.
      const agree = vec3.dot(a, s) / (al * vec3.length(s));
      const floorW = smooth(0.5, 0.9, this.t[1]) * smooth(0.5, 0.8, al / pl) * smooth(0.3, 0.7, agree);
      vec3.scale(s, s, 1 - floorW);
      vec3.scaleAndAdd(s, s, a, floorW / al);
    }
    this.frame(ft, p, s);
    quat.copy(g[to], g[ft]);
  }

  // -------------------------------------------------------------------------------------------- frames

  /**
   * Like frame(), for a bone whose S is a bend direction (an elbow, a knee): the bend takes over gradually up
   * to 30° of bend, so the twist never turns fast while a limb straightens (a nearly straight limb's bend
   * direction is noise, and a slight hyperextension points it backwards).
   */
  private bendFrame(j: number, p: Float64Array, s: Float64Array): void {
    this.frame(j, p, s, BEND_SINE);
  }

  /** out = G_from · restS[to]: where `to`'s rest secondary sits when it moves rigidly with `from`. */
  private carried(out: Float64Array, from: number, to: number): void {
    vec3.transformQuat(out, this.restS[to], this.g[from]);
  }

  /** out = v − (v·u)u, u a unit vector. */
  private perp(out: Float64Array, v: Float64Array, u: Float64Array): void {
    vec3.scaleAndAdd(out, v, u, -vec3.dot(v, u));
  }

  /**
   * G_j from the measured primary p and secondary s. Where s is nearly along p, the fallback takes over:
   * the parent's frame swung by the shortest arc onto p (zero twist relative to the parent; the root: its
   * previous rotation), so there is no pole short of the bone pointing exactly against its rest direction in
   * the parent's frame. A degenerate p (a zero-length bone) keeps the parent's rotation.
   * sigma: the sine between s and p from which s alone sets the twist.
   */
  private frame(j: number, p: Float64Array, s: Float64Array, sigma = PLANE_SINE): void {
    const u = this.u, t = this.t, a = this.a, m = this.m, f = this.f;
    const pl = vec3.length(p);
    const par = PARENTS[j];
    if (!(pl > 1e-7)) {
      if (par >= 0) quat.copy(this.g[j], this.g[par]);
      return;
    }
    vec3.scale(u, p, 1 / pl);
    this.fallback(f, j, u);
    // t = S⊥/|S| (its length is the sine between S and P, so it changes continuously with the positions)
    // plus the unit F⊥ with a weight that fades from sigma to 0 as that sine grows to sigma.
    this.perp(t, s, u);
    const sl = vec3.length(s);
    const sine = sl > 1e-9 ? vec3.length(t) / sl : 0;
    if (sl > 1e-9) vec3.scale(t, t, 1 / sl); else vec3.set(t, 0, 0, 0);
    this.perp(a, f, u);
    const al = vec3.length(a);
    if (al > 1e-12) vec3.scaleAndAdd(t, t, a, (sigma * (1 - smooth(0, sigma, sine))) / al);
    let l = vec3.length(t);
    if (!(l > 1e-6)) {
      // Both undefined (the bone exactly against its rest direction, and no plane): any perpendicular.
      vec3.set(t, u[1], u[2], u[0]);
      this.perp(t, t, u);
      l = vec3.length(t);
      if (!(l > 1e-6)) { vec3.set(t, u[2], u[0], -u[1]); this.perp(t, t, u); l = vec3.length(t); }
    }
    vec3.scale(t, t, 1 / l);
    vec3.cross(a, u, t);
    // R = [u t n] · [P S N]ᵀ (columns; the transpose is precomputed).
    mat3.set(m, u[0], u[1], u[2], t[0], t[1], t[2], a[0], a[1], a[2]);
    mat3.multiply(m, m, this.restT[j]);
    quat.fromMat3(this.g[j], m);
    quat.normalize(this.g[j], this.g[j]);
  }

  /**
   * out = where j's rest secondary lies if j keeps no twist relative to its parent: the parent's rotation,
   * then the shortest arc from the rest direction (so rotated) onto the unit direction u. That arc has a pole
   * where u points against the rest direction (a left arm reaching across to the right), so near it a second
   * one takes over: the same from the rest secondary's direction (the rest frame turned a quarter about its
   * third axis), whose pole lies a quarter turn away. The root uses its previous rotation.
   */
  private fallback(out: Float64Array, j: number, u: Float64Array): void {
    const par = PARENTS[j];
    if (par < 0) { vec3.transformQuat(out, this.restS[j], this.g[j]); return; }
    const b = this.b, q = this.q2, gp = this.g[par], c = this.c;
    vec3.transformQuat(b, this.restP[j], gp);
    const cos = vec3.dot(b, u);
    quat.rotationTo(q, b, u);
    vec3.transformQuat(out, this.restS[j], gp);
    vec3.transformQuat(out, out, q);
    const w = 1 - smooth(-0.7, -0.2, cos);
    if (w > 0) {
      vec3.transformQuat(b, this.restS[j], gp);
      quat.rotationTo(q, b, u);
      vec3.transformQuat(c, this.restP[j], gp);
      vec3.negate(c, c);
      vec3.transformQuat(c, c, q);
      vec3.scale(out, out, 1 - w);
      vec3.scaleAndAdd(out, out, c, w);
    }
  }

  /** Rotation taking rest (fingers, palm) onto (fingers, palm) in grip coordinates (set-up only). */
  private frameFromPairs(out: Float64Array, pA: Float64Array, sA: Float64Array, pR: Float64Array, sR: Float64Array): void {
    const basis = (P: Float64Array, S: Float64Array, m: Float64Array) => {
      const u = vec3.normalize(new Float64Array(3), P);
      const t = vec3.scaleAndAdd(new Float64Array(3), S, u, -vec3.dot(S, u));
      vec3.normalize(t, t);
      const n = vec3.cross(new Float64Array(3), u, t);
      mat3.set(m, u[0], u[1], u[2], t[0], t[1], t[2], n[0], n[1], n[2]);
    };
    const A = new Float64Array(9), R = new Float64Array(9);
    basis(pA, sA, A); basis(pR, sR, R);
    mat3.transpose(R, R);
    mat3.multiply(A, A, R);
    quat.fromMat3(out, A);
    quat.normalize(out, out);
  }

  private chestLateral(out: Float64Array): void {
    this.diff(out, J.rightShoulder, J.leftShoulder);
    this.diff(this.t, J.rightUpperArm, J.leftUpperArm);
    vec3.add(out, out, this.t);
  }

  private diff(out: Float64Array, a: number, b: number): void {
    const P = this.pose;
    out[0] = P[3 * a] - P[3 * b]; out[1] = P[3 * a + 1] - P[3 * b + 1]; out[2] = P[3 * a + 2] - P[3 * b + 2];
  }

  /** Normalises q in place; false (q unusable) if it is not finite or far from unit length. */
  private unitQuat(q: Float64Array): boolean {
    const l = quat.length(q);
    if (!(l > 0.5 && l < 1.5)) return false;
    quat.scale(q, q, 1 / l);
    return true;
  }
}

const UP = Float64Array.of(0, 1, 0);
const DOWN = Float64Array.of(0, -1, 0);

/**
 * Forward kinematics on the rig: local rotations (ROTATION_FLOATS) and offsets in the parent's rotated frame
 * (POSE_FLOATS, the root's = its position; RotationSolver.boneOffsets) → world joint positions (POSE_FLOATS).
 * scratch: ROTATION_FLOATS floats for the global rotations.
 */
export function forwardKinematics(local: Arr, offsets: Arr, out: Arr, scratch: Float64Array): void {
  const v = FK_V, q = FK_Q, qp = FK_QP;
  for (let j = 0; j < JOINT_COUNT; j++) {
    const par = PARENTS[j], o = 4 * j;
    quat.set(q, local[o], local[o + 1], local[o + 2], local[o + 3]);
    if (par < 0) {
      out[0] = offsets[0]; out[1] = offsets[1]; out[2] = offsets[2];
    } else {
      const po = 4 * par;
      quat.set(qp, scratch[po], scratch[po + 1], scratch[po + 2], scratch[po + 3]);
      vec3.set(v, offsets[3 * j], offsets[3 * j + 1], offsets[3 * j + 2]);
      vec3.transformQuat(v, v, qp);
      out[3 * j] = out[3 * par] + v[0]; out[3 * j + 1] = out[3 * par + 1] + v[1]; out[3 * j + 2] = out[3 * par + 2] + v[2];
      quat.multiply(q, qp, q);
    }
    scratch[o] = q[0]; scratch[o + 1] = q[1]; scratch[o + 2] = q[2]; scratch[o + 3] = q[3];
  }
}
const FK_V = new Float64Array(3);
const FK_Q = new Float64Array(4);
const FK_QP = new Float64Array(4);
