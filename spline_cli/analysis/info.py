"""What a curve really is (issue 5: ``spline-cli info``; docs/reference.md section 12).

Everything is measured through the curve protocol (spline_cli.model.curve:
derivatives with respect to t, critical points, arc length), so one
implementation serves every curve type:

- continuity at every joint (the lecture's "Continuity/Smoothness"): the
  highest k <= 2 for which the curve is C^k there, with derivatives taken
  with respect to the global parameter t (``breaks``; P'(t) = P'(u) / h_k
  on a segment of parameter length h_k), and whether it is G1 (G0 and first
  derivatives pointing the same way) -- a C1 joint whose derivative vanishes
  is not G1;
- the bounding box of the curve itself (extremes where a coordinate's
  derivative vanishes, not of the samples);
- the arc length, the integral of |P'(u)| over every segment by adaptive
  composite Gauss-Legendre quadrature, each subinterval refined until
  halving it changes its value by less than its share of the requested
  relative accuracy;
- for a B-spline, whether every sample lies in the convex hull of the
  control points (the lecture's convex hull containment; spline_cli.analysis.hull).

Comparisons use a tolerance relative to the curve's size (the diagonal of
its bounding box, for derivatives per unit of the parameter), plus a few
units in the last place of the coordinates' magnitude.

A curve of any length is measured in flat memory from its plan
(spline_cli.curves.plan), a chunk of segments at a time, with the same
bytes for any chunk size:

1. the bounding box, the sum of the knot intervals (for the Scale) and the
   convex hull check; the arc length, which ``Curve.arc_length`` measures
   on blocks of its own (ARC_LENGTH_BLOCK segments), each built when it is
   measured;
2. with the Scale known, the joints (numpy arrays per chunk, ``JointBlock``):
   the lowest order, whether G1 holds everywhere, and the text report's
   groups of consecutive joints with the same verdict;
3. for ``--json``, the joints again, written as they are measured
   (``write_json``): the summary comes before them in the document.

Everything that can fail (an overflow, a refused option) happens in steps 1
and 2, for every curve, before anything is written.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, BinaryIO

import numpy as np

from spline_cli.analysis.hull import HullCheck, convex_hull_2d, extent, inside_convex_hull
from spline_cli.common import names
from spline_cli.common.errors import DataError, encodable
from spline_cli.common.names import CONTINUITY_TOLERANCE
from spline_cli.model.control import ControlCurve
from spline_cli.model.curve import ARC_BLOCK, ArcLength, Curve
from spline_cli.model.numerics import check_finite, explained, norms, overflow
from spline_cli.sampling.uniform import piece_blocks

__all__ = [
    "CurveInfo", "Joint", "JointBlock", "Scale", "continuity", "convex_hull_2d", "format_text",
    "inside_convex_hull", "inspect_curves", "joint_blocks", "joint_continuity", "to_dict", "write_json",
]

#: Relative tolerance of the continuity and convex hull verdicts.
DEFAULT_TOLERANCE = CONTINUITY_TOLERANCE
#: Highest derivative order the continuity check measures (the lecture's C2).
MAX_ORDER = 2
#: Units in the last place allowed on top of the relative tolerance.
ULPS = 64
#: Segments measured at a time (the report does not depend on it).
CHUNK_SEGMENTS = names.CHUNK_SEGMENTS
#: Curves of up to this many segments are built whole for ``Curve.arc_length``
#: (longer ones are measured on its own blocks of segments, built one at a time).
ARC_LENGTH_BLOCK = ARC_BLOCK
_EPS = float(np.finfo(float).eps)


@dataclass
class Scale:
    """Sizes the tolerances are relative to.

    size: diagonal of the bounding box of the curve and its control points;
    magnitude: largest absolute coordinate (for rounding of huge offsets);
    speed, acceleration: typical |P'(t)| and |P''(t)| of a curve of that size
    spread evenly over its parameter range.
    """

    size: float
    magnitude: float
    speed: float
    acceleration: float

    @classmethod
    def of(cls, curve: Curve, low: np.ndarray, high: np.ndarray, control: np.ndarray) -> Scale:
        return cls.measured(low, high, control.min(axis=0), control.max(axis=0), curve.segment_count,
                            float(np.sum(curve.steps())))

    @classmethod
    def measured(cls, low: np.ndarray, high: np.ndarray, control_low: np.ndarray, control_high: np.ndarray,
                 segments: int, span: float) -> Scale:
        """From the curve's box, its control points' box, its segment count
        and the sum of its knot intervals."""
        low = np.minimum(low, control_low)
        high = np.maximum(high, control_high)
        size = float(norms((high - low)[None, :])[0])
        magnitude = float(max(np.max(np.abs(low)), np.max(np.abs(high))))
        if size == 0.0:
            size = magnitude if magnitude > 0.0 else 1.0
        if not span > 0.0:
            span = float(segments)
        speed = size / span
        return cls(size, magnitude, speed, speed * segments / span)

    def position_tolerance(self, tolerance: float) -> float:
        return tolerance * self.size + ULPS * _EPS * self.magnitude


# ---------------------------------------------------------------- continuity


def _verdict(order: int, g1: bool) -> str:
    """``C2``, ``C1``, ``C0``, ``C0 G1`` (G1 where not C1), ``C1, not G1`` or
    ``discontinuous``."""
    if order < 0:
        return "discontinuous"
    text = f"C{order}"
    if order == 0 and g1:
        text += " G1"
    elif order >= 1 and not g1:
        text += ", not G1 (zero tangent)"
    return text


@dataclass
class Joint:
    """The continuity where segment ``left`` ends and segment ``right`` starts.

    index: j for the joint at t = breaks[j] (the closing joint of a closed
    curve is j = segments, between the last segment and the first);
    order: the highest k <= MAX_ORDER with C^k there, -1 if not even C0;
    g1: G0 and first derivatives pointing the same way (both non-zero);
    jumps: |P_right^(k)(t) - P_left^(k)(t)| for k = 0, 1, 2 (w.r.t. t);
    tolerances: the jump each order was allowed.
    degenerate: a neighbouring segment has zero parameter length (two
    coincident points); its derivatives are then taken with respect to u.
    """

    index: int
    left: int
    right: int
    t: float
    point: np.ndarray
    order: int
    g1: bool
    jumps: tuple[float, float, float]
    tolerances: tuple[float, float, float]
    closing: bool = False
    degenerate: bool = False

    @property
    def verdict(self) -> str:
        return _verdict(self.order, self.g1)


@dataclass
class JointBlock:
    """Consecutive joints as arrays (the fields of ``Joint``, one row each):
    index, left, right, order (m,) ints; t (m,); point (m, dims); g1,
    closing, degenerate (m,) bools; jumps, tolerances (m, MAX_ORDER + 1)."""

    index: np.ndarray
    left: np.ndarray
    right: np.ndarray
    t: np.ndarray
    point: np.ndarray
    order: np.ndarray
    g1: np.ndarray
    jumps: np.ndarray
    tolerances: np.ndarray
    closing: np.ndarray
    degenerate: np.ndarray

    def __len__(self) -> int:
        return int(self.index.shape[0])

    def joints(self) -> list[Joint]:
        columns = zip(
            self.index.tolist(), self.left.tolist(), self.right.tolist(), self.t.tolist(), list(self.point),
            self.order.tolist(), self.g1.tolist(), self.jumps.tolist(), self.tolerances.tolist(),
            self.closing.tolist(), self.degenerate.tolist(), strict=True,
        )
        return [
            Joint(joint, before, after, t, point, k, same, tuple(jump), tuple(allowed), last, zero_length)
            for joint, before, after, t, point, k, same, jump, allowed, last, zero_length in columns
        ]


def _measure_joints(ends: list[np.ndarray], starts: list[np.ndarray], scale: Scale,
                    tolerance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """order, g1, jumps and tolerances of joints between segments ending
    with derivatives ``ends[k]`` and starting with ``starts[k]`` (k = 0, 1, 2;
    (m, dims) each, with respect to t).  Row by row: no row depends on another."""
    count = ends[0].shape[0]
    # every norm at once (row by row): the jumps, then |P^(k)| at the end of
    # the left segment and at the start of the right one for k = 1, 2
    differences = [starts[k] - ends[k] for k in range(MAX_ORDER + 1)]
    lengths = np.split(norms(np.concatenate([*differences, ends[1], starts[1], ends[2], starts[2]])), 7)
    check_finite(np.concatenate(lengths))  # convert's overflow policy: never a verdict on inf or NaN
    jumps, sizes = lengths[:3], {1: (lengths[3], lengths[4]), 2: (lengths[5], lengths[6])}
    floors = (scale.position_tolerance(tolerance), tolerance * scale.speed, tolerance * scale.acceleration)
    tolerances = [np.full(count, floors[0])]
    for k in (1, 2):
        tolerances.append(np.maximum(tolerance * np.maximum(*sizes[k]), floors[k]))
    order = np.full(count, MAX_ORDER)
    for k in range(MAX_ORDER, -1, -1):
        order = np.where(jumps[k] > tolerances[k], k - 1, order)
    g1 = _same_direction(ends[1], starts[1], tolerances[1], *sizes[1]) & (jumps[0] <= tolerances[0])
    return order, g1, np.stack(jumps, axis=1), np.stack(tolerances, axis=1)


def _same_direction(first: np.ndarray, second: np.ndarray, tolerance: np.ndarray,
                    n1: np.ndarray | None = None, n2: np.ndarray | None = None) -> np.ndarray:
    """Both vectors non-zero (above tolerance) and parallel, same sense: the
    smaller one's component across the other's direction is within tolerance.
    n1, n2: their norms, when already known."""
    n1 = norms(first) if n1 is None else n1
    n2 = norms(second) if n2 is None else n2
    nonzero = (n1 > tolerance) & (n2 > tolerance)
    with np.errstate(all="ignore"):
        e1 = first / np.where(n1 == 0.0, 1.0, n1)[:, None]
        e2 = second / np.where(n2 == 0.0, 1.0, n2)[:, None]
        across = np.minimum(n1, n2) * norms(e1 - e2)
        same_sense = np.sum(e1 * e2, axis=1) > 0.0
    return nonzero & same_sense & (across <= tolerance)


class _Whole:
    """A built curve as a plan of one chunk (for ``joint_continuity``)."""

    def __init__(self, curve: Curve) -> None:
        self.curve = curve
        self.segment_count = curve.segment_count
        self.closed = curve.closed

    def piece(self, first: int, stop: int) -> Curve:
        if (first, stop) != (0, self.segment_count):
            raise ValueError("a built curve is measured whole")
        return self.curve


def joint_blocks(source: Any, scale: Scale, tolerance: float = DEFAULT_TOLERANCE,
                 chunk_segments: int = CHUNK_SEGMENTS) -> Iterator[JointBlock]:
    """Measure every joint of a curve (the interior ones, then the closing
    one), ``chunk_segments`` segments at a time, from its plan ``source``
    (curves.plan: ``segment_count``, ``closed``, ``piece(first, stop)``).

    The joint where a chunk starts uses the previous chunk's last segment's
    end derivatives; t is the running sum of the knot intervals, which is
    what a whole curve's ``breaks`` are (knots at x: the breaks themselves).
    """
    total = source.segment_count
    offset = 0.0  # breaks[first]
    carry: tuple[list[np.ndarray], np.ndarray] | None = None  # the last segment so far: ends, step
    head: tuple[list[np.ndarray], np.ndarray] | None = None  # segment 0: starts, step
    for first in range(0, total, chunk_segments):
        stop = min(total, first + chunk_segments)
        count = stop - first
        with np.errstate(all="ignore"):
            piece = source.piece(first, stop)
            # each segment's end (u = 1) and start (u = 0), in one call per order
            segment = np.tile(np.arange(count), 2)
            u = np.repeat([1.0, 0.0], count)
            both = [piece.derivative(segment, u, k) for k in range(MAX_ORDER + 1)]
            ends, starts = [values[:count] for values in both], [values[count:] for values in both]
            steps = np.asarray(piece.steps(), dtype=float)
            if first == 0 or piece.absolute_breaks:  # (knots at x: every piece's breaks are t itself)
                breaks = np.asarray(piece.breaks, dtype=float)
                head = ([start[:1] for start in starts], steps[:1])
            else:
                breaks = np.cumsum(np.concatenate([[offset], steps]))
            offset = float(breaks[count])
            if carry is None:  # the joints inside the first chunk
                before = [end[:-1] for end in ends]
                after = [start[1:] for start in starts]
                left_steps, right_steps = steps[:-1], steps[1:]
                right, t = np.arange(first + 1, stop), breaks[1:count]
            else:
                before = [np.concatenate([last, end[:-1]]) for last, end in zip(carry[0], ends, strict=True)]
                after = starts
                left_steps, right_steps = np.concatenate([carry[1], steps[:-1]]), steps
                right, t = np.arange(first, stop), breaks[:count]
            carry = ([end[-1:] for end in ends], steps[-1:])
            if right.size:
                yield _joint_block(right, right, t, before, after, left_steps, right_steps, scale, tolerance)
    if source.closed and carry is not None and head is not None:
        with np.errstate(all="ignore"):
            yield _joint_block(np.array([total]), np.array([0]), np.array([offset]), carry[0], head[0],
                               carry[1], head[1], scale, tolerance)


def _joint_block(index: np.ndarray, right: np.ndarray, t: np.ndarray, ends: list[np.ndarray],
                 starts: list[np.ndarray], left_steps: np.ndarray, right_steps: np.ndarray, scale: Scale,
                 tolerance: float) -> JointBlock:
    order, g1, jumps, tolerances = _measure_joints(ends, starts, scale, tolerance)
    closing = right == 0
    left = np.where(closing, index - 1, right - 1)
    degenerate = (left_steps == 0.0) | (right_steps == 0.0)
    return JointBlock(index, left, right, t, starts[0], order, g1, jumps, tolerances, closing, degenerate)


def joint_continuity(curve: Curve, scale: Scale, tolerance: float = DEFAULT_TOLERANCE) -> list[Joint]:
    """Measure every joint of a built curve (interior ones, and the closing one)."""
    chunk = max(1, curve.segment_count)
    return [joint for block in joint_blocks(_Whole(curve), scale, tolerance, chunk) for joint in block.joints()]


def continuity(curve: Curve, control: np.ndarray | None = None,
               tolerance: float = DEFAULT_TOLERANCE) -> list[Joint]:
    """joint_continuity with the scale taken from the curve (and its control
    points, if given): the entry point for a curve built in Python."""
    low, high = curve.bounding_box()
    points = np.asarray(control, dtype=float) if control is not None else low[None, :]
    return joint_continuity(curve, Scale.of(curve, low, high, points), tolerance)


# ---------------------------------------------------------------- pass 1: box, span, arc length, hull


def _piece_box(piece: Curve) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lowest and highest values of a run of segments at their starts and
    critical points (``Curve.bounding_box`` without the end point, which is
    the next run's first start or the curve's end point), and each
    coordinate's total variation over the run (dims,): between its critical
    points a coordinate is monotone, so it is the sum of |steps| from each
    segment's start through its critical points to its end."""
    segments = piece.segment_count
    critical_segment, critical_u = piece.critical_points()
    segment = np.concatenate([np.arange(segments), critical_segment]).astype(int)
    u = np.concatenate([np.zeros(segments), critical_u])
    values = piece.evaluate(segment, u)
    ends = piece.evaluate(np.arange(segments), np.ones(segments))
    walk_segment = np.concatenate([segment, np.arange(segments)])
    order = np.lexsort((np.concatenate([u, np.ones(segments)]), walk_segment))
    walk = np.concatenate([values, ends])[order]
    same = (walk_segment[order][1:] == walk_segment[order][:-1])[:, None]
    variation = np.add.reduce(np.where(same, np.abs(np.diff(walk, axis=0)), 0.0), axis=0)
    return values.min(axis=0), values.max(axis=0), variation


