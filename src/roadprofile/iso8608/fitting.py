"""ISO 8608 road classes: the class table, the fitted PSD Gd(n0) (n/n0)^-w, the class letter.

`classes` gives the table A-H, `fit` the level (and slope) fitted to a PSD over the band
0.011-2.83 cycles/m with its 95 % interval, `classify` the letter; `model` the fitted form;
`expected_iri` the mean IRI of a Gaussian road of a given spectrum, `gd_from_iri` the reverse.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from roadprofile import checks
from roadprofile.profile import Profile, ProfileError
from roadprofile.spectrum import Spectrum, psd

__all__ = [
    "N0",
    "OMEGA0",
    "W",
    "BAND",
    "CLASS_NAMES",
    "classes",
    "class_gd_n0",
    "class_of",
    "model",
    "fit",
    "classify",
    "Iso8608Fit",
    "FRACTIONS",
    "expected_iri",
    "gd_from_iri",
    "iri_response",
]

#: Reference spatial frequency n0 [cycles/m] (ISO 8608).
N0 = 0.1
#: Reference angular spatial frequency Omega0 [rad/m] (ISO 8608).
OMEGA0 = 1.0
#: Waviness w of the classification, Gd(n) = Gd(n0) (n/n0)^-w (ISO 8608).
W = 2.0
#: Spatial frequency band [cycles/m] of the classification: the octave bands centred on
#: 1/64 ... 2 cycles/m, from 2**-6.5 to 2**1.5 (ISO 8608).
BAND = (0.011, 2.83)
#: The classes, smoothest first.
CLASS_NAMES = ("A", "B", "C", "D", "E", "F", "G", "H")
#: Geometric mean of Gd(n0) of class A [m^3]; each next class is 4 times rougher.
_GD_N0_A = 16e-6
# the band limits are rounded (0.011 for 2**-6.5, 2.83 for 2**1.5): a spectrum reaching
# within 1 % of a limit covers it
_BAND_TOLERANCE = 0.01
#: What `fit` fits: one-third octave (3) or octave (1) band means, or the raw values (None).
FRACTIONS = (3, 1, None)
# confidence level of the intervals
_CONFIDENCE = 0.95
# the window leakage between FFT-grid values: lags considered, and a correlation^2 so small
# that it is left out (a Hann window has 4/9 at one bin, 1/36 at two, then nothing)
_MAX_LAG = 64
_NEGLIGIBLE = 1e-6
_MAX_ITERATIONS = 50
# the mean of a windowed estimate: the window's spectral response on a grid of 1/_PAD bin,
# integrated exactly for the lowest _EXACT_BINS bins over _REACH bins either side, beyond
# that its 1/k^2 tail; a bin whose mean would change by more than _OUTSIDE_SHARE if the
# power law went on below the band is left out (its value says more about the road outside
# the band than inside)
_PAD = 32
_EXACT_BINS = 64
_REACH = 32
_OUTSIDE_SHARE = 0.01
# the detrending of each segment: the polynomial degrees it removes
_DETREND_TERMS = {"constant": 1, "linear": 2, False: 0}


def _class_means() -> np.ndarray:
    return _GD_N0_A * 4.0 ** np.arange(len(CLASS_NAMES))


def _phi_omega0(gd_n0: Any, w: float = W) -> Any:
    # Phi(Omega) = Gd(n) / (2 pi) at n = Omega / (2 pi)  (ISO 8608)
    return model(OMEGA0 / (2.0 * np.pi), gd_n0, w) / (2.0 * np.pi)


def classes():
    """The ISO 8608 road classes A-H and their limits.

    Returns
    -------
    pandas.DataFrame
        Indexed by class letter, with ``gd_n0_lower_m3``, ``gd_n0_mean_m3``,
        ``gd_n0_upper_m3`` (Gd(n0) at n0 = 0.1 cycles/m: A from 0 to 32e-6 m^3, mean
        16e-6, each class a factor 4 above the previous, H unbounded above) and the same
        for ``phi_omega0_*_m3``, Phi(Omega0) at Omega0 = 1 rad/m. The mean is the
        geometric mean of the limits (for A and H, of the limits a regular class would
        have). A class holds ``lower <= Gd(n0) < upper``.

    Notes
    -----
    With w = 2, Phi(Omega0) = Gd(n0) (2 pi n0 / Omega0)^2 / (2 pi) = 0.0628 Gd(n0).
    The standard prints the Phi(Omega0) values rounded to powers of 2 (class A mean
    "1" x 1e-6 m^3 for 1.005e-6).

    References
    ----------
    ISO 8608:2016 and ISO 8608:1995, the table of road classes (degree of roughness
    Gd(n0) and Phi(Omega0) by class).
    """
    import pandas as pd

    mean = _class_means()
    lower = mean / 2.0
    upper = mean * 2.0
    lower[0] = 0.0
    upper[-1] = np.inf
    table = {"gd_n0_lower_m3": lower, "gd_n0_mean_m3": mean, "gd_n0_upper_m3": upper}
    for column, values in list(table.items()):
        table[column.replace("gd_n0", "phi_omega0")] = _phi_omega0(values)
    frame = pd.DataFrame(table, index=pd.Index(CLASS_NAMES, name="class"))
    return frame


def class_gd_n0(road_class: str) -> float:
    """Geometric mean Gd(n0) [m^3] of an ISO 8608 class ("A".."H", any case).

    References
    ----------
    ISO 8608:2016, the table of road classes.
    """
    letter = str(road_class).strip().upper()
    if letter not in CLASS_NAMES:
        raise ProfileError(
            f"road_class: expected one of {', '.join(CLASS_NAMES)}, got {road_class!r}"
        )
    return float(_class_means()[CLASS_NAMES.index(letter)])


def class_of(gd_n0: float) -> str:
    """The ISO 8608 class letter whose limits hold Gd(n0) [m^3] (``lower <= gd_n0 < upper``).

    References
    ----------
    ISO 8608:2016, the table of road classes.
    """
    try:
        value = float(gd_n0)
    except (TypeError, ValueError) as exc:
        raise ProfileError(f"gd_n0: expected a PSD level in m^3, got {gd_n0!r}") from exc
    if not np.isfinite(value) or value <= 0:
        raise ProfileError(f"gd_n0: expected a positive finite PSD level in m^3, got {gd_n0!r}")
    upper = _class_means() * 2.0
    k = int(np.searchsorted(upper, value, side="right"))
    return CLASS_NAMES[min(k, len(CLASS_NAMES) - 1)]


def model(n: Any, gd_n0: float, w: float = W) -> Any:
    """ISO 8608 fitted PSD Gd(n) = Gd(n0) (n / n0)^-w [m^3] at n [cycles/m].

    References
    ----------
    ISO 8608:2016, the fitted PSD of a road profile.
    """
    return gd_n0 * (np.asarray(n, dtype=np.float64) / N0) ** (-w)


@dataclass(frozen=True, eq=False)
class Iso8608Fit:
    """A fit of Gd(n) = Gd(n0) (n/n0)^-w to a measured PSD (see `fit`).

    Attributes
    ----------
    gd_n0 : float
        Fitted Gd(n0) at n0 = 0.1 cycles/m [m^3].
    w : float
        Waviness: fixed (given) or fitted.
    road_class : str
        ISO 8608 class of `gd_n0`.
    gd_n0_ci : tuple of float
        95 % confidence interval of `gd_n0` [m^3].
    w_ci : tuple of float or None
        95 % confidence interval of `w` when fitted, else None.
    band : tuple of float
        Spatial frequency band actually fitted [cycles/m].
    n_points : int
        Number of values fitted: band means, or raw PSD values for ``fraction=None``.
    fraction : int or None
        1 or 3: the octave or one-third octave band means fitted; None: the raw values.
    spectrum : Spectrum
        The spectrum fitted (the raw estimate, before band averaging).
    """

    gd_n0: float
    w: float
    road_class: str
    gd_n0_ci: tuple[float, float]
    w_ci: tuple[float, float] | None
    band: tuple[float, float]
    n_points: int
    fraction: int | None
    spectrum: Spectrum

    @property
    def phi_omega0(self) -> float:
        """Phi(Omega0) [m^3] at Omega0 = 1 rad/m of the fitted line."""
        return float(_phi_omega0(self.gd_n0, self.w))

    def gd(self, n: Any) -> Any:
        """The fitted PSD [m^3] at spatial frequencies `n` [cycles/m]."""
        return model(n, self.gd_n0, self.w)

    def __repr__(self) -> str:
        lo, hi = self.gd_n0_ci
        return (
            f"Iso8608Fit(class {self.road_class}, gd_n0={self.gd_n0:.3g} m^3 "
            f"[{lo:.3g}, {hi:.3g}], w={self.w:.3g}, band={self.band[0]:g}-{self.band[1]:g} "
            f"cycles/m, {self.n_points} points)"
        )


def _check_band(band: Any) -> tuple[float, float]:
    return checks.band(band)


def _spectrum_of(data: Any) -> Spectrum:
    if isinstance(data, Spectrum):
        return data
    if isinstance(data, Profile):
        # grade is not roughness: a linear trend per segment would add (n)^-2 leakage
        return psd(data, detrend="linear")
    raise ProfileError(
        f"profile_or_spectrum: expected a Profile or a Spectrum, got {type(data).__name__}"
    )


def _usable_range(spectrum: Spectrum) -> tuple[float, float]:
    """Lowest and highest spatial frequency [cycles/m] the spectrum resolves."""
    positive = spectrum.n > 0
    if not positive.any():
        raise ProfileError("fit: the spectrum has no frequency above 0 cycles/m")
    if spectrum.fraction is not None:
        lower, upper = spectrum.band_edges()
        return float(lower[positive][0]), float(upper[positive][-1])
    n = spectrum.n[positive]
    if spectrum.dn is not None and n.size > 1:
        # the first bin of a windowed FFT estimate takes in leakage from wavelengths
        # longer than the segment (its main lobe reaches n = 0): start at the second
        return float(n[1]), float(n[-1])
    return float(n[0]), float(n[-1])


def _band_used(spectrum: Spectrum, band: tuple[float, float]) -> tuple[float, float]:
    lo, hi = band
    first, last = _usable_range(spectrum)
    used = (
        lo if first <= lo * (1 + _BAND_TOLERANCE) else first,
        hi if last >= hi * (1 - _BAND_TOLERANCE) else last,
    )
    if used[1] < 2.0 * used[0] * (1 - 1e-9):
        raise ProfileError(
            f"fit: the spectrum covers {first:.4g}-{last:.4g} cycles/m; of the band "
            f"{lo:g}-{hi:g} cycles/m less than one octave remains "
            f"({used[0]:.4g}-{used[1]:.4g}): the profile is too short or too coarse"
        )
    if used != (lo, hi):
        why = []
        if used[0] > lo:
            why.append(f"too short for n < {used[0]:.3g} cycles/m")
        if used[1] < hi:
            why.append(f"too coarse for n > {used[1]:.3g} cycles/m")
        warnings.warn(
            f"ISO 8608 fit: the profile is {' and '.join(why)}; fitting over "
            f"{used[0]:.4g}-{used[1]:.4g} cycles/m instead of {lo:g}-{hi:g}",
            stacklevel=3,
        )
    return used


# -- the scatter of the PSD values ------------------------------------------------------


class _Estimator:
    """How the values of a spectrum made by `roadprofile.psd` scatter on a Gaussian road.

    ``dof`` is the equivalent number of degrees of freedom of one FFT-grid value (a Welch
    average of overlapping periodograms), ``corr2[l]`` the correlation of two values ``l``
    bins apart (leakage through the window), ``nyquist`` the grid index of the Nyquist
    value (a real coefficient, with half the degrees of freedom) or None.

    References
    ----------
    P. D. Welch, IEEE Trans. Audio Electroacoust. 15(2), 70-73 (1967): the variance of an
    average of overlapping windowed periodograms;
    D. B. Percival, A. T. Walden, Spectral Analysis for Physical Applications, Cambridge
    University Press (1993), ch. 6: equivalent degrees of freedom of WOSA estimates, and
    the correlation of a tapered periodogram at neighbouring frequencies.
    """

    def __init__(
        self,
        window: np.ndarray,
        n_segments: int,
        step: int,
        dn: float,
        name: str | None = None,
        detrend: Any = None,
    ):
        size = window.size
        self.window_name, self.detrend, self.size = name, detrend, size
        energy = np.dot(window, window)
        lags = np.arange(1, n_segments)
        shared = np.array(
            [
                np.dot(window[: size - m * step], window[m * step :]) if m * step < size else 0.0
                for m in lags
            ]
        )
        overlap2 = (shared / energy) ** 2
        self.dof = 2.0 * n_segments / (1.0 + 2.0 * np.sum((1.0 - lags / n_segments) * overlap2))
        squared = window**2
        leak = np.abs(np.fft.rfft(squared)[: _MAX_LAG + 1] / squared.sum()) ** 2
        negligible = np.flatnonzero(leak < _NEGLIGIBLE)
        self.corr2 = leak[: negligible[0]] if negligible.size else leak
        self.dn = dn
        self.nyquist = size // 2 if size % 2 == 0 else None

    @property
    def inflation(self) -> float:
        """Variance of a sum of many neighbouring values over that of as many independent ones."""
        return float(1.0 + 2.0 * np.sum(self.corr2[1:]))

    def grid_index(self, n: np.ndarray) -> np.ndarray:
        return np.rint(n / self.dn).astype(np.int64)

    def mean_ratio(
        self, k: np.ndarray, w: float, band: tuple[float, float]
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Mean of the estimate at grid bins `k` over the power law there, and its share
        from below ``band[0]`` were the law to go on there; None if the window is unknown.

        The estimate of one segment at bin k is ``|sum_t g_t z_t|^2`` with ``g`` the window
        times ``exp(-2 pi i k t / N)`` less its projection on the detrended polynomials, so
        its mean over a road of PSD Gd is the integral of Gd against ``|G_k(u)|^2``, the
        spectral response of ``g`` (Percival & Walden, ch. 6: the spectral window of a
        tapered, detrended periodogram). Gd is the power law inside `band` and 0 outside:
        a convex spectrum seen through the window's main lobe reads high by about
        ``w (w + 1) / (6 k^2)`` for a Hann window (11 % at k = 3, 1 % at k = 10).
        """
        if self.window_name is None or self.detrend not in _DETREND_TERMS:
            return None
        lo, hi = band[0] / self.dn, band[1] / self.dn
        within, below = _window_means(self.window_name, self.size, self.detrend, w, lo, hi)
        ratio, share = np.ones(k.size), np.zeros(k.size)
        exact = k < within.size
        ratio[exact], share[exact] = within[k[exact]], below[k[exact]] / (
            within[k[exact]] + below[k[exact]]
        )
        # beyond the exact bins the excess falls off as 1/k^2 (the second moment of the
        # main lobe against the curvature of the power law)
        last = within.size - 1
        ratio[~exact] = 1.0 + (within[last] - 1.0) * (last / k[~exact]) ** 2
        return ratio, share


