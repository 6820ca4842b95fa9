"""The report's ride section (the half-car speed sweep) and its methods section."""

from __future__ import annotations

import platform
from typing import Any

from roadprofile.app import comfort
from roadprofile.app.report import figures
from roadprofile.app.report.cells import (
    Row,
    counted,
    detrend_text,
    fmt_mm,
    fmt_plain,
    metric_name,
    number_cell,
    ride_table,
    text_cell,
    verdict_css,
)
from roadprofile.app.report.smoothness import smoothness_methods

# Table 1 symbol -> (description, unit)
_CAR_PARAMETERS = {
    "m": ("half body mass", "kg"),
    "Iy": ("half body pitch moment of inertia", "kg m²"),
    "m1": ("front wheel (unsprung) mass", "kg"),
    "m2": ("rear wheel (unsprung) mass", "kg"),
    "k1": ("front suspension stiffness", "N/m"),
    "k2": ("rear suspension stiffness", "N/m"),
    "c1": ("front suspension damping", "N s/m"),
    "c2": ("rear suspension damping", "N s/m"),
    "kt1": ("front tyre stiffness", "N/m"),
    "kt2": ("rear tyre stiffness", "N/m"),
    "ct1": ("front tyre damping", "N s/m"),
    "ct2": ("rear tyre damping", "N s/m"),
    "a1": ("centre of gravity to front axle", "m"),
    "a2": ("centre of gravity to rear axle", "m"),
}


_SWEEP_COLUMNS = {
    "body_disp_rms_m": ("body displacement [mm]", "RMS", fmt_mm(2)),
    "body_disp_peak_m": ("body displacement [mm]", "peak", fmt_mm(2)),
    "body_vel_rms_mps": ("body velocity [mm/s]", "RMS", fmt_mm(1)),
    "body_vel_peak_mps": ("body velocity [mm/s]", "peak", fmt_mm(1)),
    "body_acc_rms_mps2": ("body acceleration [m/s²]", "RMS", fmt_plain(3)),
    "body_acc_peak_mps2": ("body acceleration [m/s²]", "peak", fmt_plain(3)),
    "aw_mps2": ("body acceleration [m/s²]", "aw", fmt_plain(3)),
    "vdv_mps1_75": ("VDV [m/s¹·⁷⁵]", "", fmt_plain(3)),
    "front_susp_travel_m": ("suspension travel [mm]", "front", fmt_mm(1)),
    "rear_susp_travel_m": ("suspension travel [mm]", "rear", fmt_mm(1)),
    "front_dlc": ("dynamic load coefficient [–]", "front", fmt_plain(3)),
    "rear_dlc": ("dynamic load coefficient [–]", "rear", fmt_plain(3)),
    "comfort": ("ISO 2631-1 comfort", "", str),
    "comfort_method": ("ISO 2631-1 method", "", str),
    "verdict": ("verdict", "", str),
}
# the additional evaluation of ISO 2631-1 6.3, shown after the method where the basic r.m.s.
# does not suffice at some speed (roadprofile.app.comfort)
_ADDITIONAL = "additional evaluation (ISO 2631-1 6.3)"
_ADDITIONAL_COLUMNS = {
    "crest_factor": (_ADDITIONAL, "crest factor", fmt_plain(1)),
    "mtvv_mps2": (_ADDITIONAL, "MTVV [m/s²]", fmt_plain(3)),
    "mtvv_ratio": (_ADDITIONAL, "MTVV/aw", fmt_plain(2)),
    "vdv_ratio": (_ADDITIONAL, "VDV/(aw T¼)", fmt_plain(2)),
}


def _sweep_columns(table) -> dict:
    """The columns the ride table shows: `_SWEEP_COLUMNS`, and after the method the
    additional evaluation where the basic r.m.s. method is not sufficient."""
    columns = {}
    for column, spec in _SWEEP_COLUMNS.items():
        if column in table.columns:
            columns[column] = spec
        if column == "comfort_method" and not comfort.basic_sufficient(table):
            columns |= _ADDITIONAL_COLUMNS
    return columns


