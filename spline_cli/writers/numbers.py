"""Numbers to text, exactly and fast.

Full precision is the shortest decimal that reads back as the same double
(orjson's Ryu-style formatter, several times faster than ``'%.17g' %``);
``precision`` rounds to that many digits after the decimal point first.
-0.0 is written as 0.0 so that equal numbers always give equal text.
"""

from __future__ import annotations

import numpy as np
import orjson

_NUMPY = orjson.OPT_SERIALIZE_NUMPY
#: Beyond this magnitude a double has no digits left to round at 10^-precision.
_EXACT_INTEGER = 2.0**52


def round_to(values: np.ndarray, precision: int) -> np.ndarray:
    """Round to ``precision`` digits after the decimal point.

    k / 10^P is correctly rounded, so the shortest text of the result has at
    most P decimals; values too large to have such digits stay as they are.
    """
    factor = 10.0**precision
    with np.errstate(over="ignore", invalid="ignore"):
        rounded = np.round(values * factor) / factor
    return np.where(np.abs(values) * factor < _EXACT_INTEGER, rounded, values)


def prepare(values: np.ndarray, precision: int | None) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if precision is not None:
        values = round_to(values, precision)
    return np.ascontiguousarray(values + 0.0)  # + 0.0 turns -0.0 into 0.0


def format_number(value: float, precision: int | None = None) -> str:
    """One number as text, the same way as the bulk formatters."""
    return orjson.dumps(prepare(np.array([value]), precision), option=_NUMPY)[1:-1].decode()


def format_rows(
    values: np.ndarray,
    precision: int | None = None,
    separator: bytes = b",",
    row_end: bytes = b"\n",
    prefix: bytes = b"",
) -> bytes:
    """Rows of numbers (n, dims) as ``prefix a<separator>b<row_end>`` each."""
    if values.shape[0] == 0:
        return b""
    values = prepare(values, precision)
    if separator == b"," and row_end == b"\n" and not prefix:
        # The common case without any search and replace: the numbers as one
        # flat list "a,b,c,d", then every dims-th comma becomes a newline.
        text = bytearray(orjson.dumps(values.reshape(-1), option=_NUMPY))
        text[0:1] = b""
        text[-1:] = b","
        codes = np.frombuffer(text, dtype=np.uint8)
        commas = np.flatnonzero(codes == 44)
        codes[commas[values.shape[1] - 1 :: values.shape[1]]] = 10
        return bytes(text)
    body = orjson.dumps(values, option=_NUMPY)[2:-2]  # drop the outer "[[" and "]]"
    if separator != b",":
        body = body.replace(b",", separator)
        body = body.replace(b"]" + separator + b"[", row_end + prefix)
    else:
        body = body.replace(b"],[", row_end + prefix)
    return prefix + body + row_end
