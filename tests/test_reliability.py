"""Reliability (issue 4) beyond the corpus and the properties: unforeseen
exceptions, numbers that break naive code, signals, failing files,
determinism across processes, threads and chunkings, and security.
"""

from __future__ import annotations

import errno
import json
import os
import re
import signal
import subprocess
import sys
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from lxml import etree

from spline_cli.cli.app import cli

ROOT = Path(__file__).resolve().parent.parent
PRECIOUS = b"an existing output file\nthat a failed run must not touch\n"
CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
TYPES = ("hermite", "cardinal", "catmull-rom", "bspline", "polynomial", "linear")
ENDS = ("open", "double", "clamped", "closed")
SVG = "{http://www.w3.org/2000/svg}"
INTERNAL_HINT = " (please report it; --debug shows the traceback)"


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out.csv").write_bytes(PRECIOUS)
    return tmp_path


def invoke(*args: str, stdin: str | bytes | None = None):
    """The command in-process, with numpy's RuntimeWarnings as errors (a stray
    warning would be a second line on stderr)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        return CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")


def assert_untouched(directory: Path, *names: str) -> None:
    assert (directory / "out.csv").read_bytes() == PRECIOUS
    assert sorted(os.listdir(directory)) == sorted({"out.csv", *names}), "temporary or partial files left behind"


# ---------------------------------------------------------------- unforeseen exceptions (exit 3)


def test_an_unforeseen_exception_in_the_builder_is_an_internal_error_without_traceback(workdir, monkeypatch):
    from spline_cli.pipeline import convert as pipeline

    def broken(curve, spec):
        raise RuntimeError("the builder broke")

    monkeypatch.setattr(pipeline, "plan", broken)
    result = invoke("convert", "-o", "out.csv", stdin="0 0\n1 1\n")
    assert result.exit_code == 3
    assert result.stderr == f"spline-cli: internal error: RuntimeError: the builder broke{INTERNAL_HINT}\n"
    assert_untouched(workdir)


def test_an_unforeseen_exception_in_the_reader_is_an_internal_error(workdir, monkeypatch):
    from spline_cli.readers import files

    def broken(*args, **kwargs):
        raise KeyError("points")

    monkeypatch.setattr(files, "parse_json", broken)
    result = invoke("convert", "-o", "out.csv", stdin="[[0, 0], [1, 1]]")
    assert result.exit_code == 3
    assert result.stderr.splitlines() == [f"spline-cli: internal error: KeyError: 'points'{INTERNAL_HINT}"]
    assert_untouched(workdir)


def test_debug_shows_the_traceback_of_an_internal_error(workdir, monkeypatch):
    from spline_cli.model.cubic import PiecewiseCubic

    def broken(*args, **kwargs):
        raise RuntimeError("sampling broke")

    # what every way of sampling a piecewise cubic goes through (one curve's chunks, or many small curves together)
    monkeypatch.setattr(PiecewiseCubic, "sample_uniform", broken)
    result = invoke("convert", "--debug", "-o", "out.csv", stdin="0 0\n1 1\n")
    assert result.exit_code == 3
    assert result.stderr.startswith("Traceback (most recent call last):\n")
    assert 'in broken\n    raise RuntimeError("sampling broke")' in result.stderr
    assert result.stderr.endswith(f"spline-cli: internal error: RuntimeError: sampling broke{INTERNAL_HINT}\n")
    assert_untouched(workdir)


# ---------------------------------------------------------------- numbers that break naive code

NUMBER_SETS = {
    "coincident-consecutive": [(0, 0), (0, 0), (1, 1), (1, 1), (1, 1), (2, 0), (2, 0)],
    "all-identical": [(3.25, -1.5)] * 6,
    "collinear": [(i, 2 * i + 1) for i in range(7)],
    "collinear-backtracking": [(0, 0), (2, 2), (1, 1), (3, 3), (0, 0), (4, 4)],
    "1e-300-apart": [(i * 1e-300, (i % 2) * 1e-300) for i in range(6)],
    "1e300-apart": [(i * 1e300, (i % 2) * 1e300) for i in range(6)],
    "1e-300-and-1e300": [(0, 0), (1e-300, 0), (1e300, 1e300), (1e300, 1e300), (0, 1e-300), (5, 5)],
    "subnormal": [(5e-324 * i, 5e-324 * (i % 2)) for i in range(6)],
    "offset-1e15": [(1e15 + i / 8, 1e15 + (i % 2) / 8) for i in range(7)],
    "identical-near-max": [(8.98846567431158e307, -8.98846567431158e307)] * 4,
}


def points_csv(points) -> str:
    return "x,y,dx,dy\n" + "".join(f"{float(x)!r},{float(y)!r},1,0\n" for x, y in points)


@pytest.mark.parametrize("name", list(NUMBER_SETS))
def test_extreme_points_give_finite_output_without_warnings_for_every_type_and_policy(name):
    """Every type and policy, catmull-rom at alpha 0, 0.5 and 1: exit 0, every
    value finite, nothing on stderr (no overflow, division or invalid-value
    warning)."""
    text = points_csv(NUMBER_SETS[name])
    for curve_type in TYPES:
        for ends in ENDS:
            if (curve_type, ends) == ("polynomial", "closed"):
                continue
            for alpha in ("0", "0.5", "1") if curve_type == "catmull-rom" else ("0.5",):
                result = invoke("convert", "-t", curve_type, "-e", ends, "--alpha", alpha, "-n", "5", "--to", "json",
                                stdin=text)
                where = f"{curve_type} {ends} alpha={alpha}: {result.stderr}"
                assert (result.exit_code, result.stderr) == (0, ""), where
                values = np.array(json.loads(result.stdout)["curves"][0]["points"], dtype=float)
                assert np.isfinite(values).all(), where


@pytest.mark.parametrize("ends", ["double", "clamped"])
@pytest.mark.parametrize("alpha", ["0", "0.5", "1"])
def test_a_reflected_phantom_point_beyond_double_range_is_a_data_error_not_inf(workdir, ends, alpha):
    from spline_cli.model.numerics import near_the_top

    # p_-1 = 2 p_0 - p_1 = 2 * 1.7e308 + 1.7e308 cannot be represented
    text = points_csv([(1.7e308, 0), (-1.7e308, 1), (1.7e308, 2), (-1.7e308, 3)])
    result = invoke("convert", "-t", "catmull-rom", "-e", ends, "--alpha", alpha, "-o", "out.csv", stdin=text)
    assert result.exit_code == 1
    assert result.stderr == f"spline-cli: error: <stdin>:2: {near_the_top('catmull-rom')}\n"
    assert_untouched(workdir)


@pytest.mark.parametrize("fmt", ["csv", "json", "svg"])
def test_an_overflowing_curve_never_writes_inf(workdir, fmt):
    result = invoke("convert", "-t", "hermite", "--to", fmt, "-o", "out.csv",
                    stdin="x,y,dx,dy\n0,0,1e308,0\n1.7e308,0,1e308,0\n")
    assert result.exit_code == 1 and "hermite cannot be computed this near the top" in result.stderr
    assert_untouched(workdir)


def test_svg_of_points_near_the_top_of_double_range_has_a_finite_view():
    # the width was 800 * 7e306 / 7.7e307: an OverflowError (internal error) before
    result = invoke("convert", "-t", "linear", "-n", "1", "--to", "svg", stdin="0 1e308\n1 1.7e308\n")
    assert result.exit_code == 0, result.stderr
    root = etree.fromstring(result.stdout_bytes)
    view = [float(value) for value in root.get("viewBox").split()]
    assert all(np.isfinite(view)) and view[3] > 0
    assert root.find(f".//{SVG}polyline").get("points").split() == ["0.0,1e+308", "1.0,1.7e+308"]


def test_svg_y_up_near_the_top_of_double_range_flips_about_zero():
    # y0 + y1, the usual flip's offset, overflows: y -> -y with the view box negated instead
    result = invoke("convert", "-t", "linear", "--to", "svg", "--y-up", stdin="x,y\n0,1.7e308\n1,1.7e308\n")
    assert result.exit_code == 0, result.stderr
    root = etree.fromstring(result.stdout_bytes)
    x, y, width, height = (float(value) for value in root.get("viewBox").split())
    assert all(np.isfinite([x, y, width, height]))
    (group,) = [element for element in root.iter(f"{SVG}g") if element.get("transform")]
    assert group.get("transform") == "matrix(1 0 0 -1 0 0.0)"
    for pair in group.find(f".//{SVG}polyline").get("points").split():
        px, py = (float(value) for value in pair.split(","))
        assert x <= px <= x + width and y <= -py <= y + height  # drawn inside the view


@pytest.mark.parametrize("args", [["--y-up"], ["--y-down"]])
def test_svg_whose_view_cannot_be_represented_is_a_data_error(workdir, args):
    text = "curve,x,y\na,-1.7e308,0\na,-1.7e308,1\nb,1.7e308,0\nb,1.7e308,1\n"
    result = invoke("convert", "-t", "linear", "--to", "svg", *args, "-o", "out.csv", stdin=text)
    assert result.exit_code == 1
    assert result.stderr.startswith("spline-cli: error: the drawing is too large for SVG")
    assert_untouched(workdir)


def test_polynomial_through_200_points_is_finite_and_warns_that_it_oscillates():
    rng = np.random.default_rng(200)
    points = np.column_stack([np.arange(200.0), rng.uniform(-1, 1, 200)])
    text = "".join(f"{float(x)!r} {float(y)!r}\n" for x, y in points)
    result = invoke("convert", "-t", "polynomial", "-n", "4", "--to", "json", stdin=text)
    assert result.exit_code == 0
    assert result.stderr.startswith("spline-cli: warning: <stdin>: polynomial of degree 199: high-degree"
                                    " interpolation oscillates")
    assert len(result.stderr.splitlines()) == 1
    values = np.array(json.loads(result.stdout)["curves"][0]["points"])
    assert values.shape == (199 * 4 + 1, 2) and np.isfinite(values).all()
    np.testing.assert_array_equal(values[::4], points)


def test_billions_of_samples_are_refused_quickly_with_a_clear_message(workdir):
    started = time.monotonic()
    result = invoke("convert", "-n", "1000000000", "-o", "out.csv", stdin="0 0\n1 1\n2 0\n")
    assert result.exit_code == 1
    assert result.stderr == ("spline-cli: error: <stdin>:1: 2,000,000,001 samples would be written"
                             " (2 segments x 1000000000); raise --max-samples to allow it\n")
    assert time.monotonic() - started < 10
    assert_untouched(workdir)


def test_points_times_samples_into_billions_are_refused_too(workdir):
    points = "".join(f"{i} {i % 3}\n" for i in range(100_001))
    result = invoke("convert", "-n", "20000", "-o", "out.csv", stdin=points)
    assert result.exit_code == 1
    assert "2,000,000,001 samples would be written (100,000 segments x 20000)" in result.stderr
    assert_untouched(workdir)


def test_max_samples_is_the_exact_limit_and_raising_it_allows_more():
    stdin = "0 0\n1 1\n2 0\n"
    assert invoke("convert", "-n", "100", "--max-samples", "200", stdin=stdin).exit_code == 1
    allowed = invoke("convert", "-n", "100", "--max-samples", "201", stdin=stdin)
    assert allowed.exit_code == 0 and len(allowed.stdout.splitlines()) == 1 + 201


# ---------------------------------------------------------------- signals


@pytest.fixture(scope="module")
def big_input(tmp_path_factory) -> Path:
    """200,000 points: with -n 64 to SVG, several seconds of work."""
    path = tmp_path_factory.mktemp("big") / "big.txt"
    t = np.arange(200_000, dtype=float)
    np.savetxt(path, np.column_stack([t, np.sin(t)]), fmt="%.6f")
    return path


#: The stopping signals, their exit status (128 + the number) and their one line on stderr.
STOPS = {
    "SIGHUP": (signal.SIGHUP, 129, b"spline-cli: hung up\n"),
    "SIGINT": (signal.SIGINT, 130, b"spline-cli: interrupted\n"),
    "SIGTERM": (signal.SIGTERM, 143, b"spline-cli: terminated\n"),
}


def start(arguments: list[str], cwd: Path) -> subprocess.Popen:
    # A test run started in the background (`make test &`) inherits SIGINT
    # ignored, and a program rightly keeps it so; the child gets the default.
    return subprocess.Popen([str(CONSOLE_SCRIPT), *arguments], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def wait_for(condition, process: subprocess.Popen, seconds: float = 60) -> None:
    deadline = time.monotonic() + seconds
    while not condition():
        assert process.poll() is None, "finished before it could be stopped"
        assert time.monotonic() < deadline
        time.sleep(0.005)


@pytest.mark.parametrize("name", list(STOPS))
def test_a_signal_during_a_long_conversion_leaves_the_existing_output_and_no_temporary(tmp_path, big_input, name):
    signum, status, line = STOPS[name]
    (tmp_path / "big.txt").symlink_to(big_input)
    (tmp_path / "out.svg").write_bytes(PRECIOUS)
    process = start(["convert", "big.txt", "-n", "64", "-o", "out.svg"], tmp_path)
    wait_for(lambda: any(name.endswith(".tmp") for name in os.listdir(tmp_path)), process)  # writing has begun
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=60)
    assert (process.returncode, stderr, stdout) == (status, line, b"")
    assert (tmp_path / "out.svg").read_bytes() == PRECIOUS
    assert sorted(os.listdir(tmp_path)) == ["big.txt", "out.svg"]


def test_a_signal_during_info_exits_with_its_status_and_line(tmp_path, big_input):
    """Every command, not only convert: the signals are the program's, not a command's."""
    process = start(["info", str(big_input)], tmp_path)
    time.sleep(1.0)  # reading and measuring 200,000 points takes several seconds
    assert process.poll() is None, "finished before it could be stopped"
    process.send_signal(signal.SIGTERM)
    stdout, stderr = process.communicate(timeout=60)
    assert (process.returncode, stderr, stdout) == (143, b"spline-cli: terminated\n", b"")


@pytest.fixture(scope="module")
def many_inputs(tmp_path_factory) -> list[Path]:
    """120 files of 3,000 points: with -n 64 to SVG, about ten seconds of work on two cores."""
    folder = tmp_path_factory.mktemp("many")
    t = np.arange(3000, dtype=float)
    paths = []
    for index in range(120):
        path = folder / f"f{index:03d}.txt"
        np.savetxt(path, np.column_stack([t, np.sin(t + index)]), fmt="%.6f")
        paths.append(path)
    return paths


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_signal_stops_a_batch_within_a_second_and_leaves_only_whole_outputs(tmp_path, many_inputs, name, jobs):
    """The workers stop in the middle of their files (not after every chunk
    handed to them) and remove their temporary files; each output that is
    there is complete: the bytes of the same file converted alone."""
    signum, status, line = STOPS[name]
    out = tmp_path / "out"
    process = start(["convert", "--out-dir", str(out), "--to", "svg", "-n", "64", "-j", jobs,
                     *map(str, many_inputs)], tmp_path)
    wait_for(lambda: out.is_dir() and any(name.endswith(".svg") for name in os.listdir(out)), process)
    sent = time.monotonic()
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=60)
    stopped_after = time.monotonic() - sent
    assert (process.returncode, stderr, stdout) == (status, line, b"")
    assert stopped_after < 1.0, f"took {stopped_after:.2f} s to stop"
    names = sorted(os.listdir(out))
    assert names and all(name.endswith(".svg") for name in names), names  # no temporary file
    assert len(names) < len(many_inputs)
    for name in names[:1] + names[-1:]:
        source = many_inputs[int(name[1:4])]
        alone = subprocess.run([str(CONSOLE_SCRIPT), "convert", str(source), "--to", "svg", "-n", "64"],
                               capture_output=True, timeout=60, check=True)
        assert (out / name).read_bytes() == alone.stdout, name


def test_temporary_files_name_their_host_and_process(tmp_path, big_input):
    (tmp_path / "big.txt").symlink_to(big_input)
    process = start(["convert", "big.txt", "-n", "64", "-o", "out.svg"], tmp_path)
    wait_for(lambda: any(name.endswith(".tmp") for name in os.listdir(tmp_path)), process)
    (temporary,) = [name for name in os.listdir(tmp_path) if name.endswith(".tmp")]
    process.kill()
    process.communicate(timeout=60)
    host = re.sub(r"[^A-Za-z0-9-]", "-", os.uname().nodename)[:32]
    assert re.fullmatch(rf"\.out\.svg\.spline-cli-{re.escape(host)}\.{process.pid}\.[a-z0-9_]+\.tmp", temporary)


def test_a_run_removes_the_temporary_files_a_killed_run_left_and_nothing_else(tmp_path, big_input):
    """kill -9 leaves its temporary file (nothing can remove it then); the
    next run that writes into that folder removes it, but not the temporary
    file of a process still running, another host's, or a file that only
    looks similar."""
    (tmp_path / "big.txt").symlink_to(big_input)
    killed = start(["convert", "big.txt", "-n", "64", "-o", "out.svg"], tmp_path)
    wait_for(lambda: any(name.endswith(".tmp") for name in os.listdir(tmp_path)), killed)
    killed.kill()
    killed.communicate(timeout=60)
    (left,) = [name for name in os.listdir(tmp_path) if name.endswith(".tmp")]
    host = re.sub(r"[^A-Za-z0-9-]", "-", os.uname().nodename)[:32]
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        kept = [f".b.csv.spline-cli-{host}.{sleeper.pid}.abcd1234.tmp",  # a live process's
                f".c.csv.spline-cli-other-host.{killed.pid}.abcd1234.tmp",  # another host's
                f".d.csv.{killed.pid}.tmp", "e.spline-cli.tmp", "notes.txt"]
        for name in kept:
            (tmp_path / name).write_text("keep\n")
        (tmp_path / "pts.txt").write_text("0 0\n1 1\n")
        completed = subprocess.run([str(CONSOLE_SCRIPT), "convert", "pts.txt", "-o", "pts.csv"], cwd=tmp_path,
                                   capture_output=True, timeout=60, check=False)
        assert (completed.returncode, completed.stderr) == (0, b"")
        assert left not in os.listdir(tmp_path)
        assert sorted(os.listdir(tmp_path)) == sorted(["big.txt", "pts.txt", "pts.csv", *kept])
    finally:
        sleeper.kill()
        sleeper.wait()


# ---------------------------------------------------------------- output files


@pytest.mark.parametrize("spelling", ["./pts.csv", "sub/../pts.csv", "link.csv", "hard.csv"])
def test_output_naming_an_input_by_another_path_is_refused(workdir, spelling):
    Path("pts.csv").write_text("0 0\n1 1\n")
    os.mkdir("sub")
    os.symlink("pts.csv", "link.csv")
    os.link("pts.csv", "hard.csv")
    result = invoke("convert", "pts.csv", "-o", spelling)
    assert result.exit_code == 2
    assert "is also an input: refusing to overwrite it" in result.stderr
    assert Path("pts.csv").read_text() == "0 0\n1 1\n"


def test_a_directory_that_refuses_new_files_is_a_clear_error(workdir, monkeypatch):
    # tests run as root, which chmod cannot stop: the refusal is simulated
    from spline_cli.writers import atomic as output

    def refused(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(output, "_create_temporary", refused)  # where the temporary file is created
    result = invoke("convert", "-o", "out.csv", stdin="0 0\n1 1\n")
    assert result.exit_code == 1
    assert result.stderr == "spline-cli: error: cannot write out.csv: Permission denied\n"
    assert_untouched(workdir)


class FullDisk:
    """A file object whose writes fail with ENOSPC once ``room`` bytes are in."""

    def __init__(self, stream, room: int) -> None:
        self.stream, self.room = stream, room

    def write(self, data) -> int:
        if len(data) > self.room:
            self.stream.write(bytes(data[: self.room]))
            self.room = 0
            raise OSError(errno.ENOSPC, "No space left on device")
        self.room -= len(data)
        return self.stream.write(data)

    def __getattr__(self, name):
        return getattr(self.stream, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.stream.close()


@pytest.mark.parametrize("fmt", ["csv", "json", "svg"])
def test_a_full_disk_mid_way_is_a_clear_error_and_nothing_half_written(workdir, monkeypatch, fmt):
    from spline_cli.writers import atomic as output

    real_fdopen = os.fdopen
    monkeypatch.setattr(output.os, "fdopen", lambda fd, mode: FullDisk(real_fdopen(fd, mode), 50_000))
    points = "".join(f"{i} {i % 7}\n" for i in range(2000))
    result = invoke("convert", "-n", "16", "--to", fmt, "-o", "out.csv", stdin=points)
    assert result.exit_code == 1
    assert result.stderr == "spline-cli: error: cannot write out.csv: No space left on device\n"
    assert_untouched(workdir)


def test_a_failing_rename_is_a_clear_error_and_removes_the_temporary(workdir, monkeypatch):
    from spline_cli.writers import atomic as output

    def cross_device(source, target):
        raise OSError(errno.EXDEV, "Invalid cross-device link")

    monkeypatch.setattr(output.os, "replace", cross_device)
    result = invoke("convert", "-o", "out.csv", stdin="0 0\n1 1\n")
    assert result.exit_code == 1
    assert result.stderr == "spline-cli: error: cannot write out.csv: Invalid cross-device link\n"
    assert_untouched(workdir)


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_out_dir_goes_on_after_a_file_that_cannot_be_written(workdir, monkeypatch, jobs):
    from spline_cli.writers import atomic as output

    real_replace = os.replace

    def full_for_b(source, target):
        if target.endswith("b.csv"):
            raise OSError(errno.ENOSPC, "No space left on device")
        real_replace(source, target)

    monkeypatch.setattr(output.os, "replace", full_for_b)
    for name in "abc":
        Path(f"{name}.txt").write_text("0 0\n1 1\n")
    os.mkdir("build")
    Path("build/b.csv").write_bytes(PRECIOUS)
    Path("c.txt").write_text("0 0\n1 x\n")
    result = invoke("convert", "--out-dir", "build", "-j", jobs, "a.txt", "b.txt", "c.txt")
    assert result.exit_code == 1
    assert result.stderr.splitlines() == ["spline-cli: error: cannot write build/b.csv: No space left on device",
                                          "spline-cli: error: c.txt:2:2: not a number: 'x'"]
    assert Path("build/b.csv").read_bytes() == PRECIOUS
    assert sorted(os.listdir("build")) == ["a.csv", "b.csv"]
    assert Path("build/a.csv").read_text().startswith("x,y\n0.0,0.0\n")


# ---------------------------------------------------------------- determinism

DETERMINISM_SCRIPT = r"""
import importlib.util, sys
from pathlib import Path
from click.testing import CliRunner
from spline_cli.cli.app import cli
spec = importlib.util.spec_from_file_location("run_cases", "samples/run_cases.py")
run_cases = importlib.util.module_from_spec(spec)
sys.modules["run_cases"] = run_cases
spec.loader.exec_module(run_cases)
compared = 0
for case in run_cases.read_manifest():
    for fmt in case.formats:
        golden = Path("tests/golden") / f"{case.name}.{fmt}"
        chunked = case.command_name == "convert"
        chunkings = [[], ["--chunk-segments", "1"], ["--chunk-segments", "7"]] if chunked else [[]]
        for chunking in chunkings:
            result = CliRunner().invoke(cli, case.arguments(fmt, "-") + chunking)
            if result.exit_code != 0 or result.stdout_bytes != golden.read_bytes():
                print("DIFFERS", case.name, fmt, *chunking)
            compared += 1
