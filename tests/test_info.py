"""``spline-cli info``: what a curve really is (issue 5).

The continuity verdicts are the lecture's claims (cardinal, Catmull-Rom and
Hermite C1, B-spline C2, linear C0) measured on the built pieces with
derivatives taken with respect to the global parameter t; arc lengths are
checked against independent values (a polygon's exact length, a closed form,
scipy's adaptive quadrature of the same pieces).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.integrate import quad
from scipy.spatial import ConvexHull, Delaunay

from spline_cli.analysis import info as inspect
from spline_cli.cli.app import cli
from spline_cli.curves.hermite import hermite_segments
from spline_cli.curves.plan import CurveSpec, build
from spline_cli.model.control import ControlCurve

# Generic points: no three consecutive ones collinear, uneven spacing.
from spline_cli.model.cubic import PiecewiseCubic
from spline_cli.model.curve import ArcLength

ZIGZAG = [(0.0, 0.0), (1.0, 2.0), (3.0, 1.0), (4.0, 4.0), (6.0, 0.5), (7.0, 3.0), (9.5, 2.0)]
ENDS = ("open", "double", "clamped", "closed")


def run(*args: str, stdin: str | None = None, code: int = 0):
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result


def csv_text(points, tangents=None) -> str:
    if tangents is None:
        return "x,y\n" + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in points)
    rows = (f"{float(x)!r},{float(y)!r},{float(dx)!r},{float(dy)!r}\n"
            for (x, y), (dx, dy) in zip(points, tangents, strict=True))
    return "x,y,dx,dy\n" + "".join(rows)


def info(tmp_path: Path, text: str, *options: str, name: str = "pts.csv") -> list[dict]:
    """The curves of ``info --json`` on ``text``."""
    path = tmp_path / name
    path.write_text(text)
    return json.loads(run("info", str(path), "--json", *options).stdout)["curves"]


def orders(report: dict) -> list[int]:
    return [joint["order"] for joint in report["continuity"]["joints"]]


def zigzag_tangents() -> list[tuple[float, float]]:
    # Deliberately different magnitudes from point to point.
    return [(1.0, 0.0), (0.5, 3.0), (4.0, -1.0), (0.2, 0.2), (3.0, -6.0), (1.0, 1.0), (2.5, 0.0)]


# ---------------------------------------------------------------- continuity: the lecture's claims


@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("tension", ("0", "0.5", "-1"))
def test_cardinal_is_c1_but_not_c2_at_every_joint(tmp_path, ends, tension):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "cardinal", "--ends", ends, "--tension", tension)
    assert report["continuity"]["lowest"] == 1
    assert all(order == 1 for order in orders(report))
    assert report["continuity"]["g1_everywhere"]


@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("alpha", ("0", "0.5", "1"))
def test_catmull_rom_is_c1_in_its_knot_parameter_at_every_joint(tmp_path, ends, alpha):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "catmull-rom", "--ends", ends, "--alpha", alpha)
    assert all(order == 1 for order in orders(report))


@pytest.mark.parametrize("ends", ("clamped", "closed"))
def test_hermite_is_c1_at_every_joint(tmp_path, ends):
    (report,) = info(tmp_path, csv_text(ZIGZAG, zigzag_tangents()), "--type", "hermite", "--ends", ends)
    assert all(order == 1 for order in orders(report))
    assert report["continuity"]["g1_everywhere"]


@pytest.mark.parametrize("ends", ENDS)
def test_bspline_is_c2_at_every_joint(tmp_path, ends):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "bspline", "--ends", ends)
    assert report["continuity"]["lowest"] == 2
    assert all(order == 2 for order in orders(report))


@pytest.mark.parametrize("ends", ("clamped", "closed"))
def test_linear_is_c0_and_not_g1_at_corners(tmp_path, ends):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "linear", "--ends", ends)
    joints = report["continuity"]["joints"]
    assert all(joint["order"] == 0 and not joint["g1"] for joint in joints)


@pytest.mark.parametrize(("curve_type", "order"), (("natural", 2), ("monotone", 1)))
def test_natural_is_c2_and_monotone_c1_at_every_joint(tmp_path, curve_type, order):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", curve_type)
    assert all(found == order for found in orders(report))


def test_polynomial_is_c2_the_highest_order_measured(tmp_path):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "polynomial")
    assert all(order == 2 for order in orders(report))


def test_collinear_linear_segments_of_unequal_length_are_g1_but_not_c1(tmp_path):
    # P'(t) is (1, 0) before the joint and (2, 0) after it: mismatched magnitudes.
    (report,) = info(tmp_path, csv_text([(0, 0), (1, 0), (3, 0), (3, 2)]), "--type", "linear")
    first, second = report["continuity"]["joints"]
    assert (first["order"], first["g1"]) == (0, True)
    assert first["jumps"]["first"] == pytest.approx(1.0)
    assert (second["order"], second["g1"]) == (0, False)


def test_hermite_with_mismatched_tangent_magnitudes_at_a_joint_is_g1_not_c1():
    """The lecture's per-segment Hermite geometry [p_k, p_k+1, D_k, D_k+1]
    lets the two segments at a joint carry different tangents.  spline-cli's
    hermite input has one tangent per point, shared by both segments (always
    C1), so the curve is built here from per-segment tangents: the end
    tangent of segment 0 is (1, 1), the start tangent of segment 1 is (2, 2)."""
    starts, finishes = np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([[1.0, 1.0], [2.0, 0.0]])
    start_tangents, end_tangents = np.array([[1.0, 0.0], [2.0, 2.0]]), np.array([[1.0, 1.0], [1.0, 0.0]])
    curve = PiecewiseCubic(hermite_segments(starts, finishes, start_tangents, end_tangents),
                           np.arange(3.0), np.array([2.0, 0.0]))
    (joint,) = inspect.continuity(curve)
    assert (joint.order, joint.g1, joint.verdict) == (0, True, "C0 G1")
    assert joint.jumps[1] == pytest.approx(math.sqrt(2.0))
    # Tangents in different directions are neither C1 nor G1.
    start_tangents[1] = [2.0, 1.0]
    curve.coeffs = hermite_segments(starts, finishes, start_tangents, end_tangents)
    (joint,) = inspect.continuity(curve)
    assert (joint.order, joint.g1, joint.verdict) == (0, False, "C0")


def test_hermite_input_stays_c1_whatever_the_tangent_magnitudes(tmp_path):
    tangents = [(1e-3, 0.0), (50.0, 50.0), (0.01, -0.02), (9.0, 1.0), (1.0, 1.0), (1e3, 0.0), (1.0, 0.0)]
    (report,) = info(tmp_path, csv_text(ZIGZAG, tangents), "--type", "hermite")
    assert all(order == 1 for order in orders(report))


def test_a_c1_joint_with_a_zero_tangent_is_not_g1(tmp_path):
    # Tension 1 makes every tangent zero: straight pieces meeting at corners.
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--tension", "1")
    joints = report["continuity"]["joints"]
    assert all(joint["order"] >= 1 and not joint["g1"] for joint in joints)


def test_continuity_is_measured_with_respect_to_the_global_parameter():
    """Chordal Catmull-Rom is C1 in t (the knots), not in the local u: at
    joint 2 the chords on either side are sqrt(5) and sqrt(10) long."""
    curve = build(ControlCurve(np.array(ZIGZAG)), CurveSpec("catmull-rom", "clamped", alpha=1.0))
    assert all(joint.order == 1 for joint in inspect.continuity(curve))
    left = curve.evaluate(np.array([1]), np.array([1.0]), 1)
    right = curve.evaluate(np.array([2]), np.array([0.0]), 1)
    assert np.linalg.norm(left - right) > 0.1


def test_a_closed_curve_has_a_closing_joint(tmp_path):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "bspline", "--ends", "closed")
    joints = report["continuity"]["joints"]
    assert len(joints) == report["segments"] == len(ZIGZAG)
    closing = joints[-1]
    assert closing["closing"] and closing["segments"] == [len(ZIGZAG) - 1, 0]
    assert closing["order"] == 2


def test_verdicts_do_not_depend_on_the_curve_size_or_position(tmp_path):
    shifted = [(1e6 + 1e-3 * x, -2e6 + 1e-3 * y) for x, y in ZIGZAG]
    (cardinal,) = info(tmp_path, csv_text(shifted))
    (bspline,) = info(tmp_path, csv_text(shifted), "--type", "bspline")
    assert all(order == 1 for order in orders(cardinal))
    assert all(order == 2 for order in orders(bspline))


# ---------------------------------------------------------------- arc length


def quad_arc_length(curve: PiecewiseCubic) -> float:
    """scipy's adaptive quadrature of |P'(u)| on the same cubic pieces,
    differentiated here from the coefficients (rows u^3, u^2, u, 1)."""
    total = []
    for a, b, c, _ in curve.coeffs:
        def speed(u, a=a, b=b, c=c):
            return float(np.linalg.norm(3.0 * a * u * u + 2.0 * b * u + c))
        value, _error = quad(speed, 0.0, 1.0, epsabs=0.0, epsrel=1e-13, limit=500)
        total.append(value)
    return math.fsum(total)


def test_a_linear_curves_arc_length_is_its_polygons_length(tmp_path):
    points = np.random.default_rng(5).normal(size=(40, 2)) * 10.0
    (report,) = info(tmp_path, csv_text(points.tolist()), "--type", "linear")
    exact = math.fsum(math.dist(p, q) for p, q in zip(points[:-1], points[1:], strict=True))
    assert report["arc_length"] == pytest.approx(exact, rel=1e-12)


@pytest.mark.parametrize("curve_type", ("cardinal", "bspline", "catmull-rom"))
def test_a_closed_circle_like_curves_arc_length_matches_scipy_quad(tmp_path, curve_type):
    angles = np.linspace(0.0, 2.0 * np.pi, 9, endpoint=False)
    points = np.c_[3.0 + 2.0 * np.cos(angles), -1.0 + 2.0 * np.sin(angles)]
    (report,) = info(tmp_path, csv_text(points.tolist()), "--type", curve_type, "--ends", "closed")
    curve = build(ControlCurve(points), CurveSpec(curve_type, "closed"))
    reference = quad_arc_length(curve)
    assert abs(report["arc_length"] - reference) <= 1e-9 * reference
    # the reference itself: a dense inscribed polyline is a little shorter
    dense = np.array([
        [float(v) for v in line.split(",")]
        for line in run("convert", "-t", curve_type, "-e", "closed", "-n", "2000",
                        stdin=csv_text(points.tolist())).stdout.splitlines()[1:]
    ])
    polyline = float(np.sum(np.linalg.norm(np.diff(dense, axis=0), axis=1)))
    assert polyline < reference < polyline * (1 + 1e-6)


def test_arc_length_through_a_cusp_matches_its_closed_form():
    """P(u) = ((u - 0.3)^3, (u - 0.3)^2) has P'(0.3) = 0, a cusp where |P'| has
    a kink; its length is F(0.3) + F(0.7), F(a) = ((9a^2 + 4)^1.5 - 8) / 27."""
    points = np.array([[-0.3**3, 0.3**2], [0.7**3, 0.7**2]])
    tangents = np.array([[3 * 0.3**2, -2 * 0.3], [3 * 0.7**2, 2 * 0.7]])
    curve = build(ControlCurve(points, tangents), CurveSpec("hermite"))
    exact = sum(((9 * a * a + 4) ** 1.5 - 8) / 27 for a in (0.3, 0.7))
    length = curve.arc_length()
    assert abs(length.total - exact) <= 1e-9 * exact
    assert length.error <= 1e-9 * exact


def test_arc_length_is_stable_under_refinement():
    points = np.cumsum(np.random.default_rng(2).normal(size=(60, 3)), axis=0)
    curve = build(ControlCurve(points), CurveSpec("cardinal", "clamped", tension=-2.0))
    default, refined = curve.arc_length(), curve.arc_length(rtol=1e-15)
    assert refined.intervals > default.intervals
    assert abs(default.total - refined.total) <= 1e-12 * refined.total
    assert default.error <= 1e-9 * default.total
    assert abs(default.total - quad_arc_length(curve)) <= 1e-9 * default.total


def test_arc_length_is_longer_than_the_sampled_polyline(tmp_path):
    text = csv_text(ZIGZAG)
    (report,) = info(tmp_path, text)
    samples = np.array([
        [float(v) for v in line.split(",")]
        for line in run("convert", "-n", "16", stdin=text).stdout.splitlines()[1:]
    ])
    polyline = float(np.sum(np.linalg.norm(np.diff(samples, axis=0), axis=1)))
    assert polyline < report["arc_length"] < polyline * 1.01
    assert report["arc_length"] - polyline > 1e-6


def test_arc_length_of_the_polynomial_matches_scipy_quad():
    curve = build(ControlCurve(np.array(ZIGZAG)), CurveSpec("polynomial"))
    reference = math.fsum(
        quad(lambda u, k=k: float(np.linalg.norm(curve.evaluate(np.array([k]), np.array([u]), 1)[0])),
             0.0, 1.0, epsabs=0.0, epsrel=1e-13, limit=500)[0]
        for k in range(curve.segment_count)
    )
    assert abs(curve.arc_length().total - reference) <= 1e-9 * reference


# ---------------------------------------------------------------- bounding box


def test_a_linear_curves_bounding_box_is_its_points(tmp_path):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "linear")
    assert report["bounding_box"] == {"min": [0.0, 0.0], "max": [9.5, 4.0]}


def test_the_bounding_box_finds_extremes_inside_a_segment():
    # P(u) = ((2u - 1)^3, (2u - 1)^2): y reaches 0 at u = 0.5 only.
    points, tangents = np.array([[-1.0, 1.0], [1.0, 1.0]]), np.array([[6.0, -4.0], [6.0, 4.0]])
    low, high = build(ControlCurve(points, tangents), CurveSpec("hermite")).bounding_box()
    assert low == pytest.approx([-1.0, 0.0], abs=1e-15)
    assert high == pytest.approx([1.0, 1.0], abs=1e-15)


@pytest.mark.parametrize("curve_type", ("cardinal", "polynomial", "bspline"))
def test_the_bounding_box_holds_a_dense_sampling_tightly(tmp_path, curve_type):
    text = csv_text(ZIGZAG)
    (report,) = info(tmp_path, text, "--type", curve_type)
    dense = np.array([
        [float(v) for v in line.split(",")]
        for line in run("convert", "-t", curve_type, "-n", "4000", stdin=text).stdout.splitlines()[1:]
    ])
    low, high = np.array(report["bounding_box"]["min"]), np.array(report["bounding_box"]["max"])
    assert np.all(dense >= low - 1e-12) and np.all(dense <= high + 1e-12)
    assert dense.min(axis=0) == pytest.approx(low, abs=1e-6)
    assert dense.max(axis=0) == pytest.approx(high, abs=1e-6)


# ---------------------------------------------------------------- convex hull


@pytest.mark.parametrize("ends", ENDS)
def test_every_bspline_sample_lies_in_the_control_points_convex_hull(tmp_path, ends):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "bspline", "--ends", ends, "-n", "50")
    assert report["inside_convex_hull"] is True


def test_a_3d_bspline_lies_in_its_convex_hull(tmp_path):
    angles = np.linspace(0.0, 4.0 * np.pi, 25)
    helix = np.c_[np.cos(angles), np.sin(angles), angles / 5.0]
    text = "x,y,z\n" + "".join(f"{float(x)!r},{float(y)!r},{float(z)!r}\n" for x, y, z in helix)
    (report,) = info(tmp_path, text, "--type", "bspline")
    assert report["dims"] == 3 and report["inside_convex_hull"] is True


def test_other_types_have_no_convex_hull_verdict(tmp_path):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "cardinal")
    assert report["inside_convex_hull"] is None


@pytest.mark.parametrize("dims", (2, 3))
def test_the_convex_hull_check_agrees_with_scipy(dims):
    rng = np.random.default_rng(dims)
    control = rng.normal(size=(12, dims))
    candidates = rng.normal(size=(300, dims)) * 1.2
    inside = Delaunay(control).find_simplex(candidates) >= 0
    facets = ConvexHull(control).equations  # rows (normal, offset), normal . x + offset <= 0 inside
    margin = np.min(np.abs(candidates @ facets[:, :-1].T + facets[:, -1]), axis=1)
    clear = margin > 1e-6  # leave out points within rounding of a facet's plane
    assert clear.sum() > 250 and 0 < inside[clear].sum() < clear.sum()
    for point, expected in zip(candidates[clear], inside[clear], strict=True):
        assert inspect.inside_convex_hull(point[None, :], control, 1e-12) == expected


def test_the_hull_read_in_blocks_is_the_hull_of_the_distinct_points():
    """Andrew's chain reads the sorted points a block at a time and skips
    repeats: the vertices are scipy's, whatever the block size."""
    from spline_cli.analysis.hull import HullCheck, convex_hull_2d

    rng = np.random.default_rng(4)
    points = np.round(rng.normal(size=(400, 2)), 1)  # many repeated points
    expected = points[ConvexHull(points).vertices]
    for block in (1, 3, 1 << 16):
        hull = convex_hull_2d(points, block=block)
        assert sorted(map(tuple, hull.tolist())) == sorted(map(tuple, expected.tolist()))
    assert convex_hull_2d(np.array([[1.0, 2.0]] * 5), block=2).tolist() == [[1.0, 2.0]]
    # samples in blocks: the verdict of all of them at once
    samples = rng.normal(size=(3000, 2))
    for tolerance in (1e-12, 0.5, 3.0):
        check = HullCheck(points)
        for part in np.array_split(samples, 7):
            check.add(part)
        assert check.inside(tolerance) == inspect.inside_convex_hull(samples, points, tolerance)


