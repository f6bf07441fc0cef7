// The .cmdb reader: valid files read correctly (a synthetic database encoded here from the format
// document, tests/vectors/tiny.cmdb from the Python ingest, and the real public/motiondb databases once
// built), and every corruption the format document lists is rejected with the right error code.
//
// Corrupt variants are made by mutating a copy of valid bytes; where a test targets a check that comes
// after the checksum, the CRC is recomputed so that the intended check is the one that fires.
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import zlib from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { crc32 } from '../src/engine/crc32.ts';
import {
  CMDB_ENTRY_BYTES, CMDB_HEADER_BYTES, CMDB_VERSION, cmdbChecksum, fetchMotionDatabase, inspectMotionDatabase, MotionDbError, MotionDbLoadError,
  readMotionDatabase, type FetchLike, type MotionDbErrorCode,
} from '../src/engine/motiondb.ts';
import { windowPoseRow } from '../src/engine/dbtypes.ts';
import { JOINT_NAMES, PARENTS } from '../src/engine/skeleton.ts';

const ROOT = join(import.meta.dirname, '..');
const TINY = join(ROOT, 'tests/vectors/tiny.cmdb');

// ---- a minimal encoder, written from docs/motiondb-format.md (independent of the Python writer) ----

interface RawSection { tag: string; dtype: number; data: Uint8Array; count: number; scale?: number }

const align8 = (n: number) => (n + 7) & ~7;

function encode(sections: RawSection[]): Uint8Array {
  const tableEnd = CMDB_HEADER_BYTES + CMDB_ENTRY_BYTES * sections.length;
  let pos = align8(tableEnd);
  const offsets = sections.map((s) => { const o = pos; pos = align8(pos + s.data.length); return o; });
  const total = sections.length ? offsets[offsets.length - 1] + sections[sections.length - 1].data.length : tableEnd;
  const out = new Uint8Array(total), dv = new DataView(out.buffer);
  sections.forEach((s, i) => {
    const at = CMDB_HEADER_BYTES + CMDB_ENTRY_BYTES * i;
    for (let k = 0; k < 4; k++) out[at + k] = s.tag.charCodeAt(k);
    dv.setUint32(at + 4, s.dtype, true);
    dv.setUint32(at + 8, offsets[i], true);
    dv.setUint32(at + 12, s.data.length, true);
    dv.setUint32(at + 16, s.count, true);
    dv.setFloat32(at + 20, s.scale ?? 1, true);
    out.set(s.data, offsets[i]);
  });
  out.set([0x43, 0x4d, 0x44, 0x42], 0);
  dv.setUint32(4, 2, true);
  dv.setUint32(8, total, true);
  dv.setUint32(12, sections.length, true);
  // The checksum of every byte but its own field: [0, 16) then [20, end), chained (format version 2).
  dv.setUint32(16, crc32(out, crc32(out, 0, 0, 16), 20, total), true);
  return out;
}

const f32Bytes = (a: ArrayLike<number>) => new Uint8Array(Float32Array.from(a).buffer);
const i32Bytes = (a: ArrayLike<number>) => new Uint8Array(Int32Array.from(a).buffer);
const i16Bytes = (a: ArrayLike<number>) => new Uint8Array(Int16Array.from(a).buffer);

interface Synthetic { bytes: Uint8Array; meta: Record<string, unknown>; q: { ftlh: Int16Array; ftrh: Int16Array; pose: Int16Array }; scales: number[]; norm: Float32Array; pcab: Float32Array; wind: Int32Array; head: Float32Array }

