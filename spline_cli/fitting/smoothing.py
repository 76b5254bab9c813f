"""The cubic smoothing spline (``fit --smooth [LAMBDA]``, issue 14).

Among all C2 cubic splines f with knots at the data's parameters t_i, the
one that minimises

    sum_i |y_i - f(t_i)|^2  +  lam * integral |f''(t)|^2 dt

natural (f'' = 0 at both ends) for an open curve, periodic for a closed
one.  lam is the one of ``scipy.interpolate.make_smoothing_spline(x, y,
lam=lam)``: for a given lam the two give the same function.  Its units are
those of t cubed (the data's units cancel); lam = 0 interpolates (the
natural cubic spline), lam -> infinity tends to the least-squares line.

Reinsch's algorithm, in the notation of Green & Silverman, *Nonparametric
Regression and Generalized Linear Models* (1994), chapters 2 and 3:
with h_i = t_{i+1} - t_i, the values g and second derivatives gamma of a
natural cubic spline at its knots satisfy Q^T g = R gamma (Q: the second
divided differences, R: tridiagonal, r_jj = (h_{j-1} + h_j) / 3,
r_{j,j+1} = h_j / 6), its roughness is gamma^T R gamma, and the smoothing
spline is

    (R + lam Q^T W^-1 Q) gamma = Q^T y,     g = y - lam W^-1 Q gamma.

W holds the number of points at each knot: points at the same parameter
(consecutive coincident points of a parametric curve, the last point of a
closed curve over x) are one knot, at their mean, weighted by their count.

B = R + lam Q^T W^-1 Q is symmetric positive definite and pentadiagonal
(cyclic for a closed curve).  It is solved by block cyclic reduction on 2x2
blocks: every level eliminates the odd blocks of the level below at once,
so the work is O(n) element-wise numpy operations in log2(n) levels, with no
Python loop over rows and no BLAS (only + - * / in a fixed order: the same
digits on every CPU).  Running the reduction backwards gives the elements of
B^-1 on its band (the selected inverse; Hutchinson & de Hoog, Numer. Math.
47 (1985), do the same along a banded Cholesky factor), which is all the
trace of the influence matrix A(lam) needs:

    tr A(lam) = m - lam * tr(B^-1 Q^T W^-1 Q)        (m knots)

When lam is not given it is chosen by generalised cross-validation (Craven
& Wahba 1979), the criterion scipy minimises,

    GCV(lam) = n * RSS(lam) / (n - tr A(lam))^2,

RSS summed over the coordinates (they share A): a grid of decades around
the problem's own scale, then a search by halving in log lam around the
best decade.  Each lam the search tries is made from the last by * / and
sqrt, never by a power, so that the chosen lam is the same on every CPU.

The system is set up in units of powers of two of t and of the data (exact:
the same digits as without them), so that h^3, 1 / h^2 and the squares of
RSS stay in range for data near either end of double range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from spline_cli.model.numerics import norms

#: Halvings of the search interval (two decades) after the grid: to 2 / 2^11 decade (lam within 0.25 %).
SEARCH_HALVINGS = 11
#: Grid decades below the problem's scale (where the spline interpolates).
DECADES_BELOW = 4
#: Decades the grid may go on down while GCV still falls at its bottom (data with little noise).
DECADES_FURTHER_BELOW = 12
#: The walk down ends at a decade that improves GCV by less than this part (the rest is smaller still:
#: below the scale GCV nears its limit, interpolation, tenfold faster each decade).
FALLING = 1e-4
#: Grid decades above the scale, beyond 4 per digit of the knot count (where it is a line).
DECADES_ABOVE = 4


@dataclass(frozen=True)
class SmoothFit:
    """A smoothing spline at its knots: the cubic between knots i and i+1 is
    the Hermite cubic of values[i], values[i+1] and slopes[i], slopes[i+1]
    over t[i] .. t[i+1].

    t: (n,) knot parameters (x itself over x, else the cumulative chord
    length from 0; consecutive coincident points share one t).  values:
    (n, d) the smoothed points (over x, column 0 is x itself).  slopes:
    (n, d) d/dt at the knots (over x, column 0 is 1).  lam: the smoothing
    amount used.  gcv: the GCV score at lam when lam was chosen by GCV, else
    None.

    Closed: the closing piece runs from the last row back to the first, to
    the parameter t[0] + P (P the period).  Over x, and for a parametric
    curve whose last point repeats the first, the last row is that point
    already (t[-1] = t[0] + P, values[-1] = values[0]); otherwise the
    closing piece is one more, of length P - t[-1] = |p_{n-1} - p_0|.
    """

    t: np.ndarray
    values: np.ndarray
    slopes: np.ndarray
    lam: float
    gcv: float | None


def smooth(points: np.ndarray, *, over_x: bool, closed: bool, lam: float | None) -> SmoothFit:
    """The smoothing spline through ``points`` (n, d).

    over_x: y(x) data; points[:, 0] must increase strictly and the other
    columns are smoothed over it.  Else a parametric curve: every column is
    smoothed over the chord-length parameter, with the same lam.
    closed: a periodic spline.  Over x, the last point is the first one a
    period P = x_{n-1} - x_0 later (as ``convert --knots x --ends closed``);
    parametric, the period is the length of the closed polygon (the last
    point may repeat the first).
    lam: the smoothing amount (>= 0, units of t^3), or None for GCV.

    Raises ValueError (one line) for too few points, a value that is not
    finite, x that does not increase strictly, or a negative lam.
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] < (2 if over_x else 1):
        raise ValueError(f"smoothing needs points of shape (n, {'2 or more' if over_x else 'd'})")
    if lam is not None:
        lam = float(lam)
        if not np.isfinite(lam) or lam < 0.0:
            raise ValueError(f"the smoothing amount must be a finite number >= 0 (got {lam!r})")
    bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
    if bad.size:
        raise ValueError(f"point {int(bad[0]) + 1} is not finite (NaN or infinity)")
    knots = _knots(points, over_x, closed)
    # Solved in units of powers of two (exact: the same digits as unscaled wherever those stay in range),
    # so that no h^3, 1 / h^2 or RSS overflows or underflows for data near the ends of double range.
    # (the knots' means and spread already are: see _knots)
    span = float(knots.tau[-1] - knots.tau[0]) if knots.period is None else knots.period
    exponent_t, exponent_y = _exponent(span / knots.tau.shape[0]), knots.exponent_y
    scaled = replace(knots, tau=np.ldexp(knots.tau, -exponent_t),
                     period=None if knots.period is None else math.ldexp(knots.period, -exponent_t))
    system = _System(scaled)
    gcv = None
    out_of_range = ValueError("the smoothing amount (in units of t cubed) is out of the range of double precision "
                              "numbers for this spacing of the points")
    try:
        if lam is None:
            lam_scaled, score = _choose_by_gcv(system)
            lam = math.ldexp(lam_scaled, 3 * exponent_t)
            if lam == 0.0:
                raise out_of_range
            try:
                gcv = math.ldexp(score, 2 * exponent_y)
            except OverflowError:  # the data's squares are beyond double range, and so is GCV
                gcv = math.inf
        else:
            lam_scaled = math.ldexp(lam, -3 * exponent_t)
    except OverflowError:
        raise out_of_range from None
    g, gamma, _, _ = system.solve(lam_scaled)
    slopes = np.ldexp(_slopes(scaled, g, gamma), exponent_y - exponent_t)[knots.group]
    values = np.ldexp(g, exponent_y)[knots.group]
    if over_x:
        values = np.concatenate([points[:, :1], values], axis=1)
        slopes = np.concatenate([np.ones((points.shape[0], 1)), slopes], axis=1)
    if not (np.isfinite(values).all() and np.isfinite(slopes).all()):
        raise ValueError("the smoothing spline leaves the range of double precision numbers (values too large)")
    return SmoothFit(t=knots.t, values=values, slopes=slopes, lam=lam, gcv=gcv)


