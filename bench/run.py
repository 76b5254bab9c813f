"""The benchmark of issue 3: spline-cli against its peers, side by side.

    .venv/bin/python bench/run.py [--quick] [--runs 3] [--write-results] [--only GROUP,...]
    bench/.venv/bin/python bench/run.py --only analysis [--points 1000000] [--runs 3] [--write-results]

It generates its inputs with a fixed seed into bench/data/ (reused when they
exist; ``rm -rf bench/data`` regenerates them), installs GNU plotutils with apt
when its ``spline`` is missing (the peer is skipped, with a message, where that
is not possible), runs every job as a child process and measures its wall time
and its peak resident memory (``os.wait4``'s ru_maxrss: the largest of the
child and of the processes it waited for, not their sum). Linux counts the
memory a child shares with its parent at fork() into the child's ru_maxrss, so
this process keeps itself small (numpy is imported only in the child that
generates the inputs), and a peak no higher than that of `true` started the
same way is shown as "≤ N" (a floor, not a measurement). The commands of one
group are run round-robin, the start rotating every round, so that noise on
this shared machine hits spline-cli and its peer alike; the table shows the
median wall time and the largest peak RSS over the runs.

Groups (``--only``): small, batch, 100k, 1m, mem1m, mem10m (skipped by --quick),
analysis (issue 10, "analysis at the speed of conversion": --spacing, --tolerance,
--fields and info against the plain conversion of the same --points-point walk,
the 1M walk or its first --points lines; its own heading in RESULTS.md, and
written alone it leaves the rest of RESULTS.md as it was), issue13 (issue 13's
targets side by side: 1M points with --jobs 2 and 1 against plotutils with the
summed RSS of the process tree, JSON and SVG against CSV, start-up against
`python -c "import numpy"`, the README's `$?` Makefile against a plotutils
per-file Makefile and a rebuild after one touch, the Dask recipe against
--out-dir; its own heading too: ``--only issue13 --write-results``).
Only the standard library and numpy are used (the Dask row runs
bench/peers/dask_batch.py, skipped without dask.distributed).
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field

BENCH = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(BENCH)
DATA = os.path.join(BENCH, "data")
OUT = os.path.join(BENCH, "out")
LOGS = os.path.join(OUT, "logs")
RESULTS = os.path.join(BENCH, "RESULTS.md")
SCIPY_SCRIPT = os.path.join(BENCH, "peers", "scipy_script.py")

SEED = 20240603
SAMPLES = 16  # per segment, spline-cli's default
SMALL_FILES = 1000
SMALL_POINTS = 20
MEMORY_TYPES = ("hermite", "cardinal", "catmull-rom", "bspline", "linear")
MEMORY_LIMIT_MB = 100
GROUPS = ("small", "batch", "100k", "1m", "mem1m", "mem10m", "analysis", "issue13")
SIZES = {"100k": 100_000, "1m": 1_000_000, "10m": 10_000_000}
CHUNK_ROWS = 250_000  # rows per chunk when writing the inputs
MIB = 1024 * 1024
# The analysis group (issue 10).
ANALYSIS_POINTS = SIZES["1m"]  # --points: the 1M walk, or its first --points lines
CALIBRATION_POINTS = 20_000  # the prefix --spacing's and --tolerance's parameters are calibrated on
ALL_FIELDS = "segment,u,t,x,y,dx,dy,ddx,ddy,speed,curvature,s"
ANALYSIS_RATIO = 3.0  # target: wall time <= 3x the plain conversion of the same run
ANALYSIS_MB = 100  # target: peak RSS <= 100 MB
ANALYSIS_HEADING = "## Analysis at the speed of conversion (issue 10)"


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def rel(path: str) -> str:
    """A path relative to the repository (the children run there)."""
    return os.path.relpath(path, ROOT)


# ------------------------------------------------------------------ inputs


def walk_path(size: str, tangents: bool = False) -> str:
    return os.path.join(DATA, f"walk_{size}{'_tangents' if tangents else ''}.txt")


def write_walk(size: str, with_tangents: bool) -> None:
    """A 2-D random walk of SIZES[size] points, written chunk by chunk.

    ``walk_<size>.txt``: x y per line, '%.17g', whitespace-separated (what
    plotutils reads). With ``with_tangents`` also ``walk_<size>_tangents.txt``:
    the same points with a tangent each, x y dx dy, no header (what
    ``--type hermite`` reads): the tangent is the step to the next point.
    """
    import numpy as np

    count = SIZES[size]
    targets = [walk_path(size)] + ([walk_path(size, True)] if with_tangents else [])
    if all(os.path.exists(path) for path in targets):
        return
    started = time.perf_counter()
    rng = np.random.default_rng([SEED, count])
    temporaries = [path + ".tmp" for path in targets]
    handles = [open(path, "w") for path in temporaries]
    try:
        position = np.zeros(2)
        for start in range(0, count, CHUNK_ROWS):
            rows = min(CHUNK_ROWS, count - start)
            steps = rng.standard_normal((rows, 2))
            # p[k+1] = p[k] + step[k], summed in order: the same numbers for any chunk size.
            points = np.cumsum(np.vstack([position, steps[:-1]]), axis=0)
            position = points[-1] + steps[-1]
            handles[0].write("%.17g %.17g\n" * rows % tuple(points.ravel()))
            if with_tangents:
                both = np.hstack([points, steps])
                handles[1].write("%.17g %.17g %.17g %.17g\n" * rows % tuple(both.ravel()))
    finally:
        for handle in handles:
            handle.close()
    for temporary, path in zip(temporaries, targets, strict=True):
        os.replace(temporary, path)
    log(f"generated {', '.join(rel(p) for p in targets)} in {time.perf_counter() - started:.1f} s")


def ten_point_path() -> str:
    return os.path.join(DATA, "ten.csv")


def small_paths() -> list[str]:
    return [os.path.join(DATA, "small", f"p{index:04d}.txt") for index in range(SMALL_FILES)]


def write_small_inputs() -> None:
    import numpy as np

    if not os.path.exists(ten_point_path()):
        rng = np.random.default_rng([SEED, 10])
        points = np.cumsum(rng.standard_normal((10, 2)), axis=0)
        with open(ten_point_path() + ".tmp", "w") as handle:
            handle.write("x,y\n" + "%.17g,%.17g\n" * 10 % tuple(points.ravel()))
        os.replace(ten_point_path() + ".tmp", ten_point_path())
    paths = small_paths()
    if all(os.path.exists(path) for path in paths):
        return
    os.makedirs(os.path.dirname(paths[0]), exist_ok=True)
    rng = np.random.default_rng([SEED, SMALL_FILES, SMALL_POINTS])
    for path in paths:
        points = np.cumsum(rng.standard_normal((SMALL_POINTS, 2)), axis=0)
        with open(path, "w") as handle:
            handle.write("%.17g %.17g\n" * SMALL_POINTS % tuple(points.ravel()))
    log(f"generated {SMALL_FILES} files of {SMALL_POINTS} points in {rel(os.path.dirname(paths[0]))}/")


def analysis_input(points: int) -> str:
    """The first ``points`` points of the 1M walk (the walk itself for 1M)."""
    return walk_path("1m") if points == SIZES["1m"] else os.path.join(DATA, f"walk_1m_first_{points}.txt")


def polygon_path(source: str) -> str:
    """The sidecar holding the length of ``source``'s control polygon (written with the inputs)."""
    return source + ".polygon"


def write_analysis_inputs(points: int) -> None:
    """The analysis input and its calibration prefix, each with its polygon length beside it.

    A prefix is the first lines of ``walk_1m.txt``, byte for byte, so the
    calibration sees the same points as the start of the measured input.
    """
    import numpy as np

    if not os.path.exists(walk_path("1m")):
        write_walk("1m", with_tangents=False)
    for count in sorted({points, min(points, CALIBRATION_POINTS)}):
        path = analysis_input(count)
        if not os.path.exists(path):
            with open(walk_path("1m"), "rb") as source, open(path + ".tmp", "wb") as target:
                for _ in range(count):
                    target.write(source.readline())
            os.replace(path + ".tmp", path)
            log(f"wrote {rel(path)}: the first {count:,} points of {rel(walk_path('1m'))}")
        if not os.path.exists(polygon_path(path)):
            xy = np.loadtxt(path)
            length = math.fsum(np.hypot(*np.diff(xy, axis=0).T).tolist())
            with open(polygon_path(path) + ".tmp", "w") as handle:
                handle.write(f"{length!r}\n")
            os.replace(polygon_path(path) + ".tmp", polygon_path(path))


