"""SVG input checked against a real renderer (issue 11): the points
spline-cli reads from a drawing are where resvg (PyPI's resvg-py) draws it.

Each drawing is rendered twice at the same size, every shape filled black
(a user style sheet: fill only, no stroke, no gradients, no text): once as
it is, and once as the curves spline-cli reads from it, drawn as plain
polygons in a document with the same width, height, viewBox and
preserveAspectRatio and nothing else (no transform, no <use>, no nested
viewport).  The two pictures must agree pixel for pixel, up to a few pixels
of antialiasing.  Every position the reader gets wrong, every transform it
forgets or applies twice, shows up as pixels of one picture that are not in
the other.

What the reader deliberately does not read is taken out of the original
first (and only that): circles, ellipses and paths with curved segments
(they have no control points), clip paths (the reader keeps points outside
a clip), and a rect's rounded corners (the reader goes through its
corners).  Straight lines have no area and do not show in a filled picture;
their points are checked exactly in tests/test_svg_as_drawn.py.

resvg 0.48 applies a transform on the outermost <svg> inside the viewBox,
where browsers apply it to the picture, about its centre (resvg issue 899).
For those drawings the original is rendered as browsers draw it: its
content in a nested viewport of the same size and viewBox, inside a group
carrying the transform about the picture's centre.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from spline_cli.readers.files import parse_bytes

MISSING = "{} (the test extra) is not installed: pip install -e '.[test]'"
resvg_py = pytest.importorskip("resvg_py", reason=MISSING.format("resvg-py"))
Image = pytest.importorskip("PIL.Image", reason=MISSING.format("pillow"))

DRAWINGS = Path(__file__).resolve().parent / "drawings"
SVG = "http://www.w3.org/2000/svg"
XLINK = "http://www.w3.org/1999/xlink"
FILLED = ("* { fill: #000 !important; fill-opacity: 1 !important; stroke: none !important;"
          " opacity: 1 !important; fill-rule: evenodd !important; filter: none !important }"
          " text, image { display: none !important }")
CURVED = re.compile(r"[CcSsQqTtAa]")
ROOT_SIZE = ("width", "height", "viewBox", "preserveAspectRatio")


def render(document: bytes, zoom: float) -> np.ndarray:
    """Grey levels (rows, columns) of a document rendered by resvg, filled black on white.
    At CSS's 96 dots per inch (resvg-py's default of 0 makes 1in, 1cm, 1mm zero)."""
    png = resvg_py.svg_to_bytes(svg_string=document.decode("utf-8"), background="#ffffff", style_sheet=FILLED,
                                zoom=zoom, dpi=96)
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("L"), dtype=int)


def local(element) -> str:
    return etree.QName(element).localname if isinstance(element.tag, str) else ""


def comparable(document: bytes) -> bytes:
    """The drawing without what the reader deliberately leaves out: circles,
    ellipses and curved paths, clip paths and masks, rounded corners; every
    shape and <use> given an id, so that the curves read can be told apart."""
    root = etree.fromstring(document)
    for number, element in enumerate(list(root.iter())):
        name = local(element)
        if name in ("circle", "ellipse") or (name == "path" and CURVED.search(element.get("d") or "")):
            element.getparent().remove(element)
            continue
        for attribute in ("clip-path", "mask", "rx", "ry"):
            element.attrib.pop(attribute, None)
        if name in ("polyline", "polygon", "path", "rect", "use") and not element.get("id"):
            element.set("id", f"shape{number}")
    return etree.tostring(root)


def as_browsers_draw(document: bytes) -> bytes:
    """The drawing with its outermost transform applied as browsers apply it
    (to the picture, after the viewBox, about its centre): a group with that
    transform around a nested viewport of the same size and viewBox."""
    root = etree.fromstring(document)
    transform = root.attrib.pop("transform", None)
    if transform is None:
        return document
    box = root.get("viewBox")
    width = float(root.get("width") or box.split()[2])
    height = float(root.get("height") or box.split()[3])
    outer = etree.Element(f"{{{SVG}}}svg", width=str(width), height=str(height), nsmap={None: SVG, "xlink": XLINK})
    group = etree.SubElement(outer, f"{{{SVG}}}g", transform=(
        f"translate({width / 2!r} {height / 2!r}) {transform} translate({-width / 2!r} {-height / 2!r})"))
    inner = etree.SubElement(group, f"{{{SVG}}}svg", width=str(width), height=str(height))
    for attribute in ("viewBox", "preserveAspectRatio"):
        if root.get(attribute) is not None:
            inner.set(attribute, root.get(attribute))
    inner.extend(list(root))
    return etree.tostring(outer)


def as_read(document: bytes) -> bytes:
    """The curves spline-cli reads from the drawing, as plain polygons in a
    document of the same size and viewBox: one <path> per shape drawn (its
    subpaths together, as the original fills them)."""
    root = etree.fromstring(document)
    curves = parse_bytes(document, "drawing.svg", "svg")
    shapes: list[list[str]] = []
    previous = None
    for curve in curves:
        name, _, index = curve.curve_id.rpartition(".") if "." in curve.curve_id else (curve.curve_id, "", "")
        if name != previous or index in ("", "0"):
            shapes.append([])
        previous = name
        shapes[-1].append("M " + " L ".join(f"{x!r} {y!r}" for x, y in curve.points.tolist()) + " Z")
    attributes = "".join(f' {name}="{root.get(name)}"' for name in ROOT_SIZE if root.get(name) is not None)
    body = "".join(f'<path d="{" ".join(subpaths)}"/>' for subpaths in shapes)
    return f'<svg xmlns="{SVG}"{attributes}>{body}</svg>'.encode()


def assert_drawn_alike(document: bytes, zoom: float = 1.0, tolerance: int = 2) -> None:
    """The original (as browsers draw it) and the curves read cover the same pixels."""
    kept = comparable(document)
    original = render(as_browsers_draw(kept), zoom) < 128
    read = render(as_read(kept), zoom) < 128
    assert original.sum() > 50, "the drawing must show something to compare"
    differing = int((original ^ read).sum())
    assert differing <= tolerance, f"{differing} of {int(original.sum())} pixels differ"


def drawing(attributes: str, body: str) -> bytes:
    return (f'<svg xmlns="{SVG}" xmlns:xlink="{XLINK}" width="200" height="160" {attributes}>{body}</svg>').encode()


# ---------------------------------------------------------------- made for the test

TRIANGLE = '<polygon points="0,0 10,2 4,9"/>'
NAMED_TRIANGLE = '<polygon id="p" points="0,0 10,2 4,9"/>'
CASES = {
    "groups": ("", '<g transform="translate(30 20) rotate(25)"><g transform="scale(2 1.5) skewX(20)">'
                    '<polygon points="0,0 30,0 30,20 10,30"/></g></g>'),
    "viewBox": ('viewBox="-10 -5 50 40"', '<polygon points="0,0 30,3 20,25 2,18"/>'),
    "viewBox meet": ('viewBox="0 0 100 20" preserveAspectRatio="xMaxYMax meet"',
                     '<polygon points="0,0 90,2 60,19 5,15"/>'),
    "viewBox slice": ('viewBox="0 0 100 20" preserveAspectRatio="xMinYMid slice"',
                      '<polygon points="0,0 40,2 30,19 5,15"/>'),
    "viewBox none": ('viewBox="0 0 100 20" preserveAspectRatio="none"', '<polygon points="0,0 90,2 60,19 5,15"/>'),
    "nested svg": ("", '<svg x="20" y="10" width="120" height="90" viewBox="0 0 10 10">'
                       f'{TRIANGLE}<g transform="translate(5 5) scale(0.5)">{TRIANGLE}</g></svg>'),
    "nested svg aspect": ("", '<svg x="20" y="10" width="120" height="60" viewBox="0 0 10 10"'
                              f' preserveAspectRatio="xMaxYMin meet">{TRIANGLE}</svg>'
                              '<svg x="20" y="80" width="120" height="60" viewBox="0 0 10 10"'
                              f' preserveAspectRatio="none">{TRIANGLE}</svg>'),
    "nested svg with its own transform": ("", '<svg x="20" y="10" width="100" height="80" viewBox="0 0 10 10"'
                                              f' transform="rotate(10) translate(15 5)">{TRIANGLE}</svg>'),
    "nested svg in percent": ('viewBox="0 0 400 320"', '<svg x="10%" y="25%" width="50%" height="40%"'
                                                       f' viewBox="0 0 10 10">{TRIANGLE}</svg>'),
    "use": ("", f'<defs><g id="t" transform="skewY(10)">{TRIANGLE}</g></defs>'
                '<use href="#t" x="40" y="30" transform="scale(4)"/><use xlink:href="#t" x="10" y="5"/>'),
    "use of use": ("", f'<defs>{NAMED_TRIANGLE}'
                       '<g id="pair"><use href="#p"/><use href="#p" x="12" transform="rotate(15)"/></g></defs>'
                       '<use href="#pair" transform="translate(20 20) scale(5)"/>'),
    "use of symbol": ("", f'<defs><symbol id="s" viewBox="0 0 10 10">{TRIANGLE}</symbol></defs>'
                          '<use href="#s" x="10" y="10" width="80" height="50"/>'
                          '<use href="#s" x="100" y="60" width="50" height="90"/>'),
    "use of symbol without viewBox": ("", f'<defs><symbol id="s">{TRIANGLE}</symbol></defs>'
                                          '<use href="#s" x="30" y="40" transform="scale(3)"/>'),
    "use of nested svg": ("", '<defs><svg id="v" x="5" y="5" width="20" height="20" viewBox="0 0 10 10">'
                              f'{TRIANGLE}</svg></defs><use href="#v" x="30" y="20" width="120" height="100"/>'),
    "rects in units and percent": ('viewBox="0 0 100 80"', '<rect x="10%" y="5" width="2cm" height="30%"/>'
                                                           '<rect x="60" y="40" width="25" height="10mm" rx="3"'
                                                           ' transform="rotate(-20 60 40)"/>'),
    "paths": ("", '<path transform="matrix(0.9 0.3 -0.2 1.1 20 10)"'
                  ' d="M 0 0 h 60 v 50 l -30 20 z m 80 0 l 40 0 l 0 40 z'
                  ' M 10 100 L 60 90 L 40 130 L 10 100 L 10 100 Z"/>'),
    "switch and hidden": ("", '<switch><polygon systemLanguage="fr" points="0,0 100,0 100,100"/>'
                              '<polygon points="10,10 60,20 30,70"/><polygon points="0,0 200,0 0,100"/></switch>'
                              '<g style="display:none"><polygon points="0,0 200,0 200,160"/></g>'
                              '<polygon display="none" points="0,160 200,0 200,160"/>'),
    "outermost transform": ('transform="rotate(30)"', '<polygon points="40,30 150,40 120,130 60,110"/>'),
    "outermost transform and viewBox": ('viewBox="0 0 50 40" preserveAspectRatio="xMidYMid slice"'
                                        ' transform="translate(10 -5) scale(0.8) skewX(10)"',
                                        '<polygon points="5,5 45,8 30,35 8,30"/>'),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_points_read_are_where_resvg_draws_the_drawing(case):
    attributes, body = CASES[case]
    assert_drawn_alike(drawing(attributes, body))


def test_the_comparison_sees_a_point_one_pixel_off():
    # the check is sharp: the same drawing with one corner moved by one unit fails it
    document = drawing("", '<polygon points="40,30 150,40 120,130 60,110"/>')
    moved = drawing("", '<polygon points="40,30 151,40 120,130 60,110"/>')
    original = render(comparable(document), 1.0) < 128
    read = render(as_read(comparable(moved)), 1.0) < 128
    assert (original ^ read).sum() > 10


def test_the_comparison_sees_a_forgotten_transform():
    document = drawing("", '<g transform="translate(1 0)"><polygon points="40,30 150,40 120,130 60,110"/></g>')
    forgotten = drawing("", '<polygon points="40,30 150,40 120,130 60,110"/>')
    original = render(comparable(document), 1.0) < 128
    read = render(as_read(comparable(forgotten)), 1.0) < 128
    assert (original ^ read).sum() > 10


# ---------------------------------------------------------------- real exports

REAL = {  # file: zoom (small icons are enlarged, so that one unit is several pixels)
    "inkscape-vectors.svg": 2.0,
    "inkscape-kinematics.svg": 2.0,
    "office-prismatic-joint.svg": 0.5,
    "illustrator-sunny.svg": 1.0,
    "illustrator-edit.svg": 1.0,
    "illustrator-mdn-logo.svg": 8.0,
    "sketch-down-arrow.svg": 40.0,
}


@pytest.mark.parametrize("name", sorted(REAL))
def test_points_read_from_a_real_export_are_where_resvg_draws_it(name):
    document = (DRAWINGS / name).read_bytes()
    assert len(document) < 20_000
    assert_drawn_alike(document, REAL[name])


def test_every_real_export_is_compared():
    assert sorted(REAL) == sorted(path.name for path in DRAWINGS.glob("*.svg"))
