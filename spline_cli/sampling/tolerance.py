"""Adaptive sampling, ``convert --tolerance E`` (docs/reference.md section 10).

Per segment, as few points as the greedy choice of the longest next chord
allows, such that every point of the curve lies within E of its chord (the
polyline stays within E of the true curve, measured on the polynomial pieces).

The rule (``chord_deviation`` and ``_farthest_chords`` state it for a set of
segments at once): every segment's start is a sample; from each sample, the
deviation of the chord to the segment's end is measured at CHORD_PROBES
points; if it exceeds E less CHORD_MARGIN, a bracketed search on the chord's
end (guesses from the square law of a smooth piece's deviation, bisection as
the fallback, at most CHORD_BISECTIONS steps, stopping within CHORD_SLACK)
finds the next sample.

Every segment's samples depend on that segment alone, so ``tolerance_blocks``
runs the same search, decision for decision, on a pool of POOL_ROWS segments
taken a chunk at a time from the curve plan, and streams the samples out in
segment order: the output does not depend on the chunks.  The pool evaluates
the deviations of 2-D piecewise cubics by ``_cubic_deviations``: the same
operations on the probes that can hold the largest distance, with a proof
that no other probe can (else the row falls back to all 65 probes), so every
deviation has the same bits as ``chord_deviation``'s.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.cubic import PiecewiseCubic
from spline_cli.model.curve import Curve
from spline_cli.model.numerics import check_finite, norms, overflow
from spline_cli.sampling.uniform import CHUNK_SEGMENTS, check_sample_count

#: Points at which a chord's distance to the curve is measured, and the
#: share of E kept as a margin for the maximum falling between them.
CHORD_PROBES = 65
CHORD_MARGIN = 1e-3
#: Search steps on the end of each chord, and when the search may stop: the
#: feasible end within this share of the chord's parameter length of the
#: infeasible one.
CHORD_BISECTIONS = 40
CHORD_SLACK = 1e-3
#: Rows whose 65 probes are evaluated at a time (bounds the probes' memory;
#: small enough for the cache).
CHORD_BLOCK = 256
#: Segments searched side by side (a pool refilled from the plan as
#: segments finish): enough to amortize numpy's per-call cost, small enough
#: for the cache and flat memory.
POOL_ROWS = 16384
#: Segments per chunk of the plan when the sample count is estimated.
ESTIMATE_BLOCK = 1 << 14
#: Of the estimated chords per segment, sqrt(d / E) with d the distance of
#: the segment at u = 1/4, 1/2, 3/4 from its chord, the share counted, so
#: that the estimate stays below the count the search finds (a cusp needs
#: about 0.6 of sqrt(d / E); on random walks the count is 2 to 3 times the
#: estimate) and only a tolerance that is surely too fine is refused.
ESTIMATE_SHARE = 0.5

_FRACTIONS = np.linspace(0.0, 1.0, CHORD_PROBES)
_LAST = CHORD_PROBES - 1
#: Bound on the rounding errors of one probe's distance, in units of the
#: sum of the magnitudes of the segment's coefficients (generous: the
#: operations' own bound is below 64 eps).
_ROUNDING = 1024.0 * np.finfo(float).eps


# ---------------------------------------------------------------- the whole curve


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
    segment's start is a sample.
    """
    source = _CurveSource(curve)
    check_estimate(source, tolerance, max_samples)
    parts = [(segment, u) for _, segment, u in _search(source, tolerance, max_samples, ESTIMATE_BLOCK)]
    if not parts:
        return np.zeros(0, dtype=int), np.zeros(0)
    return np.concatenate([part[0] for part in parts]), np.concatenate([part[1] for part in parts])


# ---------------------------------------------------------------- a curve plan, streamed


