"""Exclusions written as text: ``START-END:REASON`` (``--exclude``, a survey manifest's
``exclusions`` column) and the sidecar CSV (``--exclusions``, a manifest's
``exclusions_file``), read into the (start [m], end [m], reason) stretches of
`roadprofile.exclude`. The one parser of both forms; it loads neither pandas nor scipy.

Lengths follow the one rule of every length option (`roadprofile.unitsystem.parse_length`):
a number with a unit is in that unit, a bare number in metres, or in feet in US customary
units. Whether the stretches are valid on a profile (order, overlap, inside it) is
`roadprofile.exclude`'s to say.
"""

from __future__ import annotations

import csv

from roadprofile.profile import ProfileError
from roadprofile.unitsystem import LENGTH_UNITS, parse_length, split_length

__all__ = ["metres", "parse_list", "parse_stretch", "read_sidecar", "split_stretch"]


def _split_range(text: str) -> tuple[str, str] | None:
    """``"0.5mi-0.6mi"`` -> ("0.5mi", "0.6mi"): the first '-' with a length either side."""
    for i, char in enumerate(text):
        if char != "-" or i == 0 or text[i - 1] in "eE":
            continue
        start, end = text[:i].strip(), text[i + 1 :].strip()
        try:
            split_length(start, parameter="exclude")
            split_length(end, parameter="exclude")
        except ProfileError:
            continue
        return start, end
    return None


def split_stretch(text: str) -> tuple[str, str, str] | None:
    """``"1200-1350:bridge"`` -> ("1200", "1350", "bridge"), the lengths as typed; None
    for text that is not ``START-END`` with an optional ``:REASON``."""
    span, _, reason = str(text).partition(":")
    ends = _split_range(span)
    return None if ends is None else (ends[0], ends[1], reason.strip())


def metres(text: str, system: str, what: str, parameter: str) -> float:
    """The length `text` [m] (`parse_length`, a distance); a ProfileError naming `what`."""
    try:
        return parse_length(text, system, "distance", parameter=parameter)
    except ProfileError as exc:
        raise ProfileError(f"{parameter}: {what}: {exc}", parameter=parameter) from None


def parse_stretch(
    text: str, system: str = "si", *, parameter: str = "exclude", where: str = ""
) -> tuple[float, float, str]:
    """One ``START-END:REASON`` as (start [m], end [m], reason).

    Raises
    ------
    ProfileError
        Naming `where` (e.g. ``"--exclude 1200-x"``) and the text, for text that is not
        ``START-END[:REASON]`` with lengths.
    """
    found = split_stretch(text)
    if found is None:
        from roadprofile.io.messages import clip  # a message quotes a clipped token

        raise ProfileError(
            f"{parameter}: {where or repr(clip(text))}: expected START-END:REASON with "
            f"lengths, e.g. 1200-1350:bridge or 0.5mi-0.6mi:rail crossing, got "
            f"{clip(text)!r}",
            parameter=parameter,
        )
    where = where or repr(text)
    start, end, reason = found
    return (
        metres(start, system, where, parameter),
        metres(end, system, where, parameter),
        reason,
    )


def parse_list(
    text: str, system: str = "si", *, parameter: str = "exclusions", where: str = ""
) -> list[tuple[float, float, str]]:
    """``"1200-1350:bridge; 1800-1900:rail"``: stretches separated by ``;`` [m].

    An empty text gives []. A stretch that does not parse raises a ProfileError naming
    `where` and the stretch (`parse_stretch`).
    """
    found = []
    for item in str(text).split(";"):
        item = item.strip()
        if item:
            label = f"{where}: {_quoted(item)}" if where else _quoted(item)
            found.append(parse_stretch(item, system, parameter=parameter, where=label))
    return found


def read_sidecar(
    path: str, system: str = "si", *, parameter: str = "exclusions"
) -> list[tuple[float, float, str, str]]:
    """The stretches [m] of a sidecar CSV, each with where it is (``"FILE line N"``).

    The columns are ``start``, ``end`` and (optionally) ``reason``; a header may name the
    unit (``start_m``, ``end_ft``, ``start_mi``), else a cell's number is in the unit
    system's unit (or carries its own, ``0.5mi``).

    Raises
    ------
    ProfileError
        Naming the file and line (parameter `parameter`), for a missing column or a
        length that does not parse. A file that cannot be opened raises OSError.
    """
    with open(path, newline="", encoding="utf-8-sig") as stream:
        return _sidecar_rows(path, csv.reader(stream), system, parameter)


def _sidecar_rows(path, reader, system: str, parameter: str) -> list:
    header = next(reader, None)
    if header is None:
        raise ProfileError(
            f"{parameter}: {path}: empty, expected a header start,end,reason",
            parameter=parameter,
        )
    columns = {}
    for i, name in enumerate(header):
        key, _, unit = name.strip().lower().partition("_")
        if key in ("start", "end", "reason"):
            columns[key] = (i, unit if unit in LENGTH_UNITS else "")
    if "start" not in columns or "end" not in columns:
        raise ProfileError(
            f"{parameter}: {path} line 1: expected the columns start, end (and reason), "
            f"got {', '.join(header) or 'none'}",
            parameter=parameter,
        )
    rows = []
    for number, row in enumerate(reader, start=2):
        if not any(cell.strip() for cell in row):
            continue
        where = f"{path} line {number}"
        ends = []
        for key in ("start", "end"):
            i, unit = columns[key]
            cell = row[i].strip() if i < len(row) else ""
            what = f"{where}: {key} {_quoted(cell)}"
            ends.append(metres(cell + unit, system, what, parameter))
        i = columns.get("reason", (None,))[0]
        reason = row[i].strip() if i is not None and i < len(row) else ""
        rows.append((ends[0], ends[1], reason, where))
    return rows


def _quoted(text: str) -> str:
    """`text` as a message quotes it: clipped and sanitized (`roadprofile.io.messages`)."""
    from roadprofile.io.messages import clip

    return repr(clip(text))
