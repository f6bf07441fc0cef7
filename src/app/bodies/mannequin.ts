// The default body: a smooth, skinned, neutral mannequin generated in code from the canonical skeleton (no
// asset). Tapered elliptic tubes per bone and spheres at the joints are merged into two skinned meshes —
// the body and the head (skull + neck, hidden in the wearer's direct view) — bound to one skeleton of 21
// bones in the rest T-pose the rotation solver (src/engine/rig/rotations.ts) uses. Each frame the solver's
// local rotations and bone offsets pose the bones, so every joint lands exactly on the engine's joint.
// The mirror copies are two more SkinnedMeshes on the same skeleton and geometry (detached bind mode with an
// identity bind matrix: the vertex is modelMatrix · Σ w · bone, so the reflecting parent reflects it):
// three.js updates a skeleton once per rendered frame, so the mirror costs draws, not skinning.
import * as THREE from 'three';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../../engine/skeleton.ts';
import { restPose } from '../../engine/ik/proportions.ts';
import { ROTATION_FLOATS, RotationSolver } from '../../engine/rig/rotations.ts';
import type { AvatarBody } from './body.ts';

/** Tube radii (fractions of the body height) at the parent and child end of each bone, and its width (x). */
interface Segment { from: number; to: number; r0: number; r1: number; wide?: number; head?: boolean }
const L = { sh: J.leftShoulder, ua: J.leftUpperArm, la: J.leftLowerArm, ha: J.leftHand, ul: J.leftUpperLeg, ll: J.leftLowerLeg, ft: J.leftFoot, to: J.leftToes };
const R = { sh: J.rightShoulder, ua: J.rightUpperArm, la: J.rightLowerArm, ha: J.rightHand, ul: J.rightUpperLeg, ll: J.rightLowerLeg, ft: J.rightFoot, to: J.rightToes };
const SEGMENTS: Segment[] = [
  { from: J.hips, to: J.spine, r0: 0.068, r1: 0.062, wide: 1.55 },
  { from: J.spine, to: J.chest, r0: 0.062, r1: 0.07, wide: 1.45 },
  { from: J.chest, to: J.neck, r0: 0.07, r1: 0.045, wide: 1.55 },
  { from: J.neck, to: J.head, r0: 0.028, r1: 0.026, head: true },
  ...[L, R].flatMap((s) => [
    { from: s.sh, to: s.ua, r0: 0.03, r1: 0.03 },
    { from: s.ua, to: s.la, r0: 0.03, r1: 0.023 },
    { from: s.la, to: s.ha, r0: 0.022, r1: 0.017 },
    { from: J.hips, to: s.ul, r0: 0.05, r1: 0.05 },
    { from: s.ul, to: s.ll, r0: 0.05, r1: 0.032 },
    { from: s.ll, to: s.ft, r0: 0.031, r1: 0.021 },
    { from: s.ft, to: s.to, r0: 0.022, r1: 0.018 },
  ]),
];
/** Spheres at the joints (the tubes' ends meet in them), radius as a fraction of the height. */
const JOINT_BALLS: [number, number][] = [
  [J.hips, 0.075], [J.chest, 0.05],
  ...[L, R].flatMap((s) => [[s.ua, 0.032], [s.la, 0.024], [s.ha, 0.018], [s.ul, 0.05], [s.ll, 0.033], [s.ft, 0.022], [s.to, 0.018]] as [number, number][]),
];
/** Skull: a sphere above the head joint; hand: a flattened ellipsoid past the wrist; toes: a cap past the ball. */
const SKULL_R = 0.062, SKULL_UP = 0.052, HAND_LEN = 0.055, HAND_R = 0.022, TOE_LEN = 0.04;

const IS_LEG_BONE = new Uint8Array(JOINT_COUNT);
for (const j of [L.ul, L.ll, L.ft, L.to, R.ul, R.ll, R.ft, R.to]) IS_LEG_BONE[j] = 1;

/** Per-vertex skinning: up to two bones. */
function skin(geo: THREE.BufferGeometry, weights: (y: number) => [number, number, number, number]): void {
  const n = geo.attributes.position.count;
  const idx = new Uint16Array(4 * n), w = new Float32Array(4 * n);
  const pos = geo.attributes.position;
  for (let i = 0; i < n; i++) {
    const [a, wa, b, wb] = weights(pos.getY(i));
    idx[4 * i] = a; idx[4 * i + 1] = b; w[4 * i] = wa; w[4 * i + 1] = wb;
  }
  geo.setAttribute('skinIndex', new THREE.Uint16BufferAttribute(idx, 4));
  geo.setAttribute('skinWeight', new THREE.Float32BufferAttribute(w, 4));
}

const _up = new THREE.Vector3(0, 1, 0);
const _d = new THREE.Vector3();
const _q = new THREE.Quaternion();
const _m = new THREE.Matrix4();

