"""Bad input: a clear message naming file and line, a non-zero exit, and nothing written."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from ingest.cli import main

from .conftest import make_source

CATALOGUE = """{"sources": {"cmu": {"dirs": ["cmu/bvh"], "licence": "test", "attribution": "test"}},
 "activities": {"boxing": {"source": "cmu", "trials": ["02_05", "02_06"]}}}"""


def corrupt(tiny: str, kind: str) -> tuple[str, int | None]:
    """Return (bad text, the 1-based line the message must name)."""
    lines = tiny.split("\n")
    first = next(i for i, l in enumerate(lines) if l.startswith("Frame Time")) + 1  # 0-based first motion line
    if kind == "truncated":
        return "\n".join(lines[:first + 20]) + "\n", first + 20
    if kind == "channels":
        parts = lines[first + 5].split()
        lines[first + 5] = " ".join(parts[:-1])
        return "\n".join(lines), first + 6
    if kind == "nonnumeric":
        parts = lines[first + 7].split(); parts[10] = "1.2.3"
        lines[first + 7] = " ".join(parts)
        return "\n".join(lines), first + 8
    if kind == "nan":
        parts = lines[first + 9].split(); parts[4] = "nan"
        lines[first + 9] = " ".join(parts)
        return "\n".join(lines), first + 10
    if kind == "zero":
        fr = first - 2
        lines[fr] = "Frames: 0"
        return "\n".join(lines[:first]) + "\n", fr + 1
    if kind == "unmapped":
        return tiny.replace("LeftForeArm", "LeftElbowThing"), 2  # the ROOT line
    if kind == "hierarchy":
        cut = next(i for i, l in enumerate(lines) if "JOINT LeftArm" in l)
        return "\n".join(lines[:cut]) + "\n", None
    raise ValueError(kind)


@pytest.mark.parametrize("kind,pattern", [
    ("truncated", r"truncated: 'Frames: 61' but 20 motion lines"),
    ("channels", r"motion line has 95 values, the hierarchy declares 96 channels"),
    ("nonnumeric", r"not a number: '1\.2\.3'"),
    ("nan", r"non-finite value"),
    ("zero", r"zero frames"),
    ("unmapped", r"unmapped skeleton"),
    ("hierarchy", r"truncated"),
])
def test_bad_input_reports_file_and_line_and_leaves_nothing(tmp_path: Path, tiny_bvh, capsys, kind, pattern):
    text, line = corrupt(tiny_bvh, kind)
    src = make_source(tmp_path / "src", {"cmu/bvh/02_05.bvh": tiny_bvh, "cmu/bvh/02_06.bvh": text})
    cat = tmp_path / "cat.json"
    cat.write_text(CATALOGUE)
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("unrelated")
    rc = main(["--source", str(src), "--out", str(out), "--catalogue", str(cat)])
    err = capsys.readouterr().err
    assert rc != 0
    assert re.search(pattern, err), err
    bad = str(src / "cmu/bvh/02_06.bvh")
    where = f"{bad}:{line}:" if line is not None else bad
    assert where in err, err
    # Nothing written, not even the good trial's database, and no temporary files.
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_good_input_builds(tmp_path: Path, tiny_bvh):
    src = make_source(tmp_path / "src", {"cmu/bvh/02_05.bvh": tiny_bvh})
    cat = tmp_path / "cat.json"
    cat.write_text(CATALOGUE)
    out = tmp_path / "out"
    assert main(["--source", str(src), "--out", str(out), "--catalogue", str(cat)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["boxing.cmdb", "index.json"]
