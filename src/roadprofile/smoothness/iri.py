"""International Roughness Index (ASTM E1926): the Golden Car quarter-car run over a profile.

`iri`, `hri` and `mri` for one or two wheel paths, `iri_filter` for the IRI-filtered slope
profile (ProVAL's basis for comparing repeated runs) and `state_transition` for its matrices.
"""

from __future__ import annotations

from functools import lru_cache
from types import MappingProxyType

import numpy as np
import pandas as pd
from scipy.linalg import expm
from scipy.signal import lfilter

from roadprofile.checks import checked_profile, positive, whole_samples
from roadprofile.profile import Profile, ProfileError

__all__ = ["GOLDEN_CAR", "hri", "iri", "iri_filter", "mri", "state_transition"]

# The Golden Car of the IRI, per unit sprung mass (WTP-46, ASTM E1926):
# k1 tyre stiffness, k2 suspension stiffness [1/s^2], c damping [1/s], mu unsprung/sprung mass.
GOLDEN_CAR = MappingProxyType({"k1": 653.0, "k2": 63.3, "c": 6.0, "mu": 0.15})
IRI_SPEED_KMH = 80.0  # the reference speed that defines the IRI
BASE_LENGTH_M = 0.25  # the 250 mm moving average that stands in for the tyre's envelope
INIT_LENGTH_M = 11.0  # the initial state is the profile's slope over its first 11 m
_OUTPUT = np.array([1.0, 0.0, -1.0, 0.0])  # Z1 - Z3: suspension rate in slope units


# -- the model ---------------------------------------------------------------------------
def _golden_car_ode() -> tuple[np.ndarray, np.ndarray]:
    """Continuous state-space A, B of the Golden Car, states Z1..Z4, input the profile slope."""
    k1, k2, c, mu = (GOLDEN_CAR[key] for key in ("k1", "k2", "c", "mu"))
    a = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-k2, -c, k2, c],
            [0.0, 0.0, 0.0, 1.0],
            [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu],
        ]
    )
    b = np.array([0.0, 0.0, 0.0, k1 / mu])
    return a, b


def _speed_ms(speed_kmh: float) -> float:
    return positive(speed_kmh, "speed_kmh", "speed in km/h") / 3.6


def state_transition(
    dx: float, *, speed_kmh: float = IRI_SPEED_KMH
) -> tuple[np.ndarray, np.ndarray]:
    """The exact discrete Golden Car for a profile spacing: ``Z[i+1] = ST @ Z[i] + PR * s[i]``.

    Parameters
    ----------
    dx : float
        Profile spacing [m]; the time step is ``dx / v``.
    speed_kmh : float, default 80.0
        Simulated speed [km/h]; 80 km/h defines the IRI.

    Returns
    -------
    st : ndarray, shape (4, 4)
        State transition matrix ``expm(A dt)``.
    pr : ndarray, shape (4,)
        Input vector ``A^-1 (ST - I) B`` for a slope held constant over the step, computed
        without the inverse as the corner of the matrix exponential of ``[[A, B], [0, 0]]``.

    References
    ----------
    .. [1] Sayers, M. W., Gillespie, T. D., Paterson, W. D. O. (1986). Guidelines for Conducting
       and Calibrating Road Roughness Measurements. World Bank Technical Paper 46 (the IRI
       program, with ST and PR tabulated for dx = 0.25 m).
    .. [2] ASTM E1926-08, Standard Practice for Computing International Roughness Index of Roads
       from Longitudinal Profile Measurements, appendix X2 (the computer program).
    """
    dx = positive(dx, "dx", "spacing in metres")
    st, pr = _exact_discretisation(dx / _speed_ms(speed_kmh))
    return st.copy(), pr.copy()


@lru_cache(maxsize=32)
def _exact_discretisation(dt: float) -> tuple[np.ndarray, np.ndarray]:
    # cached: profiles share a few spacings, and expm of a 5x5 costs milliseconds when
    # OpenBLAS threads have to wake up on a busy machine
    a, b = _golden_car_ode()
    augmented = np.zeros((5, 5))
    augmented[:4, :4] = a
    augmented[:4, 4] = b
    exact = expm(augmented * dt)
    st, pr = exact[:4, :4], exact[:4, 4]
    st.flags.writeable = pr.flags.writeable = False
    return st, pr


