// The second stage of the approximate PCA backends: the candidates of the broad phase, re-ranked exactly on
// the full features with early abandon against the k-th best so far.
import { R_BOUND, type KnnHeap } from './heap.ts';
import { sqDistWithin } from './distance.ts';

/**
 * Push every candidate of `cand` (whose rows index `data`) into `heap` with its full distance.
 * `ids` maps a candidate's row in `data` to the id reported (null: the row itself).
 */
export function rerank(cand: KnnHeap, q: Float32Array, data: Float32Array, dims: number, ids: Int32Array | null, heap: KnnHeap): void {
  const rows = cand.row, reg = heap.reg;
  for (let j = 0, m = cand.size; j < m; j++) {
    const r = rows[j];
    if (sqDistWithin(q, data, r * dims, dims, reg, R_BOUND)) heap.push(ids === null ? r : ids[r]);
  }
}
