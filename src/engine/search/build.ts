// Entry point of the search: buildIndex(backend, features) → KnnIndex. See docs/search.md for the
// measurements behind DEFAULT_BACKEND.
import type { HandFeatures } from '../dbtypes.ts';
import type { IndexBuilder, KnnIndex, SearchBackend, SearchOptions } from './index-types.ts';
import { buildBrute, buildBruteAbandon } from './brute.ts';
import { buildKdTreeJs, buildKdTreeJsPca } from './kdtree-js.ts';
import { buildPcaScan } from './pca-scan.ts';
import { buildFlatKdTree } from './flat-kdtree.ts';
import { buildMnemonistKdTree } from './mnemonist-kdtree.ts';

export { subsetFeatures } from './subset.ts';

export const BUILDERS: Record<SearchBackend, IndexBuilder> = {
  'brute': buildBrute,
  'brute-abandon': buildBruteAbandon,
  'kdtree-js': buildKdTreeJs,
  'kdtree-js-pca': buildKdTreeJsPca,
  'pca-scan': buildPcaScan,
  'flat-kdtree': buildFlatKdTree,
  'mnemonist-kdtree': buildMnemonistKdTree,
};

export const BACKENDS = Object.keys(BUILDERS) as SearchBackend[];

/** The exact flat KD-tree: exact results, fastest on the measured databases (docs/search.md). */
export const DEFAULT_BACKEND: SearchBackend = 'flat-kdtree';

export function buildIndex(backend: SearchBackend, features: HandFeatures, options?: SearchOptions): KnnIndex {
  const builder = BUILDERS[backend];
  if (builder === undefined) throw new Error(`unknown search backend "${backend}"; known: ${BACKENDS.join(', ')}`);
  return builder(features, options);
}
