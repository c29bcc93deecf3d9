"""Figures of real recordings (notebook 09): signals with the monitor's prediction and
alarms, the GLR statistic, delays per file, false alarms before and after.

>>> import matplotlib
>>> matplotlib.use('Agg')
>>> import pandas as pd
>>> fig = plot_delays(pd.DataFrame({'name': ['valve1/0'], 'delay': [4.0]}))
>>> len(fig.axes)
1
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ...core.recording import Recording
from ...monitor import MonitorConfig
from ...monitor.signal import SignalMonitorResult, monitor_signal

__all__ = ["monitor_details", "plot_monitor", "plot_delays", "plot_false_alarms",
           "plot_operating_curve",
           "plot_alarm_timeline"]


def monitor_details(recording: Recording, config: MonitorConfig,
                    signals: Sequence[str] | None = None) -> dict[str, SignalMonitorResult]:
    """:func:`~transcend_lab.monitor.signal.monitor_signal` on each signal of a recording,
    with the recording's nominal window, gaps and resolutions (the per-sample numbers
    behind a :class:`~transcend_lab.monitor.SymbolTrace`)."""
    t = recording.time
    dt = recording.sample_time
    w0, w1 = config.nominal_window or recording.nominal_window
    lo = int(np.searchsorted(t, w0 - dt / 2))
    hi = int(np.searchsorted(t, w1 + dt / 2))
    miss = recording.missing_mask()
    res = recording.meta.get("resolution") or {}
    out = {}
    for s in signals or recording.signals:
        out[s] = monitor_signal(recording.frame[s].to_numpy(dtype=float), dt, (lo, hi), config,
                                name=s, resolution=res.get(s),
                                missing=miss if miss.any() else None)
    return out


def plot_monitor(recording: Recording, details: Mapping[str, SignalMonitorResult],
                 change_points: Sequence[float] = (), window: tuple[float, float] | None = None,
                 title: str = "") -> Figure:
    """Per signal: raw samples, the nominal prediction and alarms (top), the GLR
    statistic against its threshold (bottom); labelled change points as red lines."""
    names = list(details)
    fig, axes = plt.subplots(2 * len(names), 1, figsize=(10, 2.3 * 2 * len(names)),
                             sharex=True, gridspec_kw={"height_ratios": [2, 1] * len(names)})
    t = recording.time
    sel = np.ones(t.size, dtype=bool) if window is None else (t >= window[0]) & (t <= window[1])
    w1 = recording.nominal_window[1]
    for i, s in enumerate(names):
        d = details[s]
        top, bot = axes[2 * i], axes[2 * i + 1]
        x = recording.frame[s].to_numpy(dtype=float)
        top.plot(t[sel], x[sel], color="0.6", lw=0.6, label="samples")
        if d.prediction is not None:
            top.plot(t[sel], d.prediction[sel], color="C0", lw=1.2, label="nominal prediction")
        for a in d.alarms:
            top.axvline(t[a], color="k", ls="--", lw=0.9)
        top.set_ylabel(f"{s} [{recording.units.get(s, '')}]", fontsize=8)
        if d.statistic is not None:
            bot.plot(t[sel], d.statistic[sel], color="C1", lw=0.8)
        bot.axhline(d.threshold, color="k", lw=0.8, ls=":")
        bot.set_ylabel("GLR g", fontsize=8)
        for ax in (top, bot):
            for c in change_points:
                ax.axvline(c, color="r", lw=0.8, alpha=0.7)
            ax.axvspan(t[0], w1, color="0.9", zorder=-1)
            ax.tick_params(labelsize=8)
        if i == 0:
            top.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or "grey: nominal window; red: labelled change points; "
                 "dashed: alarms; dotted: threshold h", fontsize=9)
    fig.tight_layout()
    return fig


def plot_delays(table: pd.DataFrame, limit: float = 60.0) -> Figure:
    """Detection delay per file (first alarm minus first labelled change point); a file
    with an ``error`` (not read) is marked so."""
    fig, ax = plt.subplots(figsize=(7, 0.35 * len(table) + 1.2))
    d = table["delay"].astype(float).to_numpy()
    y = np.arange(len(table))
    colours = ["C2" if 0 <= v <= limit else "C3" for v in np.nan_to_num(d, nan=1e9)]
    ax.barh(y, np.nan_to_num(d, nan=0.0), color=colours)
    errors = table["error"] if "error" in table.columns else [None] * len(table)
    for yi, v, err in zip(y, d, errors, strict=True):
        if not np.isfinite(v):
            ax.text(0, yi, " not read" if isinstance(err, str) else " no alarm", va="center",
                    fontsize=8)
    ax.axvline(0, color="k", lw=0.8)
    ax.axvline(limit, color="k", lw=0.8, ls="--")
    ax.set_yticks(y)
    ax.set_yticklabels(table["name"], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("delay of the first alarm after the first change point [s]")
    fig.tight_layout()
    return fig


def plot_false_alarms(rates: Mapping[str, float], design: float) -> Figure:
    """Alarms per hour on fault-free data for each monitor variant, against the design."""
    fig, ax = plt.subplots(figsize=(6.5, 2.6))
    names = list(rates)
    ax.barh(names, [rates[n] for n in names], color="C0")
    ax.axvline(design, color="k", ls="--", lw=0.9, label=f"design {design:g}/h")
    ax.axvline(2 * design, color="k", ls=":", lw=0.9, label="2 x design")
    for i, n in enumerate(names):
        ax.text(rates[n], i, f" {rates[n]:.1f}", va="center", fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("false alarms per hour (whole system)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_operating_curve(curve: pd.DataFrame, target_factor: float = 2.0) -> Figure:
    """False alarms per hour and valve files in time over the design rate (``operating_curve``).

    Left: the measured rate on the fault-free record against the design (the
    dotted line is ``target_factor`` times the design); right: the valve files
    whose first alarm is in time, out of all of them.

    >>> import matplotlib
    >>> matplotlib.use('Agg')
    >>> curve = pd.DataFrame({'design_per_hour': [2.0, 1.0], 'per_hour': [3.4, 2.6],
    ...                       'in_time': [7, 9], 'early': [2, 0], 'valve_files': [10, 10]})
    >>> len(plot_operating_curve(curve).axes)
    2
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(9.5, 3.0))
    x = curve["design_per_hour"].to_numpy(float)
    a.plot(x, curve["per_hour"], "o-", color="C0", label="measured")
    a.plot(x, target_factor * x, ":", color="k", lw=0.9, label=f"{target_factor:g} x design")
    a.plot(x, x, "--", color="k", lw=0.9, label="design")
    a.set_xscale("log")
    a.set_yscale("log")
    a.set_xlabel("design false alarms per hour")
    a.set_ylabel("false alarms per hour")
    a.legend(fontsize=8)
    b.plot(x, curve["in_time"], "o-", color="C1", label="in time")
    b.plot(x, curve["early"], "s--", color="C3", label="early")
    b.axhline(float(curve["valve_files"].max()), color="k", lw=0.8)
    b.set_xscale("log")
    b.set_ylim(0, float(curve["valve_files"].max()) + 0.5)
    b.set_xlabel("design false alarms per hour")
    b.set_ylabel("valve files")
    b.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_alarm_timeline(alarms: Mapping[str, Mapping[str, Sequence[float]]],
                        duration: float) -> Figure:
    """One row per monitor variant: the time of every alarm on a fault-free record."""
    fig, ax = plt.subplots(figsize=(9, 0.45 * len(alarms) + 1.0))
    for i, per_signal in enumerate(alarms.values()):
        for j, (sig, times) in enumerate(per_signal.items()):
            ax.scatter(times, [i + 0.15 * (j - 0.5)] * len(times), marker="|", s=120,
                       color=f"C{j}", label=sig if i == 0 else None)
    ax.set_yticks(range(len(alarms)))
    ax.set_yticklabels(list(alarms), fontsize=8)
    ax.set_xlim(0, duration)
    ax.invert_yaxis()
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig
