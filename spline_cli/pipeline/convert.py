"""The conversion as a library call: curves in, sampled curves out, written.

    read (csv | json)  ->  ControlCurve
    build (type, ends) ->  PiecewiseCubic / BarycentricPolynomial
    sample (N)         ->  SampledCurve
    write (csv | svg | json | png), atomically

Options given explicitly on the command line win over a JSON curve's own
options, which win over the defaults.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from functools import partial
from typing import Any, BinaryIO

import numpy as np

from spline_cli.common.columns import ColumnChoice
from spline_cli.common.errors import DataError, shortened
from spline_cli.common.names import DEFAULTS, DRAWING_FORMATS, MAX_SAMPLES, Y_DOWN_FORMATS
from spline_cli.curves.plan import CurveSpec, plan
from spline_cli.curves.polynomial import WARN_POINTS as POLYNOMIAL_WARN_POINTS
from spline_cli.curves.settings import resolve as resolve_settings
from spline_cli.model.control import ControlCurve
from spline_cli.pipeline.progress import NO_PROGRESS, NoProgress, describe_inputs
from spline_cli.readers.files import read_curves
from spline_cli.sampling.uniform import CHUNK_SEGMENTS, check_sample_count, sample_blocks
from spline_cli.writers.csv import write_csv
from spline_cli.writers.json import write_json
from spline_cli.writers.sampled import SampledCurve, SvgOptions, mixed_orientations
from spline_cli.writers.svg import write_svg

#: Refuse to sample more than this per curve unless asked to (--max-samples):
#: the output streams in flat memory, but a billion rows fill a disk.
MAX_SAMPLES_DEFAULT = MAX_SAMPLES
#: Curves with at most this many samples are sampled before writing starts
#: (--spacing and --tolerance: with at most this many segments).
EAGER_SAMPLES = 1 << 20
EAGER_STREAMED_SEGMENTS = 1 << 14


@dataclass
class ConvertOptions:
    """Everything ``convert`` needs besides the files.

    settings: type, ends, tension, alpha, samples; explicit: the names among
    them that the user gave on the command line (they beat per-curve options).
    """

    settings: dict[str, Any] = field(default_factory=lambda: dict(DEFAULTS))
    explicit: frozenset[str] = frozenset()
    precision: int | None = None
    svg: SvgOptions = field(default_factory=SvgOptions)
    max_samples: int = MAX_SAMPLES_DEFAULT
    chunk_segments: int = CHUNK_SEGMENTS
    #: --spacing D / --tolerance E (spline_cli.sampling.spacing, .tolerance) instead of the S*N+1 rule.
    spacing: float | None = None
    tolerance: float | None = None
    #: --fields: the columns / keys of CSV and JSON output (spline_cli.fields); None: the coordinates.
    fields: tuple[str, ...] | None = None
    #: --columns, --tangent-columns, --id-column: the input columns read (spline_cli.common.columns).
    columns: ColumnChoice = field(default_factory=ColumnChoice)


def resolve(curve: ControlCurve, options: ConvertOptions) -> tuple[CurveSpec, int]:
    """The curve's spec and samples per segment, after option precedence (curves.settings)."""
    return resolve_settings(curve, options.settings, options.explicit)


def _describe(curve: ControlCurve, index: int, several: bool) -> str:
    if not several:
        return ""
    label = curve.curve_id if curve.curve_id is not None else index
    return f"curve {label!r}: " if isinstance(label, str) else f"curve {label}: "


def sample_curves(
    curves: list[ControlCurve],
    options: ConvertOptions,
    warn: Callable[[str], None] = lambda message: None,
) -> list[SampledCurve]:
    """Plan and sample every curve; errors name the file, line and curve.

    Every curve is checked before anything is written.  Curves of up to
    EAGER_SAMPLES samples are sampled here, so that their errors also come
    before any output; longer ones are sampled while they are written, a
    chunk of segments at a time, in flat memory and with the same bytes.
    """
    several = len(curves) > 1
    sampled = []
    for index, curve in enumerate(curves):
        context = _describe(curve, index, several)
        try:
            spec, samples = resolve(curve, options)
            curve_plan = plan(curve, spec)
            points, stream, total = _sampling(curve_plan, options, samples)
            if stream is not None:
                samples = None  # not the S*N+1 rule
            if spec.curve_type == "polynomial" and len(curve.points) > POLYNOMIAL_WARN_POINTS:
                degree = len(curve.points) - 1
                warn(
                    f"{curve.source}: {context}polynomial of degree {degree}: high-degree interpolation"
                    " oscillates wildly between the points (the lecture's argument for splines);"
                    " consider --type cardinal"
                )
            blocks = _locate(curve, context, points)
            if options.fields is not None:  # the chosen columns, along the coordinates
                from spline_cli.analysis.fields import field_blocks, streamed_field_blocks
                from spline_cli.common.fields import check_fields

                check_fields(options.fields, curve.dims)
                columns = (field_blocks(curve_plan, options.fields, samples, blocks) if stream is None
                           else streamed_field_blocks(curve_plan, options.fields, stream))
                blocks = _locate(curve, context, columns)
            # a short curve is sampled now, so that its errors come before any output
            short = total <= EAGER_SAMPLES if total is not None else curve_plan.segment_count <= EAGER_STREAMED_SEGMENTS
            if short:
                sampled_now = np.concatenate(list(blocks()))
                blocks, total = _already_sampled(sampled_now), sampled_now.shape[0]
        except DataError as error:
            error.message = context + error.message
            raise error.located(curve.source, curve.line) from None
        label = curve.curve_id if curve.curve_id is not None else index
        sampled.append(SampledCurve(label, blocks, curve.points, curve.dims, curve_plan.closed, total,
                                    plan=curve_plan, samples_per_segment=samples,
                                    y_down=curve.input_format in Y_DOWN_FORMATS))
    dims = {curve.dims for curve in sampled}
    if len(dims) > 1:
        raise DataError(
            f"curves have different numbers of coordinates ({', '.join(map(str, sorted(dims)))})",
            source=curves[0].source,
        )
    return sampled


