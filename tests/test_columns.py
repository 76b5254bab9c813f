"""Reading real tables (issue 11): --columns, --tangent-columns and --id-column
for CSV-like tables and JSON records, the message when nothing is chosen,
and the CSV reader's line ends and long fields (issue 12)."""

from __future__ import annotations

import csv
import io
import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import spline_cli
from spline_cli.cli.app import cli
from spline_cli.common.columns import ColumnChoice, column_choice
from spline_cli.common.errors import DataError
from spline_cli.readers import table
from spline_cli.readers.files import parse_bytes
from spline_cli.readers.table import CsvParser, iter_blocks, parse_csv, parse_csv_blocks

SAMPLES = Path(__file__).resolve().parent.parent / "samples"
SEA_LEVEL = SAMPLES / "sea-level-csiro.csv"
CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
CO2 = "year,mean,unc\n1959,315.98,0.12\n1960,316.91,0.12\n1961,317.64,0.12\n"


def read(text: str | bytes, columns=None, tangent_columns=None, id_column=None, hermite=False, fmt=None):
    data = text.encode() if isinstance(text, str) else text
    return parse_bytes(data, "t.csv", fmt, hermite, columns=column_choice(columns, tangent_columns, id_column))


def only_points(text: str | bytes, **choice) -> list[list[float]]:
    (curve,) = read(text, **choice)
    return curve.points.tolist()


def error_of(text: str | bytes, **choice) -> DataError:
    with pytest.raises(DataError) as caught:
        read(text, **choice)
    return caught.value


def run(*args: str, stdin: str | bytes | None = None, code: int = 0):
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result


def one_error_line(result) -> str:
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    return lines[0]


# ---------------------------------------------------------------- --columns in tables


def test_columns_by_name_choose_the_coordinates_in_the_order_given():
    assert only_points(CO2, columns="year,mean") == [[1959, 315.98], [1960, 316.91], [1961, 317.64]]
    assert only_points(CO2, columns="mean,year") == [[315.98, 1959], [316.91, 1960], [317.64, 1961]]


def test_columns_by_number_count_from_one():
    assert only_points(CO2, columns="1,3") == only_points(CO2, columns="year,unc")


def test_three_columns_give_three_dimensions():
    (curve,) = read(CO2, columns="unc,year,mean")
    assert curve.dims == 3
    assert curve.points[0].tolist() == [0.12, 1959, 315.98]


@pytest.mark.parametrize("columns", ["x (mm),y (mm)", "X (MM),Y (mm)", " x  (mm) , y (mm) "])
def test_names_with_spaces_and_units_match_in_any_case_and_spacing(columns):
    text = '"X (mm)","Y  (mm)",note\n1.5,2,first\n3,4.25,second\n'
    assert only_points(text, columns=columns) == [[1.5, 2], [3, 4.25]]


def test_semicolon_table_with_units_and_decimal_commas():
    text = "Zeit [s];X [mm];Y [mm]\n0;1,5;2\n1;3;4,25\n"
    assert only_points(text, columns="X [mm],Y [mm]") == [[1.5, 2], [3, 4.25]]


@pytest.mark.parametrize("text", ["a\tb\t1\t2\nc\td\t3\t4\n", "a b  1 2\nc d 3   4\n", "p,q,1,2\nr,s,3,4\n"],
                         ids=["tab", "spaces", "comma"])
def test_numbers_choose_columns_of_a_headerless_table_with_text_in_others(text):
    assert only_points(text, columns="3,4") == [[1, 2], [3, 4]]


def test_a_name_of_digits_is_a_name_when_the_header_has_it_else_a_number():
    text = "x,1990,2000\n0,1,2\n5,3,4\n"
    assert only_points(text, columns="1990,2000") == [[1, 2], [3, 4]]
    assert only_points(text, columns="2,3") == [[1, 2], [3, 4]]
    assert only_points(text, columns=[2, 3]) == [[1, 2], [3, 4]]


def test_a_name_not_in_the_header_lists_the_header():
    error = error_of(CO2, columns="year,meen")
    assert error.line == 1
    assert error.message == "--columns: no column 'meen' in the header (found: year, mean, unc)"


