"""The same bytes on every CPU (issue 12, item 3).

Only correctly rounded operations (+ - x / sqrt, in a fixed order) may reach
an output digit: no BLAS product (whose kernel and summation order depend on
the CPU OpenBLAS detects), no np.power, exp or hypot (whose SIMD paths, such
as numpy's AVX-512 ones, are not correctly rounded).  This runs every golden
case, and a set of heavier cases on a 3,000-point random walk through every
analysis path (--fields, --spacing, --tolerance, the overlays, info, a
catmull-rom alpha outside the three exact ones), once per CPU personality
that the libraries can be told to take at start-up:

- OpenBLAS kernels for other CPUs (OPENBLAS_CORETYPE), and
- numpy with its AVX-512 (and AVX2) dispatch turned off
  (NPY_DISABLE_CPU_FEATURES; only features this CPU has can be turned off).

Each personality runs in its own process and must give the golden bytes and
the bytes of the first (unchanged) process for the heavier cases.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent

#: The heavier cases: (name, arguments); the input is the random walk.
HEAVY_CASES = [
    ("spacing", ["convert", "{walk}", "--spacing", "0.5"]),
    ("tolerance", ["convert", "{walk}", "--tolerance", "0.001"]),
    ("fields", ["convert", "{walk}", "-n", "4", "--fields",
                "segment,u,t,x,y,dx,dy,ddx,ddy,speed,curvature,s"]),
    ("fields-bspline", ["convert", "{walk}", "-t", "bspline", "-n", "3", "--fields", "x,y,speed,curvature,s"]),
    ("overlays", ["convert", "{walk}", "-n", "4", "--to", "svg", "--show", "points,control,tangents,joints,curvature"]),
    ("path", ["convert", "{walk}", "--to", "svg", "--svg-style", "path"]),
    ("json", ["convert", "{walk}", "-n", "3", "--to", "json", "--precision", "5"]),
    ("alpha", ["convert", "{walk}", "-t", "catmull-rom", "--alpha", "0.3", "-n", "4"]),
    ("natural", ["convert", "{walk}", "-t", "natural", "-n", "4", "--fields", "x,y,curvature"]),
    ("info", ["info", "{walk}", "--json"]),
    ("info-text", ["info", "{walk}", "-t", "bspline"]),
]

SCRIPT = r"""
import importlib.util, os, sys
from pathlib import Path
from click.testing import CliRunner
from spline_cli.cli.app import cli
spec = importlib.util.spec_from_file_location("run_cases", "samples/run_cases.py")
run_cases = importlib.util.module_from_spec(spec)
sys.modules["run_cases"] = run_cases
spec.loader.exec_module(run_cases)
out = Path(sys.argv[1])
walk = sys.argv[2]
compared = 0
for case in run_cases.read_manifest():
    for fmt in case.formats:
        result = CliRunner().invoke(cli, case.arguments(fmt, "-"))
        if result.exit_code != 0 or result.stdout_bytes != (Path("tests/golden") / f"{case.name}.{fmt}").read_bytes():
            print("DIFFERS", case.name, fmt)
        compared += 1
for line in sys.stdin.read().splitlines():
    name, *arguments = line.split("\t")
    result = CliRunner().invoke(cli, [word.replace("{walk}", walk) for word in arguments] + ["-o", str(out / name)]
                                if arguments[0] == "convert" else [word.replace("{walk}", walk) for word in arguments])
    if result.exit_code != 0:
        print("FAILED", name, result.exit_code, result.stderr)
    if arguments[0] == "info":
        (out / name).write_bytes(result.stdout_bytes)
print("compared", compared)
"""


def _cpu_features() -> set[str]:
    from numpy._core._multiarray_umath import __cpu_features__

    return {name for name, present in __cpu_features__.items() if present}


def _personalities() -> list[tuple[str, dict[str, str]]]:
    present = _cpu_features()
    avx512 = [name for name in ("AVX512_SKX", "AVX512_CLX", "AVX512_CNL", "AVX512_ICL", "AVX512_SPR", "X86_V4")
              if name in present]
    avx2 = [name for name in ("X86_V3", "AVX2", "FMA3") if name in present]
    found = [
        ("openblas-prescott", {"OPENBLAS_CORETYPE": "Prescott"}),
        ("openblas-sandybridge", {"OPENBLAS_CORETYPE": "Sandybridge"}),
        ("openblas-haswell", {"OPENBLAS_CORETYPE": "Haswell"}),
    ]
    if avx512:
        found.append(("numpy-no-avx512", {"NPY_DISABLE_CPU_FEATURES": " ".join(avx512)}))
    if avx2:
        found.append(("numpy-no-avx2", {"NPY_DISABLE_CPU_FEATURES": " ".join(avx512 + avx2)}))
    return found


@pytest.fixture(scope="module")
def walk(tmp_path_factory) -> Path:
    rng = np.random.default_rng(3000)
    points = np.cumsum(rng.normal(size=(3000, 2)), axis=0)
    path = tmp_path_factory.mktemp("walk") / "walk.csv"
    with path.open("w") as stream:
        stream.write("x,y\n")
        stream.writelines(f"{x!r},{y!r}\n" for x, y in points.tolist())
    return path


def _run(out: Path, walk: Path, extra_env: dict[str, str]) -> list[str]:
    out.mkdir()
    env = {key: value for key, value in os.environ.items()
           if key not in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")}
    env.update({"OPENBLAS_NUM_THREADS": "1", **extra_env})
    cases = "\n".join("\t".join([name, *arguments]) for name, arguments in HEAVY_CASES)
    completed = subprocess.run([sys.executable, "-c", SCRIPT, str(out), str(walk)], cwd=ROOT, env=env, input=cases,
                               capture_output=True, text=True, timeout=600, check=False)
    assert completed.returncode == 0, completed.stderr
    lines = completed.stdout.splitlines()
    assert int(lines[-1].split()[1]) >= 79, lines[-1]  # every golden output was compared
    return lines[:-1]


@pytest.fixture(scope="module")
def reference(tmp_path_factory, walk) -> Path:
    out = tmp_path_factory.mktemp("cpu") / "reference"
    assert _run(out, walk, {}) == []
    return out


@pytest.mark.parametrize(("name", "extra_env"), _personalities(), ids=[name for name, _ in _personalities()])
def test_every_output_is_byte_identical_under_another_cpu_personality(name, extra_env, tmp_path, walk, reference):
    out = tmp_path / name
    assert _run(out, walk, extra_env) == []
    differing = [case for case, _ in HEAVY_CASES if (out / case).read_bytes() != (reference / case).read_bytes()]
    assert differing == []


def test_the_heavy_cases_are_not_empty(reference):
    """Each heavier case wrote a real output (a failing command writes none)."""
    sizes = {case: (reference / case).stat().st_size for case, _ in HEAVY_CASES}
    assert min(sizes.values()) > 200, sizes
