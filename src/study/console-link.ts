// What the headset's study and the experimenter's console say to each other through the relay. Headset →
// console: the participant's configuration ('hello') and every study event, as 'study' events of the pose
// stream (docs/stream-format.md). Console → headset: small JSON objects over the relay's console back
// channel (docs/relay.md): acknowledgements of stored events, the experimenter's commands, and 'hello'
// (a console joined: send me what I have not acknowledged). Pure: parsed and checked here, used by both ends.
import { parseStudyConfig, type StudyConfig } from './config.ts';
import type { StudyEvent, StudyEventType } from './log.ts';

export type ConsoleCommand = 'start' | 'pause' | 'resume' | 'skip' | 'annotate';
export const CONSOLE_COMMANDS: readonly ConsoleCommand[] = ['start', 'pause', 'resume', 'skip', 'annotate'];

export type HeadsetToConsole =
  | { kind: 'hello'; participant: string; participantIndex: number; config: StudyConfig; appVersion: string }
  | { kind: 'event'; event: StudyEvent };

export type ConsoleToHeadset =
  | { kind: 'hello' }
  | { kind: 'ack'; ids: string[] }
  | { kind: 'command'; action: ConsoleCommand; note?: string };

/** Ids per acknowledgement, so that a message stays under the relay's 1 KiB control limit. */
export const ACK_BATCH = 12;
/** Longest annotation the console sends (the relay's control limit). */
export const MAX_NOTE = 400;

const EVENT_TYPES: readonly StudyEventType[] = ['session-start', 'step-start', 'step-end', 'block-start', 'block-end', 'block-interrupted', 'answer', 'pause', 'resume', 'skip', 'annotation'];

export function isStudyEvent(x: unknown): x is StudyEvent {
  const e = x as StudyEvent;
  return !!e && typeof e === 'object' && typeof e.id === 'string' && typeof e.participant === 'string' && typeof e.session === 'string'
    && Number.isInteger(e.seq) && Number.isInteger(e.step) && (EVENT_TYPES as readonly string[]).includes(e.type)
    && typeof e.wall === 'string' && typeof e.t === 'number' && typeof e.configHash === 'string';
}

/** A console message as the headset receives it, or null when it is not one (ignored, never trusted). */
export function parseConsoleMessage(body: unknown): ConsoleToHeadset | null {
  const b = body as Record<string, unknown>;
  if (!b || typeof b !== 'object') return null;
  if (b.kind === 'hello') return { kind: 'hello' };
  if (b.kind === 'ack' && Array.isArray(b.ids) && b.ids.length <= ACK_BATCH && b.ids.every((i) => typeof i === 'string')) return { kind: 'ack', ids: b.ids as string[] };
  if (b.kind === 'command' && (CONSOLE_COMMANDS as readonly unknown[]).includes(b.action) && (b.note === undefined || (typeof b.note === 'string' && b.note.length <= MAX_NOTE)))
    return { kind: 'command', action: b.action as ConsoleCommand, ...(typeof b.note === 'string' ? { note: b.note } : {}) };
  return null;
}

/** A stream 'study' event's data as the console receives it, or null. */
export function parseHeadsetMessage(data: unknown): HeadsetToConsole | null {
  const d = data as Record<string, unknown>;
  if (!d || typeof d !== 'object') return null;
  if (d.kind === 'event' && isStudyEvent(d.event)) return { kind: 'event', event: d.event };
  if (d.kind === 'hello' && typeof d.participant === 'string' && Number.isInteger(d.participantIndex) && typeof d.appVersion === 'string') {
    try { return { kind: 'hello', participant: d.participant, participantIndex: d.participantIndex as number, appVersion: d.appVersion, config: parseStudyConfig(d.config) }; } catch { return null; }
  }
  return null;
}

/**
 * The headset's outbox: which events the console has not acknowledged, and which of them to (re)send now.
 * An event is sent at once; unacknowledged ones are sent again, oldest first, a few at a time, at most once
 * per `retryMs`, so a reconnect after a long outage catches up without flooding the relay's rate limit.
 */
export class Outbox {
  private readonly pending = new Map<string, { e: StudyEvent; sentAt: number }>();
  constructor(private readonly retryMs = 1500, private readonly perTick = 6) {}
  get size(): number { return this.pending.size; }
  add(e: StudyEvent, now: number): void { this.pending.set(e.id, { e, sentAt: now }); }
  ack(ids: readonly string[]): number { let n = 0; for (const id of ids) if (this.pending.delete(id)) n++; return n; }
  /** Forget when each was sent (a console joined or the relay came back: everything is due). */
  due(): void { for (const p of this.pending.values()) p.sentAt = -Infinity; }
  /** The events to send again now; marks them sent. */
  resend(now: number): StudyEvent[] {
    const out: StudyEvent[] = [];
    const all = [...this.pending.values()].sort((a, b) => a.e.seq - b.e.seq);
    for (const p of all) {
      if (out.length >= this.perTick) break;
      if (now - p.sentAt >= this.retryMs) { p.sentAt = now; out.push(p.e); }
    }
    return out;
  }
}