def test_a_number_beyond_the_header_lists_the_header():
    error = error_of(CO2, columns="1,4")
    assert (error.line, error.message) == (1, "--columns: column 4 is beyond the 3 columns of the header"
                                              " (year, mean, unc)")


def test_a_number_beyond_a_headerless_row_says_its_width():
    error = error_of("1 2 3\n4 5 6\n", columns="2,4")
    assert (error.line, error.message) == (1, "--columns: column 4 is beyond the 3 columns of the rows")


def test_a_name_in_a_headerless_table_says_to_choose_by_number():
    error = error_of("1 2 3\n4 5 6\n", columns="x,y")
    assert error.message == ("--columns: no column named 'x': the table has no header (its first row is data);"
                             " choose columns by number, 1 to 3")


def test_a_long_header_is_listed_in_part():
    names = [f"c{index}" for index in range(30)]
    error = error_of(",".join(names) + "\n" + ",".join(["1"] * 30) + "\n", columns="c1,nope")
    assert error.message.endswith("(found: c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, ... (30 in all))")


def test_a_column_chosen_twice_is_an_error():
    assert "'year' is chosen twice" in error_of(CO2, columns="year,YEAR").message
    assert "'year' is chosen twice" in error_of(CO2, columns="year,mean", id_column="year").message


def test_a_duplicate_name_is_an_error_only_when_it_is_chosen():
    text = "name,x,y,name\na,0,0,b\na,1,1,b\n"
    assert only_points(text) == [[0, 0], [1, 1]]
    error = error_of(text, columns="name,x")
    assert (error.column, error.message) == (4, "duplicate column name 'name' in the header")


def test_columns_not_chosen_keep_their_usual_names():
    text = "t,lon,lat,dx,dy,curve\n0,1,2,10,20,a\n1,3,4,30,40,a\n2,5,6,50,60,b\n"
    first, second = read(text, columns="lon,lat")
    assert (first.curve_id, second.curve_id) == ("a", "b")
    assert first.points.tolist() == [[1, 2], [3, 4]]
    assert first.tangents.tolist() == [[10, 20], [30, 40]]


def test_a_chosen_coordinate_named_id_is_not_also_the_curve_id():
    (curve,) = read("id,value\n1,5\n2,7\n", columns="id,value")
    assert curve.curve_id is None
    assert curve.points.tolist() == [[1, 5], [2, 7]]


def test_a_name_chosen_makes_a_first_row_mixing_words_and_numbers_a_header():
    assert only_points("time,lon,lat,2020\n0,1,2,9\n1,3,4,9\n", columns="lon,lat") == [[1, 2], [3, 4]]


# ---------------------------------------------------------------- nothing chosen


def test_no_x_y_says_what_it_found_and_which_columns_to_choose():
    error = error_of(CO2)
    assert error.message == ("no x,y columns in the header (found: year, mean, unc);"
                             " choose them with --columns year,mean")


@pytest.mark.parametrize(
    "text",
    ["Time,GMSL (mm),GMSL uncertainty (mm)\n1880.5,-158.7,24.2\n1881.5,-153.1,24.2\n",
     '"a,b",c,d\n1,2,3\n4,5,6\n',
     "track,year,mean\nx1,1959,315.98\nx1,1960,316.91\n",
     "curve,year,mean\na,1959,315.98\na,1960,316.91\n"],
    ids=["units", "comma-in-a-name", "other-words", "curve-column"],
)
def test_the_suggested_columns_read_the_table(text):
    message = error_of(text).message
    suggested = re.search(r"choose them with (--columns .*)$", message).group(1)
    option, value = shlex.split(suggested)
    assert option == "--columns"
    curves = read(text, columns=value)
    assert all(curve.points.shape[1] == 2 for curve in curves)


def test_the_suggestion_leaves_out_the_curve_column():
    assert error_of("curve,year,mean\na,1959,315.98\n").message.endswith("--columns year,mean")


def test_a_single_column_header_cannot_suggest_two():
    assert error_of("height\n1\n2\n").message == ("no x,y columns in the header (found: height);"
                                                   " choose two with --columns X,Y")


