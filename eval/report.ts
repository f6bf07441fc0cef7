// The evaluation's outputs: the JSON of every number, a markdown summary and the Figure-4-style charts.
//
// Tables are built from column lists (COLUMNS below), so a new metric is one entry, not a new table.
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { barChartSvg, CONDITION_COLOURS, CONDITION_LABELS } from './charts.ts';
import { roundMetrics, type Metrics } from './metrics.ts';
import { CONDITIONS, type Condition, type ConditionTable, type EvalDatabase, type EvalResult, type ProtocolKey, type ProtocolMetrics } from './runner.ts';
import { JOINT_NAMES } from '../src/engine/skeleton.ts';
import { SCHEMA } from './schema.ts';

export { SCHEMA };

export const PROTOCOL_LABELS: Record<ProtocolKey, string> = {
  crossTrial: 'cross-trial (leave one trial out)',
  crossSubject: 'cross-subject (leave one subject out)',
  external: 'external trials (--trials) against the shipped database',
};

export interface Target {
  name: string;
  goal: string;
  value: string;
  met: boolean | null;
}

const get = (r: EvalResult, c: Condition, p: ProtocolKey): ProtocolMetrics | undefined => r.conditions[c]?.[p];
const f = (x: number | undefined | null, d = 1) => (x !== undefined && x !== null && Number.isFinite(x) ? x.toFixed(d) : '—');
const pct = (a: number, b: number) => (100 * (b - a)) / b;

/** A table column: its header and how to print one block of metrics. */
export interface Column { head: string; cell: (m: Metrics) => string }
export const COLUMNS: Column[] = [
  { head: 'free', cell: (m) => `**${f(m.freeCm, 2)}**` },
  { head: 'upper free', cell: (m) => f(m.upperFreeCm, 2) },
  { head: 'lower', cell: (m) => f(m.lowerCm, 2) },
  { head: 'distinct', cell: (m) => f(m.distinctCm, 2) },
  { head: 'raw hands', cell: (m) => f(m.rawHandCm, 2) },
  { head: 'hands L / R', cell: (m) => `${f(m.leftHandCm, 2)} / ${f(m.rightHandCm, 2)}` },
  { head: 'MPJVE cm/s', cell: (m) => f(m.mpjveCmS, 1) },
  { head: 'jitter m/s³ (× GT)', cell: (m) => `${f(m.jitter, 0)} (${f(m.jitter / m.gtJitter, 2)} ×)` },
  { head: 'foot skate cm/s (GT)', cell: (m) => `${f(m.footSkateCmS, 1)} (${f(m.gtFootSkateCmS, 1)})` },
  { head: 'foot pop cm', cell: (m) => f(m.footPopCm, 2) },
  { head: 'foot height r L / R', cell: (m) => `${f(m.footHeightCorrLeft, 2)} / ${f(m.footHeightCorrRight, 2)}` },
  { head: 'feet below floor (frames)', cell: (m) => String(m.footBelowFloorFrames) },
  { head: '21-name full', cell: (m) => f(m.fullCm, 2) },
];

