"""The JSON documents of the command line: one schema for every subcommand.

Every document has ``schema_version``, ``command``, ``roadprofile_version``, ``notes`` and
``warnings``, then the body of its command. Every key of a quantity with a unit names the
unit (``length_m``, ``iri_m_per_km``, ``gd_n0_m3``); `DIMENSIONLESS` lists the rest. The
schema is ``roadprofile/app/schema/roadprofile.schema.json`` (JSON Schema 2020-12), and the
docs' command-line guide describes it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from typing import Any

from roadprofile.app.analysis import AVERAGE, REPEATABILITY_THRESHOLD, Analysis, printable
from roadprofile.app.conditions import IRI_BANDS_SOURCE, iri_condition
from roadprofile.app.units import interval_rows, quantity

__all__ = [
    "DIMENSIONLESS",
    "SCHEMA_VERSION",
    "UNIT_SUFFIXES",
    "analysis_document",
    "certify_document",
    "classify_document",
    "dumps",
    "envelope",
    "fit_object",
    "iri_document",
    "pair_object",
    "ride_document",
    "schema",
    "survey_document",
    "synth_document",
]

#: Version of the documents' schema: the major part changes when a key is removed or
#: changes meaning, the minor part when keys are added.
SCHEMA_VERSION = "1.1"
#: Unit suffixes of numeric keys (SI unless named otherwise).
UNIT_SUFFIXES = (
    "_m",
    "_m3",
    "_mps",
    "_mps2",
    "_mps1_75",
    "_rad",
    "_radps2",
    "_n",
    "_s",
    "_kmh",
    "_km",
    "_m_per_km",
    "_mm_per_km",
    "_in_per_mi",
    "_ft",
    "_in",
    "_mm",
    "_cycles_per_m",
    "_kg",
    "_kg_m2",
    "_n_per_m",
    "_n_s_per_m",
)
#: Numeric keys without a unit: counts, ratios and coefficients.
DIMENSIONLESS = frozenset(
    {
        "n_samples",
        "n_groups",
        "n_points",
        "skewness",
        "kurtosis",
        "correlation",
        "iri_correlation",
        "w",
        "w_ci_low",
        "w_ci_high",
        "seed",
        "front_dlc",
        "rear_dlc",
        "crest_factor",
        "warning_value",
        "intervention_value",
        "threshold",
        "index_i",
        "index_j",
        "run",
        "run_i",
        "run_j",
        "n_runs",
        "value",
        "order",
        "ride_number",
        "scallops",
        "filled_fraction",
        "n_files",
        "n_ok",
        "n_failed",
        "n_segments",
    }
)
# Table 1 symbol of the half-car -> unit suffix of its JSON key
_CAR_UNITS = {
    "m": "kg",
    "Iy": "kg_m2",
    "m1": "kg",
    "m2": "kg",
    "k1": "n_per_m",
    "k2": "n_per_m",
    "c1": "n_s_per_m",
    "c2": "n_s_per_m",
    "kt1": "n_per_m",
    "kt2": "n_per_m",
    "ct1": "n_s_per_m",
    "ct2": "n_s_per_m",
    "a1": "m",
    "a2": "m",
}


def schema() -> dict:
    """The JSON Schema (2020-12) every document validates against."""
    from importlib.resources import files

    text = files("roadprofile.app").joinpath("schema", "roadprofile.schema.json").read_text()
    return json.loads(text)


def dumps(document: Mapping[str, Any]) -> str:
    """The document as indented JSON; NaN and infinities become null (JSON has neither)."""
    return json.dumps(_clean(document), indent=2, allow_nan=False)


def _clean(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, str):
        return printable(value)
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, int):
        return value
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(number):
        return None
    if hasattr(value, "dtype") and getattr(value.dtype, "kind", "") in "iu":
        return int(value)
    return number


def envelope(
    command: str, body: Mapping[str, Any], *, notes: Iterable[str] = (), warnings=()
) -> dict:
    """A document: the keys every command has, then `body`."""
    from roadprofile import __version__

    return {
        "schema_version": SCHEMA_VERSION,
        "command": command,
        "roadprofile_version": __version__,
        "notes": list(dict.fromkeys(notes)),
        "warnings": list(dict.fromkeys(warnings)),
        **body,
    }


# -- parts shared by several commands -----------------------------------------------------------
def fit_object(fit, expected=None) -> dict | None:
    """An ISO 8608 fit (`roadprofile.iso8608.Iso8608Fit`) as JSON, or None.

    With `expected` (`roadprofile.app.analysis.ExpectedIri`), the mean IRI of Gaussian
    roads of the fitted spectrum and of its class beside it.
    """
    if fit is None:
        return None
    w_ci = fit.w_ci if fit.w_ci is not None else (None, None)
    out = {
        "road_class": fit.road_class,
        "gd_n0_m3": float(fit.gd_n0),
        "gd_n0_ci_low_m3": float(fit.gd_n0_ci[0]),
        "gd_n0_ci_high_m3": float(fit.gd_n0_ci[1]),
        "w": float(fit.w),
        "w_ci_low": w_ci[0],
        "w_ci_high": w_ci[1],
        "band_low_cycles_per_m": float(fit.band[0]),
        "band_high_cycles_per_m": float(fit.band[1]),
        "n_points": int(fit.n_points),
    }
    if expected is not None:
        out["expected_iri_m_per_km"] = expected.fitted
        out["class_expected_iri_m_per_km"] = expected.of_class
    return out


def condition_object(iri_m_per_km: float | None) -> dict | None:
    """The FHWA rating of an IRI with its source, or None."""
    if iri_m_per_km is None or not math.isfinite(iri_m_per_km):
        return None
    return {"rating": iri_condition(iri_m_per_km), "source": IRI_BANDS_SOURCE}


def segments_list(series, profile) -> list[dict]:
    """IRI per interval (a Series indexed by intervals) as rows, with the fraction of each
    interval resting on filled dropouts of the `profile` they are of."""
    if series is None:
        return []
    import pandas as pd

    from roadprofile.gaps import filled_fraction

    frame = pd.DataFrame(
        {"iri_m_per_km": series, "filled_fraction": filled_fraction(profile, series.index)},
        index=series.index,
    )
    return interval_rows(frame, "si")


def pair_object(left: str, right: str, mri, hri, segments, system: str = "si", **extra) -> dict:
    """MRI and HRI of two wheel paths (ASTM E1926) as JSON, the one form of every command.

    ``left``, ``right`` (channel names), MRI and HRI in `system`, then `extra` as given
    (``ride_number``, ``filled_fraction``), then ``segments``: a row per interval of the
    `segments` table (columns of SI names on an IntervalIndex), or [] without one.
    """
    body = {"left": left, "right": right}
    body.update([quantity("mri_m_per_km", mri, system), quantity("hri_m_per_km", hri, system)])
    body.update(extra)
    body["segments"] = interval_rows(segments, system) if segments is not None else []
    return body


def _iri_track(track, system: str, rated: bool) -> dict:
    """One track of ``iri --json``: its IRI, FHWA rating, filled share, per-interval values."""
    key, value = quantity("iri_m_per_km", track.iri_m_per_km, system)
    return {
        "channel": track.channel,
        key: value,
        "filled_fraction": track.filled_fraction,
        "iri_condition": condition_object(track.iri_m_per_km) if rated else None,
        "iri_segments": (
            interval_rows(track.segments, system) if track.segments is not None else []
        ),
    }


def input_object(label: str, source: str, profile) -> dict:
    """What was read for one input."""
    return {
        "label": label,
        "source": source,
        "n_samples": int(profile.n),
        "dx_m": float(profile.dx),
        "start_m": float(profile.start),
        "length_m": float(profile.length),
        "units_assumed": list(profile.meta.get("units_assumed") or ()),
    }


def _stats_object(stats, profile) -> dict:
    return {
        "n_samples": int(stats.n),
        "length_m": float(profile.length),
        "mean_m": float(stats.mean),
        "std_m": float(stats.std),
        "rms_m": float(stats.rms),
        "ra_m": float(stats.ra),
        "skewness": float(stats.skewness),
        "kurtosis": float(stats.kurtosis),
        "peak_to_valley_m": float(stats.peak_to_valley),
        "n_groups": int(stats.n_groups),
    }


# -- the documents ------------------------------------------------------------------------------
def analysis_document(
    analyses, *, command: str, source: str, report: str | None = None
) -> dict:
    """``analyze --json`` and ``report --json``: the whole analysis of each track.

    One track: its analysis is the body (``track`` null, or the channel picked). Several
    (the channels of two-track files): ``tracks``, a body per track, and ``pair``, the MRI
    and HRI of the two wheel paths.
    """
    analyses = [analyses] if isinstance(analyses, Analysis) else list(analyses)
    notes = [n for a in analyses for n in a.all_notes()]
    warnings = [w for a in analyses for w in a.warnings]
    pair = _pair_json(analyses[0].pair)
    if len(analyses) == 1:
        body = {"source": source, **_analysis_body(analyses[0]), "pair": pair, "report": report}
    else:
        tracks = [_analysis_body(a) for a in analyses]
        body = {"source": source, "tracks": tracks, "pair": pair, "report": report}
    return envelope(command, body, notes=notes, warnings=warnings)


def _pair_json(pair) -> dict | None:
    """The MRI and HRI of two wheel paths (`roadprofile.app.analysis.pair_of`) as JSON."""
    if pair is None:
        return None
    segments = pair["segments"][["mri_m_per_km", "hri_m_per_km"]]
    return pair_object(pair["left"], pair["right"], pair["mri"], pair["hri"], segments)


def _analysis_body(analysis: Analysis) -> dict:
    """Everything of one track's analysis, for JSON."""
    profiles = []
    for label, profile in analysis.detrended.items():
        iri = analysis.iris[label]
        profiles.append(
            {
                "label": label,
                "role": "average" if label == AVERAGE and len(analysis.passes) > 1 else "pass",
                **_stats_object(analysis.stats[label], profile),
                "iso8608": fit_object(analysis.fits[label], analysis.expected_iris.get(label)),
                "iri_m_per_km": iri,
            }
        )
    repeatability = None
    if analysis.repeatability is not None:
        names = {"name_i": "label_i", "name_j": "label_j", "pass_i": "index_i"}
        names["pass_j"] = "index_j"
        pairs = [
            {names.get(k, k): v for k, v in row.items()}
            for row in analysis.repeatability.to_dict(orient="records")
        ]
        repeatability = {
            "threshold": REPEATABILITY_THRESHOLD,
            "repeatable": analysis.repeatable,
            "pairs": pairs,
        }
    return {
        "track": analysis.track,
        "inputs": [
            input_object(label, src, p)
            for label, src, p in zip(
                analysis.labels, analysis.sources, analysis.passes, strict=True
            )
        ],
        "survey": dict(analysis.survey),
        "settings": {
            "detrend": analysis.settings["detrend"],
            "detrend_options": _option_keys(analysis.settings["detrend_options"]),
            "max_shift_m": analysis.settings["max_shift_m"],
            "iri_segment_length_m": analysis.iri_segment_length,
        },
        "profiles": profiles,
        "repeatability": repeatability,
        "road": {
            "label": analysis.road_label,
            "iso8608": fit_object(analysis.fit, analysis.expected_iri),
            "iri_m_per_km": analysis.iri,
            "iri_condition": condition_object(analysis.iri),
            "iri_segments": segments_list(analysis.iri_segments, analysis.road),
        },
        "ride": _ride_object(analysis.car, analysis.sweep),
        "history": list(analysis.road.history),
    }