def generate_inputs(groups: set[str], points: int = ANALYSIS_POINTS) -> None:
    """Write the inputs the groups need (run in a child: numpy stays out of this process)."""
    os.makedirs(DATA, exist_ok=True)
    if groups & {"small", "batch"}:
        write_small_inputs()
    if "100k" in groups:
        write_walk("100k", with_tangents=False)
    if groups & {"1m", "mem1m"}:
        write_walk("1m", with_tangents=True)
    if "mem10m" in groups:
        write_walk("10m", with_tangents=True)
    if "analysis" in groups:
        write_analysis_inputs(points)
    if "issue13" in groups:
        write_small_inputs()
        write_walk("1m", with_tangents=False)


# ------------------------------------------------------------------ plotutils


def ensure_plotutils(install: bool) -> tuple[str | None, str]:
    """The path of plotutils' ``spline`` and its version line, or None and why not."""
    found = shutil.which("spline")
    if found is None and not install:
        return None, "plotutils' `spline` is not installed (--no-install: not trying apt)"
    if found is None:
        found = _apt_install_plotutils()
    if found is None:
        return None, "plotutils' `spline` is not installed and could not be installed with apt"
    try:
        version = subprocess.run([found, "--version"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError) as error:
        return None, f"{found} does not run: {error}"
    if "plotutils" not in version:
        # Another program named spline: not the peer we mean.
        return None, f"{found} is not GNU plotutils' spline (--version: {version.strip()[:60]!r})"
    return found, version.splitlines()[0].strip()


def _apt_install_plotutils() -> str | None:
    apt = shutil.which("apt-get")
    if apt is None:
        log("plotutils: `spline` is missing and apt-get is not available: skipping the plotutils peer")
        return None
    prefix: list[str] = []
    if os.geteuid() != 0:
        sudo = shutil.which("sudo")
        if sudo is None:
            log("plotutils: `spline` is missing, not root and no sudo: skipping the plotutils peer")
            return None
        prefix = [sudo, "-n"]
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    for command in ([apt, "update"], [apt, "install", "-y", "plotutils"]):
        log(f"plotutils: running {' '.join(prefix + command)}")
        try:
            done = subprocess.run(prefix + command, env=env, capture_output=True, text=True, timeout=900)
        except (OSError, subprocess.SubprocessError) as error:
            log(f"plotutils: {command[1]} failed ({error}): skipping the plotutils peer")
            return None
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["no message"])[-1]
            log(f"plotutils: apt-get {command[1]} exited {done.returncode} ({last}): skipping the plotutils peer")
            return None
    return shutil.which("spline")


# ------------------------------------------------------------------ measuring


@dataclass
class Run:
    wall: float
    peak_mb: float
    code: int
    stderr: str = ""
    floor_mb: float = 0.0  # ru_maxrss of `true` started the same way: what any child gets from fork()
    tree_mb: float | None = None  # the largest sum of RSS over the child's process group, polled
    cpu: float = 0.0  # user + system seconds of the child and the children it waited for


@dataclass
class Command:
    """One program to time: argv (or a bash script), where its output goes."""

    key: str
    argv: list[str]
    stdout: str | None = None  # a file for the child's standard output
    output: str | None = None  # the file (or directory) the command writes
    expect_rows: int | None = None  # lines in a CSV output, header included
    clean: list[str] = field(default_factory=list)  # directories emptied before each run
    runs: list[Run] = field(default_factory=list)
    failed: Run | None = None
    checks: list[str] = field(default_factory=list)
    lines: int | None = None  # lines of the output file (header included), counted by _check
    env: dict[str, str | None] = field(default_factory=dict)  # environment changes (None: unset)
    tree: bool = False  # also poll the summed RSS of the child's process group (its workers)
    cwd: str = ROOT

    def median_cpu(self) -> float | None:
        return median([run.cpu for run in self.runs]) if self.runs else None

    def tree_mb(self) -> float | None:
        peaks = [run.tree_mb for run in self.runs if run.tree_mb is not None]
        return max(peaks) if peaks else None

    def median_wall(self) -> float | None:
        return median([run.wall for run in self.runs]) if self.runs else None

    def peak_mb(self) -> float | None:
        return max(run.peak_mb for run in self.runs) if self.runs else None

    def at_floor(self) -> bool:
        """True when the peak is no more than what the child shared with this process at fork()."""
        return bool(self.runs) and all(run.peak_mb <= run.floor_mb + 0.5 for run in self.runs)


def median(values: list[float]) -> float:
    ordered = sorted(values)
    middle = len(ordered) // 2
    return ordered[middle] if len(ordered) % 2 else (ordered[middle - 1] + ordered[middle]) / 2


class Runner:
    def __init__(self, memory_limit_mb: int | None, timeout: float) -> None:
        self.memory_limit = memory_limit_mb * MIB if memory_limit_mb else None
        self.timeout = timeout
        self.elapsed: dict[str, float] = {}

    def _limit(self) -> None:
        if self.memory_limit is not None:
            resource.setrlimit(resource.RLIMIT_AS, (self.memory_limit, self.memory_limit))

    def run_once(self, command: Command) -> Run:
        for directory in command.clean:
            shutil.rmtree(directory, ignore_errors=True)
            os.makedirs(directory)
        os.makedirs(LOGS, exist_ok=True)
        error_path = os.path.join(LOGS, command.key + ".stderr")
        stdout = open(command.stdout, "wb") if command.stdout else subprocess.DEVNULL
        env = None
        if command.env:
            env = {name: value for name, value in {**os.environ, **command.env}.items() if value is not None}
        with open(error_path, "wb") as stderr:
            started = time.perf_counter()
            child = subprocess.Popen(
                command.argv, cwd=command.cwd, stdin=subprocess.DEVNULL, stdout=stdout, stderr=stderr,
                preexec_fn=self._limit, start_new_session=True, env=env,
            )
            timer = threading.Timer(self.timeout, _kill_group, (child.pid,))
            timer.start()
            poller = TreePoller(child.pid) if command.tree else None
            try:
                _, status, usage = os.wait4(child.pid, 0)
            except BaseException:
                _kill_group(child.pid)
                child.wait()
                raise
            finally:
                timer.cancel()
                if poller is not None:
                    poller.stop()
            wall = time.perf_counter() - started
        child.returncode = os.waitstatus_to_exitcode(status)
        if stdout is not subprocess.DEVNULL:
            stdout.close()
        with open(error_path, errors="replace") as handle:
            lines = [line.strip() for line in handle if line.strip()]
        message = lines[0] if lines else ""
        if message.startswith("Traceback") and len(lines) > 1:
            message = lines[-1]  # a Python traceback: its last line says what went wrong
        if child.returncode < 0:
            name = signal.Signals(-child.returncode).name
            message = f"killed by {name}" + (" (timeout)" if wall >= self.timeout else "") + (
                f": {message}" if message else "")
        return Run(wall, usage.ru_maxrss / 1024, child.returncode, message,
                   tree_mb=poller.peak / MIB if poller is not None and poller.peak else None,
                   cpu=usage.ru_utime + usage.ru_stime)

    def run_group(self, name: str, commands: list[Command], runs: int) -> None:
        """``runs`` rounds of every command, the start rotating each round."""
        started = time.perf_counter()
        calibration = Command("floor", [shutil.which("true") or "/bin/true"])
        for round_ in range(runs):
            shift = round_ % len(commands)
            # The peak RSS that a child started from this process shows even when it does nothing.
            floor = self.run_once(calibration).peak_mb
            for command in commands[shift:] + commands[:shift]:
                if command.failed is not None:
                    continue  # a failed command is not repeated
                run = self.run_once(command)
                run.floor_mb = floor
                status = f"{run.wall:8.3f} s {run.peak_mb:8.1f} MB (floor {run.floor_mb:.1f})"
                if run.code != 0:
                    command.failed = run
                    status += f"  FAILED (exit {run.code}): {run.stderr}"
                else:
                    command.runs.append(run)
                    _check(command)
                log(f"[{name} {round_ + 1}/{runs}] {command.key:<24} {status}")
                _remove_output(command)
        self.elapsed[name] = self.elapsed.get(name, 0.0) + time.perf_counter() - started


