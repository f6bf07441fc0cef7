// Reader for the `.cmdb` motion database (docs/motiondb-format.md, version 2), written by the Python ingest.
//
// The reader trusts nothing: a database arrives over the network, possibly cut short by a dropped
// connection, replaced by an HTML error page, or built by a different ingest version. Every check the
// format document lists is made before any array is handed out, and each failure throws a MotionDbError
// whose `code` lets the app decide what to tell the user and whose message names the exact problem.
//
// It runs once per database at load time, so it allocates freely, but it stays linear and copy-light
// (a 4 MB database reads in a few milliseconds): float32 sections are copied out with one memcpy each,
// int16 sections are dequantised in one pass, and every output array owns its buffer so a database can
// be transferred to a Worker array by array.

import { withMirroredWindows } from './mirror.ts';
import { crc32 } from './crc32.ts';
import { CONTACT_MASK, CONTACT_VERSION, type HandFeatures, type MotionDatabase, type MotionDbMeta } from './dbtypes.ts';
import { JOINT_NAMES, PARENTS, POSE_FLOATS } from './skeleton.ts';

export type MotionDbErrorCode =
  | 'bad-magic'
  | 'unknown-version'
  | 'truncated'
  | 'bad-section'
  | 'checksum'
  | 'missing-section'
  | 'bad-meta'
  | 'bad-header';

/** The bytes are not a valid version-2 `.cmdb` database. */
export class MotionDbError extends Error {
  readonly code: MotionDbErrorCode;
  constructor(code: MotionDbErrorCode, message: string) {
    super(message);
    this.name = 'MotionDbError';
    this.code = code;
  }
}

/** The database could not be fetched at all (network failure or an HTTP error status). */
export class MotionDbLoadError extends Error {
  readonly url: string;
  /** HTTP status, or null when the request never got a response. */
  readonly status: number | null;
  constructor(url: string, status: number | null, message: string, options?: { cause?: unknown }) {
    super(message, options);
    this.name = 'MotionDbLoadError';
    this.url = url;
    this.status = status;
  }
}

export const CMDB_MAGIC = 'CMDB';
export const CMDB_VERSION = 2;
/** Where the header's CRC-32 field sits: the checksum covers every other byte of the file. */
export const CMDB_CRC_OFFSET = 16;
export const CMDB_HEADER_BYTES = 32;
export const CMDB_ENTRY_BYTES = 24;

export const DTYPE_F32 = 1;
export const DTYPE_I16Q = 2;
export const DTYPE_I32 = 3;
export const DTYPE_UTF8 = 4;

const DTYPE_NAMES: Record<number, string> = { 1: 'float32', 2: 'int16 quantised', 3: 'int32', 4: 'utf-8' };
const ELEMENT_BYTES: Record<number, number> = { 1: 4, 2: 2, 3: 4, 4: 1 };

/**
 * Every section version 2 requires, with the dtype it must have. Sections with other tags are allowed and
 * skipped (the format grows by tagged sections: a reader takes what it knows), but they are still bounds-,
 * alignment- and overlap-checked and covered by the checksum.
 */
export const REQUIRED_SECTIONS: Readonly<Record<string, number>> = {
  META: DTYPE_UTF8,
  NORM: DTYPE_F32,
  FTLH: DTYPE_I16Q,
  FTRH: DTYPE_I16Q,
  PCAB: DTYPE_F32,
  PCLH: DTYPE_F32,
  PCRH: DTYPE_F32,
  WIND: DTYPE_I32,
  WAUG: DTYPE_F32,
  POSE: DTYPE_I16Q,
  HEAD: DTYPE_F32,
};

/**
 * Optional sections this reader knows, with the dtype each must have. A file may lack them; when present they
 * are checked as strictly as the required ones. Unknown tags are skipped (a newer writer's extra sections).
 */
export const OPTIONAL_SECTIONS: Readonly<Record<string, number>> = {
  CONT: DTYPE_I32,
};

export interface SectionInfo {
  tag: string;
  dtype: number;
  offset: number;
  byteLength: number;
  count: number;
  scale: number;
}

/** The header and section table of a structurally valid file (before the checksum is verified). */
export interface CmdbLayout {
  version: number;
  fileBytes: number;
  /** The checksum stored in the header. */
  crc32: number;
  sections: SectionInfo[];
}

