"""The table cells of the report: numbers formatted with their units, and the exact values.

A `Cell` carries the text shown and the unrounded SI value (for a reader or a test to take);
the helpers here turn values into cells and words, and compute nothing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

from roadprofile.app.analysis import DETREND_NONE
from roadprofile.app.conditions import IRI_BANDS, iri_condition
from roadprofile.profile import Profile
from roadprofile.unitsystem import M_PER_FT, M_PER_IN, M_PER_KM_PER_IN_PER_MI, M_PER_MI

#: Rows above which a table is folded into a <details> element.
FOLD_ROWS = 20
#: Readable names of the sweep columns a verdict may judge (others: the column name).
METRIC_NAMES = {
    "aw_mps2": "aw, the ISO 2631-1 Wk-weighted RMS body acceleration [m/s²]",
    "vdv_mps1_75": "the ISO 2631-1 vibration dose value [m/s¹·⁷⁵]",
    "body_acc_rms_mps2": "the RMS body acceleration [m/s²]",
    "body_acc_peak_mps2": "the peak body acceleration [m/s²]",
    "body_vel_rms_mps": "the RMS body velocity [m/s]",
    "body_vel_peak_mps": "the peak body velocity [m/s]",
    "body_disp_rms_m": "the RMS body displacement [m]",
    "body_disp_peak_m": "the peak body displacement [m]",
}
# how the summary words each verdict of vehicle.sweep (a flag against the thresholds)
_VERDICT_WORDS = {"warning": "warning", "intervention": "intervention"}
_BELOW_WARNING = "below the warning limit"


# -- plain values for the templates ------------------------------------------------------
class Cell(NamedTuple):
    """A table cell: the text shown, and the unrounded value a reader (or test) can take.

    ``value`` is the exact SI number (``repr``) of a numeric cell, the text of another one,
    None for a number that is not finite.
    """

    field: str
    text: str
    value: str | None
    numeric: bool = True
    css: str = ""
    colspan: int = 1


class Row(NamedTuple):
    key: str
    cells: Sequence[Cell]
    heading: str = ""


def finite(value: Any) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def fixed(value: Any, digits: int, scale: float = 1.0) -> str:
    if not finite(value):
        return "–"
    # + 0.0: a mean of -1e-19 m reads 0.000, not -0.000
    return f"{round(float(value) * scale, digits) + 0.0:.{digits}f}"


def fmt_mm(digits: int) -> Callable[[Any], str]:
    return lambda value: fixed(value, digits, 1e3)


def fmt_plain(digits: int) -> Callable[[Any], str]:
    return lambda value: fixed(value, digits)


def fmt_int(value: Any) -> str:
    return f"{int(value):d}"


def fmt_pvalue(value: Any) -> str:
    if not finite(value):
        return "–"
    return "< 0.001" if value < 0.001 else f"{value:.3f}"


def fmt_micro(value: Any) -> str:
    """m³ in units of 10⁻⁶ m³ (the scale of ISO 8608 classes A-C)."""
    return fixed(value, 2, 1e6)


def number_cell(field: str, value: Any, text: str, **kwargs: Any) -> Cell:
    exact = repr(float(value)) if finite(value) else None
    return Cell(field, text, exact, True, **kwargs)


def text_cell(field: str, value: Any, **kwargs: Any) -> Cell:
    return Cell(field, str(value), str(value), False, **kwargs)


def data_table(headers: Sequence[str], rows: Sequence[Row], css: str = "data") -> dict:
    """A table for the ``table`` macro (its caption is the caller's); a long one folds."""
    rows = list(rows)
    return {"headers": list(headers), "rows": rows, "css": css, "fold": len(rows) > FOLD_ROWS}


def marked(table: dict, reasons: Any) -> dict:
    """A `data_table` with a last column ``excluded``: the reasons of the exclusions
    (`roadprofile.exclude`) each row overlaps, in row order; as it is if none does."""
    reasons = ["" if r is None else str(r) for r in reasons]
    if not any(reasons):
        return table
    rows = [
        row._replace(cells=[*row.cells, text_cell("excluded", r, css="excluded" if r else "")])
        for row, r in zip(table["rows"], reasons, strict=True)
    ]
    return {**table, "headers": [*table["headers"], "excluded"], "rows": rows}


def spans_caption(profile: Profile) -> str:
    """The sentence a distance figure's caption ends with when `profile` has exclusions
    (`roadprofile.exclude`, drawn as grey spans); ``""`` without (the caption as it was)."""
    from roadprofile.smoothness.exclusions import of

    rows = of(profile)
    if not rows:
        return ""
    each = "; ".join(
        f"{start:g}–{end:g} m" + (f", {reason}" if reason else "") for start, end, reason in rows
    )
    return f" Grey spans: the stretches excluded from the statistics ({each})."


def counted(number: int, one: str, many: str) -> str:
    return f"{number} {one if number == 1 else many}"


def distance_range(profile: Profile) -> str:
    return f"{profile.start:.2f}–{profile.end:.2f} m"


def metric_name(metric: str) -> str:
    return METRIC_NAMES.get(metric, metric)


def _speed_runs(speeds: Sequence[float]) -> str:
    """Consecutive speeds of the sweep as ranges: "20–60 km/h", "80 km/h", "20, 40 km/h"."""
    if len(speeds) > 2:
        return f"{speeds[0]:g}–{speeds[-1]:g} km/h"
    return f"{', '.join(f'{v:g}' for v in speeds)} km/h"


def _grouped(table, column: str, words: Callable[[str], str]) -> str:
    """``"a at 20–60 km/h; b at 80 km/h"``: runs of consecutive rows of `column` alike."""
    runs: list[tuple[str, list[float]]] = []
    for speed, value in table[column].items():
        if runs and runs[-1][0] == value:
            runs[-1][1].append(float(speed))
        else:
            runs.append((value, [float(speed)]))
    return "; ".join(f"{words(value)} at {_speed_runs(speeds)}" for value, speeds in runs)


def per_track(table, column: str, words: Callable[[str], str]) -> str:
    """`_grouped` of a sweep; of a two-track sweep, "left wheel path (LEFT): ...; right ..."."""
    if "track" not in table.index.names:
        return _grouped(table, column, words)
    names = table.attrs.get("tracks", {})
    return "; ".join(
        f"{track} wheel path ({names.get(track, track)}): "
        + _grouped(table.xs(track, level="track"), column, words)
        for track in table.index.get_level_values("track").unique()
    )


def verdict_words(verdict: str) -> str:
    from vehicle.sweep import VERDICTS

    return _BELOW_WARNING if verdict == VERDICTS[0] else _VERDICT_WORDS.get(verdict, verdict)


def verdict_css(verdict: str) -> str:
    return "verdict " + "-".join(str(verdict).split())


def in_per_mi(iri_m_per_km: float) -> float:
    return iri_m_per_km / M_PER_KM_PER_IN_PER_MI


def iri_text(iri_m_per_km: float) -> str:
    return f"{iri_m_per_km:.2f} m/km ({in_per_mi(iri_m_per_km):.0f} in/mi)"


def iri_bands() -> list[dict[str, str]]:
    """The FHWA bands, each with its limits in m/km and in/mi."""
    bands, lower = [], None
    for rating, upper, _ in IRI_BANDS:
        if lower is None:
            in_mi, m_km = f"below {upper:g}", f"below {upper * M_PER_KM_PER_IN_PER_MI:.2f}"
        elif math.isinf(upper):
            in_mi, m_km = f"above {lower:g}", f"above {lower * M_PER_KM_PER_IN_PER_MI:.2f}"
        else:
            in_mi = f"{lower:g}–{upper:g}"
            m_km = f"{lower * M_PER_KM_PER_IN_PER_MI:.2f}–{upper * M_PER_KM_PER_IN_PER_MI:.2f}"
        bands.append({"rating": rating, "m_per_km": m_km, "in_per_mi": in_mi})
        lower = upper
    return bands


def detrend_text(analysis) -> str:
    method = analysis.settings["detrend"]
    if method == DETREND_NONE:
        return "not detrended"
    options = ", ".join(f"{k} = {v:g}" for k, v in analysis.settings["detrend_options"].items())
    return f"detrended ({method}{', ' + options if options else ''})"


def track_text(track: str | None) -> str | None:
    """The wheel path a track name means: "Left wheel path (LEFT)"; None for no track."""
    if track is None:
        return None
    word = str(track).strip().lower()
    for side in ("left", "right"):
        if word == side[0] or word.startswith(side) or word in (f"{side[0]}wp", f"{side[0]}iri"):
            return f"{side.capitalize()} wheel path ({track})"
    return f"Wheel path {track}"


def condition_of(value: Any) -> str:
    return iri_condition(value) if finite(value) and value >= 0 else "–"


def smoothness_track(analysis):
    """The road's `TrackSmoothness` (the smoothness of an analysis has one track)."""
    return next(iter(analysis.smoothness.tracks.values()))


def pi_in_per_mi(pi_mm_per_km: float) -> float:
    return pi_mm_per_km / (1e3 * M_PER_KM_PER_IN_PER_MI)


def from_to_cells(interval) -> list[Cell]:
    return [
        number_cell("from", interval.left, fixed(interval.left, 2)),
        number_cell("to", interval.right, fixed(interval.right, 2)),
    ]


def iri_cells(field: str, value: Any) -> list[Cell]:
    """IRI-like roughness [m/km]: in m/km, in in/mi and its FHWA condition."""
    rating = condition_of(value)
    us = in_per_mi(value) if finite(value) else value
    return [
        number_cell(field, value, fixed(value, 2)),
        number_cell(f"{field}_in_per_mi", us, fixed(us, 0)),
        text_cell(f"{field}_condition", rating, css="condition " + rating),
    ]


def ride_table(analysis):
    """The sweep the report shows: of both wheel paths for a pair, else of the profile."""
    pair = analysis.pair
    if pair is not None and pair.sweep is not None:
        return pair.sweep
    return analysis.sweep


def inches(metres: float) -> float:
    """A height [m] in inches (`roadprofile.unitsystem`)."""
    return metres / M_PER_IN


def feet(metres: float) -> float:
    """A length [m] in feet (`roadprofile.unitsystem`)."""
    return metres / M_PER_FT


def miles(metres: float) -> float:
    """A length [m] in miles (`roadprofile.unitsystem`)."""
    return metres / M_PER_MI
