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
from contextlib import contextmanager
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
from spline_cli.model.control import ControlBatch, ControlCurve, ControlCurves
from spline_cli.model.numerics import explained
from spline_cli.pipeline.progress import NO_PROGRESS, NoProgress, describe_inputs
from spline_cli.readers.files import read_curves
from spline_cli.sampling.uniform import (
    CHUNK_SAMPLES,
    CHUNK_SEGMENTS,
    SampledTogether,
    can_sample_together,
    check_sample_count,
    indexed_blocks,
    indexed_hulls,
    sample_blocks,
)
from spline_cli.writers.sampled import SampledCurve, SampledRun, SvgOptions, mixed_orientations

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
    #: -j/--jobs of one output: the processes that format a large curve's text (pipeline.parallel); 1: this one.
    jobs: int = 1


def resolve(curve: ControlCurve, options: ConvertOptions) -> tuple[CurveSpec, int]:
    """The curve's spec and samples per segment, after option precedence (curves.settings)."""
    return resolve_settings(curve, options.settings, options.explicit)


def _describe(curve: ControlCurve, index: int, several: bool) -> str:
    if not several:
        return ""
    label = curve.curve_id if curve.curve_id is not None else index
    return f"curve {label!r}: " if isinstance(label, str) else f"curve {label}: "


def sample_curves(
    curves: list[ControlCurve] | ControlCurves,
    options: ConvertOptions,
    warn: Callable[[str], None] = lambda message: None,
    runs: bool = False,
) -> list[SampledCurve | SampledRun]:
    """Plan and sample every curve; errors name the file, line and curve.

    Every curve is checked before anything is written.  Curves of up to
    EAGER_SAMPLES samples are sampled here, so that their errors also come
    before any output; longer ones are sampled while they are written, a
    chunk of segments at a time, in flat memory and with the same bytes.
    Runs of small curves of one kind are checked here and sampled when
    written, many at a time (sampling.uniform.SampledTogether).  With
    ``runs`` (CSV output), a table's curves held as arrays (ControlBatch)
    are planned, checked and sampled as arrays, a SampledRun for all of
    them, when they are all small curves of a type that needs nothing of
    each curve but its points (_sample_arrays); else curve by curve.
    """
    several = len(curves) > 1
    sampled: list[SampledCurve | SampledRun | None] = []
    batch = _Batch(curves, options, several, sampled)
    for index, curve in _each_curve(curves, runs and batch.simple, options, batch):
        context = _describe(curve, index, several)
        curve_type = None
        try:
            spec, samples = resolve(curve, options)
            curve_type = spec.curve_type
            curve_plan = plan(curve, spec)
            if batch.takes(index, curve_plan, (spec, samples, curve.dims, curve.tangents is None)):
                continue
            batch.flush()  # its errors come first
            sampled.append(_sample_one(curve, index, context, curve_plan, spec, samples, options, warn))
        except DataError as error:
            batch.flush()
            _name_curve(explained(error, curve_type, curve.points), context)
            raise error.located(curve.source, curve.line) from None
    batch.flush()
    dims = {curve.dims for curve in sampled}
    if len(dims) > 1:
        raise DataError(
            f"curves have different numbers of coordinates ({', '.join(map(str, sorted(dims)))})",
            source=curves[0].source,
        )
    return sampled


#: The types whose plan needs nothing of a curve but its points (and given tangents), checked by the
#: registry's counts alone: their curves held as arrays are planned and sampled as arrays.
ARRAY_TYPES = ("cardinal", "catmull-rom", "bspline", "linear", "hermite")


def _each_curve(curves: list[ControlCurve] | ControlCurves, runs: bool, options: ConvertOptions,
                batch: _Batch) -> Iterator[tuple[int, ControlCurve]]:
    """(index, curve) of every curve sampled one at a time; with ``runs``,
    the arrays of a ControlBatch are sampled at once where they can be (a
    SampledRun appended to ``batch.sampled``) and their curves not given."""
    if not isinstance(curves, ControlCurves):
        yield from enumerate(curves)
        return
    index = 0
    for part in curves.parts():
        if not isinstance(part, ControlBatch):
            yield index, part
            index += 1
            continue
        if runs:
            batch.flush()  # in order
            run = _sample_arrays(part, index, options, len(curves) > 1)
            if run is not None:
                batch.sampled.append(run)
                index += len(part)
                continue
        for position in range(len(part)):
            yield index, part.curve(position)
            index += 1


