"""Displacement power spectral density of a road profile, as ISO 8608 defines it.

`psd` estimates the one-sided PSD Gd(n) [m^3] over spatial frequency n [cycles/m] with
scipy.signal's Welch or periodogram estimator; `Spectrum` holds it, with octave bands.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Iterator, Mapping
from contextvars import ContextVar
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from roadprofile.checks import one_of, positive, refused
from roadprofile.processing import records
from roadprofile.profile import Profile, ProfileError

__all__ = [
    "psd",
    "Spectrum",
    "METHODS",
    "DEFAULT_SEGMENT_LENGTH",
    "OCTAVE_FRACTIONS",
    "welch_at_once",
]

#: Default Welch segment length [m]: a resolution of 0.005 cycles/m, so the ISO 8608 band
#: (from 0.011 cycles/m) has estimates in its lowest octave, and a 1 km profile gives 9
#: half-overlapping segments to average.
DEFAULT_SEGMENT_LENGTH = 200.0

#: Band fractions `Spectrum.octave` accepts: octave (1) and one-third octave (3) bands.
OCTAVE_FRACTIONS = (1, 3)

#: Detrending applied to each segment before windowing (scipy.signal.welch's `detrend`).
DETRENDS = ("constant", "linear", False)


def _as_array(values: Any, what: str) -> np.ndarray:
    try:
        array = np.array(values, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ProfileError(f"Spectrum.{what}: expected numbers, got {values!r:.60}") from exc
    if array.ndim != 1:
        raise ProfileError(f"Spectrum.{what}: expected a 1-D array, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ProfileError(f"Spectrum.{what}: expected finite values, found NaN or infinity")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A one-sided displacement PSD Gd(n), as ISO 8608 reports it.

    Parameters
    ----------
    n : array_like
        Spatial frequencies [cycles/m], >= 0, strictly increasing.
    gd : array_like
        Displacement PSD [m^3] (m^2 per cycle/m), >= 0, one value per `n`.
    dn : float, optional
        Frequency resolution [cycles/m] of an FFT-grid estimate (None for band averages
        or a spectrum given point by point).
    segment_length : float, optional
        Welch segment length [m] (the whole profile for a periodogram).
    nperseg : int, optional
        Samples per segment.
    n_segments : int, optional
        Number of segments averaged.
    fraction : int, optional
        1 or 3 for octave or one-third octave band averages (see `octave`), else None.
    bin_count : array_like of int, optional
        For band averages: how many estimates each band value averages.
    name : str
        Label, usually the profile's name.
    meta : mapping
        How it was estimated (method, window, overlap, detrend, dx of the profile).
    history : iterable of str
        The processing steps that made it: its profile's history, then the estimate
        (see `roadprofile.processing`).

    Notes
    -----
    ``integral of gd over n`` is the variance of the profile [m^2] (Parseval); the angular
    form is ``phi = gd / (2 pi)`` over ``omega = 2 pi n`` [rad/m], as ISO 8608 defines both.

    References
    ----------
    ISO 8608:2016, Mechanical vibration -- Road surface profiles -- Reporting of measured
    data (definitions of Gd(n) and Phi(Omega); reporting in octave bands).
    """

    n: np.ndarray
    gd: np.ndarray
    dn: float | None = None
    segment_length: float | None = None
    nperseg: int | None = None
    n_segments: int | None = None
    fraction: int | None = None
    bin_count: np.ndarray | None = None
    name: str = ""
    meta: Mapping[str, Any] = field(default_factory=dict)
    history: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        n = _as_array(self.n, "n")
        gd = _as_array(self.gd, "gd")
        if n.size != gd.size:
            raise ProfileError(
                f"Spectrum: n and gd must have the same length, got {n.size} and {gd.size}"
            )
        if n.size < 1:
            raise ProfileError("Spectrum: expected at least one frequency, got none")
        if (n < 0).any() or (np.diff(n) <= 0).any():
            raise ProfileError("Spectrum.n: expected frequencies >= 0 in increasing order")
        if (gd < 0).any():
            raise ProfileError("Spectrum.gd: expected a PSD >= 0 [m^3], found negative values")
        if self.fraction is not None and self.fraction not in OCTAVE_FRACTIONS:
            raise ProfileError(f"Spectrum.fraction: expected one of {OCTAVE_FRACTIONS} or None")
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "gd", gd)
        if self.bin_count is not None:
            count = np.array(self.bin_count, dtype=np.int64, copy=True)
            if count.shape != n.shape:
                raise ProfileError("Spectrum.bin_count: expected one count per frequency")
            count.setflags(write=False)
            object.__setattr__(self, "bin_count", count)
        object.__setattr__(self, "meta", MappingProxyType(dict(self.meta)))
        steps = (self.history,) if isinstance(self.history, str) else self.history
        history = tuple(s if isinstance(s, str) else str(s) for s in steps)
        object.__setattr__(self, "history", history)

    def with_history(self, history) -> Spectrum:
        """This spectrum with another `history` (the arrays shared, read-only, not checked
        again)."""
        spectrum = object.__new__(Spectrum)
        spectrum.__dict__.update(self.__dict__)
        steps = (history,) if isinstance(history, str) else history
        object.__setattr__(
            spectrum, "history", tuple(s if isinstance(s, str) else str(s) for s in steps)
        )
        return spectrum

    def __repr__(self) -> str:
        kind = f"1/{self.fraction} octave bands" if self.fraction else "FFT grid"
        label = f"{self.name!r}, " if self.name else ""
        return (
            f"Spectrum({label}{self.n.size} points, {kind}, "
            f"n={self.n[0]:g}..{self.n[-1]:g} cycles/m)"
        )

    @property
    def omega(self) -> np.ndarray:
        """Angular spatial frequency Omega = 2 pi n [rad/m]."""
        return 2.0 * np.pi * self.n

    @property
    def phi(self) -> np.ndarray:
        """Angular-form PSD Phi(Omega) = Gd(n) / (2 pi) [m^3], Omega = 2 pi n (ISO 8608)."""
        return self.gd / (2.0 * np.pi)

    def band_edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits [cycles/m] of each band of a band-averaged spectrum.

        Raises
        ------
        ProfileError
            If this spectrum is not a band average (``fraction`` is None).
        """
        if self.fraction is None:
            raise ProfileError("band_edges: this spectrum is not a band average; use octave()")
        half = 2.0 ** (0.5 / self.fraction)
        return self.n / half, self.n * half

    def to_frame(self):
        """The spectrum as a DataFrame: ``n_cpm``, ``gd_m3``.

        Band averages add ``n_lower_cpm``, ``n_upper_cpm`` and ``bin_count``.
        """
        import pandas as pd

        columns = {"n_cpm": np.array(self.n), "gd_m3": np.array(self.gd)}
        if self.fraction is not None:
            lower, upper = self.band_edges()
            columns |= {"n_lower_cpm": lower, "n_upper_cpm": upper}
            columns["bin_count"] = np.array(self.bin_count)
        return pd.DataFrame(columns)

    @records("roadprofile.Spectrum.octave")
    def octave(self, fraction: int = 3) -> Spectrum:
        """Band averages of Gd over octave or one-third octave bands.

        The band centres are ``2**(k / fraction)`` cycles/m, their limits a factor
        ``2**(1 / (2 fraction))`` either side: the octave bands centred on 1/64 ... 2
        cycles/m tile ISO 8608's range 0.011 (2**-6.5) to 2.83 (2**1.5) cycles/m
        exactly, and so do the 24 one-third octave bands in it. Each band value is the
        mean of the estimates whose frequency lies in ``[lower, upper)``; bands holding no
        estimate are left out, and the frequency 0 is ignored.

        Parameters
        ----------
        fraction : {1, 3}
            1 for octave bands, 3 for one-third octave bands.

        Returns
        -------
        Spectrum
            ``n`` the band centres [cycles/m], ``gd`` the band means [m^3], with
            ``fraction`` and ``bin_count`` set.

        References
        ----------
        ISO 8608:2016 (reporting of PSD values in octave and one-third octave bands).
        """
        if fraction not in OCTAVE_FRACTIONS:
            raise ProfileError(
                f"fraction: expected one of {OCTAVE_FRACTIONS}, got {fraction!r}",
                parameter="fraction",
            )
        keep = self.n > 0
        if not keep.any():
            raise ProfileError("octave: the spectrum has no frequency above 0")
        n, gd = self.n[keep], self.gd[keep]
        # band k holds n with 2**((k - 1/2) / f) <= n < 2**((k + 1/2) / f)
        index = np.floor(fraction * np.log2(n) + 0.5).astype(np.int64)
        bands, first, count = np.unique(index, return_index=True, return_counts=True)
        means = np.add.reduceat(gd, first) / count
        return Spectrum(
            2.0 ** (bands / fraction),
            means,
            segment_length=self.segment_length,
            nperseg=self.nperseg,
            n_segments=self.n_segments,
            fraction=fraction,
            bin_count=count,
            name=self.name,
            meta={**self.meta, "bands": f"1/{fraction} octave"},
            history=(*self.history, f"averaged in 1/{fraction} octave bands"),
        )


# -- estimation -------------------------------------------------------------------------


def _check_profile(profile: Any) -> Profile:
    if not isinstance(profile, Profile):
        raise ProfileError(
            f"profile: expected a roadprofile.Profile, got {type(profile).__name__}",
            parameter="profile",
        )
    return profile


def _nperseg(profile: Profile, segment_length: float | None) -> int:
    extent = profile.n * profile.dx
    if segment_length is None:
        segment_length = min(DEFAULT_SEGMENT_LENGTH, extent / 2.0)
    segment_length = positive(segment_length, "segment_length", "length in metres")
    if segment_length > extent * (1 + 1e-9):
        raise ProfileError(
            f"segment_length: {segment_length:g} m is longer than the profile "
            f"({profile.n} samples x {profile.dx:g} m = {extent:g} m)",
            parameter="segment_length",
        )
    nperseg = min(int(round(segment_length / profile.dx)), profile.n)
    if nperseg < 8:
        raise ProfileError(
            f"segment_length: {segment_length:g} m holds {nperseg} samples at dx="
            f"{profile.dx:g} m; expected at least 8",
            parameter="segment_length",
        )
    return nperseg


def _window(window: Any, nperseg: int) -> np.ndarray:
    try:
        return _named_window(window, nperseg)
    except TypeError:  # an unhashable window (a list): made each time
        return _made_window(window, nperseg)


@functools.lru_cache(maxsize=32)
def _named_window(window: Any, nperseg: int) -> np.ndarray:
    # the same few windows for every estimate of a survey: a read-only array, made once
    taper = _made_window(window, nperseg)
    taper.setflags(write=False)
    return taper


def _made_window(window: Any, nperseg: int) -> np.ndarray:
    from roadprofile.tapers import taper

    expected = "a scipy.signal.get_window name such as 'hann' or 'boxcar'"
    with refused(window, "window", expected):
        return taper(window, nperseg)


# whether `psd`'s Welch estimates of the current `welch_at_once` block run in numpy at once
_AT_ONCE: ContextVar[bool] = ContextVar("spectrum_welch_at_once", default=False)


@contextlib.contextmanager
def welch_at_once() -> Iterator[None]:
    """A block within which `psd`'s Welch estimates are computed in numpy, all at once.

    The segments are one strided view, detrended together (the least-squares line of
    each by its closed form on centred abscissae) and transformed by one ``rfft``, where
    scipy.signal.welch detrends segment by segment (an ``lstsq`` each): 2.7 ms of the
    3.2 ms of an ISO 8608 fit of a 1 km window at 0.25 m, against 0.3 ms. The estimates
    agree with scipy's to 1e-12 relative on every bin within 60 dB of the peak (below,
    both are rounding, within 1e-12 of the peak: tests/test_spectrum_welch.py), not to
    the last bit (the sums run in another order); outside such a block `psd` is
    scipy.signal.welch's, bit for bit. The survey fits its class windows in one.
    """
    token = _AT_ONCE.set(True)
    try:
        yield
    finally:
        _AT_ONCE.reset(token)


def _welch(z, dx, nperseg, window, overlap, detrend):
    if _AT_ONCE.get():
        return _welch_numpy(z, dx, nperseg, window, overlap, detrend)
    from scipy import signal

    noverlap = min(int(round(overlap * nperseg)), nperseg - 1)
    n, gd = signal.welch(
        z,
        fs=1.0 / dx,
        window=_window(window, nperseg),
        nperseg=nperseg,
        noverlap=noverlap,
        detrend=detrend,
        scaling="density",
        return_onesided=True,
    )
    n_segments = 1 + (z.size - nperseg) // (nperseg - noverlap)
    return n, gd, n_segments


def _welch_numpy(z, dx, nperseg, window, overlap, detrend):
    """scipy.signal.welch's estimate (``average="mean"``), in numpy (`welch_at_once`)."""
    noverlap = min(int(round(overlap * nperseg)), nperseg - 1)
    step = nperseg - noverlap
    n_segments = 1 + (z.size - nperseg) // step
    segments = np.lib.stride_tricks.sliding_window_view(z, nperseg)[::step][:n_segments]
    if detrend in ("constant", "linear"):
        segments = segments - segments.mean(axis=1, keepdims=True)
    if detrend == "linear":
        t = np.arange(nperseg, dtype=np.float64) - 0.5 * (nperseg - 1)
        slopes = (segments @ t) / (t @ t)
        segments = segments - slopes[:, None] * t
    taper = _window(window, nperseg)
    spectra = np.fft.rfft(segments * taper, axis=1)
    gd = (spectra.real**2 + spectra.imag**2).mean(axis=0) / ((taper @ taper) / dx)
    gd[1 : gd.size - (nperseg % 2 == 0)] *= 2.0  # one-sided: all but 0 and Nyquist
    return np.fft.rfftfreq(nperseg, dx), gd, n_segments