# ---------------------------------------------------------------- tangents and curve ids


def test_tangent_columns_by_name():
    (curve,) = read("px,py,vx,vy\n0,0,1,0\n1,1,0,1\n", columns="px,py", tangent_columns="vx,vy")
    assert curve.tangents.tolist() == [[1, 0], [0, 1]]


def test_tangent_columns_none_leaves_out_columns_named_dx_dy():
    (curve,) = read("x,y,dx,dy\n0,0,,\n1,1,,\n", tangent_columns="none")
    assert curve.tangents is None
    assert curve.points.tolist() == [[0, 0], [1, 1]]


def test_tangent_columns_must_match_the_coordinates():
    error = error_of("x,y,z,a,b\n0,0,0,1,1\n", tangent_columns="a,b")
    assert error.message == ("--tangent-columns: 2 tangent columns for 3 coordinates"
                             " (choose 3, or 6: leaving then arriving)")


def test_headerless_hermite_with_chosen_tangents_takes_the_other_columns_as_coordinates():
    (curve,) = read("9 1 2 10 20\n9 3 4 30 40\n", tangent_columns="4,5", id_column="1", hermite=True)
    assert curve.curve_id == "9"
    assert curve.points.tolist() == [[1, 2], [3, 4]]
    assert curve.tangents.tolist() == [[10, 20], [30, 40]]


def test_id_column_by_name_splits_the_rows_in_order_of_first_appearance():
    text = "track,lon,lat\nb,0,0\na,5,5\nb,1,1\na,6,6\n"
    curves = read(text, columns="lon,lat", id_column="track")
    assert [(curve.curve_id, curve.points.tolist()) for curve in curves] == [
        ("b", [[0, 0], [1, 1]]), ("a", [[5, 5], [6, 6]])]


def test_id_column_none_reads_a_column_named_id_as_nothing():
    (curve,) = read("id,x,y\n1,0,0\n2,1,1\n3,2,0\n", id_column="none")
    assert curve.curve_id is None
    assert len(curve.points) == 3


def test_an_id_column_of_a_headerless_table_leaves_the_rest_as_coordinates():
    curves = read("a 0 0 0\na 1 1 1\nb 2 2 2\nb 3 3 3\n", id_column="1")
    assert [curve.curve_id for curve in curves] == ["a", "b"]
    assert curves[0].dims == 3


# ---------------------------------------------------------------- the fast path and the line-by-line one


def long_table(rows: int, delimiter: str, with_ids: bool) -> str:
    rng = np.random.default_rng(rows)
    values = rng.normal(size=(rows, 2)).round(6)
    names = ["time", "lon", "lat", "note"] + (["track"] if with_ids else [])
    lines = [delimiter.join(names)]
    for index, (lon, lat) in enumerate(values):
        fields = [f"2020-01-01T00:00:{index % 60:02d}Z", repr(float(lon)), repr(float(lat)), "ok"]
        lines.append(delimiter.join(fields + ([f"t{index * 3 // rows}"] if with_ids else [])))
    return "\n".join(lines) + "\n"


def line_by_line(monkeypatch, text: str, **choice):
    with monkeypatch.context() as patch:
        patch.setattr(table.CsvParser, "_feed_plain", lambda self, raw, first_line: False)
        return read(text, **choice)


@pytest.mark.parametrize("delimiter", [",", ";", "\t", " "], ids=["comma", "semicolon", "tab", "space"])
@pytest.mark.parametrize("with_ids", [False, True], ids=["one-curve", "ids"])
def test_blocks_with_text_columns_take_numpy_and_give_the_same_curves(monkeypatch, delimiter, with_ids):
    text = long_table(40_000, delimiter, with_ids)  # about 2 MB: many blocks
    choice = {"columns": "lon,lat", "id_column": "track" if with_ids else None}
    fast_blocks = []
    original = table.CsvParser._feed_plain

    def counted(self, raw, first_line):
        taken = original(self, raw, first_line)
        fast_blocks.append(taken)
        return taken

    monkeypatch.setattr(table.CsvParser, "_feed_plain", counted)
    fast = read(text, **choice)
    assert any(fast_blocks), "numpy's parser never took a block"
    slow = line_by_line(monkeypatch, text, **choice)
    assert [curve.curve_id for curve in fast] == [curve.curve_id for curve in slow]
    assert [curve.line for curve in fast] == [curve.line for curve in slow]
    for one, other in zip(fast, slow, strict=True):
        assert np.array_equal(np.asarray(one.points), np.asarray(other.points))


