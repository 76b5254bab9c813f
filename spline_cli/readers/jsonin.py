"""JSON in: the one JSON loader of the package, the checks of the values it
gives, and the JSON shapes of control points (docs/reference.md section 5).

``load_json`` is what convert (JSON and GeoJSON) and diff parse JSON with:
a document larger than ``MAX_JSON_BYTES``, NaN or Infinity, and nesting too
deep for the parser are refused as DataErrors, and a syntax error names its
line and column.  ``json_rows`` and ``check_text`` check the values of a
parsed document, with messages that give their JSON path.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.control import ControlCurve
from spline_cli.readers.sources import Warn, decode_text, no_warning

#: Larger JSON is refused with a clear message (CSV has no such limit).
MAX_JSON_BYTES = 1 << 30
JSON_TOO_LARGE = "JSON input is larger than 1 GiB; use CSV for data this large"
CURVE_OPTION_KEYS = ("type", "tension", "alpha", "ends", "samples")
CURVE_KEYS = {"points", "tangents", "id", *CURVE_OPTION_KEYS}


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
    if isinstance(value, list):
        return "a list"
    return "an object"


# ---------------------------------------------------------------- the JSON shapes


def json_curves(document: Any, warn: Warn = no_warning) -> list[ControlCurve]:
    """The curves of a parsed document in one of the three JSON shapes: a
    list of points, an object with "points", an object with "curves"."""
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


def _json_curve(item: dict, prefix: str, warn: Warn) -> ControlCurve:
    if "points" not in item:
        raise DataError(f'{prefix or "object"}: missing "points"'.replace(".:", ":"))
    points = json_rows(item["points"], prefix + "points")
    tangents = None
    if item.get("tangents") is not None:
        tangents = json_rows(item["tangents"], prefix + "tangents")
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
        check_text(curve_id, prefix + "id")
    return ControlCurve(points=points, tangents=tangents, curve_id=curve_id, options=options)