/** The issue's targets (issues 10 and 17), on the untuned side. null: not measurable in this run. */
export function checkTargets(r: EvalResult): Target[] {
  const out: Target[] = [];
  const U = (c: Condition, p: ProtocolKey, t: ConditionTable = r.conditions) => t[c]?.[p]?.untuned;
  const ct = U('coolmoves', 'crossTrial'), tt = r.truthInput ? U('coolmoves', 'crossTrial', r.truthInput) : undefined;
  if (r.inputModel === 'device') {
    const cost = ct && tt ? ct.freeCm - tt.freeCm : undefined;
    out.push({ name: 'device model cost, cross-trial freeCm (device − truth input)', goal: '≤ 1.0 cm', value: cost === undefined ? '—' : `${f(cost, 2)} cm (${f(ct!.freeCm, 2)} vs ${f(tt!.freeCm, 2)})`, met: cost === undefined ? null : cost <= 1.0 });
  }
  for (const [p, freeGoal] of [['crossTrial', 25], ['crossSubject', 15]] as const) {
    const m = U('coolmoves', p), ik = U('ik', p);
    const g = m && ik ? pct(m.freeCm, ik.freeCm) : undefined;
    out.push({ name: `${p} freeCm below the fair IK's`, goal: `≥ ${freeGoal} %`, value: g === undefined ? '—' : `${f(g, 1)} % (${f(m!.freeCm, 2)} vs ${f(ik!.freeCm, 2)} cm)`, met: g === undefined ? null : g >= freeGoal });
    const l = m && ik ? pct(m.lowerCm, ik.lowerCm) : undefined;
    out.push({ name: `${p} lowerCm below the fair IK's`, goal: '≥ 30 %', value: l === undefined ? '—' : `${f(l, 1)} % (${f(m!.lowerCm, 2)} vs ${f(ik!.lowerCm, 2)} cm)`, met: l === undefined ? null : l >= 30 });
    const ratio = m ? m.jitter / m.gtJitter : undefined;
    out.push({ name: `${p} jitter / ground truth's`, goal: '≤ 3 ×', value: ratio === undefined ? '—' : `${f(ratio, 2)} × (${f(m!.jitter, 0)} vs ${f(m!.gtJitter, 0)} m/s³)`, met: ratio === undefined ? null : ratio <= 3 });
  }
  const act = (a: string, c: Condition, p: ProtocolKey) => r.activities[a]?.conditions[c]?.[p]?.untuned;
  {
    const m = act('boxing', 'coolmoves', 'crossSubject'), ik = act('boxing', 'ik', 'crossSubject');
    const g = m && ik ? pct(m.freeCm, ik.freeCm) : undefined;
    out.push({ name: 'boxing crossSubject freeCm below the fair IK\'s', goal: '≥ 20 %', value: g === undefined ? '—' : `${f(g, 1)} % (${f(m!.freeCm, 2)} vs ${f(ik!.freeCm, 2)} cm)`, met: g === undefined ? null : g >= 20 });
  }
  {
    const m = act('climbing', 'coolmoves', 'crossSubject'), ik = act('climbing', 'ik', 'crossSubject');
    const g = m && ik ? pct(m.freeCm, ik.freeCm) : undefined;
    out.push({ name: 'climbing crossSubject freeCm below the fair IK\'s', goal: '≥ 30 %', value: g === undefined ? '—' : `${f(g, 1)} % (${f(m!.freeCm, 2)} vs ${f(ik!.freeCm, 2)} cm)`, met: g === undefined ? null : g >= 30 });
    const lo = m ? Math.min(m.footHeightCorrLeft, m.footHeightCorrRight) : undefined;
    out.push({ name: 'climbing crossSubject foot-height correlation (worse foot)', goal: '≥ 0.6', value: m ? `L ${f(m.footHeightCorrLeft, 2)} / R ${f(m.footHeightCorrRight, 2)} (IK ${f(ik?.footHeightCorrLeft, 2)} / ${f(ik?.footHeightCorrRight, 2)})` : '—', met: lo === undefined ? null : lo >= 0.6 });
    const all = r.activities.climbing?.conditions.coolmoves?.crossSubject;
    out.push({ name: 'climbing crossSubject frames with a foot below the floor', goal: '0', value: all ? `${all.footBelowFloorFrames} of ${all.frames}` : '—', met: all ? all.footBelowFloorFrames === 0 : null });
  }
  return out;
}

function roundTable(t: ConditionTable | undefined): Record<string, Record<string, unknown>> {
  const out: Record<string, Record<string, unknown>> = {};
  for (const [c, byP] of Object.entries(t ?? {})) {
    out[c] = {};
    for (const [p, m] of Object.entries(byP ?? {})) out[c][p] = roundMetrics(m);
  }
  return out;
}

