"""Shapes in: control points from SVG drawings and GeoJSON geometries.

SVG: spline_cli.readers.svgdrawing reads a drawing as a browser draws it
(every polyline, polygon, line, rect and straight path run, with every
transform and viewport on the way, <use> included), in the outermost
<svg>'s user space; the XML is parsed by spline_cli.readers.safexml
(entity declarations that refer to others or to files are refused,
nothing is fetched).

GeoJSON (RFC 7946): LineString, MultiLineString, Polygon and MultiPolygon
geometries, bare or in a Feature, a FeatureCollection or a
GeometryCollection (nested to any depth: walked with an explicit stack),
one curve per line or ring.  Polygon rings are closed curves: their
repeated closing position is dropped (spline_cli.readers.outlines'
closing rule, the same as for SVG).  Point and MultiPoint geometries are
not curves: they are skipped with a warning.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError, shortened
from spline_cli.model.control import ControlCurve
from spline_cli.readers import svgtransform
from spline_cli.readers.jsonin import NumberRows, check_text, json_rows, load_json_points
from spline_cli.readers.outlines import NUMBER, closed_outline, point_pairs
from spline_cli.readers.sources import Warn
from spline_cli.readers.svgdrawing import parse_svg
from spline_cli.readers.svgtransform import Affine

GEOJSON_GEOMETRIES = {"Point", "MultiPoint", "LineString", "MultiLineString", "Polygon", "MultiPolygon",
                      "GeometryCollection"}
#: The "type" values of a GeoJSON object: a JSON object with one of these is read as GeoJSON.
GEOJSON_TYPES = GEOJSON_GEOMETRIES | {"Feature", "FeatureCollection"}
#: A larger SVG or GeoJSON document is refused (like JSON).
MAX_SHAPE_BYTES = 1 << 30


def parse_shapes(data: bytes, fmt: str, warn: Warn) -> list[ControlCurve]:
    """The curves of an SVG (fmt ``svg``) or GeoJSON (``geojson``) document."""
    if len(data) > MAX_SHAPE_BYTES:
        raise DataError(f"{fmt.upper() if fmt == 'svg' else 'GeoJSON'} input is larger than 1 GiB")
    if fmt == "svg":
        return parse_svg(data, warn)
    if fmt == "geojson":
        return parse_geojson(data, warn)
    raise ValueError(f"unknown shape format {shortened(fmt)}")


# ---------------------------------------------------------------- GeoJSON


def geojson_type(member: Any) -> str | None:
    """The "type" of a GeoJSON member, if it is an object whose type is a
    string (a list or an object there is not a type, and is not hashable)."""
    kind = member.get("type") if isinstance(member, dict) else None
    return kind if isinstance(kind, str) else None


def parse_geojson(data: bytes, warn: Warn) -> list[ControlCurve]:
    """The curves of a GeoJSON text."""
    document = load_json_points(data)
    if geojson_type(document) not in GEOJSON_TYPES:
        raise DataError("expected a GeoJSON object with \"type\": FeatureCollection, Feature, LineString,"
                        " MultiLineString, Polygon or MultiPolygon")
    return geojson_curves(document, warn)


def geojson_curves(document: dict, warn: Warn) -> list[ControlCurve]:
    """One curve per line or ring of a GeoJSON object (already parsed)."""
    curves: list[ControlCurve] = []
    kind = document.get("type")
    if kind == "FeatureCollection":
        features = document.get("features")
        if not isinstance(features, list):
            raise DataError("features: expected a list of Feature objects")
        for index, feature in enumerate(features):
            curves.extend(_feature_curves(feature, f"features[{index}]", warn))
    elif kind == "Feature":
        curves.extend(_feature_curves(document, "", warn))
    else:
        curves.extend(_named(_geometry_lines(document, "", warn), None))
    if not curves:
        raise DataError("no LineString, MultiLineString, Polygon or MultiPolygon geometry in this GeoJSON:"
                        " nothing to draw")
    return curves


def _feature_curves(feature: Any, where: str, warn: Warn) -> list[ControlCurve]:
    prefix = where + "." if where else ""
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise DataError(f"{where or 'object'}: expected a Feature object")
    geometry = feature.get("geometry")
    if geometry is None:
        warn(f"{where or 'feature'}: no geometry, skipped")
        return []
    return _named(_geometry_lines(geometry, prefix + "geometry", warn), _feature_id(feature, prefix))


def _feature_id(feature: dict, prefix: str) -> Any:
    """The Feature's "id", else its properties' "name", else None (its position)."""
    candidates = [(feature.get("id"), prefix + "id")]
    properties = feature.get("properties")
    if isinstance(properties, dict):
        candidates.append((properties.get("name"), prefix + "properties.name"))
    for value, where in candidates:
        if isinstance(value, str) and value:
            check_text(value, where)
            return value
        if type(value) in (int, float) and math.isfinite(value):
            return value
    return None


def _named(lines: list[tuple[np.ndarray, bool]], base_id: Any) -> list[ControlCurve]:
    """ControlCurves of a feature's lines: the feature's id, suffixed .0, .1, ...
    when it has several lines."""
    curves = []
    for index, (points, closed) in enumerate(lines):
        curve_id = base_id if len(lines) == 1 or base_id is None else f"{base_id}.{index}"
        curves.append(ControlCurve(points=points, curve_id=curve_id, options={"ends": "closed"} if closed else {}))
    return curves


def _geometry_lines(geometry: Any, where: str, warn: Warn) -> list[tuple[np.ndarray, bool]]:
    """((n, dims) positions, closed) for each line or ring of a geometry, in
    order; GeometryCollections are opened with an explicit stack (no
    recursion over their depth)."""
    lines: list[tuple[np.ndarray, bool]] = []
    stack = [(geometry, where)]
    while stack:
        member, path = stack.pop()
        label = path or "geometry"
        if geojson_type(member) not in GEOJSON_GEOMETRIES:
            raise DataError(f"{label}: expected a GeoJSON geometry object")
        kind = member["type"]
        prefix = path + "." if path else ""
        if kind == "GeometryCollection":
            members = member.get("geometries")
            if not isinstance(members, list):
                raise DataError(f"{prefix}geometries: expected a list of geometries")
            stack.extend((item, f"{prefix}geometries[{index}]") for index, item in reversed(list(enumerate(members))))
        elif kind in ("Point", "MultiPoint"):
            warn(f"{label}: a {kind} is not a curve, skipped")
        else:
            lines.extend(_coordinate_lines(member, kind, prefix + "coordinates"))
    return lines


def _coordinate_lines(geometry: dict, kind: str, here: str) -> list[tuple[np.ndarray, bool]]:
    """The lines or rings of one LineString, MultiLineString, Polygon or MultiPolygon."""
    depth = {"LineString": 1, "MultiLineString": 2, "Polygon": 2, "MultiPolygon": 3}[kind]
    lists = [(geometry.get("coordinates"), here)]
    for _ in range(depth - 1):
        nested = []
        for value, path in lists:
            if isinstance(value, NumberRows):  # read as a table of points, but one level too shallow
                value = value.as_list()
            if not isinstance(value, list):
                raise DataError(f"{path}: expected a list for a {kind}")
            nested.extend((item, f"{path}[{index}]") for index, item in enumerate(value))
        lists = nested
    closed = kind in ("Polygon", "MultiPolygon")
    lines = []
    for value, path in lists:
        points = json_rows(value, path)
        # a linear ring repeats its first position at the end; a degenerate one stays open
        outline = closed_outline(points, closed)
        lines.append(outline if outline is not None else (points, False))
    return lines


# ---------------------------------------------------------------- for diff, which reads SVG output back


#: Elements whose content is not drawn where it stands (templates, clip paths, ...).
NOT_DRAWN = {"defs", "symbol", "clipPath", "mask", "marker", "pattern", "metadata", "title", "desc", "style"}


class SvgElement:
    """An element to name in messages: ``<path id="p1">`` or ``<path> number 3``."""

    def __init__(self, element: Any, name: str, number: int | None, line: int | None) -> None:
        self.element, self.name, self.line = element, name, line
        element_id = element.get("id")
        if element_id:
            self.label = f'<{name} id="{element_id}">'
        else:
            self.label = f"<{name}>" if number is None else f"<{name}> number {number}"

    def error(self, message: str) -> DataError:
        return DataError(f"{self.label}: {message}", line=self.line)


def svg_element(element: Any, name: str, number: int | None = None, line: int | None = None) -> SvgElement:
    """How the functions below name an element in messages, at its line."""
    return SvgElement(element, name, number, line)


def parse_transform(text: str, where: SvgElement) -> Affine:
    """A transform attribute as one affine map (a, b, c, d, e, f):
    x' = a x + c y + e, y' = b x + d y + f (the SVG reader's grammar)."""
    return svgtransform.parse_transform(text, where.error)


def compose_transforms(outer: Affine, inner: Affine) -> Affine:
    """The map ``outer(inner(p))``."""
    return svgtransform.compose(outer, inner)


def apply_transform(transform: Affine, points: np.ndarray, where: SvgElement) -> np.ndarray:
    """Points (n, 2) mapped by ``transform``, element-wise."""
    return svgtransform.apply_affine(transform, points, where.error)


def number_pairs(text: str, where: SvgElement) -> np.ndarray:
    """A points attribute as (n, 2) floats (the SVG reader's grammar)."""
    return point_pairs(text, where.error)


_PATH_TOKEN = re.compile(r"[\x20\t\n\r,]*(?:([MmLlHhVvZzCcSsQqTtAa])|(" + NUMBER + "))")
_TRAILING = re.compile(r"[\x20\t\n\r,]*")


def path_tokens(text: str, where: SvgElement) -> list[tuple[str, Any, int]]:
    """Path data as ("command", letter, character) and ("number", value,
    character) tokens, in the SVG path grammar (curved commands included)."""
    tokens: list[tuple[str, Any, int]] = []
    position = 0
    while (match := _PATH_TOKEN.match(text, position)) is not None:
        if match.group(1):
            tokens.append(("command", match.group(1), match.start(1) + 1))
        else:
            value = float(match.group(2))
            if not math.isfinite(value):
                raise where.error(f"d: number out of range for double precision: {match.group(2)[:40]!r}")
            tokens.append(("number", value, match.start(2) + 1))
        position = match.end()
    rest = _TRAILING.match(text, position).end()
    if rest != len(text):
        raise where.error(f"d: unexpected {text[rest]!r} at character {rest + 1}")
    return tokens
