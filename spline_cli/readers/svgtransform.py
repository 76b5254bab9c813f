"""SVG coordinate systems: transform lists, lengths, viewBox and
preserveAspectRatio, as 2-D affine maps.

An affine map is the 6-tuple (a, b, c, d, e, f) of SVG's ``matrix()``:
x' = a x + c y + e, y' = b x + d y + f, i.e. the 2x3 matrix
[[a, c, e], [b, d, f]].  Maps are composed in Python floats in a fixed
order and applied element-wise (no BLAS), so the digits are the same on
every machine.  Rotations by multiples of 90 degrees and skews by multiples
of 45 degrees are exact: ``rotate(90)`` maps (1, 0) to (0, 1), not to
(6.1e-17, 1).

``transform_matrix`` (a transform attribute) and
spline_cli.readers.svgdrawing.element_transform (an element's whole chain)
are the public entry points for other readers of SVG.
"""

from __future__ import annotations

import math
import re
from typing import Literal

import numpy as np

from spline_cli.common.errors import DataError, shortened
from spline_cli.readers.outlines import NUMBER, Fail, number_list

Affine = tuple[float, float, float, float, float, float]
IDENTITY: Affine = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)

_TRANSFORM = re.compile(r"[\x20\t\n\r,]*([A-Za-z]+)[\x20\t\n\r]*\(([^)]*)\)")
_TRAILING = re.compile(r"[\x20\t\n\r,]*")
#: How many numbers each transform function takes.
TRANSFORM_ARITY = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
                   "skewX": (1,), "skewY": (1,)}
#: CSS absolute units in user units (px), CSS Values 3, 6.2.
UNITS = {"": 1.0, "px": 1.0, "in": 96.0, "cm": 96.0 / 2.54, "mm": 96.0 / 25.4, "q": 96.0 / 101.6,
         "pt": 96.0 / 72.0, "pc": 16.0}
_LENGTH = re.compile(r"[\x20\t\n\r]*(" + NUMBER + r")[\x20\t\n\r]*([A-Za-z]*|%)[\x20\t\n\r]*")
ALIGNMENTS = {"none", *(f"x{x}Y{y}" for x in ("Min", "Mid", "Max") for y in ("Min", "Mid", "Max"))}


def _default_fail(message: str) -> DataError:
    return DataError(message)


# ---------------------------------------------------------------- affine algebra


def compose(outer: Affine, inner: Affine) -> Affine:
    """The map ``outer(inner(p))`` (the matrix product outer · inner)."""
    if inner == IDENTITY:
        return outer
    if outer == IDENTITY:
        return inner
    a1, b1, c1, d1, e1, f1 = outer
    a2, b2, c2, d2, e2, f2 = inner
    return (a1 * a2 + c1 * b2, b1 * a2 + d1 * b2, a1 * c2 + c1 * d2, b1 * c2 + d1 * d2,
            a1 * e2 + c1 * f2 + e1, b1 * e2 + d1 * f2 + f1)


def translation(x: float, y: float) -> Affine:
    return (1.0, 0.0, 0.0, 1.0, float(x), float(y))


def inverse(affine: Affine, fail: Fail = _default_fail) -> Affine:
    """The inverse map; a map that flattens the plane has none."""
    a, b, c, d, e, f = affine
    if (b, c) == (0.0, 0.0):  # scale and translation: no cross terms to round
        if a == 0 or d == 0:
            raise fail("the transform flattens the drawing to a line or a point: it cannot be undone")
        return (1.0 / a, 0.0, 0.0, 1.0 / d, -e / a, -f / d)
    det = a * d - b * c
    if det == 0 or not math.isfinite(det):
        raise fail("the transform flattens the drawing to a line or a point: it cannot be undone")
    return (d / det, -b / det, -c / det, a / det, (c * f - d * e) / det, (b * e - a * f) / det)


def is_translation(affine: Affine) -> bool:
    return affine[:4] == IDENTITY[:4]


