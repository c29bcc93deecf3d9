"""Signal-to-symbol transformation: per-signal monitors and the :class:`SymbolTrace`.

The monitoring component of TRANSCEND (Manders et al. 2000, Sec. II-III) turns
sampled measurements into the qualitative features the diagnosis engine
matches against fault signatures.  Per signal:

1. **median filter** (length 5) to remove outliers (Sec. III);
2. **residual** ``r = y_filtered - nominal``; the nominal value is the mean of
   the fault-free stretch (Sec. III: "the steady state values become the
   nominal values") and the GLR sigma is the *long-run* standard deviation
   of the filtered residual there (signal.md a.1);
3. **GLR detection** of a change in mean (Sec. II-A), threshold from a design
   mean time between false alarms.  The filtered residual is smoother than
   white noise, so with the long-run sigma the white-noise threshold formula
   gives 6-7 times *fewer* false alarms than designed (Monte Carlo, median
   length 5, window 250); the threshold is set for ``arl0 /``
   :data:`ARL_INFLATION` so the measured rate is the designed one (test:
   ratio 0.98 +- 0.09 at a 100 s design, 150 alarms);
4. **magnitude symbol**: the sign of the estimated jump at the alarm; after the
   alarm the sign is tracked with hysteresis (it flips only when the mean of
   a whole step lies significantly on the other side of nominal), so a
   reverse response can be seen;
5. **'?'**: the step-versus-hinge test of
   :func:`~transcend_lab.signals.discontinuity.discontinuity_test` on the
   residual from 1 s before the GLR onset to 6 s after the alarm, and the
   alarm less than one step after the onset; reported at the detection step,
   and only on the signals of ``MonitorConfig.jump_signals`` (those that can
   change discontinuously in the model, Sec. V);
6. **slope symbol** from the step after detection on: the minimum-variance FIR
   derivative (length 25, Barford et al.), ``'0'`` when ``n`` consecutive
   derivative values lie inside the band (the paper's consecutive-values
   heuristic, Sec. IV; the band is 0.05 units/s or 3 slope-noise standard
   deviations, whichever is wider), ``'+'`` / ``'-'`` when the same ``n``
   consecutive values all lie above / below the band, else the previous
   slope symbol (the rule is symmetric: one noisy value cannot flip it);
7. **suspension** of the signal by the shared rule
   :func:`transcend_lab.responses.suspension_event` (compensatory, reverse,
   inverse); once suspended a signal stays suspended.

   There is no separate numeric "settling" rule.  The paper suspends a signal
   when it "is moving towards steady state" (Sec. IV); settling at any level,
   new or nominal, ends with the slope symbol back at ``'0'``, and the
   ``'0'`` needs ``zero_slope_count`` consecutive in-band derivative values:
   that already is the numeric steady-state test, and after a deviating slope
   it fires the compensatory response.  A rule such as "residual back inside
   the noise band for T s" would add two knobs and fire on the same records
   later than the slope test does, since the residual reaches the band after
   its slope does.  A signal that never shows a deviating slope (a pure step
   to a new constant level) gets no suspension.  That is right, because its
   transient signature still holds.

Symbols are emitted once per diagnosis step (1 s, subsampling the 0.02 s
data).  The step clock ticks at ``time[0] + m * step_time``; step 0 is the
step in which the first alarm of any signal falls, step ``n`` ends ``n`` step
lengths later (Sec. IV).

Examples
--------
>>> import numpy as np, pandas as pd
>>> rng = np.random.default_rng(0)
>>> t = np.arange(3000) * 0.02
>>> y = 10 + 0.1 * rng.standard_normal(t.size) - 1.0 * (t >= 40)
>>> frame = pd.DataFrame({"time": t, "P": y})
>>> trace = signal_to_symbol(frame, MonitorConfig(nominal_window=(0.0, 30.0)))
>>> trace.detected_at
40.0
>>> str(trace.features(0)["P"]), trace.features(1)["P"].slope
('?-', <Sym.ZERO: '0'>)
"""

from __future__ import annotations

import math
import numbers
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import pandas as pd

from .recording import check_samples
from .responses import suspension_event
from .signals.derivative import estimate_derivative
from .signals.discontinuity import discontinuity_test
from .signals.glr import glr
from .signals.median import long_run_variance, median_filter
from .symbols import Feature, Sym

__all__ = ["MonitorConfig", "SignalMonitorResult", "SymbolTrace", "monitor_signal",
           "signal_to_symbol", "nominal_statistics", "ARL_INFLATION"]

#: Ratio of the measured mean time between false alarms of the GLR on
#: median-filtered white noise (sigma = exact long-run std) to the white-noise
#: design value of :func:`~transcend_lab.signals.arl.glr_threshold`, by median
#: length, for window 250 (Monte Carlo, 60-300 alarms per point, standard
#: error 6-12 %): length 3: 3.6, 4.0 at h = 7.7, 9.4; length 5: 6.3, 6.6, 7.1
#: at h = 7.7, 9.4, 11.1 (7.6, 9.1 for window 50); length 7: 9.7, 10.0.  The
#: filtered residual is smoother than white noise, so its cumulative sums
#: overshoot the threshold less often; the threshold is designed for
#: ``arl0 / inflation`` to give ``arl0``.  Extrapolated to the default
#: h = 13.8 the ratio may be 10-20 % larger (false alarms a little rarer).
ARL_INFLATION: Mapping[int, float] = MappingProxyType({1: 1.0, 3: 3.8, 5: 6.6, 7: 9.8})

