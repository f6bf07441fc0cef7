// Replay (?replay=ID): a recording from this browser's recordings, played back on the desktop with both
// avatars, the room and the controllers, an orbit camera that follows the avatar, and a control bar:
// play/pause, a scrub bar, the speed, and "Render video" (the crowd-study clip, src/video/clip.ts).
import { decodeFrame } from '../../stream/format.ts';
import { createStreamFrame } from '../../stream/frame.ts';
import { decodeRecording, type RecordingMeta } from '../../recording/container.ts';
import { buildTimeline, SPEEDS } from '../../recording/timeline.ts';
import { RecordingSource } from '../sources/recording.ts';
import { ControllersSink, FollowCameraSink } from '../sinks/follow.ts';
import { DEFAULT_SETTINGS } from '../settings.ts';
import { recordingStore } from '../record/control.ts';
import { downloadBytes } from '../record/list-ui.ts';
import type { Core } from '../core/core.ts';
import type { FrameContext, FrameSink, FrameSource, Mode } from '../core/types.ts';
import type { StatusLine } from '../panel.ts';

export class ReplayMode implements Mode {
  readonly sinks: FrameSink[];
  readonly source: FrameSource;
  meta: RecordingMeta | null = null;
  replay: RecordingSource | null = null;
  private bar: ReplayBar | null = null;
  private error = '';

  constructor(private readonly core: Core, private readonly id: string) {
    core.state.mode = 'desktop';
    core.stage.panel.mesh.visible = false;
    this.sinks = [core.avatars, core.room, new FollowCameraSink(core.stage), new ControllersSink(core.stage)];
    this.source = { next: (ctx, out) => this.replay?.next(ctx, out) ?? false };
  }

  async start(): Promise<void> {
    try {
      const store = await recordingStore();
      const row = await store.get(this.id);
      if (!row) throw new Error(`no recording ${this.id} in this browser`);
      await this.load(await store.exportFile(this.id));
    } catch (e) {
      this.error = (e as Error).message;
      this.core.messages.set(`Replay: ${this.error}`, 'error');
    }
    this.core.state.ready = true;
  }

  /** Plays a recording file's bytes. */
  async load(bytes: Uint8Array): Promise<void> {
    const file = decodeRecording(bytes);
    const timeline = buildTimeline(file.records);
    if (!timeline.frames.length) throw new Error(`recording "${file.meta.name}" holds no frames`);
    this.meta = file.meta;
    this.replay = new RecordingSource(timeline);
    this.bar?.remove();
    this.bar = new ReplayBar(this, file.meta);
    this.core.messages.set('', 'ok');
    this.core.statusChanged();
  }

  afterFrame(_ctx: FrameContext): void { this.bar?.refresh(); }

  statusLines(): StatusLine[] {
    if (this.error) return [{ text: `Replay: ${this.error}`, tone: 'error' }];
    const m = this.meta;
    return [{ text: m ? `Replaying "${m.name}" (${m.activity}, ${m.duration.toFixed(1)} s, ${m.source})` : 'Replay: loading…', tone: 'info' }];
  }

  describe(): Record<string, unknown> {
    const r = this.replay;
    return {
      settings: { ...DEFAULT_SETTINGS }, engine: null, database: this.meta?.database ?? null, latest: null,
      poses: { worker: null }, input: Array.from(this.core.frame.input), wristTargets: { left: null, right: null },
      replay: r ? { index: r.index, frames: r.frames, position: r.clock.position, playing: r.clock.playing, speed: r.clock.speed, start: r.clock.start, end: r.clock.end } : null,
    };
  }

  /** The recorded frame whose input time is `t` (the e2e test finds a pose it saw live), or -1. */
  findInputTime(t: number): number {
    const r = this.replay;
    if (!r) return -1;
    const f = createStreamFrame();
    for (let i = 0; i < r.frames; i++) if (decodeFrame(r.timeline.frames[i].bytes, f).input[0] === t) return i;
    return -1;
  }

