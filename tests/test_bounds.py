"""Bounded options, finite curves near the top of double range, and file
names as the shell shows them (issue 12; docs/reference.md sections 7 and 8).

The option walk reads every command's options from click's own command
objects, so an option added later is walked too: whatever value it is given,
a run ends with 0, 1 or 2 and short lines on stderr, never exit 3 or a
traceback.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import click
import numpy as np
import pytest
from click.testing import CliRunner

from spline_cli.cli.app import cli
from spline_cli.common.errors import printable, shortened
from spline_cli.common.names import PIXELS_RANGE

#: Every command, as click builds it (the group imports each one's module on first use).
COMMANDS = {name: cli.get_command(click.Context(cli), name) for name in cli.list_commands(click.Context(cli))}

DIGITS_400 = "1" + "0" * 400
#: Huge, tiny, negative, not a number, infinite and 400-digit values (and 5,000 digits: past int()'s limit).
HOSTILE = ("1e400", "-1e400", DIGITS_400, "-" + DIGITS_400, "9" * 5000, "1.7976931348623157e308", "5e-324",
           "1e-320", "-1", "0", "nan", "inf", "-inf", str(2**63), "3,1" + "0" * 400)
#: A line on stderr, however long the value it quotes, stays about this short.
LONGEST_LINE = 300
POINTS = "x,y\n0,0\n1,2\n3,1\n4,3\n"


def valued_options(command: click.Command) -> list[click.Option]:
    """The options of a command that take a value (no flags, no --help)."""
    return [param for param in command.params
            if isinstance(param, click.Option) and not param.is_flag and not param.count]


def long_name(option: click.Option) -> str:
    return max(option.opts, key=len)


def run(args: list[str]):
    return CliRunner().invoke(cli, args, prog_name="spline-cli")


def check_outcome(result, args: list[str], names_a_file: bool = False) -> None:
    """Exit 0, 1 or 2, no traceback; short lines, except that a file name is shown whole (as the shell would)."""
    shown = " ".join(arg if len(arg) < 60 else shortened(arg) for arg in args)
    assert result.exit_code in (0, 1, 2), f"{shown}: exit {result.exit_code}: {result.stderr[:500]}"
    assert result.exception is None or isinstance(result.exception, SystemExit), shown
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr, shown
    for line in result.stderr.splitlines() if not names_a_file else ():
        assert len(line) <= LONGEST_LINE, f"{shown}: a line of {len(line)} characters: {line[:200]}..."


def command_runs(name: str) -> list[list[str]]:
    """The argument lists one option value is tried in, per command."""
    if name == "convert":
        return [["convert", "pts.csv", "--to", "csv"], ["convert", "pts.csv", "-o", "out.svg"],
                ["convert", "pts.csv", "-o", "out.png"]]
    if name == "info":
        return [["info", "pts.csv"], ["info", "pts.csv", "--json"]]
    if name == "fit":
        return [["fit", "pts.csv", "--tolerance", "0.1", "--to", "csv"],
                ["fit", "pts.csv", "--tolerance", "0.1", "-o", "out.svg"]]
    return [["diff", "pts.csv", "same.csv"]]


@pytest.fixture
def inputs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "pts.csv").write_text(POINTS)
    (tmp_path / "same.csv").write_text(POINTS)
    return tmp_path


def test_the_walk_covers_every_numeric_option_of_every_command() -> None:
    """The walk below is not vacuous: the options issue 12 names are among those it reads from click."""
    walked = {long_name(option) for command in COMMANDS.values() for option in valued_options(command)}
    named = {"--samples", "--width", "--height", "--stroke-width", "--tension", "--alpha", "--spacing",
             "--tolerance", "--precision", "--max-samples", "--jobs", "--chunk-segments", "--max-listed",
             "--rtol", "--atol", "--columns"}
    assert named <= walked
    assert set(COMMANDS) == {"convert", "info", "diff", "fit"}


@pytest.mark.parametrize("command_name", ["convert", "info", "diff", "fit"])
def test_no_value_of_any_option_is_an_internal_error(inputs, command_name) -> None:
    for option in valued_options(COMMANDS[command_name]):
        for value in HOSTILE:
            for base in command_runs(command_name):
                if base[-1].endswith(".png") and "SVG/PNG" not in (option.help or ""):
                    continue  # PNG only for the drawing options: the rest is tried with CSV and SVG
                args = [*base, f"{long_name(option)}={value}"]
                check_outcome(run(args), args, isinstance(option.type, click.Path))


@pytest.mark.parametrize("value", ["1000000", DIGITS_400, "99999999999"])
@pytest.mark.parametrize("fmt", ["svg", "png"])
@pytest.mark.parametrize(("huge", "other"), [("--width", "--height"), ("--height", "--width")])
@pytest.mark.parametrize("aspect", ["equal", "fill"])
def test_a_huge_side_with_a_tiny_other_is_one_line(inputs, value, fmt, huge, other, aspect) -> None:
    args = ["convert", "pts.csv", "-o", f"out.{fmt}", f"{huge}={value}", f"{other}=1", f"--aspect={aspect}"]
    result = run(args)
    check_outcome(result, args)
    assert result.exit_code in (0, 1, 2)
    if result.exit_code:
        assert not os.path.exists(f"out.{fmt}")


@pytest.mark.parametrize(("option", "value", "range_text"), [
    ("--width", DIGITS_400, "1<=x<=1000000"),
    ("--samples", "9" * 5000, "1<=x<=1000000000"),
    ("--max-listed", "-" + DIGITS_400, "0<=x<=1000000000"),
    ("--precision", DIGITS_400, "0<=x<=17"),
    ("--jobs", "2000", "0<=x<=1024"),
])
def test_an_integer_out_of_range_is_a_short_usage_error(inputs, option, value, range_text) -> None:
    command = "diff" if option == "--max-listed" else "convert"
    args = [command, "pts.csv", *(["same.csv"] if command == "diff" else []), f"{option}={value}"]
    result = run(args)
    assert result.exit_code == 2
    message = result.stderr.strip().splitlines()[-1]
    assert message.startswith(f"Error: Invalid value for '{option}'") or f"'{option}'" in message
    assert message.endswith(f"is not in the range {range_text}.")
    assert len(message) < 160
    if len(value) > 40:
        assert f"({len(value):,} characters)" in message


@pytest.mark.parametrize(("option", "value", "fragment"), [
    ("--tension", DIGITS_400, "is not a finite number"),
    ("--tension", "1001", "is not in the range -1000<=x<=1000."),
    ("--stroke-width", "-0.5", "is not in the range x>=0."),
    ("--spacing", "0", "is not in the range x>0."),
    ("--tolerance", "-1e-300", "is not in the range x>0."),
    ("--alpha", "nan", "is not a finite number"),
])
def test_a_float_out_of_range_is_a_short_usage_error(inputs, option, value, fragment) -> None:
    result = run(["convert", "pts.csv", f"{option}={value}"])
    assert result.exit_code == 2
    message = result.stderr.strip().splitlines()[-1]
    assert fragment in message and f"'{option}'" in message
    assert len(message) < 160


def test_the_largest_sides_are_accepted(inputs) -> None:
    """The range's ends are inside it: a 1 x 1,000,000 SVG is drawn."""
    low, high = PIXELS_RANGE
    result = run(["convert", "pts.csv", "-o", "out.svg", f"--width={low}", f"--height={high}"])
    assert result.exit_code == 0, result.stderr
    head = open("out.svg").read(400)
    assert f'width="{low}px"' in head and f'height="{high}px"' in head


