// The room: a small gym with a mirror wall in front of the user (−Z) and a boxing bag.
//
// The mirror (DESIGN.md "The mirror"): instead of rendering a reflection texture (three's Reflector
// renders once with XR off, so it is wrong in a headset), everything that should appear in the
// mirror is drawn a second time under a parent whose matrix reflects across the mirror plane
// z = MIRROR_Z (a scale of −1 along the plane's normal). The mirror wall has a hole where the glass
// is, and the reflected room lies behind it, so through the hole each eye sees the reflected world
// with its own, correct perspective: the mirror is right in stereo for free. three.js flips the
// triangle winding by itself for a world matrix with a negative determinant
// (WebGLRenderer: frontFaceCW = matrixWorld.determinant() < 0), so the reflected meshes are not
// turned inside out. A slightly tinted, transparent pane sits in the hole to read as glass.
import * as THREE from 'three';

export const MIRROR_Z = -2.2;
export const MIRROR_RECT = { x0: -1.25, x1: 1.25, y0: 0.12, y1: 2.2 } as const;
export const ROOM = { x0: -3, x1: 3, z1: 3, height: 2.8 } as const;
export const BAG = { x: 0.6, z: -1.25, radius: 0.16, y0: 1.0, y1: 1.75, top: ROOM.height } as const;

const COLORS = { ceiling: 0x55585e, floor: 0x7a5f44, wall: 0xcdbfa6, wallDark: 0xa89a82, frame: 0x2b2b2b, bag: 0xa8322c, blank: 0xb9ab92, line: 0x9a8c74 };

const sharedMaterials = {
  floor: new THREE.MeshLambertMaterial({ color: COLORS.floor }),
  ceiling: new THREE.MeshBasicMaterial({ color: COLORS.ceiling }),
  wall: new THREE.MeshLambertMaterial({ color: COLORS.wall }),
  wallDark: new THREE.MeshLambertMaterial({ color: COLORS.wallDark }),
  frame: new THREE.MeshLambertMaterial({ color: COLORS.frame }),
  bag: new THREE.MeshLambertMaterial({ color: COLORS.bag }),
  line: new THREE.MeshLambertMaterial({ color: COLORS.line }),
};

function box(w: number, h: number, d: number, mat: THREE.Material, x: number, y: number, z: number): THREE.Mesh {
  const m = new THREE.Mesh(new THREE.BoxGeometry(w, h, d), mat);
  m.position.set(x, y, z);
  return m;
}

/**
 * The room without the mirror wall: floor, the three other walls and a few floor lines that make
 * the reflection easy to read. Built twice: once real, once under the mirror's reflecting parent.
 */
export function buildRoomShell(): THREE.Group {
  const g = new THREE.Group();
  const depth = ROOM.z1 - MIRROR_Z;
  const zc = (ROOM.z1 + MIRROR_Z) / 2;
  const width = ROOM.x1 - ROOM.x0;
  g.add(box(width, 0.02, depth, sharedMaterials.floor, 0, -0.01, zc));
  // Floor lines (a boxing ring's worth of tape), so the reflected floor shows depth.
  for (const x of [-1.5, 0, 1.5]) g.add(box(0.03, 0.004, depth, sharedMaterials.line, x, 0.002, zc));
  for (const z of [-1.5, 0, 1.5]) g.add(box(width, 0.004, 0.03, sharedMaterials.line, 0, 0.002, z));
  g.add(box(0.1, ROOM.height, depth, sharedMaterials.wall, ROOM.x0 - 0.05, ROOM.height / 2, zc));
  g.add(box(0.1, ROOM.height, depth, sharedMaterials.wall, ROOM.x1 + 0.05, ROOM.height / 2, zc));
  g.add(box(width + 0.2, ROOM.height, 0.1, sharedMaterials.wallDark, 0, ROOM.height / 2, ROOM.z1 + 0.05));
  g.add(box(width + 0.2, 0.05, depth, sharedMaterials.ceiling, 0, ROOM.height + 0.025, zc));
  return g;
}

/** The wall the mirror hangs on, with a hole for the glass (four boxes around it) and the frame. */
export function buildMirrorWall(): THREE.Group {
  const g = new THREE.Group();
  const t = 0.1, z = MIRROR_Z - t / 2;
  const { x0, x1, y0, y1 } = MIRROR_RECT;
  const H = ROOM.height;
  g.add(box(x0 - (ROOM.x0 - 0.1), H, t, sharedMaterials.wall, (x0 + ROOM.x0 - 0.1) / 2, H / 2, z));
  g.add(box(ROOM.x1 + 0.1 - x1, H, t, sharedMaterials.wall, (x1 + ROOM.x1 + 0.1) / 2, H / 2, z));
  g.add(box(x1 - x0, y0, t, sharedMaterials.wall, (x0 + x1) / 2, y0 / 2, z));
  g.add(box(x1 - x0, H - y1, t, sharedMaterials.wall, (x0 + x1) / 2, (H + y1) / 2, z));
  // Frame: four thin bars just in front of the wall.
  const f = 0.04, fz = MIRROR_Z + 0.015;
  g.add(box(x1 - x0 + 2 * f, f, 0.03, sharedMaterials.frame, (x0 + x1) / 2, y0 - f / 2, fz));
  g.add(box(x1 - x0 + 2 * f, f, 0.03, sharedMaterials.frame, (x0 + x1) / 2, y1 + f / 2, fz));
  g.add(box(f, y1 - y0, 0.03, sharedMaterials.frame, x0 - f / 2, (y0 + y1) / 2, fz));
  g.add(box(f, y1 - y0, 0.03, sharedMaterials.frame, x1 + f / 2, (y0 + y1) / 2, fz));
  return g;
}

