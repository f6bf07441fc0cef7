// The spectator relay end to end, on the real serving path (the e2e preview server mounts the relay as
// every server of the app does): an IWER headset page and a spectator page in two separate browser
// contexts (no shared BroadcastChannel), joined through the relay by the room code the headset's panel
// shows; then the relay is killed and restarted mid-session.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, Page } from 'playwright-core';
import { J } from '../../src/engine/skeleton.ts';
import { dist, enterVr, ErrorLog, frames, joint, launch, openPage, setDevice, shot, snapshot, VIEWPORT, waitFor, type Quat } from './helpers.ts';

const ID: Quat = [0, 0, 0, 1];
let browser: Browser, headset: Page, spectator: Page, code: string;
const log = new ErrorLog();

beforeAll(async () => {
  browser = await launch();
  headset = await openPage(await browser.newContext({ viewport: VIEWPORT }), `${inject('baseURL')}?emulate=1&aa=0`, log, 'headset');
  await waitFor(headset, (s) => s.engine?.state === 'ready' && s.database === 'boxing');
  await enterVr(headset);
  await setDevice(headset, { head: [0, 1.6, 0], headQ: ID, left: [-0.18, 1.36, -0.3], leftQ: ID, right: [0.2, 1.4, -0.35], rightQ: ID });
  await waitFor(headset, (s) => s.relay?.state === 'open' && !!s.relay.room);
  code = (await snapshot(headset)).relay.room;
});

afterAll(async () => { await browser?.close(); });

/** Right wrists of both pages' CoolMoves avatars once both have settled. */
async function wrists(): Promise<{ head: number[]; spec: number[]; distance: number }> {
  await frames(headset, 30);
  await spectator.waitForFunction((n) => (window as any).__coolmoves.state.spectatorFrames > n + 30, (await snapshot(spectator)).state.spectatorFrames, { timeout: 30_000 });
  const [h, s] = [await snapshot(headset), await snapshot(spectator)];
  const head = joint(h.poses.coolmoves, J.rightHand), spec = joint(s.poses.coolmoves, J.rightHand);
  return { head, spec, distance: dist(head, spec) };
}

describe('relay: a headset watched from another browser context', () => {
  it('the headset panel shows the room code', async () => {
    expect(code).toMatch(/^[A-Z2-9]{4}$/);
    expect((await snapshot(headset)).panelStatus.join(' ')).toContain(`?spectator=${code}`);
  });

  it('a spectator joins by the code and draws the headset\'s CoolMoves pose (wrist within 5 cm at steady state)', async () => {
    spectator = await openPage(await browser.newContext({ viewport: VIEWPORT }), `${inject('baseURL')}?spectator=${code}&aa=0`, log, 'spectator');
    await waitFor(spectator, (s) => s.state.spectatorFrames > 20 && s.visible.coolmoves, 30_000);
    await waitFor(headset, (s) => s.relay.spectators === 1);
    const w = await wrists();
    console.log(`relay: spectator's CoolMoves right wrist ${(w.distance * 100).toFixed(2)} cm from the headset's`);
    expect(w.distance).toBeLessThan(0.05);
    const s = await snapshot(spectator);
    expect(s.state.mode).toBe('spectator');
    expect(s.spectator.activity).toBe('boxing');
    expect(s.spectator.latencyMs).toBeGreaterThanOrEqual(0);
    expect(s.spectator.latencyMs).toBeLessThan(1000);
    expect(s.spectator.fps).toBeGreaterThan(0);
    expect(await spectator.textContent('#spectator-hud')).toMatch(new RegExp(`room ${code}[\\s\\S]*activity boxing[\\s\\S]*delivery latency [\\d.]+ ms`));
    console.log(`relay: spectator receives ${s.spectator.fps.toFixed(1)} fps, median delivery latency ${s.spectator.latencyMs.toFixed(1)} ms, drawn ${s.spectator.behindMs.toFixed(0)} ms behind`);
    await shot(spectator, 'relay-spectator');
  });

  it('?spectator=1 lists the live room with its activity, linking to ?spectator=CODE', async () => {
    const lobby = await openPage(await browser.newContext({ viewport: VIEWPORT }), `${inject('baseURL')}?spectator=1&aa=0`, log, 'lobby');
    await lobby.waitForSelector(`#room-list a[href="?spectator=${code}"]`, { timeout: 30_000 });
    expect(await lobby.textContent(`#room-list a[href="?spectator=${code}"]`)).toMatch(new RegExp(`${code} · boxing · 1 watching`));
    await lobby.context().close();
  });

  it('the participant\'s view puts the spectator\'s camera at the headset\'s eyes', async () => {
    await spectator.click('#participant-view');
    await waitFor(spectator, (s) => s.spectator.participantView === true);
    await frames(spectator, 5, false);
    // IWER's viewer pose is the device position (between the eyes): [0, 1.6, 0].
    expect(dist((await snapshot(spectator)).spectator.camera, [0, 1.6, 0])).toBeLessThan(0.01);
    await shot(spectator, 'relay-participant-view');
    await spectator.click('#participant-view');
    await waitFor(spectator, (s) => s.spectator.participantView === false);
  });

  it('the relay is killed and restarted mid-session: both reconnect, the headset\'s frame loop never stops', async () => {
    const before = await snapshot(headset), specBefore = await snapshot(spectator);
    await log.expecting(/WebSocket|503|ERR_CONNECTION|Failed to load resource/, async () => {
      const r = await fetch(new URL(`relay/_test/restart?downMs=4000`, inject('baseURL')), { method: 'POST' });
      expect(r.ok).toBe(true);
      // While the relay is down the headset keeps drawing, frame after frame.
      await waitFor(headset, (s) => s.relay.state !== 'open', 10_000);
      const down = await snapshot(headset);
      await waitFor(headset, (s, n) => s.relay.state === 'open' && s.relay.reconnects > n && s.relay.spectators === 1, 30_000, before.relay.reconnects);
      const up = await snapshot(headset);
      console.log(`relay down: the headset drew ${up.state.xrFrames - down.state.xrFrames} XR frames while disconnected (${up.relay.reconnects} reconnect(s))`);
      expect(up.state.xrFrames).toBeGreaterThan(down.state.xrFrames + 5);
      await waitFor(spectator, (s, n) => s.spectator.relay.state === 'open' && s.spectator.relay.reconnects > n, 30_000, specBefore.spectator.relay.reconnects);
    });
    const after = await snapshot(headset);
    expect(after.relay.room).toBe(code); // the headset reclaimed its code from the restarted relay
    const w = await wrists();
    console.log(`relay after restart: wrist ${(w.distance * 100).toFixed(2)} cm; headset reconnects ${after.relay.reconnects}`);
    expect(w.distance).toBeLessThan(0.05);
  });

  it('had no console errors', () => {
    expect(log.errors).toEqual([]);
  });
});
