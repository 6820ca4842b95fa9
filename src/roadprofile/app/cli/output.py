"""What the commands tell on stderr besides their output: notes and warnings."""

from __future__ import annotations

import sys
from collections.abc import Sequence

from roadprofile.app.progress import is_terminal

__all__ = ["note", "tell"]


def note(command: str, text: str, kind: str = "note") -> None:
    """``roadprofile COMMAND: note: TEXT`` on stderr."""
    print(f"roadprofile {command}: {kind}: {text}", file=sys.stderr)


def tell(command: str, assumed: Sequence[str], warnings: Sequence[str], *, shown=False) -> None:
    """Assumed units (notes) and implausible results (warnings) on stderr.

    Skipped when the text output, which lists them too (`shown`), goes to a terminal: a
    redirected table or any JSON still has them told on stderr.
    """
    if shown and is_terminal(sys.stdout):
        return
    for text in assumed:
        note(command, text)
    for text in warnings:
        note(command, text, "warning")