/** How the held-out clips were calibrated: counts by method and the height error against the subjects'. */
export function calibrationSummary(r: EvalResult): Record<string, unknown> {
  const seen = new Map<string, EvalResult['folds'][number]['calibration'][number]>();
  for (const fo of r.folds) for (const c of fo.calibration) seen.set(`${fo.database}/${c.clip}`, c);
  const all = [...seen.values()];
  const count = (k: 'heightFrom' | 'armSpanFrom') => Object.fromEntries([...new Set(all.map((c) => c[k]))].map((v) => [v, all.filter((c) => c[k] === v).length]));
  const err = all.filter((c) => Number.isFinite(c.trueHeight)).map((c) => (c.body.height - c.trueHeight) / c.trueHeight);
  const mean = err.length ? err.reduce((a, b) => a + b, 0) / err.length : NaN;
  return {
    clips: all.length, heightFrom: count('heightFrom'), armSpanFrom: count('armSpanFrom'),
    heightErrorMeanPct: Math.round(1000 * mean) / 10,
    heightErrorMaxAbsPct: Math.round(1000 * Math.max(0, ...err.map(Math.abs))) / 10,
    perClip: all.map((c) => ({ clip: c.clip, height: Math.round(c.body.height * 1000) / 1000, trueHeight: c.trueHeight, heightFrom: c.heightFrom, armSpan: Math.round(c.body.armSpan * 1000) / 1000, armSpanFrom: c.armSpanFrom })),
  };
}

export function resultJson(r: EvalResult, dbs: readonly EvalDatabase[], command: string): Record<string, unknown> {
  const activities: Record<string, unknown> = {};
  for (const [name, a] of Object.entries(r.activities)) activities[name] = { databases: a.databases, protocols: a.protocols, conditions: roundTable(a.conditions) };
  return {
    schema: SCHEMA,
    generated: new Date().toISOString(),
    command,
    inputModel: r.inputModel,
    device: r.device,
    split: r.split,
    units: {
      distinctCm: 'cm, mean over held-out frames of the mean over the distinct joints (joints at the same point over a whole database counted once: eval/metrics.ts distinctJoints) of the world-space Euclidean error',
      freeCm: 'cm, the same over the distinct joints other than the head (the input) and the wrists (pulled onto the controllers): what the engine had to guess',
      upperFreeCm: 'cm, the free joints of the upper body', lowerCm: 'cm, the distinct joints of the lower body (hips, legs, feet, toes)',
      fullCm: 'cm, mean over all 21 joint names, duplicates counted (paper-comparable only)',
      upperCm: 'cm, all 12 UPPER_BODY names', leftHandCm: 'cm, the left wrist joint as shown', rightHandCm: 'cm, the right wrist joint as shown',
      rawHandCm: 'cm, both wrists in the engine\'s pose before the wrist pull (what the match predicted)',
      perJointCm: 'cm, per joint in skeleton.ts order (JOINT_NAMES)',
      corrLeft: 'Pearson r of input vs output wrist, head-relative, per axis, mean of x/y/z, then frame-weighted over clips',
      corrLeftWorld: 'the same on world positions',
      mpjveCmS: 'cm/s, mean over distinct joints and frames of |v_pred − v_gt|, v by first differences × the rate',
      jitter: 'm/s³, mean over distinct joints and frames of |third difference × rate³| (AGRoL pred_jitter before its /100)',
      gtJitter: 'm/s³, the same on the ground truth',
      footSkateCmS: 'cm/s, mean horizontal speed of the output ankles in frames where the truth ankle is planted (< 15 cm/s, < 15 cm high)',
      footPopCm: 'cm, the largest per-frame move of an output ankle on a frame where its foot lock locked, released or finished blending (engine/foot-lock.ts)',
      gtFootSkateCmS: 'cm/s, the truth ankle speed in those frames',
      footHeightCorrLeft: 'Pearson r over time of the output\'s and the truth\'s left ankle height, per clip, frame-weighted (0 where either does not move)',
      footBelowFloorFrames: 'frames with an output ankle or toe more than 1 mm below the floor',
      msPerFrame: 'ms of solve() per frame (wall clock, this machine, shared)',
      sdFoldFullCm: 'cm, standard deviation of the per-fold freeCm means',
      untuned: 'the same metrics over the untuned side of the tuning split only (eval/split.json)',
    },
    averaging: 'conditions.* are means over all held-out frames of all activities; activities.<name>.conditions.* over that activity\'s held-out frames; meanOfActivities.* the unweighted mean of the activity means. crossSubject covers only activities with two or more subjects. Every block has an `untuned` block: the same over the frames of the untuned side of eval/split.json.',
    params: r.params,
    quick: r.quick,
    seconds: Math.round(r.seconds * 10) / 10,
    calibration: calibrationSummary(r),
    databases: dbs.map((d) => ({
      name: d.name, activity: d.activity, kind: d.db.meta.kind, clips: d.db.meta.clips.length,
      trials: new Set(d.db.meta.clips.map((c) => c.trial)).size, subjects: d.db.meta.subjects.map((s) => ({ id: s.id, height: s.height })),
      frames: d.db.frames, windows: d.db.windows, strideFrames: d.db.meta.strideFrames, featureFrame: d.db.meta.featureFrame,
      augmentation: d.db.meta.augmentation, groupWeights: d.db.meta.groupWeights,
      distinctJoints: r.distinctJoints?.[d.name],
    })),
    conditions: roundTable(r.conditions),
    truthInput: r.truthInput ? { conditions: roundTable(r.truthInput) } : null,
    meanOfActivities: r.meanOfActivities,
    activities,
    targets: checkTargets(r),
    folds: r.folds.map((x) => ({ ...x, conditions: Object.fromEntries(Object.entries(x.conditions).map(([c, m]) => [c, roundMetrics(m)])) })),
  };
}

