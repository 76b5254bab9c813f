"""``spline-cli diff EXPECTED ACTUAL``: numeric golden-file comparison (issue 5).

Exit status 0 when every value agrees within the tolerance (default exact),
1 when the files differ or one cannot be read, 2 for bad usage.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from spline_cli.analysis import diff as diffing
from spline_cli.analysis import outputs
from spline_cli.cli.app import cli
from spline_cli.writers.sampled import csv_field

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")

FORMATS = ("csv", "json", "svg")
POINTS = "0 0\n1 2\n3 1\n4 4\n6 0\n"
# The same points with the last one moved by one part in 10^12 (x, so that
# the moved values are not 0: a relative tolerance of 0 allows nothing).
POINTS_NUDGED = "0 0\n1 2\n3 1\n4 4\n6.000000000006 0\n"


def run(*args: str, stdin: str | None = None, code: int = 0):
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def converted(tmp_path: Path, name: str, points: str, fmt: str, *options: str) -> Path:
    """A genuine spline-cli output of ``points``."""
    target = tmp_path / f"{name}.{fmt}"
    run("convert", "-n", "4", *options, "-o", str(target), stdin=points)
    return target


def diff(*args: object, code: int):
    return run("diff", *(str(arg) for arg in args), code=code)


# ---------------------------------------------------------------- exit codes


@pytest.mark.parametrize("fmt", FORMATS)
def test_identical_outputs_are_equal_with_exit_0_and_no_output(tmp_path, fmt):
    expected = converted(tmp_path, "expected", POINTS, fmt)
    actual = converted(tmp_path, "actual", POINTS, fmt)
    result = diff(expected, actual, code=0)
    assert result.stdout == "" and result.stderr == ""


@pytest.mark.parametrize("fmt", FORMATS)
def test_a_last_digits_difference_fails_by_default(tmp_path, fmt):
    expected = converted(tmp_path, "expected", POINTS, fmt)
    actual = converted(tmp_path, "actual", POINTS_NUDGED, fmt)
    assert expected.read_bytes() != actual.read_bytes()
    result = diff(expected, actual, code=1)
    assert "differ" in result.stdout
    assert "largest deviation" in result.stdout


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("tolerance", (("--rtol", "1e-9"), ("--atol", "1e-9")))
def test_a_difference_within_tolerance_is_equal(tmp_path, fmt, tolerance):
    expected = converted(tmp_path, "expected", POINTS, fmt)
    actual = converted(tmp_path, "actual", POINTS_NUDGED, fmt)
    result = diff(expected, actual, *tolerance, code=0)
    assert result.stdout == ""


@pytest.mark.parametrize("fmt", FORMATS)
def test_a_difference_beyond_tolerance_fails(tmp_path, fmt):
    expected = converted(tmp_path, "expected", POINTS, fmt)
    actual = converted(tmp_path, "actual", POINTS_NUDGED, fmt)
    diff(expected, actual, "--atol", "1e-14", code=1)


def test_tolerance_is_atol_plus_rtol_times_the_expected_value(tmp_path):
    expected = write(tmp_path / "expected.csv", "x,y\n100,0\n")
    actual = write(tmp_path / "actual.csv", "x,y\n100.5,0\n")
    diff(expected, actual, "--rtol", "0.005", code=0)
    diff(expected, actual, "--rtol", "0.004", code=1)
    diff(expected, actual, "--rtol", "0.004", "--atol", "0.1", code=0)
    diff(expected, actual, "--atol", "0.5", code=0)
    diff(expected, actual, "--atol", "0.49", code=1)


def test_crlf_line_endings_do_not_make_a_difference(tmp_path):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    actual = write(tmp_path / "actual.csv", expected.read_text().replace("\n", "\r\n"))
    diff(expected, actual, code=0)


def test_standard_input_can_be_one_of_the_files(tmp_path):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    run("diff", str(expected), "-", stdin=expected.read_text(), code=0)


# ---------------------------------------------------------------- what a difference report says


def test_a_value_difference_names_curve_row_column_and_both_values(tmp_path):
    expected = write(tmp_path / "expected.csv", "x,y\n0.0,0.0\n1.0,2.0\n2.0,4.0\n")
    actual = write(tmp_path / "actual.csv", "x,y\n0.0,0.0\n1.0,2.5\n2.0,4.0\n")
    out = diff(expected, actual, code=1).stdout
    assert "curve 0, row 1 (line 3), column y: expected 2.0, actual 2.5" in out
    assert "largest deviation: 0.5, relative 0.25 at curve 0, row 1 (line 3), column y" in out
    assert "1 of 6 compared values differ" in out


def test_several_curves_are_named_by_position_and_id(tmp_path):
    expected = write(tmp_path / "expected.csv", "curve,x,y\na,0,0\na,1,1\nb,0,0\nb,2,2\n")
    actual = write(tmp_path / "actual.csv", "curve,x,y\na,0,0\na,1,1\nb,0,0\nb,2,2.25\n")
    out = diff(expected, actual, code=1).stdout
    assert "curve 1 ('b'), row 1 (line 5), column y: expected 2.0, actual 2.25" in out


def test_the_largest_deviation_is_over_all_curves_and_columns(tmp_path):
    expected = write(tmp_path / "expected.json", '{"curves":[{"id":0,"points":[[0,0],[1,1]]},'
                     '{"id":1,"points":[[0,0],[5,5]]}]}')
    actual = write(tmp_path / "actual.json", '{"curves":[{"id":0,"points":[[0,0.1],[1,1]]},'
                   '{"id":1,"points":[[0,0],[5.75,5]]}]}')
    out = diff(expected, actual, code=1).stdout
    assert "curve 0, row 0, column y: expected 0.0, actual 0.1" in out
    assert "curve 1, row 1, column x: expected 5.0, actual 5.75" in out
    assert "largest deviation: 0.75, relative 0.15 at curve 1, row 1, column x" in out


def test_differing_values_are_listed_up_to_a_limit_and_counted(tmp_path):
    expected = write(tmp_path / "expected.csv", "x,y\n" + "".join(f"{i},0\n" for i in range(30)))
    actual = write(tmp_path / "actual.csv", "x,y\n" + "".join(f"{i},1\n" for i in range(30)))
    out = diff(expected, actual, code=1).stdout
    assert out.count("column y: expected 0.0, actual 1.0") == 10
    assert "... and 20 more differing values" in out
    assert "30 of 60 compared values differ" in out
    out = diff(expected, actual, "--max-listed", "2", code=1).stdout
    assert out.count("column y: expected") == 2
    assert "... and 28 more differing values" in out


def test_quiet_prints_nothing_on_a_difference(tmp_path):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    actual = converted(tmp_path, "actual", POINTS_NUDGED, "csv")
    result = diff(expected, actual, "--quiet", code=1)
    assert result.stdout == "" and result.stderr == ""


# ---------------------------------------------------------------- shape differences


@pytest.mark.parametrize("fmt", FORMATS)
def test_different_row_counts_are_a_reported_difference(tmp_path, fmt):
    expected = converted(tmp_path, "expected", POINTS, fmt)
    actual = converted(tmp_path, "actual", POINTS + "7 7\n", fmt)
    out = diff(expected, actual, code=1).stdout
    assert "row count: expected 17 rows, actual 21 rows (comparing the first 17)" in out


def test_identical_common_rows_still_report_the_row_count(tmp_path):
    expected = write(tmp_path / "expected.csv", "x,y\n0,0\n1,1\n2,2\n")
    actual = write(tmp_path / "actual.csv", "x,y\n0,0\n1,1\n")
    out = diff(expected, actual, code=1).stdout
    assert "row count: expected 3 rows, actual 2 rows" in out
    assert "0 of 4 compared values differ" in out


@pytest.mark.parametrize("fmt", FORMATS)
def test_different_curve_counts_are_a_reported_difference(tmp_path, fmt):
    expected = converted(tmp_path, "expected", POINTS + "\n0 5\n1 6\n", fmt)
    actual = converted(tmp_path, "actual", POINTS, fmt)
    out = diff(expected, actual, code=1).stdout
    assert "curve count: expected 2 curves, actual 1 curve" in out


def test_different_columns_are_a_reported_difference(tmp_path):
    expected = write(tmp_path / "expected.csv", "x,y\n0,0\n1,1\n")
    actual = write(tmp_path / "actual.csv", "x,y,z\n0,0,0\n1,1,0\n")
    out = diff(expected, actual, code=1).stdout
    assert "columns: expected x,y, actual x,y,z (comparing x,y)" in out
    assert "0 of 4 compared values differ" in out


def test_columns_with_nothing_in_common_are_a_difference_not_a_crash(tmp_path):
    expected = write(tmp_path / "expected.csv", "x,y\n0,0\n")
    actual = write(tmp_path / "actual.csv", "u,v\n0,0\n")
    out = diff(expected, actual, code=1).stdout
    assert "columns: expected x,y, actual u,v" in out
    assert "largest deviation: none" in out


def test_json_curve_ids_are_compared(tmp_path):
    expected = write(tmp_path / "expected.json", '{"curves":[{"id":"left","points":[[0,0],[1,1]]}]}')
    actual = write(tmp_path / "actual.json", '{"curves":[{"id":"right","points":[[0,0],[1,1]]}]}')
    out = diff(expected, actual, code=1).stdout
    assert "id: expected 'left', actual 'right'" in out


def test_json_with_different_keys_is_a_reported_difference(tmp_path):
    expected = write(tmp_path / "expected.json", '{"curves":[{"id":0,"points":[[0,0],[1,1]]}]}')
    actual = write(tmp_path / "actual.json", '{"curves":[{"id":0,"points":[[0,0],[1,1]],"speed":[1,1]}]}')
    out = diff(expected, actual, code=1).stdout
    assert "columns: expected x,y, actual x,y,speed" in out


# ---------------------------------------------------------------- errors


def test_a_missing_file_is_a_one_line_data_error(tmp_path):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    result = diff(expected, tmp_path / "missing.csv", code=1)
    assert result.stdout == ""
    assert result.stderr.startswith("spline-cli: error: ")
    assert "missing.csv: cannot read input" in result.stderr
    assert result.stderr.count("\n") == 1


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("bad.csv", "x,y\n0,0\n1,abc\n", "bad.csv:3:2: not a number: 'abc'"),
        ("bad.csv", "x,y\n0,0\n1\n", "bad.csv:3: expected 2 fields like the header, found 1"),
        ("bad.csv", "", "bad.csv: empty file"),
        ("bad.json", '{"curves": [{"points": [[0, 0], [1, ', "bad.json:1:"),
        ("bad.json", '{"curves": [{"points": [[0, "a"]]}]}', "bad.json: curves[0].points[0]: expected a list of"),
        ("bad.json", '{"name": 1}', 'bad.json: expected {"curves": [...]}'),
        ("bad.svg", "<svg><polyline points='0,0 1,1'></svg>", "bad.svg:1:"),
        ("bad.svg", "<svg><polyline points='0,0 1'/></svg>", "bad.svg:1: <polyline> number 1: points: an odd count"),
        ("bad.svg", "<svg><path class='curve' d='M0,0 A1,1 0 0 1 2,2'/></svg>", "bad.svg:1: <path> number 1: d: arc"),
        ("bad.svg", "<svg><g transform='spin(3)'><path d='M0,0 L1,1'/></g></svg>",
         "bad.svg:1: <g>: transform: unknown function 'spin'"),
        ("bad.svg", "<html><polyline points='0,0 1,1'/></html>", "bad.svg: not an SVG document"),
        ("bad.svg", "<svg><rect/></svg>", "bad.svg: no <polyline>"),
    ],
)
def test_a_malformed_file_is_a_one_line_data_error(tmp_path, name, text, message):
    good = write(tmp_path / ("good" + Path(name).suffix), {
        ".csv": "x,y\n0,0\n", ".json": '{"curves":[{"id":0,"points":[[0,0]]}]}',
        ".svg": "<svg><polyline class='curve' points='0,0'/></svg>",
    }[Path(name).suffix])
    bad = write(tmp_path / name, text)
    for args in ((good, bad), (bad, good)):
        result = diff(*args, code=1)
        assert result.stdout == ""
        assert result.stderr.startswith("spline-cli: error: ")
        assert message in result.stderr
        assert result.stderr.count("\n") == 1
        assert "Traceback" not in result.output


def test_an_svg_with_an_entity_declaration_is_refused_as_convert_refuses_it(tmp_path):
    good = converted(tmp_path, "good", POINTS, "svg")
    text = good.read_text()
    root = text.index("<svg")
    # an entity that reads a file (plain-text ones, as Illustrator writes, are read by both)
    bad = write(tmp_path / "bad.svg", text[:root] + '<!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/hostname">]>\n'
                + text[root:])
    refusal = "XML entity declarations are not allowed (<!ENTITY x ...>)"
    convert = run("convert", str(bad), code=1)
    assert f"{bad}: {refusal}" in convert.stderr
    for args in ((good, bad), (bad, good)):
        result = diff(*args, code=1)
        assert result.stdout == ""
        assert result.stderr.startswith(f"spline-cli: error: {bad}: {refusal}")
        assert result.stderr.count("\n") == 1


def test_a_file_without_an_output_extension_is_sniffed(tmp_path):
    expected = converted(tmp_path, "expected", POINTS, "json")
    actual = write(tmp_path / "actual.txt", expected.read_text())
    diff(expected, actual, code=0)


def test_comparing_different_formats_is_a_usage_error(tmp_path):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    actual = converted(tmp_path, "actual", POINTS, "json")
    result = diff(expected, actual, code=2)
    assert "cannot compare CSV" in result.stderr


@pytest.mark.parametrize("option", (["--rtol", "-1"], ["--atol", "nan"], ["--rtol", "x"], ["--bogus"]))
def test_bad_options_are_usage_errors(tmp_path, option):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    diff(expected, expected, *option, code=2)


def test_missing_arguments_are_a_usage_error(tmp_path):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    diff(expected, code=2)


def test_both_files_from_standard_input_is_a_usage_error():
    diff("-", "-", code=2)


# ---------------------------------------------------------------- the library


def test_the_comparison_is_usable_from_python(tmp_path):
    expected = diffing.parse_output(b"x,y\n0,0\n1,1\n", "a.csv", "csv")
    actual = diffing.parse_output(b"x,y\n0,0\n1,1.5\n", "b.csv", "csv")
    comparison = diffing.compare(expected, actual)
    assert not comparison.equal
    assert comparison.differing == 1 and comparison.compared == 4
    (difference,) = comparison.listed
    assert (difference.curve, difference.row, difference.column) == (0, 1, "y")
    assert (difference.expected, difference.actual, difference.line) == (1.0, 1.5, 3)
    assert comparison.largest == difference
    assert diffing.compare(expected, actual, atol=0.5).equal


# ---------------------------------------------------------------- numbers at the edges of JSON and CSV


def one_curve(value: str, key: str = "points") -> str:
    """A JSON output of one curve with ``value`` in points[1][1], or in speed[0]."""
    if key == "points":
        return '{"curves": [{"id": 0, "points": [[0, 0], [1, VALUE]]}]}'.replace("VALUE", value)
    return '{"curves": [{"id": 0, "points": [[0, 0], [1, 1]], "speed": [VALUE, 1]}]}'.replace("VALUE", value)


@pytest.mark.parametrize("value", ["1" * 5000, "-" + "9" * 400, "2" + "0" * 308, "1e400", "-1e99999999999",
                                   "1" * 400 + ".5"])
@pytest.mark.parametrize("key", ["points", "speed"])
def test_a_json_number_beyond_double_range_is_named_in_place_as_convert_names_it(tmp_path, value, key):
    good = write(tmp_path / "good.json", one_curve("1", key))
    bad = write(tmp_path / "bad.json", one_curve(value, key))
    where = "curves[0].points[1][1]" if key == "points" else "curves[0].speed[0]"
    message = f"spline-cli: error: {bad}: {where}: number out of range for double precision\n"
    for args in ((good, bad), (bad, good)):
        result = diff(*args, code=1)
        assert result.stdout == "" and result.stderr == message
    if key == "points":  # convert reads the same loader's numbers and says the same
        assert run("convert", str(bad), code=1).stderr == message


def test_the_largest_json_integers_within_double_range_are_compared_as_numbers(tmp_path):
    largest = int(1.7976931348623157e308)  # a 309-digit integer, exactly the largest double
    expected = write(tmp_path / "expected.json", one_curve(str(largest)))
    actual = write(tmp_path / "actual.json", one_curve("1.7976931348623157e308"))
    diff(expected, actual, code=0)
    diff(expected, write(tmp_path / "other.json", one_curve("1.7976931348623155e308")), code=1)


def test_a_json_id_beyond_double_range_is_bad_data(tmp_path):
    good = write(tmp_path / "good.json", '{"curves": [{"id": 0, "points": [[0, 0]]}]}')
    bad = write(tmp_path / "bad.json", '{"curves": [{"id": ' + "7" * 400 + ', "points": [[0, 0]]}]}')
    result = diff(good, bad, code=1)
    assert result.stderr == f"spline-cli: error: {bad}: curves[0].id: number out of range for double precision\n"


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_json_nan_and_infinity_literals_are_bad_data(tmp_path, literal):
    good = write(tmp_path / "good.json", one_curve("1"))
    bad = write(tmp_path / "bad.json", one_curve(literal))
    result = diff(good, bad, code=1)
    assert result.stderr == f"spline-cli: error: {bad}: JSON has {literal}, which is not a finite number\n"


@pytest.mark.parametrize("field", ["nan", "-inf", "Infinity", "1e309"])
def test_csv_nan_infinity_and_overflow_are_bad_data_with_line_and_column(tmp_path, field):
    good = write(tmp_path / "good.csv", "x,y\n0,0\n1,1\n")
    bad = write(tmp_path / "bad.csv", f"x,y\n0,0\n1,{field}\n")
    result = diff(good, bad, code=1)
    assert result.stderr.startswith(f"spline-cli: error: {bad}:3:2: ")
    assert repr(field) in result.stderr and result.stderr.count("\n") == 1


@pytest.mark.parametrize(("fmt", "zero", "negative_zero"), [
    ("json", one_curve("0"), one_curve("-0")),
    ("json", one_curve("0.0"), one_curve("-0.0")),
    ("csv", "x,y\n0,0.0\n", "x,y\n0,-0.0\n"),
])
def test_negative_zero_equals_zero(tmp_path, fmt, zero, negative_zero):
    # diff compares numbers: -0.0 == 0.0 (and the writers print -0.0 as 0.0)
    diff(write(tmp_path / f"zero.{fmt}", zero), write(tmp_path / f"negative.{fmt}", negative_zero), code=0)


@pytest.mark.parametrize("tiny", ["1e-400", "-2e-324"])
def test_a_number_that_underflows_to_zero_is_zero(tmp_path, tiny):
    diff(write(tmp_path / "zero.csv", "x,y\n0,0\n"), write(tmp_path / "tiny.csv", f"x,y\n0,{tiny}\n"), code=0)


# ---------------------------------------------------------------- CSV, a block at a time


def random_output(seed: int, labelled: bool) -> tuple[str, str]:
    """Two CSV outputs with some equal and some nudged values, curves of
    uneven lengths, a missing curve or row here and there (their
    comparison exercises every branch of the streamed comparison)."""
    rng = np.random.default_rng(seed)
    labels = ["a", "b", "c,d", "e\"f", "a long curve label of many bytes", "0"][: rng.integers(2, 7)] if labelled \
        else [None]
    texts = []
    for side in range(2):
        rows = ["curve,x,y,speed" if labelled else "x,y,speed"]
        for label in labels:
            if side == 1 and labelled and rng.random() < 0.15:
                continue  # a curve left out
            count = int(rng.integers(0, 40))
            values = np.round(rng.normal(size=(count, 3)) * 100, int(rng.integers(0, 17)))
            if side == 1:
                nudged = rng.random(values.shape) < 0.1
                values = np.where(nudged, values * (1 + 1e-12), values)
            field = csv_field(label) + "," if labelled else ""
            rows += [field + ",".join(repr(float(value)) for value in row) for row in values]
        texts.append("\n".join(rows) + "\n")
    return texts[0], texts[1]


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("block_bytes", [1, 64, 1 << 20])
def test_a_streamed_csv_comparison_is_the_comparison_in_memory(monkeypatch, seed, block_bytes):
    # blocks of one line, of a few lines and of the whole file; the record
    # parser (quotes, long labels) and numpy's path side by side
    expected, actual = random_output(seed, labelled=seed % 3 != 0)
    monkeypatch.setattr(outputs, "CSV_BLOCK_BYTES", block_bytes)
    monkeypatch.setattr(diffing, "BLOCK_ROWS", 3 if block_bytes == 1 else 1 << 13)
    streamed = diffing.compare_csv(*(outputs.CsvOutput(outputs.csv_blocks(io.BytesIO(text.encode())), name)
                                     for text, name in ((expected, "e.csv"), (actual, "a.csv"))),
                                   rtol=1e-13, listed=None)
    in_memory = diffing.compare(diffing.parse_output(expected.encode(), "e.csv", "csv"),
                                diffing.parse_output(actual.encode(), "a.csv", "csv"), rtol=1e-13, listed=None)
    assert streamed == in_memory


def test_differing_values_are_counted_as_numpy_counts_them(tmp_path):
    rng = np.random.default_rng(7)
    expected = rng.normal(size=(30000, 2)) * 1e3
    actual = expected * (1 + rng.choice([0.0, 1e-15, 1e-9], size=expected.shape))
    for name, values in (("expected", expected), ("actual", actual)):
        np.savetxt(tmp_path / f"{name}.csv", values, delimiter=",", header="x,y", comments="", fmt="%.17g")
    out = diff(tmp_path / "expected.csv", tmp_path / "actual.csv", "--rtol", "1e-12", code=1).stdout
    reference = np.count_nonzero(np.abs(actual - expected) > 1e-12 * np.abs(expected))
    assert f"{reference} of 60000 compared values differ" in out
    first_row = int(np.flatnonzero((np.abs(actual - expected) > 1e-12 * np.abs(expected)).any(axis=1))[0])
    assert f"curve 0, row {first_row} (line {first_row + 2}), column" in out


def test_a_difference_far_into_a_large_csv_names_its_line(tmp_path):
    rows = "".join(f"{i},{i * 0.5!r}\n" for i in range(200_000))
    expected = write(tmp_path / "expected.csv", "x,y\n" + rows)
    changed = rows.replace("\n187654,93827.0\n", "\n187654,93827.25\n")
    assert changed != rows
    actual = write(tmp_path / "actual.csv", "x,y\n" + changed)
    out = diff(expected, actual, code=1).stdout
    assert "curve 0, row 187654 (line 187656), column y: expected 93827.0, actual 93827.25" in out


def test_comparing_large_csvs_takes_the_memory_of_a_block(tmp_path):
    rows = "".join(f"{i},{i / 7!r}\n" for i in range(250_000))
    expected = write(tmp_path / "expected.csv", "x,y\n" + rows)
    actual = write(tmp_path / "actual.csv", "x,y\n" + rows.replace("\n249999,", "\n249999.5,"))
    both = expected.stat().st_size + actual.stat().st_size  # 11.6 MB; their floats another 8 MB
    tracemalloc.start()
    try:
        _, _, comparison = diffing.diff_files(str(expected), str(actual))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert (comparison.differing, comparison.compared) == (1, 500_000)
    assert peak < both / 2 and peak < 32 * outputs.CSV_BLOCK_BYTES, f"{peak / 1e6:.1f} MB"


@pytest.mark.parametrize("text", [
    "curve,x,y\r\na,0,0\r\na,1,1\r\nb,2,2\r\n",  # CRLF
    "curve,x,y\na,0,0\n\na,1,1\n \nb,2,2",  # blank lines and no final newline
    'curve,x,y\n"a",0,0\na,1,1\n"b",2,2\n',  # quoted labels
    "\ufeffcurve,x,y\na, 0 ,0\na,1,+1\nb,2.,2e0\n",  # a BOM, spaces and other spellings of numbers
])
def test_every_spelling_of_a_csv_compares_by_its_values(tmp_path, text):
    plain = write(tmp_path / "plain.csv", "curve,x,y\na,0,0\na,1,1\nb,2,2\n")
    diff(plain, write(tmp_path / "other.csv", text), code=0)


def test_a_label_split_over_lines_is_one_label(tmp_path):
    expected = write(tmp_path / "expected.csv", 'curve,x,y\n"one\nlabel",0,0\n"one\nlabel",1,1\nb,0,0\n')
    actual = write(tmp_path / "actual.csv", 'curve,x,y\n"one\nlabel",0,0\n"one\nlabel",1,2\nb,0,0\n')
    out = diff(expected, actual, code=1).stdout
    assert "curve 0 ('one\\nlabel'), row 1 (line 4), column y: expected 1.0, actual 2.0" in out


# ---------------------------------------------------------------- standard output


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("folders", [False, True])
def test_a_report_to_a_full_disk_is_bad_data_in_one_line(tmp_path, folders):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    actual = converted(tmp_path, "actual", POINTS_NUDGED, "csv")
    if folders:
        for name, path in (("expected", expected), ("actual", actual)):
            (tmp_path / f"{name}-folder").mkdir()
            path.rename(tmp_path / f"{name}-folder" / "pts.csv")
        expected, actual = tmp_path / "expected-folder", tmp_path / "actual-folder"
    command = [str(CONSOLE_SCRIPT), "diff", str(expected), str(actual)]
    with open("/dev/full", "wb") as full:
        completed = subprocess.run(command, stdout=full, stderr=subprocess.PIPE, timeout=60, check=False)
    assert completed.returncode == 1
    assert completed.stderr == b"spline-cli: error: cannot write to standard output: No space left on device\n"
    with open("/dev/full", "wb") as full:  # nothing to report: nothing written, equal
        same = subprocess.run([str(CONSOLE_SCRIPT), "diff", str(expected), str(expected)], stdout=full,
                              stderr=subprocess.PIPE, timeout=60, check=False)
    assert (same.returncode, same.stderr) == (0, b"")


def test_json_keys_shorter_than_the_points_are_compared_as_far_as_they_go(tmp_path):
    expected = write(tmp_path / "expected.json", '{"curves": [{"id": 0, "points": [[0, 0], [1, 1], [2, 2]],'
                                                 ' "speed": [1, 1]}]}')
    actual = write(tmp_path / "actual.json", '{"curves": [{"id": 0, "points": [[0, 0], [1, 1], [2, 2.5]],'
                                             ' "speed": [1, 1.5]}]}')
    out = diff(expected, actual, code=1).stdout
    lines = out.splitlines()
    # row by row: speed's row 1 before y's row 2; 6 point values and 2 speeds compared
    assert lines[1] == "  curve 0, row 1, column speed: expected 1.0, actual 1.5 (deviation 0.5)"
    assert lines[2] == "  curve 0, row 2, column y: expected 2.0, actual 2.5 (deviation 0.5)"
    assert "largest deviation: 0.5, relative 0.5 at curve 0, row 1, column speed" in out
    assert "2 of 8 compared values differ" in out


@pytest.mark.parametrize("folders", [False, True])
def test_a_closed_standard_output_matters_only_when_there_is_a_report(tmp_path, folders):
    expected = converted(tmp_path, "expected", POINTS, "csv")
    actual = converted(tmp_path, "actual", POINTS_NUDGED, "csv")
    if folders:
        for name, path in (("expected", expected), ("actual", actual)):
            (tmp_path / f"{name}-folder").mkdir()
            path.rename(tmp_path / f"{name}-folder" / "pts.csv")
        expected, actual = tmp_path / "expected-folder", tmp_path / "actual-folder"

    def closed(left: Path, right: Path) -> subprocess.CompletedProcess:
        return subprocess.run(["sh", "-c", f'"{CONSOLE_SCRIPT}" diff "{left}" "{right}" >&-'], capture_output=True,
                              timeout=60, check=False)

    same = closed(expected, expected)
    assert (same.returncode, same.stderr) == (0, b"")
    different = closed(expected, actual)
    assert (different.returncode, different.stderr) == (1, b"spline-cli: error: cannot write to standard output:"
                                                            b" it is closed\n")


def test_a_deviation_beyond_double_range_is_shown_exactly_and_is_the_largest(tmp_path):
    """1.7e308 against -1.7e308 differ by 3.4e308, which no double holds:
    the report shows it (not inf), and it outranks every finite deviation
    in the same file, also a second overflowing one that is smaller."""
    expected = write(tmp_path / "expected.csv", "x,y\n1.7e308,0\n1,1\n1e308,2\n")
    actual = write(tmp_path / "actual.csv", "x,y\n-1.7e308,0\n1e308,1\n-1e308,2\n")
    lines = diff(expected, actual, code=1).stdout.splitlines()
    assert lines[1].endswith("expected 1.7e+308, actual -1.7e+308 (deviation 3.4e+308)")
    assert lines[2].endswith("expected 1.0, actual 1e+308 (deviation 1e+308)")
    assert lines[3].endswith("expected 1e+308, actual -1e+308 (deviation 2e+308)")
    assert lines[4].startswith("  largest deviation: 3.4e+308, relative 2 at curve 0, row 0 (line 2), column x")
    assert "inf" not in "\n".join(lines)
