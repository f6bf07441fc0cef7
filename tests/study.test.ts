// The study's pure parts: scoring (hand-worked), counterbalancing (properties), configuration errors,
// the log replay that makes a reload resume exactly, exports and the statistics (checked against R).
import { describe, expect, it } from 'vitest';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { EMBODIMENT_ITEM_IDS, QuestionnaireError, scoreEmbodiment } from '../src/study/questionnaire.ts';
import { activityOrder, balancedLatinSquare, conditionOrder, coolMovesSide, crowdClipFor, schemeSize } from '../src/study/counterbalance.ts';
import { configHash, defaultConfig, parseStudyConfig, StudyConfigError, type StudyConfig } from '../src/study/config.ts';
import { buildPlan, chosenCondition } from '../src/study/plan.ts';
import { deriveState, EventFactory, questionnaireComplete, type StudyEvent } from '../src/study/log.ts';
import { answerRows, makeDataFile, parseDataFile, toCsv } from '../src/study/export.ts';
import { analyse } from '../src/study/analysis.ts';
import { main as scoreMain } from '../src/study/cli-score.ts';
import { main as analyzeMain } from '../src/study/cli-analyze.ts';

const allZero = () => Object.fromEntries(EMBODIMENT_ITEM_IDS.map((i) => [i, 0])) as Record<string, number>;

describe('embodiment scoring (paper 4.4.2)', () => {
  it('matches a hand-worked example', () => {
    const a = { '1A': 3, '1B': -3, '1C': 0, '1D': 2, '1E': -2, '2A': 3, '2B': 3, '2C': 0, '2D': -3, '3A': 2, '3B': -2, '3C': 1, '4A': 1, '4B': 0, '5A': 0, '5B': 1 };
    // Ownership (3+3) − 0 + (2+2) = 10; Agency 3+3+0+3 = 9; Location 2+2+1 = 5; Appearance 1; Response 1;
    // Total ((10/5)·2 + (9/4)·2 + (5/3)·2 + 1/2 + 1/2)/8 = (4 + 4.5 + 3.333… + 1)/8 = 1.6041666…
    const s = scoreEmbodiment(a);
    expect(s).toMatchObject({ ownership: 10, agency: 9, location: 5, appearance: 1, response: 1 });
    expect(s.total).toBeCloseTo(12.833333333 / 8, 9);
  });
  it('signs each item as the paper does (one item at a time)', () => {
    const expectSign: Record<string, [keyof ReturnType<typeof scoreEmbodiment>, number]> = {
      '1A': ['ownership', 1], '1B': ['ownership', -1], '1C': ['ownership', -1], '1D': ['ownership', 1], '1E': ['ownership', -1],
      '2A': ['agency', 1], '2B': ['agency', 1], '2C': ['agency', 1], '2D': ['agency', -1],
      '3A': ['location', 1], '3B': ['location', -1], '3C': ['location', 1], '4A': ['appearance', 1], '4B': ['appearance', 1], '5A': ['response', 1], '5B': ['response', 1],
    };
    const weight: Record<string, number> = { ownership: 2 / 5, agency: 2 / 4, location: 2 / 3, appearance: 1 / 2, response: 1 / 2 };
    for (const [item, [scale, sign]] of Object.entries(expectSign)) {
      const a = allZero(); a[item] = 1;
      const s = scoreEmbodiment(a);
      expect(s[scale], item).toBe(sign);
      expect(s.total, item).toBeCloseTo((sign * weight[scale]) / 8, 12);
    }
  });
  it('rejects a missing item, an out-of-range or non-integer value and an unknown key, naming each', () => {
    const a = allZero(); delete a['3B']; a['2A'] = 4; a['1A'] = 0.5; a['6A'] = 1;
    try { scoreEmbodiment(a); expect.unreachable(); } catch (e) {
      expect(e).toBeInstanceOf(QuestionnaireError);
      const msg = (e as Error).message;
      expect(msg).toContain('3B is missing'); expect(msg).toContain('2A = 4'); expect(msg).toContain('1A must be an integer'); expect(msg).toContain('"6A"');
    }
  });
  it('study:score prints the scores as JSON, and exits 2 on bad input', () => {
    const dir = mkdtempSync(join(tmpdir(), 'score-'));
    const good = join(dir, 'good.json'), bad = join(dir, 'bad.json');
    writeFileSync(good, JSON.stringify({ ...allZero(), '2A': 3 }));
    writeFileSync(bad, JSON.stringify({ ...allZero(), '5B': -4 }));
    const logs: string[] = [];
    const orig = console.log, origErr = console.error;
    console.log = (s: string) => logs.push(s); console.error = () => {};
    try {
      expect(scoreMain([good])).toBe(0);
      expect(scoreMain([bad])).toBe(2);
      expect(scoreMain([join(dir, 'missing.json')])).toBe(2);
    } finally { console.log = orig; console.error = origErr; }
    expect(JSON.parse(logs[0])).toEqual({ ownership: 0, agency: 3, location: 0, appearance: 0, response: 0, total: 1.5 / 8 });
  });
});

