"""The hostile-input corpus (issue 4): every file of tests/corpus/ through the
command, as listed in tests/corpus/MANIFEST.json.

A manifest entry gives the input, its convert options and the expected exit
code.  For bad data (1): a fragment of the message and where it is located
("" for the file alone, "3:2" for line 3 column 2, null for a message about
the whole drawing), exactly one line on stderr, no traceback, an existing
output file left byte-identical and no temporary file left.  For accepted
input (0): the exact output.

The inputs too large to commit (a 10 MB single line, JSON nested 100,000
deep) are made at test time.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from spline_cli.cli.app import cli

CORPUS = Path(__file__).resolve().parent / "corpus"
MANIFEST = json.loads((CORPUS / "MANIFEST.json").read_text(encoding="utf-8"))
PRECIOUS = b"an existing output file\nthat a failed run must not touch\n"
CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
ERROR_CASES = [entry for entry in MANIFEST if entry["exit"] == 1]
ACCEPTED_CASES = [entry for entry in MANIFEST if entry["exit"] == 0]


def case_id(entry: dict) -> str:
    return " ".join([entry["input"], *entry["args"]])


def output_name(args: list[str]) -> str:
    fmt = args[args.index("--to") + 1] if "--to" in args else "csv"
    return "out." + fmt


def convert_in(directory: Path, name: str, args: list[str]):
    """Run ``spline-cli convert NAME ARGS -o out.<fmt>`` in-process inside directory."""
    cwd = os.getcwd()
    os.chdir(directory)
    try:
        return CliRunner().invoke(cli, ["convert", name, *args, "-o", output_name(args)],
                                  catch_exceptions=False, prog_name="spline-cli")
    finally:
        os.chdir(cwd)


def check_failed_cleanly(directory: Path, entry: dict, code: int, stdout: str, stderr: str) -> None:
    name, out = entry["input"], output_name(entry["args"])
    assert code == entry["exit"], stderr
    assert stdout == ""
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    where = entry["where"]
    if where is None:
        prefix = "spline-cli: error: "
    else:
        prefix = f"spline-cli: error: {name}{':' + where if where else ''}: "
    assert lines[0].startswith(prefix), lines[0]
    assert entry["message"] in lines[0]
    assert (directory / out).read_bytes() == PRECIOUS
    assert sorted(os.listdir(directory)) == sorted({name, out}), "temporary or partial files left behind"


def test_the_corpus_has_at_least_60_hostile_inputs_and_every_file_is_listed():
    listed = {entry["input"] for entry in MANIFEST}
    files = {path.name for path in CORPUS.iterdir()} - {"MANIFEST.json"}
    assert files == listed
    assert len({entry["input"] for entry in ERROR_CASES}) >= 60
    assert all((CORPUS / name).stat().st_size < 4096 for name in files), "keep the corpus small"


@pytest.mark.parametrize("entry", ERROR_CASES, ids=case_id)
def test_bad_input_is_one_clear_error_and_touches_nothing(tmp_path, entry):
    shutil.copy(CORPUS / entry["input"], tmp_path / entry["input"])
    (tmp_path / output_name(entry["args"])).write_bytes(PRECIOUS)
    result = convert_in(tmp_path, entry["input"], entry["args"])
    check_failed_cleanly(tmp_path, entry, result.exit_code, result.stdout, result.stderr)


@pytest.mark.parametrize("entry", ACCEPTED_CASES, ids=case_id)
def test_accepted_input_gives_the_exact_output(tmp_path, entry):
    shutil.copy(CORPUS / entry["input"], tmp_path / entry["input"])
    (tmp_path / "out.csv").write_bytes(PRECIOUS)
    result = convert_in(tmp_path, entry["input"], entry["args"])
    assert (result.exit_code, result.stderr) == (0, "")
    assert (tmp_path / "out.csv").read_text(encoding="utf-8") == entry["output"]
    assert sorted(os.listdir(tmp_path)) == sorted({entry["input"], "out.csv"})


#: What numpy's representations look like in a message: np.float64(1.0), array([1., 2.]), dtype=int64.
NUMPY_REPR = re.compile(r"\bnp\.|\bnumpy\.|float64|float32|int64|int32|array\(|dtype")


def test_no_message_of_the_corpus_shows_a_numpy_representation(tmp_path):
    """Every error and warning the corpus produces, accepted inputs included:
    numbers are written as the user wrote them (1.0), never as numpy's
    np.float64(1.0)."""
    messages = []
    for index, entry in enumerate(MANIFEST):
        directory = tmp_path / str(index)
        directory.mkdir()
        shutil.copy(CORPUS / entry["input"], directory / entry["input"])
        result = convert_in(directory, entry["input"], entry["args"])
        messages += result.stderr.splitlines()
    assert len(messages) >= len(ERROR_CASES)
    assert [message for message in messages if NUMPY_REPR.search(message)] == []


def test_the_real_program_reports_the_corpus_the_same_way(tmp_path):
    """Every 12th error case once more through the console script (its start-up
    costs a fraction of a second), in one directory per case, in parallel."""
    from concurrent.futures import ThreadPoolExecutor

    def run(index_entry):
        index, entry = index_entry
        directory = tmp_path / str(index)
        directory.mkdir()
        shutil.copy(CORPUS / entry["input"], directory / entry["input"])
        (directory / output_name(entry["args"])).write_bytes(PRECIOUS)
        completed = subprocess.run(
            [str(CONSOLE_SCRIPT), "convert", entry["input"], *entry["args"], "-o", output_name(entry["args"])],
            capture_output=True, cwd=directory, timeout=120, check=False)
        return directory, entry, completed

    with ThreadPoolExecutor(max_workers=4) as pool:
        for directory, entry, completed in pool.map(run, enumerate(ERROR_CASES[::12])):
            check_failed_cleanly(directory, entry, completed.returncode, completed.stdout.decode(),
                                 completed.stderr.decode("utf-8", "replace"))


# ---------------------------------------------------------------- made at test time

TEN_MB = 10 * 1024 * 1024


@pytest.mark.parametrize(
    ("name", "make", "where", "message"),
    [("digits.csv", lambda: b"1" * TEN_MB + b"\n", "1", "need at least 2 coordinates per point (x, y)"),
     ("fields.txt", lambda: b"0 0\n" + b"2 " * (TEN_MB // 2), "2", f"expected 2 fields, found {TEN_MB // 2}"),
     ("no-newline.txt", lambda: b"0 0\n1 1\n" + b"x" * TEN_MB, "3", "expected 2 fields, found 1"),
     ("string.json", lambda: b'{"points": "' + b"a" * TEN_MB + b'"}', "", "points: expected a list"),
     ("one-number.json", lambda: b"[[0, 0], [1, 1" + b"0" * TEN_MB + b"]]", "", "points[1][1]: number out of range")],
    ids=["digits", "fields", "no-newline", "json-string", "json-number"],
)
def test_a_10_mb_single_line_is_one_clear_error(tmp_path, name, make, where, message):
    (tmp_path / name).write_bytes(make())
    (tmp_path / "out.csv").write_bytes(PRECIOUS)
    entry = {"input": name, "args": [], "exit": 1, "where": where, "message": message}
    result = convert_in(tmp_path, name, [])
    check_failed_cleanly(tmp_path, entry, result.exit_code, result.stdout, result.stderr)


@pytest.mark.parametrize(("opening", "closing"), [("[", "]"), ('{"points": ', "}"), ('{"a": [', "]}")],
                         ids=["lists", "objects", "mixed"])
def test_json_nested_100000_deep_is_one_clear_error(tmp_path, opening, closing):
    depth = 100_000
    (tmp_path / "deep.json").write_text(opening * depth + "0" + closing * depth)
    (tmp_path / "out.csv").write_bytes(PRECIOUS)
    entry = {"input": "deep.json", "args": [], "exit": 1, "where": "", "message": "JSON is nested too deeply"}
    result = convert_in(tmp_path, "deep.json", [])
    check_failed_cleanly(tmp_path, entry, result.exit_code, result.stdout, result.stderr)


def test_json_nested_100000_deep_on_stdin_of_the_real_program(tmp_path):
    (tmp_path / "out.csv").write_bytes(PRECIOUS)
    completed = subprocess.run([str(CONSOLE_SCRIPT), "convert", "-o", "out.csv"], input=b"[" * 100_000,
                               capture_output=True, cwd=tmp_path, timeout=60, check=False)
    assert completed.returncode == 1
    assert completed.stderr == b"spline-cli: error: <stdin>: JSON is nested too deeply\n"
    assert (tmp_path / "out.csv").read_bytes() == PRECIOUS
    assert os.listdir(tmp_path) == ["out.csv"]
