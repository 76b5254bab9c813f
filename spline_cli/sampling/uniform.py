"""Sampling (docs/reference.md section 4): each segment at u = 0, 1/N, ...,
(N-1)/N, then the curve's very last point once, so S segments give S*N + 1
points.  A closed curve's last point is exactly its first.

Samples are produced in blocks of at most CHUNK_SAMPLES rows, whatever N:
a block is a run of whole segments, or, where one segment alone has more
samples than that (a huge -n), a run of the steps u = j / N of one
segment.  Every sample is the same arithmetic wherever the block starts,
so the output is byte-identical for any chunking.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from spline_cli.common import names
from spline_cli.common.errors import DataError
from spline_cli.model.curve import Curve
from spline_cli.model.numerics import check_finite

#: At most this many segments are built and evaluated at a time (--chunk-segments).
CHUNK_SEGMENTS = names.CHUNK_SEGMENTS
#: At most this many samples are evaluated and written at a time: flat memory
#: for any -n (4096 segments of the default 16 samples).
CHUNK_SAMPLES = CHUNK_SEGMENTS * 16


def check_sample_count(count: int, max_samples: int | None, what: str) -> None:
    """More samples than --max-samples is a data error, said before anything is written."""
    if max_samples is not None and count > max_samples:
        raise DataError(f"{count:,} samples would be written ({what}); raise --max-samples to allow it")


def sample_count(curve: Curve, samples_per_segment: int) -> int:
    return curve.segment_count * samples_per_segment + 1


def sample(curve: Curve, samples_per_segment: int) -> np.ndarray:
    """The sampled curve: shape (S * N + 1, dims)."""
    with np.errstate(all="ignore"):
        body = curve.sample_uniform(samples_per_segment)
    points = np.concatenate([body, np.asarray(curve.end_point, dtype=float)[None, :]])
    check_finite(points)
    return points


def sample_ranges(segment_count: int, steps_per_segment: int, chunk_segments: int = CHUNK_SEGMENTS,
                  chunk_samples: int = CHUNK_SAMPLES) -> Iterator[tuple[int, int, int, int]]:
    """How to cover ``segment_count`` segments of ``steps_per_segment``
    samples each in blocks of at most ``chunk_samples`` samples and
    ``chunk_segments`` segments: (first, stop, start, end) = the steps
    start..end-1 of segments first..stop-1.  Either whole segments (start 0,
    end steps_per_segment) or, for a segment with more steps than a block
    holds, part of one segment (stop = first + 1)."""
    per_block = max(1, min(chunk_segments, chunk_samples // max(1, steps_per_segment)))
    whole = steps_per_segment <= chunk_samples
    for first in range(0, segment_count, per_block):
        if whole:
            yield first, min(segment_count, first + per_block), 0, steps_per_segment
            continue
        for start in range(0, steps_per_segment, chunk_samples):
            yield first, first + 1, start, min(steps_per_segment, start + chunk_samples)


def piece_samples(piece: Any, start: int, end: int, samples_per_segment: int) -> np.ndarray:
    """Samples of a piece (segments first..stop-1 of a plan, ``plan.piece``)
    for one range of sample_ranges: all its segments at u = j / N, or the steps
    start..end-1 of its one segment.  Shape (rows, dims)."""
    if start == 0 and end == samples_per_segment:
        return piece.sample_uniform(samples_per_segment)
    u = np.arange(start, end) / samples_per_segment  # the same u as sample_uniform's np.arange(N) / N
    return piece.evaluate(np.zeros(end - start, dtype=np.int64), u)


def piece_blocks(piece: Any, samples_per_segment: int, chunk_samples: int = CHUNK_SAMPLES) -> Iterator[np.ndarray]:
    """The samples of every segment of a piece (a curve, without its end
    point) in blocks of at most ``chunk_samples`` rows: the rows of
    ``piece.sample_uniform(samples_per_segment)``, byte for byte."""
    total = piece.segment_count
    for first, stop, start, end in sample_ranges(total, samples_per_segment, max(1, total), chunk_samples):
        if start == 0 and end == samples_per_segment:
            yield piece.segments(first, stop).sample_uniform(samples_per_segment)
        else:
            yield piece.evaluate(np.full(end - start, first), np.arange(start, end) / samples_per_segment)


def sample_blocks(plan: Any, samples_per_segment: int, chunk_segments: int = CHUNK_SEGMENTS,
                  chunk_samples: int = CHUNK_SAMPLES) -> Iterator[np.ndarray]:
    """The same S * N + 1 samples as ``sample``, in consecutive blocks of at
    most ``chunk_samples`` rows, built from a curve plan (curves.plan) at
    most ``chunk_segments`` segments at a time (the last block: the end
    point).  Every segment depends only on its own window of points, so the
    blocks are byte-identical to sampling the whole curve at once."""
    count, block = indexed_blocks(plan, samples_per_segment, chunk_segments, chunk_samples)
    for index in range(count):
        yield block(index)


def indexed_blocks(plan: Any, samples_per_segment: int, chunk_segments: int = CHUNK_SEGMENTS,
                   chunk_samples: int = CHUNK_SAMPLES) -> tuple[int, Callable[[int], np.ndarray]]:
    """The blocks of ``sample_blocks`` in any order: (their count, the
    function that makes block k), each checked as finite.  Block k is the
    same arithmetic wherever it is made, so processes can make them apart
    (pipeline.parallel) and the bytes do not change."""
    ranges = list(sample_ranges(plan.segment_count, samples_per_segment, chunk_segments, chunk_samples))

    def block(index: int) -> np.ndarray:
        if index == len(ranges):
            with np.errstate(all="ignore"):  # an overflow is reported by check_finite, never as a warning
                made = np.asarray(plan.end_point(), dtype=float)[None, :]
        else:
            first, stop, start, end = ranges[index]
            with np.errstate(all="ignore"):
                if start == 0 and end == samples_per_segment:
                    made = plan.sample_chunk(first, stop, samples_per_segment)
                else:
                    made = piece_samples(plan.piece(first, stop), start, end, samples_per_segment)
        check_finite(made)
        return made

    return len(ranges) + 1, block


def indexed_hulls(plan: Any, samples_per_segment: int, chunk_segments: int = CHUNK_SEGMENTS,
                  chunk_samples: int = CHUNK_SAMPLES) -> tuple[int, Callable[[int], np.ndarray]] | None:
    """Bounds of the blocks of ``indexed_blocks`` (the same count and order)
    without making their samples: (their count, the function that gives
    block k's (1, 2, dims) [[low, high]], which hold every sample of the
    block; stacked along the first axis, as pipeline.parallel returns a
    job's results), from the plan's windows of points alone
    (LocalPlan.window_bounds).  None for a plan that cannot say (a type
    whose segments are not one matrix of its points)."""
    if not getattr(plan, "bounded_by_windows", False):
        return None
    ranges = list(sample_ranges(plan.segment_count, samples_per_segment, chunk_segments, chunk_samples))

    def hull(index: int) -> np.ndarray:
        if index == len(ranges):  # the end point alone: its block is this point
            with np.errstate(all="ignore"):
                end = np.asarray(plan.end_point(), dtype=float)
            if np.isfinite(end).all():
                return np.stack([end, end])[None]
            return np.stack([np.full(end.shape, -np.inf), np.full(end.shape, np.inf)])[None]
        first, stop, _, _ = ranges[index]
        return plan.window_bounds(first, stop)[None]

    return len(ranges) + 1, hull


# ---------------------------------------------------------------- many small curves at once

#: A curve of at most this many segments may be sampled with others of its kind (sample_together).
SMALL_SEGMENTS = 256


def can_sample_together(plan: Any) -> bool:
    """Whether a plan is a small local one (curves.base.LocalPlan), whose
    segments sample_together can build along with others of its kind."""
    return getattr(plan, "padding", None) is not None and 0 < plan.segment_count <= SMALL_SEGMENTS


def sample_together(plans: list[Any], samples_per_segment: int) -> list[np.ndarray] | None:
    """The S*N+1 samples of each of many small curves of one kind (plans
    from the same curve type, options and N, all with or all without
    tangents), byte for byte what sample_blocks gives for each alone, or
    None if any coefficient or sample is not finite (then each is sampled
    alone, so that the error names its curve, and a linear step whose slope
    overflows is evaluated from its own curve's ends: checked once for the
    run, not per curve).

    Each plan pads its own points (its end policy); the padded rows of all
    of them are put end to end and the type's segment function runs once
    over them: every segment depends only on its own window of rows, so the
    windows that straddle two curves are simply dropped.  The end points
    are built the same way, from each curve's last rows (LocalPlan.end_point).
    Per curve this costs a padding and a few slices instead of a dozen
    numpy calls on tiny arrays.
    """
    from spline_cli.model.cubic import PiecewiseCubic

    first = plans[0]
    width, n = first.width, samples_per_segment
    counts = np.array([plan.segment_count for plan in plans])
    rows = [plan.padding.rows(plan.points, 0, plan.segment_count + width - 1) for plan in plans]
    tangents = None
    if first.tangents is not None:
        tangents = np.concatenate([plan.padding.rows(plan.tangents, 0, plan.segment_count + width - 1)
                                   for plan in plans])
    starts = np.cumsum([0] + [len(block) for block in rows[:-1]])
    with np.errstate(all="ignore"):
        coeffs, _ = first.segments(np.concatenate(rows), tangents)
        ends = np.repeat(counts.cumsum() - counts, counts)
        coeffs = coeffs[np.repeat(starts, counts) + (np.arange(counts.sum()) - ends)]  # each curve's own windows
        if not np.isfinite(coeffs).all():  # a linear step near the top of double range: its curve alone knows its end
            return None
        body = PiecewiseCubic(coeffs, np.arange(coeffs.shape[0] + 1.0), coeffs[-1, 3]).sample_uniform(n)
        last = _end_points(first, plans, rows, counts)
    if not (np.isfinite(body).all() and np.isfinite(last).all()):
        return None
    samples = []
    done = 0
    for index, count in enumerate(counts.tolist()):
        curve = body[done * n : (done + count) * n]
        end = curve[:1] if plans[index].closed else last[index : index + 1]  # a loop ends exactly on its start
        samples.append(np.concatenate([curve, end]))
        done += count
    return samples


def _end_points(first: Any, plans: list[Any], rows: list[np.ndarray], counts: np.ndarray) -> np.ndarray:
    """P_{S-1}(1) of each open curve (rows of closed ones are unused): for
    two-point windows the padded row S, for four-point windows the constant
    term of one more window, its missing fourth row a copy of the third (it
    has weight 0), as LocalPlan.end_point."""
    if first.width == 2:
        return np.stack([block[count] for block, count in zip(rows, counts.tolist(), strict=True)])
    tails = np.stack([block[count : count + 3] for block, count in zip(rows, counts.tolist(), strict=True)])
    tails = np.concatenate([tails, tails[:, -1:]], axis=1)  # (curves, 4, dims)
    coeffs, _ = first.segments(tails.reshape(-1, tails.shape[2]), None)
    return coeffs[::4, 3]


class SampledTogether:
    """Small curves of one kind (see sample_together), checked together
    when made and sampled together again when the first of them is written;
    the samples of the group are dropped once its last curve has had them,
    so only one group's samples are held at a time."""

    def __init__(self, plans: list[Any], samples_per_segment: int) -> None:
        self.plans, self.samples_per_segment = plans, samples_per_segment
        self._samples: list[np.ndarray] | None = None

    def check(self) -> bool:
        """Whether every sample of every curve is finite."""
        return sample_together(self.plans, self.samples_per_segment) is not None

    def samples(self, index: int) -> np.ndarray:
        """The S*N+1 samples of curve ``index`` of the group."""
        if self._samples is None:
            self._samples = sample_together(self.plans, self.samples_per_segment)
            if self._samples is None:  # pragma: no cover - check() said they are finite
                raise RuntimeError("samples checked as finite are not")
        samples = self._samples[index]
        if index == len(self.plans) - 1:
            self._samples = None
        return samples

    def chunks(self, index: int):
        """A factory of curve ``index``'s blocks (SampledCurve.chunks)."""
        return lambda: iter((self.samples(index),))


# ---------------------------------------------------------------- many small curves held as arrays


def padded_rows(padding: Any, points: np.ndarray, starts: np.ndarray, segments: np.ndarray,
                width: int) -> np.ndarray:
    """Rows 0 .. S_c + width - 2 of the padded list of every curve c, end to
    end: what ``padding.rows(points_c, 0, S_c + width - 1)`` gives each
    curve alone (curves.base.Padding, not over x), for curves whose points
    are ``points[starts[c]:starts[c + 1]]``.  Shape (sum(S_c + width - 1), dims)."""
    counts = np.diff(starts)
    lengths = segments + width - 1
    curve = np.repeat(np.arange(counts.shape[0]), lengths)
    index = np.arange(int(lengths.sum())) - np.repeat(np.cumsum(lengths) - lengths, lengths) - padding.before
    n = counts[curve]
    if padding.mode == "loop":
        local = np.mod(index, n)
    elif padding.mode == "mirror":  # p_-1 = p_1, p_n = p_n-2
        local = np.where(index < 0, -index, np.where(index >= n, 2 * (n - 1) - index, index))
    else:
        local = np.clip(index, 0, n - 1)
    rows = points[starts[curve] + local]
    if padding.mode == "reflect":
        from spline_cli.curves.base import reflect_phantom

        outside = np.flatnonzero((index < 0) | (index >= n))
        inner = np.where(index[outside] < 0, 1, n[outside] - 2)
        rows[outside] = reflect_phantom(rows[outside], points[starts[curve[outside]] + inner])
    return rows


def sample_arrays(first: Any, points: np.ndarray, tangents: np.ndarray | None, starts: np.ndarray,
                  segments: np.ndarray, samples_per_segment: int) -> np.ndarray | None:
    """The S_c * N + 1 samples of every curve c end to end (points and
    tangents as in padded_rows; ``first``: the LocalPlan of one of them,
    whose padding, window width and segment function they all share), byte
    for byte what sample_blocks gives each curve alone; None if a sample is
    not finite (each is then sampled alone, so that the error names it).
    The same arithmetic as sample_together, from arrays instead of plans:
    no Python object per curve."""
    from spline_cli.model.cubic import PiecewiseCubic

    width, n = first.width, samples_per_segment
    padding = first.padding
    curves = segments.shape[0]
    lengths = segments + width - 1
    row_starts = np.cumsum(lengths) - lengths
    with np.errstate(all="ignore"):
        rows = padded_rows(padding, points, starts, segments, width)
        tangent_rows = None if tangents is None else padded_rows(padding, tangents, starts, segments, width)
        coeffs, _ = first.segments(rows, tangent_rows)
        done = np.cumsum(segments) - segments
        coeffs = coeffs[np.repeat(row_starts, segments) + (np.arange(int(segments.sum())) - np.repeat(done, segments))]
        if not np.isfinite(coeffs).all():  # a linear step near the top of double range: its curve alone knows its end
            return None
        body = PiecewiseCubic(coeffs, np.arange(coeffs.shape[0] + 1.0), coeffs[-1, 3]).sample_uniform(n)
        if first.closed:  # a loop ends exactly on its first sample
            last = body[done * n]
        elif width == 2:
            last = rows[row_starts + segments]
        else:  # the constant term of one more window, its fourth row a copy of the third (weight 0)
            tails = rows[(row_starts + segments)[:, None] + np.array([0, 1, 2, 2])]
            last = first.segments(tails.reshape(-1, tails.shape[2]), None)[0][::4, 3]
    if not (np.isfinite(body).all() and np.isfinite(last).all()):
        return None
    totals = segments * n + 1
    out_starts = np.cumsum(totals) - totals
    out = np.empty((int(totals.sum()), points.shape[1]))
    body_curve = np.repeat(np.arange(curves), segments * n)
    out[out_starts[body_curve] + np.arange(body.shape[0]) - np.repeat(done * n, segments * n)] = body
    out[out_starts + totals - 1] = last
    return out
