"""Pictures the right way up (issue 11): a drawing's y axis follows its input
(docs/reference.md section 6).  Data from CSV, JSON and GeoJSON has y
pointing up, an SVG drawing y pointing down; --y-up and --y-down override;
one drawing of both kinds has y up and a warning; a batch decides per input;
the sampled outputs do not change.

Whether a drawing is flipped is read from its structure (the one
``matrix(1 0 0 -1 0 c)`` group) and, where it matters, from resvg's pixels.
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from click.testing import CliRunner
from lxml import etree

import spline_cli
from spline_cli.cli.app import cli

SVG = "{http://www.w3.org/2000/svg}"
DATA = "x,y\n0,0\n1,3\n2,2.5\n3,4\n5,1\n"
#: An SVG drawing: its first point is the top left corner of the picture.
DRAWING = ('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20">'
           '<polyline id="stroke" points="0,0 10,5 20,0 30,10" fill="none" stroke="black"/></svg>')
GEOJSON = json.dumps({"type": "LineString", "coordinates": [[0, 0], [1, 3], [2, 2.5], [3, 4], [5, 1]]})
JSON = json.dumps([[0, 0], [1, 3], [2, 2.5], [3, 4], [5, 1]])


def run(*args: str, stdin: str | None = None, code: int = 0):
    result = CliRunner().invoke(cli, ["convert", *args], input=stdin, catch_exceptions=False)
    assert result.exit_code == code, result.output
    return result


def flip_of(document: bytes) -> float | None:
    """c of the drawing's ``matrix(1 0 0 -1 0 c)`` group; None when nothing is transformed."""
    root = etree.fromstring(document)
    transforms = [element.get("transform") for element in root.iter() if element.get("transform")]
    if not transforms:
        return None
    (transform,) = transforms
    assert transform.startswith("matrix(1 0 0 -1 0 ") and transform.endswith(")")
    return float(transform[len("matrix(1 0 0 -1 0 "):-1])


def csv_y_range(*args: str, stdin: str | None = None) -> tuple[float, float]:
    rows = run(*args, "--to", "csv", stdin=stdin).stdout.splitlines()[1:]
    ys = [float(row.split(",")[-1]) for row in rows]
    return min(ys), max(ys)


@pytest.mark.parametrize(("name", "text"), [("pts.csv", DATA), ("pts.json", JSON), ("pts.geojson", GEOJSON)])
def test_data_input_is_drawn_with_y_up_by_default(tmp_path, name, text):
    source = tmp_path / name
    source.write_text(text)
    low, high = csv_y_range(str(source))
    # the flip maps the samples' y range onto itself: y -> (low + high) - y
    assert flip_of(run(str(source), "--to", "svg").stdout_bytes) == low + high


def test_svg_input_is_drawn_as_it_was_drawn(tmp_path):
    source = tmp_path / "drawing.svg"
    source.write_text(DRAWING)
    assert flip_of(run(str(source), "--to", "svg").stdout_bytes) is None


def test_y_down_and_y_up_override_the_input(tmp_path):
    data, drawing = tmp_path / "pts.csv", tmp_path / "drawing.svg"
    data.write_text(DATA)
    drawing.write_text(DRAWING)
    assert flip_of(run(str(data), "--to", "svg", "--y-down").stdout_bytes) is None
    assert flip_of(run(str(drawing), "--to", "svg", "--y-up").stdout_bytes) is not None
    # the last of the pair wins, as with every click flag
    assert flip_of(run(str(data), "--to", "svg", "--y-down", "--y-up").stdout_bytes) is not None


@pytest.mark.parametrize(("text", "extra", "flipped"), [
    (DATA, (), True), (JSON, (), True), (GEOJSON, (), True), (DRAWING, (), False),
    (DRAWING, ("--from", "svg"), False), (DATA, ("--from", "csv"), True),
], ids=["csv", "json", "geojson", "svg", "from-svg", "from-csv"])
def test_stdin_orientation_follows_the_sniffed_format(text, extra, flipped):
    assert (flip_of(run("-", "--to", "svg", *extra, stdin=text).stdout_bytes) is not None) == flipped


def test_one_drawing_of_svg_and_data_has_y_up_and_says_so(tmp_path):
    data, drawing = tmp_path / "pts.csv", tmp_path / "drawing.svg"
    data.write_text(DATA)
    drawing.write_text(DRAWING)
    mixed = run(str(drawing), str(data), "--to", "svg")
    assert flip_of(mixed.stdout_bytes) is not None
    (warning,) = mixed.stderr.splitlines()
    assert warning.startswith(f"spline-cli: warning: {drawing}: ") and "--y-down" in warning
    # the order of the inputs does not matter
    assert flip_of(run(str(data), str(drawing), "--to", "svg").stdout_bytes) is not None
    assert run(str(drawing), str(data), "--to", "svg", "-q").stderr == ""
    for option, flipped in (("--y-down", False), ("--y-up", True)):
        told = run(str(drawing), str(data), "--to", "svg", option)
        assert told.stderr == ""
        assert (flip_of(told.stdout_bytes) is not None) == flipped


