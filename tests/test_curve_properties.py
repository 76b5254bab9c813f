"""Properties of built and sampled curves (docs/reference.md sections 2-4), measured numerically.

Every expectation comes from the tables of docs/reference.md (with uniform knots and with
--knots x) or the lecture's mathematics;
continuity is measured on the built curves through PiecewiseCubic.evaluate.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from spline_cli.common.errors import DataError
from spline_cli.common.names import END_POLICIES
from spline_cli.common.registry import TYPES as REGISTRY
from spline_cli.common.registry import refusal
from spline_cli.curves.plan import CurveSpec, build
from spline_cli.model.control import ControlCurve
from spline_cli.sampling.uniform import sample

#: Every curve type and end policy the registry knows: a new type gets every shared check below.
TYPES = list(REGISTRY)
ENDS = list(END_POLICIES)
INTERPOLATING = [kind for kind in TYPES if kind != "bspline"]
#: Types that take any points (monotone needs strictly increasing x: tests/test_families.py checks it on its own).
ANY_POINTS = [kind for kind in TYPES if kind != "monotone"]
FOUR_POINT_TYPES = ["cardinal", "catmull-rom", "bspline"]
SAMPLES = 8

#: docs/reference.md section 3: segments for n points.  None: the combination is refused.
SEGMENTS = {
    ("cardinal", "open"): lambda n: n - 3,
    ("cardinal", "double"): lambda n: n - 1,
    ("cardinal", "clamped"): lambda n: n - 1,
    ("cardinal", "closed"): lambda n: n,
    ("catmull-rom", "open"): lambda n: n - 3,
    ("catmull-rom", "double"): lambda n: n - 1,
    ("catmull-rom", "clamped"): lambda n: n - 1,
    ("catmull-rom", "closed"): lambda n: n,
    ("bspline", "open"): lambda n: n - 3,
    ("bspline", "double"): lambda n: n - 1,
    ("bspline", "clamped"): lambda n: n + 1,
    ("bspline", "closed"): lambda n: n,
    ("hermite", "open"): lambda n: n - 1,
    ("hermite", "double"): lambda n: n - 1,
    ("hermite", "clamped"): lambda n: n - 1,
    ("hermite", "closed"): lambda n: n,
    ("linear", "open"): lambda n: n - 1,
    ("linear", "double"): lambda n: n - 1,
    ("linear", "clamped"): lambda n: n - 1,
    ("linear", "closed"): lambda n: n,
    ("polynomial", "open"): lambda n: n - 1,
    ("polynomial", "double"): lambda n: n - 1,
    ("polynomial", "clamped"): lambda n: n - 1,
    ("polynomial", "closed"): None,
    ("natural", "open"): lambda n: n - 1,
    ("natural", "double"): lambda n: n - 1,
    ("natural", "clamped"): lambda n: n - 1,
    ("natural", "closed"): lambda n: n,
    ("monotone", "open"): lambda n: n - 1,
    ("monotone", "double"): lambda n: n - 1,
    ("monotone", "clamped"): lambda n: n - 1,
    ("monotone", "closed"): None,
    # zero end tangents (d3-shape's): for the types that compute their own tangents
    ("cardinal", "zero"): lambda n: n - 1,
    ("catmull-rom", "zero"): lambda n: n - 1,
    ("natural", "zero"): lambda n: n - 1,
    ("monotone", "zero"): lambda n: n - 1,
    ("hermite", "zero"): None,
    ("bspline", "zero"): None,
    ("polynomial", "zero"): None,
    ("linear", "zero"): None,
}

#: docs/reference.md section 3, with --knots x (curves y(x)): segments for n points.  None: refused.
#: closed over x is periodic, the last point repeating the first one a period later: n - 1 segments.
SEGMENTS_OVER_X = {
    **{(kind, ends): None for kind in ("catmull-rom", "bspline", "polynomial") for ends in END_POLICIES},
    ("cardinal", "open"): lambda n: n - 3,
    **{("cardinal", ends): (lambda n: n - 1) for ends in ("double", "clamped", "closed", "zero")},
    **{("natural", ends): (lambda n: n - 1) for ends in END_POLICIES},
    **{(kind, ends): (lambda n: n - 1) for kind in ("hermite", "linear") for ends in ("open", "double", "clamped")},
    **{(kind, ends): None for kind in ("hermite", "linear") for ends in ("closed", "zero")},
    **{("monotone", ends): (lambda n: n - 1) for ends in ("open", "double", "clamped", "zero")},
    ("monotone", "closed"): None,
}
TABLES = {"uniform": SEGMENTS, "x": SEGMENTS_OVER_X}

#: docs/reference.md section 3: at least 2 points, 4 for open cardinal, catmull-rom and bspline, 3 for closed.
MINIMUM_POINTS = {
    (t, e): 3 if e == "closed" else 4 if (e == "open" and t in FOUR_POINT_TYPES) else 2 for t in TYPES for e in ENDS
}

ALLOWED = [(t, e) for (t, e), count in SEGMENTS.items() if count is not None]


def random_points(seed: int, n: int, dims: int = 2) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-10.0, 10.0, size=(n, dims))


@pytest.mark.parametrize("knots", ["uniform", "x"])
def test_the_registry_agrees_with_the_reference_table(knots):
    """Segment counts and refusals of every type x end policy, as the reference states them."""
    table = TABLES[knots]
    assert set(table) == {(kind, ends) for kind in TYPES for ends in ENDS}
    for (kind, ends), count in table.items():
        if count is None:
            assert refusal(kind, ends, knots) is not None, (kind, ends)
        else:
            assert refusal(kind, ends, knots) is None, (kind, ends)
            assert [REGISTRY[kind].segment_count(ends, n, knots) for n in (4, 5, 9)] == [count(n) for n in (4, 5, 9)]


def make_curve(
    points: np.ndarray,
    curve_type: str,
    ends: str,
    tension: float = 0.0,
    alpha: float = 0.5,
    tangents: np.ndarray | None = None,
    knots: str = "uniform",
):
    if curve_type == "hermite" and tangents is None:
        tangents = np.random.default_rng(len(points)).normal(size=points.shape) * 3.0
    if curve_type == "monotone" or knots == "x":  # a function of x: the same values, the x in increasing order
        points = np.array(points, dtype=float)
        points[:, 0] = np.sort(points[:, 0])
        if ends == "closed":  # periodic over x: the last point repeats the first y, a period later
            points[-1, 1:] = points[0, 1:]
    control = ControlCurve(np.asarray(points, dtype=float), tangents)
    return build(control, CurveSpec(curve_type, ends, tension, alpha, knots))


def size_of(points: np.ndarray) -> float:
    """Bounding-box diagonal."""
    return float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))


def interpolated_points(points: np.ndarray, curve_type: str, ends: str, knots: str = "uniform") -> np.ndarray:
    """Control points an interpolating curve passes through, in order, at samples 0, N, 2N, ...
    (SPEC 2-3: open four-point curves start at p_1 and end at p_{n-2}; closed ones return to p_0,
    except over x, where the last point is the first one a period later)."""
    if ends == "open" and curve_type in FOUR_POINT_TYPES:
        return points[1:-1]
    if ends == "closed" and knots == "uniform":
        return np.concatenate([points, points[:1]])
    return points


def over_x_points(points: np.ndarray, ends: str) -> np.ndarray:
    """The points as make_curve hands them to a curve over x (x sorted; closed: one period)."""
    points = np.array(points, dtype=float)
    points[:, 0] = np.sort(points[:, 0])
    if ends == "closed":
        points[-1, 1:] = points[0, 1:]
    return points


def curve_cases(types, ends=ENDS, alphas=(0.0, 0.5, 1.0), knots=("uniform", "x")):
    """(type, ends, alpha, knots) for the allowed combinations, catmull-rom for every alpha."""
    cases = []
    for placement in knots:
        for curve_type in types:
            for policy in ends:
                if TABLES[placement][(curve_type, policy)] is None:
                    continue
                for alpha in alphas if curve_type == "catmull-rom" else (0.5,):
                    name = f"{curve_type}-{policy}-a{alpha:g}" + ("-over-x" if placement == "x" else "")
                    cases.append(pytest.param(curve_type, policy, alpha, placement, id=name))
    return cases


# --- Segment and sample counts (docs/reference.md section 3, 4) -------------------------------------------------------


@pytest.mark.parametrize("n", [4, 5, 9])
@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(TYPES))
def test_segment_count_matches_spec_table(curve_type, ends, alpha, knots, n):
    curve = make_curve(random_points(n, n), curve_type, ends, alpha=alpha, knots=knots)
    assert curve.segment_count == TABLES[knots][(curve_type, ends)](n)


@pytest.mark.parametrize("samples_per_segment", [1, 3, 16])
@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(TYPES))
def test_sample_count_is_segments_times_samples_plus_one(curve_type, ends, alpha, knots, samples_per_segment):
    n = 6
    curve = make_curve(random_points(1, n), curve_type, ends, alpha=alpha, knots=knots)
    expected = TABLES[knots][(curve_type, ends)](n) * samples_per_segment + 1
    assert sample(curve, samples_per_segment).shape == (expected, 2)


@pytest.mark.parametrize("ends", ["open", "double", "clamped"])
def test_polynomial_closed_is_a_data_error(ends):
    points = random_points(2, 5)
    make_curve(points, "polynomial", ends)  # allowed
    with pytest.raises(DataError):
        make_curve(points, "polynomial", "closed")


@pytest.mark.parametrize("curve_type, ends, knots",
                         [(t, e, "uniform") for t, e in ALLOWED] + [(t, e, "x") for (t, e), count in
                                                                      SEGMENTS_OVER_X.items() if count is not None])
def test_too_few_points_is_a_data_error(curve_type, ends, knots):
    needed = MINIMUM_POINTS[(curve_type, ends)]  # the same with --knots x
    make_curve(random_points(3, needed), curve_type, ends, knots=knots)  # enough
    with pytest.raises(DataError):
        make_curve(random_points(3, needed - 1), curve_type, ends, knots=knots)


# --- Interpolation and end points ----------------------------------------------------------------


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(INTERPOLATING))
def test_interpolating_types_pass_through_every_control_point(curve_type, ends, alpha, knots, dims):
    points = random_points(11, 7, dims)
    if curve_type == "monotone" or knots == "x":
        points = over_x_points(points, ends)
    samples = sample(make_curve(points, curve_type, ends, alpha=alpha, knots=knots), SAMPLES)
    np.testing.assert_array_equal(samples[::SAMPLES], interpolated_points(points, curve_type, ends, knots))


@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(TYPES, ends=["closed"], knots=("uniform",)))
def test_closed_curve_ends_exactly_where_it_starts(curve_type, ends, alpha, knots):
    points = random_points(12, 6)
    curve = make_curve(points, curve_type, ends, alpha=alpha)
    samples = sample(curve, SAMPLES)
    np.testing.assert_array_equal(samples[-1], samples[0])
    # and the last segment itself really arrives there
    last = curve.evaluate(np.array([curve.segment_count - 1]), np.array([1.0]))[0]
    np.testing.assert_allclose(last, samples[0], rtol=0, atol=1e-12 * size_of(points))


@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(TYPES, ends=["closed"], knots=("x",)))
def test_closed_over_x_is_periodic_and_ends_on_the_repeated_point(curve_type, ends, alpha, knots):
    # docs/reference.md section 3: closed over x is periodic in x, not a loop in the plane.
    points = over_x_points(random_points(12, 6), ends)
    curve = make_curve(points, curve_type, ends, alpha=alpha, knots=knots)
    assert not curve.closed
    np.testing.assert_array_equal(sample(curve, SAMPLES)[-1], points[-1])
    last = curve.segment_count - 1
    orders = (1, 2) if curve_type == "natural" else (1,)
    for order in orders:  # y and its derivatives in x agree at both ends of the period
        start = curve.derivative(np.array([0]), np.array([0.0]), order)[0]
        end = curve.derivative(np.array([last]), np.array([1.0]), order)[0]
        np.testing.assert_allclose(end, start, rtol=0, atol=1e-11 * max(1.0, float(np.abs(start).max())))


@pytest.mark.parametrize("dims", [2, 3])
def test_clamped_bspline_starts_at_first_and_ends_at_last_point(dims):
    points = random_points(13, 6, dims)
    samples = sample(make_curve(points, "bspline", "clamped"), SAMPLES)
    np.testing.assert_allclose(samples[0], points[0], rtol=0, atol=1e-14 * size_of(points))
    np.testing.assert_allclose(samples[-1], points[-1], rtol=0, atol=1e-14 * size_of(points))


def assert_on_line_segment(samples: np.ndarray, start: np.ndarray, stop: np.ndarray, tolerance: float) -> None:
    """Every sample lies on the straight piece start -> stop."""
    direction = stop - start
    along = (samples - start) @ direction / (direction @ direction)
    nearest = start + along[:, None] * direction
    np.testing.assert_allclose(samples, nearest, rtol=0, atol=tolerance)
    assert (along >= -1e-12).all() and (along <= 1 + 1e-12).all()


@pytest.mark.parametrize("dims", [2, 3])
def test_clamped_bspline_end_segments_lie_on_the_end_lines(dims):
    points = random_points(14, 7, dims)
    curve = make_curve(points, "bspline", "clamped")
    samples = sample(curve, SAMPLES)
    tolerance = 1e-12 * size_of(points)
    assert_on_line_segment(samples[: SAMPLES + 1], points[0], points[1], tolerance)
    assert_on_line_segment(samples[-SAMPLES - 1 :], points[-2], points[-1], tolerance)


def test_clamped_bspline_second_segment_is_not_straight():
    # The end-line test above must be able to fail: the next segment curves.
    points = random_points(14, 7)
    samples = sample(make_curve(points, "bspline", "clamped"), SAMPLES)
    with pytest.raises(AssertionError):
        assert_on_line_segment(samples[SAMPLES : 2 * SAMPLES + 1], points[0], points[1], 1e-12 * size_of(points))


@pytest.mark.parametrize("dims", [2, 3])
def test_double_bspline_does_not_reach_the_end_points(dims):
    points = random_points(15, 6, dims)
    samples = sample(make_curve(points, "bspline", "double"), SAMPLES)
    # The lecture's P(0) = (p_{k-1} + 4 p_k + p_{k+1}) / 6 with p_{-1} = p_0.
    np.testing.assert_allclose(samples[0], (5 * points[0] + points[1]) / 6, atol=1e-12 * size_of(points))
    np.testing.assert_allclose(samples[-1], (5 * points[-1] + points[-2]) / 6, atol=1e-12 * size_of(points))
    # the curve starts a sixth of the way towards p_1 and never touches p_0 (nor p_{n-1})
    assert np.linalg.norm(samples - points[0], axis=1).min() > 1e-3 * size_of(points)
    assert np.linalg.norm(samples - points[-1], axis=1).min() > 1e-3 * size_of(points)


@pytest.mark.parametrize("ends", REGISTRY["cardinal"].ends)
def test_tension_one_gives_straight_segments(ends):
    points = random_points(16, 7)
    curve = make_curve(points, "cardinal", ends, tension=1.0)
    samples = sample(curve, SAMPLES)
    walked = interpolated_points(points, "cardinal", ends)
    for k in range(curve.segment_count):
        piece = samples[k * SAMPLES : (k + 1) * SAMPLES + 1]
        assert_on_line_segment(piece, walked[k], walked[k + 1], 1e-12 * size_of(points))


@pytest.mark.parametrize("ends", ["open", "closed"])
@pytest.mark.parametrize("n", [4, 7])
def test_catmull_rom_alpha_zero_equals_cardinal_tension_zero(ends, n):
    points = random_points(17 + n, n)
    catmull = sample(make_curve(points, "catmull-rom", ends, alpha=0.0), SAMPLES)
    cardinal = sample(make_curve(points, "cardinal", ends, tension=0.0), SAMPLES)
    np.testing.assert_allclose(catmull, cardinal, rtol=0, atol=1e-12 * size_of(points))


@pytest.mark.parametrize("alpha", [0.5, 1.0])
def test_catmull_rom_alpha_positive_differs_from_cardinal(alpha):
    # Uneven spacing makes centripetal and chordal curves differ from uniform ones.
    points = np.array([[0.0, 0.0], [1.0, 0.2], [5.0, 3.0], [5.5, 3.1], [9.0, -1.0], [9.2, 0.0]])
    catmull = sample(make_curve(points, "catmull-rom", "open", alpha=alpha), SAMPLES)
    cardinal = sample(make_curve(points, "cardinal", "open"), SAMPLES)
    assert np.abs(catmull - cardinal).max() > 1e-3


# --- Continuity measured at the joints -----------------------------------------------------------


def joint_derivatives(curve, derivative: int, global_parameter: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """d^j/du^j (or d^j/dt^j) at u = 1 of segment k and at u = 0 of the next segment, for every
    joint (including the wrap-around joint of a closed curve): two arrays (joints, dims)."""
    count = curve.segment_count
    left = np.arange(count if curve.closed else count - 1)
    right = (left + 1) % count
    before = curve.evaluate(left, np.ones(len(left)), derivative)
    after = curve.evaluate(right, np.zeros(len(right)), derivative)
    if global_parameter:
        intervals = np.diff(np.asarray(curve.breaks, dtype=float))
        before = before / intervals[left, None] ** derivative
        after = after / intervals[right, None] ** derivative
    return before, after


def assert_continuous(curve, derivative: int, points: np.ndarray, global_parameter: bool = False) -> None:
    before, after = joint_derivatives(curve, derivative, global_parameter)
    scale = max(1.0, np.abs(before).max(), np.abs(after).max(), size_of(points))
    np.testing.assert_allclose(before, after, rtol=0, atol=1e-11 * scale)


C1_CASES = curve_cases(["hermite", "cardinal", "catmull-rom", "bspline", "natural", "monotone"],
                       alphas=(0.0, 0.5, 1.0))


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("curve_type, ends, alpha, knots", C1_CASES)
def test_c1_continuity_at_every_joint(curve_type, ends, alpha, knots, dims):
    points = random_points(21, 8, dims)
    curve = make_curve(points, curve_type, ends, alpha=alpha, knots=knots)
    over_t = curve_type in ("catmull-rom", "monotone") or knots == "x"  # continuous in t, not in u
    for derivative in (0, 1):
        assert_continuous(curve, derivative, points, global_parameter=over_t)


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(["natural"]))
def test_natural_c2_continuity_at_every_joint(curve_type, ends, alpha, knots, dims):
    points = random_points(28, 8, dims)
    curve = make_curve(points, curve_type, ends, alpha=alpha, knots=knots)
    for derivative in (0, 1, 2):
        assert_continuous(curve, derivative, points, global_parameter=knots == "x")


@pytest.mark.parametrize("tension", [-0.5, 0.5, 1.0])
@pytest.mark.parametrize("ends", REGISTRY["cardinal"].ends)
def test_cardinal_c1_for_every_tension(ends, tension):
    points = random_points(22, 8)
    curve = make_curve(points, "cardinal", ends, tension=tension)
    for derivative in (0, 1):
        assert_continuous(curve, derivative, points)


@pytest.mark.parametrize("alpha", [0.5, 1.0])
def test_catmull_rom_is_not_c1_in_the_local_parameter(alpha):
    # Continuity holds in the global knot parameter t, not in u: the measurement distinguishes them.
    points = np.array([[0.0, 0.0], [1.0, 0.2], [5.0, 3.0], [5.5, 3.1], [9.0, -1.0], [9.2, 0.0]])
    curve = make_curve(points, "catmull-rom", "clamped", alpha=alpha)
    with pytest.raises(AssertionError):
        assert_continuous(curve, 1, points, global_parameter=False)


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("ends", REGISTRY["bspline"].ends)
def test_bspline_c2_continuity_at_every_joint(ends, dims):
    points = random_points(23, 8, dims)
    curve = make_curve(points, "bspline", ends)
    for derivative in (0, 1, 2):
        assert_continuous(curve, derivative, points)


@pytest.mark.parametrize("ends", REGISTRY["cardinal"].ends)
def test_cardinal_is_not_c2(ends):
    # The C2 measurement must be able to fail: a cardinal spline's curvature jumps.
    points = random_points(24, 8)
    curve = make_curve(points, "cardinal", ends)
    with pytest.raises(AssertionError):
        assert_continuous(curve, 2, points)


@pytest.mark.parametrize("ends", REGISTRY["linear"].ends)
def test_linear_is_c0_only(ends):
    points = random_points(25, 6)
    curve = make_curve(points, "linear", ends)
    assert_continuous(curve, 0, points)
    with pytest.raises(AssertionError):
        assert_continuous(curve, 1, points)


@pytest.mark.parametrize("ends", REGISTRY["hermite"].ends)
def test_hermite_derivatives_are_the_given_tangents(ends):
    points = random_points(26, 6)
    tangents = random_points(27, 6)
    curve = make_curve(points, "hermite", ends, tangents=tangents)
    count = curve.segment_count
    starts = curve.evaluate(np.arange(count), np.zeros(count), 1)
    ends_ = curve.evaluate(np.arange(count), np.ones(count), 1)
    np.testing.assert_allclose(starts, tangents[np.arange(count)], atol=1e-12)
    np.testing.assert_allclose(ends_, tangents[(np.arange(count) + 1) % len(points)], atol=1e-12)


# --- Convex hull of the B-spline -----------------------------------------------------------------


def bspline_windows(points: np.ndarray, ends: str) -> np.ndarray:
    """The four control points of each B-spline segment, from SPEC 3's end policies."""
    n = len(points)
    indices = {
        "open": range(0, n),
        "double": range(-1, n + 1),
        "clamped": range(-2, n + 2),
        "closed": range(-1, n + 2),
    }[ends]
    wrap = (lambda i: i % n) if ends == "closed" else (lambda i: min(max(i, 0), n - 1))
    padded = points[[wrap(i) for i in indices]]
    return np.stack([padded[k : k + 4] for k in range(len(padded) - 3)])


