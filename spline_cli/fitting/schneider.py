"""One cubic Bézier through a run of points, for many runs at once.

The step of Schneider's method (*An Algorithm for Automatically Fitting
Digitized Curves*, Graphics Gems, 1990): chord-length parameters u_i, the
least-squares Bézier with P0 and P3 on the run's end points, then Newton's
method moving each u_i towards the nearest point of the curve, and again.

A batch holds C runs, each its own points: run c is data[c, :lengths[c]].
Everything is computed a coordinate at a time on padded (L, C) arrays, the
points first and a run per column, whose rows past a run's length weigh
nothing, and every sum is sequential (the rows added in order along the
points, numerics.sum_of_products' order across coordinates), so a run's
result depends neither on the other runs of its batch nor on the CPU.

Each end's tangent is fixed (a unit direction: P1 = P0 + alpha t0 with
alpha > 0, so that a joint with the piece before is G1) or free (a row of
NaN: P1 anywhere, at the start of a curve or after a corner).  Both are one
linear least-squares problem in the unknowns y of P1 = P0 + M1 y1 and P2 =
P3 + M2 y2, M the identity for a free end and the tangent for a fixed one,
solved by Gaussian elimination written out (no LAPACK: the same digits
everywhere).  A run's error is the largest distance from one of its points
to the curve at that point's parameter: an upper bound on its distance to
the curve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spline_cli.model.numerics import norms, sum_of_products

#: Least-squares solves (each followed by Newton steps) per run, at most.
ITERATIONS = 8
#: A run whose error after solve k (0, 1, ...; the last entry for the rest)
#: exceeds HOPELESS[k] tolerances is given up: only a matter of speed, and
#: of a run's outcome where more solves would have brought it within the
#: tolerance after all.  Points of one cubic at E = 1e-4 converge from 4-8 E
#: at the third solve (tests/test_fit.py); on the noisy wave of
#: bench/fit_data.py no run that ends within E is above 1.4 E at the fourth.
HOPELESS = (np.inf, 64.0, 8.0, 2.0, 1.5)
#: ... and a run that improves by less than this factor at a solve (from the third on; it was
#: 0.98 over two solves: 120k points of the wave 11 % fewer points solved, 883 -> 885 pieces).
STALLED = 0.99
#: A run with a free tangent left within this many tolerances is tried again as Schneider does it,
RETRY = 4.0
#: ... if it has at most this many points: Schneider's tangents come from the neighbouring
#: points, which on longer runs of noisy data point anywhere (measured on bench/fit_data.py's
#: wave: 14 of 578 retries of runs over 128 points succeeded, at a third of the fit's time).
RETRY_POINTS = 32
#: The weight of the distance along the curve against the distance across
#: it, after the first solve (squared distance minimisation, in the form of
#: Wang, Pottmann and Liu 2006: the tangent distance plus a little of the
#: point distance converges in a few solves where the point distance alone
#: creeps).
TANGENTIAL = 0.02
#: The pull towards Schneider's heuristic tangents, relative to the points' weight.
RIDGE = 1e-9


@dataclass
class Fits:
    """The outcome for each of C runs.

    ok: (C,) whether the run is within the tolerance; controls: (C, 4, dims)
    the Bézier control points P0..P3 of the best fit found; error: (C,) its
    largest point-to-curve distance bound.
    """

    ok: np.ndarray
    controls: np.ndarray
    error: np.ndarray


def bernstein(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The cubic Bernstein polynomials (1-u)^3, 3u(1-u)^2, 3u^2(1-u), u^3 at u."""
    v = 1.0 - u
    return v * v * v, 3.0 * u * v * v, 3.0 * u * u * v, u * u * u


