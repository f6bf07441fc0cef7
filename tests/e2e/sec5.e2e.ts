// Section 5 features in the headset, end to end (IWER Quest 3): Auto chooses the activity from the
// emulated controllers' motion — boxing while they punch, running once they swing like a runner's arms —
// and seated mode keeps the avatar's head at the standing height while the emulated head is seated.
// The motion is motion capture from the shipped databases, played on the emulated devices one row per drawn
// frame on a 90 Hz clock (play() below), so the engine sees the clips' own speeds on any machine.
import { afterAll, beforeAll, describe, expect, inject, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Browser, BrowserContext, Page } from 'playwright-core';
import { readMotionDatabase } from '../../src/engine/motiondb.ts';
import { clipInputFrame, longestClip } from '../../src/engine/replay.ts';
import type { MotionDatabase } from '../../src/engine/dbtypes.ts';
import { J } from '../../src/engine/skeleton.ts';
import { PROPORTIONS } from '../../src/engine/ik/proportions.ts';
import { IN_HEAD_POS, IN_HEAD_QUAT, IN_LEFT_POS, IN_RIGHT_POS, INPUT_FLOATS } from '../../src/engine/types.ts';
import { EYES_TO_HEAD_JOINT } from '../../src/app/xr-input.ts';
import {
  ErrorLog, frames, GRIP, ID, launch, openInVr, pressPanelItem, rotate, ROOT, setDevice, snapshot,
  waitFor, wristFromRay, type Quat, type Vec3,
} from './helpers.ts';

const load = (name: string) => readMotionDatabase(readFileSync(join(ROOT, 'public', 'motiondb', `${name}.cmdb`)));

let browser: Browser, context: BrowserContext, page: Page;
const log = new ErrorLog();

beforeAll(async () => {
  browser = await launch();
  ({ context, page } = await openInVr(browser, inject('baseURL'), log, 'sec5', { left: [-0.18, 1.36, -0.3], right: [0.18, 1.36, -0.3] }));
});

afterAll(async () => { await browser?.close(); });

/**
 * A clip as device poses at 90 Hz: eyes and head orientation (the head joint moved back by the app's
 * documented eye offset), and each controller's target-ray position whose wrist (with identity
 * orientation) is the clip's wrist. Rows: eyes xyz, head quaternion, left ray xyz, right ray xyz.
 * `shift` moves the whole clip in x and z (so consecutive clips continue where the last one ended).
 */
function devicePoses(db: MotionDatabase, clip: number, frames: number, shift: Vec3 = [0, 0, 0]): number[][] {
  const f = new Float64Array(INPUT_FLOATS), rows: number[][] = [];
  const zero: Vec3 = [0, 0, 0];
  const offL = wristFromRay(GRIP.left, zero, ID), offR = wristFromRay(GRIP.right, zero, ID);
  for (let k = 0; k < frames; k++) {
    clipInputFrame(db, clip, k % db.meta.clips[clip].frames, f);
    const q: Quat = [f[IN_HEAD_QUAT], f[IN_HEAD_QUAT + 1], f[IN_HEAD_QUAT + 2], f[IN_HEAD_QUAT + 3]];
    const e = rotate(q, EYES_TO_HEAD_JOINT as unknown as Vec3);
    const p = (at: number, a: number) => f[at + a] + (a === 1 ? 0 : shift[a]);
    rows.push([
      p(IN_HEAD_POS, 0) - e[0], p(IN_HEAD_POS, 1) - e[1], p(IN_HEAD_POS, 2) - e[2], ...q,
      p(IN_LEFT_POS, 0) - offL[0], p(IN_LEFT_POS, 1) - offL[1], p(IN_LEFT_POS, 2) - offL[2],
      p(IN_RIGHT_POS, 0) - offR[0], p(IN_RIGHT_POS, 1) - offR[1], p(IN_RIGHT_POS, 2) - offR[2],
    ]);
  }
  return rows;
}

