"""Tests of roadprofile.stats against scipy.stats and numpy, on random and measured data."""

import dataclasses
import math
import warnings

import numpy as np
import pytest
from scipy import stats

import roadprofile as rp
from roadprofile.stats import NORMALITY_TESTS, ProfileStats, describe, histogram, sturges_groups
from tests.conftest import run_python


def random_profile():
    rng = np.random.default_rng(42)
    return rp.Profile(rng.gamma(4.0, 2e-3, 3000) - 5e-3, 0.25, name="random")


@pytest.fixture(params=["random", "measured"])
def profile(request):
    if request.param == "random":
        return random_profile()
    return request.getfixturevalue("measured_profile")


def test_describe_matches_scipy_and_numpy(profile):
    z = np.array(profile.elevation)
    s = describe(profile)
    assert s.n == z.size
    assert s.mean == pytest.approx(np.mean(z), rel=1e-12, abs=1e-15)
    assert s.std == pytest.approx(np.std(z, ddof=1), rel=1e-12)
    assert s.std == pytest.approx(stats.tstd(z), rel=1e-12)
    assert s.skewness == pytest.approx(stats.skew(z, bias=True), rel=1e-12)
    assert s.kurtosis == pytest.approx(stats.kurtosis(z, fisher=True, bias=True), rel=1e-12)
    assert s.rms == pytest.approx(np.sqrt(np.mean(z**2)), rel=1e-12)
    assert s.ra == pytest.approx(np.mean(np.abs(z - np.mean(z))), rel=1e-12)
    assert s.peak_to_valley == pytest.approx(z.max() - z.min(), rel=1e-12)
    assert s.n_groups == math.ceil(1 + 3.32 * math.log10(z.size))
    assert s.name == profile.name


def test_moments_agree_with_scipy_describe(profile):
    z = np.array(profile.elevation)
    reference = stats.describe(z)  # variance ddof=1, biased skewness, excess kurtosis
    s = describe(profile)
    assert s.std**2 == pytest.approx(reference.variance, rel=1e-12)
    assert s.skewness == pytest.approx(reference.skewness, rel=1e-12)
    assert s.kurtosis == pytest.approx(reference.kurtosis, rel=1e-12)
    assert s.peak_to_valley == pytest.approx(reference.minmax[1] - reference.minmax[0])


def test_rms_about_zero_combines_mean_and_population_variance():
    s = describe(random_profile())
    assert s.rms**2 == pytest.approx(s.mean**2 + s.std**2 * (s.n - 1) / s.n, rel=1e-12)


def test_small_example_by_hand():
    s = describe(rp.Profile([0.0, 0.0, 1.0, 3.0], 1.0))
    assert s.mean == 1.0
    assert s.std == pytest.approx(math.sqrt((1 + 1 + 0 + 4) / 3))
    assert s.ra == pytest.approx((1 + 1 + 0 + 2) / 4)
    assert s.rms == pytest.approx(math.sqrt(10 / 4))
    assert s.peak_to_valley == 3.0
    # m2 = 6/4, m3 = (-1 - 1 + 0 + 8)/4, m4 = (1 + 1 + 0 + 16)/4
    assert s.skewness == pytest.approx(1.5 / 1.5**1.5)
    assert s.kurtosis == pytest.approx(4.5 / 1.5**2 - 3)


def test_normal_data_have_kurtosis_and_skewness_near_zero_and_ra_sqrt_2_over_pi():
    rng = np.random.default_rng(1)
    s = describe(rp.Profile(rng.normal(0.0, 0.004, 200_000), 0.25))
    assert abs(s.skewness) < 0.02
    assert abs(s.kurtosis) < 0.04
    assert s.ra == pytest.approx(0.004 * math.sqrt(2 / math.pi), rel=0.01)


def test_anderson_darling_statistic_equals_scipy(profile):
    z = np.array(profile.elevation)
    s = describe(profile)
    assert s.normality_test == "Anderson-Darling"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # SciPy >= 1.17 asks for method= (next test)
        reference = stats.anderson(z, dist="norm")
    assert s.normality_statistic == pytest.approx(reference.statistic, rel=1e-9)


@pytest.mark.parametrize(("bend", "seed"), [(0.0, 0), (0.04, 0), (0.04, 1), (0.06, 1), (0.2, 2)])
def test_anderson_darling_pvalue_agrees_with_scipy_tables(bend, seed):
    z = np.random.default_rng(seed).normal(size=500)
    z = z + bend * z**2  # from normal to clearly skewed
    s = describe(rp.Profile(z, 0.25))
    try:
        reference = stats.anderson(z, dist="norm", method="interpolate")
    except TypeError:
        pytest.skip("SciPy < 1.17: anderson gives no p-value")
    # scipy interpolates Stephens' table and clips to [0.01, 0.15]
    assert np.clip(s.normality_pvalue, 0.01, 0.15) == pytest.approx(reference.pvalue, abs=0.005)


def test_anderson_darling_pvalue_separates_normal_from_uniform():
    rng = np.random.default_rng(3)
    normal = describe(rp.Profile(rng.normal(size=500), 0.25))
    uniform = describe(rp.Profile(rng.uniform(size=500), 0.25))
    assert normal.normality_pvalue > 0.05
    assert uniform.normality_pvalue < 1e-3