@dataclass(frozen=True)
class _Knots:
    """The distinct knots of the data.

    t: (n,) every point's parameter; tau: (m,) the knots, increasing
    strictly; group: (n,) the knot of every point; weight: (m,) the number
    of points at each knot; mean: (m, k) their mean (the smoothed columns)
    and within: the sum of squares of the points about it, both in units of
    2^exponent_y (the power of two just above the largest |coordinate|);
    period: the period of a closed curve, else None.
    """

    t: np.ndarray
    tau: np.ndarray
    group: np.ndarray
    weight: np.ndarray
    mean: np.ndarray
    within: float
    period: float | None
    exponent_y: int


def _knots(points: np.ndarray, over_x: bool, closed: bool) -> _Knots:
    n = points.shape[0]
    if over_x:
        t = points[:, 0].copy()
        data = points[:, 1:]
        bad = np.flatnonzero(~(t[1:] > t[:-1]))
        if bad.size:
            i = int(bad[0]) + 1
            raise ValueError(f"x must increase strictly: point {i + 1} has x = {float(t[i])!r}, "
                             f"not greater than {float(t[i - 1])!r} before it")
        group = np.arange(n)
        period = None
        if closed:  # the last point is the first one a period later
            period = float(t[-1] - t[0])
            group[-1] = 0
    else:
        data = points
        chords = norms(points[1:] - points[:-1])
        t = np.concatenate([[0.0], np.cumsum(chords)])  # a cumulative sum is sequential: fixed order
        group = np.concatenate([[0], np.cumsum(chords > 0.0)])
        period = None
        if closed:
            closing = float(norms(points[:1] - points[-1:])[0])
            period = float(t[-1]) + closing
            if closing == 0.0:  # the last point repeats the first
                group[group == group[-1]] = 0
    m = int(group.max()) + 1
    if m < (4 if closed else 3):  # knots: 3 for one unknown open, 4 for a cyclic band that does not meet itself
        if over_x:
            least, what, got = (5, "points (the last is the first a period later)", n) if closed else (3, "points", n)
        else:
            least, what, got = (4 if closed else 3), "distinct points", m
        raise ValueError(f"smoothing a{' closed' if closed else 'n open'} curve needs at least {least} {what} "
                         f"(got {got})")
    exponent_y = _exponent(np.max(np.abs(data)))
    data = np.ldexp(data, -exponent_y)  # exact
    first = np.full(m, n, dtype=np.intp)
    np.minimum.at(first, group, np.arange(n))
    tau = t[first]
    if m == n:
        return _Knots(t, tau, group, np.ones(m), data, 0.0, period, exponent_y)
    weight = np.zeros(m)
    np.add.at(weight, group, 1.0)
    total = np.zeros((m, data.shape[1]))
    np.add.at(total, group, data)  # unbuffered, in index order: a fixed order
    mean = total / weight[:, None]
    spread = data - mean[group]
    within = _total(spread * spread)
    return _Knots(t, tau, group, weight, mean, within, period, exponent_y)


