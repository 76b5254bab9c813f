"""Property-based tests (issue 4), run in-process through click's CliRunner.

1. Whatever the input bytes, for every type, end policy and --knots: exit code 0 or 1,
   no traceback, and a preexisting output file either replaced by a complete,
   valid output (0) or left byte-identical (1), with no temporary file left.
2. For any valid finite point set: S*N+1 rows per curve, every value finite,
   interpolating types pass through their points, closed curves end where
   they start (over x, --knots x: on the repeated point, a period later).

The examples are derandomized so that CI is deterministic.  SPLINE_FUZZ=1
(`make fuzz`) runs many more examples, randomized; SPLINE_FUZZ_EXAMPLES sets
how many.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

from spline_cli.cli.app import cli
from spline_cli.common.names import END_POLICIES, KNOTS, coordinate_names
from spline_cli.common.registry import TYPES as REGISTRY

#: Every type and end policy of the registry: a new type gets every property below.
TYPES = tuple(REGISTRY)
ENDS = tuple(END_POLICIES)
INTERPOLATING = tuple(kind for kind in TYPES if kind != "bspline")
FORMATS = ("csv", "json", "svg")
PRECIOUS = b"an existing output file\nthat a failed run must not touch\n"
CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")

FUZZ = os.environ.get("SPLINE_FUZZ") == "1"
EXAMPLES = int(os.environ.get("SPLINE_FUZZ_EXAMPLES", "5000")) if FUZZ else None
#: examples per property in `make test`; how many ran is printed by pytest -s
EXAMPLES_RUN: dict[str, int] = {}


def bounded(examples: int):
    """Hypothesis settings: few, derandomized examples in CI; many random ones under SPLINE_FUZZ=1."""
    return settings(max_examples=EXAMPLES or examples, deadline=None, derandomize=not FUZZ, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


def count(name: str) -> None:
    EXAMPLES_RUN[name] = EXAMPLES_RUN.get(name, 0) + 1


def segments(curve_type: str, ends: str, n: int, knots: str = "uniform") -> int:
    """docs/reference.md section 3's table (tests/test_curve_properties.py checks the registry against it)."""
    if knots == "x" and ends == "closed":  # periodic over x: the last point is the first one a period later
        return n - 1
    if curve_type in ("cardinal", "catmull-rom", "bspline"):
        return {"open": n - 3, "double": n - 1, "closed": n, "zero": n - 1,
                "clamped": n + 1 if curve_type == "bspline" else n - 1}[ends]
    return n if ends == "closed" else n - 1


# ---------------------------------------------------------------- running the command

WORKDIR = Path(tempfile.mkdtemp(prefix="spline-cli-properties-"))


@pytest.fixture(scope="module", autouse=True)
def _remove_workdir():
    yield
    shutil.rmtree(WORKDIR, ignore_errors=True)


def run(input_name: str, data: bytes, args: list[str], fmt: str):
    """Convert ``data`` (a file called input_name, or stdin for ``-``) to
    out.<fmt> over a preexisting output; returns (exit code, stderr, output bytes)."""
    for leftover in os.listdir(WORKDIR):
        os.unlink(WORKDIR / leftover)
    out = WORKDIR / f"out.{fmt}"
    out.write_bytes(PRECIOUS)
    stdin = None
    if input_name == "-":
        stdin = data
    else:
        (WORKDIR / input_name).write_bytes(data)
        input_name = str(WORKDIR / input_name)
    with warnings.catch_warnings():
        # numpy's overflow / invalid-value warnings would be stray lines on stderr
        warnings.simplefilter("error", RuntimeWarning)
        result = CliRunner().invoke(cli, ["convert", input_name, *args, "-o", str(out)], input=stdin,
                                    catch_exceptions=False, prog_name="spline-cli")
    expected_files = {out.name} | ({Path(input_name).name} if stdin is None else set())
    assert set(os.listdir(WORKDIR)) == expected_files, "temporary or partial files left behind"
    return result.exit_code, result.stderr, out.read_bytes()


