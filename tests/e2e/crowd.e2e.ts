// The crowd page (crowd.html): 40 simulated workers are spread evenly over the activities' clips, and a
// worker who watches the clip to its end answers the four questions and gets their data file.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, BrowserContext } from 'playwright-core';
import { readFileSync } from 'node:fs';
import { defaultConfig } from '../../src/study/config.ts';
import { ErrorLog, launch, VIEWPORT } from './helpers.ts';

const ACTIVITIES = ['boxing', 'basketball', 'climbing', 'running'];
// Every clip is the same small WebM, as a data: URL (Playwright's request interception does not reach
// Chromium's media loader, so a routed .webm would never play).
const config = (url: string) => ({
  ...defaultConfig('crowd'), name: 'e2e crowd',
  clips: ACTIVITIES.flatMap((a) => [0, 1].map((k) => ({ id: `${a}-${k}`, activity: a, url, coolmovesSide: k ? 'right' : 'left' }))),
});

let browser: Browser, context: BrowserContext;
const log = new ErrorLog();
let webm: Buffer;

beforeAll(async () => {
  browser = await launch();
  context = await browser.newContext({ viewport: VIEWPORT, acceptDownloads: true });
  // A real one-second WebM made by the browser's own encoder (MediaRecorder on a canvas), served as every clip.
  const maker = await context.newPage();
  await maker.goto(`${inject('baseURL')}study.html`);
  const b64 = await maker.evaluate(async () => {
    const c = document.createElement('canvas'); c.width = 64; c.height = 48;
    document.body.append(c);
    const g = c.getContext('2d')!;
    // captureStream(0) + requestFrame(): one video frame per draw, even in a headless page.
    const stream = c.captureStream(0);
    const track = stream.getVideoTracks()[0] as MediaStreamTrack & { requestFrame(): void };
    const rec = new MediaRecorder(stream, { mimeType: 'video/webm;codecs=vp8' });
    const chunks: Blob[] = [];
    rec.ondataavailable = (e) => { if (e.data.size) chunks.push(e.data); };
    const stopped = new Promise((r) => { rec.onstop = r; });
    rec.start(100);
    for (let i = 0; i < 30; i++) { g.fillStyle = `hsl(${i * 12}, 70%, 50%)`; g.fillRect(0, 0, 64, 48); track.requestFrame(); await new Promise((r) => setTimeout(r, 33)); }
    rec.stop(); await stopped;
    const buf = new Uint8Array(await new Blob(chunks, { type: 'video/webm' }).arrayBuffer());
    let s = ''; for (const b of buf) s += String.fromCharCode(b);
    return btoa(s);
  });
  await maker.close();
  webm = Buffer.from(b64, 'base64');
  const body = JSON.stringify(config(`data:video/webm;base64,${webm.toString('base64')}`));
  await context.route((u) => u.pathname === '/e2e-crowd.json', (r) => r.fulfill({ contentType: 'application/json', body }));
});
afterAll(async () => { await browser?.close(); });

describe('crowd page', () => {
  it('assigns 40 workers evenly: 10 per activity, 5 per clip', async () => {
    const page = await context.newPage();
    log.watch(page, 'crowd');
    const perActivity: Record<string, number> = {}, perClip: Record<string, number> = {};
    for (let w = 0; w < 40; w++) {
      await page.goto(`${inject('baseURL')}crowd.html?config=/e2e-crowd.json&worker=${w}`);
      await page.waitForFunction(() => (window as any).__crowd?.clip);
      const c = await page.evaluate(() => (window as any).__crowd);
      perActivity[c.activity] = (perActivity[c.activity] ?? 0) + 1;
      perClip[c.clip] = (perClip[c.clip] ?? 0) + 1;
    }
    expect(Object.values(perActivity)).toEqual([10, 10, 10, 10]);
    expect(new Set(Object.values(perClip))).toEqual(new Set([5]));
    await page.close();
    expect(log.errors).toEqual([]);
  }, 120_000);

  it('questions open after the clip has played; the answers are stored and downloadable', async () => {
    const page = await context.newPage();
    log.watch(page, 'crowd worker');
    await page.goto(`${inject('baseURL')}crowd.html?config=/e2e-crowd.json&worker=41`);
    await page.waitForFunction(() => (window as any).__crowd?.step === 'clip');
    expect(await page.locator('button[data-answer]').first().isDisabled()).toBe(true);
    await page.evaluate(() => (document.getElementById('clip') as HTMLVideoElement).play());
    await page.waitForFunction(() => (window as any).__crowd?.step === 'questionnaire', null, { timeout: 20_000 });
    for (const q of ['captures', 'represents', 'upper', 'lower']) await page.click(`button[data-answer="${q}:A"]`);
    await page.click('#submit');
    await page.waitForFunction(() => (window as any).__crowd?.step === 'done');
    const code = await page.textContent('#code');
    expect(code).toMatch(/^P42-[0-9a-f]{6}$/);
    const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#save')]);
    const file = JSON.parse(readFileSync((await dl.path())!, 'utf8'));
    const answers = file.events.filter((e: any) => e.type === 'answer');
    expect(answers.map((e: any) => e.item)).toEqual(['captures', 'represents', 'upper', 'lower']);
    expect(file.config.protocol).toBe('crowd');
    await page.close();
    expect(log.errors).toEqual([]);
  }, 60_000);

  it('a page without a worker number says what it needs', async () => {
    const page = await context.newPage();
    await page.goto(`${inject('baseURL')}crowd.html?config=/e2e-crowd.json`);
    await page.waitForFunction(() => (window as any).__crowd?.error);
    expect(await page.textContent('#status')).toContain('?worker=N');
    await page.close();
  });
});