def _periodogram(z, dx, nperseg, window, overlap, detrend):
    from scipy import signal

    n, gd = signal.periodogram(
        z,
        fs=1.0 / dx,
        window=_window(window, z.size),
        detrend=detrend,
        scaling="density",
        return_onesided=True,
    )
    return n, gd, 1


#: Estimators by name: Welch's averaged periodogram, or one periodogram of the whole profile.
METHODS = {"welch": _welch, "periodogram": _periodogram}


@records()
def psd(
    profile: Profile,
    *,
    method: str = "welch",
    segment_length: float | None = None,
    window: Any = "hann",
    overlap: float = 0.5,
    detrend: str | bool = "constant",
) -> Spectrum:
    """One-sided displacement PSD Gd(n) of a profile [m^3], over n [cycles/m].

    Parameters
    ----------
    profile : Profile
        The road profile (elevations [m] at spacing dx [m]).
    method : {"welch", "periodogram"}
        ``"welch"`` averages the periodograms of overlapping segments
        (scipy.signal.welch); ``"periodogram"`` takes one of the whole profile
        (scipy.signal.periodogram; `segment_length` and `overlap` do not apply).
    segment_length : float, optional
        Welch segment length [m]. Default: ``DEFAULT_SEGMENT_LENGTH`` (200 m, a
        resolution of 0.005 cycles/m reaching into ISO 8608's lowest octave from 0.011
        cycles/m), or half the profile if it is shorter than 400 m (three half-overlapping
        segments). Rounded to whole samples.
    window : str or tuple
        Window, as scipy.signal.get_window takes it (``"hann"``, ``"boxcar"``, ...).
    overlap : float
        Fraction of a segment shared with the next one, 0 <= overlap < 1.
    detrend : {"constant", "linear", False}
        Detrending of each segment before windowing.

    Returns
    -------
    Spectrum
        ``n`` from 0 to the Nyquist frequency 1/(2 dx), ``gd`` with
        ``sum(gd) * dn`` equal to the mean square of the detrended, windowed segments
        (the profile's variance for a boxcar periodogram: Parseval).

    Raises
    ------
    ProfileError
        For an unknown method, window or detrend, an overlap outside [0, 1), or a
        segment longer than the profile or shorter than 8 samples.

    References
    ----------
    ISO 8608:2016 (Gd(n): one-sided, in m^3 per cycle/m);
    P. D. Welch, IEEE Trans. Audio Electroacoust. 15(2), 70-73 (1967).
    """
    profile = _check_profile(profile)
    one_of(method, METHODS, "method")
    one_of(detrend, DETRENDS, "detrend")
    if method == "periodogram":
        if segment_length is not None:
            raise ProfileError(
                "segment_length: not used by method='periodogram' (one segment)",
                parameter="segment_length",
            )
        nperseg = profile.n
    else:
        if not isinstance(overlap, int | float) or not 0 <= overlap < 1:
            raise ProfileError(
                f"overlap: expected a fraction 0 <= overlap < 1, got {overlap!r}",
                parameter="overlap",
            )
        nperseg = _nperseg(profile, segment_length)
    z = np.asarray(profile.elevation)
    n, gd, n_segments = METHODS[method](z, profile.dx, nperseg, window, overlap, detrend)
    return Spectrum(
        n,
        gd,
        dn=1.0 / (nperseg * profile.dx),
        segment_length=nperseg * profile.dx,
        nperseg=nperseg,
        n_segments=n_segments,
        name=profile.name,
        meta={
            "method": method,
            "window": window if isinstance(window, str) else repr(window),
            "overlap": overlap if method == "welch" else 0.0,
            "detrend": detrend,
            "dx": profile.dx,
        },
        history=(*profile.history, _step(method, nperseg * profile.dx, n_segments, window)),
    )


def _step(method: str, segment_length: float, n_segments: int, window) -> str:
    """The history entry of an estimate."""
    if method == "periodogram":
        return f"psd periodogram: one segment of {segment_length:g} m, {window!r} window"
    return (
        f"psd {method}: {n_segments} segment(s) of {segment_length:g} m averaged, "
        f"{window!r} window"
    )
