"""--spacing streamed a block of segments at a time (spline_cli.sampling.spacing):
the same samples as on the whole built curve, equal steps, flat in memory."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.integrate import quad

from spline_cli.cli.app import cli
from spline_cli.curves.plan import CurveSpec, plan
from spline_cli.model.control import ControlCurve
from spline_cli.sampling.spacing import SPACING_RTOL, spacing_blocks, spacing_sampling

WALK = np.cumsum(np.random.default_rng(7).normal(size=(9000, 2)), axis=0)  # more than two length blocks


def walk_text(points: np.ndarray) -> str:
    return "".join(f"{x!r},{y!r}\n" for x, y in points.tolist())


def streamed(points: np.ndarray, spacing: float, **spec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    curve_plan = plan(ControlCurve(points), CurveSpec(**spec))
    parts = list(spacing_blocks(curve_plan, spacing))
    return tuple(np.concatenate([part[index] for part in parts]) for index in range(3))


def test_the_blocks_cover_the_segments_in_order():
    curve_plan = plan(ControlCurve(WALK), CurveSpec())
    ranges = [(first, stop) for *_, first, stop in spacing_blocks(curve_plan, 0.5)]
    assert ranges[0][0] == 0 and ranges[-2][1] == curve_plan.segment_count
    assert all(a[1] == b[0] for a, b in zip(ranges[:-2], ranges[1:-1], strict=True))
    assert ranges[-1] == (curve_plan.segment_count - 1, curve_plan.segment_count)  # the end point


def test_every_step_is_the_spacing_in_arc_length_by_scipy_quad():
    points, segment, u = streamed(WALK[:3000], 0.75)
    curve = plan(ControlCurve(WALK[:3000]), CurveSpec()).build()

    def length(k: int, a: float, b: float) -> float:
        return quad(lambda x: float(curve.speed_grid(np.array([k]), np.array([[x]]))[0, 0]), a, b,
                    epsabs=1e-13, epsrel=1e-13, limit=200)[0]

    rng = np.random.default_rng(1)
    for j in rng.integers(0, len(u) - 2, size=40).tolist():
        (k0, u0), (k1, u1) = (segment[j], u[j]), (segment[j + 1], u[j + 1])
        if k0 == k1:
            step = length(k0, u0, u1)
        else:
            step = length(k0, u0, 1.0) + sum(length(k, 0.0, 1.0) for k in range(k0 + 1, k1)) + length(k1, 0.0, u1)
        assert step == pytest.approx(0.75, rel=1e-8)


@pytest.mark.parametrize("spec", [{"curve_type": "natural", "knots": "x"},
                                  {"curve_type": "cardinal", "ends": "closed", "knots": "x"}])
def test_every_step_over_x_is_the_spacing_in_arc_length_by_scipy_quad(spec):
    x = np.cumsum(np.random.default_rng(8).uniform(0.01, 3.0, size=400))
    data = np.column_stack([x, WALK[:400, 1]])
    data[-1, 1] = data[0, 1]  # one period, for closed over x
    points, segment, u = streamed(data, 0.75, **spec)
    curve = plan(ControlCurve(data), CurveSpec(**spec)).build()
    assert points[-1].tolist() == data[-1].tolist()  # over x a closed curve ends a period later

    def length(k: int, a: float, b: float) -> float:
        return quad(lambda t: float(curve.speed_grid(np.array([k]), np.array([[t]]))[0, 0]), a, b,
                    epsabs=1e-13, epsrel=1e-13, limit=200)[0]

    for j in np.random.default_rng(2).integers(0, len(u) - 2, size=30).tolist():
        (k0, u0), (k1, u1) = (segment[j], u[j]), (segment[j + 1], u[j + 1])
        if k0 == k1:
            step = length(k0, u0, u1)
        else:
            step = length(k0, u0, 1.0) + sum(length(k, 0.0, 1.0) for k in range(k0 + 1, k1)) + length(k1, 0.0, u1)
        assert step == pytest.approx(0.75, rel=1e-8)


def test_the_last_sample_is_the_end_point_and_a_closed_curve_returns_to_its_start():
    points, segment, u = streamed(WALK[:500], 0.5, ends="closed")
    assert points[-1].tolist() == points[0].tolist()
    assert (segment[-1], u[-1]) == (499, 1.0)


def test_the_command_line_streams_the_same_bytes_as_short_curves_are_sampled_up_front():
    """A curve over EAGER_SPACED_SEGMENTS is streamed; its samples are those of spacing_blocks."""
    text = walk_text(WALK[:6000])
    result = CliRunner().invoke(cli, ["convert", "--spacing", "0.9", "--to", "csv"], input=text)
    assert result.exit_code == 0, result.output
    rows = np.loadtxt(result.stdout.splitlines()[1:], delimiter=",")
    points, _, _ = streamed(WALK[:6000], 0.9)
    assert np.array_equal(rows, points)


def test_too_many_samples_are_refused_before_anything_is_written():
    curve_plan = plan(ControlCurve(WALK[:50]), CurveSpec())
    with pytest.raises(Exception, match="samples would be written"):
        spacing_sampling(curve_plan, 1e-9, max_samples=1000)


def test_the_steps_are_within_the_accuracy_of_the_inverse():
    assert SPACING_RTOL <= 1e-6


@pytest.mark.parametrize("curve_type", ["cardinal", "polynomial"])
def test_the_models_partial_lengths_and_their_inverse_agree_with_scipy_quad(curve_type):
    """Curve.partial_lengths and Curve.locate_lengths, on both implementations of the protocol."""
    points = WALK[:12] if curve_type == "polynomial" else WALK[:5000]
    curve = plan(ControlCurve(points), CurveSpec(curve_type)).build()
    rng = np.random.default_rng(3)
    segment = rng.integers(0, curve.segment_count, size=30)
    u = rng.uniform(0.0, 1.0, size=30)
    partial = curve.partial_lengths(segment, u)
    for k, at, got in zip(segment.tolist(), u.tolist(), partial.tolist(), strict=True):
        expected = quad(lambda x, k=k: float(curve.speed_grid(np.array([k]), np.array([[x]]))[0, 0]), 0.0, at,
                        epsabs=1e-13, epsrel=1e-13, limit=200)[0]
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-12)
    lengths = curve.arc_length().segments
    starts = np.concatenate([[0.0], np.cumsum(lengths)])
    order = np.argsort(starts[segment] + partial)
    targets = (starts[segment] + partial)[order]
    found_segment, found_u = curve.locate_lengths(targets, lengths, 1e-10)
    assert found_segment.tolist() == segment[order].tolist()
    assert np.allclose(found_u, u[order], rtol=0.0, atol=1e-8)
