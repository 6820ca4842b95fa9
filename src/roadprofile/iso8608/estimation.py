"""The estimator of `roadprofile.psd` on a Gaussian road, and the values the fit takes.

`Estimator` (degrees of freedom, leakage, spectral windows), `BandMeans`, `raw_values`.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from roadprofile.iso8608.classtable import N0, W
from roadprofile.spectrum import Spectrum
from roadprofile.tapers import taper

# the window leakage between FFT-grid values: lags considered, and a correlation^2 so small
# that it is left out (a Hann window has 4/9 at one bin, 1/36 at two, then nothing)
_MAX_LAG = 64
_NEGLIGIBLE = 1e-6
# the mean of a windowed estimate: the window's spectral response on a grid of 1/_PAD bin,
# integrated exactly for the lowest _EXACT_BINS bins over _REACH bins either side, beyond
# that its 1/k^2 tail; a bin whose mean would change by more than _OUTSIDE_SHARE if the
# power law went on below the band is left out (its value says more about the road outside
# the band than inside)
_PAD = 32
_EXACT_BINS = 64
_REACH = 32
# the longest zero-padded FFT `_dft_at` takes (points: 4 MiB a column); above, a chirp
# z-transform
_MAX_PADDED_FFT = 2**18
_OUTSIDE_SHARE = 0.01
# the detrending of each segment: the polynomial degrees it removes
_DETREND_TERMS = {"constant": 1, "linear": 2, False: 0}
# the band layouts of grids up to this many frequencies are cached (64 kB of key each)
_CACHED_GRID = 8192


# -- the scatter of the PSD values ------------------------------------------------------


class Estimator:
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
        self.corr2.flags.writeable = False  # estimators are shared (`estimator_of`)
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
        ratio[exact], share[exact] = (
            within[k[exact]],
            below[k[exact]] / (within[k[exact]] + below[k[exact]]),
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
    window = taper(name, size)
    t = np.arange(size) - 0.5 * (size - 1)
    terms = _DETREND_TERMS[detrend]
    basis = np.linalg.qr(np.vander(t / size, terms, increasing=True))[0] if terms else None
    span = min(_EXACT_BINS + _REACH, size // 2)
    bins = min(_EXACT_BINS, size // 2)
    u = np.arange(-span * _PAD, span * _PAD + 1) / _PAD

    def response(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
        # sum_t x_t exp(-2 pi i u t / N) at u = lo..hi bins by 1/_PAD
        return _dft_at(values, size, lo, hi)

    k = np.arange(bins + 1)[:, None]
    shifted = response(window, -span, span + bins)  # the window at u + k
    g = shifted[np.arange(u.size) + k * _PAD]
    if basis is not None:
        polys = response(basis, -span, span)  # (grid, terms)
        # projections of window * exp(-2 pi i k t / N) on the polynomials: at u = k
        weights = response(basis * window[:, None], 0, bins)[::_PAD]
        g -= weights @ polys.T
    out = np.abs(g) ** 2 / (size * np.dot(window, window) * _PAD)
    return u, out


def _dft_at(values: np.ndarray, size: int, lo: int, hi: int) -> np.ndarray:
    """``sum_t x_t exp(-2 pi i u t / size)`` at ``u = lo .. hi`` by ``1/_PAD`` (rows), for
    each column of `values` (``size`` rows, or a vector).

    The FFT of the ``_PAD size`` points of `values` padded with zeros, at those bins (a
    negative ``u`` is bin ``_PAD size + u _PAD``); for a long window (a periodogram of a
    long profile), where that FFT would be large, a chirp z-transform of just those
    bins (`scipy.signal.zoom_fft`). Both are the same sums, to rounding.
    """
    points = int(round((hi - lo) * _PAD)) + 1
    padded = _PAD * size
    if padded <= _MAX_PADDED_FFT:
        spectrum = np.fft.fft(values, n=padded, axis=0)
        return spectrum[(np.arange(points) + lo * _PAD) % padded]
    from scipy import signal

    return signal.zoom_fft(values, [lo, hi], m=points, fs=size, endpoint=True, axis=0)


def estimator_of(spectrum: Spectrum) -> Estimator | None:
    """The estimator of a spectrum from `psd` (or its band averages); None when unknown.

    One `Estimator` per set of Welch parameters (cached): the windows of a survey share it.
    """
    if spectrum.nperseg is None or spectrum.n_segments is None or not spectrum.segment_length:
        return None
    try:
        key = (
            spectrum.meta["window"],
            spectrum.nperseg,
            spectrum.n_segments,
            float(spectrum.meta["overlap"]),
            spectrum.segment_length,
            spectrum.meta.get("detrend"),
        )
        hash(key)
    except (KeyError, TypeError, ValueError):
        return None
    return _estimator(*key)


@lru_cache(maxsize=64)
def _estimator(window_name, nperseg, n_segments, overlap, segment_length, detrend):
    try:
        window = taper(window_name, nperseg)
    except (TypeError, ValueError):
        return None
    # the segment step as roadprofile.psd sets it
    noverlap = min(int(round(overlap * nperseg)), nperseg - 1)
    step = nperseg - noverlap
    return Estimator(
        window, n_segments, step, 1.0 / segment_length, name=window_name, detrend=detrend
    )


# -- the values fitted ------------------------------------------------------------------


def _dense_rank(ordered: np.ndarray) -> np.ndarray:
    """``np.unique(ordered, return_inverse=True)[1]`` of a non-decreasing array, sort-free."""
    rank = np.zeros(ordered.size, dtype=np.int64)
    np.cumsum(ordered[1:] != ordered[:-1], out=rank[1:])
    return rank


def _inside(n: np.ndarray, band: tuple[float, float]) -> np.ndarray:
    return (n >= band[0] * (1 - 1e-12)) & (n <= band[1] * (1 + 1e-12))


class _Layout:
    """The bands of a set of frequencies: which value goes in which band, and the model of
    each band mean. None of it depends on the PSD values, so the spectra of one grid (the
    windows of a survey) share one layout and its results for each w (`_grid_layout`)."""

    _MEMO_SIZE = 16

    def __init__(self, n, group, estimator, model_band, bins=None):
        self.n, self.group, self.count = n, group, np.bincount(group)
        self.estimator, self.model_band, self.bins = estimator, model_band, bins
        self.size = self.count.size
        self._memo: dict = {}

    def _remember(self, key, make):
        value = self._memo.get(key)
        if value is None:
            value = make()
            value.flags.writeable = False  # shared: read only
            if len(self._memo) >= self._MEMO_SIZE:  # w fitted: a new w every time
                self._memo.clear()
            self._memo[key] = value
        return value

    def bin_means(self, w: float) -> np.ndarray:
        return self._remember(("bin_means", w), lambda: self._bin_means(w))

    def _bin_means(self, w: float) -> np.ndarray:
        law = (self.n / N0) ** (-w)
        if self.estimator is not None:
            k = self.estimator.grid_index(self.n)
            law = law * self.estimator.mean_ratio(k, w, self.model_band)[0]
        return law

    def log_model(self, w: float) -> np.ndarray:
        return self._remember(
            ("log_model", w),
            lambda: np.log(np.bincount(self.group, weights=self.bin_means(w)) / self.count),
        )

    def relative_covariance(self, w: float, estimator: Estimator) -> np.ndarray:
        return self._remember(
            ("covariance", w, estimator), lambda: self._relative_covariance(w, estimator)
        )

    def _relative_covariance(self, w: float, estimator: Estimator) -> np.ndarray:
        corr2 = estimator.corr2
        if self.bins is not None:  # band values: contiguous bins, bands independent
            m = self.bins
            pairs = np.clip(m[:, None] - np.arange(1, corr2.size), 0.0, None) @ corr2[1:]
            return np.diag((2.0 / estimator.dof) * (m + 2.0 * pairs) / m**2)
        mu = self.bin_means(w)
        k = estimator.grid_index(self.n)
        g = self.group
        # every (band, band) cell summed over its pairs of values in one bincount, in the
        # order of the lags (the sums of a sequence of np.add.at, to the last bit)
        cells = [g * self.size + g]
        terms = [np.where(k == estimator.nyquist, 2.0, 1.0) * mu**2]
        for lag in range(1, corr2.size):
            j = np.searchsorted(k, k + lag)
            i = np.flatnonzero(j < k.size)
            i = i[k[j[i]] == k[i] + lag]
            pair = corr2[lag] * mu[i] * mu[j[i]]
            cells += [g[i] * self.size + g[j[i]], g[j[i]] * self.size + g[i]]
            terms += [pair, pair]
        moments = np.bincount(
            np.concatenate(cells), weights=np.concatenate(terms), minlength=self.size**2
        ).reshape(self.size, self.size)
        total = np.bincount(g, weights=mu)
        return moments * (2.0 / estimator.dof) / np.outer(total, total)


@lru_cache(maxsize=32)
def _grid_layout(
    n_bytes: bytes,
    band: tuple[float, float],
    fraction: int,
    estimator: Estimator | None,
    model_band: tuple[float, float],
    w: float,
) -> tuple[np.ndarray, _Layout]:
    """The FFT-grid values of `band` that a band mean takes, and their `_Layout`.

    `n_bytes` are the spectrum's frequencies (``n.tobytes()``); `estimator` is kept in the
    layout only if its window is known (its leakage model then applies).
    """
    frequencies = np.frombuffer(n_bytes, dtype=np.float64)
    selected = _inside(frequencies, band)
    n = frequencies[selected]
    index = np.floor(fraction * np.log2(n) + 0.5).astype(np.int64)
    # a band whose centre lies outside `band` is a sliver at its edge: leave it out
    inner = _inside(2.0 ** (index / fraction), band)
    used = None
    if estimator is not None:
        means = estimator.mean_ratio(estimator.grid_index(n), w, model_band)
        if means is not None:
            used = estimator
            inner &= means[1] <= _OUTSIDE_SHARE
    selected[np.flatnonzero(selected)[~inner]] = False
    selected.flags.writeable = False
    return selected, _Layout(n[inner], _dense_rank(index[inner]), used, model_band)


class BandMeans:
    """The values fitted: means of the PSD estimates in each band of `band`.

    A band mean of Gd(n0) (n/n0)^-w over estimates at n_i has the mean Gd(n0)
    mean(r_i (n_i/n0)^-w), r_i the mean of the estimate at n_i over the power law there
    (`Estimator.mean_ratio`: the window's leakage; 1 where the estimator is unknown or
    the values are already band means). Each band value sits at the frequency where the
    power law takes that mean: exact for an exact power law seen through the estimator.
    Estimates whose mean leans on the road below ``model_band[0]`` are left out.
    """

    def __init__(
        self,
        spectrum: Spectrum,
        band: tuple[float, float],
        fraction: int | None,
        estimator: Estimator | None = None,
        model_band: tuple[float, float] | None = None,
        w: float = W,
    ):
        model_band = model_band or band
        if spectrum.fraction is None:  # FFT-grid values, averaged in bands of `fraction`
            # a grid of at most _CACHED_GRID values (a Welch estimate) shares its layout
            layout_of = (
                _grid_layout if spectrum.n.size <= _CACHED_GRID else _grid_layout.__wrapped__
            )
            selected, layout = layout_of(
                spectrum.n.tobytes(), band, fraction, estimator, model_band, w
            )
            n, gd, group, bins = layout.n, spectrum.gd[selected], layout.group, None
            count = layout.count
        else:  # already band values: each is its own band
            inside = _inside(spectrum.n, band)
            n, gd = spectrum.n[inside], spectrum.gd[inside]
            group, layout = np.arange(n.size), None
            given = spectrum.bin_count
            bins = np.ones(n.size) if given is None else np.asarray(given[inside], float)
            count = np.bincount(group)
        mean_gd = np.bincount(group, weights=gd) / count
        keep = mean_gd[group] > 0  # a band without power has no logarithm
        if layout is None or not keep.all():
            self._layout = _Layout(
                n[keep],
                _dense_rank(group[keep]),
                None if layout is None else layout.estimator,
                model_band,
                None if bins is None else bins[keep],
            )
        else:
            self._layout = layout
        self.y = mean_gd[mean_gd > 0]

    @property
    def size(self) -> int:
        return self.y.size

    def log_model(self, w: float) -> np.ndarray:
        """ln of each band's mean per unit Gd(n0), for waviness `w` (read only)."""
        return self._layout.log_model(w)

    def x(self, w: float) -> np.ndarray:
        """ln(n/n0) of each band value for waviness `w`: the model is Gd(n0) exp(-w x)."""
        layout = self._layout
        if w == 0:
            return np.bincount(layout.group, weights=np.log(layout.n / N0)) / layout.count
        return -self.log_model(w) / w

    def relative_covariance(self, w: float, estimator: Estimator) -> np.ndarray:
        """cov(mean_b, mean_c) / (E mean_b E mean_c) of the band means on a power law.

        For Welch values of a Gaussian road: 2/dof per value, and the correlation of values
        ``l`` bins apart through the window's leakage (Percival & Walden, ch. 6). Read only.
        """
        return self._layout.relative_covariance(w, estimator)


def raw_values(spectrum: Spectrum, band: tuple[float, float]):
    """The FFT-grid values (n, gd) in `band` with a PSD above 0."""
    keep = _inside(spectrum.n, band) & (spectrum.gd > 0)
    return spectrum.n[keep], spectrum.gd[keep]
