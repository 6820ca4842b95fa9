"""Tests of roadprofile.iso8608: the published class table, the fit, classification, errors."""

import warnings

import numpy as np
import pytest
from scipy import signal

import roadprofile as rp
from roadprofile import ProfileError, Spectrum, iso8608
from roadprofile.iso8608 import estimation

# ISO 8608, the table of road classes [1e-6 m^3], each as lower limit, geometric mean,
# upper limit (A has no lower, H no upper limit): Gd(n0) at n0 = 0.1 cycles/m, and
# Phi(Omega0) at Omega0 = 1 rad/m as printed (rounded)
PUBLISHED = {
    "A": ((0, 16, 32), (0, 1, 2)),
    "B": ((32, 64, 128), (2, 4, 8)),
    "C": ((128, 256, 512), (8, 16, 32)),
    "D": ((512, 1024, 2048), (32, 64, 128)),
    "E": ((2048, 4096, 8192), (128, 256, 512)),
    "F": ((8192, 16384, 32768), (512, 1024, 2048)),
    "G": ((32768, 65536, 131072), (2048, 4096, 8192)),
    "H": ((131072, 262144, np.inf), (8192, 16384, np.inf)),
}
PUBLISHED_GD_N0 = {letter: gd_n0 for letter, (gd_n0, _) in PUBLISHED.items()}
PUBLISHED_PHI_OMEGA0 = {letter: phi for letter, (_, phi) in PUBLISHED.items()}


def power_law_spectrum(gd_n0, w, dn=0.001, n_max=10.0):
    n = np.arange(0.0, n_max, dn)
    gd = np.zeros_like(n)
    gd[1:] = gd_n0 * (n[1:] / 0.1) ** -w
    return Spectrum(n, gd, dn=dn)


