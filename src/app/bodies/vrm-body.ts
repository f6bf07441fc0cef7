// A VRM avatar (0.x or 1.0, loaded by @pixiv/three-vrm) driven by the engine's pose through its normalized
// humanoid bones. The rotations come from the engine's rotation solver on the VRM's own rest skeleton, with
// the arms re-fitted to the VRM's arm lengths so its wrists reach the controllers (src/engine/rig/fit.ts).
// Size: scaled uniformly so its head joint stands at the user's; legs stretched to the user's calibrated
// leg length when the model's proportions differ by more than LEG_TOLERANCE (cool_loops' legs are 67% of
// its height, a person's 53%). First person: three-vrm's annotations (a headless copy for "auto") pick
// what the direct view shows; the mirror copies show the third-person set. The copies are SkinnedMeshes on
// the VRM's own skeletons (detached bind mode, bind matrix = the source's), so three.js skins each skeleton
// once per frame for the direct and the reflected draw. Spring bones run in vrm.update().
import * as THREE from 'three';
import type { VRM, VRMHumanBoneName } from '@pixiv/three-vrm';
import { VRMFirstPerson } from '@pixiv/three-vrm';
import { J, JOINT_COUNT, JOINT_NAMES, PARENTS, POSE_FLOATS } from '../../engine/skeleton.ts';
import { PROPORTIONS } from '../../engine/ik/proportions.ts';
import { ROTATION_FLOATS } from '../../engine/rig/rotations.ts';
import { RigFit } from '../../engine/rig/fit.ts';
import type { AvatarBody } from './body.ts';

/** Leg length ratio (user / scaled model) beyond which the legs are stretched to the user's. */
export const LEG_TOLERANCE = 0.08;

const LEG_ROOTS = [J.leftUpperLeg, J.rightUpperLeg];
const FP = 1 << VRMFirstPerson.DEFAULT_FIRSTPERSON_ONLY_LAYER, TP = 1 << VRMFirstPerson.DEFAULT_THIRDPERSON_ONLY_LAYER;

const _v = new THREE.Vector3();
const _q = new THREE.Quaternion();
const _qa = new THREE.Quaternion();

export class VrmBody implements AvatarBody {
  readonly group = new THREE.Group();
  readonly mirrorGroup = new THREE.Group();
  readonly offset = new THREE.Vector3();
  readonly shown = new Float32Array(POSE_FLOATS);
  showLegs = true;
  firstPerson = false;
  rejectedPoses = 0;
  /** Time of the last update() on the CPU: rotations, fit, bones, spring bones (vrm.update), ms. */
  lastUpdateMs = 0;
  /** The VRM's version ('0' or '1'), its title and the uniform scale and leg stretch in use. */
  readonly metaVersion: string;
  scale = 1;
  legStretch = 1;

  /** Per canonical joint: the normalized bone (null when the VRM lacks it) and its nearest present ancestor. */
  private readonly nodes: (THREE.Object3D | null)[] = [];
  private readonly presentParent = new Int8Array(JOINT_COUNT);
  private readonly modelRest = new Float64Array(POSE_FLOATS); // rest joints, model frame, model units
  private readonly hipsRest = new THREE.Vector3();
  private fit!: RigFit;
  private readonly rot = new Float64Array(ROTATION_FLOATS);
  private readonly fpMeshes: THREE.Object3D[] = [];
  private readonly tpMeshes: THREE.Object3D[] = [];
  private readonly plainMirrors: [THREE.Object3D, THREE.Mesh][] = [];
  private readonly legRawRest: [THREE.Object3D, THREE.Vector3][] = [];
  private lastTime = -1;
  /** VRM 1.0 faces +Z: turned half a turn to face −Z like the canonical skeleton (VRM 0.x already does). */
  private readonly flip: boolean;

  constructor(readonly vrm: VRM, readonly label: string, height: number) {
    this.metaVersion = vrm.meta.metaVersion;
    this.flip = this.metaVersion !== '0';
    this.group.name = `${label} (VRM)`;
    this.mirrorGroup.name = `${label} (VRM mirror)`;
    const scene = vrm.scene;
    scene.traverse((o) => { o.frustumCulled = false; });
    this.group.add(scene);
    this.readSkeleton();
    this.setupFirstPerson();
    this.setHeight(height);
  }

