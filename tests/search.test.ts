// The k-NN search backends (src/engine/search): exactness against brute force, recall of the approximate
// backends on realistic held-out queries, the distance threshold, subsets with original row ids, no allocation
// per query, determinism. Synthetic features (smooth hand paths + capture jitter) stand in for a database.
import { describe, expect, it, beforeAll } from 'vitest';
import { getHeapSpaceStatistics } from 'node:v8';
import type { HandFeatures } from '../src/engine/dbtypes.ts';
import type { KnnIndex, SearchBackend, SearchOptions } from '../src/engine/search/index-types.ts';
import { BACKENDS, DEFAULT_BACKEND, buildIndex, subsetFeatures } from '../src/engine/search/build.ts';
import { syntheticDatabase, makeRng, type SyntheticDatabase } from '../src/engine/search/synthetic.ts';
import { buildProjection, jacobiEigen, principalComponents, projectInto } from '../src/engine/search/pca.ts';
import { loadGc } from '../src/engine/search/gc.ts';

const DIMS = 81;

interface Fold { db: HandFeatures; rowMap: Int32Array; queries: Float32Array[] }

/** Leave-one-clip-out: index every other clip, query with the held-out clip's un-augmented windows. */
function holdOut(s: SyntheticDatabase, clip: number, maxQueries = Infinity): Fold {
  const sub = subsetFeatures(s.features, (r) => s.rowClip[r] !== clip);
  const queries: Float32Array[] = [];
  for (let r = 0; r < s.features.n && queries.length < maxQueries; r++) {
    if (s.rowClip[r] === clip && s.rowAug[r] === 1) queries.push(s.features.features.slice(r * DIMS, (r + 1) * DIMS));
  }
  return { db: sub.features, rowMap: sub.rowMap, queries };
}

function run(index: KnnIndex, q: Float32Array, k: number, maxDist = Infinity): { rows: number[]; dist: number[] } {
  const outRows = new Int32Array(Math.max(1, k)), outDist = new Float32Array(Math.max(1, k));
  const m = index.query(q, k, maxDist, outRows, outDist);
  return { rows: Array.from(outRows.subarray(0, m)), dist: Array.from(outDist.subarray(0, m)) };
}

/** Brute force written independently of the engine's kernels: the ground truth for the reference itself. */
function naive(db: HandFeatures, q: Float32Array, k: number, maxDist = Infinity): { rows: number[]; dist: number[] } {
  const all: Array<[number, number]> = [];
  for (let r = 0; r < db.n; r++) {
    let s = 0;
    for (let d = 0; d < DIMS; d++) s += (q[d] - db.features[r * DIMS + d]) ** 2;
    all.push([Math.sqrt(s), r]);
  }
  all.sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  const kept = all.filter(([d]) => Math.fround(d) <= maxDist).slice(0, Math.max(0, k));
  return { rows: kept.map((e) => e[1]), dist: kept.map((e) => e[0]) };
}

const EXACT: Array<{ label: string; backend: SearchBackend; options?: SearchOptions; queries?: number }> = [
  { label: 'brute-abandon', backend: 'brute-abandon' },
  { label: 'kdtree-js', backend: 'kdtree-js', queries: 25 },
  { label: 'mnemonist-kdtree', backend: 'mnemonist-kdtree', queries: 60 },
  { label: 'flat-kdtree (default: exact)', backend: 'flat-kdtree' },
  { label: 'flat-kdtree exact, 3 residual blocks, split on any coordinate', backend: 'flat-kdtree', options: { exact: true, residualBlocks: 3, splitDims: 15 } },
  { label: 'flat-kdtree exact, PCA-4, leaf 1', backend: 'flat-kdtree', options: { exact: true, pcaDims: 4, leafSize: 1 } },
  { label: 'flat-kdtree exact, PCA-2 (fewer than 3 coordinates)', backend: 'flat-kdtree', options: { exact: true, pcaDims: 2, residualBlocks: 0 } },
  { label: 'flat-kdtree exact, plain PCA (no residual norm)', backend: 'flat-kdtree', options: { exact: true, residualBlocks: 0 } },
  { label: 'flat-kdtree exact, PCA-12, 9 residual blocks, leaf 64', backend: 'flat-kdtree', options: { exact: true, residualBlocks: 9, leafSize: 64 } },
  { label: 'flat-kdtree exact, fresh PCA-20', backend: 'flat-kdtree', options: { exact: true, pcaDims: 20 } },
];