class TreePoller:
    """The largest sum of resident memory over a process group (the child,
    started in its own session, and every worker it forks), from /proc every
    POLL_SECONDS: ru_maxrss gives the largest single process, not the sum.
    A peak shorter than the interval can be missed."""

    POLL_SECONDS = 0.02

    def __init__(self, group: int) -> None:
        self.group = group
        self.peak = 0
        self.page = os.sysconf("SC_PAGE_SIZE")
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._poll, daemon=True)
        self._thread.start()

    def _poll(self) -> None:
        while not self._done.is_set():
            self.peak = max(self.peak, self.resident())
            self._done.wait(self.POLL_SECONDS)

    def resident(self) -> int:
        total = 0
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                with open(f"/proc/{entry}/stat", "rb") as handle:
                    fields = handle.read().rsplit(b")", 1)[1].split()
                if int(fields[2]) != self.group:  # the process group, after state and parent
                    continue
                with open(f"/proc/{entry}/statm", "rb") as handle:
                    total += int(handle.read().split()[1]) * self.page
            except (OSError, IndexError, ValueError):
                continue  # gone meanwhile
        return total

    def stop(self) -> None:
        self._done.set()
        self._thread.join()


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def _remove_output(command: Command) -> None:
    """Big outputs are deleted after each run (the 10M CSV is ~6 GB)."""
    for path in (command.output, command.stdout):
        if path and os.path.isfile(path):
            os.remove(path)


def count_lines(path: str) -> int:
    lines = 0
    with open(path, "rb") as handle:
        # Small blocks: memory this process touches raises the floor of every later child.
        while block := handle.read(1 << 20):
            lines += block.count(b"\n")
    return lines


def _check(command: Command) -> None:
    """Record what the output looks like (once per command)."""
    if command.checks:
        return
    path = command.output or command.stdout
    if path is None:
        return
    if not os.path.exists(path):
        command.checks.append(f"{command.key}: no output file {rel(path)}")
        return
    if os.path.isdir(path):
        files = os.listdir(path)
        command.checks.append(f"{command.key}: {len(files)} files in {rel(path)}/")
        return
    if path.endswith(".svg"):
        with open(path, "rb") as handle:
            handle.seek(max(0, os.path.getsize(path) - 64))
            ending = handle.read()
        verdict = "ends with </svg>" if b"</svg>" in ending else "does NOT end with </svg>"
        size = os.path.getsize(path)
        shown = f"{size / MIB:.0f} MB" if size >= MIB else f"{size / 1024:.1f} KB"
        command.checks.append(f"{command.key}: SVG of {shown}, {verdict}")
        return
    lines = command.lines = count_lines(path)
    note = f"{command.key}: {lines:,} lines"
    if command.expect_rows is not None:
        note += " as expected" if lines == command.expect_rows else f" (expected {command.expect_rows:,}: MISMATCH)"
    command.checks.append(note)



# ------------------------------------------------------------------ jobs


@dataclass
class Row:
    job: str
    cli: Command
    peer: Command | None = None
    peer_name: str = ""
    target: str = "info"  # "ratio<=X", "ratio<X", "mb<=X" or "info"
    skipped: str = ""  # why the peer is missing


def spline_cli() -> str:
    beside = os.path.join(os.path.dirname(sys.executable), "spline-cli")
    return beside if os.path.exists(beside) else (shutil.which("spline-cli") or "spline-cli")


def cli_command(key: str, source: str, fmt: str, curve: str = "cardinal", points: int | None = None) -> Command:
    output = os.path.join(OUT, f"{key}.{fmt}")
    argv = [spline_cli(), "convert", rel(source), "--type", curve, "-n", str(SAMPLES), "-o", rel(output)]
    expect = None
    if fmt == "csv" and points is not None:
        segments = points + 1 if curve == "bspline" else points - 1  # the default ends: clamped
        expect = SAMPLES * segments + 1 + 1  # samples and the header
    return Command(key, argv, output=output, expect_rows=expect)


def plotutils_command(key: str, spline: str, source: str, points: int) -> Command:
    intervals = SAMPLES * (points - 1)
    argv = [spline, "-d", "2", "-a", "-s", "-P", "17", "-n", str(intervals), rel(source)]
    return Command(key, argv, stdout=os.path.join(OUT, f"{key}.txt"), expect_rows=intervals + 1)


def scipy_command(key: str, source: str, points: int) -> Command:
    output = os.path.join(OUT, f"{key}.csv")
    argv = [sys.executable, rel(SCIPY_SCRIPT), rel(source), rel(output), "-n", str(SAMPLES)]
    return Command(key, argv, output=output, expect_rows=SAMPLES * (points - 1) + 2)


def curve_jobs(size: str, spline: str | None, why: str, runs: int, runner: Runner, svg: bool) -> list[Row]:
    points = SIZES[size]
    label = {"100k": "100k", "1m": "1M"}[size]
    source = walk_path(size)
    cli_csv = cli_command(f"cli-{size}-cardinal-csv", source, "csv", points=points)
    scipy = scipy_command(f"scipy-{size}", source, points)
    group = [cli_csv, scipy]
    plotutils = plotutils_command(f"plotutils-{size}", spline, source, points) if spline else None
    if plotutils:
        group.insert(1, plotutils)
    cli_svg = cli_command(f"cli-{size}-cardinal-svg", source, "svg") if svg else None
    if cli_svg:
        group.append(cli_svg)
    runner.run_group(size, group, runs)
    info = size != "1m"
    rows = [
        Row(f"{label} pts → CSV, cardinal, -n 16, full precision", cli_csv, plotutils, "plotutils spline -P 17",
            "info" if info else "ratio<=0.25", "" if plotutils else why),
        Row(f"{label} pts → CSV, cardinal, -n 16, full precision", cli_csv, scipy, "scipy script",
            "info" if info else "ratio<=0.10"),
    ]
    if cli_svg:
        rows.append(Row(f"{label} pts → one SVG polyline", cli_svg, cli_csv, "spline-cli's own CSV", "ratio<=1.2"))
    return rows


def memory_jobs(size: str, runs: int, runner: Runner, done: dict[str, Command]) -> list[Row]:
    points = SIZES[size]
    label = {"1m": "1M", "10m": "10M"}[size]
    commands = {}
    for curve in MEMORY_TYPES:
        source = walk_path(size, tangents=curve == "hermite")
        for fmt in ("csv", "svg"):
            key = f"cli-{size}-{curve}-{fmt}"
            commands[(curve, fmt)] = done.get(key) or cli_command(key, source, fmt, curve, points)
    todo = [command for command in commands.values() if command.key not in done]
    runner.run_group(f"mem{size}", todo, runs)
    return [
        Row(f"memory: {label} pts, {curve} → {fmt.upper()}", command, target=f"mb<={MEMORY_LIMIT_MB}")
        for (curve, fmt), command in commands.items()
    ]


def small_job(runs: int, runner: Runner) -> list[Row]:
    output = os.path.join(OUT, "cli-ten-svg.svg")
    cli = Command("cli-ten-svg", [spline_cli(), "convert", rel(ten_point_path()), "-o", rel(output)], output=output)
    numpy = Command("python-import-numpy", [sys.executable, "-c", "import numpy"])
    runner.run_group("small", [cli, numpy], runs)
    return [Row("10-point CSV → SVG", cli, numpy, 'python -c "import numpy"', "ratio<=1.3")]


def batch_job(spline: str | None, why: str, runs: int, runner: Runner) -> list[Row]:
    paths = [rel(path) for path in small_paths()]
    cli_dir = os.path.join(OUT, "batch")
    cli = Command("cli-batch", [spline_cli(), "convert", "--out-dir", rel(cli_dir), *paths], clean=[cli_dir])
    cli.output = cli_dir
    group = [cli]
    loop = None
    if spline:
        loop_dir = os.path.join(OUT, "plotutils-batch")
        # The same work as spline-cli's: 16 samples per segment, full precision.
        script = (
            f'for f in {shlex.quote(rel(os.path.dirname(paths[0])))}/*.txt; do '
            f'{shlex.quote(spline)} -d 2 -a -s -P 17 -n {SAMPLES * (SMALL_POINTS - 1)} "$f" '
            f'> {shlex.quote(rel(loop_dir))}/"${{f##*/}}"; done'
        )
        loop = Command("plotutils-batch-loop", ["bash", "-c", script], clean=[loop_dir])
        loop.output = loop_dir
        group.append(loop)
    runner.run_group("batch", group, runs)
    return [Row(f"batch: {SMALL_FILES} files of {SMALL_POINTS} pts, one --out-dir call", cli, loop,
                "bash loop of plotutils spline", "ratio<1", "" if loop else why)]


# ------------------------------------------------------------------ the table


def _seconds(value: float) -> str:
    return f"{value:.3f}" if value < 1 else f"{value:.2f}" if value < 100 else f"{value:.0f}"


