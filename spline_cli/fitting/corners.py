"""Corners of digitised data: where a fit gives up tangent continuity.

The direction of the data at point i is taken over a reach of REACH
tolerances of arc length on either side (at most REACH_POINTS points), so
that noise within the tolerance does not look like a turn: the data turns
at i by the angle between p_i - p_a and p_b - p_i, a and b the points that
far back and ahead.  A corner is a point turning by more than the corner
angle that turns the most within its own reach (the first such, on a tie),
where the points are dense enough to tell: where a point is more than half
the reach from a neighbour, a turn may as well be a bend between the
points, and the fit stays G1 there (as Schneider's).

Corners are found a BLOCK of points at a time, reading 2 REACH_POINTS
points beyond the block on either side (wrapping round a closed curve), so
that a curve of any length is searched in flat memory; the corners found
are kept (their indices only).
"""

from __future__ import annotations

import math
from bisect import bisect_left
from typing import Any

import numpy as np

from spline_cli.model.numerics import norms, sum_of_products

#: Arc length either side of a point over which its direction is taken, in tolerances.
REACH = 5.0
#: ... and at most this many points.
REACH_POINTS = 256
#: Points searched for corners at a time.
BLOCK = 1 << 16


class Corners:
    """The corners of one curve's points (indices into them), found lazily."""

    def __init__(self, points: Any, closed: bool, tolerance: float, corner_angle: float) -> None:
        self.points, self.closed = points, closed
        self.count = len(points)
        self.reach = REACH * tolerance
        self.cosine = math.cos(math.radians(corner_angle))
        self.none = corner_angle >= 180.0
        self.cap = min(REACH_POINTS, (self.count - 1) // 2) if closed else REACH_POINTS
        self.found: list[int] = []
        self.searched = 0  # points 0 .. searched-1 are searched

    def first(self) -> int | None:
        """The first corner of the curve, if it has one."""
        while not self.found and self.searched < self.count:
            self._search_next_block()
        return self.found[0] if self.found else None

    def between(self, first: int, stop: int) -> list[int]:
        """The corners i with first <= i < stop (indices into the points)."""
        while self.searched < min(stop, self.count):
            self._search_next_block()
        return self.found[bisect_left(self.found, first) : bisect_left(self.found, stop)]

    def next_after(self, rows: Any, position: int, limit: int) -> int | None:
        """The first corner at a row of ``rows`` (fitting._Rows: from its
        start round a closed curve) after ``position``, up to ``limit``."""
        if limit <= position:
            return None
        if not rows.closed:
            inside = self.between(position + 1, limit + 1)
            return inside[0] if inside else None
        start, count = rows.start, self.count
        base_low = (start + position + 1) % count
        base_high = base_low + (limit - position)
        ahead = self.between(base_low, min(base_high, count))
        if ahead:
            return (ahead[0] - start) % count or count
        if base_high > count:
            wrapped = self.between(0, base_high - count)
            if wrapped:
                return (wrapped[0] - start) % count or count
        return None

    def tangent_at(self, index: int) -> np.ndarray:
        """The unit direction of the data at point ``index``, over its reach (p_b - p_a)."""
        margin = 2 * self.cap + 2
        rows = self._rows(index - margin, index + margin + 1)
        before, after = _neighbours(rows, self.reach, self.cap)
        centre = margin
        step = rows[after[centre]] - rows[before[centre]]
        length = float(norms(step[None, :])[0])
        if length == 0.0:
            step = rows[centre + 1] - rows[centre - 1]
            length = float(norms(step[None, :])[0])
        return step / length if length > 0.0 else step

    def _search_next_block(self) -> None:
        first = self.searched
        stop = min(self.count, first + BLOCK)
        self.searched = stop
        if self.none:
            return
        margin = 2 * self.cap + 1
        low = first - margin if self.closed else max(0, first - margin)
        high = stop + margin if self.closed else min(self.count, stop + margin)
        rows = self._rows(low, high)
        turning = _turning_cosines(rows, self.reach, self.cap)
        before, after = _neighbours(rows, self.reach, self.cap)
        core = np.arange(first - low, stop - low)
        for local in core[turning[core] < self.cosine].tolist():
            around = turning[before[local] : after[local] + 1]
            if turning[local] == around.min() and before[local] + int(np.argmin(around)) == local:
                index = low + local
                if self.closed or 0 < index < self.count - 1:
                    self.found.append(index % self.count if self.closed else index)
        self.found.sort()

    def _rows(self, first: int, stop: int) -> np.ndarray:
        """Points first..stop-1, wrapping round a closed curve."""
        if not self.closed:
            return np.asarray(self.points[max(0, first) : min(self.count, stop)], dtype=float)
        parts, position = [], first
        while position < stop:
            base = position % self.count
            take = min(stop - position, self.count - base)
            parts.append(np.asarray(self.points[base : base + take], dtype=float))
            position += take
        return np.concatenate(parts)


def _neighbours(rows: np.ndarray, reach: float, cap: int) -> tuple[np.ndarray, np.ndarray]:
    """For each row i, the row a before it and b after it that are ``reach``
    of arc length away (at most ``cap`` rows, and within the array)."""
    count = rows.shape[0]
    index = np.arange(count)
    arc = np.concatenate([[0.0], np.add.accumulate(norms(rows[1:] - rows[:-1]))]) if count > 1 else np.zeros(1)
    before = np.searchsorted(arc, arc - reach, side="right") - 1
    before = np.maximum(np.maximum(before, index - cap), 0)
    before = np.minimum(before, np.maximum(index - 1, 0))
    after = np.searchsorted(arc, arc + reach, side="left")
    after = np.minimum(np.minimum(after, index + cap), count - 1)
    after = np.maximum(after, np.minimum(index + 1, count - 1))
    return before, after


def _turning_cosines(rows: np.ndarray, reach: float, cap: int) -> np.ndarray:
    """cos of the angle the data turns by at each row (1: straight on, or
    no data on one side)."""
    before, after = _neighbours(rows, reach, cap)
    back = rows - rows[before]
    ahead = rows[after] - rows
    back_length, ahead_length = norms(back), norms(ahead)
    lengths = back_length * ahead_length
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = sum_of_products(back, ahead) / lengths
    # points further apart than half the reach do not show whether the data
    # turns sharply or round a bend between them: no corner there (G1, as
    # Schneider's)
    steps = norms(rows[1:] - rows[:-1])
    dense = np.ones(rows.shape[0], dtype=bool)
    dense[1:] &= steps <= 0.5 * reach
    dense[:-1] &= steps <= 0.5 * reach
    resolved = (lengths > 0.0) & dense
    return np.where(resolved, cosine, 1.0)

