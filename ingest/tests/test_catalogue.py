"""Activities with no shipped trials build when a user brings files; config options reach META."""
from __future__ import annotations

import io
import json
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np

from ingest import motiondb as mdb
from ingest.cli import build_all
from ingest.config import BuildConfig

from .conftest import make_source


def run(src: Path, out: Path, cfg: BuildConfig = BuildConfig()) -> tuple[dict, str]:
    buf = io.StringIO()
    with redirect_stdout(buf):
        res = build_all(src, out, cfg)
    return res, buf.getvalue()


def test_user_files_build_climb_ladder_and_swimming(tmp_path, tiny_bvh):
    # The real catalogue, a source folder holding only two of its climb_ladder trials and one swim.
    src = make_source(tmp_path / "mocap", {"cmu/bvh/13_33.bvh": tiny_bvh, "cmu/bvh/14_34.bvh": tiny_bvh,
                                           "cmu/bvh/125_01.bvh": tiny_bvh.replace("\n", "\r\n")})
    res, log = run(src, tmp_path / "out")
    idx = json.loads((tmp_path / "out" / "index.json").read_text())
    assert [e["name"] for e in idx["databases"]] == ["climb_ladder", "swimming"]
    cl = mdb.read((tmp_path / "out" / "climb_ladder.cmdb").read_bytes())
    assert [c["trial"] for c in cl.meta["clips"]] == ["13_33", "14_34"]
    assert [s["id"] for s in cl.meta["subjects"]] == ["13", "14"]
    assert "13_34" in idx["missing"]["climb_ladder"] and "13_33" not in idx["missing"]["climb_ladder"]
    assert idx["missing"]["basketball"] and "boxing" in idx["missing"]
    assert "missing climb_ladder: 5 trial(s)" in log
    assert (tmp_path / "out" / "LICENSE-bandai-namco.md").exists() is False


def test_headyaw_and_pca_dims_options(tmp_path, tiny_bvh):
    src = make_source(tmp_path / "mocap", {"cmu/bvh/13_33.bvh": tiny_bvh})
    run(src, tmp_path / "a", BuildConfig(feature_frame="head"))
    run(src, tmp_path / "b", BuildConfig(feature_frame="headYaw", pca_dims=6, stride_frames=3))
    a = mdb.read((tmp_path / "a" / "climb_ladder.cmdb").read_bytes())
    b = mdb.read((tmp_path / "b" / "climb_ladder.cmdb").read_bytes())
    assert BuildConfig().feature_frame == "headYaw"  # the shipped default (docs/evaluation.md)
    assert a.meta["featureFrame"] == "head" and a.meta["pcaDims"] == 12
    assert b.meta["featureFrame"] == "headYaw" and b.meta["pcaDims"] == 6 and b.meta["strideFrames"] == 3
    assert b.pca_left.shape == (6, 81)
    np.testing.assert_array_equal(a.pose, b.pose)  # poses are world-axis head-relative either way
    assert not np.allclose(a.norm[0][:27], b.norm[0][:27])  # features differ: the head turns (Hips yaw)
