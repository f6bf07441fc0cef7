// `pca-scan`: a flat scan of every row's PCA coordinates (a dozen floats instead of 81, with early abandon)
// keeps the C rows nearest in PCA space, which are then re-ranked exactly on the full features.
// Approximate: a true neighbour whose distance lives mostly outside the PCA subspace can be missed.
import type { HandFeatures } from '../dbtypes.ts';
import type { KnnIndex, SearchOptions } from './index-types.ts';
import { KnnHeap, R_BOUND } from './heap.ts';
import { smallWithin } from './distance.ts';
import { buildProjection, projectInto, roundingMargin } from './pca.ts';
import { candidatesOf, checkFeatures, pcaDimsOf, rowMapOf } from './common.ts';
import { rerank } from './rerank.ts';

export const PCA_SCAN_DEFAULT_CANDIDATES = 32;

export function buildPcaScan(features: HandFeatures, options?: SearchOptions): KnnIndex {
  checkFeatures(features);
  const { n, dims } = features;
  const rowMap = rowMapOf(features, options);
  const proj = buildProjection(features, pcaDimsOf(features, options), options?.residualBlocks ?? 0);
  const B = proj.coords, pts = proj.points, data = features.features;
  const C = candidatesOf(options, PCA_SCAN_DEFAULT_CANDIDATES);
  const qp = new Float64Array(B), scratch = new Float64Array(dims);
  const cand = new KnnHeap(C, roundingMargin(proj)), heap = new KnnHeap(16);
  const creg = cand.reg;
  return {
    backend: 'pca-scan', rows: n, exact: false,
    query(q, k, maxDist, outRows, outDist) {
      if (!heap.start(k, n, maxDist)) return 0;
      projectInto(proj, q, 0, scratch, qp);
      cand.startLowerBound(Math.min(Math.max(C, heap.capacity), n), maxDist);
      for (let r = 0, o = 0; r < n; r++, o += B) if (smallWithin(qp, pts, o, B, creg, R_BOUND)) cand.push(r);
      rerank(cand, q, data, dims, null, heap);
      return heap.emit(maxDist, rowMap, outRows, outDist);
    },
  };
}
