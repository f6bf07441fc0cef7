// The core: the stage (renderer, scene, room, panel), the shared avatars and room sinks, and the one
// frame loop. A page mode (src/app/modes/) supplies the source and the sinks; the loop is the same for all:
//
//   source.next(ctx, frame)  →  every sink.consume(frame, ctx)  →  stage housekeeping  →  render
//
// It is renderer.setAnimationLoop's callback, so in a headset it runs once per XR frame with that
// frame's XRFrame, as in the WebXR samples.
import { createStreamFrame } from '../../stream/frame.ts';
import type { EventTypeName, StreamEvent } from '../../stream/format.ts';
import { IN_TIME } from '../../engine/types.ts';
import { RateMeter } from '../xr-input.ts';
import { AvatarsSink } from '../sinks/avatars.ts';
import { RoomSink } from '../sinks/room.ts';
import { Messages } from './messages.ts';
import { Stage } from './stage.ts';
import type { FrameContext, LiveState, Mode } from './types.ts';

export interface PageDom {
  enterVr: HTMLButtonElement | null; status: HTMLElement | null; debug: HTMLElement | null; licence: HTMLElement | null;
}

export class Core {
  readonly stage: Stage;
  readonly state: LiveState = {
    mode: 'desktop', frames: 0, xrFrames: 0, ready: false, fps: 0, targetFps: null, sessionFps: null,
    message: '', messages: [], nonFinitePoses: 0, replayClip: null, replayHeldOut: false, spectatorFrames: 0,
  };
  readonly messages: Messages;
  readonly avatars: AvatarsSink;
  /** CPU time of stage.render() (culling, skeleton updates, draw submission; all of it with software GL), ms, smoothed. */
  renderMs = 0;
  readonly room: RoomSink;
  /** The frame the source fills and the sinks read, reused every frame. */
  readonly frame = createStreamFrame();
  /** Display rate: ticked by the core off-headset and by the XR source per XR frame. */
  readonly rate = new RateMeter();
  private mode: Mode | null = null;
  private readonly ctx: FrameContext = { now: 0, dt: 0, timeMs: 0, xrFrame: undefined };
  private lastFrameMs = 0;
  private eventSeq = 0;
  private mouseDown: { x: number; y: number } | null = null;

  constructor(readonly container: HTMLElement, readonly dom: PageDom, opts: { antialias: boolean; xr: boolean }) {
    this.stage = new Stage(container, opts);
    this.messages = new Messages(this.state, this.stage.messageLabel, () => this.statusChanged());
    this.avatars = new AvatarsSink(this.stage, this.state);
    this.room = new RoomSink(this.stage, this.avatars);
  }

  /** Starts drawing `mode` (its source and sinks) and then the mode itself. */
  async run(mode: Mode): Promise<void> {
    this.mode = mode;
    this.installDomHandlers(mode);
    this.stage.renderer.setAnimationLoop((t, f) => this.tick(t, f));
    await mode.start();
  }

  /** Hands an event (stamped with the session time and the wall clock) to every sink of the mode that takes events. */
  emit(type: EventTypeName, data: Record<string, unknown>): StreamEvent {
    const e: StreamEvent = { type, seq: this.eventSeq = (this.eventSeq + 1) >>> 0, time: this.frame.input[IN_TIME], wallMs: Date.now(), data };
    for (const s of this.mode?.sinks ?? []) s.event?.(e);
    return e;
  }

  /** The panel and the page's status line show the mode's status again (call after any change). */
  statusChanged(): void {
    const lines = this.mode?.statusLines() ?? [];
    this.stage.panel.setStatus(lines);
    if (this.dom.status) this.dom.status.textContent = lines.map((l) => l.text).join(' · ');
  }

  // ---- the frame ----

  private tick(timeMs: number, xrFrame?: XRFrame): void {
    const mode = this.mode!, ctx = this.ctx, frame = this.frame;
    ctx.now = performance.now();
    ctx.dt = this.lastFrameMs > 0 ? (ctx.now - this.lastFrameMs) / 1000 : 0;
    ctx.timeMs = timeMs;
    ctx.xrFrame = xrFrame;
    this.lastFrameMs = ctx.now;
    this.state.frames++;

    mode.beforeFrame?.(ctx);
    if (mode.source.next(ctx, frame)) {
      const sinks = mode.sinks;
      for (let i = 0; i < sinks.length; i++) sinks[i].consume(frame, ctx);
    }
    mode.afterFrame?.(ctx);

    if (!xrFrame && this.stage.orbit.enabled) this.stage.orbit.update();
    if (this.state.mode !== 'xr') this.rate.tick(timeMs);
    this.state.fps = this.rate.hz;
    this.stage.bagSwing.step(ctx.dt);
    this.stage.panel.refresh();
    const r0 = performance.now();
    this.stage.render();
    this.renderMs += (performance.now() - r0 - this.renderMs) * 0.05;
  }

  // ---- the mouse on the panel, the debug key ----

  private installDomHandlers(mode: Mode): void {
    const el = this.stage.renderer.domElement, xr = this.stage.renderer.xr;
    window.addEventListener('keydown', (e) => {
      if (e.code === 'Backquote' || e.code === 'F3') { e.preventDefault(); mode.activate?.('toggle:debug', 0); }
    });
    el.addEventListener('pointerdown', (e) => { this.mouseDown = { x: e.clientX, y: e.clientY }; });
    el.addEventListener('pointermove', (e) => {
      if (xr.isPresenting) return;
      const hit = this.stage.mouseHit(e.clientX, e.clientY);
      this.stage.panel.setHover('mouse', hit?.item.id || null);
      el.style.cursor = hit?.item.id ? 'pointer' : '';
    });
    el.addEventListener('pointerup', (e) => {
      const d = this.mouseDown; this.mouseDown = null;
      if (xr.isPresenting || !d || Math.hypot(e.clientX - d.x, e.clientY - d.y) > 5) return;
      const hit = this.stage.mouseHit(e.clientX, e.clientY);
      if (hit?.item.id) mode.activate?.(hit.item.id, hit.u);
    });
  }

  // ---- test hooks (window.__coolmoves) ----

  /** A copy of what is on screen now, for tests: the core's part plus the mode's (Mode.describe). */
  snapshot() {
    const a = this.avatars, panel = this.stage.panel;
    const own = this.mode?.describe() ?? {};
    return {
      state: { ...this.state, messages: [...this.state.messages] },
      visible: { coolmoves: a.cmVisible, ik: a.ikVisible },
      rejectedPoses: { coolmoves: a.cm.rejectedPoses, ik: a.ik.rejectedPoses },
      hover: { left: panel.hovered('left'), right: panel.hovered('right'), mouse: panel.hovered('mouse') },
      panelStatus: (this.mode?.statusLines() ?? []).map((l) => l.text),
      attribution: this.dom.licence?.textContent ?? '',
      mirror: this.stage.mirror.enabled,
      ...own,
      poses: {
        coolmoves: a.cmVisible ? Array.from(a.cm.shown) : null,
        ik: Array.from(a.ik.shown),
        ikOffset: [a.ik.offset.x, a.ik.offset.y, a.ik.offset.z],
        ...(own.poses as Record<string, unknown> | undefined),
      },
    };
  }
}