def _exponent(value: float) -> int:
    """e with 2^(e-1) <= |value| < 2^e (0 for 0 or a value out of range)."""
    value = abs(float(value))
    return math.frexp(value)[1] if np.isfinite(value) and value > 0.0 else 0


def _total(values: np.ndarray) -> float:
    """The sum of all elements, added strictly in order (no SIMD or pairwise
    reduction, whose order can vary)."""
    flat = np.ascontiguousarray(values).ravel()
    return float(np.add.accumulate(flat)[-1]) if flat.size else 0.0


class _System:
    """Reinsch's system for the knots: the bands of R and M = Q^T W^-1 Q
    over the unknowns (the second derivatives at the interior knots of an
    open curve, at every knot of a closed one) and Q^T y.

    Unknown u sits at knot c (c = u + 1 open, c = u closed) between the
    intervals h_L = t_c - t_{c-1} and h_R = t_{c+1} - t_c (indices modulo m
    when closed).  Bands: 0 (u, u), 1 (u, u + 1), 2 (u, u + 2), modulo the
    unknown count when closed.
    """

    def __init__(self, knots: _Knots):
        self.knots = knots
        self.closed = knots.period is not None
        tau, w = knots.tau, knots.weight
        if self.closed:
            h = np.diff(np.concatenate([tau, [tau[0] + knots.period]]))
            h_left, h_right = np.roll(h, 1), h
            w_left, w_centre, w_right = np.roll(w, 1), w, np.roll(w, -1)
        else:
            h = np.diff(tau)
            h_left, h_right = h[:-1], h[1:]
            w_left, w_centre, w_right = w[:-2], w[1:-1], w[2:]
        self.h = h
        a_left, a_right = 1.0 / h_left, 1.0 / h_right
        a_sum = a_left + a_right
        r0 = (h_left + h_right) / 3.0
        r1 = h_right / 6.0
        m0 = a_left * a_left / w_left + a_sum * a_sum / w_centre + a_right * a_right / w_right
        if self.closed:
            m1 = -(a_sum * a_right) / w_centre - (a_right * np.roll(a_sum, -1)) / w_right
            m2 = a_right * np.roll(a_right, -1) / w_right
        else:
            r1 = r1[:-1]
            m1 = -(a_sum[:-1] * a_right[:-1]) / w_centre[:-1] - (a_right[:-1] * a_sum[1:]) / w_right[:-1]
            m2 = a_right[:-2] * a_right[1:-1] / w_right[:-2]
        self.r0, self.r1, self.m0, self.m1, self.m2 = r0, r1, m0, m1, m2
        slopes = np.diff(np.concatenate([knots.mean, knots.mean[:1]]) if self.closed else knots.mean,
                         axis=0) / h[:, None]
        self.rhs = slopes - np.roll(slopes, 1, axis=0) if self.closed else slopes[1:] - slopes[:-1]

    def scale(self) -> float:
        """The lam that smooths over about one knot interval: the mean
        interval cubed (the smoothing reaches about (lam / h^3)^(1/4) knots)."""
        knots = self.knots
        m = knots.tau.shape[0]
        mean = knots.period / m if self.closed else float(knots.tau[-1] - knots.tau[0]) / (m - 1)
        return mean * mean * mean

    def bands(self, lam: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The bands of B = R + lam M."""
        return self.r0 + lam * self.m0, self.r1 + lam * self.m1, lam * self.m2

    def solve(self, lam: float, trace: bool = False
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, float] | None]:
        """At the knots, (m, k) each: the smoothed values g, the second
        derivatives gamma and y - g; with ``trace``, also tr(B^-1 M) and
        tr(B^-1 R)."""
        b0, b1, b2 = self.bands(lam)
        solver = _solve_cyclic if self.closed else _solve_banded
        gamma, inverse = solver(b0, b1, b2, self.rhs, trace)
        if self.closed:
            knot_gamma = gamma
            differences = np.diff(np.concatenate([gamma, gamma[:1]]), axis=0) / self.h[:, None]
            q_gamma = differences - np.roll(differences, 1, axis=0)
        else:
            zero = np.zeros((1, gamma.shape[1]))
            knot_gamma = np.concatenate([zero, gamma, zero])
            differences = np.concatenate([zero, np.diff(knot_gamma, axis=0) / self.h[:, None], zero])
            q_gamma = differences[1:] - differences[:-1]
        residual = lam * q_gamma / self.knots.weight[:, None]  # y - g = lam W^-1 Q gamma
        g = self.knots.mean - residual
        traced = None
        if inverse is not None:
            s0, s1, s2 = inverse
            traced = (_total(s0 * self.m0) + 2.0 * (_total(s1 * self.m1) + _total(s2 * self.m2)),
                      _total(s0 * self.r0) + 2.0 * _total(s1 * self.r1))
        return g, knot_gamma, residual, traced

    def gcv(self, lam: float) -> tuple[float, float, float]:
        """GCV(lam) = n RSS / (n - tr A)^2, RSS summed over the coordinates;
        also RSS and tr A.

        tr A = m - lam tr(B^-1 M) = (m - N) + tr(B^-1 R) (N unknowns, as
        lam M = B - R): the first form where lam tr(B^-1 M) is small (little
        smoothing; n - tr A without cancellation), the second elsewhere (its
        terms are all positive, while the band of B^-1 grows like 1 / lam
        and cancels in the first).
        """
        _, _, residual, (traced_m, traced_r) = self.solve(lam, trace=True)
        knots = self.knots
        n, m, unknowns = knots.t.shape[0], knots.tau.shape[0], self.r0.shape[0]
        rss = _total(residual * residual * knots.weight[:, None]) + knots.within
        if lam * traced_m <= unknowns / 2:
            freedom = (n - m) + lam * traced_m  # n - tr A
        else:
            freedom = (n - m + unknowns) - traced_r
        return n * rss / (freedom * freedom), rss, n - freedom


def _choose_by_gcv(system: _System) -> tuple[float, float]:
    """The lam that minimises GCV, and GCV there.

    A walk up a grid of decades, from DECADES_BELOW below the problem's
    scale (where the spline all but interpolates) to 4 decades per digit of
    the knot count plus DECADES_ABOVE above it (where it is all but its
    limit, the least-squares line or, closed, the mean).  The walk ends
    early once no larger lam can do better (RSS only grows with lam and
    n - tr A stays below n - limit, so n RSS(lam) / (n - limit)^2 bounds
    GCV above lam), once tr A is within 0.01 of that limit, or where the
    solve loses accuracy (very heavy smoothing of many knots leaves B too
    ill-conditioned), seen as RSS (which can only grow with lam) or tr A
    (which can only shrink) going the wrong way.  Then, around the
    grid's best, halvings of the interval in log lam: the best of its two
    ends, midpoint and quarter points becomes the middle of an interval half
    as long.  Where GCV still falls at the grid's bottom (data with little
    noise), the grid goes on down while a decade improves GCV by FALLING or
    more, up to DECADES_FURTHER_BELOW decades.
    Ties go to the smaller lam; the order is fixed.
    """
    knots = system.knots
    n = knots.t.shape[0]
    limit = 1 if system.closed else 2  # tr A as lam -> infinity: the line, or (closed) the mean
    lam = system.scale()
    for _ in range(DECADES_BELOW):
        lam = lam / 10.0
    steps = DECADES_BELOW + DECADES_ABOVE + 4 * len(str(knots.tau.shape[0]))
    grid: list[float] = []
    tried: dict[float, float] = {}
    previous = None
    for _ in range(steps + 1):
        score, rss, influence = system.gcv(lam)
        if not np.isfinite(score) or (previous is not None and (rss < previous[0] * (1.0 - 1e-9)
                                                                or influence > previous[1] * (1.0 + 1e-9))):
            break
        grid.append(lam)
        tried[lam] = score
        previous = (rss, influence)
        # above lam, RSS only grows and n - tr A stays below n - limit: no larger lam can beat the best so far
        bound = n * rss / ((n - limit) * (n - limit))
        if influence - limit < 0.01 or bound > min(tried.values()):
            break
        lam = lam * 10.0
    if not grid:
        raise ValueError("the smoothing amount cannot be chosen by GCV here (the system is too ill-conditioned)")
    best = min(range(len(grid)), key=lambda i: (tried[grid[i]], i))
    lam = grid[0]
    for _ in range(DECADES_FURTHER_BELOW if best == 0 else 0):  # still falling at the bottom: walk on down
        lam = lam / 10.0
        score = system.gcv(lam)[0]
        falling = score < tried[grid[0]] * (1.0 - FALLING)
        grid.insert(0, lam)
        tried[lam] = score
        if not falling:
            break
    best = min(range(len(grid)), key=lambda i: (tried[grid[i]], i))
    # the interval [low, high] in log lam around the best point, its middle at it
    low, middle, high = grid[max(best - 1, 0)], grid[best], grid[min(best + 1, len(grid) - 1)]
    if low == middle and high != middle:  # at the grid's end: search the decade beside it
        middle = math.sqrt(middle) * math.sqrt(high)
    elif high == middle and low != middle:
        middle = math.sqrt(low) * math.sqrt(middle)
    for _ in range(SEARCH_HALVINGS if low != high else 0):
        order = [low, math.sqrt(low) * math.sqrt(middle), middle, math.sqrt(middle) * math.sqrt(high), high]
        for value in order:
            if value not in tried:
                tried[value] = system.gcv(value)[0]
        position = min(range(5), key=lambda i: (tried[order[i]], order[i]))
        position = min(max(position, 1), 3)
        low, middle, high = order[position - 1], order[position], order[position + 1]
    score, lam = min((score, value) for value, score in tried.items() if np.isfinite(score))
    return float(lam), float(score)


def _slopes(knots: _Knots, g: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """d/dt at the knots (m, k) of the natural (or periodic) cubic spline
    with values g and second derivatives gamma there:
    g'_i = (g_{i+1} - g_i) / h_i - h_i (2 gamma_i + gamma_{i+1}) / 6, and at
    an open curve's last knot (g_{m-1} - g_{m-2}) / h + h (gamma_{m-2} + 2 gamma_{m-1}) / 6."""
    if knots.period is not None:
        h = np.diff(np.concatenate([knots.tau, [knots.tau[0] + knots.period]]))[:, None]
        ahead, gamma_ahead = np.roll(g, -1, axis=0), np.roll(gamma, -1, axis=0)
        return (ahead - g) / h - h * (2.0 * gamma + gamma_ahead) / 6.0
    h = np.diff(knots.tau)[:, None]
    secants = (g[1:] - g[:-1]) / h
    starts = secants - h * (2.0 * gamma[:-1] + gamma[1:]) / 6.0
    last = secants[-1:] + h[-1:] * (gamma[-2:-1] + 2.0 * gamma[-1:]) / 6.0
    return np.concatenate([starts, last])


