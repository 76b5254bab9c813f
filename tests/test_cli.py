"""The command line through click's test runner (docs/reference.md sections 5, 6 and 8)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from lxml import etree

from spline_cli import __version__
from spline_cli.cli.app import cli
from spline_cli.readers.table import parse_csv

SVG = "{http://www.w3.org/2000/svg}"
ZIGZAG = "x,y\n0,0\n1,2\n2,0\n3,2\n4,0\n"
ZIGZAG_JSON = "[[0, 0], [1, 2], [2, 0], [3, 2], [4, 0]]"


def run(*args: str, stdin: bytes | str | None = None, code: int = 0):
    """Run ``spline-cli ARGS`` in-process; check the exit code."""
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def read_back(data: bytes | str):
    """The curves of a CSV output, read with the project's own reader."""
    return parse_csv(data.decode() if isinstance(data, bytes) else data)


def svg_root(data: bytes):
    return etree.fromstring(data)


def polyline_points(element) -> list[tuple[float, float]]:
    pairs = element.get("points").split()
    return [tuple(float(value) for value in pair.split(",")) for pair in pairs]


@pytest.fixture
def zigzag(tmp_path: Path) -> Path:
    return write(tmp_path / "zigzag.csv", ZIGZAG)


# ---------------------------------------------------------------- --version, --help


def test_version_prints_the_package_version():
    result = run("--version")
    assert result.stdout == f"spline-cli, version {__version__}\n"


def test_short_version_option():
    assert run("-V").stdout == run("--version").stdout


@pytest.mark.parametrize("option", ["--help", "-h"])
def test_help_lists_the_convert_command(option):
    result = run(option)
    assert "Usage: spline-cli" in result.stdout
    assert "convert" in result.stdout


def test_convert_help_names_every_type_end_policy_and_format():
    text = run("convert", "--help").stdout
    for word in ("hermite", "cardinal", "catmull-rom", "bspline", "polynomial", "linear",
                 "open", "double", "clamped", "closed", "--precision", "--out-dir", "--from", "--to"):
        assert word in text


# ---------------------------------------------------------------- output format


def test_default_output_is_csv_on_stdout(zigzag):
    result = run("convert", str(zigzag), "-n", "4")
    assert result.stdout.startswith("x,y\n")
    (curve,) = read_back(result.stdout)
    assert curve.points.shape == (4 * 4 + 1, 2)


def test_dash_output_is_stdout(zigzag):
    assert run("convert", str(zigzag), "-o", "-").stdout_bytes == run("convert", str(zigzag)).stdout_bytes


@pytest.mark.parametrize(
    ("name", "start"),
    [("out.csv", b"x,y\n"), ("out.json", b'{"curves":'), ("out.svg", b"<?xml"), ("out.SVG", b"<?xml"),
     ("out.png", b"\x89PNG\r\n\x1a\n"), ("out", b"x,y\n")],
)
def test_output_format_from_the_extension_of_o(zigzag, tmp_path, name, start):
    target = tmp_path / name
    result = run("convert", str(zigzag), "-o", str(target))
    assert result.stdout == ""
    assert target.read_bytes().startswith(start)


@pytest.mark.parametrize("name", ["out.txt", "out.tsv", "out.gif", "out.svgz", "archive.tar.gz"])
def test_an_unknown_output_extension_is_a_usage_error_naming_the_formats(zigzag, tmp_path, name):
    # -o out.png once wrote CSV into out.png: an extension that names no format is never guessed
    result = run("convert", str(zigzag), "-o", str(tmp_path / name), code=2)
    assert f"unknown output extension '{os.path.splitext(name)[1]}'" in result.stderr
    assert ".csv, .svg, .json, .png" in result.stderr and "--to csv|svg|json|png" in result.stderr
    assert sorted(os.listdir(tmp_path)) == ["zigzag.csv"]


def test_to_names_the_format_of_any_output_name(zigzag, tmp_path):
    run("convert", str(zigzag), "--to", "csv", "-o", str(tmp_path / "out.txt"))
    assert (tmp_path / "out.txt").read_bytes().startswith(b"x,y\n")


