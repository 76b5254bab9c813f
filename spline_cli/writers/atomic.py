"""Atomic output: a failed run never leaves a partial file or replaces an
existing one (docs/reference.md section 7).  Data goes to a temporary file beside the
target, which is renamed over it only when everything was written.

A temporary file is named ``.NAME.spline-cli-HOST.PID.XXXXXXXX.tmp``: the
target's name, then the host and process that write it.  A run that is
killed outright (``kill -9``, a power cut) cannot remove its own, so every
run, the first time it writes into a directory, removes the temporary
files there that a process of this host which no longer exists left
behind; any other file, a live process's or another host's (a shared
network folder), is left alone.  ``remove_temporaries`` removes this
process's own at once, for a batch worker stopped by a signal.

A path that names a descriptor this process already has open
(``/dev/stdout``, ``/dev/stderr``, ``/dev/fd/N``, ``/proc/self/fd/N``,
``/proc/thread-self/fd/N``, or a symbolic link to one of them) is not a file
to replace: renaming over what the link points to would wipe the file the
shell redirected into (``-o /dev/stdout >> log.csv``).  It is written in
place through the descriptor itself, as ``-o -`` writes standard output: at
the descriptor's offset, appending where it was opened to append (``>>``),
streamed.  Another process's descriptor (``/proc/PID/fd/N``) is opened
again through its entry and written in place too, appending where that
descriptor appends; so is anything else that is not a regular file
(``/dev/null``, a named pipe).
"""

from __future__ import annotations

import os
import re
import signal
import stat
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import BinaryIO

from spline_cli.common.errors import DataError

#: What a temporary file's name holds after the target's: the writer's tag, host and process.
TEMPORARY_TAG = "spline-cli"
_TEMPORARY = re.compile(rf"\.{TEMPORARY_TAG}-(?P<host>[A-Za-z0-9-]*)\.(?P<pid>[0-9]+)\.[A-Za-z0-9_]+\.tmp")
#: The temporary files this process has open now, and the directories it has swept.
_LIVE: set[str] = set()
_SWEPT: set[str] = set()
#: The streams onto this process's temporary files that are open now (owns_file).
_OWN: list[BinaryIO] = []
#: The signals blocked while a temporary file is created and recorded (a handler sees it recorded or not at all).
_BLOCKED = {getattr(signal, name) for name in ("SIGHUP", "SIGINT", "SIGTERM") if hasattr(signal, name)}


def _host() -> str:
    """This host's name as a temporary file carries it: letters, digits and hyphens, at most 32."""
    try:
        name = os.uname().nodename
    except AttributeError:  # not POSIX
        name = ""
    return re.sub(r"[^A-Za-z0-9-]", "-", name)[:32]


def temporary_prefix(target: str) -> str:
    """``.NAME.spline-cli-HOST.PID.`` for ``target``; NAME is cut to 64 bytes
    so that the whole name stays within the file system's 255."""
    name = os.fsdecode(os.fsencode(os.path.basename(target))[:64])
    return f".{name}.{TEMPORARY_TAG}-{_host()}.{os.getpid()}."


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: it exists, as another user's process
        return True
    return True


def remove_stale_temporaries(directory: str) -> list[str]:
    """Remove the temporary files in ``directory`` that a process of this
    host which has died left behind (POSIX only: elsewhere nothing is
    removed); returns their names."""
    if os.name != "posix":
        return []
    host, removed = _host(), []
    try:
        entries = os.scandir(directory)
    except OSError:
        return []
    with entries:
        for entry in entries:
            name = entry.name
            match = _TEMPORARY.search(name) if name.startswith(".") and name.endswith(".tmp") else None
            if match is None or match.end() != len(name) or match["host"] != host:
                continue
            pid = int(match["pid"])
            if pid != os.getpid() and not _alive(pid):
                try:
                    os.unlink(entry.path)
                    removed.append(name)
                except OSError:
                    pass
    return removed


