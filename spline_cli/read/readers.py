"""Readers (docs/reference.md section 5): CSV-like text and JSON into ControlCurves.

Every problem is a DataError naming the line and column (CSV) or the JSON
path, so the command can print one clear line.
"""

from __future__ import annotations

import io
import math
import os
import re
import warnings
from collections.abc import Callable, Iterable, Iterator
from typing import Any, BinaryIO

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.control import ControlCurve
from spline_cli.read.store import PointStore

STDIN_NAME = "<stdin>"
CSV_EXTENSIONS = {".csv", ".tsv", ".tab", ".txt", ".dat", ".xy", ".xyz"}
JSON_EXTENSIONS = {".json"}
#: Formats read by spline_cli.shapes (whole documents, like JSON).
SHAPE_EXTENSIONS = {".svg": "svg", ".geojson": "geojson"}
COORDINATE_NAMES = ("x", "y", "z")
TANGENT_NAMES = ("dx", "dy", "dz")
ID_NAMES = ("curve", "id")
HEADER_NAMES = {*COORDINATE_NAMES, *TANGENT_NAMES, *ID_NAMES}
CURVE_OPTION_KEYS = ("type", "tension", "alpha", "ends", "samples")
CURVE_KEYS = {"points", "tangents", "id", *CURVE_OPTION_KEYS}
DECIMAL_COMMA = re.compile(r"[+-]?(\d+,\d*|,\d+)([eE][+-]?\d+)?")
#: Larger JSON is refused with a clear message (CSV has no such limit).
MAX_JSON_BYTES = 1 << 30
JSON_TOO_LARGE = "JSON input is larger than 1 GiB; use CSV for data this large"

Warn = Callable[[str], None]


def _no_warning(message: str) -> None:
    pass


def coordinate_names(dims: int) -> list[str]:
    """Column names for dims coordinates: x, y, z, then x4, x5, ..."""
    return [COORDINATE_NAMES[i] if i < 3 else f"x{i + 1}" for i in range(dims)]


def detect_format(name: str | None, data: bytes) -> str:
    """csv or json: from the file extension, else sniffed from the content."""
    if name is not None:
        extension = os.path.splitext(name)[1].lower()
        if extension in JSON_EXTENSIONS:
            return "json"
        if extension in SHAPE_EXTENSIONS:
            return SHAPE_EXTENSIONS[extension]
        if extension in CSV_EXTENSIONS:
            return "csv"
    start = data.lstrip(b"\xef\xbb\xbf \t\r\n")[:1]
    if start == b"<":  # <svg, <?xml, <!DOCTYPE; a GeoJSON object is sniffed as JSON, see parse_json
        return "svg"
    return "json" if start in (b"[", b"{") else "csv"


def open_source(path: str) -> tuple[str, BinaryIO]:
    """The display name and a binary stream of a file, or of stdin for ``-``."""
    import sys

    if path == "-":
        if sys.stdin is None:  # started with stdin closed (`<&-`)
            raise DataError("cannot read input: standard input is closed", source=STDIN_NAME)
        return STDIN_NAME, sys.stdin.buffer
    try:
        return path, open(path, "rb")
    except OSError as error:
        raise DataError(f"cannot read input: {error.strerror or error}", source=path) from None


class _Reading:
    """A stream whose read errors become DataErrors."""

    def __init__(self, name: str, stream: BinaryIO) -> None:
        self.name, self.stream = name, stream

    def read(self, size: int = -1) -> bytes:
        try:
            return self.stream.read(size)
        except (OSError, ValueError) as error:
            reason = getattr(error, "strerror", None) or error
            raise DataError(f"cannot read input: {reason}", source=self.name) from None


def read_source(path: str) -> tuple[str, bytes]:
    """The display name and all bytes of a file, or of stdin for ``-``."""
    name, stream = open_source(path)
    try:
        return name, _Reading(name, stream).read()
    finally:
        if path != "-":
            stream.close()


def read_curves(
    path: str, fmt: str | None = None, hermite: bool = False, warn: Warn = _no_warning
) -> list[ControlCurve]:
    """Read one input (a path or ``-``) into its curves.  CSV is read in
    blocks, so that input of any size needs flat memory."""
    name, stream = open_source(path)
    try:
        reading = _Reading(name, stream)
        first = reading.read(FIRST_BLOCK_BYTES)
        fmt = fmt or detect_format(None if path == "-" else path, first)
        if fmt in ("json", "svg", "geojson"):
            # one byte past the limit is enough to refuse it: memory stays bounded
            rest = reading.read(max(0, MAX_JSON_BYTES + 1 - len(first)))
            return parse_bytes(first + rest, name, fmt, hermite, warn)
        try:
            curves = parse_csv_blocks(iter_blocks(reading, first), hermite)
        except DataError as error:
            raise error.located(name) from None
        for curve in curves:
            curve.source = name
        return curves
    finally:
        if path != "-":
            stream.close()


