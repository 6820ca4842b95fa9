"""Gamma GLMs with log link in plain numpy: by IRLS, step for step as statsmodels' GLM.fit,
or, for a level alone, in closed form.

`gamma_log_irls` fits; `gamma_log_level` fits a level (one constant column) at once;
`GlmFit` holds what the fits of `regression` read of a GLM result, under statsmodels' names.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

# statsmodels' GLM.fit defaults (method "IRLS"): the deviance criterion, its absolute
# tolerance, the iteration cap
MAX_ITERATIONS = 100
TOLERANCE = 1e-8
# the clip of statsmodels' Log link and gamma deviance (families.family.FLOAT_EPS)
_EPS = np.finfo(float).eps
# statsmodels.tools.tools.pinv_extended's cut-off of small singular values
_RCOND = 1e-15
# regression._tools._MinimalWLS's message for non-finite working values
_INFEASIBLE = "NaN, inf or invalid value detected in {0}, estimation infeasible."


@dataclass(frozen=True)
class GlmFit:
    """What the ISO 8608 fits take of a gamma GLM result (statsmodels' names).

    Attributes
    ----------
    params : ndarray
        The coefficients.
    normalized_cov_params : ndarray
        Their covariance over the scale: ``(X' W X)^-1``.
    scale : float
        The dispersion: Pearson's chi-square over the residual degrees of freedom.
    resid_pearson : ndarray
        The Pearson residuals ``(y - mu) sqrt(var_weights) / mu``.
    converged : bool
        Whether the deviance criterion was met before `MAX_ITERATIONS` steps.
    iterations : int
        The IRLS steps taken (statsmodels' ``fit_history["iteration"]``).
    """

    params: np.ndarray
    normalized_cov_params: np.ndarray
    scale: float
    resid_pearson: np.ndarray
    converged: bool
    iterations: int

    @property
    def bse(self) -> np.ndarray:
        """Standard errors of `params`: ``sqrt(diag(normalized_cov_params) scale)``."""
        return np.sqrt(np.diag(self.normalized_cov_params * self.scale))

    def conf_int(self, alpha: float = 0.05) -> np.ndarray:
        """The ``1 - alpha`` intervals of `params` (rows), normal as statsmodels' GLM's."""
        half = _normal_quantile(1 - alpha / 2) * self.bse
        return np.column_stack([self.params - half, self.params + half])


@lru_cache(maxsize=8)
def _normal_quantile(p: float) -> float:
    # scipy.stats.norm.ppf is special.ndtri, bit for bit, without importing scipy.stats
    from scipy import special

    return float(special.ndtri(p))


def _variance(mu: np.ndarray) -> np.ndarray:
    # varfuncs.Power(2): np.power(np.fabs(mu), 2.0), which numpy squares: the same bits
    return mu * mu


def _clean(x: np.ndarray) -> np.ndarray:
    # statsmodels' np.clip(x, FLOAT_EPS, np.inf), the same values (nan stays nan)
    return np.maximum(x, _EPS)


def _deviance(y, mu, var_weights, scale) -> float:
    # families.Gamma._resid_dev and Family.deviance (freq_weights are ones, and unit
    # var_weights, None here, multiply exactly)
    resid_dev = 2 * (-np.log(_clean(y / mu)) + (y - mu) / mu)
    if var_weights is not None:
        resid_dev = resid_dev * var_weights
    return (resid_dev / scale).sum()


def _rank(x: np.ndarray) -> int:
    # numpy.linalg.matrix_rank's rule: singular values above max(s) max(shape) eps; one
    # finite column: its norm, above that unless 0
    if x.shape[1] == 1 and np.isfinite(x).all():
        return int(x.any())
    s = np.linalg.svd(x, compute_uv=False)
    return int(np.count_nonzero(s > s.max() * max(x.shape) * _EPS))


def _close(a: float, b: float) -> bool:
    # numpy.allclose(a, b, atol=TOLERANCE, rtol=0) of two scalars: equal (infinities too)
    # or finite and within TOLERANCE; nan is never close
    return bool(a == b or abs(a - b) <= TOLERANCE)


def _pinv(x: np.ndarray) -> np.ndarray:
    """statsmodels.tools.tools.pinv_extended: the pseudo-inverse through the SVD."""
    u, s, vt = np.linalg.svd(x, False)
    s = np.where(s > _RCOND * np.max(s), 1.0 / np.where(s > 0, s, 1.0), 0.0)
    return np.dot(np.transpose(vt), np.multiply(s[:, np.newaxis], np.transpose(u)))


def gamma_log_irls(
    endog: np.ndarray,
    exog: np.ndarray,
    offset: np.ndarray | None = None,
    var_weights: np.ndarray | None = None,
    start_params=None,
) -> GlmFit:
    """Gamma GLM with log link by IRLS, with the dispersion by Pearson's chi-square.

    The same steps, in the same order, as ``statsmodels GLM(endog, exog,
    family=Gamma(Log()), offset=offset, var_weights=var_weights).fit(start_params,
    scale="X2")``: starting values, working response and weights, a least-squares step
    (``numpy.linalg.lstsq``) per iteration, convergence when the deviance (scaled by the
    last dispersion) changes by at most `TOLERANCE` or after `MAX_ITERATIONS` steps, and a
    last weighted least squares by pseudo-inverse for the coefficients and their
    covariance. The per-call cost of statsmodels (its model and result objects, data
    checks) is what is left out.

    Parameters
    ----------
    endog : ndarray
        The responses, above 0.
    exog : ndarray
        The design matrix (observations by coefficients).
    offset : ndarray, optional
        Added to the linear predictor.
    var_weights : ndarray, optional
        Variance weights (the inverse of each response's relative variance).
    start_params : array_like, optional
        Starting coefficients (default: statsmodels' ``(y + mean(y)) / 2`` as first mean).

    Returns
    -------
    GlmFit

    Raises
    ------
    ValueError
        With statsmodels' messages: the first deviance is nan, or the working values are
        not finite.

    References
    ----------
    P. McCullagh, J. A. Nelder, Generalized Linear Models, 2nd ed., Chapman & Hall (1989),
    ch. 2.5 (IRLS) and ch. 8 (gamma models, Pearson's dispersion).
    """
    y = np.asarray(endog, dtype=np.float64)
    x = np.asarray(exog, dtype=np.float64)
    # statsmodels adds an offset of 0.0 and multiplies by unit weights: exact, left out
    offset = None if offset is None else np.asarray(offset, dtype=np.float64)
    if var_weights is not None:
        var_weights = np.asarray(var_weights, dtype=np.float64)
    df_resid = y.shape[0] - _rank(x)
    if start_params is None:
        mu = (y + y.mean()) / 2.0
        lin_pred = np.log(_clean(mu))
    else:
        lin_pred = np.dot(x, np.asarray(start_params, dtype=np.float64))
        if offset is not None:
            lin_pred = lin_pred + offset
        mu = np.exp(lin_pred)

    def x2_scale(mu):
        resid = y - mu
        resid = resid * resid
        if var_weights is not None:
            resid = resid * var_weights
        return (resid / _variance(mu)).sum() / df_resid

    scale = x2_scale(mu)
    previous = _deviance(y, mu, var_weights, scale)
    if np.isnan(previous):
        raise ValueError(
            "The first guess on the deviance function returned a nan.  This could be a "
            "boundary  problem and should be reported."
        )
    converged, iterations = False, 0
    while iterations < MAX_ITERATIONS:
        iterations += 1
        deriv = 1.0 / _clean(mu)
        weights = 1.0 / (deriv**2 * _variance(mu))
        if var_weights is not None:
            weights = var_weights * weights
        z = lin_pred + deriv * (y - mu)
        if offset is not None:
            z = z - offset
        w_half = np.sqrt(weights)
        if not np.isfinite(w_half).all():
            raise ValueError(_INFEASIBLE.format("weights"))
        if not np.isfinite(z).all():
            raise ValueError(_INFEASIBLE.format("endog"))
        wexog = w_half[:, None] * x
        params = np.linalg.lstsq(wexog, w_half * z, rcond=-1)[0]
        lin_pred = np.dot(x, params)
        if offset is not None:
            lin_pred += offset
        mu = np.exp(lin_pred)
        deviance = _deviance(y, mu, var_weights, scale)
        scale = x2_scale(mu)
        converged = _close(previous, deviance)
        previous = deviance
        if converged:
            break
    pinv = _pinv(wexog)
    params = np.dot(pinv, w_half * z)
    lin_pred = np.dot(x, params)  # GLM.predict adds the offset, then an exposure of 0.0
    mu = np.exp(lin_pred if offset is None else lin_pred + offset)
    resid_pearson = y - mu
    if var_weights is not None:
        resid_pearson = resid_pearson * np.sqrt(var_weights)
    resid_pearson = resid_pearson / np.sqrt(_variance(mu))
    covariance = np.dot(pinv, np.transpose(pinv))
    return GlmFit(params, covariance, float(scale), resid_pearson, converged, iterations)


def gamma_log_level(
    endog: np.ndarray, offset: np.ndarray | None = None, var_weights: np.ndarray | None = None
) -> GlmFit:
    """Gamma GLM with log link of a level alone (a design of one constant column), in
    closed form; what `gamma_log_irls` converges to, without its iterations.

    With ``mu_i = exp(b + o_i)`` the estimating equation ``sum_i v_i (y_i / mu_i - 1) = 0``
    has the one root ``exp(b) = sum_i v_i y_i exp(-o_i) / sum_i v_i``: the (weighted) mean
    ratio of the responses to the offset's curve. Its working weights are all 1 (for the
    gamma variance and the log link, ``1 / (g'(mu)^2 V(mu)) = 1``), so the covariance over
    the scale is ``1 / sum_i v_i``, and the dispersion is Pearson's chi-square over
    ``n - 1``, as in `gamma_log_irls`. The level agrees with the IRLS (and statsmodels) to
    rounding (tests/iso8608/test_fast_fit.py), in a third of its time (65 against 200 us on
    a window's 21 band means, ``benchmarks/bench_fit.py``): the survey fits four class
    windows a file.

    Parameters
    ----------
    endog : ndarray
        The responses, above 0.
    offset : ndarray, optional
        Added to the linear predictor (``-w ln(n/n0)`` and the estimator's bias, for the
        ISO 8608 level at a fixed waviness).
    var_weights : ndarray, optional
        Variance weights.

    Returns
    -------
    GlmFit
        ``converged`` True and ``iterations`` 0: nothing is iterated.

    Raises
    ------
    ValueError
        With `gamma_log_irls`'s message where its first deviance would be nan (levels
        whose ratios overflow or vanish), or where the level is not finite.

    References
    ----------
    P. McCullagh, J. A. Nelder, Generalized Linear Models, 2nd ed., Chapman & Hall (1989),
    ch. 8.3 (the gamma log-likelihood and its score).
    """
    y = np.asarray(endog, dtype=np.float64)
    weights = None if var_weights is None else np.asarray(var_weights, dtype=np.float64)
    curve = np.ones_like(y) if offset is None else np.exp(np.asarray(offset, dtype=np.float64))
    ratio = y / curve
    level = float(ratio.mean() if weights is None else (weights @ ratio) / weights.sum())
    with np.errstate(all="ignore"):
        params = np.array([np.log(level)])
        lin_pred = params[0] if offset is None else params[0] + np.asarray(offset, dtype=float)
        mu = np.exp(lin_pred)
        # Pearson's residuals and chi-square by `gamma_log_irls`'s operations: the same
        # values, and the same nan where its squares underflow (levels beyond any road's)
        resid = y - mu
        squares = resid * resid
        if weights is not None:
            squares = squares * weights
            resid = resid * np.sqrt(weights)
        scale = float((squares / _variance(mu)).sum() / (y.size - 1)) if y.size > 1 else np.inf
        resid_pearson = resid / np.sqrt(_variance(mu))
        deviance = _deviance(y, mu, weights, scale)
    if not np.isfinite(params[0]) or np.isnan(deviance):
        raise ValueError(
            "The first guess on the deviance function returned a nan.  This could be a "
            "boundary  problem and should be reported."
        )
    total = float(y.size if weights is None else weights.sum())
    covariance = np.array([[1.0 / total]])
    return GlmFit(params, covariance, scale, resid_pearson, True, 0)
