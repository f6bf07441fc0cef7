"""Shared fixtures. Real-file tests use one session-scoped build of every database (about 1 s)."""
from __future__ import annotations

import io
import os
from contextlib import redirect_stdout
from pathlib import Path

import pytest

from ingest.cli import DEFAULT_SOURCE, build_all
from ingest.config import BuildConfig

REPO = Path(__file__).resolve().parents[2]
VECTORS = REPO / "tests" / "vectors"
# COOLMOVES_MOCAP points the real-file tests elsewhere (or nowhere, to see them skip).
MOCAP = Path(os.environ.get("COOLMOVES_MOCAP", DEFAULT_SOURCE))
HAVE_MOCAP = (MOCAP / "cmu" / "bvh").is_dir()
needs_mocap = pytest.mark.skipif(not HAVE_MOCAP, reason=f"real mocap files not found at {MOCAP} (../shared/mocap)")


@pytest.fixture(scope="session")
def real_build(tmp_path_factory):
    """Every shipped database, built once from the real files: (result, out dir, printed log)."""
    if not HAVE_MOCAP:
        pytest.skip(f"real mocap files not found at {MOCAP}")
    out = tmp_path_factory.mktemp("motiondb")
    buf = io.StringIO()
    with redirect_stdout(buf):
        res = build_all(MOCAP, out, BuildConfig())
    return res, out, buf.getvalue()


@pytest.fixture
def tiny_bvh() -> str:
    return (VECTORS / "tiny.bvh").read_text()


def make_source(root: Path, files: dict[str, str]) -> Path:
    """A source folder laid out like ../shared/mocap, holding the given relative files."""
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, newline="")
    return root