def parse_bytes(
    data: bytes,
    name: str,
    fmt: str | None = None,
    hermite: bool = False,
    warn: Warn = _no_warning,
    path_for_format: str | None = None,
) -> list[ControlCurve]:
    fmt = fmt or detect_format(path_for_format, data)
    try:
        if fmt == "json":
            if len(data) > MAX_JSON_BYTES:
                raise DataError(JSON_TOO_LARGE)
            curves = parse_json(decode_text(data), warn)
        elif fmt in ("svg", "geojson"):
            from spline_cli.read.shapes import parse_shapes

            curves = parse_shapes(data, fmt, warn)
        else:
            curves = parse_csv_blocks(blocks_of(data), hermite)
    except DataError as error:
        raise error.located(name) from None
    for curve in curves:
        curve.source = name
    return curves


def decode_text(data: bytes) -> str:
    """UTF-8 text (a BOM is dropped); other encodings are refused clearly."""
    return decode_block(_check_start(data))


def _check_start(raw: bytes) -> bytes:
    """Refuse UTF-16 clearly and drop a UTF-8 byte-order mark."""
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise DataError("input is UTF-16 text; convert it to UTF-8 (e.g. iconv -f UTF-16 -t UTF-8)")
    return raw[3:] if raw.startswith(b"\xef\xbb\xbf") else raw


def decode_block(raw: bytes, first_line: int = 1) -> str:
    """UTF-8 text of a block of lines; errors name the line."""
    nul = raw.find(b"\x00")
    if nul >= 0:
        line = first_line + raw.count(b"\n", 0, nul)
        raise DataError("NUL byte in input: this is not a text file", line=line)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = first_line + raw.count(b"\n", 0, error.start)
        raise DataError(f"input is not valid UTF-8 (byte 0x{raw[error.start]:02x})", line=line) from None


# ---------------------------------------------------------------- CSV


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


def _content_lines(text: str, first_line: int = 1):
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


#: First block small (the header and dialect are found line by line), then large.
FIRST_BLOCK_BYTES = 1 << 16
BLOCK_BYTES = 1 << 22
#: Bytes that plain numeric rows are made of; a block of only these may take
#: numpy's C parser.
_NUMERIC_BYTES = b"0123456789eE+-. \t\r\n,;"
_SPACES_LINE = re.compile(rb"(?:^|\n)[ \t]*\r?\n")


def _has_blank_line(raw: bytes) -> bool:
    """Whether a block has an empty or whitespace-only line (a curve break)."""
    if b"\n\n" in raw or b"\n\r\n" in raw or raw.startswith((b"\n", b"\r\n")):
        return True
    if raw[:1] in (b" ", b"\t") or b"\n " in raw or b"\n\t" in raw:
        return _SPACES_LINE.search(raw) is not None
    return False


def iter_blocks(stream: BinaryIO, first: bytes = b"") -> Iterator[bytes]:
    """Blocks of whole lines from a binary stream (the last may lack its newline)."""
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


class _Group:
    """The rows of one curve as they are read."""

    def __init__(self, first_line: int, dims: int, tangent_dims: int | None) -> None:
        self.first_line = first_line
        self.points = PointStore(dims)
        self.tangents = PointStore(tangent_dims) if tangent_dims else None
        self.pending_points: list[list[float]] = []
        self.pending_tangents: list[list[float]] = []

    def flush(self) -> None:
        if self.pending_points:
            self.points.append(np.array(self.pending_points, dtype=float))
            self.pending_points = []
        if self.tangents is not None and self.pending_tangents:
            self.tangents.append(np.array(self.pending_tangents, dtype=float))
            self.pending_tangents = []


class CsvParser:
    """CSV, TSV, semicolon or whitespace separated points (docs/reference.md section 5),
    fed in blocks of whole lines so that input of any size reads in flat memory.

    Blocks of plain numeric rows (no comments, blank lines, quotes or ids) go
    through numpy's C parser; anything else, and any block numpy rejects, is
    parsed line by line, which is also where exact error locations come from.
    """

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
            raw = _check_start(raw)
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
        group.pending_points.append(values)
        if layout.tangents is not None:
            group.pending_tangents.append(
                [parse_number(_decimal_point(fields[column], delimiter), number, column + 1)
                 for column in layout.tangents]
            )
        self.block_has_rows = True

    def finish(self) -> list[ControlCurve]:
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
                )
            )
        return curves


def _settle(store: PointStore) -> np.ndarray | PointStore:
    """A small store becomes a plain array; a spilled one stays on disk."""
    return store if store.spilled else np.asarray(store)


def parse_csv_blocks(blocks: Iterable[bytes], hermite: bool = False) -> list[ControlCurve]:
    parser = CsvParser(hermite)
    for raw in blocks:
        parser.feed(raw)
    return parser.finish()


def parse_csv(text: str, hermite: bool = False) -> list[ControlCurve]:
    """CSV-like text already in memory."""
    return parse_csv_blocks(blocks_of(text.encode("utf-8")), hermite)


# ---------------------------------------------------------------- JSON


def _reject_constant(name: str) -> float:
    raise DataError(f"JSON has {name}, which is not a finite number")


def _json_integer(digits: str) -> int | float:
    """Python refuses to read integers of more than 4300 digits; those are
    far beyond double range anyway, so they become inf (reported in place)."""
    return int(digits) if len(digits) < 4000 else float(digits)


