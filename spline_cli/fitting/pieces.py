"""The fewest cubic pieces within a tolerance: ``fit_curve``.

Schneider's method (Graphics Gems, 1990) fits one cubic to all the points
and splits at the worst point until every piece is within the tolerance.
Here the pieces are instead grown greedily from the start: each piece is
the longest run of points, from where the last one ended, that one cubic
fits within the tolerance E, found by trying many run lengths at once
(schneider.fit_runs: chord-length parameters, least squares, Newton).  Two
changes make the pieces longer than Schneider's, at the same maximum error
(measured in tests/test_fit.py against a plain Schneider written there):

* the split points are where a piece can reach, not where the worst point
  of a longer piece happened to be;
* a piece's end tangent is free (its P2 is a least-squares unknown, where
  Schneider fixes it from the neighbouring points); the next piece starts
  along it, so the joint is G1 whatever its two tangents' lengths.

A corner (the data turning by more than ``corner_angle`` degrees within a
few tolerances, corners.py) ends a piece, and the next starts with a free
tangent.  A closed input gives a closed fit: it starts at its first corner,
or, without one, at its first point with the data's tangent there, which
the last piece comes back along.

Streaming: the rows are cut into chunks of CHUNK points, each fitted on
its own with a joint at each seam, where both chunks take the data's
tangent (G1 there too); GROUP chunks are read and grown together, the
runs all of them try in a round fitted in batches iterated together
(schneider.fit_run_batches), so a PointStore of any length is read in flat
memory and numpy's work comes in large arrays.  The pieces do not depend
on how the chunks are grouped or the runs batched.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.common.names import DEFAULT_CORNER_ANGLE
from spline_cli.fitting.corners import Corners
from spline_cli.fitting.schneider import Fits, fit_run_batches, retry_runs, worth_retrying
from spline_cli.model.numerics import norms

#: Rows fitted on their own, end to end: a joint at the seam between two,
#: with the data's tangent there on both sides (G1).
CHUNK = 4096
#: Chunks grown together (about 1M rows, 16 MB of window in 2-D), the runs all of them try in
#: a round fitted together: numpy's cost per call, not per point, took most of the time with
#: fewer (524k points of bench/fit_data.py's wave: 28.4 s with 64 chunks, 19.3 s with 128).
GROUP = 256
#: Points (runs x their length) fitted in one batch at most: its arrays stay a few MB (at 1M
#: points 32,768 was as fast as 65,536).
BATCH_POINTS = 1 << 15
#: The run length tried first (then the length of the previous piece).
FIRST_GUESS = 16
#: Run lengths tried at once: a geometric spread around the guess.
SPREAD = tuple(2.0 ** (k / 2.0) for k in range(-1, 3))
#: The rest of a chunk is tried with the first lengths when it is at most this many times the guess.
REACH_ALL = 4
#: Run lengths tried at once between the longest fit and the shortest failure, evenly spaced
#: inside the gap; 1: its midpoint, a bisection.  A run that fails costs several times the
#: solves of one that fits (all ITERATIONS, then the retry), and more lengths per round mostly
#: add failures: 6 at once (the ends of the gap and 4 between) fitted twice the points.
REFINE = 1
#: Search rounds per piece (each one set of batches of fits); bisecting a gap of 2^k lengths takes k.
ROUNDS = 16
#: Batches hold runs of lengths within a factor 2 ** (1 / BUCKETS): by powers of 4, fewer
#: batches of few runs for a little padding (120k points in chunks of 512: 4.08 s -> 3.67 s
#: against powers of 2).
BUCKETS = 0.5


@dataclass
class FittedCurve:
    """The fit as Hermite data with one tangent on each side of a joint.

    joints: (m + 1, dims) for an open fit of m pieces, (m, dims) closed;
    leaving: (same) the tangent d/du with which piece k leaves joint k;
    arriving: (same) the tangent d/du with which the piece before joint k
    arrives there (piece k: P1 = joint_k + leaving_k / 3, P2 = joint_k+1 -
    arriving_k+1 / 3).  An open fit's leaving tangent at its last joint
    and arriving tangent at its first are copies of the other one (unused).
    corners: the indices of the joints where the fit is not G1.
    """

    joints: np.ndarray
    leaving: np.ndarray
    arriving: np.ndarray
    closed: bool
    corners: np.ndarray

    @property
    def piece_count(self) -> int:
        return int(self.joints.shape[0] - (0 if self.closed else 1))

    def bezier(self) -> np.ndarray:
        """The pieces' Bézier control points P0..P3: (pieces, 4, dims)."""
        count = self.piece_count
        following = np.roll(self.joints, -1, axis=0) if self.closed else self.joints[1:]
        arriving = np.roll(self.arriving, -1, axis=0) if self.closed else self.arriving[1:]
        controls = np.empty((count, 4, self.joints.shape[1]))
        controls[:, 0] = self.joints[:count]
        controls[:, 1] = self.joints[:count] + self.leaving[:count] / 3.0
        controls[:, 2] = following[:count] - arriving[:count] / 3.0
        controls[:, 3] = following[:count]
        return controls


