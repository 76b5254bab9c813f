"""Errors and exit codes (docs/reference.md section 7).

Every failing run is made with ``-o out.csv`` pointing at an existing file:
it must stay byte-identical, and no temporary file may be left beside it.
Bad data (1) gives exactly one line on stderr naming the file, line and
column where there is one; bad usage (2) gives click's usage message.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from spline_cli.cli.app import cli

PRECIOUS = b"an existing output file\nthat a failed run must not touch\n"
TYPES = ("hermite", "cardinal", "catmull-rom", "bspline", "polynomial", "linear")
ENDS = ("open", "double", "clamped", "closed")
CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")


def minimum_points(curve_type: str, ends: str) -> int:
    """docs/reference.md section 3: 2 points, 4 for open cardinal / catmull-rom / bspline, 3 for closed."""
    if ends == "closed":
        return 3
    if ends == "open" and curve_type in ("cardinal", "catmull-rom", "bspline"):
        return 4
    return 2


def hermite_csv(count: int) -> str:
    return "x,y,dx,dy\n" + "".join(f"{i},{i % 2},1,0\n" for i in range(count))


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A directory holding only an existing out.csv; the test runs inside it."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out.csv").write_bytes(PRECIOUS)
    return tmp_path


def put(name: str, content: str | bytes) -> str:
    data = content.encode() if isinstance(content, str) else content
    Path(name).write_bytes(data)
    return name


def fails(*args: str, code: int, stdin: str | bytes | None = None):
    """Run ``spline-cli convert ARGS -o out.csv``; check that it failed with
    ``code`` and that out.csv and the directory are as they were."""
    before = sorted(os.listdir("."))
    result = CliRunner().invoke(cli, ["convert", "-o", "out.csv", *args], input=stdin,
                                catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, result.output
    assert Path("out.csv").read_bytes() == PRECIOUS
    assert sorted(os.listdir(".")) == before, "temporary or partial files left behind"
    assert result.stdout == ""
    assert "Traceback" not in result.stderr
    return result


def data_error(*args: str, stdin: str | bytes | None = None) -> str:
    """Exit code 1 and exactly one line on stderr; that line is returned."""
    result = fails(*args, code=1, stdin=stdin)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("spline-cli: error: ")
    return lines[0]


def usage_error(*args: str, stdin: str | bytes | None = None) -> str:
    """Exit code 2 with click's usage message; the stderr text is returned."""
    result = fails(*args, code=2, stdin=stdin)
    assert result.stderr.startswith("Usage: spline-cli convert [OPTIONS] [INPUTS]...\n")
    assert "Error: " in result.stderr
    return result.stderr


# ---------------------------------------------------------------- unreadable input (1, not 2)


def test_missing_input_file_is_bad_data(workdir):
    assert data_error("missing.csv") == "spline-cli: error: missing.csv: cannot read input: No such file or directory"


def test_first_row_with_a_typo_is_a_non_numeric_value_not_a_header(workdir):
    put("pts.csv", "0,o\n1,1\n")
    assert data_error("pts.csv") == "spline-cli: error: pts.csv:1:2: not a number: 'o'"


def test_directory_as_input_is_bad_data(workdir):
    os.mkdir("folder")
    assert data_error("folder").startswith("spline-cli: error: folder: cannot read input: ")


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads every file")
def test_unreadable_input_file_is_bad_data(workdir):
    put("secret.csv", "0 0\n1 1\n")
    os.chmod("secret.csv", 0)
    assert data_error("secret.csv") == "spline-cli: error: secret.csv: cannot read input: Permission denied"


def test_missing_input_among_good_ones_writes_nothing(workdir):
    put("good.csv", "0 0\n1 1\n")
    assert "missing.csv: cannot read input" in data_error("good.csv", "missing.csv")


@pytest.mark.parametrize(
    ("data", "fragment"),
    [(b"\xff\xfex\x00,\x00y\x00", "pts.csv: input is UTF-16"),
     (b"x,y\n0,0\n1,\xe9\n", "pts.csv:3: input is not valid UTF-8"),
     (b"x,y\n0,0\n\x00\x01\n", "pts.csv:3: NUL byte")],
    ids=["utf16", "latin1", "binary"],
)
def test_input_that_is_not_utf8_text_is_bad_data(workdir, data, fragment):
    put("pts.csv", data)
    assert fragment in data_error("pts.csv")


@pytest.mark.parametrize("stdin", ["", "\n\n\n", "# nothing here\n", "x,y\n"],
                         ids=["empty", "blank", "comment", "header"])
