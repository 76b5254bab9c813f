"""The option groups commands declare, each as one decorator that hands the
command the group's values as one dict (no numpy here):

    curve_options     -t/--type, --tension, --alpha, --knots, -e/--ends, -n/--samples
                      as ``settings`` (ConvertOptions.settings), and --from
                      as ``input_format``; convert and info
    svg_options       --y-up/--y-down, --aspect, --show, --svg-style, --stroke,
                      --stroke-width, --width, --height, --background as
                      ``svg`` (the fields of writers.sampled.SvgOptions);
                      convert (SVG and PNG output)
    sampling_options  --spacing, --tolerance as ``sampling`` (the fields of
                      ConvertOptions); convert (fit: SAMPLING's --spacing
                      and its own --sample-tolerance)
    column_options    --columns, --tangent-columns, --id-column as
                      ``columns`` (read with ``column_choice``); convert, info and fit

A group's options appear in --help in the order declared here.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

import click

from spline_cli.cli.params import BoundedInt, Choice, Colour, ColumnList, FiniteFloat, ShowList
from spline_cli.common.columns import ColumnChoice
from spline_cli.common.names import (
    ASPECTS,
    DEFAULTS,
    END_POLICIES,
    INPUT_FORMATS,
    KNOTS,
    MAX_SAMPLES,
    MAX_SAMPLES_RANGE,
    PIXELS_RANGE,
    SAMPLES_RANGE,
    SVG_STYLES,
    TENSION_RANGE,
)
from spline_cli.common.registry import CURVE_TYPES, TYPES

Command = TypeVar("Command", bound=Callable[..., Any])


def option_group(keyword: str, options: dict[str, Callable[[Command], Command]]) -> Callable[[Command], Command]:
    """A decorator that declares ``options`` on a command, in this order, and
    hands the command their values as one dict, the keyword argument
    ``keyword``.  The keys of ``options`` are the options' parameter names."""

    def decorate(command: Command) -> Command:
        @functools.wraps(command)
        def gathered(*args: Any, **kwargs: Any) -> Any:
            kwargs[keyword] = {name: kwargs.pop(name) for name in options}
            return command(*args, **kwargs)

        for option in reversed(options.values()):
            gathered = option(gathered)
        return gathered

    return decorate


#: The options that say which curve to build (the settings a JSON curve may also give), shared by convert and info.
CURVE_SETTINGS = {
    "type": click.option("-t", "--type", type=Choice(CURVE_TYPES), default=DEFAULTS["type"], show_default=True,
                         help="Curve type (listed in spline-cli convert --help)."),
    "tension": click.option("--tension", type=FiniteFloat(*TENSION_RANGE), default=DEFAULTS["tension"],
                            show_default=True,
                            help="Cardinal tension t: 0 is Catmull-Rom, 1 straight segments, negative loosens."),
    "alpha": click.option("--alpha", type=FiniteFloat(0.0, 1.0), default=DEFAULTS["alpha"], show_default=True,
                          help="Catmull-Rom knot exponent: 0 uniform, 0.5 centripetal, 1 chordal."),
    "knots": click.option("--knots", type=Choice(KNOTS), default=DEFAULTS["knots"], show_default=True,
                          help="Where the knots lie: uniform (t = 0, 1, 2, ...), or x, the first coordinate: the"
                               " curve y(x) for data with uneven x ("
                               + ", ".join(name for name, record in TYPES.items() if record.over_x is not None)
                               + ")."),
    "ends": click.option("-e", "--ends", type=Choice(END_POLICIES), default=DEFAULTS["ends"], show_default=True,
                         help="End policy (listed in spline-cli convert --help)."),
    "samples": click.option("-n", "--samples", type=BoundedInt(*SAMPLES_RANGE), default=DEFAULTS["samples"],
                            show_default=True,
                            help="Samples per segment N: a curve of S segments gives S*N+1 points."),
}
INPUT_FORMAT = click.option("--from", "input_format", type=Choice(INPUT_FORMATS),
                            help="Input format (default: from the extension, stdin is sniffed).")
#: The options convert and fit (and info, diff for --debug) declare alike.
OUTPUT = click.option("-o", "--output", type=click.Path(dir_okay=False, allow_dash=True),
                      help="Output file; '-' or none is standard output.")
PRECISION = click.option("--precision", type=BoundedInt(0, 17),
                         help="Round to this many digits after the decimal point (default: exact round trip).")
MAX_SAMPLES_OPTION = click.option("--max-samples", type=BoundedInt(*MAX_SAMPLES_RANGE), default=MAX_SAMPLES,
                                  show_default=True, help="Refuse a curve that would give more samples than this.")
