"""Shared machinery of the benchmarks: calibration to an ARL0, delays, timing, rows.

Calibration works on *records* of a detection statistic: for one fault-free run of
length ``L`` the running maximum of ``g_k`` only changes at a few indices, and the first
passage time of any threshold ``h`` is the first record whose value reaches ``h``.  One
pass over ``R`` runs therefore gives the first passage time of every threshold at once.
The mean time between false alarms (ARL0) is estimated from the censored first passage
times by the exponential maximum-likelihood estimate (total time on test ÷ number of
alarms; Basseville & Nikiforov 1993, Sec. 5.2: the run length of a renewal detector at
large ARL0 is close to geometric), and the threshold that meets a target ARL0 is found
by bisection on that estimate.  Its relative standard error is about
``1 / sqrt(number of alarms)``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Records",
    "records",
    "first_passage",
    "arl_from_passages",
    "arl_at",
    "calibrate_threshold",
    "bisect_monotone",
    "throughput",
    "row",
    "mean_se",
]

#: 1 false alarm per hour at 50 Hz, in samples.
ARL_HOUR = 3600 * 50


@dataclass(frozen=True)
class Records:
    """Record values of the running maximum of a statistic over one run.

    ``index[i]`` (0-based sample) is where the running maximum first reached
    ``value[i]``; ``value`` is strictly increasing.  ``length`` is the run length.
    """

    index: np.ndarray
    value: np.ndarray
    length: int


def records(stat: np.ndarray) -> Records:
    """Records of the running maximum of ``stat`` (NaN counts as -inf).

    >>> r = records(np.array([1.0, 0.5, 2.0, 2.0, 3.0]))
    >>> r.index.tolist(), r.value.tolist()
    ([0, 2, 4], [1.0, 2.0, 3.0])
    """
    s = np.asarray(stat, dtype=float)
    if s.ndim != 1 or s.size == 0:
        raise ValueError(f"stat: expected a non-empty 1-D array, got shape {s.shape}")
    s = np.where(np.isnan(s), -np.inf, s)
    run = np.maximum.accumulate(s)
    new = np.empty(s.size, dtype=bool)
    new[0] = True
    new[1:] = run[1:] > run[:-1]
    idx = np.flatnonzero(new)
    return Records(idx, run[idx], int(s.size))


def first_passage(rec: Records, h: float) -> int | None:
    """0-based index of the first sample with statistic >= h, or None (censored)."""
    i = int(np.searchsorted(rec.value, h, side="left"))
    return None if i >= rec.value.size else int(rec.index[i])


def arl_from_passages(passages: Sequence[int | None], lengths: Sequence[int]) -> float:
    """Exponential MLE of the mean run length from right-censored first passages.

    A passage at 0-based index ``i`` is a run of ``i + 1`` samples; a censored run
    (None) contributes its full length.  Returns ``inf`` when nothing alarmed.

    >>> arl_from_passages([9, None, 19], [100, 100, 100])
    65.0
    """
    total, alarms = 0.0, 0
    for p, n in zip(passages, lengths, strict=True):
        if p is None:
            total += n
        else:
            total += p + 1
            alarms += 1
    return math.inf if alarms == 0 else total / alarms


def arl_at(recs: Sequence[Records], h: float) -> tuple[float, int]:
    """(estimated ARL0, number of alarms) of threshold ``h`` over the runs."""
    ps = [first_passage(r, h) for r in recs]
    return arl_from_passages(ps, [r.length for r in recs]), sum(p is not None for p in ps)


def calibrate_threshold(recs: Sequence[Records], arl0: float, iters: int = 60) -> float:
    """Threshold whose estimated ARL0 over the fault-free runs equals ``arl0``.

    Bisection on ``h`` between the smallest and largest record value (the estimate is
    a non-decreasing step function of ``h``).  Raises ValueError when the runs are too
    short or too few for the target (no run reaches a threshold that strict).
    """
    if not recs:
        raise ValueError("recs: expected at least one run")
    lo = min(float(r.value[np.isfinite(r.value)][0]) for r in recs)
    hi = max(float(r.value[-1]) for r in recs)
    if arl_at(recs, lo)[0] > arl0:
        raise ValueError(f"arl0={arl0}: even the smallest statistic gives a longer ARL0")
    if arl_at(recs, hi)[0] < arl0:
        raise ValueError(f"arl0={arl0}: runs too short or too few to calibrate")
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if arl_at(recs, mid)[0] < arl0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def bisect_monotone(f: Callable[[float], float], lo: float, hi: float, target: float,
                    iters: int = 12, increasing: bool = True) -> float:
    """Bisection for ``f(p) = target`` with ``f`` monotone in ``p`` (bracket [lo, hi])."""
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        below = f(mid) < target
        if below == increasing:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def throughput(fn: Callable[[], object], n_samples: int, repeat: int = 3,
               min_time: float = 0.0) -> float:
    """Samples per second of ``fn()`` processing ``n_samples`` (best of ``repeat``)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
        if best > 5.0 and min_time <= 0:
            break
    return n_samples / best


def mean_se(x: Sequence[float]) -> tuple[float, float]:
    """Mean and standard error (NaN if empty)."""
    a = np.asarray(x, dtype=float)
    if a.size == 0:
        return math.nan, math.nan
    se = float(a.std(ddof=1) / math.sqrt(a.size)) if a.size > 1 else math.nan
    return float(a.mean()), se


def _clean(v: object) -> object:
    if isinstance(v, (np.floating, np.integer)):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def row(benchmark: str, metric: str, value: object, target: str | None = None,
        met: bool | None = None) -> dict:
    """One summary row in the protocol of ``bench/__main__.py``."""
    return {"benchmark": benchmark, "metric": metric, "value": _clean(value),
            "target": target, "met": None if met is None else bool(met)}
