"""The report's sections on the road: summary, passes, profile, statistics, PSD, IRI."""

from __future__ import annotations

from typing import Any

from roadprofile.app import comfort
from roadprofile.app.analysis import REPEATABILITY_THRESHOLD
from roadprofile.app.conditions import IRI_BANDS_SOURCE
from roadprofile.app.report import figures
from roadprofile.app.report.cells import (
    Row,
    condition_of,
    counted,
    data_table,
    detrend_text,
    distance_range,
    finite,
    fixed,
    fmt_int,
    fmt_micro,
    fmt_mm,
    fmt_plain,
    fmt_pvalue,
    in_per_mi,
    iri_bands,
    iri_text,
    marked,
    metric_name,
    number_cell,
    per_track,
    pi_in_per_mi,
    ride_table,
    smoothness_track,
    spans_caption,
    text_cell,
    verdict_words,
)
from roadprofile.smoothness.exclusions import excluded
from roadprofile.smoothness.exclusions import note as exclusion_note


def summary_section(analysis) -> dict:
    road = analysis.road
    items = [
        (
            "Section",
            f"{road.length:.1f} m analysed ({distance_range(road)}), "
            f"{counted(len(analysis.passes), 'pass', 'passes')}, spacing {road.dx:g} m",
        ),
    ]
    if analysis.fit is not None:
        fit = analysis.fit
        lo, hi = fit.gd_n0_ci
        items.append(
            (
                "ISO 8608 class",
                f"{fit.road_class}: Gd(n0) = {fmt_micro(fit.gd_n0)} × 10⁻⁶ m³ (95 % interval "
                f"{fmt_micro(lo)}–{fmt_micro(hi)} × 10⁻⁶ m³), w = {fit.w:.2f}",
            )
        )
    if analysis.iri is not None:
        text = f"{iri_text(analysis.iri)} overall: {analysis.iri_condition} (FHWA)"
        excluded_note = exclusion_note(road)
        if analysis.iri_segment_range is not None:
            lowest, highest = analysis.iri_segment_range
            among = " overlapping no exclusion" if excluded_note else ""
            text += (
                f"; per {analysis.iri_segment_length:g} m{among}: "
                f"{lowest:.2f}–{highest:.2f} m/km"
            )
        if excluded_note:  # the same words as the IRI section's note
            text += f"; {excluded_note}"
        items.append(("IRI (ASTM E1926)", text))
    if analysis.lowest_iri_correlation is not None:
        worst = analysis.lowest_iri_correlation
        verdict = {True: "met", False: "not met", None: "not judged"}[analysis.repeatable]
        items.append(
            (
                "Repeatability",
                f"lowest IRI-filtered cross-correlation of the pairs {worst:.3f} "
                f"(AASHTO R 56 asks ≥ {REPEATABILITY_THRESHOLD:.2f}: {verdict})",
            )
        )
    if analysis.sweep is not None:
        limits = analysis.thresholds
        table = ride_table(analysis)
        items.append(
            (
                "Ride comfort (ISO 2631-1)",
                per_track(table, "comfort", str)
                + " (the reaction scale of ISO 2631-1 C.2.3 on aw, the Wk-weighted RMS body "
                "acceleration); method: "
                + per_track(table, "comfort_method", str)
                + (
                    ""
                    if comfort.basic_sufficient(table)
                    else "; where the basic r.m.s. is not sufficient (ISO 2631-1 6.3), the "
                    "label on aw alone may understate the vibration: the ride table gives MTVV, "
                    "VDV and their ratios"
                ),
            )
        )
        items.append(
            (
                "Ride verdict",
                per_track(table, "verdict", verdict_words)
                + f" (judged on {metric_name(limits.metric)}: warning from "
                f"{limits.warning:.3g}, intervention from {limits.intervention:.3g})",
            )
        )
    if analysis.smoothness is not None:
        track = smoothness_track(analysis)
        pi = track.profile_index
        items.append(
            (
                "Smoothness",
                f"Ride Number {track.ride_number:.2f} (ASTM E1489, 0–5); Profile Index "
                f"{pi.pi:.0f} mm/km ({pi_in_per_mi(pi.pi):.1f} in/mi, simulated California "
                f"profilograph); {counted(len(pi.bumps), 'must-grind bump', 'must-grind bumps')}; "
                f"{counted(len(track.localized), 'stretch', 'stretches')} of localized roughness",
            )
        )
    if analysis.pair is not None:
        pair = analysis.pair
        items.append(
            (
                "Wheel paths (ASTM E1926)",
                f"MRI {iri_text(pair.mri)}: {condition_of(pair.mri)}; "
                f"HRI {iri_text(pair.hri)}: {condition_of(pair.hri)} (FHWA)",
            )
        )
    return {"warnings": list(analysis.warnings), "items": items}


