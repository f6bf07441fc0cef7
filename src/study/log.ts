// The study log: an append-only list of events, each written in its own IndexedDB transaction as it
// happens (src/app/study/store.ts) and sent to the experimenter's console. The current step is never
// stored; it is derived by replaying the log (deriveState), so a reload resumes exactly where the last
// written event left off and nothing is ever overwritten — a changed answer is a new event.
import { EMBODIMENT_ITEM_IDS, PREFERENCE_QUESTIONS } from './questionnaire.ts';
import type { Step } from './plan.ts';

export type StudyEventType =
  | 'session-start' | 'step-start' | 'step-end' | 'block-start' | 'block-end' | 'block-interrupted'
  | 'answer' | 'pause' | 'resume' | 'skip' | 'annotation';

export interface StudyEvent {
  /** Unique across devices: participant, session and sequence number (duplicates are recognised by it). */
  id: string;
  participant: string;
  /** A page load; a resume after a reload is a new session of the same participant. */
  session: string;
  seq: number;
  type: StudyEventType;
  step: number;
  /** Wall clock, ISO 8601, and milliseconds since the session started (performance.now()). */
  wall: string;
  t: number;
  item?: string;
  value?: number | string;
  note?: string;
  protocol: string;
  appVersion: string;
  configHash: string;
}

export interface StudyState {
  /** The step the participant is on (plan.length − 1 is 'done'). */
  step: number;
  /** Latest answer per step and item. */
  answers: Map<number, Map<string, number | string>>;
  /** A block was started on the current step and has not ended (a reload mid-block leaves this set). */
  blockOpen: boolean;
  /** Block started at (session time of the block-start event) and in which session. */
  blockStartedAt: { session: string; t: number } | null;
  paused: boolean;
  /** Steps whose block was interrupted at least once (marked in the log and in the export). */
  interrupted: Set<number>;
  lastSeq: number;
}

/** Items a questionnaire step asks for. */
export function itemsOf(s: Step): readonly string[] {
  if (s.questions === 'preference') return PREFERENCE_QUESTIONS.map((q) => q.id);
  if (s.questions === 'embodiment') return EMBODIMENT_ITEM_IDS;
  return [];
}

/** Removes repeated events (the same id received twice, e.g. re-sent after a reconnect) and orders them. */
export function dedupeEvents(events: readonly StudyEvent[]): StudyEvent[] {
  const seen = new Map<string, StudyEvent>();
  for (const e of events) if (!seen.has(e.id)) seen.set(e.id, e);
  // seq grows across the sessions of one participant (each session continues from the last written event).
  return [...seen.values()].sort((a, b) => a.seq - b.seq);
}

/** Replays a participant's log over their plan. */
export function deriveState(plan: readonly Step[], events: readonly StudyEvent[]): StudyState {
  const st: StudyState = { step: 0, answers: new Map(), blockOpen: false, blockStartedAt: null, paused: false, interrupted: new Set(), lastSeq: -1 };
  for (const e of dedupeEvents(events)) {
    st.lastSeq = Math.max(st.lastSeq, e.seq);
    switch (e.type) {
      case 'answer': {
        if (e.item === undefined || e.value === undefined) break;
        let m = st.answers.get(e.step);
        if (!m) st.answers.set(e.step, (m = new Map()));
        m.set(e.item, e.value);
        break;
      }
      case 'block-start': if (e.step === st.step) { st.blockOpen = true; st.blockStartedAt = { session: e.session, t: e.t }; } break;
      case 'block-end': if (e.step === st.step) { st.blockOpen = false; } break;
      case 'block-interrupted': st.interrupted.add(e.step); if (e.step === st.step) { st.blockOpen = false; st.blockStartedAt = null; } break;
      case 'pause': st.paused = true; break;
      case 'resume': st.paused = false; break;
      case 'step-end': case 'skip':
        if (e.step >= st.step) { st.step = Math.min(plan.length - 1, e.step + 1); st.blockOpen = false; st.blockStartedAt = null; }
        break;
      default: break;
    }
  }
  return st;
}

/** True when the questionnaire of `step` has an answer for every item. */
export function questionnaireComplete(plan: readonly Step[], st: StudyState, step: number): boolean {
  const items = itemsOf(plan[step]);
  const m = st.answers.get(step);
  return items.every((i) => m?.has(i));
}

/** Creates the events of one session with increasing sequence numbers and unique ids. */
export class EventFactory {
  private seq: number;
  constructor(
    private readonly base: Pick<StudyEvent, 'participant' | 'session' | 'protocol' | 'appVersion' | 'configHash'>,
    lastSeq: number,
    private readonly clock: { wall: () => string; now: () => number },
  ) { this.seq = lastSeq + 1; }

  make(type: StudyEventType, step: number, extra: Partial<Pick<StudyEvent, 'item' | 'value' | 'note'>> = {}): StudyEvent {
    const seq = this.seq++;
    return { ...this.base, id: `${this.base.participant}:${this.base.session}:${seq}`, seq, type, step, wall: this.clock.wall(), t: this.clock.now(), ...extra };
  }
}
