"""The HTML report of an `Analysis`: passes, statistics, PSD and ISO 8608 class, IRI, ride.

A view only: `roadprofile.app.analysis.analyze` computes the numbers; `render` formats them
into plain values (text, table rows, PNG figures as data URIs) and fills the Jinja2 templates
of ``roadprofile/app/templates`` with them, into one self-contained page; `write` writes it
atomically.
"""

from __future__ import annotations

import base64
import functools
import io
import math
import platform
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, NamedTuple

from roadprofile.app.analysis import (
    AVERAGE,
    DETREND_NONE,
    REPEATABILITY_THRESHOLD,
    SURVEY_FIELDS,
)
from roadprofile.app.conditions import IN_PER_MI, IRI_BANDS, IRI_BANDS_SOURCE, iri_condition
from roadprofile.profile import Profile, ProfileError

__all__ = ["SECTIONS", "TEMPLATE", "environment", "render", "write"]

#: The sections of the report, in order: anchor -> heading.
SECTIONS = {
    "summary": "Summary",
    "passes": "Passes and their repeatability",
    "profile": "Averaged, detrended profile",
    "statistics": "Statistics of the elevations",
    "psd": "Displacement PSD and ISO 8608 class",
    "iri": "International Roughness Index",
    "smoothness": "Smoothness",
    "paths": "Wheel paths: MRI and HRI",
    "ride": "Ride: half-car speed sweep",
    "methods": "Methods",
}
#: The page template (in ``roadprofile/app/templates``); it includes the others.
TEMPLATE = "report.html.j2"
#: Resolution of the embedded PNG figures [dots per inch].
DPI = 110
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
# notes of the analysis shown in each section (the report's summary shows what was read)
_NOTES = {"summary": ("input",), "methods": (), "smoothness": (), "paths": ()}
# the start of the note of a smoothness that failed (analysis._Notes.attempt, section "iri")
_SMOOTHNESS_NOTE = "smoothness: "
# matplotlib style of every figure: readable at the page's width
_RC = {"font.size": 9.5, "axes.titlesize": 10.5, "axes.titleweight": "bold"}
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


@functools.cache
def environment():
    """The Jinja2 environment of the report's templates (autoescaped, strict)."""
    import jinja2

    return jinja2.Environment(
        loader=jinja2.PackageLoader("roadprofile.app", "templates"),
        autoescape=jinja2.select_autoescape(("html", "j2")),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )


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


def _finite(value: Any) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def _fixed(value: Any, digits: int, scale: float = 1.0) -> str:
    if not _finite(value):
        return "–"
    # + 0.0: a mean of -1e-19 m reads 0.000, not -0.000
    return f"{round(float(value) * scale, digits) + 0.0:.{digits}f}"


def _fmt_mm(digits: int) -> Callable[[Any], str]:
    return lambda value: _fixed(value, digits, 1e3)


def _fmt_plain(digits: int) -> Callable[[Any], str]:
    return lambda value: _fixed(value, digits)


def _fmt_int(value: Any) -> str:
    return f"{int(value):d}"


def _fmt_pvalue(value: Any) -> str:
    if not _finite(value):
        return "–"
    return "< 0.001" if value < 0.001 else f"{value:.3f}"


def _fmt_micro(value: Any) -> str:
    """m³ in units of 10⁻⁶ m³ (the scale of ISO 8608 classes A-C)."""
    return _fixed(value, 2, 1e6)


def _num(field: str, value: Any, text: str, **kwargs: Any) -> Cell:
    exact = repr(float(value)) if _finite(value) else None
    return Cell(field, text, exact, True, **kwargs)


def _text(field: str, value: Any, **kwargs: Any) -> Cell:
    return Cell(field, str(value), str(value), False, **kwargs)


def _table(headers: Sequence[str], rows: Sequence[Row], css: str = "data") -> dict:
    """A table for the ``table`` macro (its caption is the caller's); a long one folds."""
    rows = list(rows)
    return {"headers": list(headers), "rows": rows, "css": css, "fold": len(rows) > FOLD_ROWS}


def _count(number: int, one: str, many: str) -> str:
    return f"{number} {one if number == 1 else many}"


def _distance_range(profile: Profile) -> str:
    return f"{profile.start:.2f}–{profile.end:.2f} m"


def _metric_name(metric: str) -> str:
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


def _per_track(table, column: str, words: Callable[[str], str]) -> str:
    """`_grouped` of a sweep; of a two-track sweep, "left wheel path (LEFT): ...; right ..."."""
    if "track" not in table.index.names:
        return _grouped(table, column, words)
    names = table.attrs.get("tracks", {})
    return "; ".join(
        f"{track} wheel path ({names.get(track, track)}): "
        + _grouped(table.xs(track, level="track"), column, words)
        for track in table.index.get_level_values("track").unique()
    )


def _verdict_words(verdict: str) -> str:
    from vehicle.sweep import VERDICTS

    return _BELOW_WARNING if verdict == VERDICTS[0] else _VERDICT_WORDS.get(verdict, verdict)


def _verdict_css(verdict: str) -> str:
    return "verdict " + "-".join(str(verdict).split())


def _in_per_mi(iri_m_per_km: float) -> float:
    return iri_m_per_km / IN_PER_MI


