"""Progress on long work (issue 7): a bar on stderr after about a second, only
for a person at a terminal, never in the output.

The line itself is tested with a hand-driven clock; the behaviour of the
real console script with a pseudo-terminal (pty) as its stderr, fed on
stdin slowly enough (a pause longer than the one-second delay) that the
run is long on any machine.
"""

from __future__ import annotations

import io
import os
import pty
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from spline_cli.pipeline.batch import convert_batch
from spline_cli.pipeline.convert import ConvertOptions, convert
from spline_cli.pipeline.progress import DELAY, Progress, format_count, format_duration, render, wanted

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
#: Longer than the progress delay, so that a run fed with it is "long".
PAUSE = DELAY + 0.5


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def screen(text: str) -> list[str]:
    """What a terminal shows after ``text``: lines, with a carriage return
    going back to the start of the line and overwriting it."""
    lines, line, column = [], [], 0
    for character in text:
        if character == "\n":
            lines.append("".join(line).rstrip())
            line, column = [], 0
        elif character == "\r":
            column = 0
        else:
            if column < len(line):
                line[column] = character
            else:
                line.append(character)
            column += 1
    return [*lines, "".join(line).rstrip()]


def hand_driven(width: int = 100) -> tuple[Progress, Clock, io.StringIO]:
    clock, stream = Clock(), io.StringIO()
    return Progress(stream, clock=clock, thread=False, width=width), clock, stream


# --- the line ---------------------------------------------------------------------------------------------


def test_nothing_is_drawn_before_the_delay():
    progress, clock, stream = hand_driven()
    progress.phase("writing csv", 1000, "points")
    progress.advance(500)
    clock.now = DELAY - 0.01
    progress.tick()
    progress.close()
    assert stream.getvalue() == ""


def test_after_the_delay_the_line_shows_percent_counts_rate_and_time_left():
    progress, clock, stream = hand_driven()
    clock.now = 1.0
    progress.phase("writing csv", 1000, "points")
    progress.advance(250)
    clock.now = 3.0  # 250 points in 2 s: 125 a second, 750 left: 6 s
    progress.tick()
    (line,) = screen(stream.getvalue())
    assert line.startswith("spline-cli: writing csv [")
    assert " 25% 250/1,000 points, 125/s, 6 s left" in line


def test_a_slow_rate_keeps_a_decimal():
    line = render("converting", 1, 3, "files", 5.0)  # one file in 5 s: 0.2 a second, two left: 10 s
    assert line.endswith(" 33% 1/3 files, 0.2/s, 10 s left")


def test_the_bar_is_filled_in_proportion_to_the_work_done():
    line = render("converting", 3, 4, "files", 1.0, columns=200)
    bar = line[line.index("[") + 1 : line.index("]")]
    assert (bar.count("#"), bar.count("-")) == (15, 5)


def test_a_stage_without_a_total_shows_its_elapsed_time():
    progress, clock, stream = hand_driven()
    progress.phase("reading pts.csv (46.3 MB)")
    clock.now = 3.2
    progress.tick()
    assert screen(stream.getvalue()) == ["spline-cli: reading pts.csv (46.3 MB)  3 s"]


def test_the_line_fits_a_narrow_terminal():
    for width in (20, 40, 60, 80):
        progress, clock, stream = hand_driven(width)
        clock.now = 2.0
        progress.phase("writing svg", 32_000_001, "points")
        progress.advance(1_234_567)
        clock.now = 4.0
        progress.tick()
        assert all(len(line) < width for line in screen(stream.getvalue()))


def test_close_clears_the_line():
    progress, clock, stream = hand_driven()
    clock.now = 2.0
    progress.phase("writing csv", 10, "points")
    progress.tick()
    progress.close()
    assert screen(stream.getvalue()) == [""]


def test_a_message_is_printed_on_its_own_line_and_the_bar_comes_back_below_it():
    progress, clock, stream = hand_driven()
    clock.now = 2.0
    progress.phase("converting", 4, "files")
    progress.tick()
    progress.message("spline-cli: warning: a.csv: polynomial of degree 30")
    progress.advance(1)
    clock.now = 3.0
    progress.tick()
    shown = screen(stream.getvalue())
    assert shown[0] == "spline-cli: warning: a.csv: polynomial of degree 30"
    assert shown[1].startswith("spline-cli: converting [") and "1/4 files" in shown[1]


@pytest.mark.parametrize(("seconds", "text"), [(0.4, "0 s"), (42, "42 s"), (125, "2:05"), (3723, "1:02:03")])
def test_durations_read_as_seconds_minutes_and_hours(seconds, text):
    assert format_duration(seconds) == text


@pytest.mark.parametrize(("count", "text"), [(999, "999"), (12_345, "12,345"), (250_000, "250k"),
                                             (12_345_678, "12.3M"), (2_000_000_000, "2.0G")])
