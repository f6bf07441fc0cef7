// Side-by-side k-NN benchmark of every search backend against the exact `brute` scan, on the same queries.
// Used by bench/search-main.ts (every shipped database, a table for docs/search.md) and by `npm run bench`.
//
// Realistic queries: leave-one-trial-out. A query that is itself in the database is trivially easy (its
// nearest neighbour is at distance 0 and every bound collapses), so the folds built by leaveOneGroupOut()
// index the database WITHOUT the query trial's windows and query with that trial's un-augmented windows.
import type { HandFeatures } from '../src/engine/dbtypes.ts';
import type { SearchBackend, SearchOptions } from '../src/engine/search/index-types.ts';
import { getHeapSpaceStatistics } from 'node:v8';
import { buildIndex, subsetFeatures } from '../src/engine/search/build.ts';

function newSpaceUsed(): number {
  return getHeapSpaceStatistics().find((s) => s.space_name === 'new_space')?.space_used_size ?? 0;
}

export interface BenchVariant { label: string; backend: SearchBackend; options?: SearchOptions }

export interface BenchFold { features: HandFeatures; queries: Float32Array }

export interface BenchOptions {
  /** Backends or labelled variants to measure (default: DEFAULT_VARIANTS). `brute` is always measured first. */
  variants?: Array<SearchBackend | BenchVariant>;
  /** Timed passes over the queries (default 3) after one untimed warm-up pass. */
  reps?: number;
  /** Distance threshold for every query (default Infinity: pure k-NN, so recall@k is well defined). */
  maxDist?: number;
  /** Per-variant time budget in ms for the timed passes (default 4000): slow backends time fewer queries. */
  budgetMs?: number;
  /** Garbage collector (node --expose-gc, or loadGc()): enables the allocation column. */
  gc?: () => void;
}

export interface BenchRow {
  /** The backend measured; the first row of a backend is its default configuration. */
  backend: SearchBackend;
  /** Backend and options, e.g. "flat-kdtree C32". */
  label: string;
  options?: SearchOptions;
  buildMs: number;
  medianUs: number;
  p99Us: number;
  /**
   * p99 over queries of each query's fastest repetition: the hard queries' cost without the machine's
   * sporadic stalls (preemption on a shared machine), which dominate p99Us.
   */
  p99BestUs: number;
  recall: number;
  speedupVsBrute: number;
  /** Timed queries (over all folds and passes). */
  queries: number;
  exact: boolean;
  /**
   * Young-generation bytes per query over a pass of ~150 ms (the least of three) after a full GC: ≈ 0 means no allocation
   * (a lower bound if the pass itself triggered a scavenge); null without gc.
   */
  heapBytesPerQuery: number | null;
}

/** One row per backend with its defaults (first), plus the approximate flat-kdtree mode. */
export const DEFAULT_VARIANTS: BenchVariant[] = [
  { label: 'brute', backend: 'brute' },
  { label: 'brute-abandon', backend: 'brute-abandon' },
  { label: 'kdtree-js', backend: 'kdtree-js' },
  { label: 'kdtree-js-pca C32', backend: 'kdtree-js-pca', options: { candidates: 32 } },
  { label: 'pca-scan C32', backend: 'pca-scan', options: { candidates: 32 } },
  { label: 'flat-kdtree exact', backend: 'flat-kdtree' }, // its defaults: exact
  { label: 'flat-kdtree C32', backend: 'flat-kdtree', options: { exact: false, candidates: 32 } },
  { label: 'mnemonist-kdtree', backend: 'mnemonist-kdtree' },
];

export function benchSearch(features: HandFeatures, queries: Float32Array, k: number, opts: BenchOptions = {}): BenchRow[] {
  return benchSearchFolds([{ features, queries }], k, opts);
}

