"""Golden files: every case of samples/cases.txt, converted again in memory,
gives tests/golden/<case>.csv and tests/golden/<case>.svg byte for byte.

Adding a case is adding its input to samples/ and a line to samples/cases.txt,
then `make golden`: no test code.  The manifest is read by samples/run_cases.py,
the same code that writes the golden files.
"""

from __future__ import annotations

import csv
import difflib
import importlib.util
import io
import os
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from lxml import etree

from spline_cli.cli.app import cli

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "samples"
GOLDEN = ROOT / "tests" / "golden"
SVG = "{http://www.w3.org/2000/svg}"
DIFF_LINES = 40
#: Files in samples/ that are inputs (the manifest itself is not one).
INPUT_SUFFIXES = (".csv", ".json", ".txt", ".svg", ".geojson")
MINIMUM_INPUTS = 12


def _load_run_cases():
    spec = importlib.util.spec_from_file_location("run_cases", SAMPLES / "run_cases.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


run_cases = _load_run_cases()
CASES = run_cases.read_manifest()
OUTPUTS = [pytest.param(case, fmt, id=f"{case.name}.{fmt}") for case in CASES for fmt in case.formats]
#: Cases drawn both as CSV and as polylines: the drawing carries the CSV's numbers.
POLYLINE_CASES = [case for case in CASES if {"csv", "svg"} <= set(case.formats) and "path" not in case.options]


def convert(case, fmt: str) -> bytes:
    """The case's output in ``fmt``, from the real command, in memory (run
    from the repository's root, as samples/run_cases.py runs it)."""
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        result = CliRunner().invoke(cli, case.arguments(fmt, "-"))
    finally:
        os.chdir(here)
    if result.exit_code != 0:
        pytest.fail(
            f"{case.command(fmt)} exited with {result.exit_code}:\n{result.stderr}{result.exception or ''}",
            pytrace=False,
        )
    return result.stdout_bytes


def golden_path(case, fmt: str) -> Path:
    return GOLDEN / f"{case.name}.{fmt}"


def _diff(expected: bytes, actual: bytes, name: str) -> str:
    lines = list(
        difflib.unified_diff(
            expected.decode("utf-8", "replace").splitlines(keepends=True),
            actual.decode("utf-8", "replace").splitlines(keepends=True),
            fromfile=f"tests/golden/{name}",
            tofile="output now",
        )
    )
    if not lines:
        return "(the texts differ only in line endings or encoding)\n"
    shown = "".join(line if line.endswith("\n") else line + "\n" for line in lines[:DIFF_LINES])
    if len(lines) > DIFF_LINES:
        shown += f"... {len(lines) - DIFF_LINES} more diff lines\n"
    return shown


@pytest.mark.parametrize("case, fmt", OUTPUTS)
def test_output_matches_golden_file(case, fmt):
    path = golden_path(case, fmt)
    actual = convert(case, fmt)
    if not path.exists():
        pytest.fail(f"{path.relative_to(ROOT)} is missing: run `make golden` and review it", pytrace=False)
    expected = path.read_bytes()
    if actual != expected:
        pytest.fail(
            f"{path.relative_to(ROOT)} differs from the output of\n  {case.command(fmt)}\n"
            f"{_diff(expected, actual, path.name)}"
            "If the change is intended: `make golden`, then review `git diff tests/golden`.",
            pytrace=False,
        )


def _csv_curves(case) -> dict[str, list[str]]:
    """The golden CSV's samples as "x,y" texts per curve, in order."""
    rows = list(csv.reader(io.StringIO(golden_path(case, "csv").read_text(encoding="utf-8"))))
    header, body = rows[0], rows[1:]
    curves: dict[str, list[str]] = {}
    if header[0] == "curve":
        for row in body:
            curves.setdefault(row[0], []).append(f"{row[1]},{row[2]}")
    else:
        curves["0"] = [f"{row[0]},{row[1]}" for row in body]
    return curves


@pytest.mark.parametrize("case", POLYLINE_CASES, ids=[case.name for case in POLYLINE_CASES])
def test_golden_svg_is_well_formed_with_one_polyline_per_curve(case):
    root = etree.fromstring(golden_path(case, "svg").read_bytes())
    assert root.tag == SVG + "svg" and root.get("version") == "1.1"
    view = [float(number) for number in root.get("viewBox").split()]
    assert len(view) == 4 and view[2] > 0 and view[3] > 0
    polylines = root.findall(f".//{SVG}polyline[@class='curve']")
    curves = _csv_curves(case)
    assert len(polylines) == len(curves)
    # The drawing carries the curve's own numbers: the CSV's x, y exactly.
    for polyline, samples in zip(polylines, curves.values(), strict=True):
        assert polyline.get("points").split() == samples


def _sample_inputs() -> set[Path]:
    return {
        path.resolve()
        for path in SAMPLES.iterdir()
        if path.suffix in INPUT_SUFFIXES and path != run_cases.MANIFEST
    }


def test_every_sample_input_is_used_by_a_case():
    unused = _sample_inputs() - {case.input for case in CASES}
    assert not unused, f"add a line to samples/cases.txt for {sorted(path.name for path in unused)}"


def test_the_cases_cover_at_least_twelve_inputs():
    assert len({case.input for case in CASES}) >= MINIMUM_INPUTS


def test_every_golden_file_belongs_to_a_case():
    expected = {golden_path(case, fmt).name for case in CASES for fmt in case.formats}
    stray = sorted(path.name for path in GOLDEN.iterdir() if path.name not in expected)
    assert not stray, f"no case in samples/cases.txt writes {stray}: delete them or add the cases"
