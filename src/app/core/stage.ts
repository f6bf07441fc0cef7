// The stage: the renderer, the scene and everything in it that is not an avatar — the room, the mirror,
// the boxing bag, the panel, the floating labels and the two controller models — plus the desktop's
// orbit camera. Built once per page; the modes and sinks only change what it shows.
//
// Adding a room prop: build it in room.ts, add it here with `addProp(real, reflected)` (the reflected
// copy goes under the mirror's reflecting parent, so it appears in the mirror in both eyes).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { BagSwing, buildBag, buildMirrorWall, buildRoomShell, Mirror } from '../room.ts';
import { Panel } from '../panel.ts';
import { LadderProp } from '../ladder.ts';
import { CanvasLabel } from '../label.ts';

export type Side = 'left' | 'right';
export const SIDES: readonly Side[] = ['left', 'right'];

const PANEL_POSE = { x: 0.95, y: 1.22, z: -0.5 } as const;
const CAMERA_HOME = { position: new THREE.Vector3(0.45, 1.9, 2.5), target: new THREE.Vector3(-0.1, 1.1, -0.8) };
export const MESSAGE_LABEL_HOME = new THREE.Vector3(0, 2.0, -1.6);

export interface ControllerView {
  group: THREE.Group;
  ray: THREE.Line;
  /** Ray pose this frame (world), valid when `hasRay`. */
  origin: THREE.Vector3;
  dir: THREE.Vector3;
  hasRay: boolean;
}

const _ndc = new THREE.Vector2();
const _raycaster = new THREE.Raycaster();

export class Stage {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly orbit: OrbitControls;
  readonly mirror: Mirror;
  readonly panel: Panel;
  /** The real bag and its reflection (they swing together). */
  readonly bags: THREE.Object3D[] = [];
  readonly bagSwing: BagSwing;
  /** The climbing ladder and its reflection (hidden unless the database has one; sinks/ladder.ts places it). */
  readonly ladder = new LadderProp();
  readonly controllers: Record<Side, ControllerView>;
  readonly debugLabel = new CanvasLabel({ widthM: 0.5, heightM: 0.17, font: 22 });
  readonly messageLabel = new CanvasLabel({ widthM: 0.9, heightM: 0.2, px: 800, font: 30, mono: false });

