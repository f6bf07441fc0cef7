// Bodies: the mannequin by default, the skeleton one click away, VRM avatars (the shipped sample from the
// panel, a user's file through the picker, ?vrm=URL from another origin), bad files refused with the old
// avatar kept; then in an IWER session: the VRM in the mirror in both eyes, its wrists on the controllers'
// wrist targets, its head out of the direct view and in the mirror. Screenshots of the three kinds go to
// docs/img/.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { copyFileSync, readFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { createServer } from 'node:http';
import type { AddressInfo } from 'node:net';
import {
  ErrorLog, GRIP, ID, ROOT, SHOTS, VIEWPORT, dist, enterVr, frames, launch, openPage, pressPanelItem, setDevice, shot,
  snapshot, waitFor, wristFromRay, type Vec3,
} from './helpers.ts';

const COOL_LOOPS = join(ROOT, 'tests', 'fixtures', 'avatars', 'cool_loops.vrm');

let browser: Browser, context: BrowserContext, page: Page;
const log = new ErrorLog();
const body = (p: Page) => p.evaluate(() => (window as any).__coolmoves.body());

/** Pixels that differ (any channel by > 24) between two screenshots inside each rectangle. */
async function changed(p: Page, a: Buffer, b: Buffer, rects: Array<{ x0: number; y0: number; x1: number; y1: number }>): Promise<number[]> {
  return p.evaluate(async ({ a, b, rects }) => {
    const decode = async (b64: string) => {
      const img = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
      const c = new OffscreenCanvas(img.width, img.height), ctx = c.getContext('2d')!;
      ctx.drawImage(img, 0, 0);
      return { w: img.width, h: img.height, d: ctx.getImageData(0, 0, img.width, img.height).data };
    };
    const A = await decode(a), B = await decode(b);
    const sx = A.w / window.innerWidth, sy = A.h / window.innerHeight;
    return rects.map((r) => {
      let n = 0;
      for (let y = Math.floor(r.y0 * sy); y < Math.ceil(r.y1 * sy); y++) {
        for (let x = Math.floor(r.x0 * sx); x < Math.ceil(r.x1 * sx); x++) {
          const i = 4 * (y * A.w + x);
          if (Math.abs(A.d[i] - B.d[i]) > 24 || Math.abs(A.d[i + 1] - B.d[i + 1]) > 24 || Math.abs(A.d[i + 2] - B.d[i + 2]) > 24) n++;
        }
      }
      return n;
    });
  }, { a: a.toString('base64'), b: b.toString('base64'), rects });
}

async function clickPanel(p: Page, id: string): Promise<void> {
  const items = await p.evaluate(() => (window as any).__coolmoves.panelItems());
  const it = items.find((i: any) => i.id === id);
  if (!it) throw new Error(`no panel item ${id}`);
  const vp = p.viewportSize()!;
  if (!(it.screen[0] > 0 && it.screen[0] < vp.width && it.screen[1] > 0 && it.screen[1] < vp.height)) throw new Error(`panel item ${id} is off screen at ${it.screen}`);
  // The mouse must really be over the item (an item laid out below the canvas's edge would not be).
  await p.mouse.move(it.screen[0], it.screen[1]);
  await p.waitForFunction((id) => (window as any).__coolmoves.snapshot().hover.mouse === id, id, { timeout: 10_000 });
  await p.mouse.click(it.screen[0], it.screen[1]);
}

/** The screenshots in docs/img/ come from this suite: UPDATE_DOCS_IMG=1 npm run test:e2e refreshes them. */
function docShot(name: string, file: string): void {
  if (process.env.UPDATE_DOCS_IMG !== '1') return;
  mkdirSync(join(ROOT, 'docs', 'img'), { recursive: true });
  copyFileSync(join(SHOTS, `${name}.png`), join(ROOT, 'docs', 'img', file));
}

beforeAll(async () => {
  browser = await launch();
  // Taller than the suite's default: the whole panel, down to its Body row, must be on screen.
  context = await browser.newContext({ viewport: { width: VIEWPORT.width, height: 720 } });
});

afterAll(async () => { await browser?.close(); });

