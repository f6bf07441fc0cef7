// The in-headset panel: a CanvasTexture on a plane, used with the controllers' rays (and a mouse on
// the desktop). The canvas is redrawn only when something on it changes (a setting, the engine's
// status, a hover), never every frame. Hits are a ray–plane intersection in the panel's local frame
// turned into canvas pixels, tested against the item rectangles of the last layout.
import * as THREE from 'three';
import type { DbEntry, Settings } from './settings.ts';
import { attributionLine, AUTO, needsAttribution, SLIDERS, type SliderId } from './settings.ts';

export type PanelHand = 'left' | 'right' | 'mouse';

export interface PanelItem {
  id: string;
  label: string;
  /** Canvas pixels. */
  x: number; y: number; w: number; h: number;
  kind: 'button' | 'slider';
  active: boolean;
  enabled: boolean;
}

export interface StatusLine { text: string; tone: 'ok' | 'info' | 'warn' | 'error' }

/**
 * A row of buttons a mode adds below the built-in controls (e.g. the relay's Share button, a Record
 * button): a caption and its buttons. Their ids reach the mode's activate() like every other item.
 */
export interface PanelRow {
  label: string;
  items: Array<{ id: string; label: string; active?: boolean; enabled?: boolean }>;
}

export interface PanelView {
  settings: Settings;
  databases: DbEntry[];
  /** The modes' own rows, after Calibrate. */
  rows?: PanelRow[];
}

/**
 * Content that replaces the built-in controls (the study mode's screens): its own items and drawing on the
 * same canvas, so the rays, hover, select and the tests' panelPoint() work unchanged.
 */
export interface PanelContent {
  layout(): PanelItem[];
  draw(ctx: CanvasRenderingContext2D, items: PanelItem[], hover: Record<PanelHand, string | null>, size: { width: number; height: number }): void;
}

export interface PanelHit {
  item: PanelItem;
  /** Position within the item, 0…1 left to right (sliders read it). */
  u: number;
  distance: number;
}

// Tall enough for every row (activities, styles, avatars, section-5 controls, Feet, Recording, Body) and the status lines.
const PX_W = 800, PX_H = 1680;
const STYLE_COLS = 3;
export const HOVER_COLORS: Record<PanelHand, string> = { left: '#4fd6ff', right: '#ffd54f', mouse: '#ff9de2' };

const _inv = new THREE.Matrix4();
/** hit() returns this one object, refilled (the pointers test every frame; nothing is allocated). */
const _hit: PanelHit = { item: null as unknown as PanelItem, u: 0, distance: 0 };
const _o = new THREE.Vector3();
const _d = new THREE.Vector3();

export class Panel {
  readonly mesh: THREE.Mesh;
  readonly widthM: number;
  readonly heightM: number;
  items: PanelItem[] = [];
  private readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D;
  private readonly texture: THREE.CanvasTexture;
  private readonly hover: Record<PanelHand, string | null> = { left: null, right: null, mouse: null };
  private view: PanelView | null = null;
  private content: PanelContent | null = null;
  private status: StatusLine[] = [];
  private dirty = true;

  constructor(widthM = 0.5) {
    this.widthM = widthM;
    this.heightM = widthM * PX_H / PX_W;
    this.canvas = document.createElement('canvas');
    this.canvas.width = PX_W; this.canvas.height = PX_H;
    this.ctx = this.canvas.getContext('2d')!;
    this.texture = new THREE.CanvasTexture(this.canvas);
    this.texture.colorSpace = THREE.SRGBColorSpace;
    this.texture.anisotropy = 4;
    this.mesh = new THREE.Mesh(
      new THREE.PlaneGeometry(this.widthM, this.heightM),
      new THREE.MeshBasicMaterial({ map: this.texture, toneMapped: false }),
    );
    this.mesh.name = 'panel';
    // A dark back, so the panel reads as a board from behind (the canvas side is front-only).
    const back = new THREE.Mesh(new THREE.BoxGeometry(this.widthM + 0.02, this.heightM + 0.02, 0.015),
      new THREE.MeshLambertMaterial({ color: 0x22262e }));
    back.position.z = -0.009;
    back.raycast = () => {};
    this.mesh.add(back);
  }

  setView(view: PanelView): void { this.view = view; this.dirty = true; }

  /** Replaces the built-in controls with `content` (null: back to the controls). */
  setContent(content: PanelContent | null): void { this.content = content; this.dirty = true; }

  /** Redraw at the next refresh (custom content changed). */
  invalidate(): void { this.dirty = true; }