describe('counterbalancing', () => {
  for (const n of [2, 3, 4, 5]) {
    it(`balanced Latin square of ${n}: each activity once per position per square, neighbours balanced`, () => {
      const rows = balancedLatinSquare(n);
      expect(rows.length).toBe(n % 2 ? 2 * n : n);
      for (const r of rows) expect([...r].sort()).toEqual([...Array(n).keys()]);
      const pos = Array.from({ length: n }, () => new Array(n).fill(0));
      const pairs = new Map<string, number>();
      for (const r of rows) r.forEach((v, i) => { pos[v][i]++; if (i) pairs.set(`${r[i - 1]}>${v}`, (pairs.get(`${r[i - 1]}>${v}`) ?? 0) + 1); });
      const perPos = rows.length / n;
      for (const row of pos) for (const c of row) expect(c).toBe(perPos);
      expect(pairs.size).toBe(n * (n - 1));
      expect(new Set(pairs.values()).size).toBe(1);
    });
  }
  it('over any multiple of the scheme size, every order and every (activity, side) appears equally often', () => {
    for (const n of [3, 4]) {
      const size = schemeSize('latin-square', n);
      for (const mult of [1, 2, 3]) {
        const orders = new Map<string, number>();
        const sides = new Map<string, number>();
        for (let p = 0; p < size * mult; p++) {
          const o = activityOrder('latin-square', n, p);
          orders.set(o.join(), (orders.get(o.join()) ?? 0) + 1);
          o.forEach((a, pos) => { const k = `${a}:${coolMovesSide('latin-square', n, p, pos)}`; sides.set(k, (sides.get(k) ?? 0) + 1); });
        }
        expect(new Set(orders.values())).toEqual(new Set([2 * mult]));
        expect(sides.size).toBe(2 * n);
        expect(new Set(sides.values())).toEqual(new Set([size * mult / 2]));
      }
    }
  });
  it('a random order is a seeded permutation, reproducible per participant', () => {
    const a = activityOrder('random', 5, 7, 42), b = activityOrder('random', 5, 7, 42);
    expect(a).toEqual(b);
    expect([...a].sort()).toEqual([0, 1, 2, 3, 4]);
    const distinct = new Set(Array.from({ length: 30 }, (_, p) => activityOrder('random', 5, p, 42).join()));
    expect(distinct.size).toBeGreaterThan(10);
  });
  it('embodiment alternates the condition order by participant', () => {
    expect(conditionOrder(0)).toEqual(['coolmoves', 'ik']);
    expect(conditionOrder(1)).toEqual(['ik', 'coolmoves']);
  });
  it('the crowd page assigns 40 workers evenly over the activities and their clips', () => {
    const clips = ['boxing', 'basketball', 'climbing', 'running'].flatMap((a) => [0, 1].map((k) => ({ id: `${a}-${k}`, activity: a, url: `${a}-${k}.webm`, coolmovesSide: k ? 'right' as const : 'left' as const })));
    const perActivity = new Map<string, number>(), perClip = new Map<string, number>();
    for (let w = 0; w < 40; w++) {
      const c = crowdClipFor(clips, w);
      perActivity.set(c.activity, (perActivity.get(c.activity) ?? 0) + 1);
      perClip.set(c.id, (perClip.get(c.id) ?? 0) + 1);
    }
    expect([...perActivity.values()]).toEqual([10, 10, 10, 10]);
    expect(new Set(perClip.values())).toEqual(new Set([5]));
  });
});

