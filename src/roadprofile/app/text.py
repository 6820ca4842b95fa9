"""The terminal views of the command line: readable tables of an analysis, a sweep, a fit.

Each function takes the computed result and returns the text to print; nothing here computes.
"""

from __future__ import annotations

from roadprofile.app import units
from roadprofile.app.analysis import REPEATABILITY_THRESHOLD, SURVEY_FIELDS, Analysis
from roadprofile.app.conditions import IRI_BANDS_SOURCE, iri_condition
from roadprofile.smoothness.exclusions import excluded
from roadprofile.smoothness.exclusions import note as exclusion_note

__all__ = [
    "analysis_text",
    "certify_text",
    "fit_line",
    "iri_comparison",
    "iri_lines",
    "pair_text",
    "smoothness_text",
    "survey_text",
    "sweep_text",
]

STDOUT = "-"  # an output written to standard output


def _number(value, scale: float = 1.0, digits: int = 3) -> str:
    if value is None:
        return "-"
    # rounded first, then + 0.0: a tiny negative prints as 0.000, not -0.000
    return f"{round(scale * float(value), digits) + 0.0:.{digits}f}"


def analysis_text(analysis: Analysis, source: str) -> str:
    """``analyze``: the survey fields, a row per profile, repeatability, history, notes."""
    import pandas as pd

    track = f" ({analysis.track})" if analysis.track else ""
    lines = [f"roadprofile analyze: {source}{track}"]
    given = {k: v for k, v in analysis.survey.items() if v}
    if given:
        lines.append("  " + "; ".join(f"{k}: {given[k]}" for k in SURVEY_FIELDS if k in given))
    rows = {}
    for label, profile in analysis.detrended.items():
        s, fit, iri = analysis.stats[label], analysis.fits[label], analysis.iris[label]
        rows[label] = {
            "length [m]": f"{profile.length:.2f}",
            "mean [mm]": _number(s.mean, 1000),
            "std [mm]": _number(s.std, 1000),
            "skew": _number(s.skewness),
            "kurt": _number(s.kurtosis),
            "p-v [mm]": _number(s.peak_to_valley, 1000, 2),
            "groups": str(int(s.n_groups)),
            "class": fit.road_class if fit is not None else "-",
            "Gd(n0) [1e-6 m3]": _number(fit.gd_n0 if fit is not None else None, 1e6, 2),
            "IRI [m/km]": _number(iri),
        }
    table = pd.DataFrame.from_dict(rows, orient="index")
    lines += ["", table.to_string()]
    lines.append("skew: skewness; kurt: excess kurtosis; p-v: peak to valley; groups: Sturges")
    if analysis.iri is not None:
        lines.append(
            f"IRI of {analysis.road_label}: {analysis.iri:.3f} m/km, "
            f"{iri_condition(analysis.iri)} ({IRI_BANDS_SOURCE})"
        )
    lines += _excluded_intervals(analysis.iri_segments)
    expected = analysis.expected_iri
    if expected is not None:
        lines.append(
            f"expected IRI of a Gaussian road of the fitted spectrum: {expected.fitted:.3f} "
            f"m/km; of class {expected.road_class}: {expected.of_class:.3f} m/km"
        )
    if analysis.repeatability is not None:
        lines += ["", "Repeatability of the passes (aligned by cross-correlation):"]
        lines.append(_repeatability_table(analysis).to_string(index=False))
        verdict = {True: "repeatable", False: "NOT repeatable", None: "not judged"}
        lines.append(
            f"{verdict[analysis.repeatable]}: AASHTO R 56 asks an IRI-filtered "
            f"cross-correlation of at least {REPEATABILITY_THRESHOLD:.2f} for every pair"
        )
    lines += ["", "History of the average:" if len(analysis.passes) > 1 else "History:"]
    lines += [f"  - {step}" for step in analysis.road.history]
    if analysis.warnings:
        lines += ["", "Warnings:", *(f"  - {text}" for text in analysis.warnings)]
    notes = analysis.all_notes()
    if notes:
        lines += ["", "Notes:", *(f"  - {text}" for text in notes)]
    return "\n".join(lines)


