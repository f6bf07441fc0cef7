// Parameter sweeps for docs/evaluation.md: a grid of engine parameters, each point evaluated on one side of
// the tuning split (eval/split.ts), one line per point, every point appended to a JSON-lines log.
//
//   node .build/eval/tune.js --grid '{"k":[4,8,16],"smoothScale":[1,2,4]}' [--base JSON] [--split tune|holdout|all]
//        [--db NAME|FILE]… [--motiondb DIR] [--conditions coolmoves,…] [--protocols …] [--label TEXT] [--log FILE]
//
// Grid keys are AccentParams names, plus "k" for kLeft = kRight.
import { appendFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { resolve } from 'node:path';
import type { SessionParams } from '../src/engine/session.ts';
import { extrasLoader, loadDatabases, parseArgs, ROOT } from './cli.ts';
import { runEvaluation, type Condition, type EvalResult, type ProtocolKey } from './runner.ts';
import type { SplitName } from './split.ts';
import { DEFAULT_INPUT_FILTER } from '../src/engine/input-filter.ts';

type Grid = Record<string, unknown[]>;

export function expandGrid(grid: Grid): Record<string, unknown>[] {
  let points: Record<string, unknown>[] = [{}];
  for (const [k, values] of Object.entries(grid)) points = points.flatMap((p) => values.map((v) => ({ ...p, [k]: v })));
  return points;
}

export function toParams(point: Record<string, unknown>): SessionParams {
  const { k, ...rest } = point;
  return (k !== undefined ? { ...rest, kLeft: k, kRight: k } : rest) as SessionParams;
}

const f = (x: number | undefined, d = 2) => (x !== undefined && Number.isFinite(x) ? x.toFixed(d) : '—');

export function summary(r: EvalResult, cond: Condition = 'coolmoves'): Record<string, number | undefined> {
  const out: Record<string, number | undefined> = {};
  for (const p of ['crossTrial', 'crossSubject'] as ProtocolKey[]) {
    const m = r.conditions[cond]?.[p];
    if (!m) continue;
    out[`${p}.free`] = m.freeCm; out[`${p}.full`] = m.fullCm; out[`${p}.upper`] = m.upperCm; out[`${p}.lower`] = m.lowerCm;
    out[`${p}.hand`] = Math.max(m.leftHandCm, m.rightHandCm); out[`${p}.corr`] = Math.min(m.corrLeft, m.corrRight);
    out[`${p}.jitterRatio`] = m.jitter / m.gtJitter;
    out[`${p}.skate`] = m.footSkateCmS; out[`${p}.gtSkate`] = m.gtFootSkateCmS; out[`${p}.pop`] = m.footPopCm;
    out[`${p}.mean`] = r.meanOfActivities[cond]?.[p]?.freeCm;
    for (const [a, act] of Object.entries(r.activities)) out[`${p}.${a}`] = act.conditions[cond]?.[p]?.freeCm;
  }
  return out;
}

function main(argv: string[]): void {
  let grid: Grid = {}, base: SessionParams = {}, split: SplitName = 'tune', label = '', log = resolve(ROOT, 'docs', 'results', 'tuning.jsonl');
  const rest: string[] = [];
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--grid') grid = JSON.parse(argv[++i]);
    else if (a === '--base') base = JSON.parse(argv[++i], (_k, v) => (v === 'Infinity' ? Infinity : v));
    else if (a === '--split') split = argv[++i] as SplitName;
    else if (a === '--label') label = argv[++i];
    else if (a === '--log') log = argv[++i];
    else rest.push(a);
  }
  const o = parseArgs(rest);
  const dbs = loadDatabases(o);
  const conditions = rest.includes('--conditions') ? o.conditions : (['coolmoves'] as Condition[]);
  const builds = dbs.map((d) => `${d.name}: stride ${d.db.meta.strideFrames}, ${d.db.meta.featureFrame}, weights ${d.db.meta.groupWeights.join('/')}`);
  console.log(`tune: split ${split}; ${builds.join('; ')}`);
  for (const point of expandGrid(grid)) {
    // Keys "filter.fcMin" / "filter.beta" set the app's input filter; the rest are engine parameters.
    const filterKeys = Object.entries(point).filter(([k]) => k.startsWith('filter.'));
    const engineKeys = Object.fromEntries(Object.entries(point).filter(([k]) => !k.startsWith('filter.')));
    const filter = filterKeys.length ? { ...(o.filter ?? DEFAULT_INPUT_FILTER), ...Object.fromEntries(filterKeys.map(([k, v]) => [k.slice(7), v])) } : o.filter;
    const params = { ...base, ...toParams(engineKeys) };
    const r = runEvaluation({ databases: dbs, conditions, protocols: o.protocols ?? ['crossTrial', 'crossSubject'], params, split, inputModel: o.inputModel, device: { rate: o.rate, seed: o.seed, headNoise: o.noise[0], handNoise: o.noise[1], filter }, calibration: o.calibration, extras: extrasLoader() });
    const s = summary(r);
    const acts = Object.keys(r.activities);
    console.log(`${JSON.stringify(point).padEnd(48)} | CT free ${f(s['crossTrial.free'])} lower ${f(s['crossTrial.lower'])} mean ${f(s['crossTrial.mean'])} [${acts.map((a) => `${a} ${f(s[`crossTrial.${a}`])}`).join(', ')}] jit× ${f(s['crossTrial.jitterRatio'])} skate ${f(s['crossTrial.skate'], 1)} pop ${f(s['crossTrial.pop'])} | CS free ${f(s['crossSubject.free'])} lower ${f(s['crossSubject.lower'])} [${acts.map((a) => `${a} ${f(s[`crossSubject.${a}`])}`).join(', ')}] jit× ${f(s['crossSubject.jitterRatio'])} skate ${f(s['crossSubject.skate'], 1)} pop ${f(s['crossSubject.pop'])} | ${r.seconds.toFixed(0)} s`);
    if (conditions.length > 1) {
      for (const c of conditions.slice(1)) {
        const t = summary(r, c);
        console.log(`    ${c.padEnd(16)} CT free ${f(t['crossTrial.free'])} | CS free ${f(t['crossSubject.free'])}`);
      }
    }
    appendFileSync(log, JSON.stringify({ label, split, builds, point, params: r.params, summary: s }, (_k, v) => (v === Infinity ? 'Infinity' : v)) + '\n');
  }
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main(process.argv.slice(2));
