// `flat-kdtree`: the flat KD-tree (flat-tree.ts) over the PCA coordinates (pca.ts), with the rows' full
// features copied in tree order so a leaf's rows are contiguous in memory.
//
// Two query modes over the same tree:
// - exact (default): branch-and-bound. The distance in the PCA coordinates (plus residual norms) is a lower
//   bound of the full distance, so a box or a row whose lower bound exceeds the current k-th best full distance
//   cannot hold a better row and is skipped; every other row of a visited leaf gets its full distance (with
//   early abandon). Nothing is approximated, so the result is brute's.
// - approximate (exact: false): the C rows nearest in the PCA coordinates, then re-ranked on the full features,
//   like pca-scan but with the tree instead of a scan.
// Everything a query touches (the projected query, the traversal stack, the heaps) is allocated at build time.
//
// Why the traversal is one module-level function over a FlatKdState instead of closures in the builder: V8
// specialises a closure's code on its captured values only while a single closure of that function exists. The
// first index built ran ~20% faster than every later one (measured: 46 against 56 µs per query on basketball),
// and the app always has two (one per hand). Locals loaded once from an object of one fixed shape give every
// index the same code, and the box and row bounds are written inline so no call sits in the inner loops
// except the full distance and the heap push.
import type { HandFeatures } from '../dbtypes.ts';
import type { KnnIndex, SearchOptions } from './index-types.ts';
import { KnnHeap, R_BOUND, R_IN, R_LB } from './heap.ts';
import { sqDist, sqDistWithin } from './distance.ts';
import { buildProjection, projectInto, roundingMargin, type Projection } from './pca.ts';
import { buildFlatTree } from './flat-tree.ts';
import { candidatesOf, checkFeatures, pcaDimsOf, rowMapOf } from './common.ts';
import { rerank } from './rerank.ts';

// Measured on basketball (docs/search.md): a fresh 16-component PCA of the indexed rows (the database stores
// 12), splits on the 4 leading components and 48-row leaves took the engine's own queries from 0.18× to 0.10×
// the brute-force scan (issue 16; the build costs more, but the Worker builds the trees off the critical
// path); one residual-norm coordinate leaves the median as it is and cuts the p99 (the far queries, whose
// distance lies mostly outside the PCA subspace, are the ones it prunes).
export const FLAT_KDTREE_DEFAULTS = { leafSize: 48, residualBlocks: 1, candidates: 32, exact: true, splitDims: 4, pcaDims: 16 };

/** Everything one index's queries read, in one object shape shared by all indexes. */
class FlatKdState {
  constructor(
    readonly B: number,
    readonly dims: number,
    /** n × B coordinates, tree order. */
    readonly pts: Float32Array,
    /** n × dims full features, tree order. */
    readonly full: Float32Array,
    /** Row id of each tree position. */
    readonly ids: Int32Array,
    readonly start: Int32Array,
    readonly end: Int32Array,
    readonly right: Int32Array,
    readonly box: Float32Array,
    /** The query's coordinates. */
    readonly qp: Float64Array,
    readonly stackNode: Int32Array,
    readonly stackLb: Float64Array,
  ) {}
}

/**
 * Depth-first traversal, nearer child first. `exactHeap` non-null: exact mode, rows are pushed there by full
 * distance and pruned by its R_LB (k-th best + margin). Otherwise rows (tree positions) are pushed into `cand`
 * by coordinate distance and pruned by its R_BOUND.
 */
function traverse(s: FlatKdState, q: Float32Array, exactHeap: KnnHeap | null, cand: KnnHeap): void {
  const B = s.B, dims = s.dims, pts = s.pts, full = s.full, ids = s.ids, start = s.start, end = s.end;
  const right = s.right, box = s.box, qp = s.qp, stackNode = s.stackNode, stackLb = s.stackLb;
  const exact = exactHeap !== null;
  const reg = exact ? exactHeap.reg : cand.reg, slot = exact ? R_LB : R_BOUND;
  stackNode[0] = 0; stackLb[0] = 0;
  let sp = 1;
  while (sp > 0) {
    sp--;
    const node = stackNode[sp];
    let limit = reg[slot];
    if (stackLb[sp] > limit) continue; // the bound tightened since this node was pushed
    const rc = right[node];
    if (rc >= 0) {
      // Squared distances from the query to both children's boxes, abandoned past the limit.
      // Both boxes together, one coordinate at a time, until both exceed the limit.
      const lc = node + 1;
      let dl = 0, dr = 0;
      for (let c = 0, ol = lc * B * 2, or = rc * B * 2; c < B; c++, ol += 2, or += 2) {
        const v = qp[c];
        const lo = box[ol], hi = box[ol + 1], ro = box[or], rh = box[or + 1];
        const d = v < lo ? lo - v : v > hi ? v - hi : 0;
        const e = v < ro ? ro - v : v > rh ? v - rh : 0;
        dl += d * d; dr += e * e;
        if (dl > limit && dr > limit) break;
      }
      // Push the farther first so the nearer is searched first.
      if (dl <= dr) {
        if (dr <= limit) { stackNode[sp] = rc; stackLb[sp] = dr; sp++; }
        if (dl <= limit) { stackNode[sp] = lc; stackLb[sp] = dl; sp++; }
      } else {
        if (dl <= limit) { stackNode[sp] = lc; stackLb[sp] = dl; sp++; }
        if (dr <= limit) { stackNode[sp] = rc; stackLb[sp] = dr; sp++; }
      }
      continue;
    }
    for (let i = start[node], e = end[node]; i < e; i++) {
      // The first three coordinates (the leading components) decide most rows: no test in between.
      const o = i * B;
      let l = 0, c = 0;
      if (B >= 3) {
        const a0 = qp[0] - pts[o], a1 = qp[1] - pts[o + 1], a2 = qp[2] - pts[o + 2];
        l = a0 * a0 + a1 * a1 + a2 * a2;
        if (l > limit) continue;
        c = 3;
      }
      for (; c < B; c++) {
        const a = qp[c] - pts[o + c];
        l += a * a;
        if (l > limit) break;
      }
      if (l > limit) continue;
      if (exact) {
        if (sqDistWithin(q, full, i * dims, dims, reg, R_BOUND)) { exactHeap.push(ids[i]); limit = reg[R_LB]; }
      } else {
        reg[R_IN] = l;
        cand.push(i);
        limit = reg[R_BOUND];
      }
    }
  }
}