def test_counts_are_written_short(count, text):
    assert format_count(count) == text


# --- when to draw -----------------------------------------------------------------------------------------


class Stream:
    def __init__(self, tty: bool) -> None:
        self.tty = tty

    def isatty(self) -> bool:
        return self.tty


TERMINAL, PIPE, PLAIN = Stream(True), Stream(False), {"TERM": "xterm"}


def test_progress_is_drawn_by_default_when_stderr_is_a_terminal():
    assert wanted(None, stderr=TERMINAL, stdout=PIPE, environ=PLAIN)


def test_progress_is_not_drawn_by_default_when_stderr_is_not_a_terminal():
    assert not wanted(None, stderr=PIPE, stdout=PIPE, environ=PLAIN)


def test_progress_is_not_drawn_by_default_in_ci():
    assert not wanted(None, stderr=TERMINAL, stdout=PIPE, environ={"TERM": "xterm", "CI": "true"})


def test_progress_is_not_drawn_by_default_on_a_dumb_terminal():
    assert not wanted(None, stderr=TERMINAL, stdout=PIPE, environ={"TERM": "dumb"})


def test_progress_is_not_drawn_by_default_when_the_output_goes_to_the_same_terminal():
    assert not wanted(None, output_on_stdout=True, stderr=TERMINAL, stdout=TERMINAL, environ=PLAIN)


def test_quiet_silences_progress():
    assert not wanted(None, quiet=True, stderr=TERMINAL, stdout=PIPE, environ=PLAIN)


def test_progress_option_forces_it_without_a_terminal():
    assert wanted(True, stderr=PIPE, stdout=PIPE, environ={"CI": "true"})


def test_no_progress_option_turns_it_off_on_a_terminal():
    assert not wanted(False, stderr=TERMINAL, stdout=PIPE, environ=PLAIN)


# --- what the library reports -----------------------------------------------------------------------------


class Recorder:
    """A progress reporter that remembers what it heard."""

    active = True

    def __init__(self) -> None:
        self.phases: list[tuple[str, int | None, str]] = []
        self.done = 0

    def phase(self, label, total=None, unit=""):
        self.phases.append((label, total, unit))

    def advance(self, count=1):
        self.done += count

    def counting(self, chunks):
        def counted():
            for block in chunks():
                yield block
                self.advance(len(block))

        return counted

    def message(self, text):
        pass


def test_a_conversion_reports_reading_building_and_every_point_written(tmp_path):
    source = tmp_path / "pts.csv"
    source.write_text("0 0\n1 2\n3 1\n4 3\n5 0\n")
    options = ConvertOptions(settings={"type": "linear", "ends": "clamped", "tension": 0.0, "alpha": 0.5,
                                       "samples": 7}, chunk_segments=1)
    recorder = Recorder()
    convert([str(source)], str(tmp_path / "with.csv"), None, "csv", options, progress=recorder)
    convert([str(source)], str(tmp_path / "without.csv"), None, "csv", options)
    # linear: 4 segments of 7 samples, and the last point
    assert recorder.phases == [("reading pts.csv (20 B)", None, ""), ("building curves", None, ""),
                               ("writing csv", 4 * 7 + 1, "points")]
    assert recorder.done == 4 * 7 + 1
    assert (tmp_path / "with.csv").read_bytes() == (tmp_path / "without.csv").read_bytes()


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_batch_reports_every_file_done(tmp_path, jobs):
    pairs = []
    for index in range(3):
        source = tmp_path / f"in{index}.csv"
        source.write_text("0 0\n1 2\n3 1\n")
        pairs.append((str(source), str(tmp_path / f"out{index}.csv")))
    recorder = Recorder()
    results = list(convert_batch(pairs, None, "csv", ConvertOptions(), jobs, recorder))
    assert [error for _path, error, _messages in results] == [None, None, None]
    assert (recorder.phases, recorder.done) == ([("converting", 3, "files")], 3)


# --- the console script on a pseudo-terminal --------------------------------------------------------------

POINTS = b"".join(b"%d %d\n" % (index, (index * 7919) % 101) for index in range(20_000))
CONVERT = [str(CONSOLE_SCRIPT), "convert", "-n", "8"]


def environment() -> dict[str, str]:
    env = {name: value for name, value in os.environ.items() if name != "CI"}
    env["TERM"] = "xterm"
    return env


def feed_slowly(stream) -> None:
    """Half the points, a pause longer than the progress delay, the rest."""
    half = len(POINTS) // 2
    stream.write(POINTS[:half])
    stream.flush()
    time.sleep(PAUSE)
    stream.write(POINTS[half:])
    stream.close()


def drain(fd: int, into: list[bytes]) -> None:
    while True:
        try:
            data = os.read(fd, 65536)
        except OSError:  # EIO: every copy of the terminal's other end is closed
            return
        if not data:
            return
        into.append(data)


