"""The survey's summaries from its table: per file and overall, over the included length.

A file counts once, by the segments of its first track (the left wheel path of a pair);
its segments marked ``excluded`` (they overlap an exclusion, `roadprofile.exclude`) are
left out of its length-weighted IRI and counted as its excluded length.
"""

from __future__ import annotations

import numpy as np

__all__ = ["first_tracks", "included", "per_file", "weighted_iri"]


def first_tracks(table):
    """The rows of `table` (`roadprofile.survey`) that count for the road: of each file
    surveyed, its first track's segments; error rows left out."""
    rows = table[table["error"].isna()]
    first = rows.groupby("source", sort=False)["track"].transform("first") == rows["track"]
    return rows[first]


def included(rows):
    """The `rows` that overlap no exclusion (``excluded`` empty)."""
    return rows[_unmarked(rows)]


def _unmarked(rows):
    # the one rule: a row overlaps no exclusion when its ``excluded`` is empty or missing
    marks = rows["excluded"]
    return marks.isna() | (marks == "")


def weighted_iri(rows) -> float:
    """The IRI [m/km] of `rows`: the mean of their IRI weighted by their lengths.

    The IRI of a stretch is the mean of the quarter car's slope over it (ASTM E1926-08,
    8.1.4); over segments of one profile, the mean of their IRIs weighted by their lengths
    is that mean over their union. Segments without an IRI (NaN) are left out; NaN when
    none is left.

    References
    ----------
    ASTM E1926-08 (2015), Standard Practice for Computing International Roughness Index
    of Roads from Longitudinal Profile Measurements, section 8.
    """
    iri = rows["iri_m_per_km"].to_numpy(dtype=float)
    length = (rows["end_m"] - rows["start_m"]).to_numpy(dtype=float)
    keep = np.isfinite(iri) & np.isfinite(length)
    total = length[keep].sum()
    return float(np.dot(iri[keep], length[keep]) / total) if total > 0 else float("nan")


def per_file(road):
    """A row per file surveyed: ``source``, ``track`` (its first), ``length_m``,
    ``excluded_m`` (of its segments that overlap an exclusion) and ``iri_m_per_km`` over
    the other segments (`weighted_iri`, the same operations), files in the order of the
    table. `road` is `first_tracks` of the table (its caller has them already). The
    columns are taken out of it once, not per file (a survey has thousands).
    """
    import pandas as pd

    length = (road["end_m"] - road["start_m"]).to_numpy(dtype=float)
    kept = _unmarked(road).to_numpy()
    iri = road["iri_m_per_km"].to_numpy(dtype=float)
    tracks = road["track"].to_numpy(dtype=object)
    found = []
    for source, rows in road.groupby("source", sort=False).indices.items():
        part = length[rows]
        keep = kept[rows]
        rated = keep & np.isfinite(iri[rows]) & np.isfinite(part)
        total = part[rated].sum()
        mean = float(np.dot(iri[rows][rated], part[rated]) / total) if total > 0 else np.nan
        found.append(
            (source, tracks[rows[0]], part.sum(), part.sum() - part[keep].sum(), mean)
        )
    columns = ["source", "track", "length_m", "excluded_m", "iri_m_per_km"]
    return pd.DataFrame(found, columns=columns)
