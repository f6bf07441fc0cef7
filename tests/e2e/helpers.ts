// Shared pieces of the browser suite: launching Debian's Chromium, collecting console errors, driving
// IWER's emulated Quest 3 and reading the app's test hooks (window.__coolmoves), all frame-counted.
import { chromium, type Browser, type BrowserContext, type Page } from 'playwright-core';
import { mkdirSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { metaQuest3 } from 'iwer';
import { GRIP_TO_WRIST } from '../../src/app/xr-input.ts';

export const ROOT = resolve(import.meta.dirname, '..', '..');
export const SHOTS = join(ROOT, 'test-results', 'e2e');
export const VIEWPORT = { width: 640, height: 360 } as const;

export type Vec3 = [number, number, number];
export type Quat = [number, number, number, number];

export async function launch(): Promise<Browser> {
  return chromium.launch({
    executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync', '--disable-default-apps',
      '--disable-extensions', '--autoplay-policy=no-user-gesture-required'],
  });
}

/** Console errors and uncaught page errors, with a switch for the ones a test provokes on purpose. */
export class ErrorLog {
  readonly errors: string[] = [];
  private readonly allowed: RegExp[] = [];
  watch(page: Page, name: string): void {
    page.on('console', (m) => { if (m.type() === 'error') this.add(`${name} console: ${m.text()} ${m.location()?.url ?? ''}`); });
    page.on('pageerror', (e) => this.add(`${name} pageerror: ${e.message}`));
    page.on('worker', (w) => w.on('console', (m) => { if (m.type() === 'error') this.add(`${name} worker console: ${m.text()}`); }));
  }
  /** Errors matching `re` are expected while `fn` runs (a provoked 404, a provoked worker crash). */
  async expecting<T>(re: RegExp, fn: () => Promise<T>): Promise<T> {
    this.allowed.push(re);
    try { return await fn(); } finally { this.allowed.splice(this.allowed.indexOf(re), 1); }
  }
  private add(text: string): void {
    if (this.allowed.some((re) => re.test(text))) return;
    this.errors.push(text);
  }
}

export async function openPage(context: BrowserContext, url: string, log: ErrorLog, name: string): Promise<Page> {
  const page = await context.newPage();
  log.watch(page, name);
  await page.goto(url);
  await page.waitForFunction(() => (window as any).__coolmoves?.state?.ready === true, null, { timeout: 30_000 });
  return page;
}

/** Waits until `n` more frames (XR frames in a session, else render frames) have been drawn. */
export async function frames(page: Page, n: number, xr = true): Promise<void> {
  const key = xr ? 'xrFrames' : 'frames';
  const target = (await page.evaluate((key) => (window as any).__coolmoves.state[key], key)) + n;
  await page.waitForFunction(({ key, target }) => (window as any).__coolmoves.state[key] >= target, { key, target }, { timeout: 30_000, polling: 'raf' });
}

/**
 * Waits until `fn(snapshot, arg)` is truthy in the page. `fn` is sent as source text, so it may use
 * only its parameters (pass outside values through `arg`).
 */
export async function waitFor<A>(page: Page, fn: (s: any, arg: A) => unknown, timeout = 30_000, arg?: A): Promise<void> {
  await page.waitForFunction(({ src, arg }) => (0, eval)(`(${src})`)((window as any).__coolmoves.snapshot(), arg),
    { src: fn.toString(), arg }, { timeout, polling: 100 });
}

export type Snapshot = any;
export const snapshot = (page: Page): Promise<Snapshot> => page.evaluate(() => (window as any).__coolmoves.snapshot());

export async function shot(page: Page, name: string): Promise<Buffer> {
  mkdirSync(SHOTS, { recursive: true });
  const png = await page.screenshot();
  writeFileSync(join(SHOTS, `${name}.png`), png);
  return png;
}

// ---- the emulated device ----

