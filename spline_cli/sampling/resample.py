"""Sampling beyond equal parameter steps (issue 6).

- ``by_spacing``: samples at equal arc-length steps D along the whole curve
  (a constant-speed animation path), from the start point to exactly the end
  point; every step is D to 1e-6 D except the last, which is what remains.
- ``by_tolerance``: adaptive sampling: per segment, as few points as the
  greedy choice of the longest next chord allows, such that every point of
  the curve lies within E of its chord (the polyline stays within E of the
  true curve, measured on the polynomial pieces).

Both work for every curve type through the curve protocol
(spline_cli.model.curve: ``arc_length``, ``locate_lengths``,
``evaluate_grid``, ``end_point``) and hold the samples of one curve.
"""

from __future__ import annotations

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.curve import Curve
from spline_cli.model.numerics import check_finite, norms, overflow

#: Accuracy of every step of --spacing, relative to D (the issue asks 1e-6).
SPACING_RTOL = 1e-9
#: Points at which a chord's distance to the curve is measured, and the
#: share of E kept as a margin for the maximum falling between them.
CHORD_PROBES = 65
CHORD_MARGIN = 1e-3
#: Search steps on the end of each chord, and when the search may stop: the
#: feasible end within this share of the chord's parameter length of the
#: infeasible one.
CHORD_BISECTIONS = 40
CHORD_SLACK = 1e-3
#: Segments whose chords are searched at a time (bounds the probes' memory).
CHORD_BLOCK = 2048


def _check_count(count: int, max_samples: int | None, what: str) -> None:
    if max_samples is not None and count > max_samples:
        raise DataError(f"{count:,} samples would be written ({what}); raise --max-samples to allow it")


def spacing_targets(total: float, spacing: float) -> np.ndarray:
    """Arc lengths 0, D, 2D, ... below the total; the end point follows.

    A remainder shorter than 1e-6 D is not a step of its own: the last
    regular sample is dropped and the final step is D plus that remainder.
    """
    count = max(1, int(np.ceil(total / spacing - 1e-6))) if total > 0.0 else 1
    return np.arange(count) * spacing


def by_spacing(curve: Curve, spacing: float, max_samples: int | None = None) -> np.ndarray:
    """Samples at equal arc-length steps ``spacing`` (D), then the end point: (m, dims)."""
    segment, u = spacing_parameters(curve, spacing, max_samples)
    with np.errstate(all="ignore"):
        points = curve.evaluate(segment, u)
    return np.concatenate([points, np.asarray(curve.end_point, dtype=float)[None, :]])


