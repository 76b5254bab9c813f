"""SVG in, as a browser draws it: control points from a drawing, in the
outermost ``<svg>``'s user space.

What is read: every drawn ``<polyline>``, ``<polygon>``, ``<line>`` and
``<rect>``, and the straight runs of every ``<path>``
(spline_cli.readers.outlines), one curve per element or run.  What places
them: the ``transform`` of every element on the way (groups, links,
``<switch>``, the shapes themselves); nested ``<svg>`` viewports (x, y,
width, height, viewBox and preserveAspectRatio, SVG 1.1 section 7.8);
``<use>`` (href or xlink:href, x and y, its own transform) of any element,
of a nested ``<svg>`` (the use's width and height win) or of a ``<symbol>``
(a viewport of the use's width and height with the symbol's viewBox); and
the outermost ``<svg>``'s own transform, which browsers apply to the
picture after the viewBox, about the picture's centre (CSS Transforms 1:
transform-origin 50% 50% for the outermost svg).  The points are expressed
in the outermost element's user space (its viewBox coordinates), the space
an author draws in, so that drawing the curves there, in a document with
the same size and viewBox, puts them where a browser shows the original.
The outermost viewBox-to-viewport scaling itself is not applied.

What is not read: content of ``<defs>``, ``<symbol>`` (except through
``<use>``), ``<clipPath>``, ``<mask>``, ``<marker>``, ``<pattern>``,
``<metadata>``, text, images and elements of other namespaces; elements
with ``display: none`` (attribute or style) and their content; all but the
chosen child of a ``<switch>``; a ``<use>`` in a reference cycle (a
browser draws nothing for it: skipped with a warning).  Clipping is not
applied: points outside a nested viewport are kept.  Circles, ellipses
and curved path segments have no control points: they are counted in one
warning per document.  Rounded rectangles are read through their four
corners (their arcs have no control points), counted in the same warning.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.model.control import ControlCurve
from spline_cli.readers.outlines import closed_outline, path_outlines, point_pairs
from spline_cli.readers.safexml import parse_xml
from spline_cli.readers.sources import Warn
from spline_cli.readers.svgtransform import (
    IDENTITY,
    Affine,
    apply_affine,
    as_matrix,
    compose,
    inverse,
    is_translation,
    parse_aspect_ratio,
    parse_length,
    parse_transform,
    parse_view_box,
    translation,
    viewbox_transform,
)

SVG_NAMESPACE = "{http://www.w3.org/2000/svg}"
XLINK_HREF = "{http://www.w3.org/1999/xlink}href"
#: Elements read as curves.
SHAPES = ("polyline", "polygon", "path", "line", "rect")
#: Shapes without control points: counted, skipped.
NO_CONTROL_POINTS = ("circle", "ellipse")
#: Elements whose drawn children are read in place.
GROUPS = ("g", "a")
#: Elements drawn where they stand (anything else, and all it holds, is not).
DRAWN = {*SHAPES, *NO_CONTROL_POINTS, *GROUPS, "switch", "svg", "use"}
#: Elements whose children are drawn where they stand or through a <use>.
DRAWN_CHILDREN = {*GROUPS, "switch", "svg", "symbol"}
#: Elements a <switch> may choose (a comment or an unknown element is passed over).
SWITCH_CHOICES = {*SHAPES, *NO_CONTROL_POINTS, *GROUPS, "switch", "svg", "use", "text", "image", "foreignObject"}
#: spline-cli's own SVG overlays (background, control polygon, points, joints, tangents, curvature comb):
#: reading our output back gives only the curves.
OVERLAY_CLASSES = {"background", "control-polygon", "control-points", "joints", "tangents", "curvature"}
#: Languages a <switch> child's systemLanguage is matched against (as resvg's default).
LANGUAGES = ("en",)
#: Work (elements drawn plus points read) a document may cost per byte, beyond a base: <use> inside
#: <use> multiplies a small file into an enormous drawing, like an XML entity bomb.  Without <use> a
#: document costs less than 2 per byte.
WORK_PER_BYTE = 8
WORK_BASE = 2_000_000


def _local_name(tag: Any) -> str | None:
    """An SVG element's name (SVG namespace or none), else None."""
    if not isinstance(tag, str):  # comments and processing instructions
        return None
    if tag.startswith(SVG_NAMESPACE):
        return tag[len(SVG_NAMESPACE):]
    return None if tag.startswith("{") else tag


