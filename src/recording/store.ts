// Recordings in IndexedDB (through `idb`): per recording a metadata row (what the user edits: name…), a
// progress row (what the recorder updates: frames, duration…) and the record bytes in numbered chunks,
// written as they arrive (recorder.ts), so a tab that dies loses only the chunk it was filling. The
// recorder's commit is two blind puts (no read first) committed at once, so it needs no round trip
// through a busy page's event loop. A file export is the container header (container.ts) followed by
// the chunks in order.
import { openDB, unwrap, type DBSchema, type IDBPDatabase } from 'idb';
import { decodeRecording, encodeRecording, REC, recordsDuration, type RecordingMeta } from './container.ts';

export const RECORDINGS_DB = 'coolmoves-recordings';

/** The list row: the file's metadata plus what the recorder keeps up to date at every chunk. */
export interface StoredRecording extends RecordingMeta {
  id: string;
  /** Stream frames stored so far. */
  frames: number;
  bytes: number;
  chunks: number;
  /** False while a recorder is (or was, when the tab died) still writing it. */
  finished: boolean;
}

export interface StoredChunk { rec: string; seq: number; bytes: Uint8Array }

/** The recorder's part of the row. */
export type RecordingProgress = Pick<StoredRecording, 'id' | 'frames' | 'bytes' | 'chunks' | 'duration' | 'finished'>;
type MetaRow = RecordingMeta & { id: string };

interface Schema extends DBSchema {
  recordings: { key: string; value: MetaRow };
  progress: { key: string; value: RecordingProgress };
  chunks: { key: [string, number]; value: StoredChunk };
}

const merge = (m: MetaRow, p: RecordingProgress | undefined): StoredRecording =>
  ({ ...m, frames: 0, bytes: 0, chunks: 0, finished: false, ...p, duration: Math.max(m.duration, p?.duration ?? 0) });

export class RecordingStore {
  private constructor(private readonly db: IDBPDatabase<Schema>) {}

  static async open(name = RECORDINGS_DB): Promise<RecordingStore> {
    const db = await openDB<Schema>(name, 1, {
      upgrade(d) {
        d.createObjectStore('recordings', { keyPath: 'id' });
        d.createObjectStore('progress', { keyPath: 'id' });
        d.createObjectStore('chunks', { keyPath: ['rec', 'seq'] });
      },
    });
    return new RecordingStore(db);
  }

  /** Newest first. */
  async list(): Promise<StoredRecording[]> {
    const [metas, progress] = await Promise.all([this.db.getAll('recordings'), this.db.getAll('progress')]);
    const byId = new Map(progress.map((p) => [p.id, p]));
    return metas.map((m) => merge(m, byId.get(m.id))).sort((a, b) => (a.created < b.created ? 1 : a.created > b.created ? -1 : 0));
  }

  async get(id: string): Promise<StoredRecording | undefined> {
    const [m, p] = await Promise.all([this.db.get('recordings', id), this.db.get('progress', id)]);
    return m ? merge(m, p) : undefined;
  }

  async create(meta: RecordingMeta): Promise<StoredRecording> {
    const id = newId();
    const progress: RecordingProgress = { id, frames: 0, bytes: 0, chunks: 0, duration: 0, finished: false };
    const tx = this.db.transaction(['recordings', 'progress'], 'readwrite');
    void tx.objectStore('recordings').put({ ...meta, id });
    void tx.objectStore('progress').put(progress);
    await tx.done;
    return merge({ ...meta, id }, progress);
  }

  /**
   * Stores chunk `progress.chunks − 1` (when `bytes` is not empty) and the progress row in one transaction,
   * committed at once: after it commits both are on disk together, so the list never claims frames the
   * chunks do not hold. The recorder is the only writer of a recording's progress, so it writes blind.
   */
  async appendChunk(bytes: Uint8Array, progress: RecordingProgress): Promise<void> {
    const tx = this.db.transaction(['progress', 'chunks'], 'readwrite');
    if (bytes.length) void tx.objectStore('chunks').put({ rec: progress.id, seq: progress.chunks - 1, bytes });
    void tx.objectStore('progress').put({ ...progress });
    // Commit now rather than when the page's event loop has run the requests' callbacks (a busy page).
    (unwrap(tx) as IDBTransaction & { commit?: () => void }).commit?.();
    await tx.done;
  }

  async rename(id: string, name: string): Promise<void> {
    const trimmed = name.trim();
    if (!trimmed) throw new Error('a recording needs a name');
    const tx = this.db.transaction('recordings', 'readwrite');
    const row = await tx.store.get(id);
    if (!row) throw new Error(`no recording ${id}`);
    row.name = trimmed;
    await tx.store.put(row);
    await tx.done;
  }

  async remove(id: string): Promise<void> {
    const tx = this.db.transaction(['recordings', 'progress', 'chunks'], 'readwrite');
    await tx.objectStore('chunks').delete(IDBKeyRange.bound([id, 0], [id, Infinity]));
    await tx.objectStore('progress').delete(id);
    await tx.objectStore('recordings').delete(id);
    await tx.done;
  }

  /** The chunks' record bytes, in order. */
  async chunks(id: string): Promise<Uint8Array[]> {
    const rows = await this.db.getAll('chunks', IDBKeyRange.bound([id, 0], [id, Infinity]));
    return rows.sort((a, b) => a.seq - b.seq).map((c) => c.bytes);
  }

  /** The recording as a file (container.ts): header with the stored metadata, then every chunk. */
  async exportFile(id: string): Promise<Uint8Array> {
    const row = await this.get(id);
    if (!row) throw new Error(`no recording ${id}`);
    const chunks = await this.chunks(id);
    const { id: _id, frames: _f, bytes: _b, chunks: _c, finished: _fin, ...meta } = row;
    return encodeRecording(meta, chunks);
  }

  /** Stores a file as a new recording (validated first: a bad file is refused whole, nothing half-stored). */
  async importFile(bytes: Uint8Array, fallbackName = 'imported'): Promise<StoredRecording> {
    const file = decodeRecording(bytes);
    if (file.truncated) throw new Error('the file ends inside a record (cut off): not imported');
    const body = bytes.slice(file.bodyOffset);
    const meta: RecordingMeta = { ...file.meta, name: file.meta.name || fallbackName, duration: recordsDuration(file.records) };
    const id = newId();
    const progress: RecordingProgress = { id, frames: file.records.filter((r) => r.kind === REC.streamFrame).length, bytes: body.length, chunks: 1, duration: meta.duration, finished: true };
    const tx = this.db.transaction(['recordings', 'progress', 'chunks'], 'readwrite');
    void tx.objectStore('chunks').put({ rec: id, seq: 0, bytes: body });
    void tx.objectStore('progress').put(progress);
    void tx.objectStore('recordings').put({ ...meta, id });
    await tx.done;
    return merge({ ...meta, id }, progress);
  }

  close(): void { this.db.close(); }
}

function newId(): string {
  return typeof crypto !== 'undefined' && 'randomUUID' in crypto ? crypto.randomUUID() : `${Date.now().toString(36)}-${Math.random().toString(36).slice(2)}`;
}
