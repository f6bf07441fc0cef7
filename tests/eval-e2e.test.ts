// A whole evaluation run over small databases: every protocol, every condition, all three outputs.
import { copyFileSync, mkdirSync, mkdtempSync, readFileSync, existsSync, readdirSync, rmSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { CONDITIONS, externalFolds, runEvaluation, type EvalDatabase } from '../eval/runner.ts';
import { writeOutputs } from '../eval/report.ts';
import { barChartSvg, niceAxis } from '../eval/charts.ts';
import { loadDatabase, main, parseArgs } from '../eval/cli.ts';
import { syntheticMotionDb } from './fixtures/eval/synthetic-db.ts';

const dirs: string[] = [];
const tempDir = () => { const d = mkdtempSync(join(tmpdir(), 'eval-test-')); dirs.push(d); return d; };
afterAll(() => { for (const d of dirs) rmSync(d, { recursive: true, force: true }); });

const METRIC_KEYS = ['fullCm', 'upperCm', 'lowerCm', 'leftHandCm', 'rightHandCm', 'corrLeft', 'corrRight', 'mpjveCmS', 'jitter', 'gtJitter'];

describe('end-to-end evaluation', () => {
  it('runs every condition over a synthetic two-subject database and a one-trial database, and writes markdown, JSON and SVG', () => {
    const t0 = performance.now();
    const walk: EvalDatabase = { name: 'walk', activity: 'walk', db: syntheticMotionDb({ name: 'walk' }) };
    const tiny = loadDatabase(join(__dirname, 'vectors', 'tiny.cmdb'));
    const lines: string[] = [];
    const r = runEvaluation({ databases: [walk, tiny], inputModel: 'truth', log: (l) => lines.push(l) });
    // One progress line per fold: 5 trials + 2 subjects + 2 halves.
    expect(lines).toHaveLength(9);
    expect(r.activities.walk.protocols.crossTrial).toMatchObject({ split: 'trial', folds: 5 });
    expect(r.activities.walk.protocols.crossSubject).toMatchObject({ split: 'subject', folds: 2 });
    expect(r.activities[tiny.activity].protocols.crossTrial).toMatchObject({ split: 'halves', folds: 2 });
    expect(r.activities[tiny.activity].protocols.crossSubject).toBeUndefined();
    for (const c of CONDITIONS) {
      for (const p of ['crossTrial', 'crossSubject'] as const) {
        const m = r.conditions[c]![p]!;
        for (const k of METRIC_KEYS) expect(Number.isFinite(m[k as keyof typeof m]), `${c}.${p}.${k}`).toBe(true);
      }
    }
    // Top level = all held-out frames of both databases.
    const frames = r.activities.walk.protocols.crossTrial!.frames + r.activities[tiny.activity].protocols.crossTrial!.frames;
    expect(r.conditions.coolmoves!.crossTrial!.frames).toBe(frames);
    expect(r.activities.walk.protocols.crossTrial!.frames).toBe(walk.db.frames);
    // The synthetic walk is easy for the matcher; the oracle is a floor for a single database pose.
    expect(r.conditions.coolmoves!.crossTrial!.fullCm).toBeLessThan(10);
    expect(r.conditions.oracle!.crossTrial!.fullCm).toBeLessThan(r.conditions.noAlignNoSmooth!.crossTrial!.fullCm);

    const dir = tempDir();
    const json = join(dir, 'extra.json');
    const files = writeOutputs(r, [walk, tiny], dir, 'test', json);
    expect(files.length).toBeGreaterThanOrEqual(7);
    const md = readFileSync(join(dir, 'README.md'), 'utf8');
    expect(md).toContain('| CoolMoves (full) |');
    expect(md).toContain('halves (single trial: two time halves, 9-frame guard)');
    const out = JSON.parse(readFileSync(join(dir, 'results.json'), 'utf8'));
    expect(JSON.parse(readFileSync(json, 'utf8')).schema).toBe(out.schema);
    for (const c of ['coolmoves', 'ik', 'noAlignNoSmooth', 'alignOnly']) {
      for (const k of METRIC_KEYS) expect(typeof out.conditions[c].crossTrial[k]).toBe('number');
      expect(typeof out.activities.walk.conditions[c].crossSubject.fullCm).toBe('number');
    }
    expect(out.activities.walk.conditions.coolmoves.crossTrial.fullCm).toBeCloseTo(r.activities.walk.conditions.coolmoves!.crossTrial!.fullCm, 3);
    expect(out.folds).toHaveLength(9);
    expect(out.targets.length).toBeGreaterThan(5);
    const svgs = readdirSync(dir).filter((f) => f.endsWith('.svg')).sort();
    expect(svgs).toEqual(['fig4a-body-parts-crossSubject.svg', 'fig4a-body-parts-crossTrial.svg', 'fig4b-activities-crossSubject.svg', 'fig4b-activities-crossTrial.svg', 'fig4c-joints-crossSubject.svg', 'fig4c-joints-crossTrial.svg']);
    for (const f of svgs) {
      const svg = readFileSync(join(dir, f), 'utf8');
      expect(svg.startsWith('<svg xmlns="http://www.w3.org/2000/svg"')).toBe(true);
      expect(svg.trim().endsWith('</svg>')).toBe(true);
      expect(svg).toContain('CoolMoves (full)'); // legend
      expect((svg.match(/<rect [^>]*><title>/g) ?? []).length).toBeGreaterThan(4); // bars
    }
    console.log(`end-to-end evaluation: ${((performance.now() - t0) / 1000).toFixed(1)} s`);
  });

  it('the CLI loads a .cmdb file, runs --quick and writes to --out', () => {
    const dir = tempDir();
    const log: string[] = [];
    const orig = console.log;
    console.log = (...a: unknown[]) => { log.push(a.join(' ')); };
    try {
      // The test vector has no source BVH for the device model: the ideal input.
      expect(main(['--db', join(__dirname, 'vectors', 'tiny.cmdb'), '--quick', '--out', dir, '--conditions', 'coolmoves,ik', '--input', 'truth'])).toBe(0);
    } finally { console.log = orig; }
    expect(existsSync(join(dir, 'README.md'))).toBe(true);
    expect(existsSync(join(dir, 'results.json'))).toBe(true);
    expect(existsSync(join(dir, 'fig4a-body-parts-crossTrial.svg'))).toBe(true);
    expect(log.some((l) => l.includes('halves'))).toBe(true);
    const out = JSON.parse(readFileSync(join(dir, 'results.json'), 'utf8'));
    expect(Object.keys(out.conditions)).toEqual(['coolmoves', 'ik']);
    expect(out.quick).toBe(true);
  });
});

describe('external trials (--trials)', () => {
  it('a trial that is also in the searched database is excluded by name; others search everything', () => {
    const db = syntheticMotionDb();
    const src: EvalDatabase = { name: 'trials', activity: 'walk', db: syntheticMotionDb({ trials: [{ trial: '01_02', subject: 0, frames: 100, freq: 1, amp: 0.2 }, { trial: '09_09', subject: 0, frames: 100, freq: 1, amp: 0.2 }] }) };
    const folds = externalFolds({ source: src, against: { name: 'walk', activity: 'walk', db } });
    expect(folds.map((f) => [f.name, f.split])).toEqual([['01_02', 'external'], ['09_09', 'external']]);
    for (let w = 0; w < db.windows; w++) {
      expect(folds[0].keep[w]).toBe(db.meta.clips[db.windowClip[w]].trial === '01_02' ? 0 : 1);
      expect(folds[1].keep[w]).toBe(1);
    }
  });

  const python = spawnSync('python3', ['--version']).status === 0;
  it.skipIf(!python)('converts a folder of BVH files with python -m ingest.trials and replays it against a database', () => {
    const dir = tempDir(), bvh = join(dir, 'bvh'), out = join(dir, 'out');
    mkdirSync(bvh);
    copyFileSync(join(__dirname, 'vectors', 'tiny.bvh'), join(bvh, 'tiny_02.bvh'));
    const orig = console.log;
    const log: string[] = [];
    console.log = (...a: unknown[]) => { log.push(a.join(' ')); };
    try {
      expect(main(['--trials', bvh, '--db', join(__dirname, 'vectors', 'tiny.cmdb'), '--activity', 'tiny', '--out', out, '--conditions', 'coolmoves,ik'])).toBe(0);
    } finally { console.log = orig; }
    const r = JSON.parse(readFileSync(join(out, 'results.json'), 'utf8'));
    expect(r.conditions.coolmoves.external.frames).toBe(45);
    expect(r.activities.tiny.protocols.external).toMatchObject({ split: 'external', folds: 1 });
    expect(r.folds[0].name).toBe('tiny_02');
    expect(existsSync(join(out, 'fig4a-body-parts-external.svg'))).toBe(true);
  }, 120000);
});

describe('CLI arguments', () => {
  it('parses lists, JSON parameters and rejects unknown names', () => {
    const o = parseArgs(['--db', 'a,b', '--db=c', '--conditions', 'ik,coolmoves', '--params', '{"kLeft":3,"threshold":"Infinity"}', '--quick']);
    expect(o.dbs).toEqual(['a', 'b', 'c']);
    expect(o.conditions).toEqual(['ik', 'coolmoves']);
    expect(o.params).toEqual({ kLeft: 3, threshold: Infinity });
    expect(o.quick).toBe(true);
    expect(() => parseArgs(['--conditions', 'nope'])).toThrow(/unknown condition/);
    expect(() => parseArgs(['--frobnicate'])).toThrow(/unknown argument/);
  });
});

describe('charts', () => {
  it('nice axes', () => {
    expect(niceAxis(23)).toEqual({ top: 25, step: 5 });
    expect(niceAxis(0.93)).toEqual({ top: 1, step: 0.2 });
  });
  it('a bar per value, a gap for a missing one, escaped labels', () => {
    const svg = barChartSvg({ title: 'A & B', yLabel: 'cm', groups: ['x', 'y'], series: [{ name: 's<1>', colour: '#123456', values: [3, null] }, { name: 't', colour: '#654321', values: [1, 2] }] });
    expect((svg.match(/<rect [^>]*><title>/g) ?? []).length).toBe(3);
    expect(svg).toContain('n/a');
    expect(svg).toContain('A &amp; B');
    expect(svg).toContain('s&lt;1&gt;');
  });
});

describe('the held-out user calibration', () => {
  it("is the subject's height and the arm span its T-pose would measure: its own chest-to-wrist chain, both sides", async () => {
    const { userBody } = await import('../eval/runner.ts');
    const { dbConventionHeight, relativeBoneLengths, standingHeadRatio, subjectClips } = await import('../src/engine/retarget.ts');
    const { wristsFromArmSpan } = await import('../src/engine/ik/calibration.ts');
    const { J } = await import('../src/engine/skeleton.ts');
    const db = loadDatabase(join(__dirname, '..', 'public', 'motiondb', 'basketball.cmdb')).db;
    for (const subject of [0, 1]) {
      const h = db.meta.subjects[subject].height;
      const clips = subjectClips(db, subject);
      const r = relativeBoneLengths(db, clips);
      const chain = [J.leftShoulder, J.leftUpperArm, J.leftLowerArm, J.leftHand, J.rightShoulder, J.rightUpperArm, J.rightLowerArm, J.rightHand];
      // In the database's convention (the engine with headScale off): the META height as it is.
      const raw = userBody(db, subject, 'database');
      expect(raw.height).toBe(h);
      expect(wristsFromArmSpan(raw.armSpan, raw.height)).toBeCloseTo(h * chain.reduce((s, j) => s + r[j], 0), 9);
      // In the app's (the default, for headScale on): what the app would calibrate, its standing head joint +
      // 0.19 m, which the engine's conversion with the subject's own head ratio turns back into the META height;
      // the wrists stay the subject's own.
      const app = userBody(db, subject);
      const ratio = standingHeadRatio(db, clips);
      expect(ratio).toBeGreaterThan(0.8);
      expect(app.height).toBeGreaterThan(h * 1.02);
      expect(dbConventionHeight(app.height, ratio)).toBeCloseTo(h, 9);
      expect(wristsFromArmSpan(app.armSpan, app.height)).toBeCloseTo(h * chain.reduce((s, j) => s + r[j], 0), 9);
    }
    // The two subjects' proportions differ, so the calibration differs by more than the heights do.
    const a = userBody(db, 0), b = userBody(db, 1);
    expect(Math.abs(a.armSpan / a.height - b.armSpan / b.height)).toBeGreaterThan(0.02);
  });
});
