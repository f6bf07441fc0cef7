// The pose stream's bytes (docs/stream-format.md): one binary record per frame or event, the same bytes
// over the relay, in a recording and into a replay. Pure TypeScript over DataView (no DOM, no three.js),
// so the page, the Worker, the relay server and the command-line tools read and write it with this one
// module. Encoding a frame into a caller's buffer allocates nothing; decoding into a StreamFrame neither.
//
// Every record starts with the same 8-byte header:
//   0  u8[2] magic "CS"     2  u8 version (1)     3  u8 kind (1 frame, 2 event)
//   4  u16 byte length of the whole record        6  u16 frame flags / event type
// All numbers little-endian. A record is self-delimiting, so records can be concatenated (a recording).
import { POSE_FLOATS } from '../engine/skeleton.ts';
import {
  IN_HEAD_POS, IN_LEFT_POS, IN_LEFT_TRACKED, IN_RIGHT_POS, IN_RIGHT_TRACKED, IN_TIME,
} from '../engine/types.ts';
import { ENGINE_STATE_NAMES, FrameFlag, type StreamFrame } from './frame.ts';

export const STREAM_MAGIC_0 = 0x43; // 'C'
export const STREAM_MAGIC_1 = 0x53; // 'S'
export const STREAM_VERSION = 1;
export const RecordKind = { Frame: 1, Event: 2 } as const;
export const HEADER_BYTES = 8;

/** Frame flag bits beyond FrameFlag's display bits: the input's tracked flags. */
export const WireFlag = { ...FrameFlag, LeftTracked: 32, RightTracked: 64, PosesMm16: 128 } as const;
const KNOWN_FRAME_FLAGS = 0xff;

/** How the two poses are stored: float32 world positions, or int16 millimetres relative to the head joint. */
export type PoseEncoding = 'f32' | 'mm16';

// Frame body offsets (from the start of the record).
const F_SEQ = 8, F_SENT = 12, F_TIME = 20, F_HEAD = 28, F_LEFT = 56, F_RIGHT = 84;
const F_ENGINE_STATE = 112, F_MATCH = 116, F_ENGINE_MS = 120, F_WORKER_MS = 124, F_POSES = 128;
/** Offset of the sentAt field, for stampSentAt(). */
export const SENT_AT_OFFSET = F_SENT;
export const FRAME_BYTES: Readonly<Record<PoseEncoding, number>> = {
  f32: F_POSES + 2 * POSE_FLOATS * 4, // 632
  mm16: F_POSES + 2 * POSE_FLOATS * 2, // 380
};
const MM16_MAX = 32767;

/** Event types; the payload is a UTF-8 JSON object whose fields docs/stream-format.md lists per type. */
export const EventType = { database: 1, settings: 2, calibration: 3, study: 4, session: 5, note: 6 } as const;
export type EventTypeName = keyof typeof EventType;
const EVENT_NAMES = Object.fromEntries(Object.entries(EventType).map(([k, v]) => [v, k])) as Record<number, EventTypeName>;
// Event body offsets.
const E_SEQ = 8, E_TIME = 12, E_WALL = 20, E_LEN = 28, E_PAYLOAD = 30;
/** Largest event record (header and payload), bytes. */
export const MAX_EVENT_BYTES = 16384;

export interface StreamEvent {
  type: EventTypeName;
  /** The sender's event counter. */
  seq: number;
  /** Session time (s), the clock of the frames' input time. */
  time: number;
  /** Wall clock, ms since 1970 (Date.now()). */
  wallMs: number;
  data: Record<string, unknown>;
}

export class StreamFormatError extends Error {
  constructor(readonly code: string, message: string) { super(message); this.name = 'StreamFormatError'; }
}

// ---- header ----

/** Checks a record's header without decoding it: its kind (RecordKind), or throws. For the relay's gate. */
export function checkRecord(bytes: Uint8Array): number {
  const r = inspectRecord(bytes);
  if (typeof r === 'string') throw new StreamFormatError(r, `not a stream record: ${r}`);
  return r;
}

