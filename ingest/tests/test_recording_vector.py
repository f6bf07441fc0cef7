"""The recording container (docs/recording-format.md) read by an independent Python reader, written from
the spec alone, against the shared vector tests/vectors/tiny.cmrec and its expected JSON (the Vitest side
is tests/recording-vectors.test.ts)."""
from __future__ import annotations

import json
import struct

from .conftest import VECTORS

HEADER = struct.Struct("<4sHHI")
RECORD = struct.Struct("<B3xdI")


def read_recording(data: bytes) -> tuple[dict, list[tuple[int, float, bytes]]]:
    magic, version, _flags, meta_len = HEADER.unpack_from(data, 0)
    assert magic == b"CMRC", magic
    assert version == 1, version
    meta = json.loads(data[HEADER.size:HEADER.size + meta_len].decode("utf-8"))
    records, at = [], HEADER.size + meta_len
    while at < len(data):
        kind, time, length = RECORD.unpack_from(data, at)
        at += RECORD.size
        records.append((kind, time, data[at:at + length]))
        at += length
    assert at == len(data)
    return meta, records


def test_tiny_cmrec_matches_expected() -> None:
    meta, records = read_recording((VECTORS / "tiny.cmrec").read_bytes())
    expected = json.loads((VECTORS / "tiny.cmrec.expected.json").read_text())
    assert meta == expected["meta"]
    assert [{"kind": k, "time": t, "length": len(b)} for k, t, b in records] == expected["records"]
    by = {k: b for k, _t, b in records}
    assert json.loads(by[16].decode("utf-8")) == expected["control"]
    assert list(struct.unpack("<24d", by[17])) == expected["input"]
    input_time, match, engine_ms = struct.unpack_from("<dff", by[18], 0)
    assert (input_time, match, engine_ms) == (expected["poseInputTime"], expected["matchWeight"], expected["engineMs"])
    assert list(struct.unpack_from("<63f", by[18], 16)) == expected["pose"]
    assert list(struct.unpack_from("<24d", by[19], 0)) == expected["input"]
    assert list(struct.unpack_from("<63f", by[19], 192)) == expected["pose"]
    assert by[1].hex() == expected["streamFrameHex"]
    # The stream frame inside is the pose stream's own record: magic "CS", version 1, kind 1, its length.
    assert by[1][:4] == b"CS\x01\x01" and struct.unpack_from("<H", by[1], 4)[0] == len(by[1])
