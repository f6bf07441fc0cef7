// The evaluation runner: every fold of every database, every condition, scored and merged.
//
// One engine per searched database; per fold it is restricted to the fold's windows (keepWindows, one index
// rebuild), then each condition replays the fold's held-out segments from a reset with the held-out
// subject's height. The IK baseline replays the same segments with the IK solver alone.
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import type { PoseSolver } from '../src/engine/types.ts';
import { createEngine, type EngineSession, type SessionParams } from '../src/engine/session.ts';
import { DEFAULT_ACCENT_PARAMS, type AccentParams } from '../src/engine/accentuate.ts';
import { IkSolver } from '../src/engine/ik/index.ts';
import { appConventionHeight, clipsKept, relativeBoneLengths, standingHeadRatio, subjectClips, wristSpan } from '../src/engine/retarget.ts';
import { armSpanFromWrists } from '../src/engine/ik/calibration.ts';
import type { BodyCalibration } from '../src/engine/types.ts';
import { clipSums, distinctJoints, emptySums, finalise, jointGroups, mergeSums, standardDeviation, type JointGroups, type MetricSums, type Metrics } from './metrics.ts';
import { candidateRows, oraclePoses } from './oracle.ts';
import { crossSubjectFolds, crossTrialFolds, type Fold, type Segment, type Split } from './folds.ts';
import { recordSegment, scoreRecording, type Recording } from './replay.ts';
import { DEFAULT_DEVICE, DelayedSolver, deviceRecording, type DeviceCalibration, type DeviceExtras, type DeviceOptions } from './device.ts';
import { dropUntunedWindows, segmentRanges, toReplayFrames, type Ranges, type SplitName } from './split.ts';

export const CONDITIONS = ['coolmoves', 'ik', 'ikTextbook', 'noAlignNoSmooth', 'alignOnly', 'oracle'] as const;
export type Condition = (typeof CONDITIONS)[number];

/**
 * What each condition changes on top of the run's parameters; 'ik' = the fair IK baseline: the IK solver
 * alone, set up in the searched database's mean proportions scaled to the calibrated user (as VRIK would be
 * set up by someone who knew the avatar); 'ikTextbook' = the IK solver with its textbook proportions table;
 * 'oracle' = the closest single searched database pose to the truth per frame (eval/oracle.ts, a reference
 * that knows the answer).
 */
export const CONDITION_PARAMS: Record<Condition, Partial<AccentParams> | 'ik' | 'ikTextbook' | 'oracle'> = {
  coolmoves: { align: true, smooth: true },
  ik: 'ik',
  ikTextbook: 'ikTextbook',
  noAlignNoSmooth: { align: false, smooth: false },
  alignOnly: { align: true, smooth: false },
  oracle: 'oracle',
};

export const PROTOCOLS = ['crossTrial', 'crossSubject', 'external'] as const;
export type ProtocolKey = (typeof PROTOCOLS)[number];

export interface EvalDatabase {
  /** Database name (file stem). */
  name: string;
  activity: string;
  db: MotionDatabase;
  /** The .cmdb file it was read from (the device extras are computed from it). */
  file?: string;
  /** The mocap folder its clips' `source` paths are relative to (default: the ingest's). */
  sourceDir?: string;
}

/** Trials from outside the shipped databases (--trials), replayed against one of them. */
export interface ExternalTrials {
  /** The converted trials. */
  source: EvalDatabase;
  /** The shipped database searched for them. */
  against: EvalDatabase;
  /** Only these trials of the source (default: all). */
  trials?: readonly string[];
}

export interface EvalOptions {
  databases: EvalDatabase[];
  external?: ExternalTrials[];
  conditions?: readonly Condition[];
  protocols?: readonly ProtocolKey[];
  /** Overrides of DEFAULT_ACCENT_PARAMS (and the backend) for every CoolMoves condition. */
  params?: SessionParams;
  /** A fast subset: at most 2 folds per database and protocol, 600 frames per held-out segment. */
  quick?: boolean;
  /** Keeps only the folds it accepts. */
  foldFilter?: (db: EvalDatabase, fold: Fold) => boolean;
  /** Keeps only the held-out segments it accepts (e.g. a tuning split); a fold left with none is skipped. */
  segmentFilter?: (db: EvalDatabase, fold: Fold, segment: Segment) => boolean;
  maxFramesPerSegment?: number;
  log?: (line: string) => void;
  makeIk?: () => IkSolver;
  /** 'device' (default): the device model (eval/device.ts); 'truth': the ideal input of the first evaluation. */
  inputModel?: InputModel;
  device?: Partial<DeviceOptions>;
  /** The device extras of each database (ingest/device.py), by database; required for inputModel 'device'. */
  extras?: (db: EvalDatabase) => DeviceExtras;
  /** 'app' (default): the app's calibration of the device input; 'truth': the subject's own body (a diagnostic). */
  calibration?: 'app' | 'truth';
  /** 'tune': replay only tune frames and search no window touching an untuned frame; 'holdout': only untuned frames. */
  split?: SplitName;
}

