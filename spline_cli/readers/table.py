"""Tables in: CSV, TSV, semicolon or whitespace separated control points
(docs/reference.md section 5) into ControlCurves.

The first row decides the dialect (delimiter) and whether there is a header
naming the columns (x, y, z, the tangents dx, dy, dz, a curve id column
``curve`` or ``id``); blank lines separate curves when there is no id
column.  Input is fed in blocks of whole lines, so that a table of any size
reads in flat memory: blocks of plain numeric rows go through numpy's C
parser (``np.loadtxt``), anything else, and any block numpy rejects, line by
line, which is also where exact error locations (line and column) come from.
"""

from __future__ import annotations

import io
import math
import re
import warnings
from collections.abc import Iterable, Iterator
from typing import Any, BinaryIO

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.common.names import COORDINATE_NAMES
from spline_cli.model.control import ControlCurve, PointLines
from spline_cli.readers.sources import decode_block, drop_byte_order_mark
from spline_cli.readers.store import PointStore

TANGENT_NAMES = ("dx", "dy", "dz")
ID_NAMES = ("curve", "id")
HEADER_NAMES = {*COORDINATE_NAMES, *TANGENT_NAMES, *ID_NAMES}
DECIMAL_COMMA = re.compile(r"[+-]?(\d+,\d*|,\d+)([eE][+-]?\d+)?")
#: First block small (the header and dialect are found line by line), then large.
FIRST_BLOCK_BYTES = 1 << 16
BLOCK_BYTES = 1 << 22
#: Bytes that plain numeric rows are made of; a block of only these may take
#: numpy's C parser.
_NUMERIC_BYTES = b"0123456789eE+-. \t\r\n,;"
_SPACES_LINE = re.compile(rb"(?:^|\n)[ \t]*\r?\n")


def parse_number(field: str, line: int, column: int) -> float:
    """A finite float from one field, or a DataError at line:column."""
    try:
        if "_" in field or not field.isascii():
            raise ValueError  # float() takes 1_000 and Arabic-Indic digits; a data file must not
        value = float(field)
    except ValueError:
        shown = field if len(field) <= 40 else field[:37] + "..."
        if not field:
            raise DataError("empty value", line=line, column=column) from None
        raise DataError(f"not a number: {shown!r}", line=line, column=column) from None
    if not math.isfinite(value):
        word = field.strip().lower().lstrip("+-")
        if word in ("nan", "inf", "infinity"):
            raise DataError(f"not a finite number: {field!r}", line=line, column=column)
        raise DataError(f"number out of range for double precision: {field!r}", line=line, column=column)
    return value


def parse_csv(text: str, hermite: bool = False) -> list[ControlCurve]:
    """The curves of CSV-like text already in memory."""
    return parse_csv_blocks(blocks_of(text.encode("utf-8")), hermite)


def parse_csv_blocks(blocks: Iterable[bytes], hermite: bool = False) -> list[ControlCurve]:
    """The curves of CSV-like input given as blocks of whole lines."""
    parser = CsvParser(hermite)
    for raw in blocks:
        parser.feed(raw)
    return parser.finish()


def iter_blocks(stream: BinaryIO, first: bytes = b"") -> Iterator[bytes]:
    """Blocks of whole lines from a binary stream (the last may lack its
    newline); ``first`` is what was already read from it."""
    carry = first
    size = FIRST_BLOCK_BYTES
    while True:
        chunk = stream.read(size)
        size = BLOCK_BYTES
        if not chunk:
            if carry:
                yield carry
            return
        data = carry + chunk
        cut = data.rfind(b"\n") + 1
        if cut == 0:
            carry = data
            continue
        yield data[:cut]
        carry = data[cut:]


def blocks_of(data: bytes) -> Iterator[bytes]:
    """The same blocks from bytes already in memory."""
    return iter_blocks(io.BytesIO(data))


# ---------------------------------------------------------------- rows and header


def _is_number(field: str) -> bool:
    try:
        float(field)
    except ValueError:
        return False
    return True


def _is_header(fields: list[str]) -> bool:
    """A first row with a field that is not a number is a header, unless it
    mixes numbers with no column name we know: that is a data row with a
    typo, reported at its line and column."""
    numeric = [_is_number(field) for field in fields]
    if all(numeric):
        return False
    if not any(numeric):
        return True
    return any(field.strip().strip('"').lower() in HEADER_NAMES for field in fields)