  /** The crowd-study clip of the recording (or of [from, to]), downloaded as a WebM. */
  async renderVideo(o: { fps: 30 | 60; coolmovesSide: 'left' | 'right'; labels: boolean; from?: number; to?: number }, onProgress?: (i: number, n: number) => void): Promise<Uint8Array> {
    const r = this.replay;
    if (!r || !this.meta) throw new Error('no recording loaded');
    const { recordingClip } = await import('../../video/from-recording.ts');
    const webm = await recordingClip(r.timeline, { fps: o.fps, from: o.from, to: o.to }, {
      coolmovesSide: o.coolmovesSide, labels: o.labels ? { left: 'A', right: 'B' } : null, onFrame: onProgress,
    });
    downloadBytes(webm, `${this.meta.name.replace(/[^\w.-]+/g, '_')}.webm`, 'video/webm');
    return webm;
  }
}

/** The control bar under the view: play/pause, scrub, speed, position, Render video. */
class ReplayBar {
  private readonly el = document.createElement('div');
  private readonly play = document.createElement('button');
  private readonly scrub = document.createElement('input');
  private readonly speed = document.createElement('select');
  private readonly time = document.createElement('span');
  private readonly video = document.createElement('button');
  private scrubbing = false;

  constructor(private readonly mode: ReplayMode, meta: RecordingMeta) {
    const el = this.el;
    el.id = 'replay-bar';
    el.style.cssText = 'position:fixed;left:10px;right:10px;bottom:34px;display:flex;gap:8px;align-items:center;background:rgba(16,20,28,.85);padding:6px 10px;border-radius:8px;font:13px system-ui;color:#e6e6e6;z-index:5';
    this.play.id = 'replay-play';
    this.play.addEventListener('click', () => { const c = this.clock(); if (c) c.playing = !c.playing; });
    this.scrub.id = 'replay-scrub';
    this.scrub.type = 'range'; this.scrub.min = '0'; this.scrub.max = '1000'; this.scrub.style.flex = '1';
    this.scrub.addEventListener('input', () => { this.scrubbing = true; const r = this.mode.replay; if (r) r.seek(r.clock.start + (Number(this.scrub.value) / 1000) * r.clock.duration); });
    this.scrub.addEventListener('change', () => { this.scrubbing = false; });
    this.speed.id = 'replay-speed';
    for (const s of SPEEDS) { const o = document.createElement('option'); o.value = String(s); o.textContent = `${s}×`; this.speed.appendChild(o); }
    this.speed.value = '1';
    this.speed.addEventListener('change', () => { const c = this.clock(); if (c) c.speed = Number(this.speed.value); });
    this.time.id = 'replay-time';
    this.time.style.cssText = 'font-family:monospace;min-width:120px';
    this.video.id = 'replay-video';
    this.video.textContent = 'Render video…';
    this.video.title = 'The crowd-study clip: CoolMoves (blue) and IK (white), fixed camera, WebM';
    this.video.addEventListener('click', () => void this.renderVideo());
    const title = document.createElement('b');
    title.textContent = meta.name;
    el.append(title, this.play, this.scrub, this.time, this.speed, this.video);
    document.body.appendChild(el);
    this.refresh();
  }

  private clock() { return this.mode.replay?.clock ?? null; }

  refresh(): void {
    const c = this.clock();
    if (!c) return;
    this.play.textContent = c.playing ? '❚❚' : '▶';
    if (!this.scrubbing) this.scrub.value = String(Math.round(c.fraction * 1000));
    this.time.textContent = `${(c.position - c.start).toFixed(2)} / ${c.duration.toFixed(2)} s`;
  }

  private async renderVideo(): Promise<void> {
    const fps = (prompt('Frames per second (30 or 60)', '30') ?? '') === '60' ? 60 : 30;
    const side = (prompt('CoolMoves on the left or right?', 'left') ?? 'left').trim().toLowerCase() === 'right' ? 'right' : 'left';
    const labels = confirm('Draw the labels "A" (left) and "B" (right)?');
    this.video.disabled = true;
    try {
      await this.mode.renderVideo({ fps, coolmovesSide: side, labels }, (i, n) => { this.video.textContent = `Rendering ${i + 1}/${n}…`; });
    } catch (e) {
      alert(`Video failed: ${(e as Error).message}`);
    } finally {
      this.video.disabled = false;
      this.video.textContent = 'Render video…';
    }
  }

  remove(): void { this.el.remove(); }
}
