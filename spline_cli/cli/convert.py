"""``spline-cli convert``: check the options, then call spline_cli.pipeline
for one output or a batch (--out-dir)."""

from __future__ import annotations

import os
import stat
import sys
from collections.abc import Callable
from contextlib import closing
from typing import TYPE_CHECKING

import click

from spline_cli.cli.helptext import EXAMPLES
from spline_cli.cli.options import (
    DEBUG,
    MAX_SAMPLES_OPTION,
    OUTPUT,
    PRECISION,
    column_choice,
    column_options,
    curve_options,
    explicit_settings,
    sampling_options,
    svg_options,
)
from spline_cli.cli.params import (
    EXIT_DATA,
    EXIT_INTERNAL,
    INTERNAL_HINT,
    BoundedInt,
    Choice,
    FieldList,
    exit_codes,
    say,
    warner,
)
from spline_cli.common.errors import printable, shortened
from spline_cli.common.names import (
    CHUNK_SEGMENTS,
    CHUNK_SEGMENTS_RANGE,
    CONVERT_FORMATS,
    DRAWING_FORMATS,
    JOBS_RANGE,
    output_format_of,
)
from spline_cli.common.registry import TYPES

if TYPE_CHECKING:  # numpy: imported once a command runs
    from spline_cli.pipeline.convert import ConvertOptions
    from spline_cli.pipeline.progress import NoProgress

def _type_lines() -> str:
    """The curve types' lines of convert --help, from the registry."""
    lines = []
    for name, record in TYPES.items():
        first, *rest = record.summary.split("\n")
        lines.append(f"  {name:<12} {first}")
        lines += [f"  {'':<12} {line}" for line in rest]
    return "\n".join(lines)


CONVERT_HELP = f"""Convert control points in INPUT files (or stdin) into a spline.

\b
Curve types (--type):
{_type_lines()}
\b
End policies (--ends):
  open     do not draw the final segments (only windows of four real points)
  double   double up the end points: p_-1 = p_0, p_n = p_n-1
  clamped  start and end on the end points: as double (bspline: triple them)
  closed   loop the spline around: indices wrap modulo n (natural:
           periodic; monotone cannot be closed)
  zero     zero end tangents, as d3-shape's curveCardinal and
           curveCatmullRom ({", ".join(name for name, record in TYPES.items() if "zero" in record.segments)})
natural and monotone go through every point with n-1 segments for open,
double and clamped alike (natural: zero second derivative at the ends;
monotone: scipy's PCHIP end slopes).
\b
Sampling: -n N per segment (S*N+1 points), or --spacing D (equal arc
length steps D), or --tolerance E (few points, polyline within E).

Options given on the command line win over a JSON curve's own options.
"""


@click.command(help=CONVERT_HELP, epilog=EXAMPLES["convert"])
@click.argument("inputs", nargs=-1, type=click.Path(dir_okay=True, allow_dash=True))
@curve_options
@column_options
@click.option("--to", "output_format", type=Choice(CONVERT_FORMATS),
              help="Output format (default: from -o's extension, .csv .svg .json .png; csv for stdout and a name"
                   " without an extension; any other extension is refused).")
@OUTPUT
@click.option("--out-dir", type=click.Path(file_okay=False),
              help="Write one output per input into this directory, named after the input.")
@click.option("-j", "--jobs", type=BoundedInt(*JOBS_RANGE), default=0,
              help="Processes to use (default 0: one per CPU core): with --out-dir, files converted at a time;"
                   " for one large output, processes formatting its text (1: this one alone).")
@PRECISION
@svg_options
@sampling_options
@click.option("--fields", type=FieldList(), metavar="curve,segment,u,t,x,y,dx,dy,ddx,ddy,speed,curvature,s",
              help="CSV/JSON: the columns (keys) to write, comma-separated: the parameters, the coordinates,"
                   " derivatives with respect to t, speed, curvature and arc length s (default: the"
                   " coordinates; see the README).")
@MAX_SAMPLES_OPTION
@click.option("--chunk-segments", type=BoundedInt(*CHUNK_SEGMENTS_RANGE), default=CHUNK_SEGMENTS, hidden=True,
              help="Segments evaluated and written at a time (output does not depend on it).")
@click.option("-q", "--quiet", is_flag=True, help="Do not print warnings (nor a progress bar).")
@click.option("--progress/--no-progress", "show_progress", default=None,
              help="Show a progress bar on stderr for work longer than a second"
                   " (default: only when stderr is a terminal and the output is not).")