def _iri_text(iri_m_per_km: float) -> str:
    return f"{iri_m_per_km:.2f} m/km ({_in_per_mi(iri_m_per_km):.0f} in/mi)"


def _iri_bands() -> list[dict[str, str]]:
    """The FHWA bands, each with its limits in m/km and in/mi."""
    bands, lower = [], None
    for rating, upper, _ in IRI_BANDS:
        if lower is None:
            in_mi, m_km = f"below {upper:g}", f"below {upper * IN_PER_MI:.2f}"
        elif math.isinf(upper):
            in_mi, m_km = f"above {lower:g}", f"above {lower * IN_PER_MI:.2f}"
        else:
            in_mi = f"{lower:g}–{upper:g}"
            m_km = f"{lower * IN_PER_MI:.2f}–{upper * IN_PER_MI:.2f}"
        bands.append({"rating": rating, "m_per_km": m_km, "in_per_mi": in_mi})
        lower = upper
    return bands


def _detrend_text(analysis) -> str:
    method = analysis.settings["detrend"]
    if method == DETREND_NONE:
        return "not detrended"
    options = ", ".join(f"{k} = {v:g}" for k, v in analysis.settings["detrend_options"].items())
    return f"detrended ({method}{', ' + options if options else ''})"


# -- figures -------------------------------------------------------------------------------
def _figure(draw: Callable[[Any], None], size: tuple[float, float], alt: str) -> dict:
    """A figure drawn by ``draw(fig)`` on the Agg canvas: its PNG data URI, alt text, width."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=size, layout="constrained")
        FigureCanvasAgg(fig)
        draw(fig)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=DPI)
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return {"uri": f"data:image/png;base64,{data}", "alt": alt, "width": round(size[0] * DPI)}


def _passes_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        if analysis.aligned:
            # no title: the legend sits above the axes (the caption says what is drawn)
            rp.plot.passes(analysis.aligned, ax, average=analysis.average)
        else:
            rp.plot.profile(analysis.passes[0], ax)

    return _figure(draw, (9.0, 3.6), "the passes overlaid")


def _road_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        rp.plot.profile(analysis.road, ax, color="#08519c")
        ax.axhline(0.0, color="0.4", linewidth=0.6)
        ax.set_title(f"{analysis.road.name or 'profile'}, {_detrend_text(analysis)}")

    return _figure(draw, (9.0, 3.2), "the detrended average profile")


def _histogram_figure(analysis, label: str) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        rp.plot.histogram(analysis.road, ax, stats=analysis.stats[label])
        ax.set_title(f"Histogram of the elevations of the {label} (Sturges' groups)")

    return _figure(draw, (6.6, 4.4), "histogram of the elevations with a normal curve")


def _psd_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        rp.plot.psd(analysis.spectrum, ax, fit=analysis.fit, octave=3)

    return _figure(draw, (7.6, 5.8), "displacement PSD on log-log axes with the ISO 8608 classes")


def _iri_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        rp.plot.iri(analysis.iri_segments, ax, overall=analysis.iri)
        ax.set_title(f"IRI per {analysis.iri_segment_length:g} m interval")

    return _figure(draw, (9.0, 3.4), "IRI per interval, bar chart")


# ride panels: vehicle.plot.sweep quantity -> title (the paper's figure of it)
_RIDE_PANELS = {
    "body_disp": "Body displacement (Fig. 14)",
    "body_vel": "Body velocity (Fig. 15)",
    "body_acc": "Body acceleration (Fig. 16)",
}


def _ride_quantities(metric: str) -> dict[str, str]:
    """The panels: the paper's three, and the group of the verdict metric if another."""
    from vehicle.plot import SWEEP_QUANTITIES

    panels = dict(_RIDE_PANELS)
    for key, (quantity, columns) in SWEEP_QUANTITIES.items():
        if metric in columns and key not in panels:
            panels[key] = f"{quantity.what.capitalize()} (the verdict's metric)"
    return panels


def _ride_table(analysis):
    """The sweep the report shows: of both wheel paths for a pair, else of the profile."""
    pair = analysis.pair
    if pair is not None and pair.get("sweep") is not None:
        return pair["sweep"]
    return analysis.sweep


def _ride_figure(analysis) -> dict:
    from vehicle import plot

    panels = _ride_quantities(analysis.thresholds.metric)
    table = _ride_table(analysis)

    def draw(fig):
        axes = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
        for ax, (quantity, title) in zip(axes, panels.items(), strict=True):
            plot.sweep(table, quantity, ax)
            ax.set_title(title, loc="left")
        for ax in axes[:-1]:
            ax.set_xlabel("")
        fig.align_ylabels(axes)

    return _figure(
        draw,
        (9.0, 2.7 * len(panels) + 0.3),
        "body displacement, velocity and acceleration against speed",
    )


# -- sections ------------------------------------------------------------------------------
def _track_text(track: str | None) -> str | None:
    """The wheel path a track name means: "Left wheel path (LEFT)"; None for no track."""
    if track is None:
        return None
    word = str(track).strip().lower()
    for side in ("left", "right"):
        if word == side[0] or word.startswith(side) or word in (f"{side[0]}wp", f"{side[0]}iri"):
            return f"{side.capitalize()} wheel path ({track})"
    return f"Wheel path {track}"


def _title(analysis) -> str:
    """The page's title: the analysis's, and the wheel path every section is of, if one."""
    path = _track_text(analysis.track)
    return analysis.title if path is None else f"{analysis.title}: {path}"


