// Dropping rows from a hand's features, e.g. a held-out trial's windows in the leave-one-trial-out evaluation.
// The subset keeps the database's normalisation and PCA (the evaluation must not re-fit them either), and
// rowMap[i] is the original row of subset row i. Pass rowMap to buildIndex (options.rowMap) and the index
// reports ORIGINAL row ids, so code that looks up poses by row needs no special case.
import type { HandFeatures } from '../dbtypes.ts';

export function subsetFeatures(features: HandFeatures, keepRows: Uint8Array | ((row: number) => boolean)): { features: HandFeatures; rowMap: Int32Array } {
  const { n, dims, pcaDims } = features;
  if (typeof keepRows !== 'function' && keepRows.length !== n) throw new Error(`keepRows has ${keepRows.length} entries for ${n} rows`);
  const keep = typeof keepRows === 'function' ? keepRows : (r: number) => keepRows[r] !== 0;
  const kept: number[] = [];
  for (let r = 0; r < n; r++) if (keep(r)) kept.push(r);
  const rowMap = Int32Array.from(kept);
  const m = rowMap.length;
  const f = new Float32Array(m * dims), p = new Float32Array(m * pcaDims);
  for (let i = 0; i < m; i++) {
    const r = rowMap[i];
    f.set(features.features.subarray(r * dims, (r + 1) * dims), i * dims);
    p.set(features.projected.subarray(r * pcaDims, (r + 1) * pcaDims), i * pcaDims);
  }
  return {
    features: { ...features, n: m, features: f, projected: p },
    rowMap,
  };
}