def test_mixed_inputs_give_no_warning_for_csv_output(tmp_path):
    data, drawing = tmp_path / "pts.csv", tmp_path / "drawing.svg"
    data.write_text(DATA)
    drawing.write_text(DRAWING)
    assert run(str(drawing), str(data)).stderr == ""


def test_batch_orientation_is_decided_per_input(tmp_path):
    (tmp_path / "a.svg").write_text(DRAWING)
    (tmp_path / "b.csv").write_text(DATA)
    out = tmp_path / "out"
    result = run(str(tmp_path / "a.svg"), str(tmp_path / "b.csv"), "--out-dir", str(out), "--to", "svg", "-j", "1")
    assert result.stderr == ""
    assert flip_of((out / "a.svg").read_bytes()) is None
    assert flip_of((out / "b.svg").read_bytes()) is not None


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_orientation_does_not_change_sampled_output(tmp_path, fmt):
    source = tmp_path / "pts.csv"
    source.write_text(DATA)
    outputs = {run(str(source), "--to", fmt, *option).stdout_bytes for option in ((), ("--y-up",), ("--y-down",))}
    assert len(outputs) == 1


def test_y_up_changes_nothing_but_the_flip_group(tmp_path):
    # the numbers, the view box and the pixel size are the same either way
    source = tmp_path / "pts.csv"
    source.write_text(DATA)
    up = etree.fromstring(run(str(source), "--to", "svg", "--show", "control,points").stdout_bytes)
    down = etree.fromstring(run(str(source), "--to", "svg", "--show", "control,points", "--y-down").stdout_bytes)
    assert [up.get(name) for name in ("viewBox", "width", "height")] == \
           [down.get(name) for name in ("viewBox", "width", "height")]
    (group,) = [element for element in up if element.get("transform")]

    def text(element) -> bytes:  # without the indentation, which the group deepens
        return b" ".join(etree.tostring(element, with_tail=False).split())

    assert [text(child) for child in group] == [text(child) for child in down if child.tag != f"{SVG}defs"]


def test_rendered_svg_input_keeps_its_top_at_the_top(tmp_path):
    """resvg's pixels: the drawing's first point (0, 0) is its top left corner,
    its last (30, 10) lower down, in the input and in our drawing of it."""
    resvg_py = pytest.importorskip("resvg_py")
    image = pytest.importorskip("PIL.Image")
    source = tmp_path / "drawing.svg"
    source.write_text(DRAWING)
    drawn = run(str(source), "--to", "svg", "-t", "linear", "-n", "1", "--stroke", "black",
                "--width", "330", "--height", "143").stdout_bytes
    png = resvg_py.svg_to_bytes(svg_string=drawn.decode(), background="#ffffff")
    ink = np.asarray(image.open(io.BytesIO(png)).convert("L")) < 128
    rows = np.flatnonzero(ink.any(axis=1))
    columns_of_top, columns_of_bottom = np.flatnonzero(ink[rows[0]]), np.flatnonzero(ink[rows[-1]])
    # top rows: the start (left) and the peak at (20, 0); bottom rows: the end, at the right
    assert columns_of_top.min() < 40 and columns_of_bottom.min() > 250


# ---------------------------------------------------------------- the Python API


def test_api_write_follows_the_source_of_its_splines():
    (curve,) = spline_cli.read(DRAWING.encode())
    assert curve.format == "svg"
    (data,) = spline_cli.read(DATA.encode())
    assert data.format == "csv"

    def flip(curves, **options) -> float | None:
        stream = io.BytesIO()
        spline_cli.write(stream, curves, "svg", **options)
        return flip_of(stream.getvalue())

    drawn, measured = curve.build(type="linear"), data.build()
    assert flip(drawn) is None
    assert flip(measured) is not None
    assert flip(spline_cli.build([[0, 0], [1, 1], [2, 0]])) is not None  # no source: data, y up
    assert flip(np.array([[0.0, 0.0], [1.0, 1.0]])) is not None  # samples carry no source
    assert flip([drawn, measured]) is not None  # as the command line: both kinds, y up
    assert flip(drawn, y_up="auto") is None and flip(drawn, y_up=None) is None
    assert flip(drawn, y_up=True) is not None and flip(measured, y_up=False) is None


def test_api_write_refuses_an_orientation_that_is_not_one():
    with pytest.raises(spline_cli.DataError, match="y_up: expected True, False, None or 'auto'"):
        spline_cli.write(io.BytesIO(), spline_cli.build([[0, 0], [1, 1]]), "svg", y_up="up")


def test_api_write_draws_as_convert_does(tmp_path):
    source = tmp_path / "drawing.svg"
    source.write_text(DRAWING)
    expected = run(str(source), "--to", "svg", "-t", "bspline", "-n", "4").stdout_bytes
    stream = io.BytesIO()
    spline_cli.write(stream, [curve.build(type="bspline") for curve in spline_cli.read(source)], "svg", n=4)
    assert stream.getvalue() == expected
