"""Tests of roadprofile.spectrum: Parseval, sine power, white-noise level, bands, errors."""


import numpy as np
import pytest
from scipy import integrate

import roadprofile as rp
from roadprofile import ProfileError, Spectrum
from roadprofile.spectrum import DEFAULT_SEGMENT_LENGTH


def white(n=2**15, dx=0.1, sigma=2e-3, seed=0):
    z = np.random.default_rng(seed).normal(0.0, sigma, n)
    return rp.Profile(z, dx, name="white")


@pytest.mark.parametrize("count", [4096, 4097])
def test_boxcar_periodogram_integrates_to_the_variance_exactly(count):
    # Parseval: sum |Z_k|^2 = N sum z_j^2, one-sided without doubling DC and Nyquist
    profile = white(count, dx=0.05, seed=count)
    spectrum = rp.psd(profile, method="periodogram", window="boxcar", detrend="constant")
    integral = spectrum.gd.sum() * spectrum.dn
    assert integral == pytest.approx(np.var(profile.elevation), rel=1e-10)


def test_welch_integral_is_the_variance_within_two_percent():
    profile = white(2**16, dx=0.05, seed=3)
    spectrum = rp.psd(profile, segment_length=100.0)
    integral = spectrum.gd.sum() * spectrum.dn
    assert integral == pytest.approx(np.var(profile.elevation), rel=0.02)


def test_angular_form_keeps_the_integral():
    # Phi(Omega) dOmega = Gd(n)/(2 pi) * 2 pi dn: both integrate to the variance
    spectrum = rp.psd(white(seed=5))
    by_n = integrate.trapezoid(spectrum.gd, spectrum.n)
    by_omega = integrate.trapezoid(spectrum.phi, spectrum.omega)
    assert by_omega == pytest.approx(by_n, rel=1e-12)
    np.testing.assert_allclose(spectrum.omega, 2 * np.pi * spectrum.n)


@pytest.mark.parametrize("n_sine", [0.25, 0.2537])  # on a bin, and between two bins
def test_sine_power_is_half_amplitude_squared(n_sine):
    amplitude, dx = 0.01, 0.1
    x = dx * np.arange(20_000)
    profile = rp.Profile(amplitude * np.sin(2 * np.pi * n_sine * x + 0.3), dx)
    spectrum = rp.psd(profile, segment_length=100.0)
    near = np.abs(spectrum.n - n_sine) <= 6 * spectrum.dn
    power = spectrum.gd[near].sum() * spectrum.dn
    assert power == pytest.approx(amplitude**2 / 2, rel=0.01)
    assert abs(spectrum.n[np.argmax(spectrum.gd)] - n_sine) <= spectrum.dn / 2


def test_white_noise_level_is_two_sigma_squared_dx():
    # one-sided: sigma^2 = integral_0^{1/(2 dx)} G dn, so G = 2 sigma^2 dx
    sigma, dx = 2e-3, 0.1
    spectrum = rp.psd(white(2**16, dx=dx, sigma=sigma, seed=11), segment_length=50.0)
    inner = spectrum.gd[1:-1]
    assert inner.mean() == pytest.approx(2 * sigma**2 * dx, rel=0.02)


def test_frequencies_run_from_zero_to_nyquist_in_cycles_per_metre():
    spectrum = rp.psd(white(4000, dx=0.25), segment_length=100.0)
    assert spectrum.n[0] == 0.0
    assert spectrum.n[-1] == pytest.approx(1 / (2 * 0.25))
    assert spectrum.dn == pytest.approx(1 / 100.0)
    assert spectrum.nperseg == 400 and spectrum.segment_length == pytest.approx(100.0)


def test_default_segment_is_200_m_or_half_a_short_profile():
    long = rp.psd(white(20_001, dx=0.05))
    assert long.segment_length == pytest.approx(DEFAULT_SEGMENT_LENGTH)
    assert long.n_segments == 9  # 1 km in half-overlapping 200 m segments
    short = rp.psd(white(1000, dx=0.1))
    assert short.segment_length == pytest.approx(50.0)
    assert short.n_segments == 3