def ride_section(analysis) -> dict:
    section: dict[str, Any] = {"asked": analysis.car is not None, "table": None, "paths": None}
    if analysis.sweep is None:
        return section
    table = ride_table(analysis)
    two = "track" in table.index.names
    if two:  # a speed's two rows together, left then right
        names = table.attrs.get("tracks", {})
        section["paths"] = {"left": names.get("left"), "right": names.get("right")}
        table = table.swaplevel().sort_index(level=0, sort_remaining=False, kind="stable")
    shown = _sweep_columns(table)
    columns = list(shown)
    # header groups: consecutive columns of one group share its label (a group of one
    # column without a sub-header spans both header rows)
    groups: list[dict[str, Any]] = [{"label": "speed [km/h]", "subs": []}]
    if two:
        groups.append({"label": "wheel path", "subs": []})
    for column in columns:
        group, sub, _ = shown[column]
        if sub and groups[-1]["label"] == group and groups[-1]["subs"]:
            groups[-1]["subs"].append(sub)
        else:
            groups.append({"label": group, "subs": [sub] if sub else []})
    rows = []
    for key, row in table.iterrows():
        speed, track = key if two else (key, None)
        cells = [number_cell("speed_kmh", speed, f"{speed:g}")]
        if two:
            cells.append(text_cell("track", track))
        for column in columns:
            value = row[column]
            if column in ("comfort", "comfort_method"):
                cells.append(text_cell(column, value))
            elif column == "verdict":
                cells.append(text_cell(column, value, css=verdict_css(value)))
            else:
                cells.append(number_cell(column, value, shown[column][2](value)))
        rows.append(Row(f"{speed:g}" if track is None else f"{speed:g} {track}", cells))
    limits = analysis.thresholds
    section.update(
        table={"groups": groups, "rows": rows},
        metric=metric_name(limits.metric),
        warning=f"{limits.warning:.3g}",
        intervention=f"{limits.intervention:.3g}",
        method=comfort.statement(table),
        additional=not comfort.basic_sufficient(table),
        figure=figures.ride_figure(analysis),
    )
    return section


def methods_section(analysis) -> dict:
    spectrum, fit = analysis.spectrum, analysis.fit
    psd = None
    if spectrum is not None:
        meta = spectrum.meta
        psd = {
            "method": meta.get("method", "welch"),
            "window": meta.get("window"),
            "segment_length": f"{spectrum.segment_length:.1f}",
            "nperseg": spectrum.nperseg,
            "dn": f"{spectrum.dn:.4g}",
            "overlap": f"{100 * meta.get('overlap', 0):.0f}",
            "segments": counted(spectrum.n_segments, "segment", "segments"),
            "detrend": meta.get("detrend"),
            "fit": None
            if fit is None
            else {
                "bands": "one-third octave" if fit.fraction == 3 else "octave",
                "band": f"{fit.band[0]:.4g}–{fit.band[1]:.4g}",
                "w": f"{'fixed at' if fit.w_ci is None else 'fitted:'} {fit.w:g}",
            },
        }
    steps = [s for s in analysis.road.history if s.startswith("detrend")]
    ride = None
    if analysis.car is not None:
        limits = analysis.thresholds
        ride = {
            "speeds": ", ".join(f"{v:g}" for v in analysis.settings["speeds_kmh"]),
            "metric": metric_name(limits.metric),
            "warning": f"{limits.warning:.3g}",
            "intervention": f"{limits.intervention:.3g}",
            "source": limits.source,
            "car_caption": car_caption(analysis),
            "car": [
                Row(
                    symbol,
                    [
                        text_cell("symbol", symbol),
                        text_cell("description", _CAR_PARAMETERS.get(symbol, ("", ""))[0]),
                        number_cell("value", value, f"{value:g}"),
                        text_cell("unit", _CAR_PARAMETERS.get(symbol, ("", ""))[1]),
                    ],
                )
                for symbol, value in analysis.car.to_dict().items()
            ],
        }
    return {
        "passes": len(analysis.passes),
        "max_shift": f"{analysis.settings['max_shift_m']:g}",
        "detrended": detrend_text(analysis),
        "last_detrend": steps[-1] if steps else None,
        "psd": psd,
        "interval": f"{analysis.iri_segment_length:g}",
        "ride": ride,
        "smoothness": smoothness_methods(analysis),
        "paths": analysis.pair is not None,
        "versions": Versions(figures.matplotlib_version()),
    }


def car_caption(analysis) -> str:
    """Where the car's parameters come from: Table 1, or which of them were changed."""
    if not analysis.car_changed:
        return "Table 1 of the source paper."
    return f"Table 1 of the source paper, except {', '.join(analysis.car_changed)} (as given)."


class Versions:
    """The page's line of versions: Python's, the libraries this process has imported, and
    matplotlib's as `figures.matplotlib_version` gives it (a dict filled in where the
    figures are drawn, when their block ends: read when the page is rendered)."""

    def __init__(self, matplotlib: dict) -> None:
        self.matplotlib = matplotlib

    def __str__(self) -> str:
        import numpy
        import pandas
        import scipy

        import roadprofile

        return (
            f"roadprofile {roadprofile.__version__}, Python {platform.python_version()}, "
            f"NumPy {numpy.__version__}, SciPy {scipy.__version__}, "
            f"pandas {pandas.__version__}, matplotlib {self.matplotlib['version']}."
        )
