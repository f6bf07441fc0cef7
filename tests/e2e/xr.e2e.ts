// The headset path, end to end: the real app in headless Chromium, an emulated Meta Quest 3 (IWER),
// entered through the page's own "Enter VR" button. One session is shared by the tests of this file
// (they run in order), so the suite pays for one browser start and one session start.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { J } from '../../src/engine/skeleton.ts';
import { armSpanFromWrists } from '../../src/engine/ik/calibration.ts';
import { IN_LEFT_TRACKED } from '../../src/engine/types.ts';
import {
  countPixels, dist, ErrorLog, frames, GRIP, ID, joint, launch, openInVr, pressPanelItem, setDevice, shot, snapshot,
  VIEWPORT, waitFor, wristFromRay, type Vec3,
} from './helpers.ts';

let browser: Browser, context: BrowserContext, page: Page;
const log = new ErrorLog();

beforeAll(async () => {
  browser = await launch();
  ({ context, page } = await openInVr(browser, inject('baseURL'), log, 'xr', { left: [-0.18, 1.36, -0.3], right: [0.18, 1.36, -0.3] }));
});

afterAll(async () => { await browser?.close(); });

/** Head position of the scripted trajectory at step i (a little bob and sway). */
function headAt(i: number): Vec3 { return [0.03 * Math.sin(i * 0.3), 1.6 + 0.015 * Math.sin(i * 0.6), -0.02 * Math.sin(i * 0.2)]; }

/** Punches: right jab, left jab, right uppercut, left hook; each 12 steps out and back from a guard. */
function handsAt(i: number): { left: Vec3; right: Vec3 } {
  const left: Vec3 = [-0.17, 1.36, -0.24], right: Vec3 = [0.17, 1.35, -0.22];
  const phase = Math.floor(i / 12) % 4, t = Math.sin(Math.PI * ((i % 12) / 11));
  const h = headAt(i);
  if (phase === 0) { right[0] -= 0.1 * t; right[1] += 0.06 * t; right[2] -= 0.33 * t; }
  if (phase === 1) { left[0] += 0.1 * t; left[1] += 0.07 * t; left[2] -= 0.33 * t; }
  if (phase === 2) { right[0] -= 0.08 * t; right[1] += 0.16 * t; right[2] -= 0.15 * t; }
  if (phase === 3) { left[0] += 0.25 * t; left[1] += 0.05 * t; left[2] -= 0.12 * t; }
  for (const p of [left, right]) { p[0] += h[0]; p[1] += h[1] - 1.6; p[2] += h[2]; }
  return { left, right };
}

