"""The one XML parser of the package: defusedxml, for convert's SVG input
and diff's SVG output alike.

Entity declarations (the billion laughs, external entities) and external
references are refused, nothing is fetched; a DOCTYPE without an internal
subset (SVG 1.1's own) is fine.  Every problem is a one-line DataError.
"""

from __future__ import annotations

from typing import Any

from spline_cli.common.errors import DataError


def parse_xml(data: bytes | str, kind: str = "XML") -> tuple[Any, dict[Any, int]]:
    """The root element of an XML document and the line of each element's
    start tag.  ``kind`` names the document in a syntax error: "not
    well-formed XML: ..." by default."""
    import xml.etree.ElementTree as ElementTree

    import defusedxml
    from defusedxml.ElementTree import DefusedXMLParser

    lines: dict[Any, int] = {}

    class LineRecorder(ElementTree.TreeBuilder):
        def start(self, tag, attrs):
            element = super().start(tag, attrs)
            lines[element] = parser.parser.CurrentLineNumber
            return element

    parser = DefusedXMLParser(target=LineRecorder(), forbid_dtd=False, forbid_entities=True,
                              forbid_external=True)
    try:
        parser.feed(data)
        root = parser.close()
    except defusedxml.EntitiesForbidden as error:
        raise DataError(
            f"XML entity declarations are not allowed (<!ENTITY {error.name} ...>): they can expand"
            " to gigabytes or read other files; remove them from the DOCTYPE"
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