@pytest.mark.parametrize("bad", ["extra", "short", "blank", "empty-id"])
def test_a_bad_row_deep_in_a_long_table_is_found_at_its_line(bad):
    lines = long_table(60_000, ",", with_ids=True).splitlines()
    row = 50_001  # far beyond the first block
    lines[row - 1] = {"extra": lines[row - 1] + ",more", "short": lines[row - 1].rsplit(",", 1)[0],
                      "blank": "", "empty-id": lines[row - 1].rsplit(",", 1)[0] + ","}[bad]
    text = "\n".join(lines) + "\n"
    if bad == "blank":  # with an id column a blank line is no error, nor a break
        curves = read(text, columns="lon,lat", id_column="track")
        assert sum(len(curve.points) for curve in curves) == 60_000 - 1
        return
    error = error_of(text, columns="lon,lat", id_column="track")
    assert error.line == row
    assert error.message == {"extra": "expected 5 fields, found 6", "short": "expected 5 fields, found 4",
                             "empty-id": "empty curve id"}[bad]


def test_a_blank_line_deep_in_a_long_table_still_separates_curves():
    lines = long_table(60_000, " ", with_ids=False).splitlines()
    lines.insert(50_000, "   ")
    first, second = read("\n".join(lines) + "\n", columns="lon,lat")
    assert (len(first.points), len(second.points)) == (49_999, 10_001)


class LineByLine(CsvParser):
    """The reader without numpy's fast path: every block line by line."""

    def _feed_plain(self, raw: bytes, first_line: int) -> bool:
        return False


TABLE_NAMES = ["x", "y", "lon", "lat", "Time", "GMSL (mm)", "id", "curve", "dx", "dy", "note"]
TABLE_FIELDS = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=64).map(repr), st.integers(-999, 999).map(str),
    st.sampled_from(["t1", "2020-01-01T00:00:00Z", "", " ", "nan", '"q"', '"1,5"', "1e400", "x", "1,5", "\u00e9"]))
CHOICES = st.fixed_dictionaries({}, optional={
    "columns": st.sampled_from(["1,2", "2,3", "3,1", "x,y", "lon,lat", "GMSL (mm),time", "9,1"]),
    "tangent_columns": st.sampled_from(["none", "3,4", "dx,dy"]),
    "id_column": st.sampled_from(["none", "1", "id", "curve", "note"])})


@st.composite
def real_tables(draw) -> bytes:
    """Tables as they come: a header or none, text among the numbers, ragged
    rows, blank and comment lines, LF, CRLF or CR line ends."""
    separator = draw(st.sampled_from([",", ";", "\t", " "]))
    end = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    names = draw(st.lists(st.sampled_from(TABLE_NAMES), min_size=2, max_size=5))
    lines = [separator.join(names)] if draw(st.booleans()) else []
    for _ in range(draw(st.integers(0, 40))):
        kind = draw(st.integers(0, 15))
        if kind == 0:
            lines.append("")
        elif kind == 1:
            lines.append("# a comment")
        else:
            width = len(names) if kind > 2 else draw(st.integers(1, 6))
            plain = st.integers(-999, 999).map(str) if kind > 5 else TABLE_FIELDS
            lines.append(separator.join(draw(st.lists(plain, min_size=width, max_size=width))))
    return (end.join(lines) + (end if draw(st.booleans()) else "")).encode()


def outcome(parser: CsvParser, data: bytes, step: int):
    """What a parser makes of the data read ``step`` bytes at a time: its
    curves, or its error message."""
    try:
        for block in iter_blocks(Trickle(data, step)):
            parser.feed(block)
        curves = parser.finish()
    except DataError as error:
        return str(error)
    return [(curve.curve_id, curve.line, np.asarray(curve.points).tolist(),
             None if curve.tangents is None else np.asarray(curve.tangents).tolist()) for curve in curves]