# repeatability column -> (header, format); a column the table lacks is left out
_REPEATABILITY_COLUMNS = {
    "shift_m": ("shift [m]", fmt_plain(3)),
    "overlap_m": ("overlap [m]", fmt_plain(1)),
    "correlation": ("correlation [–]", fmt_plain(4)),
    "rms_difference_m": ("RMS difference [mm]", fmt_mm(3)),
    "iri_correlation": ("IRI-filtered cross-correlation [–]", fmt_plain(3)),
    "iri_i_m_per_km": ("IRI of pass i [m/km]", fmt_plain(2)),
    "iri_j_m_per_km": ("IRI of pass j [m/km]", fmt_plain(2)),
}


def passes_section(analysis) -> dict:
    section: dict[str, Any] = {
        "figure": figures.passes_figure(analysis),
        "spans": spans_caption(analysis.road),
        "several": bool(analysis.aligned),
        "repeatable": analysis.repeatable,
        "threshold": f"{REPEATABILITY_THRESHOLD:.2f}",
        "table": None,
        "worst": None,
    }
    table = analysis.repeatability
    if table is None:
        return section
    columns = [c for c in _REPEATABILITY_COLUMNS if c in table.columns]
    rows = []
    for _, row in table.iterrows():
        pair = f"{row['name_i']} / {row['name_j']}"
        cells = [text_cell("pair", pair)]
        cells += [number_cell(c, row[c], _REPEATABILITY_COLUMNS[c][1](row[c])) for c in columns]
        rows.append(Row(pair, cells))
    headers = ["pair (i / j)", *(_REPEATABILITY_COLUMNS[c][0] for c in columns)]
    section["table"] = data_table(headers, rows)
    if analysis.lowest_iri_correlation is not None:
        section["worst"] = f"{analysis.lowest_iri_correlation:.3f}"
    return section


def profile_section(analysis) -> dict:
    return {
        "figure": figures.road_figure(analysis),
        "spans": spans_caption(analysis.road),
        "history": list(analysis.road.history),
    }


# ProfileStats field -> (header, format)
_STATS_COLUMNS = {
    "n": ("samples N", fmt_int),
    "mean": ("mean [mm]", fmt_mm(3)),
    "std": ("standard deviation [mm]", fmt_mm(3)),
    "rms": ("RMS [mm]", fmt_mm(3)),
    "ra": ("Ra [mm]", fmt_mm(3)),
    "peak_to_valley": ("peak to valley [mm]", fmt_mm(2)),
    "skewness": ("skewness [–]", fmt_plain(3)),
    "kurtosis": ("excess kurtosis [–]", fmt_plain(3)),
    "n_groups": ("Sturges groups", fmt_int),
    "normality_pvalue": ("normality p-value [–]", fmt_pvalue),
}


def statistics_section(analysis) -> dict:
    rows = []
    for label, stats in analysis.stats.items():
        profile = analysis.detrended[label]
        length = number_cell("length", profile.length, fixed(profile.length, 2))
        cells = [text_cell("profile", label), length]
        for field, (_, fmt) in _STATS_COLUMNS.items():
            value = getattr(stats, field)
            cells.append(number_cell(field, value, fmt(value)))
        rows.append(Row(label, cells))
    headers = ["profile", "length [m]", *(h for h, _ in _STATS_COLUMNS.values())]
    label = analysis.road_label
    return {
        "table": data_table(headers, rows),
        "detrended": detrend_text(analysis),
        "test": next(iter(analysis.stats.values())).normality_test,
        "figure": figures.histogram_figure(analysis, label),
    }


