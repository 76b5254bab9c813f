"""What every writer shares: the record of one sampled curve, the SVG
options, and the quoting of curve ids in CSV and JSON.

Writers take a binary stream and a list of SampledCurve; they know nothing
about which spline made the samples.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, BinaryIO

import numpy as np

from spline_cli.common.errors import DataError, shown

#: Rows a writer formats at a time: a block handed over whole (a short curve
#: sampled at once) is cut to this, so the text in memory stays small.
WRITE_ROWS = 1 << 16


@dataclass
class SampledCurve:
    """What a writer needs of one curve.

    label: the id written in the ``curve`` column / JSON ``id`` / SVG title;
    chunks: called with no arguments, gives a fresh iterator over the samples
    in consecutive blocks of shape (rows, columns) — a curve of any length is
    written in flat memory, and SVG can pass over it twice (view, then points);
    the columns are the coordinates, or with --fields the value fields
    (common.fields.value_fields); a block may be empty.
    control: (n, dims) control points (for overlays); closed: whether the
    control polygon is a loop; count: the number of samples chunks() gives,
    where known (for progress reports only); plan: the curve plan
    (curves.plan) the samples came from, for exact Bézier paths and overlays
    (None: the writer has only the samples); samples_per_segment: N of the
    S*N+1 rule, where the samples follow it (the curvature comb's density);
    y_down: the coordinates are screen coordinates, y pointing down (read
    from an SVG drawing), which a drawing follows unless told (drawing_y_up).
    indexed: None, or the blocks of chunks() in any order: (their count,
    the function that makes block k; sampling.uniform.indexed_blocks), for
    worker processes that make and format blocks apart (pipeline.parallel).
    hulls: None, or with ``indexed`` bounds of those blocks without their
    samples ((count, the function that gives block k's (1, 2, dims)
    [[low, high]]); sampling.uniform.indexed_hulls): a drawing's view makes
    only the blocks that can hold its extremes.
    """

    label: Any
    chunks: Callable[[], Iterable[np.ndarray]]
    control: Any
    dims: int
    closed: bool = False
    count: int | None = None
    plan: Any = None
    samples_per_segment: int | None = None
    y_down: bool = False
    indexed: tuple[int, Callable[[int], np.ndarray]] | None = None
    hulls: tuple[int, Callable[[int], np.ndarray]] | None = None

    @property
    def points(self) -> np.ndarray:
        """All samples in one array (for small curves and tests)."""
        return np.concatenate(list(self.chunks()))


@dataclass
class SampledRun:
    """Many small curves sampled together, for CSV output (pipeline.convert:
    a table of curves without ids, held as arrays), with no Python object
    per curve.

    labels: (curves,) each curve's label (its position among all curves);
    counts: (curves,) its number of samples; chunks: called with no
    arguments, gives a fresh iterator over blocks of whole curves' samples
    in order, each (rows, dims); block_curves: how many curves each block
    holds; count: all the samples (progress reports).
    """

    labels: np.ndarray
    counts: np.ndarray
    chunks: Callable[[], Iterable[np.ndarray]]
    block_curves: list[int]
    dims: int
    count: int | None = None
    y_down: bool = False

    def __len__(self) -> int:
        return int(self.labels.shape[0])


def curve_count(curves: Iterable[SampledCurve | SampledRun]) -> int:
    """How many curves a writer's list holds (a SampledRun counts its curves)."""
    return sum(len(curve) if isinstance(curve, SampledRun) else 1 for curve in curves)


@dataclass
class SvgOptions:
    """How write_svg draws (the SVG options of ``convert``)."""

    #: True: y points up (a flip transform), False: down as in SVG, None: as
    #: the curves' input has it (drawing_y_up)
    y_up: bool | None = None
    #: "equal": one scale for x and y (the numbers are the data); "fill": each
    #: axis scaled to fill width x height (the numbers are pixels, svg.py)
    aspect: str = "equal"
    show: tuple[str, ...] = ()
    precision: int | None = None
    pixels: int = 800
    #: "polyline" (the samples) or "path" (exact cubic Bézier segments from the plan)
    style: str = "polyline"
    #: one stroke colour for every curve (default: svg.PALETTE in turn); canonical colors.parse_color text
    stroke: str | None = None
    #: curve stroke width in user units (default: the drawing's extent / 300)
    stroke_width: float | None = None
    #: pixel size: both fit the drawing into width x height, one keeps the aspect ratio
    width: int | None = None
    height: int | None = None
    background: str | None = None


def in_row_blocks(blocks: Iterable[np.ndarray], rows: int = WRITE_ROWS) -> Iterator[np.ndarray]:
    """The blocks, any longer than ``rows`` cut into consecutive parts of at most that many rows."""
    for block in blocks:
        if block.shape[0] <= rows:
            yield block
            continue
        for first in range(0, block.shape[0], rows):
            yield block[first : first + rows]


#: How a writer turns blocks of samples into text: ``texts(format_block,
#: blocks, rows, indexed)`` yields ``format_block(block)`` for every block,
#: in order (serial_texts; or formatted in worker processes,
#: pipeline.parallel).  rows: how many samples the blocks hold, where known
#: (a hint: a pool of workers pays only for large outputs); indexed: None,
#: or the same blocks as SampledCurve.indexed, which workers can make
#: themselves.  format_block gives bytes, or a tuple of bytes (one text per
#: key of a JSON curve), or any other small result (a block's bounds).
#:
#: Given ``stream=`` as well (format_block then gives bytes), a TextMap may
#: put the texts onto the stream itself, at its position, and advance it:
#: workers that write their texts straight into the output file
#: (pipeline.parallel).  It then yields only ints, the bytes it has put
#: there, and never a text; else it yields the texts (write_texts takes
#: both).
TextMap = Callable[..., Iterator[Any]]


def serial_texts(format_block: Callable[[np.ndarray], Any], blocks: Iterable[np.ndarray],
                 rows: int | None = None, indexed: tuple[int, Callable[[int], np.ndarray]] | None = None,
                 stream: BinaryIO | None = None) -> Iterator[Any]:
    """The TextMap of one core: each block formatted here, in turn (and
    yielded: the caller writes it)."""
    for block in blocks:
        yield format_block(block)


def write_texts(stream: BinaryIO, texts: TextMap, format_block: Callable[[np.ndarray], bytes],
                blocks: Iterable[np.ndarray], rows: int | None = None,
                indexed: tuple[int, Callable[[int], np.ndarray]] | None = None, drop: int = 0) -> int:
    """Every block's text (``format_block``, through ``texts``) onto the
    stream in order, without the last ``drop`` bytes of them all (JSON's
    last ",\\n", a point list's last newline; the last text that is not
    empty holds at least that many); returns the bytes that stay written.

    A text is held back one block only where ``drop`` asks for it; texts
    that the TextMap wrote itself are cut by moving the stream back (it is
    then a file of this process's own: pipeline.parallel writes no other)."""
    pending, direct = b"", 0
    for text in texts(format_block, blocks, rows, indexed, stream=stream):
        if isinstance(text, int):  # already on the stream, at its place
            direct += text
        elif not drop:
            stream.write(text)
            direct += len(text)
        elif text:
            stream.write(pending)
            direct += len(pending)
            pending = text
    if pending:
        stream.write(pending[: len(pending) - drop])
        return direct + len(pending) - drop
    if direct and drop:
        stream.seek(stream.tell() - drop)
        return direct - drop
    return direct


def drawing_y_up(curves: Iterable[SampledCurve], y_up: bool | None) -> bool:
    """Whether a drawing of ``curves`` has y pointing up: ``y_up`` when
    given (--y-up, --y-down), else up unless every curve has screen
    coordinates (SVG input is drawn as it was drawn; data from CSV, JSON and
    GeoJSON, and samples from Python, with y up)."""
    if y_up is not None:
        return y_up
    kinds = [curve.y_down for curve in curves]
    return not (kinds and all(kinds))


def mixed_orientations(curves: Iterable[SampledCurve]) -> bool:
    """Whether some curves have y pointing down (SVG input) and others up."""
    kinds = {curve.y_down for curve in curves}
    return len(kinds) > 1


#: What makes a curve id a quoted CSV field: the delimiter, the quote, the
#: comment sign, and every character some reader ends a line at
#: (str.splitlines: VT, FF, FS, GS, RS, NEL, U+2028, U+2029).
CSV_QUOTED = frozenset(',"#\t\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029')
#: What no CSV field of spline-cli's can hold: a line break (a field never
#: spans lines, docs/reference.md section 5) and NUL (a table is text).
CSV_UNWRITABLE = frozenset("\n\r\x00")


def csv_field(value: Any) -> str:
    """A curve id as one CSV field that spline-cli's table reader reads back
    as the same text: quoted (a quote doubled) when it holds a character of
    CSV_QUOTED, is empty, or has surrounding spaces; plain ids as they are.
    An id holding a character of CSV_UNWRITABLE, or a lone surrogate, is a
    DataError (check_csv_label)."""
    text = str(value)
    check_csv_label(text)
    if not text or text != text.strip() or not CSV_QUOTED.isdisjoint(text):
        return '"' + text.replace('"', '""') + '"'
    return text


def check_csv_label(text: str) -> None:
    """A DataError for a curve id that no CSV field can carry."""
    if not CSV_UNWRITABLE.isdisjoint(text):
        raise DataError(f"curve {shown(text)}: a curve id in CSV cannot hold a line break or a NUL character"
                        " (a CSV row is one line); write JSON (--to json) to keep it")
    _check_unicode(text)


def json_scalar(value: Any) -> bytes:
    """A curve id (a string or a number) as JSON text, UTF-8; U+2028 and
    U+2029, which JavaScript before ES2019 reads as line ends inside a
    string, escaped as JSON allows."""
    import json  # here: a CSV conversion's start-up does not need it

    if isinstance(value, str):
        _check_unicode(value)
    text = json.dumps(value, ensure_ascii=False)
    return text.replace("\u2028", "\\u2028").replace("\u2029", "\\u2029").encode()


def _check_unicode(text: str) -> None:
    """A DataError for text that UTF-8 cannot encode (a lone surrogate)."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise DataError(f"curve {shown(text)}: a curve id must be Unicode text (it holds a lone surrogate)") from None
