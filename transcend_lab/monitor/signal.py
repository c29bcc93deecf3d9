"""The monitor of one signal: median filter, residual, GLR, symbols, suspension.

:func:`monitor_signal` runs the stages of the signal-to-symbol transformation
(Manders et al. 2000, Sec. II-III; docs/signals.md) on one sampled
measurement and returns its symbols at every diagnosis-step end:

1. median filter (:func:`~transcend_lab.signals.median.median_filter`);
2. nominal value and long-run noise std on the nominal window
   (:mod:`.nominal`), residual ``r = y - nominal``;
3. GLR detection and the magnitude symbol (:mod:`.magnitude`);
4. the '?' label at the detection step (:mod:`.jump`);
5. slope symbols from the step after the detection on (:mod:`.slope`);
6. suspension by the shared response rule
   (:func:`~transcend_lab.core.responses.suspension_event`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..core.checks import is_real
from ..core.responses import suspension_event
from ..core.symbols import Feature
from ..signals.derivative import estimate_derivative
from ..signals.median import median_filter
from .config import MonitorConfig, samples_per_step
from .jump import jump_label
from .magnitude import Detection, magnitude_symbols
from .nominal import batch_length, noise_margin_factor, nominal_statistics, window_slope
from .residual import detect_changes
from .slope import slope_band, slope_symbols

__all__ = ["SignalMonitorResult", "monitor_signal", "estimate_resolution"]


@dataclass(frozen=True)
class SignalMonitorResult:
    """What :func:`monitor_signal` found on one signal.

    Attributes
    ----------
    name : str
    mu0, sigma : float
        Nominal value and GLR sigma (long-run std), signal units.  With
        ``baseline='tracking'`` and ``noise_detrend`` the nominal value is the
        nominal window's straight line at the window's end, where the observer
        starts.
    threshold : float
        GLR threshold h.
    slope_sigma : float
        Std of the derivative estimate on the nominal window (units per second).
    alarm, onset : int or None
        Sample indices of the GLR alarm and the estimated onset.
    shift : float or None
        GLR estimate of the mean shift at the alarm (signal units).
    detection_tick : int or None
        Tick (step-clock index ``m``, the step ending at sample ``m * samples_per_step``)
        in which the alarm falls.
    ticks : pandas.DataFrame
        One row per tick ``m >= 1``: ``tick``, ``sample`` (index of the step-end
        sample) and the symbol columns of :class:`~transcend_lab.monitor.SymbolTrace` except
        ``step``/``time``/``signal``; ``alarm``/``onset`` as sample indices
        (-1 before the detection tick).
    alarms, shifts : tuple
        Every alarm (sample index) and its mean-shift estimate: only the first
        unless ``config.continuing``.
    resolution : float or None
        The sensor resolution behind the sigma floor (None: no floor).
    monitored : bool
        False for a signal constant in the nominal window without a known
        resolution (warned; it never alarms).
    prediction, statistic : ndarray or None
        Per sample: the nominal prediction the residual is taken against (in
        continuing mode that of every pass, each frozen at its alarm until the
        restart; the symbols use the first pass), and the GLR decision function.
    """

    name: str
    mu0: float
    sigma: float
    threshold: float
    slope_sigma: float
    alarm: int | None
    onset: int | None
    shift: float | None
    detection_tick: int | None
    ticks: pd.DataFrame
    alarms: tuple[int, ...] = ()
    shifts: tuple[float, ...] = ()
    resolution: float | None = None
    monitored: bool = True
    prediction: np.ndarray | None = None
    statistic: np.ndarray | None = None


    @property
    def jump(self) -> float | None:
        """Deprecated name of :attr:`shift` (``jump`` means the '?' label elsewhere)."""
        warnings.warn("SignalMonitorResult.jump is deprecated; use .shift (the mean shift)",
                      DeprecationWarning, stacklevel=2)
        return self.shift


def monitor_signal(
    x: np.ndarray,
    dt: float,
    nominal: tuple[int, int],
    config: MonitorConfig | None = None,
    *,
    name: str = "x",
    mu0: float | None = None,
    sigma: float | None = None,
    resolution: float | None = None,
    missing: np.ndarray | None = None,
) -> SignalMonitorResult:
    """Monitor one signal: median filter, GLR, magnitude, '?', slope and suspension.

    Parameters
    ----------
    x : array_like, shape (n,)
        Raw samples of one measurement (finite), uniformly sampled.
    dt : float
        Sample time in seconds.
    nominal : (int, int)
        Half-open sample range ``[start, stop)`` of the fault-free window;
        detection starts at sample ``stop``.
    config : MonitorConfig, optional
        Default :meth:`MonitorConfig.paper_seconds`: the paper's durations in
        seconds, so the same at any ``dt`` (at 50 Hz exactly ``MonitorConfig()``).
    name : str
        Signal name (per-signal settings such as ``jump_signals``, error
        messages).
    mu0, sigma : float, optional
        Nominal value and GLR sigma given directly (else estimated on the
        nominal window by :func:`nominal_statistics`).
    resolution : float, optional
        Sensor resolution from the recording's sidecar (used when
        ``config.resolution`` is ``'auto'``).
    missing : ndarray of bool, optional
        Samples inside a gap of the clock (placeholders): residual 0, no slope
        from a filter window reaching into them, no observer update.

    Returns
    -------
    SignalMonitorResult

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(2)
    >>> t = np.arange(2000) * 0.02                       # 40 s at 50 Hz
    >>> x = 0.1 * rng.standard_normal(t.size) + 1.0 * np.maximum(0, t - 20)  # 1 unit/s
    >>> res = monitor_signal(x, 0.02, (0, 800), name="T")
    >>> res.detection_tick, round(res.slope_sigma, 2)          # 1.39 sigma / s
    (21, 0.14)
    >>> row = res.ticks.loc[res.ticks.tick == res.detection_tick + 2].iloc[0]
    >>> row.magnitude, row.slope, bool(row.jump)
    ('+', '+', False)
    """
    cfg = config if config is not None else MonitorConfig.paper_seconds()
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.isfinite(x))[0])
        raise ValueError(f"{name}: non-finite value {x[bad]} at row {bad}")
    if not is_real(dt) or dt <= 0:
        raise ValueError(f"dt: expected a finite sample time > 0 (s), got {dt!r}")
    cfg = cfg.at(dt)
    n = x.size
    lo, hi = int(nominal[0]), int(nominal[1])
    if not 0 <= lo < hi <= n:
        raise ValueError(f"nominal: expected 0 <= start < stop <= {n}, got {nominal!r}")
    spt = samples_per_step(cfg.step_time, dt)
    miss = np.zeros(n, dtype=bool) if missing is None else np.asarray(missing, dtype=bool)
    if miss.shape != (n,):
        raise ValueError(f"missing: expected {n} flags, got shape {miss.shape}")

    # 1-2. median filter, nominal statistics (with the quantisation floor), residual
    y = median_filter(x, cfg.median_length)
    q = _resolution(cfg.resolution_for(name), resolution, x[lo:hi][~miss[lo:hi]])
    reference = None
    if sigma is None:
        ynom = y[lo:hi][~miss[lo:hi]]
        lags = cfg.noise_lags if cfg.noise_lags is not None else cfg.median_length - 1
        if ynom.size >= 20 and _is_constant(ynom):
            if q is None:
                warnings.warn(f"{name}: constant in the nominal window (no noise, no known "
                              f"resolution); not monitored. Give its resolution or "
                              f"MonitorConfig(sigma={{{name!r}: ...}}) to monitor it",
                              UserWarning, stacklevel=2)
                return _unmonitored(name, x, y, spt, float(np.mean(ynom)), cfg, dt)
            m_est, sigma = float(np.mean(ynom)), 0.0
        else:
            batch = (None if cfg.noise_batch_s is None
                     else max(1, int(round(cfg.noise_batch_s / dt))))
            m_est, sigma = nominal_statistics(ynom, name, lags=lags,
                                              estimator=cfg.noise_estimator, batch=batch,
                                              detrend=cfg.noise_detrend)
            used = (batch_length(ynom.size, batch) if cfg.noise_estimator == "batch_means"
                    else None)
            sigma *= noise_margin_factor(cfg.noise_margin, lags, ynom.size, batch=used)
            if cfg.noise_detrend and cfg.baseline == "tracking":
                # the window drifts along its line: the observer starts where the line
                # ends, not at the window's mean (half the drift behind)
                idx = np.flatnonzero(~miss[lo:hi]).astype(float)
                m_est += window_slope(ynom, idx) * (idx[-1] - idx.mean())
        if q is not None:
            sigma = max(sigma, q / math.sqrt(12.0))
        if mu0 is None:
            mu0 = m_est
            reference = ynom.size
    elif mu0 is None:
        mu0 = float(np.mean(y[lo:hi]))
        reference = hi - lo
    mu0, sigma = float(mu0), float(sigma)
    if not sigma > 0 or not math.isfinite(sigma):
        raise ValueError(f"{name}: sigma must be a finite number > 0, got {sigma!r}")
    h = cfg.glr_h(dt)

    # 3. detection from the end of the nominal window on (docs/signals.md section 12:
    # the prediction the residual is taken against, continuing mode)
    ch = detect_changes(y, hi, mu0, sigma, h, cfg.glr_window, kind=cfg.baseline,
                        gain=min(1.0, dt / cfg.baseline_time), missing=miss,
                        continuing=cfg.continuing,
                        settle=int(round(cfg.settling_time / dt)),
                        rebase=max(1, int(round(cfg.rebaseline_time / dt))),
                        reference=reference if _corrected(cfg) else None,
                        clip=cfg.glr_clip)
    r = y - ch.prediction
    if miss.any():
        r[miss] = 0.0
    first_alarm = ch.alarms[0] if ch.alarms else None
    det = Detection(ch.statistic, None if first_alarm is None else first_alarm.alarm,
                    None if first_alarm is None else first_alarm.onset,
                    None if first_alarm is None else first_alarm.shift)

    # derivative (per second), its nominal noise and the '0' band
    n_taps = cfg.slope_length_for(name)
    d = estimate_derivative(y, dt, n_taps)
    if miss.any():  # no slope from a filter window that reaches into a gap
        reach = np.convolve(miss.astype(float), np.ones(n_taps))[:n] > 0
        d[reach] = np.nan
    band, slope_sigma = slope_band(d[lo:hi], cfg.slope_for(name), cfg.slope_z)

    # the step clock: tick m ends at sample m * spt
    ticks = np.arange(1, (n - 1) // spt + 1)
    ends = ticks * spt
    m_det = None if det.alarm is None else max(1, -(-det.alarm // spt))
    first = ticks.size if m_det is None else min(m_det - 1, ticks.size)

    jumps = np.zeros(ticks.size, dtype=bool)
    jstat = np.full(ticks.size, np.nan)
    if m_det is None:
        mags = ["0"] * ticks.size
        slopes: list[str | None] = [None] * ticks.size
    else:
        assert det.shift is not None and det.onset is not None
        mag_syms = magnitude_symbols(r, sigma, ends, spt, first, det.shift, cfg.magnitude_z)
        slope_syms = slope_symbols(d, band, ends, first, cfg.zero_slope_count)
        mags = [s.value for s in mag_syms]
        slopes = [None if s is None else s.value for s in slope_syms]
        # 4. the '?' label at the detection step
        if first < ticks.size and cfg.jump_for(name):
            jumps[first], jstat[first] = jump_label(
                r, sigma, det.onset, det.alarm, hi, pre=cfg.jump_pre, post=cfg.jump_post,
                threshold=cfg.jump_threshold, dt=dt, samples_per_step=spt,
                within_step=cfg.jump_within_step)

    # 6. suspension
    suspended = np.zeros(ticks.size, dtype=bool)
    suspension: list[str | None] = [None] * ticks.size
    if m_det is not None and first < ticks.size and cfg.suspend_for(name):
        features = [Feature(mags[i], slopes[i], bool(jumps[i])) for i in range(first, ticks.size)]
        ev = suspension_event(features, settled=cfg.suspend_settled)
        if ev is not None:
            suspended[first + ev[0]:] = True
            suspension[first + ev[0]] = ev[1]

    after = (ticks >= m_det) if m_det is not None else np.zeros(ticks.size, dtype=bool)
    frame = pd.DataFrame({
        "tick": ticks.astype(int),
        "sample": ends.astype(int),
        "magnitude": pd.Series(mags, dtype=object),
        "slope": pd.Series(slopes, dtype=object),
        "jump": jumps,
        "suspended": suspended,
        "suspension": pd.Series(suspension, dtype=object),
        "residual": r[ends] if ticks.size else np.zeros(0),
        "statistic": det.statistic[ends] if ticks.size else np.zeros(0),
        "slope_value": d[ends] if ticks.size else np.zeros(0),
        "alarm": np.where(after, det.alarm if det.alarm is not None else -1, -1),
        "onset": np.where(after, det.onset if det.onset is not None else -1, -1),
        "shift": np.where(after, det.shift if det.shift is not None else np.nan, np.nan),
        "jump_statistic": jstat,
    })
    return SignalMonitorResult(name, mu0, sigma, h, slope_sigma, det.alarm, det.onset, det.shift,
                               m_det, frame, alarms=tuple(a.alarm for a in ch.alarms),
                               shifts=tuple(a.shift for a in ch.alarms), resolution=q,
                               prediction=ch.every_prediction, statistic=ch.statistic)


def _corrected(cfg: MonitorConfig) -> bool:
    """Whether the two-sample GLR applies (``reference_correction`` and its conditions)."""
    w = cfg.glr_window
    return bool(cfg.reference_correction) and cfg.baseline == "constant" \
        and w is not None and w <= 2048


def _is_constant(y: np.ndarray) -> bool:
    mu = float(np.mean(y))
    return float(np.max(y) - np.min(y)) <= 1e-12 * max(1.0, abs(mu))


def estimate_resolution(x: np.ndarray) -> float | None:
    """Smallest step between distinct values of ``x`` (None with fewer than two).

    The quantisation step of a sensor whose readings sit on a grid (an integer
    flow reading: 1; the SKAB pressure: 0.328 bar); for noisy float readings it
    is far below the noise and the floor ``resolution / sqrt(12)`` changes nothing.

    >>> estimate_resolution(np.array([32.0, 33.0, 32.0, 31.0]))
    1.0
    """
    u = np.unique(np.asarray(x, dtype=float))
    if u.size < 2:
        return None
    return float(np.min(np.diff(u)))


def _resolution(setting: float | str | None, given: float | None,
                x_nominal: np.ndarray) -> float | None:
    """The resolution to floor sigma with: config number > sidecar > estimate ('auto')."""
    if setting is None:
        return None
    if setting != "auto":
        return float(setting)
    if given is not None:
        return float(given)
    return estimate_resolution(x_nominal)


def _unmonitored(name: str, x: np.ndarray, y: np.ndarray, spt: int, mu0: float,
                 cfg: MonitorConfig, dt: float) -> SignalMonitorResult:
    """The result for a signal that cannot be monitored: never an alarm, NaN numbers."""
    n = x.size
    ticks = np.arange(1, (n - 1) // spt + 1)
    ends = ticks * spt
    k = ticks.size
    frame = pd.DataFrame({
        "tick": ticks.astype(int), "sample": ends.astype(int),
        "magnitude": pd.Series(["0"] * k, dtype=object),
        "slope": pd.Series([None] * k, dtype=object), "jump": np.zeros(k, dtype=bool),
        "suspended": np.zeros(k, dtype=bool), "suspension": pd.Series([None] * k, dtype=object),
        "residual": (y[ends] - mu0) if k else np.zeros(0), "statistic": np.full(k, np.nan),
        "slope_value": np.full(k, np.nan), "alarm": np.full(k, -1), "onset": np.full(k, -1),
        "shift": np.full(k, np.nan), "jump_statistic": np.full(k, np.nan),
    })
    return SignalMonitorResult(name, mu0, float("nan"), cfg.glr_h(dt), float("nan"), None, None,
                               None, None, frame, monitored=False)
