"""Arc length: whole segments, partial lengths and their inverse.

One quadrature serves all three: adaptive Gauss-Kronrod (the 3-point Gauss
rule inside the 7-point Kronrod rule, whose difference estimates the error)
on the speed |P_k'(u)|.  Every segment's [0, 1] starts as CELLS equal cells;
a cell whose estimate exceeds RTOL of the segment's first length estimate
(times its share of the segment) is halved, and so on, so the work goes
where the speed bends sharply (near a cusp, where it has a kink).  The
running sums over the cells give L_k(u) at u = j / CELLS; L_k(u) inside a
cell is the cell's start plus the same quadrature on [j / CELLS, u].

Each segment is measured on its own (no tolerance depends on its
neighbours), and every sum runs in a fixed order without BLAS: the digits
do not depend on how a curve is chunked, nor on the CPU.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from spline_cli.model.curve import Curve

#: Cells per segment at the start (the partial lengths at u = j / CELLS
#: are their running sums).
CELLS = 16
#: The error estimate each cell must meet, relative to its share of the
#: segment's length (see ``integrate``).
RTOL = 2.5e-10
#: Halvings of a cell before its estimate is taken as it is, and pending
#: intervals per segment beyond which rounding noise is assumed.
MAX_DEPTH = 40
MAX_PENDING = 256
#: Kronrod rules per segment (over all depths) beyond which its pending
#: intervals are taken as they are: a speed ruined by rounding (the
#: derivative of a high-degree polynomial) never meets the tolerance, and
#: without a budget its noise would be chased down to MAX_DEPTH.  A
#: random-walk cubic needs about 28.
MAX_RULES = 2048
#: Newton iterations of the inverse before it gives up (bisection-safeguarded),
#: and the longest step whose length is measured by one 7-point rule (a
#: thousandth of a cell: the rule is then exact to rounding for any cubic).
MAX_NEWTON = 60
SHORT_STEP = 1e-3 / CELLS

#: Kronrod's 7 points on [-1, 1] (the Gauss 3 points among them) and weights.
_KRONROD_NODES = np.array([-0.9604912687080202834235071, -0.7745966692414833770358531, -0.4342437493468025580020715,
                           0.0, 0.4342437493468025580020715, 0.7745966692414833770358531, 0.9604912687080202834235071])
_KRONROD_WEIGHTS = np.array([0.1046562260264672651938239, 0.2684880898683334407285722, 0.4013974147759622229050518,
                             0.4509165386584741423451091, 0.4013974147759622229050518, 0.2684880898683334407285722,
                             0.1046562260264672651938239])
_GAUSS_WEIGHTS = np.array([0.0, 0.5555555555555555555555556, 0.0, 0.8888888888888888888888889, 0.0,
                           0.5555555555555555555555556, 0.0])
#: On [0, 1].
NODES = 0.5 * (_KRONROD_NODES + 1.0)
_AT_LOW = np.zeros(1)  # the one node u = low of speed_at_nodes
KRONROD = 0.5 * _KRONROD_WEIGHTS
GAUSS = 0.5 * _GAUSS_WEIGHTS


def weighted_rows(rows: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """sum_g weights[g] * rows[g] over the non-zero weights, added in order (no BLAS)."""
    total = None
    for g in np.flatnonzero(weights).tolist():
        term = weights[g] * rows[g]
        total = term if total is None else total + term
    return total


def integrate(curve: Curve, segment: np.ndarray, low: np.ndarray, high: np.ndarray,
              scale: np.ndarray | None = None, groups: np.ndarray | None = None,
              rtol: float = RTOL) -> tuple[np.ndarray, np.ndarray, int, np.ndarray]:
    """The integral of |P_k'(u)| over [low_j, high_j] of segment_j, for each j.

    Returns (values, error estimates, Kronrod rules used, scale).  An
    interval is accepted when |Kronrod - Gauss| <= rtol * scale_j * (its
    share of the starting interval).  |Kronrod - Gauss| is about the 3-point
    rule's error: a pessimistic estimate of the 7-point value's, which is
    what is returned (measured on random-walk curves, RTOL = 1e-9 gives
    lengths within about 3e-12 of the converged values).  Where the speed
    has a kink (a cusp) both errors shrink like the square of the width
    while the allowance shrinks like the width, so the halving goes on
    until the kink's cell is tiny.  ``scale``: the size each error is
    relative to; None: the first Kronrod estimate of the interval, or, with
    ``groups`` (a group number per interval), the sum of those of its group.
    """
    count = segment.shape[0]
    values, errors = np.zeros(count), np.zeros(count)
    owner = np.arange(count)
    start_width = high - low
    a, b = low.copy(), high.copy()
    used = 0
    spent = np.zeros(count, dtype=np.int64)  # rules used so far by each input interval's group
    group = np.arange(count) if groups is None else groups
    for depth in range(MAX_DEPTH + 1):
        width = b - a
        with np.errstate(all="ignore"):
            speed = curve.speed_at_nodes(segment[owner], a, width, NODES)  # (7, m)
            kronrod = width * weighted_rows(speed, KRONROD)
            error = np.abs(kronrod - width * weighted_rows(speed, GAUSS))
        used += owner.size
        spent += np.bincount(group[owner], minlength=count)[group]
        if depth == 0 and scale is None:
            if groups is None:
                scale = np.abs(kronrod)
            else:  # bincount adds in index order
                scale = np.abs(np.bincount(groups, weights=kronrod))[groups]
        with np.errstate(all="ignore"):
            share = width / np.where(start_width[owner] > 0.0, start_width[owner], 1.0)
            done = (error <= rtol * scale[owner] * share) | ~np.isfinite(kronrod) | (depth == MAX_DEPTH)
        if not done.all():
            pending = np.bincount(owner[~done], minlength=count)
            done |= (pending[owner] > MAX_PENDING) | (spent[owner] > MAX_RULES)
        np.add.at(values, owner[done], kronrod[done])
        np.add.at(errors, owner[done], error[done])
        keep = ~done
        if not keep.any():
            break
        middle = 0.5 * (a[keep] + b[keep])
        owner = np.repeat(owner[keep], 2)
        a, b = np.stack([a[keep], middle], axis=1).ravel(), np.stack([middle, b[keep]], axis=1).ravel()
    return values, errors, used, scale


class LengthTable:
    """The lengths of every segment of ``curve`` and L_k at the cell boundaries.

    lengths: (segments,) each segment's length; starts: (segments, CELLS + 1)
    L_k at u = j / CELLS (starts[k, CELLS] == lengths[k]); error:
    (segments,) the estimated error of each length (pessimistic);
    intervals: how many Kronrod rules were used in all.
    """

    def __init__(self, curve: Curve, rtol: float = RTOL) -> None:
        self.curve = curve
        self.rtol = rtol
        count = curve.segment_count
        cell = np.tile(np.arange(CELLS), count)
        segment = np.repeat(np.arange(count), CELLS)
        low, high = cell / CELLS, (cell + 1) / CELLS
        # every cell's error is relative to its segment's first length estimate
        values, errors, self.intervals, self.scale = integrate(curve, segment, low, high, groups=segment, rtol=rtol)
        self.starts = np.zeros((count, CELLS + 1))
        self.starts[:, 1:] = np.cumsum(values.reshape(count, CELLS), axis=1)  # sequential by definition
        self.lengths = self.starts[:, -1].copy()
        self.error = np.sum(errors.reshape(count, CELLS), axis=1) if count else np.zeros(0)

    def partial(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """L_k(u) for paired (segment, u), u in [0, 1]: (m,).  On a cell
        boundary it is read from the table; else the cell's start plus the
        quadrature over [j / CELLS, u]."""
        cell = np.minimum((u * CELLS).astype(np.int64), CELLS - 1)
        low = cell / CELLS
        value = self.starts[segment, cell]
        inside = np.flatnonzero(u > low)
        if inside.size:
            k = segment[inside]
            scale = self.scale[k * CELLS] / CELLS  # the cell's share of the segment's estimate
            rest = integrate(self.curve, k, low[inside], u[inside], scale, rtol=self.rtol)[0]
            value[inside] = value[inside] + rest
        ends = u >= 1.0
        value[ends] = self.lengths[segment[ends]]
        return value

    def locate(self, segment: np.ndarray, remaining: np.ndarray, accuracy: float) -> np.ndarray:
        """u with L_k(u) = remaining (to ``accuracy`` in length), per point.

        Newton's method on L_k(u) - remaining, L_k' = |P_k'(u)|, from a guess
        interpolated in the cell that holds the target and kept inside that
        cell by bisection.  L_k at the first guess is measured from the
        cell's start; after that, a short step adds the 7-point rule over it
        (SHORT_STEP), any other is measured from the cell's start again.
        """
        u = np.zeros(segment.shape[0])
        fast = np.flatnonzero((remaining > 0.0) & (self.lengths[segment] > 0.0))
        if not fast.size:
            return u
        k, target = segment[fast], remaining[fast]
        starts = self.starts[k]  # (m, CELLS + 1)
        cell = np.clip(np.sum(starts[:, 1:-1] <= target[:, None], axis=1), 0, CELLS - 1)
        rows = np.arange(k.shape[0])
        low_s, high_s = starts[rows, cell], starts[rows, cell + 1]
        low, high = cell / CELLS, (cell + 1) / CELLS
        with np.errstate(all="ignore"):
            span = high_s - low_s
            guess = low + np.where(span > 0.0, (target - low_s) / np.where(span > 0.0, span, 1.0), 0.0) / CELLS
        guess = np.clip(guess, low, high)
        with np.errstate(all="ignore"):
            length = self.partial(k, guess)
        active = np.ones(k.shape[0], dtype=bool)
        for _ in range(MAX_NEWTON):
            index = np.flatnonzero(active)
            if not index.size:
                break
            at = guess[index]
            error = length[index] - target[index]
            done = np.abs(error) <= accuracy
            low[index] = np.where(error < 0.0, at, low[index])
            high[index] = np.where(error > 0.0, at, high[index])
            with np.errstate(all="ignore"):
                speed = self.curve.speed_at_nodes(k[index], at, np.zeros_like(at), _AT_LOW)[0]
                step = at - error / speed
            newton = np.isfinite(step) & (step > low[index]) & (step < high[index])
            step = np.where(newton, step, 0.5 * (low[index] + high[index]))
            stuck = high[index] - low[index] <= 4.0 * np.finfo(float).eps
            moving = ~(done | stuck)
            active[index[~moving]] = False
            index, at, step, newton = index[moving], at[moving], step[moving], newton[moving]
            if not index.size:
                break
            short = newton & (np.abs(step - at) <= SHORT_STEP)
            with np.errstate(all="ignore"):
                # a short Newton step: one rule over it; any other starts again from the cell
                increment = _one_rule(self.curve, k[index], at, step)
                length[index] = np.where(short, length[index] + increment, np.nan)
                again = np.flatnonzero(~short)
                if again.size:
                    length[index[again]] = self.partial(k[index[again]], step[again])
            guess[index] = step
        u[fast] = guess
        return u


def _one_rule(curve: Curve, segment: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The 7-point Kronrod rule for the integral of |P_k'| from a to b (signed)."""
    width = b - a
    return width * weighted_rows(curve.speed_at_nodes(segment, a, width, NODES), KRONROD)