# --- 2x2 blocks, element by element (no BLAS) -------------------------------------------------------------------
# A stack of 2x2 blocks is the tuple of its four elements (a00, a01, a10, a11), arrays (M,) each; a stack of pairs
# of rows is (x0, x1), arrays (k, M) each (a coordinate a row): contiguous arrays, so every operation is one plain
# numpy loop along the blocks.

Blocks = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
Rows = tuple[np.ndarray, np.ndarray]


def _mm(a: Blocks, b: Blocks) -> Blocks:
    """a @ b, block by block."""
    return (a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3],
            a[2] * b[0] + a[3] * b[2], a[2] * b[1] + a[3] * b[3])


def _mm_symmetric(a: Blocks, b: Blocks) -> Blocks:
    """a @ b where the product is known to be symmetric: its lower element is its upper one."""
    upper = a[0] * b[1] + a[1] * b[3]
    return (a[0] * b[0] + a[1] * b[2], upper, upper, a[2] * b[1] + a[3] * b[3])


def _mv(a: Blocks, x: Rows) -> Rows:
    """a @ x, block by block."""
    return (a[0] * x[0] + a[1] * x[1], a[2] * x[0] + a[3] * x[1])


def _t(a: Blocks) -> Blocks:
    return (a[0], a[2], a[1], a[3])