def test_jarque_bera_equals_scipy(profile):
    z = np.array(profile.elevation)
    s = describe(profile, normality="jarque_bera")
    reference = stats.jarque_bera(z)
    assert s.normality_test == "Jarque-Bera"
    assert s.normality_statistic == pytest.approx(reference.statistic, rel=1e-9)
    assert s.normality_pvalue == pytest.approx(reference.pvalue, rel=1e-6, abs=1e-300)


def test_lilliefors_statistic_is_scipy_ks_with_fitted_normal(profile):
    z = np.array(profile.elevation)
    s = describe(profile, normality="lilliefors")
    reference = stats.kstest(z, stats.norm(np.mean(z), np.std(z, ddof=1)).cdf)
    assert s.normality_test == "Lilliefors"
    assert s.normality_statistic == pytest.approx(reference.statistic, rel=1e-9)
    assert 0.0 <= s.normality_pvalue <= 1.0


def test_measured_profile_has_13_sturges_groups_and_detrending_lowers_its_std(measured_profile):
    raw = measured_profile
    s_raw = describe(raw)
    s = describe(rp.detrend(raw))
    assert s.n == 2177
    assert s.n_groups == 13  # 1 + 3.32 log10(2177) = 12.08, rounded up
    assert s.mean == pytest.approx(0.0, abs=1e-9)
    # the residual of a least-squares line has no more variance than the data
    assert s.std <= s_raw.std
    # with zero mean, RMS about zero is the population standard deviation
    assert s.rms == pytest.approx(s.std * math.sqrt((s.n - 1) / s.n), rel=1e-9)


def test_to_series_has_unit_suffixed_names():
    s = describe(random_profile())
    series = s.to_series()
    assert series.name == "random"
    assert list(series.index) == [
        "n",
        "mean_m",
        "std_m",
        "skewness",
        "kurtosis",
        "rms_m",
        "ra_m",
        "peak_to_valley_m",
        "n_groups",
        "normality_test",
        "normality_statistic",
        "normality_pvalue",
    ]
    assert series["std_m"] == s.std
    assert series["n_groups"] == s.n_groups


def test_profile_stats_is_frozen():
    s = describe(random_profile())
    assert isinstance(s, ProfileStats)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.mean = 0.0


def test_sturges_groups_is_the_paper_formula_rounded_up():
    for n in (2, 10, 100, 1000, 2177, 10_000, 123_456):
        value = 1 + 3.32 * math.log10(n)
        assert sturges_groups(n) - 1 < value <= sturges_groups(n)


def test_sturges_groups_agree_with_numpy_except_just_above_powers_of_two():
    for n in range(2, 9000):
        numpy_groups = len(np.histogram_bin_edges(np.linspace(0.0, 1.0, n), "sturges")) - 1
        # numpy: ceil(1 + log2 n); the paper's 3.32 < 1/log10(2) is one short when an
        # integer lies in [3.32 log10 n, log2 n)
        gap = math.floor(math.log2(n)) >= 3.32 * math.log10(n) and not math.log2(n).is_integer()
        assert numpy_groups - sturges_groups(n) == (1 if gap else 0), n


def test_histogram_has_sturges_groups_and_matches_numpy(profile):
    z = np.array(profile.elevation)
    counts, edges = histogram(profile)
    assert counts.size == describe(profile).n_groups
    assert counts.sum() == z.size
    np.testing.assert_allclose(edges, np.linspace(z.min(), z.max(), counts.size + 1))
    np.testing.assert_array_equal(counts, np.histogram(z, bins=edges)[0])


@pytest.mark.parametrize("bins", [7, "fd", "auto", [-0.01, 0.0, 0.01, 0.05]])
def test_histogram_passes_other_bins_to_numpy(bins):
    p = random_profile()
    counts, edges = histogram(p, bins=bins)
    ref_counts, ref_edges = np.histogram(p.elevation, bins=bins)
    np.testing.assert_array_equal(counts, ref_counts)
    np.testing.assert_array_equal(edges, ref_edges)


@pytest.mark.parametrize("bins", ["nonsense", -3, [0.0, -1.0]])
def test_histogram_bad_bins_is_an_error_naming_bins(bins):
    with pytest.raises(rp.ProfileError, match="bins"):
        histogram(random_profile(), bins=bins)


def test_constant_profile_is_an_error():
    with pytest.raises(rp.ProfileError, match="all 5 elevations equal"):
        describe(rp.Profile(np.full(5, 0.2), 0.25))


def test_unknown_normality_test_lists_the_tests():
    assert NORMALITY_TESTS == ("anderson", "lilliefors", "jarque_bera")
    with pytest.raises(rp.ProfileError, match="normality: .*anderson, lilliefors, jarque_bera"):
        describe(random_profile(), normality="shapiro")


def test_too_few_samples_for_lilliefors_is_an_error():
    with pytest.raises(rp.ProfileError, match="normality: Lilliefors"):
        describe(rp.Profile([0.0, 1.0, 3.0], 0.25), normality="lilliefors")


def test_non_profile_input_is_an_error():
    with pytest.raises(rp.ProfileError, match="profile: expected a Profile"):
        describe(np.arange(5.0))


def test_importing_stats_does_not_import_statsmodels():
    code = "import sys, roadprofile.stats; print('statsmodels' in sys.modules)"
    assert run_python(code) == "False"


def test_public_names_are_exported():
    assert (rp.describe, rp.histogram, rp.ProfileStats) == (describe, histogram, ProfileStats)