@settings(max_examples=300, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=real_tables(), choice=CHOICES, step=st.integers(1, 200), hermite=st.booleans())
def test_any_table_reads_the_same_in_any_blocks_with_or_without_numpy(data, choice, step, hermite):
    """Only DataError escapes, and the curves (or the error) do not depend on
    where blocks end nor on which blocks numpy's parser took."""
    columns = column_choice(**choice)
    whole = outcome(CsvParser(hermite, columns), data, len(data) + 1)
    assert outcome(CsvParser(hermite, columns), data, step) == whole
    assert outcome(LineByLine(hermite, columns), data, step) == whole


# ---------------------------------------------------------------- line ends (issue 12)


class Trickle(io.RawIOBase):
    """A stream that gives at most ``step`` bytes per read, so that block
    boundaries fall anywhere (between a CR and its LF, too)."""

    def __init__(self, data: bytes, step: int) -> None:
        self.data, self.step, self.at = data, step, 0

    def readable(self) -> bool:
        return True

    def read(self, size: int = -1) -> bytes:
        piece = self.data[self.at: self.at + min(self.step, size if size >= 0 else self.step)]
        self.at += len(piece)
        return piece


def test_a_bare_cr_ends_a_line_as_an_old_mac_file_does():
    assert only_points("1,2\r3,4\r5,6\r") == [[1, 2], [3, 4], [5, 6]]
    assert only_points("x y\r1 2\r3 4") == [[1, 2], [3, 4]]


def test_mixed_line_ends_are_all_line_ends():
    assert only_points("x,y\r\n1,2\r3,4\n5,6\r\n") == [[1, 2], [3, 4], [5, 6]]


def test_a_bare_cr_blank_line_separates_curves_and_counts_as_a_line():
    first, second = read("1 2\r3 4\r\r5 6\r7 8\r")
    assert (first.line, second.line) == (1, 4)
    assert second.points.tolist() == [[5, 6], [7, 8]]


@pytest.mark.parametrize("step", [1, 2, 3, 7, 64])
def test_crlf_split_between_reads_makes_no_blank_line(step):
    data = b"x,y\r\n" + b"".join(f"{i},{i * i}\r\n".encode() for i in range(50)) + b"\r\n" + b"9,9\r\n8,8\r\n"
    whole = parse_csv(data.decode())
    trickled = parse_csv_blocks(iter_blocks(Trickle(data, step)))
    assert [curve.points.tolist() for curve in trickled] == [curve.points.tolist() for curve in whole]
    assert [len(curve.points) for curve in whole] == [50, 2]


def test_a_cr_inside_a_field_splits_the_line_and_the_row_is_reported():
    error = error_of("x,y\n1,2\r5\n3,4\n")
    assert (error.line, error.message) == (3, "expected 2 fields, found 1")


def test_a_cr_inside_quotes_is_a_line_end_too():
    error = error_of('curve,x,y\n"a\rb",1,2\n')
    assert (error.line, error.message) == (2, "expected 3 fields, found 1")


def test_the_bare_cr_file_of_the_issue_converts_with_the_real_program():
    completed = subprocess.run([str(CONSOLE_SCRIPT), "convert", "-", "-n", "1", "-t", "linear"],
                               input=b"1,2\r3,4\r5,6\r", capture_output=True, timeout=60, check=False)
    assert (completed.returncode, completed.stderr) == (0, b"")
    assert completed.stdout == b"x,y\n1.0,2.0\n3.0,4.0\n5.0,6.0\n"


# ---------------------------------------------------------------- long fields and lines (issue 12)


FIELD_LIMIT = 131_072


def test_a_long_field_that_is_a_number_is_read():
    digits = "0." + "0" * 150_000 + "1"  # 1e-150001 rounds to 0
    tail = "1." + "0" * FIELD_LIMIT + "5"
    assert only_points(f"x,y\n{digits},{tail}\n2,3\n") == [[float(digits), float(tail)], [2, 3]]


