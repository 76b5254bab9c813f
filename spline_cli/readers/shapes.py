"""Shapes in: control points from SVG drawings and GeoJSON geometries.

SVG: the points of every ``<polyline>`` and ``<polygon>``, and of every
``<path>`` whose data is made of straight commands (M, L, H, V, Z and their
relative forms), one curve per element (per subpath for a path with several
moveto commands).  A polygon or a closed subpath (Z) gets ``ends: closed`` as
its own option, which an explicit ``--ends`` overrides like any per-curve
option.  The ``transform`` attributes of the element and its ancestors are
applied, so the points are where the drawing shows them (the document's user
space; the root's ``viewBox`` only fits that space into the picture and is
not applied).  The XML is parsed by spline_cli.readers.safexml: entity
declarations (the billion laughs, external entities) are refused, nothing is
fetched.

GeoJSON (RFC 7946): LineString, MultiLineString, Polygon and MultiPolygon
geometries, bare or in a Feature, a FeatureCollection or a
GeometryCollection, one curve per line or ring.  Polygon rings are closed
curves: their repeated closing position is dropped.  Point and MultiPoint
geometries are not curves: they are skipped with a warning.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.control import ControlCurve
from spline_cli.readers.jsonin import check_text, json_rows, load_json
from spline_cli.readers.safexml import parse_xml
from spline_cli.readers.sources import Warn

SVG_NAMESPACE = "{http://www.w3.org/2000/svg}"
#: Elements whose content is not drawn where it stands (templates, clip paths, ...).
NOT_DRAWN = {"defs", "symbol", "clipPath", "mask", "marker", "pattern", "metadata", "title", "desc", "style"}
#: spline-cli's own SVG overlay of the control polygon: reading our output back gives only the curves.
OVERLAY_CLASSES = {"control-polygon", "control-points"}
STRAIGHT_COMMANDS = set("MmLlHhVvZz")
CURVED_COMMANDS = set("CcSsQqTtAa")
CURVED_ADVICE = (
    "convert curves to line segments (e.g. Inkscape: Extensions > Modify Path > Flatten Beziers)"
)
#: An SVG number (SVG 1.1 path grammar): "1.5.5" is 1.5 then .5, "1-2" is 1 then -2.
NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_NUMBER_TOKEN = re.compile(r"[\s,]*(" + NUMBER + ")")
_PATH_TOKEN = re.compile(r"[\s,]*(?:([A-Za-z])|(" + NUMBER + "))")
_TRAILING = re.compile(r"[\s,]*")
_TRANSFORM = re.compile(r"[\s,]*([A-Za-z]+)\s*\(([^)]*)\)")
#: How many numbers each transform function takes.
TRANSFORM_ARITY = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
                   "skewX": (1,), "skewY": (1,)}
IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)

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
    raise ValueError(f"unknown shape format {fmt!r}")


# ---------------------------------------------------------------- SVG


def _local_name(tag: Any) -> str | None:
    """An SVG element's name (SVG namespace or none), else None."""
    if not isinstance(tag, str):  # comments and processing instructions
        return None
    if tag.startswith(SVG_NAMESPACE):
        return tag[len(SVG_NAMESPACE):]
    return None if tag.startswith("{") else tag


class _Element:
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


def parse_svg(data: bytes, warn: Warn) -> list[ControlCurve]:
    """One curve per polyline, polygon and path subpath, in document order."""
    root, lines = parse_xml(data)
    if _local_name(root.tag) != "svg":
        raise DataError(f"not an SVG document: the root element is <{root.tag}>, not <svg>")
    curves: list[ControlCurve] = []
    counts: dict[str, int] = {}
    for element, name, transform in _drawn_elements(root, IDENTITY, lines):
        counts[name] = counts.get(name, 0) + 1
        where = _Element(element, name, counts[name], lines.get(element))
        if name == "path":
            pieces = _path_subpaths(element.get("d") or "", where)
        else:
            points = _number_pairs(element.get("points") or "", where)
            pieces = [(points, name == "polygon")] if len(points) else []
        if not pieces:
            warn(f"{where.label}: no points, skipped")
            continue
        base_id = element.get("id") or _title(element)
        for index, (points, closed) in enumerate(pieces):
            if closed and len(points) > 1 and np.array_equal(points[0], points[-1]):
                points = points[:-1]  # closing the loop again would add a zero-length segment
            curve_id = base_id if len(pieces) == 1 or base_id is None else f"{base_id}.{index}"
            curves.append(ControlCurve(
                points=_apply(transform, points, where),
                curve_id=curve_id,
                options={"ends": "closed"} if closed else {},
                line=where.line,
            ))
    if not curves:
        raise DataError("no <polyline>, <polygon> or <path> with points in this SVG document")
    return curves


