"""Curves over x (``--knots x``, issue 11): the knots at the points' first
coordinate, t_i = x_i, so that the curve is y(x) (and z(x), ...), as
scipy's ``CubicSpline(x, y)`` and ``PchipInterpolator`` and plotutils'
``spline`` draw a time series or any data with uneven x.

Segment k runs over [x_k, x_{k+1}], h_k = x_{k+1} - x_k, u = (x - x_k) / h_k.
Its tangents are slopes with respect to x: a slope m (dy/dx) is the tangent
h_k (1, m) per unit of u, so M_Hermite gives y(u), and x(u) = x_k + h_k u
(its coefficients are set to exactly that, not rounded through M_Hermite):
dx/dt = 1, and t at every sample is its x (spline_cli.curves.hermite's
``hermite_over_x`` and ``slope_pairs``; this module holds the checks).

``closed`` over x means periodic: the last point repeats the first one's
other coordinates one period P = x_{n-1} - x_0 later (scipy's
``bc_type="periodic"`` asks the same), so n points give n - 1 segments.
"""

from __future__ import annotations

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.common.names import coordinate_names
from spline_cli.model.control import ControlCurve

#: Points checked at a time (a point store spilled to disk is read a block at a time).
CHECK_ROWS = 1 << 18


def check_increasing_x(curve: ControlCurve, who: str) -> None:
    """x (the first coordinate) must increase strictly; else a DataError at
    the input line of the first point whose x is not greater than its
    predecessor's.  Reads CHECK_ROWS points at a time."""
    points = curve.points
    for first in range(0, max(1, points.shape[0] - 1), CHECK_ROWS):
        x = np.asarray(points[first : first + CHECK_ROWS + 1], dtype=float)[:, 0]  # one row of overlap
        bad = np.flatnonzero(~(x[1:] > x[:-1]))
        if bad.size:
            at = int(bad[0]) + 1
            i = first + at
            raise DataError(
                f"{who} needs strictly increasing x (the first coordinate): point {i} has x = {float(x[at])!r},"
                f" not greater than point {i - 1}'s x = {float(x[at - 1])!r}",
                line=curve.line_of(i),
            )


def check_periodic(curve: ControlCurve, who: str) -> None:
    """Closed over x is periodic: the last point must repeat the first one's
    coordinates after x (exactly), at a later x."""
    count = curve.points.shape[0]
    first = np.asarray(curve.points[0:1], dtype=float)[0, 1:]
    last = np.asarray(curve.points[count - 1 : count], dtype=float)[0, 1:]
    if not np.array_equal(first, last):
        names = ", ".join(coordinate_names(curve.dims)[1:])
        raise DataError(
            f"{who} --ends closed is periodic in x: the last point must repeat the first point's {names}"
            f" one period later (as scipy's bc_type='periodic'), got {last.tolist()} for {first.tolist()}",
            line=curve.line_of(count - 1),
        )


def unit_x_tangents(slopes: np.ndarray) -> np.ndarray:
    """Tangents (1, dy/dx, ...) from slopes (n, dims - 1): (n, dims)."""
    return np.concatenate([np.ones((slopes.shape[0], 1)), slopes], axis=1)