print("compared", compared)
"""


@pytest.mark.parametrize("threads", ["1", "2"])
def test_golden_cases_are_byte_identical_for_any_thread_count_and_chunking(threads):
    """Each thread setting in its own process (BLAS reads it at start-up);
    every golden case with the default, 1 and 7 segments per chunk."""
    env = {**os.environ, "OMP_NUM_THREADS": threads, "OPENBLAS_NUM_THREADS": threads, "MKL_NUM_THREADS": threads}
    completed = subprocess.run([sys.executable, "-c", DETERMINISM_SCRIPT], cwd=ROOT, env=env, capture_output=True,
                               text=True, timeout=300, check=False)
    assert completed.returncode == 0, completed.stderr
    lines = completed.stdout.splitlines()
    assert [line for line in lines if line.startswith("DIFFERS")] == []
    assert int(lines[-1].split()[1]) >= 3 * 2 * 10


def test_the_console_script_gives_the_golden_bytes_in_separate_processes(tmp_path):
    from importlib.util import module_from_spec, spec_from_file_location

    spec = spec_from_file_location("run_cases_for_determinism", ROOT / "samples" / "run_cases.py")
    run_cases = module_from_spec(spec)
    sys.modules[spec.name] = run_cases
    spec.loader.exec_module(run_cases)
    cases = run_cases.read_manifest()[:4]

    def convert(job):
        case, fmt, threads = job
        env = {**os.environ, "OMP_NUM_THREADS": threads, "OPENBLAS_NUM_THREADS": threads}
        completed = subprocess.run([str(CONSOLE_SCRIPT), *case.arguments(fmt, "-")], env=env, capture_output=True,
                                   timeout=120, check=False)
        return case, fmt, completed

    jobs = [(case, fmt, threads) for case in cases for fmt in case.formats for threads in ("1", "2")]
    with ThreadPoolExecutor(max_workers=4) as pool:
        for case, fmt, completed in pool.map(convert, jobs):
            assert completed.returncode == 0, completed.stderr
            assert completed.stdout == (ROOT / "tests" / "golden" / f"{case.name}.{fmt}").read_bytes(), case.name


# ---------------------------------------------------------------- security

HOSTILE_IDS = ["<script>alert(1)</script>", 'say "hi"', "fish & chips", "]]>", "<![CDATA[x]]>", "&amp;",
               "</title><script>x</script>", "' onload='alert(1)"]


@pytest.mark.parametrize("source", ["json", "csv"])
def test_svg_escapes_every_curve_id(source):
    if source == "json":
        stdin = json.dumps({"curves": [{"id": label, "points": [[i, 0], [i, 1]]}
                                       for i, label in enumerate(HOSTILE_IDS)]})
    else:
        quoted = ['"' + label.replace('"', '""') + '"' for label in HOSTILE_IDS]
        stdin = "curve,x,y\n" + "".join(f"{label},{i},0\n{label},{i},1\n" for i, label in enumerate(quoted))
    result = invoke("convert", "-t", "linear", "--to", "svg", "--show", "control,points", stdin=stdin)
    assert result.exit_code == 0, result.stderr
    root = etree.fromstring(result.stdout_bytes, etree.XMLParser(resolve_entities=False, no_network=True))
    assert [element for element in root.iter() if "script" in str(element.tag).lower()] == []
    titles = [element.text for element in root.iter(f"{SVG}title")]
    assert titles == HOSTILE_IDS
    assert b"<script" not in result.stdout_bytes and b"]]>" not in result.stdout_bytes


def test_svg_replaces_characters_xml_cannot_carry():
    stdin = json.dumps({"curves": [{"id": "bell\x07 esc\x1b", "points": [[0, 0], [1, 1]]},
                                   {"id": "b", "points": [[0, 0], [1, 1]]}]})
    result = invoke("convert", "--to", "svg", stdin=stdin)
    assert result.exit_code == 0
    titles = [element.text for element in etree.fromstring(result.stdout_bytes).iter(f"{SVG}title")]
    assert titles == ["bell\ufffd esc\ufffd", "b"]


def test_the_package_has_no_eval_pickle_or_network_code():
    forbidden = re.compile(r"\beval\(|\bexec\(|\bpickle\b|\bmarshal\b|\bshelve\b|\bsocket\b|\burlopen\(|"
                           r"\bhttp\.client\b|\brequests\b|\b__import__\(")
    found = []
    for path in sorted((ROOT / "spline_cli").glob("*.py")):
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
            if forbidden.search(line.split("#", 1)[0]):
                found.append(f"{path.name}:{number}: {line.strip()}")
    assert found == []


def test_converting_never_opens_a_socket(monkeypatch):
    import socket

    def no_network(*args, **kwargs):
        raise AssertionError("spline-cli opened a socket")

    monkeypatch.setattr(socket, "socket", no_network)
    monkeypatch.setattr(socket, "create_connection", no_network)
    for fmt in ("csv", "json", "svg"):
        result = invoke("convert", "--to", fmt, "--show", "control,points", stdin="[[0, 0], [1, 1], [2, 0]]")
        assert result.exit_code == 0, result.stderr


@pytest.mark.parametrize("stdin", [True, False], ids=["stdin", "file"])
def test_json_larger_than_the_limit_is_refused_clearly(workdir, monkeypatch, stdin):
    from spline_cli.readers import jsonin

    monkeypatch.setattr(jsonin, "MAX_JSON_BYTES", 100)
    text = json.dumps({"points": [[i, i] for i in range(20)]})
    assert len(text) > 100
    if stdin:
        result = invoke("convert", "-o", "out.csv", stdin=text)
        name = "<stdin>"
    else:
        Path("big.json").write_text(text)
        result = invoke("convert", "big.json", "-o", "out.csv")
        name = "big.json"
    assert result.exit_code == 1
    assert result.stderr == f"spline-cli: error: {name}: JSON input is larger than 1 GiB; use CSV for data this large\n"
    assert_untouched(workdir, *([] if stdin else ["big.json"]))
    small = json.dumps([[0, 0], [1, 1]])
    assert invoke("convert", stdin=small).exit_code == 0


def test_json_exactly_at_the_size_limit_is_read(monkeypatch):
    from spline_cli.readers import jsonin

    text = json.dumps([[0, 0], [1, 1]]).encode()
    monkeypatch.setattr(jsonin, "MAX_JSON_BYTES", len(text))
    assert invoke("convert", stdin=text).exit_code == 0
    monkeypatch.setattr(jsonin, "MAX_JSON_BYTES", len(text) - 1)
    assert "JSON input is larger than" in invoke("convert", stdin=text).stderr