def rotation(degrees: float) -> Affine:
    """rotate(degrees) about the origin; exact for multiples of 90 degrees
    (the angle is reduced to the nearest quarter turn first, and quarter
    turns are swaps and sign changes)."""
    turn = math.fmod(degrees, 360.0)
    quarters = round(turn / 90.0)
    rest = turn - 90.0 * quarters
    if rest == 0:
        cos, sin = 1.0, 0.0
    else:
        radians = math.radians(rest)
        cos, sin = math.cos(radians), math.sin(radians)
    for _ in range(quarters % 4):
        cos, sin = -sin, cos  # a further quarter turn
    return (cos, sin, -sin, cos, 0.0, 0.0)


def _skew_tangent(degrees: float, fail: Fail, name: str) -> float:
    """tan(degrees), exact at multiples of 45 degrees; refused at 90 + 180 k."""
    turn = math.fmod(degrees, 180.0)
    if turn < 0:
        turn += 180.0
    exact = {0.0: 0.0, 45.0: 1.0, 135.0: -1.0}
    if turn in exact:
        return exact[turn]
    if turn == 90.0:
        raise fail(f"transform: {name}({_number(degrees)}) skews by a right angle: the drawing would be infinitely"
                   " long (a browser draws nothing)")
    return math.tan(math.radians(turn))


def _number(value: float) -> str:
    return f"{value:g}"


# ---------------------------------------------------------------- transform attributes


def parse_transform(text: str, fail: Fail = _default_fail) -> Affine:
    """A transform attribute (a list of matrix, translate, scale, rotate,
    skewX and skewY, applied right to left) as one affine map."""
    result = IDENTITY
    position = 0
    while True:
        match = _TRANSFORM.match(text, position)
        if match is None:
            break
        name = match.group(1)
        if name not in TRANSFORM_ARITY:
            raise fail(f"transform: unknown function {shortened(name)}")
        values = number_list(match.group(2), fail, f"transform {name}()").tolist()
        if len(values) not in TRANSFORM_ARITY[name]:
            counts = " or ".join(str(count) for count in TRANSFORM_ARITY[name])
            raise fail(f"transform: {name}() takes {counts} numbers, got {len(values)}")
        result = compose(result, _transform_function(name, values, fail))
        position = match.end()
    rest = _TRAILING.match(text, position).end()
    if rest != len(text):
        raise fail(f"transform: cannot read {text[rest:rest + 20]!r}")
    return result


def transform_matrix(text: str) -> np.ndarray:
    """A transform attribute as its 2x3 matrix [[a, c, e], [b, d, f]]
    (points map as matrix @ [x, y, 1]); bad text is a DataError."""
    a, b, c, d, e, f = parse_transform(text)
    return np.array([[a, c, e], [b, d, f]], dtype=float)


def as_matrix(affine: Affine) -> np.ndarray:
    """An affine map as its 2x3 matrix [[a, c, e], [b, d, f]]."""
    a, b, c, d, e, f = affine
    return np.array([[a, c, e], [b, d, f]], dtype=float)


def _transform_function(name: str, values: list[float], fail: Fail) -> Affine:
    if name == "matrix":
        a, b, c, d, e, f = values
        return (a, b, c, d, e, f)
    if name == "translate":
        return translation(values[0], values[1] if len(values) > 1 else 0.0)
    if name == "scale":
        return (values[0], 0.0, 0.0, values[1] if len(values) > 1 else values[0], 0.0, 0.0)
    if name == "rotate":
        turned = rotation(values[0])
        if len(values) == 3:  # about (cx, cy): translate(cx, cy) rotate translate(-cx, -cy)
            cx, cy = values[1], values[2]
            turned = compose(compose(translation(cx, cy), turned), translation(-cx, -cy))
        return turned
    if name == "skewX":
        return (1.0, 0.0, _skew_tangent(values[0], fail, name), 1.0, 0.0, 0.0)
    return (1.0, _skew_tangent(values[0], fail, name), 0.0, 1.0, 0.0, 0.0)  # skewY


def apply_affine(affine: Affine, points: np.ndarray, fail: Fail = _default_fail) -> np.ndarray:
    """Points (n, 2) mapped by ``affine``, element-wise (no BLAS: the same
    digits on every machine); the identity leaves them untouched."""
    if affine == IDENTITY:
        return points
    a, b, c, d, e, f = affine
    x, y = points[:, 0], points[:, 1]
    with np.errstate(over="ignore", invalid="ignore"):  # reported below
        if is_translation(affine):
            mapped = np.column_stack((x + e, y + f))
        else:
            mapped = np.column_stack((a * x + c * y + e, b * x + d * y + f))
    if not np.isfinite(mapped).all():
        raise fail("its transforms take the points out of the range of double precision numbers")
    return mapped


