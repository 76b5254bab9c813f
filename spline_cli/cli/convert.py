"""``spline-cli convert``: parse the options, call spline_cli.pipeline."""

from __future__ import annotations

import os
import sys

import click

from spline_cli.cli.helptext import EXAMPLES
from spline_cli.cli.params import (
    EXIT_DATA,
    Colour,
    FieldList,
    FiniteFloat,
    ShowList,
    catch_termination,
    curve_options,
    exit_codes,
    explicit_settings,
    say,
    warner,
)
from spline_cli.common.names import OUTPUT_FORMATS, SVG_STYLES

OUTPUT_EXTENSIONS = {".csv": "csv", ".svg": "svg", ".json": "json"}


@click.command(epilog=EXAMPLES["convert"])
@click.argument("inputs", nargs=-1, type=click.Path(dir_okay=True, allow_dash=True))
@curve_options
@click.option("--to", "output_format", type=click.Choice(OUTPUT_FORMATS),
              help="Output format (default: from -o's extension, else csv).")
@click.option("-o", "--output", type=click.Path(dir_okay=False, allow_dash=True),
              help="Output file; '-' or none is standard output.")
@click.option("--out-dir", type=click.Path(file_okay=False),
              help="Write one output per input into this directory, named after the input.")
@click.option("-j", "--jobs", type=click.IntRange(min=0), default=0,
              help="With --out-dir: convert this many files at a time (default 0: one per CPU core).")
@click.option("--precision", type=click.IntRange(0, 17),
              help="Round to this many digits after the decimal point (default: exact round trip).")
@click.option("--y-up", is_flag=True, help="SVG: draw with y pointing up (a transform, the numbers stay).")
@click.option("--show", type=ShowList(), default="", metavar="control,points,tangents,joints,curvature",
              help="SVG: overlay the control polygon, the control points, the tangent at each joint (arrows),"
                   " the joints, and/or a curvature comb (the CAD fairness picture), comma-separated.")
@click.option("--svg-style", type=click.Choice(SVG_STYLES), default="polyline", show_default=True,
              help="SVG: a <polyline> of the samples, or a <path> of the exact cubic Bezier segments"
                   " (polynomial curves, not piecewise cubic, stay polylines).")
@click.option("--stroke", type=Colour(), help="SVG: one colour for every curve (default: a distinct colour each);"
              " #rgb, #rrggbb, rgb(r,g,b) or a name.")
@click.option("--stroke-width", type=FiniteFloat(0.0), help="SVG: curve line width in user units"
              " (the data's units; default: the drawing's extent / 300).")
@click.option("--width", type=click.IntRange(min=1), help="SVG: width in pixels (default: 800 for the longer side).")
@click.option("--height", type=click.IntRange(min=1), help="SVG: height in pixels; with --width the view box"
              " is widened about its centre to fill exactly that size.")
@click.option("--background", type=Colour(), help="SVG: fill the view box with this colour (default: transparent).")
@click.option("--spacing", type=FiniteFloat(0.0), metavar="D",
              help="Sample at equal arc-length steps D along the whole curve, ending on its end point"
                   " (not with -n).")
@click.option("--tolerance", type=FiniteFloat(0.0), metavar="E",
              help="Adaptive sampling: as few points as keep the polyline within E of the curve (not with -n).")
@click.option("--fields", type=FieldList(), metavar="curve,segment,u,t,x,y,dx,dy,ddx,ddy,speed,curvature,s",
              help="CSV/JSON: the columns (keys) to write, comma-separated: the parameters, the coordinates,"
                   " derivatives with respect to t, speed, curvature and arc length s (default: the"
                   " coordinates; see the README).")
@click.option("--max-samples", type=click.IntRange(min=1), default=1_000_000_000, show_default=True,
              help="Refuse a curve that would give more samples than this.")
@click.option("--chunk-segments", type=click.IntRange(min=1), default=4096, hidden=True,
              help="Segments evaluated and written at a time (output does not depend on it).")
@click.option("-q", "--quiet", is_flag=True, help="Do not print warnings (nor a progress bar).")
@click.option("--progress/--no-progress", "show_progress", default=None,
              help="Show a progress bar on stderr for work longer than a second"
                   " (default: only when stderr is a terminal and the output is not).")
