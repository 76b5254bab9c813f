"""The command line: a thin click layer over the library.

    app.py       the ``spline-cli`` group and ``main`` (the console script)
    params.py    option types, messages on stderr, exit-code mapping
    options.py   the option groups (curve, SVG, sampling) as decorators
    convert.py   ``spline-cli convert``
    commands.py  ``spline-cli info`` and ``spline-cli diff``
    fit.py       ``spline-cli fit``
    helptext.py  the examples at the end of each --help

numpy and the library are imported inside the commands, never at start-up,
and a command's own module only when that command runs (app.py's COMMANDS).
"""

from spline_cli.cli.app import cli, main

__all__ = ["cli", "main"]