@dataclass
class ToleranceSampling:
    """One curve's --tolerance samples for the converter.

    stream: gives a fresh iterator over ``tolerance_blocks``' blocks
    (points, segment, u, first, stop); count: how many samples, when they
    were found up front (a short curve), else None (they are found while
    written).
    """

    stream: Callable[[], Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, int, int]]]
    count: int | None

    def blocks(self) -> Iterator[np.ndarray]:
        """The sample points alone, in the same blocks."""
        for points, *_ in self.stream():
            yield points


def tolerance_sampling(curve_plan: Any, tolerance: float, max_samples: int | None, chunk_segments: int,
                       eager_samples: int) -> ToleranceSampling:
    """Check the estimated sample count against ``max_samples`` now (and
    that the curve is finite); search now when the count will be below a
    fifth or so of ``eager_samples`` (errors then come before any output),
    else while the samples are written."""
    estimate = check_estimate(_PlanSource(curve_plan), tolerance, max_samples)

    def stream() -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, int, int]]:
        return tolerance_blocks(curve_plan, tolerance, max_samples, chunk_segments, checked=True)

    if 16.0 * estimate > eager_samples:  # the count is 2 to 3 times the estimate; the search needs memory too
        return ToleranceSampling(stream, None)
    found = list(stream())
    return ToleranceSampling(lambda: iter(found), sum(block[0].shape[0] for block in found))


def tolerance_blocks(curve_plan: Any, tolerance: float, max_samples: int | None = None,
                     chunk_segments: int = CHUNK_SEGMENTS,
                     checked: bool = False) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, int, int]]:
    """The samples of ``by_tolerance`` for a curve plan (curves.plan), in
    blocks (points (rows, dims), segment (rows,), u (rows,), first, stop):
    the samples on segments first..stop-1, at most ``chunk_segments`` of
    them, in order, then the end point (u = 1 of the last segment, with
    first, stop = S - 1, S).  The plan's pieces are built a chunk at a time,
    so memory stays flat; the samples do not depend on ``chunk_segments``.
    ``checked``: the estimate was checked already (``tolerance_sampling``)."""
    source = _PlanSource(curve_plan)
    if not checked:
        check_estimate(source, tolerance, max_samples)
    for piece, segment, u in _search(source, tolerance, max_samples, chunk_segments):
        with np.errstate(all="ignore"):
            points = piece.curve.evaluate(segment - piece.base, u)
        check_finite(points)
        yield points, segment, u, piece.first, piece.stop
    with np.errstate(all="ignore"):  # an overflow is reported by check_finite, never as a warning
        last = np.asarray(source.end_point(), dtype=float)[None, :]
    check_finite(last)
    total = source.segment_count
    yield last, np.array([total - 1]), np.ones(1), total - 1, total


# ---------------------------------------------------------------- sources of segments


@dataclass
class _Piece:
    """Segments first..stop-1, held by ``curve`` as its segments first-base..stop-base-1."""

    first: int
    stop: int
    curve: Curve
    base: int


class _PlanSource:
    """A curve plan's segments, a piece at a time (plan.piece)."""

    def __init__(self, curve_plan: Any) -> None:
        self.plan = curve_plan
        self.segment_count = int(curve_plan.segment_count)

    def piece(self, first: int, stop: int) -> _Piece:
        with np.errstate(all="ignore"):
            return _Piece(first, stop, self.plan.piece(first, stop), first)

    def whole(self) -> Curve:
        with np.errstate(all="ignore"):
            return self.plan.build()

    def is_finite(self, piece: _Piece) -> bool:
        return piece.curve.is_finite()

    def end_point(self) -> np.ndarray:
        return self.plan.end_point()


class _CurveSource:
    """A built curve's segments (every piece is the curve itself)."""

    def __init__(self, curve: Curve) -> None:
        self.curve = curve
        self.segment_count = int(curve.segment_count)
        self.finite: bool | None = None

    def piece(self, first: int, stop: int) -> _Piece:
        return _Piece(first, stop, self.curve, 0)

    def whole(self) -> Curve:
        return self.curve

    def is_finite(self, piece: _Piece) -> bool:
        if self.finite is None:
            self.finite = self.curve.is_finite()
        return self.finite

    def end_point(self) -> np.ndarray:
        return np.asarray(self.curve.end_point, dtype=float)