/** Timing and size of one fetched database. */
export interface MotionDbLoad {
  db: MotionDatabase;
  url: string;
  bytes: number;
  /** Request start to the last body byte. */
  fetchMs: number;
  /** Validation and decoding. */
  parseMs: number;
}

/** The part of `fetch` the loader uses, so tests and Node callers can pass their own. */
export type FetchLike = (url: string) => Promise<{
  ok: boolean;
  status: number;
  statusText: string;
  arrayBuffer(): Promise<ArrayBuffer>;
}>;

// Typed-array views read the platform's byte order; every shipping browser and Node target is
// little-endian, but a big-endian host falls back to DataView reads instead of silently byte-swapping.
const LITTLE_ENDIAN = new Uint8Array(Uint16Array.of(1).buffer)[0] === 1;

function fail(code: MotionDbErrorCode, message: string): never {
  throw new MotionDbError(code, message);
}

/** The 4 tag bytes as text, with anything not printable ASCII shown as \xNN so a garbage tag is visible. */
function tagAt(bytes: Uint8Array, at: number): string {
  let s = '';
  for (let i = 0; i < 4; i++) {
    const b = bytes[at + i];
    s += b >= 0x20 && b < 0x7f ? String.fromCharCode(b) : `\\x${b.toString(16).padStart(2, '0')}`;
  }
  return s;
}

/**
 * The input as a Uint8Array whose first byte is 8-byte aligned in its buffer, so float32/int16/int32
 * views can be laid directly over sections (which start at multiples of 8). A misaligned view (e.g. a
 * Node Buffer from the shared pool) is copied once.
 */
function alignedBytes(buf: ArrayBuffer | Uint8Array): Uint8Array {
  if (buf instanceof Uint8Array) return buf.byteOffset % 8 === 0 ? buf : buf.slice();
  if (buf instanceof ArrayBuffer) return new Uint8Array(buf);
  return fail('truncated', `expected an ArrayBuffer or Uint8Array, got ${Object.prototype.toString.call(buf)}`);
}

/**
 * Reads and validates the header and section table: magic, version, file length, and for every section
 * its dtype, bounds, alignment, length = count × element size, uniqueness and non-overlap.
 * Does not verify the checksum or the META-dependent counts (readMotionDatabase does).
 */
export function inspectMotionDatabase(buf: ArrayBuffer | Uint8Array): CmdbLayout {
  return parseLayout(alignedBytes(buf));
}

