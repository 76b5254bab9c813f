"""Derivative and parameter fields of the samples (issue 5: ``--fields``).

``spline-cli convert --fields segment,u,x,y,speed`` chooses the columns of
CSV output (and the keys of JSON output) from:

    curve        the curve's id (CSV: it must come first; JSON: always "id")
    segment      k, the segment the sample lies on (the last sample: S-1)
    u            the local parameter in [0, 1] (the last sample: 1)
    t            the global parameter breaks[k] + u h_k (h_k = 1, except for
                 catmull-rom with alpha > 0 (knot spacing) and monotone (t = x - x_0))
    x, y, z      the coordinates (x4, x5, ... beyond three), each on its own
    dx, dy, dz   the first derivative with respect to t, P'(t) = P_k'(u) / h_k
    ddx, ...     the second derivative with respect to t, P_k''(u) / h_k^2
    speed        |P'(t)|
    curvature    2-D: signed, (x'y'' - y'x'') / speed^3 (positive turning
                 left); 3-D and more: |P' x P''| / speed^3; 0 where speed is 0
    s            the arc length from the curve's start to the sample

Derivatives differentiate the polynomial pieces exactly (``model.horner``,
``BarycentricPolynomial.evaluate(..., derivative)``).  A segment of zero
parameter length (two coincident points of a catmull-rom curve) is a single
point: its derivatives are reported as 0.

``s`` uses ``inspect.arc_length`` (the arc length ``spline-cli info``
reports): the sum of the full lengths of the segments before the sample,
added exactly (``math.fsum``), plus the length of its own segment from u = 0
to u.  The quadrature's tolerances depend on the set of segments measured
together, so lengths are measured in blocks of LENGTH_BLOCK segments fixed
by the curve, never by the output's chunks: the output does not depend on
--chunk-segments, and for curves of up to LENGTH_BLOCK segments s at the end
is exactly info's arc length (beyond, it agrees to about 1e-13).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Iterator
from typing import Any, BinaryIO

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.cubic import horner

#: The names --fields knows, besides the coordinates x, y, z, x4, ... and
#: their derivatives dx, ..., ddx, ...
SCALAR_FIELDS = ("curve", "segment", "u", "t", "speed", "curvature", "s")
_COORDINATE = re.compile(r"(d{0,2})(x|y|z|x([4-9]|[1-9][0-9]+))")
#: Segments whose lengths are measured together (see the module docstring).
LENGTH_BLOCK = 4096
#: Samples whose partial lengths (from u = 0 of their segment) are measured together.
PARTIAL_GROUP = 1 << 14
#: Fields written as integers.
INTEGER_FIELDS = ("segment",)


# ---------------------------------------------------------------- names


def coordinate_index(name: str) -> tuple[int, int] | None:
    """(derivative order, coordinate index) of x, dy, ddz, x4, ...; None for other names."""
    match = _COORDINATE.fullmatch(name)
    if match is None:
        return None
    order, axis = len(match.group(1)), match.group(2)
    index = {"x": 0, "y": 1, "z": 2}.get(axis)
    return order, index if index is not None else int(match.group(3)) - 1


def parse_fields(text: str) -> tuple[str, ...]:
    """The comma-separated field names of --fields; ValueError says what is wrong."""
    names = tuple(name.strip() for name in text.split(","))
    if not any(names):
        raise ValueError("expected at least one field name")
    for name in names:
        if not name:
            raise ValueError(f"empty field name in {text!r}")
        if name not in SCALAR_FIELDS and coordinate_index(name) is None:
            raise ValueError(
                f"unknown field {name!r} (choose from {', '.join(SCALAR_FIELDS[:4])}, x, y, z,"
                f" dx, dy, dz, ddx, ddy, ddz, {', '.join(SCALAR_FIELDS[4:])})"
            )
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise ValueError(f"field {repeated[0]!r} is given twice")
    if "curve" in names[1:]:
        raise ValueError("curve must be the first field (as the curve column of spline-cli's CSV)")
    return names


def check_fields(fields: tuple[str, ...], dims: int) -> None:
    """A coordinate the curves do not have is a data error."""
    for name in fields:
        where = coordinate_index(name)
        if where is not None and where[1] >= dims:
            raise DataError(f"--fields {name}: the curves have {dims} coordinates")


def value_fields(fields: tuple[str, ...]) -> tuple[str, ...]:
    """The fields that are columns of the sample blocks (all but ``curve``)."""
    return tuple(name for name in fields if name != "curve")


# ---------------------------------------------------------------- geometry


def speed_of(first: np.ndarray) -> np.ndarray:
    """|P'(t)|: (rows,)."""
    from spline_cli.analysis.info import _norms

    return _norms(first)


