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


def test_user_files_build_climbing_and_swimming(tmp_path, tiny_bvh):
    # The real catalogue, a source folder holding only two of its climbing trials and one swim.
    src = make_source(tmp_path / "mocap", {"cmu/bvh/13_33.bvh": tiny_bvh, "cmu/bvh/14_34.bvh": tiny_bvh,
                                           "cmu/bvh/125_01.bvh": tiny_bvh.replace("\n", "\r\n")})
    res, log = run(src, tmp_path / "out")
    idx = json.loads((tmp_path / "out" / "index.json").read_text())
    assert [e["name"] for e in idx["databases"]] == ["climbing", "swimming"]
    cl = mdb.read((tmp_path / "out" / "climbing.cmdb").read_bytes())
    assert [c["trial"] for c in cl.meta["clips"]] == ["13_33", "14_34"]
    assert [s["id"] for s in cl.meta["subjects"]] == ["13", "14"]
    assert "13_34" in idx["missing"]["climbing"] and "13_33" not in idx["missing"]["climbing"]
    assert idx["missing"]["basketball"] and "boxing" in idx["missing"]
    assert "missing climbing: 5 trial(s)" in log
    assert (tmp_path / "out" / "LICENSE-bandai-namco.md").exists() is False


def test_headyaw_and_pca_dims_options(tmp_path, tiny_bvh):
    src = make_source(tmp_path / "mocap", {"cmu/bvh/13_33.bvh": tiny_bvh})
    run(src, tmp_path / "a", BuildConfig(feature_frame="head"))
    run(src, tmp_path / "b", BuildConfig(feature_frame="headYaw", pca_dims=6, stride_frames=3))
    a = mdb.read((tmp_path / "a" / "climbing.cmdb").read_bytes())
    b = mdb.read((tmp_path / "b" / "climbing.cmdb").read_bytes())
    assert BuildConfig().feature_frame == "headYaw"  # the shipped default (docs/evaluation.md)
    assert a.meta["featureFrame"] == "head" and a.meta["pcaDims"] == 12
    assert b.meta["featureFrame"] == "headYaw" and b.meta["pcaDims"] == 6 and b.meta["strideFrames"] == 3
    assert b.pca_left.shape == (6, 81)
    np.testing.assert_array_equal(a.pose, b.pose)  # poses are world-axis head-relative either way
    assert not np.allclose(a.norm[0][:27], b.norm[0][:27])  # features differ: the head turns (Hips yaw)


def test_mirror_windows_and_augmentation_come_from_the_catalogue(tmp_path, tiny_bvh):
    from ingest.config import DbSpec, IngestError, plan
    import pytest
    src = make_source(tmp_path / "mocap", {"cmu/bvh/02_05.bvh": tiny_bvh, "cmu/bvh/06_02.bvh": tiny_bvh})
    cat = json.loads((Path(__file__).parents[1] / "activities.json").read_text())
    assert all(a.get("mirrorWindows", True) for a in cat["activities"].values())  # boxing too, since its second boxer
    cat["activities"]["boxing"]["mirrorWindows"] = False  # an activity that turns them off
    specs = {s.name: s for s in plan(src, cat)}
    assert specs["boxing"].mirror_windows is False and specs["basketball"].mirror_windows is True
    assert specs["basketball"].augmentation == (0.5, 1.0) and specs["boxing"].augmentation is None
    assert DbSpec("x", "activity", "x", None, "cmu", "", "").mirror_windows is True  # the default
    cat_file = tmp_path / "activities.json"
    cat_file.write_text(json.dumps(cat))
    buf = io.StringIO()
    with redirect_stdout(buf):
        build_all(src, tmp_path / "out", BuildConfig(), cat_file)
    box = mdb.read((tmp_path / "out" / "boxing.cmdb").read_bytes())
    bb = mdb.read((tmp_path / "out" / "basketball.cmdb").read_bytes())
    assert box.meta["mirrorWindows"] is False and bb.meta["mirrorWindows"] is True
    assert box.meta["augmentation"] == list(BuildConfig().augmentation) and bb.meta["augmentation"] == [0.5, 1.0]
    assert sorted(set(bb.waug.tolist())) == [0.5, 1.0]
    bad = json.loads(json.dumps(cat))
    bad["activities"]["basketball"]["augmentation"] = [0.5, -1]
    with pytest.raises(IngestError, match="augmentation"):
        plan(src, bad)


def test_mirrored_features_are_the_features_of_the_mirrored_capture():
    # What the reader derives for a mirrored window (src/engine/mirror.ts, here mirrored_features) must be
    # what featurising the mirrored motion gives: the other hand, x negated, the head's yaw negated.
    from ingest.build import mirrored_features
    from ingest.features import fit_normaliser, raw_features, to_feature_frame
    rng = np.random.default_rng(3)
    n = 200
    t = np.arange(9)[None, :, None] / 90.0
    rel = {side: rng.normal(0, 0.3, (n, 1, 3)) + rng.normal(0, 2.0, (n, 1, 3)) * t + rng.normal(0, 9, (n, 1, 3)) * t * t
           for side in ("left", "right")}
    yaw = rng.uniform(-np.pi, np.pi, n)
    for frame in ("head", "headYaw"):
        raw = {s: raw_features(to_feature_frame(rel[s], yaw, frame)) for s in rel}
        norm = {s: fit_normaliser(raw[s], [1.0, 0.5, 0.25]) for s in raw}
        feats = {s: (raw[s] - norm[s][0]) / norm[s][1] for s in raw}
        m = np.array([-1.0, 1.0, 1.0])
        for side, other in (("left", "right"), ("right", "left")):
            want = (raw_features(to_feature_frame(rel[other] * m, -yaw, frame)) - norm[side][0]) / norm[side][1]
            got = mirrored_features(feats[other], norm[other], norm[side])
            np.testing.assert_allclose(got, want, atol=1e-9)
    # A group weighted 0 has an infinite scale: its mirrored values are 0, like the stored ones.
    off, sc = norm["left"][0], norm["left"][1].copy()
    sc[54:] = np.inf
    got = mirrored_features(feats["right"], norm["right"], (off, sc))
    assert np.all(got[:, 54:] == 0) and np.all(np.isfinite(got))
