"""Readers (docs/reference.md section 5): CSV-like text and the three JSON shapes."""

from __future__ import annotations

import numpy as np
import pytest

from spline_cli.common.errors import DataError
from spline_cli.readers.files import parse_bytes, parse_json
from spline_cli.readers.sources import STDIN_NAME, detect_format
from spline_cli.readers.table import parse_csv


def points_of(curve) -> list[list[float]]:
    return curve.points.tolist()


# ---------------------------------------------------------------- CSV dialects


@pytest.mark.parametrize(
    "text",
    [
        "0,0\n1,2\n3,4\n",
        "0\t0\n1\t2\n3\t4\n",
        "0;0\n1;2\n3;4\n",
        "0 0\n1 2\n3 4\n",
        "  0   0\n 1  \t 2\n3 4  \n",
        "0, 0\n1 ,2\n3 , 4\n",
    ],
    ids=["comma", "tab", "semicolon", "space", "mixed-whitespace", "comma-with-spaces"],
)
def test_csv_delimiter_is_detected(text):
    (curve,) = parse_csv(text)
    assert points_of(curve) == [[0, 0], [1, 2], [3, 4]]


def test_csv_semicolon_separated_with_decimal_commas():
    (curve,) = parse_csv("X;Y\r\n1,5;-7,25\r\n,5;2e3\r\n3;4,\r\n")
    assert points_of(curve) == [[1.5, -7.25], [0.5, 2000], [3, 4]]


def test_csv_semicolon_separated_decimal_comma_in_the_first_row():
    (curve,) = parse_csv("0,5;1\n2;3,5\n")
    assert points_of(curve) == [[0.5, 1], [2, 3.5]]


def test_csv_comma_that_is_not_a_decimal_mark_stays_an_error():
    with pytest.raises(DataError, match="not a number: '1,2,3'") as caught:
        parse_csv("x;y\n0;0\n1,2,3;4\n")
    assert (caught.value.line, caught.value.column) == (3, 1)


def test_csv_semicolon_separated_ids_keep_their_commas():
    curves = parse_csv("curve;x;y\n\"a,b\";0;0\n\"a,b\";1;1\n1,5;2;2\n")
    assert [curve.curve_id for curve in curves] == ["a,b", "1,5"]


@pytest.mark.parametrize("header", ["x,y", "X,Y", "y,x", "Y,x", '"x","y"'])
def test_csv_header_columns_are_found_by_name_in_any_order_and_case(header):
    names = [name.strip('"').lower() for name in header.split(",")]
    rows = {"x": ["1", "3"], "y": ["2", "4"]}
    body = "".join(",".join(rows[name][i] for name in names) + "\n" for i in range(2))
    (curve,) = parse_csv(header + "\n" + body)
    assert points_of(curve) == [[1, 2], [3, 4]]


def test_csv_header_with_extra_columns_ignores_them():
    (curve,) = parse_csv("label,y,x,weight\nfirst,2,1,9\nsecond,4,3,9\n")
    assert points_of(curve) == [[1, 2], [3, 4]]


def test_csv_header_with_z_gives_three_dimensions():
    (curve,) = parse_csv("z,x,y\n3,1,2\n6,4,5\n")
    assert curve.dims == 3
    assert points_of(curve) == [[1, 2, 3], [4, 5, 6]]


def test_csv_header_without_x_and_y_is_an_error():
    with pytest.raises(DataError, match="no x,y columns in the header") as caught:
        parse_csv("a,b\n1,2\n")
    assert caught.value.line == 1


def test_csv_header_tangent_columns_dx_dy():
    (curve,) = parse_csv("dy,x,dx,y\n20,1,10,2\n40,3,30,4\n")
    assert points_of(curve) == [[1, 2], [3, 4]]
    assert curve.tangents.tolist() == [[10, 20], [30, 40]]


def test_csv_header_without_tangent_columns_has_no_tangents():
    (curve,) = parse_csv("x,y\n1,2\n3,4\n", hermite=True)
    assert curve.tangents is None


def test_csv_header_with_only_some_tangent_columns_is_an_error():
    with pytest.raises(DataError, match="dx, dy"):
        parse_csv("x,y,dx\n1,2,3\n")


def test_csv_headerless_columns_are_all_coordinates():
    (curve,) = parse_csv("1 2 3 4\n5 6 7 8\n")
    assert curve.dims == 4
    assert curve.tangents is None


def test_csv_headerless_three_columns_are_x_y_z():
    (curve,) = parse_csv("1,2,3\n4,5,6\n")
    assert points_of(curve) == [[1, 2, 3], [4, 5, 6]]


