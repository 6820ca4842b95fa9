"""Data tapers of spectral estimates: `scipy.signal.get_window`, the common ones in numpy.

`scipy.signal` costs a survey's workers a large share of their start to import (it imports
`scipy.stats`, `scipy.interpolate` and more), for the one Hann window their ISO 8608 fits
use. The Hann window and the boxcar are made here with the same operations as scipy's,
bit for bit (tests/test_tapers.py); any other window is scipy's.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["taper"]


def taper(window: Any, size: int) -> np.ndarray:
    """``scipy.signal.get_window(window, size)``: the periodic window (``fftbins=True``).

    Parameters
    ----------
    window : str, float or tuple
        As `scipy.signal.get_window` takes it (``"hann"``, ``"boxcar"``,
        ``("tukey", 0.25)``, ...).
    size : int
        Samples.

    Returns
    -------
    numpy.ndarray
        The window, float64, a new array.

    Raises
    ------
    ValueError, TypeError
        As `scipy.signal.get_window` for a window it does not know.

    Notes
    -----
    The periodic Hann window of ``M`` samples is the first ``M`` of the symmetric one of
    ``M + 1``: ``0.5 + 0.5 cos(x)`` on ``x = linspace(-pi, pi, M + 1)``, summed as scipy's
    ``general_cosine`` sums its terms (F. J. Harris, "On the use of windows for harmonic
    analysis with the discrete Fourier transform", Proc. IEEE 66 (1978), section V.C).
    """
    if isinstance(window, str) and isinstance(size, (int, np.integer)) and size >= 1:
        if window in ("hann", "han"):
            return _hann(int(size))
        if window in ("boxcar", "box", "ones", "rect", "rectangular"):
            return np.ones(int(size))
    from scipy import signal

    return signal.get_window(window, size)


def _hann(size: int) -> np.ndarray:
    if size == 1:
        return np.ones(1)
    x = np.linspace(-np.pi, np.pi, size + 1)
    w = np.zeros(size + 1)
    for k, a in enumerate((0.5, 0.5)):
        w += a * np.cos(k * x)
    return w[:-1]