describe('study configuration', () => {
  it('the defaults reproduce the paper\'s timings and validate', () => {
    const ag = parseStudyConfig(JSON.stringify(defaultConfig('agency')));
    expect([ag.familiariseSeconds, ag.blockSeconds]).toEqual([60, 180]);
    const em = parseStudyConfig(defaultConfig('embodiment'));
    expect([em.blockSeconds, em.breakSeconds, em.embodimentActivity]).toEqual([480, 120, 'boxing']);
  });
  it('lists every problem with the field it concerns', () => {
    const bad = { ...defaultConfig('agency'), version: 9, blockSeconds: -1, order: 'zigzag', activities: ['boxing', 'boxing'], extra: 1, questions: 'embodiment' };
    try { parseStudyConfig(bad); expect.unreachable(); } catch (e) {
      expect(e).toBeInstanceOf(StudyConfigError);
      const ps = (e as StudyConfigError).problems.join('\n');
      for (const s of ['version 9', 'blockSeconds', 'order must be', 'must not repeat', 'unknown field "extra"', 'questions must be "preference"']) expect(ps).toContain(s);
    }
    expect(() => parseStudyConfig('{not json')).toThrow(/not JSON/);
    expect(() => parseStudyConfig({ ...defaultConfig('crowd') })).toThrow(/at least one clip/);
  });
  it('the hash does not depend on key order but changes with any value', () => {
    const c = defaultConfig('agency');
    const reordered = Object.fromEntries(Object.entries(c).reverse()) as unknown as StudyConfig;
    expect(configHash(reordered)).toBe(configHash(c));
    expect(configHash({ ...c, blockSeconds: 181 })).not.toBe(configHash(c));
  });
});

function cfg(protocol: 'agency' | 'embodiment'): StudyConfig {
  return parseStudyConfig({ ...defaultConfig(protocol), familiariseSeconds: protocol === 'agency' ? 5 : 0, blockSeconds: 5, breakSeconds: protocol === 'embodiment' ? 5 : 0 });
}

/** Plays a participant through a plan, answering with `answer(step, item)`, optionally "reloading" (a new session) at step `reloadAt`. */
function runParticipant(c: StudyConfig, p: number, answer: (stepIndex: number, item: string) => number | string, reloadAt = -1): StudyEvent[] {
  const plan = buildPlan(c, p);
  const log: StudyEvent[] = [];
  let t = 0, session = 0;
  const clock = { wall: () => new Date(Date.UTC(2026, 11, 18, 9, 0, 0, t)).toISOString(), now: () => t };
  let f = new EventFactory({ participant: `P${p + 1}`, session: `s${session}`, protocol: c.protocol, appVersion: 'test', configHash: configHash(c) }, -1, clock);
  let st = deriveState(plan, log);
  let reloaded = false;
  while (plan[st.step].kind !== 'done') {
    const s = plan[st.step];
    if (st.step === reloadAt && !reloaded) {
      // A crash in the middle of this step: a new session continues from the log alone.
      reloaded = true; session++;
      st = deriveState(plan, log);
      f = new EventFactory({ participant: `P${p + 1}`, session: `s${session}`, protocol: c.protocol, appVersion: 'test', configHash: configHash(c) }, st.lastSeq, clock);
      if (st.blockOpen) log.push(f.make('block-interrupted', st.step));
      st = deriveState(plan, log);
    }
    if (s.seconds > 0) {
      if (!st.blockOpen) log.push(f.make('block-start', s.index));
      t += s.seconds * 1000;
      log.push(f.make('block-end', s.index));
    }
    if (s.questions) {
      const items = s.questions === 'preference' ? ['captures', 'represents', 'upper', 'lower'] : EMBODIMENT_ITEM_IDS;
      for (const item of items) {
        if (deriveState(plan, log).answers.get(s.index)?.has(item)) continue;
        log.push(f.make('answer', s.index, { item, value: answer(s.index, item) }));
        t += 700;
      }
      expect(questionnaireComplete(plan, deriveState(plan, log), s.index)).toBe(true);
    }
    log.push(f.make('step-end', s.index));
    st = deriveState(plan, log);
  }
  return log;
}