/**
 * The kind of a well-formed record, or the reason it is not one ('short', 'bad-magic', 'bad-version',
 * 'bad-kind', 'bad-length', 'bad-flags'). Never throws and never allocates: the relay calls it per message.
 */
export function inspectRecord(bytes: Uint8Array): number | string {
  if (bytes.length < HEADER_BYTES) return 'short';
  if (bytes[0] !== STREAM_MAGIC_0 || bytes[1] !== STREAM_MAGIC_1) return 'bad-magic';
  if (bytes[2] !== STREAM_VERSION) return 'bad-version';
  const kind = bytes[3], length = bytes[4] | (bytes[5] << 8), tag = bytes[6] | (bytes[7] << 8);
  if (length !== bytes.length) return 'bad-length';
  if (kind === RecordKind.Frame) {
    if (tag & ~KNOWN_FRAME_FLAGS) return 'bad-flags';
    return length === FRAME_BYTES[tag & WireFlag.PosesMm16 ? 'mm16' : 'f32'] ? kind : 'bad-length';
  }
  if (kind === RecordKind.Event) {
    if (!EVENT_NAMES[tag]) return 'bad-kind';
    if (length < E_PAYLOAD || length > MAX_EVENT_BYTES) return 'bad-length';
    return (bytes[E_LEN] | (bytes[E_LEN + 1] << 8)) === length - E_PAYLOAD ? kind : 'bad-length';
  }
  return 'bad-kind';
}

function view(bytes: Uint8Array): DataView { return new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength); }

function writeHeader(dv: DataView, kind: number, length: number, tag: number): void {
  dv.setUint8(0, STREAM_MAGIC_0); dv.setUint8(1, STREAM_MAGIC_1);
  dv.setUint8(2, STREAM_VERSION); dv.setUint8(3, kind);
  dv.setUint16(4, length, true); dv.setUint16(6, tag, true);
}

// ---- frames ----

/**
 * A reusable frame encoder: one buffer and DataView per encoding, so the per-frame path allocates
 * nothing. encode() returns a view of the encoder's own buffer, valid until the next encode();
 * copy it (slice) to keep it.
 */
export class FrameEncoder {
  private readonly bytes: Uint8Array;
  private readonly dv: DataView;
  constructor(readonly encoding: PoseEncoding = 'f32') {
    this.bytes = new Uint8Array(FRAME_BYTES[encoding]);
    this.dv = view(this.bytes);
  }
  encode(f: StreamFrame): Uint8Array { writeFrame(this.dv, f, this.encoding); return this.bytes; }
  /** Rewrites the last encoded frame's sentAt (stampSentAt without a DataView per call). */
  stamp(ms: number): void { this.dv.setFloat64(F_SENT, ms, true); }
}

/** Encodes a frame into a new buffer (tests, tools); the app uses FrameEncoder. */
export function encodeFrame(f: StreamFrame, encoding: PoseEncoding = 'f32'): Uint8Array {
  const out = new Uint8Array(FRAME_BYTES[encoding]);
  writeFrame(view(out), f, encoding);
  return out;
}

