"""Thin adapters to the peer libraries of the ``bench`` extra.

Each peer is called through its public API; where calibration needs the peer's
statistic on every sample (which the public API does not return), the adapter reads
it from the peer's own code path (detecta's ``_cusum``) or from a vectorised replica
that :func:`pagehinkley_replica_error` checks against the library sample by sample.

Peers: ``changepoint_online.Focus`` (exact GLR for a Gaussian mean by functional
pruning; Romano et al., JMLR 2023), ``river.drift.PageHinkley`` and ``ADWIN``,
``detecta.detect_cusum`` (``reference`` set to the nominal mean: a Page CUSUM) and
``ruptures.Pelt`` (offline, l2 cost).  Import errors surface when a function is
called, so ``bench`` modules import this file even without the extra.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter

__all__ = [
    "focus_statistic", "focus_first_alarm", "focus_run", "pagehinkley_run",
    "pagehinkley_statistic", "pagehinkley_first_alarm", "pagehinkley_replica_error",
    "adwin_alarms", "adwin_first_alarm",
    "detecta_statistic", "detecta_first_alarm",
    "pelt_onset",
]


# ----------------------------------------------------------------------- Focus
def _focus(mu0: float):
    from changepoint_online import Focus, Gaussian

    return Focus(Gaussian(loc=mu0))


def focus_statistic(x: np.ndarray, mu0: float, sigma: float) -> np.ndarray:
    """Focus's statistic after every sample, on ``(x - mu0) / sigma`` (log-LR units)."""
    d = _focus(0.0)
    z = ((np.asarray(x, dtype=float) - mu0) / sigma).tolist()
    out = np.empty(len(z))
    for i, v in enumerate(z):
        d.update(v)
        out[i] = d.statistic()
    return out


def focus_first_alarm(x: np.ndarray, mu0: float, sigma: float, h: float) -> int | None:
    """First 0-based index where Focus's statistic reaches ``h`` (stops there)."""
    d = _focus(0.0)
    for i, v in enumerate(((np.asarray(x, dtype=float) - mu0) / sigma).tolist()):
        d.update(v)
        if d.statistic() >= h:
            return i
    return None


def focus_run(x: np.ndarray) -> None:
    """Stream ``x`` through Focus (throughput measurement; statistic read each sample)."""
    d = _focus(0.0)
    for v in np.asarray(x, dtype=float).tolist():
        d.update(v)
        d.statistic()


# ------------------------------------------------------------------ PageHinkley
def pagehinkley_statistic(x: np.ndarray, delta: float, alpha: float = 1 - 1e-4,
                          min_instances: int = 30) -> np.ndarray:
    """Vectorised replica of river's two-sided PageHinkley test statistic (no reset).

    ``max(sum_inc - min(sum_inc), max(sum_dec) - sum_dec)`` with
    ``sum_inc_k = alpha sum_inc_{k-1} + (x_k - mean_k) - delta`` (``mean_k`` the running
    mean including ``x_k``); ``-inf`` before ``min_instances`` samples.  River alarms
    when it exceeds ``threshold``.
    """
    x = np.asarray(x, dtype=float)
    n = np.arange(1, x.size + 1)
    dev = x - np.cumsum(x) / n
    inc = lfilter([1.0], [1.0, -alpha], dev - delta)
    dec = lfilter([1.0], [1.0, -alpha], dev + delta)
    stat = np.maximum(inc - np.minimum.accumulate(inc), np.maximum.accumulate(dec) - dec)
    stat[: max(min_instances - 1, 0)] = -np.inf
    return stat


def pagehinkley_replica_error(x: np.ndarray, delta: float, alpha: float = 1 - 1e-4,
                              min_instances: int = 30) -> float:
    """Largest |replica - river| over the samples of ``x`` (river's private sums)."""
    from river.drift import PageHinkley

    ph = PageHinkley(min_instances=min_instances, delta=delta, threshold=math.inf,
                     alpha=alpha, mode="both")
    rep = pagehinkley_statistic(x, delta, alpha, min_instances)
    err = 0.0
    for i, v in enumerate(np.asarray(x, dtype=float).tolist()):
        ph.update(v)
        if i >= min_instances - 1:
            s = max(ph._sum_increase - ph._min_increase, ph._max_decrease - ph._sum_decrease)
            err = max(err, abs(s - rep[i]))
    return err