const APPROX: Array<{ label: string; backend: SearchBackend; options?: SearchOptions; queries?: number }> = [
  { label: 'pca-scan C32', backend: 'pca-scan', options: { candidates: 32 } },
  { label: 'kdtree-js-pca C32', backend: 'kdtree-js-pca', options: { candidates: 32 }, queries: 80 },
  { label: 'flat-kdtree C32', backend: 'flat-kdtree', options: { exact: false, candidates: 32 } },
];

let synth: SyntheticDatabase;
let folds: Fold[];

beforeAll(() => {
  // ~4.3k windows: 8 clips × 8 s at stride 4 with speed augmentation ×0.5, ×1, ×1.5.
  synth = syntheticDatabase({ seed: 11, clips: 8, seconds: 8, stride: 4 });
  folds = [holdOut(synth, 2), holdOut(synth, 5)];
});

describe('brute (the reference)', () => {
  it('matches an independent naive scan, sorted ascending, with original ids through rowMap', () => {
    const f = folds[0];
    const index = buildIndex('brute', f.db, { rowMap: f.rowMap });
    for (const q of f.queries.slice(0, 40)) {
      const got = run(index, q, 10);
      const want = naive(f.db, q, 10);
      expect(got.rows).toEqual(want.rows.map((r) => f.rowMap[r]));
      got.dist.forEach((d, i) => expect(d).toBeCloseTo(want.dist[i], 5));
      for (let i = 1; i < got.dist.length; i++) expect(got.dist[i]).toBeGreaterThanOrEqual(got.dist[i - 1]);
    }
  });
});

describe.each(EXACT)('exact backend $label', ({ backend, options, queries }) => {
  it.each([1, 5, 10])('returns exactly brute\'s rows and distances, k = %i, with and without a threshold', (k) => {
    for (const f of folds) {
      const brute = buildIndex('brute', f.db, { rowMap: f.rowMap });
      const index = buildIndex(backend, f.db, { ...options, rowMap: f.rowMap });
      expect(index.exact).toBe(true);
      const qs = f.queries.slice(0, queries ?? f.queries.length);
      // A threshold that cuts some queries' results short and empties others.
      const cut = run(brute, qs[0], 10).dist[3];
      for (const q of qs) {
        for (const maxDist of [Infinity, cut]) {
          const want = run(brute, q, k, maxDist), got = run(index, q, k, maxDist);
          expect(got.rows).toEqual(want.rows);
          expect(got.dist).toEqual(want.dist);
        }
      }
    }
  });
});

describe.each(APPROX)('approximate backend $label', ({ backend, options, queries }) => {
  it.each([5, 10])('recall@%i ≥ 0.95 on held-out clips, results are exact distances, sorted', (k) => {
    let hits = 0, wanted = 0;
    for (const f of folds) {
      const brute = buildIndex('brute', f.db);
      const index = buildIndex(backend, f.db, options);
      expect(index.exact).toBe(false);
      for (const q of f.queries.slice(0, queries ?? f.queries.length)) {
        const want = run(brute, q, k), got = run(index, q, k);
        expect(got.rows.length).toBe(want.rows.length);
        const kth = want.dist[want.dist.length - 1];
        for (let i = 0; i < got.rows.length; i++) {
          // Whatever it finds, it reports the true full distance.
          let s = 0;
          for (let d = 0; d < DIMS; d++) s += (q[d] - f.db.features[got.rows[i] * DIMS + d]) ** 2;
          expect(got.dist[i]).toBeCloseTo(Math.sqrt(s), 4);
          if (i > 0) expect(got.dist[i]).toBeGreaterThanOrEqual(got.dist[i - 1]);
          if (got.dist[i] <= kth) hits++;
        }
        wanted += want.rows.length;
      }
    }
    expect(hits / wanted).toBeGreaterThanOrEqual(0.95);
  });
});

