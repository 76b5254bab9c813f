"""Outputs that name an open descriptor, and inputs named twice (issue 12).

``-o /dev/stdout`` (``/dev/stderr``, ``/dev/fd/N``, ``/proc/self/fd/N``, a
link to one) is written through the descriptor the shell opened: appended
where it appends (``>>``), at its offset otherwise, never replaced by a
renamed file.  Every test runs a real shell (bash -c) with real
redirections; the bytes expected are those of the same conversion written
to a pipe with ``-o -``.
"""

from __future__ import annotations

import os
import pty
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(shutil.which("bash") is None or not os.path.isdir("/proc/self/fd"),
                                reason="needs bash and /proc/self/fd")

PROGRAM = f"{shlex.quote(sys.executable)} -m spline_cli"
POINTS = "x,y\n0,0\n1,2\n3,1\n4,3\n"


def shell(script: str, cwd: Path) -> subprocess.CompletedProcess:
    """``script`` run by bash in ``cwd``, with $S the program."""
    return subprocess.run(["bash", "-c", script], cwd=cwd, env={**os.environ, "S": PROGRAM}, capture_output=True,
                          timeout=120, check=False)


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    (tmp_path / "pts.csv").write_text(POINTS)
    return tmp_path


def converted(folder: Path, *options: str) -> bytes:
    """What ``convert pts.csv OPTIONS -o -`` writes into a pipe."""
    completed = shell(f"$S convert pts.csv {' '.join(options)} -o -", folder)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout
    return completed.stdout


@pytest.mark.parametrize("target", ["-", "/dev/stdout", "/dev/fd/1", "/proc/self/fd/1", "stdout-link"])
def test_an_output_on_standard_output_appends_where_the_shell_appends(folder, target):
    os.symlink("/dev/stdout", folder / "stdout-link")
    (folder / "log.csv").write_bytes(b"earlier line\n")
    completed = shell(f"$S convert pts.csv -n 2 -o {target} >> log.csv", folder)
    assert (completed.returncode, completed.stderr) == (0, b"")
    assert (folder / "log.csv").read_bytes() == b"earlier line\n" + converted(folder, "-n 2")
    assert os.path.islink(folder / "stdout-link")


@pytest.mark.parametrize("target", ["-", "/dev/stdout", "/dev/fd/1"])
def test_an_output_on_standard_output_goes_at_its_offset_between_other_writes(folder, target):
    completed = shell(f"{{ echo a; $S convert pts.csv -n 2 -o {target}; echo b; }} > f", folder)
    assert (completed.returncode, completed.stderr) == (0, b"")
    assert (folder / "f").read_bytes() == b"a\n" + converted(folder, "-n 2") + b"b\n"


@pytest.mark.parametrize("target", ["/dev/stderr", "/dev/fd/2", "/proc/self/fd/2"])
def test_an_output_on_standard_error_appends_to_the_error_log(folder, target):
    (folder / "err.log").write_bytes(b"earlier error\n")
    completed = shell(f"$S convert pts.csv -n 2 -o {target} 2>> err.log", folder)
    assert (completed.returncode, completed.stdout) == (0, b"")
    assert (folder / "err.log").read_bytes() == b"earlier error\n" + converted(folder, "-n 2")


def test_an_output_on_another_descriptor_is_written_through_it(folder):
    (folder / "log.csv").write_bytes(b"kept\n")
    completed = shell("{ echo a; $S convert pts.csv --to json -o /dev/fd/3; echo b; } 3>> log.csv", folder)
    assert (completed.returncode, completed.stdout, completed.stderr) == (0, b"a\nb\n", b"")
    assert (folder / "log.csv").read_bytes() == b"kept\n" + converted(folder, "--to json")


#: Ends a script so that bash does not replace itself by its last command: /proc/$$ stays the shell's.
STAY = "; status=$?; exit $status"


@pytest.mark.parametrize("target", ["/proc/thread-self/fd/3", "/proc/$$/task/$$/fd/3", "/proc/$$/fd/3",
                                    "shell-link"])
