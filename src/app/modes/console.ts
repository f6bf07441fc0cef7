// The experimenter's console (`/?console=CODE`, a desktop tab): the spectator view of the participant's
// room (both avatars, the participant's-view camera) plus the study: the participant's progress, the
// event log, the commands start / pause / resume / skip / annotate, and a copy of every study event in this
// browser's IndexedDB (a database of its own), each acknowledged to the headset once stored. Its export is
// the same data file as the headset's (src/study/export.ts): either copy gives the same analysis.
import { SpectateMode } from './spectate.ts';
import { IdbStudyStore } from '../study/idb-store.ts';
import { download } from '../study/active-config.ts';
import { ACK_BATCH, MAX_NOTE, parseHeadsetMessage, type ConsoleCommand, type ConsoleToHeadset } from '../../study/console-link.ts';
import { buildPlan, type Step } from '../../study/plan.ts';
import { deriveState, type StudyEvent } from '../../study/log.ts';
import { answerRows, makeDataFile, toCsv } from '../../study/export.ts';
import type { StudyConfig } from '../../study/config.ts';
import type { Core } from '../core/core.ts';
import type { FrameContext, FrameSink, FrameSource, Mode } from '../core/types.ts';
import type { StatusLine } from '../panel.ts';
import type { StreamEvent } from '../../stream/format.ts';

export const CONSOLE_DB_NAME = 'coolmoves-study-console';

export class ConsoleMode implements Mode {
  readonly spectate: SpectateMode;
  private store: IdbStudyStore | null = null;
  private meta: { participant: string; participantIndex: number; config: StudyConfig; appVersion: string } | null = null;
  private plan: Step[] = [];
  private events: StudyEvent[] = [];
  private toAck: string[] = [];
  /** Commands pressed while the relay was unreachable, sent in order once it is back (never dropped). */
  private commands: Array<Extract<ConsoleToHeadset, { kind: 'command' }>> = [];
  private received = 0;
  private duplicates = 0;
  private wasOpen = false;
  private readonly box: HTMLElement;
  private readonly text: HTMLElement;
  private readonly logEl: HTMLElement;

  constructor(private readonly core: Core, readonly code: string) {
    this.spectate = new SpectateMode(core, code);
    ({ box: this.box, text: this.text, log: this.logEl } = this.buildPanel());
  }

  get source(): FrameSource { return this.spectate.source; }
  get sinks(): readonly FrameSink[] { return this.spectate.sinks; }

  async start(): Promise<void> {
    this.store = await IdbStudyStore.open(CONSOLE_DB_NAME);
    const prev = this.spectate.receiver.onEvent;
    this.spectate.receiver.onEvent = (e) => { prev?.(e); if (e.type === 'study') void this.onStudy(e); };
    setInterval(() => this.flushOutbox(), 200);
    await this.spectate.start();
    this.render();
  }

  afterFrame(_ctx: FrameContext): void {
    const relay = this.spectate.relay!;
    const open = relay.state === 'open';
    // On every (re)connection: ask the headset for what this console has not acknowledged.
    if (open && !this.wasOpen) relay.sendConsole({ kind: 'hello' });
    this.wasOpen = open;
  }

  statusLines(): StatusLine[] { return this.spectate.statusLines(); }
  activate(id: string): void { this.spectate.activate(id); }

  describe(): Record<string, unknown> {
    const st = this.meta ? deriveState(this.plan, this.events) : null;
    return {
      ...this.spectate.describe(),
      console: {
        participant: this.meta?.participant ?? null, events: this.events.length, received: this.received, duplicates: this.duplicates,
        queued: this.commands.length,
        step: st?.step ?? null, kind: st ? this.plan[st.step]?.kind : null,
        answers: st ? [...st.answers.values()].reduce((n, m) => n + m.size, 0) : 0,
      },
    };
  }

  // ---- study events ----

  private async onStudy(e: StreamEvent): Promise<void> {
    const m = parseHeadsetMessage(e.data);
    if (!m || !this.store) return;
    if (m.kind === 'hello') {
      if (!this.meta || this.meta.participant !== m.participant) {
        this.meta = m;
        this.plan = buildPlan(m.config, m.participantIndex);
        await this.store.rememberParticipant({ participant: m.participant, participantIndex: m.participantIndex, config: m.config, appVersion: m.appVersion, started: new Date().toISOString() });
        this.events = await this.store.events(m.participant);
      }
      this.render();
      return;
    }
    this.received++;
    const fresh = await this.store.receive(m.event);
    if (!fresh) this.duplicates++;
    else if (this.meta && m.event.participant === this.meta.participant) this.events = await this.store.events(this.meta.participant);
    // Acknowledge once stored, duplicates too (the headset may have missed the first acknowledgement).
    this.toAck.push(m.event.id);
    this.render();
  }

