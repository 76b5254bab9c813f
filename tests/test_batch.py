"""Batches (``convert --out-dir``, issue 12): workers die with their parent
and never hold the caller's streams; one file's failure of any kind (bad
data, an internal error, a MemoryError, a worker killed as by the OOM
killer) is that file's error, and the others are converted.

Every test runs the real program in its own process.  Failures that a
well-formed input cannot cause on demand are brought about by a wrapper
script that patches the reader in that process only (the product has no
such hook): its workers are forked from it and inherit the patch.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
INTERNAL_HINT = " (please report it; --debug shows the traceback)"

#: Runs spline-cli's main with a reader that fails as an input's name says.
FAILING_READER = r"""
import os, signal, sys, warnings
import numpy as np
from spline_cli.pipeline import convert as pipeline

real_read_curves = pipeline.read_curves

def read_curves(path, *args, **kwargs):
    name = os.path.basename(path)
    if name.startswith("killed"):  # what the OOM killer does
        os.kill(os.getpid(), signal.SIGKILL)
    if name.startswith("segfault"):
        os.kill(os.getpid(), signal.SIGSEGV)
    if name.startswith("bug"):
        raise RuntimeError("the reader broke")
    if name.startswith("huge"):
        np.ones(1 << 50)  # a petabyte: MemoryError, whatever the machine
    if name.startswith("warns"):
        warnings.warn("a warning the reader did not expect", UserWarning, stacklevel=1)
    return real_read_curves(path, *args, **kwargs)

pipeline.read_curves = read_curves
if os.environ.get("NO_PDEATHSIG"):  # only the portable watchdog is left
    import ctypes

    def refused(*args, **kwargs):
        raise OSError("no prctl here")

    ctypes.CDLL = refused
if os.environ.get("WORKERS_CANNOT_START"):
    from spline_cli.pipeline import batch

    batch.handle_worker_signals = lambda: os._exit(7)
from spline_cli.cli.app import main
sys.argv[0] = "spline-cli"
main()
"""


def points_file(path: Path, count: int, phase: float = 0.0) -> Path:
    t = np.arange(count, dtype=float)
    np.savetxt(path, np.column_stack([t, np.sin(t + phase)]), fmt="%.6f")
    return path


def run_wrapped(tmp_path: Path, *arguments: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    script = tmp_path / "failing_reader.py"
    script.write_text(FAILING_READER)
    return subprocess.run([sys.executable, str(script), *arguments], cwd=tmp_path, capture_output=True, text=True,
                          timeout=60, check=False, env={**os.environ, **(env or {})})


def converted_alone(source: Path, *options: str) -> bytes:
    return subprocess.run([str(CONSOLE_SCRIPT), "convert", str(source), *options], capture_output=True, timeout=60,
                          check=True).stdout


# ---------------------------------------------------------------- one file's failure is that file's


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_worker_killed_an_internal_error_and_a_memory_error_are_each_their_files_error(tmp_path, jobs):
    names = ["a", "killed", "b", "bug", "c", "huge", "d", "killed2", "e", "f"]
    for index, name in enumerate(names):
        points_file(tmp_path / f"{name}.txt", 50, index)
    result = run_wrapped(tmp_path, "convert", "--out-dir", "out", "-j", jobs, *(f"{name}.txt" for name in names))
    assert result.returncode == 3, result.stderr  # an internal error among the failures
    assert result.stderr.splitlines() == [
        "spline-cli: error: killed.txt: the process converting it was killed (SIGKILL; out of memory?)",
        f"spline-cli: internal error: bug.txt: RuntimeError: the reader broke{INTERNAL_HINT}",
        "spline-cli: error: huge.txt: out of memory: the input or the requested samples are too large",
        "spline-cli: error: killed2.txt: the process converting it was killed (SIGKILL; out of memory?)",
    ]
    good = [name for name in names if name[0] in "abcdef" and len(name) == 1]
    assert sorted(os.listdir(tmp_path / "out")) == [f"{name}.csv" for name in good]
    for name in good:
        assert (tmp_path / "out" / f"{name}.csv").read_bytes() == converted_alone(tmp_path / f"{name}.txt"), name


def test_a_batch_whose_failures_are_all_data_errors_exits_with_1(tmp_path):
    for name in ("a", "killed", "b", "huge"):
        points_file(tmp_path / f"{name}.txt", 20)
    (tmp_path / "bad.txt").write_text("0 0\n1 x\n")
    result = run_wrapped(tmp_path, "convert", "--out-dir", "out", "-j", "2", "a.txt", "killed.txt", "bad.txt",
                         "b.txt", "huge.txt")
    assert result.returncode == 1
    assert result.stderr.splitlines() == [
        "spline-cli: error: killed.txt: the process converting it was killed (SIGKILL; out of memory?)",
        "spline-cli: error: bad.txt:2:2: not a number: 'x'",
        "spline-cli: error: huge.txt: out of memory: the input or the requested samples are too large",
    ]
    assert sorted(os.listdir(tmp_path / "out")) == ["a.csv", "b.csv"]


def test_a_crashed_worker_is_an_internal_error_of_its_file(tmp_path):
    for name in ("a", "segfault", "b"):
        points_file(tmp_path / f"{name}.txt", 20)
    result = run_wrapped(tmp_path, "convert", "--out-dir", "out", "-j", "2", "a.txt", "segfault.txt", "b.txt")
    assert result.returncode == 3
    assert result.stderr.splitlines() == [
        f"spline-cli: internal error: segfault.txt: the process converting it died of SIGSEGV{INTERNAL_HINT}"]
    assert sorted(os.listdir(tmp_path / "out")) == ["a.csv", "b.csv"]


def test_debug_shows_the_traceback_of_a_files_internal_error(tmp_path):
    for name in ("bug", "a"):
        points_file(tmp_path / f"{name}.txt", 20)
    result = run_wrapped(tmp_path, "convert", "--debug", "--out-dir", "out", "-j", "2", "bug.txt", "a.txt")
    assert result.returncode == 3
    assert result.stderr.startswith("Traceback (most recent call last):\n")
    assert 'raise RuntimeError("the reader broke")\nRuntimeError: the reader broke\n' in result.stderr
    assert result.stderr.endswith(f"spline-cli: internal error: bug.txt: RuntimeError: the reader broke"
                                  f"{INTERNAL_HINT}\n")
    assert os.listdir(tmp_path / "out") == ["a.csv"]


def test_a_workers_own_stderr_reaches_the_callers(tmp_path):
    """Python's warnings in a worker are not lost with its streams: they come through the parent."""
    points_file(tmp_path / "warns.txt", 20)
    points_file(tmp_path / "a.txt", 20)
    result = run_wrapped(tmp_path, "convert", "--out-dir", "out", "-j", "2", "warns.txt", "a.txt")
    assert result.returncode == 0, result.stderr
    assert "UserWarning: a warning the reader did not expect" in result.stderr
    assert sorted(os.listdir(tmp_path / "out")) == ["a.csv", "warns.csv"]


