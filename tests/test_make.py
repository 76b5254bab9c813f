"""make: the project's Makefile (``make demo`` needs only the package, ``make
test`` adds the test extras, CI runs the README's test command) and the two
Makefiles the README's Batch section shows, run as written in a fresh folder:
the first run builds everything, a run after one input changed rebuilds only
its output, a run with nothing changed does nothing.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
needs_make = pytest.mark.skipif(shutil.which("make") is None, reason="needs GNU make")


def make(folder: Path, *arguments: str) -> subprocess.CompletedProcess:
    environment = {**os.environ, "LC_ALL": "C", "MAKEFLAGS": "",
                   "PATH": f"{CONSOLE_SCRIPT.parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    return subprocess.run(["make", "--no-print-directory", *arguments], cwd=folder, capture_output=True, text=True,
                          env=environment, timeout=300, check=False)


# ---------------------------------------------------------------- the project's Makefile


@pytest.fixture()
def fresh_clone(tmp_path: Path) -> Path:
    """The Makefile and what its stamps depend on, without a venv."""
    for name in ("Makefile", "pyproject.toml"):
        shutil.copy(ROOT / name, tmp_path / name)
    return tmp_path


def planned(folder: Path, target: str) -> list[str]:
    """The commands ``make TARGET`` would run (make -n)."""
    completed = make(folder, "-n", target)
    assert completed.returncode == 0, completed.stderr
    return completed.stdout.splitlines()


@needs_make
def test_make_demo_on_a_fresh_clone_installs_the_package_without_the_test_extras(fresh_clone):
    commands = planned(fresh_clone, "demo")
    installs = [command for command in commands if "pip install" in command and "--upgrade pip" not in command]
    assert installs == [".venv/bin/pip install --quiet -e ."]
    assert commands[-1] == ".venv/bin/python samples/run_cases.py build"


@needs_make
def test_make_test_on_a_fresh_clone_is_one_command_that_installs_the_test_extras(fresh_clone):
    commands = planned(fresh_clone, "test")
    assert commands[0] == "python3 -m venv .venv"
    assert ".venv/bin/pip install --quiet -e '.[test]'" in commands
    assert commands[-1] == "OPENBLAS_NUM_THREADS=1 .venv/bin/python -m pytest -q -n auto"


@needs_make
def test_make_test_after_make_demo_adds_only_the_test_extras(fresh_clone):
    """The demo's venv is reused: no second venv, no second install of the package alone."""
    (fresh_clone / ".venv").mkdir()
    (fresh_clone / ".venv" / ".installed").touch()  # what make demo leaves (newer than pyproject.toml)
    assert planned(fresh_clone, "demo") == [".venv/bin/python samples/run_cases.py build"]
    assert planned(fresh_clone, "test") == [".venv/bin/pip install --quiet -e '.[test]'",
                                            "touch .venv/.installed-test",
                                            "OPENBLAS_NUM_THREADS=1 .venv/bin/python -m pytest -q -n auto"]


def test_ci_runs_exactly_the_readme_test_command():
    setup = (ROOT / "README.md").read_text().split("\n## Set-up", 1)[1].split("\n## ", 1)[0]
    (command,) = [line.split("#")[0].strip() for line in setup.splitlines() if re.match(r"    make test\b", line)]
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    assert command == "make test"
    assert command in ci


TEST_EXTRAS = ("pytest", "hypothesis", "scipy", "lxml", "resvg_py", "PIL")


def test_the_program_runs_with_none_of_the_test_extras(tmp_path):
    """What make demo installs is enough: every command, each output format."""
    blocked = tmp_path / "blocked"
    blocked.mkdir()
    for name in TEST_EXTRAS:
        (blocked / f"{name}.py").write_text(f"raise ImportError('{name} is a test extra')\n")
    path = os.pathsep.join([str(blocked), *filter(None, [os.environ.get("PYTHONPATH")])])
    environment = {**os.environ, "PYTHONPATH": path}
    sample = str(ROOT / "samples" / "star.csv")
    for arguments in (["convert", sample, "--to", "csv", "-o", "a.csv"],
                      ["convert", sample, "--to", "svg", "--show", "control,points,curvature", "-o", "a.svg"],
                      ["convert", sample, "--to", "json", "--fields", "x,y,s", "-o", "a.json"],
                      ["info", sample, "--type", "bspline", "--ends", "closed"],
                      ["diff", "a.csv", "a.csv"]):
        completed = subprocess.run([sys.executable, "-m", "spline_cli", *arguments], cwd=tmp_path,
                                   capture_output=True, env=environment, timeout=120, check=False)
        assert (completed.returncode, completed.stderr) == (0, b""), arguments


