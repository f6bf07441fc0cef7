// The page without a headset: the desktop demo (a held-out database clip replayed as the user), the
// orbit camera with the panel clickable by mouse, the debug key, and a spectator tab fed over a
// BroadcastChannel by the demo tab.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { J, POSE_FLOATS } from '../../src/engine/skeleton.ts';
import { INPUT_FLOATS } from '../../src/engine/types.ts';
import { readMotionDatabase } from '../../src/engine/motiondb.ts';
import { createEngine } from '../../src/engine/session.ts';
import { clipInputFrame } from '../../src/engine/replay.ts';
import { ErrorLog, frames, joint, launch, openPage, shot, snapshot, VIEWPORT, waitFor, dist } from './helpers.ts';

let browser: Browser, context: BrowserContext, page: Page;
const log = new ErrorLog();

beforeAll(async () => {
  browser = await launch();
  context = await browser.newContext({ viewport: VIEWPORT });
  page = await openPage(context, `${inject('baseURL')}?aa=0`, log, 'desktop');
});

afterAll(async () => { await browser?.close(); });

describe('desktop page', () => {
  it('replays a database clip as input at once: both avatars move', async () => {
    await waitFor(page, (s) => s.engine?.state === 'ready' && s.visible.coolmoves && s.state.replayClip);
    const s0 = await snapshot(page);
    expect(s0.state.mode).toBe('desktop');
    expect(s0.database).toBe('boxing');
    // boxing.cmdb holds two boxers: 02_05 is replayed, held out of the search, against 144_21's windows.
    expect(s0.state.replayClip).toBe('02_05');
    expect(s0.state.replayHeldOut).toBe(true);
    await expectMoving();
    await shot(page, 'desktop');
  });

  it('a database with several clips replays one held out of the search (clicked on the panel with the mouse)', async () => {
    await clickPanel('db:running');
    await waitFor(page, (s) => s.engine?.state === 'ready' && s.database === 'running' && s.visible.coolmoves && s.state.replayClip);
    const s = await snapshot(page);
    expect(s.state.replayHeldOut).toBe(true);
    expect(s.state.replayClip).toBe('02_03'); // the one cross-subject clip: 09_* are one subject's near-duplicates
    await expectMoving();
    await clickPanel('db:boxing');
    await waitFor(page, (s) => s.engine?.state === 'ready' && s.database === 'boxing' && s.visible.coolmoves);
  });

  it('the panel works with the mouse', async () => {
    await clickPanel('toggle:legs');
    await waitFor(page, (s) => s.settings.legs === false);
    await clickPanel('toggle:legs');
    await waitFor(page, (s) => s.settings.legs === true);
  });

  it('the debug overlay is off by default and toggles with the ` key', async () => {
    expect(await page.isVisible('#debug')).toBe(false);
    await page.keyboard.press('Backquote');
    await page.waitForFunction(() => /Hz/.test(document.getElementById('debug')?.textContent ?? ''), null, { timeout: 10_000 });
    const text = await page.textContent('#debug');
    expect(text).toMatch(/engine [\d.]+ ms · worker latency [\d.]+ ms · match [\d.]+/);
    await page.keyboard.press('Backquote');
    await page.waitForFunction(() => document.getElementById('debug')?.hidden === true);
  });

  it('credits CMU on the page', async () => {
    expect(await page.textContent('#credits')).toMatch(/mocap\.cs\.cmu\.edu.*NSF EIA-0196217/s);
  });

  it('a spectator tab shows the avatars the demo tab draws (BroadcastChannel relay)', async () => {
    const spec = await openPage(context, `${inject('baseURL')}?spectator=1&aa=0`, log, 'spectator');
    await page.bringToFront();
    await spec.waitForFunction(() => (window as any).__coolmoves.state.spectatorFrames > 10, null, { timeout: 30_000 });
    const a = await snapshot(spec);
    expect(a.state.mode).toBe('spectator');
    expect(a.visible.coolmoves).toBe(true);
    await spec.waitForFunction((n) => (window as any).__coolmoves.state.spectatorFrames > n + 5, a.state.spectatorFrames, { timeout: 30_000 });
    const b = await snapshot(spec);
    expect(dist(joint(a.poses.ik, J.rightHand), joint(b.poses.ik, J.rightHand)) + dist(joint(a.poses.coolmoves, J.hips), joint(b.poses.coolmoves, J.hips))).toBeGreaterThan(0.001);
    await shot(spec, 'spectator');
    await spec.close();
  });

  it('the engine gives bit-identical poses in Node, on the page and in the Worker', async () => {
    const frames = 40;
    const got = await page.evaluate(({ n }) => (window as any).__coolmoves.determinismProbe('motiondb/running.cmdb', 1, n), { n: frames }) as { page: number[][]; worker: number[][] };
    const db = readMotionDatabase(readFileSync(join(__dirname, '..', '..', 'public', 'motiondb', 'running.cmdb')));
    const engine = createEngine(db);
    const input = new Float64Array(INPUT_FLOATS), pose = new Float32Array(POSE_FLOATS);
    for (let f = 0; f < frames; f++) {
      clipInputFrame(db, 1, f, input);
      engine.solve(input, pose);
      expect(got.page[f], `page, frame ${f}`).toEqual(Array.from(pose));
      expect(got.worker[f], `worker, frame ${f}`).toEqual(Array.from(pose));
    }
  });

  it('had no console errors', () => {
    expect(log.errors).toEqual([]);
  });
});

async function clickPanel(id: string): Promise<void> {
  const items = await page.evaluate(() => (window as any).__coolmoves.panelItems()) as Array<{ id: string; screen: [number, number] }>;
  const it = items.find((i) => i.id === id);
  if (!it) throw new Error(`no panel item ${id}`);
  expect(it.screen[0]).toBeGreaterThan(0);
  expect(it.screen[0]).toBeLessThan(VIEWPORT.width);
  expect(it.screen[1]).toBeGreaterThan(0);
  expect(it.screen[1]).toBeLessThan(VIEWPORT.height);
  await page.mouse.click(it.screen[0], it.screen[1]);
}

/** The CoolMoves right hand moves over a few frames, and every pose is finite. */
async function expectMoving(): Promise<void> {
  const seen: number[][] = [];
  for (let i = 0; i < 6; i++) { await frames(page, 3, false); seen.push((await snapshot(page)).poses.coolmoves); }
  let moved = 0;
  for (let i = 1; i < seen.length; i++) moved = Math.max(moved, dist(joint(seen[i], J.rightHand), joint(seen[0], J.rightHand)));
  expect(moved).toBeGreaterThan(0.01);
  for (const p of seen) for (const v of p) expect(Number.isFinite(v)).toBe(true);
}