/** Builds every variant per fold, times all folds' queries together, and compares each result with brute's. */
export function benchSearchFolds(folds: BenchFold[], k: number, opts: BenchOptions = {}): BenchRow[] {
  const variants = (opts.variants ?? DEFAULT_VARIANTS).map((v) => (typeof v === 'string' ? { label: v, backend: v } : v));
  if (variants[0]?.backend !== 'brute' || variants[0].options !== undefined) variants.unshift({ label: 'brute', backend: 'brute' });
  const reps = opts.reps ?? 3, maxDist = opts.maxDist ?? Infinity, budgetMs = opts.budgetMs ?? 4000;
  const gc = opts.gc ?? (globalThis as { gc?: () => void }).gc;
  const outRows = new Int32Array(Math.max(1, k)), outDist = new Float32Array(Math.max(1, k));

  // Reference results: brute on every fold's queries.
  const refCount: Int32Array[] = [], refKth: Float32Array[] = [];
  for (const fold of folds) {
    const brute = buildIndex('brute', fold.features);
    const q = fold.queries.length / fold.features.dims;
    const counts = new Int32Array(q), kth = new Float32Array(q);
    for (let i = 0; i < q; i++) {
      const m = brute.query(fold.queries.subarray(i * fold.features.dims, (i + 1) * fold.features.dims), k, maxDist, outRows, outDist);
      counts[i] = m; kth[i] = m > 0 ? outDist[m - 1] : 0;
    }
    refCount.push(counts); refKth.push(kth);
  }

  const rows: BenchRow[] = [];
  for (const v of variants) {
    let buildMs = 0, hits = 0, wanted = 0, heapBytes = 0, heapQueries = 0, exact = true;
    const times: number[] = [], best: number[] = [];
    const perFoldBudget = budgetMs / folds.length;
    folds.forEach((fold, f) => {
      const dims = fold.features.dims, q = fold.queries.length / dims;
      const t0 = performance.now();
      const index = buildIndex(v.backend, fold.features, v.options);
      buildMs += performance.now() - t0;
      exact &&= index.exact === true;
      // Copy each query into one buffer: a subarray view per query would be an allocation of the harness's own.
      const qbuf = new Float32Array(dims), all = fold.queries;
      const query = (i: number): number => {
        for (let d = 0, o = i * dims; d < dims; d++) qbuf[d] = all[o + d];
        return index.query(qbuf, k, maxDist, outRows, outDist);
      };
      // Warm-up (untimed) and recall over all queries.
      const tw = performance.now();
      for (let i = 0; i < q; i++) {
        const m = query(i);
        if (refCount[f][i] === 0) continue;
        wanted += refCount[f][i];
        // A found row counts if it is no farther than brute's k-th: tie-proof, and results are exact distances.
        for (let j = 0; j < m; j++) if (outDist[j] <= refKth[f][i]) hits++;
        if (performance.now() - tw > perFoldBudget && i >= 30) break;
      }
      // Young-generation growth over one pass after a full collection: per-query garbage lands there first,
      // while the JIT's code and feedback go to other spaces, so ≈ 0 means the queries allocate nothing.
      // Two passes, the smaller counts: the first can still hold the optimising JIT's one-off garbage.
      if (gc !== undefined && q > 0) {
        // ~150 ms per pass (50 … 1000 queries, cycling), three passes, the least counts.
        const perQuery = (performance.now() - tw) / q;
        const m = Math.max(50, Math.min(1000, Math.round(150 / Math.max(perQuery, 1e-3))));
        let least = Infinity;
        for (let pass = 0; pass < 3; pass++) {
          gc();
          const b0 = newSpaceUsed(), h0 = newSpaceUsed(); // b0 → h0: what reading the statistics costs
          for (let i = 0; i < m; i++) query(i % q);
          least = Math.min(least, newSpaceUsed() - h0 - (h0 - b0));
        }
        heapBytes += least; heapQueries += m;
      }
      const start = performance.now();
      const fastest = new Float64Array(q).fill(Infinity);
      for (let r = 0; r < reps; r++) {
        for (let i = 0; i < q; i++) {
          const a = performance.now();
          query(i);
          const t = performance.now() - a;
          times.push(t);
          if (t < fastest[i]) fastest[i] = t;
          if (a - start > perFoldBudget && times.length >= 30) break;
        }
        if (performance.now() - start > perFoldBudget) break;
      }
      for (const t of fastest) if (t !== Infinity) best.push(t);
    });
    times.sort((a, b) => a - b);
    best.sort((a, b) => a - b);
    const pct = (xs: number[], p: number) => xs[Math.min(xs.length - 1, Math.floor(p * xs.length))] * 1000;
    const at = (p: number) => pct(times, p);
    rows.push({
      backend: v.backend, label: v.label, options: v.options, buildMs: buildMs / folds.length, medianUs: at(0.5), p99Us: at(0.99), p99BestUs: pct(best, 0.99),
      recall: wanted > 0 ? Math.min(1, hits / wanted) : 1, speedupVsBrute: 0, queries: times.length, exact,
      heapBytesPerQuery: gc !== undefined && heapQueries > 0 ? Math.max(0, heapBytes / heapQueries) : null,
    });
  }
  const bruteUs = rows[0].medianUs;
  for (const r of rows) r.speedupVsBrute = bruteUs / r.medianUs;
  return rows;
}

/**
 * Leave-one-group-out folds: for each chosen group (a trial), the index holds every row of the other groups and
 * the queries are the group's rows that pass `isQuery` (e.g. un-augmented windows).
 */
export function leaveOneGroupOut(features: HandFeatures, rowGroup: Int32Array, groups: number[], isQuery: (row: number) => boolean = () => true): BenchFold[] {
  const dims = features.dims;
  return groups.map((g) => {
    const sub = subsetFeatures(features, (r) => rowGroup[r] !== g);
    const qRows: number[] = [];
    for (let r = 0; r < features.n; r++) if (rowGroup[r] === g && isQuery(r)) qRows.push(r);
    const queries = new Float32Array(qRows.length * dims);
    qRows.forEach((r, i) => queries.set(features.features.subarray(r * dims, (r + 1) * dims), i * dims));
    return { features: sub.features, queries };
  });
}

/** A fixed-width text table of bench rows. */
export function formatTable(rows: BenchRow[]): string {
  const head = ['backend', 'build ms', 'median µs', 'p99 µs', 'p99 best-of µs', 'recall', 'speed-up', 'exact', 'alloc B/q', 'queries'];
  const body = rows.map((r) => [r.label, r.buildMs.toFixed(1), r.medianUs.toFixed(1), r.p99Us.toFixed(1), r.p99BestUs.toFixed(1), r.recall.toFixed(4),
    r.speedupVsBrute.toFixed(2) + '×', r.exact ? 'yes' : 'no', r.heapBytesPerQuery === null ? '–' : r.heapBytesPerQuery.toFixed(0), String(r.queries)]);
  const widths = head.map((h, i) => Math.max(h.length, ...body.map((b) => b[i].length)));
  const line = (cells: string[]) => '| ' + cells.map((c, i) => (i === 0 ? c.padEnd(widths[i]) : c.padStart(widths[i]))).join(' | ') + ' |';
  return [line(head), '|' + widths.map((w, i) => (i === 0 ? ':' : '') + '-'.repeat(w + 1) + (i === 0 ? '' : ':')).join('|') + '|', ...body.map(line)].join('\n');
}