def assert_in_convex_hull(samples: np.ndarray, corners: np.ndarray, tolerance: float) -> None:
    """Every sample lies in the convex hull of the corners.  Repeated end points make some
    windows degenerate (a triangle in 3-D, a segment): the test then works in the corners'
    affine hull, checking first that the samples do not leave it."""
    distinct = np.unique(corners, axis=0)
    centre = distinct.mean(axis=0)
    _, singular, directions = np.linalg.svd(distinct - centre)
    rank = int((singular > 1e-9 * max(1.0, singular.max())).sum())
    basis = directions[:rank]
    offsets = samples - centre
    np.testing.assert_allclose(offsets @ basis.T @ basis, offsets, rtol=0, atol=tolerance)
    if rank == 0:
        return
    flat_samples, flat_corners = offsets @ basis.T, (distinct - centre) @ basis.T
    if rank == 1:
        assert (flat_samples >= flat_corners.min() - tolerance).all()
        assert (flat_samples <= flat_corners.max() + tolerance).all()
        return
    hull = ConvexHull(flat_corners)
    # hull.equations: rows [normal, offset] with normal . x + offset <= 0 inside
    distance = flat_samples @ hull.equations[:, :-1].T + hull.equations[:, -1]
    assert (distance <= tolerance).all(), distance.max()


