"""On the real mocap files (skipped when ../shared/mocap is absent)."""
from __future__ import annotations

import io
import json
import re
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from ingest import motiondb as mdb
from ingest.bvh import parse
import contextlib

from ingest.cli import check, compare_dirs
from ingest.config import CATALOGUE
from ingest.config import BuildConfig
from ingest.skeleton import J, detect, is_tpose_frame, tpose_height
from ingest.cli import build_all

from .conftest import MOCAP, needs_mocap

pytestmark = needs_mocap
CMU = ["basketball", "boxing", "climbing", "running"]
MiB = 1024 * 1024


def db(out: Path, name: str) -> mdb.Database:
    return mdb.read((out / f"{name}.cmdb").read_bytes())


def world(d: mdb.Database) -> np.ndarray:
    return d.pose.reshape(-1, 21, 3).astype(np.float64) + d.head[:, None, :3]


def test_cmu_tpose_heights(real_build):
    _, out, _ = real_build
    for f in sorted((MOCAP / "cmu" / "bvh").glob("*.bvh")):
        b = parse(f)
        m = detect(b)
        assert m.name == "cmu-hahne" and is_tpose_frame(b, 0), f.name
        assert 1.3 <= tpose_height(b, m, 0) <= 2.0, f.name  # 143 is the shortest: 1.32 m in CMU units
    b = parse(MOCAP / "cmu" / "bvh-3dsmax" / "102_01.bvh")
    m = detect(b)
    assert m.name == "cmu-3dsmax" and not is_tpose_frame(b, 0)  # 102_01's frame 1 is motion
    subjects = {s["id"]: s for n in CMU for s in db(out, n).meta["subjects"]}
    assert sorted(subjects) == ["02", "06", "09", "102", "14", "143", "144"]
    for sid in ("02", "06", "09", "14", "143", "144"):
        assert subjects[sid]["heightFrom"] == "tpose" and 1.3 <= subjects[sid]["height"] <= 2.0
    assert subjects["102"]["heightFrom"] == "referenceTpose" and 1.3 <= subjects["102"]["height"] <= 2.0


def test_distinct_joints_in_every_database(real_build):
    """19 distinct points in the CMU databases (the clavicles start at the chest), 21 in Bandai-Namco's."""
    _, out, _ = real_build
    for p in sorted(out.glob("*.cmdb")):
        d = mdb.read(p.read_bytes())
        w = world(d)
        for c in d.meta["clips"]:
            x = w[c["poseOffset"]:c["poseOffset"] + c["frames"]]
            far = np.linalg.norm(x[:, :, None] - x[:, None, :], axis=3).max(axis=0)
            pairs = {(a, b) for a in range(21) for b in range(a + 1, 21) if far[a, b] < 1e-3}
            want = {(J["chest"], J["leftShoulder"]), (J["chest"], J["rightShoulder"]),
                    (J["leftShoulder"], J["rightShoulder"])} if d.meta["sources"] == ["cmu"] else set()
            assert pairs == want, (p.name, c["name"], pairs)


def test_feet_on_the_floor_in_standing_frames(real_build):
    _, out, _ = real_build
    feet = [J["leftFoot"], J["leftToes"], J["rightFoot"], J["rightToes"]]
    for name in CMU:
        d = db(out, name)
        for c in d.meta["clips"]:
            w = world(d)[c["poseOffset"]:c["poseOffset"] + c["frames"]]
            fy = w[:, feet, 1]
            low = fy.argmin(axis=1)
            pts = w[:, feet][np.arange(len(w)), low]
            speed = np.r_[np.inf, np.linalg.norm(np.diff(pts, axis=0), axis=1) * 90.0]
            standing = speed < 0.3  # the lowest foot joint is planted
            if name == "climbing":  # planted on a rung is not on the floor: only the frames at the bottom
                standing &= fy.min(axis=1) < np.quantile(fy.min(axis=1), 0.05) + 0.05
                assert fy.min() > -0.03 and fy.min(axis=1).max() > 0.5, c["name"]  # rungs are climbed, nothing sinks
            assert standing.sum() > 0.1 * len(w), c["name"]
            y = fy.min(axis=1)[standing]
            assert np.quantile(np.abs(y), 0.95) < 0.10, (c["name"], np.quantile(np.abs(y), 0.95))
        for t in d.meta["cleaning"]:
            assert abs(t["floorY"]) < 0.10  # the estimated floor is near the capture's own y = 0


