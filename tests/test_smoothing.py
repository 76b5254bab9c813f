"""The cubic smoothing spline of ``fit --smooth`` (issue 14, spline_cli.fitting.smoothing).

References, each independent of the code under test: scipy's
make_smoothing_spline (the same lam, B-spline basis, its own GCV), scipy's
CubicSpline (natural and periodic interpolation, used here as a basis for a
dense penalised least-squares solve), the least-squares line, and exact
rational arithmetic (fractions) for Reinsch's equations.
"""

from __future__ import annotations

import ast
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline, CubicSpline, make_smoothing_spline
from scipy.optimize import brentq

from spline_cli.fitting.smoothing import SmoothFit, smooth

MODULE = Path(__file__).resolve().parent.parent / "spline_cli" / "fitting" / "smoothing.py"


def noisy(n: int, seed: int, noise: float = 0.3, span: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """y(x) data: a smooth trend plus Gaussian noise at uneven x (a grid
    jittered by up to 30 % of its step: no interval below 40 % of the mean,
    where Reinsch's equations and scipy's alike lose digits)."""
    rng = np.random.default_rng(seed)
    step = span / (n - 1)
    x = np.linspace(0.0, span, n) + rng.uniform(-0.3, 0.3, n) * step
    return x, np.sin(x) + 0.1 * x + rng.normal(0.0, noise, n)


def pieces(fit: SmoothFit, column: int, period: float | None = None) -> CubicHermiteSpline:
    """The fitted curve's coordinate ``column`` as the Hermite cubics between knots
    (one period further for a closed curve; points sharing a knot once)."""
    keep = np.concatenate([[True], np.diff(fit.t) > 0])
    t, values, slopes = fit.t[keep], fit.values[keep, column], fit.slopes[keep, column]
    if period is not None:
        t, values, slopes = np.append(t, t[0] + period), np.append(values, values[0]), np.append(slopes, slopes[0])
    return CubicHermiteSpline(t, values, slopes)


def between(t: np.ndarray, per_interval: int = 7) -> np.ndarray:
    """Parameters inside every knot interval (not at the knots)."""
    u = (np.arange(per_interval) + 0.5) / per_interval
    return (t[:-1, None] + (t[1:] - t[:-1])[:, None] * u[None, :]).ravel()


def scipy_gcv_lam(x: np.ndarray, y: np.ndarray) -> float:
    """The lam scipy's make_smoothing_spline(x, y) chose, found from outside:
    the residual sum of squares grows strictly with lam, so the lam whose
    fixed-lam fit has the same RSS as scipy's GCV fit is that lam."""
    target = np.sum((make_smoothing_spline(x, y)(x) - y) ** 2)

    def gap(log_lam: float) -> float:
        return float(np.log(np.sum((make_smoothing_spline(x, y, lam=np.exp(log_lam))(x) - y) ** 2) / target))

    return float(np.exp(brentq(gap, -30.0, 30.0, xtol=1e-12)))


def dense_gcv(x: np.ndarray, y: np.ndarray, lam: float) -> float:
    """GCV = n RSS / (n - tr A)^2 from scipy alone: A's columns are the fits
    of the unit vectors; y may have several columns (RSS summed)."""
    n = x.shape[0]
    influence = make_smoothing_spline(x, np.eye(n), lam=lam)(x)  # column j: the fit of the j-th unit vector
    residual = y - influence @ y
    return float(n * np.sum(residual**2) / (n - np.trace(influence)) ** 2)


def exact_smoothing(x: np.ndarray, y: np.ndarray, lam: float) -> np.ndarray:
    """Reinsch's equations (R + lam Q^T Q) gamma = Q^T y, g = y - lam Q gamma,
    solved in exact rational arithmetic (banded elimination); g as floats."""
    xs, ys, lam_exact = [Fraction(v) for v in x], [Fraction(v) for v in y], Fraction(lam)
    m, unknowns = len(xs), len(xs) - 2
    h = [xs[i + 1] - xs[i] for i in range(m - 1)]
    q = {}  # (knot, unknown) -> Q's element
    for u in range(unknowns):
        q[u, u], q[u + 1, u], q[u + 2, u] = 1 / h[u], -1 / h[u] - 1 / h[u + 1], 1 / h[u + 1]
    matrix = [[Fraction(0)] * unknowns for _ in range(unknowns)]
    for i in range(unknowns):
        for j in range(max(0, i - 2), min(unknowns, i + 3)):
            qtq = sum((q.get((k, i), 0) * q.get((k, j), 0) for k in range(m)), Fraction(0))
            r = (h[i] + h[i + 1]) / 3 if i == j else (h[min(i, j) + 1] / 6 if abs(i - j) == 1 else Fraction(0))
            matrix[i][j] = r + lam_exact * qtq
    rhs = [sum((q.get((k, u), 0) * ys[k] for k in range(u, u + 3)), Fraction(0)) for u in range(unknowns)]
    for i in range(unknowns):
        for row in range(i + 1, min(unknowns, i + 3)):
            factor = matrix[row][i] / matrix[i][i]
            for column in range(i, min(unknowns, i + 3)):
                matrix[row][column] -= factor * matrix[i][column]
            rhs[row] -= factor * rhs[i]
    gamma = [Fraction(0)] * unknowns
    for i in reversed(range(unknowns)):
        gamma[i] = (rhs[i] - sum((matrix[i][c] * gamma[c] for c in range(i + 1, min(unknowns, i + 3))),
                                 Fraction(0))) / matrix[i][i]
    return np.array([float(ys[k] - lam_exact * sum((q.get((k, u), 0) * gamma[u] for u in range(unknowns)),
                                                   Fraction(0))) for k in range(m)])


def roughness(tau: np.ndarray, period: float | None) -> np.ndarray:
    """P_ij = integral S_i'' S_j'' over scipy's interpolating cubic splines S_j
    through the j-th unit vector at the knots tau (natural, or periodic with
    ``period``), by Simpson's rule (exact: S'' is piecewise linear)."""
    m = tau.shape[0]
    knots = tau if period is None else np.append(tau, tau[0] + period)
    h = np.diff(knots)
    ends, middles = np.empty((knots.shape[0], m)), np.empty((knots.shape[0] - 1, m))
    for j in range(m):
        unit = np.zeros(knots.shape[0])
        unit[j] = 1.0
        if period is not None and j == 0:
            unit[-1] = 1.0
        spline = CubicSpline(knots, unit, bc_type="natural" if period is None else "periodic")
        ends[:, j], middles[:, j] = spline(knots, 2), spline((knots[:-1] + knots[1:]) / 2, 2)
    w6 = h[:, None] / 6.0
    return ends[:-1].T @ (w6 * ends[:-1]) + 4.0 * middles.T @ (w6 * middles) + ends[1:].T @ (w6 * ends[1:])


def dense_reference(tau: np.ndarray, y: np.ndarray, lam: float, period: float | None = None,
                    weight: np.ndarray | None = None) -> np.ndarray:
    """The smoothing spline's knot values by a dense solve over scipy's
    cubic splines: f = sum_j c_j S_j, roughness c^T P c, c = (W + lam P)^-1 W y."""
    weights = np.diag(np.ones(tau.shape[0]) if weight is None else weight)
    return np.linalg.solve(weights + lam * roughness(tau, period), weights @ y)


def dense_reference_gcv(tau: np.ndarray, y: np.ndarray, lam: float, period: float | None = None) -> float:
    """n RSS / (n - tr A)^2 with the influence matrix A = (I + lam P)^-1."""
    n = tau.shape[0]
    influence = np.linalg.inv(np.eye(n) + lam * roughness(tau, period))
    residual = y - influence @ y
    return float(n * np.sum(residual**2) / (n - np.trace(influence)) ** 2)


def second_derivatives(spline: CubicHermiteSpline) -> tuple[np.ndarray, np.ndarray]:
    """f'' at the start and at the end of every piece (PPoly coefficients c0 t^3 + c1 t^2 + ...)."""
    c, h = spline.c, np.diff(spline.x)
    return 2.0 * c[1], 6.0 * c[0] * h + 2.0 * c[1]


# --- y(x): the same function as scipy's make_smoothing_spline ------------------------------------------------------


@pytest.mark.parametrize("lam", [1e-4, 1e-2, 1.0, 10.0])
def test_agrees_with_scipy_make_smoothing_spline_for_a_given_lam(lam):
    x, y = noisy(200, seed=1)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=lam)
    reference = make_smoothing_spline(x, y, lam=lam)
    scale = np.max(np.abs(y))
    assert fit.lam == lam and fit.gcv is None
    assert np.array_equal(fit.t, x) and np.array_equal(fit.values[:, 0], x) and np.all(fit.slopes[:, 0] == 1.0)
    assert np.max(np.abs(fit.values[:, 1] - reference(x))) <= 1e-9 * scale
    assert np.max(np.abs(fit.slopes[:, 1] - reference(x, 1))) <= 1e-8 * scale
    inside = between(x)
    assert np.max(np.abs(pieces(fit, 1)(inside) - reference(inside))) <= 1e-9 * scale


