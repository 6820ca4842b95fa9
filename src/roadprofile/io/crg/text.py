"""OpenCRG text data (LDFI, LRFI: fixed-width fields, a record over one or more lines): the
usual records cut out by position and parsed by pandas' C engine, anything else line by
line so that a message names the line at fault.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from roadprofile.io.crg.header import RECORD
from roadprofile.io.fastparse import parse_table
from roadprofile.io.messages import clip
from roadprofile.io.source import Source
from roadprofile.profile import ProfileError

__all__ = ["RECORDS", "read_text_data", "fast_text_data", "text_data"]


def read_text_data(path: Path, source: Source, offset: int, first: int, count: int, width: int):
    """The text data from byte `offset` (file line `first` on) as (records, `count`) floats
    and the file line of every record: by the fast path if it takes them, else the careful
    one."""
    fast = fast_text_data(source, offset, first, count, width)
    if fast is not None:
        return fast
    return text_data(path, source.data[offset:], first, count, width)

def text_data(path: Path, body: bytes, first: int, count: int, width: int):
    per_line = RECORD // width
    lines_per_record = -(-count // per_line)
    lines = body.split(b"\n")
    lines = [line.rstrip(b"\r") for line in lines]
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise ProfileError(f"{path}: no data after the separator on line {first - 1}")
    nrec, extra = divmod(len(lines), lines_per_record)
    if extra:
        raise ProfileError(
            f"{path}: truncated data: line {first + len(lines) - 1} is line {extra} of a "
            f"record of {lines_per_record} lines ({count} values, {per_line} per line)"
        )
    too_long = next((i for i, line in enumerate(lines) if len(line.rstrip()) > RECORD), None)
    if too_long is not None:
        raise ProfileError(
            f"{path}: line {first + too_long}: {len(lines[too_long].rstrip())} characters; "
            f"expected data records of at most {RECORD}"
        )
    span = per_line * width
    text = b"".join(line[:span].ljust(span) for line in lines)
    cells = np.frombuffer(text, dtype=f"S{width}").reshape(nrec, lines_per_record * per_line)
    fields = np.char.strip(cells[:, :count])
    record_lines = first + lines_per_record * np.arange(nrec)

    def line_of(row: int, col: int) -> int:
        return int(record_lines[row]) + col // per_line

    blank = np.argwhere(fields == b"")
    if blank.size:
        row, col = blank[0]
        raise ProfileError(
            f"{path}: line {line_of(row, col)}: value {col + 1} of the record is blank "
            f"(truncated line?); expected {count} values of {width} characters, a missing "
            f"one as a placeholder starting with *"
        )
    missing = np.char.startswith(fields, b"*")
    fields = np.where(missing, b"nan", fields)
    underscore = np.argwhere(np.char.find(fields, b"_") >= 0)
    if underscore.size:  # float() takes "2_000" for 2000; a number has no underscore
        row, col = underscore[0]
        raise ProfileError(
            f"{path}: line {line_of(row, col)}: {fields[row, col].decode('latin-1')!r} (value "
            f"{col + 1} of the record) is not a number; expected numbers of {width} characters"
        )
    fields = np.char.replace(np.char.replace(fields, b"D", b"E"), b"d", b"e")
    try:
        return fields.astype(np.float64), record_lines
    except ValueError:
        pass
    for (row, col), token in np.ndenumerate(fields):
        try:
            float(token)
        except ValueError:
            raise ProfileError(
                f"{path}: line {line_of(row, col)}: {clip(token.decode('latin-1'))!r} (value "
                f"{col + 1} of the record) is not a number; expected numbers of {width} "
                f"characters"
            ) from None
    raise AssertionError("a value failed to convert but none fails alone")  # pragma: no cover

# bytes that the fast path leaves to the careful one: missing values, underscores, Fortran
# exponents, separators of the C engine's own
_NOT_FAST = (b"*", b"_", b"D", b"d", b"\t", b",", b'"', b"#", b"\x0b", b"\x0c", b"\x00")
# records parsed at a time by the fast path
RECORDS = 1 << 17


def fast_text_data(source: Source, offset: int, first: int, count: int, width: int):
    """`text_data` for the usual data: records of whole lines, every field `width`
    characters wide, one line end throughout; the fields are cut out by position and
    parsed by pandas' C engine, `RECORDS` records at a time as they are read. None for
    anything else (the careful path names the line of whatever is wrong)."""
    per_line = RECORD // width
    lines_per_record = -(-count // per_line)
    fields = [min(per_line, count - k * per_line) for k in range(lines_per_record)]
    start = source.pread(4096, offset)
    newline = start.find(b"\n")
    if newline < 0:
        return None
    ending = b"\r\n" if start[newline - 1 : newline] == b"\r" else b"\n"
    stop = source.end_of_text(offset) - offset  # the data's length without the last line end
    if source.size - offset - stop > len(ending):
        return None
    record = sum(fields) * width + lines_per_record * len(ending)
    nrec, rest = divmod(stop + len(ending), record)
    if rest or nrec < 1:
        return None
    # the byte offsets of the lines' fields and of the line ends within a record
    cells, ends, at = [], [], 0
    for n in fields:
        cells.append((at, n))
        at += n * width
        ends.append(at)
        at += len(ending)
    grid = np.empty((nrec, count), dtype=np.float64)
    for done in range(0, nrec, RECORDS):
        size = min(RECORDS, nrec - done)
        block = _records_text(source, offset + done * record, size, record, ending, cells,
                              ends, count, width, done + size == nrec)
        if block is None:
            return None
        values = parse_table(io.BytesIO(block), (len(block) // (count * (width + 1)), count))
        if values is None:
            return None  # a blank field, or a NaN the careful path reads as it always did
        for j, column in enumerate(values):
            grid[done : done + column.size, j] = column
    return grid, range(first, first + lines_per_record * nrec, lines_per_record)


def _records_text(source, at, nrec, record, ending, cells, ends, count, width, last):
    """`nrec` records from byte `at` as text the C engine splits: every field followed by a
    space, every record by a line end; None if they are not the usual records."""
    data = source.pread(nrec * record, at)
    if any(byte in data for byte in _NOT_FAST) or not data.isascii():
        return None
    if len(data) < nrec * record - len(ending):
        return None
    raw = np.frombuffer(data, dtype=np.uint8)
    view = np.lib.stride_tricks.as_strided(
        raw, shape=(nrec, record - len(ending)), strides=(record, 1), writeable=False
    )
    # the line end of the file's last record is not looked at (the end of the data is)
    full = nrec - 1 if last else nrec
    for end in ends[:-1]:  # line ends inside a record
        for j, byte in enumerate(ending):
            if not (view[:, end + j] == byte).all():
                return None
    last = raw[: full * record].reshape(full, record)[:, ends[-1] :]
    if not (last == np.frombuffer(ending, dtype=np.uint8)).all():
        return None
    text = np.full((nrec, count, width + 1), ord(" "), dtype=np.uint8)
    column = 0
    for cell, n in cells:  # slices, line by line of the record: no gather byte by byte
        text[:, column : column + n, :width] = view[:, cell : cell + n * width].reshape(
            nrec, n, width
        )
        column += n
    text[:, -1, width] = ord("\n")
    return text.tobytes()