def _option_keys(options: Mapping[str, Any]) -> dict:
    # the detrending keywords with their units in the key
    names = {"cutoff_wavelength": "cutoff_wavelength_m", "window": "window_m", "order": "order"}
    return {names.get(k, k): v for k, v in options.items()}


def classify_document(result) -> dict:
    """``classify --json`` of a `roadprofile.app.roughness.Classification`: a row per track
    (label, source, channel, iso8608, iri_m_per_km)."""
    rows = [
        {
            "label": track.label,
            "source": track.source,
            "channel": track.channel,
            "iso8608": fit_object(track.fit, track.expected),
            "iri_m_per_km": track.iri_m_per_km,
        }
        for track in result.tracks
    ]
    return envelope("classify", {"files": rows}, notes=result.notes, warnings=result.warnings)


def iri_document(result, *, units: str = "si") -> dict:
    """``iri --json`` of a `roadprofile.app.roughness.Roughness`: a row per file (source,
    label, each track's IRI, rating and segments, the pair's MRI and HRI)."""
    rows = []
    for entry in result.files:
        pair = entry.pair
        rows.append(
            {
                "label": entry.label,
                "source": entry.source,
                "tracks": [_iri_track(t, units, result.rated) for t in entry.tracks],
                "pair": None
                if pair is None
                else pair_object(
                    pair.left,
                    pair.right,
                    pair.mri_m_per_km,
                    pair.hri_m_per_km,
                    pair.segments,
                    units,
                    filled_fraction=pair.filled_fraction,
                ),
            }
        )
    body = {"speed_kmh": result.speed_kmh, "units": units, "files": rows}
    return envelope("iri", body, notes=result.notes, warnings=result.warnings)


