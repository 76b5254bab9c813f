"""spline-cli's outputs read back, for ``spline-cli diff`` (docs/reference.md
section 12): what a golden check compares.

    CsvOutput(blocks, name)        the writers' CSV a block of lines at a time:
                                   the header, then runs of rows of one curve
    parse_output(data, name, fmt)  a whole output in memory, as an Output:
                                   curves, each a set of named columns

- CSV: a header row, one row per sample, a leading ``curve`` column when
  there are several curves (the rows of one curve are consecutive).  Plain
  blocks go through numpy's C parser; a block it refuses is read again
  record by record, which is where messages get their line and column.
- JSON: ``{"curves": [{"id": ..., "points": [[x, y], ...], ...}]}``; every
  other key of a curve holding a list of numbers (or of number lists) is a
  column as well.
- SVG: what is drawn.  The curves are the ``<polyline>``, ``<polygon>`` and
  ``<path>`` elements of class ``curve`` (when none has it, every one of
  them outside spline-cli's overlay groups), labelled by their ``<title>``.
  Each is its drawn points (a path's Bezier control points are exact, a
  polyline is a moveto and line-tos) in the root's user space, after the
  transforms of the element and its ancestors, with the drawing command of
  each point; beside them, the drawing attributes (DOCUMENT_ATTRIBUTES,
  CURVE_ATTRIBUTES, the background and which overlays are present).

Files are decoded and their JSON and XML parsed by the read layer
(spline_cli.readers), as convert reads its input: the same limits and
messages, and an SVG with entity declarations is refused.
"""

from __future__ import annotations

import csv
import math
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError, shortened
from spline_cli.common.names import OUTPUT_FORMATS, coordinate_names
from spline_cli.readers.jsonin import load_json
from spline_cli.readers.safexml import parse_xml
from spline_cli.readers.shapes import (
    NOT_DRAWN,
    apply_transform,
    compose_transforms,
    number_pairs,
    parse_transform,
    path_tokens,
    svg_element,
)
from spline_cli.readers.sources import decode_block, decode_text, drop_byte_order_mark
from spline_cli.readers.svgdrawing import SVG_NAMESPACE
from spline_cli.readers.svgtransform import IDENTITY
from spline_cli.readers.table import blocks_of, iter_blocks, parse_number

#: spline-cli's overlay groups (writers/svg.py), by class.  They are drawn
#: from the curves, so only their presence is compared (an attribute).
OVERLAY_GROUPS = ("curvature", "control-polygon", "control-points", "joints", "tangents")
#: The root's drawing attributes; with "background" (the fill of the
#: background rectangle) and "overlays" (the overlay groups present).
DOCUMENT_ATTRIBUTES = ("width", "height", "viewBox")
#: A curve's drawing attributes, its own or inherited from its groups.
CURVE_ATTRIBUTES = ("stroke", "stroke-width", "stroke-dasharray", "stroke-linecap", "stroke-linejoin",
                    "stroke-opacity", "fill", "opacity")
#: Attributes whose numbers are compared with the tolerance (the others as text).
NUMERIC_ATTRIBUTES = frozenset({"width", "height", "viewBox", "stroke-width", "stroke-dasharray",
                                "stroke-opacity", "opacity"})
#: How many numbers each path command takes; a command's points are rows
#: with their drawing command: M, L (also for H and V), C (3 rows, also for
#: S), Q (2 rows, also for T) and Z (the point it closes to).
PATH_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "Z": 0}
#: Bytes of CSV read at a time: two files compared side by side hold a block
#: each (and its numbers), whatever their size.
CSV_BLOCK_BYTES = 1 << 18
#: Labels longer than this send a CSV block to the record-by-record parser.
_FAST_LABEL_BYTES = 16
#: The bytes of plain CSV numbers, commas and line ends.
_PLAIN_BYTES = b"0123456789eE+-.,\n"
#: str.translate table deleting the characters of a plain points attribute.
_NOT_PLAIN_POINTS = dict.fromkeys(map(ord, "0123456789eE+-., \t\r\n"))