@pytest.mark.parametrize("lam", [1e3, 1e6])
def test_heavy_smoothing_agrees_with_exact_rational_arithmetic(lam):
    """Where lam is large, scipy's own solve drifts (1e-9 at lam = 1e5 on
    this data); exact arithmetic is the reference there."""
    x, y = noisy(40, seed=2)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=lam)
    assert np.max(np.abs(fit.values[:, 1] - exact_smoothing(x, y, lam))) <= 1e-11 * np.max(np.abs(y))


def test_several_thousand_points_agree_with_scipy():
    """Many levels of the cyclic reduction, and odd sizes at some of them."""
    x, y = noisy(20_001, seed=3, span=2000.0)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=0.5)
    reference = make_smoothing_spline(x, y, lam=0.5)
    assert np.max(np.abs(fit.values[:, 1] - reference(x))) <= 1e-9 * np.max(np.abs(y))


def test_lam_zero_is_the_natural_cubic_spline():
    x, y = noisy(60, seed=4)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=0.0)
    natural = CubicSpline(x, y, bc_type="natural")
    assert np.max(np.abs(fit.values[:, 1] - y)) <= 1e-12 * np.max(np.abs(y))
    assert np.max(np.abs(fit.slopes[:, 1] - natural(x, 1))) <= 1e-10 * np.max(np.abs(y))
    inside = between(x)
    assert np.max(np.abs(pieces(fit, 1)(inside) - natural(inside))) <= 1e-11 * np.max(np.abs(y))


