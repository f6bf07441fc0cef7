// The ladder sink: puts the ladder (src/app/ladder.ts) where it belongs each frame. In the desktop replay
// it is the replayed clip's own ladder, moved with the replay's re-centring; otherwise the user's ladder,
// anchored once in front of their head when it appears (re-anchored on Calibrate and on activity change).
import { IN_HEAD_POS } from '../../engine/types.ts';
import type { StreamFrame } from '../../stream/frame.ts';
import type { FrameContext, FrameSink } from '../core/types.ts';
import { replayPlacement, userPlacement, type ClipLadder, type LadderPlacement, type LadderProp, type LadderSpec } from '../ladder.ts';

export interface LadderInputs {
  /** The replay's current re-centring offset (what it subtracts from the clip), null without a replay. */
  replayCentre(): { x: number; z: number } | null;
  /** The user's calibrated height. */
  height(): number;
}

export class LadderSink implements FrameSink {
  /** Where the ladder stands now (null while hidden), for the tests and the debug view. */
  placement: LadderPlacement | null = null;
  private clip: ClipLadder | null = null;
  private anchored = false;

  constructor(private readonly prop: LadderProp, private readonly inputs: LadderInputs) {}

  /** The database's ladder (null: none, hidden) and, in the desktop replay, the replayed clip's own. */
  set(spec: LadderSpec | null, clip: ClipLadder | null): void {
    this.clip = spec ? clip : null;
    this.prop.show(spec, this.clip ?? undefined);
    this.anchored = false;
    if (!spec) this.placement = null;
  }

  /** Anchor the user's ladder again at the next frame (after Calibrate, a session start or end). */
  reanchor(): void { this.anchored = false; }

  consume(f: StreamFrame, _ctx: FrameContext): void {
    const spec = this.prop.spec;
    if (!spec) return;
    const centre = this.clip ? this.inputs.replayCentre() : null;
    if (this.clip && centre) {
      this.placement = replayPlacement(this.clip, centre.x, centre.z);
      this.prop.place(this.placement);
      return;
    }
    if (this.anchored) return;
    const hx = f.input[IN_HEAD_POS], hz = f.input[IN_HEAD_POS + 2];
    if (!Number.isFinite(hx) || !Number.isFinite(hz)) return;
    this.placement = userPlacement(spec, hx, hz, this.inputs.height());
    this.prop.place(this.placement);
    this.anchored = true;
  }
}
