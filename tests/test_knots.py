"""Curves over x (issue 11: ``--knots x``; docs/reference.md sections 2, 3 and 11).

The expectations are the mathematics of docs/reference.md computed here: the non-uniform cardinal
slope (1 - t)(y_{k+1} - y_{k-1}) / (x_{k+1} - x_{k-1}) and its end policies, Richardson finite
differences of the curve, the given hermite slopes dy/dx, the uniform curves at unit steps, and
t = x.  scipy's CubicSpline, PchipInterpolator and CubicHermiteSpline comparisons are in
tests/test_reference_scipy.py.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import spline_cli
from spline_cli.analysis.diff import parse_output
from spline_cli.cli.app import cli
from spline_cli.curves.plan import CurveSpec, build
from spline_cli.model.control import ControlCurve
from spline_cli.sampling.uniform import sample

N = 8
TENSIONS = [-0.5, 0.0, 0.5, 1.0]


def series(seed: int, n: int = 8, dims: int = 2) -> np.ndarray:
    """Points with strictly increasing, uneven x (gaps 0.05 .. 6) and values around 0."""
    rng = np.random.default_rng(seed)
    x = 100.0 + np.concatenate([[0.0], np.cumsum(rng.uniform(0.05, 6.0, size=n - 1))])
    return np.column_stack([x, rng.normal(scale=3.0, size=(n, dims - 1))])


def periodic(points: np.ndarray) -> np.ndarray:
    """The same series with its last point repeating the first one's y (one period)."""
    points = points.copy()
    points[-1, 1:] = points[0, 1:]
    return points


def over_x(points, kind, ends="clamped", tension=0.0, tangents=None):
    return build(ControlCurve(np.asarray(points, dtype=float), tangents), CurveSpec(kind, ends, tension, knots="x"))


def run(*args: str, stdin: str | None = None, code: int = 0):
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result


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


def joint_slopes(curve) -> tuple[np.ndarray, np.ndarray]:
    """dP/dt at the end of each segment but the last and at the start of the next: (joints, dims) twice."""
    left = np.arange(curve.segment_count - 1)
    before = curve.derivative(left, np.ones(left.size), 1)
    after = curve.derivative(left + 1, np.zeros(left.size), 1)
    return before, after


def cardinal_slope(points: np.ndarray, k: int, tension: float) -> np.ndarray:
    """docs/reference.md section 2: m_k = (1 - t)(y_{k+1} - y_{k-1}) / (x_{k+1} - x_{k-1})."""
    return (1.0 - tension) * (points[k + 1, 1:] - points[k - 1, 1:]) / (points[k + 1, 0] - points[k - 1, 0])


def richardson_slope(spline, x: float, step: float, side: int) -> np.ndarray:
    """dy/dx at x from one side (+1 right, -1 left), from one-sided difference quotients of the curve
    evaluated at t = x + side * h (t is x).  On a cubic piece the quotient is a quadratic in h,
    D(h) = y' + y'' h / 2 + y''' h^2 / 6, so two rounds of Richardson's extrapolation over h = step,
    step / 2 and step / 4 give y' exactly, but for rounding.  ``step`` is a power of two (x + h exact)."""

    def quotient(h):
        return (spline.evaluate(x + side * h)[1:] - spline.evaluate(x)[1:]) / (side * h)

    once = [2.0 * quotient(h / 2.0) - quotient(h) for h in (step, step / 2.0)]  # y' - y''' h^2 / 12 each
    return (4.0 * once[1] - once[0]) / 3.0


# ---------------------------------------------------------------- cardinal over x


@pytest.mark.parametrize("tension", TENSIONS)
@pytest.mark.parametrize("ends", ["open", "double", "clamped", "zero", "closed"])
def test_cardinal_over_x_passes_through_every_point(ends, tension):
    points = series(1) if ends != "closed" else periodic(series(1))
    samples = sample(over_x(points, "cardinal", ends, tension), N)
    through = points[1:-1] if ends == "open" else points  # closed over x: n - 1 segments, no extra one
    np.testing.assert_array_equal(samples[::N], through)