def _header(analysis) -> dict:
    import roadprofile

    return {
        "track": _track_text(analysis.track),
        "survey": [(name.capitalize(), analysis.survey.get(name)) for name in SURVEY_FIELDS],
        "sources": list(analysis.sources),
        "created": analysis.created.strftime("%Y-%m-%d %H:%M %Z").strip(),
        "software": f"roadprofile {roadprofile.__version__}",
    }


def _summary(analysis) -> dict:
    road = analysis.road
    items = [
        (
            "Section",
            f"{road.length:.1f} m analysed ({_distance_range(road)}), "
            f"{_count(len(analysis.passes), 'pass', 'passes')}, spacing {road.dx:g} m",
        ),
    ]
    if analysis.fit is not None:
        fit = analysis.fit
        lo, hi = fit.gd_n0_ci
        items.append(
            (
                "ISO 8608 class",
                f"{fit.road_class}: Gd(n0) = {_fmt_micro(fit.gd_n0)} × 10⁻⁶ m³ (95 % interval "
                f"{_fmt_micro(lo)}–{_fmt_micro(hi)} × 10⁻⁶ m³), w = {fit.w:.2f}",
            )
        )
    if analysis.iri is not None:
        text = f"{_iri_text(analysis.iri)} overall: {analysis.iri_condition} (FHWA)"
        if analysis.iri_segments is not None:
            values = analysis.iri_segments.to_numpy()
            text += (
                f"; per {analysis.iri_segment_length:g} m: {values.min():.2f}–"
                f"{values.max():.2f} m/km"
            )
        items.append(("IRI (ASTM E1926)", text))
    if analysis.repeatability is not None and "iri_correlation" in analysis.repeatability:
        worst = float(analysis.repeatability["iri_correlation"].min())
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
        table = _ride_table(analysis)
        items.append(
            (
                "Ride comfort (ISO 2631-1)",
                _per_track(table, "comfort", str)
                + " (the reaction scale of ISO 2631-1 C.2.3 on aw, the Wk-weighted RMS body "
                "acceleration)",
            )
        )
        items.append(
            (
                "Ride verdict",
                _per_track(table, "verdict", _verdict_words)
                + f" (judged on {_metric_name(limits.metric)}: warning from "
                f"{limits.warning:.3g}, intervention from {limits.intervention:.3g})",
            )
        )
    if analysis.smoothness is not None:
        track = _smoothness_track(analysis)
        pi = track.profile_index
        items.append(
            (
                "Smoothness",
                f"Ride Number {track.ride_number:.2f} (ASTM E1489, 0–5); Profile Index "
                f"{pi.pi:.0f} mm/km ({_pi_in_per_mi(pi.pi):.1f} in/mi, simulated California "
                f"profilograph); {_count(len(pi.bumps), 'must-grind bump', 'must-grind bumps')}; "
                f"{_count(len(track.localized), 'stretch', 'stretches')} of localized roughness",
            )
        )
    if analysis.pair is not None:
        pair = analysis.pair
        items.append(
            (
                "Wheel paths (ASTM E1926)",
                f"MRI {_iri_text(pair['mri'])}: {_rating(pair['mri'])}; "
                f"HRI {_iri_text(pair['hri'])}: {_rating(pair['hri'])} (FHWA)",
            )
        )
    return {"warnings": list(analysis.warnings), "items": items}


# repeatability column -> (header, format); a column the table lacks is left out
_REPEATABILITY_COLUMNS = {
    "shift_m": ("shift [m]", _fmt_plain(3)),
    "overlap_m": ("overlap [m]", _fmt_plain(1)),
    "correlation": ("correlation [–]", _fmt_plain(4)),
    "rms_difference_m": ("RMS difference [mm]", _fmt_mm(3)),
    "iri_correlation": ("IRI-filtered cross-correlation [–]", _fmt_plain(3)),
    "iri_i_m_per_km": ("IRI of pass i [m/km]", _fmt_plain(2)),
    "iri_j_m_per_km": ("IRI of pass j [m/km]", _fmt_plain(2)),
}


