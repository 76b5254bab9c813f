"""JSON in: the one JSON loader of the package, the checks of the values it
gives, and the JSON shapes of control points (docs/reference.md section 5):
points as lists of numbers, or as records (objects such as
``{"year": 1959, "mean": 315.98}``) whose keys are columns, found as a
table's are (spline_cli.readers.layout).

``load_json`` is what convert (JSON and GeoJSON) and diff parse JSON with:
a document larger than ``MAX_JSON_BYTES``, NaN or Infinity, and nesting too
deep for the parser are refused as DataErrors, and a syntax error names its
line and column.  ``json_rows`` and ``check_text`` check the values of a
parsed document, with messages that give their JSON path.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace
from typing import Any

import numpy as np

from spline_cli.common.columns import DEFAULT_COLUMNS, ColumnChoice
from spline_cli.common.errors import DataError, shortened
from spline_cli.model.control import ControlCurve
from spline_cli.readers.layout import Layout, header_layout, headerless_layout
from spline_cli.readers.sources import Warn, decode_text, drop_byte_order_mark, no_warning

#: Larger JSON is refused with a clear message (CSV has no such limit).
MAX_JSON_BYTES = 1 << 30
JSON_TOO_LARGE = "JSON input is larger than 1 GiB; use CSV for data this large"
CURVE_OPTION_KEYS = ("type", "tension", "alpha", "ends", "knots", "samples")
CURVE_KEYS = {"points", "tangents", "tangents_in", "id", *CURVE_OPTION_KEYS}


def load_json(data: bytes | str) -> Any:
    """A JSON document from UTF-8 bytes (a BOM is dropped) or from text;
    errors name the line and column."""
    if len(data) > MAX_JSON_BYTES:
        raise DataError(JSON_TOO_LARGE)
    text = decode_text(data) if isinstance(data, bytes) else data
    import json  # imported here: CSV conversions never need it

    try:
        return json.loads(text, parse_constant=_reject_constant, parse_int=_json_integer)
    except json.JSONDecodeError as error:
        raise DataError(f"invalid JSON: {error.msg}", line=error.lineno, column=error.colno) from None
    except RecursionError:
        raise DataError("JSON is nested too deeply") from None


# ---------------------------------------------------------------- tables of numbers, read by numpy

#: A list of lists of numbers at least this long (bytes) is read straight
#: into an array, never as Python lists (about 100 bytes a number).
TABLE_BYTES = 1 << 12
#: The text of a table is parsed this much at a time (its Python lists take
#: some 18 bytes per byte of text while they live).
TABLE_WINDOW = 1 << 16
#: What a table may hold: numbers, brackets, commas and JSON whitespace.
_TABLE_TEXT = b"0123456789+-.eE[], \t\n\r"
_WHITESPACE = b" \t\n\r"
#: A string (skipped whole) or the start of a list of lists, outside strings.
_STRING_OR_TABLE = re.compile(rb'"(?:[^"\\]|\\.)*+"|\[(?=[ \t\n\r]*\[)', re.DOTALL)
#: Keys whose values are point lists (the JSON shapes, GeoJSON coordinates at any depth).
POINT_KEYS = ("points", "tangents", "tangents_in")
COORDINATES = "coordinates"


class NumberRows:
    """A JSON list of equal-length lists of numbers, read into ``array``
    (n, width) floats, the same doubles json.loads would give; ``as_list()``
    is the list json.loads gives (for the rare consumer that wants one)."""

    __slots__ = ("array", "_data", "_span")

    def __init__(self, array: np.ndarray, data: bytes, span: tuple[int, int]) -> None:
        self.array, self._data, self._span = array, data, span

    def as_list(self) -> list[Any]:
        import json

        start, stop = self._span
        return json.loads(self._data[start:stop], parse_int=_json_integer)

    def __len__(self) -> int:
        return int(self.array.shape[0])


def load_json_points(data: bytes | str) -> Any:
    """``load_json``, but every long list of lists of numbers under
    "points", "tangents" or "coordinates" (or the document itself) is a
    NumberRows: its numbers go from the bytes into one array a window at a
    time, so a document of millions of points takes about the memory of its
    text and its array, not of a Python float and list per number.  Anything
    unusual (an error anywhere, a table of another shape) is left to
    ``load_json``, whose messages are the same either way."""
    if isinstance(data, str) or len(data) > MAX_JSON_BYTES or len(data) < TABLE_BYTES:
        return load_json(data)
    try:
        document = _load_with_tables(drop_byte_order_mark(data))
    except (DataError, ValueError, RecursionError):
        document = None
    return load_json(data) if document is None else document


def _load_with_tables(data: bytes) -> Any:
    """The document with its tables read by numpy (see load_json_points),
    or None when the plain loader must read it."""
    import json
    import secrets

    token = secrets.token_hex(8).encode()
    if token in data:
        return None
    tables: list[NumberRows] = []
    skeleton: list[bytes] = []
    done = position = 0
    while (match := _STRING_OR_TABLE.search(data, position)) is not None:
        position = match.end()
        if data[match.start()] != 0x5B:  # a string
            continue
        stop = _table_end(data, match.start())
        if stop is None or stop - match.start() < TABLE_BYTES:
            continue
        array = _table_array(data, match.start(), stop)
        if array is None:
            continue
        skeleton += [data[done:match.start()], b'"%s:%d"' % (token, len(tables))]
        tables.append(NumberRows(array, data, (match.start(), stop)))
        done = position = stop
    if not tables:
        return None
    skeleton.append(data[done:])
    text = decode_text(b"".join(skeleton))
    try:
        document = json.loads(text, parse_constant=_reject_constant, parse_int=_json_integer)
    except json.JSONDecodeError:
        return None
    return _placed(document, token.decode() + ":", tables)


def _table_end(data: bytes, start: int) -> int | None:
    """Where the list of lists starting at ``start`` ends (after its "]"),
    if its brackets are those of a table: "[", then pairs "[" "]", then
    "]"; None otherwise (deeper lists, or no end).  Looked at in growing
    windows, so that a "[" that starts no table costs little."""
    expect_open = True  # after the outer "[": a row opens next
    at, size = start + 1, 1 << 12
    while at < len(data):
        window = np.frombuffer(data, dtype=np.uint8, count=min(size, len(data) - at), offset=at)
        size = min(2 * size, TABLE_WINDOW)
        brackets = np.flatnonzero((window == 0x5B) | (window == 0x5D))
        if brackets.size:
            opening = window[brackets] == 0x5B
            expected = np.arange(brackets.size) % 2 == (0 if expect_open else 1)
            wrong = np.flatnonzero(opening != expected)
            if wrong.size:
                if opening[wrong[0]]:  # a "[" inside a row: a deeper list
                    return None
                return at + int(brackets[wrong[0]]) + 1  # a "]" where a row would open: the end
            expect_open = expect_open == (brackets.size % 2 == 0)
        at += window.size
    return None


def _table_array(data: bytes, start: int, stop: int) -> np.ndarray | None:
    """The rows of the table data[start:stop] as an (n, width) array, read a
    window of whole rows at a time; None if it is not a table of finite
    numbers, all rows of one width of at least 2 (the plain loader says why)."""
    import orjson

    rows = data.count(b"]", start + 1, stop - 1)  # every "]" inside ends a row (_table_end)
    array: np.ndarray | None = None
    filled = 0
    at, end = start + 1, stop - 1  # inside the outer brackets
    while at < end:
        cut = data.find(b"]", min(end, at + TABLE_WINDOW), end)
        cut = end if cut < 0 else cut + 1
        chunk = data[at:cut]
        if chunk.translate(None, _TABLE_TEXT):  # text, true, false or null: not a table of numbers
            return None
        chunk = chunk.strip(_WHITESPACE)
        at = cut
        if not chunk:
            continue
        if filled:
            if not chunk.startswith(b","):
                return None
            chunk = chunk[1:]
        try:
            block = np.array(orjson.loads(b"[" + chunk + b"]"), dtype=float)  # JSON's grammar; correctly rounded
        except (orjson.JSONDecodeError, ValueError, TypeError, OverflowError):
            return None
        if array is None:
            if block.ndim != 2 or block.shape[1] < 2:
                return None
            array = np.empty((rows, block.shape[1]))  # filled in place: no second copy
        if block.ndim != 2 or block.shape[1] != array.shape[1] or filled + block.shape[0] > rows:
            return None
        array[filled : filled + block.shape[0]] = block
        filled += block.shape[0]
    if array is None or filled != rows or not np.isfinite(array).all():
        return None
    return array


def _placed(document: Any, prefix: str, tables: list[NumberRows]) -> Any:
    """The parsed skeleton with each table's placeholder replaced: a
    NumberRows where point lists are read (the document itself, "points",
    "tangents", anywhere under "coordinates"), elsewhere the list json.loads
    gives; None if a placeholder stands where no value can (an object key)."""

    def table_of(value: Any, points: bool) -> Any:
        if isinstance(value, str) and value.startswith(prefix):
            table = tables[int(value[len(prefix):])]
            return table if points else table.as_list()
        return value

    if isinstance(document, str):
        return table_of(document, True)
    stack: list[tuple[Any, bool]] = [(document, False)]
    while stack:
        node, under_coordinates = stack.pop()
        if isinstance(node, dict):
            for key, value in node.items():
                if key.startswith(prefix):
                    return None
                inside = under_coordinates or key == COORDINATES
                node[key] = table_of(value, inside or key in POINT_KEYS)
                stack.append((node[key], inside))
        elif isinstance(node, list):
            for index, value in enumerate(node):
                node[index] = table_of(value, under_coordinates)
                stack.append((node[index], under_coordinates))
    return document


def _reject_constant(name: str) -> float:
    raise DataError(f"JSON has {name}, which is not a finite number")


def _json_integer(digits: str) -> int | float:
    """An integer literal: a Python int while it is within double range
    (ids and counts stay exact), else inf, as 1e400 is, so that every
    consumer reports it in place as out of range instead of failing to
    convert it (OverflowError) or to read it at all (Python refuses int()
    of more than 4300 digits: ValueError)."""
    if len(digits) <= 300:  # below 10^300: always within double range
        return int(digits)
    nearest = float(digits)  # correctly rounded, any length; inf beyond the largest double
    return nearest if math.isinf(nearest) else int(digits)


def json_rows(value: Any, where: str) -> np.ndarray:
    """A list of equal-length lists of finite numbers -> (n, dims) floats;
    ``where`` is its JSON path, for messages."""
    if isinstance(value, NumberRows):  # checked as it was read (load_json_points)
        return value.array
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
    return _number_table(value, lambda index, position: f"{where}[{index}][{position}]")


def _number_table(rows: list[list[Any]], path) -> np.ndarray:
    """Rows of equal length whose values must be finite JSON numbers -> an
    (n, width) float array; ``path(row, position)`` names a value in messages."""
    for index, row in enumerate(rows):
        for position, number in enumerate(row):
            if type(number) not in (int, float):
                raise DataError(f"{path(index, position)}: expected a number, got {_kind(number)}")
    try:
        array = np.array(rows, dtype=float)
    except OverflowError:
        array = np.array([[_as_float(number) for number in row] for row in rows])
    if not np.isfinite(array).all():
        index, position = np.argwhere(~np.isfinite(array))[0]
        raise DataError(f"{path(int(index), int(position))}: number out of range for double precision")
    return array


def _as_float(number: int | float) -> float:
    """An integer beyond double range becomes inf, so that it is reported
    with its position like 1e400."""
    try:
        return float(number)
    except OverflowError:
        return math.inf


def check_text(text: str, where: str) -> None:
    """Refuse a string that is not text: JSON's \\ud800 escapes can spell a
    lone surrogate, which no UTF-8 writer can encode."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as error:
        code = ord(text[error.start])
        raise DataError(f"{where}: not valid Unicode text (a lone surrogate \\u{code:04x})") from None


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if value is None:
        return "null"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (list, NumberRows)):
        return "a list"
    return "an object"


