// The experimenter's console through the relay: a study in an IWER headset and the console in another
// browser context, joined by the room code; the relay is cut in the middle of a block; afterwards the
// console's copy holds every event of the headset's, each acknowledged, and the console's commands
// (pause, resume, annotate) reach the headset's log.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { defaultConfig } from '../../src/study/config.ts';
import { enterVr, ErrorLog, frames, launch, openPage, pressPanelItem, setDevice, snapshot, VIEWPORT, waitFor } from './helpers.ts';

const CONFIG = { ...defaultConfig('embodiment'), name: 'e2e console', blockSeconds: 8, breakSeconds: 0 };
const ID: [number, number, number, number] = [0, 0, 0, 1];
let browser: Browser, headset: Page, desk: Page;
const log = new ErrorLog();

beforeAll(async () => {
  browser = await launch();
  const hctx = await browser.newContext({ viewport: VIEWPORT });
  await hctx.route((u) => u.pathname === '/e2e-console-study.json', (r) => r.fulfill({ contentType: 'application/json', body: JSON.stringify(CONFIG) }));
  headset = await openPage(hctx, `${inject('baseURL')}?emulate=1&aa=0&study=1&config=/e2e-console-study.json&participant=3`, log, 'headset');
  await waitFor(headset, () => (window as any).__coolmoves.study()?.step !== undefined);
  await enterVr(headset);
  await setDevice(headset, { head: [0, 1.6, 0], headQ: ID, left: [-0.18, 1.36, -0.3], leftQ: ID, right: [0.18, 1.36, -0.3], rightQ: ID });
  await waitFor(headset, (s) => s.relay?.state === 'open' && !!s.relay.room);
});
afterAll(async () => { await browser?.close(); });

const study = (p: Page) => p.evaluate(() => (window as any).__coolmoves.study());
const consoleState = (p: Page) => p.evaluate(() => (window as any).__coolmoves.console());

describe('study console through the relay', () => {
  it('keeps a complete, acknowledged copy across a relay outage, and its commands reach the headset', async () => {
    const code = (await snapshot(headset)).relay.room;
    desk = await openPage(await browser.newContext({ viewport: VIEWPORT }), `${inject('baseURL')}?console=${code}&aa=0`, log, 'console');
    await desk.waitForFunction(() => (window as any).__coolmoves.console()?.participant === 'P3', null, { timeout: 30_000 });
    await pressPanelItem(headset, 'study:continue');
    await waitFor(headset, () => (window as any).__coolmoves.study().kind === 'block', 20_000);
    await pressPanelItem(headset, 'study:start');
    await waitFor(headset, () => (window as any).__coolmoves.study().canContinue === true, 30_000);
    // Cut the relay for 15 s as the block ends: the block's end, the step change and three answers are
    // written while no console can hear them (they wait, unacknowledged, in the headset's outbox).
    await log.expecting(/WebSocket|relay/i, async () => {
      const r = await fetch(new URL('relay/_test/restart?downMs=15000', inject('baseURL')), { method: 'POST' });
      expect(r.ok).toBe(true);
      await waitFor(headset, (s) => s.relay?.state !== 'open', 10_000);
      await pressPanelItem(headset, 'study:continue');
      await waitFor(headset, () => (window as any).__coolmoves.study().kind === 'questionnaire', 20_000);
      for (const item of ['1A', '1B', '1C']) await pressPanelItem(headset, `study:answer:${item}:1`);
      expect((await study(headset)).kind).toBe('questionnaire');
      // The experimenter presses Pause while the console cannot reach the relay: it waits in the console's
      // outbox, shown on its panel, and reaches the headset once both are back.
      await waitFor(desk, (s) => s.spectator?.relay?.state !== 'open', 10_000);
      await desk.click('button[data-command="pause"]');
      expect((await consoleState(desk)).queued).toBe(1);
      expect(await desk.textContent('#study-console')).toContain('pause waiting for the relay');
      await waitFor(headset, (s) => s.relay?.state === 'open', 30_000);
      const after = (await study(headset)).console;
      expect(after.peakUnacked).toBeGreaterThanOrEqual(3);   // written while the relay was down
      expect(after.resent).toBeGreaterThan(0);               // and sent again once it was back
    });
    // The queued pause arrives; then resume and an annotation, sent at once.
    await waitFor(headset, () => (window as any).__coolmoves.study().paused === true, 30_000);
    expect((await consoleState(desk)).queued).toBe(0);
    await desk.click('button[data-command="resume"]');
    await waitFor(headset, () => (window as any).__coolmoves.study().paused === false, 20_000);
    await desk.fill('#console-note', 'participant adjusted the strap');
    await desk.click('button[data-command="annotate"]');
    // Every event of the headset reaches the console, and every one is acknowledged.
    await waitFor(headset, () => (window as any).__coolmoves.study().console.unacked === 0, 30_000);
    const own = await headset.evaluate(async () => (await (window as any).__coolmoves.studyDataFile()).events.map((e: any) => e.id));
    await desk.waitForFunction((n) => (window as any).__coolmoves.console().events >= n, own.length, { timeout: 30_000 });
    const copy = await desk.evaluate(() => (window as any).__coolmoves.consoleDataFile().events.map((e: any) => e.id));
    expect(copy).toEqual(own);
    const kinds = await headset.evaluate(async () => (await (window as any).__coolmoves.studyDataFile()).events.map((e: any) => e.type));
    expect(kinds).toContain('pause');
    expect(kinds).toContain('annotation');
    expect(kinds.filter((k: string) => k === 'answer').length).toBe(3);
    // Both copies export the same answers.
    const a = await headset.evaluate(async () => JSON.stringify((await (window as any).__coolmoves.studyDataFile()).events));
    const b = await desk.evaluate(() => JSON.stringify((window as any).__coolmoves.consoleDataFile().events));
    expect(b).toBe(a);
    expect(log.errors).toEqual([]);
  }, 180_000);
});
