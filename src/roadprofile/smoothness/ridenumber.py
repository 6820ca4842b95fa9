"""Ride Number (ASTM E1489, NCHRP 1-23): an estimate of rideability on a 0-5 scale.

`ride_number` for one or two wheel paths, overall or per segment; `rn_filter` for the
filtered slope profile whose RMS is the profile index PI, with ``RN = 5 exp(-160 PI)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from types import MappingProxyType

import numpy as np
import pandas as pd
from scipy.linalg import expm
from scipy.signal import lfilter

from roadprofile.checks import checked_profile, positive, whole_samples
from roadprofile.profile import Profile, ProfileError
from roadprofile.smoothness.iri import _overlap, segment_means
from roadprofile.unitsystem import check_units, convert

__all__ = ["RN_CAR", "RN_COEFFICIENT", "ride_number", "rn_filter"]

#: The quarter-car-like filter of the Ride Number, per unit sprung mass, as ASTM E1489 and
#: ProVAL give it (as recalled, NOT verified against the standard's text here; see
#: `ride_number`): k1 tyre, k2 suspension [1/s^2], c damping [1/s], mu unsprung/sprung.
RN_CAR = MappingProxyType({"k1": 5120.0, "k2": 390.0, "c": 17.0, "mu": 0.036})
#: The exponent of the transform ``RN = 5 exp(-RN_COEFFICIENT * PI)``, PI in m/m (= in/in).
RN_COEFFICIENT = 160.0
RN_SPEED_KMH = 80.0  # the simulated speed, as for the IRI
BASE_LENGTH_M = 0.25  # the 250 mm moving average (tyre envelope), as for the IRI
INIT_LENGTH_M = 11.0  # initial state: the slope over the first 11 m (0.5 s at 80 km/h)
_OUTPUT = np.array([1.0, 0.0, -1.0, 0.0])  # Z1 - Z3: suspension rate in slope units
_CAR_KEYS = ("k1", "k2", "c", "mu")


# -- the filter ----------------------------------------------------------------------------
def _car(car: Mapping[str, float] | None) -> tuple[float, float, float, float]:
    """(k1, k2, c, mu) of `car`, missing keys from `RN_CAR`; each checked > 0."""
    given = dict(car or {})
    unknown = sorted(set(given) - set(_CAR_KEYS))
    if unknown:
        raise ProfileError(f"car: unknown parameter(s) {', '.join(unknown)}; expected {_CAR_KEYS}")
    merged = {**RN_CAR, **given}
    return tuple(positive(merged[key], f"car[{key!r}]", "number") for key in _CAR_KEYS)


def _ode(car: tuple[float, float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Continuous A, B of a quarter car per unit sprung mass; input the profile slope."""
    k1, k2, c, mu = car
    a = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-k2, -c, k2, c],
            [0.0, 0.0, 0.0, 1.0],
            [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu],
        ]
    )
    return a, np.array([0.0, 0.0, 0.0, k1 / mu])


@lru_cache(maxsize=32)
def _sections(car: tuple[float, float, float, float], dt: float):
    """The exact discrete quarter car (slope held over each step) as real 1st/2nd-order sections.

    ``expm`` of ``[[A, B], [0, 0]] dt`` gives ST and PR; in the eigenbasis of A the system
    splits into modes ``q[i] = lam q[i-1] + g u[i]`` with ``lam = exp(s dt)``, so the output
    Z1 - Z3 is a sum of independent filters that `lfilter` runs in compiled code and that
    stay well conditioned for small dx (one 4th-order polynomial would not). A complex
    pair becomes one real 2nd-order section, a real pole one 1st-order section (the RN
    car's damping may make a mode overdamped).
    """
    a, b = _ode(car)
    augmented = np.zeros((5, 5))
    augmented[:4, :4], augmented[:4, 4] = a, b
    pr = expm(augmented * dt)[:4, 4]
    poles, vec = np.linalg.eig(a)
    gain, share = np.linalg.solve(vec, pr), _OUTPUT @ vec
    sections = []
    for j, pole in enumerate(poles):
        lam, cg = np.exp(pole * dt), share[j] * gain[j]
        if pole.imag > 0:
            num = np.array([2.0 * cg.real, -2.0 * (cg * np.conj(lam)).real])
            sections.append((num, np.array([1.0, -2.0 * lam.real, abs(lam) ** 2])))
        elif pole.imag == 0:
            sections.append((np.array([cg.real]), np.array([1.0, -lam.real])))
    return tuple(sections)


