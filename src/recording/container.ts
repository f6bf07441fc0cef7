// The recording file (`.cmrec`): a small header with the recording's metadata as JSON, then typed,
// timestamped records one after another. The container does not look inside a record: stream frames and
// events are the pose stream's own bytes, the solver-trace records are src/recording/trace.ts's.
// Spec: docs/recording-format.md. Pure TypeScript (no DOM): the app, the eval and the video CLI read it.

export const RECORDING_MAGIC = 'CMRC';
export const RECORDING_VERSION = 1;
/** magic (4) + version u16 + flags u16 + meta length u32. */
export const HEADER_BYTES = 12;
/** kind u8 + 3 reserved + time f64 + payload length u32. */
export const RECORD_HEADER_BYTES = 16;
/** A record larger than this is corrupt, not big (a stream frame is < 1 KB). */
export const MAX_RECORD_BYTES = 1 << 20;

/** Record kinds. 1–15: the pose stream's bytes; 16–31: the solver trace (trace.ts). */
export const REC = {
  streamFrame: 1,
  streamEvent: 2,
  engineControl: 16,
  engineFrame: 17,
  enginePose: 18,
  ikFrame: 19,
} as const;
export type RecordKind = (typeof REC)[keyof typeof REC];
const KNOWN_KINDS = new Set<number>(Object.values(REC));

/** What the list shows and what the re-run needs to start from the recorded state. */
export interface RecordingMeta {
  name: string;
  /** ISO 8601, when recording started. */
  created: string;
  /** The activity / database shown when recording started. */
  activity: string;
  database: string | null;
  /** Seconds from the start to the last record (kept up to date by the recorder). */
  duration: number;
  /** Version of the pose stream format inside the stream records. */
  streamVersion: number;
  /** Where the session came from. */
  source: 'xr' | 'desktop' | 'spectator';
  /** The app's package version. */
  app: string;
}

/** One record: `time` is seconds since the recording started. `bytes` is a view, valid as long as its buffer. */
export interface RecordingRecord { kind: number; time: number; bytes: Uint8Array }

export interface RecordingFile { meta: RecordingMeta; records: RecordingRecord[] }

export class RecordingFormatError extends Error {
  constructor(message: string) { super(message); this.name = 'RecordingFormatError'; }
}

/** Bytes of one record (header + payload), for appending to a chunk. */
export function encodeRecord(kind: number, time: number, payload: Uint8Array): Uint8Array {
  const out = new Uint8Array(RECORD_HEADER_BYTES + payload.length);
  writeRecordInto(out, 0, kind, time, payload);
  return out;
}

/**
 * Writes one record at `offset` of `out` (which must have room); returns the offset after it. `view`, a
 * DataView over all of `out`, saves making one per record (the recorder's per-frame path keeps one).
 */
export function writeRecordInto(out: Uint8Array, offset: number, kind: number, time: number, payload: Uint8Array,
  view: DataView = new DataView(out.buffer, out.byteOffset, out.byteLength)): number {
  view.setUint8(offset, kind); view.setUint8(offset + 1, 0); view.setUint16(offset + 2, 0, true);
  view.setFloat64(offset + 4, time, true);
  view.setUint32(offset + 12, payload.length, true);
  out.set(payload, offset + RECORD_HEADER_BYTES);
  return offset + RECORD_HEADER_BYTES + payload.length;
}

/**
 * Records appended one after another into a buffer that grows by doubling (so appends allocate only when
 * it fills), taken out as one copy: the recorder's chunk and the Worker's trace batch.
 */
export class RecordBuffer {
  private buf: Uint8Array;
  private view: DataView;
  private used = 0;
  constructor(initialBytes = 64 * 1024) { this.buf = new Uint8Array(initialBytes); this.view = new DataView(this.buf.buffer); }

  get size(): number { return this.used; }

  append(kind: number, time: number, payload: Uint8Array): void {
    const need = this.used + RECORD_HEADER_BYTES + payload.length;
    if (need > this.buf.length) {
      const next = new Uint8Array(Math.max(need, this.buf.length * 2));
      next.set(this.buf.subarray(0, this.used));
      this.buf = next;
      this.view = new DataView(next.buffer);
    }
    this.used = writeRecordInto(this.buf, this.used, kind, time, payload, this.view);
  }

  /** The records since the last take, as a copy (empty when none), and the buffer emptied. */
  take(): Uint8Array {
    const out = this.buf.slice(0, this.used);
    this.used = 0;
    return out;
  }
}

