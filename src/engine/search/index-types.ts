// One search interface, several backends (exact scan, kd-tree-javascript, flat KD-tree, PCA scan …).
// The accentuation pipeline only ever sees KnnIndex, so the backend is a live, per-database choice.
import type { HandFeatures } from '../dbtypes.ts';

export type SearchBackend = 'brute' | 'brute-abandon' | 'kdtree-js' | 'kdtree-js-pca' | 'pca-scan' | 'flat-kdtree' | 'mnemonist-kdtree';

export interface SearchOptions {
  /** Candidates found in the PCA broad phase and re-ranked on the full features (PCA backends). */
  candidates?: number;
  /**
   * Original row ids (strictly increasing, one per row of the indexed features), e.g. subsetFeatures().rowMap.
   * When given, query() reports rowMap[row] instead of the row of the subset, so an index built on a
   * held-out subset needs no special case downstream.
   */
  rowMap?: Int32Array;
  /** flat-kdtree: exact branch-and-bound on the PCA lower bound (true) or C candidates re-ranked (false). */
  exact?: boolean;
  /** PCA backends: how many of the database's PCA components to use (default: all, features.pcaDims). */
  pcaDims?: number;
  /** flat-kdtree: most rows per leaf bucket. */
  leafSize?: number;
  /** flat-kdtree: split only on the first this-many PCA coordinates (the leading components). */
  splitDims?: number;
  /**
   * PCA backends: append the norms of the PCA residual over this many contiguous blocks of dims as extra
   * coordinates (0 = plain PCA). Keeps the PCA distance a lower bound of the full distance, and tightens it.
   */
  residualBlocks?: number;
}

export interface KnnIndex {
  readonly backend: SearchBackend;
  readonly rows: number;
  /** True when query() returns exactly what the brute-force scan returns (up to exact distance ties). */
  readonly exact?: boolean;
  /**
   * The up-to-k nearest rows to `query` (a full normalised feature row, `dims` floats) whose full-feature
   * L2 distance is at most `maxDist` (use Infinity for no threshold). Writes row indices and Euclidean
   * distances, nearest first, into outRows/outDist (length ≥ k) and returns how many it found.
   * Must not allocate.
   */
  query(query: Float32Array, k: number, maxDist: number, outRows: Int32Array, outDist: Float32Array): number;
}

export type IndexBuilder = (features: HandFeatures, options?: SearchOptions) => KnnIndex;
