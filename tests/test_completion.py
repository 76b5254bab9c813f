"""Shell completion (issue 7) through click's own mechanism: the installed
console script prints a completion script for bash, zsh and fish when
``_SPLINE_CLI_COMPLETE={shell}_source`` is set, and answers that script's
questions with the commands, options and choices."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from spline_cli.common.fields import FIELD_NAMES, parse_fields
from spline_cli.common.names import END_POLICIES, OVERLAYS
from spline_cli.common.registry import CURVE_TYPES

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
#: How each shell's script hooks itself to the command (click's templates).
REGISTRATION = {
    "bash": "complete -o nosort -F _spline_cli_completion spline-cli",
    "zsh": "compdef _spline_cli_completion spline-cli",
    "fish": "complete --no-files --command spline-cli --arguments",
}


def environment(**variables: str) -> dict[str, str]:
    path = f"{CONSOLE_SCRIPT.parent}{os.pathsep}{os.environ.get('PATH', '')}"
    return {**os.environ, "PATH": path, **variables}


def completion(**variables: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(CONSOLE_SCRIPT)], capture_output=True, text=True, env=environment(**variables),
                          timeout=60, check=False)


@pytest.mark.parametrize("shell", ["bash", "zsh", "fish"])
def test_the_console_script_prints_a_completion_script_for_each_shell(shell):
    completed = completion(_SPLINE_CLI_COMPLETE=f"{shell}_source")
    assert (completed.returncode, completed.stderr) == (0, "")
    assert REGISTRATION[shell] in completed.stdout
    assert f"_SPLINE_CLI_COMPLETE={shell}_complete" in completed.stdout


def bash_completes(*words: str) -> list[str]:
    """Source the bash script and ask it to complete ``spline-cli WORDS``, as bash does on tab."""
    words_array = " ".join(f"'{word}'" for word in ("spline-cli", *words))
    program = (
        'eval "$(_SPLINE_CLI_COMPLETE=bash_source spline-cli)"\n'
        f"COMP_WORDS=({words_array}); COMP_CWORD={len(words)}\n"
        "_spline_cli_completion spline-cli\n"
        'printf "%s\\n" "${COMPREPLY[@]}"\n'
    )
    completed = subprocess.run(["bash", "-c", program], capture_output=True, text=True, env=environment(),
                               timeout=60, check=True)
    return completed.stdout.split()


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completes_the_commands():
    assert bash_completes("") == ["convert", "diff", "fit", "info"]


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completes_an_option_from_its_start():
    assert bash_completes("convert", "--ty") == ["--type"]


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completes_the_curve_types():
    assert bash_completes("convert", "--type", "") == list(CURVE_TYPES)


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completes_an_overlay_name():
    assert bash_completes("convert", "--show", "cont") == ["control"]


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completes_the_item_after_the_last_comma_keeping_the_list():
    assert bash_completes("convert", "--show", "points,cu") == ["points,curvature"]


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_offers_only_the_overlays_not_yet_listed():
    assert bash_completes("convert", "--show", "control,points,tangents,joints,") == [
        "control,points,tangents,joints,curvature"]
    assert bash_completes("convert", "--show", "joints,") == [
        f"joints,{name}" for name in OVERLAYS if name != "joints"]


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completes_field_names():
    assert bash_completes("convert", "--fields", "cur") == ["curve", "curvature"]
    assert bash_completes("convert", "--fields", "x,dd") == ["x,ddx", "x,ddy", "x,ddz"]


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_offers_curve_only_as_the_first_field():
    """parse_fields refuses curve anywhere but first: completion does not offer it there."""
    assert bash_completes("convert", "--fields", "s,cur") == ["s,curvature"]


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_every_completed_field_list_is_accepted():
    offered = bash_completes("convert", "--fields", "x,")
    assert {completed.split(",")[1] for completed in offered} == set(FIELD_NAMES) - {"x", "curve"}
    for completed in offered:
        assert parse_fields(completed) == tuple(completed.split(","))


def test_zsh_completes_an_item_of_a_comma_list():
    completed = completion(_SPLINE_CLI_COMPLETE="zsh_complete", COMP_WORDS="spline-cli convert --show points,cu",
                           COMP_CWORD="3")
    lines = completed.stdout.splitlines()
    assert [lines[index + 1] for index in range(0, len(lines), 3)] == ["points,curvature"]


def test_zsh_is_offered_the_end_policies():
    completed = completion(_SPLINE_CLI_COMPLETE="zsh_complete", COMP_WORDS="spline-cli convert --ends ",
                           COMP_CWORD="3")
    lines = completed.stdout.splitlines()
    # zsh_complete answers in triples: type, value, description
    assert [lines[index + 1] for index in range(0, len(lines), 3)] == list(END_POLICIES)


def test_fish_is_offered_the_end_policies():
    completed = completion(_SPLINE_CLI_COMPLETE="fish_complete", COMP_WORDS="spline-cli convert --ends ",
                           COMP_CWORD="")
    assert completed.stdout.splitlines() == [f"plain,{policy}" for policy in END_POLICIES]