  set visible(v: boolean) { this.group.visible = v; this.mirrorGroup.visible = v; }
  get visible(): boolean { return this.group.visible; }

  /** Wrist (hand bone) world positions, for tests: [lx, ly, lz, rx, ry, rz]. */
  wristPositions(out: number[] = []): number[] {
    for (const [i, name] of (['leftHand', 'rightHand'] as const).entries()) {
      const n = this.vrm.humanoid.getRawBoneNode(name);
      if (n) { n.getWorldPosition(_v); out[3 * i] = _v.x; out[3 * i + 1] = _v.y; out[3 * i + 2] = _v.z; }
    }
    return out;
  }

  /** The distinct skeletons three.js updates per frame for this avatar (direct and mirror draws share them). */
  skeletons(): THREE.Skeleton[] {
    const set = new Set<THREE.Skeleton>();
    this.vrm.scene.traverse((o) => { const m = o as THREE.SkinnedMesh; if (m.isSkinnedMesh && m.visible) set.add(m.skeleton); });
    for (const o of this.mirrorGroup.children) { const m = o as THREE.SkinnedMesh; if (m.isSkinnedMesh) set.add(m.skeleton); }
    return [...set];
  }

  /**
   * What the direct view draws (for the first-person test): the third-person-only meshes (with the head),
   * the first-person-only ones (three-vrm's headless copies), and how many copies the mirror draws.
   */
  firstPersonState(): { thirdPersonShown: number; firstPersonShown: number; thirdPersonMeshes: number; mirrorCopies: number } {
    return {
      thirdPersonShown: this.tpMeshes.filter((m) => m.visible).length,
      firstPersonShown: this.fpMeshes.filter((m) => m.visible).length,
      thirdPersonMeshes: this.tpMeshes.length,
      mirrorCopies: this.mirrorGroup.children.length,
    };
  }

  private readSkeleton(): void {
    const h = this.vrm.humanoid;
    const scene = this.vrm.scene;
    scene.updateMatrixWorld(true);
    for (let j = 0; j < JOINT_COUNT; j++) {
      const raw = h.getRawBoneNode(JOINT_NAMES[j] as VRMHumanBoneName);
      this.nodes.push(h.getNormalizedBoneNode(JOINT_NAMES[j] as VRMHumanBoneName));
      if (raw) {
        raw.getWorldPosition(_v);
        this.modelRest[3 * j] = _v.x; this.modelRest[3 * j + 1] = _v.y; this.modelRest[3 * j + 2] = _v.z;
      } else this.modelRest[3 * j] = NaN;
    }
    for (let j = 0; j < JOINT_COUNT; j++) {
      let p = PARENTS[j];
      while (p >= 0 && !this.nodes[p]) p = PARENTS[p];
      this.presentParent[j] = p;
    }
    // Rest positions for bones the model does not have (VRM 1.0 makes chest, neck, shoulders, toes optional).
    const r = this.modelRest, get = (j: number) => [r[3 * j], r[3 * j + 1], r[3 * j + 2]];
    const put = (j: number, v: number[]) => { r[3 * j] = v[0]; r[3 * j + 1] = v[1]; r[3 * j + 2] = v[2]; };
    const lerp = (a: number[], b: number[], t: number) => a.map((x, i) => x + (b[i] - x) * t);
    if (Number.isNaN(r[3 * J.chest])) put(J.chest, lerp(get(J.spine), get(J.head), 0.4));
    if (Number.isNaN(r[3 * J.neck])) put(J.neck, lerp(get(J.chest), get(J.head), 0.6));
    for (const [sh, ua] of [[J.leftShoulder, J.leftUpperArm], [J.rightShoulder, J.rightUpperArm]]) {
      if (Number.isNaN(r[3 * sh])) put(sh, lerp(get(J.chest), get(ua), 0.5).map((x, i) => (i === 1 ? get(ua)[1] : x)));
    }
    for (const [ft, to] of [[J.leftFoot, J.leftToes], [J.rightFoot, J.rightToes]]) {
      if (Number.isNaN(r[3 * to])) {
        const f = get(ft), lenScale = get(J.head)[1] - f[1];
        // VRM 0.x and 1.0 differ in facing; toes point forward in the model's own frame.
        put(to, [f[0], f[1] * 0.3, f[2] + (this.flip ? 1 : -1) * 0.09 * lenScale]);
      }
    }
    this.hipsRest.set(r[0], r[1], r[2]);
    for (const j of LEG_ROOTS) {
      for (const name of [j === J.leftUpperLeg ? 'leftLowerLeg' : 'rightLowerLeg', j === J.leftUpperLeg ? 'leftFoot' : 'rightFoot'] as const) {
        const n = h.getRawBoneNode(name);
        if (n) this.legRawRest.push([n, n.position.clone()]);
      }
    }
  }