describe.each(BACKENDS)('threshold and edge cases: %s', (backend) => {
  it('never returns a row beyond maxDist; 0 when nothing is in range, for maxDist = 0, negative or NaN', () => {
    const f = folds[0];
    const brute = buildIndex('brute', f.db);
    const index = buildIndex(backend, f.db);
    for (const q of f.queries.slice(0, 8)) {
      const d5 = run(brute, q, 5).dist;
      const maxDist = (d5[1] + d5[2]) / 2; // exactly two rows of the 5 nearest are in range
      const got = run(index, q, 5, maxDist);
      expect(got.rows.length).toBeLessThanOrEqual(2);
      for (const d of got.dist) expect(d).toBeLessThanOrEqual(maxDist);
      expect(run(index, q, 5, d5[0] * 0.99).rows).toEqual([]);
      expect(run(index, q, 5, 0).rows).toEqual([]); // a held-out query has no row at distance 0
      expect(run(index, q, 5, -1).rows).toEqual([]);
      expect(run(index, q, 5, NaN).rows).toEqual([]);
      expect(run(index, q, 0).rows).toEqual([]);
    }
  });

  it('maxDist = 0 finds a row identical to the query; a row at exactly maxDist is included', () => {
    const db = folds[0].db;
    const index = buildIndex(backend, db);
    const q = db.features.slice(100 * DIMS, 101 * DIMS);
    const at0 = run(index, q, 3, 0);
    expect(at0.rows).toEqual([100]);
    expect(at0.dist).toEqual([0]);
    const brute = run(buildIndex('brute', db), q, 4);
    const edge = run(index, q, 10, brute.dist[3]); // the 4th distance, as a float32, is itself the threshold
    expect(edge.rows.slice(0, 4)).toEqual(brute.rows);
  });

  it('k larger than the number of rows returns every row, sorted; an empty index returns 0', () => {
    const tiny = subsetFeatures(synth.features, (r) => r % 700 === 3);
    expect(tiny.features.n).toBeGreaterThan(3);
    const index = buildIndex(backend, tiny.features, { rowMap: tiny.rowMap, candidates: 4 });
    const got = run(index, folds[0].queries[0], 50);
    expect([...got.rows].sort((a, b) => a - b)).toEqual(Array.from(tiny.rowMap));
    for (let i = 1; i < got.dist.length; i++) expect(got.dist[i]).toBeGreaterThanOrEqual(got.dist[i - 1]);
    const empty = subsetFeatures(synth.features, () => false);
    expect(buildIndex(backend, empty.features).query(folds[0].queries[0], 5, Infinity, new Int32Array(5), new Float32Array(5))).toBe(0);
  });
});