def _add(a: Blocks, b: Blocks) -> Blocks:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3])


def _sub(a: Blocks, b: Blocks) -> Blocks:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3])


def _neg(a: Blocks) -> Blocks:
    return (-a[0], -a[1], -a[2], -a[3])


def _take(a: tuple[np.ndarray, ...], which: slice) -> tuple[np.ndarray, ...]:
    return tuple(np.ascontiguousarray(part[..., which]) for part in a)


def _inverse(a: Blocks) -> Blocks:
    """The inverse of symmetric positive definite blocks (a01 = a10)."""
    det = a[0] * a[3] - a[1] * a[1]
    off = -a[1] / det
    return (a[3] / det, off, off, a[0] / det)


def _interleave(even: tuple[np.ndarray, ...], odd: tuple[np.ndarray, ...], count: int) -> tuple[np.ndarray, ...]:
    """even[0], odd[0], even[1], ... along the last axis: the first ``count``."""
    out = []
    for first, second in zip(even, odd, strict=True):
        both = np.empty(first.shape[:-1] + (first.shape[-1] + second.shape[-1],))
        both[..., 0::2], both[..., 1::2] = first, second
        out.append(both[..., :count])
    return tuple(out)


def _identity_pad(a: Blocks, diagonal: bool) -> Blocks:
    """One more block at the end: the identity (diagonal) or zero (coupling)."""
    one = 1.0 if diagonal else 0.0
    return tuple(np.concatenate([part, [one if i in (0, 3) else 0.0]]) for i, part in enumerate(a))


