"""``fit`` as a library call: points in, few smooth pieces out, written.

    read (any input format)  ->  ControlCurve (the data points)
    fit (tolerance, corners) ->  joints with a tangent each side (fitting.pieces)
                                 or a smoothing spline (fitting.smoothing, --smooth)
    as hermite control points -> sampled and written exactly as ``convert
                                 --type hermite`` writes them, or the control
                                 points themselves (--to points)

The fitted curve is a hermite ControlCurve whose tangents hold the leaving
and the arriving tangent of every joint (curves.hermite), so every output
of convert serves it, and ``fit --to points | convert -t hermite`` gives the
very same samples.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.common.names import DRAWING_FORMATS
from spline_cli.fitting.pieces import DEFAULT_CORNER_ANGLE, fit_curve
from spline_cli.model.control import ControlCurve
from spline_cli.pipeline.convert import ConvertOptions, read_all, sample_curves, write_sampled

#: The output format that writes the fitted control points (CSV, or JSON for -o *.json).
POINTS = "points"


@dataclass
class FitOptions:
    """How to fit: tolerance E (data units) or smoothing, the corner angle,
    closed (None: as each input curve says), and whether a drawing shows the
    input points too."""

    tolerance: float | None = None
    corner_angle: float = DEFAULT_CORNER_ANGLE
    closed: bool | None = None
    #: --smooth: None (no smoothing), "gcv" (choose the amount), or the amount lambda
    smooth: float | str | None = None
    #: --knots x with --smooth: y(x) data
    over_x: bool = False
    draw_input: bool = False
    convert: ConvertOptions = field(default_factory=ConvertOptions)


def is_closed(curve: ControlCurve, options: FitOptions) -> bool:
    """--closed / --open, else the input's own word (a polygon, a ring, a path closed by Z)."""
    if options.closed is not None:
        return options.closed
    return curve.options.get("ends") == "closed"


def fitted(curve: ControlCurve, options: FitOptions) -> ControlCurve:
    """The fit of one input curve as hermite control points (errors located)."""
    closed = is_closed(curve, options)
    try:
        if options.smooth is not None:
            joints, tangents = _smoothed(curve, options, closed)
        else:
            fit = fit_curve(curve.points, options.tolerance, closed, options.corner_angle)
            joints, tangents = fit.joints, np.concatenate([fit.leaving, fit.arriving], axis=1)
    except DataError as error:
        raise error.located(curve.source, curve.line) from None
    if closed and len(joints) < 3:  # one or two pieces: the same loop as an open curve back to its start
        joints, tangents, closed = np.concatenate([joints, joints[:1]]), np.concatenate([tangents, tangents[:1]]), False
    return ControlCurve(points=joints, tangents=tangents, curve_id=curve.curve_id,
                        options={"type": "hermite", "ends": "closed" if closed else "clamped"},
                        source=curve.source, line=curve.line, input_format=curve.input_format)


def _smoothed(curve: ControlCurve, options: FitOptions, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """The smoothing spline (fitting.smoothing.smooth) as joints and tangents
    d/du each side: slope * (t_{i+1} - t_i) on the segment from knot i."""
    from spline_cli.fitting.smoothing import smooth
    points = np.asarray(curve.points, dtype=float)
    if closed and not options.over_x and not np.array_equal(points[0], points[-1]):
        # the readers drop a closed outline's repeated first point; smooth()
        # ends its period on the last row only when that row repeats the first
        points = np.concatenate([points, points[:1]])
    amount = None if options.smooth == "gcv" else float(options.smooth)
    try:
        result = smooth(points, over_x=options.over_x, closed=closed, lam=amount)
    except ValueError as error:  # smooth() states bad data in one line
        raise DataError(str(error)) from None
    return smoothing_as_hermite(result.t, result.values, result.slopes, closed)


def smoothing_as_hermite(t: np.ndarray, values: np.ndarray, slopes: np.ndarray,
                         closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Joints and tangents (n, 2 dims) of the C2 cubic through ``values``
    (n, dims) with derivatives ``slopes`` (n, dims) d/dt at knots ``t`` (n,):
    segment k runs over [t_k, t_k+1] with u = (t - t_k) / h_k, so its
    tangents d/du are slope * h_k at both ends.  Closed: the last knot is the
    period's end, where the curve is back at the first value (n - 1 segments
    then close the loop: the last value is dropped as a joint)."""
    steps = t[1:] - t[:-1]  # (n - 1,)
    leaving = np.empty_like(slopes)
    arriving = np.empty_like(slopes)
    leaving[:-1] = slopes[:-1] * steps[:, None]
    arriving[1:] = slopes[1:] * steps[:, None]
    leaving[-1] = arriving[-1]
    arriving[0] = leaving[0]
    if closed:
        arriving[0] = arriving[-1]
        return values[:-1], np.concatenate([leaving[:-1], arriving[:-1]], axis=1)
    return values, np.concatenate([leaving, arriving], axis=1)


def fit_curves(curves: list[ControlCurve], options: FitOptions) -> list[ControlCurve]:
    """Every input curve fitted, in order."""
    return [fitted(curve, options) for curve in curves]


def _input_curve(curve: ControlCurve) -> ControlCurve:
    """An input curve drawn as it is (--draw-input): its points joined by straight lines."""
    return replace(curve, tangents=None, options={"type": "linear", "ends": "clamped", "samples": 1})


def fit(inputs: list[str], output: str | None, input_format: str | None, fmt: str, options: FitOptions,
        warn: Callable[[str], None] = lambda message: None, points_format: str = "csv") -> None:
    """Read every input, fit each curve, write one output atomically (None
    or ``-``: standard output): ``fmt`` as convert writes it, or POINTS for
    the control points (as ``points_format``, csv or json)."""
    from spline_cli.writers.atomic import atomic_output

    read_options = replace(options.convert, settings={**options.convert.settings, "type": "linear"})
    curves = read_all(inputs, input_format, read_options, warn)
    results = fit_curves(curves, options)
    if fmt == POINTS:
        from spline_cli.writers.points import write_points_csv, write_points_json

        writer = write_points_json if points_format == "json" else write_points_csv
        with atomic_output(output) as stream:
            writer(stream, results, options.convert.precision)
        return
    convert = replace(options.convert, explicit=options.convert.explicit - {"type", "ends"})
    sampled = sample_curves(results, convert, warn)
    if options.draw_input and fmt in DRAWING_FORMATS:
        shown = sample_curves([_input_curve(curve) for curve in curves], replace(convert, explicit=frozenset()))
        sampled = [replace(curve, plan=None, label=f"{curve.label} (input)") for curve in shown] + sampled
    with atomic_output(output) as stream:
        write_sampled(stream, sampled, fmt, convert)


__all__: list[Any] = ["POINTS", "FitOptions", "fit", "fit_curves", "fitted", "smoothing_as_hermite"]
