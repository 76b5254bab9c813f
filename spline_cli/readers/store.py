"""Point storage that keeps memory flat for any input size.

Readers append parsed rows to a PointStore.  Small inputs stay in memory;
past ``spill_rows`` rows the store moves to an anonymous temporary file, and
the conversion reads back only the slices it is working on (a segment needs
four points: the lecture's local control).  A store looks enough like an
(n, dims) array for the builders: ``shape``, ``len``, slicing with ``[a:b]``
and ``np.asarray`` (which reads everything).
"""

from __future__ import annotations

import os

import numpy as np

#: Rows kept in memory before a store spills to a temporary file.
SPILL_ROWS = 1 << 18


class PointStore:
    """An append-only (n, dims) float64 table, in memory or spilled to disk."""

    def __init__(self, dims: int, spill_rows: int = SPILL_ROWS) -> None:
        self.dims = dims
        self.spill_rows = spill_rows
        self._parts: list[np.ndarray] = []
        self._buffered = 0
        self._rows = 0
        self._file = None
        self._array: np.ndarray | None = None

    # -- writing
    def append(self, rows: np.ndarray) -> None:
        rows = np.ascontiguousarray(rows, dtype=np.float64).reshape(-1, self.dims)
        if rows.shape[0] == 0:
            return
        self._array = None
        self._parts.append(rows)
        self._buffered += rows.shape[0]
        self._rows += rows.shape[0]
        if self._buffered >= self.spill_rows:
            self._spill()

    def _spill(self) -> None:
        if self._file is None:
            import tempfile

            self._file = tempfile.TemporaryFile(prefix="spline-cli-")
        self._file.seek(0, 2)
        for part in self._parts:
            self._file.write(part.tobytes())
        self._parts = []
        self._buffered = 0

    # -- reading
    @property
    def shape(self) -> tuple[int, int]:
        return (self._rows, self.dims)

    @property
    def spilled(self) -> bool:
        return self._file is not None

    def __len__(self) -> int:
        return self._rows

    def read(self, start: int, stop: int) -> np.ndarray:
        """Rows start..stop-1 as a new array."""
        start, stop = max(0, start), min(self._rows, stop)
        if stop <= start:
            return np.empty((0, self.dims))
        if self._file is None:
            return self._memory()[start:stop].copy()
        if self._parts:
            self._spill()
        self._file.flush()
        # os.pread, not seek and read: worker processes forked from this one
        # (pipeline.parallel) share the file's offset, and one's seek moved
        # another's read (wrong samples with -j 2, from whichever block read second)
        row_bytes = 8 * self.dims
        size, offset = (stop - start) * row_bytes, start * row_bytes
        data = bytearray(size)
        view, done = memoryview(data), 0
        descriptor = self._file.fileno()
        while done < size:
            count = os.preadv(descriptor, [view[done:]], offset + done)
            if count == 0:
                raise OSError(f"the point store's file ends at byte {offset + done} of {offset + size}")
            done += count
        return np.frombuffer(data, dtype=np.float64).reshape(-1, self.dims)

    def _memory(self) -> np.ndarray:
        if self._array is None:
            if not self._parts:
                self._array = np.empty((0, self.dims))
            elif len(self._parts) == 1:
                self._array = self._parts[0]
            else:
                self._array = np.concatenate(self._parts)
                self._parts = [self._array]
        return self._array

    def __getitem__(self, key):
        if isinstance(key, slice):
            start, stop, step = key.indices(self._rows)
            rows = self.read(start, stop)
            return rows if step == 1 else rows[::step]
        if isinstance(key, (int, np.integer)):
            index = int(key) + (self._rows if key < 0 else 0)
            if not 0 <= index < self._rows:
                raise IndexError(key)
            return self.read(index, index + 1)[0]
        return np.asarray(self)[key]

    def __array__(self, dtype=None, copy=None):
        array = self.read(0, self._rows) if self._file is not None else self._memory()
        return array if dtype is None else array.astype(dtype)

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
