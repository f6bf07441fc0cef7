// Where the foot skate comes from (issue 11): per activity and protocol, the ground truth's planted ankle-frames
// (metrics.ts footSkateSum's PLANTED_* rule) split by the foot lock's state of the pose shown — locked, blending,
// free with the contact flag set, free without contact — with each state's share of the frames and of the skate,
// the same skate measured on the Worker's pose before the display path (the one-frame delay and the head-follow
// of eval/device.ts DelayedSolver), and the lock's releases by cause (FootLock.releasedBy).
//
//   node .build/eval/foot-diag.js [--split tune|holdout|all] [--params JSON] [--db NAME]… [--json FILE]
//        [--oracle] [--oracle-engine] [--cost]     (the oracle lock; the lock's freeCm cost decomposed: see LockCost)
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
import { distinctJoints, jointGroups, plantedAnkleSpeed } from './metrics.ts';

const FREE_JOINTS = new Map<MotionDatabase, readonly number[]>();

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
/**
 * The lock's freeCm cost, decomposed (addOracleFrame) against the same segment replayed with the lock off: 'own' —
 * the engine's lock on its own contact (`--cost`); 'oracle' — the engine's lock fed the truth's planted flags through
 * Accentuator.contactOverride (`--oracle-engine`: the whole engine and display path, unlike --oracle's replay).
 */
export type LockCost = 'own' | 'oracle' | null;