@pytest.mark.parametrize("dims", [2, 3])
@pytest.mark.parametrize("ends", ["open", "double", "closed"])
@pytest.mark.parametrize("seed", [31, 32, 33])
def test_bspline_samples_lie_in_their_segments_convex_hull(seed, ends, dims):
    points = random_points(seed, 9, dims)
    curve = make_curve(points, "bspline", ends)
    samples = sample(curve, 16)
    windows = bspline_windows(points, ends)
    assert len(windows) == curve.segment_count
    for k, corners in enumerate(windows):
        assert_in_convex_hull(samples[k * 16 : (k + 1) * 16 + 1], corners, 1e-12 * size_of(points))


@pytest.mark.parametrize("dims", [2, 3])
def test_bspline_clamped_samples_lie_in_their_segments_convex_hull(dims):
    points = random_points(34, 9, dims)
    curve = make_curve(points, "bspline", "clamped")
    samples = sample(curve, 16)
    windows = bspline_windows(points, "clamped")
    assert len(windows) == curve.segment_count
    for k, corners in enumerate(windows):
        assert_in_convex_hull(samples[k * 16 : (k + 1) * 16 + 1], corners, 1e-12 * size_of(points))


def test_cardinal_leaves_its_segments_convex_hull():
    # The hull check must be able to fail: a loose cardinal spline overshoots.
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 1.0], [2.0, 0.0], [3.0, 0.0]])
    curve = make_curve(points, "cardinal", "open", tension=-1.0)
    samples = sample(curve, 16)
    windows = bspline_windows(points, "open")
    with pytest.raises(AssertionError):
        for k, corners in enumerate(windows):
            assert_in_convex_hull(samples[k * 16 : (k + 1) * 16 + 1], corners, 1e-12)


