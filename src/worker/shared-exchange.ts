// The shared-memory frame exchange between the page and the engine Worker: two seqlocks (seqlock.ts), one
// the page writes input frames into and the Worker answers from, one the Worker writes its latest pose into
// and the page reads whenever it draws. No message per frame, no event loop in the way on either side: the
// Worker wakes on the input counter (Atomics.waitAsync) and the page sees a pose the moment it is written.
// Used when the page is cross-origin isolated (isolation.ts); postMessage is the fallback (client.ts).
import { INPUT_FLOATS } from '../engine/types.ts';
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { Seqlock } from './seqlock.ts';

/** Input record: the frame's seq, the page's post time, then the input frame. */
export const IN_SEQ = 0, IN_SENT_AT = 1, IN_FRAME = 2;
export const INPUT_RECORD = IN_FRAME + INPUT_FLOATS;

/**
 * Pose record: the answered frame's seq and post time, the input's IN_TIME, the match weight, the engine's
 * time, when the pose was written (page clock), whether a pose is held (0 before a database is loaded),
 * the matches' travel speed (m/s), the index of the activity Auto shows (−1: one database), the feet's lock
 * state (engine/foot-lock.ts footStateBits), then the pose.
 */
export const P_SEQ = 0, P_SENT_AT = 1, P_INPUT_TIME = 2, P_MATCH = 3, P_ENGINE_MS = 4, P_DONE_AT = 5, P_HAS_POSE = 6, P_SPEED = 7, P_ACTIVITY = 8, P_FEET = 9, P_POSE = 10;
export const POSE_RECORD = P_POSE + POSE_FLOATS;

export interface SharedChannels { input: SharedArrayBuffer; pose: SharedArrayBuffer; pageTimeOrigin: number }

export function createChannels(pageTimeOrigin: number): { channels: SharedChannels; input: Seqlock; pose: Seqlock } {
  const input = Seqlock.create(INPUT_RECORD), pose = Seqlock.create(POSE_RECORD);
  return { channels: { input: input.buffer, pose: pose.buffer, pageTimeOrigin }, input, pose };
}

/** Whether this runtime can run the Worker side (Atomics.waitAsync: Chromium, Node; not yet everywhere). */
export function hasWaitAsync(): boolean {
  return typeof (Atomics as { waitAsync?: unknown }).waitAsync === 'function';
}

type WaitAsync = (a: Int32Array, i: number, v: number) => { async: boolean; value: Promise<string> | string };

/**
 * The Worker side: waits for each new input record, calls `solve(frame, poseRecord)` with the record's
 * input frame (which fills the pose record's fields after P_SEQ and P_SENT_AT, already set), publishes the pose, and waits again. A burst of
 * inputs is answered once, for the newest (latest wins, as with messages). Returns a stop function.
 */
export function serveShared(ch: SharedChannels, solve: (frame: Float64Array, out: Float64Array) => void): () => void {
  const input = new Seqlock(ch.input, INPUT_RECORD), pose = new Seqlock(ch.pose, POSE_RECORD);
  const rec = new Float64Array(INPUT_RECORD), out = new Float64Array(POSE_RECORD);
  const frame = rec.subarray(IN_FRAME, IN_FRAME + INPUT_FLOATS);
  const waitAsync = (Atomics as unknown as { waitAsync: WaitAsync }).waitAsync;
  // performance.now() here counts from the Worker's own time origin: shift it onto the page's clock.
  const toPage = performance.timeOrigin - ch.pageTimeOrigin;
  let stopped = false, seen = 0;
  const step = async (): Promise<void> => {
    while (!stopped) {
      const v = input.version();
      if (v === seen || (v & 1) === 1) {
        const r = waitAsync(input.counter, 0, v);
        if (r.async) await r.value;
        continue;
      }
      const got = input.read(rec);
      if (got <= 0) continue; // overlapped by writes for every try: the next version is coming
      seen = got;
      out[P_SEQ] = rec[IN_SEQ];
      out[P_SENT_AT] = rec[IN_SENT_AT];
      solve(frame, out);
      out[P_DONE_AT] = performance.now() + toPage;
      pose.write(out);
    }
  };
  void step();
  return () => { stopped = true; };
}
