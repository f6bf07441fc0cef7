// Where the foot skate comes from (issue 11): per activity and protocol, the ground truth's planted ankle-frames
// (metrics.ts footSkateSum's PLANTED_* rule) split by the foot lock's state of the pose shown — locked, blending,
// free with the contact flag set, free without contact — with each state's share of the frames and of the skate,
// the same skate measured on the Worker's pose before the display path (the one-frame delay and the head-follow
// of eval/device.ts DelayedSolver), and the lock's releases by cause (FootLock.releasedBy).
//
//   node .build/eval/foot-diag.js [--split tune|holdout|all] [--params JSON] [--db NAME]… [--json FILE]
//
// Same folds, device input and segment cutting as the evaluation runner (eval/runner.ts); the CoolMoves
// condition only.
import { writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { resolve } from 'node:path';
import { createEngine, type EngineSession, type SessionParams } from '../src/engine/session.ts';
import { DEFAULT_ACCENT_PARAMS, type AccentParams } from '../src/engine/accentuate.ts';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { FL_DT, FL_HEAD_SPEED, FL_MIX, FL_STEP_WEIGHT, FL_WEIGHT_L, FL_YAW, FOOT_BLEND_L, FOOT_CONTACT_L, FOOT_LOCKED_L, FootLock } from '../src/engine/foot-lock.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { IN_HEAD_POS, INPUT_FLOATS } from '../src/engine/types.ts';
import { extrasLoader, loadDatabases, parseArgs } from './cli.ts';
import { planTasks, type EvalDatabase } from './runner.ts';
import { DEFAULT_DEVICE, DelayedSolver, deviceRecording } from './device.ts';
import { dropUntunedWindows, segmentRanges, type SplitName } from './split.ts';
import { plantedAnkleSpeed } from './metrics.ts';

export const FOOT_STATES = ['locked', 'blending', 'contact', 'none'] as const;
export type FootStateName = (typeof FOOT_STATES)[number];
export const RELEASE_CAUSES = ['contactEnded', 'tooFar', 'fastHead', 'lockOff', 'outOfReach'] as const;

export interface FootDiagnosis {
  /** Ground-truth planted ankle-frames. */
  planted: number;
  /** Per state: planted ankle-frames, and Σ of the shown ankle's horizontal speed over them (m/s). */
  frames: Record<FootStateName, number>;
  skateSum: Record<FootStateName, number>;
  /** Σ over the same frames of the Worker's own (undelayed, not head-followed) ankle speed (m/s). */
  innerSkateSum: number;
  /** Σ of the truth's ankle speed (m/s). */
  gtSkateSum: number;
  locks: number;
  releasedBy: Record<(typeof RELEASE_CAUSES)[number], number>;
}

export function emptyDiagnosis(): FootDiagnosis {
  const z = () => ({ locked: 0, blending: 0, contact: 0, none: 0 });
  return { planted: 0, frames: z(), skateSum: z(), innerSkateSum: 0, gtSkateSum: 0, locks: 0, releasedBy: { contactEnded: 0, tooFar: 0, fastHead: 0, lockOff: 0, outOfReach: 0 } };
}

/** The state of one foot (0 left, 1 right) in footStateBits. */
export function footStateName(bits: number, foot: number): FootStateName {
  const b = foot === 0 ? bits : bits >> 3;
  return b & FOOT_LOCKED_L ? 'locked' : b & FOOT_BLEND_L ? 'blending' : b & FOOT_CONTACT_L ? 'contact' : 'none';
}

/**
 * Adds one replayed clip: shown poses, the Worker's poses (inner) and truth (frames × 63), the shown pose's
 * foot states per frame, the replay rate.
 */
export function addClip(d: FootDiagnosis, shown: Float32Array, inner: Float32Array, truth: Float32Array, states: Uint8Array, frames: number, fs: number): void {
  const speed = (p: Float32Array, o: number, i: number) => Math.hypot(p[o + i] - p[o - POSE_FLOATS + i], p[o + i + 2] - p[o - POSE_FLOATS + i + 2]) * fs;
  for (let t = 1; t < frames; t++) {
    const o = t * POSE_FLOATS;
    for (let foot = 0; foot < 2; foot++) {
      const i = 3 * (foot === 0 ? J.leftFoot : J.rightFoot);
      const gs = plantedAnkleSpeed(truth, t, i, fs);
      if (!(gs === gs)) continue;
      const st = footStateName(states[t], foot);
      d.planted++;
      d.frames[st]++;
      d.skateSum[st] += speed(shown, o, i);
      d.innerSkateSum += speed(inner, o, i);
      d.gtSkateSum += gs;
    }
  }
}

export function mergeDiagnosis(into: FootDiagnosis, from: FootDiagnosis): void {
  into.planted += from.planted; into.innerSkateSum += from.innerSkateSum; into.gtSkateSum += from.gtSkateSum; into.locks += from.locks;
  for (const s of FOOT_STATES) { into.frames[s] += from.frames[s]; into.skateSum[s] += from.skateSum[s]; }
  for (const c of RELEASE_CAUSES) into.releasedBy[c] += from.releasedBy[c];
}

/** One line of the report: shares of the planted frames and of the skate per state, skate in cm/s. */
export function describe(name: string, d: FootDiagnosis): string {
  const n = Math.max(1, d.planted), total = FOOT_STATES.reduce((s, k) => s + d.skateSum[k], 0);
  const parts = FOOT_STATES.map((k) => `${k} ${(100 * d.frames[k] / n).toFixed(0)}% ${(100 * d.skateSum[k] / Math.max(1, d.frames[k])).toFixed(1)} cm/s (${(100 * d.skateSum[k] / Math.max(1e-9, total)).toFixed(0)}% of skate)`);
  const rel = RELEASE_CAUSES.map((c) => `${c} ${d.releasedBy[c]}`).join(' ');
  return `${name.padEnd(26)} planted ${String(d.planted).padStart(6)} | skate ${(100 * total / n).toFixed(1)} cm/s (Worker's pose ${(100 * d.innerSkateSum / n).toFixed(1)}, GT ${(100 * d.gtSkateSum / n).toFixed(1)}) | ${parts.join(' · ')} | locks ${d.locks}, releases: ${rel}`;
}

/** Runs the diagnosis over the databases: per "activity protocol" and overall per protocol. */
export function diagnose(databases: EvalDatabase[], params: SessionParams, split: SplitName, log: (l: string) => void = () => {}, oracle = false): Record<string, FootDiagnosis> {
  const extras = extrasLoader();
  const base = { ...DEFAULT_ACCENT_PARAMS, ...params };
  const out: Record<string, FootDiagnosis> = {};
  const engines = new Map<EvalDatabase, EngineSession>();
  for (const task of planTasks({ databases, protocols: ['crossTrial', 'crossSubject'] })) {
    const { protocol, database } = task;
    const srcDb = database.db, activity = task.searched.activity;
    const side = split === 'tune' ? 'tune' : 'untuned';
    const segs = task.fold.segments.flatMap((seg) => (split === 'all' ? [seg] : segmentRanges(srcDb, activity, seg, side).map(([a, b]) => ({ clip: seg.clip, start: a, end: b }))))
      .filter((s) => s.end - s.start >= 2);
    if (segs.length === 0) continue;
    const keep = split === 'tune' ? dropUntunedWindows(task.searched.db, activity, Uint8Array.from(task.fold.keep)) : task.fold.keep;
    if (!keep.some((k) => k)) continue;
    let engine = engines.get(task.searched);
    if (!engine) { engine = createEngine(task.searched.db, { params: base }); engines.set(task.searched, engine); }
    engine.keepWindows(keep);
    engine.setParams(base);
    const d = (out[`${activity} ${protocol}`] ??= emptyDiagnosis());
    for (const seg of segs) {
      const rec = deviceRecording(srcDb, extras(database), seg, DEFAULT_DEVICE);
      const inner = new Float32Array(rec.frames * POSE_FLOATS), shown = new Float32Array(rec.frames * POSE_FLOATS);
      const states = new Uint8Array(rec.frames), innerStates = new Uint8Array(rec.frames);
      const targets = new Float64Array(6 * rec.frames), weights = new Float64Array(2 * rec.frames), ikFeet = new Float64Array(4 * rec.frames);
      // The Worker's own pose per input frame, recorded on its way into the display path.
      let t = 0;
      const eng = engine;
      const worker = {
        reset: () => eng.reset(), setBody: (b: Parameters<EngineSession['setBody']>[0]) => eng.setBody(b),
        solve: (input: Float64Array, pose: Float32Array) => {
          eng.solve(input, pose); inner.set(pose, t * POSE_FLOATS);
          const fl = eng.accentuator.footLock;
          targets.set(fl.target, 6 * t); ikFeet[4 * t] = eng.accentuator.ik[3 * J.leftFoot]; ikFeet[4 * t + 1] = eng.accentuator.ik[3 * J.leftFoot + 2]; ikFeet[4 * t + 2] = eng.accentuator.ik[3 * J.rightFoot]; ikFeet[4 * t + 3] = eng.accentuator.ik[3 * J.rightFoot + 2]; innerStates[t] = eng.footState; weights[2 * t] = fl.weight[0]; weights[2 * t + 1] = fl.weight[1];
        },
        get rawPose() { return eng.rawPose; }, get footState() { return eng.footState; },
      };
      const solver = new DelayedSolver(worker, DEFAULT_DEVICE.delayFrames);
      solver.setBody(rec.calibration.body);
      solver.reset();
      const fl = engine.accentuator.footLock;
      for (t = 0; t < rec.frames; t++) {
        solver.solve(rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS), shown.subarray(t * POSE_FLOATS, (t + 1) * POSE_FLOATS));
        states[t] = solver.footState ?? 0;
      }
      const one = emptyDiagnosis();
      addClip(one, shown, inner, rec.truth, states, rec.frames, rec.rate ?? 90);
      one.locks = fl.locks;
      RELEASE_CAUSES.forEach((c, k) => { one.releasedBy[c] = fl.releasedBy[k]; });
      mergeDiagnosis(d, one);
      if (oracle) oracleLock(`${activity} ${protocol}`, engine, task.searched.db, inner, rec.truth, rec.input, rec.frames, { ...base, footLock: true });
      if (process.env.FOOT_DIAG_POPS) popStats(`${activity} ${protocol}`, inner, innerStates, rec.frames);
      if (process.env.FOOT_DIAG_SIGNALS) signalStats(`${activity} ${protocol}`, rec.truth, rec.input, targets, weights, ikFeet, rec.frames);
      if (process.env.FOOT_DIAG_HEIGHTS) heightStats(`${activity} ${protocol}`, inner, rec.truth, innerStates, targets, weights, rec.frames);
    }
    log(`${activity} ${protocol} ${task.fold.name}: ${d.planted} planted ankle-frames so far`);
  }
  for (const protocol of ['crossTrial', 'crossSubject']) {
    const all = emptyDiagnosis();
    for (const [k, d] of Object.entries(out)) if (k.endsWith(` ${protocol}`)) mergeDiagnosis(all, d);
    out[`all ${protocol}`] = all;
  }
  return out;
}

