"""The layout of a delimited text file: its comment lines, header line and data lines, and the
separator and decimal mark under which its rows are rows of numbers.
"""

from __future__ import annotations

import re

import numpy as np

from roadprofile.io.text import number

__all__ = [
    "SEPARATORS",
    "SAMPLE",
    "layout_of",
    "is_comment",
    "choose_separator",
    "split_fields",
    "is_number",
    "header_names",
]

# (separator, decimal mark) tried in this order; None separates on whitespace
SEPARATORS = (
    (";", "."),
    (";", ","),
    ("\t", "."),
    ("\t", ","),
    (",", "."),
    (None, "."),
    (None, ","),
)
_NA = frozenset({"", "nan", "-nan", "na", "n/a", "null", "none", "<na>", "#n/a"})
_BLANK_LINE = re.compile(r"\n[ \t\r\f\v]*(?:\n|\Z)")
SAMPLE = 50  # data lines looked at to choose the separator


def layout_of(lines: list[str]):
    """(comments before the data, header line index or None, data line indices, separator,
    decimal mark)."""
    content = _content_lines(lines)
    end = content[0] if len(content) else len(lines)
    comments = [line for line in lines[:end] if is_comment(line)]
    if not len(content):
        return comments, None, np.array([], dtype=np.int64), None, "."
    # the separator from the rows after the first (which may be a header)
    sample = [lines[i] for i in content[1 : 1 + SAMPLE]] or [lines[content[0]]]
    sep, decimal = choose_separator(sample)
    # a header is a line of names only: a line with any number in it is data (and a
    # non-numeric value in it is then reported, not taken for a column name)
    first = split_fields(lines[content[0]], sep)
    if any(token.lower() not in _NA and is_number(token, decimal) for token in first):
        return comments, None, np.array(content, dtype=np.int64), sep, decimal
    if all(is_number(token, decimal) for token in first):  # NaN-only first row
        return comments, None, np.array(content, dtype=np.int64), sep, decimal
    return comments, content[0], np.array(content[1:], dtype=np.int64), sep, decimal


def _content_lines(lines: list[str]) -> np.ndarray:
    """Indices of the lines that are neither blank nor comments."""
    first = next((i for i, line in enumerate(lines) if _is_content(line)), None)
    if first is None:
        return np.array([], dtype=np.int64)
    rest = "\n".join(lines[first:])
    if "#" not in rest and not _BLANK_LINE.search(rest):  # the usual file: one block of rows
        return np.arange(first, len(lines))
    return np.array([i for i in range(first, len(lines)) if _is_content(lines[i])])


def _is_content(line: str) -> bool:
    return bool(line.strip()) and not is_comment(line)


def is_comment(line: str) -> bool:
    return line.lstrip().startswith("#")


def choose_separator(sample: list[str]) -> tuple[str | None, str]:
    """The (separator, decimal) under which most sample lines are rows of numbers."""

    def rows_of_numbers(sep: str | None, decimal: str) -> int:
        count = 0
        for line in sample:
            tokens = split_fields(line, sep)
            count += len(tokens) >= 2 and all(is_number(t, decimal) for t in tokens)
        return count

    scores = [rows_of_numbers(sep, dec) for sep, dec in SEPARATORS]
    best = int(np.argmax(scores))
    if scores[best]:
        return SEPARATORS[best]
    # no rows of numbers at all: split where every line has the same separator, so that
    # the error names the value that is not a number
    present = (sep for sep in (";", "\t", ",") if all(sep in line for line in sample))
    return next(present, None), "."


def split_fields(line: str, sep: str | None) -> list[str]:
    line = line.split("#", 1)[0]
    return [t.strip() for t in (line.split() if sep is None else line.split(sep))]


def is_number(token: str, decimal: str) -> bool:
    if token.lower() in _NA:
        return True
    if decimal == ",":
        if "." in token:
            return False
        token = token.replace(",", ".")
    try:
        number(token)
    except ValueError:
        return False
    return True


def header_names(line: str, sep: str | None) -> list[str]:
    tokens = split_fields(line, sep)
    if sep is None:  # "Height [mm]" splits in two on whitespace: rejoin the unit
        merged: list[str] = []
        for token in tokens:
            if merged and token[:1] in "[(":
                merged[-1] += " " + token
            else:
                merged.append(token)
        tokens = merged
    return [t.strip().strip('"').strip("'").strip() for t in tokens]
