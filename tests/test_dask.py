"""The Dask recipe (docs/dask_recipe.py, README "Beyond one machine: Dask"):
on a LocalCluster of two workers, its outputs are the command line's, byte
for byte: over files, and over partitions of a table of curves however the
partitions fall.  Skipped where dask.distributed is not installed (the
optional extra ``spline-cli[dask]``).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import distributed  # in the test extra: a missing dask fails here, it is not skipped
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "samples"


def load_recipe():
    spec = importlib.util.spec_from_file_location("dask_recipe", ROOT / "docs" / "dask_recipe.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


recipe = load_recipe()


@pytest.fixture(scope="module")
def client():
    # Two workers of one thread each, in this process: the recipe's tasks, scheduling and
    # pickling of arguments and results are those of a real cluster, without its start-up.
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                       dashboard_address=None)
    with distributed.Client(cluster) as connected:
        yield connected
    cluster.close()


def cli(*arguments: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "spline_cli", *arguments], cwd=cwd, capture_output=True,
                          env=env, timeout=300)


def walk_files(folder: Path, count: int) -> list[Path]:
    """Small random walks in the formats a batch meets: CSV, whitespace tables, JSON."""
    rng = np.random.default_rng(13)
    folder.mkdir()
    paths = []
    for index in range(count):
        points = np.cumsum(rng.standard_normal((int(rng.integers(4, 30)), 2)), axis=0)
        if index % 3 == 0:
            path = folder / f"walk{index}.csv"
            path.write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in points.tolist()))
        elif index % 3 == 1:
            path = folder / f"walk{index}.txt"
            path.write_text("".join(f"{x!r} {y!r}\n" for x, y in points.tolist()))
        else:
            path = folder / f"walk{index}.json"
            path.write_text(str(points.tolist()))
        paths.append(path)
    return paths


@pytest.mark.parametrize("fmt", ["csv", "svg", "json"])
def test_files_on_the_cluster_are_the_batch_outputs(client, tmp_path: Path, fmt: str) -> None:
    paths = walk_files(tmp_path / "data", 12)
    sources = [str(path) for path in paths] + [str(SAMPLES / "tensions.json"), str(SAMPLES / "star.csv")]
    failures = recipe.convert_files(client, sources, str(tmp_path / "dask"), fmt, type="catmull-rom")
    assert failures == []
    done = cli("convert", "--out-dir", str(tmp_path / "cli"), "--to", fmt, "--type", "catmull-rom", *sources,
               cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    names = sorted(os.listdir(tmp_path / "cli"))
    assert sorted(os.listdir(tmp_path / "dask")) == names and len(names) == len(sources)
    for name in names:
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_a_bad_file_is_reported_as_the_command_line_reports_it(client, tmp_path: Path) -> None:
    good = tmp_path / "good.csv"
    good.write_text("x,y\n0,0\n1,2\n2,0\n")
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n0,0\n1,oops\n2,0\n")
    failures = recipe.convert_files(client, [str(bad), str(good)], str(tmp_path / "out"), "csv")
    done = cli("convert", str(bad), "-o", str(tmp_path / "bad-cli.csv"), cwd=tmp_path)
    assert done.returncode == 1
    assert failures == [(str(bad), done.stderr.decode().strip().removeprefix("spline-cli: error: "))]
    assert sorted(os.listdir(tmp_path / "out")) == ["good.csv"]  # the bad one left nothing


def table_file(path: Path, curves: int, with_ids: bool) -> Path:
    """A table of many curves of 3 to 40 points, one after another (a curve column, or blank lines)."""
    rng = np.random.default_rng(curves)
    lines = ["curve,x,y"] if with_ids else []
    for index in range(curves):
        points = np.cumsum(rng.standard_normal((int(rng.integers(3, 40)), 2)), axis=0)
        if with_ids:
            lines += [f"track-{index},{x!r},{y!r}" for x, y in points.tolist()]
        else:
            lines += [f"{x!r} {y!r}" for x, y in points.tolist()] + [""]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def tables(tmp_path_factory) -> dict:
    """(table, the command line's output) for each format and table kind: one CLI run each."""
    folder = tmp_path_factory.mktemp("tables")
    made = {}
    for with_ids in (True, False):
        source = table_file(folder / f"table-{with_ids}.csv", 23, with_ids)
        for fmt in ("csv", "json"):
            done = cli("convert", str(source), "--to", fmt, "--type", "bspline", "-n", "5", cwd=folder)
            assert done.returncode == 0, done.stderr
            made[fmt, with_ids] = source, done.stdout
    return made


@pytest.mark.parametrize("fmt", ["csv", "json"])
@pytest.mark.parametrize("partition_curves", [1, 2, 7, 1000])
@pytest.mark.parametrize("with_ids", [True, False])
def test_partitions_of_a_table_join_into_the_command_lines_output(client, tables, fmt: str,
                                                                  partition_curves: int, with_ids: bool) -> None:
    import spline_cli

    source, expected = tables[fmt, with_ids]
    curves = spline_cli.read(str(source))
    text = b"".join(recipe.convert_table(client, curves, fmt, partition_curves, type="bspline", samples=5))
    assert text == expected


def test_curves_with_their_own_options_keep_them_across_partitions(client, tmp_path: Path) -> None:
    """A JSON document's curves carry type, tension, ends: the partitions build each as convert does."""
    target = tmp_path / "tensions.json"
    recipe.write_table(client, str(SAMPLES / "tensions.json"), str(target), partition_curves=2)
    expected = cli("convert", str(SAMPLES / "tensions.json"), "--to", "json", cwd=tmp_path)
    assert target.read_bytes() == expected.stdout
    assert [name for name in os.listdir(tmp_path) if name.endswith(".tmp")] == []


def test_partitions_hold_whole_curves_and_never_a_lone_one() -> None:
    for count in range(1, 12):
        for size in range(1, 6):
            runs = recipe.partitions(list(range(count)), size)
            assert [item for run in runs for item in run] == list(range(count))
            assert all(len(run) >= 2 for run in runs) or count == 1


def test_output_names_are_those_of_out_dir() -> None:
    assert recipe.output_path("data/AFG.geo.json", "out", "svg") == os.path.join("out", "AFG.svg")
    assert recipe.output_path("data/pts.v2.csv", "out", "csv") == os.path.join("out", "pts.v2.csv")
    assert recipe.output_path("data/noext", "out", "json") == os.path.join("out", "noext.json")
