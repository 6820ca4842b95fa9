"""The fast parser: tables of numbers parsed by pandas' C engine straight from the file's
bytes, in chunks into columns made once, a large data block by several threads, a small one
(`SMALL_BYTES`, one chunk of rows) read whole and parsed by one call.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = [
    "PARSE_ROWS",
    "PARALLEL_BYTES",
    "MAX_THREADS",
    "parse_table",
    "float_column",
    "parse_rows",
    "thread_count",
]


# rows pandas parses at a time: the memory of parsing is one chunk's, not the file's
PARSE_ROWS = 1 << 18


def parse_table(
    source, shape: tuple[int, int], columns: Sequence[int] | None = None, sep: str = r"\s+"
) -> list[np.ndarray] | None:
    """Whitespace-separated numbers of a binary stream, parsed by pandas' C engine.

    With ``sep=" "`` (faster), the numbers must be separated by one space each, or else
    the result is None: where it is not, it is that of the default, any white space.

    The floats are those ``float()`` reads (round trip). Returns the columns of the
    ``shape`` table as float64 arrays (only its `columns`, if given, in that order), or
    None for anything else (other shape, a field that is not a number, a blank or NaN),
    for which the careful line-by-line path of the reader says what is wrong; the stream
    is closed. The stream is parsed `PARSE_ROWS` rows at a time into the columns, which
    are made once.
    """
    import pandas as pd

    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    rows, width = shape
    keep = list(range(width)) if columns is None else list(columns)
    table = [np.empty(rows, dtype=np.float64) for _ in keep]
    done = 0
    try:
        chunks = pd.read_csv(
            source, sep=sep, header=None, skip_blank_lines=False, engine="c",
            chunksize=PARSE_ROWS, **exact
        )
        with chunks:
            for chunk in chunks:
                count = len(chunk)
                if chunk.shape[1] != width or done + count > rows:
                    return None
                values = [float_column(chunk.iloc[:, j]) for j in range(width)]
                if any(v is None or np.isnan(v).any() for v in values):
                    return None
                for k, j in enumerate(keep):
                    table[k][done : done + count] = values[j]
                done += count
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError, UnicodeDecodeError):
        return None
    finally:
        source.close()
    return table if done == rows else None


def float_column(column) -> np.ndarray | None:
    """A parsed column as float64 (a view of a float column), None if not all numbers."""
    import pandas as pd

    if pd.api.types.is_float_dtype(column) or (
        pd.api.types.is_integer_dtype(column) and not pd.api.types.is_bool_dtype(column)
    ):
        return column.to_numpy(dtype=np.float64)
    return None


# a data block this large is parsed by several threads, each its range of whole lines
PARALLEL_BYTES = 8 << 20
MAX_THREADS = 4


def thread_count(size: int) -> int:
    """Threads for a data block of `size` bytes: one per `PARALLEL_BYTES`, at most the CPUs
    this process may use and `MAX_THREADS`."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, MAX_THREADS, size // PARALLEL_BYTES))