def test_input_without_points_is_bad_data(workdir, stdin):
    assert data_error(stdin=stdin).startswith("spline-cli: error: <stdin>: no points")


# ---------------------------------------------------------------- malformed rows and values


def test_malformed_row_names_file_and_line(workdir):
    put("pts.csv", "x,y\n0,0\n1,1\n\n# comment\n2,2,2\n")
    assert data_error("pts.csv") == "spline-cli: error: pts.csv:6: expected 2 fields, found 3"


def test_short_row_names_file_and_line(workdir):
    put("pts.csv", "0 0\n1 1\n2\n")
    assert data_error("pts.csv") == "spline-cli: error: pts.csv:3: expected 2 fields, found 1"


@pytest.mark.parametrize(
    ("row", "message"),
    [("1,abc", "3:2: not a number: 'abc'"), ("x1,1", "3:1: not a number: 'x1'"), ("1,", "3:2: empty value"),
     ("1,2..5", "3:2: not a number: '2..5'"), ("1,0x10", "3:2: not a number: '0x10'")],
)
def test_non_numeric_value_names_line_and_column(workdir, row, message):
    put("pts.csv", f"x,y\n0,0\n{row}\n2,2\n")
    assert data_error("pts.csv") == f"spline-cli: error: pts.csv:{message}"


def test_non_numeric_value_column_is_the_field_position_in_the_row(workdir):
    put("pts.csv", "id;y;x\na;0;0\na;1;one\n")
    assert data_error("pts.csv") == "spline-cli: error: pts.csv:3:3: not a number: 'one'"


@pytest.mark.parametrize(
    ("field", "fragment"),
    [("nan", "not a finite number: 'nan'"), ("NaN", "not a finite number"), ("inf", "not a finite number"),
     ("-Infinity", "not a finite number"), ("1e400", "number out of range for double precision: '1e400'"),
     ("-1e309", "number out of range")],
)
def test_non_finite_value_names_line_and_column(workdir, field, fragment):
    put("pts.txt", f"0 0\n1 1\n2 {field}\n")
    line = data_error("pts.txt")
    assert line.startswith("spline-cli: error: pts.txt:3:2: ")
    assert fragment in line


def test_stdin_errors_are_located_in_stdin(workdir):
    assert data_error(stdin="0\t0\n1\tq\n") == "spline-cli: error: <stdin>:2:2: not a number: 'q'"


# ---------------------------------------------------------------- JSON


@pytest.mark.parametrize(
    ("text", "fragment"),
    [("[[0, 0], [1, NaN]]", "NaN"), ("[[0, 0], [Infinity, 1]]", "Infinity"),
     ("[[0, 0], [1, 1e400]]", "points[1][1]: number out of range for double precision")],
)
def test_non_finite_json_value_is_bad_data(workdir, text, fragment):
    put("pts.json", text)
    line = data_error("pts.json")
    assert line.startswith("spline-cli: error: pts.json: ")
    assert fragment in line


def test_invalid_json_names_line_and_column(workdir):
    put("pts.json", '{"points": [\n  [0, 0],\n  [1, 1],\n]}\n')
    assert data_error("pts.json").startswith("spline-cli: error: pts.json:4:1: invalid JSON: ")


@pytest.mark.parametrize(
    ("text", "fragment"),
    [('{"pts": [[0, 0], [1, 1]]}', 'expected a list of points or an object with "points" or "curves"'),
     ("42", "expected a list of points or an object, got a number"),
     ('{"curves": [{"id": "a"}]}', 'curves[0]: missing "points"'),
     ('{"curves": [{"points": [[0, 0], [1, 1]]}, {"points": [[0, 0], [1]]}]}', "curves[1].points[1]: expected 2"),
     ('[[0, 0], ["1", 1]]', "points[1][0]: expected a number, got a string"),
     ('{"points": [[0, 0], [1, 1]], "tangents": [[0, 0]]}', "tangents: 1 tangents of 2 numbers for 2 points")],
)
def test_wrong_json_shape_is_bad_data(workdir, text, fragment):
    put("pts.json", text)
    line = data_error("pts.json")
    assert line.startswith("spline-cli: error: pts.json: ")
    assert fragment in line


def test_json_integer_beyond_double_range_is_bad_data(workdir):
    put("pts.json", "[[0, 0], [1" + "0" * 400 + ", 1]]")
    assert data_error("pts.json") == (
        "spline-cli: error: pts.json: points[1][0]: number out of range for double precision")