@DEBUG
@click.pass_context
def convert(ctx: click.Context, inputs, settings, input_format, columns, output_format, output, out_dir, jobs,
            precision, svg, sampling, fields, max_samples, chunk_segments, quiet, show_progress, debug) -> None:
    explicit = explicit_settings(ctx)
    choice = column_choice(columns)
    inputs = list(inputs) or ["-"]
    fmt, targets = _check_options(inputs, output, out_dir, output_format, sampling, fields, explicit)
    check_drawing(fmt, svg, targets is None and goes_to_terminal(output))
    with exit_codes(debug):
        from spline_cli.pipeline.convert import ConvertOptions
        from spline_cli.pipeline.progress import reporter, wanted
        from spline_cli.writers.sampled import SvgOptions

        options = ConvertOptions(settings=settings, explicit=explicit, precision=precision, svg=SvgOptions(**svg),
                                 max_samples=max_samples, chunk_segments=chunk_segments, fields=fields,
                                 columns=choice, **sampling)
        shown_on = None if targets is not None else _standard_stream_of(output)
        progress = reporter(wanted(show_progress, quiet, output_on_stdout=shown_on is not None, stdout=shown_on))
        warn = warner(quiet, progress)
        if targets is None:
            if jobs != 1:
                from spline_cli.pipeline.workers import available_cores

                options.jobs = jobs or available_cores()
            _run_single(inputs, output, input_format, fmt, options, warn, progress)
        else:
            _run_batch(targets, out_dir, input_format, fmt, options, warn, jobs, progress, debug)


def _check_options(inputs: list[str], output: str | None, out_dir: str | None, output_format: str | None,
                   sampling: dict[str, float | None], fields: tuple[str, ...] | None,
                   explicit: frozenset[str]) -> tuple[str, list[tuple[str, str]] | None]:
    """The usage errors, before anything is read.  Returns the output format
    and, with --out-dir, the (input, output) pairs (else None)."""
    check_sampling(sampling["spacing"], sampling["tolerance"], explicit)
    check_distinct_inputs(inputs)
    if out_dir is not None and output is not None:
        raise click.UsageError("use either -o/--output or --out-dir, not both")
    check_fields_format(fields, output_format)
    if out_dir is not None:
        fmt = output_format or "csv"
        return fmt, _batch_targets(inputs, out_dir, fmt)
    check_not_an_input(output, inputs)
    try:
        fmt = output_format or output_format_of(output)
    except ValueError as error:
        raise click.UsageError(f"{error}; or say --to {'|'.join(CONVERT_FORMATS)}") from None
    check_fields_format(fields, fmt)
    return fmt, None


def check_sampling(spacing: float | None, tolerance: float | None, explicit: frozenset[str]) -> None:
    """--samples, --spacing and --tolerance are three ways to sample: one at a time."""
    if spacing is not None and tolerance is not None:
        raise click.UsageError("use either --spacing or --tolerance, not both")
    if (spacing is not None or tolerance is not None) and "samples" in explicit:
        raise click.UsageError("-n/--samples cannot be combined with --spacing or --tolerance")


def check_fields_format(fields: tuple[str, ...] | None, fmt: str | None) -> None:
    if fields is not None and fmt in DRAWING_FORMATS:
        raise click.UsageError(f"--fields applies to CSV and JSON output, not {fmt.upper()}")


def check_drawing(fmt: str, svg: dict, on_terminal: bool) -> None:
    """The drawing options that cannot go together, and no PNG onto a terminal."""
    if svg["aspect"] == "fill" and fmt in DRAWING_FORMATS:
        if svg["width"] is None or svg["height"] is None:
            raise click.UsageError("--aspect fill needs both --width and --height (the size to fill)")
        if "curvature" in svg["show"]:
            raise click.UsageError("--show curvature needs --aspect equal: unequal x and y scales change the"
                                   " curvature that a picture shows")
    if fmt == "png" and on_terminal:
        raise click.UsageError("refusing to write PNG to a terminal: use -o FILE.png or redirect the output")


def _standard_stream_of(output: str | None) -> object | None:
    """sys.stdout or sys.stderr when the output is written through it (no
    -o, ``-o -``, ``-o /dev/stdout``, ``-o /dev/stderr`` and their
    spellings), else None."""
    from spline_cli.writers.atomic import open_descriptor

    descriptor = 1 if output is None else open_descriptor(output)
    return {1: sys.stdout, 2: sys.stderr}.get(descriptor) if descriptor is not None else None


def goes_to_terminal(output: str | None) -> bool:
    """Whether the output would be written onto a terminal: standard output
    or a descriptor that is one, or a terminal named by its path (/dev/tty)."""
    from spline_cli.writers.atomic import open_descriptor

    descriptor = 1 if output is None else open_descriptor(output)
    if descriptor == 1:
        return sys.stdout is not None and sys.stdout.isatty()
    if descriptor is not None:
        return os.isatty(descriptor)  # False for a descriptor that is not open
    try:
        if not stat.S_ISCHR(os.stat(output).st_mode):
            return False
        opened = os.open(output, os.O_WRONLY | os.O_NOCTTY | os.O_NONBLOCK)
    except OSError:
        return False
    try:
        return os.isatty(opened)
    finally:
        os.close(opened)