export function buildFlatKdTree(features: HandFeatures, options?: SearchOptions): KnnIndex {
  checkFeatures(features);
  const { n, dims } = features;
  const rowMap = rowMapOf(features, options);
  const exact = options?.exact ?? FLAT_KDTREE_DEFAULTS.exact;
  const leafSize = Math.max(1, Math.floor(options?.leafSize ?? FLAT_KDTREE_DEFAULTS.leafSize));
  const C = candidatesOf(options, FLAT_KDTREE_DEFAULTS.candidates);
  const pcaDims = pcaDimsOf(features, { pcaDims: Math.min(features.dims, options?.pcaDims ?? FLAT_KDTREE_DEFAULTS.pcaDims) });
  const proj: Projection = buildProjection(features, pcaDims, options?.residualBlocks ?? FLAT_KDTREE_DEFAULTS.residualBlocks);
  const B = proj.coords;
  const splitDims = Math.max(1, Math.min(B, Math.floor(options?.splitDims ?? FLAT_KDTREE_DEFAULTS.splitDims)));
  const tree = buildFlatTree(proj.points, n, B, leafSize, splitDims);
  const perm = tree.perm;

  // Tree-ordered copies: coordinates, full features, and the row id each position stands for.
  const pts = new Float32Array(n * B), full = new Float32Array(n * dims), ids = new Int32Array(n);
  for (let i = 0; i < n; i++) {
    const r = perm[i];
    pts.set(proj.points.subarray(r * B, (r + 1) * B), i * B);
    full.set(features.features.subarray(r * dims, (r + 1) * dims), i * dims);
    ids[i] = r;
  }
  // Depth-first, nearer child popped first: at most one pending sibling per level (depth + 1 entries).
  const state = new FlatKdState(B, dims, pts, full, ids, tree.start, tree.end, tree.right, tree.box,
    new Float64Array(B), new Int32Array(tree.depth + 2), new Float64Array(tree.depth + 2));
  const scratch = new Float64Array(dims);
  // The exact heap's R_LB is its k-th best full distance mapped to the lower-bound space (+ margin).
  const margin = roundingMargin(proj);
  const heap = new KnnHeap(16, margin), cand = new KnnHeap(C, margin);
  // Warm start (exact mode): the last query's result rows, and each row's tree position. Consecutive
  // frames' queries are close, so the last k rows' distances to the new query bound its k-th nearest
  // tightly from the start, and the traversal prunes from the first node. Still exact: those k rows exist,
  // so the k nearest lie within the largest of their distances.
  const posOf = new Int32Array(n);
  for (let i = 0; i < n; i++) posOf[ids[i]] = i;
  let last = new Int32Array(16), lastCount = 0;

  return {
    backend: 'flat-kdtree', rows: n, exact,
    query(q, k, maxDist, outRows, outDist) {
      if (!heap.start(k, n, maxDist)) return 0;
      projectInto(proj, q, 0, scratch, state.qp);
      if (exact) {
        const kk = heap.capacity, reg = heap.reg;
        if (lastCount >= kk) {
          let worst = 0;
          for (let m = 0; m < kk; m++) { sqDist(q, full, posOf[last[m]] * dims, dims, reg); if (reg[R_IN] > worst) worst = reg[R_IN]; }
          reg[R_IN] = worst;
          heap.tighten();
        }
        traverse(state, q, heap, cand);
        // Remember this result (tree row ids, nearest first once emitted) for the next query.
        if (last.length < heap.size) last = new Int32Array(heap.size); // only when k grows
      } else {
        cand.startLowerBound(Math.min(Math.max(C, heap.capacity), n), maxDist);
        traverse(state, q, null, cand);
        rerank(cand, q, full, dims, ids, heap);
      }
      const found = heap.emit(maxDist, rowMap, outRows, outDist);
      if (exact) { for (let m = 0; m < heap.size; m++) last[m] = heap.row[m]; lastCount = heap.size; }
      return found;
    },
  };
}
