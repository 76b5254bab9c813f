"""Outlines in: SVG number lists and path data as runs of straight
segments, and the rule that closes an outline (SVG polygons and closed
subpaths, GeoJSON rings alike).

Numbers follow the SVG 1.1 path grammar: "1.5.5" is 1.5 then .5, "1-2" is
1 then -2, commas and whitespace separate.  A list is cut at its separators
in one call and each number read by float() (correctly rounded); only the
grammar's compact forms, and text to be reported, go through the
regular-expression tokenizer.  A path is read one command at a time, its
relative coordinates added up in order in Python floats.

A path's curved segments (C S Q T A) have no control points: they are
counted and skipped, and they break the subpath, so that the straight runs
on either side become curves of their own (a curve is never bridged by an
invented chord).  What a browser draws as a straight line is read as one:
an arc with a zero radius (SVG 1.1, F.6.2) and a cubic or quadratic whose
control points lie on the chord between its ends.  An arc whose ends
coincide draws nothing and is dropped (F.6.2).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from spline_cli.common.errors import DataError, shortened

#: Makes the DataError of a message about the attribute being read.
Fail = Callable[[str], DataError]

#: An SVG number (SVG 1.1 path grammar): ASCII digits only (Python's \d
#: would take "٣" for 3).  Atomic: a number is never split into two
#: shorter ones to make a list match, so checking a list cannot backtrack.
NUMBER = r"(?>[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)"
_NUMBER = re.compile(NUMBER)
#: Separators: commas and XML whitespace.
_SEPARATOR = r"[\x20\t\n\r,]*+"
#: A character that is neither a digit, a sign, a point, an exponent nor a separator.
_NOT_NUMERIC = re.compile(r"[^0-9eE+\-.,\x20\t\n\r]")
_NUMBER_LIST = re.compile(r"(?:" + _SEPARATOR + NUMBER + r")*+" + _SEPARATOR)
_NUMBER_TOKEN = re.compile(_SEPARATOR + "(" + NUMBER + ")")
_BLANK = re.compile(_SEPARATOR)
#: Path data cut at its command letters ('e' and 'E' belong to numbers).
_COMMAND_SPLIT = re.compile(r"([A-DF-Za-df-z])")
#: One arc's arguments: the two flags are single digits and need no separator ("a1 1 0 0110 10").
_FLAG = _SEPARATOR + "([01])"
_ARGUMENT = _SEPARATOR + "(" + NUMBER + ")"
_ARC = re.compile(_ARGUMENT * 3 + _FLAG * 2 + _ARGUMENT * 2)
#: How many numbers one segment of each command takes.
ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "Z": 0, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7}


#: A longer plain list is read this many characters at a time, into an
#: array: its Python floats and strings take some 20 bytes per character.
LIST_WINDOW = 1 << 16
_SEPARATORS = " ,\t\n\r"


def number_list(text: str, fail: Fail, what: str) -> np.ndarray:
    """The numbers of a list separated by whitespace and/or commas, as a 1-D
    float array; ``what`` names the attribute in messages."""
    if len(text) > LIST_WINDOW and _NOT_NUMERIC.search(text) is None:
        values = _windowed_numbers(text)
        if values is not None:
            return values
    return np.array(_numbers(text, fail, what), dtype=float)


def _windowed_numbers(text: str) -> np.ndarray | None:
    """A long plain list read a window at a time, each cut at a separator:
    the floats _numbers gives, or None if it needs _numbers' tokenizer or
    its messages (compact forms, numbers out of range)."""
    parts = []
    start = 0
    while start < len(text):
        stop = min(len(text), start + LIST_WINDOW)
        while stop < len(text) and text[stop] not in _SEPARATORS:
            stop += 1
        try:
            part = np.array(list(map(float, text[start:stop].replace(",", " ").split())), dtype=float)
        except ValueError:
            return None
        if not np.isfinite(part).all():
            return None
        parts.append(part)
        start = stop
    return np.concatenate(parts) if parts else np.empty(0)


def _numbers(text: str, fail: Fail, what: str, offset: int = 0) -> list[float]:
    """The numbers of a list as Python floats, each read by float() (correctly
    rounded).  Plain lists are split at their separators; the compact forms
    of the grammar ("1-2", "1.5.5") go through the tokenizer.  ``offset``:
    where ``text`` starts in the attribute, for messages."""
    values = None
    if _NOT_NUMERIC.search(text) is None:
        try:
            values = list(map(float, text.replace(",", " ").split()))
        except ValueError:
            pass  # compact numbers: tokenize
    if values is None:
        if _NUMBER_LIST.fullmatch(text) is None:
            position = _junk_at(text)
            if what == "d":
                raise fail(f"d: unexpected {text[position]!r} at character {offset + position + 1}")
            raise fail(f"{what}: not a number at character {offset + position + 1}:"
                       f" {text[position:position + 20]!r}")
        values = list(map(float, _NUMBER.findall(text)))
    if not all(map(math.isfinite, values)):
        token = next(token for token in _NUMBER.findall(text) if not math.isfinite(float(token)))
        raise fail(f"{what}: number out of range for double precision: {shortened(token)}")
    return values


def _junk_at(text: str, start: int = 0) -> int:
    """Where the first character that is neither a number nor a separator is."""
    position = start
    while True:
        match = _NUMBER_TOKEN.match(text, position)
        if match is None:
            return _BLANK.match(text, position).end()
        position = match.end()


def point_pairs(text: str, fail: Fail) -> np.ndarray:
    """A ``points`` attribute as (n, 2) floats."""
    values = number_list(text, fail, "points")
    if len(values) % 2:
        raise fail(f"points: an odd count of numbers ({len(values)}): x and y come in pairs")
    return values.reshape(-1, 2)


def closed_outline(points: np.ndarray, closed: bool) -> tuple[np.ndarray, bool] | None:
    """An outline's points as a curve reads them: a closed outline drops
    every repeat of its first point at the end (``M p0 L p1 L p2 L p0 L p0
    Z`` is the loop p0 p1 p2: closing it again would add zero-length
    segments), and one with fewer than 3 points left is open (the way back
    retraces its only segment).  None when fewer than 2 points are left.
    Repeats elsewhere are the data's own (a doubled B-spline control point
    is a sharper corner) and are kept."""
    if closed and len(points) > 1:
        equal = (points == points[0]).all(axis=1)
        keep = len(points)
        while keep > 1 and equal[keep - 1]:
            keep -= 1
        points = points[:keep]
        closed = len(points) >= 3
    if len(points) < 2:
        return None
    return points, closed


@dataclass
class PathOutlines:
    """A path's straight runs ((n, 2) points, closed) in drawing order, and
    the count of curved segments skipped."""

    runs: list[tuple[np.ndarray, bool]] = field(default_factory=list)
    curved: int = 0


Point = tuple[float, float]


class _Subpath:
    """The straight runs of one subpath while it is read (lists of points);
    a curved segment ends the current run."""

    def __init__(self, start: Point) -> None:
        self.start = start
        self.done: list[list[Point]] = []
        self.run: list[Point] | None = None
        self.broken = False  # a curved segment came between its runs

    def line_to(self, current: Point, target: Point) -> None:
        if self.run is None:
            self.run = [current]
        self.run.append(target)

    def curve(self) -> None:
        self.broken = True
        if self.run is not None:
            self.done.append(self.run)
            self.run = None

    def finish(self, closed: bool, current: Point) -> list[tuple[np.ndarray, bool]]:
        """The subpath's runs as (points, closed); ``closed`` for Z, which
        draws a straight line from ``current`` back to the start."""
        if closed and self.broken and current != self.start:
            self.line_to(current, self.start)
        runs = self.done + ([self.run] if self.run is not None else [])
        if closed and self.broken and len(runs) > 1 and runs[0][0] == self.start == runs[-1][-1]:
            # the way back to the start and the first run meet there: one polyline through it
            runs = [runs[-1] + runs[0][1:]] + runs[1:-1]
        closed = closed and not self.broken
        return [(np.array(run, dtype=float), closed) for run in runs]


def path_outlines(text: str, fail: Fail) -> PathOutlines:
    """The straight runs of path data (SVG 1.1, 8.3): numbers after a
    command repeat it (after a moveto they are linetos), lower-case commands
    are relative to the current point, Z returns to the subpath's start, and
    a command after Z without a moveto starts a new subpath there.  A moveto
    alone draws nothing.  Curved segments are counted, and end a run.
    Relative coordinates add up from the current point one segment at a
    time, in Python floats (the same digits as any reader that follows the
    grammar step by step)."""
    parts = _COMMAND_SPLIT.split(text)
    if _BLANK.fullmatch(parts[0]) is None:
        kind = "a number" if _NUMBER_TOKEN.match(parts[0]) else repr(parts[0].strip()[:1])
        raise fail(f"d: path data must start with a moveto 'M', not {kind}")
    result = PathOutlines()
    subpath: _Subpath | None = None
    x = y = 0.0
    start = (0.0, 0.0)
    offset = len(parts[0])
    for index in range(1, len(parts), 2):
        command, arguments = parts[index], parts[index + 1]
        at = offset + 1  # the command's position, counting from 1
        offset += 1 + len(arguments)
        upper = command.upper()
        if upper not in ARITY:
            raise fail(f"d: unknown path command {command!r} at character {at}")
        if index == 1 and upper != "M":
            raise fail(f"d: path data must start with a moveto 'M', not {command!r}")
        if upper == "Z":
            if _BLANK.fullmatch(arguments) is None:
                raise fail(f"d: a number after {command!r} at character {at + 1 + _BLANK.match(arguments).end()}:"
                           " start a new subpath with 'M'")
            if subpath is not None:
                result.runs.extend(subpath.finish(True, (x, y)))
            subpath = None
            x, y = start
            continue
        if upper == "A":
            values = _arc_numbers(arguments, fail, command, at)
        else:
            values = _numbers(arguments, fail, "d", at)
        arity = ARITY[upper]
        if not values or len(values) % arity:
            raise fail(f"d: {command!r} needs {arity} number{'s' if arity > 1 else ''} at character {at}")
        relative = command.islower()
        first = 0
        if upper == "M":
            if subpath is not None:
                result.runs.extend(subpath.finish(False, (x, y)))
            if relative:
                x, y = x + values[0], y + values[1]
            else:
                x, y = values[0], values[1]
            start = (x, y)
            subpath = _Subpath(start)
            first, upper = 2, "L"  # numbers after a moveto are linetos
            if len(values) == 2:
                continue
        if subpath is None:  # after Z: a new subpath from the closed one's start
            subpath = _Subpath(start)
        if upper in "LHV":
            x, y = _straight(upper, relative, values, first, (x, y), subpath)
        else:
            x, y = _curves(upper, relative, values, (x, y), subpath, result)
    if subpath is not None:
        result.runs.extend(subpath.finish(False, (x, y)))
    return result


def _arc_numbers(arguments: str, fail: Fail, command: str, at: int) -> list[float]:
    """An arc command's numbers, 7 per arc; its flags need no separator."""
    values: list[float] = []
    position = 0
    while True:
        match = _ARC.match(arguments, position)
        if match is None:
            break
        values.extend(float(number) for number in match.groups())
        position = match.end()
    rest = _BLANK.match(arguments, position).end()
    if rest != len(arguments):
        if _NUMBER_TOKEN.match(arguments, rest) is not None:
            raise fail(f"d: {command!r} needs 7 numbers (two of them flags, 0 or 1) at character {at}")
        raise fail(f"d: unexpected {arguments[rest]!r} at character {at + rest + 1}")
    if not all(map(math.isfinite, values)):
        raise fail("d: number out of range for double precision in an arc")
    return values