def fit_runs(data: np.ndarray, lengths: np.ndarray, tolerance: float, start_tangents: np.ndarray,
             end_tangents: np.ndarray, schneider: bool = False, retry: bool = True) -> Fits:
    """Fit one cubic to each run data[c, :lengths[c]].

    data: (C, L, dims); lengths: (C,) ints, 2 <= lengths <= L;
    start_tangents / end_tangents: (C, dims) unit directions of the curve
    leaving P0 / arriving at P3, a row of NaN for a free tangent.
    schneider: Schneider's own iteration, the point distance alone and
    every Newton step taken (it can leave a poor basin that careful steps
    stay in).  retry: runs that come close are tried again that way
    (retry_runs); without it, the caller may call retry_runs itself on
    the runs whose outcome it still needs (the same result).
    """
    (fits,) = fit_run_batches([(data, lengths, start_tangents, end_tangents)], tolerance, schneider)
    if retry and not schneider:
        fits = retry_runs(data, lengths, tolerance, start_tangents, end_tangents, fits)
    return fits


def fit_run_batches(batches: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]], tolerance: float,
                    schneider: bool = False) -> list[Fits]:
    """fit_runs(data, lengths, tolerance, start_tangents, end_tangents,
    schneider, retry=False) of each batch, the batches iterated together:
    where the runs still iterated in several of them are few (under
    MERGE_POINTS points), they go on as one batch, so that numpy's cost per
    call is not paid over and over for a few runs.  A run's outcome depends
    only on its own data (its padding weighs nothing), not on its company."""
    offsets = np.cumsum([0] + [len(lengths) for _, lengths, _, _ in batches])
    total, dims = int(offsets[-1]), batches[0][0].shape[2]
    best_ok = np.zeros(total, dtype=bool)
    best_error = np.full(total, np.inf)
    best = np.zeros((total, 4, dims))
    states = [_Runs(data, np.asarray(lengths, dtype=np.int64), starts, ends, np.arange(offsets[k], offsets[k + 1]))
              for k, (data, lengths, starts, ends) in enumerate(batches)]
    limit = tolerance * tolerance
    states = _merged(states)
    for iteration in range(ITERATIONS):
        for state in states:
            state.step(iteration, schneider, limit, best_ok, best, best_error)
        states = _merged([state for state in states if state.ids.size])
        if not states:
            break
    return [Fits(best_ok[offsets[k] : offsets[k + 1]], best[offsets[k] : offsets[k + 1]],
                 best_error[offsets[k] : offsets[k + 1]]) for k in range(len(batches))]


#: Batches whose runs still iterated hold fewer points than this go on as one.
MERGE_POINTS = 1 << 13


class _Runs:
    """The runs of a batch still iterated, and their state: ids (their
    rows in fit_run_batches' results), lengths, the points per axis,
    parameters u with their Bernstein basis, the controls of the last solve,
    and the error at the last solve (the stall test's).  Every array of
    values per point is points first, (L, C): each run a column."""

    def __init__(self, data: np.ndarray, lengths: np.ndarray, start_tangents: np.ndarray,
                 end_tangents: np.ndarray, ids: np.ndarray) -> None:
        count, width, dims = data.shape
        self.ids, self.lengths = ids, lengths
        inside = np.arange(width)[None, :] < lengths[:, None]
        self.first, self.last = data[:, 0], data[np.arange(count), lengths - 1]
        self.chord = norms(self.last - self.first)
        self.u = np.ascontiguousarray(_chord_parameters(data, inside, lengths).T)
        self.inside = np.ascontiguousarray(inside.T)
        self.weight = self.inside.astype(float)
        self.basis = bernstein(self.u)
        self.shape = _Shape(start_tangents, end_tangents, dims)
        self.coordinates = [np.ascontiguousarray(data[..., axis].T) for axis in range(dims)]
        self.controls = np.zeros((count, 4, dims))
        self.previous = np.full(count, np.inf)

    def step(self, iteration: int, schneider: bool, limit: float, best_ok: np.ndarray, best: np.ndarray,
             best_error: np.ndarray) -> None:
        """One solve and Newton step of every run; the best of each kept in
        the results; the runs that are done (within the tolerance, hopeless
        or stalled) dropped, with the columns only they needed."""
        along = None if iteration == 0 or schneider else _unit_tangents(self.controls, self.u)
        controls = _least_squares(self.basis, self.weight, self.coordinates, self.first, self.last, self.chord,
                                  self.shape, along)
        self.u, self.basis, squared = _newton(controls, self.u, self.basis, self.coordinates, self.inside,
                                              self.lengths, guarded=not schneider)
        self.controls = controls
        worst = np.max(squared * self.weight, axis=0)
        ids = self.ids
        better = worst < best_error[ids] * best_error[ids]
        best_error[ids[better]] = np.sqrt(worst[better])
        best[ids[better]] = controls[better]
        good = worst <= limit
        best_ok[ids[good]] = True
        hopeless = HOPELESS[min(iteration, len(HOPELESS) - 1)]
        active = ~good & (worst <= (hopeless * hopeless) * limit)
        if iteration >= 1:
            active &= worst < (STALLED * STALLED) * self.previous
            self.previous = worst
        if iteration == ITERATIONS - 1:
            active[:] = False
        if not active.all():
            self.keep(active)

    def keep(self, chosen: np.ndarray) -> None:
        """Only the runs ``chosen`` (a mask) from now on, as wide as the longest of them."""
        self.ids, self.previous, self.lengths = self.ids[chosen], self.previous[chosen], self.lengths[chosen]
        width = int(self.lengths.max()) if self.lengths.size else 1
        self.coordinates = [values[:width, chosen] for values in self.coordinates]
        self.u, self.basis = self.u[:width, chosen], tuple(values[:width, chosen] for values in self.basis)
        self.inside, self.weight = self.inside[:width, chosen], self.weight[:width, chosen]
        self.first, self.last, self.chord = self.first[chosen], self.last[chosen], self.chord[chosen]
        self.controls, self.shape = self.controls[chosen], self.shape.take(chosen)

    @property
    def points(self) -> int:
        return int(self.u.size)