@click.option("--debug", is_flag=True, help="Show a traceback for internal errors.")
@click.pass_context
def convert(ctx: click.Context, inputs, curve_type, tension, alpha, ends, samples, input_format,
            output_format, output, out_dir, jobs, precision, y_up, show, max_samples, chunk_segments, quiet,
            show_progress, debug, svg_style, stroke, stroke_width, width, height, background, spacing,
            tolerance, fields) -> None:
    """Convert control points in INPUT files (or stdin) into a spline.

    \b
    Curve types (--type):
      hermite      interpolating, C1: p_k, p_k+1 and their tangents dx,dy from the input
      cardinal     interpolating, C1: tangents s(p_k+1 - p_k-1), s = (1-t)/2, t = --tension
      catmull-rom  interpolating, C1: knots spaced |p_i+1 - p_i|^alpha (--alpha)
      bspline      approximating, C2: uniform cubic B-spline, stays in the convex hull
      polynomial   interpolating, C-infinity: the direct approach, one polynomial of degree n-1
      linear       interpolating, C0: straight segments from point to point
      natural      interpolating, C2: the natural cubic spline (one global solve)
      monotone     interpolating, C1 in x: Fritsch-Carlson (scipy's PCHIP), y(x)
                   never overshoots the data; x must increase strictly
    \b
    End policies (--ends):
      open     do not draw the final segments (only windows of four real points)
      double   double up the end points: p_-1 = p_0, p_n = p_n-1
      clamped  start and end on the end points: as double (bspline: triple them)
      closed   loop the spline around: indices wrap modulo n (natural:
               periodic; monotone cannot be closed)
      zero     zero end tangents, as d3-shape's curveCardinal and
               curveCatmullRom (cardinal, catmull-rom, natural, monotone)
    natural and monotone go through every point with n-1 segments for open,
    double and clamped alike (natural: zero second derivative at the ends;
    monotone: scipy's PCHIP end slopes).
    \b
    Sampling: -n N per segment (S*N+1 points), or --spacing D (equal arc
    length steps D), or --tolerance E (few points, polyline within E).

    Options given on the command line win over a JSON curve's own options.
    """
    catch_termination()
    explicit = explicit_settings(ctx)
    _check_sampling(spacing, tolerance, explicit)
    if out_dir is not None and output is not None:
        raise click.UsageError("use either -o/--output or --out-dir, not both")
    inputs = list(inputs) or ["-"]
    with exit_codes(debug):
        from spline_cli.pipeline.convert import ConvertOptions, SvgOptions

        options = ConvertOptions(
            settings={"type": curve_type, "ends": ends, "tension": tension, "alpha": alpha, "samples": samples},
            explicit=explicit,
            precision=precision,
            svg=SvgOptions(y_up=y_up, show=show, style=svg_style, stroke=stroke, stroke_width=stroke_width,
                           width=width, height=height, background=background),
            max_samples=max_samples,
            chunk_segments=chunk_segments,
            spacing=spacing,
            tolerance=tolerance,
            fields=fields,
        )
        from spline_cli.pipeline.progress import reporter, wanted

        progress = reporter(wanted(show_progress, quiet, output_on_stdout=out_dir is None and output in (None, "-")))
        warn = warner(quiet, progress)
        if fields is not None and output_format == "svg":
            raise click.UsageError("--fields applies to CSV and JSON output, not SVG")
        if out_dir is not None:
            with progress:
                failures = _convert_each(inputs, out_dir, input_format, output_format or "csv", options, warn, jobs,
                                         progress)
            if failures:
                sys.exit(EXIT_DATA)
            return
        _check_not_an_input(output, inputs)
        fmt = output_format or OUTPUT_EXTENSIONS.get(os.path.splitext(output or "")[1].lower(), "csv")
        if fields is not None and fmt == "svg":
            raise click.UsageError("--fields applies to CSV and JSON output, not SVG")
        from spline_cli.pipeline.convert import convert as run_conversion

        with progress:
            run_conversion(inputs, output, input_format, fmt, options, warn, progress)


def _check_sampling(spacing: float | None, tolerance: float | None, explicit: frozenset[str]) -> None:
    """--samples, --spacing and --tolerance are three ways to sample: one at a time."""
    for name, value in (("--spacing", spacing), ("--tolerance", tolerance)):
        if value is not None and value <= 0.0:
            raise click.BadParameter(f"{value!r} is not > 0", param_hint=f"'{name}'")
    if spacing is not None and tolerance is not None:
        raise click.UsageError("use either --spacing or --tolerance, not both")
    if (spacing is not None or tolerance is not None) and "samples" in explicit:
        raise click.UsageError("-n/--samples cannot be combined with --spacing or --tolerance")


def _check_not_an_input(output: str | None, inputs: list[str]) -> None:
    if output is None or output == "-" or not os.path.exists(output):
        return
    for path in inputs:
        if path != "-" and os.path.exists(path) and os.path.samefile(path, output):
            raise click.UsageError(f"the output {output!r} is also an input: refusing to overwrite it")


def _convert_each(inputs, out_dir, input_format, fmt, options, warn, jobs, progress=None) -> int:
    """One output per input; a bad input is reported and the rest go on."""
    from spline_cli.common.errors import DataError

    if "-" in inputs:
        raise click.UsageError("--out-dir needs input files, not standard input")
    targets = {}
    for path in inputs:
        name = os.path.splitext(os.path.basename(path))[0] + "." + fmt
        target = os.path.join(out_dir, name)
        if target in targets.values():
            raise click.UsageError(f"two inputs would both be written to {target}")
        _check_not_an_input(target, inputs)
        targets[path] = target
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as error:
        raise DataError(f"cannot create output directory {out_dir}: {error.strerror or error}") from None
    from spline_cli.pipeline.convert import available_cores, convert_batch
    from spline_cli.pipeline.progress import NO_PROGRESS

    failures = 0
    pairs = list(targets.items())
    batch = convert_batch(pairs, input_format, fmt, options, jobs or available_cores(), progress or NO_PROGRESS)
    for _path, error, messages in batch:
        for message in messages:
            warn(message)
        if error is not None:
            say(f"spline-cli: error: {error}", progress)
            failures += 1
    return failures


