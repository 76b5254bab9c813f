"""One input curve as the readers deliver it: points, tangents, options."""

from __future__ import annotations

from array import array
from bisect import bisect_right
from dataclasses import dataclass, field
from typing import Any

import numpy as np


class PointLines:
    """The input line of each point of a curve, kept as runs of consecutive
    lines (a run per block of a plain table, so a few numbers for millions
    of points): point ``starts[r] + j`` is on line ``lines[r] + j`` until
    the next run starts."""

    def __init__(self) -> None:
        self.starts = array("q")
        self.lines = array("q")
        self._follows: tuple[int, int] | None = None  # (point, line) that would continue the last run

    def add(self, point: int, line: int, count: int = 1) -> None:
        """Points ``point`` .. ``point + count - 1`` are on lines ``line`` .. ``line + count - 1``."""
        if self._follows != (point, line):
            self.starts.append(point)
            self.lines.append(line)
        self._follows = (point + count, line + count)

    def line(self, point: int) -> int | None:
        """The line of point ``point`` (counting from 0), None before the first run."""
        run = bisect_right(self.starts, point) - 1
        return None if run < 0 else self.lines[run] + point - self.starts[run]


@dataclass
class ControlCurve:
    """One input curve as read from a file.

    points: (n, dims) float array; tangents: (n, dims) or None.
    curve_id: the id from the input (``curve``/``id`` column or JSON ``id``),
    or None when the input names none (the writer then uses the position).
    options: per-curve options from JSON (type, tension, alpha, ends, samples).
    source: the file name for messages (``<stdin>`` for standard input);
    line: the input line where the curve starts, when there is one;
    point_lines: the line of each point, when the input has lines per point (CSV).
    """

    points: np.ndarray
    tangents: np.ndarray | None = None
    curve_id: Any = None
    options: dict[str, Any] = field(default_factory=dict)
    source: str = "<input>"
    line: int | None = None
    point_lines: PointLines | None = None

    def line_of(self, point: int) -> int | None:
        """The input line of point ``point`` (counting from 0), else the curve's own line."""
        line = self.point_lines.line(point) if self.point_lines is not None else None
        return self.line if line is None else line

    @property
    def dims(self) -> int:
        return int(self.points.shape[1])
