"""One large output formatted on every core (``convert -j N``, default: the
cores there are).

Turning doubles into text is most of a large conversion, and the steps that
do it (orjson.dumps, bytes.replace) hold the GIL throughout: threads would
take turns (bench/gil.py measures it).  So the blocks of samples are
formatted in forked worker processes, and the parent writes their texts in
order, exactly the bytes one core writes:

    parent                                           worker w (of jobs)
    block k into an input slot of worker k % jobs  ---->  format_block(block),
    ("block", slot, shape)                                its text into the
                                                   <----  output slot: ("text", slot, lengths)
    the texts of block k, k+1, ... in order onto the stream (atomically, as ever)

The slots are anonymous shared memory (mmap), mapped before the fork: a
block and its text cross with one copy each, no pickling.  Each worker has
SLOTS slots, so it formats one block while the parent fills the next.  The
samples are evaluated in the parent (about a fifth of the work); a worker
only formats.

Workers are forked once per curve that is large enough to pay for them
(PARALLEL_SAMPLES), with the formatter of that curve (the fork carries it:
nothing is pickled), and end with it.  They die with the parent as batch
workers do (pipeline.batch: PR_SET_PDEATHSIG, a watchdog pipe, the stopping
signals blocked across the fork); a signal or an error in the parent stops
them at once.  A worker that fails sends its error (a DataError, a
MemoryError, anything else as an internal error); a worker that dies is
an error of the conversion; either way the output is not written.
"""

from __future__ import annotations

import errno
import os
import signal
import threading
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING, Any, BinaryIO, NoReturn

import numpy as np

from spline_cli.common.errors import DataError
from spline_cli.pipeline.workers import (
    STOP_SECONDS,
    STOPPING_SIGNALS,
    die_with_parent,
    exit_description,
    handle_worker_signals,
    holding_sigpipe,
    signals_blocked,
)
from spline_cli.writers.atomic import owns_file
from spline_cli.writers.sampled import WRITE_ROWS, TextMap, serial_texts

if TYPE_CHECKING:  # imported with the pool: a run that starts none does not load it
    import mmap

#: SampledCurve.indexed: (the count of blocks, the function that makes block k).
Indexed = tuple[int, Callable[[int], np.ndarray]]

#: A curve of fewer samples is formatted here: forking the workers and
#: passing the blocks costs about what formatting this many samples in
#: parallel saves (measured: tests/test_parallel.py, README "Performance").
PARALLEL_SAMPLES = 1 << 18
#: Slots per worker: one job formatted while the next waits.
SLOTS = 2
#: Blocks a worker makes and formats per job when it makes them itself
#: (SampledCurve.indexed): every hand-off waits for a process to be
#: scheduled, milliseconds on a loaded machine; but a worker holds the
#: texts of SLOTS jobs (~2.4 MB a block) until it is told where they go.
#: 2 (measured, 1M points to CSV -j 2: 4 a job, 153 MB summed RSS; 2, 133 MB; 1, 116 MB, the same CPU time).
GROUP = 2
#: An input slot holds a block of WRITE_ROWS rows of up to 16 float columns
#: (--fields has at most 13); an output slot its text.  Address space only:
#: pages are used as they are touched.  A larger block or text crosses the
#: connection instead.
INPUT_SLOT_BYTES = WRITE_ROWS * 16 * 8
OUTPUT_SLOT_BYTES = 1 << 26


def parallel_texts(jobs: int, threshold: int | None = None) -> TextMap:
    """The TextMap (writers.sampled) that formats the blocks of every curve
    of at least ``threshold`` samples (default PARALLEL_SAMPLES) in ``jobs``
    worker processes; smaller curves, and every curve when jobs is 1, are
    formatted here."""
    if jobs <= 1:
        return serial_texts
    if threshold is None:
        threshold = PARALLEL_SAMPLES

    def texts(format_block: Callable[[np.ndarray], Any], blocks: Iterable[np.ndarray],
              rows: int | None = None, indexed: Indexed | None = None,
              stream: BinaryIO | None = None) -> Iterator[Any]:
        if rows is None or rows < threshold:
            yield from serial_texts(format_block, blocks)
            return
        try:
            pool = _Pool(jobs, format_block, indexed)
        except OSError:  # no process to be had (EAGAIN, ENOMEM): one core does it
            yield from serial_texts(format_block, blocks)
            return
        try:
            if indexed is not None:  # GROUP blocks a job: fewer hand-offs, each of which waits for a process
                blocks = (range(first, min(indexed[0], first + GROUP)) for first in range(0, indexed[0], GROUP))
            if stream is not None and owns_file(stream):
                yield pool.write(blocks, stream)
            else:
                yield from pool.texts(blocks)
        finally:
            pool.stop()

    return texts


