"""The report's smoothness and wheel-path sections, and the methods of the smoothness."""

from __future__ import annotations

from typing import Any

from roadprofile.app.report import figures
from roadprofile.app.report.cells import (
    Row,
    data_table,
    feet,
    fixed,
    fmt_int,
    from_to_cells,
    in_per_mi,
    inches,
    iri_cells,
    marked,
    number_cell,
    pi_in_per_mi,
    smoothness_track,
    spans_caption,
    text_cell,
    track_text,
)
from roadprofile.smoothness import continuous
from roadprofile.smoothness.exclusions import excluded


def smoothness_section(analysis) -> dict:
    """The ride statistics of the road: IRI, RN, PI, must-grind bumps, localized roughness."""
    # a smoothness that failed left its note (and no result) in its own section
    failed = bool(analysis.notes.get("smoothness"))
    result = analysis.smoothness
    section: dict[str, Any] = {"asked": result is not None or failed, "computed": False}
    if result is None:
        return section

    track = smoothness_track(analysis)
    settings = result.settings
    pi = track.profile_index
    base = settings["base_length_m"]
    details = analysis.smoothness_details
    limit = details.threshold_m_per_km
    overall = [
        Row("iri", iri_cells("iri", track.iri), "IRI (ASTM E1926) [m/km, in/mi, FHWA]"),
        Row(
            "ride_number",
            [number_cell("ride_number", track.ride_number, f"{track.ride_number:.2f}", colspan=3)],
            "Ride Number (ASTM E1489, 0–5)",
        ),
        Row(
            "pi",
            [
                number_cell("pi", pi.pi, fixed(pi.pi, 0)),
                number_cell("pi_in_per_mi", pi_in_per_mi(pi.pi), fixed(pi_in_per_mi(pi.pi), 2)),
                text_cell("pi_blank", ""),
            ],
            "Profile Index (California profilograph, ASTM E2955 / CT 526) [mm/km, in/mi]",
        ),
    ]
    segments = []
    for interval, row in track.segments.iterrows():
        fraction = row["filled_fraction"]
        cells = from_to_cells(interval) + iri_cells("iri", row["iri_m_per_km"])
        cells.append(number_cell("ride_number", row["ride_number"], fixed(row["ride_number"], 2)))
        cells.append(number_cell("filled_fraction", fraction, fixed(fraction, 1, 100.0)))
        segments.append(Row(f"{interval.left:g}", cells))
    pi_rows = []
    for interval, row in pi.segments.iterrows():
        value = row["pi_mm_per_km"]
        covered = (row["covered_from_m"], row["covered_to_m"])
        cells = from_to_cells(interval) + [
            number_cell("pi", value, fixed(value, 0)),
            number_cell("pi_in_per_mi", pi_in_per_mi(value), fixed(pi_in_per_mi(value), 2)),
            number_cell("scallops", row["scallops"], fmt_int(row["scallops"])),
            number_cell("covered_from", covered[0], fixed(covered[0], 2)),
            number_cell("covered_to", covered[1], fixed(covered[1], 2)),
            number_cell("filled_m", row["filled_m"], fixed(row["filled_m"], 2)),
        ]
        pi_rows.append(Row(f"{interval.left:g}", cells))
    bumps = []
    for i, row in enumerate(pi.bumps.itertuples(index=False)):
        height = row.height_m
        cells = [
            number_cell("height", height, fixed(height, 1, 1e3)),
            number_cell("height_in", inches(height), fixed(inches(height), 2)),
            number_cell("at", row.at_m, fixed(row.at_m, 2)),
        ]
        bumps.append(_stretch_row(f"bump {i + 1}", row, cells))
    stretches = []
    for i, row in enumerate(track.localized.itertuples(index=False)):
        peak = row.peak_iri_m_per_km
        cells = [
            number_cell("peak_iri", peak, fixed(peak, 2)),
            number_cell("peak_iri_in_per_mi", in_per_mi(peak), fixed(in_per_mi(peak), 0)),
            number_cell("peak_at", row.peak_at_m, fixed(row.peak_at_m, 2)),
        ]
        stretches.append(_stretch_row(f"stretch {i + 1}", row, cells))
    from_to = ["from [m]", "to [m]"]
    covered_from_to = ["trace from [m]", "trace to [m]"]
    iri_headers = ["IRI [m/km]", "IRI [in/mi]", "FHWA condition"]
    section.update(
        computed=True,
        path=track_text(analysis.track) or track.channel,
        overall=overall,
        segment_length=f"{settings['segment_length_m']:g}",
        segments=marked(
            data_table(
                [*from_to, *iri_headers, "Ride Number [–]", "filled [%]"],
                segments,
                css="data narrow",
            ),
            excluded(track.segments),
        ),
        pi_segments=marked(
            data_table(
                [*from_to, "PI [mm/km]", "PI [in/mi]", "scallops", *covered_from_to, "filled [m]"],
                pi_rows,
                css="data narrow",
            ),
            excluded(pi.segments),
        ),
        band=f"{settings['blanking_band_m'] * 1e3:g}",
        band_in=f"{inches(settings['blanking_band_m']):.2g}",
        bump_count=len(bumps),
        bumps=marked(
            _stretch_table(["height [mm]", "height [in]", "at [m]"], bumps), excluded(pi.bumps)
        ),
        threshold=str(settings["threshold"]),
        threshold_m_per_km=f"{limit:.2f}",
        base_length=f"{base:g}",
        base_length_ft=f"{feet(base):.0f}",
        stretch_count=len(stretches),
        stretches=marked(
            _stretch_table(["peak IRI [m/km]", "peak IRI [in/mi]", "peak at [m]"], stretches),
            excluded(track.localized),
        ),
        figure=figures.continuous_figure(analysis, details.continuous_iri, limit, track.localized),
        spans=spans_caption(analysis.road),
    )
    return section