/**
 * The oracle lock (a diagnostic that knows the answer): the Worker's poses replayed through a fresh FootLock whose
 * contact weight is the truth's own planted flag (PLANTED_*), scored for skate and lower-body error against the
 * same poses unlocked. How far better contact alone could take the lock.
 */
const ORACLE: Record<string, { n: number; skate: number; skateOff: number; err: number; errOff: number; frames: number }> = {};
function oracleLock(key: string, engine: EngineSession, db: MotionDatabase, inner: Float32Array, truth: Float32Array, input: Float64Array, frames: number, params: AccentParams): void {
  void engine; void db;
  const o = (ORACLE[key] ??= { n: 0, skate: 0, skateOff: 0, err: 0, errOff: 0, frames: 0 });
  const fl = new FootLock(), lengths = new Float64Array(JOINT_COUNT), pose = new Float32Array(POSE_FLOATS), prev = new Float32Array(POSE_FLOATS);
  const lower = [J.leftLowerLeg, J.leftFoot, J.leftToes, J.rightLowerLeg, J.rightFoot, J.rightToes];
  for (let t = 0; t < frames; t++) {
    const src = inner.subarray(t * POSE_FLOATS, (t + 1) * POSE_FLOATS);
    pose.set(src);
    for (let j = 1; j < JOINT_COUNT; j++) {
      const a = 3 * j, b = 3 * PARENTS[j];
      lengths[j] = Math.hypot(src[a] - src[b], src[a + 1] - src[b + 1], src[a + 2] - src[b + 2]);
    }
    const io = fl.io;
    io[FL_DT] = 1 / 90; io[FL_STEP_WEIGHT] = 1; io[FL_MIX] = 1; io[FL_YAW] = 0;
    const h = t * INPUT_FLOATS, hp = Math.max(0, t - 1) * INPUT_FLOATS;
    io[FL_HEAD_SPEED] = Math.hypot(input[h + IN_HEAD_POS] - input[hp + IN_HEAD_POS], input[h + IN_HEAD_POS + 2] - input[hp + IN_HEAD_POS + 2]) * 90;
    for (let foot = 0; foot < 2; foot++) {
      const i = 3 * (foot === 0 ? J.leftFoot : J.rightFoot);
      io[FL_WEIGHT_L + foot] = plantedAnkleSpeed(truth, t, i, 90) >= 0 ? 1 : 0;
    }
    fl.apply(pose, lengths, params);
    if (t > 0) {
      const g = t * POSE_FLOATS, gp = g - POSE_FLOATS;
      for (const j of [J.leftFoot, J.rightFoot]) {
        const i = 3 * j;
        if (!(plantedAnkleSpeed(truth, t, i, 90) >= 0)) continue;
        o.n++;
        o.skate += Math.hypot(pose[i] - prev[i], pose[i + 2] - prev[i + 2]) * 90;
        o.skateOff += Math.hypot(inner[g + i] - inner[gp + i], inner[g + i + 2] - inner[gp + i + 2]) * 90;
      }
    }
    for (const j of lower) {
      const i = 3 * j, g = t * POSE_FLOATS;
      o.err += Math.hypot(pose[i] - truth[g + i], pose[i + 1] - truth[g + i + 1], pose[i + 2] - truth[g + i + 2]) / lower.length;
      o.errOff += Math.hypot(inner[g + i] - truth[g + i], inner[g + i + 1] - truth[g + i + 1], inner[g + i + 2] - truth[g + i + 2]) / lower.length;
    }
    o.frames++;
    prev.set(pose);
  }
}

