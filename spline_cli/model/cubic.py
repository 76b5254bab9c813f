"""The piecewise cubic: per-segment coefficients over breakpoints, the common
representation of every local curve type (as scipy's PPoly)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class PiecewiseCubic:
    """Per-segment cubic coefficients, the common representation of every
    local curve type.

    coeffs: (segments, 4, dims), rows for u^3, u^2, u, 1, so that
    P_k(u) = [u^3 u^2 u 1] . coeffs[k].
    breaks: (segments + 1,) global parameter t at the joints; segment k runs
    over t in [breaks[k], breaks[k+1]] with u = (t - breaks[k]) / h_k.
    end_point: (dims,) the exact value P_{S-1}(1), kept separately so that an
    interpolating curve ends exactly on its last point (Horner at u = 1 would
    round).  For a closed curve it is the start point.
    """

    coeffs: np.ndarray
    breaks: np.ndarray
    end_point: np.ndarray
    closed: bool = False

    @property
    def segment_count(self) -> int:
        return int(self.coeffs.shape[0])

    @property
    def dims(self) -> int:
        return int(self.coeffs.shape[2])

    def evaluate(self, segment: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
        """P_k(u) (or its derivative with respect to u) at paired arrays of
        segment indices and local parameters: shape (len(u), dims)."""
        c = self.coeffs[np.asarray(segment)]
        u = np.asarray(u, dtype=float)[:, None]
        return horner(c, u, derivative)

    def sample_uniform(self, samples_per_segment: int) -> np.ndarray:
        """Every segment at u = 0, 1/N, ..., (N-1)/N: shape (segments * N, dims),
        without the final end point."""
        u = np.arange(samples_per_segment) / samples_per_segment
        segments, dims = self.segment_count, self.dims
        # Evaluate as (N, S*D): long inner loops for numpy, then reorder to
        # segment-major rows.  The same scalar operations as ``horner``.
        flat = np.ascontiguousarray(self.coeffs.transpose(1, 0, 2)).reshape(4, 1, segments * dims)
        values = horner(flat.transpose(1, 0, 2), u[:, None], 0)  # (N, S*D)
        return values.reshape(samples_per_segment, segments, dims).transpose(1, 0, 2).reshape(-1, dims)


def horner(c: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
    """Evaluate cubic coefficients c[..., 4, D] (u^3 first) at u (broadcast
    against c[..., 0, :]) by Horner's rule, in a fixed operation order."""
    a, b, cc, d = c[..., 0, :], c[..., 1, :], c[..., 2, :], c[..., 3, :]
    if derivative == 0:
        return ((a * u + b) * u + cc) * u + d
    if derivative == 1:
        return (3.0 * a * u + 2.0 * b) * u + cc
    if derivative == 2:
        return 6.0 * a * u + 2.0 * b
    if derivative == 3:
        return np.broadcast_to(6.0 * a, np.broadcast_shapes(a.shape, u.shape)).copy()
    return np.zeros(np.broadcast_shapes(a.shape, u.shape))
