"""The canonical 21-joint skeleton and the source mapping tables (ingest/skeletons/*.json).

Adding a source skeleton means adding a JSON table, not code: the table names the source joint for
every canonical joint, the unit scale, how to spot a T-pose first frame, how to name subjects, which
points are the feet, and which rest-pose bones give the skeleton's rest facing.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .bvh import Bvh, forward_kinematics
from .errors import CoincidentJointsError, IngestError

# Same order and parents as src/engine/skeleton.ts.
JOINTS: list[str] = [
    "hips", "spine", "chest", "neck", "head",
    "leftShoulder", "leftUpperArm", "leftLowerArm", "leftHand",
    "rightShoulder", "rightUpperArm", "rightLowerArm", "rightHand",
    "leftUpperLeg", "leftLowerLeg", "leftFoot", "leftToes",
    "rightUpperLeg", "rightLowerLeg", "rightFoot", "rightToes",
]
PARENTS: list[int] = [-1, 0, 1, 2, 3, 2, 5, 6, 7, 2, 9, 10, 11, 0, 13, 14, 15, 0, 17, 18, 19]
J = {n: i for i, n in enumerate(JOINTS)}
HEAD = J["head"]
LEFT_HAND, RIGHT_HAND = J["leftHand"], J["rightHand"]
LEFT_FOOT, RIGHT_FOOT = J["leftFoot"], J["rightFoot"]

TABLE_DIR = Path(__file__).parent / "skeletons"


@dataclass(frozen=True)
class Mapping:
    name: str
    unit_scale: float
    tpose_first_frame: str  # "detect", "always" or "never"
    subject: str  # "trialPrefix" or "skeletonHash"
    subject_prefix: str
    joints: dict[str, str]  # canonical → source
    folded: tuple[str, ...]
    head_end: str
    foot_points: tuple[str, ...]  # source joints, "Name/end" for a joint's End Site
    rest_up: tuple[str, str]  # canonical joints: from → to
    rest_right: tuple[str, str]
    tpose_channels: tuple[float, ...] | None = None  # a reference T-pose for files that have none
    contact: dict | None = None  # foot-contact thresholds (contacts.ContactThresholds.from_json), None = defaults
    # Groups of canonical joints the source skeleton genuinely puts at one point (CMU's clavicles start at
    # the top of the chest); any other pair that coincides over a whole clip is an error (check_distinct).
    coincident: tuple[frozenset[str], ...] = ()

    @property
    def known(self) -> set[str]:
        return set(self.joints.values()) | set(self.folded)


def load_tables(directory: Path = TABLE_DIR) -> list[Mapping]:
    tables = []
    for p in sorted(directory.glob("*.json")):
        d = json.loads(p.read_text(encoding="utf-8"))
        missing = [j for j in JOINTS if j not in d["joints"]]
        if missing:
            raise IngestError(f"mapping table lacks canonical joints {missing}", str(p))
        tables.append(Mapping(
            name=d["name"], unit_scale=float(d["unitScale"]), tpose_first_frame=d.get("tposeFirstFrame", "never"),
            subject=d.get("subject", "trialPrefix"), subject_prefix=d.get("subjectPrefix", ""),
            joints=dict(d["joints"]), folded=tuple(d.get("folded", [])), head_end=d["headEnd"],
            foot_points=tuple(d["footPoints"]),
            rest_up=tuple(d["restFacing"]["up"]), rest_right=tuple(d["restFacing"]["right"]),
            tpose_channels=tuple(d["tposeChannels"]) if "tposeChannels" in d else None,
            contact=d.get("contact"),
            coincident=_coincident(d.get("coincident", []), str(p)),
        ))
    return tables


def _coincident(groups, path: str) -> tuple[frozenset[str], ...]:
    out = []
    for g in groups:
        joints = g.get("joints") if isinstance(g, dict) else None
        if not isinstance(joints, list) or len(joints) < 2 or not all(j in J for j in joints):
            raise IngestError(f"\"coincident\" groups must list two or more canonical joints, not {g!r}", path)
        if not isinstance(g.get("why"), str) or not g["why"].strip():
            raise IngestError(f"\"coincident\" group {joints} must say why (\"why\")", path)
        out.append(frozenset(joints))
    return tuple(out)


# Two joints closer than this over every frame of a clip are one point: far below any bone (the shortest
# mapped CMU bone, the neck, is 8 cm) and far above float noise (zero-length bones give exactly 0).
COINCIDENT_M = 1e-4


def check_distinct(positions: np.ndarray, m: Mapping, clip: str, path: str | None = None) -> None:
    """Raise CoincidentJointsError when two canonical joints stay within COINCIDENT_M of each other over
    the whole clip (positions: (F, 21, 3) metres), unless the table declares them coincident."""
    n = len(JOINTS)
    for a in range(n):
        # Largest distance over the clip from joint a to each later joint, in one pass per joint.
        far = np.linalg.norm(positions[:, a + 1:] - positions[:, a:a + 1], axis=2).max(axis=0)
        for k in np.flatnonzero(far < COINCIDENT_M).tolist():
            b = a + 1 + k
            pair = {JOINTS[a], JOINTS[b]}
            if any(pair <= g for g in m.coincident):
                continue
            raise CoincidentJointsError((JOINTS[a], JOINTS[b]), (m.joints[JOINTS[a]], m.joints[JOINTS[b]]),
                                        clip, m.name, float(far[k]), path)


def detect(bvh: Bvh, tables: list[Mapping] | None = None) -> Mapping:
    """The table whose source joints are all present, preferring the closest match of the whole
    joint set (the 3dsMax CMU skeleton reuses some Motionbuilder names for other joints)."""
    tables = load_tables() if tables is None else tables
    names = set(bvh.names)
    best: tuple[float, str, Mapping] | None = None
    for t in tables:
        need = set(t.joints.values()) | {t.head_end} | {p.split("/")[0] for p in t.foot_points}
        if not need <= names:
            continue
        score = len(names & t.known) / len(names | t.known)
        if best is None or (score, t.name) > (best[0], best[1]):
            best = (score, t.name, t)
    if best is None:
        raise IngestError(
            f"unmapped skeleton: no table in ingest/skeletons/ maps joints {sorted(names)[:8]}…", bvh.path, 2)
    return best[2]


def is_tpose_frame(bvh: Bvh, frame: int = 0) -> bool:
    """Hahne's reference T-pose frame holds whole-degree rotations (0, ±21, −16, 11, ±8 …); a
    captured frame, written with four decimals, essentially never does."""
    cols = [j.channel_start + c for j in bvh.joints for c, ch in enumerate(j.channels) if ch.endswith("rotation")]
    v = bvh.motion[frame, cols]
    return bool(np.all(np.abs(v - np.round(v)) < 1e-9))


def drops_first_frame(bvh: Bvh, m: Mapping) -> bool:
    if m.tpose_first_frame == "always":
        return True
    if m.tpose_first_frame == "detect":
        return bvh.frames > 1 and is_tpose_frame(bvh, 0)
    return False


def subject_id(bvh: Bvh, m: Mapping, trial: str) -> str:
    if m.subject == "skeletonHash":
        # Bandai-Namco names no actor; the bone lengths tell the three actors apart.
        h = hashlib.sha256()
        for j in bvh.joints:
            h.update(j.name.encode())
            h.update(("%.4f %.4f %.4f" % tuple(j.offset)).encode())
        return m.subject_prefix + h.hexdigest()[:8]
    return m.subject_prefix + trial.split("_")[0]


@dataclass
class Canonical:
    """A trial on the canonical skeleton, in metres, source world axes (Y up), all source frames."""
    positions: np.ndarray  # (T, 21, 3)
    head_rotation: np.ndarray  # (T, 3, 3) the head joint's world rotation (local → world)
    head_end: np.ndarray  # (T, 3) the head's End Site (top of the head where the skeleton has one)
    foot_points: np.ndarray  # (T, K, 3)
    rest_basis: np.ndarray  # (3, 3) columns: the rest pose's right, up, back in the head's local frame


def _point(kin, bvh: Bvh, spec: str) -> np.ndarray:
    if spec.endswith("/end"):
        ji = bvh.index(spec[:-4])
        if ji not in kin.end_sites:
            raise IngestError(f"joint {spec[:-4]} has no End Site", bvh.path)
        return kin.end_sites[ji]
    return kin.positions[:, bvh.index(spec)]


def rest_basis(bvh: Bvh, m: Mapping) -> np.ndarray:
    """The canonical rest frame (right +X, up +Y, back +Z, facing −Z) expressed in source axes at the
    skeleton's zero-rotation pose, where every joint's local frame equals the world frame.

    Up is the rest-pose chest→neck bone; right is the left→right shoulder (or upper-arm) offset made
    orthogonal to up; forward = up × right. With all rotations zero the head's local frame is the world
    frame, so the head's world orientation in canonical terms is R_head(t) · basis."""
    kin = forward_kinematics(bvh, rest=True)
    p = {c: kin.positions[0, bvh.index(s)] for c, s in m.joints.items()}
    up = p[m.rest_up[1]] - p[m.rest_up[0]]
    right = p[m.rest_right[1]] - p[m.rest_right[0]]
    up /= np.linalg.norm(up)
    right = right - up * np.dot(right, up)
    n = np.linalg.norm(right)
    if n < 1e-9:
        raise IngestError("rest facing undefined: the rest-pose right vector is parallel to up", bvh.path)
    right /= n
    back = np.cross(right, up)  # = −(up × right) = −forward
    return np.stack([right, up, back], axis=1)