def _passes(analysis) -> dict:
    section: dict[str, Any] = {
        "figure": _passes_figure(analysis),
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
        cells = [_text("pair", pair)]
        cells += [_num(c, row[c], _REPEATABILITY_COLUMNS[c][1](row[c])) for c in columns]
        rows.append(Row(pair, cells))
    headers = ["pair (i / j)", *(_REPEATABILITY_COLUMNS[c][0] for c in columns)]
    section["table"] = _table(headers, rows)
    if "iri_correlation" in table:
        section["worst"] = f"{float(table['iri_correlation'].min()):.3f}"
    return section


def _profile(analysis) -> dict:
    return {"figure": _road_figure(analysis), "history": list(analysis.road.history)}


# ProfileStats field -> (header, format)
_STATS_COLUMNS = {
    "n": ("samples N", _fmt_int),
    "mean": ("mean [mm]", _fmt_mm(3)),
    "std": ("standard deviation [mm]", _fmt_mm(3)),
    "rms": ("RMS [mm]", _fmt_mm(3)),
    "ra": ("Ra [mm]", _fmt_mm(3)),
    "peak_to_valley": ("peak to valley [mm]", _fmt_mm(2)),
    "skewness": ("skewness [–]", _fmt_plain(3)),
    "kurtosis": ("excess kurtosis [–]", _fmt_plain(3)),
    "n_groups": ("Sturges groups", _fmt_int),
    "normality_pvalue": ("normality p-value [–]", _fmt_pvalue),
}


def _statistics(analysis) -> dict:
    rows = []
    for label, stats in analysis.stats.items():
        profile = analysis.detrended[label]
        length = _num("length", profile.length, _fixed(profile.length, 2))
        cells = [_text("profile", label), length]
        for field, (_, fmt) in _STATS_COLUMNS.items():
            value = getattr(stats, field)
            cells.append(_num(field, value, fmt(value)))
        rows.append(Row(label, cells))
    headers = ["profile", "length [m]", *(h for h, _ in _STATS_COLUMNS.values())]
    label = analysis.road_label
    return {
        "table": _table(headers, rows),
        "detrended": _detrend_text(analysis),
        "test": next(iter(analysis.stats.values())).normality_test,
        "figure": _histogram_figure(analysis, label),
    }


def _fit_rows(fit) -> list[Row]:
    from roadprofile import iso8608

    limits = iso8608.classes().loc[fit.road_class]
    lo, hi = fit.gd_n0_ci
    lower, upper = limits["gd_n0_lower_m3"], limits["gd_n0_upper_m3"]
    band = "one-third octave" if fit.fraction == 3 else "octave"
    return [
        Row("class", [_text("road_class", fit.road_class, colspan=2)], "ISO 8608 class"),
        Row(
            "Gd(n0)",
            [_num("gd_n0", fit.gd_n0, _fmt_micro(fit.gd_n0), colspan=2)],
            "Gd(n0) at n0 = 0.1 cycles/m [10⁻⁶ m³]",
        ),
        Row(
            "interval",
            [_num("gd_n0_ci_low", lo, _fmt_micro(lo)), _num("gd_n0_ci_high", hi, _fmt_micro(hi))],
            "95 % confidence interval of Gd(n0) [10⁻⁶ m³]",
        ),
        Row(
            "class limits",
            [
                _num("lo", lower, _fmt_micro(lower)),
                _num("hi", upper, _fmt_micro(upper) if _finite(upper) else "no upper limit"),
            ],
            f"limits of class {fit.road_class} [10⁻⁶ m³]",
        ),
        Row(
            "w",
            [_num("w", fit.w, f"{fit.w:.2f}", colspan=2)],
            "waviness w [–]" + (" (fixed)" if fit.w_ci is None else " (fitted)"),
        ),
        Row(
            "band",
            [
                _num("band_low", fit.band[0], f"{fit.band[0]:.4g}"),
                _num("band_high", fit.band[1], f"{fit.band[1]:.4g}"),
            ],
            "band fitted [cycles/m]",
        ),
        Row(
            "points",
            [_num("n_points", fit.n_points, _fmt_int(fit.n_points), colspan=2)],
            f"{band} band values fitted",
        ),
    ]


def _psd(analysis) -> dict | None:
    if analysis.spectrum is None:
        return None
    return {
        "figure": _psd_figure(analysis),
        "fit": _fit_rows(analysis.fit) if analysis.fit is not None else None,
    }


def _rating(value: Any) -> str:
    return iri_condition(value) if _finite(value) and value >= 0 else "–"


def _expected_iri(analysis) -> dict | None:
    """The mean IRI of Gaussian roads of the fitted spectrum and of its class, or None."""
    expected, fit = analysis.expected_iri, analysis.fit
    if expected is None or fit is None:
        return None
    return {
        "fitted": _num("expected_iri", expected.fitted, f"{expected.fitted:.2f}"),
        "of_class": _num("class_expected_iri", expected.of_class, f"{expected.of_class:.2f}"),
        "road_class": expected.road_class,
        "gd_n0": _fmt_micro(fit.gd_n0),
        "w": f"{fit.w:.2f}",
        "class_gd_n0": _fmt_micro(_class_level(expected.road_class)),
        "dx": None if expected.dx is None else f"{expected.dx:g}",
    }


def _class_level(letter: str) -> float:
    from roadprofile import iso8608

    return iso8608.class_gd_n0(letter)


def _iri(analysis) -> dict | None:
    if analysis.iri is None:
        return None
    section: dict[str, Any] = {
        "overall": _num("iri", analysis.iri, f"{analysis.iri:.2f}"),
        "overall_in_per_mi": f"{_in_per_mi(analysis.iri):.0f}",
        "condition": analysis.iri_condition,
        "range": _distance_range(analysis.road),
        "bands": _iri_bands(),
        "bands_source": IRI_BANDS_SOURCE,
        "interval": f"{analysis.iri_segment_length:g}",
        "figure": None,
        "table": None,
        "expected": _expected_iri(analysis),
    }
    per_profile = []
    for label, value in analysis.iris.items():
        if value is None:
            continue
        cells = [
            _text("profile", label),
            _num("iri", value, _fixed(value, 2)),
            _num("iri_in_per_mi", _in_per_mi(value), _fixed(_in_per_mi(value), 0)),
            _text("condition", _rating(value), css="condition " + _rating(value)),
        ]
        per_profile.append(Row(label, cells))
    section["profiles"] = _table(
        ["profile", "IRI [m/km]", "IRI [in/mi]", "FHWA condition"], per_profile, css="data narrow"
    )
    if analysis.iri_segments is not None:
        section["figure"] = _iri_figure(analysis)
        rows = []
        for interval, value in analysis.iri_segments.items():
            rating = _rating(value)
            cells = [
                _num("from", interval.left, _fixed(interval.left, 2)),
                _num("to", interval.right, _fixed(interval.right, 2)),
                _num("iri", value, _fixed(value, 2)),
                _num("iri_in_per_mi", _in_per_mi(value), _fixed(_in_per_mi(value), 0)),
                _text("condition", rating, css="condition " + rating),
            ]
            rows.append(Row(f"{interval.left:g}", cells))
        section["table"] = _table(
            ["from [m]", "to [m]", "IRI [m/km]", "IRI [in/mi]", "FHWA condition"],
            rows,
            css="data narrow",
        )
    return section


def _smoothness_track(analysis):
    """The road's `TrackSmoothness` (the smoothness of an analysis has one track)."""
    return next(iter(analysis.smoothness.tracks.values()))


def _pi_in_per_mi(pi_mm_per_km: float) -> float:
    return pi_mm_per_km / (1e3 * IN_PER_MI)


def _threshold_m_per_km(threshold: Any) -> float:
    """The localized-roughness threshold of the settings (as given, with its unit) in m/km."""
    from roadprofile.smoothness.continuous import parse_threshold as _threshold

    return _threshold(tuple(threshold) if isinstance(threshold, list) else threshold)


def _profilograph_defaults() -> dict[str, Any]:
    """The parameters `roadprofile.profile_index` ran with (the analysis takes its defaults)."""
    import inspect

    import roadprofile as rp

    return {
        name: parameter.default
        for name, parameter in inspect.signature(rp.profile_index).parameters.items()
        if parameter.default is not inspect.Parameter.empty
    }


def _from_to(interval) -> list[Cell]:
    return [
        _num("from", interval.left, _fixed(interval.left, 2)),
        _num("to", interval.right, _fixed(interval.right, 2)),
    ]


def _iri_cells(field: str, value: Any) -> list[Cell]:
    """IRI-like roughness [m/km]: in m/km, in in/mi and its FHWA condition."""
    rating = _rating(value)
    us = _in_per_mi(value) if _finite(value) else value
    return [
        _num(field, value, _fixed(value, 2)),
        _num(f"{field}_in_per_mi", us, _fixed(us, 0)),
        _text(f"{field}_condition", rating, css="condition " + rating),
    ]


def _continuous_figure(analysis, continuous, limit: float, stretches) -> dict:
    base = analysis.smoothness.settings["base_length_m"]

    def draw(fig):
        ax = fig.subplots()
        spans = zip(stretches["start_m"], stretches["end_m"], strict=True)
        for i, (start, end) in enumerate(spans):
            label = "localized roughness" if i == 0 else None
            ax.axvspan(start, end, color="#fdae6b", alpha=0.45, linewidth=0, label=label)
        ax.plot(continuous.index, continuous.to_numpy(), color="#08519c", linewidth=0.8,
                label="continuous IRI")
        ax.axhline(limit, color="#c62828", linewidth=1.0, linestyle="--",
                   label=f"threshold {limit:.2f} m/km")
        ax.set_xlabel("distance [m]")
        ax.set_ylabel("continuous IRI [m/km]")
        ax.set_xlim(analysis.road.start, analysis.road.end)
        ax.set_ylim(bottom=0.0)
        ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
        ax.set_title(f"Continuous IRI over a {base:g} m ({base / 0.3048:.0f} ft) base length")

    return _figure(draw, (9.0, 3.4), "continuous IRI along the road with the threshold line")


def _smoothness(analysis) -> dict:
    """The ride statistics of the road: IRI, RN, PI, must-grind bumps, localized roughness."""
    failed = any(t.startswith(_SMOOTHNESS_NOTE) for t in analysis.notes.get("iri", ()))
    result = analysis.smoothness
    section: dict[str, Any] = {"asked": result is not None or failed, "computed": False}
    if result is None:
        return section
    import roadprofile as rp

    track = _smoothness_track(analysis)
    settings = result.settings
    pi = track.profile_index
    base = settings["base_length_m"]
    limit = _threshold_m_per_km(settings["threshold"])
    overall = [
        Row("iri", _iri_cells("iri", track.iri), "IRI (ASTM E1926) [m/km, in/mi, FHWA]"),
        Row(
            "ride_number",
            [_num("ride_number", track.ride_number, f"{track.ride_number:.2f}", colspan=3)],
            "Ride Number (ASTM E1489, 0–5)",
        ),
        Row(
            "pi",
            [
                _num("pi", pi.pi, _fixed(pi.pi, 0)),
                _num("pi_in_per_mi", _pi_in_per_mi(pi.pi), _fixed(_pi_in_per_mi(pi.pi), 2)),
                _text("pi_blank", ""),
            ],
            "Profile Index (California profilograph, ASTM E2955 / CT 526) [mm/km, in/mi]",
        ),
    ]
    segments = []
    for interval, row in track.segments.iterrows():
        fraction = row["filled_fraction"]
        cells = _from_to(interval) + _iri_cells("iri", row["iri_m_per_km"])
        cells.append(_num("ride_number", row["ride_number"], _fixed(row["ride_number"], 2)))
        cells.append(_num("filled_fraction", fraction, _fixed(fraction, 1, 100.0)))
        segments.append(Row(f"{interval.left:g}", cells))
    pi_rows = []
    for interval, row in pi.segments.iterrows():
        value = row["pi_mm_per_km"]
        cells = _from_to(interval) + [
            _num("pi", value, _fixed(value, 0)),
            _num("pi_in_per_mi", _pi_in_per_mi(value), _fixed(_pi_in_per_mi(value), 2)),
            _num("scallops", row["scallops"], _fmt_int(row["scallops"])),
            _num("filled_m", row["filled_m"], _fixed(row["filled_m"], 2)),
        ]
        pi_rows.append(Row(f"{interval.left:g}", cells))
    bumps = []
    for i, row in enumerate(pi.bumps.itertuples(index=False)):
        height = row.height_m
        cells = [
            _num("start", row.start_m, _fixed(row.start_m, 2)),
            _num("end", row.end_m, _fixed(row.end_m, 2)),
            _num("length", row.length_m, _fixed(row.length_m, 2)),
            _num("height", height, _fixed(height, 1, 1e3)),
            _num("height_in", height / 0.0254, _fixed(height / 0.0254, 2)),
            _num("at", row.at_m, _fixed(row.at_m, 2)),
            _num("filled_m", row.filled_m, _fixed(row.filled_m, 2)),
        ]
        bumps.append(Row(f"bump {i + 1}", cells))
    stretches = []
    for i, row in enumerate(track.localized.itertuples(index=False)):
        peak = row.peak_iri_m_per_km
        cells = [
            _num("start", row.start_m, _fixed(row.start_m, 2)),
            _num("end", row.end_m, _fixed(row.end_m, 2)),
            _num("length", row.length_m, _fixed(row.length_m, 2)),
            _num("peak_iri", peak, _fixed(peak, 2)),
            _num("peak_iri_in_per_mi", _in_per_mi(peak), _fixed(_in_per_mi(peak), 0)),
            _num("peak_at", row.peak_at_m, _fixed(row.peak_at_m, 2)),
            _num("filled_m", row.filled_m, _fixed(row.filled_m, 2)),
        ]
        stretches.append(Row(f"stretch {i + 1}", cells))
    continuous = rp.iri_continuous(track.profile, base_length=base)
    from_to = ["from [m]", "to [m]"]
    iri_headers = ["IRI [m/km]", "IRI [in/mi]", "FHWA condition"]
    section.update(
        computed=True,
        path=_track_text(analysis.track) or track.channel,
        overall=overall,
        segment_length=f"{settings['segment_length_m']:g}",
        segment_length_us=f"{settings['segment_length_m'] / 1609.344:g}",
        segments=_table(
            [*from_to, *iri_headers, "Ride Number [–]", "filled [%]"], segments, css="data narrow"
        ),
        pi_segments=_table(
            [*from_to, "PI [mm/km]", "PI [in/mi]", "scallops", "filled [m]"],
            pi_rows,
            css="data narrow",
        ),
        band=f"{settings['blanking_band_m'] * 1e3:g}",
        band_in=f"{settings['blanking_band_m'] / 0.0254:.2g}",
        bump_count=len(bumps),
        bumps=_table(
            ["start [m]", "end [m]", "length [m]", "height [mm]", "height [in]", "at [m]",
             "filled [m]"],
            bumps,
            css="data narrow",
        ),
        threshold=str(settings["threshold"]),
        threshold_m_per_km=f"{limit:.2f}",
        base_length=f"{base:g}",
        base_length_ft=f"{base / 0.3048:.0f}",
        stretch_count=len(stretches),
        stretches=_table(
            ["start [m]", "end [m]", "length [m]", "peak IRI [m/km]", "peak IRI [in/mi]",
             "peak at [m]", "filled [m]"],
            stretches,
            css="data narrow",
        ),
        figure=_continuous_figure(analysis, continuous, limit, track.localized),
    )
    return section


def _paths(analysis) -> dict:
    """The two wheel paths of the run: the IRI of each, MRI and HRI overall and per segment."""
    pair = analysis.pair
    section: dict[str, Any] = {"given": pair is not None}
    if pair is None:
        return section
    paths = []
    for name, value in pair["iri"].items():
        if value is None:
            cells = [_text("iri", "–"), _text("iri_in_per_mi", "–"), _text("iri_condition", "–")]
        else:
            cells = _iri_cells("iri", value)
        paths.append(Row(str(name), [_text("path", _track_text(name) or name), *cells]))
    overall = [
        Row(key, [_text("index", text), *_iri_cells("iri", pair[key])])
        for key, text in (
            ("mri", "MRI (mean of the two paths' IRI)"),
            ("hri", "HRI (IRI of the paths' average)"),
        )
    ]
    rows = []
    for interval, row in pair["segments"].iterrows():
        cells = _from_to(interval)
        cells += _iri_cells("mri", row["mri_m_per_km"]) + _iri_cells("hri", row["hri_m_per_km"])
        rows.append(Row(f"{interval.left:g}", cells))
    headers = ["IRI [m/km]", "IRI [in/mi]", "FHWA condition"]
    units = ["[m/km]", "[in/mi]", "FHWA condition"]
    section.update(
        left=_track_text(pair["left"]),
        right=_track_text(pair["right"]),
        shown=_track_text(analysis.track),
        paths=_table(["wheel path", *headers], paths, css="data narrow"),
        overall=_table(["index", *headers], overall, css="data narrow"),
        segments=_table(
            ["from [m]", "to [m]", *(f"MRI {u}" for u in units), *(f"HRI {u}" for u in units)],
            rows,
            css="data narrow",
        ),
        interval=f"{pair['segments'].index[0].length:g}" if len(pair["segments"]) else "–",
    )
    return section


# sweep column -> (header group, sub-header, format); one group spans its columns
_SWEEP_COLUMNS = {
    "body_disp_rms_m": ("body displacement [mm]", "RMS", _fmt_mm(2)),
    "body_disp_peak_m": ("body displacement [mm]", "peak", _fmt_mm(2)),
    "body_vel_rms_mps": ("body velocity [mm/s]", "RMS", _fmt_mm(1)),
    "body_vel_peak_mps": ("body velocity [mm/s]", "peak", _fmt_mm(1)),
    "body_acc_rms_mps2": ("body acceleration [m/s²]", "RMS", _fmt_plain(3)),
    "body_acc_peak_mps2": ("body acceleration [m/s²]", "peak", _fmt_plain(3)),
    "aw_mps2": ("body acceleration [m/s²]", "aw", _fmt_plain(3)),
    "vdv_mps1_75": ("VDV [m/s¹·⁷⁵]", "", _fmt_plain(3)),
    "front_susp_travel_m": ("suspension travel [mm]", "front", _fmt_mm(1)),
    "rear_susp_travel_m": ("suspension travel [mm]", "rear", _fmt_mm(1)),
    "front_dlc": ("dynamic load coefficient [–]", "front", _fmt_plain(3)),
    "rear_dlc": ("dynamic load coefficient [–]", "rear", _fmt_plain(3)),
    "comfort": ("ISO 2631-1 comfort", "", str),
    "verdict": ("verdict", "", str),
}


def _ride(analysis) -> dict:
    section: dict[str, Any] = {"asked": analysis.car is not None, "table": None, "paths": None}
    if analysis.sweep is None:
        return section
    table = _ride_table(analysis)
    two = "track" in table.index.names
    if two:  # a speed's two rows together, left then right
        names = table.attrs.get("tracks", {})
        section["paths"] = {"left": names.get("left"), "right": names.get("right")}
        table = table.swaplevel().sort_index(level=0, sort_remaining=False, kind="stable")
    columns = [c for c in _SWEEP_COLUMNS if c in table.columns]
    # header groups: consecutive columns of one group share its label (a group of one
    # column without a sub-header spans both header rows)
    groups: list[dict[str, Any]] = [{"label": "speed [km/h]", "subs": []}]
    if two:
        groups.append({"label": "wheel path", "subs": []})
    for column in columns:
        group, sub, _ = _SWEEP_COLUMNS[column]
        if sub and groups[-1]["label"] == group and groups[-1]["subs"]:
            groups[-1]["subs"].append(sub)
        else:
            groups.append({"label": group, "subs": [sub] if sub else []})
    rows = []
    for key, row in table.iterrows():
        speed, track = key if two else (key, None)
        cells = [_num("speed_kmh", speed, f"{speed:g}")]
        if two:
            cells.append(_text("track", track))
        for column in columns:
            value = row[column]
            if column == "comfort":
                cells.append(_text(column, value))
            elif column == "verdict":
                cells.append(_text(column, value, css=_verdict_css(value)))
            else:
                cells.append(_num(column, value, _SWEEP_COLUMNS[column][2](value)))
        rows.append(Row(f"{speed:g}" if track is None else f"{speed:g} {track}", cells))
    limits = analysis.thresholds
    section.update(
        table={"groups": groups, "rows": rows},
        metric=_metric_name(limits.metric),
        warning=f"{limits.warning:.3g}",
        intervention=f"{limits.intervention:.3g}",
        figure=_ride_figure(analysis),
    )
    return section


def _methods(analysis) -> dict:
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
            "segments": _count(spectrum.n_segments, "segment", "segments"),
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
            "metric": _metric_name(limits.metric),
            "warning": f"{limits.warning:.3g}",
            "intervention": f"{limits.intervention:.3g}",
            "source": limits.source,
            "car_caption": _car_caption(analysis.car),
            "car": [
                Row(
                    symbol,
                    [
                        _text("symbol", symbol),
                        _text("description", _CAR_PARAMETERS.get(symbol, ("", ""))[0]),
                        _num("value", value, f"{value:g}"),
                        _text("unit", _CAR_PARAMETERS.get(symbol, ("", ""))[1]),
                    ],
                )
                for symbol, value in analysis.car.to_dict().items()
            ],
        }
    return {
        "passes": len(analysis.passes),
        "max_shift": f"{analysis.settings['max_shift_m']:g}",
        "detrended": _detrend_text(analysis),
        "last_detrend": steps[-1] if steps else None,
        "psd": psd,
        "interval": f"{analysis.iri_segment_length:g}",
        "ride": ride,
        "smoothness": _smoothness_methods(analysis),
        "paths": analysis.pair is not None,
        "versions": _versions(),
    }