def test_a_sample_outside_the_hull_is_reported():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert inspect.inside_convex_hull(np.array([[0.5, 0.5], [1.0, 1.0]]), square, 1e-12)
    assert not inspect.inside_convex_hull(np.array([[0.5, 0.5], [1.0 + 1e-9, 0.5]]), square, 1e-12)
    collinear = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    assert inspect.inside_convex_hull(np.array([[0.5, 0.5]]), collinear, 1e-12)
    assert not inspect.inside_convex_hull(np.array([[0.5, 0.6]]), collinear, 1e-12)


# ---------------------------------------------------------------- the report


def test_json_report_schema(tmp_path):
    (report,) = info(tmp_path, csv_text(ZIGZAG), "--type", "bspline", "--ends", "clamped", "-n", "8")
    assert set(report) == {
        "source", "id", "type", "ends", "closed", "dims", "control_points", "segments",
        "samples_per_segment", "samples", "bounding_box", "arc_length", "arc_length_error",
        "tolerance", "continuity", "inside_convex_hull",
    }
    assert report["source"].endswith("pts.csv") and report["id"] == 0
    assert (report["type"], report["ends"], report["closed"], report["dims"]) == ("bspline", "clamped", False, 2)
    assert (report["control_points"], report["segments"]) == (7, 8)
    assert (report["samples_per_segment"], report["samples"]) == (8, 65)
    assert isinstance(report["arc_length"], float) and report["arc_length_error"] >= 0.0
    continuity = report["continuity"]
    assert set(continuity) == {"lowest", "g1_everywhere", "joints"}
    assert len(continuity["joints"]) == 7
    joint = continuity["joints"][0]
    assert set(joint) == {"joint", "segments", "t", "point", "order", "continuity", "g1", "closing",
                          "degenerate", "jumps", "tolerances"}
    assert (joint["joint"], joint["segments"], joint["t"], joint["continuity"]) == (1, [0, 1], 1.0, "C2")
    assert set(joint["jumps"]) == set(joint["tolerances"]) == {"position", "first", "second"}