def test_octave_band_value_is_the_mean_of_its_estimates():
    spectrum = rp.psd(white(2**15, dx=0.05, seed=2), segment_length=100.0)
    thirds = spectrum.octave(3)
    lower, upper = thirds.band_edges()
    for centre, lo, hi, value, count in zip(
        thirds.n, lower, upper, thirds.gd, thirds.bin_count, strict=True
    ):
        inside = (spectrum.n >= lo) & (spectrum.n < hi) & (spectrum.n > 0)
        assert inside.sum() == count > 0
        assert value == pytest.approx(spectrum.gd[inside].mean(), rel=1e-12)
        assert np.log2(centre) * 3 == pytest.approx(round(np.log2(centre) * 3))
    np.testing.assert_allclose(upper / lower, 2 ** (1 / 3))


def test_octave_bands_tile_the_iso_8608_range():
    # the octave bands centred on 1/64 ... 2 cycles/m span 0.011 ... 2.83 cycles/m
    n = np.linspace(0, 10, 100_001)
    octaves = Spectrum(n, np.ones_like(n), dn=n[1]).octave(1)
    lower, upper = octaves.band_edges()
    i_low = int(np.argmin(np.abs(octaves.n - 1 / 64)))
    i_high = int(np.argmin(np.abs(octaves.n - 2.0)))
    assert lower[i_low] == pytest.approx(0.011, rel=0.005)
    assert upper[i_high] == pytest.approx(2.83, rel=0.005)
    assert i_high - i_low + 1 == 8


def test_to_frame_has_unit_named_columns():
    spectrum = rp.psd(white(4000))
    frame = spectrum.to_frame()
    assert list(frame.columns) == ["n_cpm", "gd_m3"]
    np.testing.assert_array_equal(frame["gd_m3"], spectrum.gd)
    bands = spectrum.octave(1).to_frame()
    assert list(bands.columns) == ["n_cpm", "gd_m3", "n_lower_cpm", "n_upper_cpm", "bin_count"]


def test_spectrum_arrays_are_read_only_copies():
    n, gd = np.array([0.1, 0.2]), np.array([1e-5, 2e-6])
    spectrum = Spectrum(n, gd)
    n[0] = 5.0
    assert spectrum.n[0] == 0.1
    with pytest.raises(ValueError):
        spectrum.gd[0] = 1.0


def test_measured_profile_welch_integral_is_its_variance_within_ten_percent(measured_profile):
    x, z = measured_profile.distance, measured_profile.elevation
    profile = rp.Profile(z - np.polyval(np.polyfit(x, z, 1), x), measured_profile.dx, start=x[0])
    # one periodogram of the whole (linearly detrended) profile, rectangular window
    spectrum = rp.psd(profile, method="periodogram", window="boxcar", detrend="linear")
    assert spectrum.gd.sum() * spectrum.dn == pytest.approx(np.var(profile.elevation), rel=0.1)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"method": "fft"}, "method"),
        ({"window": "no-such-window"}, "window"),
        ({"overlap": 1.0}, "overlap"),
        ({"overlap": -0.1}, "overlap"),
        ({"segment_length": 1e6}, "segment_length"),
        ({"segment_length": 0.2}, "segment_length"),
        ({"segment_length": -5.0}, "segment_length"),
        ({"detrend": "quadratic"}, "detrend"),
        ({"method": "periodogram", "segment_length": 10.0}, "segment_length"),
    ],
)
def test_bad_parameters_raise_profile_error_naming_them(kwargs, word):
    with pytest.raises(ProfileError, match=word):
        rp.psd(white(1000), **kwargs)


def test_psd_of_an_array_raises_profile_error():
    with pytest.raises(ProfileError, match="Profile"):
        rp.psd(np.zeros(100))


@pytest.mark.parametrize(
    "n, gd, word",
    [
        ([0.1, 0.2], [1.0], "same length"),
        ([0.2, 0.1], [1.0, 1.0], "increasing"),
        ([0.1, 0.2], [1.0, -1.0], "negative"),
        ([0.1, np.nan], [1.0, 1.0], "finite"),
    ],
)
def test_invalid_spectrum_raises_profile_error(n, gd, word):
    with pytest.raises(ProfileError, match=word):
        Spectrum(n, gd)


def test_octave_fraction_must_be_one_or_three():
    with pytest.raises(ProfileError, match="fraction"):
        rp.psd(white(1000)).octave(2)
