"""The text of profile files: decoding, strict numbers, ``key: value`` header fields and the
line of filled gaps the writers record.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from roadprofile.profile import ProfileError

__all__ = [
    "HEADER_KEYS",
    "HEADER_KEY_CHARS",
    "HEADER_VALUE_CHARS",
    "decode_text",
    "is_text",
    "number",
    "header_field",
    "add_header_field",
    "gap_text",
    "one_line",
    "parse_gaps",
]

# header fields kept in meta["header"]
HEADER_KEYS = 100
HEADER_KEY_CHARS = 64
HEADER_VALUE_CHARS = 200


def decode_text(path: Path, data: bytes, what: str) -> str:
    """The file's text; binary content (NUL bytes) is an error naming the file."""
    if b"\x00" in data:
        offset = data.index(b"\x00")
        raise ProfileError(
            f"{path}: binary content (a NUL byte at offset {offset}); expected a text {what} file"
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def is_text(head: bytes) -> bool:
    """True if `head` (a file's first bytes) looks like text."""
    if b"\x00" in head:
        return False
    controls = sum(b < 32 and b not in (9, 10, 12, 13) for b in head)
    return controls <= len(head) // 100


def number(text: str) -> float:
    """``float(text)`` without Python's extras: digit underscores (``2_000``) are refused.

    Raises
    ------
    ValueError
        If `text` is not a number.
    """
    if "_" in text:
        raise ValueError(f"could not convert string to float: {text!r}")
    return float(text)


def header_field(text: str) -> tuple[str, str] | None:
    """``"Section: 12B"`` or ``"lane = 2"`` -> (key, value); None if `text` is not a field.

    A key is a name: letters, digits, spaces and ``_-./#`` (not a sentence with commas).
    """
    cut = min((i for i in (text.find(":"), text.find("=")) if i >= 0), default=-1)
    if cut <= 0:
        return None
    key, value = text[:cut].strip(), text[cut + 1 :].strip()
    if not key or len(key) > HEADER_KEY_CHARS or not all(map(_is_key_character, key)):
        return None
    return key, value


def _is_key_character(character: str) -> bool:
    return character.isalnum() or character in " _-./#"


def add_header_field(header: dict[str, str], key: str, value: str) -> None:
    """Put ``key: value`` into `header` (the first of a key wins), within the size limits."""
    if key in header or len(header) >= HEADER_KEYS or key.lower() == "history":
        return
    header[key] = value[:HEADER_VALUE_CHARS]



def gap_text(spans: Sequence[tuple[float, float]]) -> str:
    """The filled spans as the writers record them: ``"24.75 25.25, 99.75 100.25"`` [m]."""
    return ", ".join(f"{float(a)!r} {float(b)!r}" for a, b in spans)


def one_line(text: object) -> str:
    """`text` on one line, its runs of white space (newlines too) one space, for a header line."""
    return " ".join(str(text).split())


def parse_gaps(text: str) -> tuple[tuple[float, float], ...] | None:
    """The spans of `gap_text`; None if `text` is not that (the line is then ignored)."""
    spans = []
    for item in text.split(","):
        parts = item.split()
        try:
            a, b = (number(part) for part in parts)
        except ValueError:
            return None
        if not (np.isfinite(a) and np.isfinite(b) and a < b):
            return None
        spans.append((a, b))
    return tuple(spans) or None
