"""The fitted window: the post-alarm stretch, its onset range and its block means.

The fit runs from the start of the onset's range (one diagnosis step before
the first alarm, or earlier where the GLR dates the change earlier, never
before the nominal window's end; ``identify``'s second fit starts there) to the
first step in which refinement suspended a deviating signal that had not settled,
and compares means over blocks of ``BLOCK`` = 0.1 s (docs/identification.md
section 2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ....core.recording import Recording
from ....diagnosis import identification as gid
from .calibration import Calibration, block_samples
from .settings import _SUB, MIN_POST_ALARM, SIGNALS


@dataclass(frozen=True)
class _Data:
    """The fitted window: samples, spike mask, and the block means the fit compares."""

    t: np.ndarray                 # sample times of the window
    y: np.ndarray                 # (signals, n) measured
    keep: np.ndarray              # (signals, n) not a spike
    mu: np.ndarray                # (signals,) nominal means
    sigma: np.ndarray             # (signals,)
    onset: tuple[float, float]    # bounds of the onset
    window: tuple[float, float]
    h: float
    starts: np.ndarray            # first sample of each block
    count: np.ndarray             # (signals, blocks) samples kept per block
    ybar: np.ndarray              # (signals, blocks) block means of the kept samples
    weight: np.ndarray            # (signals, blocks) sqrt(count) / (sigma colour)

    def block_means(self, pred: np.ndarray) -> np.ndarray:
        """Means of ``pred`` (signals, samples) over the kept samples of each block."""
        s = np.add.reduceat(np.where(self.keep, pred, 0.0), self.starts, axis=1)
        return s / np.maximum(self.count, 1)

    def residuals(self, pred: np.ndarray) -> np.ndarray:
        """Weighted block residuals (signals x blocks, flattened), in noise sigmas."""
        return ((self.ybar - self.block_means(pred)) * self.weight).ravel()

    @property
    def blocks(self) -> int:
        return int(self.starts.size)

    def until(self, end: float) -> _Data:
        """The window cut before the first block that starts at or after ``end`` [s]."""
        nb = max(int(np.searchsorted(self.t[self.starts], end - 1e-9)), 1)
        n = int(self.starts[nb]) if nb < self.starts.size else self.t.size
        return _Data(self.t[:n], self.y[:, :n], self.keep[:, :n], self.mu, self.sigma,
                     self.onset, (self.window[0], float(self.t[n - 1])), self.h,
                     self.starts[:nb], self.count[:, :nb], self.ybar[:, :nb],
                     self.weight[:, :nb])


def _step_time(result: Any, trace: Any) -> float:
    st = getattr(trace, "step_time", None) if trace is not None else None
    if st:
        return float(st)
    times = np.asarray(result.history["time"], float) if len(result.history) else np.zeros(0)
    if times.size >= 2:
        return float(np.median(np.diff(times)))
    return 1.0


def _settled_signals(trace: Any) -> set[str]:
    """Signals the monitor suspended on the *settled* response (none without a trace)."""
    frame = getattr(trace, "frame", None)
    if frame is None or "suspension" not in frame.columns:
        return set()
    return {str(m) for m in frame.loc[frame["suspension"] == "settled", "signal"]}


def _glr_onset(trace: Any, alarm: float) -> float | None:
    """The GLR's change-time estimate of the first alarm (None without a trace).

    At its alarm the GLR also estimates when the mean shifted: the start of the
    window its statistic maximises over (docs/signals.md section 3).  A slow
    fault is detected seconds after it began, so that estimate, not the alarm,
    bounds the fault's onset (:func:`_window`)."""
    frame = getattr(trace, "frame", None)
    if frame is None or not {"alarm_time", "onset_time"} <= set(frame.columns):
        return None
    rows = frame.dropna(subset=["alarm_time", "onset_time"])
    rows = rows[rows["alarm_time"] <= alarm + 1e-9]
    if rows.empty:
        return None
    return float(rows["onset_time"].min())


def _window(recording: Recording, result: Any, trace: Any, window: float
            ) -> tuple[tuple[float, float], tuple[float, float], float]:
    """(onset bounds, fit window, step) from the alarm and the suspension steps."""
    step = _step_time(result, trace)
    ta = float(result.detected_at)
    t = recording.time
    t_end = float(t[-1])
    nominal_end = float(recording.nominal_window[1])
    if t_end < ta + MIN_POST_ALARM - 1e-9:
        raise ValueError(f"recording: ends {t_end - ta:.2f} s after the first alarm at "
                         f"{ta:.2f} s; identification needs at least {MIN_POST_ALARM:.2f} s "
                         f"after it (identify=False, or --no-identify on the command line, "
                         f"skips it)")
    end = min(ta + window, t_end)
    # a suspended signal's transient is over (or feedback took over): stop there; not
    # at a *settled* signal (robust assumptions): it stepped to its new level within a
    # step, and that level is the best evidence of the fault's size
    times = dict(zip(result.history["step"], result.history["time"], strict=True))
    deviated = {m for f in result.features.values() for m, x in f.items()
                if x.magnitude.is_deviation}
    settled = _settled_signals(trace)
    starts = [float(times[s]) - step for m, s in result.suspended.items()
              if m in deviated and s in times and m not in settled]
    if starts:
        end = min(end, max(min(starts), ta + MIN_POST_ALARM))
    start = ta - step
    glr = _glr_onset(trace, ta)
    if glr is not None:
        # a slow response's fitted step lies within its rise, not at its start: as far
        # again before the GLR's estimate as that lies before the alarm
        start = min(start, glr - (ta - glr))
    onset = (max(start, nominal_end), ta + step)
    onset = (onset[0], min(onset[1], end - MIN_POST_ALARM / 2))
    if onset[1] < onset[0]:
        onset = (onset[0], onset[0])
    return onset, (onset[0], end), step


def _data(recording: Recording, cal: Calibration, onset: tuple[float, float],
          win: tuple[float, float]) -> _Data:
    t = recording.time
    m = (t >= win[0] - 1e-9) & (t <= win[1] + 1e-9)
    y = np.array([recording.frame[s].to_numpy(dtype=float)[m] for s in SIGNALS])
    sig = np.array([cal.sigma[s] for s in SIGNALS])
    keep = np.array([~gid.outlier_mask(y[i], sig[i]) for i in range(len(SIGNALS))])
    starts = np.arange(0, y.shape[1], block_samples(recording.sample_time))
    count = np.add.reduceat(keep.astype(float), starts, axis=1)
    ybar = np.add.reduceat(np.where(keep, y, 0.0), starts, axis=1) / np.maximum(count, 1)
    # a block mean's noise: sigma / sqrt(n), times the coloured-noise factor
    colour = np.array([cal.colour.get(s, 1.0) for s in SIGNALS])
    weight = np.sqrt(count) / (sig * colour)[:, None]
    return _Data(t[m], y, keep, np.array([cal.nominal[s] for s in SIGNALS]), sig, onset, win,
                 recording.sample_time / _SUB, starts, count, ybar, weight)
