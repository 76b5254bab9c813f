"""Curve families beyond the lecture's local matrices (issue 6).

- ``natural``: the C2 interpolating cubic spline at parameters t_i = i
  (d3-shape's curveNatural, scipy's CubicSpline, plotutils' ``spline -k 0``).
  Its tangents D_i come from one tridiagonal system (global, not local
  control), then every segment is the Hermite segment of p_k, p_{k+1},
  D_k, D_{k+1}.  With t_i = i, C2 continuity at p_i reads

      D_{i-1} + 4 D_i + D_{i+1} = 3 (p_{i+1} - p_{i-1}),

  closed by P''(t_0) = P''(t_{n-1}) = 0 (natural: 2 D_0 + D_1 = 3 (p_1 - p_0)
  and D_{n-2} + 2 D_{n-1} = 3 (p_{n-1} - p_{n-2})), by D_0 = D_{n-1} = 0
  (``--ends zero``: scipy's bc_type="clamped"), or by indices modulo n
  (``closed``: periodic, a cyclic system).
- ``monotone``: Fritsch-Carlson monotone cubic interpolation of every other
  coordinate as a function of the first (x), exactly scipy's
  PchipInterpolator: tangents from each point's two neighbouring secants,
  zero where the data turns, so the curve never overshoots the data.

The tridiagonal solve is the Thomas algorithm with both of its sweeps (first
order linear recurrences) evaluated by recursive doubling over all rows and
coordinates at once: O(n log n) element-wise numpy work, no Python loop per
point, and no BLAS (the same bytes on every machine).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from spline_cli.common.errors import DataError

#: Recurrence factors below this are dropped (eps^2: far below rounding).
NEGLIGIBLE = 2.0**-104

# ---------------------------------------------------------------- tridiagonal systems


def _elimination(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The Thomas algorithm's pivots 1 / (b_i - a_i c'_{i-1}) and modified
    super-diagonal c'_i = c_i * pivot_i, shape (n,) each.

    The scalar recurrence converges to a fixed point within a few dozen rows
    wherever the coefficients are constant (diagonal dominance), so runs of
    equal rows are filled at once instead of iterated.
    """
    n = diag.shape[0]
    pivots, ratios = np.empty(n), np.empty(n)
    same = np.zeros(n, dtype=bool)
    same[1:] = (lower[1:] == lower[:-1]) & (diag[1:] == diag[:-1]) & (upper[1:] == upper[:-1])
    changes = np.flatnonzero(~same)  # rows whose coefficients differ from the row before
    previous = 0.0
    row = 0
    while row < n:
        pivot = 1.0 / (float(diag[row]) - float(lower[row]) * previous)
        ratio = float(upper[row]) * pivot
        pivots[row], ratios[row] = pivot, ratio
        if row > 0 and same[row] and ratio == previous:
            stop = int(changes[np.searchsorted(changes, row + 1)]) if changes[-1] > row else n
            pivots[row + 1 : stop], ratios[row + 1 : stop] = pivot, ratio
            row = stop
        else:
            row += 1
        previous = ratio
    return pivots, ratios


