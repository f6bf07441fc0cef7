// The paper's skeletal avatar (figures 2, 6, 9): a sphere per joint and a capsule per bone.
// One InstancedMesh for the joints and one for the bones, so an avatar is two draw calls; the
// mirror image is a second pair of InstancedMeshes with their own matrices (copied, 22 + 20 × 16
// floats) under a reflecting parent. Everything the per-frame update touches is allocated here,
// once: module-level scratch math objects, DynamicDrawUsage instance buffers.
import * as THREE from 'three';
import { J, JOINT_COUNT, LOWER_BODY, PARENTS } from '../engine/skeleton.ts';

/** Joint sphere radii, metres (a thin adult build; the skull is its own, larger sphere). */
const JOINT_RADIUS = new Float32Array(JOINT_COUNT).fill(0.035);
JOINT_RADIUS[J.hips] = 0.06; JOINT_RADIUS[J.spine] = 0.055; JOINT_RADIUS[J.chest] = 0.06;
JOINT_RADIUS[J.neck] = 0.035; JOINT_RADIUS[J.head] = 0.04;
JOINT_RADIUS[J.leftHand] = JOINT_RADIUS[J.rightHand] = 0.032;
JOINT_RADIUS[J.leftLowerArm] = JOINT_RADIUS[J.rightLowerArm] = 0.032;
JOINT_RADIUS[J.leftUpperLeg] = JOINT_RADIUS[J.rightUpperLeg] = 0.05;
JOINT_RADIUS[J.leftLowerLeg] = JOINT_RADIUS[J.rightLowerLeg] = 0.042;
JOINT_RADIUS[J.leftFoot] = JOINT_RADIUS[J.rightFoot] = 0.035;
JOINT_RADIUS[J.leftToes] = JOINT_RADIUS[J.rightToes] = 0.025;

/** Skull: a sphere above the head joint (the base of the skull), along neck → head. */
const SKULL_INDEX = JOINT_COUNT;
const SKULL_RADIUS = 0.1;
const SKULL_ABOVE_HEAD_JOINT = 0.085;
const JOINT_INSTANCES = JOINT_COUNT + 1;

/** Bones: one per joint that has a parent, child index = joint. */
const BONE_CHILD: number[] = [];
for (let j = 0; j < JOINT_COUNT; j++) if (PARENTS[j] >= 0) BONE_CHILD.push(j);
const BONE_COUNT = BONE_CHILD.length;
const BONE_RADIUS = new Float32Array(BONE_COUNT);
for (let b = 0; b < BONE_COUNT; b++) {
  const c = BONE_CHILD[b];
  BONE_RADIUS[b] = Math.min(JOINT_RADIUS[c], JOINT_RADIUS[PARENTS[c]]) * 0.8;
}
const IS_LEG = new Uint8Array(JOINT_COUNT);
for (const j of LOWER_BODY) if (j !== J.hips) IS_LEG[j] = 1;
/** Hidden from the wearer's own eyes in first person: they sit around the cameras. */
const IS_FIRST_PERSON_HIDDEN = new Uint8Array(JOINT_INSTANCES);
IS_FIRST_PERSON_HIDDEN[J.head] = 1; IS_FIRST_PERSON_HIDDEN[J.neck] = 1; IS_FIRST_PERSON_HIDDEN[SKULL_INDEX] = 1;

export const AVATAR_COLORS = { coolmoves: 0x2f74ff, ik: 0xf4f4f4 } as const;

// Shared geometry: a unit sphere and a unit-radius tapered tube spanning y ∈ [0, 1].
const sphereGeometry = new THREE.IcosahedronGeometry(1, 2);
const boneGeometry = new THREE.CylinderGeometry(0.85, 1, 1, 10, 1, true);
boneGeometry.translate(0, 0.5, 0);

// Scratch objects for the per-frame update (module-level: nothing is allocated per frame).
const _m = new THREE.Matrix4();
const _q = new THREE.Quaternion();
const _p = new THREE.Vector3();
const _s = new THREE.Vector3();
const _d = new THREE.Vector3();
const _up = new THREE.Vector3(0, 1, 0);
const _zero = new THREE.Matrix4().makeScale(0, 0, 0);

function makeInstanced(geometry: THREE.BufferGeometry, material: THREE.Material, count: number): THREE.InstancedMesh {
  const mesh = new THREE.InstancedMesh(geometry, material, count);
  mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  mesh.frustumCulled = false; // the bounding sphere would be recomputed each frame otherwise
  for (let i = 0; i < count; i++) mesh.setMatrixAt(i, _zero);
  return mesh;
}

export interface AvatarOptions {
  name: string;
  color: number;
}

/**
 * One skeletal avatar drawn from a POSE_FLOATS world-position array.
 * `group` goes into the scene; `mirrorGroup` goes under the mirror's reflecting parent.
 */
export class SkeletalAvatar {
  readonly group = new THREE.Group();
  readonly mirrorGroup = new THREE.Group();
  readonly joints: THREE.InstancedMesh;
  readonly bones: THREE.InstancedMesh;
  readonly mirrorJoints: THREE.InstancedMesh;
  readonly mirrorBones: THREE.InstancedMesh;
  readonly material: THREE.MeshLambertMaterial;
  /** The pose last drawn (world positions before the display offset), for tests and the relay. */
  readonly shown = new Float32Array(JOINT_COUNT * 3);
  showLegs = true;
  /** Hide the head, neck and skull in the direct view (the wearer's cameras sit inside them). */
  firstPerson = false;
  /** Added to every joint when drawing (e.g. the IK avatar stands beside the CoolMoves one). */
  readonly offset = new THREE.Vector3();
  /** Poses that contained a non-finite number and were therefore not drawn. */
  rejectedPoses = 0;