def _cells(command: Command | None) -> tuple[str, str]:
    if command is None:
        return "—", "—"
    if command.failed is not None:
        run = command.failed
        return f"FAILED (exit {run.code}): {run.stderr[:120].replace('|', '/')}", f"{run.peak_mb:.0f}"
    peak = f"{command.peak_mb():.0f}"
    return _seconds(command.median_wall()), f"≤ {peak}" if command.at_floor() else peak


def _target_text(target: str) -> str:
    if target == "info":
        return "info"
    kind, value = target.split("<=") if "<=" in target else target.split("<")
    op = "≤" if "<=" in target else "<"
    if kind == "mb":
        return f"peak {op} {value} MB"
    if value == "0.10":
        return "≤ 0.10 (10× faster)"
    return f"{op} {value}"


def verdict(row: Row) -> tuple[str, str]:
    """(ratio text, met text)."""
    cli, peer = row.cli, row.peer
    if row.target.startswith("mb"):
        if cli.failed is not None:
            return "—", "NOT MET (failed)"
        limit = float(row.target.split("<=")[1])
        return "—", "met" if cli.peak_mb() <= limit else "NOT MET"
    if cli.failed is not None:
        return "—", "—" if row.target == "info" else "NOT MET (failed)"
    if peer is None or peer.failed is not None or not peer.runs:
        return "—", "n/a (peer skipped)" if peer is None else "n/a (peer failed)"
    ratio = cli.median_wall() / peer.median_wall()
    text = f"{ratio:.2f}"
    if row.target == "info":
        return text, "—"
    limit = float(row.target.split("<")[-1].lstrip("="))
    met = ratio <= limit if "<=" in row.target else ratio < limit
    return text, "met" if met else "NOT MET"


def table(rows: list[Row]) -> str:
    lines = [
        "| job | spline-cli s | spline-cli MB | peer | peer s | peer MB | ratio | target | met |",
        "|---|---:|---:|---|---:|---:|---:|---|---|",
    ]
    for row in rows:
        cli_s, cli_mb = _cells(row.cli)
        peer_s, peer_mb = _cells(row.peer)
        peer_name = row.peer_name or "—"
        if row.skipped:
            peer_name, peer_s, peer_mb = f"{row.peer_name} (skipped)", "—", "—"
        ratio, met = verdict(row)
        lines.append(f"| {row.job} | {cli_s} | {cli_mb} | {peer_name} | {peer_s} | {peer_mb} | {ratio} | "
                     f"{_target_text(row.target)} | {met} |")
    return "\n".join(lines)


def notes(rows: list[Row], runner: Runner, plotutils_note: str, args: argparse.Namespace) -> list[str]:
    seen, checks = set(), []
    for row in rows:
        for command in (row.cli, row.peer):
            if command is not None and command.key not in seen:
                seen.add(command.key)
                checks.extend(command.checks)
    result = [
        f"Runs: {args.runs} per command (the 10M memory jobs: 1; the 10-point job: {args.small_runs}); "
        "wall = median, MB = the largest peak RSS over the runs (ru_maxrss of the child and of the children "
        "it waited for, in MiB; \"≤ N\": not above what `true` shows when started the same way, since Linux "
        "counts the memory a child shares with this process at fork() into its ru_maxrss: only a bound); "
        "ratio = spline-cli's median / the peer's median.",
        f"plotutils: {plotutils_note}",
        "Time per group: " + ", ".join(f"{name} {seconds:.0f} s" for name, seconds in runner.elapsed.items()),
        "Output checks (lines include a CSV header): " + "; ".join(checks),
    ]
    if args.memory_limit_mb:
        result.append(f"Every child ran with an address-space limit (RLIMIT_AS) of {args.memory_limit_mb} MiB "
                      "(--memory-limit-mb), so that a runaway run fails instead of exhausting the shared machine.")
    if args.quick:
        result.append("--quick: the 10M memory jobs were skipped.")
    return result


def machine() -> list[str]:
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    memory = ""
    try:
        with open("/proc/meminfo") as handle:
            total_kb = int(handle.readline().split()[1])
            memory = f", {total_kb / 1024 / 1024:.1f} GiB RAM"
    except (OSError, ValueError, IndexError):
        pass
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    try:
        version = subprocess.run([spline_cli(), "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        version = "spline-cli not found"
    try:
        commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True,
                                text=True).stdout.strip()
    except OSError:
        commit = "unknown"
    try:
        uname = subprocess.run(["uname", "-a"], capture_output=True, text=True).stdout.strip()
    except OSError:
        uname = ""
    return [
        f"- Machine: `{uname or ' '.join(platform.uname())}`",
        f"- CPU: {cpu}, {os.cpu_count()} cores ({usable} usable){memory}",
        f"- Python {platform.python_version()}, numpy {numpy_version()}; {version}; git {commit}",
    ]


def numpy_version() -> str:
    done = subprocess.run([sys.executable, "-c", "import numpy; print(numpy.__version__)"], capture_output=True,
                          text=True)
    return done.stdout.strip() or "unknown"


def _section(title: str, command: str, text_table: str, note_lines: list[str]) -> str:
    now = datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    body = [
        title,
        "",
        f"- Date: {now}",
        *machine(),
        f"- Command: `{command}`",
        "",
        text_table,
        "",
        *(f"- {line}" for line in note_lines),
        "",
    ]
    return "\n".join(body)


def write_results(text_table: str | None, note_lines: list[str], command: str,
                  analysis: tuple[str, list[str]] | None = None,
                  issue13: tuple[str, list[str]] | None = None) -> None:
    """RESULTS.md: the issue-3 table, then the analysis and issue-13 sections under their own headings.

    A part that this run did not measure (None) is kept as the file had it, so
    ``--only analysis --write-results`` leaves the other tables alone, and so on.
    """
    old = ""
    if os.path.exists(RESULTS):
        with open(RESULTS) as handle:
            old = handle.read()
    headings = (ANALYSIS_HEADING, ISSUE13_HEADING)
    starts = sorted((found.start(), heading) for heading in headings
                    if (found := re.search(rf"^{re.escape(heading)}$", old, re.MULTILINE)))
    old_parts = {heading: old[start:(starts[index + 1][0] if index + 1 < len(starts) else len(old))]
                 for index, (start, heading) in enumerate(starts)}
    old_main = old[:starts[0][0]] if starts else old
    main_part = old_main if text_table is None else _section("# Benchmark results (issue 3)", command,
                                                             text_table, note_lines)
    analysis_part = old_parts.get(ANALYSIS_HEADING, "") if analysis is None else _section(
        ANALYSIS_HEADING, command, *analysis)
    issue13_part = old_parts.get(ISSUE13_HEADING, "") if issue13 is None else _section(
        ISSUE13_HEADING, command, *issue13)
    parts = [part.strip("\n") for part in (main_part, analysis_part, issue13_part) if part.strip()]
    with open(RESULTS, "w") as handle:
        handle.write("\n\n".join(parts) + "\n")
    log(f"wrote {rel(RESULTS)}")


# ------------------------------------------------------------------ analysis (issue 10)

TOLERANCE_TRIALS = 4  # --tolerance runs on the prefix, at most
TOLERANCE_CLOSE = 0.02  # stop calibrating once the prefix's rows are within 2% of the target


@dataclass
class AnalysisRow:
    job: str
    command: Command | None  # None: not run (``why``)
    why: str = ""
    baseline: bool = False
    csv: bool = True  # the output is a CSV with one header line
    target_rows: int | None = None  # the number of data rows its parameter was chosen to give


def read_float(path: str) -> float:
    with open(path) as handle:
        return float(handle.read())


def failure_text(run: Run, timeout: float) -> str:
    if run.code < 0 and run.wall >= timeout:
        return f"TIMEOUT (killed after {timeout:g} s)"
    return f"FAILED (exit {run.code})" + (f": {run.stderr[:120]}" if run.stderr else "")


def _info_arc_length(runner: Runner, source: str) -> tuple[float | None, str]:
    """``info --json``'s arc length of ``source``, or None and why not.

    The report has ~1 KB per joint: it is parsed in a child, so that this
    process (whose memory every later child's ru_maxrss includes) stays small.
    """
    report = os.path.join(OUT, "analysis-calibrate-info.json")
    command = Command("analysis-calibrate-info", [spline_cli(), "info", "--type", "cardinal", "--json", rel(source)],
                      stdout=report)
    try:
        run = runner.run_once(command)
        if run.code != 0:
            return None, f"`info --json` on {rel(source)}: {failure_text(run, runner.timeout)}"
        code = "import json, sys; print(repr(json.load(open(sys.argv[1]))['curves'][0]['arc_length']))"
        done = subprocess.run([sys.executable, "-c", code, report], capture_output=True, text=True)
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["no message"])[-1]
            return None, f"no arc_length in `info --json` of {rel(source)}: {last}"
        log(f"[analysis calibration] info --json {rel(source)}: arc length {float(done.stdout)!r} in {run.wall:.2f} s")
        return float(done.stdout), ""
    finally:
        if os.path.exists(report):
            os.remove(report)


