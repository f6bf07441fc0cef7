// Recording, replay, the offline re-run and the video, end to end: a recording made in an IWER headset
// session through the panel's Record button; the page reloaded and the recording replayed to the very
// poses that were on screen (bit for bit); the re-run of its solver trace in Node equal to what the
// Worker and the IK answered; export and import through the recordings list; a tab killed mid-recording
// losing at most a second; and `npm run video` writing a WebM that parses and decodes with the expected
// number of frames.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { inject } from 'vitest';
import { decodeRecording, REC } from '../../src/recording/container.ts';
import { buildTimeline } from '../../src/recording/timeline.ts';
import { clipFrameCount } from '../../src/video/sample.ts';
import { evaluateRecording } from '../../eval/recording.ts';
import { parseWebm } from '../helpers/webm.ts';
import { ErrorLog, frames, ID, launch, openInVr, openPage, pressPanelItem, ROOT, setDevice, SHOTS, snapshot, VIEWPORT, waitFor, type Vec3 } from './helpers.ts';

const tmp = mkdtempSync(join(tmpdir(), 'coolmoves-rec-e2e-'));
let browser: Browser;
const log = new ErrorLog();
let recordingFile = '';

beforeAll(async () => { browser = await launch(); });
afterAll(async () => { await browser?.close(); rmSync(tmp, { recursive: true, force: true }); });

const hook = <T>(page: Page, fn: string, ...args: unknown[]): Promise<T> =>
  page.evaluate(({ fn, args }) => (window as any).__coolmoves.recording[fn](...args), { fn, args }) as Promise<T>;

function handsAt(i: number): { head: Vec3; left: Vec3; right: Vec3 } {
  const t = Math.sin(Math.PI * ((i % 10) / 9)), phase = Math.floor(i / 10) % 2;
  const head: Vec3 = [0.02 * Math.sin(i * 0.3), 1.6, 0];
  return {
    head,
    left: [-0.17 + head[0], 1.36, -0.24 - (phase === 1 ? 0.3 * t : 0)],
    right: [0.17 + head[0], 1.35, -0.22 - (phase === 0 ? 0.3 * t : 0)],
  };
}

