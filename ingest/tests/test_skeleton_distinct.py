"""No two canonical joints coincide: the check that catches a table mapping a zero-length bone's end."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from ingest.build import process_trial
from ingest.cli import main
from ingest.config import BuildConfig
from ingest.errors import CoincidentJointsError, IngestError
from ingest.skeleton import COINCIDENT_M, JOINTS, TABLE_DIR, check_distinct, load_tables

from .conftest import make_source


def hahne(tables):
    return next(t for t in tables if t.name == "cmu-hahne")


def test_the_shipped_tables_have_no_undeclared_coincident_joints(tmp_path, tiny_bvh):
    p = tmp_path / "13_33.bvh"
    p.write_text(tiny_bvh)
    t = process_trial(p, "13_33", BuildConfig())  # raises if two joints coincide
    pos = t.clips[0].positions
    far = {(a, b): np.linalg.norm(pos[:, i] - pos[:, j], axis=1).max()
           for i, a in enumerate(JOINTS) for j, b in enumerate(JOINTS) if i < j}
    together = sorted(k for k, d in far.items() if d < COINCIDENT_M)
    # Only the clavicles, which CMU roots at the top of the chest (declared in cmu-hahne.json).
    assert together == [("chest", "leftShoulder"), ("chest", "rightShoulder"), ("leftShoulder", "rightShoulder")]
    assert far[("hips", "spine")] > 0.1 and far[("chest", "neck")] > 0.08


def test_a_table_with_a_zero_length_mapping_fails_naming_joints_and_clip(tmp_path, tiny_bvh):
    p = tmp_path / "13_33.bvh"
    p.write_text(tiny_bvh)
    old = hahne(load_tables())
    # The mapping before the fix: spine on LowerBack, which sits at OFFSET 0 from Hips.
    bad = dataclasses.replace(old, joints={**old.joints, "spine": "LowerBack"},
                              folded=tuple(f for f in old.folded if f != "LowerBack") + ("Spine",))
    tables = [bad if t.name == "cmu-hahne" else t for t in load_tables()]
    with pytest.raises(CoincidentJointsError) as e:
        process_trial(p, "13_33", BuildConfig(), tables)
    assert isinstance(e.value, IngestError)
    assert e.value.joints == ("hips", "spine") and e.value.clip == "13_33" and e.value.table == "cmu-hahne"
    assert e.value.sources == ("Hips", "LowerBack") and e.value.distance < 1e-9
    msg = str(e.value)
    assert "hips and spine" in msg and "clip 13_33" in msg and "LowerBack" in msg and str(p) in msg


def test_the_neck_on_a_zero_length_bone_fails_too(tmp_path, tiny_bvh):
    p = tmp_path / "13_33.bvh"
    p.write_text(tiny_bvh)
    old = hahne(load_tables())
    bad = dataclasses.replace(old, joints={**old.joints, "neck": "Neck"})
    with pytest.raises(CoincidentJointsError, match=r"chest and neck coincide over the whole of clip 13_33"):
        process_trial(p, "13_33", BuildConfig(), [bad])


def test_undeclared_clavicles_fail(tmp_path, tiny_bvh):
    p = tmp_path / "13_33.bvh"
    p.write_text(tiny_bvh)
    bad = dataclasses.replace(hahne(load_tables()), coincident=())
    with pytest.raises(CoincidentJointsError, match=r"chest and leftShoulder"):
        process_trial(p, "13_33", BuildConfig(), [bad])


def test_joints_that_meet_only_sometimes_are_distinct():
    m = hahne(load_tables())
    pos = np.random.default_rng(1).normal(size=(20, 21, 3))
    pos[:, JOINTS.index("leftShoulder")] = pos[:, JOINTS.index("chest")]
    pos[:, JOINTS.index("rightShoulder")] = pos[:, JOINTS.index("chest")]
    pos[:19, JOINTS.index("leftFoot")] = pos[:19, JOINTS.index("rightFoot")]  # feet together, but not in every frame
    check_distinct(pos, m, "clip")
    pos[19, JOINTS.index("leftFoot")] = pos[19, JOINTS.index("rightFoot")]
    with pytest.raises(CoincidentJointsError, match="leftFoot and rightFoot"):
        check_distinct(pos, m, "clip")


def test_coincident_groups_are_validated(tmp_path):
    d = json.loads((TABLE_DIR / "cmu-hahne.json").read_text())
    for groups, err in (([{"joints": ["chest", "collarbone"], "why": "x"}], "canonical joints"),
                        ([{"joints": ["chest", "leftShoulder"]}], "must say why")):
        (tmp_path / "t.json").write_text(json.dumps({**d, "coincident": groups}))
        with pytest.raises(IngestError, match=err):
            load_tables(tmp_path)


def test_the_cli_reports_the_error_and_writes_nothing(tmp_path, tiny_bvh, capsys, monkeypatch):
    import ingest.cli as cli
    old = hahne(load_tables())
    bad = dataclasses.replace(old, joints={**old.joints, "spine": "LowerBack"})
    monkeypatch.setattr(cli, "load_tables", lambda: [bad])
    src = make_source(tmp_path / "mocap", {"cmu/bvh/13_33.bvh": tiny_bvh})
    out = tmp_path / "out"
    assert main(["--source", str(src), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "hips and spine coincide over the whole of clip 13_33" in err and "nothing was written" in err
    assert not out.exists() or not any(out.iterdir())
