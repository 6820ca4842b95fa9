"""The ISO 8608 fit's numpy IRLS is statsmodels' GLM fit: same numbers, errors and warnings.

`rp.iso8608.fit` runs its gamma GLMs by `roadprofile.iso8608.irls` (statsmodels' IRLS steps
in numpy); `fitting.statsmodels_fit` is the same fit on statsmodels' GLM, the reference.
"""

import re
import warnings

import numpy as np
import pytest

import roadprofile as rp
from roadprofile import ProfileError, Spectrum, iso8608
from roadprofile.iso8608 import fitting, irls, regression
from tests.conftest import run_python

ROADS = 200
TOLERANCE = 1e-10
# every path of the fit: fixed and free w, one-third octave and octave band means, raw values
OPTIONS = [
    {},
    {"w": None},
    {"w": 2.5},
    {"fraction": 1},
    {"fraction": 1, "w": None},
    {"fraction": None},
    {"fraction": None, "w": None},
]


def _road(i: int) -> rp.Profile:
    """Road `i` of the comparison: classes A-H, five lengths, three spacings, own seed."""
    length = (150.0, 300.0, 700.0, 1000.0, 2000.0)[i % 5]
    dx = (0.05, 0.1, 0.25)[i % 3]
    return rp.synthesize("ABCDEFGH"[i % 8], length=length, dx=dx, seed=1000 + i)