def _pieces(source, chunk: int) -> Iterator[_Piece]:
    for first in range(0, source.segment_count, chunk):
        yield source.piece(first, min(source.segment_count, first + chunk))


# ---------------------------------------------------------------- the estimate


def estimate_count(source, tolerance: float) -> float:
    """A low estimate of how many samples ``by_tolerance`` gives.

    A chord's deviation grows like the square of its length, so a segment
    whose chord is d from the curve needs about sqrt(d / E) chords; d is
    measured at u = 1/4, 1/2 and 3/4 (a lower bound of the deviation), and
    ESTIMATE_SHARE of the chords counted.  Checks that the curve is finite.
    """
    allowed = tolerance * (1.0 - CHORD_MARGIN)
    total = 1.0
    probes = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    for piece in _pieces(source, ESTIMATE_BLOCK):
        if not source.is_finite(piece):
            raise overflow()
        count = piece.stop - piece.first
        local = np.repeat(np.arange(piece.first, piece.stop) - piece.base, probes.size)
        with np.errstate(all="ignore"):
            values = piece.curve.evaluate(local, np.tile(probes, count)).reshape(count, probes.size, -1)
            offset = values[:, 1:-1] - values[:, :1]
            chord = values[:, -1:] - values[:, :1]
            length2 = np.sum(chord * chord, axis=-1)
            along = np.sum(offset * chord, axis=-1) / np.where(length2 > 0.0, length2, 1.0)
            distance = norms(offset - np.clip(along, 0.0, 1.0)[..., None] * chord)
            largest = np.max(distance, axis=1)
            chords = np.fmax(1.0, np.floor(ESTIMATE_SHARE * np.sqrt(largest / allowed)))
        total += float(np.sum(chords))
    return total


def check_estimate(source, tolerance: float, max_samples: int | None) -> float:
    """Refuse, before any search, a tolerance whose estimated count exceeds
    ``max_samples`` (the search itself also counts); returns the estimate."""
    estimate = estimate_count(source, tolerance)
    if max_samples is not None and estimate > max_samples:
        if not math.isfinite(estimate):  # sqrt(d / E) overflows for a subnormal E: no count, only "too many"
            raise DataError(f"more than {max_samples:,} samples would be written (--tolerance {tolerance:g});"
                            " choose a larger --tolerance")
        count = f"{int(estimate):,}" if estimate < 1e15 else f"{estimate:.3g}"
        raise DataError(f"about {count} samples or more would be written (--tolerance {tolerance:g});"
                        f" raise --max-samples to allow it")
    return estimate


# ---------------------------------------------------------------- the search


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

    This is the rule as stated for a set of rows; ``_Pool.advance`` takes
    the same steps, one deviation per row and round, for rows at different
    stages of their searches.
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


def _horner(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, u: np.ndarray) -> np.ndarray:
    """model.cubic.horner's operations on one coordinate."""
    return ((a * u + b) * u + c) * u + d


# Rows of a 2-D pool's matrix (``_planar_rows``): the coefficients a, b, c, d
# of x and of y, 3a and 2b of x and of y, the bound on a probe's rounding
# error, and what the current chord's start gives (``_chord_rows``): P(start)
# and the Taylor coefficients b' = 3a start + b, c' = P'(start) of x and y.
_COEFFICIENTS = slice(0, 8)
_ROUNDING_ROW = 12
_CHORD = slice(13, 19)
_PLANAR_ROWS = 19


