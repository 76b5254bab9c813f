"""Numeric comparison of two spline-cli outputs (issue 5: ``spline-cli diff``).

A golden check compares numbers, not bytes, so that it can survive a
last-digit difference between platforms when the user allows one:

    diff_files(expected, actual, rtol, atol)  ->  names, Comparison
    compare_data(expected, actual, ...)       ->  the same of two files' bytes
    compare(expected, actual, ...)            ->  Comparison of two Outputs in memory
    compare_csv(expected, actual, ...)        ->  the same of two CsvOutputs, streamed
    report_lines(comparison, ...)             ->  what the command prints

Reading the files is spline_cli.analysis.outputs; whole folders are
spline_cli.analysis.folders.

A value agrees when |actual - expected| <= atol + rtol * |expected| (numpy's
``isclose`` convention, with EXPECTED as the reference); the defaults
rtol = atol = 0 ask for exact equality.  Different curve counts, curve ids,
columns or row counts, and an SVG curve drawn with other commands (a path
of Beziers against a polyline), are differences too, reported as such: the
values the two files have in common are still compared.  SVG drawing
attributes (outputs.DOCUMENT_ATTRIBUTES, CURVE_ATTRIBUTES, the background
and the overlays present) are a kind of difference of their own, which
``attributes=False`` leaves out.

CSV is compared a block of rows at a time, so memory stays that of a block
whatever the size of the files; the first differing values, the counts and
the largest deviation are the same as for the whole file at once.
"""

from __future__ import annotations

import math
import re
from contextlib import ExitStack
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Any

import numpy as np

from spline_cli.analysis.outputs import (
    NUMERIC_ATTRIBUTES,
    Column,
    CsvOutput,
    CurveTable,
    Output,
    Run,
    csv_blocks,
    parse_output,
)
from spline_cli.readers.shapes import NUMBER
from spline_cli.readers.sources import detect_format, opened
from spline_cli.readers.table import FIRST_BLOCK_BYTES, blocks_of

__all__ = ["Column", "Comparison", "CurveTable", "FormatMismatch", "Output", "ValueDifference", "compare",
           "compare_csv", "compare_data", "curve_name", "diff_files", "parse_output", "report_lines"]

#: Differing values (and attribute differences) listed by default before "... and N more".
DEFAULT_LISTED = 10
#: Rows of one curve compared at a time in a streamed CSV comparison.
BLOCK_ROWS = 1 << 13


class FormatMismatch(ValueError):
    """The two files are in different formats (a usage error)."""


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
        """|actual - expected|: inf where the difference of two finite values overflows."""
        return abs(self.actual - self.expected)

    @property
    def half_deviation(self) -> float:
        """|actual - expected| / 2, finite for any two finite values: what the
        largest deviation is chosen by (the same rule as Compare.values')."""
        whole = abs(self.actual - self.expected)
        return whole * 0.5 if math.isfinite(whole) else abs(self.actual * 0.5 - self.expected * 0.5)

    def deviation_text(self, spec: str = "") -> str:
        """The deviation formatted with ``spec`` ('' the shortest round trip),
        shown exactly where it overflows a double (1.7e308 against -1.7e308:
        3.4e+308, not inf)."""
        whole = self.deviation
        if math.isfinite(whole) or not (math.isfinite(self.actual) and math.isfinite(self.expected)):
            return format(whole, spec) if spec else repr(whole)
        return format(Decimal(repr(self.half_deviation)) * 2, spec or "g")


@dataclass
class Comparison:
    """The outcome of comparing two outputs.

    structure: messages for differences in shape (curve counts, ids, columns,
    row counts, drawing commands); attributes: the first messages for
    differing SVG drawing attributes, attribute_differences how many there
    are; listed: the first differing values, in file order; differing: how
    many values differ in all; compared: how many value pairs were compared;
    largest: the pair with the largest absolute deviation among all
    compared, the first in file order among equals (None when nothing was
    compared).
    """

    rtol: float
    atol: float
    structure: list[str] = field(default_factory=list)
    attributes: list[str] = field(default_factory=list)
    attribute_differences: int = 0
    listed: list[ValueDifference] = field(default_factory=list)
    differing: int = 0
    compared: int = 0
    largest: ValueDifference | None = None

    @property
    def equal(self) -> bool:
        return not self.structure and self.differing == 0 and self.attribute_differences == 0


def curve_name(index: int, label: Any) -> str:
    """``curve 2``, or ``curve 2 ('left')`` when the id is not the position."""
    if str(label) == str(index):
        return f"curve {index}"
    return f"curve {index} ({label!r})"


