"""The ``diff`` and ``info`` commands (issue 5): parse options, call
spline_cli.analysis.diff (.folders for two folders) / spline_cli.analysis.info,
map errors to exit codes.

spline_cli.cli registers them on the group.  numpy and the library modules
are imported inside the commands so that ``spline-cli --help`` stays fast.
"""

from __future__ import annotations

import os
import sys
from contextlib import ExitStack

import click

from spline_cli.cli.convert import check_distinct_inputs, input_identity
from spline_cli.cli.helptext import EXAMPLES
from spline_cli.cli.options import DEBUG, column_choice, column_options, curve_options, explicit_settings
from spline_cli.cli.params import BoundedInt, Choice, FiniteFloat, exit_codes, warner
from spline_cli.common.errors import printable
from spline_cli.common.names import CONTINUITY_TOLERANCE, INFO_MAX_SAMPLES, MAX_LISTED_RANGE, MAX_SAMPLES_RANGE

EXIT_DIFFERENT = 1


@click.command(epilog=EXAMPLES["diff"])
@click.argument("expected", type=click.Path(dir_okay=True, allow_dash=True))
@click.argument("actual", type=click.Path(dir_okay=True, allow_dash=True))
@click.option("--rtol", type=FiniteFloat(0.0), default=0.0, show_default=True,
              help="Relative tolerance: a value agrees if |actual - expected| <= atol + rtol * |expected|.")
@click.option("--atol", type=FiniteFloat(0.0), default=0.0, show_default=True,
              help="Absolute tolerance (with both 0, values must be exactly equal).")
@click.option("--format", "fmt", type=Choice(("csv", "json", "svg")),
              help="Format of both files (default: from the extensions, else sniffed; not with folders).")
@click.option("--max-listed", type=BoundedInt(*MAX_LISTED_RANGE), default=10, show_default=True,
              help="List at most this many differing values (all are counted), per file.")
@click.option("--ignore-attributes", is_flag=True,
              help="SVG: compare only what is drawn, not the drawing attributes (size, viewBox, stroke,"
                   " stroke width, background, overlays present).")
@click.option("-q", "--quiet", is_flag=True, help="Print nothing on a difference: the exit status says it.")
@DEBUG
def diff(expected, actual, rtol, atol, fmt, max_listed, ignore_attributes, quiet, debug) -> None:
    """Compare two outputs of spline-cli numerically: CSV with CSV, JSON with
    JSON, SVG with SVG (the curves as drawn, and their drawing attributes).
    Given two folders, compare every file in either of them, recursively.

    Exit status 0 when every value agrees within the tolerance, 1 when the
    files differ (values, curve counts, ids, columns, row counts, SVG
    attributes; in folders also a missing or extra file) or one cannot be
    read, 2 for bad usage.  A difference is reported with its curve, row,
    column and both values, then the largest deviation; folders end with a
    summary: "D of N files differ, M missing, E extra".
    """
    _check_readable_twice(expected, actual)
    folders = _folders(expected, actual, fmt)
    with exit_codes(debug), ExitStack() as opened:
        from spline_cli.analysis.diff import FormatMismatch, diff_files, report_lines
        from spline_cli.analysis.folders import FolderSummary, diff_folders
        from spline_cli.writers.atomic import atomic_output

        streams = []

        def report(lines: list[str]) -> None:
            """Lines on stdout, opened at the first (so an equal run writes nothing at all); a
            failing stdout is bad data, one line and exit 1, as for convert."""
            if lines and not quiet:
                if not streams:
                    streams.append(opened.enter_context(atomic_output("-")))
                # a line quotes file names and ids: printable, as every message (\xff, not \udcff)
                streams[0].write("".join(f"{printable(line)}\n" for line in lines).encode())

        if folders:  # each file reported as it is compared
            summary = FolderSummary()
            for outcome in diff_folders(expected, actual, rtol, atol, max_listed, not ignore_attributes):
                summary.add(outcome)
                report(outcome.lines)
            report([] if summary.equal else [summary.line()])
            different = not summary.equal
        else:
            try:
                left, right, comparison = diff_files(expected, actual, rtol, atol, fmt, max_listed,
                                                     not ignore_attributes)
            except FormatMismatch as error:
                raise click.UsageError(str(error)) from None
            report(report_lines(comparison, left, right))
            different = not comparison.equal
    if different:
        sys.exit(EXIT_DIFFERENT)