class _PlannedCurve(Curve):
    """The whole curve of a plan, for ``Curve.arc_length``, which measures a
    long curve on blocks of segments of its own (``segments(first, stop)``):
    here each block is built from the plan when it is measured, so the
    whole curve is never held, and the result is the whole curve's."""

    def __init__(self, curve_plan: Any, dims: int) -> None:
        self.plan = curve_plan
        self.segment_count = curve_plan.segment_count
        self.closed = curve_plan.closed
        self.dims = dims

    def segments(self, first: int, stop: int) -> Curve:
        return self.plan.piece(first, stop)


def _arc_length(curve_plan: Any, dims: int) -> ArcLength:
    """The arc length of the curve a plan builds, as ``Curve.arc_length`` of
    the whole curve: at most ARC_LENGTH_BLOCK segments are measured at once
    (a curve that short is built whole)."""
    total = curve_plan.segment_count
    if total <= ARC_LENGTH_BLOCK:
        return curve_plan.piece(0, total).arc_length()
    return _PlannedCurve(curve_plan, dims).arc_length()


@dataclass
class _Extent:
    """What pass 1 measures: the curve's box, the sum of its knot intervals, its arc length."""

    low: np.ndarray
    high: np.ndarray
    span: float
    length: ArcLength
    #: Why the arc length is not reported (None: it is).
    length_failure: str | None = None