#: Column order of a :class:`SymbolTrace`.
COLUMNS: tuple[str, ...] = (
    "step", "time", "signal", "magnitude", "slope", "jump", "suspended", "suspension",
    "residual", "statistic", "slope_value", "alarm_time", "onset_time", "jump_size",
    "jump_statistic",
)


# --------------------------------------------------------------------------- config


def _is_int(v: object) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def _is_real(v: object) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(float(v))


def _check_per_signal(name: str, value: object, check, expected: str) -> object:
    """A scalar or a mapping signal -> scalar; returns a read-only copy of a mapping."""
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise ValueError(f"{name}: mapping keys must be signal names (str), got {k!r}")
            if not check(v):
                raise ValueError(f"{name}[{k!r}]: expected {expected}, got {v!r}")
            out[k] = v
        return MappingProxyType(out)
    if not check(value):
        raise ValueError(f"{name}: expected {expected} or a mapping signal -> value, "
                         f"got {value!r}")
    return value


@dataclass(frozen=True)
class MonitorConfig:
    """Every knob of the signal-to-symbol transformation (defaults: the paper's values).

    Parameters
    ----------
    median_length : int, default 5
        Median filter length in samples (odd; Sec. III).
    step_time : float, default 1.0
        Diagnosis step in seconds; a multiple of the sample time (Sec. III:
        "symbolic feature values are computed every second").
    false_alarm_interval : float, default 86400.0
        Design mean time between false alarms, in seconds **per signal**, from
        which the GLR threshold is set (via ``glr_threshold`` and
        :data:`ARL_INFLATION`).  One day per signal: with four sensors the
        system false-alarms about once in six hours of fault-free running,
        while the threshold (h = 13.8 at 50 Hz, window 250) is only 1.32 times
        that for one per hour (10.5); delay grows about in proportion to h.
        Measured at the defaults (white noise, sigma from 40 s of nominal
        data, 100 runs each; mean delay from the change to the alarm): step
        of 0.5 sigma 143 samples ('?' in 3 %), 1 sigma 37 samples (0.73 s,
        '?' in 77 %), 2 sigma 9.2, 3 sigma 4.4 ('?' in 100 %); ramps of 0.02
        and 0.005 sigma/sample 63 and 162 samples ('?' in 0 %); sign right
        in 100 %.
    threshold : float or None, default None
        GLR threshold ``h`` given directly (overrides ``false_alarm_interval``).
    glr_window : int or None, default 250
        Largest post-change length of the GLR in samples (5 s at 50 Hz); the
        window rule M >= 4 h sigma^2 / nu^2 (signal.md a.2) keeps jumps down to
        about 0.5 sigma at full efficiency.
    arl_inflation : float or None, default None
        Factor by which the smoothed (median-filtered) residual lengthens the
        mean time between false alarms relative to white noise; None takes
        :data:`ARL_INFLATION` for ``median_length``.
    slope_length : int or mapping, default 25
        Length of the minimum-variance derivative filter in samples
        (Barford et al.; delay (N - 1)/2 samples).  Per-signal mapping allowed.
    slope_threshold : float or mapping, default 0.05
        Half-width of the ``'0'`` slope band, signal units per second (Sec. IV);
        per-signal mapping allowed (temperatures and pressures differ).
    zero_slope_count : int, default 12
        The consecutive-values heuristic: a ``'0'`` slope needs this many
        consecutive derivative samples, ending at the step end, inside the band
        (Sec. IV), and, symmetrically, a ``'+'`` (``'-'``) needs this many
        consecutive samples above (below) the band; otherwise the previous
        symbol is kept.  The paper gives no number; 12 (0.24 s at 50 Hz, about
        half the derivative filter) is set from the cooling testbed, 20 seeds
        each (end-to-end pipeline): the large leak ends refinement at step 2
        (the paper's Fig. 5) in 19/20 seeds (10/20 with 25); the small leak's
        first ``'0'`` slope comes at median step 16.5 (the paper: step 15);
        the true fault stays among the candidates in 20/20 with either value.
        False-symbol rate on nominal testbed data (10 seeds x 600 s, 4
        signals, 19,200 step ends after the nominal window, default band):
        0 step ends with 12 consecutive values on one side outside the band,
        against 52 (0.27 %, 0.25-0.29 % per signal) where the step-end value
        alone is outside, which a one-value rule turns into a false ``'+'``
        or ``'-'`` (~40 % chance per 100-step run on two pressures).
    slope_z : float, default 3.0
        Noise floor of the band: the band used is
        ``max(slope_threshold, slope_z * s)``, ``s`` the std of the derivative
        estimate on the nominal window (1.39 sigma / s for length 25 at 50 Hz,
        signal.md a.5).  0 gives the paper's fixed band.
    magnitude_z : float, default 4.0
        After the alarm the magnitude flips sign only when the mean residual of
        a whole step is beyond ``magnitude_z`` standard errors on the other side.
    jump_threshold : float, default 0.5
        Threshold of the step-versus-hinge statistic ('?' when exceeded; the
        default of :func:`~transcend_lab.signals.discontinuity.discontinuity_test`).
    jump_pre, jump_post : int, default 50, 300
        The '?' segment runs from ``jump_pre`` samples before the GLR onset to
        ``jump_post`` samples after the alarm.  The look-ahead sets the time
        scale of "discontinuous": a first-order transient of time constant tau
        looks like a hinge on a segment much shorter than tau and like a step
        on one several tau long.  300 samples (6 s at 50 Hz) label the
        testbed's large-leak pressure drops (tau about 1.2 s, 70 kPa) '?' in
        20 of 20 seeds, the small-leak pressure ramps in 0 of 20 and the
        temperatures (3 s sensor lag) in 0 of 44 alarms.  The label
        is reported at the detection step but needs this look-ahead (the
        paper's fault isolation runs off-line, Sec. III).
    jump_signals : tuple of str or None, default None
        Signals on which the '?' (discontinuity) test runs; None: all.  The
        paper (Sec. V): "abrupt change detection should only be applied to
        those signals where discontinuous changes can occur in the model"; the
        pipeline fills it from the diagnosis model (P1, P2 for the cooling
        system).  Other signals never get ``jump=True`` (their
        ``jump_statistic`` is NaN).  A name that is not among the monitored
        signals of a recording raises ValueError in :func:`signal_to_symbol`
        (rather than a warning: a misspelt name would otherwise silently turn
        the '?' off on that signal).  ``()`` turns the test off everywhere.
    jump_within_step : bool, default True
        Also require the alarm to come less than one step after the estimated
        onset (the paper: "designed to detect a discontinuous change within
        one TRANSCEND step", Sec. IV); slow, small deviations are not labelled.
        Without it the testbed temperatures got '?' in 17 of 44 alarms.
    horizon : int or None, default None
        Last step number in the trace (None: to the end of the record).
    suspend : bool or mapping, default True
        Whether transient monitoring of a signal may be suspended (per signal).
    nominal_window : (float, float) or None, default None
        Fault-free stretch ``[t0, t1]`` in seconds; overrides the recording's
        ``meta['nominal_window']``.
    signals : tuple of str or None
        Signals to monitor (None: every column but ``time``).
    nominal, sigma : mapping or None
        Per-signal nominal value and GLR sigma (long-run std) given directly
        instead of estimated from the nominal window.
    noise_estimator : {'autocov', 'batch_means'}, default 'autocov'
        Long-run variance estimator on the nominal window (see
        :func:`nominal_statistics`).
    noise_lags : int or None, default None
        Truncation lag of the 'autocov' estimator (None: ``median_length - 1``,
        exact when the raw noise is white).
    noise_margin : float, default 1.0
        The estimated long-run variance is multiplied by
        ``1 + noise_margin * sqrt(2 (2 K + 1) / n)`` (K the truncation lag, n the
        nominal samples): one standard error of the estimate (Bartlett), so a
        short nominal window does not make the false-alarm rate collapse
        (1.21 for 8 s at 50 Hz, 1.08 for 60 s).  0 turns it off.  Not applied
        to a sigma given in ``sigma``.

    Examples
    --------
    >>> MonitorConfig().median_length, MonitorConfig(slope_threshold={'T1': 0.01}).slope_for('T1')
    (5, 0.01)
    >>> MonitorConfig(step_time=0)
    Traceback (most recent call last):
    ...
    ValueError: step_time: expected a finite number > 0 (seconds), got 0
    """

    median_length: int = 5
    step_time: float = 1.0
    false_alarm_interval: float = 86400.0
    threshold: float | None = None
    glr_window: int | None = 250
    arl_inflation: float | None = None
    slope_length: int | Mapping[str, int] = 25
    slope_threshold: float | Mapping[str, float] = 0.05
    zero_slope_count: int = 12
    slope_z: float = 3.0
    magnitude_z: float = 4.0
    jump_threshold: float = 0.5
    jump_pre: int = 50
    jump_post: int = 300
    jump_within_step: bool = True
    jump_signals: tuple[str, ...] | None = None
    horizon: int | None = None
    suspend: bool | Mapping[str, bool] = True
    nominal_window: tuple[float, float] | None = None
    signals: tuple[str, ...] | None = None
    nominal: Mapping[str, float] | None = field(default=None)
    sigma: Mapping[str, float] | None = field(default=None)
    noise_estimator: str = "autocov"
    noise_lags: int | None = None
    noise_margin: float = 1.0

    def __post_init__(self) -> None:
        def pos_real(name: str, unit: str = "") -> None:
            v = getattr(self, name)
            if not _is_real(v) or float(v) <= 0:
                raise ValueError(f"{name}: expected a finite number > 0{unit}, got {v!r}")

        def nonneg_real(name: str) -> None:
            v = getattr(self, name)
            if not _is_real(v) or float(v) < 0:
                raise ValueError(f"{name}: expected a finite number >= 0, got {v!r}")

        def int_at_least(name: str, lo: int, allow_none: bool = False) -> None:
            v = getattr(self, name)
            if v is None and allow_none:
                return
            if not _is_int(v) or int(v) < lo:
                none = " or None" if allow_none else ""
                raise ValueError(f"{name}: expected an int >= {lo}{none}, got {v!r}")

        m = self.median_length
        if not _is_int(m) or m < 1 or m % 2 == 0:
            raise ValueError(f"median_length: expected an odd int >= 1, got {m!r}")
        pos_real("step_time", " (seconds)")
        pos_real("false_alarm_interval", " (seconds)")
        if self.threshold is not None:
            pos_real("threshold")
        int_at_least("glr_window", 1, allow_none=True)
        if self.arl_inflation is not None:
            pos_real("arl_inflation")
        elif m not in ARL_INFLATION and self.threshold is None:
            raise ValueError(
                f"arl_inflation: no measured value for median_length={m} (known: "
                f"{sorted(ARL_INFLATION)}); give arl_inflation or threshold")
        object.__setattr__(self, "slope_length", _check_per_signal(
            "slope_length", self.slope_length, lambda v: _is_int(v) and v >= 2, "an int >= 2"))
        object.__setattr__(self, "slope_threshold", _check_per_signal(
            "slope_threshold", self.slope_threshold,
            lambda v: _is_real(v) and v >= 0, "a finite number >= 0 (units per second)"))
        int_at_least("zero_slope_count", 1)
        nonneg_real("slope_z")
        pos_real("magnitude_z")
        if not _is_real(self.jump_threshold):
            raise ValueError(f"jump_threshold: expected a finite number, got "
                             f"{self.jump_threshold!r}")
        int_at_least("jump_pre", 0)
        int_at_least("jump_post", 0)
        if not isinstance(self.jump_within_step, (bool, np.bool_)):
            raise ValueError(f"jump_within_step: expected a bool, got {self.jump_within_step!r}")
        if self.jump_signals is not None:
            js = self.jump_signals
            if (isinstance(js, str) or not isinstance(js, (tuple, list, set, frozenset))
                    or not all(isinstance(x, str) and x for x in js)):
                raise ValueError(f"jump_signals: expected a tuple of signal names (str) or "
                                 f"None, got {js!r}")
            if isinstance(js, (tuple, list)) and len(set(js)) != len(js):
                raise ValueError(f"jump_signals: duplicated names in {js!r}")
            object.__setattr__(self, "jump_signals",
                               tuple(js) if isinstance(js, (tuple, list)) else tuple(sorted(js)))
        if self.noise_estimator not in ("autocov", "batch_means"):
            raise ValueError(f"noise_estimator: expected 'autocov' or 'batch_means', got "
                             f"{self.noise_estimator!r}")
        int_at_least("noise_lags", 0, allow_none=True)
        nonneg_real("noise_margin")
        int_at_least("horizon", 0, allow_none=True)
        object.__setattr__(self, "suspend", _check_per_signal(
            "suspend", self.suspend, lambda v: isinstance(v, (bool, np.bool_)), "a bool"))
        if self.nominal_window is not None:
            w = self.nominal_window
            if (not isinstance(w, (tuple, list)) or len(w) != 2 or not all(map(_is_real, w))
                    or float(w[0]) >= float(w[1])):
                raise ValueError(f"nominal_window: expected (t0, t1) in seconds with "
                                 f"t0 < t1, got {w!r}")
            object.__setattr__(self, "nominal_window", (float(w[0]), float(w[1])))
        if self.signals is not None:
            s = self.signals
            if isinstance(s, str) or not all(isinstance(x, str) for x in s) or len(s) == 0:
                raise ValueError(f"signals: expected a non-empty tuple of column names, got {s!r}")
            if len(set(s)) != len(s):
                raise ValueError(f"signals: duplicated names in {s!r}")
            object.__setattr__(self, "signals", tuple(s))
        for name, positive in (("nominal", False), ("sigma", True)):
            v = getattr(self, name)
            if v is None:
                continue
            if not isinstance(v, Mapping):
                raise ValueError(f"{name}: expected a mapping signal -> value or None, got {v!r}")
            object.__setattr__(self, name, _check_per_signal(
                name, v, (lambda x: _is_real(x) and x > 0) if positive else _is_real,
                "a finite number > 0" if positive else "a finite number"))

    # per-signal lookups ---------------------------------------------------------
    @staticmethod
    def _lookup(value: Any, signal: str, default: Any) -> Any:
        if isinstance(value, Mapping):
            return value.get(signal, default)
        return value

    def slope_for(self, signal: str) -> float:
        """The '0' slope band half-width for ``signal`` (units per second)."""
        return float(self._lookup(self.slope_threshold, signal, 0.05))

    def slope_length_for(self, signal: str) -> int:
        """The derivative filter length for ``signal`` (samples)."""
        return int(self._lookup(self.slope_length, signal, 25))

    def jump_for(self, signal: str) -> bool:
        """Whether the '?' test runs on ``signal`` (``jump_signals`` None or listing it)."""
        return self.jump_signals is None or signal in self.jump_signals

    def suspend_for(self, signal: str) -> bool:
        """Whether ``signal`` may be suspended."""
        return bool(self._lookup(self.suspend, signal, True))

    def glr_h(self, dt: float) -> float:
        """The GLR threshold for sample time ``dt`` (s).

        ``threshold`` if given, else ``glr_threshold(arl0 / inflation, glr_window)``
        with ``arl0 = false_alarm_interval / dt`` samples.
        """
        if self.threshold is not None:
            return float(self.threshold)
        from .signals.arl import glr_threshold

        kappa = (self.arl_inflation if self.arl_inflation is not None
                 else ARL_INFLATION[self.median_length])
        return float(glr_threshold(self.false_alarm_interval / dt / kappa, self.glr_window))