  /**
   * First person: setup() sorts the meshes onto layers (firstPersonOnly, thirdPersonOnly, both, and a headless
   * copy for "auto"); here they all go back to the default layer and the sets are shown by visibility, so
   * neither the XR cameras nor the desktop camera need layer masks. The headless copies get the source's
   * skeleton (three-vrm gives them a new one, which three.js would skin a second time).
   */
  private setupFirstPerson(): void {
    const scene = this.vrm.scene;
    this.vrm.firstPerson?.setup();
    const meshes: THREE.Mesh[] = [];
    scene.traverse((o) => { if ((o as THREE.Mesh).isMesh) meshes.push(o as THREE.Mesh); });
    const byName = new Map(meshes.map((m) => [m.name, m]));
    for (const m of meshes) {
      const mask = m.layers.mask;
      const both = (mask & 1) !== 0 || (mask & FP && mask & TP) !== 0;
      if (!both && mask & FP) {
        this.fpMeshes.push(m);
        const src = byName.get(m.name.replace(/\(erase\)$/, ''));
        if ((m as THREE.SkinnedMesh).isSkinnedMesh && src && (src as THREE.SkinnedMesh).isSkinnedMesh) {
          (m as THREE.SkinnedMesh).skeleton = (src as THREE.SkinnedMesh).skeleton;
        }
      } else if (!both && mask & TP) this.tpMeshes.push(m);
      m.layers.set(0);
      if (both || (mask & TP && !(mask & FP))) this.addMirrorCopy(m);
    }
  }

  private addMirrorCopy(src: THREE.Mesh): void {
    if ((src as THREE.SkinnedMesh).isSkinnedMesh) {
      const s = src as THREE.SkinnedMesh;
      const m = new THREE.SkinnedMesh(s.geometry, s.material);
      m.name = `${s.name} (mirror)`;
      m.bind(s.skeleton, s.bindMatrix);
      m.bindMode = THREE.DetachedBindMode;
      // vertex = modelMatrix · bindMatrix⁻¹ · Σ w · bone · bindMatrix · p: with modelMatrix = mirror · bindMatrix
      // this is the source's world vertex, reflected.
      m.matrixAutoUpdate = false;
      m.matrix.copy(s.bindMatrix);
      m.frustumCulled = false;
      m.onBeforeRender = s.onBeforeRender;
      this.mirrorGroup.add(m);
    } else {
      const m = new THREE.Mesh(src.geometry, src.material);
      m.matrixAutoUpdate = false;
      m.frustumCulled = false;
      this.plainMirrors.push([src, m]);
      this.mirrorGroup.add(m);
    }
  }