def _straight(upper: str, relative: bool, values: list[float], first: int, current: Point,
              subpath: _Subpath) -> Point:
    """Follow a run of L, H or V segments from ``values[first:]``; returns the current point after it."""
    x, y = current
    if subpath.run is None:
        subpath.run = [current]
    run = subpath.run
    if upper == "L":
        for index in range(first, len(values), 2):
            if relative:
                x, y = x + values[index], y + values[index + 1]
            else:
                x, y = values[index], values[index + 1]
            run.append((x, y))
    elif upper == "H":
        for value in values:
            x = x + value if relative else value
            run.append((x, y))
    else:
        for value in values:
            y = y + value if relative else value
            run.append((x, y))
    return x, y


def _curves(upper: str, relative: bool, values: list[float], current: Point, subpath: _Subpath,
            result: PathOutlines) -> Point:
    """Follow a run of curved segments: each is skipped and counted, unless
    a browser draws it as a straight line (then it extends the run).
    Returns the current point after the run."""
    arity = ARITY[upper]
    x, y = current
    for index in range(0, len(values), arity):
        segment = values[index:index + arity]
        end = (x + segment[-2], y + segment[-1]) if relative else (segment[-2], segment[-1])
        straight = _drawn_straight(upper, relative, segment, (x, y), end)
        if straight is None:  # an arc between equal points draws nothing
            pass
        elif straight:
            subpath.line_to((x, y), end)
        else:
            result.curved += 1
            subpath.curve()
        x, y = end
    return x, y


def _drawn_straight(upper: str, relative: bool, segment: list[float], start: Point, end: Point) -> bool | None:
    """Whether a browser draws this curved segment as the straight line from
    ``start`` to ``end``; None when it draws nothing at all."""
    if upper == "A":
        if end == start:
            return None  # F.6.2: the arc is omitted
        return segment[0] == 0 or segment[1] == 0  # F.6.2: a zero radius is a straight line
    if upper not in "CQ":
        return False  # S and T reflect the previous control point: taken as curved
    chord_x, chord_y = end[0] - start[0], end[1] - start[1]
    length = chord_x * chord_x + chord_y * chord_y
    if length == 0:
        return False
    for index in range(0, len(segment) - 2, 2):
        dx, dy = segment[index], segment[index + 1]
        if not relative:
            dx, dy = dx - start[0], dy - start[1]
        along = dx * chord_x + dy * chord_y
        if dx * chord_y - dy * chord_x != 0 or not 0 <= along <= length:
            return False
    return True
