// The ladder in the room when the activity is climbing. Its geometry is not made up: the ingest measures
// it from the climbers' own feet and hands (ingest/ladder.py) and writes it into index.json (one ladder
// for a user) and META.ladder (each captured clip's own ladder, in that clip's world).
//
// Ladder frame: the foot of the rails at the origin, the climber on the +Z side facing −Z, the rails
// leaning away from them (−Z) by `lean` metres per metre of height; rung tops at firstRung + n·spacing
// (a foot rests on a rung's top).
//
// Where it stands:
//   - a user (headset): in front of where their head was when the ladder appeared, towards the mirror
//     (−Z), at the climbers' distance scaled by the user's height over the climbers' (a taller user
//     reaches further, so the hands meet the rungs where a climber's would). Rung heights and spacing
//     stay the data's (a real ladder's rungs do not scale with whoever climbs it);
//   - the desktop replay: exactly where the replayed clip's own ladder was, moved with the replay's
//     re-centring, so the replayed climber's feet land on its rungs.
// The mirror shows it because it is built twice, the copy under the mirror's reflecting parent.
import * as THREE from 'three';

/** index.json's `ladder` (docs/motiondb-format.md): metres; lean in metres of run per metre of height. */
export interface LadderSpec {
  spacing: number;
  firstRung: number;
  distance: number;
  lean: number;
  width: number;
  wristInFront: number;
  referenceHeight: number;
}

/** One clip's ladder in that clip's world (META.ladder.clips[]). */
export interface ClipLadder {
  clip: number;
  base: [number, number];
  dir: [number, number];
  lean: number;
  width: number;
  rungTops: number[];
}

/** Where the ladder's foot stands and which way the climber faces it (yaw: 0 faces −Z, as the head's). */
export interface LadderPlacement { x: number; z: number; yaw: number }

/** The rails' height: the top rung stays under it, the room's ceiling (2.8 m) above it. */
export const LADDER_TOP = 2.45;
export const LADDER_COLOR = 0x33c24d;

const fin = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);

/** index.json's ladder, checked; null when absent or not a usable ladder. */
export function parseLadder(x: unknown): LadderSpec | null {
  if (!x || typeof x !== 'object') return null;
  const o = x as Record<string, unknown>;
  const keys = ['spacing', 'firstRung', 'distance', 'lean', 'width', 'wristInFront', 'referenceHeight'] as const;
  if (!keys.every((k) => fin(o[k]))) return null;
  const s = Object.fromEntries(keys.map((k) => [k, o[k] as number])) as unknown as LadderSpec;
  if (!(s.spacing > 0.1 && s.spacing < 1 && s.firstRung > 0 && s.width > 0 && s.referenceHeight > 0)) return null;
  return s;
}

/** META.ladder.clips, the entries that are whole. */
export function parseClipLadders(meta: unknown): ClipLadder[] {
  const clips = (meta as { ladder?: { clips?: unknown } } | null)?.ladder?.clips;
  if (!Array.isArray(clips)) return [];
  return clips.filter((c): c is ClipLadder => !!c && Number.isInteger(c.clip) && Array.isArray(c.base) && c.base.length === 2 &&
    c.base.every(fin) && Array.isArray(c.dir) && c.dir.length === 2 && c.dir.every(fin) && fin(c.lean) && fin(c.width) &&
    Array.isArray(c.rungTops) && c.rungTops.every(fin));
}

/** A clip's own lattice: the shared spacing through the rungs it stood on (their mean offset from it). */
export function ownFirstRung(tops: readonly number[], spec: Pick<LadderSpec, 'spacing' | 'firstRung'>): number {
  if (!tops.length) return spec.firstRung;
  let s = 0;
  for (const t of tops) s += t - Math.round((t - tops[0]) / spec.spacing) * spec.spacing;
  return s / tops.length;
}

/** Rung tops from the first rung, every `spacing`, below the rails' top. */
export function rungTops(spec: Pick<LadderSpec, 'spacing' | 'firstRung'>, top = LADDER_TOP): number[] {
  const out: number[] = [];
  for (let h = spec.firstRung; h <= top - 0.1 + 1e-9; h += spec.spacing) out.push(h);
  return out;
}

