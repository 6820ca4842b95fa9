"""Statistics of a profile's elevations: moments, roughness heights, Sturges groups, normality.

`describe` returns a frozen `ProfileStats`; `histogram` the counts in Sturges' groups
(or any numpy binning).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from roadprofile.checks import refused
from roadprofile.profile import Profile, ProfileError

__all__ = [
    "NORMALITY_TESTS",
    "ProfileStats",
    "describe",
    "histogram",
    "normal_density",
    "sturges_groups",
]


# The tests come from statsmodels' own modules of them (a few ms), not from
# statsmodels.stats.diagnostic, which imports the whole regression stack (0.1-0.3 s); the
# public names are the same functions (tests/test_startup.py checks it), and the fallback
# keeps a statsmodels that moves them working.
def _normal_ad():
    try:
        from statsmodels.stats._adnorm import normal_ad
    except ImportError:  # pragma: no cover - another statsmodels layout
        from statsmodels.stats.diagnostic import normal_ad
    return normal_ad


def _lilliefors_test():
    try:
        from statsmodels.stats._lilliefors import lilliefors
    except ImportError:  # pragma: no cover - another statsmodels layout
        from statsmodels.stats.diagnostic import lilliefors
    return lilliefors


def _jarque_bera_test():
    from statsmodels.stats.stattools import jarque_bera

    return jarque_bera


def _anderson_darling(z: np.ndarray) -> tuple[float, float]:
    return _normal_ad()(z)


def _lilliefors(z: np.ndarray) -> tuple[float, float]:
    return _lilliefors_test()(z, dist="norm", pvalmethod="table")


def _jarque_bera(z: np.ndarray) -> tuple[float, float]:
    return _jarque_bera_test()(z)[:2]


# name -> (the test's name as reported, function(elevations) -> (statistic, p-value))
_NORMALITY: dict[str, tuple[str, Callable[[np.ndarray], tuple[float, float]]]] = {
    "anderson": ("Anderson-Darling", _anderson_darling),
    "lilliefors": ("Lilliefors", _lilliefors),
    "jarque_bera": ("Jarque-Bera", _jarque_bera),
}
NORMALITY_TESTS = tuple(_NORMALITY)

# to_series() label of each field: lengths get the _m suffix
_SERIES_NAMES = {
    "mean": "mean_m",
    "std": "std_m",
    "rms": "rms_m",
    "ra": "ra_m",
    "peak_to_valley": "peak_to_valley_m",
}


@dataclass(frozen=True)
class ProfileStats:
    """Statistics of a profile's elevations (see `describe` for the definitions).

    Attributes
    ----------
    n : int
        Number of samples.
    mean, std : float
        Mean and sample standard deviation (``ddof=1``) [m].
    skewness, kurtosis : float
        Biased sample skewness and excess kurtosis (0 for a normal distribution) [-].
    rms : float
        Root mean square about zero [m].
    ra : float
        Mean absolute deviation from the mean [m].
    peak_to_valley : float
        Highest minus lowest elevation [m].
    n_groups : int
        Number of groups by Sturges' rule, ``ceil(1 + 3.32 log10(n))``.
    normality_test : str
        Name of the normality test.
    normality_statistic, normality_pvalue : float
        Its statistic and p-value (small: not normal).
    name : str
        The profile's name.
    """

    n: int
    mean: float
    std: float
    skewness: float
    kurtosis: float
    rms: float
    ra: float
    peak_to_valley: float
    n_groups: int
    normality_test: str
    normality_statistic: float
    normality_pvalue: float
    name: str = ""

    def to_series(self):
        """The statistics as a pandas Series, lengths suffixed ``_m``, named after the profile."""
        import pandas as pd

        values = asdict(self)
        name = values.pop("name")
        return pd.Series(
            {_SERIES_NAMES.get(key, key): value for key, value in values.items()},
            name=name,
            dtype=object,
        )


def sturges_groups(n: int) -> int:
    """Number of groups for `n` data by Sturges' rule as the paper writes it.

    Parameters
    ----------
    n : int
        Number of data (>= 1).

    Returns
    -------
    int
        ``ceil(1 + 3.32 * log10(n))``. Rounded up, as ``numpy.histogram(bins="sturges")``
        rounds ``1 + log2(n)``; 3.32 slightly truncates ``1 / log10(2) = 3.3219``, so the
        two counts agree except for `n` just above a power of two, where this is one less.

    References
    ----------
    .. [1] Sturges, H. A. (1926). The choice of a class interval. J. American
       Statistical Association 21(153), 65-66.
    .. [2] The source paper (``seed/000_086f5f0df302ac7e``), section 3:
       ``n = 1 + 3.32 log10(N)``.
    """
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ProfileError(
            f"n: expected a positive whole number of data, got {n!r}",
            parameter="n",
        )
    return math.ceil(1 + 3.32 * math.log10(int(n)))


def _check_profile(profile: Profile) -> np.ndarray:
    if not isinstance(profile, Profile):
        raise ProfileError(
            f"profile: expected a Profile, got {type(profile).__name__}",
            parameter="profile",
        )
    return profile.elevation


def describe(profile: Profile, *, normality: str = "anderson") -> ProfileStats:
    """Statistics of the profile's elevations, as the paper reports them.

    Parameters
    ----------
    profile : Profile
        The (usually detrended) profile; the elevations are taken as they are.
    normality : {"anderson", "lilliefors", "jarque_bera"}, default "anderson"
        Normality test (statsmodels): Anderson-Darling with estimated mean and variance
        (``normal_ad``), Lilliefors (``lilliefors``, table p-values) or Jarque-Bera
        (``stattools.jarque_bera``).

    Returns
    -------
    ProfileStats
        ``mean``; ``std`` with ``ddof=1`` (MATLAB's ``std``, ``numpy.std(z, ddof=1)``);
        ``skewness`` = ``scipy.stats.skew(z)`` (``bias=True``, as MATLAB's ``skewness``);
        ``kurtosis`` = ``scipy.stats.kurtosis(z)``, excess (Fisher, biased; MATLAB's
        ``kurtosis`` minus 3); ``rms`` = ``sqrt(mean(z**2))`` about zero, so
        ``rms**2 = mean**2 + std**2 * (n - 1) / n``; ``ra`` = ``mean(|z - mean|)``;
        ``peak_to_valley`` = ``max - min``; ``n_groups`` from `sturges_groups`.

    Raises
    ------
    ProfileError
        A constant profile (skewness and kurtosis are undefined), an unknown `normality`
        or too few samples for the test (Lilliefors needs 4).

    Notes
    -----
    Profile elevations are strongly correlated from sample to sample, so the normality
    test's p-value (which assumes independent data) overstates the evidence against
    normality; read it as a descriptive measure.

    References
    ----------
    .. [1] The source paper (``seed/000_086f5f0df302ac7e``), section 3: mean, standard
       deviation, skewness and Sturges' groups of the detrended measured profile.
    .. [2] ISO 4287:1997, Geometrical Product Specifications - Surface texture: Ra as
       the arithmetical mean deviation from the mean line.
    .. [3] Stephens, M. A. (1974). EDF statistics for goodness of fit and some
       comparisons. J. American Statistical Association 69(347), 730-737.
    """
    from scipy import stats as sps  # 0.3 s to import: only when described

    z = _check_profile(profile)
    if normality not in _NORMALITY:
        raise ProfileError(
            f"normality: expected one of {', '.join(NORMALITY_TESTS)}, got {normality!r}",
            parameter="normality",
        )
    if np.ptp(z) == 0:
        raise ProfileError(
            f"profile {profile.name!r}: all {z.size} elevations equal {z[0]:g} m; "
            "skewness, kurtosis and the normality test are undefined"
        )
    test_name, test = _NORMALITY[normality]
    try:
        statistic, pvalue = test(z)
    except ValueError as exc:
        raise ProfileError(
            f"normality: {test_name} test on {z.size} samples: {exc}",
            parameter="normality",
        ) from exc
    mean = float(np.mean(z))
    return ProfileStats(
        n=int(z.size),
        mean=mean,
        std=float(np.std(z, ddof=1)),
        skewness=float(sps.skew(z)),
        kurtosis=float(sps.kurtosis(z)),
        rms=float(np.sqrt(np.mean(z**2))),
        ra=float(np.mean(np.abs(z - mean))),
        peak_to_valley=float(np.ptp(z)),
        n_groups=sturges_groups(z.size),
        normality_test=test_name,
        normality_statistic=float(statistic),
        normality_pvalue=float(pvalue),
        name=profile.name,
    )


def histogram(profile: Profile, bins: int | str | np.ndarray = "sturges"):
    """Counts of the elevations in groups.

    Parameters
    ----------
    profile : Profile
        The profile.
    bins : int, str or array_like, default "sturges"
        ``"sturges"``: `sturges_groups` equal groups from the lowest to the highest
        elevation, the same count as ``describe(profile).n_groups``. Anything else is
        passed to ``numpy.histogram`` (a count, edges [m], or a numpy rule name such as
        ``"fd"`` or ``"auto"``; note numpy's own ``"sturges"`` is not reachable here).

    Returns
    -------
    counts : ndarray of int
        Samples per group.
    edges : ndarray
        Group edges [m], one more than `counts`.

    Raises
    ------
    ProfileError
        If numpy rejects `bins`.

    References
    ----------
    .. [1] Sturges, H. A. (1926). The choice of a class interval. J. American
       Statistical Association 21(153), 65-66.
    """
    z = _check_profile(profile)
    if isinstance(bins, str) and bins == "sturges":
        bins = sturges_groups(z.size)
    expected = (
        "'sturges', a number of groups, increasing edges in metres or a numpy.histogram rule"
    )
    with refused(bins, "bins", expected):
        return np.histogram(z, bins=bins)


def normal_density(x: np.ndarray, mean: float, std: float) -> np.ndarray:
    """The normal distribution's density at `x`, in the operations of
    ``scipy.stats.norm.pdf(x, mean, std)``, so the same numbers without importing
    scipy.stats (0.4 s): ``exp(-z^2/2) / sqrt(2 pi) / std``, ``z = (x - mean) / std``.

    The fitted normal curve of the source paper's Fig. 12 (`roadprofile.plot.histogram`).
    """
    z = (np.asarray(x, dtype=float) - mean) / std
    return np.exp(-(z**2) / 2.0) / np.sqrt(2 * np.pi) / std