def _excluded_intervals(segments) -> list[str]:
    """The IRI intervals that overlap an exclusion, with its reason (none: no line)."""
    if segments is None:
        return []
    reasons = excluded(segments)
    hit = [f"{iv.left:g}-{iv.right:g} m ({r})" for iv, r in reasons.items() if r]
    return [f"IRI intervals overlapping an exclusion: {', '.join(hit)}"] if hit else []


def _repeatability_table(analysis: Analysis):
    import pandas as pd

    rep = analysis.repeatability
    pairs = pd.DataFrame(
        {
            "pair": rep["name_i"] + " / " + rep["name_j"],
            "shift [m]": rep["shift_m"].round(3),
            "overlap [m]": rep["overlap_m"].round(1),
            "correlation": rep["correlation"].round(4),
            "rms diff [mm]": (1000 * rep["rms_difference_m"]).round(3),
        }
    )
    if "iri_correlation" in rep:
        pairs["IRI-filtered xcorr"] = rep["iri_correlation"].round(4)
    return pairs


def fit_line(track) -> str:
    """``classify``: one line per track (a `roadprofile.app.roughness.TrackFit`), with the
    measured IRI beside the expected ones."""
    fit = track.fit
    line = (
        f"{track.label}: class {fit.road_class}, Gd(n0) = {fit.gd_n0:.3g} m^3 "
        f"(95 % CI {fit.gd_n0_ci[0]:.3g} to {fit.gd_n0_ci[1]:.3g}), "
        f"w = {fit.w:.2f}, band {fit.band[0]:.3g}-{fit.band[1]:.3g} cycles/m"
    )
    return line + "; " + iri_comparison(track.iri_m_per_km, fit.road_class, track.expected)


def iri_comparison(measured, road_class: str, expected) -> str:
    """The measured IRI and the expected IRI (`roadprofile.app.analysis.ExpectedIri`) of
    the fitted spectrum and of its class."""
    text = f"IRI {_number(measured, digits=2)} m/km"
    if expected is not None and expected.fitted is not None:
        text += (
            f", expected {_number(expected.fitted, digits=2)} of the fitted "
            f"spectrum, {_number(expected.of_class, digits=2)} of class "
            f"{road_class} (mean IRI of Gaussian roads)"
        )
    return text


def _unit_of(row: dict, stem: str) -> tuple[str, str]:
    """(key, unit text) of a quantity in a row, whichever unit system it is in."""
    for suffix, unit in (("_m_per_km", "m/km"), ("_in_per_mi", "in/mi")):
        if f"{stem}{suffix}" in row:
            return f"{stem}{suffix}", unit
    raise KeyError(stem)


def iri_lines(entry, system: str = "si", *, rated: bool = True) -> list[str]:
    """``iri``: each track's IRI with its rating and intervals, then MRI and HRI of a pair
    (of a `roadprofile.app.roughness.FileRoughness`), in the unit `system`."""
    import math

    lines = []
    for track in entry.tracks:
        key, value = units.quantity("iri_m_per_km", track.iri_m_per_km, system)
        iri = track.iri_m_per_km
        rating = iri_condition(iri) if rated and math.isfinite(iri) else "-"
        name = entry.label if len(entry.tracks) == 1 else f"{entry.label} {track.channel}"
        filled = _filled(track.filled_fraction)
        lines.append(f"{name}: IRI {value:.3f} {units.unit_text(key)} ({rating}){filled}")
        excluded = exclusion_note(track.profile, units=system)
        if excluded:
            lines.append(f"  {excluded}")
        if track.segments is not None:
            lines += _interval_lines(units.interval_rows(track.segments, system), [key])
    pair = entry.pair
    if pair:
        mri, mri_value = units.quantity("mri_m_per_km", pair.mri, system)
        hri, hri_value = units.quantity("hri_m_per_km", pair.hri, system)
        unit = units.unit_text(mri)
        lines.append(
            f"{entry.label} {pair.left}/{pair.right}: MRI {mri_value:.3f} {unit}, "
            f"HRI {hri_value:.3f} {unit}{_filled(pair.filled_fraction)}"
        )
        if pair.segments is not None:
            lines += _interval_lines(units.interval_rows(pair.segments, system), [mri, hri])
    return lines