def gaussian_roads(count, length, dx, gd_n0=64e-6, w=2.0, band=(0.011, 2.83), seed=0):
    """`count` Gaussian random roads (rows) with PSD Gd(n0) (n/n0)^-w in `band`, else 0.

    Independent complex normal Fourier coefficients (random amplitudes and phases, unlike
    rp.synthesize's exact amplitudes) whose harmonic at n_k has variance Gd(n_k) dn, all
    roads in one inverse FFT.
    """
    samples = int(round(length / dx)) + 1
    dn = 1.0 / (samples * dx)
    n = np.arange(samples // 2 + 1) * dn
    inside = (n >= band[0]) & (n <= band[1])
    variance = np.where(inside, gd_n0 * (np.where(inside, n, 1.0) / 0.1) ** -w * dn, 0.0)
    rng = np.random.default_rng(seed)
    shape = (count, n.size)
    coefficients = rng.standard_normal(shape) + 1j * rng.standard_normal(shape)
    # irfft turns X_k into (2/N) Re(X_k exp(2 pi i k j / N)): variance (2/N)^2 E|X_k|^2 / 2
    roads = np.fft.irfft(coefficients * np.sqrt(variance) * (samples / 2), n=samples, axis=1)
    return roads, variance.sum()


def fits_of(roads, dx, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 0.25 m is too coarse for 2.83 cycles/m: known
        return [iso8608.fit(rp.Profile(z, dx), **kwargs) for z in roads]


def coverage(intervals, truth):
    lo, hi = np.asarray(intervals).T
    return np.mean((lo < truth) & (truth < hi))


@pytest.fixture(scope="module")
def short_roads():
    """400 Gaussian roads of 200 m at 0.25 m (3 Welch segments of 100 m)."""
    return gaussian_roads(400, 200.0, 0.25, seed=20)[0]


def test_reference_frequencies_are_iso_8608s():
    assert iso8608.N0 == 0.1 and iso8608.OMEGA0 == 1.0


def test_class_limits_and_means_are_the_published_gd_n0():
    table = iso8608.classes()
    assert list(table.index) == list("ABCDEFGH")
    for letter, (lower, mean, upper) in PUBLISHED_GD_N0.items():
        row = table.loc[letter]
        assert row["gd_n0_lower_m3"] == pytest.approx(lower * 1e-6, rel=1e-12)
        assert row["gd_n0_mean_m3"] == pytest.approx(mean * 1e-6, rel=1e-12)
        assert row["gd_n0_upper_m3"] == pytest.approx(upper * 1e-6, rel=1e-12)


def test_phi_omega0_is_the_published_value_within_its_rounding():
    # the standard prints powers of 2; the exact conversion gives 2 pi n0^2 Gd(n0) = 1.005e-6
    table = iso8608.classes()
    for letter, published in PUBLISHED_PHI_OMEGA0.items():
        columns = ("phi_omega0_lower_m3", "phi_omega0_mean_m3", "phi_omega0_upper_m3")
        for column, value in zip(columns, published, strict=True):
            assert table.loc[letter, column] == pytest.approx(value * 1e-6, rel=0.006)


def test_phi_omega0_is_gd_at_one_over_two_pi_cycles_per_metre_over_two_pi():
    # Omega = 2 pi n, Phi(Omega) = Gd(n) / (2 pi); read Gd off an independent power law
    table = iso8608.classes()
    n_at_omega0 = 1.0 / (2 * np.pi)
    gd_there = table["gd_n0_mean_m3"] * (n_at_omega0 / 0.1) ** -2
    np.testing.assert_allclose(table["phi_omega0_mean_m3"], gd_there / (2 * np.pi), rtol=1e-12)


def test_class_means_are_geometric_means_of_their_limits():
    table = iso8608.classes().loc[list("BCDEFG")]
    np.testing.assert_allclose(
        table["gd_n0_mean_m3"], np.sqrt(table["gd_n0_lower_m3"] * table["gd_n0_upper_m3"])
    )


@pytest.mark.parametrize(
    "gd_n0, letter",
    [(1e-9, "A"), (31.99e-6, "A"), (32e-6, "B"), (127.9e-6, "B"), (128e-6, "C"), (0.2, "H")],
)
def test_class_of_uses_lower_inclusive_limits(gd_n0, letter):
    assert iso8608.class_of(gd_n0) == letter


@pytest.mark.parametrize("bad", [0.0, -1e-6, np.nan, np.inf, "B"])
def test_class_of_rejects_non_positive_levels(bad):
    with pytest.raises(ProfileError, match="gd_n0"):
        iso8608.class_of(bad)


def test_class_gd_n0_is_the_geometric_mean_in_any_case():
    assert iso8608.class_gd_n0("b") == pytest.approx(64e-6)
    with pytest.raises(ProfileError, match="road_class"):
        iso8608.class_gd_n0("I")


@pytest.mark.parametrize("w", [1.5, 2.0, 2.7])
def test_fit_recovers_an_exact_power_law(w):
    spectrum = power_law_spectrum(7e-5, w)
    free = iso8608.fit(spectrum, w=None)
    assert free.gd_n0 == pytest.approx(7e-5, rel=1e-9)
    assert free.w == pytest.approx(w, rel=1e-9)
    fixed = iso8608.fit(spectrum, w=w)
    assert fixed.gd_n0 == pytest.approx(7e-5, rel=1e-9)
    assert fixed.w_ci is None and free.w_ci is not None


def test_fit_uses_24_third_octave_bands_over_the_iso_band():
    result = iso8608.fit(power_law_spectrum(64e-6, 2.0))
    assert result.n_points == 24 and result.fraction == 3
    assert result.band == (0.011, 2.83)
    assert iso8608.fit(power_law_spectrum(64e-6, 2.0), fraction=1).n_points == 8


def test_fit_interval_holds_the_level_and_widens_with_scatter():
    rng = np.random.default_rng(4)
    base = power_law_spectrum(64e-6, 2.0)
    noisy = Spectrum(base.n, base.gd * rng.chisquare(2, base.n.size) / 2, dn=base.dn)
    smooth_fit, noisy_fit = iso8608.fit(base), iso8608.fit(noisy)
    lo, hi = noisy_fit.gd_n0_ci
    assert lo < 64e-6 < hi
    assert np.diff(smooth_fit.gd_n0_ci)[0] < 1e-12 < hi - lo


def test_fit_model_and_phi_omega0_follow_the_fitted_line():
    result = iso8608.fit(power_law_spectrum(64e-6, 2.0))
    assert result.gd(0.2) == pytest.approx(64e-6 / 4)
    assert result.phi_omega0 == pytest.approx(2 * np.pi * 0.01 * result.gd_n0)


def test_synthetic_road_level_agrees_with_band_pass_variance():
    # an independent estimate: the variance in an octave around n0 of the band-passed road
    # is the integral of Gd(n0) (n/n0)^-2 there, Gd(n0) n0^2 (1/a - 1/b)
    profile = rp.synthesize("C", length=4000.0, dx=0.1, seed=8)
    a, b = 0.1 / np.sqrt(2), 0.1 * np.sqrt(2)
    sos = signal.butter(6, [a, b], btype="bandpass", fs=1 / profile.dx, output="sos")
    filtered = signal.sosfiltfilt(sos, profile.elevation)[2000:-2000]
    independent = np.var(filtered) / (0.01 * (1 / a - 1 / b))
    assert iso8608.fit(profile).gd_n0 == pytest.approx(independent, rel=0.15)


def test_grade_of_absolute_elevations_does_not_change_the_fit():
    road = rp.synthesize("B", length=1000.0, dx=0.05, seed=6)
    graded = rp.Profile(road.elevation + 583.0 + 0.02 * road.distance, road.dx)
    assert iso8608.fit(graded).gd_n0 == pytest.approx(iso8608.fit(road).gd_n0, rel=1e-6)


def test_short_profile_warns_and_fits_what_it_resolves():
    profile = rp.synthesize("B", length=100.0, dx=0.05, seed=1)
    with pytest.warns(UserWarning, match="too short"):
        result = iso8608.fit(profile)
    # 50 m segments resolve from their second bin, 0.04 cycles/m
    assert result.band[0] == pytest.approx(0.04, rel=1e-3)
    assert result.band[1] == 2.83


def test_coarse_profile_warns_and_stops_at_nyquist():
    with pytest.warns(UserWarning, match="cut to"):
        profile = rp.synthesize("B", length=1000.0, dx=0.25, seed=1)
    with pytest.warns(UserWarning, match="too coarse"):
        result = iso8608.fit(profile)
    assert result.band == (0.011, pytest.approx(2.0))
    assert result.road_class == "B"


def test_less_than_one_octave_raises():
    n = np.linspace(1.0, 1.9, 50)
    with pytest.raises(ProfileError, match="octave"):
        iso8608.fit(Spectrum(n, 1e-6 * n**-2))
    with pytest.raises(ProfileError, match="octave"):
        iso8608.fit(power_law_spectrum(64e-6, 2.0), band=(0.5, 0.9))


def test_fit_on_band_averages_uses_them_as_given():
    octaves = power_law_spectrum(64e-6, 2.0).octave(1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = iso8608.fit(octaves)
    assert result.n_points == 8 and result.fraction == 1
    # the band means sit at the band centres: exact for w = 2 but for the discrete bins
    assert result.gd_n0 == pytest.approx(64e-6, rel=0.03)


def test_classify_returns_the_letter_and_passes_options():
    spectrum = power_law_spectrum(300e-6, 2.0)
    assert iso8608.classify(spectrum) == "C"
    assert iso8608.classify(spectrum, w=None, fraction=1) == "C"


def test_measured_profile_is_class_b_by_fit_and_by_band_pass_variance(measured_profile):
    profile = measured_profile
    with pytest.warns(UserWarning, match="too coarse"):
        result = iso8608.fit(profile)
    assert result.band[1] == pytest.approx(2.0)  # Nyquist at 0.25 m
    a, b = 0.1 / np.sqrt(2), 0.1 * np.sqrt(2)
    sos = signal.butter(6, [a, b], btype="bandpass", fs=1 / profile.dx, output="sos")
    level = signal.detrend(profile.elevation)
    independent = np.var(signal.sosfiltfilt(sos, level)[200:-200]) / (0.01 * (1 / a - 1 / b))
    assert result.gd_n0 == pytest.approx(independent, rel=0.25)
    assert result.road_class == iso8608.class_of(independent) == "B"
    lo, hi = result.gd_n0_ci
    assert lo < result.gd_n0 < hi


# -- Gaussian random roads: bias and coverage ------------------------------------------
# Tolerances: with 200 roads a 95 % interval covers the truth 190 times on average, with a
# binomial standard deviation of 3.1; 90-99 % (180-198) is -3.2 to +2.6 sd. The old fit
# (OLS of log band means) covered 87 % (w fixed) and 71 % (w fitted) of 200 m roads and
# read 5.5 % (200 m) and 1.8 % (1 km) low; rp.synthesize's exact amplitudes hide that.


def test_gaussian_test_roads_have_the_prescribed_variance():
    roads, variance = gaussian_roads(400, 200.0, 0.25, seed=1)
    # the mean square of 400 roads: its relative sd is about 1.5 % here
    assert np.mean(roads**2) == pytest.approx(variance, rel=0.05)


@pytest.mark.parametrize(
    "length, dx, count, tolerance",
    [(1000.0, 0.05, 200, 0.015), (200.0, 0.25, 400, 0.03)],
)
def test_fitted_level_of_gaussian_roads_is_unbiased(length, dx, count, tolerance):
    # the standard error of the mean ratio is 0.4 % (1 km) and 0.6 % (200 m)
    roads, _ = gaussian_roads(count, length, dx, seed=21)
    ratio = np.array([f.gd_n0 for f in fits_of(roads, dx)]) / 64e-6
    assert abs(ratio.mean() - 1.0) < tolerance


def test_95_percent_interval_of_the_level_covers_the_truth_of_gaussian_roads(short_roads):
    fits = fits_of(short_roads[:200], 0.25)
    assert 0.90 <= coverage([f.gd_n0_ci for f in fits], 64e-6) <= 0.99


def test_95_percent_intervals_of_level_and_waviness_cover_when_both_are_fitted(short_roads):
    fits = fits_of(short_roads[200:], 0.25, w=None)
    assert 0.90 <= coverage([f.gd_n0_ci for f in fits], 64e-6) <= 0.99
    assert 0.90 <= coverage([f.w_ci for f in fits], 2.0) <= 0.99
    assert abs(np.mean([f.w for f in fits]) - 2.0) < 0.03


def test_gamma_glm_on_raw_values_is_unbiased_covers_and_is_more_precise(short_roads):
    banded = fits_of(short_roads[:200], 0.25)
    raw = fits_of(short_roads[:200], 0.25, fraction=None)
    ratio = np.array([f.gd_n0 for f in raw]) / 64e-6
    assert abs(ratio.mean() - 1.0) < 0.015  # its standard error: 0.4 %
    assert 0.90 <= coverage([f.gd_n0_ci for f in raw], 64e-6) <= 0.99
    # the maximum likelihood fit weighs every value alike: 2-3 times less scatter
    spread = np.std(np.log(ratio)) / np.std(np.log([f.gd_n0 for f in banded]))
    assert spread < 0.7
    assert raw[0].fraction is None and raw[0].n_points == 199  # 0.02-2 cycles/m by 0.01


def test_gamma_glm_recovers_an_exact_power_law():
    spectrum = power_law_spectrum(7e-5, 2.5)
    free = iso8608.fit(spectrum, w=None, fraction=None)
    assert free.gd_n0 == pytest.approx(7e-5, rel=1e-9)
    assert free.w == pytest.approx(2.5, rel=1e-9)
    assert iso8608.fit(spectrum, w=2.5, fraction=None).gd_n0 == pytest.approx(7e-5, rel=1e-9)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"band": (0.1, 0.05)}, "band"),
        ({"band": (0.0, 1.0)}, "band"),
        ({"band": "wide"}, "band"),
        ({"w": np.nan}, "w"),
        ({"w": "two"}, "w"),
        ({"fraction": 2}, "fraction"),
    ],
)
def test_bad_fit_arguments_raise_profile_error(kwargs, word):
    with pytest.raises(ProfileError, match=word):
        iso8608.fit(power_law_spectrum(64e-6, 2.0), **kwargs)


