"""hermite: segments from two points and their tangents, the primitive the
other interpolating types hand their tangents to (as scipy's
CubicHermiteSpline): [u^3 u^2 u 1] . M_Hermite . [p_k, p_k+1, D_k, D_k+1].

A point may carry two tangents, the one leaving it and the one arriving
there (columns dx, dy, dx_in, dy_in; JSON "tangents_in"): the curve is then
G1 or C0 at that joint, as a fit's pieces meet (spline_cli.fitting).

Over x (--knots x, spline_cli.curves.over_x) a tangent is read as a slope:
(dx, dy) gives dy/dx = dy / dx (its length and sense do not count, dx must
not be 0), and segment k's tangents per unit of u are h_k (1, dy/dx).
"""

from __future__ import annotations

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.curves.base import CurveSpec, LocalPlan, pair_padding
from spline_cli.curves.over_x import CHECK_ROWS, check_increasing_x
from spline_cli.model.basis import M_Hermite, apply_basis
from spline_cli.model.control import ControlCurve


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
    """Segments between consecutive points: (m - 1, 4, dims) and h_k = 1.

    tangents: (m, dims), one tangent D_k per point, or (m, 2 dims): the
    tangent leaving each point, then the one arriving there (dx, dy,
    dx_in, dy_in), so that segment k is built from D_k^out and D_{k+1}^in:
    a joint that is G1 or C0 only (a fit's, spline-cli fit) is exact."""
    dims = points.shape[1]
    leaving, arriving = (tangents, tangents) if tangents.shape[1] == dims else (tangents[:, :dims], tangents[:, dims:])
    coeffs = hermite_segments(points[:-1], points[1:], leaving[:-1], arriving[1:])
    return coeffs, np.ones(coeffs.shape[0])


def hermite_over_x(starts: np.ndarray, finishes: np.ndarray, start_tangents: np.ndarray,
                   end_tangents: np.ndarray, intervals: np.ndarray) -> np.ndarray:
    """Hermite segments (segments, 4, dims) from p_k to p_{k+1} over x: the
    tangents per unit of u have x component h_k (``intervals``, (segments,)),
    and x(u) is x_k + h_k u exactly (M_Hermite would round 3 h_k - 2 h_k - h_k
    to a few ulps instead of 0)."""
    coeffs = hermite_segments(starts, finishes, start_tangents, end_tangents)
    coeffs[:, :2, 0] = 0.0
    coeffs[:, 2, 0] = intervals
    coeffs[:, 3, 0] = starts[:, 0]
    return coeffs


def slope_pairs(points: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Segments between consecutive points over x from tangents read as
    slopes, dy/dx = dy / dx whatever their length and sense.

    points, tangents: (m, dims) rows -> coefficients (m - 1, 4, dims) and
    knot intervals h_k = x_{k+1} - x_k, (m - 1,).
    """
    x = points[:, 0]
    intervals = x[1:] - x[:-1]
    slopes = tangents / tangents[:, :1]  # (1, dy/dx, ...): the x component exactly 1
    scale = intervals[:, None]
    coeffs = hermite_over_x(points[:-1], points[1:], scale * slopes[:-1], scale * slopes[1:], intervals)
    return coeffs, intervals


def _check_slopes(curve: ControlCurve) -> None:
    """Over x every tangent needs dx != 0 (a slope dy/dx); read CHECK_ROWS at a time."""
    tangents = curve.tangents
    for first in range(0, tangents.shape[0], CHECK_ROWS):
        vertical = np.flatnonzero(np.asarray(tangents[first : first + CHECK_ROWS], dtype=float)[:, 0] == 0.0)
        if vertical.size:
            i = first + int(vertical[0])
            raise DataError(f"hermite with --knots x reads a tangent (dx, dy) as the slope dy/dx: point {i}'s"
                            " tangent has dx = 0", line=curve.line_of(i))


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    points = curve.points
    if curve.tangents is None:
        raise DataError('hermite needs tangents (dx, dy columns, --tangent-columns, or a JSON "tangents" list)')
    two_sided = curve.tangents.shape[1] == 2 * points.shape[1] and len(curve.tangents) == len(points)
    if tuple(curve.tangents.shape) != tuple(points.shape) and not two_sided:
        raise DataError(f"hermite needs one tangent per point: {len(curve.tangents)} tangents for {len(points)} points")
    if spec.knots == "x":
        if two_sided:
            raise DataError("hermite with --knots x reads one slope per point: incoming tangents (dx_in, dy_in)"
                            " need --knots uniform")
        check_increasing_x(curve, "hermite with --knots x")
        _check_slopes(curve)
        return LocalPlan(points, curve.tangents, pair_padding(False), 2, slope_pairs, segments, False,
                         knots_at_x=True)
    closed = spec.ends == "closed"
    return LocalPlan(points, curve.tangents, pair_padding(closed), 2, hermite_pairs, segments, closed)