class _Label:
    """An element to name in messages: ``<path id="p1">`` or ``<path> number 3``
    (its position among the document's elements of that name).  Made for
    every element read, so its text is only worked out when a message
    needs it."""

    __slots__ = ("drawing", "element", "line")

    def __init__(self, drawing: Drawing, element: Any) -> None:
        self.drawing, self.element = drawing, element
        self.line = drawing.lines.get(element)

    @property
    def text(self) -> str:
        name = _local_name(self.element.tag) or "?"
        element_id = self.element.get("id")
        if element_id:
            return f'<{name} id="{element_id}">'
        number = self.drawing.numbers.get(self.element)
        return f"<{name}>" if number is None else f"<{name}> number {number}"

    def error(self, message: str) -> DataError:
        return DataError(f"{self.text}: {message}", line=self.line)


@dataclass(frozen=True)
class Viewport:
    """The size of the nearest viewport in user units (its viewBox's, or
    its own width and height): what percentages refer to; None if unknown."""

    width: float | None
    height: float | None

    def reference(self, axis: str) -> float | None:
        """What a percentage along ``axis`` ("x" or "y") is a percentage of."""
        return self.width if axis == "x" else self.height


#: The <use> elements an element is drawn through, innermost first, as a linked
#: list (name, outer): copying a tuple per level would cost the square of the depth.
_Via = tuple[str, "_Via | None"]


@dataclass(slots=True)
class _Visit:
    """An element to draw: the map from its parent's coordinates to the
    outermost user space, the viewport around it, the named <use> elements
    it is drawn through, whether it is a use's own reference, and a use's
    width and height for a used <svg>."""

    element: Any
    affine: Affine
    viewport: Viewport
    via: _Via | None = None
    used_directly: bool = False
    size: tuple[float | None, float | None] = (None, None)


class _Tally:
    """What the document holds that is not read, for the one warning line."""

    def __init__(self) -> None:
        self.skipped = {"circle": 0, "ellipse": 0, "curved path segment": 0}
        self.rounded = 0
        self.hidden = 0

    def message(self) -> str | None:
        clauses = []
        skipped = [_counted(count, name) for name, count in self.skipped.items() if count]
        if skipped:
            clauses.append(f"skipped {', '.join(skipped)} (no control points)")
        if self.rounded:
            clauses.append(f"read {_counted(self.rounded, 'rounded rect')} through the corners (their arcs have"
                           " no control points)")
        if self.hidden:
            clauses.append(f"skipped {_counted(self.hidden, 'element')} hidden by display: none")
        return "; ".join(clauses) or None


def _counted(count: int, noun: str) -> str:
    return f"{count} {noun}" if count == 1 else f"{count} {noun}s"