def _calibrate_tolerance(runner: Runner, source: str, target: int,
                         guess: float) -> tuple[float | None, list[tuple[float, int, float]], str]:
    """The --tolerance E whose output of ``source`` has about ``target`` rows.

    Returns E (the trial closest to the target), the trials (E, rows, wall) and
    why not when a trial failed. The rows per unit length of an adaptive
    sampling within E go like E^-1/2 (a chord of length h strays ~ curvature
    h^2/8 from the curve), so each next E is E (rows/target)^(1/k) with k = 1/2,
    and k measured from the last two trials once there are two.
    """
    output = os.path.join(OUT, "analysis-calibrate-tolerance.csv")
    trials: list[tuple[float, int, float]] = []
    tolerance = float(f"{guess:.3g}")  # 3 digits: steps of <= 1% in E, <= 0.5% in rows
    exponent = 0.5
    for _ in range(TOLERANCE_TRIALS):
        argv = [spline_cli(), "convert", rel(source), "--type", "cardinal", "--tolerance", f"{tolerance:g}",
                "-o", rel(output)]
        run = runner.run_once(Command("analysis-calibrate-tolerance", argv, output=output))
        if run.code != 0:
            if os.path.exists(output):
                os.remove(output)
            why = f"`convert --tolerance {tolerance:g}` on {rel(source)}: {failure_text(run, runner.timeout)}"
            return None, trials, why
        rows = count_lines(output) - 1  # the header
        os.remove(output)
        trials.append((tolerance, rows, run.wall))
        log(f"[analysis calibration] --tolerance {tolerance:g} on {rel(source)}: {rows:,} rows "
            f"(target {target:,}) in {run.wall:.2f} s")
        if abs(rows / target - 1) <= TOLERANCE_CLOSE or rows < 2:
            break
        if len(trials) >= 2:
            (e0, r0, _), (e1, r1, _) = trials[-2:]
            if e0 != e1 and r0 != r1 and r0 > 1 and r1 > 1:
                exponent = min(1.0, max(0.2, -math.log(r1 / r0) / math.log(e1 / e0)))
        following = float(f"{tolerance * (rows / target) ** (1 / exponent):.3g}")
        if any(following == tried for tried, _, _ in trials):
            break
        tolerance = following
    best = min(trials, key=lambda trial: abs(math.log(max(trial[1], 1) / target)))
    return best[0], trials, ""


def analysis_section(args: argparse.Namespace) -> tuple[str, list[str]]:
    """Issue 10: --spacing, --tolerance, --fields and info against the plain conversion, interleaved."""
    points = args.points
    source = analysis_input(points)
    prefix_points = min(points, CALIBRATION_POINTS)
    prefix = analysis_input(prefix_points)
    runner = Runner(args.memory_limit_mb or None, args.analysis_timeout)
    samples = SAMPLES * (points - 1) + 1  # the plain conversion's data rows (no header)
    prefix_samples = SAMPLES * (prefix_points - 1) + 1
    started = time.perf_counter()
    polygon, prefix_polygon = read_float(polygon_path(source)), read_float(polygon_path(prefix))
    walk = f"the 1M-point random walk (seed {SEED}) of the 1m and mem1m groups, {rel(walk_path('1m'))}"
    note_lines = [
        f"Input: {rel(source)}: " + (walk if points == SIZES["1m"] else f"the first {points:,} points of {walk}")
        + f"; cardinal, default (clamped) ends; `-n {SAMPLES}` gives {SAMPLES}·(n−1)+1 = {samples:,} rows. "
        f"Calibration prefix: the first {prefix_points:,} points ({rel(prefix)}).",
    ]

    # --spacing D: D = L / (16 (n-1)) gives 16 (n-1) steps, about the plain conversion's rows. The arc
    # length L of the whole curve is not asked of `info` (on the full input that costs as much as what is
    # measured, and it may be what fails): it is estimated as the control polygon's length times the
    # curve-to-polygon ratio that `info --json` measures once on the prefix (a random walk: the ratio is
    # statistically the same along the curve; for points <= the prefix's size it is exact).
    prefix_arc, spacing_why = _info_arc_length(runner, prefix)
    spacing = None
    if prefix_arc is not None:
        factor = prefix_arc / prefix_polygon
        spacing = float(f"{polygon * factor / (SAMPLES * (points - 1)):.6g}")
        note_lines.append(
            f"--spacing: D = L / ({SAMPLES}·(n−1)) = {spacing:g}, with L ≈ polygon length {polygon:.10g} × "
            f"{factor:.8f} = {polygon * factor:.10g}; the factor is `info --json`'s arc length "
            f"{prefix_arc:.10g} over the polygon length {prefix_polygon:.10g} of the prefix.")
    else:
        note_lines.append(f"--spacing: not run, calibration failed: {spacing_why}")

    # --tolerance E: calibrated on the prefix to give its plain conversion's rows, then used unchanged on
    # the whole input (rows per unit length depend on E only, and the walk looks the same everywhere).
    step = (prefix_arc if prefix_arc is not None else prefix_polygon) / (SAMPLES * max(prefix_points - 1, 1))
    # First guess E = h^2/12 for sample spacing h (about what the walk needs: a chord strays ~ curvature h^2/8).
    tolerance, trials, tolerance_why = _calibrate_tolerance(runner, prefix, prefix_samples, step * step / 12)
    shown = ", ".join(f"E = {e:g} → {r:,} rows ({w:.1f} s)" for e, r, w in trials)
    if tolerance is not None:
        note_lines.append(f"--tolerance: E = {tolerance:g}, calibrated on the prefix for {prefix_samples:,} rows "
                          f"(rows ~ E^−1/2 per unit length): {shown}.")
    else:
        note_lines.append(f"--tolerance: not run, calibration failed: {tolerance_why}" +
                          (f" (trials before: {shown})" if trials else ""))
    calibration = time.perf_counter() - started

    def convert(key: str, *options: str) -> Command:
        output = os.path.join(OUT, f"{key}.csv")
        argv = [spline_cli(), "convert", rel(source), "--type", "cardinal", *options, "-o", rel(output)]
        return Command(key, argv, output=output)

    baseline = convert("analysis-plain", "-n", str(SAMPLES))
    baseline.expect_rows = samples + 1
    rows = [AnalysisRow(f"convert -n {SAMPLES} (plain conversion, the baseline)", baseline, baseline=True)]
    if spacing is not None:
        rows.append(AnalysisRow(f"convert --spacing {spacing:g}",
                                convert("analysis-spacing", "--spacing", f"{spacing:g}"), target_rows=samples))
    else:
        rows.append(AnalysisRow("convert --spacing D", None, spacing_why))
    if tolerance is not None:
        rows.append(AnalysisRow(f"convert --tolerance {tolerance:g}",
                                convert("analysis-tolerance", "--tolerance", f"{tolerance:g}"), target_rows=samples))
    else:
        rows.append(AnalysisRow("convert --tolerance E", None, tolerance_why))
    for key, fields, label in (("analysis-fields-xys", "x,y,s", "x,y,s"),
                               ("analysis-fields-all", ALL_FIELDS, f"{ALL_FIELDS} (every field)")):
        command = convert(key, "-n", str(SAMPLES), "--fields", fields)
        command.expect_rows = samples + 1
        rows.append(AnalysisRow(f"convert -n {SAMPLES} --fields {label}", command))
    info_report = os.path.join(OUT, "analysis-info.txt")
    info = Command("analysis-info", [spline_cli(), "info", "--type", "cardinal", rel(source)], stdout=info_report)
    rows.append(AnalysisRow("info (the text report, to a file)", info, csv=False))

    runner.run_group("analysis", [row.command for row in rows if row.command is not None], args.runs)
    for row in rows:
        if row.target_rows and row.command is not None and row.command.lines is not None:
            got = row.command.lines - 1
            log(f"[analysis] {row.job}: {got:,} rows ({got / row.target_rows - 1:+.2%} against -n {SAMPLES}'s "
                f"{row.target_rows:,})")

    checks = [check for row in rows if row.command is not None for check in row.command.checks]
    note_lines += [
        f"Runs: {args.runs} per command, round-robin with the start rotating every round; wall = median, "
        "MB = the largest peak RSS over the runs (ru_maxrss, MiB; \"≤ N\": not above what `true` shows when "
        "started the same way); ratio = the command's median / the plain conversion's median in this run; "
        f"targets: ratio ≤ {ANALYSIS_RATIO:g} and peak ≤ {ANALYSIS_MB} MB. A failed or timed-out command is "
        f"not repeated; every run (calibration included) is killed after {args.analysis_timeout:g} s "
        "(--analysis-timeout)"
        + (f" and runs with RLIMIT_AS {args.memory_limit_mb} MiB." if args.memory_limit_mb else "."),
        f"Time: calibration {calibration:.0f} s, measurements {runner.elapsed.get('analysis', 0):.0f} s.",
        "Output checks (lines include a CSV header): " + ("; ".join(checks) if checks else "none"),
    ]
    return analysis_table(rows, baseline, args.analysis_timeout), note_lines