/** Places a y-up part (y ∈ [0, len]) from a to b of the rest pose. */
function place(geo: THREE.BufferGeometry, a: THREE.Vector3, b: THREE.Vector3): void {
  _d.subVectors(b, a).normalize();
  _q.setFromUnitVectors(_up, _d);
  geo.applyMatrix4(_m.compose(a, _q, new THREE.Vector3(1, 1, 1)));
}

function restVec(rest: Float64Array, j: number): THREE.Vector3 {
  return new THREE.Vector3(rest[3 * j], rest[3 * j + 1], rest[3 * j + 2]);
}

/** The mannequin's two geometries (body, head) for a body height, in the rest pose, skinned to joint bones. */
export function buildMannequinGeometry(height: number): { body: THREE.BufferGeometry; head: THREE.BufferGeometry; rest: Float64Array } {
  const h = height;
  const rest = restPose({ height: h, armSpan: 0 }, new Float64Array(POSE_FLOATS));
  const body: THREE.BufferGeometry[] = [], head: THREE.BufferGeometry[] = [];
  for (const s of SEGMENTS) {
    const a = restVec(rest, s.from), b = restVec(rest, s.to);
    const len = a.distanceTo(b);
    if (len < 1e-4) continue;
    const g = new THREE.CylinderGeometry(s.r1 * h, s.r0 * h, len, 14, 6, true);
    g.translate(0, len / 2, 0);
    if (s.wide) g.scale(s.wide, 1, 1);
    // The bone that moves this tube is the one at its parent end; within a fifth of either end it blends
    // half-way with the neighbouring bone, so a bent joint folds smoothly.
    const own = s.from === J.hips && s.to !== J.spine ? J.hips : s.from;
    const prev = PARENTS[own] >= 0 ? PARENTS[own] : own;
    const next = s.to;
    const tubeOwner = s.from === J.hips && s.to !== J.spine ? s.to : own; // hip → leg root: carried by the thigh
    skin(g, (y) => {
      const t = y / len;
      if (tubeOwner !== own) return [J.hips, 1 - 0.5 * t, tubeOwner, 0.5 * t];
      if (t < 0.2) return [own, 0.5 + 2.5 * t, prev, 0.5 - 2.5 * t];
      if (t > 0.8) return [own, 0.5 + 2.5 * (1 - t), next, 0.5 - 2.5 * (1 - t)];
      return [own, 1, own, 0];
    });
    place(g, a, b);
    (s.head ? head : body).push(g);
  }
  for (const [j, r] of JOINT_BALLS) {
    const g = new THREE.SphereGeometry(r * h, 14, 10);
    const p = PARENTS[j] >= 0 ? PARENTS[j] : j;
    skin(g, () => [j, 0.5, p, 0.5]);
    if (j === J.hips) skin(g, () => [j, 1, j, 0]);
    if (j === J.chest) g.scale(1.6, 1, 1.1);
    g.translate(rest[3 * j], rest[3 * j + 1], rest[3 * j + 2]);
    body.push(g);
  }
  // Hands: ellipsoids along the rest forearm direction past the wrist, carried by the hand bone.
  for (const [la, ha] of [[L.la, L.ha], [R.la, R.ha]]) {
    const a = restVec(rest, la), b = restVec(rest, ha);
    const g = new THREE.SphereGeometry(1, 12, 8);
    g.scale(HAND_R * h, (HAND_LEN * h) / 2, HAND_R * h * 0.55);
    g.translate(0, (HAND_LEN * h) / 2, 0);
    skin(g, () => [ha, 1, ha, 0]);
    place(g, b, b.clone().add(b.clone().sub(a).normalize()));
    body.push(g);
  }
  // Toe caps: past the ball of the foot, carried by the toes bone.
  for (const [ft, to] of [[L.ft, L.to], [R.ft, R.to]]) {
    const a = restVec(rest, ft), b = restVec(rest, to);
    const dir = b.clone().sub(a); dir.y = 0; dir.normalize();
    const g = new THREE.CylinderGeometry(0.016 * h, 0.018 * h, TOE_LEN * h, 12, 2, false);
    g.translate(0, (TOE_LEN * h) / 2, 0);
    skin(g, () => [to, 1, to, 0]);
    place(g, b, b.clone().add(dir));
    body.push(g);
  }
  // Skull: above the head joint.
  const skull = new THREE.SphereGeometry(SKULL_R * h, 18, 14);
  skull.scale(0.9, 1.1, 1);
  skull.translate(rest[3 * J.head], rest[3 * J.head + 1] + SKULL_UP * h, rest[3 * J.head + 2]);
  skin(skull, () => [J.head, 1, J.head, 0]);
  head.push(skull);
  const merge = (parts: THREE.BufferGeometry[]) => {
    const g = mergeGeometries(parts.map((p) => (p.index ? p.toNonIndexed() : p)), false);
    g.computeVertexNormals();
    for (const p of parts) p.dispose();
    return g;
  };
  return { body: merge(body), head: merge(head), rest };
}