describe('recording in the headset, replay, re-run', () => {
  let context: BrowserContext, page: Page;
  const seen: Array<{ time: number; cm: number[] | null; ik: number[] }> = [];
  let id = '';

  it('records a session through the panel button', async () => {
    ({ context, page } = await openInVr(browser, inject('baseURL'), log, 'rec-xr', { left: [-0.18, 1.36, -0.3], right: [0.18, 1.36, -0.3] }));
    await pressPanelItem(page, 'rec:toggle');
    await page.waitForFunction(() => ((window as any).__coolmoves.recording.status()?.frames ?? 0) > 3, null, { timeout: 20_000 });
    for (let i = 0; i < 24; i++) {
      const p = handsAt(i);
      await setDevice(page, { head: p.head, left: p.left, right: p.right, leftQ: ID, rightQ: ID });
      await frames(page, 2);
      const s = await snapshot(page);
      seen.push({ time: s.input[0], cm: s.poses.coolmoves, ik: s.poses.ik });
    }
    expect(seen.filter((s) => s.cm).length).toBeGreaterThan(16);
    await pressPanelItem(page, 'rec:toggle');
    await page.waitForFunction(() => (window as any).__coolmoves.recording.status() === null, null, { timeout: 20_000 });
    await hook(page, 'stopped');
    const list = await hook<any[]>(page, 'list');
    expect(list.length).toBe(1);
    id = list[0].id;
    expect(list[0].finished).toBe(true);
    expect(list[0].source).toBe('xr');
    expect(list[0].activity).toBe('boxing');
    expect(list[0].frames).toBeGreaterThan(48);
    const bytes = Buffer.from(await hook<string>(page, 'exportBase64', id), 'base64');
    recordingFile = join(tmp, 'headset.cmrec');
    writeFileSync(recordingFile, bytes);
    mkdirSync(SHOTS, { recursive: true });
    writeFileSync(join(SHOTS, 'headset.cmrec'), bytes); // kept for a look: npm run eval -- --recording test-results/e2e/headset.cmrec
    const file = decodeRecording(new Uint8Array(bytes));
    const kinds = new Map<number, number>();
    for (const r of file.records) kinds.set(r.kind, (kinds.get(r.kind) ?? 0) + 1);
    console.log(`recording: ${bytes.length} bytes, ${file.meta.duration.toFixed(2)} s, records by kind ${JSON.stringify(Object.fromEntries(kinds))}`);
    expect(kinds.get(REC.streamFrame)).toBe(list[0].frames);
    expect(kinds.get(REC.engineFrame)).toBeGreaterThan(24);
    expect(kinds.get(REC.enginePose)).toBeGreaterThan(24);
  }, 240_000);

  it('after a reload, the replay shows the very poses that were on screen (bit-identical)', async () => {
    await page.goto(`${inject('baseURL')}?replay=${encodeURIComponent(id)}&aa=0`);
    await page.waitForFunction(() => (window as any).__coolmoves?.state?.ready === true, null, { timeout: 30_000 });
    await waitFor(page, (s) => s.replay?.frames > 0);
    let compared = 0, withCm = 0;
    for (const s of seen.filter((_, k) => k % 3 === 0)) {
      const i = await hook<number>(page, 'findInputTime', s.time);
      expect(i, `a recorded frame with input time ${s.time}`).toBeGreaterThanOrEqual(0);
      await hook(page, 'seekFrame', i);
      await frames(page, 2, false);
      const r = await snapshot(page);
      expect(r.replay.index).toBe(i);
      expect(r.poses.ik).toEqual(s.ik);
      expect(r.poses.coolmoves).toEqual(s.cm);
      compared++; if (s.cm) withCm++;
    }
    console.log(`replay: ${compared} on-screen poses compared, ${withCm} with CoolMoves, all bit-identical`);
    // The desktop's Render video: one second of the replay, encoded in this page.
    const t0 = (await snapshot(page)).replay.start + 1;
    const clip = parseWebm(new Uint8Array(Buffer.from(await hook<string>(page, 'renderVideo', { fps: 30, coolmovesSide: 'left', labels: true, from: t0, to: t0 + 1 }), 'base64')));
    expect(clip.blocks.length).toBe(30);
    expect(clip.codec).toBe('V_VP9');
    // Play/pause and speed from the bar.
    await page.click('#replay-play');
    await page.selectOption('#replay-speed', '2');
    const before = (await snapshot(page)).replay.position;
    await frames(page, 10, false);
    const after = await snapshot(page);
    expect(after.replay.playing).toBe(true);
    expect(after.replay.speed).toBe(2);
    expect(after.replay.position).not.toBe(before);
  }, 240_000);

  it('eval --recording re-computes the recorded poses exactly (determinism zero)', () => {
    const r = evaluateRecording(recordingFile, { motiondb: join(ROOT, 'public', 'motiondb') });
    console.log(`eval --recording: CoolMoves ${JSON.stringify(r.coolmoves.recordedVsRecomputed)}, IK ${JSON.stringify(r.ik.recordedVsRecomputed)}; jitter ${r.coolmoves.jitter.toFixed(0)} / ${r.ik.jitter.toFixed(0)} m/s³, hand ${r.coolmoves.handErrorMeanCm.toFixed(2)} / ${r.ik.handErrorMeanCm.toFixed(2)} cm`);
    expect(r.coolmoves.recordedVsRecomputed.compared).toBeGreaterThan(24);
    expect(r.coolmoves.recordedVsRecomputed.differing).toBe(0);
    expect(r.ik.recordedVsRecomputed.compared).toBeGreaterThan(48);
    expect(r.ik.recordedVsRecomputed.differing).toBe(0);
    const other = evaluateRecording(recordingFile, { motiondb: join(ROOT, 'public', 'motiondb'), params: { strength: 0.2 } });
    expect(other.coolmoves.recordedVsRecomputed.differing).toBeGreaterThan(0);
  });

  it('exports and imports through the recordings list, renames and deletes', async () => {
    await page.goto(`${inject('baseURL')}?aa=0`);
    await page.waitForFunction(() => (window as any).__coolmoves?.state?.ready === true, null, { timeout: 30_000 });
    await page.click('#recordings-link');
    await page.waitForSelector(`#recordings tr[data-id="${id}"]`);
    const [download] = await Promise.all([page.waitForEvent('download'), page.click(`#recordings tr[data-id="${id}"] .rec-export`)]);
    const exported = join(tmp, 'exported.cmrec');
    await download.saveAs(exported);
    expect(readFileSync(exported).equals(readFileSync(recordingFile))).toBe(true);
    await page.setInputFiles('#recordings-import', exported);
    await page.waitForFunction(() => document.querySelectorAll('#recordings tbody tr').length === 2);
    const rows = await hook<any[]>(page, 'list');
    const imported = rows.find((r) => r.id !== id)!;
    const again = Buffer.from(await hook<string>(page, 'exportBase64', imported.id), 'base64');
    expect(again.equals(readFileSync(recordingFile))).toBe(true);
    page.once('dialog', (d) => void d.accept('renamed take'));
    await page.click(`#recordings tr[data-id="${imported.id}"] .rec-rename`);
    await page.waitForFunction((rid) => document.querySelector(`#recordings tr[data-id="${rid}"] .rec-name`)?.textContent === 'renamed take', imported.id);
    page.once('dialog', (d) => void d.accept());
    await page.click(`#recordings tr[data-id="${imported.id}"] .rec-delete`);
    await page.waitForFunction(() => document.querySelectorAll('#recordings tbody tr').length === 1);
    // A file that is not a recording is refused with a message, and nothing is stored.
    const junk = join(tmp, 'junk.cmrec');
    writeFileSync(junk, 'not a recording');
    await page.setInputFiles('#recordings-import', junk);
    await page.waitForFunction(() => /not a recording/.test(document.querySelector('#recordings p')?.textContent ?? ''));
    expect((await hook<any[]>(page, 'list')).length).toBe(1);
    await context.close();
  }, 120_000);
});

