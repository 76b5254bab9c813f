"""What the commands share: option types, messages on stderr, standard
output, signals and the mapping of exceptions to exit codes
(docs/reference.md section 7): 0 success, 1 bad data, 2 bad usage (click's
convention), 3 an internal error (a bug: please report it), 128 + N stopped
by signal N (SIGHUP 129, SIGINT 130, SIGTERM 143).  No numpy here.
"""

from __future__ import annotations

import errno
import math
import os
import re
import signal
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import click

from spline_cli.common.columns import column_list
from spline_cli.common.errors import DataError, printable, shortened, shown
from spline_cli.common.fields import FIELD_NAMES, parse_fields
from spline_cli.common.names import OVERLAYS
from spline_cli.pipeline.workers import holding_sigpipe

if TYPE_CHECKING:
    from click.shell_completion import CompletionItem

    from spline_cli.pipeline.progress import NoProgress

EXIT_DATA, EXIT_INTERNAL = 1, 3
#: What an internal error's line ends with.
INTERNAL_HINT = " (please report it; --debug shows the traceback)"


def quoted(value: Any) -> str:
    """An option value as a usage message quotes it: ``'tight'``, cut to
    about 40 characters (``'1000...' (401 characters)``): a message stays
    one short line whatever was typed."""
    return shortened(value) if isinstance(value, str) else shown(value, 40)


class Choice(click.Choice):
    """click's Choice, quoting a wrong value shortened (``--type`` with 400 digits is one short line)."""

    def get_invalid_choice_message(self, value: Any, ctx: click.Context | None) -> str:
        return super().get_invalid_choice_message(_Quoted(value), ctx)


class _Quoted:
    """A value whose repr is ``quoted(value)``, for click's ``{value!r}``."""

    def __init__(self, value: Any) -> None:
        self.value = value

    def __repr__(self) -> str:
        return quoted(self.value)


class BoundedInt(click.IntRange):
    """A whole number within [low, high], both ends shown in --help
    (``[1<=x<=1000000]``, click's notation) and in the usage error for a
    value outside, however many digits it has (no OverflowError later)."""

    def __init__(self, low: int, high: int) -> None:
        super().__init__(min=low, max=high)

    def convert(self, value, param, ctx):
        if isinstance(value, int) and not isinstance(value, bool):
            number = value
        else:
            text = str(value).strip()
            if len(text) > 40 and _DIGITS.fullmatch(text):
                # more digits than any bound: out of range, without asking int() (4,300 digits at most)
                self.fail(f"{quoted(text)} is not in the range {self._describe_range()}.", param, ctx)
            try:
                number = int(text)
            except ValueError:
                self.fail(f"{quoted(value)} is not a valid integer.", param, ctx)
        if not self.min <= number <= self.max:
            shown_number = str(number) if len(str(number)) <= 40 else quoted(str(value))
            self.fail(f"{shown_number} is not in the range {self._describe_range()}.", param, ctx)
        return number


_DIGITS = re.compile(r"[+-]?[0-9]+")


class FiniteFloat(click.FloatRange):
    """A float that is not NaN or infinite, within [low, high] (``low_open``:
    above low); the range shows in --help in click's notation (``[x>0]``,
    ``[0<=x<=1]``).  Without ``high``, any finite number up to the largest
    double (1.8e308) is within range; a value written with more digits than
    that is refused as not finite, as float() would read it as inf."""

    name = "float"

    def __init__(self, low: float | None = None, high: float | None = None, low_open: bool = False) -> None:
        super().__init__(min=low, max=high, min_open=low_open)

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            number = value
        else:
            try:
                number = float(value)
            except (ValueError, TypeError):
                self.fail(f"{quoted(value)} is not a number", param, ctx)
        if not math.isfinite(number):
            self.fail(f"{quoted(value)} is not a finite number", param, ctx)
        below = self.min is not None and (number <= self.min if self.min_open else number < self.min)
        above = self.max is not None and number > self.max
        if below or above:
            self.fail(f"{quoted(value)} is not in the range {self._describe_range()}.", param, ctx)
        return number

    def _describe_range(self) -> str:
        """click's notation, the bounds as a user types them: ``0<=x<=1``, ``x>0``, ``x>=0``."""
        if self.min is None and self.max is None:
            return "finite"
        low = "" if self.min is None else f"{self.min:g}{'<' if self.min_open else '<='}"
        if self.max is None:
            return f"x{'>' if self.min_open else '>='}{self.min:g}"
        return f"{low}x<={self.max:g}"


