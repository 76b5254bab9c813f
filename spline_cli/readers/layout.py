"""Which column holds what (docs/reference.md section 5): a ColumnChoice
(spline_cli.common.columns) found in a table's header, in the width of a
headerless table's rows, or in the keys of JSON records.

A name is found ignoring case and runs of spaces (``--columns 'x (mm)'``
finds ``X  (mm)``); a name that is not there, or a number beyond the
columns, is a DataError that lists what is there.  Columns not chosen are
found by their usual names: x, y, z; dx, dy, dz; curve or id.
"""

from __future__ import annotations

from dataclasses import dataclass

from spline_cli.common.columns import ColumnChoice, Spec
from spline_cli.common.errors import DataError, shortened, shown
from spline_cli.common.names import COORDINATE_NAMES

TANGENT_NAMES = ("dx", "dy", "dz")
#: The tangents arriving at each point, beside the ones leaving it (a fit's G1 joints).
INCOMING_NAMES = ("dx_in", "dy_in", "dz_in")
ID_NAMES = ("curve", "id")
#: The names that make a first row mixing numbers and words a header.
HEADER_NAMES = frozenset((*COORDINATE_NAMES, *TANGENT_NAMES, *INCOMING_NAMES, *ID_NAMES))
#: How many names a message lists before it says how many more there are.
LISTED_NAMES = 12


@dataclass(frozen=True)
class Layout:
    """The columns (0-based) of the coordinates, the tangents (None: none)
    and the curve id (None: none), in rows of ``width`` fields."""

    width: int
    coordinates: tuple[int, ...]
    tangents: tuple[int, ...] | None = None
    curve_id: int | None = None


def name_key(name: str) -> str:
    """What two names are compared by: case and runs of spaces ignored."""
    return " ".join(name.split()).casefold()


def header_names(choice: ColumnChoice) -> frozenset[str]:
    """The name keys that make a first row mixing numbers and words a
    header: the usual ones and the names (not the numbers) chosen."""
    chosen = {name_key(spec) for _, specs in choice.options() for spec in specs or ()
              if isinstance(spec, str) and not spec.isdigit()}
    return HEADER_NAMES | chosen


class _Columns:
    """The names of a header (or a record's keys) and how to find one."""

    def __init__(self, names: list[str], records: bool) -> None:
        self.names, self.numbers = names, not records
        self.noun, self.what = ("key", "JSON records") if records else ("column", "header")
        self.keys = [name_key(name) for name in names]

    def listing(self) -> str:
        if not self.names:
            return "nothing"
        shown = [_shown(name) for name in self.names[:LISTED_NAMES]]
        more = len(self.names) - LISTED_NAMES
        return ", ".join(shown) + (f", ... ({len(self.names)} in all)" if more > 0 else "")

    def find_name(self, name: str) -> int | None:
        """The one column of that name, None if there is none."""
        matches = [index for index, key in enumerate(self.keys) if key == name_key(name)]
        if len(matches) > 1:
            raise DataError(f"duplicate {self.noun} name {_shown(name, quote=True)} in the {self.what}",
                            column=matches[1] + 1 if self.numbers else None)
        return matches[0] if matches else None

    def find(self, spec: Spec, option: str) -> int:
        """The column a spec names, or a DataError that lists the columns."""
        if isinstance(spec, str):
            index = self.find_name(spec)
            if index is not None:
                return index
            if not (spec.isascii() and spec.isdigit()):  # not '²', which isdigit() but int() refuses
                raise DataError(f"{option}: no {self.noun} {_shown(spec, quote=True)} in the {self.what}"
                                f" (found: {self.listing()})")
            if len(spec) > 18:  # beyond any table's columns, and int() refuses 4,300 digits
                raise DataError(f"{option}: column {shortened(spec)} is beyond the {len(self.names)} columns of"
                                f" the {self.what} ({self.listing()})")
            spec = int(spec)
        if not self.numbers:
            raise DataError(f"{option}: JSON records have no column numbers; choose keys by name"
                            f" (found: {self.listing()})")
        return _numbered(spec, len(self.names), option, f"the {self.what} ({self.listing()})")


def _numbered(number: int, width: int, option: str, where: str) -> int:
    if number < 1:
        raise DataError(f"{option}: column numbers count from 1, got {shown(number, 40)}")
    if number > width:
        raise DataError(f"{option}: column {shown(number, 40)} is beyond the {width} columns of {where}")
    return number - 1


def _shown(name: str, quote: bool = False) -> str:
    """A name for a message, cut when long: quoted when asked or when it
    would not read plainly in a list."""
    if quote or len(name) > 40 or not name or "," in name or name != name.strip():
        return shortened(name)
    return name


def _option_value(names: list[str]) -> str:
    """The option's value that would choose these names, quoted for a shell
    (shlex imported here: only an error message needs it)."""
    import shlex

    return shlex.quote(",".join(names))


# ---------------------------------------------------------------- tables and records