def test_json_report_names_the_type_parameter(tmp_path):
    (cardinal,) = info(tmp_path, csv_text(ZIGZAG), "--tension", "0.25")
    (catmull,) = info(tmp_path, csv_text(ZIGZAG), "-t", "catmull-rom", "--alpha", "1")
    assert cardinal["tension"] == 0.25 and "alpha" not in cardinal
    assert catmull["alpha"] == 1.0 and "tension" not in catmull


def test_text_report_of_a_cardinal_curve(tmp_path):
    path = tmp_path / "pts.csv"
    path.write_text(csv_text([(0, 0), (1, 1), (2, 0), (3, 1)]))
    out = run("info", str(path)).stdout
    assert out.splitlines() == [
        f"{path}: curve 0",
        "  type            cardinal (tension 0)",
        "  ends            clamped",
        "  control points  4",
        "  segments        3 (49 samples at 16 per segment)",
        "  bounding box    x 0 .. 3, y 0 .. 1",
        out.splitlines()[6],
        "  continuity      C1 at every joint (2 joints)",
        "    joints 1-2      t = 1 .. 2            C1; second derivative jumps by up to 1.41",
    ]
    length = json.loads(run("info", str(path), "--json").stdout)["curves"][0]["arc_length"]
    assert out.splitlines()[6].startswith(f"  arc length      {length:.15g} (estimated error ")
    assert length > 3 * math.sqrt(2)  # longer than the control polygon's chords here


