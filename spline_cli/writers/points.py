"""Control points as a file that reads back as the same curve: a fit's
joints with the tangent leaving and the tangent arriving at each one
(``spline-cli fit --to points``), which ``convert --type hermite`` and
``info --type hermite`` read (columns dx_in, dy_in; JSON "tangents_in").

CSV: ``x,y,dx,dy,dx_in,dy_in`` (z, dz, dz_in in 3-D), a leading ``curve``
column with several curves; a closed curve repeats its first joint at the
end, so that the default end policy draws the same loop.  JSON: one object
per curve with its id, ``"type": "hermite"`` and its end policy, the
points, "tangents" and "tangents_in".  Numbers round-trip exactly unless
rounded (--precision).
"""

from __future__ import annotations

from typing import BinaryIO

import numpy as np
import orjson

from spline_cli.common.names import coordinate_names
from spline_cli.model.control import ControlCurve
from spline_cli.writers.numbers import format_rows, prepare
from spline_cli.writers.sampled import csv_field, json_scalar

_NUMPY = orjson.OPT_SERIALIZE_NUMPY


def _columns(curve: ControlCurve) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points, leaving, arriving), each (n, dims); a closed curve's first row repeated at its end."""
    dims = curve.dims
    points = np.asarray(curve.points, dtype=float)
    tangents = np.asarray(curve.tangents, dtype=float)
    leaving, arriving = tangents[:, :dims], tangents[:, dims:] if tangents.shape[1] > dims else tangents
    return points, leaving, arriving


def write_points_csv(stream: BinaryIO, curves: list[ControlCurve], precision: int | None = None) -> None:
    """The curves' control points and both tangents as CSV."""
    labelled = len(curves) > 1
    names = coordinate_names(curves[0].dims)
    header = [*(["curve"] if labelled else []), *names, *(f"d{name}" for name in names),
              *(f"d{name}_in" for name in names)]
    prefixes = [(csv_field(_label(curve, index)) + ",").encode() if labelled else b""
                for index, curve in enumerate(curves)]
    stream.write((",".join(header) + "\n").encode())
    for curve, prefix in zip(curves, prefixes, strict=True):
        points, leaving, arriving = _columns(curve)
        rows = np.concatenate([points, leaving, arriving], axis=1)
        if curve.options.get("ends") == "closed":
            # the loop back to the first joint, arriving with its own incoming tangent
            rows = np.concatenate([rows, rows[:1]])
        stream.write(format_rows(rows, precision, prefix=prefix))


def write_points_json(stream: BinaryIO, curves: list[ControlCurve], precision: int | None = None) -> None:
    """The curves as JSON curve objects of type hermite with both tangents."""
    stream.write(b'{"curves": [\n')
    for index, curve in enumerate(curves):
        points, leaving, arriving = _columns(curve)
        parts = [b'{"id": ' + json_scalar(_label(curve, index)), b'"type": "hermite"',
                 b'"ends": ' + orjson.dumps(curve.options.get("ends", "clamped"))]
        for key, values in (("points", points), ("tangents", leaving), ("tangents_in", arriving)):
            parts.append(f'"{key}": '.encode() + orjson.dumps(prepare(values, precision), option=_NUMPY))
        stream.write(b",\n ".join(parts) + (b"},\n" if index + 1 < len(curves) else b"}\n"))
    stream.write(b"]}\n")


def _label(curve: ControlCurve, index: int) -> object:
    return curve.curve_id if curve.curve_id is not None else index
