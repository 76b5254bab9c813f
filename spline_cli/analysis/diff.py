"""Numeric comparison of two spline-cli outputs (issue 5: ``spline-cli diff``).

A golden check compares numbers, not bytes, so that it can survive a
last-digit difference between platforms when the user allows one:

    load(path)              ->  Output: curves, each a set of named columns
    compare(expected, actual, rtol, atol)  ->  Comparison
    report_lines(comparison, ...)          ->  what the command prints

A value agrees when |actual - expected| <= atol + rtol * |expected| (numpy's
``isclose`` convention, with EXPECTED as the reference); the defaults
rtol = atol = 0 ask for exact equality.  Different curve counts, curve ids,
columns or row counts are differences too, reported as such: the values the
two files have in common are still compared.

The layouts are the writers' (spline_cli.writers):

- CSV: a header row, one row per sample, a leading ``curve`` column when
  there are several curves (rows of one curve are consecutive);
- JSON: ``{"curves": [{"id": ..., "points": [[x, y], ...], ...}]}``; every
  other key of a curve holding a list of numbers (or of number lists) is
  compared as well;
- SVG: the ``points`` of each ``<polyline class="curve">`` (every polyline
  when none has that class), labelled by its ``<title>``; the viewBox and
  the overlays are derived from the curves and not compared.

Files are read, their format sniffed and their JSON and XML parsed by the
read layer (spline_cli.readers), as convert reads its input: the same limits
and messages, and an SVG with entity declarations is refused.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.common.names import OUTPUT_FORMATS, coordinate_names
from spline_cli.readers.jsonin import load_json
from spline_cli.readers.safexml import parse_xml
from spline_cli.readers.sources import decode_text, detect_format, read_source
from spline_cli.readers.table import parse_number

#: Differing values listed by default before "... and N more".
DEFAULT_LISTED = 10


class FormatMismatch(ValueError):
    """The two files are in different formats (a usage error)."""


@dataclass
class Column:
    """One column of one curve: values (rows,) and, for CSV, the file line of
    each row (for messages)."""

    values: np.ndarray
    lines: np.ndarray | None = None


@dataclass
class CurveTable:
    """One curve of an output: its label and named columns, in file order."""

    label: Any
    columns: dict[str, Column] = field(default_factory=dict)

    @property
    def rows(self) -> int:
        return max((len(column.values) for column in self.columns.values()), default=0)


@dataclass
class Output:
    """A parsed output file: its display name, format and curves."""

    name: str
    fmt: str
    curves: list[CurveTable]


# ---------------------------------------------------------------- reading


def load(path: str, fmt: str | None = None) -> Output:
    """Read and parse one output file (``-`` is standard input)."""
    name, data = read_source(path)
    fmt = fmt or detect_format(None if path == "-" else path, data, output=True)
    return parse_output(data, name, fmt)


def parse_output(data: bytes, name: str, fmt: str) -> Output:
    """Parse the bytes of an output in format ``fmt``; errors name the file."""
    if fmt not in OUTPUT_FORMATS:
        raise ValueError(f"unknown output format {fmt!r}")
    try:
        text = decode_text(data)
        parser = {"csv": parse_csv_output, "json": parse_json_output, "svg": parse_svg_output}[fmt]
        curves = parser(text)
    except DataError as error:
        raise error.located(name) from None
    return Output(name, fmt, curves)


def parse_csv_output(text: str) -> list[CurveTable]:
    """The writers' CSV: header, rows, optional leading ``curve`` column."""
    lines = text.splitlines(keepends=True)
    try:
        return _parse_csv_records(csv.reader(lines))
    except csv.Error as error:
        raise DataError(f"malformed CSV: {error}") from None