class Drawing:
    """An SVG document's tree with what reading it needs: every element's
    parent, label and line, the first element of each id, the outermost
    viewport, and the <use> elements in a reference cycle."""

    def __init__(self, root: Any, lines: dict[Any, int], size: int | None = None,
                 numbers: dict[Any, int] | None = None) -> None:
        """``size``: the document's length in bytes, which bounds what its
        <use> elements may draw (None: not checked); ``numbers``: every
        element's position among the elements of its name, where the parser
        counted them (it may have dropped elements that draw nothing)."""
        if _local_name(root.tag) != "svg":
            raise DataError(f"not an SVG document: the root element is <{root.tag}>, not <svg>")
        self.root, self.lines = root, lines
        if numbers is not None:
            self.numbers = numbers
        # the C iterator, filtered in C: no recursion over the depth, no Python loop without a <use>
        uses = [*root.iter(SVG_NAMESPACE + "use"), *root.iter("use")]
        self.cyclic = _cyclic_uses(uses, self.parents, self.reference) if uses else set()
        if uses and size is not None:
            budget = WORK_BASE + WORK_PER_BYTE * size
            if _expanded_cost(root, self.reference, self.cyclic, budget + 1) > budget:
                raise DataError(f"the <use> elements of this drawing would repeat its content into more than"
                                f" {WORK_BASE:,} elements and points plus {WORK_PER_BYTE} per byte of the file (<use>"
                                " of <use> of ..., like an XML entity bomb): refusing it")
        self.viewport, self.affine = self._outermost()

    @cached_property
    def parents(self) -> dict[Any, Any]:
        """Every element's parent."""
        return {child: element for element in self.root.iter() for child in element}

    @cached_property
    def numbers(self) -> dict[Any, int]:
        """Every SVG element's position among the document's elements of its name, from 1."""
        counts: dict[str, int] = {}
        numbers = {}
        for element in self.root.iter():
            name = _local_name(element.tag)
            if name is not None:
                counts[name] = numbers[element] = counts.get(name, 0) + 1
        return numbers

    @cached_property
    def ids(self) -> dict[str, Any]:
        """The first element of each id, in document order."""
        ids: dict[str, Any] = {}
        for element in self.root.iter():
            element_id = element.get("id")
            if element_id and element_id not in ids:
                ids[element_id] = element
        return ids

    def label(self, element: Any) -> _Label:
        return _Label(self, element)


    def reference(self, use: Any) -> Any:
        """The element a <use> refers to in this document, else None."""
        href = use.get("href") or use.get(XLINK_HREF) or ""
        href = href.strip()
        return self.ids.get(href[1:]) if href.startswith("#") else None

    # ------------------------------------------------------------ coordinate systems

    def _outermost(self) -> tuple[Viewport, Affine]:
        """The outermost viewport (what percentages inside refer to) and the
        map its own transform makes in its user space: a browser applies that
        transform to the picture, after the viewBox, about the picture's
        centre; here it is V^-1 . O T O^-1 . V with V the viewBox map and O
        the move to the centre."""
        root = self.root
        where = self.label(root)
        box = parse_view_box(root.get("viewBox"), where.error)
        width = _absolute_length(root.get("width"), where, "width")
        height = _absolute_length(root.get("height"), where, "height")
        if box is not None:
            if box[2] == 0 or box[3] == 0:
                raise where.error("viewBox: a zero width or height: a browser draws nothing")
            if width is None and height is None:
                width, height = box[2], box[3]
            elif width is None:
                width = height * box[2] / box[3]
            elif height is None:
                height = width * box[3] / box[2]
        viewport = Viewport(box[2], box[3]) if box is not None else Viewport(width, height)
        text = root.get("transform")
        if text is None or not text.strip():
            return viewport, IDENTITY
        turned = parse_transform(text, where.error)
        if width is None or height is None:
            if is_translation(turned):
                return viewport, turned  # a move does not depend on the centre
            raise where.error("transform: a browser turns or scales the picture about its centre, and this picture"
                              " has no size (give the <svg> a width and height or a viewBox)")
        if width <= 0 or height <= 0:
            raise where.error("a zero or negative width or height: a browser draws nothing")
        to_viewport = IDENTITY if box is None else viewbox_transform(
            box, parse_aspect_ratio(root.get("preserveAspectRatio")), width, height)
        centre = translation(width / 2, height / 2)
        about_centre = compose(compose(centre, turned), translation(-width / 2, -height / 2))
        return viewport, compose(compose(inverse(to_viewport, where.error), about_centre), to_viewport)

    def establish(self, visit: _Visit, name: str) -> tuple[Affine, Viewport] | None:
        """The coordinate system an element draws its content in: its own
        transform and, for a nested <svg>, its viewport; None when a browser
        draws nothing inside (a zero-sized viewport)."""
        element = visit.element
        affine = visit.affine
        text = element.get("transform")
        if text is not None and text.strip():
            affine = compose(affine, parse_transform(text, self.label(element).error))
        if name != "svg":
            return affine, visit.viewport
        where = self.label(element)
        x = parse_length(element.get("x"), where.error, "x", visit.viewport.reference("x"))
        y = parse_length(element.get("y"), where.error, "y", visit.viewport.reference("y"))
        affine = compose(affine, translation(x, y))
        width, height = visit.size
        width = _size(element.get("width"), where, "width", visit.viewport.reference("x")) if width is None else width
        height = (_size(element.get("height"), where, "height", visit.viewport.reference("y"))
                  if height is None else height)
        return _viewport(element, where, affine, width, height)

    def transform_of(self, element: Any) -> Affine:
        """The map from an element's own coordinates (its transform
        included) to the outermost user space, as it stands in the document
        (not through a <use>)."""
        chain = []
        node = element
        while node is not None and node is not self.root:
            chain.append(node)
            node = self.parents.get(node)
        if node is None:
            raise ValueError("the element is not in this document")
        affine, viewport = self.affine, self.viewport
        for node in reversed(chain):
            name = _local_name(node.tag) or ""
            established = self.establish(_Visit(node, affine, viewport), name)
            if established is None:
                raise DataError(f"{self.label(node).text}: a zero-sized viewport: nothing inside is drawn")
            affine, viewport = established
        return affine


