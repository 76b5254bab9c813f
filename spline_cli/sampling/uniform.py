"""Sampling (docs/reference.md section 4): each segment at u = 0, 1/N, ...,
(N-1)/N, then the curve's very last point once, so S segments give S*N + 1
points.  A closed curve's last point is exactly its first."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from spline_cli.common import names
from spline_cli.common.errors import DataError
from spline_cli.model.curve import Curve
from spline_cli.model.numerics import check_finite

#: Segments evaluated and written at a time: small enough for flat memory,
#: large enough that numpy's per-call overhead vanishes.
CHUNK_SEGMENTS = names.CHUNK_SEGMENTS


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


def sample_blocks(plan: Any, samples_per_segment: int, chunk_segments: int = CHUNK_SEGMENTS) -> Iterator[np.ndarray]:
    """The same S * N + 1 samples as ``sample``, in consecutive blocks built
    from a curve plan (curves.plan) a chunk of segments at a time.  Every
    segment depends only on its own window of points, so the blocks are
    byte-identical to sampling the whole curve at once."""
    total = plan.segment_count
    for first in range(0, total, chunk_segments):
        with np.errstate(all="ignore"):
            block = plan.sample_chunk(first, min(total, first + chunk_segments), samples_per_segment)
        check_finite(block)
        yield block
    with np.errstate(all="ignore"):  # an overflow is reported by check_finite, never as a warning
        last = np.asarray(plan.end_point(), dtype=float)[None, :]
    check_finite(last)
    yield last