export type InputModel = 'device' | 'truth';
export const INPUT_MODELS: readonly InputModel[] = ['device', 'truth'];

export interface FoldResult {
  activity: string;
  database: string;
  protocol: ProtocolKey;
  split: Split;
  name: string;
  frames: number;
  searchedWindows: number;
  conditions: Partial<Record<Condition, ScoredMetrics>>;
  /** How each held-out clip was calibrated (device input) or the ground truth it was given (truth input). */
  calibration: (DeviceCalibration & { clip: string; trueHeight: number })[];
}

/** A condition's numbers over all frames, with the same numbers over the untuned side (eval/split.ts). */
export type ScoredMetrics = Metrics & { untuned: Metrics };
export type ProtocolMetrics = ScoredMetrics & { folds: number; sdFoldFullCm: number };
export type ConditionTable = Partial<Record<Condition, Partial<Record<ProtocolKey, ProtocolMetrics>>>>;

export interface ActivityResult {
  databases: string[];
  /** How each protocol was split for this activity, and its fold count. */
  protocols: Partial<Record<ProtocolKey, { split: Split; folds: number; frames: number }>>;
  conditions: ConditionTable;
}

export interface EvalResult {
  params: AccentParams & { backend: string };
  inputModel: InputModel;
  device: DeviceOptions | null;
  split: SplitName;
  /** CoolMoves with the ideal input (`--input truth`) on the same folds, for the device model's cost. */
  truthInput?: ConditionTable;
  /** The distinct joints (metrics.ts distinctJoints) of each replayed database, by name. */
  distinctJoints: Record<string, number[]>;
  conditions: ConditionTable;
  /** Unweighted mean over activities of each activity's mean (the other average DESIGN.md mentions). */
  meanOfActivities: Partial<Record<Condition, Partial<Record<ProtocolKey, Record<string, number>>>>>;
  activities: Record<string, ActivityResult>;
  folds: FoldResult[];
  seconds: number;
  quick: boolean;
}

interface Task { database: EvalDatabase; searched: EvalDatabase; fold: Fold; protocol: ProtocolKey }

/** The tasks of a run, in order: per database, crossTrial folds then crossSubject folds; then external. */
export function planTasks(opts: EvalOptions): Task[] {
  const protocols = opts.protocols ?? PROTOCOLS;
  const tasks: Task[] = [];
  for (const d of opts.databases) {
    for (const protocol of ['crossTrial', 'crossSubject'] as const) {
      if (!protocols.includes(protocol)) continue;
      let folds = protocol === 'crossTrial' ? crossTrialFolds(d.db) : crossSubjectFolds(d.db);
      if (opts.foldFilter) folds = folds.filter((f) => opts.foldFilter!(d, f));
      if (opts.segmentFilter) {
        folds = folds.map((f) => ({ ...f, segments: f.segments.filter((s) => opts.segmentFilter!(d, f, s)) })).filter((f) => f.segments.length > 0);
      }
      if (opts.quick) folds = folds.slice(0, 2);
      for (const fold of folds) tasks.push({ database: d, searched: d, fold, protocol });
    }
  }
  if (protocols.includes('external')) {
    for (const x of opts.external ?? []) for (const fold of externalFolds(x)) tasks.push({ database: x.source, searched: x.against, fold, protocol: 'external' });
  }
  return tasks;
}

