"""SVG output (docs/reference.md sections 6 and 13): a standalone SVG 1.1
document, one <polyline> (or exact Bézier <path>) per curve, with optional
overlays.

The point lists are formatted once into a spool while the view is measured
from the same numbers; svgwrite then builds the document around
placeholders, and the point lists are copied into them as it is written,
never held in svgwrite's element tree.  write_svg goes through these steps:

    _format_points   every point list into the spool, the view's bounds taken
    _fit_view        the view box, its pixel size and the unit of line widths
                     (--aspect fill: _fit_fill, from a first pass that only
                     measures, then the points are formatted as pixels)
    _skeleton        the document, its background and the y-up transform
    _add_comb, _add_curves, _add_control_polygon, _add_control_points,
    _add_joints, _add_tangents
                     the layers, bottom to top
    _write_document  the document with the point lists in its placeholders
"""

from __future__ import annotations

import functools
import io
import re
import threading
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any, BinaryIO

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.common.names import DEFAULTS, PIXELS_RANGE
from spline_cli.writers import overlays
from spline_cli.writers.numbers import format_number, format_rows, prepare
from spline_cli.writers.sampled import (
    SampledCurve,
    SvgOptions,
    TextMap,
    drawing_y_up,
    in_row_blocks,
    serial_texts,
    write_texts,
)

#: Distinct stroke colours, one per curve in turn.
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2")
#: The point lists' spool is memory up to this size, then a temporary file.
SPOOL_BYTES = 1 << 23
#: A curve of at most this many samples is formatted into the spool (made once); a longer one
#: of the S*N+1 rule is made again when written, its text never spooled (_PointText).
SPOOLED_ROWS = 1 << 16
#: Characters that XML 1.0 cannot carry, even escaped (they become U+FFFD in an SVG title).
NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def write_svg(stream: BinaryIO, curves: list[SampledCurve], options: SvgOptions | None = None,
              texts: TextMap = serial_texts) -> None:
    """A standalone SVG 1.1 document, one <polyline> per curve carrying the
    curve's own coordinates (or with style "path" a <path> of its exact
    Bézier segments); the view is fitted only through viewBox (and y up
    through a transform).  3-D curves are drawn as their x, y projection.

    With ``options.aspect == "fill"`` x and y are scaled apart to fill
    width x height, and that cannot be left to a transform: it would stretch
    the strokes, dots and dashes, and resvg (the PNG renderer) ignores
    ``vector-effect="non-scaling-stroke"``.  The points are then written in
    pixels, (x - x_left) * width / view width and likewise y, line widths
    in pixels too.  The curvature comb is refused there (a DataError):
    unequal scales change the curvature the picture shows.
    """
    options = options or SvgOptions()
    y_up = drawing_y_up(curves, options.y_up)
    if options.aspect == "fill":
        view = _fit_fill(_measured_bounds(curves, options), options)
        text = _PointText(options.precision, view.place, texts=texts)
        points = _format_points(text, curves, options)
    else:
        text = _PointText(options.precision, texts=texts)
        points = _format_points(text, curves, options)
        view = _fit_view(text.bounds(), options, y_up)
    drawing, root = _skeleton(view, options, y_up)
    slots = _Placeholders(curves)
    if points.combs:  # under the curves
        _add_comb(drawing, root, points.combs, slots, view)
    _add_curves(drawing, root, curves, points.curves, slots, view, options)
    if "control" in options.show:
        _add_control_polygon(drawing, root, curves, points.controls, slots, view)
    if "points" in options.show:
        _add_control_points(drawing, root, curves, view, options.precision)
    if "joints" in options.show:
        _add_joints(drawing, root, curves, view, options.precision)
    if "tangents" in options.show:
        _add_tangents(drawing, root, curves, view, options.precision)
    _write_document(stream, drawing, slots, text)