describe('a tab killed while recording', () => {
  it('loses at most one second of frames', async () => {
    const context = await browser.newContext({ viewport: VIEWPORT });
    const page = await openPage(context, `${inject('baseURL')}?aa=0`, log, 'rec-kill');
    await waitFor(page, (s) => s.engine?.state === 'ready');
    await hook(page, 'toggle');
    console.log('killed tab: recording started');
    // Enough frames for several commits (frame counts, not time: the machine may be slow).
    await page.waitForFunction(() => { const s = (window as any).__coolmoves.recording.status(); return !!s && s.frames >= 30 && s.committed >= 3; }, null, { timeout: 120_000, polling: 100 });
    // Read what the page has recorded and crash its renderer in the same breath.
    const cdp = await context.newCDPSession(page);
    const live = await hook<{ id: string; frames: number; seconds: number }>(page, 'status');
    console.log(`killed tab: live ${JSON.stringify(live)}`);
    await log.expecting(/Target crashed|crash/i, () => Promise.race([cdp.send('Page.crash').catch(() => undefined), new Promise((r) => setTimeout(r, 3000))]));
    console.log('killed tab: crashed');
    const reader = await openPage(context, `${inject('baseURL')}?aa=0`, log, 'rec-kill-reader');
    const row = (await hook<any[]>(reader, 'list')).find((r) => r.id === live.id);
    expect(row).toBeTruthy();
    expect(row.finished).toBe(false);
    const file = decodeRecording(new Uint8Array(Buffer.from(await hook<string>(reader, 'exportBase64', live.id), 'base64')));
    const tl = buildTimeline(file.records);
    const lostSeconds = live.seconds - tl.end, lostFrames = live.frames - tl.frames.length;
    console.log(`killed tab: recorded ${live.frames} frames / ${live.seconds.toFixed(3)} s before the crash, stored ${tl.frames.length} / ${tl.end.toFixed(3)} s: lost ${lostFrames} frames, ${lostSeconds.toFixed(3)} s`);
    expect(tl.frames.length).toBeGreaterThan(20);
    expect(lostSeconds).toBeLessThanOrEqual(1);
    expect(lostSeconds).toBeGreaterThanOrEqual(0);
    await context.close();
  }, 240_000);
});