def check_outcome(code: int, stderr: str, output: bytes, fmt: str) -> None:
    """Exit 0 with a complete, valid output, or exit 1 with one error line and the old file."""
    assert code in (0, 1), stderr
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr
    if code == 1:
        assert output == PRECIOUS
        errors = [line for line in stderr.splitlines() if not line.startswith("spline-cli: warning: ")]
        assert len(errors) == 1 and errors[0].startswith("spline-cli: error: "), stderr
        return
    assert output != PRECIOUS
    check_valid_output(output, fmt)


def check_valid_output(output: bytes, fmt: str) -> None:
    text = output.decode("utf-8")
    assert text.endswith("\n")
    if fmt == "csv":
        lines = text.splitlines()
        header = lines[0].split(",")
        several = header[0] == "curve"
        names = header[1:] if several else header
        assert names == coordinate_names(len(names)) and len(names) >= 2
        values = [float(field) for line in lines[1:] for field in line.rsplit(",", len(names))[several:]]
        assert len(lines) > 2 and all(math.isfinite(value) for value in values)
    elif fmt == "json":
        document = json.loads(text)  # Infinity or NaN would be refused by the check below
        points = [value for curve in document["curves"] for point in curve["points"] for value in point]
        assert points and all(isinstance(value, float) and math.isfinite(value) for value in points)
    else:
        root = etree.fromstring(output)
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        assert "inf" not in root.get("viewBox") and "null" not in root.get("viewBox")
        polylines = root.iter("{http://www.w3.org/2000/svg}polyline")
        for polyline in polylines:
            numbers = [float(value) for pair in polyline.get("points").split() for value in pair.split(",")]
            assert all(math.isfinite(value) for value in numbers)


options = st.tuples(st.sampled_from(TYPES), st.sampled_from(ENDS), st.sampled_from(FORMATS),
                    st.sampled_from(["3", "1"]), st.sampled_from(KNOTS))


def arguments(choice) -> tuple[list[str], str]:
    curve_type, ends, fmt, samples, knots = choice
    return ["-t", curve_type, "-e", ends, "--knots", knots, "-n", samples, "--to", fmt, "-q"], fmt


# ---------------------------------------------------------------- 1. any input: 0 or 1, never a crash

input_names = st.sampled_from(["-", "in.csv", "in.json", "in.txt"])


@bounded(250)
@given(data=st.binary(max_size=200), name=input_names, choice=options)
def test_any_bytes_exit_0_or_1_and_never_corrupt_the_output(data, name, choice):
    count("any bytes")
    args, fmt = arguments(choice)
    check_outcome(*run(name, data, args, fmt), fmt)


#: Fields that are numbers, almost numbers, or hostile.
FIELDS = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=64).map(repr),
    st.integers(-10**6, 10**6).map(str),
    st.sampled_from(["+1.5", ".5", "1E3", "-0", "1e400", "-1e309", "nan", "inf", "-Infinity", "1_000", "0x10",
                     "abc", "", " ", "1,5", "1.5.5", "\u0663", '"1"', "#", "1e-400", "5e-324", "1.7976931348623157e308",
                     "x", "y", "dx", "curve", "id", "a\u00e9"]),
)
SEPARATORS = st.sampled_from([",", ";", "\t", " ", "  ", ", "])
LINE_ENDS = st.sampled_from(["\n", "\r\n"])


@st.composite
def near_valid_csv(draw) -> bytes:
    separator = draw(SEPARATORS)
    end = draw(LINE_ENDS)
    width = draw(st.integers(1, 5))
    lines = []
    if draw(st.booleans()):
        names = ["x", "y", "z", "dx", "dy", "dz", "curve", "id", "w"]
        lines.append(separator.join(draw(st.lists(st.sampled_from(names), min_size=1, max_size=6))))
    for _ in range(draw(st.integers(0, 12))):
        kind = draw(st.integers(0, 9))
        if kind == 0:
            lines.append("")  # a curve break
        elif kind == 1:
            lines.append("# comment")
        else:
            row_width = width if kind > 3 else draw(st.integers(0, 6))
            row = separator.join(draw(st.lists(FIELDS, min_size=row_width, max_size=row_width)))
            lines.append(row + (" # note" if kind == 9 else ""))
    text = end.join(lines) + (end if draw(st.booleans()) else "")
    data = text.encode()
    if draw(st.booleans()):
        data = b"\xef\xbb\xbf" + data
    return data


