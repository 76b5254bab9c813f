"""natural: the C2 interpolating cubic spline at parameters t_i = i
(d3-shape's curveNatural, scipy's CubicSpline, plotutils' ``spline -k 0``).

Its tangents D_i come from one tridiagonal system (global, not local
control), then every segment is the Hermite segment of p_k, p_k+1, D_k,
D_k+1.  With t_i = i, C2 continuity at p_i reads

    D_{i-1} + 4 D_i + D_{i+1} = 3 (p_{i+1} - p_{i-1}),

closed by P''(t_0) = P''(t_{n-1}) = 0 (natural: 2 D_0 + D_1 = 3 (p_1 - p_0)
and D_{n-2} + 2 D_{n-1} = 3 (p_{n-1} - p_{n-2})), by D_0 = D_{n-1} = 0
(``--ends zero``: scipy's bc_type="clamped"), or by indices modulo n
(``closed``: periodic, a cyclic system).

Over x (--knots x, spline_cli.curves.over_x: t_i = x_i, h_i = x_{i+1} -
x_i, secants d_i = (y_{i+1} - y_i) / h_i) the unknowns are the slopes m_i =
dy/dx, and equal second derivatives on both sides of x_i read

    mu_i m_{i-1} + 2 m_i + lambda_i m_{i+1} = 3 (mu_i d_{i-1} + lambda_i d_i),
    mu_i = h_i / (h_{i-1} + h_i),  lambda_i = h_{i-1} / (h_{i-1} + h_i)

(the rows above divided by two when every h_i = 1), with the natural ends
2 m_0 + m_1 = 3 d_0 and m_{n-2} + 2 m_{n-1} = 3 d_{n-2}: scipy's
CubicSpline(x, y, bc_type="natural").  ``zero`` is m_0 = m_{n-1} = 0
("clamped"); ``closed`` is periodic ("periodic"), the last point repeating
the first one a period later: points 0 .. n-2 with indices modulo n - 1.
"""

from __future__ import annotations

import numpy as np

from spline_cli.curves.base import CurveSpec, LocalPlan, pair_padding
from spline_cli.curves.hermite import hermite_pairs, slope_pairs
from spline_cli.curves.over_x import check_increasing_x, check_periodic, unit_x_tangents
from spline_cli.curves.tridiagonal import solve_cyclic, solve_tridiagonal
from spline_cli.model.control import ControlCurve


def natural_tangents(points: np.ndarray, ends: str) -> np.ndarray:
    """Tangents D_i (per unit of t, t_i = i) of the C2 interpolating cubic
    spline: (n, dims).  ``ends``: ``closed`` periodic, ``zero`` D_0 = D_{n-1}
    = 0, anything else natural (zero second derivative at both ends)."""
    n = points.shape[0]
    if ends == "closed":
        rhs = 3.0 * (np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0))
        return solve_cyclic(1.0, 4.0, 1.0, rhs)
    lower, diag, upper = np.ones(n), np.full(n, 4.0), np.ones(n)
    rhs = np.empty_like(points)
    rhs[1:-1] = 3.0 * (points[2:] - points[:-2])
    if ends == "zero":
        diag[[0, -1]], upper[0], lower[-1] = 1.0, 0.0, 0.0
        rhs[[0, -1]] = 0.0
    else:
        diag[[0, -1]] = 2.0
        rhs[0], rhs[-1] = 3.0 * (points[1] - points[0]), 3.0 * (points[-1] - points[-2])
    return solve_tridiagonal(lower, diag, upper, rhs)


def natural_slopes(points: np.ndarray, ends: str) -> np.ndarray:
    """Slopes dy/dx (and dz/dx, ...) of the C2 interpolating cubic spline over
    x at every point: (n, dims - 1).  points: (n, dims), x strictly
    increasing; ``ends`` as for natural_tangents (``closed``: the last point
    repeats the first, and so does its slope)."""
    x, values = points[:, 0], points[:, 1:]
    h = x[1:] - x[:-1]
    secants = (values[1:] - values[:-1]) / h[:, None]
    if ends == "closed":  # rows 0 .. n-2, h_{-1} = h_{n-2}: the interval before x_0 is the period's last
        before, after = np.roll(h, 1), h
        span = before + after
        lower, upper = after / span, before / span
        rhs = 3.0 * (lower[:, None] * np.roll(secants, 1, axis=0) + upper[:, None] * secants)
        if h.shape[0] == 2:  # both neighbours of each point are the other point
            slopes = solve_tridiagonal(np.array([0.0, 1.0]), np.full(2, 2.0), np.array([1.0, 0.0]), rhs)
        else:
            slopes = solve_cyclic(lower, 2.0, upper, rhs)
        return np.concatenate([slopes, slopes[:1]])
    n = points.shape[0]
    lower, diag, upper = np.zeros(n), np.full(n, 2.0), np.zeros(n)
    rhs = np.empty_like(values)
    span = h[:-1] + h[1:]
    lower[1:-1], upper[1:-1] = h[1:] / span, h[:-1] / span
    rhs[1:-1] = 3.0 * (lower[1:-1, None] * secants[:-1] + upper[1:-1, None] * secants[1:])
    if ends == "zero":
        diag[[0, -1]] = 1.0
        rhs[[0, -1]] = 0.0
    else:
        upper[0], lower[-1] = 1.0, 1.0
        rhs[0], rhs[-1] = 3.0 * secants[0], 3.0 * secants[-1]
    return solve_tridiagonal(lower, diag, upper, rhs)


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    if spec.knots == "x":
        check_increasing_x(curve, "natural with --knots x")
        if spec.ends == "closed":
            check_periodic(curve, "natural with --knots x")
        points = np.asarray(curve.points, dtype=float)  # a global solve: every point at once
        with np.errstate(all="ignore"):  # an overflow is reported when sampled
            tangents = unit_x_tangents(natural_slopes(points, spec.ends))
        return LocalPlan(points, tangents, pair_padding(False), 2, slope_pairs, segments, False, knots_at_x=True)
    points = np.asarray(curve.points, dtype=float)
    with np.errstate(all="ignore"):  # an overflow is reported when sampled
        tangents = natural_tangents(points, spec.ends)
    closed = spec.ends == "closed"
    return LocalPlan(points, tangents, pair_padding(closed), 2, hermite_pairs, segments, closed)
