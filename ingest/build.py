"""The pipeline: one trial → cleaned 90 Hz clips; a set of trials → one `.cmdb` database."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import motiondb as mdb
from .bvh import parse
from .clean import Broken, find_broken
from .contacts import CONTACT_POINTS, CONTACT_VERSION, ContactThresholds, contact_bits, foot_contacts, summary
from .config import BuildConfig, DbSpec
from .correlation import hand_foot_correlation
from .errors import IngestError
from .floor import floor_height
from .ladder import measure_clip, summarise
from .features import (DIMS, GROUPS, WINDOW, fit_normaliser, fit_pca, raw_features, resample_positions,
                       resample_quats, to_feature_frame, window_ends, window_samples)
from .rotations import matrix_to_quat, yaw_of_quat
from .skeleton import (HEAD, JOINTS, LEFT_HAND, PARENTS, RIGHT_HAND, Mapping, check_distinct, detect,
                       drops_first_frame, has_head_top, subject_id, to_canonical, tpose_height)


@dataclass
class Clip:
    name: str
    trial: str
    source: str
    first_source_frame: int
    source_frames: int
    positions: np.ndarray  # (F, 21, 3) world, metres, floor at y = 0
    head_quat: np.ndarray  # (F, 4) canonical head orientation (x, y, z, w)
    contacts: np.ndarray | None = None  # (F, 4) bool foot contacts, columns contacts.CONTACT_POINTS

    @property
    def frames(self) -> int:
        return int(self.positions.shape[0])


@dataclass
class Trial:
    trial: str
    source: str
    skeleton: str
    subject: str
    height: float
    height_from: str
    source_frames: int
    tpose_dropped: bool
    floor: float  # source-world y of the floor, metres
    broken: list[Broken]
    clips: list[Clip]
    dropped: list[dict] = field(default_factory=list)  # pieces too short for a window
    correlation: float = 0.0
    kept: bool = False
    reason: str = ""
    contact_thresholds: ContactThresholds = field(default_factory=ContactThresholds)

    @property
    def kept_source_frames(self) -> int:
        return sum(c.source_frames for c in self.clips)

    @property
    def broken_frames(self) -> int:
        return sum(b.end - b.start + 1 for b in self.broken if b.kind != "jump")


def process_trial(path: Path, trial: str, cfg: BuildConfig, tables: list[Mapping] | None = None,
                  source_name: str | None = None, contact: dict | None = None, floor_rule: str = "median") -> Trial:
    """Parse, map, clean, resample and score one trial. `source_name` is how META names the file
    (its path under the source folder); the file name by default. `contact` overrides some of the
    skeleton table's contact thresholds (an activity's "contact" in activities.json). `floor_rule`:
    how the floor is found (ingest/floor.py; an activity's "floor")."""
    bvh = parse(path)
    m = detect(bvh, tables)
    first = 1 if drops_first_frame(bvh, m) else 0
    can = to_canonical(bvh, m)
    fs = bvh.sample_rate
    pts = np.concatenate([can.positions, can.head_end[:, None]], axis=1)
    segments, broken = find_broken(bvh.motion[first:], pts[first:], fs, first, cfg.max_speed, cfg.frozen_min_repeats)
    clean_idx = np.concatenate([np.arange(a, b + 1) for a, b in segments]) if segments else np.array([], int)
    floor = floor_height(can.foot_points[clean_idx, :, 1].min(axis=1), floor_rule)
    if first == 1:
        height, height_from = tpose_height(bvh, m, 0), "tpose"
    elif m.tpose_channels is not None and len(m.tpose_channels) == bvh.motion.shape[1]:
        height, height_from = tpose_height(bvh, m, None), "referenceTpose"
    elif clean_idx.size:
        # No T-pose at all: the highest the head gets over the floor (upright at some moment). Where
        # the head's End Site has zero length (Bandai-Namco) this is the head joint, not the crown.
        height = float((can.head_end[clean_idx, 1] - floor).max())
        height_from = "maxHeadTop" if has_head_top(bvh, m) else "maxHeadJoint"
    else:
        height, height_from = 0.0, "none"
    head_q_src = matrix_to_quat(can.head_rotation @ can.rest_basis)
    tr = Trial(trial, source_name or Path(path).name, m.name, subject_id(bvh, m, trial), height, height_from, bvh.frames,
               first == 1, floor, broken, [])
    pieces = []
    for a, b in segments:
        pos = resample_positions(can.positions[a:b + 1], fs, cfg.sample_rate)
        if pos.shape[0] < WINDOW:
            tr.dropped.append({"trial": trial, "firstSourceFrame": a, "sourceFrames": b - a + 1,
                               "frames": int(pos.shape[0]), "reason": f"clip shorter than a window ({WINDOW} frames)"})
            continue
        pos[..., 1] -= floor
        pieces.append((a, b, pos, resample_quats(head_q_src[a:b + 1], fs, cfg.sample_rate)))
    thresholds = ContactThresholds.from_json({**(m.contact or {}), **(contact or {})})
    tr.contact_thresholds = thresholds
    for k, (a, b, pos, q) in enumerate(pieces):
        name = trial if len(pieces) == 1 else f"{trial}.{k + 1}"
        check_distinct(pos, m, name, str(path))
        tr.clips.append(Clip(name, trial, tr.source, a, b - a + 1, pos, q,
                             foot_contacts(pos, cfg.sample_rate, thresholds)))
    if not tr.clips:
        tr.reason = "no clip of at least one window after cleaning"
        return tr
    rel = np.concatenate([c.positions - c.positions[:, HEAD:HEAD + 1] for c in tr.clips])
    tr.correlation = hand_foot_correlation(rel)
    tr.kept = tr.correlation >= cfg.correlation_threshold
    if not tr.kept:
        tr.reason = f"hand-foot correlation {tr.correlation:.3f} < {cfg.correlation_threshold}"
    return tr


def _r(x: float, n: int) -> float:
    return float(round(float(x), n))


@dataclass
class Built:
    data: bytes
    meta: dict
    trials: int
    clips: int
    frames: int
    windows: int


def subject_heights(trials: list[Trial]) -> dict[str, tuple[float, str]]:
    """One height per subject over all the trials given: the median of its T-pose measurements when
    it has any, else the largest of its per-trial maxima (the most upright the subject ever stood)."""
    out: dict[str, tuple[float, str]] = {}
    for sid in sorted({t.subject for t in trials}):
        ts = [t for t in trials if t.subject == sid and t.height_from != "none"]
        tp = [t.height for t in ts if t.height_from in ("tpose", "referenceTpose")]
        if tp:
            out[sid] = (float(np.median(tp)), next(t.height_from for t in ts if t.height_from in ("tpose", "referenceTpose")))
        elif ts:
            best = max(ts, key=lambda t: t.height)
            out[sid] = (best.height, best.height_from)
        else:
            out[sid] = (0.0, "none")
    return out


def mirrored_features(other: np.ndarray, other_norm: tuple[np.ndarray, np.ndarray],
                      norm: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """The normalised features of the other hand's windows mirrored (x → −x) onto this hand, in this
    hand's normalisation: what the reader derives for the mirrored windows (src/engine/mirror.ts)."""
    raw = other * other_norm[1] + other_norm[0]
    raw[:, 0::3] *= -1.0
    with np.errstate(invalid="ignore"):
        out = (raw - norm[0]) / norm[1]
    out[:, ~np.isfinite(norm[1])] = 0.0  # a group weighted 0 (infinite scale) is 0 throughout
    return out


def heights_of(subjects: list[dict]) -> float:
    return float(np.mean([s["height"] for s in subjects]))


def ladder_meta(clips: list[Clip], reference_height: float, fs: float) -> dict:
    """META.ladder (ingest/ladder.py): the ladder each clip climbs and one summary for the app. A clip
    whose motion does not show a ladder (no two rungs stood on) is listed under `skipped`, not fatal."""
    per, skipped = [], []
    for i, c in enumerate(clips):
        try:
            per.append({"clip": i, **measure_clip(c.positions, c.head_quat, fs, c.name)})
        except IngestError as e:
            skipped.append({"clip": i, "name": c.name, "reason": str(e)})
    out: dict = summarise(per, reference_height) if per else {}
    return {**out, "clips": per, "skipped": skipped}


def assemble(spec: DbSpec, trials: list[Trial], cfg: BuildConfig,
             heights: dict[str, tuple[float, str]] | None = None) -> Built:
    """Windows, features, normalisation, PCA, quantisation and the file itself. `heights` (subject →
    height, method) comes from every trial of the run, so a subject has one height in every database."""
    kept = [t for t in trials if t.kept]
    heights = subject_heights(trials) if heights is None else heights
    clips = [c for t in kept for c in t.clips]
    if not clips:
        raise ValueError(f"{spec.name}: nothing to build")
    subjects: list[dict] = []
    sidx: dict[str, int] = {}
    for t in kept:
        if t.subject not in sidx:
            sidx[t.subject] = len(subjects)
            h, how = heights[t.subject]
            subjects.append({"id": t.subject, "height": _r(h, 3), "skeleton": t.skeleton, "heightFrom": how})
    clip_subject = [sidx[next(t.subject for t in kept if c in t.clips)] for c in clips]

    augmentation = spec.augmentation if spec.augmentation is not None else cfg.augmentation
    fl, fr, wind, waug, poses, heads, conts, clip_meta = [], [], [], [], [], [], [], []
    offset = 0
    corr = {t.trial: t.correlation for t in kept}
    for ci, c in enumerate(clips):
        rel = c.positions - c.positions[:, HEAD:HEAD + 1]
        ends, facs = window_ends(c.frames, cfg.stride_frames, list(augmentation))
        yaw = yaw_of_quat(c.head_quat[ends]) if cfg.feature_frame == "headYaw" else None
        for hand, out in ((LEFT_HAND, fl), (RIGHT_HAND, fr)):
            s = window_samples(rel[:, hand], ends, facs)
            out.append(raw_features(to_feature_frame(s, yaw, cfg.feature_frame), cfg.sample_rate))
        wind.append(np.stack([np.full(len(ends), clip_subject[ci]), np.full(len(ends), ci), ends], axis=1))
        waug.append(facs)
        poses.append(rel.reshape(c.frames, 63))
        heads.append(np.concatenate([c.positions[:, HEAD], c.head_quat], axis=1))
        conts.append(contact_bits(c.contacts))
        clip_meta.append({"name": c.name, "trial": c.trial, "subject": clip_subject[ci], "source": c.source,
                          "firstSourceFrame": c.first_source_frame, "sourceFrames": c.source_frames,
                          "frames": c.frames, "poseOffset": offset, "correlation": _r(corr[c.trial], 4),
                          "contacts": summary(c.contacts)})
        offset += c.frames
    raw = {"left": np.concatenate(fl), "right": np.concatenate(fr)}
    n = raw["left"].shape[0]
    if n == 0:
        raise ValueError(f"{spec.name}: no windows")
    p = min(cfg.pca_dims, DIMS)
    norm, feats, pcab, proj, explained = [], {}, [], {}, {}
    feat_err = 0.0
    nrm, deq = {}, {}
    for side in ("left", "right"):
        off, sc = fit_normaliser(raw[side], list(cfg.group_weights))
        off32, sc32 = off.astype(np.float32), sc.astype(np.float32)
        # Normalise with the float32 parameters a reader will use, so live queries match exactly.
        xn = (raw[side] - off32.astype(np.float64)) / sc32.astype(np.float64)
        q, scale, err = mdb.quantise(xn)
        feat_err = max(feat_err, err)
        deq[side] = mdb.dequantise(q, scale).astype(np.float64)
        nrm[side] = (off32.astype(np.float64), sc32.astype(np.float64))
        feats[side] = (q, scale)
        norm += [off32, sc32]
    for side, other in (("left", "right"), ("right", "left")):
        # With mirrored windows the reader appends, the PCA is fitted to those rows too, so the search's
        # PCA bounds are as tight for them as for the captured ones.
        fit_on = np.concatenate([deq[side], mirrored_features(deq[other], nrm[other], nrm[side])]) \
            if spec.mirror_windows else deq[side]
        mean, comps, ex = fit_pca(fit_on, p)
        mean32, comps32 = mean.astype(np.float32), comps.astype(np.float32)
        proj[side] = (deq[side] - mean32.astype(np.float64)) @ comps32.astype(np.float64).T
        pcab += [mean32, comps32.reshape(-1)]
        explained[side] = _r(ex.sum(), 4)
    pose = np.concatenate(poses)
    pq, pscale, perr = mdb.quantise(pose)
    head = np.concatenate(heads)
    frames = int(pose.shape[0])
    meta = {
        "format": "cmdb", "version": mdb.VERSION, "name": spec.name, "kind": spec.kind,
        "activity": spec.activity, "style": spec.style, "licence": spec.licence, "attribution": spec.attribution,
        "sources": [spec.source],
        "sampleRate": cfg.sample_rate, "windowSize": WINDOW, "strideFrames": cfg.stride_frames,
        "featureFrame": cfg.feature_frame, "featureDims": DIMS, "pcaDims": p,
        "groups": GROUPS, "groupWeights": [float(w) for w in cfg.group_weights],
        "augmentation": [float(a) for a in augmentation],
        "joints": JOINTS, "parents": PARENTS, "subjects": subjects, "clips": clip_meta,
        "frames": frames, "windows": n, "mirrorWindows": spec.mirror_windows,
        "quantisation": {"poseMaxErrorM": float("%.3g" % perr), "featureMaxError": float("%.3g" % feat_err),
                         "poseScale": float(pscale), "featureScales": [float(feats["left"][1]), float(feats["right"][1])]},
        "pcaExplainedVariance": explained,
        "build": cfg.as_json(),
        "floorRule": spec.floor,
        "cleaning": [{"trial": t.trial, "tposeDropped": t.tpose_dropped, "floorY": _r(t.floor, 4),
                      "broken": [b.as_json() for b in t.broken], "droppedClips": t.dropped} for t in trials],
        "rejected": [{"trial": t.trial, "correlation": _r(t.correlation, 4), "reason": t.reason}
                     for t in trials if not t.kept],
        "missing": spec.missing,
        **({"ladder": ladder_meta(clips, heights_of(subjects), cfg.sample_rate)} if spec.scene == "ladder" else {}),
        # The CONT section (docs/motiondb-format.md): its layout version, its bits, and the thresholds of
        # each skeleton that labelled it.
        "contacts": {"version": CONTACT_VERSION, "points": CONTACT_POINTS,
                     "thresholds": {t.skeleton: t.contact_thresholds.as_json() for t in kept}},
    }
    sections = [
        mdb.utf8("META", mdb.meta_json(meta)),
        mdb.f32("NORM", np.concatenate(norm)),
        mdb.i16q("FTLH", feats["left"][0], feats["left"][1]),
        mdb.i16q("FTRH", feats["right"][0], feats["right"][1]),
        mdb.f32("PCAB", np.concatenate(pcab)),
        mdb.f32("PCLH", proj["left"]),
        mdb.f32("PCRH", proj["right"]),
        mdb.i32("WIND", np.concatenate(wind)),
        mdb.f32("WAUG", np.concatenate(waug)),
        mdb.i16q("POSE", pq, pscale),
        mdb.f32("HEAD", head),
        mdb.i32("CONT", np.concatenate(conts)),
    ]
    return Built(mdb.encode(sections), meta, len(kept), len(clips), frames, n)