describe('bodies on the desktop page', () => {
  beforeAll(async () => {
    page = await openPage(context, `${inject('baseURL')}?aa=0`, log, 'bodies');
    await waitFor(page, (s) => s.engine?.state === 'ready' && s.visible.coolmoves);
  });

  it('shows the mannequin by default, the skeleton one click away', async () => {
    let b = await body(page);
    expect(b.kind).toBe('body');
    expect(b.mannequin.cm.visible).toBe(true);
    await frames(page, 10, false);
    await shot(page, 'body-mannequin'); docShot('body-mannequin', 'body-mannequin.png');
    await clickPanel(page, 'body:skeleton');
    await page.waitForFunction(() => (window as any).__coolmoves.body().drawn === 'skeleton');
    await frames(page, 3, false);
    b = await body(page);
    expect(b.mannequin.cm.visible).toBe(false);
    await frames(page, 10, false);
    await shot(page, 'body-skeleton'); docShot('body-skeleton', 'body-skeleton.png');
  });

  it('loads the sample VRM from the panel, with its CC BY credit on the page', async () => {
    await clickPanel(page, 'body:vrm');
    await page.waitForFunction(() => (window as any).__coolmoves.body().drawn === 'vrm', null, { timeout: 60_000 });
    await frames(page, 3, false);
    const b = await body(page);
    expect(b.current.name).toBe('Low-Poly Godette');
    expect(b.current.version).toBe('0');
    expect(b.vrm.cm.visible).toBe(true);
    expect(b.credit).toMatch(/Low-Poly Godette.*SirRichard94.*Lyuma.*CC BY 3\.0/);
    expect(await page.textContent('#credits')).toMatch(/CC BY 3\.0/);
    await frames(page, 10, false);
    await shot(page, 'body-vrm'); docShot('body-vrm', 'body-vrm.png');
  });

  it('a corrupt .vrm and a glTF without a humanoid give messages and keep the avatar', async () => {
    const bytes = readFileSync(COOL_LOOPS);
    const corrupt = Buffer.concat([bytes.subarray(0, 20), Buffer.alloc(4000, 7)]);
    const gltf = Buffer.from(JSON.stringify({ asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ name: 'cube' }] }));
    for (const [name, buffer, code] of [['broken.vrm', corrupt, 'parse'], ['plain.gltf', gltf, 'no-humanoid']] as const) {
      const before = (await body(page)).log.length;
      await log.expecting(/./, async () => {
        await page.setInputFiles('#vrm-file', { name, mimeType: 'application/octet-stream', buffer });
        await page.waitForFunction((n) => (window as any).__coolmoves.body().log.length > n, before, { timeout: 30_000 });
      });
      const b = await body(page);
      const last = b.log[b.log.length - 1];
      console.log(`${name}: ${last.code}: ${last.message}`);
      expect(last.ok).toBe(false);
      expect(last.code).toBe(code);
      expect(b.current.name).toBe('Low-Poly Godette'); // the previous avatar stays
      expect(b.drawn).toBe('vrm');
      const s = await snapshot(page);
      expect(s.state.message).toContain(name);
      expect(s.state.message).toContain('The previous avatar stays');
    }
  });

  it('loads a user VRM from the file picker (cool_loops: VRM 0.x, no toes, odd proportions) and keeps it for the next visit', async () => {
    await page.setInputFiles('#vrm-file', COOL_LOOPS);
    await page.waitForFunction(() => (window as any).__coolmoves.body().current?.name === 'cool_loops.vrm', null, { timeout: 60_000 });
    const b = await body(page);
    expect(b.credit).toBe(''); // CC0: no credit needed, and the sample's is gone
    // Its legs are 67% of its height (a person's 53%): stretched to the calibrated leg length.
    expect(b.vrm.cm.legStretch).toBeLessThan(0.9);
    await frames(page, 5, false);
    // The next visit restores it from IndexedDB.
    const again = await openPage(context, `${inject('baseURL')}?aa=0`, log, 'bodies-again');
    await again.waitForFunction(() => (window as any).__coolmoves.body().current?.source === 'stored', null, { timeout: 60_000 });
    expect((await body(again)).current.name).toBe('cool_loops.vrm');
    await again.close();
  });

  it('a .vrm dropped on the page loads', async () => {
    await page.evaluate(async () => {
      const bytes = await (await fetch('avatars/Godette_vrm_v4.vrm')).arrayBuffer();
      const dt = new DataTransfer();
      dt.items.add(new File([bytes], 'dropped.vrm', { type: 'model/gltf-binary' }));
      document.body.dispatchEvent(new DragEvent('dragover', { dataTransfer: dt, bubbles: true, cancelable: true }));
      document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    });
    await page.waitForFunction(() => (window as any).__coolmoves.body().current?.name === 'dropped.vrm', null, { timeout: 60_000 });
    const b = await body(page);
    expect(b.current.source).toBe('file');
    expect(b.drawn).toBe('vrm');
  });

  it('?vrm=URL loads from another origin when the server allows it (CORS), and says why when it does not', async () => {
    // A real second origin: a small HTTP server on another port, with and without CORS headers.
    const bytes = readFileSync(COOL_LOOPS);
    const server = createServer((req, res) => {
      const open = (req.url ?? '').startsWith('/open/');
      res.writeHead(200, { 'content-type': 'model/gltf-binary', ...(open ? { 'access-control-allow-origin': '*' } : {}) });
      res.end(bytes);
    });
    await new Promise<void>((ok) => server.listen(0, '127.0.0.1', () => ok()));
    const port = (server.address() as AddressInfo).port;
    const other = `http://localhost:${port}`; // localhost ≠ 127.0.0.1: another origin
    try {
      const p = await context.newPage();
      log.watch(p, 'vrm-url');
      await p.goto(`${inject('baseURL')}?aa=0&vrm=${encodeURIComponent(`${other}/open/cool_loops.vrm`)}`);
      await p.waitForFunction(() => (window as any).__coolmoves?.body?.()?.log?.length > 0, null, { timeout: 60_000 });
      let b = await body(p);
      expect(b.log[0]).toMatchObject({ ok: true });
      expect(b.current.source).toBe('url');
      await log.expecting(/CORS|Access-Control|Failed to load resource|net::|Failed to fetch/i, async () => {
        await p.goto(`${inject('baseURL')}?aa=0&vrm=${encodeURIComponent(`${other}/closed/x.vrm`)}`);
        await p.waitForFunction(() => (window as any).__coolmoves?.body?.()?.log?.length > 0, null, { timeout: 60_000 });
      });
      b = await body(p);
      console.log(`closed server: ${JSON.stringify(b.log)}`);
      expect(b.log[0].code).toBe('cross-origin');
      expect(b.log[0].message).toMatch(/Access-Control-Allow-Origin/);
      await p.close();
    } finally {
      server.close();
    }
  });
});

