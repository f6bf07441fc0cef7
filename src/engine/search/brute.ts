// Exact scans over the full features: `brute`, the reference every other backend is measured against, and
// `brute-abandon`, which stops summing a row once it exceeds the current k-th best (still exact).
import type { HandFeatures } from '../dbtypes.ts';
import type { KnnIndex, SearchOptions } from './index-types.ts';
import { KnnHeap, R_BOUND } from './heap.ts';
import { sqDist, sqDistWithin } from './distance.ts';
import { checkFeatures, rowMapOf } from './common.ts';

export function buildBrute(features: HandFeatures, options?: SearchOptions): KnnIndex {
  checkFeatures(features);
  const { n, dims } = features;
  const data = features.features;
  const rowMap = rowMapOf(features, options);
  const heap = new KnnHeap(16);
  const reg = heap.reg;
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
  checkFeatures(features);
  const { n, dims } = features;
  const data = features.features;
  const rowMap = rowMapOf(features, options);
  const heap = new KnnHeap(16);
  const reg = heap.reg;
  return {
    backend: 'brute-abandon', rows: n, exact: true,
    query(q, k, maxDist, outRows, outDist) {
      if (!heap.start(k, n, maxDist)) return 0;
      for (let r = 0, o = 0; r < n; r++, o += dims) if (sqDistWithin(q, data, o, dims, reg, R_BOUND)) heap.push(r);
      return heap.emit(maxDist, rowMap, outRows, outDist);
    },
  };
}
