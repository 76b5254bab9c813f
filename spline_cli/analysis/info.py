"""What a curve really is (issue 5: ``spline-cli info``).

Everything is measured on the built curve through the curve protocol
(spline_cli.model.curve: derivatives with respect to t, bounding box, arc
length), so one implementation serves every curve type:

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
  control points (the lecture's convex hull containment).

Comparisons use a tolerance relative to the curve's size (the diagonal of
its bounding box, for derivatives per unit of the parameter), plus a few
units in the last place of the coordinates' magnitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.control import ControlCurve
from spline_cli.model.curve import ArcLength, Curve
from spline_cli.model.numerics import norms

#: Relative tolerance of the continuity and convex hull verdicts.
DEFAULT_TOLERANCE = 1e-9
#: Highest derivative order the continuity check measures (the lecture's C2).
MAX_ORDER = 2
#: Units in the last place allowed on top of the relative tolerance.
ULPS = 64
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
        low = np.minimum(low, control.min(axis=0))
        high = np.maximum(high, control.max(axis=0))
        size = float(norms((high - low)[None, :])[0])
        magnitude = float(max(np.max(np.abs(low)), np.max(np.abs(high))))
        if size == 0.0:
            size = magnitude if magnitude > 0.0 else 1.0
        segments = curve.segment_count
        span = float(np.sum(curve.steps()))
        if not span > 0.0:
            span = float(segments)
        speed = size / span
        return cls(size, magnitude, speed, speed * segments / span)

    def position_tolerance(self, tolerance: float) -> float:
        return tolerance * self.size + ULPS * _EPS * self.magnitude


# ---------------------------------------------------------------- continuity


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
        """``C2``, ``C1``, ``C0``, ``C0 G1`` (G1 where not C1), ``C1, not G1`` or
        ``discontinuous``."""
        if self.order < 0:
            return "discontinuous"
        text = f"C{self.order}"
        if self.order == 0 and self.g1:
            text += " G1"
        elif self.order >= 1 and not self.g1:
            text += ", not G1 (zero tangent)"
        return text


def joint_continuity(curve: Curve, scale: Scale, tolerance: float = DEFAULT_TOLERANCE) -> list[Joint]:
    """Measure every joint of the curve (interior ones, and the closing one)."""
    segments = curve.segment_count
    left = np.arange(segments - 1)
    right = left + 1
    if curve.closed and segments >= 1:
        left = np.append(left, segments - 1)
        right = np.append(right, 0)
    if left.size == 0:
        return []
    steps = curve.steps()
    degenerate = (steps[left] == 0.0) | (steps[right] == 0.0)
    ones, zeros = np.ones(left.size), np.zeros(left.size)
    with np.errstate(all="ignore"):
        ends = [curve.derivative(left, ones, k) for k in range(MAX_ORDER + 1)]
        starts = [curve.derivative(right, zeros, k) for k in range(MAX_ORDER + 1)]
    jumps = [norms(starts[k] - ends[k]) for k in range(MAX_ORDER + 1)]
    floors = (scale.position_tolerance(tolerance), tolerance * scale.speed, tolerance * scale.acceleration)
    tolerances = [np.full(left.size, floors[0])]
    for k in (1, 2):
        largest = np.maximum(norms(ends[k]), norms(starts[k]))
        tolerances.append(np.maximum(tolerance * largest, floors[k]))
    order = np.full(left.size, MAX_ORDER)
    for k in range(MAX_ORDER, -1, -1):
        order = np.where(jumps[k] > tolerances[k], k - 1, order)
    g1 = _same_direction(ends[1], starts[1], tolerances[1]) & (jumps[0] <= tolerances[0])
    breaks = np.asarray(curve.breaks, dtype=float)
    closing = right == 0
    index = np.where(closing, segments, right)
    columns = zip(
        index.tolist(), left.tolist(), right.tolist(), breaks[index].tolist(), list(starts[0]),
        order.tolist(), g1.tolist(), np.stack(jumps, axis=1).tolist(), np.stack(tolerances, axis=1).tolist(),
        closing.tolist(), degenerate.tolist(), strict=True,
    )
    return [
        Joint(joint, before, after, t, point, k, same, tuple(jump), tuple(allowed), last, zero_length)
        for joint, before, after, t, point, k, same, jump, allowed, last, zero_length in columns
    ]


def continuity(curve: Curve, control: np.ndarray | None = None,
               tolerance: float = DEFAULT_TOLERANCE) -> list[Joint]:
    """joint_continuity with the scale taken from the curve (and its control
    points, if given): the entry point for a curve built in Python."""
    low, high = curve.bounding_box()
    points = np.asarray(control, dtype=float) if control is not None else low[None, :]
    return joint_continuity(curve, Scale.of(curve, low, high, points), tolerance)


def _same_direction(first: np.ndarray, second: np.ndarray, tolerance: np.ndarray) -> np.ndarray:
    """Both vectors non-zero (above tolerance) and parallel, same sense: the
    smaller one's component across the other's direction is within tolerance."""
    n1, n2 = norms(first), norms(second)
    nonzero = (n1 > tolerance) & (n2 > tolerance)
    with np.errstate(all="ignore"):
        e1 = first / np.where(n1 == 0.0, 1.0, n1)[:, None]
        e2 = second / np.where(n2 == 0.0, 1.0, n2)[:, None]
        across = np.minimum(n1, n2) * norms(e1 - e2)
        same_sense = np.sum(e1 * e2, axis=1) > 0.0
    return nonzero & same_sense & (across <= tolerance)


# ---------------------------------------------------------------- convex hull


def inside_convex_hull(samples: np.ndarray, control: np.ndarray, tolerance: float) -> bool:
    """Whether every sample lies in the convex hull of the control points,
    allowing a distance of ``tolerance`` (absolute).

    2-D: the hull by Andrew's monotone chain, then every sample against every
    edge.  Higher dimensions: a point is in the hull if and only if it is a
    weighted average of the points with non-negative weights (the lecture's
    argument), found by non-negative least squares per sample.
    """
    samples = np.asarray(samples, dtype=float)
    control = np.unique(np.asarray(control, dtype=float), axis=0)
    # Centre and scale to about [-1, 1]: no overflow for huge coordinates.
    low, high = control.min(axis=0), control.max(axis=0)
    centre = low / 2.0 + high / 2.0
    scale = float(np.max(high / 2.0 - low / 2.0))
    if not scale > 0.0:
        scale = float(max(np.max(np.abs(centre)), 1.0))
    samples, control, tolerance = (samples - centre) / scale, (control - centre) / scale, tolerance / scale
    if control.shape[1] == 2:
        return _inside_hull_2d(samples, control, tolerance)
    return _inside_hull_nnls(samples, control, tolerance)


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Vertices of the convex hull, counter-clockwise (Andrew's monotone chain)."""
    order = np.lexsort((points[:, 1], points[:, 0]))
    ordered = [tuple(point) for point in points[order]]
    if len(ordered) <= 2:
        return np.array(ordered)

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def chain(sequence):
        hull: list = []
        for point in sequence:
            while len(hull) >= 2 and cross(hull[-2], hull[-1], point) <= 0.0:
                hull.pop()
            hull.append(point)
        return hull

    lower, upper = chain(ordered), chain(reversed(ordered))
    return np.array(lower[:-1] + upper[:-1])


