// Mirrored windows (src/engine/mirror.ts): derived at load from the stored sections, they must be what
// the ingest would have written for the mirrored capture, and every fold must leave them out with their clip.
import { describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { readMotionDatabase } from '../src/engine/motiondb.ts';
import { MIRROR_JOINT, mirrorPose, withMirroredWindows } from '../src/engine/mirror.ts';
import { computeFeature, normaliseFeature, projectPca, rotateByInverseYaw, yawOfQuat } from '../src/engine/features.ts';
import { createEngine } from '../src/engine/session.ts';
import { rowInputFrame, rowWorldPose } from '../src/engine/replay.ts';
import { J, JOINT_COUNT, JOINT_NAMES, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { INPUT_FLOATS } from '../src/engine/types.ts';
import type { MotionDatabase } from '../src/engine/dbtypes.ts';
import { syntheticMotionDb } from './fixtures/eval/synthetic-db.ts';

const dbDir = join(__dirname, '..', 'public', 'motiondb');
const have = existsSync(join(dbDir, 'running.cmdb'));
const load = (name: string, stored = false) => readMotionDatabase(readFileSync(join(dbDir, `${name}.cmdb`)), { stored });

/** Window w's feature for one hand recomputed from its pose rows, as the ingest computes it (aug 1 only). */
function featureFromPoses(db: MotionDatabase, w: number, hand: 'left' | 'right'): Float32Array {
  const row = db.windowRow[w], n = db.meta.windowSize, joint = hand === 'left' ? J.leftHand : J.rightHand;
  const pos = new Float64Array(3 * n), raw = new Float64Array(9 * n), out = new Float32Array(9 * n);
  for (let i = 0; i < n; i++) for (let a = 0; a < 3; a++) pos[3 * i + a] = db.poses[(row - n + 1 + i) * POSE_FLOATS + 3 * joint + a];
  if (db.meta.featureFrame === 'headYaw') {
    const q = row * 7 + 3;
    rotateByInverseYaw(pos, yawOfQuat(db.head[q], db.head[q + 1], db.head[q + 2], db.head[q + 3]));
  }
  computeFeature(pos, db.meta.sampleRate, raw);
  const f = db[hand];
  normaliseFeature(raw, f.offset, f.scale, out);
  return out;
}

function maxDiff(a: ArrayLike<number>, aOff: number, b: ArrayLike<number>, bOff: number, n: number): number {
  let m = 0;
  for (let i = 0; i < n; i++) m = Math.max(m, Math.abs(a[aOff + i] - b[bOff + i]));
  return m;
}

describe('mirror', () => {
  it('pairs every left joint with its right joint and leaves the midline alone; mirroring twice is the identity', () => {
    for (let j = 0; j < JOINT_COUNT; j++) {
      const name = JOINT_NAMES[j], other = JOINT_NAMES[MIRROR_JOINT[j]];
      expect(other.replace(/^right/, 'left')).toBe(name.replace(/^right/, 'left'));
      if (name.startsWith('left')) expect(other.startsWith('right')).toBe(true);
      else if (!name.startsWith('right')) expect(other).toBe(name);
      expect(MIRROR_JOINT[MIRROR_JOINT[j]]).toBe(j);
    }
    const p = Float32Array.from({ length: POSE_FLOATS }, (_, i) => Math.sin(i * 1.7) + i / 10);
    const once = new Float32Array(POSE_FLOATS), twice = new Float32Array(POSE_FLOATS);
    mirrorPose(p, 0, once, 0);
    mirrorPose(once, 0, twice, 0);
    expect(Array.from(twice)).toEqual(Array.from(p));
    expect(once[3 * J.rightHand]).toBe(-p[3 * J.leftHand]);
    expect(once[3 * J.rightHand + 1]).toBe(p[3 * J.leftHand + 1]);
  });

  it('appends one mirrored copy per window that keeps its clip, subject, frame and speed, and leaves the originals as stored', () => {
    const db = syntheticMotionDb();
    const m = withMirroredWindows(db);
    const n = db.windows;
    expect(m.windows).toBe(2 * n);
    expect(m.left.n).toBe(2 * n);
    expect(m.poses.length).toBe(2 * db.poses.length);
    for (let w = 0; w < n; w++) {
      expect([m.windowClip[n + w], m.windowSubject[n + w], m.windowFrame[n + w], m.windowAug[n + w]])
        .toEqual([db.windowClip[w], db.windowSubject[w], db.windowFrame[w], db.windowAug[w]]);
      expect(m.windowRow[n + w]).toBe(db.windowRow[w] + db.frames);
    }
    expect(Array.from(m.left.features.subarray(0, n * 81))).toEqual(Array.from(db.left.features));
    expect(Array.from(m.right.projected.subarray(0, n * db.right.pcaDims))).toEqual(Array.from(db.right.projected));
    // The mirrored rows' projections are the stored basis applied to the mirrored features.
    const p = db.left.pcaDims, proj = new Float32Array(p);
    projectPca(m.left.features.subarray((n + 3) * 81, (n + 4) * 81), db.left.pcaMean, db.left.pcaComponents, p, proj);
    expect(maxDiff(proj, 0, m.left.projected, (n + 3) * p, p)).toBeLessThan(1e-5);
  });

  describe.skipIf(!have)('on the shipped databases', () => {
    it('reads mirrored windows where META asks for them, and only there', () => {
      expect(load('running').meta.mirrorWindows).toBe(true);
      expect(load('running').windows).toBe(2 * load('running', true).windows);
      // Every shipped database mirrors now (boxing since it has two boxers); the shared vector does not.
      expect(load('boxing').meta.mirrorWindows).toBe(true);
      const tiny = readFileSync(join(__dirname, 'vectors', 'tiny.cmdb'));
      expect(readMotionDatabase(tiny).meta.mirrorWindows).toBe(false);
      expect(readMotionDatabase(tiny).windows).toBe(readMotionDatabase(tiny, { stored: true }).windows);
    });

    it('derives the features the ingest would compute from the mirrored poses, as closely as the stored ones match their own poses', () => {
      for (const name of ['running', 'basketball']) {
        const db = load(name);
        const n = db.windows / 2;
        let stored = 0, mirrored = 0, checked = 0;
        for (let w = 0; w < n; w += 7) {
          if (db.windowAug[w] !== 1) continue;
          for (const hand of ['left', 'right'] as const) {
            stored = Math.max(stored, maxDiff(featureFromPoses(db, w, hand), 0, db[hand].features, w * 81, 81));
            mirrored = Math.max(mirrored, maxDiff(featureFromPoses(db, n + w, hand), 0, db[hand].features, (n + w) * 81, 81));
          }
          checked++;
        }
        expect(checked).toBeGreaterThan(20);
        console.log(`${name}: stored features vs their poses ≤ ${stored.toFixed(4)}, mirrored ≤ ${mirrored.toFixed(4)} (normalised units)`);
        // Both differences are the int16 quantisation of poses and features (accelerations amplify the former).
        expect(stored).toBeLessThan(0.1);
        expect(mirrored).toBeLessThan(Math.max(2 * stored, 1e-3));
      }
    });

    it('a mirrored trial fed back with k = 1 and only its own mirrored windows searchable reproduces the mirrored poses', () => {
      const db = load('running');
      const n = db.windows / 2;
      const clip = db.meta.clips.reduce((best, c, i) => (c.frames > db.meta.clips[best].frames ? i : best), 0);
      const keep = new Uint8Array(db.windows);
      for (let w = n; w < 2 * n; w++) keep[w] = db.windowClip[w] === clip ? 1 : 0;
      // The foot lock holds a planted foot where it first touched, and the legs' weaker pull (smoothLegPull) lets
      // them lag the blend, so both are off: this checks the mirror alone; the subject's own META height is the
      // database's convention, so no head-to-head scaling either.
      const engine = createEngine(db, { params: { kLeft: 1, kRight: 1, footLock: false, smoothLegPull: 1, headScale: false } });
      engine.keepWindows(keep);
      const c = db.meta.clips[clip];
      engine.setBody({ height: db.meta.subjects[c.subject].height, armSpan: 0 });
      const ends = new Set<number>();
      for (let w = n; w < 2 * n; w++) if (keep[w] && db.windowAug[w] === 1) ends.add(db.windowFrame[w]);
      const input = new Float64Array(INPUT_FLOATS), out = new Float32Array(POSE_FLOATS), truth = new Float32Array(POSE_FLOATS);
      let sum = 0, count = 0, worst = 0;
      for (let f = 0; f < c.frames; f++) {
        const row = db.frames + c.poseOffset + f;
        rowInputFrame(db, row, f / db.meta.sampleRate, input);
        engine.solve(input, out);
        if (!ends.has(f)) continue;
        rowWorldPose(db, row, truth);
        let e = 0;
        for (let j = 0; j < JOINT_COUNT; j++) e += Math.hypot(out[3 * j] - truth[3 * j], out[3 * j + 1] - truth[3 * j + 1], out[3 * j + 2] - truth[3 * j + 2]);
        e /= JOINT_COUNT;
        sum += e; count++; worst = Math.max(worst, e);
      }
      expect(count).toBeGreaterThan(15);
      expect(sum / count).toBeLessThan(0.005);
      expect(worst).toBeLessThan(0.02);
    });

    it('leaving a clip or a subject out leaves its mirrored copies out too', () => {
      const db = load('basketball');
      const n = db.windows / 2;
      const engine = createEngine(db);
      engine.excludeClip(3);
      const kept = engine.kept!;
      for (let w = 0; w < n; w++) {
        expect(kept[n + w]).toBe(kept[w]);
        expect(kept[w]).toBe(db.windowClip[w] === 3 ? 0 : 1);
      }
    });
  });
});
