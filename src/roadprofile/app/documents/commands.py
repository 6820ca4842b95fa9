"""The JSON of the other commands: synth, classify, iri, ride, certify and survey."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from roadprofile.app.documents.core import (
    condition_object,
    envelope,
    exclusions_list,
    fit_object,
    pair_object,
    ride_object,
    sweep_rows,
)
from roadprofile.app.units import interval_rows, quantity
from roadprofile.unitsystem import M_PER_MI

__all__ = [
    "certify_document",
    "classify_document",
    "iri_document",
    "ride_document",
    "survey_document",
    "synth_document",
]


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
        row = {
            "label": entry.label,
            "source": entry.source,
            "tracks": [_iri_track(t, units, result.rated) for t in entry.tracks],
            "pair": None
            if pair is None
            else pair_object(
                pair.left,
                pair.right,
                pair.mri,
                pair.hri,
                pair.segments,
                units,
                filled_fraction=pair.filled_fraction,
            ),
        }
        excluded = exclusions_list(entry.tracks[0].profile, units)
        if excluded:  # only with exclusions: the documents without are as they were
            row["exclusions"] = excluded
        rows.append(row)
    body = {"speed_kmh": result.speed_kmh, "units": units, "files": rows}
    return envelope("iri", body, notes=result.notes, warnings=result.warnings)


def certify_document(body: Mapping[str, Any], *, notes=()) -> dict:
    """``certify --json``: `roadprofile.certify`'s result (``Certification.to_dict``), or
    for runs of several tracks ``passed`` (every track's), ``units`` and ``tracks``, a
    result per track with its ``track`` name."""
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
    a row per wheel path, ``left`` then ``right``, with its channel, road and sweep; for
    the tracks of channels that are not a pair, a row per channel, ``track`` its name.
    """
    ride = ride_object(car, table)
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
            "sweep": sweep_rows(table.xs(name, level="track")),
        }
        for name, channel, profile in zip(names, channels, road, strict=True)
    ]
    body = {"tracks": tracks, **ride}
    return envelope("ride", body, notes=notes, warnings=warnings)


def survey_document(
    table,
    *,
    output: str,
    segment_length: float,
    class_window: float,
    units: str = "si",
    worst: int = 5,
    notes=(),
) -> dict:
    """``survey --json``: files ok and failed, km surveyed and excluded, the IRI over the
    included length, km per ISO 8608 class, the worst segments by IRI, a summary per file,
    and each failure (also a warning).

    Lengths are of road: each file counts once, by the segments of its first track (the
    left wheel path of a pair), and so does its km per class and its IRI
    (`roadprofile.survey.summary`). Segments that overlap an exclusion (``excluded``) count
    in ``length_km`` and ``excluded_length_km`` only: the IRI (length-weighted over the
    included segments), the km per class and the worst segments leave them out. In
    `units` ``"us"``: the segment and window in ft, the lengths of road in miles
    (``length_mi``), the worst segments' stations in ft and IRI in in/mi.
    """
    from roadprofile.survey.summary import first_tracks, included, per_file, weighted_iri

    failed = table[table["error"].notna()]
    road = first_tracks(table)
    kept = included(road)
    length = road["end_m"] - road["start_m"]
    kept_length = kept["end_m"] - kept["start_m"]
    classes = kept_length.groupby(kept["iso8608_class"].fillna("-")).sum().sort_index()
    columns = ["source", "track", "start_m", "end_m", "iri_m_per_km"]
    worst_rows = [  # source and track as they are; the stations and the IRI in `units`
        dict(quantity(k, v, units) if k in columns[2:] else (k, v) for k, v in row.items())
        for row in included(table[table["error"].isna()])
        .nlargest(worst, "iri_m_per_km")[columns]
        .to_dict(orient="records")
    ]
    road_key, per_m = ("length_km", 1e-3) if units == "si" else ("length_mi", 1.0 / M_PER_MI)
    # each source named is a file surveyed or a failure (a line naming a file named before
    # is a failure of its own, though its source is that file's)
    surveyed = table.loc[table["error"].isna(), "source"].nunique()
    pairs = zip(failed["source"], failed["error"], strict=True)
    failures = [{"source": s, "error": e} for s, e in pairs]
    excluded_length = float(length.sum() - kept_length.sum())
    files = [
        {
            "source": row["source"],
            "track": row["track"],
            road_key: row["length_m"] * per_m,
            f"excluded_{road_key}": row["excluded_m"] * per_m,
            **dict([quantity("iri_m_per_km", _number(row["iri_m_per_km"]), units)]),
        }
        for row in per_file(road).to_dict(orient="records")
    ]
    body = {
        "output": output,
        "units": units,
        **dict(
            [
                quantity("segment_length_m", float(segment_length), units),
                quantity("class_window_m", float(class_window), units),
            ]
        ),
        "n_files": surveyed + len(failures),
        "n_ok": surveyed,
        "n_failed": len(failures),
        "n_segments": int(len(road)),
        "n_excluded": int(len(road) - len(kept)),
        road_key: float(length.sum()) * per_m,
        f"excluded_{road_key}": excluded_length * per_m,
        **dict([quantity("iri_m_per_km", _number(weighted_iri(kept)), units)]),
        "classes": [
            {"road_class": None if name == "-" else name, road_key: float(metres) * per_m}
            for name, metres in classes.items()
        ],
        "worst": worst_rows,
        "files": files,
        "failed": failures,
    }
    warnings = [f"{f['source']}: {f['error']}" for f in failures]
    if excluded_length > 0:
        notes = [
            *notes,
            f"IRI, {road_key.removeprefix('length_')} per class and the worst segments are "
            f"over the included length: the {int(len(road) - len(kept))} segment(s) "
            "overlapping an exclusion are left out",
        ]
    return envelope("survey", body, notes=notes, warnings=warnings)


def _number(value: float) -> float | None:
    """A JSON number: None for NaN (no segment with an IRI)."""
    return None if value != value else float(value)