def _check_readable_twice(expected: str, actual: str) -> None:
    """diff may compare a file with itself, but not a stream that can be read
    only once: standard input in any spelling (``-``, /dev/stdin), another
    open descriptor, a named pipe."""
    identity = input_identity(expected)
    if identity is None or identity != input_identity(actual):
        return
    if identity == ("descriptor", 0):
        raise click.UsageError("only one of EXPECTED and ACTUAL can be standard input")
    if identity[0] == "descriptor" or not identity[3]:
        raise click.UsageError(f"EXPECTED and ACTUAL are the same stream {printable(actual)!r}: it can be read"
                               " only once")


def _folders(expected: str, actual: str, fmt: str | None) -> bool:
    """Whether diff compares two folders; a folder with a file, with stdin
    or with nothing (a missing folder) is a usage error."""
    is_folder = [path != "-" and os.path.isdir(path) for path in (expected, actual)]
    if not any(is_folder):
        return False
    if all(is_folder):
        if fmt is not None:
            raise click.UsageError("--format is for two files: in folders, each file's extension gives its format")
        return True
    folder, other = (expected, actual) if is_folder[0] else (actual, expected)
    if other == "-":
        raise click.UsageError(printable(f"cannot compare folder {folder} with standard input"))
    if os.path.exists(other):
        raise click.UsageError(printable(f"cannot compare folder {folder} with file {other}: give two files or two"
                                         " folders"))
    raise click.UsageError(printable(f"{other}: no such folder to compare with folder {folder}"))


@click.command(epilog=EXAMPLES["info"])
@click.argument("inputs", nargs=-1, type=click.Path(dir_okay=True, allow_dash=True))
@curve_options
@column_options
@click.option("--json", "as_json", is_flag=True, help="Write the report as JSON (for machines).")
@click.option("--tolerance", type=FiniteFloat(0.0, 1.0), default=CONTINUITY_TOLERANCE, show_default=True,
              help="Relative tolerance of the continuity and convex hull verdicts.")
@click.option("--max-samples", type=BoundedInt(*MAX_SAMPLES_RANGE), default=INFO_MAX_SAMPLES, show_default=True,
              help="Refuse a B-spline whose convex hull check would take more samples than this.")
@click.option("-q", "--quiet", is_flag=True, help="Do not print warnings.")
@DEBUG
@click.pass_context
def info(ctx: click.Context, inputs, settings, input_format, columns, as_json, tolerance, max_samples, quiet,
         debug) -> None:
    """Report what each curve in INPUT files (or stdin) really is: type, end
    policy, control points, segments, bounding box, arc length, the
    continuity measured at every joint, and for a B-spline whether every
    sample lies in the control points' convex hull.

    \b
    Continuity at a joint is the highest k (up to 2) for which the curve is
    C^k there, with derivatives taken with respect to the global parameter t;
    where it is not C1, G1 says whether the tangent directions still agree.
    The curve and input column options are convert's (see spline-cli convert --help).
    """
    choice = column_choice(columns)
    inputs = list(inputs) or ["-"]
    check_distinct_inputs(inputs)
    with exit_codes(debug):
        from spline_cli.analysis.info import format_text, inspect_curves, write_json
        from spline_cli.pipeline.convert import ConvertOptions, read_all

        options = ConvertOptions(settings=settings, explicit=explicit_settings(ctx), max_samples=max_samples,
                                 columns=choice)
        curves = read_all(inputs, input_format, options, warner(quiet))
        # Every curve is measured (and every error raised) before anything is
        # written; the JSON joints are measured again as they are written.
        reports = inspect_curves(curves, options, tolerance, groups=not as_json)
        if as_json:
            write_json(sys.stdout.buffer, reports)
            sys.stdout.buffer.flush()
        else:
            text = "\n".join(format_text(report) for report in reports)
            click.echo("\n".join(printable(line) for line in text.split("\n")), nl=False)

