"""Errors the command maps to exit codes (docs/reference.md section 7), and
the one function that makes text echoed from an input safe to print."""

from __future__ import annotations

import re
from typing import Any

#: Characters that must not reach a terminal or a log as they are: C0 and C1
#: controls and DEL (a newline would start a second, forged message line, an
#: escape sequence would drive the terminal), the Unicode line and paragraph
#: separators, the bidirectional overrides that reorder what a reader sees
#: (CVE-2021-42574, "Trojan Source"), and lone surrogates (file names that
#: are not UTF-8 reach Python as those, and cannot be encoded for output).
_UNSAFE = re.compile("[\x00-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028-\u202e\u2066-\u2069\ud800-\udfff]")
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escaped(match: re.Match) -> str:
    character = match.group()
    code = ord(character)
    return _NAMED.get(character) or (f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}")


def printable(text: str) -> str:
    """``text`` with every unsafe character written as a visible escape
    (``\\n``, ``\\x1b``, ``\\u202e``, ...), so that whatever an input or a
    file name holds stays on one line and prints as it is spelled.  Text
    already printable is returned unchanged (and escaping twice changes
    nothing more)."""
    return _UNSAFE.sub(_escaped, text)


class DataError(Exception):
    """Bad data: exit code 1.  Rendered as ``source:line:column: message``,
    made printable (no message can span two lines or carry control codes,
    whatever input text or file name it quotes)."""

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
            return printable(":".join(where) + ": " + self.message)
        return printable(self.message)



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
