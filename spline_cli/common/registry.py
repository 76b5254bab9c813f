"""One record per curve type: the facts that --help, the error messages,
the builders and the test suites all read (docs/reference.md sections 2-3).

No numpy here: the click layer reads the registry at start-up.  Each record
names the module that builds the type (``spline_cli.curves.<module>``, whose
``plan(curve, spec)`` turns control points into a curve plan); adding a curve
type is that one module plus its record below.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from spline_cli.common.names import END_POLICIES, KNOTS

#: Segments for n points under each end policy, as n + offset.
WINDOW_SEGMENTS = {"open": -3, "double": -1, "clamped": -1, "closed": 0, "zero": -1}
PAIR_SEGMENTS = {"open": -1, "double": -1, "clamped": -1, "closed": 0, "zero": -1}
#: With --knots x, closed means periodic in x: the last point repeats the
#: first one a period later, so n points give n - 1 segments.
OVER_X_WINDOW_SEGMENTS = {**WINDOW_SEGMENTS, "closed": -1}
OVER_X_PAIR_SEGMENTS = {**PAIR_SEGMENTS, "closed": -1}
_NO_LOOP = ("{name} with --knots x cannot be closed: a curve y(x) does not loop back (natural and cardinal read"
            " --ends closed over x as periodic)")


@dataclass(frozen=True)
class CurveType:
    """What a curve type is, apart from its mathematics.

    summary: the --help line (continuity, interpolating or not, how built);
    module: the builder, spline_cli.curves.<module>;
    segments: n + offset segments for n points, per allowed end policy;
    refused: the end policies it does not take, each with its reason;
    parameters: the options it reads besides the points (tension, alpha,
    tangents);
    over_x: with ``--knots x`` (the knots at the first coordinate, a curve
    y(x)), n + offset segments per allowed end policy, or None: the type
    refuses --knots x;
    over_x_refused: why, with --knots x: the type (key ``knots``), or an end
    policy it takes with uniform knots.
    """

    name: str
    summary: str
    module: str
    segments: dict[str, int]
    refused: dict[str, str] = field(default_factory=dict)
    parameters: tuple[str, ...] = ()
    over_x: dict[str, int] | None = None
    over_x_refused: dict[str, str] = field(default_factory=dict)

    @property
    def ends(self) -> tuple[str, ...]:
        """The end policies this type takes (with uniform knots), in the order of END_POLICIES."""
        return self.ends_with("uniform")

    @property
    def knots(self) -> tuple[str, ...]:
        """The knot placements this type takes, in the order of KNOTS."""
        return KNOTS if self.over_x is not None else ("uniform",)

    def ends_with(self, knots: str) -> tuple[str, ...]:
        """The end policies this type takes with ``knots``."""
        table = self.offsets(knots)
        return tuple(policy for policy in END_POLICIES if policy in table)

    def offsets(self, knots: str = "uniform") -> dict[str, int]:
        """n + offset segments per end policy with ``knots`` (empty: refused)."""
        if knots == "x":
            return self.over_x or {}
        return self.segments

    def minimum_points(self, ends: str, knots: str = "uniform") -> int:
        """Fewest control points under an end policy: 3 to close a loop, a
        whole window of four for ``open`` four-point types, else 2."""
        if ends == "closed":
            return 3
        return max(2, 1 - self.offsets(knots)[ends])

    def segment_count(self, ends: str, points: int, knots: str = "uniform") -> int:
        """Number of segments for ``points`` control points (closed over x:
        n - 1, the last point repeating the first one period later)."""
        return points + self.offsets(knots)[ends]


def _zero_refused(name: str, note: str = "") -> str:
    allowed = ", ".join(kind for kind, record in TYPES.items() if "zero" in record.segments)
    return f"--ends zero (zero end tangents) applies to {allowed}, not {name}{note}"


_NO_ZERO = {"zero": ""}  # the message is built from the registry (see refusal)

TYPES: dict[str, CurveType] = {
    record.name: record
    for record in (
        CurveType("hermite", "interpolating, C1: p_k, p_k+1 and their tangents dx,dy from the input", "hermite",
                  {k: v for k, v in PAIR_SEGMENTS.items() if k != "zero"},
                  {"zero": " (it takes its tangents from the input)"}, ("tangents",),
                  {k: v for k, v in PAIR_SEGMENTS.items() if k not in ("closed", "zero")},
                  {"closed": _NO_LOOP.format(name="hermite")}),
        CurveType("cardinal", "interpolating, C1: tangents s(p_k+1 - p_k-1), s = (1-t)/2, t = --tension",
                  "cardinal", WINDOW_SEGMENTS, parameters=("tension",), over_x=OVER_X_WINDOW_SEGMENTS),
        CurveType("catmull-rom", "interpolating, C1: knots spaced |p_i+1 - p_i|^alpha (--alpha)", "catmull_rom",
                  WINDOW_SEGMENTS, parameters=("alpha",),
                  over_x_refused={"knots": " (it spaces its knots by --alpha)"}),
        CurveType("bspline", "approximating, C2: uniform cubic B-spline, stays in the convex hull", "bspline",
                  {"open": -3, "double": -1, "clamped": 1, "closed": 0}, _NO_ZERO,
                  over_x_refused={"knots": " (a uniform B-spline does not pass through its points)"}),
        CurveType("polynomial", "interpolating, C-infinity: the direct approach, one polynomial of degree n-1",
                  "polynomial", {k: v for k, v in PAIR_SEGMENTS.items() if k not in ("closed", "zero")},
                  {"closed": "polynomial cannot be closed: the direct approach has no loop (use another --ends)",
                   "zero": ""},
                  over_x_refused={"knots": " (the direct approach's nodes are t_i = i)"}),
        CurveType("linear", "interpolating, C0: straight segments from point to point", "linear",
                  {k: v for k, v in PAIR_SEGMENTS.items() if k != "zero"}, _NO_ZERO,
                  over_x={k: v for k, v in PAIR_SEGMENTS.items() if k not in ("closed", "zero")},
                  over_x_refused={"closed": _NO_LOOP.format(name="linear")}),
        CurveType("natural", "interpolating, C2: the natural cubic spline (one global solve)", "natural",
                  PAIR_SEGMENTS, over_x=OVER_X_PAIR_SEGMENTS),
        CurveType("monotone", "interpolating, C1 in x: Fritsch-Carlson (scipy's PCHIP), y(x)\n"
                  "never overshoots the data; x must increase strictly", "monotone",
                  {k: v for k, v in PAIR_SEGMENTS.items() if k != "closed"},
                  {"closed": "monotone cannot be closed: it is a function of x, which cannot loop"
                             " (use another --ends)"},
                  over_x={k: v for k, v in PAIR_SEGMENTS.items() if k != "closed"}),
    )
}
CURVE_TYPES = tuple(TYPES)


def _knots_refused(name: str, note: str) -> str:
    allowed = ", ".join(kind for kind, record in TYPES.items() if record.over_x is not None)
    return f"--knots x (knots at the first coordinate) applies to {allowed}, not {name}{note}"


def refusal(curve_type: str, ends: str, knots: str = "uniform") -> str | None:
    """Why ``curve_type`` does not take the end policy ``ends`` with ``knots``
    (default uniform), or None if it does."""
    record = TYPES[curve_type]
    if knots == "x" and record.over_x is None:
        return _knots_refused(curve_type, record.over_x_refused.get("knots", ""))
    if ends in record.offsets(knots):
        return None
    if knots == "x" and ends in record.segments:  # taken with uniform knots only
        return record.over_x_refused.get(ends) or f"{curve_type} with --knots x does not take --ends {ends}"
    reason = record.refused.get(ends, "")
    if ends == "zero":
        return _zero_refused(curve_type, reason)
    return reason or f"{curve_type} does not take --ends {ends}"
