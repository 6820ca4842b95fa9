"""The JSON of ``analyze`` and ``report``: every section of the analysis the report shows."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from roadprofile.app.analysis import AVERAGE, REPEATABILITY_THRESHOLD, Analysis
from roadprofile.app.documents.core import (
    condition_object,
    envelope,
    exclusions_list,
    fit_object,
    input_object,
    pair_object,
    ride_object,
    segments_list,
)

__all__ = ["analysis_document"]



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
    keep = ["mri_m_per_km", "hri_m_per_km", "excluded"]
    segments = pair["segments"][[k for k in keep if k in pair["segments"]]]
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
    body = {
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
        "psd": _psd_object(analysis),
        "smoothness": _smoothness_object(analysis),
        "ride": ride_object(analysis.car, analysis.sweep),
        "history": list(analysis.road.history),
    }
    excluded = exclusions_list(analysis.road)
    if excluded:  # only with exclusions: the documents without are as they were
        body["exclusions"] = excluded
    return body


def _psd_object(analysis: Analysis) -> dict | None:
    """The displacement PSD of the road the report draws, and its class's Gd(n0) limits."""
    spectrum = analysis.spectrum
    if spectrum is None:
        return None
    limits = analysis.class_limits
    return {
        "method": spectrum.meta.get("method"),
        "window": spectrum.meta.get("window"),
        "segment_length_m": spectrum.segment_length,
        "n_segments": spectrum.n_segments,
        "dn_cycles_per_m": spectrum.dn,
        "class_limits_gd_n0_m3": None if limits is None else list(limits),
        "n_cycles_per_m": spectrum.n.tolist(),
        "gd_m3": spectrum.gd.tolist(),
    }


def _smoothness_object(analysis: Analysis) -> dict | None:
    """The road's smoothness as the report shows it (with ``report`` or ``--report``)."""
    from roadprofile.app.smoothness import to_document_body

    if analysis.smoothness is None:
        return None
    body = to_document_body(analysis.smoothness)
    details = analysis.smoothness_details
    if details is not None:
        trace = details.continuous_iri
        body["continuous_iri"] = {
            "threshold_m_per_km": details.threshold_m_per_km,
            "distance_m": trace.index.to_numpy().tolist(),
            "iri_m_per_km": trace.to_numpy().tolist(),
        }
        if "excluded" in trace.attrs:  # per window, the exclusions it overlaps
            body["continuous_iri"]["excluded"] = list(trace.attrs["excluded"])
    return body


def _option_keys(options: Mapping[str, Any]) -> dict:
    # the detrending keywords with their units in the key
    names = {"cutoff_wavelength": "cutoff_wavelength_m", "window": "window_m", "order": "order"}
    return {names.get(k, k): v for k, v in options.items()}
