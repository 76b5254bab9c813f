"""--aspect equal|fill (issue 11): maps and drawings keep one scale for x and
y; charts fill --width x --height, each axis on its own, without stretching
strokes, dots or dashes (docs/reference.md section 6).

Expected positions come from the documented rule (5 % of each axis's own
extent as margin, then each axis scaled onto its side), worked out here;
pixels come from resvg.  The measurement that decided the design is here too:
resvg ignores ``vector-effect="non-scaling-stroke"``, so a stretched
transform would stretch every line in the PNG.
"""

from __future__ import annotations

import io
import re

import numpy as np
import pytest
from click.testing import CliRunner
from lxml import etree

import spline_cli
from spline_cli.cli.app import cli

MISSING = "{} (the test extra) is not installed: pip install -e '.[test]'"
resvg_py = pytest.importorskip("resvg_py", reason=MISSING.format("resvg-py"))
Image = pytest.importorskip("PIL.Image", reason=MISSING.format("pillow"))

SVG = "{http://www.w3.org/2000/svg}"
#: A CO2-like series: 68 years, 117 ppm tall (a tall, narrow box in equal scales).
SERIES = "x,y\n0,315\n34,360\n68,432\n"
CANVAS = ("--width", "1200", "--height", "300")


def run(*args: str, stdin: str = SERIES, code: int = 0):
    result = CliRunner().invoke(cli, ["convert", *args], input=stdin, catch_exceptions=False)
    assert result.exit_code == code, result.output
    return result


def render(svg: bytes) -> np.ndarray:
    """Grey levels (height, width) of an SVG on white."""
    png = resvg_py.svg_to_bytes(svg_string=svg.decode(), background="#ffffff")
    return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=int)


def points_of(svg: bytes) -> np.ndarray:
    root = etree.fromstring(svg)
    (polyline,) = root.iter(f"{SVG}polyline")
    return np.array([[float(v) for v in pair.split(",")] for pair in polyline.get("points").split()])


def expected_pixels(xy: np.ndarray, width: float, height: float) -> np.ndarray:
    """The fill rule worked out by hand: the box of the points grown by 5 %
    of its own width and height on each side, then onto width x height."""
    low, high = xy.min(axis=0), xy.max(axis=0)
    margin = (high - low) * 0.05
    return (xy - (low - margin)) / (high - low + 2 * margin) * np.array([width, height])


def test_fill_maps_the_data_box_onto_the_canvas():
    svg = run("--to", "svg", "-t", "linear", "-n", "1", "--aspect", "fill", "--y-down", *CANVAS).stdout_bytes
    root = etree.fromstring(svg)
    assert (root.get("viewBox"), root.get("width"), root.get("height")) == ("0.0 0.0 1200.0 300.0", "1200px", "300px")
    data = np.array([[0, 315], [34, 360], [68, 432]], dtype=float)
    np.testing.assert_allclose(points_of(svg), expected_pixels(data, 1200, 300), rtol=1e-12)


def test_fill_uses_the_whole_canvas_and_equal_a_third_of_it():
    args = ("--to", "svg", "-t", "linear", "-n", "1", "--stroke", "black", *CANVAS)
    spans = {}
    for aspect in ("equal", "fill"):
        ink = render(run(*args, "--aspect", aspect).stdout_bytes) < 128
        rows, columns = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
        spans[aspect] = (columns[-1] - columns[0], rows[-1] - rows[0])
    # fill: 10/11 of each side (the margins are 5 % of each extent), within the stroke's width
    assert spans["fill"][0] == pytest.approx(1200 / 1.1, abs=6)
    assert spans["fill"][1] == pytest.approx(300 / 1.1, abs=6)
    # equal: the height fills and the width follows at one scale: 68 wide for 117 tall
    assert spans["equal"][1] == pytest.approx(300 * 117 / (117 * 1.1), abs=6)
    assert spans["equal"][0] / spans["equal"][1] == pytest.approx(68 / 117, rel=0.05)