describe('subsetFeatures', () => {
  it('drops the rows, keeps the normalisation and PCA, and maps subset rows back to original ids', () => {
    const keep = new Uint8Array(synth.features.n);
    for (let r = 0; r < keep.length; r++) keep[r] = synth.rowClip[r] === 3 ? 0 : 1;
    const { features, rowMap } = subsetFeatures(synth.features, keep);
    const dropped = Array.from(synth.rowClip).filter((c) => c === 3).length;
    expect(features.n).toBe(synth.features.n - dropped);
    expect(rowMap.length).toBe(features.n);
    for (let i = 0; i < features.n; i++) {
      expect(synth.rowClip[rowMap[i]]).not.toBe(3);
      if (i > 0) expect(rowMap[i]).toBeGreaterThan(rowMap[i - 1]);
    }
    const i = 1234, r = rowMap[i];
    expect(Array.from(features.features.subarray(i * DIMS, (i + 1) * DIMS))).toEqual(Array.from(synth.features.features.subarray(r * DIMS, (r + 1) * DIMS)));
    const P = features.pcaDims;
    expect(Array.from(features.projected.subarray(i * P, (i + 1) * P))).toEqual(Array.from(synth.features.projected.subarray(r * P, (r + 1) * P)));
    expect(features.pcaComponents).toBe(synth.features.pcaComponents);
    expect(features.scale).toBe(synth.features.scale);
    // Function and mask forms agree.
    expect(Array.from(subsetFeatures(synth.features, (row) => synth.rowClip[row] !== 3).rowMap)).toEqual(Array.from(rowMap));
  });

  it.each(BACKENDS)('an index built on a subset with rowMap reports original ids, never a dropped row: %s', (backend) => {
    const f = folds[1];
    const index = buildIndex(backend, f.db, { rowMap: f.rowMap });
    for (const q of f.queries.slice(0, 5)) {
      const got = run(index, q, 5);
      expect(got.rows.length).toBe(5);
      for (let i = 0; i < got.rows.length; i++) {
        const r = got.rows[i];
        expect(synth.rowClip[r]).not.toBe(5); // the held-out clip
        let s = 0;
        for (let d = 0; d < DIMS; d++) s += (q[d] - synth.features.features[r * DIMS + d]) ** 2;
        expect(got.dist[i]).toBeCloseTo(Math.sqrt(s), 4); // the id is right: its features give the distance
      }
    }
  });

  it('rejects a rowMap of the wrong length or out of order', () => {
    const f = folds[0];
    expect(() => buildIndex('brute', f.db, { rowMap: f.rowMap.subarray(1) })).toThrow();
    const bad = f.rowMap.slice(); bad[5] = bad[4];
    expect(() => buildIndex('flat-kdtree', f.db, { rowMap: bad })).toThrow();
  });
});

describe('ties', () => {
  it.each(['brute-abandon', 'flat-kdtree'] as const)('%s breaks exact distance ties by the lower row, like brute', (backend) => {
    // Every row duplicated three times: every distance is a triple tie.
    const base = subsetFeatures(synth.features, (r) => r % 5 === 0).features;
    const n = base.n * 3, P = base.pcaDims;
    const features = new Float32Array(n * DIMS), projected = new Float32Array(n * P);
    for (let r = 0; r < n; r++) {
      const src = Math.floor(r / 3);
      features.set(base.features.subarray(src * DIMS, (src + 1) * DIMS), r * DIMS);
      projected.set(base.projected.subarray(src * P, (src + 1) * P), r * P);
    }
    const db: HandFeatures = { ...base, n, features, projected };
    const brute = buildIndex('brute', db), index = buildIndex(backend, db);
    for (const q of folds[0].queries.slice(0, 20)) for (const k of [1, 2, 4, 8]) expect(run(index, q, k)).toEqual(run(brute, q, k));
  });
});