# ---------------------------------------------------------------- the README's Makefiles


def readme_makefiles() -> dict[str, str]:
    """The README's Makefiles (indented blocks opening with ``# Makefile:``), as make reads them."""
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"^    # Makefile:.*\n(?:    .*\n)+", text, re.M)
    return {("stamp" if "$?" in block else "pattern"): "".join(line[4:] + "\n" for line in block.splitlines())
            for block in blocks}


SOURCES = {
    "a.csv": "x,y\n0,0\n1,2\n2,0\n3,2\n",
    "b.csv": "x,y\n0,0\n0,1\n1,1\n1,0\n",
    "c.csv": "x,y\n0,0\n2,1\n4,0\n6,1\n8,0\n",
}


def test_the_readme_batch_section_shows_both_makefiles():
    assert sorted(readme_makefiles()) == ["pattern", "stamp"]


def outputs(folder: Path) -> dict[str, int]:
    """Every file in out/ (the stamp too) and its modification time in ns."""
    return {path.name: path.stat().st_mtime_ns for path in sorted((folder / "out").iterdir())}


def converted(path: Path) -> bytes:
    """The SVG the Makefiles' options give, from one plain conversion."""
    return subprocess.run([str(CONSOLE_SCRIPT), "convert", str(path), "--type", "bspline", "--to", "svg"],
                          capture_output=True, timeout=60, check=True).stdout


def spline_cli_runs(completed: subprocess.CompletedProcess) -> list[str]:
    return [line for line in completed.stdout.splitlines() if line.startswith("spline-cli ")]


@needs_make
@pytest.mark.parametrize("kind", ["pattern", "stamp"])
def test_a_readme_makefile_builds_a_fresh_folder_then_only_what_changed(tmp_path, kind):
    (tmp_path / "Makefile").write_text(readme_makefiles()[kind])
    (tmp_path / "data").mkdir()
    long_ago = time.time() - 1000
    for name, text in SOURCES.items():
        (tmp_path / "data" / name).write_text(text)
        os.utime(tmp_path / "data" / name, (long_ago, long_ago))

    first = make(tmp_path, "-j2")  # no out/ yet: the Makefile must make it
    assert first.returncode == 0, first.stderr
    svgs = sorted(name for name in outputs(tmp_path) if name.endswith(".svg"))
    assert svgs == ["a.svg", "b.svg", "c.svg"]
    for name in svgs:
        assert (tmp_path / "out" / name).read_bytes() == converted(tmp_path / "data" / name.replace(".svg", ".csv"))
    assert len(spline_cli_runs(first)) == (1 if kind == "stamp" else 3)

    # every output (and the stamp) well in the past, then one input changed now
    earlier = time.time() - 500
    for path in (tmp_path / "out").iterdir():
        os.utime(path, (earlier, earlier))
    before = outputs(tmp_path)
    (tmp_path / "data" / "b.csv").write_text("x,y\n0,0\n3,3\n6,0\n9,3\n")
    second = make(tmp_path)
    assert second.returncode == 0, second.stderr
    after = outputs(tmp_path)
    changed = sorted(name for name in after if after[name] != before[name])
    assert changed == ([".converted", "b.svg"] if kind == "stamp" else ["b.svg"])
    assert (tmp_path / "out" / "b.svg").read_bytes() == converted(tmp_path / "data" / "b.csv")
    (run,) = spline_cli_runs(second)
    assert [word for word in run.split() if word.startswith("data/")] == ["data/b.csv"]

    third = make(tmp_path)
    assert third.returncode == 0, third.stderr
    assert spline_cli_runs(third) == []
    assert outputs(tmp_path) == after