export function diagnose(databases: EvalDatabase[], params: SessionParams, split: SplitName, log: (l: string) => void = () => {}, oracle = false, cost: LockCost = null): Record<string, FootDiagnosis> {
  const extras = extrasLoader();
  const lockParams = { ...DEFAULT_ACCENT_PARAMS, ...params, footLock: true };
  // With the oracle the engine runs unlocked: the oracle lock is then the only lock on its poses.
  const base = oracle ? { ...lockParams, footLock: false } : lockParams;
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
      // --cost / --oracle-engine: the segment first replayed with the lock off (the reference poses), then with the
      // lock on (fed the truth's planted flags for the oracle); the diagnosis describes the second.
      let offInner: Float32Array | null = null;
      const override = cost === 'oracle' ? new Float64Array(2) : null;
      if (cost) {
        offInner = new Float32Array(rec.frames * POSE_FLOATS);
        engine.setParams({ ...lockParams, footLock: false });
        engine.accentuator.contactOverride = null;
        const eng = engine, rows = offInner;
        let u = 0;
        const rec0 = { reset: () => eng.reset(), setBody: (b: Parameters<EngineSession['setBody']>[0]) => eng.setBody(b), solve: (input: Float64Array, pose: Float32Array) => { eng.solve(input, pose); rows.set(pose, u * POSE_FLOATS); } };
        const off = new DelayedSolver(rec0, DEFAULT_DEVICE.delayFrames), scratch = new Float32Array(POSE_FLOATS);
        off.setBody(rec.calibration.body); off.reset();
        for (u = 0; u < rec.frames; u++) off.solve(rec.input.subarray(u * INPUT_FLOATS, (u + 1) * INPUT_FLOATS), scratch);
        engine.setParams(lockParams);
        engine.accentuator.contactOverride = override;
      }
      const inner = new Float32Array(rec.frames * POSE_FLOATS), shown = new Float32Array(rec.frames * POSE_FLOATS);
      const states = new Uint8Array(rec.frames), innerStates = new Uint8Array(rec.frames);
      const stages = process.env.FOOT_DIAG_STAGES ? new Float64Array(STAGE_NAMES.length * 6 * rec.frames) : null;
      const targets = new Float64Array(6 * rec.frames), weights = new Float64Array(2 * rec.frames), ikFeet = new Float64Array(4 * rec.frames);
      // The Worker's own pose per input frame, recorded on its way into the display path.
      let t = 0;
      const eng = engine;
      const worker = {
        reset: () => eng.reset(), setBody: (b: Parameters<EngineSession['setBody']>[0]) => eng.setBody(b),
        solve: (input: Float64Array, pose: Float32Array) => {
          eng.solve(input, pose); inner.set(pose, t * POSE_FLOATS);
          if (stages) recordStages(eng, pose, stages, t);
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
        if (override) for (let foot = 0; foot < 2; foot++) override[foot] = plantedAnkleSpeed(rec.truth, t, 3 * (foot === 0 ? J.leftFoot : J.rightFoot), 90) >= 0 ? 1 : 0;
        solver.solve(rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS), shown.subarray(t * POSE_FLOATS, (t + 1) * POSE_FLOATS));
        states[t] = solver.footState ?? 0;
      }
      const one = emptyDiagnosis();
      addClip(one, shown, inner, rec.truth, states, rec.frames, rec.rate ?? 90);
      one.locks = fl.locks;
      RELEASE_CAUSES.forEach((c, k) => { one.releasedBy[c] = fl.releasedBy[k]; });
      mergeDiagnosis(d, one);
      if (offInner) {
        engine.accentuator.contactOverride = null;
        const oc = (ORACLE_COST[`${activity} ${protocol}`] ??= emptyOracleCost());
        const free = (FREE_JOINTS.get(task.searched.db) ?? FREE_JOINTS.set(task.searched.db, jointGroups(distinctJoints(task.searched.db)).free).get(task.searched.db))!;
        const cls = new Uint8Array(2), planted = new Uint8Array(2);
        for (let u = 0; u < rec.frames; u++) {
          for (let foot = 0; foot < 2; foot++) {
            cls[foot] = stateClass(innerStates[u], foot);
            planted[foot] = plantedAnkleSpeed(rec.truth, u, 3 * (foot === 0 ? J.leftFoot : J.rightFoot), 90) >= 0 ? 1 : 0;
          }
          addOracleFrame(oc, free, inner, u * POSE_FLOATS, offInner, u * POSE_FLOATS, rec.truth, u * POSE_FLOATS, cls, planted);
        }
      }
      if (oracle) oracleLock(`${activity} ${protocol}`, engine, task.searched.db, inner, rec.truth, rec.input, rec.frames, lockParams);
      if (stages) stageStats(`${activity} ${protocol}`, stages, rec.truth, rec.frames);
      if (process.env.FOOT_DIAG_POPS) { popStats(`${activity} ${protocol}`, inner, innerStates, rec.frames, targets); popStats(`(shown) ${activity} ${protocol}`, shown, states, rec.frames, targets); }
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
 * The oracle lock (a diagnostic that knows the answer): the Worker's poses — the engine run with footLock off, so
 * that the oracle's is the only lock on them — replayed through a fresh FootLock whose
 * contact weight is the truth's own planted flag (PLANTED_*), scored for skate and lower-body error against the
 * same poses unlocked. How far better contact alone could take the lock.
 *
 * Its error cost is decomposed (oracleCost): per joint group of the free joints and per frame class — a leg's
 * joints by its own foot's state (lockClass: held, lock-in, release, free), the
 * trunk's by the feet's (the lower class of the two: held when either is) — the Σ of (locked − unlocked) joint error over the free joints,
 * divided by their count and the frames, so the cells add up to the lock's freeCm cost. And, over the held
 * foot-frames, how the truth sits against the offset d = held ankle − the pose's ankle (horizontal): the
 * regression slope β = ⟨d, e⟩ / ⟨d, d⟩ of e = truth − pose for the hips, the foot's knee and its ankle (β 1 for
 * the ankle: the lock is where the truth's foot is; β of the hips: how far the truth's pelvis goes with a held foot).
 */
