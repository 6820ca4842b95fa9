"""The quarter car, written once: the IRI's Golden Car (ASTM E1926) and the RN filter (E1489).

Parameters, ODE, exact discretisation, filter sections; `run` (once per road within
`shared_runs`); `overlap`, `segment_means`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from contextvars import ContextVar
from functools import lru_cache
from types import MappingProxyType

import numpy as np

from roadprofile import checks
from roadprofile.checks import checked_profile, positive, whole_samples
from roadprofile.profile import Profile, ProfileError
from roadprofile.recursion import first_order

__all__ = [
    "BASE_LENGTH_M",
    "CAR_KEYS",
    "GOLDEN_CAR",
    "INIT_LENGTH_M",
    "IRI_REQUIREMENT",
    "IRI_SPEED_KMH",
    "OUTPUT",
    "RUN_DEFAULTS",
    "exact_discretisation",
    "base_samples",
    "moving_average",
    "ode",
    "overlap",
    "parameters",
    "run",
    "modes",
    "sections",
    "segment_means",
    "shared_runs",
    "simulate",
    "speed_ms",
    "state_transition",
]

# The Golden Car of the IRI, per unit sprung mass (WTP-46, ASTM E1926):
# k1 tyre stiffness, k2 suspension stiffness [1/s^2], c damping [1/s], mu unsprung/sprung mass.
GOLDEN_CAR = MappingProxyType({"k1": 653.0, "k2": 63.3, "c": 6.0, "mu": 0.15})
#: The order of a car's parameters in the tuples `ode`, `sections` and `run` work with.
CAR_KEYS = ("k1", "k2", "c", "mu")
IRI_SPEED_KMH = 80.0  # the reference speed that defines the IRI
BASE_LENGTH_M = 0.25  # the 250 mm moving average that stands in for the tyre's envelope
INIT_LENGTH_M = 11.0  # the initial state is the profile's slope over its first 11 m
OUTPUT = np.array([1.0, 0.0, -1.0, 0.0])  # Z1 - Z3: suspension rate in slope units
OUTPUT.flags.writeable = False
#: What `run` says a too-short profile lacks, for the IRI (the Ride Number says its own).
IRI_REQUIREMENT = (
    f"the IRI needs at least {INIT_LENGTH_M:g} m "
    "(its initial state is the slope over the first 11 m, ASTM E1926)"
)
_GOLDEN = tuple(GOLDEN_CAR[key] for key in CAR_KEYS)


# -- the model ---------------------------------------------------------------------------
def parameters(car: Mapping[str, float]) -> tuple[float, float, float, float]:
    """(k1, k2, c, mu) of a car given as a mapping of all four, each checked > 0.

    Parameters
    ----------
    car : mapping
        ``k1``, ``k2`` [1/s^2], ``c`` [1/s], ``mu`` per unit sprung mass (e.g. `GOLDEN_CAR`,
        or a ``collections.ChainMap`` of overrides over a default car).

    Returns
    -------
    tuple of float
        The parameters in the order of `CAR_KEYS`.

    Raises
    ------
    ProfileError
        If a key is unknown or missing, or a value is not a positive number.
    """
    given = dict(car)
    unknown = sorted(set(given) - set(CAR_KEYS))
    if unknown:
        raise ProfileError(
            f"car: unknown parameter(s) {', '.join(unknown)}; expected {CAR_KEYS}",
            parameter="car",
        )
    missing = [key for key in CAR_KEYS if key not in given]
    if missing:
        raise ProfileError(
            f"car: missing parameter(s) {', '.join(missing)}; expected {CAR_KEYS}",
            parameter="car",
        )
    return tuple(positive(given[key], f"car[{key!r}]", "number") for key in CAR_KEYS)


def ode(car: tuple[float, float, float, float] = _GOLDEN) -> tuple[np.ndarray, np.ndarray]:
    """Continuous state-space A, B of a quarter car, states Z1..Z4, input the profile slope.

    Parameters
    ----------
    car : tuple of float, default the Golden Car
        (k1, k2, c, mu) per unit sprung mass, as `parameters` returns them.

    Returns
    -------
    a : ndarray, shape (4, 4)
    b : ndarray, shape (4,)
        ``dZ/dt = A Z + B s`` with Z1, Z2 the body's and Z3, Z4 the wheel's displacement and
        velocity (in slope units at the simulated speed) and s the profile slope.

    References
    ----------
    .. [1] ASTM E1926-08, Standard Practice for Computing International Roughness Index of
       Roads from Longitudinal Profile Measurements, appendix X2 (the computer program).
    """
    k1, k2, c, mu = car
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


def speed_ms(speed_kmh: float) -> float:
    """A simulated speed [km/h], checked by `roadprofile.checks.speed` (0.1-500), in m/s."""
    return checks.speed(speed_kmh) / 3.6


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
    st, pr = exact_discretisation(dx / speed_ms(speed_kmh))
    return st.copy(), pr.copy()


@lru_cache(maxsize=32)
def exact_discretisation(
    dt: float, car: tuple[float, float, float, float] = _GOLDEN
) -> tuple[np.ndarray, np.ndarray]:
    """ST = expm(A dt) and PR (slope held over the step) of a quarter car; read-only, cached.

    Cached: profiles share a few spacings, and expm of a 5x5 costs milliseconds when
    OpenBLAS threads have to wake up on a busy machine. `state_transition` returns copies.
    """
    a, b = ode(car)
    augmented = np.zeros((5, 5))
    augmented[:4, :4] = a
    augmented[:4, 4] = b
    from scipy.linalg import expm

    exact = expm(augmented * dt)
    st, pr = exact[:4, :4], exact[:4, 4]
    st.flags.writeable = pr.flags.writeable = False
    return st, pr


@lru_cache(maxsize=32)
def modes(
    dt: float, car: tuple[float, float, float, float] = _GOLDEN
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The exact discrete quarter car, slope in, Z1 - Z3 out, as independent modes.

    ``expm`` of ``[[A, B], [0, 0]] dt`` gives ST and PR (`exact_discretisation`). In the
    eigenbasis of A, ``A = V diag(s) V^-1``, the system splits into independent modes
    ``q[i] = lam q[i-1] + g u[i]`` with the exact eigenvalue ``lam = exp(s dt)`` of ST, the
    input ``g = V^-1 PR``, and the share ``c q`` of Z1 - Z3 with ``c`` the output row times
    V. A complex-conjugate pair contributes ``2 Re(c q)`` (one mode of the pair is kept,
    weight 2); a real pole (an overdamped mode, possible for other cars than the Golden
    Car, whose two pairs are body bounce and wheel hop) ``c q`` (weight 1).

    Returns
    -------
    lam : numpy.ndarray
        ``exp(s dt)`` of each mode kept, complex.
    gain : numpy.ndarray
        ``c g`` of each mode: the forcing is ``gain u``.
    weight : numpy.ndarray
        2.0 for a pair, 1.0 for a real mode. Read-only, cached.
    """
    a, _ = ode(car)
    poles, vec = np.linalg.eig(a)
    _, pr = exact_discretisation(dt, car)
    gain, share = np.linalg.solve(vec, pr), OUTPUT @ vec
    kept = [j for j, pole in enumerate(poles) if pole.imag >= 0]
    lam = np.exp(poles[kept] * dt)
    cg = share[kept] * gain[kept]
    cg[poles[kept].imag == 0] = cg[poles[kept].imag == 0].real
    weight = np.where(poles[kept].imag > 0, 2.0, 1.0)
    for table in (lam, cg, weight):
        table.flags.writeable = False
    return lam, cg, weight


