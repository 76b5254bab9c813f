"""The installed ``spline-cli`` in real shell pipelines: stdin in, stdout out."""

from __future__ import annotations

import os
import shlex
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from spline_cli.readers.table import parse_csv

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
PYTHON = shlex.quote(sys.executable)
SPLINE_CLI = shlex.quote(str(CONSOLE_SCRIPT))


def points_script(count: int) -> str:
    """A shell command printing ``count`` points of a sine wave, one per line."""
    program = f"import math\nfor i in range({count}): print(i, math.sin(i))"
    return f"{PYTHON} -c {shlex.quote(program)}"


def shell(command: str, cwd: Path | None = None, stdin: bytes | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(["sh", "-c", command], input=stdin, capture_output=True, cwd=cwd, timeout=60,
                          check=False)


def test_console_script_is_installed_next_to_the_interpreter():
    assert CONSOLE_SCRIPT.is_file() and os.access(CONSOLE_SCRIPT, os.X_OK)


@pytest.mark.parametrize(("count", "samples"), [(2, 1), (10, 8), (50, 3)])
def test_generated_points_piped_in_give_s_times_n_plus_1_rows(count, samples):
    completed = shell(f"{points_script(count)} | {SPLINE_CLI} convert -n {samples}")
    assert (completed.returncode, completed.stderr) == (0, b"")
    lines = completed.stdout.decode().splitlines()
    assert lines[0] == "x,y"
    segments = count - 1  # cardinal, clamped
    assert len(lines) == 1 + segments * samples + 1


def test_pipeline_output_reads_back_through_the_first_and_last_point():
    completed = shell(f"{points_script(10)} | {SPLINE_CLI} convert -t catmull-rom -n 4")
    (curve,) = parse_csv(completed.stdout.decode())
    generated = shell(points_script(10)).stdout.decode().split()
    assert curve.points[0].tolist() == [float(generated[0]), float(generated[1])]
    assert curve.points[-1].tolist() == [float(generated[-2]), float(generated[-1])]


@pytest.mark.parametrize(("ends", "segments"), [("open", 7), ("double", 9), ("clamped", 11), ("closed", 10)])
def test_bspline_row_counts_follow_the_end_policy(ends, segments):
    completed = shell(f"{points_script(10)} | {SPLINE_CLI} convert -t bspline -e {ends} -n 5")
    assert completed.returncode == 0
    assert len(completed.stdout.splitlines()) == 1 + segments * 5 + 1


def test_json_output_feeds_the_next_program():
    program = "import json, sys; d = json.load(sys.stdin); print(len(d['curves'][0]['points']))"
    completed = shell(f"{points_script(5)} | {SPLINE_CLI} convert --to json -n 4 | {PYTHON} -c {shlex.quote(program)}")
    assert (completed.returncode, completed.stdout, completed.stderr) == (0, b"17\n", b"")


def test_json_on_stdin_is_sniffed():
    completed = shell(f"{SPLINE_CLI} convert -t linear -n 1", stdin=b'{"points": [[0, 0], [1, 2]]}')
    assert (completed.returncode, completed.stdout) == (0, b"x,y\n0.0,0.0\n1.0,2.0\n")


def test_crlf_input_gives_lf_output():
    completed = shell(f"{SPLINE_CLI} convert -t linear -n 1", stdin=b"x,y\r\n0,0\r\n1,2\r\n")
    assert completed.stdout == b"x,y\n0.0,0.0\n1.0,2.0\n"


def test_svg_on_stdout_is_well_formed():
    from lxml import etree

    completed = shell(f"{points_script(8)} | {SPLINE_CLI} convert --to svg --y-up --show control,points")
    assert completed.returncode == 0
    assert etree.fromstring(completed.stdout).tag == "{http://www.w3.org/2000/svg}svg"


def test_stdin_dash_among_files(tmp_path):
    (tmp_path / "first.csv").write_text("0 0\n1 1\n")
    completed = shell(f"{SPLINE_CLI} convert -t linear -n 1 first.csv - ", cwd=tmp_path, stdin=b"5 5\n6 6\n")
    assert completed.stdout.decode().splitlines() == ["curve,x,y", "0,0.0,0.0", "0,1.0,1.0", "1,5.0,5.0", "1,6.0,6.0"]


def test_stdout_and_file_output_are_byte_identical(tmp_path):
    (tmp_path / "points.txt").write_bytes(shell(points_script(12)).stdout)
    completed = shell(f"{SPLINE_CLI} convert points.txt -o out.csv && {SPLINE_CLI} convert points.txt > piped.csv"
                      " && cmp out.csv piped.csv", cwd=tmp_path)
    assert (completed.returncode, completed.stderr) == (0, b"")


def test_head_closing_the_pipe_exits_quietly():
    completed = shell(f"{points_script(3000)} | {SPLINE_CLI} convert -n 16 | head -n 3")
    assert completed.returncode == 0
    assert len(completed.stdout.splitlines()) == 3
    assert completed.stderr == b""


def test_reader_going_away_ends_the_program_without_an_error_message():
    points = shell(points_script(3000)).stdout
    process = subprocess.Popen([str(CONSOLE_SCRIPT), "convert", "-n", "16"], stdin=subprocess.PIPE,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdin.write(points)
    process.stdin.close()
    assert process.stdout.readline() == b"x,y\n"
    process.stdout.close()
    stderr = process.stderr.read()
    process.wait(timeout=60)
    assert process.returncode in (0, -signal.SIGPIPE)
    assert b"BrokenPipeError" not in stderr and b"Traceback" not in stderr
    assert stderr == b""


def test_python_m_in_a_pipeline_behaves_the_same():
    script = f"{points_script(10)} | {{}} convert -n 4 --to json"
    direct = shell(script.format(SPLINE_CLI))
    module = shell(script.format(f"{PYTHON} -m spline_cli"))
    assert direct.returncode == module.returncode == 0
    assert direct.stdout == module.stdout
    assert shell(f"{points_script(3000)} | {PYTHON} -m spline_cli convert | head -n 1").stderr == b""


def test_parallel_runs_writing_the_same_output_leave_one_complete_file(tmp_path):
    (tmp_path / "points.txt").write_bytes(shell(points_script(400)).stdout)
    processes = [subprocess.Popen([str(CONSOLE_SCRIPT), "convert", "points.txt", "-n", "32", "-o", "out.csv"],
                                  cwd=tmp_path, stderr=subprocess.PIPE) for _ in range(4)]
    for process in processes:
        assert process.wait(timeout=60) == 0
        assert process.stderr.read() == b""
    expected = shell(f"{SPLINE_CLI} convert points.txt -n 32", cwd=tmp_path).stdout
    assert (tmp_path / "out.csv").read_bytes() == expected
    assert sorted(os.listdir(tmp_path)) == ["out.csv", "points.txt"]


def test_failed_pipeline_stage_reports_one_line_and_exit_1(tmp_path):
    (tmp_path / "out.csv").write_text("keep\n")
    completed = shell(f"printf '0 0\\n1 x\\n' | {SPLINE_CLI} convert -o out.csv; echo \"status=$?\"", cwd=tmp_path)
    assert completed.stdout == b"status=1\n"
    assert completed.stderr == b"spline-cli: error: <stdin>:2:2: not a number: 'x'\n"
    assert (tmp_path / "out.csv").read_text() == "keep\n"


def test_warning_goes_to_stderr_and_quiet_silences_it():
    loud = shell(f"{points_script(25)} | {SPLINE_CLI} convert -t polynomial -n 1")
    assert loud.returncode == 0
    assert loud.stderr.decode().startswith("spline-cli: warning: <stdin>: polynomial of degree 24")
    assert loud.stdout.startswith(b"x,y\n")
    quiet = shell(f"{points_script(25)} | {SPLINE_CLI} convert -t polynomial -n 1 -q")
    assert (quiet.stdout, quiet.stderr) == (loud.stdout, b"")


def test_version_from_the_console_script():
    from spline_cli import __version__

    completed = shell(f"{SPLINE_CLI} --version")
    assert (completed.returncode, completed.stdout) == (0, f"spline-cli, version {__version__}\n".encode())