function parseLayout(bytes: Uint8Array): CmdbLayout {
  const n = bytes.length;
  if (n >= 4) {
    const magic = tagAt(bytes, 0);
    if (magic !== CMDB_MAGIC) {
      // A missing static file behind an SPA dev server comes back as index.html with status 200.
      const html = bytes[0] === 0x3c || (bytes[0] === 0xef && bytes[3] === 0x3c);
      fail('bad-magic', `magic is "${magic}", expected "${CMDB_MAGIC}"` +
        (html ? ' (the bytes look like an HTML page: is the file missing on the server?)' : ''));
    }
  }
  if (n < CMDB_HEADER_BYTES) fail('truncated', `file is ${n} bytes, shorter than the ${CMDB_HEADER_BYTES}-byte header`);
  const dv = new DataView(bytes.buffer, bytes.byteOffset, n);
  const version = dv.getUint32(4, true);
  if (version !== CMDB_VERSION) fail('unknown-version', `format version ${version}; this reader knows version ${CMDB_VERSION} only`);
  const fileBytes = dv.getUint32(8, true);
  if (fileBytes !== n) {
    fail('truncated', fileBytes > n
      ? `file is ${n} bytes but its header says ${fileBytes}: ${fileBytes - n} bytes are missing (truncated download?)`
      : `file is ${n} bytes but its header says ${fileBytes}: ${n - fileBytes} unexpected trailing bytes`);
  }
  const sectionCount = dv.getUint32(12, true);
  const stored = dv.getUint32(CMDB_CRC_OFFSET, true);
  for (let i = 20; i < CMDB_HEADER_BYTES; i++) {
    if (bytes[i] !== 0) fail('bad-header', `header byte ${i} is 0x${bytes[i].toString(16).padStart(2, '0')}; bytes 20–31 are reserved and must be zero`);
  }
  const tableEnd = CMDB_HEADER_BYTES + CMDB_ENTRY_BYTES * sectionCount;
  if (tableEnd > n) {
    fail('bad-section', `section table of ${sectionCount} entries (${tableEnd - CMDB_HEADER_BYTES} bytes at offset ${CMDB_HEADER_BYTES}) runs past the end of the ${n}-byte file`);
  }

  const sections: SectionInfo[] = [];
  const seen = new Map<string, number>();
  for (let i = 0; i < sectionCount; i++) {
    const at = CMDB_HEADER_BYTES + CMDB_ENTRY_BYTES * i;
    const s: SectionInfo = {
      tag: tagAt(bytes, at),
      dtype: dv.getUint32(at + 4, true),
      offset: dv.getUint32(at + 8, true),
      byteLength: dv.getUint32(at + 12, true),
      count: dv.getUint32(at + 16, true),
      scale: dv.getFloat32(at + 20, true),
    };
    const where = `section ${s.tag} (table entry ${i})`;
    const prev = seen.get(s.tag);
    if (prev !== undefined) fail('bad-section', `section ${s.tag} appears twice in the table (entries ${prev} and ${i})`);
    seen.set(s.tag, i);
    const size = ELEMENT_BYTES[s.dtype];
    if (size === undefined) fail('bad-section', `${where}: unknown dtype ${s.dtype} (known: 1 float32, 2 int16 quantised, 3 int32, 4 utf-8)`);
    const want = REQUIRED_SECTIONS[s.tag] ?? OPTIONAL_SECTIONS[s.tag];
    if (want !== undefined && want !== s.dtype) {
      fail('bad-section', `${where}: dtype ${s.dtype} (${DTYPE_NAMES[s.dtype]}), the format requires ${want} (${DTYPE_NAMES[want]})`);
    }
    if (s.offset + s.byteLength > n) {
      fail('bad-section', `section ${s.tag}: ${s.byteLength} bytes at offset ${s.offset} run past the end of the ${n}-byte file`);
    }
    if (s.offset % 8 !== 0) fail('bad-section', `${where}: offset ${s.offset} is not a multiple of 8`);
    if (s.offset < tableEnd) {
      fail('bad-section', `${where}: offset ${s.offset} lies inside the header and section table, which end at ${tableEnd}`);
    }
    if (s.byteLength !== s.count * size) {
      fail('bad-section', `${where}: byteLength ${s.byteLength} but ${s.count} ${DTYPE_NAMES[s.dtype]} elements take ${s.count * size} bytes`);
    }
    if (s.dtype === DTYPE_I16Q && !(Number.isFinite(s.scale) && s.scale > 0)) {
      fail('bad-section', `${where}: dequantisation scale ${s.scale} is not a positive finite number`);
    }
    sections.push(s);
  }
  // Sections must not share bytes; sort a copy by offset so an out-of-order table is still checked.
  const byOffset = sections.filter((s) => s.byteLength > 0).sort((a, b) => a.offset - b.offset);
  for (let i = 1; i < byOffset.length; i++) {
    const a = byOffset[i - 1], b = byOffset[i];
    if (a.offset + a.byteLength > b.offset) {
      fail('bad-section', `sections ${a.tag} [${a.offset}, ${a.offset + a.byteLength}) and ${b.tag} [${b.offset}, ${b.offset + b.byteLength}) overlap`);
    }
  }
  return { version, fileBytes, crc32: stored, sections };
}

// ---- section decoding (copies, so every output array owns its buffer) ----

function f32(bytes: Uint8Array, s: SectionInfo, first = 0, count = s.count): Float32Array {
  const at = bytes.byteOffset + s.offset + 4 * first;
  if (LITTLE_ENDIAN) return new Float32Array(bytes.buffer, at, count).slice();
  const dv = new DataView(bytes.buffer), out = new Float32Array(count);
  for (let i = 0; i < count; i++) out[i] = dv.getFloat32(at + 4 * i, true);
  return out;
}

function i32(bytes: Uint8Array, s: SectionInfo): Int32Array {
  const at = bytes.byteOffset + s.offset;
  if (LITTLE_ENDIAN) return new Int32Array(bytes.buffer, at, s.count).slice();
  const dv = new DataView(bytes.buffer), out = new Int32Array(s.count);
  for (let i = 0; i < s.count; i++) out[i] = dv.getInt32(at + 4 * i, true);
  return out;
}

