"""Foot contact labels (ingest/contacts.py) and their CONT section."""
from __future__ import annotations

import json
import struct
import zlib

import numpy as np
import pytest

from ingest import motiondb as mdb
from ingest.build import process_trial
from ingest.config import BuildConfig
from ingest.contacts import (CONTACT_POINTS, ContactThresholds, contact_bits, foot_contacts, hysteresis,
                             mirror_bits, runs)
from ingest.errors import IngestError
from ingest.skeleton import J

from .conftest import MOCAP, VECTORS, needs_mocap

FS = 90.0


def _stance_swing_clip(pattern: list[tuple[str, int]], foot: str = "leftFoot") -> tuple[np.ndarray, np.ndarray]:
    """A clip whose `foot` (and its toes, 10 cm ahead) alternates stance (still on the floor, ankle at
    4 cm) and swing (2 m/s forward, lifted on an arc up to 15 cm); the other foot stays planted. Returns
    (positions, the true stance flags)."""
    frames = sum(n for _, n in pattern)
    pos = np.zeros((frames, 21, 3))
    pos[:, :, 1] = 1.0  # the body well above the floor
    for other in ("rightFoot", "rightToes"):
        pos[:, J[other]] = [0.2, 0.04 if other == "rightFoot" else 0.01, 0.0]
    truth = np.zeros(frames, dtype=bool)
    x, t = 0.0, 0
    for kind, n in pattern:
        for i in range(n):
            if kind == "swing":
                x += 2.0 / FS
                lift = 0.15 * np.sin(np.pi * (i + 1) / (n + 1))
            else:
                lift = 0.0
                truth[t] = True
            pos[t, J[foot]] = [-0.2, 0.04 + lift, -x]
            pos[t, J[foot.replace("Foot", "Toes")]] = [-0.2, 0.01 + lift, -x - 0.1]
            t += 1
    return pos, truth


def _near(a: np.ndarray, b: np.ndarray, tol: int = 1) -> bool:
    """a and b differ only within `tol` frames of one of b's edges (the central difference smears a
    speed step over one frame)."""
    diff = np.flatnonzero(a != b)
    edges = np.flatnonzero(np.diff(b.astype(np.int8))) + 0.5
    return all(np.min(np.abs(edges - d)) <= tol + 0.5 for d in diff) if diff.size else True


def test_synthetic_stances_are_found_exactly():
    pattern = [("stance", 30), ("swing", 25), ("stance", 20), ("swing", 30), ("stance", 40)]
    pos, truth = _stance_swing_clip(pattern)
    flags = foot_contacts(pos, FS, ContactThresholds())
    for k in (0, 1):  # left ankle and toes
        assert _near(flags[:, k], truth), (k, runs(flags[:, k]), runs(truth))
        assert len(runs(flags[:, k])) == 3
    assert flags[:, 2].all() and flags[:, 3].all()  # the right foot never moves
    bits = contact_bits(flags)
    assert bits.dtype == np.int32 and set(np.unique(bits)) <= {12, 15}


def test_hysteresis_does_not_flicker_and_short_runs_are_dropped():
    # A foot hovering around the on-threshold: in, then wobbling between on and off without leaving.
    h = np.array([0.10, 0.02, 0.035, 0.025, 0.04, 0.03, 0.044, 0.06, 0.02, 0.02, 0.07, 0.0, 0.0, 0.0])
    on, off = h <= 0.03, h > 0.045
    st = hysteresis(on, off)
    assert st.tolist() == [False, True, True, True, True, True, True, False, True, True, False, True, True, True]
    th = ContactThresholds(min_frames=3)
    y = h + 0.04
    y = np.concatenate([[0.04] * 0, y])
    from ingest.contacts import point_contacts
    flags = point_contacts(y, np.zeros_like(y), 0.03, 0.045, ContactThresholds(min_frames=3, baseline_percentile=0))
    # baseline 0.04 (the minimum): the 2-frame run at 8–9 is shorter than minFrames and dropped.
    assert not flags[8:10].any() and flags[1:7].all() and flags[11:].all()
    assert th.min_frames == 3