def test_fill_follows_the_orientation():
    args = ("--to", "svg", "-t", "linear", "-n", "1", "--aspect", "fill", "--stroke", "black", *CANVAS)
    up, down = (render(run(*args, option).stdout_bytes) < 128 for option in ("--y-up", "--y-down"))
    assert np.array_equal(render(run(*args).stdout_bytes) < 128, up)  # CSV input: y up
    # the first point (0, 315) is the lowest: at the bottom left with y up, top left with y down
    (start,) = expected_pixels(np.array([[0, 315], [68, 432]], dtype=float), 1200, 300)[:1]
    column, row = int(start[0]), int(start[1])
    assert down[row - 2 : row + 3, column - 2 : column + 3].any()
    assert up[300 - row - 3 : 300 - row + 2, column - 2 : column + 3].any()


def test_fill_strokes_dots_and_dashes_keep_their_shape():
    """An L of 100 by 1 on a square canvas: x is scaled 100 times less than
    y, yet every line is as thick across as along, dots are round and dashes
    as long going across as going up."""
    corner = "0,0\n100,0\n100,1\n"
    base = ("--to", "svg", "-t", "linear", "-n", "1", "--aspect", "fill", "--width", "1000", "--height", "1000",
            "--y-down", "--background", "white")
    # the curve alone, 8 px wide
    ink = render(run(*base, "--stroke", "black", "--stroke-width", "8", stdin=corner).stdout_bytes) < 128
    horizontal = ink[:, 400].sum()  # across the long leg, partway along it
    vertical = ink[500, :].sum()  # across the upright
    assert horizontal == pytest.approx(8, abs=1.5) and vertical == pytest.approx(8, abs=1.5)
    # the control points alone (the curve drawn white on white): round dots, 2 x 2 x 1000/330 px across
    grey = render(run(*base, "--stroke", "white", "--show", "points", stdin=corner).stdout_bytes) < 128
    rows, columns = np.nonzero(grey[:, :250])  # the dot on (0, 0), at the left
    assert np.ptp(rows) == pytest.approx(np.ptp(columns), abs=1) and np.ptp(rows) >= 9
    # the control polygon alone: dashes as long across as up
    dashed = render(run(*base, "--stroke", "white", "--show", "control", stdin=corner).stdout_bytes) < 200
    row, column = int(np.argmax(dashed.sum(axis=1))), int(np.argmax(dashed.sum(axis=0)))  # the legs
    across, up = runs(dashed[row, 100:900]), runs(dashed[100:900, column])
    assert len(across) > 10 and len(up) > 10
    assert np.median(across) == pytest.approx(np.median(up), abs=1.5)


def runs(line: np.ndarray) -> list[int]:
    """The lengths of the runs of True in a line of pixels (inner ones)."""
    edges = np.flatnonzero(np.diff(line.astype(int)))
    lengths = np.diff(edges)[::2] if line[0] == 0 else np.diff(edges)[1::2]
    return [int(length) for length in lengths]


def test_resvg_ignores_non_scaling_stroke():
    """Why --aspect fill writes pixels instead of a stretching transform: with
    a viewBox 10 wide and 1 tall on 400 x 400 pixels, a horizontal line 0.1
    thick is 40 px thick in resvg even with vector-effect="non-scaling-stroke"
    (browsers would draw 0.1 px).  If resvg learns it, this fails, and the
    writer could keep the data's numbers in fill too."""
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="400px" height="400px" viewBox="0 0 10 1"'
           ' preserveAspectRatio="none"><polyline points="0,0.5 10,0.5" stroke="black" stroke-width="0.1"'
           ' fill="none" vector-effect="non-scaling-stroke"/></svg>')
    assert (render(svg.encode())[:, 200] < 128).sum() == pytest.approx(40, abs=2)