DEBUG = click.option("--debug", is_flag=True, help="Show a traceback for internal errors.")


def curve_options(command: Command) -> Command:
    """Declare CURVE_SETTINGS (as the dict ``settings``), then --from (as ``input_format``)."""
    return option_group("settings", CURVE_SETTINGS)(INPUT_FORMAT(command))


def explicit_settings(ctx: click.Context) -> frozenset[str]:
    """The curve settings given on the command line: they win over a JSON curve's own."""
    return frozenset(
        name for name in CURVE_SETTINGS
        if ctx.get_parameter_source(name) is click.core.ParameterSource.COMMANDLINE
    )


svg_options = option_group("svg", {
    "y_up": click.option("--y-up/--y-down", "y_up", default=None,
                         help="SVG/PNG: draw with y pointing up or down (a transform, the numbers stay; default: down"
                              " for SVG input, up for CSV, JSON and GeoJSON; both kinds in one drawing: up)."),
    "aspect": click.option("--aspect", type=Choice(ASPECTS), default="equal", show_default=True,
                           help="SVG/PNG: equal x and y scales (maps, shapes), or fill --width x --height, each"
                                " axis scaled on its own (charts; the SVG's numbers are then pixels)."),
    "show": click.option("--show", type=ShowList(), default="", metavar="control,points,tangents,joints,curvature",
                         help="SVG/PNG: overlay the control polygon, the control points, the tangent at each joint"
                              " (arrows), the joints, and/or a curvature comb (the CAD fairness picture),"
                              " comma-separated."),
    "style": click.option("--svg-style", "style", type=Choice(SVG_STYLES), default="polyline",
                          show_default=True,
                          help="SVG/PNG: a <polyline> of the samples, or a <path> of the exact cubic Bezier segments"
                               " (polynomial curves, not piecewise cubic, stay polylines)."),
    "stroke": click.option("--stroke", type=Colour(), help="SVG/PNG: one colour for every curve (default: a distinct"
                           " colour each); #rgb, #rrggbb, rgb(r,g,b) or a name."),
    "stroke_width": click.option("--stroke-width", type=FiniteFloat(0.0),
                                 help="SVG/PNG: curve line width in user units (the data's units, pixels with"
                                      " --aspect fill; default: the drawing's extent / 300)."),
    "width": click.option("--width", type=BoundedInt(*PIXELS_RANGE),
                          help="SVG/PNG: width in pixels (default: 800 for the longer side)."),
    "height": click.option("--height", type=BoundedInt(*PIXELS_RANGE),
                           help="SVG/PNG: height in pixels; with --width the view box is widened about its centre"
                                " to fill exactly that size."),
    "background": click.option("--background", type=Colour(),
                               help="SVG/PNG: fill the view box with this colour (default: transparent)."),
})

#: --spacing and --tolerance, the other two ways to sample (``fit`` names the second --sample-tolerance).
SAMPLING = {
    "spacing": click.option("--spacing", type=FiniteFloat(0.0, low_open=True), metavar="D",
                            help="Sample at equal arc-length steps D along the whole curve, ending on its end point"
                                 " (not with -n)."),
    "tolerance": click.option("--tolerance", type=FiniteFloat(0.0, low_open=True), metavar="E",
                              help="Adaptive sampling: as few points as keep the polyline within E of the curve"
                                   " (not with -n)."),
}
sampling_options = option_group("sampling", SAMPLING)

column_options = option_group("columns", {
    "columns": click.option("--columns", type=ColumnList(), metavar="X,Y[,Z]",
                            help="CSV/JSON input: the coordinate columns, by header name (any case) or number from 1,"
                                 " as --columns year,mean or --columns 3,4 (default: x, y, z by name, or every"
                                 " column without a header)."),
    "tangent_columns": click.option("--tangent-columns", type=ColumnList(none_allowed=True), metavar="DX,DY[,DZ]",
                                    help="CSV/JSON input: the hermite tangent columns, as many as the coordinates,"
                                         " or none (default: dx, dy, dz by name)."),
    "id_column": click.option("--id-column", type=ColumnList(none_allowed=True), metavar="COLUMN",
                              help="CSV/JSON input: the column whose values split the rows into curves, or none"
                                   " (default: a curve or id column)."),
})


def column_choice(columns: dict[str, Any]) -> ColumnChoice:
    """The ColumnChoice of column_options' values; a usage error if they disagree."""
    try:
        return ColumnChoice(coordinates=columns["columns"], tangents=columns["tangent_columns"],
                            curve_id=columns["id_column"])
    except ValueError as error:
        raise click.UsageError(str(error)) from None