def test_huge_lam_tends_to_the_least_squares_line():
    x, y = noisy(50, seed=5)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=1e12)
    slope, intercept = np.polyfit(x, y, 1)
    assert np.max(np.abs(fit.values[:, 1] - (slope * x + intercept))) <= 1e-6 * np.max(np.abs(y))
    assert np.max(np.abs(fit.slopes[:, 1] - slope)) <= 1e-6 * np.max(np.abs(y))


def test_the_result_is_c2_with_natural_ends():
    x, y = noisy(80, seed=6)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=0.3)
    starts, ends = second_derivatives(pieces(fit, 1))
    scale = np.max(np.abs(starts))
    assert scale > 0.1  # a curve that bends
    assert np.max(np.abs(starts[1:] - ends[:-1])) <= 1e-9 * scale
    assert abs(starts[0]) <= 1e-9 * scale and abs(ends[-1]) <= 1e-9 * scale


# --- the choice of lam by GCV ----------------------------------------------------------------------------------------

GCV_CASES = [(100, 0.1, 10.0, 11), (200, 0.3, 10.0, 12), (300, 0.05, 20.0, 13), (150, 1.0, 6.0, 14),
             (400, 0.2, 50.0, 15)]


@pytest.mark.parametrize(("n", "noise", "span", "seed"), GCV_CASES)
def test_gcv_picks_scipys_lam_within_a_small_factor(n, noise, span, seed):
    """Measured factors ours / scipy's: 0.9995 .. 1.0003 on these cases."""
    x, y = noisy(n, seed=seed, noise=noise, span=span)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=None)
    factor = fit.lam / scipy_gcv_lam(x, y)
    assert 1 / 1.01 < factor < 1.01, factor


