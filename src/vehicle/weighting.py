"""ISO 2631-1:1997 frequency weightings: analytic (Annex A), digital IIR, and applied to a record.

`weighting_response` (the analytic H(j 2 pi f)), `weighting_filter` (its bilinear-transform
sections) and `weighted_acceleration` (a_w(t) by either); `WEIGHTINGS` holds the parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from roadprofile import checks
from roadprofile.profile import ProfileError
from vehicle.records import acceleration_samples, sampling_frequency


@dataclass(frozen=True)
class Weighting:
    """Parameters of one frequency weighting, ISO 2631-1:1997 Annex A and ISO 8041.

    Corner frequencies in Hz; ``math.inf`` marks a factor the weighting does not have.
    Uses: "k" vertical (z) seated, standing, recumbent; "d" horizontal (x, y); "c" seat
    back (x); "e" rotational; "j" under the head, recumbent (x); "f" motion sickness (z);
    "b" vertical in rail vehicles (ISO 2631-4).
    The band-limiting quality factors Q1 = Q2 = 1/sqrt(2) are common to all weightings.
    """

    f1: float  # band-limiting high-pass corner [Hz]
    f2: float  # band-limiting low-pass corner [Hz]
    f3: float  # acceleration-velocity transition, numerator corner [Hz]
    f4: float  # acceleration-velocity transition, denominator corner [Hz]
    q4: float
    f5: float  # upward step, numerator corner [Hz]
    q5: float
    f6: float  # upward step, denominator corner [Hz]
    q6: float
    k: float  # gain


_INF = math.inf
_Q_BAND = 1.0 / math.sqrt(2.0)  # Q1 = Q2 (Butterworth band limits)

# ISO 2631-1:1997 Annex A and the parameter table of ISO 8041:2005; "b" is ISO 2631-4:2001.
# fmt: off
WEIGHTINGS = {
    #              f1    f2     f3    f4    Q4    f5      Q5    f6    Q6    K
    "k": Weighting(0.4,  100.0, 12.5, 12.5, 0.63, 2.37,   0.91, 3.35, 0.91, 1.0),    # z, vertical
    "d": Weighting(0.4,  100.0, 2.0,  2.0,  0.63, _INF,   1.0,  _INF, 1.0,  1.0),    # x, y
    "c": Weighting(0.4,  100.0, 8.0,  8.0,  0.63, _INF,   1.0,  _INF, 1.0,  1.0),    # seat back
    "e": Weighting(0.4,  100.0, 1.0,  1.0,  0.63, _INF,   1.0,  _INF, 1.0,  1.0),    # rotational
    "j": Weighting(0.4,  100.0, _INF, _INF, 1.0,  3.75,   0.91, 5.32, 0.91, 1.0),    # head
    "f": Weighting(0.08, 0.63,  _INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),    # sickness
    "b": Weighting(0.4,  100.0, 16.0, 16.0, 0.55, 2.5,    0.9,  4.0,  0.95, 1.024),  # rail, z
}
# fmt: on

_TIME_ALIAS_DECAY = math.log(1e9)  # fft padding: impulse response down to 1e-9 of its scale


def weighting_response(freq_hz, weighting="k"):
    """Complex frequency response H(j 2 pi f) of an ISO 2631-1 frequency weighting.

    The product of the band-limiting high- and low-pass, the acceleration-velocity
    transition and the upward step, times the gain K, evaluated at ``s = j 2 pi f``.

    Parameters
    ----------
    freq_hz : float or array_like
        Frequencies [Hz], finite and >= 0.
    weighting : str
        A key of :data:`WEIGHTINGS` ("k", "d", "c", "e", "j", "f", "b"), or "Wk" etc.

    Returns
    -------
    complex or numpy.ndarray of complex
        H at each frequency [dimensionless], the shape of ``freq_hz``.

    References
    ----------
    ISO 2631-1:1997, Annex A (analytic definition of the weightings); ISO 8041:2005
    (the same parameters, for instruments).
    """
    _, w = resolve_weighting(weighting)
    freq = _frequencies(freq_hz)
    u1 = freq / w.f1
    # numerator: high-pass (s/w1)^2 = -(f/f1)^2 and the a-v transition's 1 + s/w3
    numerator = -w.k * u1 * u1 * _linear(freq, w.f3)
    denominator = (
        _quadratic(freq, w.f1, _Q_BAND)
        * _quadratic(freq, w.f2, _Q_BAND)
        * _quadratic(freq, w.f4, w.q4)
    )
    if math.isfinite(w.f5):  # upward step
        numerator = numerator * (w.f5 / w.f6) ** 2 * _quadratic(freq, w.f5, w.q5)
        denominator = denominator * _quadratic(freq, w.f6, w.q6)
    response = numerator / denominator
    return complex(response) if np.ndim(freq_hz) == 0 else response


def weighting_filter(fs, weighting="k"):
    """Digital IIR realisation of an ISO 2631-1 weighting, as second-order sections.

    Each factor of the analytic weighting is mapped by the bilinear transform with its
    corner frequencies prewarped (``2 fs tan(pi f / fs)``), so the digital response is
    exact at the corners. A band-limiting low-pass corner at or above the Nyquist frequency
    ``fs / 2`` cannot be represented; it is left out (below ``fs / 10`` its gain differs
    from 1 by less than 0.1 %).

    Accuracy of ``|H|`` against :func:`weighting_response` (measured for every weighting
    at fs = 200 Hz to 10 kHz, 10 Hz and up for Wf, at frequencies up to the low-pass corner
    f2): within 1 % below ``fs / 20`` and within 3.5 % below ``fs / 10`` (at lower fs up to
    1.1 % and 4.5 %). The frequency-warping error grows as ``(pi f / fs)^2 / 3`` per unit
    of log-slope, to about 20 % near ``fs / 4``. The phase is warped too, which matters for
    the peak and VDV of broadband signals at low ``fs``: use ``method="fft"`` of
    :func:`weighted_acceleration` for the exact weighting.

    Parameters
    ----------
    fs : float
        Sampling frequency [Hz], > 0 and above twice the highest corner other than f2.
    weighting : str
        A key of :data:`WEIGHTINGS`.

    Returns
    -------
    numpy.ndarray, shape (n_sections, 6)
        Second-order sections for :func:`scipy.signal.sosfilt`.

    References
    ----------
    ISO 2631-1:1997, Annex A; ISO 8041:2005 (weighting filters of measuring instruments).
    """
    fs = sampling_frequency(fs)
    name, w = resolve_weighting(weighting)
    nyquist = fs / 2.0
    inner = [f for f in (w.f1, w.f3, w.f4, w.f5, w.f6) if math.isfinite(f)]
    if max(inner) >= nyquist:
        raise ProfileError(
            f"fs: {fs:g} Hz is too low for weighting W{name}: expected more than "
            f"{2 * max(inner):g} Hz (twice its highest corner, {max(inner):g} Hz)",
            parameter="fs",
        )

    def prewarp(f_hz):
        return 2.0 * fs * math.tan(math.pi * f_hz / fs)

    zeros, poles, gain = _analog_zpk(w, prewarp, band_limit=w.f2 < nyquist)
    from scipy import signal  # here: the module loads without scipy (the report's figures)

    zd, pd_, kd = signal.bilinear_zpk(zeros, poles, gain, fs)
    return signal.zpk2sos(zd, pd_, kd)


def weighted_acceleration(acceleration, fs, *, weighting="k", method="fft"):
    """Frequency-weighted acceleration a_w(t) of a record [m/s^2].

    The record is taken to start from rest (zero before its first sample), as an
    instrument switched on at t = 0; remove a constant offset such as gravity first, or the
    high-pass answers it with a start transient.

    Parameters
    ----------
    acceleration : array_like or pandas.Series
        Unweighted acceleration samples [m/s^2], 1-D, finite, at spacing ``1 / fs``.
    fs : float
        Sampling frequency [Hz], > 0.
    weighting : str
        A key of :data:`WEIGHTINGS`.
    method : {"fft", "iir"}
        "fft" (default): multiply the zero-padded spectrum by the analytic
        :func:`weighting_response`, exact at every frequency below ``fs / 2`` (the padding
        keeps the wrap-around of the impulse response below 1e-9). "iir": run the
        :func:`weighting_filter` sections causally, as a measuring instrument does.

    Returns
    -------
    numpy.ndarray
        a_w(t) [m/s^2], the length of ``acceleration``.

    References
    ----------
    ISO 2631-1:1997, clause 6.4 and Annex A.
    """
    x = acceleration_samples(acceleration)
    fs = sampling_frequency(fs)
    name, _ = resolve_weighting(weighting)
    try:
        apply = _METHODS[method]
    except (KeyError, TypeError):
        raise ProfileError(
            f"method: expected one of {', '.join(map(repr, _METHODS))}, got {method!r}",
            parameter="method",
        ) from None
    return apply(x, fs, name)


# --- the weighting as factors -------------------------------------------------------------


def _quadratic(freq, f_hz, q):
    """1 + s/(q w) + (s/w)^2 at s = j 2 pi f, w = 2 pi f_hz; 1 where f_hz is infinite."""
    if math.isinf(f_hz):
        return 1.0
    u = freq / f_hz
    return (1.0 - u * u) + 1j * (u / q)


def _linear(freq, f_hz):
    """1 + s/w at s = j 2 pi f, w = 2 pi f_hz; 1 where f_hz is infinite."""
    return 1.0 if math.isinf(f_hz) else 1.0 + 1j * (freq / f_hz)


def _analog_zpk(w, omega, *, band_limit=True):
    """Zeros, poles and gain in s of the weighting, corners mapped to rad/s by ``omega``.

    Each factor keeps the standard's normalised form (a polynomial in s / w_i), so with
    prewarped ``omega`` each factor is exact at its own corner after the bilinear map.
    """
    zeros, poles, gain = [], [], w.k

    def quad_roots(f_hz, q):
        wn = omega(f_hz)
        return list(np.roots([1.0, wn / q, wn * wn])), wn * wn  # 1 + s/(q wn) + s^2/wn^2

    w1 = omega(w.f1)
    roots, scale = quad_roots(w.f1, _Q_BAND)
    zeros += [0.0, 0.0]
    poles += roots
    gain *= scale / w1**2  # (s/w1)^2 / (...)
    if band_limit:
        roots, scale = quad_roots(w.f2, _Q_BAND)
        poles += roots
        gain *= scale
    if math.isfinite(w.f3):
        w3 = omega(w.f3)
        zeros.append(-w3)
        gain /= w3
    if math.isfinite(w.f4):
        roots, scale = quad_roots(w.f4, w.q4)
        poles += roots
        gain *= scale
    if math.isfinite(w.f5):
        num, num_scale = quad_roots(w.f5, w.q5)
        den, den_scale = quad_roots(w.f6, w.q6)
        zeros += num
        poles += den
        gain *= (w.f5 / w.f6) ** 2 * den_scale / num_scale
    return np.array(zeros, dtype=complex), np.array(poles, dtype=complex), gain


def _slowest_decay(name):
    """Smallest decay rate -Re(p) [1/s] of the analytic weighting's poles."""
    _, poles, _ = _analog_zpk(WEIGHTINGS[name], lambda f: 2 * math.pi * f)
    return float(np.min(-poles.real))


