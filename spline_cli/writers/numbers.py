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
#: 2^27 + 1, Veltkamp's splitting constant for doubles.
_SPLITTER = 134217729.0


def round_to(values: np.ndarray, precision: int) -> np.ndarray:
    """Round to ``precision`` digits after the decimal point, as ``'%.*f'``
    rounds: the exact binary value of each double, rounded to the nearest
    multiple of 10^-P (ties, which only exact binary halves can be, to even).

    The product v * 10^P is itself rounded, so rounding it can land on the
    wrong side of a halfway point (9391.4225 is 9391.42250000000058... and
    must give 9391.423, but the product is exactly 9391422.5, a tie that
    np.round sends to the even 9391422).  The product's rounding error is recovered exactly
    (Dekker's two-product, + - x only), and it decides the one case where it
    matters: a rounded product exactly halfway between two integers.  k / 10^P
    is then correctly rounded, so the shortest text of the result has at most
    P decimals; values too large to have such digits stay as they are.
    """
    factor = 10.0**precision  # exact for every precision the CLI allows (<= 22)
    with np.errstate(over="ignore", invalid="ignore"):
        product = values * factor
        error = _product_error(values, factor, product)
        nearest = np.round(product)  # halves to even
        halfway = np.abs(product - nearest) == 0.5  # exact: |product| < 2^52
        nearest = np.where(halfway & (error > 0.0), product + 0.5, nearest)
        nearest = np.where(halfway & (error < 0.0), product - 0.5, nearest)
        rounded = nearest / factor
    return np.where(np.abs(values) * factor < _EXACT_INTEGER, rounded, values)


def _product_error(a: np.ndarray, b: float, product: np.ndarray) -> np.ndarray:
    """a * b - product exactly, for product = fl(a * b) (Dekker's two-product:
    each factor split into two 26-bit halves whose products are exact)."""
    a_high, a_low = _split(a)
    b_high, b_low = _split(np.float64(b))
    return ((a_high * b_high - product) + a_high * b_low + a_low * b_high) + a_low * b_low


def _split(value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """value = high + low with high holding the top 26 bits (Veltkamp)."""
    scaled = _SPLITTER * value
    high = scaled - (scaled - value)
    return high, value - high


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
) -> bytes | bytearray:
    """Rows of numbers (n, dims) as ``prefix a<separator>b<row_end>`` each
    (bytes, or for JSON's ``[a,b],\\n`` rows a bytearray: one copy less)."""
    if values.shape[0] == 0:
        return b""
    values = prepare(values, precision)
    if separator == b"," and prefix == b"[":
        # JSON's rows: orjson's own opening "[" is the first row's, its
        # closing "]" and every row's last comma become a newline, and one
        # replacement makes each newline a row end and the next row's "[";
        # the "[" after the last is cut off the end (no copy)
        text = bytearray(orjson.dumps(values.reshape(-1), option=_NUMPY))
        text[-1] = 10
        codes = np.frombuffer(text, dtype=np.uint8)
        commas = np.flatnonzero(codes == 44)
        codes[commas[values.shape[1] - 1 :: values.shape[1]]] = 10
        del codes  # text is resized below: no view of it may be left
        rows = text.replace(b"\n", row_end + prefix)
        del rows[-len(prefix):]
        return rows
    if separator == b",":
        # The numbers as one flat list "a,b,c,d", then every dims-th comma
        # becomes a newline, without any search and replace; other row ends
        # and prefixes (JSON's "[a,b],", a curve label) replace that newline,
        # a one-byte pattern, which is twice as fast as editing orjson's
        # nested-list text ("[[a,b],[c,d]]").
        text = bytearray(orjson.dumps(values.reshape(-1), option=_NUMPY))
        text[0:1] = b""
        text[-1:] = b","
        codes = np.frombuffer(text, dtype=np.uint8)
        commas = np.flatnonzero(codes == 44)
        codes[commas[values.shape[1] - 1 :: values.shape[1]]] = 10
        if row_end == b"\n" and not prefix:
            return bytes(text)
        return prefix + text[:-1].replace(b"\n", row_end + prefix) + row_end
    body = orjson.dumps(values, option=_NUMPY)[2:-2]  # drop the outer "[[" and "]]"
    body = body.replace(b",", separator)
    body = body.replace(b"]" + separator + b"[", row_end + prefix)
    return prefix + body + row_end
