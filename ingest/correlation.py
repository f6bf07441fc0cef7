"""The hand–foot correlation filter (paper 3.1.2, threshold 0.1).

Definition used here: for every pair (hand, foot) of the 4 hand–foot pairs (left/right hand ×
left/right foot) and every axis x, y, z, take Pearson's r between the two head-relative position
series over the whole cleaned trial at 90 Hz (its clips concatenated); the trial's correlation is the
mean of |r| over the 12 values.

Why |r|: in locomotion the left hand swings with the right foot and against the left one, so signed
r over the four pairs cancels to ~0 for exactly the motions whose hands predict the feet best (the
signed mean is below 0.1 for most CMU running and basketball trials). The sign carries the phase,
not the strength of the coupling, and a nearest-neighbour match uses either phase equally well.
(Reading the paper's "3-D time series" as one concatenated x‖y‖z series gives 0.5–0.98 for every
trial, because the three axes have different means; that tests the pose's layout, not its motion.)
A series with zero variance has r = 0.
"""
from __future__ import annotations

import numpy as np

from .skeleton import LEFT_FOOT, LEFT_HAND, RIGHT_FOOT, RIGHT_HAND


def pearson(a: np.ndarray, b: np.ndarray) -> float:
    a = a - a.mean()
    b = b - b.mean()
    d = float(np.sqrt((a * a).sum() * (b * b).sum()))
    return float((a * b).sum() / d) if d > 1e-18 else 0.0


def hand_foot_correlation(rel: np.ndarray) -> float:
    """rel: (F, 21, 3) head-relative joint positions → mean |Pearson r| over 4 pairs × 3 axes."""
    rs = [abs(pearson(rel[:, h, k], rel[:, f, k]))
          for h in (LEFT_HAND, RIGHT_HAND) for f in (LEFT_FOOT, RIGHT_FOOT) for k in range(3)]
    return float(np.mean(rs))
