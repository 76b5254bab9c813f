"""Agreement with independent implementations for every type x end policy.

The padded point lists are written here from docs/reference.md section 3's end-policy rules
(as index lists), and the curves evaluated by scipy.interpolate (or, for
Catmull-Rom with knot spacing |p_{i+1} - p_i|^alpha, by the Barry-Goldman
pyramid of linear interpolations).  Every one of the S*N + 1 samples must agree
to 1e-9 of the curve's size (its bounding-box diagonal).

With --knots x (curves y(x) on uneven x, the end of the file): natural against
CubicSpline (natural, periodic, clamped), monotone against PchipInterpolator,
hermite and cardinal against CubicHermiteSpline with their slopes dy/dx, to
1e-12 of the data's size.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import BarycentricInterpolator, BSpline, CubicHermiteSpline, CubicSpline, PchipInterpolator

from spline_cli.common.errors import DataError
from spline_cli.curves.plan import CurveSpec, build
from spline_cli.model.control import ControlCurve
from spline_cli.sampling.uniform import sample

ENDS = ["open", "double", "clamped", "closed"]
SAMPLES = 9
RELATIVE_TOLERANCE = 1e-9
POINT_SETS = [
    pytest.param(seed, n, dims, id=f"seed{seed}-n{n}-{dims}d")
    for seed, n, dims in [(1, 4, 2), (2, 5, 2), (3, 8, 2), (4, 13, 2), (5, 4, 3), (6, 7, 3), (7, 11, 3)]
]


def random_points(seed: int, n: int, dims: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-10.0, 10.0, size=(n, dims))


def random_tangents(seed: int, n: int, dims: int) -> np.ndarray:
    return np.random.default_rng(1000 + seed).normal(scale=5.0, size=(n, dims))


def build_and_sample(points, curve_type, ends, tension=0.0, alpha=0.5, tangents=None):
    curve = build(ControlCurve(points, tangents), CurveSpec(curve_type, ends, tension, alpha))
    return curve, sample(curve, SAMPLES)


def local_parameters(segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Segment index and u of each of the S*N + 1 samples (docs/reference.md section 4), the last at u = 1."""
    index = np.arange(segments * SAMPLES)
    segment = np.append(index // SAMPLES, segments - 1)
    u = np.append((index % SAMPLES) / SAMPLES, 1.0)
    return segment, u


def padded(points: np.ndarray, ends: str, repeats: int = 1) -> np.ndarray:
    """docs/reference.md section 3: open as is; closed wraps modulo n (p_{-1} = p_{n-1}, p_n = p_0, p_{n+1} = p_1);
    otherwise each end point appears 1 + repeats times (double: p_{-1} = p_0, p_n = p_{n-1})."""
    n = len(points)
    if ends == "open":
        return points
    if ends == "closed":
        return points[[i % n for i in range(-1, n + 2)]]
    return points[[min(max(i, 0), n - 1) for i in range(-repeats, n + repeats)]]


def assert_matches(actual: np.ndarray, expected: np.ndarray) -> None:
    assert actual.shape == expected.shape
    size = np.linalg.norm(expected.max(axis=0) - expected.min(axis=0))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=RELATIVE_TOLERANCE * size)


# --- hermite -> CubicHermiteSpline ---------------------------------------------------------------


@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("seed, n, dims", POINT_SETS)
def test_hermite_matches_scipy_cubic_hermite_spline(seed, n, dims, ends):
    points, tangents = random_points(seed, n, dims), random_tangents(seed, n, dims)
    curve, samples = build_and_sample(points, "hermite", ends, tangents=tangents)
    nodes, slopes = points, tangents
    if ends == "closed":  # the extra segment joins p_{n-1} back to p_0
        nodes, slopes = np.vstack([points, points[:1]]), np.vstack([tangents, tangents[:1]])
    reference = CubicHermiteSpline(np.arange(len(nodes), dtype=float), nodes, slopes)
    segment, u = local_parameters(len(nodes) - 1)
    assert curve.segment_count == len(nodes) - 1
    assert_matches(samples, reference(segment + u))


# --- cardinal -> CubicHermiteSpline with D_k = s (p_{k+1} - p_{k-1}) ----------------------------