# -- the steps of ASTM E1926 ---------------------------------------------------------------
def _initial_slope(profile: Profile) -> float:
    """The slope over the first 11 m: the initial Z1 = Z3; Z2 = Z4 = 0 (ASTM E1926)."""
    i11 = max(1, whole_samples(INIT_LENGTH_M, profile.dx))
    if i11 > profile.n - 1:
        label = f"profile {profile.name!r}" if profile.name else "profile"
        raise ProfileError(
            f"{label}: {profile.length:g} m long; the IRI needs at least {INIT_LENGTH_M:g} m "
            "(its initial state is the slope over the first 11 m, ASTM E1926)"
        )
    z = profile.elevation
    return float((z[i11] - z[0]) / (i11 * profile.dx))


@lru_cache(maxsize=32)
def _sections(dt: float) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """The exact discrete Golden Car, slope in, Z1 - Z3 out, as two real second-order filters.

    A has two distinct complex-conjugate pole pairs (body bounce, wheel hop), so in its
    eigenbasis ``A = V diag(s) V^-1`` the system splits into independent modes ``q[i] =
    lam q[i-1] + g u[i]`` with the exact eigenvalue ``lam = exp(s dt)`` of ST = expm(A dt),
    the input ``g = V^-1 PR``, and the share ``2 Re(c q)`` of Z1 - Z3 with ``c`` the output
    row times V. A conjugate pair is the real filter ``2 Re(c g / (1 - lam z^-1))``:
    returns its numerator and denominator for each pair.
    """
    a, _ = _golden_car_ode()
    poles, vec = np.linalg.eig(a)
    _, pr = _exact_discretisation(dt)
    gain, share = np.linalg.solve(vec, pr), _OUTPUT @ vec
    sections = []
    for j in np.flatnonzero(poles.imag > 0):
        lam, cg = np.exp(poles[j] * dt), share[j] * gain[j]
        num = np.array([2.0 * cg.real, -2.0 * (cg * np.conj(lam)).real])
        sections.append((num, np.array([1.0, -2.0 * lam.real, abs(lam) ** 2])))
    return tuple(sections)


def _run(profile: Profile, speed_kmh: float) -> tuple[np.ndarray, int]:
    """The quarter-car output Z1 - Z3 [m/m] after each slope sample, and the base in samples.

    The recursion is linear and time invariant, so it runs as two real second-order
    `scipy.signal.lfilter` sections in parallel (compiled code; see `_sections`). That is as
    accurate as the plain 4x4 loop with ST and PR, and unlike one 4th-order transfer
    function (``ss2tf``) it does not grow ill-conditioned as the poles crowd towards z = 1
    for small dx. The initial state (s0, 0, s0, 0) is the car at rest relative to a road of
    constant slope s0, whose output is 0: so running from it equals running from rest on
    the slopes minus s0.
    """
    profile = checked_profile(profile)
    dt = profile.dx / _speed_ms(speed_kmh)
    s0 = _initial_slope(profile)
    k = max(1, whole_samples(BASE_LENGTH_M, profile.dx))  # 1 (no smoothing) above 1/6 m
    z = profile.elevation
    slope = (z[k:] - z[:-k]) / (k * profile.dx)  # = slope of the 250 mm moving average
    out = np.zeros(slope.size)
    for num, den in _sections(dt):
        out += lfilter(num, den, slope - s0)
    return out, k