export interface DevicePose { head?: Vec3; headQ?: Quat; left?: Vec3; leftQ?: Quat; right?: Vec3; rightQ?: Quat }

export async function setDevice(page: Page, p: DevicePose): Promise<void> {
  await page.evaluate((p) => {
    const d = (window as any).__iwerDevice;
    if (p.head) d.position.set(...p.head);
    if (p.headQ) d.quaternion.set(...p.headQ);
    if (p.left) d.controllers.left.position.set(...p.left);
    if (p.leftQ) d.controllers.left.quaternion.set(...p.leftQ);
    if (p.right) d.controllers.right.position.set(...p.right);
    if (p.rightQ) d.controllers.right.quaternion.set(...p.rightQ);
  }, p);
}

export async function enterVr(page: Page): Promise<void> {
  await page.click('#enter-vr');
  await page.waitForFunction(() => (window as any).__coolmoves.state.mode === 'xr' && (window as any).__coolmoves.state.xrFrames > 5, null, { timeout: 30_000 });
}

/** The identity orientation: every emulated device looking down −Z. */
export const ID: Quat = [0, 0, 0, 1];

/** The emulated Quest 3 controllers' grip offsets (column-major 4×4, target ray → grip), for wristFromRay. */
const LAYOUT = metaQuest3.controllerConfig!.layout;
export const GRIP = { left: Array.from(LAYOUT.left!.gripOffsetMatrix!), right: Array.from(LAYOUT.right!.gripOffsetMatrix!) };

/**
 * The start of most headset tests: the app opened in a new context of `browser` (`query` after `?emulate=1&aa=0`),
 * the engine ready on `database`, VR entered through the page's button, the emulated user standing with the
 * eyes at `head` (1.6 m by default), looking down −Z, the controllers at `left` and `right`, and five XR frames
 * drawn that way.
 */
export async function openInVr(
  browser: Browser, baseURL: string, log: ErrorLog, name: string,
  at: { left: Vec3; right: Vec3; head?: Vec3; query?: string; database?: string },
): Promise<{ context: BrowserContext; page: Page }> {
  const context = await browser.newContext({ viewport: VIEWPORT });
  const page = await openPage(context, `${baseURL}?emulate=1&aa=0${at.query ?? ''}`, log, name);
  await waitFor(page, (s, db) => s.engine?.state === 'ready' && s.database === db, 30_000, at.database ?? 'boxing');
  await enterVr(page);
  await setDevice(page, { head: at.head ?? [0, 1.6, 0], headQ: ID, left: at.left, leftQ: ID, right: at.right, rightQ: ID });
  await frames(page, 5);
  return { context, page };
}

/** Quaternion (x, y, z, w) turning −Z onto the direction from → to (yaw, then pitch; no roll). */
export function lookAt(from: Vec3, to: Vec3): Quat {
  const d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
  const n = Math.hypot(d[0], d[1], d[2]);
  const yaw = Math.atan2(-d[0] / n, -d[2] / n), pitch = Math.asin(d[1] / n);
  const cy = Math.cos(yaw / 2), sy = Math.sin(yaw / 2), cp = Math.cos(pitch / 2), sp = Math.sin(pitch / 2);
  return [cy * sp, sy * cp, -sy * sp, cy * cp];
}

export function rotate(q: Quat, v: Vec3): Vec3 {
  const [x, y, z, w] = q;
  const tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
  return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)];
}

export function mulQ(a: Quat, b: Quat): Quat {
  return [
    a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
    a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
    a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
    a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
  ];
}

/**
 * The wrist target a controller's target-ray pose implies, computed independently of the app: IWER's
 * Quest Touch Plus grip offset (target ray → grip, from IWER's own device config) and then the app's
 * documented grip → wrist offset.
 */