def detect_delimiter(line: str) -> str | None:
    """Tab or whitespace (None), semicolon, or comma, from the first row."""
    if "\t" in line:
        return None
    if ";" in line:
        return ";"
    if "," in line:
        return ","
    return None


def _split(line: str, delimiter: str | None) -> list[str]:
    if delimiter is None:
        return line.split()
    import csv  # only the line-by-line path needs it

    return [field.strip() for field in next(csv.reader([line], delimiter=delimiter))]


def _decimal_point(field: str, delimiter: str | None) -> str:
    """Spreadsheets separate with semicolons where the comma is the decimal
    mark (1,5;7,25): such a number is read with a point."""
    if delimiter == ";" and DECIMAL_COMMA.fullmatch(field):
        return field.replace(",", ".")
    return field


def _content_lines(text: str, first_line: int = 1) -> Iterator[tuple[int, str | None]]:
    """(line number, content or None for a blank line) with comments removed;
    comment-only lines are skipped, blank lines reported as None."""
    lines = text.split("\n")
    if text.endswith("\n"):
        lines.pop()  # the end of the last line, not a blank line
    for number, raw in enumerate(lines, start=first_line):
        line = raw.rstrip("\r")
        if not line.strip():
            yield number, None
            continue
        hash_at = line.find("#")
        if hash_at >= 0:
            line = line[:hash_at]
            if not line.strip():
                continue
        yield number, line


def _has_blank_line(raw: bytes) -> bool:
    """Whether a block has an empty or whitespace-only line (a curve break)."""
    if b"\n\n" in raw or b"\n\r\n" in raw or raw.startswith((b"\n", b"\r\n")):
        return True
    if raw[:1] in (b" ", b"\t") or b"\n " in raw or b"\n\t" in raw:
        return _SPACES_LINE.search(raw) is not None
    return False


class _Layout:
    """Which field holds what, from the header (or from the column count)."""

    def __init__(self, fields: list[str], header: bool, hermite: bool, line: int) -> None:
        self.width = len(fields)
        self.id_column: int | None = None
        if header:
            names = [field.strip().strip('"').lower() for field in fields]
            seen: dict[str, int] = {}
            for index, name in enumerate(names):
                if name in seen and name:
                    raise DataError(f"duplicate column name {name!r} in the header", line=line, column=index + 1)
                seen[name] = index
            if "x" not in seen or "y" not in seen:
                found = ", ".join(repr(name) for name in names)
                raise DataError(f"header needs columns 'x' and 'y' (found {found})", line=line)
            self.coords = [seen[name] for name in COORDINATE_NAMES if name in seen]
            if "z" in seen and len(self.coords) != 3:
                raise DataError("header has 'z' but not both 'x' and 'y'", line=line)
            tangent_columns = [seen[name] for name in TANGENT_NAMES[: len(self.coords)] if name in seen]
            if tangent_columns and len(tangent_columns) != len(self.coords):
                wanted = ", ".join(TANGENT_NAMES[: len(self.coords)])
                raise DataError(f"tangent columns must be {wanted} to match the coordinates", line=line)
            self.tangents = tangent_columns or None
            for name in ID_NAMES:
                if name in seen:
                    self.id_column = seen[name]
                    break
        else:
            if hermite:
                if self.width < 4 or self.width % 2:
                    raise DataError(
                        "hermite without a header needs coordinates then as many tangent columns;"
                        f" got {self.width} columns",
                        line=line,
                    )
                half = self.width // 2
                self.coords = list(range(half))
                self.tangents = list(range(half, self.width))
            else:
                if self.width < 2:
                    raise DataError("need at least 2 coordinates per point (x, y)", line=line)
                self.coords = list(range(self.width))
                self.tangents = None


# ---------------------------------------------------------------- the block parser


class _Group:
    """The rows of one curve as they are read."""

    def __init__(self, first_line: int, dims: int, tangent_dims: int | None) -> None:
        self.first_line = first_line
        self.points = PointStore(dims)
        self.tangents = PointStore(tangent_dims) if tangent_dims else None
        self.pending_points: list[list[float]] = []
        self.pending_tangents: list[list[float]] = []
        self.count = 0  # points read so far
        self.lines = PointLines()

    def read(self, line: int, count: int = 1) -> None:
        """The next ``count`` points were read from consecutive lines from ``line``."""
        self.lines.add(self.count, line, count)
        self.count += count

    def flush(self) -> None:
        if self.pending_points:
            self.points.append(np.array(self.pending_points, dtype=float))
            self.pending_points = []
        if self.tangents is not None and self.pending_tangents:
            self.tangents.append(np.array(self.pending_tangents, dtype=float))
            self.pending_tangents = []


