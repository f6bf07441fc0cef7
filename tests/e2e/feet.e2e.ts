// Planted feet in the headset (engine/foot-lock.ts): the real app, an emulated Quest 3 (IWER), the
// walk-normal database, and the user walking in place — the head bobbing and swaying, the hands swinging in
// opposition. Every rendered frame the page records the drawn CoolMoves feet and each foot's lock flag (the
// Worker's footStateBits of the pose drawn); while a foot's lock is set, the drawn foot stays within 2 cm.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { ErrorLog, frames, ID, launch, openInVr, pressPanelItem, setDevice, waitFor } from './helpers.ts';
import { FOOT_LOCKED_L, FOOT_LOCKED_R } from '../../src/engine/foot-lock.ts';
import { J } from '../../src/engine/skeleton.ts';

let browser: Browser, context: BrowserContext, page: Page;
const log = new ErrorLog();

beforeAll(async () => {
  browser = await launch();
  ({ context, page } = await openInVr(browser, inject('baseURL'), log, 'feet', { query: '&db=boxing', left: [-0.2, 0.95, -0.05], right: [0.2, 0.95, -0.05] }));
});

afterAll(async () => { await browser?.close(); });

interface Row { t: number; feet: number; seq: number; left: number[]; right: number[]; wl: number[]; wr: number[] }

/** Walks in place for `seconds` (the page drives IWER every animation frame) and records every drawn frame. */
async function walkInPlace(seconds: number): Promise<Row[]> {
  return page.evaluate(async ({ seconds, lf, rf }) => {
    const w = window as any, d = w.__iwerDevice;
    const rows: Row[] = [];
    const t0 = performance.now();
    await new Promise<void>((done) => {
      const step = () => {
        const t = (performance.now() - t0) / 1000;
        // One stride a second: the head bobs twice per stride and sways side to side once; the hands swing
        // forward and back in opposition, as in walking.
        const ph = 2 * Math.PI * t;
        d.position.set(0.025 * Math.sin(ph), 1.6 + 0.02 * Math.cos(2 * ph), 0.01 * Math.sin(2 * ph));
        d.controllers.left.position.set(-0.2, 0.95 + 0.03 * Math.cos(ph), -0.05 - 0.18 * Math.sin(ph));
        d.controllers.right.position.set(0.2, 0.95 - 0.03 * Math.cos(ph), -0.05 + 0.18 * Math.sin(ph));
        const s = w.__coolmoves.snapshot();
        const cm = s.poses.coolmoves;
        if (cm && s.latest) rows.push({ t, feet: s.latest.feet, seq: s.latest.seq, left: cm.slice(3 * lf, 3 * lf + 3), right: cm.slice(3 * rf, 3 * rf + 3), wl: s.poses.worker.slice(3 * lf, 3 * lf + 3), wr: s.poses.worker.slice(3 * rf, 3 * rf + 3) });
        if (t < seconds) requestAnimationFrame(step); else done();
      };
      requestAnimationFrame(step);
    });
    return rows;
  }, { seconds, lf: J.leftFoot, rf: J.rightFoot });
}

/**
 * One entry per Worker pose (rows repeat a pose when the page drew twice before the next answer): its foot
 * positions and the lock flags that came with it. The avatar draws exactly this pose, its arms re-solved onto
 * the current controllers (the legs as they are); pairing a drawn frame with a flag instead would depend on
 * which answer arrived before which draw at this emulator's low, uneven frame rate.
 */
function perPose(rows: Row[]): Pose[] {
  const out: Pose[] = [];
  for (let i = 0; i < rows.length; i++) if (i === 0 || rows[i].seq !== rows[i - 1].seq) out.push({ seq: rows[i].seq, feet: rows[i].feet, left: rows[i].wl, right: rows[i].wr });
  return out;
}
interface Pose { seq: number; feet: number; left: number[]; right: number[] }

/**
 * Runs of entries with `bit` set, of consecutive Worker answers: [first, end). (The page does not see every
 * answer; a lock may end and another begin in one it missed, so a run stops at a gap.)
 */
function runs(rows: Pose[], bit: number): Array<[number, number]> {
  const out: Array<[number, number]> = [];
  for (let i = 0; i < rows.length; i++) {
    if (!(rows[i].feet & bit)) continue;
    let e = i + 1;
    while (e < rows.length && rows[e].feet & bit && rows[e].seq === rows[e - 1].seq + 1) e++;
    out.push([i, e]);
    i = e - 1;
  }
  return out;
}

describe('walking in place (IWER Quest 3, walk-normal)', () => {
  it('a foot whose lock is set stays within 2 cm in every pose the avatar draws', async () => {
    const raw = await walkInPlace(10);
    const rows = perPose(raw);
    expect(rows.length).toBeGreaterThan(20);
    let locked = 0, worst = 0;
    for (const [bit, key] of [[FOOT_LOCKED_L, 'left'], [FOOT_LOCKED_R, 'right']] as const) {
      for (const [a, b] of runs(rows, bit)) {
        const inner = rows.slice(a, b);
        if (inner.length < 2) continue;
        const x = inner.map((r) => r[key][0]), z = inner.map((r) => r[key][2]);
        const spread = Math.hypot(Math.max(...x) - Math.min(...x), Math.max(...z) - Math.min(...z));
        worst = Math.max(worst, spread);
        locked += inner.length;
      }
    }
    console.log(`walking in place: ${rows.length} frames, ${locked} drawn with a foot locked, largest spread of a locked foot ${(worst * 100).toFixed(2)} cm`);
    expect(locked).toBeGreaterThanOrEqual(3); // how many depends on the emulator's frame rate on this machine
    expect(worst).toBeLessThan(0.02);
  });

  it('the panel\'s Feet row (a controller press) switches the lock off through the parameter path: no foot locks afterwards', async () => {
    await pressPanelItem(page, 'foot:lock');
    const s = await page.evaluate(() => (window as any).__coolmoves.snapshot());
    expect(s.settings.footLock).toBe(false);
    const rows = await walkInPlace(5);
    const late = rows.filter((r) => r.t > 1); // the last lock has blended out by then
    expect(late.length).toBeGreaterThan(3);
    expect(late.every((r) => (r.feet & (FOOT_LOCKED_L | FOOT_LOCKED_R)) === 0)).toBe(true);
  });

  it('had no console errors', () => { expect(log.errors).toEqual([]); });
});