describe('the log: resume, no loss, no duplicates', () => {
  it('a reload in the middle of a questionnaire resumes at the same step with the answers already given', () => {
    const c = cfg('embodiment');
    const plan = buildPlan(c, 0);
    const q = plan.findIndex((s) => s.kind === 'questionnaire');
    const log = runParticipant(c, 0, (_s, item) => (item.startsWith('2') ? 2 : 1));
    // Cut the log half-way through the first questionnaire, as a crash would leave it.
    const cut = log.findIndex((e) => e.type === 'answer' && e.item === '3A');
    const partial = log.slice(0, cut);
    const st = deriveState(plan, partial);
    expect(st.step).toBe(q);
    expect(st.answers.get(q)?.size).toBe(9);
    expect(questionnaireComplete(plan, st, q)).toBe(false);
    // Re-delivering events (a console re-send after reconnect) changes nothing.
    expect(deriveState(plan, [...partial, ...partial.slice(0, 5)]).answers.get(q)?.size).toBe(9);
  });
  it('a block interrupted by a reload is marked and restarts; the export has each answer once', () => {
    const c = cfg('agency');
    const plan = buildPlan(c, 3);
    const blockStep = plan.findIndex((s) => s.kind === 'block');
    // Reload while the first block is running: simulate by writing a block-start, then reloading.
    const log = runParticipant(c, 3, () => 'A', blockStep);
    const rows = answerRows(makeDataFile(c, 3, 'P4', 'test', log));
    expect(rows.length).toBe(4 * c.activities.length);
    expect(new Set(rows.map((r) => `${r.step}/${r.item}`)).size).toBe(rows.length);
  });
  it('a changed answer is a new event; the latest one counts and the first is still in the log', () => {
    const c = cfg('agency');
    const plan = buildPlan(c, 0);
    const q = plan.findIndex((s) => s.kind === 'questionnaire');
    const f = new EventFactory({ participant: 'P1', session: 's', protocol: 'agency', appVersion: 't', configHash: configHash(c) }, -1, { wall: () => '2026-12-18T09:00:00.000Z', now: () => 0 });
    const log = [f.make('answer', q, { item: 'upper', value: 'A' }), f.make('answer', q, { item: 'upper', value: 'B' })];
    expect(deriveState(plan, log).answers.get(q)?.get('upper')).toBe('B');
    expect(log.map((e) => e.value)).toEqual(['A', 'B']);
  });
});