/** Yaw (about +Y) that turns the ladder frame's −Z onto the horizontal direction (dx, dz). */
export function yawOf(dx: number, dz: number): number { return Math.atan2(-dx, -dz); }

/** A user's ladder: in front of their head (x, z) towards −Z, at the climbers' distance scaled to their height. */
export function userPlacement(spec: LadderSpec, headX: number, headZ: number, userHeight: number): LadderPlacement {
  const k = userHeight > 0 ? userHeight / spec.referenceHeight : 1;
  return { x: headX, z: headZ - spec.distance * k, yaw: 0 };
}

/** A replayed clip's own ladder, moved by the replay's re-centring offset (what the replay subtracts). */
export function replayPlacement(c: ClipLadder, centreX: number, centreZ: number): LadderPlacement {
  return { x: c.base[0] - centreX, z: c.base[1] - centreZ, yaw: yawOf(c.dir[0], c.dir[1]) };
}

/** World position of a point (across, height) on the ladder's rung plane. */
export function ladderPoint(p: LadderPlacement, lean: number, across: number, height: number, out: THREE.Vector3): THREE.Vector3 {
  out.set(across, height, -lean * height).applyAxisAngle(_up, p.yaw);
  return out.set(out.x + p.x, out.y, out.z + p.z);
}
const _up = new THREE.Vector3(0, 1, 0);

/** The rails and rungs in the ladder frame. */
function buildLadderMesh(spec: Pick<LadderSpec, 'spacing' | 'firstRung' | 'lean' | 'width'>, mat: THREE.Material): THREE.Group {
  const g = new THREE.Group();
  g.name = 'ladder';
  const tilt = Math.atan(spec.lean), railLen = LADDER_TOP / Math.cos(tilt);
  for (const side of [-1, 1]) {
    const rail = new THREE.Mesh(new THREE.BoxGeometry(0.045, railLen, 0.03), mat);
    rail.position.set(side * spec.width / 2, LADDER_TOP / 2, -spec.lean * LADDER_TOP / 2);
    rail.rotation.x = -tilt;
    g.add(rail);
  }
  const rungGeo = new THREE.CylinderGeometry(0.015, 0.015, spec.width, 10);
  rungGeo.rotateZ(Math.PI / 2);
  for (const top of rungTops(spec)) {
    const rung = new THREE.Mesh(rungGeo, mat);
    const y = top - 0.015; // the foot rests on the rung's top
    rung.position.set(0, y, -spec.lean * y);
    g.add(rung);
  }
  return g;
}

/** The ladder and its mirror copy: shown for a database with a ladder, placed per frame by the caller. */
export class LadderProp {
  readonly real = new THREE.Group();
  readonly reflected = new THREE.Group();
  spec: LadderSpec | null = null;
  private readonly mat = new THREE.MeshLambertMaterial({ color: LADDER_COLOR });
  private key = '';
  private built = { spacing: 0, firstRung: 0, lean: 0, width: 0 };

  constructor() { this.real.name = 'ladder (room)'; this.reflected.name = 'ladder (mirror)'; this.show(null); }

  get visible(): boolean { return this.real.visible; }

  /** Builds the ladder for `spec` (null hides it); `own` is a clip's own lean and width (the replay). */
  show(spec: LadderSpec | null, own?: Pick<ClipLadder, 'lean' | 'width' | 'rungTops'>): void {
    this.spec = spec;
    this.real.visible = this.reflected.visible = spec !== null;
    if (!spec) return;
    const shape = {
      spacing: spec.spacing, firstRung: own ? ownFirstRung(own.rungTops, spec) : spec.firstRung,
      lean: own?.lean ?? spec.lean, width: own?.width ?? spec.width,
    };
    const key = JSON.stringify(shape);
    if (key === this.key) return;
    this.key = key;
    this.built = shape;
    for (const g of [this.real, this.reflected]) {
      g.clear();
      g.add(buildLadderMesh(shape, this.mat));
    }
  }

  /** The rungs, lean and width the ladder was last built with (a clip's own in the replay). */
  get shape(): { spacing: number; firstRung: number; lean: number; width: number } { return this.built; }

  place(p: LadderPlacement): void {
    for (const g of [this.real, this.reflected]) { g.position.set(p.x, 0, p.z); g.rotation.set(0, p.yaw, 0); }
  }
}