def _filled(share: float | None) -> str:
    share = share or 0.0
    return f", {100 * share:.2g} % filled" if share else ""


def _interval_lines(segments: list[dict], keys: list[str]) -> list[str]:
    lines = []
    for seg in segments:
        start = next(k for k in seg if k.startswith("start_"))
        end = next(k for k in seg if k.startswith("end_"))
        unit = start.split("_", 1)[1]
        values = "  ".join("-" if seg[k] is None else f"{seg[k]:8.3f}" for k in keys)
        filled = seg.get("filled_fraction")
        note = f"  ({100 * filled:.2g} % filled)" if filled else ""
        if seg.get("excluded"):
            note += f"  excluded: {seg['excluded']}"
        lines.append(f"  {seg[start]:10.2f} - {seg[end]:10.2f} {unit}  {values}{note}")
    return lines


def _sweep_columns(table):
    """The shown columns of a one-track sweep, a row per speed."""
    import pandas as pd

    shown = pd.DataFrame(
        {
            "disp rms [mm]": (1000 * table["body_disp_rms_m"]).round(2),
            "vel rms [mm/s]": (1000 * table["body_vel_rms_mps"]).round(1),
            "acc rms [m/s2]": table["body_acc_rms_mps2"].round(3),
            "acc peak [m/s2]": table["body_acc_peak_mps2"].round(3),
            "travel F/R [mm]": [
                f"{1000 * f:.1f}/{1000 * r:.1f}"
                for f, r in zip(
                    table["front_susp_travel_m"], table["rear_susp_travel_m"], strict=True
                )
            ],
            "DLC F/R": [
                f"{f:.3f}/{r:.3f}"
                for f, r in zip(table["front_dlc"], table["rear_dlc"], strict=True)
            ],
            "aw [m/s2]": table["aw_mps2"].round(3),
            "ISO 2631-1 comfort": table["comfort"],
            "verdict": table["verdict"],
        },
        index=table.index,
    )
    shown.index = pd.Index([f"{v:g} km/h" for v in table.index], name="speed")
    return shown


# the columns of `_sweep_columns` a two-track view shows, numbers and words apart
_TWO_TRACK_NUMBERS = (
    "disp rms [mm]",
    "acc rms [m/s2]",
    "acc peak [m/s2]",
    "aw [m/s2]",
    "travel F/R [mm]",
    "DLC F/R",
)
_TWO_TRACK_WORDS = ("ISO 2631-1 comfort", "verdict")


# decimals of the numeric columns of `_sweep_columns` (the rest are text)
_DECIMALS = {
    "disp rms [mm]": 2,
    "vel rms [mm/s]": 1,
    "acc rms [m/s2]": 3,
    "acc peak [m/s2]": 3,
    "aw [m/s2]": 3,
}


