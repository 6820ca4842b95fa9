"""Laplace roads: the kurtosis asked is reached (on average over seeds, within 10 %), the PSD
stays the Gaussian road's (averaged Welch PSDs within their statistical error), the noise
is Laplace distributed, two Laplace tracks keep their coherence, and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, signal, stats

import roadprofile as rp
from roadprofile import ProfileError
from roadprofile.synthesis import harmonics, laplace


def band_integral(gd_n0, w, lo, hi):
    value, _ = integrate.quad(lambda n: gd_n0 * (n / 0.1) ** -w, lo, hi, epsrel=1e-13, limit=200)
    return value


@pytest.mark.parametrize("kurtosis", [1.0, 3.0])
def test_the_excess_kurtosis_asked_is_reached_on_average(kurtosis):
    seeds = 30
    found = [
        stats.kurtosis(
            rp.synthesize(
                "C", length=10_000.0, dx=0.1, seed=s, distribution="laplace", kurtosis=kurtosis
            ).elevation
        )
        for s in range(seeds)
    ]
    assert np.mean(found) == pytest.approx(kurtosis, rel=0.10)
    # and the Gaussian road of the same class has none
    gaussian = [
        stats.kurtosis(rp.synthesize("C", length=10_000.0, dx=0.1, seed=s).elevation)
        for s in range(seeds)
    ]
    assert abs(np.mean(gaussian)) < 0.1


def test_laplace_tracks_reach_the_kurtosis_on_both_tracks():
    found = []
    for seed in range(20):
        pair = rp.synthesize_tracks(
            "B", length=10_000.0, dx=0.1, seed=seed, distribution="laplace", kurtosis=2.0
        )
        found.append([stats.kurtosis(track.elevation) for track in pair])
    np.testing.assert_allclose(np.mean(found, axis=0), [2.0, 2.0], rtol=0.10)


def octave_means(f, pxx):
    """Welch PSD averaged over octaves from 0.02 to 2.56 cycles/m (7 bands)."""
    edges = 0.02 * 2.0 ** np.arange(8)
    return np.array(
        [pxx[(f >= a) & (f < b)].mean() for a, b in zip(edges[:-1], edges[1:], strict=True)]
    )


def test_the_psd_stays_within_the_gaussian_roads_statistical_error():
    seeds, dx = 30, 0.1
    psds = {"gaussian": [], "laplace": []}
    for seed in range(seeds):
        for distribution, kurtosis in (("gaussian", None), ("laplace", 2.0)):
            road = rp.synthesize(
                "B",
                length=5000.0,
                dx=dx,
                seed=seed + 1000 * (distribution == "laplace"),
                distribution=distribution,
                kurtosis=kurtosis,
            )
            f, pxx = signal.welch(road.elevation, fs=1 / dx, nperseg=2048)
            psds[distribution].append(octave_means(f, pxx))
    mean = {key: np.mean(value, axis=0) for key, value in psds.items()}
    error = {key: np.std(value, axis=0, ddof=1) / np.sqrt(seeds) for key, value in psds.items()}
    # the Gaussian road's own error, and the difference within both errors together
    difference = mean["laplace"] - mean["gaussian"]
    assert np.all(np.abs(difference) < 4 * np.hypot(error["laplace"], error["gaussian"]))
    assert np.all(np.abs(difference / mean["gaussian"]) < 0.05)


def test_the_variance_is_the_band_integral_on_average():
    variances = [
        np.var(
            rp.synthesize(
                gd_n0=1e-4, length=5000.0, dx=0.1, seed=s, distribution="laplace", kurtosis=1.0
            ).elevation
        )
        for s in range(40)
    ]
    target = band_integral(1e-4, 2.0, 0.011, 2.83)
    assert abs(np.mean(variances) - target) < 4 * np.std(variances, ddof=1) / np.sqrt(40)
    assert np.std(variances) > 0  # a random variance, unlike the Gaussian road's


def test_a_flat_spectrum_of_kurtosis_three_is_laplace_distributed():
    # a flat PSD makes the kernel a single tap (to 1/N): the road is the noise sqrt(V) Z,
    # and with V exponential (gamma shape 1, excess kurtosis 3) that is the Laplace law
    count = 200_001
    k = np.arange(1, count // 2 + 1)
    plan = harmonics.Harmonics(count, 0.1, k, np.full(k.size, 1e-3), (0.0, 5.0), None, None, None)
    (z,), shape = laplace.moving_average(plan, [[np.ones(k.size)]], 3.0, np.random.default_rng(5))
    assert shape == pytest.approx(1.0, rel=1e-4)
    scale = np.std(z) / np.sqrt(2)
    assert stats.kstest(z, stats.laplace(scale=scale).cdf).pvalue > 1e-3
    assert stats.kstest(z, stats.norm(scale=np.std(z)).cdf).pvalue < 1e-10


def test_laplace_tracks_keep_their_coherence():
    seeds, dx = 20, 0.1
    cross, auto = [], []
    for seed in range(seeds):
        left, right = rp.synthesize_tracks(
            "C",
            length=5000.0,
            dx=dx,
            seed=seed,
            coherence=lambda n: np.full_like(n, 0.6),
            distribution="laplace",
            kurtosis=1.0,
        )
        f, pxy = signal.csd(left.elevation, right.elevation, fs=1 / dx, nperseg=1024)
        _, pxx = signal.welch(left.elevation, fs=1 / dx, nperseg=1024)
        cross.append(octave_means(f, pxy.real))
        auto.append(octave_means(f, pxx))
    ratio = np.array(cross) / np.array(auto)
    error = np.std(ratio, axis=0, ddof=1) / np.sqrt(seeds)
    assert np.all(np.abs(ratio.mean(axis=0) - 0.6) < 4 * error + 0.01)


def test_meta_and_history_say_what_was_made():
    road = rp.synthesize("A", length=500.0, dx=0.1, seed=2, distribution="laplace", kurtosis=1.5)
    assert road.meta["distribution"] == "laplace" and road.meta["kurtosis"] == 1.5
    assert road.meta["gamma_shape"] > 0 and road.meta["seed"] == 2
    assert "Laplace moving average of excess kurtosis 1.5" in road.history[0]
    again = rp.synthesize("A", length=500.0, dx=0.1, seed=2, distribution="laplace", kurtosis=1.5)
    np.testing.assert_array_equal(again.elevation, road.elevation)
    gaussian = rp.synthesize("A", length=500.0, dx=0.1, seed=2)
    assert gaussian.meta["distribution"] == "gaussian" and gaussian.meta["kurtosis"] is None


@pytest.mark.parametrize(
    "options, parameter",
    [
        ({"kurtosis": 1.0}, "kurtosis"),
        ({"distribution": "laplace", "kurtosis": 0.0}, "kurtosis"),
        ({"distribution": "laplace", "kurtosis": -1.0}, "kurtosis"),
        ({"distribution": "laplace", "kurtosis": float("nan")}, "kurtosis"),
        ({"distribution": "laplace"}, "kurtosis"),
        ({"distribution": "laplace", "kurtosis": 1.0, "method": "sines"}, "method"),
        ({"distribution": "student"}, "distribution"),
    ],
)
def test_bad_kurtosis_or_distribution_is_an_error_naming_it(options, parameter):
    with pytest.raises(ProfileError, match=f"^{parameter}: "):
        rp.synthesize("A", length=100.0, dx=0.1, **options)


@pytest.mark.parametrize("length, dx", [(10_000.0, 0.05), (10_000.0, 0.1), (1000.0, 0.05)])
def test_the_kernel_ratio_on_a_fast_fft_length_is_the_exact_one(length, dx):
    plan = harmonics.plan_harmonics("B", None, None, 2.0, (0.011, 2.83), length, dx)
    gamma = rp.coherence.isotropic(plan.n, 1.5)
    for gains in (np.ones((1, plan.k.size)), np.sqrt([(1 + gamma) / 2, (1 - gamma) / 2])):
        exact = laplace.kernel_kurtosis(plan, gains, exact=True)
        assert laplace.kernel_kurtosis(plan, gains) == pytest.approx(exact, rel=2e-3)
        # and the exact one is the 3 sum h^4 / (sum h^2)^2 of the kernels, written out
        transfer = np.zeros((gains.shape[0], plan.count // 2 + 1))
        transfer[:, plan.k] = plan.amplitude * gains
        kernels = np.fft.irfft(transfer, n=plan.count, axis=-1)
        c2 = (kernels**2).sum(0)
        assert exact == pytest.approx(3 * (c2**2).sum() / c2.sum() ** 2, rel=1e-10)