def test_text_report_says_g1_where_not_c1_and_checks_the_hull(tmp_path):
    out = run("info", "-t", "linear", stdin="0 0\n1 0\n3 0\n3 2\n").stdout
    assert "joint 1         t = 1                 C0 G1; first derivative jumps by up to 1" in out
    out = run("info", "-t", "bspline", stdin="0 0\n1 0\n3 0\n3 2\n").stdout
    assert "C2 at every joint" in out
    assert "every sample inside the control points' hull: yes" in out


def test_every_curve_of_an_input_gets_a_report(tmp_path):
    reports = info(tmp_path, "x,y\n0,0\n1,1\n2,0\n\n5,5\n6,4\n7,5\n8,4\n")
    assert [report["control_points"] for report in reports] == [3, 4]
    assert [report["id"] for report in reports] == [0, 1]


def test_json_curve_options_apply_unless_given_on_the_command_line(tmp_path):
    text = json.dumps({"curves": [{"id": "a", "points": ZIGZAG, "type": "bspline", "ends": "closed"}]})
    (report,) = info(tmp_path, text, name="pts.json")
    assert (report["id"], report["type"], report["ends"]) == ("a", "bspline", "closed")
    (report,) = info(tmp_path, text, "--type", "linear", name="pts.json")
    assert (report["type"], report["ends"]) == ("linear", "closed")


