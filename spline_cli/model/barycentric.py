"""The lecture's "direct approach": one polynomial through every point, in
the second barycentric form -- the second implementation of the curve
protocol (spline_cli.model.curve), beside the piecewise cubic as scipy's
BPoly beside PPoly."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from spline_cli.model.curve import Curve
from spline_cli.model.numerics import sequential_sum


@dataclass
class BarycentricPolynomial(Curve):
    """One polynomial of degree m-1 through m points at parameters t_i = i
    (the lecture's "direct approach"), evaluated in the second (true)
    barycentric form instead of by inverting the Vandermonde matrix: stable,
    O(m) per sample, and exact at the nodes.

    Span k (t in [k, k+1]) plays the role of segment k, with u = t - k.
    points: (m, dims); weights: (m,) barycentric weights, largest magnitude 1.
    first, count: the spans this curve covers (``window``): spans first ..
    first + count - 1 of the polynomial, numbered from 0 (count None: all).
    """

    points: np.ndarray
    weights: np.ndarray
    closed: bool = False
    first: int = 0
    count: int | None = None
    _derivatives: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def segment_count(self) -> int:
        return int(self.points.shape[0] - 1 - self.first) if self.count is None else self.count

    @property
    def dims(self) -> int:
        return int(self.points.shape[1])

    @property
    def nodes(self) -> np.ndarray:
        """The parameters t_i = i of the points: (m,)."""
        return np.arange(self.points.shape[0], dtype=float)

    @property
    def breaks(self) -> np.ndarray:
        return np.arange(self.segment_count + 1, dtype=float)

    @property
    def end_point(self) -> np.ndarray:
        return self.points[self.first + self.segment_count].copy()

    def window(self, first: int, stop: int) -> BarycentricPolynomial:
        """Spans first .. stop-1 of this curve as a curve of their own (the
        derivatives' node values are shared, not recomputed)."""
        return BarycentricPolynomial(self.points, self.weights, self.closed, self.first + first, stop - first,
                                     self._derivatives)

    def segments(self, first: int, stop: int) -> BarycentricPolynomial:
        return self.window(first, stop)

    def evaluate(self, segment: np.ndarray, u: np.ndarray, derivative: int = 0) -> np.ndarray:
        t = np.asarray(self.first + np.asarray(segment), dtype=float) + np.asarray(u, dtype=float)
        return self.evaluate_at(t, derivative)

    def sample_uniform(self, samples_per_segment: int) -> np.ndarray:
        n = samples_per_segment
        index = np.arange(self.segment_count * n)
        t = (self.first + index // n) + (index % n) / n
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
        if derivative in self._derivatives:
            return self._derivatives[derivative]
        nodes = self.nodes
        diff = nodes[:, None] - nodes[None, :]
        np.fill_diagonal(diff, 1.0)
        dmat = (self.weights[None, :] / self.weights[:, None]) / diff
        np.fill_diagonal(dmat, 0.0)
        np.fill_diagonal(dmat, -sequential_sum(dmat))
        for _ in range(derivative):
            values = sequential_sum(dmat[:, :, None] * values[None, :, :])
        self._derivatives[derivative] = values
        return values

    def evaluate_at(self, t: np.ndarray, derivative: int = 0, block: int = 1 << 20) -> np.ndarray:
        """p(t) or a derivative at global parameters t: shape (len(t), dims)."""
        t = np.asarray(t, dtype=float)
        values = self.node_values(derivative)
        # Translation commutativity: interpolate relative to the first node
        # value, so that huge offsets (1e15 + small wiggles) keep their details.
        origin = values[0]
        with np.errstate(over="ignore", invalid="ignore"):
            relative = values - origin
        scale = _scale_of_wide_axes(values, relative)
        out = np.empty((t.shape[0], self.dims))
        nodes = self.nodes
        rows_per_block = max(1, block // (nodes.shape[0] * self.dims))
        for start in range(0, t.shape[0], rows_per_block):
            stop = min(t.shape[0], start + rows_per_block)
            out[start:stop] = self._interpolate(t[start:stop], nodes, values, relative, origin, scale)
        return out

    def _interpolate(
        self, t: np.ndarray, nodes: np.ndarray, values: np.ndarray, relative: np.ndarray, origin: np.ndarray,
        scale: np.ndarray | None = None,
    ) -> np.ndarray:
        diff = t[:, None] - nodes[None, :]  # (M, m)
        exact = diff == 0.0
        kernel = self.weights[None, :] / np.where(exact, 1.0, diff)
        # Sums over the nodes as a plain reduction (no BLAS): deterministic.
        numer = sequential_sum(kernel[:, :, None] * relative[None, :, :])
        if scale is None:
            result = numer / sequential_sum(kernel)[:, None] + origin
        else:
            result = (numer / sequential_sum(kernel)[:, None] + origin / scale) * scale
        on_node = exact.any(axis=1)
        if on_node.any():
            rows = np.nonzero(on_node)[0]
            result[rows] = values[np.argmax(exact[rows], axis=1)]
        return result


def _scale_of_wide_axes(values: np.ndarray, relative: np.ndarray) -> np.ndarray | None:
    """Near the top of double range a difference of node values overflows
    (1.7e308 - -1.7e308) though the polynomial itself may stay finite.  On
    such an axis ``relative`` (m, dims) is rewritten in place as the
    differences of the values divided by a power of two that brings them
    below 2, and that power is returned per axis (1 elsewhere): the value is
    then (interpolated difference + origin / scale) * scale, finite wherever
    the polynomial is.  The axes whose differences are finite keep every
    digit (their scale, 1, changes nothing).  None: no such axis."""
    wide = ~np.isfinite(relative).all(axis=0)
    if not wide.any():
        return None
    scale = np.ones(values.shape[1])
    largest = np.max(np.abs(values[:, wide]), axis=0)
    scale[wide] = np.ldexp(1.0, np.frexp(largest)[1] - 1)  # 2^(e-1) > largest / 2, at most 2^1023
    relative[:, wide] = values[:, wide] / scale[wide] - values[0, wide] / scale[wide]
    return scale