# --------------------------------------------------------------------------- nominal


def nominal_statistics(y: np.ndarray, name: str = "x", *, lags: int = 4,
                       estimator: str = "autocov") -> tuple[float, float]:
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
        ``max(10, sqrt(n))``), for coloured raw noise.

    Returns
    -------
    (mean, sigma) : (float, float)
        The mean (Sec. III: steady-state values are the nominal values) and the
        square root of the long-run variance: the sigma the GLR needs after a
        median filter (signal.md a.1).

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
    """
    y = np.asarray(y, dtype=float)
    if y.size < 20:
        raise ValueError(f"{name}: the nominal window holds {y.size} samples; need at least 20")
    mu = float(np.mean(y))
    spread = float(np.max(y) - np.min(y))
    if spread <= 1e-12 * max(1.0, abs(mu)):
        raise ValueError(f"{name}: zero noise in the nominal window (constant signal); "
                         f"give its sigma in MonitorConfig(sigma={{{name!r}: ...}})")
    if estimator == "batch_means":
        batch = int(min(max(10, round(math.sqrt(y.size))), y.size // 2))
        var = long_run_variance(y, batch=batch)
    elif estimator == "autocov":
        d = y - mu
        n = d.size
        lags = int(min(lags, n - 1))
        var = float(d @ d) / n + 2.0 * sum(float(d[:n - k] @ d[k:]) / n
                                           for k in range(1, lags + 1))
    else:
        raise ValueError(f"estimator: expected 'autocov' or 'batch_means', got {estimator!r}")
    if not var > 0:
        raise ValueError(f"{name}: zero long-run noise variance in the nominal window; "
                         f"give its sigma in MonitorConfig(sigma={{{name!r}: ...}})")
    return mu, math.sqrt(var)


# --------------------------------------------------------------------------- one signal


@dataclass(frozen=True)
class SignalMonitorResult:
    """What :func:`monitor_signal` found on one signal.

    Attributes
    ----------
    name : str
    mu0, sigma : float
        Nominal value and GLR sigma (long-run std), signal units.
    threshold : float
        GLR threshold h.
    slope_sigma : float
        Std of the derivative estimate on the nominal window (units per second).
    alarm, onset : int or None
        Sample indices of the GLR alarm and the estimated onset.
    jump : float or None
        GLR jump estimate at the alarm (signal units).
    detection_tick : int or None
        Tick (step-clock index ``m``, the step ending at sample ``m * samples_per_step``)
        in which the alarm falls.
    ticks : pandas.DataFrame
        One row per tick ``m >= 1``: ``tick``, ``sample`` (index of the step-end
        sample) and the symbol columns of :class:`SymbolTrace` except
        ``step``/``time``/``signal``; ``alarm``/``onset`` as sample indices
        (-1 before the detection tick).
    """

    name: str
    mu0: float
    sigma: float
    threshold: float
    slope_sigma: float
    alarm: int | None
    onset: int | None
    jump: float | None
    detection_tick: int | None
    ticks: pd.DataFrame


def monitor_signal(
    x: np.ndarray,
    dt: float,
    nominal: tuple[int, int],
    config: MonitorConfig | None = None,
    *,
    name: str = "x",
    mu0: float | None = None,
    sigma: float | None = None,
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
    name : str
        Signal name (per-signal settings such as ``jump_signals``, error
        messages).
    mu0, sigma : float, optional
        Nominal value and GLR sigma given directly (else estimated on the
        nominal window by :func:`nominal_statistics`).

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
    cfg = config if config is not None else MonitorConfig()
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.isfinite(x))[0])
        raise ValueError(f"{name}: non-finite value {x[bad]} at row {bad}")
    if not _is_real(dt) or dt <= 0:
        raise ValueError(f"dt: expected a finite sample time > 0 (s), got {dt!r}")
    n = x.size
    lo, hi = int(nominal[0]), int(nominal[1])
    if not 0 <= lo < hi <= n:
        raise ValueError(f"nominal: expected 0 <= start < stop <= {n}, got {nominal!r}")
    spt = _samples_per_step(cfg.step_time, dt)

    y = median_filter(x, cfg.median_length)
    if sigma is None:
        lags = cfg.noise_lags if cfg.noise_lags is not None else cfg.median_length - 1
        m_est, sigma = nominal_statistics(y[lo:hi], name, lags=lags,
                                          estimator=cfg.noise_estimator)
        sigma *= math.sqrt(1.0 + cfg.noise_margin * math.sqrt(2.0 * (2 * lags + 1) / (hi - lo)))
        mu0 = m_est if mu0 is None else mu0
    elif mu0 is None:
        mu0 = float(np.mean(y[lo:hi]))
    mu0, sigma = float(mu0), float(sigma)
    if not sigma > 0 or not math.isfinite(sigma):
        raise ValueError(f"{name}: sigma must be a finite number > 0, got {sigma!r}")
    h = cfg.glr_h(dt)
    r = y - mu0

    # GLR from the end of the nominal window on
    stat = np.full(n, np.nan)
    alarm = onset = None
    jump = None
    if hi < n:
        res = glr(r[hi:], 0.0, sigma, h, window=cfg.glr_window)
        stat[hi:] = res.statistic
        if res.alarm is not None:
            alarm, onset, jump = hi + res.alarm, hi + res.onset, float(res.jump)

    # derivative (per second) and its nominal noise
    length = cfg.slope_length_for(name)
    d = estimate_derivative(y, dt, length)
    dn = d[lo:hi][np.isfinite(d[lo:hi])]
    slope_sigma = float(np.std(dn)) if dn.size >= 2 else float("nan")
    band = cfg.slope_for(name)
    if np.isfinite(slope_sigma):
        band = max(band, cfg.slope_z * slope_sigma)

    ticks = np.arange(1, (n - 1) // spt + 1)
    k_end = ticks * spt
    m_det = None if alarm is None else max(1, -(-alarm // spt))

    mags: list[str] = []
    slopes: list[str | None] = []
    jumps: list[bool] = []
    jstat = np.full(ticks.size, np.nan)
    cur_mag = Sym.ZERO
    cur_slope: Sym | None = None
    features: list[Feature] = []
    first_row = None
    inside = np.abs(d) < band  # NaN -> False (in none of the three)
    above = d >= band
    below = d <= -band
    zc = cfg.zero_slope_count
    for i, (m, k) in enumerate(zip(ticks, k_end, strict=True)):
        jumped = False
        if m_det is None or m < m_det:
            mags.append(Sym.ZERO.value)
            slopes.append(None)
            jumps.append(False)
            continue
        if m == m_det:
            first_row = i
            cur_mag = Sym.PLUS if jump > 0 else Sym.MINUS
            if cfg.jump_for(name):
                a0 = max(hi, onset - cfg.jump_pre)
                a1 = min(n, alarm + cfg.jump_post + 1)
                dres = discontinuity_test(r[a0:a1], sigma, cfg.jump_threshold, dt=dt)
                jumped = dres.jump and (not cfg.jump_within_step or alarm - onset < spt)
                jstat[i] = dres.statistic
        else:
            seg = r[k - spt + 1: k + 1]
            z = seg.mean() * math.sqrt(seg.size) / sigma
            if z >= cfg.magnitude_z:
                cur_mag = Sym.PLUS
            elif z <= -cfg.magnitude_z:
                cur_mag = Sym.MINUS
            if k + 1 >= zc:
                w = slice(k - zc + 1, k + 1)
                if np.all(inside[w]):
                    cur_slope = Sym.ZERO
                elif np.all(above[w]):
                    cur_slope = Sym.PLUS
                elif np.all(below[w]):
                    cur_slope = Sym.MINUS
        mags.append(cur_mag.value)
        slopes.append(None if cur_slope is None else cur_slope.value)
        jumps.append(bool(jumped))
        features.append(Feature(cur_mag, cur_slope, jumped))

    suspended = np.zeros(ticks.size, dtype=bool)
    suspension: list[str | None] = [None] * ticks.size
    if first_row is not None and cfg.suspend_for(name):
        ev = suspension_event(features)
        if ev is not None:
            idx = first_row + ev[0]
            suspended[idx:] = True
            suspension[idx] = ev[1]

    after = (ticks >= m_det) if m_det is not None else np.zeros(ticks.size, dtype=bool)
    frame = pd.DataFrame({
        "tick": ticks.astype(int),
        "sample": k_end.astype(int),
        "magnitude": pd.Series(mags, dtype=object),
        "slope": pd.Series(slopes, dtype=object),
        "jump": np.array(jumps, dtype=bool),
        "suspended": suspended,
        "suspension": pd.Series(suspension, dtype=object),
        "residual": r[k_end] if ticks.size else np.zeros(0),
        "statistic": stat[k_end] if ticks.size else np.zeros(0),
        "slope_value": d[k_end] if ticks.size else np.zeros(0),
        "alarm": np.where(after, alarm if alarm is not None else -1, -1),
        "onset": np.where(after, onset if onset is not None else -1, -1),
        "jump_size": np.where(after, jump if jump is not None else np.nan, np.nan),
        "jump_statistic": jstat,
    })
    return SignalMonitorResult(name, mu0, sigma, h, slope_sigma, alarm, onset, jump, m_det, frame)


def _samples_per_step(step_time: float, dt: float) -> int:
    s = step_time / dt
    spt = int(round(s))
    if spt < 1 or abs(spt - s) > 1e-6 * max(1.0, s):
        raise ValueError(f"step_time: expected a whole multiple of the sample time {dt} s, "
                         f"got {step_time} s")
    return spt


# --------------------------------------------------------------------------- the trace


class SymbolTrace(pd.DataFrame):
    """The monitor's output: one row per diagnosis step and signal.

    Columns: ``step`` (int), ``time`` (s, recording time at the end of the step),
    ``signal``, ``magnitude`` ('0', '+', '-'), ``slope`` ('0', '+', '-' or None),
    ``jump`` (bool, the '?'), ``suspended`` (bool), ``suspension`` (response kind
    at the step it occurs, else None), and the numbers behind the symbols:
    ``residual`` (median-filtered residual at the step end), ``statistic`` (GLR g),
    ``slope_value`` (per second), ``alarm_time``, ``onset_time``, ``jump_size``
    (GLR jump estimate), ``jump_statistic`` (step-versus-hinge statistic at the
    detection step); NaN where not applicable.

    Metadata: ``detected_at`` (recording time in s of the first alarm sample, or
    None), ``step_time`` (s), ``signals``, ``nominal`` and ``sigma`` (per-signal
    dicts), ``threshold`` (GLR h).

    Examples
    --------
    >>> t = SymbolTrace.without_detection(signals=("P1",))
    >>> len(t), t.detected_at, t.steps()
    (0, None, [])
    """

    _metadata = ["detected_at", "step_time", "signals", "nominal", "sigma", "threshold"]
    # defaults for a trace built by hand (e.g. SymbolTrace(frame))
    detected_at: float | None = None
    step_time: float | None = None
    signals: tuple[str, ...] = ()
    nominal: dict[str, float] | None = None
    sigma: dict[str, float] | None = None
    threshold: float | None = None

    @property
    def _constructor(self):
        return SymbolTrace

    @classmethod
    def without_detection(cls, signals: tuple[str, ...] = (),
                          step_time: float = 1.0) -> SymbolTrace:
        """A trace without rows (no alarm on any signal): ``detected_at`` is None."""
        out = cls(_empty_columns())
        out.detected_at = None
        out.step_time = step_time
        out.signals = tuple(signals)
        out.nominal = {}
        out.sigma = {}
        out.threshold = float("nan")
        return out

    def steps(self) -> list[int]:
        """Sorted step numbers present in the trace."""
        return sorted(int(s) for s in pd.unique(self["step"]))

    def features(self, step: int) -> dict[str, Feature]:
        """``{signal: Feature}`` at one step.

        Raises
        ------
        KeyError
            If the trace has no row for ``step``.
        """
        rows = self[self["step"] == step]
        if len(rows) == 0:
            raise KeyError(f"step {step} is not in the trace (steps: {self.steps()})")
        out: dict[str, Feature] = {}
        for sig, mag, slope, jump in zip(rows["signal"], rows["magnitude"], rows["slope"],
                                         rows["jump"], strict=True):
            s = None if slope is None or (isinstance(slope, float) and math.isnan(slope)) \
                else slope
            out[str(sig)] = Feature(mag, s, bool(jump))
        return out


def _empty_columns() -> dict[str, Any]:
    return {
        "step": np.zeros(0, dtype=int), "time": np.zeros(0), "signal": pd.Series([], dtype="str"),
        "magnitude": pd.Series([], dtype="str"), "slope": pd.Series([], dtype=object),
        "jump": np.zeros(0, dtype=bool), "suspended": np.zeros(0, dtype=bool),
        "suspension": pd.Series([], dtype=object), "residual": np.zeros(0),
        "statistic": np.zeros(0), "slope_value": np.zeros(0), "alarm_time": np.zeros(0),
        "onset_time": np.zeros(0), "jump_size": np.zeros(0), "jump_statistic": np.zeros(0),
    }


# --------------------------------------------------------------------------- input


def _read_input(recording: Any, cfg: MonitorConfig) -> tuple[pd.DataFrame, float, tuple, list]:
    """Validate the input; return frame, dt, nominal window (s), signal names."""
    if hasattr(recording, "frame") and hasattr(recording, "meta"):
        frame, meta = recording.frame, dict(recording.meta or {})
    elif isinstance(recording, pd.DataFrame):
        frame, meta = recording, {}
    else:
        raise TypeError(f"recording: expected a Recording (.frame, .meta) or a DataFrame with a "
                        f"'time' column, got {type(recording).__name__}")
    if not isinstance(frame, pd.DataFrame):
        raise TypeError(f"recording.frame: expected a DataFrame, got {type(frame).__name__}")
    # the recording checks (time, numbers, uniform sampling, window): one place, recording.py
    win = cfg.nominal_window if cfg.nominal_window is not None else meta.get("nominal_window")
    columns, dt, win = check_samples(frame, meta.get("sample_time"), win, "recording")
    t = columns["time"]
    if t.size < 3:
        raise ValueError(f"recording: expected at least 3 rows, got {t.size}")

    if cfg.signals is not None:
        missing = [s for s in cfg.signals if s not in frame.columns]
        if missing:
            raise ValueError(f"config.signals: columns {missing} are not in the recording "
                             f"(columns: {list(frame.columns)})")
        names = list(cfg.signals)
    else:
        names = [str(c) for c in frame.columns if c != "time"]
    if not names:
        raise ValueError("recording: no signal columns besides 'time'")
    if cfg.jump_signals is not None:
        unknown = [s for s in cfg.jump_signals if s not in names]
        if unknown:
            raise ValueError(f"config.jump_signals: {unknown} are not among the monitored "
                             f"signals {names}")
    if win is None:
        win = (float(t[0]), float(t[0] + 0.2 * (t[-1] - t[0])))
        warnings.warn("recording: no nominal_window given; using the first 20 % of the record "
                      f"[{win[0]:.6g}, {win[1]:.6g}] s", UserWarning, stacklevel=3)
    return pd.DataFrame(columns), dt, win, names


# --------------------------------------------------------------------------- pipeline


def signal_to_symbol(recording: Any, config: MonitorConfig | None = None) -> SymbolTrace:
    """Signal-to-symbol transformation of a whole recording.

    Parameters
    ----------
    recording : Recording or pandas.DataFrame
        Anything with ``.frame`` (DataFrame: ``time`` in s, then sensor
        columns) and ``.meta`` (``sample_time``, ``nominal_window``), or a
        DataFrame with a ``time`` column (sample time inferred; nominal window
        the first 20 % with a warning).
    config : MonitorConfig, optional

    Returns
    -------
    SymbolTrace
        One row per step >= 0 and signal, from the step of the first alarm
        (step 0) to the end of the record or ``config.horizon``; empty with
        ``detected_at = None`` when no signal alarms.

    Raises
    ------
    ValueError
        Missing ``time`` column, non-uniform or non-increasing time, NaN in a
        signal, a nominal window outside the record, zero noise on a signal.
    """
    cfg = config if config is not None else MonitorConfig()
    frame, dt, (w0, w1), names = _read_input(recording, cfg)
    t = frame["time"].to_numpy(dtype=float)
    lo = int(np.searchsorted(t, w0 - dt / 2))
    hi = int(np.searchsorted(t, w1 + dt / 2))
    spt = _samples_per_step(cfg.step_time, dt)

    results: dict[str, SignalMonitorResult] = {}
    for c in names:
        nom = cfg.nominal.get(c) if cfg.nominal is not None else None
        sig = cfg.sigma.get(c) if cfg.sigma is not None else None
        results[c] = monitor_signal(frame[c].to_numpy(dtype=float), dt, (lo, hi), cfg,
                                    name=c, mu0=nom, sigma=sig)

    nominal = {c: r.mu0 for c, r in results.items()}
    sigmas = {c: r.sigma for c, r in results.items()}
    h = next(iter(results.values())).threshold
    alarms = [r.alarm for r in results.values() if r.alarm is not None]
    if not alarms:
        out = SymbolTrace.without_detection(tuple(names), spt * dt)
        out.nominal, out.sigma, out.threshold = nominal, sigmas, h
        return out
    first = min(alarms)
    m0 = max(1, -(-first // spt))
    per_signal = []
    for c, res in results.items():
        tk = res.ticks[res.ticks["tick"] >= m0]
        if cfg.horizon is not None:
            tk = tk[tk["tick"] - m0 <= cfg.horizon]
        alarm_i = tk["alarm"].to_numpy()
        onset_i = tk["onset"].to_numpy()
        per_signal.append({
            "step": tk["tick"].to_numpy() - m0,
            "time": t[tk["sample"].to_numpy()],
            "signal": np.full(len(tk), c, dtype=object),
            "magnitude": tk["magnitude"].to_numpy(dtype=object),
            "slope": tk["slope"].to_numpy(dtype=object),
            "jump": tk["jump"].to_numpy(dtype=bool),
            "suspended": tk["suspended"].to_numpy(dtype=bool),
            "suspension": tk["suspension"].to_numpy(dtype=object),
            "residual": tk["residual"].to_numpy(dtype=float),
            "statistic": tk["statistic"].to_numpy(dtype=float),
            "slope_value": tk["slope_value"].to_numpy(dtype=float),
            "alarm_time": np.where(alarm_i >= 0, t[np.maximum(alarm_i, 0)], np.nan),
            "onset_time": np.where(onset_i >= 0, t[np.maximum(onset_i, 0)], np.nan),
            "jump_size": tk["jump_size"].to_numpy(dtype=float),
            "jump_statistic": tk["jump_statistic"].to_numpy(dtype=float),
        })
    n_rows = len(per_signal[0]["step"])
    if n_rows == 0:
        df = pd.DataFrame(_empty_columns())
    else:
        data = {}
        for col, proto in _empty_columns().items():
            # step-major, signals in their column order within a step
            stacked = np.stack([p[col] for p in per_signal], axis=1).ravel()
            if col in ("slope", "suspension"):  # glyph or None: keep None, not NaN
                data[col] = pd.Series(list(stacked), dtype=object)
            elif stacked.dtype == object:
                data[col] = pd.Series([str(v) for v in stacked], dtype="str")
            else:
                data[col] = stacked.astype(proto.dtype)
        df = pd.DataFrame(data)
    if df.empty:
        warnings.warn("signal_to_symbol: the first alarm falls after the last complete step; "
                      "the trace has no rows", UserWarning, stacklevel=2)
    out = SymbolTrace(df)
    out.detected_at = float(t[first])
    out.step_time = spt * dt
    out.signals = tuple(names)
    out.nominal = nominal
    out.sigma = sigmas
    out.threshold = h
    return out