def _fit_rows(analysis) -> list[Row]:
    fit = analysis.fit
    lo, hi = fit.gd_n0_ci
    lower, upper = analysis.class_limits
    band = "one-third octave" if fit.fraction == 3 else "octave"
    return [
        Row("class", [text_cell("road_class", fit.road_class, colspan=2)], "ISO 8608 class"),
        Row(
            "Gd(n0)",
            [number_cell("gd_n0", fit.gd_n0, fmt_micro(fit.gd_n0), colspan=2)],
            "Gd(n0) at n0 = 0.1 cycles/m [10⁻⁶ m³]",
        ),
        Row(
            "interval",
            [
                number_cell("gd_n0_ci_low", lo, fmt_micro(lo)),
                number_cell("gd_n0_ci_high", hi, fmt_micro(hi)),
            ],
            "95 % confidence interval of Gd(n0) [10⁻⁶ m³]",
        ),
        Row(
            "class limits",
            [
                number_cell("lo", lower, fmt_micro(lower)),
                number_cell("hi", upper, fmt_micro(upper) if finite(upper) else "no upper limit"),
            ],
            f"limits of class {fit.road_class} [10⁻⁶ m³]",
        ),
        Row(
            "w",
            [number_cell("w", fit.w, f"{fit.w:.2f}", colspan=2)],
            "waviness w [–]" + (" (fixed)" if fit.w_ci is None else " (fitted)"),
        ),
        Row(
            "band",
            [
                number_cell("band_low", fit.band[0], f"{fit.band[0]:.4g}"),
                number_cell("band_high", fit.band[1], f"{fit.band[1]:.4g}"),
            ],
            "band fitted [cycles/m]",
        ),
        Row(
            "points",
            [number_cell("n_points", fit.n_points, fmt_int(fit.n_points), colspan=2)],
            f"{band} band values fitted",
        ),
    ]


def psd_section(analysis) -> dict | None:
    if analysis.spectrum is None:
        return None
    return {
        "figure": figures.psd_figure(analysis),
        "fit": _fit_rows(analysis) if analysis.fit is not None else None,
    }


def _expected_iri(analysis) -> dict | None:
    """The mean IRI of Gaussian roads of the fitted spectrum and of its class, or None."""
    expected, fit = analysis.expected_iri, analysis.fit
    if expected is None or fit is None:
        return None
    return {
        "fitted": number_cell("expected_iri", expected.fitted, f"{expected.fitted:.2f}"),
        "of_class": number_cell(
            "class_expected_iri", expected.of_class, f"{expected.of_class:.2f}"
        ),
        "road_class": expected.road_class,
        "gd_n0": fmt_micro(fit.gd_n0),
        "w": f"{fit.w:.2f}",
        "class_gd_n0": fmt_micro(expected.class_gd_n0),
        "dx": None if expected.dx is None else f"{expected.dx:g}",
    }


def iri_section(analysis) -> dict | None:
    if analysis.iri is None:
        return None
    section: dict[str, Any] = {
        "overall": number_cell("iri", analysis.iri, f"{analysis.iri:.2f}"),
        "overall_in_per_mi": f"{in_per_mi(analysis.iri):.0f}",
        "condition": analysis.iri_condition,
        "range": distance_range(analysis.road),
        "bands": iri_bands(),
        "bands_source": IRI_BANDS_SOURCE,
        "interval": f"{analysis.iri_segment_length:g}",
        "figure": None,
        "spans": spans_caption(analysis.road),
        "table": None,
        "expected": _expected_iri(analysis),
    }
    per_profile = []
    for label, value in analysis.iris.items():
        if value is None:
            continue
        cells = [
            text_cell("profile", label),
            number_cell("iri", value, fixed(value, 2)),
            number_cell("iri_in_per_mi", in_per_mi(value), fixed(in_per_mi(value), 0)),
            text_cell("condition", condition_of(value), css="condition " + condition_of(value)),
        ]
        per_profile.append(Row(label, cells))
    section["profiles"] = data_table(
        ["profile", "IRI [m/km]", "IRI [in/mi]", "FHWA condition"], per_profile, css="data narrow"
    )
    if analysis.iri_segments is not None:
        section["figure"] = figures.iri_figure(analysis)
        rows = []
        for interval, value in analysis.iri_segments.items():
            rating = condition_of(value)
            cells = [
                number_cell("from", interval.left, fixed(interval.left, 2)),
                number_cell("to", interval.right, fixed(interval.right, 2)),
                number_cell("iri", value, fixed(value, 2)),
                number_cell("iri_in_per_mi", in_per_mi(value), fixed(in_per_mi(value), 0)),
                text_cell("condition", rating, css="condition " + rating),
            ]
            rows.append(Row(f"{interval.left:g}", cells))
        section["table"] = marked(
            data_table(
                ["from [m]", "to [m]", "IRI [m/km]", "IRI [in/mi]", "FHWA condition"],
                rows,
                css="data narrow",
            ),
            excluded(analysis.iri_segments),
        )
    return section