def test_standard_output_defaults_to_csv(zigzag):
    for output in ((), ("-o", "-")):
        assert run("convert", str(zigzag), *output).stdout.startswith("x,y\n")


@pytest.mark.parametrize(("fmt", "start"), [("csv", b"x,y\n"), ("json", b'{"curves":'), ("svg", b"<?xml")])
def test_to_beats_the_extension(zigzag, tmp_path, fmt, start):
    target = tmp_path / "out.csv" if fmt != "csv" else tmp_path / "out.svg"
    run("convert", str(zigzag), "--to", fmt, "-o", str(target))
    assert target.read_bytes().startswith(start)


@pytest.mark.parametrize("fmt", ["csv", "json", "svg"])
def test_to_on_stdout(zigzag, fmt):
    data = run("convert", str(zigzag), "--to", fmt).stdout_bytes
    if fmt == "json":
        assert "curves" in json.loads(data)
    elif fmt == "svg":
        assert svg_root(data).tag == SVG + "svg"
    else:
        assert data.startswith(b"x,y\n")


def test_json_output_shape(zigzag):
    document = json.loads(run("convert", str(zigzag), "--to", "json", "-n", "2").stdout)
    (curve,) = document["curves"]
    assert curve["id"] == 0
    assert len(curve["points"]) == 4 * 2 + 1
    assert curve["points"][0] == [0.0, 0.0] and curve["points"][-1] == [4.0, 0.0]


def test_json_and_csv_outputs_hold_the_same_numbers(zigzag):
    as_csv = read_back(run("convert", str(zigzag)).stdout)[0].points.tolist()
    as_json = json.loads(run("convert", str(zigzag), "--to", "json").stdout)["curves"][0]["points"]
    assert as_csv == as_json


def test_three_dimensional_input_gives_x_y_z_columns():
    result = run("convert", "-n", "1", "-t", "linear", stdin="x,y,z\n0,0,0\n1,2,3\n")
    assert result.stdout == "x,y,z\n0.0,0.0,0.0\n1.0,2.0,3.0\n"


# ---------------------------------------------------------------- input format


def test_from_json_beats_a_csv_extension(tmp_path):
    path = write(tmp_path / "points.csv", ZIGZAG_JSON)
    as_json = run("convert", "--from", "json", str(path)).stdout
    assert as_json == run("convert", stdin=ZIGZAG).stdout


def test_from_csv_beats_a_json_extension(tmp_path):
    path = write(tmp_path / "points.json", ZIGZAG)
    assert run("convert", "--from", "csv", str(path)).stdout == run("convert", stdin=ZIGZAG).stdout


def test_json_extension_is_read_as_json(tmp_path):
    path = write(tmp_path / "points.json", ZIGZAG_JSON)
    assert run("convert", str(path)).stdout == run("convert", stdin=ZIGZAG).stdout


@pytest.mark.parametrize(
    "stdin",
    [ZIGZAG_JSON, '{"points": ' + ZIGZAG_JSON + "}", '  \n{"curves": [{"points": ' + ZIGZAG_JSON + "}]}",
     ZIGZAG, ZIGZAG.replace(",", " "), ZIGZAG.replace(",", "\t"), ZIGZAG.replace(",", ";")],
    ids=["json-list", "json-points", "json-curves", "csv", "whitespace", "tab", "semicolon"],
)
def test_stdin_is_sniffed(stdin):
    assert run("convert", stdin=stdin).stdout == run("convert", stdin=ZIGZAG).stdout


def test_dash_input_is_stdin():
    assert run("convert", "-", stdin=ZIGZAG).stdout == run("convert", stdin=ZIGZAG).stdout


# ---------------------------------------------------------------- several curves and inputs


def test_several_curves_get_a_leading_curve_column_with_their_ids():
    text = "curve,x,y\nleft,0,0\nleft,1,1\nright,5,5\nleft,2,0\nright,6,6\n"
    result = run("convert", "-t", "linear", "-n", "1", stdin=text)
    assert result.stdout.splitlines() == [
        "curve,x,y", "left,0.0,0.0", "left,1.0,1.0", "left,2.0,0.0", "right,5.0,5.0", "right,6.0,6.0",
    ]