def test_the_gcv_score_is_that_of_the_dense_influence_matrix():
    x, y = noisy(120, seed=16)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=None)
    assert fit.gcv == pytest.approx(dense_gcv(x, y, fit.lam), rel=1e-8)
    # and it is a minimum: a little more or less smoothing scores worse
    for factor in (0.9, 1.1):
        assert dense_gcv(x, y, fit.lam * factor) > fit.gcv


def test_gcv_of_exact_data_smooths_little():
    """Noise-free samples of a cubic: GCV keeps them (lam far below the noisy cases')."""
    x = np.linspace(0.0, 4.0, 60)
    y = x**3 - 2.0 * x
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=None)
    assert np.max(np.abs(fit.values[:, 1] - y)) <= 1e-3 * np.max(np.abs(y))


# --- parametric curves -----------------------------------------------------------------------------------------------


def spiral(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0.0, 3.0 * np.pi, n))
    return np.column_stack([a * np.cos(a), a * np.sin(a), 0.3 * a]) + rng.normal(0.0, 0.1, (n, 3))


def test_each_coordinate_is_a_smoothing_over_the_chord_length():
    points = spiral(150, seed=20)
    fit = smooth(points, over_x=False, closed=False, lam=0.05)
    chord = np.concatenate([[0.0], np.cumsum(np.sqrt(np.sum(np.diff(points, axis=0) ** 2, axis=1)))])
    assert np.max(np.abs(fit.t - chord)) <= 1e-12 * chord[-1]
    reference = make_smoothing_spline(chord, points, lam=0.05)
    scale = np.max(np.abs(points))
    assert np.max(np.abs(fit.values - reference(chord))) <= 1e-9 * scale
    assert np.max(np.abs(fit.slopes - reference(chord, 1))) <= 1e-8 * scale
    for column in range(3):
        alone = smooth(np.column_stack([chord, points[:, column]]), over_x=True, closed=False, lam=0.05)
        assert np.max(np.abs(fit.values[:, column] - alone.values[:, 1])) <= 1e-12 * scale


def test_parametric_gcv_sums_the_residuals_over_the_coordinates():
    points = spiral(100, seed=21)
    fit = smooth(points, over_x=False, closed=False, lam=None)
    assert fit.gcv == pytest.approx(dense_gcv(fit.t, points, fit.lam), rel=1e-8)
    for factor in (0.9, 1.1):
        assert dense_gcv(fit.t, points, fit.lam * factor) > fit.gcv


def test_coincident_consecutive_points_are_one_knot_weighted_by_their_count():
    points = spiral(60, seed=22)
    repeated = np.repeat(points, [3 if i in (5, 30) else (2 if i == 59 else 1) for i in range(60)], axis=0)
    fit = smooth(repeated, over_x=False, closed=False, lam=0.05)
    distinct = smooth(points, over_x=False, closed=False, lam=0.05)
    weights = np.ones(60)
    weights[[5, 30]], weights[59] = 3.0, 2.0
    reference = make_smoothing_spline(distinct.t, points, w=weights, lam=0.05)
    assert fit.values.shape == repeated.shape
    knots = np.unique(fit.t, return_index=True)[1]
    assert np.max(np.abs(fit.values[knots] - reference(distinct.t))) <= 1e-9 * np.max(np.abs(points))
    assert np.array_equal(fit.values[6], fit.values[5]) and np.array_equal(fit.values[7], fit.values[5])


# --- closed curves: the periodic smoothing spline --------------------------------------------------------------------


def blob(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    radius = 3.0 + np.cos(3.0 * a)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a)]) + rng.normal(0.0, 0.05, (n, 2))


