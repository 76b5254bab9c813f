"""The piecewise cubic: per-segment coefficients over breakpoints, the common
representation of every local curve type (as scipy's PPoly), and the main
implementation of the curve protocol (spline_cli.model.curve)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from spline_cli.model.curve import Curve
from spline_cli.model.numerics import norms

#: Segments of a speed row evaluated at a time (temporaries of 64 kB, in the cache).
SPEED_COLUMNS = 8192


@dataclass
class PiecewiseCubic(Curve):
    """Per-segment cubic coefficients, the common representation of every
    local curve type.

    coeffs: (segments, 4, dims), rows for u^3, u^2, u, 1, so that
    P_k(u) = [u^3 u^2 u 1] . coeffs[k].
    breaks: (segments + 1,) global parameter t at the joints; segment k runs
    over t in [breaks[k], breaks[k+1]] with u = (t - breaks[k]) / h_k.
    end_point: (dims,) the exact value P_{S-1}(1), kept separately so that an
    interpolating curve ends exactly on its last point (Horner at u = 1 would
    round).  For a closed curve it is the start point.
    intervals: (segments,) the knot intervals h_k the segments were built
    with, when they are not 1 (breaks are their running sum; the difference
    of two breaks can differ from h_k in the last bit, and derivatives with
    respect to t divide by h_k itself).  None: np.diff(breaks).
    absolute_breaks: the breaks are the global parameter itself (knots at
    x, --knots x), in every run of segments; else a run's breaks start at
    0 and the global t is the running sum of the intervals before it.
    """

    coeffs: np.ndarray
    breaks: np.ndarray
    end_point: np.ndarray
    closed: bool = False
    intervals: np.ndarray | None = None
    absolute_breaks: bool = False

    piecewise_cubic = True

    @property
    def segment_count(self) -> int:
        return int(self.coeffs.shape[0])

    @property
    def dims(self) -> int:
        return int(self.coeffs.shape[2])

    def evaluate(self, segment: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
        """P_k(u) (or its derivative with respect to u) at paired arrays of
        segment indices and local parameters: shape (len(u), dims)."""
        segment = np.asarray(segment)
        c = self.coeffs[segment]
        u = np.asarray(u, dtype=float)[:, None]
        values = horner(c, u, derivative)
        if derivative == 0 and self._long_steps is not None:
            rows, axes = np.nonzero(self._long_steps[segment])
            values[rows, axes] = self._between(segment[rows], axes, u[rows, 0])
        return values

    @cached_property
    def _long_steps(self) -> np.ndarray | None:
        """(segments, dims) True where a coordinate of a segment is a straight
        step d + c u whose c overflows, though both its ends are finite (a
        linear piece from 1.7e308 to -1.7e308): there the position is
        (1 - u) d_k + u d_{k+1} instead, finite wherever the curve is
        (docs/reference.md section 7).  None when there is no such step (every
        curve whose coefficients are finite: their digits are unchanged)."""
        coeffs = self.coeffs
        if np.isfinite(coeffs).all():
            return None
        ends = self._step_ends()
        with np.errstate(invalid="ignore"):
            steps = ((coeffs[:, 0] == 0.0) & (coeffs[:, 1] == 0.0) & ~np.isfinite(coeffs[:, 2])
                     & np.isfinite(coeffs[:, 3]) & np.isfinite(ends))
        return steps if steps.any() else None

    def _step_ends(self) -> np.ndarray:
        """P_k(1) of every segment as the curve's continuity gives it exactly:
        the next segment's d, after the last the end point: (segments, dims)."""
        return np.concatenate([self.coeffs[1:, 3], np.asarray(self.end_point, dtype=float)[None, :]])

    def _between(self, segment: np.ndarray, axis: np.ndarray, u: np.ndarray) -> np.ndarray:
        """(1 - u) d_k + u d_{k+1} of one coordinate each: segment, axis and
        u broadcast together (only + - * in this order: deterministic)."""
        start = self.coeffs[segment, 3, axis]
        end = self._step_ends()[segment, axis]
        return (1.0 - u) * start + u * end

    def sample_uniform(self, samples_per_segment: int) -> np.ndarray:
        """Every segment at u = 0, 1/N, ..., (N-1)/N: shape (segments * N, dims),
        without the final end point."""
        u = np.arange(samples_per_segment) / samples_per_segment
        segments, dims = self.segment_count, self.dims
        # Evaluate as (N, S*D): long inner loops for numpy, then reorder to
        # segment-major rows.  The same scalar operations as ``horner``.
        flat = np.ascontiguousarray(self.coeffs.transpose(1, 0, 2)).reshape(4, 1, segments * dims)
        values = horner(flat.transpose(1, 0, 2), u[:, None], 0)  # (N, S*D)
        values = values.reshape(samples_per_segment, segments, dims).transpose(1, 0, 2).reshape(-1, dims)
        if self._long_steps is not None:
            steps, axes = np.nonzero(self._long_steps)
            rows = steps[:, None] * samples_per_segment + np.arange(samples_per_segment)[None, :]
            values[rows, axes[:, None]] = self._between(steps[:, None], axes[:, None], u[None, :])
        return values

    def steps(self) -> np.ndarray:
        if self.intervals is not None:
            return np.asarray(self.intervals, dtype=float)
        return super().steps()

    def segments(self, first: int, stop: int) -> PiecewiseCubic:
        end = self.coeffs[stop, 3] if stop < self.segment_count else self.end_point
        intervals = None if self.intervals is None else self.intervals[first:stop]
        return PiecewiseCubic(self.coeffs[first:stop], self.breaks[first : stop + 1], end, False, intervals,
                              self.absolute_breaks)

    def evaluate_grid(self, segment: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
        values = horner(self.coeffs[segment][:, None], u[..., None], derivative)
        if derivative == 0 and self._long_steps is not None:
            rows, axes = np.nonzero(self._long_steps[segment])  # segment: (m,), u: (m, q)
            u = np.broadcast_to(u, values.shape[:2])
            values[rows, :, axes] = self._between(segment[rows][:, None], axes[:, None], u[rows])
        return values

    def speed_grid(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """|P_k'(u)| at u of shape (m, q) for segments (m,): (m, q) (see _speed_rows)."""
        return self._speed_rows(segment, np.ascontiguousarray(u.T)).T

    def speed_at_nodes(self, segment: np.ndarray, low: np.ndarray, width: np.ndarray,
                       nodes: np.ndarray) -> np.ndarray:
        """One row of speeds per node, each over all the segments: (nodes, m)."""
        return self._speed_rows(segment, low[None, :] + width[None, :] * nodes[:, None])

    def _speed_rows(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """|P_k'(u)| for u of shape (q, m), segment k = segment[j] in column j.

        Horner on each coordinate separately, the squares added in coordinate
        order: the same operations as norms(evaluate_grid(..., 1)), but with
        numpy's inner loops running along the segments, SPEED_COLUMNS at a
        time so that the temporaries stay in the cache.  Where the plain sum
        of squares leaves the safe range, the overflow-safe norm redoes it.
        """
        speed = np.empty(u.shape)
        for first in range(0, u.shape[1], SPEED_COLUMNS):
            columns = slice(first, first + SPEED_COLUMNS)
            coeffs = self.coeffs[segment[columns]]  # (w, 4, D)
            slopes = [(3.0 * coeffs[:, 0, axis], 2.0 * coeffs[:, 1, axis], coeffs[:, 2, axis])
                      for axis in range(coeffs.shape[2])]
            velocity = np.empty(coeffs.shape[0])
            for at, out in zip(u[:, columns], speed[:, columns], strict=True):
                for axis, (a, b, c) in enumerate(slopes):
                    np.multiply(a, at, out=velocity)
                    velocity += b
                    velocity *= at
                    velocity += c
                    if axis == 0:
                        np.multiply(velocity, velocity, out=out)
                    else:
                        velocity *= velocity
                        out += velocity
                np.sqrt(out, out=out)
        unsafe = ~((speed > 1e-150) & (speed < 1e150))
        if unsafe.any():
            columns = np.flatnonzero(unsafe.any(axis=0))
            speed[:, columns] = norms(horner(self.coeffs[segment[columns]][:, None], u[:, columns].T[..., None], 1)).T
        return speed

    def is_finite(self) -> bool:
        return bool(np.isfinite(self.coeffs).all())

    def positions_finite(self) -> bool:
        """Whether every position is computed from finite numbers: the
        coefficients are finite, except the slopes of straight steps that
        evaluate reads as (1 - u) d_k + u d_k+1 (``_long_steps``)."""
        finite = np.isfinite(self.coeffs)
        if finite.all():
            return True
        steps = self._long_steps
        if steps is None:
            return False
        finite[:, 2] |= steps
        return bool(finite.all())

    def critical_points(self) -> tuple[np.ndarray, np.ndarray]:
        """(segment, u) where some coordinate has P'(u) = 0, 0 < u < 1: the
        roots of 3a u^2 + 2b u + c, in their stable form."""
        coeffs = self.coeffs
        a, b, c = 3.0 * coeffs[:, 0], 2.0 * coeffs[:, 1], coeffs[:, 2]  # (S, D) each
        with np.errstate(all="ignore"):
            root_term = np.sqrt(b * b - 4.0 * a * c)
            # q = -(b + sign(b) sqrt(disc)) / 2; the roots are q / a and c / q.
            q = -0.5 * (b + np.where(b < 0.0, -root_term, root_term))
            first = np.where(a != 0.0, q / a, np.where(b != 0.0, -c / b, np.nan))
            second = np.where(q != 0.0, c / q, np.nan)
        roots = np.stack([first, second], axis=-1)  # (S, D, 2)
        valid = np.isfinite(roots) & (roots > 0.0) & (roots < 1.0)
        segment = np.broadcast_to(np.arange(coeffs.shape[0])[:, None, None], roots.shape)
        return segment[valid], roots[valid]

    def bezier_controls(self, next_start: np.ndarray | None = None) -> np.ndarray:
        """The cubic Bezier control points P1, P2, P3 of every segment: (segments, 3, dims).

        A segment's power form a u^3 + b u^2 + c u + d is the Bezier curve
        with P0 = d, P1 = d + c/3, P2 = d + (2c + b)/3, P3 = a + b + c + d.
        P3 is taken as the next segment's d (the same point mathematically:
        the curve is C0), after the last segment as ``next_start`` (the
        first d of the segments that follow) or the exact end point, so that
        a path passes through exactly the points the samples start with.
        """
        b, c, d = self.coeffs[:, 1], self.coeffs[:, 2], self.coeffs[:, 3]
        control = np.empty((d.shape[0], 3, d.shape[1]))
        with np.errstate(all="ignore"):
            control[:, 0] = d + c / 3.0
            control[:, 1] = d + (2.0 * c + b) / 3.0
        control[:-1, 2] = d[1:]
        control[-1, 2] = self.end_point if next_start is None else next_start
        return control


def horner(c: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
    """Evaluate cubic coefficients c[..., 4, D] (u^3 first) at u (broadcast
    against c[..., 0, :]) by Horner's rule, in a fixed operation order."""
    a, b, cc, d = c[..., 0, :], c[..., 1, :], c[..., 2, :], c[..., 3, :]
    if derivative == 0:
        return ((a * u + b) * u + cc) * u + d
    if derivative == 1:
        return (3.0 * a * u + 2.0 * b) * u + cc
    if derivative == 2:
        return 6.0 * a * u + 2.0 * b
    if derivative == 3:
        return np.broadcast_to(6.0 * a, np.broadcast_shapes(a.shape, u.shape)).copy()
    return np.zeros(np.broadcast_shapes(a.shape, u.shape))
