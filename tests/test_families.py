"""Curve families of issue 6: natural, monotone, and --ends zero.

Expected values come from scipy (CubicSpline, PchipInterpolator,
CubicHermiteSpline with tangents derived here) and from d3-shape's own
Bezier formulas, never from spline-cli's output.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.interpolate import CubicHermiteSpline, CubicSpline, PchipInterpolator

from spline_cli.cli.app import cli
from spline_cli.curves.plan import CurveSpec, build, plan, segment_count
from spline_cli.curves.tridiagonal import solve_cyclic, solve_tridiagonal
from spline_cli.model.control import ControlCurve
from spline_cli.pipeline.convert import ConvertOptions, sample_curves
from spline_cli.sampling.uniform import sample, sample_blocks

N = 8  # samples per segment
RNG = np.random.default_rng(6)


def random_points(n: int, dims: int = 2) -> np.ndarray:
    return RNG.normal(size=(n, dims)) * 10.0


def increasing_data(n: int, dims: int = 2) -> np.ndarray:
    x = np.cumsum(RNG.uniform(0.1, 3.0, size=n))
    return np.column_stack([x, RNG.normal(size=(n, dims - 1)) * 5.0])


def curve_of(points: np.ndarray, kind: str, ends: str = "clamped", **options) -> np.ndarray:
    return sample(build(ControlCurve(points), CurveSpec(kind, ends, **options)), N)


def parameters(segments: int) -> np.ndarray:
    """The global t of every sample of the S*N+1 rule at t_i = i."""
    return np.append(np.arange(segments * N) / N, segments)


def run(*args: str, stdin: str | None = None):
    return CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")


def close(actual: np.ndarray, expected: np.ndarray, points: np.ndarray, rtol: float = 1e-12) -> None:
    scale = float(np.max(np.abs(points))) or 1.0
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rtol * scale)


# ---------------------------------------------------------------- tridiagonal solver


def test_tridiagonal_solver_matches_dense_solve():
    n = 300
    lower, upper = RNG.uniform(-1, 1, n), RNG.uniform(-1, 1, n)
    diag = 2.5 + RNG.uniform(0, 2, n)
    rhs = RNG.normal(size=(n, 3))
    dense = np.diag(diag) + np.diag(lower[1:], -1) + np.diag(upper[:-1], 1)
    np.testing.assert_allclose(solve_tridiagonal(lower, diag, upper, rhs), np.linalg.solve(dense, rhs),
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [3, 4, 11])
def test_cyclic_solver_matches_dense_solve(n):
    rhs = RNG.normal(size=(n, 2))
    dense = 4.0 * np.eye(n) + np.roll(np.eye(n), 1, axis=1) + np.roll(np.eye(n), -1, axis=1)
    np.testing.assert_allclose(solve_cyclic(1.0, 4.0, 1.0, rhs), np.linalg.solve(dense, rhs), rtol=1e-12,
                               atol=1e-12)


@pytest.mark.parametrize("n", [3, 4, 11, 200])
def test_cyclic_solver_with_a_row_of_coefficients_each_matches_dense_solve(n):
    # the periodic spline over uneven x: lower + upper = 1 per row, diagonal 2, corners a_0 and c_{n-1}
    lower = RNG.uniform(0.01, 0.99, n)
    upper = 1.0 - lower
    rhs = RNG.normal(size=(n, 2))
    dense = 2.0 * np.eye(n)
    for row in range(n):
        dense[row, (row - 1) % n] += lower[row]
        dense[row, (row + 1) % n] += upper[row]
    np.testing.assert_allclose(solve_cyclic(lower, 2.0, upper, rhs), np.linalg.solve(dense, rhs), rtol=1e-12,
                               atol=1e-12)


def test_elimination_sweeps_give_the_floats_of_the_row_by_row_recurrence():
    # Uneven rows (every one different) take whole-array sweeps instead of a Python loop per row.
    from spline_cli.curves.tridiagonal import ROW_RUNS, elimination

    n = 5000
    lower, upper = RNG.uniform(0.0, 1.0, n), RNG.uniform(0.0, 1.0, n)
    diag = 2.0 + RNG.uniform(0.0, 1.0, n)
    lower[0] = upper[-1] = 0.0
    pivots, ratios = elimination(lower, diag, upper)
    assert n > ROW_RUNS
    previous = 0.0
    for row in range(n):  # the Thomas algorithm, as written in the textbooks
        pivot = 1.0 / (diag[row] - lower[row] * previous)
        previous = upper[row] * pivot
        assert (pivots[row], ratios[row]) == (pivot, previous), row


# ---------------------------------------------------------------- natural


@pytest.mark.parametrize("ends", ["open", "double", "clamped"])
@pytest.mark.parametrize("n", [2, 3, 5, 40])
def test_natural_matches_scipy_natural_cubic_spline(ends, n):
    points = random_points(n)
    expected = CubicSpline(np.arange(n), points, bc_type="natural")(parameters(n - 1))
    close(curve_of(points, "natural", ends), expected, points)


@pytest.mark.parametrize("n", [3, 4, 7, 40])
def test_natural_closed_matches_scipy_periodic_cubic_spline(n):
    points = random_points(n)
    loop = np.concatenate([points, points[:1]])
    expected = CubicSpline(np.arange(n + 1), loop, bc_type="periodic")(parameters(n))
    close(curve_of(points, "natural", "closed"), expected, points)


@pytest.mark.parametrize("n", [2, 3, 9])
def test_natural_zero_ends_match_scipy_clamped_cubic_spline(n):
    points = random_points(n, 3)
    expected = CubicSpline(np.arange(n), points, bc_type="clamped")(parameters(n - 1))
    close(curve_of(points, "natural", "zero"), expected, points)


def test_natural_is_c2_with_zero_second_derivative_at_the_ends():
    points = random_points(12)
    curve = build(ControlCurve(points), CurveSpec("natural", "clamped"))
    joints = np.arange(1, curve.segment_count)
    for order in (0, 1, 2):
        left = curve.evaluate(joints - 1, np.ones(joints.size), order)
        right = curve.evaluate(joints, np.zeros(joints.size), order)
        close(left, right, points, 1e-12)
    ends = curve.evaluate(np.array([0, curve.segment_count - 1]), np.array([0.0, 1.0]), 2)
    close(ends, np.zeros_like(ends), points, 1e-12)


@pytest.mark.parametrize(("ends", "segments"), [("open", 9), ("double", 9), ("clamped", 9), ("zero", 9),
                                                ("closed", 10)])
def test_natural_segment_count(ends, segments):
    assert segment_count("natural", ends, 10) == segments
    assert build(ControlCurve(random_points(10)), CurveSpec("natural", ends)).segment_count == segments


def test_natural_passes_through_every_point_exactly():
    points = random_points(25)
    samples = curve_of(points, "natural")
    assert np.array_equal(samples[::N], points)


def test_natural_chunked_sampling_is_byte_identical():
    points = random_points(50)
    curve_plan = plan(ControlCurve(points), CurveSpec("natural", "closed"))
    whole = np.concatenate(list(sample_blocks(curve_plan, N, 10_000)))
    for chunk in (1, 7, 49):
        assert np.concatenate(list(sample_blocks(curve_plan, N, chunk))).tobytes() == whole.tobytes()


def test_natural_solves_a_large_curve_in_vectorised_time():
    points = np.cumsum(RNG.normal(size=(200_000, 2)), axis=0)
    start = time.perf_counter()
    curve = build(ControlCurve(points), CurveSpec("natural", "clamped"))
    elapsed = time.perf_counter() - start
    assert elapsed < 5.0
    check = np.arange(0, 200_000 - 1, 997)
    expected = CubicSpline(np.arange(200_000), points, bc_type="natural")(check + 0.5)
    close(curve.evaluate(check, np.full(check.size, 0.5)), expected, points, 1e-11)


def test_natural_closed_with_too_few_points_is_a_data_error():
    result = run("convert", "-t", "natural", "-e", "closed", stdin="0 0\n1 1\n")
    assert result.exit_code == 1
    assert "at least 3 points" in result.output


# ---------------------------------------------------------------- monotone


@pytest.mark.parametrize("n", [2, 3, 4, 30])
@pytest.mark.parametrize("ends", ["open", "double", "clamped"])
def test_monotone_matches_scipy_pchip(n, ends):
    data = increasing_data(n, 3)
    samples = curve_of(data, "monotone", ends)
    x = data[:, 0]
    steps = np.append((np.arange((n - 1) * N) % N) / N, 1.0)
    segment = np.append(np.arange((n - 1) * N) // N, n - 2)
    expected_x = x[segment] + (x[segment + 1] - x[segment]) * steps
    close(samples[:, 0], expected_x, data)
    close(samples[:, 1:], PchipInterpolator(x, data[:, 1:])(samples[:, 0]), data, 1e-11)


def test_monotone_does_not_overshoot_step_data():
    data = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [4, 1], [5, 1], [6, 3], [9, 3.5]], dtype=float)
    samples = curve_of(data, "monotone")
    assert np.all(np.diff(samples[:, 0]) > 0)
    assert np.all(np.diff(samples[:, 1]) >= 0)  # monotone data, monotone curve
    assert samples[:, 1].min() == 0.0 and samples[:, 1].max() == 3.5
    assert np.all(samples[: 2 * N + 1, 1] == 0.0)  # flat data stays flat


def test_monotone_zero_ends_match_hermite_with_flat_ends():
    data = increasing_data(7)
    x, y = data[:, 0], data[:, 1]
    slopes = PchipInterpolator(x, y).derivative()(x)
    slopes[[0, -1]] = 0.0
    samples = curve_of(data, "monotone", "zero")
    close(samples[:, 1], CubicHermiteSpline(x, y, slopes)(samples[:, 0]), data, 1e-11)


def test_monotone_breaks_are_the_x_values():
    data = increasing_data(6)
    curve = build(ControlCurve(data), CurveSpec("monotone"))
    np.testing.assert_allclose(curve.breaks, data[:, 0] - data[0, 0], rtol=1e-14)


@pytest.mark.parametrize("rows", ["0 0\n1 1\n1 2\n3 0\n", "0 0\n2 1\n1 2\n"])
def test_monotone_with_x_not_increasing_is_a_data_error(rows):
    result = run("convert", "-t", "monotone", stdin=rows)
    assert result.exit_code == 1
    assert "strictly increasing x" in result.output
    assert "Traceback" not in result.output


def test_monotone_closed_is_a_data_error():
    result = run("convert", "-t", "monotone", "-e", "closed", stdin="0 0\n1 1\n2 0\n")
    assert result.exit_code == 1
    assert "monotone cannot be closed" in result.output


# ---------------------------------------------------------------- --ends zero


def hermite_reference(points: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    n = points.shape[0]
    return CubicHermiteSpline(np.arange(n), points, tangents)(parameters(n - 1))


@pytest.mark.parametrize("tension", [0.0, 0.5, -0.5])
@pytest.mark.parametrize("n", [2, 3, 6])
def test_cardinal_zero_ends_match_hermite_with_zero_end_tangents(tension, n):
    points = random_points(n)
    s = (1.0 - tension) / 2.0
    tangents = np.zeros_like(points)
    tangents[1:-1] = s * (points[2:] - points[:-2])
    close(curve_of(points, "cardinal", "zero", tension=tension), hermite_reference(points, tangents), points)


def d3_catmull_rom(points: np.ndarray, alpha: float) -> list[np.ndarray]:
    """The cubic Bezier control points d3-shape's curveCatmullRom draws
    (catmullRom.js, point() and lineEnd()), one (4, 2) array per segment."""
    epsilon = 1e-12
    beziers = []
    count = len(points)
    for k in range(count - 1):
        p0 = points[k - 1] if k > 0 else None
        p1, p2 = points[k], points[k + 1]
        p3 = points[k + 2] if k + 2 < count else None
        l12 = np.linalg.norm(p2 - p1) ** alpha
        c1, c2 = p1.copy(), p2.copy()
        if p0 is not None and (l01 := np.linalg.norm(p1 - p0) ** alpha) > epsilon:
            a = 2 * l01**2 + 3 * l01 * l12 + l12**2
            c1 = (p1 * a - p0 * l12**2 + p2 * l01**2) / (3 * l01 * (l01 + l12))
        if p3 is not None and (l23 := np.linalg.norm(p3 - p2) ** alpha) > epsilon:
            b = 2 * l23**2 + 3 * l23 * l12 + l12**2
            c2 = (p2 * b + p1 * l23**2 - p3 * l12**2) / (3 * l23 * (l23 + l12))
        beziers.append(np.array([p1, c1, c2, p2]))
    return beziers


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("n", [2, 3, 7])
def test_catmull_rom_zero_ends_match_d3_curve_catmull_rom(alpha, n):
    points = random_points(n)
    u = (np.arange(N) / N)[:, None]
    bernstein = [(1 - u) ** 3, 3 * u * (1 - u) ** 2, 3 * u**2 * (1 - u), u**3]
    rows = [sum(weight * control for weight, control in zip(bernstein, bezier, strict=True))
            for bezier in d3_catmull_rom(points, alpha)]
    expected = np.concatenate([*rows, points[-1:]])
    close(curve_of(points, "catmull-rom", "zero", alpha=alpha), expected, points, 1e-11)


@pytest.mark.parametrize("kind", ["cardinal", "catmull-rom"])
def test_zero_ends_have_zero_end_tangents(kind):
    # many point sets of their own seed: catmull-rom's start tangent missed 0
    # by an ulp on about one in six (d12 * (p / d12) rounds)
    rng = np.random.default_rng(290)
    for _ in range(200):
        points = rng.normal(size=(5, 2)) * 10.0
        curve = build(ControlCurve(points), CurveSpec(kind, "zero"))
        tangents = curve.evaluate(np.array([0, curve.segment_count - 1]), np.array([0.0, 1.0]), 1)
        assert np.all(tangents[0] == 0.0), points  # the start tangent is a coefficient
        close(tangents[1], np.zeros(2), points, 1e-14)  # 3a + 2b + c rounds
        assert curve.segment_count == 4


@pytest.mark.parametrize("kind", ["hermite", "bspline", "linear", "polynomial"])
def test_zero_ends_for_other_types_are_a_data_error(kind):
    result = run("convert", "-t", kind, "-e", "zero", stdin="0 0 1 0\n1 1 1 0\n2 0 1 0\n3 1 1 0\n")
    assert result.exit_code == 1
    assert "--ends zero" in result.output and kind in result.output


# ---------------------------------------------------------------- options


def test_json_curve_may_ask_for_the_new_types_and_ends():
    document = {"curves": [{"points": [[0, 0], [1, 2], [2, 1], [3, 3]], "type": "natural", "ends": "closed"},
                           {"points": [[0, 0], [1, 2], [2, 1]], "type": "monotone", "ends": "zero"}]}
    result = run("convert", "--from", "json", "--to", "json", "-n", "2", stdin=json.dumps(document))
    assert result.exit_code == 0, result.output
    curves = json.loads(result.output)["curves"]
    assert [len(curve["points"]) for curve in curves] == [4 * 2 + 1, 2 * 2 + 1]


def test_pipeline_samples_natural_like_the_builder():
    points = random_points(6)
    sampled = sample_curves([ControlCurve(points, options={"type": "natural"})], ConvertOptions())
    assert np.array_equal(sampled[0].points, sample(build(ControlCurve(points), CurveSpec("natural")), 16))