function table(L: string[], rows: [string, Metrics | undefined][]): void {
  L.push(`| | ${COLUMNS.map((c) => c.head).join(' | ')} | frames |`);
  L.push(`|---|${COLUMNS.map(() => '---').join('|')}|---|`);
  for (const [name, m] of rows) if (m) L.push(`| ${name} | ${COLUMNS.map((c) => c.cell(m)).join(' | ')} | ${m.frames} |`);
  L.push('');
}

export function markdown(r: EvalResult, dbs: readonly EvalDatabase[], command: string): string {
  const L: string[] = [];
  const conds = CONDITIONS.filter((c) => r.conditions[c]);
  const protocols = (['crossTrial', 'crossSubject', 'external'] as const).filter((p) => conds.some((c) => get(r, c, p)));
  const dev = r.device;
  L.push('# CoolMoves XR — evaluation results', '');
  L.push(`Generated by \`${command}\` in ${r.seconds.toFixed(0)} s${r.quick ? ' (**--quick subset**: not the reported numbers)' : ''}. Protocol: [docs/evaluation.md](../evaluation.md). Full numbers: [results.json](results.json).`, '');
  L.push(`**Input: ${r.inputModel}**${dev ? ` — a headset model: viewer and grip poses from the mocap through the app's conversion (src/engine/xr-input.ts), ${dev.rate} Hz, seeded noise σ ${dev.headNoise * 1000} mm (head) / ${dev.handNoise * 1000} mm (controllers), the Worker's ${dev.delayFrames}-frame delay and the app's arm re-solve, the app's calibration` : ' — the ideal input of the first evaluation (the mocap head and wrists, the subjects\' own heights and arm chains)'}. Split: ${r.split}.`, '');
  L.push('**free** = mean error over the distinct joints other than the head (the input) and the wrists (pulled onto the controllers): the joints the engine guessed; the headline number. **lower** = distinct lower-body joints; **distinct** = every distinct joint; **raw hands** = the wrists before the pull; **21-name full** = the paper\'s mean over all 21 names with the duplicates counted, for comparison only. cm; means over held-out frames. Jitter = mean jerk, m/s³ (× the ground truth\'s). Foot skate = output ankle speed while the truth\'s is planted. Foot height r = correlation over time of the output\'s and the truth\'s ankle heights.', '');
  for (const side of ['untuned', 'all'] as const) {
    L.push(side === 'untuned' ? '## Untuned side (the reported numbers: frames no tuning saw, eval/split.json)' : '## All held-out frames', '');
    for (const p of protocols) {
      L.push(`### ${PROTOCOL_LABELS[p]}`, '');
      table(L, conds.map((c) => [CONDITION_LABELS[c], side === 'untuned' ? get(r, c, p)?.untuned : get(r, c, p)]));
    }
  }
  if (r.truthInput) {
    L.push('## Device input against the ideal input (CoolMoves)', '');
    for (const p of protocols) {
      const d = get(r, 'coolmoves', p), t = r.truthInput.coolmoves?.[p];
      if (!d || !t) continue;
      L.push(`### ${PROTOCOL_LABELS[p]}`, '');
      table(L, [['device, untuned', d.untuned], ['truth, untuned', t.untuned], ['device, all frames', d], ['truth, all frames', t]]);
    }
  }
  L.push('## By activity (untuned side; all frames in brackets), freeCm', '');
  L.push(`| activity | protocol | split | folds | frames | ${conds.map((c) => CONDITION_LABELS[c]).join(' | ')} |`);
  L.push(`|---|---|---|---|---|${conds.map(() => '---').join('|')}|`);
  for (const [name, a] of Object.entries(r.activities)) {
    for (const p of protocols) {
      const info = a.protocols[p];
      if (!info) continue;
      const cells = conds.map((c) => { const m = a.conditions[c]?.[p]; return m ? `${f(m.untuned.freeCm, 2)} (${f(m.freeCm, 2)}; lower ${f(m.untuned.lowerCm, 1)}, foot r ${f(m.untuned.footHeightCorrLeft, 2)}/${f(m.untuned.footHeightCorrRight, 2)})` : '—'; });
      L.push(`| ${name} | ${p} | ${info.split}${info.split === 'halves' ? ' (single trial: two time halves, 9-frame guard)' : ''} | ${info.folds} | ${info.frames} | ${cells.join(' | ')} |`);
    }
  }
  L.push('');
  const targets = checkTargets(r);
  if (targets.some((t) => t.met !== null)) {
    L.push('## Targets (untuned side)', '');
    L.push('| target | goal | measured | met |', '|---|---|---|---|');
    for (const t of targets) L.push(`| ${t.name} | ${t.goal} | ${t.value} | ${t.met === null ? 'n/a' : t.met ? 'yes' : '**no**'} |`);
    L.push('');
  }
  const cal = calibrationSummary(r) as { clips: number; heightFrom: Record<string, number>; armSpanFrom: Record<string, number>; heightErrorMeanPct: number; heightErrorMaxAbsPct: number };
  L.push('## Calibration', '');
  L.push(`${cal.clips} held-out clips. Height from: ${Object.entries(cal.heightFrom).map(([k, v]) => `${k} ${v}`).join(', ')}; arm span from: ${Object.entries(cal.armSpanFrom).map(([k, v]) => `${k} ${v}`).join(', ')} ('none': the trial has no T-pose frame, so no arm span is calibrated; 'rejected': the T-pose detector timed out). Height against the subject's measured (head-top) height: mean ${f(cal.heightErrorMeanPct, 1)} %, worst ${f(cal.heightErrorMaxAbsPct, 1)} %.`, '');
  L.push('## Databases', '');
  L.push('| database | activity | trials | subjects (height m) | clips | frames | windows searched (stored) | distinct joints | speeds | stride | feature frame |', '|---|---|---|---|---|---|---|---|---|---|---|');
  for (const d of dbs) {
    const m = d.db.meta;
    const dj = r.distinctJoints?.[d.name];
    L.push(`| ${d.name} | ${d.activity} | ${new Set(m.clips.map((c) => c.trial)).size} | ${m.subjects.map((s) => `${s.id} (${s.height})`).join(', ')} | ${m.clips.length} | ${d.db.frames} | ${d.db.windows} (${m.windows}${m.mirrorWindows ? ', mirrored at load' : ''}) | ${dj ? `${dj.length}` : '—'} | ${m.augmentation.join(', ')} | ${m.strideFrames} | ${m.featureFrame} |`);
  }
  L.push('');
  L.push('## Parameters', '', '```json', JSON.stringify(r.params, (_k, v) => (v === Infinity ? 'Infinity' : v)), '```', '');
  L.push('## Charts', '');
  for (const p of protocols) L.push(`![Figure 4A, ${p}](fig4a-body-parts-${p}.svg)`, '');
  for (const p of protocols) L.push(`![Figure 4B, ${p}](fig4b-activities-${p}.svg)`, '');
  for (const p of protocols) L.push(`![Per-joint error, ${p}](fig4c-joints-${p}.svg)`, '');
  return L.join('\n');
}