export function wristFromRay(gripOffset: number[], pos: Vec3, q: Quat): Vec3 {
  // gripOffset: column-major 4×4; translation in elements 12–14.
  const t: Vec3 = [gripOffset[12], gripOffset[13], gripOffset[14]];
  const m = gripOffset;
  // grip rotation applied to GRIP_TO_WRIST, in the ray frame
  const g = GRIP_TO_WRIST;
  const inRay: Vec3 = [
    t[0] + m[0] * g[0] + m[4] * g[1] + m[8] * g[2],
    t[1] + m[1] * g[0] + m[5] * g[1] + m[9] * g[2],
    t[2] + m[2] * g[0] + m[6] * g[1] + m[10] * g[2],
  ];
  const w = rotate(q, inRay);
  return [pos[0] + w[0], pos[1] + w[1], pos[2] + w[2]];
}

export const dist = (a: ArrayLike<number>, b: ArrayLike<number>): number => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
export const joint = (pose: number[], j: number): Vec3 => [pose[3 * j], pose[3 * j + 1], pose[3 * j + 2]];

/**
 * Aims the right controller's (or tracked hand's) ray at a panel item from a point in front of it and
 * presses the trigger or pinches (IWER fires `select` when the value goes from 0 to pressed at a frame
 * start; for hands the pinch is the select action, as on a Quest).
 */
export async function pressPanelItem(page: Page, id: string, u = 0.5, input: 'controller' | 'hand' = 'controller'): Promise<void> {
  const target = await page.evaluate(({ id, u }) => (window as any).__coolmoves.panelPoint(id, u), { id, u }) as Vec3 | null;
  if (!target) throw new Error(`panel item ${id} not found`);
  const from: Vec3 = [0.3, 1.3, -0.15];
  const q = lookAt(from, target);
  await page.evaluate(({ from, q, input }) => {
    const d = (window as any).__iwerDevice, t = input === 'hand' ? d.hands.right : d.controllers.right;
    t.position.set(...from); t.quaternion.set(...q);
  }, { from, q, input });
  await page.waitForFunction((id) => (window as any).__coolmoves.snapshot().hover.right === id, id, { timeout: 10_000, polling: 'raf' });
  const press = (v: number) => page.evaluate(({ v, input }) => {
    const d = (window as any).__iwerDevice;
    if (input === 'hand') d.hands.right.updatePinchValue(v); else d.controllers.right.updateButtonValue('trigger', v);
  }, { v, input });
  await press(1);
  await frames(page, 2);
  await press(0);
  await frames(page, 2);
}

/**
 * Counts pixels of a colour class (the CoolMoves avatar's blue, the ladder's green) inside rectangles of a PNG, decoding it in the browser (no PNG
 * library needed in Node). Returns one count per rectangle.
 */
export async function countPixels(page: Page, png: Buffer, rects: Array<{ x0: number; y0: number; x1: number; y1: number }>, kind: 'blue' | 'green'): Promise<number[]> {
  return page.evaluate(async ({ b64, rects, kind }) => {
    const img = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
    const c = new OffscreenCanvas(img.width, img.height);
    const ctx = c.getContext('2d')!;
    ctx.drawImage(img, 0, 0);
    const data = ctx.getImageData(0, 0, img.width, img.height).data;
    const sx = img.width / window.innerWidth, sy = img.height / window.innerHeight;
    return rects.map((r) => {
      let n = 0;
      for (let y = Math.floor(r.y0 * sy); y < Math.ceil(r.y1 * sy); y++) {
        for (let x = Math.floor(r.x0 * sx); x < Math.ceil(r.x1 * sx); x++) {
          const i = 4 * (y * img.width + x), R = data[i], G = data[i + 1], B = data[i + 2];
          if (kind === 'blue' && B > 110 && B > R + 50 && B > G + 25) n++;
          else if (kind === 'green' && G > 90 && G > R + 40 && G > B + 30) n++; // the climbing ladder (LADDER_COLOR)
        }
      }
      return n;
    });
  }, { b64: png.toString('base64'), rects, kind });
}