def pagehinkley_first_alarm(x: np.ndarray, delta: float, threshold: float,
                            alpha: float = 1 - 1e-4, min_instances: int = 30) -> int | None:
    """First 0-based index where river's PageHinkley flags a drift."""
    from river.drift import PageHinkley

    ph = PageHinkley(min_instances=min_instances, delta=delta, threshold=threshold,
                     alpha=alpha, mode="both")
    for i, v in enumerate(np.asarray(x, dtype=float).tolist()):
        ph.update(v)
        if ph.drift_detected:
            return i
    return None


def pagehinkley_run(x: np.ndarray, delta: float = 0.5, threshold: float = 50.0) -> None:
    """Stream ``x`` through river's PageHinkley (throughput measurement)."""
    from river.drift import PageHinkley

    ph = PageHinkley(delta=delta, threshold=threshold, mode="both")
    for v in np.asarray(x, dtype=float).tolist():
        ph.update(v)


# ------------------------------------------------------------------------ ADWIN
def adwin_alarms(x: np.ndarray, delta: float, stop_at_first: bool = False) -> list[int]:
    """0-based indices where river's ADWIN flags a drift (it keeps running after one)."""
    from river.drift import ADWIN

    d = ADWIN(delta=delta)
    out = []
    for i, v in enumerate(np.asarray(x, dtype=float).tolist()):
        d.update(v)
        if d.drift_detected:
            out.append(i)
            if stop_at_first:
                break
    return out


def adwin_first_alarm(x: np.ndarray, delta: float) -> int | None:
    """First 0-based index where a fresh ADWIN flags a drift."""
    a = adwin_alarms(x, delta, stop_at_first=True)
    return a[0] if a else None


# ---------------------------------------------------------------------- detecta
def detecta_statistic(x: np.ndarray, mu0: float, drift: float) -> np.ndarray:
    """max(g+, g-) of detecta's two-sided CUSUM with ``reference=mu0`` (never reset).

    Uses detecta's own ``_cusum`` with an infinite threshold, the code path of
    ``detect_cusum`` (which does not return the sums).
    """
    from detecta.detect_cusum import _cusum

    x = np.asarray(x, dtype=float)
    _, _, _, gp, gn, _ = _cusum(x, math.inf, drift, float(mu0), 0.05, 5)
    return np.maximum(gp, gn)


def detecta_first_alarm(x: np.ndarray, mu0: float, drift: float,
                        threshold: float) -> int | None:
    """First alarm index of ``detecta.detect_cusum(x, threshold, drift, reference=mu0)``."""
    from detecta import detect_cusum

    ta, _, _, _ = detect_cusum(np.asarray(x, dtype=float), threshold=threshold, drift=drift,
                               reference=float(mu0), show=False)
    return int(ta[0]) if len(ta) else None


# ---------------------------------------------------------------------- ruptures
def pelt_onset(x: np.ndarray, sigma: float, t0: int) -> int | None:
    """Onset estimate of ruptures ``Pelt(model='l2', jump=1)``: the breakpoint nearest t0.

    Penalty ``2 sigma^2 ln n`` (BIC for one change of mean, ruptures #4, #275).  The
    breakpoint ``b`` is the index of the first sample of the new segment.  None when
    Pelt finds no change.
    """
    import ruptures as rpt

    x = np.asarray(x, dtype=float)
    bk = rpt.Pelt(model="l2", min_size=2, jump=1).fit(x).predict(
        pen=2.0 * sigma**2 * math.log(x.size))
    bk = [b for b in bk if b < x.size]
    if not bk:
        return None
    return int(min(bk, key=lambda b: abs(b - t0)))