def remove_temporaries() -> None:
    """Remove this process's temporary files now (a stopped batch worker)."""
    for path in list(_LIVE):
        _remove(path)
        _LIVE.discard(path)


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
    entry = descriptor_entry(path)
    if entry is not None and entry[1] not in (None, os.getpid()):
        with _foreign_descriptor_output(path, *entry) as stream:
            yield stream
        return
    descriptor = open_descriptor(path)
    if descriptor is not None:
        with _descriptor_output(path, descriptor) as stream:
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
    directory = os.path.dirname(target)
    if directory not in _SWEPT:
        _SWEPT.add(directory)
        remove_stale_temporaries(directory)
    # Created and recorded with the stopping signals held back: a signal
    # then finds the file recorded (a worker's handler removes it) or inside
    # the try below (the unwinding removes it).
    blocked = _block_signals()
    try:
        handle, temporary = _create_temporary(directory, temporary_prefix(target))
    except OSError as error:
        _unblock_signals(blocked)
        raise DataError(f"cannot write {path}: {error.strerror or error}") from None
    _LIVE.add(temporary)
    try:
        _unblock_signals(blocked)
        with os.fdopen(handle, "wb") as stream:
            _OWN.append(stream)
            try:
                yield stream
            finally:
                _OWN.remove(stream)
            # No fsync: the rename makes a failed or interrupted run harmless;
            # flushing every file to the disk would only cost time in batches.
            # Truncated where writing ended: texts written in place, then cut
            # (writers.sampled.write_texts), leave nothing beyond it.
            stream.truncate()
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
    finally:
        _LIVE.discard(temporary)


def owns_file(stream: object) -> bool:
    """Whether ``stream`` is the temporary file of an atomic_output now
    open: a regular file that this process alone writes, not appending, so
    that texts can be written into it at offsets of their own (os.pwrite,
    also by its worker processes: pipeline.parallel); standard output, a
    descriptor the shell opened, a pipe or a device are not."""
    return any(stream is own for own in _OWN)


#: The letters of a temporary file's random part (tempfile's: the _TEMPORARY pattern accepts them).
_NAME_LETTERS = "abcdefghijklmnopqrstuvwxyz0123456789_"
_CREATE_FLAGS = os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0) \
    | getattr(os, "O_BINARY", 0)


def _create_temporary(directory: str, prefix: str) -> tuple[int, str]:
    """A new file ``directory/prefix + 8 random letters + .tmp``, created
    exclusively with mode 0600, as tempfile.mkstemp does; (descriptor, path).

    Written here rather than imported: tempfile brings shutil, random and
    the compression modules, a tenth of a small conversion's start-up."""
    for _ in range(100):
        letters = "".join(_NAME_LETTERS[byte % len(_NAME_LETTERS)] for byte in os.urandom(8))
        path = os.path.join(directory, f"{prefix}{letters}.tmp")
        try:
            return os.open(path, _CREATE_FLAGS, 0o600), path
        except FileExistsError:
            continue
    raise FileExistsError(f"no unused temporary name in {directory}")


def _block_signals() -> set[int] | None:
    """Hold the stopping signals back (main thread, POSIX); returns the mask to restore."""
    if not hasattr(signal, "pthread_sigmask"):
        return None
    try:
        return signal.pthread_sigmask(signal.SIG_BLOCK, _BLOCKED)
    except (OSError, ValueError):
        return None


def _unblock_signals(previous: set[int] | None) -> None:
    if previous is not None:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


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


def open_descriptor(path: str) -> int | None:
    """The number N of the descriptor that ``path`` names, if it names one
    of this process's own: ``/dev/fd/N``, ``/proc/self/fd/N``,
    ``/proc/thread-self/fd/N``, ``/proc/PID/fd/N`` or
    ``/proc/PID/task/TID/fd/N`` with PID this process (TID one of its
    threads), ``/dev/stdin``, ``/dev/stdout``, ``/dev/stderr``, or a
    symbolic link (of any depth, in any component) leading to one of them;
    ``-`` is 1.  Else None (another process's descriptor: see
    descriptor_entry).  Whether N is open is not checked here.
    """
    if path == "-":
        return 1
    entry = descriptor_entry(path)
    if entry is None or entry[1] not in (None, os.getpid()):
        return None
    return entry[2]