def test_a_long_field_that_is_not_a_number_is_one_short_message():
    error = error_of("x,y\n1," + "7" * 140_000 + "\n2,3\n")
    assert (error.line, error.column) == (2, 2)
    assert error.message == f"number out of range for double precision: {'7' * 37!r}... (140,000 characters)"


def test_a_long_quoted_field_is_a_data_error():
    error = error_of('curve,x,y\n"' + "a" * (FIELD_LIMIT + 1) + '",1,2\n')
    assert (error.line, error.message) == (2, "a quoted field longer than 131,072 characters")


def test_the_field_limit_of_the_issue_is_one_line_with_the_real_program():
    data = b"x,y\n1," + b"1" * 140_000 + b"\n2,3\n"
    completed = subprocess.run([str(CONSOLE_SCRIPT), "convert", "-"], input=data, capture_output=True, timeout=60,
                               check=False)
    assert completed.returncode == 1
    assert completed.stderr.decode() == ("spline-cli: error: <stdin>:2:2: number out of range for double precision:"
                                         f" {'1' * 37!r}... (140,000 characters)\n")


def test_a_line_longer_than_the_limit_is_refused_without_reading_on(monkeypatch):
    monkeypatch.setattr(table, "MAX_LINE_BYTES", 1000)
    data = b"x,y\n0,0\n" + b"1" * 50_000 + b"\n2,2\n"
    stream = Trickle(data, 100)
    with pytest.raises(DataError) as caught:
        parse_csv_blocks(iter_blocks(stream))
    assert caught.value.line == 3
    assert re.fullmatch(r"line longer than .+: this is not a table of points", caught.value.message)
    assert stream.at < 2000  # the rest of the line was never read


# ---------------------------------------------------------------- JSON records and lists


RECORDS = json.dumps([{"year": 1959, "mean": 315.98, "unc": 0.12}, {"year": 1960, "mean": 316.91, "unc": 0.12},
                      {"year": 1961, "mean": 317.64, "unc": 0.12}])


def test_json_records_choose_their_keys_as_columns():
    assert only_points(RECORDS, columns="year,mean") == only_points(CO2, columns="year,mean")


def test_json_records_with_x_and_y_keys_need_no_choice():
    assert only_points('[{"X": 0, "Y": 1, "label": "a"}, {"X": 2, "Y": 3, "label": "b"}]') == [[0, 1], [2, 3]]


def test_json_records_without_x_y_say_which_keys_to_choose():
    assert error_of(RECORDS).message == ("no x,y keys in the JSON records (found: year, mean, unc);"
                                         " choose them with --columns year,mean")


def test_json_records_split_by_their_id_key_keep_the_id_type():
    text = json.dumps([{"id": 7, "x": 0, "y": 0}, {"id": "b", "x": 5, "y": 5}, {"id": 7, "x": 1, "y": 1}])
    curves = read(text)
    assert [(curve.curve_id, curve.points.tolist()) for curve in curves] == [
        (7, [[0, 0], [1, 1]]), ("b", [[5, 5]])]
    (whole,) = read(text, id_column="none")
    assert len(whole.points) == 3


def test_json_record_tangent_keys():
    text = '{"points": [{"x": 0, "y": 0, "dx": 1, "dy": 0}, {"x": 1, "y": 1, "dx": 0, "dy": 1}]}'
    (curve,) = read(text)
    assert curve.tangents.tolist() == [[1, 0], [0, 1]]


def test_json_records_inside_curves():
    text = '{"curves": [{"id": "a", "type": "linear", "points": [{"t": 0, "v": 1}, {"t": 1, "v": 3}]}]}'
    (curve,) = read(text, columns="t,v")
    assert (curve.curve_id, dict(curve.options), curve.points.tolist()) == ("a", {"type": "linear"},
                                                                            [[0, 1], [1, 3]])