/** One fold per external trial: its clips replayed; the searched database minus that trial, if it holds it. */
export function externalFolds(x: ExternalTrials): Fold[] {
  const src = x.source.db, dst = x.against.db;
  const trials = [...new Set(src.meta.clips.map((c) => c.trial))].filter((t) => !x.trials || x.trials.includes(t));
  return trials.map((trial) => {
    const segments: Segment[] = [];
    src.meta.clips.forEach((c, i) => { if (c.trial === trial) segments.push({ clip: i, start: 0, end: c.frames }); });
    const keep = new Uint8Array(dst.windows);
    for (let w = 0; w < dst.windows; w++) keep[w] = dst.meta.clips[dst.windowClip[w]].trial === trial ? 0 : 1;
    return {
      protocol: 'crossTrial', split: 'external', name: trial, subject: src.meta.clips[segments[0].clip].subject, segments, keep,
    } satisfies Fold;
  });
}

const fmt = (x: number, d = 1) => (Number.isFinite(x) ? x.toFixed(d) : '—');

interface Acc { s: MetricSums; u: MetricSums; foldFull: number[] }
const emptyAcc = (): Acc => ({ s: emptySums(), u: emptySums(), foldFull: [] });
const scored = (a: Acc): ScoredMetrics => ({ ...finalise(a.s), untuned: finalise(a.u) });