def _planar_rows(coeffs: np.ndarray) -> np.ndarray:
    """2-D cubic coefficients (count, 4, 2) as a pool's rows (19, count), for
    chords from u = 0.  The rounding bound is inf (no fast path) where the
    coefficients are huge or not finite."""
    rows = np.empty((_PLANAR_ROWS, coeffs.shape[0]))
    rows[0:4], rows[4:8] = coeffs[:, :, 0].T, coeffs[:, :, 1].T
    rows[8], rows[9] = 3.0 * rows[0], 2.0 * rows[1]
    rows[10], rows[11] = 3.0 * rows[4], 2.0 * rows[5]
    with np.errstate(all="ignore"):
        scale = np.sum(np.abs(rows[_COEFFICIENTS]), axis=0)
    rows[_ROUNDING_ROW] = np.where(scale < 1e130, _ROUNDING * scale, np.inf)
    rows[_CHORD] = _chord_rows(rows, np.zeros(coeffs.shape[0]))
    return rows


def _chord_rows(rows: np.ndarray, start: np.ndarray) -> np.ndarray:
    """x0, y0 = P(start) (as chord_deviation's first probe) and b', c' of x
    and of y (P(start + w) - P(start) = a w^3 + b' w^2 + c' w): (6, count)."""
    ax, bx, cx, dx, ay, by, cy, dy, ax3, bx2, ay3, by2 = rows[:12]
    out = np.empty((6, start.shape[0]))
    out[0], out[1] = _horner(ax, bx, cx, dx, start), _horner(ay, by, cy, dy, start)
    t = ax3 * start
    out[2], out[3] = t + bx, (t + bx2) * start + cx
    t = ay3 * start
    out[4], out[5] = t + by, (t + by2) * start + cy
    return out


