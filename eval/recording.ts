// `npm run eval -- --recording FILE`: an offline re-run of a recording (docs/recording-format.md).
//
// The recording's solver trace says what the Worker's engine and the page's IK were given, in order
// (src/recording/trace.ts). This module drives a Node engine and a Node IK with the same sequence — the
// recorded database and parameters, or any others (--db, --params) — and reports what can be measured
// without ground truth: jitter, foot skate, hand-to-controller error, frame time, and the difference
// between the recorded and the re-computed poses. With the recorded version and parameters that
// difference is zero, bit for bit: the determinism check.
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { basename, join, resolve } from 'node:path';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import type { SessionParams } from '../src/engine/session.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { EngineHost } from '../src/engine/host.ts';
import { IkSolver } from '../src/engine/ik/index.ts';
import { J, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { INPUT_FLOATS, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME, type PoseSolver } from '../src/engine/types.ts';
import { decodeRecording, type RecordingMeta } from '../src/recording/container.ts';
import { readTrace, type EngineControl, type SolverTrace, type TraceSource } from '../src/recording/trace.ts';
import { jerkSum, PLANTED_HEIGHT } from './metrics.ts';

export interface RerunOptions {
  /** Where the databases named by the trace's load URLs are (their file names). */
  motiondb: string;
  /** A database name (motiondb/NAME.cmdb) or a .cmdb file used instead of every recorded one. */
  db?: string;
  /** Parameter overrides applied on top of the recorded ones. */
  params?: SessionParams;
}

/** Poses of one solver over a recording: recomputed, with their input times and per-frame solve time. */
export interface Rerun {
  frames: number;
  times: Float64Array;
  inputs: Float64Array;
  poses: Float32Array;
  solveMs: Float64Array;
}

export interface Comparison {
  /** Recorded poses compared (an answer to a frame dispatched before recording started has no partner). */
  compared: number;
  unmatched: number;
  /** Poses that differ in any float, and the largest difference of any coordinate (m). */
  differing: number;
  maxAbs: number;
}

export interface SolverReport {
  frames: number;
  /** Mean jerk magnitude over joints (m/s³), third differences at the median frame rate. */
  jitter: number;
  rateHz: number;
  /** Mean horizontal ankle speed (m/s) while that ankle is within PLANTED_HEIGHT of the floor; share of such samples. */
  footSkate: number;
  footLowShare: number;
  /** Wrist to the tracked input wrist (the controller), cm. */
  handErrorMeanCm: number;
  handErrorMaxCm: number;
  /** Node solve() time per frame, ms. */
  frameMsMedian: number;
  frameMsP95: number;
  recordedVsRecomputed: Comparison;
}

export interface RecordingReport {
  file: string;
  meta: RecordingMeta;
  database: string | null;
  params: SessionParams;
  coolmoves: SolverReport & { recordedEngineMsMedian: number | null };
  ik: SolverReport;
}

function databaseFile(url: string | null, o: RerunOptions): string | null {
  const pick = o.db ?? (url ? basename(new URL(url, 'http://x/').pathname) : null);
  if (!pick) return null;
  const file = pick.endsWith('.cmdb') ? (existsSync(pick) ? resolve(pick) : join(o.motiondb, pick)) : join(o.motiondb, `${pick}.cmdb`);
  if (!existsSync(file)) throw new Error(`database ${file} not found (recorded ${url ?? 'none'}; pass --db or --motiondb)`);
  return file;
}

/**
 * Re-runs the Worker's side: src/engine/host.ts — the Worker's own state machine — driven by the trace the
 * Worker wrote: its starting state, every control message and load completion, and every frame it handled,
 * in its own order.
 */
export function rerunEngine(trace: SolverTrace, o: RerunOptions): Rerun & { database: string | null } {
  const n = trace.engineInputs.length / INPUT_FLOATS;
  const out: Rerun = { frames: 0, times: new Float64Array(n), inputs: new Float64Array(n * INPUT_FLOATS), poses: new Float32Array(n * POSE_FLOATS), solveMs: new Float64Array(n) };
  const cache = new Map<string, MotionDatabase>();
  const over = o.params ?? {};
  const dbAt = (url: string): MotionDatabase => {
    const file = databaseFile(url, o)!;
    let db = cache.get(file);
    if (!db) { db = readMotionDatabase(new Uint8Array(readFileSync(file))); cache.set(file, db); }
    return db;
  };
  let host = new EngineHost(), database: string | null = null;
  // What the Worker's load() and loadAuto() do once the bytes are there.
  const use = (src: TraceSource): void => {
    if (!src) return;
    if ('url' in src) database = host.useDatabase(dbAt(src.url)).name;
    else database = host.useAuto(src.auto.map((d) => ({ name: d.name, db: dbAt(o.db ?? d.url) }))).name;
  };
  const pose = new Float32Array(POSE_FLOATS);
  for (const step of trace.engineSteps) {
    if ('control' in step) {
      const c = step.control;
      switch (c.type) {
        case 'start':
          host = new EngineHost();
          host.params = { ...c.params, ...over }; host.body = c.body; host.exclude = c.exclude;
          use(c.source);
          break;
        case 'loaded': use(c.source); break;
        case 'params': host.setParams({ ...c.params, ...over }); break;
        case 'body': host.setBody(c.body); break;
        case 'exclude': host.setExclude(c); break;
        case 'reset': host.reset(); break;
        case 'upgrade': host.upgradeNext(); break;
        default: break; // the IK's controls
      }
      continue;
    }
    const input = trace.engineInputs.subarray(step.frame * INPUT_FLOATS, (step.frame + 1) * INPUT_FLOATS);
    const t0 = performance.now();
    if (!host.solve(input, pose)) continue;
    const i = out.frames++;
    out.solveMs[i] = performance.now() - t0;
    out.poses.set(pose, i * POSE_FLOATS);
    out.inputs.set(input, i * INPUT_FLOATS);
    out.times[i] = input[IN_TIME];
  }
  return { ...out, database };
}

/** Re-runs the page's IK over every frame it solved. */
export function rerunIk(trace: SolverTrace, solver: PoseSolver = new IkSolver()): Rerun {
  const n = trace.ikInputs.length / INPUT_FLOATS;
  const out: Rerun = { frames: 0, times: new Float64Array(n), inputs: trace.ikInputs, poses: new Float32Array(n * POSE_FLOATS), solveMs: new Float64Array(n) };
  for (const step of trace.ikSteps) {
    if ('control' in step) {
      const c = step.control;
      if (c.type === 'ik-reset') solver.reset(); else if (c.type === 'ik-body') solver.setBody(c.body);
      continue;
    }
    const i = out.frames++;
    const input = trace.ikInputs.subarray(step.frame * INPUT_FLOATS, (step.frame + 1) * INPUT_FLOATS);
    out.times[i] = input[IN_TIME];
    const t0 = performance.now();
    solver.solve(input, out.poses.subarray(i * POSE_FLOATS, (i + 1) * POSE_FLOATS));
    out.solveMs[i] = performance.now() - t0;
  }
  return out;
}

/** Compares recorded poses (each with the input time it answered) against a re-run, matched by input time. */
export function compare(recordedTimes: Float64Array, recorded: Float32Array, count: number, rerun: Rerun): Comparison {
  const at = new Map<number, number>();
  for (let i = 0; i < rerun.frames; i++) at.set(rerun.times[i], i);
  const c: Comparison = { compared: 0, unmatched: 0, differing: 0, maxAbs: 0 };
  for (let a = 0; a < count; a++) {
    const i = at.get(recordedTimes[a]);
    if (i === undefined) { c.unmatched++; continue; }
    c.compared++;
    let d = 0;
    for (let k = 0; k < POSE_FLOATS; k++) {
      const x = Math.abs(recorded[a * POSE_FLOATS + k] - rerun.poses[i * POSE_FLOATS + k]);
      if (!(x <= d)) d = x; // NaN counts as a difference
    }
    if (d !== 0) { c.differing++; if (d > c.maxAbs || Number.isNaN(d)) c.maxAbs = Number.isNaN(d) ? Infinity : d; }
  }
  return c;
}

function quantile(values: ArrayLike<number>, q: number): number {
  const s = Array.from(values).sort((a, b) => a - b);
  if (!s.length) return NaN;
  return s[Math.min(s.length - 1, Math.floor(q * (s.length - 1) + 0.5))];
}

/** Ground-truth-free measures of one solver's output sequence. */
export function measure(r: Rerun, comparison: Comparison): SolverReport {
  const n = r.frames;
  const dts: number[] = [];
  for (let i = 1; i < n; i++) { const dt = r.times[i] - r.times[i - 1]; if (dt > 0) dts.push(dt); }
  const dtMed = quantile(dts, 0.5);
  const rateHz = dtMed > 0 ? 1 / dtMed : 0;
  const [jerk, jerkN] = rateHz > 0 ? jerkSum(r.poses, n, rateHz) : [0, 0];
  let skate = 0, skateN = 0, feet = 0;
  for (let i = 1; i < n; i++) {
    const dt = r.times[i] - r.times[i - 1];
    if (!(dt > 0)) continue;
    for (const j of [J.leftFoot, J.rightFoot]) {
      feet++;
      const a = (i - 1) * POSE_FLOATS + 3 * j, b = i * POSE_FLOATS + 3 * j;
      if (!(r.poses[a + 1] < PLANTED_HEIGHT && r.poses[b + 1] < PLANTED_HEIGHT)) continue;
      skate += Math.hypot(r.poses[b] - r.poses[a], r.poses[b + 2] - r.poses[a + 2]) / dt;
      skateN++;
    }
  }
  let hand = 0, handN = 0, handMax = 0;
  for (let i = 0; i < n; i++) {
    const inp = i * INPUT_FLOATS, p = i * POSE_FLOATS;
    for (const [pos, tracked, j] of [[IN_LEFT_POS, IN_LEFT_TRACKED, J.leftHand], [IN_RIGHT_POS, IN_RIGHT_TRACKED, J.rightHand]] as const) {
      if (!r.inputs[inp + tracked]) continue;
      const d = Math.hypot(r.poses[p + 3 * j] - r.inputs[inp + pos], r.poses[p + 3 * j + 1] - r.inputs[inp + pos + 1], r.poses[p + 3 * j + 2] - r.inputs[inp + pos + 2]);
      hand += d; handN++; handMax = Math.max(handMax, d);
    }
  }
  return {
    frames: n,
    jitter: jerkN ? jerk / jerkN : 0,
    rateHz,
    footSkate: skateN ? skate / skateN : 0,
    footLowShare: feet ? skateN / feet : 0,
    handErrorMeanCm: handN ? (100 * hand) / handN : 0,
    handErrorMaxCm: 100 * handMax,
    frameMsMedian: quantile(r.solveMs.subarray(0, n), 0.5),
    frameMsP95: quantile(r.solveMs.subarray(0, n), 0.95),
    recordedVsRecomputed: comparison,
  };
}

export function evaluateRecording(file: string, o: RerunOptions): RecordingReport {
  const { meta, records, truncated } = decodeRecording(new Uint8Array(readFileSync(file)));
  if (truncated) console.warn(`eval: ${file} ends inside a record; the cut-off record is ignored`);
  const trace = readTrace(records);
  if (!trace.engineSteps.some((s) => 'control' in s && s.control.type === 'start')) {
    throw new Error(`${file} has no solver trace (no engine "start" record): it was not recorded by this app's recorder`);
  }
  const engine = rerunEngine(trace, o);
  const ik = rerunIk(trace);
  const a = trace.answers;
  const ikTimes = new Float64Array(ik.frames);
  for (let i = 0; i < ik.frames; i++) ikTimes[i] = trace.ikInputs[i * INPUT_FLOATS + IN_TIME];
  const start = trace.engineSteps.find((s) => 'control' in s && s.control.type === 'start') as { control: Extract<EngineControl, { type: 'start' }> };
  return {
    file, meta, database: engine.database,
    params: { ...(start.control.params as SessionParams), ...(o.params ?? {}) },
    coolmoves: { ...measure(engine, compare(a.inputTime, a.poses, a.count, engine)), recordedEngineMsMedian: a.count ? quantile(a.engineMs, 0.5) : null },
    ik: measure(ik, compare(ikTimes, trace.ikPoses, ik.frames, ik)),
  };
}

export function reportText(r: RecordingReport): string {
  const row = (name: string, s: SolverReport) => {
    const c = s.recordedVsRecomputed;
    return `${name.padEnd(10)} ${String(s.frames).padStart(6)} ${s.rateHz.toFixed(1).padStart(6)} ${s.jitter.toFixed(1).padStart(9)} ${s.footSkate.toFixed(3).padStart(7)} ${(100 * s.footLowShare).toFixed(0).padStart(4)}% ` +
      `${s.handErrorMeanCm.toFixed(2).padStart(6)} ${s.handErrorMaxCm.toFixed(2).padStart(6)} ${s.frameMsMedian.toFixed(3).padStart(7)} ${s.frameMsP95.toFixed(3).padStart(7)}   ` +
      `${c.compared} compared, ${c.differing} differ (max ${c.maxAbs.toExponential(2)} m)${c.unmatched ? `, ${c.unmatched} without a partner` : ''}`;
  };
  return [
    `recording "${r.meta.name}" (${r.meta.source}, ${r.meta.created}, ${r.meta.duration.toFixed(1)} s) — database ${r.database ?? 'none'}, params ${JSON.stringify(r.params)}`,
    `solver     frames     Hz  jitter m/s³  skate m/s low  hand cm mean/max  ms median/p95   recorded vs recomputed`,
    row('CoolMoves', r.coolmoves),
    row('IK', r.ik),
    r.coolmoves.recordedEngineMsMedian !== null ? `recorded engine time in the app (Worker): median ${r.coolmoves.recordedEngineMsMedian.toFixed(3)} ms` : '',
  ].filter(Boolean).join('\n');
}

export const RECORDING_USAGE = `npm run eval -- --recording FILE.cmrec [--db NAME|FILE.cmdb] [--params JSON] [--backend NAME]
                 [--motiondb DIR] [--json OUT]
  re-runs a recording's tracked input through the engine and the IK (the recorded database and parameters
  unless --db / --params / --backend say otherwise) and prints jitter, foot skate, hand-to-controller
  error, frame time and the recorded-vs-recomputed difference (0 = deterministic)`;

/** The CLI hook (eval/cli.ts hands over when --recording is given). Exit code 1 when --expect-identical fails. */
export function recordingMain(argv: readonly string[], motiondbDefault: string): number {
  let file: string | undefined, json: string | undefined, expectIdentical = false;
  const o: RerunOptions = { motiondb: motiondbDefault };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i], v = () => { const x = argv[++i]; if (x === undefined) throw new Error(`${a} needs a value`); return x; };
    switch (a) {
      case '--recording': file = v(); break;
      case '--db': o.db = v(); break;
      case '--params': o.params = { ...o.params, ...(JSON.parse(v()) as SessionParams) }; break;
      case '--backend': o.params = { ...o.params, backend: v() }; break;
      case '--motiondb': o.motiondb = v(); break;
      case '--json': json = v(); break;
      case '--expect-identical': expectIdentical = true; break;
      case '--help': case '-h': console.log(RECORDING_USAGE); return 0;
      default: throw new Error(`unknown argument ${a} with --recording\n${RECORDING_USAGE}`);
    }
  }
  if (!file) throw new Error(`--recording needs a file\n${RECORDING_USAGE}`);
  const report = evaluateRecording(file, o);
  console.log(reportText(report));
  if (json) { writeFileSync(json, JSON.stringify(report, null, 2)); console.log(`wrote ${json}`); }
  const identical = (s: SolverReport) => s.recordedVsRecomputed.compared > 0 && s.recordedVsRecomputed.differing === 0;
  if (expectIdentical && !(identical(report.coolmoves) && identical(report.ik))) {
    console.error('eval: --expect-identical: the re-computed poses differ from the recorded ones');
    return 1;
  }
  return 0;
}