def _solve_banded(b0: np.ndarray, b1: np.ndarray, b2: np.ndarray, rhs: np.ndarray,
                  inverse: bool) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
    """Solve the symmetric positive definite pentadiagonal system with
    bands b0 (N,), b1 (N-1,), b2 (N-2,) for rhs (N, k); with ``inverse``,
    also the same three bands of its inverse.  Unknowns 2j and 2j + 1 are
    block j."""
    size = b0.shape[0]
    blocks = (size + 1) // 2
    padded = 2 * blocks
    d0, e1, e2 = np.ones(padded), np.zeros(padded), np.zeros(padded)  # a padding unknown: x = 0, uncoupled
    d0[:size], e1[: b1.shape[0]], e2[: b2.shape[0]] = b0, b1, b2
    diagonal = (d0[0::2].copy(), e1[0::2].copy(), e1[0::2].copy(), d0[1::2].copy())
    # B[block j+1, block j] = [[B[2j+2, 2j], B[2j+2, 2j+1]], [B[2j+3, 2j], B[2j+3, 2j+1]]]
    lower = (e2[0:-2:2].copy(), e1[1:-1:2].copy(), np.zeros(blocks - 1), e2[1:-2:2].copy())
    right = np.zeros((rhs.shape[1], padded))
    right[:, :size] = rhs.T
    x, sigma = _cyclic_reduction(diagonal, lower, (right[:, 0::2].copy(), right[:, 1::2].copy()), inverse)
    solution = np.empty((padded, rhs.shape[1]))
    solution[0::2], solution[1::2] = x[0].T, x[1].T
    if not inverse:
        return solution[:size], None
    (s00, s01, _, s11), (l00, l01, _, l11) = sigma
    s0 = np.empty(padded)
    s0[0::2], s0[1::2] = s00, s11
    s1 = np.zeros(padded)
    s1[0::2], s1[1:-1:2] = s01, l01
    s2 = np.zeros(padded)
    s2[0:-2:2], s2[1:-2:2] = l00, l11
    return solution[:size], (s0[:size], s1[: b1.shape[0]], s2[: b2.shape[0]])


