"""The public Python API (``import spline_cli``): the same checks, curves and
numbers as the command line, documented, and light to import."""

from __future__ import annotations

import doctest
import inspect
import io
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import spline_cli
import spline_cli._api
from spline_cli.cli import cli
from spline_cli.common.registry import TYPES

ROOT = Path(__file__).resolve().parent.parent
PUBLIC = {"CURVE_TYPES", "DEFAULTS", "END_POLICIES", "ControlPoints", "DataError", "Spline", "build", "read", "write"}
#: Irregular points with x increasing (so that monotone takes them too).
POINTS = np.array([[0.0, 0.0], [1.0, 2.5], [2.2, 0.3], [3.0, 1.7], [4.5, -0.4], [5.0, 1.1], [6.3, 0.2]])
TANGENTS = np.array([[1.0, 0.5], [0.8, -1.0], [1.2, 0.0], [0.5, 1.5], [1.0, -0.7], [0.3, 0.3], [1.0, 1.0]])
#: Every curve type with every end policy it takes (the registry's own list).
EVERY_CASE = [(kind, ends) for kind, record in TYPES.items() for ends in record.ends]


def run(*args: str, code: int = 0, stdin: str | None = None):
    """``spline-cli ARGS`` in-process; the exit code checked."""
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result


def table(text: str) -> tuple[list[str], list[list[float]]]:
    """The header and rows of a CSV output, every field a float (or the curve label)."""
    lines = text.splitlines()
    header = lines[0].split(",")
    rows = [[float(value) if name != "curve" else value for name, value in zip(header, line.split(","), strict=True)]
            for line in lines[1:]]
    return header, rows


def input_file(tmp_path: Path, kind: str) -> Path:
    """POINTS (with TANGENTS for hermite) as a CSV input."""
    path = tmp_path / "points.csv"
    if kind == "hermite":
        rows = ["x,y,dx,dy"] + [",".join(map(repr, [*p, *d])) for p, d in zip(POINTS.tolist(), TANGENTS.tolist(),
                                                                                strict=True)]
    else:
        rows = ["x,y"] + [",".join(map(repr, p)) for p in POINTS.tolist()]
    path.write_text("\n".join(rows) + "\n")
    return path


def built(kind: str, ends: str) -> spline_cli.Spline:
    return spline_cli.build(POINTS, type=kind, ends=ends, tension=0.25, alpha=0.7,
                            tangents=TANGENTS if kind == "hermite" else None)


def cli_options(kind: str, ends: str) -> list[str]:
    return ["-t", kind, "-e", ends, "--tension", "0.25", "--alpha", "0.7"]


def same_floats(actual: np.ndarray, expected: list[list[float]]) -> None:
    """Float by float, exactly (the CSV's shortest text reads back as the very double)."""
    assert actual.shape == (len(expected), len(expected[0]))
    assert actual.tolist() == expected


# ---------------------------------------------------------------- the same numbers as the CLI


@pytest.mark.parametrize(("kind", "ends"), EVERY_CASE)
def test_samples_are_the_numbers_convert_writes(tmp_path, kind, ends):
    source = input_file(tmp_path, kind)
    header, rows = table(run("convert", str(source), *cli_options(kind, ends), "-n", "7").stdout)
    assert header == ["x", "y"]
    spline = built(kind, ends)
    same_floats(spline.sample(7), rows)
    assert len(rows) == spline.segment_count * 7 + 1
    [curve] = spline_cli.read(source, hermite=kind == "hermite")
    same_floats(curve.build(type=kind, ends=ends, tension=0.25, alpha=0.7).sample(7), rows)


def test_default_sample_count_and_options_are_the_clis(tmp_path):
    source = input_file(tmp_path, "cardinal")
    _, rows = table(run("convert", str(source)).stdout)
    same_floats(spline_cli.build(POINTS).sample(), rows)
    assert spline_cli.DEFAULTS["samples"] == spline_cli.build(POINTS).samples == 16
    signature = inspect.signature(spline_cli.build)
    for name in ("type", "ends", "tension", "alpha"):
        assert signature.parameters[name].default == spline_cli.DEFAULTS[name]


@pytest.mark.parametrize(("kind", "ends"), [("cardinal", "clamped"), ("bspline", "closed"), ("polynomial", "double"),
                                            ("catmull-rom", "zero")])
