"""One large output on every core (pipeline.parallel, ``convert -j N``):
the same bytes for any worker count and chunk size, a worker's failure is
one line and the right exit status, a signal stops everything within a
second with no output, and small outputs fork nothing."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spline_cli.common.errors import DataError
from spline_cli.pipeline import convert as pipeline
from spline_cli.pipeline import parallel
from spline_cli.pipeline.convert import ConvertOptions, convert
from spline_cli.readers.store import PointStore
from spline_cli.writers.sampled import SvgOptions

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")

#: The outputs whose bytes must not depend on the worker count: (format, ConvertOptions fields).
CASES = {
    "csv": ("csv", {}),
    "json": ("json", {}),
    "svg polyline": ("svg", {}),
    "svg path": ("svg", {"svg": SvgOptions(style="path")}),
    "csv --fields": ("csv", {"fields": ("segment", "u", "x", "y", "speed", "curvature", "s")}),
    "json --fields": ("json", {"fields": ("t", "x", "y", "dx", "dy")}),
    "csv --spacing": ("csv", {"spacing": 0.25}),
    "svg --tolerance": ("svg", {"tolerance": 0.01}),
    "json --precision": ("json", {"precision": 3}),
}


def walk(count: int, seed: int) -> np.ndarray:
    return np.cumsum(np.random.default_rng(seed).standard_normal((count, 2)), axis=0)


def written(tmp_path: Path, source: Path, case: str, jobs: int, chunk_segments: int = 4096,
            name: str = "out") -> bytes:
    fmt, fields = CASES[case]
    options = replace(ConvertOptions(), jobs=jobs, chunk_segments=chunk_segments, **fields)
    target = tmp_path / f"{name}.{fmt}"
    convert([str(source)], str(target), None, fmt, options)
    return target.read_bytes()


@pytest.fixture
def every_curve_in_workers(monkeypatch):
    """Workers for any output, however small, and long curves made while
    written (indexed blocks) from the first sample: what the pool does for a
    million points, on inputs a test can afford."""
    monkeypatch.setattr(parallel, "PARALLEL_SAMPLES", 0)
    monkeypatch.setattr(pipeline, "EAGER_SAMPLES", 0)
    monkeypatch.setattr(pipeline, "EAGER_STREAMED_SEGMENTS", 0)
    monkeypatch.setattr(PointStore.__init__, "__defaults__", (64,))  # the points spilled to a file, as a million are


@pytest.mark.usefixtures("every_curve_in_workers")
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=st.sampled_from(sorted(CASES)), jobs=st.integers(1, 4), chunk_segments=st.integers(1, 40),
       count=st.integers(4, 300), seed=st.integers(0, 2**16))
def test_the_bytes_do_not_depend_on_the_worker_count_or_the_chunk_size(tmp_path_factory, case, jobs, chunk_segments,
                                                                       count, seed):
    folder = tmp_path_factory.mktemp("same")
    source = folder / "walk.csv"
    np.savetxt(source, walk(count, seed), delimiter=",", header="x,y", comments="", fmt="%.17g")
    alone = written(folder, source, case, jobs=1, name="alone")
    assert written(folder, source, case, jobs, chunk_segments) == alone


@pytest.mark.usefixtures("every_curve_in_workers")
@pytest.mark.parametrize("fmt", ["csv", "json", "svg"])
def test_several_curves_keep_their_order_and_labels(tmp_path, fmt):
    source = tmp_path / "curves.csv"
    rows = [f"{label},{x!r},{y!r}" for label in ("b", '"a, quoted"', "c") for x, y in walk(60, len(label)).tolist()]
    source.write_text("curve,x,y\n" + "\n".join(rows) + "\n")
    outputs = {}
    for jobs in (1, 3):
        target = tmp_path / f"out{jobs}.{fmt}"
        convert([str(source)], str(target), None, fmt, replace(ConvertOptions(), jobs=jobs, chunk_segments=7))
        outputs[jobs] = target.read_bytes()
    assert outputs[3] == outputs[1]


def test_jobs_one_and_small_outputs_start_no_worker(tmp_path, monkeypatch):
    def no_pool(*args, **kwargs):
        raise AssertionError("a worker pool was started")

    monkeypatch.setattr(parallel, "_Pool", no_pool)
    source = tmp_path / "small.csv"
    np.savetxt(source, walk(1000, 1), delimiter=",", fmt="%.17g")  # 15,985 samples: below the threshold
    for jobs in (1, 4):
        convert([str(source)], str(tmp_path / "out.csv"), None, "csv", replace(ConvertOptions(), jobs=jobs))
    monkeypatch.setattr(parallel, "PARALLEL_SAMPLES", 0)
    convert([str(source)], str(tmp_path / "out.csv"), None, "csv", replace(ConvertOptions(), jobs=1))


def test_the_threshold_is_between_a_small_and_a_large_conversion():
    """Below it a pool cannot pay (forking costs milliseconds, a block of
    65,536 rows takes ~10 ms to format); above, every output of a million
    points is formatted on every core."""
    assert 4 * parallel.WRITE_ROWS <= parallel.PARALLEL_SAMPLES <= 1_000_000


# ---------------------------------------------------------------- failures in a worker


def blocks(count: int = 12, rows: int = 100) -> list[np.ndarray]:
    return [np.full((rows, 2), float(index)) for index in range(count)]


def formatted_in_workers(format_block, jobs: int = 2) -> list:
    return list(parallel.parallel_texts(jobs, threshold=0)(format_block, blocks(), 1200))


def test_the_texts_come_back_in_order_whatever_worker_made_them():
    def text(block):
        time.sleep(0.02 if int(block[0, 0]) % 3 == 0 else 0.0)  # some workers late
        return f"{block[0, 0]:g}:{len(block)}\n".encode()

    assert formatted_in_workers(text, jobs=3) == [f"{index}:100\n".encode() for index in range(12)]


def test_a_text_too_large_for_its_slot_still_arrives_whole(monkeypatch):
    monkeypatch.setattr(parallel, "OUTPUT_SLOT_BYTES", 64)
    texts = formatted_in_workers(lambda block: b"%d" % block[0, 0] * 50)
    assert texts == [b"%d" % index * 50 for index in range(12)]


def test_a_data_error_in_a_worker_is_the_same_data_error():
    def refuse(block):
        if block[0, 0] == 7:
            raise DataError("sample 7 is not finite", source="walk.csv", line=3)
        return b"ok"

    with pytest.raises(DataError) as caught:
        formatted_in_workers(refuse)
    assert str(caught.value) == str(DataError("sample 7 is not finite", source="walk.csv", line=3))


def test_a_bug_in_a_worker_is_an_internal_error_naming_it():
    def broken(block):
        raise KeyError("no such column")

    with pytest.raises(RuntimeError, match=r"a formatting worker failed: KeyError: 'no such column'"):
        formatted_in_workers(broken)


def test_a_memory_error_in_a_worker_is_a_memory_error():
    def greedy(block):
        raise MemoryError

    with pytest.raises(MemoryError):
        formatted_in_workers(greedy)


def test_a_worker_killed_is_a_data_error_and_the_others_end(monkeypatch):
    started = []
    original = parallel._Pool.__init__

    def recorded(self, *args, **kwargs):
        original(self, *args, **kwargs)
        started.extend(worker.process for worker in self.workers)

    monkeypatch.setattr(parallel._Pool, "__init__", recorded)

    def killed(block):
        if block[0, 0] == 5:
            os.kill(os.getpid(), signal.SIGKILL)
        return b"ok"

    with pytest.raises(DataError, match=r"a process formatting the output was killed \(SIGKILL; out of memory\?\)"):
        formatted_in_workers(killed)
    assert started and all(process.exitcode is not None for process in started)


# ---------------------------------------------------------------- the command line


@pytest.fixture(scope="module")
def big_input(tmp_path_factory) -> Path:
    """200,000 points: with -n 64 to CSV, 12.8M rows, seconds of work on two processes."""
    path = tmp_path_factory.mktemp("big") / "big.txt"
    np.savetxt(path, walk(200_000, 3), fmt="%.6f")
    return path


def start(arguments: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([str(CONSOLE_SCRIPT), *arguments], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def children_of(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(child) for child in text.split()]


def formatting_workers(process: subprocess.Popen, count: int, seconds: float = 60) -> list[int]:
    """The conversion's worker processes, once ``count`` of them run and writing has begun."""
    deadline = time.monotonic() + seconds
    while True:
        assert process.poll() is None, "finished before its workers were seen"
        assert time.monotonic() < deadline
        workers = children_of(process.pid)
        if len(workers) >= count:
            return workers
        time.sleep(0.005)