@pytest.mark.parametrize(
    ("text", "choice", "message"),
    [('[{"a": 1, "b": 2}, {"a": 3}]', {"columns": "a,b"}, "[1]: missing key 'b' (the first record has it)"),
     ('[{"a": 1, "b": 2}, {"a": 3, "b": null}]', {"columns": "a,b"}, "[1].b: expected a number, got null"),
     ('[{"a b": 1, "c": 2}, {"a b": "3", "c": 4}]', {"columns": "a b,c"},
      '[1]["a b"]: expected a number, got a string'),
     ('[{"a": 1, "b": 2}, [3, 4]]', {"columns": "a,b"}, "[1]: expected an object like the first point, got a list"),
     ('[{"a": 1, "b": 2}]', {"columns": "1,2"},
      "--columns: JSON records have no column numbers; choose keys by name (found: a, b)"),
     ('[{"a": 1, "b": 2}]', {"columns": "a,c"}, "--columns: no key 'c' in the JSON records (found: a, b)"),
     ('{"points": [{"x": 0, "y": 0, "dx": 1, "dy": 0}], "tangents": [[1, 0]]}', {},
      "tangents: given twice, as \"tangents\" and by the points' keys")],
    ids=["missing-key", "null", "string", "mixed", "numbers", "unknown-key", "tangents-twice"],
)
def test_json_record_errors_name_the_record_and_key(text, choice, message):
    assert error_of(text, **choice).message == message


def test_json_lists_take_columns_by_number():
    text = '{"points": [[0, 10, 20, 1, 2], [1, 30, 40, 3, 4]]}'
    (curve,) = read(text, columns="2,3", tangent_columns="4,5")
    assert curve.points.tolist() == [[10, 20], [30, 40]]
    assert curve.tangents.tolist() == [[1, 2], [3, 4]]


def test_json_lists_refuse_names_and_an_id_column():
    assert "the points are lists of numbers" in error_of("[[0, 1], [2, 3]]", columns="x,y").message
    assert error_of("[[0, 1], [2, 3]]", id_column="1").message.startswith("--id-column: only a JSON list of records")


@pytest.mark.parametrize(("data", "fmt"), [(b'<svg xmlns="http://www.w3.org/2000/svg"><polyline points="0,0 1,1"/>'
                                            b"</svg>", "svg"),
                                           (b'{"type": "LineString", "coordinates": [[0, 0], [1, 1]]}', None)],
                         ids=["svg", "geojson"])
def test_svg_and_geojson_refuse_a_column_choice(data, fmt):
    error = error_of(data, columns="1,2", fmt=fmt)
    assert error.message.startswith("--columns: ") and "input has no columns to choose" in error.message


# ---------------------------------------------------------------- the command line


def test_convert_and_info_read_the_chosen_columns_from_stdin():
    result = run("convert", "-", "--columns", "year,mean", "-t", "linear", "-n", "1", stdin=CO2)
    assert result.stdout == "x,y\n1959.0,315.98\n1960.0,316.91\n1961.0,317.64\n"
    (report,) = json.loads(run("info", "--json", "--columns", "3,2", "-t", "linear", stdin=CO2).stdout)["curves"]
    chosen = np.loadtxt(io.StringIO(CO2), delimiter=",", skiprows=1, usecols=(2, 1))
    assert report["control_points"] == 3
    # a polyline's box is its control points' box: the chosen columns, unc then mean
    assert report["bounding_box"] == {"min": chosen.min(axis=0).tolist(), "max": chosen.max(axis=0).tolist()}


def test_the_no_x_y_message_is_one_line_with_exit_1_and_leaves_the_output_alone(tmp_path):
    out = tmp_path / "out.csv"
    out.write_text("precious\n")
    result = run("convert", "-", "-o", str(out), stdin=CO2, code=1)
    assert one_error_line(result) == ("spline-cli: error: <stdin>:1: no x,y columns in the header"
                                      " (found: year, mean, unc); choose them with --columns year,mean")
    assert out.read_text() == "precious\n"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["out.csv"]


