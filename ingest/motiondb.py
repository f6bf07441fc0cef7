"""The `.cmdb` writer and reader (docs/motiondb-format.md, version 2).

The reader is used by the tests and by `--check`; the engine has its own (src/engine/motiondb.ts),
and both are held to tests/vectors/.
"""
from __future__ import annotations

import json
import os
import struct
import tempfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MAGIC = b"CMDB"
VERSION = 2
CRC_AT = 16  # the checksum covers every byte of the file except its own field [16, 20)
HEADER = 32
ENTRY = 24
F32, I16Q, I32, UTF8 = 1, 2, 3, 4
ELEM = {F32: 4, I16Q: 2, I32: 4, UTF8: 1}
ORDER = ["META", "NORM", "FTLH", "FTRH", "PCAB", "PCLH", "PCRH", "WIND", "WAUG", "POSE", "HEAD"]
# Optional sections: tag → dtype. A reader that does not know one skips it; one that does checks it.
OPTIONAL = {"CONT": I32}
CONTACT_MASK = 0xF  # the 4 bits of contacts.CONTACT_POINTS


class FormatError(ValueError):
    pass


@dataclass
class Section:
    tag: str
    dtype: int
    data: bytes
    count: int
    scale: float = 1.0


def quantise(x: np.ndarray) -> tuple[np.ndarray, float, float]:
    """float → int16 with one scale for the whole array: value = int16 × scale, scale = max|x| / 32767
    (held as float32, exactly as stored). Returns (int16 array, scale, the largest error made)."""
    x = np.asarray(x, dtype=np.float64)
    m = float(np.max(np.abs(x))) if x.size else 0.0
    scale = float(np.float32(m / 32767.0)) if m > 0 else 1.0
    q = np.clip(np.rint(x / scale), -32767, 32767).astype(np.int16)
    back = q.astype(np.float32) * np.float32(scale)
    err = float(np.max(np.abs(back.astype(np.float64) - x))) if x.size else 0.0
    return q, scale, err


def dequantise(q: np.ndarray, scale: float) -> np.ndarray:
    return q.astype(np.float32) * np.float32(scale)


def f32(tag: str, a: np.ndarray) -> Section:
    a = np.ascontiguousarray(a, dtype="<f4")
    return Section(tag, F32, a.tobytes(), a.size)


def i32(tag: str, a: np.ndarray) -> Section:
    a = np.ascontiguousarray(a, dtype="<i4")
    return Section(tag, I32, a.tobytes(), a.size)


def i16q(tag: str, q: np.ndarray, scale: float) -> Section:
    q = np.ascontiguousarray(q, dtype="<i2")
    return Section(tag, I16Q, q.tobytes(), q.size, scale)


def utf8(tag: str, text: str) -> Section:
    b = text.encode("utf-8")
    return Section(tag, UTF8, b, len(b))


def meta_json(meta: dict) -> str:
    # Key order is the order the builder inserts; floats are rounded by the builder, so the text
    # (Python's shortest round-trip repr) is the same on every run.
    return json.dumps(meta, ensure_ascii=False, separators=(",", ":"), allow_nan=False)


def _align8(n: int) -> int:
    return (n + 7) & ~7


def encode(sections: list[Section]) -> bytes:
    n = len(sections)
    pos = _align8(HEADER + ENTRY * n)
    table = bytearray()
    chunks: list[tuple[int, bytes]] = []
    for s in sections:
        if len(s.tag) != 4:
            raise ValueError(f"bad tag {s.tag!r}")
        if len(s.data) != s.count * ELEM[s.dtype]:
            raise ValueError(f"section {s.tag}: {len(s.data)} bytes for {s.count} elements")
        table += struct.pack("<4sIIIIf", s.tag.encode("ascii"), s.dtype, pos, len(s.data), s.count, s.scale)
        chunks.append((pos, s.data))
        pos = _align8(pos + len(s.data))
    total = chunks[-1][0] + len(chunks[-1][1]) if chunks else HEADER + ENTRY * n
    buf = bytearray(total)
    buf[HEADER:HEADER + len(table)] = table
    for off, data in chunks:
        buf[off:off + len(data)] = data
    buf[0:HEADER] = struct.pack("<4sIIII12x", MAGIC, VERSION, total, n, 0)
    buf[CRC_AT:CRC_AT + 4] = struct.pack("<I", checksum(bytes(buf)))
    return bytes(buf)


def checksum(data: bytes) -> int:
    """CRC-32 of bytes [0, 16) then [20, end): the whole file but the checksum field."""
    return zlib.crc32(data[CRC_AT + 4:], zlib.crc32(data[:CRC_AT])) & 0xFFFFFFFF


