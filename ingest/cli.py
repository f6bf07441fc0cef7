"""`npm run ingest` (python -m ingest): rebuild every shipped database, or check the committed ones.

    python -m ingest                      # rebuild public/motiondb/ from ../shared/mocap
    python -m ingest --check              # exit 1 (naming the files) if public/motiondb/ is stale
    python -m ingest --source DIR --out DIR --feature-frame headYaw --stride 5 --pca-dims 12
    python -m ingest --vectors            # regenerate tests/vectors/ (same as python -m ingest.vectors)
"""
from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

from . import motiondb as mdb
from .build import Trial, assemble, process_trial, subject_heights
from .contacts import summary as contact_summary
from .config import CATALOGUE, BuildConfig, DbSpec, load_catalogue, plan
from .errors import IngestError
from .skeleton import load_tables

REPO = Path(__file__).resolve().parent.parent
DEFAULT_SOURCE = (REPO / ".." / "shared" / "mocap").resolve()
DEFAULT_OUT = REPO / "public" / "motiondb"
INDEX = "index.json"

BN_LICENCE_FILE = "LICENSE-bandai-namco.md"
BN_LICENCE_TEXT = """# Bandai-Namco style databases: licence

The style databases in this folder whose `index.json` entry has `"sources": ["bandai-namco-1"]`
(`walk-*.cmdb` and `run-*.cmdb`) are derived from the **Bandai Namco Research Motiondataset-1**
(https://github.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset) and are licensed,
like the data they are made from, under the
**Creative Commons Attribution-NonCommercial 4.0 International licence (CC BY-NC 4.0)**,
https://creativecommons.org/licenses/by-nc/4.0/ .

- **Non-commercial use only.** Do not use these files, or anything derived from them, for
  commercial purposes.
- **Attribution.** Kobayashi, Liao, Inoue, Yojima, Takahashi. "Motion Capture Dataset for Practical
  Use of AI-based Motion Editing and Stylization". arXiv:2306.08861, 2023.
  Data: Bandai Namco Research Inc.
- **Changes made.** The BVH clips were resampled from 30 Hz to 90 Hz, mapped onto a 21-joint
  skeleton, converted to head-relative joint positions in metres, windowed and featurised
  (see `docs/ingest.md`).

The CMU databases (`boxing.cmdb`, `basketball.cmdb`, `climbing.cmdb`, `running.cmdb`) are not covered by this file:
the data used in them was obtained from mocap.cs.cmu.edu. The database was created with funding from
NSF EIA-0196217.
"""


def _fmt_broken(t: Trial) -> str:
    if not t.broken:
        return "none"
    parts = []
    for b in t.broken:
        if b.kind == "jump":
            parts.append(f"jump {b.start}|{b.end} ({b.speed:.0f} m/s)")
        else:
            parts.append(f"{b.kind} {b.start}-{b.end} ({b.end - b.start + 1})")
    return ", ".join(parts)


def progress_line(t: Trial) -> str:
    state = "kept" if t.kept else "REJECTED"
    extra = f"  dropped {len(t.dropped)} short clip(s)" if t.dropped else ""
    return (f"  {t.trial:<28} src {t.source_frames:>5}  kept {t.kept_source_frames:>5}  clips {len(t.clips)}"
            f"  r={t.correlation:.3f} {state:<8}  broken: {_fmt_broken(t)}{extra}")


def contact_line(c) -> str:
    """A clip's foot contacts: steps (contact runs) and the share of frames planted, per foot point."""
    s = contact_summary(c.contacts)
    parts = [f"{k} {v['steps']} steps {100 * v['fraction']:.0f}%" for k, v in s.items()]
    return f"    contacts {c.name:<24} " + ", ".join(parts)


