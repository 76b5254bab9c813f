"""The mechanism every local curve type shares (the lecture's local control:
a segment depends on a window of four points, or two points and their
tangents).

A ``LocalPlan`` says how the end policy pads the point list, how wide a
window is, and which function turns a run of padded points into segment
coefficients.  Because each segment depends on its own window only, a plan
builds any range of segments on its own (``piece``): the converter streams a
curve of any length in chunks, byte-identical to building it whole.  The end
policies are small variations of one thing: the padding.

Translation commutativity (blending functions sum to 1) lets every segment
be computed in coordinates relative to its own point p_k, with p_k added back
to the constant coefficient: the curve then starts exactly on p_k, and huge
offsets (1e15 + small wiggles) keep their small details.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from spline_cli.common.names import DEFAULTS
from spline_cli.model.basis import apply_basis
from spline_cli.model.cubic import PiecewiseCubic, horner

#: Pieces a plan keeps after building them (see LocalPlan.piece).
RECENT_PIECES = 2


@dataclass(frozen=True)
class CurveSpec:
    """How to build a curve: the options of docs/reference.md sections 2 and 3."""

    curve_type: str = DEFAULTS["type"]
    ends: str = DEFAULTS["ends"]
    tension: float = DEFAULTS["tension"]
    alpha: float = DEFAULTS["alpha"]
    #: ``uniform`` (the type's own parameter) or ``x``: knots at the first coordinate, t = x.
    knots: str = DEFAULTS["knots"]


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

    over_x: the phantoms of a curve over x (--knots x), whose first
    coordinate is the knot: ``repeat`` and ``mirror`` take their other
    coordinates as above but x reflected through the end, x_{-1} = 2 x_0 -
    x_1 (the first knot interval repeated before it, as uniform knots are);
    ``loop`` is periodic in x: the last point repeats the first one a
    period P = x_{n-1} - x_0 later, so indices wrap modulo n - 1 and x moves
    by a period each time round (p_{-1} = p_{n-2} - P, p_n = p_1 + P).
    """

    before: int = 0
    after: int = 0
    mode: str = "repeat"
    over_x: bool = False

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
        if self.over_x:
            return self._outside_over_x(points, indices, dims)
        n = points.shape[0]
        rows = []
        for index in indices:
            if self.mode == "loop":
                rows.append(np.asarray(points[index % n], dtype=float))
            elif self.mode == "mirror":  # p_{-1} = p_1, p_n = p_{n-2}: zero end tangents
                rows.append(np.asarray(points[-index if index < 0 else 2 * (n - 1) - index], dtype=float))
            elif self.mode == "reflect":
                end, inner = (0, 1) if index < 0 else (n - 1, n - 2)
                phantom = reflect_phantom(np.asarray(points[end], dtype=float), np.asarray(points[inner], dtype=float))
                rows.append(phantom)
            else:
                rows.append(np.asarray(points[0 if index < 0 else n - 1], dtype=float))
        return np.array(rows).reshape(-1, dims)

    def _outside_over_x(self, points: Any, indices: range, dims: int) -> np.ndarray:
        """Padding rows of a curve over x (see the class docstring)."""
        n = points.shape[0]
        rows = []
        for index in indices:
            if self.mode == "loop":
                period = float(points[n - 1][0]) - float(points[0][0])
                wrapped = index % (n - 1)
                row = np.array(points[wrapped], dtype=float)
                row[0] += (index - wrapped) // (n - 1) * period
            else:
                end, inner = (0, 1) if index < 0 else (n - 1, n - 2)
                source = end if self.mode == "repeat" else inner  # mirror: p_{-1} = p_1
                row = np.array(points[source], dtype=float)
                row[0] = reflect_phantom(np.asarray(points[end][:1], dtype=float),
                                         np.asarray(points[inner][:1], dtype=float))[0]
            rows.append(row)
        return np.array(rows).reshape(-1, dims)


