"""The notes of an analysis, per section: the warnings raised computing it, and what failed."""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Callable, Iterator
from typing import TypeVar

from roadprofile.profile import ProfileError

__all__ = ["NOTE_SECTIONS", "Notes"]

T = TypeVar("T")

#: Where a note belongs: what was read, the passes, the detrended profile, its statistics,
#: the PSD and ISO 8608 class, the IRI, the smoothness, the ride.
NOTE_SECTIONS = ("input", "passes", "profile", "statistics", "psd", "iri", "smoothness", "ride")


class Notes:
    """Notes per section: the warnings raised while computing it, and what failed."""

    def __init__(self) -> None:
        self.by_section: dict[str, list[str]] = {key: [] for key in NOTE_SECTIONS}

    def add(self, section: str, text: str) -> None:
        if text not in self.by_section[section]:
            self.by_section[section].append(text)

    @contextlib.contextmanager
    def collect(self, section: str, prefix: str = "") -> Iterator[None]:
        """Record the warnings raised inside the block as notes of `section`."""
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                yield
            finally:
                for warning in caught:
                    self.add(section, f"{prefix}{warning.message}")

    def attempt(self, section: str, what: str, func: Callable[[], T], label: str = "") -> T | None:
        """``func()``, or None with a note when it raises ProfileError (e.g. too short).

        The notes start with `label` (the profile they are about), if any; a warning's own
        text names its step, a failure is said as "`what`: not computed".
        """
        prefix = f"{label}: " if label else ""
        with self.collect(section, prefix=prefix):
            try:
                return func()
            except ProfileError as exc:
                self.add(section, f"{prefix}{what}: not computed: {exc}")
                return None

    def frozen(self) -> dict[str, tuple[str, ...]]:
        return {key: tuple(texts) for key, texts in self.by_section.items()}
