"""Small numerical building blocks with a fixed operation order.

Everything that reaches an output digit is computed with correctly rounded
operations in an order that does not depend on the CPU or the numpy version
(docs/reference.md section 6: the same bytes on every machine).
"""

from __future__ import annotations

import math

import numpy as np

from spline_cli.common.errors import DataError


def norms(vectors: np.ndarray) -> np.ndarray:
    """Euclidean norms over the last axis, without overflow or underflow.

    The squares are added in coordinate order (not by einsum or a SIMD
    reduction, whose order can vary), so the digits are the same on every
    CPU.  Where the plain sum of squares leaves the safe range, it is redone
    with each vector scaled by its largest component.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        result = np.sqrt(sum_of_squares(vectors))
    unsafe = ~((result > 1e-150) & (result < 1e150))
    if unsafe.any():
        rows = vectors[unsafe]
        scale = np.max(np.abs(rows), axis=-1) if rows.shape[-1] else np.zeros(rows.shape[:-1])
        safe = np.where((scale == 0.0) | ~np.isfinite(scale), 1.0, scale)
        with np.errstate(over="ignore", invalid="ignore"):
            result[unsafe] = scale * np.sqrt(sum_of_squares(rows / safe[..., None]))
    return result


def sum_of_squares(vectors: np.ndarray) -> np.ndarray:
    """x_0^2 + x_1^2 + ... over the last axis, added in that order."""
    return sum_of_products(vectors, vectors)


def sum_of_products(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """x_0 y_0 + x_1 y_1 + ... over the last axis, added in that order (no
    BLAS, no SIMD reduction: the same digits on every CPU)."""
    if first.shape[-1] == 0:
        return np.zeros(first.shape[:-1])
    total = first[..., 0] * second[..., 0]
    for axis in range(1, first.shape[-1]):
        total = total + first[..., axis] * second[..., axis]
    return total


def sequential_sum(terms: np.ndarray) -> np.ndarray:
    """Sum over axis 1 strictly in order (np.add.accumulate is sequential by
    definition), so that no numpy version or CPU's SIMD reduction can change
    the last digit."""
    return np.add.accumulate(terms, axis=1)[:, -1]


def curvature_from(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Curvature from P' and P'' (rows, dims): signed in 2-D (positive where
    the curve turns left), its magnitude in more dimensions, 0 where P' = 0.

    kappa = |P' x P''| / |P'|^3 does not change when P' is divided by a and
    P'' by b, up to the factor b / a^2: each is scaled by its largest
    component first, so that no power overflows or underflows.
    """
    with np.errstate(all="ignore"):
        a = np.max(np.abs(first), axis=1)
        b = np.max(np.abs(second), axis=1)
        e = first / np.where(a == 0.0, 1.0, a)[:, None]
        f = second / np.where(b == 0.0, 1.0, b)[:, None]
        dims = first.shape[1]
        if dims == 2:
            cross = e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0]
        elif dims == 3:
            cross = norms(np.cross(e, f))
        else:  # |e x f| by Lagrange's identity
            ee, ff, ef = sum_of_squares(e), sum_of_squares(f), sum_of_products(e, f)
            cross = np.sqrt(np.maximum(ee * ff - ef * ef, 0.0))
        length = norms(e)
        # length * length * length, not length**3: np.power's SIMD paths are
        # not correctly rounded, so their last digit depends on the CPU
        kappa = (b / np.where(a == 0.0, 1.0, a)) / np.where(a == 0.0, 1.0, a) * cross / (length * length * length)
    return np.where(a == 0.0, 0.0, kappa)


#: The overflow error's message (a curve value, derivative or measure is not representable).
OVERFLOW = "the curve leaves the range of double precision numbers (values too large)"
#: The curve types computed near the top of double range wherever their values are finite:
#: linear's steps as (1 - u) p_k + u p_k+1, polynomial with an exact power-of-two scale.
COMPUTED_NEAR_THE_TOP = ("linear", "polynomial")


def overflow() -> DataError:
    """The error for a curve whose values cannot be represented."""
    return DataError(OVERFLOW)


def near_the_top(curve_type: str) -> str:
    """Why a curve of ``curve_type`` (not linear or polynomial) overflows:
    its coefficients are differences and sums of the points (windows
    relative to p_k, tangents p_k+1 - p_k-1), which overflow before the
    curve itself need leave the range."""
    return (f"{curve_type} cannot be computed this near the top of double precision (about 1.8e308): its"
            " coefficients (differences of the points) or values overflow; only linear and polynomial curves"
            " are computed there (or scale the data down)")


#: Points beyond this magnitude are near the top of double range: a difference or a sum of two
#: of them, or twice one, may overflow (the largest double is about 1.8e308).
NEAR_THE_TOP = float(np.finfo(float).max) / 4


def explained(error: DataError, curve_type: str | None, points: object = None) -> DataError:
    """``error``, if it is the overflow error of a curve type other than
    linear and polynomial whose points (an (n, dims) array) come near the
    top of double range, with that cause said instead (near_the_top), so
    that convert, info and the Python API give the same line.  Points of
    ordinary size whose curve overflows (a tension of -1000) keep the
    plain overflow line: the curve itself leaves the range."""
    if (curve_type is not None and curve_type not in COMPUTED_NEAR_THE_TOP and error.message.endswith(OVERFLOW)
            and isinstance(points, np.ndarray) and points.size
            and float(np.max(np.abs(points))) > NEAR_THE_TOP):
        error.message = error.message[: -len(OVERFLOW)] + near_the_top(curve_type)
    return error


def check_finite(values: np.ndarray) -> None:
    """A value that cannot be represented is a data error, never inf in the output."""
    if not np.isfinite(values).all():
        raise overflow()


def exact_sum(values: np.ndarray, block: int = 1 << 14) -> float:
    """The correctly rounded sum of an array (math.fsum), a block of floats
    at a time: no Python float per element held at once."""
    return math.fsum(value for first in range(0, values.shape[0], block)
                     for value in values[first : first + block].tolist())
