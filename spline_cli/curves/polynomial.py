"""polynomial: the lecture's direct approach, one polynomial through all m
points at t_i = i (spline_cli.model.barycentric); it holds all its points."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spline_cli.curves.base import CurveSpec
from spline_cli.model.barycentric import BarycentricPolynomial
from spline_cli.model.control import ControlCurve

#: Above this many points the direct approach warns that it oscillates.
WARN_POINTS = 20


@dataclass
class PolynomialPlan:
    """The direct approach holds all its points (it has no local control)."""

    polynomial: BarycentricPolynomial

    #: The direct approach is one polynomial, not cubic pieces.
    piecewise_cubic = False

    @property
    def segment_count(self) -> int:
        return self.polynomial.segment_count

    @property
    def closed(self) -> bool:
        return False

    def end_point(self) -> np.ndarray:
        return self.polynomial.end_point

    def piece(self, first: int, stop: int) -> BarycentricPolynomial:
        return self.polynomial.window(first, stop)

    def build(self) -> BarycentricPolynomial:
        return self.polynomial

    def sample_chunk(self, first: int, stop: int, samples_per_segment: int) -> np.ndarray:
        return self.piece(first, stop).sample_uniform(samples_per_segment)


def barycentric_weights(count: int) -> np.ndarray:
    """Weights (-1)^i C(m-1, i) for equispaced nodes, divided by the middle
    one (the largest) so that they stay representable for thousands of points.

    Outward from the middle, C(n, k) / C(n, k+1) = (k+1)/(n-k): running
    products of correctly rounded divisions (no exp or log, whose last digit
    may differ between CPUs), so the weights are the same everywhere.  Far
    from the middle of a huge point set they underflow to 0.
    """
    n = count - 1
    middle = n // 2
    magnitude = np.ones(count)
    below = np.arange(middle - 1, -1, -1)  # k = middle-1 .. 0
    magnitude[below] = np.cumprod((below + 1.0) / (n - below))
    above = np.arange(middle + 1, count)  # k = middle+1 .. n
    magnitude[above] = np.cumprod((n - above + 1.0) / above)
    signs = np.where(np.arange(count) % 2 == 0, 1.0, -1.0)
    return signs * magnitude


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> PolynomialPlan:
    points = np.asarray(curve.points, dtype=float)
    return PolynomialPlan(BarycentricPolynomial(points.copy(), barycentric_weights(len(points))))
