// Evaluation v2: the tuning split cannot leak, the fair IK baseline is calibrated like the engine, the
// distinct joints come from the data, and the results JSON keeps its stable keys.
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { J, JOINT_COUNT, PARENTS, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IkSolver } from '../src/engine/ik/index.ts';
import { dbConventionHeight, HEAD_JOINT_BELOW_HEIGHT, relativeBoneLengths, standingHeadRatio, userBoneLengths } from '../src/engine/retarget.ts';
import { wristsFromArmSpan } from '../src/engine/ik/calibration.ts';
import { loadDatabase, ROOT } from '../eval/cli.ts';
import { crossSubjectFolds, crossTrialFolds } from '../eval/folds.ts';
import { dropUntunedWindows, loadSplit, segmentRanges, untunedRangesOfClip, type SplitFile } from '../eval/split.ts';
import { distinctJoints, jointGroups } from '../eval/metrics.ts';
import { runEvaluation, type EvalDatabase } from '../eval/runner.ts';
import { resultJson } from '../eval/report.ts';
import { checkResultJson } from '../eval/schema.ts';
import { syntheticMotionDb } from './fixtures/eval/synthetic-db.ts';

const shipped = ['basketball', 'boxing', 'running'].map((n) => loadDatabase(join(ROOT, 'public', 'motiondb', `${n}.cmdb`)));

describe('the tuning split (eval/split.json)', () => {
  it('no untuned frame can reach tuning: a tune run replays none and searches no window touching one', () => {
    for (const d of shipped) {
      const db = d.db;
      const flags = db.meta.clips.map((c, i) => {
        const u = new Uint8Array(c.frames);
        for (const [a, b] of untunedRangesOfClip(db, d.activity, i)) u.fill(1, a, b);
        return u;
      });
      const isUntuned = (clip: number, f: number) => flags[clip][Math.max(0, f)] === 1;
      let tunedFrames = 0, untunedFrames = 0;
      for (const fold of [...crossTrialFolds(db), ...crossSubjectFolds(db)]) {
        const keep = dropUntunedWindows(db, d.activity, Uint8Array.from(fold.keep));
        for (let w = 0; w < db.windows; w++) {
          if (!keep[w]) continue;
          // Every sample of a kept window, the interpolation floor included, is a tune frame.
          const end = db.windowFrame[w], begin = Math.floor(end - (db.meta.windowSize - 1) * db.windowAug[w] + 1e-9);
          for (let f = begin; f <= end; f++) if (isUntuned(db.windowClip[w], f)) expect.fail(`${d.name} window ${w} frame ${f} is untuned`);
        }
        for (const seg of fold.segments) {
          for (const [a, b] of segmentRanges(db, d.activity, seg, 'tune')) {
            for (let f = a; f < b; f++) if (isUntuned(seg.clip, f)) expect.fail(`${d.name} ${fold.name}: tune frame ${f} is untuned`);
            tunedFrames += b - a;
          }
          for (const [a, b] of segmentRanges(db, d.activity, seg, 'untuned')) untunedFrames += b - a;
        }
      }
      // Both sides exist in every database, so the report has an untuned number for each.
      expect(tunedFrames, d.name).toBeGreaterThan(0);
      expect(untunedFrames, d.name).toBeGreaterThan(0);
    }
  });

  it('the untuned side is what no earlier tuning saw: even trial numbers, the second half of a halves trial', () => {
    const bb = shipped[0].db;
    for (let c = 0; c < bb.meta.clips.length; c++) {
      const n = Number(bb.meta.clips[c].trial.split('_')[1]);
      expect(untunedRangesOfClip(bb, 'basketball', c).length > 0).toBe(n % 2 === 0);
    }
    const box = shipped[1].db;
    const r = untunedRangesOfClip(box, 'boxing', 0);
    expect(r).toEqual([[Math.floor(box.meta.clips[0].frames / 2), box.meta.clips[0].frames]]);
  });

  it('an activity of more than two subjects must be split by subject', () => {
    const db = syntheticMotionDb({ trials: [1, 2, 3].map((s) => ({ trial: `0${s}_01`, subject: s - 1, frames: 60, freq: 1, amp: 0.2 })) });
    db.meta.subjects = [0, 1, 2].map((i) => ({ id: `0${i + 1}`, height: 1.7, skeleton: 'x' }));
    const byTrial: SplitFile = { activities: { walk: { by: 'trial', tune: ['01_01'] } } };
    expect(() => untunedRangesOfClip(db, 'walk', 0, byTrial)).toThrow(/by subject/);
    const bySubject: SplitFile = { activities: { walk: { by: 'subject', tune: ['01'] } } };
    expect(untunedRangesOfClip(db, 'walk', 0, bySubject)).toEqual([]);
    expect(untunedRangesOfClip(db, 'walk', 1, bySubject)).toEqual([[0, 60]]);
    expect(loadSplit().activities.basketball.by).toBe('trial');
  });
});

