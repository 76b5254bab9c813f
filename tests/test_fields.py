"""Derivative and parameter fields (issue 5: ``convert --fields``).

Expected values come from elsewhere: scipy's CubicHermiteSpline, BSpline and
BarycentricInterpolator derivatives, central finite differences of the
sampled coordinates, scipy.integrate.quad for arc lengths, the curvature 1/r
of a circle, and the knot spacing of the catmull-rom definition.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.integrate import quad
from scipy.interpolate import BarycentricInterpolator, BSpline, CubicHermiteSpline, CubicSpline

from spline_cli.analysis.diff import parse_output
from spline_cli.analysis.fields import LENGTH_BLOCK
from spline_cli.cli.app import cli
from spline_cli.common.fields import parse_fields

ALL = "curve,segment,u,t,x,y,dx,dy,ddx,ddy,speed,curvature,s"
RNG = np.random.default_rng(5)
WAVE = np.column_stack([np.arange(9.0), 3.0 * np.sin(np.arange(9.0))])


def run(*args: str, stdin: str | None = None, code: int = 0) -> str:
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result.stdout if code == 0 else result.output


def csv_text(points: np.ndarray, tangents: np.ndarray | None = None) -> str:
    names = ["x", "y", "z"][: points.shape[1]]
    if tangents is not None:
        names += ["d" + name for name in names]
        points = np.hstack([points, tangents])
    return ",".join(names) + "\n" + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in points)


def columns(text: str, fmt: str = "csv", curve: int = 0) -> dict[str, np.ndarray]:
    """One curve's columns, read by spline-cli diff's own reader."""
    table = parse_output(text.encode(), "<output>", fmt).curves[curve]
    return {name: column.values for name, column in table.columns.items()}


def fields_of(points: np.ndarray, *args: str, fields: str = ALL, tangents: np.ndarray | None = None):
    return columns(run("convert", "--fields", fields, *args, stdin=csv_text(points, tangents)))


# ---------------------------------------------------------------- derivatives


def test_first_and_second_derivatives_of_hermite_agree_with_scipy_cubic_hermite_spline():
    points = RNG.normal(size=(7, 2))
    tangents = RNG.normal(size=(7, 2))
    got = fields_of(points, "-t", "hermite", "-n", "10", tangents=tangents)
    reference = CubicHermiteSpline(np.arange(7.0), points, tangents)  # t = k + u: h = 1
    t = got["t"]
    assert np.allclose(np.column_stack([got["dx"], got["dy"]]), reference.derivative(1)(t), rtol=1e-12, atol=1e-12)
    assert np.allclose(np.column_stack([got["ddx"], got["ddy"]]), reference.derivative(2)(t), rtol=1e-12,
                       atol=1e-12)


def test_derivatives_of_a_clamped_bspline_agree_with_scipy_bspline():
    points = RNG.normal(size=(6, 2))
    padded = np.vstack([points[:1], points[:1], points, points[-1:], points[-1:]])  # tripled end points
    knots = np.arange(padded.shape[0] + 4.0) - 3.0  # segment k over t in [k, k + 1]
    reference = BSpline(knots, padded, 3)
    got = fields_of(points, "-t", "bspline", "-n", "8")
    t = got["t"]
    assert np.allclose(np.column_stack([got["x"], got["y"]]), reference(t), rtol=1e-12, atol=1e-12)
    assert np.allclose(np.column_stack([got["dx"], got["dy"]]), reference.derivative(1)(t), rtol=1e-11,
                       atol=1e-11)
    assert np.allclose(np.column_stack([got["ddx"], got["ddy"]]), reference.derivative(2)(t), rtol=1e-11,
                       atol=1e-11)


def test_derivatives_of_the_polynomial_type_agree_with_scipy_barycentric_interpolator():
    points = RNG.normal(size=(6, 2))
    got = fields_of(points, "-t", "polynomial", "-n", "7")
    reference = BarycentricInterpolator(np.arange(6.0), points)
    t = got["t"]
    assert np.allclose(np.column_stack([got["dx"], got["dy"]]), reference.derivative(t, 1), rtol=1e-9, atol=1e-9)
    assert np.allclose(np.column_stack([got["ddx"], got["ddy"]]), reference.derivative(t, 2), rtol=1e-9,
                       atol=1e-9)


@pytest.mark.parametrize("kind", ["cardinal", "catmull-rom", "natural", "bspline"])
def test_derivatives_agree_with_central_finite_differences_of_the_samples(kind):
    n = 400
    got = fields_of(WAVE, "-t", kind, "-n", str(n))
    inner = np.flatnonzero((got["u"] > 0.0) & (got["u"] < 1.0 - 1.5 / n))[1:]  # neighbours in the same segment
    dt = got["t"][inner + 1] - got["t"][inner - 1]
    speed_scale = np.max(np.abs([got["dx"], got["dy"]]))
    acceleration_scale = np.max(np.abs([got["ddx"], got["ddy"]]))
    for axis in ("x", "y"):
        first = (got[axis][inner + 1] - got[axis][inner - 1]) / dt
        second = (got["d" + axis][inner + 1] - got["d" + axis][inner - 1]) / dt
        assert np.max(np.abs(first - got["d" + axis][inner])) < 1e-4 * speed_scale
        assert np.max(np.abs(second - got["dd" + axis][inner])) < 1e-3 * acceleration_scale


def test_fields_over_x_are_those_of_the_graph_of_scipys_cubic_spline():
    # --knots x: t is x, dx = 1, dy and ddy are y'(x) and y''(x), the curvature of a graph is
    # y'' / (1 + y'^2)^(3/2), and s is the integral of sqrt(1 + y'^2) dx from x_0.
    x = np.cumsum(RNG.uniform(0.1, 4.0, size=9))
    points = np.column_stack([x, 3.0 * np.sin(x)])
    got = fields_of(points, "-t", "natural", "--knots", "x", "-n", "7")
    spline = CubicSpline(x, points[:, 1], bc_type="natural")
    np.testing.assert_array_equal(got["t"], got["x"])
    assert np.all(got["dx"] == 1.0) and np.all(got["ddx"] == 0.0)
    slope, bend = spline.derivative(1)(got["x"]), spline.derivative(2)(got["x"])
    assert np.allclose(got["dy"], slope, rtol=1e-11, atol=1e-11)
    assert np.allclose(got["ddy"], bend, rtol=1e-10, atol=1e-10)
    assert np.allclose(got["curvature"], bend / (1.0 + slope**2) ** 1.5, rtol=1e-10, atol=1e-10)
    length = [quad(lambda t: float(np.sqrt(1.0 + spline.derivative(1)(t) ** 2)), x[0], end, epsabs=1e-12,
                   epsrel=1e-12, points=x[(x > x[0]) & (x < end)], limit=200)[0] for end in got["x"]]
    assert np.allclose(got["s"], length, rtol=1e-10, atol=1e-10)


def test_speed_is_the_length_of_the_first_derivative():
    got = fields_of(WAVE, "-n", "5")
    assert np.allclose(got["speed"], np.hypot(got["dx"], got["dy"]), rtol=1e-15, atol=0.0)


def test_catmull_rom_t_is_the_knot_parameter_of_the_chords_to_the_power_alpha():
    got = fields_of(WAVE, "-t", "catmull-rom", "--alpha", "0.5", "-n", "4")
    knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(WAVE, axis=0), axis=1) ** 0.5)])
    starts = got["u"] == 0.0
    assert np.allclose(got["t"][starts], knots[got["segment"][starts].astype(int)], rtol=1e-14)
    assert got["t"][-1] == pytest.approx(knots[-1], rel=1e-14)


def test_the_last_sample_reports_the_last_segment_at_u_1():
    got = fields_of(WAVE, "-n", "3")
    segments = len(WAVE) - 1
    assert len(got["u"]) == segments * 3 + 1
    assert got["segment"][-1] == segments - 1 and got["u"][-1] == 1.0 and got["t"][-1] == segments


# ---------------------------------------------------------------- curvature


def circle(count: int, radius: float, clockwise: bool = False) -> np.ndarray:
    angle = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False) * (-1.0 if clockwise else 1.0)
    return radius * np.column_stack([np.cos(angle), np.sin(angle)])


@pytest.mark.parametrize("kind", ["cardinal", "bspline", "natural"])
def test_curvature_of_a_closed_curve_through_a_circle_is_one_over_the_radius(kind):
    got = fields_of(circle(128, 5.0), "-t", kind, "-e", "closed", "-n", "8", fields="curvature")
    assert np.allclose(got["curvature"], 1.0 / 5.0, rtol=2e-3)


def test_curvature_is_negative_when_a_2d_curve_turns_clockwise():
    got = fields_of(circle(128, 2.0, clockwise=True), "-e", "closed", fields="curvature")
    assert np.allclose(got["curvature"], -0.5, rtol=2e-3)


def test_curvature_of_a_tilted_3d_circle_is_its_magnitude_one_over_the_radius():
    flat = circle(48, 3.0)
    tilted = np.column_stack([flat[:, 0], flat[:, 1] * np.cos(0.7), flat[:, 1] * np.sin(0.7)])
    got = fields_of(tilted, "-e", "closed", "-t", "natural", fields="x,y,z,dz,ddz,curvature")
    assert np.allclose(got["curvature"], 1.0 / 3.0, rtol=2e-3)


def test_curvature_is_zero_where_the_curve_stands_still():
    got = fields_of(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]), "-t", "linear", "-n", "2",
                    fields="speed,curvature")
    assert got["speed"][0] == 0.0 and got["curvature"][0] == 0.0


# ---------------------------------------------------------------- arc length


def test_s_is_the_cumulative_arc_length_by_scipy_quad_on_scipy_derivatives():
    points = RNG.normal(size=(6, 2))
    tangents = RNG.normal(size=(6, 2))
    got = fields_of(points, "-t", "hermite", "-n", "6", tangents=tangents)
    velocity = CubicHermiteSpline(np.arange(6.0), points, tangents).derivative(1)
    speed = lambda t: float(np.linalg.norm(velocity(t)))  # noqa: E731
    expected = [sum(quad(speed, k, min(k + 1.0, t), epsabs=1e-13, epsrel=1e-13)[0] for k in range(int(np.ceil(t))))
                for t in got["t"]]
    assert np.allclose(got["s"], expected, rtol=1e-11, atol=1e-12)


@pytest.mark.parametrize("kind", ["cardinal", "catmull-rom", "polynomial", "bspline"])
def test_s_at_the_end_is_exactly_the_arc_length_info_reports(kind):
    text = csv_text(WAVE)
    got = columns(run("convert", "-t", kind, "--fields", "s", stdin=text))
    info = json.loads(run("info", "--json", "-t", kind, stdin=text))
    report = info["curves"][0] if isinstance(info, dict) else info[0]
    assert got["s"][-1] == report["arc_length"]


def test_s_with_spacing_steps_by_the_spacing():
    got = fields_of(WAVE, "--spacing", "0.5", fields="segment,u,x,y,s")
    assert np.allclose(got["s"][:-1], 0.5 * np.arange(len(got["s"]) - 1), rtol=0.0, atol=1e-8)


def test_fields_with_tolerance_give_the_same_points_as_without():
    text = csv_text(WAVE)
    plain = columns(run("convert", "--tolerance", "0.01", stdin=text))
    got = columns(run("convert", "--tolerance", "0.01", "--fields", "x,y,segment,u,s", stdin=text))
    assert np.array_equal(got["x"], plain["x"]) and np.array_equal(got["y"], plain["y"])
    assert np.all(np.diff(got["s"]) > 0.0) and got["segment"][-1] == len(WAVE) - 2 and got["u"][-1] == 1.0


# ---------------------------------------------------------------- layouts


def test_fields_curve_x_y_of_several_curves_equal_the_default_output():
    text = csv_text(WAVE) + "\n" + csv_text(WAVE[:4] + 10.0).split("\n", 1)[1]
    assert run("convert", "--fields", "curve,x,y", stdin=text) == run("convert", stdin=text)


def test_each_curve_has_its_own_segment_and_s_in_the_curve_column():
    text = csv_text(WAVE) + "\n" + csv_text(WAVE[:4] + 10.0).split("\n", 1)[1]
    output = parse_output(run("convert", "--fields", "curve,segment,s", "-n", "2", stdin=text).encode(),
                          "<output>", "csv")
    assert [table.label for table in output.curves] == ["0", "1"]
    second = output.curves[1].columns
    assert second["segment"].values[0] == 0.0 and second["s"].values[0] == 0.0
    assert len(second["s"].values) == 3 * 2 + 1


def test_segment_is_written_as_an_integer():
    lines = run("convert", "--fields", "segment,u", "-n", "1", stdin=csv_text(WAVE[:3])).splitlines()
    assert lines == ["segment,u", "0,0.0", "1,0.0", "1,1.0"]


@pytest.mark.parametrize("kind", ["cardinal", "catmull-rom", "polynomial"])
def test_the_output_does_not_depend_on_the_chunk_size(kind):
    text = csv_text(WAVE)
    outputs = {run("convert", "-t", kind, "--fields", ALL, "--chunk-segments", size, stdin=text)
               for size in ("1", "7", "4096")}
    assert len(outputs) == 1


def test_s_does_not_depend_on_the_chunk_size_across_length_blocks():
    points = np.cumsum(RNG.normal(size=(LENGTH_BLOCK + 300, 2)), axis=0)
    text = csv_text(points)
    outputs = {run("convert", "-n", "2", "--fields", "t,s,curvature", "--chunk-segments", size, stdin=text)
               for size in ("7", "3000", "4096")}
    assert len(outputs) == 1


def test_json_has_points_and_one_key_per_other_field():
    output = run("convert", "--to", "json", "--fields", "segment,x,y,speed", "-n", "2", stdin=csv_text(WAVE[:3]))
    curve = json.loads(output)["curves"][0]
    assert list(curve) == ["id", "points", "segment", "speed"]
    assert len(curve["points"]) == len(curve["segment"]) == len(curve["speed"]) == 5
    assert curve["segment"] == [0, 0, 1, 1, 1] and curve["points"][0] == [0.0, 0.0]


def test_json_without_coordinates_has_no_points():
    curve = json.loads(run("convert", "--to", "json", "--fields", "t,s", stdin=csv_text(WAVE[:3])))["curves"][0]
    assert list(curve) == ["id", "t", "s"]


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_diff_reads_outputs_with_fields(tmp_path, fmt):
    expected = tmp_path / f"expected.{fmt}"
    expected.write_text(run("convert", "--to", fmt, "--fields", ALL, stdin=csv_text(WAVE)))
    changed = tmp_path / f"changed.{fmt}"
    changed.write_text(run("convert", "--to", fmt, "--fields", ALL, "--tension", "0.1", stdin=csv_text(WAVE)))
    run("diff", str(expected), str(expected))
    assert "speed" in run("diff", str(expected), str(changed), code=1)


# ---------------------------------------------------------------- errors


@pytest.mark.parametrize("fields", ["x,bogus", "x,x", "", "x,curve", "x,,y"])
def test_bad_field_lists_are_usage_errors(fields):
    assert "--fields" in run("convert", "--fields", fields, stdin=csv_text(WAVE), code=2)


def test_fields_with_svg_output_are_a_usage_error():
    assert "not SVG" in run("convert", "--to", "svg", "--fields", "x,y", stdin=csv_text(WAVE), code=2)


def test_a_coordinate_the_curves_lack_is_a_data_error():
    assert "2 coordinates" in run("convert", "--fields", "x,y,dz", stdin=csv_text(WAVE), code=1)


def test_parse_fields_accepts_coordinates_beyond_three():
    assert parse_fields("x4, dx4,ddx12") == ("x4", "dx4", "ddx12")