def test_several_curves_without_ids_are_numbered_from_zero():
    result = run("convert", "-t", "linear", "-n", "1", stdin="0 0\n1 1\n\n\n2 2\n3 3\n\n")
    assert result.stdout.splitlines() == ["curve,x,y", "0,0.0,0.0", "0,1.0,1.0", "1,2.0,2.0", "1,3.0,3.0"]


def test_json_curve_ids_appear_in_csv_and_json_outputs():
    text = '{"curves": [{"id": "a", "points": [[0, 0], [1, 1]]}, {"id": 3, "points": [[2, 2], [3, 3]]}]}'
    rows = run("convert", "-t", "linear", "-n", "1", stdin=text).stdout.splitlines()
    assert rows == ["curve,x,y", "a,0.0,0.0", "a,1.0,1.0", "3,2.0,2.0", "3,3.0,3.0"]
    document = json.loads(run("convert", "-t", "linear", "-n", "1", "--to", "json", stdin=text).stdout)
    assert [curve["id"] for curve in document["curves"]] == ["a", 3]


def test_a_single_curve_with_an_id_has_no_curve_column():
    result = run("convert", "-t", "linear", "-n", "1", stdin="id,x,y\nonly,0,0\nonly,1,1\n")
    assert result.stdout == "x,y\n0.0,0.0\n1.0,1.0\n"


def test_several_inputs_are_combined_in_order(tmp_path):
    first = write(tmp_path / "first.csv", "0 0\n1 1\n")
    second = write(tmp_path / "second.json", "[[5, 5], [6, 6]]")
    result = run("convert", "-t", "linear", "-n", "1", str(first), str(second))
    assert result.stdout.splitlines() == ["curve,x,y", "0,0.0,0.0", "0,1.0,1.0", "1,5.0,5.0", "1,6.0,6.0"]


def test_several_inputs_with_stdin_among_them(tmp_path):
    first = write(tmp_path / "first.csv", "0 0\n1 1\n")
    result = run("convert", "-t", "linear", "-n", "1", str(first), "-", stdin="[[5, 5], [6, 6]]")
    assert result.stdout.splitlines() == ["curve,x,y", "0,0.0,0.0", "0,1.0,1.0", "1,5.0,5.0", "1,6.0,6.0"]


# ---------------------------------------------------------------- --out-dir


def test_out_dir_writes_one_output_per_input_named_after_it(tmp_path):
    first = write(tmp_path / "first.csv", ZIGZAG)
    second = write(tmp_path / "second.json", ZIGZAG_JSON)
    out = tmp_path / "build" / "svg"
    result = run("convert", "--out-dir", str(out), "--to", "svg", str(first), str(second))
    assert result.stdout == ""
    assert sorted(os.listdir(out)) == ["first.svg", "second.svg"]
    for name in ("first.svg", "second.svg"):
        assert (out / name).read_bytes() == run("convert", "--to", "svg", str(first)).stdout_bytes


def test_out_dir_defaults_to_csv(tmp_path, zigzag):
    out = tmp_path / "out"
    run("convert", "--out-dir", str(out), str(zigzag))
    assert os.listdir(out) == ["zigzag.csv"]
    assert (out / "zigzag.csv").read_bytes() == run("convert", str(zigzag)).stdout_bytes


def test_out_dir_goes_on_after_a_bad_input_and_exits_1(tmp_path, zigzag):
    bad = write(tmp_path / "bad.csv", "x,y\n0,0\n1,oops\n")
    out = tmp_path / "out"
    result = run("convert", "--out-dir", str(out), str(bad), str(zigzag), code=1)
    assert result.stderr == f"spline-cli: error: {bad}:3:2: not a number: 'oops'\n"
    assert os.listdir(out) == ["zigzag.csv"]


def test_out_dir_refuses_standard_input(tmp_path):
    result = run("convert", "--out-dir", str(tmp_path), stdin=ZIGZAG, code=2)
    assert "standard input" in result.stderr


def test_out_dir_and_output_together_are_a_usage_error(tmp_path, zigzag):
    run("convert", "--out-dir", str(tmp_path / "d"), "-o", str(tmp_path / "x.csv"), str(zigzag), code=2)