def reflect_phantom(end: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """The phantom point 2 end - inner.  Near the top of double range 2 end
    overflows where end + (end - inner) does not (coincident points there)."""
    with np.errstate(over="ignore", invalid="ignore"):
        phantom = 2.0 * end - inner
        return np.where(np.isfinite(phantom), phantom, end + (end - inner))


def window_padding(ends: str, repeat: int = 1, reflect: bool = False, over_x: bool = False) -> Padding:
    """Padding for the four-point window types (``over_x``: for --knots x)."""
    if ends == "open":
        return Padding()
    if ends == "closed":
        return Padding(1, 2, "loop", over_x)
    if ends == "zero":
        return Padding(1, 1, "mirror", over_x)
    if reflect:
        return Padding(1, 1, "reflect")
    return Padding(repeat, repeat, "repeat", over_x)


def pair_padding(closed: bool) -> Padding:
    """Padding for the two-point types: a closed curve joins p_{n-1} back to p_0."""
    return Padding(0, 1, "loop") if closed else Padding()


# ------------------------------------------------------------- segment functions


def windows(padded: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sliding windows of four points, relative to each window's p_k.

    padded: (m, dims) -> local geometry (m - 3, 4, dims) and origins (m - 3, dims).
    """
    view = np.lib.stride_tricks.sliding_window_view(padded, 4, axis=0)  # (m-3, D, 4)
    geometry = np.swapaxes(view, 1, 2)
    origin = geometry[:, 1, :]
    return geometry - origin[:, None, :], origin.copy()


#: A segment's Bezier control points P0..P3 from its power coefficients a, b, c, d
#: (P0 = d, P1 = d + c/3, P2 = d + (2c + b)/3, P3 = a + b + c + d).
POWER_TO_BEZIER = np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0 / 3.0, 1.0], [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
                            [1.0, 1.0, 1.0, 1.0]])


class MatrixSegments:
    """Segments [u^3 u^2 u 1] . M / scale . G_k for every window of four.

    bezier_weights: (4, 4), each Bezier control point of a segment as a
    combination of its window's four points (each row sums to 1), which
    bounds a segment by its points alone (LocalPlan.window_bounds): per
    control point the sums of its positive and of its negative weights,
    and the largest sum of absolute weights."""

    def __init__(self, matrix: np.ndarray, scale: float) -> None:
        self.matrix, self.scale = matrix, scale
        # a product of two constant 4x4 matrices, without BLAS (it never reaches a digit, only a bound)
        self.bezier_weights = (POWER_TO_BEZIER[:, :, None] * matrix[None, :, :]).sum(axis=1) / scale
        self.positive = self.bezier_weights.clip(min=0.0).sum(axis=1)
        self.negative = self.bezier_weights.clip(max=0.0).sum(axis=1)
        self.spread = float(np.abs(self.bezier_weights).sum(axis=1).max())

    def __call__(self, padded: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        local, origin = windows(padded)
        coeffs = apply_basis(self.matrix, local)
        if self.scale != 1.0:
            coeffs /= self.scale
        coeffs[:, 3] += origin
        return coeffs, np.ones(coeffs.shape[0])


#: A window bound is widened by this much of the largest magnitude among its points:
#: far beyond the rounding of the coefficients, of Horner's rule and of the weights.
BOUND_SLACK = 2.0 ** -30
#: Points up to this magnitude give coefficients and samples that cannot overflow.
BOUND_LARGEST = 2.0 ** 1000


# ------------------------------------------------------------- plans


@dataclass
class LocalPlan:
    """A local curve type applied to one curve's points.

    points / tangents: (n, dims) arrays or PointStores (only the rows a
    range needs are read); width: points per window (4, or 2 for hermite and
    linear); segments: the type's function from padded rows to
    (coefficients, knot intervals); knots_at_x: the knots are the points'
    first coordinates (--knots x), so the breaks of every piece are those
    x values themselves, not a running sum of its intervals.
    """

    points: Any
    tangents: Any
    padding: Padding
    width: int
    segments: Callable
    segment_count: int
    closed: bool
    knots_at_x: bool = False
    #: The last pieces built: the writer, --fields and the arc lengths ask
    #: for the same chunk one after the other (pieces are never modified).
    _recent: dict = field(default_factory=dict, repr=False, compare=False)

    #: Its pieces are PiecewiseCubic (exact Bezier controls for SVG paths).
    piecewise_cubic = True

    def piece(self, first: int, stop: int) -> PiecewiseCubic:
        """Segments first..stop-1 as a curve of their own (breaks relative to
        segment ``first``); its end point is exactly where segment ``stop``
        starts, or the curve's end point."""
        key = (first, stop)
        if key not in self._recent:
            if len(self._recent) >= RECENT_PIECES:
                del self._recent[next(iter(self._recent))]
            self._recent[key] = self._build_piece(first, stop)
        return self._recent[key]

    def _build_piece(self, first: int, stop: int) -> PiecewiseCubic:
        coeffs, intervals = self.coefficients(first, stop)
        if self.knots_at_x:
            breaks = self.knot_values(first, stop)
        else:
            breaks = np.cumsum(np.concatenate([[0.0], intervals]))
        if stop == self.segment_count:
            end = self.end_point()
        else:
            end = self.coefficients(stop, stop + 1)[0][0, 3]
        return PiecewiseCubic(coeffs, breaks, end, self.closed, intervals, self.knots_at_x)

    @property
    def bounded_by_windows(self) -> bool:
        """Whether window_bounds can bound this plan's segments (a type
        whose segments are one constant matrix of four points)."""
        return isinstance(self.segments, MatrixSegments) and not self.knots_at_x

    def window_bounds(self, first: int, stop: int) -> np.ndarray:
        """(2, dims) [low, high] that hold segments first..stop-1 for every u
        in [0, 1] and every sample made of them, from their points alone (no
        coefficients are built): a segment lies in the convex hull of its
        Bezier control points, each of which is a fixed combination of the
        window's points (MatrixSegments.bezier_weights), so at least the
        positive weights times the window's least value plus the negative
        ones times its largest; widened by BOUND_SLACK of the magnitudes.
        Unbounded (-inf, inf) where that is not known: points that are not
        finite or so large that the samples could overflow.
        Only for plans that are ``bounded_by_windows``."""
        rows = np.asarray(self.padding.rows(self.points, first, stop + self.width - 1), dtype=float)
        dims = rows.shape[1]
        largest = float(np.abs(rows).max()) if rows.size else 0.0
        if not np.isfinite(rows).all() or largest > BOUND_LARGEST:
            return np.stack([np.full(dims, -np.inf), np.full(dims, np.inf)])
        columns = np.ascontiguousarray(rows.T)  # (dims, rows): numpy reduces along a row fastest
        shifted = [columns[:, offset : columns.shape[1] - 3 + offset] for offset in range(4)]  # a window's points
        least = np.minimum(np.minimum(shifted[0], shifted[1]), np.minimum(shifted[2], shifted[3]))
        most = np.maximum(np.maximum(shifted[0], shifted[1]), np.maximum(shifted[2], shifted[3]))
        pairs = list(zip(self.segments.positive, self.segments.negative, strict=True))
        lows = np.min([(p * least + n * most).min(axis=1) for p, n in pairs], axis=0)
        highs = np.max([(p * most + n * least).max(axis=1) for p, n in pairs], axis=0)
        slack = BOUND_SLACK * 4.0 * self.segments.spread * largest
        return np.stack([lows - slack, highs + slack])

    def knot_values(self, first: int, stop: int) -> np.ndarray:
        """The knots at x of segments first..stop-1 and after the last: the
        first coordinate of each segment's start point, (stop - first + 1,)."""
        lead = 1 if self.width == 4 else 0  # where p_k sits in a window
        return self.padding.rows(self.points, first + lead, stop + lead + 1)[:, 0].copy()

    def coefficients(self, first: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
        """Coefficients (stop - first, 4, dims) and knot intervals h_k
        (stop - first,) of segments first..stop-1 (h_k = 1 except for
        catmull-rom with alpha > 0, monotone and --knots x, whose h_k is
        x_{k+1} - x_k)."""
        rows = self.padding.rows(self.points, first, stop + self.width - 1)
        tangent_rows = None
        if self.tangents is not None:
            tangent_rows = self.padding.rows(self.tangents, first, stop + self.width - 1)
        return self.segments(rows, tangent_rows)

    def end_point(self) -> np.ndarray:
        """P_{S-1}(1) exactly: the value the segment after the last would start
        with (for four-point windows the constant term of one more window).
        A closed curve ends exactly on its first sample."""
        total = self.segment_count
        if self.closed:
            coeffs, _ = self.coefficients(0, 1)
            start = horner(coeffs, np.zeros((1, 1)))[0]
            # 0 * c is NaN where c overflows (a linear step from 1.7e308 to -1.7e308): the start is d itself
            return np.where(np.isfinite(start), start, coeffs[0, 3])
        if self.width == 2:
            return self.padding.rows(self.points, total, total + 1)[0]
        rows = self.padding.rows(self.points, total, total + 3)
        tail = np.concatenate([rows, rows[-1:]])  # the fourth point has weight 0
        coeffs, _ = self.segments(tail, None)
        return coeffs[0, 3]

    def build(self) -> PiecewiseCubic:
        """All segments at once: the same arithmetic as any chunk of them."""
        return self.piece(0, self.segment_count)

    def sample_chunk(self, first: int, stop: int, samples_per_segment: int) -> np.ndarray:
        return self.piece(first, stop).sample_uniform(samples_per_segment)
