// `npm run eval` — the paper's 4.1 evaluation over the shipped databases (docs/evaluation.md).
//
//   node .build/eval/cli.js [--db NAME|FILE.cmdb]… [--activity NAME] [--quick] [--conditions a,b]
//                           [--protocols crossTrial,crossSubject] [--json FILE] [--out DIR] [--no-write]
//                           [--trials DIR] [--params JSON] [--backend NAME] [--motiondb DIR]
//   node .build/eval/cli.js --recording FILE.cmrec [--db …] [--params …]   (eval/recording.ts)
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { basename, dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import type { SessionParams } from '../src/engine/session.ts';
import { CONDITIONS, INPUT_MODELS, PROTOCOLS, runEvaluation, type InputModel, type Condition, type EvalDatabase, type ExternalTrials, type ProtocolKey } from './runner.ts';
import { consoleTable, resultJsonText, writeOutputs } from './report.ts';
import type { SplitName } from './split.ts';
import { detectMain } from './detect-mode.ts';
import { DEFAULT_DEVICE, DEVICE_RATES, loadDeviceExtras, type DeviceExtras } from './device.ts';
import { DEFAULT_INPUT_FILTER, type InputFilterParams } from '../src/engine/input-filter.ts';
import { recordingMain } from './recording.ts';

/** The repository root: the nearest folder above this file with a package.json (works from eval/ and .build/eval/). */
function findRoot(): string {
  let d = dirname(fileURLToPath(import.meta.url));
  while (!existsSync(join(d, 'package.json')) && dirname(d) !== d) d = dirname(d);
  return d;
}
export const ROOT = findRoot();

export interface CliOptions {
  dbs: string[];
  activity?: string;
  quick: boolean;
  conditions: Condition[];
  protocols?: ProtocolKey[];
  json?: string;
  out?: string;
  write: boolean;
  trials?: string;
  params: SessionParams;
  motiondb: string;
  split: SplitName;
  /** Run the activity-detection and fallback evaluation (eval/detect-mode.ts) instead of the 4.1 protocol. */
  detect: boolean;
  /** --detect: detector parameter overrides (src/engine/detect.ts DetectorParams). */
  detector?: Record<string, number>;
  /** --detect: append the run's summary to docs/results/tuning.jsonl under this label. */
  tuneLabel?: string;
  inputModel: InputModel;
  rate: number;
  seed: number;
  /** σ of the device's position noise (m): head, controllers. */
  noise: [number, number];
  /** The app's input filter (One Euro fcMin Hz, beta) or null for none. */
  filter: InputFilterParams | null;
  /** 'truth': give the solvers the subject's own body instead of the app's calibration (a diagnostic). */
  calibration: 'app' | 'truth';
  /** With device input, also run CoolMoves on the ideal input (the device model's cost). */
  compare: boolean;
  help: boolean;
}

export const USAGE = `npm run eval -- [options]
  --db NAME|FILE.cmdb   a database from public/motiondb/index.json by name, or a .cmdb file (repeatable or
                        comma-separated; default: every activity database in the index)
  --activity NAME       only this activity's databases; with --trials, the activity of every trial
  --quick               a fast subset (2 folds per database and protocol, 600 frames per clip); writes to
                        a temp dir unless --out is given
  --conditions LIST     of ${CONDITIONS.join(', ')} (default: all)
  --protocols LIST      of crossTrial, crossSubject (default: both; --trials runs "external")
  --json FILE           also write the full numbers to FILE
  --out DIR             where README.md, results.json and the SVGs go (default docs/results)
  --no-write            print only
  --trials DIR          BVH trials converted on the fly (python -m ingest.trials) and replayed as held-out
                        users against the shipped database of their activity (ingest/activities.json)
  --params JSON         engine parameter overrides, e.g. '{"kLeft":12,"smoothScale":3}'
  --backend NAME        search backend (default: the engine's)
  --motiondb DIR        where the databases are (default public/motiondb)
  --split tune|holdout  replay only one side of the tuning split (eval/split.json; default all); tune also
                        searches no window that touches an untuned frame
  --input device|truth  device (default): the headset model of eval/device.ts (app conversion, noise, rate,
                        one-frame Worker delay + arm re-solve, the app's calibration); truth: the ideal input
  --rate 72|90|120      the device's display rate (default 90)
  --seed N              the device noise's seed (default 1)
  --noise H,C           the device noise's σ in mm, head and controllers (default 1,2)
  --filter F,B|off      the app's input filter, One Euro cut-off at rest F Hz and speed coefficient B
                        (src/engine/input-filter.ts; default ${DEFAULT_INPUT_FILTER.fcMin},${DEFAULT_INPUT_FILTER.beta}), or off
  --calibration app|truth  app (default): the app's calibration; truth: the subject's own height and arm
                        chain with the device input (a diagnostic of where the device model's cost is)
  --no-compare          with device input, skip the second CoolMoves run on the ideal input
  --detect              Auto's activity detection (confusion, accuracy, switch time) and the fallback's
                        cross-activity replay over every activity database, held-out trials (and any
                        --trials); merged into results.json as "detection" and "fallback"
  --detector JSON       with --detect: detector parameters, e.g. '{"switchCost":0.15,"missing":15}'
  --tune-log LABEL      with --detect: append the summary to docs/results/tuning.jsonl`;

export function parseArgs(argv: readonly string[]): CliOptions {
  const o: CliOptions = { dbs: [], quick: false, conditions: [...CONDITIONS], write: true, params: {}, motiondb: join(ROOT, 'public', 'motiondb'), split: 'all', inputModel: 'device', rate: DEFAULT_DEVICE.rate, seed: DEFAULT_DEVICE.seed, noise: [DEFAULT_DEVICE.headNoise, DEFAULT_DEVICE.handNoise], filter: DEFAULT_DEVICE.filter, calibration: 'app', compare: true, detect: false, help: false };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const [flag, inline] = a.startsWith('--') && a.includes('=') ? [a.slice(0, a.indexOf('=')), a.slice(a.indexOf('=') + 1)] : [a, undefined];
    const value = () => {
      const v = inline ?? argv[++i];
      if (v === undefined) throw new Error(`${flag} needs a value`);
      return v;
    };
    switch (flag) {
      case '--db': o.dbs.push(...value().split(',').filter(Boolean)); break;
      case '--activity': o.activity = value(); break;
      case '--quick': o.quick = true; break;
      case '--conditions': {
        const list = value().split(',').filter(Boolean);
        for (const c of list) if (!(CONDITIONS as readonly string[]).includes(c)) throw new Error(`unknown condition ${c}; known: ${CONDITIONS.join(', ')}`);
        o.conditions = list as Condition[];
        break;
      }
      case '--protocols': {
        const list = value().split(',').filter(Boolean);
        for (const p of list) if (!(PROTOCOLS as readonly string[]).includes(p)) throw new Error(`unknown protocol ${p}; known: ${PROTOCOLS.join(', ')}`);
        o.protocols = list as ProtocolKey[];
        break;
      }
      case '--json': o.json = value(); break;
      case '--out': o.out = value(); break;
      case '--no-write': o.write = false; break;
      case '--trials': o.trials = value(); break;
      case '--params': o.params = { ...o.params, ...parseParams(value()) }; break;
      case '--backend': o.params = { ...o.params, backend: value() }; break;
      case '--motiondb': o.motiondb = value(); break;
      case '--split': {
        const v = value();
        if (v !== 'tune' && v !== 'holdout' && v !== 'all') throw new Error(`--split is tune, holdout or all, not ${v}`);
        o.split = v;
        break;
      }
      case '--detect': o.detect = true; break;
      case '--detector': {
        const v = JSON.parse(value()) as Record<string, number>;
        if (typeof v !== 'object' || v === null || Array.isArray(v) || !Object.values(v).every((x) => typeof x === 'number')) throw new Error('--detector is a JSON object of numbers, e.g. \'{"switchCost":0.15}\'');
        o.detector = v;
        break;
      }
      case '--tune-log': o.tuneLabel = value(); break;
      case '--input': {
        const v = value();
        if (!(INPUT_MODELS as readonly string[]).includes(v)) throw new Error(`--input is ${INPUT_MODELS.join(' or ')}, not ${v}`);
        o.inputModel = v as InputModel;
        break;
      }
      case '--rate': {
        const v = Number(value());
        if (!(DEVICE_RATES as readonly number[]).includes(v)) throw new Error(`--rate is one of ${DEVICE_RATES.join(', ')}`);
        o.rate = v;
        break;
      }
      case '--seed': {
        const v = Number(value());
        if (!Number.isInteger(v)) throw new Error('--seed needs an integer');
        o.seed = v;
        break;
      }
      case '--noise': {
        const v = value().split(',').map(Number);
        if (v.length !== 2 || !v.every((x) => x >= 0)) throw new Error('--noise is HEAD,HANDS in mm, e.g. 1,2');
        o.noise = [v[0] / 1000, v[1] / 1000];
        break;
      }
      case '--filter': {
        const v = value();
        if (v === 'off') { o.filter = null; break; }
        const [fcMin, beta] = v.split(',').map(Number);
        if (!(fcMin > 0 && beta >= 0)) throw new Error('--filter is FCMIN,BETA (Hz, Hz·s/m) or off');
        o.filter = { ...DEFAULT_INPUT_FILTER, fcMin, beta };
        break;
      }
      case '--calibration': {
        const v = value();
        if (v !== 'app' && v !== 'truth') throw new Error('--calibration is app or truth');
        o.calibration = v;
        break;
      }
      case '--no-compare': o.compare = false; break;
      case '--help': case '-h': o.help = true; break;
      default: throw new Error(`unknown argument ${a}\n${USAGE}`);
    }
  }
  return o;
}

