"""The public Python API (``import spline_cli``; the names are listed in
``spline_cli.__all__``): build a curve from control points as
``spline-cli convert`` does, sample it, measure it, read and write files.

A thin layer over the library, with no mathematics of its own but the map
from the global parameter t to (segment, u):

    checks, option precedence   pipeline.convert.resolve (convert's own)
    building                    curves.plan.plan, then the plan's build()
    sampling                    sampling.uniform (S*N+1), sampling.spacing, sampling.tolerance
    measuring                   the curve model (model.curve.Curve)
    reading                     read.files.read_curves / parse_bytes
    writing                     pipeline.convert.write_sampled, writers.atomic

Everything wrong with what a caller passes in is a DataError, the one
exception class of the package (the command line's exit code 1).
"""

from __future__ import annotations

import math
import numbers
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from types import MappingProxyType
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spline_cli.common.errors import DataError, shown
from spline_cli.common.names import (
    ASPECTS,
    CONVERT_FORMATS,
    DEFAULTS,
    DRAWING_FORMATS,
    INPUT_FORMATS,
    OVERLAYS,
    PIXELS_RANGE,
    SVG_STYLES,
    Y_DOWN_FORMATS,
    output_format_of,
)
from spline_cli.curves.base import CurveSpec
from spline_cli.curves.plan import plan
from spline_cli.model.control import ControlCurve
from spline_cli.model.numerics import check_finite, explained, overflow
from spline_cli.pipeline.convert import ConvertOptions, resolve, write_sampled
from spline_cli.sampling.uniform import sample, sample_blocks
from spline_cli.writers.sampled import SampledCurve, SvgOptions

__all__ = ["ControlPoints", "Spline", "build", "read", "write"]

#: Float arrays as the API returns them.
Array = NDArray[np.float64]
#: The SVG (and PNG) options of ``write`` (convert's --y-up/--y-down, --aspect, --show, --svg-style, --stroke, ...).
SVG_KEYWORDS = ("y_up", "aspect", "show", "style", "stroke", "stroke_width", "width", "height", "background")


# ---------------------------------------------------------------- the curve