export function encodeHeader(meta: RecordingMeta): Uint8Array {
  const json = new TextEncoder().encode(JSON.stringify(meta));
  const out = new Uint8Array(HEADER_BYTES + json.length);
  out.set(new TextEncoder().encode(RECORDING_MAGIC), 0);
  const v = new DataView(out.buffer);
  v.setUint16(4, RECORDING_VERSION, true);
  v.setUint16(6, 0, true);
  v.setUint32(8, json.length, true);
  out.set(json, HEADER_BYTES);
  return out;
}

/** A whole file: the header and the concatenated record bytes (as stored in chunks). */
export function encodeRecording(meta: RecordingMeta, recordBytes: readonly Uint8Array[]): Uint8Array {
  const head = encodeHeader(meta);
  let n = head.length;
  for (const c of recordBytes) n += c.length;
  const out = new Uint8Array(n);
  out.set(head, 0);
  let o = head.length;
  for (const c of recordBytes) { out.set(c, o); o += c.length; }
  return out;
}

/**
 * Reads a file. Throws RecordingFormatError naming the offset for a bad magic, an unknown version, bad
 * metadata, an unknown record kind or an oversized record. A record cut off at the end (the tab died
 * mid-write of an exported copy) is reported in `truncated` and dropped, never half-read.
 */
export function decodeRecording(bytes: Uint8Array): RecordingFile & { truncated: boolean; bodyOffset: number } {
  if (bytes.length < HEADER_BYTES) throw new RecordingFormatError(`not a recording: ${bytes.length} bytes, shorter than the ${HEADER_BYTES}-byte header`);
  const magic = new TextDecoder().decode(bytes.subarray(0, 4));
  if (magic !== RECORDING_MAGIC) throw new RecordingFormatError(`not a recording: magic ${JSON.stringify(magic)} (want ${RECORDING_MAGIC})`);
  const v = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const version = v.getUint16(4, true);
  if (version !== RECORDING_VERSION) throw new RecordingFormatError(`recording version ${version} is not supported (this build reads ${RECORDING_VERSION})`);
  const metaLen = v.getUint32(8, true);
  if (HEADER_BYTES + metaLen > bytes.length) throw new RecordingFormatError(`metadata length ${metaLen} runs past the end of the file (${bytes.length} bytes)`);
  let meta: RecordingMeta;
  try { meta = JSON.parse(new TextDecoder().decode(bytes.subarray(HEADER_BYTES, HEADER_BYTES + metaLen))); } catch (e) {
    throw new RecordingFormatError(`metadata is not JSON: ${(e as Error).message}`);
  }
  if (typeof meta !== 'object' || meta === null || typeof meta.name !== 'string') throw new RecordingFormatError('metadata has no name');
  const { records, truncated } = decodeRecords(bytes.subarray(HEADER_BYTES + metaLen));
  return { meta, records, truncated, bodyOffset: HEADER_BYTES + metaLen };
}

/** Reads concatenated records (a chunk, or a file's body). */
export function decodeRecords(body: Uint8Array): { records: RecordingRecord[]; truncated: boolean } {
  const v = new DataView(body.buffer, body.byteOffset, body.byteLength);
  const records: RecordingRecord[] = [];
  let o = 0;
  while (o < body.length) {
    if (o + RECORD_HEADER_BYTES > body.length) return { records, truncated: true };
    const kind = v.getUint8(o), time = v.getFloat64(o + 4, true), len = v.getUint32(o + 12, true);
    if (!KNOWN_KINDS.has(kind)) throw new RecordingFormatError(`unknown record kind ${kind} at body offset ${o}`);
    if (len > MAX_RECORD_BYTES) throw new RecordingFormatError(`record of ${len} bytes at body offset ${o} (most ${MAX_RECORD_BYTES})`);
    if (!Number.isFinite(time)) throw new RecordingFormatError(`record at body offset ${o} has time ${time}`);
    if (o + RECORD_HEADER_BYTES + len > body.length) return { records, truncated: true };
    records.push({ kind, time, bytes: body.subarray(o + RECORD_HEADER_BYTES, o + RECORD_HEADER_BYTES + len) });
    o += RECORD_HEADER_BYTES + len;
  }
  return { records, truncated: false };
}

/** The recording's length: the last record's time (the axis starts when recording started). */
export function recordsDuration(records: readonly RecordingRecord[]): number {
  let end = 0;
  for (const r of records) if (r.time > end) end = r.time;
  return end;
}
