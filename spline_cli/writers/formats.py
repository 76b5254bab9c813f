"""Writers (docs/reference.md section 6): sampled curves to CSV, JSON or SVG.

Writers take a binary stream and a list of SampledCurve; they know nothing
about which spline made the samples.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, BinaryIO

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.writers.numbers import format_number, format_rows, prepare
from spline_cli.read.readers import coordinate_names

#: Distinct stroke colours, one per curve in turn.
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2")
#: Characters that XML 1.0 cannot carry, even escaped (they become U+FFFD in an SVG title).
NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


@dataclass
class SampledCurve:
    """What a writer needs of one curve.

    label: the id written in the ``curve`` column / JSON ``id`` / SVG title;
    chunks: called with no arguments, gives a fresh iterator over the samples
    in consecutive blocks of shape (rows, dims) — a curve of any length is
    written in flat memory, and SVG can pass over it twice (view, then points);
    control: (n, dims) control points (for overlays); closed: whether the
    control polygon is a loop; count: the number of samples chunks() gives,
    where known (for progress reports only); plan: the curve plan
    (curves.plan) the samples came from, for exact Bézier paths and overlays
    (None: the writer has only the samples); samples_per_segment: N of the
    S*N+1 rule, where the samples follow it (the curvature comb's density).
    """

    label: Any
    chunks: Callable[[], Iterable[np.ndarray]]
    control: Any
    dims: int
    closed: bool = False
    count: int | None = None
    plan: Any = None
    samples_per_segment: int | None = None

    @property
    def points(self) -> np.ndarray:
        """All samples in one array (for small curves and tests)."""
        return np.concatenate(list(self.chunks()))


def _csv_field(value: Any) -> str:
    text = str(value)
    if any(character in text for character in ',"\n\r') or text != text.strip():
        return '"' + text.replace('"', '""') + '"'
    return text


def write_csv(stream: BinaryIO, curves: list[SampledCurve], precision: int | None = None) -> None:
    """Header row, then one row per sample; a leading ``curve`` column when
    there are several curves."""
    several = len(curves) > 1
    names = coordinate_names(curves[0].dims)
    stream.write((",".join((["curve"] if several else []) + names) + "\n").encode())
    for curve in curves:
        prefix = (_csv_field(curve.label) + ",").encode() if several else b""
        for block in curve.chunks():
            stream.write(format_rows(block, precision, prefix=prefix))


def _json_scalar(value: Any) -> bytes:
    import json

    return json.dumps(value, ensure_ascii=False).encode()


def write_json(stream: BinaryIO, curves: list[SampledCurve], precision: int | None = None) -> None:
    """``{"curves": [{"id": ..., "points": [[x, y], ...]}, ...]}``, one point
    per line so that differences read well."""
    stream.write(b'{"curves":[\n')
    for index, curve in enumerate(curves):
        stream.write(b'{"id":' + _json_scalar(curve.label) + b',"points":[\n')
        pending = b""  # the last block waits so that its final comma can go
        for block in curve.chunks():
            stream.write(pending)
            pending = format_rows(block, precision, row_end=b"],\n", prefix=b"[")
        stream.write(pending[:-2] + b"\n]}")
        stream.write(b",\n" if index < len(curves) - 1 else b"\n")
    stream.write(b"]}\n")


@dataclass
class SvgOptions:
    y_up: bool = False
    show: tuple[str, ...] = ()
    precision: int | None = None
    pixels: int = 800
    #: "polyline" (the samples) or "path" (exact cubic Bézier segments from the plan)
    style: str = "polyline"
    #: one stroke colour for every curve (default: PALETTE in turn); canonical colours.parse_color text
    stroke: str | None = None
    #: curve stroke width in user units (default: the drawing's extent / 300)
    stroke_width: float | None = None
    #: pixel size: both fit the drawing into width x height, one keeps the aspect ratio
    width: int | None = None
    height: int | None = None
    background: str | None = None


def _rows_of(points: Any, rows: int = 1 << 16) -> Iterator[np.ndarray]:
    """An array or PointStore in blocks of rows."""
    for start in range(0, len(points), rows):
        yield np.asarray(points[start : start + rows], dtype=float)


class _PointText:
    """The point lists of an SVG, formatted once ("x,y" a line) into a spool
    (memory while small, then a temporary file) while their bounds are taken
    from the same numbers; the document is written around them afterwards,
    since its viewBox comes first."""

    def __init__(self, precision: int | None) -> None:
        import tempfile

        self.precision = precision
        self.spool = tempfile.SpooledTemporaryFile(max_size=1 << 23)
        self.spans: list[tuple[int, int]] = []
        self.lows: list[np.ndarray] = []
        self.highs: list[np.ndarray] = []

    def add(self, blocks: Iterable[np.ndarray], bounded: bool = True) -> int:
        """Format one point list; returns its index."""
        start = self.spool.tell()
        for block in blocks:
            xy = prepare(block[:, :2], self.precision)
            if bounded:
                self._bound(xy)
            self.spool.write(format_rows(xy, None, row_end=b"\n"))
        end = self.spool.tell()
        self.spans.append((start, max(start, end - 1)))  # without the last newline
        return len(self.spans) - 1

    def _bound(self, xy: np.ndarray) -> None:
        if xy.shape[0]:
            # per column: numpy reduces a long strided column far faster
            # than an (n, 2) array along axis 0
            self.lows.append(np.array([xy[:, 0].min(), xy[:, 1].min()]))
            self.highs.append(np.array([xy[:, 0].max(), xy[:, 1].max()]))

    def measure(self, blocks: Iterable[np.ndarray]) -> None:
        """Take the bounds of points drawn in another form (a Bézier path's
        samples, arrow tips) without writing them."""
        for block in blocks:
            self._bound(prepare(block[:, :2], self.precision))

    def bounds(self) -> tuple[float, float, float, float]:
        """x0, y0, x1, y1 of what is drawn: the coordinates as written."""
        low, high = np.min(self.lows, axis=0), np.max(self.highs, axis=0)
        return float(low[0]), float(low[1]), float(high[0]), float(high[1])

    def copy(self, index: int, stream: BinaryIO) -> None:
        start, end = self.spans[index]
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

        if end - start < 1 << 24 or not getattr(self.spool, "_rolled", False) or not hasattr(os, "sendfile"):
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


def _no_network(*args: Any, **kwargs: Any) -> None:
    raise OSError("spline-cli does not fetch anything from the network")


def _validation_only(*args: Any, **kwargs: Any) -> bool:
    raise RuntimeError("svgwrite's debug validation is not used by spline-cli")


def import_svgwrite():
    """Import svgwrite without the parts of its start-up spline-cli never uses.

    svgwrite imports urllib.request (and http, email, ...) only to embed web
    fonts, and compiles the regular expressions of svgwrite.data.svgparser
    only for its debug-mode validation; together they are most of its
    import time.  Stand-ins are seen while svgwrite is imported: their
    functions refuse, which also guarantees that writing SVG cannot touch the
    network.  Drawings are made with ``debug=False``, so svgwrite never calls
    the validators.
    """
    import sys
    import types

    if "svgwrite" in sys.modules:
        return sys.modules["svgwrite"]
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


def write_svg(stream: BinaryIO, curves: list[SampledCurve], options: SvgOptions | None = None) -> None:
    """A standalone SVG 1.1 document, one <polyline> per curve carrying the
    curve's own coordinates; the view is fitted only through viewBox (and
    --y-up through a transform).  3-D curves are drawn as their x, y
    projection.

    svgwrite builds the document around placeholders; the point lists are
    formatted once into a spool and copied into them, never held in
    svgwrite's element tree.
    """
    svgwrite = import_svgwrite()
    from svgwrite.base import BaseElement
    from svgwrite.path import Path
    from svgwrite.shapes import Polyline

    from spline_cli.writers import overlays

    options = options or SvgOptions()
    # --precision rounds the coordinates only: the view, line widths and radii
    # keep full precision (a stroke of 0.0067 must not become 0.0).
    fmt = format_number
    text = _PointText(options.precision)
    # per curve: a point list, or (start, Bézier control points) of a path
    curve_text: list[Any] = []
    for curve in curves:
        if options.style == "path" and overlays.has_pieces(curve.plan):
            text.measure(curve.chunks())  # the same view as the polyline's, not the control points' hull
            start = text.add(iter((overlays.bezier_start(curve.plan),)), bounded=False)
            curve_text.append((start, text.add(overlays.bezier_blocks(curve.plan), bounded=False)))
        else:  # the polynomial type is no piecewise cubic: its samples, as a polyline
            curve_text.append(text.add(curve.chunks()))
    control_text = []
    if options.show:  # the control points are drawn, so the view must hold them
        control_text = [text.add(_rows_of(curve.control)) for curve in curves]
    if "tangents" in options.show:  # and the arrow tips
        for curve in curves:
            if curve.plan is not None:
                text.measure(position + tangent for position, tangent in overlays.joints(curve.plan))
    comb_text: list[tuple[int, int]] = []
    if "curvature" in options.show:
        comb_text = _comb_text(text, curves)
    x0, y0, x1, y1 = text.bounds()
    extent = max(x1 - x0, y1 - y0)
    if not np.isfinite(extent) or extent <= 0.0:
        extent = max(1.0, abs(x0), abs(y0)) if extent == 0.0 else 1.0
    margin = extent * 0.05
    view = (x0 - margin, y0 - margin, (x1 - x0) + 2 * margin, (y1 - y0) + 2 * margin)
    if options.width is not None and options.height is not None:
        view = _widen_to_aspect(view, options.width / options.height)
    if not np.isfinite([*view, y0 + y1 if options.y_up else 0.0]).all():
        # never "inf" or "null" in a viewBox or transform
        raise DataError("the drawing is too large for SVG: its view box leaves the range of double precision"
                        " numbers (use --to csv or --to json)")
    width, height = _pixel_size(view, options)
    stroke = extent / 300.0
    curve_stroke = fmt(options.stroke_width) if options.stroke_width is not None else fmt(stroke)

    class StreamedPolyline(Polyline):
        """A polyline whose points attribute is filled in while writing."""

        def __init__(self, token: str, **extra: Any) -> None:
            super().__init__(points=[], **extra)
            self.token = token

        def get_xml(self):
            self.attribs["points"] = self.token
            return BaseElement.get_xml(self)

    class StreamedPath(Path):
        """A path whose d attribute (placeholders) is filled in while writing."""

        def __init__(self, data: str, **extra: Any) -> None:
            super().__init__(debug=False, **extra)  # svgwrite's path data checker is not loaded
            self.data = data

        def get_xml(self):
            self.attribs["d"] = self.data
            return BaseElement.get_xml(self)

    drawing = svgwrite.Drawing(
        size=(f"{width}px", f"{height}px"), profile="full", debug=False
    )
    drawing.attribs["viewBox"] = " ".join(fmt(value) for value in view)
    if options.background is not None:  # a colours.parse_color spelling: safe in an attribute
        drawing.add(drawing.rect(insert=(fmt(view[0]), fmt(view[1])), size=(fmt(view[2]), fmt(view[3])),
                                 class_="background", fill=options.background))
    root = drawing
    if options.y_up:
        root = drawing.g(transform=f"matrix(1 0 0 -1 0 {fmt(y0 + y1)})")
        drawing.add(root)
    streams: dict[str, int] = {}  # placeholder -> point list in ``text``
    # The placeholders must not occur in any curve's title (its label).
    marker = "@@"
    while any(marker in str(curve.label) for curve in curves):
        marker += "@"
    if comb_text:  # under the curves
        group = root.add(drawing.g(class_="curvature", fill="none", stroke_linejoin="round"))
        for index, (teeth, tips) in enumerate(comb_text):
            for name, text_index, width_factor in (("teeth", teeth, 0.25), ("tips", tips, 0.5)):
                token = f"{marker}comb-{name}-{index}{marker}"
                streams[token] = text_index
                group.add(StreamedPolyline(token, class_=f"comb-{name}", stroke="#b0b0b0" if name == "teeth"
                                           else "#7a52a3", stroke_width=fmt(stroke * width_factor)))
    layer = root.add(drawing.g(class_="curves", fill="none", stroke_linejoin="round"))
    for index, curve in enumerate(curves):
        colour = options.stroke or PALETTE[index % len(PALETTE)]
        if isinstance(curve_text[index], tuple):
            start_token, bezier_token = f"{marker}start-{index}{marker}", f"{marker}bezier-{index}{marker}"
            streams[start_token], streams[bezier_token] = curve_text[index]
            element = StreamedPath(f"M{start_token} C{bezier_token}", class_="curve", stroke=colour,
                                   stroke_width=curve_stroke)
            element.set_desc(title=NOT_XML.sub("\ufffd", str(curve.label)))
            layer.add(element)
            continue
        token = f"{marker}points-{index}{marker}"
        streams[token] = curve_text[index]
        element = StreamedPolyline(token, class_="curve", stroke=colour, stroke_width=curve_stroke)
        element.set_desc(title=NOT_XML.sub("\ufffd", str(curve.label)))
        layer.add(element)
    if "control" in options.show:
        group = root.add(
            drawing.g(class_="control-polygon", fill="none", stroke="#888888",
                      stroke_width=fmt(stroke / 2), stroke_dasharray=f"{fmt(stroke * 4)} {fmt(stroke * 2)}")
        )
        for index, curve in enumerate(curves):
            token = f"{marker}control-{index}{marker}"
            streams[token] = control_text[index]
            element = StreamedPolyline(token)
            if curve.closed:
                element.elementname = "polygon"
            group.add(element)
    if "points" in options.show:
        group = root.add(drawing.g(class_="control-points", fill="#444444"))
        radius = fmt(stroke * 2)
        for curve in curves:
            for x, y in np.asarray(curve.control)[:, :2]:
                center = (format_number(x, options.precision), format_number(y, options.precision))
                group.add(drawing.circle(center=center, r=radius))
    if "joints" in options.show:
        _draw_joints(drawing, root, curves, stroke, options.precision)
    if "tangents" in options.show:
        _draw_tangents(drawing, root, curves, stroke, options.precision)
    import io

    buffer = io.StringIO()
    drawing.write(buffer, pretty=True, indent=1)
    document = buffer.getvalue()
    position = 0
    for token, index in streams.items():
        at = document.index(token, position)
        stream.write(document[position:at].encode())
        text.copy(index, stream)
        position = at + len(token)
    stream.write(document[position:].encode())
    if not document.endswith("\n"):
        stream.write(b"\n")


def _pixel_size(view: tuple[float, ...], options: SvgOptions) -> tuple[int, int]:
    """The SVG's width and height in pixels: --width and --height as given
    (the view has been widened to their aspect ratio), one of them with the
    other from the view's aspect ratio, or the longest side options.pixels."""
    if options.width is not None and options.height is not None:
        return options.width, options.height
    if options.width is not None:
        return options.width, max(1, round(options.width * (view[3] / view[2])))
    if options.height is not None:
        return max(1, round(options.height * (view[2] / view[3]))), options.height
    largest = max(view[2], view[3])
    # 800 * 1e306 would overflow: the ratio first
    return max(1, round(options.pixels * (view[2] / largest))), max(1, round(options.pixels * (view[3] / largest)))


