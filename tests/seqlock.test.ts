// The seqlock the page and the engine Worker share frames through (src/worker/seqlock.ts), under a real
// second thread: a Node worker_thread writes 1,000,000 records as fast as it can while this thread reads
// the latest one as fast as it can. Every record carries its index and a checksum of its values; a read
// that returns a record must return one whole record. The negative control copies the same memory without
// the seqlock's check and must see torn records, which shows the stress can catch a tear at all.
import { describe, expect, it } from 'vitest';
import { Worker } from 'node:worker_threads';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { transformWithOxc } from 'vite';
import { Seqlock, seqlockBytes } from '../src/worker/seqlock.ts';

const FLOATS = 70; // a pose record: 63 joint floats and 7 fields
const FRAMES = 1_000_000;

/** Record i: value j = i + j / 128 (exact in float64), last value the sum of the others. */
function checksumOk(r: Float64Array): boolean {
  const i = r[0];
  let sum = 0;
  for (let j = 0; j < FLOATS - 1; j++) { if (r[j] !== i + j / 128) return false; sum += r[j]; }
  return r[FLOATS - 1] === sum;
}

const WRITER = `
import { workerData, parentPort } from 'node:worker_threads';
import { Seqlock } from './seqlock.mjs';
const { buffer, floats, frames, plain } = workerData;
const lock = new Seqlock(buffer, floats);
const rec = new Float64Array(floats);
const raw = new Float64Array(buffer, 8, floats);
parentPort.postMessage('go');
for (let i = 1; i <= frames; i++) {
  let sum = 0;
  for (let j = 0; j < floats - 1; j++) { rec[j] = i + j / 128; sum += rec[j]; }
  rec[floats - 1] = sum;
  if (plain) raw.set(rec); else lock.write(rec);
}
parentPort.postMessage('done');
`;

/** Runs the writer thread; `plain` writes straight into the record's memory, without the counter. */
async function stress(plain: boolean, read: (lock: Seqlock, buffer: SharedArrayBuffer, out: Float64Array) => number): Promise<{ reads: number; torn: number; bad: number; last: number }> {
  const dir = mkdtempSync(join(tmpdir(), 'seqlock-'));
  try {
    const src = readFileSync(resolve(import.meta.dirname, '..', 'src', 'worker', 'seqlock.ts'), 'utf8');
    writeFileSync(join(dir, 'seqlock.mjs'), (await transformWithOxc(src, 'seqlock.ts', { lang: 'ts' })).code);
    writeFileSync(join(dir, 'writer.mjs'), WRITER);
    const buffer = new SharedArrayBuffer(seqlockBytes(FLOATS));
    const lock = new Seqlock(buffer, FLOATS);
    const worker = new Worker(join(dir, 'writer.mjs'), { workerData: { buffer, floats: FLOATS, frames: FRAMES, plain } });
    let done = false;
    await new Promise<void>((ok, fail) => { worker.once('message', () => ok()); worker.once('error', fail); });
    worker.on('message', (m) => { if (m === 'done') done = true; });
    const out = new Float64Array(FLOATS);
    let reads = 0, torn = 0, bad = 0, last = 0;
    // Read until the writer says it is done (its message arrives between the read bursts).
    while (!done) {
      for (let b = 0; b < 2000; b++) {
        const v = read(lock, buffer, out);
        if (v < 0) { torn++; continue; }
        if (v === 0 || out[0] === 0) continue;
        reads++;
        if (!checksumOk(out)) bad++;
        if (out[0] < last) bad++; // records never go back in time
        last = out[0];
      }
      await new Promise((r) => setImmediate(r));
    }
    await worker.terminate();
    return { reads, torn, bad, last };
  } finally { rmSync(dir, { recursive: true, force: true }); }
}

describe('seqlock', () => {
  it('a reader never gets a torn record while another thread writes 1e6 of them', async () => {
    const r = await stress(false, (lock, _b, out) => lock.read(out));
    expect(r.bad).toBe(0);
    // The reads really overlapped the writes (how many depends on the scheduler: 7,000–60,000 seen here).
    expect(r.reads).toBeGreaterThan(1_000);
    // The final record is whole and the last one written.
    const lock = new Seqlock(new SharedArrayBuffer(seqlockBytes(FLOATS)), FLOATS);
    expect(lock.read(new Float64Array(FLOATS))).toBe(0); // nothing written yet
    expect(r.last).toBeGreaterThan(FRAMES * 0.9);
  }, 120_000);

  it('negative control: the same memory copied without the seqlock tears', async () => {
    const r = await stress(true, (_l, buffer, out) => { out.set(new Float64Array(buffer, 8, FLOATS)); return 2; });
    expect(r.bad).toBeGreaterThan(0);
  }, 120_000);

  it('single thread: write then read round-trips exactly; the counter counts records', () => {
    const lock = Seqlock.create(3);
    const out = new Float64Array(3);
    expect(lock.read(out)).toBe(0);
    lock.write([1.5, -2.25, Math.PI]);
    expect(lock.read(out)).toBe(2);
    expect([...out]).toEqual([1.5, -2.25, Math.PI]);
    lock.write(Float32Array.of(0.1, 7, 8));
    expect(lock.written()).toBe(2);
    expect(out[0]).toBe(1.5);
    lock.read(out);
    expect(out[0]).toBe(Math.fround(0.1));
    expect(() => new Seqlock(new SharedArrayBuffer(8), 3)).toThrow(RangeError);
  });
});
