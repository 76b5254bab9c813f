"""The 1000-file batch of bench/run.py's issue13 group through docs/dask_recipe.py on a LocalCluster.

    python bench/peers/dask_batch.py OUT_DIR INPUT... [--to svg] [--type bspline] [--workers 2] [--times FILE]

Workers are processes of one thread each (formatting holds the GIL), as many as
--out-dir's default on this machine. Writes to --times (else prints) one JSON
object: the seconds to start the cluster, to convert (the map, and gathering
its results) and to close it.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir")
    parser.add_argument("inputs", nargs="+")
    parser.add_argument("--to", default="svg")
    parser.add_argument("--type", default="bspline")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--times", help="write the JSON of the times here")
    args = parser.parse_args()
    # On sys.path before the workers start: spawned workers get this path and import the recipe by name.
    sys.path.insert(0, os.path.join(ROOT, "docs"))
    import dask_recipe
    from distributed import Client, LocalCluster

    started = time.perf_counter()
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    ready = time.perf_counter()
    failures = dask_recipe.convert_files(client, args.inputs, args.out_dir, args.to, type=args.type)
    converted = time.perf_counter()
    client.close()
    cluster.close()
    closed = time.perf_counter()
    for source, message in failures:
        print(f"{source}: {message}", file=sys.stderr)
    times = json.dumps({"cluster_s": ready - started, "convert_s": converted - ready, "close_s": closed - converted,
                        "files": len(args.inputs), "failed": len(failures)})
    if args.times:
        with open(args.times, "w") as handle:
            handle.write(times + "\n")
    else:
        print(times)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
