"""Reading an input: the entry points of the read layer.

``read_curves`` reads a path (or ``-`` for standard input) into its
ControlCurves, ``parse_bytes`` does the same for bytes already in memory.
The format comes from the caller, else from spline_cli.readers.sources'
sniffer; CSV-like tables are read in blocks (flat memory for any size),
JSON, SVG and GeoJSON as whole documents of at most 1 GiB.  Every problem is
a DataError naming the input, and the line and column (tables, XML) or the
JSON path where it can.  A ColumnChoice (--columns, --tangent-columns,
--id-column) applies to tables and JSON; SVG and GeoJSON refuse one.

The JSON, SVG and GeoJSON readers are imported when an input of theirs is
read: a CSV conversion's start-up does not compile their regular
expressions (docs/reference.md, start-up).
"""

from __future__ import annotations

from typing import Any

from spline_cli.common.columns import DEFAULT_COLUMNS, ColumnChoice
from spline_cli.common.errors import DataError
from spline_cli.model.control import ControlCurve, ControlCurves
from spline_cli.readers.sources import Warn, detect_format, no_warning, opened
from spline_cli.readers.table import FIRST_BLOCK_BYTES, blocks_of, iter_blocks, parse_csv_blocks

#: The formats read as one whole document rather than in blocks.
DOCUMENT_FORMATS = ("json", "svg", "geojson")


def read_curves(
    path: str, fmt: str | None = None, hermite: bool = False, warn: Warn = no_warning,
    columns: ColumnChoice = DEFAULT_COLUMNS,
) -> list[ControlCurve]:
    """Read one input (a path or ``-``) into its curves.  CSV is read in
    blocks, so that input of any size needs flat memory."""
    with opened(path) as source:
        first = source.read(FIRST_BLOCK_BYTES)
        fmt = fmt or detect_format(None if path == "-" else path, first)
        if fmt in DOCUMENT_FORMATS:
            from spline_cli.readers import jsonin, shapes

            limit = jsonin.MAX_JSON_BYTES if fmt == "json" else shapes.MAX_SHAPE_BYTES
            return parse_bytes(source.read_document(first, limit), source.name, fmt, hermite, warn,
                               columns=columns)
        try:
            curves = parse_csv_blocks(iter_blocks(source, first), hermite, columns)
        except DataError as error:
            raise error.located(source.name) from None
        return _marked(curves, source.name, fmt)


def parse_bytes(
    data: bytes,
    name: str,
    fmt: str | None = None,
    hermite: bool = False,
    warn: Warn = no_warning,
    path_for_format: str | None = None,
    columns: ColumnChoice = DEFAULT_COLUMNS,
) -> list[ControlCurve]:
    """The curves of an input already in memory; ``name`` is shown in
    messages, the format is ``fmt``, else told from ``path_for_format``'s
    extension or sniffed from the data."""
    fmt = fmt or detect_format(path_for_format, data)
    warn = _naming(warn, name)
    try:
        if fmt == "json":
            curves = parse_json(data, warn, columns)
        elif fmt in ("svg", "geojson"):
            from spline_cli.readers import shapes

            _no_columns(columns, fmt)
            curves = shapes.parse_shapes(data, fmt, warn)
        else:
            curves = parse_csv_blocks(blocks_of(data), hermite, columns)
    except DataError as error:
        raise error.located(name) from None
    return _marked(curves, name, fmt)


def parse_json(data: bytes | str, warn: Warn = no_warning, columns: ColumnChoice = DEFAULT_COLUMNS,
               ) -> list[ControlCurve]:
    """The curves of a JSON document in one of the three shapes of
    docs/reference.md section 5 (their points lists or records), or of a
    GeoJSON object: an object with neither "points" nor "curves" whose
    "type" is GeoJSON's."""
    from spline_cli.readers import jsonin, shapes

    document = jsonin.load_json_points(data)
    if _is_geojson(document):
        _no_columns(columns, "geojson")
        return shapes.geojson_curves(document, warn)
    return jsonin.json_curves(document, warn, columns)


def _no_columns(columns: ColumnChoice, fmt: str) -> None:
    """SVG and GeoJSON have no columns to choose."""
    if columns.given:
        given = ", ".join(columns.given_options())
        raise DataError(f"{given}: {fmt.upper() if fmt == 'svg' else 'GeoJSON'} input has no columns to choose"
                        " (they apply to CSV and JSON)")


def _is_geojson(document: Any) -> bool:
    from spline_cli.readers import shapes

    return (isinstance(document, dict) and "points" not in document and "curves" not in document
            and shapes.geojson_type(document) in shapes.GEOJSON_TYPES)


def _naming(warn: Warn, name: str) -> Warn:
    """``warn`` with each message naming the input first, as errors do."""
    if warn is no_warning:
        return warn
    return lambda message: warn(f"{name}: {message}")


def _marked(curves: list[ControlCurve] | ControlCurves, name: str, fmt: str) -> list[ControlCurve] | ControlCurves:
    """The curves, each marked as read from ``name`` in format ``fmt`` (a
    ControlCurves sequence: each of its parts, a batch for all its curves)."""
    for curve in curves.parts() if isinstance(curves, ControlCurves) else curves:
        curve.source = name
        curve.input_format = fmt
    return curves
