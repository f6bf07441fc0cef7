// Small helpers shared by the backend modules.
import type { HandFeatures } from '../dbtypes.ts';
import type { SearchOptions } from './index-types.ts';

/** Validated rowMap from the options (null when rows are reported as they are). */
export function rowMapOf(features: HandFeatures, options: SearchOptions | undefined): Int32Array | null {
  const m = options?.rowMap;
  if (m === undefined) return null;
  if (m.length !== features.n) throw new Error(`rowMap has ${m.length} entries for ${features.n} rows`);
  // Increasing ids keep the (distance, row) tie order the same before and after mapping.
  for (let i = 1; i < m.length; i++) if (m[i] <= m[i - 1]) throw new Error('rowMap must be strictly increasing');
  return m;
}

/** PCA dims to use: the option, clamped to at least 1 (more than the database has means a fresh PCA). */
export function pcaDimsOf(features: HandFeatures, options: SearchOptions | undefined): number {
  const p = options?.pcaDims ?? features.pcaDims;
  if (!(p >= 1 && p <= features.dims)) throw new Error(`pcaDims ${p} outside 1…${features.dims}`);
  return Math.floor(p);
}

export function candidatesOf(options: SearchOptions | undefined, fallback: number): number {
  const c = options?.candidates ?? fallback;
  if (!(c >= 1)) throw new Error(`candidates must be ≥ 1, got ${c}`);
  return Math.floor(c);
}

export function checkFeatures(features: HandFeatures): void {
  if (features.features.length < features.n * features.dims) throw new Error('features shorter than n × dims');
}
