// The fallback's cross-activity replay (issue 15, "out of the database"): every activity's held-out trials
// (cross-trial folds) replayed against every activity database — their own (in-activity: the fallback
// should be rare) and each other one (out-of-activity: a boxer against the running database is "unlike
// every window", and the avatar should go over to the one-to-one IK pose). Reports, per pair, the share of
// frames on which the fallback has taken over (past half-way to the IK pose) — by the distance threshold
// alone, and by the threshold with the out-of-activity guard (src/engine/guard.ts) — and freeCm of
// CoolMoves either way and of the IK pose on the same frames.
import { createEngine, type SessionParams } from '../src/engine/session.ts';
import { DEFAULT_ACCENT_PARAMS } from '../src/engine/accentuate.ts';
import { INPUT_FLOATS, IN_TIME } from '../src/engine/types.ts';
import { AutoSolver } from '../src/engine/auto.ts';
import type { DetectorParams } from '../src/engine/detect.ts';
import { OutOfActivityGuard } from '../src/engine/guard.ts';
import { J, JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { crossTrialFolds } from './folds.ts';
import { idealRecorder, type SegmentRecorder } from './detect.ts';
import { userBody, type EvalDatabase } from './runner.ts';
import { splitSide, type SplitName } from './split.ts';

export interface FallbackPair {
  replayed: string;
  searched: string;
  frames: number;
  /** Share of frames the engine's own fallback (nothing within the threshold) is past half-way to IK. */
  thresholdShare: number;
  /** Share of frames the threshold or the out-of-activity guard (guard.ts) is past half-way to IK. */
  fallbackShare: number;
  /** freeCm of CoolMoves with the threshold alone, with threshold and guard, and of the IK pose. */
  thresholdFreeCm: number;
  freeCm: number;
  ikFreeCm: number;
}

export interface FallbackSummary { frames: number; thresholdShare: number; fallbackShare: number; thresholdFreeCm: number; freeCm: number; ikFreeCm: number }

export interface FallbackResult {
  threshold: number;
  pairs: FallbackPair[];
  inActivity: FallbackSummary;
  outOfActivity: FallbackSummary;
}

export interface FallbackOptions {
  databases: EvalDatabase[];
  params?: SessionParams;
  /** The side of the tuning split replayed and searched (as DetectionOptions.split). Default 'all'. */
  split?: SplitName;
  maxFramesPerSegment?: number;
  /** Records a held-out segment as the user's input (see DetectionOptions.record). */
  record?: SegmentRecorder;
  /** The guard's detector (default: the engine's). */
  detector?: Partial<DetectorParams>;
  log?: (line: string) => void;
}

/** Joints scored: every joint but the head (the input) and the wrists (pulled onto the controllers). */
const FREE = Array.from({ length: JOINT_COUNT }, (_, j) => j).filter((j) => j !== J.head && j !== J.leftHand && j !== J.rightHand);

function freeError(p: Float32Array, q: Float32Array, o: number): number {
  let s = 0;
  for (const j of FREE) s += Math.hypot(p[j * 3] - q[o + 3 * j], p[j * 3 + 1] - q[o + 3 * j + 1], p[j * 3 + 2] - q[o + 3 * j + 2]);
  return s / FREE.length;
}

/**
 * Every activity's held-out trials against every activity database, once per frame through one Auto over
 * all of them (the replayed activity's engine leaves the trial out): the output with database B chosen is
 * B's engine's pose (its threshold fallback inside), and that pose guarded (B chosen, the detector naming
 * another activity glides it to the IK pose).
 */
export function runFallback(opts: FallbackOptions): FallbackResult {
  const dbs = opts.databases;
  const threshold = opts.params?.threshold ?? DEFAULT_ACCENT_PARAMS.threshold;
  const sessions = dbs.map((d) => createEngine(d.db, { params: opts.params }));
  const auto = new AutoSolver(dbs.map((d, i) => ({ name: d.activity, session: sessions[i] })), { detector: opts.detector });
  const guards = dbs.map(() => new OutOfActivityGuard(dbs.length));
  const side = splitSide(opts.split ?? 'all');
  const base = side.applyBase(dbs, sessions);
  const pairs: FallbackPair[] = [];
  const shown = new Float32Array(POSE_FLOATS), guarded = new Float32Array(POSE_FLOATS);
  const recorder = opts.record ?? idealRecorder;
  for (const [ai, A] of dbs.entries()) {
    const acc = dbs.map(() => ({ frames: 0, thr: 0, fell: 0, cmThr: 0, cm: 0, ik: 0 }));
    for (const fold of crossTrialFolds(A.db)) {
      const r = side.replayable(A.db, A.activity, fold);
      if (!r) continue;
      sessions[ai].keepWindows(r.mask);
      for (const seg of r.segments) {
        const cap = opts.maxFramesPerSegment;
        const { rec, body } = recorder(A, cap ? { ...seg, end: Math.min(seg.end, seg.start + cap) } : seg);
        auto.setBody(body ?? userBody(A.db, fold.subject));
        auto.reset();
        for (const g of guards) g.reset();
        for (let t = 0; t < rec.frames; t++) {
          const input = rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS);
          auto.solve(input, shown);
          const o = t * POSE_FLOATS;
          for (let b = 0; b < dbs.length; b++) {
            const e = sessions[b].accentuator, g = guards[b], a = acc[b];
            g.update(auto.detector, b, input, IN_TIME);
            g.mix(auto.poses[b], e.ik, guarded);
            if (e.fallback > 0.5) a.thr++;
            if (e.fallback > 0.5 || g.weight > 0.5) a.fell++;
            a.cmThr += freeError(auto.poses[b], rec.truth, o);
            a.cm += freeError(guarded, rec.truth, o);
            a.ik += freeError(e.ik, rec.truth, o);
            a.frames++;
          }
        }
      }
      sessions[ai].keepWindows(base[ai]);
    }
    for (const [bi, a] of acc.entries()) {
      if (a.frames === 0) continue;
      const p: FallbackPair = {
        replayed: A.activity, searched: dbs[bi].activity, frames: a.frames, thresholdShare: a.thr / a.frames, fallbackShare: a.fell / a.frames,
        thresholdFreeCm: (100 * a.cmThr) / a.frames, freeCm: (100 * a.cm) / a.frames, ikFreeCm: (100 * a.ik) / a.frames,
      };
      pairs.push(p);
      opts.log?.(`fallback: ${p.replayed} → ${p.searched}: threshold ${(100 * p.thresholdShare).toFixed(1)} %, with guard ${(100 * p.fallbackShare).toFixed(1)} % of ${p.frames} frames; freeCm ${p.thresholdFreeCm.toFixed(2)} / ${p.freeCm.toFixed(2)} (IK ${p.ikFreeCm.toFixed(2)})`);
    }
  }
  const sum = (ps: FallbackPair[]): FallbackSummary => {
    const frames = ps.reduce((n, p) => n + p.frames, 0);
    const w = (f: (p: FallbackPair) => number) => (frames > 0 ? ps.reduce((s, p) => s + f(p) * p.frames, 0) / frames : 0);
    return { frames, thresholdShare: w((p) => p.thresholdShare), fallbackShare: w((p) => p.fallbackShare), thresholdFreeCm: w((p) => p.thresholdFreeCm), freeCm: w((p) => p.freeCm), ikFreeCm: w((p) => p.ikFreeCm) };
  };
  return { threshold, pairs, inActivity: sum(pairs.filter((p) => p.replayed === p.searched)), outOfActivity: sum(pairs.filter((p) => p.replayed !== p.searched)) };
}