def _measure_extent(curve_plan: Any, dims: int, hull: HullCheck | None, samples_per_segment: int,
                    chunk_segments: int) -> _Extent:
    """Pass 1 over the chunks: box, sum of knot intervals, and the samples
    through the hull check (whose overflow is a DataError); the arc length."""
    total = curve_plan.segment_count
    low = high = None
    integral, span, variation = True, 0.0, np.zeros(dims)
    for first in range(0, total, chunk_segments):
        stop = min(total, first + chunk_segments)
        piece = curve_plan.piece(first, stop)
        piece_low, piece_high, piece_variation = _piece_box(piece)
        variation = variation + piece_variation
        low = piece_low if low is None else np.minimum(low, piece_low)
        high = piece_high if high is None else np.maximum(high, piece_high)
        steps = np.asarray(piece.steps(), dtype=float)
        # Whole-number knot intervals (every type but catmull-rom with alpha > 0
        # and monotone) add up exactly in any order, as np.sum over all of them.
        integral = integral and bool(np.all(np.isfinite(steps) & (steps == np.floor(steps))))
        span += float(np.sum(steps))
        if hull is not None:
            for samples in piece_blocks(piece, samples_per_segment):  # flat memory for any -n
                check_finite(samples)
                hull.add(samples)
    if not integral:  # the same pairwise sum as np.sum over the whole curve's intervals
        span = float(np.sum(np.concatenate([
            np.asarray(curve_plan.piece(first, min(total, first + chunk_segments)).steps(), dtype=float)
            for first in range(0, total, chunk_segments)
        ])))
    end = np.asarray(curve_plan.end_point(), dtype=float)
    low = end.copy() if low is None else np.minimum(low, end)
    high = end.copy() if high is None else np.maximum(high, end)
    if hull is not None:
        check_finite(end[None, :])
        hull.add(end[None, :])
    if not (np.isfinite(low).all() and np.isfinite(high).all() and np.isfinite(variation).all()):
        raise overflow()
    length = _arc_length(curve_plan, dims)
    if not (math.isfinite(length.total) and math.isfinite(length.error)):
        raise overflow()
    return _Extent(low, high, span, length, _length_failure(length, variation))


