"""What the commands share: option types, messages on stderr and the
mapping of exceptions to exit codes (docs/reference.md section 7): 0
success, 1 bad data, 2 bad usage (click's convention), 3 an internal error
(a bug: please report it).  No numpy here.
"""

from __future__ import annotations

import math
import signal
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import click

from spline_cli.common.errors import printable
from spline_cli.common.fields import parse_fields
from spline_cli.common.names import OVERLAYS

if TYPE_CHECKING:
    from spline_cli.pipeline.progress import NoProgress

EXIT_DATA, EXIT_INTERNAL = 1, 3


class FiniteFloat(click.ParamType):
    """A float that is not NaN or infinite, optionally within [low, high]."""

    name = "float"

    def __init__(self, low: float | None = None, high: float | None = None) -> None:
        self.low, self.high = low, high

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            number = value
        else:
            try:
                number = float(value)
            except ValueError:
                self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        if self.low is not None and number < self.low:
            bound = f"between {self.low:g} and {self.high:g}" if self.high is not None else f">= {self.low:g}"
            self.fail(f"{value!r} is not {bound}", param, ctx)
        if self.high is not None and number > self.high:
            bound = f"between {self.low:g} and {self.high:g}" if self.low is not None else f"<= {self.high:g}"
            self.fail(f"{value!r} is not {bound}", param, ctx)
        return number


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
                self.fail(f"unknown overlay {name!r} (choose from {', '.join(self.choices)})", param, ctx)
        return names


class FieldList(click.ParamType):
    """Comma-separated output fields (spline_cli.common.fields)."""

    name = "list"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            return parse_fields(value)
        except ValueError as error:
            self.fail(str(error), param, ctx)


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
    one line on stderr, an interrupt 130, a bug 3 (traceback only with --debug)."""
    from spline_cli.common.errors import DataError

    try:
        yield
    except DataError as error:
        fail(str(error), EXIT_DATA)
    except KeyboardInterrupt:
        click.echo("spline-cli: interrupted", err=True)
        sys.exit(130)
    except MemoryError:
        fail("out of memory: the input or the requested samples are too large", EXIT_DATA)
    except (click.exceptions.Exit, click.ClickException, SystemExit):
        raise
    except Exception as error:  # an unforeseen failure is a bug, never a traceback
        if debug:
            import traceback

            traceback.print_exc()
        click.echo(
            f"spline-cli: internal error: {type(error).__name__}: {printable(str(error))}"
            " (please report it; --debug shows the traceback)",
            err=True,
        )
        sys.exit(EXIT_INTERNAL)


def on_signal(number: int, frame: Any) -> None:
    """Unwind normally, so that temporary output files are removed."""
    raise KeyboardInterrupt


def catch_termination() -> None:
    """SIGTERM unwinds like an interrupt (no partial output is left)."""
    signal.signal(signal.SIGTERM, on_signal)