def test_a_side_worked_out_beyond_the_range_is_a_data_error(inputs) -> None:
    """--width alone: the height follows the drawing's ratio (at most 11:
    a margin of 5 % of the longer extent on each side); a height of more
    than the largest side is one line, exit 1, no file."""
    open("tall.csv", "w").write("x,y\n0,0\n0,1000\n")
    result = run(["convert", "tall.csv", "-o", "out.svg", f"--width={PIXELS_RANGE[1]}"])
    assert result.exit_code == 1
    assert result.stderr.count("\n") == 1 and "height" in result.stderr
    assert not os.path.exists("out.svg")


# ---------------------------------------------------------------- sampling counts that overflow


@pytest.mark.parametrize("option", ["--spacing=1e-320", "--tolerance=1e-320", "--spacing=5e-324"])
def test_a_step_too_small_for_any_count_is_one_line(inputs, option) -> None:
    result = run(["convert", "pts.csv", option])
    assert result.exit_code == 1
    assert result.stderr.count("\n") == 1
    assert "samples would be written" in result.stderr and "inf" not in result.stderr


@pytest.mark.parametrize("samples", [str(10**12), DIGITS_400])
def test_a_json_sample_count_beyond_the_range_is_short(inputs, samples) -> None:
    """A JSON curve's samples has -n's range: beyond it one short line (400 digits read as inf)."""
    open("many.json", "w").write('{"points": [[0, 0], [1, 1]], "samples": ' + samples + "}")
    result = run(["convert", "many.json"])
    assert result.exit_code == 1 and result.stderr.count("\n") == 1
    assert ("samples: at most 1,000,000,000" if len(samples) < 20 else "got inf") in result.stderr
    assert len(result.stderr) < LONGEST_LINE


