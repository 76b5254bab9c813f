"""Sampling beyond equal parameter steps (issue 6): --spacing and --tolerance.

Arc lengths are checked with closed forms and with scipy.integrate.quad on
|P'(u)|, distances to the polyline with a dense evaluation of the pieces:
independent of spline-cli's own quadrature and probing.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.integrate import quad

from spline_cli.cli.app import cli
from spline_cli.curves.plan import CurveSpec, build
from spline_cli.model.control import ControlCurve
from spline_cli.readers.table import parse_csv
from spline_cli.sampling.spacing import by_spacing, spacing_parameters
from spline_cli.sampling.tolerance import by_tolerance
from spline_cli.sampling.uniform import sample

RNG = np.random.default_rng(60)
WAVE = np.column_stack([np.arange(8.0), np.sin(np.arange(8.0)) * 3.0])
KINDS = [("cardinal", "clamped"), ("catmull-rom", "closed"), ("bspline", "clamped"), ("polynomial", "open"),
         ("linear", "open"), ("natural", "closed"), ("monotone", "clamped"), ("cardinal", "zero")]


def built(kind: str, ends: str, points: np.ndarray = WAVE):
    return build(ControlCurve(points), CurveSpec(kind, ends))


def run(*args: str, stdin: str | None = None):
    return CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")


def speed(curve, segment: int):
    return lambda u: float(np.linalg.norm(curve.evaluate(np.array([segment]), np.array([u]), 1)[0]))


def arc_between(curve, start: tuple[int, float], stop: tuple[int, float]) -> float:
    """Arc length from (segment, u) to (segment, u) by scipy's adaptive quadrature."""
    total = 0.0
    for segment in range(start[0], stop[0] + 1):
        low = start[1] if segment == start[0] else 0.0
        high = stop[1] if segment == stop[0] else 1.0
        if high > low:
            total += quad(speed(curve, segment), low, high, epsabs=1e-13, epsrel=1e-13, limit=200)[0]
    return total


# ---------------------------------------------------------------- --spacing


def parabola_curve(xs: np.ndarray):
    """Hermite segments that are exactly y = x^2 (x linear in u: tangents h (1, 2x))."""
    h = np.diff(xs)[0]
    points = np.column_stack([xs, xs**2])
    tangents = h * np.column_stack([np.ones_like(xs), 2 * xs])
    return build(ControlCurve(points, tangents), CurveSpec("hermite", "clamped"))


def parabola_length(x: np.ndarray) -> np.ndarray:
    """Closed form of the arc length of y = x^2 from 0 to x."""
    return x * np.sqrt(1 + 4 * x**2) / 2 + np.arcsinh(2 * x) / 4


def test_spacing_steps_are_equal_arc_lengths_on_a_parabola():
    spacing = 0.1
    points = by_spacing(parabola_curve(np.linspace(0.0, 2.0, 5)), spacing)
    np.testing.assert_allclose(points[:, 1], points[:, 0] ** 2, atol=1e-12)  # on the curve
    lengths = parabola_length(points[:, 0])
    steps = np.diff(lengths)
    assert np.max(np.abs(steps[:-1] - spacing)) <= 1e-6 * spacing
    assert 0 < steps[-1] <= spacing * (1 + 1e-6)
    assert points.shape[0] == math.ceil(float(parabola_length(np.array(2.0))) / spacing) + 1


@pytest.mark.parametrize(("kind", "ends"), KINDS)
def test_spacing_steps_are_equal_arc_lengths_for_every_type(kind, ends):
    curve = built(kind, ends)
    spacing = 1.3
    segment, u = spacing_parameters(curve, spacing)
    marks = list(zip(segment.tolist(), u.tolist(), strict=True)) + [(curve.segment_count - 1, 1.0)]
    steps = np.array([arc_between(curve, a, b) for a, b in zip(marks[:-1], marks[1:], strict=True)])
    assert np.max(np.abs(steps[:-1] - spacing)) <= 1e-6 * spacing
    assert 0 < steps[-1] <= spacing * (1 + 1e-6)


@pytest.mark.parametrize(("kind", "ends"), [("cardinal", "clamped"), ("natural", "open"), ("linear", "open")])
def test_spacing_ends_exactly_on_the_end_point(kind, ends):
    points = by_spacing(built(kind, ends), 0.7)
    assert np.array_equal(points[0], WAVE[0]) and np.array_equal(points[-1], WAVE[-1])


def test_spacing_on_a_closed_curve_ends_on_its_first_point():
    points = by_spacing(built("bspline", "closed"), 0.5)
    assert np.array_equal(points[-1], points[0])


def test_spacing_on_a_straight_line_is_exact_multiples():
    curve = build(ControlCurve(np.array([[0.0, 0.0], [3.0, 4.0], [6.0, 8.0]])), CurveSpec("linear"))
    points = by_spacing(curve, 1.0)
    np.testing.assert_allclose(np.linalg.norm(points, axis=1), np.arange(11.0), atol=1e-9)


