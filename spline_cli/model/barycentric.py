"""The lecture's "direct approach": one polynomial through every point, in
the second barycentric form (beside the piecewise cubic, as BPoly beside PPoly)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
