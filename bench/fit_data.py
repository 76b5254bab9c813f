"""The data of issue 14's fit timing: a noisy sine wave as CSV on stdout or into a file.

    python bench/fit_data.py 1000000 > /tmp/wave-1m.csv
    spline-cli fit /tmp/wave-1m.csv --tolerance 0.2 -o /tmp/fit.csv
    spline-cli convert /tmp/wave-1m.csv -n 16 -o /tmp/convert.csv

x runs over 2 pi per 200 points (a wave every 200 points), y = sin(x) plus
Gaussian noise of sigma 0.05 (seed 14): at --tolerance 0.2 about 6,500
pieces for 1M points (6,527; 6,796 at commit 2bcc84a).  The same count gives the same file on every machine
(numpy's PCG64 stream, numbers written with repr).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

#: Points per wave of the sine.
PER_WAVE = 200
#: The noise's standard deviation, in y's units.
SIGMA = 0.05


def wave(count: int, seed: int = 14) -> np.ndarray:
    """(count, 2) points: x = 2 pi i / PER_WAVE, y = sin(x) + N(0, SIGMA)."""
    x = np.arange(count) * (2.0 * np.pi / PER_WAVE)
    noise = np.random.default_rng(seed).normal(scale=SIGMA, size=count)
    return np.c_[x, np.sin(x) + noise]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("count", type=int, help="points to write")
    parser.add_argument("-o", "--output", help="file to write (default: standard output)")
    args = parser.parse_args()
    stream = open(args.output, "w") if args.output else sys.stdout  # noqa: SIM115
    try:
        stream.write("x,y\n")
        points = wave(args.count)
        for first in range(0, args.count, 1 << 16):
            block = points[first : first + (1 << 16)].tolist()
            stream.write("".join(f"{x!r},{y!r}\n" for x, y in block))
    finally:
        if stream is not sys.stdout:
            stream.close()


if __name__ == "__main__":
    main()
