"""Foot contact labels: per 90 Hz frame and per foot point (ankle, toes), is it planted on the floor?

A point is in contact when it is low (its height over its own standing height) and slow (its 3-D speed),
with hysteresis: it goes down when both are under the `on` thresholds and comes up when either passes
its `off` threshold, so a foot that wobbles near a threshold does not flicker. Runs of contact shorter
than `minFrames` are dropped (a swing foot brushing past its lowest point is not a step).

"Standing height" is a low percentile of the point's own height over the clip, not a fixed number: the
ankle joint sits 3.5 cm over the floor in the CMU skeleton and 7.5 cm in Bandai-Namco's, and the floor
itself is only known to a centimetre or so (build.py). The thresholds live in each skeleton table
(`"contact"` in ingest/skeletons/*.json) and are recorded in META.contacts.

The labels go into the `.cmdb` as the CONT section (docs/motiondb-format.md): one int32 bit mask per
pose frame, bit k set when CONTACT_POINTS[k] is planted.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .errors import IngestError
from .skeleton import J

# Bit k of a CONT value: these canonical joints, in this order. The engine reads the same order.
CONTACT_POINTS: list[str] = ["leftFoot", "leftToes", "rightFoot", "rightToes"]
CONTACT_VERSION = 1
# Mirror partner of each bit (left ↔ right), for readers that derive mirrored windows.
MIRROR_BIT = [2, 3, 0, 1]


@dataclass(frozen=True)
class ContactThresholds:
    """Metres over the point's standing height and metres per second; see the module docstring."""
    ankle_height_on: float = 0.03
    ankle_height_off: float = 0.045
    toe_height_on: float = 0.025
    toe_height_off: float = 0.04
    speed_on: float = 0.6
    speed_off: float = 1.0
    min_frames: int = 3
    # Standing height = this percentile of the point's height over the clip.
    baseline_percentile: float = 2.0

    def __post_init__(self) -> None:
        pairs = [(self.ankle_height_on, self.ankle_height_off), (self.toe_height_on, self.toe_height_off),
                 (self.speed_on, self.speed_off)]
        if any(not (0 <= on <= off) for on, off in pairs) or self.min_frames < 1 \
                or not 0 <= self.baseline_percentile <= 50:
            raise IngestError(f"contact thresholds need 0 ≤ on ≤ off, minFrames ≥ 1 and a percentile in [0, 50]: {self}")

    @staticmethod
    def from_json(d: dict | None) -> "ContactThresholds":
        if d is None:
            return ContactThresholds()
        keys = {"ankleHeightOn": "ankle_height_on", "ankleHeightOff": "ankle_height_off",
                "toeHeightOn": "toe_height_on", "toeHeightOff": "toe_height_off", "speedOn": "speed_on",
                "speedOff": "speed_off", "minFrames": "min_frames", "baselinePercentile": "baseline_percentile"}
        unknown = sorted(set(d) - set(keys))
        if unknown:
            raise IngestError(f"unknown contact threshold keys {unknown}; known: {sorted(keys)}")
        kw = {keys[k]: (int(v) if k == "minFrames" else float(v)) for k, v in d.items()}
        return ContactThresholds(**kw)

    def as_json(self) -> dict:
        d = asdict(self)
        return {"ankleHeightOn": d["ankle_height_on"], "ankleHeightOff": d["ankle_height_off"],
                "toeHeightOn": d["toe_height_on"], "toeHeightOff": d["toe_height_off"],
                "speedOn": d["speed_on"], "speedOff": d["speed_off"], "minFrames": d["min_frames"],
                "baselinePercentile": d["baseline_percentile"]}


def hysteresis(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """state[t] = True when low[t] (both on-conditions), False when high[t] (an off-condition), else
    state[t − 1]; starts False."""
    out = np.zeros(low.shape[0], dtype=bool)
    state = False
    for t in range(low.shape[0]):
        if state and high[t]:
            state = False
        elif not state and low[t]:
            state = True
        out[t] = state
    return out


def drop_short_runs(flags: np.ndarray, min_frames: int) -> np.ndarray:
    out = flags.copy()
    t, n = 0, flags.shape[0]
    while t < n:
        if not out[t]:
            t += 1
            continue
        e = t
        while e < n and out[e]:
            e += 1
        if e - t < min_frames:
            out[t:e] = False
        t = e
    return out


def point_contacts(y: np.ndarray, speed: np.ndarray, h_on: float, h_off: float, th: ContactThresholds) -> np.ndarray:
    base = float(np.percentile(y, th.baseline_percentile))
    h = y - base
    on = (h <= h_on) & (speed <= th.speed_on)
    off = (h > h_off) | (speed > th.speed_off)
    return drop_short_runs(hysteresis(on, off), th.min_frames)


def foot_contacts(positions: np.ndarray, fs: float, th: ContactThresholds) -> np.ndarray:
    """(F, 4) bool, columns CONTACT_POINTS, for one clip's (F, 21, 3) world positions at fs Hz."""
    f = positions.shape[0]
    out = np.zeros((f, len(CONTACT_POINTS)), dtype=bool)
    if f == 0:
        return out
    for k, name in enumerate(CONTACT_POINTS):
        p = positions[:, J[name]].astype(np.float64)
        v = np.linalg.norm(np.gradient(p, axis=0), axis=1) * fs if f > 1 else np.zeros(f)
        toe = name.endswith("Toes")
        out[:, k] = point_contacts(p[:, 1], v, th.toe_height_on if toe else th.ankle_height_on,
                                   th.toe_height_off if toe else th.ankle_height_off, th)
    return out


def contact_bits(flags: np.ndarray) -> np.ndarray:
    """(F, 4) bool → (F,) int32 bit masks (bit k = column k)."""
    w = (1 << np.arange(flags.shape[1], dtype=np.int32))
    return (flags.astype(np.int32) * w).sum(axis=1).astype(np.int32)


def mirror_bits(bits: np.ndarray) -> np.ndarray:
    out = np.zeros_like(bits)
    for k, m in enumerate(MIRROR_BIT):
        out |= ((bits >> k) & 1) << m
    return out


def runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) of every run of True."""
    d = np.diff(np.concatenate([[0], flags.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


def summary(flags: np.ndarray) -> dict:
    """Per foot point: contact runs (steps) and the fraction of frames in contact."""
    n = max(1, flags.shape[0])
    return {name: {"steps": len(runs(flags[:, k])), "fraction": round(float(flags[:, k].sum()) / n, 3)}
            for k, name in enumerate(CONTACT_POINTS)}