def test_periodic_over_x_matches_a_dense_periodic_construction():
    x, y = noisy(70, seed=30, span=2.0 * np.pi * 69 / 70)
    x = np.append(x, x[0] + 2.0 * np.pi)  # the last point: the first one a period later
    y = np.append(y, y[0] + 0.2)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=True, lam=0.01)
    weights = np.ones(70)
    weights[0] = 2.0
    mean = y[:-1].copy()
    mean[0] = (y[0] + y[-1]) / 2.0
    reference = dense_reference(x[:-1], mean, 0.01, 2.0 * np.pi, weights)
    assert np.max(np.abs(fit.values[:-1, 1] - reference)) <= 1e-9 * np.max(np.abs(y))
    assert fit.values[-1, 1] == fit.values[0, 1] and fit.values[-1, 0] == x[-1]


def test_periodic_parametric_matches_a_dense_periodic_construction():
    points = blob(80, seed=31)
    fit = smooth(points, over_x=False, closed=True, lam=0.02)
    period = fit.t[-1] + np.sqrt(np.sum((points[0] - points[-1]) ** 2))
    reference = dense_reference(fit.t, points, 0.02, period)
    assert np.max(np.abs(fit.values - reference)) <= 1e-9 * np.max(np.abs(points))


@pytest.mark.parametrize("n", [4, 5, 6, 7, 64, 101])
def test_periodic_gcv_score_is_that_of_the_dense_influence_matrix(n):
    """Small sizes too, where the cyclic band's wrapped corners meet."""
    points = blob(n, seed=35 + n)
    fit = smooth(points, over_x=False, closed=True, lam=None)
    period = fit.t[-1] + np.sqrt(np.sum((points[0] - points[-1]) ** 2))
    assert fit.gcv == pytest.approx(dense_reference_gcv(fit.t, points, fit.lam, period), rel=1e-8)
    assert np.max(np.abs(fit.values - dense_reference(fit.t, points, fit.lam, period))) <= 1e-9 * np.max(np.abs(points))


@pytest.mark.parametrize("n", [3, 4, 5, 8, 33])
def test_open_gcv_score_is_that_of_the_dense_influence_matrix_at_small_sizes(n):
    x, y = noisy(n, seed=50 + n, span=n / 5)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=None)
    assert fit.gcv == pytest.approx(dense_reference_gcv(x, y, fit.lam), rel=1e-8)
    assert np.max(np.abs(fit.values[:, 1] - dense_reference(x, y, fit.lam))) <= 1e-9 * np.max(np.abs(y))


def test_periodic_is_c2_across_the_seam():
    points = blob(90, seed=32)
    fit = smooth(points, over_x=False, closed=True, lam=None)
    period = fit.t[-1] + np.sqrt(np.sum((points[0] - points[-1]) ** 2))
    for column in range(2):
        starts, ends = second_derivatives(pieces(fit, column, period))
        scale = np.max(np.abs(starts))
        assert np.max(np.abs(starts - np.roll(ends, 1))) <= 1e-8 * scale  # the first start meets the last end


def test_a_closed_curve_repeating_its_first_point_is_the_same_curve():
    points = blob(60, seed=33)
    fit = smooth(points, over_x=False, closed=True, lam=0.02)
    repeated = smooth(np.vstack([points, points[:1]]), over_x=False, closed=True, lam=0.02)
    weights = np.ones(60)
    weights[0] = 2.0
    reference = dense_reference(fit.t, points, 0.02, repeated.t[-1], weights)
    assert np.max(np.abs(repeated.values[:-1] - reference)) <= 1e-9 * np.max(np.abs(points))
    assert np.array_equal(repeated.values[-1], repeated.values[0]) and repeated.t[-1] > fit.t[-1]


def test_periodic_is_invariant_under_rotating_the_start_point():
    points = blob(120, seed=34)
    fit = smooth(points, over_x=False, closed=True, lam=None)
    rotated = smooth(np.roll(points, -37, axis=0), over_x=False, closed=True, lam=None)
    assert rotated.lam == pytest.approx(fit.lam, rel=1e-6)
    assert np.max(np.abs(rotated.values - np.roll(fit.values, -37, axis=0))) <= 1e-8 * np.max(np.abs(points))