# ---------------------------------------------------------------- errors


@pytest.mark.parametrize(
    ("text", "options", "message"),
    [
        ("x,y\n0,0\n1,1\n", ("--ends", "open"), "needs at least 4 points"),
        ("x,y\n0,0\n1,1\n2,2\n", ("--type", "hermite"), "hermite needs tangents"),
        ("x,y\n0,0\n1,oops\n", (), "pts.csv:3:2: not a number"),
        ("x,y\n0,0\n1,1\n2,0\n", ("--type", "polynomial", "--ends", "closed"), "polynomial cannot be closed"),
    ],
)
def test_bad_data_is_a_one_line_error_with_exit_1(tmp_path, text, options, message):
    path = tmp_path / "pts.csv"
    path.write_text(text)
    result = run("info", str(path), *options, code=1)
    assert result.stdout == ""
    assert result.stderr.startswith(f"spline-cli: error: {path}")
    assert message in result.stderr and result.stderr.count("\n") == 1


def test_a_missing_input_is_exit_1(tmp_path):
    result = run("info", str(tmp_path / "missing.csv"), code=1)
    assert "cannot read input" in result.stderr


@pytest.mark.parametrize("option", (["--samples", "0"], ["--tension", "nan"], ["--type", "spiral"],
                                    ["--tolerance", "-1"]))
