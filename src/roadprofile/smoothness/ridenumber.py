"""Ride Number (ASTM E1489, NCHRP 1-23): an estimate of rideability on a 0-5 scale.

`ride_number` for one or two wheel paths; `rn_filter`, whose RMS is PI: ``RN = 5 exp(-160 PI)``.
"""

from __future__ import annotations

from collections import ChainMap
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
import pandas as pd

from roadprofile.checks import positive
from roadprofile.processing import records
from roadprofile.profile import Profile, ProfileError
from roadprofile.smoothness import exclusions, quartercar
from roadprofile.smoothness.iri import filtered_slope, overall_mean
from roadprofile.unitsystem import check_units, convert

__all__ = ["RN_CAR", "RN_COEFFICIENT", "ride_number", "rn_filter"]

#: The quarter-car-like filter of the Ride Number, per unit sprung mass, as ASTM E1489 and
#: ProVAL give it (as recalled, NOT verified against the standard's text here; see
#: `ride_number`): k1 tyre, k2 suspension [1/s^2], c damping [1/s], mu unsprung/sprung.
RN_CAR = MappingProxyType({"k1": 5120.0, "k2": 390.0, "c": 17.0, "mu": 0.036})
#: The exponent of the transform ``RN = 5 exp(-RN_COEFFICIENT * PI)``, PI in m/m (= in/in).
RN_COEFFICIENT = 160.0
RN_SPEED_KMH = 80.0  # the simulated speed, as for the IRI
BASE_LENGTH_M = quartercar.BASE_LENGTH_M  # the 250 mm moving average, as for the IRI
INIT_LENGTH_M = quartercar.INIT_LENGTH_M  # initial state: the slope over the first 11 m
_REQUIREMENT = (
    f"the Ride Number needs at least {INIT_LENGTH_M:g} m (its filter starts from the slope "
    f"over the first {INIT_LENGTH_M:g} m)"
)


# -- the filter ----------------------------------------------------------------------------
def _run(profile, *, speed_kmh: float, car, base_length: float) -> tuple[np.ndarray, int]:
    """Filtered slope [m/m] after each slope sample of `profile`, and the base in samples.

    The quarter car of `quartercar.run` with the RN's parameters: `car` overrides `RN_CAR`
    (an unknown key is refused there), started from the slope over the first 11 m.
    """
    return quartercar.run(
        profile,
        speed_kmh=speed_kmh,
        car=ChainMap(car or {}, RN_CAR),
        base_length=base_length,
        requirement=_REQUIREMENT,
    )


@records("roadprofile.smoothness.ridenumber.rn_filter")
def rn_filter(
    profile: Profile,
    *,
    speed_kmh: float = RN_SPEED_KMH,
    car: Mapping[str, float] | None = None,
    base_length: float = BASE_LENGTH_M,
) -> Profile:
    """The RN-filtered slope profile: the output whose RMS is the profile index PI.

    Parameters
    ----------
    profile, speed_kmh
        As for `roadprofile.smoothness.iri.iri_filter`.
    car : mapping, optional
        Overrides of `RN_CAR` (``k1``, ``k2`` [1/s^2], ``c`` [1/s], ``mu``).
    base_length : float, default 0.25
        Moving-average base [m] applied before the filter (as for the IRI).

    Returns
    -------
    Profile
        Same `dx`; its `elevation` holds the filtered slope Z1 - Z3 [m/m]; sample i is the
        state at the end of slope interval i, at ``start + (i + (k + 1) / 2) * dx``.
    """
    out, k = _run(profile, speed_kmh=speed_kmh, car=car, base_length=base_length)
    return filtered_slope(profile, out, k, speed_kmh, "RN", "ASTM E1489 quarter car")


