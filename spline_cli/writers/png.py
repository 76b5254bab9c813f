"""PNG output (docs/reference.md section 6): the SVG drawing of svg.py,
rendered by resvg through the resvg-py package.

A renderer (paths, joins, dashes, markers, anti-aliasing) is not code this
project should write, and resvg is a complete, self-contained one: resvg-py
ships it inside its wheel, with no system library.  It is imported only
when a PNG is written, so start-up and the other formats do not pay for it.

The picture is the SVG's pixel size (--width, --height, else 800 px on the
longer side), transparent unless --background fills it.  The whole drawing
is held in memory: the SVG text, then the pixels (4 bytes each) and the PNG.
"""

from __future__ import annotations

import io
from typing import BinaryIO

from spline_cli.common.errors import DataError
from spline_cli.writers.sampled import SampledCurve, SvgOptions
from spline_cli.writers.svg import write_svg

#: The largest picture rendered, in pixels (width x height): 4 bytes each,
#: so 400 MB of pixels before the PNG is encoded.
MAX_PIXELS = 100_000_000
#: The widest line rendered, in pixels: resvg's rasteriser (tiny-skia)
#: panics on lines of about 2^31 pixels; this is far wider than any picture.
MAX_LINE_PIXELS = 1 << 24


def write_png(stream: BinaryIO, curves: list[SampledCurve], options: SvgOptions | None = None) -> None:
    """The drawing write_svg makes of ``curves``, as a PNG of its pixel size."""
    drawing = io.BytesIO()
    write_svg(drawing, curves, options)
    stream.write(render_png(drawing.getvalue()))


def render_png(svg: bytes) -> bytes:
    """An SVG document (UTF-8, with a width and height in px) as PNG bytes,
    rendered by resvg at the document's own size."""
    width, height = _pixel_size(svg)
    if width * height > MAX_PIXELS:
        raise DataError(f"a PNG of {width} x {height} pixels is too large (at most {MAX_PIXELS:,} pixels;"
                        " choose a smaller --width/--height)")
    line = _widest_line(svg, width)
    if line > MAX_LINE_PIXELS:
        raise DataError(f"a line {line:.3g} pixels wide cannot be rendered to PNG (at most {MAX_LINE_PIXELS:,};"
                        " choose a smaller --stroke-width)")
    resvg = _resvg()
    try:
        # the drawing has no text: no system fonts to load
        return bytes(resvg.svg_to_bytes(svg_string=svg.decode("utf-8"), skip_system_fonts=True))
    except (ValueError, RuntimeError) as error:
        raise DataError(f"cannot render the drawing to PNG: {error}") from None
    except BaseException as error:  # a panic in the renderer: pyo3's PanicException is no Exception
        if type(error).__name__ != "PanicException":
            raise
        raise DataError("cannot render the drawing to PNG: the renderer failed (resvg panicked)") from None


def _widest_line(svg: bytes, width: int) -> float:
    """The largest stroke-width of the document in pixels: user units times
    the pixels per unit of its view box (write_svg scales x and y alike, or
    with --aspect fill writes pixels: a view box as wide as the picture)."""
    import re

    view = re.search(rb'viewBox="[^"]*?(\S+) \S+"', svg)
    widths = [float(value) for value in re.findall(rb'stroke-width="([^"]+)"', svg)]
    if view is None or not widths:
        return 0.0
    return max(widths) * (width / float(view.group(1)))


def _pixel_size(svg: bytes) -> tuple[int, int]:
    """The width and height attributes write_svg gives its root element."""
    import re

    head = svg[: svg.index(b">", svg.index(b"<svg")) + 1]
    size = {name: int(value) for name, value in re.findall(rb'\s(width|height)="(\d+)px"', head)}
    return size[b"width"], size[b"height"]


def _resvg():
    try:
        import resvg_py
    except ImportError:
        raise DataError("PNG output needs the resvg-py package (pip install resvg-py)") from None
    return resvg_py