class _Rows:
    """Rows of the sequence being fitted, by position: an open curve's
    points as they are; a closed curve's from ``start`` once round and back
    to it (n + 1 rows)."""

    def __init__(self, points: Any, closed: bool, start: int) -> None:
        self.points, self.closed, self.start = points, closed, start
        self.count = len(points)
        self.length = self.count + 1 if closed else self.count

    def read(self, first: int, stop: int) -> np.ndarray:
        """Rows first..stop-1 (0 <= first < stop <= length)."""
        return self._load(first, stop)

    def _load(self, first: int, stop: int) -> np.ndarray:
        if not self.closed:
            return np.asarray(self.points[first:stop], dtype=float)
        parts, position = [], first
        while position < stop:
            base = (self.start + position) % self.count
            take = min(stop - position, self.count - base)
            parts.append(np.asarray(self.points[base : base + take], dtype=float))
            position += take
        return np.concatenate(parts)


def fit_curve(points: Any, tolerance: float, closed: bool = False,
              corner_angle: float = DEFAULT_CORNER_ANGLE) -> FittedCurve:
    """The fewest cubic pieces found within ``tolerance`` of every point.

    points: (n, dims) array or PointStore (read a window at a time);
    tolerance: E > 0 in the points' units; corner_angle: a turn sharper than
    this (degrees, 0 < angle <= 180; 180: no corners) ends a G1 run.
    """
    count = len(points)
    needed = 3 if closed else 2
    if count < needed:
        raise DataError(f"fit{' of a closed curve' if closed else ''} needs at least {needed} points, got {count}")
    corners = Corners(points, closed, tolerance, corner_angle)
    start, closing = 0, None
    if closed:
        first_corner = corners.first()
        if first_corner is None:
            closing = corners.tangent_at(0)
        else:
            start = first_corner
    rows = _Rows(points, closed, start)
    last = rows.length - 1
    bounds = [*range(0, last, CHUNK), last]
    seam_tangents: dict[int, np.ndarray | None] = {0: closing, last: closing}
    found: list[np.ndarray] = []
    corner_joints: list[int] = []
    for group in range(0, len(bounds) - 1, GROUP):
        edges = bounds[group : group + GROUP + 1]
        for edge in edges:
            if edge not in seam_tangents:
                at_corner = corners.next_after(rows, edge - 1, edge) == edge
                seam_tangents[edge] = None if at_corner else corners.tangent_at((start + edge) % count)
        window = rows.read(edges[0], edges[-1] + 1)
        if not np.isfinite(window).all():
            raise DataError("fit needs finite coordinates")
        chunks = [_Chunk(first, stop, seam_tangents[first], seam_tangents[stop])
                  for first, stop in zip(edges[:-1], edges[1:], strict=False)]
        _grow_together(chunks, window, edges[0], rows, corners, tolerance)
        for chunk in chunks:
            corner_joints += [len(found) + joint for joint in chunk.corner_joints]
            found += chunk.pieces
            if seam_tangents[chunk.stop] is None and chunk.stop != last:
                corner_joints.append(len(found))
    controls = np.array(found).reshape(-1, 4, rows.points.shape[1])
    return _as_hermite(controls, closed, corner_joints, closed and closing is None)