def _absolute_length(text: str | None, where: _Label, attribute: str) -> float | None:
    """The outermost <svg>'s width or height in px; None when missing or a
    percentage (of the browser window)."""
    if text is None or not text.strip() or text.strip().endswith("%"):
        return None
    value = parse_length(text, where.error, attribute, None)
    if value < 0:
        raise where.error(f"{attribute}: negative ({text.strip()})")
    return value


def _size(text: str | None, where: _Label, attribute: str, reference: float | None) -> float | None:
    """A viewport's width or height; the default 100% of an unknown viewport is unknown (None)."""
    if (text is None or not text.strip()) and reference is None:
        return None
    value = parse_length(text, where.error, attribute, reference, default="100%")
    if value < 0:
        raise where.error(f"{attribute}: negative ({text})")
    return value


def _viewport(element: Any, where: _Label, affine: Affine, width: float | None,
              height: float | None) -> tuple[Affine, Viewport] | None:
    """The coordinate system inside a viewport of ``width`` x ``height``
    placed by ``affine`` (its viewBox, if any, fitted by preserveAspectRatio)."""
    box = parse_view_box(element.get("viewBox"), where.error)
    if width == 0 or height == 0 or (box is not None and (box[2] == 0 or box[3] == 0)):
        return None
    if box is None:
        return affine, Viewport(width, height)
    if width is None or height is None:
        raise where.error("viewBox: the viewport's width and height are 100% of an outer viewport whose size is"
                          " not given: the scale would be the browser window's")
    fitted = viewbox_transform(box, parse_aspect_ratio(element.get("preserveAspectRatio")), width, height)
    return compose(affine, fitted), Viewport(box[2], box[3])


def _cyclic_uses(uses: list[Any], parents: dict[Any, Any], reference) -> set[Any]:
    """The <use> elements in a reference cycle (SVG 2, 5.6: such a use is in
    error and draws nothing): strongly connected components (Tarjan, walked
    with an explicit stack) of the graph "element -> its children, use -> its
    referenced element", restricted to the uses and their ancestors (only
    they can lead back to a use)."""
    relevant: set[Any] = set()
    for use in uses:
        node = use
        while node is not None and node not in relevant:
            relevant.add(node)
            node = parents.get(node)

    def successors(node: Any) -> list[Any]:
        if _local_name(node.tag) == "use":  # a use draws its reference, not its children
            target = reference(node)
            return [target] if target in relevant else []
        return [child for child in node if child in relevant]

    index: dict[Any, int] = {}
    low: dict[Any, int] = {}
    stack: list[Any] = []
    on_stack: set[Any] = set()
    cyclic: set[Any] = set()
    for start in uses:
        if start in index:
            continue
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        work = [(start, iter(successors(start)))]
        while work:
            node, pending = work[-1]
            for child in pending:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(successors(child))))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member is node:
                            break
                    if len(component) > 1 or node in successors(node):
                        cyclic.update(member for member in component if _local_name(member.tag) == "use")
    return cyclic