def test_fill_path_style_is_the_same_curve():
    """Scaling each axis is affine, so the Bézier control points map like the
    samples: de Casteljau on the path gives the polyline's pixels."""
    wave = "x,y\n0,0\n10,2\n20,0.5\n30,2.5\n40,1\n"
    args = ("--to", "svg", "-n", "4", "--aspect", "fill", *CANVAS)
    samples = points_of(run(*args, stdin=wave).stdout_bytes)
    root = etree.fromstring(run(*args, "--svg-style", "path", stdin=wave).stdout_bytes)
    (path,) = root.iter(f"{SVG}path")
    start, rest = path.get("d")[1:].split("C")
    controls = np.array([float(v) for v in re.findall(r"[-+0-9.eE]+", rest)]).reshape(-1, 3, 2)
    current, drawn = np.array([float(v) for v in start.split(",")]), []
    for triple in controls:
        segment = np.vstack([current, triple])
        for u in (0, 0.25, 0.5, 0.75):
            level = segment
            while len(level) > 1:
                level = (1 - u) * level[:-1] + u * level[1:]
            drawn.append(level[0])
        current = triple[2]
    drawn.append(current)
    np.testing.assert_allclose(np.array(drawn), samples, atol=1e-9)


def test_fill_of_a_flat_series_draws_it_across_the_middle():
    svg = run("--to", "svg", "-t", "linear", "-n", "1", "--aspect", "fill", *CANVAS, stdin="0,5\n10,5\n").stdout_bytes
    pixels = points_of(svg)
    np.testing.assert_allclose(pixels, [[1200 / 22, 150], [1200 - 1200 / 22, 150]], rtol=1e-12)


def test_fill_keeps_the_detail_of_data_far_from_zero():
    # measured from the data's own lowest value: 0.5 on top of 1e15 still spans the canvas
    svg = run("--to", "svg", "-t", "linear", "-n", "1", "--aspect", "fill", "--width", "100", "--height", "50",
              "--y-down", stdin="0,1e15\n1,1000000000000000.5\n2,1e15\n").stdout_bytes
    np.testing.assert_allclose(points_of(svg), [[100 / 22, 50 / 22], [50, 50 - 50 / 22], [100 - 100 / 22, 50 / 22]],
                               rtol=1e-12)
    # and a flat line at the top of double range lies across the middle
    svg = run("--to", "svg", "-t", "linear", "-n", "1", "--aspect", "fill", "--width", "100", "--height", "50",
              stdin="0,1.7e308\n1,1.7e308\n").stdout_bytes
    np.testing.assert_allclose(points_of(svg)[:, 1], [25, 25], rtol=1e-12)


@pytest.mark.parametrize("size", [(), ("--width", "300"), ("--height", "300")], ids=["none", "width", "height"])
def test_fill_needs_both_width_and_height(size):
    result = run("--to", "svg", "--aspect", "fill", *size, code=2)
    assert "--aspect fill needs both --width and --height" in result.output


def test_fill_refuses_the_curvature_comb():
    result = run("--to", "svg", "--aspect", "fill", *CANVAS, "--show", "curvature", code=2)
    assert "--show curvature needs --aspect equal" in result.output


def test_fill_is_ignored_by_csv_output():
    assert run("--aspect", "fill").stdout_bytes == run().stdout_bytes


def test_equal_is_the_default():
    assert run("--to", "svg", *CANVAS).stdout_bytes == run("--to", "svg", "--aspect", "equal", *CANVAS).stdout_bytes


def test_api_write_fills_as_convert_does():
    expected = run("--to", "svg", "-n", "4", "--aspect", "fill", "--show", "control,points,tangents,joints",
                   *CANVAS).stdout_bytes
    spline = spline_cli.build([[0, 315], [34, 360], [68, 432]])
    stream = io.BytesIO()
    spline_cli.write(stream, spline, "svg", n=4, aspect="fill", show="control,points,tangents,joints",
                     width=1200, height=300)
    assert stream.getvalue() == expected
    for options, message in (({"aspect": "wide"}, "aspect: expected one of equal, fill"),
                             ({"aspect": "fill", "width": 100}, "needs both width and height"),
                             ({"aspect": "fill", "width": 9, "height": 9, "show": "curvature"}, "curvature")):
        with pytest.raises(spline_cli.DataError, match=message):
            spline_cli.write(io.BytesIO(), spline, "svg", **options)
