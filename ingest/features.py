"""Resampling, windows, per-hand features, speed augmentation, normalisation and PCA.

Everything here follows docs/motiondb-format.md ("Features"); the TypeScript featuriser must produce
the same numbers, which tests/vectors/features.json pins down.
"""
from __future__ import annotations

import numpy as np

from .rotations import make_continuous, slerp, yaw_matrices

WINDOW = 9  # samples per window: 100 ms at 90 Hz
DIMS = 3 * 3 * WINDOW  # 81: positions, velocities, accelerations
GROUPS = [{"name": "position", "start": 0, "length": 27},
          {"name": "velocity", "start": 27, "length": 27},
          {"name": "acceleration", "start": 54, "length": 27}]


# ---------------------------------------------------------------------------------------- resampling

def resample_times(frames: int, src_fs: float, fs: float) -> np.ndarray:
    """Source-frame coordinates (fractional indices) of the output samples t = j/fs, j = 0, 1, …,
    as far as the last source frame reaches (a 1e-9 slack keeps exact multiples)."""
    n = int(np.floor((frames - 1) * fs / src_fs + 1e-9)) + 1
    return np.arange(n, dtype=np.float64) * (src_fs / fs)


def interp_rows(x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Linear interpolation of x (T, …) at fractional row coordinates u (clamped to [0, T−1])."""
    t = x.shape[0]
    u = np.clip(u, 0.0, t - 1)
    i0 = np.minimum(np.floor(u).astype(np.int64), max(t - 2, 0))
    f = u - i0
    i1 = np.minimum(i0 + 1, t - 1)
    f = f.reshape(f.shape + (1,) * (x.ndim - 1))
    return x[i0] * (1.0 - f) + x[i1] * f


def resample_positions(x: np.ndarray, src_fs: float, fs: float) -> np.ndarray:
    return interp_rows(x, resample_times(x.shape[0], src_fs, fs))


def resample_quats(q: np.ndarray, src_fs: float, fs: float) -> np.ndarray:
    """Slerp between neighbouring source orientations; the result is made sign-continuous."""
    u = resample_times(q.shape[0], src_fs, fs)
    q = make_continuous(q)
    t = q.shape[0]
    if t == 1:
        return q[[0] * len(u)].copy()
    i0 = np.minimum(np.floor(u).astype(np.int64), t - 2)
    out = slerp(q[i0], q[i0 + 1], u - i0)
    return make_continuous(out / np.linalg.norm(out, axis=1, keepdims=True))


# ------------------------------------------------------------------------------------------ features

def derivative(p: np.ndarray, fs: float) -> np.ndarray:
    """numpy.gradient along the sample axis (−2) with spacing 1/fs: one-sided at the ends,
    central inside. Written out so the TypeScript side can copy it operation for operation."""
    v = np.empty_like(p)
    v[..., 0, :] = (p[..., 1, :] - p[..., 0, :]) * fs
    v[..., 1:-1, :] = (p[..., 2:, :] - p[..., :-2, :]) * (fs / 2.0)
    v[..., -1, :] = (p[..., -1, :] - p[..., -2, :]) * fs
    return v


def raw_features(p: np.ndarray, fs: float = 90.0) -> np.ndarray:
    """(…, 9, 3) head-relative hand positions, oldest first → (…, 81): positions, velocities,
    accelerations, each flattened sample-major (p0.x, p0.y, p0.z, p1.x, …)."""
    v = derivative(p, fs)
    a = derivative(v, fs)
    lead = p.shape[:-2]
    return np.concatenate([p.reshape(lead + (27,)), v.reshape(lead + (27,)), a.reshape(lead + (27,))], axis=-1)


def to_feature_frame(rel: np.ndarray, yaw: np.ndarray | float | None, frame: str) -> np.ndarray:
    """rel (…, 9, 3) head-relative positions in world axes. "head": unchanged (the paper keeps the
    head's rotation in). "headYaw": turned by the inverse of the head's yaw at the last sample."""
    if frame == "head":
        return rel
    if frame != "headYaw":
        raise ValueError(f"unknown featureFrame {frame!r}")
    yaw = np.atleast_1d(np.asarray(yaw, dtype=np.float64))
    r_inv = yaw_matrices(-yaw)  # (n, 3, 3)
    flat = rel.reshape((-1, WINDOW, 3))
    out = np.einsum("nij,nsj->nsi", r_inv, flat)
    return out.reshape(rel.shape)


def live_features(head: np.ndarray, hand: np.ndarray, fs: float = 90.0, frame: str = "head",
                  yaw: float | None = None) -> np.ndarray:
    """Featurise live input: 9 world head and hand positions (oldest first) → 81 raw features."""
    rel = np.asarray(hand, dtype=np.float64) - np.asarray(head, dtype=np.float64)
    rel = to_feature_frame(rel[None], None if yaw is None else np.array([yaw]), frame)[0]
    return raw_features(rel, fs)


def window_ends(frames: int, stride: int, factors: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """Window records for one clip: end frames 8, 8 + stride, … ≤ frames − 1, one record per speed
    factor a whose samples t_end − 8·a … t_end stay inside the clip. Ordered by end frame, then factor."""
    ends = np.arange(WINDOW - 1, frames, stride, dtype=np.int64)
    e = np.repeat(ends, len(factors))
    a = np.tile(np.asarray(factors, dtype=np.float64), len(ends))
    keep = e - (WINDOW - 1) * a >= -1e-9
    return e[keep], a[keep]


def window_samples(rel: np.ndarray, ends: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """(F, 3) head-relative positions of one hand → (n, 9, 3) at times t_end − (8 − i)·a (frames),
    linearly interpolated; a > 1 spans more time, so the window shows faster motion."""
    i = np.arange(WINDOW, dtype=np.float64)
    u = ends[:, None] - (WINDOW - 1 - i)[None, :] * factors[:, None]
    return interp_rows(rel, u.reshape(-1)).reshape(len(ends), WINDOW, 3)


# ------------------------------------------------------------------------------ normalisation & PCA

def fit_normaliser(x: np.ndarray, weights: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """offset = per-dimension mean; scale = the group's mean per-dimension std / the group's weight.
    One scale per group keeps the shape of the trajectory inside a group (x, y, z and time scaled
    alike) while stopping acceleration, numerically ~100× larger, from dominating the distance."""
    offset = x.mean(axis=0)
    std = x.std(axis=0)
    scale = np.empty(DIMS)
    for g, w in zip(GROUPS, weights):
        s = slice(g["start"], g["start"] + g["length"])
        gs = float(std[s].mean())
        scale[s] = (gs if gs > 0 else 1.0) / w
    return offset, scale


def fit_pca(x: np.ndarray, dims: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """PCA by eigh of the covariance. Returns mean (D,), components (dims, D) with orthonormal rows,
    each signed so that its largest-|value| entry is positive (first such entry on a tie), and the
    fraction of variance each component explains."""
    mean = x.mean(axis=0)
    xc = x - mean
    cov = (xc.T @ xc) / max(len(x), 1)
    vals, vecs = np.linalg.eigh(cov)
    order = np.argsort(vals)[::-1][:dims]
    comps = vecs[:, order].T.copy()
    for r in comps:
        k = int(np.argmax(np.abs(r)))
        if r[k] < 0:
            r *= -1.0
    total = float(vals.sum())
    explained = vals[order] / total if total > 0 else np.zeros(dims)
    return mean, comps, explained