@pytest.mark.parametrize("tension", TENSIONS)
@pytest.mark.parametrize("ends", ["open", "double", "clamped", "zero", "closed"])
def test_cardinal_over_x_is_c1_in_x(ends, tension):
    points = series(2, dims=3) if ends != "closed" else periodic(series(2, dims=3))
    curve = over_x(points, "cardinal", ends, tension)
    before, after = joint_slopes(curve)
    assert np.all(before[:, 0] == 1.0) and np.all(after[:, 0] == 1.0)  # dx/dt = 1: dy/dt is dy/dx
    scale = max(1.0, float(np.abs(before).max()))
    np.testing.assert_allclose(before, after, rtol=0, atol=1e-12 * scale)


def test_cardinal_over_x_is_not_c1_in_the_local_parameter():
    # The C1 check above must be able to fail: per unit of u the tangents are h_{k-1} m_k and h_k m_k.
    curve = over_x(series(2), "cardinal")
    left = np.arange(curve.segment_count - 1)
    before = curve.evaluate(left, np.ones(left.size), 1)
    after = curve.evaluate(left + 1, np.zeros(left.size), 1)
    assert np.abs(before - after).max() > 1e-3


@pytest.mark.parametrize("tension", TENSIONS)
def test_cardinal_over_x_slopes_are_the_non_uniform_formula(tension):
    points = series(3)
    curve = over_x(points, "cardinal", "clamped", tension)
    _, after = joint_slopes(curve)  # at knots 1 .. n-2
    expected = np.array([cardinal_slope(points, k, tension) for k in range(1, len(points) - 1)])
    np.testing.assert_allclose(after[:, 1:], expected, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("tension", [-0.5, 0.0, 0.5])
def test_cardinal_over_x_slopes_agree_with_finite_differences_of_the_curve(tension):
    points = series(4)
    spline = spline_cli.build(points, type="cardinal", tension=tension, knots="x")
    for k in range(1, len(points) - 1):
        expected = cardinal_slope(points, k, tension)
        gap = min(points[k, 0] - points[k - 1, 0], points[k + 1, 0] - points[k, 0])
        step = 2.0 ** np.floor(np.log2(0.1 * gap))
        for side in (-1, 1):  # both segments meeting at x_k
            np.testing.assert_allclose(richardson_slope(spline, points[k, 0], step, side), expected,
                                       rtol=1e-10, atol=1e-11)


@pytest.mark.parametrize("tension", TENSIONS)
@pytest.mark.parametrize("ends", ["double", "clamped", "zero"])
def test_cardinal_over_x_end_slopes_follow_the_end_policy(ends, tension):
    # docs/reference.md section 3: the phantom point sits one knot interval beyond the end,
    # x_{-1} = 2 x_0 - x_1, with y_{-1} = y_0 (double, clamped) or y_1 (zero), so
    # m_0 = (1 - t)(y_1 - y_{-1}) / (x_1 - x_{-1}): s times the end secant, or 0.
    points = series(5)
    curve = over_x(points, "cardinal", ends, tension)
    last = curve.segment_count - 1
    start = curve.derivative(np.array([0]), np.array([0.0]), 1)[0]
    end = curve.derivative(np.array([last]), np.array([1.0]), 1)[0]
    s = (1.0 - tension) / 2.0
    first_secant = (points[1, 1:] - points[0, 1:]) / (points[1, 0] - points[0, 0])
    last_secant = (points[-1, 1:] - points[-2, 1:]) / (points[-1, 0] - points[-2, 0])
    factor = 0.0 if ends == "zero" else s
    np.testing.assert_allclose(start, [1.0, *(factor * first_secant)], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(end, [1.0, *(factor * last_secant)], rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("tension", [0.0, 0.5])
def test_cardinal_over_x_closed_is_periodic(tension):
    points = periodic(series(6))
    curve = over_x(points, "cardinal", "closed", tension)
    assert curve.segment_count == len(points) - 1 and not curve.closed
    last = curve.segment_count - 1
    start = curve.derivative(np.array([0]), np.array([0.0]), 1)[0]
    end = curve.derivative(np.array([last]), np.array([1.0]), 1)[0]
    period = points[-1, 0] - points[0, 0]
    # the neighbours of x_0 are x_1 and x_{n-2} one period earlier
    expected = (1.0 - tension) * (points[1, 1:] - points[-2, 1:]) / (points[1, 0] - (points[-2, 0] - period))
    np.testing.assert_allclose(start[1:], expected, rtol=1e-12)
    np.testing.assert_allclose(end, start, rtol=1e-12)
    np.testing.assert_array_equal(sample(curve, N)[-1], points[-1])


@pytest.mark.parametrize("n", [4, 9])
def test_cardinal_over_x_at_unit_steps_is_the_uniform_curve(n):
    # x = 3, 4, 5, ...: the knots at x are the uniform knots (shifted), so the curve is the uniform one.
    points = np.column_stack([3.0 + np.arange(n), np.random.default_rng(n).normal(scale=4.0, size=(n, 2))])
    uniform = sample(build(ControlCurve(points), CurveSpec("cardinal", "open")), N)
    np.testing.assert_allclose(sample(over_x(points, "cardinal", "open"), N), uniform, rtol=0,
                               atol=1e-15 * np.abs(points).max())


@pytest.mark.parametrize("tension", TENSIONS)
@pytest.mark.parametrize("ends", ["open", "double", "clamped", "zero"])
def test_cardinal_over_x_at_unit_steps_has_the_uniform_y(ends, tension):
    # For any tension and end policy y(u) is the uniform one; x(u) is not where the uniform x
    # tangent s (x_{k+1} - x_{k-1}) is not 1 (tension != 0, and the uniform end tangents).
    n = 7
    points = np.column_stack([-2.0 + np.arange(n), np.random.default_rng(7).normal(scale=4.0, size=(n, 2))])
    uniform = sample(build(ControlCurve(points), CurveSpec("cardinal", ends, tension)), N)
    got = sample(over_x(points, "cardinal", ends, tension), N)
    np.testing.assert_allclose(got[:, 1:], uniform[:, 1:], rtol=0, atol=1e-15 * np.abs(points).max())


# ---------------------------------------------------------------- hermite over x


def uneven_tangents(seed: int, n: int, dims: int = 2) -> np.ndarray:
    """Tangents (dx, dy, ...) of any length and either sense of dx (never 0)."""
    rng = np.random.default_rng(seed)
    dx = rng.uniform(0.2, 5.0, size=n) * rng.choice([-1.0, 1.0], size=n)
    return np.column_stack([dx, rng.normal(scale=4.0, size=(n, dims - 1))])


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("ends", ["open", "double", "clamped"])
def test_hermite_over_x_reproduces_the_slopes_at_the_knots(ends, dims):
    points, tangents = series(8, dims=dims), uneven_tangents(9, 8, dims)
    curve = over_x(points, "hermite", ends, tangents=tangents)
    count = curve.segment_count
    slopes = tangents / tangents[:, :1]  # docs/reference.md section 2: only dy/dx of a tangent counts
    starts = curve.derivative(np.arange(count), np.zeros(count), 1)
    ends_ = curve.derivative(np.arange(count), np.ones(count), 1)
    np.testing.assert_allclose(starts, slopes[:-1], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(ends_, slopes[1:], rtol=1e-13, atol=1e-13)
    np.testing.assert_array_equal(sample(curve, N)[::N], points)


def test_hermite_over_x_reads_only_the_slope_of_a_tangent():
    points, tangents = series(10), uneven_tangents(11, 8)
    scaled = tangents * np.random.default_rng(12).uniform(-4.0, 4.0, size=(8, 1))  # other lengths and senses
    np.testing.assert_allclose(sample(over_x(points, "hermite", tangents=scaled), N),
                               sample(over_x(points, "hermite", tangents=tangents), N), rtol=1e-14, atol=1e-13)


def test_hermite_over_x_with_a_vertical_tangent_is_a_data_error():
    points, tangents = series(13, 4), uneven_tangents(14, 4)
    tangents[2, 0] = 0.0
    result = run("convert", "-t", "hermite", "--knots", "x", stdin=csv_text(points, tangents), code=1)
    assert result.output.startswith("spline-cli: error: <stdin>:4: hermite with --knots x reads a tangent")
    assert "dx = 0" in result.output and len(result.output.splitlines()) == 1


# ---------------------------------------------------------------- linear over x


def test_linear_over_x_is_the_same_polyline_with_t_equal_to_x():
    points = series(15, dims=3)
    curve = over_x(points, "linear")
    np.testing.assert_array_equal(sample(curve, N), sample(build(ControlCurve(points), CurveSpec("linear")), N))
    np.testing.assert_array_equal(curve.breaks, points[:, 0])
    count = curve.segment_count
    slopes = curve.derivative(np.arange(count), np.full(count, 0.5), 1)
    secants = np.diff(points, axis=0) / np.diff(points[:, 0])[:, None]
    np.testing.assert_allclose(slopes, secants, rtol=1e-14)


# ---------------------------------------------------------------- t = x, fields, streaming


@pytest.mark.parametrize("kind", ["natural", "cardinal", "hermite", "linear"])
def test_fields_t_is_x_and_dx_is_one(kind):
    points = series(16, 12)
    tangents = uneven_tangents(17, 12) if kind == "hermite" else None
    got = columns(run("convert", "-t", kind, "--knots", "x", "-n", "5", "--fields", "segment,u,t,x,y,dx,dy,ddx",
                      stdin=csv_text(points, tangents)).stdout)
    np.testing.assert_array_equal(got["t"], got["x"])  # the very same floats
    assert np.all(got["dx"] == 1.0) and np.all(got["ddx"] == 0.0)
    knot = got["u"] == 0.0
    np.testing.assert_array_equal(got["t"][knot], points[got["segment"][knot].astype(int), 0])


def test_monotone_over_x_has_t_equal_to_x_and_uniform_knots_t_from_zero():
    points = series(18, 10)
    over = columns(run("convert", "-t", "monotone", "--knots", "x", "--fields", "u,t,x", stdin=csv_text(points)).stdout)
    plain = columns(run("convert", "-t", "monotone", "--fields", "u,t,x", stdin=csv_text(points)).stdout)
    np.testing.assert_array_equal(over["x"], plain["x"])  # the same curve
    np.testing.assert_array_equal(over["t"][over["u"] == 0.0], points[:-1, 0])
    np.testing.assert_allclose(over["t"], over["x"], rtol=1e-15)
    np.testing.assert_allclose(plain["t"], plain["x"] - points[0, 0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind, ends", [("cardinal", "closed"), ("cardinal", "zero"), ("natural", "clamped"),
                                        ("monotone", "clamped"), ("hermite", "clamped")])
@pytest.mark.parametrize("sampling", [["-n", "3"], ["--spacing", "0.7"], ["--tolerance", "0.01"]])
def test_output_over_x_does_not_depend_on_the_chunks(kind, ends, sampling):
    points = series(19, 40)
    if ends == "closed":
        points = periodic(points)
    tangents = uneven_tangents(20, 40) if kind == "hermite" else None
    args = ["convert", "-t", kind, "-e", ends, "--knots", "x", *sampling, "--fields", "segment,u,t,x,y,dy,ddy,s"]
    whole = run(*args, stdin=csv_text(points, tangents)).stdout
    chunked = run(*args, "--chunk-segments", "3", stdin=csv_text(points, tangents)).stdout
    assert whole == chunked
    got = columns(whole)
    np.testing.assert_array_equal(got["t"][got["u"] == 0.0], points[got["segment"][got["u"] == 0.0].astype(int), 0])


def test_spacing_over_x_samples_lie_on_the_curve_with_t_equal_to_x():
    from scipy.interpolate import CubicSpline

    points = series(21, 10)
    got = columns(run("convert", "-t", "natural", "--knots", "x", "--spacing", "0.5", "--fields", "t,x,y,s",
                      stdin=csv_text(points)).stdout)
    np.testing.assert_array_equal(got["t"], got["x"])
    reference = CubicSpline(points[:, 0], points[:, 1], bc_type="natural")
    np.testing.assert_allclose(got["y"], reference(got["x"]), rtol=0, atol=1e-9)
    steps = np.diff(got["s"])
    np.testing.assert_allclose(steps[:-1], 0.5, rtol=1e-6)


# ---------------------------------------------------------------- errors


def test_x_not_increasing_is_a_data_error_naming_the_line_of_the_point():
    text = "x y\n0 1\n# a comment\n1 3\n\n"  # a blank line ends the curve; the next one starts at line 6
    text += "5 0\n6 1\n# here\n7 2 # note\n7 3\n"
    result = run("convert", "-t", "natural", "--knots", "x", stdin=text, code=1)
    assert result.output == ("spline-cli: error: <stdin>:10: curve 1: natural with --knots x needs strictly increasing"
                             " x (the first coordinate): point 3 has x = 7.0, not greater than point 2's x = 7.0\n")


@pytest.mark.parametrize("kind", ["catmull-rom", "bspline", "polynomial"])
def test_types_without_knots_to_place_refuse_knots_x(kind):
    result = run("convert", "-t", kind, "--knots", "x", stdin=csv_text(series(22)), code=1)
    assert result.output.startswith("spline-cli: error: <stdin>:2: --knots x (knots at the first coordinate)"
                                    " applies to hermite, cardinal, linear, natural, monotone, not " + kind)
    assert len(result.output.splitlines()) == 1


@pytest.mark.parametrize("kind", ["hermite", "linear"])
def test_closed_over_x_is_refused_where_nothing_is_periodic(kind):
    points = periodic(series(23, 5))
    tangents = uneven_tangents(24, 5) if kind == "hermite" else None
    result = run("convert", "-t", kind, "-e", "closed", "--knots", "x", stdin=csv_text(points, tangents), code=1)
    assert "cannot be closed: a curve y(x) does not loop back" in result.output


@pytest.mark.parametrize("kind", ["natural", "cardinal"])
def test_closed_over_x_needs_the_last_point_to_repeat_the_first_y(kind):
    points = series(25, 5)
    result = run("convert", "-t", kind, "-e", "closed", "--knots", "x", stdin=csv_text(points), code=1)
    assert result.output.startswith(f"spline-cli: error: <stdin>:6: {kind} with --knots x --ends closed is periodic"
                                    " in x: the last point must repeat the first point's y one period later")
    run("convert", "-t", kind, "-e", "closed", "--knots", "x", stdin=csv_text(periodic(points)))


def test_an_unknown_knots_value_is_a_usage_error():
    result = run("convert", "--knots", "chordal", stdin=csv_text(series(26)), code=2)
    assert "Invalid value for '--knots'" in result.output


def test_too_few_points_over_x_is_a_data_error():
    result = run("convert", "-t", "cardinal", "-e", "open", "--knots", "x", stdin="0 0\n1 1\n2 0\n", code=1)
    assert "cardinal with --ends open --knots x needs at least 4 points, got 3" in result.output


# ---------------------------------------------------------------- JSON, info, the Python API


def test_a_json_curve_may_ask_for_knots_x_and_the_command_line_wins():
    points = series(27, 6)
    document = json.dumps({"curves": [{"id": "over", "knots": "x", "type": "natural", "points": points.tolist()},
                                      {"id": "plain", "type": "natural", "points": points.tolist()}]})
    got = run("convert", "--to", "json", "--fields", "t,x,y", stdin=document).stdout
    over, plain = columns(got, "json", 0), columns(got, "json", 1)
    np.testing.assert_array_equal(over["t"], over["x"])
    assert plain["t"][-1] == len(points) - 1  # uniform knots: t = 0 .. S
    explicit = run("convert", "--knots", "uniform", "--to", "json", "--fields", "t,x,y", stdin=document).stdout
    assert columns(explicit, "json", 0)["t"][-1] == len(points) - 1
    bad = json.dumps({"curves": [{"knots": "y", "points": points.tolist()}]})
    result = run("convert", stdin=bad, code=1)
    assert "knots: unknown knots 'y' (one of uniform, x)" in result.output


def test_info_over_x_measures_continuity_in_x_at_the_x_of_the_joints():
    points = series(28, 7)
    report = json.loads(run("info", "-t", "natural", "--knots", "x", "--json", stdin=csv_text(points)).stdout)
    [curve] = report["curves"]
    assert curve["knots"] == "x" and curve["continuity"]["lowest"] == 2
    assert [joint["t"] for joint in curve["continuity"]["joints"]] == points[1:-1, 0].tolist()
    cardinal = json.loads(run("info", "-t", "cardinal", "--knots", "x", "--json", stdin=csv_text(points)).stdout)
    assert cardinal["curves"][0]["continuity"]["lowest"] == 1
    text = run("info", "-t", "natural", "--knots", "x", stdin=csv_text(points)).stdout
    assert "type            natural, over x (--knots x: t is x)" in text
    assert "knots" not in json.loads(run("info", "-t", "natural", "--json", stdin=csv_text(points)).stdout)["curves"][0]


def test_the_python_api_builds_over_x_as_the_command_line_does():
    points = series(29, 9)
    spline = spline_cli.build(points, type="cardinal", tension=0.25, knots="x")
    assert spline.knots == "x" and repr(spline).startswith("Spline(type='cardinal', ends='clamped', knots='x'")
    rows = columns(run("convert", "-t", "cardinal", "--tension", "0.25", "--knots", "x", "-n", "6",
                       stdin=csv_text(points)).stdout)
    np.testing.assert_array_equal(spline.sample(6), np.column_stack([rows["x"], rows["y"]]))
    np.testing.assert_array_equal(spline.breaks, points[:, 0])
    middle = (points[3, 0] + points[4, 0]) / 2.0
    assert spline.evaluate(middle)[0] == middle and spline.derivative(middle)[0] == 1.0
    [curve] = spline_cli.read(json.dumps({"knots": "x", "points": points.tolist()}).encode())
    assert curve.build().knots == "x" and curve.build(knots="uniform").knots == "uniform"
    with pytest.raises(spline_cli.DataError, match="applies to hermite, cardinal"):
        spline_cli.build(points, type="bspline", knots="x")


# ---------------------------------------------------------------- points on disk, checks in blocks


@pytest.mark.parametrize("kind, ends", [("cardinal", "closed"), ("cardinal", "double"), ("hermite", "open"),
                                        ("linear", "clamped"), ("natural", "closed"), ("monotone", "zero")])
def test_points_spilled_to_disk_give_the_same_curve_over_x(kind, ends):
    from spline_cli.readers.store import PointStore

    points = series(30, 50) if ends != "closed" else periodic(series(30, 50))
    tangents = uneven_tangents(31, 50) if kind == "hermite" else None
    stores = []
    for rows in (points, tangents):
        store = None
        if rows is not None:
            store = PointStore(2, spill_rows=8)
            for first in range(0, 50, 7):
                store.append(rows[first : first + 7])
            assert store.spilled
        stores.append(store)
    spec = CurveSpec(kind, ends, knots="x")
    from_disk = sample(build(ControlCurve(stores[0], stores[1]), spec), N)
    np.testing.assert_array_equal(from_disk, sample(build(ControlCurve(points, tangents), spec), N))


@pytest.mark.parametrize("bad", [3, 4, 5, 9])
def test_x_is_checked_across_the_blocks_it_is_read_in(monkeypatch, bad):
    from spline_cli.curves import over_x

    monkeypatch.setattr(over_x, "CHECK_ROWS", 4)
    points = series(32, 12)
    points[bad, 0] = points[bad - 1, 0]  # point `bad` does not move on in x
    with pytest.raises(spline_cli.DataError, match=f"point {bad} has x = "):
        over_x.check_increasing_x(ControlCurve(points), "cardinal with --knots x")
    over_x.check_increasing_x(ControlCurve(series(32, 12)), "cardinal with --knots x")


def test_info_over_x_does_not_depend_on_the_chunks():
    import io

    from spline_cli.analysis.info import inspect_curves, write_json
    from spline_cli.pipeline.convert import ConvertOptions

    control = ControlCurve(series(33, 60))
    reports = []
    for chunk in (4096, 7):
        options = ConvertOptions(settings={"type": "cardinal", "ends": "zero", "tension": 0.0, "alpha": 0.5,
                                           "knots": "x", "samples": 16})
        stream = io.BytesIO()
        write_json(stream, inspect_curves([control], options, chunk_segments=chunk))
        reports.append(stream.getvalue())
    assert reports[0] == reports[1]
    joints = json.loads(reports[0])["curves"][0]["continuity"]["joints"]
    assert [joint["t"] for joint in joints] == control.points[1:-1, 0].tolist()
