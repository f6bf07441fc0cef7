// Spectate: a third-person view of what a driving page draws. The source is the stream from another
// tab of this browser (broadcast.ts); the sinks draw the avatars, the room and the controllers and make
// the orbit camera follow the avatar. No engine, no panel.
import { BroadcastListener } from '../broadcast.ts';
import { StreamReceiver } from '../stream-in.ts';
import { ControllersSink, FollowCameraSink } from '../sinks/follow.ts';
import { DEFAULT_SETTINGS } from '../settings.ts';
import type { Core } from '../core/core.ts';
import type { FrameContext, FrameSink, FrameSource, Mode } from '../core/types.ts';
import type { StatusLine } from '../panel.ts';
import type { StreamFrame } from '../../stream/frame.ts';

export class SpectateMode implements Mode {
  readonly sinks: FrameSink[];
  readonly source: FrameSource;
  private readonly relay = new StreamReceiver();
  private readonly local = new BroadcastListener(this.relay);

  constructor(private readonly core: Core) {
    core.state.mode = 'spectator';
    core.stage.panel.mesh.visible = false;
    this.sinks = [core.avatars, core.room, new FollowCameraSink(core.stage), new ControllersSink(core.stage)];
    this.source = { next: (ctx, out) => this.next(ctx, out) };
    core.messages.set('Spectator: waiting for a CoolMoves tab of this browser to broadcast…', 'info');
  }

  async start(): Promise<void> { this.core.state.ready = true; }

  private next(ctx: FrameContext, out: StreamFrame): boolean {
    const relay = this.relay;
    this.core.state.spectatorFrames = relay.frames;
    if (!relay.next(ctx, out)) {
      this.core.messages.set(relay.hasFrame ? 'Spectator: the broadcasting tab went quiet.' : 'Spectator: waiting for a CoolMoves tab of this browser (XR session or desktop demo)…', 'info');
      return false;
    }
    this.core.messages.set('', 'ok');
    return true;
  }

  statusLines(): StatusLine[] { return [{ text: this.core.state.message || 'spectating', tone: 'info' }]; }

  describe(): Record<string, unknown> {
    return { settings: { ...DEFAULT_SETTINGS }, engine: null, database: null, latest: null, poses: { worker: null }, input: Array.from(this.core.frame.input), wristTargets: { left: null, right: null } };
  }
}