def _expanded_cost(root: Any, reference, cyclic: set[Any], cap: int) -> int:
    """An upper bound of the elements and points drawing the document takes,
    every <use> counted as a copy of what it refers to (at most ``cap``):
    each element costs 5 plus half its points or path data's characters (a
    point takes at least two), plus its children if they can be drawn where
    they stand or through a use (containers, viewports, symbols; not defs),
    plus its reference.  Walked with an explicit stack over the reference
    graph, which has no cycle once the uses in cycles are left out; each
    element is costed once."""
    cost: dict[Any, int] = {}
    stack: list[tuple[Any, bool]] = [(root, False)]
    while stack:
        node, ready = stack.pop()
        if node in cost:
            continue
        name = _local_name(node.tag)
        target = reference(node) if name == "use" and node not in cyclic else None
        children = list(node) if name in DRAWN_CHILDREN else []
        if not ready:
            stack.append((node, True))
            stack.extend((child, False) for child in children if child not in cost)
            if target is not None and target not in cost:
                stack.append((target, False))
            continue
        data = node.get("d") or node.get("points") or ""
        total = 5 + len(data) // 2 + sum(cost[child] for child in children)
        if target is not None:
            total += cost[target]
        cost[node] = min(total, cap)
    return cost[root]


def _hidden(element: Any) -> bool:
    """display: none, from the style attribute (which wins) or the presentation attribute."""
    display = element.get("display")
    style = element.get("style")
    if display is None and style is None:
        return False
    if style and "display" in style:
        for declaration in style.split(";"):
            name, _, value = declaration.partition(":")
            if name.strip().lower() == "display":
                display = value
    return display is not None and display.replace("!important", "").strip().lower() == "none"


def _title(element: Any) -> str | None:
    """The text of an element's <title> child (spline-cli writes the curve's id there)."""
    for child in element:
        if _local_name(child.tag) == "title" and child.text and child.text.strip():
            return child.text.strip()
    return None


def _switch_choice(element: Any) -> Any:
    """The child a <switch> draws: the first drawable one whose conditions hold
    (no requiredExtensions: none are supported; systemLanguage English)."""
    for child in element:
        if _local_name(child.tag) not in SWITCH_CHOICES or child.get("requiredExtensions") is not None:
            continue
        languages = child.get("systemLanguage")
        if languages is not None and not any(
                language.strip().split("-")[0].lower() in LANGUAGES for language in languages.split(",")):
            continue
        return child
    return None


# ---------------------------------------------------------------- reading


def parse_svg(data: bytes, warn: Warn) -> list[ControlCurve]:
    """One curve per polyline, polygon, line, rect and straight path run, in
    drawing order (a <use> draws its reference where it stands)."""
    numbers: dict[Any, int] = {}
    root, lines = parse_xml(data, prune=_draws_nothing, name_of=_local_name, numbers=numbers)
    drawing = Drawing(root, lines, len(data), numbers)
    tally = _Tally()
    curves: list[ControlCurve] = []
    for visit, name in _drawn(drawing, tally, warn):
        curves.extend(_shape_curves(drawing, visit, name, tally, warn))
    message = tally.message()
    if message is not None:
        warn(message)
    if not curves:
        raise DataError("no <polyline>, <polygon>, <line>, <rect> or straight <path> segments with points in this"
                        " SVG document")
    return curves


def _draws_nothing(element: Any, parent: Any) -> bool:
    """Whether an element that has just been read (its children, if any,
    dropped already) can go: a group or link without attributes or
    content draws nothing and nothing can refer to it; a <switch> keeps its
    children, since the first one is its choice even if it is empty."""
    return (not element.attrib and _local_name(element.tag) in GROUPS and len(element) == 0
            and _local_name(parent.tag) != "switch")


def element_transform(root: Any, element: Any) -> np.ndarray:
    """The 2x3 matrix [[a, c, e], [b, d, f]] mapping an element's own
    coordinates (its transform included) to the outermost <svg>'s user
    space, the space spline-cli reads points in: the transforms of its
    ancestors, nested <svg> viewports and the outermost element's own
    transform, as a browser applies them.  ``root`` is the document's
    root element (e.g. from spline_cli.readers.safexml.parse_xml)."""
    return as_matrix(Drawing(root, {}).transform_of(element))