def test_thresholds_are_validated():
    with pytest.raises(IngestError, match="on ≤ off"):
        ContactThresholds(speed_on=2, speed_off=1)
    with pytest.raises(IngestError, match="unknown contact threshold keys"):
        ContactThresholds.from_json({"speed": 1})
    assert ContactThresholds.from_json({"speedOn": 0.4}).speed_on == 0.4


def test_mirror_swaps_the_feet():
    assert mirror_bits(np.array([1, 2, 4, 8, 5, 15], dtype=np.int32)).tolist() == [4, 8, 1, 2, 5, 15]


def test_tiny_vector_holds_contacts_on_both_feet():
    db = mdb.read((VECTORS / "tiny.cmdb").read_bytes())
    exp = json.loads((VECTORS / "tiny.expected.json").read_text())
    assert db.contacts is not None and db.contacts.tolist() == exp["contacts"]
    assert exp["contactPoints"] == CONTACT_POINTS == db.meta["contacts"]["points"]
    assert any(v & 1 for v in exp["contacts"]) and any(v & 4 for v in exp["contacts"])


def _with_section(data: bytes, tag: str, fn) -> bytes:
    """tiny.cmdb with section `tag`'s table entry or bytes changed by fn(buf, entry offset, data offset,
    count), and the checksum recomputed, so only the change itself can be rejected."""
    b = bytearray(data)
    n = struct.unpack_from("<I", b, 12)[0]
    for k in range(n):
        at = 32 + 24 * k
        if b[at:at + 4] == tag.encode():
            off, cnt = struct.unpack_from("<I", b, at + 8)[0], struct.unpack_from("<I", b, at + 16)[0]
            fn(b, at, off, cnt)
    struct.pack_into("<I", b, 16, mdb.checksum(bytes(b)))
    return bytes(b)


@pytest.mark.parametrize("fn,msg", [
    (lambda b, at, off, cnt: struct.pack_into("<i", b, off + 4 * 3, 16), "bits 0x10 outside 0xf"),
    (lambda b, at, off, cnt: struct.pack_into("<i", b, off, -1), "outside"),
    (lambda b, at, off, cnt: struct.pack_into("<I", b, at + 4, mdb.F32), "dtype"),
    (lambda b, at, off, cnt: struct.pack_into("<II", b, at + 12, 4 * (cnt - 1), cnt - 1), "count"),
    (lambda b, at, off, cnt: b.__setitem__(slice(at, at + 4), b"XONT"), "missing section CONT"),
])
def test_reader_rejects_a_bad_contact_section(fn, msg):
    bad = _with_section((VECTORS / "tiny.cmdb").read_bytes(), "CONT", fn)
    with pytest.raises(mdb.FormatError, match=msg):
        mdb.read(bad)


@needs_mocap
@pytest.mark.parametrize("trial", ["09_01", "09_05"])
def test_real_running_trial_every_stance_found_none_in_the_air(trial):
    tr = process_trial(MOCAP / "cmu" / "bvh" / f"{trial}.bvh", trial, BuildConfig())
    for c in tr.clips:
        p = c.positions
        for side, (ankle, toes) in enumerate((("leftFoot", "leftToes"), ("rightFoot", "rightToes"))):
            foot = c.contacts[:, 2 * side] | c.contacts[:, 2 * side + 1]
            low = np.minimum(p[:, J[ankle], 1], p[:, J[toes], 1])  # the foot's lowest joint over the floor
            # No contact while the foot is in the air: above 8 cm.
            assert not (foot & (low > 0.08)).any(), (trial, ankle, np.flatnonzero(foot & (low > 0.08)))
            # Every stance phase: each dip of the foot to within 2 cm of its lowest, lasting ≥ 3 frames
            # (a running stance lasts ~15 frames at 90 Hz), holds a contact.
            dips = [r for r in runs(low < np.percentile(low, 2) + 0.02) if r[1] - r[0] >= 3]
            assert len(dips) >= 2, (trial, ankle, dips)
            for a, b in dips:
                assert foot[a:b].any(), (trial, ankle, a, b)
            # …and not many more contacts than stances (a stance is one step, not a flicker).
            assert len(runs(foot)) <= len(dips) + 1, (trial, ankle, runs(foot), dips)
