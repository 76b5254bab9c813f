"""spline-cli: control points in, Hermite / cardinal / B-spline / Catmull-Rom /
polynomial / linear curves out, as CSV, JSON or SVG.

The library is usable without the command line: see ``spline_cli.readers``,
``spline_cli.curves``, ``spline_cli.sampling`` and ``spline_cli.writers``.
"""

__version__ = "1.0.0"
