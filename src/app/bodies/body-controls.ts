// The body kind and the VRM avatars in the play mode: the panel's "Body" row (Skeleton / Body / VRM, and
// the sample), the desktop page's file picker and drag-and-drop, ?vrm=URL, and the last user VRM kept in
// IndexedDB. A VRM is parsed twice (one instance per avatar, CoolMoves and IK); anything wrong leaves the
// avatars as they were and says why.
import type { AvatarsSink } from '../sinks/avatars.ts';
import type { PlayMode } from '../modes/play.ts';
import type { Messages } from '../core/messages.ts';
import type { PanelRow } from '../panel.ts';
import { BODY_KINDS, BODY_LABELS, type BodyKind } from './body.ts';
import { VrmBody } from './vrm-body.ts';
import { SAMPLE_VRM, VrmLoadError, fetchVrm, loadLastVrm, parseVrm, saveLastVrm } from './vrm-load.ts';

export type VrmSource = 'sample' | 'file' | 'url' | 'stored';

export interface LoadedVrm { name: string; source: VrmSource; version: string; credit: string | null }

export class BodyControls {
  current: LoadedVrm | null = null;
  loading: string | null = null;
  /** Every load attempt's outcome, for the tests. */
  readonly log: Array<{ name: string; ok: boolean; code?: string; message?: string }> = [];
  private readonly row: PanelRow = { label: 'Body', items: [] };
  private pending: Promise<void> = Promise.resolve();

  constructor(
    private readonly play: PlayMode, private readonly avatars: AvatarsSink, private readonly messages: Messages,
    private readonly dom: { credit: HTMLElement | null; picker: HTMLInputElement | null; dropTarget: HTMLElement | null },
    private readonly renderMs: () => number = () => 0,
  ) {
    play.panelRows.push(this.row);
    play.controls.set('body:', (id) => this.activate(id));
    this.refresh();
    dom.picker?.addEventListener('change', () => {
      const f = dom.picker?.files?.[0];
      if (f) void this.loadFile(f);
      if (dom.picker) dom.picker.value = '';
    });
    const t = dom.dropTarget;
    if (t) {
      t.addEventListener('dragover', (e) => { e.preventDefault(); });
      t.addEventListener('drop', (e) => {
        e.preventDefault();
        const f = e.dataTransfer?.files?.[0];
        if (f) void this.loadFile(f);
      });
    }
  }

  /** At start-up: ?vrm=URL, else the last user VRM from IndexedDB (neither changes the kind shown). */
  async start(url: string | null): Promise<void> {
    if (url) { await this.loadUrl(url); return; }
    try {
      const last = await loadLastVrm();
      if (last) await this.load(last.bytes, last.name, 'stored', false);
    } catch { /* no IndexedDB (private mode): nothing kept */ }
  }

  private activate(id: string): void {
    const what = id.slice(5);
    if (what === 'sample') { void this.loadSample(); return; }
    if (!(BODY_KINDS as readonly string[]).includes(what)) return;
    this.avatars.kind = what as BodyKind;
    // VRM chosen with none loaded yet: the sample.
    if (what === 'vrm' && !this.avatars.cmVrm && !this.loading) void this.loadSample();
    this.refresh();
  }

  async loadSample(): Promise<void> {
    const url = `${import.meta.env.BASE_URL}${SAMPLE_VRM.file}`;
    await this.run(SAMPLE_VRM.name, async () => this.load(await fetchVrm(url), SAMPLE_VRM.name, 'sample', true));
  }

  async loadUrl(url: string): Promise<void> {
    const name = decodeURIComponent(url.split('/').pop()?.split('?')[0] || url);
    await this.run(name, async () => {
      const bytes = await fetchVrm(url);
      await this.load(bytes, name, 'url', true);
    });
  }

  async loadFile(file: File): Promise<void> {
    await this.run(file.name, async () => this.load(await file.arrayBuffer(), file.name, 'file', true));
  }

