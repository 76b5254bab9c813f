"""Progress on long work (issue 7): one line on stderr, redrawn in place.

A conversion or a batch that takes longer than DELAY seconds shows what it
is doing (reading, then points written of all, or files done of all), the
rate and the time left.  Short runs print nothing, and nothing is drawn
unless a person is watching: stderr must be a terminal (``wanted``), or
``--progress`` asks for it.  The bar never touches standard output.

The work reports through three calls, cheap enough for an inner loop:
``phase(label, total, unit)``, ``advance(count)`` and ``message(text)`` (a
line printed above the bar, e.g. a warning).  A background thread draws,
so that a phase without counts (reading a large file) still shows its
elapsed time.  ``NO_PROGRESS`` is the do-nothing reporter the library uses
by default.  No numpy here: the module is imported by the command line.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any, TextIO

from spline_cli.common.errors import printable

#: Seconds of work before the first line is drawn: short runs stay silent.
DELAY = 1.0
#: Seconds between redraws.
INTERVAL = 0.2
BAR_WIDTH = 20


def _isatty(stream: Any) -> bool:
    try:
        return bool(stream is not None and stream.isatty())
    except (AttributeError, ValueError, OSError):  # a closed or unusual stream
        return False


def wanted(
    setting: bool | None,
    quiet: bool = False,
    output_on_stdout: bool = False,
    stderr: Any = None,
    stdout: Any = None,
    environ: Mapping[str, str] | None = None,
) -> bool:
    """Whether to draw progress: ``--progress`` / ``--no-progress`` (setting
    True / False) decide; otherwise only for a person at a terminal — stderr
    is a terminal, not ``--quiet``, no ``CI`` variable, ``TERM`` is not
    ``dumb``, and the output does not go to that terminal too (it would be
    interleaved with the bar, as curl's meter avoids)."""
    if setting is not None:
        return setting
    stderr = sys.stderr if stderr is None else stderr
    stdout = sys.stdout if stdout is None else stdout
    environ = os.environ if environ is None else environ
    if quiet or not _isatty(stderr):
        return False
    if environ.get("CI") or environ.get("TERM") == "dumb":
        return False
    return not (output_on_stdout and _isatty(stdout))


def format_count(count: float) -> str:
    """1234 -> '1,234'; 12_345_678 -> '12.3M'; 150_000 -> '150k'."""
    if count < 100_000:
        return f"{int(count):,}"
    suffix, scale = ("G", 1e9) if count >= 1e9 else ("M", 1e6) if count >= 1e6 else ("k", 1e3)
    value = count / scale
    return (f"{value:.1f}" if value < 100 else f"{value:.0f}") + suffix


def format_duration(seconds: float) -> str:
    """'0 s', '42 s', '2:05', '1:02:03' (rounded to whole seconds)."""
    whole = int(round(seconds))
    if whole < 60:
        return f"{whole} s"
    minutes, secs = divmod(whole, 60)
    if minutes < 60:
        return f"{minutes}:{secs:02d}"
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}"


def format_bytes(size: int) -> str:
    for suffix, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if size >= scale:
            return f"{size / scale:.1f} {suffix}"
    return f"{size} B"


def render(label: str, done: int, total: int | None, unit: str, elapsed: float, columns: int = 80) -> str:
    """One progress line (without the carriage return), shorter than ``columns``.

    With a total: ``spline-cli: label [####----]  45% 3.6M/8.0M points, 2.2M/s, 2 s left``,
    the rate and the time left measured over the phase's elapsed seconds (the
    bar narrows, then goes, on a narrow terminal); without a total:
    ``spline-cli: label  3 s``.
    """
    if total is None:
        return f"spline-cli: {label}  {format_duration(elapsed)}"[: columns - 1]
    done = min(done, total)
    fraction = done / total if total else 1.0
    counts = [f"{int(fraction * 100):3d}%", f"{format_count(done)}/{format_count(total)} {unit}"]
    if elapsed > 0 and done > 0:
        rate = done / elapsed
        speed = f"{rate:.1f}" if rate < 10 else format_count(rate)  # files: 0.3/s, not 0/s
        counts += [f"{speed}/s", f"{format_duration((total - done) / rate)} left"]
    head, tail = f"spline-cli: {label}", " ".join(counts[:2]) + "".join(", " + part for part in counts[2:])
    room = columns - 1 - len(head) - len(tail) - 4  # the brackets and a space each side
    width = min(BAR_WIDTH, room)
    if width < 5:
        return f"{head} {tail}"[: columns - 1]
    filled = int(fraction * width)
    return f"{head} [{'#' * filled}{'-' * (width - filled)}] {tail}"