def test_another_spelling_or_another_process_of_a_descriptor_is_appended_to(folder, target):
    """/proc/thread-self and a thread's folder name this process's own
    descriptor; /proc/$$ is the shell's (another process), opened again
    through its entry: each appends where the shell's ``3>>`` appends."""
    (folder / "log.csv").write_bytes(b"kept\n")
    completed = shell(f"exec 3>> log.csv; ln -s /proc/$$/fd/3 shell-link; $S convert pts.csv -n 2 -o {target}"
                      f"{STAY}", folder)
    assert (completed.returncode, completed.stderr) == (0, b"")
    assert (folder / "log.csv").read_bytes() == b"kept\n" + converted(folder, "-n 2")
    assert not list(folder.glob(".*.tmp"))


def test_another_process_s_descriptor_is_written_at_its_offset(folder):
    completed = shell(f"exec 3> log.csv; echo a >&3; $S convert pts.csv -n 2 -o /proc/$$/fd/3{STAY}", folder)
    assert (completed.returncode, completed.stderr) == (0, b"")
    assert (folder / "log.csv").read_bytes() == b"a\n" + converted(folder, "-n 2")


def test_another_process_s_pipe_is_written_in_place(folder):
    completed = shell(f"exec 3>&1; $S convert pts.csv -n 2 -o /proc/$$/fd/3 | cat{STAY}", folder)
    assert (completed.returncode, completed.stdout) == (0, converted(folder, "-n 2"))


@pytest.mark.parametrize(("script", "message"), [
    ("$S convert pts.csv -o /proc/$$/fd/7", "cannot write /proc/PID/fd/7: descriptor 7 of process PID is not open"),
    ("cp pts.csv copy.csv; exec 3< copy.csv; $S convert pts.csv -o /proc/$$/fd/3",
     "cannot write /proc/PID/fd/3: descriptor 3 of process PID is open only for reading"),
    ("$S convert pts.csv -o /proc/self/task/1/fd/1",
     "cannot write /proc/self/task/1/fd/1: directory /proc/self/task/1/fd does not exist"),
])
def test_another_process_s_descriptor_that_cannot_be_written_is_one_line(folder, script, message):
    completed = shell(f"echo $$; {script}{STAY}", folder)
    pid, _, _ = completed.stdout.partition(b"\n")
    assert (completed.returncode, completed.stderr.decode()) == (1, f"spline-cli: error: {message}\n".replace(
        "PID", pid.decode()))
    assert (folder / "pts.csv").read_text() == POINTS


def test_a_png_on_standard_output_is_appended_whole(folder):
    (folder / "pictures").write_bytes(b"before")
    completed = shell("$S convert pts.csv --to png --width 40 -o /dev/stdout >> pictures", folder)
    assert (completed.returncode, completed.stderr) == (0, b"")
    png = converted(folder, "--to png --width 40")
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    assert (folder / "pictures").read_bytes() == b"before" + png


def test_a_batch_output_that_links_to_standard_output_is_written_through_it(folder):
    out = folder / "out"
    out.mkdir()
    os.symlink("/dev/stdout", out / "pts.csv")
    (folder / "log.csv").write_bytes(b"kept\n")
    completed = shell("$S convert --out-dir out -j 1 pts.csv >> log.csv", folder)
    assert (completed.returncode, completed.stderr) == (0, b"")
    assert (folder / "log.csv").read_bytes() == b"kept\n" + converted(folder)
    assert os.path.islink(out / "pts.csv")


def test_the_python_api_writes_a_descriptor_in_place(folder):
    code = ("import spline_cli; spline_cli.write('/dev/stdout', spline_cli.read('pts.csv')[0].build(), 'csv');"
            " spline_cli.write('/dev/stdout', spline_cli.read('pts.csv')[0].build(), 'csv')")
    (folder / "log.csv").write_bytes(b"kept\n")
    completed = shell(f"{shlex.quote(sys.executable)} -c {shlex.quote(code)} >> log.csv", folder)
    assert (completed.returncode, completed.stderr) == (0, b"")
    assert (folder / "log.csv").read_bytes() == b"kept\n" + converted(folder) * 2


