// Spectate: a third-person view of what a driving page draws. `?spectator=CODE` joins that room of the
// relay (any device of the network); `?spectator=1` watches another tab of this browser (BroadcastChannel)
// and lists the relay's live rooms to pick from. The source is the stream through a ~100 ms
// interpolation buffer; the sinks draw the avatars, the room and the controllers, make the orbit camera
// follow the avatar, or put the camera at the participant's eyes. An overlay shows the room, the
// activity, the frame rate and the measured delivery latency. No engine, no panel.
import { BroadcastListener } from '../broadcast.ts';
import { StreamReceiver } from '../stream-in.ts';
import { fetchRooms, RelaySpectator } from '../relay-client.ts';
import { ControllersSink, FollowCameraSink } from '../sinks/follow.ts';
import { ParticipantViewSink } from '../sinks/participant-view.ts';
import { DEFAULT_SETTINGS } from '../settings.ts';
import type { Core } from '../core/core.ts';
import type { FrameContext, FrameSink, FrameSource, Mode } from '../core/types.ts';
import type { StatusLine } from '../panel.ts';
import type { StreamFrame } from '../../stream/frame.ts';
import { RecordingControl } from '../record/control.ts';

const HUD_MS = 250;

export class SpectateMode implements Mode {
  readonly sinks: FrameSink[];
  readonly source: FrameSource;
  readonly receiver: StreamReceiver;
  readonly relay: RelaySpectator | null;
  readonly view: ParticipantViewSink;
  private readonly local: BroadcastListener | null;
  private readonly hud: HTMLElement;
  private readonly hudText: HTMLElement;
  private readonly viewButton: HTMLButtonElement;
  private hudAt = 0;
  /** The page's Record button: what this spectator receives, into a recording (no solver trace: it solves nothing). */
  readonly recording: RecordingControl;
  private readonly recordButton = document.createElement('button');

  /** `code`: a relay room; null: this browser's other tabs. */
  constructor(private readonly core: Core, readonly code: string | null) {
    core.state.mode = 'spectator';
    core.stage.panel.mesh.visible = false;
    this.relay = code ? new RelaySpectator(code, (b, now) => this.receiver.receive(b, now)) : null;
    this.receiver = new StreamReceiver(this.relay ? (now) => this.relay!.relayNow(now) : undefined);
    this.local = code ? null : new BroadcastListener(this.receiver);
    this.view = new ParticipantViewSink(core.stage, core.avatars);
    this.recording = new RecordingControl({
      describe: () => ({ source: 'spectator', activity: this.receiver.events.get('database')?.data.activity as string ?? '', database: (this.receiver.events.get('database')?.data.name as string) ?? null }),
      onChange: () => { this.recordButton.textContent = this.recording.panelRow().items[0].label; },
      onMessage: (text) => core.messages.note(text),
    });
    this.recordButton.id = 'record';
    this.recordButton.textContent = this.recording.panelRow().items[0].label;
    this.recordButton.addEventListener('click', () => void this.recording.toggle());
    (core.dom.enterVr?.parentElement ?? document.body).appendChild(this.recordButton);
    this.sinks = [core.avatars, core.room, new FollowCameraSink(core.stage), new ControllersSink(core.stage), this.view, this.recording];
    this.source = { next: (ctx, out) => this.next(ctx, out) };
    ({ hud: this.hud, text: this.hudText, button: this.viewButton } = this.buildHud());
    core.messages.set(this.waiting(), 'info');
  }

  async start(): Promise<void> {
    this.core.state.ready = true;
    if (!this.code) void this.listRooms();
  }

  private waiting(): string {
    if (!this.code) return 'Spectator: waiting for a CoolMoves tab of this browser (XR session or desktop demo)…';
    const e = this.relay?.error;
    if (e === 'no-such-room') return `Spectator: no live room ${this.code} (yet); retrying…`;
    if (e === 'room-expired') return `Spectator: room ${this.code} closed; retrying…`;
    if (this.relay?.state !== 'open') return `Spectator: connecting to the relay for room ${this.code}…`;
    return `Spectator: room ${this.code}, waiting for the headset…`;
  }

