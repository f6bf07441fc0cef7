// The climbing ladder (src/app/ladder.ts) against the data it is measured from: the index's ladder has
// realistic rungs, the replayed climbers' toes land on the rungs of the ladder the replay puts in the room,
// the user's ladder stands in front of them at their size, and the meshes are where the maths says.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as THREE from 'three';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { clipWorldPose } from '../src/engine/replay.ts';
import { J, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';
import { ClipReplay } from '../src/app/demo.ts';
import {
  LadderProp, ladderPoint, ownFirstRung, parseClipLadders, parseLadder, replayPlacement, rungTops, userPlacement, yawOf,
  type ClipLadder, type LadderPlacement,
} from '../src/app/ladder.ts';

const dir = join(__dirname, '..', 'public', 'motiondb');
const index = JSON.parse(readFileSync(join(dir, 'index.json'), 'utf8'));
const entry = index.databases.find((d: { name: string }) => d.name === 'climbing');
const db = readMotionDatabase(readFileSync(join(dir, 'climbing.cmdb')));
const spec = parseLadder(entry?.ladder)!;

/** A point in the ladder frame of placement p (inverse of ladderPoint's transform). */
function toLadder(p: LadderPlacement, x: number, y: number, z: number): THREE.Vector3 {
  return new THREE.Vector3(x - p.x, y, z - p.z).applyAxisAngle(new THREE.Vector3(0, 1, 0), -p.yaw);
}

/**
 * Replays a clip with the app's ClipReplay and, at every frame a toe rests above the floor, measures how
 * far it is from the nearest rung of the placed ladder: vertically (toe joint over the rung's top, less its
 * standing height) and horizontally (off the rungs' plane). Returns the worst of each, in metres.
 */
function toesOnRungs(c: ClipLadder, place: (cx: number, cz: number) => LadderPlacement) {
  const clip = db.meta.clips[c.clip];
  const replay = new ClipReplay(db, c.clip);
  const input = new Float64Array(INPUT_FLOATS), pose = new Float32Array(POSE_FLOATS), prev = new Float32Array(POSE_FLOATS);
  const tops = rungTops({ spacing: spec.spacing, firstRung: ownFirstRung(c.rungTops, spec) });
  const t0 = (db.meta as any).ladder.clips.find((x: ClipLadder) => x.clip === c.clip).standingToeHeight as number;
  let worstPlane = 0, worstSide = 0, n = 0;
  const offY: number[] = [];
  for (let f = 1; f < clip.frames; f++) {
    replay.write(input, f / 90);
    clipWorldPose(db, c.clip, f - 1, prev);
    clipWorldPose(db, c.clip, f, pose);
    const p = place(replay.centreNow.x, replay.centreNow.z);
    for (const toe of [J.leftToes, J.rightToes]) {
      const [x, y, z] = [pose[3 * toe], pose[3 * toe + 1], pose[3 * toe + 2]];
      const speed = Math.hypot(x - prev[3 * toe], y - prev[3 * toe + 1], z - prev[3 * toe + 2]) * 90;
      if (speed > 0.15 || y < t0 + 0.15) continue;
      const l = toLadder(p, x - replay.centreNow.x, y, z - replay.centreNow.z);
      const top = tops.reduce((b, h) => (Math.abs(h - (y - t0)) < Math.abs(b - (y - t0)) ? h : b));
      offY.push(Math.abs(y - t0 - top));
      worstPlane = Math.max(worstPlane, Math.abs(l.z + c.lean * y));
      worstSide = Math.max(worstSide, Math.abs(l.x) - c.width / 2);
      n++;
    }
  }
  offY.sort((a, b) => a - b);
  return { worstY: offY[offY.length - 1], p90Y: offY[Math.floor(0.9 * offY.length)], worstPlane, worstSide, n };
}

describe('the climbing ladder', () => {
  it('index.json carries a realistic ladder measured from the climbers', () => {
    expect(spec).not.toBeNull();
    expect(spec.spacing).toBeGreaterThanOrEqual(0.25);
    expect(spec.spacing).toBeLessThanOrEqual(0.30);
    const tops = rungTops(spec);
    expect(tops[0]).toBeCloseTo(spec.firstRung, 9);
    expect(tops.length).toBeGreaterThanOrEqual(7);
    for (let i = 1; i < tops.length; i++) expect(tops[i] - tops[i - 1]).toBeCloseTo(spec.spacing, 9);
    expect(parseClipLadders(db.meta).map((c) => c.clip)).toEqual([0, 1]);
    expect(parseLadder({ ...entry.ladder, spacing: 'x' })).toBeNull();
  });

  it('the replayed climbers\' toes land on the rungs of the ladder the replay places', () => {
    for (const c of parseClipLadders(db.meta)) {
      const r = toesOnRungs(c, (cx, cz) => replayPlacement(c, cx, cz));
      console.log(`${db.meta.clips[c.clip].name}: ${r.n} toe frames on rungs, ${(r.p90Y * 100).toFixed(1)} cm (90th percentile; worst ${(r.worstY * 100).toFixed(1)}) off a rung's height, ` +
        `${(r.worstPlane * 100).toFixed(1)} cm off the rungs' plane, ${(Math.max(0, r.worstSide) * 100).toFixed(1)} cm past a rail`);
      expect(r.n).toBeGreaterThan(100);
      expect(r.p90Y).toBeLessThan(0.03); // rungs 29 cm apart: a toe rests on one rung, not between two
      expect(r.worstPlane).toBeLessThan(0.12);
      expect(r.worstSide).toBeLessThan(0.1);
      // Control: the ladder turned the other way round misses the toes, so the check can fail.
      const wrong = toesOnRungs(c, (cx, cz) => ({ ...replayPlacement(c, cx, cz), yaw: yawOf(-c.dir[0], -c.dir[1]) }));
      expect(wrong.worstPlane).toBeGreaterThan(0.3);
    }
  });

  it('a user\'s ladder stands in front of them, towards the mirror, at the climbers\' distance scaled to their height', () => {
    const a = userPlacement(spec, 0.3, 0.1, spec.referenceHeight);
    expect(a).toEqual({ x: 0.3, z: 0.1 - spec.distance, yaw: 0 });
    const tall = userPlacement(spec, 0.3, 0.1, spec.referenceHeight * 1.2);
    expect(0.1 - tall.z).toBeCloseTo(1.2 * spec.distance, 9);
    // Facing −Z: a point across the ladder's foot lies at the foot, a rung at height h leans h·lean away.
    const p = ladderPoint(a, spec.lean, 0, 1, new THREE.Vector3());
    expect(p.x).toBeCloseTo(0.3, 9);
    expect(p.z).toBeCloseTo(a.z - spec.lean, 9);
  });

  it('the meshes sit where the maths puts the rungs, real and reflected alike', () => {
    const prop = new LadderProp();
    expect(prop.visible).toBe(false);
    prop.show(spec);
    const place: LadderPlacement = { x: 0.2, z: -0.5, yaw: 0.4 };
    prop.place(place);
    for (const g of [prop.real, prop.reflected]) {
      g.updateMatrixWorld(true);
      const mesh = g.children[0];
      const rungs = mesh.children.slice(2);
      expect(rungs.length).toBe(rungTops(spec).length);
      rungs.forEach((r, i) => {
        const w = r.getWorldPosition(new THREE.Vector3());
        const want = ladderPoint(place, spec.lean, 0, rungTops(spec)[i] - 0.015, new THREE.Vector3());
        expect(w.distanceTo(want)).toBeLessThan(1e-6);
      });
    }
    prop.show(null);
    expect(prop.visible).toBe(false);
  });
});
