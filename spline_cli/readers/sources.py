"""Input bytes: a path or standard input opened, read and decoded, and its
format told.

Every reader starts here: ``opened`` gives a stream whose read errors are
DataErrors, ``decode_text`` and ``decode_block`` turn bytes into text with
errors that name the line, and ``detect_format`` is the one format sniffer
(convert's control-point input and diff's spline-cli output alike).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import BinaryIO

from spline_cli.common.errors import DataError

STDIN_NAME = "<stdin>"
#: File extensions that name an input format (docs/reference.md section 5).
INPUT_EXTENSIONS = {
    **dict.fromkeys((".csv", ".tsv", ".tab", ".txt", ".dat", ".xy", ".xyz"), "csv"),
    ".json": "json",
    ".svg": "svg",
    ".geojson": "geojson",
}
#: File extensions that name one of spline-cli's output formats (what diff compares).
OUTPUT_EXTENSIONS = {".csv": "csv", ".json": "json", ".svg": "svg"}

#: How a reader reports a warning (the command prints it; the default drops it).
Warn = Callable[[str], None]


def no_warning(message: str) -> None:
    """The Warn that drops every warning."""


def detect_format(name: str | None, data: bytes, output: bool = False) -> str:
    """The format of an input (csv, json, svg or geojson), or with ``output``
    of a spline-cli output (csv, json or svg): from the file extension of
    ``name``, else sniffed from the first bytes of ``data``.

    The sniffer cannot tell GeoJSON from JSON: both are json, and the JSON
    reader recognises a GeoJSON object by its "type".
    """
    if name is not None:
        extensions = OUTPUT_EXTENSIONS if output else INPUT_EXTENSIONS
        fmt = extensions.get(os.path.splitext(name)[1].lower())
        if fmt is not None:
            return fmt
    start = data.lstrip(b"\xef\xbb\xbf \t\r\n")[:1]
    if start == b"<":  # <svg, <?xml, <!DOCTYPE
        return "svg"
    return "json" if start in (b"[", b"{") else "csv"


class SourceStream:
    """A binary stream whose read errors become DataErrors naming the input."""

    def __init__(self, name: str, stream: BinaryIO) -> None:
        self.name, self.stream = name, stream

    def read(self, size: int = -1) -> bytes:
        """Up to ``size`` bytes (all that is left for -1)."""
        try:
            return self.stream.read(size)
        except (OSError, ValueError) as error:
            reason = getattr(error, "strerror", None) or error
            raise DataError(f"cannot read input: {reason}", source=self.name) from None

    def read_document(self, first: bytes, limit: int) -> bytes:
        """``first`` (already read) and the rest of the input, but no more
        than one byte past ``limit``: enough to refuse a larger document
        without holding it in memory.  A regular file is read again from
        its start in one piece: ``first`` + the rest would hold the
        document twice for a moment."""
        import os

        try:
            size = os.fstat(self.stream.fileno()).st_size if self.stream.seekable() else None
            if size is not None and self.stream.tell() == len(first) > 0:
                self.stream.seek(0)
                first = b""
        except (OSError, ValueError, AttributeError):
            size = None
        # a read of the file's size (and one byte, should it have grown), not a buffer of the limit's
        wanted = limit + 1 - len(first) if size is None else min(limit + 1, size + 1) - len(first)
        data = first + self.read(max(0, wanted)) if first else self.read(max(0, wanted))
        if size is not None and len(data) == size + 1 <= limit:  # it grew while read
            data += self.read(limit + 1 - len(data))
        return data


@contextmanager
def opened(path: str) -> Iterator[SourceStream]:
    """A file, or standard input for ``-``, as a SourceStream; a file is
    closed afterwards, standard input is left open."""
    import sys

    if path == "-":
        if sys.stdin is None:  # started with stdin closed (`<&-`)
            raise DataError("cannot read input: standard input is closed", source=STDIN_NAME)
        yield SourceStream(STDIN_NAME, sys.stdin.buffer)
        return
    try:
        stream = open(path, "rb")
    except OSError as error:
        raise DataError(f"cannot read input: {error.strerror or error}", source=path) from None
    with stream:
        yield SourceStream(path, stream)


def read_source(path: str) -> tuple[str, bytes]:
    """The display name and all bytes of a file, or of stdin for ``-``."""
    with opened(path) as source:
        return source.name, source.read()


def decode_text(data: bytes) -> str:
    """UTF-8 text (a BOM is dropped); other encodings are refused clearly."""
    return decode_block(drop_byte_order_mark(data))


def drop_byte_order_mark(raw: bytes) -> bytes:
    """The start of an input without its UTF-8 byte-order mark; UTF-16 is
    refused clearly."""
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise DataError("input is UTF-16 text; convert it to UTF-8 (e.g. iconv -f UTF-16 -t UTF-8)")
    return raw[3:] if raw.startswith(b"\xef\xbb\xbf") else raw


def decode_block(raw: bytes, first_line: int = 1) -> str:
    """UTF-8 text of a block of lines; errors name the line."""
    nul = raw.find(b"\x00")
    if nul >= 0:
        line = first_line + raw.count(b"\n", 0, nul)
        raise DataError("NUL byte in input: this is not a text file", line=line)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = first_line + raw.count(b"\n", 0, error.start)
        raise DataError(f"input is not valid UTF-8 (byte 0x{raw[error.start]:02x})", line=line) from None