class NoProgress:
    """The reporter that reports nothing (the library's default)."""

    active = False

    def phase(self, label: str, total: int | None = None, unit: str = "") -> None:
        pass

    def advance(self, count: int = 1) -> None:
        pass

    def message(self, text: str) -> None:
        """Print a line on stderr (there is no bar to step around)."""
        print(text, file=sys.stderr, flush=True)

    def counting(self, chunks: Callable[[], Iterable[Any]]) -> Callable[[], Iterable[Any]]:
        return chunks

    def close(self) -> None:
        pass

    def __enter__(self) -> NoProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


NO_PROGRESS = NoProgress()


class Progress(NoProgress):
    """A progress line on ``stream``, drawn from DELAY seconds after it was
    created, every INTERVAL seconds, and cleared by ``close``.

    ``clock`` and ``thread`` are for tests: with ``thread=False`` nothing is
    drawn except by ``tick()``, called by hand.
    """

    active = True

    def __init__(
        self,
        stream: TextIO | None = None,
        delay: float = DELAY,
        interval: float = INTERVAL,
        clock: Callable[[], float] = time.monotonic,
        thread: bool = True,
        width: int | None = None,
    ) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.delay, self.interval, self.clock, self.width = delay, interval, clock, width
        self.started = self.phase_started = clock()
        self.label, self.total, self.unit, self.done = "working", None, "", 0
        self.drawn = 0  # characters of the line now on the terminal
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = None
        if thread:
            self._thread = threading.Thread(target=self._run, name="spline-cli progress", daemon=True)
            self._thread.start()

    def phase(self, label: str, total: int | None = None, unit: str = "") -> None:
        """Start a new stage of the work; its rate is measured from now."""
        with self._lock:
            self.label, self.total, self.unit, self.done = label, total, unit, 0
            self.phase_started = self.clock()
        self.tick()

    def advance(self, count: int = 1) -> None:
        self.done += count  # read by the drawing thread; an int update is atomic under the GIL

    def counting(self, chunks: Callable[[], Iterable[Any]]) -> Callable[[], Iterable[Any]]:
        """A block-iterator factory like ``chunks`` that advances by each block's length."""

        def counted() -> Iterator[Any]:
            for block in chunks():
                yield block
                self.advance(len(block))

        return counted

    def message(self, text: str) -> None:
        """Print ``text`` on its own line; the bar is redrawn below it later."""
        with self._lock:
            self._clear()
            self.stream.write(text + "\n")
            self.stream.flush()

    def tick(self) -> None:
        """Draw the current line, once DELAY seconds have passed."""
        now = self.clock()
        if now - self.started < self.delay:
            return
        with self._lock:
            if self._stop.is_set():
                return
            line = render(self.label, self.done, self.total, self.unit, now - self.phase_started, self._columns())
            padding = " " * max(0, self.drawn - len(line))
            self.stream.write("\r" + line + padding)
            self.stream.flush()
            self.drawn = len(line)

    def close(self) -> None:
        """Stop drawing and clear the line: the terminal is left as it was."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join()
        with self._lock:
            self._clear()

    def _clear(self) -> None:
        if self.drawn:
            self.stream.write("\r" + " " * self.drawn + "\r")
            self.stream.flush()
            self.drawn = 0

    def _columns(self) -> int:
        if self.width is not None:
            return self.width
        try:
            return os.get_terminal_size(self.stream.fileno()).columns or 80
        except (AttributeError, ValueError, OSError):
            return 80

    def _run(self) -> None:
        if self._stop.wait(self.delay):
            return
        while True:
            try:
                self.tick()
            except (OSError, ValueError):  # the terminal went away: stop drawing, keep working
                return
            if self._stop.wait(self.interval):
                return


def reporter(enabled: bool) -> NoProgress:
    """A Progress on stderr if enabled, else NO_PROGRESS."""
    return Progress() if enabled else NO_PROGRESS


def describe_inputs(inputs: list[str]) -> str:
    """'reading pts.csv (46.3 MB)', 'reading <stdin>', 'reading 3 files (1.2 MB)'."""
    names = ["<stdin>" if path == "-" else printable(os.path.basename(path)) for path in inputs]
    size = 0
    for path in inputs:
        try:
            if path != "-" and os.path.isfile(path):
                size += os.path.getsize(path)
        except OSError:
            pass
    what = names[0] if len(names) == 1 else f"{len(names)} files"
    return f"reading {what}" + (f" ({format_bytes(size)})" if size else "")
