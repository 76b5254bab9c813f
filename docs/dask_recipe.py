"""spline-cli on Dask (``dask.distributed``): the conversion mapped over files,
or over partitions of a large table of curves, byte for byte as the command
line writes them (README, "Beyond one machine: Dask").

Only the public API is used (``import spline_cli``): ``read``, then
``ControlPoints.build``, then ``write``, which is what ``spline-cli convert``
does.  Every function takes a ``distributed.Client``; a LocalCluster and a
scheduler at ``tcp://scheduler:8786`` are driven the same way::

    from distributed import Client
    import dask_recipe

    with Client("tcp://scheduler:8786") as client:           # or Client(LocalCluster(...))
        failures = dask_recipe.convert_files(client, paths, "out/", "svg", type="bspline")

A worker imports spline_cli itself (install it where the workers run) and
this module (on its path, or sent with ``client.upload_file``).

Partitions of a table are whole curves: a curve's samples never depend on a
partition seam, whatever its type, since each curve is built from all of
its points, by one task.  (Cutting one long curve would need the points each
segment's window reaches, one before and two after for cardinal, Catmull-Rom
and B-spline, and the whole curve for natural and polynomial; partitioning
by curve id needs no such rule.)  The tasks' texts are joined in table order:
the CSV header once, the JSON list of curves spliced.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import spline_cli

#: The one two-part extension an output name drops whole, as ``--out-dir`` does (``AFG.geo.json`` -> ``AFG``).
COMPOUND_EXTENSION = ".geo.json"
#: What a JSON output holds around its curves (the writer's own framing; checked when splicing).
JSON_HEAD, JSON_TAIL = b'{"curves":[\n', b"\n]}\n"


def output_path(source: str, out_dir: str, fmt: str) -> str:
    """``out_dir/<stem>.<fmt>``, the name ``convert --out-dir`` gives ``source``'s output."""
    name = os.path.basename(source)
    if name.lower().endswith(COMPOUND_EXTENSION) and len(name) > len(COMPOUND_EXTENSION):
        stem = name[: -len(COMPOUND_EXTENSION)]
    else:
        stem = os.path.splitext(name)[0]
    return os.path.join(out_dir, f"{stem}.{fmt}")


def convert_file(source: str, target: str, fmt: str | None = None, **options: Any) -> str | None:
    """One input file into one output file, as ``spline-cli convert SOURCE -o
    TARGET`` with the same options (``type=``, ``ends=``, ``samples=``, ...:
    ControlPoints.build's); written atomically.  Returns None, or the error
    line for bad data (the other files go on, as in a batch)."""
    try:
        splines = [curve.build(**options) for curve in spline_cli.read(source)]
        spline_cli.write(target, splines, fmt)
    except spline_cli.DataError as error:
        return str(error)
    return None


def convert_files(client: Any, sources: Sequence[str], out_dir: str, fmt: str = "csv",
                  **options: Any) -> list[tuple[str, str]]:
    """Every input into ``out_dir`` (made if missing; on storage that every
    worker sees), one task per file, as ``spline-cli convert --out-dir
    OUT_DIR --to FMT SOURCES...``.  Returns (source, error line) for each
    file that failed, in input order."""
    os.makedirs(out_dir, exist_ok=True)
    targets = [output_path(source, out_dir, fmt) for source in sources]
    if len(set(targets)) != len(targets):
        raise ValueError("two inputs would be written to the same output name")
    futures = client.map(convert_file, list(sources), targets, fmt=fmt, pure=False, **options)
    errors = client.gather(futures)
    return [(source, error) for source, error in zip(sources, errors, strict=True) if error is not None]


def partitions(curves: Sequence[Any], size: int) -> list[list[Any]]:
    """The curves cut into runs of ``size`` curves (at least 2, so that a
    CSV part keeps its ``curve`` column), the last run taking a single
    leftover curve."""
    size = max(2, size)
    runs = [list(curves[start : start + size]) for start in range(0, len(curves), size)]
    if len(runs) > 1 and len(runs[-1]) == 1:
        leftover = runs.pop()
        runs[-1] += leftover
    return runs


def convert_part(curves: list[Any], fmt: str, ids: list[Any], **options: Any) -> bytes:
    """One partition's curves built and written into bytes (a whole CSV or JSON document)."""
    import io

    stream = io.BytesIO()
    spline_cli.write(stream, [curve.build(**options) for curve in curves], fmt, ids=ids)
    return stream.getvalue()


def convert_table(client: Any, curves: Sequence[Any], fmt: str = "csv", partition_curves: int = 1000,
                  **options: Any) -> Iterator[bytes]:
    """The bytes of ``spline-cli convert TABLE --to FMT`` (csv or json), a
    partition of whole curves per task: ``curves`` are the ControlPoints
    of the table (``spline_cli.read(path)``, or read a partition at a time
    by your own loader).  Yields the output in order, a partition's text at
    a time, each as soon as it and those before it are done."""
    if fmt not in ("csv", "json"):
        raise ValueError("a table is joined from partitions as csv or json (an SVG's view needs every curve)")
    runs = partitions(curves, partition_curves)
    # the ids convert would write: each curve's own, else its position in the whole table
    ids, position = [], 0
    for run in runs:
        ids.append([position + index if curve.id is None else curve.id for index, curve in enumerate(run)])
        position += len(run)
    futures = [client.submit(convert_part, run, fmt, run_ids, pure=False, **options)
               for run, run_ids in zip(runs, ids, strict=True)]
    yield from join_parts((future.result() for future in futures), fmt, len(futures))


def join_parts(parts: Iterable[bytes], fmt: str, count: int) -> Iterator[bytes]:
    """Whole documents (one per partition, in order) as the one document
    convert writes: CSV without the header after the first, JSON with the
    curve lists spliced."""
    for index, part in enumerate(parts):
        first, last = index == 0, index == count - 1
        if fmt == "csv":
            yield part if first else part[part.index(b"\n") + 1 :]
            continue
        if not (part.startswith(JSON_HEAD) and part.endswith(JSON_TAIL)):
            raise ValueError("a JSON part is not framed as spline-cli writes it")
        body = part[len(JSON_HEAD) : -len(JSON_TAIL)]
        yield (JSON_HEAD if first else b",\n") + body + (JSON_TAIL if last else b"")


def write_table(client: Any, source: str, target: str, fmt: str | None = None, partition_curves: int = 1000,
                **options: Any) -> None:
    """``spline-cli convert SOURCE -o TARGET`` for a table of many curves,
    the partitions converted by the cluster, the output written here
    (atomically: a temporary file beside it, renamed when complete)."""
    fmt = fmt or os.path.splitext(target)[1].lstrip(".").lower() or "csv"
    curves = spline_cli.read(source)
    temporary = f"{target}.dask-{os.getpid()}.tmp"
    try:
        with open(temporary, "wb") as stream:
            for text in convert_table(client, curves, fmt, partition_curves, **options):
                stream.write(text)
        os.replace(temporary, target)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
