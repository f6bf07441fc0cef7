// Exact scans over the full features: `brute`, the reference every other backend is measured against, and
// `brute-abandon`, which stops summing a row once it exceeds the current k-th best (still exact).
import type { HandFeatures } from '../dbtypes.ts';
import type { KnnIndex, SearchOptions } from './index-types.ts';
import { KnnHeap, R_BOUND } from './heap.ts';
import { sqDist, sqDistWithin } from './distance.ts';
import { checkFeatures, rowMapOf } from './common.ts';

/** What both scans share: the rows, their original ids, and a result heap with its registers. */
function scanState(features: HandFeatures, options: SearchOptions | undefined) {
  checkFeatures(features);
  const heap = new KnnHeap(16);
  return { n: features.n, dims: features.dims, data: features.features, rowMap: rowMapOf(features, options), heap, reg: heap.reg };
}

export function buildBrute(features: HandFeatures, options?: SearchOptions): KnnIndex {
  const { n, dims, data, rowMap, heap, reg } = scanState(features, options);
  return {
    backend: 'brute', rows: n, exact: true,
    query(q, k, maxDist, outRows, outDist) {
      if (!heap.start(k, n, maxDist)) return 0;
      for (let r = 0, o = 0; r < n; r++, o += dims) {
        sqDist(q, data, o, dims, reg);
        heap.push(r);
      }
      return heap.emit(maxDist, rowMap, outRows, outDist);
    },
  };
}

export function buildBruteAbandon(features: HandFeatures, options?: SearchOptions): KnnIndex {
  const { n, dims, data, rowMap, heap, reg } = scanState(features, options);
  return {
    backend: 'brute-abandon', rows: n, exact: true,
    query(q, k, maxDist, outRows, outDist) {
      if (!heap.start(k, n, maxDist)) return 0;
      for (let r = 0, o = 0; r < n; r++, o += dims) if (sqDistWithin(q, data, o, dims, reg, R_BOUND)) heap.push(r);
      return heap.emit(maxDist, rowMap, outRows, outDist);
    },
  };
}
