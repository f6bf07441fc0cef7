// The evaluation's outputs: the JSON of every number, a markdown summary and the Figure-4-style charts.
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { barChartSvg, CONDITION_COLOURS, CONDITION_LABELS } from './charts.ts';
import { roundMetrics, type Metrics } from './metrics.ts';
import { CONDITIONS, type Condition, type EvalDatabase, type EvalResult, type ProtocolKey } from './runner.ts';

export const SCHEMA = 'coolmoves-eval/1';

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

type Row = Metrics & { folds: number; sdFoldFullCm: number };
const get = (r: EvalResult, c: Condition, p: ProtocolKey): Row | undefined => r.conditions[c]?.[p];
const f = (x: number | undefined, d = 1) => (x !== undefined && Number.isFinite(x) ? x.toFixed(d) : '—');

/** The issue's targets, checked against a result (null: not measurable in this run). */
export function checkTargets(r: EvalResult): Target[] {
  const out: Target[] = [];
  const cm = (p: ProtocolKey) => get(r, 'coolmoves', p);
  for (const [p, goal] of [['crossTrial', 8], ['crossSubject', 10]] as const) {
    const v = cm(p)?.fullCm;
    out.push({ name: `${p} full-body error`, goal: `≤ ${goal} cm`, value: `${f(v, 2)} cm`, met: v === undefined ? null : v <= goal });
  }
  for (const p of ['crossTrial', 'crossSubject'] as const) {
    const m = cm(p);
    const worst = m ? Math.max(m.leftHandCm, m.rightHandCm) : undefined;
    out.push({ name: `${p} hand error (worse hand)`, goal: '≤ 1.5 cm', value: m ? `L ${f(m.leftHandCm, 2)} / R ${f(m.rightHandCm, 2)} cm` : '—', met: worst === undefined ? null : worst <= 1.5 });
    const lo = m ? Math.min(m.corrLeft, m.corrRight) : undefined;
    out.push({ name: `${p} hand correlation (worse hand)`, goal: '≥ 0.95', value: m ? `L ${f(m.corrLeft, 3)} / R ${f(m.corrRight, 3)}` : '—', met: lo === undefined ? null : lo >= 0.95 });
    const ik = get(r, 'ik', p);
    const gain = m && ik ? ik.lowerCm - m.lowerCm : undefined;
    out.push({ name: `${p} lower body better than IK by`, goal: '≥ 3.5 cm', value: gain === undefined ? '—' : `${f(gain, 2)} cm (IK ${f(ik!.lowerCm, 2)}, CoolMoves ${f(m!.lowerCm, 2)})`, met: gain === undefined ? null : gain >= 3.5 });
    const ratio = m ? m.jitter / m.gtJitter : undefined;
    out.push({ name: `${p} jitter / ground truth's`, goal: '≤ 3 ×', value: ratio === undefined ? '—' : `${f(ratio, 2)} × (${f(m!.jitter, 0)} vs ${f(m!.gtJitter, 0)} m/s³)`, met: ratio === undefined ? null : ratio <= 3 });
    const a = get(r, 'noAlignNoSmooth', p)?.fullCm, b = get(r, 'alignOnly', p)?.fullCm, c = m?.fullCm;
    const have = a !== undefined && b !== undefined && c !== undefined;
    out.push({ name: `${p} ablation ordering`, goal: 'none > align only > full', value: have ? `${f(a, 2)} → ${f(b, 2)} → ${f(c, 2)} cm` : '—', met: have ? a! > b! && b! > c! : null });
  }
  return out;
}

function roundTable(t: EvalResult['conditions']): Record<string, Record<string, unknown>> {
  const out: Record<string, Record<string, unknown>> = {};
  for (const [c, byP] of Object.entries(t)) {
    out[c] = {};
    for (const [p, m] of Object.entries(byP ?? {})) out[c][p] = roundMetrics(m as Metrics);
  }
  return out;
}