#: An arc length whose estimated error exceeds this fraction of it is not
#: reported (a converged one is within about 1e-9).
UNCONVERGED = 1e-6


def _length_failure(length: ArcLength, variation: np.ndarray) -> str | None:
    """Why the arc length cannot be reported, or None.  Whatever the
    quadrature says, the length lies between the largest coordinate's total
    variation and the sum of all of them (max_i |x_i'| <= |P'| <= sum_i |x_i'|);
    a figure outside those bounds, or one whose estimated error is not small,
    comes from derivatives that rounding has ruined (a high-degree polynomial)."""
    slack = 1e-3 * float(np.sum(variation))  # generous: the critical points are found to rounding
    lowest, highest = float(np.max(variation, initial=0.0)), float(np.sum(variation))
    if not lowest - slack <= length.total <= highest + slack:
        return (f"the quadrature gives {length.total:.3g}, outside the bounds "
                f"{lowest:.3g} .. {highest:.3g} that the curve's extrema set")
    if length.error > UNCONVERGED * max(length.total, 0.0):
        return f"the quadrature did not converge (estimate {length.total:.3g}, error {length.error:.1e})"
    return None


# ---------------------------------------------------------------- pass 2: the joints' summary


@dataclass
class JointGroup:
    """Consecutive joints with the same verdict (a line of the text report):
    the first and last joint's index and t, the verdict's code (``_CODES``),
    and for C0 and C1 the largest jump of the first discontinuous
    derivative (NaN if the group's first jump is NaN, as Python's max)."""

    first: int
    last: int
    first_t: float
    last_t: float
    code: int
    closing: bool
    count: int
    largest: float = math.nan