def _analysis_rows_cell(row: AnalysisRow) -> str:
    command = row.command
    if command is None or command.lines is None:
        return "—"
    if not row.csv:
        return f"{command.lines:,} lines"
    got = command.lines - 1
    text = f"{got:,}"
    if row.target_rows:
        text += f" ({got / row.target_rows - 1:+.2%})"
    elif command.expect_rows is not None and command.lines != command.expect_rows:
        text += f" (expected {command.expect_rows - 1:,}: MISMATCH)"
    return text


def analysis_table(rows: list[AnalysisRow], baseline: Command, timeout: float) -> str:
    lines = [
        f"| job | rows | s | MB | ratio to plain | ratio ≤ {ANALYSIS_RATIO:g} | peak ≤ {ANALYSIS_MB} MB |",
        "|---|---:|---:|---:|---:|---|---|",
    ]
    base = baseline.median_wall() if baseline.runs and baseline.failed is None else None
    for row in rows:
        command = row.command
        if command is None:
            why = row.why.replace("|", "/")
            lines.append(f"| {row.job} | — | not run: {why} | — | — | NOT MET (not run) | NOT MET (not run) |")
            continue
        if command.failed is not None:
            run = command.failed
            kind = "timeout" if run.code < 0 and run.wall >= timeout else "failed"
            peak = max([run.peak_mb] + [done.peak_mb for done in command.runs])
            text = failure_text(run, timeout).replace("|", "/")
            lines.append(f"| {row.job} | {_analysis_rows_cell(row)} | {text} | {peak:.0f} | — | "
                         f"{'— (baseline)' if row.baseline else f'NOT MET ({kind})'} | NOT MET ({kind}) |")
            continue
        wall, peak = command.median_wall(), command.peak_mb()
        mb = f"≤ {peak:.0f}" if command.at_floor() else f"{peak:.0f}"
        if base is None:
            ratio, ratio_met = "—", "n/a (baseline failed)"
        else:
            value = wall / base
            ratio = f"{value:.2f}"
            ratio_met = "— (baseline)" if row.baseline else "MET" if value <= ANALYSIS_RATIO else "NOT MET"
        mb_met = "MET" if peak <= ANALYSIS_MB else "NOT MET"
        lines.append(f"| {row.job} | {_analysis_rows_cell(row)} | {_seconds(wall)} | {mb} | {ratio} | {ratio_met} | "
                     f"{mb_met} |")
    return "\n".join(lines)


# ------------------------------------------------------------------ issue 13

ISSUE13_HEADING = "## Issue 13: both cores, every format as fast as CSV, start-up, Makefiles, Dask"
ISSUE13_JOBS = 2  # --jobs of the 1M conversions: both cores of the reference machine
ISSUE13_STARTUP_RUNS = 31  # at least 20 interleaved runs of each start-up command
DASK_SCRIPT = os.path.join(BENCH, "peers", "dask_batch.py")
#: The plotutils per-file Makefile of the issue: `spline | graph -T svg` for each input, run with make -j2.
PLOTUTILS_MAKEFILE = """MAKEFLAGS += --no-builtin-rules
SVGS := $(patsubst data/%.csv,out/%.svg,$(wildcard data/*.csv))
all: $(SVGS)
out/%.svg: data/%.csv
\t@mkdir -p $(@D)
\t{spline} -d 2 -a -s -n {intervals} $< | {graph} -T svg > $@
"""


@dataclass
class IssueRow:
    job: str
    cli: Command | None
    peer: Command | None = None
    peer_name: str = ""
    target: str = "info"  # "ratio<=X", "seconds<=X", "tree<=X" (MB summed over the process group) or "info"
    why: str = ""  # why a command is missing
    cpu: bool = False  # also show the ratio of CPU times (start-up: less moved by the machine's load)


def readme_stamp_makefile() -> str:
    """The README's `$?` Makefile (the indented block opening with ``# Makefile:`` that uses ``$?``), as written."""
    with open(os.path.join(ROOT, "README.md")) as handle:
        text = handle.read()
    blocks = re.findall(r"^    # Makefile:.*\n(?:    .*\n)+", text, re.M)
    [block] = [block for block in blocks if "$?" in block]
    return "".join(line[4:] + "\n" for line in block.splitlines())


def make_folder(name: str, makefile: str) -> str:
    """bench/out/<name>/ with the Makefile and data/ holding copies of the 1000 small inputs, named .csv."""
    folder = os.path.join(OUT, name)
    data = os.path.join(folder, "data")
    os.makedirs(data, exist_ok=True)
    with open(os.path.join(folder, "Makefile"), "w") as handle:
        handle.write(makefile)
    long_ago = time.time() - 3600
    for path in small_paths():
        target = os.path.join(data, os.path.basename(path)[:-4] + ".csv")
        if not os.path.exists(target):
            shutil.copyfile(path, target)
            os.utime(target, (long_ago, long_ago))
    return folder


def make_command(key: str, folder: str, bindir: str, jobs: int | None, touch: str | None = None) -> Command:
    """``make`` in ``folder`` (a full build: out/ emptied first; or, with ``touch``, after touching that input)."""
    script = f"make --no-print-directory -s{f' -j{jobs}' if jobs else ''}"
    if touch:
        script = f"touch {shlex.quote(touch)} && exec {script}"
    command = Command(key, ["bash", "-c", script], clean=[] if touch else [os.path.join(folder, "out")],
                      env={"PATH": f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}", "MAKEFLAGS": None,
                           "LC_ALL": "C"})
    command.cwd = folder
    command.output = os.path.join(folder, "out")
    return command