def load_json(text: str) -> Any:
    """A JSON document (also GeoJSON's); errors name the line and column."""
    if len(text) > MAX_JSON_BYTES:
        raise DataError(JSON_TOO_LARGE)
    import json  # imported here: CSV conversions never need it

    try:
        return json.loads(text, parse_constant=_reject_constant, parse_int=_json_integer)
    except json.JSONDecodeError as error:
        raise DataError(f"invalid JSON: {error.msg}", line=error.lineno, column=error.colno) from None
    except RecursionError:
        raise DataError("JSON is nested too deeply") from None


def parse_json(text: str, warn: Warn = _no_warning) -> list[ControlCurve]:
    """The three JSON shapes of docs/reference.md section 5 (and GeoJSON, see shapes.py)."""
    document = load_json(text)
    if isinstance(document, list):
        return [_json_curve({"points": document}, "", warn)]
    if isinstance(document, dict):
        if "curves" in document:
            items = document["curves"]
            if not isinstance(items, list):
                raise DataError(f"curves: expected a list of curve objects, got {_kind(items)}")
            if not items:
                raise DataError("curves: the list is empty, there are no points")
            curves = []
            for index, item in enumerate(items):
                where = f"curves[{index}]"
                if not isinstance(item, dict):
                    raise DataError(f"{where}: expected an object with \"points\", got {_kind(item)}")
                curves.append(_json_curve(item, where + ".", warn))
            return curves
        if "points" in document:
            return [_json_curve(document, "", warn)]
        from spline_cli.read.shapes import GEOJSON_TYPES, geojson_curves

        if document.get("type") in GEOJSON_TYPES:
            return geojson_curves(document, warn)
        raise DataError('expected a list of points or an object with "points" or "curves"')
    raise DataError(f"expected a list of points or an object, got {_kind(document)}")


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if value is None:
        return "null"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    return "an object"


def _json_rows(value: Any, where: str) -> np.ndarray:
    """A list of equal-length lists of finite numbers -> (n, dims) floats."""
    if not isinstance(value, list):
        raise DataError(f"{where}: expected a list of [x, y] lists, got {_kind(value)}")
    if not value:
        raise DataError(f"{where}: no points")
    width = None
    for index, row in enumerate(value):
        if not isinstance(row, list):
            raise DataError(f"{where}[{index}]: expected a list of numbers like [x, y], got {_kind(row)}")
        if width is None:
            width = len(row)
            if width < 2:
                raise DataError(f"{where}[{index}]: need at least 2 coordinates, got {width}")
        elif len(row) != width:
            raise DataError(f"{where}[{index}]: expected {width} numbers like the first row, got {len(row)}")
        for position, number in enumerate(row):
            if type(number) not in (int, float):
                raise DataError(f"{where}[{index}][{position}]: expected a number, got {_kind(number)}")
    try:
        array = np.array(value, dtype=float)
    except OverflowError:
        array = np.array([[_as_float(number) for number in row] for row in value])
    if not np.isfinite(array).all():
        index, position = np.argwhere(~np.isfinite(array))[0]
        raise DataError(f"{where}[{index}][{position}]: number out of range for double precision")
    return array


def _as_float(number: int | float) -> float:
    """An integer beyond double range becomes inf, so that it is reported
    with its position like 1e400."""
    try:
        return float(number)
    except OverflowError:
        return math.inf


def _check_text(text: str, where: str) -> None:
    """JSON's \\ud800 escapes can spell a lone surrogate, which is not text:
    no UTF-8 writer can encode it."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as error:
        code = ord(text[error.start])
        raise DataError(f"{where}: not valid Unicode text (a lone surrogate \\u{code:04x})") from None


def _json_curve(item: dict, prefix: str, warn: Warn) -> ControlCurve:
    if "points" not in item:
        raise DataError(f'{prefix or "object"}: missing "points"'.replace(".:", ":"))
    points = _json_rows(item["points"], prefix + "points")
    tangents = None
    if item.get("tangents") is not None:
        tangents = _json_rows(item["tangents"], prefix + "tangents")
        if tangents.shape != points.shape:
            raise DataError(
                f"{prefix}tangents: {tangents.shape[0]} tangents of {tangents.shape[1]} numbers"
                f" for {points.shape[0]} points of {points.shape[1]}"
            )
    for key in item:
        if key not in CURVE_KEYS and key != "curves":
            warn(f"ignoring unknown key {prefix}{key!r}")
    options = {key: item[key] for key in CURVE_OPTION_KEYS if key in item}
    curve_id = item.get("id")
    if curve_id is not None and not isinstance(curve_id, (str, int, float)) or isinstance(curve_id, bool):
        raise DataError(f"{prefix}id: expected a string or a number, got {_kind(curve_id)}")
    if isinstance(curve_id, float) and not math.isfinite(curve_id):  # 1e400: no writer can show it
        raise DataError(f"{prefix}id: number out of range for double precision")
    if isinstance(curve_id, str):
        _check_text(curve_id, prefix + "id")
    return ControlCurve(points=points, tangents=tangents, curve_id=curve_id, options=options)