  /** The status lines drawn under the controls. */
  setStatus(status: StatusLine[]): void { this.status = status; this.dirty = true; }

  setHover(hand: PanelHand, id: string | null): void {
    if (this.hover[hand] !== id) { this.hover[hand] = id; this.dirty = true; }
  }

  hovered(hand: PanelHand): string | null { return this.hover[hand]; }

  /** Redraws the canvas if anything changed since the last call. */
  refresh(): void {
    if (!this.dirty || (!this.view && !this.content)) return;
    this.dirty = false;
    if (this.content) {
      this.items = this.content.layout();
      this.content.draw(this.ctx, this.items, this.hover, { width: PX_W, height: PX_H });
    } else {
      this.items = layout(this.view!);
      draw(this.ctx, this.view!, this.status, this.items, this.hover);
    }
    this.texture.needsUpdate = true;
  }

  /** Ray (world origin + unit direction) against the panel. The result is reused by the next call. */
  hit(origin: THREE.Vector3, dir: THREE.Vector3): PanelHit | null {
    if (!this.mesh.visible) return null;
    this.mesh.updateWorldMatrix(true, false);
    _inv.copy(this.mesh.matrixWorld).invert();
    _o.copy(origin).applyMatrix4(_inv);
    _d.copy(dir).transformDirection(_inv);
    if (Math.abs(_d.z) < 1e-6) return null;
    const t = -_o.z / _d.z;
    if (t <= 0) return null;
    const lx = _o.x + _d.x * t, ly = _o.y + _d.y * t;
    const px = (lx / this.widthM + 0.5) * PX_W, py = (0.5 - ly / this.heightM) * PX_H;
    if (px < 0 || px > PX_W || py < 0 || py > PX_H) return null;
    // t is in local units; the panel is not scaled, so it is also metres.
    for (const item of this.items) {
      if (item.enabled && px >= item.x && px <= item.x + item.w && py >= item.y && py <= item.y + item.h) {
        _hit.item = item; _hit.u = (px - item.x) / item.w; _hit.distance = t;
        return _hit;
      }
    }
    _hit.item = PANEL_BACKGROUND; _hit.u = 0; _hit.distance = t;
    return _hit;
  }

  /** World position of an item's centre (or of (u, 0.5) within it). */
  itemWorld(id: string, out: THREE.Vector3, u = 0.5): THREE.Vector3 | null {
    const it = this.items.find((i) => i.id === id);
    if (!it) return null;
    const px = it.x + it.w * u, py = it.y + it.h / 2;
    out.set((px / PX_W - 0.5) * this.widthM, (0.5 - py / PX_H) * this.heightM, 0);
    this.mesh.updateWorldMatrix(true, false);
    return out.applyMatrix4(this.mesh.matrixWorld);
  }
}

/** Hitting the panel but no item: stops the ray there, does nothing on select. */
export const PANEL_BACKGROUND: PanelItem = { id: '', label: '', x: 0, y: 0, w: 0, h: 0, kind: 'button', active: false, enabled: true };

// ---- layout ----

