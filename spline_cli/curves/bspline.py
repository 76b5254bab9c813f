"""bspline: the uniform cubic B-spline, 1/6 [u^3 u^2 u 1] . M_BSpline .
[p_k-1, p_k, p_k+1, p_k+2] (C2, inside the convex hull of its four points)."""

from __future__ import annotations

from spline_cli.curves.base import CurveSpec, LocalPlan, MatrixSegments, window_padding
from spline_cli.model.basis import BSPLINE_SCALE, M_BSpline
from spline_cli.model.control import ControlCurve


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    # clamped triples the end points (d3's curveBasis): the curve starts at p_0.
    padding = window_padding(spec.ends, repeat=2 if spec.ends == "clamped" else 1)
    return LocalPlan(curve.points, None, padding, 4, MatrixSegments(M_BSpline, BSPLINE_SCALE), segments,
                     spec.ends == "closed")