def _inside_hull_2d(samples: np.ndarray, control: np.ndarray, tolerance: float) -> bool:
    hull = convex_hull_2d(control)
    if len(hull) == 1:
        return bool(np.all(norms(samples - hull[0]) <= tolerance))
    if len(hull) == 2:  # all points on one line: distance to the segment
        start, direction = hull[0], hull[1] - hull[0]
        along = np.clip(((samples - start) @ direction) / (direction @ direction), 0.0, 1.0)
        return bool(np.all(norms(samples - (start + along[:, None] * direction)) <= tolerance))
    edges = np.roll(hull, -1, axis=0) - hull
    lengths = norms(edges)
    for corner, edge, length in zip(hull, edges, lengths, strict=True):
        # signed distance to the edge's line, positive inside (counter-clockwise hull)
        inside = (edge[0] * (samples[:, 1] - corner[1]) - edge[1] * (samples[:, 0] - corner[0])) / length
        if np.any(inside < -tolerance):
            return False
    return True


def _inside_hull_nnls(samples: np.ndarray, control: np.ndarray, tolerance: float) -> bool:
    """min |[P; s 1] w - [x; s]| over w >= 0 is 0 exactly when x is in the hull;
    s (the points' spread) makes the weight-sum row commensurate."""
    spread = float(np.max(np.ptp(control, axis=0))) or 1.0
    matrix = np.vstack([control.T, np.full(control.shape[0], spread)])
    passive: np.ndarray | None = None
    for sample in samples:
        target = np.append(sample, spread)
        residual, passive = _nnls(matrix, target, passive)
        if residual > tolerance:
            return False
    return True