# --- applying the weighting ---------------------------------------------------------------


def _weigh_fft(x, fs, name):
    from scipy import fft

    pad = math.ceil(_TIME_ALIAS_DECAY / _slowest_decay(name) * fs)
    n_fft = fft.next_fast_len(x.size + pad, real=True)
    spectrum = fft.rfft(x, n_fft)
    spectrum *= weighting_response(fft.rfftfreq(n_fft, 1.0 / fs), name)
    return fft.irfft(spectrum, n_fft)[: x.size]


def _weigh_iir(x, fs, name):
    from scipy import signal

    return signal.sosfilt(weighting_filter(fs, name), x)


_METHODS = {"fft": _weigh_fft, "iir": _weigh_iir}
METHODS = tuple(_METHODS)


def resolve_weighting(weighting):
    """The key of :data:`WEIGHTINGS` and its parameters for a weighting name.

    Parameters
    ----------
    weighting : str
        "k", "d", ... or "Wk", "Wd", ... (any case, surrounding blanks ignored).

    Returns
    -------
    tuple of (str, Weighting)
    """
    key = weighting.strip() if isinstance(weighting, str) else weighting
    if isinstance(key, str) and len(key) == 2 and key[0] in "wW":
        key = key[1]
    key = key.lower() if isinstance(key, str) else key
    if key not in WEIGHTINGS:
        raise ProfileError(
            f"weighting: expected one of {', '.join(map(repr, WEIGHTINGS))} "
            f"(or 'Wk', 'Wd', ...), got {weighting!r}",
            parameter="weighting",
        )
    return key, WEIGHTINGS[key]


def _frequencies(freq_hz):
    freq = checks.float_array(freq_hz, "freq_hz", "numbers in Hz")
    if not np.all(np.isfinite(freq) & (freq >= 0)):
        raise ProfileError("freq_hz: expected finite frequencies >= 0 Hz", parameter="freq_hz")
    return freq
