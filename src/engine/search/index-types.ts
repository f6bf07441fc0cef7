// One search interface, several backends (exact scan, kd-tree-javascript, flat KD-tree, PCA scan …).
// The accentuation pipeline only ever sees KnnIndex, so the backend is a live, per-database choice.
import type { HandFeatures } from '../dbtypes.ts';

export type SearchBackend = 'brute' | 'brute-abandon' | 'kdtree-js' | 'kdtree-js-pca' | 'pca-scan' | 'flat-kdtree' | 'mnemonist-kdtree';

export interface SearchOptions {
  /** Candidates found in the PCA broad phase and re-ranked on the full features (PCA backends). */
  candidates?: number;
}

export interface KnnIndex {
  readonly backend: SearchBackend;
  readonly rows: number;
  /**
   * The up-to-k nearest rows to `query` (a full normalised feature row, `dims` floats) whose full-feature
   * L2 distance is at most `maxDist` (use Infinity for no threshold). Writes row indices and Euclidean
   * distances, nearest first, into outRows/outDist (length ≥ k) and returns how many it found.
   * Must not allocate.
   */
  query(query: Float32Array, k: number, maxDist: number, outRows: Int32Array, outDist: Float32Array): number;
}

export type IndexBuilder = (features: HandFeatures, options?: SearchOptions) => KnnIndex;