# ---------------------------------------------------------------- the JSON shapes


def json_curves(document: Any, warn: Warn = no_warning, columns: ColumnChoice = DEFAULT_COLUMNS,
                ) -> list[ControlCurve]:
    """The curves of a parsed document in one of the three JSON shapes: a
    list of points, an object with "points", an object with "curves".  A
    list of records at the top is a table: its id column (chosen, else a
    "curve" or "id" key) splits it into curves, as a CSV table's does."""
    if isinstance(document, list) and document and isinstance(document[0], dict):
        return record_curves(document, "", columns)
    if columns.curve_id:
        raise DataError('--id-column: only a JSON list of records has an id column (a curve\'s id is its "id")')
    if isinstance(document, (list, NumberRows)):
        return [_json_curve({"points": document}, "", warn, columns)]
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
                curves.append(_json_curve(item, where + ".", warn, columns))
            return curves
        if "points" in document:
            return [_json_curve(document, "", warn, columns)]
        raise DataError('expected a list of points or an object with "points" or "curves"')
    raise DataError(f"expected a list of points or an object, got {_kind(document)}")


def record_curves(records: list[Any], where: str, columns: ColumnChoice) -> list[ControlCurve]:
    """The curves of a list of records, split by the id column if there is
    one (in order of first appearance), else one curve."""
    layout, keys = _record_layout(records, columns)
    table, ids = _record_table(records, where, layout, keys)
    if ids is None:
        return [_table_curve(table, layout, None)]
    groups: dict[Any, list[int]] = {}
    for index, key in enumerate(ids):
        groups.setdefault(key, []).append(index)
    return [_table_curve(table[rows], layout, key) for key, rows in groups.items()]