#: Verdict codes: 0 discontinuous, 1 + 2 order + (not g1).
_CODES = [(-1, False)] + [(order, g1) for order in range(MAX_ORDER + 1) for g1 in (True, False)]


def _codes(order: np.ndarray, g1: np.ndarray) -> np.ndarray:
    return np.where(order < 0, 0, 1 + 2 * order + (~g1).astype(int))


class _JointSummary:
    """What the report says before (or instead of) the joints: their count,
    the lowest order, G1 everywhere, and (text) the groups."""

    def __init__(self, groups: bool) -> None:
        self.count = 0
        self.lowest: int | None = None
        self.g1_everywhere = True
        self.groups: list[JointGroup] | None = [] if groups else None

    def add(self, block: JointBlock) -> None:
        size = len(block)
        if size == 0:
            return
        self.count += size
        lowest = int(block.order.min())
        self.lowest = lowest if self.lowest is None else min(self.lowest, lowest)
        self.g1_everywhere = self.g1_everywhere and bool(block.g1.all())
        if self.groups is not None:
            self._group(block)

    def _group(self, block: JointBlock) -> None:
        groups = self.groups
        size = len(block)
        code = _codes(block.order, block.g1)
        new = np.ones(size, dtype=bool)
        new[1:] = code[1:] != code[:-1]
        new |= block.closing
        if groups and groups[-1].code == code[0] and not block.closing[0]:
            new[0] = False
        column = np.clip(block.order + 1, 0, MAX_ORDER)
        values = block.jumps[np.arange(size), column]
        starts = np.flatnonzero(new)
        stops = np.append(starts[1:], size)
        index, t = block.index.tolist(), block.t.tolist()
        if not new[0]:  # the open group goes on
            group, end = groups[-1], (int(starts[0]) if starts.size else size)
            group.last, group.last_t, group.count = index[end - 1], t[end - 1], group.count + end
            if not math.isnan(group.largest):
                group.largest = float(np.fmax(group.largest, np.fmax.reduce(values[:end])))
        if starts.size == 0:
            return
        largest = np.fmax.reduceat(values, starts)
        largest = np.where(np.isnan(values[starts]), np.nan, largest).tolist()
        closing = block.closing[starts].tolist()
        for start, stop, kind, last, most in zip(starts.tolist(), stops.tolist(), code[starts].tolist(), closing,
                                                 largest, strict=True):
            groups.append(JointGroup(index[start], index[stop - 1], t[start], t[stop - 1], kind, last,
                                     stop - start, most))


