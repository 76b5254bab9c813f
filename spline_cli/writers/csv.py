"""CSV output (docs/reference.md sections 6 and 11): a header row, then one
row per sample.

The columns are the coordinates, with a leading ``curve`` column when there
are several curves, or with --fields exactly the chosen fields (``curve``
first when chosen).
"""

from __future__ import annotations

from functools import partial
from typing import BinaryIO

import numpy as np

from spline_cli.common.fields import INTEGER_FIELDS, value_fields
from spline_cli.common.names import coordinate_names
from spline_cli.writers.numbers import format_rows
from spline_cli.writers.sampled import SampledCurve, TextMap, csv_field, in_row_blocks, serial_texts


def write_csv(stream: BinaryIO, curves: list[SampledCurve], precision: int | None = None,
              fields: tuple[str, ...] | None = None, texts: TextMap = serial_texts) -> None:
    """The curves' samples as CSV: their coordinates (fields None), or the
    value fields --fields chose, in that order; ``texts`` formats the blocks
    (writers.sampled.TextMap: here, or on every core)."""
    if fields is None:
        labelled = len(curves) > 1
        columns = tuple(coordinate_names(curves[0].dims))
        header = (("curve",) if labelled else ()) + columns
    else:
        labelled = fields[0] == "curve"
        columns, header = value_fields(fields), fields
    # every id is checked (and quoted) before the header is written: a refused one leaves no output
    prefixes = [(csv_field(curve.label) + ",").encode() if labelled else b"" for curve in curves]
    stream.write((",".join(header) + "\n").encode())
    for curve, prefix in zip(curves, prefixes, strict=True):
        format_block = partial(format_columns, columns=columns, precision=precision, prefix=prefix)
        for text in texts(format_block, in_row_blocks(curve.chunks()), curve.count, curve.indexed):
            stream.write(text)


def format_columns(values: np.ndarray, columns: tuple[str, ...], precision: int | None,
                   prefix: bytes = b"") -> bytes:
    """Rows of values (rows, len(columns)) as CSV lines, each after prefix
    (``label,`` or nothing); the integer fields without ".0".  An empty
    block gives no text."""
    if values.shape[0] == 0:
        return b""
    if not columns:  # --fields curve: the label alone
        return (prefix[:-1] + b"\n") * values.shape[0]
    integer = [position for position, name in enumerate(columns) if name in INTEGER_FIELDS]
    if not integer:
        return format_rows(values, precision, prefix=prefix)
    text = format_rows(values, precision)
    codes = np.frombuffer(text, dtype=np.uint8)
    ends = np.flatnonzero((codes == 44) | (codes == 10)).reshape(-1, values.shape[1])  # "," and "\n"
    cut = ends[:, integer].ravel()
    if np.all(codes[cut - 2] == 46) and np.all(codes[cut - 1] == 48):  # ".0"
        keep = np.ones(codes.shape[0], dtype=bool)
        keep[cut - 2] = keep[cut - 1] = False
        text = codes[keep].tobytes()
    if prefix:
        text = prefix + text[:-1].replace(b"\n", b"\n" + prefix) + b"\n"
    return text
