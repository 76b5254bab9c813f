"""spline-cli: control points in, Hermite / cardinal / B-spline / Catmull-Rom /
natural / monotone / polynomial / linear curves out, as CSV, JSON or SVG.

The command line is ``spline-cli`` (spline_cli.cli).  From Python, the
public API is the names in ``__all__``; everything else is private::

    build(points, type, ends, tension, alpha, tangents) -> Spline
    Spline      sample(n), sample_spacing(d), sample_tolerance(e),
                evaluate, derivative, curvature (at t, or at segment and u),
                arc_length(), bounding_box(), bezier(),
                segment_count, breaks, dims, closed, ...
    read(source, format) -> [ControlPoints]     ControlPoints.build(...) -> Spline
    write(target, curves, format)               CSV / JSON / SVG, as convert writes them
    DataError   what every bad input raises
    CURVE_TYPES, END_POLICIES, DEFAULTS         the names and defaults of the options

>>> import spline_cli
>>> spline_cli.build([[0, 0], [1, 2], [3, 1], [4, 3]], type="bspline").sample(16).shape
(81, 2)

The names load on first use (PEP 562), so that ``import spline_cli`` (and
``spline-cli --version``) imports neither numpy nor click.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "1.0.0"

__all__ = [
    "CURVE_TYPES",
    "DEFAULTS",
    "END_POLICIES",
    "ControlPoints",
    "DataError",
    "Spline",
    "build",
    "read",
    "write",
]

#: Where each public name lives.
_HOMES = {
    "CURVE_TYPES": "spline_cli.common.registry",
    "DEFAULTS": "spline_cli.common.names",
    "END_POLICIES": "spline_cli.common.names",
    "DataError": "spline_cli.common.errors",
    "ControlPoints": "spline_cli._api",
    "Spline": "spline_cli._api",
    "build": "spline_cli._api",
    "read": "spline_cli._api",
    "write": "spline_cli._api",
}

if TYPE_CHECKING:
    from spline_cli._api import ControlPoints, Spline, build, read, write
    from spline_cli.common.errors import DataError
    from spline_cli.common.names import DEFAULTS, END_POLICIES
    from spline_cli.common.registry import CURVE_TYPES


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(home), name)
    globals()[name] = value  # loaded once
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