def check_not_an_input(output: str | None, inputs: list[str]) -> None:
    if output is None or output == "-" or not os.path.exists(output):
        return
    for path in inputs:
        if path != "-" and os.path.exists(path) and os.path.samefile(path, output):
            raise click.UsageError(f"the output {shortened(output)} is also an input: refusing to overwrite it")


def input_identity(path: str) -> tuple | None:
    """What an input is, whatever its spelling: ("descriptor", N) for
    standard input (``-``, /dev/stdin, /dev/fd/0, ...) and any other open
    descriptor named by a path, ("file", device, inode, rereadable) for a
    file or folder (a link, ``./``, a hard link: what it reaches;
    rereadable: a regular file or a folder, not a pipe or a device that
    can be read only once), None for a path that
    cannot be looked at (the reader reports it)."""
    from spline_cli.writers.atomic import open_descriptor

    descriptor = 0 if path == "-" else open_descriptor(path)
    if descriptor is not None:
        return ("descriptor", descriptor)
    try:
        status = os.stat(path)
    except (OSError, ValueError):
        return None
    return ("file", status.st_dev, status.st_ino, stat.S_ISREG(status.st_mode) or stat.S_ISDIR(status.st_mode))


def check_distinct_inputs(inputs: list[str]) -> None:
    """A usage error when one input is given twice: standard input in any
    spelling (it can be read only once), or the same file (it would give
    its curves twice), before anything is read."""
    seen: dict[tuple, str] = {}
    for path in inputs:
        identity = input_identity(path)
        if identity is None:
            continue
        if identity not in seen:
            seen[identity] = path
            continue
        first = seen[identity]
        if identity == ("descriptor", 0):
            spellings = "" if first == path else f" (as {printable(first)!r} and {printable(path)!r})"
            raise click.UsageError(f"standard input is given twice{spellings}: it can be read only once")
        if first == path:
            raise click.UsageError(f"input {printable(path)!r} is given twice")
        raise click.UsageError(f"inputs {printable(first)!r} and {printable(path)!r} are the same file")


def _batch_targets(inputs: list[str], out_dir: str, fmt: str) -> list[tuple[str, str]]:
    """(input, output) for every input: out_dir/<input's stem>.<fmt> (spline_cli.pipeline.outputs), never an input."""
    from spline_cli.pipeline.outputs import batch_targets

    if "-" in inputs:
        raise click.UsageError("--out-dir needs input files, not standard input")
    try:
        targets = batch_targets(inputs, out_dir, fmt)
    except ValueError as error:
        raise click.UsageError(str(error)) from None
    for _path, target in targets:
        check_not_an_input(target, inputs)
    return targets


def _run_single(inputs: list[str], output: str | None, input_format: str | None, fmt: str, options: ConvertOptions,
                warn: Callable[[str], None], progress: NoProgress) -> None:
    """Every input into one output (-o, or standard output)."""
    from spline_cli.pipeline.convert import convert as run_conversion

    with progress:
        run_conversion(inputs, output, input_format, fmt, options, warn, progress)


def _run_batch(targets: list[tuple[str, str]], out_dir: str, input_format: str | None, fmt: str,
               options: ConvertOptions, warn: Callable[[str], None], jobs: int, progress: NoProgress,
               debug: bool) -> None:
    """One output per input.  A file that fails, whatever the cause, is
    reported and the rest go on; then the exit status is 3 if any file met
    an internal error (a bug, a crashed worker), else 1 if any failed."""
    from spline_cli.common.errors import DataError, printable
    from spline_cli.pipeline.batch import convert_batch
    from spline_cli.pipeline.workers import available_cores

    failures = internal = 0
    with progress:
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as error:
            raise DataError(f"cannot create output directory {out_dir}: {error.strerror or error}") from None
        batch = convert_batch(targets, input_format, fmt, options, jobs or available_cores(), progress,
                              stderr=lambda line: say(printable(line), progress))
        with closing(batch):  # a signal stops the workers now, not when the generator is collected
            for _path, failure, messages in batch:
                for message in messages:
                    warn(message)
                if failure is None:
                    continue
                failures += 1
                if failure.internal:
                    internal += 1
                    if debug and failure.details:
                        say(failure.details.rstrip("\n"), progress)
                    say(f"spline-cli: internal error: {printable(failure.message)}{INTERNAL_HINT}", progress)
                else:
                    say(f"spline-cli: error: {printable(failure.message)}", progress)
    if internal:
        sys.exit(EXIT_INTERNAL)
    if failures:
        sys.exit(EXIT_DATA)