@dataclass
class Column:
    """One column of one curve: values (rows,) and, for CSV, the file line of
    each row (for messages)."""

    values: np.ndarray
    lines: np.ndarray | None = None


@dataclass
class CurveTable:
    """One curve of an output: its label and named columns, in file order.

    SVG only: ``commands`` holds the drawing command of each row (one letter
    per row, PATH_ARITY), ``element`` the element's name and ``attributes``
    its drawing attributes (CURVE_ATTRIBUTES).
    """

    label: Any
    columns: dict[str, Column] = field(default_factory=dict)
    commands: str | None = None
    element: str | None = None
    attributes: dict[str, str] = field(default_factory=dict)

    @property
    def rows(self) -> int:
        return max((len(column.values) for column in self.columns.values()), default=0)


@dataclass
class Output:
    """A parsed output file: its display name, format, curves and (SVG) the
    document's drawing attributes."""

    name: str
    fmt: str
    curves: list[CurveTable]
    attributes: dict[str, str] = field(default_factory=dict)


def parse_output(data: bytes, name: str, fmt: str) -> Output:
    """Parse the bytes of an output in format ``fmt``; errors name the file."""
    if fmt not in OUTPUT_FORMATS:
        raise ValueError(f"unknown output format {shortened(fmt)}")
    if fmt == "csv":
        return Output(name, fmt, parse_csv_output(data, name))
    try:
        text = decode_text(data)
        if fmt == "json":
            return Output(name, fmt, parse_json_output(text))
        curves, attributes = parse_svg_output(text)
    except DataError as error:
        raise error.located(name) from None
    return Output(name, fmt, curves, attributes)


# ---------------------------------------------------------------- CSV


@dataclass
class Run:
    """Consecutive rows of one curve from one block: the curve's label,
    values (rows, columns) and the file line of each row (rows,)."""

    label: Any
    values: np.ndarray
    lines: np.ndarray