def build_all(source: Path, out: Path, cfg: BuildConfig, catalogue_path: Path = CATALOGUE,
              only: list[str] | None = None, log=print) -> dict:
    """Build every database into `out`. All trials are read and built in memory first, so bad input
    stops the run before any file is written; each file is then written atomically."""
    t0 = time.perf_counter()
    catalogue = load_catalogue(catalogue_path)
    specs = plan(source, catalogue)
    if only:
        specs = [s for s in specs if s.name in only]
    tables = load_tables()
    log(f"ingest: source {source}")
    results: list[tuple[DbSpec, list[Trial]]] = []
    for spec in specs:
        if not spec.trials:
            log(f"{spec.name}: no trials present ({len(spec.missing)} missing), nothing to build")
            results.append((spec, []))
            continue
        floor = "" if spec.floor == "median" else f", floor from the frames a foot stands on it ({spec.floor}, ingest/floor.py)"
        log(f"{spec.name}: {len(spec.trials)} trial(s), {len(spec.missing)} missing{floor}")
        trials = []
        for trial, path in spec.trials:
            try:
                rel = path.relative_to(source).as_posix()
            except ValueError:
                rel = path.name
            t = process_trial(path, trial, cfg, tables, rel, spec.contact, spec.floor)
            trials.append(t)
            log(progress_line(t))
            for c in t.clips:
                log(contact_line(c))
        results.append((spec, trials))
    heights = subject_heights([t for _, trials in results for t in trials])
    built = []
    for spec, trials in results:
        if not any(t.kept for t in trials):
            continue
        built.append((spec, trials, assemble(spec, trials, cfg, heights)))

    index = {"version": 1, "databases": [], "missing": {}, "rejected": [], "broken": []}
    for spec, trials in results:
        if spec.missing:
            index["missing"][spec.name] = spec.missing
        for t in trials:
            if not t.kept:
                index["rejected"].append({"database": spec.name, "trial": t.trial,
                                          "correlation": round(t.correlation, 4), "reason": t.reason})
            for d in t.dropped:
                index["rejected"].append({"database": spec.name, **d, "correlation": round(t.correlation, 4)})
            if t.broken:
                index["broken"].append({"database": spec.name, "trial": t.trial,
                                        "frames": t.broken_frames, "ranges": [b.as_json() for b in t.broken]})
    out.mkdir(parents=True, exist_ok=True)
    for spec, trials, b in built:
        mdb.write_atomic(out / f"{spec.name}.cmdb", b.data)
        entry = {"name": spec.name, "file": f"{spec.name}.cmdb", "kind": spec.kind, "activity": spec.activity,
                 "style": spec.style, "subjects": len(b.meta["subjects"]), "trials": b.trials, "clips": b.clips,
                 "frames": b.frames, "windows": b.windows, "bytes": len(b.data),
                 "sha256": hashlib.sha256(b.data).hexdigest(), "sources": [spec.source], "licence": spec.licence,
                 "attribution": spec.attribution}
        if spec.source == "bandai-namco-1":
            entry["licenceFile"] = BN_LICENCE_FILE
        lad = b.meta.get("ladder")
        if lad is not None and "spacing" in lad:
            entry["ladder"] = {k: v for k, v in lad.items() if k not in ("clips", "skipped")}
        index["databases"].append(entry)
    # Databases left over from an earlier build (a style that is gone, say) would not be in the index.
    names = {f"{s.name}.cmdb" for s, _, _ in built}
    if not only:
        for p in sorted(out.glob("*.cmdb")):
            if p.name not in names:
                p.unlink()
        if any(s.source == "bandai-namco-1" for s, _, _ in built):
            mdb.write_atomic(out / BN_LICENCE_FILE, BN_LICENCE_TEXT.encode("utf-8"))
        mdb.write_atomic(out / INDEX, (json.dumps(index, indent=2, ensure_ascii=False) + "\n").encode("utf-8"))
    elapsed = time.perf_counter() - t0

    log("")
    log(f"{'database':<24} {'trials':>6} {'clips':>6} {'frames':>7} {'windows':>8} {'bytes':>10}")
    for spec, trials, b in built:
        log(f"{spec.name:<24} {b.trials:>6} {b.clips:>6} {b.frames:>7} {b.windows:>8} {len(b.data):>10}")
    tot = sum(len(b.data) for _, _, b in built)
    log(f"{'total':<24} {sum(b.trials for *_, b in built):>6} {sum(b.clips for *_, b in built):>6} "
        f"{sum(b.frames for *_, b in built):>7} {sum(b.windows for *_, b in built):>8} {tot:>10}")
    for name, trials in index["missing"].items():
        log(f"missing {name}: {len(trials)} trial(s) not present: {' '.join(trials)}")
    for r in index["rejected"]:
        log(f"rejected {r['database']}/{r['trial']}: {r['reason']}")
    for spec, trials, b in built:
        lad = b.meta.get("ladder")
        if lad is None:
            continue
        if "spacing" in lad:
            log(f"ladder {spec.name}: rungs every {lad['spacing']:.3f} m from {lad['firstRung']:.3f} m, base "
                f"{lad['distance']:.3f} m ahead, lean {lad['lean']:.3f} m/m, width {lad['width']:.3f} m "
                f"({len(lad['clips'])} clip(s))")
        for sk in lad["skipped"]:
            log(f"ladder {spec.name}: clip {sk['name']} not used: {sk['reason']}")
    log(f"rebuild time {elapsed:.1f} s")
    return {"index": index, "built": built, "elapsed": elapsed}


