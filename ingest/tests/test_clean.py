"""Broken-frame rules on synthetic data."""
from __future__ import annotations

import numpy as np

from ingest.clean import find_broken


def walk(t: int, fs: float = 120.0) -> tuple[np.ndarray, np.ndarray]:
    k = np.arange(t)[:, None]
    motion = np.hstack([np.sin(k / 10.0 + j) + 0.01 * j for j in range(6)])
    pts = np.stack([np.hstack([k / fs * 1.5, np.sin(k / 10.0), np.zeros_like(k, dtype=float)])] * 2, axis=1)
    return motion, pts


def test_zero_frames_are_cut_and_split_the_trial():
    m, p = walk(100)
    m[20:24] = 0.0
    p[20:24] = 0.0
    segs, broken = find_broken(m, p, 120.0, first_frame=1)
    assert [(b.kind, b.start, b.end) for b in broken] == [("zero", 21, 24)]
    assert segs == [(1, 20), (25, 100)]


def test_frozen_tail_keeps_the_first_frame_of_the_run():
    m, p = walk(100)
    m[80:] = m[79]
    p[80:] = p[79]
    segs, broken = find_broken(m, p, 120.0, first_frame=0)
    assert [(b.kind, b.start, b.end) for b in broken] == [("frozen", 80, 99)]
    assert segs == [(0, 79)]


def test_short_repeats_are_motion():
    m, p = walk(50)
    m[10:12] = m[9]  # two exact repeats: below the default of 3
    segs, broken = find_broken(m, p, 120.0, first_frame=0)
    assert broken == [] and segs == [(0, 49)]


def test_speed_spike_cuts_on_both_sides():
    m, p = walk(60)
    p[30] += 1.0  # 1 m in 1/120 s = 120 m/s
    segs, broken = find_broken(m, p, 120.0, first_frame=0, max_speed=30.0)
    assert [(b.kind, b.start, b.end) for b in broken] == [("jump", 29, 30), ("jump", 30, 31)]
    assert broken[0].speed > 100
    assert segs == [(0, 29), (30, 30), (31, 59)]