def descriptor_entry(path: str) -> tuple[str, int | None, int] | None:
    """Where ``path`` leads to a descriptor's own entry: (the entry, the
    process whose descriptor it is, N), the process None for /dev/stdin,
    /dev/stdout and /dev/stderr where they are devices; None for a path of
    its own.

    The links are followed one at a time and the chain stops at the
    descriptor's own entry, ``/proc/PID/fd/N`` or
    ``/proc/PID/task/TID/fd/N`` (``/proc/self`` and ``/dev/fd`` lead
    there): following that one too (``realpath``) would give the file
    behind the descriptor, which is exactly what must not be replaced.
    """
    current = os.path.abspath(path)
    for _ in range(64):  # a chain of links longer than the system's own limit (40) ends the walk
        parent, name = os.path.split(current)
        parent = os.path.realpath(parent)
        owner = _descriptor_folder_owner(parent)
        if owner is not None and name.isdigit() and name.isascii():
            return os.path.join(parent, name), owner, int(name)
        if parent == "/dev" and name in _STANDARD_NAMES:  # systems where they are devices, not links
            return current, None, _STANDARD_NAMES[name]
        try:
            link = os.readlink(os.path.join(parent, name))
        except OSError:  # not a link (or not there): a path of its own
            return None
        current = os.path.normpath(os.path.join(parent, link))
    return None


#: The standard streams' names in /dev.
_STANDARD_NAMES = {"stdin": 0, "stdout": 1, "stderr": 2}
#: A folder of descriptors as realpath spells it: a process's, or one of its threads'.
_DESCRIPTOR_FOLDER = re.compile(r"/proc/(?P<pid>[0-9]+)(?:/task/(?P<tid>[0-9]+))?/fd")


def _descriptor_folder_owner(folder: str) -> int | None:
    """The process whose descriptors ``folder`` (a realpath) lists, None if
    it is no such folder.  A thread's folder (``/proc/TID/fd``) belongs to
    the process the thread is in: they share their descriptors."""
    match = _DESCRIPTOR_FOLDER.fullmatch(folder)
    if match is None or not os.path.isdir(folder):  # /proc/self/task/N/fd of no thread N is no folder
        return None
    pid = int(match["pid"])
    if match["tid"] is None and pid != os.getpid():
        return _thread_group(pid)
    return pid


def _thread_group(pid: int) -> int:
    """The process that ``pid`` is a thread of (itself if it is a process, or unknown)."""
    try:
        with open(f"/proc/{pid}/status", "rb") as status:
            for line in status:
                if line.startswith(b"Tgid:"):
                    return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return pid


@contextmanager
def _descriptor_output(path: str, descriptor: int) -> Iterator[BinaryIO]:
    """A binary stream onto a copy of ``descriptor`` (its offset and
    O_APPEND are shared): what the shell opened is written in place, never
    replaced.  Python's own streams on it are flushed first and the copy is
    flushed at the end, so the bytes keep their order."""
    if _standard_stream_closed(descriptor):  # started with it closed (`>&-`): /dev/null may hold its number
        raise DataError(f"cannot write {path}: descriptor {descriptor} is closed")
    try:
        flags = _descriptor_flags(descriptor)
    except OSError:
        raise DataError(f"cannot write {path}: descriptor {descriptor} is not open") from None
    if flags is not None and flags & os.O_ACCMODE == os.O_RDONLY:
        raise DataError(f"cannot write {path}: descriptor {descriptor} is open only for reading")
    for stream in (sys.stdout, sys.stderr):
        _flush_if_on(stream, descriptor)
    try:
        copy = os.dup(descriptor)
    except OSError as error:
        raise DataError(f"cannot write {path}: {error.strerror or error}") from None
    with _stream_owning(copy, path) as stream:
        yield stream


