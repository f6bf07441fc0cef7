// Activity detection (src/engine/detect.ts) and Auto (src/engine/auto.ts): the hysteresis rule on sources
// with known distances, and Auto on two synthetic activity databases whose answer is known — a slow,
// small arm swing and a fast, wide one — including the switch when the user changes from one to the other.
import { describe, expect, it } from 'vitest';
import { ActivityDetector, pooledScale, type DetectionSource } from '../src/engine/detect.ts';
import { AutoSolver } from '../src/engine/auto.ts';
import { GUARD_WINDOW_SECONDS, OutOfActivityGuard } from '../src/engine/guard.ts';
import { createEngine } from '../src/engine/session.ts';
import { referenceHeight } from '../src/engine/retarget.ts';
import { clipInputFrame } from '../src/engine/replay.ts';
import { JOINT_COUNT, POSE_FLOATS } from '../src/engine/skeleton.ts';
import { IN_TIME, INPUT_FLOATS } from '../src/engine/types.ts';
import { CROSSFADE_MAX_STEP } from '../src/engine/crossfade.ts';
import { syntheticMotionDb, type SyntheticTrial } from './fixtures/eval/synthetic-db.ts';

class Fixed implements DetectionSource {
  constructor(public d: number) {}
  matchDistanceIn(_s: Float32Array, out: Float64Array, at: number): void { out[at] = this.d; out[at + 1] = this.d; }
}


describe('activity detector', () => {
  it('switches once the other activity\'s summed lead exceeds the switch cost: quickly for a clear lead, in the end for a small one', () => {
    // Online Viterbi: a lead of L in log distance takes switchCost / L seconds. Round 2's window (τ 0.2 s,
    // margin 0.05 held 0.25 s) took 0.4 s for the clear lead and never switched for the small one.
    const a = new Fixed(1), b = new Fixed(2);
    const det = new ActivityDetector(2, new Float32Array(81).fill(1));
    const K = det.params.switchCost;
    let t = 0;
    const until = (want: number, max: number): number => {
      for (let k = 1; k <= max; k++) { det.update([a, b], Float64Array.of(t), 0); t += 1 / 90; if (det.chosen === want) return k / 90; }
      return Infinity;
    };
    expect(until(0, 1)).toBeCloseTo(1 / 90, 9);
    until(-1, 90);
    expect(det.chosen).toBe(0);
    expect(det.score[1]).toBeCloseTo(K + Math.log(2) / 90, 9); // the loser trails by the switch cost and one frame
    // b's matches half as far: a lead of log 2.
    b.d = 0.5;
    const clear = until(1, 180);
    expect(clear).toBeGreaterThanOrEqual(K / Math.log(2) - 1.5 / 90);
    expect(clear).toBeLessThan(K / Math.log(2) + 1.5 / 90);
    expect(clear).toBeLessThan(0.25);
    until(-1, 90); // b settles in: a trails by the switch cost again
    // a's matches 4 % nearer than b's: within round 2's margin, yet a's summed lead wins within K / 0.041 s.
    a.d = 0.48;
    const small = until(0, 400);
    expect(small).toBeGreaterThan(K / Math.log(0.5 / 0.48) - 2 / 90);
    expect(small).toBeLessThan(K / Math.log(0.5 / 0.48) + 2 / 90);
    // Equal distances: the choice is kept (a tie is no reason to change).
    b.d = a.d;
    until(-1, 90);
    expect(det.chosen).toBe(0);
    // An activity without any match (NaN) never wins.
    const none = new Fixed(Number.NaN);
    const det2 = new ActivityDetector(2, new Float32Array(81).fill(1));
    for (let k = 0; k < 90; k++) det2.update([none, a], Float64Array.of(k / 90), 0);
    expect(det2.chosen).toBe(1);
  });
});

describe('activity detector: what the tuning changed (each fails with the detector before it)', () => {
  const run = (det: ActivityDetector, src: DetectionSource[], from: number, frames: number) => {
    for (let k = 0; k < frames; k++) det.update(src, Float64Array.of((from + k) / 90), 0);
    return from + frames;
  };

  it('an activity that had no match for seconds wins within a second once its matches are the nearest', () => {
    // "No match" costs log(missing), bounded: it had cost 1000 (raw), and b's score took ~1.8 s to come back.
    const a = new Fixed(1), b = new Fixed(Number.NaN);
    const det = new ActivityDetector(2, new Float32Array(81).fill(1));
    let t = run(det, [a, b], 0, 270);
    expect(det.chosen).toBe(0);
    b.d = 0.5;
    let switched = -1;
    for (let k = 0; k < 270 && switched < 0; k++) { t = run(det, [a, b], t, 1); if (det.chosen === 1) switched = k / 90; }
    expect(switched).toBeGreaterThan(0);
    expect(switched).toBeLessThan(1);
  });

  it('starts from the mean of the frames seen, not from the first one, so a long window still decides a short trial', () => {
    // The first frame is an outlier in favour of a; every later one says b. With τ = 2 s an exponential
    // window started at the first frame would still favour a after half a second; the sequence cost starts
    // from 0 for every activity, i.e. from the sum of the frames seen.
    const a = new Fixed(0.1), b = new Fixed(1);
    const det = new ActivityDetector(2, new Float32Array(81).fill(1), {});
    let t = run(det, [a, b], 0, 1);
    a.d = 1; b.d = 0.5;
    t = run(det, [a, b], t, 44);
    expect(det.chosen).toBe(1);
  });

  it('compares log distances: a heavy-tailed run of far frames does not outweigh many near ones', () => {
    // a: nearest on 9 frames of 10 (0.5 vs 1), then one frame 10× farther. Mean raw distance favours b
    // (a 1.45 vs b 1), mean log distance favours a (−0.39 vs 0).
    const a = new Fixed(0.5), b = new Fixed(1);
    const det = new ActivityDetector(2, new Float32Array(81).fill(1), {});
    let t = 0;
    for (let r = 0; r < 30; r++) { a.d = 0.5; t = run(det, [a, b], t, 9); a.d = 10; t = run(det, [a, b], t, 1); }
    expect(det.chosen).toBe(0);
  });
});