# -- public --------------------------------------------------------------------------------
def iri(profile: Profile, *, segment_length: float | None = None, speed_kmh: float = 80.0):
    """International Roughness Index of a profile, overall or per fixed-length segment [m/km].

    Parameters
    ----------
    profile : Profile
        One wheel path, elevations [m] at spacing `dx` [m]; at least 11 m long. Its grade
        does not matter (a constant grade gives 0).
    segment_length : float, optional
        Report length [m] (e.g. 100). The quarter car runs once over the whole profile, as
        ProVAL reports fixed intervals (it is not restarted per segment). Segments are laid
        from ``profile.start`` every `segment_length`; a slope sample belongs to the segment
        that holds the centre of its interval. The last, shorter segment is reported too
        (as ProVAL does), with the IRI of its own length.
    speed_kmh : float, default 80.0
        Simulated speed [km/h]. The IRI is defined at 80 km/h; other speeds give the same
        quarter-car statistic at that speed.

    Returns
    -------
    float or pandas.Series
        The IRI [m/km] (mm/m). With `segment_length`: a Series named ``iri_m_per_km`` with a
        left-closed IntervalIndex ``distance_m`` of the road each value was computed over
        [m]: the nominal boundaries, except that the first segment starts and the last ends
        ``(k - 1) dx / 2`` inside the profile, where the 250 mm average runs out (k below).
        The mean weighted by ``index.length`` equals the overall IRI.

    Raises
    ------
    ProfileError
        If `profile` is not a Profile, is shorter than 11 m, or a parameter is out of range.

    Notes
    -----
    ASTM E1926 / WTP-46 step by step: the profile slope over a 250 mm base,
    ``s[i] = (y[i+k] - y[i]) / (k dx)`` with ``k = max(1, nint(0.25 / dx))`` (the slope of
    the 250 mm moving average; for dx of about 0.17 m and more, k = 1 and there is no
    smoothing); the state starts at Z1 = Z3 = slope over the first 11 m, Z2 = Z4 = 0; it
    is advanced with the exact ST, PR of `state_transition` for this dx; the IRI is the
    mean of ``|Z1 - Z3|`` over the ``n - k`` slope samples, times 1000 for m/km.

    References
    ----------
    .. [1] ASTM E1926-08 (2015), Standard Practice for Computing International Roughness
       Index of Roads from Longitudinal Profile Measurements (computation of IRI; appendix
       X2, the computer program).
    .. [2] Sayers, M. W., Gillespie, T. D., Paterson, W. D. O. (1986). Guidelines for
       Conducting and Calibrating Road Roughness Measurements. World Bank Technical Paper 46
       (the 250 mm moving average for intervals shorter than 250 mm).
    .. [3] Sayers, M. W. (1995). On the calculation of International Roughness Index from
       longitudinal road profile. Transportation Research Record 1501.
    """
    out, k = _run(profile, speed_kmh)
    rectified = np.abs(out) * 1000.0
    if segment_length is None:
        return float(rectified.mean())
    return _per_segment(profile, rectified, k, segment_length)


def _per_segment(profile: Profile, rectified: np.ndarray, k: int, segment_length) -> pd.Series:
    means, intervals = segment_means(profile, rectified, k, segment_length)
    return pd.Series(means, index=intervals, name="iri_m_per_km")


def segment_means(profile: Profile, values: np.ndarray, k: int, segment_length):
    """Mean of a slope-sample statistic per segment, and the segments as an IntervalIndex.

    Parameters
    ----------
    profile : Profile
        The profile the slope samples were computed from.
    values : numpy.ndarray
        One value per slope sample (the rectified slope rate of the IRI, the squared output
        of the Ride Number filter, ...).
    k : int
        Samples of the 250 mm base: slope sample ``i`` covers one ``dx`` centred ``k dx / 2``
        after profile sample ``i``.
    segment_length : float
        Segment length [m], from the profile's start; the last segment may be shorter.

    Returns
    -------
    means : numpy.ndarray
    intervals : pandas.IntervalIndex
        Left-closed, named ``distance_m``: the road each mean was computed over.
    """
    try:
        length = float(segment_length)
    except (TypeError, ValueError) as exc:
        raise ProfileError(
            f"segment_length: expected a length in metres, got {segment_length!r}"
        ) from exc
    if not np.isfinite(length) or length < profile.dx:
        raise ProfileError(
            f"segment_length: expected a finite length of at least dx = {profile.dx:g} m, "
            f"got {segment_length!r}"
        )
    centre = np.arange(values.size) + 0.5 * k  # [samples from start]
    index = np.floor(centre * profile.dx / length + 1e-9).astype(np.intp)
    count = np.bincount(index)
    total = np.bincount(index, weights=values)
    used = count > 0
    first = np.searchsorted(index, np.flatnonzero(used))  # first slope sample of each segment
    left = profile.start + np.round((first + 0.5 * (k - 1)) * profile.dx, 9)
    right = left + count[used] * profile.dx
    intervals = pd.IntervalIndex.from_arrays(left, right, closed="left", name="distance_m")
    return total[used] / count[used], intervals


