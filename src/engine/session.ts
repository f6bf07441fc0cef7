// One engine as every host uses it — the Worker, the page, the benchmark and the evaluation: a database,
// its two search indexes, the accentuation pipeline and the IK baseline it blends with and falls back to.
import type { MotionDatabase } from './dbtypes.ts';
import type { BodyCalibration, PoseSolver } from './types.ts';
import type { SearchBackend } from './search/index-types.ts';
import { buildIndex, DEFAULT_BACKEND, subsetFeatures } from './search/build.ts';
import { Accentuator, type AccentParams } from './accentuate.ts';
import { IkSolver } from './ik/index.ts';
import { footStateBits } from './foot-lock.ts';

export type SessionParams = Partial<AccentParams> & { backend?: string };

export interface EngineSession extends PoseSolver {
  readonly db: MotionDatabase;
  readonly accentuator: Accentuator;
  /** The search backend in use. */
  readonly backend: string;
  /** Time the last index build took, ms. */
  readonly buildMs: number;
  /** The last frame's global match weight. */
  readonly matchWeight: number;
  /** The foot lock's state after the last frame (foot-lock.ts footStateBits). */
  readonly footState: number;
  /** The last frame's pose before the wrists were pulled onto the tracked hands. */
  readonly rawPose: Float32Array;
  setParams(p: SessionParams): void;
  /**
   * Leaves one clip's windows (and their augmented copies) out of the search, or only the windows that
   * overlap its frames [from, to) (a held-out part of a single-clip database), or none (null).
   */
  excludeClip(clip: number | null, from?: number, to?: number): void;
  /** Keeps only the windows `keep` marks (null: all): leave-one-trial-out and leave-one-subject-out folds. */
  keepWindows(keep: Uint8Array | null): void;
  /** The windows currently searched (1) and left out (0); null when all are searched. */
  readonly kept: Uint8Array | null;
  /** deferIndex: builds the next deferred hand index; true while one is still pending (Accentuator.upgradeIndex). */
  upgradeIndex(): boolean;
  readonly indexPending: boolean;
}

export const SEARCH_BACKENDS: readonly SearchBackend[] = [
  'brute', 'brute-abandon', 'kdtree-js', 'kdtree-js-pca', 'pca-scan', 'flat-kdtree', 'mnemonist-kdtree',
];

function isBackend(name: string | undefined): name is SearchBackend {
  return !!name && (SEARCH_BACKENDS as readonly string[]).includes(name);
}

/** Builds one hand's index over the windows `keep` marks, reporting original window ids. */
function indexFor(backend: SearchBackend | undefined, features: MotionDatabase['left'], keep: Uint8Array | null) {
  const b = backend ?? DEFAULT_BACKEND;
  if (!keep) return buildIndex(b, features);
  const { features: sub, rowMap } = subsetFeatures(features, keep);
  return buildIndex(b, sub, { rowMap });
}

/**
 * `deferIndex`: the default index is built off the critical path (AccentuatorOptions.deferIndex): the
 * engine answers at once through the exact brute-force scan, the host calls upgradeIndex() between frames.
 */
export function createEngine(db: MotionDatabase, opts: { params?: SessionParams; backend?: string; ik?: PoseSolver; deferIndex?: boolean } = {}): EngineSession {
  const ik = opts.ik ?? new IkSolver();
  let backend: SearchBackend | undefined = isBackend(opts.backend) ? opts.backend : isBackend(opts.params?.backend) ? opts.params.backend as SearchBackend : undefined;
  let keep: Uint8Array | null = null;
  let buildMs = 0;
  const t0 = performance.now();
  const acc = new Accentuator(db, { ik, backend, params: opts.params, buildIndex: indexFor, deferIndex: opts.deferIndex });
  buildMs = performance.now() - t0;

  const rebuild = () => {
    const t = performance.now();
    acc.rebuild(keep, backend);
    buildMs = performance.now() - t;
  };

  return {
    db,
    accentuator: acc,
    get backend() { return acc.backend; },
    get buildMs() { return buildMs; },
    get matchWeight() { return acc.matchWeight; },
    get footState() { return footStateBits(acc.footLock); },
    get rawPose() { return acc.unpulled; },
    reset: () => acc.reset(),
    setBody: (b: BodyCalibration) => acc.setBody(b),
    solve: (input, out) => acc.solve(input, out),
    setParams(p: SessionParams) {
      const { backend: b, ...rest } = p;
      acc.setParams(rest);
      if (b !== undefined) {
        const next = isBackend(b) ? b : undefined;
        if (next !== backend) { backend = next; rebuild(); }
      }
    },
    excludeClip(clip: number | null, from = 0, to = Number.MAX_SAFE_INTEGER) {
      if (clip === null) keep = null;
      else {
        // A window ending at frame f with speed factor a samples f − (windowSize − 1)·a … f, each sample
        // interpolated between its two neighbouring frames: it reads frames ⌊f − (windowSize − 1)·a⌋ … f
        // (a 1.5× window 12 frames back, not 8) and overlaps [from, to) when f ≥ from and that first frame < to.
        keep = new Uint8Array(db.windows);
        for (let w = 0; w < db.windows; w++) {
          const f = db.windowFrame[w];
          const first = Math.floor(f - (db.meta.windowSize - 1) * db.windowAug[w] + 1e-9);
          keep[w] = db.windowClip[w] === clip && f >= from && first < to ? 0 : 1;
        }
      }
      rebuild();
      acc.reset();
    },
    keepWindows(k: Uint8Array | null) { keep = k; rebuild(); acc.reset(); },
    get kept() { return keep; },
    upgradeIndex() {
      const t = performance.now();
      const more = acc.upgradeIndex();
      buildMs += performance.now() - t;
      return more;
    },
    get indexPending() { return acc.indexPending; },
  };
}