def complete_list(incomplete: str, names: tuple[str, ...], first_only: tuple[str, ...] = ()) -> list[CompletionItem]:
    """Shell completion of the last item of a comma-separated list:
    ``points,cu`` -> ``points,curvature``.  Names already listed are not
    offered again, nor those of ``first_only`` after the first item."""
    from click.shell_completion import CompletionItem  # only when completing: not at start-up

    done, _, start = incomplete.rpartition(",")
    listed = {name.strip() for name in done.split(",")} if done else set()
    prefix = done + "," if done else ""
    return [CompletionItem(prefix + name) for name in names
            if name.startswith(start.strip()) and name not in listed and not (done and name in first_only)]


class ShowList(click.ParamType):
    """Comma-separated overlay names."""

    name = "list"
    choices = OVERLAYS

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        names = tuple(name.strip() for name in value.split(",") if name.strip())
        for name in names:
            if name not in self.choices:
                self.fail(f"unknown overlay {shortened(name)} (choose from {', '.join(self.choices)})", param, ctx)
        return names

    def shell_complete(self, ctx, param, incomplete):
        return complete_list(incomplete, self.choices)


class FieldList(click.ParamType):
    """Comma-separated output fields (spline_cli.common.fields)."""

    name = "list"

    def shell_complete(self, ctx, param, incomplete):
        return complete_list(incomplete, FIELD_NAMES, first_only=("curve",))

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            return parse_fields(value)
        except ValueError as error:
            self.fail(str(error), param, ctx)


class ColumnList(click.ParamType):
    """Input columns by header name or number, comma-separated
    (spline_cli.common.columns); with ``none_allowed`` also the word none."""

    name = "list"

    def __init__(self, none_allowed: bool = False) -> None:
        self.none_allowed = none_allowed

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            return column_list(value, param.opts[-1] if param is not None else "columns", self.none_allowed)
        except ValueError as error:
            self.fail(str(error).split(": ", 1)[-1], param, ctx)


class Colour(click.ParamType):
    """An SVG colour in a small safe grammar (spline_cli.writers.colors)."""

    name = "colour"

    def convert(self, value, param, ctx):
        from spline_cli.writers.colors import parse_color

        try:
            return parse_color(value)
        except ValueError as error:
            self.fail(str(error), param, ctx)


def warner(quiet: bool, progress: NoProgress | None = None) -> Callable[[str], None]:
    """A function that prints a warning on stderr (nothing when quiet)."""

    def warn(message: str) -> None:
        if not quiet:
            say(f"spline-cli: warning: {printable(message)}", progress)

    return warn


def say(text: str, progress: NoProgress | None = None) -> None:
    """A line on stderr, stepping around a progress bar being drawn there."""
    if progress is not None and progress.active:
        progress.message(text)
    else:
        click.echo(text, err=True)


def fail(message: str, code: int) -> None:
    """An error line on stderr (one line, whatever the message quotes), then exit with ``code``."""
    click.echo(f"spline-cli: error: {printable(message)}", err=True)
    sys.exit(code)


@contextmanager
def exit_codes(debug: bool) -> Iterator[None]:
    """Map what a command raises to the exit codes of docs/reference.md section 7: bad data is 1 with
    one line on stderr, a stopping signal 128 + its number, a bug 3 (traceback only with --debug)."""
    try:
        yield
    except DataError as error:
        fail(str(error), EXIT_DATA)
    except Stopped as stop:
        stopped(stop.signum)
    except KeyboardInterrupt:  # SIGINT where handle_signals was not called (the library, CliRunner)
        stopped(signal.SIGINT)
    except MemoryError:
        fail("out of memory: the input or the requested samples are too large", EXIT_DATA)
    except (click.exceptions.Exit, click.ClickException, SystemExit):
        raise
    except Exception as error:  # an unforeseen failure is a bug, never a traceback
        if debug:
            import traceback

            traceback.print_exc()
        click.echo(
            f"spline-cli: internal error: {type(error).__name__}: {printable(str(error))}{INTERNAL_HINT}",
            err=True,
        )
        sys.exit(EXIT_INTERNAL)