describe('a VRM in the headset (IWER Quest 3)', () => {
  let xr: Page;
  beforeAll(async () => {
    xr = await openPage(context, `${inject('baseURL')}?emulate=1&aa=0`, log, 'bodies-xr');
    await waitFor(xr, (s) => s.engine?.state === 'ready' && s.database === 'boxing');
    await enterVr(xr);
    await setDevice(xr, { head: [0, 1.6, 0], headQ: ID, left: [-0.2, 1.25, -0.25], leftQ: ID, right: [0.2, 1.25, -0.25], rightQ: ID });
    await frames(xr, 5);
  });

  it('the sample VRM: in the mirror in both eyes, wrists on the wrist targets, head only in the mirror', async () => {
    await pressPanelItem(xr, 'avatars:coolmoves');
    await pressPanelItem(xr, 'body:skeleton');
    const pose = { head: [0, 1.6, 0] as Vec3, headQ: ID, left: [-0.22, 1.2, -0.28] as Vec3, right: [0.22, 1.2, -0.28] as Vec3, leftQ: ID, rightQ: ID };
    await setDevice(xr, pose);
    await frames(xr, 8);
    const rects = await xr.evaluate(() => (window as any).__coolmoves.mirrorRects());
    const skeleton = await shot(xr, 'xr-body-skeleton');
    // The page restored the last user VRM (cool_loops, kept by the picker test): load the sample instead.
    await pressPanelItem(xr, 'body:sample');
    await xr.waitForFunction(() => { const b = (window as any).__coolmoves.body(); return b.drawn === 'vrm' && b.current?.source === 'sample'; }, null, { timeout: 60_000 });
    await setDevice(xr, pose);
    await frames(xr, 20);
    const vrmShot = await shot(xr, 'xr-body-vrm');
    docShot('xr-body-vrm', 'xr-body-vrm.png');
    const diff = await changed(xr, skeleton, vrmShot, rects);
    console.log(`mirror glass pixels changed skeleton → VRM, left/right eye: ${diff.join('/')}`);
    expect(diff[0]).toBeGreaterThan(150);
    expect(diff[1]).toBeGreaterThan(150);

    const s = await snapshot(xr), b = await body(xr);
    const targets = {
      left: wristFromRay(GRIP.left, pose.left, ID), right: wristFromRay(GRIP.right, pose.right, ID),
    };
    const w = b.vrm.cm.wrists as number[];
    const dl = dist(w.slice(0, 3), s.wristTargets.left), dr = dist(w.slice(3, 6), s.wristTargets.right);
    console.log(`VRM wrists vs wrist targets: left ${(dl * 100).toFixed(2)} cm, right ${(dr * 100).toFixed(2)} cm (targets from IWER's grip offset: ${(dist(s.wristTargets.left, targets.left) * 100).toFixed(2)} cm apart)`);
    expect(dist(s.wristTargets.left, targets.left)).toBeLessThan(0.005);
    expect(dl).toBeLessThan(0.03);
    expect(dr).toBeLessThan(0.03);
    // First person: three-vrm's headless copy in the direct view, the full meshes only in the mirror.
    const fp = b.vrm.cm.firstPerson;
    console.log(`first person: ${JSON.stringify(fp)}`);
    expect(fp.thirdPersonShown).toBe(0);
    expect(fp.firstPersonShown).toBeGreaterThan(0);
    expect(fp.mirrorCopies).toBeGreaterThan(0);
    console.log(`body update (CPU) per frame, both avatars: ${b.timing.updateMs.toFixed(3)} ms (${b.timing.kind})`);
  });

  it('per-frame cost of each kind, both avatars and their mirror copies, next to the engine\'s frame', async () => {
    await pressPanelItem(xr, 'avatars:both');
    const rows: string[] = [];
    for (const kind of ['skeleton', 'body', 'vrm'] as const) {
      await pressPanelItem(xr, `body:${kind}`);
      await setDevice(xr, { head: [0, 1.6, 0], headQ: ID, left: [-0.22, 1.2, -0.28], leftQ: ID, right: [0.22, 1.2, -0.28], rightQ: ID });
      await xr.waitForFunction((k) => (window as any).__coolmoves.body().drawn === k, kind, { timeout: 60_000 });
      await waitFor(xr, (s) => s.visible.coolmoves && s.visible.ik, 60_000);
      await frames(xr, 60); // the smoothed timings settle (time constant 20 frames)
      const b = await body(xr), s = await snapshot(xr);
      expect(b.drawn).toBe(kind);
      rows.push(`${kind.padEnd(8)} body update ${b.timing.updateMs.toFixed(3)} ms · skeleton updates ${b.timing.skinning.ms.toFixed(3)} ms (${b.timing.skinning.skeletons} skeletons) · render ${b.timing.renderMs.toFixed(2)} ms · engine (Worker) ${s.latest?.engineMs?.toFixed(3)} ms · ${s.state.fps.toFixed(1)} fps`);
    }
    console.log(`per frame, IWER Quest 3 stereo 640×360, SwiftShader, both avatars + mirror copies:\n${rows.join('\n')}`);
  }, 300_000);

  it('the mannequin hides its head in the direct view only', async () => {
    await pressPanelItem(xr, 'body:body');
    await frames(xr, 5);
    const b = await body(xr);
    expect(b.drawn).toBe('body');
    expect(b.mannequin.cm.headHidden).toBe(true);
  });

  it('no console errors', () => { expect(log.errors).toEqual([]); });
});