# -- public --------------------------------------------------------------------------------
def ride_number(
    profile: Profile,
    right: Profile | None = None,
    *,
    segment_length: float | None = None,
    units: str = "si",
    return_index: bool = False,
    speed_kmh: float = RN_SPEED_KMH,
    car: Mapping[str, float] | None = None,
    coefficient: float = RN_COEFFICIENT,
    base_length: float = BASE_LENGTH_M,
):
    """Ride Number of a profile (ASTM E1489): estimated rideability, 0 (worst) to 5 (perfect).

    Parameters
    ----------
    profile : Profile
        One wheel path (the left one when `right` is given), elevations [m] at spacing `dx`
        [m]; at least 11 m long. Its grade does not matter.
    right : Profile, optional
        The second wheel path, same `dx` and aligned grid; only the overlap is used. The
        RN of the pair is computed from ``PI = sqrt((PI_left^2 + PI_right^2) / 2)``.
    segment_length : float, optional
        Report length [m] (e.g. 100); at most the profile's length. The filter runs once
        over the whole profile and its output is split into the segments of
        `roadprofile.segments.lay`, the IRI's (from ``profile.start``; the last, shorter
        one is kept).
    units : {"si", "us"}
        Only the segment index changes (``distance_m`` or ``distance_ft``): RN and PI are
        dimensionless.
    return_index : bool, default False
        Also return the profile index PI [m/m] (the RMS filtered slope).
    speed_kmh : float, default 80.0
        Simulated speed [km/h].
    car : mapping, optional
        Overrides of `RN_CAR` (``k1``, ``k2`` [1/s^2], ``c`` [1/s], ``mu``).
    coefficient : float, default 160.0
        ``RN = 5 exp(-coefficient * PI)``, PI in m/m.
    base_length : float, default 0.25
        Moving-average base [m] before the filter.

    Returns
    -------
    float, tuple, pandas.Series or pandas.DataFrame
        Overall: the RN (float), or ``(rn, pi)`` with `return_index`. With
        `segment_length`: a Series named ``ride_number`` on a left-closed IntervalIndex
        ``distance_m`` (as `roadprofile.iri`), or with `return_index` a DataFrame with
        columns ``ride_number`` and ``rn_profile_index``. The overall PI squared is the
        mean of the segments' PI squared weighted by their slope samples (about their
        lengths; RN itself does not average).
        ``roadprofile.gaps.filled_fraction(profile, result.index)`` says how much of each
        segment rests on filled dropouts. With exclusions (`roadprofile.exclude`) the
        overall PI (so the RN) is over the included slope samples only, and the segments
        overlapping one are marked (`roadprofile.exclusions.mark`: an
        ``excluded`` column, or ``attrs["excluded"]`` of the Series).

    Raises
    ------
    ProfileError
        If a profile is not a Profile or is shorter than 11 m, if `segment_length` is not
        a length between dx and the profile's length, or another parameter is out of range.

    Notes
    -----
    The steps (NCHRP 1-23 as standardised in ASTM E1489, and as ProVAL computes RN):

    1. the profile slope over a 250 mm base, ``s[i] = (y[i+k] - y[i]) / (k dx)``,
       ``k = max(1, nint(0.25 / dx))``, exactly as for the IRI (ASTM E1926);
    2. a quarter-car-like filter, per unit sprung mass, with `RN_CAR` = k1 5120, k2 390
       [1/s^2], c 17 [1/s], mu 0.036 at 80 km/h, started from the slope over the first
       11 m and advanced with the exact discretisation of the linear ODE (slope held over
       each step, the same scheme as the IRI program);
    3. the profile index PI is the RMS of its output Z1 - Z3 [m/m];
    4. ``RN = 5 exp(-160 PI)``; for two wheel paths PI is the RMS of the two PIs.

    What was verified and what was not: the 0-5 scale, the exponential transform of a
    profile index, the NCHRP 1-23 / Ohio DOT origin and the equation's place in E1489
    (its scope, section 1.4, "Eq 1 of Section 8.2") were read in public excerpts of
    E1489-98 and E1489-08 (2013). The standard's body, and the Ride Number chapter of the
    Little Book of Profiling, were not reachable in the public sources searched; the
    filter constants (`RN_CAR`), the coefficient 160, the 250 mm base, the 11 m
    initialisation and the RMS combination of two paths are therefore given as the
    literature is commonly quoted, NOT verified against the text, and each is a
    parameter (`car`, `coefficient`, `base_length`) so that a user holding the standard
    can set them.

    References
    ----------
    .. [1] ASTM E1489-08 (2013), Standard Practice for Computing Ride Number of Roads from
       Longitudinal Profile Measurements Made by an Inertial Profile Measuring Device.
    .. [2] Sayers, M. W., Karamihas, S. M. (1996). Estimation of Rideability by Analyzing
       Longitudinal Road Profile. Transportation Research Record 1536, 110-116.
    .. [3] Janoff, M. S. et al. (1985). Pavement Roughness and Rideability. NCHRP Report
       275 (NCHRP Project 1-23).
    .. [4] Sayers, M. W., Karamihas, S. M. (1998). The Little Book of Profiling. UMTRI.
    """
    coefficient = positive(coefficient, "coefficient", "number")
    options = {"speed_kmh": speed_kmh, "car": car, "base_length": base_length}
    if right is None:
        tracks = [profile]
    else:
        tracks = list(quartercar.overlap(*exclusions.shared(profile, right)))
    runs = [_run(track, **options) for track in tracks]
    units = check_units(units)
    if segment_length is None:
        squares = [
            overall_mean(track, out**2, k) for track, (out, k) in zip(tracks, runs, strict=True)
        ]
        pi = float(np.sqrt(np.mean(squares)))
        rn = 5.0 * float(np.exp(-coefficient * pi))
        return (rn, pi) if return_index else rn
    square, intervals = None, None
    for track, (out, k) in zip(tracks, runs, strict=True):
        mean_square, intervals = _per_segment(track, out**2, k, segment_length)
        square = mean_square if square is None else square + mean_square
    pi = np.sqrt(square / len(runs))
    rn = 5.0 * np.exp(-coefficient * pi)
    if return_index:
        result = pd.DataFrame({"ride_number": rn, "rn_profile_index": pi}, index=intervals)
    else:  # the Series alone: a DataFrame to take one column of costs half a millisecond
        result = pd.Series(rn, index=intervals, name="ride_number")
    result = exclusions.mark(result, tracks[0])
    return convert(result, units)


def _per_segment(profile: Profile, squared: np.ndarray, k: int, segment_length):
    """Mean of `squared` per segment and the segments (as `roadprofile.iri` makes them)."""
    length = segment_length
    if isinstance(length, (int, float)) and length > profile.length + 1e-9:
        raise ProfileError(
            f"segment_length: {length:g} m is longer than the profile ({profile.length:g} m); "
            "omit segment_length for the overall Ride Number",
            parameter="segment_length",
            mentions=("segment_length",),
        )
    return quartercar.segment_means(profile, squared, k, segment_length)
