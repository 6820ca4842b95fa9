"""The regressions of the ISO 8608 fit: gamma GLMs with log link, and their intervals.

Band means with sandwich intervals of their known covariance shape, or raw values; each fit
runs on a GLM engine, `ENGINES`: IRLS in numpy (`irls`, the default) or statsmodels' GLM.
"""

from __future__ import annotations

import warnings
from functools import lru_cache

import numpy as np

from roadprofile.iso8608.classtable import N0, W
from roadprofile.iso8608.estimation import BandMeans, Estimator
from roadprofile.iso8608.irls import GlmFit, gamma_log_irls, gamma_log_level

# confidence level of the intervals
_CONFIDENCE = 0.95
# the fits of w: at most this many GLMs, each on the band frequencies of the last w
_MAX_ITERATIONS = 50


@lru_cache(maxsize=1)
def _z() -> float:
    # scipy.stats.norm.ppf is this function (bit for bit); scipy.stats costs a survey's
    # workers a large share of their start to import
    from scipy import special

    return float(special.ndtri(0.5 + _CONFIDENCE / 2.0))


@lru_cache(maxsize=256)
def _t(dof: int) -> float:
    # scipy.stats.t.ppf(p, dof) is special.stdtrit(dof, p), bit for bit (as `_z`)
    from scipy import special

    return float(special.stdtrit(dof, 0.5 + _CONFIDENCE / 2.0))


def _sandwich_interval(result, exog: np.ndarray, covariance: np.ndarray) -> np.ndarray:
    """Interval of the GLM coefficients for band values of known relative covariance shape.

    The covariance of the coefficients is ``B X' C X B`` (B = (X'X)^-1, the bread of a
    gamma model with log link and unit weights; C the relative covariance of the band
    values on a Gaussian road), times the dispersion the residuals show: the sum of squared
    Pearson residuals over its expectation ``trace(C M)`` (M the residual maker). A road of
    exact amplitudes and random phases (what generators make) scatters several times less
    than a Gaussian one, lack of fit or a non-Gaussian road more; the quantile is Student's
    t on the residual degrees of freedom, as the dispersion is estimated.
    """
    bread = result.normalized_cov_params
    spread = bread @ exog.T @ covariance @ exog @ bread
    residual_maker = np.eye(exog.shape[0]) - exog @ bread @ exog.T
    resid = np.asarray(result.resid_pearson)
    dispersion = (resid @ resid) / np.trace(covariance @ residual_maker)
    dof = max(exog.shape[0] - exog.shape[1], 1)
    quantile = _t(dof)
    params = np.asarray(result.params)
    half = quantile * np.sqrt(np.diag(spread) * dispersion)
    return np.column_stack([params - half, params + half])


class Statsmodels:
    """The statsmodels names the fits use, as ``statsmodels.api`` spells them, each from its
    own public module on first use: ``statsmodels.api`` imports all of statsmodels (0.2 s
    more), and the fits need GLM alone."""

    @property
    def OLS(self):
        from statsmodels.regression.linear_model import OLS

        return OLS

    @property
    def GLM(self):
        from statsmodels.genmod.generalized_linear_model import GLM

        return GLM

    @property
    def families(self):
        from statsmodels.genmod import families

        return families

    @property
    def add_constant(self):
        from statsmodels.tools.tools import add_constant

        return add_constant


def statsmodels_glm(endog, exog, offset=None, var_weights=None, start_params=None):
    """statsmodels' ``GLM(..., family=Gamma(Log())).fit(start_params, scale="X2")``.

    The reference of `numpy_glm`; 3-4 times its time on a few dozen values (statsmodels'
    model and result objects, data checks).
    """
    from statsmodels.tools.sm_exceptions import PerfectSeparationWarning

    sm = Statsmodels()
    family = sm.families.Gamma(link=sm.families.links.Log())
    model = sm.GLM(endog, exog, family=family, offset=offset, var_weights=var_weights)
    with warnings.catch_warnings():
        # an exact power law is a perfect fit, which statsmodels flags: not a problem here
        warnings.simplefilter("ignore", PerfectSeparationWarning)
        return model.fit(start_params=start_params, scale="X2")