function writeFrame(dv: DataView, f: StreamFrame, encoding: PoseEncoding): void {
  const inp = f.input;
  const flags = (f.flags & 0x1f) | (inp[IN_LEFT_TRACKED] ? WireFlag.LeftTracked : 0) |
    (inp[IN_RIGHT_TRACKED] ? WireFlag.RightTracked : 0) | (encoding === 'mm16' ? WireFlag.PosesMm16 : 0);
  writeHeader(dv, RecordKind.Frame, FRAME_BYTES[encoding], flags);
  dv.setUint32(F_SEQ, f.seq >>> 0, true);
  dv.setFloat64(F_SENT, f.sentAt, true);
  dv.setFloat64(F_TIME, inp[IN_TIME], true);
  for (let k = 0; k < 7; k++) {
    dv.setFloat32(F_HEAD + 4 * k, inp[IN_HEAD_POS + k], true);
    dv.setFloat32(F_LEFT + 4 * k, inp[IN_LEFT_POS + k], true);
    dv.setFloat32(F_RIGHT + 4 * k, inp[IN_RIGHT_POS + k], true);
  }
  dv.setUint8(F_ENGINE_STATE, f.engineState);
  dv.setUint8(F_ENGINE_STATE + 1, 0); dv.setUint16(F_ENGINE_STATE + 2, 0, true);
  dv.setFloat32(F_MATCH, f.matchWeight, true);
  dv.setFloat32(F_ENGINE_MS, f.engineMs, true);
  dv.setFloat32(F_WORKER_MS, f.workerLatencyMs, true);
  if (encoding === 'f32') {
    for (let i = 0; i < POSE_FLOATS; i++) {
      dv.setFloat32(F_POSES + 4 * i, f.coolmoves[i], true);
      dv.setFloat32(F_POSES + 4 * (POSE_FLOATS + i), f.ik[i], true);
    }
  } else {
    // Relative to the head joint as stored (float32), so the decoder adds back exactly the same origin.
    const hx = Math.fround(inp[IN_HEAD_POS]), hy = Math.fround(inp[IN_HEAD_POS + 1]), hz = Math.fround(inp[IN_HEAD_POS + 2]);
    for (let i = 0; i < POSE_FLOATS; i++) {
      const h = i % 3 === 0 ? hx : i % 3 === 1 ? hy : hz;
      dv.setInt16(F_POSES + 2 * i, mm16(f.coolmoves[i] - h), true);
      dv.setInt16(F_POSES + 2 * (POSE_FLOATS + i), mm16(f.ik[i] - h), true);
    }
  }
}

function mm16(metres: number): number {
  const v = Math.round(metres * 1000);
  return v > MM16_MAX ? MM16_MAX : v < -MM16_MAX ? -MM16_MAX : v === v ? v : 0;
}

/** Decodes a frame record into `out` (no allocation). Throws StreamFormatError for anything else. */
export function decodeFrame(bytes: Uint8Array, out: StreamFrame): StreamFrame {
  const kind = checkRecord(bytes);
  if (kind !== RecordKind.Frame) throw new StreamFormatError('not-a-frame', `record kind ${kind} is not a frame`);
  const dv = view(bytes), flags = dv.getUint16(6, true), inp = out.input;
  out.seq = dv.getUint32(F_SEQ, true);
  out.sentAt = dv.getFloat64(F_SENT, true);
  inp[IN_TIME] = dv.getFloat64(F_TIME, true);
  for (let k = 0; k < 7; k++) {
    inp[IN_HEAD_POS + k] = dv.getFloat32(F_HEAD + 4 * k, true);
    inp[IN_LEFT_POS + k] = dv.getFloat32(F_LEFT + 4 * k, true);
    inp[IN_RIGHT_POS + k] = dv.getFloat32(F_RIGHT + 4 * k, true);
  }
  inp[IN_LEFT_TRACKED] = flags & WireFlag.LeftTracked ? 1 : 0;
  inp[IN_RIGHT_TRACKED] = flags & WireFlag.RightTracked ? 1 : 0;
  out.flags = flags & 0x1f;
  const state = dv.getUint8(F_ENGINE_STATE);
  if (state >= ENGINE_STATE_NAMES.length) throw new StreamFormatError('bad-engine-state', `engine state ${state} is not one of 0…${ENGINE_STATE_NAMES.length - 1}`);
  out.engineState = state;
  out.matchWeight = dv.getFloat32(F_MATCH, true);
  out.engineMs = dv.getFloat32(F_ENGINE_MS, true);
  out.workerLatencyMs = dv.getFloat32(F_WORKER_MS, true);
  if (flags & WireFlag.PosesMm16) {
    const hx = inp[IN_HEAD_POS], hy = inp[IN_HEAD_POS + 1], hz = inp[IN_HEAD_POS + 2];
    for (let i = 0; i < POSE_FLOATS; i++) {
      const h = i % 3 === 0 ? hx : i % 3 === 1 ? hy : hz;
      out.coolmoves[i] = h + dv.getInt16(F_POSES + 2 * i, true) / 1000;
      out.ik[i] = h + dv.getInt16(F_POSES + 2 * (POSE_FLOATS + i), true) / 1000;
    }
  } else {
    for (let i = 0; i < POSE_FLOATS; i++) {
      out.coolmoves[i] = dv.getFloat32(F_POSES + 4 * i, true);
      out.ik[i] = dv.getFloat32(F_POSES + 4 * (POSE_FLOATS + i), true);
    }
  }
  return out;
}