describe('allocation', () => {
  // Per-query garbage lands in V8's young generation first; the JIT's code and feedback do not. So after a
  // warm-up and a full GC, young-generation growth over 20k queries measures what the queries allocate.
  const newSpace = () => getHeapSpaceStatistics().find((s) => s.space_name === 'new_space')!.space_used_size;
  const OWN: Array<[string, SearchBackend, SearchOptions | undefined]> = [
    ['brute', 'brute', undefined], ['brute-abandon', 'brute-abandon', undefined], ['pca-scan', 'pca-scan', undefined],
    ['flat-kdtree exact', 'flat-kdtree', { exact: true }], ['flat-kdtree C32', 'flat-kdtree', { exact: false }],
  ];
  it.each(OWN)('%s allocates nothing per query and writes only into the caller\'s arrays', async (_label, backend, options) => {
    const gc = await loadGc();
    expect(gc).not.toBeNull();
    const f = folds[0];
    const db = subsetFeatures(f.db, (r) => r % 10 === 0).features; // ~370 rows (16 leaves of the default tree): 43k queries stay quick
    const index = buildIndex(backend, db, options);
    const outRows = new Int32Array(10), outDist = new Float32Array(10);
    const q = new Float32Array(DIMS);
    const maxDist = 25.5;
    const loop = (m: number) => {
      for (let i = 0; i < m; i++) {
        const src = f.queries[i % f.queries.length];
        for (let d = 0; d < DIMS; d++) q[d] = src[d];
        index.query(q, 10, maxDist, outRows, outDist);
      }
    };
    loop(3000);
    // Two windows of 20k queries: the first can still catch the optimising JIT's own garbage (tens of kB, once);
    // the second is steady state. A single boxed double per query would be 320 kB in each.
    const grown: number[] = [];
    for (let w = 0; w < 2; w++) {
      gc!();
      const before = newSpace();
      loop(20000);
      grown.push(newSpace() - before);
    }
    expect(Math.min(...grown)).toBeLessThan(16 * 1024);
    // The results are in the caller's arrays and stay there: another query into other arrays leaves them alone.
    const m = index.query(f.queries[0], 10, Infinity, outRows, outDist);
    const keepRows = Array.from(outRows.subarray(0, m)), keepDist = Array.from(outDist.subarray(0, m));
    index.query(f.queries[7], 10, Infinity, new Int32Array(10), new Float32Array(10));
    expect(Array.from(outRows.subarray(0, m))).toEqual(keepRows);
    expect(Array.from(outDist.subarray(0, m))).toEqual(keepDist);
  });

  it('the measurement does see a query that allocates (a negative control)', async () => {
    const gc = await loadGc();
    const sink: Float64Array[] = [];
    const leaky = (i: number) => { const a = new Float64Array(2); a[0] = i; sink[i & 7] = a; };
    for (let i = 0; i < 3000; i++) leaky(i);
    gc!();
    const before = newSpace();
    for (let i = 0; i < 20000; i++) leaky(i);
    expect(newSpace() - before).toBeGreaterThan(16 * 1024);
  });
});

describe('determinism', () => {
  it.each(BACKENDS)('two builds of %s give identical results', (backend) => {
    const f = folds[1];
    const a = buildIndex(backend, f.db, { rowMap: f.rowMap }), b = buildIndex(backend, f.db, { rowMap: f.rowMap });
    for (const q of f.queries.slice(0, 10)) expect(run(a, q, 7)).toEqual(run(b, q, 7));
  });

  it('the synthetic database is the same for the same seed', () => {
    const a = syntheticDatabase({ seed: 5, clips: 2, seconds: 2 }), b = syntheticDatabase({ seed: 5, clips: 2, seconds: 2 });
    expect(a.features.features).toEqual(b.features.features);
    expect(a.features.pcaComponents).toEqual(b.features.pcaComponents);
  });
});