@lru_cache(maxsize=32)
def sections(
    dt: float, car: tuple[float, float, float, float] = _GOLDEN
) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """The exact discrete quarter car (`modes`) as real 1st/2nd-order filters.

    A complex-conjugate pair is the real 2nd-order filter ``2 Re(c g / (1 - lam z^-1))``,
    a real pole a real 1st-order one. Returns (numerator, denominator) per section, as
    `scipy.signal.lfilter` and `scipy.signal.freqz` take them; well conditioned for small
    dx, where one 4th-order polynomial would not be.
    """
    result = []
    for lam, cg, weight in zip(*modes(dt, car), strict=True):
        if weight == 2.0:
            num = np.array([2.0 * cg.real, -2.0 * (cg * np.conj(lam)).real])
            result.append((num, np.array([1.0, -2.0 * lam.real, abs(lam) ** 2])))
        else:
            result.append((np.array([cg.real]), np.array([1.0, -lam.real])))
    return tuple(result)


# -- running it over a profile -----------------------------------------------------------
def simulate(
    profile: Profile,
    *,
    speed_kmh: float = IRI_SPEED_KMH,
    car: Mapping[str, float] = GOLDEN_CAR,
    base_length: float = BASE_LENGTH_M,
    requirement: str = IRI_REQUIREMENT,
) -> tuple[np.ndarray, int]:
    """Simulate a quarter car over a profile: its output Z1 - Z3 [m/m] after each slope sample.

    The one place the quarter car is simulated; the statistics call it through `run`.

    Parameters
    ----------
    profile : Profile
        One wheel path, elevations [m] at spacing `dx` [m]; at least 11 m long.
    speed_kmh : float, default 80.0
        Simulated speed [km/h].
    car : mapping, default `GOLDEN_CAR`
        All four parameters (``k1``, ``k2`` [1/s^2], ``c`` [1/s], ``mu``), see `parameters`.
    base_length : float, default 0.25
        The moving average [m] applied before the car (the tyre's envelope).
    requirement : str
        What the error says a profile shorter than 11 m lacks (the statistic's name).

    Returns
    -------
    out : numpy.ndarray
        Z1 - Z3 [m/m] after each of the ``n - k`` slope samples.
    k : int
        The base in samples, ``max(1, nint(base_length / dx))``.

    Raises
    ------
    ProfileError
        If `profile` is not a Profile or is shorter than 11 m, or a parameter is out of range.

    Notes
    -----
    ASTM E1926 / WTP-46: the slope over the base, ``s[i] = (y[i+k] - y[i]) / (k dx)`` (the
    slope of the moving average); the state starts at Z1 = Z3 = slope over the first 11 m,
    Z2 = Z4 = 0; it is advanced exactly for a slope held over each step. The recursion is
    linear and time invariant, so it runs as independent modes (`modes`), each a
    first-order recursion run in numpy (`roadprofile.recursion.first_order`): as accurate
    as the plain 4x4 loop with ST and PR (tests/test_recursion.py). The initial state
    (s0, 0, s0, 0) is the car at rest relative to a road of constant slope s0, whose
    output is 0: so running from it equals running from rest on the slopes minus s0.

    References
    ----------
    .. [1] ASTM E1926-08 (2015), Standard Practice for Computing International Roughness
       Index of Roads from Longitudinal Profile Measurements, appendix X2.
    .. [2] ASTM E1489-08 (2013), Standard Practice for Computing Ride Number of Roads from
       Longitudinal Profile Measurements Made by an Inertial Profile Measuring Device.
    """
    profile = checked_profile(profile)
    speed = speed_ms(speed_kmh)
    base_length = positive(base_length, "base_length", "length in metres")
    car = parameters(car)
    s0 = _initial_slope(profile, requirement)
    k = base_samples(base_length, profile.dx)
    z = profile.elevation
    slope = (z[k:] - z[:-k]) / (k * profile.dx)  # = slope of the moving average
    lam, gain, weight = modes(profile.dx / speed, car)
    # each mode q[i] = lam q[i-1] + gain u[i]: the recursion on u, its gain applied after
    # as Re(c q) = Re c Re q - Im c Im q, elementwise (a complex product through BLAS can
    # hand 8,000 samples to threads: milliseconds on a busy machine)
    response = first_order(lam, np.subtract(slope, s0))
    out = np.zeros(slope.size)
    for c, q in zip((weight * gain).tolist(), response, strict=True):
        out += c.real * q.real
        out -= c.imag * q.imag
    return out, k


