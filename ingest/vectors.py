"""Regenerate the shared test vectors in tests/vectors/ (python -m ingest.vectors).

  tiny.bvh            a synthetic CMU-Hahne-style BVH: 61 lines at 120 Hz, frame 1 a T-pose, swinging
                      arms and legs, walking forward along +Z
  tiny.cmdb           the database the ingest builds from it (TINY_CONFIG below, also in META.build)
  tiny.expected.json  what a reader must find in tiny.cmdb
  features.json       live-featurisation cases with raw, normalised (tiny's LEFT normalisation) and
                      PCA (tiny's left PCA) results

The TypeScript tests (tests/*.test.ts) read exactly these files; keep their shape stable.
"""
from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from . import motiondb as mdb
from .build import assemble, process_trial
from .config import BuildConfig, DbSpec
from .features import live_features
from .rotations import euler_matrices, matrix_to_quat, yaw_of_quat

VECTORS = Path(__file__).resolve().parent.parent / "tests" / "vectors"
TINY_CONFIG = BuildConfig(stride_frames=2, pca_dims=4, feature_frame="head")  # pinned: the vectors must not drift with the defaults
# tiny's stylised walk swings its feet faster than a real stance: looser speed thresholds give it contacts,
# so the CONT vector has set bits on both feet.
TINY_CONTACT = {"speedOn": 1.5, "speedOff": 2.5, "minFrames": 2}
TINY_SPEC_ARGS = dict(name="tiny", kind="activity", activity="tiny", style=None, source="fixture",
                      licence="CC0-1.0 (synthetic test fixture)", attribution="CoolMoves XR test fixture",
                      mirror_windows=False)

# name, parent, offset (CMU units), End Site offset or None. Joint names and nesting follow Hahne's
# Motionbuilder-friendly CMU BVH, so the cmu-hahne table maps it; lengths are round numbers.
_H = [
    ("Hips", None, (0, 0, 0), None),
    ("LHipJoint", "Hips", (0, 0, 0), None),
    ("LeftUpLeg", "LHipJoint", (1.6, -1.8, 0.6), None),
    ("LeftLeg", "LeftUpLeg", (0, -7.4, 0), None),
    ("LeftFoot", "LeftLeg", (0, -7.2, 0), None),
    ("LeftToeBase", "LeftFoot", (0, -0.6, 2.1), (0, 0, 1.1)),
    ("RHipJoint", "Hips", (0, 0, 0), None),
    ("RightUpLeg", "RHipJoint", (-1.6, -1.8, 0.6), None),
    ("RightLeg", "RightUpLeg", (0, -7.4, 0), None),
    ("RightFoot", "RightLeg", (0, -7.2, 0), None),
    ("RightToeBase", "RightFoot", (0, -0.6, 2.1), (0, 0, 1.1)),
    ("LowerBack", "Hips", (0, 0, 0), None),
    ("Spine", "LowerBack", (0, 2.0, 0), None),
    ("Spine1", "Spine", (0, 2.0, 0), None),
    ("Neck", "Spine1", (0, 0, 0), None),
    ("Neck1", "Neck", (0, 1.6, 0), None),
    ("Head", "Neck1", (0, 1.6, 0), (0, 1.6, 0)),
    ("LeftShoulder", "Spine1", (0, 0, 0), None),
    ("LeftArm", "LeftShoulder", (3.2, 0.6, 0), None),
    ("LeftForeArm", "LeftArm", (4.8, 0, 0), None),
    ("LeftHand", "LeftForeArm", (3.2, 0, 0), None),
    ("LeftFingerBase", "LeftHand", (0.6, 0, 0), None),
    ("LeftHandIndex1", "LeftFingerBase", (0.5, 0, 0), (0.5, 0, 0)),
    ("LThumb", "LeftHand", (0, 0, 0), (0.4, 0, 0.4)),
    ("RightShoulder", "Spine1", (0, 0, 0), None),
    ("RightArm", "RightShoulder", (-3.2, 0.6, 0), None),
    ("RightForeArm", "RightArm", (-4.8, 0, 0), None),
    ("RightHand", "RightForeArm", (-3.2, 0, 0), None),
    ("RightFingerBase", "RightHand", (-0.6, 0, 0), None),
    ("RightHandIndex1", "RightFingerBase", (-0.5, 0, 0), (-0.5, 0, 0)),
    ("RThumb", "RightHand", (0, 0, 0), (-0.4, 0, 0.4)),
]


