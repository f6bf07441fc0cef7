"""The writer follows docs/motiondb-format.md; the reader rejects what the format forbids."""
from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest

from ingest import motiondb as mdb

from .conftest import VECTORS


def test_layout_of_tiny():
    data = (VECTORS / "tiny.cmdb").read_bytes()
    magic, version, total, n, crc = struct.unpack_from("<4sIIII", data)
    assert magic == b"CMDB" and version == 2 and total == len(data) and n == 12
    assert data[20:32] == bytes(12)
    # every byte but the checksum field itself [16, 20)
    assert crc == zlib.crc32(data[20:], zlib.crc32(data[:16]))
    tags = []
    end = 32 + 24 * n
    for k in range(n):
        tag, dt, off, ln, cnt, sc = struct.unpack_from("<4sIIIIf", data, 32 + 24 * k)
        tags.append(tag.decode())
        assert off % 8 == 0 and off >= end and ln == cnt * mdb.ELEM[dt]
        assert data[end:off] == bytes(off - end)  # zero padding
        end = off + ln
        assert (sc == 1.0) == (dt != mdb.I16Q)
    assert end == total
    assert tags == mdb.ORDER + list(mdb.OPTIONAL)


def test_quantise_error_bound():
    x = np.linspace(-2.3, 2.3, 1001)
    q, scale, err = mdb.quantise(x)
    assert q.dtype == np.int16 and abs(int(q.max())) == 32767
    assert err <= scale / 2 * 1.001
    np.testing.assert_allclose(mdb.dequantise(q, scale), x, atol=err + 1e-9)


@pytest.mark.parametrize("mutate,msg", [
    (lambda b: b.__setitem__(slice(0, 4), b"XMDB"), "magic"),
    (lambda b: b.__setitem__(slice(4, 8), struct.pack("<I", 3)), "version"),
    (lambda b: b.__setitem__(100, b[100] ^ 1), "checksum"),
])
def test_reader_rejects(mutate, msg):
    b = bytearray((VECTORS / "tiny.cmdb").read_bytes())
    mutate(b)
    with pytest.raises(mdb.FormatError, match=msg):
        mdb.read(bytes(b))


def test_reader_rejects_trailing_bytes():
    with pytest.raises(mdb.FormatError, match="fileBytes"):
        mdb.read((VECTORS / "tiny.cmdb").read_bytes() + b"\0" * 8)