def test_workers_that_cannot_start_are_an_internal_error_not_an_endless_restart(tmp_path):
    points_file(tmp_path / "a.txt", 20)
    points_file(tmp_path / "b.txt", 20)
    result = run_wrapped(tmp_path, "convert", "--out-dir", "out", "-j", "2", "a.txt", "b.txt",
                         env={"WORKERS_CANNOT_START": "1"})
    assert result.returncode == 3
    assert result.stderr == ("spline-cli: internal error: RuntimeError: batch workers end before they begin a file"
                             f" (ended with exit status 7){INTERNAL_HINT}\n")
    assert os.listdir(tmp_path / "out") == []


def test_a_batch_of_one_file_starts_no_worker(tmp_path):
    """A Makefile's rebuild after one touch hands one file to --out-dir: it is
    converted in the batch's own process (no pool, no multiprocessing), to
    the bytes a plain conversion writes, and its data error is the usual one."""
    points_file(tmp_path / "a.txt", 30)
    (tmp_path / "bad.txt").write_text("0 0\n1 x\n")
    probe = ("import runpy, sys; sys.argv = ['spline-cli', *sys.argv[1:]];"
             "import atexit; atexit.register(lambda: sys.stderr.write("
             "'multiprocessing loaded\\n' if 'multiprocessing' in sys.modules else ''));"
             "runpy.run_module('spline_cli', run_name='__main__')")
    for name, code in (("a.txt", 0), ("bad.txt", 1)):
        result = subprocess.run([sys.executable, "-c", probe, "convert", "--out-dir", "out", name], cwd=tmp_path,
                                capture_output=True, text=True, timeout=60, check=False)
        assert result.returncode == code, result.stderr
        assert "multiprocessing loaded" not in result.stderr
    assert result.stderr == "spline-cli: error: bad.txt:2:2: not a number: 'x'\n"
    assert os.listdir(tmp_path / "out") == ["a.csv"]
    assert (tmp_path / "out" / "a.csv").read_bytes() == converted_alone(tmp_path / "a.txt")


