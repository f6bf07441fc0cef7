// The study log in IndexedDB (through `idb`): one object store of events keyed by their unique id, each
// event written in its own transaction and awaited before the runner moves on, so a crash or a Quest
// that kills the tab loses nothing that was shown as done. `add`, never `put`: an event is never
// overwritten, and a duplicate (the console receiving a re-sent event) is recognised by its id.
import { openDB, type DBSchema, type IDBPDatabase } from 'idb';
import type { StudyEvent } from '../../study/log.ts';
import type { StudyConfig } from '../../study/config.ts';

/** Which configuration and participant number a participant ran under, so their log exports as a self-contained file. */
export interface ParticipantMeta { participant: string; participantIndex: number; config: StudyConfig; appVersion: string; started: string }
import type { StudyEventStore } from '../../study/runner.ts';

interface StudySchema extends DBSchema {
  events: { key: string; value: StudyEvent; indexes: { participant: string } };
  /** Ids the experimenter's console has acknowledged: kept apart so that an event record is never rewritten. */
  acks: { key: string; value: { id: string; participant: string }; indexes: { participant: string } };
  participants: { key: string; value: ParticipantMeta };
}

export const STUDY_DB_NAME = 'coolmoves-study';

export class IdbStudyStore implements StudyEventStore {
  private constructor(private readonly db: IDBPDatabase<StudySchema>) {}

  /** `name` lets the experimenter's console keep its copy apart from a headset log in the same browser. */
  static async open(name = STUDY_DB_NAME): Promise<IdbStudyStore> {
    const db = await openDB<StudySchema>(name, 1, {
      upgrade(d) {
        const s = d.createObjectStore('events', { keyPath: 'id' });
        s.createIndex('participant', 'participant');
        d.createObjectStore('acks', { keyPath: 'id' }).createIndex('participant', 'participant');
        d.createObjectStore('participants', { keyPath: 'participant' });
      },
    });
    return new IdbStudyStore(db);
  }

  async append(e: StudyEvent): Promise<void> {
    const tx = this.db.transaction('events', 'readwrite', { durability: 'strict' });
    await Promise.all([tx.store.add({ ...e }), tx.done]);
  }

  /** Stores an event received from elsewhere; false when it was already there (a duplicate). */
  async receive(e: StudyEvent): Promise<boolean> {
    try { await this.append(e); return true; } catch (err) {
      if ((err as DOMException)?.name === 'ConstraintError') return false;
      throw err;
    }
  }

  async events(participant: string): Promise<StudyEvent[]> {
    const all = await this.db.getAllFromIndex('events', 'participant', participant);
    return all.sort((a, b) => a.seq - b.seq);
  }

  async participants(): Promise<string[]> {
    // One step per distinct participant of the index, without reading the events themselves.
    const out: string[] = [];
    for (let c = await this.db.transaction('events').store.index('participant').openKeyCursor(null, 'nextunique'); c; c = await c.continue()) out.push(c.key);
    return out;
  }

  /** Written once when a participant starts; a second call for the same participant keeps the first. */
  async rememberParticipant(m: ParticipantMeta): Promise<void> {
    const tx = this.db.transaction('participants', 'readwrite', { durability: 'strict' });
    if (!(await tx.store.get(m.participant))) await tx.store.add(m);
    await tx.done;
  }

  async participantMeta(participant: string): Promise<ParticipantMeta | undefined> { return this.db.get('participants', participant); }

  /** The console acknowledged these events: they need no re-send after a reconnect. */
  async markAcked(events: ReadonlyArray<Pick<StudyEvent, 'id' | 'participant'>>): Promise<void> {
    const tx = this.db.transaction('acks', 'readwrite');
    await Promise.all([...events.map((e) => tx.store.put({ id: e.id, participant: e.participant })), tx.done]);
  }

  async unacked(participant: string): Promise<StudyEvent[]> {
    const acked = new Set(await this.db.getAllKeysFromIndex('acks', 'participant', participant));
    return (await this.events(participant)).filter((e) => !acked.has(e.id));
  }
}
