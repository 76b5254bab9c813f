"""The column choice (issue 11): which columns of a table, or keys of JSON
records, hold the coordinates (``--columns``), the tangents
(``--tangent-columns``) and the curve id (``--id-column``).

No numpy here: the command line parses its options with ``column_choice``
at start-up, the Python API's ``read`` with the same function.  Where the
chosen columns are in an input is spline_cli.readers.layout's business.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from spline_cli.common.errors import shortened

#: A column as the user names it: a header name (or JSON key), or a column
#: number counting from 1.  A string of digits is a name when the header has
#: that name, else a number; an int is always a number.
Spec = str | int
#: The word that chooses no column (``--tangent-columns none``, ``--id-column none``).
NO_COLUMN = "none"


@dataclass(frozen=True)
class ColumnChoice:
    """Each field is None (the default: found by name, see
    docs/reference.md section 5), ``()`` (none: only tangents and curve id),
    or the chosen columns in order.

    coordinates: two or more columns, x, y, z, ...; tangents: as many as the
    coordinates; curve_id: one column.
    """

    coordinates: tuple[Spec, ...] | None = None
    tangents: tuple[Spec, ...] | None = None
    curve_id: tuple[Spec, ...] | None = None

    def __post_init__(self) -> None:
        for option, specs in self.options():
            for spec in specs or ():
                if isinstance(spec, bool) or not isinstance(spec, (str, int)):
                    raise ValueError(f"{option}: a column is a name or a number, not {shortened(spec)}")
                if isinstance(spec, int) and spec < 1:
                    raise ValueError(f"{option}: column numbers count from 1, got {spec}")
                if isinstance(spec, str) and not spec.strip():
                    raise ValueError(f"{option}: empty column name")
        if self.coordinates is not None and len(self.coordinates) < 2:
            raise ValueError("--columns: choose at least 2 coordinate columns (x,y)")
        if self.tangents and len(self.tangents) < 2:
            raise ValueError("--tangent-columns: choose at least 2 tangent columns (dx,dy), or none")
        if self.curve_id is not None and len(self.curve_id) > 1:
            raise ValueError("--id-column: choose one column")
        if (self.coordinates is not None and self.tangents
                and len(self.tangents) not in (len(self.coordinates), 2 * len(self.coordinates))):
            raise ValueError(f"--tangent-columns: {len(self.tangents)} tangent columns for"
                             f" {len(self.coordinates)} coordinates (choose as many, or twice as many:"
                             " leaving then arriving)")

    def options(self) -> tuple[tuple[str, tuple[Spec, ...] | None], ...]:
        """(option name, choice) for each of the three."""
        return (("--columns", self.coordinates), ("--tangent-columns", self.tangents),
                ("--id-column", self.curve_id))

    @property
    def given(self) -> bool:
        """Whether anything was chosen (else every input reads as by default)."""
        return any(specs is not None for _, specs in self.options())

    def given_options(self) -> list[str]:
        """The names of the options that choose something, for messages."""
        return [option for option, specs in self.options() if specs is not None]


def column_list(value: str | Sequence[Spec] | None, option: str, none_allowed: bool = False,
                ) -> tuple[Spec, ...] | None:
    """One option's columns: ``"year,mean"`` (names and numbers separated by
    commas, spaces around them ignored), a sequence of names and ints, or
    with ``none_allowed`` the word ``none`` (``()``); None stays None.
    A malformed value is a ValueError saying why."""
    if value is None:
        return None
    if isinstance(value, str):
        if none_allowed and value.strip() == NO_COLUMN:
            return ()
        items: list[Spec] = [item.strip() for item in value.split(",")]
        if any(not item for item in items):
            raise ValueError(f"{option}: empty column name in {shortened(value)} (names and numbers are separated by"
                             " commas)")
        return tuple(items)
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"{option}: expected column names or numbers separated by commas,"
                         f" got {shortened(value)}") from None
    if none_allowed and items == []:
        return ()
    return tuple(item.strip() if isinstance(item, str) else item for item in items)


def column_choice(columns: str | Sequence[Spec] | None = None, tangent_columns: str | Sequence[Spec] | None = None,
                  id_column: str | int | None = None) -> ColumnChoice:
    """The ColumnChoice of the three options' values (each None when not
    given); a ValueError says what is wrong with them."""
    if isinstance(id_column, int) and not isinstance(id_column, bool):
        id_column = (id_column,)  # a number, not a list of columns
    return ColumnChoice(
        coordinates=column_list(columns, "--columns"),
        tangents=column_list(tangent_columns, "--tangent-columns", none_allowed=True),
        curve_id=column_list(id_column, "--id-column", none_allowed=True),
    )


#: Nothing chosen: every column found by its usual name (the readers' default).
DEFAULT_COLUMNS = ColumnChoice()
