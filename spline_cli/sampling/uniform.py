"""Sampling (docs/reference.md section 4): each segment at u = 0, 1/N, ..., (N-1)/N, then
the curve's very last point once, so S segments give S*N + 1 points."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.barycentric import BarycentricPolynomial
from spline_cli.model.cubic import PiecewiseCubic

Piecewise = PiecewiseCubic | BarycentricPolynomial


def sample_count(curve: Piecewise, samples_per_segment: int) -> int:
    return curve.segment_count * samples_per_segment + 1


def sample(curve: Piecewise, samples_per_segment: int) -> np.ndarray:
    """The sampled curve: shape (S * N + 1, dims).  A closed curve ends on
    exactly its first sample."""
    with np.errstate(all="ignore"):
        body = curve.sample_uniform(samples_per_segment)
    last = body[:1] if curve.closed else curve.end_point[None, :]
    points = np.concatenate([body, last])
    check_finite(points)
    return points


def check_finite(values: np.ndarray) -> None:
    """A value that cannot be represented is a data error, never inf in the output."""
    if not np.isfinite(values).all():
        raise DataError("the curve leaves the range of double precision numbers (values too large)")


#: Segments evaluated and written at a time: small enough for flat memory,
#: large enough that numpy's per-call overhead vanishes.
CHUNK_SEGMENTS = 4096


def sample_blocks(plan, samples_per_segment: int, chunk_segments: int = CHUNK_SEGMENTS) -> Iterator[np.ndarray]:
    """The same S * N + 1 samples as ``sample``, in consecutive blocks built
    from a curve plan (curves.plan) a chunk of segments at a time.  Every
    segment depends only on its own window of points, so the blocks are
    byte-identical to sampling the whole curve at once."""
    total = plan.segment_count
    first_row = None
    for first in range(0, total, chunk_segments):
        with np.errstate(all="ignore"):
            block = plan.sample_chunk(first, min(total, first + chunk_segments), samples_per_segment)
        check_finite(block)
        if first_row is None:
            first_row = block[:1]
        yield block
    with np.errstate(all="ignore"):  # an overflow is reported by check_finite, never as a warning
        last = first_row if plan.closed else np.asarray(plan.end_point(), dtype=float)[None, :]
    check_finite(last)
    yield last
