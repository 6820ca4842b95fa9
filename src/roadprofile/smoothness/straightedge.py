"""The rolling straightedge simulated on a profile: the gap under a straightedge at each position.

`straightedge`: the largest gap at every sample and the stretches where it exceeds a tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from roadprofile import unitsystem
from roadprofile.checks import checked_profile, number, whole_samples
from roadprofile.profile import Profile, ProfileError
from roadprofile.smoothness.stretches import stretch_table

__all__ = ["METHODS", "MIN_SAMPLES", "Straightedge", "straightedge"]

#: Fewest sample intervals a straightedge (or a bump template) may span.
MIN_SAMPLES = 4
_CHUNK = 2048  # windows per vectorised block: bounds the memory to a few MB
_ROUND_OFF_M = 1e-12  # gaps below a picometre are round-off of the chord, not road


@dataclass(frozen=True)
class Straightedge:
    """A rolling straightedge simulation (see `straightedge`).

    Attributes
    ----------
    deviation : pandas.Series
        The largest gap under the straightedge at each position, ``deviation_m`` [m]
        (``deviation_in`` in US units), indexed by the distance of its centre
        ``distance_m`` (``distance_ft``).
    exceedances : pandas.DataFrame
        A row per stretch of road where the gap exceeds `tolerance` (for some position of
        the straightedge): ``start_m``, ``end_m``, ``length_m`` (each sample stands for the
        ``dx`` around it: a run of j samples from the first to the last whose gap exceeds
        it spans their outer edges, ``j * dx``; see `roadprofile.smoothness.stretches`),
        ``max_deviation_m`` (the largest gap there), ``at_m`` (where it is, the first if
        tied), ``filled_m`` (how much of the stretch rests on filled dropouts).
        In US units ``_ft`` for distances and ``max_deviation_in``.
    length : float
        The straightedge as simulated [m]: a whole number of sample intervals.
    tolerance : float
        [m].
    method : str
        ``"rest"`` or ``"ends"``.
    units : str
        ``"si"`` or ``"us"``.
    """

    deviation: pd.Series
    exceedances: pd.DataFrame
    length: float
    tolerance: float
    method: str
    units: str


def _windows(z: np.ndarray, m: int, lo: int, hi: int) -> np.ndarray:
    """Rows ``z[i : i + m + 1]`` for windows ``lo <= i < hi`` (a view, not a copy)."""
    return np.lib.stride_tricks.sliding_window_view(z[lo : hi + m], m + 1)


def _line_ends(win: np.ndarray, side: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contacts at the two ends of each window: (a, b) indices and the whole window as span."""
    rows = win.shape[0]
    m = win.shape[1] - 1
    return np.zeros(rows, dtype=np.intp), np.full(rows, m, dtype=np.intp), win