def _count(number: int, noun: str) -> str:
    return f"{number} {noun}" + ("" if number == 1 else "s")


# ---------------------------------------------------------------- values


class _Tally:
    """Adds compared values and attribute checks to a Comparison, keeping
    the first ``listed`` differences (None: all)."""

    def __init__(self, result: Comparison, listed: int | None) -> None:
        self.result, self.listed = result, listed

    def values(self, index: int, label: Any, first_row: int, names: list[str], wanted: np.ndarray,
               got: np.ndarray, lines: np.ndarray | None, valid: np.ndarray | None = None) -> None:
        """Compare a block of rows of one curve from row ``first_row`` on:
        expected and actual values (rows, len(names)), the file line of each
        row (or None), and which entries hold values (None: all; the rest
        are padding).  Differing values are listed row by row, then column
        by column; the largest deviation is the first in that order among
        equals, so no block size changes which one it is."""
        if wanted.size == 0:
            return
        result = self.result
        with np.errstate(over="ignore", invalid="ignore"):
            deviation = np.abs(got - wanted)
            allowed = result.atol + result.rtol * np.abs(wanted)
            # the largest is chosen by half the deviation, which no two finite values overflow
            half = np.where(np.isfinite(deviation), deviation * 0.5, np.abs(got * 0.5 - wanted * 0.5))
        if valid is not None:
            deviation = np.where(valid, deviation, -1.0)  # padding: never bad, never the largest
            half = np.where(valid, half, -1.0)
        rows, columns = np.nonzero(deviation > allowed)
        result.compared += wanted.size if valid is None else int(np.count_nonzero(valid))
        result.differing += len(rows)
        row, column = divmod(int(np.argmax(half)), half.shape[1])
        if half[row, column] >= 0.0 and (result.largest is None
                                         or half[row, column] > result.largest.half_deviation):
            result.largest = _difference(index, label, first_row, names, wanted, got, lines, row, column)
        room = len(rows) if self.listed is None else max(0, self.listed - len(result.listed))
        for row, column in zip(rows[:room].tolist(), columns[:room].tolist(), strict=True):
            result.listed.append(_difference(index, label, first_row, names, wanted, got, lines, row, column))

    def attribute(self, message: str) -> None:
        """One differing drawing attribute."""
        self.result.attribute_differences += 1
        if self.listed is None or len(self.result.attributes) < self.listed:
            self.result.attributes.append(message)


def _difference(index: int, label: Any, first_row: int, names: list[str], wanted: np.ndarray, got: np.ndarray,
                lines: np.ndarray | None, row: int, column: int) -> ValueDifference:
    line = int(lines[row]) if lines is not None else None
    return ValueDifference(index, label, first_row + row, names[column], float(wanted[row, column]),
                           float(got[row, column]), line)


# ---------------------------------------------------------------- outputs in memory


def compare(expected: Output, actual: Output, rtol: float = 0.0, atol: float = 0.0,
            listed: int | None = DEFAULT_LISTED, attributes: bool = True) -> Comparison:
    """Compare every value EXPECTED and ACTUAL have in common, and their shape
    (and, with ``attributes``, SVG drawing attributes).

    listed: how many differing values to keep in ``Comparison.listed``
    (None keeps all); the counts and the largest deviation cover all.
    """
    result = Comparison(rtol, atol)
    tally = _Tally(result, listed)
    if len(expected.curves) != len(actual.curves):
        result.structure.append(
            f"curve count: expected {_count(len(expected.curves), 'curve')},"
            f" actual {_count(len(actual.curves), 'curve')}"
        )
    if attributes:
        _compare_attributes(tally, "", expected.attributes, actual.attributes)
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
            result.structure.append(_columns_message(where, left_names, right_names))
        limit = _drawn_alike(result, prefix, left, right)
        counts: set[tuple[int, int]] = set()
        names = [column for column in left.columns if column in right.columns]
        shared = []
        for column in names:
            rows_expected, rows_actual = len(left.columns[column].values), len(right.columns[column].values)
            shared.append(min(rows_expected, rows_actual, limit if limit is not None else rows_expected))
            if limit is None and rows_expected != rows_actual:
                counts.add((rows_expected, rows_actual))
        if names:
            tally.values(index, left.label, 0, names, *_side_by_side(left, right, names, shared))
        for rows_expected, rows_actual in sorted(counts):
            result.structure.append(_rows_message(prefix, rows_expected, rows_actual))
        if attributes:
            _compare_attributes(tally, f"{name}: ", left.attributes, right.attributes)
    return result