def issue13_section(args: argparse.Namespace, spline: str | None, why: str) -> tuple[str, list[str]]:
    """Issue 13's targets side by side: 1M points with --jobs, the formats, start-up, Makefiles, Dask."""
    runner = Runner(args.memory_limit_mb or None, args.timeout)
    unset = {"PYTHONDONTWRITEBYTECODE": None}  # the regular install's compiled bytecode is used as it is
    rows: list[IssueRow] = []
    notes: list[str] = []

    # 1M points: --jobs 2 and --jobs 1 against plotutils, the formats against CSV (all with --jobs 2).
    points = SIZES["1m"]
    source = walk_path("1m")

    def big(key: str, fmt: str, jobs: int) -> Command:
        command = cli_command(key, source, fmt, points=points)
        command.argv += ["--jobs", str(jobs)]
        command.tree, command.env = True, dict(unset)
        return command

    csv2, csv1 = big("i13-1m-csv-j2", "csv", ISSUE13_JOBS), big("i13-1m-csv-j1", "csv", 1)
    json2, svg2 = big("i13-1m-json-j2", "json", ISSUE13_JOBS), big("i13-1m-svg-j2", "svg", ISSUE13_JOBS)
    plotutils = plotutils_command("i13-plotutils-1m", spline, source, points) if spline else None
    runner.run_group("issue13-1m", [c for c in (csv2, plotutils, csv1, json2, svg2) if c is not None], args.runs)
    peer_why = "" if plotutils else why
    rows += [
        IssueRow(f"1M pts → CSV, --jobs {ISSUE13_JOBS}, full precision", csv2, plotutils, "plotutils spline -P 17",
                 "ratio<=0.10", peer_why),
        IssueRow("peak RSS of that run, summed over its processes", csv2, target="tree<=150"),
        IssueRow("1M pts → CSV, --jobs 1", csv1, plotutils, "plotutils spline -P 17", "info", peer_why),
        IssueRow(f"1M pts → JSON, --jobs {ISSUE13_JOBS}", json2, csv2, f"CSV --jobs {ISSUE13_JOBS}", "ratio<=1.1"),
        IssueRow(f"1M pts → SVG polyline, --jobs {ISSUE13_JOBS}", svg2, csv2, f"CSV --jobs {ISSUE13_JOBS}",
                 "ratio<=1.1"),
    ]

    # Start-up: a 10-point file, against `python -c "import numpy"` as a user types it (OpenBLAS starts its
    # threads), and, for information, against numpy with one BLAS thread (what spline-cli itself sets).
    ten_svg, ten_csv = os.path.join(OUT, "i13-ten.svg"), os.path.join(OUT, "i13-ten.csv")
    startup = {
        "svg": Command("i13-ten-svg", [spline_cli(), "convert", rel(ten_point_path()), "-o", rel(ten_svg)],
                       output=ten_svg, env={**unset, "OPENBLAS_NUM_THREADS": None}),
        "csv": Command("i13-ten-csv", [spline_cli(), "convert", rel(ten_point_path()), "-o", rel(ten_csv)],
                       output=ten_csv, env={**unset, "OPENBLAS_NUM_THREADS": None}),
        "numpy": Command("i13-import-numpy", [sys.executable, "-c", "import numpy"],
                         env={**unset, "OPENBLAS_NUM_THREADS": None}),
        "numpy1": Command("i13-import-numpy-1-thread", [sys.executable, "-c", "import numpy"],
                          env={**unset, "OPENBLAS_NUM_THREADS": "1"}),
        "click": Command("i13-import-click", [sys.executable, "-c", "import click"], env=dict(unset)),
        "python": Command("i13-python", [sys.executable, "-c", "pass"], env=dict(unset)),
    }
    startup_runs = max(ISSUE13_STARTUP_RUNS, args.small_runs)
    runner.run_group("issue13-startup", list(startup.values()), startup_runs)
    numpy_name = 'python -c "import numpy"'
    rows += [
        IssueRow("10-point file → SVG (start-up)", startup["svg"], startup["numpy"], numpy_name, "ratio<=1.15",
                 cpu=True),
        IssueRow("10-point file → CSV (start-up)", startup["csv"], startup["numpy"], numpy_name, "ratio<=1.05",
                 cpu=True),
        IssueRow("10-point file → SVG (start-up)", startup["svg"], startup["numpy1"],
                 "the same, OPENBLAS_NUM_THREADS=1", "info", cpu=True),
        IssueRow("10-point file → CSV (start-up)", startup["csv"], startup["numpy1"],
                 "the same, OPENBLAS_NUM_THREADS=1", "info", cpu=True),
        IssueRow('python -c "import click"', startup["click"], startup["numpy"], numpy_name, "info", cpu=True),
        IssueRow('python -c "pass" (the interpreter alone)', startup["python"], startup["numpy"], numpy_name, "info",
                 cpu=True),
    ]

    # Makefiles: the README's `$?` Makefile against plotutils' per-file Makefile (make -j2), 1000 x 20 points.
    bindir = os.path.dirname(spline_cli())
    readme = make_folder("i13-make-readme", readme_stamp_makefile())
    first_input = os.path.join("data", "p0000.csv")
    readme_full = make_command("i13-make-readme-full", readme, bindir, None)
    readme_touch = make_command("i13-make-readme-touch", readme, bindir, None, touch=first_input)
    group = [readme_full, readme_touch]
    plot_full = plot_touch = None
    graph = shutil.which("graph")
    make_why = why
    if spline and graph:
        text = PLOTUTILS_MAKEFILE.format(spline=spline, graph=graph, intervals=SAMPLES * (SMALL_POINTS - 1))
        plotutils_make = make_folder("i13-make-plotutils", text)
        plot_full = make_command("i13-make-plotutils-full", plotutils_make, bindir, 2)
        plot_touch = make_command("i13-make-plotutils-touch", plotutils_make, bindir, 2, touch=first_input)
        group += [plot_full, plot_touch]
    elif spline:
        make_why = "plotutils' graph is not installed"
    # the full builds first in every round: a rebuild needs a built folder
    for round_ in range(args.runs):
        order = 1 if round_ % 2 == 0 else -1  # spline-cli first, then plotutils first
        runner.run_group("issue13-make", [c for c in group if c.key.endswith("full")][::order], 1)
        runner.run_group("issue13-make", [c for c in group if c.key.endswith("touch")][::order], 1)
    rows += [
        IssueRow(f"Makefile, full build of {SMALL_FILES} × {SMALL_POINTS}-point files → SVG: the README's `$?` "
                 "Makefile (one spline-cli --out-dir)", readme_full, plot_full,
                 "plotutils per-file Makefile (spline | graph -T svg), make -j2", "ratio<=1", "" if plot_full
                 else make_why),
        IssueRow("Makefile, rebuild after touching one input (README's `$?` Makefile)", readme_touch, plot_touch,
                 "the plotutils Makefile, make -j2", "seconds<=0.5", "" if plot_touch else make_why),
    ]

    # Dask: the same 1000 files through docs/dask_recipe.py on a LocalCluster of two worker processes.
    import importlib.util

    paths = [rel(path) for path in small_paths()]
    out_dir = os.path.join(OUT, "i13-out-dir")
    batch = Command("i13-out-dir", [spline_cli(), "convert", "--out-dir", rel(out_dir), "--to", "svg", "--type",
                                    "bspline", *paths], clean=[out_dir], env=dict(unset))
    batch.output = out_dir
    dask_dir = os.path.join(OUT, "i13-dask")
    dask_times = os.path.join(OUT, "i13-dask-times.json")
    if importlib.util.find_spec("distributed") is None:
        dask = None
        dask_why = "dask.distributed is not installed (pip install '.[dask]')"
    else:
        dask = Command("i13-dask", [sys.executable, rel(DASK_SCRIPT), rel(dask_dir), *paths, "--to", "svg",
                                    "--type", "bspline", "--workers", "2", "--times", rel(dask_times)],
                       clean=[dask_dir], env=dict(unset), tree=True)
        dask.output = dask_dir
        dask_why = ""
    inner: list[dict] = []
    for round_ in range(args.runs):
        order = 1 if round_ % 2 == 0 else -1
        runner.run_group("issue13-dask", [c for c in (batch, dask) if c is not None][::order], 1)
        if dask is not None and os.path.exists(dask_times):
            import json

            with open(dask_times) as handle:
                inner.append(json.load(handle))
            os.remove(dask_times)
    note = ""
    if inner:
        convert = median([item["convert_s"] for item in inner])
        cluster = median([item["cluster_s"] for item in inner])
        note = (f"Dask: cluster start {cluster:.2f} s, the map itself {convert:.2f} s (medians), "
                f"closing the rest; --out-dir {_seconds(batch.median_wall() or 0)} s")
        notes.append(note + ".")
    rows.append(IssueRow(f"Dask LocalCluster (2 worker processes), {SMALL_FILES} files → SVG, whole run",
                         dask, batch, "spline-cli convert --out-dir (2 workers)", "info", dask_why))

    checks = []
    for row in rows:
        for command in (row.cli, row.peer):
            if command is not None and command.checks and command.checks[0] not in checks:
                checks.append(command.checks[0])
    single_jobs = subprocess.run([spline_cli(), "convert", "--help"], capture_output=True, text=True).stdout
    if "With --out-dir" in single_jobs:
        notes.append("This build's --jobs applies to --out-dir batches only: a single conversion ignores it, so "
                     "the --jobs 2 and --jobs 1 rows are the same one-core run (the rows stay, for a build whose "
                     "--jobs spreads one conversion over the cores).")
    notes += [
        f"Runs: {args.runs} per command, {startup_runs} for the start-up commands, round-robin with the start "
        "rotating (the Makefile and Dask groups: full builds, then rebuilds, each round); wall = median; "
        "(CPU x): the ratio of median user + system times, less moved than wall time by the load of a shared "
        "machine (the verdict is on wall time). MB: "
        "the largest ru_maxrss (one process); \"tree\": the largest sum of RSS over the command's process "
        f"group (the workers included), polled from /proc every {TreePoller.POLL_SECONDS * 1000:.0f} ms.",
        "Start-up commands run with PYTHONDONTWRITEBYTECODE and OPENBLAS_NUM_THREADS unset (spline-cli sets "
        "OPENBLAS_NUM_THREADS=1 itself before numpy is imported); `make bench` installs spline-cli as a "
        "regular package (compiled bytecode) in bench/.venv.",
        "Makefiles: bench/out/i13-make-readme/Makefile is the README's `$?` block as written; "
        "bench/out/i13-make-plotutils/Makefile runs `spline -d 2 -a -s -n 304 $< | graph -T svg > $@` per "
        "file; the rebuild touches data/p0000.csv, then runs make.",
        "Time per group: " + ", ".join(f"{name} {seconds:.0f} s" for name, seconds in runner.elapsed.items()),
        "Output checks (lines include a CSV header): " + "; ".join(checks),
    ]
    return issue13_table(rows), notes


