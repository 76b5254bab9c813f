"""Data that flows between the stages: control curves in, piecewise curves out.

    readers  -> ControlCurve        (points, tangents, per-curve options)
    curves   -> PiecewiseCubic      (coefficients per segment, like scipy's PPoly)
             or BarycentricPolynomial (the lecture's "direct approach")
    sampling -> sample arrays
    writers  -> CSV / JSON / SVG

Both piecewise classes share one interface: ``segment_count``, ``dims``,
``breaks`` (the global parameter t at each joint), ``closed``,
``evaluate(segment, u, derivative)`` and ``end_point``.  Samplers, writers
and inspectors use only that interface.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class ControlCurve:
    """One input curve as read from a file.

    points: (n, dims) float array; tangents: (n, dims) or None.
    curve_id: the id from the input (``curve``/``id`` column or JSON ``id``),
    or None when the input names none (the writer then uses the position).
    options: per-curve options from JSON (type, tension, alpha, ends, samples).
    source: the file name for messages (``<stdin>`` for standard input);
    line: the input line where the curve starts, when there is one.
    """

    points: np.ndarray
    tangents: np.ndarray | None = None
    curve_id: Any = None
    options: dict[str, Any] = field(default_factory=dict)
    source: str = "<input>"
    line: int | None = None

    @property
    def dims(self) -> int:
        return int(self.points.shape[1])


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


@dataclass
class BarycentricPolynomial:
    """One polynomial of degree m-1 through m points at parameters t_i = i
    (the lecture's "direct approach"), evaluated in the second (true)
    barycentric form instead of by inverting the Vandermonde matrix: stable,
    O(m) per sample, and exact at the nodes.

    Span k (t in [k, k+1]) plays the role of segment k, with u = t - k.
    points: (m, dims); weights: (m,) barycentric weights, largest magnitude 1.
    """

    points: np.ndarray
    weights: np.ndarray
    closed: bool = False

    @property
    def segment_count(self) -> int:
        return int(self.points.shape[0] - 1)

    @property
    def dims(self) -> int:
        return int(self.points.shape[1])

    @property
    def breaks(self) -> np.ndarray:
        return np.arange(self.points.shape[0], dtype=float)

    @property
    def end_point(self) -> np.ndarray:
        return self.points[-1].copy()

    def evaluate(self, segment: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
        t = np.asarray(segment, dtype=float) + np.asarray(u, dtype=float)
        return self.evaluate_at(t, derivative)

    def sample_uniform(self, samples_per_segment: int) -> np.ndarray:
        n = samples_per_segment
        t = (np.arange(self.segment_count * n) // n) + (np.arange(self.segment_count * n) % n) / n
        return self.evaluate_at(t)

    def node_values(self, derivative: int = 0) -> np.ndarray:
        """Values of the derivative polynomial at the nodes: (m, dims).

        Uses the barycentric differentiation matrix
        D_ij = (w_j / w_i) / (t_i - t_j), D_ii = -sum_{j != i} D_ij;
        p' is a polynomial of lower degree, so interpolating its node values
        reproduces it exactly.
        """
        values = self.points
        if derivative == 0:
            return values
        nodes = self.breaks
        diff = nodes[:, None] - nodes[None, :]
        np.fill_diagonal(diff, 1.0)
        dmat = (self.weights[None, :] / self.weights[:, None]) / diff
        np.fill_diagonal(dmat, 0.0)
        np.fill_diagonal(dmat, -_sequential_sum(dmat))
        for _ in range(derivative):
            values = _sequential_sum(dmat[:, :, None] * values[None, :, :])
        return values

    def evaluate_at(self, t: np.ndarray, derivative: int = 0, block: int = 1 << 20) -> np.ndarray:
        """p(t) or a derivative at global parameters t: shape (len(t), dims)."""
        t = np.asarray(t, dtype=float)
        values = self.node_values(derivative)
        # Translation commutativity: interpolate relative to the first node
        # value, so that huge offsets (1e15 + small wiggles) keep their details.
        origin = values[0]
        relative = values - origin
        out = np.empty((t.shape[0], self.dims))
        nodes = self.breaks
        rows_per_block = max(1, block // (nodes.shape[0] * self.dims))
        for start in range(0, t.shape[0], rows_per_block):
            stop = min(t.shape[0], start + rows_per_block)
            out[start:stop] = self._interpolate(t[start:stop], nodes, values, relative, origin)
        return out

    def _interpolate(
        self, t: np.ndarray, nodes: np.ndarray, values: np.ndarray, relative: np.ndarray, origin: np.ndarray
    ) -> np.ndarray:
        diff = t[:, None] - nodes[None, :]  # (M, m)
        exact = diff == 0.0
        kernel = self.weights[None, :] / np.where(exact, 1.0, diff)
        # Sums over the nodes as a plain reduction (no BLAS): deterministic.
        numer = _sequential_sum(kernel[:, :, None] * relative[None, :, :])
        result = numer / _sequential_sum(kernel)[:, None] + origin
        on_node = exact.any(axis=1)
        if on_node.any():
            rows = np.nonzero(on_node)[0]
            result[rows] = values[np.argmax(exact[rows], axis=1)]
        return result


def _sequential_sum(terms: np.ndarray) -> np.ndarray:
    """Sum over axis 1 strictly in order (np.add.accumulate is sequential by
    definition), so that no numpy version or CPU's SIMD reduction can change
    the last digit: the output stays byte-identical everywhere."""
    return np.add.accumulate(terms, axis=1)[:, -1]
