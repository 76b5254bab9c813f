"""catmull-rom: Catmull-Rom segments with knots spaced |p_i+1 - p_i|^alpha
(0 uniform, 0.5 centripetal, 1 chordal), as Barry-Goldman's pyramid, in
Hermite form; the double and clamped ends use phantom points reflected
through the end points (a doubled point would give a zero knot interval)."""

from __future__ import annotations

import math
from collections.abc import Callable
from itertools import repeat

import numpy as np

from spline_cli.curves import cardinal
from spline_cli.curves.base import CurveSpec, LocalPlan, window_padding, windows
from spline_cli.curves.hermite import hermite_segments
from spline_cli.model.control import ControlCurve


def _safe_divide(numerator: np.ndarray, denominator: np.ndarray) -> np.ndarray:
    """numerator / denominator with 0 where the denominator is 0 (a zero-length
    knot interval: the limit of the Catmull-Rom term is taken as 0)."""
    zero = denominator == 0.0
    return np.where(zero[:, None], 0.0, numerator / np.where(zero, 1.0, denominator)[:, None])


def chord_lengths(points: np.ndarray) -> np.ndarray:
    """|p_{i+1} - p_i| without overflow for huge coordinates: (n - 1,)."""
    delta = np.diff(points, axis=0)
    scale = np.max(np.abs(delta), axis=1)
    safe = np.where(scale == 0.0, 1.0, scale)
    scaled = delta / safe[:, None]
    squares = scaled[:, 0] * scaled[:, 0]
    for column in range(1, scaled.shape[1]):  # in order, no SIMD reduction: same digits everywhere
        squares = squares + scaled[:, column] * scaled[:, column]
    return scale * np.sqrt(squares)


def knot_intervals(chords: np.ndarray, alpha: float) -> np.ndarray:
    """|p_{i+1} - p_i|^alpha.

    The three named alphas of docs/reference.md section 2 are exact
    operations (sqrt is correctly rounded).  Any other alpha goes through the
    C library's pow one chord at a time, not np.power: numpy's SIMD power
    (AVX-512) is not correctly rounded, so its last digit would depend on the
    CPU (one Python call per control point, ~0.1 s per million).
    """
    if alpha == 0.0:
        return np.ones_like(chords)
    if alpha == 0.5:
        return np.sqrt(chords)
    if alpha == 1.0:
        return chords.copy()
    return np.fromiter(map(math.pow, chords.ravel().tolist(), repeat(alpha)), float, chords.size).reshape(chords.shape)


def catmull_rom_segments(alpha: float) -> Callable:
    """Catmull-Rom segments with knot intervals |p_{i+1} - p_i|^alpha."""

    def segments(padded: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        chords = chord_lengths(padded)
        intervals = knot_intervals(chords, alpha)
        local, origin = windows(padded)  # relative to p_k = window point 1
        p0, p2, p3 = local[:, 0], local[:, 2], local[:, 3]
        d01, d12, d23 = intervals[:-2], intervals[1:-1], intervals[2:]
        # Barry-Goldman tangents for knots t0 < t1 < t2 < t3, scaled to u in
        # [0, 1] over [t1, t2] (p1 = 0 in local coordinates):
        # m1 = (p2 - p1) + d12 [(p1 - p0)/d01 - (p2 - p0)/(d01 + d12)]
        # m2 = (p2 - p1) + d12 [(p3 - p2)/d23 - (p3 - p1)/(d12 + d23)]
        scale = d12[:, None]
        m1 = p2 + scale * (_safe_divide(-p0, d01) - _safe_divide(p2 - p0, d01 + d12))
        m2 = p2 + scale * (_safe_divide(p3 - p2, d23) - _safe_divide(p3, d12 + d23))
        degenerate = (d12 == 0.0)[:, None]  # p_k == p_{k+1}: a single point
        # Where the formula is exactly 0 the rounded d12 * (p2 / d12) can miss
        # it by an ulp: m1 = 0 when p_k-1 = p_k (d01 = 0) or p_k-1 = p_k+1
        # (a zero end's mirrored point, d01 = d12); m2 likewise on the other side
        flat_before = (d01 == 0.0) | np.all(padded[:-3] == padded[2:-1], axis=1)
        flat_after = (d23 == 0.0) | np.all(padded[3:] == padded[1:-2], axis=1)
        m1 = np.where(degenerate | flat_before[:, None], 0.0, m1)
        m2 = np.where(degenerate | flat_after[:, None], 0.0, m2)
        return hermite_segments(origin, origin + p2, m1, m2), d12

    return segments


def plan(curve: ControlCurve, spec: CurveSpec, segments: int) -> LocalPlan:
    if spec.alpha == 0.0 and spec.ends in ("open", "closed"):
        # uniform Catmull-Rom is the cardinal spline with t = 0 (docs/reference.md section 2)
        return cardinal.plan(curve, spec, segments, tension=0.0)
    padding = window_padding(spec.ends, reflect=True)
    return LocalPlan(curve.points, None, padding, 4, catmull_rom_segments(spec.alpha), segments,
                     spec.ends == "closed")