@pytest.mark.parametrize(
    ("option", "fragment"),
    [('"type": "spiral"', "unknown curve type 'spiral'"), ('"ends": "loose"', "unknown end policy 'loose'"),
     ('"samples": 0', "samples: expected a whole number >= 1"), ('"samples": 2.5', "samples: expected a whole number"),
     ('"tension": "high"', "tension: expected a finite number"),
     ('"tension": 1' + "0" * 400, "tension: expected a finite number"),
     ('"alpha": 1' + "0" * 400, "alpha: expected a finite number"), ('"alpha": 3', "alpha: must be between 0 and 1")],
)
def test_bad_per_curve_json_option_is_bad_data(workdir, option, fragment):
    stdin = '{"curves": [{"id": "a", "points": [[0, 0], [1, 1]], ' + option + "}]}"
    line = data_error(stdin=stdin)
    assert line.startswith("spline-cli: error: <stdin>: ")
    assert fragment in line


# ---------------------------------------------------------------- too few points, for every type and policy


@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("curve_type", TYPES)
def test_too_few_points_is_bad_data(workdir, curve_type, ends):
    if curve_type == "polynomial" and ends == "closed":
        pytest.skip("polynomial refuses closed whatever the number of points")
    needed = minimum_points(curve_type, ends)
    put("pts.csv", hermite_csv(needed - 1))
    line = data_error("pts.csv", "-t", curve_type, "-e", ends)
    assert line == (f"spline-cli: error: pts.csv:2: {curve_type} with --ends {ends}"
                    f" needs at least {needed} points, got {needed - 1}")