/** value = int16 × scale. The float64 product of two float32-exact numbers is exact, so rounding it to
 *  float32 gives the same bits as numpy's float32 multiply on the Python side. */
function dequantise(bytes: Uint8Array, s: SectionInfo): Float32Array {
  const at = bytes.byteOffset + s.offset, n = s.count, scale = s.scale;
  const out = new Float32Array(n);
  if (LITTLE_ENDIAN) {
    const q = new Int16Array(bytes.buffer, at, n);
    for (let i = 0; i < n; i++) out[i] = q[i] * scale;
  } else {
    const dv = new DataView(bytes.buffer);
    for (let i = 0; i < n; i++) out[i] = dv.getInt16(at + 2 * i, true) * scale;
  }
  return out;
}

/**
 * Rejects NaN and ±Infinity. TypedArray.includes compares with SameValueZero, so it finds NaN, and it
 * runs natively: a JS loop over the ~10⁵ projected features would run in the interpreter on a cold,
 * first load and cost milliseconds. The index is only searched for once something was found.
 */
function requireFinite(tag: string, a: Float32Array): void {
  if (!a.includes(NaN) && !a.includes(Infinity) && !a.includes(-Infinity)) return;
  const i = a.findIndex((v) => !Number.isFinite(v));
  fail('bad-section', `section ${tag}: element ${i} is ${a[i]}`);
}

// ---- META ----

const isInt = (v: unknown): v is number => typeof v === 'number' && Number.isInteger(v);
const isNonNegInt = (v: unknown): v is number => isInt(v) && v >= 0;
const isStr = (v: unknown): v is string => typeof v === 'string';
const isNum = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);

