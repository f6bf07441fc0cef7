// Fixed-capacity max-heap of (squared distance, row): every backend keeps its k best so far in one.
// Typed arrays allocated once per index; a query only resets the size. Keys order by distance, then row,
// so exact backends pick the same rows as `brute` even when distances tie.
//
// Why the float64 values travel through `reg` instead of arguments and return values: V8 passes and returns
// doubles between functions as heap-allocated boxes whenever it does not inline the callee, and whether it
// inlines depends on a size budget of the caller. Routing doubles through a Float64Array keeps the per-row
// calls (kernels, push) allocation-free whatever the JIT decides; only pointers and small ints cross calls.

/** reg slots. */
export const R_IN = 0;     // the candidate's squared distance, written by a kernel, read by push()
export const R_BOUND = 1;  // squared distance a row must not exceed to enter: the limit, then the k-th best
export const R_LIMIT = 2;  // squared threshold of this query
export const R_LB = 3;     // R_BOUND mapped to a lower-bound space: (√bound + margin)², for PCA pruning
export const R_MARGIN = 4; // rounding margin of that lower bound (distance units), fixed per index

export class KnnHeap {
  dist: Float64Array;
  row: Int32Array;
  size = 0;
  capacity = 0;
  readonly reg = new Float64Array(5);

  constructor(capacity: number, margin = 0) {
    this.dist = new Float64Array(Math.max(1, capacity));
    this.row = new Int32Array(Math.max(1, capacity));
    this.reg[R_MARGIN] = margin;
  }

  /**
   * Start a query for min(k, rows) results within maxDist (Euclidean); false when nothing can be found
   * (k < 1, no rows, a negative or NaN threshold), so the caller can return 0 at once.
   */
  start(k: number, rows: number, maxDist: number): boolean {
    const capacity = k >= 1 ? Math.min(Math.floor(k), rows) : 0;
    // Slightly loose (relative 1e-6) so that no row whose float32 distance rounds to ≤ maxDist is lost;
    // emit() applies the exact test.
    const limit = !(maxDist >= 0) ? -1 : maxDist === Infinity ? Infinity : maxDist * maxDist * (1 + 1e-6) + 1e-30;
    this.reg[R_LIMIT] = limit;
    this.reset(capacity);
    return capacity > 0 && limit >= 0;
  }

  /**
   * Start a candidate search in a lower-bound space (PCA coordinates): capacity rows, and nothing whose lower
   * bound exceeds maxDist (widened by the margin) since its full distance would too.
   */
  startLowerBound(capacity: number, maxDist: number): void {
    let limit = Infinity;
    if (maxDist !== Infinity) { const m = maxDist * (1 + 1e-6) + this.reg[R_MARGIN]; limit = m * m; }
    this.reg[R_LIMIT] = limit;
    this.reset(capacity);
  }

  // Doubles stay in reg here too (see the top of the file): reset and updateBound take none as arguments.
  private reset(capacity: number): void {
    // Growing allocates, but only when a caller asks for a larger k than ever before, not per query.
    if (capacity > this.dist.length) {
      this.dist = new Float64Array(capacity);
      this.row = new Int32Array(capacity);
    }
    this.capacity = capacity;
    this.size = 0;
    this.reg[R_BOUND] = capacity > 0 ? this.reg[R_LIMIT] : -Infinity;
    this.updateBound();
  }

  /** Derive R_LB from R_BOUND. */
  private updateBound(): void {
    const reg = this.reg, b = reg[R_BOUND];
    if (b === Infinity || !(b >= 0)) reg[R_LB] = b;
    else { const m = Math.sqrt(b) + reg[R_MARGIN]; reg[R_LB] = m * m; }
  }

  /**
   * Lower the bound to reg[R_IN] (a squared distance) if that is tighter: the caller knows k rows within
   * it (a warm start), so the k nearest are within it too. Rows at exactly the bound still enter.
   */
  tighten(): void {
    const reg = this.reg;
    if (reg[R_IN] < reg[R_BOUND]) { reg[R_BOUND] = reg[R_IN]; this.updateBound(); }
  }

  /** Offer (reg[R_IN], r); kept if it beats the current bound (ties broken by the lower row). */
  push(r: number): void {
    const reg = this.reg, d = reg[R_IN];
    if (d > reg[R_BOUND]) return;
    const dist = this.dist, row = this.row;
    if (this.size < this.capacity) {
      // Sift up.
      let i = this.size++;
      while (i > 0) {
        const p = (i - 1) >> 1;
        if (dist[p] > d || (dist[p] === d && row[p] > r)) break;
        dist[i] = dist[p]; row[i] = row[p]; i = p;
      }
      dist[i] = d; row[i] = r;
      if (this.size === this.capacity) { reg[R_BOUND] = Math.min(dist[0], reg[R_LIMIT]); this.updateBound(); }
      return;
    }
    // Full: replace the worst if (d, r) is better, then sift down.
    if (d === dist[0] && r > row[0]) return;
    const n = this.size;
    let i = 0;
    for (;;) {
      let c = 2 * i + 1;
      if (c >= n) break;
      const c2 = c + 1;
      if (c2 < n && (dist[c2] > dist[c] || (dist[c2] === dist[c] && row[c2] > row[c]))) c = c2;
      if (dist[c] < d || (dist[c] === d && row[c] < r)) break;
      dist[i] = dist[c]; row[i] = row[c]; i = c;
    }
    dist[i] = d; row[i] = r;
    reg[R_BOUND] = Math.min(dist[0], reg[R_LIMIT]);
    this.updateBound();
  }

  /** Sort the kept entries nearest first, in place (insertion sort: k is small). The heap is spent. */
  sortAscending(): void {
    const dist = this.dist, row = this.row, n = this.size;
    for (let i = 1; i < n; i++) {
      const d = dist[i], r = row[i];
      let j = i - 1;
      while (j >= 0 && (dist[j] > d || (dist[j] === d && row[j] > r))) { dist[j + 1] = dist[j]; row[j + 1] = row[j]; j--; }
      dist[j + 1] = d; row[j + 1] = r;
    }
  }

  /**
   * Write the result: sorted rows (mapped through rowMap when given) and Euclidean float32 distances, keeping
   * only those whose reported distance is ≤ maxDist. Returns the count.
   */
  emit(maxDist: number, rowMap: Int32Array | null, outRows: Int32Array, outDist: Float32Array): number {
    this.sortAscending();
    const n = this.size;
    let m = 0;
    for (; m < n; m++) {
      const d = Math.fround(Math.sqrt(this.dist[m]));
      if (!(d <= maxDist)) break;
      const r = this.row[m];
      outRows[m] = rowMap === null ? r : rowMap[r];
      outDist[m] = d;
    }
    return m;
  }
}