def test_bad_options_are_usage_errors(tmp_path, option):
    path = tmp_path / "pts.csv"
    path.write_text(csv_text(ZIGZAG))
    run("info", str(path), *option, code=2)


# ---------------------------------------------------------------- streaming in chunks


def _reports(points: np.ndarray, chunk: int, *options: str) -> tuple[str, bytes]:
    """The text and JSON reports of ``info`` on ``points``, measured ``chunk`` segments at a time."""
    import io

    from spline_cli.pipeline.convert import ConvertOptions

    convert_options = ConvertOptions()
    convert_options.settings.update(zip(options[::2], options[1::2], strict=True))
    curves = [ControlCurve(points, source="walk.csv")]
    text = "".join(inspect.format_text(report)
                   for report in inspect.inspect_curves(curves, convert_options, chunk_segments=chunk))
    stream = io.BytesIO()
    inspect.write_json(stream, inspect.inspect_curves(curves, convert_options, groups=False, chunk_segments=chunk))
    return text, stream.getvalue()


WALK = np.cumsum(np.random.default_rng(11).normal(size=(10_000, 2)), axis=0)


@pytest.mark.parametrize("options", [
    ("type", "cardinal", "ends", "clamped"),
    ("type", "catmull-rom", "ends", "closed", "alpha", 0.5),  # uneven knots, a closing joint
    ("type", "bspline", "ends", "closed", "samples", 4),  # the convex hull check
])
def test_the_report_does_not_depend_on_the_chunk_size(options):
    """About 10,000 segments in chunks of 1,000 and of 4,096 (the arc length
    is measured on its own blocks of 4,096 either way): the same bytes, and
    the same values as measuring the whole built curve at once."""
    text, document = _reports(WALK, 4096, *options)
    assert _reports(WALK, 1000, *options) == (text, document)
    report = json.loads(document)["curves"][0]
    settings = dict(zip(options[::2], options[1::2], strict=True))
    curve = build(ControlCurve(WALK), CurveSpec(settings["type"], settings["ends"], alpha=settings.get("alpha", 0.5)))
    assert report["segments"] == curve.segment_count > 9_000
    low, high = curve.bounding_box()
    assert report["bounding_box"] == {"min": low.tolist(), "max": high.tolist()}
    length = curve.arc_length()
    assert (report["arc_length"], report["arc_length_error"]) == (length.total, length.error)
    joints = inspect.continuity(curve, WALK)
    assert len(report["continuity"]["joints"]) == len(joints) == report["segments"] - (not curve.closed)
    for found, joint in zip(report["continuity"]["joints"], joints, strict=True):
        assert (found["joint"], found["t"], found["order"], found["g1"]) == (joint.index, joint.t, joint.order,
                                                                              joint.g1)
        assert list(found["jumps"].values()) == list(joint.jumps)
    assert report["continuity"]["joints"][-1]["closing"] == curve.closed


