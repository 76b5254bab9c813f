"""Colours for SVG styling options (--stroke, --background): a small safe
grammar, so that no user text reaches an SVG attribute unchecked.

Accepted: ``#rgb`` and ``#rrggbb`` hex, ``rgb(r, g, b)`` with integers
0..255 or percentages 0..100%, and the 147 colour keywords of SVG 1.1 / CSS 3
(case-insensitive).  The result is a canonical spelling (lower case, no
spaces), which is what gets written.
"""

from __future__ import annotations

import re

from spline_cli.common.errors import shortened

#: The colour keywords of SVG 1.1 (section 4.4), the same as CSS 3's.
COLOR_NAMES = frozenset("""
aliceblue antiquewhite aqua aquamarine azure beige bisque black blanchedalmond blue blueviolet brown
burlywood cadetblue chartreuse chocolate coral cornflowerblue cornsilk crimson cyan darkblue darkcyan
darkgoldenrod darkgray darkgreen darkgrey darkkhaki darkmagenta darkolivegreen darkorange darkorchid
darkred darksalmon darkseagreen darkslateblue darkslategray darkslategrey darkturquoise darkviolet
deeppink deepskyblue dimgray dimgrey dodgerblue firebrick floralwhite forestgreen fuchsia gainsboro
ghostwhite gold goldenrod gray grey green greenyellow honeydew hotpink indianred indigo ivory khaki
lavender lavenderblush lawngreen lemonchiffon lightblue lightcoral lightcyan lightgoldenrodyellow
lightgray lightgreen lightgrey lightpink lightsalmon lightseagreen lightskyblue lightslategray
lightslategrey lightsteelblue lightyellow lime limegreen linen magenta maroon mediumaquamarine
mediumblue mediumorchid mediumpurple mediumseagreen mediumslateblue mediumspringgreen mediumturquoise
mediumvioletred midnightblue mintcream mistyrose moccasin navajowhite navy oldlace olive olivedrab
orange orangered orchid palegoldenrod palegreen paleturquoise palevioletred papayawhip peachpuff peru
pink plum powderblue purple red rosybrown royalblue saddlebrown salmon sandybrown seagreen seashell
sienna silver skyblue slateblue slategray slategrey snow springgreen steelblue tan teal thistle tomato
turquoise violet wheat white whitesmoke yellow yellowgreen
""".split())

_HEX = re.compile(r"#(?:[0-9a-f]{3}|[0-9a-f]{6})")
_RGB = re.compile(r"rgb\((\d{1,3}%?),(\d{1,3}%?),(\d{1,3}%?)\)")


def parse_color(text: str) -> str:
    """The canonical spelling of a colour; ValueError (with the accepted
    forms) for anything else."""
    value = re.sub(r"\s+", "", str(text)).lower()
    if _HEX.fullmatch(value) or value in COLOR_NAMES:
        return value
    match = _RGB.fullmatch(value)
    if match:
        parts = match.groups()
        if len({part.endswith("%") for part in parts}) == 1 and all(
            int(part.rstrip("%")) <= (100 if part.endswith("%") else 255) for part in parts
        ):
            return "rgb(" + ",".join(str(int(part.rstrip("%"))) + ("%" if part.endswith("%") else "")
                                      for part in parts) + ")"
    raise ValueError(
        f"{shortened(text)} is not a colour (use #rgb, #rrggbb, rgb(r,g,b) with 0-255 or 0-100%, or a name such as"
        " steelblue)"
    )
