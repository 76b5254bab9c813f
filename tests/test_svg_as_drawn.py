"""SVG in, as a browser draws it (issue 11, and the SVG items of issue 12).

Expected points are worked out by hand from the SVG 1.1 / SVG 2
definitions (transforms 7.4-7.5, viewBox and preserveAspectRatio 7.7-7.8,
<use> 5.6, <symbol> 5.5, basic shapes 9, path data 8.3 and F.6), or
composed independently here with numpy from the matrices those sections
define; never taken from our own output.  Pixel-level agreement with a real
renderer is tests/test_svg_rendered.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from spline_cli.cli.app import cli
from spline_cli.common.errors import DataError, printable
from spline_cli.readers.files import parse_bytes
from spline_cli.readers.safexml import parse_xml
from spline_cli.readers.svgdrawing import element_transform
from spline_cli.readers.svgtransform import transform_matrix

SVG = "http://www.w3.org/2000/svg"
XLINK = "http://www.w3.org/1999/xlink"


def document(body: str, attributes: str = "") -> bytes:
    return f'<svg xmlns="{SVG}" xmlns:xlink="{XLINK}" {attributes}>{body}</svg>'.encode()


def read(body: str, attributes: str = "", warnings: list | None = None):
    return parse_bytes(document(body, attributes), "drawing.svg", "svg",
                       warn=(warnings.append if warnings is not None else (lambda message: None)))


def points(body: str, attributes: str = "") -> list:
    return [curve.points.tolist() for curve in read(body, attributes)]


def run(*args: str, stdin: bytes | None = None, code: int = 0):
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.stderr
    return result


# ---------------------------------------------------------------- <line> and <rect>


def test_line_is_an_open_two_point_curve():
    (curve,) = read('<line id="edge" x1="1" y1="2" x2="5" y2="-3"/>')
    assert curve.points.tolist() == [[1, 2], [5, -3]]
    assert curve.curve_id == "edge" and curve.options == {}


def test_line_coordinates_default_to_zero_and_take_units_and_percentages():
    # 96 px per inch (CSS Values 3, 6.2): 1in = 96, 1mm = 96 / 25.4; 10% of a 200-wide viewBox = 20, 50% of 40 = 20
    (curve,) = read('<line x2="1in" y2="10mm"/>')
    assert curve.points[1, 0] == 96 and curve.points[1, 1] == pytest.approx(10 * 96 / 25.4, rel=1e-15)
    assert points('<line x1="10%" y1="50%" x2="3" y2="4"/>', 'viewBox="0 0 200 40"') == [[[20, 20], [3, 4]]]


def test_rect_is_its_four_corners_as_a_closed_curve_clockwise_from_the_top_left():
    (curve,) = read('<rect x="1" y="2" width="3" height="4"/>')
    assert curve.points.tolist() == [[1, 2], [4, 2], [4, 6], [1, 6]]
    assert curve.options == {"ends": "closed"}


def test_rect_percentages_refer_to_the_viewport():
    # viewBox 200 x 100: x 10% = 20, y 20% = 20, width 50% = 100, height 10% = 10
    assert points('<rect x="10%" y="20%" width="50%" height="10%"/>', 'viewBox="0 0 200 100"') == [
        [[20, 20], [120, 20], [120, 30], [20, 30]]]


def test_rounded_rect_is_read_through_its_corners_and_said_so():
    warnings: list[str] = []
    curves = read('<rect width="4" height="2" rx="1"/><rect y="5" width="4" height="2" ry="0.5"/>'
                  '<rect y="9" width="4" height="2" rx="0" ry="1"/>', warnings=warnings)
    assert [curve.points.tolist()[2] for curve in curves] == [[4, 2], [4, 7], [4, 11]]
    # rx alone rounds both ways, as does ry alone; a zero radius is a square corner (SVG 1.1, 9.2)
    assert warnings == ["drawing.svg: read 2 rounded rects through the corners (their arcs have no control points)"]


@pytest.mark.parametrize("size", ['width="0" height="3"', 'width="3" height="-1"', 'height="3"'])
def test_rect_without_area_draws_nothing_and_is_skipped_with_a_warning(size):
    warnings: list[str] = []
    curves = read(f'<rect id="r" {size}/><line x2="1"/>', warnings=warnings)
    assert len(curves) == 1
    assert warnings == ['drawing.svg: <rect id="r">: a zero or negative width or height: a browser draws nothing,'
                        " skipped"]


def test_coordinates_that_add_up_beyond_double_precision_name_the_element():
    with pytest.raises(DataError, match=r"<rect id=\"r\">: its coordinates add up beyond the range of double"):
        read('<rect id="r" x="1e308" width="1e308" height="1"/>')
    with pytest.raises(DataError, match=r"<path> number 1: its coordinates add up beyond"):
        read('<path d="M 1e308 0 l 1e308 0"/>')


def test_numbers_are_ascii_digits_only():
    # float() would read the Arabic-Indic digit three as 3: the SVG grammar's digits are 0-9
    with pytest.raises(DataError, match="points: not a number at character 5"):
        read('<polyline points="1 2 \u0663 4"/>')
    with pytest.raises(DataError, match="d: unexpected"):
        read('<path d="M 0 0 L \u0663 4"/>')


def test_length_in_a_font_unit_is_a_data_error():
    with pytest.raises(DataError, match=r"<line> number 1: x2: unit 'em' is not supported"):
        read('<line x2="2em"/>')


# ---------------------------------------------------------------- path segments without control points


def test_a_curve_between_straight_runs_splits_them_and_the_way_back_joins_the_first():
    # Z draws the straight line (0,10)->(0,0), which continues into the first run
    (curve,) = read('<path d="M 0 0 L 10 0 C 12 5 8 8 10 10 L 0 10 Z"/>')
    assert curve.points.tolist() == [[10, 10], [0, 10], [0, 0], [10, 0]]
    assert curve.options == {}  # not a closed loop any more: the curve is missing from it


def test_arc_flags_need_no_separators():
    # a1 1 0 0110 10: radii 1 1, rotation 0, flags 0 and 1, end (+10, +10)
    warnings: list[str] = []
    curves = read('<path d="M 0 0 h 1 a1 1 0 0110 10 h 1"/>', warnings=warnings)
    assert [curve.points.tolist() for curve in curves] == [[[0, 0], [1, 0]], [[11, 10], [12, 10]]]
    assert warnings == ["drawing.svg: skipped 1 curved path segment (no control points)"]


def test_an_arc_with_a_zero_radius_is_a_straight_line():
    # SVG 1.1, F.6.2: rx = 0 or ry = 0 means a straight line to the end point
    assert points('<path d="M 0 0 A 0 5 0 0 1 4 3 a 2 0 0 1 1 1 1"/>') == [[[0, 0], [4, 3], [5, 4]]]


def test_an_arc_to_its_own_start_draws_nothing():
    assert points('<path d="M 0 0 L 5 0 A 3 3 0 0 1 5 0 L 5 5"/>') == [[[0, 0], [5, 0], [5, 5]]]


def test_a_cubic_or_quadratic_with_its_control_points_on_the_chord_is_a_straight_line():
    # Inkscape writes straight segments as "c 7.16364,0 14.32728,0 21.49093,0" (tests/drawings/inkscape-kinematics.svg)
    assert points('<path d="m 151.12975,908.65994 c 7.16364,0 14.32728,0 21.49093,0"/>') == [
        [[151.12975, 908.65994], [151.12975 + 21.49093, 908.65994]]]
    assert points('<path d="M 0 0 Q 1 1 2 2 L 2 0"/>') == [[[0, 0], [2, 2], [2, 0]]]
    warnings: list[str] = []
    # a control point beyond the end, or off the line, makes it a curve
    read('<path d="M 0 0 C 1 0 3 0 2 0 L 5 5"/><path d="M 0 0 Q 1 1e-9 2 0"/>', warnings=warnings)
    assert warnings == ["drawing.svg: skipped 2 curved path segments (no control points)"]


def test_circles_ellipses_and_curves_are_one_warning_line_and_change_no_exit_status():
    data = document('<circle r="1"/><circle r="2"/><circle r="3"/><ellipse rx="1" ry="2"/>'
                    '<path d="M 0 0 L 1 0 q 1 1 2 0 t 2 0 s 1 1 2 0"/><polyline points="0 0 1 1"/>')
    result = run("convert", "-", "--from", "svg", "-n", "1", stdin=data)
    assert result.stderr == ("spline-cli: warning: <stdin>: skipped 3 circles, 1 ellipse, 3 curved path segments"
                             " (no control points)\n")
    quiet = run("convert", "-", "--from", "svg", "-n", "1", "-q", stdin=data)
    assert quiet.stderr == "" and quiet.stdout == result.stdout


def test_shapes_inside_defs_are_not_counted_unless_drawn():
    warnings: list[str] = []
    read('<defs><circle id="c" r="1"/><circle r="2"/></defs><use href="#c"/><use href="#c"/><line x2="1"/>',
         warnings=warnings)
    assert warnings == ["drawing.svg: skipped 2 circles (no control points)"]


# ---------------------------------------------------------------- closing points


@pytest.mark.parametrize("body", [
    '<polygon points="0,0 4,0 4,3 0,0 0,0"/>',
    '<path d="M 0 0 L 4 0 L 4 3 L 0 0 L 0 0 z"/>',
    '<path d="M 0 0 L 4 0 L 4 3 L 0 0 Z"/>',
    '<path d="m 0 0 4 0 0 3 -4 -3 0 0 0 0 z"/>',
])
def test_every_repeat_of_the_closing_point_is_dropped(body):
    (curve,) = read(body)
    assert curve.points.tolist() == [[0, 0], [4, 0], [4, 3]]
    assert curve.options == {"ends": "closed"}


def test_a_closed_curve_has_no_zero_length_segment():
    # linear, one sample per segment: the loop's corners and the start again, nothing doubled
    result = run("convert", "-", "--from", "svg", "--type", "linear", "-n", "1",
                 stdin=document('<path d="M 0 0 L 4 0 L 4 3 L 0 0 L 0 0 z"/>'))
    assert result.stdout.splitlines()[1:] == ["0.0,0.0", "4.0,0.0", "4.0,3.0", "0.0,0.0"]


def test_geojson_rings_drop_every_repeat_of_their_closing_position():
    text = b'{"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 3], [0, 0], [0, 0]]]}'
    (curve,) = parse_bytes(text, "area.geojson", "geojson")
    assert curve.points.tolist() == [[0, 0], [4, 0], [4, 3]]


@pytest.mark.parametrize("body", ['<polygon points="0,0 5,0"/>', '<path d="M 0 0 L 5 0 Z"/>',
                                  '<path d="M 0 0 L 5 0 L 0 0 Z"/>'])
def test_a_closed_outline_of_two_points_is_read_open(body):
    # the way back retraces the only segment: a closed curve needs 3 points
    (curve,) = read(body)
    assert curve.points.tolist() == [[0, 0], [5, 0]] and curve.options == {}


def test_repeated_points_inside_a_curve_are_the_data_and_are_kept():
    # a doubled B-spline control point is a sharper corner
    assert points('<polyline points="0,0 1,1 1,1 2,0"/>') == [[[0, 0], [1, 1], [1, 1], [2, 0]]]


def test_an_outline_of_one_point_is_skipped_with_a_warning():
    warnings: list[str] = []
    read('<path id="dot" d="M 5 5 L 5 5 Z"/><line x2="1"/>', warnings=warnings)
    assert warnings == ['drawing.svg: <path id="dot">: fewer than 2 distinct points, skipped']


# ---------------------------------------------------------------- transforms


@pytest.mark.parametrize("angle, expected", [
    (90, [[0, 1], [-2, 0]]), (180, [[-1, 0], [0, -2]]), (270, [[0, -1], [2, 0]]), (-90, [[0, -1], [2, 0]]),
    (450, [[0, 1], [-2, 0]]), (-270, [[0, 1], [-2, 0]]), (3690, [[0, 1], [-2, 0]]), (0, [[1, 0], [0, 2]]),
])
def test_rotations_by_quarter_turns_are_exact(angle, expected):
    (curve,) = read(f'<polyline transform="rotate({angle})" points="1 0 0 2"/>')
    assert curve.points.tolist() == expected  # exactly: no 6.1e-17 for 0


def test_rotation_about_a_point_by_a_quarter_turn_is_exact():
    # rotate(90, 10, 10): (20, 10) -> (10, 20), (10, 10) stays
    assert points('<polyline transform="rotate(90, 10, 10)" points="20 10 10 10"/>') == [[[10, 20], [10, 10]]]


def test_other_rotations_are_the_rotation_matrix():
    (curve,) = read('<polyline transform="rotate(30)" points="1 0 0 1"/>')
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    np.testing.assert_allclose(curve.points, [[c, s], [-s, c]], rtol=0, atol=2e-16)


def test_skews_by_45_degrees_are_exact_and_a_right_angle_is_refused():
    assert points('<polyline transform="skewX(45)" points="0 2 1 0"/>') == [[[2, 2], [1, 0]]]
    assert points('<polyline transform="skewY(-135)" points="2 0 0 1"/>') == [[[2, 2], [0, 1]]]
    with pytest.raises(DataError, match=r"skewX\(90\) skews by a right angle"):
        read('<polyline transform="skewX(90)" points="0 2 1 0"/>')


def test_transform_matrix_is_the_product_of_the_listed_functions():
    # the SVG 1.1, 7.4 matrices, multiplied left to right here with numpy
    def matrix(a, b, c, d, e, f):
        return np.array([[a, c, e], [b, d, f], [0, 0, 1]], dtype=float)

    angle, skew = math.radians(30), math.tan(math.radians(10))
    expected = (matrix(1, 0, 0, 1, 5, 6) @ matrix(math.cos(angle), math.sin(angle), -math.sin(angle),
                                                 math.cos(angle), 0, 0)
                @ matrix(2, 0, 0, 3, 0, 0) @ matrix(1, 0, skew, 1, 0, 0) @ matrix(1, 2, 3, 4, 5, 6))[:2]
    got = transform_matrix("translate(5 6) rotate(30) scale(2 3) skewX(10) matrix(1 2 3 4 5 6)")
    np.testing.assert_allclose(got, expected, rtol=1e-14)
    assert transform_matrix("").tolist() == [[1, 0, 0], [0, 1, 0]]
    with pytest.raises(DataError, match="unknown function 'spin'"):
        transform_matrix("spin(3)")


def test_element_transform_is_the_whole_chain_to_the_outermost_user_space():
    data = document('<g transform="translate(10 0)"><svg x="5" y="5" width="20" height="10" viewBox="0 0 2 1">'
                    '<polyline id="p" transform="scale(3)" points="0 0"/></svg></g>')
    root, _ = parse_xml(data)
    target = next(element for element in root.iter() if element.get("id") == "p")
    # translate(10 0) . translate(5 5) . viewBox 2x1 into 20x10 (scale 10) . scale(3)
    assert element_transform(root, target).tolist() == [[30, 0, 15], [0, 30, 5]]


# ---------------------------------------------------------------- the outermost <svg>


def test_outermost_viewbox_scaling_is_not_applied():
    # the points are in the outermost user space, the viewBox's coordinates
    assert points('<polyline points="1 2 3 4"/>', 'width="1000" height="500" viewBox="0 0 10 5"') == [
        [[1, 2], [3, 4]]]


def test_outermost_transform_turns_the_picture_about_its_centre():
    # a browser rotates the 100 x 60 picture about (50, 30): (60, 30) -> (50, 40), the centre stays
    assert points('<polyline points="50 30 60 30 50 20"/>', 'width="100" height="60" transform="rotate(90)"') == [
        [[50, 30], [50, 40], [60, 30]]]


def test_outermost_transform_applies_to_the_picture_after_the_viewbox():
    # viewBox 10 x 5 shown 100 x 50 (10 px per unit): translate(10 0) moves the picture 10 px = 1 unit
    assert points('<polyline points="2 2 3 3"/>', 'width="100" height="50" viewBox="0 0 10 5" transform="translate(10)"'
                  ) == [[[3, 2], [4, 3]]]
    # scale(2) about the picture's centre (50, 25) px = (5, 2.5) units: (6, 2.5) -> (7, 2.5)
    assert points('<polyline points="6 2.5 5 2.5"/>', 'width="100" height="50" viewBox="0 0 10 5" transform="scale(2)"'
                  ) == [[[7, 2.5], [5, 2.5]]]


def test_outermost_transform_without_a_size_moves_but_cannot_turn():
    assert points('<polyline points="1 1 2 2"/>', 'transform="translate(3 4)"') == [[[4, 5], [5, 6]]]
    with pytest.raises(DataError, match="about its centre, and this picture has no size"):
        read('<polyline points="1 1 2 2"/>', 'transform="rotate(10)"')


# ---------------------------------------------------------------- nested <svg>


@pytest.mark.parametrize("aspect, expected", [
    # viewBox 10 x 10 in a 40 x 20 viewport at (100, 200): meet scales by 2, slice by 4
    ("", [[100 + 10 + 2, 200 + 2], [100 + 10 + 20, 200 + 20]]),               # xMidYMid meet: 10 spare in x each side
    ("xMinYMin meet", [[100 + 2, 200 + 2], [100 + 20, 200 + 20]]),
    ("xMaxYMax meet", [[100 + 20 + 2, 200 + 2], [100 + 20 + 20, 200 + 20]]),
    ("xMidYMid slice", [[100 + 4, 200 - 10 + 4], [100 + 40, 200 - 10 + 40]]),  # 40 x 40: 10 over at top and bottom
    ("xMinYMax slice", [[100 + 4, 200 - 20 + 4], [100 + 40, 200 - 20 + 40]]),
    ("none", [[100 + 4, 200 + 2], [100 + 40, 200 + 20]]),                     # 4 across, 2 down
])
def test_nested_svg_fits_its_viewbox_into_its_viewport(aspect, expected):
    attribute = f'preserveAspectRatio="{aspect}"' if aspect else ""
    assert points(f'<svg x="100" y="200" width="40" height="20" viewBox="0 0 10 10" {attribute}>'
                  '<polyline points="1 1 10 10"/></svg>') == [expected]


def test_nested_svg_viewbox_origin_and_own_transform():
    # translate(1000) then x, y, then viewBox (5 5 10 10) into 20 x 20: p -> 1000 + 3 + 2 (p - 5)
    assert points('<svg transform="translate(1000)" x="3" y="4" width="20" height="20" viewBox="5 5 10 10">'
                  '<polyline points="5 5 7 6"/></svg>') == [[[1003, 4], [1007, 6]]]


def test_nested_svg_without_viewbox_only_moves_its_content():
    assert points('<svg x="7" y="8"><polyline points="1 1 2 2"/></svg>') == [[[8, 9], [9, 10]]]


def test_nested_svg_of_zero_size_draws_nothing():
    warnings: list[str] = []
    curves = read('<svg id="v" width="0" height="5"><polyline points="1 1 2 2"/></svg><line x2="1"/>',
                  warnings=warnings)
    assert len(curves) == 1
    assert warnings == ['drawing.svg: <svg id="v">: a zero width or height: a browser draws nothing inside, skipped']


def test_nested_viewbox_in_a_viewport_of_unknown_size_is_a_data_error():
    with pytest.raises(DataError, match="100% of an outer viewport whose size is not given"):
        read('<svg viewBox="0 0 1 1"><polyline points="0 0 1 1"/></svg>')


# ---------------------------------------------------------------- <use> and <symbol>


def test_use_draws_its_reference_moved_by_x_and_y_after_its_own_transform():
    # scale(2) . translate(10, 20) . the polyline's own translate(1, 0): (1, 1) -> 2 (1 + 1 + 10, 1 + 20)
    curves = read('<defs><polyline id="p" transform="translate(1 0)" points="1 1 2 2"/></defs>'
                  '<use id="u" href="#p" x="10" y="20" transform="scale(2)"/>')
    assert [curve.points.tolist() for curve in curves] == [[[24, 42], [26, 44]]]
    assert curves[0].curve_id == "u"


def test_use_href_wins_over_xlink_href():
    assert points('<defs><line id="a" x2="1"/><line id="b" x2="2"/></defs><use xlink:href="#a" href="#b"/>'
                  '<use xlink:href="#a"/>') == [[[0, 0], [2, 0]], [[0, 0], [1, 0]]]


def test_use_of_a_symbol_fits_its_viewbox_into_the_use_size():
    # viewBox 10 x 10 into 40 x 20 at (100, 200): scale 2, centred (10 spare each side)
    assert points('<symbol id="s" viewBox="0 0 10 10"><polyline points="1 1 10 10"/></symbol>'
                  '<use href="#s" x="100" y="200" width="40" height="20"/>') == [[[112, 202], [130, 220]]]


def test_use_of_a_symbol_without_a_size_fills_the_viewport():
    # 100% of the outermost viewBox, 20 x 40: viewBox 10 x 10 scaled by 2, centred vertically (10 spare)
    assert points('<symbol id="s" viewBox="0 0 10 10"><polyline points="0 0 10 10"/></symbol><use href="#s"/>',
                  'viewBox="0 0 20 40"') == [[[0, 10], [20, 30]]]


def test_use_of_a_nested_svg_takes_the_use_width_and_height():
    # the svg's own 10 x 10 becomes the use's 40 x 40: viewBox 1 x 1 scaled by 40, at the svg's (5, 5) and the use's x
    assert points('<defs><svg id="v" x="5" y="5" width="10" height="10" viewBox="0 0 1 1">'
                  '<polyline points="0 0 1 1"/></svg></defs><use href="#v" x="100" width="40" height="40"/>') == [
        [[105, 5], [145, 45]]]


def test_content_of_defs_and_symbol_is_drawn_only_through_use():
    assert points('<defs><line x2="9"/></defs><symbol><line x2="8"/></symbol><line x2="1"/>') == [[[0, 0], [1, 0]]]


def test_curves_drawn_through_use_are_named_after_it():
    curves = read('<defs><g id="g"><line id="a" x2="1"/><line x2="2"/></g><line id="b" x2="3"/>'
                  '<use id="w" href="#b"/></defs>'
                  '<use id="u" href="#g"/><use id="v" href="#b"/><use href="#b"/><use id="x" href="#w"/>')
    # a use of a use stands for it: x, not x/w
    assert [curve.curve_id for curve in curves] == ["u/a", "u", "v", "b", "x"]


def test_a_long_chain_of_uses_is_drawn_once_in_linear_time():
    # each use refers to the one before and moves it by 1: 3,000 levels, one line drawn 3,000 to the right
    chain = "".join(f'<use id="u{level}" href="#u{level - 1}" x="1"/>' for level in range(1, 3001))
    (curve,) = read(f'<defs><line id="u0" x2="1"/>{chain}</defs><use id="top" href="#u3000"/>')
    assert curve.points.tolist() == [[3000, 0], [3001, 0]] and curve.curve_id == "top"


@pytest.mark.parametrize("body, skipped", [
    ('<use id="u1" href="#u1"/>', ["u1"]),
    ('<g id="g1"><line x2="1"/><use id="u1" href="#g1"/></g>', ["u1"]),
    ('<g id="g1"><use id="u1" href="#u2"/></g><use id="u2" href="#g1"/><line x2="1"/>', ["u1", "u2"]),
    # the inner use is a child of a use, which draws its reference, not its children: only u1 is drawn
    ('<use id="u1" href="#u2"><use id="u2" href="#u1"/></use><line x2="1"/>', ["u1"]),
])
def test_use_in_a_reference_cycle_draws_nothing_and_is_reported_once(body, skipped):
    warnings: list[str] = []
    curves = read(body + '<line x2="5"/>', warnings=warnings)
    assert curves[-1].points.tolist() == [[0, 0], [5, 0]]
    assert all("<use" not in str(curve.curve_id) for curve in curves)
    assert sorted(warnings) == sorted(
        f'drawing.svg: <use id="{name}">: its reference \'#{target}\' leads back to itself: a browser draws nothing'
        " for it, skipped" for name, target in
        [(name, body.split(f'id="{name}" href="#')[1].split('"')[0]) for name in skipped])


def test_a_use_of_a_use_outside_the_cycle_is_drawn():
    # u0 refers into the cycle-free part: g2 holds a line and a use of g2's sibling, no way back
    assert points('<defs><g id="g2"><line x2="1"/></g></defs><use id="u0" href="#g2" x="3"/>') == [[[3, 0], [4, 0]]]


@pytest.mark.parametrize("href, problem", [
    ("#nowhere", "no element has the id 'nowhere': nothing to draw, skipped"),
    ("other.svg#a", "href 'other.svg#a' is not in this document (nothing is fetched): skipped"),
    ("", "no href: nothing to draw, skipped"),
])
def test_use_of_nothing_here_is_skipped_with_a_warning(href, problem):
    warnings: list[str] = []
    read(f'<use id="u" href="{href}"/><line x2="1"/>', warnings=warnings)
    assert warnings == [f'drawing.svg: <use id="u">: {problem}']


def test_use_of_use_of_use_multiplying_the_drawing_is_refused():
    # ten levels of ten uses: 10^10 lines from a file of 2 KB
    levels = ['<line id="l0" x2="1"/>'] + [
        f'<g id="l{level}">' + "".join(f'<use href="#l{level - 1}"/>' for _ in range(10)) + "</g>"
        for level in range(1, 11)]
    with pytest.raises(DataError, match="would repeat its content into more than 2,000,000 elements and points plus 8"):
        read("<defs>" + "".join(levels) + '</defs><use href="#l10"/>')


# ---------------------------------------------------------------- what a browser does not draw


def test_display_none_hides_an_element_and_its_content_and_is_said():
    warnings: list[str] = []
    curves = read('<g display="none"><line x2="1"/><line x2="2"/></g><g style="fill:red; display : none">'
                  '<line x2="3"/></g><line style="display:inline" x2="4"/><line display="none" x2="5"/>',
                  warnings=warnings)
    assert [curve.points.tolist() for curve in curves] == [[[0, 0], [4, 0]]]
    assert warnings == ["drawing.svg: skipped 3 elements hidden by display: none"]


def test_a_hidden_outermost_svg_draws_nothing():
    warnings: list[str] = []
    with pytest.raises(DataError, match="no <polyline>"):
        read('<line x2="1"/>', 'display="none"', warnings=warnings)
    assert warnings == ["drawing.svg: skipped 1 element hidden by display: none"]


def test_switch_draws_its_first_child_that_passes_its_conditions():
    assert points('<switch><line requiredExtensions="http://ns.adobe.com/AdobeIllustrator/10.0/" x2="1"/>'
                  '<line systemLanguage="fr, de" x2="2"/><bogus/><line systemLanguage="en-GB" x2="3"/>'
                  '<line x2="4"/></switch>') == [[[0, 0], [3, 0]]]


def test_content_of_text_images_and_other_namespaces_is_not_read():
    assert points('<text><tspan>a</tspan></text><foreignObject><line x2="2"/></foreignObject>'
                  '<x:layer xmlns:x="urn:x"><line x2="3"/></x:layer><line x2="1"/>') == [[[0, 0], [1, 0]]]


def test_our_own_drawing_reads_back_as_its_curves_without_any_overlay(tmp_path):
    drawing = tmp_path / "all.svg"
    run("convert", "-", "--type", "bspline", "-n", "4", "--background", "white", "--y-down",
        "--show", "control,points,tangents,joints,curvature", "-o", str(drawing), stdin=b"0 0\n1 2\n3 1\n4 3\n")
    table = run("convert", "-", "--type", "bspline", "-n", "4", stdin=b"0 0\n1 2\n3 1\n4 3\n")
    (curve,) = parse_bytes(drawing.read_bytes(), "all.svg", "svg")
    expected = [[float(value) for value in row.split(",")] for row in table.stdout.splitlines()[1:]]
    assert curve.points.tolist() == expected


# ---------------------------------------------------------------- depth (issue 12)


def test_thirty_thousand_nested_groups_are_read_each_transform_applied():
    depth = 30_000  # thirty times Python's recursion limit
    data = document('<g transform="translate(1 0)">' * depth + '<polyline points="0 0 1 1"/>' + "</g>" * depth)
    (curve,) = parse_bytes(data, "deep.svg", "svg")
    assert curve.points.tolist() == [[depth, 0], [depth + 1, 1]]


def test_deeply_nested_geometry_collections_are_read_as_deep_as_json_goes():
    def nested(depth: int) -> bytes:
        return (b'{"type": "GeometryCollection", "geometries": [' * depth
                + b'{"type": "LineString", "coordinates": [[0, 0], [1, 1]]}' + b"]}" * depth)

    (curve,) = parse_bytes(nested(450), "deep.geojson", "geojson")
    assert curve.points.tolist() == [[0, 0], [1, 1]]
    with pytest.raises(DataError, match="JSON is nested too deeply"):
        parse_bytes(nested(5000), "deep.geojson", "geojson")


# ---------------------------------------------------------------- echoed text (issue 12)


def test_an_id_cannot_forge_a_second_error_line():
    data = document('<polyline id="a&#10;spline-cli: error: forged" points="0 0 1"/>')
    result = run("convert", "-", "--from", "svg", stdin=data, code=1)
    assert result.stderr.count("\n") == 1
    assert result.stderr.startswith('spline-cli: error: <stdin>:1: <polyline id="a\\nspline-cli: error: forged">')


def test_a_warning_cannot_carry_control_codes(tmp_path):
    # XML cannot hold ESC, but a file name can; an id can hold a C1 control, a line break and a bidi override
    drawing = tmp_path / "\x1b[31mred.svg"
    drawing.write_bytes(document('<polyline id="a&#x85;b&#10;c&#x202e;" points=""/><line x2="1"/>'))
    result = run("convert", str(drawing))
    shown = str(drawing).replace("\x1b", "\\x1b")
    assert result.stderr == f'spline-cli: warning: {shown}: <polyline id="a\\x85b\\nc\\u202e">: no points, skipped\n'


def test_a_file_name_with_a_newline_stays_on_one_line(tmp_path):
    bad = tmp_path / "two\nlines.svg"
    bad.write_bytes(document('<polyline points="0 0 1"/>'))
    result = run("convert", str(bad), code=1)
    assert result.stderr.count("\n") == 1 and "two\\nlines.svg:1:" in result.stderr


@pytest.mark.parametrize("text, shown", [
    ("plain text, ünïcödé, 日本", "plain text, ünïcödé, 日本"),
    ("a\nb\rc\td", "a\\nb\\rc\\td"),
    ("\x1b[2J\x07\x7f\x85", "\\x1b[2J\\x07\\x7f\\x85"),
    ("\u202eevil\u2066\u2028", "\\u202eevil\\u2066\\u2028"),
    ("name\udcff.svg", "name\\xff.svg"),  # a byte that is not UTF-8, as the shell spells it (issue 12)
    ("\ud800\udc41", "\\ud800\\udc41"),  # surrogates no byte escapes to
])
def test_printable_writes_unsafe_characters_as_escapes(text, shown):
    assert printable(text) == shown
    assert printable(shown) == shown  # nothing more to escape: a second pass changes nothing
    assert str(DataError(text, source=text)) == f"{shown}: {shown}"


# ---------------------------------------------------------------- Illustrator's entities

ILLUSTRATOR_HEADER = b"""<?xml version="1.0" encoding="utf-8"?>
<!-- Generator: Adobe Illustrator 16.0.0, SVG Export Plug-In . SVG Version: 6.00 Build 0)  -->
<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd" [
\t<!ENTITY ns_extend "http://ns.adobe.com/Extensibility/1.0/">
\t<!ENTITY ns_ai "http://ns.adobe.com/AdobeIllustrator/10.0/">
\t<!ENTITY ns_graphs "http://ns.adobe.com/Graphs/1.0/">
\t<!ENTITY ns_svg "http://www.w3.org/2000/svg">
\t<!ENTITY ns_xlink "http://www.w3.org/1999/xlink">
]>
<svg version="1.1" xmlns:x="&ns_extend;" xmlns:i="&ns_ai;" xmlns:graph="&ns_graphs;" xmlns="&ns_svg;"
\t xmlns:xlink="&ns_xlink;" x="0px" y="0px" width="20px" height="10px" viewBox="0 0 20 10">
"""


def test_illustrator_plain_text_entities_are_read_and_lines_still_count():
    (curve,) = parse_bytes(ILLUSTRATOR_HEADER + b'<polygon points="1,1 5,1 3,4"/>\n</svg>\n', "ai.svg", "svg")
    assert curve.points.tolist() == [[1, 1], [5, 1], [3, 4]]
    with pytest.raises(DataError) as caught:
        parse_bytes(ILLUSTRATOR_HEADER + b'<polygon points="1,1 5"/>\n</svg>\n', "ai.svg", "svg")
    assert str(caught.value).startswith("ai.svg:12: <polygon> number 1: points: an odd count")


@pytest.mark.parametrize("subset", [
    b'<!ENTITY a "x"><!ENTITY b "&a;&a;">',                 # one refers to another
    b'<!ENTITY a SYSTEM "file:///etc/passwd">',              # a file
    b'<!ENTITY % p "x">',                                    # a parameter entity
    b'<!ENTITY a "x"><!ATTLIST svg a CDATA #IMPLIED>',       # anything else in the subset
])
def test_other_entity_declarations_are_still_refused(subset):
    data = b"<!DOCTYPE svg [" + subset + b"]>" + document('<line x2="1"/>')
    with pytest.raises(DataError, match="XML entity declarations are not allowed"):
        parse_bytes(data, "x.svg", "svg")


def test_plain_entities_that_would_more_than_double_the_document_are_refused():
    # 4,000 references of 3 bytes to a 1,000-byte value: 4 MB from 16 KB
    data = (b'<!DOCTYPE svg [<!ENTITY a "' + b"x" * 1000 + b'">]>'
            + document('<title>' + "&a;" * 4000 + '</title><line x2="1"/>'))
    with pytest.raises(DataError, match="XML entity declarations are not allowed"):
        parse_bytes(data, "x.svg", "svg")