# ---------------------------------------------------------------- finite curves near the top of double range


def convert_rows(text: str, *args: str) -> tuple[int, np.ndarray | None, str]:
    result = CliRunner().invoke(cli, ["convert", "--from", "csv", *args], input=text, prog_name="spline-cli")
    if result.exit_code:
        return result.exit_code, None, result.stderr
    lines = result.stdout.strip().splitlines()[1:]
    return 0, np.array([[float(field) for field in line.split(",")] for line in lines]), result.stderr


HUGE = 1.7e308


def test_linear_between_opposite_huge_points_is_sampled() -> None:
    """The issue's own case: every sample of the segment is finite, so it is written."""
    code, rows, _ = convert_rows(f"{HUGE},0\n{-HUGE},1\n", "-t", "linear", "-n", "1")
    assert code == 0
    assert rows.tolist() == [[HUGE, 0.0], [-HUGE, 1.0]]


def test_linear_samples_near_the_top_are_the_exact_interpolation() -> None:
    """(1 - u) p0 + u p1, checked against exact rational arithmetic: each
    coordinate is within an ulp of the true point of the segment."""
    from fractions import Fraction

    n = 8
    code, rows, _ = convert_rows(f"{HUGE},0\n{-HUGE},1\n1e308,2\n", "-t", "linear", "-n", str(n))
    assert code == 0
    points = [(HUGE, 0.0), (-HUGE, 1.0), (1e308, 2.0)]
    for k in range(2):
        for j in range(n):
            u = Fraction(j, n)
            for axis in range(2):
                exact = (1 - u) * Fraction(points[k][axis]) + u * Fraction(points[k + 1][axis])
                written = rows[k * n + j, axis]
                # two roundings of products of size up to |p|: within an ulp of the larger end each
                largest = max(abs(points[k][axis]), abs(points[k + 1][axis]), 1e-300)
                assert abs(Fraction(written) - exact) <= 2 * Fraction(math.ulp(largest))
    assert rows[-1].tolist() == [1e308, 2.0]


def test_linear_near_the_top_with_other_paths() -> None:
    """Closed, over x, --fields without derivatives: finite, so written; a
    derivative (the step itself, 3.4e308) is not representable: the overflow error."""
    code, rows, _ = convert_rows(f"{HUGE},0\n{-HUGE},1\n{HUGE},2\n", "-t", "linear", "-e", "closed", "-n", "2")
    assert code == 0 and rows[-1].tolist() == [HUGE, 0.0] and rows[3].tolist() == [0.0, 1.5]
    code, rows, _ = convert_rows(f"0,{HUGE}\n1,{-HUGE}\n", "-t", "linear", "--knots", "x", "-n", "2")
    assert code == 0 and rows.tolist() == [[0.0, HUGE], [0.5, 0.0], [1.0, -HUGE]]
    code, rows, _ = convert_rows(f"{HUGE},0\n{-HUGE},1\n", "-t", "linear", "-n", "2", "--fields", "u,t,x,y")
    assert code == 0 and rows.tolist() == [[0.0, 0.0, HUGE, 0.0], [0.5, 0.5, 0.0, 0.5], [1.0, 1.0, -HUGE, 1.0]]
    code, _, stderr = convert_rows(f"{HUGE},0\n{-HUGE},1\n", "-t", "linear", "--fields", "x,dx")
    assert code == 1 and "leaves the range of double precision" in stderr


def test_polynomial_near_the_top_matches_exact_lagrange() -> None:
    """The barycentric form's differences overflow there; the polynomial
    itself stays finite.  Reference: Lagrange's form in exact fractions."""
    from fractions import Fraction

    ys = [1e308, -1e308, 1.5e308]
    n = 4
    code, rows, _ = convert_rows("".join(f"{y},{i}\n" for i, y in enumerate(ys)), "-t", "polynomial", "-n", str(n))
    assert code == 0
    for row, t in zip(rows, [Fraction(i, n) for i in range(2 * n + 1)], strict=True):
        exact = sum(Fraction(y) * math.prod((t - j) / Fraction(i - j) for j in range(3) if j != i)
                    for i, y in enumerate(ys))
        assert abs(Fraction(row[0]) - exact) <= 8 * Fraction(math.ulp(1e308))


