"""Coherence of the left and right wheel tracks of a road: models of gamma(n) in [0, 1].

Here the coherence is the real coherency ``gamma(n) = S_LR(n) / S(n)``: the cross-spectrum
of two parallel tracks over the PSD of either (both have the same PSD S, and the
cross-spectrum of a homogeneous surface seen along parallel lines is real). The
magnitude-squared coherence that ``scipy.signal.coherence`` estimates is ``gamma(n)**2``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from roadprofile.checks import positive
from roadprofile.profile import ProfileError

__all__ = ["MODELS", "AMMON_SURFACES", "isotropic", "ammon", "checked"]

#: Constants (omega_p [rad/m], p, w, a) of Ammon's coherence for the surfaces that Project
#: Chrono's RandomSurfaceTerrain presets with it (``GenerateSurfaceFromPreset``).
AMMON_SURFACES: dict[str, tuple[float, float, float, float]] = {
    "major road, concrete": (0.96, 0.47, 2.0, 0.96),
    "major road, asphaltic concrete": (0.73, 0.45, 2.1, 0.6),
    "main road, asphaltic concrete on pavement": (1.53, 0.45, 2.3, 0.56),
    "main road, asphaltic concrete": (3.3, 0.88, 2.2, 0.97),
    "track, tiled concrete pavement": (0.99, 0.5, 2.0, 0.94),
}


def _frequencies(n: Any) -> np.ndarray:
    n = np.asarray(n, dtype=np.float64)
    if not np.all(np.isfinite(n)) or np.any(n < 0):
        raise ProfileError("n: expected spatial frequencies >= 0 in cycles/m", parameter="n")
    return n


def isotropic(n: Any, track_width: float, w: float = 2.0) -> np.ndarray:
    """Coherence of two parallel tracks of a homogeneous isotropic surface, power-law PSD.

    Parameters
    ----------
    n : array_like
        Spatial frequency [cycles/m].
    track_width : float
        Distance B between the tracks [m].
    w : float
        Waviness of the tracks' PSD ``Gd(n) = Gd(n0) (n/n0)^-w`` (> 0).

    Returns
    -------
    ndarray
        ``gamma(n) = 2^(1 - nu) / Gamma(nu) z^nu K_nu(z)``, ``z = 2 pi n B``, ``nu = w / 2``
        (K the modified Bessel function of the second kind); for ISO 8608's w = 2,
        ``gamma = z K_1(z)``. 1 at n = 0, falling to 0 as n B grows.

    Notes
    -----
    On an isotropic surface the 2-D PSD depends on the wavenumber magnitude only; the 1-D
    PSD of any straight line is then ``S(n) = 2 int_0^inf G(sqrt(n^2 + m^2)) dm`` and the
    cross-spectrum of two lines B apart ``S_LR(n) = 2 int_0^inf G(sqrt(n^2 + m^2))
    cos(2 pi m B) dm`` (Dodds & Robson 1973). A power law ``S ~ n^-w`` comes from
    ``G(kappa) ~ kappa^-(w + 1)``, and the two integrals are Basset's integral of K_nu
    and a Beta integral (DLMF 10.32.11, 5.12.3), whose ratio is the result above. The
    tests integrate the two numerically.

    References
    ----------
    C. J. Dodds, J. D. Robson, "The description of road surface roughness", J. Sound
    Vib. 31(2), 175-183 (1973); DLMF https://dlmf.nist.gov/10.32.E11.
    """
    from scipy import special

    n = _frequencies(n)
    track_width = positive(track_width, "track_width", "distance between the tracks in metres")
    try:
        w = float(w)
    except (TypeError, ValueError) as exc:
        raise ProfileError(f"w: expected a number, got {w!r}", parameter="w") from exc
    if not (np.isfinite(w) and w > 0):
        raise ProfileError(
            f"w: the isotropic coherence needs a PSD falling with n (w > 0), got {w!r}",
            parameter="w",
        )
    nu = 0.5 * w
    z = 2.0 * np.pi * n * track_width
    if nu == 1.0:  # ISO 8608's w = 2: z K_1(z), the fast special case
        with np.errstate(invalid="ignore"):
            return np.clip(np.where(z > 0, z * special.k1(z), 1.0), 0.0, 1.0)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # kve(nu, z) = K_nu(z) e^z: no overflow of z^nu or underflow of K_nu on its own
        log_tail = nu * np.log(z) + np.log(special.kve(nu, z)) - z
        gamma = np.exp((1.0 - nu) * np.log(2.0) - special.gammaln(nu) + log_tail)
    gamma = np.where(z > 0, gamma, 1.0)
    return np.clip(np.nan_to_num(gamma, nan=0.0), 0.0, 1.0)


def ammon(
    n: Any,
    track_width: float,
    surface: str = "major road, asphaltic concrete",
    *,
    omega_p: float | None = None,
    p: float | None = None,
    w: float | None = None,
    a: float | None = None,
) -> np.ndarray:
    """Ammon's parametric coherence of two wheel tracks.

    Parameters
    ----------
    n, track_width
        As for `isotropic`: spatial frequency [cycles/m], distance B between the tracks [m].
    surface : str
        A key of `AMMON_SURFACES`, for the constants not given.
    omega_p, p, w, a : float, optional
        The model's constants: the corner angular frequency [rad/m], the decay exponent,
        the waviness and the exponent of the track width.

    Returns
    -------
    ndarray
        ``gamma(n) = (1 + (2 pi n B^a / omega_p)^w)^-p``, in [0, 1].

    References
    ----------
    D. Ammon, "Problems in road surface modelling", Vehicle System Dynamics 20 (suppl.),
    28-41 (1992), and his book Modellbildung und Systementwicklung in der
    Fahrzeugdynamik (Teubner, 1997); the form and the constants of `AMMON_SURFACES` as
    Project Chrono implements them (``RandomSurfaceTerrain::Coherence`` and
    ``GenerateSurfaceFromPreset``, projectchrono/chrono). The papers themselves were not
    at hand: the model is taken as the coherency gamma (Chrono uses it as a weight in
    [0, 1], blending the right track's random phases with the left's), not its square.
    """
    n = _frequencies(n)
    track_width = positive(track_width, "track_width", "distance between the tracks in metres")
    if surface not in AMMON_SURFACES:
        raise ProfileError(
            f"surface: expected one of {tuple(AMMON_SURFACES)}, got {surface!r}",
            parameter="surface",
        )
    given = {"omega_p": omega_p, "p": p, "w": w, "a": a}
    constants = dict(zip(given, AMMON_SURFACES[surface], strict=True))
    for name, value in given.items():
        if value is not None:
            constants[name] = positive(value, name, f"constant {name} of Ammon's coherence")
    scaled = 2.0 * np.pi * n * track_width ** constants["a"] / constants["omega_p"]
    return (1.0 + scaled ** constants["w"]) ** -constants["p"]


#: Coherence models by name; each takes (n [cycles/m], track_width [m], w) -> gamma(n).
MODELS: dict[str, Callable[[np.ndarray, float, float], np.ndarray]] = {
    "isotropic": isotropic,
    "ammon": lambda n, track_width, w: ammon(n, track_width),
}


def checked(values: Any, n: np.ndarray) -> np.ndarray:
    """`values` of a coherence at `n` as floats in [0, 1], else `ProfileError` on `coherence`."""
    try:
        gamma = np.broadcast_to(np.asarray(values, dtype=np.float64), n.shape)
    except (TypeError, ValueError) as exc:
        raise ProfileError(
            f"coherence: expected numbers in [0, 1], one per frequency ({n.size}), got {values!r}",
            parameter="coherence",
        ) from exc
    bad = ~np.isfinite(gamma) | (gamma < 0) | (gamma > 1)
    if np.any(bad):
        first = int(np.argmax(bad))
        raise ProfileError(
            f"coherence: expected values in [0, 1], got {gamma[first]!r} at "
            f"n = {n[first]:.4g} cycles/m ({int(bad.sum())} of {n.size} frequencies outside)",
            parameter="coherence",
        )
    return np.array(gamma)


def isotropic_on_grid(
    count: int, dx: float, k: np.ndarray, power: np.ndarray, track_width: float
) -> np.ndarray:
    """Isotropic coherence at the harmonics k / (count dx) of any 1-D PSD, numerically.

    Parameters
    ----------
    count, dx : int, float
        The periodic grid: `count` samples every `dx` [m].
    k : ndarray
        FFT-grid indices of the harmonics.
    power : ndarray
        Mean square [m^2] of each harmonic (the PSD integrated over its cell).
    track_width : float
        Distance B between the tracks [m].

    Returns
    -------
    ndarray
        gamma at each harmonic, clipped to [0, 1] (a spectrum that rises with n somewhere,
        as one cut at a band edge does, has no exactly isotropic surface).

    Notes
    -----
    An isotropic surface has one covariance R(r) of the distance r between two points;
    along a track it is the track's autocovariance R(x), and between the tracks it is
    ``R(sqrt(x^2 + B^2))`` (Dodds & Robson 1973). So the cross-spectrum is the Fourier
    transform of the autocovariance read at ``sqrt(x^2 + B^2)``: R comes from `power` by an
    inverse FFT on a grid 8 times finer, is read there linearly, and goes back by an FFT.
    For a power law this is `isotropic` up to the band's edges (a test compares them).
    """
    from scipy import fft

    oversample = 8
    fine = count * oversample
    spectrum = np.zeros(fine // 2 + 1)
    spectrum[k] = 0.5 * fine * power  # irfft: R_j = sum_k P_k cos(2 pi k j / fine)
    covariance = fft.irfft(spectrum, n=fine)
    period = count * dx
    lag = dx * np.minimum(np.arange(count), count - np.arange(count))
    where = np.hypot(lag, track_width) % period
    grid = np.arange(fine + 1) * (period / fine)
    cross = np.interp(where, grid, np.append(covariance, covariance[0]))
    cross_power = (2.0 / count) * fft.rfft(cross).real[k]
    return np.clip(cross_power / power, 0.0, 1.0)