def test_spacing_and_tolerance_are_the_clis(tmp_path, kind, ends):
    source = input_file(tmp_path, kind)
    spline = built(kind, ends)
    _, rows = table(run("convert", str(source), *cli_options(kind, ends), "--spacing", "0.3").stdout)
    same_floats(spline.sample_spacing(0.3), rows)
    _, rows = table(run("convert", str(source), *cli_options(kind, ends), "--tolerance", "0.01").stdout)
    same_floats(spline.sample_tolerance(0.01), rows)


@pytest.mark.parametrize(("kind", "ends"), [("cardinal", "clamped"), ("catmull-rom", "double"), ("monotone", "zero"),
                                            ("polynomial", "clamped"), ("bspline", "open")])
def test_derivatives_and_curvature_are_the_fields_of_convert(tmp_path, kind, ends):
    source = input_file(tmp_path, kind)
    header, rows = table(run("convert", str(source), *cli_options(kind, ends), "-n", "4",
                             "--fields", "segment,u,x,y,dx,dy,ddx,ddy,curvature").stdout)
    values = np.array(rows)
    segment, u = values[:, 0].astype(int), values[:, 1]
    spline = built(kind, ends)
    np.testing.assert_array_equal(spline.evaluate(segment=segment, u=u), values[:, 2:4])
    np.testing.assert_allclose(spline.derivative(segment=segment, u=u), values[:, 4:6], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(spline.derivative(segment=segment, u=u, order=2), values[:, 6:8], rtol=1e-12,
                               atol=1e-12)
    np.testing.assert_allclose(spline.curvature(segment=segment, u=u), values[:, 8], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(("kind", "ends"), [("cardinal", "clamped"), ("catmull-rom", "closed"), ("natural", "open"),
                                            ("polynomial", "open"), ("monotone", "double"), ("hermite", "clamped")])
def test_arc_length_and_box_are_infos(tmp_path, kind, ends):
    source = input_file(tmp_path, kind)
    [report] = json.loads(run("info", "--json", str(source), *cli_options(kind, ends)).stdout)["curves"]
    spline = built(kind, ends)
    assert math.isclose(spline.arc_length(), report["arc_length"], rel_tol=1e-12)
    low, high = spline.bounding_box()
    np.testing.assert_allclose(low, report["bounding_box"]["min"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(high, report["bounding_box"]["max"], rtol=1e-12, atol=1e-12)
    assert (spline.segment_count, spline.dims, spline.closed) == (report["segments"], report["dims"],
                                                                  report["closed"])


# ---------------------------------------------------------------- parameters, Bézier


def de_casteljau(controls: np.ndarray, u: float) -> np.ndarray:
    points = controls.copy()
    while len(points) > 1:
        points = (1.0 - u) * points[:-1] + u * points[1:]
    return points[0]


@pytest.mark.parametrize(("kind", "ends"), [case for case in EVERY_CASE if case[0] != "polynomial"])
def test_bezier_controls_reproduce_the_curve(kind, ends):
    spline = built(kind, ends)
    controls = spline.bezier()
    assert controls.shape == (spline.segment_count, 4, 2)
    samples = spline.sample(8)
    # P0 of every segment is exactly its first sample, P3 exactly the next segment's P0, the last P3 the end.
    np.testing.assert_array_equal(controls[:, 0], samples[:-1:8])
    np.testing.assert_array_equal(controls[:-1, 3], controls[1:, 0])
    np.testing.assert_array_equal(controls[-1, 3], samples[-1])
    scale = np.max(np.abs(POINTS)) + np.max(np.abs(TANGENTS))
    for k in range(spline.segment_count):
        for u in (0.125, 0.3, 0.5, 0.875):
            expected = spline.evaluate(segment=k, u=u)
            np.testing.assert_allclose(de_casteljau(controls[k], u), expected, rtol=0, atol=1e-13 * scale)


def test_bezier_of_a_polynomial_is_a_clear_error():
    spline = spline_cli.build(POINTS, type="polynomial")
    assert not spline.piecewise_cubic
    with pytest.raises(spline_cli.DataError, match="polynomial curve is not piecewise cubic"):
        spline.bezier()


@pytest.mark.parametrize(("kind", "ends"), [("catmull-rom", "clamped"), ("monotone", "clamped"), ("bspline", "closed")])
def test_t_and_segment_u_name_the_same_points(kind, ends):
    spline = built(kind, ends)
    breaks = spline.breaks
    assert breaks.shape == (spline.segment_count + 1,)
    samples = spline.sample(4)
    # the joints: t = breaks[k] is the start of segment k, exactly the samples there
    np.testing.assert_array_equal(spline.evaluate(breaks[:-1]), samples[:-1:4])
    np.testing.assert_array_equal(spline.evaluate(breaks[-1]), samples[-1])
    middle = 0.5 * (breaks[:-1] + breaks[1:])
    np.testing.assert_allclose(spline.evaluate(middle), spline.evaluate(segment=np.arange(len(middle)), u=0.5),
                               rtol=1e-13, atol=1e-13)
    np.testing.assert_array_equal(spline.derivative(middle, order=0), spline.evaluate(middle))
    assert spline.evaluate(float(middle[0])).shape == (2,)
    assert isinstance(spline.curvature(float(middle[0])), float)
    assert spline.curvature(middle).shape == middle.shape


def test_a_closed_curve_ends_on_its_first_point():
    spline = spline_cli.build(POINTS, type="natural", ends="closed")
    assert spline.closed
    np.testing.assert_array_equal(spline.evaluate(spline.breaks[-1]), spline.evaluate(0.0))
    np.testing.assert_array_equal(spline.sample(3)[-1], spline.sample(3)[0])


# ---------------------------------------------------------------- errors


def cli_error(tmp_path: Path, text: str, *args: str) -> str:
    """The message of convert's error line, without its location."""
    path = tmp_path / "in.csv"
    path.write_text(text)
    result = CliRunner().invoke(cli, ["convert", str(path), *args], catch_exceptions=False)
    assert result.exit_code == 1
    return result.stderr.strip().removeprefix("spline-cli: error: ").split(": ", 1)[1]


@pytest.mark.parametrize(("points", "options", "message"), [
    (POINTS, {"type": "bezier"}, "type: unknown curve type 'bezier'"),
    (POINTS, {"ends": "loose"}, "ends: unknown end policy 'loose'"),
    (POINTS, {"type": "bspline", "ends": "zero"}, "--ends zero (zero end tangents) applies to"),
    (POINTS, {"type": "polynomial", "ends": "closed"}, "polynomial cannot be closed"),
    (POINTS[:3], {"type": "cardinal", "ends": "open"}, "needs at least 4 points, got 3"),
    (POINTS[:1], {}, "needs at least 2 points, got 1"),
    ([[0, 0], [1, float("nan")], [2, 0]], {}, "points[1]: not a finite number"),
    ([[0, 0], [1, math.inf], [2, 0]], {}, "points[1]: not a finite number"),
    ([0, 1, 2], {}, "expected an array of shape (n, dims)"),
    ([[0], [1]], {}, "need at least 2 coordinates"),
    ([["a", "b"], [1, 2]], {}, "expected an array of numbers"),
    (POINTS, {"tension": math.nan}, "tension: expected a finite number"),
    (POINTS, {"tension": "tight"}, "tension: expected a finite number"),
    (POINTS, {"alpha": 2.0}, "alpha: must be between 0 and 1"),
    (POINTS, {"type": "hermite"}, "hermite needs tangents"),
    (POINTS, {"type": "hermite", "tangents": TANGENTS[:3]}, "hermite needs one tangent per point"),
    (POINTS[::-1], {"type": "monotone"}, "monotone needs strictly increasing x"),
])
def test_build_refuses_what_the_cli_refuses(points, options, message):
    with pytest.raises(spline_cli.DataError) as caught:
        spline_cli.build(points, **options)
    assert message in str(caught.value)


def test_build_takes_numpy_numbers():
    spline = spline_cli.build(POINTS.astype(np.float32), tension=np.float64(0.5), alpha=np.float32(0.25))
    assert spline.tension == 0.5 and spline.alpha == 0.25


def test_error_messages_are_the_clis(tmp_path):
    assert str(_raised(lambda: spline_cli.build([[0, 0]]))) == cli_error(tmp_path, "0,0\n")
    assert str(_raised(lambda: spline_cli.build(POINTS[::-1], type="monotone"))) == cli_error(
        tmp_path, "".join(f"{x!r},{y!r}\n" for x, y in POINTS[::-1].tolist()), "-t", "monotone")


def _raised(call) -> spline_cli.DataError:
    with pytest.raises(spline_cli.DataError) as caught:
        call()
    return caught.value


@pytest.mark.parametrize(("call", "message"), [
    (lambda s: s.sample(0), "n: expected a whole number >= 1"),
    (lambda s: s.sample(2.5), "n: expected a whole number >= 1"),
    (lambda s: s.sample_spacing(0), "d: expected a finite number > 0"),
    (lambda s: s.sample_spacing(math.inf), "d: expected a finite number > 0"),
    (lambda s: s.sample_tolerance(-1.0), "e: expected a finite number > 0"),
    (lambda s: s.derivative(1.0, order=-1), "order: expected a whole number >= 0"),
    (lambda s: s.evaluate(), "give either t, or both segment and u"),
    (lambda s: s.evaluate(1.0, segment=0, u=0.5), "give either t, or both segment and u"),
    (lambda s: s.evaluate(segment=0), "give either t, or both segment and u"),
    (lambda s: s.evaluate(6.5), "t = 6.5 is outside the curve's parameter range [0.0, 6.0]"),
    (lambda s: s.evaluate([0.0, math.nan]), "t = nan is outside"),
    (lambda s: s.evaluate(segment=6, u=0.0), "segment 6 is not one of 0 .. 5"),
    (lambda s: s.evaluate(segment=0.5, u=0.0), "segment 0.5 is not one of 0 .. 5"),
    (lambda s: s.curvature(segment=0, u=1.5), "u = 1.5 is outside [0, 1]"),
    (lambda s: s.evaluate([[0.0]]), "t: expected a number or a 1-D array"),
])
def test_spline_methods_refuse_bad_arguments(call, message):
    spline = spline_cli.build(POINTS)
    with pytest.raises(spline_cli.DataError) as caught:
        call(spline)
    assert message in str(caught.value)


def test_a_curve_beyond_double_range_is_refused():
    with pytest.raises(spline_cli.DataError, match="cardinal cannot be computed this near the top of double precision"):
        spline_cli.build([[0, 0], [1.7e308, 1.7e308], [-1.7e308, 0], [1, 1]])


def test_a_files_own_bad_option_names_the_file_and_line(tmp_path):
    path = tmp_path / "curves.json"
    path.write_text('{"curves": [\n{"points": [[0, 0], [1, 1]]},\n{"points": [[0, 0], [1, 1]], "type": "nope"}]}\n')
    first, second = spline_cli.read(path)
    first.build()
    with pytest.raises(spline_cli.DataError) as caught:
        second.build()
    assert str(caught.value).startswith(f"{path}: type: unknown curve type 'nope'")
    with pytest.raises(spline_cli.DataError, match="not a number: 'x'"):
        spline_cli.read(b"1,2\nx,3\n")
    with pytest.raises(spline_cli.DataError, match="unknown input format"):
        spline_cli.read(b"1,2\n", "xlsx")


# ---------------------------------------------------------------- read, write


JSON_INPUT = """{"curves": [
  {"id": "wave", "type": "bspline", "samples": 3, "points": [[0, 0], [1, 2], [2, 0], [3, 2], [4, 0]]},
  {"points": [[0, 5], [2, 7], [4, 5.5]], "ends": "closed", "tension": 0.5},
  {"id": 7, "type": "hermite", "points": [[0, 1], [3, 2]], "tangents": [[1, 0], [0, -1]]}
]}
"""


@pytest.mark.parametrize("fmt", ["csv", "json", "svg"])
@pytest.mark.parametrize("explicit", [[], ["-t", "linear"], ["-n", "5", "-e", "double"]])
def test_read_build_write_is_convert_byte_for_byte(tmp_path, fmt, explicit):
    source = tmp_path / "curves.json"
    source.write_text(JSON_INPUT)
    expected = tmp_path / f"cli.{fmt}"
    run("convert", str(source), *explicit, "-o", str(expected))
    arguments = dict(zip(explicit[::2], explicit[1::2], strict=True))
    overrides = {"type": arguments.get("-t"), "ends": arguments.get("-e"),
                 "samples": int(arguments["-n"]) if "-n" in arguments else None}
    splines = [curve.build(**overrides) for curve in spline_cli.read(source)]
    actual = tmp_path / f"api.{fmt}"
    spline_cli.write(actual, splines)
    assert actual.read_bytes() == expected.read_bytes()


def test_svg_options_are_converts(tmp_path):
    source = tmp_path / "points.csv"
    source.write_text("\n".join(f"{x!r},{y!r}" for x, y in POINTS.tolist()) + "\n")
    expected = tmp_path / "cli.svg"
    run("convert", str(source), "-t", "bspline", "--svg-style", "path", "--show", "control,points,joints,tangents,"
        "curvature", "--y-up", "--stroke", "SteelBlue", "--background", "#fff", "--width", "300", "--stroke-width",
        "0.05", "--precision", "4", "-o", str(expected))
    actual = tmp_path / "api.svg"
    spline_cli.write(actual, spline_cli.build(POINTS, type="bspline"), style="path",
                     show=("control", "points", "joints", "tangents", "curvature"), y_up=True, stroke="SteelBlue",
                     background="#fff", width=300, stroke_width=0.05, precision=4)
    assert actual.read_bytes() == expected.read_bytes()


def test_written_samples_read_back_exactly(tmp_path):
    spline = spline_cli.build(POINTS, type="catmull-rom")
    samples = [spline.sample(5), spline.sample_tolerance(0.05)]
    for fmt in ("csv", "json"):
        path = tmp_path / f"samples.{fmt}"
        spline_cli.write(path, samples, ids=["even", "adaptive"])
        curves = spline_cli.read(path)
        assert [curve.id for curve in curves] == ["even", "adaptive"]
        for curve, expected in zip(curves, samples, strict=True):
            np.testing.assert_array_equal(curve.points, expected)
    one = tmp_path / "one.csv"
    spline_cli.write(one, samples[0])
    assert one.read_text().startswith("x,y\n")
    np.testing.assert_array_equal(spline_cli.read(one)[0].points, samples[0])


def test_write_to_a_stream_and_the_format_rule(tmp_path):
    spline = spline_cli.build(POINTS)
    stream = io.BytesIO()
    spline_cli.write(stream, spline, "json", n=2)
    assert json.loads(stream.getvalue())["curves"][0]["points"] == spline.sample(2).tolist()
    spline_cli.write(tmp_path / "no-extension", spline)  # neither format nor extension: csv
    assert (tmp_path / "no-extension").read_text().startswith("x,y\n")


@pytest.mark.parametrize(("arguments", "message"), [
    ({"format": "gif"}, "unknown output format 'gif'"),
    ({"n": 0}, "n: expected a whole number >= 1"),
    ({"precision": 18}, "precision: expected a whole number from 0 to 17"),
    ({"ids": ["a", "b"]}, "ids: 2 ids for 1 curves"),
    ({"show": "grid", "format": "svg"}, "show: unknown overlay 'grid'"),
    ({"style": "spline", "format": "svg"}, "style: expected one of polyline, path"),
    ({"stroke": "javascript:alert(1)", "format": "svg"}, "stroke: 'javascript:alert(1)' is not a colour"),
    ({"y_up": True, "format": "csv"}, "y_up: SVG options, but the format is csv"),
])
def test_write_refuses_bad_arguments_and_leaves_no_file(tmp_path, arguments, message):
    target = tmp_path / "out.csv"
    with pytest.raises(spline_cli.DataError) as caught:
        spline_cli.write(target, spline_cli.build(POINTS), **arguments)
    assert message in str(caught.value)
    assert list(tmp_path.iterdir()) == []


def test_write_refuses_mixed_dimensions_unknown_keywords_and_missing_directories(tmp_path):
    flat, solid = np.zeros((3, 2)), np.zeros((3, 3))
    with pytest.raises(spline_cli.DataError, match=r"different numbers of coordinates \(2, 3\)"):
        spline_cli.write(tmp_path / "a.csv", [flat, solid])
    with pytest.raises(spline_cli.DataError, match="need Splines, not samples"):
        spline_cli.write(tmp_path / "a.svg", flat, show="control")
    with pytest.raises(spline_cli.DataError, match="no curves to write"):
        spline_cli.write(tmp_path / "a.csv", [])
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        spline_cli.write(tmp_path / "a.svg", flat, colour="red")
    with pytest.raises(spline_cli.DataError, match="does not exist"):
        spline_cli.write(tmp_path / "missing" / "a.csv", flat)
    assert list(tmp_path.iterdir()) == []


def test_write_is_atomic(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("keep me\n")
    with pytest.raises(spline_cli.DataError, match="does not exist"):
        spline_cli.write(tmp_path / "missing" / "out.csv", np.zeros((2, 2)))
    with pytest.raises(spline_cli.DataError, match=r"curves\[1\]\[1\]: not a finite number"):
        spline_cli.write(target, [np.zeros((2, 2)), np.array([[0.0, 0.0], [np.inf, 1.0]])])
    huge = spline_cli.build([[0, 0], [1, 1.7e308], [2, -1.7e308], [3, 1.7e308]], type="polynomial")
    with pytest.raises(spline_cli.DataError, match="range of double precision"):  # found while writing
        spline_cli.write(target, [np.zeros((2, 2)), huge])
    assert target.read_text() == "keep me\n"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["out.csv"]


def test_read_hermite_tables_and_warnings():
    [plain] = spline_cli.read(b"0,0,1,0\n1,1,0,1\n")
    assert plain.points.shape == (2, 4) and plain.tangents is None
    [hermite] = spline_cli.read(b"0,0,1,0\n1,1,0,1\n", hermite=True)
    assert hermite.points.tolist() == [[0.0, 0.0], [1.0, 1.0]] and hermite.tangents.tolist() == [[1, 0], [0, 1]]
    assert hermite.build(type="hermite").segment_count == 1
    with pytest.warns(UserWarning, match="ignoring unknown key 'colour'"):
        spline_cli.read(b'{"points": [[0, 0], [1, 1]], "colour": "red"}')


def test_control_points_are_read_only_and_keep_their_options():
    [curve] = spline_cli.read(b'{"points": [[0, 0], [1, 1], [2, 0]], "type": "linear", "samples": 2}')
    with pytest.raises(ValueError):
        curve.points[0, 0] = 5.0
    with pytest.raises(TypeError):
        curve.options["type"] = "bspline"  # type: ignore[index]
    spline = curve.build()
    assert (spline.type, spline.samples) == ("linear", 2)
    assert spline.sample().shape == (5, 2)
    with pytest.raises(ValueError):
        spline.control_points[0, 0] = 5.0
    made = spline_cli.ControlPoints([[0, 0], [1, 2], [3, 3]], id="mine", options={"ends": "double"})
    assert made.build().ends == "double" and made.build().id == "mine"


#: Calls that refuse a numpy value, one per check that quotes the value it got.
NUMPY_ARGUMENTS = {
    "type": lambda: spline_cli.build(POINTS, type=np.str_("spiral")),
    "tension": lambda: spline_cli.build(POINTS, tension=np.float64("nan")),
    "alpha": lambda: spline_cli.build(POINTS, type="catmull-rom", alpha=np.float64(2.0)),
    "samples": lambda: spline_cli.read(b"[[0, 0], [1, 1]]")[0].build(samples=np.int64(0)),
    "n": lambda: spline_cli.build(POINTS).sample(np.int64(0)),
    "spacing": lambda: spline_cli.build(POINTS).sample_spacing(np.float64(-1.0)),
    "t": lambda: spline_cli.build(POINTS).evaluate(np.array(["a"])),
    "precision": lambda: spline_cli.write(io.BytesIO(), spline_cli.build(POINTS), "csv", precision=np.int64(20)),
    "stroke_width": lambda: spline_cli.write(io.BytesIO(), spline_cli.build(POINTS), "svg",
                                             stroke_width=np.float64(-1.0)),
    "style": lambda: spline_cli.write(io.BytesIO(), spline_cli.build(POINTS), "svg", style=np.str_("dots")),
    "show": lambda: spline_cli.write(io.BytesIO(), spline_cli.build(POINTS), "svg", show=[np.str_("dots")]),
    "ids": lambda: spline_cli.write(io.BytesIO(), [POINTS, np.array([[np.nan, 1.0]])], "csv",
                                    ids=[np.int64(1), np.int64(2)]),
    "monotone": lambda: spline_cli.build(np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 2.0]]), type="monotone"),
}


@pytest.mark.parametrize("name", list(NUMPY_ARGUMENTS))
def test_messages_show_numpy_values_as_plain_numbers(name):
    with pytest.raises(spline_cli.DataError) as raised:
        NUMPY_ARGUMENTS[name]()
    message = str(raised.value)
    assert not re.search(r"\bnp\.|float64|int64|str_|array\(", message), message


def test_a_refused_numpy_value_reads_as_the_number_it_holds():
    with pytest.raises(spline_cli.DataError, match=r"^n: expected a whole number >= 1, got 0$"):
        spline_cli.build(POINTS).sample(np.int64(0))
    with pytest.raises(spline_cli.DataError, match=r"point 2 has x = 1\.0, not greater than point 1's x = 1\.0$"):
        NUMPY_ARGUMENTS["monotone"]()


# ---------------------------------------------------------------- the package


def test_all_lists_exactly_the_public_names():
    assert set(spline_cli.__all__) == PUBLIC
    assert len(spline_cli.__all__) == len(PUBLIC)
    for name in PUBLIC:
        assert getattr(spline_cli, name) is not None
        assert name in dir(spline_cli)
    assert spline_cli.CURVE_TYPES == tuple(TYPES)
    assert spline_cli.DataError.__mro__[1] is Exception
    with pytest.raises(AttributeError):
        spline_cli.no_such_name  # noqa: B018
    with pytest.raises(TypeError):
        spline_cli.DEFAULTS["type"] = "linear"  # type: ignore[index]


def test_read_is_the_function_and_the_read_layer_is_spline_cli_readers():
    code = ("import spline_cli.readers.files as files\n"
            "import spline_cli\n"
            "assert callable(spline_cli.read) and spline_cli.read.__module__ == 'spline_cli._api', spline_cli.read\n"
            "assert files.read_curves\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_import_loads_neither_click_nor_numpy():
    code = ("import spline_cli, sys\n"
            "assert 'click' not in sys.modules and 'numpy' not in sys.modules, 'imported too much'\n"
            "print(spline_cli.__version__)\n"
            "spline_cli.build([[0, 0], [1, 1]]).sample()\n"
            "assert 'click' not in sys.modules, 'the API imported click'\n")
    result = subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, capture_output=True, text=True)
    assert result.stdout.strip() == spline_cli.__version__


def public_callables():
    """Every public function, class and method (properties aside), by name."""
    for name in sorted(PUBLIC):
        value = getattr(spline_cli, name)
        if inspect.isfunction(value) or inspect.isclass(value) and name != "DataError":
            yield name, value
        if inspect.isclass(value) and name != "DataError":
            for member, function in vars(value).items():
                if not member.startswith("_") and inspect.isfunction(function):
                    yield f"{name}.{member}", function


@pytest.mark.parametrize(("name", "value"), list(public_callables()), ids=lambda item: item if isinstance(item, str)
                         else "")
def test_every_public_function_has_a_numpydoc_docstring_with_an_example(name, value):
    text = inspect.getdoc(value)
    assert text, f"{name} has no docstring"
    assert re.search(r"^Examples\n--------\n", text, re.M), f"{name}'s docstring has no Examples section"
    assert ">>> " in text.split("Examples\n--------\n", 1)[1]
    if inspect.isfunction(value) and len(inspect.signature(value).parameters) > 1:
        assert re.search(r"^Parameters\n----------\n", text, re.M), f"{name}'s docstring has no Parameters"


def test_every_public_property_says_what_it_is():
    for name in ("Spline",):
        for member, value in vars(getattr(spline_cli, name)).items():
            if isinstance(value, property):
                assert inspect.getdoc(value), f"{name}.{member} has no docstring"


def test_the_docstring_examples_are_true():
    for module in (spline_cli, spline_cli._api):
        result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
        assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {module.__name__} failed"
        assert result.attempted > 0


def readme_python_blocks() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return re.findall(r"^```python\n(.*?)^```", text, re.M | re.S)


def test_the_readme_from_python_section_uses_the_public_api_only():
    blocks = readme_python_blocks()
    assert blocks, "README.md has no ```python block"
    for block in blocks:
        for module in re.findall(r"^\s*(?:from|import)\s+(spline_cli[\w.]*)", block, re.M):
            assert module == "spline_cli", f"the README imports {module}"
        for name in re.findall(r"spline_cli\.(\w+)", block):
            assert name in PUBLIC, f"the README uses spline_cli.{name}, which is not public"


def test_the_readme_python_blocks_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for block in readme_python_blocks():
        exec(compile(block, "README.md", "exec"), {"__name__": "readme"})


def test_the_readme_layout_lists_every_module_once():
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Layout\n", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^    (spline_cli/\S+\.py) ", section, re.M)
    modules = sorted(str(path.relative_to(ROOT)) for path in (ROOT / "spline_cli").rglob("*.py"))
    assert sorted(listed) == modules
    assert len(listed) == len(set(listed))