def test_text_groups_of_joints_span_chunks():
    """A linear curve whose verdicts change at and across chunk boundaries:
    the groups (and their largest jumps) come out the same for any chunk size."""
    x = np.arange(3000.0)
    points = np.c_[x, np.where((x // 5) % 3 == 0, 0.0, x % 2)]
    reports = {chunk: _reports(points, chunk, "type", "linear") for chunk in (1, 7, 64, 4096)}
    assert len(set(reports.values())) == 1
    text = reports[4096][0]
    assert text.count("\n    joint") > 100


def test_the_json_report_is_the_documents_one_dump(tmp_path):
    """The streamed JSON is byte for byte orjson's dump of the whole document,
    for several curves, one without joints."""
    import orjson

    text = "x,y\n0,0\n1,1\n\n" + "".join(f"{x!r},{y!r}\n" for x, y in WALK[:300].tolist())
    path = tmp_path / "two.csv"
    path.write_text(text)
    streamed = run("info", str(path), "--json", "--type", "linear").stdout_bytes
    document = orjson.loads(streamed)
    assert len(document["curves"]) == 2 and document["curves"][0]["continuity"]["joints"] == []
    assert orjson.dumps(document, option=orjson.OPT_INDENT_2) + b"\n" == streamed


def test_a_bad_later_curve_stops_the_report_before_anything_is_written(tmp_path):
    """Every curve is measured before the (streamed) report starts."""
    curves = [{"id": "good", "points": ZIGZAG}, {"id": "bad", "points": ZIGZAG, "type": "polynomial", "ends": "closed"}]
    path = tmp_path / "pts.json"
    path.write_text(json.dumps({"curves": curves}))
    for options in ((), ("--json",)):
        result = run("info", str(path), *options, code=1)
        assert result.stdout == ""
        assert "curve 'bad': polynomial cannot be closed" in result.stderr


# ---------------------------------------------------------------- figures that cannot be computed (issue 12 item 4)


@pytest.mark.parametrize("as_json", [False, True])
def test_info_refuses_a_curve_that_overflows_as_convert_does(as_json):
    """x runs from 1.7e308 to -1.7e308: its extent (and arc length) is not a
    double.  Its samples are (convert -n writes them, issue 12 item 2); its
    arc length, which info reports and --spacing needs, is not."""
    data = "1.7e308,0\n-1.7e308,1\n"
    run("convert", "-", "-t", "linear", stdin=data, code=0)
    converted = run("convert", "-", "-t", "linear", "--spacing", "1", stdin=data, code=1)
    reported = run("info", "-", "-t", "linear", *(["--json"] if as_json else []), stdin=data, code=1)
    assert reported.stdout == ""
    assert "leaves the range of double precision" in converted.stderr
    assert reported.stderr.strip().splitlines() == [line for line in converted.stderr.strip().splitlines()]


def test_info_never_prints_nan_or_inf_for_a_huge_but_finite_curve():
    for as_json in ([], ["--json"]):
        result = CliRunner().invoke(cli, ["info", "-", "-t", "cardinal", *as_json],
                                    input="1e307,0\n-1e307,1\n1e307,2\n")
        assert result.exit_code in (0, 1), result.output
        assert "nan" not in result.stdout.lower() and "inf" not in result.stdout.lower()


def _length(total: float, error: float) -> ArcLength:
    return ArcLength(total, np.array([total]), error, 1)


def test_an_arc_length_within_the_total_variation_bounds_is_reported():
    variation = np.array([3.0, 4.0])  # the length of a curve is between 4 and 7
    assert inspect._length_failure(_length(5.0, 1e-12), variation) is None
    assert inspect._length_failure(_length(4.0, 0.0), variation) is None  # a straight run along y
    assert inspect._length_failure(_length(7.0, 0.0), variation) is None  # every step along one axis


@pytest.mark.parametrize("total", [3.9, 7.1, 7.9e59])
def test_an_arc_length_outside_the_total_variation_bounds_is_not_reported(total):
    failure = inspect._length_failure(_length(total, 1e-12), np.array([3.0, 4.0]))
    assert failure is not None and "outside the bounds 4 .. 7" in failure


def test_an_arc_length_whose_quadrature_did_not_converge_is_not_reported():
    failure = inspect._length_failure(_length(5.0, 1e-3), np.array([3.0, 4.0]))
    assert failure is not None and "did not converge" in failure


def test_the_total_variation_of_a_piece_is_the_sum_of_its_monotone_runs():
    """x = t (0 .. 3), y = a cubic through 0, 1, -1, 0: one hump and one dip,
    so y varies by the heights of its extrema, found independently on a fine grid."""
    control = ControlCurve(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, -1.0], [3.0, 0.0]]))
    curve = build(control, CurveSpec("natural", "clamped"))
    _, _, variation = inspect._piece_box(curve)
    t = np.linspace(0.0, 1.0, 200001)
    dense = np.concatenate([curve.evaluate(np.full(t.size, k), t) for k in range(curve.segment_count)])
    expected = np.sum(np.abs(np.diff(dense, axis=0)), axis=0)
    assert variation == pytest.approx(expected, rel=1e-9)