def tiny_bvh_text(frames: int = 60, fs: float = 120.0) -> str:
    """The fixture: a T-pose line, then `frames` lines of a stylised walk (Z, Y, X rotation order)."""
    out = ["HIERARCHY"]

    def emit(name: str, depth: int) -> None:
        j = next(x for x in _H if x[0] == name)
        ind = "\t" * depth
        out.append(f"{ind}{'ROOT' if j[1] is None else 'JOINT'} {name}")
        out.append(f"{ind}{{")
        out.append(f"{ind}\tOFFSET " + " ".join(f"{v:.5f}" for v in j[2]))
        ch = "6 Xposition Yposition Zposition Zrotation Yrotation Xrotation" if j[1] is None else "3 Zrotation Yrotation Xrotation"
        out.append(f"{ind}\tCHANNELS {ch}")
        for c in (x[0] for x in _H if x[1] == name):
            emit(c, depth + 1)
        if j[3] is not None:
            out.extend([f"{ind}\tEnd Site", f"{ind}\t{{", f"{ind}\t\tOFFSET " + " ".join(f"{v:.5f}" for v in j[3]), f"{ind}\t}}"])
        out.append(f"{ind}}}")

    emit("Hips", 0)
    out += ["MOTION", f"Frames: {frames + 1}", f"Frame Time: {1 / fs:.7f}"]
    names = [x[0] for x in _H]
    # T-pose reference frame, whole degrees like Hahne's (legs straight, arms out).
    tpose = {n: [0.0, 0.0, 0.0] for n in names}
    rows = [[1.0, 17.0, -5.0] + [v for n in names for v in tpose[n]]]
    for k in range(frames):
        t = k / fs
        w = 2 * np.pi * 2.0 * t  # 2 Hz stride
        r = {n: [0.0, 0.0, 0.0] for n in names}  # Z, Y, X degrees
        r["Hips"] = [1.5 * np.sin(w), 8.0 * np.sin(w / 2) + 0.37, 2.0]
        r["LeftArm"] = [-62.0 + 6.0 * np.sin(w), 35.0 * np.sin(w), 0.0]
        r["RightArm"] = [62.0 + 6.0 * np.sin(w), 35.0 * np.sin(w), 0.0]
        r["LeftForeArm"] = [0.0, 25.0 + 15.0 * np.sin(w + 0.5), 0.0]
        r["RightForeArm"] = [0.0, -25.0 - 15.0 * np.sin(w + 0.5), 0.0]
        r["LeftUpLeg"] = [0.0, 0.0, 28.0 * np.sin(w)]
        r["RightUpLeg"] = [0.0, 0.0, -28.0 * np.sin(w)]
        r["LeftLeg"] = [0.0, 0.0, 22.0 + 20.0 * np.sin(w - 1.2)]
        r["RightLeg"] = [0.0, 0.0, 22.0 - 20.0 * np.sin(w - 1.2)]
        r["Head"] = [0.0, 10.0 * np.sin(w / 2), 5.0 + 3.0 * np.sin(w)]
        root = [1.0 + 0.2 * np.sin(w / 2), 16.6 + 0.25 * np.cos(2 * w), -5.0 + 22.0 * t]
        rows.append(root + [v for n in names for v in r[n]])
    out += [" ".join(f"{v:.4f}" for v in row) for row in rows]
    return "\n".join(out) + "\n"


def build_tiny(bvh_path: Path) -> tuple[bytes, dict, list]:
    trial = process_trial(bvh_path, "tiny", TINY_CONFIG, contact=TINY_CONTACT)
    spec = DbSpec(**TINY_SPEC_ARGS)
    spec.trials = [("tiny", bvh_path)]
    built = assemble(spec, [trial], TINY_CONFIG)
    return built.data, built.meta, trial.clips


def _f(a) -> list:
    """float32 values as exact doubles (what a Float32Array read gives)."""
    return [float(v) for v in np.asarray(a, dtype=np.float32).reshape(-1)]


def expected(data: bytes) -> dict:
    db = mdb.read(data)
    m = db.meta

    def window(w: int) -> dict:
        s, c, fr = (int(v) for v in db.wind[w])
        return {"index": w, "subject": s, "clip": c, "frame": fr, "aug": float(db.waug[w]),
                "left": _f(db.left[w]), "right": _f(db.right[w]),
                "leftPca": _f(db.proj_left[w]), "rightPca": _f(db.proj_right[w])}

    keys = ["format", "version", "name", "kind", "activity", "style", "licence", "sources", "sampleRate",
            "windowSize", "strideFrames", "featureFrame", "featureDims", "pcaDims", "groups", "groupWeights",
            "augmentation", "joints", "parents", "subjects", "clips", "frames", "windows"]
    return {
        "windows": m["windows"], "frames": m["frames"], "featureDims": m["featureDims"], "pcaDims": m["pcaDims"],
        "clips": [c["name"] for c in m["clips"]],
        "meta": {k: m[k] for k in keys},
        "firstWindow": window(0), "lastWindow": window(m["windows"] - 1),
        "firstPose": _f(db.pose[0]), "lastPose": _f(db.pose[-1]), "firstHead": _f(db.head[0]),
        "lastHead": _f(db.head[-1]),
        "norm": {"leftOffset": _f(db.norm[0]), "leftScale": _f(db.norm[1])},
        "sectionTags": list(db.sections.keys()),
        "contactPoints": m["contacts"]["points"],
        "contacts": [int(v) for v in db.contacts],
        "fileBytes": len(data), "crc32": db.crc32,
    }