def write_atomic(path: Path, data: bytes) -> None:
    """Write to a temporary file in the same folder, then rename: a reader (or a crash) never sees
    a partial database."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; the files are served and committed
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


# -------------------------------------------------------------------------------------------- reader

@dataclass
class Database:
    meta: dict
    sections: dict[str, tuple[int, int, int, int, float]]  # tag → dtype, offset, length, count, scale
    left: np.ndarray  # (N, D) float32 normalised features, dequantised
    right: np.ndarray
    norm: np.ndarray  # (4, D)
    pca_left_mean: np.ndarray
    pca_left: np.ndarray  # (P, D)
    pca_right_mean: np.ndarray
    pca_right: np.ndarray
    proj_left: np.ndarray  # (N, P)
    proj_right: np.ndarray
    wind: np.ndarray  # (N, 3) int32
    waug: np.ndarray  # (N,)
    pose: np.ndarray  # (F, 63) float32
    head: np.ndarray  # (F, 7)
    crc32: int
    contacts: np.ndarray | None = None  # (F,) int32 bit masks (CONT), None when the file has none


def read(data: bytes) -> Database:
    if len(data) < HEADER:
        raise FormatError("shorter than the header")
    magic, version, total, n, crc = struct.unpack_from("<4sIIII", data, 0)
    if magic != MAGIC:
        raise FormatError("bad magic")
    if version != VERSION:
        raise FormatError(f"unknown version {version}")
    if total != len(data):
        raise FormatError(f"fileBytes {total} but the buffer has {len(data)}")
    if any(data[20:HEADER]):
        raise FormatError("reserved header bytes 20–31 are not zero")
    if HEADER + ENTRY * n > total:
        raise FormatError("section table past the end")
    if checksum(data) != crc:
        raise FormatError("checksum mismatch")
    secs: dict[str, tuple[int, int, int, int, float]] = {}
    for k in range(n):
        tag, dt, off, ln, cnt, sc = struct.unpack_from("<4sIIIIf", data, HEADER + ENTRY * k)
        t = tag.decode("ascii")
        if dt not in ELEM:
            raise FormatError(f"{t}: unknown dtype {dt}")
        if off % 8 or off + ln > total or off < HEADER + ENTRY * n:
            raise FormatError(f"{t}: bad offset/length")
        if ln != cnt * ELEM[dt]:
            raise FormatError(f"{t}: byteLength != count × element size")
        secs[t] = (dt, off, ln, cnt, sc)
    for t in ORDER:
        if t not in secs:
            raise FormatError(f"missing section {t}")

    def arr(t: str) -> np.ndarray:
        dt, off, ln, cnt, sc = secs[t]
        if dt == F32:
            return np.frombuffer(data, "<f4", cnt, off).astype(np.float32)
        if dt == I32:
            return np.frombuffer(data, "<i4", cnt, off).astype(np.int32)
        if dt == I16Q:
            return dequantise(np.frombuffer(data, "<i2", cnt, off), sc)
        raise FormatError(f"{t}: not numeric")

    dt, off, ln, _, _ = secs["META"]
    meta = json.loads(data[off:off + ln].decode("utf-8"))
    nw, nf, d, p = meta["windows"], meta["frames"], meta["featureDims"], meta["pcaDims"]
    shapes = {"NORM": 4 * d, "FTLH": nw * d, "FTRH": nw * d, "PCAB": 2 * (d + p * d), "PCLH": nw * p,
              "PCRH": nw * p, "WIND": 3 * nw, "WAUG": nw, "POSE": 63 * nf, "HEAD": 7 * nf}
    for t, c in shapes.items():
        if secs[t][3] != c:
            raise FormatError(f"{t}: count {secs[t][3]} does not fit META (expected {c})")
    contacts = None
    if "CONT" in secs:
        if secs["CONT"][0] != OPTIONAL["CONT"]:
            raise FormatError(f"CONT: dtype {secs['CONT'][0]}, expected int32")
        if secs["CONT"][3] != nf:
            raise FormatError(f"CONT: count {secs['CONT'][3]} does not fit META (expected {nf})")
        contacts = arr("CONT")
        bad = np.flatnonzero((contacts & ~CONTACT_MASK) != 0)
        if bad.size:
            raise FormatError(f"CONT: frame {int(bad[0])} has bits {int(contacts[bad[0]]):#x} outside {CONTACT_MASK:#x}")
        if not isinstance(meta.get("contacts"), dict) or meta["contacts"].get("version") != 1:
            raise FormatError("CONT present but META.contacts.version is not 1")
    elif "contacts" in meta:
        raise FormatError("missing section CONT (META.contacts says the file has contact labels)")
    pcab = arr("PCAB")
    half = d + p * d
    return Database(
        meta=meta, sections=secs,
        left=arr("FTLH").reshape(nw, d), right=arr("FTRH").reshape(nw, d), norm=arr("NORM").reshape(4, d),
        pca_left_mean=pcab[:d], pca_left=pcab[d:half].reshape(p, d),
        pca_right_mean=pcab[half:half + d], pca_right=pcab[half + d:].reshape(p, d),
        proj_left=arr("PCLH").reshape(nw, p), proj_right=arr("PCRH").reshape(nw, p),
        wind=arr("WIND").reshape(nw, 3), waug=arr("WAUG"),
        pose=arr("POSE").reshape(nf, 63), head=arr("HEAD").reshape(nf, 7), crc32=crc, contacts=contacts,
    )
