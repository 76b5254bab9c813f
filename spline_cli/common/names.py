"""The names the command line and the library share, in one place.

No numpy here: the click layer imports this at start-up to declare its
choices, and the library checks JSON per-curve options against the same
tuples.
"""

CURVE_TYPES = ("hermite", "cardinal", "catmull-rom", "bspline", "polynomial", "linear", "natural", "monotone")
END_POLICIES = ("open", "double", "clamped", "closed", "zero")
INPUT_FORMATS = ("csv", "json", "svg", "geojson")
OUTPUT_FORMATS = ("csv", "svg", "json")
OVERLAYS = ("control", "points", "tangents", "joints", "curvature")
SVG_STYLES = ("polyline", "path")
