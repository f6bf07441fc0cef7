"""`python -m ingest.device DB.cmdb --out FILE.json [--source DIR]`: what the evaluation's device model
needs from the source BVH files that a database does not store.

The evaluation (eval/device.ts) replays a database clip as a headset user. The database holds the head's
orientation but not the wrists', and the trial's T-pose frame is dropped by the ingest; a headset user's
controllers report an orientation, and the app calibrates the arm span from a held T-pose. So for every
clip of the database this re-reads its trial's BVH (the clip's META `source`, under the ingest's source
folder) and writes, at the database's rate and aligned frame for frame with the clip:

- `leftGrip` / `rightGrip`: the orientation (x, y, z, w) a WebXR grip space held in that hand would report:
  the mocap wrist joint's world rotation times a fixed hand → grip rotation, chosen so that the grip
  frame's forearm axis (0, 0.537, 0.844) — the direction of the app's GRIP_TO_WRIST offset, from the fist
  back to the wrist — points from the hand's child joint (the fingers' base) back to the wrist in the
  skeleton's rest pose. The roll about that axis is fixed (grip +X along the rest pose's up for the right
  hand, down for the left); nothing in the app's conversion or the solvers depends on the roll.
- per trial `tpose`: the trial's own T-pose frame (Hahne's first frame, when the ingest detects and drops
  it) as world joint positions, its lowest foot point on the floor, with its head and grip orientations; `null` when the
  trial has none (the 3dsMax files), and the evaluation then calibrates no arm span for it.

Every clip is re-derived with the ingest's own `process_trial` and checked against the database's frame
count, so a stale or mismatched source fails loudly instead of misaligning the orientations.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import motiondb as mdb
from .build import process_trial
from .bvh import forward_kinematics, parse
from .cli import DEFAULT_SOURCE
from .config import BuildConfig
from .errors import IngestError
from .features import resample_quats
from .rotations import matrix_to_quat
from .skeleton import detect, drops_first_frame, load_tables, rest_basis, to_canonical

FOREARM_AXIS = np.array([0.0, 0.035, 0.055]) / np.hypot(0.035, 0.055)  # grip frame: fist → wrist


def _frame(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation whose columns are unit a, unit b made orthogonal to a, and a × b."""
    a = a / np.linalg.norm(a)
    b = b - a * np.dot(a, b)
    b = b / np.linalg.norm(b)
    return np.stack([a, b, np.cross(a, b)], axis=1)


def hand_to_grip(bvh, m, side: str) -> np.ndarray:
    """Constant C (source axes) with grip = R_wrist(t) · C, from the skeleton's rest pose (R = I)."""
    kin = forward_kinematics(bvh, rest=True)
    hand = bvh.index(m.joints[f"{side}Hand"])
    kids = [i for i, j in enumerate(bvh.joints) if j.parent == hand]
    p_hand = kin.positions[0, hand]
    if kids:
        d = kin.positions[0, kids[0]] - p_hand
    elif hand in kin.end_sites:
        d = kin.end_sites[hand][0] - p_hand
    else:
        d = p_hand - kin.positions[0, bvh.index(m.joints[f"{side}LowerArm"])]
    if np.linalg.norm(d) < 1e-9:  # a zero-length child: the forearm's direction
        d = p_hand - kin.positions[0, bvh.index(m.joints[f"{side}LowerArm"])]
    up = rest_basis(bvh, m)[:, 1] * (1.0 if side == "right" else -1.0)
    # World (source) frame: fist → wrist = −d, grip +X = ±up. Grip frame: forearm axis, +X.
    world = _frame(-d, up)
    grip = _frame(FOREARM_AXIS, np.array([1.0, 0.0, 0.0]))
    return world @ grip.T


def _r(a: np.ndarray, n: int = 6) -> list[float]:
    return [float(round(float(x), n)) for x in np.asarray(a).reshape(-1)]


def extras(db_path: Path, source: Path, cfg: BuildConfig | None = None) -> dict:
    meta = mdb.read(Path(db_path).read_bytes()).meta
    cfg = cfg or BuildConfig(sample_rate=meta["sampleRate"])
    tables = load_tables()
    by_trial: dict[str, list[dict]] = {}
    for c in meta["clips"]:
        by_trial.setdefault(c["trial"], []).append(c)
    out = {"version": 1, "database": meta["name"], "sampleRate": meta["sampleRate"], "trials": {}, "clips": {}}
    for trial, clips in by_trial.items():
        path = source / clips[0]["source"]
        if not path.is_file():
            raise IngestError(f"source of trial {trial} not found (the database's META names it)", str(path))
        tr = process_trial(path, trial, cfg, tables)
        bvh = parse(path)
        m = detect(bvh, tables)
        kin = forward_kinematics(bvh)
        basis = rest_basis(bvh, m)
        fs = bvh.sample_rate
        grips = {}
        for side in ("left", "right"):
            C = hand_to_grip(bvh, m, side)
            grips[side] = matrix_to_quat(kin.rotations[:, bvh.index(m.joints[f"{side}Hand"])] @ C)
        derived = {(c.first_source_frame, c.source_frames): c for c in tr.clips}
        for c in clips:
            a, n = c["firstSourceFrame"], c["sourceFrames"]
            mine = derived.get((a, n))
            if mine is None or mine.frames != c["frames"]:
                raise IngestError(f"clip {c['name']}: the source no longer gives frames {a}…{a + n - 1} "
                                  f"({c['frames']} at {meta['sampleRate']} Hz); rebuild the database", str(path))
            entry = {"frames": c["frames"]}
            for side in ("left", "right"):
                q = resample_quats(grips[side][a:a + n], fs, cfg.sample_rate)
                entry[f"{side}Grip"] = _r(q)
            out["clips"][c["name"]] = entry
        tpose = None
        if drops_first_frame(bvh, m):
            can = to_canonical(bvh, m, bvh.motion[0:1])
            pos = can.positions[0].copy()
            # Hahne's T-pose frame is a reference pose whose root is not where the capture's floor is: the
            # subject stands on the floor in it, so its own lowest foot point is the floor (as tpose_height).
            pos[:, 1] -= can.foot_points[0, :, 1].min()
            tpose = {"positions": _r(pos), "headQuat": _r(matrix_to_quat(can.head_rotation[0:1] @ basis)[0]),
                     "leftGrip": _r(grips["left"][0]), "rightGrip": _r(grips["right"][0])}
        out["trials"][trial] = {"subject": tr.subject, "tpose": tpose}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ingest.device", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("db", type=Path, help="a .cmdb database")
    ap.add_argument("--out", type=Path, required=True, help="the JSON file to write")
    ap.add_argument("--source", type=Path, default=DEFAULT_SOURCE, help="the mocap folder its clips name")
    a = ap.parse_args(argv)
    try:
        data = extras(a.db, a.source.resolve())
        tmp = a.out.with_suffix(a.out.suffix + ".tmp")
        tmp.write_text(json.dumps(data, separators=(",", ":")), encoding="utf-8")
        tmp.replace(a.out)
        return 0
    except (IngestError, mdb.FormatError) as e:
        print(f"ingest.device: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