# ---------------------------------------------------------------- the report


@dataclass
class CurveInfo:
    """Everything ``spline-cli info`` says about one curve.

    The joints themselves are not held: ``joint_blocks()`` measures them
    again, a chunk at a time (for ``--json``); ``groups`` holds the text
    report's lines of joints (None when not asked for).
    """

    label: Any
    source: str
    curve_type: str
    ends: str
    tension: float
    alpha: float
    control_points: int
    segments: int
    samples_per_segment: int
    dims: int
    closed: bool
    low: np.ndarray
    high: np.ndarray
    length: ArcLength
    joint_count: int = 0
    lowest_order: int | None = None
    g1_everywhere: bool = True
    groups: list[JointGroup] | None = None
    inside_hull: bool | None = None
    tolerance: float = DEFAULT_TOLERANCE
    plan: Any = field(default=None, repr=False)
    scale: Scale | None = None
    chunk_segments: int = CHUNK_SEGMENTS
    #: Why the arc length cannot be reported (see _length_failure), or None.
    length_failure: str | None = None
    #: --knots: ``uniform``, or ``x`` (t is the first coordinate; reported only then)
    knots: str = "uniform"

    @property
    def sample_count(self) -> int:
        return self.segments * self.samples_per_segment + 1

    def joint_blocks(self) -> Iterator[JointBlock]:
        """Every joint, measured again a chunk at a time."""
        return joint_blocks(self.plan, self.scale, self.tolerance, self.chunk_segments)


def inspect_plan(
    control: ControlCurve,
    curve_plan: Any,
    curve_type: str,
    ends: str,
    tension: float = 0.0,
    alpha: float = 0.5,
    samples_per_segment: int = 16,
    label: Any = None,
    tolerance: float = DEFAULT_TOLERANCE,
    groups: bool = True,
    chunk_segments: int = CHUNK_SEGMENTS,
    knots: str = "uniform",
) -> CurveInfo:
    """Measure the curve that ``curve_plan`` (from ``curves.plan.plan``) builds
    from ``control``: passes 1 and 2 of the module docstring."""
    points = control.points
    # A measurement that overflows is a DataError (as in convert), not a warning.
    with np.errstate(all="ignore"):
        hull = HullCheck(points) if curve_type == "bspline" else None
        measured = _measure_extent(curve_plan, control.dims, hull, samples_per_segment, chunk_segments)
        control_low, control_high = extent(points)
        scale = Scale.measured(measured.low, measured.high, control_low, control_high, curve_plan.segment_count,
                               measured.span)
        inside = None if hull is None else hull.inside(scale.position_tolerance(tolerance))
        summary = _JointSummary(groups)
        for block in joint_blocks(curve_plan, scale, tolerance, chunk_segments):
            summary.add(block)
    return CurveInfo(
        label=label if label is not None else control.curve_id,
        source=control.source,
        curve_type=curve_type,
        ends=ends,
        tension=tension,
        alpha=alpha,
        control_points=points.shape[0],
        segments=curve_plan.segment_count,
        samples_per_segment=samples_per_segment,
        dims=control.dims,
        closed=curve_plan.closed,
        low=measured.low,
        high=measured.high,
        length=measured.length,
        joint_count=summary.count,
        lowest_order=summary.lowest,
        g1_everywhere=summary.g1_everywhere,
        groups=summary.groups,
        inside_hull=inside,
        tolerance=tolerance,
        plan=curve_plan,
        scale=scale,
        chunk_segments=chunk_segments,
        length_failure=measured.length_failure,
        knots=knots,
    )


