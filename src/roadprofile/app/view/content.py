"""What the viewer of profile files shows, computed once by the library and packed for the page.

`profile_content` takes the tracks of one or more files (``[(label, source, {channel:
Profile})]``, as `roadprofile.app.cli.inputs.read_tracks` gives them) and returns the page's
data: the elevations of every track and pass (`roadprofile.app.view.pack`), the IRI per
segment (`roadprofile.iri`, ASTM E1926, through `roadprofile.app.smoothness.smoothness` as
``roadprofile smoothness`` computes it), the continuous IRI with its threshold, and the
stretches to shade: localized roughness, must-grind bumps, filled gaps (``meta["gaps"]``) and
exclusions (``meta["exclusions"]``). Numbers stay in SI; the page converts them with the
factors of `display_units`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from roadprofile.app.conditions import IRI_BANDS, IRI_BANDS_SOURCE
from roadprofile.app.smoothness import DEFAULT_BASE_LENGTH_M, DEFAULT_THRESHOLD
from roadprofile.app.view.pack import FIRST_BIN, LEVEL_FACTOR, Grid, pack_grid
from roadprofile.decimation import POINTS_PER_COLUMN
from roadprofile.profile import Profile, ProfileError
from roadprofile.unitsystem import (
    FT_PER_M,
    IN_PER_M,
    IN_PER_MI_PER_M_PER_KM,
    M_PER_KM_PER_IN_PER_MI,
)

__all__ = [
    "MAX_RAW_SAMPLES",
    "MAX_VIEW_SAMPLES",
    "STRETCH_KINDS",
    "finest_bin",
    "band_limits",
    "display_units",
    "profile_content",
]

#: The most samples (all series of a view together: elevations and continuous IRI) the page
#: holds one by one. A 100 km survey of two tracks at 0.25 m is 1.6 million (800,000
#: elevations and as many continuous IRIs); beyond this cap the view keeps only the min/max
#: pyramid (from the level of `finest_bin`) and says that it is decimated.
MAX_RAW_SAMPLES = 2_000_000

#: The resolution the continuous IRI is packed at [m/km] (uint16: up to 655 m/km, beyond
#: any road's), as fine as the 0.01 m/km the readout shows.
CONTINUOUS_STEP_M_PER_KM = 0.01

#: The most elevation samples one view takes (all tracks together): 500 km of one track at
#: 0.25 m. Beyond, a ProfileError says so at once, before any statistic is computed (view a
#: part, or survey the run and view its table): the statistics of 1,000 km take minutes,
#: and their stretches alone would make the page too heavy to open.
MAX_VIEW_SAMPLES = 2_000_000

_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b")
#: The condition bands' colours, best first (as the report's tables colour them).
BAND_COLOURS = {"good": "#2e7d32", "fair": "#f9a825", "poor": "#c62828"}


def display_units(system: str) -> dict:
    """The units the page shows in `system` (``"si"`` or ``"us"``) and the factors from SI."""
    if system == "us":
        return {
            "system": "us",
            "distance": "ft",
            "distance_factor": FT_PER_M,
            "elevation": "in",
            "elevation_factor": IN_PER_M,
            "iri": "in/mi",
            "iri_factor": IN_PER_MI_PER_M_PER_KM,
            "iri_digits": 1,
        }
    return {
        "system": "si",
        "distance": "m",
        "distance_factor": 1.0,
        "elevation": "mm",
        "elevation_factor": 1000.0,
        "iri": "m/km",
        "iri_factor": 1.0,
        "iri_digits": 3,
    }


def band_limits() -> list[dict]:
    """The FHWA condition bands (`roadprofile.app.conditions.IRI_BANDS`) with their upper
    limits in m/km (None: no limit) and colours."""
    return [
        {
            "rating": rating,
            "upper_m_per_km": None if math.isinf(upper) else upper * M_PER_KM_PER_IN_PER_MI,
            "colour": BAND_COLOURS[rating],
        }
        for rating, upper, _ in IRI_BANDS
    ]


def _grids(series: list[tuple[str, Profile]]) -> list[tuple[Grid, list[str]]]:
    """The series grouped by their grid: one spacing, starts a whole number of samples apart
    (a file's tracks, aligned passes); each group padded with NaN to a common span."""
    groups: list[list[tuple[str, Profile]]] = []
    for name, profile in series:
        for group in groups:
            first = group[0][1]
            steps = (profile.start - first.start) / first.dx
            if abs(profile.dx - first.dx) <= 1e-9 * first.dx and abs(steps - round(steps)) <= 1e-6:
                group.append((name, profile))
                break
        else:
            groups.append([(name, profile)])
    out = []
    for group in groups:
        dx = group[0][1].dx
        start = min(p.start for _, p in group)
        offsets = [round((p.start - start) / dx) for _, p in group]
        n = max(o + p.elevation.size for o, (_, p) in zip(offsets, group, strict=True))
        values = []
        for o, (_, p) in zip(offsets, group, strict=True):
            full = np.full(n, np.nan)
            full[o : o + p.elevation.size] = p.elevation
            values.append(full)
        names = tuple(name for name, _ in group)
        out.append((Grid(start, dx, names, tuple(values)), list(names)))
    return out


def _continuous(name: str, profile: Profile, base_length: float) -> tuple[str, Profile] | None:
    """The continuous IRI of a track as a regularly sampled series (None: too short)."""
    import roadprofile as rp

    try:
        ciri = rp.iri_continuous(profile, base_length=base_length)
    except ProfileError:
        return None
    if ciri.size < 2:
        return None
    x = ciri.index.to_numpy()
    return name, Profile(ciri.to_numpy(), float(x[1] - x[0]), start=float(x[0]))


#: The kinds of shaded stretches, in the order their codes number them in the page data.
STRETCH_KINDS = ("localized", "bump", "gap", "exclusion")


def finest_bin(samples: int) -> int:
    """The bins of the finest level of a decimated view of `samples` samples: the smallest
    `FIRST_BIN` times a power of `LEVEL_FACTOR` whose level keeps at most a quarter of
    `MAX_RAW_SAMPLES` points (at most `POINTS_PER_COLUMN` per bin); `FIRST_BIN` when the
    samples are held one by one."""
    bin_samples = FIRST_BIN
    if samples <= MAX_RAW_SAMPLES:
        return bin_samples
    while POINTS_PER_COLUMN * samples / bin_samples > MAX_RAW_SAMPLES / 4:
        bin_samples *= LEVEL_FACTOR
    return bin_samples


def _stretches(track_index: int, track, profile: Profile) -> list[list]:
    """The shaded stretches of one track as compact rows ``[kind code, track index, start
    [m], end [m], detail]``: the detail is the peak continuous IRI [m/km] of localized
    roughness, the height [m] of a must-grind bump, nothing for a filled gap, and the
    reason of an exclusion. Distances are rounded to 0.1 mm (the page draws and lists them)."""

    def row(kind, start, end, detail=None):
        code = STRETCH_KINDS.index(kind)
        return [code, track_index, round(float(start), 4), round(float(end), 4), detail]

    found = [
        row("localized", r.start_m, r.end_m, round(float(r.peak_iri_m_per_km), 4))
        for r in track.localized.itertuples()
    ]
    found += [
        row("bump", r.start_m, r.end_m, round(float(r.height_m), 7))
        for r in track.profile_index.bumps.itertuples()
    ]
    found += [row("gap", start, end) for start, end in profile.meta.get("gaps") or ()]
    found += [
        row("exclusion", start, end, str(reason))
        for start, end, reason in profile.meta.get("exclusions") or ()
    ]
    return found


def _segments(name: str, track) -> dict:
    frame = track.segments
    excluded = frame["excluded"] if "excluded" in frame else None
    return {
        "track": name,
        "start": [float(i.left) for i in frame.index],
        "end": [float(i.right) for i in frame.index],
        "iri": [float(v) for v in frame["iri_m_per_km"]],
        "excluded": None if excluded is None else [str(v or "") for v in excluded],
    }


def profile_content(
    files: Sequence[tuple[str, str, Mapping[str, Profile]]],
    *,
    title: str,
    units: str = "si",
    segment_length: float = 100.0,
    base_length: float = DEFAULT_BASE_LENGTH_M,
    threshold=DEFAULT_THRESHOLD,
    pairs: Sequence[tuple[str, str] | None] | None = None,
) -> dict:
    """The page data of the viewer of profile `files` (see the module docstring).

    Parameters
    ----------
    files : sequence of (label, source, {channel: Profile})
        The tracks of each file; a series is named by its channel, prefixed by its file's
        label when there are several files (passes overlaid).
    title : str
        The page's heading (shown as text).
    units : {"si", "us"}
        The unit system of the page's axes and readout.
    segment_length, base_length : float
        The IRI reporting segment and the continuous IRI's base length [m].
    threshold : str or (float, str)
        The localized-roughness threshold of the continuous IRI, with its unit.
    pairs : sequence of (str, str) or None, optional
        The wheel paths of each file, for the smoothness's pair (MRI/HRI are not drawn).

    References
    ----------
    ASTM E1926 (IRI); FHWA 23 CFR 490.313 (condition bands); ASTM E2955 / CT 526 (must-grind
    bumps); Sayers (1990) for the continuous IRI.
    """
    from roadprofile.app.smoothness import smoothness
    from roadprofile.smoothness.continuous import parse_threshold

    total = sum(p.elevation.size for _, _, tracks in files for p in tracks.values())
    if total > MAX_VIEW_SAMPLES:
        raise ProfileError(
            f"sources: {total:,} samples are more than the {MAX_VIEW_SAMPLES:,} one view "
            "takes; view a part (Profile.segment) or survey the run (roadprofile survey) and "
            "view its table",
            parameter="sources",
        )
    several = len(files) > 1
    elevation, continuous, segments, stretches, sources = [], [], [], [], []
    for k, (label, source, tracks) in enumerate(files):
        sources.append({"label": label, "source": source, "tracks": list(tracks)})
        result = smoothness(
            tracks,
            pair=None if pairs is None else pairs[k],
            segment_length=segment_length,
            base_length=base_length,
            threshold=threshold,
        )
        for channel, track in result.tracks.items():
            name = f"{label} {channel}" if several else str(channel)
            elevation.append((name, track.profile))
            found = _continuous(name, track.profile, base_length)
            if found is not None:
                continuous.append(found)
            segments.append(_segments(name, track))
            stretches += _stretches(len(elevation) - 1, track, track.profile)
    samples = sum(p.elevation.size for _, p in elevation) + sum(
        p.elevation.size for _, p in continuous
    )
    raw = samples <= MAX_RAW_SAMPLES
    finest = finest_bin(samples)
    names = [name for name, _ in elevation]
    stretches.sort(key=lambda s: (s[2], s[3], s[0]))
    return {
        "kind": "profile",
        "title": title,
        "units": display_units(units),
        "sources": sources,
        "series": [
            {"name": name, "colour": _COLOURS[i % len(_COLOURS)]} for i, name in enumerate(names)
        ],
        "elevation": [pack_grid(grid, raw=raw, min_bin=finest) for grid, _ in _grids(elevation)],
        "continuous": [
            pack_grid(grid, raw=raw, scale=CONTINUOUS_STEP_M_PER_KM, min_bin=finest)
            for grid, _ in _grids(continuous)
        ],
        "segments": segments,
        "segment_length_m": float(segment_length),
        "base_length_m": float(base_length),
        "threshold_m_per_km": parse_threshold(threshold),
        "threshold": str(threshold),
        "bands": band_limits(),
        "bands_source": IRI_BANDS_SOURCE,
        "stretch_kinds": list(STRETCH_KINDS),
        "stretches": stretches,
        "samples": int(samples),
        "decimated": None
        if raw
        else (
            f"decimated: {samples:,} samples are more than the {MAX_RAW_SAMPLES:,} this view "
            f"holds one by one; the finest detail drawn is the min/max of bins of {finest} "
            "samples"
        ),
    }
