"""Derivative and parameter fields of the samples (issue 5: ``--fields``).

``spline-cli convert --fields segment,u,x,y,speed`` chooses the columns of
CSV output (and the keys of JSON output) from:

    curve        the curve's id (CSV: it must come first; JSON: always "id")
    segment      k, the segment the sample lies on (the last sample: S-1)
    u            the local parameter in [0, 1] (the last sample: 1)
    t            the global parameter breaks[k] + u h_k (h_k = 1, except for
                 catmull-rom with alpha > 0 (knot spacing), monotone (t = x - x_0)
                 and --knots x (t = x))
    x, y, z      the coordinates (x4, x5, ... beyond three), each on its own
    dx, dy, dz   the first derivative with respect to t, P'(t) = P_k'(u) / h_k
    ddx, ...     the second derivative with respect to t, P_k''(u) / h_k^2
    speed        |P'(t)|
    curvature    2-D: signed, (x'y'' - y'x'') / speed^3 (positive turning
                 left); 3-D and more: |P' x P''| / speed^3; 0 where speed is 0
    s            the arc length from the curve's start to the sample

Everything comes from the curve protocol (spline_cli.model.curve) on the
pieces of the curve plan: derivatives with respect to t differentiate the
polynomial pieces exactly (a segment of zero parameter length, two
coincident points of a catmull-rom curve, is a single point: its
derivatives are 0), curvature is the model's one formula.

``s`` uses the model's arc length (the one ``spline-cli info`` reports): the
sum of the full lengths of the segments before the sample, added exactly
(Shewchuk's partials), plus the length of its own segment from u = 0 to u.
The quadrature's tolerances depend on the set of segments measured together,
so lengths are measured in blocks of LENGTH_BLOCK segments fixed by the
curve, never by the output's chunks: the output does not depend on
--chunk-segments, and for curves of up to LENGTH_BLOCK segments s at the end is
exactly info's arc length (beyond, it agrees to about 1e-13).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator

import numpy as np

from spline_cli.common.fields import coordinate_index, value_fields
from spline_cli.model.curve import ARC_BLOCK
from spline_cli.model.lengths import LengthTable
from spline_cli.model.numerics import check_finite, curvature_from, exact_sum, norms

#: Segments whose lengths are measured together: the model's arc-length blocks.
LENGTH_BLOCK = ARC_BLOCK
#: Values handed to a writer at a time (a chunk of 4096 segments of x, y at N = 16).
WRITE_VALUES = 1 << 17


# ---------------------------------------------------------------- arc length


class ArcLengths:
    """s at samples taken in order, segment by segment (see the module docstring).

    samples_per_segment: N of the S*N+1 rule (``uniform``), or None for
    samples at any u (``at``).  One block of LENGTH_BLOCK segments is held
    at a time.
    """

    def __init__(self, curve_plan, samples_per_segment: int | None) -> None:
        self.plan = curve_plan
        self.n = samples_per_segment
        self.start = 0.0  # s at the start of the next block
        self.lengths: list[np.ndarray] = []  # every segment's length so far (8 bytes a segment)
        self.blocks: dict[int, tuple[np.ndarray, LengthTable]] = {}

    def _block(self, index: int) -> tuple[np.ndarray, LengthTable]:
        """(s at the start of every segment of block ``index`` and after its
        last (count + 1,), the block's length table)."""
        if index not in self.blocks:
            first = index * LENGTH_BLOCK
            stop = min(self.plan.segment_count, first + LENGTH_BLOCK)
            with np.errstate(all="ignore"):
                table = LengthTable(self.plan.piece(first, stop))
            lengths = table.lengths
            starts = self.start + np.concatenate([[0.0], np.cumsum(lengths)])
            self.lengths.append(lengths)
            if stop == self.plan.segment_count:  # the end: exactly the curve's arc length (as info)
                starts[-1] = exact_sum(np.concatenate(self.lengths))
            self.start = self.start + math.fsum(lengths.tolist())
            # blocks are measured in order, each once
            self.blocks = {index: (starts, table)}
        return self.blocks[index]

    def uniform(self, segment: np.ndarray, step: np.ndarray) -> np.ndarray:
        """s at u = step / N of each segment (sorted; step in 0..N)."""
        s = np.empty(segment.shape[0])
        block = segment // LENGTH_BLOCK
        for index in np.unique(block).tolist():  # each block once, in order
            rows = np.flatnonzero(block == index)
            starts, table = self._block(index)
            local, at = segment[rows] - index * LENGTH_BLOCK, step[rows]
            value = np.where(at == self.n, starts[local + 1], starts[local])
            inside = np.flatnonzero((at > 0) & (at < self.n))
            if inside.size:
                with np.errstate(all="ignore"):
                    value[inside] += table.partial(local[inside], at[inside] / self.n)
            s[rows] = value
        return s

    def at(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """s at any u of each segment (sorted)."""
        s = np.empty(segment.shape[0])
        block = segment // LENGTH_BLOCK
        for index in np.unique(block).tolist():
            rows = np.flatnonzero(block == index)
            starts, table = self._block(index)
            local, where = segment[rows] - index * LENGTH_BLOCK, u[rows]
            value = np.where(where >= 1.0, starts[local + 1], starts[local])
            inside = np.flatnonzero((where > 0.0) & (where < 1.0))
            if inside.size:
                with np.errstate(all="ignore"):
                    value[inside] += table.partial(local[inside], where[inside])
            s[rows] = value
        return s


# ---------------------------------------------------------------- columns


class FieldColumns:
    """Computes the value fields of blocks of samples of one curve plan, in order."""

    def __init__(self, curve_plan, fields: tuple[str, ...], samples_per_segment: int | None) -> None:
        self.plan = curve_plan
        self.fields = value_fields(fields)
        self.n = samples_per_segment
        self.offset = 0.0  # t at the start of the next segment (a running sum, as the whole curve's breaks)
        wanted = set(self.fields)
        orders = {where[0] for where in map(coordinate_index, self.fields) if where is not None and where[0]}
        if wanted & {"speed", "curvature"}:
            orders.add(1)
        if "curvature" in wanted:
            orders.add(2)
        self.orders = sorted(orders)
        self.lengths = ArcLengths(curve_plan, samples_per_segment) if "s" in wanted else None
        self.last_start = 0.0  # t at the start of the last segment measured

    def block(self, points: np.ndarray, segment: np.ndarray, u: np.ndarray, first: int, stop: int,
              step: np.ndarray | None = None) -> np.ndarray:
        """The value fields (rows, fields) of samples (points, segment, u)
        lying on segments first..stop-1; blocks must come in order.  step:
        j of u = j / N (the S*N+1 rule), else None."""
        with np.errstate(all="ignore"):
            piece = self.plan.piece(first, stop)
        intervals = piece.steps()
        if piece.absolute_breaks:  # knots at x: the breaks are t itself
            starts = np.asarray(piece.breaks, dtype=float)
        else:
            starts = np.cumsum(np.concatenate([[self.offset], intervals]))
        self.offset, self.last_start = float(starts[-1]), float(starts[-2])
        local = segment - first
        with np.errstate(all="ignore"):
            derivatives = {order: piece.derivative(local, u, order) for order in self.orders}
            t = np.where(u == 1.0, starts[local + 1], starts[local] + u * intervals[local])
        columns = []
        for name in self.fields:
            where = coordinate_index(name)
            if where is not None:
                order, axis = where
                columns.append(points[:, axis] if order == 0 else derivatives[order][:, axis])
            elif name == "segment":
                columns.append(segment.astype(float))
            elif name == "u":
                columns.append(u)
            elif name == "t":
                columns.append(t)
            elif name == "speed":
                columns.append(norms(derivatives[1]))
            elif name == "curvature":
                columns.append(curvature_from(derivatives[1], derivatives[2]))
            elif name == "s":
                columns.append(self.lengths.uniform(segment, step) if step is not None
                               else self.lengths.at(segment, u))
        values = np.stack(columns, axis=1) if columns else np.empty((len(u), 0))
        check_finite(values)
        return values


def in_rows(values: np.ndarray) -> Iterator[np.ndarray]:
    """A block of many columns as blocks of at most WRITE_VALUES values, so
    the writers' text stays as small as without --fields."""
    rows = max(1, WRITE_VALUES // max(1, values.shape[1]))
    for first in range(0, values.shape[0], rows):
        yield values[first : first + rows]


def field_blocks(curve_plan, fields: tuple[str, ...], samples_per_segment: int,
                 coordinates: Callable[[], Iterable[np.ndarray]]) -> Callable[[], Iterator[np.ndarray]]:
    """A factory of blocks (rows, value fields) for one curve sampled by the
    S*N+1 rule: ``coordinates`` is the factory of its coordinate blocks as
    written without --fields (chunks of whole segments, then the end point)."""

    def blocks() -> Iterator[np.ndarray]:
        columns = FieldColumns(curve_plan, fields, samples_per_segment)
        total = curve_plan.segment_count
        n = samples_per_segment
        done = 0  # samples so far
        for points in coordinates():
            if not points.shape[0]:
                continue
            if done == total * n:  # the end point: u = 1 of the last segment
                first, segment, step = total - 1, np.array([total - 1]), np.array([n])
                columns.offset = columns.last_start
                u = np.array([1.0])
            else:  # u = j / N (docs/reference.md section 4), as sampling.sample_blocks: whole segments or part of one
                index = done + np.arange(points.shape[0])
                segment, step = index // n, index % n
                first = int(segment[0])
                u = step / n
                done += points.shape[0]
            yield from in_rows(columns.block(points, segment, u, first, int(segment[-1]) + 1, step))
            if done % n and done < total * n:  # the next block goes on along the same segment
                columns.offset = columns.last_start

    return blocks


def streamed_field_blocks(curve_plan, fields: tuple[str, ...],
                          stream: Callable[[], Iterable[tuple[np.ndarray, np.ndarray, np.ndarray, int, int]]]
                          ) -> Callable[[], Iterator[np.ndarray]]:
    """A factory of blocks (rows, value fields) for samples that come in
    blocks (points, segment, u, first, stop) -- each on segments
    first..stop-1, the blocks in order and covering every segment, the end
    point (u = 1 of the last segment) last -- as --spacing and --tolerance
    write them."""

    def blocks() -> Iterator[np.ndarray]:
        columns = FieldColumns(curve_plan, fields, None)
        done = 0  # segments measured so far
        for points, segment, u, first, stop in stream():
            if first < done:  # the end point, on the last segment again: t from its start
                columns.offset = columns.last_start
            yield from in_rows(columns.block(points, segment, u, first, stop))
            done = stop

    return blocks