export function resultJson(r: EvalResult, dbs: readonly EvalDatabase[], command: string): Record<string, unknown> {
  const activities: Record<string, unknown> = {};
  for (const [name, a] of Object.entries(r.activities)) activities[name] = { databases: a.databases, protocols: a.protocols, conditions: roundTable(a.conditions) };
  return {
    schema: SCHEMA,
    generated: new Date().toISOString(),
    command,
    units: {
      fullCm: 'cm, mean over held-out frames of the mean over the 21 joints of the world-space Euclidean error',
      upperCm: 'cm, UPPER_BODY joints (spine, chest, neck, head, both arms)',
      lowerCm: 'cm, LOWER_BODY joints (hips, legs, feet, toes)',
      leftHandCm: 'cm, the left wrist joint', rightHandCm: 'cm, the right wrist joint',
      corrLeft: "Pearson r of input vs output wrist, head-relative, per axis, mean of x/y/z, then frame-weighted over clips",
      corrLeftWorld: 'the same on world positions',
      mpjveCmS: 'cm/s, mean over joints and frames of |v_pred − v_gt|, v by first differences × 90',
      jitter: 'm/s³, mean over joints and frames of |third difference × 90³| (AGRoL pred_jitter before its /100)',
      gtJitter: 'm/s³, the same on the ground truth',
      footSkateCmS: 'cm/s, mean horizontal speed of the output ankles in frames where the truth ankle is planted (< 15 cm/s, < 15 cm high)',
      gtFootSkateCmS: 'cm/s, the truth ankle speed in those frames', msPerFrame: 'ms of solve() per frame (wall clock, this machine)',
      sdFoldFullCm: 'cm, standard deviation of the per-fold full-body means',
    },
    averaging: 'conditions.* are means over all held-out frames of all activities; activities.<name>.conditions.* over that activity\'s held-out frames; meanOfActivities.* the unweighted mean of the activity means. crossSubject covers only activities with two or more subjects.',
    params: r.params,
    quick: r.quick,
    seconds: Math.round(r.seconds * 10) / 10,
    databases: dbs.map((d) => ({
      name: d.name, activity: d.activity, kind: d.db.meta.kind, clips: d.db.meta.clips.length,
      trials: new Set(d.db.meta.clips.map((c) => c.trial)).size, subjects: d.db.meta.subjects.map((s) => ({ id: s.id, height: s.height })),
      frames: d.db.frames, windows: d.db.windows, strideFrames: d.db.meta.strideFrames, featureFrame: d.db.meta.featureFrame,
      augmentation: d.db.meta.augmentation, groupWeights: d.db.meta.groupWeights,
    })),
    conditions: roundTable(r.conditions),
    meanOfActivities: r.meanOfActivities,
    activities,
    targets: checkTargets(r),
    folds: r.folds.map((x) => ({ ...x, conditions: Object.fromEntries(Object.entries(x.conditions).map(([c, m]) => [c, roundMetrics(m as Metrics)])) })),
  };
}

