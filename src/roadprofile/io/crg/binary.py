"""OpenCRG binary data (KDBI, KRBI: big-endian float64 or float32, records one after the
other, the last 80-byte block padded with NaN), read a column at a time from the file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from roadprofile.io.crg.header import RECORD
from roadprofile.io.source import Source
from roadprofile.profile import ProfileError

__all__ = ["binary_data", "BinaryGrid", "grid_column"]

def binary_data(path: Path, source: Source, offset: int, count: int, dtype: np.dtype):
    """The records of binary data, checked whole and NaN padding cut off; their columns
    are read from the file as asked (`BinaryGrid`)."""
    size = source.size - offset
    extra = size % dtype.itemsize
    if extra and not source.pread(extra, source.size - extra).strip():
        size -= extra  # a line end added after the binary data
    if size % RECORD:
        raise ProfileError(
            f"{path}: truncated binary data: {size} bytes after the separator; expected "
            f"whole records of {RECORD} bytes"
        )
    total = size // dtype.itemsize
    nrec = total // count
    record = count * dtype.itemsize
    if not np.isnan(source.array(dtype, offset + nrec * record, total - nrec * count)).all():
        raise ProfileError(
            f"{path}: truncated binary data: {total} values are not whole records of "
            f"{count} and the rest is not NaN padding"
        )
    per = max(1, _BINARY_BLOCK // record)
    while nrec:  # NaN padding of the last block: the records from the end that are all NaN
        k = min(nrec, per)
        block = source.array(dtype, offset + (nrec - k) * record, k * count).reshape(k, count)
        filled = np.flatnonzero(~np.isnan(block).all(axis=1))
        if filled.size:
            nrec += int(filled[-1]) + 1 - k
            break
        nrec -= k
    if nrec == 0:
        raise ProfileError(f"{path}: no data after the separator")
    return BinaryGrid(source, offset, count, dtype, nrec)

_BINARY_BLOCK = 1 << 20  # bytes of binary records read at a time


class BinaryGrid:
    """Binary records (`nrec` of `count` values of `dtype` from byte `offset`), read a
    column at a time as float64 (``grid[:, j]``, a new array): only the columns a cut
    needs are made, through a block of records."""

    def __init__(self, source: Source, offset: int, count: int, dtype: np.dtype,
                 nrec: int) -> None:
        self._source, self._offset, self._dtype = source, offset, dtype
        self.shape = (nrec, count)

    def __getitem__(self, key) -> np.ndarray:
        rows, column = key
        if rows != slice(None):
            raise IndexError("binary records are read a whole column at a time")
        nrec, count = self.shape
        record = count * self._dtype.itemsize
        per = max(1, _BINARY_BLOCK // record)
        values = np.empty(nrec, dtype=np.float64)
        for r in range(0, nrec, per):
            k = min(per, nrec - r)
            block = self._source.array(self._dtype, self._offset + r * record, k * count)
            values[r : r + k] = block.reshape(k, count)[:, column]
        return values


def grid_column(grid, column: int) -> np.ndarray:
    """Column `column` of the records as a new float64 array."""
    values = grid[:, column]
    return values if isinstance(grid, BinaryGrid) else values.astype(np.float64)
