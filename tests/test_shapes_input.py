"""SVG and GeoJSON in (issue 7): control points from drawings and geometries.

Expected points are worked out by hand from the SVG path grammar, the SVG
transform definitions and RFC 7946, never taken from our own output.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from spline_cli.cli.app import cli
from spline_cli.common.errors import DataError
from spline_cli.readers.files import parse_bytes, read_curves
from spline_cli.readers.sources import detect_format

ROOT = Path(__file__).resolve().parent.parent
SVG_OPEN = '<svg xmlns="http://www.w3.org/2000/svg">'


def svg(body: str) -> bytes:
    return f"{SVG_OPEN}{body}</svg>".encode()


def read_svg(body: str, warn=lambda message: None):
    return parse_bytes(svg(body), "drawing.svg", "svg", warn=warn)


def read_geojson(text: str, warn=lambda message: None):
    return parse_bytes(text.encode(), "map.geojson", "geojson", warn=warn)


def run(*args: str, stdin: bytes | str | None = None, code: int = 0):
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.stderr
    return result


def csv_rows(text: str) -> list[list[str]]:
    return [line.split(",") for line in text.splitlines()[1:]]


# ---------------------------------------------------------------- SVG elements


def test_svg_polyline_points_are_one_curve_named_by_its_id():
    (curve,) = read_svg('<polyline id="stroke" points="0,0 10,0 10,5"/>')
    assert curve.points.tolist() == [[0, 0], [10, 0], [10, 5]]
    assert curve.curve_id == "stroke"
    assert curve.options == {}


def test_svg_polygon_is_a_closed_curve_by_default():
    (curve,) = read_svg('<polygon points="0,0 4,0 4,3"/>')
    assert curve.options == {"ends": "closed"}
    assert curve.points.tolist() == [[0, 0], [4, 0], [4, 3]]


def test_svg_polygon_repeating_its_first_point_drops_the_repeat():
    (curve,) = read_svg('<polygon points="0,0 4,0 4,3 0,0"/>')
    assert curve.points.tolist() == [[0, 0], [4, 0], [4, 3]]


def test_svg_elements_without_an_id_are_named_by_their_position():
    curves = read_svg('<polyline points="0 0 1 1"/><polyline id="b" points="0 0 2 2"/><polygon points="0 0 1 0 1 1"/>')
    assert [curve.curve_id for curve in curves] == [None, "b", None]
    # the writers then name a curve by its position among all curves
    result = run("convert", "-", "--type", "linear", "-n", "1", stdin=svg(
        '<polyline points="0 0 1 1"/><polyline id="b" points="0 0 2 2"/>'))
    assert [row[0] for row in csv_rows(result.stdout)] == ["0", "0", "b", "b"]


def test_svg_numbers_follow_the_path_grammar_without_separators():
    # "1.5.5" is 1.5 then .5; "-2-3" is -2 then -3; exponents and signs
    (curve,) = read_svg('<polyline points="1.5.5-2-3 +1e1,-.25E-2"/>')
    assert curve.points.tolist() == [[1.5, 0.5], [-2, -3], [10, -0.0025]]


def test_svg_absolute_path_commands_m_l_h_v():
    (curve,) = read_svg('<path d="M 1 2 L 4 6 H 10 V -1 L 0,0"/>')
    assert curve.points.tolist() == [[1, 2], [4, 6], [10, 6], [10, -1], [0, 0]]
    assert curve.options == {}


def test_svg_relative_path_commands_and_implicit_line_tos():
    # Inkscape's relative form: numbers after m are relative line-tos
    (curve,) = read_svg('<path d="m 10,20 5,0 0,5 h -2 v 3 l 1 1"/>')
    assert curve.points.tolist() == [[10, 20], [15, 20], [15, 25], [13, 25], [13, 28], [14, 29]]


def test_svg_numbers_after_an_absolute_move_to_are_absolute_line_tos():
    (curve,) = read_svg('<path d="M 1 1 2 2 3 1"/>')
    assert curve.points.tolist() == [[1, 1], [2, 2], [3, 1]]


def test_svg_path_z_closes_the_curve():
    (curve,) = read_svg('<path id="tri" d="M 0 0 L 4 0 L 4 3 Z"/>')
    assert curve.options == {"ends": "closed"}
    assert curve.points.tolist() == [[0, 0], [4, 0], [4, 3]]


def test_svg_path_closed_on_its_first_point_drops_the_repeat():
    (curve,) = read_svg('<path d="M 0 0 L 4 0 L 4 3 L 0 0 z"/>')
    assert curve.points.tolist() == [[0, 0], [4, 0], [4, 3]]


def test_svg_path_with_several_subpaths_gives_one_curve_each():
    curves = read_svg('<path id="p" d="M 0 0 L 1 0 L 1 1 Z m 5 5 l 1 0 M 9 9 H 10"/>')
    assert [curve.curve_id for curve in curves] == ["p.0", "p.1", "p.2"]
    # the relative m after Z starts from the closed subpath's first point (0, 0)
    assert [curve.points.tolist() for curve in curves] == [[[0, 0], [1, 0], [1, 1]], [[5, 5], [6, 5]],
                                                            [[9, 9], [10, 9]]]
    assert [curve.options for curve in curves] == [{"ends": "closed"}, {}, {}]


def test_svg_command_after_z_without_move_to_starts_at_the_subpath_start():
    curves = read_svg('<path d="M 2 2 L 3 2 L 3 3 Z L 0 0"/>')
    assert [curve.points.tolist() for curve in curves] == [[[2, 2], [3, 2], [3, 3]], [[2, 2], [0, 0]]]


def test_svg_move_to_alone_draws_nothing():
    (curve,) = read_svg('<path d="M 5 5 M 0 0 L 1 1"/>')
    assert curve.points.tolist() == [[0, 0], [1, 1]]


@pytest.mark.parametrize("command", list("CcSsQqTtAa"))
def test_svg_curved_path_segments_are_skipped_and_counted_in_one_warning(tmp_path, command):
    # a curve has no control points: the straight runs on either side are read, the curve is counted
    arguments = {"C": "1 2 2 1 3 3", "S": "2 2 3 3", "Q": "1 2 2 2", "T": "2 2", "A": "1 1 0 0 1 2 2"}
    drawing = tmp_path / "drawing.svg"
    drawing.write_bytes(svg(f'<path id="p1" d="M -1 0 L 0 0 {command} {arguments[command.upper()]} L 5 5"/>'))
    result = run("convert", str(drawing), "--type", "linear", "-n", "1")
    assert result.stderr == (f"spline-cli: warning: {drawing}: skipped 1 curved path segment (no control points)\n")
    end = {"C": (3, 3), "c": (3, 3), "S": (3, 3), "s": (3, 3), "Q": (2, 2), "q": (2, 2), "T": (2, 2), "t": (2, 2),
           "A": (2, 2), "a": (2, 2)}[command]
    rows = csv_rows(result.stdout)
    assert rows == [["p1.0", "-1.0", "0.0"], ["p1.0", "0.0", "0.0"],
                    ["p1.1", f"{float(end[0])}", f"{float(end[1])}"], ["p1.1", "5.0", "5.0"]]


@pytest.mark.parametrize(
    "data, message",
    [
        ("L 1 1", "must start with a moveto"),
        ("M 0 0 L 1", "'L' needs 2 numbers"),
        ("M 0 0 L 1 1 Z 3 3", "a number after 'Z'"),
        ("M 0 0 X 1 1", "unknown path command 'X'"),
        ("M 0 0 L 1 1e400", "out of range"),
        ("M 0 0 L 1 # 2", "unexpected '#'"),
    ],
    ids=["no-moveto", "missing-number", "number-after-z", "unknown-command", "overflow", "junk"],
)
def test_svg_malformed_path_data_is_a_data_error_naming_the_element(data, message):
    with pytest.raises(DataError, match=message) as caught:
        read_svg(f'<polyline points="0 0 1 1"/>\n<path d="{data}"/>')
    assert str(caught.value).startswith("drawing.svg:2: <path> number 1: ")


def test_svg_odd_count_of_point_numbers_is_refused():
    with pytest.raises(DataError, match=r"<polyline id=\"a\">: points: an odd count of numbers \(3\)"):
        read_svg('<polyline id="a" points="0 0 1"/>')


# ---------------------------------------------------------------- SVG documents


def test_svg_transforms_of_the_element_and_its_ancestors_are_applied():
    # outer translate(10, 20) of inner scale(2, 3) of the element's matrix
    # (x, y) -> (x + y + 1, y): (1, 2) -> (4, 2) -> (8, 6) -> (18, 26)
    (curve,) = read_svg(
        '<g transform="translate(10 20)"><g transform="scale(2,3)">'
        '<polyline transform="matrix(1 0 1 1 1 0)" points="1 2 0 0"/></g></g>'
    )
    assert curve.points.tolist() == [[18, 26], [12, 20]]


def test_svg_transform_list_applies_right_to_left():
    # translate(5) scale(2): (1, 1) -> (2, 2) -> (7, 2)
    (curve,) = read_svg('<polyline transform="translate(5) scale(2)" points="1 1 0 0"/>')
    assert curve.points.tolist() == [[7, 2], [5, 0]]


def test_svg_rotate_about_a_point():
    # rotate(90, 10, 10) turns (20, 10) a quarter turn about (10, 10): (10, 20)
    (curve,) = read_svg('<polyline transform="rotate(90, 10, 10)" points="20 10 10 10"/>')
    np.testing.assert_allclose(curve.points, [[10, 20], [10, 10]], atol=1e-12)


def test_svg_skew_x():
    # skewX(45): x' = x + tan(45 deg) y
    (curve,) = read_svg('<polyline transform="skewX(45)" points="0 2 1 0"/>')
    np.testing.assert_allclose(curve.points, [[2, 2], [1, 0]], rtol=1e-15)


def test_svg_bad_transform_names_the_element():
    with pytest.raises(DataError, match=r'<g id="layer">: transform: rotate\(\) takes 1 or 3 numbers, got 2'):
        read_svg('<g id="layer" transform="rotate(1 2)"><polyline points="0 0 1 1"/></g>')


def test_svg_content_that_is_not_drawn_is_ignored():
    curves = read_svg(
        '<defs><polyline id="template" points="0 0 1 1"/></defs>'
        '<clipPath><polygon points="0 0 1 0 1 1"/></clipPath>'
        '<metadata><polyline points="5 5 6 6"/></metadata>'
        '<other:shape xmlns:other="urn:x"><polyline points="7 7 8 8"/></other:shape>'
        '<a><polyline id="kept" points="2 2 3 3"/></a>'
    )
    assert [curve.curve_id for curve in curves] == ["kept"]


def test_svg_without_the_svg_namespace_is_read():
    (curve,) = parse_bytes(b'<svg><polyline points="0 0 1 1"/></svg>', "x.svg", "svg")
    assert curve.points.tolist() == [[0, 0], [1, 1]]


def test_svg_with_the_svg_1_1_doctype_is_read_without_fetching_it():
    data = (b'<?xml version="1.0" standalone="no"?>\n'
            b'<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">\n'
            + svg('<polyline points="0 0 1 1"/>'))
    (curve,) = parse_bytes(data, "x.svg", "svg")
    assert curve.points.tolist() == [[0, 0], [1, 1]]


def test_svg_without_any_curve_is_refused_after_saying_what_it_skipped():
    warnings = []
    with pytest.raises(DataError, match=r"no <polyline>, <polygon>, <line>, <rect> or straight <path> segments"):
        read_svg('<circle cx="1" cy="1" r="1"/><ellipse cx="1" cy="1" rx="1" ry="2"/><circle r="3"/>'
                 '<path d="M 0 0 C 1 1 2 2 3 0"/>', warnings.append)
    assert warnings == ["drawing.svg: skipped 2 circles, 1 ellipse, 1 curved path segment (no control points)"]


def test_svg_root_that_is_not_svg_is_refused():
    with pytest.raises(DataError, match="not an SVG document: the root element is <html>"):
        parse_bytes(b"<html><polyline points='0 0 1 1'/></html>", "x.svg", "svg")


def test_svg_malformed_xml_names_the_line():
    with pytest.raises(DataError, match="not well-formed XML") as caught:
        parse_bytes(b'<svg>\n<polyline points="0 0 1 1">\n</svg>', "x.svg", "svg")
    assert caught.value.line == 3


# ---------------------------------------------------------------- XML attacks


BILLION_LAUGHS = b"""<?xml version="1.0"?>
<!DOCTYPE svg [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
 <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
 <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
 <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
 <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
 <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
<svg xmlns="http://www.w3.org/2000/svg"><title>&lol9;</title><polyline points="0 0 1 1"/></svg>
"""


def test_svg_billion_laughs_is_refused(tmp_path):
    bomb = tmp_path / "bomb.svg"
    bomb.write_bytes(BILLION_LAUGHS)
    result = run("convert", str(bomb), code=1)
    assert result.stderr.startswith(f"spline-cli: error: {bomb}: XML entity declarations are not allowed")


def test_svg_external_entity_is_refused_and_the_file_is_not_read(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("1 2 3 4")
    attack = tmp_path / "xxe.svg"
    attack.write_bytes(
        f'<?xml version="1.0"?>\n<!DOCTYPE svg [ <!ENTITY xxe SYSTEM "{secret.as_uri()}"> ]>\n'
        f'{SVG_OPEN}<polyline id="&xxe;" points="0 0 1 1"/></svg>'.encode()
    )
    result = run("convert", str(attack), code=1)
    assert "XML entity declarations are not allowed (<!ENTITY xxe" in result.stderr
    assert "1 2 3 4" not in result.stdout + result.stderr


# ---------------------------------------------------------------- SVG on the command line


def test_svg_closed_default_gives_a_closed_curve():
    result = run("convert", "-", "--type", "linear", "-n", "1", stdin=svg('<polygon points="0,0 4,0 4,3"/>'))
    assert csv_rows(result.stdout) == [["0.0", "0.0"], ["4.0", "0.0"], ["4.0", "3.0"], ["0.0", "0.0"]]


def test_svg_explicit_ends_overrides_the_closed_default():
    result = run("convert", "-", "--type", "linear", "-n", "1", "--ends", "clamped",
                 stdin=svg('<polygon points="0,0 4,0 4,3"/>'))
    assert csv_rows(result.stdout) == [["0.0", "0.0"], ["4.0", "0.0"], ["4.0", "3.0"]]


@pytest.mark.parametrize("start", ['<?xml version="1.0"?>\n', "", "\n  <!-- drawing -->\n"])
def test_svg_is_sniffed_on_stdin(start):
    data = start.encode() + svg('<polyline points="0 0 1 2"/>')
    result = run("convert", "-", "--type", "linear", "-n", "1", stdin=data)
    assert csv_rows(result.stdout) == [["0.0", "0.0"], ["1.0", "2.0"]]


def test_svg_and_geojson_extensions_are_detected():
    assert detect_format("drawing.SVG", b"") == "svg"
    assert detect_format("map.geojson", b"") == "geojson"


def test_svg_from_option_overrides_the_extension(tmp_path):
    drawing = tmp_path / "drawing.txt"
    drawing.write_bytes(svg('<polyline points="0 0 1 2"/>'))
    result = run("convert", str(drawing), "--from", "svg", "--type", "linear", "-n", "1")
    assert csv_rows(result.stdout) == [["0.0", "0.0"], ["1.0", "2.0"]]


def test_svg_output_read_back_gives_the_sampled_curves_and_not_the_overlays(tmp_path):
    drawing, table = tmp_path / "star.svg", tmp_path / "star.csv"
    star = str(ROOT / "samples" / "star.csv")
    # drawn as the numbers are (y down): a y-up drawing reads back flipped, as drawn
    run("convert", star, "--type", "bspline", "-n", "4", "--show", "control,points", "--y-down", "-o", str(drawing))
    run("convert", star, "--type", "bspline", "-n", "4", "-o", str(table))
    back = read_curves(str(drawing))
    (sampled,) = read_curves(str(table))
    assert len(back) == 1
    np.testing.assert_array_equal(back[0].points, sampled.points)


def test_svg_output_read_back_keeps_the_curve_ids(tmp_path):
    drawing = tmp_path / "trails.svg"
    run("convert", str(ROOT / "samples" / "trails.csv"), "-o", str(drawing))
    ids = [curve.curve_id for curve in read_curves(str(drawing))]
    assert ids == [curve.curve_id for curve in read_curves(str(ROOT / "samples" / "trails.csv"))]


def test_svg_output_drawn_with_y_up_reads_back_as_drawn(tmp_path):
    # --y-up draws through matrix(1 0 0 -1 0 c): the points read back are
    # where the drawing shows them, (x, c - y)
    drawing = tmp_path / "up.svg"
    run("convert", "-", "--type", "linear", "-n", "1", "--y-up", "-o", str(drawing), stdin="0 0\n2 1\n4 5\n")
    (curve,) = read_curves(str(drawing))
    c = 0 + 5  # y0 + y1 of the points' bounds
    assert curve.points.tolist() == [[0, c - 0], [2, c - 1], [4, c - 5]]


def test_svg_sample_drawing_converts_like_the_issue_example(tmp_path):
    smooth = tmp_path / "smooth.svg"
    run("convert", str(ROOT / "samples" / "hand-drawn.svg"), "--type", "bspline", "-o", str(smooth))
    outline, stroke = read_curves(str(smooth))
    # closed outline of 10 points: 10 segments of 16 samples, plus the end (= start)
    assert len(outline.points) == 10 * 16 + 1
    np.testing.assert_array_equal(outline.points[0], outline.points[-1])
    # open stroke of 6 points, clamped: 7 segments, from its first to its last point,
    # both shifted by the layer's translate(-10, -20)
    assert len(stroke.points) == 7 * 16 + 1
    assert stroke.points[[0, -1]].tolist() == [[60, 70], [120, 80]]


# ---------------------------------------------------------------- GeoJSON


def test_geojson_bare_line_string():
    (curve,) = read_geojson('{"type": "LineString", "coordinates": [[0, 0], [1, 2], [3, 1]]}')
    assert curve.points.tolist() == [[0, 0], [1, 2], [3, 1]]
    assert curve.curve_id is None and curve.options == {}


def test_geojson_multi_line_string_gives_one_curve_per_line():
    curves = read_geojson('{"type": "MultiLineString", "coordinates": [[[0, 0], [1, 1]], [[5, 5], [6, 5], [7, 7]]]}')
    assert [curve.points.tolist() for curve in curves] == [[[0, 0], [1, 1]], [[5, 5], [6, 5], [7, 7]]]


def test_geojson_polygon_rings_are_closed_curves_without_the_repeated_position():
    curves = read_geojson(
        '{"type": "Polygon", "coordinates": ['
        '[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]],'
        '[[2, 2], [4, 2], [4, 4], [2, 2]]]}'
    )
    assert [curve.points.tolist() for curve in curves] == [
        [[0, 0], [10, 0], [10, 10], [0, 10]],
        [[2, 2], [4, 2], [4, 4]],
    ]
    assert [curve.options for curve in curves] == [{"ends": "closed"}, {"ends": "closed"}]


def test_geojson_multi_polygon_gives_every_ring():
    curves = read_geojson(
        '{"type": "MultiPolygon", "coordinates": ['
        '[[[0, 0], [1, 0], [1, 1], [0, 0]]],'
        '[[[5, 5], [6, 5], [6, 6], [5, 5]], [[5.2, 5.1], [5.8, 5.1], [5.8, 5.7], [5.2, 5.1]]]]}'
    )
    assert [len(curve.points) for curve in curves] == [3, 3, 3]
    assert curves[2].points[0].tolist() == [5.2, 5.1]


def test_geojson_three_d_coordinates_are_kept():
    (curve,) = read_geojson('{"type": "LineString", "coordinates": [[0, 0, 100], [1, 2, 150.5]]}')
    assert curve.points.tolist() == [[0, 0, 100], [1, 2, 150.5]]


def test_geojson_feature_id_is_the_curve_id():
    (curve,) = read_geojson('{"type": "Feature", "id": "trail-7", "properties": {"name": "North"},'
                            ' "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}}')
    assert curve.curve_id == "trail-7"


def test_geojson_feature_name_is_the_curve_id_without_an_id():
    (curve,) = read_geojson('{"type": "Feature", "properties": {"name": "North"},'
                            ' "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}}')
    assert curve.curve_id == "North"


def test_geojson_feature_with_several_lines_numbers_its_curves():
    curves = read_geojson('{"type": "Feature", "id": 7, "properties": null, "geometry": {"type": "MultiLineString",'
                          ' "coordinates": [[[0, 0], [1, 1]], [[2, 2], [3, 3]]]}}')
    assert [curve.curve_id for curve in curves] == ["7.0", "7.1"]


def test_geojson_feature_collection_in_order():
    curves = read_geojson(
        '{"type": "FeatureCollection", "features": ['
        '{"type": "Feature", "id": "a", "properties": {},'
        ' "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}},'
        '{"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": [[2, 2], [3, 3]]}}]}'
    )
    assert [curve.curve_id for curve in curves] == ["a", None]
    assert curves[1].points.tolist() == [[2, 2], [3, 3]]


def test_geojson_geometry_collection_members_are_read():
    curves = read_geojson('{"type": "GeometryCollection", "geometries": ['
                          '{"type": "LineString", "coordinates": [[0, 0], [1, 1]]},'
                          '{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}]}')
    assert [curve.options for curve in curves] == [{}, {"ends": "closed"}]


def test_geojson_points_are_skipped_with_a_warning():
    warnings = []
    curves = read_geojson(
        '{"type": "FeatureCollection", "features": ['
        '{"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [0, 0]}},'
        '{"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": [[2, 2], [3, 3]]}}]}',
        warnings.append,
    )
    assert len(curves) == 1
    assert warnings == ["map.geojson: features[0].geometry: a Point is not a curve, skipped"]


def test_geojson_with_only_points_is_a_data_error():
    with pytest.raises(DataError, match="no LineString, MultiLineString, Polygon or MultiPolygon geometry"):
        read_geojson('{"type": "MultiPoint", "coordinates": [[0, 0], [1, 1]]}')


def test_geojson_feature_without_geometry_is_skipped_with_a_warning():
    warnings = []
    curves = read_geojson(
        '{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": null},'
        '{"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": [[2, 2], [3, 3]]}}]}',
        warnings.append,
    )
    assert len(curves) == 1 and warnings == ["map.geojson: features[0]: no geometry, skipped"]


def test_geojson_bad_coordinates_name_the_feature_and_position():
    where = r"features\[0\]\.geometry\.coordinates\[1\]\[1\]"
    with pytest.raises(DataError, match=rf"map.geojson: {where}: expected a number"):
        read_geojson('{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},'
                     ' "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, "north"]]}}]}')


def test_geojson_from_option_refuses_other_json():
    with pytest.raises(DataError, match="expected a GeoJSON object"):
        read_geojson('{"points": [[0, 0], [1, 1]]}')


def test_geojson_in_a_json_file_is_recognised(tmp_path):
    track = tmp_path / "track.json"
    track.write_text('{"type": "LineString", "coordinates": [[0, 0], [1, 2]]}')
    result = run("convert", str(track), "--type", "linear", "-n", "1")
    assert csv_rows(result.stdout) == [["0.0", "0.0"], ["1.0", "2.0"]]


def test_geojson_is_sniffed_on_stdin():
    result = run("convert", "-", "--type", "linear", "-n", "1",
                 stdin='{"coordinates": [[0, 0], [1, 2]], "type": "LineString"}')
    assert csv_rows(result.stdout) == [["0.0", "0.0"], ["1.0", "2.0"]]


def test_geojson_explicit_ends_overrides_the_closed_ring(tmp_path):
    area = tmp_path / "area.geojson"
    area.write_text('{"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 3], [0, 0]]]}')
    closed = run("convert", str(area), "--type", "linear", "-n", "1")
    opened = run("convert", str(area), "--type", "linear", "-n", "1", "--ends", "clamped")
    assert len(csv_rows(closed.stdout)) == 4 and len(csv_rows(opened.stdout)) == 3


def test_geojson_polygon_as_closed_cardinal_passes_through_every_vertex(tmp_path):
    # a closed interpolating curve: every ring vertex is a sample at u = 0
    area = tmp_path / "area.geojson"
    area.write_text('{"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]]}')
    out = tmp_path / "out.json"
    run("convert", str(area), "-n", "4", "-o", str(out))
    (curve,) = read_curves(str(out))
    np.testing.assert_array_equal(curve.points[::4], [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]])
    assert not math.isclose(curve.points[2][1], 0.0)  # a curve, not the polygon's edge


@pytest.mark.parametrize("document", [
    '{"type": []}',
    '{"type": {"a": 1}}',
    '{"type": "Feature", "geometry": {"type": [1]}}',
    '{"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": {"type": {"a": 1}}}]}',
])
@pytest.mark.parametrize("fmt", ["json", "geojson"])
def test_a_type_that_is_not_a_string_is_a_data_error_not_a_crash(document, fmt):
    from click.testing import CliRunner

    from spline_cli.cli import cli

    result = CliRunner().invoke(cli, ["convert", "--from", fmt], input=document)
    assert result.exit_code == 1, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("spline-cli: error: <stdin>")