export function markdown(r: EvalResult, dbs: readonly EvalDatabase[], command: string): string {
  const L: string[] = [];
  const conds = CONDITIONS.filter((c) => r.conditions[c]);
  const protocols = (['crossTrial', 'crossSubject', 'external'] as const).filter((p) => conds.some((c) => get(r, c, p)));
  L.push('# CoolMoves XR — evaluation results', '');
  L.push(`Generated by \`${command}\` in ${r.seconds.toFixed(0)} s${r.quick ? ' (**--quick subset**: not the reported numbers)' : ''}. Protocol: [docs/evaluation.md](../evaluation.md). Full numbers: [results.json](results.json).`, '');
  L.push('Errors are world-space Euclidean joint errors against the ground truth on all 21 joints, in cm; means over **all held-out frames** (per-activity means and their unweighted mean are below). Hands = the wrist joints. Correlation: Pearson r of input and output wrists, head-relative, per axis, averaged over x/y/z. MPJVE in cm/s; jitter = mean jerk magnitude in **m/s³** (AGRoL/AvatarPoser definition; they print it divided by 100); skate = foot sliding, the mean horizontal speed (cm/s) of the output\'s ankles while the truth\'s are planted (slower than 15 cm/s, lower than 15 cm).', '');
  for (const p of protocols) {
    L.push(`## ${PROTOCOL_LABELS[p]}`, '');
    L.push('| condition | full | upper | lower | L hand | R hand | corr L | corr R | MPJVE | jitter | GT jitter | skate | ms/frame | folds | frames |');
    L.push('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|');
    for (const c of conds) {
      const m = get(r, c, p);
      if (!m) continue;
      L.push(`| ${CONDITION_LABELS[c]} | **${f(m.fullCm, 2)}** | ${f(m.upperCm, 2)} | ${f(m.lowerCm, 2)} | ${f(m.leftHandCm, 2)} | ${f(m.rightHandCm, 2)} | ${f(m.corrLeft, 3)} | ${f(m.corrRight, 3)} | ${f(m.mpjveCmS, 1)} | ${f(m.jitter, 0)} | ${f(m.gtJitter, 0)} | ${f(m.footSkateCmS, 1)} (GT ${f(m.gtFootSkateCmS, 1)}) | ${f(m.msPerFrame, 3)} | ${m.folds} | ${m.frames} |`);
    }
    L.push('');
  }
  L.push('## Full-body error by activity (cm)', '');
  L.push(`| activity | protocol | split | folds | frames | ${conds.map((c) => CONDITION_LABELS[c]).join(' | ')} |`);
  L.push(`|---|---|---|---|---|${conds.map(() => '---').join('|')}|`);
  for (const [name, a] of Object.entries(r.activities)) {
    for (const p of protocols) {
      const info = a.protocols[p];
      if (!info) continue;
      const cells = conds.map((c) => { const m = a.conditions[c]?.[p]; return m ? `${f(m.fullCm, 2)} (lower ${f(m.lowerCm, 1)}, SD ${f(m.sdFoldFullCm, 1)})` : '—'; });
      L.push(`| ${name} | ${p} | ${info.split}${info.split === 'halves' ? ' (single trial: two time halves, 9-frame guard)' : ''} | ${info.folds} | ${info.frames} | ${cells.join(' | ')} |`);
    }
  }
  L.push('');
  const moa = r.meanOfActivities;
  L.push('Unweighted mean of the activity means (full-body cm): ' + protocols.map((p) => `${p}: ` + conds.map((c) => `${c} ${f(moa[c]?.[p]?.fullCm, 2)}`).join(', ')).join('; ') + '.', '');
  const targets = checkTargets(r);
  if (targets.some((t) => t.met !== null)) {
    L.push('## Targets', '');
    L.push('| target | goal | measured | met |', '|---|---|---|---|');
    for (const t of targets) L.push(`| ${t.name} | ${t.goal} | ${t.value} | ${t.met === null ? 'n/a' : t.met ? 'yes' : '**no**'} |`);
    L.push('');
  }
  L.push('## Databases', '');
  L.push('| database | activity | trials | subjects (height m) | clips | frames | windows searched (stored) | speeds | stride | feature frame |', '|---|---|---|---|---|---|---|---|---|---|');
  for (const d of dbs) {
    const m = d.db.meta;
    L.push(`| ${d.name} | ${d.activity} | ${new Set(m.clips.map((c) => c.trial)).size} | ${m.subjects.map((s) => `${s.id} (${s.height})`).join(', ')} | ${m.clips.length} | ${d.db.frames} | ${d.db.windows} (${m.windows}${m.mirrorWindows ? ', mirrored at load' : ''}) | ${m.augmentation.join(', ')} | ${m.strideFrames} | ${m.featureFrame} |`);
  }
  L.push('');
  L.push('## Parameters', '', '```json', JSON.stringify(r.params, (_k, v) => (v === Infinity ? 'Infinity' : v)), '```', '');
  L.push('## Charts', '');
  for (const p of protocols) L.push(`![Figure 4A, ${p}](fig4a-body-parts-${p}.svg)`, '');
  for (const p of protocols) L.push(`![Figure 4B, ${p}](fig4b-activities-${p}.svg)`, '');
  return L.join('\n');
}