/** Parses META and checks every field the engine relies on; returns it typed. */
function parseMeta(bytes: Uint8Array, s: SectionInfo): MotionDbMeta {
  let text: string;
  try {
    text = new TextDecoder('utf-8', { fatal: true }).decode(bytes.subarray(s.offset, s.offset + s.byteLength));
  } catch {
    return fail('bad-meta', `META (${s.byteLength} bytes at offset ${s.offset}) is not valid UTF-8`);
  }
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    return fail('bad-meta', `META is not JSON: ${(e as Error).message}`);
  }
  if (typeof json !== 'object' || json === null || Array.isArray(json)) fail('bad-meta', 'META is not a JSON object');
  const m = json as Record<string, unknown>;
  const bad = (field: string, want: string): never =>
    fail('bad-meta', `META.${field} is ${JSON.stringify(m[field]) ?? 'missing'}, expected ${want}`);

  if (m.format !== 'cmdb') bad('format', '"cmdb"');
  if (m.version !== CMDB_VERSION) bad('version', String(CMDB_VERSION));
  for (const f of ['name', 'activity', 'licence'] as const) if (!isStr(m[f])) bad(f, 'a string');
  if (m.kind !== 'activity' && m.kind !== 'style') bad('kind', '"activity" or "style"');
  if (m.style !== null && !isStr(m.style)) bad('style', 'a string or null');
  if (m.attribution !== undefined && !isStr(m.attribution)) bad('attribution', 'a string');
  if (!Array.isArray(m.sources) || !m.sources.every(isStr)) bad('sources', 'an array of strings');
  if (!isNum(m.sampleRate) || m.sampleRate <= 0) bad('sampleRate', 'a positive number');
  if (!isInt(m.windowSize) || m.windowSize < 2) bad('windowSize', 'an integer ≥ 2');
  if (!isNonNegInt(m.strideFrames)) bad('strideFrames', 'a non-negative integer');
  if (m.featureFrame !== 'head' && m.featureFrame !== 'headYaw') bad('featureFrame', '"head" or "headYaw"');
  const windowSize = m.windowSize as number;
  // Positions, velocities and accelerations of x, y, z per sample: the live featuriser computes exactly this.
  if (m.featureDims !== 9 * windowSize) bad('featureDims', `9 × windowSize = ${9 * windowSize}`);
  const D = m.featureDims as number;
  if (!isNonNegInt(m.pcaDims) || m.pcaDims > D) bad('pcaDims', `an integer in [0, ${D}]`);
  if (!isNonNegInt(m.windows)) bad('windows', 'a non-negative integer');
  if (!isNonNegInt(m.frames)) bad('frames', 'a non-negative integer');
  if (m.mirrorWindows !== undefined && typeof m.mirrorWindows !== 'boolean') bad('mirrorWindows', 'true, false or absent');
  const frames = m.frames as number;

  if (!Array.isArray(m.groups)) bad('groups', 'an array');
  (m.groups as unknown[]).forEach((g, i) => {
    const o = g as Record<string, unknown> | null;
    if (!o || !isStr(o.name) || !isNonNegInt(o.start) || !isNonNegInt(o.length) || o.start + o.length > D) {
      fail('bad-meta', `META.groups[${i}] is ${JSON.stringify(g)}, expected {name, start, length} within ${D} dims`);
    }
  });
  if (!Array.isArray(m.groupWeights) || m.groupWeights.length !== (m.groups as unknown[]).length || !m.groupWeights.every(isNum)) {
    bad('groupWeights', `${(m.groups as unknown[]).length} numbers, one per group`);
  }
  if (!Array.isArray(m.augmentation) || !m.augmentation.every((a) => isNum(a) && a > 0)) bad('augmentation', 'an array of positive numbers');

  // POSE rows are 63 floats in the canonical order; a database in any other skeleton would be misread.
  if (!Array.isArray(m.joints) || m.joints.length !== JOINT_NAMES.length || m.joints.some((j, i) => j !== JOINT_NAMES[i])) {
    bad('joints', `the canonical ${JOINT_NAMES.length} joints in skeleton.ts order`);
  }
  if (!Array.isArray(m.parents) || m.parents.length !== PARENTS.length || m.parents.some((p, i) => p !== PARENTS[i])) {
    bad('parents', 'the canonical parent indices of skeleton.ts');
  }

  if (!Array.isArray(m.subjects)) bad('subjects', 'an array');
  const subjects = m.subjects as unknown[];
  subjects.forEach((sub, i) => {
    const o = sub as Record<string, unknown> | null;
    if (!o || !isStr(o.id) || !isNum(o.height) || !isStr(o.skeleton)) {
      fail('bad-meta', `META.subjects[${i}] is ${JSON.stringify(sub)}, expected {id: string, height: number, skeleton: string}`);
    }
  });
  if (!Array.isArray(m.clips)) bad('clips', 'an array');
  (m.clips as unknown[]).forEach((clip, i) => {
    const o = clip as Record<string, unknown> | null;
    const what = `META.clips[${i}]`;
    if (!o) return fail('bad-meta', `${what} is ${JSON.stringify(clip)}`);
    for (const f of ['name', 'trial', 'source'] as const) if (!isStr(o[f])) fail('bad-meta', `${what}.${f} is ${JSON.stringify(o[f])}, expected a string`);
    for (const f of ['firstSourceFrame', 'sourceFrames', 'frames', 'poseOffset'] as const) {
      if (!isNonNegInt(o[f])) fail('bad-meta', `${what}.${f} is ${JSON.stringify(o[f])}, expected a non-negative integer`);
    }
    if (!isNum(o.correlation)) fail('bad-meta', `${what}.correlation is ${JSON.stringify(o.correlation)}, expected a number`);
    if (!isNonNegInt(o.subject) || o.subject >= subjects.length) {
      fail('bad-meta', `${what}.subject is ${JSON.stringify(o.subject)}, expected an index into the ${subjects.length} subjects`);
    }
    const end = (o.poseOffset as number) + (o.frames as number);
    if (end > frames) fail('bad-meta', `${what} (${o.name}) covers pose frames [${o.poseOffset}, ${end}) but META.frames is ${frames}`);
  });
  return m as MotionDbMeta;
}

// ---- the reader ----

/**
 * Reads and validates a whole `.cmdb` file. Throws MotionDbError on anything the format forbids.
 * Where META.mirrorWindows is true the result also holds the mirrored copy of every window (mirror.ts);
 * `stored: true` returns only what the file stores.
 */
export function readMotionDatabase(buf: ArrayBuffer | Uint8Array, opts: { stored?: boolean } = {}): MotionDatabase {
  const db = readStoredDatabase(buf);
  return db.meta.mirrorWindows === true && !opts.stored ? withMirroredWindows(db) : db;
}

