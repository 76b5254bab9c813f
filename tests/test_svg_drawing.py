"""SVG drawings beyond the polyline (issue 6; the curvature comb of issue 7):
exact Bézier paths, overlays, styling.  The expected values come from the
mathematics (de Casteljau's construction, the lecture's tangents, scipy's
B-spline derivatives), never from our own SVG output."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from click.testing import CliRunner
from lxml import etree

from spline_cli.cli.app import cli
from spline_cli.writers.colors import parse_color

SVG = "{http://www.w3.org/2000/svg}"
WAVE = "x,y\n0,0\n1,2\n2,0.5\n3,2.5\n4,1\n5,2\n"
WAVE_POINTS = np.array([[0, 0], [1, 2], [2, 0.5], [3, 2.5], [4, 1], [5, 2]], dtype=float)


def run(*args: str, stdin: str | None = None, code: int = 0):
    result = CliRunner().invoke(cli, ["convert", *args], input=stdin, catch_exceptions=False)
    assert result.exit_code == code, result.output
    return result


def svg_of(*args: str, stdin: str = WAVE):
    return etree.fromstring(run("--to", "svg", *args, stdin=stdin).stdout_bytes)


def csv_samples(*args: str, stdin: str = WAVE) -> np.ndarray:
    text = run("--to", "csv", *args, stdin=stdin).stdout
    return np.array([[float(value) for value in line.split(",")] for line in text.splitlines()[1:]])


def numbers(text: str) -> np.ndarray:
    return np.array([float(value) for value in re.findall(r"[-+0-9.eE]+", text)])


def bezier_segments(d: str) -> np.ndarray:
    """(segments, 4, 2) control points of an ``M x,y C ...`` path."""
    assert re.fullmatch(r"M[^A-Za-z]+C[^A-Za-z]+", d.replace("e-", "").replace("e+", "")), d[:80]
    start, rest = d[1:].split("C")
    current = numbers(start)
    triples = numbers(rest).reshape(-1, 3, 2)
    segments = []
    for triple in triples:
        segments.append(np.vstack([current, triple]))
        current = triple[2]
    return np.array(segments)


def de_casteljau(control: np.ndarray, u: float) -> np.ndarray:
    """A point of a Bézier curve by repeated linear interpolation."""
    level = np.array(control, dtype=float)
    while len(level) > 1:
        level = (1.0 - u) * level[:-1] + u * level[1:]
    return level[0]


def curve_elements(root):
    """The curves' layer (inside the y-up flip group, where there is one)."""
    return root.find(f".//{SVG}g[@class='curves']")


def group(root, name: str):
    found = root.findall(f".//{SVG}g[@class='{name}']")
    assert len(found) == 1, name
    return found[0]


# ---------------------------------------------------------------- --svg-style path


CASES = [
    ("cardinal", "clamped"), ("cardinal", "closed"), ("cardinal", "open"), ("catmull-rom", "clamped"),
    ("catmull-rom", "closed"), ("bspline", "clamped"), ("bspline", "double"), ("bspline", "closed"),
    ("linear", "clamped"), ("linear", "closed"),
]


@pytest.mark.parametrize(("kind", "ends"), CASES)
def test_path_bezier_control_points_reproduce_the_sampled_curve(kind, ends):
    samples = csv_samples("-t", kind, "-e", ends, "-n", "8")
    path = curve_elements(svg_of("-t", kind, "-e", ends, "-n", "8", "--svg-style", "path")).find(f"{SVG}path")
    segments = bezier_segments(path.get("d"))
    assert len(segments) * 8 + 1 == len(samples)
    drawn = [de_casteljau(segment, i / 8) for segment in segments for i in range(8)]
    drawn.append(de_casteljau(segments[-1], 1.0))
    assert np.max(np.abs(np.array(drawn) - samples)) < 1e-9


def test_path_of_hermite_has_the_input_tangents_as_three_times_the_handles():
    text = "x,y,dx,dy\n0,0,3,0\n1,1,0,3\n2,0,3,-3\n"
    segments = bezier_segments(curve_elements(svg_of("-t", "hermite", "--svg-style", "path", stdin=text))
                               .find(f"{SVG}path").get("d"))
    tangents = np.array([[3, 0], [0, 3], [3, -3]], dtype=float)
    # the Hermite-Bézier relation: P1 = p_k + D_k / 3, P2 = p_{k+1} - D_{k+1} / 3
    assert np.allclose(3 * (segments[:, 1] - segments[:, 0]), tangents[:-1], atol=1e-12)
    assert np.allclose(3 * (segments[:, 3] - segments[:, 2]), tangents[1:], atol=1e-12)