class _Spool:
    """Bytes in memory up to ``limit``, then in a temporary file: what
    tempfile.SpooledTemporaryFile does, with tempfile (and shutil, random
    behind it) imported only by a drawing that needs the file."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.file: io.BytesIO | BinaryIO = io.BytesIO()
        self.rolled = False

    def write(self, data: bytes) -> None:
        if not self.rolled and self.file.tell() + len(data) > self.limit:
            import tempfile

            held, self.file = self.file, tempfile.TemporaryFile()
            self.file.write(held.getbuffer())
            self.rolled = True
        self.file.write(data)

    def tell(self) -> int:
        return self.file.tell()

    def seek(self, offset: int) -> None:
        self.file.seek(offset)

    def read(self, size: int) -> bytes:
        return self.file.read(size)

    def flush(self) -> None:
        self.file.flush()

    def fileno(self) -> int:
        return self.file.fileno()


# ---------------------------------------------------------------- point lists


class _PointText:
    """The point lists of an SVG, each formatted ("x,y" a line) while the
    document is written, after the bounds of all of them were taken from the
    same numbers (the viewBox comes first).  A list whose samples can be
    made again cheaply (``again``: samples of the S*N+1 rule, or held) is
    bounded now and formatted straight into the document later, by ``texts``
    (writers.sampled.TextMap: here, or on every core); any other (the
    searches of --spacing and --tolerance) is formatted once into a spool
    (memory while small, then a temporary file) and copied from there.

    place: None (the numbers are the data's), or the map of (rows, 2) data
    coordinates to pixels of --aspect fill (_View.place); writing: False
    for a pass that only takes the bounds (of the data, before place).
    """

    def __init__(self, precision: int | None, place: Callable[[np.ndarray], np.ndarray] | None = None,
                 writing: bool = True, texts: TextMap = serial_texts) -> None:
        self.precision = precision
        self.place = place
        self.writing = writing
        self.texts = texts
        self.spool = _Spool(SPOOL_BYTES)
        #: per point list: (start, end) in the spool, or (a factory of its blocks, their rows or None)
        self.spans: list[tuple[int, int] | tuple[Callable[[], Iterable[np.ndarray]], int | None]] = []
        self.lows: list[np.ndarray] = []
        self.highs: list[np.ndarray] = []
        self.indexed: dict[int, tuple[int, Callable[[int], np.ndarray]] | None] = {}

    def add(self, blocks: Iterable[np.ndarray], bounded: bool = True,
            again: Callable[[], Iterable[np.ndarray]] | None = None, rows: int | None = None,
            indexed: tuple[int, Callable[[int], np.ndarray]] | None = None,
            hulls: tuple[int, Callable[[int], np.ndarray]] | None = None) -> int:
        """Take one point list's bounds (unless not ``bounded``) and format
        it, into the spool or, given ``again`` (a factory of the same blocks
        afresh, with ``rows`` samples where known and ``indexed`` and
        ``hulls`` as SampledCurve's), when it is copied; returns its index."""
        if again is not None and self.writing:
            if bounded and self.place is None and indexed is not None and hulls is not None:
                self._bound_by_hulls(indexed, hulls)
            elif bounded and self.place is None:  # only the bounds: on every core, as the text will be
                bound_block = functools.partial(block_bounds, self.precision)
                for bounds in self.texts(bound_block, in_row_blocks(blocks), rows, indexed):
                    if bounds.shape[0]:
                        self._fold(bounds[:, 0].min(axis=0), bounds[:, 1].max(axis=0))
            self.spans.append((again, rows))
            self.indexed[len(self.spans) - 1] = indexed
            return len(self.spans) - 1
        start = self.spool.tell()
        if not (self.writing or bounded):
            blocks = ()
        for block in in_row_blocks(blocks):
            if self.place is not None:  # pixels of --aspect fill (the view is known)
                self.spool.write(self._format(block))
                continue
            xy = prepare(block[:, :2], self.precision)
            if bounded:
                self._bound(xy)
            if self.writing:
                self.spool.write(format_rows(xy, None, row_end=b"\n"))
        end = self.spool.tell()
        self.spans.append((start, max(start, end - 1)))  # without the last newline
        return len(self.spans) - 1

    def _bound_by_hulls(self, indexed: tuple[int, Callable[[int], np.ndarray]],
                        hulls: tuple[int, Callable[[int], np.ndarray]]) -> None:
        """The bounds of a long curve's samples, the same numbers as bounding
        every block, from the few blocks that can hold an extreme.  Every
        block's hull (a box that holds its samples, from its points alone) is
        taken first; blocks whose hull is not known are made first, in order
        (each is checked as every block is, so an error is the one bounding
        them all would give); then, for each of the four extremes, blocks in
        the order of their hull's side, until a hull lies beyond what is
        found.  A block left out holds no sample beyond the extreme found,
        nor, rounding being monotone, a written number beyond it."""
        count, make = indexed
        boxes = np.concatenate([hulls[1](index) for index in range(count)])[:, :, :2]
        made: set[int] = set()
        low, high = np.full(2, np.inf), np.full(2, -np.inf)  # the samples' extremes so far

        def take(index: int) -> None:
            nonlocal low, high
            made.add(index)
            block = make(index)
            if block.shape[0]:
                raw = _bounds_of(block[:, :2])
                low, high = np.minimum(low, raw[0]), np.maximum(high, raw[1])
                bounds = block_bounds(self.precision, block)
                self._fold(bounds[0, 0], bounds[0, 1])

        for index in np.flatnonzero(~np.isfinite(boxes).all(axis=(1, 2))).tolist():
            take(index)
        for axis in range(2):
            for side, sign in ((0, 1.0), (1, -1.0)):  # the lows ascending, the highs descending
                for index in np.argsort(sign * boxes[:, side, axis], kind="stable").tolist():
                    edge = boxes[index, side, axis]
                    if (edge > low[axis]) if side == 0 else (edge < high[axis]):
                        break
                    if index not in made:
                        take(index)

    def _format(self, block: np.ndarray) -> bytes:
        """A block's x, y as the document holds them, "x,y" a line."""
        xy = block[:, :2] if self.place is None else self.place(block[:, :2])
        return format_rows(prepare(xy, self.precision), None, row_end=b"\n")

    def _bound(self, xy: np.ndarray) -> None:
        if xy.shape[0]:
            bounds = _bounds_of(xy)
            self._fold(bounds[0], bounds[1])

    def _fold(self, low: np.ndarray, high: np.ndarray) -> None:
        self.lows.append(low)
        self.highs.append(high)
        if len(self.lows) >= 1024:  # many curves: the bounds so far folded into one, memory stays flat
            self.lows = [np.min(self.lows, axis=0)]
            self.highs = [np.max(self.highs, axis=0)]

    def measure(self, blocks: Iterable[np.ndarray]) -> None:
        """Take the bounds of points drawn in another form (a Bézier path's
        samples, arrow tips) without writing them."""
        if self.place is not None:  # the view is known already
            return
        for block in blocks:
            self._bound(prepare(block[:, :2], self.precision))

    def bounds(self) -> tuple[float, float, float, float]:
        """x0, y0, x1, y1 of what is drawn: the coordinates as written."""
        low, high = np.min(self.lows, axis=0), np.max(self.highs, axis=0)
        return float(low[0]), float(low[1]), float(high[0]), float(high[1])

    def copy(self, index: int, stream: BinaryIO) -> None:
        """Point list ``index`` onto the stream."""
        start, end = self.spans[index]
        if callable(start):  # formatted now, without the last newline
            write_texts(stream, self.texts, self._format, in_row_blocks(start()), end, self.indexed[index], drop=1)
            return
        if self._copy_in_kernel(start, end, stream):
            return
        self.spool.seek(start)
        remaining = end - start
        while remaining > 0:
            data = self.spool.read(min(remaining, 1 << 22))
            stream.write(data)
            remaining -= len(data)

    def _copy_in_kernel(self, start: int, end: int, stream: BinaryIO) -> bool:
        """Large spools are files: let the kernel copy them (os.sendfile)."""
        import os

        if end - start < 1 << 24 or not self.spool.rolled or not hasattr(os, "sendfile"):
            return False
        try:
            target = stream.fileno()
        except (AttributeError, OSError, ValueError):
            return False
        self.spool.flush()
        stream.flush()
        source = self.spool.fileno()
        offset = start
        try:
            while offset < end:
                sent = os.sendfile(target, source, offset, end - offset)
                if sent == 0:
                    raise OSError("sendfile copied nothing")
                offset += sent
        except OSError:
            if offset != start:
                raise
            return False
        return True


def block_bounds(precision: int | None, block: np.ndarray) -> np.ndarray:
    """The bounds of a block's x, y as the document writes them: shape
    (1, 2, 2), [[x min, y min], [x max, y max]], or (0, 2, 2) for an empty
    block (blocks' bounds stack along the first axis).  At full precision
    the written numbers are the samples + 0.0 (numbers.prepare), and
    min(v + 0.0) = min(v) + 0.0: the bounds are taken first and only they
    are prepared, no copy of the block; rounded ones are prepared first."""
    if block.shape[0] == 0:
        return np.empty((0, 2, 2))
    if precision is None:
        return prepare(_bounds_of(block[:, :2]), None)[None]
    return _bounds_of(prepare(block[:, :2], precision))[None]


def _bounds_of(xy: np.ndarray) -> np.ndarray:
    """[[x min, y min], [x max, y max]] of (rows, 2) points, rows > 0."""
    if xy.shape[0] <= 256:  # a short list: one reduction each way
        return np.stack([xy.min(axis=0), xy.max(axis=0)])
    # per column: numpy reduces a long strided column far faster than an (n, 2) array along axis 0
    return np.array([[xy[:, 0].min(), xy[:, 1].min()], [xy[:, 0].max(), xy[:, 1].max()]])


@dataclass
class _FormattedPoints:
    """Indices of the point lists in the spool: per curve one list, or
    (start, Bézier control points) of a path; per curve its control points
    (with any overlay shown); per drawn curve its comb (teeth, tips)."""

    curves: list[int | tuple[int, int]] = field(default_factory=list)
    controls: list[int] = field(default_factory=list)
    combs: list[tuple[int, int]] = field(default_factory=list)


def _format_points(text: _PointText, curves: list[SampledCurve], options: SvgOptions) -> _FormattedPoints:
    """Every point list the drawing holds, into the spool; the bounds cover
    all that is drawn (the curves, the control points with an overlay, the
    tangents' arrow tips)."""
    points = _FormattedPoints()
    for curve in curves:
        if options.style == "path" and overlays.has_pieces(curve.plan):
            text.measure(curve.chunks())  # the same view as the polyline's, not the control points' hull
            start = text.add(iter((overlays.bezier_start(curve.plan),)), bounded=False)
            points.curves.append((start, text.add(overlays.bezier_blocks(curve.plan), bounded=False)))
        else:  # the polynomial type is no piecewise cubic: its samples, as a polyline
            # a long curve of the S*N+1 rule is cheaper to make again than to spool: bounded now,
            # formatted straight into the document
            long = curve.samples_per_segment is not None and (curve.count is None or curve.count > SPOOLED_ROWS)
            again = curve.chunks if long else None
            points.curves.append(text.add(curve.chunks(), again=again, rows=curve.count, indexed=curve.indexed,
                                          hulls=curve.hulls if long else None))
    if options.show:  # the control points are drawn, so the view must hold them
        points.controls = [text.add(_rows_of(curve.control)) for curve in curves]
    if "tangents" in options.show:  # and the arrow tips
        for curve in curves:
            if curve.plan is not None:
                text.measure(position + tangent for position, tangent in overlays.joints(curve.plan))
    if "curvature" in options.show:
        points.combs = _format_combs(text, curves)
    return points


def _rows_of(points: Any, rows: int = 1 << 16) -> Iterator[np.ndarray]:
    """An array or PointStore in blocks of rows."""
    for start in range(0, len(points), rows):
        yield np.asarray(points[start : start + rows], dtype=float)


def _format_combs(text: _PointText, curves: list[SampledCurve]) -> list[tuple[int, int]]:
    """Format every curve's curvature comb (teeth, tips) into the spool; one
    scale for the whole drawing, so that the combs compare."""
    x0, y0, x1, y1 = text.bounds()
    extent = max(x1 - x0, y1 - y0)
    drawn = [curve for curve in curves if curve.plan is not None]
    density = {id(curve): curve.samples_per_segment or DEFAULTS["samples"] for curve in drawn}
    largest = max((overlays.largest_curvature(curve.plan, density[id(curve)]) for curve in drawn), default=0.0)
    scale = overlays.comb_scale(largest, extent if np.isfinite(extent) else 0.0)
    comb = []
    for curve in drawn:
        teeth = text.add(block for block, _ in overlays.comb_blocks(curve.plan, density[id(curve)], scale))
        tips = text.add(block for _, block in overlays.comb_blocks(curve.plan, density[id(curve)], scale))
        comb.append((teeth, tips))
    return comb


# ---------------------------------------------------------------- view


@dataclass
class _View:
    """box: the viewBox (x, y, width, height); flip: y0 + y1, the y-up
    transform's offset; stroke: the unit of line widths (the extent / 300);
    width, height: the size in pixels; place: None, or with --aspect fill
    the map of (rows, 2) data coordinates to the pixels written."""

    box: tuple[float, float, float, float]
    flip: float
    stroke: float
    width: int
    height: int
    place: Callable[[np.ndarray], np.ndarray] | None = None

    def written(self, xy: np.ndarray, precision: int | None) -> np.ndarray:
        """(rows, 2) data coordinates as the numbers the document holds."""
        return prepare(xy if self.place is None else self.place(xy), precision)


def _fit_view(bounds: tuple[float, float, float, float], options: SvgOptions, y_up: bool) -> _View:
    """The view box around what is drawn, with a margin of 5 % of its extent.

    --precision rounds the coordinates only: the view, line widths and radii
    keep full precision (a stroke of 0.0067 must not become 0.0).
    """
    x0, y0, x1, y1 = bounds
    extent = max(x1 - x0, y1 - y0)
    if not np.isfinite(extent) or extent <= 0.0:
        extent = max(1.0, abs(x0), abs(y0)) if extent == 0.0 else 1.0
    margin = extent * 0.05
    box = (x0 - margin, y0 - margin, (x1 - x0) + 2 * margin, (y1 - y0) + 2 * margin)
    if options.width is not None and options.height is not None:
        box = _widen_to_aspect(box, options.width / options.height)
    flip = y0 + y1
    if y_up and not np.isfinite(flip) and np.isfinite(box).all():
        # near the top of double range y0 + y1 overflows: flip about y = 0 instead, the view box with it
        box, flip = (box[0], -(box[1] + box[3]), box[2], box[3]), 0.0
    if not np.isfinite([*box, flip if y_up else 0.0]).all():
        _too_large()
    width, height = _pixel_size(box, options)
    return _View(box, flip, extent / 300.0, width, height)


def _too_large() -> None:
    # never "inf" or "null" in a viewBox or transform
    raise DataError("the drawing is too large for SVG: its view box leaves the range of double precision"
                    " numbers (use --to csv or --to json)")


def _measured_bounds(curves: list[SampledCurve], options: SvgOptions) -> tuple[float, float, float, float]:
    """The bounds of what is drawn, in data coordinates: the first pass of
    --aspect fill (nothing formatted)."""
    if "curvature" in options.show:
        raise DataError("--show curvature needs --aspect equal: unequal x and y scales change the curvature"
                        " that a picture shows")
    text = _PointText(None, writing=False)
    _format_points(text, curves, options)
    return text.bounds()


def _fit_fill(bounds: tuple[float, float, float, float], options: SvgOptions) -> _View:
    """--aspect fill: the bounds with a margin of 5 % of each axis's own
    extent, x and y each scaled to fill width x height pixels; the view box
    is 0 0 width height.  The map is (x - x0) * scale + pad per axis, with
    scale = pixels / (1.1 extent) and pad = the margin in pixels: measured
    from the data's own lowest value, so coordinates near 1e15 keep their
    detail (a left edge x0 - margin would round it away).  An axis of no
    extent (a horizontal or vertical line) borrows the other's, so it lies
    in the middle."""
    if options.width is None or options.height is None:
        raise DataError("--aspect fill needs both --width and --height (the size to fill)")
    x0, y0, x1, y1 = bounds
    extents = [x1 - x0, y1 - y0]
    if not np.isfinite(extents).all():
        _too_large()
    larger = max(extents)
    if larger <= 0.0:
        larger = max(1.0, abs(x0), abs(y0))
    spans = [extent * 1.1 if extent > 0.0 else larger * 1.1 for extent in extents]
    scale = np.array([options.width / spans[0], options.height / spans[1]])
    pad = np.array([(spans[0] - extents[0]) / 2, (spans[1] - extents[1]) / 2]) * scale
    if not (np.isfinite(scale).all() and np.isfinite(pad).all() and (scale > 0.0).all()):
        _too_large()
    origin = np.array([x0, y0])

    def place(xy: np.ndarray) -> np.ndarray:
        with np.errstate(over="ignore", invalid="ignore"):
            return (np.asarray(xy, dtype=float)[:, :2] - origin) * scale + pad

    width, height = options.width, options.height
    return _View((0.0, 0.0, float(width), float(height)), float(height), max(width, height) / 330.0, width, height,
                 place)


def _pixel_size(view: tuple[float, ...], options: SvgOptions) -> tuple[int, int]:
    """The SVG's width and height in pixels: --width and --height as given
    (the view has been widened to their aspect ratio), one of them with the
    other from the view's aspect ratio, or the longest side options.pixels."""
    if options.width is not None and options.height is not None:
        return options.width, options.height
    if options.width is not None:
        return options.width, _side("height", options.width * (view[3] / view[2]), "width")
    if options.height is not None:
        return _side("width", options.height * (view[2] / view[3]), "height"), options.height
    largest = max(view[2], view[3])
    # 800 * 1e306 would overflow: the ratio first
    return max(1, round(options.pixels * (view[2] / largest))), max(1, round(options.pixels * (view[3] / largest)))


def _side(name: str, pixels: float, given: str) -> int:
    """The side worked out from the other one and the drawing's ratio, in
    whole pixels: at least 1, at most the largest --width/--height (a
    drawing 11 times taller than wide at --width 1000000 would be 11 million
    pixels high, a ratio near the top of double range no number at all)."""
    largest = PIXELS_RANGE[1]
    if not pixels <= largest:  # NaN too
        size = f"{pixels:,.0f}" if pixels < 1e15 else f"{pixels:.3g}"
        raise DataError(f"the drawing's {name} would be {size} pixels, more than {largest:,}: choose a smaller"
                        f" --{given}, or give both --width and --height")
    return max(1, round(pixels))


def _widen_to_aspect(view: tuple[float, ...], aspect: float) -> tuple[float, ...]:
    """The view box widened about its centre to width / height = aspect, so
    that a drawing of a given pixel size fills it (and --background covers it)."""
    x, y, width, height = view
    if width / height < aspect:
        wider = height * aspect
        return (x - (wider - width) / 2, y, wider, height)
    taller = width / aspect
    return (x, y - (taller - height) / 2, width, taller)


# ---------------------------------------------------------------- document


def _no_network(*args: Any, **kwargs: Any) -> None:
    raise OSError("spline-cli does not fetch anything from the network")


def _validation_only(*args: Any, **kwargs: Any) -> bool:
    raise RuntimeError("svgwrite's debug validation is not used by spline-cli")


#: Held while svgwrite is imported: another thread must not take the half-imported module from sys.modules.
_SVGWRITE_IMPORT = threading.Lock()


def import_svgwrite():
    """Import svgwrite without the parts of its start-up spline-cli never uses.

    svgwrite imports urllib.request (and http, email, ...) only to embed web
    fonts, and compiles the regular expressions of svgwrite.data.svgparser
    only for its debug-mode validation; together they are most of its
    import time.  Stand-ins are seen while svgwrite is imported: their
    functions refuse, which also guarantees that writing SVG cannot touch the
    network.  Drawings are made with ``debug=False``, so svgwrite never calls
    the validators.  Threads drawing their first SVGs at once wait for one
    import (the stand-ins are process-wide while it runs).
    """
    import sys

    with _SVGWRITE_IMPORT:
        if "svgwrite" in sys.modules:
            return sys.modules["svgwrite"]
        return _import_with_stand_ins()


def _import_with_stand_ins():
    """svgwrite imported with the stand-ins in sys.modules (see import_svgwrite)."""
    import sys
    import types

    network = types.ModuleType("urllib.request")
    network.urlopen = _no_network
    parser = types.ModuleType("svgwrite.data.svgparser")
    for name in ("is_valid_transferlist", "is_valid_pathdata", "is_valid_animation_timing"):
        setattr(parser, name, _validation_only)
    stand_ins = {"urllib.request": network, "svgwrite.data.svgparser": parser}
    stand_ins = {name: module for name, module in stand_ins.items() if name not in sys.modules}
    sys.modules.update(stand_ins)
    try:
        import svgwrite
    finally:
        for name, module in stand_ins.items():
            if sys.modules.get(name) is module:
                del sys.modules[name]
    return svgwrite


@functools.cache
def _streamed_polyline() -> type:
    """svgwrite's Polyline with its points filled in while the document is
    written (the class needs svgwrite, imported late)."""
    import_svgwrite()
    from svgwrite.base import BaseElement
    from svgwrite.shapes import Polyline

    class StreamedPolyline(Polyline):
        """A polyline whose points attribute is a placeholder."""

        def __init__(self, token: str, **extra: Any) -> None:
            super().__init__(points=[], **extra)
            self.token = token

        def get_xml(self):
            self.attribs["points"] = self.token
            return BaseElement.get_xml(self)

    return StreamedPolyline


class _Placeholders:
    """The tokens in the document where point lists of the spool go, in
    document order; the marker around them occurs in no curve's title."""

    def __init__(self, curves: list[SampledCurve]) -> None:
        marker = "@@"
        while any(marker in str(curve.label) for curve in curves):
            marker += "@"
        self.marker = marker
        self.lists: dict[str, int | None] = {}  # token -> point list in the spool (None: the curves' elements)
        #: A CR in a title, written as &#13;: a raw one reads back as LF (XML's end-of-line rule).
        self.carriage_return = f"{marker}CR{marker}"
        #: The curves' elements, written where their layer's placeholder is (_add_curves).
        self.curves = _CurveElements()

    def token(self, name: str, index: int) -> str:
        """The placeholder of point list ``index``, written next in the document."""
        token = f"{self.marker}{name}{self.marker}"
        self.lists[token] = index
        return token


def _skeleton(view: _View, options: SvgOptions, y_up: bool) -> tuple[Any, Any]:
    """(the drawing, the group the layers go into): the document with its
    size and viewBox, the background, and the y-up flip."""
    svgwrite = import_svgwrite()
    fmt = format_number
    drawing = svgwrite.Drawing(size=(f"{view.width}px", f"{view.height}px"), profile="full", debug=False)
    drawing.attribs["viewBox"] = " ".join(fmt(value) for value in view.box)
    if options.background is not None:  # a colors.parse_color spelling: safe in an attribute
        x, y, width, height = view.box
        drawing.add(drawing.rect(insert=(fmt(x), fmt(y)), size=(fmt(width), fmt(height)),
                                 class_="background", fill=options.background))
    root = drawing
    if y_up:
        root = drawing.g(transform=f"matrix(1 0 0 -1 0 {fmt(view.flip)})")
        drawing.add(root)
    return drawing, root


def _write_document(stream: BinaryIO, drawing: Any, slots: _Placeholders, text: _PointText) -> None:
    """The document, each placeholder replaced by its point list, and the
    curves' layer by its elements (_CurveElements)."""
    buffer = io.StringIO()
    drawing.write(buffer, pretty=True, indent=1)
    document = buffer.getvalue().replace(slots.carriage_return, "&#13;")
    position = 0
    for token, index in slots.lists.items():
        at = document.index(token, position)
        if index is None:  # the curves' elements, on lines of their own at this one's indent
            line = document.rindex("\n", 0, at) + 1
            stream.write(document[position:line].encode())
            slots.curves.write(stream, document[line:at], text)
            position = at + len(token) + 1  # and its newline
            continue
        stream.write(document[position:at].encode())
        text.copy(index, stream)
        position = at + len(token)
    stream.write(document[position:].encode())
    if not document.endswith("\n"):
        stream.write(b"\n")


@dataclass
class _CurveElements:
    """The element of every curve, written as text straight into the
    document: a curve costs the text of its element, not an svgwrite element
    and its share of the document svgwrite builds (with 200,000 curves that
    was 1.5 GB).  The text is exactly what svgwrite's pretty printing gave
    (tests/test_svg_text.py checks it against svgwrite): attributes sorted,
    one space of indent a level, the title's text escaped as
    xml.dom.minidom escapes it (& < " >), a carriage return as &#13; (a raw
    one reads back as a line feed), a character XML cannot carry as U+FFFD."""

    curves: list[SampledCurve] = field(default_factory=list)
    #: per curve: its point list, or (its start, its Bézier control points) in the _PointText
    points: list[int | tuple[int, int]] = field(default_factory=list)
    colours: list[str] = field(default_factory=list)
    width: str = ""

    def write(self, stream: BinaryIO, indent: str, text: _PointText) -> None:
        for curve, where, colour in zip(self.curves, self.points, self.colours, strict=True):
            if isinstance(where, tuple):
                start, bezier = where
                stream.write(f'{indent}<path class="curve" d="M'.encode())
                text.copy(start, stream)
                stream.write(b" C")
                text.copy(bezier, stream)
                name = "path"
            else:
                stream.write(f'{indent}<polyline class="curve" points="'.encode())
                text.copy(where, stream)
                name = "polyline"
            title = title_text(curve.label)
            title = f"{indent} <title>{title}</title>" if title else f"{indent} <title/>"
            stream.write(f'" stroke="{colour}" stroke-width="{self.width}">\n{title}\n{indent}</{name}>\n'.encode())


def title_text(label: Any) -> str:
    """A curve's label as the text of its SVG <title>, escaped (_CurveElements)."""
    title = NOT_XML.sub("\ufffd", str(label))
    if not _ESCAPED.isdisjoint(title):
        title = title.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;").replace(">", "&gt;")
        title = title.replace("\r", "&#13;")
    return title


#: What a title's text escapes.
_ESCAPED = frozenset('&<">\r')


# ---------------------------------------------------------------- layers


def _add_comb(drawing: Any, root: Any, combs: list[tuple[int, int]], slots: _Placeholders, view: _View) -> None:
    """The curvature combs: thin grey teeth, then the purple line of their tips."""
    polyline = _streamed_polyline()
    group = root.add(drawing.g(class_="curvature", fill="none", stroke_linejoin="round"))
    for index, (teeth, tips) in enumerate(combs):
        for name, points, width_factor in (("teeth", teeth, 0.25), ("tips", tips, 0.5)):
            group.add(polyline(slots.token(f"comb-{name}-{index}", points), class_=f"comb-{name}",
                               stroke="#b0b0b0" if name == "teeth" else "#7a52a3",
                               stroke_width=format_number(view.stroke * width_factor)))


def _add_curves(drawing: Any, root: Any, curves: list[SampledCurve], points: list[int | tuple[int, int]],
                slots: _Placeholders, view: _View, options: SvgOptions) -> None:
    """One element per curve, titled with its label: a polyline of its
    samples, or a path of its Bézier segments; written as text where the
    layer's placeholder element is (_CurveElements)."""
    import_svgwrite()
    from svgwrite.base import BaseElement

    width = format_number(options.stroke_width if options.stroke_width is not None else view.stroke)
    layer = root.add(drawing.g(class_="curves", fill="none", stroke_linejoin="round"))
    marker = BaseElement(debug=False)
    marker.elementname = _CURVES_MARKER
    layer.add(marker)
    slots.lists[f"<{_CURVES_MARKER}/>"] = None
    colours = [options.stroke or PALETTE[index % len(PALETTE)] for index in range(len(curves))]
    slots.curves = _CurveElements(curves, points, colours, width)


#: The name of the element that stands for the curves in svgwrite's document
#: (no title can hold it: a title's "<" is escaped).
_CURVES_MARKER = "spline-cli-curves"


def _add_control_polygon(drawing: Any, root: Any, curves: list[SampledCurve], controls: list[int],
                         slots: _Placeholders, view: _View) -> None:
    """The control polygon of every curve, dashed (a closed curve's is a <polygon>)."""
    polyline = _streamed_polyline()
    fmt, stroke = format_number, view.stroke
    group = root.add(drawing.g(class_="control-polygon", fill="none", stroke="#888888", stroke_width=fmt(stroke / 2),
                               stroke_dasharray=f"{fmt(stroke * 4)} {fmt(stroke * 2)}"))
    for index, curve in enumerate(curves):
        element = polyline(slots.token(f"control-{index}", controls[index]))
        if curve.closed:
            element.elementname = "polygon"
        group.add(element)


def _add_control_points(drawing: Any, root: Any, curves: list[SampledCurve], view: _View,
                        precision: int | None) -> None:
    """A dot on every control point."""
    group = root.add(drawing.g(class_="control-points", fill="#444444"))
    radius = format_number(view.stroke * 2)
    for curve in curves:
        for x, y in view.written(np.asarray(curve.control)[:, :2], precision):
            group.add(drawing.circle(center=(format_number(x), format_number(y)), r=radius))


def _add_joints(drawing: Any, root: Any, curves: list[SampledCurve], view: _View, precision: int | None) -> None:
    """A small square at every joint (segment boundary) of every curve."""
    stroke = view.stroke
    group = root.add(drawing.g(class_="joints", fill="none", stroke="#333333", stroke_width=format_number(stroke / 2)))
    half = stroke * 2.5
    size = (format_number(2 * half), format_number(2 * half))
    for curve in curves:
        if curve.plan is None:
            continue
        for positions, _ in overlays.joints(curve.plan):
            for x, y in view.written(positions[:, :2], precision):
                group.add(drawing.rect(insert=(format_number(x - half), format_number(y - half)), size=size))


def _add_tangents(drawing: Any, root: Any, curves: list[SampledCurve], view: _View, precision: int | None) -> None:
    """An arrow from every joint along its tangent (overlays.joints), with an
    arrowhead marker."""
    stroke = view.stroke
    arrow = drawing.marker(id_="tangent-arrow", insert=(9, 5), size=(8, 8), orient="auto",
                           viewBox="0 0 10 10", markerUnits="strokeWidth")
    arrow.add(drawing.path(d="M0,0 L10,5 L0,10 z", fill="#e07000"))
    drawing.defs.add(arrow)
    group = root.add(drawing.g(class_="tangents", fill="none", stroke="#e07000",
                               stroke_width=format_number(stroke / 2)))
    for curve in curves:
        if curve.plan is None:
            continue
        for positions, tangents in overlays.joints(curve.plan):
            starts = view.written(positions[:, :2], precision)
            ends = view.written(positions[:, :2] + tangents[:, :2], precision)
            for (x, y), (ex, ey) in zip(starts, ends, strict=True):
                group.add(drawing.line(start=(format_number(x), format_number(y)),
                                       end=(format_number(ex), format_number(ey)), marker_end=arrow.get_funciri()))
