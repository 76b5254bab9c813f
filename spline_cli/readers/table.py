"""Tables in: CSV, TSV, semicolon or whitespace separated control points
(docs/reference.md section 5) into ControlCurves.

The first row decides the dialect (delimiter) and whether there is a header
naming the columns; spline_cli.readers.layout then finds the columns of the
coordinates, the tangents and the curve id, chosen (--columns,
--tangent-columns, --id-column) or by their usual names.  Blank lines
separate curves when there is no id column.  Input is fed in blocks of whole
lines, so that a table of any size reads in flat memory: blocks of plain
rows go through numpy's C parser (``np.loadtxt``, only the columns read),
anything else, and any block numpy rejects, line by line, which is also
where exact error locations (line and column) come from.  LF, CRLF and a
bare CR (old Mac files) all end a line.
"""

from __future__ import annotations

import io
import math
import re
import warnings
from collections.abc import Iterable, Iterator
from typing import Any, BinaryIO

import numpy as np

from spline_cli.common.columns import DEFAULT_COLUMNS, ColumnChoice
from spline_cli.common.errors import DataError, shortened
from spline_cli.model.control import ControlBatch, ControlCurve, ControlCurves
from spline_cli.readers.layout import Layout, header_layout, header_names, headerless_layout, name_key
from spline_cli.readers.sources import decode_block, drop_byte_order_mark
from spline_cli.readers.store import PointStore

DECIMAL_COMMA = re.compile(r"[+-]?(\d+,\d*|,\d+)([eE][+-]?\d+)?")
#: First block small (the header and dialect are found line by line), then large.
FIRST_BLOCK_BYTES = 1 << 16
BLOCK_BYTES = 1 << 22
#: A longer line is refused: the reader holds a whole line in memory, and no
#: table of points has such lines.  Fields have no limit of their own.
MAX_LINE_BYTES = 1 << 24
#: A table of more curves than this, separated by blank lines, gives them as a
#: ControlCurves sequence (arrays, a ControlCurve made when asked for), not a list.
LAZY_CURVES = 10_000
#: Printable ASCII but quotes and comments, tab and newline: a block of only
#: these may take numpy's C parser for the columns read (others may hold text).
_PLAIN_BYTES = bytes(range(0x20, 0x7F)).replace(b'"', b"").replace(b"#", b"") + b"\t\n"


def parse_number(field: str, line: int, column: int) -> float:
    """A finite float from one field, or a DataError at line:column."""
    try:
        if "_" in field or not field.isascii():
            raise ValueError  # float() takes 1_000 and Arabic-Indic digits; a data file must not
        value = float(field)
    except ValueError:
        if not field:
            raise DataError("empty value", line=line, column=column) from None
        raise DataError(f"not a number: {shortened(field)}", line=line, column=column) from None
    if not math.isfinite(value):
        word = field.strip().lower().lstrip("+-")
        if word in ("nan", "inf", "infinity"):
            raise DataError(f"not a finite number: {shortened(field)}", line=line, column=column)
        raise DataError(f"number out of range for double precision: {shortened(field)}", line=line, column=column)
    return value


def parse_csv(text: str, hermite: bool = False, columns: ColumnChoice = DEFAULT_COLUMNS) -> list[ControlCurve]:
    """The curves of CSV-like text already in memory."""
    return parse_csv_blocks(blocks_of(text.encode("utf-8")), hermite, columns)


def parse_csv_blocks(blocks: Iterable[bytes], hermite: bool = False,
                     columns: ColumnChoice = DEFAULT_COLUMNS) -> list[ControlCurve]:
    """The curves of CSV-like input given as blocks of whole lines."""
    parser = CsvParser(hermite, columns)
    for raw in blocks:
        parser.feed(raw)
    return parser.finish()


def iter_blocks(stream: BinaryIO, first: bytes = b"") -> Iterator[bytes]:
    """Blocks of whole lines from a binary stream, each line ended by LF
    (the last may lack it); ``first`` is what was already read from it.

    CRLF and a bare CR become LF, as in Python's universal newlines, so that
    an old Mac file (CR only) reads as lines and a CR never reaches a field.
    A line longer than MAX_LINE_BYTES is a DataError.
    """
    pending = first
    size = FIRST_BLOCK_BYTES
    lines = 0
    while True:
        chunk = stream.read(size)
        size = BLOCK_BYTES
        data = pending + chunk
        held = b""
        if chunk and data.endswith(b"\r"):  # its LF may start the next chunk
            data, held = data[:-1], b"\r"
        if b"\r" in data:
            data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
        if not chunk:
            if data:
                yield data
            return
        cut = data.rfind(b"\n") + 1
        if cut:
            lines += data.count(b"\n", 0, cut)
            yield data[:cut]
        pending = data[cut:] + held
        if len(pending) > MAX_LINE_BYTES:
            raise DataError(f"line longer than {MAX_LINE_BYTES >> 20} MiB: this is not a table of points",
                            line=lines + 1)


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