def _stretch_row(label: str, row: Any, cells: list) -> Row:
    """A row of a stretch of road (a bump, a localized roughness stretch): its start, end and
    length [m], `cells`, then the metres of it that were filled."""
    return Row(
        label,
        [
            number_cell("start", row.start_m, fixed(row.start_m, 2)),
            number_cell("end", row.end_m, fixed(row.end_m, 2)),
            number_cell("length", row.length_m, fixed(row.length_m, 2)),
            *cells,
            number_cell("filled_m", row.filled_m, fixed(row.filled_m, 2)),
        ],
    )


def _stretch_table(columns: list[str], rows: list[Row]) -> dict:
    """The table of `_stretch_row` rows, `columns` the headers of their own cells."""
    return data_table(
        ["start [m]", "end [m]", "length [m]", *columns, "filled [m]"], rows, css="data narrow"
    )


def paths_section(analysis) -> dict:
    """The two wheel paths of the run: the IRI of each, MRI and HRI overall and per segment."""
    pair = analysis.pair
    section: dict[str, Any] = {"given": pair is not None}
    if pair is None:
        return section
    paths = []
    for name, value in pair.iri.items():
        if value is None:
            cells = [
                text_cell("iri", "–"),
                text_cell("iri_in_per_mi", "–"),
                text_cell("iri_condition", "–"),
            ]
        else:
            cells = iri_cells("iri", value)
        paths.append(Row(str(name), [text_cell("path", track_text(name) or name), *cells]))
    overall = [
        Row(key, [text_cell("index", text), *iri_cells("iri", getattr(pair, key))])
        for key, text in (
            ("mri", "MRI (mean of the two paths' IRI)"),
            ("hri", "HRI (IRI of the paths' average)"),
        )
    ]
    rows = []
    for interval, row in pair.segments.iterrows():
        cells = from_to_cells(interval)
        cells += iri_cells("mri", row["mri_m_per_km"]) + iri_cells("hri", row["hri_m_per_km"])
        rows.append(Row(f"{interval.left:g}", cells))
    headers = ["IRI [m/km]", "IRI [in/mi]", "FHWA condition"]
    units = ["[m/km]", "[in/mi]", "FHWA condition"]
    section.update(
        left=track_text(pair.left),
        right=track_text(pair.right),
        shown=track_text(analysis.track),
        paths=data_table(["wheel path", *headers], paths, css="data narrow"),
        overall=data_table(["index", *headers], overall, css="data narrow"),
        segments=marked(
            data_table(
                ["from [m]", "to [m]", *(f"MRI {u}" for u in units), *(f"HRI {u}" for u in units)],
                rows,
                css="data narrow",
            ),
            excluded(pair.segments),
        ),
        interval=f"{pair.segments.index[0].length:g}" if len(pair.segments) else "–",
    )
    return section


# sweep column -> (header group, sub-header, format); one group spans its columns
# units of the Ride Number's filter constants (per unit sprung mass)
_RN_UNITS = {"k1": " s⁻²", "k2": " s⁻²", "c": " s⁻¹", "mu": ""}


def smoothness_methods(analysis) -> dict | None:
    """The parameters the smoothness ran with, and the constants no standard confirmed."""
    if analysis.smoothness is None:
        return None
    details = analysis.smoothness_details

    settings = analysis.smoothness.settings
    pi = details.profilograph
    base = settings["base_length_m"]
    wheels = details.wheels
    return {
        "segment_length": f"{settings['segment_length_m']:g}",
        "band": f"{settings['blanking_band_m'] * 1e3:g}",
        "band_in": f"{inches(settings['blanking_band_m']):.2g}",
        "scallop_height_in": f"{inches(pi['min_scallop_height']):.2g}",
        "scallop_width_ft": f"{feet(pi['min_scallop_width']):.2g}",
        "bump_height_in": f"{inches(pi['bump_height']):.2g}",
        "bump_length_ft": f"{feet(pi['bump_length']):.0f}",
        "wheels": len(wheels),
        "truck_spread": f"{wheels[5] - wheels[0]:.2g}",
        "rn_car": ", ".join(f"{k} {v:g}{_RN_UNITS[k]}" for k, v in details.rn_car.items()),
        "rn_coefficient": f"{details.rn_coefficient:g}",
        "base_length": f"{base:g}",
        "base_length_ft": f"{feet(base):.0f}",
        "threshold": str(settings["threshold"]),
        "continuous_method": continuous.METHOD,
    }