/** A hanging boxing bag. */
export function buildBag(): THREE.Group {
  const g = new THREE.Group();
  const h = BAG.y1 - BAG.y0;
  const body = new THREE.Mesh(new THREE.CylinderGeometry(BAG.radius, BAG.radius, h, 20), sharedMaterials.bag);
  body.position.y = -(BAG.top - BAG.y1) - h / 2;
  const rope = new THREE.Mesh(new THREE.CylinderGeometry(0.008, 0.008, BAG.top - BAG.y1, 6), sharedMaterials.frame);
  rope.position.y = -(BAG.top - BAG.y1) / 2;
  g.add(body, rope);
  g.position.set(BAG.x, BAG.top, BAG.z); // pivot at the ceiling, so it can swing
  return g;
}

/** Reflection across the plane z = zPlane. */
export function reflectionMatrix(zPlane: number, out = new THREE.Matrix4()): THREE.Matrix4 {
  return out.set(
    1, 0, 0, 0,
    0, 1, 0, 0,
    0, 0, -1, 2 * zPlane,
    0, 0, 0, 1,
  );
}

/**
 * The mirror: the reflecting parent (add reflected copies to `reflected`), the glass pane and the
 * blank panel that fills the hole when the mirror is switched off.
 */
export class Mirror {
  readonly reflected = new THREE.Group();
  readonly pane: THREE.Mesh;
  readonly blank: THREE.Mesh;
  private on = true;

  constructor(scene: THREE.Object3D) {
    this.reflected.name = 'mirror world';
    this.reflected.matrixAutoUpdate = false;
    reflectionMatrix(MIRROR_Z, this.reflected.matrix);
    this.reflected.matrixWorldNeedsUpdate = true;
    const { x0, x1, y0, y1 } = MIRROR_RECT;
    const glass = new THREE.PlaneGeometry(x1 - x0, y1 - y0);
    this.pane = new THREE.Mesh(glass, new THREE.MeshBasicMaterial({
      color: 0x9fb3aa, transparent: true, opacity: 0.1, depthWrite: false,
    }));
    this.pane.position.set((x0 + x1) / 2, (y0 + y1) / 2, MIRROR_Z + 0.002);
    this.pane.renderOrder = 10;
    this.blank = new THREE.Mesh(glass, new THREE.MeshLambertMaterial({ color: COLORS.blank }));
    this.blank.position.set((x0 + x1) / 2, (y0 + y1) / 2, MIRROR_Z);
    this.blank.visible = false;
    scene.add(this.reflected, this.pane, this.blank);
  }

  get enabled(): boolean { return this.on; }
  set enabled(v: boolean) {
    this.on = v;
    this.reflected.visible = v;
    this.pane.visible = v;
    this.blank.visible = !v;
  }

  /** World corners of the glass (for tests: where on screen the mirror is). */
  corners(): THREE.Vector3[] {
    const { x0, x1, y0, y1 } = MIRROR_RECT;
    return [new THREE.Vector3(x0, y0, MIRROR_Z), new THREE.Vector3(x1, y0, MIRROR_Z),
      new THREE.Vector3(x1, y1, MIRROR_Z), new THREE.Vector3(x0, y1, MIRROR_Z)];
  }
}

/**
 * A bag that swings when a hand goes into it fast (a damped pendulum about the ceiling mount).
 * The real bag and its reflection share the swing.
 */
export class BagSwing {
  private ax = 0; private az = 0; private vx = 0; private vz = 0;
  constructor(private readonly bags: THREE.Object3D[]) {}
  /** Push the bag with a hand at (x, y, z) moving with velocity (vx, vz) m/s (called per frame). */
  hit(x: number, y: number, z: number, vx: number, vz: number): void {
    if (y < BAG.y0 || y > BAG.y1) return;
    const L = BAG.top - y;
    const cx = BAG.x + Math.sin(this.az) * L, cz = BAG.z - Math.sin(this.ax) * L;
    const dx = cx - x, dz = cz - z;
    if (dx * dx + dz * dz > (BAG.radius + 0.04) ** 2) return;
    if (dx * vx + dz * vz <= 0) return; // moving away from the bag's centre
    const c = 0.12 / L;
    this.vz += vx * c; this.vx -= vz * c;
  }
  step(dt: number): void {
    if (dt <= 0 || dt > 0.1) return;
    const g = 9.81 / 1.6, damp = 1.2;
    this.vx += (-g * Math.sin(this.ax) - damp * this.vx) * dt;
    this.vz += (-g * Math.sin(this.az) - damp * this.vz) * dt;
    this.ax += this.vx * dt; this.az += this.vz * dt;
    for (const b of this.bags) { b.rotation.x = this.ax; b.rotation.z = this.az; }
  }
}
