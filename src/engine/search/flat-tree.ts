// A KD-tree over flat typed arrays (no object per node): the structure behind `flat-kdtree`.
//
// Nodes are numbered in depth-first order, so a node's left child is node + 1 and only the right child is
// stored. Each node covers a contiguous range [start, end) of the permuted rows and keeps its bounding box
// (min and max per coordinate, interleaved), which gives a tighter lower bound than the split planes alone.
// Splits are at the median of the coordinate with the widest spread among the first `splitCoords` (the
// leading principal components), so leaves hold between leafSize/2 and leafSize rows and the depth is
// ≈ log2(2n / leafSize). Why not split on any coordinate: with ~10 levels a tree over 15 coordinates splits
// each about once and every box stays wide in most of them; splitting the 3–4 leading components over and
// over gives boxes that are tight where the data varies most (on basketball: half the rows visited). The boxes
// still cover every coordinate, so the bound uses all of them. The build is deterministic (median-of-three
// quickselect).

export interface FlatTree {
  nodes: number;
  depth: number;
  /** Row permutation: perm[i] is the original row stored at position i. */
  perm: Int32Array;
  start: Int32Array;
  end: Int32Array;
  /** Right child, or −1 for a leaf. */
  right: Int32Array;
  /** nodes × coords × 2: box[(node·coords + c)·2] = min, +1 = max. */
  box: Float32Array;
}

export function buildFlatTree(points: Float32Array, n: number, coords: number, leafSize: number, splitCoords = coords): FlatTree {
  const perm = new Int32Array(n);
  for (let i = 0; i < n; i++) perm[i] = i;
  const start: number[] = [], end: number[] = [], right: number[] = [], boxes: number[] = [];
  let depth = 0;
  const build = (lo: number, hi: number, level: number): number => {
    const node = start.length;
    start.push(lo); end.push(hi); right.push(-1);
    if (level > depth) depth = level;
    let widest = 0, spread = -1;
    for (let c = 0; c < coords; c++) {
      let min = Infinity, max = -Infinity;
      for (let i = lo; i < hi; i++) { const v = points[perm[i] * coords + c]; if (v < min) min = v; if (v > max) max = v; }
      if (hi === lo) { min = 0; max = 0; }
      boxes.push(min, max);
      if (c < splitCoords && max - min > spread) { spread = max - min; widest = c; }
    }
    if (hi - lo > leafSize && spread > 0) {
      const mid = (lo + hi) >> 1;
      select(points, coords, widest, perm, lo, hi - 1, mid);
      build(lo, mid, level + 1);
      right[node] = build(mid, hi, level + 1);
    }
    return node;
  };
  build(0, n, 0);
  return {
    nodes: start.length, depth, perm,
    start: Int32Array.from(start), end: Int32Array.from(end), right: Int32Array.from(right),
    box: Float32Array.from(boxes),
  };
}

/** Reorder perm[lo … hi] so that perm[k] holds the k-th smallest key and smaller keys come before it. */
function select(points: Float32Array, coords: number, c: number, perm: Int32Array, lo: number, hi: number, k: number): void {
  const key = (i: number): number => points[perm[i] * coords + c];
  const swap = (i: number, j: number): void => { const t = perm[i]; perm[i] = perm[j]; perm[j] = t; };
  while (hi > lo) {
    // Median of three as the pivot, moved to lo.
    const m = (lo + hi) >> 1;
    if (key(m) < key(lo)) swap(m, lo);
    if (key(hi) < key(lo)) swap(hi, lo);
    if (key(hi) < key(m)) swap(hi, m);
    swap(lo, m);
    const pivot = key(lo);
    // Hoare partition.
    let i = lo, j = hi + 1;
    for (;;) {
      do i++; while (i <= hi && key(i) < pivot);
      do j--; while (key(j) > pivot);
      if (i >= j) break;
      swap(i, j);
    }
    swap(lo, j);
    if (j === k) return;
    if (j < k) lo = j + 1; else hi = j - 1;
  }
}
