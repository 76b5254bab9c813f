"""Convex hull containment (docs/reference.md section 12): whether every
sample of a curve lies in the convex hull of its control points (the
lecture's argument for B-splines: each point is a weighted average of four
control points with non-negative weights).

``HullCheck`` takes the samples a block at a time, so that a curve of any
length is checked in flat memory; its verdict does not depend on how the
samples are split into blocks (each block only moves running extremes of
per-sample measurements).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from spline_cli.model.numerics import norms

_EPS = float(np.finfo(float).eps)
#: Rows of control points read at a time.
EXTENT_ROWS = 1 << 18


class HullCheck:
    """Whether samples, handed over in blocks (``add``), all lie in the convex
    hull of ``control``, allowing a distance given at the end (``inside``).

    2-D: the hull by Andrew's monotone chain; each sample's signed distance
    to every edge's line (positive inside) is measured, and the smallest one
    per edge is kept.  Higher dimensions: a point is in the hull if and only
    if it is a weighted average of the points with non-negative weights,
    found by non-negative least squares per sample; the largest residual is
    kept.  Everything is measured centred on the control points and scaled
    to about [-1, 1], so huge coordinates do not overflow.
    """

    def __init__(self, control: Any) -> None:
        """control: an (n, dims) array, or anything with ``shape`` and row
        slices (a PointStore: read a block of rows at a time)."""
        low, high = extent(control)
        self.centre = low / 2.0 + high / 2.0
        scale = float(np.max(high / 2.0 - low / 2.0))
        if not scale > 0.0:
            scale = float(max(np.max(np.abs(self.centre)), 1.0))
        self.scale = scale
        self.passive: np.ndarray | None = None
        count, dims = control.shape
        if dims != 2:
            self.kind = "nnls"
            control = (np.unique(np.asarray(control, dtype=float), axis=0) - self.centre) / scale
            spread = float(np.max(np.ptp(control, axis=0))) or 1.0
            self.spread = spread
            self.matrix = np.vstack([control.T, np.full(control.shape[0], spread)])
            self.worst = -np.inf  # the largest residual (a NaN residual counts as inside)
            return
        normalized = np.empty((count, dims))
        for first in range(0, count, EXTENT_ROWS):
            rows = np.asarray(control[first : first + EXTENT_ROWS], dtype=float)
            normalized[first : first + rows.shape[0]] = (rows - self.centre) / scale
        # (repeated points do not change the monotone chain's hull)
        hull = convex_hull_2d(normalized)
        del normalized
        self.hull = hull
        if len(hull) <= 2:
            # one point, or all points on one line: the largest distance to it
            # (a NaN distance counts as outside)
            self.kind = "point" if len(hull) == 1 else "line"
            self.worst = -np.inf
        else:
            self.kind = "polygon"
            self.edges = np.roll(hull, -1, axis=0) - hull
            self.lengths = norms(self.edges)
            # the smallest signed distance to each edge's line (NaN ignored)
            self.nearest = np.full(len(hull), np.inf)

    def add(self, samples: np.ndarray) -> None:
        """Measure a block of samples (rows)."""
        samples = (np.asarray(samples, dtype=float) - self.centre) / self.scale
        if samples.shape[0] == 0:
            return
        if self.kind == "point":
            self.worst = np.maximum(self.worst, np.max(norms(samples - self.hull[0])))
        elif self.kind == "line":
            start, direction = self.hull[0], self.hull[1] - self.hull[0]
            along = np.clip(((samples - start) @ direction) / (direction @ direction), 0.0, 1.0)
            distance = norms(samples - (start + along[:, None] * direction))
            self.worst = np.maximum(self.worst, np.max(distance))
        elif self.kind == "polygon":
            for number in self._near_edges(samples).tolist():
                corner, edge, length = self.hull[number], self.edges[number], self.lengths[number]
                inside = (edge[0] * (samples[:, 1] - corner[1]) - edge[1] * (samples[:, 0] - corner[0])) / length
                self.nearest[number] = np.fmin(self.nearest[number], np.fmin.reduce(inside))
        else:
            worst = self.worst
            for sample in samples:
                residual, self.passive = _nnls(self.matrix, np.append(sample, self.spread), self.passive)
                worst = np.fmax(worst, residual)
            self.worst = worst

    def _near_edges(self, samples: np.ndarray) -> np.ndarray:
        """The edges some sample of the block may be outside of.  The signed
        distance is affine, so over the block's bounding box it is least at a
        corner; an edge whose line has every corner inside by a margin far
        above the rounding of the distances (relative to the coordinates'
        size) has every sample inside: it cannot change the verdict."""
        low, high = samples.min(axis=0), samples.max(axis=0)
        corners = np.array([[low[0], low[1]], [low[0], high[1]], [high[0], low[1]], [high[0], high[1]]])
        hull, edges = self.hull, self.edges
        at_corners = (edges[:, :1] * (corners[None, :, 1] - hull[:, None, 1])
                      - edges[:, 1:] * (corners[None, :, 0] - hull[:, None, 0])) / self.lengths[:, None]
        margin = 1e-9 * (1.0 + float(np.max(np.abs(corners))))
        return np.flatnonzero(~(at_corners.min(axis=1) > margin))

    def inside(self, tolerance: float) -> bool:
        """Whether every sample so far is within ``tolerance`` (absolute, in
        the samples' units) of the hull."""
        tolerance = tolerance / self.scale
        if self.kind == "polygon":
            return not bool(np.any(self.nearest < -tolerance))
        if self.kind == "nnls":
            return not bool(self.worst > tolerance)
        return bool(self.worst <= tolerance)


def extent(points: Any, rows: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest coordinates of (n, dims) points, reading ``rows``
    at a time (an array, or a PointStore's row slices)."""
    rows = rows or EXTENT_ROWS
    count = points.shape[0]
    low = high = None
    for first in range(0, count, rows):
        block = np.asarray(points[first : min(count, first + rows)], dtype=float)
        block_low, block_high = block.min(axis=0), block.max(axis=0)
        low = block_low if low is None else np.minimum(low, block_low)
        high = block_high if high is None else np.maximum(high, block_high)
    return low, high


def inside_convex_hull(samples: np.ndarray, control: np.ndarray, tolerance: float) -> bool:
    """Whether every sample lies in the convex hull of the control points,
    allowing a distance of ``tolerance`` (absolute): ``HullCheck`` on one block."""
    check = HullCheck(control)
    check.add(samples)
    return check.inside(tolerance)


def convex_hull_2d(points: np.ndarray, block: int = 1 << 16) -> np.ndarray:
    """Vertices of the convex hull, counter-clockwise (Andrew's monotone chain).

    The points are sorted (x, then y) and each chain reads them ``block`` at
    a time, skipping repeats of a point: only the chain's stack is held as
    Python numbers.
    """
    points = np.asarray(points, dtype=float)
    order = np.lexsort((points[:, 1], points[:, 0]))

    def ordered(backwards: bool) -> Iterator[list]:
        """Blocks of the distinct points in sorted order (or its reverse)."""
        starts = range(0, order.shape[0], block)
        previous = None
        for start in (reversed(starts) if backwards else starts):
            rows = points[order[start : start + block]]
            if backwards:
                rows = rows[::-1]
            fresh = np.ones(rows.shape[0], dtype=bool)
            fresh[1:] = np.any(rows[1:] != rows[:-1], axis=1)
            if previous is not None:
                fresh[0] = bool(np.any(rows[0] != previous))
            previous = rows[-1]
            yield rows[fresh].tolist()

    first: list[tuple[float, ...]] = []
    for rows in ordered(False):
        first += [tuple(point) for point in rows[: 3 - len(first)]]
        if len(first) == 3:
            break
    if len(first) <= 2:
        return np.array(first).reshape(-1, points.shape[1])
    lower, upper = _chain(ordered(False)), _chain(ordered(True))
    return np.array(lower[:-1] + upper[:-1])


def _chain(blocks: Iterator[list]) -> list[tuple[float, float]]:
    """One monotone chain: keep the points that make a strict left turn.
    The turn is the cross product (a - o) x (b - o), written out."""
    hull: list[tuple[float, float]] = []
    for rows in blocks:
        for bx, by in rows:
            while len(hull) >= 2:
                (ox, oy), (ax, ay) = hull[-2], hull[-1]
                if not (ax - ox) * (by - oy) - (ay - oy) * (bx - ox) <= 0.0:
                    break
                hull.pop()
            hull.append((bx, by))
    return hull


def _nnls(matrix: np.ndarray, target: np.ndarray, start: np.ndarray | None) -> tuple[float, np.ndarray]:
    """Lawson-Hanson non-negative least squares: (residual norm, passive set).

    min |[P; s 1] w - [x; s]| over w >= 0 is 0 exactly when x is in the hull;
    s (the points' spread) makes the weight-sum row commensurate.
    ``start``: a passive set to try first (the previous sample's: consecutive
    samples usually lie in the same few points' hull).
    """
    columns = matrix.shape[1]
    limit = 10.0 * _EPS * float(np.abs(matrix).sum(axis=0).max()) * max(matrix.shape)
    weights = np.zeros(columns)
    passive = np.zeros(columns, dtype=bool)
    if start is not None and start.any():
        trial = np.zeros(columns)
        trial[start] = np.linalg.lstsq(matrix[:, start], target, rcond=None)[0]
        if np.all(trial[start] > 0.0):
            weights, passive = trial, start.copy()
    for _ in range(3 * columns):
        gradient = matrix.T @ (target - matrix @ weights)
        candidates = ~passive & (gradient > limit)
        if not candidates.any():
            break
        passive[np.argmax(np.where(candidates, gradient, -np.inf))] = True
        while True:
            trial = np.zeros(columns)
            trial[passive] = np.linalg.lstsq(matrix[:, passive], target, rcond=None)[0]
            if np.all(trial[passive] > 0.0):
                weights = trial
                break
            blocking = passive & (trial <= 0.0)
            step = np.min(weights[blocking] / (weights[blocking] - trial[blocking]))
            weights = weights + step * (trial - weights)
            passive &= weights > limit
            weights[~passive] = 0.0
    return float(norms((matrix @ weights - target)[None, :])[0]), passive