describe('PCA lower bound', () => {
  it('Jacobi finds the eigenpairs of a symmetric matrix', () => {
    const rng = makeRng(3), n = 9;
    const m = new Float64Array(n * n);
    for (let i = 0; i < n; i++) for (let j = i; j < n; j++) { m[i * n + j] = rng() - 0.5; m[j * n + i] = m[i * n + j]; }
    const { values, vectors } = jacobiEigen(m, n);
    for (let e = 0; e < n; e++) {
      for (let i = 0; i < n; i++) {
        let av = 0;
        for (let j = 0; j < n; j++) av += m[i * n + j] * vectors[j * n + e];
        expect(av).toBeCloseTo(values[e] * vectors[i * n + e], 10);
      }
    }
  });

  it('the database PCA of the synthetic features is the principal subspace (orthonormal, variance-ordered)', () => {
    const f = synth.features;
    const pca = principalComponents(f.features, f.n, DIMS, 12);
    for (let i = 0; i < 12; i++) {
      for (let j = 0; j < 12; j++) {
        let dot = 0;
        for (let d = 0; d < DIMS; d++) dot += pca.components[i * DIMS + d] * pca.components[j * DIMS + d];
        expect(dot).toBeCloseTo(i === j ? 1 : 0, 10);
      }
      if (i > 0) expect(pca.variances[i]).toBeLessThanOrEqual(pca.variances[i - 1]);
    }
  });

  it.each([0, 1, 3, 9])('distance over PCA coordinates + %i residual norms never exceeds the full distance', (blocks) => {
    const f = synth.features;
    const proj = buildProjection(f, 12, blocks);
    const a = new Float64Array(proj.coords), b = new Float64Array(proj.coords), scratch = new Float64Array(DIMS);
    const rng = makeRng(9);
    let tightest = 0;
    for (let t = 0; t < 2000; t++) {
      const i = Math.floor(rng() * f.n), j = Math.floor(rng() * f.n);
      projectInto(proj, f.features, i * DIMS, scratch, a);
      projectInto(proj, f.features, j * DIMS, scratch, b);
      let lb = 0, full = 0;
      for (let c = 0; c < proj.coords; c++) lb += (a[c] - b[c]) ** 2;
      for (let d = 0; d < DIMS; d++) full += (f.features[i * DIMS + d] - f.features[j * DIMS + d]) ** 2;
      expect(Math.sqrt(lb)).toBeLessThanOrEqual(Math.sqrt(full) + 1e-9);
      if (full > 0) tightest = Math.max(tightest, Math.sqrt(lb / full));
    }
    expect(tightest).toBeGreaterThan(0.5);
  });
});

describe('build', () => {
  it('knows every backend and rejects an unknown one', () => {
    expect(BACKENDS).toEqual(['brute', 'brute-abandon', 'kdtree-js', 'kdtree-js-pca', 'pca-scan', 'flat-kdtree', 'mnemonist-kdtree']);
    expect(BACKENDS).toContain(DEFAULT_BACKEND);
    for (const b of BACKENDS) expect(buildIndex(b, folds[0].db).backend).toBe(b);
    expect(() => buildIndex('nope' as SearchBackend, folds[0].db)).toThrow(/unknown search backend/);
  });

  it('the default backend is exact', () => {
    expect(buildIndex(DEFAULT_BACKEND, folds[0].db).exact).toBe(true);
  });
});

describe('flat-kdtree warm start', () => {
  it('stays exact over query sequences that jump, repeat, shrink and grow k and cross a threshold', () => {
    const s = syntheticDatabase({ seed: 11, clips: 6, seconds: 8, stride: 4 });
    const f = holdOut(s, 2);
    const brute = buildIndex('brute', f.db, { rowMap: f.rowMap });
    const tree = buildIndex('flat-kdtree', f.db, { rowMap: f.rowMap });
    const rng = makeRng(5);
    const qs = f.queries;
    const cut = run(brute, qs[0], 12).dist[6];
    for (let step = 0; step < 300; step++) {
      // Mostly the next query (a frame later), sometimes a jump to any query, sometimes the same one again.
      const u = rng();
      const q = qs[u < 0.6 ? step % qs.length : u < 0.8 ? Math.floor(rng() * qs.length) : Math.max(0, (step - 1) % qs.length)];
      const k = [10, 3, 12, 1, 20][step % 5];
      const maxDist = step % 7 === 0 ? cut : Infinity;
      const want = run(brute, q, k, maxDist), got = run(tree, q, k, maxDist);
      expect(got.rows).toEqual(want.rows);
      expect(got.dist).toEqual(want.dist);
    }
  });
});
