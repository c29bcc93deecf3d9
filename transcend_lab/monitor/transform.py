"""Signal-to-symbol transformation of a whole recording: :func:`signal_to_symbol`.

Every monitored signal goes through :func:`~transcend_lab.monitor.signal.monitor_signal`;
the step clock is shared: it ticks at ``time[0] + m * step_time``, step 0 is
the step in which the first alarm of any signal falls, and step ``n`` ends
``n`` step lengths later (Manders et al. 2000, Sec. IV).  Symbols are
emitted once per diagnosis step (1 s by default).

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

import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from ..core.recording import check_samples, default_nominal_window, gap_mask
from .config import MonitorConfig, samples_per_step, step_mismatch
from .signal import SignalMonitorResult, monitor_signal
from .trace import COLUMNS, SymbolTrace, empty_frame

__all__ = ["signal_to_symbol"]


def _read_input(recording: Any, cfg: MonitorConfig
                ) -> tuple[pd.DataFrame, float, tuple, list, dict]:
    """Validate the input; return frame, dt, nominal window (s), signal names, meta."""
    if hasattr(recording, "frame") and hasattr(recording, "meta"):
        frame, meta = recording.frame, dict(recording.meta or {})
    elif isinstance(recording, pd.DataFrame):
        frame, meta = recording, {}
    else:
        raise TypeError(f"recording: expected a Recording (.frame, .meta) or a DataFrame with a "
                        f"'time' column, got {type(recording).__name__}")
    if not isinstance(frame, pd.DataFrame):
        raise TypeError(f"recording.frame: expected a DataFrame, got {type(frame).__name__}")
    # the recording checks (time, numbers, uniform sampling, window): core.recording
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
    for field_name in ("sigma", "nominal"):
        given = getattr(cfg, field_name)
        unused = sorted(set(given) - set(names)) if isinstance(given, Mapping) else []
        if unused:
            warnings.warn(f"config.{field_name}: {unused} not among the monitored signals "
                          f"{names}: not used", UserWarning, stacklevel=3)
    if win is None:
        win = default_nominal_window(t)
        warnings.warn("recording: no nominal_window given; using the first 20 % of the record "
                      f"[{win[0]:.6g}, {win[1]:.6g}] s", UserWarning, stacklevel=3)
    return pd.DataFrame(columns), dt, win, names, meta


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
        Default :meth:`MonitorConfig.paper_seconds`: the paper's durations (GLR
        window 5 s, derivative 0.5 s, median 0.1 s...) at the recording's own
        sample rate; at 50 Hz exactly ``MonitorConfig()`` (docs/signals.md
        section 11).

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

    See Also
    --------
    transcend_lab.monitor.signal.monitor_signal : the monitor of one signal.
    transcend_lab.monitor.MonitorConfig : every knob.
    transcend_lab.diagnosis.engine.Transcend.diagnose : what reads the trace.
    """
    cfg = config if config is not None else MonitorConfig.paper_seconds()
    frame, dt, (w0, w1), names, meta = _read_input(recording, cfg)
    t = frame["time"].to_numpy(dtype=float)
    missing = gap_mask(t, meta.get("gaps"))
    given_res = meta.get("resolution") or {}
    if not isinstance(given_res, dict):
        raise ValueError(f"recording: meta 'resolution': expected {{signal: step}}, got "
                         f"{given_res!r}")
    lo = int(np.searchsorted(t, w0 - dt / 2))
    hi = int(np.searchsorted(t, w1 + dt / 2))
    after = len(t) - hi
    window = cfg.at(dt).glr_window
    if after < window:
        warnings.warn(f"signal_to_symbol: only {after} sample(s) ({after * dt:g} s) after the "
                      f"nominal window, fewer than the GLR window of {window}: a change there "
                      f"can hardly be detected", UserWarning, stacklevel=2)
    spt = samples_per_step(cfg.step_time, dt)
    mismatch = step_mismatch(cfg.step_time, dt)
    if mismatch is not None:
        warnings.warn(mismatch, UserWarning, stacklevel=2)

    results: dict[str, SignalMonitorResult] = {}
    for c in names:
        nom = cfg.nominal.get(c) if cfg.nominal is not None else None
        sig = cfg.sigma.get(c) if cfg.sigma is not None else None
        res = given_res.get(c)
        if res is not None and not (isinstance(res, (int, float)) and res > 0):
            raise ValueError(f"recording: meta 'resolution'[{c!r}]: expected a number > 0, "
                             f"got {res!r}")
        results[c] = monitor_signal(frame[c].to_numpy(dtype=float), dt, (lo, hi), cfg,
                                    name=c, mu0=nom, sigma=sig, resolution=res,
                                    missing=missing if missing.any() else None)

    nominal = {c: r.mu0 for c, r in results.items()}
    sigmas = {c: r.sigma for c, r in results.items()}
    h = next(iter(results.values())).threshold
    every = {c: tuple(float(t[a]) for a in r.alarms) for c, r in results.items()}
    alarms = [r.alarm for r in results.values() if r.alarm is not None]
    if not alarms:
        return SymbolTrace.without_detection(tuple(names), spt * dt, nominal=nominal,
                                             sigma=sigmas, threshold=h, alarms=every)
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
            "shift": tk["shift"].to_numpy(dtype=float),
            "jump_statistic": tk["jump_statistic"].to_numpy(dtype=float),
        })
    n_rows = len(per_signal[0]["step"])
    if n_rows == 0:
        df = empty_frame()
    else:
        data = {}
        for col, proto in empty_frame().items():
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
    assert tuple(df.columns) == COLUMNS
    return SymbolTrace(df, float(t[first]), spt * dt, tuple(names), nominal, sigmas, h, every)