  /** One load at a time, in order; errors become messages and the previous avatar stays. */
  private run(name: string, job: () => Promise<void>): Promise<void> {
    this.pending = this.pending.then(async () => {
      this.loading = name; this.refresh();
      this.messages.set(`Loading the avatar ${name}…`, 'info');
      try {
        await job();
        this.messages.set('', 'ok');
        this.log.push({ name, ok: true });
      } catch (e) {
        const code = e instanceof VrmLoadError ? e.code : 'parse';
        const message = e instanceof VrmLoadError ? e.message : `${name} could not be loaded: ${(e as Error).message}`;
        this.log.push({ name, ok: false, code, message });
        this.messages.set(`${message} The previous avatar stays.`, 'error');
      } finally {
        this.loading = null; this.refresh();
      }
    });
    return this.pending;
  }

  private async load(bytes: ArrayBuffer, name: string, source: VrmSource, show: boolean): Promise<void> {
    // Two instances: parse twice (a VRM's scene graph, skeletons and spring bones are per instance).
    const [a, b] = [await parseVrm(bytes, name), await parseVrm(bytes, name)];
    const h = this.play.settings.height;
    this.avatars.setVrm(new VrmBody(a, 'CoolMoves', h), new VrmBody(b, 'IK', h));
    const sample = source === 'sample';
    this.current = { name, source, version: a.meta.metaVersion, credit: sample ? SAMPLE_VRM.credit : null };
    if (show) this.avatars.kind = 'vrm';
    // The credit line and the panel row change with the avatar, not after the IndexedDB write below.
    this.refresh();
    this.messages.note(`avatar ${name} (VRM ${a.meta.metaVersion === '0' ? '0.x' : '1.0'}) loaded`);
    if (source === 'file' || source === 'url') {
      try { await saveLastVrm(name, bytes); } catch { /* IndexedDB unavailable: not kept */ }
    }
  }

  /** The panel row and the credit line show the current kind and model. */
  refresh(): void {
    const kind = this.avatars.kind;
    this.row.label = `Body${this.loading ? `  (loading ${this.loading}…)` : this.current ? `  (VRM: ${this.current.name})` : ''}`;
    this.row.items = [
      ...BODY_KINDS.map((k) => ({ id: `body:${k}`, label: BODY_LABELS[k], active: kind === k })),
      { id: 'body:sample', label: 'Sample VRM', active: this.current?.source === 'sample' && kind === 'vrm' },
    ];
    if (this.dom.credit) {
      const c = this.current?.credit;
      this.dom.credit.textContent = c ? ` Avatar: ${c}.` : '';
    }
    this.play.panelDirty();
  }

  /**
   * The skinning the renderer does per frame for the drawn kind: every distinct skeleton's update (bone
   * matrices into the bone texture; three.js runs it once per skeleton per frame however many meshes —
   * direct and mirror — use it), timed over repeated calls. The vertex skinning itself runs on the GPU.
   */
  skinning(): { skeletons: number; ms: number } {
    const a = this.avatars, k = a.drawnKind;
    const sk = k === 'body' ? [a.cmBody.skeleton, a.ikBody.skeleton]
      : k === 'vrm' ? [...(a.cmVrm?.skeletons() ?? []), ...(a.ikVrm?.skeletons() ?? [])] : [];
    if (!sk.length) return { skeletons: 0, ms: 0 };
    const n = 200, t0 = performance.now();
    for (let i = 0; i < n; i++) for (const s of sk) s.update();
    return { skeletons: sk.length, ms: (performance.now() - t0) / n };
  }

  /** Test hook: what is shown, the VRMs' wrists and first-person state, the per-frame cost. */
  describe(): Record<string, unknown> {
    const a = this.avatars;
    const vrm = (v: VrmBody | null) => v && {
      wrists: v.wristPositions(), firstPerson: v.firstPersonState(), scale: v.scale, legStretch: v.legStretch,
      version: v.metaVersion, visible: v.visible, updateMs: v.lastUpdateMs,
    };
    return {
      kind: a.kind, drawn: a.drawnKind, current: this.current, loading: this.loading, log: [...this.log],
      credit: this.dom.credit?.textContent ?? '',
      timing: { ...a.timing, renderMs: this.renderMs(), skinning: this.skinning() },
      mannequin: { cm: { visible: a.cmBody.visible, headHidden: a.cmBody.headHidden }, ik: { visible: a.ikBody.visible } },
      vrm: { cm: vrm(a.cmVrm), ik: vrm(a.ikVrm) },
    };
  }
}