# --- Degenerate and extreme input ----------------------------------------------------------------

COINCIDENT = {
    "repeated-inside": np.array([[0.0, 0.0], [1.0, 2.0], [1.0, 2.0], [3.0, 1.0], [4.0, 4.0], [5.0, 0.0]]),
    "repeated-ends": np.array([[0.0, 0.0], [0.0, 0.0], [2.0, 1.0], [3.0, 3.0], [4.0, 0.0], [4.0, 0.0]]),
    "triple": np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [2.0, 0.0], [3.0, 2.0]]),
    "all-identical": np.full((5, 2), 3.25),
}


@pytest.mark.parametrize("shape", list(COINCIDENT))
@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(ANY_POINTS, knots=("uniform",)))
def test_coincident_points_give_finite_output(curve_type, ends, alpha, knots, shape):
    points = COINCIDENT[shape]
    samples = sample(make_curve(points, curve_type, ends, alpha=alpha), SAMPLES)
    assert np.isfinite(samples).all()
    if shape == "all-identical" and curve_type != "hermite":  # hermite's tangents still move it
        np.testing.assert_allclose(samples, 3.25, rtol=0, atol=1e-12)


@pytest.mark.parametrize("shape", list(COINCIDENT))
@pytest.mark.parametrize("curve_type, ends, alpha, knots",
                         curve_cases([kind for kind in INTERPOLATING if kind in ANY_POINTS], knots=("uniform",)))
