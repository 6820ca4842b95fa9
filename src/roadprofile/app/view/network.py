"""What the viewer of a survey table shows: a network overview.

`is_survey_table` tells a table of ``roadprofile survey`` (Parquet, or a CSV with its
columns) from a profile file; `network_content` turns the table
(`roadprofile.survey.read_table`) into the page's data: the sections, each with a strip of
its segments' IRI per track in the condition bands (`roadprofile.app.conditions`), the
kilometres per band, the segments to rank, and the files that failed.
"""

from __future__ import annotations

import math
from pathlib import Path

from roadprofile.app.conditions import IRI_BANDS_SOURCE, iri_condition
from roadprofile.app.view.content import band_limits, display_units

__all__ = ["SURVEY_KEYS", "is_survey_table", "network_content"]

#: The columns whose presence makes a CSV a survey table, not a profile.
SURVEY_KEYS = ("source", "track", "start_m", "end_m", "iri_m_per_km")


def is_survey_table(path) -> bool:
    """Whether `path` is a table `roadprofile survey` wrote: a ``.parquet`` file, or a
    ``.csv`` whose header names the `SURVEY_KEYS` columns."""
    if not isinstance(path, (str, Path)) or str(path) == "-":
        return False
    path = Path(path)
    if path.suffix.lower() == ".parquet":
        return True
    if path.suffix.lower() != ".csv" or not path.is_file():
        return False
    try:
        with path.open(encoding="utf-8", errors="replace") as f:
            header = f.readline()
    except OSError:
        return False
    names = {name.strip().strip('"') for name in header.split(",")}
    return set(SURVEY_KEYS) <= names


def _number(value) -> float | None:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _text(value) -> str:
    return "" if value is None or (isinstance(value, float) and math.isnan(value)) else str(value)


def network_content(path, *, title: str | None = None, units: str = "si") -> dict:
    """The page data of the network overview of the survey table at `path`.

    Each section is the rows of one (section, lane, direction), or of one source file when
    the table has no section; its segments are listed per track in order. A segment is
    rated by `roadprofile.app.conditions.iri_condition` (FHWA's bands).

    Raises
    ------
    ProfileError
        If the table cannot be read (`roadprofile.survey.read_table`), naming the file.
    """
    from roadprofile.profile import ProfileError
    from roadprofile.survey import read_table

    try:
        table = read_table(path)
    except ProfileError:
        raise
    except Exception as exc:  # pyarrow's and pandas' own errors on a damaged file
        raise ProfileError(f"{path}: cannot read the survey table: {exc}") from None
    sections: dict[str, dict] = {}
    errors = []
    km = {b["rating"]: 0.0 for b in band_limits()}
    for row in table.to_dict("records"):
        if _text(row.get("error")):
            errors.append({"source": _text(row.get("source")), "error": _text(row["error"])})
            continue
        labels = [_text(row.get(k)) for k in ("section", "lane", "direction")]
        name = " ".join(t for t in labels if t) or _text(row.get("source"))
        section = sections.setdefault(name, {"name": name, "tracks": {}})
        track = _text(row.get("track")) or "-"
        start, end = _number(row.get("start_m")), _number(row.get("end_m"))
        iri = _number(row.get("iri_m_per_km"))
        if start is None or end is None:
            continue
        rating = iri_condition(iri) if iri is not None else None
        if rating is not None:
            km[rating] += (end - start) / 1000.0
        section["tracks"].setdefault(track, []).append(
            {
                "source": _text(row.get("source")),
                "start": start,
                "end": end,
                "iri": iri,
                "rating": rating,
                "ride_number": _number(row.get("ride_number")),
                "mri": _number(row.get("mri_m_per_km")),
                "hri": _number(row.get("hri_m_per_km")),
                "iso8608_class": _text(row.get("iso8608_class")),
                "filled_m": _number(row.get("filled_m")),
            }
        )
    for section in sections.values():
        section["tracks"] = [
            {"track": name, "segments": sorted(rows, key=lambda r: r["start"])}
            for name, rows in section["tracks"].items()
        ]
    return {
        "kind": "network",
        "title": title or f"Network: {Path(path).name}",
        "units": display_units(units),
        "source": str(path),
        "bands": band_limits(),
        "bands_source": IRI_BANDS_SOURCE,
        "km_per_band": km,
        "sections": list(sections.values()),
        "errors": errors,
    }
