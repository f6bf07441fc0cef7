"""Features, augmentation, normalisation, PCA, resampling and rotations."""
from __future__ import annotations

import numpy as np

from ingest import features as F
from ingest.rotations import euler_matrices, make_continuous, matrix_to_quat, quat_to_matrix, slerp, yaw_of_quat


def test_derivative_is_numpy_gradient():
    rng = np.random.default_rng(1)
    p = rng.normal(size=(5, 9, 3))
    np.testing.assert_allclose(F.derivative(p, 90.0), np.gradient(p, 1 / 90.0, axis=1), rtol=1e-12, atol=1e-12)


def test_raw_feature_layout():
    t = np.arange(9)[:, None] / 90.0
    p = np.hstack([t * 1.0, t * t * 2.0, np.full_like(t, 0.5)])  # x = t, y = 2t², z = 0.5
    f = F.raw_features(p)
    assert f.shape == (81,)
    np.testing.assert_allclose(f[0:3], p[0])
    np.testing.assert_allclose(f[24:27], p[8])
    np.testing.assert_allclose(f[27:54].reshape(9, 3)[:, 0], 1.0)  # dx/dt = 1
    np.testing.assert_allclose(f[27:54].reshape(9, 3)[4, 1], 4 * t[4, 0])  # central difference is exact
    np.testing.assert_allclose(f[54:81].reshape(9, 3)[4, 1], 4.0, rtol=1e-9)  # d²y/dt² = 4 inside
    np.testing.assert_allclose(f[54:81].reshape(9, 3)[:, 2], 0.0)


def test_speed_augmentation_samples_at_scaled_times():
    rel = np.zeros((40, 3))
    rel[:, 0] = np.arange(40) * 0.01  # 0.9 m/s at 90 Hz
    ends, facs = F.window_ends(40, 4, [0.5, 1.0, 1.5])
    assert ends[0] == 8 and set(facs[:2]) == {0.5, 1.0}  # factor 1.5 needs 12 frames of history
    s = F.window_samples(rel, np.array([20, 20]), np.array([1.0, 1.5]))
    np.testing.assert_allclose(s[0, :, 0], (20 - (8 - np.arange(9))) * 0.01)
    np.testing.assert_allclose(s[1, :, 0], (20 - (8 - np.arange(9)) * 1.5) * 0.01)
    v1 = F.raw_features(s[0])[27]
    v15 = F.raw_features(s[1])[27]
    np.testing.assert_allclose(v15 / v1, 1.5)  # 50% faster, carried by the positions


def test_headyaw_frame_turns_the_facing_to_minus_z():
    yaw = 0.7
    q = matrix_to_quat(euler_matrices("Y", np.array([[np.degrees(yaw)]])))
    assert abs(yaw_of_quat(q)[0] - yaw) < 1e-12
    fwd = np.array([-np.sin(yaw), 0.0, -np.cos(yaw)])  # the head's facing
    rel = np.tile(fwd * 0.5, (9, 1))[None]
    out = F.to_feature_frame(rel, np.array([yaw]), "headYaw")
    np.testing.assert_allclose(out[0, 0], [0, 0, -0.5], atol=1e-12)
    assert F.to_feature_frame(rel, None, "head") is rel


def test_normaliser_groups():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(500, 81)) * np.r_[np.full(27, 0.1), np.full(27, 1.0), np.full(27, 100.0)]
    off, sc = F.fit_normaliser(x, [1.0, 1.0, 2.0])
    np.testing.assert_allclose(off, x.mean(0))
    assert np.all(sc[:27] == sc[0]) and np.all(sc[54:] == sc[54])
    np.testing.assert_allclose(sc[0], x[:, :27].std(0).mean())
    np.testing.assert_allclose(sc[54], x[:, 54:].std(0).mean() / 2.0)


def test_pca_orthonormal_and_sign_convention():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(400, 81)) @ rng.normal(size=(81, 81))
    mean, comps, ex = F.fit_pca(x, 12)
    np.testing.assert_allclose(comps @ comps.T, np.eye(12), atol=1e-10)
    for r in comps:
        assert r[np.argmax(np.abs(r))] > 0
    assert np.all(np.diff(ex) <= 1e-12)
    # Same input, same answer; negated data, same components (the sign rule removes SVD's freedom).
    _, comps2, _ = F.fit_pca(-x, 12)
    np.testing.assert_allclose(np.abs(comps2 @ comps.T).diagonal(), 1.0, atol=1e-8)
    np.testing.assert_allclose(comps2, comps, atol=1e-8)


def test_resampling_120_and_30_to_90():
    x = np.arange(121, dtype=float)[:, None] / 120.0  # t in seconds at 120 Hz, 1 s
    y = F.resample_positions(x, 120.0, 90.0)
    assert y.shape[0] == 91
    np.testing.assert_allclose(y[:, 0], np.arange(91) / 90.0, atol=1e-12)
    z = F.resample_positions(np.arange(31, dtype=float)[:, None] / 30.0, 30.0, 90.0)
    assert z.shape[0] == 91
    np.testing.assert_allclose(z[:, 0], np.arange(91) / 90.0, atol=1e-12)


def test_quaternion_round_trip_slerp_and_continuity():
    rng = np.random.default_rng(4)
    m = euler_matrices("ZXY", rng.uniform(-180, 180, size=(50, 3)))
    q = matrix_to_quat(m)
    np.testing.assert_allclose(quat_to_matrix(q), m, atol=1e-12)
    a = matrix_to_quat(euler_matrices("Y", np.array([[10.0]])))
    b = matrix_to_quat(euler_matrices("Y", np.array([[50.0]])))
    mid = slerp(a, -b, np.array([0.5]))  # −b is the same rotation: slerp takes the short way
    assert abs(yaw_of_quat(mid)[0] - np.radians(30)) < 1e-12
    c = make_continuous(np.vstack([q[:1], -q[:1], q[:1]]))
    assert np.all(np.einsum("ij,ij->i", c[1:], c[:-1]) > 0)
