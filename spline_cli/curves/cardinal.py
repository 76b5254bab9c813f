"""cardinal: [u^3 u^2 u 1] . M_Cardinal(s) . [p_k-1, p_k, p_k+1, p_k+2] with
s = (1 - t) / 2 for tension t (t = 0: Catmull-Rom; t = 1: straight segments)."""

from __future__ import annotations

from spline_cli.curves.base import CurveSpec, LocalPlan, matrix_segments, window_padding
from spline_cli.model.basis import M_Cardinal, cardinal_scale
from spline_cli.model.control import ControlCurve


def plan(curve: ControlCurve, spec: CurveSpec, segments: int, tension: float | None = None) -> LocalPlan:
    """``tension``: overrides the spec's (uniform Catmull-Rom is tension 0)."""
    matrix = M_Cardinal(cardinal_scale(spec.tension if tension is None else tension))
    return LocalPlan(curve.points, None, window_padding(spec.ends), 4, matrix_segments(matrix, 1.0), segments,
                     spec.ends == "closed")
