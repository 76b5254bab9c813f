"""Fitting: from dense or noisy points to few smooth pieces (``spline-cli fit``).

    pieces.py     fit_curve: the fewest cubic pieces within a tolerance (greedy, windowed)
    schneider.py  one least-squares Bézier per run of points, many runs at once
    corners.py    where the data turns too sharply for a G1 joint
    smoothing.py  smooth: the cubic smoothing spline (penalised least squares, GCV)
"""

from spline_cli.fitting.pieces import FittedCurve, fit_curve

__all__ = ["FittedCurve", "fit_curve"]