@pytest.mark.parametrize(("script", "message"), [
    ("$S convert pts.csv -o /dev/fd/7", "cannot write /dev/fd/7: descriptor 7 is not open"),
    ("$S convert pts.csv -o /dev/stdin < /dev/null", "cannot write /dev/stdin: descriptor 0 is open only for reading"),
    ("$S convert pts.csv -o /dev/stdout >&-", "cannot write /dev/stdout: descriptor 1 is closed"),
])
def test_a_descriptor_that_cannot_be_written_is_one_line_of_bad_data(folder, script, message):
    completed = shell(script, folder)
    assert (completed.returncode, completed.stderr.decode()) == (1, f"spline-cli: error: {message}\n")
    assert completed.stdout == b""


def test_a_failed_conversion_writes_nothing_onto_the_descriptor(folder):
    (folder / "bad.csv").write_text("x,y\n0,0\n1,nan\n")
    (folder / "log.csv").write_bytes(b"kept\n")
    completed = shell("$S convert bad.csv -o /dev/stdout >> log.csv", folder)
    assert completed.returncode == 1
    assert (folder / "log.csv").read_bytes() == b"kept\n"


@pytest.mark.parametrize("target", ["-", "/dev/stdout", "/dev/fd/1"])
def test_a_png_is_refused_on_a_terminal_however_standard_output_is_named(folder, target):
    main, terminal = pty.openpty()
    try:
        completed = subprocess.run([sys.executable, "-m", "spline_cli", "convert", "pts.csv", "--to", "png",
                                    "-o", target], cwd=folder, stdout=terminal, stderr=subprocess.PIPE,
                                   timeout=60, check=False)
    finally:
        os.close(terminal)
        os.close(main)
    assert completed.returncode == 2
    assert b"refusing to write PNG to a terminal" in completed.stderr


# ---------------------------------------------------------------- an input named twice


@pytest.mark.parametrize("command", ["convert", "info"])
@pytest.mark.parametrize(("inputs", "message"), [
    ("- -", "standard input is given twice: it can be read only once"),
    ("- /dev/stdin", "standard input is given twice (as '-' and '/dev/stdin'): it can be read only once"),
    ("/dev/fd/0 -", "standard input is given twice (as '/dev/fd/0' and '-'): it can be read only once"),
    ("pts.csv pts.csv", "input 'pts.csv' is given twice"),
    ("pts.csv ./pts.csv", "inputs 'pts.csv' and './pts.csv' are the same file"),
    ("pts.csv link.csv", "inputs 'pts.csv' and 'link.csv' are the same file"),
])
def test_an_input_given_twice_is_a_usage_error_naming_it(folder, command, inputs, message):
    os.symlink("pts.csv", folder / "link.csv")
    completed = shell(f"$S {command} {inputs} < pts.csv", folder)
    assert completed.returncode == 2
    assert completed.stderr.decode().endswith(f"Error: {message}\n")
    assert completed.stdout == b""


def test_distinct_inputs_are_still_read_in_order(folder):
    (folder / "other.csv").write_text(POINTS)
    completed = shell("$S convert pts.csv - other.csv -n 1 < other.csv", folder)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.decode().splitlines()[0] == "curve,x,y"
    assert {line.split(",")[0] for line in completed.stdout.decode().splitlines()[1:]} == {"0", "1", "2"}


def test_diff_refuses_standard_input_twice_in_any_spelling(folder):
    completed = shell("$S convert pts.csv -o out.csv && $S diff - /dev/stdin < out.csv", folder)
    assert completed.returncode == 2
    assert completed.stderr.decode().endswith("Error: only one of EXPECTED and ACTUAL can be standard input\n")


def test_diff_refuses_one_named_pipe_twice_but_compares_a_file_with_itself(folder):
    os.mkfifo(folder / "pipe")
    completed = shell("$S diff pipe pipe", folder)
    assert completed.returncode == 2
    assert b"EXPECTED and ACTUAL are the same stream 'pipe': it can be read only once" in completed.stderr
    completed = shell("$S convert pts.csv -o out.csv && $S diff out.csv out.csv", folder)
    assert (completed.returncode, completed.stdout, completed.stderr) == (0, b"", b"")