/** Short joint labels for the per-joint chart (the VRM bone names are too long to sit under a bar). */
const JOINT_LABELS: Record<string, string> = {
  leftShoulder: 'L clavicle', leftUpperArm: 'L shoulder', leftLowerArm: 'L elbow', leftHand: 'L wrist',
  rightShoulder: 'R clavicle', rightUpperArm: 'R shoulder', rightLowerArm: 'R elbow', rightHand: 'R wrist',
  leftUpperLeg: 'L hip', leftLowerLeg: 'L knee', leftFoot: 'L ankle', leftToes: 'L toes',
  rightUpperLeg: 'R hip', rightLowerLeg: 'R knee', rightFoot: 'R ankle', rightToes: 'R toes',
};

export function charts(r: EvalResult): Record<string, string> {
  const conds = CONDITIONS.filter((c) => r.conditions[c]);
  const out: Record<string, string> = {};
  const sub = `untuned side, ${r.inputModel} input`;
  for (const p of ['crossTrial', 'crossSubject', 'external'] as const) {
    if (!conds.some((c) => get(r, c, p))) continue;
    const parts = [['free joints', 'freeCm'], ['upper free', 'upperFreeCm'], ['lower body', 'lowerCm'], ['all distinct', 'distinctCm'], ['raw hands', 'rawHandCm']] as const;
    out[`fig4a-body-parts-${p}.svg`] = barChartSvg({
      title: `A) Joint error by body part — ${p}`,
      subtitle: `${sub}; distinct joints only`,
      yLabel: 'mean joint error (cm)',
      groups: parts.map(([g]) => g),
      series: conds.map((c) => ({ name: CONDITION_LABELS[c], colour: CONDITION_COLOURS[c], values: parts.map(([, k]) => get(r, c, p)?.untuned[k] ?? null) })),
    });
    const acts = Object.keys(r.activities).filter((a) => r.activities[a].protocols[p]);
    out[`fig4b-activities-${p}.svg`] = barChartSvg({
      title: `B) Free-joint error by activity — ${p}`,
      subtitle: `${sub}; ` + acts.map((a) => `${a}: ${r.activities[a].protocols[p]!.split}`).join(' · '),
      yLabel: 'mean free-joint error (cm)',
      groups: acts,
      series: conds.map((c) => ({ name: CONDITION_LABELS[c], colour: CONDITION_COLOURS[c], values: acts.map((a) => r.activities[a].conditions[c]?.[p]?.untuned.freeCm ?? null) })),
    });
    // Per joint: the distinct joints of every database (their union), CoolMoves against the fair IK.
    const joints = [...new Set(Object.values(r.distinctJoints ?? {}).flat())].sort((a, b) => a - b);
    const pj = (['coolmoves', 'ik'] as const).filter((c) => get(r, c, p));
    out[`fig4c-joints-${p}.svg`] = barChartSvg({
      title: `C) Error per joint — ${p}`,
      subtitle: `${sub}; distinct joints (head and wrists are input / pulled)`,
      yLabel: 'mean joint error (cm)',
      groups: joints.map((j) => JOINT_LABELS[JOINT_NAMES[j]] ?? JOINT_NAMES[j]),
      series: pj.map((c) => ({ name: CONDITION_LABELS[c], colour: CONDITION_COLOURS[c], values: joints.map((j) => get(r, c, p)?.untuned.perJointCm[j] ?? null) })),
      decimals: 0,
      width: 1100,
    });
  }
  return out;
}