export function runEvaluation(opts: EvalOptions): EvalResult {
  const t0 = performance.now();
  const log = opts.log ?? (() => {});
  const conditions = opts.conditions ?? CONDITIONS;
  const inputModel = opts.inputModel ?? 'device';
  const device: DeviceOptions = { ...DEFAULT_DEVICE, ...opts.device };
  const split = opts.split ?? 'all';
  if (inputModel === 'device' && !opts.extras) throw new Error('runEvaluation: inputModel "device" needs the device extras (eval/device.ts loadDeviceExtras)');
  const { backend: _b, ...overrides } = opts.params ?? {};
  // The ideal input's calibration is the database's own height, already in its convention: no head scaling.
  const base: AccentParams = { ...DEFAULT_ACCENT_PARAMS, ...(inputModel === 'truth' ? { headScale: false } : {}), ...overrides };
  const maxFrames = opts.maxFramesPerSegment ?? (opts.quick ? 600 : Infinity);
  const tasks = planTasks(opts);
  const ik = (opts.makeIk ?? (() => new IkSolver()))();
  const engines = new Map<EvalDatabase, EngineSession>();
  const engineFor = (d: EvalDatabase) => {
    let e = engines.get(d);
    if (!e) { e = createEngine(d.db, { params: { ...base, backend: opts.params?.backend } }); engines.set(d, e); }
    return e;
  };
  const groupsOf = new Map<MotionDatabase, JointGroups>();
  const groupsFor = (db: MotionDatabase) => {
    let g = groupsOf.get(db);
    if (!g) { g = jointGroups(distinctJoints(db)); groupsOf.set(db, g); }
    return g;
  };

  // sums[activity][condition][protocol], and the per-fold full-body means for the spread.
  const sums = new Map<string, Map<Condition, Map<ProtocolKey, Acc>>>();
  const activities: Record<string, ActivityResult> = {};
  const folds: FoldResult[] = [];
  const distinct: Record<string, number[]> = {};
  let backendName = '';

  tasks.forEach((task, ti) => {
    const tf = performance.now();
    const { protocol } = task;
    let fold = task.fold;
    const activity = task.searched.activity;
    const srcDb = task.database.db;
    // The frames replayed and scored: all of each segment, or one side of the tuning split.
    // With a split, only that side's frames are replayed at all (cut into their own segments, each from a
    // reset), so no untuned frame reaches a tuning run even as input.
    const side = split === 'tune' ? 'tune' : 'untuned';
    const segs = fold.segments.map((seg) => ({ ...seg, end: Math.min(seg.end, seg.start + maxFrames) }))
      .flatMap((seg) => (split === 'all' ? [seg] : segmentRanges(srcDb, task.database.activity, seg, side).map(([a, b]) => ({ clip: seg.clip, start: a, end: b }))))
      .filter((seg) => seg.end - seg.start >= 2);
    if (segs.length === 0) return;
    if (split === 'tune') {
      fold = { ...fold, keep: dropUntunedWindows(task.searched.db, activity, Uint8Array.from(fold.keep)) };
      // A tune half whose other half is untuned has nothing left to search: no fold for tuning.
      if (!fold.keep.some((k) => k)) return;
    }
    const act = (activities[activity] ??= { databases: [], protocols: {}, conditions: {} });
    if (!act.databases.includes(task.searched.name)) act.databases.push(task.searched.name);
    const p = (act.protocols[protocol] ??= { split: fold.split, folds: 0, frames: 0 });
    p.folds++;
    const extras = inputModel === 'device' ? opts.extras!(task.database) : null;
    const recs: (Recording & { calibration: DeviceCalibration; all: Ranges; untuned: Ranges; seg: Segment })[] = segs.map((seg) => {
      const rec = extras ? deviceRecording(srcDb, extras, seg, device) : { ...recordSegment(srcDb, seg), calibration: truthCalibration(srcDb, fold.subject, base.headScale) };
      if (opts.calibration === 'truth') rec.calibration = truthCalibration(srcDb, fold.subject, base.headScale);
      const rate = rec.rate ?? srcDb.meta.sampleRate;
      const toFrames = (r: Ranges) => toReplayFrames(r, seg, srcDb.meta.sampleRate, rate, rec.frames);
      const untuned: Ranges = split === 'all' ? toFrames(segmentRanges(srcDb, task.database.activity, seg, 'untuned')) : split === 'holdout' ? [[0, rec.frames]] : [];
      return { ...rec, seg, all: [[0, rec.frames]] as Ranges, untuned };
    });
    const frames = recs.reduce((n, r) => n + r.all.reduce((m, [a, b]) => m + b - a, 0), 0);
    p.frames += frames;
    const groups = groupsFor(srcDb);
    distinct[task.database.name] = [...groups.distinct];
    const keptClips = clipsKept(task.searched.db, fold.keep);
    const rel = relativeBoneLengths(task.searched.db, keptClips), headRatio = standingHeadRatio(task.searched.db, keptClips);

    let engine: EngineSession | null = null;
    const result: FoldResult = {
      activity, database: task.searched.name, protocol, split: fold.split, name: fold.name, frames,
      searchedWindows: fold.keep.reduce((n, k) => n + k, 0), conditions: {},
      calibration: recs.map((r) => ({ ...r.calibration, clip: srcDb.meta.clips[r.seg.clip].name, trueHeight: srcDb.meta.subjects[fold.subject]?.height ?? NaN })),
    };
    for (const cond of conditions) {
      const cp = CONDITION_PARAMS[cond];
      const acc = emptyAcc();
      const add = (parts: MetricSums[], rec: (typeof recs)[number]) => {
        // parts: [all ranges…, untuned ranges…]
        parts.slice(0, rec.all.length).forEach((x) => mergeSums(acc.s, x));
        parts.slice(rec.all.length).forEach((x) => mergeSums(acc.u, x));
      };
      for (const rec of recs) {
        const ranges = [...rec.all, ...rec.untuned];
        if (cp === 'oracle') {
          const out = new Float32Array(rec.frames * 63);
          oraclePoses(task.searched.db, candidateRows(task.searched.db, fold.keep), rec.calibration.body.height, rec, out);
          add(ranges.map(([a, b]) => clipSums(out.subarray(a * 63, b * 63), rec.truth.subarray(a * 63, b * 63), b - a, { fs: rec.rate ?? 90, groups })), rec);
          continue;
        }
        let solver: PoseSolver;
        if (cp === 'ik' || cp === 'ikTextbook') {
          ik.setProportions(cp === 'ik' ? rel : null, base.headScale ? headRatio : 0);
          solver = ik; // the app runs the IK on the main thread, on the current frame: no delay
        } else {
          if (!engine) { engine = engineFor(task.searched); engine.keepWindows(fold.keep); backendName = engine.backend; }
          engine.setParams({ ...base, ...cp });
          solver = inputModel === 'device' ? new DelayedSolver(engine, device.delayFrames) : engine;
        }
        solver.setBody(rec.calibration.body);
        add(scoreRecording(solver, rec, groups, ranges), rec);
      }
      result.conditions[cond] = scored(acc);
      const byCond = sums.get(activity) ?? new Map();
      sums.set(activity, byCond);
      const byProt = byCond.get(cond) ?? new Map();
      byCond.set(cond, byProt);
      const into = byProt.get(protocol) ?? emptyAcc();
      byProt.set(protocol, into);
      mergeSums(into.s, acc.s);
      mergeSums(into.u, acc.u);
      into.foldFull.push(finalise(acc.s).freeCm);
    }
    folds.push(result);
    const parts = conditions.map((c) => `${c} ${fmt(result.conditions[c]!.freeCm)}`).join('  ');
    log(`[${ti + 1}/${tasks.length}] ${activity.padEnd(10)} ${protocol.padEnd(12)} ${fold.split.padEnd(7)} ${fold.name.padEnd(16)} ${String(frames).padStart(5)} frames ${String(result.searchedWindows).padStart(6)} windows | freeCm: ${parts} | ${((performance.now() - tf) / 1000).toFixed(1)} s`);
  });

  // Per activity, then over everything (means over all held-out frames).
  const overall = new Map<Condition, Map<ProtocolKey, Acc>>();
  for (const [activity, byCond] of sums) {
    for (const [cond, byProt] of byCond) {
      for (const [protocol, acc] of byProt) {
        const row = (activities[activity].conditions[cond] ??= {});
        row[protocol] = { ...scored(acc), folds: acc.foldFull.length, sdFoldFullCm: standardDeviation(acc.foldFull) };
        const o = overall.get(cond) ?? new Map();
        overall.set(cond, o);
        const oa = o.get(protocol) ?? emptyAcc();
        o.set(protocol, oa);
        mergeSums(oa.s, acc.s);
        mergeSums(oa.u, acc.u);
        oa.foldFull.push(...acc.foldFull);
      }
    }
  }
  const table: ConditionTable = {};
  for (const cond of conditions) {
    const o = overall.get(cond);
    if (!o) continue;
    const row: NonNullable<ConditionTable[Condition]> = {};
    for (const protocol of PROTOCOLS) {
      const acc = o.get(protocol);
      if (acc) row[protocol] = { ...scored(acc), folds: acc.foldFull.length, sdFoldFullCm: standardDeviation(acc.foldFull) };
    }
    table[cond] = row;
  }
  const meanOfActivities: EvalResult['meanOfActivities'] = {};
  const keys = ['distinctCm', 'freeCm', 'upperFreeCm', 'fullCm', 'upperCm', 'lowerCm', 'leftHandCm', 'rightHandCm', 'rawHandCm', 'corrLeft', 'corrRight', 'mpjveCmS', 'jitter', 'gtJitter'] as const;
  for (const cond of conditions) {
    for (const protocol of PROTOCOLS) {
      const rows = Object.values(activities).map((a) => a.conditions[cond]?.[protocol]).filter((m) => m !== undefined);
      if (rows.length === 0) continue;
      const mean: Record<string, number> = { activities: rows.length };
      for (const k of keys) mean[k] = rows.reduce((s, m) => s + m[k], 0) / rows.length;
      ((meanOfActivities[cond] ??= {}))[protocol] = mean;
    }
  }
  return {
    params: { ...base, backend: backendName || (opts.params?.backend ?? 'default') },
    inputModel, device: inputModel === 'device' ? device : null, split, distinctJoints: distinct,
    conditions: table, meanOfActivities, activities, folds,
    seconds: (performance.now() - t0) / 1000, quick: !!opts.quick,
  };
}

