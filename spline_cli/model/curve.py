"""The protocol every built curve satisfies, with the shared algorithms
written once over it (as kurbo's ``ParamCurve`` traits and scipy's ``PPoly``
methods).

A curve is a run of segments k = 0 .. S-1, each over a local parameter
u in [0, 1].  The global parameter t runs over ``breaks``: segment k covers
t in [breaks[k], breaks[k+1]], with u = (t - breaks[k]) / h_k and h_k its
knot interval (``steps``).  An implementation provides

    segment_count, dims, closed, breaks, steps(), end_point,
    evaluate(segment, u, derivative)      P_k(u) or its u-derivatives,
    segments(first, stop)                 a run of its segments as a curve,

and may override the hooks ``evaluate_grid`` (values on a grid of u per
segment), ``speed_grid``, ``critical_points`` and ``is_finite`` where it knows
better (the piecewise cubic does them in closed form).  Everything else -- the
derivatives with respect to t, curvature, bounding box, arc length (whole,
per segment, partial) and its inverse -- is defined here once, so a consumer
never asks which kind of curve it holds.

Arrays: ``segment`` and ``u`` are paired (m,) arrays; values are (m, dims).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spline_cli.model.lengths import RTOL, LengthTable
from spline_cli.model.numerics import curvature_from, exact_sum, norms

#: Segments measured at a time (flat memory; results do not depend on it).
ARC_BLOCK = 4096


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
    #: Whether ``breaks`` are the global parameter t itself in any run of
    #: segments (knots at x), rather than relative to the run's first segment.
    absolute_breaks = False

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
        power = safe
        for _ in range(order - 1):  # h^order by products: np.power's last digit depends on the CPU
            power = power * safe
        with np.errstate(all="ignore"):
            return np.where(h[:, None] == 0.0, 0.0, along_u / power)

    def curvature(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Curvature at (segment, u): signed in 2-D, a magnitude in 3-D and
        more, 0 where the speed is 0: (m,)."""
        return curvature_from(self.derivative(segment, u, 1), self.derivative(segment, u, 2))

    def evaluate_grid(self, segment: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
        """P_k(u) (or a u-derivative) at u of shape (m, q) for segments (m,): (m, q, dims)."""
        values = self.evaluate(np.repeat(segment, u.shape[1]), u.ravel(), derivative)
        return values.reshape(*u.shape, -1)

    def speed_grid(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """|P_k'(u)| (with respect to u) at u of shape (m, q) for segments (m,): (m, q)."""
        return norms(self.evaluate_grid(segment, u, 1))

    def speed_at_nodes(self, segment: np.ndarray, low: np.ndarray, width: np.ndarray,
                       nodes: np.ndarray) -> np.ndarray:
        """|P_k'(u)| at u = low + width * node for every node of the rule: (nodes, m)."""
        return self.speed_grid(segment, low[:, None] + width[:, None] * nodes[None, :]).T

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

    def arc_length(self, rtol: float = RTOL) -> ArcLength:
        """Integral of |P'(u)| du over every segment (independent of the
        parametrization), by adaptive Gauss-Kronrod quadrature
        (spline_cli.model.lengths), in blocks of ARC_BLOCK segments for flat
        memory.  The total is the exact sum of the segments' lengths."""
        total = self.segment_count
        lengths, errors, used = np.empty(total), np.empty(total), 0
        for first in range(0, total, ARC_BLOCK):
            stop = min(total, first + ARC_BLOCK)
            table = LengthTable(self if (first, stop) == (0, total) else self.segments(first, stop), rtol)
            lengths[first:stop], errors[first:stop] = table.lengths, table.error
            used += table.intervals
        return ArcLength(exact_sum(lengths), lengths, exact_sum(errors), used)

    def segments(self, first: int, stop: int) -> Curve:
        """Segments first..stop-1 as a curve of their own (every implementation gives its own)."""
        raise NotImplementedError

    def partial_lengths(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Arc length of segment_j from u = 0 to u_j, for each j: (len(u),).
        Measured per block of ARC_BLOCK segments (spline_cli.model.lengths)."""
        segment, u = np.asarray(segment), np.asarray(u, dtype=float)
        lengths = np.zeros(u.shape[0])
        block = segment // ARC_BLOCK
        for index in np.unique(block).tolist():
            rows = np.flatnonzero(block == index)
            first = index * ARC_BLOCK
            table = LengthTable(self.segments(first, min(self.segment_count, first + ARC_BLOCK)))
            lengths[rows] = table.partial(segment[rows] - first, u[rows])
        return lengths

    def locate_lengths(self, targets: np.ndarray, lengths: np.ndarray,
                       accuracy: float) -> tuple[np.ndarray, np.ndarray]:
        """The inverse arc length: (segment, u) of the points at arc lengths
        ``targets`` (ascending) from the start, given the segments' lengths
        (``arc_length().segments``), to ``accuracy`` in units of length.
        Zero-length segments are skipped."""
        starts = np.concatenate([[0.0], np.cumsum(lengths)])
        segment = np.clip(np.searchsorted(starts, targets, side="right") - 1, 0, self.segment_count - 1)
        u = np.empty(targets.shape[0])
        block = segment // ARC_BLOCK
        for index in np.unique(block).tolist():
            rows = np.flatnonzero(block == index)
            first = index * ARC_BLOCK
            stop = min(self.segment_count, first + ARC_BLOCK)
            table = LengthTable(self.segments(first, stop))
            u[rows] = table.locate(segment[rows] - first, targets[rows] - starts[segment[rows]], accuracy)
        return segment, u
