"""Fault identification after isolation: fit each candidate's fault parameter to the data.

Qualitative refinement (:mod:`transcend_lab.diagnosis.engine`) stops at the
candidates whose *signs* match the symbols; it cannot weigh magnitudes.  Fault
identification, the step the TRANSCEND line of work takes next (Mosterman and
Biswas 1999; Narasimhan and Biswas 2007), estimates the changed parameter of
every surviving candidate from the measurements by least squares and keeps the
candidates that explain the data quantitatively.

This module is the generic half and knows no physical system.  A system
supplies, per candidate, a residual function ``r(x)`` of the fitted
parameters ``x`` (measured minus simulated samples, each divided by its
sensor's noise sigma) together with the parameters' bounds; the functions here
do the rest:

* :func:`noise_sigma`, :func:`outlier_mask` -- the noise level of a fault-free
  stretch and the spikes to leave out of a fit;
* :func:`fit_least_squares` -- bounded least squares
  (``scipy.optimize.least_squares``, the ``dogbox`` trust-region method) with a
  finite-difference Jacobian;
* :func:`best_shift` -- the onset time of a response that is cheap to shift
  (grid search, then a bounded scalar refinement);
* :func:`wald_interval`, :func:`profile`, :func:`profile_interval` -- 95 %
  intervals from the Jacobian (the Wald interval, ``x +- z sqrt(C_ii)``,
  ``C = (J^T J)^-1``) or from the profile likelihood
  (``chi2(x_i) - chi2_min <= chi2_1(0.95) = 3.84``) (Bates and Watts 1988,
  ch. 2 and 6);
* :func:`model_error_covariance` -- the spread of the estimate caused by model
  parameters that are only known to within a tolerance (first order: each
  perturbed model's residual change ``dr`` moves the estimate by
  ``-(J^T J)^-1 J^T dr``), and the residual RMS those models leave that no fit
  parameter absorbs;
* :func:`aic`, :func:`likelihood_ratio` -- scores that compare candidates on
  the same data with the same sigma (Akaike 1974: ``AIC = chi2 + 2k`` for
  Gaussian errors of known variance);
* :func:`rejection_reason`, :func:`rank` -- the rejection rule and the
  ordering (accepted candidates by score, then the rejected ones).

Examples
--------
A straight line through noisy points, with its slope's 95 % interval:

>>> import numpy as np
>>> t = np.linspace(0.0, 1.0, 50)
>>> y = 2.0 * t + np.random.default_rng(0).normal(0.0, 0.1, t.size)
>>> par = [Parameter('slope', -10.0, 10.0, 1.0, 1.0)]
>>> fit = fit_least_squares(lambda x: (y - x[0] * t) / 0.1, par)
>>> round(float(fit.x[0]), 2), [round(v, 2) for v in wald_interval(fit, 0)]
(2.05, [2.0, 2.1])
>>> round(aic(fit.chi2, 1), 1) == round(fit.chi2 + 2, 1)
True
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares, minimize_scalar
from scipy.stats import chi2 as _chi2
from scipy.stats import norm as _norm
from scipy.stats import t as _t

from ..signals.median import median_filter

__all__ = ["Parameter", "FitResult", "BudgetExceeded", "noise_sigma", "outlier_mask",
           "fit_least_squares", "best_shift", "jacobian_at", "covariance", "wald_interval",
           "delta_interval", "profile", "profile_interval", "model_error_covariance",
           "ModelError", "aic", "likelihood_ratio", "block_rms", "rejection_reason", "rank",
           "indistinguishable", "OUTLIER_K", "REJECT_RMS", "INDISTINGUISHABLE_CHI2"]

#: Samples further than this many noise sigmas from the running median (length 5) are
#: spikes and left out of a fit; Gaussian noise exceeds it once in 10**6 samples.
OUTLIER_K: float = 5.0
#: A candidate is rejected when, on some sensor, its best fit leaves a residual RMS above
#: this many times what noise and model error together explain (docs/identification.md
#: section 5).
REJECT_RMS: float = 3.0
#: Two best fits whose predictions differ by less than this chi-square (in noise
#: sigmas, over the fitted samples) are indistinguishable: the 95 % point of chi2 with
#: one degree of freedom, so that not even the better of the two could be told from the
#: other by a likelihood-ratio test on data of this length and noise.
INDISTINGUISHABLE_CHI2: float = 3.841

Residuals = Callable[[np.ndarray], np.ndarray]
_METHOD = "dogbox"


# --------------------------------------------------------------------------- noise


def noise_sigma(y: np.ndarray, name: str = "y", k: float = OUTLIER_K) -> float:
    """Per-sample noise sigma of a fault-free stretch, insensitive to spikes and slow drift.

    A first guess from the median absolute deviation of the first differences
    (``1.4826 MAD / sqrt(2)``) marks the spikes (:func:`outlier_mask`); the
    estimate is then ``sqrt(mean(d^2) / 2)`` over the first differences ``d``
    of the remaining neighbouring samples.  Differences cancel a constant or
    slowly drifting level, and the mean square (unlike the MAD) is not biased
    by a coarse quantiser.

    Parameters
    ----------
    y : array, shape (N,)
        Samples of the nominal window (raw, not median-filtered), N >= 20.
    name : str
        Signal name for error messages.
    k : float
        Spike threshold in sigmas.

    Returns
    -------
    float
        sigma in the unit of ``y``.

    Raises
    ------
    ValueError
        Fewer than 20 samples, or a constant signal.

    Examples
    --------
    >>> import numpy as np
    >>> y = np.random.default_rng(3).normal(5.0, 0.3, 4000)
    >>> y[::97] += 20.0                             # spikes
    >>> round(noise_sigma(y), 2)
    0.3
    """
    y = np.asarray(y, dtype=float)
    if y.ndim != 1 or y.size < 20:
        raise ValueError(f"{name}: expected at least 20 nominal samples, got {y.size}")
    d = np.diff(y)
    s0 = 1.4826 * float(np.median(np.abs(d - np.median(d)))) / math.sqrt(2.0)
    if not s0 > 0:
        s0 = float(np.std(d)) / math.sqrt(2.0)
    if not s0 > 0:
        raise ValueError(f"{name}: zero noise in the nominal window (constant signal)")
    bad = outlier_mask(y, s0, k=k)
    keep = ~(bad[1:] | bad[:-1])
    if keep.sum() < 10:
        return s0
    return math.sqrt(float(np.mean(d[keep] ** 2)) / 2.0)


def outlier_mask(y: np.ndarray, sigma: float, length: int = 5, k: float = OUTLIER_K
                 ) -> np.ndarray:
    """True where a sample is a spike: more than ``k sigma`` from the running median.

    The centred median of ``length`` samples (the paper's outlier filter,
    Manders et al. 2000, Sec. III) follows steps and ramps exactly, so only
    isolated outliers stand out.

    Examples
    --------
    >>> import numpy as np
    >>> outlier_mask(np.array([0.0, 0.1, 9.0, 0.0, -0.1, 0.0]), 0.1).tolist()
    [False, False, True, False, False, False]
    """
    y = np.asarray(y, dtype=float)
    if y.size < length:
        return np.zeros(y.shape, dtype=bool)
    return np.abs(y - median_filter(y, length)) > k * sigma


# --------------------------------------------------------------------------- fitting


@dataclass(frozen=True)
class Parameter:
    """One fitted parameter in the coordinates the optimiser sees.

    Attributes
    ----------
    name : str
    lower, upper : float
        Bounds (``lower < upper``).
    initial : float
        Starting value, inside the bounds.
    scale : float
        Typical change (``x_scale`` of ``least_squares``); the finite-difference
        step is a small fraction of it.
    """

    name: str
    lower: float
    upper: float
    initial: float
    scale: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)
                and self.lower < self.upper):
            raise ValueError(f"{self.name}: expected finite bounds lower < upper, got "
                             f"[{self.lower}, {self.upper}]")
        if not self.scale > 0:
            raise ValueError(f"{self.name}: scale: expected > 0, got {self.scale}")


@dataclass(frozen=True)
class FitResult:
    """A least-squares fit.

    Attributes
    ----------
    names : tuple of str
    x : ndarray
        The estimate.
    residuals : ndarray
        Weighted residuals at ``x`` (dimensionless, in noise sigmas).
    jac : ndarray, shape (n, k)
        Jacobian of the weighted residuals at ``x``.
    chi2 : float
        ``sum(residuals**2)``.
    nfev : int
        Residual evaluations used.
    success : bool
    message : str
    active : tuple of bool
        Whether each parameter ended on a bound.
    """

    names: tuple[str, ...]
    x: np.ndarray
    residuals: np.ndarray
    jac: np.ndarray
    chi2: float
    nfev: int
    success: bool
    message: str
    active: tuple[bool, ...] = ()
    lower: np.ndarray = field(default_factory=lambda: np.zeros(0))
    upper: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n(self) -> int:
        """Number of residuals."""
        return int(self.residuals.size)


def _fd_steps(parameters: Sequence[Parameter], rel: float) -> np.ndarray:
    return np.array([rel * p.scale for p in parameters])


def _jacobian(fun: Residuals, x: np.ndarray, r0: np.ndarray, lower: np.ndarray,
              upper: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """Forward differences, stepping away from a bound that is too close."""
    J = np.empty((r0.size, x.size))
    for j in range(x.size):
        h = steps[j]
        if x[j] + h > upper[j]:
            h = -h
        xj = x.copy()
        xj[j] += h
        J[:, j] = (fun(xj) - r0) / h
    return J


class BudgetExceeded(Exception):
    """Raise it from a residual function to end a fit: its budget (e.g. of simulations)
    is spent, and :func:`fit_least_squares` returns the last iterate it has a Jacobian of."""


def fit_least_squares(fun: Residuals, parameters: Sequence[Parameter], *,
                      max_nfev: int = 40, rel_step: float = 0.02, xtol: float = 1e-4,
                      ftol: float = 1e-6, max_evals: int | None = None) -> FitResult:
    """Bounded nonlinear least squares ``min_x sum(fun(x)**2)``.

    ``scipy.optimize.least_squares`` (the ``dogbox`` trust-region method,
    which lands on an active bound in a few steps; Voglis and Lagaris 2004)
    with a forward-difference Jacobian whose step is ``rel_step`` times each
    parameter's ``scale``; the step is a fixed absolute one because the
    residuals come from an ODE solver whose error is about 1e-5 of the signal,
    so very small steps would differentiate solver noise.

    Parameters
    ----------
    fun : callable
        ``x -> weighted residuals`` (1-D array, the same length every call).
    parameters : sequence of Parameter
    max_nfev : int
        Budget of the optimiser's own residual evaluations (each Jacobian
        costs ``len(parameters)`` more).
    rel_step : float
        Finite-difference step as a fraction of ``Parameter.scale``.
    xtol, ftol : float
        Stopping tolerances of ``least_squares`` (``x`` relative to the
        scales; relative change of the cost).
    max_evals : int, optional
        Hard cap on all evaluations of ``fun``, Jacobians included; when it is
        reached, or ``fun`` raises :class:`BudgetExceeded`, the fit returns the
        last iterate whose Jacobian it has (the iterates' costs only
        decrease), with ``success`` False.

    Returns
    -------
    FitResult
        With the Jacobian at the solution.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 3.0, 30)
    >>> y = 2.0 * np.exp(-t / 0.7)
    >>> par = [Parameter('a', 0.1, 10.0, 1.0, 1.0), Parameter('tau', 0.1, 5.0, 1.0, 0.5)]
    >>> fit = fit_least_squares(lambda x: (y - x[0] * np.exp(-t / x[1])) / 0.01, par)
    >>> np.round(fit.x, 3).tolist(), fit.success
    ([2.0, 0.7], True)
    """
    parameters = list(parameters)
    if not parameters:
        raise ValueError("parameters: expected at least one Parameter")
    lower = np.array([p.lower for p in parameters], float)
    upper = np.array([p.upper for p in parameters], float)
    x0 = np.clip(np.array([p.initial for p in parameters], float), lower, upper)
    scale = np.array([p.scale for p in parameters], float)
    steps = _fd_steps(parameters, rel_step)
    count = [0]
    last: dict[str, Any] = {}
    best: dict[str, Any] = {}

    def f(x: np.ndarray) -> np.ndarray:
        if max_evals is not None and count[0] >= max_evals:
            raise BudgetExceeded
        count[0] += 1
        r = np.asarray(fun(np.asarray(x, float)), float)
        last["x"], last["r"] = np.array(x, float), r
        return r

    def jac(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, float)
        r0 = last["r"] if "x" in last and np.array_equal(last["x"], x) else f(x)
        J = _jacobian(f, x, r0, lower, upper, steps)
        last["x"], last["r"] = x.copy(), r0
        best.update(x=x.copy(), r=r0, J=J)
        return J

    r_start = f(x0)
    if r_start.ndim != 1 or r_start.size < len(parameters):
        raise ValueError(f"fun: expected at least {len(parameters)} residuals, got shape "
                         f"{r_start.shape}")
    try:
        sol = least_squares(f, x0, jac=jac, bounds=(lower, upper), x_scale=scale,
                            method=_METHOD, max_nfev=max_nfev, xtol=xtol, ftol=ftol)
        x, r, J = np.asarray(sol.x, float), np.asarray(sol.fun, float), np.asarray(sol.jac)
        success, message = bool(sol.status > 0), str(sol.message)
    except BudgetExceeded:
        if not best:
            raise RuntimeError("fit_least_squares: the budget ended before the first "
                               "Jacobian") from None
        x, r, J = best["x"], best["r"], best["J"]
        success, message = False, f"evaluation budget ({max_evals}) spent"
    tol = 1e-6 * scale
    active = tuple(bool(x[i] <= lower[i] + tol[i] or x[i] >= upper[i] - tol[i])
                   for i in range(x.size))
    return FitResult(tuple(p.name for p in parameters), x, r, J, float(r @ r), count[0],
                     success, message, active, lower, upper)


def jacobian_at(fun: Residuals, fit: FitResult, x: np.ndarray, rel_step: float = 0.02,
                scale: Sequence[float] | None = None) -> FitResult:
    """The same fit moved to ``x``: residuals and forward-difference Jacobian there."""
    x = np.asarray(x, float)
    r = np.asarray(fun(x), float)
    sc = np.ones(x.size) if scale is None else np.asarray(scale, float)
    J = _jacobian(fun, x, r, fit.lower, fit.upper, rel_step * sc)
    return FitResult(fit.names, x, r, J, float(r @ r), fit.nfev + x.size + 1, fit.success,
                     fit.message, fit.active, fit.lower, fit.upper)


def best_shift(fun: Callable[[float], np.ndarray], lower: float, upper: float, step: float,
               grid_cost: Callable[[np.ndarray], np.ndarray] | None = None) -> float:
    """The shift ``s`` in ``[lower, upper]`` minimising ``sum(fun(s)**2)``.

    For a response that is cheap to move in time (an onset): a grid of
    ``step`` finds the best basin (oscillating responses have one local minimum
    per period), then a bounded Brent search refines within one grid cell on
    each side.  ``grid_cost``, if given, returns ``sum(fun(s)**2)`` for a whole
    array of shifts at once (the grid's cost without a Python loop).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2, 101)
    >>> y = np.where(t >= 0.73, 1.0 - np.exp(-(t - 0.73) / 0.1), 0.0)
    >>> f = lambda s: y - np.where(t >= s, 1.0 - np.exp(-(t - s) / 0.1), 0.0)
    >>> round(best_shift(f, 0.0, 1.5, 0.05), 3)
    0.73
    """
    if not upper > lower:
        return float(lower)
    grid = np.arange(lower, upper + 0.5 * step, step)
    grid = np.clip(grid, lower, upper)
    if grid_cost is None:
        cost = [float(np.sum(fun(float(s)) ** 2)) for s in grid]
    else:
        cost = [float(c) for c in grid_cost(grid)]
    i = int(np.argmin(cost))
    a, b = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, grid.size - 1)])
    if b <= a:
        return float(grid[i])
    res = minimize_scalar(lambda s: float(np.sum(fun(float(s)) ** 2)), bounds=(a, b),
                          method="bounded", options={"xatol": 1e-4 * max(step, 1e-9) + 1e-6})
    return float(res.x) if res.fun <= cost[i] else float(grid[i])


# --------------------------------------------------------------------------- intervals


def covariance(fit: FitResult) -> np.ndarray:
    """``(J^T J)^-1`` of the weighted residuals (pseudo-inverse if singular).

    With residuals in units of a correctly estimated noise sigma this is the
    asymptotic covariance of the least-squares estimate (Bates and Watts 1988,
    sec. 2.3).
    """
    JtJ = fit.jac.T @ fit.jac
    return np.linalg.pinv(JtJ, rcond=1e-12)


def _z(level: float) -> float:
    if not 0.0 < level < 1.0:
        raise ValueError(f"level: expected a probability in (0, 1), got {level}")
    return float(_norm.ppf(0.5 + level / 2.0))


def wald_interval(fit: FitResult, index: int, level: float = 0.95,
                  extra_variance: float = 0.0, extra_dof: int | None = None
                  ) -> tuple[float, float]:
    """``x_i +- q sqrt(C_ii + extra_variance)``, clipped to the parameter's bounds.

    ``extra_variance`` adds a variance from outside the noise (the model error
    of :func:`model_error_covariance`).  ``q`` is the two-sided normal quantile
    (1.96 for 95 %) when that variance is known; when it is estimated from
    ``extra_dof`` draws, the Student-t quantile with the Welch-Satterthwaite
    degrees of freedom ``(C_ii + v)^2 / (v^2 / extra_dof)`` (Satterthwaite
    1946), so that a few draws widen the interval as they should.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 50)
    >>> fit = fit_least_squares(lambda x: (t - x[0] * t) / 0.1, [Parameter('a', -5, 5, 0, 1)])
    >>> lo, hi = wald_interval(fit, 0, extra_variance=0.01)
    >>> lo4, hi4 = wald_interval(fit, 0, extra_variance=0.01, extra_dof=4)
    >>> hi4 - lo4 > hi - lo
    True
    """
    C = covariance(fit)
    v_n = max(float(C[index, index]), 0.0)
    v_m = max(float(extra_variance), 0.0)
    sd = math.sqrt(v_n + v_m)
    z = _z(level)
    if extra_dof is not None and extra_dof > 0 and v_m > 0:
        nu = (v_n + v_m) ** 2 / (v_m ** 2 / extra_dof)
        z = float(_t.ppf(0.5 + level / 2.0, nu))
    lo = float(fit.x[index] - z * sd)
    hi = float(fit.x[index] + z * sd)
    if fit.lower.size:
        lo = max(lo, float(fit.lower[index]))
        hi = min(hi, float(fit.upper[index]))
    return lo, hi


def delta_interval(fit: FitResult, grad: Sequence[float], value: float, level: float = 0.95,
                   extra_covariance: np.ndarray | None = None, extra_dof: int | None = None
                   ) -> tuple[float, float]:
    """Interval of a function ``g(x)`` of the estimate by the delta method.

    ``value +- q sqrt(grad^T (C + V) grad)`` with ``C`` the noise covariance
    (:func:`covariance`), ``V`` an extra (model-error) covariance and ``q`` as
    in :func:`wald_interval` (Student-t with Welch-Satterthwaite degrees of
    freedom when ``V`` comes from ``extra_dof`` draws).  Not clipped.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 50)
    >>> fit = fit_least_squares(lambda x: (t - x[0] * t) / 0.1, [Parameter('a', -5, 5, 0, 1)])
    >>> lo, hi = delta_interval(fit, [1.0], float(fit.x[0]))
    >>> np.allclose((lo, hi), wald_interval(fit, 0))
    True
    """
    g = np.asarray(grad, float)
    v_n = max(float(g @ covariance(fit) @ g), 0.0)
    v_m = 0.0 if extra_covariance is None else max(float(g @ extra_covariance @ g), 0.0)
    z = _z(level)
    if extra_dof is not None and extra_dof > 0 and v_m > 0:
        nu = (v_n + v_m) ** 2 / (v_m ** 2 / extra_dof)
        z = float(_t.ppf(0.5 + level / 2.0, nu))
    sd = math.sqrt(v_n + v_m)
    return float(value - z * sd), float(value + z * sd)


def profile(fun: Residuals, parameters: Sequence[Parameter], fit: FitResult, index: int,
            values: Sequence[float], *, max_nfev: int = 20) -> np.ndarray:
    """The profile of the cost: ``min chi2`` over the other parameters, for each value of one.

    Parameters
    ----------
    fun, parameters
        As for :func:`fit_least_squares`.
    fit : FitResult
        The full fit (its other parameters start each inner fit).
    index : int
        The profiled parameter.
    values : sequence of float
        Where to evaluate it (inside its bounds).

    Returns
    -------
    ndarray
        ``chi2`` at each value.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 20)
    >>> y = 3.0 * t + 1.0
    >>> par = [Parameter('a', 0, 10, 1, 1), Parameter('b', -5, 5, 0, 1)]
    >>> f = lambda x: (y - x[0] * t - x[1]) / 0.1
    >>> fit = fit_least_squares(f, par)
    >>> bool(np.all(np.diff(profile(f, par, fit, 0, [2.9, 3.0, 3.1])[[1, 2]]) > 0))
    True
    """
    parameters = list(parameters)
    others = [i for i in range(len(parameters)) if i != index]
    out = []
    for v in values:
        if not others:
            x = fit.x.copy()
            x[index] = v
            r = np.asarray(fun(x), float)
            out.append(float(r @ r))
            continue
        sub = [Parameter(parameters[i].name, parameters[i].lower, parameters[i].upper,
                         float(fit.x[i]), parameters[i].scale) for i in others]

        def g(y: np.ndarray, v: float = float(v)) -> np.ndarray:
            x = np.empty(len(parameters))
            x[index] = v
            x[others] = y
            return fun(x)

        out.append(fit_least_squares(g, sub, max_nfev=max_nfev).chi2)
    return np.asarray(out, float)


def profile_interval(values: Sequence[float], chi2: Sequence[float], chi2_min: float,
                     level: float = 0.95, inflation: float = 1.0) -> tuple[float, float]:
    """Where a profile crosses ``chi2_min + inflation * chi2_1(level)``, interpolated.

    ``values`` increasing; an end of the grid that never crosses is returned
    as the interval's end (the interval is then open towards that side).

    Examples
    --------
    >>> import numpy as np
    >>> v = np.linspace(-3, 3, 61)
    >>> [round(x, 2) for x in profile_interval(v, v ** 2, 0.0)]
    [-1.96, 1.96]
    """
    v = np.asarray(values, float)
    c = np.asarray(chi2, float)
    if v.size != c.size or v.size < 2:
        raise ValueError("values, chi2: expected two arrays of the same length >= 2")
    lim = chi2_min + inflation * float(_chi2.ppf(level, 1))
    i = int(np.argmin(c))
    lo, hi = float(v[0]), float(v[-1])
    for j in range(i, 0, -1):
        if c[j - 1] > lim >= c[j]:
            lo = float(v[j - 1] + (lim - c[j - 1]) * (v[j] - v[j - 1]) / (c[j] - c[j - 1]))
            break
    for j in range(i, v.size - 1):
        if c[j + 1] > lim >= c[j]:
            hi = float(v[j] + (lim - c[j]) * (v[j + 1] - v[j]) / (c[j + 1] - c[j]))
            break
    return lo, hi


@dataclass(frozen=True)
class ModelError:
    """What the model's parameter tolerance does to one fit.

    Attributes
    ----------
    covariance : ndarray, shape (k, k)
        Covariance of the estimate caused by the perturbed models (first order).
    rms : ndarray, shape (blocks,)
        Per block of residuals (one per sensor), the RMS residual change that
        the fit parameters cannot absorb, in noise sigmas.
    draws : int
        Number of perturbed models used.
    """

    covariance: np.ndarray
    rms: np.ndarray
    draws: int


def model_error_covariance(fit: FitResult, deltas: Sequence[np.ndarray],
                           blocks: Sequence[slice]) -> ModelError:
    """First-order effect of model-parameter errors on an estimate.

    Each perturbed model ``m`` changes the weighted residuals at the estimate by
    ``dr_m`` (perturbed minus nominal prediction, with the sign of a
    residual).  To first order the fit absorbs the part of ``dr_m`` in the
    span of the Jacobian, moving the estimate by
    ``dx_m = -(J^T J)^-1 J^T dr_m``, and leaves the rest
    ``(I - J (J^T J)^-1 J^T) dr_m`` in the residuals.  Over the draws this
    gives the covariance ``mean(dx dx^T)`` and, per block, the RMS of what is
    left (a model-error sigma to set beside the noise sigma of 1).

    Parameters
    ----------
    fit : FitResult
    deltas : sequence of arrays
        ``dr_m``, each as long as ``fit.residuals``.
    blocks : sequence of slice
        The residual blocks (sensors).

    Returns
    -------
    ModelError

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 100)
    >>> par = [Parameter('a', -9, 9, 1, 1)]
    >>> fit = fit_least_squares(lambda x: (2 * t - x[0] * t) / 0.1, par)
    >>> me = model_error_covariance(fit, [0.5 * t / 0.1, -0.5 * t / 0.1], [slice(0, 100)])
    >>> round(float(np.sqrt(me.covariance[0, 0])), 3), round(float(me.rms[0]), 6)
    (0.5, 0.0)
    """
    J = fit.jac
    k = J.shape[1]
    if not deltas:
        return ModelError(np.zeros((k, k)), np.zeros(len(blocks)), 0)
    P = np.linalg.pinv(J.T @ J, rcond=1e-12) @ J.T
    dx, left = [], []
    for d in deltas:
        d = np.asarray(d, float)
        if d.shape != fit.residuals.shape:
            raise ValueError(f"deltas: expected arrays of shape {fit.residuals.shape}, got "
                             f"{d.shape}")
        step = -(P @ d)
        dx.append(step)
        left.append(d + J @ step)
    D = np.asarray(dx)
    L = np.asarray(left)
    cov = D.T @ D / len(deltas)
    rms = np.array([math.sqrt(float(np.mean(L[:, b] ** 2))) if L[:, b].size else 0.0
                    for b in blocks])
    return ModelError(cov, rms, len(deltas))


# --------------------------------------------------------------------------- scores


def aic(chi2: float, k: int) -> float:
    """Akaike's information criterion for Gaussian errors of known sigma: ``chi2 + 2 k``.

    With the noise sigma fixed (estimated on the nominal window, not fitted),
    ``-2 log L = chi2 + const`` and the constant is the same for every
    candidate fitted to the same samples (Akaike 1974).

    >>> aic(100.0, 3)
    106.0
    """
    return float(chi2) + 2.0 * int(k)


def likelihood_ratio(chi2_a: float, chi2_b: float) -> float:
    """``L_a / L_b = exp(-(chi2_a - chi2_b) / 2)`` for the same data and sigma.

    >>> likelihood_ratio(10.0, 10.0), round(likelihood_ratio(12.0, 10.0), 4)
    (1.0, 0.3679)
    """
    return math.exp(-0.5 * (float(chi2_a) - float(chi2_b)))


def block_rms(residuals: np.ndarray, blocks: dict[str, slice | np.ndarray]) -> dict[str, float]:
    """RMS of the residuals per named block (a sensor), in the residuals' unit.

    >>> import numpy as np
    >>> block_rms(np.array([1.0, -1.0, 3.0, 3.0]), {'a': slice(0, 2), 'b': slice(2, 4)})
    {'a': 1.0, 'b': 3.0}
    """
    out = {}
    for name, b in blocks.items():
        r = np.asarray(residuals)[b]
        out[name] = float(math.sqrt(float(np.mean(r ** 2)))) if r.size else 0.0
    return out


def rejection_reason(rms_sigma: dict[str, float], model_sigma: dict[str, float] | None = None,
                     limit: float = REJECT_RMS) -> str | None:
    """Why a best fit is inconsistent with the data, or None if it is consistent.

    On each sensor the residual RMS ``rms_sigma[s]`` (noise sigmas) is set
    against what noise and model error explain together,
    ``sqrt(1 + model_sigma[s]**2)``; a ratio above ``limit`` on any sensor
    rejects the candidate.  The worst sensor is named.

    Examples
    --------
    >>> rejection_reason({'P1': 1.1, 'P2': 40.0}, {'P1': 0.5, 'P2': 2.0})
    'best fit leaves 40.0 sigma RMS on P2, 17.9 times what noise and model error explain (limit 3)'
    >>> rejection_reason({'P1': 1.1, 'P2': 4.0}, {'P1': 0.5, 'P2': 2.0}) is None
    True
    """
    model_sigma = model_sigma or {}
    worst, ratio = None, 0.0
    for s, v in rms_sigma.items():
        if not math.isfinite(v):
            return f"no finite residuals on {s}"
        q = v / math.sqrt(1.0 + float(model_sigma.get(s, 0.0)) ** 2)
        if q > ratio:
            worst, ratio = s, q
    if worst is not None and ratio > limit:
        return (f"best fit leaves {rms_sigma[worst]:.1f} sigma RMS on {worst}, {ratio:.1f} "
                f"times what noise and model error explain (limit {limit:g})")
    return None


def rank(entries: Sequence[dict[str, Any]], key: str = "score") -> list[dict[str, Any]]:
    """Entries best first: accepted ones by ascending ``key``, then the rejected ones.

    An entry without a finite score goes to the end of its group; ties keep
    the order given (so sort the input by name for a reproducible order).

    >>> rank([{'fault': 'A', 'score': 5.0, 'rejected': True},
    ...       {'fault': 'B', 'score': 9.0, 'rejected': False},
    ...       {'fault': 'C', 'score': 7.0, 'rejected': False}])[0]['fault']
    'C'
    """
    def k(e: dict[str, Any]) -> tuple[bool, bool, float]:
        s = e.get(key)
        finite = isinstance(s, (int, float)) and math.isfinite(s)
        return (bool(e.get("rejected")), not finite, float(s) if finite else 0.0)

    return sorted(entries, key=k)


def indistinguishable(residuals: dict[str, np.ndarray], limit: float = INDISTINGUISHABLE_CHI2
                      ) -> dict[str, list[str]]:
    """For each fit, the others whose predictions it cannot be told from.

    ``residuals[name]`` are a fit's weighted residuals ``(prediction - data) /
    sigma`` over the same samples, so ``residuals[a] - residuals[b]`` is the
    difference of the two predictions in noise sigmas.  When its squared sum is
    below ``limit`` (chi2, one degree of freedom, 95 %) no test on these
    samples separates the two: they are *indistinguishable on this recording*,
    whether structurally (the faults enter the model through one term) or
    because the window is too short for their difference to show.

    Examples
    --------
    >>> import numpy as np
    >>> r = {'A': np.array([1.0, -1.0]), 'B': np.array([1.5, -1.2]), 'C': np.array([4.0, 0.0])}
    >>> indistinguishable(r)
    {'A': ['B'], 'B': ['A'], 'C': []}
    """
    if isinstance(limit, bool) or not isinstance(limit, (int, float)) or not limit > 0:
        raise ValueError(f"limit: expected a chi-square > 0, got {limit!r}")
    names = list(residuals)
    vec = {n: np.asarray(residuals[n], dtype=float).ravel() for n in names}
    sizes = {v.size for v in vec.values()}
    if len(sizes) > 1:
        raise ValueError(f"residuals: expected vectors over the same samples, got sizes "
                         f"{sorted(sizes)}")
    out: dict[str, list[str]] = {n: [] for n in names}
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d = vec[a] - vec[b]
            if float(d @ d) < limit:
                out[a].append(b)
                out[b].append(a)
    return {n: sorted(v) for n, v in out.items()}