def gone(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return True
    return status == "Z"


needs_proc = pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")


@needs_proc
@pytest.mark.parametrize("signum, status, line", [(signal.SIGINT, 130, b"spline-cli: interrupted\n"),
                                                  (signal.SIGTERM, 143, b"spline-cli: terminated\n")])
def test_a_signal_stops_the_parent_and_its_workers_within_a_second_leaving_no_output(tmp_path, big_input, signum,
                                                                                     status, line):
    process = start(["convert", str(big_input), "-n", "64", "-j", "2", "-o", "out.csv"], tmp_path)
    workers = formatting_workers(process, 2)
    time.sleep(0.2)
    sent = time.monotonic()
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=60)
    assert time.monotonic() - sent < 1.0
    assert (process.returncode, stderr, stdout) == (status, line, b"")
    assert os.listdir(tmp_path) == []
    assert all(gone(worker) for worker in workers)


@needs_proc
def test_a_killed_worker_is_one_line_exit_status_1_and_no_output(tmp_path, big_input):
    (tmp_path / "out.csv").write_bytes(b"precious\n")
    process = start(["convert", str(big_input), "-n", "64", "-j", "2", "-o", "out.csv"], tmp_path)
    workers = formatting_workers(process, 2)
    time.sleep(0.2)
    os.kill(workers[0], signal.SIGKILL)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 1, stderr
    assert stderr == (b"spline-cli: error: a process formatting the output was killed (SIGKILL; out of memory?):"
                      b" nothing was written; try --jobs 1\n")
    assert sorted(os.listdir(tmp_path)) == ["out.csv"]
    assert (tmp_path / "out.csv").read_bytes() == b"precious\n"
    assert all(gone(worker) for worker in workers)