def _is_header(fields: list[str], known: frozenset[str]) -> bool:
    """A first row with a field that is not a number is a header, unless it
    mixes numbers with no column name we know (``known``, name keys): that is
    a data row with a typo, reported at its line and column."""
    numeric = [_is_number(field) for field in fields]
    if all(numeric):
        return False
    if not any(numeric):
        return True
    return any(name_key(_header_name(field)) in known for field in fields)


def _header_name(field: str) -> str:
    """A header field as a name: stripped, and unquoted even where a space
    before the quote kept the csv module from doing it."""
    return field.strip().strip('"').strip()


def detect_delimiter(line: str) -> str | None:
    """Tab or whitespace (None), semicolon, or comma, from the first row."""
    if "\t" in line:
        return None
    if ";" in line:
        return ";"
    if "," in line:
        return ","
    return None


def _split(line: str, delimiter: str | None, number: int) -> list[str]:
    """The fields of one line (``number``, for messages), stripped; quotes
    are read as the csv module reads them, within the line."""
    if delimiter is None:
        return line.split()
    if '"' not in line:
        return [field.strip() for field in line.split(delimiter)]
    fields = _quoted_fields(line, delimiter)
    if fields is not None:
        return fields
    import csv  # rows of other shapes

    try:
        return [field.strip() for field in next(csv.reader([line], delimiter=delimiter))]
    except csv.Error as error:  # the module's field size limit (131,072 characters) is global
        reason = (f"a quoted field longer than {csv.field_size_limit():,} characters"
                  if "field limit" in str(error) else f"unreadable quoted row ({error})")
        raise DataError(reason, line=number) from None


def _decimal_point(field: str, delimiter: str | None) -> str:
    """Spreadsheets separate with semicolons where the comma is the decimal
    mark (1,5;7,25): such a number is read with a point."""
    if delimiter == ";" and DECIMAL_COMMA.fullmatch(field):
        return field.replace(",", ".")
    return field


#: A quoted section of a line (a doubled quote inside it) or a comment sign.
_QUOTED_OR_COMMENT = re.compile(r'"(?:[^"]|"")*"|#')


def _comment_start(line: str) -> int:
    """Where the line's comment starts (-1: none): the first ``#`` that is not
    inside a quoted field (a curve id may hold one)."""
    hash_at = line.find("#")
    if hash_at < 0 or '"' not in line[:hash_at]:
        return hash_at
    for match in _QUOTED_OR_COMMENT.finditer(line):
        if match.group() == "#":
            return match.start()
    return -1


class _QuotedEmpty(str):
    """The text of a quoted empty field ``""``: an empty curve id written on
    purpose (an unquoted empty one is an error)."""


#: One field of a quoted row: spaces, a quoted text or plain text, spaces, then the delimiter or the end.
_FIELD = {delimiter: re.compile(rf'[ \t]*(?:"([^"]*(?:""[^"]*)*)"[ \t]*|([^"{delimiter}]*))({delimiter}|$)')
          for delimiter in ",;"}


def _quoted_fields(line: str, delimiter: str) -> list[str] | None:
    """The fields of a row with quotes: a quoted field's text exactly (a
    curve id keeps its spaces), a plain one stripped; None for a row of
    another shape (a quote inside a plain field) or a quoted field beyond
    the csv module's limit, left to the csv module (which says so)."""
    import csv

    pattern, fields, position, limit = _FIELD[delimiter], [], 0, csv.field_size_limit()
    while True:
        match = pattern.match(line, position)
        if match is None:
            return None
        quoted, plain, end = match.groups()
        if quoted is not None and len(quoted) > limit:
            return None
        if quoted is None:
            fields.append(plain.strip())
        else:
            fields.append(quoted.replace('""', '"') if quoted else _QuotedEmpty())
        if not end:
            return fields if match.end() == len(line) else None
        position = match.end()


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
        hash_at = _comment_start(line)
        if hash_at >= 0:
            line = line[:hash_at]
            if not line.strip():
                continue
        yield number, line


