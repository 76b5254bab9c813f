"""Errors the command maps to exit codes (docs/reference.md section 7), and
the one function that makes text echoed from an input safe to print."""

from __future__ import annotations

import re
from functools import cache
from typing import Any

#: Characters that must not reach a terminal or a log as they are: C0 and C1
#: controls and DEL (a newline would start a second, forged message line, an
#: escape sequence would drive the terminal), the Unicode line and paragraph
#: separators, the bidirectional overrides that reorder what a reader sees
#: (CVE-2021-42574, "Trojan Source"), and lone surrogates (file names that
#: are not UTF-8 reach Python as those, and cannot be encoded for output:
#: a byte escaped so is shown as the byte, \xff, any other as \udXXX).
#: Every one of them is also not ``str.isprintable()``: printable text needs no pattern at all.
_UNSAFE = "[\x00-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028-\u202e\u2066-\u2069\ud800-\udfff]"
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


#: Python's surrogateescape (os.fsdecode, sys.argv) turns each byte 0x80-0xff
#: that is not UTF-8 into the lone surrogate U+DC80-U+DCFF: that byte is
#: what the name holds, and what a shell shows (\xff in bash's $'...').
_ESCAPED_BYTES = range(0xDC80, 0xDD00)


@cache
def _compiled(pattern: str) -> re.Pattern:
    """A pattern compiled on first use: the character classes spanning the
    surrogates take milliseconds to compile, a cost every start-up paid."""
    return re.compile(pattern)


def _escaped(match: re.Match) -> str:
    character = match.group()
    code = ord(character)
    if code in _ESCAPED_BYTES:
        return f"\\x{code - 0xDC00:02x}"
    return _NAMED.get(character) or (f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}")


def printable(text: str) -> str:
    """``text`` with every unsafe character written as a visible escape
    (``\\n``, ``\\x1b``, ``\\u202e``; a byte of a file name that is not
    UTF-8 as that byte, ``\\xff``, as a shell's ``$'...'`` spells it), so
    that whatever an input or a file name holds stays on one line and
    prints as it is spelled (pasted into ``$'...'``, it is the name).  Text
    already printable is returned unchanged (and escaping twice changes
    nothing more)."""
    if text.isprintable():
        return text
    return _compiled(_UNSAFE).sub(_escaped, text)


_SURROGATE = "[\ud800-\udfff]"


def encodable(text: str) -> str:
    """``text`` with only its lone surrogates escaped as ``printable`` does
    (``\\xff`` for a byte of a file name that is not UTF-8): for JSON,
    whose encoder refuses them and escapes everything else itself."""
    if text.isprintable():
        return text
    return _compiled(_SURROGATE).sub(_escaped, text)


#: In a repr, a surrogate-escaped byte written \udcff (not after an escaped backslash).
_REPR_BYTE = r"(?<!\\)((?:\\\\)*)\\udc([89a-f][0-9a-f])"


def _quoted(text: str) -> str:
    """repr(text), a byte of a file name that is not UTF-8 as the shell spells it: 'c\\xff.csv'."""
    spelled = repr(text)
    if "\\udc" not in spelled:
        return spelled
    return _compiled(_REPR_BYTE).sub(r"\1\\x\2", spelled)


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



def shortened(text: Any, limit: int = 40) -> str:
    """``repr(text)`` for a message, cut to about ``limit`` characters (a
    field can be megabytes long): ``'1111...' (140,001 characters)``.  A
    value that is not a string is ``shown``."""
    if not isinstance(text, str):
        return shown(text, limit)
    if len(text) <= limit:
        return _quoted(text)
    return f"{_quoted(text[: limit - 3])}... ({len(text):,} characters)"


def shown(value: Any, limit: int = 80) -> str:
    """``repr(value)`` as a message shows it: numpy scalars and arrays as the
    Python numbers, strings and lists they hold (``1.0``, not
    ``np.float64(1.0)``; ``[1.0, 2.0]``, not ``array([1., 2.])``), cut to
    about ``limit`` characters.  No numpy import: told by the type's module."""
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):
        value = value.tolist()
    text = _quoted(value) if isinstance(value, str) else repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
