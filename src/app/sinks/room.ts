// The room sink: the mirror follows the frame's Mirror flag, and the shown avatar's hands push the bag.
import { J } from '../../engine/skeleton.ts';
import { FrameFlag, type StreamFrame } from '../../stream/frame.ts';
import type { FrameContext, FrameSink } from '../core/types.ts';
import type { Stage } from '../core/stage.ts';
import type { AvatarsSink } from './avatars.ts';

export class RoomSink implements FrameSink {
  private readonly prevHands = new Float64Array(6);

  constructor(private readonly stage: Stage, private readonly avatars: AvatarsSink) {}

  consume(f: StreamFrame, ctx: FrameContext): void {
    this.stage.mirror.enabled = (f.flags & FrameFlag.Mirror) !== 0;
    // Punching the bag (the shown avatar's hands; the swing itself is stepped by the core every frame).
    const hands = this.avatars.hands, dt = ctx.dt;
    if (!this.stage.bags[0].visible || dt <= 0) return;
    const prev = this.prevHands;
    for (let k = 0; k < 2; k++) {
      const j = 3 * (k === 0 ? J.leftHand : J.rightHand);
      const vx = (hands[j] - prev[3 * k]) / dt, vz = (hands[j + 2] - prev[3 * k + 2]) / dt;
      this.stage.bagSwing.hit(hands[j], hands[j + 1], hands[j + 2], vx, vz);
      prev[3 * k] = hands[j]; prev[3 * k + 1] = hands[j + 1]; prev[3 * k + 2] = hands[j + 2];
    }
  }
}
