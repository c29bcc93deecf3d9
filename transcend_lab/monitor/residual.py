"""Residuals against a nominal prediction, and detection that keeps going.

The paper takes the residual against a constant nominal value, the mean of the
fault-free window (Manders et al. 2000, Sec. III).  On real plants the nominal
value drifts (temperatures, flow, vibration: 2-13 noise sigma over an hour on
the SKAB testbed), and against a constant the GLR then alarms on the drift.
Here the residual is ``r_k = y_k - p_k`` with a prediction ``p`` of the nominal
value (docs/signals.md section 12):

* ``'constant'``: ``p_k = mu0`` (the paper);
* ``'tracking'``: a local-level observer, ``p_{k+1} = p_k + a (y_k - p_k)`` with
  ``a = dt / baseline_time``, started at ``mu0`` at the end of the nominal
  window: the steady-state Kalman filter of the model "level = random walk,
  measurement = level + noise" (Harvey 1989, Sec. 2.3), i.e. exponential
  smoothing.  It follows drift slower than ``baseline_time`` and passes
  changes faster than it; its prediction uses samples before ``k`` only
  (causal), is frozen at an alarm, and ignores samples marked missing.

:func:`detect_changes` runs the GLR on that residual and, in continuing mode,
after each alarm skips ``settle`` samples, re-estimates the nominal value on
``rebase`` samples and starts again (change-point studies).

Examples
--------
>>> import numpy as np
>>> y = np.r_[np.zeros(300), np.full(300, 2.0)] + 0.5 * np.random.default_rng(0).normal(size=600)
>>> runs = detect_changes(y, 100, 0.0, 0.5, 10.0, 50, continuing=True, settle=50, rebase=50)
>>> [(a.alarm, round(a.shift)) for a in runs.alarms]
[(300, 3)]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..signals.glr import glr

__all__ = ["predict_nominal", "detect_changes", "Changes", "ChangeAlarm"]


def predict_nominal(y: np.ndarray, start: int, level: float, kind: str = "constant",
                    gain: float = 0.0, missing: np.ndarray | None = None) -> np.ndarray:
    """Prediction of the nominal value for ``y[start:]``, one value per sample.

    Parameters
    ----------
    y : ndarray
        Median-filtered samples (signal units).
    start : int
        First predicted sample.
    level : float
        Nominal value at ``start`` (the nominal-window mean).
    kind : {'constant', 'tracking'}
    gain : float
        Observer gain ``a = dt / baseline_time`` in (0, 1] for ``'tracking'``.
    missing : ndarray of bool, optional
        Samples that carry no measurement (gaps): the observer does not update.

    Returns
    -------
    ndarray, shape (len(y) - start,)
        ``p_k``, from samples before ``k`` only.

    Examples
    --------
    >>> predict_nominal(np.array([0., 0., 1., 1., 1.]), 1, 0.0, 'tracking', 0.5).tolist()
    [0.0, 0.0, 0.5, 0.75]
    """
    n = y.size - start
    if kind == "constant" or n <= 0:
        return np.full(max(n, 0), float(level))
    if kind != "tracking":
        raise ValueError(f"kind: expected 'constant' or 'tracking', got {kind!r}")
    if not 0.0 < gain <= 1.0:
        raise ValueError(f"gain: expected a number in (0, 1], got {gain!r}")
    seg = y[start:]
    skip = np.zeros(n, dtype=bool) if missing is None else np.asarray(missing[start:], bool)
    out = np.empty(n)
    p = float(level)
    for i in range(n):
        out[i] = p
        if not skip[i]:
            p += gain * (seg[i] - p)
    return out


@dataclass(frozen=True)
class ChangeAlarm:
    """One alarm: sample indices of the alarm and the estimated onset, the mean shift."""

    alarm: int
    onset: int
    shift: float


@dataclass(frozen=True)
class Changes:
    """What :func:`detect_changes` found.

    Attributes
    ----------
    alarms : tuple of ChangeAlarm
        Every alarm, in time order (at most one without continuing mode).
    prediction : ndarray
        The nominal prediction the *first* alarm was found against, frozen
        after it (the residual the symbols are computed from is ``y - prediction``).
    statistic : ndarray
        GLR decision function (NaN in the nominal window; in continuing mode
        each restart overwrites it from the restart on).
    every_prediction : ndarray
        The prediction of every pass, each frozen at its alarm until the next
        restart (equal to ``prediction`` without continuing mode).
    """

    alarms: tuple[ChangeAlarm, ...]
    prediction: np.ndarray
    statistic: np.ndarray
    every_prediction: np.ndarray


def detect_changes(y: np.ndarray, start: int, level: float, sigma: float, threshold: float,
                   window: int | None, *, kind: str = "constant", gain: float = 0.0,
                   missing: np.ndarray | None = None, continuing: bool = False,
                   settle: int = 0, rebase: int = 1, reference: int | None = None,
                   clip: float | None = None) -> Changes:
    """GLR detection on ``y - prediction`` from ``start`` on, optionally continuing.

    Parameters
    ----------
    y : ndarray
        Median-filtered samples.
    start : int
        First tested sample (the end of the nominal window).
    level, sigma : float
        Nominal value and GLR noise std (signal units).
    threshold : float
        GLR threshold h.
    window : int or None
        GLR window (samples).
    kind, gain, missing
        The prediction (:func:`predict_nominal`); missing samples get residual 0
        (no evidence either way).
    continuing : bool
        After an alarm at ``a``: skip to ``a + 1 + settle``, take the mean of the
        next ``rebase`` samples as the new nominal value, restart there.
    settle, rebase : int
        Samples.
    reference : int, optional
        Samples ``level`` was estimated from: the first pass is the two-sample
        GLR (:func:`~transcend_lab.signals.glr.glr`); a re-baselined level is
        its own estimate and is not corrected.
    clip : float, optional
        The GLR decides on the residual clipped at ``+-clip * sigma`` (Huber's
        score, ``MonitorConfig.glr_clip``); the shift of an alarm is the mean of the
        unclipped residual from its onset to the alarm when it has the sign the
        clipped test found (else the clipped estimate).

    Returns
    -------
    Changes
    """
    n = y.size
    miss = np.zeros(n, dtype=bool) if missing is None else np.asarray(missing, dtype=bool)
    stat = np.full(n, np.nan)
    first_pred = np.full(n, float(level))
    every = np.full(n, float(level))
    alarms: list[ChangeAlarm] = []
    s, lev = int(start), float(level)
    while s < n:
        pred = predict_nominal(y, s, lev, kind, gain, miss)
        r = y[s:] - pred
        r[miss[s:]] = 0.0
        test = r if clip is None else np.clip(r, -clip * sigma, clip * sigma)
        res = glr(test, 0.0, sigma, threshold, window=window,
                  reference=reference if s == start else None)
        stat[s:] = res.statistic
        if res.alarm is None:
            if not alarms:
                first_pred[s:] = pred
            every[s:] = pred
            break
        a = s + int(res.alarm)
        every[s:a + 1] = pred[:a + 1 - s]
        every[a + 1:] = pred[a - s]
        if not alarms:
            first_pred[s:a + 1] = pred[:a + 1 - s]
            first_pred[a + 1:] = pred[a - s]
        shift = float(res.shift)
        if clip is not None:  # the size from the unclipped residual, the sign the test's
            raw = float(np.mean(r[int(res.onset):int(res.alarm) + 1]))
            shift = raw if raw * shift > 0 else shift
        alarms.append(ChangeAlarm(a, s + int(res.onset), shift))
        if not continuing:
            break
        b0 = a + 1 + int(settle)
        b1 = b0 + max(1, int(rebase))
        if b1 >= n:
            break
        seg = y[b0:b1][~miss[b0:b1]]
        if seg.size == 0:
            s = b1
            continue
        lev, s = float(seg.mean()), b1
    return Changes(tuple(alarms), first_pred, stat, every)