describe('out-of-activity guard', () => {
  it('fires only when another activity is nearer by GUARD_MARGIN, not whenever the detector prefers another', () => {
    // Locked to a. b is 5 % nearer: the detector names b (its margin is 0.05), yet that is its doubt, and the
    // guard (which followed the detector's choice before) stays off; b twice as near: the guard takes over.
    const a = new Fixed(1), b = new Fixed(0.95);
    const det = new ActivityDetector(2, new Float32Array(81).fill(1), {});
    const guard = new OutOfActivityGuard(2);
    const clock = new Float64Array(1);
    let k = 0;
    const run = (frames: number) => {
      for (let i = 0; i < frames; i++, k++) { clock[0] = k / 90; det.update([a, b], clock, 0); guard.update(det, 0, clock, 0); }
    };
    det.update([new Fixed(1), new Fixed(2)], clock, 0); k++; // starts on a
    run(180);
    expect(det.chosen).toBe(1);
    expect(guard.weight).toBeLessThan(0.01);
    b.d = 0.5;
    run(180);
    expect(guard.weight).toBeGreaterThan(0.9);
  });

  it('weighs the evidence over its own window of GUARD_WINDOW_SECONDS: a lead of 0.4 s does not fire it, one of 3 s does', () => {
    // Locked to a, the activity the user is doing: b's matches 20 % nearer for 0.4 s (a boxer resting a
    // moment) is no evidence of another activity. The guard of round 2 read the detector's 0.2 s window
    // and took the avatar past half-way to the IK pose; the same lead held for 3 s is the user doing b.
    expect(GUARD_WINDOW_SECONDS).toBeGreaterThan(0.4);
    const a = new Fixed(1), b = new Fixed(1);
    const det = new ActivityDetector(2, new Float32Array(81).fill(1));
    const guard = new OutOfActivityGuard(2);
    const clock = new Float64Array(1);
    let k = 0, worst = 0;
    const run = (frames: number) => {
      for (let i = 0; i < frames; i++, k++) {
        clock[0] = k / 90; det.update([a, b], clock, 0); guard.update(det, 0, clock, 0);
        worst = Math.max(worst, guard.weight);
      }
    };
    run(180);
    b.d = 0.8; run(36);
    b.d = 1; run(180);
    expect(worst).toBeLessThan(0.5);
    b.d = 0.8; run(270);
    expect(guard.weight).toBeGreaterThan(0.9);
    // After a reset of the detector (a new session) the guard starts over from the new frames.
    det.reset(); b.d = 1; run(2);
    expect(guard.deficit(0)).toBeCloseTo(0, 9);
  });
});

const slowTrials: SyntheticTrial[] = [
  { trial: '01_01', subject: 0, frames: 270, freq: 0.6, amp: 0.1 },
  { trial: '01_02', subject: 0, frames: 270, freq: 0.7, amp: 0.12, phase: 1 },
  { trial: '02_01', subject: 1, frames: 270, freq: 0.65, amp: 0.11, phase: 2 },
];
const fastTrials: SyntheticTrial[] = [
  { trial: '03_01', subject: 0, frames: 270, freq: 2.0, amp: 0.32 },
  { trial: '03_02', subject: 0, frames: 270, freq: 2.3, amp: 0.36, phase: 1 },
  { trial: '04_01', subject: 1, frames: 270, freq: 2.1, amp: 0.34, phase: 2 },
];

