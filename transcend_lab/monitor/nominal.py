"""Nominal value and noise level of one signal, from its fault-free stretch.

The paper takes "the steady state values" as nominal values (Manders et al.
2000, Sec. III).  The GLR adds residuals up, so the sigma it needs is the
*long-run* standard deviation of the median-filtered residual, not its
per-sample one (docs/signals.md section 2).
"""

from __future__ import annotations

import math

import numpy as np

from ..signals.median import long_run_variance

__all__ = ["nominal_statistics", "noise_margin_factor", "batch_length", "detrend_bias",
           "window_slope"]


def nominal_statistics(y: np.ndarray, name: str = "x", *, lags: int = 4,
                       estimator: str = "autocov", batch: int | None = None,
                       detrend: bool = False) -> tuple[float, float]:
    """Nominal value and long-run noise std of a median-filtered fault-free stretch.

    Parameters
    ----------
    y : ndarray
        Median-filtered samples of the nominal window (signal units).
    name : str
        Signal name for error messages.
    lags : int, default 4
        'autocov': the long-run variance ``gamma_0 + 2 sum_{k=1..lags} gamma_k``
        from the sample autocovariances; with white raw noise a median filter of
        length L correlates samples up to lag L - 1 only, so ``lags = L - 1`` is
        exact (no truncation bias).
    estimator : {'autocov', 'batch_means'}
        'batch_means': overlapping batch means
        (:func:`~transcend_lab.signals.median.long_run_variance`, batch
        ``max(10, sqrt(n))``, or ``batch``), for coloured raw noise.
    batch : int, optional
        Batch length (samples) of 'batch_means'; at most half the window.  A
        batch as long as the GLR window measures the variance at the time
        scale the GLR sums over, which is what its false-alarm rate depends on
        when the noise has slow components (docs/signals.md section 12).
    detrend : bool, default False
        Estimate the noise around the window's least-squares straight line
        instead of its mean: a drift inside the window is not counted as noise
        (a drift-following residual, ``baseline='tracking'``, does not see it
        either).  The variance is divided by :func:`detrend_bias`, so that on
        stationary noise the estimate stays unbiased.  The returned mean is the
        window's mean either way.

    Returns
    -------
    (mean, sigma) : (float, float)
        The mean (Sec. III: steady-state values are the nominal values) and the
        square root of the long-run variance: the sigma the GLR needs after a
        median filter (docs/signals.md section 2).

    Notes
    -----
    Precision on 400 samples (8 s at 50 Hz) of median-filtered white noise,
    2000 Monte Carlo runs, variance relative to the true 1.245 sigma^2:
    'autocov' mean 0.975, std 0.18 (5 % quantile 0.70); 'batch_means' with
    batch 20: mean 0.92, std 0.27 (5 % quantile 0.54).  The false-alarm rate
    depends exponentially on this (h / sigma^2 scaling), so use a nominal
    window of a minute or more, or give sigma directly.

    Raises
    ------
    ValueError
        If fewer than 20 samples, or the noise is zero (a constant signal).

    Examples
    --------
    >>> import numpy as np
    >>> from transcend_lab.signals.median import median_filter
    >>> e = np.random.default_rng(1).normal(size=100_000)
    >>> mu, s = nominal_statistics(median_filter(e))
    >>> round(s**2 / 1.25, 1)
    1.0

    A drift of 20 noise sigmas across the window is noise to the mean, not to
    the line:

    >>> x = np.random.default_rng(2).normal(size=400) + np.linspace(0, 20, 400)
    >>> [round(nominal_statistics(x, detrend=d)[1], 1) for d in (False, True)]
    [17.2, 0.9]
    """
    y = np.asarray(y, dtype=float)
    if y.size < 20:
        raise ValueError(f"{name}: the nominal window holds {y.size} samples; need at least 20")
    mu = float(np.mean(y))
    spread = float(np.max(y) - np.min(y))
    if spread <= 1e-12 * max(1.0, abs(mu)):
        raise ValueError(f"{name}: zero noise in the nominal window (constant signal); "
                         f"give its sigma in MonitorConfig(sigma={{{name!r}: ...}})")
    if estimator not in ("autocov", "batch_means"):
        raise ValueError(f"estimator: expected 'autocov' or 'batch_means', got {estimator!r}")
    n = y.size
    lags = int(min(lags, n - 1))
    used = batch_length(n, batch) if estimator == "batch_means" else None
    d = y - mu
    if detrend:
        t = np.arange(n, dtype=float) - (n - 1) / 2.0
        d = d - t * window_slope(y)
    if estimator == "batch_means":
        var = long_run_variance(d, batch=used)
    else:
        var = float(d @ d) / n + 2.0 * sum(float(d[:n - k] @ d[k:]) / n
                                           for k in range(1, lags + 1))
    if detrend:
        var /= detrend_bias(n, estimator, lags=lags, batch=used)
    if not var > 0:
        raise ValueError(f"{name}: zero long-run noise variance in the nominal window; "
                         f"give its sigma in MonitorConfig(sigma={{{name!r}: ...}})")
    return mu, math.sqrt(var)