class _Chunk:
    """The greedy search along one chunk of rows, first..stop: the pieces
    found, and the run lengths tried for the piece being searched."""

    def __init__(self, first: int, stop: int, start_tangent: np.ndarray | None,
                 end_tangent: np.ndarray | None) -> None:
        self.position, self.stop = first, stop
        self.tangent, self.end_tangent = start_tangent, end_tangent
        self.guess = FIRST_GUESS
        self.pieces: list[np.ndarray] = []
        self.corner_joints: list[int] = []
        self.tried: dict[int, tuple[bool, np.ndarray]] = {}
        self.errors: dict[int, float] = {}  # the error bound of each run tried
        self.rounds = 0
        self.reach = self.cap = 0
        self.reach_is_corner = False

    @property
    def done(self) -> bool:
        return self.position >= self.stop

    def begin(self, rows: _Rows, corners: Corners) -> set[int]:
        """Start the search for the next piece: the first lengths to try."""
        boundary = corners.next_after(rows, self.position, self.stop - 1)
        self.reach = self.stop if boundary is None else boundary
        self.reach_is_corner = boundary is not None
        self.cap = self.reach - self.position + 1
        self.tried, self.errors, self.rounds = {}, {}, 0
        first = {max(2, min(self.cap, round(self.guess * factor))) for factor in SPREAD} | {2}
        if self.cap <= REACH_ALL * self.guess:  # all the rest at once: convergence is not monotone in length
            first.add(self.cap)
        return first

    def end_tangent_of(self, length: int) -> np.ndarray | None:
        """The tangent a run of ``length`` must arrive with: the chunk's end
        tangent for a run to the chunk's end (not a corner), else free."""
        if length == self.cap and not self.reach_is_corner and self.reach == self.stop:
            return self.end_tangent
        return None

    def next_lengths(self) -> set[int]:
        """The next lengths to try, or an empty set once the search is over."""
        self.rounds += 1
        best = max(length for length, (ok, _) in self.tried.items() if ok)
        failed = [length for length, (ok, _) in self.tried.items() if not ok and length > best]
        if self.rounds > ROUNDS:
            return set()
        if not failed:
            if best == self.cap:
                return set()
            wanted = {min(self.cap, round(best * factor)) for factor in SPREAD if factor > 1.0}
        else:
            low, high = best, min(failed)
            if high - low <= 1:
                return set()
            if REFINE == 1:  # the midpoint, rounded half to even (as numpy rounds the linspace below)
                wanted = {round((low + high) / 2)}
            else:
                spaced = np.linspace(low, high, min(REFINE, high - low - 1) + 2)[1:-1]
                wanted = set(spaced.round().astype(int).tolist())
        return {length for length in wanted if length not in self.tried}

    def accept(self) -> None:
        """Take the longest run found within the tolerance as the next piece."""
        best = max(length for length, (ok, _) in self.tried.items() if ok)
        piece = self.tried[best][1]
        self.pieces.append(piece)
        self.position += best - 1
        self.guess = best
        if self.reach_is_corner and self.position == self.reach:
            self.tangent = None
            self.corner_joints.append(len(self.pieces))
        else:
            self.tangent = _leaving_direction(piece)


def _grow_together(chunks: list[_Chunk], window: np.ndarray, low: int, rows: _Rows, corners: Corners,
                   tolerance: float) -> None:
    """Grow the pieces of every chunk, in lockstep: each round, one batch of
    fits holds the run lengths every chunk wants to try."""
    wanted = {index: chunk.begin(rows, corners) for index, chunk in enumerate(chunks) if not chunk.done}
    dims = window.shape[1]
    while wanted:
        requests = [(index, length) for index, lengths in wanted.items() for length in sorted(lengths)]
        _try_lengths(chunks, requests, window, low, tolerance, dims)
        following = {}
        for index in wanted:
            chunk = chunks[index]
            lengths = chunk.next_lengths()
            if lengths:
                following[index] = lengths
                continue
            chunk.accept()
            if not chunk.done:
                following[index] = chunk.begin(rows, corners)
        wanted = following


def _try_lengths(chunks: list[_Chunk], requests: list[tuple[int, int]], window: np.ndarray, low: int,
                 tolerance: float, dims: int) -> None:
    """Fit every requested run (chunk index, length), batched by size and
    iterated together (schneider.fit_run_batches), then try again
    (schneider.retry_runs) the runs that came close where they are longer
    than every fit of their chunk this round: the search of a chunk takes
    its longest run within the tolerance and looks only above it, so what
    it sees is what fitting and retrying every request would give.
    """
    free = np.full(dims, np.nan)
    longest = {index: 0 for index, _ in requests}  # the longest run within the tolerance, per chunk
    close: list[tuple[int, int, float]] = []  # failed runs, with their error bound
    batches = _by_size(requests)
    inputs = [_batch_inputs(chunks, members, window, low, free) for members in batches]
    for members, fits in zip(batches, fit_run_batches(inputs, tolerance), strict=True):
        _record(chunks, members, fits)
        for (index, length), ok, error in zip(members, fits.ok.tolist(), fits.error.tolist(), strict=True):
            if ok:
                longest[index] = max(longest[index], length)
            elif worth_retrying(np.array([error]), np.array([length]), tolerance)[0]:
                close.append((index, length, error))
    again = [(index, length) for index, length, _ in close if length > longest[index]]
    if again:  # one batch: runs worth retrying are short (schneider.RETRY_POINTS)
        data, lengths, starts, ends = _batch_inputs(chunks, again, window, low, free)
        failed = Fits(np.zeros(len(again), dtype=bool),
                      np.array([chunks[index].tried[length][1] for index, length in again]),
                      np.array([chunks[index].errors[length] for index, length in again]))
        _record(chunks, again, retry_runs(data, lengths, tolerance, starts, ends, failed))