/**
 * Plays rows on the emulated devices, one 90 Hz row per drawn frame, on a 90 Hz clock: while it plays, the
 * page's performance.now() (the time IWER stamps each XR frame with, and so the input's time) advances by
 * 1/90 s per frame, whatever the machine's real frame rate. A loaded software renderer drawing 9 frames a second
 * in real time would otherwise show the engine every tenth row, and the motion's speeds and the detector's
 * seconds with it. Returns, per drawn frame, [seconds, Auto's activity, the CoolMoves pose's lowest foot point (m)].
 */
/**
 * Plays `rows` (head xyz, quat xyzw, left xyz, right xyz) one per drawn frame on a 90 Hz clock; per frame, the
 * time, the activity shown, the CoolMoves avatar's lowest foot point and its head joint's height (NaN while that
 * avatar is hidden).
 */
async function play(rows: number[][]): Promise<Array<[number, string | null, number, number]>> {
  return page.evaluate(async ({ rows, feetJoints, head }) => {
    const w = window as any, d = w.__iwerDevice;
    const seen: Array<[number, string | null, number, number]> = [];
    const FEET = feetJoints.map((j) => 3 * j + 1);
    const perf = performance as any, realNow = perf.now.bind(perf);
    const t0 = realNow();
    let k = 0;
    perf.now = () => t0 + (k * 1000) / 90;
    try {
      await new Promise<void>((done) => {
        const step = () => {
          if (k >= rows.length) { done(); return; }
          const r = rows[k];
          d.position.set(r[0], r[1], r[2]); d.quaternion.set(r[3], r[4], r[5], r[6]);
          d.controllers.left.position.set(r[7], r[8], r[9]); d.controllers.left.quaternion.set(0, 0, 0, 1);
          d.controllers.right.position.set(r[10], r[11], r[12]); d.controllers.right.quaternion.set(0, 0, 0, 1);
          const snap = w.__coolmoves.snapshot(), cm = snap.poses.coolmoves;
          seen.push([k / 90, snap.latest?.activity ?? null, cm ? Math.min(...FEET.map((i) => cm[i])) : NaN, cm ? cm[3 * head + 1] : NaN]);
          k++;
          requestAnimationFrame(step);
        };
        requestAnimationFrame(step);
      });
    } finally {
      delete perf.now; // the real clock again (ahead of the 90 Hz one: the app sees a gap, as after a pause)
    }
    return seen;
  }, { rows, feetJoints: [J.leftFoot, J.leftToes, J.rightFoot, J.rightToes], head: J.head });
}