@lru_cache(maxsize=64)
def _window_means(
    name: str, size: int, detrend: Any, w: float, lo: float, hi: float
) -> tuple[np.ndarray, np.ndarray]:
    """Mean estimate over the power law at bins 0.._EXACT_BINS: from `lo`-`hi` and below."""
    u, response = _spectral_windows(name, size, detrend)
    magnitude = np.abs(u)
    # the power law (|u| / k)^-w over the band, and below it; u = 0 carries no weight
    law = np.where(magnitude > 0, magnitude, np.inf) ** -w
    scale = np.arange(response.shape[0], dtype=np.float64) ** w
    within = scale * (response @ np.where((magnitude >= lo) & (magnitude <= hi), law, 0.0))
    below = scale * (response @ np.where(magnitude < lo, law, 0.0))
    within.flags.writeable = below.flags.writeable = False
    return within, below


@lru_cache(maxsize=8)
def _spectral_windows(name: str, size: int, detrend: Any) -> tuple[np.ndarray, np.ndarray]:
    """``|G_k(u)|^2`` for bins k = 0.._EXACT_BINS on u = -span..span bins by 1/_PAD.

    Scaled so that a flat spectrum gives 1: ``sum over u of |G_k|^2 / (N sum w^2 _PAD)``.
    """
    from scipy import signal

    window = signal.get_window(name, size)
    t = np.arange(size) - 0.5 * (size - 1)
    terms = _DETREND_TERMS[detrend]
    basis = np.linalg.qr(np.vander(t / size, terms, increasing=True))[0] if terms else None
    span = min(_EXACT_BINS + _REACH, size // 2)
    bins = min(_EXACT_BINS, size // 2)
    u = np.arange(-span * _PAD, span * _PAD + 1) / _PAD

    def response(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
        # sum_t x_t exp(-2 pi i u t / N) at u = lo..hi bins by 1/_PAD: a chirp z-transform,
        # without the FFT of _PAD N points a periodogram of a long profile would need
        points = int(round((hi - lo) * _PAD)) + 1
        return signal.zoom_fft(values, [lo, hi], m=points, fs=size, endpoint=True, axis=0)

    k = np.arange(bins + 1)[:, None]
    shifted = response(window, -span, span + bins)  # the window at u + k
    g = shifted[np.arange(u.size) + k * _PAD]
    if basis is not None:
        polys = response(basis, -span, span)  # (grid, terms)
        # projections of window * exp(-2 pi i k t / N) on the polynomials: at u = k
        weights = response(basis * window[:, None], 0, bins)[:: _PAD]
        g -= weights @ polys.T
    out = np.abs(g) ** 2 / (size * np.dot(window, window) * _PAD)
    return u, out


def _estimator(spectrum: Spectrum) -> _Estimator | None:
    """The estimator of a spectrum from `psd` (or its band averages); None when unknown."""
    from scipy import signal

    if spectrum.nperseg is None or spectrum.n_segments is None or not spectrum.segment_length:
        return None
    try:
        window = signal.get_window(spectrum.meta["window"], spectrum.nperseg)
        overlap = float(spectrum.meta["overlap"])
    except (KeyError, TypeError, ValueError):
        return None
    # the segment step as roadprofile.psd sets it
    noverlap = min(int(round(overlap * spectrum.nperseg)), spectrum.nperseg - 1)
    step = spectrum.nperseg - noverlap
    detrend = spectrum.meta.get("detrend")
    return _Estimator(
        window,
        spectrum.n_segments,
        step,
        1.0 / spectrum.segment_length,
        name=spectrum.meta["window"],
        detrend=detrend,
    )


# -- the values fitted ------------------------------------------------------------------


def _inside(n: np.ndarray, band: tuple[float, float]) -> np.ndarray:
    return (n >= band[0] * (1 - 1e-12)) & (n <= band[1] * (1 + 1e-12))


class _BandMeans:
    """The values fitted: means of the PSD estimates in each band of `band`.

    A band mean of Gd(n0) (n/n0)^-w over estimates at n_i has the mean Gd(n0)
    mean(r_i (n_i/n0)^-w), r_i the mean of the estimate at n_i over the power law there
    (`_Estimator.mean_ratio`: the window's leakage; 1 where the estimator is unknown or
    the values are already band means). Each band value sits at the frequency where the
    power law takes that mean: exact for an exact power law seen through the estimator.
    Estimates whose mean leans on the road below ``model_band[0]`` are left out.
    """

    def __init__(
        self,
        spectrum: Spectrum,
        band: tuple[float, float],
        fraction: int | None,
        estimator: _Estimator | None = None,
        model_band: tuple[float, float] | None = None,
        w: float = W,
    ):
        inside = _inside(spectrum.n, band)
        n, gd = spectrum.n[inside], spectrum.gd[inside]
        self._estimator, self._model_band = None, model_band or band
        self._cached: tuple[float, np.ndarray] | None = None  # w and the bin means
        if spectrum.fraction is None:  # FFT-grid values, averaged in bands of `fraction`
            index = np.floor(fraction * np.log2(n) + 0.5).astype(np.int64)
            # a band whose centre lies outside `band` is a sliver at its edge: leave it out
            inner = _inside(2.0 ** (index / fraction), band)
            if estimator is not None:
                means = estimator.mean_ratio(estimator.grid_index(n), w, self._model_band)
                if means is not None:
                    self._estimator = estimator
                    inner &= means[1] <= _OUTSIDE_SHARE
            n, gd, index = n[inner], gd[inner], index[inner]
            _, group = np.unique(index, return_inverse=True)
            bins = None
        else:  # already band values: each is its own band
            group = np.arange(n.size)
            given = spectrum.bin_count
            bins = np.ones(n.size) if given is None else np.asarray(given[inside], float)
        count = np.bincount(group)
        mean_gd = np.bincount(group, weights=gd) / count
        keep = mean_gd[group] > 0  # a band without power has no logarithm
        self._n = n[keep]
        self._group = np.unique(group[keep], return_inverse=True)[1]
        self._count = np.bincount(self._group)
        self._bins = None if bins is None else bins[keep]
        self.y = mean_gd[mean_gd > 0]

    @property
    def size(self) -> int:
        return self.y.size

    def _bin_means(self, w: float) -> np.ndarray:
        """Mean estimate at each value's frequency per unit Gd(n0): r_i (n_i/n0)^-w."""
        if self._cached is not None and self._cached[0] == w:
            return self._cached[1]
        law = (self._n / N0) ** (-w)
        if self._estimator is not None:
            k = self._estimator.grid_index(self._n)
            law = law * self._estimator.mean_ratio(k, w, self._model_band)[0]
        self._cached = (w, law)
        return law

    def log_model(self, w: float) -> np.ndarray:
        """ln of each band's mean per unit Gd(n0), for waviness `w`."""
        return np.log(np.bincount(self._group, weights=self._bin_means(w)) / self._count)

    def x(self, w: float) -> np.ndarray:
        """ln(n/n0) of each band value for waviness `w`: the model is Gd(n0) exp(-w x)."""
        if w == 0:
            return np.bincount(self._group, weights=np.log(self._n / N0)) / self._count
        return -self.log_model(w) / w

    def relative_covariance(self, w: float, estimator: _Estimator) -> np.ndarray:
        """cov(mean_b, mean_c) / (E mean_b E mean_c) of the band means on a power law.

        For Welch values of a Gaussian road: 2/dof per value, and the correlation of values
        ``l`` bins apart through the window's leakage (Percival & Walden, ch. 6).
        """
        corr2 = estimator.corr2
        if self._bins is not None:  # band values: contiguous bins, bands independent
            m = self._bins
            pairs = np.clip(m[:, None] - np.arange(1, corr2.size), 0.0, None) @ corr2[1:]
            return np.diag((2.0 / estimator.dof) * (m + 2.0 * pairs) / m**2)
        mu = self._bin_means(w)
        k = estimator.grid_index(self._n)
        g = self._group
        moments = np.zeros((self.size, self.size))
        np.add.at(moments, (g, g), np.where(k == estimator.nyquist, 2.0, 1.0) * mu**2)
        for lag in range(1, corr2.size):
            j = np.searchsorted(k, k + lag)
            i = np.flatnonzero(j < k.size)
            i = i[k[j[i]] == k[i] + lag]
            pair = corr2[lag] * mu[i] * mu[j[i]]
            np.add.at(moments, (g[i], g[j[i]]), pair)
            np.add.at(moments, (g[j[i]], g[i]), pair)
        total = np.bincount(g, weights=mu)
        return moments * (2.0 / estimator.dof) / np.outer(total, total)


# -- the regressions ---------------------------------------------------------------------


def _z() -> float:
    from scipy import stats

    return float(stats.norm.ppf(0.5 + _CONFIDENCE / 2.0))


def _sandwich_interval(result, exog: np.ndarray, covariance: np.ndarray) -> np.ndarray:
    """Interval of the GLM coefficients for band values of known relative covariance shape.

    The covariance of the coefficients is ``B X' C X B`` (B = (X'X)^-1, the bread of a
    gamma model with log link and unit weights; C the relative covariance of the band
    values on a Gaussian road), times the dispersion the residuals show: the sum of squared
    Pearson residuals over its expectation ``trace(C M)`` (M the residual maker). A road of
    exact amplitudes and random phases (what generators make) scatters several times less
    than a Gaussian one, lack of fit or a non-Gaussian road more; the quantile is Student's
    t on the residual degrees of freedom, as the dispersion is estimated.
    """
    from scipy import stats

    bread = result.normalized_cov_params
    spread = bread @ exog.T @ covariance @ exog @ bread
    residual_maker = np.eye(exog.shape[0]) - exog @ bread @ exog.T
    resid = np.asarray(result.resid_pearson)
    dispersion = (resid @ resid) / np.trace(covariance @ residual_maker)
    dof = max(exog.shape[0] - exog.shape[1], 1)
    quantile = stats.t.ppf(0.5 + _CONFIDENCE / 2.0, dof)
    params = np.asarray(result.params)
    half = quantile * np.sqrt(np.diag(spread) * dispersion)
    return np.column_stack([params - half, params + half])


class _Statsmodels:
    """The statsmodels names the fits use, as ``statsmodels.api`` spells them, each from its
    own public module on first use: ``statsmodels.api`` imports all of statsmodels (0.2 s
    more), and the fits need GLM alone."""

    @property
    def OLS(self):
        from statsmodels.regression.linear_model import OLS

        return OLS

    @property
    def GLM(self):
        from statsmodels.genmod.generalized_linear_model import GLM

        return GLM

    @property
    def families(self):
        from statsmodels.genmod import families

        return families

    @property
    def add_constant(self):
        from statsmodels.tools.tools import add_constant

        return add_constant


def _band_glm(sm, bands: _BandMeans, w: float | None, estimator: _Estimator | None):
    """Gamma GLM, log link, of the band means on ln(n/n0), one equal weight per band.

    Its estimating equations, ``sum_b (y_b / mu_b - 1) x_b = 0``, hold in expectation
    whatever the scatter of the band means: no correction for the mean of a logarithm (which
    would need their distribution: chi-square for a Gaussian road, much narrower for a road
    of exact amplitudes and random phases).
    """
    from statsmodels.tools.sm_exceptions import PerfectSeparationWarning

    family = sm.families.Gamma(link=sm.families.links.Log())
    w_now = W if w is None else w
    with warnings.catch_warnings():
        # an exact power law is a perfect fit, which statsmodels flags: not a problem here
        warnings.simplefilter("ignore", PerfectSeparationWarning)
        result, exog, w_now = _band_iterations(sm, family, bands, w, w_now)
    if estimator is None:  # estimator unknown: the classical interval from the residuals
        interval = result.conf_int(1.0 - _CONFIDENCE)
    else:
        covariance = bands.relative_covariance(w_now, estimator)
        interval = _sandwich_interval(result, exog, covariance)
    return np.asarray(result.params), np.asarray(interval)


def _band_iterations(sm, family, bands: _BandMeans, w: float | None, w_now: float):
    """The GLM of `_band_glm`, iterated on w when it is fitted: (result, exog, w)."""
    start = None
    for _ in range(_MAX_ITERATIONS):
        if w is not None:
            exog = np.ones((bands.size, 1))
            offset = bands.log_model(w)
            # the solution with one parameter is the mean ratio: IRLS starts there
            start = [np.log(np.mean(bands.y / np.exp(offset)))]
            model = sm.GLM(bands.y, exog, family=family, offset=offset)
            result = model.fit(start_params=start, scale="X2")
            break
        # the band frequencies depend (weakly) on w: iterate, each from the last
        exog = sm.add_constant(bands.x(w_now), has_constant="add")
        result = sm.GLM(bands.y, exog, family=family).fit(start_params=start, scale="X2")
        start = result.params
        w_new = float(-result.params[1])
        converged = abs(w_new - w_now) <= 1e-12 * max(1.0, abs(w_now))
        w_now = w_new
        if converged:
            break
    return result, exog, w_now


def _raw_values(spectrum: Spectrum, band: tuple[float, float]):
    """The FFT-grid values (n, gd) in `band` with a PSD above 0."""
    keep = _inside(spectrum.n, band) & (spectrum.gd > 0)
    return spectrum.n[keep], spectrum.gd[keep]


def _gamma_glm(sm, values, w: float | None, estimator: _Estimator | None):
    """Gamma GLM, log link, of raw PSD values (n, gd) on ln(n/n0): level (and slope)."""
    from statsmodels.tools.sm_exceptions import PerfectSeparationWarning

    n, gd = values
    x = np.log(n / N0)
    weights = None
    if estimator is not None:  # the Nyquist value has half the degrees of freedom
        weights = np.where(estimator.grid_index(n) == estimator.nyquist, 0.5, 1.0)
    if w is None:
        exog, offset = sm.add_constant(x, has_constant="add"), None
    else:
        exog, offset = np.ones((x.size, 1)), -w * x
    family = sm.families.Gamma(link=sm.families.links.Log())
    model = sm.GLM(gd, exog, family=family, offset=offset, var_weights=weights)
    with warnings.catch_warnings():
        # an exact power law is a perfect fit, which statsmodels flags: not a problem here
        warnings.simplefilter("ignore", PerfectSeparationWarning)
        result = model.fit(scale="X2")
    # neighbouring values share leakage through the window: widen for their correlation
    inflation = 1.0 if estimator is None else estimator.inflation
    half = _z() * result.bse * np.sqrt(inflation)
    return result.params, np.column_stack([result.params - half, result.params + half])


def fit(
    profile_or_spectrum: Profile | Spectrum,
    *,
    band: tuple[float, float] = BAND,
    w: float | None = W,
    fraction: int | None = 3,
) -> Iso8608Fit:
    """Fit Gd(n) = Gd(n0) (n/n0)^-w to a profile's PSD over an ISO 8608 band.

    With `w` given, the level only; with ``w=None``, level and slope. Two estimators:

    - ``fraction=3`` (default) or ``1``: a gamma GLM with log link (statsmodels) of the
      one-third octave (or octave) band means of the PSD in `band` on ln(n/n0), every band
      one value of equal weight, so that the line is fitted evenly over log n: the level
      of a road that does not follow (n/n0)^-w is that of the line through all its bands,
      not of its short wavelengths alone (the raw FFT grid has half its points in the top
      octave). Its estimating equations hold in expectation whatever the scatter of the
      band means, so no correction for the mean of a logarithm is needed (the old least
      squares of log band means needed one, right only for chi-square scatter, and read
      2-3 % high on roads of exact amplitudes). Each band's model value is the power law
      as the estimator sees it: the mean of a windowed, detrended Welch value is the PSD
      smoothed by the window's spectral response, which lifts a convex power law by about
      ``w (w + 1) / (6 k^2)`` at FFT bin k for a Hann window (6 % at 0.02 cycles/m with
      200 m segments); values that would change by more than 1 % if the power law went on
      below `band` (the lowest bin or two, whose window reaches below it) are left out.
      The 95 % interval uses the covariance of the band values that the estimator implies
      for a Gaussian road (degrees of freedom of the segments, overlap and window, and the
      correlation of neighbouring bands through leakage), scaled by the dispersion the
      residuals show, with Student's t.
    - ``fraction=None``: a Gamma GLM with log link (statsmodels) on the raw PSD values
      in `band`: the maximum likelihood fit, unbiased without a correction and 2-3 times
      more precise if the PSD does follow the power law, but led by the top octave where
      it does not. The exponent enters as an offset ``-w ln(n/n0)`` when `w` is given.
      The dispersion is estimated (Pearson), and the interval widened for the
      correlation of neighbouring values (a factor 1.94 in variance for a Hann window).

    For a spectrum whose estimator is unknown (not made by `roadprofile.psd`), the values
    are taken as they are: no leakage model, and the classical GLM interval. A spectrum of
    band averages is fitted on its band values, without the leakage model.

    Parameters
    ----------
    profile_or_spectrum : Profile or Spectrum
        A profile (its PSD is estimated by `roadprofile.psd` with its defaults but
        ``detrend="linear"``, so that the grade of absolute elevations does not count as
        roughness) or a spectrum. A band-averaged spectrum (``fraction`` set) is fitted
        on its own band values.
    band : (float, float)
        Spatial frequency band [cycles/m]. Where the spectrum does not reach it (a
        profile too short for the low end, or too coarse for the high end), the part
        available is used and a warning says so.
    w : float or None
        Waviness, fixed (2 for the classification); None fits it too.
    fraction : {3, 1, None}
        One-third octave (3) or octave (1) band means fitted, or None for the raw values.

    Returns
    -------
    Iso8608Fit

    Raises
    ------
    ProfileError
        If less than one octave of `band` is available, too few values remain, or an
        argument is invalid.

    References
    ----------
    ISO 8608:2016 (the fitted PSD and the classification of roads);
    P. McCullagh, J. A. Nelder, Generalized Linear Models, 2nd ed., Chapman & Hall (1989),
    ch. 8 and 9: gamma models with log link, quasi-likelihood, dispersion from Pearson's
    statistic;
    D. B. Percival, A. T. Walden, Spectral Analysis for Physical Applications, Cambridge
    University Press (1993), ch. 6: the spectral window (bias) of a tapered periodogram.
    """
    sm = _Statsmodels()

    spectrum = _spectrum_of(profile_or_spectrum)
    band = _check_band(band)
    if fraction not in FRACTIONS:
        raise ProfileError(f"fraction: expected one of {FRACTIONS}, got {fraction!r}")
    if w is not None:
        try:
            w = float(w)
        except (TypeError, ValueError) as exc:
            raise ProfileError(f"w: expected a number or None, got {w!r}") from exc
        if not np.isfinite(w):
            raise ProfileError(f"w: expected a finite number or None, got {w!r}")
    if band[1] < 2.0 * band[0]:
        raise ProfileError(f"band: expected at least one octave, got {band[0]:g}-{band[1]:g}")
    used = _band_used(spectrum, band)
    raw = fraction is None and spectrum.fraction is None
    estimator = _estimator(spectrum)
    values = (
        _raw_values(spectrum, used)
        if raw
        else _BandMeans(spectrum, used, fraction, estimator, band, W if w is None else w)
    )
    count = values[0].size if raw else values.size
    needed = 2 if w is not None else 3
    if count < needed:
        raise ProfileError(
            f"fit: {count} value(s) with a PSD above 0 in {used[0]:.4g}-"
            f"{used[1]:.4g} cycles/m; expected at least {needed}"
        )
    regression = _gamma_glm if raw else _band_glm
    params, interval = regression(sm, values, w, estimator)
    level, (level_lo, level_hi) = params[0], interval[0]
    if w is None:
        w_fit, w_ci = float(-params[1]), (float(-interval[1][1]), float(-interval[1][0]))
    else:
        w_fit, w_ci = w, None
    gd_n0 = float(np.exp(level))
    return Iso8608Fit(
        gd_n0=gd_n0,
        w=float(w_fit),
        road_class=class_of(gd_n0),
        gd_n0_ci=(float(np.exp(level_lo)), float(np.exp(level_hi))),
        w_ci=w_ci,
        band=used,
        n_points=count,
        fraction=fraction if spectrum.fraction is None else spectrum.fraction,
        spectrum=spectrum,
    )


def classify(profile_or_spectrum: Profile | Spectrum, **kwargs: Any) -> str:
    """The ISO 8608 class letter ("A".."H") of a profile or spectrum.

    Keyword arguments go to `fit` (``band``, ``w``, ``fraction``).

    References
    ----------
    ISO 8608:2016, the classification of roads.
    """
    return fit(profile_or_spectrum, **kwargs).road_class


# -- IRI from a spectrum ---------------------------------------------------------------

# Gauss-Legendre nodes per panel of the IRI integral, and the panels: 1/8 octave wide, and
# no wider than 0.25 cycles/m, so the 250 mm average's sin^2(pi n L) is resolved too
_IRI_NODES = 8
_IRI_PANELS_PER_OCTAVE = 8
_IRI_PANEL_WIDTH = 0.25


def iri_response(n: Any, *, dx: float | None = None) -> np.ndarray:
    """Frequency response of the IRI's quarter car: road elevation [m] to Z1 - Z3 [m/m].

    ``|H(n)|`` is the amplitude of the Golden Car's suspension rate over its speed
    (``(zs' - zu') / v``, the quantity whose mean absolute value is the IRI) for a sine of
    unit amplitude and spatial frequency `n` in the profile.

    Parameters
    ----------
    n : array_like
        Spatial frequency [cycles/m], >= 0.
    dx : float, optional
        None (default): the IRI as defined, the continuous Golden Car at 80 km/h on the
        slope of the 250 mm moving average, ``H = G(2 pi i n v) (exp(2 pi i n L) - 1) / L``
        with L = 0.25 m and G the car's response to slope. A spacing [m]: the response of
        `roadprofile.iri`'s exact discrete filter at that spacing (the slope over ``k =
        max(1, nint(0.25 / dx))`` samples, the car advanced exactly for a slope held over
        each step) to a sampled sine, for `n` up to the Nyquist frequency 1/(2 dx).

    Returns
    -------
    numpy.ndarray of complex
        H(n), the shape of `n`.

    References
    ----------
    .. [1] ASTM E1926-08, Standard Practice for Computing International Roughness Index of
       Roads from Longitudinal Profile Measurements (the Golden Car, the 250 mm average).
    .. [2] Sayers, M. W. (1995). On the calculation of International Roughness Index from
       longitudinal road profile. Transportation Research Record 1501 (the IRI's gain as a
       function of wavenumber).
    """
    from roadprofile.smoothness import quartercar

    n = np.asarray(n, dtype=np.float64)
    if not np.isfinite(n).all() or (n < 0).any():
        raise ProfileError("n: expected finite spatial frequencies >= 0 in cycles/m")
    speed = quartercar.IRI_SPEED_KMH / 3.6
    if dx is None:
        a, b = quartercar.ode()
        s = 2j * np.pi * n.ravel() * speed
        rhs = np.broadcast_to(b, (s.size, 4))[..., None].astype(complex)
        state = np.linalg.solve(s[:, None, None] * np.eye(4) - a, rhs)[..., 0]
        car = (state @ quartercar.OUTPUT).reshape(n.shape)
        base = quartercar.BASE_LENGTH_M
        return car * np.expm1(2j * np.pi * n * base) / base
    dx = checks.positive(dx, "dx", "spacing in metres")
    k = max(1, checks.whole_samples(quartercar.BASE_LENGTH_M, dx))
    back = np.exp(-2j * np.pi * n * dx)  # z^-1 on the unit circle
    car = sum(
        (num[0] + num[1] * back) / (den[0] + den[1] * back + den[2] * back**2)
        for num, den in quartercar.sections(dx / speed)
    )
    return car * np.expm1(2j * np.pi * n * k * dx) / (k * dx)


def _positive_array(value: Any, name: str, quantity: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ProfileError(f"{name}: expected {quantity}, got {value!r:.60}") from exc
    if not (np.isfinite(array).all() and (array > 0).all()):
        raise ProfileError(f"{name}: expected positive finite {quantity}, got {value!r:.60}")
    return array


def _finite_array(value: Any, name: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ProfileError(f"{name}: expected a number, got {value!r:.60}") from exc
    if not np.isfinite(array).all():
        raise ProfileError(f"{name}: expected finite numbers, got {value!r:.60}")
    return array


def _iri_nodes(band: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes n [cycles/m] and weights (for dn) over `band`."""
    lo, hi = band
    octaves = np.log2(hi / lo)
    panels = int(np.ceil(octaves * _IRI_PANELS_PER_OCTAVE))
    edges = lo * 2.0 ** np.linspace(0.0, octaves, panels + 1)
    edges = np.union1d(edges, np.arange(lo, hi, _IRI_PANEL_WIDTH))
    edges = np.append(edges[edges < hi * (1 - 1e-12)], hi)
    x, weight = np.polynomial.legendre.leggauss(_IRI_NODES)
    half, mid = np.diff(edges)[:, None] / 2.0, (edges[:-1] + edges[1:])[:, None] / 2.0
    return (mid + half * x).ravel(), (half * weight).ravel()


def _iri_band(band: Any, dx: float | None) -> tuple[float, float]:
    lo, hi = _check_band(band)
    if dx is None:
        return lo, hi
    nyquist = 0.5 / checks.positive(dx, "dx", "spacing in metres")
    if lo >= nyquist:
        raise ProfileError(
            f"band: {lo:g}-{hi:g} cycles/m lies above the Nyquist frequency "
            f"{nyquist:g} cycles/m of dx = {dx:g} m"
        )
    if hi > nyquist * (1 + 1e-9):
        warnings.warn(
            f"expected_iri: dx = {dx:g} m resolves up to {nyquist:g} cycles/m; the band "
            f"{lo:g}-{hi:g} cycles/m is cut to {lo:g}-{nyquist:g} (as synthesize cuts it)",
            stacklevel=3,
        )
    return lo, min(hi, nyquist)


def _iri_per_unit_level(w: np.ndarray, band: tuple[float, float], dx: float | None) -> np.ndarray:
    """Expected IRI [m/km] of Gd(n) = 1 m^3 (n/n0)^-w over `band`, for each w."""
    n, weight = _iri_nodes(band)
    gain2 = np.abs(iri_response(n, dx=dx)) ** 2
    unique, inverse = np.unique(w, return_inverse=True)
    # mean square of Z1 - Z3: integral of |H|^2 Gd dn; the mean of |Z1 - Z3| of a Gaussian
    # process is sqrt(2/pi) times its RMS; 1000 for m/km
    power = ((n / N0)[:, None] ** -unique[None, :] * (weight * gain2)[:, None]).sum(axis=0)
    return 1000.0 * np.sqrt(2.0 / np.pi * power)[inverse].reshape(w.shape)


def _scalar_or_array(value: np.ndarray) -> Any:
    return float(value) if value.ndim == 0 else value


def expected_iri(
    gd_n0: Any, w: Any = W, *, band: tuple[float, float] = BAND, dx: float | None = None
) -> Any:
    """Mean IRI [m/km] of a Gaussian road with PSD Gd(n) = Gd(n0) (n/n0)^-w over `band`.

    The IRI is the mean of ``|Z1 - Z3|``, the Golden Car's suspension rate over its speed
    at 80 km/h; on a stationary Gaussian road that is a Gaussian process, whose mean
    absolute value is ``sqrt(2/pi)`` times its RMS, and its mean square is
    ``integral of |H(n)|^2 Gd(n) dn`` over `band` (H: `iri_response`, the car with the
    250 mm moving average). The integral is evaluated by Gauss-Legendre quadrature over
    1/8-octave panels (relative error below 1e-9).

    Parameters
    ----------
    gd_n0 : float or array_like
        Gd(n0) at n0 = 0.1 cycles/m [m^3], > 0.
    w : float or array_like
        Waviness; broadcast against `gd_n0`.
    band : (float, float)
        Spatial frequency band [cycles/m] of the road's PSD, zero outside. Default: ISO
        8608's 0.011-2.83 cycles/m, the band `roadprofile.synthesize` fills by default. The
        IRI hardly sees beyond it (the Golden Car's gain falls as 1/n^2 above wheel hop and
        the 250 mm average removes 4 cycles/m): for w = 2, carrying the power law on from
        0.001 to 100 cycles/m raises the IRI by less than 0.01 %, so the default also
        holds for a measured road that follows the power law outside the band.
    dx : float, optional
        None (default): the IRI as defined (continuous). A spacing [m]: the mean of what
        `roadprofile.iri` computes on a road sampled at `dx`, whose base is
        ``nint(0.25 / dx)`` samples (0.3 m at dx = 0.1 m) and whose quarter car holds the
        slope over each step: 1.2 % below the definition at 0.1 m, 2 % at 0.25 m, 0.08 %
        at 0.05 m, for w = 2. A band reaching beyond the Nyquist frequency 1/(2 dx) is cut
        there, with a warning, as `roadprofile.synthesize` cuts it.

    Returns
    -------
    float or numpy.ndarray
        Expected IRI [m/km]: a float for scalar inputs, else the broadcast shape.

    Raises
    ------
    ProfileError
        For a `gd_n0` that is not positive and finite, a `w` that is not finite, a band
        that is not ``0 < lower < upper``, or a non-positive `dx`.

    Notes
    -----
    The IRI scales as sqrt(Gd(n0)) at a given w, which `gd_from_iri` inverts. The mean of a
    finite road's IRI scatters about this value (for 1 km made by `roadprofile.synthesize`,
    whose harmonics have exact amplitudes, by about 0.6 %); non-Gaussian roads (heavy
    tails, events) have a lower mean |Z1 - Z3| for the same RMS.

    References
    ----------
    .. [1] ASTM E1926-08 (the IRI: the Golden Car at 80 km/h, the 250 mm average).
    .. [2] ISO 8608:2016 (Gd(n) = Gd(n0) (n/n0)^-w).
    .. [3] Papoulis, A., Pillai, S. U. (2002). Probability, Random Variables and Stochastic
       Processes, 4th ed., McGraw-Hill: the output spectrum |H|^2 S of a linear system, and
       E|X| = sqrt(2/pi) sigma for a zero-mean Gaussian X.
    .. [4] Sayers, M. W. (1995). On the calculation of International Roughness Index from
       longitudinal road profile. Transportation Research Record 1501.
    """
    gd_n0 = _positive_array(gd_n0, "gd_n0", "PSD levels Gd(n0) in m^3")
    w = _finite_array(w, "w")
    gd_n0, w = np.broadcast_arrays(gd_n0, w)
    band = _iri_band(band, dx)
    return _scalar_or_array(np.sqrt(gd_n0) * _iri_per_unit_level(w, band, dx))


def gd_from_iri(
    iri: Any, w: Any = W, *, band: tuple[float, float] = BAND, dx: float | None = None
) -> Any:
    """Gd(n0) [m^3] of the Gaussian road of waviness `w` whose expected IRI is `iri`.

    The inverse of `expected_iri`: the expected IRI is proportional to sqrt(Gd(n0)), so
    ``Gd(n0) = (iri / expected_iri(1, w))^2`` m^3, exactly.

    Parameters
    ----------
    iri : float or array_like
        IRI [m/km], > 0.
    w : float or array_like
        Waviness; broadcast against `iri`.
    band, dx
        As for `expected_iri`.

    Returns
    -------
    float or numpy.ndarray
        Gd(n0) at n0 = 0.1 cycles/m [m^3].

    Raises
    ------
    ProfileError
        For an `iri` that is not positive and finite, or arguments `expected_iri` rejects.

    References
    ----------
    As for `expected_iri`.
    """
    iri = _positive_array(iri, "iri", "IRI values in m/km")
    w = _finite_array(w, "w")
    iri, w = np.broadcast_arrays(iri, w)
    band = _iri_band(band, dx)
    return _scalar_or_array((iri / _iri_per_unit_level(w, band, dx)) ** 2)