def _parse_csv_records(reader: Any) -> list[CurveTable]:
    header: list[str] | None = None
    labels: list[Any] = []
    blocks: list[tuple[list[list[float]], list[int]]] = []
    has_curve, width = False, 0
    line = 1  # where the next record starts (a quoted field may span lines)
    for fields in reader:
        number, line = line, reader.line_num + 1
        if not any(entry.strip() for entry in fields):
            continue
        if header is None:
            header = [entry.strip() for entry in fields]
            if any(not entry for entry in header):
                raise DataError("header has an empty column name", line=number)
            if len(set(header)) != len(header):
                raise DataError("header repeats a column name", line=number)
            has_curve = header[0].lower() == "curve"
            width = len(header)
            if width == int(has_curve):
                raise DataError("header has no value columns", line=number)
            continue
        if len(fields) != width:
            raise DataError(f"expected {width} fields like the header, found {len(fields)}", line=number)
        label = fields[0] if has_curve else 0
        if not labels or labels[-1] != label:
            labels.append(label)
            blocks.append(([], []))
        values = [parse_number(fields[column].strip(), number, column + 1) for column in range(has_curve, width)]
        blocks[-1][0].append(values)
        blocks[-1][1].append(number)
    if header is None:
        raise DataError("empty file: expected a header row such as x,y")
    names = header[1:] if has_curve else header
    if not blocks:
        return [CurveTable(0, {name: Column(np.empty(0), np.empty(0, dtype=int)) for name in names})]
    curves = []
    for label, (rows, row_lines) in zip(labels, blocks, strict=True):
        array = np.array(rows, dtype=float).reshape(-1, len(names))
        line_numbers = np.array(row_lines, dtype=int)
        curves.append(CurveTable(label, {name: Column(array[:, i], line_numbers) for i, name in enumerate(names)}))
    return curves


def parse_json_output(text: str) -> list[CurveTable]:
    """The writers' JSON; a bare point list or ``{"points": ...}`` is one curve."""
    document = load_json(text)
    if isinstance(document, list):
        items, prefix = [{"points": document}], ""
    elif isinstance(document, dict) and isinstance(document.get("curves"), list):
        items, prefix = document["curves"], "curves"
    elif isinstance(document, dict) and "points" in document:
        items, prefix = [document], ""
    else:
        raise DataError('expected {"curves": [...]} as spline-cli writes it')
    curves = []
    for index, item in enumerate(items):
        where = f"{prefix}[{index}]" if prefix else ""
        if not isinstance(item, dict):
            raise DataError(f"{where}: expected a curve object with \"points\"")
        label = item.get("id", index)
        if isinstance(label, float) and not math.isfinite(label):  # no writer can write it
            raise DataError(f"{where + '.' if where else ''}id: number out of range for double precision")
        table = CurveTable(label)
        for key, value in item.items():
            if key != "id":
                _json_columns(table, key, value, f"{where}.{key}" if where else key)
        curves.append(table)
    return curves


def _is_number(value: Any) -> bool:
    return type(value) in (int, float)


def _json_columns(table: CurveTable, key: str, value: Any, where: str) -> None:
    """A list of numbers is one column ``key``; a list of number lists gives
    one column per position (x, y, z for ``points``, else key[0], key[1], ...)."""
    if not isinstance(value, list):
        raise DataError(f"{where}: expected a list of numbers or of [x, y] lists")
    if all(_is_number(entry) for entry in value):
        table.columns[key] = Column(_finite(np.array(value, dtype=float), where))
        return
    width = None
    for row_index, row in enumerate(value):
        if not isinstance(row, list) or not all(_is_number(entry) for entry in row):
            raise DataError(f"{where}[{row_index}]: expected a list of numbers")
        if width is None:
            width = len(row)
        elif len(row) != width:
            raise DataError(f"{where}[{row_index}]: expected {width} numbers like the first row, got {len(row)}")
    array = _finite(np.array(value, dtype=float).reshape(len(value), width or 0), where)
    names = coordinate_names(array.shape[1]) if key == "points" else [f"{key}[{i}]" for i in range(array.shape[1])]
    for position, name in enumerate(names):
        table.columns[name] = Column(array[:, position])


def _finite(array: np.ndarray, where: str) -> np.ndarray:
    """The array, or a DataError naming the first value out of double range
    (the JSON loader reads such numbers, 1e400 or a 400-digit integer, as inf)."""
    if not np.isfinite(array).all():
        position = "".join(f"[{int(index)}]" for index in np.argwhere(~np.isfinite(array))[0])
        raise DataError(f"{where}{position}: number out of range for double precision")
    return array


_SVG_SEPARATORS = re.compile(r"[\s,]+")