def _run(profile, *, speed_kmh: float, car, base_length: float) -> tuple[np.ndarray, int]:
    """Filtered slope [m/m] after each slope sample of `profile`, and the base in samples."""
    profile = checked_profile(profile)
    speed = positive(speed_kmh, "speed_kmh", "speed in km/h") / 3.6
    base_length = positive(base_length, "base_length", "length in metres")
    parameters = _car(car)
    i0 = max(1, whole_samples(INIT_LENGTH_M, profile.dx))
    if i0 > profile.n - 1:
        label = f"profile {profile.name!r}" if profile.name else "profile"
        raise ProfileError(
            f"{label}: {profile.length:g} m long; the Ride Number needs at least "
            f"{INIT_LENGTH_M:g} m (its filter starts from the slope over the first "
            f"{INIT_LENGTH_M:g} m)"
        )
    z = profile.elevation
    s0 = (z[i0] - z[0]) / (i0 * profile.dx)
    k = max(1, whole_samples(base_length, profile.dx))
    slope = (z[k:] - z[:-k]) / (k * profile.dx)  # the slope of the moving average
    out = np.zeros(slope.size)
    # from rest on slope - s0 equals starting at Z1 = Z3 = s0 on the slope itself
    for num, den in _sections(parameters, profile.dx / speed):
        out += lfilter(num, den, slope - s0)
    return out, k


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
    profile : Profile
        One wheel path, elevations [m], at least 11 m long.
    speed_kmh : float, default 80.0
        Simulated speed [km/h].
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
    return profile.derive(
        out,
        start=profile.start + 0.5 * (k + 1) * profile.dx,
        step=(
            f"RN filter (ASTM E1489 quarter car at {float(speed_kmh):g} km/h, slope over "
            f"{k} sample(s) = {k * profile.dx:g} m base): Z1 - Z3 in m/m"
        ),
        meta={"quantity": "rn_filtered_slope", "unit": "m/m", "speed_kmh": float(speed_kmh)},
    )


# -- public --------------------------------------------------------------------------------
def ride_number(
    profile: Profile,
    *,
    segment_length: float | None = None,
    right: Profile | None = None,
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
    segment_length : float, optional
        Report length [m] (e.g. 100); at most the profile's length. The filter runs once
        over the whole profile and its output is split into segments laid from
        ``profile.start`` (as `roadprofile.iri` does; the last, shorter one is kept).
    right : Profile, optional
        The second wheel path, same `dx` and aligned grid; only the overlap is used. The
        RN of the pair is computed from ``PI = sqrt((PI_left^2 + PI_right^2) / 2)``.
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
        length-weighted mean of the segments' PI squared (RN itself does not average).
        ``roadprofile.gaps.filled_fraction(profile, result.index)`` says how much of each
        segment rests on filled dropouts.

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
    tracks = [profile] if right is None else list(_overlap(profile, right))
    runs = [_run(track, **options) for track in tracks]
    units = check_units(units)
    if segment_length is None:
        pi = float(np.sqrt(np.mean([np.mean(out**2) for out, _ in runs])))
        rn = 5.0 * float(np.exp(-coefficient * pi))
        return (rn, pi) if return_index else rn
    square, intervals = None, None
    for track, (out, k) in zip(tracks, runs, strict=True):
        mean_square, intervals = _per_segment(track, out**2, k, segment_length)
        square = mean_square if square is None else square + mean_square
    pi = np.sqrt(square / len(runs))
    frame = pd.DataFrame(
        {"ride_number": 5.0 * np.exp(-coefficient * pi), "rn_profile_index": pi},
        index=intervals,
    )
    result = frame if return_index else frame["ride_number"]
    return convert(result, units)


def _per_segment(profile: Profile, squared: np.ndarray, k: int, segment_length):
    """Mean of `squared` per segment and the segments (as `roadprofile.iri` makes them)."""
    length = segment_length
    if isinstance(length, (int, float)) and length > profile.length + 1e-9:
        raise ProfileError(
            f"segment_length: {length:g} m is longer than the profile ({profile.length:g} m); "
            "omit segment_length for the overall Ride Number"
        )
    return segment_means(profile, squared, k, segment_length)