def _cells13(command: Command | None, why: str = "") -> tuple[str, str]:
    if command is None:
        return (f"skipped: {why}" if why else "—"), "—"
    if command.failed is not None:
        run = command.failed
        return f"FAILED (exit {run.code}): {run.stderr[:100].replace('|', '/')}", f"{run.peak_mb:.0f}"
    seconds, peak = _cells(command)
    tree = command.tree_mb()
    return seconds, peak + (f" (tree {tree:.0f})" if tree is not None else "")


def issue13_verdict(row: IssueRow) -> tuple[str, str]:
    """(measured figure, met) of one row."""
    cli, peer = row.cli, row.peer
    if cli is None or cli.failed is not None or not cli.runs:
        return "—", "n/a (not run)" if row.target == "info" else "NOT MET (not run)"
    kind, _, value = row.target.partition("<=")
    if kind == "tree":
        tree = cli.tree_mb()
        if tree is None:
            return "—", "n/a"
        return f"{tree:.0f} MB", "met" if tree <= float(value) else "NOT MET"
    if kind == "seconds":
        wall = cli.median_wall()
        return f"{wall:.3f} s", "met" if wall <= float(value) else "NOT MET"
    if peer is None or peer.failed is not None or not peer.runs:
        return "—", "n/a (peer missing)"
    ratio = cli.median_wall() / peer.median_wall()
    text = f"{ratio:.2f}"
    if row.cpu and peer.median_cpu():
        text += f" (CPU {cli.median_cpu() / peer.median_cpu():.2f})"
    if kind == "info":
        return text, "—"
    return text, "met" if ratio <= float(value) else "NOT MET"


def issue13_table(rows: list[IssueRow]) -> str:
    lines = [
        "| job | spline-cli s | spline-cli MB | compared with | its s | its MB | measured | target | met |",
        "|---|---:|---:|---|---:|---:|---:|---|---|",
    ]
    for row in rows:
        cli_s, cli_mb = _cells13(row.cli, row.why if row.cli is None else "")
        if row.target.startswith("tree"):
            peer_name, peer_s, peer_mb = "—", "—", "—"
        else:
            peer_s, peer_mb = _cells13(row.peer, row.why if row.peer is None else "")
            peer_name = row.peer_name or "—"
        measured, met = issue13_verdict(row)
        kind, _, value = row.target.partition("<=")
        target = {"ratio": f"ratio ≤ {value}", "seconds": f"≤ {value} s", "tree": f"≤ {value} MB",
                  "info": "info"}[kind]
        lines.append(f"| {row.job} | {cli_s} | {cli_mb} | {peer_name} | {peer_s} | {peer_mb} | {measured} | "
                     f"{target} | {met} |")
    return "\n".join(lines)


# ------------------------------------------------------------------ main


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip the 10M-point memory jobs")
    parser.add_argument("--runs", type=int, default=3, help="runs per command (default 3)")
    parser.add_argument("--small-runs", type=int, default=15, help="runs of the 10-point job (default 15)")
    parser.add_argument("--only", default=",".join(GROUPS), help=f"comma-separated groups: {','.join(GROUPS)}")
    parser.add_argument("--write-results", action="store_true", help=f"write the table to {rel(RESULTS)}")
    parser.add_argument("--generate-only", action="store_true", help="only write the inputs into bench/data/")
    parser.add_argument("--no-install", action="store_true", help="do not apt-get install plotutils")
    parser.add_argument("--memory-limit-mb", type=int, default=None,
                        help="address-space limit of every child, so that a runaway run fails instead of taking "
                             "the shared machine down (default: half the RAM; 0: none)")
    parser.add_argument("--timeout", type=float, default=3600, help="seconds before a run is killed (default 3600)")
    parser.add_argument("--points", type=int, default=ANALYSIS_POINTS,
                        help=f"analysis: control points of its input, the first POINTS of the 1M walk "
                             f"(default {ANALYSIS_POINTS}, at most that)")
    parser.add_argument("--analysis-timeout", type=float, default=600,
                        help="analysis: seconds before a run (calibration runs included) is killed and reported "
                             "as a timeout (default 600)")
    args = parser.parse_args(argv)
    args.groups = {name.strip() for name in args.only.split(",") if name.strip()}
    unknown = args.groups - set(GROUPS)
    if unknown:
        parser.error(f"unknown group(s) {', '.join(sorted(unknown))}; choose from {', '.join(GROUPS)}")
    if args.quick:
        args.groups.discard("mem10m")
    if args.runs < 1 or args.small_runs < 1:
        parser.error("--runs and --small-runs must be at least 1")
    if not 2 <= args.points <= ANALYSIS_POINTS:
        parser.error(f"--points must be between 2 and {ANALYSIS_POINTS}")
    if args.analysis_timeout <= 0:
        parser.error("--analysis-timeout must be positive")
    if args.memory_limit_mb is None:
        args.memory_limit_mb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // MIB // 2
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    # The measured install's bytecode is compiled (pip does it); a child that may not write any
    # (this machine sets PYTHONDONTWRITEBYTECODE) would not differ, but nothing here should depend on it.
    os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    command = " ".join([rel(sys.executable), rel(os.path.abspath(sys.argv[0])), *map(shlex.quote, sys.argv[1:])])
    if args.generate_only:
        generate_inputs(args.groups, args.points)
        return 0
    started = time.perf_counter()
    # In a child, so that numpy and the generated arrays do not raise this process's RSS.
    generator = [sys.executable, os.path.abspath(__file__), "--generate-only", "--only", ",".join(sorted(args.groups)),
                 "--points", str(args.points)]
    if subprocess.run(generator, cwd=ROOT).returncode != 0:
        log("generating the inputs failed")
        return 1
    os.makedirs(OUT, exist_ok=True)
    spline, plotutils_note = None, "not needed by the chosen groups"
    if args.groups & {"batch", "100k", "1m", "issue13"}:
        spline, plotutils_note = ensure_plotutils(install=not args.no_install)
        if spline is None:
            log(f"plotutils: {plotutils_note}: its columns show 'skipped'")
        else:
            plotutils_note = f"{plotutils_note} ({spline}); flags -d 2 -a -s -P 17 -n 16*(n-1)"
    why = "" if spline else plotutils_note
    runner = Runner(args.memory_limit_mb or None, args.timeout)
    rows: list[Row] = []
    if "small" in args.groups:
        rows += small_job(args.small_runs, runner)
    if "batch" in args.groups:
        rows += batch_job(spline, why, args.runs, runner)
    if "100k" in args.groups:
        rows += curve_jobs("100k", spline, why, args.runs, runner, svg=False)
    done: dict[str, Command] = {}
    if "1m" in args.groups:
        one = curve_jobs("1m", spline, why, args.runs, runner, svg=True)
        rows += one
        done = {row.cli.key: row.cli for row in one}
    if "mem1m" in args.groups:
        rows += memory_jobs("1m", args.runs, runner, done)
    if "mem10m" in args.groups:
        rows += memory_jobs("10m", 1, runner, {})
    analysis = analysis_section(args) if "analysis" in args.groups else None
    issue13 = issue13_section(args, spline, why) if "issue13" in args.groups else None
    text, note_lines = None, []
    if args.groups - {"analysis", "issue13"}:
        text = table(rows)
        note_lines = notes(rows, runner, plotutils_note, args)
        print(text)
        print()
        for line in note_lines:
            print(f"- {line}")
    if analysis is not None:
        if text is not None:
            print()
        print(ANALYSIS_HEADING)
        print()
        print(analysis[0])
        print()
        for line in analysis[1]:
            print(f"- {line}")
    if issue13 is not None:
        if text is not None or analysis is not None:
            print()
        print(ISSUE13_HEADING)
        print()
        print(issue13[0])
        print()
        for line in issue13[1]:
            print(f"- {line}")
    log(f"total {time.perf_counter() - started:.0f} s")
    if args.write_results:
        write_results(text, note_lines, command, analysis, issue13)
    return 0


if __name__ == "__main__":
    sys.exit(main())
