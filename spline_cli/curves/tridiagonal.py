"""Tridiagonal systems for the global curve types (natural).

The Thomas algorithm with both of its sweeps (first order linear
recurrences) evaluated by recursive doubling over all rows and coordinates at
once: O(n log n) element-wise numpy work, no Python loop per point, and no
BLAS (the same bytes on every machine).  Periodic systems by Sherman-Morrison.

The elimination's pivots follow a nonlinear recurrence.  Where runs of rows
are equal (uniform knots) it is iterated row by row, each run filled once it
reaches its fixed point; where the rows all differ (knots at uneven x) it is
iterated for all rows at once until nothing changes, which gives the very
floats of the row-by-row recurrence (see ``_elimination_by_sweeps``).
"""

from __future__ import annotations

import numpy as np

#: Recurrence factors below this are dropped (eps^2: far below rounding).
NEGLIGIBLE = 2.0**-104
#: Runs of equal rows above which the pivots are found by whole sweeps.
ROW_RUNS = 64


def elimination(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
    if changes.size > ROW_RUNS:
        return _elimination_by_sweeps(lower, diag, upper)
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


def _elimination_by_sweeps(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pivots and ratios of ``elimination``, every row at once.

    Each sweep computes ratio_i = c_i / (b_i - a_i ratio_{i-1}) for all rows
    from the previous sweep's ratios (ratio_{-1} = 0), until a sweep changes
    nothing.  Row i is final after at most i + 1 sweeps (it depends on row
    i - 1 alone), so the sweeps end with exactly the floats of the row-by-row
    recurrence; for diagonally dominant rows (|a_i c_i| <= (b_i - |a_i| /
    2)^2 / 12, as the natural spline's over any knots) a difference shrinks
    twelvefold a row, so a few dozen sweeps suffice at any n.
    """
    n = diag.shape[0]
    previous = np.zeros(n)
    for _ in range(n):
        pivots = 1.0 / (diag - lower * previous)
        ratios = upper * pivots
        if np.array_equal(ratios[:-1], previous[1:], equal_nan=True):
            break
        previous[1:] = ratios[:-1]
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
    pivots, ratios = elimination(lower, np.asarray(diag, dtype=float), upper)
    forward = linear_recurrence(-lower * pivots, pivots[:, None] * rhs)
    return linear_recurrence(-ratios[::-1], forward[::-1])[::-1]


def solve_cyclic(lower: float | np.ndarray, diag: float | np.ndarray, upper: float | np.ndarray,
                 rhs: np.ndarray) -> np.ndarray:
    """Solve the periodic system a_i x_{i-1} + b_i x_i + c_i x_{i+1} = r_i,
    indices modulo n (n >= 3), by Sherman-Morrison on a tridiagonal one.

    lower, diag, upper: a_i, b_i, c_i, numbers or (n,) arrays (a_0 couples
    row 0 to x_{n-1}, c_{n-1} row n-1 to x_0); rhs: (n, dims) -> x: (n, dims).
    """
    n = rhs.shape[0]
    lower, diag, upper = (np.broadcast_to(np.asarray(value, dtype=float), (n,)) for value in (lower, diag, upper))
    corner_low, corner_high = float(upper[-1]), float(lower[0])  # the couplings x_0 in row n-1, x_{n-1} in row 0
    gamma = -float(diag[0])
    main = np.array(diag, dtype=float)
    main[0] -= gamma
    main[-1] -= corner_high * corner_low / gamma
    correction = np.zeros((n, 1))
    correction[0, 0], correction[-1, 0] = gamma, corner_low
    both = solve_tridiagonal(lower, main, upper, np.concatenate([rhs, correction], axis=1))
    solution, shift = both[:, :-1], both[:, -1]
    weight = corner_high / gamma  # v = [1, 0, ..., 0, a_0 / gamma]
    scale = (solution[0] + weight * solution[-1]) / (1.0 + shift[0] + weight * shift[-1])
    return solution - shift[:, None] * scale[None, :]
