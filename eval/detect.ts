// `npm run eval -- --detect`: how well Auto (src/engine/auto.ts) names the activity of a held-out user.
//
// Every activity database gets one engine, as in the app. For each cross-trial fold of each activity, that
// activity's engine searches only the fold's windows (the held-out trial is not in it); the other
// activities' engines search everything (the trial is in none of them). The fold's held-out segments are
// replayed through Auto from a reset, and every frame's decision counts as one window (the detector's
// choice after that frame's 100 ms feature window). --trials replays external trials against every
// database in full.
//
// Switch time: for every ordered pair of activities, a held-out trial of one is replayed and then, without
// a reset, a held-out trial of the other, moved so its first head position continues from the last (a user
// who changes activity where they stand); the time from the change to the first frame Auto shows the new
// activity is the switch time (null: never switched within the second trial). Each activity's trial is its
// best-recognised held-out one (the recognition itself is what `trials` measures), so the time measures the
// switch, not a trial the detector never named.
import { INPUT_FLOATS, IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS, IN_TIME } from '../src/engine/types.ts';
import { createEngine, type EngineSession, type SessionParams } from '../src/engine/session.ts';
import { AutoSolver } from '../src/engine/auto.ts';
import type { DetectorParams } from '../src/engine/detect.ts';
import { POSE_FLOATS } from '../src/engine/skeleton.ts';
import { crossTrialFolds, type Segment } from './folds.ts';
import { recordSegment, type Recording } from './replay.ts';
import type { BodyCalibration } from '../src/engine/types.ts';
import { userBody, externalFolds, type EvalDatabase, type ExternalTrials } from './runner.ts';
import { splitSide, type SplitName } from './split.ts';

/** A held-out segment as input frames (and the body the calibration gave, when it measured one). */
export type SegmentRecorder = (db: EvalDatabase, seg: Segment) => { rec: Recording; body?: BodyCalibration };

/** The ideal input: the clip's own head and wrists (eval/replay.ts). */
export const idealRecorder: SegmentRecorder = (db, seg) => ({ rec: recordSegment(db.db, seg) });

export interface DetectionTrial {
  /** The held-out trial (or half) replayed. */
  name: string;
  truth: string;
  /** The activity Auto chose on most of the trial's windows. */
  detected: string;
  /** Share of the trial's windows detected correctly. */
  share: number;
  windows: number;
  /**
   * What Auto showed, frame by frame, run-length encoded: [index into `activities` (−1 before its first
   * choice), frames]; the trial's segments in order (each replayed from a reset). Drawn by detection-figure.ts.
   */
  runs: Array<[number, number]>;
}

/**
 * One back-to-back replay: `seconds` from the change to the first frame showing `to` (null: never within
 * the second trial); `fromShown`: Auto showed `from` at the change (else the time says nothing of switching).
 */
export interface DetectionSwitch { from: string; to: string; fromTrial: string; toTrial: string; seconds: number | null; fromShown: boolean }

export interface DetectionResult {
  activities: string[];
  /** confusion[truth][detected], windows. */
  confusion: number[][];
  /** Share of all windows detected correctly. */
  accuracy: number;
  /** Mean over activities of each activity's share (the shipped activities differ 10× in frames). */
  balancedAccuracy: number;
  trials: DetectionTrial[];
  /** Mean switch time over the ordered pairs that switched, of those showing `from` at the change (s). */
  switchSeconds: number | null;
  /** Slowest switch (s), Infinity when some pair never switched. */
  switchWorstSeconds: number | null;
  switches: DetectionSwitch[];
  detector: Partial<DetectorParams>;
}

export interface DetectionOptions {
  /** The activity databases Auto chooses among (every activity database in the index). */
  databases: EvalDatabase[];
  /** External trials (--trials): replayed against every database in full; `against` names their truth. */
  external?: ExternalTrials[];
  params?: SessionParams;
  detector?: Partial<DetectorParams>;
  /** The detector's shared scale (default: pooled over the databases). */
  scale?: Float32Array;
  /**
   * Records a held-out segment as the user's input (default: the ideal input, recordSegment); the device
   * model gives the device's frames and the body the app's calibration measured (then used for setBody).
   */
  record?: SegmentRecorder;
  /**
   * The side of the tuning split replayed and searched (eval/split.ts, splitSide): on 'tune', only tune frames
   * are replayed and no database searches a window touching an untuned frame. Default 'all'.
   */
  split?: SplitName;
  /** At most this many frames per held-out segment. */
  maxFramesPerSegment?: number;
  /** Replay only external trials (no cross-trial folds of the shipped databases). */
  externalOnly?: boolean;
  log?: (line: string) => void;
}

