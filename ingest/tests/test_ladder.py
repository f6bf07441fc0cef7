"""The ladder measured from a climber's feet and hands (ingest/ladder.py)."""
from __future__ import annotations

import numpy as np
import pytest

from ingest.errors import IngestError
from ingest.ladder import measure_clip, summarise
from ingest.skeleton import J


def synthetic_climb(spacing=0.3, first=0.25, lean=0.3, base_z=-0.4, fs=90.0):
    """A climber facing −Z whose toes rest on rungs of a known ladder (base at z = base_z, leaning away)
    in turn, 0.5 s on each, with a 0.2 s move in between; the head stands at the origin."""
    rungs = [0.0, first, first + spacing, first + 2 * spacing]
    seq = []
    for k in range(len(rungs)):
        seq += [rungs[k]] * int(0.5 * fs)
        if k + 1 < len(rungs):
            seq += list(np.linspace(rungs[k], rungs[k + 1], int(0.2 * fs)))
    y = np.array(seq)
    F = len(y)
    pos = np.zeros((F, 21, 3))
    for toe, other in (("leftToes", "rightToes"), ("rightToes", "leftToes")):
        pos[:, J[toe], 1] = y + 0.01  # the toe joint 1 cm over the sole
        pos[:, J[toe], 2] = base_z - lean * y
        pos[:, J[toe], 0] = -0.1 if toe == "leftToes" else 0.1
    pos[:, J["head"]] = [0.0, 1.5, 0.0]
    pos[:, J["head"], 1] += y
    for hand, x in (("leftHand", -0.2), ("rightHand", 0.2)):
        hy = 1.4 + y
        pos[:, J[hand]] = np.stack([np.full(F, x), hy, base_z - lean * hy + 0.12], axis=1)
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (F, 1))  # facing −Z
    return pos, quat


def test_recovers_a_known_ladder():
    pos, quat = synthetic_climb()
    m = measure_clip(pos, quat, 90.0, "synthetic")
    assert m["rungTops"] == pytest.approx([0.25, 0.55, 0.85], abs=1e-3)
    assert m["dir"] == pytest.approx([0.0, -1.0], abs=1e-4)
    assert m["lean"] == pytest.approx(0.3, abs=1e-3)
    assert m["distance"] == pytest.approx(0.4, abs=1e-3)
    assert m["wristInFront"] == pytest.approx(0.12, abs=1e-3)
    assert 0.35 <= m["width"] <= 0.6
    s = summarise([m, m], 1.5)
    assert s["spacing"] == pytest.approx(0.3, abs=1e-3) and s["firstRung"] == pytest.approx(0.25, abs=1e-3)


def test_a_clip_that_never_leaves_the_floor_is_no_ladder():
    pos, quat = synthetic_climb()
    pos[:, J["leftToes"], 1] = 0.01
    pos[:, J["rightToes"], 1] = 0.01
    with pytest.raises(IngestError, match="on 0 rung"):
        measure_clip(pos, quat, 90.0, "flat")
