// A seqlock over shared memory: one writer thread publishes a fixed-size record of float64 values, any
// number of reader threads take the latest one, and nobody ever waits for the other (latest wins). The
// engine uses two (shared-exchange.ts): the page writes input frames, the Worker writes poses.
//
// Layout of the SharedArrayBuffer: Int32 word 0 is the sequence counter (even: stable, odd: being written),
// word 1 is padding, then `floats` float64 values. The writer makes the counter odd, writes the record,
// makes it even again; a reader copies the record between two reads of the counter and keeps the copy only
// if the counter was even and unchanged, i.e. no write overlapped the copy.
//
// Every access to the record is an Atomics operation on its 32-bit words, not a plain Float64Array access.
// Plain accesses would race, and under the JS memory model (as on ARM, the Quest's CPU) a reader's plain
// loads may be satisfied after its second read of the counter, so a torn record could pass the check.
// Sequentially consistent word accesses cannot be reordered that way; they cost ~2 × 4 × floats atomic
// operations per record (a few hundred for a pose: well under a microsecond). No import: this file also
// runs as-is in the Node stress test's worker_threads (tests/seqlock.test.ts).

const SEQ = 0;
/** Int32 words before the record (the counter and one of padding, so the record is 8-byte aligned). */
const HEADER_WORDS = 2;

export function seqlockBytes(floats: number): number {
  return 4 * HEADER_WORDS + 8 * floats;
}

export class Seqlock {
  readonly floats: number;
  private readonly words: Int32Array;
  /** A private float64 record and its words, to convert between float64 values and shared words. */
  private readonly stage: Float64Array;
  private readonly stageWords: Int32Array;

  constructor(readonly buffer: SharedArrayBuffer, floats: number) {
    if (buffer.byteLength < seqlockBytes(floats)) throw new RangeError(`seqlock of ${floats} floats needs ${seqlockBytes(floats)} bytes, got ${buffer.byteLength}`);
    this.floats = floats;
    this.words = new Int32Array(buffer, 0, HEADER_WORDS + 2 * floats);
    this.stage = new Float64Array(floats);
    this.stageWords = new Int32Array(this.stage.buffer);
  }

  static create(floats: number): Seqlock {
    return new Seqlock(new SharedArrayBuffer(seqlockBytes(floats)), floats);
  }

  /** The counter: even when stable; it grows by 2 per record written. */
  version(): number { return Atomics.load(this.words, SEQ); }

  /** Records written so far. */
  written(): number { return Atomics.load(this.words, SEQ) >>> 1; }

  /** The int32 view the counter lives in, for Atomics.wait/waitAsync/notify on index 0. */
  get counter(): Int32Array { return this.words; }

  /** Publishes `src[0 … floats)` and wakes waiters. One writer only. Allocates nothing. */
  write(src: ArrayLike<number>): void {
    const w = this.words, sw = this.stageWords, n = 2 * this.floats, st = this.stage;
    for (let i = 0; i < this.floats; i++) st[i] = src[i];
    const s = Atomics.load(w, SEQ);
    Atomics.store(w, SEQ, s + 1);
    for (let i = 0; i < n; i++) Atomics.store(w, HEADER_WORDS + i, sw[i]);
    Atomics.store(w, SEQ, s + 2);
    Atomics.notify(w, SEQ);
  }

  /**
   * Copies the latest record into dst[0 … floats) and returns its counter value (even, > 0), or 0 when
   * nothing was written yet, or −1 when a write kept overlapping the copy for `tries` attempts (dst then
   * holds garbage: the caller keeps what it had). Allocates nothing.
   */
  read(dst: { [i: number]: number }, tries = 64): number {
    const w = this.words, sw = this.stageWords, n = 2 * this.floats, st = this.stage;
    for (let t = 0; t < tries; t++) {
      const s1 = Atomics.load(w, SEQ);
      if (s1 & 1) continue;
      if (s1 === 0) return 0;
      for (let i = 0; i < n; i++) sw[i] = Atomics.load(w, HEADER_WORDS + i);
      if (Atomics.load(w, SEQ) !== s1) continue;
      for (let i = 0; i < this.floats; i++) dst[i] = st[i];
      return s1;
    }
    return -1;
  }
}