/** The results JSON as written to disk (Infinity, as in threshold, spelled "Infinity"). */
export function resultJsonText(r: EvalResult, dbs: readonly EvalDatabase[], command: string): string {
  return JSON.stringify(resultJson(r, dbs, command), (_k, v) => (v === Infinity ? 'Infinity' : v), 1) + '\n';
}

/** Writes README.md, results.json and the SVGs into `dir` (and the JSON to `jsonPath` too, if given). */
export function writeOutputs(r: EvalResult, dbs: readonly EvalDatabase[], dir: string, command: string, jsonPath?: string): string[] {
  mkdirSync(dir, { recursive: true });
  // Sections other modes wrote into the same results.json (`--detect`'s "detection" and "fallback") stay.
  const own = resultJson(r, dbs, command);
  const prev = join(dir, 'results.json');
  if (existsSync(prev)) {
    try {
      const old = JSON.parse(readFileSync(prev, 'utf8')) as Record<string, unknown>;
      for (const [k, v] of Object.entries(old)) if (!(k in own)) own[k] = v;
    } catch { /* an unreadable old file is replaced */ }
  }
  const json = JSON.stringify(own, (_k, v) => (v === Infinity ? 'Infinity' : v), 1) + '\n';
  const files: string[] = [];
  const put = (name: string, text: string) => { const p = join(dir, name); writeFileSync(p, text); files.push(p); };
  put('README.md', markdown(r, dbs, command));
  put('results.json', json);
  for (const [name, svg] of Object.entries(charts(r))) put(name, svg);
  if (jsonPath) { writeFileSync(jsonPath, json); files.push(jsonPath); }
  return files;
}