# ---------------------------------------------------------------- the block parser


class _Group:
    """The rows of one curve as they are read."""

    def __init__(self, first_line: int, dims: int, tangent_dims: int | None) -> None:
        self.first_line = first_line
        self.points = PointStore(dims)
        self.tangents = PointStore(tangent_dims) if tangent_dims else None
        self.pending_points: list[list[float]] = []
        self.pending_tangents: list[list[float]] = []
        self.line_runs: tuple[list[int], list[int]] = ([], [])  # ControlCurve.point_lines
        self.rows = 0
        self.next_line = -1

    def lines(self, line: int, rows: int) -> None:
        """Note that the next ``rows`` points are on lines line, line + 1, ..."""
        if line != self.next_line:
            self.line_runs[0].append(self.rows)
            self.line_runs[1].append(line)
        self.rows += rows
        self.next_line = line + rows

    def line_array(self, lines: np.ndarray) -> None:
        """``lines`` (increasing) for the next len(lines) points: one run per
        stretch of consecutive lines."""
        if lines.size == 0:
            return
        starts = np.flatnonzero(np.diff(lines) != 1) + 1
        if int(lines[0]) != self.next_line:
            starts = np.concatenate([[0], starts])
        self.line_runs[0].extend((starts + self.rows).tolist())
        self.line_runs[1].extend(lines[starts].tolist())
        self.rows += int(lines.size)
        self.next_line = int(lines[-1]) + 1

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

    def __init__(self, hermite: bool = False, columns: ColumnChoice = DEFAULT_COLUMNS) -> None:
        self.hermite = hermite
        self.columns = columns
        self.delimiter: str | None = None
        self.layout: Layout | None = None
        #: The header's names and line, until the first data row settles the layout.
        self.header: tuple[list[str], int] | None = None
        self.groups: dict[Any, _Group] = {}
        #: Curves wholly inside a block, as arrays: (the block number of the first, its ControlBatch).
        self.batches: list[tuple[int, ControlBatch]] = []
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
        """The fast path; False when the block needs the line-by-line parser:
        anything but printable ASCII (quotes, comments, a CR), a blank line, a
        row of another width, or a value numpy does not read as a finite number."""
        layout = self.layout
        if raw.translate(None, _PLAIN_BYTES):
            return False
        blank = None
        if not _has_fields(raw, self.delimiter, layout.width):
            # blank lines between curves (a table without an id column) are read here too
            blank = _blank_lines(raw, self.delimiter, layout.width) if layout.curve_id is None else None
            if blank is None:
                return False
        text = raw.decode("ascii")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                table = np.loadtxt(io.StringIO(text), delimiter=self.delimiter, ndmin=2, comments=None,
                                   usecols=(*layout.coordinates, *(layout.tangents or ())))
                ids = None if layout.curve_id is None else np.char.strip(np.loadtxt(
                    io.StringIO(text), delimiter=self.delimiter, ndmin=1, comments=None, usecols=(layout.curve_id,),
                    dtype=str))
        except ValueError:
            return False
        if table.shape[0] == 0:
            if blank is not None:  # blank lines alone still end the curve before them
                self._append_curves(table.reshape(0, len(layout.coordinates) + len(layout.tangents or ())), blank,
                                    first_line)
            return True
        if not np.isfinite(table).all() or (ids is not None and not np.char.str_len(ids).all()):
            return False  # the line-by-line parser says where
        if blank is not None:
            self._append_curves(table, blank, first_line)
            return True
        if ids is None:
            self._append(self._group(self.block, first_line), table, np.arange(table.shape[0]) + first_line)
        else:
            self._append_by_id(ids, table, first_line)
        self.block_has_rows = True
        return True

    def _append(self, group: _Group, table: np.ndarray, lines: np.ndarray) -> None:
        """Rows (the coordinate columns, then the tangent columns) to a group,
        from the input lines ``lines`` (increasing)."""
        group.line_array(lines)
        dims = len(self.layout.coordinates)
        group.points.append(table[:, :dims])
        if group.tangents is not None:
            group.tangents.append(table[:, dims:])

    def _append_curves(self, table: np.ndarray, blank: np.ndarray, first_line: int) -> None:
        """Rows of a block whose blank lines (``blank``, one flag per line)
        separate curves: a blank line after rows ends the curve, as the
        line-by-line parser counts ``block``.  The first curve may go on from
        the block before and the last into the next one: they are groups as
        usual; the curves wholly inside the block are kept as arrays
        (ControlBatch), not a group each."""
        data = ~blank
        ends = blank & np.concatenate([[self.block_has_rows], data[:-1]])  # blank lines that end a curve
        row_lines = np.flatnonzero(data)
        keys = self.block + np.cumsum(ends)[row_lines]  # the curve of each row
        done = int(np.count_nonzero(ends))
        if done:
            last_end = int(np.flatnonzero(ends)[-1])
            self.block_has_rows = bool(data[last_end + 1:].any())
        else:
            self.block_has_rows = self.block_has_rows or bool(data.any())
        self.block += done
        if row_lines.size == 0:
            return
        cuts = np.flatnonzero(np.diff(keys)) + 1  # where each curve's rows begin in ``table``
        starts = np.concatenate([[0], cuts, [keys.shape[0]]])
        lines = row_lines + first_line
        first_key, last_key = int(keys[0]), int(keys[-1])
        inner_first, inner_stop = (int(starts[1]), int(starts[-2])) if starts.shape[0] > 3 else (0, 0)
        self._append(self._group(first_key, int(lines[0])), table[: int(starts[1])], lines[: int(starts[1])])
        if inner_stop > inner_first:
            dims = len(self.layout.coordinates)
            rows = table[inner_first:inner_stop]
            tangents = None if self.layout.tangents is None else np.ascontiguousarray(rows[:, dims:])
            self.batches.append((first_key + 1, ControlBatch(
                np.ascontiguousarray(rows[:, :dims]), tangents, starts[1:-1] - inner_first,
                lines[starts[1:-2]])))
        if last_key != first_key:
            begin = int(starts[-2])
            self._append(self._group(last_key, int(lines[begin])), table[begin:], lines[begin:])

    def _append_by_id(self, ids: np.ndarray, table: np.ndarray, first_line: int) -> None:
        """Rows to the groups of their ids, a new id's group made in order of
        first appearance (one pass over the ids, then one slice per id)."""
        keys, first, inverse = np.unique(ids, return_index=True, return_inverse=True)
        by_id = np.argsort(inverse, kind="stable")
        ends = np.cumsum(np.bincount(inverse, minlength=keys.shape[0]))
        for index in np.argsort(first, kind="stable"):
            start = ends[index - 1] if index else 0
            group = self._group(str(keys[index]), first_line + int(first[index]))
            rows = by_id[start:ends[index]]
            self._append(group, table[rows], rows + first_line)

    def _group(self, key: Any, line: int) -> _Group:
        group = self.groups.get(key)
        if group is None:
            tangent_dims = len(self.layout.tangents) if self.layout.tangents is not None else None
            group = self.groups[key] = _Group(line, len(self.layout.coordinates), tangent_dims)
        return group

    def _feed_lines(self, text: str, first_line: int) -> None:
        for number, line in _content_lines(text, first_line):
            if line is None:
                if self.block_has_rows:
                    self.block += 1
                    self.block_has_rows = False
                continue
            if self.layout is None:
                fields = self._settle_layout(line, number)
                if fields is None:
                    continue
            else:
                fields = _split(line, self.delimiter, number)
            self._row(fields, number)
        for group in self.groups.values():
            group.flush()

    def _settle_layout(self, line: str, number: int) -> list[str] | None:
        """The first content line decides the delimiter and whether it is a
        header; a header's layout waits for the first data row (its numbers
        make a better suggestion when x and y are missing).  Returns the
        fields of a data row, None for the header."""
        if self.header is None:
            self.delimiter = detect_delimiter(line)
        fields = _split(line, self.delimiter, number)
        if self.header is None:
            if _is_header([_decimal_point(field, self.delimiter) for field in fields], header_names(self.columns)):
                self.header = ([_header_name(field) for field in fields], number)
                return None
            try:
                self.layout = headerless_layout(len(fields), self.columns, self.hermite)
            except DataError as error:
                raise error.located(line=number) from None
            return fields
        self._header_layout([_is_number(_decimal_point(field, self.delimiter)) for field in fields])
        return fields

    def _header_layout(self, numeric: list[bool] | None = None) -> None:
        names, line = self.header
        try:
            self.layout = header_layout(names, self.columns, numeric=numeric)
        except DataError as error:
            raise error.located(line=line) from None

    def _row(self, fields: list[str], number: int) -> None:
        layout = self.layout
        if len(fields) != layout.width:
            raise DataError(f"expected {layout.width} fields, found {len(fields)}", line=number)
        delimiter = self.delimiter
        values = [parse_number(_decimal_point(fields[column], delimiter), number, column + 1)
                  for column in layout.coordinates]
        if layout.curve_id is not None:
            key = fields[layout.curve_id]
            if not key:
                if not isinstance(key, _QuotedEmpty):
                    raise DataError("empty curve id", line=number, column=layout.curve_id + 1)
                key = ""
        else:
            key = self.block
        group = self._group(key, number)
        group.lines(number, 1)
        group.pending_points.append(values)
        if layout.tangents is not None:
            group.pending_tangents.append(
                [parse_number(_decimal_point(fields[column], delimiter), number, column + 1)
                 for column in layout.tangents]
            )
        self.block_has_rows = True

    def finish(self) -> list[ControlCurve]:
        """The curves read, in order of first appearance."""
        if self.layout is None and self.header is None:
            raise DataError("no points: the input is empty")
        if self.layout is None:
            self._header_layout()  # a wrong column choice says so before "no data rows"
        if not self.groups and not self.batches:
            raise DataError("no points: the input has a header but no data rows")
        curves = []
        for key, group in self.groups.items():
            group.flush()
            curves.append(
                ControlCurve(
                    points=_settle(group.points),
                    tangents=None if group.tangents is None else _settle(group.tangents),
                    curve_id=key if self.layout.curve_id is not None else None,
                    line=group.first_line,
                    point_lines=group.line_runs,
                )
            )
        if not self.batches:
            return curves
        # no id column: the groups' keys are block numbers, so block order is input order
        parts: list[tuple[int, Any]] = [*zip(self.groups, curves, strict=True), *self.batches]
        parts.sort(key=lambda part: part[0])
        together = ControlCurves([part for _, part in parts])
        return together if len(together) > LAZY_CURVES else list(together)


