"""monotone: Fritsch-Carlson monotone cubic interpolation of every other
coordinate as a function of the first (x), exactly scipy's PchipInterpolator:
tangents from each point's two neighbouring secants, zero where the data
turns, so the curve never overshoots the data; then Hermite segments.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from spline_cli.common.errors import DataError, shown
from spline_cli.curves.base import CurveSpec, LocalPlan, Padding, windows
from spline_cli.curves.hermite import hermite_segments
from spline_cli.model.control import ControlCurve


def check_increasing_x(points: np.ndarray, line_of: Callable[[int], int | None] = lambda point: None) -> None:
    """Monotone interpolation is of y as a function of x: x must increase.
    The error is located at the offending point's input line (``line_of``)."""
    x = points[:, 0]
    bad = np.flatnonzero(~(np.diff(x) > 0.0))
    if bad.size:
        i = int(bad[0]) + 1
        raise DataError(
            f"monotone needs strictly increasing x (the first coordinate): point {i} has x = {shown(x[i])},"
            f" not greater than point {i - 1}'s x = {shown(x[i - 1])}",
            line=line_of(i),
        )


def _interior_slopes(h_before: np.ndarray, h_after: np.ndarray, before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slope at a point between secants ``before`` and
    ``after`` (intervals h_before, h_after): 0 where the data turns or is
    flat, else the weighted harmonic mean (Fritsch and Butland's weights)."""
    w1 = (2.0 * h_after + h_before)[:, None]
    w2 = (h_after + 2.0 * h_before)[:, None]
    turns = (np.sign(before) != np.sign(after)) | (before == 0.0) | (after == 0.0)
    safe_before = np.where(turns, 1.0, before)
    safe_after = np.where(turns, 1.0, after)
    mean = (w1 + w2) / (w1 / safe_before + w2 / safe_after)
    return np.where(turns, 0.0, mean)


def _end_slopes(h_end: np.ndarray, h_next: np.ndarray, end: np.ndarray, following: np.ndarray) -> np.ndarray:
    """The one-sided three-point slope at an end point, made shape-preserving
    (scipy's PchipInterpolator end condition)."""
    slope = (((2.0 * h_end + h_next)[:, None]) * end - h_end[:, None] * following) / (h_end + h_next)[:, None]
    slope = np.where(np.sign(slope) != np.sign(end), 0.0, slope)
    overshoot = (np.sign(end) != np.sign(following)) & (np.abs(slope) > 3.0 * np.abs(end))
    return np.where(overshoot, 3.0 * end, slope)


def monotone_segments(zero_ends: bool) -> Callable:
    """Segments of the monotone curve from windows p_{k-1} .. p_{k+2}, the end
    points repeated once (a zero-length x interval marks an end).

    Segment k is x(u) = x_k + h_k u and y(u) the Hermite cubic with slopes
    dy/dx m_k, m_{k+1}: tangents (h_k, h_k m) per unit of u.  Its knot
    interval is h_k, so the global parameter t is x - x_0.
    """
    def segments(padded: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        local, origin = windows(padded)
        with np.errstate(all="ignore"):
            x, values = local[:, :, 0], local[:, :, 1:]
            h = np.diff(x, axis=1)  # (S, 3): h01, h12, h23
            secants = np.diff(values, axis=1) / h[:, :, None]
            h01, h12, h23 = h[:, 0], h[:, 1], h[:, 2]
            s01, s12, s23 = secants[:, 0], secants[:, 1], secants[:, 2]
            first, last = (h01 == 0.0)[:, None], (h23 == 0.0)[:, None]
            start = np.where(first, _end_slopes(h12, h23, s12, s23), _interior_slopes(h01, h12, s01, s12))
            end = np.where(last, _end_slopes(h12, h01, s12, s01), _interior_slopes(h12, h23, s12, s23))
            alone = first & last  # two points: the straight line
            start, end = np.where(alone, s12, start), np.where(alone, s12, end)
            if zero_ends:
                start, end = np.where(first, 0.0, start), np.where(last, 0.0, end)
            scale = h12[:, None]
            start_tangent = np.concatenate([scale, scale * start], axis=1)
            end_tangent = np.concatenate([scale, scale * end], axis=1)
            coeffs = hermite_segments(origin, origin + local[:, 2], start_tangent, end_tangent)
        return coeffs, h12

    return segments


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    check_increasing_x(np.asarray(curve.points, dtype=float), curve.line_of)
    return LocalPlan(curve.points, None, Padding(1, 1, "repeat"), 4, monotone_segments(zero_ends=spec.ends == "zero"),
                     segments, False)