def header_layout(names: list[str], choice: ColumnChoice, records: bool = False,
                  numeric: list[bool] | None = None) -> Layout:
    """The layout of a table whose header has these names (stripped, unquoted),
    or with ``records`` of JSON records with these keys (found by name only).
    ``numeric`` says which columns of the first row hold numbers: a message
    that suggests columns suggests those."""
    columns = _Columns(names, records)
    taken: set[int] = set()

    def chosen(specs: tuple[Spec, ...], option: str) -> tuple[int, ...]:
        found = []
        for spec in specs:
            index = columns.find(spec, option)
            if index in taken:
                raise DataError(f"{option}: column {_shown(names[index], quote=True)} is chosen twice")
            taken.add(index)
            found.append(index)
        return tuple(found)

    coordinates = chosen(choice.coordinates, "--columns") if choice.coordinates else None
    tangents = chosen(choice.tangents, "--tangent-columns") if choice.tangents else None
    curve_id = chosen(choice.curve_id, "--id-column")[0] if choice.curve_id else None

    def by_name(name: str) -> int | None:
        index = columns.find_name(name)
        return None if index in taken else index

    if choice.curve_id is None:  # the usual names, unless chosen for something else
        curve_id = next((index for index in map(by_name, ID_NAMES) if index is not None), None)
        if curve_id is not None:
            taken.add(curve_id)
    if coordinates is None:
        coordinates = _coordinates_by_name(columns, by_name, taken, curve_id, numeric or [])
        taken.update(coordinates)
    if choice.tangents is None:
        tangents = _tangents_by_name(by_name, len(coordinates), records)
    check_tangent_count(tangents, coordinates)
    return Layout(len(names), coordinates, tangents, curve_id)


def check_tangent_count(tangents: tuple[int, ...] | None, coordinates: tuple[int, ...]) -> None:
    """As many tangent columns as coordinates, or twice as many (leaving, then arriving)."""
    if tangents is not None and len(tangents) not in (len(coordinates), 2 * len(coordinates)):
        raise DataError(f"--tangent-columns: {len(tangents)} tangent columns for {len(coordinates)} coordinates"
                        f" (choose {len(coordinates)}, or {2 * len(coordinates)}: leaving then arriving)")


def _coordinates_by_name(columns: _Columns, by_name, taken: set[int], curve_id: int | None,
                         numeric: list[bool]) -> tuple[int, ...]:
    """x, y and z if there is one; without x and y, a message that shows the
    --columns that would choose the first two other columns, those that hold
    numbers in the first row if it has two."""
    found = [by_name(name) for name in COORDINATE_NAMES]
    if found[0] is not None and found[1] is not None:
        return tuple(index for index in found if index is not None)
    others = [index for index in range(len(columns.names)) if index not in taken and index != curve_id]
    numbers = [index for index in others if index < len(numeric) and numeric[index]]
    others = (numbers if len(numbers) >= 2 else others)[:2]
    picked = [columns.names[index] for index in others]
    if len(others) < 2:
        hint = "choose two with --columns X,Y"
    elif all(name.strip() and "," not in name for name in picked):
        hint = "choose them with --columns " + _option_value(picked)
    elif columns.numbers:  # a name the option cannot spell: its number
        hint = "choose them with --columns " + ",".join(str(index + 1) for index in others)
    else:
        hint = "choose two with --columns X,Y"
    raise DataError(f"no x,y {columns.noun}s in the {columns.what} (found: {columns.listing()}); {hint}")


def _tangents_by_name(by_name, dims: int, records: bool) -> tuple[int, ...] | None:
    """dx, dy (and dz) for as many coordinates, if the header has them, then
    dx_in, dy_in (and dz_in) if it has those too."""
    what = "keys" if records else "columns"
    found = []
    for names in (TANGENT_NAMES, INCOMING_NAMES):
        wanted = names[:dims]
        indices = [by_name(name) for name in wanted]
        if all(index is None for index in indices):
            if names is INCOMING_NAMES:
                break
            if any(by_name(name) is not None for name in INCOMING_NAMES[:dims]):
                raise DataError(f"tangent {what} {', '.join(INCOMING_NAMES[:dims])} need"
                                f" {', '.join(TANGENT_NAMES[:dims])} beside them")
            return None
        if any(index is None for index in indices) or len(wanted) != dims:
            raise DataError(f"tangent {what} must be {', '.join(wanted)} to match the coordinates"
                            " (or choose them with --tangent-columns, or --tangent-columns none)")
        found += indices
    return tuple(found)


def headerless_layout(width: int, choice: ColumnChoice, hermite: bool,
                      without_header: str = "the table has no header (its first row is data)") -> Layout:
    """The layout of rows of ``width`` fields without a header: columns by
    number; without --columns every column not chosen for something else is
    a coordinate, except for hermite, where the second half of them are the
    tangents.  ``without_header`` says, for messages, why names cannot be found."""
    where = "the rows"
    taken: list[int] = []

    def chosen(specs: tuple[Spec, ...], option: str) -> tuple[int, ...]:
        found = []
        for spec in specs:
            if isinstance(spec, str) and not spec.isdigit():
                raise DataError(f"{option}: no column named {_shown(spec, quote=True)}: {without_header};"
                                f" choose columns by number, 1 to {width}")
            index = _numbered(int(spec), width, option, where)
            if index in taken:
                raise DataError(f"{option}: column {index + 1} is chosen twice")
            taken.append(index)
            found.append(index)
        return tuple(found)

    curve_id = chosen(choice.curve_id, "--id-column")[0] if choice.curve_id else None
    tangents = chosen(choice.tangents, "--tangent-columns") if choice.tangents else None
    coordinates = chosen(choice.coordinates, "--columns") if choice.coordinates else None
    if coordinates is None:
        rest = tuple(index for index in range(width) if index not in taken)
        if hermite and choice.tangents is None:
            if len(rest) < 4 or len(rest) % 2:
                raise DataError("hermite without a header needs coordinates then as many tangent columns;"
                                f" got {len(rest)} columns")
            coordinates, tangents = rest[: len(rest) // 2], rest[len(rest) // 2:]
        else:
            coordinates = rest
            if len(coordinates) < 2:
                raise DataError("need at least 2 coordinates per point (x, y)")
    check_tangent_count(tangents, coordinates)
    return Layout(width, coordinates, tangents, curve_id)