def window_slope(y: np.ndarray, positions: np.ndarray | None = None) -> float:
    """Least-squares slope of ``y`` against ``positions`` (default ``0, 1, ...``), in
    signal units per sample: the line that ``nominal_statistics(detrend=True)`` removes.

    >>> round(window_slope(np.array([1.0, 2.0, 4.0])), 3)
    1.5
    >>> round(window_slope(np.array([1.0, 2.0, 4.0]), np.array([0.0, 1.0, 3.0])), 3)
    1.0
    """
    y = np.asarray(y, dtype=float)
    t = (np.arange(y.size, dtype=float) if positions is None
         else np.asarray(positions, dtype=float))
    t = t - t.mean()
    return float(t @ (y - y.mean())) / float(t @ t)


def detrend_bias(n: int, estimator: str = "autocov", *, lags: int = 4,
                 batch: int | None = None) -> float:
    """Expected variance estimate around the straight line over that around the mean.

    Fitting a line takes one more degree of freedom than the mean, so the
    estimate of :func:`nominal_statistics` with ``detrend=True`` is low by this
    factor; it divides by it.  Exact for white noise (a quadratic form ``x' A x``
    of the residual ``(I - P) x``, P the projection on the fitted basis, has mean
    ``sigma**2 tr((I - P) A)``); close for noise correlated over much less than
    the window.

    Parameters
    ----------
    n : int
        Samples in the nominal window (at least 3).
    estimator : {'autocov', 'batch_means'}
        As in :func:`nominal_statistics`.
    lags : int
        Truncation lag of 'autocov'.
    batch : int, optional
        Batch length [samples] of 'batch_means' (:func:`batch_length`).

    Returns
    -------
    float
        The factor, below 1 (1 - 1/n for the per-sample variance).

    Examples
    --------
    >>> round(detrend_bias(400, "autocov", lags=0), 4)     # (n - 2) / (n - 1)
    0.9975
    >>> round(detrend_bias(400, "batch_means", batch=20), 3)  # Monte Carlo: 0.951
    0.952
    """
    n = int(n)
    if n < 3:
        raise ValueError(f"n: expected at least 3 samples, got {n}")
    t = np.arange(n, dtype=float) - (n - 1) / 2.0
    q = t / math.sqrt(float(t @ t))  # the slope's unit vector, orthogonal to the mean's
    if estimator == "batch_means":
        m = batch_length(n, batch)
        k = n - m + 1  # overlapping batches; the estimator's own factor cancels
        c = np.convolve(q, np.ones(m), mode="valid") / m  # q's batch means
        around_mean = k / m - k / n  # tr(B B') - tr(B P1 B')
        return float((around_mean - c @ c) / around_mean)
    if estimator == "autocov":
        k = int(min(lags, n - 1))
        around_mean = (n - 1) - 2.0 * sum((n - j) / n for j in range(1, k + 1))
        slope = float(q @ q) + 2.0 * sum(float(q[:n - j] @ q[j:]) for j in range(1, k + 1))
        return float((around_mean - slope) / around_mean)
    raise ValueError(f"estimator: expected 'autocov' or 'batch_means', got {estimator!r}")


def batch_length(n: int, batch: int | None = None) -> int:
    """The batch length [samples] of ``'batch_means'`` on ``n`` nominal samples.

    ``batch`` when given, else ``max(10, sqrt(n))``; at most half the window.

    >>> batch_length(400), batch_length(400, 300)
    (20, 200)
    """
    b = max(10, round(math.sqrt(n))) if batch is None else max(1, int(batch))
    return int(min(b, n // 2))


def noise_margin_factor(margin: float, lags: int, n: int, batch: int | None = None) -> float:
    """Factor on the estimated long-run *std*: one standard error of the variance estimate.

    ``sqrt(1 + margin * se)`` with ``se`` the relative standard error of the
    long-run variance estimate on ``n`` samples, so that a short nominal window
    does not make the false-alarm rate collapse (see
    :class:`~transcend_lab.monitor.MonitorConfig` ``noise_margin``):

    * the truncated autocovariance sum with lag ``K = lags`` (``batch`` None):
      ``se = sqrt(2 (2 K + 1) / n)`` (Bartlett 1946);
    * overlapping batch means of length ``batch``: ``se = sqrt(4 batch / (3 n))``
      (Meketon & Schmeiser 1984; the Bartlett lag window of that width).

    >>> round(noise_margin_factor(1.0, 4, 400) ** 2, 2)
    1.21
    >>> round(noise_margin_factor(1.0, 0, 400, batch=20) ** 2, 2)
    1.26
    """
    if batch is not None:
        return math.sqrt(1.0 + margin * math.sqrt(4.0 * int(batch) / (3.0 * n)))
    return math.sqrt(1.0 + margin * math.sqrt(2.0 * (2 * lags + 1) / n))
