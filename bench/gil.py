"""Which steps of a conversion release the GIL (issue 13): threads or processes?

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/gil.py [--rows 65536] [--runs 7]

Each step works on one block of a 2-D random walk as the writers see it
(--rows samples of x, y). For every step it prints

- ``one call``: its wall time;
- ``longest stall``: the longest time within that call during which a
  second thread, looping in Python, could not run, and ``GIL held``, that
  over the call's time: ~100 % means the step holds the GIL throughout (a
  thread pool cannot run two of them at once), a few % that it releases
  it (threads would use both cores);
- ``that thread ran``: the loop iterations the second thread made within
  the call, over what it makes alone in that time (~0 % held, up to
  ~100 % with a free core; it falls with the machine's load).

Medians of --runs calls; one call on a large block (default 1M rows), so
that the operating system's scheduling on a shared machine matters little.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import threading
import time
from collections.abc import Callable

import numpy as np
import orjson

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from spline_cli.curves.plan import plan  # noqa: E402
from spline_cli.curves.settings import resolve  # noqa: E402
from spline_cli.model.control import ControlCurve  # noqa: E402
from spline_cli.writers.numbers import format_rows  # noqa: E402


def spin_rate() -> float:
    """Iterations per wall second of the spinner's loop alone."""
    count, begun = 0, time.perf_counter()
    while time.perf_counter() - begun < 0.2:
        count += 1
        time.perf_counter()
    return count / (time.perf_counter() - begun)


def during_one_call(step: Callable[[], object], rate: float) -> tuple[float, float, float]:
    """(the call's wall time, the longest time within it that a second
    thread spinning in Python could not run, the share of the call's time
    that thread ran): a step that holds the GIL stops the spinner for
    (nearly) the whole call, one that releases it barely at all."""
    stop = threading.Event()
    ticks: list[float] = []

    def spin() -> None:
        while not stop.is_set():
            ticks.append(time.perf_counter())

    spinner = threading.Thread(target=spin)
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)  # the spinner gives the GIL back within 0.1 ms
    spinner.start()
    time.sleep(0.02)
    begun = time.perf_counter()
    step()
    ended = time.perf_counter()
    stop.set()
    spinner.join()
    sys.setswitchinterval(interval)
    inside = [begun] + [tick for tick in ticks if begun < tick < ended] + [ended]
    longest = float(np.diff(inside).max())
    share = (len(inside) - 2) / rate / (ended - begun)
    return ended - begun, longest, share


def steps(rows: int, scratch: str) -> dict[str, Callable[[], object]]:
    rng = np.random.default_rng(13)
    walk = np.cumsum(rng.standard_normal((rows // 16 + 3, 2)), axis=0)
    curve = ControlCurve(walk)
    spec, samples = resolve(curve, {"type": "cardinal", "ends": "clamped", "tension": 0.0, "alpha": 0.5,
                                    "samples": 16, "knots": "uniform"}, frozenset())
    curve_plan = plan(curve, spec)
    segments = rows // 16
    block = curve_plan.sample_chunk(0, segments, 16)
    flat = np.ascontiguousarray(block.reshape(-1))
    text = format_rows(block)
    json_text = orjson.dumps(block, option=orjson.OPT_SERIALIZE_NUMPY)
    table = text.replace(b",", b" ")
    out = os.open(os.path.join(scratch, "gil-write"), os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    numbers = tuple(flat.tolist())
    pattern = "%r,%r\n" * (len(numbers) // 2)

    def write() -> None:
        os.lseek(out, 0, os.SEEK_SET)
        os.write(out, text)

    return {
        "evaluate (sample_chunk, cardinal)": lambda: curve_plan.sample_chunk(0, segments, 16),
        "orjson.dumps (numpy, flat)": lambda: orjson.dumps(flat, option=orjson.OPT_SERIALIZE_NUMPY),
        "CSV text (format_rows: orjson + fix-ups)": lambda: format_rows(block),
        "JSON row text (format_rows, prefix)": lambda: format_rows(block, row_end=b"],\n", prefix=b"["),
        "np.flatnonzero over the text": lambda: np.flatnonzero(np.frombuffer(text, np.uint8) == 44),
        "bytes.replace over the JSON text": lambda: json_text.replace(b"],[", b"],\n["),
        "'%r' % tuple (Python float repr)": lambda: pattern % numbers,
        "orjson.loads (the JSON text)": lambda: orjson.loads(json_text),
        "np.loadtxt (the text, space-separated)": lambda: np.loadtxt(table.splitlines()[: rows // 4]),
        "os.write (the text, to a file)": write,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rows", type=int, default=1 << 20,
                        help="samples of x, y in the data of one call (default 1,048,576: long calls, so that"
                             " the load of a shared machine matters little)")
    parser.add_argument("--runs", type=int, default=3)
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        table = steps(arguments.rows, scratch)
        rate = spin_rate()
        print(f"{arguments.rows:,} rows of x,y per call; {os.cpu_count()} CPUs; load {os.getloadavg()[0]:.2f};"
              f" medians of {arguments.runs}")
        print("| step | one call ms | longest stall of a Python thread ms | GIL held | that thread ran |")
        print("|---|---:|---:|---:|---:|")
        for name, step in table.items():
            step()  # warm
            runs = [during_one_call(step, rate) for _ in range(arguments.runs)]
            wall, stall, share = (statistics.median(run[i] for run in runs) for i in range(3))
            print(f"| {name} | {wall * 1e3:.1f} | {stall * 1e3:.1f} | {100 * min(1.0, stall / wall):.0f} %"
                  f" | {100 * min(1.0, share):.0f} % |", flush=True)


if __name__ == "__main__":
    main()