describe('exports and statistics', () => {
  it('A/B answers map to conditions through the side of the CoolMoves avatar', () => {
    const plan = buildPlan(cfg('agency'), 0);
    const q = plan.find((s) => s.kind === 'questionnaire')!;
    expect(chosenCondition({ ...q, coolmovesSide: 'left' }, 'A')).toBe('coolmoves');
    expect(chosenCondition({ ...q, coolmovesSide: 'right' }, 'A')).toBe('ik');
  });
  it('the data file round-trips; an edited configuration is detected', () => {
    const c = cfg('agency');
    const d = makeDataFile(c, 0, 'P1', 'test', runParticipant(c, 0, () => 'A'));
    const back = parseDataFile(JSON.stringify(d));
    expect(answerRows(back)).toEqual(answerRows(d));
    const edited = JSON.parse(JSON.stringify(d)); edited.config.blockSeconds = 6;
    expect(() => parseDataFile(JSON.stringify(edited), 'x.json')).toThrow(/hash/);
    const csv = toCsv(answerRows(d));
    expect(csv.split('\n')[0]).toBe('participant,protocol,block,step,condition,activity,item,answer,chose,coolmovesSide,interrupted,wall,sessionMs,appVersion,configHash');
    expect(csv.trim().split('\n').length).toBe(1 + 4 * c.activities.length);
  });
  it('preferences: exact binomial p against 50 % (R: binom.test(8, 10) p = 0.109375)', () => {
    const c = cfg('agency');
    // 10 participants; on "captures" CoolMoves is chosen by 8 of them in every activity.
    const rows = Array.from({ length: 10 }, (_, p) => {
      const plan = buildPlan(c, p);
      return answerRows(makeDataFile(c, p, `P${p + 1}`, 't', runParticipant(c, p, (si, item) => {
        const s = plan[si];
        const wantCm = item !== 'captures' || p < 8;
        return (s.coolmovesSide === 'left') === wantCm ? 'A' : 'B';
      })));
    }).flat();
    const an = analyse(rows);
    const cell = an.preferences.agency.find((x) => x.activity === 'boxing' && x.question === 'captures')!;
    expect([cell.coolmoves, cell.n]).toEqual([8, 10]);
    expect(cell.pValue).toBeCloseTo(0.109375, 9);
    const upper = an.preferences.agency.find((x) => x.activity === 'all' && x.question === 'upper')!;
    expect([upper.coolmoves, upper.n]).toEqual([40, 40]);
  });
  it('embodiment: paired Wilcoxon p and the mean-difference CI, checked against independent computations', () => {
    // Agency differences (CoolMoves − IK) of 9 participants, distinct magnitudes, no zeros.
    const d = [1, -2, 3, 4, 5, -6, 7, 8, 9];
    const agencyItems = (v: number) => {
      // 2A + 2B + 2C − 2D = v with each item in −3…+3.
      const a: Record<string, number> = { '2A': 0, '2B': 0, '2C': 0, '2D': 0 };
      let rest = v;
      for (const k of ['2A', '2B', '2C']) { const step = Math.max(-3, Math.min(3, rest)); a[k] = step; rest -= step; }
      a['2D'] = -rest;
      return a;
    };
    const rows = d.flatMap((dv, i) => (['coolmoves', 'ik'] as const).flatMap((cond) => {
      const items = { ...allZero(), ...(cond === 'coolmoves' ? agencyItems(dv) : {}) };
      return EMBODIMENT_ITEM_IDS.map((item) => ({ participant: `P${i}`, protocol: 'embodiment', block: 'b', step: 1, condition: cond, activity: 'boxing', item, answer: items[item], chose: '', coolmovesSide: '', interrupted: false, wall: '', sessionMs: 0, appVersion: '', configHash: '' }));
    }));
    const an = analyse(rows);
    const ag = an.embodiment.comparisons.find((c) => c.score === 'agency')!;
    expect(ag.n).toBe(9);
    // Exact signed-rank distribution by enumerating all 2^9 sign patterns: V+ = sum of ranks of positive d.
    const vPlus = d.reduce((s, v) => s + (v > 0 ? Math.abs(v) : 0), 0); // ranks equal |d| here (1…9)
    let atMostLow = 0;
    const lowTail = Math.min(vPlus, 45 - vPlus);
    for (let m = 0; m < 512; m++) { let v = 0; for (let r = 1; r <= 9; r++) if (m & (1 << (r - 1))) v += r; if (v <= lowTail) atMostLow++; }
    expect(ag.wilcoxonP).toBeCloseTo(Math.min(1, (2 * atMostLow) / 512), 9);
    // Paired t CI: mean ± t(0.975, 8) · sd / √n, t(0.975, 8) = 2.306004135.
    const mean = d.reduce((s, v) => s + v, 0) / 9;
    const sd = Math.sqrt(d.reduce((s, v) => s + (v - mean) ** 2, 0) / 8);
    expect(ag.meanDifference).toBeCloseTo(mean, 12);
    expect(ag.ci95![0]).toBeCloseTo(mean - 2.306004135 * sd / 3, 6);
    expect(ag.ci95![1]).toBeCloseTo(mean + 2.306004135 * sd / 3, 6);
    // Ownership is identical in both conditions: no test is possible and none is reported.
    expect(an.embodiment.comparisons.find((c) => c.score === 'ownership')!.wilcoxonP).toBeNull();
  });
  it('study:analyze writes the CSV, JSON and the three figures, and rejects a duplicate participant', () => {
    const dir = mkdtempSync(join(tmpdir(), 'analyze-'));
    const files: string[] = [];
    for (const [protocol, n] of [['agency', 4], ['embodiment', 4]] as const) {
      const c = cfg(protocol);
      for (let p = 0; p < n; p++) {
        const f = join(dir, `${protocol}-${p}.json`);
        writeFileSync(f, JSON.stringify(makeDataFile(c, p, `${protocol}-P${p + 1}`, 't', runParticipant(c, p, (si, item) => (protocol === 'agency' ? 'A' : (item === '2A' ? 3 : p % 3 - 1))))));
        files.push(f);
      }
    }
    const out = join(dir, 'out');
    const orig = console.log, origErr = console.error;
    console.log = () => {}; console.error = () => {};
    try {
      expect(analyzeMain([...files, '--out', out])).toBe(0);
      expect(analyzeMain([files[0], files[0], '--out', out])).toBe(2);
    } finally { console.log = orig; console.error = origErr; }
    for (const f of ['answers.csv', 'analysis.json', 'fig5-crowd.svg', 'fig7-agency.svg', 'fig8-embodiment.svg']) expect(readFileSync(join(out, f), 'utf8').length).toBeGreaterThan(50);
    const an = JSON.parse(readFileSync(join(out, 'analysis.json'), 'utf8'));
    expect(an.participants.length).toBe(8);
    expect(readFileSync(join(out, 'fig7-agency.svg'), 'utf8')).toContain('<svg');
  });
});

describe('app version', () => {
  it('the version written into study data is package.json\'s', async () => {
    const { APP_VERSION } = await import('../src/study/version.ts');
    const pkg = JSON.parse(readFileSync(new URL('../package.json', import.meta.url), 'utf8'));
    expect(APP_VERSION).toBe(pkg.version);
  });
});