def test_path_style_writes_one_path_per_curve_and_no_polyline():
    root = svg_of("--svg-style", "path", stdin=WAVE + "\n10,0\n11,1\n12,0\n")
    layer = curve_elements(root)
    assert len(layer.findall(f"{SVG}path")) == 2
    assert layer.findall(f"{SVG}polyline") == []
    assert [path.get("class") for path in layer] == ["curve", "curve"]


def test_path_style_keeps_the_view_box_of_the_polyline():
    assert svg_of("--svg-style", "path").get("viewBox") == svg_of().get("viewBox")


def test_path_style_is_far_smaller_than_the_polyline():
    many = "".join(f"{i * 0.37},{np.sin(i)}\n" for i in range(40))
    path = run("--to", "svg", "--svg-style", "path", stdin=many).stdout_bytes
    polyline = run("--to", "svg", stdin=many).stdout_bytes
    assert len(path) < len(polyline) / 4  # 3 points a segment instead of 16


def test_path_style_does_not_depend_on_the_chunk_size():
    many = "".join(f"{i},{(i * 7919) % 13}\n" for i in range(40))
    outputs = {run("--to", "svg", "--svg-style", "path", "--chunk-segments", size, stdin=many).stdout_bytes
               for size in ("1", "7", "4096")}
    assert len(outputs) == 1


def test_path_style_of_a_polynomial_falls_back_to_the_polyline():
    plain = run("--to", "svg", "-t", "polynomial", stdin=WAVE).stdout_bytes
    assert run("--to", "svg", "-t", "polynomial", "--svg-style", "path", stdin=WAVE).stdout_bytes == plain


def test_path_style_of_a_3d_curve_is_the_bezier_of_its_projection():
    helix = "".join(f"{np.cos(i / 2)},{i / 2},{np.sin(i / 2)}\n" for i in range(8))
    samples = csv_samples("-n", "4", stdin=helix)
    segments = bezier_segments(curve_elements(svg_of("-n", "4", "--svg-style", "path", stdin=helix))
                               .find(f"{SVG}path").get("d"))
    drawn = [de_casteljau(segment, i / 4) for segment in segments for i in range(4)]
    assert np.max(np.abs(np.array(drawn) - samples[:-1, :2])) < 1e-9


def test_unknown_svg_style_is_a_usage_error():
    run("--to", "svg", "--svg-style", "spline", stdin=WAVE, code=2)


# ---------------------------------------------------------------- overlays


def test_show_joints_marks_every_segment_boundary():
    samples = csv_samples("-n", "8")
    squares = group(svg_of("--show", "joints", "-n", "8"), "joints").findall(f"{SVG}rect")
    centres = np.array([[float(s.get("x")) + float(s.get("width")) / 2, float(s.get("y")) + float(s.get("height")) / 2]
                        for s in squares])
    assert np.allclose(centres, samples[::8], atol=1e-12)


def test_show_joints_of_a_closed_curve_marks_the_closing_joint_once():
    squares = group(svg_of("--show", "joints", "-e", "closed"), "joints").findall(f"{SVG}rect")
    assert len(squares) == len(WAVE_POINTS)


def test_show_tangents_of_hermite_draws_the_input_tangents():
    text = "x,y,dx,dy\n0,0,1,0\n1,1,0,2\n2,0,1,-1\n"
    lines = group(svg_of("-t", "hermite", "--show", "tangents", stdin=text), "tangents").findall(f"{SVG}line")
    starts = np.array([[float(line.get("x1")), float(line.get("y1"))] for line in lines])
    vectors = np.array([[float(line.get("x2")), float(line.get("y2"))] for line in lines]) - starts
    assert np.allclose(starts, [[0, 0], [1, 1], [2, 0]])
    assert np.allclose(vectors, [[1, 0], [0, 2], [1, -1]])


def test_show_tangents_of_cardinal_draws_s_times_the_neighbours_difference():
    # tension 0.5: s = (1 - t) / 2 = 0.25; clamped doubles the end points (docs/reference.md section 2, 3)
    lines = group(svg_of("--tension", "0.5", "--show", "tangents"), "tangents").findall(f"{SVG}line")
    vectors = np.array([[float(line.get("x2")) - float(line.get("x1")), float(line.get("y2")) - float(line.get("y1"))]
                        for line in lines])
    padded = np.vstack([WAVE_POINTS[:1], WAVE_POINTS, WAVE_POINTS[-1:]])
    assert np.allclose(vectors, 0.25 * (padded[2:] - padded[:-2]), atol=1e-12)


def test_show_tangents_draws_arrowheads_from_a_marker():
    root = svg_of("--show", "tangents")
    marker = root.find(f"{SVG}defs/{SVG}marker")
    assert marker is not None and marker.get("orient") == "auto"
    lines = group(root, "tangents").findall(f"{SVG}line")
    assert lines and {line.get("marker-end") for line in lines} == {f"url(#{marker.get('id')})"}