def _cyclic_reduction(diagonal: Blocks, lower: Blocks, rhs: Rows, inverse: bool
                      ) -> tuple[Rows, tuple[Blocks, Blocks] | None]:
    """Block tridiagonal SPD system: D_j (M blocks) on the diagonal, C_j =
    B[j+1, j] (M - 1 blocks) below it (B[j, j+1] = C_j^T), rhs (M pairs).

    Eliminating the odd blocks k leaves a system of the same form in the
    even ones (their Schur complement), solved the same way; then
    x_k = D_k^-1 (r_k - C_{k-1} x_{k-1} - C_k^T x_{k+1}).  With ``inverse``,
    also Sigma = B^-1 on the diagonal blocks and those just below: the rows
    of Sigma obey the same equation, Sigma_k = D_k^-1 (e_k - C_{k-1}
    Sigma_{k-1} - C_k^T Sigma_{k+1}), and the coarse level gives the even
    blocks' Sigma (the inverse of a Schur complement is that block of the
    inverse).
    """
    count = diagonal[0].shape[0]
    if count == 1:
        alone = _inverse(diagonal)
        return _mv(alone, rhs), ((alone, tuple(np.empty(0) for _ in range(4))) if inverse else None)
    padded = count % 2 == 0
    if padded:  # an odd count: a padding block (identity, uncoupled) at the end, left out of the coarse system
        diagonal, lower = _identity_pad(diagonal, True), _identity_pad(lower, False)
        rhs = tuple(np.concatenate([part, np.zeros((part.shape[0], 1))], axis=1) for part in rhs)
    odd_inverse = _inverse(_take(diagonal, slice(1, None, 2)))
    before, after = _take(lower, slice(0, None, 2)), _take(lower, slice(1, None, 2))  # B[k, k-1], B[k+1, k]
    up = _mm(_t(before), odd_inverse)   # B[k-1, k] D_k^-1
    down = _mm(after, odd_inverse)      # B[k+1, k] D_k^-1
    even = _take(diagonal, slice(0, None, 2))
    keep = slice(0, -1) if padded else slice(None)
    left_update = _mm_symmetric(up, before)          # to the even block k - 1
    right_update = _mm_symmetric(down, _t(after))    # to the even block k + 1
    coarse_diagonal = tuple(part.copy() for part in even)
    for i in range(4):
        coarse_diagonal[i][:-1] -= left_update[i]
        coarse_diagonal[i][1:] -= right_update[i]
    coarse_lower = _neg(_mm(down, before))
    odd_rhs = _take(rhs, slice(1, None, 2))
    coarse_rhs = tuple(part.copy() for part in _take(rhs, slice(0, None, 2)))
    up_rhs, down_rhs = _mv(up, odd_rhs), _mv(down, odd_rhs)
    for i in range(2):
        coarse_rhs[i][:, :-1] -= up_rhs[i]
        coarse_rhs[i][:, 1:] -= down_rhs[i]
    even_x, coarse_sigma = _cyclic_reduction(_take(coarse_diagonal, keep), _take(coarse_lower, keep),
                                             _take(coarse_rhs, keep), inverse)
    if padded:
        even_x = tuple(np.concatenate([part, np.zeros((part.shape[0], 1))], axis=1) for part in even_x)
    before_x = _mv(before, _take(even_x, slice(0, -1)))
    after_x = _mv(_t(after), _take(even_x, slice(1, None)))
    odd_x = _mv(odd_inverse, (odd_rhs[0] - before_x[0] - after_x[0], odd_rhs[1] - before_x[1] - after_x[1]))
    x = _interleave(even_x, odd_x, count)
    if not inverse:
        return x, None
    even_diagonal, even_lower = coarse_sigma  # Sigma[j, j] and Sigma[j + 2, j] for even j
    if padded:
        even_diagonal, even_lower = _identity_pad(even_diagonal, True), _identity_pad(even_lower, False)
    first, rest = slice(0, -1), slice(1, None)
    to_left = _neg(_mm(odd_inverse, _add(_mm(before, _take(even_diagonal, first)),
                                         _mm(_t(after), even_lower))))          # Sigma[k, k-1]
    to_right = _neg(_mm(odd_inverse, _add(_mm(before, _t(even_lower)),
                                          _mm(_t(after), _take(even_diagonal, rest)))))  # Sigma[k, k+1]
    odd_diagonal = _sub(odd_inverse, _mm_symmetric(odd_inverse, _add(_mm(before, _t(to_left)),
                                                                      _mm(_t(after), _t(to_right)))))
    sigma_diagonal = _interleave(even_diagonal, odd_diagonal, count)
    sigma_lower = _interleave(to_left, _t(to_right), count - 1)
    return x, (sigma_diagonal, sigma_lower)