# ---------------------------------------------------------------- lengths and viewports


def parse_length(text: str | None, fail: Fail, attribute: str, reference: float | None,
                 default: float | Literal["100%"] = 0.0) -> float:
    """A length attribute in user units: a number, a number with an
    absolute unit (px, in, cm, mm, Q, pt, pc), or a percentage of
    ``reference`` (the nearest viewport's width, height or normalised
    diagonal; None when it is unknown).  Missing or blank: ``default``."""
    if text is None or not text.strip():
        if default == "100%":
            return _percent(100.0, reference, fail, attribute, "100% (the default)")
        return float(default)
    match = _LENGTH.fullmatch(text)
    if match is None:
        raise fail(f"{attribute}: not a length: {text.strip()[:30]!r}")
    number, unit = match.group(1), match.group(2).lower()
    value = float(number)
    if unit == "%":
        result = _percent(value, reference, fail, attribute, text.strip())
    elif unit in UNITS:
        result = value * UNITS[unit]
    else:
        raise fail(f"{attribute}: unit {match.group(2)!r} is not supported (it depends on fonts or the window);"
                   " use a plain number, px, mm, cm, in, pt, pc or %")
    if not math.isfinite(result):
        raise fail(f"{attribute}: number out of range for double precision: {shortened(number)}")
    return result


def _percent(value: float, reference: float | None, fail: Fail, attribute: str, shown: str) -> float:
    if reference is None:
        raise fail(f"{attribute}: {shown} of a viewport whose size is not given (the outermost <svg> has no"
                   " viewBox, width or height): its size would be the browser window's")
    return value / 100.0 * reference


def parse_view_box(text: str | None, fail: Fail) -> tuple[float, float, float, float] | None:
    """A viewBox attribute as (x, y, width, height), None when absent.  A
    negative width or height is an error (SVG 1.1, 7.7); zero is allowed
    (it disables rendering, which the caller decides on)."""
    if text is None or not text.strip():
        return None
    values = number_list(text, fail, "viewBox").tolist()
    if len(values) != 4:
        raise fail(f"viewBox: expected 4 numbers (x y width height), got {len(values)}")
    x, y, width, height = values
    if width < 0 or height < 0:
        raise fail(f"viewBox: a negative width or height ({_number(width)} {_number(height)})")
    return x, y, width, height


def parse_aspect_ratio(text: str | None) -> tuple[str, bool]:
    """preserveAspectRatio as (alignment, slice); what a browser does with
    a value it cannot read: the default, xMidYMid meet."""
    words = (text or "").split()
    if words[:1] == ["defer"]:
        words = words[1:]
    if not words or words[0] not in ALIGNMENTS or len(words) > 2 or words[1:] not in ([], ["meet"], ["slice"]):
        return "xMidYMid", False
    return words[0], words[1:] == ["slice"]


def viewbox_transform(view_box: tuple[float, float, float, float], aspect: tuple[str, bool],
                      width: float, height: float) -> Affine:
    """The map from a viewBox to a viewport of ``width`` x ``height`` at
    the origin (SVG 1.1, 7.8; SVG 2, 8.2 "equivalent transform of an SVG
    viewport").  Both boxes have a positive size."""
    x, y, box_width, box_height = view_box
    align, slice_ = aspect
    scale_x, scale_y = width / box_width, height / box_height
    if align != "none":
        scale_x = scale_y = max(scale_x, scale_y) if slice_ else min(scale_x, scale_y)
    shift_x, shift_y = -x * scale_x, -y * scale_y
    if align != "none":
        spare_x, spare_y = width - box_width * scale_x, height - box_height * scale_y
        shift_x += {"Min": 0.0, "Mid": spare_x / 2, "Max": spare_x}[align[1:4]]
        shift_y += {"Min": 0.0, "Mid": spare_y / 2, "Max": spare_y}[align[5:8]]
    return (scale_x, 0.0, 0.0, scale_y, shift_x, shift_y)
