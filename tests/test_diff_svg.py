"""``spline-cli diff`` of SVG drawings compares what is drawn (issue 12, item 2;
docs/reference.md section 12): the curves' points in the root's user space
after every ancestor's transform, a path's Bezier control points as a
polyline's samples, and, as a separate kind of difference that
``--ignore-attributes`` leaves out, the drawing attributes.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from lxml import etree

from spline_cli.cli.app import cli

POINTS = "0 0\n1 2\n3 1\n4 4\n6 0\n"
SVG = "http://www.w3.org/2000/svg"


def run(*args: object, code: int, stdin: str | None = None):
    result = CliRunner().invoke(cli, [str(arg) for arg in args], input=stdin, catch_exceptions=False,
                                prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result


def converted(tmp_path: Path, name: str, *options: str, points: str = POINTS) -> Path:
    """A genuine spline-cli drawing of ``points``."""
    target = tmp_path / f"{name}.svg"
    run("convert", "-n", "4", *options, "-o", target, stdin=points, code=0)
    return target


def drawing(tmp_path: Path, name: str, body: str, root: str = 'viewBox="0 0 10 10"') -> Path:
    """A hand-written SVG document."""
    path = tmp_path / f"{name}.svg"
    path.write_text(f'<svg xmlns="{SVG}" {root}>{body}</svg>')
    return path


def listed_values(report: str) -> list[tuple[int, str, float, float]]:
    """(row, column, expected, actual) of every listed differing value."""
    pattern = r"row (\d+), column (\w+): expected (\S+), actual (\S+) \("
    return [(int(row), column, float(expected), float(actual))
            for row, column, expected, actual in re.findall(pattern, report)]


# ---------------------------------------------------------------- the curves, whatever the style


@pytest.mark.parametrize("show", [(), ("--show", "control"), ("--show", "control,points,joints,tangents,curvature")])
def test_identical_path_style_drawings_are_equal(tmp_path, show):
    expected = converted(tmp_path, "expected", "--svg-style", "path", *show)
    actual = converted(tmp_path, "actual", "--svg-style", "path", *show)
    result = run("diff", expected, actual, code=0)
    assert result.stdout == ""


def test_path_style_drawings_of_different_curves_differ_in_their_values(tmp_path):
    # the case: with --show control the control polygons are the same, the curves are not
    cardinal = converted(tmp_path, "cardinal", "--svg-style", "path", "--show", "control")
    bspline = converted(tmp_path, "bspline", "--svg-style", "path", "--show", "control", "-t", "bspline")
    out = run("diff", cardinal, bspline, "--ignore-attributes", code=1).stdout
    differing = int(re.search(r"(\d+) of \d+ compared values differ", out).group(1))
    assert differing > 0
    assert "drawn differently" not in out  # both a moveto and cubic Beziers; the B-spline has two more
    assert "row count: expected 13 rows, actual 19 rows (comparing the first 13)" in out


def test_a_path_compares_its_bezier_control_points(tmp_path):
    expected = drawing(tmp_path, "expected", '<path class="curve" d="M0,0 C1,2 3,2 4,0"/>')
    actual = drawing(tmp_path, "actual", '<path class="curve" d="M0,0 C1,2 3,2.5 4,0"/>')
    out = run("diff", expected, actual, code=1).stdout
    assert listed_values(out) == [(2, "y", 2.0, 2.5)]
    assert "1 of 8 compared values differ" in out


def test_a_path_against_a_polyline_of_the_same_curve_is_drawn_differently(tmp_path):
    path = converted(tmp_path, "path", "--svg-style", "path")
    polyline = converted(tmp_path, "polyline")
    out = run("diff", path, polyline, "--ignore-attributes", code=1).stdout
    assert ("drawn differently from row 1 (C against L): expected a <path> of 1 moveto and 4 cubic Beziers,"
            " actual a <polyline> of 17 points (comparing the first 1 row)") in out


def test_a_polyline_equals_a_path_of_the_same_line_tos(tmp_path):
    polyline = drawing(tmp_path, "polyline", '<polyline class="curve" points="0,0 1,2 3,1"/>')
    path = drawing(tmp_path, "path", '<path class="curve" d="M0,0 L1,2 L3,1"/>')
    run("diff", polyline, path, code=0)


@pytest.mark.parametrize(("shorthand", "explicit"), [
    ("M0,0 h1 v1 z", "M0,0 L1,0 L1,1 Z"),
    ("M0,0 1,1 2,0", "M0,0 L1,1 L2,0"),
    ("m1,1 l1,0 c0,1 1,1 1,0 v-2", "M1,1 L2,1 C2,2 3,2 3,1 L3,-1"),
    ("M0 0C1 1 2 1 3 0S5-1 6 0", "M0,0 C1,1 2,1 3,0 C4,-1 5,-1 6,0"),  # S reflects the last control point
    ("M0,0 S1,1 2,0", "M0,0 C0,0 1,1 2,0"),  # S after no cubic: its first control is the current point
    ("M0,0 Q1,1 2,0 T4,0", "M0,0 Q1,1 2,0 Q3,-1 4,0"),
    ("M0,0 L1,0 Z m1,1 l1,0", "M0,0 L1,0 Z M1,1 L2,1"),  # after Z, relative to the closed subpath's start
])
def test_path_data_is_compared_as_it_is_drawn(tmp_path, shorthand, explicit):
    # the SVG 1.1 path grammar (section 8.3): implicit line-tos, H V as line-tos, S T reflections, relative forms
    left = drawing(tmp_path, "left", f'<path class="curve" d="{shorthand}"/>')
    right = drawing(tmp_path, "right", f'<path class="curve" d="{explicit}"/>')
    run("diff", left, right, code=0)


def test_a_polygon_is_drawn_closed(tmp_path):
    polygon = drawing(tmp_path, "polygon", '<polygon class="curve" points="0,0 1,0 1,1"/>')
    run("diff", polygon, drawing(tmp_path, "path", '<path class="curve" d="M0,0 H1 V1 Z"/>'), code=0)
    out = run("diff", polygon, drawing(tmp_path, "open", '<polyline class="curve" points="0,0 1,0 1,1"/>'),
              code=1).stdout
    assert "row count: expected 4 rows, actual 3 rows" in out


# ---------------------------------------------------------------- transforms


def test_y_up_and_y_down_drawings_of_the_same_curve_differ(tmp_path):
    up = converted(tmp_path, "up", "--y-up")
    text = up.read_text()
    flip = re.compile(r' transform="matrix\(1 0 0 -1 0 ([^")]+)\)"')
    assert len(flip.findall(text)) == 1
    down = tmp_path / "down.svg"
    down.write_text(flip.sub("", text))
    out = run("diff", down, up, "--ignore-attributes", code=1).stdout
    # independently: the drawn y of the y-up file is c - y for each point of its polyline
    offset = float(flip.search(text).group(1))
    curve = etree.parse(str(up)).find(f".//{{{SVG}}}polyline[@class='curve']")
    ys = [float(pair.split(",")[1]) for pair in curve.get("points").split()]
    listed = listed_values(out)
    assert listed
    for row, column, expected, actual in listed:
        assert column == "y" and expected == ys[row] and actual == offset - ys[row]


def test_the_transforms_of_every_ancestor_are_applied(tmp_path):
    nested = drawing(tmp_path, "nested", '<g transform="translate(1,2)"><g transform="scale(2) translate(0.5)">'
                     '<g><polyline class="curve" transform="matrix(1 0 0 1 0 1)" points="0,0 1,1"/></g></g></g>')
    # translate(1,2) scale(2) translate(0.5,0) translate(0,1): (x, y) -> (2x + 2, 2y + 4)
    flat = drawing(tmp_path, "flat", '<polyline class="curve" points="2,4 4,6"/>')
    run("diff", nested, flat, code=0)
    moved = drawing(tmp_path, "moved", '<polyline class="curve" points="2,4 4,6.5"/>')
    out = run("diff", nested, moved, code=1).stdout
    assert listed_values(out) == [(1, "y", 6.0, 6.5)]


def test_a_rotation_is_applied_as_the_svg_specification_defines_it(tmp_path):
    rotated = drawing(tmp_path, "rotated", '<g transform="rotate(30 1 1)"><path class="curve" d="M2,1 L1,3"/></g>')
    angle = math.radians(30)

    def turned(x: float, y: float) -> str:  # about (1, 1): translate, rotate, translate back
        dx, dy = x - 1, y - 1
        cos, sin = math.cos(angle), math.sin(angle)
        return f"{1 + dx * cos - dy * sin!r},{1 + dx * sin + dy * cos!r}"

    by_hand = drawing(tmp_path, "by-hand", f'<polyline class="curve" points="{turned(2, 1)} {turned(1, 3)}"/>')
    run("diff", rotated, by_hand, "--atol", "1e-15", code=0)


def test_shapes_in_overlay_groups_and_definitions_are_not_the_curves(tmp_path):
    # without class="curve" every drawn shape is a curve, except spline-cli's overlays and what is not drawn
    body = ('<defs><polyline points="{defs}"/></defs><g class="control-polygon"><polyline points="{overlay}"/></g>'
            '<polyline points="0,0 1,1"/>')
    left = drawing(tmp_path, "left", body.format(defs="5,5 6,6", overlay="0,0 2,2"))
    right = drawing(tmp_path, "right", body.format(defs="7,7 8,8", overlay="0,0 3,3"))
    run("diff", left, right, code=0)


# ---------------------------------------------------------------- drawing attributes


@pytest.mark.parametrize(("options", "message"), [
    (("--stroke", "#000000"), "attribute: curve 0: stroke: expected '#1f77b4', actual '#000000'"),
    (("--stroke-width", "0.5"), "attribute: curve 0: stroke-width: expected "),
    (("--width", "400"), "attribute: width: expected '800px', actual '400px'"),
    (("--background", "#ffffff"), "attribute: background: expected none, actual '#ffffff'"),
    (("--show", "points,joints"), "attribute: overlays: expected none, actual 'control-points joints'"),
])
def test_drawing_attributes_are_a_difference_of_their_own_and_can_be_ignored(tmp_path, options, message):
    expected = converted(tmp_path, "expected")
    actual = converted(tmp_path, "actual", *options)
    out = run("diff", expected, actual, code=1).stdout
    assert message in out
    assert re.search(r"; 0 of \d+ compared values differ \(rtol 0, atol 0\); \d+ drawing attributes? differs?$", out,
                     re.MULTILINE)
    assert run("diff", expected, actual, "--ignore-attributes", code=0).stdout == ""


def test_attribute_differences_come_after_shape_and_before_value_differences(tmp_path):
    expected = converted(tmp_path, "expected")
    actual = converted(tmp_path, "actual", "--stroke", "#000000", points=POINTS + "7 7\n")
    lines = run("diff", expected, actual, code=1).stdout.splitlines()
    kinds = ["rows" if "row count" in line else "attribute" if "attribute:" in line else "value"
             for line in lines[1:-1] if not line.startswith("  ...")]
    assert kinds == sorted(kinds, key=["rows", "attribute", "value"].index) and {"rows", "attribute"} <= set(kinds)


def test_numeric_attributes_agree_within_the_tolerance(tmp_path):
    expected = drawing(tmp_path, "expected", '<polyline class="curve" stroke-width="0.01" points="0,0 1,1"/>',
                       root='viewBox="0 0 1 1"')
    actual = drawing(tmp_path, "actual", '<polyline class="curve" stroke-width="0.0100000001" points="0,0 1,1"/>',
                     root='viewBox="0 0 1.0000000001 1"')
    out = run("diff", expected, actual, code=1).stdout
    assert "attribute: viewBox: expected '0 0 1 1', actual '0 0 1.0000000001 1'" in out
    assert "attribute: curve 0: stroke-width: expected '0.01', actual '0.0100000001'" in out
    run("diff", expected, actual, "--rtol", "1e-7", code=0)


def test_attributes_are_inherited_from_the_groups(tmp_path):
    grouped = drawing(tmp_path, "grouped", '<g stroke="red"><polyline class="curve" points="0,0 1,1"/></g>')
    own = drawing(tmp_path, "own", '<polyline class="curve" stroke="red" points="0,0 1,1"/>')
    run("diff", grouped, own, code=0)
    blue = drawing(tmp_path, "blue", '<g stroke="red"><polyline class="curve" stroke="blue" points="0,0 1,1"/></g>')
    assert "attribute: curve 0: stroke: expected 'red', actual 'blue'" in run("diff", grouped, blue, code=1).stdout


def test_titles_label_the_curves(tmp_path):
    body = '<polyline class="curve" points="0,0 1,1"><title>{}</title></polyline>'
    out = run("diff", drawing(tmp_path, "left", body.format("left")), drawing(tmp_path, "right", body.format("right")),
              code=1).stdout
    assert "curve 0 ('left'): id: expected 'left', actual 'right'" in out


def test_points_are_read_to_the_last_bit_however_they_are_spelled(tmp_path):
    # the same doubles written as spline-cli writes them and in the SVG grammar's tightest
    # spelling ("0.5-1.25": two numbers), which only the SVG reader's own grammar reads
    values = (np.random.default_rng(11).normal(size=400) * 10.0 ** np.arange(-200, 200)).tolist()

    def plain(numbers: list[float]) -> str:
        return " ".join(f"{x!r},{y!r}" for x, y in zip(numbers[::2], numbers[1::2], strict=True))

    tight = "".join(("" if repr(value).startswith("-") else " ") + repr(value) for value in values).strip()
    left = drawing(tmp_path, "left", f'<polyline class="curve" points="{plain(values)}"/>')
    right = drawing(tmp_path, "right", f'<polyline class="curve" points="{tight}"/>')
    run("diff", left, right, code=0)
    nudged = list(values)
    nudged[123] = math.nextafter(nudged[123], math.inf)
    moved = drawing(tmp_path, "moved", f'<polyline class="curve" points="{plain(nudged)}"/>')
    assert listed_values(run("diff", right, moved, code=1).stdout) == [(61, "y", values[123], nudged[123])]
