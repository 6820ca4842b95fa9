"""`roadprofile.tapers.taper`: scipy.signal.get_window's windows, bit for bit, and the ISO
8608 fit's quantiles and spectral windows without scipy.signal/scipy.stats (issue 19)."""

import numpy as np
import pytest
from scipy import signal, stats

from roadprofile.iso8608 import estimation, irls, regression
from roadprofile.tapers import taper


@pytest.mark.parametrize("name", ["hann", "boxcar"])
def test_the_numpy_windows_are_scipys_bit_for_bit(name):
    for size in [*range(1, 130), 800, 1000, 4000, 4001, 65536]:
        expected = signal.get_window(name, size)
        found = taper(name, size)
        assert found.dtype == expected.dtype and np.array_equal(found, expected), size


def test_other_windows_are_scipys():
    assert np.array_equal(taper(("tukey", 0.25), 100), signal.get_window(("tukey", 0.25), 100))
    assert np.array_equal(taper("hamming", 64), signal.get_window("hamming", 64))
    with pytest.raises(ValueError):
        taper("no-such-window", 64)


def test_the_fit_quantiles_are_scipy_stats_bit_for_bit():
    assert regression._z() == stats.norm.ppf(0.975)
    assert irls._normal_quantile(0.975) == stats.norm.ppf(0.975)
    for dof in range(1, 200):
        assert regression._t(dof) == stats.t.ppf(0.975, dof)


def direct_dft(values, size, lo, hi):
    u = lo + np.arange(int(round((hi - lo) * estimation._PAD)) + 1) / estimation._PAD
    phase = -2.0 * np.pi * np.outer(u, np.arange(size)) / size
    return np.exp(1j * phase) @ values


@pytest.mark.parametrize("size", [16, 100, 800])
def test_the_spectral_windows_dft_is_the_direct_sum(size, monkeypatch):
    values = np.random.default_rng(size).standard_normal((size, 2))
    expected = direct_dft(values, size, -96, 160)
    scale = np.abs(expected).max()
    padded = estimation._dft_at(values, size, -96, 160)
    assert np.abs(padded - expected).max() / scale < 1e-12
    # beyond the largest padded FFT: scipy's chirp z-transform, the same sums
    monkeypatch.setattr(estimation, "_MAX_PADDED_FFT", 0)
    chirp = estimation._dft_at(values, size, -96, 160)
    assert np.abs(chirp - expected).max() / scale < 1e-9