def _merged(states: list[_Runs]) -> list[_Runs]:
    """The states, those holding fewer than MERGE_POINTS points joined into one
    (padded to the widest with weight 0, parameter 1 and coordinates 0: the padding weighs nothing)."""
    small = [state for state in states if state.points < MERGE_POINTS]
    if len(small) < 2:
        return states
    width = max(state.u.shape[0] for state in small)
    joined = object.__new__(_Runs)

    def padded(values: np.ndarray, fill: float | bool) -> np.ndarray:
        if values.shape[0] == width:
            return values
        wide = np.full((width, values.shape[1]), fill, dtype=values.dtype)
        wide[: values.shape[0]] = values
        return wide

    def joined_rows(name: str, fill: float | bool) -> np.ndarray:
        return np.concatenate([padded(getattr(state, name), fill) for state in small], axis=1)

    joined.ids = np.concatenate([state.ids for state in small])
    joined.lengths = np.concatenate([state.lengths for state in small])
    joined.previous = np.concatenate([state.previous for state in small])
    joined.inside, joined.weight = joined_rows("inside", False), joined_rows("weight", 0.0)
    joined.u = joined_rows("u", 1.0)
    joined.basis = tuple(np.concatenate([padded(state.basis[k], 1.0 if k == 3 else 0.0) for state in small], axis=1)
                         for k in range(4))
    dims = len(small[0].coordinates)
    joined.coordinates = [np.concatenate([padded(state.coordinates[axis], 0.0) for state in small], axis=1)
                          for axis in range(dims)]
    joined.first = np.concatenate([state.first for state in small])
    joined.last = np.concatenate([state.last for state in small])
    joined.chord = np.concatenate([state.chord for state in small])
    joined.controls = np.concatenate([state.controls for state in small])
    joined.shape = _Shape.joined([state.shape for state in small])
    return [state for state in states if state.points >= MERGE_POINTS] + [joined]


def worth_retrying(error: np.ndarray, lengths: np.ndarray, tolerance: float) -> np.ndarray:
    """Which failed runs (errors and lengths, (C,) each) retry_runs tries again (if a tangent is free)."""
    return (error <= RETRY * tolerance) & (lengths <= RETRY_POINTS)