def base_samples(base_length: float, dx: float) -> int:
    """The moving average's base in samples: ``max(1, nint(base_length / dx))``.

    ASTM E1926 rounds the 250 mm base to the nearest whole number of samples; a spacing
    above 1/6 m gives 1 (no smoothing). The one rule of the base: `simulate` and
    `moving_average` both use it.
    """
    return max(1, whole_samples(base_length, dx))


def moving_average(
    elevation: np.ndarray, dx: float, base_length: float = BASE_LENGTH_M
) -> tuple[np.ndarray, int]:
    """The IRI's smoothing of a profile: the mean of ``k`` consecutive samples, on its grid.

    Parameters
    ----------
    elevation : numpy.ndarray
        Elevations [m] at spacing `dx`.
    dx : float
        Sample spacing [m].
    base_length : float, default 0.25
        The base [m]; ``k = base_samples(base_length, dx)``.

    Returns
    -------
    smoothed : numpy.ndarray
        Same length as `elevation`: sample ``i`` is the mean of the ``k`` samples
        ``i - k//2 ... i - k//2 + k - 1`` (centred on sample ``i`` for odd ``k``, half a
        sample before it for even ``k``), the profile extended by its end values beyond
        its ends. Its differences over ``dx`` are the slopes ``(y[i+k] - y[i]) / (k dx)``
        that `simulate` feeds the Golden Car.
    k : int
        The base in samples.

    References
    ----------
    ASTM E1926-08 (2015), section 8 and appendix X2 (the 250 mm moving average standing
    for the tyre's envelope, and the slope of the smoothed profile).
    """
    from scipy.ndimage import uniform_filter1d

    k = base_samples(base_length, dx)
    z = np.asarray(elevation, dtype=float)
    if k == 1:
        return z.copy(), k
    return uniform_filter1d(z, size=k, mode="nearest"), k


