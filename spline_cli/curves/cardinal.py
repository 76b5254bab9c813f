"""cardinal: [u^3 u^2 u 1] . M_Cardinal(s) . [p_k-1, p_k, p_k+1, p_k+2] with
s = (1 - t) / 2 for tension t (t = 0: Catmull-Rom; t = 1: straight segments).

Over x (--knots x, spline_cli.curves.over_x) the tangent at p_k is the
non-uniform cardinal slope

    m_k = (1 - t) (y_{k+1} - y_{k-1}) / (x_{k+1} - x_{k-1}),

the uniform D_k = s (p_{k+1} - p_{k-1}) divided by half the knot span
t_{k+1} - t_{k-1} (1 for uniform knots).  Per unit of u that is h_{k-1} m_k
on the segment before p_k and h_k m_k after it: the uniform tangent times
2 h / (h_{k-1} + h_k), Kochanek and Bartels' adjustment for uneven steps
(1984, with their bias and continuity 0), so dy/dx is continuous.

The end policies keep their phantom points and give each the knot a uniform
phantom has, one knot interval beyond the end: x_{-1} = x_0 - h_0 =
2 x_0 - x_1 (likewise after x_{n-1}).  So ``double`` and ``clamped``
(y_{-1} = y_0) give m_0 = (1 - t) (y_1 - y_0) / (2 h_0) = s (y_1 - y_0) / h_0,
s times the end secant, which is the uniform end tangent s (p_1 - p_0) when
h_0 = 1; ``zero`` (y_{-1} = y_1) gives m_0 = 0, a flat end; ``closed`` is
periodic in x, the neighbours of the ends taken one period P = x_{n-1} - x_0
round (p_{-1} = p_{n-2} - P, p_n = p_1 + P), the last point repeating the
first.  With x_i = x_0 + i (unit steps) and t = 0 the curve is the uniform
one; for any t, y(u) is.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from spline_cli.curves.base import CurveSpec, LocalPlan, MatrixSegments, window_padding
from spline_cli.curves.hermite import hermite_over_x
from spline_cli.curves.over_x import check_increasing_x, check_periodic
from spline_cli.model.basis import M_Cardinal, cardinal_scale
from spline_cli.model.control import ControlCurve


def cardinal_over_x_segments(tension: float) -> Callable:
    """Segments over x for every window of four padded points: Hermite with
    the slopes m_k above, tangents h_k (1, m_k) per unit of u."""
    spread = 1.0 - tension  # 2 s

    def segments(padded: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        chords = padded[2:] - padded[:-2]  # p_{j+1} - p_{j-1} for rows j = 1 .. m-2
        slopes = spread * chords[:, 1:] / chords[:, :1]
        starts, finishes = padded[1:-2], padded[2:-1]
        intervals = finishes[:, 0] - starts[:, 0]
        scale = intervals[:, None]
        start_tangents = np.concatenate([scale, scale * slopes[:-1]], axis=1)
        end_tangents = np.concatenate([scale, scale * slopes[1:]], axis=1)
        return hermite_over_x(starts, finishes, start_tangents, end_tangents, intervals), intervals

    return segments


def plan(curve: ControlCurve, spec: CurveSpec, segments: int, tension: float | None = None) -> LocalPlan:
    """``tension``: overrides the spec's (uniform Catmull-Rom is tension 0)."""
    tension = spec.tension if tension is None else tension
    if spec.knots == "x":
        check_increasing_x(curve, "cardinal with --knots x")
        if spec.ends == "closed":
            check_periodic(curve, "cardinal with --knots x")
        padding = window_padding(spec.ends, over_x=True)
        return LocalPlan(curve.points, None, padding, 4, cardinal_over_x_segments(tension), segments, False,
                         knots_at_x=True)
    matrix = M_Cardinal(cardinal_scale(tension))
    return LocalPlan(curve.points, None, window_padding(spec.ends), 4, MatrixSegments(matrix, 1.0), segments,
                     spec.ends == "closed")