def numpy_glm(endog, exog, offset=None, var_weights=None, start_params=None) -> GlmFit:
    """The same fit as `statsmodels_glm`: a level alone (one column of ones: the level at a
    fixed waviness) in closed form (`irls.gamma_log_level`), equal to it to rounding;
    anything else by `irls.gamma_log_irls` (statsmodels' steps)."""
    exog = np.asarray(exog, dtype=np.float64)
    if exog.ndim == 2 and exog.shape[1] == 1 and np.all(exog == 1.0):
        return gamma_log_level(endog, offset, var_weights)
    return gamma_log_irls(endog, exog, offset, var_weights, start_params)


#: The GLM engines by name: ``fit(endog, exog, offset, var_weights, start_params)`` returning
#: an object with statsmodels' ``params``, ``normalized_cov_params``, ``scale``,
#: ``resid_pearson``, ``bse`` and ``conf_int(alpha)``.
ENGINES = {"numpy": numpy_glm, "statsmodels": statsmodels_glm}


def _with_constant(x: np.ndarray) -> np.ndarray:
    """``statsmodels.api.add_constant(x, has_constant="add")``: a column of ones, then x."""
    return np.column_stack([np.ones(x.size), x])


def band_glm(glm, bands: BandMeans, w: float | None, estimator: Estimator | None):
    """Gamma GLM, log link, of the band means on ln(n/n0), one equal weight per band.

    Its estimating equations, ``sum_b (y_b / mu_b - 1) x_b = 0``, hold in expectation
    whatever the scatter of the band means: no correction for the mean of a logarithm (which
    would need their distribution: chi-square for a Gaussian road, much narrower for a road
    of exact amplitudes and random phases). `glm` is one of `ENGINES`.
    """
    w_now = W if w is None else w
    result, exog, w_now = _band_iterations(glm, bands, w, w_now)
    if estimator is None:  # estimator unknown: the classical interval from the residuals
        interval = result.conf_int(1.0 - _CONFIDENCE)
    else:
        covariance = bands.relative_covariance(w_now, estimator)
        interval = _sandwich_interval(result, exog, covariance)
    return np.asarray(result.params), np.asarray(interval)


def _band_iterations(glm, bands: BandMeans, w: float | None, w_now: float):
    """The GLM of `band_glm`, iterated on w when it is fitted: (result, exog, w)."""
    start = None
    for _ in range(_MAX_ITERATIONS):
        if w is not None:
            exog = np.ones((bands.size, 1))
            offset = bands.log_model(w)
            # the solution with one parameter is the mean ratio: IRLS starts there
            start = [np.log(np.mean(bands.y / np.exp(offset)))]
            result = glm(bands.y, exog, offset=offset, start_params=start)
            break
        # the band frequencies depend (weakly) on w: iterate, each from the last
        exog = _with_constant(bands.x(w_now))
        result = glm(bands.y, exog, start_params=start)
        start = result.params
        w_new = float(-result.params[1])
        converged = abs(w_new - w_now) <= 1e-12 * max(1.0, abs(w_now))
        w_now = w_new
        if converged:
            break
    return result, exog, w_now


def gamma_glm(glm, values, w: float | None, estimator: Estimator | None):
    """Gamma GLM, log link, of raw PSD values (n, gd) on ln(n/n0): level (and slope).

    `glm` is one of `ENGINES`.
    """
    n, gd = values
    x = np.log(n / N0)
    weights = None
    if estimator is not None:  # the Nyquist value has half the degrees of freedom
        weights = np.where(estimator.grid_index(n) == estimator.nyquist, 0.5, 1.0)
    if w is None:
        exog, offset = _with_constant(x), None
    else:
        exog, offset = np.ones((x.size, 1)), -w * x
    result = glm(gd, exog, offset=offset, var_weights=weights)
    # neighbouring values share leakage through the window: widen for their correlation
    inflation = 1.0 if estimator is None else estimator.inflation
    params = np.asarray(result.params)
    half = _z() * np.asarray(result.bse) * np.sqrt(inflation)
    return params, np.column_stack([params - half, params + half])