class CsvOutput:
    """The writers' CSV, fed a block of whole lines at a time, so that a file
    of any size is read in the memory of a block: ``names`` are the value
    columns of the header, ``runs()`` the rows.  A curve is a maximal
    sequence of rows with the same ``curve`` field (label 0 without that
    column).  Errors name the file (``name``), the line and the column."""

    def __init__(self, blocks: Iterable[bytes], name: str) -> None:
        self.name = name
        self.names: list[str] = []
        self.has_curve = False
        self._blocks = _whole_records(iter(blocks))
        self._next_line = 1
        self._header = False
        self._early: list[Run] = []  # rows of the blocks that held the header
        while not self._header:
            raw = next(self._blocks, None)
            if raw is None:
                raise DataError("empty file: expected a header row such as x,y", source=name)
            self._early += self._parse(raw)

    def runs(self) -> Iterator[Run]:
        """The rows in file order, a block at a time (no run is empty; two
        runs in a row may belong to the same curve)."""
        early, self._early = self._early, []
        yield from early
        for raw in self._blocks:
            yield from self._parse(raw)

    def _parse(self, raw: bytes) -> list[Run]:
        first_line = self._next_line
        self._next_line += raw.count(b"\n")
        try:
            if first_line == 1:
                raw = drop_byte_order_mark(raw)
            if not self._header:
                raw, first_line = self._split_header(decode_block(raw, first_line), first_line)
            runs = self._parse_plain(raw, first_line) if self._header else None
            if runs is None:
                runs = self._parse_records(decode_block(raw, first_line), first_line)
            return runs
        except DataError as error:
            raise error.located(self.name) from None

    def _split_header(self, text: str, first_line: int) -> tuple[bytes, int]:
        """Read the header from the start of a block if it is there; the rest
        of the block (for the row parsers) and the line it starts on."""
        lines = text.splitlines(keepends=True)
        reader = csv.reader(lines)
        line = first_line
        try:
            for fields in reader:
                number, line = line, first_line + reader.line_num
                if any(entry.strip() for entry in fields):
                    self._read_header(fields, number)
                    break
        except csv.Error as error:
            raise DataError(f"malformed CSV: {error}", line=line) from None
        return "".join(lines[line - first_line:]).encode("utf-8"), line

    def _parse_plain(self, raw: bytes, first_line: int) -> list[Run] | None:
        """A block of plain rows, its numbers parsed by numpy in one call; None
        when the block needs the record parser: quotes, blank lines, spaces,
        long labels, a row with another field count, anything numpy cannot
        read in full or reads as not finite (the record parser reports it)."""
        if b'"' in raw or b"\n\n" in raw or b"\n\r\n" in raw or raw.startswith((b"\n", b"\r\n")):
            return None
        rows = raw.count(b"\n") + (not raw.endswith(b"\n"))
        if rows == 0:
            return []
        cuts = None
        if self.has_curve:
            cuts = _label_cuts(np.frombuffer(raw, dtype=np.uint8), rows)
            if cuts is None:
                return None
            starts, ends, changes = cuts
            inside = np.zeros(len(raw) + 1, dtype=np.int8)  # +1 from a label's start, -1 after its comma
            inside[starts] += 1
            inside[ends + 1] -= 1
            values = np.frombuffer(raw, dtype=np.uint8)[np.cumsum(inside[:-1], dtype=np.int8) == 0].tobytes()
        else:
            values = raw
        table = _plain_numbers(values, rows, len(self.names))
        if table is None:
            return None
        lines = np.arange(first_line, first_line + rows)
        if cuts is None:
            return [Run(0, table, lines)]
        bounds = [*changes.tolist(), rows]
        try:
            labels = [raw[starts[start]:ends[start]].decode("utf-8") for start in bounds[:-1]]
        except UnicodeDecodeError:
            return None
        return [Run(label, table[start:stop], lines[start:stop])
                for label, start, stop in zip(labels, bounds[:-1], bounds[1:], strict=True)]

    def _parse_records(self, text: str, first_line: int) -> list[Run]:
        """A block record by record (csv.reader: quoted fields, exact locations)."""
        reader = csv.reader(text.splitlines(keepends=True))
        runs: list[Run] = []
        label: Any = None
        rows: list[list[float]] = []
        row_lines: list[int] = []
        line = first_line  # where the next record starts (a quoted field may span lines)

        def flush() -> None:
            if rows:
                values = np.array(rows, dtype=float).reshape(-1, len(self.names))
                runs.append(Run(label, values, np.array(row_lines, dtype=int)))
                rows.clear()
                row_lines.clear()

        try:
            for fields in reader:
                number, line = line, first_line + reader.line_num
                if not any(entry.strip() for entry in fields):
                    continue
                width = len(self.names) + self.has_curve
                if len(fields) != width:
                    raise DataError(f"expected {width} fields like the header, found {len(fields)}", line=number)
                row_label = fields[0] if self.has_curve else 0
                if row_label != label:
                    flush()
                    label = row_label
                rows.append([parse_number(fields[column].strip(), number, column + 1)
                             for column in range(self.has_curve, width)])
                row_lines.append(number)
        except csv.Error as error:
            raise DataError(f"malformed CSV: {error}", line=line) from None
        flush()
        return runs

    def _read_header(self, fields: list[str], line: int) -> None:
        header = [entry.strip() for entry in fields]
        if any(not entry for entry in header):
            raise DataError("header has an empty column name", line=line)
        if len(set(header)) != len(header):
            raise DataError("header repeats a column name", line=line)
        self.has_curve = header[0].lower() == "curve"
        self.names = header[1:] if self.has_curve else header
        if not self.names:
            raise DataError("header has no value columns", line=line)
        self._header = True


class _Capped:
    """A binary stream whose reads give at most CSV_BLOCK_BYTES."""

    def __init__(self, stream: Any) -> None:
        self.stream = stream

    def read(self, size: int = -1) -> bytes:
        return self.stream.read(CSV_BLOCK_BYTES if size < 0 else min(size, CSV_BLOCK_BYTES))


def csv_blocks(stream: Any, first: bytes = b"") -> Iterator[bytes]:
    """Blocks of whole lines from a binary stream, each from a read of at
    most CSV_BLOCK_BYTES (readers.table.iter_blocks); ``first`` is what was
    already read from it."""
    return iter_blocks(_Capped(stream), first)


