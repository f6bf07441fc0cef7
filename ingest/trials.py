"""`python -m ingest.trials DIR --out FILE.cmdb`: a folder of BVH trials → one database of their clips.

Used by the evaluation (`npm run eval -- --trials DIR`) to replay trials from outside the shipped
databases as held-out users. Every `*.bvh` in DIR (not recursive) goes through the ingest's own
pipeline (`build.process_trial`: parse, skeleton mapping, T-pose drop, cleaning, 90 Hz resampling,
floor) and the clips are written with `build.assemble`, so the poses and the head track are exactly
what a shipped database would hold. The trial name is the file stem (`06_02.bvh` → `06_02`).

A held-out user is evaluated on whatever they do, so the hand–foot correlation filter is not applied
unless `--filter` is given (the correlation is still computed and stored in each clip's META).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import motiondb as mdb
from .build import assemble, process_trial
from .cli import progress_line
from .config import BuildConfig, DbSpec
from .errors import IngestError
from .skeleton import load_tables


def convert(folder: Path, out: Path, cfg: BuildConfig, apply_filter: bool = False, log=print) -> dict:
    files = sorted(p for p in Path(folder).iterdir() if p.is_file() and p.suffix.lower() == ".bvh")
    if not files:
        raise IngestError("no .bvh files", str(folder))
    spec = DbSpec(name=out.stem, kind="activity", activity="trials", style=None, source="trials",
                  licence="as the source BVH files", attribution=f"converted from {folder}", mirror_windows=False)  # replayed, never searched
    tables = load_tables()
    trials = []
    for p in files:
        t = process_trial(p, p.stem, cfg, tables)
        if not apply_filter and t.clips:
            t.kept, t.reason = True, ""
        trials.append(t)
        log(progress_line(t))
    if not any(t.kept for t in trials):
        raise IngestError("no trial left to write (all rejected or too short)", str(folder))
    built = assemble(spec, trials, cfg)
    mdb.write_atomic(out, built.data)
    log(f"ingest.trials: {built.trials} trial(s), {built.clips} clip(s), {built.frames} frames → {out}")
    return built.meta


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ingest.trials", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", type=Path, help="folder of .bvh trials")
    ap.add_argument("--out", type=Path, required=True, help="the .cmdb file to write")
    ap.add_argument("--filter", action="store_true", help="apply the hand-foot correlation filter")
    ap.add_argument("--feature-frame", choices=["head", "headYaw"], default=BuildConfig.feature_frame)
    ap.add_argument("--stride", type=int, default=BuildConfig.stride_frames)
    a = ap.parse_args(argv)
    try:
        if not a.dir.is_dir():
            raise IngestError("not a folder", str(a.dir))
        convert(a.dir, a.out.resolve(), BuildConfig(feature_frame=a.feature_frame, stride_frames=a.stride), a.filter)
        return 0
    except IngestError as e:
        print(f"ingest.trials: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
