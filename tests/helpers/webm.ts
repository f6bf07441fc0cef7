// A small WebM (Matroska/EBML) reader for the tests — ffprobe is not on this machine. It walks the
// element tree and returns the video track's codec and size and every block's timestamp, keyframe flag
// and payload, so a test can count frames, check their times and hand the payloads to a VideoDecoder.
// EBML: each element is an ID (a VINT that keeps its length marker), a size (a VINT without it; all ones
// = unknown, allowed for Segment and Cluster) and the payload.

const ID = {
  EBML: 0x1a45dfa3, Segment: 0x18538067, Info: 0x1549a966, TimecodeScale: 0x2ad7b1, Tracks: 0x1654ae6b,
  TrackEntry: 0xae, CodecID: 0x86, Video: 0xe0, PixelWidth: 0xb0, PixelHeight: 0xba, Cluster: 0x1f43b675,
  Timecode: 0xe7, SimpleBlock: 0xa3, BlockGroup: 0xa0, Block: 0xa1, DefaultDuration: 0x23e383,
} as const;
const MASTERS = new Set<number>([ID.Segment, ID.Info, ID.Tracks, ID.TrackEntry, ID.Video, ID.Cluster, ID.BlockGroup]);

export interface WebmBlock { timeMs: number; key: boolean; data: Uint8Array }
export interface WebmInfo { codec: string; width: number; height: number; timecodeScaleNs: number; blocks: WebmBlock[] }

function vint(b: Uint8Array, o: number, keepMarker: boolean): { value: number; len: number; unknown: boolean } {
  const first = b[o];
  if (first === undefined) throw new Error(`EBML: read past the end at ${o}`);
  let len = 1;
  while (len <= 8 && !(first & (0x80 >> (len - 1)))) len++;
  if (len > 8) throw new Error(`EBML: bad VINT at ${o}`);
  let value = keepMarker ? first : first & (0xff >> len);
  let allOnes = (first & (0xff >> len)) === (0xff >> len);
  for (let i = 1; i < len; i++) { value = value * 256 + b[o + i]; if (b[o + i] !== 0xff) allOnes = false; }
  return { value, len, unknown: !keepMarker && allOnes };
}

function uint(b: Uint8Array, o: number, n: number): number { let v = 0; for (let i = 0; i < n; i++) v = v * 256 + b[o + i]; return v; }

export function parseWebm(bytes: Uint8Array): WebmInfo {
  const info: WebmInfo = { codec: '', width: 0, height: 0, timecodeScaleNs: 1_000_000, blocks: [] };
  let clusterTime = 0;
  if (uint(bytes, 0, 4) !== ID.EBML) throw new Error('not EBML: no EBML header');
  const walk = (start: number, end: number): void => {
    let o = start;
    while (o < end) {
      const id = vint(bytes, o, true), size = vint(bytes, o + id.len, false);
      const body = o + id.len + size.len;
      const stop = size.unknown ? end : body + size.value;
      if (stop > bytes.length) throw new Error(`EBML: element 0x${id.value.toString(16)} at ${o} runs past the end`);
      switch (id.value) {
        case ID.TimecodeScale: info.timecodeScaleNs = uint(bytes, body, size.value); break;
        case ID.CodecID: info.codec = new TextDecoder().decode(bytes.subarray(body, stop)); break;
        case ID.PixelWidth: info.width = uint(bytes, body, size.value); break;
        case ID.PixelHeight: info.height = uint(bytes, body, size.value); break;
        case ID.Timecode: clusterTime = uint(bytes, body, size.value); break;
        case ID.SimpleBlock: case ID.Block: {
          const track = vint(bytes, body, false);
          const rel = new DataView(bytes.buffer, bytes.byteOffset + body + track.len, 2).getInt16(0);
          const flags = bytes[body + track.len + 2];
          const key = id.value === ID.SimpleBlock ? (flags & 0x80) !== 0 : info.blocks.length === 0;
          info.blocks.push({ timeMs: ((clusterTime + rel) * info.timecodeScaleNs) / 1e6, key, data: bytes.subarray(body + track.len + 3, stop) });
          break;
        }
        default: if (MASTERS.has(id.value)) walk(body, stop);
      }
      o = stop;
    }
  };
  const ebml = vint(bytes, 0, true), ebmlSize = vint(bytes, ebml.len, false);
  walk(ebml.len + ebmlSize.len + ebmlSize.value, bytes.length);
  return info;
}
