"""Start-up (issue 13 item 3): a small conversion imports only what its
formats need.  Every module imported is time paid by each run of a
Makefile's per-file rule; these tests name the ones a path must not load.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: Loaded by no conversion of one file: the other commands' modules, the batch's pool.
NOT_FOR_ONE_FILE = ("spline_cli.cli.commands", "spline_cli.cli.fit", "spline_cli.pipeline.batch",
                    "spline_cli.analysis.info", "spline_cli.analysis.diff", "spline_cli.pipeline.fit",
                    "spline_cli.fitting.pieces", "concurrent.futures", "multiprocessing", "shlex")
#: Loaded by no CSV-to-CSV conversion: the other formats' readers and writers, svgwrite and
#: its pretty-printer, tempfile (with shutil, random and the compression modules behind it).
NOT_FOR_CSV = (*NOT_FOR_ONE_FILE, "svgwrite", "xml.dom.minidom", "defusedxml", "tempfile", "shutil",
               "spline_cli.readers.jsonin", "spline_cli.readers.shapes", "spline_cli.readers.svgdrawing",
               "spline_cli.writers.svg", "spline_cli.writers.json", "spline_cli.writers.overlays")
#: Loaded by no CSV-to-SVG conversion (tempfile: the point lists' spool makes its file only when it must).
NOT_FOR_SVG = (*NOT_FOR_ONE_FILE, "defusedxml", "tempfile", "shutil", "spline_cli.readers.jsonin",
               "spline_cli.readers.shapes", "spline_cli.readers.svgdrawing", "spline_cli.writers.json",
               "spline_cli.writers.csv")


def imported_by(arguments: list[str], cwd: Path) -> set[str]:
    """The modules loaded by ``spline-cli ARGUMENTS`` run in a fresh interpreter."""
    code = (
        "import sys\n"
        "from spline_cli.cli import main\n"
        f"sys.argv[1:] = {arguments!r}\n"
        "try:\n"
        "    main()\n"
        "except SystemExit as stop:\n"
        "    assert not stop.code, stop.code\n"
        "sys.stderr.write('\\n'.join(sorted(sys.modules)))\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, env=env,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    return set(done.stderr.splitlines())


@pytest.fixture()
def ten_points(tmp_path: Path) -> Path:
    path = tmp_path / "ten.csv"
    path.write_text("x,y\n" + "".join(f"{i},{(i * 7) % 5}\n" for i in range(10)))
    return path


def test_a_csv_conversion_loads_neither_other_formats_nor_tempfile(ten_points: Path) -> None:
    loaded = imported_by(["convert", ten_points.name, "-o", "out.csv"], ten_points.parent)
    assert "numpy" in loaded and "spline_cli.writers.csv" in loaded  # the run did convert
    assert sorted(loaded & set(NOT_FOR_CSV)) == []
    assert (ten_points.parent / "out.csv").read_text().startswith("x,y\n")


def test_an_svg_conversion_loads_no_reader_or_writer_of_another_format(ten_points: Path) -> None:
    loaded = imported_by(["convert", ten_points.name, "-o", "out.svg"], ten_points.parent)
    assert "spline_cli.writers.svg" in loaded
    assert sorted(loaded & set(NOT_FOR_SVG)) == []
    assert (ten_points.parent / "out.svg").read_text().rstrip().endswith("</svg>")


def test_every_command_is_still_there_when_asked_for(tmp_path: Path) -> None:
    """The group imports a command's module when that command runs: the
    others are still listed by --help and still run."""
    done = subprocess.run([sys.executable, "-m", "spline_cli", "--help"], capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)), timeout=120)
    assert done.returncode == 0, done.stderr
    table = done.stdout.split("Commands:\n")[1].split("\n\n")[0]
    assert [line.split()[0] for line in table.splitlines()] == ["convert", "diff", "fit", "info"]
    (tmp_path / "a.csv").write_text("x,y\n0,0\n1,2\n3,1\n")
    loaded = imported_by(["info", "a.csv"], tmp_path)
    assert "spline_cli.cli.commands" in loaded and "spline_cli.cli.fit" not in loaded


@pytest.mark.parametrize("typed, meant", [("conver", "convert"), ("info2", "info"), ("ft", "fit"), ("dif", "diff")])
def test_a_mistyped_command_is_still_told_the_one_it_meant(typed: str, meant: str) -> None:
    """click suggests close names among the commands it holds: the lazy group
    holds them all once a name is unknown."""
    from click.testing import CliRunner

    from spline_cli.cli.app import cli

    result = CliRunner().invoke(cli, [typed, "x.csv"], prog_name="spline-cli")
    assert result.exit_code == 2
    assert f"No such command '{typed}'. Did you mean '{meant}'?" in result.output


def test_a_json_input_still_finds_its_reader(tmp_path: Path) -> None:
    """The readers imported on demand are still there when their format comes."""
    (tmp_path / "in.json").write_text('[[0, 0], [1, 2], [3, 1], [4, 3]]')
    loaded = imported_by(["convert", "in.json", "-o", "out.csv"], tmp_path)
    assert "spline_cli.readers.jsonin" in loaded
    assert (tmp_path / "out.csv").read_text().count("\n") == 3 * 16 + 2


def test_atomic_temporary_names_are_the_swept_pattern(tmp_path: Path) -> None:
    """The temporary file (made without tempfile) is mode 0600 and named as
    the sweep of stale files expects: the same name under a dead process's
    id is removed by the next run."""
    from spline_cli.writers import atomic

    target = tmp_path / "out.csv"
    with atomic.atomic_output(str(target)) as stream:
        stream.write(b"x\n")
        [name] = [entry for entry in os.listdir(tmp_path) if entry.endswith(".tmp")]
        assert os.stat(tmp_path / name).st_mode & 0o777 == 0o600
    assert target.read_bytes() == b"x\n" and not (tmp_path / name).exists()
    assert name.startswith(atomic.temporary_prefix(str(target)))
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    stale = name.replace(f".{os.getpid()}.", f".{dead}.")
    (tmp_path / stale).write_bytes(b"left by a killed run")
    assert atomic.remove_stale_temporaries(str(tmp_path)) == [stale]


def test_threads_writing_their_first_svgs_at_once_all_succeed(tmp_path: Path) -> None:
    """svgwrite is imported on the first SVG, with stand-ins for the parts
    it does not need: threads starting together (a Dask worker's, a
    thread pool's) each get the whole module, never a half-imported one."""
    code = (
        "import io, sys, threading\n"
        "import spline_cli\n"
        "spline = spline_cli.build([[0, 0], [1, 2], [3, 1], [4, 3]])\n"
        "start, failures = threading.Barrier(8), []\n"
        "def draw():\n"
        "    start.wait()\n"
        "    try:\n"
        "        spline_cli.write(io.BytesIO(), spline, 'svg')\n"
        "    except Exception as error:\n"
        "        failures.append(repr(error))\n"
        "threads = [threading.Thread(target=draw) for _ in range(8)]\n"
        "for thread in threads: thread.start()\n"
        "for thread in threads: thread.join()\n"
        "assert not failures, failures\n"
    )
    for _ in range(3):  # a race: a few fresh interpreters
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                              env=dict(os.environ, PYTHONPATH=str(ROOT)))
        assert done.returncode == 0, done.stderr[-2000:]


def test_printable_text_skips_the_pattern_and_every_unsafe_character_is_unprintable() -> None:
    """printable() returns str.isprintable() text as it is, without its
    slow-to-compile pattern: sound only if every character the pattern
    escapes is one that isprintable() refuses (checked over all of Unicode)."""
    import re

    from spline_cli.common import errors

    pattern = re.compile(errors._UNSAFE)
    assert [code for code in range(0x110000) if chr(code).isprintable() and pattern.match(chr(code))] == []
    assert errors.printable("plain name.csv") == "plain name.csv"
    assert errors.printable("a\u202eb\nc\udcff") == "a\\u202eb\\nc\\xff"
    assert errors.shortened("c\udcff.csv") == "'c\\xff.csv'"