# ---------------------------------------------------------------- signals

#: The signals that stop the program cleanly, with the word its one line on stderr says.
STOP_SIGNALS = {
    getattr(signal, name): word
    for name, word in (("SIGHUP", "hung up"), ("SIGINT", "interrupted"), ("SIGTERM", "terminated"))
    if hasattr(signal, name)
}


class Stopped(BaseException):
    """A stopping signal arrived.  A BaseException, like KeyboardInterrupt:
    ``except Exception`` does not swallow it, while every ``finally`` and
    ``with`` on the way out still runs (the temporary output is removed, a
    batch stops its workers).  It is not a KeyboardInterrupt, which click
    would turn into "Aborted!" and exit status 1."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def on_signal(signum: int, frame: Any) -> None:
    """Unwind with Stopped; further stopping signals are ignored, so that the
    cleanup itself is not cut short."""
    for other in STOP_SIGNALS:
        signal.signal(other, signal.SIG_IGN)
    raise Stopped(signum)


def handle_signals() -> None:
    """SIGHUP, SIGINT and SIGTERM stop the program with its line on stderr
    and exit status 128 + the signal's number, leaving no partial output.  A
    signal the program was started with ignored (``nohup``, a background
    job's SIGINT) stays ignored."""
    for signum in STOP_SIGNALS:
        if signal.getsignal(signum) != signal.SIG_IGN:
            signal.signal(signum, on_signal)


def stopped(signum: int) -> None:
    """The line of a stopping signal on stderr, then exit with 128 + its number."""
    try:
        click.echo(f"spline-cli: {STOP_SIGNALS.get(signum, 'stopped')}", err=True)
    except OSError:  # stderr is gone too: the status still says it
        pass
    sys.exit(128 + signum)


# ---------------------------------------------------------------- standard output


class StandardOutput:
    """``sys.stdout`` (or, as ``.buffer``, its binary stream) whose failures
    are data errors: ``cannot write to standard output: No space left on
    device`` (``> /dev/full``), or ``...: it is closed`` (``>&-``), exit
    status 1, one line, for every command and for --help and --version alike.

    The first failure sticks: every later write or flush raises it again
    (nothing written after lost data is worth having), and ``release``
    sends what is still buffered to /dev/null, so that the interpreter's
    flush at exit adds no second message.  A closed pipe (``| head``) is
    left to SIGPIPE, as before.  ``stream`` None: standard output is closed.
    """

    def __init__(self, stream: Any, binary: bool = False, failures: list[DataError] | None = None) -> None:
        self._stream = stream
        self._binary = binary
        self._failures = [] if failures is None else failures  # shared with the text or binary twin

    @property
    def failed(self) -> bool:
        return bool(self._failures)

    def write(self, data: Any) -> int:
        if isinstance(data, str) == self._binary:  # as a real stream would: click probes with empty writes
            raise TypeError(f"write() argument must be {'bytes' if self._binary else 'str'}")
        if not data:
            return 0
        return self._guarded(self._stream.write if self._stream is not None else None, data)

    def writelines(self, lines: Any) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        if self._stream is not None or self._failures:
            self._guarded(self._stream.flush if self._stream is not None else None)

    def _guarded(self, operation: Callable[..., Any] | None, *args: Any) -> Any:
        if self._failures:
            raise self._failures[0]
        if operation is None:
            self._failures.append(DataError("cannot write to standard output: it is closed"))
            raise self._failures[0]
        try:
            return operation(*args)
        except BrokenPipeError:
            raise
        except OSError as error:
            self._failures.append(DataError(f"cannot write to standard output: {error.strerror or error}"))
            raise self._failures[0] from None

    @property
    def buffer(self) -> StandardOutput:
        return StandardOutput(None if self._stream is None else self._stream.buffer, True, self._failures)

    def isatty(self) -> bool:
        return self._stream is not None and self._stream.isatty()

    def fileno(self) -> int:
        if self._stream is None:
            raise OSError(errno.EBADF, "standard output is closed")
        return self._stream.fileno()

    def __getattr__(self, name: str) -> Any:
        if self._stream is None:
            closed = {"encoding": "utf-8", "errors": "strict", "closed": False, "name": "<stdout>"}
            if name in closed:
                return closed[name]
            raise AttributeError(name)
        return getattr(self._stream, name)

    def release(self) -> None:
        """After a failure: ``sys.stdout`` becomes the stream underneath
        again, its descriptor /dev/null, where its leftovers are flushed at
        exit (a closed standard output becomes None again)."""
        if not self._failures:
            return
        if self._stream is not None:
            try:
                descriptor = os.open(os.devnull, os.O_WRONLY)
                os.dup2(descriptor, self._stream.fileno())
                os.close(descriptor)
            except (OSError, ValueError):
                return
        if sys.stdout is self:
            sys.stdout = self._stream


def guard_standard_output() -> None:
    """Make ``sys.stdout`` a StandardOutput.  When the program was started
    with descriptor 1 closed, /dev/null takes that number, so that no file
    opened later (an input, a temporary output) receives what is meant for
    standard output."""
    if sys.stdout is None:
        try:
            os.fstat(1)
        except OSError:
            descriptor = os.open(os.devnull, os.O_WRONLY)
            if descriptor != 1:
                os.dup2(descriptor, 1)
                os.close(descriptor)
    if not isinstance(sys.stdout, StandardOutput):
        sys.stdout = StandardOutput(sys.stdout)


# ---------------------------------------------------------------- standard error


class StandardError:
    """``sys.stderr`` whose failures are swallowed: a warning or an error
    line that cannot be written (``2>/dev/full``, ``2>&-``, stderr a pipe
    whose reader is gone) is lost, but it never becomes a traceback, a
    death by SIGPIPE or another exit status; the run's status stays the
    one docs/reference.md section 7 gives for what it did.

    Every write is flushed at once, with SIGPIPE held back (a closed pipe
    gives EPIPE, and the signal it raised is discarded), so nothing is left
    buffered for the interpreter's flush at exit, whose failure would be
    status 120.  After the first failure nothing more is tried.  ``stream``
    None: standard error was closed when the program started.
    """

    def __init__(self, stream: Any) -> None:
        self._stream = stream
        self.failed = stream is None

    def write(self, text: str) -> int:
        if not isinstance(text, str):  # as a real text stream would: click probes with an empty bytes write
            raise TypeError(f"write() argument must be str, not {type(text).__name__}")
        if text and not self.failed:
            self._guarded(lambda: (self._stream.write(text), self._stream.flush()))
        return len(text)

    def writelines(self, lines: Any) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        if not self.failed:
            self._guarded(self._stream.flush)

    def _guarded(self, operation: Callable[[], Any]) -> None:
        with holding_sigpipe():
            try:
                operation()
            except (OSError, ValueError):  # ValueError: the stream was closed under us
                self.failed = True

    def isatty(self) -> bool:
        try:
            return self._stream is not None and self._stream.isatty()
        except (OSError, ValueError):
            return False

    def fileno(self) -> int:
        if self._stream is None:
            raise OSError(errno.EBADF, "standard error is closed")
        return self._stream.fileno()

    def __getattr__(self, name: str) -> Any:
        if self._stream is None:
            closed = {"encoding": "utf-8", "errors": "backslashreplace", "closed": False, "name": "<stderr>"}
            if name in closed:
                return closed[name]
            raise AttributeError(name)
        return getattr(self._stream, name)


def guard_standard_error() -> None:
    """Make ``sys.stderr`` a StandardError.  When the program was started
    with descriptor 2 closed, /dev/null takes that number, so that no file
    opened later (an input, a temporary output) receives the messages."""
    stream = sys.stderr
    try:
        os.fstat(2)
    except OSError:
        descriptor = os.open(os.devnull, os.O_WRONLY)
        if descriptor != 2:
            os.dup2(descriptor, 2)
            os.close(descriptor)
        stream = None
    if not isinstance(sys.stderr, StandardError):
        sys.stderr = StandardError(stream)
