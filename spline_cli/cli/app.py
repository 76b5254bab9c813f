"""The ``spline-cli`` group and the program's entry point."""

from __future__ import annotations

import signal

import click

from spline_cli import __version__
from spline_cli.cli.helptext import EXAMPLES


@click.group(context_settings={"help_option_names": ["-h", "--help"]}, epilog=EXAMPLES["spline-cli"])
@click.version_option(__version__, "-V", "--version", prog_name="spline-cli")
def cli() -> None:
    """Turn control points (CSV or JSON) into splines, written as sampled
    CSV / JSON or as an SVG drawing.

    Each command's --help explains its options and ends with examples.
    Shell completion: see the README (_SPLINE_CLI_COMPLETE=bash_source).
    """


def main() -> None:
    # Die quietly on a closed pipe (`spline-cli ... | head`), like other Unix tools.
    if hasattr(signal, "SIGPIPE"):
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    cli(prog_name="spline-cli")


