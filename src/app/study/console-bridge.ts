// The headset's end of the experimenter's console: every study event goes out through the pose stream
// (and so through the relay) the moment it is stored; the console stores it and acknowledges it; what is
// not acknowledged is sent again after a reconnect or a relay restart (study/console-link.ts Outbox). The
// console's commands (start, pause, resume, skip, annotate) reach the runner here. Nothing here is ever
// awaited by the participant's flow: the IndexedDB copy is the one that must not be lost.
import { ACK_BATCH, Outbox, parseConsoleMessage, type HeadsetToConsole } from '../../study/console-link.ts';
import type { StudyEvent } from '../../study/log.ts';
import type { StudyEventMirror, StudyRunner } from '../../study/runner.ts';
import type { IdbStudyStore } from './idb-store.ts';
import type { RelaySender } from '../relay-client.ts';

export class ConsoleBridge implements StudyEventMirror {
  readonly outbox = new Outbox();
  runner: StudyRunner | null = null;
  acked = 0;
  commands = 0;
  /** The most events ever waiting for an acknowledgement at once (tests: an outage did pile them up). */
  peakUnacked = 0;
  /** Events sent again after their first send (after an outage or a console joining). */
  resent = 0;
  private helloAt = -Infinity;
  private wasOpen = false;

  constructor(
    private readonly emit: (data: HeadsetToConsole) => void,
    private readonly relay: RelaySender,
    private readonly store: IdbStudyStore,
    private readonly hello: () => HeadsetToConsole | null,
  ) {
    relay.onConsole = (body) => { void this.onConsole(body); };
  }

  /** Events written before this page loaded that no console acknowledged yet (a reload, a crash). */
  async restore(participant: string): Promise<void> {
    for (const e of await this.store.unacked(participant)) this.outbox.add(e, -Infinity);
  }

  send(e: StudyEvent): void {
    this.outbox.add(e, performance.now());
    this.peakUnacked = Math.max(this.peakUnacked, this.outbox.size);
    this.emit({ kind: 'event', event: e });
  }

  /** Once a frame: after a reconnect, or while a console listens, send what is still unacknowledged. */
  tick(now: number): void {
    const open = this.relay.state === 'open';
    if (open && !this.wasOpen) { this.outbox.due(); this.helloAt = -Infinity; }
    this.wasOpen = open;
    if (!open || this.relay.spectators === 0) return;
    if (now - this.helloAt > 5000) { const h = this.hello(); if (h) this.emit(h); this.helloAt = now; }
    for (const e of this.outbox.resend(now)) { this.resent++; this.emit({ kind: 'event', event: e }); }
  }

  private async onConsole(body: Record<string, unknown>): Promise<void> {
    const m = parseConsoleMessage(body);
    if (!m) return;
    if (m.kind === 'hello') { this.outbox.due(); this.helloAt = -Infinity; return; }
    if (m.kind === 'ack') {
      const ids = m.ids.slice(0, ACK_BATCH);
      this.acked += this.outbox.ack(ids);
      const own = ids.filter((id) => this.runner && id.startsWith(`${this.runner.participant}:`));
      await this.store.markAcked(own.map((id) => ({ id, participant: this.runner!.participant })));
      return;
    }
    const r = this.runner;
    if (!r) return;
    this.commands++;
    if (m.action === 'start') await r.startBlock();
    else if (m.action === 'pause') await r.pause(m.note ?? 'experimenter');
    else if (m.action === 'resume') await r.resume(m.note ?? 'experimenter');
    else if (m.action === 'skip') await r.skip(m.note ?? 'experimenter');
    else if (m.action === 'annotate' && m.note) await r.annotate(m.note);
  }
}