def _sampling(curve_plan, options: ConvertOptions, samples: int):
    """How one curve is sampled: (a factory of blocks of points, a factory of
    blocks (points, segment, u, first, stop) for --fields or None for the
    S*N+1 rule, the sample count or None if it is found while written).
    The count, or an estimate that bounds it, is checked now."""
    if options.spacing is not None:
        from spline_cli.sampling.spacing import spacing_sampling

        spaced = spacing_sampling(curve_plan, options.spacing, options.max_samples)
        return partial(_points_of, spaced.blocks), spaced.blocks, None
    if options.tolerance is not None:
        from spline_cli.sampling.tolerance import tolerance_sampling

        # the estimated count is checked now; a long curve is searched while it is written
        streamed = tolerance_sampling(curve_plan, options.tolerance, options.max_samples, options.chunk_segments,
                                      EAGER_SAMPLES)
        return streamed.blocks, streamed.stream, streamed.count
    total = curve_plan.segment_count * samples + 1
    check_sample_count(total, options.max_samples, f"{curve_plan.segment_count:,} segments x {samples}")
    return partial(sample_blocks, curve_plan, samples, options.chunk_segments), None, total


def _points_of(stream) -> Iterator[np.ndarray]:
    """The points of blocks (points, segment, u, first, stop)."""
    for points, *_ in stream():
        yield points


def _already_sampled(points: np.ndarray):
    return lambda: iter((points,))


def _locate(curve: ControlCurve, context: str, factory):
    """The block factory ``factory`` with errors that name the curve (once)."""

    def blocks():
        try:
            yield from factory()
        except DataError as error:
            if not error.message.startswith(context):
                error.message = context + error.message
            raise error.located(curve.source, curve.line) from None

    return blocks


def write_sampled(stream: BinaryIO, sampled: list[SampledCurve], fmt: str, options: ConvertOptions) -> None:
    """Write the sampled curves in format ``fmt`` (csv, json, svg or png) with the options' precision."""
    if fmt in DRAWING_FORMATS:
        if options.fields is not None:
            raise ValueError("--fields applies to CSV and JSON output")
        from dataclasses import replace

        svg_options = replace(options.svg, precision=options.precision)
        if fmt == "png":
            from spline_cli.writers.png import write_png

            write_png(stream, sampled, svg_options)
        else:
            write_svg(stream, sampled, svg_options)
    elif fmt == "csv":
        write_csv(stream, sampled, options.precision, options.fields)
    elif fmt == "json":
        write_json(stream, sampled, options.precision, options.fields)
    else:
        raise ValueError(f"unknown output format {shortened(fmt)}")


def read_all(
    inputs: Iterable[str], fmt: str | None, options: ConvertOptions, warn: Callable[[str], None]
) -> list[ControlCurve]:
    """Read every input's curves, in order."""
    hermite = options.settings["type"] == "hermite"
    curves: list[ControlCurve] = []
    for path in inputs:
        curves.extend(read_curves(path, fmt, hermite=hermite, warn=warn, columns=options.columns))
    return curves


def convert(
    inputs: list[str],
    output: str | None,
    input_format: str | None,
    fmt: str,
    options: ConvertOptions,
    warn: Callable[[str], None] = lambda message: None,
    progress: NoProgress = NO_PROGRESS,
) -> None:
    """Read every input, build and sample every curve, write one output
    (``None`` or ``-``: standard output) atomically.  ``progress`` hears of
    each stage and of every block of samples written (spline_cli.progress)."""
    from dataclasses import replace

    from spline_cli.writers.atomic import atomic_output

    progress.phase(describe_inputs(inputs))
    curves = read_all(inputs, input_format, options, warn)
    progress.phase("building curves")
    sampled = sample_curves(curves, options, warn)
    if fmt in DRAWING_FORMATS and options.svg.y_up is None and mixed_orientations(sampled):
        downs = sorted({curve.source for curve in curves if curve.input_format in Y_DOWN_FORMATS})
        warn(f"{', '.join(downs)}: SVG input has y pointing down, the other inputs up: drawing every curve with"
             " y up (say --y-down to draw the SVG as it was drawn)")
    if progress.active:
        total = sum(curve.count or 0 for curve in sampled)
        progress.phase(f"writing {fmt}", total, "points")
        sampled = [replace(curve, chunks=progress.counting(curve.chunks)) for curve in sampled]
    with atomic_output(output) as stream:
        write_sampled(stream, sampled, fmt, options)