def _whole_records(blocks: Iterator[bytes]) -> Iterator[bytes]:
    """Blocks of whole lines joined where a quoted field runs on past a
    block's end (an odd count of quotes), so that every block holds whole
    records."""
    carry = b""
    for raw in blocks:
        raw = carry + raw
        if raw.count(b'"') % 2:
            carry = raw
            continue
        carry = b""
        yield raw
    if carry:
        yield carry


def _plain_numbers(values: bytes, rows: int, width: int) -> np.ndarray | None:
    """``rows`` lines of ``width`` comma-separated numbers as (rows, width)
    floats (numpy's fromstring: correctly rounded, as float() is), or None
    unless every line has exactly ``width`` fields that are all plain finite
    numbers."""
    if values.endswith(b"\n"):
        values = values[:-1]
    values = values.replace(b"\r\n", b"\n")
    if values.translate(None, _PLAIN_BYTES):
        return None  # spaces, letters (nan, inf), a lone CR, ...: the record parser decides
    codes = np.frombuffer(values, dtype=np.uint8)
    line_of_comma = np.searchsorted(np.flatnonzero(codes == 10), np.flatnonzero(codes == 44))
    if not np.array_equal(np.bincount(line_of_comma, minlength=rows), np.full(rows, width - 1)):
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a field fromstring cannot read to its end
            numbers = np.fromstring(values.replace(b"\n", b","), dtype=float, sep=",")
    except (ValueError, DeprecationWarning):
        return None
    if numbers.size != rows * width or not np.isfinite(numbers).all():
        return None
    return numbers.reshape(rows, width)


def _label_cuts(buffer: np.ndarray, rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Where each row's label starts and where its comma is, and the rows
    where the label changes (0 first), for a block without quotes; None when
    a row has no comma or a label is long (the record parser takes those)."""
    newlines = np.flatnonzero(buffer == 10)
    line_ends = newlines if len(newlines) == rows else np.append(newlines, len(buffer))
    starts = np.empty(rows, dtype=np.int64)
    starts[0] = 0
    starts[1:] = line_ends[:-1] + 1
    commas = np.flatnonzero(buffer == 44)
    first = np.searchsorted(commas, starts)
    if first[-1] >= len(commas):
        return None
    ends = commas[first]
    if (ends >= line_ends).any():
        return None
    lengths = ends - starts
    longest = int(lengths.max())
    if longest > _FAST_LABEL_BYTES:
        return None
    offsets = np.arange(longest, dtype=np.int64)
    padded = np.where(offsets < lengths[:, None], buffer[np.minimum(starts[:, None] + offsets, len(buffer) - 1)], 0)
    changed = (lengths[1:] != lengths[:-1]) | (padded[1:] != padded[:-1]).any(axis=1)
    return starts, ends, np.concatenate(([0], np.flatnonzero(changed) + 1))


def parse_csv_output(data: bytes | str, name: str | None = None) -> list[CurveTable]:
    """The writers' CSV in memory: one CurveTable per curve (a header alone
    is one curve without rows)."""
    output = CsvOutput(blocks_of(data.encode("utf-8") if isinstance(data, str) else data), name)
    groups: list[tuple[Any, list[np.ndarray], list[np.ndarray]]] = []
    for run in output.runs():
        if not groups or groups[-1][0] != run.label:
            groups.append((run.label, [], []))
        groups[-1][1].append(run.values)
        groups[-1][2].append(run.lines)
    if not groups:
        return [CurveTable(0, {name: Column(np.empty(0), np.empty(0, dtype=int)) for name in output.names})]
    curves = []
    for label, blocks, lines in groups:
        values, numbers = np.concatenate(blocks), np.concatenate(lines)
        curves.append(CurveTable(label, {column: Column(values[:, position], numbers)
                                         for position, column in enumerate(output.names)}))
    return curves


# ---------------------------------------------------------------- JSON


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


# ---------------------------------------------------------------- SVG


@dataclass
class _Shape:
    """A drawn polyline, polygon or path: the element, its name, the map to
    the root's user space and its drawing attributes as inherited."""

    element: Any
    name: str
    transform: tuple[float, ...]
    attributes: dict[str, str]


