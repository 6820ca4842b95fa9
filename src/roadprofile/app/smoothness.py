"""Smoothness of a survey file: the ride statistics a specification judges, per track and pair.

`smoothness` computes, for each track of a file, the IRI and Ride Number per segment, the
California profilograph index with its must-grind bumps, the localized roughness of the
continuous IRI, and, for two wheel paths, MRI and HRI; `to_rows` gives them as JSON-ready rows
in SI or US customary units. The command line's ``smoothness`` prints views of it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import TYPE_CHECKING, TypedDict

from roadprofile.app.pairs import TwoTrack
from roadprofile.profile import Profile
from roadprofile.smoothness import one_run_per_road
from roadprofile.unitsystem import SEGMENT_LENGTH_M

if TYPE_CHECKING:
    import pandas as pd

    from roadprofile.smoothness.profilograph import ProfileIndex

__all__ = [
    "DEFAULT_BASE_LENGTH_M",
    "DEFAULT_SEGMENT_M",
    "DEFAULT_THRESHOLD",
    "Smoothness",
    "SmoothnessSettings",
    "TrackSmoothness",
    "smoothness",
]

#: Reporting segment [m]: the SI one of every command (`roadprofile.unitsystem.SEGMENT_LENGTH_M`:
#: 100 m; 0.1 mile in US customary units).
DEFAULT_SEGMENT_M = SEGMENT_LENGTH_M["si"]
#: Localized-roughness threshold of the 25 ft continuous IRI. Specifications set their own
#: (FHWA FLH 401.16, Iowa DOT 2317); no public one fixing 160 in/mi could be verified: it is
#: a default to start from, not a standard's number: pass yours.
DEFAULT_THRESHOLD = "160 in/mi"
#: Base length [m] of the continuous IRI whose localized roughness is reported: 25 ft.
DEFAULT_BASE_LENGTH_M = 7.62


@dataclasses.dataclass(frozen=True, eq=False)
class TrackSmoothness:
    """The ride statistics of one wheel path.

    Attributes
    ----------
    channel : str
        The file's name of the track.
    profile : Profile
        The track as read.
    iri : float
        IRI over the whole track [m/km] (ASTM E1926).
    ride_number : float
        Ride Number over the whole track (ASTM E1489, 0-5).
    segments : pandas.DataFrame
        Per segment (IntervalIndex ``distance_m``): ``iri_m_per_km``, ``ride_number``,
        ``filled_fraction``.
    profile_index : roadprofile.smoothness.profilograph.ProfileIndex
        The California profilograph: PI per segment, scallops and must-grind bumps.
    localized : pandas.DataFrame
        The stretches where the continuous IRI exceeds the threshold.
    """

    channel: str
    profile: Profile
    iri: float
    ride_number: float
    segments: pd.DataFrame
    profile_index: ProfileIndex
    localized: pd.DataFrame


class SmoothnessSettings(TypedDict):
    """What a smoothness ran with: lengths [m] and the threshold as given (with its unit)."""

    segment_length_m: float
    base_length_m: float
    threshold: str | list
    blanking_band_m: float


@dataclasses.dataclass(frozen=True, eq=False)
class Smoothness:
    """The smoothness of one file: its tracks and, for two wheel paths, the pair.

    Attributes
    ----------
    tracks : dict of str to TrackSmoothness
    pair : TwoTrack or None
        For two wheel paths: ``mri``, ``hri`` [m/km], ``ride_number`` (of the two paths,
        ASTM E1489), ``filled_fraction`` and ``segments`` (``mri_m_per_km``,
        ``hri_m_per_km``, ``ride_number``, ``filled_fraction`` per segment).
    settings : SmoothnessSettings
        ``segment_length_m``, ``base_length_m``, ``threshold`` (as given), ``blanking_band_m``.
    """

    tracks: Mapping[str, TrackSmoothness]
    pair: TwoTrack | None
    settings: SmoothnessSettings


@one_run_per_road
def smoothness(
    tracks: Mapping[str, Profile],
    *,
    pair: tuple[str, str] | None = None,
    segment_length: float = DEFAULT_SEGMENT_M,
    base_length: float = DEFAULT_BASE_LENGTH_M,
    threshold: str | tuple[float, str] = DEFAULT_THRESHOLD,
    blanking_band: float | None = None,
) -> Smoothness:
    """The ride statistics of each track of a file, and of its two wheel paths.

    Parameters
    ----------
    tracks : mapping of str to Profile
        The file's tracks by channel name (`roadprofile.read_channels`).
    pair : (str, str), optional
        The channels of the left and right wheel paths, for MRI, HRI and the pair's RN.
    segment_length : float, default 100
        Reporting segment [m]; ``roadprofile smoothness --units us``: 0.1 mile (160.9344 m),
        `roadprofile.unitsystem.SEGMENT_LENGTH_M`.
    base_length : float, default 7.62 (25 ft)
        Base length of the continuous IRI [m].
    threshold : str or (float, str), default "160 in/mi"
        Localized-roughness threshold, with its unit.
    blanking_band : float, optional
        Profilograph blanking band [m]; default `roadprofile.profile_index`'s.

    References
    ----------
    ASTM E1926 (IRI, MRI, HRI); ASTM E1489 (Ride Number); ASTM E2955 and California Test
    526 (profilograph); FHWA's localized roughness from the 25 ft continuous IRI.
    """
    import pandas as pd

    import roadprofile as rp
    from roadprofile.gaps import filled_fraction, merged
    from roadprofile.smoothness.iri import hri_summary, mri_summary

    if blanking_band is None:
        blanking_band = _default("blanking_band")
    band = {"blanking_band": blanking_band}
    found = {}
    for channel, profile in tracks.items():
        # a track shorter than a segment is one (short) segment, as the last one may be
        per = {"segment_length": min(float(segment_length), profile.length)}
        iri = rp.iri(profile, **per)
        segments = pd.DataFrame(
            {
                "iri_m_per_km": iri,
                "ride_number": rp.ride_number(profile, **per).reindex(iri.index),
                "filled_fraction": filled_fraction(profile, iri.index),
            }
        )
        segments = rp.exclusions.mark(segments, profile)
        found[channel] = TrackSmoothness(
            channel=channel,
            profile=profile,
            iri=float(rp.iri(profile)),
            ride_number=float(rp.ride_number(profile)),
            segments=segments,
            profile_index=rp.profile_index(profile, **per, **band),
            localized=rp.localized_roughness(
                profile, base_length=base_length, threshold=threshold
            ),
        )
    pair_result = None
    if pair is not None:
        left, right = tracks[pair[0]], tracks[pair[1]]
        per = {"segment_length": min(float(segment_length), left.length, right.length)}
        mri_both, hri_both = mri_summary(left, right, **per), hri_summary(left, right, **per)
        mri = mri_both.segments
        pair_rn = rp.ride_number(left, right=right, **per)
        pair_result = TwoTrack(
            left=pair[0],
            right=pair[1],
            mri=float(mri_both.overall),
            hri=float(hri_both.overall),
            ride_number=float(rp.ride_number(left, right=right)),
            filled_fraction=_pair_filled(merged(left, right), left),
            segments=rp.exclusions.mark(
                pd.DataFrame(
                    {
                        "mri_m_per_km": mri,
                        "hri_m_per_km": hri_both.segments.reindex(mri.index),
                        "ride_number": pair_rn.reindex(mri.index),
                        "filled_fraction": filled_fraction(merged(left, right), mri.index),
                    }
                ),
                rp.exclusions.shared(left, right)[0],
            ),
        )
    settings = {
        "segment_length_m": float(segment_length),
        "base_length_m": float(base_length),
        "threshold": threshold if isinstance(threshold, str) else list(threshold),
        "blanking_band_m": float(blanking_band),
    }
    return Smoothness(tracks=found, pair=pair_result, settings=settings)


def _pair_filled(either: Profile, left: Profile) -> float:
    from roadprofile.gaps import filled_length

    return filled_length(either, left.start, left.end) / left.length


def _default(parameter: str):
    """The default of a `roadprofile.profile_index` parameter (one source of the number)."""
    import inspect

    from roadprofile.smoothness.profilograph import profile_index

    return inspect.signature(profile_index).parameters[parameter].default


# -- JSON-ready rows ---------------------------------------------------------------------------
def _rows(frame, units: str, *, heights=()) -> list[dict]:
    """A table (IntervalIndex ``distance_m`` or plain) as rows in `units`."""
    from roadprofile.unitsystem import convert

    frame = convert(frame, units, heights=heights)
    rows = []
    index = frame.index
    for i, record in enumerate(frame.to_dict(orient="records")):
        row = {}
        if hasattr(index, "left"):
            unit = index.name.rsplit("_", 1)[1]
            row = {f"start_{unit}": float(index.left[i]), f"end_{unit}": float(index.right[i])}
        row.update(record)
        rows.append(row)
    return rows


def to_document_body(result: Smoothness, units: str = "si") -> dict:
    """The body of ``smoothness --json`` for one file: tracks, pair, settings in `units`."""
    from roadprofile.app.documents import exclusions_list, pair_object
    from roadprofile.app.units import quantity as _value
    from roadprofile.gaps import total_fraction

    tracks = []
    for track in result.tracks.values():
        pi = track.profile_index
        tracks.append(
            {
                "channel": track.channel,
                **dict([_value("iri_m_per_km", track.iri, units)]),
                "filled_fraction": total_fraction(track.profile),
                "ride_number": track.ride_number,
                **dict([_value("pi_mm_per_km", pi.pi, units)]),
                "segments": _rows(track.segments, units),
                "profile_index_segments": _rows(pi.segments, units),
                "must_grind": _rows(pi.bumps, units, heights=["height_m"]),
                "localized_roughness": _rows(track.localized, units),
            }
        )
    pair = None
    if result.pair is not None:
        p = result.pair
        pair = pair_object(
            p["left"],
            p["right"],
            p["mri"],
            p["hri"],
            p["segments"],
            units,
            ride_number=p["ride_number"],
            filled_fraction=float(p["filled_fraction"]),
        )
    s = result.settings
    band = s["blanking_band_m"]
    settings = {
        **dict([_value("segment_length_m", s["segment_length_m"], units)]),
        **dict([_value("base_length_m", s["base_length_m"], units)]),
        "threshold": str(s["threshold"]),
    }
    band_key, band = _value("blanking_band_m", band, units, height=True)
    settings[band_key] = band
    body = {"tracks": tracks, "pair": pair, "settings": settings}
    excluded = exclusions_list(next(iter(result.tracks.values())).profile, units)
    if excluded:  # only with exclusions: the documents without are as they were
        body["exclusions"] = excluded
    return body
