"""The protocol every built curve satisfies, with the shared algorithms
written once over it (as kurbo's ``ParamCurve`` traits and scipy's ``PPoly``
methods).

A curve is a run of segments k = 0 .. S-1, each over a local parameter
u in [0, 1].  The global parameter t runs over ``breaks``: segment k covers
t in [breaks[k], breaks[k+1]], with u = (t - breaks[k]) / h_k and h_k its
knot interval (``steps``).  An implementation provides

    segment_count, dims, closed, breaks, steps(), end_point,
    evaluate(segment, u, derivative)      P_k(u) or its u-derivatives,

and may override the hooks ``evaluate_grid`` (values on a grid of u per
segment), ``critical_points``, ``head`` and ``is_finite`` where it knows
better (the piecewise cubic does them in closed form).  Everything else -- the
derivatives with respect to t, curvature, bounding box, arc length (whole,
per segment, partial) and its inverse -- is defined here once, so a consumer
never asks which kind of curve it holds.

Arrays: ``segment`` and ``u`` are paired (m,) arrays; values are (m, dims).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spline_cli.model.numerics import curvature_from, norms

#: Relative accuracy the arc length is refined to.
ARC_LENGTH_RTOL = 1e-13
#: Gauss-Legendre points per subinterval, and limits of the refinement.
GAUSS_POINTS = 16
MAX_REFINEMENTS = 48
MAX_INTERVALS = 1 << 21
INTERVALS_PER_SEGMENT = 64
#: Newton iterations (each safeguarded by bisection) of the inverse arc length.
MAX_NEWTON = 60
#: Targets of the inverse arc length solved at a time (bounds the quadrature's memory).
TARGET_BLOCK = 1 << 14


@dataclass
class ArcLength:
    """total: the curve's length; segments: (segments,) each piece's length;
    error: the estimated error bound (sum of the accepted refinement
    differences, a pessimistic bound for the refined values);
    intervals: how many Gauss-Legendre subintervals were used."""

    total: float
    segments: np.ndarray
    error: float
    intervals: int


class Curve:
    """Shared algorithms over the curve protocol (see the module docstring)."""

    #: Whether the segments are cubic polynomials: then ``bezier`` gives their
    #: exact control points (the lecture's direct approach is not piecewise cubic).
    piecewise_cubic = False

    segment_count: int
    dims: int
    closed: bool

    # ------------------------------------------------------------ derivatives

    def steps(self) -> np.ndarray:
        """h_k, the knot interval of each segment: (segments,)."""
        return np.diff(np.asarray(self.breaks, dtype=float))

    def derivative(self, segment: np.ndarray, u: np.ndarray, order: int = 1) -> np.ndarray:
        """d^order P / dt^order = P_k^(order)(u) / h_k^order: (m, dims).

        A segment of zero knot interval (two coincident points of a
        catmull-rom curve) is a single point: its derivatives are 0.
        """
        along_u = self.evaluate(segment, u, order)
        if order == 0:
            return along_u
        h = self.steps()[np.asarray(segment)]
        safe = np.where(h == 0.0, 1.0, h)[:, None]
        with np.errstate(all="ignore"):
            return np.where(h[:, None] == 0.0, 0.0, along_u / safe**order)

    def curvature(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Curvature at (segment, u): signed in 2-D, a magnitude in 3-D and
        more, 0 where the speed is 0: (m,)."""
        return curvature_from(self.derivative(segment, u, 1), self.derivative(segment, u, 2))

    def evaluate_grid(self, segment: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
        """P_k(u) (or a u-derivative) at u of shape (m, q) for segments (m,): (m, q, dims)."""
        values = self.evaluate(np.repeat(segment, u.shape[1]), u.ravel(), derivative)
        return values.reshape(*u.shape, -1)

    def is_finite(self) -> bool:
        """Whether the curve's representation holds only finite numbers."""
        return True

    # ------------------------------------------------------------ bounding box

    def critical_points(self, per_segment: int = 32, steps: int = 36) -> tuple[np.ndarray, np.ndarray]:
        """(segment, u) where some coordinate's derivative vanishes inside a
        segment: sign changes on a grid, bisected to 2^-36 / per_segment (the
        value there is then exact to rounding)."""
        segments = self.segment_count
        grid_segment = np.repeat(np.arange(segments), per_segment + 1)
        grid_u = np.tile(np.linspace(0.0, 1.0, per_segment + 1), segments)
        slope = self.evaluate(grid_segment, grid_u, 1)  # (G, D)
        change = np.sign(slope[:-1]) * np.sign(slope[1:]) < 0.0
        change &= (grid_segment[:-1] == grid_segment[1:])[:, None]
        rows, dims = np.nonzero(change)
        if rows.size == 0:
            return np.zeros(0, dtype=int), np.zeros(0)
        segment = grid_segment[rows]
        low, high = grid_u[rows], grid_u[rows + 1]
        low_sign = np.sign(slope[rows, dims])
        for _ in range(steps):
            middle = 0.5 * (low + high)
            value = self.evaluate(segment, middle, 1)[np.arange(rows.size), dims]
            same = np.sign(value) == low_sign
            low, high = np.where(same, middle, low), np.where(same, high, middle)
        return segment, 0.5 * (low + high)

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest coordinates of the curve itself (not of its
        samples): the segment ends and the critical points: (dims,), (dims,)."""
        segments = self.segment_count
        critical_segment, critical_u = self.critical_points()
        segment = np.concatenate([np.arange(segments), critical_segment]).astype(int)
        u = np.concatenate([np.zeros(segments), critical_u])
        with np.errstate(all="ignore"):
            values = np.concatenate([self.evaluate(segment, u), np.asarray(self.end_point, dtype=float)[None, :]])
        return values.min(axis=0), values.max(axis=0)

    # ------------------------------------------------------------ arc length

    def arc_length(self, rtol: float = ARC_LENGTH_RTOL) -> ArcLength:
        """Integral of |P'(u)| du over every segment (independent of the
        parametrization), by adaptive composite Gauss-Legendre quadrature.

        Each subinterval's GAUSS_POINTS-point rule is compared with the sum
        of the rule on its two halves; the subinterval is accepted when they
        differ by at most rtol * (length estimate) * (its share of the
        parameter range), otherwise both halves are refined further.  A kink
        of |P'| (where P' vanishes, at a cusp) only makes the refinement go
        deeper there.
        """
        nodes, weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)
        nodes, weights = 0.5 * (nodes + 1.0), 0.5 * weights
        segments = self.segment_count
        lengths = np.zeros(segments)
        error = 0.0

        def rule(segment: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
            width = high - low
            u = low[:, None] + width[:, None] * nodes[None, :]  # (M, GAUSS_POINTS)
            with np.errstate(all="ignore"):
                velocity = self.evaluate_grid(segment, u, 1)
            return width * (norms(velocity) @ weights)

        segment = np.arange(segments)
        low, high = np.zeros(segments), np.ones(segments)
        coarse = rule(segment, low, high)
        # Rounding noise (in a high-degree polynomial's P') never passes the
        # test and would double the pending subintervals at every level: a
        # budget of subintervals per segment stops it (the noise is then in
        # ``error``).
        budget = min(MAX_INTERVALS, INTERVALS_PER_SEGMENT * segments + 1024)
        used = segments
        for refinement in range(MAX_REFINEMENTS + 1):
            middle = 0.5 * (low + high)
            left, right = rule(segment, low, middle), rule(segment, middle, high)
            fine = left + right
            difference = np.abs(fine - coarse)
            estimate = float(np.sum(lengths) + np.sum(fine))
            allowed = rtol * estimate * (high - low) / segments
            last = refinement == MAX_REFINEMENTS or 2 * segment.size > budget
            done = (difference <= allowed) | last | ~np.isfinite(fine)
            np.add.at(lengths, segment[done], fine[done])
            error += math.fsum(difference[done])
            keep = ~done
            if not keep.any():
                break
            segment = np.repeat(segment[keep], 2)
            low = np.stack([low[keep], middle[keep]], axis=1).ravel()
            high = np.stack([middle[keep], high[keep]], axis=1).ravel()
            coarse = np.stack([left[keep], right[keep]], axis=1).ravel()
            used += segment.size
        return ArcLength(math.fsum(lengths), lengths, error, used)

    def head(self, segment: np.ndarray, u: np.ndarray) -> Curve:
        """Segment_j from 0 to u_j, for each j, as a segment of its own over
        v in [0, 1]: a curve of len(u) segments."""
        return Restricted(self, np.asarray(segment), np.zeros(u.shape[0]), np.asarray(u, dtype=float))

    def partial_lengths(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Arc length of segment_j from u = 0 to u_j, for each j: (len(u),)."""
        lengths = np.zeros(u.shape[0])
        positive = u > 0.0
        if positive.any():
            lengths[positive] = self.head(segment[positive], u[positive]).arc_length().segments
        return lengths

    def locate_lengths(self, targets: np.ndarray, lengths: np.ndarray,
                       accuracy: float) -> tuple[np.ndarray, np.ndarray]:
        """The inverse arc length: (segment, u) of the points at arc lengths
        ``targets`` (ascending) from the start, given the segments' lengths.

        Each target s is found on its segment k by Newton's method on
        L_k(u) - r = 0 (L_k: the length of segment k up to u, r the target
        minus the lengths of the segments before; L_k' = |P_k'(u)|), kept
        inside a bracket that bisection shrinks when Newton would leave it;
        ``accuracy`` is in units of length.  Zero-length segments are skipped.
        """
        starts = np.concatenate([[0.0], np.cumsum(lengths)])
        segment = np.clip(np.searchsorted(starts, targets, side="right") - 1, 0, self.segment_count - 1)
        u = np.empty(targets.shape[0])
        for first in range(0, targets.shape[0], TARGET_BLOCK):
            part = slice(first, first + TARGET_BLOCK)
            u[part] = self._invert(segment[part], targets[part] - starts[segment[part]], lengths[segment[part]],
                                   accuracy)
        return segment, u

    def _invert(self, segment: np.ndarray, remaining: np.ndarray, lengths: np.ndarray,
                accuracy: float) -> np.ndarray:
        """u with L_k(u) = remaining, to ``accuracy`` in length, per target."""
        low, high = np.zeros(segment.shape[0]), np.ones(segment.shape[0])
        with np.errstate(all="ignore"):
            u = np.where(lengths > 0.0, np.clip(remaining / lengths, 0.0, 1.0), 0.0)
        active = (remaining > 0.0) & (lengths > 0.0)
        u[~active] = 0.0
        for _ in range(MAX_NEWTON):
            if not active.any():
                break
            index = np.flatnonzero(active)
            with np.errstate(all="ignore"):
                error = self.partial_lengths(segment[index], u[index]) - remaining[index]
                speed = norms(self.evaluate(segment[index], u[index], 1))
            done = np.abs(error) <= accuracy
            low[index] = np.where(error < 0.0, u[index], low[index])
            high[index] = np.where(error > 0.0, u[index], high[index])
            with np.errstate(all="ignore"):
                step = u[index] - error / speed
            inside = np.isfinite(step) & (step > low[index]) & (step < high[index])
            step = np.where(inside, step, 0.5 * (low[index] + high[index]))
            stuck = high[index] - low[index] <= 4.0 * np.finfo(float).eps
            u[index] = np.where(done | stuck, u[index], step)
            active[index[done | stuck]] = False
        return u


class Restricted(Curve):
    """Pieces [low_j, high_j] of segments segment_j of a curve, each as a
    segment of its own over v in [0, 1] (for partial arc lengths of any curve)."""

    closed = False

    def __init__(self, curve: Curve, segment: np.ndarray, low: np.ndarray, high: np.ndarray) -> None:
        self.curve, self.segment, self.low, self.high = curve, segment, low, high
        self.segment_count = int(segment.shape[0])
        self.dims = curve.dims

    @property
    def breaks(self) -> np.ndarray:
        return np.arange(self.segment_count + 1, dtype=float)

    @property
    def end_point(self) -> np.ndarray:
        last = np.array([self.segment_count - 1])
        return self.evaluate(last, np.ones(1))[0]

    def evaluate(self, piece: np.ndarray, v: np.ndarray, derivative: int = 0) -> np.ndarray:
        piece = np.asarray(piece)
        width = self.high[piece] - self.low[piece]
        u = self.low[piece] + width * np.asarray(v, dtype=float)
        values = self.curve.evaluate(self.segment[piece], u, derivative)
        return values * (width**derivative)[:, None] if derivative else values
