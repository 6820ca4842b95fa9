"""Whether the passes over a section repeat one another well enough to be averaged
(AASHTO R 56's IRI-filtered cross-correlation, as ProVAL applies it)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from roadprofile.app.notes import Notes

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["REPEATABILITY_THRESHOLD", "repeatable"]

#: AASHTO R 56 (as ProVAL applies it): the least IRI-filtered cross-correlation of
#: repeated runs of one profiler for them to count as repeatable.
REPEATABILITY_THRESHOLD = 0.92


def repeatable(table: pd.DataFrame | None, found: list, notes: Notes, track) -> bool | None:
    """Whether every pair reaches `REPEATABILITY_THRESHOLD`; those that do not, warned by track."""
    if table is None or "iri_correlation" not in table:
        return None
    of = f"repeatability of {track}" if track else "repeatability"
    values = table["iri_correlation"].astype(float)
    low = table[values < REPEATABILITY_THRESHOLD]
    for _, row in low.iterrows():
        found.append(
            f"{of}: {row['name_i']} / {row['name_j']}: IRI-filtered "
            f"cross-correlation {row['iri_correlation']:.3f}, below the "
            f"{REPEATABILITY_THRESHOLD:.2f} AASHTO R 56 asks of repeated runs: the average "
            "smears what the passes do not share, and its IRI, class and ride understate "
            "the passes' own"
        )
    for _, row in table[values.isna()].iterrows():
        notes.add(
            "passes",
            f"{of}: {row['name_i']} / {row['name_j']}: no IRI-filtered "
            "cross-correlation (the overlap is too short for the IRI filter): not judged",
        )
    return False if not low.empty else None if values.isna().any() else True