def test_fit_of_an_array_raises_profile_error():
    with pytest.raises(ProfileError, match="Profile or a Spectrum"):
        iso8608.fit(np.ones(100))


# -- roads of exact amplitudes (rp.synthesize): bias and coverage of the default fit ------
# rp.synthesize, VBI-2D and PyPI roadprofile give every harmonic its exact amplitude and a
# random phase: band means scatter several times less than chi-square. The least squares
# of log band means with a chi-square log-bias correction read +2.5 % (ours), +2.4 %
# (VBI-2D) and +3.2 % (PyPI roadprofile) on 40 roads of 1 km at 0.1 m, and its intervals
# covered 100 %; benchmarks/bench_fit_bias.py has the three generators.
EXACT_ROADS = 200


@pytest.fixture(scope="module")
def exact_fits():
    """The default fit of 200 rp.synthesize roads of class B, 1 km at 0.1 m."""
    return [
        iso8608.fit(rp.synthesize("B", length=1000.0, dx=0.1, seed=1000 + s))
        for s in range(EXACT_ROADS)
    ]


def binomial_range(count, p=0.95, probability=0.998):
    """Coverages a 95 % interval shows on `count` cases with `probability` (both tails)."""
    from scipy import stats

    lo, hi = stats.binom.interval(probability, count, p)
    return lo / count, hi / count


