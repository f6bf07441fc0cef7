"""Rotation helpers, vectorised over frames: Euler channels → matrices, matrices ↔ quaternions,
slerp, and the head's yaw. Quaternions are (x, y, z, w), as in three.js and the HEAD section."""
from __future__ import annotations

import numpy as np

_AXES = {"X": 0, "Y": 1, "Z": 2}


def axis_matrices(axis: str, degrees: np.ndarray) -> np.ndarray:
    """(T,) angles in degrees about one axis → (T, 3, 3) right-handed rotation matrices."""
    a = np.radians(np.asarray(degrees, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    t = a.shape[0]
    m = np.zeros((t, 3, 3))
    i = _AXES[axis]
    j, k = (i + 1) % 3, (i + 2) % 3
    m[:, i, i] = 1.0
    m[:, j, j] = c
    m[:, k, k] = c
    m[:, j, k] = -s
    m[:, k, j] = s
    return m


def euler_matrices(order: str, degrees: np.ndarray) -> np.ndarray:
    """BVH rotation channels in the order written (e.g. "ZXY"), (T, 3) degrees → (T, 3, 3).

    BVH composes the channels left to right: R = R_first · R_second · R_third, acting on column
    vectors, so the last channel is applied to the child's offset first."""
    m = axis_matrices(order[0], degrees[:, 0])
    for n in range(1, len(order)):
        m = m @ axis_matrices(order[n], degrees[:, n])
    return m


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """(T, 3, 3) rotation matrices → (T, 4) unit quaternions (x, y, z, w), w ≥ 0 where possible.

    Uses the numerically stable branch (largest of w, x, y, z) per frame."""
    m = np.asarray(m, dtype=np.float64)
    t = m.shape[0]
    q = np.empty((t, 4))
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    diag = np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2], tr], axis=1)
    best = np.argmax(diag, axis=1)
    # w largest
    s = best == 3
    if s.any():
        r = np.sqrt(1.0 + tr[s]) * 2.0
        q[s, 3] = 0.25 * r
        q[s, 0] = (m[s, 2, 1] - m[s, 1, 2]) / r
        q[s, 1] = (m[s, 0, 2] - m[s, 2, 0]) / r
        q[s, 2] = (m[s, 1, 0] - m[s, 0, 1]) / r
    for i in range(3):
        s = best == i
        if not s.any():
            continue
        j, k = (i + 1) % 3, (i + 2) % 3
        r = np.sqrt(1.0 + m[s, i, i] - m[s, j, j] - m[s, k, k]) * 2.0
        q[s, i] = 0.25 * r
        q[s, 3] = (m[s, k, j] - m[s, j, k]) / r
        q[s, j] = (m[s, j, i] + m[s, i, j]) / r
        q[s, k] = (m[s, k, i] + m[s, i, k]) / r
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 3] < 0] *= -1.0
    return q


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """(T, 4) quaternions (x, y, z, w) → (T, 3, 3)."""
    x, y, z, w = (q[:, i] for i in range(4))
    m = np.empty((q.shape[0], 3, 3))
    m[:, 0, 0] = 1 - 2 * (y * y + z * z)
    m[:, 0, 1] = 2 * (x * y - z * w)
    m[:, 0, 2] = 2 * (x * z + y * w)
    m[:, 1, 0] = 2 * (x * y + z * w)
    m[:, 1, 1] = 1 - 2 * (x * x + z * z)
    m[:, 1, 2] = 2 * (y * z - x * w)
    m[:, 2, 0] = 2 * (x * z - y * w)
    m[:, 2, 1] = 2 * (y * z + x * w)
    m[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def make_continuous(q: np.ndarray) -> np.ndarray:
    """Flip signs so each quaternion lies in the same hemisphere as the previous one (q and −q are
    the same rotation); the first keeps w ≥ 0. Interpolating neighbours then takes the short way."""
    q = q.copy()
    if q.shape[0] == 0:
        return q
    if q[0, 3] < 0:
        q[0] *= -1.0
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    # A flip of frame i flips every later comparison, so the sign is a running parity.
    flips = np.cumprod(np.where(dots < 0, -1.0, 1.0))
    q[1:] *= flips[:, None]
    return q


def slerp(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Row-wise spherical interpolation of (T, 4) quaternions with weights u (T,), shortest path."""
    d = np.einsum("ij,ij->i", q0, q1)
    q1 = np.where(d[:, None] < 0, -q1, q1)
    d = np.abs(d)
    out = np.empty_like(q0)
    near = d > 0.9995  # nearly equal: nlerp avoids dividing by sin(θ) ≈ 0
    if near.any():
        v = q0[near] + u[near, None] * (q1[near] - q0[near])
        out[near] = v / np.linalg.norm(v, axis=1, keepdims=True)
    far = ~near
    if far.any():
        th = np.arccos(np.clip(d[far], -1.0, 1.0))
        s = np.sin(th)
        a = np.sin((1 - u[far]) * th) / s
        b = np.sin(u[far] * th) / s
        out[far] = a[:, None] * q0[far] + b[:, None] * q1[far]
    return out


def yaw_of_quat(q: np.ndarray) -> np.ndarray:
    """Yaw (rad, about +Y) of the facing q·(0, 0, −1): 0 faces −Z, +π/2 faces −X (turning left)."""
    m = quat_to_matrix(np.atleast_2d(q))
    fwd = -m[:, :, 2]
    return np.arctan2(-fwd[:, 0], -fwd[:, 2])


def yaw_matrices(yaw: np.ndarray) -> np.ndarray:
    """(T,) yaw in radians → (T, 3, 3) rotations about +Y."""
    return axis_matrices("Y", np.degrees(np.asarray(yaw, dtype=np.float64)))