def curvature_of(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Curvature from P' and P'' (rows, dims): signed in 2-D, its magnitude
    in more dimensions, 0 where P' = 0.

    kappa = |P' x P''| / |P'|^3 does not change when P' is divided by a and
    P'' by b, up to the factor b / a^2: each is scaled by its largest
    component first, so that no power overflows or underflows.
    """
    from spline_cli.analysis.info import _norms

    with np.errstate(all="ignore"):
        a = np.max(np.abs(first), axis=1)
        b = np.max(np.abs(second), axis=1)
        e = first / np.where(a == 0.0, 1.0, a)[:, None]
        f = second / np.where(b == 0.0, 1.0, b)[:, None]
        dims = first.shape[1]
        if dims == 2:
            cross = e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0]
        elif dims == 3:
            cross = _norms(np.cross(e, f))
        else:  # |e x f| by Lagrange's identity
            ee, ff, ef = np.sum(e * e, axis=1), np.sum(f * f, axis=1), np.sum(e * f, axis=1)
            cross = np.sqrt(np.maximum(ee * ff - ef * ef, 0.0))
        length = _norms(e)
        kappa = (b / np.where(a == 0.0, 1.0, a)) / np.where(a == 0.0, 1.0, a) * cross / length**3
    return np.where(a == 0.0, 0.0, kappa)


# ---------------------------------------------------------------- arc length


class RunningSum:
    """An exact running sum of floats (Shewchuk's partials, as math.fsum)."""

    def __init__(self) -> None:
        self.partials: list[float] = []

    def add(self, value: float) -> None:
        kept = []
        for partial in self.partials:
            if abs(value) < abs(partial):
                value, partial = partial, value
            high = value + partial
            low = partial - (high - value)
            if low:
                kept.append(low)
            value = high
        kept.append(value)
        self.partials = kept

    def value(self) -> float:
        return math.fsum(self.partials)


def _block_curve(curve_plan, first: int, stop: int):
    """Segments first..stop-1 as a curve of their own for inspect.arc_length."""
    if hasattr(curve_plan, "piece"):
        with np.errstate(all="ignore"):
            return curve_plan.piece(first, stop)
    from spline_cli.sampling.resample import SubPieces

    count = stop - first
    return SubPieces(curve_plan.build(), np.arange(first, stop), np.zeros(count), np.ones(count))


class ArcLengths:
    """s at samples taken in order, segment by segment (see the module docstring).

    samples_per_segment: N of the S*N+1 rule (the partial lengths at
    u = j/N are then measured per block of segments), or None for samples
    at any u (``at``: measured in groups of PARTIAL_GROUP samples).
    """

    def __init__(self, curve_plan, samples_per_segment: int | None) -> None:
        self.plan = curve_plan
        self.n = samples_per_segment
        self.total = RunningSum()
        self.blocks: dict[int, tuple[np.ndarray, np.ndarray | None]] = {}
        self.curve = None  # the whole curve, for samples at any u

    def _whole(self):
        if self.curve is None:
            with np.errstate(all="ignore"):
                self.curve = self.plan.build()
        return self.curve

    def _block(self, index: int) -> tuple[np.ndarray, np.ndarray | None]:
        """(starts (count + 1,), partial lengths (count, N - 1) or None) of block ``index``."""
        if index not in self.blocks:
            from spline_cli.analysis.info import arc_length
            from spline_cli.sampling.resample import partial_lengths

            first = index * LENGTH_BLOCK
            stop = min(self.plan.segment_count, first + LENGTH_BLOCK)
            curve = _block_curve(self.plan, first, stop)
            with np.errstate(all="ignore"):
                lengths = arc_length(curve).segments
            starts = [self.total.value()]
            for length in lengths.tolist():
                self.total.add(length)
                starts.append(self.total.value())
            table = None
            if self.n is not None and self.n > 1:
                count, n = stop - first, self.n
                local = np.repeat(np.arange(count), n - 1)
                u = np.tile(np.arange(1, n) / n, count)
                table = np.empty(local.shape[0])
                for start in range(0, local.shape[0], PARTIAL_GROUP):  # bounded memory
                    part = slice(start, start + PARTIAL_GROUP)
                    with np.errstate(all="ignore"):
                        table[part] = partial_lengths(curve, local[part], u[part])
                table = table.reshape(count, n - 1)
            # blocks are measured in order, each once (the running sum goes on)
            self.blocks = {index: (np.array(starts), table)}
        return self.blocks[index]

    def uniform(self, segment: np.ndarray, step: np.ndarray) -> np.ndarray:
        """s at u = step / N of each segment (sorted; step in 0..N)."""
        s = np.empty(segment.shape[0])
        block = segment // LENGTH_BLOCK
        for index in np.unique(block).tolist():  # each block once, in order
            rows = np.flatnonzero(block == index)
            starts, table = self._block(index)
            local, at = segment[rows] - index * LENGTH_BLOCK, step[rows]
            value = np.where(at == self.n, starts[local + 1], starts[local])
            inside = (at > 0) & (at < self.n)
            if inside.any():
                value[inside] += table[local[inside], at[inside] - 1]
            s[rows] = value
        return s

    def at(self, segment: np.ndarray, u: np.ndarray) -> np.ndarray:
        """s at any u of each segment (sorted), in groups of PARTIAL_GROUP samples."""
        from spline_cli.sampling.resample import partial_lengths

        s = np.empty(segment.shape[0])
        block = segment // LENGTH_BLOCK
        for index in np.unique(block).tolist():
            rows = np.flatnonzero(block == index)
            starts, _ = self._block(index)
            local = segment[rows] - index * LENGTH_BLOCK
            s[rows] = np.where(u[rows] >= 1.0, starts[local + 1], starts[local])
        inside = np.flatnonzero((u > 0.0) & (u < 1.0))
        for first in range(0, inside.size, PARTIAL_GROUP):
            rows = inside[first : first + PARTIAL_GROUP]
            with np.errstate(all="ignore"):
                s[rows] += partial_lengths(self._whole(), segment[rows], u[rows])
        return s


# ---------------------------------------------------------------- columns


class FieldColumns:
    """Computes the value fields of blocks of samples of one curve plan, in order."""

    def __init__(self, curve_plan, fields: tuple[str, ...], samples_per_segment: int | None) -> None:
        self.plan = curve_plan
        self.fields = value_fields(fields)
        self.n = samples_per_segment
        self.offset = 0.0  # t at the start of the next segment (a running sum, as the whole curve's breaks)
        wanted = set(self.fields)
        orders = {where[0] for where in map(coordinate_index, self.fields) if where is not None and where[0]}
        if wanted & {"speed", "curvature"}:
            orders.add(1)
        if "curvature" in wanted:
            orders.add(2)
        self.orders = sorted(orders)
        self.lengths = ArcLengths(curve_plan, samples_per_segment) if "s" in wanted else None
        self.last_start = 0.0  # t at the start of the last segment measured

    def _pieces(self, first: int, stop: int) -> tuple[np.ndarray | None, np.ndarray]:
        """Coefficients (or None: the direct approach) and knot intervals of segments first..stop-1."""
        if hasattr(self.plan, "coefficients"):
            with np.errstate(all="ignore"):
                return self.plan.coefficients(first, stop)
        return None, np.ones(stop - first)

    def block(self, points: np.ndarray, segment: np.ndarray, u: np.ndarray, first: int, stop: int,
              step: np.ndarray | None = None) -> np.ndarray:
        """The value fields (rows, fields) of samples (points, segment, u)
        lying on segments first..stop-1; blocks must come in order.  step:
        j of u = j / N (the S*N+1 rule), else None."""
        coeffs, intervals = self._pieces(first, stop)
        starts = np.cumsum(np.concatenate([[self.offset], intervals]))
        self.offset, self.last_start = float(starts[-1]), float(starts[-2])
        local = segment - first
        h = intervals[local]
        safe = np.where(h == 0.0, 1.0, h)[:, None]
        derivatives = {}
        with np.errstate(all="ignore"):
            for order in self.orders:
                if coeffs is None:
                    along_u = self.plan.build().evaluate(segment, u, order)
                else:
                    along_u = horner(coeffs[local], u[:, None], order)
                derivatives[order] = np.where(h[:, None] == 0.0, 0.0, along_u / safe**order)
            t = np.where(u == 1.0, starts[local + 1], starts[local] + u * h)
        columns = []
        for name in self.fields:
            where = coordinate_index(name)
            if where is not None:
                order, axis = where
                columns.append(points[:, axis] if order == 0 else derivatives[order][:, axis])
            elif name == "segment":
                columns.append(segment.astype(float))
            elif name == "u":
                columns.append(u)
            elif name == "t":
                columns.append(t)
            elif name == "speed":
                columns.append(speed_of(derivatives[1]))
            elif name == "curvature":
                columns.append(curvature_of(derivatives[1], derivatives[2]))
            elif name == "s":
                columns.append(self.lengths.uniform(segment, step) if step is not None
                               else self.lengths.at(segment, u))
        values = np.stack(columns, axis=1) if columns else np.empty((len(u), 0))
        from spline_cli.sampling.uniform import check_finite

        check_finite(values)
        return values


def field_blocks(curve_plan, fields: tuple[str, ...], samples_per_segment: int | None,
                 coordinates: Callable[[], Iterable[np.ndarray]],
                 parameters: tuple[np.ndarray, np.ndarray] | None = None) -> Callable[[], Iterator[np.ndarray]]:
    """A factory of blocks (rows, value fields) for one curve.

    coordinates: the factory of the curve's coordinate blocks as written
    without --fields (the S*N+1 rule in chunks of whole segments, then the
    end point); parameters: (segment, u) of every sample when the samples
    came from --spacing / --tolerance (one block), else None.
    """

    def blocks() -> Iterator[np.ndarray]:
        columns = FieldColumns(curve_plan, fields, samples_per_segment)
        total = curve_plan.segment_count
        if parameters is not None:
            segment, u = parameters
            (points,) = list(coordinates())
            # every segment is measured for t, even those without a sample
            yield _resampled_block(columns, points, segment, u, total)
            return
        n = samples_per_segment
        done = 0
        for points in coordinates():
            if done == total:  # the end point: u = 1 of the last segment
                first, segment, step = total - 1, np.array([total - 1]), np.array([n])
                columns.offset = columns.last_start
                u = np.array([1.0])
            else:  # whole segments at u = j / N (docs/reference.md section 4), as sampling.sample_blocks
                first, index = done, np.arange(points.shape[0])
                segment, step = first + index // n, index % n
                u = step / n
                done += points.shape[0] // n
            yield columns.block(points, segment, u, first, int(segment[-1]) + 1, step)

    return blocks


def _resampled_block(columns: FieldColumns, points: np.ndarray, segment: np.ndarray, u: np.ndarray,
                     total: int) -> np.ndarray:
    parts = []
    for first in range(0, total, LENGTH_BLOCK):
        stop = min(total, first + LENGTH_BLOCK)
        rows = (segment >= first) & (segment < stop)
        parts.append(columns.block(points[rows], segment[rows], u[rows], first, stop))
    return np.concatenate(parts)


# ---------------------------------------------------------------- writing


def format_columns(values: np.ndarray, fields: tuple[str, ...], precision: int | None,
                   prefix: bytes = b"") -> bytes:
    """Rows of value fields as CSV text; the integer fields without ".0"."""
    from spline_cli.writers.numbers import format_rows

    text = format_rows(values, precision)
    integer = [position for position, name in enumerate(fields) if name in INTEGER_FIELDS]
    if integer and values.shape[0]:
        codes = np.frombuffer(text, dtype=np.uint8)
        ends = np.flatnonzero((codes == 44) | (codes == 10)).reshape(-1, values.shape[1])
        cut = ends[:, integer].ravel()
        if np.all(codes[cut - 2] == 46) and np.all(codes[cut - 1] == 48):  # ".0"
            keep = np.ones(codes.shape[0], dtype=bool)
            keep[cut - 2] = keep[cut - 1] = False
            text = codes[keep].tobytes()
    if prefix:
        text = prefix + text[:-1].replace(b"\n", b"\n" + prefix) + b"\n"
    return text


def write_csv(stream: BinaryIO, curves: list[Any], fields: tuple[str, ...], precision: int | None) -> None:
    """CSV with exactly the chosen columns (``curve`` first when chosen)."""
    from spline_cli.writers.formats import _csv_field

    values = value_fields(fields)
    stream.write((",".join(fields) + "\n").encode())
    for curve in curves:
        prefix = (_csv_field(curve.label) + ",").encode() if fields[0] == "curve" else b""
        for block in curve.chunks():
            stream.write(format_columns(block, values, precision, prefix))


def write_json(stream: BinaryIO, curves: list[Any], fields: tuple[str, ...], precision: int | None) -> None:
    """``{"curves": [{"id": ..., "points": [[x, y], ...], "t": [...], ...}]}``:
    "points" holds the chosen coordinates (in the order chosen), every other
    value field is a key of its own with one number per sample; one sample
    per line.  The samples are computed once: each key is spooled while
    they stream."""
    import tempfile

    from spline_cli.writers.numbers import format_rows
    from spline_cli.writers.formats import _json_scalar

    values = value_fields(fields)
    coordinates = [position for position, name in enumerate(values) if (where := coordinate_index(name))
                   and where[0] == 0]
    others = [position for position in range(len(values)) if position not in coordinates]
    keys = (["points"] if coordinates else []) + [values[position] for position in others]
    stream.write(b'{"curves":[\n')
    for index, curve in enumerate(curves):
        spools = [tempfile.SpooledTemporaryFile(max_size=1 << 22) for _ in keys]
        for block in curve.chunks():
            targets = iter(spools)
            if coordinates:
                next(targets).write(format_rows(block[:, coordinates], precision, row_end=b"],\n", prefix=b"["))
            for position, spool in zip(others, targets, strict=True):
                column = block[:, position : position + 1]
                if values[position] in INTEGER_FIELDS:
                    spool.write(b"".join(b"%d,\n" % value for value in column[:, 0].astype(np.int64).tolist()))
                else:
                    spool.write(format_rows(column, precision, row_end=b",\n"))
        stream.write(b'{"id":' + _json_scalar(curve.label))
        for key, spool in zip(keys, spools, strict=True):
            stream.write(b',"' + key.encode() + b'":[\n')
            size = spool.tell()
            spool.seek(0)
            remaining = size - 2  # without the last ",\n"
            while remaining > 0:
                data = spool.read(min(remaining, 1 << 22))
                stream.write(data)
                remaining -= len(data)
            stream.write(b"\n]")
            spool.close()
        stream.write(b"}" + (b",\n" if index < len(curves) - 1 else b"\n"))
    stream.write(b"]}\n")