@contextmanager
def _foreign_descriptor_output(path: str, entry: str, pid: int, descriptor: int) -> Iterator[BinaryIO]:
    """A binary stream onto what another process's descriptor holds open
    (``/proc/PID/fd/N``; a shell's ``exec 3>>log``): opened again through
    its entry, never truncated nor replaced, appending where that
    descriptor appends and otherwise at its offset (which the other process
    does not see move: the open is this process's own)."""
    try:
        with open(f"/proc/{pid}/fdinfo/{descriptor}", "rb") as info:
            fields = dict(line.split(b":", 1) for line in info.read().splitlines() if b":" in line)
        flags, offset = int(fields[b"flags"].strip(), 8), int(fields[b"pos"].strip())
    except (OSError, KeyError, ValueError):
        raise DataError(f"cannot write {path}: descriptor {descriptor} of process {pid} is not open") from None
    if flags & os.O_ACCMODE == os.O_RDONLY:
        raise DataError(f"cannot write {path}: descriptor {descriptor} of process {pid} is open only for reading")
    mode = os.O_WRONLY | getattr(os, "O_NOCTTY", 0) | (flags & os.O_APPEND)
    try:
        opened = os.open(entry, mode)
    except OSError as error:
        raise DataError(f"cannot write {path}: {error.strerror or error}") from None
    try:
        if not flags & os.O_APPEND and stat.S_ISREG(os.fstat(opened).st_mode):
            os.lseek(opened, offset, os.SEEK_SET)
    except OSError as error:
        os.close(opened)
        raise DataError(f"cannot write {path}: {error.strerror or error}") from None
    with _stream_owning(opened, path) as stream:
        yield stream


@contextmanager
def _stream_owning(descriptor: int, path: str) -> Iterator[BinaryIO]:
    """A binary stream that owns ``descriptor`` (closed with it, also on an
    error), flushed at the end; a failing write is the one-line DataError
    naming ``path`` (a broken pipe stays a BrokenPipeError: the command
    line ends quietly on it)."""
    try:
        stream = os.fdopen(descriptor, "wb", closefd=True)
    except OSError as error:
        os.close(descriptor)
        raise DataError(f"cannot write {path}: {error.strerror or error}") from None
    try:
        with stream:
            yield stream
            stream.flush()
    except BrokenPipeError:
        raise
    except OSError as error:
        raise DataError(f"cannot write {path}: {error.strerror or error}") from None


def _standard_stream_closed(descriptor: int) -> bool:
    """Whether descriptor 0, 1 or 2 was closed when the program started
    (Python's stream for it is None, or the command line's guard of
    standard output says so)."""
    stream = {0: sys.stdin, 1: sys.stdout, 2: sys.stderr}.get(descriptor, False)
    if stream is False:
        return False
    if stream is None:
        return True
    try:
        stream.fileno()
    except OSError:
        return True
    except (AttributeError, ValueError):  # replaced by something without a descriptor (pytest, notebooks)
        pass
    return False


def _descriptor_flags(descriptor: int) -> int | None:
    """The descriptor's status flags (OSError if it is not open); None where
    fcntl is missing (not POSIX: only whether it is open is checked)."""
    try:
        import fcntl
    except ImportError:
        os.fstat(descriptor)
        return None
    return fcntl.fcntl(descriptor, fcntl.F_GETFL)


def _flush_if_on(stream: object, descriptor: int) -> None:
    """Flush a Python stream (sys.stdout, sys.stderr) that writes to ``descriptor``."""
    try:
        if stream is not None and stream.fileno() == descriptor:
            stream.flush()
    except (AttributeError, OSError, ValueError):  # replaced (pytest, notebooks) or closed: nothing of ours in it
        pass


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