# --- bad input, determinism -------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("points", "options", "message"), [
    ([[0, 0], [1, 1]], {}, "needs at least 3 points (got 2)"),
    ([[0, 0], [0, 0], [0, 0], [1, 1]], {"over_x": False}, "needs at least 3 distinct points (got 2)"),
    ([[0, 0], [1, 1], [2, 0]], {"over_x": False, "closed": True}, "needs at least 4 distinct points (got 3)"),
    ([[0, 0], [1, 1], [2, 0], [3, 0]], {"closed": True}, "needs at least 5 points"),
    ([[0, 0], [1, float("nan")], [2, 0]], {}, "point 2 is not finite"),
    ([[0, 0], [1, 1], [float("inf"), 0]], {"over_x": False}, "point 3 is not finite"),
    ([[0, 0], [2, 1], [2, 0], [3, 1]], {}, "x must increase strictly: point 3 has x = 2.0, not greater than 2.0"),
    ([[0, 0], [1, 1], [2, 0]], {"lam": -1.0}, "must be a finite number >= 0 (got -1.0)"),
    ([[0, 0], [1, 1], [2, 0]], {"lam": float("nan")}, "must be a finite number >= 0 (got nan)"),
])
def test_bad_input_is_one_clear_line(points, options, message):
    arguments = {"over_x": True, "closed": False, "lam": 0.1} | options
    with pytest.raises(ValueError) as error:
        smooth(np.array(points, dtype=float), **arguments)
    text = str(error.value)
    assert message in text and "\n" not in text and "np." not in text


def test_units_of_powers_of_two_change_nothing_but_the_units():
    """Down to the last bit, and near both ends of double range: t scaled by
    2^90 scales lam by 2^270, y scaled by 2^-1000 scales the values."""
    x, y = noisy(50, seed=60)
    fit = smooth(np.column_stack([x, y]), over_x=True, closed=False, lam=None)
    scaled = smooth(np.column_stack([x * 2.0**90, y * 2.0**-1000]), over_x=True, closed=False, lam=None)
    assert scaled.lam == fit.lam * 2.0**270
    assert np.array_equal(scaled.values[:, 1], fit.values[:, 1] * 2.0**-1000)
    assert np.array_equal(scaled.slopes[:, 1], fit.slopes[:, 1] * 2.0**-1090)
    huge = smooth(np.column_stack([x, y * 2.0**1000]), over_x=True, closed=False, lam=None)
    assert huge.lam == fit.lam and np.array_equal(huge.values[:, 1], fit.values[:, 1] * 2.0**1000)


def test_a_smoothing_amount_beyond_double_range_is_an_error():
    x, y = noisy(50, seed=61)
    with pytest.raises(ValueError, match="out of the range of double precision numbers"):
        smooth(np.column_stack([x * 2.0**-500, y]), over_x=True, closed=False, lam=None)


def test_three_points_are_enough():
    fit = smooth(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]), over_x=True, closed=False, lam=None)
    assert np.isfinite(fit.values).all() and np.isfinite(fit.gcv)


def test_the_same_input_gives_the_same_bytes():
    points = spiral(500, seed=40)
    first = smooth(points, over_x=False, closed=False, lam=None)
    second = smooth(np.asfortranarray(points.copy()), over_x=False, closed=False, lam=None)
    assert first.lam == second.lam
    assert first.values.tobytes() == second.values.tobytes() and first.slopes.tobytes() == second.slopes.tobytes()


def test_no_blas_product_or_power_reaches_a_digit():
    """Only + - * / and sqrt in a fixed order (tests/test_cpu_determinism.py says why)."""
    tree = ast.parse(MODULE.read_text(encoding="utf-8"))
    forbidden = {"dot", "vdot", "matmul", "einsum", "inner", "tensordot", "power", "exp", "log", "log10", "hypot",
                 "linalg", "sum", "mean", "prod"}
    found = [node.lineno for node in ast.walk(tree)
             if isinstance(node, ast.BinOp) and isinstance(node.op, ast.MatMult | ast.Pow)]
    found += [node.lineno for node in ast.walk(tree) if isinstance(node, ast.Attribute) and node.attr in forbidden
              and isinstance(node.value, ast.Name) and node.value.id in ("np", "numpy", "math")]
    assert found == []