def compare_dirs(fresh: Path, out: Path) -> list[str]:
    """Every way `out` differs from the freshly built `fresh`, one message per file."""
    built = {p.name: p.read_bytes() for p in Path(fresh).iterdir() if p.is_file()}
    bad = []
    for name in sorted(built):
        p = out / name
        if not p.is_file():
            bad.append(f"{p}: missing (the source produces it)")
        elif p.read_bytes() != built[name]:
            bad.append(f"{p}: differs from what the source produces")
    for p in sorted(out.glob("*.cmdb")):
        if p.name not in built:
            bad.append(f"{p}: not produced by the source (stale)")
    return bad


def check(source: Path, out: Path, cfg: BuildConfig, catalogue_path: Path) -> int:
    """Build into a temporary folder and compare bytes with `out`; 1 (naming the files) if stale."""
    with tempfile.TemporaryDirectory(prefix="cmdb-check-") as tmp:
        build_all(source, Path(tmp), cfg, catalogue_path, log=lambda *a: None)
        bad = compare_dirs(Path(tmp), out)
        n = sum(1 for p in Path(tmp).iterdir() if p.is_file())
    for b in bad:
        print(f"ingest --check: {b}", file=sys.stderr)
    if bad:
        print("ingest --check: FAILED — run `npm run ingest` and commit public/motiondb/", file=sys.stderr)
        return 1
    print(f"ingest --check: OK, {n} files in {out} match the source")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ingest", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--source", type=Path, default=DEFAULT_SOURCE, help="mocap folder (default ../shared/mocap)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder (default public/motiondb)")
    ap.add_argument("--catalogue", type=Path, default=CATALOGUE, help="activities/styles catalogue JSON")
    ap.add_argument("--check", action="store_true", help="compare the committed databases with a fresh build")
    ap.add_argument("--vectors", action="store_true", help="regenerate tests/vectors/ and exit")
    ap.add_argument("--only", nargs="*", help="build only these databases (no index.json is written)")
    ap.add_argument("--feature-frame", choices=["head", "headYaw"], default=BuildConfig.feature_frame)
    ap.add_argument("--stride", type=int, default=BuildConfig.stride_frames)
    ap.add_argument("--pca-dims", type=int, default=BuildConfig.pca_dims)
    a = ap.parse_args(argv)
    try:
        if a.vectors:
            from .vectors import main as vectors_main
            return vectors_main([])
        cfg = BuildConfig(feature_frame=a.feature_frame, stride_frames=a.stride, pca_dims=a.pca_dims)
        source = a.source.resolve()
        if not source.is_dir():
            raise IngestError("source folder not found", str(source))
        if a.check:
            return check(source, a.out.resolve(), cfg, a.catalogue)
        build_all(source, a.out.resolve(), cfg, a.catalogue, a.only)
        return 0
    except IngestError as e:
        print(f"ingest: error: {e}", file=sys.stderr)
        print("ingest: nothing was written", file=sys.stderr)
        return 2