def _drawn_elements(parent: Any, transform: tuple[float, ...], lines: dict[Any, int]) -> Iterator:
    """(element, name, transform to user space) of every polyline, polygon and
    path that is drawn, in document order."""
    for child in parent:
        name = _local_name(child.tag)
        if name is None or name in NOT_DRAWN:
            continue
        if name == "g" and OVERLAY_CLASSES & set((child.get("class") or "").split()):
            continue
        text = child.get("transform")
        own = transform
        if text is not None and text.strip():
            own = _compose(transform, _parse_transform(text, _Element(child, name, None, lines.get(child))))
        if name in ("polyline", "polygon", "path"):
            yield child, name, own
        else:
            yield from _drawn_elements(child, own, lines)


def _title(element: Any) -> str | None:
    """The text of an element's <title> child (spline-cli writes the curve's id there)."""
    for child in element:
        if _local_name(child.tag) == "title" and child.text and child.text.strip():
            return child.text.strip()
    return None


def _numbers(text: str, where: _Element, what: str) -> list[float]:
    """The numbers of a list separated by whitespace and/or commas."""
    values = []
    position = 0
    while True:
        match = _NUMBER_TOKEN.match(text, position)
        if match is None:
            break
        values.append(_finite(match.group(1), where, what))
        position = match.end()
    rest = _TRAILING.match(text, position).end()
    if rest != len(text):
        shown = text[rest:rest + 20]
        raise where.error(f"{what}: not a number at character {rest + 1}: {shown!r}")
    return values


def _finite(token: str, where: _Element, what: str) -> float:
    value = float(token)
    if not math.isfinite(value):
        raise where.error(f"{what}: number out of range for double precision: {token!r}")
    return value


def _number_pairs(text: str, where: _Element) -> np.ndarray:
    """A points attribute as (n, 2) floats."""
    values = _numbers(text, where, "points")
    if len(values) % 2:
        raise where.error(f"points: an odd count of numbers ({len(values)}): x and y come in pairs")
    return np.array(values, dtype=float).reshape(-1, 2)


def _path_tokens(text: str, where: _Element) -> list[tuple[str, Any, int]]:
    """("command", letter, at) and ("number", value, at) tokens of path data."""
    tokens = []
    position = 0
    while True:
        match = _PATH_TOKEN.match(text, position)
        if match is None:
            break
        if match.group(1):
            tokens.append(("command", match.group(1), match.start(1) + 1))
        else:
            tokens.append(("number", _finite(match.group(2), where, "d"), match.start(2) + 1))
        position = match.end()
    rest = _TRAILING.match(text, position).end()
    if rest != len(text):
        raise where.error(f"d: unexpected {text[rest]!r} at character {rest + 1}")
    return tokens