def _drawn(drawing: Drawing, tally: _Tally, warn: Warn) -> Iterator[tuple[_Visit, str]]:
    """(visit, name) of every shape drawn, in drawing order: the document
    walked with an explicit stack (no recursion over its depth)."""
    if _hidden(drawing.root):
        tally.hidden += 1
        return
    stack = [_Visit(child, drawing.affine, drawing.viewport) for child in reversed(drawing.root)]
    warned: set[Any] = set()
    while stack:
        visit = stack.pop()
        element = visit.element
        name = _local_name(element.tag)
        if name not in DRAWN:
            continue
        if _hidden(element):
            tally.hidden += 1
            continue
        classes = element.get("class")
        if classes is not None and not OVERLAY_CLASSES.isdisjoint(classes.split()):
            continue
        if name in NO_CONTROL_POINTS:
            tally.skipped[name] += 1
            continue
        established = drawing.establish(visit, name)
        if established is None:
            if element not in warned:
                warned.add(element)
                warn(f"{drawing.label(element).text}: a zero width or height: a browser draws nothing inside,"
                     " skipped")
            continue
        affine, viewport = established
        inside = _Visit(element, affine, viewport, visit.via, visit.used_directly)
        if name in SHAPES:
            yield inside, name
        elif name == "use":
            stack.extend(_used(drawing, inside, warn, warned))
        else:
            if name == "switch":
                choice = _switch_choice(element)
                children = [] if choice is None else [choice]
            else:
                children = list(element)
            stack.extend(_Visit(child, affine, viewport, visit.via) for child in reversed(children))


def _used(drawing: Drawing, visit: _Visit, warn: Warn, warned: set[Any]) -> list[_Visit]:
    """What a <use> draws: its reference, moved by x and y (after the use's
    own transform, already in ``visit.affine``); a <symbol> as a viewport of
    the use's width and height."""
    use = visit.element
    where = drawing.label(use)
    href = (use.get("href") or use.get(XLINK_HREF) or "").strip()
    target = drawing.reference(use)
    problem = None
    if not href:
        problem = "no href: nothing to draw, skipped"
    elif not href.startswith("#"):
        problem = f"href {href[:60]!r} is not in this document (nothing is fetched): skipped"
    elif target is None:
        problem = f"no element has the id {href[1:61]!r}: nothing to draw, skipped"
    elif use in drawing.cyclic:
        problem = f"its reference {href[:61]!r} leads back to itself: a browser draws nothing for it, skipped"
    if problem is not None:
        if use not in warned:
            warned.add(use)
            warn(f"{where.text}: {problem}")
        return []
    x = parse_length(use.get("x"), where.error, "x", visit.viewport.reference("x"))
    y = parse_length(use.get("y"), where.error, "y", visit.viewport.reference("y"))
    affine = compose(visit.affine, translation(x, y))
    # a use of a use stands for it: only the outer one names the curves
    via = visit.via if visit.used_directly or not use.get("id") else (use.get("id"), visit.via)
    name = _local_name(target.tag)
    width = _optional_length(use.get("width"), where, "width", visit.viewport.reference("x"))
    height = _optional_length(use.get("height"), where, "height", visit.viewport.reference("y"))
    if name == "symbol":
        symbol_where = drawing.label(target)
        if width is None:
            width = _size(None, symbol_where, "width", visit.viewport.reference("x"))
        if height is None:
            height = _size(None, symbol_where, "height", visit.viewport.reference("y"))
        established = _viewport(target, symbol_where, affine, width, height)
        if established is None:
            return []
        inner, viewport = established
        return [_Visit(child, inner, viewport, via) for child in reversed(target)]
    size = (width, height) if name == "svg" else (None, None)
    return [_Visit(target, affine, visit.viewport, via, True, size)]


def _optional_length(text: str | None, where: _Label, attribute: str, reference: float | None) -> float | None:
    if text is None or not text.strip():
        return None
    value = parse_length(text, where.error, attribute, reference)
    if value < 0:
        raise where.error(f"{attribute}: negative ({text.strip()})")
    return value