def parse_svg_output(text: str) -> tuple[list[CurveTable], dict[str, str]]:
    """The drawn curves of an SVG (columns x, y in user space, with their
    drawing commands) and the document's drawing attributes."""
    root, lines = parse_xml(text, "SVG")
    if _svg_name(root.tag) != "svg":
        raise DataError(f"not an SVG document: the root element is <{root.tag}>, not <svg>")
    shapes, overlays, background = _drawn(root, lines)
    chosen = [shape for shape in shapes if "curve" in (shape.element.get("class") or "").split()] or shapes
    if not chosen:
        raise DataError("no <polyline>, <polygon> or <path> in the SVG: nothing to compare")
    counts: dict[str, int] = {}
    curves = []
    for index, shape in enumerate(chosen):
        counts[shape.name] = counts.get(shape.name, 0) + 1
        where = svg_element(shape.element, shape.name, counts[shape.name], lines.get(shape.element))
        points, commands = _drawn_points(shape, where)
        points = apply_transform(shape.transform, points, where)
        title = next((child.text for child in shape.element if _svg_name(child.tag) == "title"), None)
        curves.append(CurveTable(
            title if title is not None else index,
            {"x": Column(points[:, 0]), "y": Column(points[:, 1])},
            commands=commands,
            element=shape.name,
            attributes={name: shape.attributes[name] for name in CURVE_ATTRIBUTES if name in shape.attributes},
        ))
    attributes = {name: root.get(name) for name in DOCUMENT_ATTRIBUTES if root.get(name) is not None}
    if background is not None:
        attributes["background"] = background
    if overlays:
        attributes["overlays"] = " ".join(dict.fromkeys(overlays))
    return curves, attributes


def _svg_name(tag: Any) -> str | None:
    """An SVG element's name (SVG namespace or none), else None (comments,
    processing instructions, other namespaces)."""
    if not isinstance(tag, str):
        return None
    if tag.startswith(SVG_NAMESPACE):
        return tag[len(SVG_NAMESPACE):]
    return None if tag.startswith("{") else tag


def _drawn(root: Any, lines: dict[Any, int]) -> tuple[list[_Shape], list[str], str | None]:
    """Every drawn polyline, polygon and path in document order, the overlay
    groups present and the background's fill (None without one).  Nothing
    in NOT_DRAWN elements (defs, title, ...) is drawn where it stands; the
    overlay groups are not entered.  An explicit stack: no recursion limit."""
    shapes: list[_Shape] = []
    overlays: list[str] = []
    background = None
    stack: list[tuple[Any, tuple[float, ...], dict[str, str]]] = [(root, IDENTITY, {})]
    while stack:
        element, outer, inherited = stack.pop()
        name = _svg_name(element.tag)
        if name is None or name in NOT_DRAWN:
            continue
        text = element.get("transform")
        transform = outer
        if text is not None and text.strip():
            where = svg_element(element, name, None, lines.get(element))
            transform = compose_transforms(outer, parse_transform(text, where))
        attributes = inherited
        own = {key: element.get(key) for key in CURVE_ATTRIBUTES if element.get(key) is not None}
        if own:
            attributes = {**inherited, **own}
        classes = (element.get("class") or "").split()
        if name == "g" and set(OVERLAY_GROUPS) & set(classes):
            overlays += [group for group in classes if group in OVERLAY_GROUPS]
        elif name == "rect" and "background" in classes:
            background = element.get("fill") or ""
        elif name in ("polyline", "polygon", "path"):
            shapes.append(_Shape(element, name, transform, attributes))
        else:
            stack.extend((child, transform, attributes) for child in reversed(element))
    return shapes, overlays, background