@pytest.mark.parametrize("tension", [-0.5, 0.0, 0.5, 1.0])
@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("seed, n, dims", POINT_SETS)
def test_cardinal_matches_scipy_cubic_hermite_spline(seed, n, dims, ends, tension):
    points = random_points(seed, n, dims)
    curve, samples = build_and_sample(points, "cardinal", ends, tension=tension)
    extended = padded(points, ends)  # clamped is as double for cardinal
    s = (1.0 - tension) / 2.0
    nodes = extended[1:-1]
    slopes = s * (extended[2:] - extended[:-2])
    reference = CubicHermiteSpline(np.arange(len(nodes), dtype=float), nodes, slopes)
    segment, u = local_parameters(len(nodes) - 1)
    assert curve.segment_count == len(nodes) - 1
    assert_matches(samples, reference(segment + u))


# --- bspline -> scipy BSpline on uniform knots ---------------------------------------------------


@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("seed, n, dims", POINT_SETS)
def test_bspline_matches_scipy_bspline(seed, n, dims, ends):
    points = random_points(seed, n, dims)
    curve, samples = build_and_sample(points, "bspline", ends)
    controls = padded(points, ends, repeats=2 if ends == "clamped" else 1)  # clamped: tripled ends
    degree = 3
    knots = np.arange(len(controls) + degree + 1, dtype=float)
    reference = BSpline(knots, controls, degree)
    segments = len(controls) - degree  # the base interval [t_3, t_m]
    segment, u = local_parameters(segments)
    assert curve.segment_count == segments
    assert_matches(samples, reference(degree + segment + u))


# --- catmull-rom -> Barry-Goldman pyramid --------------------------------------------------------


def catmull_rom_controls(points: np.ndarray, ends: str) -> np.ndarray:
    """docs/reference.md section 3: double and clamped use phantoms reflected through the end points."""
    if ends in ("double", "clamped"):
        return np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])
    return padded(points, ends)


def catmull_rom_knots(controls: np.ndarray, alpha: float) -> np.ndarray:
    """t_0 = 0, t_{i+1} = t_i + |p_{i+1} - p_i|^alpha."""
    chords = np.linalg.norm(np.diff(controls, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(chords**alpha)])


