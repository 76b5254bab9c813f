"""What every worker process of spline-cli shares (pipeline.batch's file
workers, pipeline.parallel's formatting workers): they start with the
stopping signals blocked, set their own handlers, and die with the parent.

Workers die with the parent: the parent alone holds a watchdog pipe's
write end, whose EOF a thread of the worker waits for, and on Linux
``prctl(PR_SET_PDEATHSIG)`` sends them SIGTERM as well.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

#: How long stopped workers get to remove their temporary files before SIGKILL (the batch stops within a second).
STOP_SECONDS = 0.8
#: The signals that stop a batch or a worker.
STOPPING_SIGNALS = {getattr(signal, name) for name in ("SIGTERM", "SIGINT", "SIGHUP") if hasattr(signal, name)}


@contextmanager
def signals_blocked() -> Iterator[None]:
    """The stopping signals held back in this thread while the block runs
    (what a process forked meanwhile inherits); they arrive after it."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, STOPPING_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def handle_worker_signals(own_outputs: bool = True) -> None:
    """SIGTERM, which the batch sends to stop a worker, removes its temporary
    output (``own_outputs``: the worker writes files of its own; a
    formatting worker of pipeline.parallel writes none, and the temporary
    files it inherits are its parent's) and ends it at once (it does not
    finish its file); SIGINT and SIGHUP, which a terminal sends to the whole
    process group, are left to the parent."""
    from spline_cli.writers.atomic import remove_temporaries

    def stop(signum: int, frame: Any) -> None:
        if own_outputs:
            remove_temporaries()
        os._exit(128 + signum)

    for name, handler in (("SIGTERM", stop), ("SIGINT", signal.SIG_IGN), ("SIGHUP", signal.SIG_IGN)):
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), handler)


def die_with_parent(parent: int, watch_reader: Any, death_signal: bool) -> None:
    """SIGTERM this worker when the parent ends: from Linux itself
    (PR_SET_PDEATHSIG), and anywhere from a thread that waits for the EOF of
    the watchdog pipe, whose write end only the parent holds."""
    if death_signal and sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    threading.Thread(target=_watch, args=(watch_reader,), daemon=True, name="spline-cli watchdog").start()
    if os.getppid() != parent:  # it died before the watch began
        os.kill(os.getpid(), signal.SIGTERM)


def _watch(watch_reader: Any) -> None:
    # The stopping signals stay with the main thread, whose handler removes
    # the temporary file (writers.atomic holds them back while it records one).
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_BLOCK, STOPPING_SIGNALS)
    try:
        watch_reader.recv_bytes()  # nothing is ever sent: this returns at EOF
    except (EOFError, OSError):
        pass
    os.kill(os.getpid(), signal.SIGTERM)
    import time

    time.sleep(1.0)  # the main thread could not act on it (stuck in a long call): end from here
    from spline_cli.writers.atomic import remove_temporaries

    remove_temporaries()
    os._exit(128 + signal.SIGTERM)


def exit_description(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"died of {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"died of signal {-exitcode}"
    return f"ended with exit status {exitcode}"


@contextmanager
def holding_sigpipe() -> Iterator[None]:
    """SIGPIPE blocked in this thread while the block runs: a write onto a
    closed pipe (a worker that has died, a standard error nobody reads)
    fails with EPIPE instead of ending the program, and a SIGPIPE the write
    raised is taken off the pending set before the mask is restored.
    Standard output keeps SIGPIPE: ``| head`` ends the run quietly."""
    pipe = getattr(signal, "SIGPIPE", None)
    if pipe is None or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {pipe})
    try:
        yield
    finally:
        if pipe not in previous and pipe in signal.sigpending():
            signal.sigtimedwait({pipe}, 0)
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def available_cores() -> int:
    """The CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1