def _side_by_side(frames: dict, quantities, decimals=_DECIMALS) -> str:
    """A column per quantity and frame, the frames of a quantity side by side under its
    name; `frames` is {track: DataFrame} of one index and the same columns."""
    first = next(iter(frames.values()))
    index = [str(value) for value in first.index]
    pad = max(map(len, [*index, first.index.name or ""]))
    top, sub, body = [" " * pad], [" " * pad], [[label.ljust(pad)] for label in index]
    for quantity in quantities:
        digits = decimals.get(quantity)
        cells = {
            name: [str(v) if digits is None else f"{v:.{digits}f}" for v in frame[quantity]]
            for name, frame in frames.items()
        }
        widths = [max(len(name), *map(len, column)) for name, column in cells.items()]
        for k in range(max(len(quantity) - sum(widths) - len(widths) + 1, 0)):
            widths[k % len(widths)] += 1  # wide enough for the quantity's name
        top.append(quantity.center(sum(widths) + len(widths) - 1))
        sub.append(" ".join(n.rjust(w) for n, w in zip(cells, widths, strict=True)))
        for row, line in enumerate(body):
            line.append(
                " ".join(c[row].rjust(w) for c, w in zip(cells.values(), widths, strict=True))
            )
    lines = ["  ".join(top).rstrip(), "  ".join(sub), first.index.name or ""]
    return "\n".join(lines + ["  ".join(line) for line in body])


def _additional_columns(table):
    """The ISO 2631-1 method of each speed and, for the additional evaluation of clause 6.3,
    its MTVV, VDV and ratios (`roadprofile.app.comfort.ADDITIONAL_COLUMNS`)."""
    import pandas as pd

    from roadprofile.app.comfort import ADDITIONAL_COLUMNS, evaluations

    columns = {"method": [e.name for e in evaluations(table)]}
    for column, (label, digits) in ADDITIONAL_COLUMNS.items():
        columns[label] = [f"{value:.{digits}f}" for value in table[column]]
    shown = pd.DataFrame(columns, index=table.index)
    shown.index = pd.Index([f"{v:g} km/h" for v in table.index], name="speed")
    return shown


def _comfort_lines(table, tracks) -> list[str]:
    """The method statement under a sweep; where the basic r.m.s. does not suffice, the
    table of MTVV, VDV and the ratios of ISO 2631-1 6.3 after it."""
    from roadprofile.app import comfort

    lines = ["", *comfort.statement(table)]
    if comfort.basic_sufficient(table):
        return lines
    if tracks is None:
        shown = _additional_columns(table).to_string()
    else:
        per_track = {name: _additional_columns(table.xs(name, level="track")) for name in tracks}
        shown = _side_by_side(per_track, list(per_track[tracks[0]].columns), {})
    return [*lines, "", shown]


def sweep_text(table, road, *, channels=None, paired=True) -> str:
    """``ride``: a row per speed, the ISO 2631-1 method of the comfort labels (with MTVV,
    VDV and their ratios where the basic r.m.s. is not sufficient), the verdict's limits.

    For a two-track road (`road` the (left, right) pair, `channels` their channel names)
    each quantity has a left and a right column, side by side; for tracks that are not a
    pair (`paired` False: `road` a Profile per channel of `channels`, `table` indexed by
    channel name and speed) a table per track, named ``label channel`` as `iri` names it.
    """
    limits = table.attrs.get("thresholds", {})
    tracks = None
    comfort = None
    if channels is None:
        heading = f"roadprofile ride: {road.name or 'road'}, {road.length:.1f} m, half-car"
        shown = _sweep_columns(table).to_string()
    elif not paired:
        blocks = []
        for name, track in zip(channels, road, strict=True):
            alone = table.xs(name, level="track")
            blocks.append(
                f"roadprofile ride: {track.name or 'road'} {name}, {track.length:.1f} m, "
                f"half-car\n\n{_sweep_columns(alone).to_string()}\n"
                + "\n".join(_comfort_lines(alone, None))
            )
        heading, shown = "\n\n".join(blocks).split("\n\n", 1)
        comfort = []
    else:
        left, _ = road
        heading = (
            f"roadprofile ride: {left.name or 'road'}, {left.length:.1f} m, half-car on each "
            f"wheel path (left {channels[0]}, right {channels[1]})"
        )
        tracks = list(table.index.get_level_values("track").unique())
        per_track = {name: _sweep_columns(table.xs(name, level="track")) for name in tracks}
        # two tables of left and right columns side by side, narrow enough for a terminal:
        # the numbers, then the reaction and the verdict
        shown = "\n\n".join(
            _side_by_side(per_track, quantities)
            for quantities in (_TWO_TRACK_NUMBERS, _TWO_TRACK_WORDS)
        )
    return "\n".join(
        [
            heading,
            "",
            shown,
            *(_comfort_lines(table, tracks) if comfort is None else comfort),
            "",
            f"verdict on {limits.get('metric')}: warning from {limits.get('warning'):.3g}, "
            f"intervention from {limits.get('intervention'):.3g} ({limits.get('source')})",
        ]
    )


