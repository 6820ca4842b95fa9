"""ERD files (UMTRI's format, the exchange format of ProVAL and LTPP profile data): text
ERD read (one channel of several, units from UNITSNAM and XUNITS) and written.

An ERD file is a text header and then the numbers (UMTRI's ERD file specification)::

    ERDFILEV2.00                                       line 1: the format and version
          1,   2177,     -1,      1,      5,         0.25,     -1,
    TITLE   profile_1                                  keyword lines: 8-character keyword,
    SHORTNAMElev                                       then the value; per-channel values in
    UNITSNAMm                                          columns 8 characters wide
    XUNITS  m
    END                                                end of the header
    583.137                                            one row per sample, a value per channel

Line 2 holds, comma separated: the number of channels, the number of rows (samples per
channel), -1 for text data, two layout codes, the sample interval in XUNITS, and one more
code. Fields 1, 2, 3 and 6 are read; the codes are written as LTPP's text ERD files
have them (1, 5 and -1). Binary ERD keeps the numbers in a separate ``.bin`` file, which
is not supported: export text ERD instead. The start distance, which line 2 does not
carry, is written on an ``XSTART`` line (other readers skip keywords they do not know).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from roadprofile.io.fastparse import parse_rows
from roadprofile.io.formats import Format, RawProfile, channel_name, one_grid
from roadprofile.io.messages import LISTED, clip, listing
from roadprofile.io.source import MORE, Source
from roadprofile.io.text import (
    add_header_field,
    decode_text,
    gap_text,
    header_field,
    number,
    one_line,
    parse_gaps,
)
from roadprofile.io.units import resolve_unit, split_units
from roadprofile.profile import Profile, ProfileError

__all__ = ["FORMAT", "MAGIC"]

MAGIC = "ERDFILEV2.00"
_KEY_WIDTH = 8  # keywords and per-channel names are 8 characters wide
# the keyword lines this module reads (others are skipped)
KEYWORDS = ("TITLE", "SHORTNAM", "LONGNAME", "UNITSNAM", "XUNITS", "XSTART")
# the processing history, one step a line, as `write` records it (other readers skip it)
HISTORY = "HISTORY"
# the filled spans [m] of meta["gaps"], "start end, start end" (other readers skip it)
GAPS = "GAPS"
# a count the file declares is refused if the file could not hold it: a value in a text file
# takes at least a digit and a separator
MIN_VALUE_BYTES = 2
# keyword lines whose text may be a "key: value" field of meta["header"]
_COMMENTS = ("COMMENT", "COMMENTS", "NOTE", "NOTES", "REMARK", "REMARKS")
_SMALLEST = float(np.finfo(np.float64).tiny)
# line-2 fields 3, 4, 5 and 7 of a text ERD file, as LTPP writes them
_TEXT_LAYOUT = (-1, 1, 5, -1)
_CHUNK = 20_000  # rows per written chunk


# -- reading -------------------------------------------------------------------------------
def read(path: Path, source: Source, *, units: Any = None, channel: Any = None) -> RawProfile:
    """Read one channel of a text ERD file.

    Parameters
    ----------
    path : Path
        The file (for messages).
    source : Source
        Its content.
    units : str, pair or mapping, optional
        Elevation unit (a string), or (distance, elevation) units, for a file without
        ``UNITSNAM`` / ``XUNITS``. Default: metres, noted in the history.
    channel : str or int, optional
        The channel, by ``SHORTNAM``/``LONGNAME`` or 0-based index; required when the
        file holds more than one.

    Returns
    -------
    RawProfile
        The channel's elevations [m] on the grid the file declares.

    References
    ----------
    University of Michigan Transportation Research Institute, Engineering Research
    Division, "The ERD File Specification",
    http://www.umtri.umich.edu/divisionPage.php?pageID=118 (the format of the RoadRuf
    and ProVAL software and of LTPP profile data).
    """
    head = _header(path, source)
    if isinstance(head, str):
        raise ProfileError(f"{path}: line 1 is {head!r}; expected an ERD file starting {MAGIC}")
    lines, body, end, header = head.lines, head.body, head.end, head.keywords
    nchan, nrows, layout, dx = head.nchan, head.nrows, head.layout, head.dx
    names = list(head.names)
    index = _pick_channel(path, channel, names, head.long_names)
    elevation = None if body is None else fast_channel(source, body, nrows, nchan, index)
    fast = elevation is not None
    if not fast:  # the careful path, on every line
        if body is not None:
            lines = decode_text(path, source.data, "ERD").splitlines()
        values = numbers_by_line(path, lines, end, layout)
        expected = nrows * nchan
        if values.size < expected:
            raise ProfileError(
                f"{path}: truncated ERD: line 2 declares {nrows} rows of {nchan} channel(s) "
                f"({expected} values) but {values.size} follow END (about "
                f"{values.size // nchan} rows)"
            )
        if values.size > expected:
            raise ProfileError(
                f"{path}: line 2 declares {nrows} rows of {nchan} channel(s) ({expected} "
                f"values) but {values.size} follow END; expected the count line 2 declares"
            )
        elevation = values.reshape(nrows, nchan)[:, index]
    # the careful path's lines are the whole file's, decoded as one: its header's fields
    # are read from them (a header decoded alone may be decoded otherwise)
    history, fields = (list(head.history), dict(head.fields)) if fast else _header_fields(
        lines[2:end]
    )

    notes: list[str] = []
    given_x, given_z = split_units(units)
    unit_names = _channel_field(header.get("UNITSNAM"), nchan)
    if header.get("UNITSNAM") is not None and unit_names is None:
        raise ProfileError(
            f"{path}: UNITSNAM {clip(header['UNITSNAM'].strip())!r} does not give one unit for "
            f"each "
            f"of the {nchan} channel(s)"
        )
    declared_z = unit_names[index] if unit_names else None
    xunits = (header.get("XUNITS") or "").split()
    fx, ux = resolve_unit(xunits[0] if xunits else None, given_x, "distance", str(path), notes)
    fz, uz = resolve_unit(declared_z, given_z, "elevation", str(path), notes)
    start = _start(path, header.get("XSTART"), notes)
    gaps = head.gaps if fast else _gaps(lines[2:end])
    meta = {
        "source": str(path),
        "format": "erd",
        "units": {"distance": ux, "elevation": uz},
        "channel": names[index],
        "channels": names,
        "title": (header.get("TITLE") or "").strip(),
        "header": fields,
        **({"gaps": gaps} if gaps else {}),
    }
    return RawProfile(
        history=history,
        elevation=elevation * fz if fz != 1.0 else elevation,
        # a column of the fast path (an array of its own, kept for the next reading of
        # this channel at most, which may share it read-only), or scaled: a new array
        owned=fast or fz != 1.0,
        dx=dx * fx,
        start=start * fx,
        lines=range(end + 2, end + 2 + nrows) if fast else _row_lines(
            lines, end, nrows, nchan
        ),
        meta=meta,
        notes=notes,
    )


class _Header(NamedTuple):
    """What the header of an ERD file says, the same for each of its channels."""

    lines: list[str]  # the header's lines (all the file's, if `body` is None)
    body: int | None  # the offset of the data after END; None: the careful path reads
    nchan: int
    nrows: int
    layout: int
    dx: float
    end: int  # the line index of END
    keywords: dict[str, str]
    names: tuple[str, ...]
    long_names: list[str] | None
    history: tuple[str, ...]
    fields: dict[str, str]
    gaps: Any


def _header(path: Path, source: Source) -> _Header | str:
    """The header of the ERD file in `source`, parsed once for all its channels (kept in
    ``source.cache``); the start of its line 1 (a str) if that is no ERD file's, or the
    `ProfileError` of a header that is wrong."""
    head = source.cache.get("erd header")
    if head is not None:
        return head
    lines, body = _head(source)
    if lines is None:
        lines = decode_text(path, source.data, "ERD").splitlines()
    if not lines or not lines[0].strip().upper().startswith("ERDFILEV"):
        return lines[0][:40] if lines else ""
    nchan, nrows, layout, dx = _line2(path, lines, len(source))
    end = _find_end(path, lines)
    header = _keywords(lines[2:end])
    names = _channel_field(header.get("SHORTNAM"), nchan) or [f"channel {i}" for i in range(nchan)]
    long_names = _channel_field(header.get("LONGNAME"), nchan, width=None)
    history, fields = _header_fields(lines[2:end])
    head = _Header(lines, body, nchan, nrows, layout, dx, end, header, tuple(names), long_names,
                   tuple(history), fields, _gaps(lines[2:end]))
    source.cache["erd header"] = head
    return head


def _gaps(lines: list[str]):
    """The filled spans a ``GAPS`` line of the header records, None without one."""
    return next((parse_gaps(line[_KEY_WIDTH:]) for line in lines
                 if line[:_KEY_WIDTH].strip().upper() == GAPS), None)


# the header lines looked at for END before the careful path takes over, and the bytes
_HEAD_LINES = 100_000


def _head(source: Source) -> tuple[list[str] | None, int | None]:
    """(the decoded lines up to END, the offset of the data after END), or (None, None)
    for a file the careful path reads (binary content, no END in the first lines)."""
    found = source.grown_head(_head_of)
    return (None, None) if found is None else found


def _head_of(data: bytes, *, complete: bool):
    """`_head` of the first bytes of the file, `data` (all of it if `complete`); `MORE`
    if END may lie beyond them."""
    if b"\x00" in data:
        return None, None  # decode_text says what is wrong
    pos = 0
    for count in range(_HEAD_LINES):
        end = data.find(b"\n", pos)
        if end < 0 and not complete:
            return MORE
        line = data[pos : len(data) if end < 0 else end]
        if count >= 2 and line.strip().upper() == b"END":
            head = data[: pos + len(line)]
            try:
                text = head.decode("utf-8-sig")
            except UnicodeDecodeError:
                text = head.decode("latin-1")
            lines = text.splitlines()
            if len(lines) != count + 1:
                return None, None  # lines that str.splitlines counts differently
            return lines, len(data) if end < 0 else end + 1
        if end < 0:
            return None, None
        pos = end + 1
    return None, None


# bytes that the fast path leaves to the careful one
_NOT_FAST = (b"_", b",", b'"', b"#", b"\x0b", b"\x0c", b"\x00")


def fast_channel(source: Source, start: int, nrows: int, nchan: int, index: int):
    """Channel `index` of the values after END, for the usual data (`nrows` lines of
    `nchan` numbers, ASCII, space separated, no blank lines), parsed by pandas' C engine as
    they stream from the file; None for anything else (the careful path says what is
    wrong). Reading every channel (`read_channels`), the table of all is kept for the next."""
    key = ("erd", start)
    table = source.cache.get(key)
    if table is None:
        stop = source.end_of_text(start)
        if stop == start:
            return None
        every = bool(source.cache.get("channels"))
        # one space between numbers (as written here and by LTPP), else any white space
        for sep in (" ", r"\s+"):
            found = parse_rows(source, start, stop, {"sep": sep}, forbidden=_NOT_FAST,
                               rows=nrows, width=nchan, keep=None if every else [index],
                               nan=False)
            if found is not None:
                break
        else:
            return None  # blank lines, or NaN the careful path reads as it always did
        table = found[0]
        if not every:
            return table[0]
        source.cache[key] = table
    return table[index]


def channels(path: Path, source: Source) -> list[tuple[str, dict[str, Any]]]:
    """The channels of an ERD file: (``SHORTNAM`` name, ``{"channel": index}``), in order."""
    head = _header(path, source)
    if isinstance(head, str):
        return [("", {})]  # `read` says what is wrong
    return [(name, {"channel": i}) for i, name in enumerate(head.names)]


def _line2(path: Path, lines: list[str], size: int) -> tuple[int, int, int, float]:
    """(channels, rows, layout code, interval) from line 2.

    The counts are whole numbers the file can hold (`size` bytes, at least
    `MIN_VALUE_BYTES` a value), checked before anything is made for them; the interval
    is a finite normal number > 0.
    """
    if len(lines) < 2:
        raise ProfileError(f"{path}: truncated ERD: no line 2 (the data layout)")
    text = lines[1].strip()
    fields = [f for f in re.split(r"[,\s]+", text) if f]
    try:
        nchan, nrows, layout = (_whole(f) for f in fields[:3])
        dx = number(fields[5])
    except (ValueError, IndexError) as exc:
        raise ProfileError(
            f"{path}: line 2 {text[:80]!r}: expected the data layout (whole numbers of "
            f"channels, rows, -1 for text, ..., the sample interval in field 6)"
        ) from exc
    if nchan < 1 or nrows < 1 or not math.isfinite(dx) or dx < _SMALLEST:
        raise ProfileError(
            f"{path}: line 2 declares {nchan} channel(s), {nrows} row(s), interval {dx:g}; "
            f"expected positive numbers (an interval of at least {_SMALLEST:.3g})"
        )
    capacity = size // MIN_VALUE_BYTES
    if nchan * nrows > capacity:
        raise ProfileError(
            f"{path}: line 2 declares {nrows} row(s) of {nchan} channel(s) ({nchan * nrows} "
            f"values), more than the {size} bytes of the file can hold (at most {capacity}); "
            f"expected the counts of the data that follow END"
        )
    return nchan, nrows, layout, dx


def _whole(text: str) -> int:
    """A whole number written as ``12`` or ``12.0``; ValueError if it is not one."""
    value = number(text)
    if not math.isfinite(value) or value != int(value):
        raise ValueError(f"not a whole number: {text!r}")
    return int(value)


def _find_end(path: Path, lines: list[str]) -> int:
    for i in range(2, len(lines)):
        if lines[i].strip().upper() == "END":
            return i
    raise ProfileError(f"{path}: truncated ERD: no END line closes the header")


def _keywords(lines: list[str]) -> dict[str, str]:
    header: dict[str, str] = {}
    for line in lines:
        key = line[:_KEY_WIDTH].strip().upper()
        if key in KEYWORDS and key not in header:
            header[key] = line[_KEY_WIDTH:]
    return header


def _header_fields(lines: list[str]) -> tuple[list[str], dict[str, str]]:
    """(the history, the header fields) of the header lines between line 2 and END.

    ``HISTORY`` lines are the history; ``TITLE``, ``DATE`` and other keyword lines are
    fields by their keyword, except the channel and unit keywords this module reads;
    ``COMMENT``-like lines and lines that are not keyword lines hold ``key: value``.
    """
    history: list[str] = []
    fields: dict[str, str] = {}
    for line in lines:
        keyword, value = line[:_KEY_WIDTH].strip(), line[_KEY_WIDTH:].strip()
        upper = keyword.upper()
        if upper == HISTORY:
            history.append(value)
        elif upper == GAPS:
            continue
        elif upper in _COMMENTS:
            field = header_field(value)
            if field is not None:
                add_header_field(fields, *field)
        elif ":" in keyword or "=" in keyword or " " in keyword:
            field = header_field(line.strip())
            if field is not None:
                add_header_field(fields, *field)
        elif keyword and upper not in KEYWORDS[1:]:
            add_header_field(fields, keyword, value)
    return history, fields


def _channel_field(value: str | None, nchan: int, width: int | None = _KEY_WIDTH):
    """One entry per channel: by whitespace if that gives `nchan`, else fixed columns."""
    if value is None or not value.strip():
        return None
    tokens = value.split()
    if len(tokens) == nchan:
        return tokens
    if width is None:
        return [value.strip()] if nchan == 1 else None
    columns = [value[i : i + width].strip() for i in range(0, len(value.rstrip()), width)]
    return columns if len(columns) == nchan and all(columns) else None


def numbers_by_line(path: Path, lines: list[str], end: int, layout: int) -> np.ndarray:
    body = lines[end + 1 :]
    text = " ".join(body)
    if "_" in text:  # float() and numpy take "2_000" for 2000; a number has no underscore
        offset = next(i for i, line in enumerate(body) if "_" in line)
        token = next(t for t in body[offset].replace(",", " ").split() if "_" in t)
        raise ProfileError(
            f"{path}: line {end + 2 + offset}: {token[:40]!r} is not a number; expected "
            f"numbers after END"
        )
    tokens = text.replace(",", " ").split()
    if not tokens and layout > 0:
        raise ProfileError(
            f"{path}: binary ERD (line 2 declares layout {layout}; the numbers are in a "
            f"separate .bin file); expected text ERD data after END: export text ERD"
        )
    try:
        return np.array(tokens, dtype=np.float64)
    except ValueError:
        pass
    for offset, line in enumerate(body):
        for token in line.replace(",", " ").split():
            try:
                float(token)
            except ValueError:
                raise ProfileError(
                    f"{path}: line {end + 2 + offset}: {clip(token)!r} is not a number; expected "
                    f"numbers after END"
                ) from None
    raise AssertionError("a token failed to convert but none fails alone")  # pragma: no cover


def _row_lines(lines: list[str], end: int, nrows: int, nchan: int) -> np.ndarray | None:
    """The file line of every row, if the data hold one row per line (else None)."""
    rows = [i for i in range(end + 1, len(lines)) if lines[i].strip()]
    if len(rows) != nrows or any(len(lines[i].replace(",", " ").split()) != nchan for i in rows):
        return None
    return np.array(rows, dtype=np.int64) + 1


def _pick_channel(path: Path, channel: Any, names: list[str], long_names) -> int:
    # a few channels, then how many more: the message stays short
    shown = [f"{i}: {name[:40]!r}" for i, name in enumerate(names[:LISTED])]
    channels = listing(shown, total=len(names))
    if channel is None:
        if len(names) == 1:
            return 0
        raise ProfileError(
            f"{path}: {len(names)} channels ({channels}); pass channel= (a name or 0-based "
            f"index) to choose one",
            mentions=("channel",),
        )
    if isinstance(channel, (int, np.integer)) and not isinstance(channel, bool):
        if 0 <= int(channel) < len(names):
            return int(channel)
        raise ProfileError(
            f"channel: {channel} is not a channel of {path}; expected {channels}",
            parameter="channel",
        )
    if isinstance(channel, str):
        wanted = channel.strip().lower()
        for labels in (names, long_names or []):
            for i, label in enumerate(labels):
                if label.strip().lower() == wanted:
                    return i
        raise ProfileError(
            f"channel: no channel {channel!r} in {path}; expected {channels}",
            parameter="channel",
        )
    raise ProfileError(
        f"channel: expected a channel name or index, got {channel!r}",
        parameter="channel",
    )


def _start(path: Path, value: str | None, notes: list[str]) -> float:
    if value is None or not value.strip():
        notes.append("start not given in the file; 0 m")
        return 0.0
    try:
        start = number(value.split()[0])
    except ValueError:
        start = np.nan
    if not math.isfinite(start):
        raise ProfileError(f"{path}: XSTART {value.strip()[:40]!r}: expected a finite distance")
    return start


# -- sniffing --------------------------------------------------------------------------------
def sniff(head: bytes) -> bool:
    """True if a file starts like an ERD file."""
    return head.lstrip()[:8].upper() == b"ERDFILEV"


# -- writing ---------------------------------------------------------------------------------
def write(profiles: Sequence[Profile]) -> Iterator[str]:
    """The text of an ERD file holding `profiles` as its channels.

    All profiles share one grid (n, dx, start). Elevations are written in metres with
    ``repr``, so they read back exactly; the start goes on an ``XSTART`` keyword line,
    which readers that do not know it skip.
    """
    first = one_grid(profiles, "the channels of an ERD file share one grid")
    nchan = len(profiles)
    names = [_short_name(channel_name(p), i) for i, p in enumerate(profiles)]
    a, b, c, d = _TEXT_LAYOUT
    yield f"{MAGIC}\n"
    yield f"{nchan:7d},{first.n:7d},{a:7d},{b:7d},{c:7d},{first.dx!r:>13},{d:7d},\n"
    yield f"{'TITLE':<8}{one_line(first.name) or 'roadprofile'}\n"
    yield f"{'SHORTNAM':<8}{''.join(f'{n:<8}' for n in names).rstrip()}\n"
    yield f"{'UNITSNAM':<8}{''.join(f'{u:<8}' for u in ['m'] * nchan).rstrip()}\n"
    yield f"{'XUNITS':<8}m\n"
    yield f"{'XSTART':<8}{first.start!r}\n"
    yield "".join(f"{HISTORY:<8}{one_line(step)}\n" for step in first.history)
    if nchan == 1 and first.meta.get("gaps"):  # gaps are per channel: one channel only
        yield f"{GAPS:<8}{gap_text(first.meta['gaps'])}\n"
    yield "END\n"
    columns = [p.elevation.tolist() for p in profiles]
    rows = list(zip(*columns, strict=True))
    for i in range(0, len(rows), _CHUNK):
        yield "".join([" ".join(map(repr, row)) + "\n" for row in rows[i : i + _CHUNK]])


def _short_name(name: str, index: int) -> str:
    name = "_".join(str(name).split())[:_KEY_WIDTH]
    return name or f"Elev{index}"


FORMAT = Format(
    name="erd",
    reader=read,
    writer=write,
    sniffer=sniff,
    suffixes=(".erd",),
    options=frozenset({"units", "channel"}),
    newline="\r\n",
    channels=channels,
)