  constructor(opts: AvatarOptions) {
    this.material = new THREE.MeshLambertMaterial({ color: opts.color });
    this.joints = makeInstanced(sphereGeometry, this.material, JOINT_INSTANCES);
    this.bones = makeInstanced(boneGeometry, this.material, BONE_COUNT);
    this.mirrorJoints = makeInstanced(sphereGeometry, this.material, JOINT_INSTANCES);
    this.mirrorBones = makeInstanced(boneGeometry, this.material, BONE_COUNT);
    this.group.name = opts.name;
    this.mirrorGroup.name = `${opts.name} (mirror)`;
    this.group.add(this.joints, this.bones);
    this.mirrorGroup.add(this.mirrorJoints, this.mirrorBones);
  }

  set visible(v: boolean) { this.group.visible = v; this.mirrorGroup.visible = v; }
  get visible(): boolean { return this.group.visible; }

  /** Draws `pose` (POSE_FLOATS floats). Returns false (and draws nothing new) if it is not finite. */
  update(pose: Float32Array): boolean {
    for (let i = 0; i < pose.length; i++) {
      if (!Number.isFinite(pose[i])) { this.rejectedPoses++; return false; }
    }
    this.shown.set(pose);
    const ox = this.offset.x, oy = this.offset.y, oz = this.offset.z;
    const jm = this.joints, bm = this.bones;

    for (let j = 0; j < JOINT_COUNT; j++) {
      if (!this.showLegs && IS_LEG[j]) { jm.setMatrixAt(j, _zero); continue; }
      const r = JOINT_RADIUS[j];
      _m.makeScale(r, r, r).setPosition(pose[3 * j] + ox, pose[3 * j + 1] + oy, pose[3 * j + 2] + oz);
      jm.setMatrixAt(j, _m);
    }
    // Skull: above the head joint, along the neck → head direction (straight up if degenerate).
    const h = 3 * J.head, n = 3 * J.neck;
    _d.set(pose[h] - pose[n], pose[h + 1] - pose[n + 1], pose[h + 2] - pose[n + 2]);
    if (_d.lengthSq() < 1e-8) _d.copy(_up); else _d.normalize();
    _m.makeScale(SKULL_RADIUS, SKULL_RADIUS * 1.1, SKULL_RADIUS).setPosition(
      pose[h] + ox + _d.x * SKULL_ABOVE_HEAD_JOINT,
      pose[h + 1] + oy + _d.y * SKULL_ABOVE_HEAD_JOINT,
      pose[h + 2] + oz + _d.z * SKULL_ABOVE_HEAD_JOINT);
    jm.setMatrixAt(SKULL_INDEX, _m);

    for (let b = 0; b < BONE_COUNT; b++) {
      const c = BONE_CHILD[b], p = PARENTS[c];
      if (!this.showLegs && IS_LEG[c]) { bm.setMatrixAt(b, _zero); continue; }
      _p.set(pose[3 * p] + ox, pose[3 * p + 1] + oy, pose[3 * p + 2] + oz);
      _d.set(pose[3 * c] - pose[3 * p], pose[3 * c + 1] - pose[3 * p + 1], pose[3 * c + 2] - pose[3 * p + 2]);
      const len = _d.length();
      if (len < 1e-5) { bm.setMatrixAt(b, _zero); continue; }
      _d.multiplyScalar(1 / len);
      _q.setFromUnitVectors(_up, _d);
      const r = BONE_RADIUS[b];
      _s.set(r, len, r);
      _m.compose(_p, _q, _s);
      bm.setMatrixAt(b, _m);
    }

    // The mirror image gets everything (the wearer sees their own head in the mirror) …
    this.mirrorJoints.instanceMatrix.array.set(jm.instanceMatrix.array);
    this.mirrorBones.instanceMatrix.array.set(bm.instanceMatrix.array);
    this.mirrorJoints.instanceMatrix.needsUpdate = true;
    this.mirrorBones.instanceMatrix.needsUpdate = true;
    // … the direct view drops what would sit around the wearer's eyes.
    if (this.firstPerson) {
      for (let i = 0; i < JOINT_INSTANCES; i++) if (IS_FIRST_PERSON_HIDDEN[i]) jm.setMatrixAt(i, _zero);
      for (let b = 0; b < BONE_COUNT; b++) if (IS_FIRST_PERSON_HIDDEN[BONE_CHILD[b]]) bm.setMatrixAt(b, _zero);
    }
    jm.instanceMatrix.needsUpdate = true;
    bm.instanceMatrix.needsUpdate = true;
    return true;
  }

  dispose(): void {
    this.material.dispose();
    this.joints.dispose(); this.bones.dispose(); this.mirrorJoints.dispose(); this.mirrorBones.dispose();
  }
}

export const AVATAR_DRAW = { jointInstances: JOINT_INSTANCES, bones: BONE_COUNT } as const;
