"""SVG outputs rendered by a real renderer (resvg, from PyPI's resvg-py) and
checked pixel by pixel (issue 6): the curve's pixels lie along the curve and
nowhere else, overlays are visible, --y-up flips the picture (and is the
default for CSV input, --y-down for SVG input).

Pixel positions of the samples are projected from the viewBox with the
SVG specification's mapping (preserveAspectRatio xMidYMid meet), not taken
from our writer.
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from click.testing import CliRunner
from lxml import etree

from spline_cli.cli.app import cli

MISSING = "{} (the test extra) is not installed: pip install -e '.[test]'"
resvg_py = pytest.importorskip("resvg_py", reason=MISSING.format("resvg-py"))
Image = pytest.importorskip("PIL.Image", reason=MISSING.format("pillow"))

# An asymmetric curve, so that a flip cannot look like the original.
POINTS = "x,y\n0,0\n1,3\n2,2.5\n3,4\n5,1\n6,3.5\n"
SIZE = ("--width", "400", "--height", "300")


def convert(*args: str, stdin: str = POINTS) -> bytes:
    result = CliRunner().invoke(cli, ["convert", *args], input=stdin, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result.stdout_bytes


def render(svg: bytes) -> np.ndarray:
    """RGB pixels (height, width, 3) of an SVG, on white."""
    png = resvg_py.svg_to_bytes(svg_string=svg.decode(), background="#ffffff")
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("RGB"), dtype=int)


def dark(pixels: np.ndarray, below: int = 128) -> np.ndarray:
    """Mask of the pixels whose mean brightness is below ``below``."""
    return pixels.mean(axis=2) < below


def to_pixels(svg: bytes, xy: np.ndarray, y_up: bool = False) -> np.ndarray:
    """User coordinates -> pixel coordinates (column, row) by the viewBox,
    centred and scaled uniformly (xMidYMid meet)."""
    root = etree.fromstring(svg)
    vx, vy, vw, vh = (float(value) for value in root.get("viewBox").split())
    width, height = (float(root.get(name).removesuffix("px")) for name in ("width", "height"))
    scale = min(width / vw, height / vh)
    offset_x, offset_y = (width - vw * scale) / 2, (height - vh * scale) / 2
    y = xy[:, 1]
    if y_up:
        y = (2 * vy + vh) - y  # the flip maps the view box onto itself
    return np.stack([(xy[:, 0] - vx) * scale + offset_x, (y - vy) * scale + offset_y], axis=1)


def samples(*args: str) -> np.ndarray:
    text = convert("--to", "csv", *args).decode()
    return np.array([[float(value) for value in line.split(",")] for line in text.splitlines()[1:]])


def distance_to(mask: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """For every True pixel of mask, the distance of its centre to the nearest target point."""
    rows, columns = np.nonzero(mask)
    centres = np.stack([columns + 0.5, rows + 0.5], axis=1)
    out = np.empty(len(centres))
    for start in range(0, len(centres), 2048):
        block = centres[start : start + 2048]
        out[start : start + 2048] = np.min(np.hypot(*(block[:, None, :] - targets[None, :, :]).transpose(2, 0, 1)),
                                           axis=1)
    return out


@pytest.mark.parametrize("style", ["polyline", "path"])
def test_rendered_curve_pixels_lie_along_the_curve_and_nowhere_else(style):
    svg = convert("--to", "svg", "--svg-style", style, "--stroke", "black", *SIZE)
    image = render(svg)
    curve = to_pixels(svg, samples("-n", "200"), y_up=True)  # dense: well under a pixel apart; CSV: y up
    ink = dark(image)
    assert ink.sum() > 300
    assert distance_to(ink, curve).max() < 2.5  # no dark pixel away from the curve
    # and the curve is drawn all along: a dark pixel near every sample
    rows, columns = np.nonzero(ink)
    ink_centres = np.stack([columns + 0.5, rows + 0.5], axis=1)
    covered = np.min(np.hypot(*(curve[::10, None, :] - ink_centres[None, :, :]).transpose(2, 0, 1)), axis=1)
    assert covered.max() < 1.5


def test_rendered_control_points_are_visible_with_show_points():
    # a B-spline does not pass through its control points: they are blank without the overlay
    args = ("--to", "svg", "-t", "bspline", "--stroke", "black", *SIZE)
    off_curve = np.array([[1, 3], [3, 4], [5, 1]], dtype=float)
    for svg, visible in ((convert(*args), False), (convert(*args, "--show", "points"), True)):
        ink = dark(render(svg))
        for column, row in to_pixels(svg, off_curve, y_up=True).astype(int):
            assert ink[row - 1 : row + 2, column - 1 : column + 2].all() == visible
            assert ink[row - 1 : row + 2, column - 1 : column + 2].any() == visible


def test_rendered_curvature_comb_is_visible():
    args = ("--to", "svg", "-t", "bspline", "--stroke", "black", *SIZE)
    plain, combed = render(convert(*args)), render(convert(*args, "--show", "curvature"))
    coloured = np.abs(combed - plain).sum(axis=2) > 60
    assert coloured.sum() > 500


def test_rendered_y_up_flips_the_picture():
    args = ("--to", "svg", "--stroke", "black", *SIZE)
    down, up = dark(render(convert(*args, "--y-down"))), dark(render(convert(*args, "--y-up")))
    assert not np.array_equal(down, up)
    assert np.array_equal(dark(render(convert(*args))), up)  # CSV input: y up unless told
    mirrored = np.flipud(down)
    assert (mirrored ^ up).sum() < 0.05 * up.sum()  # the same picture upside down, up to anti-aliasing (1 % here)
    # the first point (0, 0), the lowest y, is at the top with --y-down and at the bottom with --y-up
    svg = convert(*args, "--y-down")
    (column, row), = to_pixels(svg, np.array([[0.0, 0.0]])).astype(int)
    (_, flipped_row), = to_pixels(svg, np.array([[0.0, 0.0]]), y_up=True).astype(int)
    assert row < 150 < flipped_row
    assert down[row - 2 : row + 3, column - 2 : column + 3].any() and up[flipped_row - 2 : flipped_row + 3,
                                                                          column - 2 : column + 3].any()


def test_rendered_background_fills_the_picture():
    image = render(convert("--to", "svg", "--background", "rgb(0,0,255)", "--stroke", "white", *SIZE))
    assert image.shape == (300, 400, 3)
    blue = (image[:, :, 2] > 200) & (image[:, :, 0] < 40) & (image[:, :, 1] < 40)
    assert blue.mean() > 0.9