def iri_filter(profile: Profile, *, speed_kmh: float = 80.0) -> Profile:
    """The IRI-filtered profile: the Golden Car's suspension rate Z1 - Z3, in slope units.

    The signed output of the IRI's quarter car (before the absolute value is averaged): the
    profile's content weighted as the IRI weighs it. ProVAL cross-correlates these series
    of repeated runs to rate their agreement over the IRI's waveband (Karamihas' method);
    ``passes.repeatability`` uses it for that.

    Parameters
    ----------
    profile : Profile
        One wheel path, elevations [m], at least 11 m long.
    speed_kmh : float, default 80.0
        Simulated speed [km/h].

    Returns
    -------
    Profile
        Same `dx`; its `elevation` holds Z1 - Z3 [m/m] (1000 times its mean absolute value
        is the IRI in m/km). Sample i is the state at the end of slope interval i, at
        ``start + (i + (k + 1) / 2) * dx`` with k the samples of the 250 mm base; meta adds
        ``quantity``, ``unit`` and ``speed_kmh``.

    References
    ----------
    .. [1] Karamihas, S. M., Gillespie, T. D. (2002). Development of Cross Correlation for
       Objective Comparison of Profiles. University of Michigan Transportation Research
       Institute, report for FHWA Western Federal Lands Highway Division.
    .. [2] ASTM E1926-08 (the quarter car and its initialisation).
    """
    out, k = _run(profile, speed_kmh)
    return profile.derive(
        out,
        start=profile.start + 0.5 * (k + 1) * profile.dx,
        step=(
            f"IRI filter (ASTM E1926 Golden Car at {float(speed_kmh):g} km/h, slope over "
            f"{k} sample(s) = {k * profile.dx:g} m base): Z1 - Z3 in m/m"
        ),
        meta={"quantity": "iri_filtered_slope", "unit": "m/m", "speed_kmh": float(speed_kmh)},
    )


def _overlap(left: Profile, right: Profile) -> tuple[Profile, Profile]:
    """The two wheel paths cut to their common distance range on their common grid."""
    left, right = checked_profile(left), checked_profile(right)
    if not np.isclose(left.dx, right.dx, rtol=1e-9, atol=0.0):
        raise ProfileError(
            f"left, right: expected the same spacing, got dx = {left.dx:g} m and {right.dx:g} m"
        )
    shift = (right.start - left.start) / left.dx
    if abs(shift - round(shift)) > 1e-6:
        raise ProfileError(
            f"left, right: sample grids differ by {(shift % 1) * left.dx:g} m "
            "(starts must differ by a whole number of samples)"
        )
    a, b = max(left.start, right.start), min(left.end, right.end)
    if b - a < left.dx:
        raise ProfileError(
            f"left, right: expected overlapping profiles, got {left.start:g}-{left.end:g} m "
            f"and {right.start:g}-{right.end:g} m"
        )
    left, right = left.segment(a, b), right.segment(a, b)
    n = min(left.n, right.n)
    if left.n != n:
        left = left.segment(left.start, left.start + (n - 1) * left.dx)
    if right.n != n:
        right = right.segment(right.start, right.start + (n - 1) * right.dx)
    return left, right


def hri(left: Profile, right: Profile, **kwargs):
    """Half-car Roughness Index: the IRI of the point-by-point average of two wheel paths.

    Parameters
    ----------
    left, right : Profile
        The two wheel paths [m], same `dx`, grids aligned; only their overlap is used.
    **kwargs
        `segment_length`, `speed_kmh`, as for `iri`.

    Returns
    -------
    float or pandas.Series
        HRI [m/km]; never more than `mri` of the same paths (the quarter car is linear).
        Per segment (as `iri`) the Series is named ``hri_m_per_km``.

    References
    ----------
    .. [1] Sayers, M. W. (1989). Two quarter-car models for defining road roughness: IRI and
       HRI. Transportation Research Record 1215.
    .. [2] ASTM E1926-08 (terminology: HRI, MRI).
    """
    left, right = _overlap(left, right)
    average = left.derive(
        0.5 * (left.elevation + right.elevation),
        step=f"averaged point by point with {right.name or 'the right path'} (HRI)",
    )
    return _named(iri(average, **kwargs), "hri_m_per_km")


def mri(left: Profile, right: Profile, **kwargs):
    """Mean Roughness Index: the mean of the IRIs of two wheel paths over their overlap.

    Parameters
    ----------
    left, right : Profile
        The two wheel paths [m], same `dx`, grids aligned; only their overlap is used.
    **kwargs
        `segment_length`, `speed_kmh`, as for `iri`.

    Returns
    -------
    float or pandas.Series
        MRI [m/km]; per segment (as `iri`) a Series named ``mri_m_per_km``.

    References
    ----------
    .. [1] ASTM E1926-08 (MRI: the average of the IRIs of the two wheel paths).
    """
    left, right = _overlap(left, right)
    return _named(0.5 * (iri(left, **kwargs) + iri(right, **kwargs)), "mri_m_per_km")


def _named(value, name: str):
    return value.rename(name) if isinstance(value, pd.Series) else value
