"""JSON output (docs/reference.md sections 6 and 11):
``{"curves": [{"id": ..., "points": [[x, y], ...]}, ...]}``, one sample per
line so that differences read well.

With --fields, "points" holds the chosen coordinates (in the order chosen)
and every other value field is a key of its own with one number per
sample.  The samples are computed once: the first key is written while they
stream, every further key is spooled (memory while small, then a temporary
file) and copied after it.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Iterable
from functools import partial
from typing import BinaryIO

import numpy as np

from spline_cli.common.fields import INTEGER_FIELDS, coordinate_index, value_fields
from spline_cli.writers.numbers import format_rows
from spline_cli.writers.sampled import SampledCurve, TextMap, in_row_blocks, json_scalar, serial_texts, write_texts

#: One key of a curve's object: its name and the text of a block of samples
#: for it, every value followed by ",\n".
Key = tuple[bytes, Callable[[np.ndarray], bytes]]


def write_json(stream: BinaryIO, curves: list[SampledCurve], precision: int | None = None,
               fields: tuple[str, ...] | None = None, texts: TextMap = serial_texts) -> None:
    """The curves' samples as JSON: their coordinates as "points" (fields
    None), or the value fields --fields chose; ``texts`` formats the blocks
    (writers.sampled.TextMap: here, or on every core)."""
    keys = _keys(fields, precision)
    stream.write(b'{"curves":[\n')
    for index, curve in enumerate(curves):
        stream.write(b'{"id":' + json_scalar(curve.label))
        _write_keys(stream, in_row_blocks(curve.chunks()), keys, texts, curve.count, curve.indexed)
        stream.write(b"}" + (b",\n" if index < len(curves) - 1 else b"\n"))
    stream.write(b"]}\n")


def _keys(fields: tuple[str, ...] | None, precision: int | None) -> list[Key]:
    """The keys of each curve's object, in order, with their formatters."""
    if fields is None:  # every column is a coordinate
        return [(b"points", _points(slice(None), precision))]
    values = value_fields(fields)
    coordinates = [position for position, name in enumerate(values)
                   if (where := coordinate_index(name)) and where[0] == 0]
    keys: list[Key] = [(b"points", _points(coordinates, precision))] if coordinates else []
    for position, name in enumerate(values):
        if position not in coordinates:
            numbers = _integers(position) if name in INTEGER_FIELDS else _numbers(position, precision)
            keys.append((name.encode(), numbers))
    return keys


def _points(columns: slice | list[int], precision: int | None) -> Callable[[np.ndarray], bytes]:
    """The formatter of the coordinates: ``[x,y],\\n`` a sample (a partial
    of a module function, which a worker process can be sent)."""
    return partial(_point_rows, columns, precision)


def _point_rows(columns: slice | list[int], precision: int | None, block: np.ndarray) -> bytes:
    return format_rows(block[:, columns], precision, row_end=b"],\n", prefix=b"[")


def _integers(position: int) -> Callable[[np.ndarray], bytes]:
    """The formatter of an integer column: ``k,\\n`` a sample."""
    return lambda block: b"".join(b"%d,\n" % value for value in block[:, position].astype(np.int64).tolist())


def _numbers(position: int, precision: int | None) -> Callable[[np.ndarray], bytes]:
    """The formatter of a column of numbers: ``v,\\n`` a sample."""
    return lambda block: format_rows(block[:, position : position + 1], precision, row_end=b",\n")


def _write_keys(stream: BinaryIO, blocks: Iterable[np.ndarray], keys: list[Key], texts: TextMap = serial_texts,
                rows: int | None = None, indexed: tuple[int, Callable[[int], np.ndarray]] | None = None) -> None:
    """``,"key":[\\n...\\n]`` for every key, from one pass over the blocks
    (``texts`` formats each block's texts of all the keys at once).

    The first key's text goes straight to the stream, one block behind, so
    that the last value's comma can go (an empty block gives no text and
    changes nothing); the others are spooled and copied without it.
    """
    if not keys:  # --fields curve: the id alone, but the samples are still computed (and checked)
        for _ in blocks:
            pass
        return
    name, rest = keys[0][0], keys[1:]
    if not rest:  # one key (the usual "points"): its texts go onto the stream as they come
        stream.write(b',"' + name + b'":[\n')
        write_texts(stream, texts, keys[0][1], blocks, rows, indexed, drop=2)  # without the last ",\n"
        stream.write(b"\n]")
        return
    spools = [tempfile.SpooledTemporaryFile(max_size=1 << 22) for _ in rest]
    try:
        stream.write(b',"' + name + b'":[\n')
        pending = b""
        formatters = [format_block for _, format_block in keys]
        for text, *others in texts(partial(_all_keys, formatters), blocks, rows, indexed):
            if text:
                stream.write(pending)
                pending = text
            for other, spool in zip(others, spools, strict=True):
                spool.write(other)
        stream.write(pending[:-2] + b"\n]")  # without the last ",\n"
        for (name, _), spool in zip(rest, spools, strict=True):
            stream.write(b',"' + name + b'":[\n')
            _copy(spool, stream, spool.tell() - 2)
            stream.write(b"\n]")
    finally:
        for spool in spools:
            spool.close()


def _all_keys(formatters: list[Callable[[np.ndarray], bytes]], block: np.ndarray) -> tuple[bytes, ...]:
    """The texts of one block for every key, in order."""
    return tuple(format_block(block) for format_block in formatters)


def _copy(spool: BinaryIO, stream: BinaryIO, size: int) -> None:
    """The first size bytes of the spool (nothing if size < 0) onto the stream."""
    spool.seek(0)
    remaining = size
    while remaining > 0:
        data = spool.read(min(remaining, 1 << 22))
        stream.write(data)
        remaining -= len(data)