def inspect_curves(curves: list[ControlCurve], options: Any, tolerance: float = DEFAULT_TOLERANCE,
                   max_samples: int | None = None, groups: bool = True,
                   chunk_segments: int = CHUNK_SEGMENTS) -> list[CurveInfo]:
    """Plan and measure every curve with convert's option precedence
    (``options``: a pipeline.ConvertOptions; its settings, explicit and
    max_samples are read); errors name file, line and curve.  ``groups``:
    collect the text report's groups of joints (for ``format_text``)."""
    from spline_cli.curves.plan import plan
    from spline_cli.curves.settings import resolve

    several = len(curves) > 1
    infos = []
    for index, control in enumerate(curves):
        label = control.curve_id if control.curve_id is not None else index
        curve_type = None
        try:
            spec, samples = resolve(control, options.settings, options.explicit)
            curve_type = spec.curve_type
            with np.errstate(all="ignore"):
                curve_plan = plan(control, spec)
            limit = max_samples if max_samples is not None else getattr(options, "max_samples", None)
            total = curve_plan.segment_count * samples + 1
            if spec.curve_type == "bspline" and limit is not None and total > limit:
                raise DataError(f"{total:,} samples to check against the convex hull; raise --max-samples")
            info = inspect_plan(control, curve_plan, spec.curve_type, spec.ends, spec.tension, spec.alpha,
                                samples, label, tolerance, groups, chunk_segments, spec.knots)
        except DataError as error:
            explained(error, curve_type, control.points)
            if several:
                error.message = f"curve {label!r}: {error.message}"
            raise error.located(control.source, control.line) from None
        infos.append(info)
    return infos