/** A valid database with 2 clips of one subject: n windows, f frames, P = 12. */
function synthetic(n = 10, f = 40, p = 12): Synthetic {
  const D = 81;
  const half = f >> 1;
  const meta = {
    format: 'cmdb', version: 2, name: 'synthetic', kind: 'activity', activity: 'test', style: null,
    licence: 'test', attribution: 'generated in tests/motiondb.test.ts', sources: ['test'],
    sampleRate: 90, windowSize: 9, strideFrames: 4, featureFrame: 'head', featureDims: D, pcaDims: p,
    groups: [{ name: 'position', start: 0, length: 27 }, { name: 'velocity', start: 27, length: 27 }, { name: 'acceleration', start: 54, length: 27 }],
    groupWeights: [1, 1, 1], augmentation: [0.5, 1, 1.5],
    joints: [...JOINT_NAMES], parents: Array.from(PARENTS),
    subjects: [{ id: '99', height: 1.7, skeleton: 'cmu' }],
    clips: [
      { name: 'a', trial: 'a', subject: 0, source: 'a.bvh', firstSourceFrame: 1, sourceFrames: half + 5, frames: half, poseOffset: 0, correlation: 0.6 },
      { name: 'b', trial: 'b', subject: 0, source: 'b.bvh', firstSourceFrame: 1, sourceFrames: f - half, frames: f - half, poseOffset: half, correlation: 0.5 },
    ],
    frames: f, windows: n, quantisation: { poseMaxErrorM: 5e-5, featureMaxError: 1e-4 },
  };
  const ftlh = Int16Array.from({ length: n * D }, (_, i) => ((i * 7919) % 65535) - 32767);
  const ftrh = Int16Array.from({ length: n * D }, (_, i) => ((i * 104729) % 60001) - 30000);
  const pose = Int16Array.from({ length: 63 * f }, (_, i) => ((i * 31) % 20001) - 10000);
  const scales = [1 / 4096, 3e-4, 1e-4];
  const norm = Float32Array.from({ length: 4 * D }, (_, i) => (((i / D) | 0) % 2 ? 0.1 + (i % D) * 0.01 : Math.sin(i)));
  const pcab = Float32Array.from({ length: 2 * (D + p * D) }, (_, i) => Math.cos(i) * 0.1);
  const wind = Int32Array.from({ length: 3 * n }, (_, i) => {
    const w = (i / 3) | 0, c = w % 2;
    return i % 3 === 0 ? 0 : i % 3 === 1 ? c : 8 + (w % 5);
  });
  const head = Float32Array.from({ length: 7 * f }, (_, i) => (i % 7 === 6 ? 1 : i % 7 === 1 ? 1.6 : 0.01 * (i % 13)));
  const bytes = encode([
    { tag: 'META', dtype: 4, data: new TextEncoder().encode(JSON.stringify(meta)), count: new TextEncoder().encode(JSON.stringify(meta)).length },
    { tag: 'NORM', dtype: 1, data: f32Bytes(norm), count: 4 * D },
    { tag: 'FTLH', dtype: 2, data: i16Bytes(ftlh), count: n * D, scale: scales[0] },
    { tag: 'FTRH', dtype: 2, data: i16Bytes(ftrh), count: n * D, scale: scales[1] },
    { tag: 'PCAB', dtype: 1, data: f32Bytes(pcab), count: pcab.length },
    { tag: 'PCLH', dtype: 1, data: f32Bytes(Float32Array.from({ length: n * p }, (_, i) => i)), count: n * p },
    { tag: 'PCRH', dtype: 1, data: f32Bytes(Float32Array.from({ length: n * p }, (_, i) => -i)), count: n * p },
    { tag: 'WIND', dtype: 3, data: i32Bytes(wind), count: 3 * n },
    { tag: 'WAUG', dtype: 1, data: f32Bytes(Float32Array.from({ length: n }, (_, i) => [0.5, 1, 1.5][i % 3])), count: n },
    { tag: 'POSE', dtype: 2, data: i16Bytes(pose), count: 63 * f, scale: scales[2] },
    { tag: 'HEAD', dtype: 1, data: f32Bytes(head), count: 7 * f },
  ]);
  return { bytes, meta, q: { ftlh, ftrh, pose }, scales, norm, pcab, wind, head };
}

// ---- corruption helpers (all on copies) ----

function u32(b: Uint8Array, at: number, v?: number): number {
  const dv = new DataView(b.buffer, b.byteOffset, b.length);
  if (v !== undefined) dv.setUint32(at, v, true);
  return dv.getUint32(at, true);
}
const fixCrc = (b: Uint8Array) => { u32(b, 16, cmdbChecksum(b)); return b; };
function entryAt(b: Uint8Array, tag: string): number {
  const i = inspectMotionDatabase(b).sections.findIndex((s) => s.tag === tag);
  if (i < 0) throw new Error(`no ${tag}`);
  return CMDB_HEADER_BYTES + CMDB_ENTRY_BYTES * i;
}
/** Drops one entry from the section table (the data stays behind as unreferenced bytes), fixes the CRC. */
function withoutSection(src: Uint8Array, tag: string): Uint8Array {
  const b = src.slice(), at = entryAt(b, tag), n = u32(b, 12);
  b.copyWithin(at, at + CMDB_ENTRY_BYTES, CMDB_HEADER_BYTES + CMDB_ENTRY_BYTES * n);
  b.fill(0, CMDB_HEADER_BYTES + CMDB_ENTRY_BYTES * (n - 1), CMDB_HEADER_BYTES + CMDB_ENTRY_BYTES * n);
  u32(b, 12, n - 1);
  return fixCrc(b);
}
/** Re-encodes the file with its META replaced (all other sections byte-identical). */
function withMeta(src: Uint8Array, edit: (m: Record<string, unknown>) => unknown, raw?: Uint8Array): Uint8Array {
  const layout = inspectMotionDatabase(src);
  return encode(layout.sections.map((s) => {
    const data = src.slice(s.offset, s.offset + s.byteLength);
    if (s.tag !== 'META') return { ...s, data };
    const m = JSON.parse(new TextDecoder().decode(data));
    const text = raw ?? new TextEncoder().encode(JSON.stringify(edit(m) ?? m));
    return { ...s, data: text, count: text.length };
  }));
}

