"""Issue 13's one-big-conversion figures: 1M random-walk points, cardinal, -n 16, full precision.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/par1m.py INPUT [--runs 3] [--folder /tmp/spline-cli-par1m]
        [--trees NAME=PATH,NAME=PATH]

INPUT: the walk, ``x y`` a line (bench/run.py writes bench/data/walk_1m.txt).
Runs plotutils' ``spline -P 17`` and spline-cli's CSV with -j 1 and -j 2,
JSON and SVG (polyline and path) with -j 2, and JSON and SVG with -j 1,
round-robin with the start rotating each round, and prints each job's
median wall time, its ratio to plotutils and to spline-cli's CSV of the
same -j, the peak RSS of the largest process (wait4's ru_maxrss), and the
peak sum over the process tree of RSS and of PSS (/proc, sampled every
10 ms: RSS counts the pages parent and workers share once per process, PSS
splits them), and the median CPU time (user + system of the whole tree,
from wait4: less moved than wall time by the load of a shared machine).

--trees runs every spline-cli job once per source tree (PYTHONPATH=PATH,
labelled NAME), interleaved in the same rounds: two commits side by side.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import time


def tree(pid: int) -> list[int]:
    found, queue = [], [pid]
    while queue:
        current = queue.pop()
        found.append(current)
        try:
            with open(f"/proc/{current}/task/{current}/children") as handle:
                queue.extend(int(child) for child in handle.read().split())
        except OSError:
            pass
    return found


def memory(pid: int) -> tuple[int, int]:
    """(RSS, PSS) of one process in kB, 0 if gone."""
    rss = pss = 0
    try:
        with open(f"/proc/{pid}/smaps_rollup") as handle:
            for line in handle:
                if line.startswith("Rss:"):
                    rss = int(line.split()[1])
                elif line.startswith("Pss:"):
                    pss = int(line.split()[1])
    except OSError:
        pass
    return rss, pss


def run(command: list[str], output: str, environment: dict[str, str] | None = None,
        ) -> tuple[float, float, float, float, float]:
    """(wall s, ru_maxrss MB, peak RSS sum MB, peak PSS sum MB, CPU s)."""
    if os.path.exists(output):
        os.unlink(output)
    started = time.perf_counter()
    with open(output if command[0].endswith("spline") else os.devnull, "wb") as sink:
        process = subprocess.Popen(command, stdout=sink, env=environment)
        peak_rss = peak_pss = 0
        while True:
            pid, status, usage = os.wait4(process.pid, os.WNOHANG)
            if pid:
                break
            sums = [memory(member) for member in tree(process.pid)]
            peak_rss = max(peak_rss, sum(rss for rss, _ in sums))
            peak_pss = max(peak_pss, sum(pss for _, pss in sums))
            time.sleep(0.01)
    wall = time.perf_counter() - started
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        raise SystemExit(f"{command} failed: {process.returncode}")
    return wall, usage.ru_maxrss / 1024, peak_rss / 1024, peak_pss / 1024, usage.ru_utime + usage.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("input")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--folder", default="/tmp/spline-cli-par1m")
    parser.add_argument("--trees", default="", help="NAME=PATH,...: each spline-cli job with PYTHONPATH=PATH")
    arguments = parser.parse_args()
    trees = dict(item.split("=", 1) for item in arguments.trees.split(",") if item) or {"": None}
    os.makedirs(arguments.folder, exist_ok=True)
    with open(arguments.input) as handle:
        points = sum(1 for _ in handle)
    cli = shutil.which("spline-cli", path=os.path.dirname(sys.executable)) or "spline-cli"
    out = arguments.folder
    ours = {
        "CSV -j 1": ["-j", "1", "-o", "j1.csv"],
        "CSV -j 2": ["-j", "2", "-o", "j2.csv"],
        "JSON -j 1": ["-j", "1", "-o", "j1.json"],
        "JSON -j 2": ["-j", "2", "-o", "j2.json"],
        "SVG polyline -j 1": ["-j", "1", "-o", "j1.svg"],
        "SVG polyline -j 2": ["-j", "2", "-o", "j2.svg"],
        "SVG path -j 2": ["-j", "2", "--svg-style", "path", "-o", "path.svg"],
    }
    jobs = {"plotutils spline -P 17": ["/usr/bin/spline", "-d", "2", "-a", "-s", "-P", "17", "-n",
                                       str(16 * (points - 1)), arguments.input]}
    environments: dict[str, dict[str, str] | None] = {"plotutils spline -P 17": None}
    for label, path in trees.items():
        for name, options in ours.items():
            key = f"{label}: {name}" if label else name
            output = f"{out}/{label}{options[-1]}"
            jobs[key] = [cli, "convert", arguments.input, *options[:-1], output]
            environments[key] = None if path is None else {**os.environ, "PYTHONPATH": path}
    results: dict[str, list[tuple[float, float, float, float, float]]] = {name: [] for name in jobs}
    names = list(jobs)
    loads = []
    for round_index in range(arguments.runs):
        order = names[round_index % len(names):] + names[: round_index % len(names)]
        for name in order:
            loads.append(os.getloadavg()[0])
            target = jobs[name][-1] if name.startswith("plotutils") is False else f"{out}/plotutils.txt"
            results[name].append(run(jobs[name], target, environments[name]))
            print(f"  {name}: {results[name][-1][0]:.2f} s", file=sys.stderr, flush=True)
    wall = {name: statistics.median(run[0] for run in runs) for name, runs in results.items()}
    print(f"{points:,} points; medians of {arguments.runs} round-robin runs; load {min(loads):.1f}-{max(loads):.1f}")
    cpu = {name: statistics.median(run[4] for run in runs) for name, runs in results.items()}
    print("| job | wall s | / plotutils | / CSV same -j | CPU s | CPU / CSV same -j | max process RSS MB"
          " | sum RSS MB | sum PSS MB |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, runs in results.items():
        label = name.split(": ")[0] + ": " if ": " in name else ""
        same = label + ("CSV -j 1" if "-j 1" in name else "CSV -j 2")
        ratio = "" if name.startswith("plotutils") else f"{wall[name] / wall[same]:.2f}"
        cpu_ratio = "" if name.startswith("plotutils") else f"{cpu[name] / cpu[same]:.2f}"
        print(f"| {name} | {wall[name]:.2f} | {wall[name] / wall['plotutils spline -P 17']:.3f} | {ratio} |"
              f" {cpu[name]:.2f} | {cpu_ratio} |"
              f" {max(r[1] for r in runs):.0f} | {max(r[2] for r in runs):.0f} | {max(r[3] for r in runs):.0f} |")


if __name__ == "__main__":
    main()