# units of the Ride Number's filter constants (per unit sprung mass)
_RN_UNITS = {"k1": " s⁻²", "k2": " s⁻²", "c": " s⁻¹", "mu": ""}


def _smoothness_methods(analysis) -> dict | None:
    """The parameters the smoothness ran with, and the constants no standard confirmed."""
    if analysis.smoothness is None:
        return None
    from roadprofile.smoothness.profilograph import FRAMES
    from roadprofile.smoothness.ridenumber import RN_CAR, RN_COEFFICIENT

    settings = analysis.smoothness.settings
    pi = _profilograph_defaults()
    base = settings["base_length_m"]
    wheels = FRAMES["california"]
    return {
        "segment_length": f"{settings['segment_length_m']:g}",
        "band": f"{settings['blanking_band_m'] * 1e3:g}",
        "band_in": f"{settings['blanking_band_m'] / 0.0254:.2g}",
        "scallop_height_in": f"{pi['min_scallop_height'] / 0.0254:.2g}",
        "scallop_width_ft": f"{pi['min_scallop_width'] / 0.3048:.2g}",
        "bump_height_in": f"{pi['bump_height'] / 0.0254:.2g}",
        "bump_length_ft": f"{pi['bump_length'] / 0.3048:.0f}",
        "wheels": len(wheels),
        "truck_spread": f"{wheels[5] - wheels[0]:.2g}",
        "rn_car": ", ".join(f"{k} {v:g}{_RN_UNITS[k]}" for k, v in RN_CAR.items()),
        "rn_coefficient": f"{RN_COEFFICIENT:g}",
        "base_length": f"{base:g}",
        "base_length_ft": f"{base / 0.3048:.0f}",
        "threshold": str(settings["threshold"]),
    }