function expectCode(bytes: ArrayBuffer | Uint8Array, code: MotionDbErrorCode, message?: RegExp): MotionDbError {
  let err: unknown;
  try { readMotionDatabase(bytes); } catch (e) { err = e; }
  expect(err, `expected ${code}`).toBeInstanceOf(MotionDbError);
  const e = err as MotionDbError;
  expect(e.code, e.message).toBe(code);
  if (message) expect(e.message).toMatch(message);
  return e;
}

// ---- the tests ----

describe('crc32', () => {
  // zlib.crc32 exists from Node 20.15 / 22.2.
  it.skipIf(typeof zlib.crc32 !== 'function')('equals zlib.crc32 for every alignment and length, and chains', () => {
    expect(crc32(new TextEncoder().encode('123456789'))).toBe(0xcbf43926);
    const b = Uint8Array.from({ length: 5000 }, (_, i) => (i * 2654435761) >>> 23);
    for (const start of [0, 1, 2, 3, 5, 8]) for (const end of [start, start + 1, start + 7, start + 8, start + 9, 333, 5000]) {
      expect(crc32(b, 0, start, end), `[${start}, ${end})`).toBe(zlib.crc32(b.subarray(start, end)));
      expect(crc32(b.subarray(start, end)), `view [${start}, ${end})`).toBe(zlib.crc32(b.subarray(start, end)));
    }
    expect(crc32(b.subarray(1234), crc32(b.subarray(0, 1234)))).toBe(zlib.crc32(b));
  });
});

