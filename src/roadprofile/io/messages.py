"""How values and lists are quoted in error messages: cut short, so a message stays short."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["LISTED", "clip", "listing"]

LISTED = 5  # items listed in a message before "... and N more"


def clip(text: Any, chars: int = 60) -> str:
    """`text` cut to about `chars` characters (``"abc..."``), to quote in a message."""
    text = str(text)
    return text if len(text) <= chars else f"{text[:chars]}..."


def listing(items: Sequence[str], *, total: int | None = None) -> str:
    """``"a, b, c"``: the first `LISTED` items, then ``"... and N more"`` of `total` (default
    ``len(items)``), so that a message stays short however many items there are."""
    total = len(items) if total is None else total
    shown = ", ".join(items[:LISTED])
    more = total - min(len(items), LISTED)
    return f"{shown}, ... and {more} more" if more > 0 else shown