  /** Scale to a user height; stretch the legs when the model's differ from the calibrated proportion. */
  setHeight(height: number): void {
    const r = this.modelRest;
    // The canonical head joint (base of the skull) stands at PROPORTIONS.head of the height.
    const headY = r[3 * J.head + 1];
    this.scale = headY > 0 ? (PROPORTIONS.head[1] * height) / headY : 1;
    const legModel = 0.5 * (r[3 * J.leftUpperLeg + 1] + r[3 * J.rightUpperLeg + 1]) * this.scale;
    const legUser = PROPORTIONS.leftUpperLeg[1] * height;
    const k = legModel > 0 ? legUser / legModel : 1;
    this.legStretch = Math.abs(k - 1) > LEG_TOLERANCE ? k : 1;
    for (const [n, p] of this.legRawRest) n.position.copy(p).multiplyScalar(this.legStretch);
    // The fit's rest skeleton: canonical frame (−Z facing), metres at the drawn size, legs stretched.
    const rest = new Float64Array(POSE_FLOATS);
    for (let j = 0; j < JOINT_COUNT; j++) {
      let x = r[3 * j] - r[0], y = r[3 * j + 1] - r[1], z = r[3 * j + 2] - r[2];
      if (this.flip) { x = -x; z = -z; }
      rest[3 * j] = x * this.scale; rest[3 * j + 1] = y * this.scale; rest[3 * j + 2] = z * this.scale;
    }
    // Leg joints below the hip joints move with the stretch.
    for (const [ul, ll, ft, to] of [[J.leftUpperLeg, J.leftLowerLeg, J.leftFoot, J.leftToes], [J.rightUpperLeg, J.rightLowerLeg, J.rightFoot, J.rightToes]]) {
      for (const j of [ll, ft, to]) for (let c = 0; c < 3; c++) rest[3 * j + c] = rest[3 * ul + c] + (rest[3 * j + c] - rest[3 * ul + c]) * this.legStretch;
    }
    this.fit = new RigFit(rest);
    this.vrm.scene.scale.setScalar(this.scale);
    this.vrm.scene.rotation.set(0, this.flip ? Math.PI : 0, 0);
  }

  update(pose: Float32Array, input: Float64Array | null): boolean {
    const t0 = performance.now();
    if (!this.fit.solve(pose, input, this.rot)) { this.rejectedPoses++; return false; }
    this.shown.set(pose);
    const g = this.fit.global;
    for (let j = 0; j < JOINT_COUNT; j++) {
      const node = this.nodes[j];
      if (!node) continue;
      const a = this.presentParent[j];
      _q.set(g[4 * j], g[4 * j + 1], g[4 * j + 2], g[4 * j + 3]);
      if (a >= 0) { _qa.set(g[4 * a], g[4 * a + 1], g[4 * a + 2], g[4 * a + 3]).invert(); _q.premultiply(_qa); }
      if (this.flip) { _q.x = -_q.x; _q.z = -_q.z; }
      node.quaternion.copy(_q);
    }
    const legsHidden = !this.showLegs;
    for (const j of LEG_ROOTS) {
      const raw = this.vrm.humanoid.getRawBoneNode(JOINT_NAMES[j] as VRMHumanBoneName);
      raw?.scale.setScalar(legsHidden ? 1e-4 : 1);
    }
    // Hips onto the pose's hips (the scene carries scale and facing; the hips bone stays at its rest).
    const s = this.vrm.scene;
    _v.copy(this.hipsRest).multiplyScalar(this.scale);
    if (this.flip) { _v.x = -_v.x; _v.z = -_v.z; }
    s.position.set(pose[0] - _v.x + this.offset.x, pose[1] - _v.y + this.offset.y, pose[2] - _v.z + this.offset.z);
    const now = performance.now() / 1000;
    const dt = this.lastTime < 0 ? 1 / 60 : Math.min(0.1, Math.max(0, now - this.lastTime));
    this.lastTime = now;
    this.vrm.humanoid.update();
    s.updateMatrixWorld(true);
    this.vrm.update(dt);
    for (const m of this.fpMeshes) m.visible = this.firstPerson;
    for (const m of this.tpMeshes) m.visible = !this.firstPerson;
    for (const [src, m] of this.plainMirrors) m.matrix.copy(src.matrixWorld);
    this.lastUpdateMs = performance.now() - t0;
    return true;
  }

  dispose(): void {
    this.group.remove(this.vrm.scene);
    this.vrm.scene.traverse((o) => {
      const m = o as THREE.Mesh;
      if (m.isMesh) {
        m.geometry.dispose();
        for (const mat of Array.isArray(m.material) ? m.material : [m.material]) mat.dispose();
      }
    });
  }
}