describe('Auto on synthetic activity databases', () => {
  const slow = syntheticMotionDb({ name: 'slow', trials: slowTrials });
  const fast = syntheticMotionDb({ name: 'fast', trials: fastTrials });
  // The user: trials of each kind that neither database holds.
  const user = syntheticMotionDb({ name: 'user', trials: [
    { trial: '09_01', subject: 0, frames: 360, freq: 0.66, amp: 0.115, phase: 0.4 },
    { trial: '09_02', subject: 0, frames: 360, freq: 2.15, amp: 0.33, phase: 2.5 },
  ] });

  it('names the activity of each held-out user and switches within 1.5 s when the user changes activity', () => {
    // No distance threshold: the default (20) is chosen for the shipped databases' units, not these.
    const params = { threshold: Infinity };
    const auto = new AutoSolver([{ name: 'slow', session: createEngine(slow, { params }) }, { name: 'fast', session: createEngine(fast, { params }) }]);
    auto.setBody({ height: 1.7, armSpan: 0 });
    const input = new Float64Array(INPUT_FLOATS), pose = new Float32Array(POSE_FLOATS), prev = new Float32Array(POSE_FLOATS);
    const prevEngines = [new Float32Array(POSE_FLOATS), new Float32Array(POSE_FLOATS)];
    const chosen: number[] = [];
    // The shown pose's step beyond the chosen engine's own step, worst over joints and frames.
    let worstExcess = -Infinity;
    for (let clip = 0; clip < 2; clip++) {
      for (let f = 0; f < 360; f++) {
        clipInputFrame(user, clip, f, input);
        input[IN_TIME] = (clip * 360 + f) / 90;
        auto.solve(input, pose);
        const c = auto.chosen;
        chosen.push(auto.detector.chosen);
        if (chosen.length > 1) {
          const e = auto.poses[c], pe = prevEngines[c];
          for (let j = 0; j < JOINT_COUNT; j++) {
            const shown = Math.hypot(pose[3 * j] - prev[3 * j], pose[3 * j + 1] - prev[3 * j + 1], pose[3 * j + 2] - prev[3 * j + 2]);
            const own = Math.hypot(e[3 * j] - pe[3 * j], e[3 * j + 1] - pe[3 * j + 1], e[3 * j + 2] - pe[3 * j + 2]);
            worstExcess = Math.max(worstExcess, shown - own);
          }
        }
        prev.set(pose);
        prevEngines[0].set(auto.poses[0]); prevEngines[1].set(auto.poses[1]);
      }
    }
    const slowShare = chosen.slice(0, 360).filter((c) => c === 0).length / 360;
    expect(slowShare).toBeGreaterThan(0.95);
    const firstFast = chosen.slice(360).indexOf(1);
    expect(firstFast).toBeGreaterThanOrEqual(0);
    expect(firstFast / 90).toBeLessThan(1.5);
    expect(chosen.slice(360 + firstFast).every((c) => c === 1)).toBe(true);
    // The switch crossfades: never more than 5 cm a frame beyond the chosen engine's own motion.
    expect(worstExcess).toBeLessThanOrEqual(CROSSFADE_MAX_STEP + 1e-6);
  });

  it('measures the nearest of the k matches: on a database window\'s own frame the distance is ~0', () => {
    // The user replays a clip the database holds; its windows start every strideFrames frames, and on those
    // frames one of the k matches is the frame itself. The mean over the k matches (the detector before)
    // is far from 0 there: 19 of 20 matches are other frames.
    // The database's own subject's height in its own convention (no head-to-head scaling, which is for the app's
    // eyes + 0.10 m height): the user's features are then at the database's scale exactly.
    const e = createEngine(slow, { params: { threshold: Infinity, headScale: false } });
    e.setBody({ height: referenceHeight(slow), armSpan: 0 });
    const input = new Float64Array(INPUT_FLOATS), pose = new Float32Array(POSE_FLOATS), out = new Float64Array(2);
    const scale = pooledScale([slow, fast]);
    let exact = 0, frames = 0;
    for (let f = 0; f < 120; f++) {
      clipInputFrame(slow, 0, f, input);
      input[IN_TIME] = f / 90;
      e.solve(input, pose);
      if (f < 20) continue;
      e.accentuator.matchDistanceIn(scale, out, 0);
      frames++;
      if (out[0] < 1e-3 && out[1] < 1e-3) exact++;
    }
    expect(exact).toBeGreaterThanOrEqual(Math.floor(frames / slow.meta.strideFrames));
  });

  it('pools the databases\' normalisation in body heights', () => {
    const s = pooledScale([slow, fast]);
    expect(s.length).toBe(81);
    for (const v of s) expect(v).toBeGreaterThan(0);
  });

  it('weighs velocity 6× positions and accelerations in the shared metric (round 3; round 2 3×)', () => {
    // Dividing a dimension by √w weighs its squared difference by w: the same difference in each database's
    // own units costs 6× in a velocity dimension what it costs in a position or an acceleration one.
    const s = pooledScale([slow]), w = pooledScale([slow], [1, 1, 1]);
    for (let i = 0; i < 81; i++) {
      const weight = (w[i] / s[i]) ** 2;
      expect(weight).toBeCloseTo(i >= 27 && i < 54 ? 3 : 0.5, 5);
    }
    const ratio = ((w[30] / s[30]) ** 2) / ((w[3] / s[3]) ** 2);
    expect(ratio).toBeCloseTo(6, 5);
  });
});
