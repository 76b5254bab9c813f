"""The field names of ``convert --fields`` (docs/reference.md section 11).

Names only, no numpy: the command line parses --fields with them at
start-up, the writers ask which fields are integers and which are
coordinates, and analysis.fields computes the values they name.

    curve, segment, u, t, speed, curvature, s   SCALAR_FIELDS
    x, y, z, x4, x5, ...                        the coordinates
    dx, dy, ..., ddx, ddy, ...                  their first and second derivatives
"""

from __future__ import annotations

import re

from spline_cli.common.errors import DataError, shortened

#: The names --fields knows, besides the coordinates x, y, z, x4, ... and
#: their derivatives dx, ..., ddx, ...
SCALAR_FIELDS = ("curve", "segment", "u", "t", "speed", "curvature", "s")
_COORDINATE = re.compile(r"(d{0,2})(x|y|z|x([4-9]|[1-9][0-9]+))")
#: The names --fields offers (in --help, its messages and shell completion); x4, ... are accepted too.
FIELD_NAMES = (*SCALAR_FIELDS[:4], "x", "y", "z", "dx", "dy", "dz", "ddx", "ddy", "ddz", *SCALAR_FIELDS[4:])
#: Fields written as integers.
INTEGER_FIELDS = ("segment",)


def coordinate_index(name: str) -> tuple[int, int] | None:
    """(derivative order, coordinate index) of x, dy, ddz, x4, ...; None for other names."""
    match = _COORDINATE.fullmatch(name)
    if match is None:
        return None
    order, axis = len(match.group(1)), match.group(2)
    index = {"x": 0, "y": 1, "z": 2}.get(axis)
    return order, index if index is not None else int(match.group(3)) - 1


def parse_fields(text: str) -> tuple[str, ...]:
    """The comma-separated field names of --fields; ValueError says what is wrong."""
    names = tuple(name.strip() for name in text.split(","))
    if not any(names):
        raise ValueError("expected at least one field name")
    for name in names:
        if not name:
            raise ValueError(f"empty field name in {shortened(text)}")
        if name not in SCALAR_FIELDS and coordinate_index(name) is None:
            raise ValueError(f"unknown field {shortened(name)} (choose from {', '.join(FIELD_NAMES)})")
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise ValueError(f"field {shortened(repeated[0])} is given twice")
    if "curve" in names[1:]:
        raise ValueError("curve must be the first field (as the curve column of spline-cli's CSV)")
    return names


def check_fields(fields: tuple[str, ...], dims: int) -> None:
    """A coordinate the curves do not have is a data error."""
    for name in fields:
        where = coordinate_index(name)
        if where is not None and where[1] >= dims:
            raise DataError(f"--fields {name}: the curves have {dims} coordinates")


def value_fields(fields: tuple[str, ...]) -> tuple[str, ...]:
    """The fields that are columns of the sample blocks (all but ``curve``)."""
    return tuple(name for name in fields if name != "curve")
