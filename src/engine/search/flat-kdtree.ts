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
import type { HandFeatures } from '../dbtypes.ts';
import type { KnnIndex, SearchOptions } from './index-types.ts';
import { KnnHeap, R_BOUND, R_LB } from './heap.ts';
import { smallWithin, sqDistWithin } from './distance.ts';
import { buildProjection, projectInto, roundingMargin } from './pca.ts';
import { buildFlatTree, boxWithin } from './flat-tree.ts';
import { candidatesOf, checkFeatures, pcaDimsOf, rowMapOf } from './common.ts';
import { rerank } from './rerank.ts';

export const FLAT_KDTREE_DEFAULTS = { leafSize: 24, residualBlocks: 0, candidates: 32, exact: true, splitDims: 3 };

export function buildFlatKdTree(features: HandFeatures, options?: SearchOptions): KnnIndex {
  checkFeatures(features);
  const { n, dims } = features;
  const rowMap = rowMapOf(features, options);
  const exact = options?.exact ?? FLAT_KDTREE_DEFAULTS.exact;
  const leafSize = Math.max(1, Math.floor(options?.leafSize ?? FLAT_KDTREE_DEFAULTS.leafSize));
  const C = candidatesOf(options, FLAT_KDTREE_DEFAULTS.candidates);
  const proj = buildProjection(features, pcaDimsOf(features, options), options?.residualBlocks ?? FLAT_KDTREE_DEFAULTS.residualBlocks);
  const B = proj.coords;
  const splitDims = Math.max(1, Math.min(B, Math.floor(options?.splitDims ?? FLAT_KDTREE_DEFAULTS.splitDims)));
  const tree = buildFlatTree(proj.points, n, B, leafSize, splitDims);
  const { perm, start, end, right, box } = tree;

  // Tree-ordered copies: coordinates, full features, and the row id each position stands for.
  const pts = new Float32Array(n * B), full = new Float32Array(n * dims), ids = new Int32Array(n);
  for (let i = 0; i < n; i++) {
    const r = perm[i];
    pts.set(proj.points.subarray(r * B, (r + 1) * B), i * B);
    full.set(features.features.subarray(r * dims, (r + 1) * dims), i * dims);
    ids[i] = r;
  }

  const margin = roundingMargin(proj);
  const qp = new Float64Array(B), scratch = new Float64Array(dims);
  // Depth-first, nearer child popped first: at most one pending sibling per level.
  const stackNode = new Int32Array(tree.depth + 2), stackLb = new Float64Array(tree.depth + 2);
  const pair = new Float64Array(2);
  // The exact heap's R_LB is its k-th best full distance mapped to the lower-bound space (+ margin).
  const heap = new KnnHeap(16, margin), cand = new KnnHeap(C, margin);

  /** Push the children of `node` that pass reg[slot], nearer on top. Returns the new stack size. */
  function pushChildren(node: number, sp: number, reg: Float64Array, slot: number): number {
    const lc = node + 1, rc = right[node];
    const inL = boxWithin(qp, box, lc, B, reg, slot, pair, 0), inR = boxWithin(qp, box, rc, B, reg, slot, pair, 1);
    if (inL && inR) {
      const leftNearer = pair[0] <= pair[1];
      stackNode[sp] = leftNearer ? rc : lc; stackLb[sp] = leftNearer ? pair[1] : pair[0]; sp++;
      stackNode[sp] = leftNearer ? lc : rc; stackLb[sp] = leftNearer ? pair[0] : pair[1]; sp++;
    } else if (inL) { stackNode[sp] = lc; stackLb[sp] = pair[0]; sp++; }
    else if (inR) { stackNode[sp] = rc; stackLb[sp] = pair[1]; sp++; }
    return sp;
  }

  function queryExact(q: Float32Array): void {
    const reg = heap.reg;
    stackNode[0] = 0; stackLb[0] = 0;
    let sp = 1;
    while (sp > 0) {
      sp--;
      const node = stackNode[sp];
      if (stackLb[sp] > reg[R_LB]) continue; // the bound tightened since this node was pushed
      if (right[node] >= 0) { sp = pushChildren(node, sp, reg, R_LB); continue; }
      for (let i = start[node], e = end[node]; i < e; i++) {
        if (!smallWithin(qp, pts, i * B, B, reg, R_LB)) continue;
        if (sqDistWithin(q, full, i * dims, dims, reg, R_BOUND)) heap.push(ids[i]);
      }
    }
  }

  function queryCandidates(q: Float32Array, maxDist: number): void {
    const reg = cand.reg;
    cand.startLowerBound(Math.min(Math.max(C, heap.capacity), n), maxDist);
    stackNode[0] = 0; stackLb[0] = 0;
    let sp = 1;
    while (sp > 0) {
      sp--;
      const node = stackNode[sp];
      if (stackLb[sp] > reg[R_BOUND]) continue;
      if (right[node] >= 0) { sp = pushChildren(node, sp, reg, R_BOUND); continue; }
      for (let i = start[node], e = end[node]; i < e; i++) if (smallWithin(qp, pts, i * B, B, reg, R_BOUND)) cand.push(i);
    }
    rerank(cand, q, full, dims, ids, heap);
  }

  return {
    backend: 'flat-kdtree', rows: n, exact,
    query(q, k, maxDist, outRows, outDist) {
      if (!heap.start(k, n, maxDist)) return 0;
      projectInto(proj, q, 0, scratch, qp);
      if (exact) queryExact(q); else queryCandidates(q, maxDist);
      return heap.emit(maxDist, rowMap, outRows, outDist);
    },
  };
}