export function charts(r: EvalResult): Record<string, string> {
  const conds = CONDITIONS.filter((c) => r.conditions[c]);
  const out: Record<string, string> = {};
  for (const p of ['crossTrial', 'crossSubject', 'external'] as const) {
    if (!conds.some((c) => get(r, c, p))) continue;
    const parts = [['full body', 'fullCm'], ['upper body', 'upperCm'], ['lower body', 'lowerCm'], ['left hand', 'leftHandCm'], ['right hand', 'rightHandCm']] as const;
    out[`fig4a-body-parts-${p}.svg`] = barChartSvg({
      title: `A) Joint error by body part — ${p}`,
      subtitle: 'mean over all held-out frames; world coordinates, 21 joints',
      yLabel: 'mean joint error (cm)',
      groups: parts.map(([g]) => g),
      series: conds.map((c) => ({ name: CONDITION_LABELS[c], colour: CONDITION_COLOURS[c], values: parts.map(([, k]) => get(r, c, p)?.[k] ?? null) })),
    });
    const acts = Object.keys(r.activities).filter((a) => r.activities[a].protocols[p]);
    out[`fig4b-activities-${p}.svg`] = barChartSvg({
      title: `B) Full-body error by activity — ${p}`,
      subtitle: acts.map((a) => `${a}: ${r.activities[a].protocols[p]!.split}`).join(' · '),
      yLabel: 'mean full-body joint error (cm)',
      groups: acts,
      series: conds.map((c) => ({ name: CONDITION_LABELS[c], colour: CONDITION_COLOURS[c], values: acts.map((a) => r.activities[a].conditions[c]?.[p]?.fullCm ?? null) })),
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
  const json = resultJsonText(r, dbs, command);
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
  for (const p of ['crossTrial', 'crossSubject', 'external'] as const) {
    if (!conds.some((c) => get(r, c, p))) continue;
    L.push(`\n${PROTOCOL_LABELS[p]} — cm (means over all held-out frames)`);
    L.push(`${'condition'.padEnd(17)} ${['full', 'upper', 'lower', 'Lhand', 'Rhand', 'corrL', 'corrR', 'MPJVE', 'jitter', 'GTjit', 'skate', 'ms/fr'].map((h) => h.padStart(7)).join(' ')}  frames`);
    for (const c of conds) {
      const m = get(r, c, p);
      if (!m) continue;
      const v = [f(m.fullCm, 2), f(m.upperCm, 2), f(m.lowerCm, 2), f(m.leftHandCm, 2), f(m.rightHandCm, 2), f(m.corrLeft, 3), f(m.corrRight, 3), f(m.mpjveCmS, 1), f(m.jitter, 0), f(m.gtJitter, 0), f(m.footSkateCmS, 1), f(m.msPerFrame, 3)];
      L.push(`${c.padEnd(17)} ${v.map((x) => x.padStart(7)).join(' ')}  ${m.frames}`);
    }
  }
  L.push('\nper activity, full-body cm:');
  for (const [name, a] of Object.entries(r.activities)) {
    for (const [p, info] of Object.entries(a.protocols)) {
      L.push(`  ${name.padEnd(12)} ${p.padEnd(12)} ${info!.split.padEnd(8)} ` + conds.map((c) => `${c} ${f(a.conditions[c]?.[p as ProtocolKey]?.fullCm, 2)}`).join('  '));
    }
  }
  const targets = checkTargets(r);
  if (targets.some((t) => t.met !== null)) {
    L.push('\ntargets:');
    for (const t of targets) L.push(`  ${t.met === null ? ' n/a' : t.met ? '  ok' : 'MISS'}  ${t.name}: ${t.value} (goal ${t.goal})`);
  }
  return L.join('\n');
}