function parseParams(text: string): SessionParams {
  const p = JSON.parse(text, (_k, v) => (v === 'Infinity' ? Infinity : v)) as SessionParams;
  if (typeof p !== 'object' || p === null || Array.isArray(p)) throw new Error('--params must be a JSON object');
  return p;
}

interface IndexEntry { name: string; file: string; kind: string; activity: string }

export function loadDatabase(file: string, name = basename(file).replace(/\.cmdb$/, '')): EvalDatabase {
  const db: MotionDatabase = readMotionDatabase(new Uint8Array(readFileSync(file)));
  return { name, activity: db.meta.kind === 'activity' ? db.meta.activity : db.meta.name, db, file };
}

export function loadDatabases(o: Pick<CliOptions, 'dbs' | 'activity' | 'motiondb'>): EvalDatabase[] {
  const indexPath = join(o.motiondb, 'index.json');
  const index: IndexEntry[] = existsSync(indexPath) ? (JSON.parse(readFileSync(indexPath, 'utf8')).databases ?? []) : [];
  let picks: { name: string; file: string }[];
  if (o.dbs.length > 0) {
    picks = o.dbs.map((d) => {
      if (d.endsWith('.cmdb')) return { name: basename(d).replace(/\.cmdb$/, ''), file: resolve(d) };
      const e = index.find((x) => x.name === d);
      if (!e) throw new Error(`no database "${d}" in ${indexPath}; known: ${index.map((x) => x.name).join(', ') || 'none'}`);
      return { name: e.name, file: join(o.motiondb, e.file) };
    });
  } else if (index.length > 0) {
    picks = index.filter((e) => e.kind === 'activity' && (!o.activity || e.activity === o.activity)).map((e) => ({ name: e.name, file: join(o.motiondb, e.file) }));
  } else {
    // A folder without an index (an `ingest --only` build into a temp dir): every activity database in it.
    const files = existsSync(o.motiondb) ? readdirSync(o.motiondb).filter((f) => f.endsWith('.cmdb')).sort() : [];
    if (files.length === 0) throw new Error(`no databases: ${indexPath} is missing and ${o.motiondb} holds no .cmdb (npm run ingest)`);
    const all = files.map((f) => loadDatabase(join(o.motiondb, f)));
    return all.filter((d) => d.db.meta.kind === 'activity' && (!o.activity || d.activity === o.activity));
  }
  const dbs = picks.map((p) => loadDatabase(p.file, p.name));
  return o.activity && o.dbs.length > 0 ? dbs.filter((d) => d.activity === o.activity) : dbs;
}