class Spline:
    """A curve built from control points, exactly as ``spline-cli convert``
    builds it: S segments, each over a local parameter u in [0, 1], joined
    over the global parameter t in ``breaks``.

    Made by :func:`build` or :meth:`ControlPoints.build`, not directly.
    Positions and derivatives are taken at global parameters ``t``, or at
    ``segment`` and ``u`` (the exact values of the samples: sample j of
    segment k of ``sample(n)`` is at u = j / n).

    Examples
    --------
    >>> import spline_cli
    >>> spline = spline_cli.build([[0, 0], [1, 2], [3, 1], [4, 3]], type="bspline")
    >>> spline
    Spline(type='bspline', ends='clamped', segments=5, dims=2)
    >>> spline.segment_count, spline.dims, spline.closed, spline.breaks.tolist()
    (5, 2, False, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    >>> spline.sample().shape
    (81, 2)
    """

    def __init__(self, control: ControlCurve, spec: CurveSpec, samples: int) -> None:
        with np.errstate(all="ignore"):  # an overflow is the DataError below
            curve_plan = plan(control, spec)
            curve = curve_plan.build()
        # as convert: a curve near the top of double range is refused where its positions are not computed
        # from finite numbers (linear's long steps are); a measure that overflows is refused when asked for
        if not getattr(curve, "positions_finite", curve.is_finite)():
            raise explained(overflow(), spec.curve_type, control.points)
        self._control, self._spec, self._samples = control, spec, samples
        self._plan, self._curve = curve_plan, curve
        self._length: float | None = None

    def __repr__(self) -> str:
        knots = f", knots={self.knots!r}" if self.knots != "uniform" else ""
        return (f"Spline(type={self.type!r}, ends={self.ends!r}{knots}, segments={self.segment_count},"
                f" dims={self.dims})")

    # ------------------------------------------------------------ what it is

    @property
    def type(self) -> str:
        """The curve type (one of ``spline_cli.CURVE_TYPES``)."""
        return self._spec.curve_type

    @property
    def ends(self) -> str:
        """The end policy (one of ``spline_cli.END_POLICIES``)."""
        return self._spec.ends

    @property
    def tension(self) -> float:
        """The cardinal tension the curve was built with (only cardinal reads it)."""
        return self._spec.tension

    @property
    def alpha(self) -> float:
        """The Catmull-Rom knot exponent the curve was built with (only catmull-rom reads it)."""
        return self._spec.alpha

    @property
    def knots(self) -> str:
        """Where the knots lie: ``"uniform"``, or ``"x"`` (the first coordinate: t is x, the curve y(x))."""
        return self._spec.knots

    @property
    def samples(self) -> int:
        """N, the samples per segment ``sample()`` and ``write`` use when not
        told: ``DEFAULTS["samples"]``, or a JSON curve's own ``"samples"``."""
        return self._samples

    @property
    def id(self) -> str | int | float | None:
        """The id of the input curve it was built from (None: it named none)."""
        return self._control.curve_id

    @property
    def control_points(self) -> Array:
        """The control points, (n, dims), read-only."""
        return self._control.points

    @property
    def segment_count(self) -> int:
        """S, the number of segments."""
        return self._curve.segment_count

    @property
    def dims(self) -> int:
        """The number of coordinates."""
        return self._curve.dims

    @property
    def closed(self) -> bool:
        """Whether the curve is a loop (``ends="closed"``): it ends on its first point.
        Over x (``knots="x"``) closed means periodic in x, which is not a loop: False."""
        return bool(self._curve.closed)

    @property
    def breaks(self) -> Array:
        """The global parameter t at the joints, (S + 1,): segment k covers
        ``breaks[k] <= t <= breaks[k + 1]``.  Integers 0 .. S, except for
        catmull-rom with alpha > 0 (the knot intervals), monotone (t = x - x_0)
        and ``knots="x"`` (the points' x: t is x)."""
        return np.array(self._curve.breaks, dtype=float)

    @property
    def piecewise_cubic(self) -> bool:
        """Whether every segment is a cubic polynomial (every type but
        ``polynomial``): then ``bezier()`` gives its exact control points."""
        return bool(self._curve.piecewise_cubic)

    # ------------------------------------------------------------ sampling

    def sample(self, n: int | None = None) -> Array:
        """Sample by the command line's rule: every segment at u = 0, 1/n, ...,
        (n-1)/n, then the curve's last point.

        Parameters
        ----------
        n : int, optional
            Samples per segment, at least 1; default ``self.samples``.

        Returns
        -------
        ndarray, shape (S * n + 1, dims)
            The very numbers ``spline-cli convert -n n`` writes.

        Raises
        ------
        DataError
            If n is not a whole number >= 1, or the curve leaves the range of
            double precision numbers.

        Examples
        --------
        >>> import spline_cli
        >>> spline = spline_cli.build([[0, 0], [1, 1], [2, 0]], type="linear")
        >>> spline.sample(2).tolist()
        [[0.0, 0.0], [0.5, 0.5], [1.0, 1.0], [1.5, 0.5], [2.0, 0.0]]
        """
        n = self._samples if n is None else _whole(n, "n")
        try:
            with np.errstate(all="ignore"):
                return sample(self._curve, n)
        except DataError as error:
            raise explained(error, self.type, self._control.points) from None

    def sample_spacing(self, d: float) -> Array:
        """Sample at equal arc-length steps ``d`` along the whole curve (``convert --spacing d``).

        Parameters
        ----------
        d : float
            The step, in the units of the coordinates, > 0.

        Returns
        -------
        ndarray, shape (m, dims)
            The start point, a point every ``d`` along the curve, and the end
            point exactly; every step is ``d`` (to 1e-6 d) but the last.

        Raises
        ------
        DataError
            If d is not a finite number > 0, or the arc length is not finite.

        Examples
        --------
        >>> import spline_cli
        >>> spline = spline_cli.build([[0, 0], [3, 0], [3, 4]], type="linear")
        >>> spline.sample_spacing(2.0).round(9).tolist()
        [[0.0, 0.0], [2.0, 0.0], [3.0, 1.0], [3.0, 3.0], [3.0, 4.0]]
        """
        from spline_cli.sampling.spacing import by_spacing

        d = _positive(d, "d")
        with np.errstate(all="ignore"):
            points = by_spacing(self._curve, d)
        return self._finite(points)

    def sample_tolerance(self, e: float) -> Array:
        """Adaptive sampling (``convert --tolerance e``): few points, the
        polyline through them within ``e`` of the curve.

        Parameters
        ----------
        e : float
            The largest distance of the curve from its polyline, > 0.

        Returns
        -------
        ndarray, shape (m, dims)
            Every segment's start, as few points between as keep each piece of
            the curve within ``e`` of its chord, and the end point.

        Raises
        ------
        DataError
            If e is not a finite number > 0, or the curve leaves the range of
            double precision numbers.

        Examples
        --------
        >>> import spline_cli
        >>> spline = spline_cli.build([[0, 0], [1, 2], [2, 0], [3, 2]])
        >>> coarse, fine = spline.sample_tolerance(0.1), spline.sample_tolerance(0.001)
        >>> len(coarse) < len(fine)
        True
        """
        from spline_cli.sampling.tolerance import by_tolerance

        e = _positive(e, "e")
        with np.errstate(all="ignore"):
            points = by_tolerance(self._curve, e)
        return self._finite(points)

    # ------------------------------------------------------------ measuring

    def evaluate(self, t: ArrayLike | None = None, *, segment: ArrayLike | None = None,
                 u: ArrayLike | None = None) -> Array:
        """The position at global parameters ``t``, or at ``segment`` and ``u``.

        Parameters
        ----------
        t : float or array_like of shape (m,), optional
            Global parameters within ``breaks[0] .. breaks[-1]``.
        segment, u : int and float, or array_like of shape (m,), optional
            Instead of t: segment indices 0 .. S-1 and local parameters in
            [0, 1] (broadcast together).

        Returns
        -------
        ndarray, shape (dims,) for one parameter, (m, dims) for an array
            The curve's last point is exact (as the samples' last row).

        Raises
        ------
        DataError
            If neither or both of t and (segment, u) are given, or a
            parameter is outside the curve.

        Examples
        --------
        >>> import spline_cli
        >>> spline = spline_cli.build([[0, 0], [1, 2], [2, 0]], type="linear")
        >>> spline.evaluate(0.5).tolist()
        [0.5, 1.0]
        >>> spline.evaluate(segment=[0, 1], u=1.0).tolist()
        [[1.0, 2.0], [2.0, 0.0]]
        """
        return self.derivative(t, 0, segment=segment, u=u)

    def derivative(self, t: ArrayLike | None = None, order: int = 1, *, segment: ArrayLike | None = None,
                   u: ArrayLike | None = None) -> Array:
        """The ``order``-th derivative with respect to the global parameter t
        (P_k^(order)(u) / h_k^order on a segment of knot interval h_k).

        Parameters
        ----------
        t : float or array_like of shape (m,), optional
            Global parameters within ``breaks[0] .. breaks[-1]``.  At a joint
            t is on the segment that starts there.
        order : int, default 1
            0 (the position), 1, 2, ...
        segment, u : int and float, or array_like of shape (m,), optional
            Instead of t: segment indices and local parameters in [0, 1].

        Returns
        -------
        ndarray, shape (dims,) for one parameter, (m, dims) for an array
            A segment of zero knot interval (two coincident catmull-rom
            points) has derivatives 0.

        Raises
        ------
        DataError
            If order is not a whole number >= 0, or for the parameters as in
            ``evaluate``.

        Examples
        --------
        >>> import spline_cli
        >>> spline = spline_cli.build([[0, 0], [1, 2], [2, 0]], type="linear")
        >>> spline.derivative(0.5).tolist()
        [1.0, 2.0]
        >>> spline.derivative(segment=1, u=0.5, order=2).tolist()
        [0.0, 0.0]
        """
        order = _whole(order, "order", 0)
        where, at, scalar = self._parameters(t, segment, u)
        with np.errstate(all="ignore"):
            values = self._curve.derivative(where, at, order)
            if order == 0:  # the exact end point, as the samples end on it
                last = (where == self.segment_count - 1) & (at == 1.0)
                values[last] = np.asarray(self._curve.end_point, dtype=float)
        self._finite(values)
        return values[0] if scalar else values

    def curvature(self, t: ArrayLike | None = None, *, segment: ArrayLike | None = None,
                  u: ArrayLike | None = None) -> float | Array:
        """The curvature: signed in 2-D (positive turning left), its magnitude
        in 3-D and more, 0 where the curve stands still (``--fields curvature``).

        Parameters
        ----------
        t : float or array_like of shape (m,), optional
            Global parameters within ``breaks[0] .. breaks[-1]``.
        segment, u : int and float, or array_like of shape (m,), optional
            Instead of t: segment indices and local parameters in [0, 1].

        Returns
        -------
        float for one parameter, ndarray of shape (m,) for an array

        Raises
        ------
        DataError
            For the parameters as in ``evaluate``.

        Examples
        --------
        >>> import spline_cli
        >>> spline = spline_cli.build([[0, 0], [1, 2], [2, 0]], type="linear")
        >>> spline.curvature(0.5)
        0.0
        >>> circle = spline_cli.build([[1, 0], [0, 1], [-1, 0], [0, -1]], ends="closed")
        >>> bool(circle.curvature(0.0) > 0)
        True
        """
        where, at, scalar = self._parameters(t, segment, u)
        with np.errstate(all="ignore"):
            values = self._curve.curvature(where, at)
        self._finite(values)
        return float(values[0]) if scalar else values

    def arc_length(self) -> float:
        """The length of the whole curve, by adaptive Gauss-Legendre
        quadrature to 1e-13 relative (``info``'s arc length).

        Returns
        -------
        float

        Examples
        --------
        >>> import spline_cli
        >>> spline_cli.build([[0, 0], [3, 0], [3, 4]], type="linear").arc_length()
        7.0
        """
        if self._length is None:
            with np.errstate(all="ignore"):
                length = float(self._curve.arc_length().total)
            self._length = float(self._finite(np.array([length]))[0])
        return self._length

    def bounding_box(self) -> tuple[Array, Array]:
        """The lowest and highest coordinates of the curve itself (its
        extremes, not its samples' nor its control points'; ``info``'s box).

        Returns
        -------
        low, high : ndarray, shape (dims,)

        Examples
        --------
        >>> import spline_cli
        >>> low, high = spline_cli.build([[0, 0], [1, 2], [2, 2], [3, 0]]).bounding_box()
        >>> low.tolist(), high.tolist()
        ([0.0, 0.0], [3.0, 2.25])
        """
        with np.errstate(all="ignore"):
            low, high = self._curve.bounding_box()
        return self._finite(np.asarray(low, dtype=float)), self._finite(np.asarray(high, dtype=float))

    def bezier(self) -> Array:
        """The exact cubic Bézier control points of every segment (what
        ``--svg-style path`` draws).

        Returns
        -------
        ndarray, shape (S, 4, dims)
            P0, P1, P2, P3 of each segment; P3 of a segment is exactly P0 of
            the next, and the last P3 is the curve's end point.

        Raises
        ------
        DataError
            For a ``polynomial`` curve, which is not piecewise cubic (see
            ``piecewise_cubic``), or if a control point overflows.

        Examples
        --------
        >>> import spline_cli
        >>> spline = spline_cli.build([[0, 0], [3, 3]], type="linear")
        >>> spline.bezier().tolist()
        [[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]]
        """
        if not self.piecewise_cubic:
            raise DataError(f"a {self.type} curve is not piecewise cubic: it has no cubic Bezier control points"
                            " (sample it instead)")
        with np.errstate(all="ignore"):
            inner = self._curve.bezier_controls()
            start = np.asarray(self._curve.coeffs[:, 3], dtype=float)
        controls = np.concatenate([start[:, None, :], inner], axis=1)
        return self._finite(controls)

    def _finite(self, values: np.ndarray) -> np.ndarray:
        """``values``, if they are all finite; else convert's overflow error for this curve."""
        try:
            check_finite(values)
        except DataError as error:
            raise explained(error, self.type, self._control.points) from None
        return values

    # ------------------------------------------------------------ parameters

    def _parameters(self, t: ArrayLike | None, segment: ArrayLike | None,
                    u: ArrayLike | None) -> tuple[np.ndarray, np.ndarray, bool]:
        """(segment, u) arrays for t or for (segment, u), and whether one parameter was given."""
        by_segment = segment is not None or u is not None
        if (t is not None) == by_segment or (by_segment and (segment is None or u is None)):
            raise DataError("give either t, or both segment and u")
        count = self.segment_count
        if t is not None:
            values = _parameter_array(t, "t")
            breaks = np.asarray(self._curve.breaks, dtype=float)
            outside = ~((values >= breaks[0]) & (values <= breaks[-1]))
            if outside.any():
                raise DataError(f"t = {float(values[outside][0])!r} is outside the curve's parameter range"
                                f" [{float(breaks[0])!r}, {float(breaks[-1])!r}]")
            where = np.clip(np.searchsorted(breaks, values, side="right") - 1, 0, count - 1)
            steps = self._curve.steps()[where]
            with np.errstate(all="ignore"):
                at = np.where(steps > 0.0, (values - breaks[where]) / np.where(steps > 0.0, steps, 1.0), 0.0)
            at = np.where(values == breaks[-1], 1.0, np.clip(at, 0.0, 1.0))  # the end is u = 1 exactly
            return where, at, np.ndim(t) == 0
        where, at = np.broadcast_arrays(_parameter_array(segment, "segment"), _parameter_array(u, "u"))
        bad = ~((where >= 0) & (where < count) & (where == np.floor(where)))
        if bad.any():
            raise DataError(f"segment {float(where[bad][0]):g} is not one of 0 .. {count - 1}")
        bad = ~((at >= 0.0) & (at <= 1.0))
        if bad.any():
            raise DataError(f"u = {float(at[bad][0])!r} is outside [0, 1]")
        return where.astype(int), at.astype(float), np.ndim(segment) == 0 and np.ndim(u) == 0