def _number(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def to_dict(info: CurveInfo) -> dict[str, Any]:
    """The JSON form of one curve's report (see ``spline-cli info --json``),
    without its joints (``write_json`` streams them): ``"joints": []``."""
    result: dict[str, Any] = {
        "source": encodable(info.source),  # a name that is not UTF-8: \xff, as messages spell it
        "id": info.label,
        "type": info.curve_type,
        "ends": info.ends,
    }
    if info.curve_type == "cardinal":
        result["tension"] = info.tension
    if info.curve_type == "catmull-rom":
        result["alpha"] = info.alpha
    if info.knots != "uniform":
        result["knots"] = info.knots
    result.update(
        {
            "closed": info.closed,
            "dims": info.dims,
            "control_points": info.control_points,
            "segments": info.segments,
            "samples_per_segment": info.samples_per_segment,
            "samples": info.sample_count,
            "bounding_box": {"min": [_number(v) for v in info.low], "max": [_number(v) for v in info.high]},
            "arc_length": None if info.length_failure else _number(info.length.total),
            "arc_length_error": None if info.length_failure else _number(info.length.error),
            "tolerance": info.tolerance,
            "continuity": {
                "lowest": info.lowest_order,
                "g1_everywhere": info.g1_everywhere,
                "joints": [],
            },
            "inside_convex_hull": info.inside_hull,
        }
    )
    if info.length_failure:  # arc_length is null: say why
        result["arc_length_failure"] = info.length_failure
    return result


_CONTINUITY = {order: (f"C{order}" if order >= 0 else None) for order in range(-1, MAX_ORDER + 1)}


def _joint_dicts(block: JointBlock) -> list[dict[str, Any]]:
    """The JSON form of a block of joints.  orjson writes a non-finite float
    as null, so the numbers go in as they are."""
    columns = zip(
        block.index.tolist(), block.left.tolist(), block.right.tolist(), block.t.tolist(), block.point.tolist(),
        block.order.tolist(), block.g1.tolist(), block.closing.tolist(), block.degenerate.tolist(),
        block.jumps.tolist(), block.tolerances.tolist(), strict=True,
    )
    return [
        {
            "joint": index,
            "segments": [left, right],
            "t": t,
            "point": point,
            "order": order,
            "continuity": _CONTINUITY[order],
            "g1": g1,
            "closing": closing,
            "degenerate": degenerate,
            "jumps": {"position": jump[0], "first": jump[1], "second": jump[2]},
            "tolerances": {"position": allowed[0], "first": allowed[1], "second": allowed[2]},
        }
        for index, left, right, t, point, order, g1, closing, degenerate, jump, allowed in columns
    ]


_JOINTS = b'"joints": []'
_CURVE_INDENT = b"    "  # a curve in {"curves": [...]}
_JOINT_INDENT = b"        "  # a joint in its "joints" list, relative to a list of its own


def write_json(stream: BinaryIO, infos: list[CurveInfo]) -> None:
    """``{"curves": [to_dict(info) with its joints, ...]}`` as orjson writes
    it with two-space indents, the joints written as they are measured
    (the same bytes as one orjson.dumps of the whole document)."""
    import orjson

    indent = orjson.OPT_INDENT_2
    if not infos:
        stream.write(orjson.dumps({"curves": []}, option=indent) + b"\n")
        return
    stream.write(b'{\n  "curves": [\n')
    for number, info in enumerate(infos):
        if number:
            stream.write(b",\n")
        head = _CURVE_INDENT + orjson.dumps(to_dict(info), option=indent).replace(b"\n", b"\n" + _CURVE_INDENT)
        if info.joint_count == 0:
            stream.write(head)
            continue
        cut = head.rindex(_JOINTS)
        stream.write(head[:cut] + b'"joints": [\n')
        separator = b""
        for block in info.joint_blocks():
            text = orjson.dumps(_joint_dicts(block), option=indent)  # "[\n  {...},\n  {...}\n]"
            stream.write(separator + _JOINT_INDENT + text[2:-2].replace(b"\n", b"\n" + _JOINT_INDENT))
            separator = b",\n"
        stream.write(b"\n" + _CURVE_INDENT + b"    ]" + head[cut + len(_JOINTS):])
    stream.write(b"\n  ]\n}\n")


def _g(value: float) -> str:
    return f"{value:.12g}"


def _group_row(group: JointGroup) -> tuple[str, str, str]:
    """(where, t, verdict) of a group of joints in the text report."""
    one = group.count == 1
    where = f"joint {group.first}" if one else f"joints {group.first}-{group.last}"
    if group.closing:
        where += " (closing)"
    t = f"t = {_g(group.first_t)}" if one else f"t = {_g(group.first_t)} .. {_g(group.last_t)}"
    order, g1 = _CODES[group.code]
    verdict = _verdict(order, g1)
    if 0 <= order < MAX_ORDER:  # the largest jump of the first discontinuous derivative
        verdict += f"; {('first', 'second')[order]} derivative jumps by up to {group.largest:.3g}"
    return where, t, verdict


def format_text(info: CurveInfo) -> str:
    """The human-readable report of one curve (``info.groups`` needed)."""
    from spline_cli.common.names import coordinate_names

    kind = info.curve_type
    if kind == "cardinal":
        kind += f" (tension {info.tension:g})"
    elif kind == "catmull-rom":
        kind += f" (alpha {info.alpha:g})"
    if info.knots == "x":
        kind += ", over x (--knots x: t is x)"
    axes = coordinate_names(info.dims)
    box = ", ".join(f"{axis} {_g(low)} .. {_g(high)}" for axis, low, high in zip(axes, info.low, info.high,
                                                                                  strict=True))
    lines = [
        f"{info.source}: curve {info.label}",
        f"  type            {kind}",
        f"  ends            {info.ends}",
        f"  control points  {info.control_points}",
        f"  segments        {info.segments}"
        f" ({info.sample_count} samples at {info.samples_per_segment} per segment)",
        f"  bounding box    {box}",
        f"  arc length      {info.length.total:.15g} (estimated error {info.length.error:.1e})"
        if info.length_failure is None else f"  arc length      cannot be computed: {info.length_failure}",
    ]
    if info.joint_count == 0:
        lines.append("  continuity      no joints (a single segment)")
    else:
        if info.groups is None:
            raise ValueError("the text report needs the joints' groups (inspect_curves(groups=True))")
        lowest = info.lowest_order
        count = info.joint_count
        summary = "discontinuous somewhere" if lowest < 0 else f"C{lowest} at every joint"
        summary += f" ({count} joint{'s' if count > 1 else ''}"
        summary += "; C2 is the highest order measured)" if lowest == MAX_ORDER else ")"
        lines.append(f"  continuity      {summary}")
        rows = [_group_row(group) for group in info.groups]
        where_width = max(16, *(len(row[0]) + 2 for row in rows))
        t_width = max(22, *(len(row[1]) + 2 for row in rows))
        lines += [f"    {where:<{where_width}}{t:<{t_width}}{verdict}" for where, t, verdict in rows]
    if info.inside_hull is not None:
        verdict = "yes" if info.inside_hull else "NO"
        lines.append(f"  convex hull     every sample inside the control points' hull: {verdict}")
    return "\n".join(lines) + "\n"
