// The engine host: what the engine Worker keeps between messages — the source that answers frames (one
// database's engine, or Auto over the activity databases), the parameters, body and exclusion in force,
// the last second of input (a new source is warmed on it) and the crossfade from the previous source's
// pose, and the search trees still to be built (a new engine answers at once through the exact brute-force
// scan; the host builds one hand's tree per upgradeNext() between frames). Pure TypeScript: the Worker
// (src/worker/engine.worker.ts) drives it from messages, and the offline re-run of a recording
// (eval/recording.ts) drives it from the recording's solver trace — upgrades included, at the frames they
// happened — so both run the very same state machine and a recorded session re-computes bit for bit.
import type { MotionDatabase } from './dbtypes.ts';
import { createEngine, type EngineSession } from './session.ts';
import { AutoSolver } from './auto.ts';
import { Crossfade } from './crossfade.ts';
import { InputHistory } from './input-history.ts';
import { POSE_FLOATS } from './skeleton.ts';
import { IN_TIME, type BodyCalibration } from './types.ts';
import { footStateBits } from './foot-lock.ts';

/** What answers frames: one database's engine, or Auto over the activity databases. */
export interface HostSource { solver: EngineSession | AutoSolver; name: string; windows: number; backend: string; auto: AutoSolver | null; engine: EngineSession | null }

export type Exclusion = { clip: number | null; from?: number; to?: number };

export class EngineHost {
  source: HostSource | null = null;
  params: Record<string, unknown> = {};
  body: BodyCalibration | null = null;
  exclude: Exclusion = { clip: null };
  readonly crossfade = new Crossfade();
  readonly history = new InputHistory(90);
  /** The current source's sessions whose search trees are still to be built. */
  private deferred: EngineSession[] = [];
  private readonly solved = new Float32Array(POSE_FLOATS);

  /** One database's engine with the parameters and body in force; its trees are built later (upgradeNext). */
  engineFor(db: MotionDatabase): EngineSession {
    const { crossfadeSeconds: _c, ...engineParams } = this.params;
    const e = createEngine(db, { params: engineParams, backend: (this.params.backend as string) || undefined, deferIndex: true });
    if (this.body) e.setBody(this.body);
    return e;
  }

  /** A loaded database takes over (the exclusion in force applies to it). */
  useDatabase(db: MotionDatabase): HostSource {
    const next = this.engineFor(db);
    if (this.exclude.clip !== null) next.excludeClip(this.exclude.clip, this.exclude.from, this.exclude.to);
    return this.activate({ solver: next, name: db.meta.name, windows: db.windows, backend: next.backend, auto: null, engine: next });
  }

  /** Auto over these activity databases takes over. */
  useAuto(loaded: ReadonlyArray<{ name: string; db: MotionDatabase }>): HostSource {
    const auto = new AutoSolver(loaded.map((l) => ({ name: l.name, session: this.engineFor(l.db) })), { crossfadeSeconds: this.crossfadeSeconds() });
    const windows = loaded.reduce((n, l) => n + l.db.windows, 0);
    return this.activate({ solver: auto, name: 'auto', windows, backend: auto.activities[0].session.backend, auto, engine: null });
  }

  /** Makes `next` the source: warmed on the recent input, then faded in from what is on screen. */
  private activate(next: HostSource): HostSource {
    this.history.replay(next.solver, this.solved);
    if (this.source) this.crossfade.begin();
    this.source = next;
    this.deferred = next.auto ? next.auto.activities.map((a) => a.session) : next.engine ? [next.engine] : [];
    return next;
  }

  /** The first session still waiting for a tree, or null. A plain loop: the Worker asks every frame, allocation-free. */
  private pendingSession(): EngineSession | null {
    const d = this.deferred;
    for (let i = 0; i < d.length; i++) if (d[i].indexPending) return d[i];
    return null;
  }

  /** Whether a search tree is still to be built (new engine, new parameters, new exclusion). */
  get indexPending(): boolean { return this.pendingSession() !== null; }

  /** Builds the next pending hand's tree (one per call, so frames run in between); false when none was. */
  upgradeNext(): boolean {
    const e = this.pendingSession();
    if (!e) return false;
    e.upgradeIndex();
    return true;
  }

  private crossfadeSeconds(): number | undefined {
    const s = this.params.crossfadeSeconds;
    return typeof s === 'number' ? s : undefined;
  }

  setParams(p: Record<string, unknown>): void {
    this.params = { ...this.params, ...p };
    const { crossfadeSeconds: c, ...rest } = p;
    if (typeof c === 'number') { this.crossfade.setSeconds(c); this.source?.auto?.crossfade.setSeconds(c); }
    if (Object.keys(rest).length) this.source?.solver.setParams(rest);
  }

  setBody(body: BodyCalibration): void { this.body = body; this.source?.solver.setBody(body); }

  setExclude(x: Exclusion): void { this.exclude = x; this.source?.engine?.excludeClip(x.clip, x.from, x.to); }

  reset(): void { this.source?.solver.reset(); this.history.clear(); this.crossfade.reset(); }

  /**
   * One input frame: kept for warming the next source, and answered by the source (crossfaded from the
   * previous source's pose while a fade runs). False, with `pose` untouched, when there is no source yet.
   */
  solve(input: Float64Array, pose: Float32Array): boolean {
    this.history.push(input);
    if (!this.source) return false;
    this.source.solver.solve(input, this.solved);
    this.crossfade.apply(this.solved, input, IN_TIME, pose);
    return true;
  }

  get matchWeight(): number { return this.source?.solver.matchWeight ?? 0; }

  /** The matches' travel speed (m/s). */
  matchSpeed(): number {
    const s = this.source;
    return !s ? 0 : s.auto ? s.auto.matchSpeed : s.engine!.accentuator.matchSpeed;
  }

  /** The shown engine's foot-lock state (footStateBits). */
  feet(): number {
    const s = this.source;
    return !s ? 0 : footStateBits((s.auto ? s.auto.accentuator : s.engine!.accentuator).footLock);
  }
}