/** Writes `ms` into an encoded frame's sentAt field (the sender stamps the bytes as it sends them). */
export function stampSentAt(bytes: Uint8Array, ms: number): void { view(bytes).setFloat64(F_SENT, ms, true); }

/** The sentAt field of an encoded frame (relay and bench read it without decoding the rest). */
export function readSentAt(bytes: Uint8Array): number { return view(bytes).getFloat64(F_SENT, true); }

// ---- events ----

const utf8 = new TextEncoder();
const utf8Decoder = new TextDecoder('utf-8', { fatal: true });

export function encodeEvent(e: StreamEvent): Uint8Array {
  const code = EventType[e.type];
  if (!code) throw new StreamFormatError('bad-event-type', `unknown event type ${String(e.type)}`);
  const payload = utf8.encode(JSON.stringify(e.data ?? {}));
  const length = E_PAYLOAD + payload.length;
  if (length > MAX_EVENT_BYTES) throw new StreamFormatError('event-too-large', `a ${e.type} event of ${length} bytes exceeds ${MAX_EVENT_BYTES}`);
  const out = new Uint8Array(length), dv = view(out);
  writeHeader(dv, RecordKind.Event, length, code);
  dv.setUint32(E_SEQ, e.seq >>> 0, true);
  dv.setFloat64(E_TIME, e.time, true);
  dv.setFloat64(E_WALL, e.wallMs, true);
  dv.setUint16(E_LEN, payload.length, true);
  out.set(payload, E_PAYLOAD);
  return out;
}

export function decodeEvent(bytes: Uint8Array): StreamEvent {
  const kind = checkRecord(bytes);
  if (kind !== RecordKind.Event) throw new StreamFormatError('not-an-event', `record kind ${kind} is not an event`);
  const dv = view(bytes);
  let data: unknown;
  try { data = JSON.parse(utf8Decoder.decode(bytes.subarray(E_PAYLOAD))); } catch (err) {
    throw new StreamFormatError('bad-payload', `event payload is not UTF-8 JSON: ${(err as Error).message}`);
  }
  if (!data || typeof data !== 'object' || Array.isArray(data)) throw new StreamFormatError('bad-payload', 'event payload is not a JSON object');
  return {
    type: EVENT_NAMES[dv.getUint16(6, true)], seq: dv.getUint32(E_SEQ, true),
    time: dv.getFloat64(E_TIME, true), wallMs: dv.getFloat64(E_WALL, true), data: data as Record<string, unknown>,
  };
}

// ---- concatenated records (a recording, an export) ----

/**
 * Splits concatenated records (each self-delimiting by its header's length) into views of `bytes`.
 * Throws at the first malformed record, naming its byte offset.
 */
export function splitRecords(bytes: Uint8Array): Uint8Array[] {
  const out: Uint8Array[] = [];
  let at = 0;
  while (at < bytes.length) {
    if (bytes.length - at < HEADER_BYTES) throw new StreamFormatError('truncated', `${bytes.length - at} stray bytes at offset ${at}`);
    const length = bytes[at + 4] | (bytes[at + 5] << 8);
    if (length < HEADER_BYTES || at + length > bytes.length) throw new StreamFormatError('truncated', `record at offset ${at} claims ${length} bytes, ${bytes.length - at} left`);
    const rec = bytes.subarray(at, at + length);
    const r = inspectRecord(rec);
    if (typeof r === 'string') throw new StreamFormatError(r, `record at offset ${at}: ${r}`);
    out.push(rec);
    at += length;
  }
  return out;
}

/** Concatenates records into one buffer (the inverse of splitRecords). */
export function joinRecords(records: readonly Uint8Array[]): Uint8Array {
  let n = 0;
  for (const r of records) n += r.length;
  const out = new Uint8Array(n);
  let at = 0;
  for (const r of records) { out.set(r, at); at += r.length; }
  return out;
}