def test_an_unknown_column_name_is_exit_1_naming_the_file_and_line(tmp_path):
    path = tmp_path / "co2.csv"
    path.write_text("# NOAA\n" + CO2)
    result = run("convert", str(path), "--columns", "year,average", code=1)
    assert one_error_line(result) == (f"spline-cli: error: {path}:2: --columns: no column 'average' in the header"
                                      " (found: year, mean, unc)")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [(["--columns", "x"], "--columns: choose at least 2 coordinate columns"),
     (["--columns", "x,,y"], "empty column name"),
     (["--id-column", "a,b"], "--id-column: choose one column"),
     (["--tangent-columns", "dx"], "--tangent-columns: choose at least 2 tangent columns"),
     (["--columns", "x,y", "--tangent-columns", "a,b,c"], "3 tangent columns for 2 coordinates")],
    ids=["one-column", "empty-name", "two-ids", "one-tangent", "tangent-count"],
)
def test_malformed_column_options_are_usage_errors(args, fragment):
    result = run("convert", "-", *args, stdin=CO2, code=2)
    assert fragment in result.stderr


def test_batch_reads_the_chosen_columns_of_every_file(tmp_path):
    for name, rows in (("a", CO2), ("b", CO2.replace("19", "20"))):
        (tmp_path / f"{name}.csv").write_text(rows)
    out = tmp_path / "out"
    run("convert", "--out-dir", str(out), "--columns", "year,mean", "-j", "2", "-n", "1", "-t", "linear",
        str(tmp_path / "a.csv"), str(tmp_path / "b.csv"))
    assert (out / "a.csv").read_text().splitlines()[1] == "1959.0,315.98"
    assert (out / "b.csv").read_text().splitlines()[1] == "2059.0,315.98"


def test_the_column_options_are_in_convert_and_info_help():
    for command in ("convert", "info"):
        text = run(command, "--help").stdout
        assert "--columns X,Y[,Z]" in text and "--tangent-columns" in text and "--id-column" in text


# ---------------------------------------------------------------- the real sample and the API


def reference_columns(path: Path, names: list[str]) -> list[list[float]]:
    """The named columns of a CSV file through Python's csv module (comment lines skipped)."""
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    rows = list(csv.DictReader(lines))
    return [[float(row[name]) for name in names] for row in rows]


def test_the_sea_level_sample_reads_its_columns_with_units_as_the_csv_module_does():
    expected = reference_columns(SEA_LEVEL, ["Time", "GMSL (mm)"])
    assert len(expected) == 134
    (curve,) = spline_cli.read(SEA_LEVEL, columns="time,gmsl (mm)")
    assert curve.points.tolist() == expected
    (three,) = spline_cli.read(SEA_LEVEL, columns=[1, 2, 3])
    assert three.points.tolist() == reference_columns(SEA_LEVEL, ["Time", "GMSL (mm)", "GMSL uncertainty (mm)"])


def test_the_sea_level_sample_without_columns_suggests_the_quoted_option():
    result = run("convert", str(SEA_LEVEL), code=1)
    assert one_error_line(result).endswith("(found: Time, GMSL (mm), GMSL uncertainty (mm));"
                                           " choose them with --columns 'Time,GMSL (mm)'")


def test_the_api_reads_with_the_same_choice_as_the_command_line():
    (curve,) = spline_cli.read(CO2.encode(), columns=["mean", "year"], id_column="none")
    assert curve.points[0].tolist() == [315.98, 1959]
    with pytest.raises(spline_cli.DataError, match="choose at least 2 coordinate columns"):
        spline_cli.read(CO2.encode(), columns="year")
    with pytest.raises(spline_cli.DataError, match="a column is a name or a number"):
        spline_cli.read(CO2.encode(), columns=["year", 2.5])


def test_the_choice_is_checked_where_it_is_made():
    assert column_choice("a, b", "none", "none") == ColumnChoice(("a", "b"), (), ())
    assert column_choice(None, None, 3) == ColumnChoice(None, None, (3,))
    with pytest.raises(ValueError, match="count from 1"):
        ColumnChoice((0, 1))


def test_the_golden_sea_level_curve_passes_through_the_chosen_columns():
    """The golden case reads Time and GMSL (mm); a monotone curve interpolates,
    so with -n 4 every fourth sample is a row of those columns."""
    golden = Path(__file__).resolve().parent / "golden" / "sea-level-monotone.csv"
    samples = np.loadtxt(golden, delimiter=",", skiprows=1)
    assert samples[::4].tolist() == reference_columns(SEA_LEVEL, ["Time", "GMSL (mm)"])