@pytest.mark.parametrize("ends", ENDS)
@pytest.mark.parametrize("curve_type", TYPES)
def test_the_minimum_number_of_points_is_enough(tmp_path, curve_type, ends):
    if curve_type == "polynomial" and ends == "closed":
        pytest.skip("polynomial refuses closed whatever the number of points")
    source = tmp_path / "pts.csv"
    source.write_text(hermite_csv(minimum_points(curve_type, ends)))
    result = CliRunner().invoke(cli, ["convert", str(source), "-t", curve_type, "-e", ends, "-n", "4"],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    rows = result.stdout.splitlines()[1:]
    assert len(rows) >= 4 + 1 and (len(rows) - 1) % 4 == 0


def test_too_few_points_in_a_later_curve_names_that_curve_and_its_line(workdir):
    put("pts.csv", "0 0\n1 1\n2 0\n3 1\n\n# second curve\n5 5\n6 6\n")
    assert data_error("pts.csv", "-e", "open") == (
        "spline-cli: error: pts.csv:7: curve 1: cardinal with --ends open needs at least 4 points, got 2")


def test_too_few_points_from_json_names_the_curve_id(workdir):
    stdin = json.dumps({"curves": [{"id": "big", "points": [[0, 0], [1, 1], [2, 2]]},
                                   {"id": "tiny", "points": [[0, 0]]}]})
    assert data_error(stdin=stdin) == (
        "spline-cli: error: <stdin>: curve 'tiny': cardinal with --ends clamped needs at least 2 points, got 1")


def test_too_few_points_for_an_ends_given_in_json(workdir):
    stdin = json.dumps({"curves": [{"points": [[0, 0], [1, 1]], "type": "bspline", "ends": "open"}]})
    assert "bspline with --ends open needs at least 4 points, got 2" in data_error(stdin=stdin)


# ---------------------------------------------------------------- hermite tangents, polynomial closed


def test_hermite_without_tangent_columns_is_bad_data(workdir):
    put("pts.csv", "x,y\n0,0\n1,1\n2,0\n")
    line = data_error("pts.csv", "-t", "hermite")
    assert line.startswith("spline-cli: error: pts.csv:2: hermite needs tangents")


def test_hermite_without_tangents_in_json_is_bad_data(workdir):
    assert "hermite needs tangents" in data_error("-t", "hermite", stdin="[[0, 0], [1, 1], [2, 0]]")


def test_hermite_json_curve_without_tangents_is_bad_data(workdir):
    stdin = '{"curves": [{"points": [[0, 0], [1, 1]], "type": "hermite"}]}'
    assert "hermite needs tangents" in data_error(stdin=stdin)


def test_headerless_hermite_with_only_coordinates_is_bad_data(workdir):
    line = data_error("-t", "hermite", stdin="0 0\n1 1\n")
    assert line.startswith("spline-cli: error: <stdin>:1: hermite without a header needs coordinates then")


@pytest.mark.parametrize("count", [3, 5])
def test_polynomial_with_closed_is_bad_data(workdir, count):
    put("pts.csv", hermite_csv(count))
    line = data_error("pts.csv", "-t", "polynomial", "-e", "closed")
    assert line.startswith("spline-cli: error: pts.csv:2: polynomial cannot be closed")


def test_polynomial_closed_from_json_options_is_bad_data(workdir):
    stdin = '{"curves": [{"points": [[0, 0], [1, 1], [2, 0]], "type": "polynomial", "ends": "closed"}]}'
    assert "polynomial cannot be closed" in data_error(stdin=stdin)


# ---------------------------------------------------------------- other bad data


def test_curves_with_different_dimensions_are_bad_data(workdir):
    put("flat.csv", "0 0\n1 1\n")
    put("deep.csv", "0 0 0\n1 1 1\n")
    assert "different numbers of coordinates" in data_error("flat.csv", "deep.csv")


def test_curve_leaving_double_range_in_a_late_segment_leaves_the_output_alone(workdir):
    from spline_cli.model.numerics import near_the_top

    rows = "".join(f"{i},0,1,0\n" for i in range(6000))
    put("far.csv", "x,y,dx,dy\n" + rows + "1.7e308,0,1e308,0\n1.7e308,1,-1e308,0\n")
    assert data_error("far.csv", "-t", "hermite") == (
        f"spline-cli: error: far.csv:2: {near_the_top('hermite')}")


def test_too_many_samples_is_refused(workdir):
    assert "raise --max-samples" in data_error("--max-samples", "10", stdin="0 0\n1 1\n")


def test_output_into_a_missing_directory_is_bad_data(workdir):
    result = CliRunner().invoke(cli, ["convert", "-o", "nowhere/out.csv"], input="0 0\n1 1\n", prog_name="spline-cli")
    assert result.exit_code == 1
    assert result.stderr.startswith("spline-cli: error: cannot write nowhere/out.csv: ")
    assert sorted(os.listdir(".")) == ["out.csv"]


# ---------------------------------------------------------------- bad usage (2)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [(("--samples", "0"), "'-n' / '--samples': 0 is not in the range 1<=x<=1000000000"),
     (("-n", "-3"), "--samples"),
     (("--samples", "many"), "'many' is not a valid integer"),
     (("--tension", "nan"), "'--tension': 'nan' is not a finite number"),
     (("--tension", "inf"), "not a finite number"),
     (("--tension", "tight"), "'tight' is not a number"),
     (("--alpha", "2"), "'--alpha': '2' is not in the range 0<=x<=1."),
     (("--alpha", "nan"), "not a finite number"),
     (("--type", "spiral"), "'spiral' is not one of"),
     (("--ends", "loose"), "'loose' is not one of"),
     (("--precision", "-1"), "--precision"),
     (("--precision", "18"), "--precision"),
     (("--from", "xml"), "'xml' is not one of"),
     (("--to", "gif"), "'gif' is not one of"),
     (("--show", "handles"), "unknown overlay 'handles'"),
     (("--max-samples", "0"), "--max-samples")],
)
def test_bad_option_value_is_bad_usage(workdir, args, fragment):
    put("pts.csv", "0 0\n1 1\n")
    text = usage_error("pts.csv", *args)
    assert "Error: Invalid value for " in text
    assert fragment in text


def test_unknown_option_is_bad_usage(workdir):
    put("pts.csv", "0 0\n1 1\n")
    message = usage_error("pts.csv", "--bogus")
    assert "Error: No such option" in message and "--bogus" in message


def test_option_without_its_value_is_bad_usage(workdir):
    # click reports this one without the usage lines
    result = fails("--samples", code=2, stdin="0 0\n1 1\n")
    assert result.stderr.endswith("Error: Option '--samples' requires an argument.\n")


def test_unknown_command_is_bad_usage():
    result = CliRunner().invoke(cli, ["frobnicate"], prog_name="spline-cli")
    assert result.exit_code == 2
    assert "No such command 'frobnicate'" in result.stderr


def test_output_that_is_also_the_input_is_bad_usage(workdir):
    result = CliRunner().invoke(cli, ["convert", "out.csv", "-o", "out.csv"], prog_name="spline-cli")
    assert result.exit_code == 2
    assert "also an input" in result.stderr
    assert Path("out.csv").read_bytes() == PRECIOUS


# ---------------------------------------------------------------- atomic output