def test_csv_headerless_hermite_second_half_of_columns_are_tangents():
    (curve,) = parse_csv("1 2 10 20\n3 4 30 40\n", hermite=True)
    assert points_of(curve) == [[1, 2], [3, 4]]
    assert curve.tangents.tolist() == [[10, 20], [30, 40]]


def test_csv_headerless_hermite_in_three_dimensions():
    (curve,) = parse_csv("1,2,3,10,20,30\n", hermite=True)
    assert points_of(curve) == [[1, 2, 3]]
    assert curve.tangents.tolist() == [[10, 20, 30]]


def test_csv_headerless_hermite_with_an_odd_column_count_is_an_error():
    with pytest.raises(DataError, match="hermite"):
        parse_csv("1 2 3\n", hermite=True)


def test_csv_headerless_single_column_is_an_error():
    with pytest.raises(DataError, match="at least 2 coordinates"):
        parse_csv("1\n2\n")


# ---------------------------------------------------------------- several curves


@pytest.mark.parametrize("name", ["curve", "id", "Curve", "ID"])
def test_csv_curve_column_splits_rows_in_order_of_first_appearance(name):
    text = f"{name},x,y\nb,0,0\nb,1,1\na,5,5\nb,2,2\na,6,6\n"
    curves = parse_csv(text)
    assert [curve.curve_id for curve in curves] == ["b", "a"]
    assert points_of(curves[0]) == [[0, 0], [1, 1], [2, 2]]
    assert points_of(curves[1]) == [[5, 5], [6, 6]]


def test_csv_curve_column_may_be_anywhere():
    curves = parse_csv("x,y,curve\n0,0,1\n1,1,1\n2,2,2\n")
    assert [curve.curve_id for curve in curves] == ["1", "2"]


def test_csv_curves_remember_their_first_line():
    curves = parse_csv("curve,x,y\na,0,0\nb,1,1\na,2,2\n")
    assert [curve.line for curve in curves] == [2, 3]


def test_csv_blank_line_separates_curves():
    curves = parse_csv("0 0\n1 1\n\n2 2\n3 3\n")
    assert [points_of(curve) for curve in curves] == [[[0, 0], [1, 1]], [[2, 2], [3, 3]]]
    assert [curve.curve_id for curve in curves] == [None, None]


def test_csv_runs_of_blank_lines_and_trailing_blank_lines_create_no_empty_curves():
    curves = parse_csv("\n\n0 0\n1 1\n\n\n   \n\t\n2 2\n3 3\n\n\n")
    assert len(curves) == 2
    assert all(curve.points.shape == (2, 2) for curve in curves)


def test_csv_blank_line_after_the_header_creates_no_empty_curve():
    curves = parse_csv("x,y\n\n0,0\n1,1\n")
    assert len(curves) == 1


def test_csv_comment_line_does_not_separate_curves():
    curves = parse_csv("0 0\n# a remark\n1 1\n")
    assert len(curves) == 1
    assert points_of(curves[0]) == [[0, 0], [1, 1]]


# ---------------------------------------------------------------- comments, encodings, numbers


def test_csv_comments_at_line_start_and_after_a_value():
    (curve,) = parse_csv("# points\nx,y # header\n1,2 # first\n  # indented\n3,4#tight\n")
    assert points_of(curve) == [[1, 2], [3, 4]]


def test_csv_utf8_bom_is_dropped():
    (curve,) = parse_bytes(b"\xef\xbb\xbfx,y\n1,2\n3,4\n", "pts.csv")
    assert points_of(curve) == [[1, 2], [3, 4]]


def test_csv_bom_before_headerless_numbers():
    (curve,) = parse_bytes(b"\xef\xbb\xbf1,2\n3,4\n", "pts.csv")
    assert points_of(curve) == [[1, 2], [3, 4]]


def test_csv_crlf_line_ends():
    curves = parse_bytes(b"x,y\r\n1,2\r\n3,4\r\n\r\n5,6\r\n7,8\r\n", "pts.csv")
    assert [points_of(curve) for curve in curves] == [[[1, 2], [3, 4]], [[5, 6], [7, 8]]]


@pytest.mark.parametrize(
    ("field", "value"),
    [("+1.5", 1.5), (".5", 0.5), ("1E3", 1000.0), ("-2.", -2.0), ("1e-3", 0.001), ("-0", 0.0), ("007", 7.0)],
)
def test_csv_number_forms_are_accepted(field, value):
    (curve,) = parse_csv(f"x,y\n{field},0\n1,1\n")
    assert curve.points[0, 0] == value


def test_csv_numbers_are_read_exactly():
    (curve,) = parse_csv("0.1,0.30000000000000004\n1e-320,1.7976931348623157e308\n")
    assert curve.points.tolist() == [[0.1, 0.30000000000000004], [1e-320, 1.7976931348623157e308]]