/** The final console table. */
export function consoleTable(r: EvalResult): string {
  const L: string[] = [];
  const conds = CONDITIONS.filter((c) => r.conditions[c]);
  const heads = ['free', 'upFree', 'lower', 'distin', 'rawHnd', 'MPJVE', 'jit×GT', 'skate', 'ftCorL', 'ftCorR', 'full21', 'ms/fr'];
  for (const p of ['crossTrial', 'crossSubject', 'external'] as const) {
    if (!conds.some((c) => get(r, c, p))) continue;
    L.push(`\n${PROTOCOL_LABELS[p]} — cm, ${r.inputModel} input; untuned side [all frames]`);
    L.push(`${'condition'.padEnd(16)} ${heads.map((h) => h.padStart(7)).join(' ')}  frames  [free all]`);
    for (const c of conds) {
      const a = get(r, c, p);
      if (!a) continue;
      const m = a.untuned;
      const v = [f(m.freeCm, 2), f(m.upperFreeCm, 2), f(m.lowerCm, 2), f(m.distinctCm, 2), f(m.rawHandCm, 2), f(m.mpjveCmS, 1), f(m.jitter / m.gtJitter, 2), f(m.footSkateCmS, 1), f(m.footHeightCorrLeft, 2), f(m.footHeightCorrRight, 2), f(m.fullCm, 2), f(a.msPerFrame, 3)];
      L.push(`${c.padEnd(16)} ${v.map((x) => x.padStart(7)).join(' ')}  ${String(m.frames).padStart(6)}  [${f(a.freeCm, 2)}]`);
    }
    const t = r.truthInput?.coolmoves?.[p];
    if (t) L.push(`${'(truth input)'.padEnd(16)} ${[f(t.untuned.freeCm, 2), f(t.untuned.upperFreeCm, 2), f(t.untuned.lowerCm, 2), f(t.untuned.distinctCm, 2), f(t.untuned.rawHandCm, 2), f(t.untuned.mpjveCmS, 1), f(t.untuned.jitter / t.untuned.gtJitter, 2), f(t.untuned.footSkateCmS, 1), f(t.untuned.footHeightCorrLeft, 2), f(t.untuned.footHeightCorrRight, 2), f(t.untuned.fullCm, 2), f(t.msPerFrame, 3)].map((x) => x.padStart(7)).join(' ')}  ${String(t.untuned.frames).padStart(6)}  [${f(t.freeCm, 2)}]`);
  }
  L.push('\nper activity, freeCm untuned [all]:');
  for (const [name, a] of Object.entries(r.activities)) {
    for (const [p, info] of Object.entries(a.protocols)) {
      L.push(`  ${name.padEnd(12)} ${p.padEnd(12)} ${info!.split.padEnd(8)} ` + conds.map((c) => { const m = a.conditions[c]?.[p as ProtocolKey]; return `${c} ${f(m?.untuned.freeCm, 2)} [${f(m?.freeCm, 2)}]`; }).join('  '));
    }
  }
  const targets = checkTargets(r);
  if (targets.some((t) => t.met !== null)) {
    L.push('\ntargets (untuned side):');
    for (const t of targets) if (t.met !== null) L.push(`  ${t.met ? '  ok' : 'MISS'}  ${t.name}: ${t.value} (goal ${t.goal})`);
  }
  return L.join('\n');
}