def retry_runs(data: np.ndarray, lengths: np.ndarray, tolerance: float, start_tangents: np.ndarray,
               end_tangents: np.ndarray, fits: Fits) -> Fits:
    """``fits`` (of fit_runs(..., retry=False) on the same runs) with every
    run that failed within RETRY tolerances and has a free tangent tried
    again as Schneider does it, the better of the two kept.

    Least squares with a free tangent can settle where the largest distance
    is not the smallest: Schneider's own tangents, from the neighbouring
    points, where they were free, and his iteration can do better there.
    A run's outcome depends only on its own data, so fitting and retrying
    separately, in any batches, gives what fit_runs gives in one call.
    """
    lengths = np.asarray(lengths, dtype=np.int64)
    start_fixed = np.isfinite(start_tangents).all(axis=1)
    end_fixed = np.isfinite(end_tangents).all(axis=1)
    retry = ~fits.ok & worth_retrying(fits.error, lengths, tolerance) & ~(start_fixed & end_fixed)
    if not retry.any():
        return fits
    best_ok, best, best_error = fits.ok.copy(), fits.controls.copy(), fits.error.copy()
    chosen = np.flatnonzero(retry)
    first = data[chosen, 0]
    last = data[chosen, lengths[chosen] - 1]
    starts = np.where(start_fixed[chosen, None], start_tangents[chosen], _unit(data[chosen, 1] - first))
    before_last = data[chosen, lengths[chosen] - 2]
    ends = np.where(end_fixed[chosen, None], end_tangents[chosen], _unit(last - before_last))
    again = fit_runs(data[chosen], lengths[chosen], tolerance, starts, ends, schneider=True)
    improved = again.error < best_error[chosen]
    best_ok[chosen] |= again.ok
    best[chosen[improved]] = again.controls[improved]
    best_error[chosen[improved]] = again.error[improved]
    return Fits(best_ok, best, best_error)


