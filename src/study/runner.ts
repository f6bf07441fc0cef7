// The study as the participant lives it: which step is shown, the block timer, what "continue" may do.
// Everything the runner learns or decides is an event appended to the log first (await store.append) and
// only then shown, so the state on screen is always the state a reload would derive. No DOM, no three.js:
// the headset panel, the desktop page and the tests drive the same runner.
import { buildPlan, type Step } from './plan.ts';
import { configHash, participantId, type StudyConfig } from './config.ts';
import { deriveState, EventFactory, itemsOf, questionnaireComplete, type StudyEvent, type StudyEventType, type StudyState } from './log.ts';

/** Where events go: IndexedDB in the app (store.ts), an array in tests. append() resolves once durable. */
export interface StudyEventStore {
  append(e: StudyEvent): Promise<void>;
  events(participant: string): Promise<StudyEvent[]>;
}

/** Optional copy to the experimenter's console (through the relay); never awaited by the participant's flow. */
export interface StudyEventMirror { send(e: StudyEvent): void }

export interface RunnerClock { wall(): string; now(): number }

export class StudyRunner {
  readonly plan: Step[];
  readonly participant: string;
  state!: StudyState;
  private factory!: EventFactory;
  /** This participant's log as stored: read once at open, then appended to after each durable write. */
  private log: StudyEvent[] = [];
  private listeners: Array<() => void> = [];

  private constructor(
    readonly config: StudyConfig,
    readonly participantIndex: number,
    private readonly store: StudyEventStore,
    private readonly clock: RunnerClock,
    private readonly appVersion: string,
    private readonly mirror: StudyEventMirror | null,
  ) {
    this.plan = buildPlan(config, participantIndex);
    this.participant = participantId(config, participantIndex);
  }

  /** Opens (or resumes) a participant: replays their log; a block left open by a crash is marked interrupted and restarts. */
  static async open(o: { config: StudyConfig; participantIndex: number; store: StudyEventStore; clock: RunnerClock; appVersion: string; session: string; mirror?: StudyEventMirror | null }): Promise<StudyRunner> {
    const r = new StudyRunner(o.config, o.participantIndex, o.store, o.clock, o.appVersion, o.mirror ?? null);
    const past = await o.store.events(r.participant);
    r.log = past;
    r.state = deriveState(r.plan, past);
    r.factory = new EventFactory({ participant: r.participant, session: o.session, protocol: o.config.protocol, appVersion: o.appVersion, configHash: configHash(o.config) }, r.state.lastSeq, o.clock);
    await r.write(past.length ? 'resume' : 'session-start', r.state.step, past.length ? { note: 'page loaded' } : {});
    if (r.state.blockOpen) await r.write('block-interrupted', r.state.step, { note: 'the page was reloaded during the block; it restarts' });
    return r;
  }

  onChange(f: () => void): void { this.listeners.push(f); }
  get step(): Step { return this.plan[this.state.step]; }
  get done(): boolean { return this.step.kind === 'done'; }

  /** Seconds left in the running block (the full length before it starts). */
  remaining(): number {
    const s = this.step;
    if (!s.seconds) return 0;
    const b = this.state.blockStartedAt;
    if (!this.state.blockOpen || !b) return s.seconds;
    return Math.max(0, s.seconds - (this.clock.now() - b.t) / 1000);
  }

  /** True when "continue" is allowed: a timed step has run out, a questionnaire is complete, or the step is untimed. */
  canContinue(): boolean {
    const s = this.step;
    if (s.kind === 'done') return false;
    if (this.state.paused) return false;
    if (s.seconds > 0) return this.state.blockOpen && this.remaining() <= 0;
    if (s.questions) return questionnaireComplete(this.plan, this.state, s.index);
    return true;
  }

  async startBlock(): Promise<void> {
    if (this.step.seconds > 0 && !this.state.blockOpen && !this.state.paused) await this.write('block-start', this.state.step);
  }

  async answer(item: string, value: number | string): Promise<void> {
    const s = this.step;
    if (!itemsOf(s).includes(item)) throw new Error(`step ${s.index} (${s.label}) has no item ${item}`);
    await this.write('answer', s.index, { item, value });
  }

  async continue(): Promise<boolean> {
    if (!this.canContinue()) return false;
    const s = this.step;
    if (s.seconds > 0) await this.write('block-end', s.index);
    await this.write('step-end', s.index);
    return true;
  }

  // The experimenter's controls (from the console through the relay, or the desktop page).
  async pause(note = ''): Promise<void> { if (!this.state.paused) await this.write('pause', this.state.step, { note }); }
  async resume(note = ''): Promise<void> { if (this.state.paused) await this.write('resume', this.state.step, { note }); }
  async skip(note = ''): Promise<void> { if (!this.done) await this.write('skip', this.state.step, { note }); }
  async annotate(note: string): Promise<void> { await this.write('annotation', this.state.step, { note }); }

  /** Every event the store holds for this participant (for export). */
  async events(): Promise<StudyEvent[]> { return this.store.events(this.participant); }

  private async write(type: StudyEventType, step: number, extra: Partial<Pick<StudyEvent, 'item' | 'value' | 'note'>> = {}): Promise<void> {
    const e = this.factory.make(type, step, extra);
    await this.store.append(e);
    this.mirror?.send(e);
    this.log.push(e);
    this.state = deriveState(this.plan, this.log);
    for (const f of this.listeners) f();
  }
}

/** An in-memory store (tests, and the crowd page's fallback when IndexedDB is unavailable). */
export class MemoryStudyStore implements StudyEventStore {
  readonly all: StudyEvent[] = [];
  async append(e: StudyEvent): Promise<void> {
    if (this.all.some((x) => x.id === e.id)) throw new Error(`event ${e.id} already stored`);
    this.all.push(e);
  }
  async events(participant: string): Promise<StudyEvent[]> { return this.all.filter((e) => e.participant === participant).sort((a, b) => a.seq - b.seq); }
}