#: The keywords of `simulate` with their defaults, as `run` passes them on.
RUN_DEFAULTS = MappingProxyType(
    {
        "speed_kmh": IRI_SPEED_KMH,
        "car": GOLDEN_CAR,
        "base_length": BASE_LENGTH_M,
        "requirement": IRI_REQUIREMENT,
    }
)
# the runs of the current `shared_runs` block: key -> (the elevations, the run)
_SHARED: ContextVar[dict | None] = ContextVar("quartercar_shared_runs", default=None)


@contextlib.contextmanager
def shared_runs() -> Iterator[None]:
    """A block within which the quarter car runs once per road and set of parameters.

    An analysis that takes the IRI, its segments, the continuous IRI and the localized
    roughness of one wheel path asks `run` four times for the same output; inside this
    block the first call simulates and the others get the same (read-only) arrays. Roads
    are told apart by their samples (the same read-only array, spacing and parameters),
    so a result is never shared between different roads. Blocks nest (the outer one
    holds); the runs are let go at its end.
    """
    if _SHARED.get() is not None:
        yield
        return
    token = _SHARED.set({})
    try:
        yield
    finally:
        _SHARED.reset(token)


def _shared_key(profile, speed_kmh, car, base_length, requirement) -> tuple | None:
    """What identifies a run exactly, or None where the arguments cannot be a key (then
    `simulate` runs and reports their error)."""
    if not isinstance(profile, Profile) or not isinstance(car, Mapping):
        return None
    z = profile.elevation
    try:
        parameters_ = tuple(sorted((str(k), float(v)) for k, v in car.items()))
        return (
            z.__array_interface__["data"][0], z.size, z.strides, profile.dx,
            float(speed_kmh), parameters_, float(base_length), requirement,
        )
    except (TypeError, ValueError):
        return None