def _line_rest(win: np.ndarray, side: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contacts of a freestanding straightedge: the upper-hull edge over its centre.

    A straightedge laid on a surface settles on two high points, one on each side of its
    centre of gravity (its midpoint), with every other point under it below the line: the
    edge of the upper convex hull of the window that spans the midpoint. That edge is the
    pair (a left of the centre, b right of it) whose chord is highest at the centre; it is
    found by alternating ``a = argmax over the left half`` given b and ``b = argmax over the
    right half`` given a: each step raises the chord at the centre, and where neither can,
    no point of the window lies above the chord.

    When a high point lies exactly under the midpoint (an even number of intervals), the
    straightedge rocks on it: `side` -1 or +1 puts the centre of gravity just left or right
    of it, and the caller keeps the larger gap of the two tilts.
    """
    rows, width = win.shape
    m = width - 1
    c = m / 2.0 + side * 1e-6
    j = np.arange(width, dtype=float)
    left, right = j <= c, j >= c
    a = np.zeros(rows, dtype=np.intp)
    b = np.full(rows, m, dtype=np.intp)
    rowsel = np.arange(rows)
    for _ in range(4 * width):  # terminates long before; the bound only guards the loop
        zb = win[rowsel, b]
        # height at c of the chord from each left point j to b
        with np.errstate(divide="ignore", invalid="ignore"):
            ha = win + (zb[:, None] - win) * (c - j) / (b[:, None] - j)
        ha = np.where(left & (j[None, :] < b[:, None]), ha, -np.inf)
        new_a = np.argmax(ha, axis=1)
        za = win[rowsel, new_a]
        with np.errstate(divide="ignore", invalid="ignore"):
            hb = za[:, None] + (win - za[:, None]) * (c - new_a[:, None]) / (j - new_a[:, None])
        hb = np.where(right & (j[None, :] > new_a[:, None]), hb, -np.inf)
        new_b = np.argmax(hb, axis=1)
        if np.array_equal(new_a, a) and np.array_equal(new_b, b):
            break
        a, b = new_a, new_b
    return a, b, win


#: name -> how the straightedge meets the profile (see `straightedge`)
_METHODS = {"rest": _line_rest, "ends": _line_ends}
#: The ways of laying the straightedge.
METHODS = tuple(_METHODS)


def gaps_under(z: np.ndarray, m: int, method: str = "rest") -> tuple[np.ndarray, np.ndarray]:
    """Gaps under a straightedge of `m` sample intervals laid on `z` at every sample.

    Parameters
    ----------
    z : ndarray
        Heights [m] at equal spacing.
    m : int
        The straightedge's length in sample intervals (``m + 1`` samples under it).
    method : {"rest", "ends"}
        How it meets the surface (see `straightedge`).

    Returns
    -------
    window : ndarray, shape (len(z) - m,)
        The largest gap under the straightedge laid from sample i to i + m [m] (0 if none).
    point : ndarray, shape (len(z),)
        The largest gap at each sample over all positions of the straightedge [m].
    """
    lay = _METHODS[method]
    n_win = z.size - m
    window = np.zeros(n_win)
    point = np.zeros(z.size)
    j = np.arange(m + 1)
    sides = (-1, 1) if method == "rest" and m % 2 == 0 else (0,)
    for lo in range(0, n_win, _CHUNK):
        hi = min(lo + _CHUNK, n_win)
        win = _windows(z, m, lo, hi)
        gap = np.zeros(win.shape)
        for side in sides:
            a, b, _ = lay(win, side)
            rows = np.arange(win.shape[0])
            za, zb = win[rows, a], win[rows, b]
            slope = (zb - za) / (b - a)
            line = za[:, None] + slope[:, None] * (j[None, :] - a[:, None])
            under = np.where((j >= a[:, None]) & (j <= b[:, None]), line - win, 0.0)
            np.maximum(gap, under, out=gap)
        gap[gap < _ROUND_OFF_M] = 0.0
        window[lo:hi] = gap.max(axis=1)
        for k in range(m + 1):  # the gap at sample i + k of window i, as a maximum per sample
            target = point[lo + k : hi + k]
            np.maximum(target, gap[:, k], out=target)
    return window, point


def base_samples(length, dx: float, name: str) -> int:
    """`length` [m] as a whole number of sample intervals (at least `MIN_SAMPLES`)."""
    try:
        value = float(length)
    except (TypeError, ValueError):
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise ProfileError(
            f"{name}: expected a positive length in metres, got {length!r}",
            parameter=name,
        )
    m = whole_samples(value, dx)
    if m < MIN_SAMPLES:
        raise ProfileError(
            f"{name}: {value:g} m spans {m} sample interval(s) of dx = {dx:g} m; expected at "
            f"least {MIN_SAMPLES} (a longer {name} or a finer profile)",
            parameter=name,
        )
    return m


def straightedge(
    profile: Profile,
    *,
    length: float = 3.0,
    tolerance: float = 0.005,
    method: str = "rest",
    units: str = "si",
) -> Straightedge:
    """The rolling straightedge: the largest gap under a straightedge rolled along the profile.

    Parameters
    ----------
    profile : Profile
        One wheel path, elevations [m]; longer than the straightedge.
    length : float, default 3.0
        The straightedge [m]; simulated as the nearest whole number of sample intervals (at
        least 4). Specifications use 10 ft (3.048 m), 3 m, 12 ft, 16 ft.
    tolerance : float, default 0.005
        Gap [m] above which a stretch of road is listed in ``exceedances``; 0 lists every
        gap. 5 mm in 3 m is a common specification; FHWA FP-96 writes 0.2 in (5.08 mm) in
        10 ft [2]_. Given in metres whatever `units`.
    method : {"rest", "ends"}, default "rest"
        How the straightedge meets the surface. ``"rest"``: laid freely, it rests on the two
        highest points under it (one each side of its midpoint, the upper convex hull of the
        profile under it), and the gap is measured between these two contacts, as the US
        Unified Facilities Guide Specifications define straightedge testing [1]_.
        ``"ends"``: a rolling straightedge carried on its two ends, which touch the profile;
        the gap is the largest distance from that chord down to the profile between them
        (points above the chord count 0).
    units : {"si", "us"}, default "si"
        Units of the result: ``"us"`` gives distances in ft and gaps in inches.

    Returns
    -------
    Straightedge
        ``deviation`` (a Series per position), ``exceedances`` (a DataFrame per stretch above
        `tolerance`), the simulated ``length``, ``tolerance``, ``method``, ``units``.

    Raises
    ------
    ProfileError
        If `profile` is not a Profile or is not longer than the straightedge, or `length`,
        `tolerance`, `method` or `units` is out of range (the message names it).

    Notes
    -----
    At every sample i the straightedge spans samples i to i + m (m = length / dx); its
    deviation is indexed by its centre, ``start + (i + m / 2) dx``. A dip of depth d
    narrower than the straightedge on a flat road gives the deviation d; a flat road or a
    straight grade gives 0. The gap at a sample is the largest over all positions of the
    straightedge, and a stretch in ``exceedances`` runs over the consecutive samples where
    it exceeds `tolerance`. The field procedure steps the straightedge by half its length
    [1]_; the simulation steps it by one sample, so it finds every gap the field test could.

    References
    ----------
    .. [1] Unified Facilities Guide Specifications (UFGS) 02753 and 02749, Concrete
       pavement, "Straightedge Testing": the freestanding (unleveled) straightedge rests on
       the two highest spots covered by its length, and the maximum gap between it and the
       surface between these two points is measured.
    .. [2] FHWA FP-96, Standard Specifications for Construction of Roads and Bridges on
       Federal Highway Projects, section 401: 10 ft straightedge, deviations in excess of
       0.2 in between any two contacts are defective.
    .. [3] ASTM E1703, Standard Test Method for Measuring Rut-Depth of Pavement Surfaces
       Using a Straightedge (the straightedge as a reference line laid on the surface).
    """
    profile = checked_profile(profile)
    units = unitsystem.check_units(units)
    if method not in _METHODS:
        raise ProfileError(
            f"method: expected one of {', '.join(METHODS)}, got {method!r}",
            parameter="method",
        )
    tol = number(tolerance)
    if not math.isfinite(tol) or tol < 0:
        raise ProfileError(
            f"tolerance: expected a gap >= 0 in metres, got {tolerance!r}",
            parameter="tolerance",
        )
    m = base_samples(length, profile.dx, "length")
    if m > profile.n - 1:
        raise ProfileError(
            f"length: the straightedge ({m * profile.dx:g} m) is longer than the profile "
            f"({profile.length:g} m)",
            parameter="length",
        )
    window, point = gaps_under(profile.elevation, m, method)
    centre = profile.start + (np.arange(window.size) + 0.5 * m) * profile.dx
    deviation = pd.Series(window, index=pd.Index(centre, name="distance_m"), name="deviation_m")
    table = stretch_table(profile, profile.distance, point, tol, "max_deviation_m")
    return Straightedge(
        deviation=unitsystem.convert(deviation, units, heights=["deviation_m"]),
        exceedances=unitsystem.convert(table, units, heights=["max_deviation_m"]),
        length=m * profile.dx,
        tolerance=tol,
        method=method,
        units=units,
    )