@needs_proc
def test_workers_die_with_a_parent_killed_outright(tmp_path, big_input):
    process = start(["convert", str(big_input), "-n", "64", "-j", "2", "-o", "out.csv"], tmp_path)
    workers = formatting_workers(process, 2)
    process.kill()
    process.communicate(timeout=60)
    deadline = time.monotonic() + 2.0
    while not all(gone(worker) for worker in workers):
        assert time.monotonic() < deadline, "a worker outlived its parent"
        time.sleep(0.01)


@pytest.fixture(scope="module")
def medium_input(tmp_path_factory) -> Path:
    """20,000 points: with -n 16, 319,985 samples, above the threshold (2^18)."""
    path = tmp_path_factory.mktemp("medium") / "walk.txt"
    np.savetxt(path, walk(20_000, 5), fmt="%.17g")
    return path


@pytest.mark.parametrize("fmt", ["csv", "json", "svg"])
def test_every_kind_of_output_gets_the_bytes_of_one_job(tmp_path, medium_input, fmt):
    """-o FILE (the workers write into the temporary file themselves), -o -
    into a pipe, -o /dev/stdout onto a file the shell opened, and the same
    appending (>>): each the bytes of -j 1, the appended after what was there."""
    def run(jobs: str, output: str, stdout: object = subprocess.PIPE) -> bytes:
        result = subprocess.run([str(CONSOLE_SCRIPT), "convert", str(medium_input), "-j", jobs, "--to", fmt,
                                 "-o", output], stdout=stdout, stderr=subprocess.PIPE, timeout=120, cwd=tmp_path)
        assert (result.returncode, result.stderr) == (0, b"")
        return result.stdout

    run("1", "alone")
    alone = (tmp_path / "alone").read_bytes()
    (tmp_path / "file").write_bytes(b"old contents, longer than nothing\n" * 1000)
    run("2", "file")
    assert (tmp_path / "file").read_bytes() == alone
    assert run("2", "-") == alone
    with open(tmp_path / "shell", "wb") as shell:
        run("2", "/dev/stdout", shell)
    assert (tmp_path / "shell").read_bytes() == alone
    (tmp_path / "log").write_bytes(b"before\n")
    with open(tmp_path / "log", "ab") as log:
        run("2", "/dev/stdout", log)
    assert (tmp_path / "log").read_bytes() == b"before\n" + alone


@pytest.mark.usefixtures("every_curve_in_workers")
def test_workers_write_into_a_file_and_send_their_texts_for_a_stream(tmp_path, monkeypatch):
    """Which way the texts go: into the temporary output file at their
    offsets (os.pwrite by the workers), or back to this process for
    standard output, a pipe or a descriptor the shell opened."""
    ways = []
    monkeypatch.setattr(parallel._Pool, "write", lambda self, *args, original=parallel._Pool.write:
                        ways.append("pwrite") or original(self, *args))
    monkeypatch.setattr(parallel._Pool, "texts", lambda self, *args, original=parallel._Pool.texts:
                        ways.append("sent") or original(self, *args))
    source = tmp_path / "walk.csv"
    np.savetxt(source, walk(50, 6), delimiter=",", fmt="%.17g")
    options = replace(ConvertOptions(), jobs=2, chunk_segments=5)
    convert([str(source)], str(tmp_path / "out.csv"), None, "csv", options)
    assert ways == ["pwrite"]
    with open(tmp_path / "shell.csv", "wb") as shell:
        monkeypatch.setattr(sys, "stdout", open(shell.fileno(), "w", closefd=False))
        convert([str(source)], None, None, "csv", options)
        sys.stdout.flush()
    assert ways == ["pwrite", "sent"]
    assert (tmp_path / "shell.csv").read_bytes() == (tmp_path / "out.csv").read_bytes()


