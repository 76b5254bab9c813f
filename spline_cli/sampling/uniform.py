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

from collections.abc import Iterator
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
    total = plan.segment_count
    for first, stop, start, end in sample_ranges(total, samples_per_segment, chunk_segments, chunk_samples):
        with np.errstate(all="ignore"):
            if start == 0 and end == samples_per_segment:
                block = plan.sample_chunk(first, stop, samples_per_segment)
            else:
                block = piece_samples(plan.piece(first, stop), start, end, samples_per_segment)
        check_finite(block)
        yield block
    with np.errstate(all="ignore"):  # an overflow is reported by check_finite, never as a warning
        last = np.asarray(plan.end_point(), dtype=float)[None, :]
    check_finite(last)
    yield last
