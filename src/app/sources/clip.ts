// Input source off the headset: a held-out database clip replayed as the user (demo.ts ClipReplay), or
// the idle guard stance when no database loaded. The clip's clock starts when the clip is set.
import { IN_HEAD_POS } from '../../engine/types.ts';
import { writeIdleInput, type ClipReplay } from '../demo.ts';
import type { FrameContext, InputSource } from '../core/types.ts';

export class ClipSource implements InputSource {
  eyeHeight = 1.6;
  replay: ClipReplay | null = null;
  private startedAt = performance.now();

  /** `height` is read for the idle stance. */
  constructor(private readonly height: () => number) {}

  /** Replays `replay` from its start (null: the idle stance). */
  set(replay: ClipReplay | null): void { this.replay = replay; this.restart(); }

  restart(): void { this.startedAt = performance.now(); }

  read(ctx: FrameContext, input: Float64Array): boolean {
    const t = (ctx.now - this.startedAt) / 1000;
    if (this.replay) this.replay.write(input, t);
    else writeIdleInput(input, t, this.height());
    this.eyeHeight = input[IN_HEAD_POS + 1] + 0.1;
    return true;
  }
}