describe('the spectator page records what it is sent', () => {
  it('its Record button stores the frames; the re-run refuses a recording without a solver trace', async () => {
    const context = await browser.newContext({ viewport: VIEWPORT });
    const driver = await openPage(context, `${inject('baseURL')}?aa=0`, log, 'rec-driver');
    await waitFor(driver, (s) => s.engine?.state === 'ready');
    const spectator = await openPage(context, `${inject('baseURL')}?spectator=1&aa=0`, log, 'rec-spectator');
    await spectator.waitForFunction(() => (window as any).__coolmoves.state.spectatorFrames > 3, null, { timeout: 60_000 });
    await spectator.click('#record');
    await spectator.waitForFunction(() => ((window as any).__coolmoves.recording.status()?.frames ?? 0) >= 10, null, { timeout: 60_000 });
    await spectator.click('#record');
    await hook(spectator, 'stopped');
    const rows = await hook<any[]>(spectator, 'list');
    expect(rows.length).toBe(1);
    expect(rows[0].source).toBe('spectator');
    expect(rows[0].frames).toBeGreaterThanOrEqual(10);
    const file = join(tmp, 'spectator.cmrec');
    writeFileSync(file, Buffer.from(await hook<string>(spectator, 'exportBase64', rows[0].id), 'base64'));
    const rec = decodeRecording(new Uint8Array(readFileSync(file)));
    expect(rec.records.filter((r) => r.kind === REC.streamFrame).length).toBe(rows[0].frames);
    expect(() => evaluateRecording(file, { motiondb: join(ROOT, 'public', 'motiondb') })).toThrow(/no solver trace/);
    await context.close();
  }, 240_000);
});

describe('npm run video', () => {
  it('writes a WebM from the headset recording that parses and decodes with the expected frame count', async () => {
    expect(recordingFile).not.toBe('');
    const out = join(tmp, 'clip.webm');
    const tl = buildTimeline(decodeRecording(new Uint8Array(readFileSync(recordingFile))).records);
    // Three seconds from a second in: the range options, and a test that does not take minutes.
    const from = tl.start + 1, to = Math.min(tl.end, from + 3);
    const r = spawnSync(process.execPath, [join(ROOT, 'scripts', 'video.mjs'), recordingFile, '--out', out, '--fps', '30', '--from', String(from), '--to', String(to), '--labels', 'A,B', '--coolmoves', 'right', '--size', '320x180'],
      { cwd: ROOT, encoding: 'utf8', timeout: 240_000 });
    console.log(r.stdout.trim(), r.stderr.trim());
    expect(r.status).toBe(0);
    const expected = clipFrameCount(from, to, 30);
    expect(expected).toBeGreaterThanOrEqual(60);
    const webm = parseWebm(new Uint8Array(readFileSync(out)));
    expect(webm.codec).toBe('V_VP9');
    expect([webm.width, webm.height]).toEqual([320, 180]);
    expect(webm.blocks.length).toBe(expected);
    expect(webm.blocks[0].key).toBe(true);
    webm.blocks.forEach((b, k) => expect(Math.abs(b.timeMs - (k * 1000) / 30)).toBeLessThanOrEqual(1));
    // Decode every frame with the browser's own VP9 decoder.
    const context = await browser.newContext({ viewport: VIEWPORT });
    const page = await context.newPage();
    await page.goto(`${inject('baseURL')}video.html`);
    const decoded = await page.evaluate(async (blocks) => {
      let n = 0, err = '';
      const dec = new VideoDecoder({ output: (f) => { n++; f.close(); }, error: (e) => { err = e.message; } });
      dec.configure({ codec: 'vp09.00.10.08', codedWidth: 320, codedHeight: 180 });
      for (const b of blocks) dec.decode(new EncodedVideoChunk({ type: b.key ? 'key' : 'delta', timestamp: Math.round(b.timeMs * 1000), data: Uint8Array.from(atob(b.b64), (c) => c.charCodeAt(0)) }));
      await dec.flush();
      return { n, err };
    }, webm.blocks.map((b) => ({ key: b.key, timeMs: b.timeMs, b64: Buffer.from(b.data).toString('base64') })));
    expect(decoded.err).toBe('');
    expect(decoded.n).toBe(expected);
    console.log(`video: ${expected} frames expected, ${webm.blocks.length} blocks in the WebM, ${decoded.n} decoded by VideoDecoder (VP9)`);
    await context.close();
  }, 240_000);
});

describe('no console errors', () => {
  it('none', () => { expect(log.errors).toEqual([]); });
});