def _widen_to_aspect(view: tuple[float, ...], aspect: float) -> tuple[float, ...]:
    """The view box widened about its centre to width / height = aspect, so
    that a drawing of a given pixel size fills it (and --background covers it)."""
    x, y, width, height = view
    if width / height < aspect:
        wider = height * aspect
        return (x - (wider - width) / 2, y, wider, height)
    taller = width / aspect
    return (x, y - (taller - height) / 2, width, taller)


def _comb_text(text: _PointText, curves: list[SampledCurve]) -> list[tuple[int, int]]:
    """Format every curve's curvature comb (teeth, tips) into the spool; one
    scale for the whole drawing, so that the combs compare."""
    from spline_cli.writers import overlays

    x0, y0, x1, y1 = text.bounds()
    extent = max(x1 - x0, y1 - y0)
    drawn = [curve for curve in curves if curve.plan is not None]
    density = {id(curve): curve.samples_per_segment or 16 for curve in drawn}
    largest = max((overlays.largest_curvature(curve.plan, density[id(curve)]) for curve in drawn), default=0.0)
    scale = overlays.comb_scale(largest, extent if np.isfinite(extent) else 0.0)
    comb = []
    for curve in drawn:
        teeth = text.add(block for block, _ in overlays.comb_blocks(curve.plan, density[id(curve)], scale))
        tips = text.add(block for _, block in overlays.comb_blocks(curve.plan, density[id(curve)], scale))
        comb.append((teeth, tips))
    return comb