@pytest.fixture(scope="module")
def spectra():
    """The Welch PSDs (as `fit` makes them of a profile) of the 200 roads."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 0.25 m cannot reach 2.83 cycles/m: known
        return [rp.psd(_road(i), detrend="linear") for i in range(ROADS)]


def _numbers(result: iso8608.Iso8608Fit) -> np.ndarray:
    w_ci = result.w_ci or (np.nan, np.nan)
    return np.array([result.gd_n0, result.w, *result.gd_n0_ci, *w_ci])


def _assert_same(fast: iso8608.Iso8608Fit, reference: iso8608.Iso8608Fit) -> None:
    assert (fast.road_class, fast.band, fast.n_points, fast.fraction) == (
        reference.road_class,
        reference.band,
        reference.n_points,
        reference.fraction,
    )
    assert (fast.w_ci is None) == (reference.w_ci is None)
    a, b = _numbers(fast), _numbers(reference)
    finite = np.isfinite(b)
    assert np.array_equal(finite, np.isfinite(a))
    np.testing.assert_allclose(a[finite], b[finite], rtol=TOLERANCE, atol=0.0)


def _both(spectrum, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return iso8608.fit(spectrum, **options), fitting.statsmodels_fit(spectrum, **options)


@pytest.mark.parametrize("options", OPTIONS, ids=lambda o: str(o) or "default")
def test_fit_equals_the_statsmodels_glm_fit_on_200_welch_spectra(spectra, options):
    for spectrum in spectra:
        _assert_same(*_both(spectrum, **options))


@pytest.mark.parametrize("options", [{}, {"w": None}], ids=["w=2", "w=None"])
def test_fit_equals_the_statsmodels_glm_fit_on_200_band_averaged_spectra(spectra, options):
    # a spectrum of band values: fitted on them with the independent-bands interval
    for spectrum in spectra:
        _assert_same(*_both(spectrum.octave(3), **options))


@pytest.mark.parametrize("options", [{}, {"w": None}, {"fraction": None, "w": None}])
def test_fit_equals_the_statsmodels_glm_fit_when_the_estimator_is_unknown(spectra, options):
    # no Welch parameters: no leakage model, the classical GLM interval
    for spectrum in spectra[::4]:
        bare = Spectrum(spectrum.n, spectrum.gd, dn=spectrum.dn)
        _assert_same(*_both(bare, **options))


def test_fit_of_a_profile_equals_the_statsmodels_glm_fit():
    profile = _road(3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _assert_same(iso8608.fit(profile), fitting.statsmodels_fit(profile))


@pytest.mark.parametrize("seed", range(10))
def test_irls_equals_statsmodels_glm_on_weighted_offset_designs(seed):
    rng = np.random.default_rng(seed)
    size = int(rng.integers(5, 400))
    x = np.sort(rng.uniform(-4.0, 3.0, size))
    exog = np.column_stack([np.ones(size), x])
    offset = rng.normal(0.0, 0.5, size) if seed % 2 else None
    weights = np.where(rng.random(size) < 0.1, 0.5, 1.0) if seed % 3 else None
    y = np.exp(-9.0 - 2.2 * x) * rng.gamma(1.0 + seed, 1.0 / (1.0 + seed), size)
    fast = regression.numpy_glm(y, exog, offset=offset, var_weights=weights)
    reference = regression.statsmodels_glm(y, exog, offset=offset, var_weights=weights)
    assert fast.iterations == reference.fit_history["iteration"]
    assert fast.converged == reference.converged
    for name in ("params", "normalized_cov_params", "resid_pearson", "bse"):
        np.testing.assert_allclose(getattr(fast, name), getattr(reference, name), rtol=1e-12)
    assert fast.scale == pytest.approx(reference.scale, rel=1e-12)
    np.testing.assert_allclose(fast.conf_int(0.05), reference.conf_int(0.05), rtol=1e-12)


@pytest.mark.parametrize("seed", range(12))
def test_a_level_alone_in_closed_form_equals_statsmodels_and_the_irls(seed):
    # the design of a fixed waviness: one column of ones, an offset, weights or not
    rng = np.random.default_rng(100 + seed)
    size = int(rng.integers(2, 300))
    x = np.sort(rng.uniform(-4.0, 3.0, size))
    exog = np.ones((size, 1))
    offset = -2.0 * x + (rng.normal(0.0, 0.05, size) if seed % 2 else 0.0)
    weights = np.where(rng.random(size) < 0.2, 0.5, 1.0) if seed % 3 else None
    y = np.exp(-9.0 - 2.0 * x) * rng.gamma(1.0 + seed, 1.0 / (1.0 + seed), size)
    fast = regression.numpy_glm(y, exog, offset=offset, var_weights=weights)
    assert fast.iterations == 0  # the closed form: nothing iterated
    for reference in (
        regression.statsmodels_glm(y, exog, offset=offset, var_weights=weights),
        irls.gamma_log_irls(y, exog, offset=offset, var_weights=weights),
    ):
        for name in ("params", "normalized_cov_params", "resid_pearson", "bse"):
            np.testing.assert_allclose(
                getattr(fast, name), getattr(reference, name), rtol=1e-12, atol=1e-14
            )
        assert fast.scale == pytest.approx(reference.scale, rel=1e-12)
        np.testing.assert_allclose(fast.conf_int(0.05), reference.conf_int(0.05), rtol=1e-12)
    # independent of both: the score is zero, sum v (y / mu - 1) = 0 (McCullagh & Nelder 8.3)
    mu = np.exp(fast.params[0] + offset)
    v = np.ones(size) if weights is None else weights
    assert abs(np.sum(v * (y / mu - 1.0))) <= 1e-12 * size


def test_irls_solves_the_gamma_log_link_estimating_equations():
    # independent of statsmodels: at the fit, sum (y / mu - 1) x = 0 (McCullagh & Nelder 8.3)
    rng = np.random.default_rng(7)
    x = np.linspace(-2.0, 3.0, 30)
    exog = np.column_stack([np.ones(x.size), x])
    y = np.exp(-8.0 - 1.8 * x) * rng.gamma(4.0, 0.25, x.size)
    result = irls.gamma_log_irls(y, exog)
    mu = np.exp(exog @ result.params)
    np.testing.assert_allclose(exog.T @ (y / mu - 1.0), 0.0, atol=1e-8)
    # Pearson's dispersion and the covariance of a gamma GLM with log link (weights 1)
    assert result.scale == pytest.approx(np.sum((y / mu - 1.0) ** 2) / (x.size - 2), rel=1e-6)
    np.testing.assert_allclose(result.normalized_cov_params, np.linalg.inv(exog.T @ exog))
    assert result.converged


def _power_law_spectrum(gd_n0, w, dn=0.001, n_max=10.0):
    n = np.arange(0.0, n_max, dn)
    gd = np.zeros_like(n)
    gd[1:] = gd_n0 * (n[1:] / 0.1) ** -w
    return Spectrum(n, gd, dn=dn)


@pytest.mark.parametrize("options", OPTIONS, ids=lambda o: str(o) or "default")
def test_exact_power_law_is_recovered_as_by_statsmodels(options):
    spectrum = _power_law_spectrum(7e-5, 2.5 if options.get("w") == 2.5 else 2.0)
    fast, reference = _both(spectrum, **options)
    _assert_same(fast, reference)
    assert fast.gd_n0 == pytest.approx(7e-5, rel=1e-9)


def test_exact_power_law_does_not_converge_in_either_glm():
    # the dispersion is ~1e-29: the scaled deviance is rounding noise, never within 1e-8
    x = np.log(np.geomspace(0.011, 2.83, 24) / 0.1)
    exog = np.column_stack([np.ones(x.size), x])
    y = 7e-5 * np.exp(-2.0 * x)
    fast = regression.numpy_glm(y, exog)
    reference = regression.statsmodels_glm(y, exog)
    assert not fast.converged and not reference.converged
    assert fast.iterations == reference.fit_history["iteration"] == irls.MAX_ITERATIONS
    np.testing.assert_allclose(fast.params, reference.params, rtol=TOLERANCE)


@pytest.mark.parametrize("level", [1e-300, 1e-310, 1e300])
@pytest.mark.parametrize("options", [{}, {"w": None}, {"fraction": None}])
def test_levels_beyond_any_road_raise_the_same_profile_error(level, options):
    spectrum = _power_law_spectrum(level, 2.0)
    messages = []
    for fit in (iso8608.fit, fitting.statsmodels_fit):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            with pytest.raises(ProfileError) as error:
                fit(spectrum, **options)
        assert error.value.parameter == "fit"
        messages.append(str(error.value))
    assert messages[0] == messages[1]
    assert "deviance function returned a nan" in messages[0]
    # the levels named are the PSD values fitted (or their band means), not frequencies
    gd = spectrum.gd[(spectrum.n >= 0.011 * 0.999) & (spectrum.n <= 2.83 * 1.001)]
    named = re.search(r"levels (\S+) to (\S+) m\^3", messages[0]).groups()
    for value in map(float, named):
        assert gd.min() * 0.999 <= value <= gd.max() * 1.001


@pytest.mark.parametrize("fit", [iso8608.fit, fitting.statsmodels_fit])
def test_short_profile_warning_points_at_the_caller(fit):
    profile = rp.synthesize("B", length=60.0, dx=0.1, seed=2)
    with pytest.warns(UserWarning, match="too short") as record:
        fit(profile)
    assert record[0].filename == __file__


def test_the_public_fit_runs_without_statsmodels():
    # every path of `fit` is the numpy IRLS: statsmodels is never imported
    code = (
        "import sys, warnings\nimport roadprofile as rp\nwarnings.simplefilter('ignore')\n"
        "p = rp.synthesize('C', length=500.0, dx=0.25, seed=1)\n"
        "for o in ({}, {'w': None}, {'fraction': 1}, {'fraction': None, 'w': None}):\n"
        "    rp.iso8608.fit(p, **o)\n"
        "rp.iso8608.fit(rp.psd(p).octave(3))\n"
        "print(any(m.split('.')[0] == 'statsmodels' for m in sys.modules))\n"
    )
    assert run_python(code) == "False"