def spacing_parameters(curve: Curve, spacing: float,
                       max_samples: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Segment and u of the samples at arc lengths 0, D, 2D, ... (without
    the end point).

    Each target arc length s = jD is found on its segment k by Newton's
    method on L_k(u) - r = 0 (L_k: the length of segment k up to u, r the
    target minus the lengths of the segments before; L_k' = |P_k'(u)|),
    kept inside a bracket that bisection shrinks when Newton would leave it.
    """
    with np.errstate(all="ignore"):
        lengths = curve.arc_length().segments
    total = float(np.sum(lengths))
    if not np.isfinite(total):
        raise DataError("the curve's arc length is not finite (values too large)")
    count = int(np.ceil(total / spacing - 1e-6)) + 1 if total > 0.0 else 2
    _check_count(count, max_samples, f"arc length {total:.6g} in steps of {spacing:g}")
    return curve.locate_lengths(spacing_targets(total, spacing), lengths, spacing * SPACING_RTOL)


def by_tolerance(curve: Curve, tolerance: float, max_samples: int | None = None) -> np.ndarray:
    """Adaptive samples: every piece of the curve between consecutive
    samples within ``tolerance`` (E) of its chord: (m, dims)."""
    segment, u = tolerance_parameters(curve, tolerance, max_samples)
    with np.errstate(all="ignore"):
        points = curve.evaluate(segment, u)
    return np.concatenate([points, np.asarray(curve.end_point, dtype=float)[None, :]])


def tolerance_parameters(curve: Curve, tolerance: float,
                         max_samples: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Segment and u of the adaptive samples of ``by_tolerance`` (without
    the end point).

    Per segment, greedily: from the current u, the farthest end of a chord
    that still stays within E (bisection on the end; a chord over nothing
    is within E, so a valid one always exists), measured at CHORD_PROBES
    points with CHORD_MARGIN of E kept for the maximum between them.  Every
    segment's start is a sample; all segments advance together.
    """
    allowed = tolerance * (1.0 - CHORD_MARGIN)
    segments = curve.segment_count
    breaks: list[list[float]] = [[0.0] for _ in range(segments)]
    position = np.zeros(segments)
    active = np.arange(segments)
    written = segments + 1
    while active.size:
        start = position[active]
        ends = np.concatenate([
            _farthest_chords(curve, active[first : first + CHORD_BLOCK], start[first : first + CHORD_BLOCK], allowed)
            for first in range(0, active.size, CHORD_BLOCK)
        ])
        for segment, u in zip(active.tolist(), ends.tolist(), strict=True):
            if u < 1.0:
                breaks[segment].append(u)
        written += int(np.sum(ends < 1.0))
        _check_count(written, max_samples, f"--tolerance {tolerance:g}")
        position[active] = ends
        active = active[ends < 1.0]
    segment = np.concatenate([np.full(len(row), index) for index, row in enumerate(breaks)])
    u = np.concatenate([np.asarray(row) for row in breaks])
    return segment, u


def chord_deviation(curve: Curve, segment: np.ndarray, start: np.ndarray, end: np.ndarray,
                    probes: int = CHORD_PROBES) -> np.ndarray:
    """Largest distance from P_k(u), u in [start, end], to the chord
    P_k(start) P_k(end), measured at ``probes`` points: (len(segment),)."""
    fractions = np.linspace(0.0, 1.0, probes)
    u = start[:, None] + (end - start)[:, None] * fractions[None, :]
    with np.errstate(all="ignore"):
        values = curve.evaluate_grid(segment, u)
        first, last = values[:, :1], values[:, -1:]
        chord = last - first
        length2 = np.sum(chord * chord, axis=-1)
        along = np.sum((values - first) * chord, axis=-1) / np.where(length2 > 0.0, length2, 1.0)
        nearest = first + np.clip(along, 0.0, 1.0)[..., None] * chord
        return np.max(norms(values - nearest), axis=1)


def _farthest_chords(curve: Curve, segment: np.ndarray, start: np.ndarray, allowed: float) -> np.ndarray:
    """For each segment, the end u <= 1 of a chord from ``start`` within
    ``allowed``, as far as a bracketed search finds (to CHORD_SLACK).

    The search keeps a feasible end (good) and an infeasible one (bad); its
    next guess uses that a smooth piece's deviation grows like the square of
    the chord's parameter length, falling back to bisection; a chord over
    nothing is within E, so a feasible end always exists.
    """
    ones = np.ones_like(start)
    deviation = chord_deviation(curve, segment, start, ones)
    whole = deviation <= allowed
    good, bad = start.copy(), ones.copy()
    good[whole] = 1.0
    guess_from, guess_deviation = ones.copy(), deviation
    left = ~whole
    for _ in range(CHORD_BISECTIONS):
        if not left.any():
            break
        index = np.flatnonzero(left)
        low, high = good[index], bad[index]
        with np.errstate(all="ignore"):
            ratio = np.sqrt(allowed / guess_deviation[index]) * (1.0 - 0.5 * CHORD_SLACK)
            guess = start[index] + (guess_from[index] - start[index]) * ratio
        middle = np.where(np.isfinite(guess) & (guess > low) & (guess < high), guess, 0.5 * (low + high))
        deviation = chord_deviation(curve, segment[index], start[index], middle)
        fits = deviation <= allowed
        good[index[fits]] = middle[fits]
        bad[index[~fits]] = middle[~fits]
        guess_from[index], guess_deviation[index] = middle, deviation
        # Done when the feasible end is within CHORD_SLACK of the infeasible
        # one, or its deviation within 2 CHORD_SLACK of E (the step then is
        # within about CHORD_SLACK of the longest).
        span = bad[index] - start[index]
        close = fits & (deviation >= allowed * (1.0 - 2.0 * CHORD_SLACK))
        left[index] = ~close & ((bad[index] - good[index]) > CHORD_SLACK * span)
    # A chord must advance: at worst by the search's resolution.
    return np.where(good > start, good, np.minimum(1.0, 0.5 * (start + bad)))


def resample(curve_plan, spacing: float | None, tolerance: float | None,
             max_samples: int | None = None) -> np.ndarray | None:
    """The samples of a curve plan (curves.plan) by --spacing or --tolerance,
    or None when neither is asked for (the S*N+1 rule then applies)."""
    sampled = resample_with_parameters(curve_plan, spacing, tolerance, max_samples)
    return None if sampled is None else sampled[0]


def resample_with_parameters(curve_plan, spacing: float | None, tolerance: float | None,
                             max_samples: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """``resample``'s samples (m, dims) with the segment and u of each
    (m,), (m,): the last sample, the end point, at u = 1 of the last segment."""
    if spacing is None and tolerance is None:
        return None
    with np.errstate(all="ignore"):
        curve = curve_plan.build()
    if not curve.is_finite():
        raise overflow()
    if spacing is not None:
        segment, u = spacing_parameters(curve, spacing, max_samples)
    else:
        segment, u = tolerance_parameters(curve, tolerance, max_samples)
    with np.errstate(all="ignore"):
        points = curve.evaluate(segment, u)
    points = np.concatenate([points, np.asarray(curve.end_point, dtype=float)[None, :]])
    check_finite(points)
    return points, np.append(segment, curve.segment_count - 1), np.append(u, 1.0)
