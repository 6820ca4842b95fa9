"""The IRI of a Gaussian road of a given ISO 8608 spectrum, in closed form, and the reverse.

`iri_response` (the Golden Car's gain), `expected_iri` and `gd_from_iri` (a PSD level <-> IRI).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from roadprofile import checks
from roadprofile.iso8608.classtable import BAND, N0, W
from roadprofile.profile import ProfileError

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
        raise ProfileError(
            "n: expected finite spatial frequencies >= 0 in cycles/m", parameter="n"
        )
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


def _array(value: Any, name: str, quantity: str, *, positive: bool) -> np.ndarray:
    """`value` as a float array of finite (and, if `positive`, > 0) `quantity`."""
    array = checks.float_array(value, name, quantity)
    if not (np.isfinite(array).all() and (not positive or (array > 0).all())):
        expected = f"positive finite {quantity}" if positive else f"finite {quantity}"
        raise ProfileError(f"{name}: expected {expected}, got {value!r:.60}", parameter=name)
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
    lo, hi = checks.band(band)
    if dx is None:
        return lo, hi
    nyquist = 0.5 / checks.positive(dx, "dx", "spacing in metres")
    if lo >= nyquist:
        raise ProfileError(
            f"band: {lo:g}-{hi:g} cycles/m lies above the Nyquist frequency "
            f"{nyquist:g} cycles/m of dx = {dx:g} m",
            parameter="band",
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
    tails, events) have a lower mean ``|Z1 - Z3|`` for the same RMS.

    References
    ----------
    .. [1] ASTM E1926-08 (the IRI: the Golden Car at 80 km/h, the 250 mm average).
    .. [2] ISO 8608:2016 (Gd(n) = Gd(n0) (n/n0)^-w).
    .. [3] Papoulis, A., Pillai, S. U. (2002). Probability, Random Variables and Stochastic
       Processes, 4th ed., McGraw-Hill: the output spectrum ``|H|^2 S`` of a linear system,
       and ``E|X| = sqrt(2/pi) sigma`` for a zero-mean Gaussian X.
    .. [4] Sayers, M. W. (1995). On the calculation of International Roughness Index from
       longitudinal road profile. Transportation Research Record 1501.
    """
    gd_n0 = _array(gd_n0, "gd_n0", "PSD levels Gd(n0) in m^3", positive=True)
    w = _array(w, "w", "numbers", positive=False)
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
    iri = _array(iri, "iri", "IRI values in m/km", positive=True)
    w = _array(w, "w", "numbers", positive=False)
    iri, w = np.broadcast_arrays(iri, w)
    band = _iri_band(band, dx)
    return _scalar_or_array((iri / _iri_per_unit_level(w, band, dx)) ** 2)