interface Replay { activity: number; name: string; body: BodyCalibration; recs: Recording[]; keep: { db: number; mask: Uint8Array | null } | null }

export function runDetection(opts: DetectionOptions): DetectionResult {
  const dbs = opts.databases;
  const names = dbs.map((d) => d.activity);
  const sessions: EngineSession[] = dbs.map((d) => createEngine(d.db, { params: opts.params }));
  const auto = new AutoSolver(dbs.map((d, i) => ({ name: d.activity, session: sessions[i] })), { detector: opts.detector, scale: opts.scale });
  const n = dbs.length;
  // What each database searches between folds: everything, or on the tune side only its tune windows.
  const side = splitSide(opts.split ?? 'all');
  const base = side.applyBase(dbs, sessions);
  const confusion = names.map(() => new Array<number>(n).fill(0));
  const trials: DetectionTrial[] = [];
  const replays: Replay[] = [];
  const recorder = opts.record ?? idealRecorder;
  // The body: the calibration's (device input) of the replay's first segment, else the subject's truth.
  const recordAll = (db: EvalDatabase, segs: Segment[], subject: number): { recs: Recording[]; body: BodyCalibration } => {
    const cap = opts.maxFramesPerSegment;
    const out = segs.map((seg) => recorder(db, cap ? { ...seg, end: Math.min(seg.end, seg.start + cap) } : seg));
    return { recs: out.map((o) => o.rec), body: out[0]?.body ?? userBody(db.db, subject) };
  };

  if (!opts.externalOnly) {
    dbs.forEach((d, i) => {
      for (const fold of crossTrialFolds(d.db)) {
        const r = side.replayable(d.db, d.activity, fold);
        if (r) replays.push({ activity: i, name: `${d.name} ${fold.name}`, ...recordAll(d, r.segments, fold.subject), keep: { db: i, mask: r.mask } });
      }
    });
  }
  for (const x of opts.external ?? []) {
    const truth = names.indexOf(x.against.activity);
    if (truth < 0) throw new Error(`external trials of ${x.against.activity}: no such activity among ${names.join(', ')}`);
    for (const fold of externalFolds(x)) {
      // The searched database of the trial's activity leaves the trial out if it holds it.
      replays.push({ activity: truth, name: `${x.source.name} ${fold.name}`, ...recordAll(x.source, fold.segments, fold.subject), keep: { db: truth, mask: side.searchable(dbs[truth].db, dbs[truth].activity, fold.keep) } });
    }
  }

  const pose = new Float32Array(POSE_FLOATS);
  const withKeep = <T>(keep: Replay['keep'], f: () => T): T => {
    if (keep) sessions[keep.db].keepWindows(keep.mask);
    try { return f(); } finally { if (keep) sessions[keep.db].keepWindows(base[keep.db]); }
  };

  for (const r of replays) {
    const counts = new Array<number>(n).fill(0);
    const runs: Array<[number, number]> = [];
    withKeep(r.keep, () => {
      auto.setBody(r.body);
      for (const rec of r.recs) {
        auto.reset();
        for (let t = 0; t < rec.frames; t++) {
          auto.solve(rec.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS), pose);
          const c = auto.detector.chosen;
          if (c >= 0) counts[c]++;
          const last = runs[runs.length - 1];
          if (last && last[0] === c && t > 0) last[1]++; else runs.push([c, 1]);
        }
      }
    });
    const total = counts.reduce((a, b) => a + b, 0);
    counts.forEach((c, j) => { confusion[r.activity][j] += c; });
    const detected = counts.indexOf(Math.max(...counts));
    trials.push({ name: r.name, truth: names[r.activity], detected: names[detected], share: total > 0 ? counts[r.activity] / total : 0, windows: total, runs });
    opts.log?.(`detect: ${r.name} (${names[r.activity]}): ${names[detected]}, ${(100 * (total > 0 ? counts[r.activity] / total : 0)).toFixed(1)} % of ${total} windows`);
  }

  // Switch time over ordered pairs of activities: the first replay of each, back to back.
  const switches: DetectionSwitch[] = [];
  const shareOf = new Map(replays.map((r, k) => [r, trials[k].share]));
  const firstOf = names.map((_, i) => replays.filter((r) => r.activity === i).sort((x, y) => shareOf.get(y)! - shareOf.get(x)!)[0]);
  for (let a = 0; a < n; a++) {
    for (let b = 0; b < n; b++) {
      const ra = firstOf[a], rb = firstOf[b];
      if (a === b || !ra || !rb) continue;
      const recA = ra.recs[0], recB = continuing(rb.recs[0], recA);
      // Both held-out trials stay out of their own activity's search throughout.
      if (ra.keep) sessions[ra.keep.db].keepWindows(ra.keep.mask);
      if (rb.keep) sessions[rb.keep.db].keepWindows(rb.keep.mask);
      auto.setBody(ra.body);
      auto.reset();
      for (let t = 0; t < recA.frames; t++) auto.solve(recA.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS), pose);
      let seconds: number | null = null;
      const fromShown = auto.detector.chosen === a;
      const t0 = recB.input[IN_TIME];
      for (let t = 0; t < recB.frames; t++) {
        const input = recB.input.subarray(t * INPUT_FLOATS, (t + 1) * INPUT_FLOATS);
        auto.solve(input, pose);
        if (auto.detector.chosen === b) { seconds = input[IN_TIME] - t0; break; }
      }
      if (ra.keep) sessions[ra.keep.db].keepWindows(base[ra.keep.db]);
      if (rb.keep) sessions[rb.keep.db].keepWindows(base[rb.keep.db]);
      switches.push({ from: names[a], to: names[b], fromTrial: ra.name, toTrial: rb.name, seconds, fromShown });
      opts.log?.(`detect: switch ${ra.name} → ${rb.name}: ${seconds === null ? 'never' : `${seconds.toFixed(2)} s`}${fromShown ? '' : ` (${names[a]} not shown at the change)`}`);
    }
  }

  const correct = names.reduce((s, _, i) => s + confusion[i][i], 0);
  const all = confusion.reduce((s, row) => s + row.reduce((x, y) => x + y, 0), 0);
  const perActivity = confusion.map((row, i) => { const t = row.reduce((x, y) => x + y, 0); return t > 0 ? row[i] / t : NaN; }).filter((x) => Number.isFinite(x));
  const valid = switches.filter((s) => s.fromShown);
  const done = valid.filter((s) => s.seconds !== null).map((s) => s.seconds as number);
  return {
    activities: names,
    confusion,
    accuracy: all > 0 ? correct / all : 0,
    balancedAccuracy: perActivity.length ? perActivity.reduce((a, b) => a + b, 0) / perActivity.length : 0,
    trials,
    switchSeconds: done.length ? done.reduce((a, b) => a + b, 0) / done.length : null,
    switchWorstSeconds: valid.length === 0 ? null : done.length < valid.length ? Infinity : Math.max(...done),
    switches,
    detector: { ...auto.detector.params },
  };
}

/**
 * `next` moved (in x and z) so its first head position is `prev`'s last, and its time continuing one
 * 90 Hz frame after prev's end: the second activity begins where the first ended.
 */
export function continuing(next: Recording, prev: Recording): Recording {
  const input = next.input.slice();
  const last = (prev.frames - 1) * INPUT_FLOATS;
  const dx = prev.input[last + IN_HEAD_POS] - next.input[IN_HEAD_POS];
  const dz = prev.input[last + IN_HEAD_POS + 2] - next.input[IN_HEAD_POS + 2];
  const step = next.frames > 1 ? next.input[INPUT_FLOATS + IN_TIME] - next.input[IN_TIME] : 1 / 90;
  const dt = prev.input[last + IN_TIME] + step - next.input[IN_TIME];
  for (let t = 0; t < next.frames; t++) {
    const o = t * INPUT_FLOATS;
    input[o + IN_TIME] += dt;
    for (const at of [IN_HEAD_POS, IN_LEFT_POS, IN_RIGHT_POS]) { input[o + at] += dx; input[o + at + 2] += dz; }
  }
  return { frames: next.frames, input, truth: next.truth };
}
