"""tests/vectors/ is what the code produces; features.json agrees with the featuriser and
tiny.expected.json with the reader."""
from __future__ import annotations

import json

import numpy as np

from ingest import motiondb as mdb
from ingest.features import live_features
from ingest.vectors import build_tiny, expected, generate, tiny_bvh_text

from .conftest import VECTORS


def test_tiny_bvh_is_the_generator_output():
    assert (VECTORS / "tiny.bvh").read_text() == tiny_bvh_text()


def test_tiny_cmdb_rebuilds_byte_for_byte():
    data, meta, _ = build_tiny(VECTORS / "tiny.bvh")
    assert data == (VECTORS / "tiny.cmdb").read_bytes()
    assert meta["strideFrames"] == 2 and meta["pcaDims"] == 4


def test_all_vector_files_are_current():
    for name, data in generate().items():
        assert (VECTORS / name).read_bytes() == data, f"tests/vectors/{name} is stale: run python -m ingest.vectors"


def test_expected_json_matches_the_reader():
    data = (VECTORS / "tiny.cmdb").read_bytes()
    exp = json.loads((VECTORS / "tiny.expected.json").read_text())
    assert exp == json.loads(json.dumps(expected(data)))
    db = mdb.read(data)
    assert exp["windows"] == db.left.shape[0] and exp["frames"] == db.pose.shape[0]
    assert exp["firstWindow"]["left"] == [float(v) for v in db.left[0]]
    assert exp["lastPose"] == [float(v) for v in db.pose[-1]]
    assert exp["crc32"] == db.crc32


def test_features_json_against_the_featuriser():
    db = mdb.read((VECTORS / "tiny.cmdb").read_bytes())
    spec = json.loads((VECTORS / "features.json").read_text())
    assert spec["sampleRate"] == 90 and len(spec["cases"]) >= 3
    assert any(c["featureFrame"] == "headYaw" for c in spec["cases"])
    for c in spec["cases"]:
        raw = live_features(np.array(c["head"]), np.array(c["hand"]), 90.0, c["featureFrame"], c.get("headYaw"))
        np.testing.assert_allclose(raw, c["raw"], rtol=1e-12, atol=1e-12)
        nrm = (raw - db.norm[0]) / db.norm[1]
        np.testing.assert_allclose(nrm, c["normalised"], rtol=1e-9, atol=1e-9)
        pca = (nrm - db.pca_left_mean) @ db.pca_left.astype(np.float64).T
        np.testing.assert_allclose(pca, c["pca"], rtol=1e-7, atol=1e-7)
    # The tiny window case equals the stored window up to quantisation.
    last = spec["cases"][-1]
    tol = db.meta["quantisation"]["featureMaxError"] * 1.01 + 1e-6
    np.testing.assert_allclose(last["normalised"], db.left[1], atol=tol)
