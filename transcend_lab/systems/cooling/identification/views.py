"""Views of one identification entry: its best fit sample by sample, its cost profile.

Both rebuild the entry's calibration, fault model and window from the
recording and evaluate the fit again (notebook 08,
:mod:`transcend_lab.lab.plots.identification`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from ....core.recording import Recording
from ....diagnosis import identification as gid
from ..constants import PlantParams
from .calibration import Calibration, calibrate
from .fault_models import FaultModel, fault_model
from .fit import _Problem
from .settings import FTOL, SIGNALS
from .window import _Data, _data, _window

__all__ = ["fitted_prediction", "cost_profile"]


def _rebuild(recording: Recording, entry: dict[str, Any], params: PlantParams | None,
             sigma: dict[str, float] | None, result: Any = None, trace: Any = None
             ) -> tuple[Calibration, FaultModel, _Data]:
    cal = calibrate(recording, params, sigma)
    fm = fault_model(entry["fault"], cal.opening)
    win = tuple(entry["window"])
    if result is not None:
        onset, _, _ = _window(recording, result, trace, win[1] - float(result.detected_at))
        # a window that starts earlier was fitted again from the nominal window's end
        onset = (min(onset[0], float(win[0])), onset[1])
    else:
        onset = (win[0], max(win[0], float(entry["onset"])) + 1.0)
    return cal, fm, _data(recording, cal, onset, (float(win[0]), float(win[1])))


def fitted_prediction(recording: Recording, entry: dict[str, Any], *,
                      params: PlantParams | None = None,
                      sigma: dict[str, float] | None = None) -> pd.DataFrame:
    """The best fit of one identification entry, sample by sample over its window.

    Parameters
    ----------
    recording : Recording
        The recording the entry was fitted to.
    entry : dict
        One element of :func:`identify`'s list (a fitted one: ``score`` not None).
    params, sigma
        As given to :func:`identify`.

    Returns
    -------
    DataFrame
        ``time`` [s], then per signal the measured value, the prediction and
        the residual in noise sigmas (columns ``T1``, ``T1_fit``,
        ``T1_residual``, ...).

    Examples
    --------
    >>> import transcend_lab as tl
    >>> from transcend_lab.pipeline import diagnose_recording
    >>> run = diagnose_recording(tl.testbed.simulate('large_leak', duration=14.0))
    >>> df = fitted_prediction(run.recording, run.result.identification[0])
    >>> bool(abs(df['P2_residual']).mean() < 2.0)
    True
    """
    if entry.get("score") is None:
        raise ValueError(f"entry: {entry.get('fault')} was not fitted ({entry.get('reason')})")
    cal, fm, data = _rebuild(recording, entry, params, sigma)
    close = entry.get("open_for")
    prob = _Problem(cal, fm, data, closing=close is not None)
    phi = _gauge_phi(entry, cal)
    pred = prob.predict(fm.to_internal(entry["size_estimate"]) - prob.shift(phi),
                        float(entry["ramp"]), float(entry["onset"]), phi, close)
    out = {"time": data.t}
    for i, s in enumerate(SIGNALS):
        out[s] = data.y[i]
        out[f"{s}_fit"] = pred[i]
        out[f"{s}_residual"] = np.where(data.keep[i], (data.y[i] - pred[i]) / data.sigma[i],
                                        np.nan)
    return pd.DataFrame(out)


def _gauge_phi(entry: dict[str, Any], cal: Any) -> float:
    """Log ratio of the entry's fitted atmospheric pressure to the calibration's (0 if none)."""
    if entry.get("p_atm_kPa") is None:
        return 0.0
    return math.log(entry["p_atm_kPa"] * 1e3 / cal.params.p_atm)


def cost_profile(recording: Recording, result: Any, entry: dict[str, Any],
                 sizes: Any, *, trace: Any = None, params: PlantParams | None = None,
                 sigma: dict[str, float] | None = None, sims: int = 12) -> np.ndarray:
    """The profile of the cost over the fault's size: chi2 with the other parameters refitted.

    For each size (in the entry's ``size_unit``) the ramp, gauge and onset are
    fitted again (``sims`` simulations each), starting from the entry's best
    fit; the minimum over the profile is the entry's ``chi2`` and the
    profile-likelihood 95 % interval is where it stays within
    ``chi2_1(0.95) = 3.84`` of it
    (:func:`~transcend_lab.diagnosis.identification.profile_interval`).

    Returns
    -------
    ndarray
        chi2 (data residuals only) at each size.
    """
    cal, fm, data = _rebuild(recording, entry, params, sigma, result, trace)
    close = entry.get("open_for")
    prob = _Problem(cal, fm, data, closing=close is not None)
    phi = _gauge_phi(entry, cal)
    x0 = prob.vector(fm.to_internal(entry["size_estimate"]) - prob.shift(phi),
                     float(entry["ramp"]), float(entry["onset"]), phi, close)
    par = prob.parameters(float(x0[0]), float(entry["ramp"]), float(entry["onset"]), phi,
                          close)
    others = [p for p in par[1:]]
    out = []
    n = data.ybar.size
    for v in np.asarray(sizes, float):
        th = fm.to_internal(float(v)) - prob.shift(phi)
        sub = [gid.Parameter(p.name, p.lower, p.upper, float(x0[j + 1]), p.scale)
               for j, p in enumerate(others)]

        def g(y: np.ndarray, th: float = th) -> np.ndarray:
            return prob.residuals(np.concatenate([[th], y]))

        prob.budget = len(prob.cache) + sims
        fit = gid.fit_least_squares(g, sub, max_nfev=40, ftol=FTOL)
        prob.budget = None
        out.append(float(np.sum(fit.residuals[:n] ** 2)))
    return np.asarray(out, float)
