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
import { DEFAULT_ACCENT_PARAMS } from '../src/engine/accentuate.ts';
import { J, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { FOOT_BLEND_L, FOOT_CONTACT_L, FOOT_LOCKED_L } from '../src/engine/foot-lock.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';
import { extrasLoader, loadDatabases, parseArgs } from './cli.ts';
import { planTasks, type EvalDatabase } from './runner.ts';
import { DEFAULT_DEVICE, DelayedSolver, deviceRecording } from './device.ts';
import { dropUntunedWindows, segmentRanges, type SplitName } from './split.ts';
import { PLANTED_HEIGHT, PLANTED_SPEED } from './metrics.ts';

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
      const gs = speed(truth, o, i);
      if (!(gs < PLANTED_SPEED && truth[o + i + 1] < PLANTED_HEIGHT)) continue;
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
export function diagnose(databases: EvalDatabase[], params: SessionParams, split: SplitName, log: (l: string) => void = () => {}): Record<string, FootDiagnosis> {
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
      const targets = new Float64Array(6 * rec.frames), weights = new Float64Array(2 * rec.frames);
      // The Worker's own pose per input frame, recorded on its way into the display path.
      let t = 0;
      const eng = engine;
      const worker = {
        reset: () => eng.reset(), setBody: (b: Parameters<EngineSession['setBody']>[0]) => eng.setBody(b),
        solve: (input: Float64Array, pose: Float32Array) => {
          eng.solve(input, pose); inner.set(pose, t * POSE_FLOATS);
          const fl = eng.accentuator.footLock;
          targets.set(fl.target, 6 * t); innerStates[t] = eng.footState; weights[2 * t] = fl.weight[0]; weights[2 * t + 1] = fl.weight[1];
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

const HSTAT: Record<string, number[][]> = {};
function heightStats(key: string, inner: Float32Array, truth: Float32Array, states: Uint8Array, targets: Float64Array, weights: Float64Array, frames: number): void {
  const h = (HSTAT[key] ??= [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]);
  for (let t = 1; t < frames; t++) {
    const o = t * POSE_FLOATS;
    for (let foot = 0; foot < 2; foot++) {
      const i = 3 * (foot === 0 ? J.leftFoot : J.rightFoot);
      const gs = Math.hypot(truth[o + i] - truth[o - POSE_FLOATS + i], truth[o + i + 2] - truth[o - POSE_FLOATS + i + 2]) * 90;
      if (!(gs < PLANTED_SPEED && truth[o + i + 1] < PLANTED_HEIGHT)) continue;
      if (footStateName(states[t], foot) === 'locked') continue;
      const y = targets[6 * t + 3 * foot + 1];
      const v = Math.hypot(targets[6 * t + 3 * foot] - targets[6 * (t - 1) + 3 * foot], targets[6 * t + 3 * foot + 2] - targets[6 * (t - 1) + 3 * foot + 2]) * 90;
      const hb = y < 0.06 ? 0 : y < 0.09 ? 1 : y < 0.12 ? 2 : 3, vb = v < 0.3 ? 0 : v < 0.6 ? 1 : v < 1 ? 2 : 3;
      h[hb][vb]++; h[hb][4] += weights[2 * t + foot];
    }
  }
}

function main(argv: string[]): void {
  let json = '';
  const rest: string[] = [];
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--json') json = argv[++i];
    else rest.push(argv[i]);
  }
  const o = parseArgs(rest);
  const t0 = performance.now();
  const r = diagnose(loadDatabases(o), o.params, o.split);
  console.log(`foot-diag: split ${o.split}, params ${JSON.stringify(o.params)}`);
  for (const [k, d] of Object.entries(r)) console.log(describe(k, d));
  for (const [k, h] of Object.entries(HSTAT)) console.log(k, 'unlocked planted: pose ankle height <6/<9/<12/≥12 cm × speed <0.3/<0.6/<1/≥1 m/s', JSON.stringify(h.map((r) => r.slice(0, 4))), 'mean weight', h.map((r) => (r[4] / Math.max(1, r[0] + r[1] + r[2] + r[3])).toFixed(2)).join('/'));
  if (json) writeFileSync(json, JSON.stringify(r, null, 1));
  console.log(`foot-diag: ${((performance.now() - t0) / 1000).toFixed(1)} s`);
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main(process.argv.slice(2));