def test_out_dir_refuses_two_inputs_with_the_same_name(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first = write(tmp_path / "a" / "pts.csv", ZIGZAG)
    second = write(tmp_path / "b" / "pts.csv", ZIGZAG)
    run("convert", "--out-dir", str(tmp_path / "out"), str(first), str(second), code=2)
    assert not (tmp_path / "out").exists()


GEOJSON_LINE = '{"type": "LineString", "coordinates": [[0, 0], [1, 2], [2, 0], [3, 2]]}'


@pytest.mark.parametrize(("name", "text", "output"), [("AFG.geo.json", GEOJSON_LINE, "AFG.svg"),
                                                      ("BEL.GEO.JSON", GEOJSON_LINE, "BEL.svg"),
                                                      ("trail.geojson", GEOJSON_LINE, "trail.svg"),
                                                      ("pts.v2.csv", ZIGZAG, "pts.v2.svg"),
                                                      ("pts.json.csv", ZIGZAG, "pts.json.svg"),
                                                      ("points", ZIGZAG, "points.svg")],
                         ids=["geo.json", "GEO.JSON", "geojson", "two-dots", "json.csv", "no-extension"])
def test_out_dir_names_each_output_after_the_input_stem_that_make_matches(tmp_path, name, text, output):
    """The stem is what make's % matches in out/%.svg: data/%.geo.json (or %.csv):
    a .geo.json counts whole, any other name loses only its last extension."""
    source = write(tmp_path / name, text)
    out = tmp_path / "out"
    run("convert", "--out-dir", str(out), "--to", "svg", str(source))
    assert os.listdir(out) == [output]
    assert (out / output).read_bytes() == run("convert", "--to", "svg", str(source)).stdout_bytes


def test_out_dir_refuses_a_geo_json_and_a_json_of_the_same_stem_naming_both(tmp_path):
    first = write(tmp_path / "AFG.geo.json", GEOJSON_LINE)
    second = write(tmp_path / "AFG.json", ZIGZAG_JSON)
    out = tmp_path / "out"
    result = run("convert", "--out-dir", str(out), "--to", "svg", str(first), str(second), code=2)
    assert result.stderr.splitlines()[-1] == f"Error: {first} and {second} would both be written to {out}/AFG.svg"
    assert not out.exists()


def test_out_dir_never_overwrites_an_input(tmp_path, zigzag):
    result = run("convert", "--out-dir", str(tmp_path), str(zigzag), code=2)
    assert "also an input" in result.stderr
    assert zigzag.read_text() == ZIGZAG


def test_output_that_is_also_an_input_is_refused(zigzag):
    result = run("convert", str(zigzag), "-o", str(zigzag), code=2)
    assert "also an input" in result.stderr
    assert zigzag.read_text() == ZIGZAG


# ---------------------------------------------------------------- --precision


def decimals(field: str) -> int:
    return len(field.split(".")[1]) if "." in field else 0


def fields_of(csv_text: str) -> list[str]:
    return [field for row in csv_text.splitlines()[1:] for field in row.split(",")]


def test_precision_rounds_to_that_many_digits_after_the_point(zigzag):
    full = run("convert", str(zigzag)).stdout
    text = run("convert", str(zigzag), "--precision", "3").stdout
    assert max(decimals(field) for field in fields_of(full)) > 3
    assert max(decimals(field) for field in fields_of(text)) <= 3
    exact, rounded = read_back(full)[0].points, read_back(text)[0].points
    assert abs(rounded - exact).max() <= 0.0005 + 1e-12


def test_precision_zero_gives_whole_numbers(zigzag):
    assert all(float(field).is_integer() for field in fields_of(run("convert", str(zigzag), "--precision", "0").stdout))


def test_precision_applies_to_json_and_svg(zigzag):
    document = json.loads(run("convert", str(zigzag), "--to", "json", "--precision", "2").stdout)
    assert all(round(value, 2) == value for point in document["curves"][0]["points"] for value in point)
    root = svg_root(run("convert", str(zigzag), "--to", "svg", "--precision", "2").stdout_bytes)
    (polyline,) = root.iter(SVG + "polyline")
    assert all(round(value, 2) == value for point in polyline_points(polyline) for value in point)


def test_default_output_round_trips_the_control_points_exactly():
    text = "x,y\n0.1,0.7\n0.30000000000000004,1e-7\n123456.789,-2.5e-300\n"
    rows = run("convert", "-t", "linear", "-n", "1", stdin=text).stdout.splitlines()
    assert rows == ["x,y", "0.1,0.7", "0.30000000000000004,1e-7", "123456.789,-2.5e-300"]


# ---------------------------------------------------------------- option precedence


CURVES_WITH_OPTIONS = json.dumps({"curves": [
    {"id": "own", "points": [[0, 0], [1, 1], [2, 0], [3, 1]], "type": "linear", "samples": 1, "ends": "closed"},
    {"id": "plain", "points": [[0, 0], [1, 1]]},
]})


def rows_per_curve(text: str) -> dict[str, int]:
    counts: dict[str, int] = {}
    for row in text.splitlines()[1:]:
        label = row.split(",")[0]
        counts[label] = counts.get(label, 0) + 1
    return counts


def test_json_curve_options_beat_the_defaults():
    counts = rows_per_curve(run("convert", stdin=CURVES_WITH_OPTIONS).stdout)
    # own: linear closed, 4 segments x 1 + 1; plain: cardinal clamped, 1 segment x 16 + 1
    assert counts == {"own": 5, "plain": 17}


def test_explicit_command_line_options_beat_json_curve_options():
    counts = rows_per_curve(run("convert", "-n", "2", "-e", "clamped", stdin=CURVES_WITH_OPTIONS).stdout)
    assert counts == {"own": 3 * 2 + 1, "plain": 2 + 1}


def test_an_explicit_option_equal_to_its_default_still_wins():
    counts = rows_per_curve(run("convert", "--samples", "16", stdin=CURVES_WITH_OPTIONS).stdout)
    assert counts == {"own": 4 * 16 + 1, "plain": 17}


def test_explicit_type_beats_the_json_type():
    text = json.dumps({"curves": [{"points": [[0, 0], [1, 1], [2, 0], [3, 1]], "type": "bspline"}]})
    assert run("convert", "-t", "linear", "-n", "1", stdin=text).stdout.splitlines()[1:] == [
        "0.0,0.0", "1.0,1.0", "2.0,0.0", "3.0,1.0"]


def test_json_tension_applies_to_its_curve_only():
    points = [[0, 0], [1, 1], [2, 0], [3, 1]]
    text = json.dumps({"curves": [{"points": points, "tension": 1}, {"points": points}]})
    curves = read_back(run("convert", "-n", "2", stdin=text).stdout)
    straight, catmull_rom = (curve.points.tolist() for curve in curves)
    assert straight[1] == [0.5, 0.5]
    assert catmull_rom[1] != [0.5, 0.5]
    both = read_back(run("convert", "-n", "2", "--tension", "0", stdin=text).stdout)
    assert both[0].points.tolist() == both[1].points.tolist() == catmull_rom


# ---------------------------------------------------------------- SVG


def test_svg_has_one_polyline_per_curve_with_the_sampled_coordinates():
    text = "curve,x,y\na,0,0\na,1,1\na,2,0\nb,10,-5\nb,11,4\n"
    root = svg_root(run("convert", "--to", "svg", "-n", "4", stdin=text).stdout_bytes)
    assert root.get("version") == "1.1"
    polylines = list(root.iter(SVG + "polyline"))
    assert [line.get("class") for line in polylines] == ["curve", "curve"]
    curves = read_back(run("convert", "-n", "4", stdin=text).stdout)
    for polyline, curve in zip(polylines, curves, strict=True):
        assert polyline_points(polyline) == [tuple(point) for point in curve.points.tolist()]
    assert [line.find(SVG + "title").text for line in polylines] == ["a", "b"]


def test_svg_view_box_fits_every_curve_with_a_margin():
    text = "curve,x,y\na,0,0\na,1,1\na,2,0\nb,10,-5\nb,11,4\n"
    root = svg_root(run("convert", "--to", "svg", stdin=text).stdout_bytes)
    x, y, width, height = (float(value) for value in root.get("viewBox").split())
    for polyline in root.iter(SVG + "polyline"):
        for px, py in polyline_points(polyline):
            assert x < px < x + width and y < py < y + height


def test_svg_without_options_has_no_overlays(zigzag):
    root = svg_root(run("convert", str(zigzag), "--to", "svg").stdout_bytes)
    assert not list(root.iter(SVG + "circle"))
    assert len(list(root.iter(SVG + "polyline"))) == 1


def test_svg_y_down_has_no_transform(zigzag):
    root = svg_root(run("convert", str(zigzag), "--to", "svg", "--y-down").stdout_bytes)
    assert all(element.get("transform") is None for element in root.iter())


def test_svg_y_up_flips_through_a_transform_and_keeps_the_numbers(zigzag):
    plain = svg_root(run("convert", str(zigzag), "--to", "svg", "--y-down").stdout_bytes)
    flipped = svg_root(run("convert", str(zigzag), "--to", "svg", "--y-up").stdout_bytes)
    (group,) = [element for element in flipped.iter(SVG + "g") if element.get("transform")]
    assert group.get("transform").startswith("matrix(1 0 0 -1 0 ")
    (plain_line,) = plain.iter(SVG + "polyline")
    (flipped_line,) = group.iter(SVG + "polyline")
    assert polyline_points(flipped_line) == polyline_points(plain_line)
    assert flipped.get("viewBox") == plain.get("viewBox")


def test_svg_y_up_maps_the_drawing_onto_itself(zigzag):
    root = svg_root(run("convert", str(zigzag), "--to", "svg", "--y-up").stdout_bytes)
    (group,) = [element for element in root.iter(SVG + "g") if element.get("transform")]
    offset = float(group.get("transform")[len("matrix(1 0 0 -1 0 "):-1])
    assert offset == 0.0 + 2.0  # lowest plus highest y of the sampled zigzag


def test_svg_show_control_draws_the_control_polygon(zigzag):
    root = svg_root(run("convert", str(zigzag), "--to", "svg", "--show", "control").stdout_bytes)
    (group,) = [element for element in root.iter(SVG + "g") if element.get("class") == "control-polygon"]
    (polygon,) = group.iter(SVG + "polyline")
    assert polyline_points(polygon) == [(0, 0), (1, 2), (2, 0), (3, 2), (4, 0)]
    assert not list(root.iter(SVG + "circle"))


def test_svg_show_control_of_a_closed_curve_is_a_polygon(zigzag):
    root = svg_root(run("convert", str(zigzag), "--to", "svg", "--show", "control", "-e", "closed").stdout_bytes)
    assert len(list(root.iter(SVG + "polygon"))) == 1


def test_svg_show_points_draws_one_circle_per_control_point(zigzag):
    root = svg_root(run("convert", str(zigzag), "--to", "svg", "--show", "points").stdout_bytes)
    circles = list(root.iter(SVG + "circle"))
    assert [(float(c.get("cx")), float(c.get("cy"))) for c in circles] == [(0, 0), (1, 2), (2, 0), (3, 2), (4, 0)]
    assert not [element for element in root.iter(SVG + "g") if element.get("class") == "control-polygon"]


def test_svg_show_both_overlays(zigzag):
    root = svg_root(run("convert", str(zigzag), "--to", "svg", "--show", "control,points").stdout_bytes)
    classes = {element.get("class") for element in root.iter(SVG + "g")}
    assert {"curves", "control-polygon", "control-points"} <= classes


def test_svg_show_unknown_overlay_is_a_usage_error(zigzag):
    run("convert", str(zigzag), "--to", "svg", "--show", "handles", code=2)


def test_svg_of_a_3d_curve_is_its_x_y_projection():
    root = svg_root(run("convert", "--to", "svg", "-t", "linear", "-n", "1", stdin="0 0 5\n1 2 7\n").stdout_bytes)
    (polyline,) = root.iter(SVG + "polyline")
    assert polyline_points(polyline) == [(0, 0), (1, 2)]


# ---------------------------------------------------------------- determinism


@pytest.mark.parametrize("fmt", ["csv", "json", "svg"])
def test_output_is_byte_identical_across_runs(tmp_path, zigzag, fmt):
    first, second = tmp_path / f"first.{fmt}", tmp_path / f"second.{fmt}"
    args = ["convert", str(zigzag), "-t", "catmull-rom", "--show", "control,points"]
    run(*args, "-o", str(first))
    run(*args, "-o", str(second))
    assert first.read_bytes() == second.read_bytes()
    assert first.read_bytes() == run(*args, "--to", fmt).stdout_bytes


def test_writing_a_file_keeps_its_permissions(zigzag, tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old\n")
    target.chmod(0o640)
    run("convert", str(zigzag), "-o", str(target))
    assert target.stat().st_mode & 0o777 == 0o640
    assert target.read_bytes() == run("convert", str(zigzag)).stdout_bytes


def test_a_successful_run_leaves_no_temporary_files(zigzag, tmp_path):
    run("convert", str(zigzag), "-o", str(tmp_path / "out.svg"))
    assert sorted(os.listdir(tmp_path)) == ["out.svg", "zigzag.csv"]


def test_output_through_a_symbolic_link_replaces_the_target_and_keeps_the_link(zigzag, tmp_path):
    (tmp_path / "real").mkdir()
    real = tmp_path / "real" / "out.csv"
    real.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    run("convert", str(zigzag), "-o", str(link))
    assert link.is_symlink()
    assert real.read_bytes() == run("convert", str(zigzag)).stdout_bytes
    assert sorted(os.listdir(tmp_path / "real")) == ["out.csv"]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
def test_output_to_a_named_pipe_is_written_into_it_not_replaced(zigzag, tmp_path):
    import stat
    import threading

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()), daemon=True)
    reader.start()
    run("convert", str(zigzag), "-o", str(fifo))
    reader.join(timeout=30)
    assert received == [run("convert", str(zigzag)).stdout_bytes]
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert sorted(os.listdir(tmp_path)) == ["pipe", "zigzag.csv"]


