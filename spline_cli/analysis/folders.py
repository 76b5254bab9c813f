"""Golden checks over whole folders (issue 11): ``spline-cli diff EXPECTED/ ACTUAL/``.

Every file in either folder, recursively, is compared with the file of the
same relative path in the other, in one process and in sorted order:

- a file in EXPECTED only is *missing*, a file in ACTUAL only is *extra*;
- files with the same bytes are equal (nothing is parsed);
- otherwise ``.csv``, ``.json`` and ``.svg`` files (any case) are compared by
  value, as ``diff FILE FILE`` compares them (spline_cli.analysis.diff), and
  a file that cannot be read as a spline-cli output counts as differing,
  with the reason; any other file differs, compared byte for byte.

Names starting with a dot (``.git``, editors' swap files, convert's own
temporary ``.NAME.*.tmp`` files) are left out on both sides, and so are
special files; links to files are followed, links to folders are not.

    for outcome in diff_folders(expected, actual, ...):   # FileOutcome, one per file
        summary.add(outcome)                               # FolderSummary
    summary.line()   # "3 of 409 files differ, 1 missing, 0 extra"
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from spline_cli.analysis.diff import DEFAULT_LISTED, compare_data, diff_files, report_lines
from spline_cli.common.errors import DataError
from spline_cli.readers.sources import OUTPUT_EXTENSIONS

#: Bytes read at a time to compare two files byte for byte.
CHUNK_BYTES = 1 << 20
#: Files up to this size are read whole and compared in memory; larger
#: ones a chunk (a CSV block) at a time.
SMALL_BYTES = 1 << 20


@dataclass
class FileOutcome:
    """One relative path: ``status`` is equal, differ, missing or extra;
    ``lines`` what the report says about it (nothing when equal)."""

    relative: str
    status: str
    lines: list[str]


@dataclass
class FolderSummary:
    """The counts of a folder comparison: ``files`` present in both folders,
    ``differing`` of them, ``missing`` (EXPECTED only) and ``extra`` (ACTUAL only)."""

    files: int = 0
    differing: int = 0
    missing: int = 0
    extra: int = 0

    def add(self, outcome: FileOutcome) -> None:
        if outcome.status in ("equal", "differ"):
            self.files += 1
        if outcome.status == "differ":
            self.differing += 1
        elif outcome.status == "missing":
            self.missing += 1
        elif outcome.status == "extra":
            self.extra += 1

    @property
    def equal(self) -> bool:
        return not (self.differing or self.missing or self.extra)

    def line(self) -> str:
        """``3 of 409 files differ, 1 missing, 0 extra``: always these words."""
        noun = "file differs" if self.files == 1 else "files differ"
        return f"{self.differing} of {self.files} {noun}, {self.missing} missing, {self.extra} extra"


def folder_files(root: str) -> dict[str, str]:
    """The regular files under ``root``, recursively: relative path -> path,
    in sorted order, names starting with a dot left out."""
    found: dict[str, str] = {}
    pending = [""]
    while pending:
        relative = pending.pop()
        folder = os.path.join(root, relative) if relative else root
        try:
            with os.scandir(folder) as entries:
                listed = sorted(entries, key=lambda entry: entry.name)
        except OSError as error:
            raise DataError(f"cannot read folder {folder}: {error.strerror or error}") from None
        for entry in listed:
            if entry.name.startswith("."):
                continue
            path = os.path.join(relative, entry.name) if relative else entry.name
            try:
                if entry.is_dir(follow_symlinks=False):
                    pending.append(path)
                elif entry.is_file():
                    found[path] = os.path.join(root, path)
            except OSError:  # vanished, or a link we may not stat: not a file to compare
                continue
    return dict(sorted(found.items()))


def diff_folders(expected_root: str, actual_root: str, rtol: float = 0.0, atol: float = 0.0,
                 listed: int | None = DEFAULT_LISTED, attributes: bool = True) -> Iterator[FileOutcome]:
    """One FileOutcome per relative path in either folder, in sorted order."""
    expected, actual = folder_files(expected_root), folder_files(actual_root)
    for relative in sorted(expected.keys() | actual.keys()):
        if relative not in actual:
            yield FileOutcome(relative, "missing", [f"missing from {_shown(actual_root)}: {relative}"])
        elif relative not in expected:
            yield FileOutcome(relative, "extra", [f"extra in {_shown(actual_root)}: {relative}"])
        else:
            yield _compare_file(relative, expected[relative], actual[relative], rtol, atol, listed, attributes)


def _shown(root: str) -> str:
    """A folder as the report names it: with its trailing slash."""
    return root if root.endswith(os.sep) else root + os.sep


def _compare_file(relative: str, expected: str, actual: str, rtol: float, atol: float, listed: int | None,
                  attributes: bool) -> FileOutcome:
    fmt = OUTPUT_EXTENSIONS.get(os.path.splitext(relative)[1].lower())
    try:
        small = _small_files(expected, actual)
        if small is not None:  # each read once, compared in memory
            if small[0] == small[1]:
                return FileOutcome(relative, "equal", [])
            if fmt is not None:
                comparison = compare_data(small[0], small[1], [expected, actual], fmt, rtol, atol, listed, attributes)
        elif _same_bytes(expected, actual):
            return FileOutcome(relative, "equal", [])
        elif fmt is not None:
            _, _, comparison = diff_files(expected, actual, rtol, atol, fmt, listed, attributes)
        if fmt is None:
            byte, line = _first_difference(expected, actual)
            return FileOutcome(relative, "differ", [
                f"{expected} and {actual} differ byte for byte from byte {byte}, line {line}"
                " (not a .csv, .json or .svg file: not compared by value)"])
    except DataError as error:
        return FileOutcome(relative, "differ", [f"{expected} and {actual} cannot be compared: {error}"])
    if comparison.equal:
        return FileOutcome(relative, "equal", [])
    return FileOutcome(relative, "differ", report_lines(comparison, expected, actual))


def _small_files(expected: str, actual: str) -> tuple[bytes, bytes] | None:
    """Both files' bytes when both are at most SMALL_BYTES, else None."""
    try:
        if os.path.getsize(expected) > SMALL_BYTES or os.path.getsize(actual) > SMALL_BYTES:
            return None
        with open(expected, "rb") as left, open(actual, "rb") as right:
            return left.read(), right.read()
    except OSError as error:
        raise DataError(f"cannot read input: {error.strerror or error}", source=error.filename) from None


