"""Geometry for SVG drawings beyond the sampled polyline (issues 6 and 7):
exact cubic Bézier segments, joints, tangents and the curvature comb.

Everything here is computed from a curve plan (curves.plan): ``piece(first,
stop)`` gives the PiecewiseCubic of a range of segments, so a curve of any
length is handled a chunk of segments at a time, like the samples.  The
direct approach (PolynomialPlan) has no pieces; where it can be served, it is
evaluated through its own ``evaluate_at`` (global parameter t = span + u).

Arrays are (rows, dims); the writer draws their x, y projection.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from spline_cli.model.numerics import check_finite, curvature_from, norms
from spline_cli.sampling.uniform import CHUNK_SEGMENTS, sample_ranges

#: The longest curvature tooth, as a fraction of the drawing's extent.
COMB_FRACTION = 0.15


def has_pieces(plan: Any) -> bool:
    """Whether the plan's curve is piecewise cubic (every type but ``polynomial``)."""
    return plan is not None and plan.piecewise_cubic


# ------------------------------------------------------------- Bézier


def bezier_start(plan: Any) -> np.ndarray:
    """P0 of the first segment: (1, dims)."""
    with np.errstate(all="ignore"):
        start = plan.piece(0, 1).coeffs[:1, 3].copy()
    check_finite(start)
    return start


def bezier_blocks(plan: Any, chunk_segments: int = CHUNK_SEGMENTS) -> Iterator[np.ndarray]:
    """The control points P1, P2, P3 of every segment, three rows a segment
    (PiecewiseCubic.bezier_controls, a chunk of segments at a time; the
    last P3 of a chunk is where the next chunk starts, so the blocks do not
    depend on chunk_segments)."""
    total = plan.segment_count
    for first in range(0, total, chunk_segments):
        with np.errstate(all="ignore"):
            control = plan.piece(first, min(total, first + chunk_segments)).bezier_controls()
        rows = control.reshape(-1, control.shape[2])
        check_finite(rows)
        yield rows


# ------------------------------------------------------------- derivatives


def _derivatives(plan: Any, first: int, stop: int, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position and first and second derivatives with respect to u, at every
    local parameter in u of segments first..stop-1: three (k * len(u), dims)
    arrays, segment-major."""
    segments = np.repeat(np.arange(stop - first), u.shape[0])
    local = np.tile(u, stop - first)
    with np.errstate(all="ignore"):
        piece = plan.piece(first, stop)
        return tuple(piece.evaluate(segments, local, order) for order in range(3))


def _joint_parameters(plan: Any, chunk_segments: int) -> Iterator[tuple[int, int, np.ndarray]]:
    """(first, stop, u) ranges covering every joint: u = 0 of each segment,
    then u = 1 of the last (except for a closed curve, where that is the
    first joint again)."""
    total = plan.segment_count
    for first in range(0, total, chunk_segments):
        yield first, min(total, first + chunk_segments), np.zeros(1)
    if not plan.closed:
        yield total - 1, total, np.ones(1)


def joints(plan: Any, chunk_segments: int = CHUNK_SEGMENTS) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """The joints (segment boundaries, the curve's ends included) and the
    tangent there: blocks of (positions, tangents), both (rows, dims).

    The tangent is the derivative with respect to the segment's own u at its
    start (the last joint: the last segment's at u = 1) -- for hermite the
    input tangent D_k, for cardinal s (p_{k+1} - p_{k-1}), for catmull-rom
    the Barry-Goldman tangent of the segment's Hermite form.  At a joint where
    the curve is C1 in u this is the tangent of both segments.
    """
    for first, stop, u in _joint_parameters(plan, chunk_segments):
        position, tangent, _ = _derivatives(plan, first, stop, u)  # at u = 0 Horner gives d exactly
        check_finite(position)
        check_finite(tangent)
        yield position, tangent


# ------------------------------------------------------------- curvature


def _comb_parameters(samples_per_segment: int) -> np.ndarray:
    """u = 0, 1/N, ..., (N-1)/N and also 1: at each joint both segments get a
    tooth on the same base point, so a jump in curvature (a C1 joint) shows."""
    return np.arange(samples_per_segment + 1) / samples_per_segment


def _comb_chunks(plan: Any, samples_per_segment: int, chunk_segments: int):
    """(position, velocity, signed curvature) at the comb's samples, at most
    CHUNK_SAMPLES of them at a time (part of one segment for a huge -n)."""
    u = _comb_parameters(samples_per_segment)
    for first, stop, start, end in sample_ranges(plan.segment_count, u.shape[0], chunk_segments):
        position, velocity, acceleration = _derivatives(plan, first, stop, u[start:end])
        # the drawing's curvature: of the x, y projection, signed (the model's formula)
        yield position, velocity, curvature_from(velocity[:, :2], acceleration[:, :2])


def largest_curvature(plan: Any, samples_per_segment: int, chunk_segments: int = CHUNK_SEGMENTS) -> float:
    """max |kappa| over the comb's samples (the first of the comb's two passes)."""
    largest = 0.0
    for _, _, kappa in _comb_chunks(plan, samples_per_segment, chunk_segments):
        if kappa.shape[0]:
            largest = max(largest, float(np.max(np.abs(kappa))))
    return largest


def comb_scale(largest: float, extent: float) -> float:
    """Tooth length per unit of curvature: the longest tooth is
    COMB_FRACTION of the drawing's extent (0 for a straight curve)."""
    if largest <= 0.0 or not np.isfinite(largest):
        return 0.0
    return COMB_FRACTION * extent / largest


def comb_blocks(
    plan: Any, samples_per_segment: int, scale: float, chunk_segments: int = CHUNK_SEGMENTS
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """The curvature comb: blocks of (teeth, tips), both (rows, 2).

    A tooth stands on the curve at each sample, along the normal, of length
    scale * |kappa|, on the convex side (away from the centre of curvature,
    as CAD programs draw it).  ``teeth`` runs base, tip, base for each sample
    (one polyline draws them all, its other strokes lying on the curve);
    ``tips`` joins the tips.
    """
    for position, velocity, kappa in _comb_chunks(plan, samples_per_segment, chunk_segments):
        base = position[:, :2]
        with np.errstate(all="ignore"):
            speed = norms(velocity[:, :2])  # + x / sqrt only (np.hypot is the C library's)
            safe = np.where(speed > 0.0, speed, 1.0)
            # the left unit normal (-y', x') points to the centre where kappa > 0
            normal = np.stack([-velocity[:, 1], velocity[:, 0]], axis=1) / safe[:, None]
            tips = base - (scale * kappa)[:, None] * normal
        check_finite(tips)
        teeth = np.stack([base, tips, base], axis=1).reshape(-1, 2)
        yield teeth, tips