  private next(ctx: FrameContext, out: StreamFrame): boolean {
    const r = this.receiver;
    this.core.state.spectatorFrames = r.frames;
    if (ctx.now - this.hudAt > HUD_MS) { this.hudAt = ctx.now; this.showHud(); }
    if (!r.next(ctx, out)) {
      this.core.messages.set(r.hasFrame && !this.code ? 'Spectator: the broadcasting tab went quiet.' : this.waiting(), 'info');
      return false;
    }
    this.core.messages.set('', 'ok');
    return true;
  }

  activate(id: string): void { if (id === 'toggle:view') this.view.enabled = !this.view.enabled; }

  statusLines(): StatusLine[] { return [{ text: this.core.state.message || 'spectating', tone: 'info' }]; }

  // ---- the overlay ----

  private buildHud(): { hud: HTMLElement; text: HTMLElement; button: HTMLButtonElement } {
    const hud = document.createElement('div');
    hud.id = 'spectator-hud';
    hud.style.cssText = 'position:fixed;right:10px;top:10px;background:rgba(16,20,28,.8);padding:8px 10px;border-radius:8px;font:12px/1.45 monospace;white-space:pre;color:#e6e6e6;max-width:360px';
    const text = document.createElement('div');
    const button = document.createElement('button');
    button.id = 'participant-view';
    button.textContent = "Participant's view";
    button.style.cssText = 'margin-top:6px;font:12px sans-serif;padding:3px 8px';
    button.addEventListener('click', () => { this.activate('toggle:view'); button.textContent = this.view.enabled ? 'Orbit camera' : "Participant's view"; });
    hud.append(text, button);
    document.body.append(hud);
    return { hud, text, button };
  }

  private showHud(): void {
    const r = this.receiver, relay = this.relay, s = this.stats();
    const lines = [
      relay ? `room ${this.code} · relay ${relay.state}${relay.reconnects ? ` (${relay.reconnects} reconnects)` : ''}` : 'this browser\'s tabs (BroadcastChannel)',
      `activity ${s.activity ?? '—'}`,
      `stream ${r.fps.toFixed(1)} fps · ${r.frames} frames${r.malformed ? ` · ${r.malformed} malformed` : ''} · drawing ${this.core.state.fps.toFixed(0)} fps`,
      `delivery latency ${Number.isFinite(r.latencyMs) ? `${r.latencyMs.toFixed(1)} ms` : '—'} (median of 90) · drawn ${r.buffer.behindMs.toFixed(0)} ms behind`,
    ];
    this.hudText.textContent = lines.join('\n');
    this.viewButton.textContent = this.view.enabled ? 'Orbit camera' : "Participant's view";
  }

  private stats() {
    const db = this.receiver.events.get('database')?.data;
    return { activity: typeof db?.name === 'string' ? db.name : null };
  }

  /** ?spectator=1: the relay's live rooms as links (a headset on the network shows up here). */
  private async listRooms(): Promise<void> {
    const box = document.createElement('div');
    box.id = 'room-list';
    box.style.cssText = 'margin-top:8px;white-space:normal';
    this.hud.append(box);
    const refresh = async (): Promise<void> => {
      try {
        const rooms = (await fetchRooms()).filter((r) => r.live);
        box.replaceChildren(document.createTextNode(rooms.length ? 'Live rooms on this server:' : 'No live headset rooms on this server.'));
        for (const r of rooms) {
          const a = document.createElement('a');
          a.href = `?spectator=${r.code}`;
          a.textContent = `${r.code}${r.activity ? ` · ${r.activity}` : ''} · ${r.spectators} watching`;
          a.style.cssText = 'display:block;color:#b8c7ff';
          box.append(a);
        }
      } catch { box.textContent = 'No relay on this server.'; }
    };
    await refresh();
    setInterval(() => void refresh(), 3000);
  }

  describe(): Record<string, unknown> {
    const r = this.receiver, relay = this.relay;
    return {
      settings: { ...DEFAULT_SETTINGS }, engine: null, database: null, latest: null, poses: { worker: null },
      input: Array.from(this.core.frame.input), wristTargets: { left: null, right: null },
      spectator: {
        room: this.code, relay: relay ? { state: relay.state, reconnects: relay.reconnects, error: relay.error, live: relay.live } : null,
        frames: r.frames, malformed: r.malformed, fps: r.fps, latencyMs: r.latencyMs, behindMs: r.buffer.behindMs,
        activity: this.stats().activity, participantView: this.view.enabled, lastSeq: r.latest.seq,
        camera: this.core.stage.camera.position.toArray(),
      },
    };
  }
}