def to_canonical(bvh: Bvh, m: Mapping, motion: np.ndarray | None = None) -> Canonical:
    kin = forward_kinematics(bvh, motion)
    s = m.unit_scale
    idx = [bvh.index(m.joints[n]) for n in JOINTS]
    pos = kin.positions[:, idx] * s
    head_ji = bvh.index(m.joints["head"])
    he = bvh.index(m.head_end)
    head_end = kin.end_sites.get(he, kin.positions[:, he]) * s
    feet = np.stack([_point(kin, bvh, f) for f in m.foot_points], axis=1) * s
    return Canonical(pos, kin.rotations[:, head_ji], head_end, feet, rest_basis(bvh, m))


def tpose_height(bvh: Bvh, m: Mapping, frame: int | None = 0) -> float:
    """Head End Site over the lowest foot point, in metres, at one frame (the T-pose), or, with
    frame=None, in the table's reference T-pose channels."""
    if frame is None:
        if m.tpose_channels is None or len(m.tpose_channels) != bvh.motion.shape[1]:
            raise ValueError("no reference T-pose for this skeleton")
        motion = np.asarray(m.tpose_channels, dtype=np.float64)[None]
    else:
        motion = bvh.motion[frame:frame + 1]
    c = to_canonical(bvh, m, motion)
    return float(c.head_end[0, 1] - c.foot_points[0, :, 1].min())


def has_head_top(bvh: Bvh, m: Mapping) -> bool:
    """Whether the head's End Site is above the head joint (Bandai-Namco's has zero length)."""
    es = bvh.joints[bvh.index(m.head_end)].end_site
    return es is not None and float(np.linalg.norm(es)) > 1e-9