def _draw_joints(drawing: Any, root: Any, curves: list[SampledCurve], stroke: float, precision: int | None) -> None:
    """A small square at every joint (segment boundary) of every curve."""
    from spline_cli.writers import overlays

    group = root.add(drawing.g(class_="joints", fill="none", stroke="#333333", stroke_width=format_number(stroke / 2)))
    half = stroke * 2.5
    size = (format_number(2 * half), format_number(2 * half))
    for curve in curves:
        if curve.plan is None:
            continue
        for positions, _ in overlays.joints(curve.plan):
            for x, y in prepare(positions[:, :2], precision):
                group.add(drawing.rect(insert=(format_number(x - half), format_number(y - half)), size=size))


def _draw_tangents(drawing: Any, root: Any, curves: list[SampledCurve], stroke: float, precision: int | None) -> None:
    """An arrow from every joint along its tangent (overlays.joints), with an
    arrowhead marker."""
    from spline_cli.writers import overlays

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
            starts = prepare(positions[:, :2], precision)
            ends = prepare(positions[:, :2] + tangents[:, :2], precision)
            for (x, y), (ex, ey) in zip(starts, ends, strict=True):
                group.add(drawing.line(start=(format_number(x), format_number(y)),
                                       end=(format_number(ex), format_number(ey)), marker_end=arrow.get_funciri()))