describe('the fair IK baseline', () => {
  it('takes the database\'s proportions scaled to the calibrated body, arms from the arm span, as the engine does', () => {
    const db = shipped[0].db;
    const rel = relativeBoneLengths(db, null);
    const body = { height: 1.62, armSpan: 1.66 };
    const fair = new IkSolver(body), textbook = new IkSolver(body);
    fair.setProportions(rel);
    const want = userBoneLengths(rel, body, new Float64Array(JOINT_COUNT));
    for (let j = 1; j < JOINT_COUNT; j++) expect(fair.boneLengths[j]).toBeCloseTo(want[j], 5);
    // The arms reach what the T-pose measured: the chest-to-wrist chains sum to the T-pose wrist distance.
    const chain = [J.leftShoulder, J.leftUpperArm, J.leftLowerArm, J.leftHand, J.rightShoulder, J.rightUpperArm, J.rightLowerArm, J.rightHand];
    expect(chain.reduce((s, j) => s + fair.boneLengths[j], 0)).toBeCloseTo(wristsFromArmSpan(body.armSpan, body.height), 5);
    // …and they are not the textbook's.
    let differ = 0;
    for (let j = 1; j < JOINT_COUNT; j++) differ = Math.max(differ, Math.abs(fair.boneLengths[j] - textbook.boneLengths[j]));
    expect(differ).toBeGreaterThan(0.01);
    // A new calibration rescales them; null returns to the table.
    fair.setBody({ height: 1.8, armSpan: 0 });
    expect(fair.boneLengths[J.leftLowerLeg]).toBeCloseTo(rel[J.leftLowerLeg] * 1.8, 5);
    fair.setProportions(null);
    expect(Array.from(fair.boneLengths)).toEqual(Array.from(new IkSolver({ height: 1.8, armSpan: 0 }).boneLengths));
  });

  it('stands on the floor with its head at the database\'s head height for the calibrated body', () => {
    const db = shipped[2].db;
    const fair = new IkSolver({ height: 1.5, armSpan: 0 });
    fair.setProportions(relativeBoneLengths(db, null));
    const out = new Float32Array(POSE_FLOATS), f = new Float64Array(24);
    const rest = fair.restJoints;
    f[4 + 3] = 1; f[1] = 0; f[2] = rest[3 * J.head + 1]; f[3] = 0;
    for (let t = 0; t < 30; t++) { f[0] = t / 90; fair.solve(f, out); }
    expect(Math.min(out[3 * J.leftToes + 1], out[3 * J.leftFoot + 1])).toBeGreaterThan(-0.02);
    expect(out[3 * J.head + 1]).toBeCloseTo(rest[3 * J.head + 1], 2);
  });
});

describe('distinct joints come from the data', () => {
  it('a joint mapped onto its parent (zero length over every frame) is not distinct; free joints exclude head and wrists', () => {
    const db = syntheticMotionDb();
    const before = distinctJoints(db);
    // Put the spine on the hips in every frame.
    for (let f = 0; f < db.poses.length / POSE_FLOATS; f++) for (let a = 0; a < 3; a++) db.poses[f * POSE_FLOATS + 3 * J.spine + a] = db.poses[f * POSE_FLOATS + 3 * J.hips + a];
    const after = distinctJoints(db);
    expect(before).toContain(J.spine);
    expect(after).not.toContain(J.spine);
    expect(after).toContain(J.hips);
    const g = jointGroups(after);
    for (const j of [J.head, J.leftHand, J.rightHand]) expect(g.free).not.toContain(j);
    expect(g.lower).toContain(J.hips);
    expect(PARENTS[J.spine]).toBe(J.hips);
  });
});

describe('the results JSON keeps its stable keys', () => {
  it('a run has every key the issue lists, with an untuned block; a missing key is reported', () => {
    const walk: EvalDatabase = { name: 'walk', activity: 'walk', db: syntheticMotionDb({ name: 'walk' }) };
    const r = runEvaluation({ databases: [walk], inputModel: 'truth', conditions: ['coolmoves', 'ik'], quick: true });
    const j = JSON.parse(JSON.stringify(resultJson(r, [walk], 'test')));
    expect(checkResultJson(j)).toEqual([]);
    expect(j.inputModel).toBe('truth');
    expect(typeof j.conditions.ik.crossTrial.untuned.freeCm).toBe('number');
    delete j.conditions.coolmoves.crossSubject.untuned.rawHandCm;
    delete j.activities.walk.conditions.ik.crossTrial.footHeightCorrLeft;
    expect(checkResultJson(j)).toEqual([
      'conditions.coolmoves.crossSubject.untuned.rawHandCm: missing or not a number',
      'activities.walk.conditions.ik.crossTrial.footHeightCorrLeft: missing or not a number',
    ]);
  });
});

describe('the user in the database\'s height convention', () => {
  it('the standing head ratio is the head joint over META height when the feet are down, and scales the user head to head', () => {
    const db = shipped[0].db;
    const r = standingHeadRatio(db);
    // CMU's head joint stands at about 0.93 of the head-top height (06's T-pose frame: 1.439 / 1.536 m).
    expect(r).toBeGreaterThan(0.9);
    expect(r).toBeLessThan(0.95);
    // Lowering every frame's head by 10 cm lowers the ratio: it reads the data, not a constant.
    const moved = { ...db, head: Float32Array.from(db.head, (v, i) => (i % 7 === 1 ? v - 0.1 : v)), poses: Float32Array.from(db.poses, (v, i) => (i % 3 === 1 ? v + 0.1 : v)) };
    expect(standingHeadRatio(moved as typeof db)).toBeLessThan(r - 0.05);
    // A user whose head joint stands at r × H (height H + the app's 0.19 m above it) is H in the database's terms.
    expect(dbConventionHeight(1.5 * r + HEAD_JOINT_BELOW_HEIGHT, r)).toBeCloseTo(1.5, 9);
    expect(dbConventionHeight(1.7, 0)).toBe(1.7); // unknown ratio: the height as given
  });
});
