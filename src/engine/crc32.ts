// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF): the same value
// as zlib.crc32 / binascii.crc32 in the Python ingest, which writes it into every .cmdb header.
//
// Slicing-by-8: eight 256-entry tables let the loop consume 8 bytes per iteration, about 5× faster than
// the byte-at-a-time loop, which matters because the reader checksums a multi-megabyte database at load.

let tables: Uint32Array | null = null;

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
  // Eight bytes per step: fold the current CRC into the first four, then look all eight up at once.
  const end8 = end - ((end - i) & 7);
  while (i < end8) {
    const a = (c ^ (bytes[i] | (bytes[i + 1] << 8) | (bytes[i + 2] << 16) | (bytes[i + 3] << 24))) >>> 0;
    c =
      t[7 * 256 + (a & 0xff)] ^
      t[6 * 256 + ((a >>> 8) & 0xff)] ^
      t[5 * 256 + ((a >>> 16) & 0xff)] ^
      t[4 * 256 + (a >>> 24)] ^
      t[3 * 256 + bytes[i + 4]] ^
      t[2 * 256 + bytes[i + 5]] ^
      t[1 * 256 + bytes[i + 6]] ^
      t[bytes[i + 7]];
    i += 8;
  }
  while (i < end) c = t[(c ^ bytes[i++]) & 0xff] ^ (c >>> 8);
  return ~c >>> 0;
}
