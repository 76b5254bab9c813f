"""Help that teaches (issue 7): every ``--help`` ends with worked examples (a
pipeline, a batch, a golden check) that really run, and ``convert --help``
explains each curve type and end policy in one line, in the lecture's words.

The help is taken from the installed console script, as a user sees it.
"""

from __future__ import annotations

import functools
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from spline_cli.common.names import END_POLICIES as ACCEPTED_POLICIES
from spline_cli.common.registry import CURVE_TYPES as ACCEPTED_TYPES

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
ROOT = Path(__file__).resolve().parent.parent
COMMANDS = [[], ["convert"], ["diff"], ["fit"], ["info"]]
IDS = ["spline-cli", "convert", "diff", "fit", "info"]


def help_text(command: list[str]) -> list[str]:
    return list(_help_text(tuple(command)))


@functools.cache
def _help_text(command: tuple[str, ...]) -> tuple[str, ...]:
    completed = subprocess.run([str(CONSOLE_SCRIPT), *command, "--help"], capture_output=True, text=True,
                               check=True, env={**os.environ, "COLUMNS": "100"})
    return tuple(completed.stdout.rstrip("\n").splitlines())


def examples(lines: list[str]) -> list[str]:
    """The shell commands of the help's final Examples section (comments left out)."""
    start = lines.index("  Examples:")
    return [line.strip() for line in lines[start + 1 :] if not line.strip().startswith("#")]


@pytest.mark.parametrize("command", COMMANDS, ids=IDS)
def test_help_ends_with_its_examples_after_the_options(command):
    lines = help_text(command)
    start = lines.index("  Examples:")
    assert start > lines.index("Options:")
    assert all(line.startswith("    ") for line in lines[start + 1 :])  # nothing follows the examples


@pytest.mark.parametrize("command", COMMANDS, ids=IDS)
def test_help_examples_are_a_pipeline_a_batch_and_a_golden_check(command):
    commands = examples(help_text(command))
    assert 2 <= len(commands) <= 4
    assert all("spline-cli" in line for line in commands)
    assert any("|" in line and "||" not in line for line in commands), "a pipeline"
    assert any("data/*.csv" in line for line in commands), "a batch"
    assert any(check in line for line in commands for check in ("golden/", "grep -q")), "a golden check"


#: docs/reference.md section 5 and 6: what the program reads, and what it writes.
READS = ("CSV", "JSON", "SVG", "GeoJSON")
WRITES = ("CSV", "JSON", "SVG")


def names_every_format(text: str, formats: tuple[str, ...]) -> bool:
    return all(re.search(rf"\b{name}\b", text) for name in formats)


def test_the_first_line_of_the_help_names_every_input_and_output_format():
    lines = help_text([])
    summary = lines[lines.index("") + 1 : lines.index("", lines.index("") + 1)]  # the paragraph after Usage
    first = " ".join(line.strip() for line in summary)
    reads, _, writes = first.partition("written as")
    assert names_every_format(reads, READS), first
    assert names_every_format(writes, WRITES), first


def test_the_package_description_names_every_input_and_output_format():
    import tomllib

    description = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["description"]
    reads, _, writes = description.partition(" into ")
    assert names_every_format(reads, READS), description
    assert names_every_format(writes, WRITES), description


def test_the_readme_says_what_the_program_reads_in_its_first_paragraph():
    first = (ROOT / "README.md").read_text().split("\n\n")[1]
    assert names_every_format(first, READS), first


@pytest.fixture()
def workspace(tmp_path: Path) -> Path:
    """A folder as the examples expect: pts.csv, data/*.csv and their golden outputs."""
    (tmp_path / "pts.csv").write_text("x,y\n0,0\n1,2\n2,0\n3,2\n4,0\n")
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "a.csv").write_text("0 0\n1 1\n2 0\n3 1\n")
    (tmp_path / "data" / "b.csv").write_text("0 0\n0 1\n1 1\n1 0\n")
    (tmp_path / "golden").mkdir()
    script = str(CONSOLE_SCRIPT)
    subprocess.run([script, "convert", "pts.csv", "-o", "golden/pts.csv"], cwd=tmp_path, check=True)
    subprocess.run([script, "convert", "--out-dir", "golden", "--to", "svg", "data/a.csv", "data/b.csv"],
                   cwd=tmp_path, check=True)
    return tmp_path


@pytest.mark.skipif(not all(shutil.which(tool) for tool in ("bash", "seq", "awk", "head", "grep", "cmp")),
                    reason="the examples use seq, awk, head, grep and cmp")
@pytest.mark.parametrize("command", COMMANDS, ids=IDS)
def test_every_help_example_runs_and_succeeds(command, workspace):
    environment = {**os.environ, "PATH": f"{CONSOLE_SCRIPT.parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    for line in examples(help_text(command)):
        # pipefail: a spline-cli failing inside a pipeline fails the example too
        completed = subprocess.run(["bash", "-c", f"set -eo pipefail; {line}"], cwd=workspace, capture_output=True,
                                   env=environment, timeout=60, check=False)
        assert completed.returncode == 0, (line, completed.stderr.decode())


#: docs/reference.md section 2, in the lecture's words: does the type pass through the points, and how smooth is it.
CURVE_TYPES = {
    "hermite": ("interpolating", "C1"),
    "cardinal": ("interpolating", "C1"),
    "catmull-rom": ("interpolating", "C1"),
    "bspline": ("approximating", "C2"),
    "polynomial": ("interpolating", "C-infinity"),
    "linear": ("interpolating", "C0"),
}
#: docs/reference.md section 3: the lecture's names for the end policies.
END_POLICIES = {
    "open": "do not draw the final segments",
    "double": "double up the end points",
    "clamped": "start and end on the end points",
    "closed": "loop the spline around",
}


def described(name: str) -> str:
    """The line of convert --help that describes ``name`` (the name, then two spaces or more)."""
    pattern = re.compile(rf"^ {{4}}{re.escape(name)} {{2,}}(\S.*)$")
    (line,) = [match.group(1) for line in help_text(["convert"]) if (match := pattern.match(line))]
    return line


@pytest.mark.parametrize(("curve_type", "words"), CURVE_TYPES.items())
def test_convert_help_says_whether_each_curve_type_interpolates_and_how_smooth_it_is(curve_type, words):
    interpolates, continuity = words
    line = described(curve_type)
    assert f"{interpolates}, {continuity}:" in line


@pytest.mark.parametrize(("policy", "words"), END_POLICIES.items())
def test_convert_help_explains_each_end_policy_in_the_lecture_words(policy, words):
    assert words in described(policy)


@pytest.mark.parametrize("curve_type", ACCEPTED_TYPES)
def test_convert_help_describes_every_curve_type_it_accepts(curve_type):
    assert re.match(r"(interpolating|approximating), C", described(curve_type))


@pytest.mark.parametrize("policy", ACCEPTED_POLICIES)
def test_convert_help_describes_every_end_policy_it_accepts(policy):
    assert described(policy)
