"""One record per curve type: the facts that --help, the error messages,
the builders and the test suites all read (docs/reference.md sections 2-3).

No numpy here: the click layer reads the registry at start-up.  Each record
names the module that builds the type (``spline_cli.curves.<module>``, whose
``plan(curve, spec)`` turns control points into a curve plan); adding a curve
type is that one module plus its record below.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from spline_cli.common.names import END_POLICIES

#: Segments for n points under each end policy, as n + offset.
WINDOW_SEGMENTS = {"open": -3, "double": -1, "clamped": -1, "closed": 0, "zero": -1}
PAIR_SEGMENTS = {"open": -1, "double": -1, "clamped": -1, "closed": 0, "zero": -1}


@dataclass(frozen=True)
class CurveType:
    """What a curve type is, apart from its mathematics.

    summary: the --help line (continuity, interpolating or not, how built);
    module: the builder, spline_cli.curves.<module>;
    segments: n + offset segments for n points, per allowed end policy;
    refused: the end policies it does not take, each with its reason;
    parameters: the options it reads besides the points (tension, alpha,
    tangents).
    """

    name: str
    summary: str
    module: str
    segments: dict[str, int]
    refused: dict[str, str] = field(default_factory=dict)
    parameters: tuple[str, ...] = ()

    @property
    def ends(self) -> tuple[str, ...]:
        """The end policies this type takes, in the order of END_POLICIES."""
        return tuple(policy for policy in END_POLICIES if policy in self.segments)

    def minimum_points(self, ends: str) -> int:
        """Fewest control points under an end policy: 3 to close a loop, a
        whole window of four for ``open`` four-point types, else 2."""
        if ends == "closed":
            return 3
        return max(2, 1 - self.segments[ends])

    def segment_count(self, ends: str, points: int) -> int:
        """Number of segments for ``points`` control points."""
        return points + self.segments[ends]


def _zero_refused(name: str, note: str = "") -> str:
    allowed = ", ".join(kind for kind, record in TYPES.items() if "zero" in record.segments)
    return f"--ends zero (zero end tangents) applies to {allowed}, not {name}{note}"


_NO_ZERO = {"zero": ""}  # the message is built from the registry (see refusal)

TYPES: dict[str, CurveType] = {
    record.name: record
    for record in (
        CurveType("hermite", "interpolating, C1: p_k, p_k+1 and their tangents dx,dy from the input", "hermite",
                  {k: v for k, v in PAIR_SEGMENTS.items() if k != "zero"},
                  {"zero": " (it takes its tangents from the input)"}, ("tangents",)),
        CurveType("cardinal", "interpolating, C1: tangents s(p_k+1 - p_k-1), s = (1-t)/2, t = --tension",
                  "cardinal", WINDOW_SEGMENTS, parameters=("tension",)),
        CurveType("catmull-rom", "interpolating, C1: knots spaced |p_i+1 - p_i|^alpha (--alpha)", "catmull_rom",
                  WINDOW_SEGMENTS, parameters=("alpha",)),
        CurveType("bspline", "approximating, C2: uniform cubic B-spline, stays in the convex hull", "bspline",
                  {"open": -3, "double": -1, "clamped": 1, "closed": 0}, _NO_ZERO),
        CurveType("polynomial", "interpolating, C-infinity: the direct approach, one polynomial of degree n-1",
                  "polynomial", {k: v for k, v in PAIR_SEGMENTS.items() if k not in ("closed", "zero")},
                  {"closed": "polynomial cannot be closed: the direct approach has no loop (use another --ends)",
                   "zero": ""}),
        CurveType("linear", "interpolating, C0: straight segments from point to point", "linear",
                  {k: v for k, v in PAIR_SEGMENTS.items() if k != "zero"}, _NO_ZERO),
        CurveType("natural", "interpolating, C2: the natural cubic spline (one global solve)", "natural",
                  PAIR_SEGMENTS),
        CurveType("monotone", "interpolating, C1 in x: Fritsch-Carlson (scipy's PCHIP), y(x)\n"
                  "never overshoots the data; x must increase strictly", "monotone",
                  {k: v for k, v in PAIR_SEGMENTS.items() if k != "closed"},
                  {"closed": "monotone cannot be closed: it is a function of x, which cannot loop"
                             " (use another --ends)"}),
    )
}
CURVE_TYPES = tuple(TYPES)


def refusal(curve_type: str, ends: str) -> str | None:
    """Why ``curve_type`` does not take the end policy ``ends``, or None if it does."""
    record = TYPES[curve_type]
    if ends in record.segments:
        return None
    reason = record.refused.get(ends, "")
    if ends == "zero":
        return _zero_refused(curve_type, reason)
    return reason or f"{curve_type} does not take --ends {ends}"