def barry_goldman(p: np.ndarray, knots: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The segment between p[1] and p[2] at global parameters t (Barry and Goldman 1988):
    three levels of linear interpolation over knots t0 < t1 < t2 < t3."""
    t = t[:, None]
    t0, t1, t2, t3 = knots

    def lerp(a, b, ta, tb):
        return ((tb - t) * a + (t - ta) * b) / (tb - ta)

    a1, a2, a3 = lerp(p[0], p[1], t0, t1), lerp(p[1], p[2], t1, t2), lerp(p[2], p[3], t2, t3)
    b1, b2 = lerp(a1, a2, t0, t2), lerp(a2, a3, t1, t3)
    return lerp(b1, b2, t1, t2)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("seed, n, dims", POINT_SETS)
def test_catmull_rom_matches_barry_goldman(seed, n, dims, ends, alpha):
    points = random_points(seed, n, dims)
    curve, samples = build_and_sample(points, "catmull-rom", ends, alpha=alpha)
    controls = catmull_rom_controls(points, ends)
    knots = catmull_rom_knots(controls, alpha)
    segments = len(controls) - 3
    assert curve.segment_count == segments
    segment, u = local_parameters(segments)
    expected = np.empty_like(samples)
    for k in range(segments):
        rows = segment == k
        t = knots[k + 1] + u[rows] * (knots[k + 2] - knots[k + 1])
        expected[rows] = barry_goldman(controls[k : k + 4], knots[k : k + 4], t)
    assert_matches(samples, expected)


@pytest.mark.parametrize("alpha", [0.5, 1.0])
@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("seed, n, dims", POINT_SETS[:3])
def test_catmull_rom_breaks_are_the_knots(seed, n, dims, ends, alpha):
    # The global parameter of the built curve is the knot t (shifted to start at 0).
    points = random_points(seed, n, dims)
    curve, _ = build_and_sample(points, "catmull-rom", ends, alpha=alpha)
    knots = catmull_rom_knots(catmull_rom_controls(points, ends), alpha)
    np.testing.assert_allclose(curve.breaks, knots[1:-1] - knots[1], rtol=1e-12, atol=1e-12)


# --- polynomial -> BarycentricInterpolator -------------------------------------------------------


@pytest.mark.parametrize("ends", ["open", "double", "clamped"])
@pytest.mark.parametrize("seed, n, dims", POINT_SETS)
def test_polynomial_matches_scipy_barycentric_interpolator(seed, n, dims, ends):
    points = random_points(seed, n, dims)
    curve, samples = build_and_sample(points, "polynomial", ends)
    reference = BarycentricInterpolator(np.arange(n, dtype=float), points)
    segment, u = local_parameters(n - 1)
    assert curve.segment_count == n - 1
    assert_matches(samples, reference(segment + u))


@pytest.mark.parametrize("seed, n, dims", POINT_SETS)
def test_polynomial_closed_is_refused(seed, n, dims):
    with pytest.raises(DataError):
        build_and_sample(random_points(seed, n, dims), "polynomial", "closed")


# --- linear -> np.interp -------------------------------------------------------------------------


@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("seed, n, dims", POINT_SETS)
def test_linear_matches_numpy_interp(seed, n, dims, ends):
    points = random_points(seed, n, dims)
    curve, samples = build_and_sample(points, "linear", ends)
    nodes = np.vstack([points, points[:1]]) if ends == "closed" else points
    x = np.arange(len(nodes), dtype=float)
    segment, u = local_parameters(len(nodes) - 1)
    expected = np.stack([np.interp(segment + u, x, nodes[:, d]) for d in range(dims)], axis=1)
    assert curve.segment_count == len(nodes) - 1
    assert_matches(samples, expected)


# --- --knots x: curves y(x) on uneven x -> CubicSpline(x, y) and PchipInterpolator -------------
#
# The x of the samples are x_k + (j/8) h_k; with x on a grid of 1/4 and 8 samples per segment every
# one of them is exact, so scipy is evaluated at the very parameters of the samples and the two must
# agree to rounding (1e-12 of the data's size), not only to the rounding of x.

UNEVEN_SAMPLES = 8
UNEVEN_SETS = [
    pytest.param(seed, n, dims, spread, id=f"seed{seed}-n{n}-{dims}d-gaps{spread}")
    for seed, n, dims, spread in [(1, 3, 2, 1), (2, 4, 2, 40), (3, 7, 2, 1000), (4, 12, 3, 40), (5, 40, 2, 1000),
                                  (6, 9, 3, 1)]
]


def uneven_points(seed: int, n: int, dims: int, spread: int) -> np.ndarray:
    """A series with uneven x (gaps from 1/4 to spread, a year-like offset) and random values."""
    rng = np.random.default_rng(50 + seed)
    x = 1958.0 + np.concatenate([[0.0], np.cumsum(rng.integers(1, 4 * spread + 1, size=n - 1) / 4.0)])
    return np.column_stack([x, rng.normal(scale=5.0, size=(n, dims - 1))])


def over_x(points: np.ndarray, curve_type: str, ends: str, tension: float = 0.0) -> tuple[object, np.ndarray]:
    curve = build(ControlCurve(points), CurveSpec(curve_type, ends, tension, knots="x"))
    return curve, sample(curve, UNEVEN_SAMPLES)


def sample_x(x: np.ndarray) -> np.ndarray:
    """The x of the S*N+1 samples, from docs/reference.md section 4 with t = x: x_k + (j/N) h_k, then x_{n-1}."""
    j = np.arange(UNEVEN_SAMPLES) / UNEVEN_SAMPLES
    return np.append((x[:-1, None] + j[None, :] * np.diff(x)[:, None]).ravel(), x[-1])


def assert_agrees_with(samples: np.ndarray, points: np.ndarray, reference) -> None:
    x = points[:, 0]
    np.testing.assert_array_equal(samples[:, 0], sample_x(x))  # t = x, N per segment uniform in x
    size = float(np.max(np.abs(points[:, 1:])))
    np.testing.assert_allclose(samples[:, 1:], reference(samples[:, 0]), rtol=0, atol=1e-12 * size)


@pytest.mark.parametrize("ends", ["open", "double", "clamped"])
@pytest.mark.parametrize("seed, n, dims, spread", UNEVEN_SETS)
def test_natural_over_x_matches_scipy_natural_cubic_spline(seed, n, dims, spread, ends):
    points = uneven_points(seed, n, dims, spread)
    curve, samples = over_x(points, "natural", ends)
    assert curve.segment_count == n - 1
    np.testing.assert_array_equal(curve.breaks, points[:, 0])
    assert_agrees_with(samples, points, CubicSpline(points[:, 0], points[:, 1:], bc_type="natural"))


@pytest.mark.parametrize("seed, n, dims, spread", UNEVEN_SETS)
def test_natural_over_x_closed_matches_scipy_periodic_cubic_spline(seed, n, dims, spread):
    points = uneven_points(seed, n, dims, spread)
    points[-1, 1:] = points[0, 1:]  # one period: the last point repeats the first y, as scipy requires
    curve, samples = over_x(points, "natural", "closed")
    assert curve.segment_count == n - 1 and not curve.closed  # periodic in x, not a loop
    assert_agrees_with(samples, points, CubicSpline(points[:, 0], points[:, 1:], bc_type="periodic"))


@pytest.mark.parametrize("seed, n, dims, spread", UNEVEN_SETS)
def test_natural_over_x_zero_ends_match_scipy_clamped_cubic_spline(seed, n, dims, spread):
    points = uneven_points(seed, n, dims, spread)
    _, samples = over_x(points, "natural", "zero")
    assert_agrees_with(samples, points, CubicSpline(points[:, 0], points[:, 1:], bc_type="clamped"))


def test_natural_over_x_differs_from_uniform_knots_on_uneven_x():
    # The comparison above must be able to fail: uniform knots give another curve through the same points.
    points = uneven_points(3, 7, 2, 1000)
    reference = CubicSpline(points[:, 0], points[:, 1], bc_type="natural")
    uniform = sample(build(ControlCurve(points), CurveSpec("natural", "clamped")), UNEVEN_SAMPLES)
    assert np.abs(uniform[:, 1] - reference(uniform[:, 0])).max() > 1e-2 * np.abs(points[:, 1]).max()


@pytest.mark.parametrize("ends", ["open", "double", "clamped"])
@pytest.mark.parametrize("seed, n, dims, spread", UNEVEN_SETS)
def test_monotone_over_x_matches_scipy_pchip(seed, n, dims, spread, ends):
    points = uneven_points(seed, n, dims, spread)
    curve, samples = over_x(points, "monotone", ends)
    np.testing.assert_array_equal(curve.breaks, points[:, 0])  # t = x (with uniform knots t = x - x_0)
    reference = PchipInterpolator(points[:, 0], points[:, 1:])
    size = float(np.max(np.abs(points[:, 1:])))
    np.testing.assert_allclose(samples[:, 1:], reference(samples[:, 0]), rtol=0, atol=1e-12 * size)
    uniform = sample(build(ControlCurve(points), CurveSpec("monotone", ends)), UNEVEN_SAMPLES)
    np.testing.assert_array_equal(samples, uniform)  # the same curve whatever --knots says


@pytest.mark.parametrize("seed, n, dims, spread", UNEVEN_SETS)
def test_hermite_over_x_matches_scipy_cubic_hermite_spline_with_the_slopes(seed, n, dims, spread):
    points = uneven_points(seed, n, dims, spread)
    tangents = random_tangents(seed, n, dims)
    tangents[:, 0] = np.where(np.abs(tangents[:, 0]) < 0.1, 0.1, tangents[:, 0])  # any dx but 0
    curve = build(ControlCurve(points, tangents), CurveSpec("hermite", "clamped", knots="x"))
    samples = sample(curve, UNEVEN_SAMPLES)
    slopes = tangents[:, 1:] / tangents[:, :1]  # a tangent (dx, dy) is the slope dy/dx
    assert_agrees_with(samples, points, CubicHermiteSpline(points[:, 0], points[:, 1:], slopes))


@pytest.mark.parametrize("tension", [-0.5, 0.0, 0.5])
@pytest.mark.parametrize("ends", ["double", "clamped", "zero"])
@pytest.mark.parametrize("seed, n, dims, spread", UNEVEN_SETS[1:])
def test_cardinal_over_x_matches_scipy_cubic_hermite_spline_with_its_slopes(seed, n, dims, spread, ends, tension):
    # docs/reference.md sections 2-3: m_k = (1 - t)(y_{k+1} - y_{k-1}) / (x_{k+1} - x_{k-1}) with a phantom
    # one knot interval beyond each end, x_{-1} = 2 x_0 - x_1, y_{-1} = y_0 (double, clamped) or y_1 (zero).
    points = uneven_points(seed, n, dims, spread)
    x, y = points[:, 0], points[:, 1:]
    before, after = (y[0], y[-1]) if ends != "zero" else (y[1], y[-2])
    xs = np.concatenate([[2 * x[0] - x[1]], x, [2 * x[-1] - x[-2]]])
    ys = np.vstack([before, y, after])
    slopes = (1.0 - tension) * (ys[2:] - ys[:-2]) / (xs[2:] - xs[:-2])[:, None]
    _, samples = over_x(points, "cardinal", ends, tension)
    assert_agrees_with(samples, points, CubicHermiteSpline(x, y, slopes))