function layout(view: PanelView): PanelItem[] {
  const s = view.settings;
  const items: PanelItem[] = [];
  const M = 30, W = PX_W - 2 * M;
  const button = (id: string, label: string, x: number, y: number, w: number, h: number, active: boolean, enabled = true): void => {
    items.push({ id, label, x, y, w, h, kind: 'button', active, enabled });
  };
  const row = (y: number, h: number, entries: Array<[string, string, boolean]>, cols = entries.length): void => {
    const gap = 12, w = (W - gap * (cols - 1)) / cols;
    entries.forEach(([id, label, active], i) => button(id, label, M + (i % cols) * (w + gap), y + Math.floor(i / cols) * (h + gap), w, h, active));
  };

  let y = 136;
  // Activities: the CMU activity databases, then the style families (walk, run) of the style databases.
  const current = view.databases.find((d) => d.name === s.database);
  const activities: Array<[string, string, boolean]> = view.databases
    .filter((d) => d.kind === 'activity').map((d) => [`db:${d.name}`, d.name, s.database === d.name]);
  // Auto: the detector chooses among every activity database (shown when there are two or more).
  if (activities.length > 1) activities.unshift([`db:${AUTO}`, 'Auto', s.database === AUTO]);
  for (const fam of styleFamilies(view.databases)) {
    activities.push([`family:${fam}`, fam, current?.kind === 'style' && current.activity === fam]);
  }
  const actCols = Math.min(5, Math.max(1, activities.length));
  row(y, 64, activities, actCols);
  y += Math.max(1, Math.ceil(activities.length / actCols)) * 76 + 46;

  // Styles of the chosen family.
  const styles = view.databases.filter((d) => d.kind === 'style' && d.activity === s.family);
  row(y, 52, styles.map((d) => [`db:${d.name}`, d.style ?? d.name, s.database === d.name]), STYLE_COLS);
  const styleRows = Math.ceil(styles.length / STYLE_COLS);
  if (styleRows > 0) y += styleRows * 64 + 40;

  row(y, 64, [['avatars:both', 'Both', s.avatars === 'both'], ['avatars:coolmoves', 'CoolMoves', s.avatars === 'coolmoves'], ['avatars:ik', 'IK', s.avatars === 'ik']]);
  y += 64 + 16;
  row(y, 64, [['toggle:legs', 'Legs', s.legs], ['toggle:mirror', 'Mirror', s.mirror], ['toggle:debug', 'Debug', s.debug]]);
  y += 64 + 56;
  items.push({ id: 'slider:strength', label: 'strength', x: M, y, w: W, h: 56, kind: 'slider', active: false, enabled: true });
  y += 56 + 56;
  const half = (W - 40) / 2;
  items.push({ id: 'slider:exaggeration', label: 'exaggeration', x: M, y, w: half, h: 56, kind: 'slider', active: false, enabled: true });
  items.push({ id: 'slider:crossfade', label: 'crossfade', x: M + half + 40, y, w: half, h: 56, kind: 'slider', active: false, enabled: true });
  y += 56 + 20;
  row(y, 56, [['toggle:seated', 'Seated', s.seated], ['toggle:travel', s.seatedTravel === 'area' ? 'Run in area' : 'On the spot', s.seatedTravel === 'area'],
    ['calibrate:seated', 'Sit, press', false], ['toggle:mood', 'Moods', s.autoMood]]);
  y += 56 + 20;
  button('calibrate', 'Calibrate: stand straight, press, then hold a T-pose', M, y, W, 66, false);
  y += 66;
  for (const r of view.rows ?? []) {
    y += 46;
    const gap = 12, n = Math.max(1, r.items.length), w = (W - gap * (n - 1)) / n;
    r.items.forEach((it, i) => button(it.id, it.label, M + i * (w + gap), y, w, 56, it.active ?? false, it.enabled ?? true));
    y += 56;
  }
  return items;
}

// ---- drawing ----

const TONE: Record<StatusLine['tone'], string> = { ok: '#9be29b', info: '#d8d8d8', warn: '#ffd27a', error: '#ff7b7b' };