/** The activity of a trial from ingest/activities.json, or undefined. */
export function activityOfTrial(trial: string, catalogue = JSON.parse(readFileSync(join(ROOT, 'ingest', 'activities.json'), 'utf8'))): string | undefined {
  for (const [name, a] of Object.entries(catalogue.activities as Record<string, { trials: string[] }>)) if (a.trials.includes(trial)) return name;
  return undefined;
}

/** Converts a folder of BVH trials with the ingest (python -m ingest.trials) into one database. */
export function convertTrials(dir: string): { db: EvalDatabase; cleanup: () => void } {
  const tmp = mkdtempSync(join(tmpdir(), 'cmdb-trials-'));
  const out = join(tmp, 'trials.cmdb');
  const r = spawnSync(process.execPath, [join(ROOT, 'scripts', 'python.mjs'), '-m', 'ingest.trials', resolve(dir), '--out', out], { cwd: ROOT, stdio: ['ignore', 'inherit', 'inherit'] });
  if (r.status !== 0 || !existsSync(out)) throw new Error(`python -m ingest.trials ${dir} failed (exit ${r.status})`);
  return { db: { ...loadDatabase(out, 'trials'), sourceDir: resolve(dir) }, cleanup: () => rmSync(tmp, { recursive: true, force: true }) };
}