  /** Queued commands first (in the order pressed), then acknowledgements; whatever the relay refuses waits. */
  private flushOutbox(): void {
    const relay = this.spectate.relay!;
    while (this.commands.length) {
      if (!relay.sendConsole(this.commands[0])) return;
      this.commands.shift();
      this.render();
    }
    while (this.toAck.length) {
      const ids = this.toAck.slice(0, ACK_BATCH);
      if (!relay.sendConsole({ kind: 'ack', ids })) return;
      this.toAck.splice(0, ids.length);
    }
  }

  /** Sends a command now, or queues it when the relay cannot take it (the panel shows it waiting). */
  private command(action: ConsoleCommand, note?: string): void {
    this.commands.push({ kind: 'command', action, ...(note ? { note: note.slice(0, MAX_NOTE) } : {}) });
    this.flushOutbox();
    this.render();
  }

  // ---- the panel ----

  private buildPanel(): { box: HTMLElement; text: HTMLElement; log: HTMLElement } {
    const box = document.createElement('div');
    box.id = 'study-console';
    box.style.cssText = 'position:fixed;left:10px;bottom:34px;width:430px;background:rgba(16,20,28,.88);padding:8px 10px;border-radius:8px;font:12px/1.45 sans-serif;color:#e6e6e6';
    const text = document.createElement('div'); text.style.whiteSpace = 'pre';
    const buttons = document.createElement('div');
    for (const a of ['start', 'pause', 'resume', 'skip'] as const) {
      const b = document.createElement('button'); b.textContent = a[0].toUpperCase() + a.slice(1); b.dataset.command = a;
      b.onclick = () => this.command(a); buttons.append(b);
    }
    const note = document.createElement('input'); note.placeholder = 'annotation'; note.id = 'console-note'; note.maxLength = MAX_NOTE;
    const ann = document.createElement('button'); ann.textContent = 'Annotate'; ann.dataset.command = 'annotate';
    ann.onclick = () => { if (note.value.trim()) { this.command('annotate', note.value.trim()); note.value = ''; } };
    const exp = document.createElement('button'); exp.textContent = 'Export JSON'; exp.id = 'console-export';
    exp.onclick = () => { const f = this.dataFile(); if (f) download(`${f.participant}.json`, JSON.stringify(f, null, 1) + '\n'); };
    const csv = document.createElement('button'); csv.textContent = 'CSV';
    csv.onclick = () => { const f = this.dataFile(); if (f) download(`${f.participant}.csv`, toCsv(answerRows(f)), 'text/csv'); };
    buttons.append(note, ann, exp, csv);
    const log = document.createElement('div'); log.style.cssText = 'max-height:150px;overflow:auto;font:11px/1.35 monospace;margin-top:4px';
    box.append(text, buttons, log);
    document.body.append(box);
    return { box, text, log };
  }

  dataFile() {
    const m = this.meta;
    return m ? makeDataFile(m.config, m.participantIndex, m.participant, m.appVersion, this.events) : null;
  }

  private render(): void {
    const m = this.meta;
    const waiting = this.commands.length ? `\n${this.commands.map((c) => c.action).join(', ')} waiting for the relay (sent when it is back)` : '';
    if (!m) { this.text.textContent = `Study console · room ${this.code}\nwaiting for a study in this room…${waiting}`; return; }
    const st = deriveState(this.plan, this.events);
    const s = this.plan[st.step];
    const answers = [...st.answers.values()].reduce((n, x) => n + x.size, 0);
    const lastStart = [...this.events].reverse().find((e) => e.type === 'block-start' && e.step === st.step);
    const left = st.blockOpen && lastStart && s.seconds ? Math.max(0, s.seconds - (Date.now() - Date.parse(lastStart.wall)) / 1000) : null;
    this.text.textContent = [
      `Study console · room ${this.code} · ${m.config.name}`,
      `${m.participant} · step ${st.step + 1} of ${this.plan.length}: ${s.label}${s.condition !== 'both' ? ` (${s.condition})` : s.coolmovesSide ? ` (CoolMoves ${s.coolmovesSide})` : ''}`,
      `${st.paused ? 'PAUSED · ' : ''}${left !== null ? `block running, ~${Math.ceil(left)} s left · ` : ''}${answers} answers · ${this.events.length} events stored (${this.duplicates} duplicates ignored)`,
    ].join('\n') + waiting;
    this.logEl.textContent = this.events.slice(-12).reverse().map((e) => `${e.wall.slice(11, 19)} #${e.seq} ${e.type} step ${e.step}${e.item ? ` ${e.item}=${e.value}` : ''}${e.note ? ` “${e.note}”` : ''}`).join('\n');
  }
}
