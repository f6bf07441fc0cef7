"""The one error type the ingest raises for bad input, so the CLI can report it cleanly."""
from __future__ import annotations


class IngestError(Exception):
    """Bad input: names the file and, where it applies, the 1-based line number."""

    def __init__(self, message: str, path: str | None = None, line: int | None = None) -> None:
        self.path = path
        self.line = line
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        super().__init__(where + message)


class CoincidentJointsError(IngestError):
    """Two canonical joints sit at one point over a whole clip: a mapping table that names a zero-length
    bone's end for a joint (CMU's LowerBack for `spine`), so the skeleton has fewer points than names."""

    def __init__(self, joints: tuple[str, str], sources: tuple[str, str], clip: str, table: str,
                 distance: float, path: str | None = None) -> None:
        self.joints = joints
        self.sources = sources
        self.clip = clip
        self.table = table
        self.distance = distance
        super().__init__(
            f"canonical joints {joints[0]} and {joints[1]} coincide over the whole of clip {clip} "
            f"(at most {distance * 1000:.3f} mm apart): table {table} maps them to {sources[0]} and {sources[1]}; "
            f"map one of them to a joint with a bone of its own, or, if the anatomy really is so, "
            f"declare them in the table's \"coincident\"", path)