def _parameter_array(value: ArrayLike, name: str) -> np.ndarray:
    """One parameter or a 1-D array of them, as a float array (m,)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise DataError(f"{name}: expected a number or a 1-D array of numbers, got {shown(value)}") from None
    if array.ndim > 1:
        raise DataError(f"{name}: expected a number or a 1-D array of numbers, got shape {array.shape}")
    return array.reshape(-1)


# ---------------------------------------------------------------- building


def build(points: ArrayLike, type: str = DEFAULTS["type"], ends: str = DEFAULTS["ends"],
          tension: float = DEFAULTS["tension"], alpha: float = DEFAULTS["alpha"],
          tangents: ArrayLike | None = None, knots: str = DEFAULTS["knots"]) -> Spline:
    """Build a curve through (or, for a B-spline, near) control points, as
    ``spline-cli convert`` does.

    Parameters
    ----------
    points : array_like, shape (n, dims)
        The control points, dims >= 2, every coordinate finite.
    type : str, default "cardinal"
        One of ``spline_cli.CURVE_TYPES`` (``spline-cli convert --help`` says what each is).
    ends : str, default "clamped"
        One of ``spline_cli.END_POLICIES``; not every type takes every policy.
    tension : float, default 0.0
        The cardinal tension: 0 is Catmull-Rom, 1 straight segments.
    alpha : float, default 0.5
        The Catmull-Rom knot exponent in [0, 1]: 0 uniform, 0.5 centripetal, 1 chordal.
    tangents : array_like, shape (n, dims), optional
        The tangent at each point; needed by (and only read by) ``hermite``.
    knots : {"uniform", "x"}, default "uniform"
        ``"x"`` puts the knots at the first coordinate (``--knots x``): the
        curve y(x) for data with uneven x, x strictly increasing, t = x
        (cardinal, hermite, linear, natural, monotone; hermite tangents are
        read as slopes dy/dx; closed means periodic, the last point repeating
        the first one's y).

    Returns
    -------
    Spline

    Raises
    ------
    DataError
        With the command line's message: an unknown type or end policy, an end
        policy the type does not take, too few points, a coordinate that is
        not a finite number, a tension or alpha out of range, hermite without
        tangents, monotone or ``knots="x"`` with x not increasing, ``knots="x"``
        for a type that has no knots to place (catmull-rom, bspline, polynomial).

    Examples
    --------
    >>> import spline_cli
    >>> points = [[0, 0], [1, 2], [3, 1], [4, 3]]
    >>> spline_cli.build(points, type="bspline", ends="clamped").sample(16).shape
    (81, 2)
    >>> spline_cli.build(points, type="hermite", tangents=[[1, 0]] * 4).segment_count
    3
    >>> series = spline_cli.build([[0, 1], [1, 3], [4, 2], [5, 0]], type="natural", knots="x")
    >>> series.breaks.tolist(), series.derivative(2.5).tolist()[0]
    ([0.0, 1.0, 4.0, 5.0], 1.0)
    """
    arguments = {"type": type, "ends": ends, "tension": tension, "alpha": alpha, "knots": knots}
    return _spline(_point_array(points, "points"), _tangent_array(tangents), arguments, {}, None)


@dataclass(frozen=True, eq=False)
class ControlPoints:
    """One curve of an input, as ``spline-cli`` reads it (what :func:`read` returns).

    Parameters
    ----------
    points : array_like, shape (n, dims)
        The control points (stored as a read-only float array).
    tangents : array_like, shape (n, dims), optional
        The tangents of a hermite curve (dx, dy columns, a JSON "tangents" list).
    id : str, int or float, optional
        The curve's id in the input (a ``curve`` or ``id`` column, a JSON
        ``"id"``); None when the input names none (the writers then number it).
    options : mapping, optional
        The curve's own settings in a JSON input (type, ends, tension, alpha,
        knots, samples): :meth:`build` follows them where its arguments do not say
        otherwise, as convert does.
    source : str
        The input's name, for messages.
    line : int, optional
        The input line where the curve starts.
    format : {"csv", "json", "svg", "geojson"}, optional
        The format it was read as; None when not read.  A curve read from an
        SVG has y pointing down, and :func:`write` draws it so by default.

    Examples
    --------
    >>> import spline_cli
    >>> [curve] = spline_cli.read(b'{"id": "a", "type": "linear", "points": [[0, 0], [1, 2], [3, 1]]}')
    >>> curve.id, dict(curve.options), curve.points.shape
    ('a', {'type': 'linear'}, (3, 2))
    >>> curve.build().type, curve.build(type="bspline").type
    ('linear', 'bspline')
    """

    points: Array
    tangents: Array | None = None
    id: str | int | float | None = None
    options: Mapping[str, Any] = field(default_factory=dict)
    source: str = "<input>"
    line: int | None = None
    format: str | None = None

    def __post_init__(self) -> None:
        points = np.array(self.points, dtype=float)
        points.setflags(write=False)
        object.__setattr__(self, "points", points)
        if self.tangents is not None:
            tangents = np.array(self.tangents, dtype=float)
            tangents.setflags(write=False)
            object.__setattr__(self, "tangents", tangents)
        object.__setattr__(self, "options", MappingProxyType(dict(self.options)))

    def build(self, type: str | None = None, ends: str | None = None, tension: float | None = None,
              alpha: float | None = None, samples: int | None = None, knots: str | None = None) -> Spline:
        """Build this curve with convert's precedence: the arguments given,
        then the curve's own ``options``, then ``spline_cli.DEFAULTS``.

        Parameters
        ----------
        type, ends, tension, alpha, knots : optional
            As for :func:`build`; None: the curve's own, else the default.
        samples : int, optional
            The spline's ``samples`` (N of ``sample()`` and ``write``); None:
            the curve's own ``"samples"``, else ``DEFAULTS["samples"]``.

        Returns
        -------
        Spline

        Raises
        ------
        DataError
            As :func:`build`, and for a bad option of the curve's own, the
            message naming the input and line.

        Examples
        --------
        >>> import spline_cli
        >>> [curve] = spline_cli.read(b'{"points": [[0, 0], [1, 2], [3, 1], [4, 3]], "samples": 4}')
        >>> spline = curve.build(ends="open")
        >>> spline.type, spline.ends, spline.samples, spline.segment_count
        ('cardinal', 'open', 4, 1)
        """
        given = {name: value for name, value in
                 (("type", type), ("ends", ends), ("tension", tension), ("alpha", alpha), ("samples", samples),
                  ("knots", knots))
                 if value is not None}
        try:
            return _spline(_point_array(self.points, "points"), _tangent_array(self.tangents), given,
                           dict(self.options), self.id, self.source, self.format)
        except DataError as error:
            raise error.located(self.source, self.line) from None


def _spline(points: np.ndarray, tangents: np.ndarray | None, given: dict[str, Any], own: dict[str, Any],
            curve_id: Any, source: str = "<input>", input_format: str | None = None) -> Spline:
    """The spline of these points: ``given`` checked as a JSON curve's own
    options are, then convert's precedence over ``own`` and DEFAULTS."""
    given = {name: _number(value, name) for name, value in given.items()}
    defaults = ConvertOptions(settings=dict(DEFAULTS))
    resolve(ControlCurve(points, options=given), defaults)  # only to check them, with convert's messages
    control = ControlCurve(points, tangents, curve_id, own, source, input_format=input_format)
    spec, samples = resolve(control, ConvertOptions(settings={**DEFAULTS, **given}, explicit=frozenset(given)))
    return Spline(control, spec, samples)