const POPS: Record<string, number[]> = {};
function popStats(key: string, pred: Float32Array, states: Uint8Array, frames: number): void {
  for (let t = 2; t < frames; t++) {
    for (let k = 0; k < 2; k++) {
      const a = footStateName(states[t - 1], k), b = footStateName(states[t], k);
      if (a === b || (a === 'none' && b === 'contact') || (a === 'contact' && b === 'none')) continue;
      const i = 3 * (k === 0 ? J.leftFoot : J.rightFoot), o = t * POSE_FLOATS + i, q = o - POSE_FLOATS, r = q - POSE_FLOATS;
      const pop = Math.hypot(pred[o] - 2 * pred[q] + pred[r], pred[o + 1] - 2 * pred[q + 1] + pred[r + 1], pred[o + 2] - 2 * pred[q + 2] + pred[r + 2]);
      const n = `${a}→${b}`;
      const e = (POPS[`${key} ${n}`] ??= [0, 0, 0]);
      e[0]++; e[1] = Math.max(e[1], pop); if (pop > 0.02) e[2]++;
    }
  }
}

const SIG: Record<string, Record<string, [number, number, number]>> = {};
function signalStats(key: string, truth: Float32Array, input: Float64Array, targets: Float64Array, weights: Float64Array, ik: Float64Array, frames: number): void {
  const S = (SIG[key] ??= {});
  const add = (name: string, pred: boolean, gt: boolean) => { const c = (S[name] ??= [0, 0, 0]); if (pred && gt) c[0]++; if (pred) c[1]++; if (gt) c[2]++; };
  for (let t = 1; t < frames; t++) {
    const o = t * POSE_FLOATS, h = t * INPUT_FLOATS, hp = h - INPUT_FLOATS;
    const head = Math.hypot(input[h + IN_HEAD_POS] - input[hp + IN_HEAD_POS], input[h + IN_HEAD_POS + 2] - input[hp + IN_HEAD_POS + 2]) * 90;
    for (let foot = 0; foot < 2; foot++) {
      const i = 3 * (foot === 0 ? J.leftFoot : J.rightFoot);
      const gt = plantedAnkleSpeed(truth, t, i, 90) >= 0;
      const w = weights[2 * t + foot];
      const ps = Math.hypot(targets[6 * t + 3 * foot] - targets[6 * (t - 1) + 3 * foot], targets[6 * t + 3 * foot + 2] - targets[6 * (t - 1) + 3 * foot + 2]) * 90;
      const iks = Math.hypot(ik[4 * t + 2 * foot] - ik[4 * (t - 1) + 2 * foot], ik[4 * t + 2 * foot + 1] - ik[4 * (t - 1) + 2 * foot + 1]) * 90;
      add('always', true, gt);
      add('weight>0.6', w > 0.6, gt); add('weight>0.4', w > 0.4, gt); add('weight>0.2', w > 0.2, gt);
      add('poseFoot<0.3', ps < 0.3, gt); add('poseFoot<0.6', ps < 0.6, gt);
      add('ikFoot<0.05', iks < 0.05, gt);
      add('head<0.2', head < 0.2, gt); add('head<0.4', head < 0.4, gt);
      add('ik&head<0.4', iks < 0.05 && head < 0.4, gt);
    }
  }
}