def _sample_arrays(part: ControlBatch, offset: int, options: ConvertOptions, several: bool) -> SampledRun | None:
    """The curves of ``part`` planned, checked and sampled as arrays, in
    blocks of whole curves of at most CHUNK_SAMPLES samples (checked now,
    sampled again when written: one block held at a time); None when they
    are not all small curves of an ARRAY_TYPES type with its counts right,
    or a sample is not finite: then each is done alone, whose errors name it."""
    from spline_cli.common.registry import TYPES
    from spline_cli.sampling.uniform import SMALL_SEGMENTS, sample_arrays

    try:
        spec, samples = resolve(part.curve(0), options)  # the curves of a table have no options of their own
        first = plan(part.curve(0), spec)
    except DataError:
        return None
    if (spec.curve_type not in ARRAY_TYPES or spec.knots != "uniform" or not can_sample_together(first)
            or first.padding.over_x or (part.tangents is None) != (first.tangents is None)):
        return None
    record = TYPES[spec.curve_type]
    counts = np.diff(part.starts)
    segments = counts + record.offsets(spec.knots)[spec.ends]
    totals = segments * samples + 1
    if (counts.min() < record.minimum_points(spec.ends, spec.knots) or segments.min() < 1
            or segments.max() > SMALL_SEGMENTS or totals.max() > min(CHUNK_SAMPLES, options.max_samples)):
        return None
    # blocks of whole curves: a new block where the running total passes a multiple of CHUNK_SAMPLES
    running = np.cumsum(totals)
    cuts = [0]
    while cuts[-1] < segments.shape[0]:
        limit = (running[cuts[-1] - 1] if cuts[-1] else 0) + CHUNK_SAMPLES
        cuts.append(max(cuts[-1] + 1, int(np.searchsorted(running, limit, side="right"))))

    def block(first_curve: int, stop: int) -> np.ndarray | None:
        return sample_arrays(first, part.points, part.tangents, part.starts[first_curve : stop + 1],
                             segments[first_curve:stop], samples)

    bounds = list(zip(cuts[:-1], cuts[1:], strict=True))
    if any(block(first_curve, stop) is None for first_curve, stop in bounds):
        return None

    def chunks() -> Iterator[np.ndarray]:
        for first_curve, stop in bounds:
            yield block(first_curve, stop)

    return SampledRun(np.arange(offset, offset + len(part)), totals, chunks, [stop - start for start, stop in bounds],
                      part.points.shape[1], int(totals.sum()), y_down=part.input_format in Y_DOWN_FORMATS)


def _sample_one(curve: ControlCurve, index: int, context: str, curve_plan, spec: CurveSpec, samples: int,
                options: ConvertOptions, warn: Callable[[str], None]) -> SampledCurve:
    """One curve's SampledCurve, sampled now if it is short (its DataErrors not yet located)."""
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
    blocks = _locate(curve, context, points, spec.curve_type)
    if options.fields is not None:  # the chosen columns, along the coordinates
        from spline_cli.analysis.fields import field_blocks, streamed_field_blocks
        from spline_cli.common.fields import check_fields

        check_fields(options.fields, curve.dims)
        columns = (field_blocks(curve_plan, options.fields, samples, blocks) if stream is None
                   else streamed_field_blocks(curve_plan, options.fields, stream))
        blocks = _locate(curve, context, columns, spec.curve_type)
    # a short curve is sampled now, so that its errors come before any output
    short = total <= EAGER_SAMPLES if total is not None else curve_plan.segment_count <= EAGER_STREAMED_SEGMENTS
    if short:
        sampled_now = np.concatenate(list(blocks()))
        blocks, total = _already_sampled(sampled_now), sampled_now.shape[0]
        return _sampled_curve(curve, index, blocks, curve_plan, total, samples)
    indexed = hulls = None
    if options.fields is None and options.spacing is None and options.tolerance is None:
        # a long curve of the S*N+1 rule: its blocks can be made in any order, by any process (pipeline.parallel),
        # and, where the type allows, bounded from its points alone (a drawing's view)
        count, block = indexed_blocks(curve_plan, samples, options.chunk_segments)
        indexed = count, _locate_one(curve, context, block, spec.curve_type)
        hulls = indexed_hulls(curve_plan, samples, options.chunk_segments)
    return _sampled_curve(curve, index, blocks, curve_plan, total, samples, indexed, hulls)