function readStoredDatabase(buf: ArrayBuffer | Uint8Array): MotionDatabase {
  const bytes = alignedBytes(buf);
  const layout = parseLayout(bytes);

  const actual = cmdbChecksum(bytes);
  if (actual !== layout.crc32) {
    fail('checksum', `CRC-32 of the file (all bytes but the checksum field [16, 20)) is 0x${hex8(actual)} but the header says 0x${hex8(layout.crc32)}: the file is corrupt`);
  }

  const sec: Record<string, SectionInfo> = {};
  for (const s of layout.sections) sec[s.tag] = s;
  const missing = Object.keys(REQUIRED_SECTIONS).filter((t) => !sec[t]);
  if (missing.length) {
    fail('missing-section', `required section${missing.length > 1 ? 's' : ''} ${missing.join(', ')} missing; the file has ${layout.sections.map((s) => s.tag).join(', ') || 'no sections'}`);
  }

  const meta = parseMeta(bytes, sec.META);
  const N = meta.windows, F = meta.frames, D = meta.featureDims, P = meta.pcaDims;
  const expect = (tag: string, count: number, shape: string): void => {
    const got = sec[tag].count;
    if (got !== count) fail('bad-meta', `section ${tag} holds ${got} values but META (${shape}) needs ${count}`);
  };
  expect('NORM', 4 * D, `4 × featureDims ${D}`);
  expect('FTLH', N * D, `windows ${N} × featureDims ${D}`);
  expect('FTRH', N * D, `windows ${N} × featureDims ${D}`);
  expect('PCAB', 2 * (D + P * D), `2 × (featureDims ${D} + pcaDims ${P} × featureDims ${D})`);
  expect('PCLH', N * P, `windows ${N} × pcaDims ${P}`);
  expect('PCRH', N * P, `windows ${N} × pcaDims ${P}`);
  expect('WIND', 3 * N, `3 × windows ${N}`);
  expect('WAUG', N, `windows ${N}`);
  expect('POSE', POSE_FLOATS * F, `${POSE_FLOATS} × frames ${F}`);
  expect('HEAD', 7 * F, `7 × frames ${F}`);

  const norm = f32(bytes, sec.NORM);
  // Offsets must be finite; scales positive. +Infinity is allowed: a group weight of 0 divides the
  // scale by zero, which correctly turns that group off (its normalised values are all 0).
  for (let i = 0; i < 4 * D; i++) {
    const isScale = ((i / D) | 0) % 2 === 1, v = norm[i];
    if (isScale ? !(v > 0) : !Number.isFinite(v)) {
      fail('bad-section', `section NORM: ${i < 2 * D ? 'left' : 'right'} ${isScale ? 'scale' : 'offset'}[${i % D}] is ${v}, expected ${isScale ? '> 0' : 'a finite number'}`);
    }
  }
  const pcab = f32(bytes, sec.PCAB);
  requireFinite('PCAB', pcab);
  const pcl = f32(bytes, sec.PCLH), pcr = f32(bytes, sec.PCRH);
  requireFinite('PCLH', pcl);
  requireFinite('PCRH', pcr);
  const waug = f32(bytes, sec.WAUG);
  for (let w = 0; w < N; w++) {
    if (!(waug[w] > 0 && Number.isFinite(waug[w]))) fail('bad-section', `section WAUG: window ${w} has speed factor ${waug[w]}`);
  }
  const head = f32(bytes, sec.HEAD);
  requireFinite('HEAD', head);
  const contacts = readContacts(bytes, sec.CONT, meta);

  // De-interleave WIND, checking each record points at a real clip frame: the search returns window
  // indices and the pose lookup trusts them blindly in the per-frame path.
  const wind = i32(bytes, sec.WIND);
  const windowSubject = new Int32Array(N), windowClip = new Int32Array(N), windowFrame = new Int32Array(N), windowRow = new Int32Array(N);
  const clips = meta.clips;
  for (let w = 0; w < N; w++) {
    const s = wind[3 * w], c = wind[3 * w + 1], fr = wind[3 * w + 2];
    if (c < 0 || c >= clips.length) fail('bad-section', `section WIND: window ${w} has clip index ${c} but META lists ${clips.length} clips`);
    if (s !== clips[c].subject) fail('bad-section', `section WIND: window ${w} has subject ${s} but its clip ${clips[c].name} belongs to subject ${clips[c].subject}`);
    if (fr < 0 || fr >= clips[c].frames) fail('bad-section', `section WIND: window ${w} ends at frame ${fr} of clip ${clips[c].name}, which has ${clips[c].frames} frames`);
    windowSubject[w] = s;
    windowClip[w] = c;
    windowFrame[w] = fr;
    windowRow[w] = clips[c].poseOffset + fr;
  }

  const hand = (side: 0 | 1, features: Float32Array, projected: Float32Array): HandFeatures => {
    const pcaBase = side * (D + P * D);
    return {
      n: N,
      dims: D,
      features,
      offset: norm.slice(2 * D * side, 2 * D * side + D),
      scale: norm.slice(2 * D * side + D, 2 * D * (side + 1)),
      pcaDims: P,
      pcaMean: pcab.slice(pcaBase, pcaBase + D),
      pcaComponents: pcab.slice(pcaBase + D, pcaBase + D + P * D),
      projected,
    };
  };

  return {
    meta,
    windows: N,
    frames: F,
    left: hand(0, dequantise(bytes, sec.FTLH), pcl),
    right: hand(1, dequantise(bytes, sec.FTRH), pcr),
    windowSubject,
    windowClip,
    windowFrame,
    windowAug: waug,
    windowRow,
    poses: dequantise(bytes, sec.POSE),
    head,
    contacts,
  };
}

