"""The one XML parser of the package: defusedxml, for convert's SVG input
and diff's SVG output alike.

External references are refused and nothing is fetched; a DOCTYPE without
an internal subset (SVG 1.1's own) is fine.  Entity declarations are
refused (the billion laughs, external entities), except the one kind
Adobe Illustrator writes when it keeps its editing data: an internal
subset made only of general entities whose values are plain text (no
reference to another entity, no markup), such as
``<!ENTITY ns_ai "http://ns.adobe.com/AdobeIllustrator/10.0/">``.  Those
cannot nest, and the document is refused if expanding them all would more
than double it (at least 1 MiB of room).  Every problem is a one-line
DataError.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

from spline_cli.common.errors import DataError

_QUOTED = rb"(?:\"[^\"]*\"|'[^']*')"
#: A DOCTYPE with an internal subset: its name, external id, and the subset.
_DOCTYPE = re.compile(rb"<!DOCTYPE\s+[^\s\[>]+(?:\s+(?:SYSTEM\s+" + _QUOTED + rb"|PUBLIC\s+" + _QUOTED + rb"\s+"
                      + _QUOTED + rb"))?\s*\[(.*?)\]\s*>", re.DOTALL)
#: A plain-text general entity: a name and a literal value without &, % or <.
_PLAIN_ENTITY = rb"<!ENTITY\s+([A-Za-z_:][-\w.:]*)\s+(\"[^\"&%<]*\"|'[^'&%<]*')\s*>"
_PLAIN_SUBSET = re.compile(rb"(?:\s++|<!--(?:[^-]|-(?!-))*+-->|" + _PLAIN_ENTITY + rb")*+")
_ENTITY = re.compile(_PLAIN_ENTITY)
#: Where the root element starts (the DOCTYPE must come before it).
_FIRST_ELEMENT = re.compile(rb"<[A-Za-z_:]")
#: Expanded entities may add this much to a document, or its own size if larger.
ENTITY_ROOM = 1 << 20


def plain_entities(data: bytes) -> bool:
    """Whether the document's only entity declarations are plain-text ones
    whose expansion stays within bounds (then the parser may expand them)."""
    first = _FIRST_ELEMENT.search(data)
    prolog = data[:first.start()] if first else data
    doctype = _DOCTYPE.search(prolog)
    if doctype is None or _PLAIN_SUBSET.fullmatch(doctype.group(1)) is None:
        return False
    values = {name: len(value) - 2 for name, value in _ENTITY.findall(doctype.group(1))}
    if not values:
        return False
    body = data[doctype.end():]
    growth = sum(body.count(b"&" + name + b";") * length for name, length in values.items())
    return growth <= max(len(data), ENTITY_ROOM)


def parse_xml(data: bytes | str, kind: str = "XML", prune: Callable[[Any, Any], bool] | None = None,
              name_of: Callable[[Any], str | None] | None = None,
              numbers: dict[Any, int] | None = None) -> tuple[Any, dict[Any, int]]:
    """The root element of an XML document and the line of each element's
    start tag.  ``kind`` names the document in a syntax error: "not
    well-formed XML: ..." by default.

    ``prune(element, parent)``: called for every element as it ends; True
    drops it from the tree at once (with no children left, it is the last
    child of its parent), so that a document of millions of elements that
    matter to no one is parsed in the memory of those that do.
    ``name_of(tag)``: the name elements are counted by (None: not counted);
    ``numbers`` is then filled with each kept element's position among the
    document's elements of its name, from 1, pruned ones included (messages
    name an element by it).
    """
    import xml.etree.ElementTree as ElementTree

    import defusedxml
    from defusedxml.ElementTree import DefusedXMLParser

    lines: dict[Any, int] = {}
    counts: dict[str, int] = {}

    class LineRecorder(ElementTree.TreeBuilder):
        def start(self, tag, attrs):
            element = super().start(tag, attrs)
            lines[element] = parser.parser.CurrentLineNumber
            if name_of is not None and (name := name_of(tag)) is not None:
                counts[name] = numbers[element] = counts.get(name, 0) + 1
            if prune is not None:
                open_elements.append(element)
            return element

        def end(self, tag):
            element = super().end(tag)
            if prune is not None:
                open_elements.pop()
                parent = open_elements[-1] if open_elements else None
                if parent is not None and len(element) == 0 and prune(element, parent):
                    del parent[-1]
                    del lines[element]
                    if numbers is not None:
                        numbers.pop(element, None)
            return element

    open_elements: list[Any] = []

    raw = data if isinstance(data, bytes) else data.encode("utf-8", "surrogatepass")
    parser = DefusedXMLParser(target=LineRecorder(), forbid_dtd=False, forbid_entities=not plain_entities(raw),
                              forbid_external=True)
    try:
        parser.feed(data)
        root = parser.close()
    except defusedxml.EntitiesForbidden as error:
        raise DataError(
            f"XML entity declarations are not allowed (<!ENTITY {error.name} ...>): they can expand"
            " to gigabytes or read other files (only plain-text ones, as Adobe Illustrator writes, are read);"
            " remove them from the DOCTYPE"
        ) from None
    except defusedxml.DTDForbidden:  # pragma: no cover - DTDs are allowed
        raise DataError("XML document type declarations are not allowed") from None
    except defusedxml.ExternalReferenceForbidden as error:
        raise DataError(f"XML external references are not allowed ({error.sysid})") from None
    except ElementTree.ParseError as error:
        line, column = error.position
        reason = str(error).split(":")[0]
        raise DataError(f"not well-formed {kind}: {reason}", line=line, column=column + 1) from None
    except RecursionError:
        raise DataError("XML is nested too deeply") from None
    return root, lines