def _path_subpaths(text: str, where: _Element) -> list[tuple[np.ndarray, bool]]:
    """The subpaths of straight path data as ((n, 2) points, closed).

    Follows the SVG path grammar: numbers after a command repeat it (after a
    moveto they are linetos), lower-case commands are relative to the
    current point, Z returns to the subpath's start, and a command after Z
    without a moveto starts a new subpath there.  A moveto alone draws
    nothing and gives no curve.
    """
    tokens = _path_tokens(text, where)
    subpaths: list[tuple[list[tuple[float, float]], bool]] = []
    points: list[tuple[float, float]] | None = None
    current = start = (0.0, 0.0)
    command: str | None = None
    index = 0

    def finish(closed: bool) -> None:
        if points is not None and (len(points) > 1 or closed):
            subpaths.append((points, closed))

    while index < len(tokens):
        kind, value, at = tokens[index]
        if kind == "command":
            index += 1
            if value in CURVED_COMMANDS:
                raise where.error(f"curved command {value!r} is not supported; {CURVED_ADVICE}")
            if value not in STRAIGHT_COMMANDS:
                raise where.error(f"d: unknown path command {value!r} at character {at}")
            if command is None and value not in "Mm":
                raise where.error(f"d: path data must start with a moveto 'M', not {value!r}")
            command = value
            if command in "Zz":
                finish(True)
                points, current = None, start
                continue
        elif command is None:
            raise where.error("d: path data must start with a moveto 'M', not a number")
        elif command in "Zz":
            raise where.error(f"d: a number after 'Z' at character {at}: start a new subpath with 'M'")
        elif command in "Mm":
            command = "L" if command == "M" else "l"  # numbers after a moveto are linetos
        arity = 1 if command in "HhVv" else 2
        arguments = tokens[index:index + arity]
        if len(arguments) < arity or any(kind != "number" for kind, _, _ in arguments):
            raise where.error(f"d: {command!r} needs {arity} number{'s' if arity > 1 else ''} at character {at}")
        index += arity
        numbers = [number for _, number, _ in arguments]
        relative = command.islower()
        upper = command.upper()
        if upper == "M":
            finish(False)
            x, y = numbers
            current = start = (current[0] + x, current[1] + y) if relative else (x, y)
            points = [current]
            continue
        if upper == "L":
            x, y = numbers
            target = (current[0] + x, current[1] + y) if relative else (x, y)
        elif upper == "H":
            target = (current[0] + numbers[0] if relative else numbers[0], current[1])
        else:  # V
            target = (current[0], current[1] + numbers[0] if relative else numbers[0])
        if points is None:  # after Z: a new subpath from the closed one's start
            points = [start]
        points.append(target)
        current = target
    finish(False)
    return [(np.array(points, dtype=float), closed) for points, closed in subpaths]


def _parse_transform(text: str, where: _Element) -> tuple[float, ...]:
    """A transform attribute (a list of matrix, translate, scale, rotate,
    skewX and skewY) as one affine map (a, b, c, d, e, f): x' = a x + c y + e,
    y' = b x + d y + f."""
    result = IDENTITY
    position = 0
    while True:
        match = _TRANSFORM.match(text, position)
        if match is None:
            break
        name = match.group(1)
        if name not in TRANSFORM_ARITY:
            raise where.error(f"transform: unknown function {name!r}")
        values = _numbers(match.group(2), where, f"transform {name}()")
        if len(values) not in TRANSFORM_ARITY[name]:
            counts = " or ".join(str(count) for count in TRANSFORM_ARITY[name])
            raise where.error(f"transform: {name}() takes {counts} numbers, got {len(values)}")
        result = _compose(result, _transform_function(name, values))
        position = match.end()
    rest = _TRAILING.match(text, position).end()
    if rest != len(text):
        raise where.error(f"transform: cannot read {text[rest:rest + 20]!r}")
    return result


def _transform_function(name: str, values: list[float]) -> tuple[float, ...]:
    if name == "matrix":
        return tuple(values)
    if name == "translate":
        return (1.0, 0.0, 0.0, 1.0, values[0], values[1] if len(values) > 1 else 0.0)
    if name == "scale":
        return (values[0], 0.0, 0.0, values[1] if len(values) > 1 else values[0], 0.0, 0.0)
    if name == "rotate":
        angle = math.radians(values[0])
        cos, sin = math.cos(angle), math.sin(angle)
        rotation = (cos, sin, -sin, cos, 0.0, 0.0)
        if len(values) == 3:  # about (cx, cy): translate(cx, cy) rotate translate(-cx, -cy)
            cx, cy = values[1], values[2]
            rotation = _compose(_compose((1.0, 0.0, 0.0, 1.0, cx, cy), rotation), (1.0, 0.0, 0.0, 1.0, -cx, -cy))
        return rotation
    if name == "skewX":
        return (1.0, 0.0, math.tan(math.radians(values[0])), 1.0, 0.0, 0.0)
    return (1.0, math.tan(math.radians(values[0])), 0.0, 1.0, 0.0, 0.0)  # skewY


def _compose(outer: tuple[float, ...], inner: tuple[float, ...]) -> tuple[float, ...]:
    """The map ``outer(inner(p))`` (matrix product outer · inner)."""
    a1, b1, c1, d1, e1, f1 = outer
    a2, b2, c2, d2, e2, f2 = inner
    return (a1 * a2 + c1 * b2, b1 * a2 + d1 * b2, a1 * c2 + c1 * d2, b1 * c2 + d1 * d2,
            a1 * e2 + c1 * f2 + e1, b1 * e2 + d1 * f2 + f1)