def _nnls(matrix: np.ndarray, target: np.ndarray, start: np.ndarray | None) -> tuple[float, np.ndarray]:
    """Lawson-Hanson non-negative least squares: (residual norm, passive set).

    ``start``: a passive set to try first (the previous sample's: consecutive
    samples usually lie in the same few points' hull).
    """
    columns = matrix.shape[1]
    limit = 10.0 * _EPS * float(np.abs(matrix).sum(axis=0).max()) * max(matrix.shape)
    weights = np.zeros(columns)
    passive = np.zeros(columns, dtype=bool)
    if start is not None and start.any():
        trial = np.zeros(columns)
        trial[start] = np.linalg.lstsq(matrix[:, start], target, rcond=None)[0]
        if np.all(trial[start] > 0.0):
            weights, passive = trial, start.copy()
    for _ in range(3 * columns):
        gradient = matrix.T @ (target - matrix @ weights)
        candidates = ~passive & (gradient > limit)
        if not candidates.any():
            break
        passive[np.argmax(np.where(candidates, gradient, -np.inf))] = True
        while True:
            trial = np.zeros(columns)
            trial[passive] = np.linalg.lstsq(matrix[:, passive], target, rcond=None)[0]
            if np.all(trial[passive] > 0.0):
                weights = trial
                break
            blocking = passive & (trial <= 0.0)
            step = np.min(weights[blocking] / (weights[blocking] - trial[blocking]))
            weights = weights + step * (trial - weights)
            passive &= weights > limit
            weights[~passive] = 0.0
    return float(norms((matrix @ weights - target)[None, :])[0]), passive


# ---------------------------------------------------------------- the report


@dataclass
class CurveInfo:
    """Everything ``spline-cli info`` says about one curve."""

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
    joints: list[Joint] = field(default_factory=list)
    inside_hull: bool | None = None
    tolerance: float = DEFAULT_TOLERANCE

    @property
    def sample_count(self) -> int:
        return self.segments * self.samples_per_segment + 1

    @property
    def lowest_order(self) -> int | None:
        return min((joint.order for joint in self.joints), default=None)


def inspect_curve(
    control: ControlCurve,
    curve: Curve,
    curve_type: str,
    ends: str,
    tension: float = 0.0,
    alpha: float = 0.5,
    samples_per_segment: int = 16,
    label: Any = None,
    tolerance: float = DEFAULT_TOLERANCE,
) -> CurveInfo:
    """Measure a built curve (``curve``, from ``curves.build``) of ``control``."""
    from spline_cli.sampling.uniform import sample

    points = np.asarray(control.points, dtype=float)
    # Overflow in a measurement shows as inf / null in the report, not as warnings.
    with np.errstate(all="ignore"):
        low, high = curve.bounding_box()
        scale = Scale.of(curve, low, high, points)
        inside = None
        if curve_type == "bspline":
            inside = inside_convex_hull(sample(curve, samples_per_segment), points,
                                        scale.position_tolerance(tolerance))
        length = curve.arc_length()
        joints = joint_continuity(curve, scale, tolerance)
    return CurveInfo(
        label=label if label is not None else control.curve_id,
        source=control.source,
        curve_type=curve_type,
        ends=ends,
        tension=tension,
        alpha=alpha,
        control_points=points.shape[0],
        segments=curve.segment_count,
        samples_per_segment=samples_per_segment,
        dims=curve.dims,
        closed=curve.closed,
        low=low,
        high=high,
        length=length,
        joints=joints,
        inside_hull=inside,
        tolerance=tolerance,
    )


def inspect_curves(curves: list[ControlCurve], options: Any, tolerance: float = DEFAULT_TOLERANCE,
                   max_samples: int | None = None) -> list[CurveInfo]:
    """Build and measure every curve with convert's option precedence
    (``options``: a pipeline.ConvertOptions); errors name file, line and curve."""
    from spline_cli.curves.plan import build
    from spline_cli.pipeline.convert import resolve

    several = len(curves) > 1
    infos = []
    for index, control in enumerate(curves):
        label = control.curve_id if control.curve_id is not None else index
        try:
            spec, samples = resolve(control, options)
            curve = build(control, spec)
            limit = max_samples if max_samples is not None else getattr(options, "max_samples", None)
            total = curve.segment_count * samples + 1
            if spec.curve_type == "bspline" and limit is not None and total > limit:
                raise DataError(f"{total:,} samples to check against the convex hull; raise --max-samples")
            info = inspect_curve(control, curve, spec.curve_type, spec.ends, spec.tension, spec.alpha,
                                 samples, label, tolerance)
        except DataError as error:
            if several:
                error.message = f"curve {label!r}: {error.message}"
            raise error.located(control.source, control.line) from None
        infos.append(info)
    return infos