def _line_ranges(source, start: int, stop: int, parts: int, rows: int | None, pool=None):
    """`parts` ranges of whole lines from `start` to `stop` (which the last line reaches
    without its line end) as (first byte, end byte, first row, rows); the rows counted by
    line ends (by the threads of `pool`, if given), or for the last range what `rows`
    leaves."""
    bounds = [start]
    for k in range(1, parts):
        at = max(bounds[-1], start + (stop - start) * k // parts)
        while at < stop:  # the next line end
            piece = source.pread(min(1 << 16, stop - at), at)
            found = piece.find(b"\n")
            if found >= 0:
                at += found + 1
                break
            at += len(piece)
        if at >= stop:
            break
        bounds.append(at)
    bounds.append(stop)
    pairs = list(zip(bounds, bounds[1:], strict=False))

    def counted(k: int) -> int | None:
        (a, b), last = pairs[k], k == len(pairs) - 1
        if last and rows is not None:
            return None  # what the others leave
        return sum(_line_ends(block) for block in source.blocks(a, b)) + last

    counts = list((pool.map if pool is not None else map)(counted, range(len(pairs))))
    if counts[-1] is None:
        counts[-1] = rows - sum(counts[:-1])
    ranges, first = [], 0
    for (a, b), count in zip(pairs, counts, strict=True):
        ranges.append((a, b, first, count))
        first += count
    return ranges, first


def _keep_buffers(reader) -> None:
    """Let pandas' C parser keep its buffers from one chunk to the next where it can be
    told to (pandas >= 3.1, whose own threads do): shrinking them after every chunk to
    grow them again costs about 15 % of the reading time when threads parse at once, in the
    page faults of memory given back and taken again. Where there is no such switch,
    nothing changes but the speed."""
    parser = getattr(getattr(reader, "_engine", None), "_reader", None)
    if hasattr(parser, "trim_after_read"):
        parser.trim_after_read = False


def _line_ends(block: bytes) -> int:
    """How many line ends (LF) `block` holds (numpy's count: faster than bytes.count)."""
    return int(np.count_nonzero(np.frombuffer(block, dtype=np.uint8) == 10))


def parse_rows(
    source,
    start: int,
    stop: int,
    options: Mapping[str, Any],
    *,
    forbidden: tuple[bytes, ...],
    rows: int | None = None,
    width: int | None = None,
    keep: Sequence[int] | None = None,
    nan: bool = True,
) -> tuple[list[np.ndarray], bool] | None:
    """The table of numbers from byte `start` to `stop` (the end of the last line), one
    row a line: (its columns, or those of `keep`, as float64 arrays; whether any is NaN).

    Parsed by pandas' C engine with `options` (``sep``, ``decimal``, ...), `PARSE_ROWS`
    rows at a time as the bytes stream through a `roadprofile.io.source.Window` (refusing
    the `forbidden` bytes and any that is not ASCII), into columns made once; a large
    block by several threads, each its range of lines (whose lines it counts first). None
    for anything else: another number of `rows` or `width` than given, a field that is not
    a number, a NaN unless `nan`, a forbidden byte: the reader's careful path then says
    what is wrong.
    """
    from concurrent.futures import ThreadPoolExecutor

    import pandas as pd

    if int(pd.__version__.split(".")[0]) < 3:  # exact floats, the default from pandas 3 on
        options = {"float_precision": "round_trip", **options}
    threads = thread_count(stop - start)
    if threads == 1 and stop - start <= SMALL_BYTES:
        found = _parse_small(source, start, stop, options, forbidden=forbidden, rows=rows,
                             width=width, keep=keep, nan=nan)
        if found is not _LARGE:
            return found
    with ThreadPoolExecutor(threads) if threads > 1 else contextlib.nullcontext() as pool:
        return _parse_ranges(source, start, stop, options, pool, threads, forbidden=forbidden,
                             rows=rows, width=width, keep=keep, nan=nan)


# a data block of at most this many bytes (and `PARSE_ROWS` lines) is read whole and parsed
# by one call, with none of the chunks' machinery (a Window, a reader per chunk, a frame)
SMALL_BYTES = 1 << 22
_LARGE = object()  # what `_parse_small` says of a block of more than `PARSE_ROWS` lines


def _parse_small(source, start, stop, options, *, forbidden, rows, width, keep, nan):
    """`parse_rows` of a block of at most `SMALL_BYTES`, read at once and parsed by one
    ``read_csv`` call; `_LARGE` for one of more than `PARSE_ROWS` lines, whose chunks
    `_parse_ranges` parses (each inferring its columns' types on its own, as it always did).

    The same tables as the chunks give: one chunk of the same lines, the same checks (the
    `forbidden` and non-ASCII bytes refused before anything is parsed, as the Window would
    end the stream at them), the same columns (copies of the frame's, owned by the caller).
    """
    import pandas as pd

    block = source.pread(stop - start, start)
    if len(block) != stop - start or not block.isascii() or any(b in block for b in forbidden):
        return None
    # the rows the caller declares, else one a line end (LF), as `_line_ranges` counts them
    lines = _line_ends(block) + 1 if rows is None else rows
    if lines < 1:
        return None
    if not nan:  # a NaN refuses the block: no NA markers looked for (5 % of the parse)
        options = {"na_filter": False, **options}
    try:
        parsed = _columns(block, options)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError, UnicodeDecodeError):
        return None
    del block
    size = len(parsed[0]) if parsed else 0
    if size > PARSE_ROWS:  # a row more than a chunk holds: the block is no one chunk
        return _LARGE
    count = len(parsed)
    chosen = list(range(count)) if keep is None else list(keep)
    if size != lines or (width is not None and count != width) or any(j >= count for j in chosen):
        return None
    values = [_float_values(column) for column in parsed]
    if any(v is None for v in values):
        return None  # text among the numbers
    found = any(np.isnan(v).any() for v in values)
    if found and not nan:
        return None
    return [np.array(values[j], dtype=np.float64, copy=True) for j in chosen], found