def _sampled_curve(curve: ControlCurve, index: int, blocks, curve_plan, total: int | None,
                   samples: int | None, indexed=None, hulls=None) -> SampledCurve:
    label = curve.curve_id if curve.curve_id is not None else index
    return SampledCurve(label, blocks, curve.points, curve.dims, curve_plan.closed, total, plan=curve_plan,
                        samples_per_segment=samples, y_down=curve.input_format in Y_DOWN_FORMATS, indexed=indexed,
                        hulls=hulls)


class _Batch:
    """The run of small curves of one kind waiting to be checked together
    (sampling.uniform.sample_together): their places in ``sampled`` are
    filled when the run ends (another kind, a curve that is not small, or
    enough samples)."""

    def __init__(self, curves: list[ControlCurve], options: ConvertOptions, several: bool,
                 sampled: list[SampledCurve | None]) -> None:
        self.curves, self.options, self.several, self.sampled = curves, options, several, sampled
        self.simple = options.fields is None and options.spacing is None and options.tolerance is None
        self.kind: Any = None
        self.members: list[tuple[int, Any]] = []
        self.count = 0

    def takes(self, index: int, curve_plan, kind: Any) -> bool:
        """Add a curve to the run if it fits; False if it is sampled alone."""
        if not (self.simple and can_sample_together(curve_plan)):
            return False
        samples = kind[1]
        total = curve_plan.segment_count * samples + 1
        if total > CHUNK_SAMPLES:
            return False
        check_sample_count(total, self.options.max_samples, f"{curve_plan.segment_count:,} segments x {samples}")
        if kind != self.kind or self.count + total > CHUNK_SAMPLES:
            self.flush()
        self.kind = kind
        self.members.append((index, curve_plan, len(self.sampled)))  # the curve's place in ``sampled``
        self.count += total
        self.sampled.append(None)
        return True

    def flush(self) -> None:
        """Check the run and fill in its SampledCurves; a run with a sample
        that is not finite is sampled curve by curve, whose error names it,
        and whose single path samples a linear curve near the top of double
        range (its overflowing steps as (1 - u) p_k + u p_k+1): checked once
        for the run, not a difference of points per curve."""
        members, self.members, self.count = self.members, [], 0
        if not members:
            return
        group = SampledTogether([curve_plan for _, curve_plan, _ in members], self.kind[1])
        if not group.check():
            for index, curve_plan, slot in members:
                curve = self.curves[index]
                context = _describe(curve, index, self.several)
                try:
                    spec, samples = resolve(curve, self.options)
                    self.sampled[slot] = _sample_one(curve, index, context, curve_plan, spec, samples,
                                                     self.options, lambda message: None)
                except DataError as error:
                    _name_curve(explained(error, spec.curve_type, curve.points), context)
                    raise error.located(curve.source, curve.line) from None
            return
        samples = self.kind[1]
        for position, (index, curve_plan, slot) in enumerate(members):
            total = curve_plan.segment_count * samples + 1
            self.sampled[slot] = _sampled_curve(self.curves[index], index, group.chunks(position), curve_plan,
                                                total, samples)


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


def _locate_one(curve: ControlCurve, context: str, block: Callable[[int], np.ndarray],
                curve_type: str | None = None) -> Callable[[int], np.ndarray]:
    """The block maker ``block`` with errors that name the curve, as _locate's."""

    def made(index: int) -> np.ndarray:
        try:
            return block(index)
        except DataError as error:
            _name_curve(explained(error, curve_type, curve.points), context)
            raise error.located(curve.source, curve.line) from None

    return made


def _locate(curve: ControlCurve, context: str, factory, curve_type: str | None = None):
    """The block factory ``factory`` with errors that name the curve (once)
    and, for an overflow, its cause (model.numerics.explained)."""

    def blocks():
        try:
            yield from factory()
        except DataError as error:
            _name_curve(explained(error, curve_type, curve.points), context)
            raise error.located(curve.source, curve.line) from None

    return blocks


def _name_curve(error: DataError, context: str) -> None:
    """Begin the message with ``curve ID: `` once (a curve sampled now was named by _locate already)."""
    if not error.message.startswith(context):
        error.message = context + error.message