def _number(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def to_dict(info: CurveInfo) -> dict[str, Any]:
    """The JSON form of one curve's report (see ``spline-cli info --json``)."""
    result: dict[str, Any] = {
        "source": info.source,
        "id": info.label,
        "type": info.curve_type,
        "ends": info.ends,
    }
    if info.curve_type == "cardinal":
        result["tension"] = info.tension
    if info.curve_type == "catmull-rom":
        result["alpha"] = info.alpha
    result.update(
        {
            "closed": info.closed,
            "dims": info.dims,
            "control_points": info.control_points,
            "segments": info.segments,
            "samples_per_segment": info.samples_per_segment,
            "samples": info.sample_count,
            "bounding_box": {"min": [_number(v) for v in info.low], "max": [_number(v) for v in info.high]},
            "arc_length": _number(info.length.total),
            "arc_length_error": _number(info.length.error),
            "tolerance": info.tolerance,
            "continuity": {
                "lowest": info.lowest_order,
                "g1_everywhere": all(joint.g1 for joint in info.joints),
                "joints": [_joint_dict(joint) for joint in info.joints],
            },
            "inside_convex_hull": info.inside_hull,
        }
    )
    return result


def _joint_dict(joint: Joint) -> dict[str, Any]:
    return {
        "joint": joint.index,
        "segments": [joint.left, joint.right],
        "t": joint.t,
        "point": [_number(v) for v in joint.point],
        "order": joint.order,
        "continuity": f"C{joint.order}" if joint.order >= 0 else None,
        "g1": joint.g1,
        "closing": joint.closing,
        "degenerate": joint.degenerate,
        "jumps": {name: _number(value) for name, value in zip(("position", "first", "second"), joint.jumps,
                                                               strict=True)},
        "tolerances": {name: _number(value) for name, value in zip(("position", "first", "second"),
                                                                    joint.tolerances, strict=True)},
    }


def _g(value: float) -> str:
    return f"{value:.12g}"


def _joint_groups(joints: list[Joint]) -> list[list[Joint]]:
    """Consecutive joints with the same verdict."""
    groups: list[list[Joint]] = []
    for joint in joints:
        if groups and groups[-1][-1].verdict == joint.verdict and not joint.closing:
            groups[-1].append(joint)
        else:
            groups.append([joint])
    return groups


def _jump_note(joints: list[Joint]) -> str:
    """For C0 and C1 joints: the largest jump of the first discontinuous derivative."""
    order = joints[0].order
    if order < 0 or order >= MAX_ORDER:
        return ""
    largest = max(joint.jumps[order + 1] for joint in joints)
    name = ("first", "second")[order]
    return f"; {name} derivative jumps by up to {largest:.3g}"


def format_text(info: CurveInfo) -> str:
    """The human-readable report of one curve."""
    from spline_cli.common.names import coordinate_names

    kind = info.curve_type
    if kind == "cardinal":
        kind += f" (tension {info.tension:g})"
    elif kind == "catmull-rom":
        kind += f" (alpha {info.alpha:g})"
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
        f"  arc length      {info.length.total:.15g} (estimated error {info.length.error:.1e})",
    ]
    if not info.joints:
        lines.append("  continuity      no joints (a single segment)")
    else:
        lowest = info.lowest_order
        summary = "discontinuous somewhere" if lowest < 0 else f"C{lowest} at every joint"
        summary += f" ({len(info.joints)} joint{'s' if len(info.joints) > 1 else ''}"
        summary += "; C2 is the highest order measured)" if lowest == MAX_ORDER else ")"
        lines.append(f"  continuity      {summary}")
        rows = []
        for group in _joint_groups(info.joints):
            first, last = group[0], group[-1]
            where = f"joint {first.index}" if len(group) == 1 else f"joints {first.index}-{last.index}"
            if first.closing:
                where += " (closing)"
            t = f"t = {_g(first.t)}" if len(group) == 1 else f"t = {_g(first.t)} .. {_g(last.t)}"
            rows.append((where, t, f"{first.verdict}{_jump_note(group)}"))
        where_width = max(16, *(len(row[0]) + 2 for row in rows))
        t_width = max(22, *(len(row[1]) + 2 for row in rows))
        lines += [f"    {where:<{where_width}}{t:<{t_width}}{verdict}" for where, t, verdict in rows]
    if info.inside_hull is not None:
        verdict = "yes" if info.inside_hull else "NO"
        lines.append(f"  convex hull     every sample inside the control points' hull: {verdict}")
    return "\n".join(lines) + "\n"