def test_default_fit_of_exact_amplitude_roads_is_unbiased_within_1_percent(exact_fits):
    ratio = np.array([f.gd_n0 for f in exact_fits]) / 64e-6
    error = ratio.std(ddof=1) / np.sqrt(ratio.size)
    assert error < 0.002  # the mean is known to 0.2 %: the 1 % bound can fail
    assert abs(ratio.mean() - 1.0) < 0.01
    assert abs(ratio.mean() - 1.0) < 3.5 * error  # and no bias is seen at all


def test_default_interval_covers_95_percent_of_exact_amplitude_roads(exact_fits):
    # 200 roads: with p = 0.95 the coverage lies in 90-99 % with probability 0.998; the
    # old interval's 100 % (never narrowed below the chi-square scatter) lies outside
    lo, hi = binomial_range(len(exact_fits))
    assert lo <= coverage([f.gd_n0_ci for f in exact_fits], 64e-6) <= hi


def test_intervals_of_level_and_waviness_cover_95_percent_when_both_are_fitted():
    fits = [
        iso8608.fit(rp.synthesize("B", length=1000.0, dx=0.1, seed=2000 + s), w=None)
        for s in range(EXACT_ROADS)
    ]
    lo, hi = binomial_range(len(fits))
    assert lo <= coverage([f.gd_n0_ci for f in fits], 64e-6) <= hi
    assert lo <= coverage([f.w_ci for f in fits], 2.0) <= hi
    ratio = np.array([f.gd_n0 for f in fits]) / 64e-6
    assert abs(ratio.mean() - 1.0) < 0.01
    assert abs(np.mean([f.w for f in fits]) - 2.0) < 0.01


def test_leakage_model_is_the_mean_welch_value_of_many_roads():
    # independent of the model: the average of 100 Welch estimates of rp.synthesize roads
    # over the power law, at the lowest bins of 200 m segments, where it differs most
    spectra = [
        rp.psd(rp.synthesize("B", length=1000.0, dx=0.1, seed=s), detrend="linear")
        for s in range(100)
    ]
    mean = np.mean([s.gd for s in spectra], axis=0)
    estimator = estimation.estimator_of(spectra[0])
    k = np.arange(3, 11)
    ratio, _ = estimator.mean_ratio(k, 2.0, iso8608.BAND)
    observed = mean[k] / iso8608.model(spectra[0].n[k], 64e-6)
    # 100 roads: the mean of one bin is known to about 1.5 %
    np.testing.assert_allclose(observed, ratio, rtol=0.045)
    assert ratio[1] > 1.06  # 0.02 cycles/m: 6.7 % above the power law (1 + 1/k^2 roughly)