def test_utf16_input_is_refused_clearly():
    with pytest.raises(DataError, match="UTF-16"):
        parse_bytes("x,y\n1,2\n".encode("utf-16"), "pts.csv")


def test_invalid_utf8_names_the_line():
    with pytest.raises(DataError, match="UTF-8") as caught:
        parse_bytes(b"x,y\n1,2\n3,\xff\n", "pts.csv")
    assert str(caught.value).startswith("pts.csv:3:")


# ---------------------------------------------------------------- CSV errors carry line and column


def test_csv_non_numeric_value_names_line_and_column():
    with pytest.raises(DataError, match="not a number") as caught:
        parse_bytes(b"x,y\n0,0\n1,abc\n", "pts.csv")
    assert str(caught.value).startswith("pts.csv:3:2: ")


@pytest.mark.parametrize("field", ["nan", "NaN", "inf", "-inf", "Infinity", "1e400", "-1e999"])
def test_csv_non_finite_value_names_line_and_column(field):
    with pytest.raises(DataError) as caught:
        parse_bytes(f"0;0\n{field};1\n".encode(), "pts.csv")
    assert str(caught.value).startswith("pts.csv:2:1: ")


def test_csv_row_with_wrong_field_count_names_the_line():
    with pytest.raises(DataError, match="expected 2 fields, found 3") as caught:
        parse_bytes(b"x,y\n0,0\n\n# c\n1,2,3\n", "pts.csv")
    assert str(caught.value).startswith("pts.csv:5: ")


def test_csv_line_numbers_count_comments_and_blank_lines():
    with pytest.raises(DataError) as caught:
        parse_csv("# c\n\nx y\n\n1 2\n# c\n3 oops\n")
    assert (caught.value.line, caught.value.column) == (7, 2)


@pytest.mark.parametrize(("text", "column"), [("0,o\n1,1\n", 2), ("a 1\n2 3\n", 1), ("0;\n1;1\n", 2)])
def test_csv_first_row_mixing_numbers_with_no_column_name_is_data_with_a_typo(text, column):
    with pytest.raises(DataError) as caught:
        parse_csv(text)
    assert (caught.value.line, caught.value.column) == (1, column)


def test_csv_first_row_mixing_numbers_and_column_names_is_a_header():
    with pytest.raises(DataError, match=r"no x,y columns in the header \(found: x, 2\)"):
        parse_csv("x,2\n1,1\n")


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n", "x,y\n", "x,y\n\n# c\n"])
def test_csv_without_data_rows_is_an_error(text):
    with pytest.raises(DataError, match="no points"):
        parse_csv(text)


# ---------------------------------------------------------------- JSON shapes


def test_json_list_of_points():
    (curve,) = parse_json("[[0, 0], [1, 2.5], [3, -4]]")
    assert points_of(curve) == [[0, 0], [1, 2.5], [3, -4]]
    assert curve.tangents is None
    assert curve.curve_id is None
    assert curve.options == {}


def test_json_object_with_points_and_tangents():
    (curve,) = parse_json('{"points": [[0, 0], [1, 1]], "tangents": [[1, 0], [0, 1]]}')
    assert points_of(curve) == [[0, 0], [1, 1]]
    assert curve.tangents.tolist() == [[1, 0], [0, 1]]


def test_json_object_with_null_tangents_has_none():
    (curve,) = parse_json('{"points": [[0, 0], [1, 1]], "tangents": null}')
    assert curve.tangents is None


def test_json_curves_keep_order_ids_and_options():
    text = """{"curves": [
        {"id": "a", "points": [[0, 0], [1, 1]], "type": "bspline", "tension": 0.5,
         "alpha": 1, "ends": "closed", "samples": 8},
        {"id": 7, "points": [[2, 2], [3, 3], [4, 4]]},
        {"points": [[5, 5], [6, 6]]}
    ]}"""
    curves = parse_json(text)
    assert [curve.curve_id for curve in curves] == ["a", 7, None]
    assert curves[0].options == {"type": "bspline", "tension": 0.5, "alpha": 1, "ends": "closed", "samples": 8}
    assert curves[1].options == {}
    assert points_of(curves[1]) == [[2, 2], [3, 3], [4, 4]]


def test_json_with_utf8_bom_and_crlf():
    (curve,) = parse_bytes(b'\xef\xbb\xbf{"points": [[0, 0],\r\n [1, 1]]}\r\n', "pts.json")
    assert points_of(curve) == [[0, 0], [1, 1]]


def test_json_three_dimensional_points():
    (curve,) = parse_json("[[0, 0, 0], [1, 2, 3]]")
    assert curve.dims == 3


