// Test hook behind the claim that the engine gives the same numbers wherever it runs: the same database
// clip is solved frame by frame on this page's thread and in a fresh engine Worker, and both pose
// sequences are returned (the end-to-end test adds Node's and compares all three, bit for bit).
import { readMotionDatabase } from '../engine/motiondb.ts';
import { createEngine } from '../engine/session.ts';
import { clipInputFrame } from '../engine/replay.ts';
import { POSE_FLOATS } from '../engine/skeleton.ts';
import { INPUT_FLOATS } from '../engine/types.ts';
import { EngineClient } from '../worker/client.ts';

export async function determinismProbe(path: string, clip: number, frames: number): Promise<{ page: number[][]; worker: number[][] }> {
  // Absolute, because the Worker resolves relative URLs against its own script.
  const url = new URL(path, location.href).href;
  const bytes = new Uint8Array(await (await fetch(url)).arrayBuffer());
  const db = readMotionDatabase(bytes);
  const engine = createEngine(db);
  const client = new EngineClient();
  try {
    await client.load(url);
    const input = new Float64Array(INPUT_FLOATS), pose = new Float32Array(POSE_FLOATS);
    const page: number[][] = [], worker: number[][] = [];
    for (let f = 0; f < frames; f++) {
      clipInputFrame(db, clip, f, input);
      engine.solve(input, pose);
      page.push(Array.from(pose));
      // One frame in flight at a time, so the Worker sees exactly the same sequence.
      const before = client.latest?.seq ?? 0;
      client.post(input);
      const t0 = performance.now();
      while ((client.latest?.seq ?? 0) <= before) {
        if (performance.now() - t0 > 5000) throw new Error(`worker did not answer frame ${f}`);
        await new Promise((r) => setTimeout(r, 1));
      }
      worker.push(Array.from(client.latest!.pose));
    }
    return { page, worker };
  } finally {
    client.terminate();
  }
}
