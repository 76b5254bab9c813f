"""Readers (SPEC section 5): CSV-like text and JSON into ControlCurves.

Every problem is a DataError naming the line and column (CSV) or the JSON
path, so the command can print one clear line.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
from collections.abc import Callable
from typing import Any

import numpy as np

from .errors import DataError
from .model import ControlCurve

STDIN_NAME = "<stdin>"
CSV_EXTENSIONS = {".csv", ".tsv", ".tab", ".txt", ".dat", ".xy", ".xyz"}
JSON_EXTENSIONS = {".json"}
COORDINATE_NAMES = ("x", "y", "z")
TANGENT_NAMES = ("dx", "dy", "dz")
ID_NAMES = ("curve", "id")
HEADER_NAMES = {*COORDINATE_NAMES, *TANGENT_NAMES, *ID_NAMES}
CURVE_OPTION_KEYS = ("type", "tension", "alpha", "ends", "samples")
CURVE_KEYS = {"points", "tangents", "id", *CURVE_OPTION_KEYS}
DECIMAL_COMMA = re.compile(r"[+-]?(\d+,\d*|,\d+)([eE][+-]?\d+)?")
#: Larger JSON is refused with a clear message (CSV has no such limit).
MAX_JSON_BYTES = 1 << 30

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
        if extension in CSV_EXTENSIONS:
            return "csv"
    start = data.lstrip(b"\xef\xbb\xbf \t\r\n")[:1]
    return "json" if start in (b"[", b"{") else "csv"


def read_source(path: str) -> tuple[str, bytes]:
    """The display name and bytes of a file, or of stdin for ``-``."""
    import sys

    if path == "-":
        if sys.stdin is None:  # started with stdin closed (`<&-`)
            raise DataError("cannot read input: standard input is closed", source=STDIN_NAME)
        try:
            return STDIN_NAME, sys.stdin.buffer.read()
        except OSError as error:
            raise DataError(f"cannot read input: {error.strerror or error}", source=STDIN_NAME) from None
    try:
        with open(path, "rb") as handle:
            return path, handle.read()
    except OSError as error:
        reason = error.strerror or str(error)
        raise DataError(f"cannot read input: {reason}", source=path) from None


def read_curves(
    path: str, fmt: str | None = None, hermite: bool = False, warn: Warn = _no_warning
) -> list[ControlCurve]:
    """Read one input (a path or ``-``) into its curves."""
    name, data = read_source(path)
    return parse_bytes(data, name, fmt, hermite, warn, path_for_format=None if path == "-" else path)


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
        text = decode_text(data)
        if fmt == "json":
            curves = parse_json(text, warn)
        else:
            curves = parse_csv(text, hermite)
    except DataError as error:
        raise error.located(name) from None
    for curve in curves:
        curve.source = name
    return curves


def decode_text(data: bytes) -> str:
    """UTF-8 text (a BOM is dropped); other encodings are refused clearly."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise DataError("input is UTF-16 text; convert it to UTF-8 (e.g. iconv -f UTF-16 -t UTF-8)")
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise DataError("NUL byte in input: this is not a text file", line=line)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        byte = data[error.start]
        raise DataError(f"input is not valid UTF-8 (byte 0x{byte:02x})", line=line) from None
    return text[1:] if text.startswith("\ufeff") else text


# ---------------------------------------------------------------- CSV


def parse_number(field: str, line: int, column: int) -> float:
    """A finite float from one field, or a DataError at line:column."""
    try:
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
    return [field.strip() for field in next(csv.reader([line], delimiter=delimiter))]


def _decimal_point(field: str, delimiter: str | None) -> str:
    """Spreadsheets separate with semicolons where the comma is the decimal
    mark (1,5;7,25): such a number is read with a point."""
    if delimiter == ";" and DECIMAL_COMMA.fullmatch(field):
        return field.replace(",", ".")
    return field


def _content_lines(text: str):
    """(line number, content or None for a blank line) with comments removed;
    comment-only lines are skipped, blank lines reported as None."""
    for number, raw in enumerate(text.split("\n"), start=1):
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


def parse_csv(text: str, hermite: bool = False) -> list[ControlCurve]:
    """CSV, TSV, semicolon or whitespace separated points (SPEC section 5)."""
    delimiter: str | None = None
    layout: _Layout | None = None
    groups: dict[Any, list] = {}
    block = 0
    block_has_rows = False
    for number, line in _content_lines(text):
        if line is None:
            if block_has_rows:
                block += 1
                block_has_rows = False
            continue
        if layout is None:
            delimiter = detect_delimiter(line)
            fields = _split(line, delimiter)
            header = _is_header([_decimal_point(field, delimiter) for field in fields])
            layout = _Layout(fields, header, hermite, number)
            if header:
                continue
        fields = _split(line, delimiter)
        if len(fields) != layout.width:
            raise DataError(f"expected {layout.width} fields, found {len(fields)}", line=number)
        values = [parse_number(_decimal_point(fields[column], delimiter), number, column + 1)
                  for column in layout.coords]
        tangents = None
        if layout.tangents is not None:
            tangents = [parse_number(_decimal_point(fields[column], delimiter), number, column + 1)
                        for column in layout.tangents]
        if layout.id_column is not None:
            key = fields[layout.id_column]
            if not key:
                raise DataError("empty curve id", line=number, column=layout.id_column + 1)
        else:
            key = block
        rows = groups.get(key)
        if rows is None:
            rows = groups[key] = [number, [], []]
        rows[1].append(values)
        rows[2].append(tangents)
        block_has_rows = True
    if layout is None:
        raise DataError("no points: the input is empty")
    if not groups:
        raise DataError("no points: the input has a header but no data rows")
    curves = []
    for key, (first_line, points, tangents) in groups.items():
        curves.append(
            ControlCurve(
                points=np.array(points, dtype=float),
                tangents=None if layout.tangents is None else np.array(tangents, dtype=float),
                curve_id=key if layout.id_column is not None else None,
                line=first_line,
            )
        )
    return curves


# ---------------------------------------------------------------- JSON


def _reject_constant(name: str) -> float:
    raise DataError(f"JSON has {name}, which is not a finite number")


def parse_json(text: str, warn: Warn = _no_warning) -> list[ControlCurve]:
    """The three JSON shapes of SPEC section 5."""
    if len(text) > MAX_JSON_BYTES:
        raise DataError("JSON input is larger than 1 GiB; use CSV for data this large")
    try:
        document = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as error:
        raise DataError(f"invalid JSON: {error.msg}", line=error.lineno, column=error.colno) from None
    except RecursionError:
        raise DataError("JSON is nested too deeply") from None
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
    return ControlCurve(points=points, tangents=tangents, curve_id=curve_id, options=options)
