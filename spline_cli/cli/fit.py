"""``spline-cli fit``: check the options, then call spline_cli.pipeline.fit.

The output options are convert's own (the SVG, sampling, --fields and
column groups of cli/options.py, and convert's checks), so a fit is written
in every format convert writes; ``--to points`` writes the fit's control
points instead.  Sampling by tolerance is ``--sample-tolerance`` here, as
``--tolerance`` is the fit's.
"""

from __future__ import annotations

import click

from spline_cli.cli.convert import (
    check_distinct_inputs,
    check_drawing,
    check_fields_format,
    check_not_an_input,
    check_sampling,
    goes_to_terminal,
)
from spline_cli.cli.helptext import EXAMPLES
from spline_cli.cli.options import (
    CURVE_SETTINGS,
    DEBUG,
    INPUT_FORMAT,
    MAX_SAMPLES_OPTION,
    OUTPUT,
    PRECISION,
    SAMPLING,
    column_choice,
    column_options,
    option_group,
    svg_options,
)
from spline_cli.cli.params import Choice, FieldList, FiniteFloat, exit_codes, warner
from spline_cli.common.names import (
    CONVERT_FORMATS,
    DEFAULT_CORNER_ANGLE,
    DEFAULTS,
    output_format_of,
)

FIT_FORMATS = (*CONVERT_FORMATS, "points")

FIT_HELP = """Fit few smooth pieces to dense or noisy points in INPUT files (or stdin).

\b
--tolerance E: the fewest cubic pieces found whose curve stays within
distance E of every input point (in the data's units), tangent-continuous
(G1) at the joints except where the data turns by more than --corner
degrees; a closed input (a polygon, a ring, a path closed by Z, or
--closed) gives a closed fit.  --smooth [LAMBDA]: a smoothing spline
instead (no LAMBDA: chosen by generalised cross-validation).

\b
The fit is written as convert writes a curve (CSV, JSON, SVG, PNG; -n,
--spacing, --sample-tolerance, --fields, the SVG options), or with
--to points as its control points, which convert --type hermite reads
back as the same curve (columns dx,dy,dx_in,dy_in: the tangent leaving
and the tangent arriving at each joint).
"""

fit_sampling = option_group("sampling", {
    "spacing": SAMPLING["spacing"],
    "tolerance": click.option("--sample-tolerance", "tolerance", type=FiniteFloat(0.0, low_open=True), metavar="E",
                              help="Adaptive sampling of the fit: as few points as keep the polyline within E of"
                                   " the curve (convert's --tolerance; not with -n)."),
})


class SmoothAmount(click.ParamType):
    """--smooth's optional value: a smoothing amount lambda >= 0, or none (gcv)."""

    name = "lambda"

    def convert(self, value, param, ctx):
        if value == "gcv":
            return value
        return FiniteFloat(0.0).convert(value, param, ctx)


@click.command(help=FIT_HELP, epilog=EXAMPLES["fit"])
@click.argument("inputs", nargs=-1, type=click.Path(dir_okay=False, allow_dash=True))
@click.option("--tolerance", "fit_tolerance", type=FiniteFloat(0.0, low_open=True), metavar="E",
              help="The largest distance allowed from an input point to the fitted curve, in the data's units.")
@click.option("--corner", "corner_angle", type=FiniteFloat(0.0, 180.0, low_open=True), default=DEFAULT_CORNER_ANGLE,
              show_default=True, metavar="DEGREES",
              help="A turn of the data sharper than this is a corner (no tangent continuity there); 180: none.")
@click.option("--closed/--open", "closed", default=None,
              help="Fit a closed loop, or an open curve (default: as the input says: polygons, rings and paths"
                   " closed by Z are closed).")
@click.option("--smooth", type=SmoothAmount(), is_flag=False, flag_value="gcv", default=None, metavar="[LAMBDA]",
              help="A smoothing spline instead of a tolerance fit: LAMBDA >= 0 the smoothing amount, none to"
                   " choose it by generalised cross-validation.")
@click.option("--knots", type=Choice(("uniform", "x")), default="uniform", show_default=True,
              help="With --smooth: x smooths y(x) data (x must increase), uniform a parametric curve.")
@INPUT_FORMAT
@column_options
@click.option("--to", "output_format", type=Choice(FIT_FORMATS),
              help="Output format (default: from -o's extension, else csv); points: the fit's control points,"
                   " as CSV (JSON for -o *.json).")
@OUTPUT
@CURVE_SETTINGS["samples"]
@fit_sampling
@click.option("--fields", type=FieldList(), metavar="curve,segment,u,t,x,y,dx,dy,ddx,ddy,speed,curvature,s",
              help="CSV/JSON: the columns (keys) to write, as convert --fields.")
@PRECISION
@svg_options
@click.option("--draw-input", is_flag=True,
              help="SVG/PNG: draw the input points too (joined, under the fit; --show points marks them).")
@MAX_SAMPLES_OPTION
@click.option("-q", "--quiet", is_flag=True, help="Do not print warnings.")
@DEBUG
@click.pass_context
def fit(ctx: click.Context, inputs, fit_tolerance, corner_angle, closed, smooth, knots, input_format, columns,
        output_format, output, samples, sampling, fields, precision, svg, draw_input, max_samples, quiet,
        debug) -> None:
    explicit = frozenset({"samples"} if ctx.get_parameter_source("samples") is click.core.ParameterSource.COMMANDLINE
                         else ())
    if (fit_tolerance is None) == (smooth is None):
        raise click.UsageError("give either --tolerance E (a fit within E) or --smooth [LAMBDA] (a smoothing spline)")
    if knots == "x" and smooth is None:
        raise click.UsageError("--knots x applies to --smooth (a tolerance fit is parametric)")
    inputs = list(inputs) or ["-"]
    check_sampling(sampling["spacing"], sampling["tolerance"], explicit)
    check_distinct_inputs(inputs)
    check_not_an_input(output, inputs)
    try:
        fmt = output_format or output_format_of(output)
    except ValueError as error:
        raise click.UsageError(f"{error}; or say --to {'|'.join(FIT_FORMATS)}") from None
    points_format = "json" if output is not None and output.lower().endswith(".json") else "csv"
    if fmt == "points" and (fields is not None or sampling["spacing"] is not None or sampling["tolerance"] is not None
                            or "samples" in explicit):
        raise click.UsageError("--to points writes the control points: -n, --spacing, --sample-tolerance and"
                               " --fields apply to a sampled fit")
    check_fields_format(fields, fmt)
    check_drawing(fmt, svg, goes_to_terminal(output))
    with exit_codes(debug):
        from spline_cli.pipeline.convert import ConvertOptions
        from spline_cli.pipeline.fit import FitOptions
        from spline_cli.pipeline.fit import fit as run_fit
        from spline_cli.writers.sampled import SvgOptions

        convert = ConvertOptions(settings={**DEFAULTS, "samples": samples}, explicit=explicit, precision=precision,
                                 svg=SvgOptions(**svg), max_samples=max_samples, fields=fields,
                                 columns=column_choice(columns), **sampling)
        options = FitOptions(tolerance=fit_tolerance, corner_angle=corner_angle, closed=closed, smooth=smooth,
                             over_x=knots == "x", draw_input=draw_input, convert=convert)
        run_fit(inputs, output, input_format, fmt, options, warner(quiet), points_format)