def test_broken_frames_found_and_not_stored(real_build):
    res, out, log = real_build
    broken = {(b["database"], b["trial"]): b for b in res["index"]["broken"]}
    z = broken[("running", "09_10")]
    assert z["ranges"] == [{"kind": "zero", "start": 1, "end": 4}] and z["frames"] == 4
    f = broken[("basketball", "06_02")]
    assert f["ranges"] == [{"kind": "frozen", "start": 641, "end": 721}] and f["frames"] == 81
    assert re.search(r"09_10 .*zero 1-4 \(4\)", log) and re.search(r"06_02 .*frozen 641-721 \(81\)", log)
    for name, trial, first, n in (("running", "09_10", 5, 128), ("basketball", "06_02", 1, 640)):
        d = db(out, name)
        (c,) = [c for c in d.meta["clips"] if c["trial"] == trial]
        assert (c["firstSourceFrame"], c["sourceFrames"]) == (first, n)
        w = world(d)[c["poseOffset"]:c["poseOffset"] + c["frames"]]
        assert np.abs(w).sum(axis=(1, 2)).min() > 1.0  # no all-zero pose
        step = np.linalg.norm(np.diff(w, axis=0), axis=2).max(axis=1) * 90.0
        assert step.max() < 30.0  # no jump
        assert np.all(np.abs(np.diff(w, axis=0)).max(axis=(1, 2)) > 0)  # nothing frozen
        assert (d.wind[:, 1] == d.meta["clips"].index(c)).any()


def test_sizes_summary_and_time(real_build):
    res, out, log = real_build
    idx = json.loads((out / "index.json").read_text())
    by = {e["name"]: e for e in idx["databases"]}
    for name in CMU:
        assert by[name]["bytes"] <= 4 * MiB and (out / f"{name}.cmdb").stat().st_size == by[name]["bytes"]
        assert re.search(rf"^{name}\s+{by[name]['trials']}\s+{by[name]['clips']}\s+{by[name]['frames']}\s+"
                         rf"{by[name]['windows']}\s+{by[name]['bytes']}$", log, re.M)
    assert by["boxing"]["trials"] == 2 and by["boxing"]["subjects"] == 2 and by["basketball"]["trials"] == 14 and by["basketball"]["subjects"] == 2
    assert by["running"]["trials"] == 11 and by["running"]["subjects"] == 2
    assert by["climbing"]["trials"] == 2 and by["climbing"]["subjects"] == 2
    # The rebuild time is reported, not asserted: a wall-clock limit flakes on a loaded machine.
    assert re.search(r"rebuild time \d+\.\d s", log)


def test_index_licences_missing_and_styles(real_build):
    res, out, _ = real_build
    idx = json.loads((out / "index.json").read_text())
    names = [e["name"] for e in idx["databases"]]
    assert names == sorted(names[:4]) + names[4:] and set(CMU) <= set(names)
    styles = [e for e in idx["databases"] if e["kind"] == "style"]
    assert {e["activity"] for e in styles} == {"walk", "run"}
    assert len({e["style"] for e in styles if e["activity"] == "run"}) == 15
    for e in styles:
        assert e["licence"] == "CC BY-NC 4.0" and e["licenceFile"] == "LICENSE-bandai-namco.md"
        assert "arXiv:2306.08861" in e["attribution"]
    lic = (out / "LICENSE-bandai-namco.md").read_text()
    assert "CC BY-NC 4.0" in lic and "Kobayashi" in lic and "arXiv:2306.08861" in lic and "Non-commercial" in lic
    for e in idx["databases"]:
        if e["sources"] == ["cmu"]:
            assert "mocap.cs.cmu.edu" in e["attribution"] and "NSF EIA-0196217" in e["attribution"]
    assert "13_33" in idx["missing"]["climbing"] and "swimming" in idx["missing"] and "14_01" in idx["missing"]["boxing"]
    assert "climbing" in names and "swimming" not in names
    for r in idx["rejected"]:
        assert r["correlation"] < 0.1 or "window" in r["reason"]