class _Worker:
    """A worker process, the parent's end of its connection, and its slots."""

    def __init__(self, process: Any, connection: Any, inputs: list[mmap.mmap], outputs: list[mmap.mmap]) -> None:
        self.process, self.connection, self.inputs, self.outputs = process, connection, inputs, outputs
        #: writing into the file (_Pool.write): the lengths of texts it has said, slot -> bytes,
        #: and how many of the writes it was told have not been confirmed
        self.lengths: dict[int, int] = {}
        self.unwritten = 0


class _Pool:
    """``jobs`` forked workers that format blocks with ``format_block``: the
    blocks they are sent or, given ``indexed`` (SampledCurve.indexed), the
    blocks they make themselves from the indices they are sent."""

    def __init__(self, jobs: int, format_block: Callable[[np.ndarray], Any], indexed: Indexed | None = None) -> None:
        import mmap
        import multiprocessing

        _keep_heap()  # inherited by the workers

        context = multiprocessing.get_context("fork")
        # the parent alone holds the watchdog's write end: its EOF tells the workers that it has gone
        self.watch_reader, self.watch_writer = context.Pipe(duplex=False)
        death_signal = threading.current_thread() is threading.main_thread()
        self.workers: list[_Worker] = []
        try:
            for _ in range(jobs):
                inputs = [mmap.mmap(-1, INPUT_SLOT_BYTES) for _ in range(SLOTS)]
                outputs = [mmap.mmap(-1, OUTPUT_SLOT_BYTES) for _ in range(SLOTS)]
                parent_end, child_end = context.Pipe()
                inherited = [worker.connection for worker in self.workers]
                process = context.Process(
                    target=_work, daemon=True, name="spline-cli formatter",
                    args=(os.getpid(), child_end, self.watch_reader, self.watch_writer, inherited, inputs, outputs,
                          format_block, None if indexed is None else indexed[1], death_signal))
                with signals_blocked():  # the child unblocks them once its own handlers are set
                    process.start()
                child_end.close()
                self.workers.append(_Worker(process, parent_end, inputs, outputs))
        except BaseException:
            self.stop()
            raise

    def texts(self, blocks: Iterable[np.ndarray | range]) -> Iterator[Any]:
        """format_block of every block (or block index), in order: block k goes to worker
        k % jobs, slot (k // jobs) % SLOTS; at most jobs * SLOTS blocks are
        out at a time, and the oldest is always the next one yielded."""
        jobs = len(self.workers)
        pending: deque[tuple[_Worker, int]] = deque()
        for index, block in enumerate(blocks):
            if len(pending) == jobs * SLOTS:
                yield self._result(*pending.popleft())
            worker = self.workers[index % jobs]
            slot = (index // jobs) % SLOTS
            self._send(worker, slot, block)
            pending.append((worker, slot))
        while pending:
            yield self._result(*pending.popleft())

    def write(self, blocks: Iterable[np.ndarray | range], stream: BinaryIO) -> int:
        """The texts of every block (or block index) written into ``stream``
        (a file of this process's own: owns_file) by the workers themselves,
        in order from its position, which is then moved past them; returns
        their length.  Block k goes to worker k % jobs as in texts; the
        worker formats it and says the text's length, which gives the
        offset of the next (their running sum), and writes it (os.pwrite)
        once told its offset, meanwhile formatting its next block."""
        stream.flush()
        start = stream.tell()
        descriptor = stream.fileno()
        for worker in self.workers:
            self._send_file(worker, descriptor)
        jobs = len(self.workers)
        pending: deque[tuple[_Worker, int]] = deque()
        written = 0
        for index, block in enumerate(blocks):
            if len(pending) == jobs * SLOTS:
                written += self._place(*pending.popleft(), start + written)
            worker = self.workers[index % jobs]
            self._send(worker, (index // jobs) % SLOTS, block, write=True)
            pending.append((worker, (index // jobs) % SLOTS))
        while pending:
            written += self._place(*pending.popleft(), start + written)
        for worker in self.workers:  # every text is in the file before the stream goes on
            while worker.unwritten:
                self._receive(worker)
        stream.seek(start + written)
        return written

    def _place(self, worker: _Worker, slot: int, offset: int) -> int:
        """Wait for the length of the text of ``slot`` and tell the worker
        to write it at ``offset``; returns the length."""
        while slot not in worker.lengths:
            self._receive(worker)
        length = worker.lengths.pop(slot)
        self._tell(worker, ("at", slot, offset, None, None))
        worker.unwritten += 1
        return length

    def _receive(self, worker: _Worker) -> None:
        """One message of a worker that writes its texts: a length noted,
        a write counted, an error raised."""
        message = self._message(worker)
        if message[0] == "length":
            worker.lengths[message[1]] = message[2]
        elif message[0] == "written":
            worker.unwritten -= 1
        elif message[0] == "os":
            raise OSError(*message[1])
        else:
            self._failure(message)

    def _send_file(self, worker: _Worker, descriptor: int) -> None:
        """The output file's descriptor to a worker (SCM_RIGHTS), which writes its texts into it."""
        from multiprocessing.reduction import send_handle

        self._tell(worker, ("file", 0, None, None, None))
        with holding_sigpipe():
            try:
                send_handle(worker.connection, descriptor, worker.process.pid)
            except OSError:  # it has died: the next message tells how
                pass

    def _send(self, worker: _Worker, slot: int, block: np.ndarray | range, write: bool = False) -> None:
        if isinstance(block, range):  # the worker makes them
            message: tuple = ("make", slot, (block.start, block.stop), None, write)
        elif (block := np.asarray(block)).dtype == np.float64 and block.nbytes <= INPUT_SLOT_BYTES:
            np.frombuffer(worker.inputs[slot], dtype=np.float64, count=block.size).reshape(block.shape)[...] = block
            message = ("block", slot, block.shape, None, write)
        else:  # a larger block, or another kind of array: through the connection
            message = ("block", slot, block.shape, block, write)
        self._tell(worker, message)

    def _tell(self, worker: _Worker, message: tuple) -> None:
        with holding_sigpipe():  # a worker that has died fails the write (EPIPE), it does not kill this process
            try:
                worker.connection.send(message)
            except OSError:  # it has died: _result tells how
                pass

    def _message(self, worker: _Worker) -> tuple:
        try:
            return worker.connection.recv()
        except (EOFError, OSError):
            raise self._death(worker) from None

    def _result(self, worker: _Worker, slot: int) -> Any:
        message = self._message(worker)
        kind = message[0]
        if kind == "text":
            _, slot, lengths, several = message
            texts, at = [], 0
            for length in lengths:
                texts.append(worker.outputs[slot][at : at + length])
                at += length
            return tuple(texts) if several else texts[0]
        if kind == "large":
            return message[2]
        self._failure(message)

    @staticmethod
    def _failure(message: tuple) -> NoReturn:
        """The error a worker's message reports."""
        kind = message[0]
        if kind == "data":
            raise DataError(*message[1])
        if kind == "memory":
            raise MemoryError
        raise RuntimeError(f"a formatting worker failed: {message[1]}")

    def _death(self, worker: _Worker) -> BaseException:
        """The error of a worker that has ended before sending its text."""
        worker.process.join(timeout=STOP_SECONDS)
        code = worker.process.exitcode
        if code is not None and code < 0 and -code == getattr(signal, "SIGKILL", 9):
            return DataError("a process formatting the output was killed (SIGKILL; out of memory?): nothing was"
                             " written; try --jobs 1")
        if code is not None and code > 128 and code - 128 in STOPPING_SIGNALS:
            return DataError(f"a process formatting the output was stopped by {signal.Signals(code - 128).name}:"
                             " nothing was written")
        return RuntimeError(f"a process formatting the output {exit_description(code)}")

    def stop(self) -> None:
        """End the workers now: SIGTERM (an idle worker has nothing left to
        do, a busy one is stopped early: the parent has failed or been
        stopped), SIGKILL for any still there after STOP_SECONDS."""
        import time

        for worker in self.workers:
            worker.connection.close()
            if worker.process.exitcode is None:
                worker.process.terminate()
        deadline = time.monotonic() + STOP_SECONDS
        for worker in self.workers:
            worker.process.join(timeout=max(0.0, deadline - time.monotonic()))
            if worker.process.exitcode is None:
                worker.process.kill()
                worker.process.join(timeout=1)
        for worker in self.workers:
            for area in (*worker.inputs, *worker.outputs):
                area.close()
        self.workers = []
        for end in (self.watch_reader, self.watch_writer):
            end.close()


def _keep_heap() -> None:
    """glibc's malloc told to serve blocks of up to 32 MB from the heap and
    to keep up to 16 MB of freed heap (mallopt): by default each large
    temporary (a block's arrays, a text of megabytes) is a fresh mmap,
    every one of its pages a page fault to zero, and in a forked worker,
    whose heap is copy-on-write, that was a third of its time (measured:
    ~1,500 faults per block; 16 MB rather than 64: what is kept counts
    in each worker's RSS).  The heap freed so far is returned first
    (malloc_trim), so that the workers start with less of it resident."""
    try:
        import ctypes

        libc = ctypes.CDLL(None)
        libc.malloc_trim(0)  # the freed heap back to the system first: the workers inherit less of it
        libc.mallopt(-3, 32 << 20)  # M_MMAP_THRESHOLD
        libc.mallopt(-1, 16 << 20)  # M_TRIM_THRESHOLD
    except (OSError, AttributeError):  # not glibc: the default allocation stays
        pass


# ---------------------------------------------------------------- in the worker


def _work(parent: int, connection: Any, watch_reader: Any, watch_writer: Any, inherited: list[Any],
          inputs: list[mmap.mmap], outputs: list[mmap.mmap], format_block: Callable[[np.ndarray], Any],
          make: Callable[[int], np.ndarray] | None, death_signal: bool) -> None:
    """A worker's life: stop on SIGTERM, die with the parent, leave the
    caller's standard input and output alone, then format the blocks it is
    sent until its connection ends."""
    for end in (*inherited, watch_writer):
        end.close()
    handle_worker_signals(own_outputs=False)  # the temporary output is the parent's
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOPPING_SIGNALS)
    null = os.open(os.devnull, os.O_RDWR)  # a reader of the caller's stdout sees its end when the parent ends
    for fd in (0, 1):
        os.dup2(null, fd)
    os.close(null)
    die_with_parent(parent, watch_reader, death_signal)
    output = None  # the descriptor of the file it writes its texts into (_Pool.write)
    held: dict[int, list[bytes]] = {}  # the texts of each slot waiting for their offset
    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):  # the parent has closed it (or gone): nothing to clean up
            os._exit(0)
        kind, slot, shape, block, write = message
        try:
            if kind == "file":
                from multiprocessing.reduction import recv_handle

                if output is not None:
                    os.close(output)
                output = recv_handle(connection)
                continue
            if kind == "at":  # shape: the offset
                _write_at(output, held.pop(slot), shape)
                answer: tuple = ("written", slot)
            elif kind == "make":  # shape: the blocks' indices, first and stop
                results = [format_block(make(index)) for index in range(*shape)]
                answer = _held(results, slot, held) if write else _answer(_joined(results), slot, outputs[slot])
            else:
                if block is None:
                    count = int(np.prod(shape))
                    block = np.frombuffer(inputs[slot], dtype=np.float64, count=count).reshape(shape)
                result = format_block(block)
                answer = _held([result], slot, held) if write else _answer(result, slot, outputs[slot])
        except OSError as error:  # writing the file (a full disk): the parent's "cannot write"
            answer = ("os", (error.errno, error.strerror))
        except DataError as error:
            answer = ("data", (error.message, error.source, error.line, error.column))
        except MemoryError:
            answer = ("memory",)
        except Exception as error:  # a bug: the parent reports it as an internal error
            answer = ("internal", f"{type(error).__name__}: {error}")
        try:
            connection.send(answer)
        except OSError:  # the parent has gone
            os._exit(0)


def _held(texts: list[bytes], slot: int, held: dict[int, list[bytes]]) -> tuple:
    """Keep a job's texts until the parent gives their offset; the message with their length."""
    held[slot] = texts
    return ("length", slot, sum(len(text) for text in texts))


def _write_at(descriptor: int | None, texts: list[bytes], offset: int) -> None:
    """The texts, one after the other, into the file at ``offset`` (os.pwrite:
    the file's own position, which the parent's stream uses, does not move)."""
    if descriptor is None:
        raise RuntimeError("no output file to write into")
    for text in texts:
        view = memoryview(text)
        while view:
            done = os.pwrite(descriptor, view, offset)
            if done == 0:
                raise OSError(errno.EIO, os.strerror(errno.EIO))
            view, offset = view[done:], offset + done


def _joined(results: list[Any]) -> Any:
    """The texts of consecutive blocks as one (per key, for tuples of texts;
    arrays, such as bounds, one after the other along their first axis)."""
    if isinstance(results[0], np.ndarray):
        return np.concatenate(results)
    if isinstance(results[0], tuple):
        return tuple(b"".join(texts) for texts in zip(*results, strict=True))
    return b"".join(results)


def _answer(result: Any, slot: int, output: mmap.mmap) -> tuple:
    """The message for ``result``: its texts copied into the output slot, or,
    if they do not fit, the result itself."""
    texts = result if isinstance(result, tuple) else (result,)
    if not all(isinstance(text, (bytes, bytearray)) for text in texts):  # another result (bounds): pickled
        return ("large", slot, result)
    lengths = tuple(len(text) for text in texts)
    if sum(lengths) > len(output):
        return ("large", slot, result)
    at = 0
    for text, length in zip(texts, lengths, strict=True):
        output[at : at + length] = text
        at += length
    return ("text", slot, lengths, isinstance(result, tuple))
