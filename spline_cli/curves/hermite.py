"""hermite: segments from two points and their tangents, the primitive the
other interpolating types hand their tangents to (as scipy's
CubicHermiteSpline): [u^3 u^2 u 1] . M_Hermite . [p_k, p_k+1, D_k, D_k+1]."""

from __future__ import annotations

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.curves.base import CurveSpec, LocalPlan, pair_padding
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
    coeffs = hermite_segments(points[:-1], points[1:], tangents[:-1], tangents[1:])
    return coeffs, np.ones(coeffs.shape[0])


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    points = curve.points
    if curve.tangents is None:
        raise DataError('hermite needs tangents (dx, dy columns, --tangent-columns, or a JSON "tangents" list)')
    if tuple(curve.tangents.shape) != tuple(points.shape):
        raise DataError(f"hermite needs one tangent per point: {len(curve.tangents)} tangents for {len(points)} points")
    closed = spec.ends == "closed"
    return LocalPlan(points, curve.tangents, pair_padding(closed), 2, hermite_pairs, segments, closed)