export const COST_GROUPS = ['hips', 'trunk', 'arms', 'thighs', 'knees', 'ankles', 'toes'] as const;
export const COST_CLASSES = ['held', 'lockIn', 'release', 'free'] as const;
const GROUP_OF: Record<number, number> = {
  [J.hips]: 0, [J.spine]: 1, [J.chest]: 1, [J.neck]: 1,
  [J.leftShoulder]: 2, [J.leftUpperArm]: 2, [J.leftLowerArm]: 2, [J.rightShoulder]: 2, [J.rightUpperArm]: 2, [J.rightLowerArm]: 2,
  [J.leftUpperLeg]: 3, [J.rightUpperLeg]: 3, [J.leftLowerLeg]: 4, [J.rightLowerLeg]: 4, [J.leftFoot]: 5, [J.rightFoot]: 5, [J.leftToes]: 6, [J.rightToes]: 6,
};
/** The foot (0 left, 1 right) a joint's class follows; −1 for the trunk and arms (either foot). */
const LEG_OF: Record<number, number> = {
  [J.leftUpperLeg]: 0, [J.leftLowerLeg]: 0, [J.leftFoot]: 0, [J.leftToes]: 0, [J.rightUpperLeg]: 1, [J.rightLowerLeg]: 1, [J.rightFoot]: 1, [J.rightToes]: 1,
};
export interface OracleCost {
  /** Frames, and the free joints' count they were scored over. */
  frames: number; joints: number;
  /** [group × class]: Σ (locked − unlocked) error (m), and the joint-frames. */
  cost: Float64Array; count: Float64Array;
  /** Σ unlocked error over the free joints (m), for the lock-off freeCm. */
  errOff: number;
  /** Over held foot-frames: Σ⟨d, d⟩ and Σ⟨d, e⟩ for hips, knee, ankle (horizontal, m²). */
  dd: number; de: Float64Array;
  /** Held foot-frames, and those of them where the truth's ankle is planted (the hold's precision). */
  held: number; heldPlanted: number;
}
export function emptyOracleCost(): OracleCost {
  return { frames: 0, joints: 0, cost: new Float64Array(COST_GROUPS.length * COST_CLASSES.length), count: new Float64Array(COST_GROUPS.length * COST_CLASSES.length), errOff: 0, dd: 0, de: new Float64Array(3), held: 0, heldPlanted: 0 };
}
export function mergeOracleCost(into: OracleCost, from: OracleCost): void {
  into.frames += from.frames; into.joints = from.joints || into.joints; into.errOff += from.errOff; into.dd += from.dd;
  into.held += from.held; into.heldPlanted += from.heldPlanted;
  for (let i = 0; i < into.cost.length; i++) { into.cost[i] += from.cost[i]; into.count[i] += from.count[i]; }
  for (let i = 0; i < 3; i++) into.de[i] += from.de[i];
}
/** A foot's class in the oracle lock: 0 held (locked, settled), 1 lock-in (locked, easing onto its point), 2 release
 * (easing back to the pose), 3 free. */
export function lockClass(fl: FootLock, foot: number): number {
  return fl.locked[foot] ? (fl.blending[foot] ? 1 : 0) : fl.blending[foot] ? 2 : 3;
}
/** lockClass from footStateBits (foot-lock.ts). */
export function stateClass(bits: number, foot: number): number {
  const b = foot === 0 ? bits : bits >> 3;
  return b & FOOT_LOCKED_L ? (b & FOOT_BLEND_L ? 1 : 0) : b & FOOT_BLEND_L ? 2 : 3;
}
/**
 * Adds one frame to `c`: `locked` and `off` are the pose with and without the lock, `truth` the ground truth (all
 * POSE_FLOATS at their offsets), `cls` the feet's lockClass, `target` the pose's ankles (xyz per foot) and `held`
 * the locked ankles, `planted` per foot 1 where the truth's ankle is planted. `free` lists the free joints.
 */
