"""``spline-cli diff EXPECTED/ ACTUAL/``: golden checks over whole folders
(issue 11; docs/reference.md section 12).

Every file in either folder is compared, recursively, in one process: a
file in EXPECTED only is missing, one in ACTUAL only is extra, .csv .json
and .svg files are compared by value and others byte for byte; the report
ends with "D of N files differ, M missing, E extra" and the exit status is
1 if anything differs.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from spline_cli.cli.app import cli

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
README = Path(__file__).resolve().parent.parent / "README.md"
POINTS = "0 0\n1 2\n3 1\n4 4\n6 0\n"
NUDGED = "0 0\n1 2\n3 1\n4 4\n6.000000000006 0\n"


def run(*args: object, code: int, stdin: str | None = None):
    result = CliRunner().invoke(cli, [str(arg) for arg in args], input=stdin, catch_exceptions=False,
                                prog_name="spline-cli")
    assert result.exit_code == code, result.output
    return result


def output(path: Path, points: str = POINTS, *options: str) -> Path:
    """A genuine spline-cli output of ``points`` at ``path`` (its format from the extension)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    run("convert", "-n", "4", *options, "-o", path, stdin=points, code=0)
    return path


@pytest.fixture()
def folders(tmp_path: Path) -> tuple[Path, Path]:
    """expected/ and actual/, holding the same outputs in nested folders."""
    expected, actual = tmp_path / "expected", tmp_path / "actual"
    for root in (expected, actual):
        output(root / "a.csv")
        output(root / "curves" / "b.svg")
        output(root / "curves" / "deep" / "c.json")
        (root / "notes.txt").write_text("made by spline-cli\n")
    return expected, actual


def summary(out: str) -> str:
    return out.rstrip("\n").splitlines()[-1]


def test_identical_folders_are_equal_with_exit_0_and_no_output(folders):
    result = run("diff", *folders, code=0)
    assert result.stdout == "" and result.stderr == ""


def test_a_differing_file_is_reported_under_a_header_naming_it(folders):
    expected, actual = folders
    output(actual / "curves" / "deep" / "c.json", NUDGED)
    out = run("diff", expected, actual, code=1).stdout
    lines = out.splitlines()
    assert lines[0] == f"{expected / 'curves' / 'deep' / 'c.json'} and {actual / 'curves' / 'deep' / 'c.json'} differ:"
    assert "curve 0, row 16, column x: expected 6.0, actual 6.000000000006" in out
    assert summary(out) == "1 of 4 files differ, 0 missing, 0 extra"


def test_the_detail_is_the_detail_of_comparing_the_two_files(folders):
    expected, actual = folders
    output(actual / "curves" / "b.svg", NUDGED)
    folder_report = run("diff", expected, actual, "--rtol", "1e-14", "--max-listed", "1", code=1).stdout
    file_report = run("diff", expected / "curves" / "b.svg", actual / "curves" / "b.svg", "--rtol", "1e-14",
                      "--max-listed", "1", code=1).stdout
    assert folder_report == file_report + "1 of 4 files differ, 0 missing, 0 extra\n"


def test_missing_and_extra_files_are_named_and_counted(folders):
    expected, actual = folders
    (actual / "curves" / "b.svg").unlink()
    output(actual / "new" / "d.csv")
    out = run("diff", expected, actual, code=1).stdout
    assert f"missing from {actual}{os.sep}: {Path('curves', 'b.svg')}" in out.splitlines()
    assert f"extra in {actual}{os.sep}: {Path('new', 'd.csv')}" in out.splitlines()
    assert summary(out) == "0 of 3 files differ, 1 missing, 1 extra"


def test_files_are_reported_in_sorted_order(folders):
    expected, actual = folders
    output(actual / "a.csv", NUDGED)
    (actual / "notes.txt").write_text("made by hand\n")
    (actual / "curves" / "deep" / "c.json").unlink()
    out = run("diff", expected, actual, code=1).stdout
    named = [line for line in out.splitlines() if not line.startswith(" ")][:-1]
    assert [re.search(r"(a\.csv|c\.json|notes\.txt)", line).group(1) for line in named] == \
        ["a.csv", "c.json", "notes.txt"]
    assert summary(out) == "2 of 3 files differ, 1 missing, 0 extra"


def test_other_files_are_compared_byte_for_byte(folders):
    expected, actual = folders
    (actual / "notes.txt").write_text("made by spline-cli\nand by hand\n")
    out = run("diff", expected, actual, code=1).stdout
    assert (f"{expected / 'notes.txt'} and {actual / 'notes.txt'} differ byte for byte from byte 20, line 2"
            " (not a .csv, .json or .svg file: not compared by value)") in out


def test_a_file_that_cannot_be_read_as_an_output_differs_and_the_rest_are_compared(folders):
    expected, actual = folders
    (actual / "a.csv").write_text("x,y\n0,zero\n")
    output(actual / "curves" / "b.svg", NUDGED)
    out = run("diff", expected, actual, code=1).stdout
    reason = f"{actual / 'a.csv'}:2:2: not a number: 'zero'"
    assert f"{expected / 'a.csv'} and {actual / 'a.csv'} cannot be compared: {reason}" in out
    assert f"{expected / 'curves' / 'b.svg'} and {actual / 'curves' / 'b.svg'} differ:" in out
    assert summary(out) == "2 of 4 files differ, 0 missing, 0 extra"