function draw(ctx: CanvasRenderingContext2D, view: PanelView, status: StatusLine[], items: PanelItem[], hover: Record<PanelHand, string | null>): void {
  const s = view.settings;
  ctx.fillStyle = '#1b1f27';
  ctx.fillRect(0, 0, PX_W, PX_H);
  ctx.strokeStyle = '#3a4150'; ctx.lineWidth = 6;
  ctx.strokeRect(3, 3, PX_W - 6, PX_H - 6);
  ctx.textBaseline = 'middle';
  ctx.fillStyle = '#ffffff';
  ctx.font = 'bold 44px sans-serif';
  ctx.textAlign = 'left';
  ctx.fillText('CoolMoves XR', 30, 50);
  ctx.font = '24px sans-serif';
  ctx.fillStyle = '#9aa4b5';
  ctx.textAlign = 'right';
  ctx.fillText('point + trigger / pinch', PX_W - 30, 54);

  const label = (text: string, y: number): void => {
    ctx.textAlign = 'left'; ctx.font = '26px sans-serif'; ctx.fillStyle = '#9aa4b5'; ctx.fillText(text, 30, y);
  };
  const first = (prefix: string): PanelItem | undefined => items.find((i) => i.id.startsWith(prefix));
  const firstDb = items.find((i) => i.id.startsWith('db:'));
  if (firstDb) label('Activity', firstDb.y - 24); else label('Activity: loading the database list…', 120);
  const styleItems = items.filter((i) => i.id.startsWith('db:') && view.databases.find((d) => `db:${d.name}` === i.id)?.kind === 'style');
  if (styleItems.length) label(`${s.family === 'run' ? 'Running' : s.family === 'walk' ? 'Walking' : s.family} style (Bandai-Namco)`, styleItems[0].y - 24);
  const av = first('avatars:'); if (av) label('Avatars  (CoolMoves blue, IK white)', av.y - 24);
  for (const it of items) {
    if (it.kind !== 'slider') continue;
    const sd = SLIDERS[it.id as SliderId];
    if (sd) { ctx.textAlign = 'left'; ctx.font = '26px sans-serif'; ctx.fillStyle = '#9aa4b5'; ctx.fillText(sd.label(s), it.x, it.y - 24); }
  }

  for (const it of items) {
    const hovered = (Object.keys(hover) as PanelHand[]).filter((h) => hover[h] === it.id);
    if (it.kind === 'slider') {
      const v = Math.min(1, Math.max(0, SLIDERS[it.id as SliderId]?.get(s) ?? 0));
      ctx.fillStyle = '#2c3340';
      roundRect(ctx, it.x, it.y + it.h / 2 - 10, it.w, 20, 10); ctx.fill();
      ctx.fillStyle = '#2f74ff';
      roundRect(ctx, it.x, it.y + it.h / 2 - 10, it.w * v, 20, 10); ctx.fill();
      ctx.beginPath(); ctx.arc(it.x + it.w * v, it.y + it.h / 2, 24, 0, Math.PI * 2);
      ctx.fillStyle = '#ffffff'; ctx.fill();
    } else {
      ctx.fillStyle = !it.enabled ? '#20242c' : it.active ? '#2f74ff' : '#2c3340';
      roundRect(ctx, it.x, it.y, it.w, it.h, 12); ctx.fill();
      ctx.fillStyle = it.enabled ? '#ffffff' : '#59606c';
      ctx.textAlign = 'center';
      ctx.font = `${it.h > 60 ? 28 : 24}px sans-serif`;
      ctx.fillText(fit(ctx, it.label, it.w - 16), it.x + it.w / 2, it.y + it.h / 2 + 1);
    }
    hovered.forEach((h, k) => {
      ctx.strokeStyle = HOVER_COLORS[h]; ctx.lineWidth = 5;
      roundRect(ctx, it.x - 4 - 5 * k, it.y - 4 - 5 * k, it.w + 8 + 10 * k, it.h + 8 + 10 * k, 14); ctx.stroke();
    });
  }

  for (const r of view.rows ?? []) {
    const firstOfRow = r.items.length ? items.find((i) => i.id === r.items[0].id) : undefined;
    if (firstOfRow) label(r.label, firstOfRow.y - 24);
  }
  const cal = first('calibrate');
  const last = items.length ? items[items.length - 1] : undefined;
  let y = (last && cal ? last.y + last.h : 900) + 40;
  ctx.textAlign = 'left';
  ctx.font = '24px sans-serif';
  ctx.fillStyle = '#9aa4b5';
  ctx.fillText(`Height ${s.height.toFixed(2)} m · arm span ${s.armSpan > 0 ? `${s.armSpan.toFixed(2)} m` : 'not measured'}`, 30, y);
  y += 38;
  for (const line of status) {
    ctx.fillStyle = TONE[line.tone];
    for (const l of wrap(ctx, line.text, PX_W - 60)) { if (y > PX_H - 70) break; ctx.fillText(l, 30, y); y += 32; }
  }
  const db = view.databases.find((d) => d.name === s.database);
  if (db && needsAttribution(db)) {
    ctx.font = '20px sans-serif'; ctx.fillStyle = '#c8c8c8';
    const lines = wrap(ctx, attributionLine(db), PX_W - 60);
    let ly = PX_H - 24 - 26 * (lines.length - 1);
    for (const l of lines) { ctx.fillText(l, 30, ly); ly += 26; }
  }
}

export function roundRect(ctx: CanvasRenderingContext2D, x: number, y: number, w: number, h: number, r: number): void {
  ctx.beginPath();
  ctx.roundRect(x, y, Math.max(0, w), h, Math.min(r, h / 2));
}

export function fit(ctx: CanvasRenderingContext2D, text: string, w: number): string {
  if (ctx.measureText(text).width <= w) return text;
  let t = text;
  while (t.length > 1 && ctx.measureText(t + '…').width > w) t = t.slice(0, -1);
  return t + '…';
}

export function wrap(ctx: CanvasRenderingContext2D, text: string, w: number): string[] {
  const words = text.split(/\s+/);
  const out: string[] = [];
  let line = '';
  for (const word of words) {
    const t = line ? `${line} ${word}` : word;
    if (ctx.measureText(t).width > w && line) { out.push(line); line = word; } else line = t;
  }
  if (line) out.push(line);
  return out;
}

export const PANEL_PIXELS = { width: PX_W, height: PX_H } as const;

/** The style families of the style databases (e.g. walk, run), in index order. */
export function styleFamilies(dbs: DbEntry[]): string[] {
  const out: string[] = [];
  for (const d of dbs) if (d.kind === 'style' && !out.includes(d.activity)) out.push(d.activity);
  return out;
}