/** The CONT section (foot-contact bits per pose frame), checked against META.contacts; null when absent. */
function readContacts(bytes: Uint8Array, s: SectionInfo | undefined, meta: MotionDbMeta): Uint8Array | null {
  const declared = meta.contacts as { version?: unknown } | undefined;
  if (!s) {
    if (declared !== undefined) fail('missing-section', 'section CONT missing, but META.contacts says the file has foot-contact labels');
    return null;
  }
  if (typeof declared !== 'object' || declared === null || declared.version !== CONTACT_VERSION) {
    fail('bad-meta', `META.contacts.version is ${JSON.stringify(declared?.version)}, expected ${CONTACT_VERSION} (the CONT layout this reader knows)`);
  }
  if (s.count !== meta.frames) fail('bad-meta', `section CONT holds ${s.count} values but META (frames ${meta.frames}) needs ${meta.frames}`);
  const raw = i32(bytes, s);
  const out = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) {
    const v = raw[i];
    if ((v & ~CONTACT_MASK) !== 0) fail('bad-section', `section CONT: frame ${i} has bits 0x${(v >>> 0).toString(16)} outside 0x${CONTACT_MASK.toString(16)}`);
    out[i] = v;
  }
  return out;
}

/** The format's checksum: CRC-32 of bytes [0, 16) then [20, fileBytes), i.e. everything but the field itself. */
export function cmdbChecksum(bytes: Uint8Array): number {
  return crc32(bytes, crc32(bytes, 0, 0, CMDB_CRC_OFFSET), CMDB_CRC_OFFSET + 4, bytes.length);
}

function hex8(v: number): string {
  return (v >>> 0).toString(16).padStart(8, '0');
}

const now = (): number => (typeof performance !== 'undefined' ? performance.now() : Date.now());

/**
 * Fetches and reads one database. HTTP and network failures throw MotionDbLoadError (status in the
 * message); a response that is not a valid database throws MotionDbError with the URL in the message.
 */
export async function fetchMotionDatabase(
  url: string,
  fetchFn: FetchLike = (u) => globalThis.fetch(u),
): Promise<MotionDbLoad> {
  const t0 = now();
  let res: Awaited<ReturnType<FetchLike>>;
  try {
    res = await fetchFn(url);
  } catch (e) {
    throw new MotionDbLoadError(url, null, `GET ${url} failed before any response: ${(e as Error)?.message ?? String(e)}`, { cause: e });
  }
  if (!res.ok) {
    throw new MotionDbLoadError(url, res.status, `GET ${url}: HTTP ${res.status}${res.statusText ? ' ' + res.statusText : ''}`);
  }
  let body: ArrayBuffer;
  try {
    body = await res.arrayBuffer();
  } catch (e) {
    // The connection dropped mid-body: the bytes we have are not a database.
    throw new MotionDbError('truncated', `${url}: the download broke off: ${(e as Error)?.message ?? String(e)}`);
  }
  const t1 = now();
  let db: MotionDatabase;
  try {
    db = readMotionDatabase(body);
  } catch (e) {
    if (e instanceof MotionDbError) throw new MotionDbError(e.code, `${url}: ${e.message}`);
    throw e;
  }
  return { db, url, bytes: body.byteLength, fetchMs: t1 - t0, parseMs: now() - t1 };
}
