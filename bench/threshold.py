"""Where a pool of formatting workers starts to pay (pipeline.parallel.PARALLEL_SAMPLES).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/threshold.py [--runs 5] [--jobs 2]

Formats the CSV text of cardinal curves through random walks of growing
length, as convert writes them: here (``-j 1``) and in a pool of --jobs
forked workers that make and format the blocks (the pool started and
stopped inside the timing), interleaved, and prints the median wall
times and their ratio. The threshold is the size from which the pool is
no slower. Wall times need a free core: on a loaded machine the pool
gains nothing at any size.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from functools import partial

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from spline_cli.curves.plan import plan  # noqa: E402
from spline_cli.curves.settings import resolve  # noqa: E402
from spline_cli.model.control import ControlCurve  # noqa: E402
from spline_cli.pipeline.parallel import parallel_texts  # noqa: E402
from spline_cli.sampling.uniform import indexed_blocks  # noqa: E402
from spline_cli.writers.csv import format_columns  # noqa: E402
from spline_cli.writers.sampled import serial_texts  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    arguments = parser.parse_args()
    pool = parallel_texts(arguments.jobs, threshold=0)
    format_block = partial(format_columns, columns=("x", "y"), precision=None)
    print(f"load {os.getloadavg()[0]:.2f}; medians of {arguments.runs} interleaved runs; {arguments.jobs} workers")
    print("| samples | here ms | pool ms | pool / here |")
    print("|---:|---:|---:|---:|")
    for samples in (1 << 14, 1 << 16, 1 << 17, 1 << 18, 1 << 19, 1 << 20, 1 << 21):
        points = np.cumsum(np.random.default_rng(samples).standard_normal((samples // 16 + 1, 2)), axis=0)
        curve = ControlCurve(points)
        spec, _ = resolve(curve, {"type": "cardinal", "ends": "clamped", "tension": 0.0, "alpha": 0.5,
                                  "samples": 16}, frozenset())
        indexed = indexed_blocks(plan(curve, spec), 16)
        blocks = (indexed[1](index) for index in range(indexed[0]))
        times: dict[str, list[float]] = {"here": [], "pool": []}
        for run in range(arguments.runs):
            for name in ("here", "pool") if run % 2 == 0 else ("pool", "here"):
                texts = serial_texts if name == "here" else pool
                started = time.perf_counter()
                blocks = (indexed[1](index) for index in range(indexed[0]))
                total = sum(len(text) for text in texts(format_block, blocks, samples, indexed))
                times[name].append(time.perf_counter() - started)
        here, there = statistics.median(times["here"]), statistics.median(times["pool"])
        print(f"| {samples:,} | {here * 1e3:.0f} | {there * 1e3:.0f} | {there / here:.2f} |  ({total:,} bytes)",
              flush=True)


if __name__ == "__main__":
    main()