def _case(name: str, head: np.ndarray, hand: np.ndarray, db: mdb.Database, frame: str = "head",
          quat: np.ndarray | None = None) -> dict:
    yaw = float(yaw_of_quat(quat[None])[0]) if quat is not None else 0.0
    raw = live_features(head, hand, 90.0, frame, yaw)
    off = db.norm[0].astype(np.float64)
    sc = db.norm[1].astype(np.float64)
    nrm = (raw - off) / sc
    pca = (nrm - db.pca_left_mean.astype(np.float64)) @ db.pca_left.astype(np.float64).T
    c = {"name": name, "featureFrame": frame, "head": head.tolist(), "hand": hand.tolist()}
    if quat is not None:
        c["headQuat"] = [float(v) for v in quat]
        c["headYaw"] = yaw
    c.update({"raw": raw.tolist(), "normalised": nrm.tolist(), "pca": pca.tolist()})
    return c


def features_cases(data: bytes, clips: list) -> dict:
    """Inputs are written at full double precision (JSON round-trips them exactly): rounding them
    would show up ×8,100 in the accelerations."""
    db = mdb.read(data)
    t = np.arange(9)[:, None] / 90.0
    cases = []
    head = np.tile([0.1, 1.6, -0.2], (9, 1))
    cases.append(("still", head, np.tile([0.3, 1.2, -0.45], (9, 1)), "head", None))
    head = np.array([0.0, 1.62, 0.0]) + t * np.array([0.0, 0.0, -1.2])
    cases.append(("linear walk", head, head + np.array([0.25, -0.4, -0.1]) + t * np.array([1.0, 0.5, -0.2]), "head", None))
    w = 2 * np.pi * 2.0 * t[:, 0]
    head = np.stack([0.05 * np.sin(w), 1.6 + 0.02 * np.cos(2 * w), -0.5 * t[:, 0]], axis=1)
    hand = head + np.stack([0.3 + 0.2 * np.cos(w), -0.3 + 0.2 * np.sin(w), -0.3 + 0.1 * np.sin(w)], axis=1)
    cases.append(("circle", head, hand, "head", None))
    q = matrix_to_quat(euler_matrices("YXZ", np.array([[np.degrees(0.7), -12.0, 4.0]])))[0]
    cases.append(("circle, headYaw 0.7 rad", head, hand, "headYaw", q))
    c0 = clips[0]
    # tiny's first window as captured (end frame 8, factor 1): its normalised features must equal
    # FTLH row 1 (window records are ordered by end frame then factor 0.5, 1, 1.5) up to quantisation.
    cases.append(("tiny first window, factor 1", c0.positions[0:9, 4], c0.positions[0:9, 8], "head", None))
    out = []
    for name, hd, hn, frame, quat in cases:
        out.append(_case(name, np.asarray(hd, dtype=np.float64), np.asarray(hn, dtype=np.float64), db, frame, quat))
    return {"sampleRate": 90, "featureFrame": "head", "windowSize": 9, "database": "tiny.cmdb",
            "normalisation": "tiny.cmdb LEFT (NORM left offset/scale)", "pcaOf": "tiny.cmdb left (PCAB)",
            "cases": out}


def _dump(obj) -> bytes:
    return (json.dumps(obj, indent=1, ensure_ascii=False, allow_nan=False) + "\n").encode("utf-8")


def generate(out: Path = VECTORS) -> dict[str, bytes]:
    files: dict[str, bytes] = {"tiny.bvh": tiny_bvh_text().encode("ascii")}
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "tiny.bvh"
        p.write_bytes(files["tiny.bvh"])
        data, _, clips = build_tiny(p)
    files["tiny.cmdb"] = data
    files["tiny.expected.json"] = _dump(expected(data))
    files["features.json"] = _dump(features_cases(data, clips))
    return files


def main(argv: list[str] | None = None) -> int:
    out = VECTORS
    out.mkdir(parents=True, exist_ok=True)
    for name, data in generate(out).items():
        mdb.write_atomic(out / name, data)
        print(f"wrote {out / name} ({len(data)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
