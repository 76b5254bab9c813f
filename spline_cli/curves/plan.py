"""Build a piecewise curve from control points: one small builder per type.

Every local type (the lecture's local control: a segment depends on a window
of four points, or two points and their tangents) is described by a
``LocalPlan``: how the end policy pads the point list, how wide a window is,
and one function turning a run of padded points into segment coefficients.
The end policies are small variations of one thing: the padding.

Because each segment depends on its own window only, a plan can build any
range of segments on its own: the converter streams a curve of any length in
chunks (``piece``), and the result is byte-identical to building it whole.

Translation commutativity (blending functions sum to 1) lets every segment be
computed in coordinates relative to its own point p_k, with p_k added back to
the constant coefficient: the curve then starts exactly on p_k, and huge
offsets (1e15 + small wiggles) keep their small details.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from spline_cli.model.basis import BSPLINE_SCALE, M_BSpline, M_Cardinal, M_Hermite, apply_basis, cardinal_scale
from spline_cli.common.errors import DataError
from spline_cli.model.barycentric import BarycentricPolynomial
from spline_cli.model.control import ControlCurve
from spline_cli.model.cubic import PiecewiseCubic
from spline_cli.common.names import CURVE_TYPES, END_POLICIES

#: Types for which --ends zero (zero end tangents, as d3-shape) is defined.
ZERO_END_TYPES = ("cardinal", "catmull-rom", "natural", "monotone")
#: Above this many points the direct approach warns that it oscillates.
POLYNOMIAL_WARN_POINTS = 20


@dataclass(frozen=True)
class CurveSpec:
    """How to build a curve: the options of docs/reference.md sections 2 and 3."""

    curve_type: str = "cardinal"
    ends: str = "clamped"
    tension: float = 0.0
    alpha: float = 0.5


def minimum_points(curve_type: str, ends: str) -> int:
    """Fewest control points a type needs under an end policy (docs/reference.md section 3)."""
    if ends == "closed":
        return 3
    if ends == "open" and curve_type in ("cardinal", "catmull-rom", "bspline"):
        return 4
    return 2


def segment_count(curve_type: str, ends: str, n: int) -> int:
    """Number of segments for n control points (docs/reference.md section 3)."""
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


# ------------------------------------------------------------- padding


@dataclass(frozen=True)
class Padding:
    """How an end policy extends the point list before it is cut into windows.

    before / after: rows added in front of p_0 and after p_{n-1};
    mode: ``loop`` (indices modulo n: "loop the spline around"), ``repeat``
    ("double up end points", tripled for a clamped B-spline), ``reflect``
    (a phantom point 2 p_0 - p_1 through each end point), or ``mirror``
    (p_{-1} = p_1, p_n = p_{n-2}: the tangent s (p_1 - p_{-1}) at p_0 is
    zero, d3-shape's end treatment; also for Catmull-Rom, where the mirrored
    knot interval equals the real one).
    """

    before: int = 0
    after: int = 0
    mode: str = "repeat"

    def rows(self, points: Any, start: int, stop: int) -> np.ndarray:
        """Rows start..stop-1 of the padded list, reading only those points."""
        n, dims = points.shape[0], points.shape[1]
        first, last = start - self.before, stop - self.before  # indices into points
        parts = []
        if first < 0:
            parts.append(self._outside(points, range(first, min(0, last)), dims))
        if last > 0 and first < n:
            parts.append(np.asarray(points[max(first, 0) : min(last, n)], dtype=float))
        if last > n:
            parts.append(self._outside(points, range(max(n, first), last), dims))
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    def _outside(self, points: Any, indices: range, dims: int) -> np.ndarray:
        """Padding rows for indices before 0 or past n - 1."""
        n = points.shape[0]
        rows = []
        for index in indices:
            if self.mode == "loop":
                rows.append(np.asarray(points[index % n], dtype=float))
            elif self.mode == "mirror":  # p_{-1} = p_1, p_n = p_{n-2}: zero end tangents
                rows.append(np.asarray(points[-index if index < 0 else 2 * (n - 1) - index], dtype=float))
            elif self.mode == "reflect":
                end, inner = (0, 1) if index < 0 else (n - 1, n - 2)
                rows.append(_reflect(np.asarray(points[end], dtype=float), np.asarray(points[inner], dtype=float)))
            else:
                rows.append(np.asarray(points[0 if index < 0 else n - 1], dtype=float))
        return np.array(rows).reshape(-1, dims)


def _reflect(end: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """The phantom point 2 end - inner.  Near the top of double range 2 end
    overflows where end + (end - inner) does not (coincident points there)."""
    with np.errstate(over="ignore", invalid="ignore"):
        phantom = 2.0 * end - inner
        return np.where(np.isfinite(phantom), phantom, end + (end - inner))


def window_padding(ends: str, repeat: int = 1, reflect: bool = False) -> Padding:
    """Padding for the four-point window types."""
    if ends == "open":
        return Padding()
    if ends == "closed":
        return Padding(1, 2, "loop")
    if ends == "zero":
        return Padding(1, 1, "mirror")
    if reflect:
        return Padding(1, 1, "reflect")
    return Padding(repeat, repeat, "repeat")


# ------------------------------------------------------------- segment functions


def windows(padded: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sliding windows of four points, relative to each window's p_k.

    padded: (m, dims) -> local geometry (m - 3, 4, dims) and origins (m - 3, dims).
    """
    view = np.lib.stride_tricks.sliding_window_view(padded, 4, axis=0)  # (m-3, D, 4)
    geometry = np.swapaxes(view, 1, 2)
    origin = geometry[:, 1, :]
    return geometry - origin[:, None, :], origin.copy()


