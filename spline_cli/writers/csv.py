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
from spline_cli.writers.sampled import (
    SampledCurve,
    SampledRun,
    TextMap,
    csv_field,
    curve_count,
    in_row_blocks,
    serial_texts,
    write_texts,
)


def write_csv(stream: BinaryIO, curves: list[SampledCurve | SampledRun], precision: int | None = None,
              fields: tuple[str, ...] | None = None, texts: TextMap = serial_texts) -> None:
    """The curves' samples as CSV: their coordinates (fields None), or the
    value fields --fields chose, in that order; ``texts`` formats the blocks
    (writers.sampled.TextMap: here, or on every core)."""
    if fields is None:
        labelled = curve_count(curves) > 1
        columns = tuple(coordinate_names(curves[0].dims))
        header = (("curve",) if labelled else ()) + columns
    else:
        labelled = fields[0] == "curve"
        columns, header = value_fields(fields), fields
    # every id is checked (and quoted) before the header is written: a refused one leaves no output
    # (a SampledRun's labels are positions, which need neither)
    prefixes = [b"" if isinstance(curve, SampledRun) else (csv_field(curve.label) + ",").encode() if labelled
                else b"" for curve in curves]
    stream.write((",".join(header) + "\n").encode())
    for curve, prefix in zip(curves, prefixes, strict=True):
        if isinstance(curve, SampledRun):
            _write_run(stream, curve, precision, labelled)
            continue
        format_block = partial(format_columns, columns=columns, precision=precision, prefix=prefix)
        write_texts(stream, texts, format_block, in_row_blocks(curve.chunks()), curve.count, curve.indexed)


def _write_run(stream: BinaryIO, run: SampledRun, precision: int | None, labelled: bool) -> None:
    """A SampledRun's rows, a block of whole curves at a time, each row after its curve's ``label,``."""
    done = 0
    for block, curves in zip(run.chunks(), run.block_curves, strict=True):
        text = format_rows(block, precision)
        if labelled:
            labels = run.labels[done : done + curves].tolist()
            text = with_prefixes(text, [f"{label},".encode() for label in labels], run.counts[done : done + curves])
        stream.write(text)
        done += curves


def with_prefixes(text: bytes, prefixes: list[bytes], counts: np.ndarray) -> bytes:
    """Lines of text, the first counts[0] after prefixes[0], the next
    counts[1] after prefixes[1], ...: every byte placed at once (numpy), not
    a replace per curve."""
    codes = np.frombuffer(text, dtype=np.uint8)
    ends = np.flatnonzero(codes == 10)
    line_starts = np.concatenate([[0], ends[:-1] + 1])
    lengths = np.repeat(np.array([len(prefix) for prefix in prefixes], dtype=np.int64), counts)  # per line
    before = np.cumsum(lengths) - lengths
    out = np.empty(codes.shape[0] + int(lengths.sum()), dtype=np.uint8)
    taken = np.repeat(line_starts + before, lengths) + (np.arange(int(lengths.sum())) - np.repeat(before, lengths))
    is_text = np.ones(out.shape[0], dtype=bool)
    is_text[taken] = False
    out[taken] = np.frombuffer(b"".join(prefix * count for prefix, count in zip(prefixes, counts.tolist(),
                                                                                 strict=True)), dtype=np.uint8)
    out[is_text] = codes
    return out.tobytes()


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
