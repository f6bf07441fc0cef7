// Climbing in the headset, end to end (IWER Quest 3, the page's own "Enter VR"): climbing chosen from
// the in-headset panel puts the ladder in front of the user, in both eyes and in the mirror, and while the
// emulated hands take turns reaching up and pulling down, the CoolMoves avatar lifts its feet off the
// floor rung by rung (the IK avatar keeps its feet down).
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { J } from '../../src/engine/skeleton.ts';
import { IN_HEAD_POS } from '../../src/engine/types.ts';
import {
  countPixels, ErrorLog, frames, ID, joint, launch, openInVr, openPage, pressPanelItem, setDevice, shot, snapshot,
  VIEWPORT, waitFor, type Vec3,
} from './helpers.ts';

const HEAD: Vec3 = [0, 1.6, 0];
let browser: Browser, context: BrowserContext, page: Page;
const log = new ErrorLog();

beforeAll(async () => {
  browser = await launch();
  ({ context, page } = await openInVr(browser, inject('baseURL'), log, 'climbing', { head: HEAD, left: [-0.2, 1.0, -0.1], right: [0.2, 1.0, -0.1] }));
});

afterAll(async () => {
  await browser?.close();
  expect(log.errors).toEqual([]);
});

/**
 * Hands taking turns as the climbers' do (head-relative, measured in climbing.cmdb on the ladder: wrists
 * 0.45 to 0.13 m below the head, 0.15–0.3 m in front): one reaches up to the next rung while the other
 * holds low, then they swap.
 */
function handsAt(i: number, period = 24): { left: Vec3; right: Vec3 } {
  const s = Math.sin((2 * Math.PI * i) / period); // +1: left up, right down
  const y = (v: number) => HEAD[1] - 0.3 + 0.15 * v; // 1.15 … 1.45 m
  const z = (v: number) => HEAD[2] - 0.22 - 0.08 * Math.max(0, v);
  return { left: [-0.15, y(s), z(s)], right: [0.15, y(-s), z(-s)] };
}