def test_a_curve_that_truly_leaves_the_range_is_still_refused() -> None:
    """A polynomial through 1.7e308, -1.7e308, 1.7e308 dips to -1.7e308 at
    t = 1 but overshoots beyond the range between t = 2 and 3: the overflow error stays."""
    code, _, stderr = convert_rows(f"{HUGE},0\n{-HUGE},1\n{HUGE},2\n{-HUGE},3\n", "-t", "polynomial", "-n", "8")
    assert code == 1 and "leaves the range of double precision" in stderr


def cli_lines(command: str, text: str, *args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, [command, "--from", "csv", *args, "-"], input=text, prog_name="spline-cli")
    return result.exit_code, result.stderr


def test_the_python_api_builds_the_huge_linear_curve_that_convert_samples() -> None:
    """spline_cli.build takes convert's path: the samples are convert's,
    float for float; a derivative, curvature, arc length or Bezier control
    there is refused with convert's (and info's) overflow line."""
    import spline_cli

    points = [[HUGE, 0.0], [-HUGE, 1.0], [1e308, 2.0]]
    code, rows, _ = convert_rows("".join(f"{x!r},{y!r}\n" for x, y in points), "-t", "linear", "-n", "4")
    spline = spline_cli.build(points, type="linear")
    assert code == 0 and spline.sample(4).tobytes() == rows.tobytes()
    assert spline.evaluate(0.5).tolist() == [0.0, 0.5]
    _, convert_line = cli_lines("convert", f"{HUGE},0\n{-HUGE},1\n", "-t", "linear", "--fields", "x,dx")
    info_code, info_line = cli_lines("info", f"{HUGE},0\n{-HUGE},1\n", "-t", "linear")
    assert info_code == 1 and convert_line.rstrip("\n").endswith(info_line.rstrip("\n").split(": ", 2)[-1])
    for measure in (lambda: spline.derivative(0.5), lambda: spline.curvature(0.5), spline.arc_length,
                    spline.bezier):
        with pytest.raises(spline_cli.DataError) as raised:
            measure()
        assert convert_line.rstrip("\n").endswith(str(raised.value))


#: Each curve type but linear and polynomial, with points (x increasing) whose y differences overflow.
NEAR_THE_TOP = [("cardinal", ""), ("catmull-rom", ""), ("bspline", ""), ("hermite", ",1,0"), ("natural", ""),
                ("monotone", ""), ("cardinal", "--knots x")]


@pytest.mark.parametrize("curve_type, extra", NEAR_THE_TOP)
def test_other_types_near_the_top_are_refused_with_their_cause_by_every_command(curve_type, extra) -> None:
    """Their coefficients are differences of the points, which overflow
    (p_k+1 - p_k = -3.4e308): convert, info and the Python API refuse with
    one line that names the type and the cause, exit 1 (docs/reference.md section 7)."""
    import spline_cli
    from spline_cli.model.numerics import near_the_top

    ys = [HUGE, -HUGE, HUGE, -1e308]
    args = ["-t", curve_type]
    if extra == "--knots x":
        args += ["--knots", "x"]
    tangents = extra.startswith(",")
    header = "x,y,dx,dy\n" if tangents else "x,y\n"
    text = header + "".join(f"{index},{y!r}{extra if tangents else ''}\n" for index, y in enumerate(ys))
    expected = f"spline-cli: error: <stdin>:2: {near_the_top(curve_type)}\n"  # the curve starts on line 2
    assert cli_lines("convert", text, *args) == (1, expected)
    assert cli_lines("convert", text, *args, "--to", "svg") == (1, expected)
    assert cli_lines("info", text, *args) == (1, expected)
    points = [[float(index), y] for index, y in enumerate(ys)]
    with pytest.raises(spline_cli.DataError) as raised:
        spline_cli.build(points, type=curve_type, tangents=[[1.0, 0.0]] * 4 if tangents else None,
                         knots="x" if extra == "--knots x" else "uniform").sample()
    assert str(raised.value) == near_the_top(curve_type)


def test_a_small_curve_near_the_top_among_many_is_named_once_with_its_cause() -> None:
    """Named once: a curve sampled at once was named twice (``curve 1: curve 1:``)."""
    from spline_cli.model.numerics import near_the_top

    text = "0,0\n1,1\n2,0\n\n" + f"0,{HUGE}\n1,{-HUGE}\n2,0\n\n" + "0,0\n1,1\n2,0\n"
    assert cli_lines("convert", text) == (1, f"spline-cli: error: <stdin>:5: curve 1: {near_the_top('cardinal')}\n")
    # and linear samples it, batched or not
    code, rows, _ = convert_rows(text, "-t", "linear", "-n", "1")
    assert code == 0 and rows[3:6].tolist() == [[1.0, 0.0, HUGE], [1.0, 1.0, -HUGE], [1.0, 2.0, 0.0]]  # curve,x,y