def _same_bytes(expected: str, actual: str) -> bool:
    """Whether two files hold the same bytes (sizes first, then a chunk at a time)."""
    try:
        if os.path.getsize(expected) != os.path.getsize(actual):
            return False
        with open(expected, "rb") as left, open(actual, "rb") as right:
            while True:
                chunk = left.read(CHUNK_BYTES)
                if chunk != right.read(CHUNK_BYTES):
                    return False
                if not chunk:
                    return True
    except OSError as error:
        raise DataError(f"cannot read input: {error.strerror or error}", source=error.filename) from None


def _first_difference(expected: str, actual: str) -> tuple[int, int]:
    """The first differing byte (from 1; past the end of the shorter file)
    and its line (from 1)."""
    offset, line = 0, 1
    try:
        with open(expected, "rb") as left, open(actual, "rb") as right:
            while True:
                ours, theirs = left.read(CHUNK_BYTES), right.read(CHUNK_BYTES)
                if ours != theirs:
                    shared = min(len(ours), len(theirs))
                    unequal = np.flatnonzero(np.frombuffer(ours, np.uint8, shared)
                                             != np.frombuffer(theirs, np.uint8, shared))
                    at = int(unequal[0]) if len(unequal) else shared
                    return offset + at + 1, line + ours.count(b"\n", 0, at)
                offset += len(ours)
                line += ours.count(b"\n")
    except OSError as error:
        raise DataError(f"cannot read input: {error.strerror or error}", source=error.filename) from None
