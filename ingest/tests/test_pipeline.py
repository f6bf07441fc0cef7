"""Trials that split around broken frames: clips, names, dropped pieces and how they are reported."""
from __future__ import annotations

import io
import json
from contextlib import redirect_stdout

from ingest import motiondb as mdb
from ingest.cli import build_all
from ingest.config import BuildConfig

from .conftest import make_source


def zero_lines(tiny: str, frames: list[int]) -> str:
    """Set whole motion lines (0-based MOTION index; 0 is the T-pose) to zeros."""
    lines = tiny.split("\n")
    first = next(i for i, l in enumerate(lines) if l.startswith("Frame Time")) + 1
    for f in frames:
        lines[first + f] = " ".join(["0"] * len(lines[first + f].split()))
    return "\n".join(lines)


def build(tmp_path, text):
    src = make_source(tmp_path / "mocap", {"cmu/bvh/13_33.bvh": text})
    buf = io.StringIO()
    with redirect_stdout(buf):
        build_all(src, tmp_path / "out", BuildConfig())
    idx = json.loads((tmp_path / "out" / "index.json").read_text())
    db = mdb.read((tmp_path / "out" / "climbing.cmdb").read_bytes())
    return buf.getvalue(), idx, db


def test_split_trial_gives_numbered_clips(tmp_path, tiny_bvh):
    log, idx, db = build(tmp_path, zero_lines(tiny_bvh, [30, 31]))
    clips = db.meta["clips"]
    assert [(c["name"], c["trial"], c["firstSourceFrame"], c["sourceFrames"]) for c in clips] == [
        ("13_33.1", "13_33", 1, 29), ("13_33.2", "13_33", 32, 29)]
    assert clips[1]["poseOffset"] == clips[0]["frames"]
    assert set(db.wind[:, 1].tolist()) == {0, 1}
    assert "zero 30-31 (2)" in log and "clips 2" in log
    assert idx["broken"] == [{"database": "climbing", "trial": "13_33", "frames": 2,
                              "ranges": [{"kind": "zero", "start": 30, "end": 31}]}]


def test_piece_shorter_than_a_window_is_dropped_and_reported(tmp_path, tiny_bvh):
    log, idx, db = build(tmp_path, zero_lines(tiny_bvh, [5, 6]))
    assert [(c["name"], c["firstSourceFrame"], c["sourceFrames"]) for c in db.meta["clips"]] == [("13_33", 7, 54)]
    assert "dropped 1 short clip(s)" in log
    (r,) = [r for r in idx["rejected"] if r["trial"] == "13_33"]
    assert r["firstSourceFrame"] == 1 and r["sourceFrames"] == 4 and "shorter than a window" in r["reason"]
    assert db.meta["cleaning"][0]["droppedClips"][0]["frames"] < 9