def _car_caption(car) -> str:
    """Where the car's parameters come from: Table 1, or which of them were changed."""
    from vehicle.halfcar import HalfCar

    table1 = HalfCar().to_dict()
    changed = [k for k, v in car.to_dict().items() if table1.get(k) != v]
    if not changed:
        return "Table 1 of the source paper."
    return f"Table 1 of the source paper, except {', '.join(changed)} (as given)."


def _versions() -> str:
    import matplotlib
    import numpy
    import pandas
    import scipy

    import roadprofile

    return (
        f"roadprofile {roadprofile.__version__}, Python {platform.python_version()}, "
        f"NumPy {numpy.__version__}, SciPy {scipy.__version__}, pandas {pandas.__version__}, "
        f"matplotlib {matplotlib.__version__}."
    )


def _notes(analysis) -> dict[str, list[str]]:
    notes = {
        key: [
            text for section in _NOTES.get(key, (key,)) for text in analysis.notes.get(section, ())
        ]
        for key in SECTIONS
    }
    # a smoothness that failed is noted under the IRI: its note belongs to its own section
    failed = [text for text in notes["iri"] if text.startswith(_SMOOTHNESS_NOTE)]
    notes["iri"] = [text for text in notes["iri"] if text not in failed]
    notes["smoothness"] = failed
    return notes


