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
"""

from __future__ import annotations

import numpy as np

from spline_cli.curves.base import CurveSpec, LocalPlan, pair_padding
from spline_cli.curves.hermite import hermite_pairs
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


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    points = np.asarray(curve.points, dtype=float)
    with np.errstate(all="ignore"):  # an overflow is reported when sampled
        tangents = natural_tangents(points, spec.ends)
    closed = spec.ends == "closed"
    return LocalPlan(points, tangents, pair_padding(closed), 2, hermite_pairs, segments, closed)