def _blank_lines(raw: bytes, delimiter: str | None, width: int) -> np.ndarray | None:
    """For a block of printable ASCII ending with a newline whose lines
    each have ``width`` fields or are empty: which lines are empty (one
    flag per line); None if some line is neither."""
    if not raw.endswith(b"\n"):
        return None
    newline, events, ends, counts, wanted = _field_counts(raw, delimiter, width)
    newlines = np.flatnonzero(newline)
    blank = np.diff(newlines, prepend=-1) == 1
    return blank if bool(((counts == wanted) | blank).all()) else None


def _has_fields(raw: bytes, delimiter: str | None, width: int) -> bool:
    """Whether every line of a block of printable ASCII has ``width`` fields
    (so none is blank)."""
    _, events, ends, counts, wanted = _field_counts(raw, delimiter, width)
    last = events.shape[0] - 1 - (ends[-1] if ends.shape[0] else -1)  # a last line without its newline
    return bool((counts == wanted).all() and (raw.endswith(b"\n") or last == wanted))


def _field_counts(raw: bytes, delimiter: str | None,
                  width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    """The fields of each newline-ended line of ``raw``, counted at once over
    the bytes: the separators, or for whitespace the first bytes of fields,
    between one newline and the next.  Returns the newline flags (one per
    byte), the positions of the events (separators or field starts, and
    newlines), where in the events each line ends, each line's count of
    separators or fields, and the count a line of ``width`` fields has."""
    data = np.frombuffer(raw, dtype=np.uint8)
    newline = data == 10
    if delimiter is None:
        gap = newline | (data == 32) | (data == 9)
        mark = ~gap
        mark[1:] &= gap[:-1]
        wanted = width
    else:
        mark = data == ord(delimiter)
        wanted = width - 1
    events = np.flatnonzero(mark | newline)
    ends = np.flatnonzero(newline[events])
    counts = np.diff(ends, prepend=-1) - 1
    return newline, events, ends, counts, wanted


def _settle(store: PointStore) -> np.ndarray | PointStore:
    """A small store becomes a plain array; a spilled one stays on disk."""
    return store if store.spilled else np.asarray(store)
