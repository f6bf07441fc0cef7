// Study mode end to end: a third-person (agency) study with 5-second blocks in an IWER headset, answered
// with the emulated controller's ray and trigger, the page reloaded in the middle of a questionnaire and
// resumed without losing or duplicating an answer, then exported from the results page (study.html) and
// re-imported in a fresh browser profile with the same numbers.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { readFileSync } from 'node:fs';
import { defaultConfig } from '../../src/study/config.ts';
import { enterVr, ErrorLog, frames, launch, openPage, pressPanelItem, setDevice, shot, VIEWPORT, waitFor } from './helpers.ts';

const CONFIG = { ...defaultConfig('agency'), name: 'e2e agency', activities: ['boxing', 'running'], familiariseSeconds: 0, blockSeconds: 5 };
const ID: [number, number, number, number] = [0, 0, 0, 1];

let browser: Browser, context: BrowserContext;
const log = new ErrorLog();

beforeAll(async () => {
  browser = await launch();
  context = await browser.newContext({ viewport: VIEWPORT, acceptDownloads: true });
  await context.route((u) => u.pathname === '/e2e-study.json', (r) => r.fulfill({ contentType: 'application/json', body: JSON.stringify(CONFIG) }));
});
afterAll(async () => { await browser?.close(); });

const study = (page: Page) => page.evaluate(() => (window as any).__coolmoves.study());

async function openStudy(): Promise<Page> {
  const page = await openPage(context, `${inject('baseURL')}?emulate=1&aa=0&study=1&config=/e2e-study.json&participant=2`, log, 'study');
  await waitFor(page, () => (window as any).__coolmoves.study()?.step !== undefined);
  await enterVr(page);
  await setDevice(page, { head: [0, 1.6, 0], headQ: ID, left: [-0.18, 1.36, -0.3], leftQ: ID, right: [0.18, 1.36, -0.3], rightQ: ID });
  await frames(page, 5);
  return page;
}

async function runBlock(page: Page): Promise<void> {
  expect((await study(page)).kind).toBe('block');
  expect((await study(page)).canContinue).toBe(false);
  await press(page, 'study:start', (s) => s.remaining < 5 || s.canContinue);
  await waitFor(page, () => (window as any).__coolmoves.study().canContinue === true, 20_000);
  await press(page, 'study:continue', (s) => s.kind !== 'block');
}

/** Presses a study button by ray + trigger and waits until the study shows its effect (events are written first, then shown). */
async function press(page: Page, id: string, done: (s: any, arg?: string) => boolean, arg?: string): Promise<void> {
  await pressPanelItem(page, id);
  await page.waitForFunction(({ src, arg }) => new Function('s', 'arg', `return (${src})(s, arg)`)((window as any).__coolmoves.study(), arg), { src: done.toString(), arg }, { timeout: 20_000, polling: 100 });
}
const answered = (s: any, item?: string) => !!s.answers[s.step]?.[item!];

describe('study mode in the headset', () => {
  let exported = '';
  it('runs the agency protocol with ray + trigger, survives a reload mid-questionnaire, exports the data', async () => {
    let page = await openStudy();
    let s = await study(page);
    expect(s.participant).toBe('P2');
    expect(s.kind).toBe('instructions');
    await press(page, 'study:continue', (s) => s.kind === 'block');
    await runBlock(page);
    // Participant P2 (index 1) sees the avatars as the counterbalancing says; the snapshot shows them in
    // front of the participant with the A/B labels and one neutral colour.
    const snap = await page.evaluate(() => (window as any).__coolmoves.snapshot());
    expect(snap.study.kind).toBe('questionnaire');
    expect(snap.study.labels).toEqual({ a: true, b: true });
    expect(snap.poses.ikOffset[2]).toBeCloseTo(-1.8, 5);
    expect(await page.evaluate(() => (window as any).__coolmoves.body()?.drawn)).toBe('skeleton');   // the paper's skeletal avatars
    // A picture of the questionnaire in the headset and of the two blinded avatars (docs/img).
    await setDevice(page, { head: [0, 1.6, 0], headQ: [-0.087, 0, 0, 0.996] });
    await frames(page, 3);
    await shot(page, 'study-agency-headset');
    await press(page, 'study:answer:captures:A', answered, 'captures');
    await press(page, 'study:answer:represents:B', answered, 'represents');
    s = await study(page);
    expect(Object.keys(s.answers[s.step])).toEqual(['captures', 'represents']);
    const step = s.step;

    // A reload in the middle of the questionnaire: the page comes back on the same step with both answers.
    await page.close();
    page = await openStudy();
    s = await study(page);
    expect(s.step).toBe(step);
    expect(s.answers[step]).toEqual({ captures: 'A', represents: 'B' });
    expect(s.canContinue).toBe(false);
    await press(page, 'study:answer:upper:A', answered, 'upper');
    await press(page, 'study:answer:lower:A', answered, 'lower');
    await press(page, 'study:continue', (s) => s.kind === 'block');
    await runBlock(page);
    for (const q of ['captures', 'represents', 'upper', 'lower']) await press(page, `study:answer:${q}:B`, answered, q);
    await press(page, 'study:continue', (s) => s.kind === 'done');
    expect((await study(page)).kind).toBe('done');
    await page.close();

    // The results page of the same browser finds the participant in IndexedDB and exports their file.
    const desk = await context.newPage();
    log.watch(desk, 'study.html');
    await desk.goto(`${inject('baseURL')}study.html`);
    await desk.click('#load-local');
    await desk.waitForFunction(() => (window as any).__study?.participants?.includes('P2'));
    const local = await desk.evaluate(() => (window as any).__study);
    expect(local.answers).toBe(8);
    const [dl] = await Promise.all([desk.waitForEvent('download'), desk.click('button[data-export="P2.json"]')]);
    exported = readFileSync((await dl.path())!, 'utf8');
    const file = JSON.parse(exported);
    const answers = file.events.filter((e: any) => e.type === 'answer');
    expect(answers.length).toBe(8);                                  // each answer once, none lost
    expect(new Set(answers.map((e: any) => `${e.step}/${e.item}`)).size).toBe(8);
    expect(file.events.filter((e: any) => e.type === 'resume').length).toBe(1);
    await desk.close();
    expect(log.errors).toEqual([]);
  }, 180_000);

  it('the exported file re-imported in a fresh profile gives the same numbers', async () => {
    const fresh = await browser.newContext({ viewport: VIEWPORT });
    const desk = await fresh.newPage();
    log.watch(desk, 'study.html (fresh)');
    await desk.goto(`${inject('baseURL')}study.html`);
    await desk.setInputFiles('#data-files', { name: 'P2.json', mimeType: 'application/json', buffer: Buffer.from(exported) });
    await desk.waitForFunction(() => (window as any).__study?.answers === 8);
    const an = (await desk.evaluate(() => (window as any).__study)).analysis;
    const boxingCaptures = an.preferences.agency.find((c: any) => c.activity === 'boxing' && c.question === 'captures');
    expect(boxingCaptures.n).toBe(1);
    expect(await desk.locator('#figures svg').count()).toBe(1);       // Figure 7 (agency only)
    await fresh.close();
    expect(log.errors).toEqual([]);
  }, 60_000);
});