class CsvParser:
    """CSV, TSV, semicolon or whitespace separated points, fed in blocks of
    whole lines (see the module docstring)."""

    def __init__(self, hermite: bool = False) -> None:
        self.hermite = hermite
        self.delimiter: str | None = None
        self.layout: _Layout | None = None
        self.groups: dict[Any, _Group] = {}
        self.block = 0
        self.block_has_rows = False
        self.next_line = 1

    def feed(self, raw: bytes) -> None:
        """Parse one block of whole lines."""
        first_line = self.next_line
        self.next_line += raw.count(b"\n")
        if first_line == 1:
            raw = drop_byte_order_mark(raw)
        if not (self.layout is not None and self._feed_plain(raw, first_line)):
            self._feed_lines(decode_block(raw, first_line), first_line)

    def _feed_plain(self, raw: bytes, first_line: int) -> bool:
        """The fast path; False when the block needs the line-by-line parser."""
        layout = self.layout
        if layout.id_column is not None or raw.translate(None, _NUMERIC_BYTES) or _has_blank_line(raw):
            return False
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                table = np.loadtxt(io.StringIO(raw.decode("ascii")), delimiter=self.delimiter, ndmin=2, comments=None)
        except ValueError:
            return False
        if table.shape[0] == 0:
            return True
        if table.shape[1] != layout.width or not np.isfinite(table).all():
            return False
        group = self._group(self.block, first_line)
        group.read(first_line, table.shape[0])
        group.points.append(table[:, layout.coords])
        if layout.tangents is not None:
            group.tangents.append(table[:, layout.tangents])
        self.block_has_rows = True
        return True

    def _group(self, key: Any, line: int) -> _Group:
        group = self.groups.get(key)
        if group is None:
            tangent_dims = len(self.layout.tangents) if self.layout.tangents is not None else None
            group = self.groups[key] = _Group(line, len(self.layout.coords), tangent_dims)
        return group

    def _feed_lines(self, text: str, first_line: int) -> None:
        for number, line in _content_lines(text, first_line):
            if line is None:
                if self.block_has_rows:
                    self.block += 1
                    self.block_has_rows = False
                continue
            if self.layout is None:
                self.delimiter = detect_delimiter(line)
                fields = _split(line, self.delimiter)
                header = _is_header([_decimal_point(field, self.delimiter) for field in fields])
                self.layout = _Layout(fields, header, self.hermite, number)
                if header:
                    continue
            self._row(_split(line, self.delimiter), number)
        for group in self.groups.values():
            group.flush()

    def _row(self, fields: list[str], number: int) -> None:
        layout = self.layout
        if len(fields) != layout.width:
            raise DataError(f"expected {layout.width} fields, found {len(fields)}", line=number)
        delimiter = self.delimiter
        values = [parse_number(_decimal_point(fields[column], delimiter), number, column + 1)
                  for column in layout.coords]
        if layout.id_column is not None:
            key = fields[layout.id_column]
            if not key:
                raise DataError("empty curve id", line=number, column=layout.id_column + 1)
        else:
            key = self.block
        group = self._group(key, number)
        group.read(number)
        group.pending_points.append(values)
        if layout.tangents is not None:
            group.pending_tangents.append(
                [parse_number(_decimal_point(fields[column], delimiter), number, column + 1)
                 for column in layout.tangents]
            )
        self.block_has_rows = True

    def finish(self) -> list[ControlCurve]:
        """The curves read, in order of first appearance."""
        if self.layout is None:
            raise DataError("no points: the input is empty")
        if not self.groups:
            raise DataError("no points: the input has a header but no data rows")
        curves = []
        for key, group in self.groups.items():
            group.flush()
            curves.append(
                ControlCurve(
                    points=_settle(group.points),
                    tangents=None if group.tangents is None else _settle(group.tangents),
                    curve_id=key if self.layout.id_column is not None else None,
                    line=group.first_line,
                    point_lines=group.lines,
                )
            )
        return curves


def _settle(store: PointStore) -> np.ndarray | PointStore:
    """A small store becomes a plain array; a spilled one stays on disk."""
    return store if store.spilled else np.asarray(store)
