"""BVH reading and forward kinematics.

The reader accepts any rotation channel order, position channels on any joint (Bandai-Namco puts six
channels on every joint), End Sites, and CRLF, LF or mixed line endings. Every problem with the input
raises an `IngestError` naming the file and the 1-based line number.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import IngestError
from .rotations import euler_matrices

_ROT = {"Xrotation": "X", "Yrotation": "Y", "Zrotation": "Z"}
_POS = {"Xposition": 0, "Yposition": 1, "Zposition": 2}


@dataclass
class Joint:
    name: str
    parent: int  # index into Bvh.joints, −1 for the root
    offset: np.ndarray  # (3,) source units
    channels: list[str]
    channel_start: int  # index of this joint's first channel in a motion line
    end_site: np.ndarray | None = None  # offset of an End Site child, if any

    @property
    def rotation_order(self) -> str:
        return "".join(_ROT[c] for c in self.channels if c in _ROT)


@dataclass
class Bvh:
    path: str
    joints: list[Joint]
    frame_time: float
    motion: np.ndarray  # (frames, channels) float64, as written (degrees, source units)
    motion_first_line: int  # 1-based line number of the first motion line (for messages)
    header_text: str = field(repr=False, default="")

    @property
    def frames(self) -> int:
        return int(self.motion.shape[0])

    @property
    def sample_rate(self) -> float:
        """Frame time → rate, snapped to a whole number when within 0.1% of one: CMU's
        `.0083333` is 120 Hz and Bandai-Namco's `0.0333333` is 30 Hz, not 120.0048 and 30.0003."""
        fs = 1.0 / self.frame_time
        r = round(fs)
        return float(r) if r > 0 and abs(fs - r) < 1e-3 * fs else fs

    def index(self, name: str) -> int:
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        raise KeyError(name)

    @property
    def names(self) -> list[str]:
        return [j.name for j in self.joints]


def _tokens(lines: list[str], start: int, stop: int):
    for ln in range(start, stop):
        for tok in lines[ln].split():
            yield tok, ln + 1


def _float(tok: str, path: str, line: int) -> float:
    try:
        v = float(tok)
    except ValueError:
        raise IngestError(f"not a number: {tok!r}", path, line) from None
    if not np.isfinite(v):
        raise IngestError(f"non-finite value: {tok!r}", path, line)
    return v


def parse(path: str | Path, text: str | None = None) -> Bvh:
    """Parse a BVH file (or `text`, with `path` used in messages)."""
    spath = str(path)
    if text is None:
        try:
            text = Path(path).read_bytes().decode("utf-8", errors="replace")
        except OSError as e:
            raise IngestError(f"cannot read: {e.strerror}", spath) from None
    lines = text.splitlines()  # handles \r\n, \n and \r alike
    motion_at = next((i for i, l in enumerate(lines) if l.strip() == "MOTION"), None)
    if motion_at is None:
        raise IngestError("truncated: no MOTION section", spath, len(lines))
    if not lines or lines[0].strip() != "HIERARCHY":
        raise IngestError("not a BVH file: the first line is not HIERARCHY", spath, 1)

    joints: list[Joint] = []
    stack: list[int] = []  # joint indices of the open braces; −2 marks an End Site
    toks = list(_tokens(lines, 1, motion_at))
    i = 0
    nch = 0
    pending: tuple[str, int] | None = None  # a ROOT/JOINT or End Site waiting for its "{"

    def need(k: int, line: int) -> None:
        if i + k > len(toks):
            raise IngestError("truncated hierarchy", spath, line)

    while i < len(toks):
        tok, line = toks[i]
        if tok in ("ROOT", "JOINT"):
            need(2, line)
            if tok == "ROOT" and (joints or stack):
                raise IngestError("only one ROOT is supported", spath, line)
            if tok == "JOINT" and not stack:
                raise IngestError("JOINT outside ROOT", spath, line)
            pending = (toks[i + 1][0], line)
            i += 2
        elif tok == "End":
            need(2, line)
            if toks[i + 1][0] != "Site":
                raise IngestError(f"expected 'End Site', found 'End {toks[i + 1][0]}'", spath, line)
            pending = ("\0end", line)
            i += 2
        elif tok == "{":
            if pending is None:
                raise IngestError("unexpected '{'", spath, line)
            name, _ = pending
            pending = None
            if name == "\0end":
                stack.append(-2)
            else:
                parent = stack[-1] if stack else -1
                if parent == -2:
                    raise IngestError("JOINT inside an End Site", spath, line)
                joints.append(Joint(name, parent, np.zeros(3), [], nch))
                stack.append(len(joints) - 1)
            i += 1
        elif tok == "}":
            if not stack:
                raise IngestError("unbalanced '}'", spath, line)
            stack.pop()
            i += 1
        elif tok == "OFFSET":
            need(4, line)
            vals = np.array([_float(t, spath, l) for t, l in toks[i + 1:i + 4]])
            if not stack:
                raise IngestError("OFFSET outside a joint", spath, line)
            if stack[-1] == -2:
                owner = stack[-2]
                joints[owner].end_site = vals
            else:
                joints[stack[-1]].offset = vals
            i += 4
        elif tok == "CHANNELS":
            need(2, line)
            try:
                n = int(toks[i + 1][0])
            except ValueError:
                raise IngestError(f"bad channel count {toks[i + 1][0]!r}", spath, line) from None
            need(2 + n, line)
            names = [t for t, _ in toks[i + 2:i + 2 + n]]
            for c in names:
                if c not in _ROT and c not in _POS:
                    raise IngestError(f"unknown channel {c!r}", spath, line)
            if not stack or stack[-1] < 0:
                raise IngestError("CHANNELS outside a joint", spath, line)
            j = joints[stack[-1]]
            j.channels = names
            j.channel_start = nch
            nch += n
            i += 2 + n
        else:
            raise IngestError(f"unexpected token {tok!r} in the hierarchy", spath, line)
    if stack or pending is not None:
        raise IngestError("truncated hierarchy: unbalanced braces before MOTION", spath, motion_at + 1)
    if not joints:
        raise IngestError("no joints in the hierarchy", spath, motion_at + 1)
    for j in joints:
        if len(j.rotation_order) not in (0, 3):
            raise IngestError(f"joint {j.name} has {len(j.rotation_order)} rotation channels; 0 or 3 are supported",
                              spath, None)

    # MOTION header: "Frames: N" and "Frame Time: t" (the colon may be followed by tabs).
    ln = motion_at + 1
    def header(key: str) -> str:
        nonlocal ln
        while ln < len(lines) and not lines[ln].strip():
            ln += 1
        if ln >= len(lines):
            raise IngestError(f"truncated: missing '{key}'", spath, ln)
        s = lines[ln].strip()
        if not s.startswith(key):
            raise IngestError(f"expected '{key}', found {s[:40]!r}", spath, ln + 1)
        ln += 1
        return s[len(key):].strip()

    fr = header("Frames:")
    try:
        frames = int(fr)
    except ValueError:
        raise IngestError(f"bad frame count {fr!r}", spath, ln) from None
    if frames <= 0:
        raise IngestError("zero frames", spath, ln)
    ft_line = ln + 1
    frame_time = _float(header("Frame Time:"), spath, ft_line)
    if frame_time <= 0:
        raise IngestError(f"frame time must be positive, found {frame_time}", spath, ft_line)

    first = ln
    rows = lines[first:]
    # Trailing blank lines are harmless; anything else must be a whole motion line.
    while rows and not rows[-1].strip():
        rows.pop()
    if len(rows) < frames:
        raise IngestError(f"truncated: 'Frames: {frames}' but {len(rows)} motion lines", spath,
                          first + len(rows))
    if len(rows) > frames:
        raise IngestError(f"'Frames: {frames}' but {len(rows)} motion lines", spath, first + frames + 1)
    split = [r.split() for r in rows]
    for k, parts in enumerate(split):
        if len(parts) != nch:
            raise IngestError(f"motion line has {len(parts)} values, the hierarchy declares {nch} channels",
                              spath, first + k + 1)
    try:
        motion = np.array(split, dtype=np.float64)
    except ValueError:
        # Find the culprit for the message (only on the error path, so the loop's cost is fine).
        for k, parts in enumerate(split):
            for t in parts:
                _float(t, spath, first + k + 1)
        raise
    bad = ~np.isfinite(motion)
    if bad.any():
        k = int(np.argmax(bad.any(axis=1)))
        raise IngestError("non-finite value (NaN or infinity) on a motion line", spath, first + k + 1)
    return Bvh(spath, joints, frame_time, motion, first + 1, "\n".join(lines[:motion_at]))