def parse_svg_output(text: str) -> list[CurveTable]:
    """The points of every curve polyline, as columns x and y."""
    root, _ = parse_xml(text, "SVG")
    polylines = [element for element in root.iter() if _local_name(element.tag) == "polyline"]
    curves = [element for element in polylines if "curve" in element.get("class", "").split()]
    if not curves:
        curves = polylines
    if not curves:
        raise DataError("no <polyline> in the SVG: nothing to compare")
    tables = []
    for index, element in enumerate(curves):
        title = next((child.text for child in element if _local_name(child.tag) == "title"), None)
        fields = [entry for entry in _SVG_SEPARATORS.split(element.get("points", "").strip()) if entry]
        if len(fields) % 2:
            raise DataError(f"polyline {index}: odd number of coordinates in points ({len(fields)})")
        numbers = []
        for entry in fields:
            try:
                number = float(entry)
            except ValueError:
                raise DataError(f"polyline {index}: not a number in points: {entry[:40]!r}") from None
            if not math.isfinite(number):
                raise DataError(f"polyline {index}: not a finite number in points: {entry!r}")
            numbers.append(number)
        pairs = np.array(numbers, dtype=float).reshape(-1, 2)
        label = title if title is not None else index
        tables.append(CurveTable(label, {"x": Column(pairs[:, 0]), "y": Column(pairs[:, 1])}))
    return tables


def _local_name(tag: Any) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


# ---------------------------------------------------------------- comparing


@dataclass
class ValueDifference:
    """One value outside the tolerance (row counts from 0 within the curve)."""

    curve: int
    label: Any
    row: int
    column: str
    expected: float
    actual: float
    line: int | None = None

    @property
    def deviation(self) -> float:
        return abs(self.actual - self.expected)


@dataclass
class Comparison:
    """The outcome of comparing two outputs.

    structure: messages for differences in shape (curve counts, ids, columns,
    row counts); listed: the first differing values, in file order;
    differing: how many values differ in all; compared: how many value
    pairs were compared; largest: the pair with the largest absolute
    deviation among all compared (None when nothing was compared).
    """

    rtol: float
    atol: float
    structure: list[str] = field(default_factory=list)
    listed: list[ValueDifference] = field(default_factory=list)
    differing: int = 0
    compared: int = 0
    largest: ValueDifference | None = None

    @property
    def equal(self) -> bool:
        return not self.structure and self.differing == 0


def curve_name(index: int, label: Any) -> str:
    """``curve 2``, or ``curve 2 ('left')`` when the id is not the position."""
    if str(label) == str(index):
        return f"curve {index}"
    return f"curve {index} ({label!r})"


def compare(expected: Output, actual: Output, rtol: float = 0.0, atol: float = 0.0,
            listed: int | None = DEFAULT_LISTED) -> Comparison:
    """Compare every value EXPECTED and ACTUAL have in common, and their shape.

    listed: how many differing values to keep in ``Comparison.listed``
    (None keeps all); the counts and the largest deviation cover all.
    """
    result = Comparison(rtol, atol)
    if len(expected.curves) != len(actual.curves):
        result.structure.append(
            f"curve count: expected {_count(len(expected.curves), 'curve')},"
            f" actual {_count(len(actual.curves), 'curve')}"
        )
    several = max(len(expected.curves), len(actual.curves)) > 1
    reported_columns: set[tuple[tuple[str, ...], tuple[str, ...]]] = set()
    for index, (left, right) in enumerate(zip(expected.curves, actual.curves, strict=False)):
        name = curve_name(index, left.label)
        prefix = f"{name}: " if several else ""
        if left.label != right.label:
            result.structure.append(f"{name}: id: expected {left.label!r}, actual {right.label!r}")
        left_names, right_names = tuple(left.columns), tuple(right.columns)
        if left_names != right_names and (left_names, right_names) not in reported_columns:
            # CSV columns are the same for every curve: report them once.
            reported_columns.add((left_names, right_names))
            where = prefix if expected.fmt == "json" else ""
            common = [column for column in left_names if column in right.columns]
            result.structure.append(
                f"{where}columns: expected {','.join(left_names) or 'none'},"
                f" actual {','.join(right_names) or 'none'}"
                + (f" (comparing {','.join(common)})" if common else "")
            )
        counts: set[tuple[int, int]] = set()
        pairs = []
        for column_name, column in left.columns.items():
            other = right.columns.get(column_name)
            if other is not None:
                pairs.append((column_name, column, other))
                if len(column.values) != len(other.values):
                    counts.add((len(column.values), len(other.values)))
        _compare_curve(result, index, left.label, pairs, listed)
        for rows_expected, rows_actual in sorted(counts):
            shared = min(rows_expected, rows_actual)
            result.structure.append(
                f"{prefix}row count: expected {_count(rows_expected, 'row')}, actual {_count(rows_actual, 'row')}"
                f" (comparing the first {shared})"
            )
    return result


def _count(number: int, noun: str) -> str:
    return f"{number} {noun}" + ("" if number == 1 else "s")


