"""The ``spline-cli`` group and the program's entry point."""

from __future__ import annotations

import importlib
import os
import signal
import sys

import click

from spline_cli import __version__
from spline_cli.cli.helptext import EXAMPLES, SUMMARY
from spline_cli.cli.params import (
    EXIT_DATA,
    StandardOutput,
    Stopped,
    fail,
    guard_standard_error,
    guard_standard_output,
    handle_signals,
    stopped,
)
from spline_cli.common.errors import DataError

#: Each command and the module that defines it: a run imports only its own
#: command's module (a CSV conversion does not load info's, diff's or fit's).
COMMANDS = {
    "convert": "spline_cli.cli.convert",
    "diff": "spline_cli.cli.commands",
    "fit": "spline_cli.cli.fit",
    "info": "spline_cli.cli.commands",
}


class LazyGroup(click.Group):
    """A group whose commands are looked up by name and imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        module = COMMANDS.get(cmd_name)
        if module is None:
            # an unknown name: click suggests the close ones among the commands it holds
            for name in COMMANDS:
                self.commands.setdefault(name, self.get_command(ctx, name))
            return None
        command = getattr(importlib.import_module(module), cmd_name)
        assert isinstance(command, click.Command), cmd_name
        return command


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]}, epilog=EXAMPLES["spline-cli"],
             help=f"""{SUMMARY}

    Each command's --help explains its options and ends with examples.
    Shell completion: see the README (_SPLINE_CLI_COMPLETE=bash_source).
    """)
@click.version_option(__version__, "-V", "--version", prog_name="spline-cli")
def cli() -> None:
    pass


def main() -> None:
    """The console script and ``python -m spline_cli``: the group, with the
    process-wide settings a library must not make (signals, standard output)."""
    # No output digit goes through BLAS (docs/reference.md section 1), so OpenBLAS's
    # thread pool is never needed; not starting it saves about 50 ms of every
    # start-up (numpy reads this when it is imported, later, inside a command).
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    # Die quietly on a closed pipe (`spline-cli ... | head`), like other Unix tools.
    if hasattr(signal, "SIGPIPE"):
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    handle_signals()
    guard_standard_error()
    guard_standard_output()
    try:
        cli(prog_name="spline-cli")
    except DataError as error:  # click's own output failed: --help or --version into a full or closed stdout
        fail(str(error), EXIT_DATA)
    except Stopped as stop:  # a signal outside a command (while parsing the options)
        stopped(stop.signum)
    finally:
        # Whatever is still buffered is written now, while a failure can be reported (once).
        output = sys.stdout
        if isinstance(output, StandardOutput):
            try:
                if not output.failed:
                    output.flush()
            except DataError as error:
                fail(str(error), EXIT_DATA)
            finally:
                output.release()