def _drawn_points(shape: _Shape, where: Any) -> tuple[np.ndarray, str]:
    """A shape's drawn points (n, 2), in its own coordinates, and the
    drawing command of each (one letter per point)."""
    if shape.name == "path":
        return _path_points(shape.element.get("d") or "", where)
    text = shape.element.get("points") or ""
    points = _plain_pairs(text)
    if points is None:
        points = number_pairs(text, where)
    if not len(points):
        return points, ""
    commands = "M" + "L" * (len(points) - 1)
    if shape.name == "polygon":  # the closing side is drawn too
        return np.vstack((points, points[:1])), commands + "Z"
    return points, commands


def _plain_pairs(text: str) -> np.ndarray | None:
    """A points attribute of plain numbers (as spline-cli writes them) as
    (n, 2) floats in one numpy call; None for anything else, which the SVG
    reader's own number grammar then reads or refuses with its message."""
    if text.translate(_NOT_PLAIN_POINTS) != "" or not text.strip():
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            numbers = np.fromstring(text.replace(",", " "), dtype=float, sep=" ")
    except (ValueError, DeprecationWarning):
        return None
    if numbers.size % 2 or not np.isfinite(numbers).all():
        return None
    return numbers.reshape(-1, 2)


def _path_points(text: str, where: Any) -> tuple[np.ndarray, str]:
    """Path data as the points it draws, absolute, with their commands
    (PATH_ARITY): H and V become the line-tos they draw, S and T the cubic
    and quadratic Beziers with their reflected control points, Z the point
    it closes to.  Arcs are refused (spline-cli writes none)."""
    tokens = path_tokens(text, where)
    points: list[tuple[float, float]] = []
    commands: list[str] = []
    current = start = (0.0, 0.0)
    control: tuple[float, float] | None = None  # the last Bezier control point, for S and T
    previous = ""  # the last command drawn, upper case
    command = None
    index = 0
    while index < len(tokens):
        kind, value, at = tokens[index]
        if kind == "command":
            index += 1
            if value in "Aa":
                raise where.error(f"d: arc command {value!r} at character {at} is not compared (spline-cli"
                                  " writes no arcs)")
            if value.upper() not in PATH_ARITY:
                raise where.error(f"d: unknown path command {value!r} at character {at}")
            if command is None and value not in "Mm":
                raise where.error(f"d: path data must start with a moveto 'M', not {value!r}")
            command = value
            if command in "Zz":
                points.append(start)
                commands.append("Z")
                current, previous = start, "Z"
                continue
        elif command is None:
            raise where.error("d: path data must start with a moveto 'M', not a number")
        elif command in "Zz":
            raise where.error(f"d: a number after 'Z' at character {at}: start a new subpath with 'M'")
        upper = command.upper()
        arity = PATH_ARITY[upper]
        arguments = tokens[index:index + arity]
        if len(arguments) < arity or any(kind != "number" for kind, _, _ in arguments):
            raise where.error(f"d: {command!r} needs {arity} number{'s' if arity > 1 else ''} at character {at}")
        index += arity
        numbers = [number for _, number, _ in arguments]
        x0, y0 = current if command.islower() else (0.0, 0.0)
        pairs = [(x0 + numbers[i], y0 + numbers[i + 1]) for i in range(0, len(numbers) - 1, 2)]
        if upper == "H":
            pairs = [(x0 + numbers[0], current[1])]
        elif upper == "V":
            pairs = [(current[0], (current[1] if command.islower() else 0.0) + numbers[0])]
        if upper in ("S", "T"):  # the reflection of the previous control point, else the current point
            follows = ("C", "S") if upper == "S" else ("Q", "T")
            if previous in follows and control is not None:
                pairs = [(2 * current[0] - control[0], 2 * current[1] - control[1]), *pairs]
            else:
                pairs = [current, *pairs]
        drawn = {"M": "M", "L": "L", "H": "L", "V": "L", "C": "C", "S": "C", "Q": "Q", "T": "Q"}[upper]
        points += pairs
        commands += [drawn] * len(pairs)
        control = pairs[-2] if drawn in "CQ" else None
        current, previous = pairs[-1], upper
        if upper == "M":
            start = current
            command = "L" if command == "M" else "l"  # numbers after a moveto are line-tos
    return np.array(points, dtype=float).reshape(-1, 2), "".join(commands)