def _compare_curve(result: Comparison, index: int, label: Any, pairs: list[tuple[str, Column, Column]],
                   listed: int | None) -> None:
    """Compare the common rows of every common column of one curve; list
    differing values row by row (then column by column)."""
    bad_rows, bad_columns = [], []
    for position, (name, left, right) in enumerate(pairs):
        shared = min(len(left.values), len(right.values))
        if shared == 0:
            continue
        wanted, got = left.values[:shared], right.values[:shared]
        with np.errstate(over="ignore", invalid="ignore"):
            deviation = np.abs(got - wanted)
            allowed = result.atol + result.rtol * np.abs(wanted)
        bad = np.nonzero(deviation > allowed)[0]
        result.compared += shared
        result.differing += len(bad)
        worst = int(np.argmax(deviation))
        if result.largest is None or deviation[worst] > result.largest.deviation:
            result.largest = _difference(index, label, worst, name, left, right)
        bad_rows.append(bad)
        bad_columns.append(np.full(len(bad), position))
    if not bad_rows:
        return
    rows, columns = np.concatenate(bad_rows), np.concatenate(bad_columns)
    room = len(rows) if listed is None else max(0, listed - len(result.listed))
    for at in np.lexsort((columns, rows))[:room]:
        name, left, right = pairs[columns[at]]
        result.listed.append(_difference(index, label, int(rows[at]), name, left, right))


def _difference(index: int, label: Any, row: int, name: str, left: Column, right: Column) -> ValueDifference:
    line = int(left.lines[row]) if left.lines is not None and row < len(left.lines) else None
    return ValueDifference(index, label, row, name, float(left.values[row]), float(right.values[row]), line)


def _where(difference: ValueDifference) -> str:
    text = f"{curve_name(difference.curve, difference.label)}, row {difference.row}"
    if difference.line is not None:
        text += f" (line {difference.line})"
    return f"{text}, column {difference.column}"


def _relative(difference: ValueDifference) -> str:
    if difference.expected == 0.0:
        return ""
    return f", relative {difference.deviation / abs(difference.expected):.3g}"


def report_lines(comparison: Comparison, expected_name: str, actual_name: str) -> list[str]:
    """What ``spline-cli diff`` prints when the files differ (nothing if equal)."""
    if comparison.equal:
        return []
    ordered = comparison.listed
    lines = [f"{expected_name} and {actual_name} differ:"]
    lines += [f"  {message}" for message in comparison.structure]
    for difference in ordered:
        lines.append(
            f"  {_where(difference)}: expected {difference.expected!r}, actual {difference.actual!r}"
            f" (deviation {difference.deviation:.3g})"
        )
    more = comparison.differing - len(ordered)
    if more > 0:
        lines.append(f"  ... and {more} more differing value{'s' if more != 1 else ''}")
    tolerance = f"rtol {comparison.rtol:g}, atol {comparison.atol:g}"
    summary = f"{comparison.differing} of {comparison.compared} compared values differ ({tolerance})"
    largest = comparison.largest
    if largest is None:
        lines.append(f"  largest deviation: none (no values in common); {summary}")
    else:
        lines.append(
            f"  largest deviation: {largest.deviation!r}{_relative(largest)} at {_where(largest)}"
            f" (expected {largest.expected!r}, actual {largest.actual!r}); {summary}"
        )
    return lines


def diff_files(expected_path: str, actual_path: str, rtol: float = 0.0, atol: float = 0.0,
               fmt: str | None = None, listed: int | None = DEFAULT_LISTED) -> tuple[Output, Output, Comparison]:
    """Load both files and compare them; formats must agree.

    FormatMismatch says the formats differ (a usage error: compare CSV with
    CSV); a DataError that a file is unreadable or malformed.
    """
    expected_name, expected_data = read_source(expected_path)
    actual_name, actual_data = read_source(actual_path)
    expected_fmt = fmt or detect_format(None if expected_path == "-" else expected_path, expected_data, output=True)
    actual_fmt = fmt or detect_format(None if actual_path == "-" else actual_path, actual_data, output=True)
    if expected_fmt != actual_fmt:
        raise FormatMismatch(
            f"cannot compare {expected_fmt.upper()} ({expected_name}) with {actual_fmt.upper()} ({actual_name}):"
            " compare outputs of the same format"
        )
    expected = parse_output(expected_data, expected_name, expected_fmt)
    actual = parse_output(actual_data, actual_name, actual_fmt)
    return expected, actual, compare(expected, actual, rtol, atol, listed)