describe('readMotionDatabase on a synthetic database', () => {
  const s = synthetic();

  it('reads every section into the MotionDatabase shape', () => {
    const db = readMotionDatabase(s.bytes);
    expect(db.windows).toBe(10);
    expect(db.frames).toBe(40);
    expect(db.meta.name).toBe('synthetic');
    expect(db.meta.clips[1].poseOffset).toBe(20);
    for (const [hand, q, sc] of [[db.left, s.q.ftlh, s.scales[0]], [db.right, s.q.ftrh, s.scales[1]]] as const) {
      expect(hand.n).toBe(10);
      expect(hand.dims).toBe(81);
      expect(hand.pcaDims).toBe(12);
      expect(hand.features).toBeInstanceOf(Float32Array);
      expect(hand.features.length).toBe(810);
      const scale = Math.fround(sc);
      for (let i = 0; i < q.length; i++) if (hand.features[i] !== Math.fround(q[i] * scale)) throw new Error(`feature ${i}`);
      expect(hand.pcaComponents.length).toBe(12 * 81);
      expect(hand.projected.length).toBe(120);
    }
    expect(Array.from(db.left.offset)).toEqual(Array.from(s.norm.subarray(0, 81)));
    expect(Array.from(db.left.scale)).toEqual(Array.from(s.norm.subarray(81, 162)));
    expect(Array.from(db.right.offset)).toEqual(Array.from(s.norm.subarray(162, 243)));
    expect(Array.from(db.right.scale)).toEqual(Array.from(s.norm.subarray(243, 324)));
    const half = 81 + 12 * 81;
    expect(Array.from(db.left.pcaMean)).toEqual(Array.from(s.pcab.subarray(0, 81)));
    expect(Array.from(db.left.pcaComponents)).toEqual(Array.from(s.pcab.subarray(81, half)));
    expect(Array.from(db.right.pcaMean)).toEqual(Array.from(s.pcab.subarray(half, half + 81)));
    expect(Array.from(db.right.pcaComponents)).toEqual(Array.from(s.pcab.subarray(half + 81)));
    expect(db.right.projected[5]).toBe(-5);
    for (let w = 0; w < 10; w++) {
      expect([db.windowSubject[w], db.windowClip[w], db.windowFrame[w]]).toEqual(Array.from(s.wind.subarray(3 * w, 3 * w + 3)));
    }
    expect(Array.from(db.windowAug.subarray(0, 4))).toEqual([0.5, 1, 1.5, 0.5]);
    expect(db.poses.length).toBe(63 * 40);
    expect(db.poses[100]).toBe(Math.fround(s.q.pose[100] * Math.fround(s.scales[2])));
    expect(Array.from(db.head)).toEqual(Array.from(s.head));
    expect(windowPoseRow(db, 1)).toBe(20 + db.windowFrame[1]);
  });

  it('every output array owns its buffer (so arrays can be transferred to a Worker one by one)', () => {
    const db = readMotionDatabase(s.bytes);
    const arrays: (Float32Array | Int32Array)[] = [db.left, db.right].flatMap((h) => [h.features, h.offset, h.scale, h.pcaMean, h.pcaComponents, h.projected]);
    arrays.push(db.windowSubject, db.windowClip, db.windowFrame, db.windowAug, db.poses, db.head);
    const buffers = new Set(arrays.map((a) => a.buffer));
    expect(buffers.size).toBe(arrays.length);
    expect(buffers.has(s.bytes.buffer)).toBe(false);
  });

  it('accepts an ArrayBuffer, an aligned view, and a misaligned view (copied)', () => {
    const want = readMotionDatabase(s.bytes);
    expect(readMotionDatabase(s.bytes.slice().buffer).left.features).toEqual(want.left.features);
    for (const pad of [1, 3, 4, 8, 13]) {
      const big = new Uint8Array(s.bytes.length + pad + 5);
      big.set(s.bytes, pad);
      const view = big.subarray(pad, pad + s.bytes.length);
      const db = readMotionDatabase(view);
      expect(db.left.features).toEqual(want.left.features);
      expect(db.head).toEqual(want.head);
      expect(db.poses).toEqual(want.poses);
    }
    // A Node Buffer from the shared pool has an arbitrary byteOffset.
    expect(readMotionDatabase(Buffer.from(s.bytes)).right.projected).toEqual(want.right.projected);
  });

  it('inspectMotionDatabase lists the sections in file order', () => {
    const layout = inspectMotionDatabase(s.bytes);
    expect(layout.sections.map((x) => x.tag)).toEqual(['META', 'NORM', 'FTLH', 'FTRH', 'PCAB', 'PCLH', 'PCRH', 'WIND', 'WAUG', 'POSE', 'HEAD']);
    expect(layout.fileBytes).toBe(s.bytes.length);
    expect(layout.crc32).toBe(crc32(s.bytes, crc32(s.bytes, 0, 0, 16), 20));
    expect(CMDB_VERSION).toBe(2);
  });

  it('sections with tags it does not know are skipped, still bounds-checked and checksummed (the format grows by tags)', () => {
    const layout = inspectMotionDatabase(s.bytes);
    const sections = layout.sections.map((x) => ({ ...x, data: s.bytes.slice(x.offset, x.offset + x.byteLength) }));
    const extra = encode([...sections, { tag: 'XTRA', dtype: 1, data: f32Bytes([1, 2, 3]), count: 3 }]);
    const db = readMotionDatabase(extra);
    expect(db.left.features).toEqual(readMotionDatabase(s.bytes).left.features);
    expect(inspectMotionDatabase(extra).sections.map((x) => x.tag)).toContain('XTRA');
    const bad = extra.slice();
    bad[bad.length - 1] ^= 1; // inside XTRA
    expectCode(bad, 'checksum');
  });

  // How fast is measured by `npm run bench` (load + index build), not asserted here: a timed test flakes.
  it('reads a 4 MB database (and prints how long it took)', () => {
    const big = synthetic(5760, 9600).bytes;
    expect(big.length).toBeGreaterThan(3.9e6);
    const times: number[] = [];
    for (let k = 0; k < 7; k++) {
      const t0 = performance.now();
      readMotionDatabase(big);
      times.push(performance.now() - t0);
    }
    times.sort((a, b) => a - b);
    console.log(`read ${(big.length / 1e6).toFixed(2)} MB: best ${times[0].toFixed(2)} ms, median ${times[3].toFixed(2)} ms`);
    expect(readMotionDatabase(big).windows).toBe(5760);
  });
});

