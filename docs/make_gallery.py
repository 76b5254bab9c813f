"""Draw the gallery of docs/: every curve type under every end policy, the
cardinal tensions -0.5 .. 1, and the curvature combs of a cardinal spline
and a B-spline on the same points.  `make gallery` runs it.

Each cell is one drawing of spline-cli's own SVG writer (exact Bézier paths,
control polygon and points), nested as an <svg> in one picture.  With
resvg-py installed (spline-cli's PNG renderer) a PNG rendering is written
beside each SVG.  A combination the library refuses (a closed polynomial, ...) is an
empty cell that says so.

    python docs/make_gallery.py [OUTPUT_DIR]    (default: docs/)
"""

from __future__ import annotations

import io
import sys
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.common.names import END_POLICIES
from spline_cli.common.registry import CURVE_TYPES
from spline_cli.model.control import ControlCurve
from spline_cli.pipeline.convert import ConvertOptions, sample_curves
from spline_cli.writers.sampled import SvgOptions
from spline_cli.writers.svg import write_svg

#: The same seven points in every cell (an open wave that closes into a loop).
POINTS = np.array([[0, 0], [1, 2], [2.2, 1.2], [3, 3], [4.5, 2.6], [5, 0.6], [3.2, -0.4]], dtype=float)
#: For a type that needs chart data (x increasing, e.g. monotone): the same points in x order.
CHART_POINTS = POINTS[np.argsort(POINTS[:, 0], kind="stable")]
TENSIONS = (-0.5, 0.0, 0.5, 1.0)
CELL_WIDTH, CELL_HEIGHT, LABEL, MARGIN = 230, 170, 22, 110
FONT = 'font-family="DejaVu Sans, Helvetica, Arial, sans-serif"'


def cell(settings: dict, show: tuple[str, ...] = ("control", "points"), width: int = CELL_WIDTH,
         height: int = CELL_HEIGHT, points: np.ndarray = POINTS) -> str:
    """One drawing by spline-cli's SVG writer, as an <svg> element to nest."""
    options = ConvertOptions(settings={"type": "cardinal", "ends": "clamped", "tension": 0.0, "alpha": 0.5,
                                       "samples": 16, **settings})
    # hermite: central differences (one-sided at the ends) as the tangents
    tangents = np.gradient(points, axis=0) if settings["type"] == "hermite" else None
    sampled = sample_curves([ControlCurve(points, tangents, curve_id=settings["type"])], options)
    buffer = io.BytesIO()
    write_svg(buffer, sampled, SvgOptions(y_up=True, show=show, style="path", width=width, height=height,
                                          precision=5))
    document = buffer.getvalue().decode()
    return document[document.index("<svg"):]


def nested(document: str, x: float, y: float) -> str:
    return document.replace("<svg ", f'<svg x="{x}" y="{y}" ', 1)


def text(x: float, y: float, words: str, size: int = 13, anchor: str = "middle", weight: str = "normal") -> str:
    return (f'<text x="{x}" y="{y}" {FONT} font-size="{size}" font-weight="{weight}" text-anchor="{anchor}"'
            f' fill="#222">{escape(words)}</text>')


def picture(width: float, height: float, parts: list[str]) -> str:
    return (f'<?xml version="1.0" encoding="utf-8" ?>\n<svg xmlns="http://www.w3.org/2000/svg" version="1.1"'
            f' width="{width}" height="{height}" viewBox="0 0 {width} {height}">\n'
            f'<rect width="{width}" height="{height}" fill="#ffffff"/>\n' + "\n".join(parts) + "\n</svg>\n")


def gallery() -> str:
    """Rows: the curve types, then cardinal tensions; columns: the end policies."""
    parts = [text(MARGIN / 2, LABEL - 6, "type \\ --ends", 12, weight="bold")]
    for column, ends in enumerate(END_POLICIES):
        parts.append(text(MARGIN + (column + 0.5) * CELL_WIDTH, LABEL - 6, ends, weight="bold"))
    rows = [(kind, {"type": kind}, END_POLICIES) for kind in CURVE_TYPES]
    for row, (kind, settings, _) in enumerate(rows):
        top = LABEL + row * CELL_HEIGHT
        parts.append(text(MARGIN - 8, top + CELL_HEIGHT / 2, kind, anchor="end", weight="bold"))
        for column, ends in enumerate(END_POLICIES):
            left = MARGIN + column * CELL_WIDTH
            parts.append(one_cell({**settings, "ends": ends}, left, top))
    top = LABEL + len(rows) * CELL_HEIGHT + LABEL
    parts.append(text(MARGIN - 8, top + CELL_HEIGHT / 2, "cardinal", anchor="end", weight="bold"))
    for column, tension in enumerate(TENSIONS):
        left = MARGIN + column * CELL_WIDTH
        parts.append(text(left + CELL_WIDTH / 2, top - 4, f"--tension {tension:g} (clamped)", 12))
        parts.append(nested(cell({"type": "cardinal", "ends": "clamped", "tension": tension}), left, top))
    return picture(MARGIN + len(END_POLICIES) * CELL_WIDTH + 10, top + CELL_HEIGHT + 10, parts)


def one_cell(settings: dict, left: float, top: float) -> str:
    """A cell of the gallery: the seven points, or in x order where the type
    needs chart data; a combination the library refuses says so."""
    for points in (POINTS, CHART_POINTS):
        try:
            return nested(cell(settings, points=points), left, top)
        except DataError:  # e.g. a closed polynomial: the direct approach has no loop
            continue
    words = f"(no {settings['ends']} {settings['type']})"
    return text(left + CELL_WIDTH / 2, top + CELL_HEIGHT / 2, words, 11)


def comb(kind: str) -> str:
    """The curvature comb (issue 7) of one type, with its control polygon."""
    width, height = 640, 400
    title = {"cardinal": "cardinal (C1): the comb jumps at every joint",
             "bspline": "bspline (C2): the comb is continuous at the joints"}[kind]
    drawing = cell({"type": kind, "ends": "clamped"}, show=("control", "points", "joints", "curvature"),
                   width=width, height=height - LABEL)
    return picture(width, height, [text(width / 2, LABEL - 6, title, 14, weight="bold"), nested(drawing, 0, LABEL)])


def render_png(svg_path: Path) -> bool:
    try:
        import resvg_py
    except ImportError:
        return False
    png = resvg_py.svg_to_bytes(svg_path=str(svg_path))
    svg_path.with_suffix(".png").write_bytes(bytes(png))
    return True


def main(argv: list[str]) -> int:
    out = Path(argv[1] if len(argv) > 1 else Path(__file__).parent)
    out.mkdir(parents=True, exist_ok=True)
    pictures = {"gallery.svg": gallery(), "comb-cardinal.svg": comb("cardinal"), "comb-bspline.svg": comb("bspline")}
    for name, document in pictures.items():
        path = out / name
        path.write_text(document, encoding="utf-8")
        rendered = render_png(path)
        note = " and .png" if rendered else " (no PNG: resvg-py is not installed)"
        print(f"{path} ({path.stat().st_size // 1024} KB){note}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