def test_correlations_reported_and_recorded(real_build):
    res, out, log = real_build
    for name in CMU:
        for c in db(out, name).meta["clips"]:
            assert 0.1 <= c["correlation"] <= 1.0
            m = re.search(rf"^\s+{c['trial']}\s.*r=(\d\.\d+) kept", log, re.M)
            assert m and abs(float(m.group(1)) - c["correlation"]) <= 6e-4


def test_head_faces_the_direction_of_travel(real_build):
    """The HEAD orientation's facing (q applied to −Z) lines up with where the body walks or runs."""
    _, out, _ = real_build
    idx = json.loads((out / "index.json").read_text())
    for name in ["running"] + [e["name"] for e in idx["databases"] if e["kind"] == "style"]:
        d = db(out, name)
        for c in d.meta["clips"]:
            h = d.head[c["poseOffset"]:c["poseOffset"] + c["frames"]].astype(np.float64)
            x, y, z, w = h[:, 3], h[:, 4], h[:, 5], h[:, 6]
            fwd = -np.stack([2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)], axis=1)
            travel = h[-1, :3] - h[0, :3]
            f = fwd.mean(axis=0)
            cos = (f[0] * travel[0] + f[2] * travel[2]) / np.hypot(f[0], f[2]) / np.hypot(travel[0], travel[2])
            assert cos > np.cos(np.radians(20)), (name, c["name"], cos)


def test_determinism_and_check(real_build, tmp_path):
    res, out, _ = real_build
    out2 = tmp_path / "again"
    with redirect_stdout(io.StringIO()):
        build_all(MOCAP, out2, BuildConfig())
    a = sorted(p.name for p in out.iterdir())
    assert a == sorted(p.name for p in out2.iterdir())
    for n in a:
        assert (out / n).read_bytes() == (out2 / n).read_bytes(), n
    assert compare_dirs(out, out2) == []
    p = out2 / "boxing.cmdb"
    b = bytearray(p.read_bytes()); b[-1] ^= 1
    p.write_bytes(bytes(b))
    (out2 / "old.cmdb").write_bytes(b"x")
    assert compare_dirs(out, out2) == [f"{p}: differs from what the source produces",
                                       f"{out2 / 'old.cmdb'}: not produced by the source (stale)"]
    # The command itself, once (it builds into a temporary folder of its own).
    err = io.StringIO()
    with redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        assert check(MOCAP, out2, BuildConfig(), CATALOGUE) == 1
    assert f"{p}: differs" in err.getvalue() and "old.cmdb: not produced" in err.getvalue()


def test_the_climbing_ladder_is_measured_from_both_climbers(real_build):
    res, out, log = real_build
    d = db(out, "climbing")
    lad = d.meta["ladder"]
    assert [c["clip"] for c in lad["clips"]] == [0, 1] and lad["skipped"] == []
    assert 0.25 <= lad["spacing"] <= 0.32  # a real ladder's rungs, about a foot apart
    assert 0.2 <= lad["firstRung"] <= 0.35 and 0.2 <= lad["distance"] <= 0.5 and 0.1 <= lad["lean"] <= 0.5
    for c in lad["clips"]:
        steps = np.diff(c["rungTops"])
        assert np.all(np.abs(steps - lad["spacing"]) < 0.03), c  # evenly spaced rungs in every clip
    idx = json.loads((out / "index.json").read_text())
    (entry,) = [e for e in idx["databases"] if e["name"] == "climbing"]
    assert entry["ladder"] == {k: v for k, v in lad.items() if k not in ("clips", "skipped")}
    assert re.search(r"^ladder climbing: rungs every 0\.2\d\d m", log, re.M)
    assert re.search(r"^climbing: 2 trial\(s\), 5 missing, floor from the frames a foot stands on it", log, re.M)
    assert all("ladder" not in db(out, n).meta for n in ("basketball", "boxing", "running"))