/** The ideal input's calibration (`--input truth`): the held-out subject's own height and arm chain. */
function truthCalibration(db: MotionDatabase, subject: number, headScale: boolean): DeviceCalibration {
  return { body: userBody(db, subject, headScale ? 'app' : 'database'), heightFrom: 'truth', armSpanFrom: 'truth' };
}

/**
 * The held-out user's calibration, as the app takes it before a session: standing height, and the arm
 * span from the wrists of a T-pose — here the subject's own chest-to-wrist bone chain, both sides, measured
 * over the subject's clips (the captured T-pose frame is not in the database).
 */
export function userBody(db: MotionDatabase, subject: number, convention: 'app' | 'database' = 'app'): BodyCalibration {
  const metaHeight = db.meta.subjects[subject]?.height ?? 1.7;
  const clips = subjectClips(db, subject);
  // The engine with headScale (the default) takes the app's height convention and converts it
  // (dbConventionHeight); without it, the height is used as it is, in the database's convention.
  const height = convention === 'app' ? appConventionHeight(db, metaHeight, clips) : metaHeight;
  // The bones are the subject's own (relative lengths × its database height); the span is read from their
  // wrists with the calibrated height, as the app reads it from the wrists of a T-pose.
  const wrists = metaHeight * wristSpan(relativeBoneLengths(db, clips));
  return { height, armSpan: wrists > 0 ? armSpanFromWrists(wrists, height) : 0 };
}
