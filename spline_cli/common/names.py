"""The names the command line and the library share, in one place.

No numpy here: the click layer imports this at start-up to declare its
choices, and the library checks JSON per-curve options against the same
tuples.  The curve types are in spline_cli.common.registry.
"""

from types import MappingProxyType

#: The defaults of the curve settings (-t/--type, -e/--ends, --tension,
#: --alpha, --knots, -n/--samples of convert and info, and of
#: spline_cli.build), read-only: ``dict(DEFAULTS)`` is a copy to change.
DEFAULTS = MappingProxyType({"type": "cardinal", "ends": "clamped", "tension": 0.0, "alpha": 0.5, "knots": "uniform",
                             "samples": 16})

#: The limits and sizes whose defaults the command line shows: the most
#: samples convert writes per curve (a billion rows fill a disk) and info
#: checks against the convex hull, segments built and written at a time
#: (the output never depends on it), and info's relative tolerance.
MAX_SAMPLES = 1_000_000_000
INFO_MAX_SAMPLES = 100_000_000
CHUNK_SEGMENTS = 4096
CONTINUITY_TOLERANCE = 1e-9

END_POLICIES = ("open", "double", "clamped", "closed", "zero")
#: Where the knots lie (--knots): ``uniform`` t_i = i (the type's own
#: parameter), ``x`` t_i = x_i, the first coordinate (a curve y(x)).
KNOTS = ("uniform", "x")
INPUT_FORMATS = ("csv", "json", "svg", "geojson")
OUTPUT_FORMATS = ("csv", "svg", "json")
OVERLAYS = ("control", "points", "tangents", "joints", "curvature")
SVG_STYLES = ("polyline", "path")

#: The first three coordinate names; the fourth and later are x4, x5, ...
COORDINATE_NAMES = ("x", "y", "z")


def coordinate_names(dims: int) -> list[str]:
    """Column names for dims coordinates: x, y, z, then x4, x5, ..."""
    return [COORDINATE_NAMES[i] if i < 3 else f"x{i + 1}" for i in range(dims)]
