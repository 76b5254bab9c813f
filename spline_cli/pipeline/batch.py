"""Batches (``convert --out-dir``): one output per input, the files spread
over worker processes, each file's failure of any kind that file's alone.

    parent                                        worker (one per core)
    job (index, input, output)        ------->    convert_one
                                      <-------    ("begin", index), ("done", index, failure, warnings)
    the watchdog pipe's write end     - - - ->    its EOF: the parent is gone, stop
    its stderr, a line at a time      <-------    fd 2 (fd 0 and 1 are /dev/null)

A worker has one file at a time, so a worker that dies (the OOM killer's
SIGKILL, a crash) is the failure of the file it had begun, named; a new
worker takes its place and the batch goes on.  An internal error or a
MemoryError in one file is a failure of that file too (FileFailure).

Workers die with the parent: the parent alone holds the watchdog pipe's
write end, and on Linux ``prctl(PR_SET_PDEATHSIG)`` sends them SIGTERM as
well.  They never hold the caller's standard output or error: a pipeline
such as ``| head -1`` ends when the parent ends.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from spline_cli.common.errors import DataError, printable
from spline_cli.pipeline.convert import ConvertOptions, convert
from spline_cli.pipeline.progress import NO_PROGRESS, NoProgress
from spline_cli.pipeline.workers import (
    STOP_SECONDS,
    STOPPING_SIGNALS,
    die_with_parent,
    exit_description,
    handle_worker_signals,
    holding_sigpipe,
    signals_blocked,
)
from spline_cli.writers.atomic import open_descriptor

#: A worker that dies before it begins any file is restarted; this many in a row stop the batch (a bug).
MAX_FAILED_STARTS = 3


@dataclass(frozen=True)
class FileFailure:
    """Why one input of a batch failed.  ``message`` names the file (one
    line); ``internal``: a bug, such as an unforeseen exception or a crashed
    worker (exit status 3), else bad data or too little memory (1);
    ``details``: the traceback, where there is one (``--debug``)."""

    message: str
    internal: bool = False
    details: str = ""

    def __str__(self) -> str:
        return self.message


#: (input, output, input format or None, output format, options): one file of a batch.
Job = tuple[str, str, "str | None", str, ConvertOptions]
#: What converting one file gives: (its failure or None, its warnings).
Outcome = tuple["FileFailure | None", list[str]]


def convert_one(job: Job) -> Outcome:
    """One input to one output.  Every failure of this file is returned,
    not raised: bad data, too little memory, an unforeseen exception."""
    path, target, input_format, fmt, options = job
    messages: list[str] = []
    try:
        convert([path], target, input_format, fmt, options, messages.append)
    except DataError as error:
        return FileFailure(str(error)), messages
    except MemoryError:
        return FileFailure(f"{printable(path)}: out of memory: the input or the requested samples are too large"), \
            messages
    except Exception as error:  # a bug, met in this file: the others still go on
        import traceback

        return FileFailure(f"{printable(path)}: {type(error).__name__}: {printable(str(error))}", internal=True,
                           details=traceback.format_exc()), messages
    return None, messages


def convert_batch(
    pairs: list[tuple[str, str]],
    input_format: str | None,
    fmt: str,
    options: ConvertOptions,
    jobs: int,
    progress: NoProgress = NO_PROGRESS,
    stderr: Callable[[str], None] | None = None,
) -> Iterator[tuple[str, FileFailure | None, list[str]]]:
    """Convert each (input, output) pair; yields (input, failure or None,
    warnings) in input order.  The files are converted in ``jobs`` worker
    processes (at least one, at most one per file), one file at a time
    each; a batch of one file is converted in this process.  No file stops
    the others, not even one that kills its worker: its failure is yielded
    and the batch goes on.  ``progress`` counts the files done; ``stderr``
    hears whatever a worker writes on its standard error, a line at a time
    (Python's warnings, a crash's report; default: this process's stderr).

    Closing the generator early (``contextlib.closing``), or an exception
    such as a stopping signal while it runs, stops the batch at once: the
    files not begun are dropped, the workers stop in the middle of their
    files and remove their temporary outputs, and the outputs already
    complete stay.
    """
    work = [(path, target, input_format, fmt, options) for path, target in pairs]
    progress.phase("converting", len(work), "files")
    if not work:
        return
    # An output that names one of this process's open descriptors (a link to
    # /dev/stdout in the folder) is written here, in its turn: the workers do
    # not hold the caller's streams.
    here = {index for index, (_, target, *_) in enumerate(work) if open_descriptor(target) is not None}
    if len(work) - len(here) == 1:
        # one file to convert: no other file to keep going, so no worker is
        # started for it (a Makefile's rebuild after one touch pays no pool)
        here = set(range(len(work)))
    elsewhere = len(work) - len(here)
    pool = _Pool(max(1, min(jobs, elsewhere)), (input_format, fmt, options), stderr or _to_stderr) \
        if elsewhere else None
    outcomes: dict[int, Outcome] = {}
    try:
        waiting = deque((index, path, target) for index, (path, target, *_) in enumerate(work) if index not in here)
        for index in range(len(work)):
            if index in here:
                outcomes[index] = convert_one(work[index])
            while index not in outcomes:
                pool.assign(waiting)
                outcomes.update(pool.wait(waiting))
            progress.advance(1)
            yield (work[index][0], *outcomes.pop(index))
    except BaseException:  # a signal, the generator closed early
        if pool is not None:
            pool.stop()
        raise
    if pool is not None:
        pool.close()


def _to_stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


@dataclass
class _Worker:
    process: Any
    connection: Any  # the parent's end of the worker's job pipe
    job: tuple[int, str, str] | None = None  # the file sent to it
    begun: bool = False  # the worker has begun that file
    started: bool = False  # the worker has begun some file (it runs)


class _Pool:
    """Worker processes that each convert one file at a time."""

    def __init__(self, size: int, fixed: tuple[str | None, str, ConvertOptions],
                 stderr: Callable[[str], None]) -> None:
        import multiprocessing

        methods = multiprocessing.get_all_start_methods()
        self.context = multiprocessing.get_context("fork" if "fork" in methods else None)
        self.forked = self.context.get_start_method() == "fork"
        self.size, self.fixed, self.stderr = size, fixed, stderr
        self.workers: list[_Worker] = []
        self.failed_starts = 0
        # the parent alone holds the watchdog's write end: its EOF tells the workers that it has gone
        self.watch_reader, self.watch_writer = self.context.Pipe(duplex=False)
        self.error_reader, self.error_writer = self.context.Pipe(duplex=False)
        os.set_blocking(self.error_reader.fileno(), False)
        self.error_text = b""
        # PR_SET_PDEATHSIG follows the thread that forks: only the main thread lives as long as the process
        self.death_signal = threading.current_thread() is threading.main_thread()

    def _start(self) -> None:
        parent_end, child_end = self.context.Pipe()
        # what a forked child inherits of the parent's pipes, for it to close
        inherited = [worker.connection for worker in self.workers] if self.forked else []
        process = self.context.Process(
            target=_work, daemon=True,
            args=(os.getpid(), child_end, self.watch_reader, self.watch_writer, self.error_reader,
                  self.error_writer, self.fixed, self.death_signal, inherited))
        # The child starts with the stopping signals blocked, and unblocks them
        # once its own handlers are in place: a signal during multiprocessing's
        # start-up would otherwise run the parent's handler there and print a
        # traceback on the caller's stderr.
        with signals_blocked():
            process.start()
        child_end.close()
        self.workers.append(_Worker(process, parent_end))

    def assign(self, waiting: deque[tuple[int, str, str]]) -> None:
        """Start workers as needed and give each idle one the next file."""
        while waiting and len(self.workers) < self.size:
            try:
                self._start()
            except OSError as error:  # no process to be had (EAGAIN, ENOMEM): go on with those there are
                if not self.workers:
                    raise DataError(f"cannot start a batch worker: {error.strerror or error}") from None
                self.size = len(self.workers)
        for worker in self.workers:
            if waiting and worker.job is None:
                worker.job = waiting.popleft()
                _send(worker.connection, worker.job)  # if it has died, wait() finds out

    def wait(self, waiting: deque[tuple[int, str, str]]) -> Iterator[tuple[int, Outcome]]:
        """Wait for news; yield (index, outcome) of the files finished, a
        dead worker's file among them.  A file sent to a worker that died
        before beginning it goes back to the front of the queue."""
        from multiprocessing.connection import wait

        by_connection = {worker.connection: worker for worker in self.workers}
        by_sentinel = {worker.process.sentinel: worker for worker in self.workers}
        ready = wait([*by_connection, *by_sentinel, self.error_reader])
        if self.error_reader in ready:
            self._relay()
        for connection in ready:
            if connection in by_connection:
                yield from self._receive(by_connection[connection])
        for sentinel in ready:
            if sentinel in by_sentinel:
                yield from self._buried(by_sentinel[sentinel], waiting)

    def _receive(self, worker: _Worker) -> Iterator[tuple[int, Outcome]]:
        while True:
            try:
                if not worker.connection.poll():
                    return
                message = worker.connection.recv()
            except (EOFError, OSError):  # it has died: its sentinel tells how
                return
            if message[0] == "begin":
                worker.begun = worker.started = True
                self.failed_starts = 0
            else:
                _done, index, failure, messages = message
                worker.job, worker.begun = None, False
                yield index, (failure, messages)

    def _buried(self, worker: _Worker, waiting: deque[tuple[int, str, str]]) -> Iterator[tuple[int, Outcome]]:
        """A worker has ended: its last news, then its file's failure (or
        the file back in the queue if it had not begun it)."""
        yield from self._receive(worker)
        worker.process.join()
        worker.connection.close()
        self.workers.remove(worker)
        if worker.job is None:
            return
        index, path, _target = worker.job
        if worker.begun:
            yield index, (_death(path, worker.process.exitcode), [])
            return
        waiting.appendleft(worker.job)
        if not worker.started:
            self.failed_starts += 1
            if self.failed_starts >= MAX_FAILED_STARTS:
                raise RuntimeError("batch workers end before they begin a file"
                                   f" ({exit_description(worker.process.exitcode)})")

    def _relay(self) -> None:
        """Pass on the complete lines the workers wrote on their stderr."""
        fd = self.error_reader.fileno()
        while True:
            try:
                chunk = os.read(fd, 1 << 16)
            except BlockingIOError:
                break
            if not chunk:
                break
            self.error_text += chunk
        *lines, self.error_text = self.error_text.split(b"\n")
        if len(self.error_text) > 1 << 16:  # no end of line in sight: pass it on as it is
            lines.append(self.error_text)
            self.error_text = b""
        for line in lines:
            self.stderr(line.decode("utf-8", "backslashreplace"))

    def stop(self) -> None:
        """SIGTERM every worker (each removes its temporary file and ends),
        SIGKILL those that have not ended within STOP_SECONDS."""
        import time

        for worker in self.workers:
            worker.process.terminate()
        deadline = time.monotonic() + STOP_SECONDS
        for worker in self.workers:
            worker.process.join(timeout=max(0.0, deadline - time.monotonic()))
        for worker in self.workers:
            if worker.process.exitcode is None:
                worker.process.kill()
                worker.process.join(timeout=1)
        self._close()

    def close(self) -> None:
        """Let the idle workers end, then pass on the last of their stderr."""
        for worker in self.workers:
            _send(worker.connection, None)
        for worker in self.workers:
            worker.process.join(timeout=5)
        self._relay()
        if self.error_text:
            self.stderr(self.error_text.decode("utf-8", "backslashreplace"))
        self.stop()  # any that has not ended

    def _close(self) -> None:
        for worker in self.workers:
            worker.connection.close()
        self.workers = []
        for end in (self.watch_writer, self.watch_reader, self.error_writer, self.error_reader):
            end.close()


def _death(path: str, exitcode: int | None) -> FileFailure:
    """The failure of the file whose worker ended with ``exitcode`` while converting it."""
    name = printable(path)
    if exitcode == -getattr(signal, "SIGKILL", 9):
        return FileFailure(f"{name}: the process converting it was killed (SIGKILL; out of memory?)")
    if exitcode is not None and exitcode > 128 and exitcode - 128 in STOPPING_SIGNALS:
        return FileFailure(f"{name}: the process converting it was stopped by {signal.Signals(exitcode - 128).name}")
    return FileFailure(f"{name}: the process converting it {exit_description(exitcode)}", internal=True)


def _send(connection: Any, message: Any) -> bool:
    """Send ``message`` to a worker; False if it has gone."""
    with holding_sigpipe():
        try:
            connection.send(message)
        except OSError:  # EPIPE, ECONNRESET: the worker has died
            return False
    return True


# ---------------------------------------------------------------- in the worker


def _work(parent: int, connection: Any, watch_reader: Any, watch_writer: Any, error_reader: Any,
          error_writer: Any, fixed: tuple[str | None, str, ConvertOptions], death_signal: bool,
          inherited: list[Any]) -> None:
    """A worker's life: stop on the batch's signals, die with the parent,
    leave the caller's streams alone, then convert the files it is sent
    until it is sent None."""
    for end in (*inherited, watch_writer, error_reader):
        end.close()
    handle_worker_signals()
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOPPING_SIGNALS)
    _streams_apart(error_writer)
    die_with_parent(parent, watch_reader, death_signal)
    while True:
        try:
            job = connection.recv()
        except EOFError:
            return
        if job is None:
            return
        index, path, target = job
        connection.send(("begin", index))
        failure, messages = convert_one((path, target, *fixed))
        connection.send(("done", index, failure, messages))


def _streams_apart(error_writer: Any) -> None:
    """Standard input and output on /dev/null, standard error the pipe to
    the parent: a worker never keeps the caller's streams open (a reader
    at the end of a pipeline sees its end when the parent ends)."""
    null = os.open(os.devnull, os.O_RDWR)
    try:
        for fd, source in ((0, null), (1, null), (2, error_writer.fileno())):
            os.dup2(source, fd)
    finally:
        os.close(null)
        error_writer.close()
