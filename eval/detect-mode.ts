// `npm run eval -- --detect`: the activity detection (eval/detect.ts) and the fallback's cross-activity
// replay (eval/fallback.ts) over every activity database, written next to the 4.1 results: the sections
// "detection" and "fallback" of results.json (merged into an existing one), and detection.md.
import { appendFileSync, existsSync, mkdtempSync, readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { ROOT, convertTrials, externalGroups, extrasLoader, loadDatabases, type CliOptions } from './cli.ts';
import { idealRecorder, runDetection, type DetectionResult, type SegmentRecorder } from './detect.ts';
import { DEFAULT_DEVICE, deviceRecording } from './device.ts';
import { runFallback, type FallbackResult } from './fallback.ts';
import { detectionTimelineSvg } from './detection-figure.ts';
import type { DetectorParams } from '../src/engine/detect.ts';
import { GUARD_MARGIN, GUARD_WINDOW_SECONDS } from '../src/engine/guard.ts';
import type { ExternalTrials } from './runner.ts';

export function detectMain(o: CliOptions, command: string): number {
  const t0 = performance.now();
  let cleanup = () => {};
  try {
    const databases = loadDatabases({ dbs: o.dbs, activity: o.activity, motiondb: o.motiondb });
    let external: ExternalTrials[] = [];
    if (o.trials) {
      const conv = convertTrials(o.trials);
      cleanup = conv.cleanup;
      external = externalGroups(conv.db, databases, o.activity);
    }
    const log = (l: string) => console.log(l);
    const maxFramesPerSegment = o.quick ? 600 : undefined;
    // The device model (eval/device.ts) unless --input truth: the device's frames and the app's calibration.
    const extras = extrasLoader();
    const device = { ...DEFAULT_DEVICE, rate: o.rate, seed: o.seed, headNoise: o.noise[0], handNoise: o.noise[1], filter: o.filter };
    const record: SegmentRecorder = o.inputModel === 'truth' ? idealRecorder : (d, seg) => {
      const r = deviceRecording(d.db, extras(d), seg, device);
      return { rec: r, body: r.calibration.body };
    };
    console.log(`eval --detect: Auto over ${databases.map((d) => d.activity).join(', ')}${external.length ? ` and ${external.reduce((n, x) => n + (x.trials?.length ?? 0), 0)} external trials` : ''}`);
    const detector = o.detector as Partial<DetectorParams> | undefined;
    const detection = runDetection({ databases, external, params: o.params, detector, split: o.split, maxFramesPerSegment, externalOnly: !!o.trials, record, log });
    const fallback = runFallback({ databases, params: o.params, detector, split: o.split, maxFramesPerSegment, record, log });
    console.log(detectionTable(detection));
    console.log(fallbackTable(fallback));
    const section = { detection, fallback, detectInput: o.inputModel === 'truth' ? 'truth' : device, detectCommand: command };
    if (o.json) writeFileSync(o.json, json(section));
    if (o.tuneLabel !== undefined) {
      // One line per run, beside the engine sweeps (eval/tune.ts): which detector, which side, what it gave.
      const entry = {
        label: o.tuneLabel, split: o.split, mode: 'detect', input: o.inputModel, point: detector ?? {}, detector: detection.detector,
        summary: {
          accuracy: detection.accuracy, balancedAccuracy: detection.balancedAccuracy,
          trialsCorrect: detection.trials.filter((t) => t.truth === t.detected).length, trials: detection.trials.length,
          switchSeconds: detection.switchSeconds, switchWorstSeconds: detection.switchWorstSeconds,
          fallbackIn: fallback.inActivity.fallbackShare, fallbackOut: fallback.outOfActivity.fallbackShare,
        },
      };
      appendFileSync(join(ROOT, 'docs', 'results', 'tuning.jsonl'), JSON.stringify(entry, (_k, v) => (v === Infinity ? 'Infinity' : v)) + '\n');
    }
    if (o.write) {
      const out = o.out ?? (o.quick || o.trials || o.split !== 'all' ? mkdtempSync(join(tmpdir(), 'coolmoves-detect-')) : join(ROOT, 'docs', 'results'));
      mkdirSync(out, { recursive: true });
      const results = join(out, 'results.json');
      // Only this run's sections are rounded (json): the 4.1 run's numbers stay exactly as that run wrote them.
      const merged = existsSync(results) ? { ...JSON.parse(readFileSync(results, 'utf8')), ...JSON.parse(json(section)) } : JSON.parse(json(section));
      writeFileSync(results, JSON.stringify(merged, null, 1) + '\n');
      writeFileSync(join(out, 'detection.md'), markdown(detection, fallback, command));
      // The replays are at the device model's rate (ideal input: the databases' 90 Hz).
      const rate = o.inputModel === 'truth' ? 90 : device.rate;
      writeFileSync(join(out, 'detection-timeline.svg'), detectionTimelineSvg(detection, rate, `${command} · ${o.inputModel === 'truth' ? 'ideal' : 'device'} input, all held-out frames`));
      // Its own file too: a later 4.1 run rewrites results.json without these sections.
      writeFileSync(join(out, 'detection.json'), json(section));
      console.log(`\nwrote ${results}, ${join(out, 'detection.md')}, ${join(out, 'detection.json')}, ${join(out, 'detection-timeline.svg')}`);
    }
    console.log(`eval --detect: ${((performance.now() - t0) / 1000).toFixed(1)} s`);
    return 0;
  } finally {
    cleanup();
  }
}

const json = (v: unknown) => JSON.stringify(v, (_k, x) => (x === Infinity ? 'Infinity' : typeof x === 'number' ? Math.round(x * 1e4) / 1e4 : x), 1) + '\n';
const pct = (x: number) => `${(100 * x).toFixed(1)} %`;

export function detectionTable(d: DetectionResult): string {
  const L = [`\nActivity detection — ${pct(d.accuracy)} of windows (balanced ${pct(d.balancedAccuracy)}); trials correct ${d.trials.filter((t) => t.truth === t.detected).length}/${d.trials.length}`];
  L.push(`${'truth \\ detected'.padEnd(18)}${d.activities.map((a) => a.padStart(12)).join('')}`);
  d.confusion.forEach((row, i) => L.push(`${d.activities[i].padEnd(18)}${row.map((c) => String(c).padStart(12)).join('')}`));
  L.push(`switch: mean ${d.switchSeconds === null ? '—' : `${d.switchSeconds.toFixed(2)} s`}, worst ${d.switchWorstSeconds === null ? '—' : d.switchWorstSeconds === Infinity ? 'never' : `${d.switchWorstSeconds.toFixed(2)} s`}`);
  for (const s of d.switches) L.push(`  ${s.fromTrial} → ${s.toTrial}: ${s.seconds === null ? 'never' : `${s.seconds.toFixed(2)} s`}${s.fromShown ? '' : ` (not counted: ${s.from} was not shown at the change)`}`);
  return L.join('\n');
}

export function fallbackTable(f: FallbackResult): string {
  const L = [`\nFallback (threshold ${f.threshold}; guard = another activity nearer by ${GUARD_MARGIN} over a ${GUARD_WINDOW_SECONDS} s window) — share of frames on the IK pose; freeCm`];
  L.push(`${'replayed → searched'.padEnd(26)}${'frames'.padStart(8)}${'thresh'.padStart(9)}${'+guard'.padStart(9)}${'CM thr'.padStart(8)}${'CM+g'.padStart(8)}${'IK'.padStart(8)}`);
  for (const r of f.pairs) L.push(`${`${r.replayed} → ${r.searched}`.padEnd(26)}${String(r.frames).padStart(8)}${pct(r.thresholdShare).padStart(9)}${pct(r.fallbackShare).padStart(9)}${r.thresholdFreeCm.toFixed(2).padStart(8)}${r.freeCm.toFixed(2).padStart(8)}${r.ikFreeCm.toFixed(2).padStart(8)}`);
  for (const [name, s] of [['in-activity', f.inActivity], ['out-of-activity', f.outOfActivity]] as const) {
    L.push(`${name}: fallback ${pct(s.thresholdShare)} (threshold) / ${pct(s.fallbackShare)} (with guard) of ${s.frames} frames; freeCm ${s.thresholdFreeCm.toFixed(2)} / ${s.freeCm.toFixed(2)} vs IK ${s.ikFreeCm.toFixed(2)}`);
  }
  return L.join('\n');
}

function markdown(d: DetectionResult, f: FallbackResult, command: string): string {
  return [
    '# Activity detection and fallback', '',
    `Generated by \`${command}\` (docs/evaluation.md, "Activity detection" and "Fallback").`, '',
    '```', detectionTable(d).trim(), '', fallbackTable(f).trim(), '```', '',
    '![What Auto showed over each held-out trial](detection-timeline.svg)', '',
    '## Trials', '', '| trial | truth | detected | share |', '|---|---|---|---|',
    ...d.trials.map((t) => `| ${t.name} | ${t.truth} | ${t.detected} | ${pct(t.share)} |`), '',
  ].join('\n');
}