/** Every corruption, applied to one valid file. */
function corruptionSuite(label: string, load: () => Uint8Array) {
  describe(`rejects corrupt variants of ${label}`, () => {
    it('bad-magic: a wrong magic, and an HTML page served in its place', () => {
      const b = load().slice();
      b[0] = 0x58;
      expectCode(b, 'bad-magic', /magic is "XMDB", expected "CMDB"/);
      expectCode(new TextEncoder().encode('<!doctype html><html><body>index</body></html>'), 'bad-magic', /HTML page/);
    });

    it('unknown-version: versions 1 (header outside the checksum) and 3', () => {
      for (const v of [1, 3]) {
        const b = load().slice();
        u32(b, 4, v);
        expectCode(fixCrc(b), 'unknown-version', new RegExp(`version ${v}; this reader knows version 2 only`));
      }
    });

    it('bad-header: a reserved header byte that is not zero (even with a valid CRC)', () => {
      const b = load().slice();
      b[27] = 1;
      expectCode(fixCrc(b), 'bad-header', /header byte 27 is 0x01/);
    });

    it('every byte counts: 1,000 random 4-byte overwrites within the first 256 bytes are all rejected (200 on a multi-MB file)', () => {
      // The experiment of issue 16: in version 1 the 32-byte header lay outside the CRC and 37 of 1,000
      // such overwrites were accepted. A fixed seed, so a failure names a reproducible overwrite.
      const b = load(), c = b.slice();
      let seed = 0x2545f491;
      const rand = () => { seed ^= seed << 13; seed ^= seed >>> 17; seed ^= seed << 5; return (seed >>> 0) / 2 ** 32; };
      const accepted: string[] = [];
      // The control re-reads whole files: on the small ones only (it needs no 3 MB database to show it).
      // Each rejection of a structurally valid overwrite costs a CRC of the whole file: 200 on basketball's 3 MB.
      const withControl = b.length < 1 << 20, trials = withControl ? 1000 : 200;
      let changed = 0, control = 0;
      for (let t = 0; t < trials; t++) {
        const at = Math.floor(rand() * (256 - 4));
        for (let k = 0; k < 4; k++) c[at + k] = Math.floor(rand() * 256);
        const crcField = c.slice(16, 20);
        if (c.subarray(at, at + 4).some((v, k) => v !== b[at + k])) {
          changed++;
          try { readMotionDatabase(c); accepted.push(`offset ${at}`); } catch (e) { expect(e).toBeInstanceOf(MotionDbError); }
          // Negative control: the same overwrite with the checksum recomputed afterwards (a file whose
          // checksum protects nothing) must sometimes pass, or this experiment could not see a gap.
          if (withControl && (at >= 20 || at + 4 <= 16)) { try { readMotionDatabase(fixCrc(c)); control++; } catch { /* rejected by a structural check */ } }
        }
        c.set(crcField, 16);
        c.set(b.subarray(at, at + 4), at); // restore: one overwrite at a time
      }
      expect(c).toEqual(b);
      expect(changed).toBeGreaterThan(0.9 * trials);
      expect(accepted).toEqual([]);
      if (withControl) expect(control).toBeGreaterThan(0);
    }, 180_000);

    it('truncated: by 1 byte, by half, below the header, and a file with trailing bytes', () => {
      const b = load();
      expectCode(b.slice(0, b.length - 1), 'truncated', new RegExp(`file is ${b.length - 1} bytes but its header says ${b.length}: 1 bytes are missing`));
      expectCode(b.slice(0, b.length >> 1), 'truncated', /bytes are missing/);
      expectCode(b.slice(0, 20), 'truncated', /shorter than the 32-byte header/);
      expectCode(b.slice(0, 2), 'truncated');
      const longer = new Uint8Array(b.length + 8);
      longer.set(b);
      expectCode(longer, 'truncated', /8 unexpected trailing bytes/);
    });

    it('bad-section: an offset past the end (even with a valid CRC)', () => {
      const b = load().slice(), at = entryAt(b, 'FTLH');
      const len = u32(b, at + 12);
      u32(b, at + 8, align8(b.length - (len >> 1)));
      expectCode(fixCrc(b), 'bad-section', new RegExp(`section FTLH: ${len} bytes at offset \\d+ run past the end of the ${b.length}-byte file`));
      const c = load().slice();
      u32(c, entryAt(c, 'HEAD') + 8, 0xfffffff8);
      expectCode(fixCrc(c), 'bad-section', /section HEAD: \d+ bytes at offset 4294967288 run past the end/);
    });

    it('bad-section: misaligned offset, byteLength ≠ count × size, unknown or wrong dtype, duplicate, overlap, table past the end', () => {
      const b = load();
      const edit = (fn: (c: Uint8Array) => void) => { const c = b.slice(); fn(c); return fixCrc(c); };
      expectCode(edit((c) => u32(c, entryAt(c, 'NORM') + 8, u32(c, entryAt(c, 'NORM') + 8) + 4)), 'bad-section', /NORM.*not a multiple of 8/);
      expectCode(edit((c) => u32(c, entryAt(c, 'WAUG') + 16, u32(c, entryAt(c, 'WAUG') + 16) + 1)), 'bad-section', /WAUG.*byteLength \d+ but \d+ float32 elements take \d+ bytes/);
      expectCode(edit((c) => u32(c, entryAt(c, 'PCAB') + 4, 7)), 'bad-section', /PCAB.*unknown dtype 7/);
      expectCode(edit((c) => u32(c, entryAt(c, 'WIND') + 4, 1)), 'bad-section', /WIND.*dtype 1 \(float32\), the format requires 3 \(int32\)/);
      expectCode(edit((c) => { const at = entryAt(c, 'PCRH'); c.set([0x50, 0x43, 0x4c, 0x48], at); }), 'bad-section', /PCLH appears twice/);
      expectCode(edit((c) => { const a = entryAt(c, 'PCLH'), d = entryAt(c, 'PCRH'); u32(c, d + 8, u32(c, a + 8)); }), 'bad-section', /overlap/);
      expectCode(edit((c) => u32(c, entryAt(c, 'META') + 8, 32)), 'bad-section', /inside the header and section table/);
      expectCode(edit((c) => new DataView(c.buffer).setFloat32(entryAt(c, 'POSE') + 20, 0, true)), 'bad-section', /POSE.*scale 0/);
      expectCode(edit((c) => u32(c, 12, 10_000_000)), 'bad-section', /section table of 10000000 entries/);
    });

    it('checksum: one flipped payload byte', () => {
      const b = load().slice();
      const pose = inspectMotionDatabase(b).sections.find((x) => x.tag === 'POSE')!;
      b[pose.offset + (pose.byteLength >> 1)] ^= 0x10;
      expectCode(b, 'checksum', /CRC-32 of the file \(all bytes but the checksum field \[16, 20\)\) is 0x[0-9a-f]{8} but the header says 0x[0-9a-f]{8}/);
      const t = load().slice();
      t[40] ^= 1; // in the section table (a tag or dtype byte): also covered
      expect(() => readMotionDatabase(t)).toThrow(MotionDbError);
      const h = load().slice();
      u32(h, 12, u32(h, 12) - 1); // the header's section count, the table still valid without its last entry
      expectCode(h, 'checksum');
      const c = load().slice();
      c[17] ^= 0x40; // the checksum field itself
      expectCode(c, 'checksum');
    });

    it('missing-section: a required section removed from the table (CRC rewritten)', () => {
      expectCode(withoutSection(load(), 'HEAD'), 'missing-section', /required section HEAD missing; the file has META, NORM/);
      expectCode(withoutSection(withoutSection(load(), 'PCAB'), 'FTRH'), 'missing-section', /sections FTRH, PCAB missing/);
    });

    it('bad-meta: META not JSON, not UTF-8, a wrong field, and counts that do not fit META', () => {
      const b = load();
      const meta = inspectMotionDatabase(b).sections.find((x) => x.tag === 'META')!;
      const notJson = b.slice();
      notJson[meta.offset] = 0x58;
      expectCode(fixCrc(notJson), 'bad-meta', /META is not JSON/);
      const notUtf8 = b.slice();
      notUtf8[meta.offset + 3] = 0xff;
      expectCode(fixCrc(notUtf8), 'bad-meta', /not valid UTF-8/);
      expectCode(withMeta(b, () => [1, 2]), 'bad-meta', /not a JSON object/);
      expectCode(withMeta(b, (m) => { m.featureFrame = 'chest'; }), 'bad-meta', /META.featureFrame is "chest", expected "head" or "headYaw"/);
      expectCode(withMeta(b, (m) => { delete m.pcaDims; }), 'bad-meta', /META.pcaDims is missing/);
      expectCode(withMeta(b, (m) => { (m.joints as string[]).reverse(); }), 'bad-meta', /META.joints/);
      expectCode(withMeta(b, (m) => { (m.clips as { poseOffset: number }[])[0].poseOffset = 1e6; }), 'bad-meta', /clips\[0\].*covers pose frames/);
      expectCode(withMeta(b, (m) => { m.windows = (m.windows as number) + 1; }), 'bad-meta', /section FTLH holds \d+ values but META \(windows \d+ × featureDims 81\) needs \d+/);
      expectCode(withMeta(b, (m) => { m.frames = (m.frames as number) + 1; }), 'bad-meta', /section POSE holds/);
      expectCode(withMeta(b, (m) => { m.pcaDims = (m.pcaDims as number) - 1; }), 'bad-meta', /section PCAB holds/);
      // The same mismatch made in the table instead: FTRH one row short.
      const short = b.slice(), at = entryAt(short, 'FTRH');
      u32(short, at + 16, u32(short, at + 16) - 81);
      u32(short, at + 12, u32(short, at + 12) - 162);
      expectCode(fixCrc(short), 'bad-meta', /section FTRH holds/);
    });

    it('bad-section: window records that point outside their clips', () => {
      const b = load().slice(), wind = inspectMotionDatabase(b).sections.find((x) => x.tag === 'WIND')!;
      const dv = new DataView(b.buffer);
      dv.setInt32(wind.offset + 4, 999, true);
      expectCode(fixCrc(b), 'bad-section', /WIND: window 0 has clip index 999/);
      const c = load().slice();
      new DataView(c.buffer).setInt32(wind.offset + 8, 1 << 20, true);
      expectCode(fixCrc(c), 'bad-section', /WIND: window 0 ends at frame 1048576/);
    });

    it('the unmodified file still reads (the helpers themselves do not corrupt)', () => {
      expect(readMotionDatabase(fixCrc(load().slice())).windows).toBeGreaterThan(0);
      expect(readMotionDatabase(withMeta(load(), () => undefined)).windows).toBeGreaterThan(0);
    });
  });
}