const HSTAT: Record<string, number[][]> = {};
function heightStats(key: string, inner: Float32Array, truth: Float32Array, states: Uint8Array, targets: Float64Array, weights: Float64Array, frames: number): void {
  const h = (HSTAT[key] ??= [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]);
  for (let t = 1; t < frames; t++) {
    const o = t * POSE_FLOATS;
    for (let foot = 0; foot < 2; foot++) {
      const i = 3 * (foot === 0 ? J.leftFoot : J.rightFoot);
      if (!(plantedAnkleSpeed(truth, t, i, 90) >= 0)) continue;
      if (footStateName(states[t], foot) === 'locked') continue;
      const y = targets[6 * t + 3 * foot + 1];
      const v = Math.hypot(targets[6 * t + 3 * foot] - targets[6 * (t - 1) + 3 * foot], targets[6 * t + 3 * foot + 2] - targets[6 * (t - 1) + 3 * foot + 2]) * 90;
      const hb = y < 0.06 ? 0 : y < 0.09 ? 1 : y < 0.12 ? 2 : 3, vb = v < 0.3 ? 0 : v < 0.6 ? 1 : v < 1 ? 2 : 3;
      h[hb][vb]++; h[hb][4] += weights[2 * t + foot];
    }
  }
}

function main(argv: string[]): void {
  let json = '', oracle = false;
  const rest: string[] = [];
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--json') json = argv[++i];
    else if (argv[i] === '--oracle') oracle = true;
    else rest.push(argv[i]);
  }
  const o = parseArgs(rest);
  const t0 = performance.now();
  const r = diagnose(loadDatabases(o), o.params, o.split, () => {}, oracle);
  console.log(`foot-diag: split ${o.split}, params ${JSON.stringify(o.params)}`);
  for (const [k, d] of Object.entries(r)) console.log(describe(k, d));
  for (const protocol of ['crossTrial', 'crossSubject']) {
    const all = { n: 0, skate: 0, skateOff: 0, err: 0, errOff: 0, frames: 0 };
    for (const [k, o] of Object.entries(ORACLE)) if (k.endsWith(protocol)) for (const f of Object.keys(all) as (keyof typeof all)[]) all[f] += o[f];
    if (all.frames > 0) ORACLE[`all ${protocol}`] = all;
  }
  for (const [k, o] of Object.entries(ORACLE)) console.log(`oracle lock ${k}: skate ${(100 * o.skate / o.n).toFixed(1)} cm/s (the Worker's poses ${(100 * o.skateOff / o.n).toFixed(1)}), knees-ankles-toes error ${(100 * o.err / o.frames).toFixed(2)} cm (${(100 * o.errOff / o.frames).toFixed(2)})`);
  for (const [k, e] of Object.entries(POPS)) console.log(`pops (Worker's pose) ${k}: ${e[0]} events, largest ${(100 * e[1]).toFixed(2)} cm, ${e[2]} over 2 cm`);
  for (const [k, S] of Object.entries(SIG)) console.log(k, Object.entries(S).map(([n, [tp, p, g]]) => `${n}: P ${(tp / Math.max(1, p)).toFixed(2)} R ${(tp / Math.max(1, g)).toFixed(2)}`).join(' · '));
  for (const [k, h] of Object.entries(HSTAT)) console.log(k, 'unlocked planted: pose ankle height <6/<9/<12/≥12 cm × speed <0.3/<0.6/<1/≥1 m/s', JSON.stringify(h.map((r) => r.slice(0, 4))), 'mean weight', h.map((r) => (r[4] / Math.max(1, r[0] + r[1] + r[2] + r[3])).toFixed(2)).join('/'));
  if (json) writeFileSync(json, JSON.stringify(r, null, 1));
  console.log(`foot-diag: ${((performance.now() - t0) / 1000).toFixed(1)} s`);
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main(process.argv.slice(2));
