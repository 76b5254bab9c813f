"""The names the command line and the library share, in one place.

No numpy here: the click layer imports this at start-up to declare its
choices, and the library checks JSON per-curve options against the same
tuples.  The curve types are in spline_cli.common.registry.
"""

import os
from types import MappingProxyType

from spline_cli.common.errors import shortened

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

#: The ranges (lowest, highest) of the numeric options, both ends included
#: (docs/reference.md section 8, "Option ranges"); a value outside is a
#: usage error, exit 2.  -n/--samples and a JSON curve's ``samples`` at most
#: the default --max-samples; --tension (and a JSON curve's) well past any
#: useful curve (1 is straight, beyond 2 the segments loop); --width and
#: --height as a drawing's sides, given or worked out from the other's;
#: --max-samples up to 10^15 (counts of samples stay exact in a double).
SAMPLES_RANGE = (1, MAX_SAMPLES)
TENSION_RANGE = (-1000.0, 1000.0)
PIXELS_RANGE = (1, 1_000_000)
MAX_SAMPLES_RANGE = (1, 10**15)
CHUNK_SEGMENTS_RANGE = (1, 1 << 20)
JOBS_RANGE = (0, 1024)
MAX_LISTED_RANGE = (0, 10**9)

END_POLICIES = ("open", "double", "clamped", "closed", "zero")
#: Where the knots lie (--knots): ``uniform`` t_i = i (the type's own
#: parameter), ``x`` t_i = x_i, the first coordinate (a curve y(x)).
KNOTS = ("uniform", "x")
INPUT_FORMATS = ("csv", "json", "svg", "geojson")
#: The formats spline-cli writes as text (and diff reads back).
OUTPUT_FORMATS = ("csv", "svg", "json")
#: Everything convert and spline_cli.write can write: the text formats and
#: the SVG drawing rendered to PNG (writers/png.py).
CONVERT_FORMATS = (*OUTPUT_FORMATS, "png")
#: The formats that are drawings (the --y-up/--y-down, --aspect, --show ... options apply).
DRAWING_FORMATS = ("svg", "png")
#: The output format each file extension of -o names (case-insensitive).
OUTPUT_EXTENSIONS = {f".{fmt}": fmt for fmt in CONVERT_FORMATS}
#: Input formats whose y axis points down (screen coordinates): a drawing
#: of them follows suit unless --y-up says otherwise (docs/reference.md section 6).
Y_DOWN_FORMATS = ("svg",)
#: How a drawing is scaled into --width x --height: equal x and y scales
#: (maps, shapes), or each axis filling its side (charts).
ASPECTS = ("equal", "fill")
OVERLAYS = ("control", "points", "tangents", "joints", "curvature")
SVG_STYLES = ("polyline", "path")

#: The first three coordinate names; the fourth and later are x4, x5, ...
COORDINATE_NAMES = ("x", "y", "z")


def output_format_of(path: str | None) -> str:
    """The output format an output path names: csv for standard output
    (None or ``-``) and for a name without an extension (``-o /dev/null``,
    a named pipe), else the format of its extension.  Any other extension is
    a ValueError naming the formats: ``-o out.png`` never means CSV."""
    if path is None or path == "-":
        return "csv"
    extension = os.path.splitext(path)[1]
    if not extension:
        return "csv"
    fmt = OUTPUT_EXTENSIONS.get(extension.lower())
    if fmt is None:
        raise ValueError(f"{path}: unknown output extension {shortened(extension)} (the formats are"
                         f" {', '.join(OUTPUT_EXTENSIONS)})")
    return fmt


def coordinate_names(dims: int) -> list[str]:
    """Column names for dims coordinates: x, y, z, then x4, x5, ..."""
    return [COORDINATE_NAMES[i] if i < 3 else f"x{i + 1}" for i in range(dims)]

#: spline-cli fit: a turn of the data sharper than this many degrees is a corner (no G1 joint there).
DEFAULT_CORNER_ANGLE = 90.0