def test_show_tangents_keeps_the_arrow_tips_in_the_view():
    text = "x,y,dx,dy\n0,0,0,10\n1,0,0,10\n"
    x, y, width, height = numbers(svg_of("-t", "hermite", "--show", "tangents", stdin=text).get("viewBox"))
    assert y <= 0 and y + height >= 10


def test_every_overlay_has_its_own_group_with_a_class():
    root = svg_of("--show", "control,points,tangents,joints,curvature")
    for name in ("control-polygon", "control-points", "tangents", "joints", "curvature"):
        assert len(group(root, name))


def test_no_overlay_without_show():
    root = svg_of()
    # (the flip group of y up has no class)
    assert [element.get("class") for element in root.iter(f"{SVG}g") if element.get("class")] == ["curves"]


# ---------------------------------------------------------------- curvature comb


def comb(root) -> tuple[np.ndarray, np.ndarray]:
    """Bases and tips of the teeth: (samples, 2) each."""
    teeth = numbers(group(root, "curvature").find(f"{SVG}polyline[@class='comb-teeth']").get("points"))
    rows = teeth.reshape(-1, 3, 2)
    assert np.array_equal(rows[:, 0], rows[:, 2])
    return rows[:, 0], rows[:, 1]


def test_curvature_comb_teeth_follow_scipy_curvature_of_the_bspline():
    from scipy.interpolate import BSpline

    n = 8
    bases, tips = comb(svg_of("-t", "bspline", "-n", str(n), "--show", "curvature"))
    # the clamped uniform B-spline: end points tripled, knots 0, 1, 2, ... (docs/reference.md section 3)
    control = np.vstack([WAVE_POINTS[:1]] * 2 + [WAVE_POINTS] + [WAVE_POINTS[-1:]] * 2)
    spline = BSpline(np.arange(len(control) + 4, dtype=float), control, 3)
    segments = len(control) - 3
    t = np.concatenate([3 + k + np.arange(n + 1) / n for k in range(segments)])  # N+1 teeth a segment
    first, second = spline.derivative(1)(t), spline.derivative(2)(t)
    speed = np.hypot(first[:, 0], first[:, 1])
    # the tripled end points stop the curve (speed 0) at both ends, on straight pieces: curvature 0 there
    kappa = (first[:, 0] * second[:, 1] - first[:, 1] * second[:, 0]) / np.where(speed > 0, speed, 1.0) ** 3
    assert np.allclose(bases, spline(t), atol=1e-12)
    lengths = np.hypot(*(tips - bases).T)
    drawn = np.vstack([WAVE_POINTS, spline(np.linspace(3, 3 + segments, 400))])
    extent = max(np.ptp(drawn[:, 0]), np.ptp(drawn[:, 1]))
    assert np.allclose(lengths, 0.15 * extent * np.abs(kappa) / np.max(np.abs(kappa)), rtol=1e-9, atol=1e-12)
    # on the convex side: away from the centre of curvature (against the left normal where kappa > 0)
    normal = np.stack([-first[:, 1], first[:, 0]], axis=1)
    side = np.sum((tips - bases) * normal, axis=1)
    assert np.all(side * kappa <= 1e-12)


def test_curvature_comb_is_continuous_at_bspline_joints():
    n = 8
    bases, tips = comb(svg_of("-t", "bspline", "-n", str(n), "--show", "curvature"))
    ends, starts = np.arange(n, len(bases) - 1, n + 1), np.arange(n + 1, len(bases), n + 1)
    assert np.allclose(bases[ends], bases[starts], atol=1e-12)
    assert np.allclose(tips[ends], tips[starts], atol=1e-9)


def test_curvature_comb_jumps_at_cardinal_joints():
    n = 8
    irregular = "0,0\n1,2\n2.5,0.5\n3,3\n4.5,1\n6,2.2\n"
    bases, tips = comb(svg_of("-t", "cardinal", "-n", str(n), "--show", "curvature", stdin=irregular))
    ends, starts = np.arange(n, len(bases) - 1, n + 1), np.arange(n + 1, len(bases), n + 1)
    assert np.allclose(bases[ends], bases[starts], atol=1e-12)
    jumps = np.hypot(*(tips[ends] - tips[starts]).T)
    assert np.all(jumps > 1e-3)


def test_curvature_comb_of_straight_segments_has_zero_teeth():
    bases, tips = comb(svg_of("-t", "linear", "--show", "curvature"))
    assert np.array_equal(bases, tips)


def test_curvature_comb_tips_are_joined_by_a_polyline():
    root = svg_of("-t", "bspline", "--show", "curvature")
    _, tips = comb(root)
    joined = numbers(group(root, "curvature").find(f"{SVG}polyline[@class='comb-tips']").get("points"))
    assert np.array_equal(joined.reshape(-1, 2), tips)


# ---------------------------------------------------------------- styling