def certify_document(body: Mapping[str, Any], *, notes=()) -> dict:
    """``certify --json``: `roadprofile.certify`'s result (``Certification.to_dict``)."""
    return envelope("certify", dict(body), notes=notes)


def synth_document(road, *, output: str, tracks=(), notes=()) -> dict:
    """``synth --json``: what was written and how it was made (`tracks`: both wheel tracks)."""
    meta = road.meta
    body = {
        "output": output,
        "profile": {
            "label": road.name,
            "n_samples": int(road.n),
            "dx_m": float(road.dx),
            "length_m": float(road.length),
            "std_m": float(road.elevation.std()),
        },
        "synthesis": {
            "road_class": meta.get("road_class"),
            "gd_n0_m3": meta.get("gd_n0"),
            "w": meta.get("w"),
            "seed": meta.get("seed"),
            "method": meta.get("method"),
            "distribution": meta.get("distribution", "gaussian"),
            "kurtosis": meta.get("kurtosis"),
        },
        "tracks": None
        if not tracks
        else {
            "track_width_m": float(meta["track_width"]),
            "coherence": str(meta["coherence"]),
            "profiles": [
                {
                    "track": str(track.meta["track"]),
                    "v_m": float(track.meta["v"]),
                    "label": track.name,
                    "std_m": float(track.elevation.std()),
                }
                for track in tracks
            ],
        },
        "events": [
            {
                "shape": event["shape"],
                "at_m": float(event["at"]),
                "height_m": float(event["height"]),
                "length_m": float(event["length"]),
            }
            for event in meta.get("events", ())
        ],
        "history": list(road.history),
    }
    return envelope("synth", body, notes=notes)