def run(profile: Profile, **options) -> tuple[np.ndarray, int]:
    """The quarter car's output over a profile (see `simulate`), once per road in a block.

    The one entry the IRI, MRI/HRI, continuous IRI, localized roughness, the IRI filter and
    the Ride Number call (as ``quartercar.run``). Outside `shared_runs` it simulates every
    time; inside, a road already run with the same parameters gets the same output back
    (read-only). The keywords (`speed_kmh`, `car`, `base_length`, `requirement`), their
    defaults and the returns are `simulate`'s.
    """
    options = {**RUN_DEFAULTS, **options}
    shared = _SHARED.get()
    key = None if shared is None else _shared_key(profile, **options)
    if key is None:
        return simulate(profile, **options)
    if key not in shared:
        out, k = simulate(profile, **options)
        out.flags.writeable = False
        shared[key] = (profile.elevation, (out, k))  # the elevations kept: the key stays theirs
    return shared[key][1]


def _initial_slope(profile: Profile, requirement: str) -> float:
    """The slope over the first 11 m: the initial Z1 = Z3; Z2 = Z4 = 0 (ASTM E1926)."""
    i11 = max(1, whole_samples(INIT_LENGTH_M, profile.dx))
    if i11 > profile.n - 1:
        label = f"profile {profile.name!r}" if profile.name else "profile"
        raise ProfileError(f"{label}: {profile.length:g} m long; {requirement}")
    z = profile.elevation
    return float((z[i11] - z[0]) / (i11 * profile.dx))


# -- what its statistics share -----------------------------------------------------------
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
        Segment length [m]: the segments of `roadprofile.segments.lay`.

    Returns
    -------
    means : numpy.ndarray
        The mean of the slope samples whose centres the segment holds (NaN if none).
    intervals : pandas.IntervalIndex
        Left-closed, named ``distance_m``: the segments' boundaries.
    """
    from roadprofile.segments import lay  # here: segments takes the base length from us

    segments = lay(profile, segment_length)
    index, count = _slope_segments(
        values.size, k, profile.start, profile.dx, segments.length, len(segments)
    )
    total = np.bincount(index, weights=values, minlength=len(segments))
    with np.errstate(invalid="ignore", divide="ignore"):
        means = total / count
    return means, segments.intervals()


@lru_cache(maxsize=16)
def _slope_segments(size: int, k: int, start: float, dx: float, length: float, count: int):
    """(segment of each slope sample, slope samples per segment) of `segment_means`, read-only.

    The same for every statistic of one grid (a file's tracks, its IRI, Ride Number, MRI
    and HRI): made once. A slope sample belongs to the segment that holds its centre.
    """
    from roadprofile.segments import segment_of  # here: segments takes the base length from us

    centre = start + (np.arange(size) + 0.5 * k) * dx
    index = segment_of(centre, start, length, count)
    per_segment = np.bincount(index, minlength=count)
    index.setflags(write=False)
    per_segment.setflags(write=False)
    return index, per_segment


def overlap(left: Profile, right: Profile) -> tuple[Profile, Profile]:
    """The two wheel paths cut to their common distance range on their common grid.

    Parameters
    ----------
    left, right : Profile
        Two wheel paths [m] with the same `dx` whose starts differ by whole samples.

    Returns
    -------
    tuple of Profile
        Both cut to the overlap, with the same start and number of samples (two paths
        that already share them are returned as they are).

    Raises
    ------
    ProfileError
        If the spacings or the grids differ, or the paths do not overlap.
    """
    left, right = checked_profile(left), checked_profile(right)
    if not abs(left.dx - right.dx) <= 1e-9 * abs(right.dx):  # np.isclose's test, on floats
        raise ProfileError(
            f"left, right: expected the same spacing, got dx = {left.dx:g} m and {right.dx:g} m"
        )
    shift = (right.start - left.start) / left.dx
    if abs(shift - round(shift)) > 1e-6:
        raise ProfileError(
            f"left, right: sample grids differ by {(shift % 1) * left.dx:g} m "
            "(starts must differ by a whole number of samples)"
        )
    if left.start == right.start and left.n == right.n:  # the same grid: nothing to cut
        return left, right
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