def _record_layout(records: list[Any], columns: ColumnChoice) -> tuple[Layout, list[str]]:
    """The layout over the keys of the first record, and those keys."""
    keys = list(records[0])
    numeric = [type(value) in (int, float) for value in records[0].values()]
    return header_layout(keys, columns, records=True, numeric=numeric), keys


def _record_table(records: list[Any], where: str, layout: Layout, keys: list[str],
                  ) -> tuple[np.ndarray, list[Any] | None]:
    """The chosen coordinates and tangents of every record as one (n, dims
    [+ dims]) float array, and their curve ids (None without an id column)."""
    wanted = [keys[index] for index in (*layout.coordinates, *(layout.tangents or ()))]
    id_key = keys[layout.curve_id] if layout.curve_id is not None else None
    rows, ids = [], [] if id_key is not None else None
    for index, record in enumerate(records):
        if not isinstance(record, dict):
            raise DataError(f"{where}[{index}]: expected an object like the first point, got {_kind(record)}")
        try:
            rows.append([record[key] for key in wanted])
            if ids is not None:
                ids.append(_curve_id(record[id_key], f"{where}[{index}]{_key_path(id_key)}"))
        except KeyError as error:
            raise DataError(f"{where}[{index}]: missing key {shortened(error.args[0])}"
                            " (the first record has it)") from None
    table = _number_table(rows, lambda index, position: f"{where}[{index}]{_key_path(wanted[position])}")
    return table, ids