def test_stroke_colours_every_curve():
    root = svg_of("--stroke", "SteelBlue", stdin=WAVE + "\n7,7\n8,8\n")
    assert [element.get("stroke") for element in curve_elements(root)] == ["steelblue", "steelblue"]


def test_curves_have_distinct_colours_by_default():
    root = svg_of(stdin=WAVE + "\n7,7\n8,8\n")
    colours = [element.get("stroke") for element in curve_elements(root)]
    assert len(set(colours)) == 2


def test_stroke_width_is_in_user_units():
    root = svg_of("--stroke-width", "0.25", "--svg-style", "path")
    assert curve_elements(root).find(f"{SVG}path").get("stroke-width") == "0.25"


@pytest.mark.parametrize("colour", ['red" onload="alert(1)', "url(#x)", "#12345", "rgb(300,0,0)", "rgb(1,2%,3)",
                                    "blu", "", "red;fill:blue"])
def test_stroke_that_is_no_colour_is_a_usage_error(colour):
    result = run("--to", "svg", "--stroke", colour, stdin=WAVE, code=2)
    assert "not a colour" in result.output


@pytest.mark.parametrize(("given", "canonical"), [("#ABC", "#abc"), ("#00ff7F", "#00ff7f"), ("Red", "red"),
                                                  ("rgb( 10, 20 ,30 )", "rgb(10,20,30)"),
                                                  ("rgb(10%,0%,100%)", "rgb(10%,0%,100%)")])
def test_colours_are_written_in_a_canonical_spelling(given, canonical):
    assert parse_color(given) == canonical


def test_background_fills_the_view_box_under_everything():
    root = svg_of("--background", "#fff")
    first = root[1] if root[0].tag == f"{SVG}defs" else root[0]
    assert first.tag == f"{SVG}rect" and first.get("fill") == "#fff"
    box = [first.get(name) for name in ("x", "y", "width", "height")]
    assert " ".join(box) == root.get("viewBox")


def test_width_and_height_give_that_pixel_size_and_the_view_its_aspect_ratio():
    root = svg_of("--width", "300", "--height", "100")
    assert (root.get("width"), root.get("height")) == ("300px", "100px")
    x, y, width, height = numbers(root.get("viewBox"))
    assert width / height == pytest.approx(3.0, rel=1e-12)
    plain = numbers(svg_of().get("viewBox"))
    # widened about the centre: the drawing's own view is still inside
    assert x <= plain[0] and x + width >= plain[0] + plain[2] - 1e-12
    assert y <= plain[1] + 1e-12 and y + height >= plain[1] + plain[3] - 1e-12
    assert (x + width / 2, y + height / 2) == pytest.approx((plain[0] + plain[2] / 2, plain[1] + plain[3] / 2))


def test_width_alone_keeps_the_aspect_ratio():
    root = svg_of("--width", "500")
    x, y, width, height = numbers(root.get("viewBox"))
    assert root.get("width") == "500px"
    assert int(root.get("height").removesuffix("px")) == round(500 * height / width)
    assert root.get("viewBox") == svg_of().get("viewBox")


def test_width_and_height_with_y_up_still_map_the_view_onto_itself():
    root = svg_of("--width", "300", "--height", "300", "--y-up")
    x, y, width, height = numbers(root.get("viewBox"))
    flip = numbers(root.find(f"{SVG}g").get("transform"))
    assert flip[-1] == pytest.approx(2 * y + height)


def test_every_curve_has_a_title_with_its_id_escaped():
    document = json.dumps({"curves": [{"id": 'a<b & "c"', "points": [[0, 0], [1, 1]]},
                                      {"id": "second", "points": [[0, 1], [1, 0]]}]})
    root = svg_of("--from", "json", "--svg-style", "path", stdin=document)
    titles = [element.find(f"{SVG}title").text for element in curve_elements(root)]
    assert titles == ['a<b & "c"', "second"]


# ---------------------------------------------------------------- the gallery (make gallery)


def test_gallery_draws_every_curve_type_under_every_end_policy_and_the_tensions(tmp_path):
    import importlib.util
    from pathlib import Path

    from spline_cli.common.names import END_POLICIES
    from spline_cli.common.registry import CURVE_TYPES

    script = Path(__file__).resolve().parent.parent / "docs" / "make_gallery.py"
    spec = importlib.util.spec_from_file_location("make_gallery", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    root = etree.fromstring(module.gallery().encode())
    cells = root.findall(f"{SVG}svg")
    refused = [words for words in (element.text for element in root.iter(f"{SVG}text")) if words.startswith("(no ")]
    assert len(cells) + len(refused) == len(CURVE_TYPES) * len(END_POLICIES) + len(module.TENSIONS)
    assert "(no closed polynomial)" in refused
    assert all(cell.find(".//*[@class='curve']") is not None for cell in cells)