# ---------------------------------------------------------------- workers die with the parent


@pytest.fixture(scope="module")
def many_inputs(tmp_path_factory) -> list[Path]:
    """80 files, every other one bad (an error line each on stderr), the
    good ones 3,000 points: with -n 64 to SVG, several seconds of work."""
    folder = tmp_path_factory.mktemp("many")
    paths = []
    for index in range(80):
        path = folder / f"f{index:03d}.txt"
        if index % 2:
            path.write_text("0 0\n1 x\n")
        else:
            points_file(path, 3000, index)
        paths.append(path)
    return paths


def children_of(pid: int) -> list[int]:
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(entry))
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def wait_until(condition, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return True


def read_to_end(stream, seconds: float) -> bool:
    """True if ``stream`` (a pipe) reaches its end within ``seconds``: nobody holds its write end any more."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        readable, _, _ = select.select([stream], [], [], 0.05)
        if readable and not os.read(stream.fileno(), 1 << 16):
            return True
    return False


def start_batch(arguments: list[str], cwd: Path, env: dict[str, str] | None = None) -> subprocess.Popen:
    command = [sys.executable, str(cwd / "failing_reader.py")] if env else [str(CONSOLE_SCRIPT)]
    if env:
        (cwd / "failing_reader.py").write_text(FAILING_READER)
    return subprocess.Popen([*command, *arguments], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, **(env or {})})


def end(process: subprocess.Popen, workers: list[int]) -> None:
    """Whatever the test found, leave no process of its own behind."""
    process.kill()
    process.wait()
    for pid in workers:
        if alive(pid):
            os.kill(pid, signal.SIGKILL)


def assert_workers_end_and_leave_whole_outputs(workers: list[int], out: Path, stdout) -> None:
    assert workers, "no worker seen"
    assert read_to_end(stdout, 5), "a worker still holds the caller's standard output"
    assert wait_until(lambda: not any(alive(pid) for pid in workers), 5), "orphaned workers go on"
    time.sleep(0.3)
    names = sorted(os.listdir(out))
    assert all(name.endswith(".svg") for name in names), names  # no temporary file left
    assert len(names) < 40  # they stopped: the batch did not go on without its parent
    time.sleep(0.5)
    assert sorted(os.listdir(out)) == names


def test_a_batch_whose_stderr_reader_goes_away_leaves_no_worker_behind(tmp_path, many_inputs):
    """``convert --out-dir o ... 2>&1 | head -1``: a standard error that
    cannot be written loses the messages and nothing else (issue 12), so
    the batch converts every good file and ends with its own status, 1;
    its workers end with it and none keeps the caller's standard output
    open (a reader there sees its end)."""
    out = tmp_path / "out"
    process = start_batch(["convert", "--out-dir", str(out), "--to", "svg", "-n", "64", "-j", "2",
                           *map(str, many_inputs)], tmp_path)
    workers: list[int] = []
    try:
        first = process.stderr.readline()
        assert first == b"spline-cli: error: " + str(many_inputs[1]).encode() + b":2:2: not a number: 'x'\n"
        workers = children_of(process.pid)
        assert workers, "no worker seen"
        process.stderr.close()  # what head does after its line
        assert process.wait(timeout=600) == 1
        assert read_to_end(process.stdout, 5), "a worker still holds the caller's standard output"
        assert wait_until(lambda: not any(alive(pid) for pid in workers), 5), "workers go on after the batch"
        assert sorted(os.listdir(out)) == [f"f{index:03d}.svg" for index in range(0, 80, 2)]
    finally:
        end(process, workers)


@pytest.mark.parametrize("death_signal", [True, False], ids=["prctl", "watchdog-only"])
def test_kill_9_of_a_batch_ends_its_workers(tmp_path, many_inputs, death_signal):
    """SIGKILL leaves the parent no time to stop its workers: Linux's
    parent-death signal and, on its own as well, the watchdog pipe do."""
    out = tmp_path / "out"
    env = None if death_signal else {"NO_PDEATHSIG": "1"}
    process = start_batch(["convert", "--out-dir", str(out), "--to", "svg", "-n", "64", "-j", "2",
                           *map(str, many_inputs)], tmp_path, env)
    workers: list[int] = []
    try:
        assert wait_until(lambda: out.is_dir() and any(name.endswith(".svg") for name in os.listdir(out)), 30)
        workers = children_of(process.pid)
        process.kill()
        assert process.wait(timeout=30) == -signal.SIGKILL
        assert_workers_end_and_leave_whole_outputs(workers, out, process.stdout)
    finally:
        end(process, workers)