def certify_text(result, body: dict, *, track=None) -> str:
    """``certify``: the criteria with their thresholds and sources, the pairs, the verdict;
    of the `track` named (a channel of the runs' files), if given."""
    import pandas as pd

    criteria = result.criteria
    table = pd.DataFrame(
        {
            "criterion": criteria["criterion"],
            "value": criteria["value"].map(lambda v: f"{v:.4f}"),
            "required": criteria["comparison"] + " " + criteria["threshold"].map(str),
            "passed": criteria["passed"].map({True: "yes", False: "NO"}),
        }
    )
    pairs = pd.DataFrame(body["repeatability"])
    shown = pairs[["name_i", "name_j", "iri_correlation"]].rename(
        columns={"name_i": "run", "name_j": "with", "iri_correlation": "IRI-filtered xcorr"}
    )
    lines = [
        f"roadprofile certify: {'' if track is None else f'{track}: '}{body['n_runs']} runs, "
        f"pairs reduced by their {body['aggregate']}",
        "",
        table.to_string(index=False),
        "",
        "Repeatability of the pairs:",
        shown.round(4).to_string(index=False),
    ]
    iri = pd.DataFrame(body["iri"])
    iri_key = next(k for k in iri.columns if k.startswith("iri_"))
    lines += ["", "IRI of each run over the stretch all runs share:"]
    lines.append(iri[["name", iri_key]].round(3).to_string(index=False))
    if body.get("accuracy"):
        accuracy = pd.DataFrame(body["accuracy"])[["name", "iri_correlation"]]
        lines += ["", "Accuracy against the reference:", accuracy.round(4).to_string(index=False)]
    lines += ["", "Sources of the thresholds:"]
    lines += [f"  - {row.criterion}: {row.source}" for row in criteria.itertuples()]
    of = "" if track is None else f" of {track}"
    lines += ["", f"verdict{of}: {'PASSED' if result.passed else 'FAILED'}"]
    return "\n".join(lines)


#: Rows of a long list (bumps, stretches) shown on the terminal; --json has them all.
MAX_ROWS = 10


def _table(rows: list[dict]) -> str:
    import pandas as pd

    if not rows:
        return "  (none)"
    frame = pd.DataFrame(rows[:MAX_ROWS])
    text = frame.to_string(index=False, float_format=lambda v: f"{v:.3f}")
    if len(rows) > MAX_ROWS:
        text += f"\n  ... and {len(rows) - MAX_ROWS} more (--json lists them all)"
    return text


def smoothness_text(files: list[dict]) -> str:
    """``smoothness``: per file and track, the statistics and their tables."""
    lines = []
    for entry in files:
        settings = entry["settings"]
        lines.append(f"roadprofile smoothness: {entry['label']} ({entry['source']})")
        shown = (
            f"{k}: {v:.4g}" if isinstance(v, float) else f"{k}: {v}" for k, v in settings.items()
        )
        lines.append("  " + ", ".join(shown))
        for track in entry["tracks"]:
            iri_key, unit = _unit_of(track, "iri")
            pi_key = next(k for k in track if k.startswith("pi_"))
            pi_unit = pi_key.split("_", 1)[1].replace("_per_", "/")
            lines += [
                "",
                f"{track['channel']}: IRI {track[iri_key]:.3f} {unit}, RN "
                f"{track['ride_number']:.2f}, PI {track[pi_key]:.1f} {pi_unit}"
                + _filled(track.get("filled_fraction")),
                "Per segment:",
                _table(track["segments"]),
                "Profilograph index per segment:",
                _table(track["profile_index_segments"]),
                "Must-grind bumps:",
                _table(track["must_grind"]),
                f"Localized roughness (continuous IRI above {settings['threshold']}):",
                _table(track["localized_roughness"]),
            ]
        pair = entry.get("pair")
        if pair:
            mri, unit = _unit_of(pair, "mri")
            hri, _ = _unit_of(pair, "hri")
            lines += [
                "",
                f"{pair['left']}/{pair['right']}: MRI {pair[mri]:.3f} {unit}, HRI "
                f"{pair[hri]:.3f} {unit}, RN {pair['ride_number']:.2f}"
                + _filled(pair.get("filled_fraction")),
                _table(pair["segments"]),
            ]
        lines.append("")
    return "\n".join(lines).rstrip()


