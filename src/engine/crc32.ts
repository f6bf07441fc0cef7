// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF): the same value
// as zlib.crc32 / binascii.crc32 in the Python ingest, which writes it into every .cmdb header.
//
// Slicing-by-8: eight 256-entry tables let the loop consume 8 bytes per iteration, about 5× faster than
// the byte-at-a-time loop, which matters because the reader checksums a multi-megabyte database at load.

let tables: Uint32Array | null = null;

// Word reads assume little-endian memory (every shipping browser and Node target); elsewhere the byte loop runs.
const LITTLE_ENDIAN = new Uint8Array(Uint16Array.of(1).buffer)[0] === 1;

/** Builds the 8 × 256 lookup tables once (8 KiB), on first use. */
function crcTables(): Uint32Array {
  if (tables) return tables;
  const t = new Uint32Array(8 * 256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  // Table k maps a byte to its CRC contribution when followed by k zero bytes.
  for (let n = 0; n < 256; n++) {
    let c = t[n];
    for (let k = 1; k < 8; k++) {
      c = t[c & 0xff] ^ (c >>> 8);
      t[k * 256 + n] = c >>> 0;
    }
  }
  tables = t;
  return t;
}

/**
 * CRC-32 of `bytes[start, end)`. Pass the previous result as `crc` to continue a running checksum
 * over several chunks (crc32(b) === crc32(b.subarray(k), crc32(b.subarray(0, k)))).
 */
export function crc32(bytes: Uint8Array, crc = 0, start = 0, end = bytes.length): number {
  const t = crcTables();
  let c = ~crc >>> 0;
  let i = start;
  // Align to a 4-byte boundary byte by byte, then read whole little-endian words: two word loads per
  // 8 bytes instead of eight byte loads. This also makes the loop short enough that V8 optimises it
  // within the first few hundred kilobytes, which dominates a cold, first-load checksum.
  while (i < end && ((bytes.byteOffset + i) & 3) !== 0) c = t[(c ^ bytes[i++]) & 0xff] ^ (c >>> 8);
  const words = (end - i) >>> 3;
  if (words > 0 && LITTLE_ENDIAN) {
    const w = new Uint32Array(bytes.buffer, bytes.byteOffset + i, words * 2);
    for (let k = 0; k < w.length; k += 2) {
      const a = c ^ w[k], b = w[k + 1];
      c =
        t[1792 + (a & 0xff)] ^ t[1536 + ((a >>> 8) & 0xff)] ^ t[1280 + ((a >>> 16) & 0xff)] ^ t[1024 + (a >>> 24)] ^
        t[768 + (b & 0xff)] ^ t[512 + ((b >>> 8) & 0xff)] ^ t[256 + ((b >>> 16) & 0xff)] ^ t[b >>> 24];
    }
    i += words * 8;
  }
  while (i < end) c = t[(c ^ bytes[i++]) & 0xff] ^ (c >>> 8);
  return ~c >>> 0;
}
