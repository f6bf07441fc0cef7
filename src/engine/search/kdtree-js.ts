// kd-tree-javascript backends, kept selectable because the paper's design names a KD-tree and this is the
// library the project started with. `kdtree-js` searches the full 81-dim features (exact); `kdtree-js-pca`
// searches the PCA coordinates for C candidates and re-ranks them on the full features (approximate).
//
// The library allocates on every node it visits (a fresh "linear point" object, result arrays, a heap of
// arrays), so unlike the other backends these queries DO allocate; it cannot be helped from outside.
// Points are float32 views into one buffer, so a result's row is its byte offset / row bytes, no lookup table.
// Its metric is also called with a plain object {0: …, 1: …} for the split-plane distance, so the metric only
// reads a[i] for i < dims. It gets squared distances (the pruning test compares metric values with each other,
// so squared is consistent) computed by the shared kernel, so `kdtree-js` agrees with `brute` exactly.
import kdTreePkg from 'kd-tree-javascript'; // CommonJS/UMD: Node ESM only sees a default export
import type { HandFeatures } from '../dbtypes.ts';
import type { KnnIndex, SearchOptions } from './index-types.ts';
import { KnnHeap, R_IN, R_LIMIT } from './heap.ts';
import { buildProjection, projectInto, roundingMargin } from './pca.ts';
import { candidatesOf, checkFeatures, pcaDimsOf, rowMapOf } from './common.ts';
import { rerank } from './rerank.ts';

const { kdTree } = kdTreePkg;

/**
 * The metric handed to the library: the same arithmetic as distance.ts's sqDist (so `kdtree-js` agrees with
 * `brute` to the bit) but a separate function, because the library calls it with plain objects and Float64Arrays
 * and that would make the shared kernel's element loads polymorphic for every backend (see distance.ts).
 */
function metricSqDist(q: ArrayLike<number>, x: ArrayLike<number>, dims: number): number {
  let s0 = 0, s1 = 0, s2 = 0, i = 0;
  for (; i + 9 <= dims; i += 9) {
    let a = q[i] - x[i], b = q[i + 1] - x[i + 1], c = q[i + 2] - x[i + 2];
    s0 += a * a; s1 += b * b; s2 += c * c;
    a = q[i + 3] - x[i + 3]; b = q[i + 4] - x[i + 4]; c = q[i + 5] - x[i + 5];
    s0 += a * a; s1 += b * b; s2 += c * c;
    a = q[i + 6] - x[i + 6]; b = q[i + 7] - x[i + 7]; c = q[i + 8] - x[i + 8];
    s0 += a * a; s1 += b * b; s2 += c * c;
  }
  for (; i < dims; i++) { const a = q[i] - x[i]; s0 += a * a; }
  return (s0 + s1) + s2;
}

export const KDTREE_JS_PCA_DEFAULT_CANDIDATES = 32;

type Point = Float32Array;

function rowViews(buffer: Float32Array, n: number, dims: number): Point[] {
  const points: Point[] = new Array(n);
  for (let r = 0; r < n; r++) points[r] = buffer.subarray(r * dims, (r + 1) * dims);
  return points;
}

function dimensionKeys(dims: number): Array<keyof Point> {
  return Array.from({ length: dims }, (_, i) => i);
}

export function buildKdTreeJs(features: HandFeatures, options?: SearchOptions): KnnIndex {
  checkFeatures(features);
  const { n, dims } = features;
  const rowMap = rowMapOf(features, options);
  const data = features.features.subarray(0, n * dims);
  const base = data.byteOffset, rowBytes = dims * 4;
  const metric = (a: Point, b: Point): number => metricSqDist(a, b, dims);
  const tree = new kdTree<Point>(rowViews(data, n, dims), metric, dimensionKeys(dims));
  const heap = new KnnHeap(16);
  return {
    backend: 'kdtree-js', rows: n, exact: true,
    query(q, k, maxDist, outRows, outDist) {
      if (!heap.start(k, n, maxDist)) return 0;
      const limit = heap.reg[R_LIMIT];
      // The library skips its threshold when given a falsy one; Infinity means none.
      const found = tree.nearest(q, heap.capacity, limit === Infinity ? undefined : limit);
      for (let j = 0; j < found.length; j++) {
        const [p, d] = found[j];
        heap.reg[R_IN] = d;
        heap.push((p.byteOffset - base) / rowBytes);
      }
      return heap.emit(maxDist, rowMap, outRows, outDist);
    },
  };
}

export function buildKdTreeJsPca(features: HandFeatures, options?: SearchOptions): KnnIndex {
  checkFeatures(features);
  const { n, dims } = features;
  const rowMap = rowMapOf(features, options);
  const proj = buildProjection(features, pcaDimsOf(features, options), options?.residualBlocks ?? 0);
  const B = proj.coords, rowBytes = B * 4;
  const metric = (a: Point, b: Point): number => metricSqDist(a, b, B);
  const tree = new kdTree<Point>(rowViews(proj.points, n, B), metric, dimensionKeys(B));
  const C = candidatesOf(options, KDTREE_JS_PCA_DEFAULT_CANDIDATES);
  const qp = new Float64Array(B), scratch = new Float64Array(dims);
  const cand = new KnnHeap(C, roundingMargin(proj)), heap = new KnnHeap(16);
  return {
    backend: 'kdtree-js-pca', rows: n, exact: false,
    query(q, k, maxDist, outRows, outDist) {
      if (!heap.start(k, n, maxDist)) return 0;
      projectInto(proj, q, 0, scratch, qp);
      const c = Math.min(Math.max(C, heap.capacity), n);
      cand.startLowerBound(c, maxDist);
      const limit = cand.reg[R_LIMIT];
      // The library only reads qp[i]; a Float64Array stands in for the Float32Array points.
      const found = tree.nearest(qp as unknown as Point, c, limit === Infinity ? undefined : limit);
      for (let j = 0; j < found.length; j++) {
        cand.reg[R_IN] = found[j][1];
        cand.push(found[j][0].byteOffset / rowBytes);
      }
      rerank(cand, q, features.features, dims, null, heap);
      return heap.emit(maxDist, rowMap, outRows, outDist);
    },
  };
}