export interface MannequinOptions { name: string; material: THREE.Material; height?: number }

export class Mannequin implements AvatarBody {
  readonly group = new THREE.Group();
  readonly mirrorGroup = new THREE.Group();
  readonly offset = new THREE.Vector3();
  readonly shown = new Float32Array(POSE_FLOATS);
  readonly material: THREE.Material;
  showLegs = true;
  firstPerson = false;
  rejectedPoses = 0;
  /** Time spent in the last update(): rotations + bone transforms (the GPU skins in the draw), ms. */
  lastUpdateMs = 0;
  height: number;

  private readonly bones: THREE.Bone[] = [];
  /** The one skeleton the direct and mirror meshes share. */
  skeleton!: THREE.Skeleton;
  private meshes: THREE.SkinnedMesh[] = [];
  private headMesh!: THREE.SkinnedMesh;
  private solver!: RotationSolver;
  private readonly rot = new Float32Array(ROTATION_FLOATS);
  private readonly off = new Float32Array(POSE_FLOATS);

  constructor(opts: MannequinOptions) {
    this.material = opts.material;
    this.group.name = `${opts.name} mannequin`;
    this.mirrorGroup.name = `${opts.name} mannequin (mirror)`;
    this.height = opts.height ?? 1.7;
    this.build();
  }

  set visible(v: boolean) { this.group.visible = v; this.mirrorGroup.visible = v; }
  get visible(): boolean { return this.group.visible; }
  /** The head (skull and neck) is left out of the direct view (first person); the mirror always has it. */
  get headHidden(): boolean { return !this.headMesh.visible; }

  /** Rebuilds the mesh for a new calibrated height (its girth and rest shape scale with it). */
  setHeight(height: number): void {
    if (!(height > 0.5) || Math.abs(height - this.height) < 0.005) return;
    this.height = height;
    this.disposeMeshes();
    this.build();
  }

  private build(): void {
    const { body, head, rest } = buildMannequinGeometry(this.height);
    this.solver = new RotationSolver(rest);
    this.bones.length = 0;
    for (let j = 0; j < JOINT_COUNT; j++) {
      const b = new THREE.Bone();
      b.name = `mannequin.${j}`;
      const p = PARENTS[j];
      if (p < 0) b.position.set(rest[0], rest[1], rest[2]);
      else b.position.set(rest[3 * j] - rest[3 * p], rest[3 * j + 1] - rest[3 * p + 1], rest[3 * j + 2] - rest[3 * p + 2]);
      if (p >= 0) this.bones[p].add(b);
      this.bones.push(b);
    }
    this.group.add(this.bones[0]);
    this.group.updateMatrixWorld(true);
    this.skeleton = new THREE.Skeleton(this.bones);
    const make = (geo: THREE.BufferGeometry, parent: THREE.Object3D) => {
      const m = new THREE.SkinnedMesh(geo, this.material);
      m.bindMode = THREE.DetachedBindMode;
      m.bind(this.skeleton, new THREE.Matrix4());
      m.frustumCulled = false; // the bind-pose bounds would be wrong once posed
      parent.add(m);
      this.meshes.push(m);
      return m;
    };
    make(body, this.group);
    this.headMesh = make(head, this.group);
    make(body, this.mirrorGroup);
    make(head, this.mirrorGroup);
  }

  update(pose: Float32Array, input: Float64Array | null): boolean {
    const t0 = performance.now();
    if (!this.solver.solve(pose, input, this.rot)) { this.rejectedPoses++; return false; }
    this.solver.boneOffsets(this.off);
    this.shown.set(pose);
    const rot = this.rot, off = this.off, bones = this.bones;
    for (let j = 0; j < JOINT_COUNT; j++) {
      const b = bones[j];
      b.quaternion.set(rot[4 * j], rot[4 * j + 1], rot[4 * j + 2], rot[4 * j + 3]);
      if (j === 0) b.position.set(off[0] + this.offset.x, off[1] + this.offset.y, off[2] + this.offset.z);
      else b.position.set(off[3 * j], off[3 * j + 1], off[3 * j + 2]);
      const s = !this.showLegs && IS_LEG_BONE[j] && !IS_LEG_BONE[PARENTS[j]] ? 1e-4 : 1;
      b.scale.set(s, s, s);
    }
    this.headMesh.visible = !this.firstPerson;
    bones[0].updateMatrixWorld(true);
    this.lastUpdateMs = performance.now() - t0;
    return true;
  }

  private disposeMeshes(): void {
    for (const m of this.meshes) { m.removeFromParent(); m.geometry.dispose(); }
    this.meshes = [];
    this.bones[0]?.removeFromParent();
    this.skeleton?.dispose();
  }

  /** The material belongs to the caller (it is shared with the skeletal avatar). */
  dispose(): void {
    this.disposeMeshes();
  }
}