describe('climbing (IWER Quest 3)', () => {
  it('chosen from the panel: the ladder stands in front of the user, in both eyes and in the mirror', async () => {
    const before = await countPixels(page, await shot(page, 'xr-climb-before'), halves(), 'green');
    await pressPanelItem(page, 'db:climbing');
    await waitFor(page, (s) => s.engine.state === 'ready' && s.engine.database === 'climbing' && s.visible.coolmoves && s.ladder?.placement);
    await setDevice(page, { head: HEAD, headQ: ID, ...handsAt(0) });
    await frames(page, 6);
    const s = await snapshot(page);
    expect(s.settings.database).toBe('climbing');
    // In front of the head, towards the mirror, at the climbers' distance scaled to the user's height.
    const { placement, spec } = s.ladder;
    const head = s.input.slice(IN_HEAD_POS, IN_HEAD_POS + 3); // the head joint the app derives from the eyes (IN_HEAD_POS)
    expect(placement.x).toBeCloseTo(head[0], 3);
    expect(head[2] - placement.z).toBeCloseTo(spec.distance * (s.settings.height / spec.referenceHeight), 3);
    expect(spec.spacing).toBeGreaterThanOrEqual(0.25);
    expect(spec.spacing).toBeLessThanOrEqual(0.3);

    const png = await shot(page, 'xr-climb-ladder');
    const eyes = await countPixels(page, png, halves(), 'green');
    const rects = await page.evaluate(() => (window as any).__coolmoves.mirrorRects());
    const inMirror = await countPixels(page, png, rects, 'green');
    await pressPanelItem(page, 'toggle:mirror');
    await setDevice(page, { head: HEAD, headQ: ID, ...handsAt(0) });
    await frames(page, 6);
    expect((await snapshot(page)).mirror).toBe(false);
    const noMirror = await countPixels(page, await shot(page, 'xr-climb-no-mirror'), rects, 'green');
    await pressPanelItem(page, 'toggle:mirror');
    await waitFor(page, (s) => s.mirror === true);
    console.log(`ladder: green pixels per eye before ${before.join('/')}, with the ladder ${eyes.join('/')}; ` +
      `in the glass with the mirror on ${inMirror.join('/')}, off ${noMirror.join('/')}`);
    for (const e of [0, 1]) {
      expect(before[e]).toBeLessThan(20); // nothing green in the room before climbing
      expect(eyes[e]).toBeGreaterThan(1500);
      // The reflection adds the mirrored ladder behind the glass (the real one stands in front of it either way).
      expect(inMirror[e] - noMirror[e]).toBeGreaterThan(150);
    }
  });

  it('hands alternating up and down: the CoolMoves avatar\'s feet leave the floor, the IK avatar\'s stay down', async () => {
    const steps = 72;
    const lift = { cm: [0, 0], ik: [0, 0] };
    let base: { cm: number[]; ik: number[] } | null = null;
    const cmFeet: number[][] = [];
    await waitFor(page, (s) => s.engine.database === 'climbing' && s.visible.coolmoves);
    for (let i = 0; i < steps; i++) {
      await setDevice(page, { head: HEAD, headQ: ID, ...handsAt(i), leftQ: ID, rightQ: ID });
      await frames(page, 2);
      const s = await snapshot(page);
      const cm = s.poses.coolmoves as number[], ik = s.poses.ik as number[];
      expect(cm, `step ${i}: the CoolMoves avatar is shown`).not.toBeNull();
      for (const v of [...cm, ...ik]) expect(Number.isFinite(v)).toBe(true);
      const feet = (p: number[]) => [J.leftFoot, J.rightFoot].map((j) => joint(p, j)[1]);
      if (i < 12) continue; // the first half period: the match settles in
      const f = { cm: feet(cm), ik: feet(ik) };
      cmFeet.push(f.cm);
      base ??= { cm: [Infinity, Infinity], ik: [Infinity, Infinity] };
      for (const k of ['cm', 'ik'] as const) for (const side of [0, 1]) {
        base[k][side] = Math.min(base[k][side], f[k][side]);
        lift[k][side] = Math.max(lift[k][side], f[k][side] - base[k][side]);
      }
      if (i === 40) await shot(page, 'xr-climbing');
    }
    console.log(`climbing: ankle lift over its lowest (cm) CoolMoves L ${(lift.cm[0] * 100).toFixed(1)} R ${(lift.cm[1] * 100).toFixed(1)}, ` +
      `IK L ${(lift.ik[0] * 100).toFixed(1)} R ${(lift.ik[1] * 100).toFixed(1)}; lowest ankle height CoolMoves ` +
      `${base!.cm.map((v) => (v * 100).toFixed(1)).join('/')} cm`);
    // Off the floor: each ankle rises well past the contact labels' 4.5 cm (ingest/contacts.py), and in
    // turn: frames with the left foot up and the right one down, and frames the other way round.
    expect(Math.min(...lift.cm)).toBeGreaterThan(0.07);
    const up = (v: number, side: number) => v - base!.cm[side];
    expect(cmFeet.some(([l, r]) => up(l, 0) > 0.06 && up(r, 1) < 0.03)).toBe(true);
    expect(cmFeet.some(([l, r]) => up(r, 1) > 0.06 && up(l, 0) < 0.03)).toBe(true);
    expect(Math.max(...lift.ik)).toBeLessThan(0.02);
    const s = await snapshot(page);
    expect(s.state.nonFinitePoses).toBe(0);
  });
});

/** The two eyes' halves of the viewport (left eye first), CSS pixels. */
function halves() {
  const w = VIEWPORT.width, h = VIEWPORT.height;
  return [{ x0: 0, y0: 0, x1: w / 2, y1: h }, { x0: w / 2, y0: 0, x1: w, y1: h }];
}

describe('climbing on the desktop page', () => {
  it('replays one climber held out against the other\'s data, on the ladder that climber stood on', async () => {
    const desk = await openPage(context, `${inject('baseURL')}?db=climbing&aa=0`, log, 'climbing-desktop');
    await waitFor(desk, (s) => s.engine?.state === 'ready' && s.database === 'climbing' && s.state.replayClip && s.ladder?.placement);
    const s = await snapshot(desk);
    expect(s.state.replayClip).toBe('143_37'); // against 14_34's windows: the other climber
    expect(s.state.replayHeldOut).toBe(true);
    // The replayed clip's own ladder (its own lean and rungs), not the user's.
    expect(s.ladder.shape.lean).toBeCloseTo(0.394, 2);
    expect(s.ladder.shape.firstRung).toBeCloseTo(0.264, 2);
    const [w, h] = [VIEWPORT.width, VIEWPORT.height];
    const [green] = await countPixels(desk, await shot(desk, 'desktop-climbing'), [{ x0: 0, y0: 0, x1: w, y1: h }], 'green');
    console.log(`desktop climbing: ${green} ladder pixels`);
    expect(green).toBeGreaterThan(500);
    await desk.close();
  });
});