describe('section 5 in the headset (IWER Quest 3)', () => {
  // Failed (Auto stayed on boxing for 5.7 s of arm swing) until the detector scored the nearest match's log
  // distance with a bounded cost for "no match": a database without any match had counted 1000, and its
  // score took seconds to come back down once the user's motion was its own (docs/detection.md).
  it('Auto shows boxing while the controllers punch, and switches to running when they swing like a runner\'s arms', async () => {
    await pressPanelItem(page, 'db:auto');
    await waitFor(page, (s) => s.engine.state === 'ready' && s.engine.database === 'auto');
    const boxing = load('boxing'), running = load('running');
    const punch = devicePoses(boxing, longestClip(boxing), 3 * 90);
    // Running clips are short: one played three times, each time continuing where the last ended.
    const rc = longestClip(running), n = running.meta.clips[rc].frames;
    const f0 = new Float64Array(INPUT_FLOATS), f1 = new Float64Array(INPUT_FLOATS);
    clipInputFrame(running, rc, 0, f0); clipInputFrame(running, rc, n - 1, f1);
    const last = punch[punch.length - 1];
    const start: Vec3 = [last[0] - f0[IN_HEAD_POS], 0, last[2] - f0[IN_HEAD_POS + 2]];
    const lap: Vec3 = [f1[IN_HEAD_POS] - f0[IN_HEAD_POS], 0, f1[IN_HEAD_POS + 2] - f0[IN_HEAD_POS + 2]];
    const runRows = [0, 1, 2].flatMap((i) => devicePoses(running, rc, n, [start[0] + i * lap[0], 0, start[2] + i * lap[2]]));
    const a = await play(punch);
    const b = await play(runRows);
    const tail = (xs: Array<[number, string | null, number, number]>, from: number) => xs.filter(([t]) => t >= from).map(([, x]) => x);
    const boxingShare = tail(a, 1.5).filter((x) => x === 'boxing').length / Math.max(1, tail(a, 1.5).length);
    const firstRun = b.find(([, x]) => x === 'running');
    const after = firstRun ? tail(b, firstRun[0]) : [];
    const runShare = after.filter((x) => x === 'running').length / Math.max(1, after.length);
    console.log(`Auto: boxing on ${(100 * boxingShare).toFixed(0)} % of the punching frames after 1.5 s; running from ${firstRun ? firstRun[0].toFixed(2) : 'never'} s into the arm swing, then on ${(100 * runShare).toFixed(0)} % (${b.length} frames over ${b[b.length - 1][0].toFixed(1)} s)`);
    expect(boxingShare).toBeGreaterThan(0.8);
    expect(firstRun).toBeDefined();
    // (How fast is the eval's measure, eval --detect switchSeconds; here the 90 Hz clock makes the switch time
    // the same on a loaded machine, but the pose the page reads lags the Worker by a frame or two.)
    expect(runShare).toBeGreaterThan(0.6);
  });

  it('seated mode keeps the avatar\'s head at the standing height while the emulated head is seated', async () => {
    const seatedEyes = 1.2;
    await setDevice(page, { head: [0, seatedEyes, 0], headQ: ID, left: [-0.2, 0.85, -0.25], leftQ: ID, right: [0.2, 0.85, -0.25], rightQ: ID });
    await frames(page, 5);
    await pressPanelItem(page, 'toggle:seated');
    await waitFor(page, (s) => s.settings.seated === true && s.engine.state === 'ready' && s.engine.database === 'running');
    await pressPanelItem(page, 'calibrate:seated');
    await setDevice(page, { left: [-0.2, 0.85, -0.25], right: [0.2, 0.85, -0.25] });
    await waitFor(page, (s) => s.settings.seatedHeadY > 0);
    // Swing the arms like a runner for two seconds, seated.
    const rows: number[][] = [];
    for (let k = 0; k < 180; k++) {
      const s = 0.22 * Math.sin((2 * Math.PI * 1.4 * k) / 90);
      rows.push([0, seatedEyes + 0.01 * Math.sin((4 * Math.PI * 1.4 * k) / 90), 0, 0, 0, 0, 1, -0.2, 0.88, -0.2 - s, 0.2, 0.88, -0.2 + s]);
    }
    const seen = await play(rows);
    // Read during the swing, not after it: the return to the real clock is a time gap, after which the avatar
    // may be hidden for a frame or two (a snapshot there once found no CoolMoves pose at all).
    const s = await snapshot(page);
    const standHead = PROPORTIONS.head[1] * s.settings.height;
    const heads = seen.filter(([t, , , h]) => t >= 1 && Number.isFinite(h)).map(([, , , h]) => h);
    console.log(`seated: calibrated seated head ${s.settings.seatedHeadY.toFixed(3)} m, avatar head over the last second ${Math.min(...heads).toFixed(3)}–${Math.max(...heads).toFixed(3)} m (${heads.length} frames), standing ${standHead.toFixed(3)} m, lift ${s.seated.lift.toFixed(3)} m`);
    expect(s.settings.seatedHeadY).toBeLessThan(standHead - 0.25); // the calibration measured a seated head
    expect(heads.length).toBeGreaterThan(20);
    for (const h of heads) expect(Math.abs(h - standHead)).toBeLessThan(0.05);
    // The legs run on the floor: over the last second of the swing no foot goes below it, and the feet come
    // down to it (a runner's flight phase lifts both for a moment, so one frame alone says little).
    const lows = seen.filter(([t, , low]) => t >= 1 && Number.isFinite(low)).map(([, , low]) => low);
    console.log(`seated: lowest foot over the last second ${(100 * Math.min(...lows)).toFixed(1)}–${(100 * Math.max(...lows)).toFixed(1)} cm over ${lows.length} frames`);
    expect(lows.length).toBeGreaterThan(20);
    expect(Math.min(...lows)).toBeGreaterThan(-0.01);
    expect(Math.min(...lows)).toBeLessThan(0.15);
    await pressPanelItem(page, 'toggle:seated');
  });

  it('had no console errors', () => { expect(log.errors).toEqual([]); });
});
