"""The lecture's basis matrices and blending functions.

Every curve type in spline-cli is a piecewise cubic

    P_k(u) = [u^3 u^2 u 1] . M . G_k,   0 <= u <= 1,

where M is one of the matrices below and G_k the segment's geometry.  The
matrices are written exactly as on the lecture's slides; rows give the
coefficients of u^3, u^2, u and 1, columns the geometry entries.
"""

from __future__ import annotations

import numpy as np

#: Hermite: G_k = [p_k, p_{k+1}, Dp_k, Dp_{k+1}] (inverse of the boundary matrix).
M_Hermite = np.array(
    [
        [2.0, -2.0, 1.0, 1.0],
        [-3.0, 3.0, -2.0, -1.0],
        [0.0, 0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0, 0.0],
    ]
)

#: Uniform cubic B-spline, without its factor 1/6 (BSPLINE_SCALE):
#: G_k = [p_{k-1}, p_k, p_{k+1}, p_{k+2}].
M_BSpline = np.array(
    [
        [-1.0, 3.0, -3.0, 1.0],
        [3.0, -6.0, 3.0, 0.0],
        [-3.0, 0.0, 3.0, 0.0],
        [1.0, 4.0, 1.0, 0.0],
    ]
)

#: The B-spline's factor: P(u) = 1/6 [u^3 u^2 u 1] M_BSpline G_k.
BSPLINE_SCALE = 6.0


def cardinal_scale(tension: float) -> float:
    """The lecture's s = (1 - t) / 2 for tension t."""
    return (1.0 - tension) / 2.0


def M_Cardinal(s: float) -> np.ndarray:
    """Cardinal matrix for s = (1 - t)/2: M_Hermite times the tangent matrix.

    G_k = [p_{k-1}, p_k, p_{k+1}, p_{k+2}].  s = 1/2 is Catmull-Rom.
    """
    return np.array(
        [
            [-s, 2.0 - s, s - 2.0, s],
            [2.0 * s, s - 3.0, 3.0 - 2.0 * s, -s],
            [-s, 0.0, s, 0.0],
            [0.0, 1.0, 0.0, 0.0],
        ]
    )


def power_basis(u: np.ndarray, derivative: int = 0) -> np.ndarray:
    """Rows [u^3 u^2 u 1] (or their derivative) for each u: shape (len(u), 4)."""
    u = np.asarray(u, dtype=float)
    one = np.ones_like(u)
    zero = np.zeros_like(u)
    if derivative == 0:
        rows = (u * u * u, u * u, u, one)  # products, not np.power (see numerics)
    elif derivative == 1:
        rows = (3.0 * (u * u), 2.0 * u, one, zero)
    elif derivative == 2:
        rows = (6.0 * u, 2.0 * one, zero, zero)
    elif derivative == 3:
        rows = (6.0 * one, zero, zero, zero)
    else:
        rows = (zero, zero, zero, zero)
    return np.stack(rows, axis=-1)


def blending_functions(matrix: np.ndarray, u: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """Blending functions BF_j(u) = ([u^3 u^2 u 1] . M)_j / scale: shape (len(u), 4)."""
    return power_basis(u) @ matrix / scale


def apply_basis(matrix: np.ndarray, geometry: np.ndarray) -> np.ndarray:
    """Coefficients M . G_k for every segment k at once.

    geometry: (segments, 4, dims) -> coefficients (segments, 4, dims), rows for
    u^3, u^2, u, 1.  Written as sixteen element-wise products in a fixed order
    instead of a BLAS matrix product so that the result does not depend on the
    CPU's summation order or thread count (byte-identical output everywhere).
    Zero entries are skipped: they contribute nothing and must not turn an
    infinity into NaN.
    """
    segments, _, dims = geometry.shape
    out = np.zeros((segments, 4, dims))
    for row in range(4):
        for col in range(4):
            weight = matrix[row, col]
            if weight == 1.0:
                out[:, row] += geometry[:, col]
            elif weight != 0.0:
                out[:, row] += weight * geometry[:, col]
    return out