def _number(value: Any, name: str) -> Any:
    """numpy and other numbers as the float or int a JSON option would be."""
    if isinstance(value, bool) or not isinstance(value, numbers.Number):
        return value
    if name == "samples" and isinstance(value, numbers.Integral):
        return int(value)
    if name in ("tension", "alpha") and isinstance(value, numbers.Real):
        return float(value)
    return value


def _point_array(value: ArrayLike, name: str) -> np.ndarray:
    """Points or tangents as a read-only (n, dims) float array of finite numbers."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise DataError(f"{name}: expected an array of numbers of shape (n, dims)") from None
    if array.ndim != 2:
        raise DataError(f"{name}: expected an array of shape (n, dims), got shape {array.shape}")
    if array.shape[1] < 2:
        raise DataError(f"{name}: need at least 2 coordinates per point (x, y)")
    finite = np.isfinite(array).all(axis=1)
    if not finite.all():
        row = int(np.flatnonzero(~finite)[0])
        raise DataError(f"{name}[{row}]: not a finite number: {array[row].tolist()}")
    array.setflags(write=False)
    return array


def _tangent_array(value: ArrayLike | None) -> np.ndarray | None:
    return None if value is None else _point_array(value, "tangents")


def _whole(value: Any, name: str, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise DataError(f"{name}: expected a whole number >= {low}, got {shown(value)}")
    return int(value)


def _positive(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value <= 0:
        raise DataError(f"{name}: expected a finite number > 0, got {shown(value)}")
    return float(value)


# ---------------------------------------------------------------- files


def read(source: str | os.PathLike[str] | bytes, format: str | None = None, *,
         hermite: bool = False, columns: str | Sequence[str | int] | None = None,
         tangent_columns: str | Sequence[str | int] | None = None,
         id_column: str | int | None = None) -> list[ControlPoints]:
    """Read the control curves of an input, as ``spline-cli convert`` reads them.

    Parameters
    ----------
    source : str, path-like or bytes
        A file name (``"-"``: standard input), or the input itself as bytes.
    format : {"csv", "json", "svg", "geojson"}, optional
        Default: from the file's extension, else told from the first bytes
        (``--from``).  CSV also means TSV, semicolon and whitespace tables.
    hermite : bool, default False
        Read a table without a header as coordinates then as many tangent
        columns (as ``--type hermite`` does); a header's dx, dy are always tangents.
    columns : str or sequence of str and int, optional
        The coordinate columns (``--columns``): header names or JSON keys
        (any case), or column numbers counting from 1, as ``"year,mean"``,
        ``["x (mm)", "y (mm)"]`` or ``[3, 4]``.  Default: x, y (z) by name,
        or every column of a table without a header.
    tangent_columns : str or sequence of str and int, optional
        The tangent columns (``--tangent-columns``), as many as the
        coordinates, or ``"none"``.  Default: dx, dy (dz) by name.
    id_column : str or int, optional
        The column whose value names each row's curve (``--id-column``), or
        ``"none"``.  Default: a ``curve`` or ``id`` column.

    Returns
    -------
    list of ControlPoints
        The curves in input order.  What the command line would print as a
        warning (an unknown JSON key, an SVG element skipped) is a UserWarning.

    Raises
    ------
    DataError
        For a file that cannot be read or bad data, the message naming the
        input, the line and column (tables, XML) or the JSON path.

    Examples
    --------
    >>> import spline_cli
    >>> curves = spline_cli.read(b"curve,x,y\\na,0,0\\na,1,2\\nb,5,5\\nb,6,4\\nb,7,5\\n")
    >>> [(curve.id, curve.points.shape) for curve in curves]
    [('a', (2, 2)), ('b', (3, 2))]
    >>> [curve] = spline_cli.read(b"year,mean,unc\\n1959,315.98,0.12\\n1960,316.91,0.12\\n", columns="year,mean")
    >>> curve.points.tolist()
    [[1959.0, 315.98], [1960.0, 316.91]]
    """
    from spline_cli.common.columns import column_choice
    from spline_cli.readers.files import parse_bytes, read_curves

    if format is not None and format not in INPUT_FORMATS:
        raise DataError(f"unknown input format {shown(format)} (one of {', '.join(INPUT_FORMATS)})")
    try:
        choice = column_choice(columns, tangent_columns, id_column)
    except ValueError as error:
        raise DataError(str(error)) from None
    messages: list[str] = []
    if isinstance(source, (bytes, bytearray, memoryview)):
        curves = parse_bytes(bytes(source), "<bytes>", format, hermite, messages.append, columns=choice)
    else:
        curves = read_curves(os.fspath(source), format, hermite, messages.append, columns=choice)
    for message in messages:
        warnings.warn(message, UserWarning, stacklevel=2)
    return [ControlPoints(np.asarray(curve.points, dtype=float),
                          None if curve.tangents is None else np.asarray(curve.tangents, dtype=float),
                          curve.curve_id, curve.options, curve.source, curve.line, curve.input_format)
            for curve in curves]


def write(target: str | os.PathLike[str] | BinaryIO, curves: Spline | ArrayLike | Iterable[Spline | ArrayLike],
          format: str | None = None, *, n: int | None = None, precision: int | None = None,
          ids: Sequence[str | int | float] | None = None, **svg: Any) -> None:
    """Write curves as CSV, JSON, SVG or PNG, byte for byte as ``spline-cli convert`` writes them.

    A file is written atomically: to a temporary file beside it, renamed over
    it only when complete, so a failure leaves no partial file.

    Parameters
    ----------
    target : str, path-like or binary stream
        The output file (``"-"``: standard output), or a stream open for
        writing bytes (written in place).
    curves : Spline, array_like of shape (m, dims), or a list of them
        Splines are sampled by the S*N+1 rule (``n``, else each one's
        ``samples``) and carry what SVG's path style and overlays need;
        arrays are samples already made (by ``sample_spacing``, say).
    format : {"csv", "json", "svg", "png"}, optional
        Default: from the file's extension (``.csv .json .svg .png``); csv
        for a stream, standard output and a name without an extension; any
        other extension is a DataError (``--to``).
    n : int, optional
        Samples per segment of every Spline, instead of its ``samples``.
    precision : int, optional
        Round to this many digits after the decimal point (0 .. 17); default
        the shortest text that reads back as the same number.
    ids : sequence, optional
        One id (string or number) per curve; default the id each Spline was
        read with, else its position.  CSV writes a ``curve`` column when
        there are several curves.
    **svg
        For SVG and PNG, convert's drawing options: ``y_up`` (True: up,
        False: down; None or ``"auto"``, the default: down when every curve
        is a Spline read from an SVG, else up, as convert draws its inputs;
        arrays of samples carry no source and count as up), ``aspect``
        (``"equal"`` or ``"fill"``, which needs ``width`` and ``height``),
        ``show`` (overlays from ``"control,points,tangents,joints,curvature"``,
        a string or a sequence; control and points need Splines), ``style``
        (``"polyline"`` or ``"path"``), ``stroke`` and ``background``
        (colours), ``stroke_width`` (float), ``width`` and ``height`` (pixels).

    Raises
    ------
    DataError
        For bad arguments, curves of different numbers of coordinates, a
        file that cannot be written.

    Examples
    --------
    >>> import io, spline_cli
    >>> spline = spline_cli.build([[0, 0], [1, 1], [2, 0]], type="linear")
    >>> stream = io.BytesIO()
    >>> spline_cli.write(stream, spline, "csv", n=2)
    >>> print(stream.getvalue().decode(), end="")
    x,y
    0.0,0.0
    0.5,0.5
    1.0,1.0
    1.5,0.5
    2.0,0.0
    """
    from spline_cli.writers.atomic import atomic_output

    stream = target if hasattr(target, "write") else None
    path = None if stream is not None else os.fspath(target)
    if format is None:
        try:
            format = output_format_of(path)
        except ValueError as error:
            raise DataError(f"{error}; or pass format= one of {', '.join(CONVERT_FORMATS)}") from None
    if format not in CONVERT_FORMATS:
        raise DataError(f"unknown output format {shown(format)} (one of {', '.join(CONVERT_FORMATS)})")
    items = [curves] if isinstance(curves, (Spline, np.ndarray)) else list(curves)
    if not items:
        raise DataError("no curves to write")
    if ids is not None and len(ids) != len(items):
        raise DataError(f"ids: {len(ids)} ids for {len(items)} curves")
    if n is not None:
        n = _whole(n, "n")
    if precision is not None and (isinstance(precision, bool) or not isinstance(precision, numbers.Integral)
                                  or not 0 <= precision <= 17):
        raise DataError(f"precision: expected a whole number from 0 to 17, got {shown(precision)}")
    options = _svg_options(svg, format)
    sampled = [_sampled(item, index if ids is None else ids[index], ids is not None, n)
               for index, item in enumerate(items)]
    dims = sorted({curve.dims for curve in sampled})
    if len(dims) > 1:
        raise DataError(f"curves have different numbers of coordinates ({', '.join(map(str, dims))})")
    if set(options.show) & {"control", "points"} and not all(isinstance(item, Spline) for item in items):
        raise DataError("show: the control and points overlays need Splines, not samples")
    convert_options = ConvertOptions(precision=None if precision is None else int(precision), svg=options)
    if stream is not None:
        write_sampled(stream, sampled, format, convert_options)
        return
    with atomic_output(path) as output:
        write_sampled(output, sampled, format, convert_options)


def _sampled(item: Any, index: Any, named: bool, n: int | None) -> SampledCurve:
    """What a writer needs of one Spline (sampled a chunk at a time, as convert does) or one array of samples."""
    if isinstance(item, Spline):
        label = index if named or item.id is None else item.id
        count = n or item.samples
        return SampledCurve(label, partial(sample_blocks, item._plan, count), item.control_points, item.dims,
                            item.closed, item.segment_count * count + 1, plan=item._plan,
                            samples_per_segment=count, y_down=item._control.input_format in Y_DOWN_FORMATS)
    points = _point_array(item, f"curves[{index}]" if not named else f"curve {shown(index)}")
    return SampledCurve(index, lambda: iter((points,)), points, points.shape[1], count=points.shape[0])


def _svg_options(given: dict[str, Any], fmt: str) -> SvgOptions:
    """The SVG options of ``write``, checked as convert's options are."""
    from spline_cli.writers.colors import parse_color

    unknown = sorted(set(given) - set(SVG_KEYWORDS))
    if unknown:
        raise TypeError(f"write() got an unexpected keyword argument {unknown[0]!r}")
    if given and fmt not in DRAWING_FORMATS:
        raise DataError(f"{', '.join(sorted(given))}: SVG options, but the format is {fmt}")
    options = dict(given)
    if "show" in options:
        show = options["show"]
        names = tuple(name.strip() for name in show.split(",") if name.strip()) if isinstance(show, str) \
            else tuple(show)
        for name in names:
            if name not in OVERLAYS:
                raise DataError(f"show: unknown overlay {shown(name)} (choose from {', '.join(OVERLAYS)})")
        options["show"] = names
    if "style" in options and options["style"] not in SVG_STYLES:
        raise DataError(f"style: expected one of {', '.join(SVG_STYLES)}, got {shown(options['style'])}")
    for name in ("stroke", "background"):
        if options.get(name) is not None:
            try:
                options[name] = parse_color(options[name])
            except ValueError as error:
                raise DataError(f"{name}: {error}") from None
    if options.get("stroke_width") is not None:
        width = options["stroke_width"]
        if isinstance(width, bool) or not isinstance(width, numbers.Real) or not math.isfinite(width) or width < 0:
            raise DataError(f"stroke_width: expected a finite number >= 0, got {shown(width)}")
        options["stroke_width"] = float(width)
    for name in ("width", "height"):
        if options.get(name) is not None:
            options[name] = _whole(options[name], name)
            if options[name] > PIXELS_RANGE[1]:
                raise DataError(f"{name}: at most {PIXELS_RANGE[1]:,} pixels, got {shown(options[name])}")
    if "y_up" in options:
        y_up = options["y_up"]
        if y_up is None or (isinstance(y_up, str) and y_up == "auto"):
            options["y_up"] = None
        elif isinstance(y_up, (bool, np.bool_)):
            options["y_up"] = bool(y_up)
        else:
            raise DataError(f"y_up: expected True, False, None or 'auto', got {shown(y_up)}")
    if "aspect" in options and options["aspect"] not in ASPECTS:
        raise DataError(f"aspect: expected one of {', '.join(ASPECTS)}, got {shown(options['aspect'])}")
    if options.get("aspect") == "fill":
        if options.get("width") is None or options.get("height") is None:
            raise DataError("aspect: 'fill' needs both width and height (the size to fill)")
        if "curvature" in options.get("show", ()):
            raise DataError("show: the curvature comb needs aspect 'equal': unequal x and y scales change the"
                            " curvature that a picture shows")
    return SvgOptions(**options)