def write_sampled(stream: BinaryIO, sampled: list[SampledCurve], fmt: str, options: ConvertOptions) -> None:
    """Write the sampled curves in format ``fmt`` (csv, json, svg or png) with
    the options' precision; a large curve's text is formatted by
    ``options.jobs`` processes (pipeline.parallel), byte for byte the same."""
    from spline_cli.pipeline.parallel import parallel_texts

    texts = parallel_texts(options.jobs)
    if fmt in DRAWING_FORMATS:
        if options.fields is not None:
            raise ValueError("--fields applies to CSV and JSON output")
        from dataclasses import replace

        svg_options = replace(options.svg, precision=options.precision)
        if fmt == "png":
            writer(fmt)(stream, sampled, svg_options)
        else:
            writer(fmt)(stream, sampled, svg_options, texts)
    elif fmt in ("csv", "json"):
        writer(fmt)(stream, sampled, options.precision, options.fields, texts)
    else:
        raise ValueError(f"unknown output format {shortened(fmt)}")


def writer(fmt: str) -> Callable[..., None]:
    """The writing function of output format ``fmt``, its module imported
    on first use: a small CSV conversion does not pay for the SVG writer's
    set-up.  ``convert`` asks for it before it opens the output, as the
    module imports did at start-up before: a stopping signal that arrives
    while an extension module (orjson) initialises crashes the process."""
    if fmt == "png":
        from spline_cli.writers.png import write_png

        return write_png
    if fmt == "svg":
        from spline_cli.writers.svg import write_svg

        return write_svg
    if fmt == "csv":
        from spline_cli.writers.csv import write_csv

        return write_csv
    if fmt == "json":
        from spline_cli.writers.json import write_json

        return write_json
    raise ValueError(f"unknown output format {shortened(fmt)}")


def read_all(
    inputs: Iterable[str], fmt: str | None, options: ConvertOptions, warn: Callable[[str], None]
) -> list[ControlCurve] | ControlCurves:
    """Read every input's curves, in order."""
    hermite = options.settings["type"] == "hermite"
    curves = ControlCurves()
    for path in inputs:
        curves.extend(read_curves(path, fmt, hermite=hermite, warn=warn, columns=options.columns))
    # a list, unless a table gave many curves as arrays (readers.table.LAZY_CURVES)
    return curves if any(isinstance(part, ControlBatch) for part in curves.parts()) else list(curves)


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

    writer(fmt)  # imported now, before any output file is open (see writer)
    progress.phase(describe_inputs(inputs))
    with _collector_paused():
        curves = read_all(inputs, input_format, options, warn)
        progress.phase("building curves")
        sampled = sample_curves(curves, options, warn, runs=fmt == "csv")
    if fmt in DRAWING_FORMATS and options.svg.y_up is None and mixed_orientations(sampled):
        downs = sorted({curve.source for curve in _parts(curves) if curve.input_format in Y_DOWN_FORMATS})
        warn(f"{', '.join(downs)}: SVG input has y pointing down, the other inputs up: drawing every curve with"
             " y up (say --y-down to draw the SVG as it was drawn)")
    if progress.active:
        total = sum(curve.count or 0 for curve in sampled)
        if fmt in DRAWING_FORMATS:  # writers.svg bounds samples of the S*N+1 rule, then makes them again
            total += sum(curve.count or 0 for curve in sampled if curve.samples_per_segment is not None)
        progress.phase(f"writing {fmt}", total, "points")
        # the blocks pass here to be counted: worker processes do not make them (indexed)
        sampled = [replace(curve, chunks=progress.counting(curve.chunks), indexed=None, hulls=None)
                   for curve in sampled]
    with atomic_output(output) as stream:  # the collector runs: svgwrite's document is made of cycles
        write_sampled(stream, sampled, fmt, options)


def _parts(curves: list[ControlCurve] | ControlCurves) -> list[ControlCurve | ControlBatch]:
    return curves.parts() if isinstance(curves, ControlCurves) else curves


@contextmanager
def _collector_paused() -> Iterator[None]:
    """The cyclic garbage collector paused: reading and planning make a few
    objects per curve and no cycles, and with a million small curves the
    collector's passes over them took more time than the work itself."""
    import gc

    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()