# ---------------------------------------------------------------- file names as the shell shows them


def test_printable_writes_an_undecodable_byte_as_the_shell_does() -> None:
    name = os.fsdecode(b"bad\xff\xfename.csv")
    assert printable(name) == "bad\\xff\\xfename.csv"
    assert printable("caf\u00e9 \u202e\n") == "caf\u00e9 \\u202e\\n"  # printable text untouched, controls escaped
    assert printable("\udc41") == "\\udc41"  # a surrogate no byte decodes to stays a \u escape


@pytest.mark.parametrize("name", [b"a\xffb.csv", b"\x80\xfe", b"caf\xc3\xa9\xe9", b"x\n\x1b[31m\xe2\x80\xaey"])
def test_a_shown_name_pasted_into_the_shells_quotes_is_the_name(name) -> None:
    """bash's ANSI-C quoting $'...' reads printable()'s escapes back into
    exactly the bytes of the name (bash is the reference, not this code)."""
    shown = printable(os.fsdecode(name))
    assert shown.isprintable() and "'" not in shown
    try:
        result = subprocess.run(["bash", "-c", f"printf %s $'{shown}'"], capture_output=True, check=True)
    except FileNotFoundError:
        pytest.skip("no bash")
    assert result.stdout == name


@pytest.mark.skipif(sys.platform != "linux", reason="file names of arbitrary bytes")
@pytest.mark.parametrize("command", ["convert", "info", "diff"])
def test_a_non_utf8_file_name_is_shown_with_x_escapes(tmp_path, command) -> None:
    """Errors, warnings and reports name the file as the shell would: \\xff, never \\udcff."""
    bad = os.path.join(os.fsencode(tmp_path), b"pts\xff.csv")
    with open(bad, "wb") as handle:
        handle.write(b"x,y\n0,0\nabc,1\n")
    args = {"convert": ["convert", bad], "info": ["info", bad], "diff": ["diff", bad, bad + b".missing"]}[command]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    result = subprocess.run([sys.executable, "-m", "spline_cli", *args], capture_output=True, env=env)
    assert result.returncode == 1
    stderr = result.stderr.decode("utf-8")
    assert "pts\\xff.csv" in stderr and "udc" not in stderr
    assert stderr.count("\n") == 1


def test_diff_reports_a_non_utf8_name_with_x_escapes(tmp_path) -> None:
    folder_a, folder_b = tmp_path / "a", tmp_path / "b"
    folder_a.mkdir()
    folder_b.mkdir()
    name = os.fsdecode(b"c\xff.csv")
    (folder_a / name).write_text(POINTS)
    (folder_b / name).write_text(POINTS.replace("3,1", "3,9"))
    result = CliRunner().invoke(cli, ["diff", str(folder_a), str(folder_b)], prog_name="spline-cli")
    assert result.exit_code == 1
    assert "c\\xff.csv" in result.stdout and "udc" not in result.stdout


def test_a_5000_digit_number_in_the_input_makes_a_short_error(tmp_path) -> None:
    (tmp_path / "long.csv").write_text("x,y\n0,0\n" + "1" * 5000 + "x,1\n")
    result = CliRunner().invoke(cli, ["convert", str(tmp_path / "long.csv")], prog_name="spline-cli")
    assert result.exit_code == 1
    assert len(result.stderr) < LONGEST_LINE and "5,001 characters" in result.stderr


@pytest.mark.parametrize("args", [
    ["convert", "pts.csv", "--columns", "x," + "y" * 5000],
    ["convert", "pts.csv", "--fields", "x," + "q" * 5000],
    ["convert", "pts.csv", "--show", "p" * 5000, "-o", "out.svg"],
    ["convert", "pts.csv", "--columns", "1,\u00b2"],
    ["convert", "pts.csv", "--columns", "1," + "9" * 5000],
])
def test_a_long_option_value_is_quoted_shortened(inputs, args) -> None:
    result = run(args)
    assert result.exit_code in (1, 2)
    assert max(len(line) for line in result.stderr.splitlines()) <= LONGEST_LINE
    assert "characters)" in result.stderr or "'\u00b2'" in result.stderr


def test_a_long_json_key_is_quoted_shortened(inputs) -> None:
    open("keys.json", "w").write('{"points": [[0, 0], [1, 1]], "' + "k" * 5000 + '": 1}')
    result = run(["convert", "keys.json"])
    assert result.exit_code == 0
    assert "unknown key" in result.stderr and len(result.stderr) < LONGEST_LINE
