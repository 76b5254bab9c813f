"""linear: straight segments p_k -> p_k+1 (C0)."""

from __future__ import annotations

import numpy as np

from spline_cli.curves.base import CurveSpec, LocalPlan, pair_padding
from spline_cli.model.control import ControlCurve


def linear_pairs(points: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    coeffs = np.zeros((points.shape[0] - 1, 4, points.shape[1]))
    coeffs[:, 2] = points[1:] - points[:-1]
    coeffs[:, 3] = points[:-1]
    return coeffs, np.ones(coeffs.shape[0])


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    closed = spec.ends == "closed"
    return LocalPlan(curve.points, None, pair_padding(closed), 2, linear_pairs, segments, closed)
