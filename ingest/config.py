"""Build settings (recorded in every database's META) and the activities/styles catalogue."""
from __future__ import annotations

import json
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .errors import IngestError
from .floor import FLOOR_RULES

CATALOGUE = Path(__file__).parent / "activities.json"


@dataclass(frozen=True)
class BuildConfig:
    sample_rate: float = 90.0
    # 5 frames = 55.6 ms, the nearest to the paper's 50 ms that keeps basketball (the largest CMU
    # database: ~9,500 frames and three speed factors) under the 4 MiB budget; 4 would be ~4.6 MiB.
    stride_frames: int = 5
    # Hands in the head's yaw frame: the evaluation measured 8.27 against 8.96 cm cross-trial and 11.43
    # against 11.84 cm cross-subject over "head" (world axes, the paper's choice); docs/evaluation.md.
    feature_frame: str = "headYaw"  # or "head"
    pca_dims: int = 12
    # Speed factors: ±50% (the paper's range) and the captured speed.
    augmentation: tuple[float, ...] = (0.5, 1.0, 1.5)
    group_weights: tuple[float, float, float] = (1.0, 1.0, 1.0)
    correlation_threshold: float = 0.1
    max_speed: float = 30.0  # m/s; a fast punch or throw peaks near 10–15 m/s at the hand
    frozen_min_repeats: int = 3  # exact repeats of the previous frame that make a frozen run

    def __post_init__(self) -> None:
        if self.feature_frame not in ("head", "headYaw"):
            raise IngestError(f"featureFrame must be 'head' or 'headYaw', not {self.feature_frame!r}")
        if self.stride_frames < 1 or self.pca_dims < 1 or self.pca_dims > 81:
            raise IngestError("strideFrames must be ≥ 1 and pcaDims in 1..81")

    def as_json(self) -> dict:
        d = asdict(self)
        return {"sampleRate": d["sample_rate"], "strideFrames": d["stride_frames"],
                "featureFrame": d["feature_frame"], "pcaDims": d["pca_dims"],
                "augmentation": list(d["augmentation"]), "groupWeights": list(d["group_weights"]),
                "correlationThreshold": d["correlation_threshold"], "maxSpeedMs": d["max_speed"],
                "frozenMinRepeats": d["frozen_min_repeats"]}


@dataclass
class DbSpec:
    """One database to build: what it is, where its trials are, which of them are missing."""
    name: str
    kind: str  # "activity" or "style"
    activity: str
    style: str | None
    source: str
    licence: str
    attribution: str
    trials: list[tuple[str, Path]] = field(default_factory=list)  # (trial, file), sorted by trial
    missing: list[str] = field(default_factory=list)
    # META.mirrorWindows: the engine adds a left–right mirrored copy of every window at load (derived from
    # the stored sections, docs/motiondb-format.md). Off where the motion is handed: a boxer's stance.
    mirror_windows: bool = True
    # Speed factors for this database instead of BuildConfig.augmentation (activities.json "augmentation").
    augmentation: tuple[float, ...] | None = None
    # Foot-contact thresholds that replace the skeleton table's (activities.json "contact"; contacts.py).
    contact: dict | None = None
    # How the floor is found in each trial (ingest/floor.py; activities.json "floor"): "floorFrames" where
    # the feet spend much of the trial off the floor (climbing a ladder).
    floor: str = "median"
    # A prop the motion was captured on, measured from the motion and recorded in META and index.json
    # (activities.json "scene"): "ladder" (ingest/ladder.py) or None.
    scene: str | None = None


_STYLE_FILE = re.compile(r"^(?P<prefix>.+?)_(?P<motion>[^_]+)_(?P<style>[^_]+)_(?P<take>\d+)\.bvh$")


def load_catalogue(path: Path = CATALOGUE) -> dict:
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as e:
        raise IngestError(f"cannot read the catalogue: {e}", str(path)) from None


def _augmentation(value, activity: str) -> tuple[float, ...] | None:
    if value is None:
        return None
    if not isinstance(value, list) or not value or not all(isinstance(a, (int, float)) and a > 0 for a in value):
        raise IngestError(f"activities.{activity}.augmentation must be a non-empty list of positive speed factors, not {value!r}")
    return tuple(float(a) for a in value)


def _floor(value, activity: str) -> str:
    if value not in FLOOR_RULES:
        raise IngestError(f"activities.{activity}.floor must be one of {list(FLOOR_RULES)}, not {value!r}")
    return value


def _scene(value, activity: str) -> str | None:
    if value not in (None, "ladder"):
        raise IngestError(f"activities.{activity}.scene must be \"ladder\" or absent, not {value!r}")
    return value


def plan(source_root: Path, catalogue: dict) -> list[DbSpec]:
    """Resolve the catalogue against the files present under `source_root`. Activities with no
    trial present produce no database (their trials are listed as missing); styles are discovered
    from the file names, so every style present gets a database."""
    specs: list[DbSpec] = []
    sources = catalogue["sources"]
    for activity in sorted(catalogue["activities"]):
        entry = catalogue["activities"][activity]
        src = sources[entry["source"]]
        spec = DbSpec(activity, "activity", activity, None, entry["source"], src["licence"], src["attribution"],
                      mirror_windows=bool(entry.get("mirrorWindows", True)),
                      augmentation=_augmentation(entry.get("augmentation"), activity),
                      contact=entry.get("contact"),
                      floor=_floor(entry.get("floor", "median"), activity),
                      scene=_scene(entry.get("scene"), activity))
        for trial in sorted(set(entry["trials"])):
            found = next((source_root / d / f"{trial}.bvh" for d in src["dirs"]
                          if (source_root / d / f"{trial}.bvh").is_file()), None)
            if found is None:
                spec.missing.append(trial)
            else:
                spec.trials.append((trial, found))
        specs.append(spec)
    st = catalogue.get("styles")
    if st:
        src = sources[st["source"]]
        by_name: dict[str, DbSpec] = {}
        for d in src["dirs"]:
            folder = source_root / d
            if not folder.is_dir():
                continue
            for p in sorted(folder.iterdir()):
                m = _STYLE_FILE.match(p.name)
                if not m or m["motion"] not in st["motions"]:
                    continue
                name = f"{m['motion']}-{m['style']}"
                spec = by_name.setdefault(name, DbSpec(name, "style", m["motion"], m["style"], st["source"],
                                                       src["licence"], src["attribution"]))
                spec.trials.append((p.stem, p))
        for name in sorted(by_name):
            by_name[name].trials.sort()
            specs.append(by_name[name])
    return specs
