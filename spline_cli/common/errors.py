"""Errors the command maps to exit codes (docs/reference.md section 7)."""

from __future__ import annotations

from typing import Any


class DataError(Exception):
    """Bad data: exit code 1.  Rendered as ``source:line:column: message``."""

    def __init__(
        self,
        message: str,
        source: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.source = source
        self.line = line
        self.column = column

    def located(self, source: str | None = None, line: int | None = None) -> DataError:
        """Fill in a location the raiser did not know (first one wins)."""
        if self.source is None:
            self.source = source
        if self.line is None:
            self.line = line
        return self

    def __str__(self) -> str:
        where = [str(part) for part in (self.source, self.line, self.column) if part is not None]
        if where:
            return ":".join(where) + ": " + self.message
        return self.message


def shortened(text: str, limit: int = 40) -> str:
    """``repr(text)`` for a message, cut to about ``limit`` characters (a
    field can be megabytes long): ``'1111...' (140,001 characters)``."""
    if len(text) <= limit:
        return repr(text)
    return f"{text[: limit - 3]!r}... ({len(text):,} characters)"


def shown(value: Any, limit: int = 80) -> str:
    """``repr(value)`` as a message shows it: numpy scalars and arrays as the
    Python numbers, strings and lists they hold (``1.0``, not
    ``np.float64(1.0)``; ``[1.0, 2.0]``, not ``array([1., 2.])``), cut to
    about ``limit`` characters.  No numpy import: told by the type's module."""
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):
        value = value.tolist()
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
