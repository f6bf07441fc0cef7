// The last second or so of input frames, so an engine that takes over (a new style, Auto) starts warm: its
// feature window, smoothing and fallback have seen the user's recent motion before its first shown pose.
import { INPUT_FLOATS, IN_TIME, type PoseSolver } from './types.ts';

export class InputHistory {
  private readonly frames: Float64Array;
  private count = 0;
  private next = 0;

  constructor(readonly capacity: number) { this.frames = new Float64Array(capacity * INPUT_FLOATS); }

  get length(): number { return this.count; }

  clear(): void { this.count = 0; this.next = 0; }

  /** Copies one frame in (allocation-free). A frame older than the newest starts the history afresh. */
  push(input: Float64Array): void {
    if (this.count > 0) {
      const last = ((this.next - 1 + this.capacity) % this.capacity) * INPUT_FLOATS;
      if (!(input[IN_TIME] > this.frames[last + IN_TIME])) this.clear();
    }
    const o = this.next * INPUT_FLOATS;
    for (let i = 0; i < INPUT_FLOATS; i++) this.frames[o + i] = input[i];
    this.next = (this.next + 1) % this.capacity;
    if (this.count < this.capacity) this.count++;
  }

  /** Resets the solver and feeds it every frame held, oldest first (its outputs go to `scratch`). */
  replay(solver: PoseSolver, scratch: Float32Array): void {
    solver.reset();
    const first = (this.next - this.count + this.capacity) % this.capacity;
    for (let k = 0; k < this.count; k++) {
      const o = ((first + k) % this.capacity) * INPUT_FLOATS;
      solver.solve(this.frames.subarray(o, o + INPUT_FLOATS), scratch);
    }
  }
}