corruptionSuite('the synthetic database', () => synthetic().bytes);
if (existsSync(TINY)) corruptionSuite('tests/vectors/tiny.cmdb', () => new Uint8Array(readFileSync(TINY)));
// The largest shipped database, the one issue 16's overwrite experiment was run on.
const LARGEST = join(ROOT, 'public/motiondb/basketball.cmdb');
if (existsSync(LARGEST)) corruptionSuite('public/motiondb/basketball.cmdb', () => new Uint8Array(readFileSync(LARGEST)));
else it.skip('corruptions of tests/vectors/tiny.cmdb (skipped: the Python side has not generated it yet)', () => {});

describe('the optional CONT section (foot contacts)', () => {
  const tiny = () => new Uint8Array(readFileSync(TINY));
  const contAt = (b: Uint8Array) => inspectMotionDatabase(b).sections.find((x) => x.tag === 'CONT')!;
  it.skipIf(!existsSync(TINY))('rejects bits outside the mask, a wrong dtype or count, and a CONT that META does not declare or declares and lacks', () => {
    const edit = (fn: (c: Uint8Array) => void) => { const c = tiny().slice(); fn(c); return fixCrc(c); };
    expectCode(edit((c) => u32(c, contAt(c).offset + 12, 0x10)), 'bad-section', /section CONT: frame 3 has bits 0x10 outside 0xf/);
    expectCode(edit((c) => u32(c, contAt(c).offset, 0xffffffff)), 'bad-section', /section CONT: frame 0 has bits 0xffffffff/);
    expectCode(edit((c) => u32(c, entryAt(c, 'CONT') + 4, 1)), 'bad-section', /CONT.*dtype 1 \(float32\), the format requires 3 \(int32\)/);
    expectCode(edit((c) => { const at = entryAt(c, 'CONT'); u32(c, at + 12, u32(c, at + 12) - 4); u32(c, at + 16, u32(c, at + 16) - 1); }), 'bad-meta', /section CONT holds 44 values but META \(frames 45\) needs 45/);
    expectCode(withoutSection(tiny(), 'CONT'), 'missing-section', /section CONT missing, but META.contacts says/);
    expectCode(withMeta(tiny(), (m) => { (m.contacts as Record<string, unknown>).version = 2; }), 'bad-meta', /META.contacts.version is 2, expected 1/);
    // Without both, a database simply has no contact labels.
    const none = withMeta(withoutSection(tiny(), 'CONT'), (m) => { delete m.contacts; });
    expect(readMotionDatabase(none).contacts).toBeNull();
  });
});