def test_hidden_files_and_folders_are_left_out(folders):
    expected, actual = folders
    output(actual / ".cache" / "old.csv", NUDGED)
    (actual / ".a.csv.tmp").write_text("a temporary file of convert")
    (expected / ".git").mkdir()
    (expected / ".git" / "HEAD").write_text("ref: refs/heads/main\n")
    run("diff", expected, actual, code=0)


def test_tolerances_apply_to_every_file(folders):
    expected, actual = folders
    for name in ("a.csv", "curves/b.svg", "curves/deep/c.json"):
        output(actual / name, NUDGED)
    assert summary(run("diff", expected, actual, code=1).stdout) == "3 of 4 files differ, 0 missing, 0 extra"
    run("diff", expected, actual, "--rtol", "1e-11", code=0)


def test_ignore_attributes_applies_to_every_drawing(folders):
    expected, actual = folders
    output(actual / "curves" / "b.svg", POINTS, "--stroke", "#000000")
    assert "attribute: curve 0: stroke" in run("diff", expected, actual, code=1).stdout
    run("diff", expected, actual, "--ignore-attributes", code=0)


def test_quiet_prints_nothing_but_the_status_says_it(folders):
    expected, actual = folders
    (actual / "a.csv").unlink()
    result = run("diff", expected, actual, "-q", code=1)
    assert result.stdout == "" and result.stderr == ""


def test_a_folder_and_a_file_are_a_usage_error(folders):
    expected, actual = folders
    for args in ((expected, actual / "a.csv"), (actual / "a.csv", expected)):
        assert "cannot compare folder" in run("diff", *args, code=2).stderr


def test_a_missing_folder_is_a_usage_error(folders, tmp_path):
    expected, _ = folders
    result = run("diff", expected, tmp_path / "build", code=2)
    assert f"{tmp_path / 'build'}: no such folder to compare with folder {expected}" in result.stderr


def test_a_folder_and_standard_input_are_a_usage_error(folders):
    assert "cannot compare folder" in run("diff", folders[0], "-", code=2, stdin="x,y\n").stderr


def test_format_is_for_two_files_not_folders(folders):
    assert "--format is for two files" in run("diff", *folders, "--format", "csv", code=2).stderr


def test_an_unreadable_folder_is_bad_data(folders):
    if os.geteuid() == 0:
        pytest.skip("root reads every folder")
    expected, actual = folders
    (actual / "curves").chmod(0)
    try:
        result = run("diff", expected, actual, code=1)
    finally:
        (actual / "curves").chmod(0o755)
    assert result.stderr.startswith("spline-cli: error: cannot read folder")


def test_special_files_are_not_read(folders):
    if not hasattr(os, "mkfifo"):
        pytest.skip("needs named pipes")
    expected, actual = folders
    os.mkfifo(actual / "pipe.csv")  # reading it would block for ever
    run("diff", expected, actual, code=0)


# ---------------------------------------------------------------- the README's CI recipe


def readme_recipe() -> list[str]:
    """The README's one-command CI check: the indented block that runs
    ``spline-cli diff expected/ build/``."""
    blocks = re.findall(r"\n\n((?:    .*\n)+)", README.read_text(encoding="utf-8"))
    (block,) = [block for block in blocks if "    spline-cli diff expected/ build/\n" in block]
    return [line.strip() for line in block.splitlines()]


def test_the_readme_ci_recipe_catches_a_changed_output(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    (data / "wave.csv").write_text(POINTS)
    (data / "star.csv").write_text("0 1\n0.6 -0.8\n-0.95 0.3\n0.95 0.3\n-0.6 -0.8\n")
    environment = {**os.environ, "PATH": f"{CONSOLE_SCRIPT.parent}{os.pathsep}{os.environ.get('PATH', '')}"}

    def sh(line: str) -> subprocess.CompletedProcess:
        return subprocess.run(["bash", "-c", line], cwd=tmp_path, capture_output=True, text=True, env=environment,
                              timeout=120, check=False)

    def recipe() -> subprocess.CompletedProcess:
        for line in readme_recipe():  # the build, then the check
            completed = sh(line)
            if completed.returncode:
                break
        return completed

    *build, check = readme_recipe()
    assert check == "spline-cli diff expected/ build/"
    for line in build:
        assert sh(line).returncode == 0
    shutil.copytree(tmp_path / "build", tmp_path / "expected")  # the goldens, reviewed and committed
    passed = recipe()
    assert (passed.returncode, passed.stdout, passed.stderr) == (0, "", "")
    (data / "star.csv").write_text("0 1\n0.6 -0.8\n-0.95 0.3\n0.95 0.3\n-0.6 -0.81\n")  # a deliberate change
    changed = recipe()
    assert changed.returncode == 1, changed.stderr
    lines = changed.stdout.splitlines()
    assert lines[0] == "expected/star.svg and build/star.svg differ:"
    value = r"  curve 0, row \d+, column [xy]: expected \S+, actual \S+ \(deviation \S+\)"
    assert any(re.fullmatch(value, line) for line in lines)  # the control point moved, and so did the curve
    assert lines[-1] == "1 of 2 files differ, 0 missing, 0 extra"
    assert changed.stderr == ""
