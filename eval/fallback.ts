// The fallback's cross-activity replay (issue 15, "out of the database"): every activity's held-out trials
// (cross-trial folds) replayed against every activity database — their own (in-activity: the fallback
// should be rare) and each other one (out-of-activity: a boxer against the running database is "unlike
// every window", and the avatar should go over to the one-to-one IK pose). Reports, per pair, the share of
// frames on which the fallback has taken over (fallback > 0.5), and freeCm of CoolMoves and of the IK
// baseline on the same frames.
import { createEngine, type SessionParams } from '../src/engine/session.ts';
import { DEFAULT_ACCENT_PARAMS } from '../src/engine/accentuate.ts';
import { IkSolver } from '../src/engine/ik/index.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';
import { J, JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { crossTrialFolds, type Fold, type Segment } from './folds.ts';
import { recordSegment, type Recording } from './replay.ts';
import { userBody, type EvalDatabase } from './runner.ts';

export interface FallbackPair {
  replayed: string;
  searched: string;
  frames: number;
  /** Share of frames with the fallback past half-way to the IK pose. */
  fallbackShare: number;
  freeCm: number;
  ikFreeCm: number;
}

export interface FallbackSummary { frames: number; fallbackShare: number; freeCm: number; ikFreeCm: number }

export interface FallbackResult {
  threshold: number;
  pairs: FallbackPair[];
  inActivity: FallbackSummary;
  outOfActivity: FallbackSummary;
}

export interface FallbackOptions {
  databases: EvalDatabase[];
  params?: SessionParams;
  segmentFilter?: (db: EvalDatabase, fold: Fold, segment: Segment) => boolean;
  maxFramesPerSegment?: number;
  /** Turns a recording's input into what a device would deliver. */
  deviceInput?: (rec: Recording, seed: number) => Recording;
  log?: (line: string) => void;
}

/** Joints scored: every joint but the head (the input) and the wrists (pulled onto the controllers). */
const FREE = Array.from({ length: JOINT_COUNT }, (_, j) => j).filter((j) => j !== J.head && j !== J.leftHand && j !== J.rightHand);

function freeError(p: Float32Array, q: Float32Array, o: number): number {
  let s = 0;
  for (const j of FREE) s += Math.hypot(p[o + 3 * j] - q[o + 3 * j], p[o + 3 * j + 1] - q[o + 3 * j + 1], p[o + 3 * j + 2] - q[o + 3 * j + 2]);
  return s / FREE.length;
}

export function runFallback(opts: FallbackOptions): FallbackResult {
  const dbs = opts.databases;
  const threshold = opts.params?.threshold ?? DEFAULT_ACCENT_PARAMS.threshold;
  const engines = dbs.map((d) => createEngine(d.db, { params: opts.params }));
  const ik = new IkSolver();
  const pairs: FallbackPair[] = [];
  let seed = 1;
  for (const [ai, A] of dbs.entries()) {
    const acc = dbs.map(() => ({ frames: 0, fell: 0, cm: 0, ik: 0 }));
    for (const fold of crossTrialFolds(A.db)) {
      const body = userBody(A.db, fold.subject);
      for (const seg of fold.segments) {
        if (opts.segmentFilter && !opts.segmentFilter(A, fold, seg)) continue;
        const cap = opts.maxFramesPerSegment;
        let rec = recordSegment(A.db, cap ? { ...seg, end: Math.min(seg.end, seg.start + cap) } : seg);
        if (opts.deviceInput) rec = opts.deviceInput(rec, seed++);
        const cm = new Float32Array(rec.frames * POSE_FLOATS), ref = new Float32Array(rec.frames * POSE_FLOATS);
        ik.setBody(body); ik.reset();
        for (let t = 0; t < rec.frames; t++) ik.solve(rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS), ref.subarray(t * POSE_FLOATS, (t + 1) * POSE_FLOATS));
        for (const [bi, e] of engines.entries()) {
          if (ai === bi) e.keepWindows(fold.keep);
          e.setBody(body); e.reset();
          const a = acc[bi];
          for (let t = 0; t < rec.frames; t++) {
            e.solve(rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS), cm.subarray(t * POSE_FLOATS, (t + 1) * POSE_FLOATS));
            if (e.accentuator.fallback > 0.5) a.fell++;
            a.cm += freeError(cm, rec.truth, t * POSE_FLOATS);
            a.ik += freeError(ref, rec.truth, t * POSE_FLOATS);
          }
          a.frames += rec.frames;
          if (ai === bi) e.keepWindows(null);
        }
      }
    }
    for (const [bi, a] of acc.entries()) {
      if (a.frames === 0) continue;
      const p = { replayed: A.activity, searched: dbs[bi].activity, frames: a.frames, fallbackShare: a.fell / a.frames, freeCm: (100 * a.cm) / a.frames, ikFreeCm: (100 * a.ik) / a.frames };
      pairs.push(p);
      opts.log?.(`fallback: ${p.replayed} → ${p.searched}: ${(100 * p.fallbackShare).toFixed(1)} % of ${p.frames} frames, freeCm ${p.freeCm.toFixed(2)} (IK ${p.ikFreeCm.toFixed(2)})`);
    }
  }
  const sum = (ps: FallbackPair[]): FallbackSummary => {
    const frames = ps.reduce((n, p) => n + p.frames, 0);
    const w = (f: (p: FallbackPair) => number) => (frames > 0 ? ps.reduce((s, p) => s + f(p) * p.frames, 0) / frames : 0);
    return { frames, fallbackShare: w((p) => p.fallbackShare), freeCm: w((p) => p.freeCm), ikFreeCm: w((p) => p.ikFreeCm) };
  };
  return { threshold, pairs, inActivity: sum(pairs.filter((p) => p.replayed === p.searched)), outOfActivity: sum(pairs.filter((p) => p.replayed !== p.searched)) };
}
