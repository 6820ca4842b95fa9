"""Continuous IRI and localized roughness: the IRI over a window slid along the profile.

`iri_continuous` (ProVAL's continuous report, Sayers 1990); `localized_roughness` (FHWA 25 ft).
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

from roadprofile.checks import checked_profile, positive, whole_samples
from roadprofile.profile import Profile, ProfileError
from roadprofile.smoothness import exclusions, quartercar
from roadprofile.smoothness.stretches import stretch_table
from roadprofile.unitsystem import IN_PER_MI_PER_M_PER_KM, check_units, convert

__all__ = [
    "METHOD",
    "MIN_WINDOW_SAMPLES",
    "THRESHOLD_UNITS",
    "continuous_values",
    "iri_continuous",
    "localized_roughness",
    "parse_threshold",
]

#: How the continuous IRI is made, in the words every description of it uses (the report's
#: Methods, the smoothness guide, `iri_continuous`): one truth, tested to be the same.
METHOD = (
    "The Golden Car runs once over the whole profile, as for the IRI, and is not restarted "
    "per window; the continuous IRI is the centred moving average of its rectified slope "
    "over the base length, so the value at the centre of a window is that window's IRI. "
    "ProVAL's public documentation does not say whether its continuous report restarts the "
    "filter or centres the window, so values near the ends of a stretch may differ from "
    "ProVAL's."
)
#: The shortest window, in slope samples: below this a "continuous IRI" is a few samples of
#: the suspension rate, not a roughness statistic.
MIN_WINDOW_SAMPLES = 4
#: Units a roughness threshold may be given in -> factor to m/km.
THRESHOLD_UNITS = {
    "m/km": 1.0,
    "mm/m": 1.0,
    "in/mi": 1.0 / IN_PER_MI_PER_M_PER_KM,
}


def _window(profile: Profile, base_length, n_slopes: int, k: int) -> int:
    """The window in slope samples, ``nint(base_length / dx)``, checked against the profile."""
    length = positive(base_length, "base_length", "length in metres")
    m = whole_samples(length, profile.dx)
    if m < MIN_WINDOW_SAMPLES:
        raise ProfileError(
            f"base_length: expected at least {MIN_WINDOW_SAMPLES} samples "
            f"({MIN_WINDOW_SAMPLES * profile.dx:g} m at dx = {profile.dx:g} m), "
            f"got {base_length!r}",
            parameter="base_length",
        )
    if m > n_slopes:
        # the 250 mm average shortens the record only when it spans more than one sample
        less = (
            f" (length {profile.length:g} m less the {(k - 1) * profile.dx:g} m of the "
            "250 mm average)"
            if k > 1
            else ""
        )
        raise ProfileError(
            f"base_length: {length:g} m is longer than the profile's IRI record of "
            f"{n_slopes * profile.dx:g} m{less}; expected at most that",
            parameter="base_length",
        )
    return m


def _continuous(profile: Profile, base_length, speed_kmh) -> tuple[np.ndarray, np.ndarray, int]:
    """(window centres [m], continuous IRI [m/km], window in samples), all in SI."""
    out, k = quartercar.run(checked_profile(profile), speed_kmh=speed_kmh)
    m = _window(profile, base_length, out.size, k)
    rectified = np.abs(out) * 1000.0
    # O(N): window sums as differences of one cumulative sum; the error of the difference
    # stays near eps * (sum of the whole profile) / m, far below 1e-9 m/km for any road
    total = np.concatenate(([0.0], np.cumsum(rectified)))
    values = (total[m:] - total[:-m]) / m
    # slope sample i covers [(i + (k - 1)/2) dx, (i + (k + 1)/2) dx) from start (as in `iri`)
    centres = profile.start + (np.arange(values.size) + 0.5 * (k - 1) + 0.5 * m) * profile.dx
    return centres, values, m


def iri_continuous(
    profile: Profile, *, base_length: float = 7.62, units: str = "si", speed_kmh: float = 80.0
) -> pd.Series:
    """Continuous IRI: the IRI over a window of `base_length`, slid sample by sample [m/km].

    Parameters
    ----------
    profile : Profile
        One wheel path, elevations [m] at spacing `dx` [m]; at least 11 m long (the IRI's
        initial state) and longer than `base_length`.
    base_length : float, default 7.62
        Window length [m]; 7.62 m is the 25 ft of FHWA's localized roughness. The window is
        ``m = nint(base_length / dx)`` slope samples (at least 4), so it spans ``m * dx``
        (7.5 m for 7.62 m at dx = 0.25 m).
    units : {"si", "us"}, default "si"
        ``"us"``: IRI in in/mi (x 63.36) and distances in ft.
    speed_kmh : float, default 80.0
        Simulated speed [km/h]; 80 km/h defines the IRI.

    Returns
    -------
    pandas.Series
        Named ``iri_m_per_km`` (``iri_in_per_mi``), indexed by ``distance_m``
        (``distance_ft``): the centre of each window, one value per sample spacing, only
        where a full window exists (no values within half a base length of either end).
        With exclusions (`roadprofile.exclude`), ``attrs["excluded"]`` holds per value the
        reasons of the exclusions its window ``[x - m dx / 2, x + m dx / 2)`` overlaps
        (``""``: none; read it as a Series with
        `roadprofile.smoothness.exclusions.excluded`), and ``attrs["exclusions"]`` the
        stretches; the values themselves are unchanged, the car running through.

    Raises
    ------
    ProfileError
        If `profile` is not a Profile or is shorter than 11 m; if `base_length` is not a
        positive length of at least 4 samples, or longer than the profile; if `units` is not
        ``"si"`` or ``"us"``.

    Notes
    -----
    The definition (`METHOD`), chosen to agree with `roadprofile.iri` by construction: the
    Golden Car runs once over the whole profile (ASTM E1926: 250 mm slope, 11 m initial
    state) and is not restarted per window, giving the rectified slope
    ``r[i] = 1000 |Z1 - Z3|`` after each slope sample ``i``. The continuous IRI is its
    moving average over ``m`` samples, **centred**: the value at distance ``x`` is the mean
    of the ``m`` slope samples whose intervals make up
    ``[x - m dx / 2, x + m dx / 2)`` (Sayers' roughness profile, a moving average of the
    rectified IRI filter output, centred like the 250 mm average). It is computed in O(N)
    from one cumulative sum.

    So the value at the centre of any window equals ``rp.iri(profile, segment_length=...)``
    of a segment that coincides with it, and the mean of values ``m`` samples apart that
    tile a stretch is the IRI of that stretch (the IRI of the whole run, averaged there).

    References
    ----------
    .. [1] Sayers, M. W. (1990). Profiles of roughness. Transportation Research Record 1260,
       106-111 (the roughness profile: a moving average of the IRI's rectified slope).
    .. [2] The Transtec Group. ProVAL User's Guide, version 3.5 (2015): Ride Quality analysis,
       "Continuous" (short and long continuous) reports and the Smoothness Assurance Module.
    .. [3] FHWA. Section 401.16, HMA pavement smoothness (FLH specification): localized
       roughness from ProVAL's continuous IRI with a 25 ft base length.
    .. [4] ASTM E1926-08 (2015), Standard Practice for Computing International Roughness
       Index of Roads from Longitudinal Profile Measurements.
    """
    units = check_units(units)
    centres, values, m = _continuous(profile, base_length, speed_kmh)
    index = pd.Index(centres, name="distance_m")
    series = pd.Series(values, index=index, name="iri_m_per_km")
    rows = exclusions.of(profile)
    if rows:
        half = 0.5 * m * profile.dx  # the window of a value: the road it averages
        series.attrs["excluded"] = tuple(
            exclusions.overlapping(profile, centres - half, centres + half)
        )
        series.attrs["exclusions"] = rows
    return convert(series, units)


def continuous_values(
    profile: Profile, *, base_length: float = 7.62, speed_kmh: float = 80.0
) -> tuple[np.ndarray, np.ndarray]:
    """`iri_continuous` as two arrays, for a caller that evaluates it many times (a grinding
    plan): ``(window centres [m], continuous IRI [m/km])``, the same numbers, no Series."""
    centres, values, _ = _continuous(profile, base_length, speed_kmh)
    return centres, values


def parse_threshold(threshold) -> float:
    """A roughness threshold with its unit, as m/km.

    Parameters
    ----------
    threshold : str or (float, str)
        ``"160 in/mi"``, ``"2.5 m/km"``, ``(2.5, "m/km")``; units in `THRESHOLD_UNITS`.

    Returns
    -------
    float
        The threshold [m/km].

    Raises
    ------
    ProfileError
        If it has no unit (a bare number), an unknown unit, or is not positive.
    """
    hint = "give it with its unit, e.g. threshold='160 in/mi', '2.5 m/km' or (2.5, 'm/km')"
    units = ", ".join(THRESHOLD_UNITS)
    if isinstance(threshold, str):
        match = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([A-Za-z/]+)\s*", threshold)
        if match is None:
            raise ProfileError(
                f"threshold: expected '<value> <unit>' ({hint}), got {threshold!r}",
                parameter="threshold",
                mentions=("threshold",),  # the hint's example
            )
        value, unit = match.groups()
    elif isinstance(threshold, tuple) and len(threshold) == 2:
        value, unit = threshold
    elif isinstance(threshold, (int, float, np.number)) and not isinstance(threshold, bool):
        raise ProfileError(
            f"threshold: {threshold!r} has no unit (m/km or in/mi differ 63-fold); {hint}",
            parameter="threshold",
            mentions=("threshold",),  # the hint's example
        )
    else:
        raise ProfileError(
            f"threshold: expected a value with a unit ({hint}), got {threshold!r}",
            parameter="threshold",
            mentions=("threshold",),  # the hint's example
        )
    key = str(unit).strip().lower()
    if key not in THRESHOLD_UNITS:
        raise ProfileError(
            f"threshold: unit {unit!r} unknown; expected one of {units}",
            parameter="threshold",
        )
    return positive(value, "threshold", f"roughness in {key}") * THRESHOLD_UNITS[key]


def localized_roughness(
    profile: Profile,
    *,
    base_length: float = 7.62,
    threshold,
    units: str = "si",
    speed_kmh: float = 80.0,
) -> pd.DataFrame:
    """The stretches where the continuous IRI exceeds a threshold (localized roughness).

    Parameters
    ----------
    profile : Profile
        One wheel path, elevations [m]; as for `iri_continuous`.
    base_length : float, default 7.62
        Window of the continuous IRI [m]; 7.62 m = 25 ft, FHWA's localized roughness.
    threshold : str or (float, str)
        The roughness limit with its unit: ``"160 in/mi"``, ``"2.5 m/km"``, ``(2.5, "m/km")``;
        units m/km, mm/m, in/mi. A bare number is refused: m/km and in/mi differ 63-fold.
    units : {"si", "us"}, default "si"
        Units of the result: ``"us"`` gives distances in ft and the IRI in in/mi.
    speed_kmh : float, default 80.0
        Simulated speed [km/h].

    Returns
    -------
    pandas.DataFrame
        A row per stretch, in order along the road (none: no rows, same columns):
        ``start_m``, ``end_m``, ``length_m`` [m]: the stretch of the continuous-IRI trace
        above the threshold; each value stands for the ``dx`` around its window centre, so
        a stretch of ``j`` consecutive values is ``j * dx`` long (the convention of
        `roadprofile.smoothness.stretches`, shared with straightedge exceedances and bumps).
        ``peak_iri_m_per_km`` and ``peak_at_m``: its highest continuous IRI and where (the
        first, if tied).
        ``filled_m`` [m]: how much of the road those values were computed from (the stretch
        widened by half a window each side) is filled dropouts (``meta["gaps"]``, see
        `roadprofile.gaps`). With ``units="us"``: ``_ft`` and ``_in_per_mi``.
        With exclusions (`roadprofile.exclude`), ``excluded``: the reasons of those each
        stretch ``[start, end)`` overlaps (``""``: none;
        `roadprofile.smoothness.exclusions.mark`).

    Raises
    ------
    ProfileError
        If `threshold` has no unit, an unknown unit or is not positive; as for
        `iri_continuous` for the profile, `base_length` and `units`.

    Notes
    -----
    A stretch is a maximal run of consecutive continuous-IRI values strictly above the
    threshold; two runs separated by even one value at or below it are two stretches.
    The road that makes a stretch rough extends half a base length beyond it at each end.

    References
    ----------
    .. [1] FHWA. Section 401.16, HMA pavement smoothness (FLH specification): areas of
       localized roughness from the continuous IRI with a 25 ft base length (ProVAL SAM).
    .. [2] The Transtec Group. ProVAL User's Guide, version 3.5 (2015): Smoothness Assurance
       Module, continuous report and localized roughness.
    .. [3] Sayers, M. W. (1990). Profiles of roughness. TRR 1260, 106-111.
    .. [4] Iowa DOT Standard Specifications, Section 2317: areas of localized roughness
       from a continuous MRI over 25 ft, as ProVAL computes it (an agency's use of the
       same base length). The threshold is each specification's; the 160 in/mi of the
       command line is a default, not a value this library could verify.
    """
    units = check_units(units)
    limit = parse_threshold(threshold)
    centres, values, m = _continuous(profile, base_length, speed_kmh)
    reach = 0.5 * m * profile.dx  # the road a window centred on a value draws on
    frame = stretch_table(
        profile, centres, values, limit, "peak_iri_m_per_km", at="peak_at_m", reach=reach
    )
    return convert(frame, units)