@dataclass
class Kinematics:
    """World-space result of forward kinematics, in source units."""
    positions: np.ndarray  # (T, J, 3) joint origins
    rotations: np.ndarray  # (T, J, 3, 3) joint world rotations (local → world)
    end_sites: dict[int, np.ndarray]  # joint index → (T, 3) world position of its End Site


def forward_kinematics(bvh: Bvh, motion: np.ndarray | None = None, rest: bool = False) -> Kinematics:
    """World joint positions and rotations for every frame at once (one vectorised pass per joint).

    A joint's local translation is its OFFSET, except where the joint has position channels: those
    replace the offset (Bandai-Namco's Hips carries its world height in Yposition and its OFFSET is the
    rest height, so adding them would double it). `rest=True` evaluates one frame with every channel
    zero except the root's position, i.e. the skeleton's rest pose."""
    m = bvh.motion if motion is None else motion
    if rest:
        m = np.zeros((1, m.shape[1]))
    t = m.shape[0]
    nj = len(bvh.joints)
    pos = np.zeros((t, nj, 3))
    rot = np.zeros((t, nj, 3, 3))
    ends: dict[int, np.ndarray] = {}
    for ji, j in enumerate(bvh.joints):
        local_t = np.broadcast_to(j.offset, (t, 3)).copy()
        order = ""
        cols = []
        for ci, c in enumerate(j.channels):
            col = j.channel_start + ci
            if c in _POS:
                if not rest:
                    local_t[:, _POS[c]] = m[:, col]
                elif j.parent >= 0:
                    local_t[:, _POS[c]] = j.offset[_POS[c]]
                else:
                    local_t[:, _POS[c]] = 0.0
            else:
                order += _ROT[c]
                cols.append(col)
        local_r = euler_matrices(order, m[:, cols]) if order else np.broadcast_to(np.eye(3), (t, 3, 3))
        if j.parent < 0:
            pos[:, ji] = local_t
            rot[:, ji] = local_r
        else:
            pr = rot[:, j.parent]
            pos[:, ji] = pos[:, j.parent] + np.einsum("tij,tj->ti", pr, local_t)
            rot[:, ji] = pr @ local_r
        if j.end_site is not None:
            ends[ji] = pos[:, ji] + np.einsum("tij,j->ti", rot[:, ji], j.end_site)
    return Kinematics(pos, rot, ends)