  constructor(private readonly container: HTMLElement, opts: { antialias: boolean; xr: boolean }) {
    const r = this.renderer = new THREE.WebGLRenderer({ antialias: opts.antialias, powerPreference: 'high-performance' });
    r.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    r.setSize(container.clientWidth || window.innerWidth, container.clientHeight || window.innerHeight);
    r.xr.enabled = opts.xr;
    r.xr.setReferenceSpaceType('local-floor');
    container.appendChild(r.domElement);

    this.scene.background = new THREE.Color(0x1d2129);
    this.camera = new THREE.PerspectiveCamera(60, window.innerWidth / window.innerHeight, 0.05, 60);
    this.orbit = new OrbitControls(this.camera, r.domElement);
    this.orbit.maxDistance = 4.5; this.orbit.minDistance = 0.6;
    this.orbit.maxPolarAngle = Math.PI * 0.55;
    this.orbit.enableDamping = true;
    this.homeCamera();

    // Lights: a hemisphere (the same for the room and its reflection) and a key light from above and behind.
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x5a4a3a, 2.0));
    const key = new THREE.DirectionalLight(0xffffff, 1.6);
    key.position.set(0.6, 3, 2);
    this.scene.add(key);

    // Room, mirror and bag; the mirror world gets the reflected copies.
    this.scene.add(buildRoomShell(), buildMirrorWall());
    this.mirror = new Mirror(this.scene);
    this.mirror.reflected.add(buildRoomShell());
    const bag = buildBag(), bagReflected = buildBag();
    this.addProp(bag, bagReflected);
    this.bags.push(bag, bagReflected);
    this.bagSwing = new BagSwing(this.bags);
    this.addProp(this.ladder.real, this.ladder.reflected);

    // Panel, labels.
    this.panel = new Panel(0.5);
    this.panel.mesh.position.set(PANEL_POSE.x, PANEL_POSE.y, PANEL_POSE.z);
    this.panel.mesh.rotation.y = Math.atan2(-PANEL_POSE.x, -PANEL_POSE.z);
    this.scene.add(this.panel.mesh);
    this.debugLabel.mesh.position.set(0, this.panel.heightM / 2 + 0.11, 0);
    this.panel.mesh.add(this.debugLabel.mesh);
    this.debugLabel.set('');
    this.messageLabel.mesh.position.copy(MESSAGE_LABEL_HOME);
    this.scene.add(this.messageLabel.mesh);
    this.messageLabel.set('');

    this.controllers = { left: this.makeController(0x4fd6ff), right: this.makeController(0xffd54f) };
    window.addEventListener('resize', () => this.onResize());
  }

  /** A prop in the room and its copy in the mirror world (pass null for a prop the mirror shouldn't show). */
  addProp(real: THREE.Object3D, reflected: THREE.Object3D | null): void {
    this.scene.add(real);
    if (reflected) this.mirror.reflected.add(reflected);
  }

  /** The desktop's starting view of the room. */
  homeCamera(): void {
    this.camera.position.copy(CAMERA_HOME.position);
    this.orbit.target.copy(CAMERA_HOME.target);
    this.camera.quaternion.identity();
    this.orbit.update();
  }

  render(): void { this.renderer.render(this.scene, this.camera); }

  /** The panel under a mouse position (CSS px), if any. */
  mouseHit(x: number, y: number) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    _ndc.set(((x - rect.left) / rect.width) * 2 - 1, -((y - rect.top) / rect.height) * 2 + 1);
    _raycaster.setFromCamera(_ndc, this.camera);
    return this.panel.hit(_raycaster.ray.origin, _raycaster.ray.direction);
  }

  private onResize(): void {
    if (this.renderer.xr.isPresenting) return;
    const w = this.container.clientWidth || window.innerWidth, h = this.container.clientHeight || window.innerHeight;
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.renderer.setSize(w, h);
  }

  private makeController(color: number): ControllerView {
    const group = new THREE.Group();
    const body = new THREE.Mesh(new THREE.BoxGeometry(0.03, 0.025, 0.07), new THREE.MeshLambertMaterial({ color: 0x4a4f5a }));
    body.position.z = 0.035;
    const tip = new THREE.Mesh(new THREE.SphereGeometry(0.012, 10, 8), new THREE.MeshBasicMaterial({ color }));
    const geo = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(0, 0, 0), new THREE.Vector3(0, 0, -1)]);
    const ray = new THREE.Line(geo, new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.8 }));
    ray.scale.z = 0.6;
    group.add(body, tip, ray);
    group.visible = false;
    group.matrixAutoUpdate = false;
    this.scene.add(group);
    return { group, ray, origin: new THREE.Vector3(), dir: new THREE.Vector3(0, 0, -1), hasRay: false };
  }

  // ---- test hooks ----

  /** Panel items with their world centres and (desktop camera) screen positions in CSS pixels. */
  panelItems() {
    const rect = this.renderer.domElement.getBoundingClientRect();
    return this.panel.items.filter((i) => i.id).map((i) => {
      const w = this.panel.itemWorld(i.id, new THREE.Vector3())!;
      const p = w.clone().project(this.camera);
      return {
        id: i.id, label: i.label, active: i.active, enabled: i.enabled,
        world: [w.x, w.y, w.z] as [number, number, number],
        screen: [rect.left + (p.x + 1) / 2 * rect.width, rect.top + (1 - p.y) / 2 * rect.height] as [number, number],
      };
    });
  }

  /** World position of (u, ½) within a panel item (for aiming at a slider position). */
  panelPoint(id: string, u: number): [number, number, number] | null {
    const w = this.panel.itemWorld(id, new THREE.Vector3(), u);
    return w ? [w.x, w.y, w.z] : null;
  }

  /** The mirror glass on screen, per eye in XR (left eye first) or for the desktop camera: CSS-pixel rects. */
  mirrorRects(): Array<{ x0: number; y0: number; x1: number; y1: number }> {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const xrCam = this.renderer.xr.isPresenting ? this.renderer.xr.getCamera() : null;
    const cams = xrCam && xrCam.cameras.length ? xrCam.cameras : [this.camera];
    const corners = this.mirror.corners();
    return cams.map((cam, i) => {
      const n = cams.length;
      let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
      for (const c of corners) {
        const p = c.clone().project(cam);
        const sx = rect.left + ((i + (p.x + 1) / 2) / n) * rect.width, sy = rect.top + (1 - p.y) / 2 * rect.height;
        x0 = Math.min(x0, sx); x1 = Math.max(x1, sx); y0 = Math.min(y0, sy); y1 = Math.max(y1, sy);
      }
      const lo = rect.left + (i / n) * rect.width, hi = rect.left + ((i + 1) / n) * rect.width;
      return { x0: Math.max(lo, x0), x1: Math.min(hi, x1), y0: Math.max(rect.top, y0), y1: Math.min(rect.bottom, y1) };
    });
  }
}
