"""Build a piecewise curve from control points: one small builder per type.

Each builder turns a ControlCurve into the common representation
(PiecewiseCubic, or BarycentricPolynomial for the direct approach).  The end
policies are small variations of one thing: how the point list is padded
before it is cut into windows of four (``pad_points``).

Translation commutativity (blending functions sum to 1) lets every segment be
computed in coordinates relative to its own point p_k, with p_k added back to
the constant coefficient: the curve then starts exactly on p_k, and huge
offsets (1e15 + small wiggles) keep their small details.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .basis import BSPLINE_SCALE, M_BSpline, M_Cardinal, M_Hermite, apply_basis, cardinal_scale
from .errors import DataError
from .model import BarycentricPolynomial, ControlCurve, PiecewiseCubic

CURVE_TYPES = ("hermite", "cardinal", "catmull-rom", "bspline", "polynomial", "linear")
END_POLICIES = ("open", "double", "clamped", "closed")
#: Above this many points the direct approach warns that it oscillates.
POLYNOMIAL_WARN_POINTS = 20


@dataclass(frozen=True)
class CurveSpec:
    """How to build a curve: the options of SPEC sections 2 and 3."""

    curve_type: str = "cardinal"
    ends: str = "clamped"
    tension: float = 0.0
    alpha: float = 0.5


def minimum_points(curve_type: str, ends: str) -> int:
    """Fewest control points a type needs under an end policy (SPEC 3)."""
    if ends == "closed":
        return 3
    if ends == "open" and curve_type in ("cardinal", "catmull-rom", "bspline"):
        return 4
    return 2


def segment_count(curve_type: str, ends: str, n: int) -> int:
    """Number of segments for n control points (SPEC section 3)."""
    if curve_type in ("cardinal", "catmull-rom", "bspline"):
        if ends == "open":
            return n - 3
        if ends == "closed":
            return n
        if ends == "clamped" and curve_type == "bspline":
            return n + 1
        return n - 1
    if ends == "closed":
        return n
    return n - 1


def pad_points(points: np.ndarray, ends: str, repeat: int = 1, reflect: bool = False) -> np.ndarray:
    """Extend the points so that windows of four give every segment.

    open: as they are; closed: loop around (indices modulo n);
    otherwise each end point is repeated ``repeat`` more times ("double up
    end points"), or with ``reflect`` replaced by a phantom point reflected
    through it (p_{-1} = 2 p_0 - p_1).
    """
    if ends == "open":
        return points
    if ends == "closed":
        return np.concatenate([points[-1:], points, points[:2]])
    if reflect:
        before = 2.0 * points[0] - points[1]
        after = 2.0 * points[-1] - points[-2]
        return np.concatenate([before[None], points, after[None]])
    first = np.repeat(points[:1], repeat, axis=0)
    last = np.repeat(points[-1:], repeat, axis=0)
    return np.concatenate([first, points, last])


def windows(padded: np.ndarray) -> np.ndarray:
    """Sliding windows of four points, relative to each window's p_k.

    padded: (n, dims) -> local geometry (n - 3, 4, dims) and origins (n - 3, dims).
    """
    view = np.lib.stride_tricks.sliding_window_view(padded, 4, axis=0)  # (n-3, D, 4)
    geometry = np.swapaxes(view, 1, 2)
    origin = geometry[:, 1, :]
    return geometry - origin[:, None, :], origin.copy()


def cubic_from_windows(
    matrix: np.ndarray, padded: np.ndarray, scale: float, closed: bool
) -> PiecewiseCubic:
    """Segments [u^3 u^2 u 1] . M / scale . G_k for every window of four.

    The end point is the constant term of one more window, so it is the
    exact value the next segment would start with.
    """
    local, origin = windows(padded)
    coeffs = apply_basis(matrix, local)
    if scale != 1.0:
        coeffs /= scale
    coeffs[:, 3] += origin
    tail = np.concatenate([padded[-3:], padded[-1:]])
    tail_local, tail_origin = windows(tail)
    end = apply_basis(matrix, tail_local)[0, 3]
    if scale != 1.0:
        end = end / scale
    end = end + tail_origin[0]
    breaks = np.arange(coeffs.shape[0] + 1, dtype=float)
    return PiecewiseCubic(coeffs, breaks, end, closed)


def hermite_segments(
    starts: np.ndarray, ends_: np.ndarray, start_tangents: np.ndarray, end_tangents: np.ndarray
) -> np.ndarray:
    """Coefficients of [u^3 u^2 u 1] . M_Hermite . [p_k, p_{k+1}, D_k, D_{k+1}],
    computed relative to p_k: (segments, 4, dims)."""
    geometry = np.stack(
        [np.zeros_like(starts), ends_ - starts, start_tangents, end_tangents], axis=1
    )
    coeffs = apply_basis(M_Hermite, geometry)
    coeffs[:, 3] += starts
    return coeffs


def _successors(points: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Indices of each segment's first and second point."""
    n = points.shape[0]
    first = np.arange(n if closed else n - 1)
    return first, (first + 1) % n


def build_hermite(curve: ControlCurve, spec: CurveSpec) -> PiecewiseCubic:
    if curve.tangents is None:
        raise DataError("hermite needs tangents (dx, dy columns or a JSON \"tangents\" list)")
    closed = spec.ends == "closed"
    first, second = _successors(curve.points, closed)
    points, tangents = curve.points, curve.tangents
    coeffs = hermite_segments(points[first], points[second], tangents[first], tangents[second])
    end = points[second[-1]].copy()
    return PiecewiseCubic(coeffs, np.arange(len(first) + 1, dtype=float), end, closed)


def build_linear(curve: ControlCurve, spec: CurveSpec) -> PiecewiseCubic:
    closed = spec.ends == "closed"
    first, second = _successors(curve.points, closed)
    starts = curve.points[first]
    coeffs = np.zeros((len(first), 4, curve.dims))
    coeffs[:, 2] = curve.points[second] - starts
    coeffs[:, 3] = starts
    end = curve.points[second[-1]].copy()
    return PiecewiseCubic(coeffs, np.arange(len(first) + 1, dtype=float), end, closed)


def build_cardinal(curve: ControlCurve, spec: CurveSpec) -> PiecewiseCubic:
    padded = pad_points(curve.points, spec.ends)
    matrix = M_Cardinal(cardinal_scale(spec.tension))
    return cubic_from_windows(matrix, padded, 1.0, spec.ends == "closed")


def build_bspline(curve: ControlCurve, spec: CurveSpec) -> PiecewiseCubic:
    # clamped triples the end points (d3's curveBasis): the curve starts at p_0.
    repeat = 2 if spec.ends == "clamped" else 1
    padded = pad_points(curve.points, spec.ends, repeat=repeat)
    return cubic_from_windows(M_BSpline, padded, BSPLINE_SCALE, spec.ends == "closed")


def _safe_divide(numerator: np.ndarray, denominator: np.ndarray) -> np.ndarray:
    """numerator / denominator with 0 where the denominator is 0 (a zero-length
    knot interval: the limit of the Catmull-Rom term is taken as 0)."""
    zero = denominator == 0.0
    return np.where(zero[:, None], 0.0, numerator / np.where(zero, 1.0, denominator)[:, None])


def chord_lengths(points: np.ndarray) -> np.ndarray:
    """|p_{i+1} - p_i| without overflow for huge coordinates: (n - 1,)."""
    delta = np.diff(points, axis=0)
    scale = np.max(np.abs(delta), axis=1)
    safe = np.where(scale == 0.0, 1.0, scale)
    return scale * np.sqrt(np.sum((delta / safe[:, None]) ** 2, axis=1))


def build_catmull_rom(curve: ControlCurve, spec: CurveSpec) -> PiecewiseCubic:
    alpha = spec.alpha
    if alpha == 0.0 and spec.ends in ("open", "closed"):
        # Uniform Catmull-Rom is the cardinal spline with t = 0 (SPEC 2).
        return build_cardinal(curve, CurveSpec("cardinal", spec.ends, 0.0))
    padded = pad_points(curve.points, spec.ends, reflect=True)
    chords = chord_lengths(padded)
    intervals = chords**alpha if alpha != 0.0 else np.ones_like(chords)
    local, origin = windows(padded)  # relative to p_k = window point 1
    p0, p2, p3 = local[:, 0], local[:, 2], local[:, 3]
    d01, d12, d23 = intervals[:-2], intervals[1:-1], intervals[2:]
    # Barry-Goldman / Catmull-Rom tangents for knots t0 < t1 < t2 < t3,
    # scaled to u in [0, 1] over [t1, t2] (p1 = 0 in local coordinates):
    # m1 = (p2 - p1) + d12 [(p1 - p0)/d01 - (p2 - p0)/(d01 + d12)]
    # m2 = (p2 - p1) + d12 [(p3 - p2)/d23 - (p3 - p1)/(d12 + d23)]
    scale = d12[:, None]
    m1 = p2 + scale * (_safe_divide(-p0, d01) - _safe_divide(p2 - p0, d01 + d12))
    m2 = p2 + scale * (_safe_divide(p3 - p2, d23) - _safe_divide(p3, d12 + d23))
    degenerate = (d12 == 0.0)[:, None]  # p_k == p_{k+1}: a single point
    m1 = np.where(degenerate, 0.0, m1)
    m2 = np.where(degenerate, 0.0, m2)
    coeffs = hermite_segments(origin, origin + p2, m1, m2)
    end = padded[-2].copy()
    breaks = np.concatenate([[0.0], np.cumsum(d12)]) if alpha != 0.0 else None
    if breaks is None:
        breaks = np.arange(coeffs.shape[0] + 1, dtype=float)
    return PiecewiseCubic(coeffs, breaks, end, spec.ends == "closed")


def barycentric_weights(count: int) -> np.ndarray:
    """Weights (-1)^i C(m-1, i) for equispaced nodes, divided by the largest
    so that they stay representable for thousands of points.

    log C(n, i) is summed from the ratios C(n, i) / C(n, i-1) = (n-i+1)/i.
    """
    n = count - 1
    steps = np.arange(1, count, dtype=float)
    log_binomial = np.concatenate([[0.0], np.cumsum(np.log((n - steps + 1.0) / steps))])
    magnitude = np.exp(log_binomial - log_binomial.max())
    signs = np.where(np.arange(count) % 2 == 0, 1.0, -1.0)
    return signs * magnitude


def build_polynomial(curve: ControlCurve, spec: CurveSpec) -> BarycentricPolynomial:
    if spec.ends == "closed":
        raise DataError("polynomial cannot be closed: the direct approach has no loop (use another --ends)")
    return BarycentricPolynomial(curve.points.copy(), barycentric_weights(curve.points.shape[0]))


BUILDERS = {
    "hermite": build_hermite,
    "cardinal": build_cardinal,
    "catmull-rom": build_catmull_rom,
    "bspline": build_bspline,
    "polynomial": build_polynomial,
    "linear": build_linear,
}


def build(curve: ControlCurve, spec: CurveSpec) -> PiecewiseCubic | BarycentricPolynomial:
    """Check the curve against the spec and build its piecewise form."""
    if spec.curve_type not in BUILDERS:
        raise DataError(f"unknown curve type {spec.curve_type!r}")
    if spec.ends not in END_POLICIES:
        raise DataError(f"unknown end policy {spec.ends!r}")
    n = curve.points.shape[0]
    needed = minimum_points(spec.curve_type, spec.ends)
    if n < needed:
        raise DataError(
            f"{spec.curve_type} with --ends {spec.ends} needs at least {needed} points, got {n}"
        )
    if spec.curve_type == "hermite" and curve.tangents is not None:
        if curve.tangents.shape != curve.points.shape:
            raise DataError(
                f"hermite needs one tangent per point: {curve.tangents.shape[0]} tangents"
                f" for {n} points"
            )
    with np.errstate(all="ignore"):
        result = BUILDERS[spec.curve_type](curve, spec)
    return result
