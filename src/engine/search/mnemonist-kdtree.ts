// `mnemonist-kdtree`: mnemonist's KDTree over the full 81-dim features. It does support k-NN in any number of
// dimensions (squared distance over per-axis Float64Arrays, a bounded heap, exact pruning), so it is here for
// comparison. Limits, which is why it is not a contender: it allocates per query (a heap, a tuple per visited
// node, a closure, the result array), has no distance threshold (applied afterwards here), returns labels
// without distances (recomputed for the k results), and cycles split axes by depth, so with ~13 levels it
// only ever splits on the first ~13 of the 81 dims (the oldest positions).
import { KDTree } from 'mnemonist';
import type { HandFeatures } from '../dbtypes.ts';
import type { KnnIndex, SearchOptions } from './index-types.ts';
import { KnnHeap } from './heap.ts';
import { sqDist } from './distance.ts';
import { checkFeatures, rowMapOf } from './common.ts';

export function buildMnemonistKdTree(features: HandFeatures, options?: SearchOptions): KnnIndex {
  checkFeatures(features);
  const { n, dims } = features;
  const rowMap = rowMapOf(features, options);
  const data = features.features;
  const axes: Float64Array[] = [];
  for (let d = 0; d < dims; d++) {
    const axis = new Float64Array(n);
    for (let r = 0; r < n; r++) axis[r] = data[r * dims + d];
    axes.push(axis);
  }
  const tree = n > 0 ? KDTree.fromAxes(axes) : null;
  const heap = new KnnHeap(16);
  return {
    backend: 'mnemonist-kdtree', rows: n, exact: true,
    query(q, k, maxDist, outRows, outDist) {
      if (tree === null || !heap.start(k, n, maxDist)) return 0;
      const found = tree.kNearestNeighbors(heap.capacity, q as unknown as number[]);
      for (let j = 0; j < found.length; j++) {
        const r = found[j];
        sqDist(q, data, r * dims, dims, heap.reg);
        heap.push(r);
      }
      return heap.emit(maxDist, rowMap, outRows, outDist);
    },
  };
}