def _side_by_side(left: CurveTable, right: CurveTable, names: list[str], shared: list[int]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """The first ``shared`` values of each column ``names`` of both curves as
    (rows, columns) arrays, the lines of the rows, and which entries are
    values: None when every column shares as many rows, else a mask (a JSON
    key may hold fewer numbers than the points; the rest is padding)."""
    rows = max(shared)
    wanted, got = np.zeros((rows, len(names))), np.zeros((rows, len(names)))
    for position, (name, count) in enumerate(zip(names, shared, strict=True)):
        wanted[:count, position] = left.columns[name].values[:count]
        got[:count, position] = right.columns[name].values[:count]
    lines = left.columns[names[0]].lines
    lines = lines[:rows] if lines is not None and len(lines) >= rows else None
    valid = None
    if min(shared) != rows:
        valid = np.arange(rows)[:, None] < np.array(shared)[None, :]
    return wanted, got, lines, valid


def _columns_message(where: str, left_names: tuple[str, ...], right_names: tuple[str, ...]) -> str:
    common = [column for column in left_names if column in right_names]
    return (f"{where}columns: expected {','.join(left_names) or 'none'}, actual {','.join(right_names) or 'none'}"
            + (f" (comparing {','.join(common)})" if common else ""))


def _rows_message(prefix: str, rows_expected: int, rows_actual: int) -> str:
    shared = min(rows_expected, rows_actual)
    return (f"{prefix}row count: expected {_count(rows_expected, 'row')}, actual {_count(rows_actual, 'row')}"
            f" (comparing the first {shared})")


def _drawn_alike(result: Comparison, prefix: str, left: CurveTable, right: CurveTable) -> int | None:
    """For SVG curves: None when the drawing commands agree on the rows both
    have, else the first row where they part (reported; the values are
    compared up to it)."""
    if left.commands is None or right.commands is None:
        return None
    shared = min(len(left.commands), len(right.commands))
    if left.commands[:shared] == right.commands[:shared]:
        return None
    ours = np.frombuffer(left.commands[:shared].encode("ascii"), dtype=np.uint8)
    theirs = np.frombuffer(right.commands[:shared].encode("ascii"), dtype=np.uint8)
    row = int(np.flatnonzero(ours != theirs)[0])
    result.structure.append(
        f"{prefix}drawn differently from row {row} ({left.commands[row]} against {right.commands[row]}):"
        f" expected {_drawing(left)}, actual {_drawing(right)} (comparing the first {_count(row, 'row')})"
    )
    return row


#: The drawing commands of outputs.PATH_ARITY, as the report names them (rows per command).
_COMMAND_NAMES = {"M": ("moveto", 1), "L": ("line", 1), "C": ("cubic Bezier", 3), "Q": ("quadratic Bezier", 2),
                  "Z": ("closepath", 1)}


def _drawing(curve: CurveTable) -> str:
    """``a <polyline> of 481 points``, ``a <path> of 1 moveto and 30 cubic Beziers``."""
    commands = curve.commands or ""
    if curve.element != "path":
        return f"a <{curve.element}> of {_count(len(commands) - commands.count('Z'), 'point')}"
    parts = [_count(commands.count(letter) // rows, name)
             for letter, (name, rows) in _COMMAND_NAMES.items() if letter in commands]
    listed = ", ".join(parts[:-1]) + " and " + parts[-1] if len(parts) > 1 else (parts or ["nothing"])[0]
    return f"a <path> of {listed}"


_NUMBER_PATTERN = re.compile(NUMBER)


def _compare_attributes(tally: _Tally, where: str, expected: dict[str, str], actual: dict[str, str]) -> None:
    """Every attribute either side has: the same text, or (NUMERIC_ATTRIBUTES)
    the same text around numbers that agree within the tolerance."""
    for name in dict.fromkeys([*expected, *actual]):
        wanted, got = expected.get(name), actual.get(name)
        if wanted == got or (wanted is not None and got is not None and name in NUMERIC_ATTRIBUTES
                             and _numbers_agree(wanted, got, tally.result)):
            continue
        shown = [repr(value) if value is not None else "none" for value in (wanted, got)]
        tally.attribute(f"{where}{name}: expected {shown[0]}, actual {shown[1]}")


def _numbers_agree(wanted: str, got: str, result: Comparison) -> bool:
    if _NUMBER_PATTERN.split(wanted) != _NUMBER_PATTERN.split(got):
        return False  # the text between the numbers differs (units, separators, words)
    expected = np.array([float(number) for number in _NUMBER_PATTERN.findall(wanted)])
    actual = np.array([float(number) for number in _NUMBER_PATTERN.findall(got)])
    if expected.shape != actual.shape:
        return False
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.all(np.abs(actual - expected) <= result.atol + result.rtol * np.abs(expected)))


# ---------------------------------------------------------------- CSV, streamed


class _Curves:
    """A CsvOutput's rows curve by curve: ``next_curve()`` moves to the next
    curve (``label``), ``take(n)`` gives its next min(n, rows left) rows."""

    def __init__(self, output: CsvOutput) -> None:
        self._runs = output.runs()
        self._width = len(output.names)
        self._run: Run | None = None
        self._offset = 0
        self._pending: Run | None = None  # the first run of the next curve
        self._started = False
        self.label: Any = None

    def next_curve(self) -> bool:
        """Move to the next curve (past what is left of this one); False at
        the end.  A header without rows is one curve without rows."""
        self.skip()
        run = self._pending if self._pending is not None else next(self._runs, None)
        self._pending = None
        if run is None:
            if self._started:
                return False
            self.label, self._started = 0, True
            return True
        self._run, self._offset, self.label, self._started = run, 0, run.label, True
        return True

    def take(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """The next rows of this curve: values (m, columns) and their lines
        (m,), m = min(count, the rows it has left)."""
        values, lines = [], []
        while count > 0 and self._run is not None:
            left = len(self._run.values) - self._offset
            if left == 0:
                run = next(self._runs, None)
                if run is None or run.label != self.label:
                    self._run, self._pending = None, run
                    break
                self._run, self._offset = run, 0
                continue
            step = min(count, left)
            values.append(self._run.values[self._offset:self._offset + step])
            lines.append(self._run.lines[self._offset:self._offset + step])
            self._offset += step
            count -= step
        if not values:
            return np.empty((0, self._width)), np.empty(0, dtype=int)
        if len(values) == 1:
            return values[0], lines[0]
        return np.concatenate(values), np.concatenate(lines)

    def skip(self) -> int:
        """Pass the rest of this curve; how many rows it had left."""
        rows = 0
        while True:
            taken = len(self.take(BLOCK_ROWS)[0])
            rows += taken
            if taken < BLOCK_ROWS:
                return rows

    def count_rest(self) -> int:
        """Pass every curve after this one; how many there were."""
        count = 0
        while self.next_curve():
            count += 1
        return count


def compare_csv(expected: CsvOutput, actual: CsvOutput, rtol: float = 0.0, atol: float = 0.0,
                listed: int | None = DEFAULT_LISTED) -> Comparison:
    """``compare`` for two CSV outputs read a block of rows at a time: the
    same messages, counts and listed values in the memory of a block."""
    result = Comparison(rtol, atol)
    tally = _Tally(result, listed)
    left_names, right_names = tuple(expected.names), tuple(actual.names)
    common = [name for name in left_names if name in right_names]
    left_at = [left_names.index(name) for name in common]
    right_at = [right_names.index(name) for name in common]
    notes: list[tuple[str, int, Any, str]] = []  # ("id" | "columns" | "rows", curve, label, message)
    left, right = _Curves(expected), _Curves(actual)
    index = 0
    while True:
        has_left, has_right = left.next_curve(), right.next_curve()
        if not (has_left and has_right):
            curves = (index + has_left + (left.count_rest() if has_left else 0),
                      index + has_right + (right.count_rest() if has_right else 0))
            break
        label = left.label
        if label != right.label:
            notes.append(("id", index, label, f"id: expected {label!r}, actual {right.label!r}"))
        if index == 0 and left_names != right_names:
            notes.append(("columns", index, label, _columns_message("", left_names, right_names)))
        rows = [0, 0]
        while True:
            (wanted, lines), (got, _) = left.take(BLOCK_ROWS), right.take(BLOCK_ROWS)
            shared = min(len(wanted), len(got))
            if common and shared:
                tally.values(index, label, rows[0], common, wanted[:shared, left_at], got[:shared, right_at],
                             lines[:shared])
            rows[0] += len(wanted)
            rows[1] += len(got)
            if len(wanted) < BLOCK_ROWS or len(got) < BLOCK_ROWS:  # one curve (or both) ended
                rows[0] += left.skip() if len(wanted) == BLOCK_ROWS else 0
                rows[1] += right.skip() if len(got) == BLOCK_ROWS else 0
                break
        if rows[0] != rows[1] and common:
            notes.append(("rows", index, label, _rows_message("", rows[0], rows[1])))
        index += 1
    if curves[0] != curves[1]:
        result.structure.append(f"curve count: expected {_count(curves[0], 'curve')},"
                                f" actual {_count(curves[1], 'curve')}")
    several = max(curves) > 1
    for kind, curve, label, message in notes:
        # the curve's name as compare() gives it: ids always, row counts with several curves
        named = kind == "id" or (kind == "rows" and several)
        result.structure.append(f"{curve_name(curve, label)}: {message}" if named else message)
    return result


# ---------------------------------------------------------------- the report


def _where(difference: ValueDifference) -> str:
    text = f"{curve_name(difference.curve, difference.label)}, row {difference.row}"
    if difference.line is not None:
        text += f" (line {difference.line})"
    return f"{text}, column {difference.column}"


def _relative(difference: ValueDifference) -> str:
    if difference.expected == 0.0:
        return ""
    return f", relative {difference.half_deviation / abs(difference.expected) * 2:.3g}"


def report_lines(comparison: Comparison, expected_name: str, actual_name: str) -> list[str]:
    """What ``spline-cli diff`` prints when the files differ (nothing if
    equal): the shape differences, the drawing attributes (``attribute:``),
    the first differing values, then the largest deviation and the counts."""
    if comparison.equal:
        return []
    lines = [f"{expected_name} and {actual_name} differ:"]
    lines += [f"  {message}" for message in comparison.structure]
    lines += [f"  attribute: {message}" for message in comparison.attributes]
    more = comparison.attribute_differences - len(comparison.attributes)
    if more > 0:
        lines.append(f"  ... and {more} more differing attribute{'s' if more != 1 else ''}")
    for difference in comparison.listed:
        lines.append(
            f"  {_where(difference)}: expected {difference.expected!r}, actual {difference.actual!r}"
            f" (deviation {difference.deviation_text('.3g')})"
        )
    more = comparison.differing - len(comparison.listed)
    if more > 0:
        lines.append(f"  ... and {more} more differing value{'s' if more != 1 else ''}")
    tolerance = f"rtol {comparison.rtol:g}, atol {comparison.atol:g}"
    summary = f"{comparison.differing} of {comparison.compared} compared values differ ({tolerance})"
    if comparison.attribute_differences:
        count = comparison.attribute_differences
        summary += f"; {_count(count, 'drawing attribute')} differ{'s' if count == 1 else ''}"
    largest = comparison.largest
    if largest is None:
        lines.append(f"  largest deviation: none (no values in common); {summary}")
    else:
        lines.append(
            f"  largest deviation: {largest.deviation_text()}{_relative(largest)} at {_where(largest)}"
            f" (expected {largest.expected!r}, actual {largest.actual!r}); {summary}"
        )
    return lines


# ---------------------------------------------------------------- files


def diff_files(expected_path: str, actual_path: str, rtol: float = 0.0, atol: float = 0.0,
               fmt: str | None = None, listed: int | None = DEFAULT_LISTED,
               attributes: bool = True) -> tuple[str, str, Comparison]:
    """Read both files (``-`` is standard input) and compare them: their
    display names and the Comparison.  CSV is streamed; formats must agree.

    FormatMismatch says the formats differ (a usage error: compare CSV with
    CSV); a DataError that a file is unreadable or malformed.
    """
    with ExitStack() as stack:
        sources = [stack.enter_context(opened(path)) for path in (expected_path, actual_path)]
        starts = [source.read(FIRST_BLOCK_BYTES) for source in sources]
        formats = [fmt or detect_format(None if path == "-" else path, start, output=True)
                   for path, start in zip((expected_path, actual_path), starts, strict=True)]
        names = [source.name for source in sources]
        if formats[0] != formats[1]:
            raise FormatMismatch(
                f"cannot compare {formats[0].upper()} ({names[0]}) with {formats[1].upper()} ({names[1]}):"
                " compare outputs of the same format"
            )
        if formats[0] == "csv":
            expected, actual = (CsvOutput(csv_blocks(source, start), source.name)
                                for source, start in zip(sources, starts, strict=True))
            return names[0], names[1], compare_csv(expected, actual, rtol, atol, listed)
        data = [start + source.read() for source, start in zip(sources, starts, strict=True)]
    return names[0], names[1], compare_data(data[0], data[1], names, formats[0], rtol, atol, listed, attributes)


def compare_data(expected: bytes, actual: bytes, names: list[str], fmt: str, rtol: float = 0.0, atol: float = 0.0,
                 listed: int | None = DEFAULT_LISTED, attributes: bool = True) -> Comparison:
    """Compare two whole outputs of format ``fmt`` already in memory
    (``names``: how messages name them)."""
    if fmt == "csv":
        return compare_csv(CsvOutput(blocks_of(expected), names[0]), CsvOutput(blocks_of(actual), names[1]),
                           rtol, atol, listed)
    return compare(parse_output(expected, names[0], fmt), parse_output(actual, names[1], fmt), rtol, atol, listed,
                   attributes)