# ---------------------------------------------------------------- python -m spline_cli


def python_m(*args: str, stdin: bytes = b"") -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "spline_cli", *args], input=stdin, capture_output=True,
                          timeout=60, check=False)


def test_python_m_spline_cli_is_the_same_program():
    version = python_m("--version")
    assert (version.returncode, version.stdout, version.stderr) == (0, f"spline-cli, version {__version__}\n".encode(),
                                                                    b"")
    converted = python_m("convert", "--to", "json", stdin=ZIGZAG.encode())
    assert converted.returncode == 0
    assert converted.stdout == run("convert", "--to", "json", stdin=ZIGZAG).stdout_bytes
    help_text = python_m("--help").stdout.decode()
    assert help_text.startswith("Usage: spline-cli [OPTIONS] COMMAND [ARGS]...")
    assert "convert" in help_text


def test_python_m_spline_cli_reports_errors_the_same_way():
    failed = python_m("convert", stdin=b"x,y\n0,0\n1,z\n")
    assert (failed.returncode, failed.stdout) == (1, b"")
    assert failed.stderr == b"spline-cli: error: <stdin>:3:2: not a number: 'z'\n"


# ---------------------------------------------------------------- start-up


def test_importing_the_command_line_does_not_import_numpy():
    code = "import spline_cli.cli, sys; assert 'numpy' not in sys.modules, 'numpy was imported'"
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60, check=False)
    assert completed.returncode == 0, completed.stderr.decode()


@pytest.mark.parametrize("args", [["--help"], ["--version"], ["convert", "--help"], ["info", "--help"],
                                  ["diff", "--help"]])
def test_help_and_version_do_not_import_numpy(args):
    code = ("import sys\nfrom spline_cli.cli import main\nsys.argv[1:] = " + repr(args) + "\ntry:\n    main()\n"
            "except SystemExit as done:\n    assert done.code in (0, None), done.code\n"
            "assert 'numpy' not in sys.modules, 'numpy was imported'\n")
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60, check=False)
    assert completed.returncode == 0, completed.stderr.decode()
    assert completed.stdout