@bounded(250)
@given(data=near_valid_csv(), name=st.sampled_from(["-", "in.csv"]), choice=options)
def test_near_valid_csv_exit_0_or_1_and_never_corrupt_the_output(data, name, choice):
    count("near-valid CSV")
    args, fmt = arguments(choice)
    check_outcome(*run(name, data, args, fmt), fmt)


JSON_NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
                         st.sampled_from([1e308, -1e308, 5e-324, 0.0, -0.0]))
JSON_ANY = st.recursive(
    st.one_of(st.none(), st.booleans(), JSON_NUMBERS, st.text(max_size=5)),
    lambda children: st.one_of(st.lists(children, max_size=4),
                               st.dictionaries(st.text(max_size=4), children, max_size=3)),
    max_leaves=12,
)


@st.composite
def near_valid_json(draw) -> bytes:
    dims = draw(st.integers(1, 4))
    point = st.one_of(st.lists(JSON_NUMBERS, min_size=dims, max_size=dims), JSON_ANY)
    points = st.one_of(st.lists(point, max_size=7), JSON_ANY)
    curve = st.fixed_dictionaries(
        {"points": points},
        optional={"tangents": points, "id": st.one_of(st.text(max_size=6), JSON_NUMBERS, JSON_ANY),
                  "type": st.sampled_from([*TYPES, "spiral", 3]), "ends": st.sampled_from([*ENDS, None]),
                  "knots": st.sampled_from([*KNOTS, "chordal", 1]),
                  "tension": JSON_NUMBERS, "alpha": JSON_NUMBERS, "samples": st.one_of(st.integers(-2, 6), JSON_ANY),
                  "extra": JSON_ANY})
    document = draw(st.one_of(points, curve, st.fixed_dictionaries({"curves": st.one_of(st.lists(curve, max_size=3),
                                                                                          JSON_ANY)}), JSON_ANY))
    text = json.dumps(document, allow_nan=True, ensure_ascii=draw(st.booleans()))
    if draw(st.integers(0, 9)) == 0 and text:  # cut it short: invalid JSON
        text = text[: draw(st.integers(0, len(text) - 1))]
    return text.encode("utf-8", "surrogatepass")


@bounded(250)
@given(data=near_valid_json(), name=st.sampled_from(["-", "in.json"]), choice=options)
def test_near_valid_json_exit_0_or_1_and_never_corrupt_the_output(data, name, choice):
    count("near-valid JSON")
    args, fmt = arguments(choice)
    check_outcome(*run(name, data, args, fmt), fmt)


def test_a_few_random_inputs_through_the_real_program(tmp_path):
    """The same property through the console script (signals, real stdio)."""
    rng = np.random.default_rng(4)
    for index in range(6):
        data = bytes(rng.integers(0, 256, size=int(rng.integers(0, 120)), dtype=np.uint8))
        if index % 2:
            data = b"0 0\n1 1\n2 " + data
        curve_type = TYPES[index]
        ends = REGISTRY[curve_type].ends[index % len(REGISTRY[curve_type].ends)]
        (tmp_path / "out.csv").write_bytes(PRECIOUS)
        completed = subprocess.run([str(CONSOLE_SCRIPT), "convert", "-t", curve_type, "-e", ends, "-o", "out.csv"],
                                   input=data, capture_output=True, cwd=tmp_path, timeout=60, check=False)
        check_outcome(completed.returncode, completed.stderr.decode("utf-8", "replace"),
                      (tmp_path / "out.csv").read_bytes(), "csv")
        assert os.listdir(tmp_path) == ["out.csv"]


# ---------------------------------------------------------------- 2. valid finite points: the SPEC's shape

