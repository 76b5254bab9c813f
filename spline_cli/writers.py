"""Writers (SPEC section 6): sampled curves to CSV, JSON or SVG.

Writers take a binary stream and a list of SampledCurve; they know nothing
about which spline made the samples.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, BinaryIO

import numpy as np

from .errors import DataError
from .numfmt import format_number, format_rows, prepare
from .readers import coordinate_names

OUTPUT_FORMATS = ("csv", "svg", "json")
OVERLAYS = ("control", "points")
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
    control polygon is a loop.
    """

    label: Any
    chunks: Callable[[], Iterable[np.ndarray]]
    control: Any
    dims: int
    closed: bool = False

    @classmethod
    def from_points(cls, label: Any, points: np.ndarray, control: Any, closed: bool = False) -> SampledCurve:
        """A curve whose samples are already in one array."""
        return cls(label, lambda: iter((points,)), control, int(points.shape[1]), closed)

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
            if bounded and xy.shape[0]:
                # per column: numpy reduces a long strided column far faster
                # than an (n, 2) array along axis 0
                self.lows.append(np.array([xy[:, 0].min(), xy[:, 1].min()]))
                self.highs.append(np.array([xy[:, 0].max(), xy[:, 1].max()]))
            self.spool.write(format_rows(xy, None, row_end=b"\n"))
        end = self.spool.tell()
        self.spans.append((start, max(start, end - 1)))  # without the last newline
        return len(self.spans) - 1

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
    from svgwrite.shapes import Polyline

    options = options or SvgOptions()
    # --precision rounds the coordinates only: the view, line widths and radii
    # keep full precision (a stroke of 0.0067 must not become 0.0).
    fmt = format_number
    text = _PointText(options.precision)
    curve_text = [text.add(curve.chunks()) for curve in curves]
    control_text = []
    if options.show:  # the control points are drawn, so the view must hold them
        control_text = [text.add(_rows_of(curve.control)) for curve in curves]
    x0, y0, x1, y1 = text.bounds()
    extent = max(x1 - x0, y1 - y0)
    if not np.isfinite(extent) or extent <= 0.0:
        extent = max(1.0, abs(x0), abs(y0)) if extent == 0.0 else 1.0
    margin = extent * 0.05
    view = (x0 - margin, y0 - margin, (x1 - x0) + 2 * margin, (y1 - y0) + 2 * margin)
    if not np.isfinite([*view, y0 + y1 if options.y_up else 0.0]).all():
        # never "inf" or "null" in a viewBox or transform
        raise DataError("the drawing is too large for SVG: its view box leaves the range of double precision"
                        " numbers (use --to csv or --to json)")
    largest = max(view[2], view[3])
    width = max(1, round(options.pixels * (view[2] / largest)))  # 800 * 1e306 would overflow
    height = max(1, round(options.pixels * (view[3] / largest)))
    stroke = extent / 300.0

    class StreamedPolyline(Polyline):
        """A polyline whose points attribute is filled in while writing."""

        def __init__(self, token: str, **extra: Any) -> None:
            super().__init__(points=[], **extra)
            self.token = token

        def get_xml(self):
            self.attribs["points"] = self.token
            return BaseElement.get_xml(self)

    drawing = svgwrite.Drawing(
        size=(f"{width}px", f"{height}px"), profile="full", debug=False
    )
    drawing.attribs["viewBox"] = " ".join(fmt(value) for value in view)
    root = drawing
    if options.y_up:
        root = drawing.g(transform=f"matrix(1 0 0 -1 0 {fmt(y0 + y1)})")
        drawing.add(root)
    streams: dict[str, int] = {}  # placeholder -> point list in ``text``
    # The placeholders must not occur in any curve's title (its label).
    marker = "@@"
    while any(marker in str(curve.label) for curve in curves):
        marker += "@"
    layer = root.add(drawing.g(class_="curves", fill="none", stroke_linejoin="round"))
    for index, curve in enumerate(curves):
        token = f"{marker}points-{index}{marker}"
        streams[token] = curve_text[index]
        element = StreamedPolyline(
            token, class_="curve", stroke=PALETTE[index % len(PALETTE)], stroke_width=fmt(stroke)
        )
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