export function addOracleFrame(c: OracleCost, free: readonly number[], locked: ArrayLike<number>, lo: number, off: ArrayLike<number>, oo: number, truth: ArrayLike<number>, to: number, cls: ArrayLike<number>, planted: ArrayLike<number>): void {
  const G = COST_CLASSES.length;
  c.frames++; c.joints = free.length;
  for (const j of free) {
    const i = 3 * j;
    const eOn = Math.hypot(locked[lo + i] - truth[to + i], locked[lo + i + 1] - truth[to + i + 1], locked[lo + i + 2] - truth[to + i + 2]);
    const eOff = Math.hypot(off[oo + i] - truth[to + i], off[oo + i + 1] - truth[to + i + 1], off[oo + i + 2] - truth[to + i + 2]);
    const leg = LEG_OF[j] ?? -1;
    const k = leg >= 0 ? cls[leg] : Math.min(cls[0], cls[1]);
    const cell = GROUP_OF[j] * G + k;
    c.cost[cell] += eOn - eOff; c.count[cell]++;
    c.errOff += eOff;
  }
  for (let foot = 0; foot < 2; foot++) {
    if (cls[foot] !== 0) continue;
    c.held++; if (planted[foot]) c.heldPlanted++;
    const a = 3 * (foot === 0 ? J.leftFoot : J.rightFoot), kn = 3 * (foot === 0 ? J.leftLowerLeg : J.rightLowerLeg), h = 3 * J.hips;
    const dx = locked[lo + a] - off[oo + a], dz = locked[lo + a + 2] - off[oo + a + 2];
    c.dd += dx * dx + dz * dz;
    let q = 0;
    for (const i of [h, kn, a]) c.de[q++] += dx * (truth[to + i] - off[oo + i]) + dz * (truth[to + i + 2] - off[oo + i + 2]);
  }
}
/** The decomposition as table rows: per class, each group's contribution to freeCm (cm) and its share of frames. */
export function describeOracleCost(name: string, c: OracleCost): string {
  const G = COST_CLASSES.length, n = Math.max(1, c.frames * c.joints);
  const total = c.cost.reduce((s, x) => s + x, 0);
  const rows = COST_CLASSES.map((cl, k) => `${cl}: ` + COST_GROUPS.map((g, gi) => `${g} ${(100 * c.cost[gi * G + k] / n).toFixed(3)}`).join(' ')
    + ` | Σ ${(100 * COST_GROUPS.reduce((s, _g, gi) => s + c.cost[gi * G + k], 0) / n).toFixed(3)} cm`);
  const beta = ['hips', 'knee', 'ankle'].map((b, q) => `${b} ${(c.de[q] / Math.max(1e-12, c.dd)).toFixed(2)}`).join(' ');
  return `lock freeCm cost ${name}: ${(100 * total / n).toFixed(3)} cm (lock off ${(100 * c.errOff / n).toFixed(2)}); held offset rms ${(100 * Math.sqrt(c.dd / Math.max(1, c.held))).toFixed(1)} cm, truth planted on ${(100 * c.heldPlanted / Math.max(1, c.held)).toFixed(0)} % of held foot-frames, β ${beta}\n    ${rows.join('\n    ')}`;
}