def test_spacing_of_a_curve_of_no_length_gives_start_and_end():
    curve = build(ControlCurve(np.array([[2.0, 1.0]] * 4)), CurveSpec("cardinal"))
    assert np.array_equal(by_spacing(curve, 1.0), np.array([[2.0, 1.0], [2.0, 1.0]]))


def test_spacing_command_line_writes_equal_steps():
    result = run("convert", "-t", "linear", "--spacing", "0.25", stdin="0 0\n1 0\n1 1\n")
    assert result.exit_code == 0, result.output
    rows = np.array(parse_csv(result.output)[0].points)
    np.testing.assert_allclose(np.abs(np.diff(rows, axis=0)).sum(axis=1), 0.25, atol=1e-12)
    assert rows.shape[0] == 9


# ---------------------------------------------------------------- --tolerance


def polyline_distance(curve, polyline: np.ndarray, per_segment: int = 2000) -> float:
    """Largest distance from the curve (dense samples) to the polyline."""
    u = np.linspace(0.0, 1.0, per_segment)
    segment = np.repeat(np.arange(curve.segment_count), per_segment)
    dense = curve.evaluate(segment, np.tile(u, curve.segment_count))
    start, edge = polyline[:-1], np.diff(polyline, axis=0)
    worst = 0.0
    for block in np.array_split(dense, max(1, dense.shape[0] // 500)):
        offset = block[:, None, :] - start[None, :, :]
        length2 = np.maximum(np.sum(edge * edge, axis=1), 1e-300)
        along = np.clip(np.sum(offset * edge[None], axis=2) / length2, 0.0, 1.0)
        distance = np.linalg.norm(offset - along[..., None] * edge[None], axis=2).min(axis=1)
        worst = max(worst, float(distance.max()))
    return worst


@pytest.mark.parametrize(("kind", "ends"), KINDS)
@pytest.mark.parametrize("tolerance", [0.1, 0.001])
def test_tolerance_keeps_the_polyline_within_e_of_the_curve(kind, ends, tolerance):
    curve = built(kind, ends)
    points = by_tolerance(curve, tolerance)
    assert polyline_distance(curve, points) <= tolerance * (1 + 1e-9)


def test_tolerance_needs_fewer_points_than_uniform_sampling(capsys):
    """Reports the counts: adaptive sampling versus the smallest uniform N
    that reaches the same error."""
    curve = built("cardinal", "clamped", np.array([[0, 0], [1, 0], [1.1, 2], [1.2, 0], [6, 0], [7, 1]], float))
    for tolerance in (1e-1, 1e-2, 1e-3):
        adaptive = by_tolerance(curve, tolerance)
        error = polyline_distance(curve, adaptive, 400)
        n = 1
        while polyline_distance(curve, sample(curve, n), 400) > error:
            n += 1
        uniform = curve.segment_count * n + 1
        with capsys.disabled():
            print(f"\n  --tolerance {tolerance:g}: {adaptive.shape[0]} points (error {error:.3g});"
                  f" uniform sampling needs -n {n}: {uniform} points for the same error")
        assert adaptive.shape[0] < uniform


def test_tolerance_keeps_every_segment_joint():
    curve = built("natural", "clamped")
    points = by_tolerance(curve, 0.05)
    for point in WAVE:
        assert np.any(np.all(points == point, axis=1))


def test_tolerance_on_straight_segments_needs_only_the_joints():
    points = np.array([[0.0, 0.0], [2.0, 1.0], [3.0, -1.0], [5.0, 0.0]])
    assert np.array_equal(by_tolerance(built("linear", "open", points), 1e-6), points)


def test_tolerance_command_line_ends_on_the_end_point():
    result = run("convert", "--tolerance", "0.01", stdin="0 0\n1 2\n2 1\n3 3\n")
    assert result.exit_code == 0, result.output
    rows = np.array(parse_csv(result.output)[0].points)
    assert rows[0].tolist() == [0.0, 0.0] and rows[-1].tolist() == [3.0, 3.0]


# ---------------------------------------------------------------- options


@pytest.mark.parametrize("options", [["--spacing", "1", "-n", "4"], ["--tolerance", "0.1", "--samples", "8"],
                                     ["--spacing", "1", "--tolerance", "0.1"], ["--spacing", "0"],
                                     ["--tolerance", "-1"], ["--spacing", "nan"]])
def test_conflicting_or_bad_sampling_options_are_usage_errors(options):
    result = run("convert", *options, stdin="0 0\n1 1\n2 0\n")
    assert result.exit_code == 2


def test_spacing_beyond_max_samples_is_a_data_error():
    result = run("convert", "--spacing", "1e-6", "--max-samples", "1000", stdin="0 0\n1 1\n2 0\n")
    assert result.exit_code == 1
    assert "--max-samples" in result.output


def test_default_sampling_is_unchanged_by_the_new_options():
    stdin = "0 0\n1 2\n2 1\n3 3\n"
    result = run("convert", stdin=stdin)
    curve = built("cardinal", "clamped", np.array([[0, 0], [1, 2], [2, 1], [3, 3]], float))
    rows = np.array(parse_csv(result.output)[0].points)
    assert np.array_equal(rows, sample(curve, 16))