def _table_curve(table: np.ndarray, layout: Layout, curve_id: Any) -> ControlCurve:
    dims = len(layout.coordinates)
    tangents = table[:, dims:] if layout.tangents is not None else None
    return ControlCurve(points=table[:, :dims], tangents=tangents, curve_id=curve_id)


def _key_path(key: str) -> str:
    """A record's key in a JSON path: ``.mean``, or ``["x (mm)"]``."""
    if key.isidentifier():
        return "." + key
    import json

    return f"[{json.dumps(key, ensure_ascii=False)}]"


def _json_curve(item: dict, prefix: str, warn: Warn, columns: ColumnChoice) -> ControlCurve:
    if "points" not in item:
        raise DataError(f'{prefix or "object"}: missing "points"'.replace(".:", ":"))
    value = item["points"]
    if isinstance(value, list) and value and isinstance(value[0], dict):  # records: their keys are columns
        layout, keys = _record_layout(value, replace(columns, curve_id=()))
        table, _ = _record_table(value, prefix + "points", layout, keys)
        chosen = _table_curve(table, layout, None)
        points, tangents, source = chosen.points, chosen.tangents, "the points' keys"
    else:
        points, tangents = _chosen_columns(json_rows(value, prefix + "points"), columns)
        source = "--tangent-columns"
    if item.get("tangents") is not None and columns.tangents != ():
        if tangents is not None:
            raise DataError(f'{prefix}tangents: given twice, as "tangents" and by {source}')
        tangents = _tangent_rows(item["tangents"], prefix + "tangents", points)
    if item.get("tangents_in") is not None and columns.tangents != ():
        if tangents is None or tangents.shape != points.shape:
            raise DataError(f'{prefix}tangents_in: incoming tangents need "tangents" (the leaving ones) beside them')
        arriving = _tangent_rows(item["tangents_in"], prefix + "tangents_in", points)
        tangents = np.concatenate([tangents, arriving], axis=1)
    for key in item:
        if key not in CURVE_KEYS and key != "curves":
            warn(f"ignoring unknown key {prefix}{shortened(key)}")
    options = {key: item[key] for key in CURVE_OPTION_KEYS if key in item}
    curve_id = _curve_id(item["id"], prefix + "id") if item.get("id") is not None else None
    return ControlCurve(points=points, tangents=tangents, curve_id=curve_id, options=options)


def _tangent_rows(value: Any, where: str, points: np.ndarray) -> np.ndarray:
    """A JSON list of tangents (``where`` names it in messages), one of as many numbers per point."""
    rows = json_rows(value, where)
    if rows.shape != points.shape:
        raise DataError(f"{where}: {rows.shape[0]} tangents of {rows.shape[1]} numbers"
                        f" for {points.shape[0]} points of {points.shape[1]}")
    return rows

def _chosen_columns(rows: np.ndarray, columns: ColumnChoice) -> tuple[np.ndarray, np.ndarray | None]:
    """Points given as lists: the columns chosen by number (--columns,
    --tangent-columns), else every number a coordinate and no tangents."""
    if columns.coordinates is None and not columns.tangents:
        return rows, None
    layout = headerless_layout(rows.shape[1], replace(columns, curve_id=None), hermite=False,
                               without_header="the points are lists of numbers")
    tangents = rows[:, layout.tangents] if layout.tangents is not None else None
    return rows[:, layout.coordinates], tangents


def _curve_id(value: Any, where: str) -> str | int | float:
    """A curve id as JSON gives it: a string or a finite number."""
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise DataError(f"{where}: expected a string or a number, got {_kind(value)}")
    if isinstance(value, float) and not math.isfinite(value):  # 1e400: no writer can show it
        raise DataError(f"{where}: number out of range for double precision")
    if isinstance(value, str):
        check_text(value, where)
    return value