/** Groups converted trials by activity and pairs each group with the shipped database of that activity. */
export function externalGroups(source: EvalDatabase, shipped: readonly EvalDatabase[], activity?: string): ExternalTrials[] {
  const groups = new Map<string, string[]>();
  for (const trial of new Set(source.db.meta.clips.map((c) => c.trial))) {
    const a = activity ?? activityOfTrial(trial);
    if (!a) throw new Error(`trial ${trial}: no activity in ingest/activities.json; pass --activity`);
    groups.set(a, [...(groups.get(a) ?? []), trial]);
  }
  return [...groups].map(([a, trials]) => {
    const against = shipped.find((d) => d.activity === a);
    if (!against) throw new Error(`no shipped database for activity ${a} (trials ${trials.join(', ')})`);
    return { source, against, trials };
  });
}

/** The device extras of each database, computed once per database content (eval/device.ts). */
export function extrasLoader(): (d: EvalDatabase) => DeviceExtras {
  const got = new Map<EvalDatabase, DeviceExtras>();
  return (d) => {
    let x = got.get(d);
    if (!x) {
      if (!d.file) throw new Error(`database ${d.name}: no file to compute the device extras from`);
      x = loadDeviceExtras(ROOT, d.file, d.sourceDir);
      got.set(d, x);
    }
    return x;
  };
}

export function main(argv: readonly string[]): number {
  // An offline re-run of a recording has its own options (eval/recording.ts).
  if (argv.includes('--recording')) return recordingMain(argv, join(ROOT, 'public', 'motiondb'));
  const o = parseArgs(argv);
  if (o.help) { console.log(USAGE); return 0; }
  const command = ['npm run eval', ...(argv.length ? ['--', ...argv] : [])].join(' ');
  const t0 = performance.now();
  let cleanup = () => {};
  if (o.detect) return detectMain(o, command);
  try {
    let databases: EvalDatabase[];
    let external: ExternalTrials[] = [];
    let protocols = o.protocols;
    if (o.trials) {
      const shipped = loadDatabases({ dbs: o.dbs, motiondb: o.motiondb });
      const conv = convertTrials(o.trials);
      cleanup = conv.cleanup;
      external = externalGroups(conv.db, shipped, o.activity);
      databases = [];
      protocols ??= ['external'];
    } else {
      databases = loadDatabases(o);
    }
    const searched = [...new Set([...databases, ...external.map((x) => x.against)])];
    console.log(`eval: ${searched.map((d) => `${d.name} (${d.db.meta.clips.length} clips, ${d.db.windows} windows)`).join(', ')}; conditions ${o.conditions.join(', ')}${o.quick ? '; --quick' : ''}`);
    const result = runEvaluation({
      databases, external, conditions: o.conditions, protocols, params: o.params, quick: o.quick, split: o.split,
      inputModel: o.inputModel, device: { rate: o.rate, seed: o.seed, headNoise: o.noise[0], handNoise: o.noise[1], filter: o.filter }, calibration: o.calibration, extras: extrasLoader(), log: (l) => console.log(l),
    });
    if (o.inputModel === 'device' && o.compare && o.conditions.includes('coolmoves')) {
      console.log('eval: CoolMoves again on the ideal input (--input truth), for the device model\'s cost');
      result.truthInput = runEvaluation({ databases, external, conditions: ['coolmoves'], protocols, params: o.params, quick: o.quick, split: o.split, inputModel: 'truth' }).conditions;
    }
    console.log(consoleTable(result));
    if (o.write) {
      const out = o.out ?? (o.quick || o.trials || o.split !== 'all' ? mkdtempSync(join(tmpdir(), 'coolmoves-eval-')) : join(ROOT, 'docs', 'results'));
      const files = writeOutputs(result, searched, out, command, o.json);
      console.log(`\nwrote ${files.join(', ')}`);
    } else if (o.json) {
      writeFileSync(o.json, resultJsonText(result, searched, command));
      console.log(`\nwrote ${o.json}`);
    }
    console.log(`eval: ${((performance.now() - t0) / 1000).toFixed(1)} s`);
    return 0;
  } finally {
    cleanup();
  }
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  try {
    process.exitCode = main(process.argv.slice(2));
  } catch (e) {
    console.error(`eval: ${(e as Error).message}`);
    process.exitCode = 2;
  }
}