def _shape_curves(drawing: Drawing, visit: _Visit, name: str, tally: _Tally, warn: Warn) -> list[ControlCurve]:
    """The curves of one drawn shape, in the outermost user space."""
    element = visit.element
    where = drawing.label(element)
    pieces: list[tuple[np.ndarray, bool]]
    if name == "path":
        outlines = path_outlines(element.get("d") or "", where.error)
        tally.skipped["curved path segment"] += outlines.curved
        pieces = outlines.runs
        had_points = bool(pieces) or outlines.curved > 0
    elif name in ("polyline", "polygon"):
        points = point_pairs(element.get("points") or "", where.error)
        pieces = [(points, name == "polygon")] if len(points) else []
        had_points = bool(pieces)
    elif name == "line":
        pieces = [(_line_points(element, where, visit.viewport), False)]
        had_points = True
    else:
        rectangle = _rect_points(element, where, visit.viewport, tally)
        if rectangle is None:
            warn(f"{where.text}: a zero or negative width or height: a browser draws nothing, skipped")
            return []
        pieces, had_points = [(rectangle, True)], True
    if not all(np.isfinite(points).all() for points, _ in pieces):
        raise where.error("its coordinates add up beyond the range of double precision numbers")
    read = [outline for outline in (closed_outline(points, closed) for points, closed in pieces) if outline]
    if not read:
        if not had_points:
            warn(f"{where.text}: no points, skipped")
        elif pieces:
            warn(f"{where.text}: fewer than 2 distinct points, skipped")
        return []
    base = _curve_name(element, visit)
    curves = []
    for index, (points, closed) in enumerate(read):
        curve_id = base if len(read) == 1 or base is None else f"{base}.{index}"
        curves.append(ControlCurve(
            points=apply_affine(visit.affine, points, where.error),
            curve_id=curve_id,
            options={"ends": "closed"} if closed else {},
            line=where.line,
        ))
    return curves


def _curve_name(element: Any, visit: _Visit) -> str | None:
    """The element's id (else its <title>), after the ids of the <use>
    elements it is drawn through: ``u`` for a use of the shape itself (or
    of a use of it), ``u/p`` for shape p inside a used group or symbol."""
    names = []
    link = visit.via
    while link is not None:
        names.append(link[0])
        link = link[1]
    names.reverse()
    own = element.get("id") or _title(element)
    if own and not (visit.used_directly and visit.via is not None):
        names.append(own)
    return "/".join(names) or None


def _line_points(element: Any, where: _Label, viewport: Viewport) -> np.ndarray:
    coordinates = [parse_length(element.get(attribute), where.error, attribute, viewport.reference(attribute[0]))
                   for attribute in ("x1", "y1", "x2", "y2")]
    return np.array(coordinates, dtype=float).reshape(2, 2)


def _rect_points(element: Any, where: _Label, viewport: Viewport, tally: _Tally) -> np.ndarray | None:
    """A rect's four corners (clockwise on screen from the top left), None if
    it has no area; rounded corners are counted (their arcs have no control
    points: the curve goes through the corners)."""
    x = parse_length(element.get("x"), where.error, "x", viewport.reference("x"))
    y = parse_length(element.get("y"), where.error, "y", viewport.reference("y"))
    width = parse_length(element.get("width"), where.error, "width", viewport.reference("x"))
    height = parse_length(element.get("height"), where.error, "height", viewport.reference("y"))
    if not (width > 0 and height > 0):
        return None
    rx = _corner_radius(element.get("rx"), where, "rx", viewport.reference("x"))
    ry = _corner_radius(element.get("ry"), where, "ry", viewport.reference("y"))
    if rx is None:
        rx = ry
    if ry is None:
        ry = rx
    if rx and ry and rx > 0 and ry > 0:  # SVG 1.1, 9.2: either radius 0 means square corners
        tally.rounded += 1
    return np.array([[x, y], [x + width, y], [x + width, y + height], [x, y + height]], dtype=float)


def _corner_radius(text: str | None, where: _Label, attribute: str, reference: float | None) -> float | None:
    """rx or ry; None when missing, "auto" or negative (then the other one is used)."""
    if text is None or not text.strip() or text.strip() == "auto":
        return None
    value = parse_length(text, where.error, attribute, reference)
    return None if value < 0 else value