describe('immersive-vr session (IWER Quest 3)', () => {
  it('asked for a frame rate and measures the real one; input time is the XR frame time in seconds', async () => {
    const s = await snapshot(page);
    expect(s.state.mode).toBe('xr');
    expect(s.state.targetFps).toBe(90); // Quest 3 offers 72/80/90/120; the databases are 90 Hz
    expect(s.state.sessionFps).toBe(90);
    const t = await page.evaluate(() => performance.now() / 1000);
    expect(Math.abs(s.input[0] - t)).toBeLessThan(2);
    // The measured rate is the one the page really gets (a loaded software renderer draws far below 90):
    // the app's figure is compared with the page's own count of XR frames over the same stretch.
    const real = await page.evaluate(async () => {
      const st = (window as any).__coolmoves.state, f0 = st.xrFrames, t0 = performance.now();
      await new Promise<void>((done) => { const tick = () => (st.xrFrames >= f0 + 20 ? done() : requestAnimationFrame(tick)); tick(); });
      return { hz: (st.xrFrames - f0) / ((performance.now() - t0) / 1000), app: st.fps };
    });
    expect(real.app).toBeGreaterThan(real.hz / 2);
    expect(real.app).toBeLessThan(real.hz * 2);
  });

  it('the avatars follow a punching trajectory: wrists within 5 cm of the controllers, legs move, no NaN', async () => {
    const steps = 48;
    let maxCm = 0, maxIk = 0, maxTarget = 0, maxLag = 0, sumRaw = 0, maxRaw = 0;
    const feet: number[][] = [];
    for (let i = 0; i < steps; i++) {
      const { left, right } = handsAt(i);
      await setDevice(page, { head: headAt(i), left, right, leftQ: ID, rightQ: ID });
      await frames(page, 2);
      const s = await snapshot(page);
      expect(s.visible.coolmoves).toBe(true);
      const wl = wristFromRay(GRIP.left, left, ID), wr = wristFromRay(GRIP.right, right, ID);
      // The app's wrist target is the controller pose converted by the documented offsets, then filtered.
      const u = s.wristTargets.unfiltered;
      maxTarget = Math.max(maxTarget, dist(u.left, wl), dist(u.right, wr));
      maxLag = Math.max(maxLag, dist(s.wristTargets.left, u.left), dist(s.wristTargets.right, u.right));
      const cm = s.poses.coolmoves as number[], ik = s.poses.ik as number[];
      for (const v of [...cm, ...ik]) expect(Number.isFinite(v)).toBe(true);
      maxCm = Math.max(maxCm, dist(joint(cm, J.leftHand), wl), dist(joint(cm, J.rightHand), wr));
      maxIk = Math.max(maxIk, dist(joint(ik, J.leftHand), wl), dist(joint(ik, J.rightHand), wr));
      // What the re-solve hides: the Worker's own pose answers an older frame.
      const raw = Math.max(dist(joint(s.poses.worker, J.leftHand), wl), dist(joint(s.poses.worker, J.rightHand), wr));
      sumRaw += raw; maxRaw = Math.max(maxRaw, raw);
      feet.push([...joint(cm, J.leftFoot), ...joint(cm, J.rightFoot), ...joint(cm, J.leftLowerLeg), ...joint(cm, J.rightLowerLeg)]);
      if (i === 3) await shot(page, 'xr-punch');
    }
    const range = feet[0].map((_, k) => Math.max(...feet.map((f) => f[k])) - Math.min(...feet.map((f) => f[k])));
    console.log(`punch: max wrist error CoolMoves ${(maxCm * 100).toFixed(2)} cm (Worker pose before the re-solve: ` +
      `mean ${(sumRaw / steps * 100).toFixed(1)}, max ${(maxRaw * 100).toFixed(1)} cm), IK ${(maxIk * 100).toFixed(2)} cm, ` +
      `target vs independent ${(maxTarget * 1000).toFixed(3)} mm, filter lag up to ${(maxLag * 1000).toFixed(1)} mm; ` +
      `leg joint ranges (cm) ${range.map((r) => (r * 100).toFixed(1)).join(' ')}`);
    // The conversion is exact up to the stream's float32 rounding. The input filter (src/engine/input-filter.ts)
    // then keeps the target a few mm behind a controller that jumps every two frames; how far depends on the
    // frame times the machine gives (its lag is measured on fixed times in tests/input-filter.test.ts), so here
    // it is only bounded: a filter that held on to an old position would exceed it.
    expect(maxTarget).toBeLessThan(1e-4);
    expect(maxLag).toBeLessThan(0.02);
    expect(maxCm).toBeLessThan(0.05);
    expect(maxIk).toBeLessThan(0.05);
    expect(Math.max(...range)).toBeGreaterThan(0.02); // the CoolMoves legs are not frozen
    const s = await snapshot(page);
    expect(s.state.nonFinitePoses).toBe(0);
    expect(s.rejectedPoses).toEqual({ coolmoves: 0, ik: 0 });
  });

  it('a continuous punch: the re-solve hides the Worker\'s frame of delay at the wrist', async () => {
    await setDevice(page, { head: [0, 1.6, 0], headQ: ID, left: [-0.17, 1.36, -0.24], right: [0.17, 1.35, -0.22], leftQ: ID, rightQ: ID });
    await frames(page, 4);
    // The page moves the right controller one step along a jab every animation frame (out in 20 frames, back in
    // 20: counted in frames, so a slow machine draws the same motion) and records, every frame, how far the drawn
    // wrist and the Worker's raw wrist are from that frame's wrist target.
    const r = await page.evaluate(async () => {
      const w = window as any, d = w.__iwerDevice;
      const rows: number[][] = [];
      const J_RIGHT_HAND = 12, STEPS = 40;
      const from = [0.17, 1.35, -0.22], to = [0.08, 1.42, -0.55];
      await new Promise<void>((done) => {
        let i = 0;
        const step = () => {
          const s = w.__coolmoves.snapshot();
          const t = s.wristTargets.right, cm = s.poses.coolmoves, raw = s.poses.worker;
          if (i > 1 && t && cm && raw) {
            const e = (p: number[]) => Math.hypot(p[3 * J_RIGHT_HAND] - t[0], p[3 * J_RIGHT_HAND + 1] - t[1], p[3 * J_RIGHT_HAND + 2] - t[2]);
            rows.push([e(cm), e(raw)]);
          }
          if (i === STEPS) { done(); return; }
          const u = Math.sin((Math.PI * i) / STEPS); // 0 → 1 → 0
          d.controllers.right.position.set(from[0] + u * (to[0] - from[0]), from[1] + u * (to[1] - from[1]), from[2] + u * (to[2] - from[2]));
          i++;
          requestAnimationFrame(step);
        };
        requestAnimationFrame(step);
      });
      return rows;
    });
    const drawn = r.map((x) => x[0]), raw = r.map((x) => x[1]);
    const mean = (a: number[]) => a.reduce((p, v) => p + v, 0) / a.length;
    console.log(`continuous punch over ${r.length} frames: drawn wrist error mean ${(mean(drawn) * 100).toFixed(2)} max ${(Math.max(...drawn) * 100).toFixed(2)} cm; ` +
      `Worker pose without the re-solve mean ${(mean(raw) * 100).toFixed(2)} max ${(Math.max(...raw) * 100).toFixed(2)} cm`);
    expect(r.length).toBeGreaterThan(10);
    expect(Math.max(...drawn)).toBeLessThan(0.05);
    // Whether the Worker's pose lags at all depends on the machine: with shared memory it often answers within
    // the frame (a clean-clone run saw 0.00 cm on every frame; another, 3.9 cm at the jab's fastest). Where it
    // lagged (its wrist over 2 mm from the target), the drawn wrist is nearer the target on every such frame;
    // nowhere is it further on average.
    const lagged = r.filter(([, w]) => w > 0.002);
    console.log(`continuous punch: the Worker's pose lagged on ${lagged.length} of ${r.length} frames`);
    for (const [d, w] of lagged) expect(d).toBeLessThan(w);
    expect(mean(drawn)).toBeLessThanOrEqual(mean(raw) + 1e-4);
  });

  it('the in-headset panel switches the activity by controller ray + trigger', async () => {
    await setDevice(page, { head: [0, 1.6, 0], headQ: ID });
    await pressPanelItem(page, 'db:basketball');
    await waitFor(page, (s) => s.engine.state === 'ready' && s.engine.database === 'basketball');
    let s = await snapshot(page);
    expect(s.settings.database).toBe('basketball');
    expect(s.attribution).toBe('');
    // A Bandai-Namco style: its CC BY-NC licence line is shown.
    await pressPanelItem(page, 'family:walk');
    await waitFor(page, (s) => s.engine.state === 'ready' && s.engine.database === 'walk-normal');
    s = await snapshot(page);
    expect(s.attribution).toMatch(/CC BY-NC 4\.0/);
    await pressPanelItem(page, 'db:walk-happy');
    await waitFor(page, (s) => s.engine.state === 'ready' && s.engine.database === 'walk-happy');
    // The strength slider and the height calibration ("stand straight and press": eyes + 0.1 m).
    await pressPanelItem(page, 'slider:strength', 0.27);
    expect((await snapshot(page)).settings.strength).toBeCloseTo(0.25, 5);
    await pressPanelItem(page, 'slider:strength', 0.995);
    expect((await snapshot(page)).settings.strength).toBe(1);
    await setDevice(page, { head: [0, 1.62, 0] });
    await frames(page, 2);
    await pressPanelItem(page, 'calibrate');
    expect((await snapshot(page)).settings.height).toBeCloseTo(1.72, 5);
    await setDevice(page, { head: [0, 1.6, 0] });
    await frames(page, 2); // the app must have seen the new head height before the press
    await pressPanelItem(page, 'calibrate');
    expect((await snapshot(page)).settings.height).toBeCloseTo(1.7, 5);
    // The press arms the T-pose detector: arms held out level and still give the arm span.
    expect((await snapshot(page)).settings.armSpan).toBe(0);
    await setDevice(page, { left: [-0.78, 1.38, -0.05], leftQ: ID, right: [0.78, 1.38, -0.05], rightQ: ID });
    await waitFor(page, (s) => s.settings.armSpan > 0, 30_000);
    s = await snapshot(page);
    const [lx, ly, lz] = s.wristTargets.left, [rx, ry, rz] = s.wristTargets.right;
    expect(s.settings.armSpan).toBeCloseTo(armSpanFromWrists(Math.hypot(lx - rx, ly - ry, lz - rz), 1.7), 3);
    expect(s.state.messages.join('\n')).toMatch(/calibrated arm span/);
    await setDevice(page, { headQ: [0, -0.38, 0, 0.925] }); // look at the panel, for the picture
    await frames(page, 3);
    await shot(page, 'xr-panel');
    await setDevice(page, { headQ: ID });
    await pressPanelItem(page, 'db:boxing');
    await waitFor(page, (s) => s.engine.state === 'ready' && s.engine.database === 'boxing' && s.visible.coolmoves);
    s = await snapshot(page);
    expect(s.attribution).toBe('');
  });

  it('the mirror shows the avatar in both eyes, and not when it is off', async () => {
    const pose = { head: [0, 1.6, 0] as Vec3, headQ: ID, left: [-0.2, 1.0, -0.1] as Vec3, right: [0.2, 1.0, -0.1] as Vec3, leftQ: ID, rightQ: ID };
    await setDevice(page, pose);
    await frames(page, 6);
    await waitFor(page, (s) => s.visible.coolmoves && s.mirror);
    const rects = await page.evaluate(() => (window as any).__coolmoves.mirrorRects());
    expect(rects).toHaveLength(2);
    expect(rects[0].x1).toBeLessThanOrEqual(VIEWPORT.width / 2 + 0.5);
    expect(rects[1].x0).toBeGreaterThanOrEqual(VIEWPORT.width / 2 - 0.5);
    const on = await countPixels(page, await shot(page, 'xr-mirror-on'), rects, 'blue');

    await pressPanelItem(page, 'toggle:mirror');
    await setDevice(page, pose);
    await frames(page, 6);
    expect((await snapshot(page)).mirror).toBe(false);
    const off = await countPixels(page, await shot(page, 'xr-mirror-off'), rects, 'blue');
    console.log(`mirror: blue pixels in the glass, left/right eye: on ${on.join('/')}, off ${off.join('/')}`);
    expect(on[0]).toBeGreaterThan(80);
    expect(on[1]).toBeGreaterThan(80);
    expect(off[0]).toBeLessThan(Math.max(10, on[0] / 10));
    expect(off[1]).toBeLessThan(Math.max(10, on[1] / 10));

    await pressPanelItem(page, 'toggle:mirror');
    await waitFor(page, (s) => s.mirror === true);
  });

  it('losing one controller degrades that arm (tracked flag 0) without freezing or flying off', async () => {
    await setDevice(page, { head: [0, 1.6, 0], headQ: ID, left: [-0.18, 1.36, -0.3], right: [0.18, 1.36, -0.3], leftQ: ID, rightQ: ID });
    await frames(page, 4);
    await page.evaluate(() => { (window as any).__iwerDevice.controllers.left.connected = false; });
    await frames(page, 4);
    const hands: Vec3[] = [];
    for (let i = 0; i < 8; i++) {
      const right: Vec3 = [0.18 - 0.02 * i, 1.36 + 0.01 * i, -0.3 - 0.02 * i];
      await setDevice(page, { right });
      await frames(page, 2);
      const s = await snapshot(page);
      expect(s.input[IN_LEFT_TRACKED]).toBe(0);
      expect(s.wristTargets.left).toBeNull();
      const head = joint(s.poses.ik, J.head);
      for (const pose of [s.poses.coolmoves, s.poses.ik] as number[][]) {
        for (const v of pose) expect(Number.isFinite(v)).toBe(true);
        const lh = joint(pose, J.leftHand);
        expect(dist(lh, head)).toBeLessThan(1.0); // not flying off
        expect(lh[1]).toBeGreaterThan(0.5);
      }
      // The other arm still follows its controller.
      expect(dist(joint(s.poses.coolmoves, J.rightHand), wristFromRay(GRIP.right, right, ID))).toBeLessThan(0.05);
      hands.push(joint(s.poses.ik, J.leftHand));
    }
    // The lost arm settles (a relaxed pose) rather than jittering: its path is hardly longer than the way
    // from where it was to where it settles (how far it has got depends on the frame rate, so that isn't bound).
    let path = 0;
    for (let i = 1; i < hands.length; i++) path += dist(hands[i], hands[i - 1]);
    expect(path).toBeLessThan(dist(hands[hands.length - 1], hands[0]) + 0.05);
    expect(path).toBeLessThan(0.6);
    // Tracking comes back: the arm returns to the controller.
    await page.evaluate(() => { (window as any).__iwerDevice.controllers.left.connected = true; });
    const left: Vec3 = [-0.2, 1.4, -0.35];
    await setDevice(page, { left, leftQ: ID });
    await frames(page, 20);
    const s = await snapshot(page);
    expect(s.input[IN_LEFT_TRACKED]).toBe(1);
    expect(dist(joint(s.poses.coolmoves, J.leftHand), wristFromRay(GRIP.left, left, ID))).toBeLessThan(0.05);
    expect(dist(joint(s.poses.ik, J.leftHand), wristFromRay(GRIP.left, left, ID))).toBeLessThan(0.05);
  });

  it('hand tracking: wrists from the wrist joints, a pinch selects on the panel', async () => {
    await page.evaluate(() => { (window as any).__iwerDevice.primaryInputMode = 'hand'; });
    await frames(page, 6);
    let s = await snapshot(page);
    expect(s.wristTargets.left).not.toBeNull();
    expect(s.wristTargets.right).not.toBeNull();
    const legs = s.settings.legs;
    await pressPanelItem(page, 'toggle:legs', 0.5, 'hand');
    s = await snapshot(page);
    expect(s.settings.legs).toBe(!legs);
    await pressPanelItem(page, 'toggle:legs', 0.5, 'hand');
    expect((await snapshot(page)).settings.legs).toBe(legs);
    for (const v of [...s.poses.coolmoves, ...s.poses.ik]) expect(Number.isFinite(v)).toBe(true);
    await page.evaluate(() => { (window as any).__iwerDevice.primaryInputMode = 'controller'; });
    await setDevice(page, { left: [-0.18, 1.36, -0.3], right: [0.18, 1.36, -0.3], leftQ: ID, rightQ: ID });
    await frames(page, 6);
    s = await snapshot(page);
    expect(dist(s.wristTargets.right, wristFromRay(GRIP.right, [0.18, 1.36, -0.3], ID))).toBeLessThan(1e-3);
  });

  it('a crashed Worker: the IK avatar keeps moving, a message shows, the Worker comes back', async () => {
    const before = (await snapshot(page)).engine.restarts;
    await log.expecting(/crash requested by test hook|Uncaught Error/, async () => {
      await page.evaluate(() => (window as any).__coolmoves.crashWorker());
      await waitFor(page, (s, n) => s.engine.restarts > n && s.state.messages.some((m: string) => /worker crashed/.test(m)), 15_000, before);
      await ikKeepsMoving();
      await waitFor(page, (s) => s.engine.state === 'ready' && s.engine.database === 'boxing' && s.visible.coolmoves);
    });
    const s = await snapshot(page);
    expect(s.engine.restarts).toBe(before + 1);
    await coolMovesMoving();
  });

  it('a killed (silent) Worker is noticed, the IK avatar carries on alone, the Worker comes back', async () => {
    const before = (await snapshot(page)).engine.restarts;
    await page.evaluate(() => (window as any).__coolmoves.killWorker());
    // The CoolMoves pose goes stale: only the IK avatar is drawn, and it keeps following the hands.
    await waitFor(page, (s) => !s.visible.coolmoves && s.visible.ik, 10_000);
    await ikKeepsMoving();
    await waitFor(page, (s, n) => s.engine.restarts > n && s.state.messages.some((m: string) => /stopped answering/.test(m)), 15_000, before);
    await shot(page, 'xr-worker-restarting');
    await waitFor(page, (s) => s.engine.state === 'ready' && s.visible.coolmoves, 20_000);
    await coolMovesMoving();
  });

  it('a database that fails to load (404, then corrupt bytes) leaves the IK avatar, says so, and recovers', async () => {
    let mode: '404' | 'corrupt' | 'pass' = '404';
    await context.route('**/running.cmdb', (route) => {
      if (mode === '404') return route.fulfill({ status: 404, body: 'not found' });
      if (mode === 'corrupt') return route.fulfill({ status: 200, contentType: 'application/octet-stream', body: Buffer.alloc(4096, 7) });
      return route.continue();
    });
    await log.expecting(/404|Failed to load resource|did not load|running\.cmdb/, async () => {
      await pressPanelItem(page, 'db:running');
      await waitFor(page, (s) => s.engine.state === 'error' && /running did not load/.test(s.state.message), 15_000);
      let s = await snapshot(page);
      expect(s.visible.coolmoves).toBe(false);
      expect(s.visible.ik).toBe(true);
      expect(s.panelStatus.join(' ')).toMatch(/did not load/);
      await ikKeepsMoving();
      await shot(page, 'xr-load-failed');
      // The app retries by itself; the next answer is corrupt bytes: a different, named error.
      mode = 'corrupt';
      await waitFor(page, (s) => s.engine.state === 'error' && /bad-magic|truncated|checksum|bad-/.test(s.state.message), 20_000);
      s = await snapshot(page);
      expect(s.visible.ik).toBe(true);
      // Then the server is fine again and the retry succeeds.
      mode = 'pass';
      await waitFor(page, (s) => s.engine.state === 'ready' && s.engine.database === 'running' && s.visible.coolmoves, 30_000);
    });
    await context.unroute('**/running.cmdb');
    const s = await snapshot(page);
    expect(s.state.message).toBe('');
  });

  it('the emulator\'s keyboard driver walks the headset and throws a jab', async () => {
    const before = await page.evaluate(() => { const d = (window as any).__iwerDevice; return [d.position.z, d.controllers.right.position.z]; });
    await page.keyboard.down('KeyW');
    await frames(page, 8);
    await page.keyboard.up('KeyW');
    const after = await page.evaluate(() => (window as any).__iwerDevice.position.z);
    expect(after).toBeLessThan(before[0] - 0.02); // walked forward (−Z)
    await page.keyboard.press('KeyK');
    let reach = 0;
    for (let i = 0; i < 6; i++) {
      await frames(page, 1);
      const z = await page.evaluate(() => (window as any).__iwerDevice.controllers.right.position.z);
      reach = Math.max(reach, before[1] - z);
    }
    expect(reach).toBeGreaterThan(0.1);
    await setDevice(page, { head: [0, 1.6, 0], headQ: ID, left: [-0.18, 1.36, -0.3], right: [0.18, 1.36, -0.3], leftQ: ID, rightQ: ID });
  });

  it('Esc leaves VR: back to the desktop page, the demo runs again', async () => {
    await page.keyboard.press('Escape');
    await waitFor(page, (s) => s.state.mode === 'desktop');
    const f = (await snapshot(page)).state.xrFrames;
    await frames(page, 10, false);
    const s = await snapshot(page);
    expect(s.state.xrFrames).toBe(f);
    expect(s.state.replayClip).not.toBeNull();
    await waitFor(page, (s) => s.visible.coolmoves);
    expect(await page.textContent('#enter-vr')).toBe('Enter VR');
  });

  it('had no console errors', () => {
    expect(log.errors).toEqual([]);
  });
});

/** The IK avatar's right wrist follows the controller through two different positions. */
async function ikKeepsMoving(): Promise<void> {
  for (const right of [[0.15, 1.3, -0.35], [0.05, 1.45, -0.45]] as Vec3[]) {
    await setDevice(page, { right, rightQ: ID });
    await frames(page, 3);
    const s = await snapshot(page);
    expect(s.visible.ik).toBe(true);
    expect(dist(joint(s.poses.ik, J.rightHand), wristFromRay(GRIP.right, right, ID))).toBeLessThan(0.05);
  }
}

/** New CoolMoves poses keep arriving. */
async function coolMovesMoving(): Promise<void> {
  const a = (await snapshot(page)).latest.seq;
  await frames(page, 5);
  const s = await snapshot(page);
  expect(s.latest.seq).toBeGreaterThan(a);
  expect(s.visible.coolmoves).toBe(true);
}