def _columns(block: bytes, options: Mapping[str, Any]) -> list:
    """The columns pandas' C engine parses from the first ``PARSE_ROWS + 1`` rows of
    `block`, in order: what ``read_csv`` puts in its frame (numpy arrays of the types it
    infers; text as pandas' string arrays), taken from its engine where it gives them
    (pandas' ``read`` of the C parser's wrapper: (index, column names, columns by name)),
    without the frame, which costs a fifth of the parse of a file of 8,000 rows; else
    those of the frame."""
    import io

    import pandas as pd

    reader = pd.read_csv(io.BytesIO(block), header=None, skip_blank_lines=False, engine="c",
                         low_memory=False, chunksize=PARSE_ROWS + 1, **options)
    with reader:
        columns = _engine_columns(reader)
    if columns is not None:
        return columns
    frame = pd.read_csv(io.BytesIO(block), header=None, skip_blank_lines=False, engine="c",
                        low_memory=False, nrows=PARSE_ROWS + 1, **options)
    return [series for _, series in frame.items()]


def _engine_columns(reader) -> list | None:
    """The columns of the first ``PARSE_ROWS + 1`` rows from the C engine of a `read_csv`
    reader of chunks, in order; None where its engine does not give them so."""
    read = getattr(getattr(reader, "_engine", None), "read", None)
    if read is None:
        return None
    try:
        found = read(PARSE_ROWS + 1)
    except StopIteration:  # no rows
        return []
    if not (isinstance(found, tuple) and len(found) == 3 and isinstance(found[2], dict)):
        return None
    names, by_name = list(found[1]), found[2]
    if len(by_name) != len(names) or any(name not in by_name for name in names):
        return None
    return [by_name[name] for name in names]


def _float_values(column) -> np.ndarray | None:
    """`float_column` of a column of `_columns`: a numpy array of numbers (not booleans) as
    float64, None for anything else."""
    if not isinstance(column, np.ndarray):
        return float_column(column)  # a Series of the frame, or pandas' text
    if column.dtype.kind in "fiu":
        return column.astype(np.float64, copy=False)
    return None


def _parse_ranges(source, start, stop, options, pool, parts, *, forbidden, rows, width, keep,
                  nan):
    """`parse_rows` of `parts` ranges, by the threads of `pool` (None: in this thread)."""
    import threading

    import pandas as pd

    ranges, total = _line_ranges(source, start, stop, parts, rows, pool)
    if total < 1 or (rows is not None and total != rows):
        return None
    state: dict[str, Any] = {"columns": None, "keep": None, "width": width, "nan": False}
    failed = threading.Event()
    lock = threading.Lock()

    def columns_for(count: int) -> list[np.ndarray] | None:
        with lock:  # made by the first chunk of any range, for the width it has
            if state["columns"] is None:
                if state["width"] is None:
                    state["width"] = count
                keep_ = list(range(count)) if keep is None else list(keep)
                if count != state["width"] or any(j >= count for j in keep_):
                    return None
                state["keep"] = keep_
                state["columns"] = [np.empty(total, dtype=np.float64) for _ in keep_]
            return state["columns"] if count == state["width"] else None

    def parse(a: int, b: int, first: int, count: int) -> bool:
        window = source.window(a, b, forbidden=forbidden, ascii=True)
        done = 0
        try:
            reader = pd.read_csv(
                window, header=None, skip_blank_lines=False, engine="c",
                chunksize=PARSE_ROWS, low_memory=False, **options
            )
            _keep_buffers(reader)
            with reader:
                for chunk in reader:
                    if failed.is_set():
                        return False
                    values = [float_column(chunk.iloc[:, j]) for j in range(chunk.shape[1])]
                    del chunk
                    if not values or any(v is None for v in values):
                        return False  # text among the numbers
                    columns, size = columns_for(len(values)), values[0].size
                    if columns is None or done + size > count:
                        return False
                    if any(np.isnan(v).any() for v in values):  # in any column
                        if not nan:
                            return False
                        state["nan"] = True
                    for column, j in zip(columns, state["keep"], strict=True):
                        column[first + done : first + done + size] = values[j]
                    done += size
        except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError, UnicodeDecodeError):
            return False
        finally:
            window.close()
        return window.clean and done == count

    def guarded(part) -> bool:
        ok = parse(*part)
        if not ok:
            failed.set()
        return ok

    ok = all(list((pool.map if pool is not None else map)(guarded, ranges)))
    if not ok or state["columns"] is None:
        return None
    return state["columns"], state["nan"]
