"""A typical scipy script: the peer of issue 3 that spline-cli should beat 10x.

Reads whitespace-separated points with np.loadtxt, builds a uniform
Catmull-Rom curve (cardinal, tension 0) as scipy's CubicHermiteSpline with
tangents (p[k+1] - p[k-1]) / 2 (at the ends (p[1] - p[0]) / 2, as doubling the
end points gives), evaluates N samples per segment and writes CSV with
np.savetxt at full precision.

    python bench/peers/scipy_script.py IN OUT [-n 16]
"""

import argparse

import numpy as np
from scipy.interpolate import CubicHermiteSpline


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("input")
    parser.add_argument("output")
    parser.add_argument("-n", "--samples", type=int, default=16, help="samples per segment")
    args = parser.parse_args()

    points = np.loadtxt(args.input, ndmin=2)[:, :2]
    count = len(points)
    tangents = np.empty_like(points)
    tangents[1:-1] = (points[2:] - points[:-2]) / 2
    tangents[0] = (points[1] - points[0]) / 2
    tangents[-1] = (points[-1] - points[-2]) / 2
    curve = CubicHermiteSpline(np.arange(count, dtype=float), points, tangents, axis=0)
    u = np.linspace(0.0, count - 1.0, args.samples * (count - 1) + 1)
    np.savetxt(args.output, curve(u), fmt="%.17g", delimiter=",", header="x,y", comments="")


if __name__ == "__main__":
    main()