def test_json_unknown_curve_key_is_a_warning():
    warnings: list[str] = []
    parse_json('{"curves": [{"points": [[0, 0], [1, 1]], "colour": "red"}]}', warnings.append)
    assert len(warnings) == 1 and "colour" in warnings[0]


def test_json_large_integers_are_read_as_floats():
    (curve,) = parse_json("[[0, 0], [12345678901234567890, 1]]")
    assert curve.points.dtype == np.float64
    assert curve.points[1, 0] == 12345678901234567890.0


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('{"a": 1}', 'with "points" or "curves"'),
        ('"points"', "got a string"),
        ("3", "got a number"),
        ('{"curves": {}}', "curves: expected a list"),
        ('{"curves": []}', "empty"),
        ('{"curves": [[0, 0]]}', "curves[0]: expected an object"),
        ('{"curves": [{"id": "a"}]}', 'missing "points"'),
        ('{"points": {}}', "points: expected a list"),
        ('{"points": []}', "no points"),
        ("[1, 2]", "points[0]: expected a list of numbers"),
        ("[[1]]", "at least 2 coordinates"),
        ("[[0, 0], [1, 1, 1]]", "points[1]: expected 2 numbers"),
        ('[[0, 0], [1, "2"]]', "points[1][1]: expected a number, got a string"),
        ("[[0, 0], [1, true]]", "points[1][1]: expected a number, got a boolean"),
        ("[[0, 0], [1, null]]", "points[1][1]: expected a number, got null"),
        ('{"points": [[0, 0], [1, 1]], "tangents": [[1, 0]]}', "tangents: 1 tangents"),
        ('{"curves": [{"id": [1], "points": [[0, 0], [1, 1]]}]}', "id: expected a string or a number"),
        ('{"curves": [{"id": true, "points": [[0, 0], [1, 1]]}]}', "id: expected a string or a number"),
    ],
)
def test_json_wrong_shape_is_a_clear_error(text, fragment):
    with pytest.raises(DataError) as caught:
        parse_json(text)
    assert fragment in str(caught.value)


@pytest.mark.parametrize("text", ["[[0, 0], [1, NaN]]", "[[0, 0], [Infinity, 1]]", "[[0, 0], [1, -Infinity]]"])
def test_json_non_finite_constants_are_errors(text):
    with pytest.raises(DataError, match="not a finite number"):
        parse_json(text)


def test_json_integer_out_of_double_range_is_an_error():
    with pytest.raises(DataError, match=r"points\[0\]\[1\]: number out of range"):
        parse_json("[[0, 1" + "0" * 400 + "], [1, 1]]")


def test_json_number_out_of_double_range_is_an_error():
    with pytest.raises(DataError, match=r"points\[1\]\[0\]: number out of range"):
        parse_json("[[0, 0], [1e400, 1]]")


def test_invalid_json_names_line_and_column():
    with pytest.raises(DataError, match="invalid JSON") as caught:
        parse_bytes(b'{"points": [\n  [0, 0],\n  [1 1]\n]}', "pts.json")
    assert str(caught.value).startswith("pts.json:3:6: ")


# ---------------------------------------------------------------- format detection and sources


@pytest.mark.parametrize(
    ("name", "data", "expected"),
    [
        ("pts.json", b"0 0\n", "json"),
        ("pts.JSON", b"0 0\n", "json"),
        ("pts.csv", b"[[0, 0]]", "csv"),
        ("pts.tsv", b"0\t0\n", "csv"),
        ("pts.dat", b"0 0\n", "csv"),
        (None, b"[[0, 0]]", "json"),
        (None, b'\xef\xbb\xbf \n {"points": []}', "json"),
        (None, b"x,y\n0,0\n", "csv"),
        (None, b"", "csv"),
        ("pts", b"[[0, 0]]", "json"),
    ],
)
def test_format_from_extension_else_sniffed(name, data, expected):
    assert detect_format(name, data) == expected


def test_explicit_format_beats_the_extension():
    (curve,) = parse_bytes(b"[[0, 0], [1, 1]]", "pts.csv", fmt="json", path_for_format="pts.csv")
    assert points_of(curve) == [[0, 0], [1, 1]]


def test_curves_are_labelled_with_their_source():
    curves = parse_bytes(b"0 0\n1 1\n\n2 2\n3 3\n", STDIN_NAME)
    assert [curve.source for curve in curves] == ["<stdin>", "<stdin>"]


def test_errors_are_located_in_stdin():
    with pytest.raises(DataError) as caught:
        parse_bytes(b"0 0\n1 x\n", STDIN_NAME)
    assert str(caught.value) == "<stdin>:2:2: not a number: 'x'"