def test_failure_while_writing_leaves_the_existing_file_and_no_temporary(workdir, monkeypatch):
    from spline_cli.common.errors import DataError
    from spline_cli.pipeline import convert as pipeline

    def half_written(stream, sampled, fmt, options):
        stream.write(b"x,y\n0.0,0.0\n")
        raise DataError("the disk is full")

    monkeypatch.setattr(pipeline, "write_sampled", half_written)
    assert data_error(stdin="0 0\n1 1\n") == "spline-cli: error: the disk is full"


def test_unexpected_failure_while_writing_is_an_internal_error_without_traceback(workdir, monkeypatch):
    from spline_cli.pipeline import convert as pipeline

    def broken(stream, sampled, fmt, options):
        stream.write(b"x,y\n")
        raise ZeroDivisionError("oops")

    monkeypatch.setattr(pipeline, "write_sampled", broken)
    result = fails(code=3, stdin="0 0\n1 1\n")
    assert result.stderr.splitlines() == [
        "spline-cli: internal error: ZeroDivisionError: oops (please report it; --debug shows the traceback)"]


def test_interrupt_while_writing_leaves_the_existing_file_and_no_temporary(workdir, monkeypatch):
    from spline_cli.pipeline import convert as pipeline

    def interrupted(stream, sampled, fmt, options):
        stream.write(b"x,y\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "write_sampled", interrupted)
    result = fails(code=130, stdin="0 0\n1 1\n")
    assert result.stderr == "spline-cli: interrupted\n"


def test_out_dir_failure_leaves_that_inputs_existing_output_alone(workdir):
    os.mkdir("build")
    Path("build/bad.csv").write_bytes(PRECIOUS)
    put("bad.csv", "0 0\n1 oops\n")
    put("good.csv", "0 0\n1 1\n")
    result = CliRunner().invoke(cli, ["convert", "--out-dir", "build", "bad.csv", "good.csv"], prog_name="spline-cli")
    assert result.exit_code == 1
    assert result.stderr == "spline-cli: error: bad.csv:2:2: not a number: 'oops'\n"
    assert Path("build/bad.csv").read_bytes() == PRECIOUS
    assert sorted(os.listdir("build")) == ["bad.csv", "good.csv"]


# ---------------------------------------------------------------- the real program


@pytest.mark.parametrize(
    ("args", "stdin", "code", "message"),
    [(["missing.csv"], b"", 1, "spline-cli: error: missing.csv: cannot read input: No such file or directory"),
     ([], b"x,y\n0,0\n1,abc\n", 1, "spline-cli: error: <stdin>:3:2: not a number: 'abc'"),
     ([], b"x,y\n0,0\n1,nan\n", 1, "spline-cli: error: <stdin>:3:2: not a finite number: 'nan'"),
     ([], b'{"pts": []}', 1, 'spline-cli: error: <stdin>: expected a list of points or an object with "points" or'
                             ' "curves"'),
     (["-e", "open"], b"0 0\n1 1\n", 1,
      "spline-cli: error: <stdin>:1: cardinal with --ends open needs at least 4 points, got 2"),
     (["-t", "hermite"], b"x,y\n0,0\n1,1\n", 1,
      "spline-cli: error: <stdin>:2: hermite needs tangents (dx, dy columns, --tangent-columns,"
      " or a JSON \"tangents\" list)"),
     (["-t", "polynomial", "-e", "closed"], b"0 0\n1 1\n2 0\n", 1,
      "spline-cli: error: <stdin>:1: polynomial cannot be closed: the direct approach has no loop"
      " (use another --ends)"),
     (["--samples", "0"], b"0 0\n1 1\n", 2,
      "Error: Invalid value for '-n' / '--samples': 0 is not in the range 1<=x<=1000000000."),
     (["--tension", "nan"], b"0 0\n1 1\n", 2, "Error: Invalid value for '--tension': 'nan' is not a finite number"),
     (["--qqqqqqqq"], b"0 0\n1 1\n", 2, "Error: No such option")],
    ids=["missing-file", "non-numeric", "nan", "json-shape", "too-few", "no-tangents", "polynomial-closed",
         "samples-0", "tension-nan", "unknown-option"],
)
def test_console_script_exit_codes_and_messages(tmp_path, args, stdin, code, message):
    (tmp_path / "out.csv").write_bytes(PRECIOUS)
    completed = subprocess.run([str(CONSOLE_SCRIPT), "convert", *args, "-o", "out.csv"], input=stdin,
                               capture_output=True, cwd=tmp_path, timeout=60, check=False)
    stderr = completed.stderr.decode()
    assert completed.returncode == code, stderr
    assert completed.stdout == b""
    assert "Traceback" not in stderr
    if code == 1:
        assert stderr == message + "\n"
    else:
        assert stderr.startswith("Usage: spline-cli convert [OPTIONS] [INPUTS]...\n")
        last = stderr.splitlines()[-1]  # click's own wording, which varies a little between versions
        assert last.startswith(message), last
        assert "--qqqqqqqq" in last or "No such option" not in message, last
    assert (tmp_path / "out.csv").read_bytes() == PRECIOUS
    assert os.listdir(tmp_path) == ["out.csv"]


def run_shell(command: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(["sh", "-c", command], capture_output=True, cwd=cwd, timeout=60, check=False,
                          env={**os.environ, "SPLINE_CLI": str(CONSOLE_SCRIPT)})


def test_closed_standard_input_is_bad_data(tmp_path):
    completed = run_shell('"$SPLINE_CLI" convert <&-', tmp_path)
    assert completed.returncode == 1
    assert completed.stderr == b"spline-cli: error: <stdin>: cannot read input: standard input is closed\n"


def test_closed_standard_output_is_bad_data(tmp_path):
    completed = run_shell('printf "0 0\\n1 1\\n" | "$SPLINE_CLI" convert >&-', tmp_path)
    assert completed.returncode == 1
    assert completed.stderr == b"spline-cli: error: cannot write to standard output: it is closed\n"


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_full_standard_output_is_bad_data(tmp_path):
    completed = run_shell('printf "0 0\\n1 1\\n" | "$SPLINE_CLI" convert > /dev/full', tmp_path)
    assert completed.returncode == 1
    assert completed.stderr == b"spline-cli: error: cannot write to standard output: No space left on device\n"


#: Every command and the group's own output, each writing something to standard output.
STDOUT_COMMANDS = {
    "convert": '"$SPLINE_CLI" convert pts.txt',
    "info": '"$SPLINE_CLI" info pts.txt',
    "info-json": '"$SPLINE_CLI" info --json pts.txt',
    "diff": '"$SPLINE_CLI" diff a.csv b.csv',
    "help": '"$SPLINE_CLI" --help',
    "convert-help": '"$SPLINE_CLI" convert --help',
    "version": '"$SPLINE_CLI" --version',
    "completion": '_SPLINE_CLI_COMPLETE=bash_source "$SPLINE_CLI"',
}


@pytest.fixture()
def stdout_inputs(tmp_path: Path) -> Path:
    (tmp_path / "pts.txt").write_text("0 0\n1 1\n2 0\n")
    (tmp_path / "a.csv").write_text("x,y\n0.0,0.0\n1.0,1.0\n")
    (tmp_path / "b.csv").write_text("x,y\n0.0,0.0\n1.0,1.5\n")
    return tmp_path


@pytest.mark.parametrize("command", list(STDOUT_COMMANDS))
def test_every_command_writes_its_output_to_a_working_standard_output(stdout_inputs, command):
    completed = run_shell(STDOUT_COMMANDS[command], stdout_inputs)
    assert completed.returncode == (1 if command == "diff" else 0), completed.stderr  # diff: the files differ
    assert completed.stdout and completed.stderr == b""


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("command", list(STDOUT_COMMANDS))
def test_every_command_reports_a_full_standard_output_in_one_line(stdout_inputs, command):
    completed = run_shell(STDOUT_COMMANDS[command] + " > /dev/full", stdout_inputs)
    assert completed.returncode == 1
    assert completed.stderr == b"spline-cli: error: cannot write to standard output: No space left on device\n"


@pytest.mark.parametrize("command", list(STDOUT_COMMANDS))
def test_every_command_reports_a_closed_standard_output_instead_of_losing_its_output(stdout_inputs, command):
    completed = run_shell(STDOUT_COMMANDS[command] + " >&-", stdout_inputs)
    assert completed.returncode == 1
    assert completed.stderr == b"spline-cli: error: cannot write to standard output: it is closed\n"


def test_a_closed_standard_output_does_not_stop_a_conversion_to_a_file(stdout_inputs):
    completed = run_shell('"$SPLINE_CLI" convert pts.txt -o out.csv >&-', stdout_inputs)
    assert (completed.returncode, completed.stderr) == (0, b"")
    assert (stdout_inputs / "out.csv").read_text().startswith("x,y\n0.0,0.0\n")