describe('tests/vectors/tiny.cmdb (from the Python ingest)', () => {
  it.skipIf(!existsSync(TINY))(`reads${existsSync(TINY) ? '' : ' (skipped: tests/vectors/tiny.cmdb not generated yet)'}`, () => {
    const db = readMotionDatabase(new Uint8Array(readFileSync(TINY)));
    expect(db.windows).toBeGreaterThan(0);
    expect(db.left.features.length).toBe(db.windows * 81);
    for (const a of [db.left.features, db.right.features, db.poses, db.head]) for (let i = 0; i < a.length; i++) if (!Number.isFinite(a[i])) throw new Error('non-finite');
  });
});

// ---- the real databases, as listed in public/motiondb/index.json ----

const INDEX = join(ROOT, 'public/motiondb/index.json');
interface IndexEntry { name: string; file: string; windows?: number; frames?: number; bytes?: number; clips?: number }
const index: { databases: IndexEntry[] } | null = existsSync(INDEX) ? JSON.parse(readFileSync(INDEX, 'utf8')) : null;

describe('public/motiondb databases', () => {
  if (!index) {
    it.skip('all (skipped: public/motiondb/index.json not built yet; run npm run ingest)', () => {});
    return;
  }
  for (const entry of index.databases) {
    const path = join(ROOT, 'public/motiondb', entry.file);
    const built = existsSync(path);
    it.skipIf(!built)(`${entry.name}${built ? '' : ` (skipped: ${entry.file} listed in index.json but not built yet)`}`, () => {
      const bytes = new Uint8Array(readFileSync(path));
      const t0 = performance.now();
      const db = readMotionDatabase(bytes);
      const ms = performance.now() - t0;
      console.log(`${entry.file}: ${(bytes.length / 1e6).toFixed(2)} MB, ${db.windows} windows, ${db.frames} frames, read in ${ms.toFixed(1)} ms`);
      expect(db.meta.name).toBe(entry.name);
      // index.json counts the stored windows; the reader adds one mirrored copy of each where META asks.
      if (entry.windows !== undefined) expect(db.windows).toBe(entry.windows * (db.meta.mirrorWindows ? 2 : 1));
      expect(readMotionDatabase(bytes, { stored: true }).windows).toBe(db.meta.windows);
      if (entry.frames !== undefined) expect(db.frames).toBe(entry.frames);
      if (entry.clips !== undefined) expect(db.meta.clips.length).toBe(entry.clips);
      if (entry.bytes !== undefined) expect(bytes.length).toBe(entry.bytes);
      expect(bytes.length).toBeLessThanOrEqual(4 * 1024 * 1024);
    });
  }
});

