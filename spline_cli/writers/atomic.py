"""Atomic output: a failed run never leaves a partial file or replaces an
existing one (docs/reference.md section 7).  Data goes to a temporary file beside the
target, which is renamed over it only when everything was written."""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from typing import BinaryIO

from spline_cli.common.errors import DataError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_output(path: str | None) -> Iterator[BinaryIO]:
    """A binary stream for ``path``; ``None`` or ``-`` is standard output."""
    if path is None or path == "-":
        with _standard_output() as stream:
            yield stream
        return
    if _is_device_or_pipe(path):
        # -o /dev/null or a named pipe: renaming a file over it would replace
        # the device itself, so it is written in place.
        try:
            with open(path, "wb") as stream:
                yield stream
        except OSError as error:
            raise DataError(f"cannot write {path}: {error.strerror or error}") from None
        return
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise DataError(f"cannot write {path}: directory {directory} does not exist")
    if os.path.isdir(path):
        raise DataError(f"cannot write {path}: it is a directory")
    target = os.path.realpath(path)  # through a symbolic link: the link stays
    try:
        handle, temporary = tempfile.mkstemp(
            dir=os.path.dirname(target), prefix="." + os.path.basename(target) + ".", suffix=".tmp"
        )
    except OSError as error:
        raise DataError(f"cannot write {path}: {error.strerror or error}") from None
    try:
        with os.fdopen(handle, "wb") as stream:
            yield stream
            # No fsync: the rename makes a failed or interrupted run harmless;
            # flushing every file to the disk would only cost time in batches.
            stream.flush()
        try:
            mode = os.stat(target).st_mode & 0o7777
        except OSError:
            mode = 0o666 & ~_umask()
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except OSError as error:
        _remove(temporary)
        raise DataError(f"cannot write {path}: {error.strerror or error}") from None
    except BaseException:
        _remove(temporary)
        raise


@contextmanager
def _standard_output() -> Iterator[BinaryIO]:
    if sys.stdout is None:  # started with stdout closed (`>&-`)
        raise DataError("cannot write to standard output: it is closed")
    try:
        yield sys.stdout.buffer
        sys.stdout.buffer.flush()
    except BrokenPipeError:
        raise
    except OSError as error:
        raise DataError(f"cannot write to standard output: {error.strerror or error}") from None


def _is_device_or_pipe(path: str) -> bool:
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def _remove(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass
