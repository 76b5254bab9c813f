"""A standard error that cannot be written (issue 12): ``2>/dev/full``,
``2>&-`` and a pipe whose reader is gone.

The messages are lost, but the run is not changed by it: its exit status
is the one it has with a working stderr (docs/reference.md section 7), with
no death by SIGPIPE (141), no traceback status (1 where it was 2 or 0) and
no interpreter flush failure at exit (120), and its outputs are the same.
Every command runs in a real subprocess, with standard output working and,
for the commands that write there, failing too.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")

PROGRAM = [sys.executable, "-m", "spline_cli"]

#: (name, arguments): every command, succeeding, warning, failing on data and on usage.
RUNS = [
    ("convert", ["convert", "pts.csv", "-o", "out.csv"]),
    ("convert-stdout", ["convert", "pts.csv"]),
    ("convert-warning", ["convert", "wavy.csv", "-t", "polynomial", "-o", "out.csv"]),
    ("convert-bad-data", ["convert", "missing.csv", "-o", "out.csv"]),
    ("convert-usage", ["convert", "--no-such-option"]),
    ("info", ["info", "pts.csv"]),
    ("info-bad-data", ["info", "bad.csv"]),
    ("diff-different", ["diff", "pts.csv", "other.csv"]),
    ("diff-bad-data", ["diff", "pts.csv", "missing.csv"]),
    ("help", ["--help"]),
    ("version", ["--version"]),
    ("batch-warning", ["convert", "--out-dir", "batch", "-j", "1", "-t", "polynomial", "wavy.csv", "pts.csv"]),
    ("batch-bad-data", ["convert", "--out-dir", "batch", "-j", "2", "pts.csv", "bad.csv"]),
]
#: The runs that write on standard output, run again with it failing.
STDOUT_RUNS = ["convert-stdout", "info", "diff-different", "help", "version"]
#: How standard error fails.
FAILURES = ["full", "closed", "broken"]


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    (tmp_path / "pts.csv").write_text("x,y\n0,0\n1,2\n3,1\n4,3\n")
    (tmp_path / "other.csv").write_text("x,y\n0,0\n1,2\n3,1\n4,4\n")
    (tmp_path / "wavy.csv").write_text("".join(f"{index},{(index * 7919) % 13}\n" for index in range(30)))
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    return tmp_path


def run(folder: Path, arguments: list[str], stderr: str, stdout: str = "null") -> tuple[int, dict[str, bytes]]:
    """The exit status and the files written, stderr being ``ok`` (a
    pipe read to its end), ``full`` (/dev/full), ``closed`` (started
    without descriptor 2) or ``broken`` (a pipe whose reader is gone)."""
    for stale in [*folder.glob("out.*"), *folder.glob("batch/*")]:
        stale.unlink()
    out = subprocess.DEVNULL if stdout == "null" else open("/dev/full", "wb")  # noqa: SIM115
    options: dict = {"stdout": out, "cwd": folder, "timeout": 120, "check": False}
    write_end = None
    if stderr == "ok":
        options["stderr"] = subprocess.PIPE
    elif stderr == "full":
        options["stderr"] = open("/dev/full", "wb")  # noqa: SIM115
    elif stderr == "broken":
        read_end, write_end = os.pipe()
        os.close(read_end)
        options["stderr"] = write_end
    command = PROGRAM + arguments
    if stderr == "closed":
        command = ["sh", "-c", 'exec "$@" 2>&-', "sh", *command]
    try:
        completed = subprocess.run(command, **options)
    finally:
        if write_end is not None:
            os.close(write_end)
        for stream in (out, options.get("stderr")):
            if hasattr(stream, "close"):
                stream.close()
    files = {path.name: path.read_bytes() for path in [*folder.glob("out.*"), *folder.glob("batch/*")]}
    if stderr == "ok":
        assert b"Traceback" not in completed.stderr, completed.stderr
    return completed.returncode, files


@pytest.mark.parametrize("name, arguments", RUNS, ids=[name for name, _ in RUNS])
def test_a_failing_stderr_changes_neither_the_status_nor_the_outputs(folder, name, arguments):
    expected = run(folder, arguments, "ok")
    assert expected[0] in (0, 1, 2)
    assert {stderr: run(folder, arguments, stderr) for stderr in FAILURES} == dict.fromkeys(FAILURES, expected)


@pytest.mark.parametrize("name", STDOUT_RUNS)
def test_a_failing_stdout_is_status_1_whatever_stderr_does(folder, name):
    arguments = dict(RUNS)[name]
    assert {stderr: run(folder, arguments, stderr, stdout="full")[0] for stderr in ["ok", *FAILURES]} == \
        dict.fromkeys(["ok", *FAILURES], 1)


def test_a_closed_stderr_lends_its_number_to_no_file(folder):
    """Started with descriptor 2 closed, the first file opened would get
    number 2, and a warning would be written into it."""
    code, files = run(folder, ["convert", "wavy.csv", "-t", "polynomial", "-o", "out.csv"], "closed")
    assert code == 0
    assert b"warning" not in files["out.csv"] and files["out.csv"].startswith(b"x,y\n")


def test_a_stop_with_a_failing_stderr_keeps_the_signal_status(folder):
    import signal
    import time

    (folder / "long.csv").write_text("".join(f"{index},{index % 7}\n" for index in range(2000)))
    # 40M rows: many seconds of writing on any machine (with -j the writing is faster, so a fixed sleep
    # let a quick run finish first); the stop comes once the temporary output exists
    process = subprocess.Popen([*PROGRAM, "convert", "long.csv", "-n", "20000", "--max-samples", "100000000",
                                "-o", "out.csv"], cwd=folder, stdout=subprocess.DEVNULL,
                               stderr=open("/dev/full", "wb"))  # noqa: SIM115
    deadline = time.monotonic() + 30
    while not list(folder.glob(".out.csv*")) and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.02)
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=60) == 143
    assert not list(folder.glob(".out.csv*"))