def _chord_parameters(data: np.ndarray, inside: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Chord-length parameters (C, L): the distance along the run's polygon
    over its total (evenly spaced where every point coincides), 1 past the run."""
    count, width, _ = data.shape
    steps = norms(data[:, 1:] - data[:, :-1]) * inside[:, 1:]
    distance = np.concatenate([np.zeros((count, 1)), np.add.accumulate(steps, axis=1)], axis=1)
    total = distance[np.arange(count), lengths - 1]
    even = np.arange(width)[None, :] / (lengths - 1)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where((total > 0.0)[:, None], distance / total[:, None], even)
    u = np.where(inside, np.clip(u, 0.0, 1.0), 1.0)
    u[np.arange(count), lengths - 1] = 1.0
    return u


class _Shape:
    """The unknowns' directions: P1 = P0 + M1 y1, P2 = P3 + M2 y2 with M
    (C, dims, dims) the identity for a free end, the tangent (leaving P0,
    or pointing back from P3) in the first column for a fixed one."""

    def __init__(self, start_tangents: np.ndarray, end_tangents: np.ndarray, dims: int) -> None:
        self.start_fixed = np.isfinite(start_tangents).all(axis=1)
        self.end_fixed = np.isfinite(end_tangents).all(axis=1)
        self.start = _directions(start_tangents, self.start_fixed, dims)
        self.end = _directions(-end_tangents, self.end_fixed, dims)
        self.start_tangents, self.end_tangents = start_tangents, -end_tangents

    @staticmethod
    def joined(shapes: list[_Shape]) -> _Shape:
        """The shapes of several batches' runs, one after the other."""
        part = object.__new__(_Shape)
        for name in ("start_fixed", "end_fixed", "start", "end", "start_tangents", "end_tangents"):
            setattr(part, name, np.concatenate([getattr(shape, name) for shape in shapes]))
        return part

    def take(self, chosen: np.ndarray) -> _Shape:
        """The shape of the runs ``chosen`` (a (C,) mask or indices) only."""
        part = object.__new__(_Shape)
        part.start_fixed, part.end_fixed = self.start_fixed[chosen], self.end_fixed[chosen]
        part.start, part.end = self.start[chosen], self.end[chosen]
        part.start_tangents, part.end_tangents = self.start_tangents[chosen], self.end_tangents[chosen]
        return part


def _directions(tangents: np.ndarray, fixed: np.ndarray, dims: int) -> np.ndarray:
    matrix = np.zeros((tangents.shape[0], dims, dims))
    matrix[:] = np.eye(dims)
    matrix[fixed] = 0.0
    matrix[fixed, :, 0] = tangents[fixed]
    return matrix


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a b for stacks (C, k1, m), (C, m, k2): (C, k1, k2), summed in order."""
    return _transposed_product(np.swapaxes(a, 1, 2), b)


class _Terms:
    """``count`` terms of sums over the points of C runs, (L, C) each,
    stored in one array (L, count, C), so that the sums are L in-place
    additions of whole rows: term 0 + term 1 + ... in order, the same
    digits as np.add.accumulate along the points, at a fraction of its cost."""

    def __init__(self, count: int, width: int, runs: int) -> None:
        self.count = count
        self.values = np.empty((width, count, runs))

    def __getitem__(self, k: int) -> np.ndarray:
        return self.values[:, k, :]

    def __setitem__(self, k: int, values: np.ndarray) -> None:
        self.values[:, k, :] = values

    def sums(self) -> np.ndarray:
        """(count, C): each term summed over its points, in order."""
        values = self.values
        if values.shape[1] * values.shape[2] < SUMMED_ROWS:  # few runs: one accumulate beats L small additions
            return np.add.accumulate(values, axis=0)[-1]
        total = values[0].copy()
        for row in values[1:]:
            total += row
        return total


#: Terms x runs below which the sums are one np.add.accumulate rather than row by row.
SUMMED_ROWS = 200


def _transposed_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^T b for stacks (C, dims, k1), (C, dims, k2): (C, k1, k2), summed in row order."""
    total = a[:, 0, :, None] * b[:, 0, None, :]
    for row in range(1, a.shape[1]):
        total = total + a[:, row, :, None] * b[:, row, None, :]
    return total


def _least_squares(basis: tuple[np.ndarray, ...], weight: np.ndarray, coordinates: list[np.ndarray],
                   first: np.ndarray, last: np.ndarray, chord: np.ndarray, shape: _Shape,
                   along: list[np.ndarray] | None = None) -> np.ndarray:
    """The Bézier controls (C, 4, dims) minimising sum_i w_i |B(u_i) - d_i|^2
    with P0 = first, P3 = last, under the tangent constraints: basis the
    Bernstein polynomials at the parameters u (bernstein(u), (L, C) each:
    points first), coordinates the points' (L, C) one per axis, along (one per axis) the
    unit tangents whose distance weighs TANGENTIAL.  A fixed tangent whose
    length comes out too short or negative is set to a third of the chord
    (Schneider's fallback) and the other end solved again."""
    count, dims = first.shape
    b0, b1, b2, b3 = basis
    b1w, b2w = b1 * weight, b2 * weight
    # residual of y = 0 (P1 = P0, P2 = P3): c_i = d_i - (b0 + b1) P0 - (b2 + b3) P3
    near_first, near_last = b0 + b1, b2 + b3
    residual = [coordinates[axis] - near_first * first[None, :, axis] - near_last * last[None, :, axis]
                for axis in range(dims)]
    m1, m2 = shape.start, shape.end
    # every sum along the points at once: the terms are written into one array, the points first
    if along is None:  # point distance: W_i = I
        terms = _Terms(3 + 2 * dims, *b1.shape)
        np.multiply(b1w, b1, out=terms[0])
        np.multiply(b1w, b2, out=terms[1])
        np.multiply(b2w, b2, out=terms[2])
        weighted = residual
    else:  # mostly the distance across the curve: W_i = I - (1 - TANGENTIAL) t_i t_i^T
        shrink = 1.0 - TANGENTIAL
        b11, b12, b22 = b1w * b1, b1w * b2, b2w * b2
        terms = _Terms(2 + 3 * dims * dims + 2 * dims, *b1.shape)
        terms[0], terms[1] = b11, b22
        row = 2
        for a in range(dims):
            for b in range(dims):  # (shrink along_a) along_b: not exactly symmetric, all dims^2 computed
                w = (1.0 if a == b else 0.0) - shrink * along[a] * along[b]
                np.multiply(b11, w, out=terms[row])
                np.multiply(b12, w, out=terms[row + 1])
                np.multiply(b22, w, out=terms[row + 2])
                row += 3
        across = along[0] * residual[0]
        for axis in range(1, dims):
            across = across + along[axis] * residual[axis]
        projected = shrink * across
        weighted = [residual[axis] - projected * along[axis] for axis in range(dims)]
    rows = terms.count - 2 * dims
    for axis in range(dims):
        np.multiply(b1w, weighted[axis], out=terms[rows + axis])
        np.multiply(b2w, weighted[axis], out=terms[rows + dims + axis])
    sums = terms.sums()  # (terms, C), each summed in order
    if along is None:
        s11, s12, s22 = sums[0], sums[1], sums[2]
        w11 = s11[:, None, None] * np.eye(dims)
        w12 = s12[:, None, None] * np.eye(dims)
        w22 = s22[:, None, None] * np.eye(dims)
    else:
        s11, s22 = sums[0], sums[1]
        blocks = sums[2:rows].reshape(dims, dims, 3, count)
        w11 = np.moveaxis(blocks[:, :, 0], 2, 0)
        w12 = np.moveaxis(blocks[:, :, 1], 2, 0)
        w22 = np.moveaxis(blocks[:, :, 2], 2, 0)
    r1 = sums[rows : rows + dims].T
    r2 = sums[rows + dims :].T
    size = 2 * dims
    normal = np.zeros((count, size, size))
    normal[:, :dims, :dims] = _transposed_product(m1, _product(w11, m1))
    normal[:, :dims, dims:] = _transposed_product(m1, _product(w12, m2))
    normal[:, dims:, :dims] = _transposed_product(m2, _product(np.swapaxes(w12, 1, 2), m1))
    normal[:, dims:, dims:] = _transposed_product(m2, _product(w22, m2))
    rhs = np.concatenate([_transposed_product(m1, r1[..., None])[..., 0],
                          _transposed_product(m2, r2[..., None])[..., 0]], axis=1)
    scale = np.maximum(s11 + s22, 1e-300)
    # A little pull towards Schneider's heuristic (each tangent a third of
    # the chord, along itself or the chord): it decides what too few points
    # leave open (a run of 2 or 3 points) and changes a determined fit by
    # about RIDGE of its size.
    third = chord / 3.0
    direction = _unit(last - first)
    along_chord = third[:, None] * direction
    heuristic = np.concatenate([np.where(shape.start_fixed[:, None], _first_axis(third, dims), along_chord),
                                np.where(shape.end_fixed[:, None], _first_axis(third, dims), -along_chord)], axis=1)
    pull = RIDGE * scale
    index = np.arange(size)
    normal[:, index, index] += pull[:, None]
    rhs = rhs + pull[:, None] * heuristic
    # the unknowns a fixed end does not have (their rows are zero): y = 0
    unused = np.zeros((count, size), dtype=bool)
    unused[shape.start_fixed, 1:dims] = True
    unused[shape.end_fixed, dims + 1:] = True
    solution = _solve(normal, rhs, unused, scale)
    too_short_start = shape.start_fixed & ~(solution[:, 0] > 1e-6 * chord)
    too_short_end = shape.end_fixed & ~(solution[:, dims] > 1e-6 * chord)
    redo = too_short_start | too_short_end
    if redo.any():  # solved again, those runs only (each run's solve is its own)
        known = np.zeros((count, size), dtype=bool)
        known[too_short_start, 0] = True
        known[too_short_end, dims] = True
        known = known[redo]
        values = np.zeros((known.shape[0], size))
        values[:, 0], values[:, dims] = third[redo], third[redo]
        adjusted = rhs[redo] - sum_of_products(normal[redo], (values * known)[:, None, :])
        again = _solve(normal[redo], adjusted, unused[redo] | known, scale[redo])
        solution[redo] = np.where(known, values, again)
    controls = np.empty((count, 4, dims))
    controls[:, 0], controls[:, 3] = first, last
    controls[:, 1] = first + _transposed_product(np.swapaxes(m1, 1, 2), solution[:, :dims, None])[..., 0]
    controls[:, 2] = last + _transposed_product(np.swapaxes(m2, 1, 2), solution[:, dims:, None])[..., 0]
    bad = ~np.isfinite(controls).all(axis=(1, 2))
    if bad.any():  # no usable solution: the chord, a third at each end
        direction = _unit(last - first)
        start = np.where(shape.start_fixed[:, None], shape.start_tangents, direction)
        end = np.where(shape.end_fixed[:, None], shape.end_tangents, -direction)
        controls[bad, 1] = (first + third[:, None] * np.nan_to_num(start))[bad]
        controls[bad, 2] = (last + third[:, None] * np.nan_to_num(end))[bad]
    return controls


def _solve(matrix: np.ndarray, rhs: np.ndarray, unused: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """x with matrix x = rhs for a stack of small symmetric systems (C, k, k),
    unknowns marked unused set to 0; Gaussian elimination with the pivots in
    order (the normal equations are positive semi-definite), a pivot below
    1e-12 of ``scale`` (a direction the points do not determine) giving 0."""
    a = np.where(unused[:, :, None] | unused[:, None, :], 0.0, matrix)
    b = np.where(unused, 0.0, rhs)
    size = a.shape[1]
    index = np.arange(size)
    a[:, index, index] = np.where(unused, 1.0, a[:, index, index])
    tiny = 1e-12 * scale
    zero = np.zeros(a.shape[0], dtype=bool)
    degenerate = [zero] * size
    with np.errstate(all="ignore"):
        for k in range(size):
            pivot = a[:, k, k]
            degenerate[k] = ~(np.abs(pivot) > tiny)
            if degenerate[k].any():
                pivot = np.where(degenerate[k], 1.0, pivot)
                a[degenerate[k], k, :] = 0.0
                a[degenerate[k], :, k] = 0.0
                a[degenerate[k], k, k] = 1.0
                b[degenerate[k], k] = 0.0
            # every row below k at once: each element is a_rj - (a_rk / pivot) a_kj, as row by row
            factor = a[:, k + 1 :, k] / pivot[:, None]
            a[:, k + 1 :, k:] = a[:, k + 1 :, k:] - factor[:, :, None] * a[:, k, None, k:]
            b[:, k + 1 :] = b[:, k + 1 :] - factor * b[:, k, None]
        x = np.zeros_like(b)
        for k in range(size - 1, -1, -1):
            total = b[:, k]
            for column in range(k + 1, size):
                total = total - a[:, k, column] * x[:, column]
            x[:, k] = total / a[:, k, k]
    return np.where(unused, 0.0, x)


def _first_axis(values: np.ndarray, dims: int) -> np.ndarray:
    """(C, dims) rows (value, 0, ..., 0)."""
    rows = np.zeros((values.shape[0], dims))
    rows[:, 0] = values
    return rows


def _unit_tangents(controls: np.ndarray, u: np.ndarray) -> list[np.ndarray]:
    """The curve's unit tangents at u (L, C), one (L, C) array per axis (0 where B' = 0)."""
    velocity = _derivative(controls, u)
    squares = velocity[0] * velocity[0]
    for axis in range(1, len(velocity)):
        squares = squares + velocity[axis] * velocity[axis]
    with np.errstate(over="ignore", invalid="ignore"):
        speed = np.sqrt(squares)
    unsafe = ~((speed > 1e-150) & (speed < 1e150))
    if unsafe.any():  # numerics.norms' scaled sum there
        speed[unsafe] = norms(np.stack([values[unsafe] for values in velocity], axis=-1))
    moving = speed > 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        return [np.where(moving, values / speed, 0.0) for values in velocity]


def _derivative(controls: np.ndarray, u: np.ndarray) -> list[np.ndarray]:
    """B'(u) of each run's Bézier at its own parameters u (L, C), one (L, C)
    array per axis: 3 ((1-u)^2 (P1 - P0) + 2 (1-u) u (P2 - P1) + u^2 (P3 - P2)),
    added in that order."""
    v = 1.0 - u
    weights = (v * v, 2.0 * v * u, u * u)
    result = []
    for axis in range(controls.shape[2]):
        steps = controls[:, 1:, axis] - controls[:, :-1, axis]
        total = weights[0] * steps[None, :, 0]
        total = total + weights[1] * steps[None, :, 1]
        total = total + weights[2] * steps[None, :, 2]
        result.append(3.0 * total)
    return result


def _unit(vectors: np.ndarray) -> np.ndarray:
    """Rows scaled to length 1 (rows of length 0 stay 0)."""
    length = norms(vectors)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where((length > 0.0)[:, None], vectors / length[:, None], 0.0)


def _newton(controls: np.ndarray, u: np.ndarray, basis: tuple[np.ndarray, ...], coordinates: list[np.ndarray],
            inside: np.ndarray, lengths: np.ndarray,
            guarded: bool = True) -> tuple[np.ndarray, tuple[np.ndarray, ...], np.ndarray]:
    """One Newton step of each parameter towards the nearest point of the
    curve: u - f / f' with f = (B - d) . B', f' = B' . B' + (B - d) . B''
    (Schneider's NewtonRaphsonRootFind), kept in [0, 1]; ``guarded``: a
    step that does not bring its point closer is not taken; the end
    parameters stay 0 and 1.  u (L, C): points first, a run per column;
    basis: bernstein(u); coordinates: the points, (L, C) per axis.  Returns
    the parameters, their basis and each point's squared distance to the
    curve there, (L, C) all.

    B is the Bernstein form b0 P0 + b1 P1 + b2 P2 + b3 P3, B' as _derivative,
    B'' = 6 ((1-u) (P2 - 2 P1 + P0) + u (P3 - 2 P2 + P1)), each added in that
    order, a coordinate at a time, and the dot products across coordinates
    in numerics.sum_of_products' order."""
    t = u
    v = 1.0 - t
    slope_weights = (v * v, 2.0 * v * t, t * t)
    numerator = tangent_square = curving = before = None
    for axis, values in enumerate(coordinates):
        p0, p1, p2, p3 = (controls[None, :, k, axis] for k in range(4))
        point = basis[0] * p0 + basis[1] * p1 + basis[2] * p2 + basis[3] * p3
        slope = slope_weights[0] * (p1 - p0) + slope_weights[1] * (p2 - p1) + slope_weights[2] * (p3 - p2)
        slope = 3.0 * slope
        bend = 6.0 * (v * (p2 - 2.0 * p1 + p0) + t * (p3 - 2.0 * p2 + p1))
        offset = point - values
        if numerator is None:
            numerator, tangent_square, curving, before = offset * slope, slope * slope, offset * bend, offset * offset
        else:
            numerator = numerator + offset * slope
            tangent_square = tangent_square + slope * slope
            curving = curving + offset * bend
            before = before + offset * offset
    denominator = tangent_square + curving
    with np.errstate(all="ignore"):
        moved = np.clip(u - numerator / denominator, 0.0, 1.0)
    moved = np.where(np.isfinite(moved) & (denominator > 0.0) & inside, moved, u)
    moved[0] = 0.0
    moved[lengths - 1, np.arange(u.shape[1])] = 1.0
    moved_basis = bernstein(moved)
    after = None
    for axis, values in enumerate(coordinates):
        p0, p1, p2, p3 = (controls[None, :, k, axis] for k in range(4))
        offset = moved_basis[0] * p0 + moved_basis[1] * p1 + moved_basis[2] * p2 + moved_basis[3] * p3 - values
        after = offset * offset if after is None else after + offset * offset
    if guarded:
        closer = after <= before
        kept = tuple(np.where(closer, new, old) for new, old in zip(moved_basis, basis, strict=True))
        return np.where(closer, moved, u), kept, np.where(closer, after, before)
    return moved, moved_basis, after