def linear_recurrence(alpha: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """y_0 = beta_0, y_i = alpha_i y_{i-1} + beta_i for every row at once.

    alpha: (n,), beta: (n, dims).  Recursive doubling: after the pass with
    step s, y_i = beta_i + ... + (alpha_i ... alpha_{i-s+1}) y_{i-s} holds
    with the products in ``factor``; it stops when every remaining product
    is negligible (|alpha| <= 0.5 here, so after at most seven passes).
    """
    values = np.array(beta, dtype=float)
    factor = np.array(alpha, dtype=float)
    factor[0] = 0.0
    step = 1
    n = values.shape[0]
    while step < n and np.any(factor[step:] != 0.0):
        values[step:] = values[step:] + factor[step:, None] * values[:-step]
        factor[step:] = factor[step:] * factor[:-step]
        # A product below eps^2 adds less than eps^2 of an earlier value: end
        # it, before it sinks into slow subnormal arithmetic.
        factor[np.abs(factor) < NEGLIGIBLE] = 0.0
        step *= 2
    return values


def solve_tridiagonal(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve a_i x_{i-1} + b_i x_i + c_i x_{i+1} = r_i (a_0 and c_{n-1} unused).

    lower, diag, upper: (n,); rhs: (n, dims) -> x: (n, dims).  For diagonally
    dominant systems (every one built here), without pivoting.
    """
    lower = np.asarray(lower, dtype=float).copy()
    upper = np.asarray(upper, dtype=float).copy()
    lower[0], upper[-1] = 0.0, 0.0
    pivots, ratios = _elimination(lower, np.asarray(diag, dtype=float), upper)
    forward = linear_recurrence(-lower * pivots, pivots[:, None] * rhs)
    return linear_recurrence(-ratios[::-1], forward[::-1])[::-1]


def solve_cyclic(lower: float, diag: float, upper: float, rhs: np.ndarray) -> np.ndarray:
    """Solve the periodic system lower x_{i-1} + diag x_i + upper x_{i+1} = r_i,
    indices modulo n (n >= 3), by Sherman-Morrison on a tridiagonal one."""
    n = rhs.shape[0]
    gamma = -diag
    main = np.full(n, float(diag))
    main[0] -= gamma
    main[-1] -= lower * upper / gamma
    correction = np.zeros((n, 1))
    correction[0, 0], correction[-1, 0] = gamma, lower
    both = solve_tridiagonal(np.full(n, float(lower)), main, np.full(n, float(upper)),
                             np.concatenate([rhs, correction], axis=1))
    solution, shift = both[:, :-1], both[:, -1]
    weight = upper / gamma  # v = [1, 0, ..., 0, upper / gamma]
    scale = (solution[0] + weight * solution[-1]) / (1.0 + shift[0] + weight * shift[-1])
    return solution - shift[:, None] * scale[None, :]


# ---------------------------------------------------------------- natural


def natural_tangents(points: np.ndarray, ends: str) -> np.ndarray:
    """Tangents D_i (per unit of t, t_i = i) of the C2 interpolating cubic
    spline: (n, dims).  ``ends``: ``closed`` periodic, ``zero`` D_0 = D_{n-1}
    = 0, anything else natural (zero second derivative at both ends)."""
    n = points.shape[0]
    if ends == "closed":
        rhs = 3.0 * (np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0))
        return solve_cyclic(1.0, 4.0, 1.0, rhs)
    lower, diag, upper = np.ones(n), np.full(n, 4.0), np.ones(n)
    rhs = np.empty_like(points)
    rhs[1:-1] = 3.0 * (points[2:] - points[:-2])
    if ends == "zero":
        diag[[0, -1]], upper[0], lower[-1] = 1.0, 0.0, 0.0
        rhs[[0, -1]] = 0.0
    else:
        diag[[0, -1]] = 2.0
        rhs[0], rhs[-1] = 3.0 * (points[1] - points[0]), 3.0 * (points[-1] - points[-2])
    return solve_tridiagonal(lower, diag, upper, rhs)


# ---------------------------------------------------------------- monotone


def check_increasing_x(points: np.ndarray) -> None:
    """Monotone interpolation is of y as a function of x: x must increase."""
    x = points[:, 0]
    bad = np.flatnonzero(~(np.diff(x) > 0.0))
    if bad.size:
        i = int(bad[0]) + 1
        raise DataError(
            f"monotone needs strictly increasing x (the first coordinate): point {i} has x = {x[i]!r},"
            f" not greater than point {i - 1}'s x = {x[i - 1]!r}"
        )


def _interior_slopes(h_before: np.ndarray, h_after: np.ndarray, before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slope at a point between secants ``before`` and
    ``after`` (intervals h_before, h_after): 0 where the data turns or is
    flat, else the weighted harmonic mean (Fritsch and Butland's weights)."""
    w1 = (2.0 * h_after + h_before)[:, None]
    w2 = (h_after + 2.0 * h_before)[:, None]
    turns = (np.sign(before) != np.sign(after)) | (before == 0.0) | (after == 0.0)
    safe_before = np.where(turns, 1.0, before)
    safe_after = np.where(turns, 1.0, after)
    mean = (w1 + w2) / (w1 / safe_before + w2 / safe_after)
    return np.where(turns, 0.0, mean)


def _end_slopes(h_end: np.ndarray, h_next: np.ndarray, end: np.ndarray, following: np.ndarray) -> np.ndarray:
    """The one-sided three-point slope at an end point, made shape-preserving
    (scipy's PchipInterpolator end condition)."""
    slope = (((2.0 * h_end + h_next)[:, None]) * end - h_end[:, None] * following) / (h_end + h_next)[:, None]
    slope = np.where(np.sign(slope) != np.sign(end), 0.0, slope)
    overshoot = (np.sign(end) != np.sign(following)) & (np.abs(slope) > 3.0 * np.abs(end))
    return np.where(overshoot, 3.0 * end, slope)


def monotone_segments(zero_ends: bool) -> Callable:
    """Segments of the monotone curve from windows p_{k-1} .. p_{k+2}, the end
    points repeated once (a zero-length x interval marks an end).

    Segment k is x(u) = x_k + h_k u and y(u) the Hermite cubic with slopes
    dy/dx m_k, m_{k+1}: tangents (h_k, h_k m) per unit of u.  Its knot
    interval is h_k, so the global parameter t is x - x_0.
    """
    from spline_cli.curves.plan import hermite_segments, windows

    def segments(padded: np.ndarray, tangents: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        local, origin = windows(padded)
        with np.errstate(all="ignore"):
            x, values = local[:, :, 0], local[:, :, 1:]
            h = np.diff(x, axis=1)  # (S, 3): h01, h12, h23
            secants = np.diff(values, axis=1) / h[:, :, None]
            h01, h12, h23 = h[:, 0], h[:, 1], h[:, 2]
            s01, s12, s23 = secants[:, 0], secants[:, 1], secants[:, 2]
            first, last = (h01 == 0.0)[:, None], (h23 == 0.0)[:, None]
            start = np.where(first, _end_slopes(h12, h23, s12, s23), _interior_slopes(h01, h12, s01, s12))
            end = np.where(last, _end_slopes(h12, h01, s12, s01), _interior_slopes(h12, h23, s12, s23))
            alone = first & last  # two points: the straight line
            start, end = np.where(alone, s12, start), np.where(alone, s12, end)
            if zero_ends:
                start, end = np.where(first, 0.0, start), np.where(last, 0.0, end)
            scale = h12[:, None]
            start_tangent = np.concatenate([scale, scale * start], axis=1)
            end_tangent = np.concatenate([scale, scale * end], axis=1)
            coeffs = hermite_segments(origin, origin + local[:, 2], start_tangent, end_tangent)
        return coeffs, h12

    return segments
