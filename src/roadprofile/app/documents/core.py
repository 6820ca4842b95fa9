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

from roadprofile.app.analysis import printable
from roadprofile.app.conditions import IRI_BANDS_SOURCE, iri_condition
from roadprofile.app.units import interval_rows, quantity

#: Version of the documents' schema: the major part changes when a key is removed or
#: changes meaning, the minor part when keys are added.
SCHEMA_VERSION = "1.4"
#: Unit suffixes of numeric keys (SI unless named otherwise).
UNIT_SUFFIXES = (
    "_m",
    "_m2",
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
    "_mi",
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
        "n_cuts",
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
        "mtvv_ratio",
        "vdv_ratio",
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
        "n_excluded",
        "count",
        "share",
        "score",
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
    interval resting on filled dropouts of the `profile` they are of and, when it has
    exclusions, the reasons of those each interval overlaps (``excluded``)."""
    if series is None:
        return []
    import pandas as pd

    from roadprofile.gaps import filled_fraction
    from roadprofile.smoothness.exclusions import mark

    frame = pd.DataFrame(
        {"iri_m_per_km": series, "filled_fraction": filled_fraction(profile, series.index)},
        index=series.index,
    )
    return interval_rows(mark(frame, profile), "si")


def exclusions_list(profile, system: str = "si") -> list[dict]:
    """The exclusions of `profile` (`roadprofile.exclude`) as rows: ``start_m``, ``end_m``
    (``_ft`` in US units) and ``reason``; [] without any."""
    from roadprofile.smoothness.exclusions import of

    return [
        dict(
            [quantity("start_m", start, system), quantity("end_m", end, system)],
            reason=reason,
        )
        for start, end, reason in of(profile)
    ]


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



def ride_object(car, table) -> dict | None:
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
        "sweep": sweep_rows(table),
    }


def sweep_rows(table) -> list[dict]:
    """A row per speed (and track) of a sweep, each with its ISO 2631-1 method: the
    ``comfort_method`` of the sweep, ``comfort_method_reason`` (each check against its
    limit) and ``comfort_report`` (the keys of the values the method reports)."""
    from roadprofile.app.comfort import evaluations

    rows = []
    for record, evaluation in zip(
        table.reset_index().to_dict(orient="records"), evaluations(table), strict=True
    ):
        row = {}
        for key, value in record.items():
            row[key.replace("_threshold", "_value")] = value
            if key == "comfort_method":
                row["comfort_method_reason"] = evaluation.reason
                row["comfort_report"] = list(evaluation.report)
        rows.append(row)
    return rows