def _solve_cyclic(b0: np.ndarray, b1: np.ndarray, b2: np.ndarray, rhs: np.ndarray,
                  inverse: bool) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
    """The cyclic pentadiagonal SPD system with bands b0, b1, b2 (N,) each,
    b1[u] = B[u, u+1], b2[u] = B[u, u+2] modulo N (N >= 4), for rhs (N, k).

    Unknowns 0 and 1 are the border, 2 .. N-1 a banded system A:
    B = [[D, F^T], [F, A]], S = D - F^T A^-1 F (2x2), x_border = S^-1
    (r_border - F^T A^-1 r), x_rest = A^-1 (r - F x_border).  The inverse:
    Sigma_border = S^-1, Sigma_rest,border = -A^-1 F S^-1, Sigma_rest =
    A^-1 + A^-1 F S^-1 F^T A^-1 (on its band: A^-1's band and a rank-2 term).
    """
    size = b0.shape[0]
    rest = size - 2
    couple = np.zeros((rest, 2))  # F: B[u, 0] and B[u, 1] for u = 2 .. N-1 (sums where wrapped bands meet)
    for row, column, value in ((0, 0, b2[0]), (0, 1, b1[1]), (1, 1, b2[1]),
                               (rest - 2, 0, b2[size - 2]), (rest - 1, 0, b1[size - 1]), (rest - 1, 1, b2[size - 1])):
        couple[row, column] += value
    solved, band = _solve_banded(b0[2:], b1[2:-1], b2[2:-2], np.concatenate([couple, rhs[2:]], axis=1), inverse)
    spread, particular = solved[:, :2], solved[:, 2:]  # A^-1 F, A^-1 r
    rows = sorted({0, 1, rest - 2, rest - 1})

    def across(first: np.ndarray, second: np.ndarray) -> np.ndarray:
        """first^T second over the coupled rows, in a fixed order: (2, k)."""
        total = np.zeros((first.shape[1], second.shape[1]))
        for row in rows:
            total = total + first[row][:, None] * second[row][None, :]
        return total

    product = across(couple, spread)  # F^T A^-1 F
    schur = (b0[0] - product[0, 0], b1[0] - product[0, 1], b1[0] - product[0, 1], b0[1] - product[1, 1])
    schur_inverse = np.array(_inverse(tuple(np.array([value]) for value in schur))).reshape(2, 2)
    reduced = rhs[:2] - across(couple, particular)
    border = schur_inverse[:, :1] * reduced[:1] + schur_inverse[:, 1:] * reduced[1:]
    x = np.concatenate([border, particular - spread[:, :1] * border[0] - spread[:, 1:] * border[1]])
    if not inverse:
        return x, None
    a0, a1, a2 = band
    cross = -(spread[:, :1] * schur_inverse[0] + spread[:, 1:] * schur_inverse[1])  # Sigma[rest, border] (rest, 2)

    def rank_two(first: slice, second: slice) -> np.ndarray:
        """(A^-1 F S^-1 F^T A^-1)[u, v] = -cross[u] . spread[v] over rows u, v."""
        return -(cross[first, 0] * spread[second, 0] + cross[first, 1] * spread[second, 1])

    s0 = np.concatenate([[schur_inverse[0, 0], schur_inverse[1, 1]], a0 + rank_two(slice(None), slice(None))])
    s1 = np.concatenate([[schur_inverse[0, 1], cross[0, 1]], a1 + rank_two(slice(0, rest - 1), slice(1, rest)),
                         [cross[rest - 1, 0]]])
    s2 = np.concatenate([[cross[0, 0], cross[1, 1]], a2 + rank_two(slice(0, rest - 2), slice(2, rest)),
                         [cross[rest - 2, 0], cross[rest - 1, 1]]])
    return x, (s0, s1, s2)