def test_coincident_points_still_pass_through_every_point(curve_type, ends, alpha, knots, shape):
    points = COINCIDENT[shape]
    samples = sample(make_curve(points, curve_type, ends, alpha=alpha), SAMPLES)
    np.testing.assert_array_equal(samples[::SAMPLES], interpolated_points(points, curve_type, ends))


@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(TYPES))
def test_huge_offsets_keep_the_wiggle_shape(curve_type, ends, alpha, knots):
    rng = np.random.default_rng(41)
    # wiggles on a grid of 1/8, exactly representable next to 1e15 (whose spacing is 1/8)
    wiggles = rng.integers(0, 800, size=(7, 2)) / 8.0
    tangents = rng.integers(-80, 80, size=(7, 2)) / 8.0
    tangents[tangents[:, 0] == 0.0, 0] = 0.125  # over x a tangent is a slope dy/dx: dx != 0
    offset = np.array([1e15, -1e15])
    far = sample(make_curve(offset + wiggles, curve_type, ends, alpha=alpha, tangents=tangents, knots=knots), SAMPLES)
    near = sample(make_curve(wiggles, curve_type, ends, alpha=alpha, tangents=tangents, knots=knots), SAMPLES)
    # one rounding to the spacing of 1e15 is all the far curve may lose
    np.testing.assert_allclose(far - offset, near, rtol=0, atol=np.spacing(1e15))


def test_polynomial_with_200_points_gives_finite_output():
    points = random_points(51, 200)
    samples = sample(make_curve(points, "polynomial", "clamped"), 4)
    assert samples.shape == (199 * 4 + 1, 2)
    assert np.isfinite(samples).all()
    np.testing.assert_array_equal(samples[::4], points)


@pytest.mark.parametrize("factor", [1e-200, 3.0, 1e200])
@pytest.mark.parametrize("curve_type, ends, alpha, knots", curve_cases(TYPES))
def test_scaling_the_points_scales_the_curve(curve_type, ends, alpha, knots, factor):
    # Every type is scale-equivariant (Catmull-Rom knots all scale by factor^alpha), also where
    # squared chord lengths would overflow or underflow.
    points = random_points(42, 7)
    tangents = random_points(43, 7)
    scaled = sample(make_curve(points * factor, curve_type, ends, alpha=alpha, tangents=tangents * factor,
                               knots=knots), SAMPLES)
    plain = sample(make_curve(points, curve_type, ends, alpha=alpha, tangents=tangents, knots=knots), SAMPLES)
    np.testing.assert_allclose(scaled, plain * factor, rtol=0, atol=1e-12 * size_of(points) * factor)