def context(analysis) -> dict[str, Any]:
    """The values the templates show: text, table rows (`Row`, `Cell`) and figure URIs.

    Every figure is drawn here; the templates only place and escape what they are given.
    """
    import roadprofile

    return {
        "title": _title(analysis),
        "version": roadprofile.__version__,
        "sections": SECTIONS,
        "average": AVERAGE,
        "header": _header(analysis),
        "notes": _notes(analysis),
        "summary": _summary(analysis),
        "passes": _passes(analysis),
        "profile": _profile(analysis),
        "statistics": _statistics(analysis),
        "psd": _psd(analysis),
        "iri": _iri(analysis),
        "smoothness": _smoothness(analysis),
        "paths": _paths(analysis),
        "ride": _ride(analysis),
        "methods": _methods(analysis),
    }


def _chunks(analysis) -> Iterator[str]:
    return environment().get_template(TEMPLATE).generate(context(analysis))


# -- the page ------------------------------------------------------------------------------
def render(analysis) -> str:
    """The report of `analysis` as one self-contained HTML page (no external resource).

    Parameters
    ----------
    analysis : roadprofile.app.analysis.Analysis
        From `roadprofile.app.analysis.analyze`.

    Returns
    -------
    str
        The HTML text: figures are PNG images in ``data:`` URIs, the styles in one
        ``<style>`` element, links only to anchors of the page itself.
    """
    return "".join(_chunks(analysis))


def write(analysis, path: str | Path) -> Path:
    """Write the report of `analysis` to `path`, atomically.

    The page goes to a temporary file beside `path` that replaces it only once complete:
    on any error `path` is left as it was (absent or with its old content).

    Parameters
    ----------
    analysis : roadprofile.app.analysis.Analysis
        From `roadprofile.app.analysis.analyze`.
    path : str or Path
        The file to write (usually ``*.html``).

    Returns
    -------
    Path
        `path`.

    Raises
    ------
    ProfileError
        If the directory of `path` does not exist or `path` is a directory.
    """
    from roadprofile.io.atomic import atomic_write

    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise ProfileError(
            f"{path}: directory {directory} does not exist; cannot write the report"
        )
    if path.is_dir():
        raise ProfileError(f"{path}: a directory; expected a file name for the report")
    atomic_write(path, _chunks(analysis))
    return path