def _cubic_deviations(rows: np.ndarray, start: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``chord_deviation`` of 2-D cubic segments (rows: ``_planar_rows``)
    from ``start`` to ``end``, where a few probes decide it: (deviation,
    valid); the invalid rows need all probes (``_cubic_deviations_all``).

    The chosen probe's distance is computed with chord_deviation's
    operations, so it has their bits; the work is in proving that no other
    probe is farther.  With w = u - start and C the chord, the cross product
    g(w) = (P(start + w) - P(start)) x C is a cubic with g(0) = 0, and where
    the projection on the chord rises on [start, end] a probe's distance is
    |g(w)| / |C| up to rounding (the row's bound, generous).  Between the
    critical points of g, |g| rises, or falls, or falls then rises, so every
    probe is at most as far as the probes next to the one nearest a
    critical point (or the last, where g ~ 0): when those are nearer than
    the chosen probe by more than twice the bound, no probe is farther.
    """
    ax, bx, cx, dx, ay, by, cy, dy = rows[_COEFFICIENTS]
    x0, y0, bpx, cpx, bpy, cpy = rows[_CHORD]
    h = end - start  # > 0: the first probe, start + h * 0, is start itself
    u = start + h * _FRACTIONS[_LAST]
    px, py = _horner(ax, bx, cx, dx, u) - x0, _horner(ay, by, cy, dy, u) - y0
    length2 = px * px + py * py
    k3, k2, k1 = ax * py - ay * px, bpx * py - bpy * px, cpx * py - cpy * px
    m3, m2, m1 = ax * px + ay * py, bpx * px + bpy * py, cpx * px + cpy * py
    # the projection's slope 3 m3 w^2 + 2 m2 w + m1 is positive on [0, h]: at both ends and at a minimum inside
    m3h = 3.0 * m3 * h
    valid = (m1 > 0.0) & ((m3h + 2.0 * m2) * h + m1 > 0.0)
    valid &= ~((m3 > 0.0) & (m2 < 0.0) & (-m2 < m3h) & (3.0 * m3 * m1 <= m2 * m2))
    # critical points of g: 3 k3 w^2 + 2 k2 w + k1 = 0, in the stable form
    root = np.sqrt(k2 * k2 - 3.0 * k3 * k1)  # nan (an invalid row) where the roots are complex
    q = -(k2 + np.copysign(root, k2))
    w1, w2 = q / (3.0 * k3), k1 / q
    in1, in2 = (w1 >= 0.0) & (w1 <= h), (w2 >= 0.0) & (w2 <= h)
    valid &= in1 | in2
    steps = _LAST / h
    chosen = np.rint(np.where(in1, w1, w2) * steps)  # the probe nearest the critical point
    f = chosen * (1.0 / _LAST)
    deviation = _probe_distance(rows, start + h * f, x0, y0, px, py, length2)
    near = np.maximum(_cross(k3, k2, k1, h * (f - 1.0 / _LAST)), _cross(k3, k2, k1, h * (f + 1.0 / _LAST)))
    near = np.maximum(near, _cross(k3, k2, k1, h))  # the last probe
    limit = (deviation - rows[_ROUNDING_ROW]) * np.sqrt(length2)
    valid &= (near < limit) & (deviation > 1e-140) & (length2 > 1e-280)
    two = np.flatnonzero(valid & in1 & in2)
    if two.size:  # a second critical point: its probes too
        deviation[two], valid[two] = _second_lobe(np.take(rows, two, axis=1), start[two], h[two], px[two], py[two],
                                                  length2[two], k3[two], k2[two], k1[two], w2[two] * steps[two],
                                                  chosen[two], deviation[two], limit[two])
    return deviation, valid


def _cross(k3: np.ndarray, k2: np.ndarray, k1: np.ndarray, w: np.ndarray) -> np.ndarray:
    """|g(w)| = |k3 w^3 + k2 w^2 + k1 w|."""
    return np.abs(((k3 * w + k2) * w + k1) * w)


def _probe_distance(rows: np.ndarray, u: np.ndarray, x0: np.ndarray, y0: np.ndarray, px: np.ndarray,
                    py: np.ndarray, length2: np.ndarray) -> np.ndarray:
    """chord_deviation's distance of the probe at u from the chord from
    (x0, y0) by (px, py), by its operations (where length2 > 0)."""
    ax, bx, cx, dx, ay, by, cy, dy = rows[_COEFFICIENTS]
    x, y = _horner(ax, bx, cx, dx, u), _horner(ay, by, cy, dy, u)
    along = np.clip(((x - x0) * px + (y - y0) * py) / length2, 0.0, 1.0)
    ex, ey = x - (x0 + along * px), y - (y0 + along * py)
    return np.sqrt(ex * ex + ey * ey)


def _second_lobe(rows, start, h, px, py, length2, k3, k2, k1, position, chosen, deviation,
                 limit) -> tuple[np.ndarray, np.ndarray]:
    """``_cubic_deviations`` for the rows with a second critical point (at
    probe ``position``): the farther of the two probes nearest a critical
    point is the candidate; every probe next to either, and the other, must
    be nearer."""
    other = np.rint(position)
    fractions = np.stack([other - 1.0, other, other + 1.0, chosen]) * (1.0 / _LAST)  # (4, m)
    g = _cross(k3, k2, k1, h * fractions)
    swap = g[1] > g[3]  # the second critical point's probe is the candidate
    near = np.maximum(np.maximum(g[0], g[2]), np.where(swap, g[3], g[1]))
    if swap.any():
        swap_rows = np.flatnonzero(swap)
        part, deviation, limit = np.take(rows, swap_rows, axis=1), deviation.copy(), limit.copy()
        x0, y0 = part[_CHORD][0], part[_CHORD][1]
        deviation[swap_rows] = _probe_distance(part, start[swap_rows] + h[swap_rows] * fractions[1, swap_rows], x0, y0,
                                               px[swap_rows], py[swap_rows], length2[swap_rows])
        limit[swap_rows] = (deviation[swap_rows] - part[_ROUNDING_ROW]) * np.sqrt(length2[swap_rows])
        # the first critical point's neighbours and the last probe, against the new limit
        f = fractions[3]
        first = np.maximum(_cross(k3, k2, k1, h * (f - 1.0 / _LAST)), _cross(k3, k2, k1, h * (f + 1.0 / _LAST)))
        near = np.where(swap, np.maximum(near, np.maximum(first, _cross(k3, k2, k1, h))), near)
    return deviation, (near < limit) & (deviation > 1e-140)


def _cubic_deviations_all(rows: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """``chord_deviation`` of 2-D cubic segments (rows: ``_planar_rows``) at
    all CHORD_PROBES probes, by its operations on each coordinate, probes
    along the first axis (numerics.norms' included, with its overflow-safe
    redo where it matters)."""
    ax, bx, cx, dx, ay, by, cy, dy = rows[_COEFFICIENTS]
    u = start + (end - start) * _FRACTIONS[:, None]  # (probes, m)
    x, y = _horner(ax, bx, cx, dx, u), _horner(ay, by, cy, dy, u)
    x0, y0 = x[0], y[0]
    px, py = x[-1] - x0, y[-1] - y0
    length2 = px * px + py * py
    along = np.clip(((x - x0) * px + (y - y0) * py) / np.where(length2 > 0.0, length2, 1.0), 0.0, 1.0)
    x -= x0 + along * px
    y -= y0 + along * py
    distance = np.sqrt(x * x + y * y)
    largest = np.max(distance, axis=0)
    # Where norms would redo a distance (outside (1e-150, 1e150)) and it can
    # be the largest: below 1e-150 a redone distance stays below 1.5e-150.
    redo = np.flatnonzero(~((largest > 1e-149) & (largest < 1e150)))
    if redo.size:
        ex, ey, distance = x[:, redo], y[:, redo], distance[:, redo]
        unsafe = ~((distance > 1e-150) & (distance < 1e150))
        ex, ey = ex[unsafe], ey[unsafe]
        scale = np.maximum(np.abs(ex), np.abs(ey))
        safe = np.where((scale == 0.0) | ~np.isfinite(scale), 1.0, scale)
        distance[unsafe] = scale * np.sqrt((ex / safe) ** 2 + (ey / safe) ** 2)
        largest[redo] = np.max(distance, axis=0)
    return largest


class _Pool:
    """The segments being searched, one row each, every row at its own
    stage of ``_farthest_chords``' steps: ``evaluate`` (the deviation of
    the chord [start, end]), then ``advance``.

    A row starts a chord with end = 1, good = start, bad = 1, steps = -1
    (its first deviation is the chord to u = 1); while searching, good and
    bad bracket the end and steps counts the search's deviations
    (``_farthest_chords``' guess_from and guess_deviation are always the last
    end measured and its deviation, so they need no state of their own).
    rows: the segments' coefficients (``_planar_rows`` for 2-D, else dims
    * 4 rows: a, b, c, d of each coordinate), or None: ``whole`` is the
    curve, evaluated at the global segment indices.  Finished rows stay,
    not alive, until ``compact``.
    """

    def __init__(self, allowed: float, cubic: bool, dims: int, whole: Curve | None) -> None:
        self.allowed = allowed
        self.close = allowed * (1.0 - 2.0 * CHORD_SLACK)
        self.cubic, self.dims, self.whole = cubic, dims, whole
        self.planar = cubic and dims == 2
        self.segment = np.zeros(0, dtype=np.int64)
        self.start = self.end = self.good = self.bad = np.zeros(0)
        self.steps = np.zeros(0, dtype=np.int64)
        self.alive = np.zeros(0, dtype=bool)
        self.rows = np.zeros((_PLANAR_ROWS if self.planar else 4 * dims, 0)) if cubic else None
        self.dead = 0

    @property
    def size(self) -> int:
        return int(self.segment.shape[0])

    def first_alive(self) -> int | None:
        """The lowest segment still searched, or None."""
        if self.size == self.dead:
            return None
        return int(self.segment[int(np.argmax(self.alive))])

    def admit(self, first: int, stop: int, coeffs: np.ndarray | None) -> None:
        """Take segments first..stop-1 (coeffs: theirs, (count, 4, dims), if cubic)."""
        count = stop - first
        ones, zeros = np.ones(count), np.zeros(count)
        self.segment = np.concatenate([self.segment, np.arange(first, stop, dtype=np.int64)])
        self.start, self.good = np.concatenate([self.start, zeros]), np.concatenate([self.good, zeros])
        self.end, self.bad = np.concatenate([self.end, ones]), np.concatenate([self.bad, ones])
        self.steps = np.concatenate([self.steps, np.full(count, -1, dtype=np.int64)])
        self.alive = np.concatenate([self.alive, np.ones(count, dtype=bool)])
        if self.cubic:
            if self.planar:
                rows = _planar_rows(coeffs)
            else:
                rows = np.ascontiguousarray(coeffs.transpose(2, 1, 0)).reshape(-1, count)
            self.rows = np.concatenate([self.rows, rows], axis=1)

    def compact(self) -> None:
        """Drop the finished rows."""
        keep = self.alive
        self.segment, self.start, self.end = self.segment[keep], self.start[keep], self.end[keep]
        self.good, self.bad, self.steps = self.good[keep], self.bad[keep], self.steps[keep]
        if self.cubic:
            self.rows = np.compress(keep, self.rows, axis=1)
        self.alive = np.ones(self.segment.shape[0], dtype=bool)
        self.dead = 0

    def evaluate(self) -> np.ndarray:
        """chord_deviation of every live row's [start, end]."""
        with np.errstate(all="ignore"):
            if self.planar:
                deviation, valid = _cubic_deviations(self.rows, self.start, self.end)
                redo = np.flatnonzero(~valid & self.alive)
            else:
                deviation = np.zeros(self.size)
                redo = np.flatnonzero(self.alive)
            for first in range(0, redo.size, CHORD_BLOCK):
                rows = redo[first : first + CHORD_BLOCK]
                deviation[rows] = self._exact(rows)
        return deviation

    def _exact(self, rows: np.ndarray) -> np.ndarray:
        if not self.cubic:
            return chord_deviation(self.whole, self.segment[rows], self.start[rows], self.end[rows])
        if self.planar:
            return _cubic_deviations_all(np.take(self.rows[_COEFFICIENTS], rows, axis=1), self.start[rows],
                                         self.end[rows])
        coeffs = self.rows[:, rows].reshape(self.dims, 4, rows.size).transpose(2, 1, 0)
        curve = PiecewiseCubic(coeffs, np.arange(rows.size + 1.0), np.zeros(self.dims))
        return chord_deviation(curve, np.arange(rows.size), self.start[rows], self.end[rows])

    def advance(self, deviation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One step of every live row's search after ``evaluate``, as
        ``_farthest_chords`` takes it.  Returns the (segment, u) of the
        samples found: chords that end before u = 1; a row whose chord
        reaches u = 1 is finished.

        The selections are products with 0 and 1 where both sides are
        finite (exact, and faster than np.where): a * 1 + b * 0 = a."""
        start, end = self.start, self.end
        with np.errstate(all="ignore"):
            fits = deviation <= self.allowed
            weight = fits.astype(float)
            other = 1.0 - weight
            good, bad = end * weight + self.good * other, self.bad * weight + end * other
            steps = self.steps + 1
            close = fits & (deviation >= self.close)
            searching = ~close & ((bad - good) > CHORD_SLACK * (bad - start)) & (steps < CHORD_BISECTIONS)
            guess = start + (end - start) * (np.sqrt(self.allowed / deviation) * (1.0 - 0.5 * CHORD_SLACK))
            # the next end; isfinite(guess) is implied by the bracket
            inside = (guess > good) & (guess < bad)
            weight = inside.astype(float)
            end = np.fmin(guess, 2.0) * weight + (0.5 * (good + bad)) * (1.0 - weight)
        done = np.flatnonzero(~searching & self.alive)
        # A chord must advance: at worst by the search's resolution.
        low, high = start[done], bad[done]
        reached = good[done]
        reached = np.where(reached > low, reached, np.minimum(1.0, 0.5 * (low + high)))
        more = reached < 1.0
        chord, finished = done[more], done[~more]
        reached = reached[more]
        start[chord], good[chord], bad[chord], steps[chord], end[chord] = reached, reached, 1.0, -1, 1.0
        self.end, self.good, self.bad, self.steps = end, good, bad, steps
        if self.planar and chord.size:
            self.rows[_CHORD, chord] = _chord_rows(np.take(self.rows[:12], chord, axis=1), reached)
        if finished.size:
            self.alive[finished] = False
            self.dead += finished.size
        return self.segment[chord], reached


def _search(source, tolerance: float, max_samples: int | None,
            chunk_segments: int) -> Iterator[tuple[_Piece, np.ndarray, np.ndarray]]:
    """(piece, segment, u) of every sample but the end point, a piece of
    ``chunk_segments`` segments at a time, in order.

    A pool of up to POOL_ROWS segments is searched side by side, refilled
    from the pieces as its segments finish; a piece is given out once all
    its segments are.  The pool takes no segment more than a window ahead
    of the first unfinished one, which bounds the samples held.
    """
    allowed = tolerance * (1.0 - CHORD_MARGIN)
    what = f"--tolerance {tolerance:g}"
    total = source.segment_count
    chunk = max(1, int(chunk_segments))
    window = 4 * POOL_ROWS + chunk
    pieces = _pieces(source, chunk)
    loaded: deque[_Piece] = deque()  # pieces not yet given out, in order; the last one is being admitted
    pool: _Pool | None = None
    admitted = emitted = 0  # segments taken into the pool / given out
    found_segment: list[np.ndarray] = []
    found_u: list[np.ndarray] = []
    found = 0  # samples found after the segments' starts
    while emitted < total:
        if pool is None or 16 * pool.dead >= pool.size:
            if pool is not None:
                pool.compact()
            while admitted < min(total, emitted + window) and (pool is None or pool.size < POOL_ROWS):
                if not loaded or admitted == loaded[-1].stop:
                    loaded.append(next(pieces))
                piece = loaded[-1]
                if pool is None:
                    cubic = piece.curve.piecewise_cubic
                    pool = _Pool(allowed, cubic, int(piece.curve.dims), None if cubic else source.whole())
                stop = min(piece.stop, admitted + POOL_ROWS - pool.size, emitted + window)
                coeffs = piece.curve.coeffs[admitted - piece.base : stop - piece.base] if pool.cubic else None
                pool.admit(admitted, stop, coeffs)
                admitted = stop
        if pool.size > pool.dead:
            segment, u = pool.advance(pool.evaluate())
            if segment.size:
                found_segment.append(segment)
                found_u.append(u)
                found += segment.size
                check_sample_count(total + 1 + found, max_samples, what)  # as many as found so far, at least
        # give out the pieces whose segments are all finished
        unfinished = pool.first_alive()
        if unfinished is None:
            unfinished = admitted
        if not loaded or loaded[0].stop > unfinished:
            continue
        ready = []
        while loaded and loaded[0].stop <= unfinished:
            ready.append(loaded.popleft())
        boundary = ready[-1].stop
        segment = np.concatenate(found_segment) if found_segment else np.zeros(0, dtype=np.int64)
        u = np.concatenate(found_u) if found_u else np.zeros(0)
        out = segment < boundary
        found_segment, found_u = [segment[~out]], [u[~out]]
        segment = np.concatenate([np.arange(emitted, boundary, dtype=np.int64), segment[out]])
        u = np.concatenate([np.zeros(boundary - emitted), u[out]])
        order = np.argsort(segment, kind="stable")  # each segment's samples were found in order
        segment, u = segment[order], u[order]
        cuts = np.searchsorted(segment, [piece.stop for piece in ready]).tolist()
        for piece, low, high in zip(ready, [0] + cuts[:-1], cuts, strict=True):
            yield piece, segment[low:high], u[low:high]
        emitted = boundary
