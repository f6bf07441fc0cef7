"""Broken-frame detection: find frames that are not motion, cut them out, split the trial around them.

Three rules, applied to the source frames after the T-pose frame is dropped:
  * zero   — every channel of the frame is exactly 0 (09_10 has four such frames after its T-pose);
  * frozen — a run of at least `frozen_min_repeats` consecutive frames each exactly equal to the one
             before (06_02 ends with 81); the run's first frame is real and is kept, the repeats go;
  * jump   — some canonical joint (or the head top) moves faster than `max_speed` m/s between two
             neighbouring kept frames; the trial is cut between them. A lone spike frame is then a
             one-frame piece, which the clip-length rule drops.
Pieces shorter than a window are dropped by the caller (they cannot hold one window).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Broken:
    kind: str  # "zero", "frozen" or "jump"
    start: int  # first source frame (0-based line of the MOTION section)
    end: int  # last source frame, inclusive; for "jump" the frames either side of the cut
    speed: float | None = None  # m/s, for "jump"

    def as_json(self) -> dict:
        d: dict = {"kind": self.kind, "start": self.start, "end": self.end}
        if self.speed is not None:
            d["speedMs"] = round(float(self.speed), 1)
        return d


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive (start, end) index pairs of the True runs of a 1-D bool array."""
    if not mask.any():
        return []
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def find_broken(motion: np.ndarray, points: np.ndarray, sample_rate: float, first_frame: int,
                max_speed: float = 30.0, frozen_min_repeats: int = 3
                ) -> tuple[list[tuple[int, int]], list[Broken]]:
    """Split frames into clean segments.

    motion: (T, C) raw channels of the frames considered; points: (T, K, 3) world positions in metres
    of the points whose speed is checked; first_frame: the source index of motion[0] (for reports).
    Returns the clean segments as inclusive (start, end) source indices, and what was removed."""
    t = motion.shape[0]
    bad = np.zeros(t, dtype=bool)
    found: list[Broken] = []
    zero = np.all(motion == 0.0, axis=1)
    for a, b in _runs(zero):
        found.append(Broken("zero", a + first_frame, b + first_frame))
    bad |= zero
    rep = np.zeros(t, dtype=bool)
    rep[1:] = np.all(motion[1:] == motion[:-1], axis=1) & ~zero[1:]
    for a, b in _runs(rep):
        if b - a + 1 >= frozen_min_repeats:
            bad[a:b + 1] = True
            found.append(Broken("frozen", a + first_frame, b + first_frame))
    segments: list[tuple[int, int]] = []
    for a, b in _runs(~bad):
        # Non-physical speed between neighbours inside the segment: cut there.
        if b > a:
            v = np.linalg.norm(points[a + 1:b + 1] - points[a:b], axis=2).max(axis=1) * sample_rate
            cuts = np.flatnonzero(v > max_speed)
        else:
            cuts = np.array([], dtype=np.int64)
        s = a
        for c in cuts.tolist():
            found.append(Broken("jump", a + c + first_frame, a + c + 1 + first_frame, float(v[c])))
            segments.append((s, a + c))
            s = a + c + 1
        segments.append((s, b))
    found.sort(key=lambda x: (x.start, x.kind))
    return [(s + first_frame, e + first_frame) for s, e in segments], found