def _ride_object(car, table) -> dict | None:
    """The car (Table 1 symbols with units), the verdict's limits and the sweep rows."""
    if table is None:
        return None
    limits = dict(table.attrs.get("thresholds") or {})
    return {
        "car": {f"{k}_{_CAR_UNITS[k]}": float(v) for k, v in car.to_dict().items()},
        "thresholds": {
            "metric": limits.get("metric"),
            "warning_value": limits.get("warning"),
            "intervention_value": limits.get("intervention"),
            "source": limits.get("source"),
        },
        "sweep": _sweep_rows(table),
    }


def _road_object(road) -> dict:
    return {
        "label": road.name,
        "n_samples": int(road.n),
        "dx_m": float(road.dx),
        "length_m": float(road.length),
        "history": list(road.history),
    }


def ride_document(road, car, table, *, channels=None, notes=(), warnings=()) -> dict:
    """``ride --json``: the road, then the car, the verdict's limits and the sweep.

    For a two-track road (`road` the (left, right) pair of a `vehicle.sweep` table indexed
    by track, `channels` their channel names) ``tracks`` replaces ``road`` and ``sweep``:
    a row per wheel path, ``left`` then ``right``, with its channel, road and sweep.
    """
    ride = _ride_object(car, table)
    if channels is None:
        body = {"road": _road_object(road), **ride}
        return envelope("ride", body, notes=notes, warnings=warnings)
    del ride["sweep"]  # per track below
    names = list(table.index.get_level_values("track").unique())
    tracks = [
        {
            "track": name,
            "channel": channel,
            "road": _road_object(profile),
            "sweep": _sweep_rows(table.xs(name, level="track")),
        }
        for name, channel, profile in zip(names, channels, road, strict=True)
    ]
    body = {"tracks": tracks, **ride}
    return envelope("ride", body, notes=notes, warnings=warnings)


def _sweep_rows(table) -> list[dict]:
    rows = table.reset_index().to_dict(orient="records")
    for row in rows:
        for key in ("warning_threshold", "intervention_threshold"):
            if key in row:
                row[key.replace("_threshold", "_value")] = row.pop(key)
    return rows


def survey_document(
    table, *, output: str, segment_length: float, class_window: float, worst: int = 5, notes=()
) -> dict:
    """``survey --json``: files ok and failed, km surveyed, km per ISO 8608 class, the worst
    segments by IRI, and each failure (also a warning).

    Lengths are of road: each file counts once, by the segments of its first track (the
    left wheel path of a pair), and so does its km per class.
    """
    rows = table[table["error"].isna()]
    failed = table[table["error"].notna()]
    first = rows.groupby("source", sort=False)["track"].transform("first") == rows["track"]
    road = rows[first]
    length = road["end_m"] - road["start_m"]
    classes = length.groupby(road["iso8608_class"].fillna("-")).sum().sort_index()
    columns = ["source", "track", "start_m", "end_m", "iri_m_per_km"]
    worst_rows = rows.nlargest(worst, "iri_m_per_km")[columns].to_dict(orient="records")
    sources = list(dict.fromkeys(table["source"]))
    pairs = zip(failed["source"], failed["error"], strict=True)
    failures = [{"source": s, "error": e} for s, e in pairs]
    body = {
        "output": output,
        "segment_length_m": float(segment_length),
        "class_window_m": float(class_window),
        "n_files": len(sources),
        "n_ok": len(sources) - len(failures),
        "n_failed": len(failures),
        "n_segments": int(len(road)),
        "length_km": float(length.sum()) / 1000.0,
        "classes": [
            {"road_class": None if name == "-" else name, "length_km": float(km) / 1000.0}
            for name, km in classes.items()
        ],
        "worst": worst_rows,
        "failed": failures,
    }
    warnings = [f"{f['source']}: {f['error']}" for f in failures]
    return envelope("survey", body, notes=notes, warnings=warnings)
