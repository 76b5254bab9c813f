"""linear: straight segments p_k -> p_k+1 (C0).  Over x (--knots x) the same
polyline, its knot intervals h_k = x_{k+1} - x_k: t is x."""

from __future__ import annotations

import numpy as np

from spline_cli.curves.base import CurveSpec, LocalPlan, pair_padding
from spline_cli.curves.over_x import check_increasing_x
from spline_cli.model.control import ControlCurve


def linear_pairs(points: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    coeffs = np.zeros((points.shape[0] - 1, 4, points.shape[1]))
    coeffs[:, 2] = points[1:] - points[:-1]
    coeffs[:, 3] = points[:-1]
    return coeffs, np.ones(coeffs.shape[0])


def linear_pairs_over_x(points: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    coeffs, _ = linear_pairs(points, tangents)
    return coeffs, coeffs[:, 2, 0].copy()  # h_k = x_{k+1} - x_k


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    if spec.knots == "x":
        check_increasing_x(curve, "linear with --knots x")
        return LocalPlan(curve.points, None, pair_padding(False), 2, linear_pairs_over_x, segments, False,
                         knots_at_x=True)
    closed = spec.ends == "closed"
    return LocalPlan(curve.points, None, pair_padding(closed), 2, linear_pairs, segments, closed)