const ORACLE: Record<string, { n: number; skate: number; skateOff: number; err: number; errOff: number; frames: number }> = {};
const ORACLE_COST: Record<string, OracleCost> = {};
function oracleLock(key: string, engine: EngineSession, db: MotionDatabase, inner: Float32Array, truth: Float32Array, input: Float64Array, frames: number, params: AccentParams): void {
  void engine;
  const o = (ORACLE[key] ??= { n: 0, skate: 0, skateOff: 0, err: 0, errOff: 0, frames: 0 });
  const oc = (ORACLE_COST[key] ??= emptyOracleCost());
  const free = (FREE_JOINTS.get(db) ?? FREE_JOINTS.set(db, jointGroups(distinctJoints(db)).free).get(db))!;
  const fl = new FootLock(), lengths = new Float64Array(JOINT_COUNT), pose = new Float32Array(POSE_FLOATS), prev = new Float32Array(POSE_FLOATS);
  const cls = new Uint8Array(2);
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
    cls[0] = lockClass(fl, 0); cls[1] = lockClass(fl, 1);
    addOracleFrame(oc, free, pose, 0, inner, t * POSE_FLOATS, truth, t * POSE_FLOATS, cls, io.subarray(FL_WEIGHT_L, FL_WEIGHT_L + 2));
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

/**
 * FOOT_DIAG_STAGES: the ankles' world positions at each stage of the Worker's frame — the frame's blend and the
 * smoothed pose (both head-relative, hung from this frame's head as compose hangs them), the pose with exact
 * bones before the hands are pulled (unpulled), the output — and their mean horizontal speed over the truth's
 * planted ankle-frames: which stage moves a planted foot.
 */
const STAGE_NAMES = ['head', 'blend', 'clipMotion', 'smoothed', 'unpulled', 'output'] as const;
function recordStages(eng: EngineSession, pose: Float32Array, out: Float64Array, t: number): void {
  const acc = eng.accentuator as unknown as { blended: Float32Array; smoothed: Float32Array; ik: Float32Array; unpulled: Float32Array; motion: Float32Array };
  const hd = 3 * J.head, ik = acc.ik;
  const srcs = [ik, acc.blended, acc.motion, acc.smoothed, acc.unpulled, pose];
  for (let s = 0; s < srcs.length; s++) {
    for (let foot = 0; foot < 2; foot++) {
      const a = 3 * (foot === 0 ? J.leftFoot : J.rightFoot), o = (t * STAGE_NAMES.length + s) * 6 + 3 * foot;
      const p = srcs[s];
      // clipMotion: the blended matches' own ankle step in their clips' world (motionAhead), accumulated into a path.
      if (s === 0) { for (let k = 0; k < 3; k++) out[o + k] = ik[hd + k]; continue; }
      if (s === 2) { for (let k = 0; k < 3; k++) out[o + k] = (t > 0 ? out[o + k - STAGE_NAMES.length * 6] : 0) + p[a + k]; continue; }
      for (let k = 0; k < 3; k++) out[o + k] = s === 1 || s === 3 ? p[a + k] - p[hd + k] + ik[hd + k] : p[a + k];
    }
  }
}
const STAGES_SUM: Record<string, Float64Array> = {};
function stageStats(key: string, st: Float64Array, truth: Float32Array, frames: number): void {
  const S = (STAGES_SUM[key] ??= new Float64Array(STAGE_NAMES.length + 2));
  for (let t = 1; t < frames; t++) {
    for (let foot = 0; foot < 2; foot++) {
      if (!(plantedAnkleSpeed(truth, t, 3 * (foot === 0 ? J.leftFoot : J.rightFoot), 90) >= 0)) continue;
      S[STAGE_NAMES.length]++;
      { const o = (t * STAGE_NAMES.length) * 6 + 3 * foot; S[STAGE_NAMES.length + 1] += Math.hypot(st[o + 6] - st[o + 18], st[o + 8] - st[o + 20]); }
      for (let s = 0; s < STAGE_NAMES.length; s++) {
        const o = (t * STAGE_NAMES.length + s) * 6 + 3 * foot, q = o - STAGE_NAMES.length * 6;
        if (st[o] === st[o]) S[s] += Math.hypot(st[o] - st[q], st[o + 2] - st[q + 2]) * 90;
      }
    }
  }
}

const POPS: Record<string, number[]> = {};
function popStats(key: string, pred: Float32Array, states: Uint8Array, frames: number, targets: Float64Array): void {
  for (let t = 2; t < frames; t++) {
    for (let k = 0; k < 2; k++) {
      const a = footStateName(states[t - 1], k), b = footStateName(states[t], k);
      if (a === b || (a === 'none' && b === 'contact') || (a === 'contact' && b === 'none')) continue;
      const i = 3 * (k === 0 ? J.leftFoot : J.rightFoot), o = t * POSE_FLOATS + i, q = o - POSE_FLOATS, r = q - POSE_FLOATS;
      const pop = Math.hypot(pred[o] - 2 * pred[q] + pred[r], pred[o + 1] - 2 * pred[q + 1] + pred[r + 1], pred[o + 2] - 2 * pred[q + 2] + pred[r + 2]);
      // The same second difference of where the pose wanted the ankle (before the lock): the pose's own jerk.
      const g = 6 * t + 3 * k, h = g - 6, m = h - 6;
      const own = Math.hypot(targets[g] - 2 * targets[h] + targets[m], targets[g + 1] - 2 * targets[h + 1] + targets[m + 1], targets[g + 2] - 2 * targets[h + 2] + targets[m + 2]);
      const n = `${a}→${b}`;
      const e = (POPS[`${key} ${n}`] ??= [0, 0, 0, 0]);
      e[0]++; if (pop > e[1]) { e[1] = pop; e[3] = own; } if (pop > 0.02) e[2]++;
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
  let json = '', oracle = false, cost: LockCost = null;
  const rest: string[] = [];
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--json') json = argv[++i];
    else if (argv[i] === '--oracle') oracle = true;
    else if (argv[i] === '--oracle-engine') cost = 'oracle';
    else if (argv[i] === '--cost') cost = 'own';
    else rest.push(argv[i]);
  }
  const o = parseArgs(rest);
  const t0 = performance.now();
  const r = diagnose(loadDatabases(o), o.params, o.split, () => {}, oracle, cost);
  console.log(`foot-diag: split ${o.split}, params ${JSON.stringify(o.params)}`);
  for (const [k, d] of Object.entries(r)) console.log(describe(k, d));
  for (const protocol of ['crossTrial', 'crossSubject']) {
    const all = { n: 0, skate: 0, skateOff: 0, err: 0, errOff: 0, frames: 0 };
    for (const [k, o] of Object.entries(ORACLE)) if (k.endsWith(protocol)) for (const f of Object.keys(all) as (keyof typeof all)[]) all[f] += o[f];
    if (all.frames > 0) ORACLE[`all ${protocol}`] = all;
  }
  for (const [k, o] of Object.entries(ORACLE)) console.log(`oracle lock ${k}: skate ${(100 * o.skate / o.n).toFixed(1)} cm/s (the Worker's poses ${(100 * o.skateOff / o.n).toFixed(1)}), knees-ankles-toes error ${(100 * o.err / o.frames).toFixed(2)} cm (${(100 * o.errOff / o.frames).toFixed(2)})`);
  for (const protocol of ['crossTrial', 'crossSubject']) {
    const all = emptyOracleCost();
    for (const [k, c] of Object.entries(ORACLE_COST)) if (k.endsWith(protocol)) mergeOracleCost(all, c);
    if (all.frames > 0) ORACLE_COST[`all ${protocol}`] = all;
  }
  for (const [k, c] of Object.entries(ORACLE_COST)) console.log(describeOracleCost(k, c));
  for (const [k, S] of Object.entries(STAGES_SUM)) console.log(`stages ${k}: ` + STAGE_NAMES.map((n, i) => `${n} ${(100 * S[i] / Math.max(1, S[STAGE_NAMES.length])).toFixed(1)}`).join(' · ') + ` cm/s; blend − smoothed ankle gap ${(100 * S[STAGE_NAMES.length + 1] / Math.max(1, S[STAGE_NAMES.length])).toFixed(1)} cm`);
  for (const [k, e] of Object.entries(POPS)) console.log(`pops ${k}: ${e[0]} events, largest ${(100 * e[1]).toFixed(2)} cm (the pose's own there ${(100 * e[3]).toFixed(2)} cm), ${e[2]} over 2 cm`);
  for (const [k, S] of Object.entries(SIG)) console.log(k, Object.entries(S).map(([n, [tp, p, g]]) => `${n}: P ${(tp / Math.max(1, p)).toFixed(2)} R ${(tp / Math.max(1, g)).toFixed(2)}`).join(' · '));
  for (const [k, h] of Object.entries(HSTAT)) console.log(k, 'unlocked planted: pose ankle height <6/<9/<12/≥12 cm × speed <0.3/<0.6/<1/≥1 m/s', JSON.stringify(h.map((r) => r.slice(0, 4))), 'mean weight', h.map((r) => (r[4] / Math.max(1, r[0] + r[1] + r[2] + r[3])).toFixed(2)).join('/'));
  if (json) writeFileSync(json, JSON.stringify(r, null, 1));
  console.log(`foot-diag: ${((performance.now() - t0) / 1000).toFixed(1)} s`);
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main(process.argv.slice(2));
