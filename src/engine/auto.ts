// "Auto": the activity chosen for the user. One engine per activity database runs on every frame (so the
// one chosen next is already warm: its smoothing and history are the user's, not a cold start), the
// detector (detect.ts) picks the activity whose matches are nearest over a sliding window, and the shown
// pose crossfades (crossfade.ts) whenever the choice changes.
//
// Cost: the sum of the activity engines' frames (each its own search, blend and finish) plus the detector's
// second look at their k matches; nothing is allocated per frame.
import type { Accentuator } from './accentuate.ts';
import type { BodyCalibration, PoseSolver } from './types.ts';
import { IN_TIME } from './types.ts';
import { POSE_FLOATS } from './skeleton.ts';
import type { EngineSession, SessionParams } from './session.ts';
import { ActivityDetector, pooledScale, type DetectorParams } from './detect.ts';
import { Crossfade, DEFAULT_CROSSFADE_SECONDS } from './crossfade.ts';
import { OutOfActivityGuard } from './guard.ts';

export interface AutoActivity { name: string; session: EngineSession }

export interface AutoOptions {
  detector?: Partial<DetectorParams>;
  crossfadeSeconds?: number;
  /** The detector's shared per-dimension scale (default: pooledScale of the databases). */
  scale?: Float32Array;
}

export class AutoSolver implements PoseSolver {
  readonly activities: readonly AutoActivity[];
  readonly detector: ActivityDetector;
  readonly crossfade: Crossfade;
  /** Each activity engine's pose of the last frame (the shown one is the chosen one's, crossfaded). */
  readonly poses: readonly Float32Array[];
  private readonly sources;
  private shown = -1;
  /** −1: Auto chooses; else the activity the user chose, guarded (guard.ts). */
  private locked = -1;
  readonly guard: OutOfActivityGuard;

  constructor(activities: readonly AutoActivity[], opts: AutoOptions = {}) {
    if (activities.length === 0) throw new Error('Auto needs at least one activity database');
    this.activities = activities;
    this.sources = activities.map((a) => a.session.accentuator);
    this.detector = new ActivityDetector(activities.length, opts.scale ?? pooledScale(activities.map((a) => a.session.db)), opts.detector);
    this.guard = new OutOfActivityGuard(activities.length);
    this.crossfade = new Crossfade(opts.crossfadeSeconds ?? DEFAULT_CROSSFADE_SECONDS);
    this.poses = activities.map(() => new Float32Array(POSE_FLOATS));
  }

  /** Index of the activity shown (0 until the detector has decided). */
  get chosen(): number { return this.shown < 0 ? 0 : this.shown; }

  /**
   * Shows activity `i` whatever the detector says, gliding to the IK pose while the detector finds another
   * activity clearly nearer (the out-of-activity fallback, guard.ts); −1 lets Auto choose again.
   */
  lock(i: number): void {
    const next = i >= 0 && i < this.activities.length ? i : -1;
    if (next === this.locked) return;
    this.locked = next;
    this.guard.reset();
  }
  get lockedActivity(): number { return this.locked; }
  get chosenName(): string { return this.activities[this.chosen].name; }
  /** The chosen engine's last match weight. */
  get matchWeight(): number { return this.activities[this.chosen].session.matchWeight; }
  get matchSpeed(): number { return this.activities[this.chosen].session.accentuator.matchSpeed; }
  /** The chosen engine's accentuator (its foot lock's state is what the overlay shows). */
  get accentuator(): Accentuator { return this.activities[this.chosen].session.accentuator; }

  solve(input: Float64Array, out: Float32Array): void {
    for (let i = 0; i < this.activities.length; i++) this.activities[i].session.solve(input, this.poses[i]);
    this.detector.update(this.sources, input, IN_TIME);
    const d = this.detector.chosen;
    const c = this.locked >= 0 ? this.locked : d < 0 ? 0 : d;
    if (c !== this.shown) {
      if (this.shown >= 0) this.crossfade.begin();
      this.shown = c;
    }
    if (this.locked >= 0) {
      this.guard.update(this.detector, this.locked, input, IN_TIME);
      this.guard.mix(this.poses[c], this.activities[c].session.accentuator.ik, this.guarded);
      this.crossfade.apply(this.guarded, input, IN_TIME, out);
    } else this.crossfade.apply(this.poses[c], input, IN_TIME, out);
  }
  private readonly guarded = new Float32Array(POSE_FLOATS);

  reset(): void {
    for (const a of this.activities) a.session.reset();
    this.detector.reset();
    this.crossfade.reset();
    this.guard.reset();
    this.shown = -1;
  }

  setBody(body: BodyCalibration): void { for (const a of this.activities) a.session.setBody(body); }
  setParams(p: SessionParams): void { for (const a of this.activities) a.session.setParams(p); }
}
