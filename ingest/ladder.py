"""The ladder a climbing trial was captured on, measured from the climber's own feet and hands.

CMU's ladder trials come without the ladder: there is no prop in the files. But a climber's toes rest on
the rungs, so the ladder can be read off the motion:

  * standing toe height t0: the median toe-joint height over the frames a toe is still and low (within
    5 cm of its 5th percentile): the toe joint's height over the floor when the foot stands on it;
  * rung contacts: frames where a toe is still (< 0.15 m/s) and more than 15 cm above t0. Their heights
    less t0 (the rung's top, where the sole rests) fall into clusters, one per rung used (split where
    sorted heights jump by more than 8 cm; a cluster needs 0.1 s of frames);
  * the rungs' horizontal positions against their heights fit a line (least squares): where the ladder
    meets the floor (`base`) and how far it leans back per metre of height (`lean`, a leaning ladder;
    CMU's lean about 15–20° from vertical);
  * facing: the climber faces the ladder; `dir` is the mean horizontal facing of the head while a toe
    is on a rung, `distance` the base's distance along it from the climber's head standing on the floor
    (the last frame before the first rung contact), `side` its offset to the right, `lean` the lean along
    `dir`;
  * width: the spread across `dir` of the still hands above 1 m (on the rails or the rungs' ends), plus
    the hands' own width, within 0.35–0.6 m; `wristInFront`: how far in front of the rungs' plane those
    still hands' wrists are (about a hand's length: the fingers hook round the rung).

The ladder's rung spacing is the median step between consecutive rungs over every clip. The summary
(`summarise`) is what the app needs to put a ladder in front of a user: the spacing, the first rung's
height, the base distance and lean, the width, and the climbers' mean height it was measured on.
Numbers here are metres in the database's world (floor at y = 0).
"""
from __future__ import annotations

import numpy as np

from .errors import IngestError
from .rotations import yaw_of_quat
from .skeleton import J

STILL_MS = 0.15  # a toe or hand slower than this is resting on something
OFF_FLOOR_M = 0.15  # a toe this far over its standing height is on a rung, not the floor
GAP_M = 0.08  # sorted rung heights further apart than this belong to different rungs
MIN_FRAMES = 9  # 0.1 s at 90 Hz
WIDTH_RANGE = (0.35, 0.6)
HAND_WIDTH_M = 0.08


def _speed(p: np.ndarray, fs: float) -> np.ndarray:
    v = np.linalg.norm(np.diff(p, axis=0), axis=1) * fs
    return np.r_[v[:1], v]


def _clusters(values: np.ndarray) -> list[np.ndarray]:
    """Indices into `values` grouped by height (gaps > GAP_M), only groups of MIN_FRAMES or more."""
    order = np.argsort(values, kind="stable")
    cuts = np.flatnonzero(np.diff(values[order]) > GAP_M) + 1
    return [g for g in np.split(order, cuts) if len(g) >= MIN_FRAMES]


def measure_clip(positions: np.ndarray, head_quat: np.ndarray, fs: float, name: str) -> dict:
    """positions: (F, 21, 3) world, metres, floor at 0; head_quat: (F, 4) the HEAD orientations → the
    ladder this clip climbs (module docstring)."""
    toes = np.concatenate([positions[:, J["leftToes"]], positions[:, J["rightToes"]]])
    frame = np.r_[np.arange(len(positions)), np.arange(len(positions))]
    still = np.r_[_speed(positions[:, J["leftToes"]], fs), _speed(positions[:, J["rightToes"]], fs)] < STILL_MS
    h = toes[:, 1]
    low = still & (h <= np.quantile(h, 0.05) + 0.05)
    if not low.any():
        raise IngestError(f"ladder: clip {name} never stands still on the floor")
    t0 = float(np.median(h[low]))
    on = still & (h > t0 + OFF_FLOOR_M)
    idx = np.flatnonzero(on)
    groups = _clusters(h[idx])
    if len(groups) < 2:
        raise IngestError(f"ladder: clip {name} rests its toes on {len(groups)} rung(s); two are needed to find the ladder")
    tops = np.array([float(np.median(h[idx[g]])) - t0 for g in groups])
    xz = np.array([np.median(toes[idx[g]][:, [0, 2]], axis=0) for g in groups])
    # xz = base + top · lean, least squares over the rungs.
    a = np.stack([np.ones_like(tops), tops], axis=1)
    coef, *_ = np.linalg.lstsq(a, xz, rcond=None)
    base, lean = coef[0], coef[1]
    first = int(frame[idx].min())
    head = positions[max(first - 1, 0), J["head"]][[0, 2]]
    d = base - head
    # Facing: where the climber's head faces while a toe is on a rung (the mean of the facing vectors).
    yaw = yaw_of_quat(head_quat[np.unique(frame[idx])])
    toward = np.array([-np.sin(yaw).mean(), -np.cos(yaw).mean()])
    if np.linalg.norm(toward) < 0.5:
        raise IngestError(f"ladder: clip {name}: the climber's facing on the rungs is spread over all directions")
    direction = toward / np.linalg.norm(toward)
    perp = np.array([-direction[1], direction[0]])
    hands = np.concatenate([positions[:, J["leftHand"]], positions[:, J["rightHand"]]])
    hstill = np.r_[_speed(positions[:, J["leftHand"]], fs), _speed(positions[:, J["rightHand"]], fs)] < STILL_MS
    high = hstill & (hands[:, 1] > 1.0)
    if high.sum() >= MIN_FRAMES:
        lat = (hands[high][:, [0, 2]] - base) @ perp
        width = float(np.clip(np.quantile(lat, 0.9) - np.quantile(lat, 0.1) + HAND_WIDTH_M, *WIDTH_RANGE))
    else:
        width = WIDTH_RANGE[0]
    # Where the still, high hands hold on: their distance in front of the rungs' plane (the wrist sits a
    # hand's length in front of the rung it hooks its fingers round).
    grip = float("nan")
    if high.sum() >= MIN_FRAMES:
        grip = float(np.median(hands[high][:, 1] * (lean @ direction) - (hands[high][:, [0, 2]] - base) @ direction))
    return {
        "rungTops": [round(float(t), 3) for t in np.sort(tops)],
        "base": [round(float(v), 3) for v in base],
        "dir": [round(float(v), 4) for v in direction],
        "distance": round(float(d @ direction), 3),
        "lean": round(float(lean @ direction), 3),
        "side": round(float(d @ np.array([-direction[1], direction[0]])), 3),
        "width": round(width, 3),
        "wristInFront": round(grip, 3),
        "standingToeHeight": round(t0, 3),
        "firstRungFrame": first,
    }


def summarise(per_clip: list[dict], reference_height: float) -> dict:
    """One ladder for the app: the median over the clips (module docstring)."""
    steps = [b - a for c in per_clip for a, b in zip(c["rungTops"], c["rungTops"][1:])]
    return {
        "spacing": round(float(np.median(steps)), 3),
        "firstRung": round(float(np.median([c["rungTops"][0] for c in per_clip])), 3),
        "distance": round(float(np.median([c["distance"] for c in per_clip])), 3),
        "lean": round(float(np.median([c["lean"] for c in per_clip])), 3),
        "width": round(float(np.median([c["width"] for c in per_clip])), 3),
        "wristInFront": round(float(np.nanmedian([c["wristInFront"] for c in per_clip])), 3),
        "referenceHeight": round(float(reference_height), 3),
    }