def pair_text(pair: dict) -> str:
    """Two wheel paths: MRI and HRI (ASTM E1926) overall and per interval."""
    import pandas as pd

    segments = pair["segments"]
    table = pd.DataFrame(
        {
            "from [m]": segments.index.left,
            "to [m]": segments.index.right,
            "MRI [m/km]": segments["mri_m_per_km"].to_numpy(),
            "HRI [m/km]": segments["hri_m_per_km"].to_numpy(),
        }
    )
    if "excluded" in segments:  # marked (`roadprofile.exclusions.mark`): as the tables are
        table["excluded"] = excluded(segments).to_numpy()
    iris = ", ".join(f"{name} {value:.3f}" for name, value in pair["iri"].items() if value)
    return "\n".join(
        [
            f"Wheel paths {pair['left']} / {pair['right']}: IRI {iris} m/km; MRI "
            f"{pair['mri']:.3f} m/km, HRI {pair['hri']:.3f} m/km",
            table.round(3).to_string(index=False),
        ]
    )


def survey_text(document: dict) -> str:
    """``survey``: files ok and failed, km (or mi) per class, the worst segments, the
    failures, in the document's units."""
    si = document.get("units", "si") == "si"
    road, at, iri = ("km", "m", "m_per_km") if si else ("mi", "ft", "in_per_mi")
    lines = [
        f"{document['n_files']} files: {document['n_ok']} ok, {document['n_failed']} failed; "
        f"{document[f'length_{road}']:.3f} {road} in {document['n_segments']} segments of "
        f"{document[f'segment_length_{at}']:g} {at}",
    ]
    iri_value = document.get(f"iri_{iri}")
    excluded_length = document.get(f"excluded_length_{road}") or 0.0
    if iri_value is not None:
        over = (
            f" over the included {document[f'length_{road}'] - excluded_length:.3f} {road} "
            f"({excluded_length:.3f} {road} in {document['n_excluded']} segments overlapping "
            "an exclusion left out)"
            if excluded_length > 0
            else ""
        )
        lines.append(
            f"IRI {iri_value:.3f} {units.unit_text('iri_' + iri)} (length-weighted, of the "
            f"first track){over}"
        )
    lines += [
        f"{road} per ISO 8608 class (of the first track; windows of "
        f"{document[f'class_window_{at}']:g} {at}): "
        + (", ".join(
            f"{c['road_class'] or '-'} {c[f'length_{road}']:.3f}" for c in document["classes"]
        ) or "none"),
    ]
    if document["worst"]:
        lines.append("worst segments by IRI:")
        lines += [
            f"  {w[f'iri_{iri}']:7.2f} {units.unit_text('iri_' + iri)}  {w['source']} "
            f"{w['track'] or ''} {w[f'start_{at}']:g}-{w[f'end_{at}']:g} {at}"
            for w in document["worst"]
        ]
    lines += [f"failed: {f['source']}: {f['error']}" for f in document["failed"]]
    if document["output"] != STDOUT:
        lines.append(f"Table written to {document['output']}")
    return "\n".join(lines)
