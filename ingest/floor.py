"""Where the floor is in a trial: the source-world height that becomes y = 0.

Two rules, chosen per activity in `activities.json` (`"floor"`):
  * "median" (default) — the median over the clean frames of the lowest foot point. In most frames of
    boxing, basketball, running and walking a foot stands on the floor, so the median ignores jumps and
    the odd foot dipping below (06_13).
  * "floorFrames" — the median over only the frames whose lowest foot point is within FLOOR_BAND_M of
    its 5th percentile: the frames a foot stands on the floor itself. On a ladder both feet are on rungs
    for about half of every trial (143_37: 52 % of frames, 14_34: 54 %), so the plain median lands
    between the floor and the first rung (19 cm and 27 cm up) and would put the standing feet under
    the floor.
"""
from __future__ import annotations

import numpy as np

from .errors import IngestError

FLOOR_RULES = ("median", "floorFrames")
FLOOR_BAND_M = 0.05  # a foot on the floor: ankle roll and toe-off lift the lowest point by a few cm


def floor_height(lowest: np.ndarray, rule: str = "median") -> float:
    """lowest: (T,) the lowest foot point's height per clean frame, metres → the floor's height."""
    if lowest.size == 0:
        return 0.0
    if rule == "median":
        return float(np.median(lowest))
    if rule == "floorFrames":
        on_floor = lowest <= np.quantile(lowest, 0.05) + FLOOR_BAND_M
        return float(np.median(lowest[on_floor]))
    raise IngestError(f"floor rule must be one of {FLOOR_RULES}, not {rule!r}")