def _apply(transform: tuple[float, ...], points: np.ndarray, where: _Element) -> np.ndarray:
    """Points (n, 2) mapped to user space, element-wise (no BLAS: the same
    digits on every machine); the identity leaves them untouched."""
    if transform == IDENTITY:
        return points
    a, b, c, d, e, f = transform
    x, y = points[:, 0], points[:, 1]
    with np.errstate(over="ignore", invalid="ignore"):  # reported below
        mapped = np.column_stack((a * x + c * y + e, b * x + d * y + f))
    if not np.isfinite(mapped).all():
        raise where.error("its transform takes the points out of the range of double precision numbers")
    return mapped


# ---------------------------------------------------------------- GeoJSON


def geojson_type(member: Any) -> str | None:
    """The "type" of a GeoJSON member, if it is an object whose type is a
    string (a list or an object there is not a type, and is not hashable)."""
    kind = member.get("type") if isinstance(member, dict) else None
    return kind if isinstance(kind, str) else None


def parse_geojson(data: bytes, warn: Warn) -> list[ControlCurve]:
    """The curves of a GeoJSON text."""
    document = load_json(data)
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
    """((n, dims) positions, closed) for each line or ring of a geometry."""
    label = where or "geometry"
    if geojson_type(geometry) not in GEOJSON_GEOMETRIES:
        raise DataError(f"{label}: expected a GeoJSON geometry object")
    kind = geometry["type"]
    prefix = where + "." if where else ""
    if kind == "GeometryCollection":
        members = geometry.get("geometries")
        if not isinstance(members, list):
            raise DataError(f"{prefix}geometries: expected a list of geometries")
        lines = []
        for index, member in enumerate(members):
            lines.extend(_geometry_lines(member, f"{prefix}geometries[{index}]", warn))
        return lines
    if kind in ("Point", "MultiPoint"):
        warn(f"{label}: a {kind} is not a curve, skipped")
        return []
    coordinates = geometry.get("coordinates")
    here = prefix + "coordinates"
    depth = {"LineString": 1, "MultiLineString": 2, "Polygon": 2, "MultiPolygon": 3}[kind]
    lists = [(coordinates, here)]
    for _ in range(depth - 1):
        nested = []
        for value, path in lists:
            if not isinstance(value, list):
                raise DataError(f"{path}: expected a list for a {kind}")
            nested.extend((item, f"{path}[{index}]") for index, item in enumerate(value))
        lists = nested
    closed = kind in ("Polygon", "MultiPolygon")
    lines = []
    for value, path in lists:
        points = json_rows(value, path)
        if closed and len(points) > 1 and np.array_equal(points[0], points[-1]):
            points = points[:-1]  # a linear ring repeats its first position at the end
        lines.append((points, closed))
    return lines


# ---------------------------------------------------------------- for diff, which reads SVG output back


def svg_element(element: Any, name: str, number: int | None = None, line: int | None = None) -> _Element:
    """How the functions below name an element in messages: ``<path id="p1">``,
    ``<path> number 3`` or ``<path>``, at its line."""
    return _Element(element, name, number, line)


def parse_transform(text: str, where: _Element) -> tuple[float, ...]:
    """A transform attribute as one affine map (a, b, c, d, e, f):
    x' = a x + c y + e, y' = b x + d y + f."""
    return _parse_transform(text, where)


def compose_transforms(outer: tuple[float, ...], inner: tuple[float, ...]) -> tuple[float, ...]:
    """The map ``outer(inner(p))``."""
    return _compose(outer, inner)


def apply_transform(transform: tuple[float, ...], points: np.ndarray, where: _Element) -> np.ndarray:
    """Points (n, 2) mapped by ``transform``, element-wise."""
    return _apply(transform, points, where)


def number_pairs(text: str, where: _Element) -> np.ndarray:
    """A points attribute as (n, 2) floats."""
    return _number_pairs(text, where)


def path_tokens(text: str, where: _Element) -> list[tuple[str, Any, int]]:
    """Path data as ("command", letter, character) and ("number", value,
    character) tokens, in the SVG path grammar (curved commands included)."""
    return _path_tokens(text, where)