def test_a_worker_that_cannot_write_the_file_is_one_line_and_no_output(tmp_path, medium_input):
    """A write that fails in a worker (here the file size limit, EFBIG, as a
    full disk gives ENOSPC) is the parent's own "cannot write": exit 1,
    one line, the old file untouched, no temporary file left."""
    import resource

    (tmp_path / "out.csv").write_bytes(b"precious\n")

    def limited() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 20, resource.RLIM_INFINITY))

    result = subprocess.run([str(CONSOLE_SCRIPT), "convert", str(medium_input), "-j", "2", "-o", "out.csv"],
                            capture_output=True, timeout=120, cwd=tmp_path, preexec_fn=limited)
    assert (result.returncode, result.stderr) == (1, b"spline-cli: error: cannot write out.csv: File too large\n")
    assert os.listdir(tmp_path) == ["out.csv"]
    assert (tmp_path / "out.csv").read_bytes() == b"precious\n"


def test_the_command_line_gives_the_same_bytes_with_one_and_two_jobs(tmp_path):
    source = tmp_path / "walk.txt"
    np.savetxt(source, walk(40_000, 4), fmt="%.17g")  # 639,985 samples: above the threshold (2^18)
    outputs = []
    for jobs in ("1", "2"):
        result = subprocess.run([str(CONSOLE_SCRIPT), "convert", str(source), "-j", jobs, "--to", "json"],
                                capture_output=True, timeout=120, check=True)
        outputs.append(result.stdout)
    assert outputs[0] == outputs[1]


# ---------------------------------------------------------------- what forked workers share


def test_a_spilled_point_store_reads_its_rows_while_a_forked_process_reads_the_same_file():
    """A million points spill to a temporary file (readers.store) whose
    offset a forked worker shares: reads by offset (os.pread) give each
    process its own rows; seek-then-read let one process's seek move the
    other's read (wrong samples with -j 2, found on the 1M-point benchmark)."""
    rows = np.arange(2 * 50_000, dtype=np.float64).reshape(-1, 2)
    store = PointStore(2, spill_rows=1024)
    for first in range(0, rows.shape[0], 5000):
        store.append(rows[first : first + 5000])
    assert store.spilled

    def wrong_reads(seed: int) -> int:
        starts = np.random.default_rng(seed).integers(0, rows.shape[0] - 500, 3000).tolist()
        return sum(not np.array_equal(store[start : start + 500], rows[start : start + 500]) for start in starts)

    child = os.fork()
    if child == 0:  # pragma: no cover - the child's verdict is its exit status
        os._exit(min(wrong_reads(1), 100))
    wrong_here = wrong_reads(2)
    _, status = os.waitpid(child, 0)
    assert (wrong_here, os.waitstatus_to_exitcode(status)) == (0, 0)


@settings(max_examples=50, deadline=None)
@given(values=st.lists(st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)), min_size=1, max_size=600),
       precision=st.sampled_from([None, 0, 2, 5]))
def test_a_blocks_bounds_are_those_of_the_numbers_an_svg_writes(values, precision):
    """The bounding pass of an SVG polyline (in the workers, or here) takes
    min and max first at full precision and prepares only them: the same
    numbers as the bounds of the written (prepared) coordinates, -0.0 as 0.0."""
    from spline_cli.writers.numbers import prepare
    from spline_cli.writers.svg import block_bounds

    block = np.array(values + [(-0.0, -0.0)], dtype=float)
    written = prepare(block, precision)
    expected = [[written[:, 0].min(), written[:, 1].min()], [written[:, 0].max(), written[:, 1].max()]]
    bounds = block_bounds(precision, block)
    assert bounds.shape == (1, 2, 2)
    assert bounds[0].tolist() == expected
    assert not np.signbit(bounds[bounds == 0.0]).any()  # -0.0 is written 0.0
    assert block_bounds(precision, block[:0]).shape == (0, 2, 2)