#: a small pool makes coincident consecutive points likely (catmull-rom alpha > 0)
COORDINATES = st.one_of(st.sampled_from([0.0, 1.0, -2.5, 3.0]),
                        st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False),
                        st.floats(-1e-6, 1e-6, allow_nan=False, allow_infinity=False))


@st.composite
def valid_curves(draw):
    curve_type = draw(st.sampled_from(TYPES))
    knots = draw(st.sampled_from(REGISTRY[curve_type].knots))
    ends = draw(st.sampled_from(REGISTRY[curve_type].ends_with(knots)))
    dims = draw(st.integers(2, 3))
    minimum = REGISTRY[curve_type].minimum_points(ends, knots)
    point = st.lists(COORDINATES, min_size=dims, max_size=dims)
    curves = draw(st.lists(st.lists(point, min_size=minimum, max_size=9), min_size=1, max_size=3))
    if curve_type == "monotone" or knots == "x":  # a function of x: x strictly increasing, the rest as drawn
        steps = draw(st.sampled_from([1.0, 0.001, 1e5]))
        curves = [[[index * steps, *rest] for index, (_, *rest) in enumerate(points)] for points in curves]
        if ends == "closed":  # one period: the last point repeats the first y
            curves = [[*points[:-1], [points[-1][0], *points[0][1:]]] for points in curves]
    tangents = [draw(st.lists(point, min_size=len(points), max_size=len(points))) for points in curves]
    if knots == "x":  # a tangent is a slope dy/dx: dx != 0, and not subnormal (dy / 2e-311 overflows)
        tangents = [[[dx if abs(dx) >= 1e-200 else 1.0, *rest] for dx, *rest in given] for given in tangents]
    alpha = draw(st.sampled_from([0.0, 0.5, 1.0]))
    return curve_type, ends, alpha, knots, dims, curves, tangents


@bounded(300)
@given(case=valid_curves(), samples=st.integers(1, 6))
def test_valid_points_give_s_times_n_plus_1_finite_rows_through_the_points(case, samples):
    count("valid points")
    curve_type, ends, alpha, knots, dims, curves, tangents = case
    names = ["x", "y", "z"][:dims]
    header = ",".join(["curve", *names, *("d" + name for name in names)])
    rows = [header] + [",".join([f"c{index}", *map(repr, point), *map(repr, tangent)])
                       for index, (points, given_tangents) in enumerate(zip(curves, tangents, strict=True))
                       for point, tangent in zip(points, given_tangents, strict=True)]
    args = ["-t", curve_type, "-e", ends, "--alpha", str(alpha), "--knots", knots, "-n", str(samples), "--to", "json",
            "-q"]
    code, stderr, output = run("in.csv", ("\n".join(rows) + "\n").encode(), args, "json")
    assert (code, stderr) == (0, ""), stderr
    document = json.loads(output)
    assert [curve["id"] for curve in document["curves"]] == [f"c{index}" for index in range(len(curves))]
    for curve, points in zip(document["curves"], curves, strict=True):
        sampled = np.array(curve["points"], dtype=float)
        n = len(points)
        assert sampled.shape == (segments(curve_type, ends, n, knots) * samples + 1, dims)
        assert np.isfinite(sampled).all()
        if ends == "closed" and knots == "uniform":
            assert sampled[-1].tolist() == sampled[0].tolist()
        if curve_type in INTERPOLATING:
            through = np.array(points, dtype=float)
            if ends == "open" and curve_type in ("cardinal", "catmull-rom"):
                through = through[1:-1]
            elif ends == "closed" and knots == "uniform":
                through = np.concatenate([through, through[:1]])
            np.testing.assert_array_equal(sampled[::samples], through + 0.0)


def test_print_examples_run(capsys):
    """Not a check: shows how many examples each property ran (pytest -s)."""
    with capsys.disabled():
        if EXAMPLES_RUN:
            print("\nhypothesis examples run:", ", ".join(f"{name}: {n}" for name, n in EXAMPLES_RUN.items()))
