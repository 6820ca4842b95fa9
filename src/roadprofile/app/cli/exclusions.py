"""``--exclude START-END:REASON`` and ``--exclusions FILE.csv``: stretches left out of the
statistics (`roadprofile.exclude`), from the command line or a sidecar CSV.

Both are read by the one parser of exclusions as text
(`roadprofile.smoothness.exclusion_text`, which a survey manifest's columns use too): a
number with a unit is in that unit, a bare number in metres, or feet with ``--units us``.
Neither loads pandas or scipy.
"""

from __future__ import annotations

import argparse
import dataclasses

from roadprofile.profile import ProfileError
from roadprofile.smoothness.exclusion_text import metres, read_sidecar, split_stretch

__all__ = ["STRETCH", "Stretch", "apply", "every_file", "read_sidecar", "stretches"]


@dataclasses.dataclass(frozen=True)
class Stretch:
    """One ``--exclude`` as typed: the start and end texts and the reason."""

    start: str
    end: str
    reason: str

    def __str__(self) -> str:
        return f"{self.start}-{self.end}:{self.reason}"


def _stretch(text: str) -> Stretch:
    """The argparse type of ``--exclude``: ``START-END`` with an optional ``:REASON``."""
    found = split_stretch(text)
    if found is None:
        raise argparse.ArgumentTypeError(
            f"expected START-END:REASON with lengths, e.g. 1200-1350:bridge or "
            f"'0.5mi-0.6mi:rail crossing', got {text!r}"
        )
    return Stretch(*found)


_stretch.__name__ = "stretch"  # argparse names the type in some of its messages
#: The type of ``--exclude``.
STRETCH = _stretch


def stretches(args: argparse.Namespace) -> list[tuple[float, float, str, str]]:
    """Every stretch of ``--exclude`` and ``--exclusions`` [m], with where it comes from."""
    system = getattr(args, "system", "si")
    found = []
    for item in getattr(args, "exclude", None) or ():
        where = f"--exclude {item}"
        start = metres(item.start, system, where, "exclude")
        end = metres(item.end, system, where, "exclude")
        found.append((start, end, item.reason, where))
    path = getattr(args, "exclusions", None)
    if path:
        found += read_sidecar(path, system)
    return found


def apply(args: argparse.Namespace, files):
    """`files` ([(label, source, {channel: Profile})]) with the stretches of `args` excluded
    from every track (`roadprofile.exclude`); as they are without any.

    Raises
    ------
    ProfileError
        Naming the option (or the sidecar's line) and the stretch, for a stretch
        `roadprofile.exclude` refuses (overlapping, outside the profile, end before start).
    """
    from roadprofile.smoothness.exclusions import exclude, renamed

    found = stretches(args)
    if not found:
        return files
    rows = [(start, end, reason) for start, end, reason, _ in found]
    option = "exclusions" if not getattr(args, "exclude", None) else "exclude"
    out = []
    for label, source, tracks in files:
        excluded = {}
        for channel, profile in tracks.items():
            try:
                excluded[channel] = exclude(profile, rows)
            except ProfileError as exc:
                raise renamed(exc, option, within=label) from None
        out.append((label, source, excluded))
    return out



def every_file(args: argparse.Namespace) -> list[tuple[float, float, str]] | None:
    """The stretches [m] of ``--exclude`` and ``--exclusions`` for ``survey``, which leaves
    them out of every file it surveys (`roadprofile.survey`'s ``exclusions``); None
    without any.

    Raises
    ------
    ProfileError
        Naming the option and the stretch, for stretches that overlap or end before they
        start (`roadprofile.exclusions.checked`), before any file is read.
    """
    from roadprofile.smoothness.exclusions import checked, renamed

    found = stretches(args)
    if not found:
        return None
    option = "exclusions" if not getattr(args, "exclude", None) else "exclude"
    try:
        return list(checked([(start, end, reason) for start, end, reason, _ in found]))
    except ProfileError as exc:
        raise renamed(exc, option) from None