// ---- fetchMotionDatabase ----

describe('fetchMotionDatabase', () => {
  const body = synthetic().bytes;
  const respond = (status: number, bytes: Uint8Array, statusText = ''): FetchLike => async () => ({
    ok: status >= 200 && status < 300, status, statusText,
    arrayBuffer: async () => bytes.slice().buffer,
  });

  it('fetches, reads and reports timing', async () => {
    const seen: string[] = [];
    const r = await fetchMotionDatabase('/motiondb/x.cmdb', async (u) => { seen.push(u); return respond(200, body)(u); });
    expect(seen).toEqual(['/motiondb/x.cmdb']);
    expect(r.db.windows).toBe(10);
    expect(r.bytes).toBe(body.length);
    expect(r.url).toBe('/motiondb/x.cmdb');
    expect(r.fetchMs).toBeGreaterThanOrEqual(0);
    expect(r.parseMs).toBeGreaterThanOrEqual(0);
  });

  it('HTTP errors and network failures throw MotionDbLoadError naming the status', async () => {
    const e = await fetchMotionDatabase('/motiondb/nope.cmdb', respond(404, new Uint8Array(0), 'Not Found')).catch((x) => x);
    expect(e).toBeInstanceOf(MotionDbLoadError);
    expect(e.status).toBe(404);
    expect(e.message).toBe('GET /motiondb/nope.cmdb: HTTP 404 Not Found');
    const n = await fetchMotionDatabase('/m.cmdb', async () => { throw new TypeError('Failed to fetch'); }).catch((x) => x);
    expect(n).toBeInstanceOf(MotionDbLoadError);
    expect(n.status).toBeNull();
    expect(n.message).toMatch(/GET \/m.cmdb failed before any response: Failed to fetch/);
  });

  it('a short or broken body throws MotionDbError with the URL in the message', async () => {
    const t = await fetchMotionDatabase('/m.cmdb', respond(200, body.slice(0, 1000))).catch((x) => x);
    expect(t).toBeInstanceOf(MotionDbError);
    expect(t.code).toBe('truncated');
    expect(t.message).toMatch(/^\/m.cmdb: file is 1000 bytes/);
    const broken: FetchLike = async () => ({ ok: true, status: 200, statusText: 'OK', arrayBuffer: async () => { throw new Error('network reset'); } });
    const b = await fetchMotionDatabase('/m.cmdb', broken).catch((x) => x);
    expect(b.code).toBe('truncated');
    expect(b.message).toMatch(/broke off: network reset/);
  });
});
