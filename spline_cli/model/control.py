"""One input curve as the readers deliver it: points, tangents, options
(ControlCurve); many curves of a table as arrays (ControlBatch), in a
sequence that makes them ControlCurves one at a time (ControlCurves)."""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Iterator, Sequence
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


@dataclass
class ControlBatch:
    """Many curves of one table held as arrays, not as a ControlCurve each
    (a million two-point curves would be a million Python objects).

    points: (total, dims) every curve's points end to end; tangents: the
    same rows of tangents, or None; starts: (curves + 1,) where each curve's
    points begin (the last entry: total); lines: (curves,) the input line of
    each curve's first point (its points are on consecutive lines); source,
    input_format as ControlCurve's.  The curves have no ids and no options
    of their own (a table without an id column).
    """

    points: np.ndarray
    tangents: np.ndarray | None
    starts: np.ndarray
    lines: np.ndarray
    source: str = "<input>"
    input_format: str | None = None

    def __len__(self) -> int:
        return int(self.starts.shape[0]) - 1

    def curve(self, index: int) -> ControlCurve:
        """Curve ``index`` as a ControlCurve of its own (views of the arrays)."""
        first, stop = int(self.starts[index]), int(self.starts[index + 1])
        line = int(self.lines[index])
        return ControlCurve(self.points[first:stop], None if self.tangents is None else self.tangents[first:stop],
                            source=self.source, line=line, point_lines=([0], [line]),
                            input_format=self.input_format)


class ControlCurves(Sequence):
    """The curves of one or more inputs in order, some held as ControlBatch
    arrays and made into ControlCurves only when asked for, one at a time
    (indexing, iterating); ``parts()`` gives the ControlCurves and batches
    themselves, for the conversion of many small curves at once."""

    def __init__(self, parts: list[ControlCurve | ControlBatch] | None = None) -> None:
        self._parts: list[ControlCurve | ControlBatch] = []
        self._ends: list[int] = []
        for part in parts or []:
            self.append(part)

    def append(self, part: ControlCurve | ControlBatch) -> None:
        size = len(part) if isinstance(part, ControlBatch) else 1
        if size:
            self._parts.append(part)
            self._ends.append((self._ends[-1] if self._ends else 0) + size)

    def extend(self, curves: Any) -> None:
        for part in (curves.parts() if isinstance(curves, ControlCurves) else curves):
            self.append(part)

    def parts(self) -> list[ControlCurve | ControlBatch]:
        return list(self._parts)

    def __len__(self) -> int:
        return self._ends[-1] if self._ends else 0

    def __getitem__(self, index: Any) -> Any:
        if isinstance(index, slice):
            return [self[position] for position in range(*index.indices(len(self)))]
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError("curve index out of range")
        part_index = bisect_right(self._ends, index)
        part = self._parts[part_index]
        if isinstance(part, ControlBatch):
            return part.curve(index - (self._ends[part_index - 1] if part_index else 0))
        return part

    def __iter__(self) -> Iterator[ControlCurve]:
        for part in self._parts:
            if isinstance(part, ControlBatch):
                for index in range(len(part)):
                    yield part.curve(index)
            else:
                yield part
