"""International Roughness Index (ASTM E1926): the Golden Car quarter car run over a profile.

`iri`, `hri`, `mri` (and `iri_summary` etc.: overall and per segment from one run); `iri_filter`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from roadprofile.processing import records
from roadprofile.profile import Profile
from roadprofile.smoothness import exclusions, quartercar

__all__ = [
    "IriSummary",
    "hri",
    "hri_summary",
    "iri",
    "iri_filter",
    "iri_summary",
    "mri",
    "mri_summary",
]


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
        ProVAL reports fixed intervals (it is not restarted per segment). The segments are
        those of `roadprofile.segments.lay`, shared by every per-segment table: from
        ``profile.start`` every `segment_length`, the last, shorter one reported too (as
        ProVAL does) with the IRI of its own length, a rest shorter than 250 mm (or dx)
        joined to the segment before it. A slope sample belongs to the segment that holds
        the centre of its interval.
    speed_kmh : float, default 80.0
        Simulated speed [km/h]. The IRI is defined at 80 km/h; other speeds give the same
        quarter-car statistic at that speed. From 0.1 to 500 km/h
        (`roadprofile.checks.speed`): beyond, the result is numbers, not a ride.

    Returns
    -------
    float or pandas.Series
        The IRI [m/km] (mm/m). With `segment_length`: a Series named ``iri_m_per_km`` with a
        left-closed IntervalIndex ``distance_m`` of the segments' boundaries [m] (the
        first starts at ``profile.start``, the last ends at ``profile.end``). The mean
        weighted by the number of slope samples each segment holds equals the overall IRI;
        weighted by ``index.length`` it does within a sample or so per segment.
        With exclusions (`roadprofile.exclude`), the overall IRI is the mean over the
        included slope samples only (those whose centre lies in no exclusion), and the
        per-segment Series says in ``attrs["excluded"]`` which segments overlap one
        (`roadprofile.exclusions.mark`); the car still runs through them.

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
    is advanced with the exact ST, PR of `quartercar.state_transition` for this dx; the
    IRI is the mean of ``|Z1 - Z3|`` over the ``n - k`` slope samples, times 1000 for m/km.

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
    rectified, k = _rectified(profile, speed_kmh)
    if segment_length is None:
        return overall_mean(profile, rectified, k)
    return _per_segment(profile, rectified, k, segment_length)


def overall_mean(profile: Profile, values: np.ndarray, k: int) -> float:
    """The mean of a slope-sample statistic over the profile's included length.

    Slope sample ``i`` (centred ``k dx / 2`` after profile sample ``i``) counts unless its
    centre lies in an exclusion of `profile` (`roadprofile.exclusions`); NaN
    if every sample is excluded. Without exclusions: the mean of all of them.
    """
    if not exclusions.of(profile):
        return float(values.mean())
    centre = profile.start + (np.arange(values.size) + 0.5 * k) * profile.dx
    kept = values[exclusions.included(profile, centre)]
    return float(kept.mean()) if kept.size else float("nan")


def _rectified(profile: Profile, speed_kmh) -> tuple[np.ndarray, int]:
    """1000 |Z1 - Z3| [m/km] after each slope sample (one run of the car), and the base k."""
    out, k = quartercar.run(profile, speed_kmh=speed_kmh)
    return np.abs(out) * 1000.0, k


def _per_segment(profile: Profile, rectified: np.ndarray, k: int, segment_length) -> pd.Series:
    means, intervals = quartercar.segment_means(profile, rectified, k, segment_length)
    return exclusions.mark(pd.Series(means, index=intervals, name="iri_m_per_km"), profile)


@records("roadprofile.smoothness.iri.iri_filter")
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
    out, k = quartercar.run(profile, speed_kmh=speed_kmh)
    return filtered_slope(profile, out, k, speed_kmh, "IRI", "ASTM E1926 Golden Car")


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
    left, right = exclusions.shared(left, right)
    return _named(iri(_average(left, right), **kwargs), "hri_m_per_km", left)


def _average(left: Profile, right: Profile) -> Profile:
    """The point-by-point average of two wheel paths over their overlap (the HRI's input)."""
    left, right = quartercar.overlap(left, right)
    return left.derive(
        0.5 * (left.elevation + right.elevation),
        step=f"averaged point by point with {right.name or 'the right path'} (HRI)",
    )


def mri(left: Profile, right: Profile, **kwargs):
    """Mean Roughness Index: the mean of the IRIs of two wheel paths over their overlap.

    Parameters
    ----------
    left, right, **kwargs
        As for `hri`.

    Returns
    -------
    float or pandas.Series
        MRI [m/km]; per segment (as `iri`) a Series named ``mri_m_per_km``.

    References
    ----------
    .. [1] ASTM E1926-08 (MRI: the average of the IRIs of the two wheel paths).
    """
    left, right = quartercar.overlap(*exclusions.shared(left, right))
    return _named(_mean(iri(left, **kwargs), iri(right, **kwargs)), "mri_m_per_km", left)


def _mean(a, b):
    """``0.5 (a + b)`` of the IRIs of two paths cut to one grid (`quartercar.overlap`).

    Per segment, their segments are the same (`roadprofile.segments.lay` of one start,
    spacing and length): the mean is that of the values, in the index of `a`, without
    pandas aligning two equal IntervalIndexes (0.1 ms), and the same numbers.
    """
    if not isinstance(a, pd.Series):
        return 0.5 * (a + b)
    if len(a) != len(b):  # cannot be, on one grid: pandas' alignment would hide it
        raise ValueError(f"per-segment IRIs of {len(a)} and {len(b)} segments on one grid")
    return pd.Series(0.5 * (a.to_numpy() + b.to_numpy()), index=a.index, name=a.name)


def _named(value, name: str, profile: Profile):
    """`value` named `name` if a Series, marked with the exclusions of `profile`."""
    if not isinstance(value, pd.Series):
        return value
    value = value.rename(name)
    value.attrs = {}
    return exclusions.mark(value, profile)


def filtered_slope(profile: Profile, out: np.ndarray, k: int, speed_kmh, index: str, car: str):
    """`out`, a quarter car's Z1 - Z3 [m/m] over `profile` (slope base of `k` samples), as a
    Profile: the IRI filter's and the RN filter's output, named after `index` and `car`."""
    return profile.derive(
        out,
        start=profile.start + 0.5 * (k + 1) * profile.dx,
        step=(
            f"{index} filter ({car} at {float(speed_kmh):g} km/h, slope over "
            f"{k} sample(s) = {k * profile.dx:g} m base): Z1 - Z3 in m/m"
        ),
        meta={
            "quantity": f"{index.lower()}filtered_slope",
            "unit": "m/m",
            "speed_kmh": float(speed_kmh),
        },
    )


# -- overall and per segment from one run ----------------------------------------------------
@dataclass(frozen=True)
class IriSummary:
    """A roughness index overall and per segment, from one run of the quarter car.

    Attributes
    ----------
    overall : float
        The index over the whole profile [m/km] (over its included length if it has
        exclusions): what ``rp.iri(profile)`` returns.
    segments : pandas.Series
        The index per segment [m/km]: what ``rp.iri(profile, segment_length=...)`` returns
        (name ``iri_m_per_km``, ``mri_m_per_km`` or ``hri_m_per_km``; left-closed
        IntervalIndex ``distance_m``).
    """

    overall: float
    segments: pd.Series


def iri_summary(
    profile: Profile, *, segment_length: float, speed_kmh: float = 80.0
) -> IriSummary:
    """The IRI overall and per segment from one run of the quarter car [m/km].

    Parameters
    ----------
    profile : Profile
        One wheel path, elevations [m]; at least 11 m long (as for `iri`).
    segment_length : float
        Report length [m] (e.g. 100), as for `iri`.
    speed_kmh : float, default 80.0
        Simulated speed [km/h]; 80 km/h defines the IRI.

    Returns
    -------
    IriSummary
        ``overall`` equal to ``iri(profile)`` and ``segments`` to
        ``iri(profile, segment_length=segment_length)``, bit for bit: both are means of the
        same rectified output, so the car runs once instead of twice.

    Raises
    ------
    ProfileError
        As `iri`.

    References
    ----------
    .. [1] ASTM E1926-08 (2015), Standard Practice for Computing International Roughness
       Index of Roads from Longitudinal Profile Measurements.
    """
    rectified, k = _rectified(profile, speed_kmh)
    segments = _per_segment(profile, rectified, k, segment_length)
    return IriSummary(overall_mean(profile, rectified, k), segments)


def mri_summary(left: Profile, right: Profile, *, segment_length: float, **kwargs) -> IriSummary:
    """The MRI overall and per segment from one run of the quarter car per wheel path [m/km].

    Parameters
    ----------
    left, right : Profile
        The two wheel paths [m], same `dx`, grids aligned; only their overlap is used.
    segment_length : float
        Report length [m], as for `iri`.
    **kwargs
        `speed_kmh`, as for `iri`.

    Returns
    -------
    IriSummary
        Equal, bit for bit, to ``mri(left, right)`` and ``mri(left, right,
        segment_length=segment_length)`` (``segments`` named ``mri_m_per_km``): two runs
        of the car where the two calls make four.

    References
    ----------
    .. [1] ASTM E1926-08 (MRI: the average of the IRIs of the two wheel paths).
    """
    left, right = quartercar.overlap(*exclusions.shared(left, right))
    a = iri_summary(left, segment_length=segment_length, **kwargs)
    b = iri_summary(right, segment_length=segment_length, **kwargs)
    segments = _named(_mean(a.segments, b.segments), "mri_m_per_km", left)
    return IriSummary(0.5 * (a.overall + b.overall), segments)


def hri_summary(left: Profile, right: Profile, *, segment_length: float, **kwargs) -> IriSummary:
    """The HRI overall and per segment from one run of the quarter car [m/km].

    Parameters
    ----------
    left, right, segment_length, **kwargs
        As for `mri_summary`.

    Returns
    -------
    IriSummary
        Equal, bit for bit, to ``hri(left, right)`` and ``hri(left, right,
        segment_length=segment_length)`` (``segments`` named ``hri_m_per_km``).

    References
    ----------
    .. [1] Sayers, M. W. (1989). Two quarter-car models for defining road roughness: IRI and
       HRI. Transportation Research Record 1215.
    """
    left, right = exclusions.shared(left, right)
    average = _average(left, right)
    summary = iri_summary(average, segment_length=segment_length, **kwargs)
    return IriSummary(summary.overall, _named(summary.segments, "hri_m_per_km", average))
