"""One input curve as the readers deliver it: points, tangents, options."""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class ControlCurve:
    """One input curve as read from a file.

    points: (n, dims) float array; tangents: (n, dims) or None.
    curve_id: the id from the input (``curve``/``id`` column or JSON ``id``),
    or None when the input names none (the writer then uses the position).
    options: per-curve options from JSON (type, tension, alpha, ends, samples).
    source: the file name for messages (``<stdin>`` for standard input);
    line: the input line where the curve starts, when there is one;
    point_lines: the input line of every point, as runs of consecutive
    lines: (indices of the first point of each run, the line it is on),
    two ascending lists; None where the input has no lines per point.
    input_format: the format it was read as (csv, json, svg, geojson; a
    GeoJSON object in a .json file is json), None when not read from an input
    (an SVG drawing's y axis points down: common.names.Y_DOWN_FORMATS).
    """

    points: np.ndarray
    tangents: np.ndarray | None = None
    curve_id: Any = None
    options: dict[str, Any] = field(default_factory=dict)
    source: str = "<input>"
    line: int | None = None
    point_lines: tuple[list[int], list[int]] | None = None
    input_format: str | None = None

    @property
    def dims(self) -> int:
        return int(self.points.shape[1])

    def line_of(self, index: int) -> int | None:
        """The input line of point ``index``, else the line where the curve starts (or None)."""
        if not self.point_lines or not self.point_lines[0]:
            return self.line
        starts, lines = self.point_lines
        run = bisect_right(starts, index) - 1
        if run < 0:
            return self.line
        return lines[run] + (index - starts[run])
