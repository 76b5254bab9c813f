"""--spacing D: samples at equal arc-length steps D along the whole curve (a
constant-speed animation path), from the start point to exactly the end
point; every step is D to within SPACING_RTOL D, except the last, which is
what remains.

One pass over the curve plan, ARC_BLOCK segments at a time: each block's
segment lengths (spline_cli.model.lengths) continue the running sum from the
blocks before, the targets jD that fall in the block are located on their
segments (the inverse arc length) and written, and the block is dropped:
memory stays flat and the output does not depend on the chunking.  The
sample count is checked before anything is written, against an upper bound
of the arc length (the cubic pieces' Bézier control polygons) or, when that
bound is over --max-samples, against the exact length.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.curve import ARC_BLOCK, Curve
from spline_cli.model.lengths import LengthTable
from spline_cli.model.numerics import check_finite, norms, overflow
from spline_cli.sampling.uniform import check_sample_count

#: Accuracy of every step, relative to D (the README promises 1e-6).
SPACING_RTOL = 1e-9
#: A remainder shorter than this share of D is not a step of its own.
REMAINDER = 1e-6


def target_count(total: float, spacing: float) -> int:
    """How many samples come before the end point: arc lengths 0, D, 2D, ...
    below the total; a remainder shorter than REMAINDER D is not a step of
    its own (the last regular sample is dropped, the final step is D plus it).
    A count of 2^53 or more (--max-samples allows at most 10^15) is refused
    here, so that no float too large for an int is converted."""
    if not total > 0.0:
        return 1
    steps = total / spacing - REMAINDER
    if not steps < 2.0**53:  # inf too: total / spacing overflows for a tiny D
        amount = f"about {steps:.3g}" if math.isfinite(steps) else "more than 1e308"
        raise DataError(f"{amount} samples would be written (arc length {total:.6g} in steps of {spacing:g}),"
                        " more than any --max-samples allows: choose a larger --spacing")
    return max(1, int(np.ceil(steps)))


def _blocks(plan: Any) -> Iterator[tuple[int, int, Any]]:
    total = plan.segment_count
    for first in range(0, total, ARC_BLOCK):
        stop = min(total, first + ARC_BLOCK)
        with np.errstate(all="ignore"):
            piece = plan.piece(first, stop)
        if not piece.is_finite():
            raise overflow()
        yield first, stop, piece


def length_bound(plan: Any) -> float | None:
    """An upper bound of the curve's arc length: the lengths of the Bézier
    control polygons of its cubic pieces (None if the curve is not piecewise cubic)."""
    bound = 0.0
    for _, _, piece in _blocks(plan):
        if not piece.piecewise_cubic:
            return None
        with np.errstate(all="ignore"):
            control = np.concatenate([piece.coeffs[:, None, 3], piece.bezier_controls()], axis=1)  # (S, 4, D)
            bound += math.fsum(norms(np.diff(control, axis=1)).ravel().tolist())
    return bound


def exact_length(plan: Any) -> float:
    return math.fsum(length for _, _, piece in _blocks(plan) for length in LengthTable(piece).lengths.tolist())


@dataclass
class SpacingSampling:
    """One curve's --spacing samples: ``blocks`` gives a fresh iterator over
    (points (rows, dims), segment (rows,), u (rows,), first, stop) in order,
    each block's samples lying on segments first..stop-1, the end point last."""

    blocks: Callable[[], Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, int, int]]]


def spacing_sampling(plan: Any, spacing: float, max_samples: int | None) -> SpacingSampling:
    """Check the sample count now (before any output), sample while written."""
    bound = length_bound(plan)
    if bound is None or not np.isfinite(bound) or target_count(bound, spacing) + 1 > (max_samples or math.inf):
        total = exact_length(plan)
        if not np.isfinite(total):
            raise DataError("the curve's arc length is not finite (values too large)")
        check_sample_count(target_count(total, spacing) + 1, max_samples,
                           f"arc length {total:.6g} in steps of {spacing:g}")
    return SpacingSampling(lambda: spacing_blocks(plan, spacing))


class _Built:
    """A built curve seen as a plan: its segments as pieces."""

    def __init__(self, curve: Curve) -> None:
        self.curve, self.segment_count = curve, curve.segment_count

    def piece(self, first: int, stop: int) -> Curve:
        return self.curve.segments(first, stop)

    def end_point(self) -> np.ndarray:
        return np.asarray(self.curve.end_point, dtype=float)


def spacing_parameters(curve: Curve, spacing: float, max_samples: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Segment and u of the samples of a built curve at arc lengths 0, D,
    2D, ... (without the end point): the samples of ``spacing_blocks``."""
    source = _Built(curve)
    spacing_sampling(source, spacing, max_samples)
    parts = list(spacing_blocks(source, spacing))[:-1]
    return np.concatenate([part[1] for part in parts]), np.concatenate([part[2] for part in parts])


def by_spacing(curve: Curve, spacing: float, max_samples: int | None = None) -> np.ndarray:
    """The samples of a built curve at equal arc-length steps D, then its end point: (m, dims)."""
    source = _Built(curve)
    spacing_sampling(source, spacing, max_samples)
    return np.concatenate([part[0] for part in spacing_blocks(source, spacing)])


def spacing_blocks(plan: Any, spacing: float) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, int, int]]:
    """The samples, a block of ARC_BLOCK segments at a time (see SpacingSampling)."""
    segments = plan.segment_count
    start, index = 0.0, 0  # the arc length where the block starts; the next target's number
    accuracy = spacing * SPACING_RTOL
    for first, stop, piece in _blocks(plan):
        table = LengthTable(piece)
        starts = np.cumsum(np.concatenate([[start], table.lengths]))  # continuing the running sum
        end = float(starts[-1])
        if not np.isfinite(end):
            raise DataError("the curve's arc length is not finite (values too large)")
        if stop == segments:
            last = target_count(end, spacing)
        else:  # the targets below the block's end: jD < end
            last = max(index, int(math.ceil(end / spacing)))
            while last > index and (last - 1) * spacing >= end:
                last -= 1
            while last * spacing < end:
                last += 1
        targets = np.arange(index, last) * spacing
        local = np.clip(np.searchsorted(starts, targets, side="right") - 1, 0, stop - first - 1)
        with np.errstate(all="ignore"):
            u = table.locate(local, targets - starts[local], accuracy)
            points = piece.evaluate(local, u)
        check_finite(points)
        yield points, first + local, u, first, stop
        start, index = end, last
    with np.errstate(all="ignore"):
        end_point = np.asarray(plan.end_point(), dtype=float)[None, :]
    check_finite(end_point)
    yield end_point, np.array([segments - 1]), np.ones(1), segments - 1, segments