def matrix_segments(matrix: np.ndarray, scale: float) -> Callable:
    """Segments [u^3 u^2 u 1] . M / scale . G_k for every window of four."""

    def segments(padded: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        local, origin = windows(padded)
        coeffs = apply_basis(matrix, local)
        if scale != 1.0:
            coeffs /= scale
        coeffs[:, 3] += origin
        return coeffs, np.ones(coeffs.shape[0])

    return segments


def hermite_segments(
    starts: np.ndarray, finishes: np.ndarray, start_tangents: np.ndarray, end_tangents: np.ndarray
) -> np.ndarray:
    """Coefficients of [u^3 u^2 u 1] . M_Hermite . [p_k, p_{k+1}, D_k, D_{k+1}],
    computed relative to p_k: (segments, 4, dims)."""
    geometry = np.stack([np.zeros_like(starts), finishes - starts, start_tangents, end_tangents], axis=1)
    coeffs = apply_basis(M_Hermite, geometry)
    coeffs[:, 3] += starts
    return coeffs


def hermite_pairs(points: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    coeffs = hermite_segments(points[:-1], points[1:], tangents[:-1], tangents[1:])
    return coeffs, np.ones(coeffs.shape[0])


def linear_pairs(points: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    coeffs = np.zeros((points.shape[0] - 1, 4, points.shape[1]))
    coeffs[:, 2] = points[1:] - points[:-1]
    coeffs[:, 3] = points[:-1]
    return coeffs, np.ones(coeffs.shape[0])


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
    scaled = delta / safe[:, None]
    squares = scaled[:, 0] * scaled[:, 0]
    for column in range(1, scaled.shape[1]):  # in order, no SIMD reduction: same digits everywhere
        squares = squares + scaled[:, column] * scaled[:, column]
    return scale * np.sqrt(squares)


def knot_intervals(chords: np.ndarray, alpha: float) -> np.ndarray:
    """|p_{i+1} - p_i|^alpha.  The three alphas of docs/reference.md section 2 use correctly rounded
    operations (sqrt is exact to IEEE; pow's last digit may vary by CPU)."""
    if alpha == 0.0:
        return np.ones_like(chords)
    if alpha == 0.5:
        return np.sqrt(chords)
    if alpha == 1.0:
        return chords.copy()
    return chords**alpha


def catmull_rom_segments(alpha: float) -> Callable:
    """Catmull-Rom segments with knot intervals |p_{i+1} - p_i|^alpha."""

    def segments(padded: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        chords = chord_lengths(padded)
        intervals = knot_intervals(chords, alpha)
        local, origin = windows(padded)  # relative to p_k = window point 1
        p0, p2, p3 = local[:, 0], local[:, 2], local[:, 3]
        d01, d12, d23 = intervals[:-2], intervals[1:-1], intervals[2:]
        # Barry-Goldman tangents for knots t0 < t1 < t2 < t3, scaled to u in
        # [0, 1] over [t1, t2] (p1 = 0 in local coordinates):
        # m1 = (p2 - p1) + d12 [(p1 - p0)/d01 - (p2 - p0)/(d01 + d12)]
        # m2 = (p2 - p1) + d12 [(p3 - p2)/d23 - (p3 - p1)/(d12 + d23)]
        scale = d12[:, None]
        m1 = p2 + scale * (_safe_divide(-p0, d01) - _safe_divide(p2 - p0, d01 + d12))
        m2 = p2 + scale * (_safe_divide(p3 - p2, d23) - _safe_divide(p3, d12 + d23))
        degenerate = (d12 == 0.0)[:, None]  # p_k == p_{k+1}: a single point
        m1 = np.where(degenerate, 0.0, m1)
        m2 = np.where(degenerate, 0.0, m2)
        return hermite_segments(origin, origin + p2, m1, m2), d12

    return segments


# ------------------------------------------------------------- plans


@dataclass
class LocalPlan:
    """A local curve type applied to one curve's points.

    points / tangents: (n, dims) arrays or PointStores (only the rows a
    range needs are read); width: points per window (4, or 2 for hermite and
    linear); segments: the type's function from padded rows to
    (coefficients, knot intervals).
    """

    points: Any
    tangents: Any
    padding: Padding
    width: int
    segments: Callable
    segment_count: int
    closed: bool

    def piece(self, first: int, stop: int) -> PiecewiseCubic:
        """Segments first..stop-1 (breaks relative to segment ``first``)."""
        coeffs, intervals = self.coefficients(first, stop)
        breaks = np.cumsum(np.concatenate([[0.0], intervals]))
        return PiecewiseCubic(coeffs, breaks, self.end_point() if stop == self.segment_count else None, self.closed)

    def coefficients(self, first: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
        """Coefficients (stop - first, 4, dims) and knot intervals h_k
        (stop - first,) of segments first..stop-1 (h_k = 1 except for
        catmull-rom with alpha > 0 and monotone, whose t is x - x_0)."""
        rows = self.padding.rows(self.points, first, stop + self.width - 1)
        tangent_rows = None
        if self.tangents is not None:
            tangent_rows = self.padding.rows(self.tangents, first, stop + self.width - 1)
        return self.segments(rows, tangent_rows)

    def end_point(self) -> np.ndarray:
        """P_{S-1}(1) exactly: the value the segment after the last would start
        with (for four-point windows the constant term of one more window)."""
        total = self.segment_count
        if self.width == 2:
            return self.padding.rows(self.points, total, total + 1)[0]
        rows = self.padding.rows(self.points, total, total + 3)
        tail = np.concatenate([rows, rows[-1:]])  # the fourth point has weight 0
        coeffs, _ = self.segments(tail, None)
        return coeffs[0, 3]

    def build(self) -> PiecewiseCubic:
        """All segments at once: the same arithmetic as any chunk of them."""
        whole = self.piece(0, self.segment_count)
        whole.end_point = self.end_point()
        return whole

    def sample_chunk(self, first: int, stop: int, samples_per_segment: int) -> np.ndarray:
        return self.piece(first, stop).sample_uniform(samples_per_segment)


@dataclass
class PolynomialPlan:
    """The direct approach holds all its points (it has no local control)."""

    polynomial: BarycentricPolynomial

    @property
    def segment_count(self) -> int:
        return self.polynomial.segment_count

    @property
    def closed(self) -> bool:
        return False

    def end_point(self) -> np.ndarray:
        return self.polynomial.end_point

    def build(self) -> BarycentricPolynomial:
        return self.polynomial

    def sample_chunk(self, first: int, stop: int, samples_per_segment: int) -> np.ndarray:
        n = samples_per_segment
        count = (stop - first) * n
        index = np.arange(count)
        t = (first + index // n) + (index % n) / n
        return self.polynomial.evaluate_at(t)


def barycentric_weights(count: int) -> np.ndarray:
    """Weights (-1)^i C(m-1, i) for equispaced nodes, divided by the middle
    one (the largest) so that they stay representable for thousands of points.

    Outward from the middle, C(n, k) / C(n, k+1) = (k+1)/(n-k): running
    products of correctly rounded divisions (no exp or log, whose last digit
    may differ between CPUs), so the weights are the same everywhere.  Far
    from the middle of a huge point set they underflow to 0.
    """
    n = count - 1
    middle = n // 2
    magnitude = np.ones(count)
    below = np.arange(middle - 1, -1, -1)  # k = middle-1 .. 0
    magnitude[below] = np.cumprod((below + 1.0) / (n - below))
    above = np.arange(middle + 1, count)  # k = middle+1 .. n
    magnitude[above] = np.cumprod((n - above + 1.0) / above)
    signs = np.where(np.arange(count) % 2 == 0, 1.0, -1.0)
    return signs * magnitude


def plan(curve: ControlCurve, spec: CurveSpec) -> LocalPlan | PolynomialPlan:
    """Check the curve against the spec and describe how to build it."""
    if spec.curve_type not in CURVE_TYPES:
        raise DataError(f"unknown curve type {spec.curve_type!r}")
    if spec.ends not in END_POLICIES:
        raise DataError(f"unknown end policy {spec.ends!r}")
    points = curve.points
    n = len(points)
    closed = spec.ends == "closed"
    kind = spec.curve_type
    if kind == "polynomial" and closed:  # before the count: more points would not help
        raise DataError("polynomial cannot be closed: the direct approach has no loop (use another --ends)")
    if kind == "monotone" and closed:
        raise DataError("monotone cannot be closed: it is a function of x, which cannot loop (use another --ends)")
    if spec.ends == "zero" and kind not in ZERO_END_TYPES:
        raise DataError(
            f"--ends zero (zero end tangents) applies to {', '.join(ZERO_END_TYPES)}, not {kind}"
            + (" (it takes its tangents from the input)" if kind == "hermite" else "")
        )
    needed = minimum_points(spec.curve_type, spec.ends)
    if n < needed:
        raise DataError(f"{spec.curve_type} with --ends {spec.ends} needs at least {needed} points, got {n}")
    total = segment_count(spec.curve_type, spec.ends, n)
    if kind == "polynomial":
        points = np.asarray(points, dtype=float)
        return PolynomialPlan(BarycentricPolynomial(points.copy(), barycentric_weights(n)))
    pairs = Padding(0, 1, "loop") if closed else Padding()
    if kind in ("natural", "monotone"):
        from spline_cli.curves import families  # only for these types: a lighter start-up for the others
    if kind == "natural":  # global: the tangents of the whole curve from one tridiagonal solve
        points = np.asarray(points, dtype=float)
        with np.errstate(all="ignore"):  # an overflow is reported when sampled
            tangents = families.natural_tangents(points, spec.ends)
        return LocalPlan(points, tangents, pairs, 2, hermite_pairs, total, closed)
    if kind == "monotone":
        families.check_increasing_x(np.asarray(points, dtype=float))
        segments = families.monotone_segments(zero_ends=spec.ends == "zero")
        return LocalPlan(points, None, Padding(1, 1, "repeat"), 4, segments, total, closed)
    if kind == "hermite":
        if curve.tangents is None:
            raise DataError('hermite needs tangents (dx, dy columns or a JSON "tangents" list)')
        if tuple(curve.tangents.shape) != tuple(points.shape):
            raise DataError(f"hermite needs one tangent per point: {len(curve.tangents)} tangents for {n} points")
        return LocalPlan(points, curve.tangents, pairs, 2, hermite_pairs, total, closed)
    if kind == "linear":
        return LocalPlan(points, None, pairs, 2, linear_pairs, total, closed)
    if kind == "bspline":
        # clamped triples the end points (d3's curveBasis): the curve starts at p_0.
        padding = window_padding(spec.ends, repeat=2 if spec.ends == "clamped" else 1)
        return LocalPlan(points, None, padding, 4, matrix_segments(M_BSpline, BSPLINE_SCALE), total, closed)
    if kind == "catmull-rom" and not (spec.alpha == 0.0 and spec.ends in ("open", "closed")):
        padding = window_padding(spec.ends, reflect=True)
        return LocalPlan(points, None, padding, 4, catmull_rom_segments(spec.alpha), total, closed)
    # cardinal; uniform Catmull-Rom is the cardinal spline with t = 0 (docs/reference.md section 2).
    tension = spec.tension if kind == "cardinal" else 0.0
    matrix = M_Cardinal(cardinal_scale(tension))
    return LocalPlan(points, None, window_padding(spec.ends), 4, matrix_segments(matrix, 1.0), total, closed)


def build(curve: ControlCurve, spec: CurveSpec) -> PiecewiseCubic | BarycentricPolynomial:
    """The curve's piecewise form, all segments at once."""
    with np.errstate(all="ignore"):
        return plan(curve, spec).build()