def run_slowly(args: list[str], stderr_on_terminal: bool, stdout_on_terminal: bool = False,
               feed=feed_slowly) -> tuple[int, bytes, bytes]:
    """Run the console script, stdin fed by ``feed``; (exit code, stdout, what stderr showed).
    On a terminal, stdout and stderr come back together as the terminal's bytes."""
    master, slave = pty.openpty() if stderr_on_terminal else (None, None)
    process = subprocess.Popen(
        args,
        stdin=subprocess.PIPE,
        stdout=slave if stdout_on_terminal else subprocess.PIPE,
        stderr=slave if stderr_on_terminal else subprocess.PIPE,
        env=environment(),
    )
    terminal: list[bytes] = []
    readers = []
    if master is not None:
        os.close(slave)
        readers.append(threading.Thread(target=drain, args=(master, terminal)))
    captured = {}
    for name in ("stdout", "stderr"):
        stream = getattr(process, name)
        if stream is not None:
            captured[name] = []
            readers.append(threading.Thread(target=drain, args=(stream.fileno(), captured[name])))
    for reader in readers:
        reader.start()
    feed(process.stdin)
    code = process.wait(timeout=60)
    for reader in readers:
        reader.join(timeout=10)
    if master is not None:
        os.close(master)
    stdout = b"".join(captured.get("stdout", []))
    stderr = b"".join(terminal) if stderr_on_terminal else b"".join(captured["stderr"])
    return code, stdout, stderr


@pytest.fixture(scope="module")
def expected_output() -> bytes:
    completed = subprocess.run(CONVERT, input=POINTS, capture_output=True, env=environment(), check=True)
    assert completed.stderr == b""
    return completed.stdout


def test_a_long_conversion_shows_a_progress_bar_on_a_terminal(expected_output):
    code, stdout, terminal = run_slowly(CONVERT, stderr_on_terminal=True)
    text = terminal.decode()
    assert code == 0
    assert "\rspline-cli: reading <stdin>" in text
    assert "\rspline-cli: writing csv [" in text and "points" in text
    assert screen(text) == [""]  # cleared at the end
    assert stdout == expected_output


def test_a_short_conversion_prints_nothing_on_a_terminal():
    def feed_at_once(stdin) -> None:
        stdin.write(b"".join(POINTS.splitlines(keepends=True)[:30]))
        stdin.close()

    code, stdout, terminal = run_slowly(CONVERT, stderr_on_terminal=True, feed=feed_at_once)
    assert (code, terminal) == (0, b"")
    assert stdout.startswith(b"x,y\n")


def test_a_long_conversion_writes_nothing_on_stderr_without_a_terminal(expected_output):
    code, stdout, stderr = run_slowly(CONVERT, stderr_on_terminal=False)
    assert (code, stderr) == (0, b"")
    assert stdout == expected_output


def test_no_progress_turns_the_bar_off_on_a_terminal(expected_output):
    code, stdout, terminal = run_slowly([*CONVERT, "--no-progress"], stderr_on_terminal=True)
    assert (code, terminal) == (0, b"")
    assert stdout == expected_output


def test_quiet_turns_the_bar_off_on_a_terminal():
    code, _stdout, terminal = run_slowly([*CONVERT, "--quiet"], stderr_on_terminal=True)
    assert (code, terminal) == (0, b"")


def test_progress_draws_the_bar_without_a_terminal(expected_output):
    code, stdout, stderr = run_slowly([*CONVERT, "--progress"], stderr_on_terminal=False)
    assert code == 0
    assert b"\rspline-cli: reading <stdin>" in stderr
    assert stdout == expected_output


def test_no_bar_is_drawn_over_output_going_to_the_same_terminal():
    code, _stdout, terminal = run_slowly([*CONVERT, "-n", "1"], stderr_on_terminal=True, stdout_on_terminal=True)
    assert code == 0
    assert terminal.startswith(b"x,y")
    assert b"spline-cli:" not in terminal


def test_a_long_batch_counts_the_files_done_on_a_terminal(tmp_path):
    (tmp_path / "a.csv").write_bytes(POINTS)
    slow = tmp_path / "slow.csv"
    os.mkfifo(slow)  # the batch waits on it while the test feeds it slowly

    def feed_the_fifo(stdin) -> None:
        stdin.close()
        with open(slow, "wb") as fifo:
            feed_slowly(fifo)

    args = [str(CONSOLE_SCRIPT), "convert", "--jobs", "1", "--out-dir", str(tmp_path / "out"),
            str(tmp_path / "a.csv"), str(slow)]
    code, _stdout, terminal = run_slowly(args, stderr_on_terminal=True, feed=feed_the_fifo)
    assert code == 0
    assert "\rspline-cli: converting [" in terminal.decode() and "1/2 files" in terminal.decode()
    assert (tmp_path / "out" / "slow.csv").read_bytes() == (tmp_path / "out" / "a.csv").read_bytes()