def _by_size(requests: list[tuple[int, int]]) -> list[list[tuple[int, int]]]:
    """The runs (chunk index, length) in batches of similar lengths (the
    same power of two, at most BATCH_POINTS points padded), the longest
    batches first and each batch longest first."""
    batches = []
    ordered = sorted(requests, key=lambda request: -request[1])
    buckets = [int(np.ceil(BUCKETS * np.log2(length))) for _, length in ordered]
    position = 0
    while position < len(ordered):
        bucket = buckets[position]
        stop = position
        while stop < len(ordered) and buckets[stop] == bucket:
            stop += 1
        per_batch = max(1, int(BATCH_POINTS / 2.0 ** (bucket / BUCKETS)))
        batches += [ordered[first : min(stop, first + per_batch)] for first in range(position, stop, per_batch)]
        position = stop
    return batches


def _batch_inputs(chunks: list[_Chunk], chosen: list[tuple[int, int]], window: np.ndarray, low: int,
                  free: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """fit_runs' data (C, L, dims), lengths, start and end tangents of the
    runs (chunk index, length) chosen."""
    lengths = np.array([length for _, length in chosen])
    width = int(lengths.max())
    offsets = np.array([chunks[index].position - low for index, _ in chosen])
    rows = np.minimum(offsets[:, None] + np.arange(width)[None, :], window.shape[0] - 1)
    starts = np.array([free if chunks[index].tangent is None else chunks[index].tangent for index, _ in chosen])
    ends = []
    for index, length in chosen:
        tangent = chunks[index].end_tangent_of(length)
        ends.append(free if tangent is None else tangent)
    return window[rows], lengths, starts, np.array(ends)


def _record(chunks: list[_Chunk], chosen: list[tuple[int, int]], fits: Fits) -> None:
    """The outcomes of the runs (chunk index, length) chosen, in their chunks."""
    for (index, length), ok, controls, error in zip(chosen, fits.ok.tolist(), fits.controls, fits.error.tolist(),
                                                    strict=True):
        chunks[index].tried[length] = (ok, controls)
        chunks[index].errors[length] = error


def _leaving_direction(piece: np.ndarray) -> np.ndarray:
    """The unit direction a piece arrives at its end with (P3 - P2, or
    towards P3 from P1 or P0 where the controls coincide): the next piece
    leaves along it (G1)."""
    for inner in (2, 1, 0):
        step = piece[3] - piece[inner]
        length = float(norms(step[None, :])[0])
        if length > 0.0:
            return step / length
    return np.zeros(piece.shape[1])


def _as_hermite(controls: np.ndarray, closed: bool, corner_joints: list[int], start_is_corner: bool) -> FittedCurve:
    """The pieces' Bézier controls as joints with a tangent each side."""
    count, dims = controls.shape[0], controls.shape[2]
    leaving = 3.0 * (controls[:, 1] - controls[:, 0])
    arriving = 3.0 * (controls[:, 3] - controls[:, 2])
    if closed:
        joints = controls[:, 0].copy()
        into = np.roll(arriving, 1, axis=0)
        corner_set = {joint % count for joint in corner_joints} | ({0} if start_is_corner else set())
        return FittedCurve(joints, leaving, into, True, np.array(sorted(corner_set), dtype=np.int64))
    joints = np.concatenate([controls[:, 0], controls[-1:, 3]])
    out = np.concatenate([leaving, arriving[-1:]])
    into = np.concatenate([leaving[:1], arriving])
    inner = [joint for joint in corner_joints if 0 < joint < count]
    return FittedCurve(joints.reshape(-1, dims), out, into, False, np.array(inner, dtype=np.int64))
