"""Identification of every final candidate: entries, rejection and ranking.

:func:`identify` calibrates (for a plant that may sit at its pressure cap, the
candidates' starts choose the cap model), fits every candidate that the plant
can take (those hopeless next to the best start are rejected without a fit; the
others try ramps longer than the starting ones where the longest of those won),
tries the leaks among them as closing again inside the window, adds the
model-error part of the intervals, scores them by AIC, rejects those whose
residuals noise and model error cannot explain and ranks the rest
(docs/identification.md sections 3 to 6).  A best entry rejected with its onset
held at the start of its range is fitted again from the nominal window's end
(section 2).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from ....core.recording import Recording
from ....core.symbols import Fault
from ....diagnosis import identification as gid
from ..constants import PlantParams
from .calibration import Calibration, at_cap, calibrate
from .fault_models import FaultModel, fault_model
from .fit import (
    CandidateFit,
    CandidateStart,
    candidate_fit,
    candidate_start,
    longer_ramps,
    start_under,
    with_closing,
)
from .model_error import _ensemble, _model_error
from .settings import (
    BLOCK,
    DRAWS,
    FIT_SIMS,
    MIN_POST_ALARM,
    MODEL_UNCERTAINTY,
    RELATIVE_REJECT,
    SIGNALS,
    WINDOW,
)
from .window import _Data, _data, _window

__all__ = ["identify"]


def _size_interval(fm: FaultModel, lo_t: float, hi_t: float) -> tuple[float, float]:
    a, b = fm.from_internal(lo_t), fm.from_internal(hi_t)
    return (min(a, b), max(a, b))


def _entry(cf: CandidateFit, cal: Calibration, data: _Data, me: gid.ModelError,
           level: float) -> dict[str, Any]:
    fm = cf.model
    fit = cf.fit
    n = data.blocks
    blocks = {s: slice(i * n, (i + 1) * n) for i, s in enumerate(SIGNALS)}
    used = data.count > 0
    rms = {}
    for i, s in enumerate(SIGNALS):
        r = fit.residuals[blocks[s]][used[i]]
        rms[s] = float(math.sqrt(float(np.mean(r ** 2)))) if r.size else 0.0
    frac = [max(float(used[i].mean()), 1e-9) for i in range(len(SIGNALS))]
    model_sigma = {s: float(me.rms[i] / math.sqrt(frac[i])) if me.draws else 0.0
                   for i, s in enumerate(SIGNALS)}
    grad = np.zeros(len(fit.x))      # the size coordinate: theta + shift(gauge)
    grad[0] = 1.0
    if "gauge" in fit.names:
        grad[fit.names.index("gauge")] = cf.dshift
    lo_t, hi_t = gid.delta_interval(fit, grad, cf.theta, level, me.covariance,
                                    extra_dof=me.draws or None)
    ends_t = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
    lo_t, hi_t = max(lo_t, ends_t[0]), min(hi_t, ends_t[1])
    size_iv = _size_interval(fm, lo_t, hi_t)
    if fm.floor is not None and size_iv[0] <= fm.lower * (1.0 + 1e-6):
        size_iv = (fm.floor, size_iv[1])   # below the fit's range: not resolved
    est, unit = fm.parameter_value(cf.size, cal.params)
    iv_par = [fm.parameter_value(v, cal.params)[0] for v in size_iv]
    k = len(fit.x)
    chi2 = float(np.sum(fit.residuals[:data.ybar.size] ** 2))   # the data, not the prior
    reason = gid.rejection_reason(rms, model_sigma)
    # the fit stayed at the no-fault end of the allowed range
    ends = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
    nom_end = fm.to_internal(fm.lower if abs(fm.lower - fm.nominal) <= abs(fm.upper - fm.nominal)
                             else fm.upper)
    at_nominal = abs(float(cf.theta) - nom_end) <= 2e-3 * (ends[1] - ends[0])
    if reason is None and at_nominal:
        reason = (f"best fit is no fault at all ({fm.size_unit} = {fm.nominal:g}, the "
                  f"nominal value)")
    rejected = reason is not None
    if not rejected:
        worst = max(rms, key=lambda s: rms[s] / math.sqrt(1 + model_sigma[s] ** 2))
        q = rms[worst] / math.sqrt(1 + model_sigma[worst] ** 2)
        reason = (f"consistent: worst sensor {worst} at {q:.1f} times what noise and model "
                  f"error explain (limit {gid.REJECT_RMS:g})")
    out: dict[str, Any] = {
        "fault": fm.fault, "parameter": fm.parameter, "field": fm.field,
        "estimate": float(est), "unit": unit, "interval": sorted(float(v) for v in iv_par),
        "size_estimate": float(cf.size), "size_interval": [float(size_iv[0]),
                                                           float(size_iv[1])],
        "size_unit": fm.size_unit, "nominal_size": float(fm.nominal),
        "onset": float(cf.onset), "ramp": float(cf.ramp),
        "open_for": None if cf.close is None else float(max(cf.close, cf.ramp)),
        "p_atm_kPa": float(cf.p_atm) / 1e3 if cf.model.kind == "leak" else None,
        "rms_sigma": rms, "model_sigma": model_sigma,
        "chi2": chi2, "samples": int(data.keep.sum()), "parameters": k,
        "score": gid.aic(chi2, k), "rejected": rejected, "reason": reason,
        "window": [float(data.window[0]), float(data.window[1])],
        "at_cap": bool(cal.at_cap),
    }
    if fm.kind == "leak":
        out["diameter_mm"] = float(cf.size)
    return out


def _unfitted(fault: str, reason: str) -> dict[str, Any]:
    return {"fault": fault, "parameter": Fault.parse(fault).param, "field": None,
            "estimate": None, "unit": None, "interval": [None, None], "size_estimate": None,
            "size_interval": [None, None], "size_unit": None, "nominal_size": None,
            "onset": None, "ramp": None, "open_for": None,
            "rms_sigma": {}, "model_sigma": {}, "chi2": None, "samples": 0, "parameters": 0,
            "score": None, "rejected": True, "reason": f"not identified: {reason}",
            "window": None, "at_cap": None}


def _choose_cap(cal: Calibration, capped: Calibration, models: list[FaultModel], data: _Data,
                starts: list[CandidateStart]) -> tuple[Calibration, list[CandidateStart]]:
    """The model (cap above the operating pressure, or relieving there) with the better
    best start, and every candidate's start under it (docs/identification.md section 3).

    Each start is first put through the relieving model (one simulation); only where the
    cap then opens and the prediction improves, for a candidate not hopeless either way,
    is the starting search run again under that model.
    """
    n = data.ybar.size
    best = min(st.cost for st in starts)
    alt = []
    for fm, st in zip(models, starts, strict=True):
        probe = start_under(capped, fm, data, st)
        helps = probe.cost < st.cost * (1.0 - 1e-9)     # the cap opens, for the better
        hopeless = probe.cost > RELATIVE_REJECT * max(best, n)
        alt.append(candidate_start(capped, fm, data, longer=False) if helps and not hopeless
                   else probe)
    if min(st.cost for st in alt) < best:
        return capped, alt
    return cal, starts


def identify(recording: Recording, result: Any, *, trace: Any = None,
             params: PlantParams | None = None, window: float = WINDOW,
             level: float = 0.95, model_uncertainty: float = MODEL_UNCERTAINTY,
             draws: int = DRAWS, seed: int = 0,
             sigma: dict[str, float] | None = None) -> list[dict[str, Any]]:
    """Fit every final candidate of a diagnosis; ranked best first.

    Parameters
    ----------
    recording : Recording
        The diagnosed recording (T1 T2 P1 P2, a nominal window before the fault).
    result : DiagnosisResult
        Its diagnosis (``detected_at``, ``candidates``, ``history``,
        ``suspended``).
    trace : SymbolTrace, optional
        The symbol trace: the step length, and the GLR's estimate of when the
        first alarm's shift began, which can move the onset's range before the
        alarm (docs/identification.md section 2).  Without it the step is taken
        from the history and the range starts one step before the alarm.  Where
        the best entry is rejected with its onset at the range's start, every
        candidate is fitted again from the nominal window's end, and that
        ranking is returned if its best entry is accepted.
    params : PlantParams, optional
        The model's parameters before calibration (default nominal).
    window : float
        Longest post-alarm stretch fitted [s]; the fit ends earlier at the
        first diagnosis step in which refinement suspended a deviating signal
        (its transient is over, or feedback or a new event took over), but
        never less than 1 s after the alarm.
    level : float
        Confidence level of the intervals.
    model_uncertainty : float
        Relative tolerance of the model's coefficients (0 = exact model: noise
        only).
    draws : int
        Perturbed models for the model-error part (0 = noise only).
    seed : int
        Seed of the perturbed models.
    sigma : dict, optional
        Noise sigma per signal instead of the nominal window's (noise-free data).

    Returns
    -------
    list of dict
        One entry per final candidate, accepted ones by ascending ``score``,
        then the rejected ones (docs/identification.md section 6 lists the
        keys); ``[]`` when nothing was detected or no candidate remains.

    Raises
    ------
    ValueError
        A recording that ends less than 1 s after the alarm, lacks a sensor,
        or whose levels the model cannot be calibrated to.

    Examples
    --------
    The module's example fits the large leak; with nothing detected the list is empty:

    >>> import transcend_lab as tl
    >>> from transcend_lab.pipeline import diagnose_recording
    >>> run = diagnose_recording(tl.testbed.simulate('nominal', duration=20.0), identify=False)
    >>> identify(run.recording, run.result)
    []
    """
    if result.detected_at is None or not result.candidates:
        return []
    if not isinstance(recording, Recording):
        raise TypeError(f"recording: expected a Recording, got {type(recording).__name__}")
    for name, v, lo in (("window", window, MIN_POST_ALARM), ("level", level, 0.0)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > lo:
            raise ValueError(f"{name}: expected a number > {lo}, got {v!r}")
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 0:
        raise ValueError(f"draws: expected an int >= 0, got {draws!r}")
    onset, win, _ = _window(recording, result, trace, float(window))
    base = PlantParams() if params is None else params
    cal = calibrate(recording, params, sigma)
    fit = _Settings(base, model_uncertainty, level, draws, seed)
    ranked = _ranked(cal, result, _data(recording, cal, onset, win), fit)
    early = float(recording.nominal_window[1])
    if _onset_too_late(ranked, onset, early):
        # the best explanation is rejected with its onset at the start of its range: that
        # start is the GLR's estimate, not physics; the data only say no fault before the
        # nominal window's end, so fit again from there (docs/identification.md section 2)
        wide = _ranked(cal, result, _data(recording, cal, (early, onset[1]), (early, win[1])),
                       fit)
        if not wide[0]["rejected"]:
            ranked = wide
    return ranked


def _onset_too_late(ranked: list[dict[str, Any]], onset: tuple[float, float],
                    early: float) -> bool:
    """Whether the best entry is rejected with its onset held at the start of its range."""
    if not ranked or not ranked[0]["rejected"] or ranked[0].get("onset") is None:
        return False
    return onset[0] > early + BLOCK and float(ranked[0]["onset"]) < onset[0] + BLOCK


class _Settings(NamedTuple):
    """:func:`identify`'s arguments that every window's fit shares."""

    base: PlantParams
    model_uncertainty: float
    level: float
    draws: int
    seed: int


def _ranked(cal: Calibration, result: Any, data: _Data, fit: _Settings
            ) -> list[dict[str, Any]]:
    """Fit, score and rank every final candidate over one window (:func:`identify`)."""
    base, model_uncertainty, level = fit.base, fit.model_uncertainty, fit.level
    entries: list[dict[str, Any]] = []
    models: list[FaultModel] = []
    for c in sorted(str(c) for c in result.candidates):
        try:
            models.append(fault_model(c, cal.opening))
        except ValueError as exc:
            entries.append(_unfitted(c, str(exc).split(": ", 1)[-1]))
    starts = [candidate_start(cal, fm, data, longer=False) for fm in models]
    capped = at_cap(cal, base.P_cap, model_uncertainty) if models else None
    if capped is not None:
        cal, starts = _choose_cap(cal, capped, models, data, starts)
    if models:   # ramps longer than the starting ones, for the candidates still in the race
        limit = RELATIVE_REJECT * max(min(st.cost for st in starts), data.ybar.size)
        starts = [longer_ramps(st) if st.cost <= limit else st for st in starts]
    ensemble = _ensemble(cal, fit.draws, model_uncertainty, fit.seed)
    accepted: dict[str, np.ndarray] = {}   # weighted data residuals of the accepted fits
    if models:
        best = min(st.cost for st in starts)
        n = data.ybar.size
        fitted: list[CandidateFit] = []
        for fm, st in zip(models, starts, strict=True):
            c0 = st.cost
            if c0 > RELATIVE_REJECT * max(best, n):
                # hopeless next to the best candidate: no fit, no model error
                cf = candidate_fit(cal, fm, data, sims=0, start=st)
                e = _entry(cf, cal, data, gid.ModelError(np.zeros((len(cf.fit.x),) * 2),
                                                         np.zeros(len(SIGNALS)), 0), level)
                worst = max(e["rms_sigma"], key=e["rms_sigma"].get)
                e.update(rejected=True, reason=(
                    f"not fitted: its best start already leaves "
                    f"{e['rms_sigma'][worst]:.1f} sigma RMS on {worst}, "
                    f"{c0 / max(best, 1e-300):.3g} times the squared residuals of the best "
                    f"candidate's start (limit {RELATIVE_REJECT:g})"))
                entries.append(e)
                continue
            fitted.append(candidate_fit(cal, fm, data, sims=FIT_SIMS, start=st, closing=False))
        # a leak may have closed again inside the window: tried for the leaks not hopeless
        # next to the best open fit (the same limit as for the starts)
        limit = RELATIVE_REJECT * max(min((cf.fit.chi2 for cf in fitted), default=0.0), n)
        for i, cf in enumerate(fitted):
            if cf.model.kind == "leak" and cf.fit.chi2 <= limit:
                fitted[i] = with_closing(cal, data, cf, sims=FIT_SIMS)
        for cf in fitted:
            me = _model_error(cf, cal, data, ensemble)
            entries.append(_entry(cf, cal, data, me, level))
            if not entries[-1]["rejected"]:
                accepted[cf.model.fault] = cf.fit.residuals[:data.ybar.size]
    ranked = gid.rank(entries)
    best = next((e["score"] for e in ranked if e["score"] is not None), None)
    for e in ranked:
        e["delta_score"] = None if e["score"] is None or best is None else e["score"] - best
    ties = gid.indistinguishable(accepted)
    for e in ranked:
        e["indistinguishable_from"] = ties.get(e["fault"], [])
    return ranked
