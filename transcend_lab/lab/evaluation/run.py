"""One evaluation run: simulate the mismatched testbed, diagnose, record the outcome.

:func:`run_one` is a pure function of its :class:`~.grid.RunSpec` (and of the
diagnosis model and monitor settings): the plant draw and the noise seed come from
the spec, so it gives the same row in any process.  It never raises for a run that
fails: a simulation or diagnosis that raises is recorded with ``status = 'error'``,
the stage and the message, so that no run is silently dropped or redrawn.

The row holds the spec, the ground truth, and the per-run quantities of the DX
Competition framework (Kurtoglu et al. 2009; Feldman et al. 2010; the definitions
are in docs/evaluation.md section 3): the detection outcome (true positive, false
positive, false negative), the detection time, the isolation time (last change of
the candidate set), the final candidates, whether the true fault is kept, the set
size, exactness, the classification error and the utility, and the wall time.  For
a detected run that loses the true fault it also records where: the refuting step,
time, signal, observed symbol and rule (:func:`refutation_rule`).

Examples
--------
>>> from transcend_lab.lab.evaluation.grid import RunSpec
>>> row = run_one(RunSpec(0, 'large_leak', 1.0, 1.0, 0, 0, 0.0, duration=30.0))
>>> row['status'], row['outcome'], row['kept'], row['candidates']
('ok', 'TP', True, 'Irad_out+ Irad_out- Rhose_up- Rleak- Rrad+')
>>> bad = run_one(RunSpec(1, 'nominal', None, 1.0, 0, 0, 0.0, duration=-1.0))
>>> bad['status'], bad['error_stage'], bad['error'].startswith('ValueError: duration')
('error', 'simulate', True)
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Sequence
from dataclasses import replace
from functools import lru_cache
from typing import Any

import numpy as np

from ...core.recording import Recording
from ...core.symbols import Fault
from ...model.tcg import TemporalCausalGraph
from ...monitor import MonitorConfig
from ...pipeline import Assumptions, diagnose_recording
from ...signals.glr import glr
from ...signals.median import median_filter
from ...systems.cooling.constants import FAULT_PARAMETERS, SENSORS, PlantParams
from ...systems.cooling.testbed import SCENARIOS, simulate, steady_state
from ...systems.cooling.testbed.scenarios import fault_free_window, scaled_size
from .grid import RunSpec
from .metrics import classification_error, utility

__all__ = ["run_one", "run_batch", "refutation_rule", "RULES", "fault_size", "COLUMNS",
           "not_applicable", "NOT_IDENTIFIED"]

#: The refuting rules (docs/evaluation.md section 4), plus ``'not-generated'``: hypothesis
#: generation at the first alarm did not produce the true fault.
RULES: tuple[str, ...] = ("jump-unpredicted", "jump-sign", "jump-missing", "magnitude",
                          "slope", "unaffected", "not-generated")

# reason texts of transcend_lab.diagnosis.refinement, most specific first
_REASON_RULES: tuple[tuple[re.Pattern[str], str], ...] = (
    (re.compile(r"^jump .* observed, predicted order 0 is '0'"), "jump-unpredicted"),
    (re.compile(r"^jump .* observed, predicted jump"), "jump-sign"),
    (re.compile(r"^predicted jump .* not seen"), "jump-missing"),
    (re.compile(r"never affects this signal"), "unaffected"),
    (re.compile(r"^magnitude "), "magnitude"),
    (re.compile(r"^slope "), "slope"),
)

#: Columns of a run's row, in order (docs/evaluation.md section 3).
COLUMNS: tuple[str, ...] = (
    "run_id", "scenario", "fault", "size_factor", "size", "size_unit", "noise", "seed",
    "draw", "mismatch", "duration", "pre_fault", "noise_seed", "fault_time", "x0",
    "effect_snr", "effect_h", "status", "error_stage", "error",
    "covered", "detected", "outcome", "detected_at", "detection_time_s",
    "isolation_time_s", "first_symbols", "candidates", "n_candidates", "generated",
    "kept", "exact", "classification_error", "utility", "final_step", "lost_step",
    "lost_time", "lost_signal", "lost_symbol", "lost_rule", "lost_reason", "top_fault",
    "top_group", "ranking", "rejected", "size_estimate", "size_lo", "size_hi", "wall_time_s")


#: ``top_fault`` of a detected run whose candidates could not be fitted (the plant
#: model cannot be calibrated to the recording's nominal levels).
NOT_IDENTIFIED = "(not identified)"


def refutation_rule(refutation: Any) -> str:
    """The rule that refuted a hypothesis: ``refutation.rule`` if set, else from its reason.

    One of 'jump-unpredicted' (a '?' where the fault predicts no jump), 'jump-sign'
    (a '?' of the other sign), 'jump-missing' (a predicted jump not seen, strict
    mode), 'magnitude', 'slope' (a deviation of the other sign than predicted),
    'unaffected' (a deviation on a signal the fault never affects), or 'other'.

    >>> from transcend_lab.diagnosis.engine import Refutation
    >>> from transcend_lab.core.symbols import Fault
    >>> r = Refutation(Fault.parse('Rrad+'), 0, 11.0, 'P2',
    ...                "jump '?-' observed, predicted order 0 is '0'")
    >>> refutation_rule(r)
    'jump-unpredicted'
    >>> refutation_rule(replace(r, reason="slope '-' contradicts predicted '+' (order 1)"))
    'slope'
    """
    rule = getattr(refutation, "rule", None)
    if rule:
        return str(rule)
    reason = str(getattr(refutation, "reason", refutation))
    for pattern, name in _REASON_RULES:
        if pattern.search(reason):
            return name
    return "other"


def fault_size(scenario: str, factor: float, plant: dict[str, float]) -> float:
    """The fault size of ``scenario`` at ``factor`` for the drawn plant.

    :func:`~transcend_lab.systems.cooling.testbed.scenarios.scaled_size`, except for
    the thermostat, whose stuck opening is an absolute level: its distance is scaled
    from the drawn plant's own regulated opening (so factor 1 is the documented
    level on every plant (stuck closed: the drawn bleed-hole opening ``x_min``), and
    a fraction stays between this plant's operating point and that level).

    >>> fault_size('large_leak', 0.5, {})
    4.0
    >>> round(fault_size('thermostat_stuck_open', 0.0, {}), 3)  # the nominal opening
    0.255
    """
    sc = SCENARIOS[scenario]
    field = FAULT_PARAMETERS[Fault.parse(sc.fault).param].field
    if field != "x_stuck":
        return scaled_size(scenario, factor)
    p = replace(PlantParams(), **plant)
    x0 = steady_state(p).outputs["x"]
    # "stuck closed" is the bleed hole alone: this plant's own x_min
    target = p.x_min if sc.size <= PlantParams().x_min else sc.size
    return float(min(max(x0 + (target - x0) * factor, p.x_min), 1.0))


def not_applicable(scenario: str, size: float, x0: float) -> str | None:
    """Why ``scenario`` at ``size`` cannot be injected in a plant whose opening is ``x0``.

    A drawn plant whose thermostat is saturated (fully open, ``x0 = 1``, or at its
    bleed hole, ``x0 = x_min``) has nothing left to stick in that direction: the
    fault leaves the plant unchanged.  Such a run is not a fault run; it is recorded
    with ``status`` 'n/a' and this reason, and every rate leaves it out.  None for
    every other scenario and size.

    >>> not_applicable('thermostat_stuck_open', 1.0, 1.0)
    'thermostat already at x = 1.000: a stuck opening of 1.000 changes nothing'
    >>> not_applicable('thermostat_stuck_open', 0.8, 0.255) is None
    True
    """
    sc = SCENARIOS[scenario]
    if sc.fault is None or FAULT_PARAMETERS[Fault.parse(sc.fault).param].field != "x_stuck":
        return None
    if abs(size - x0) > 1e-9 * max(1.0, abs(x0)):
        return None
    return f"thermostat already at x = {x0:.3f}: a stuck opening of {size:.3f} changes nothing"


@lru_cache(maxsize=4)
def _default_model(assumptions: str) -> TemporalCausalGraph:
    return Assumptions.named(assumptions).model()


def _first_line(exc: BaseException) -> str:
    """``Type: message`` on one line (a multi-line message joined by spaces)."""
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}".strip()


def _isolation_time(history: Any) -> float:
    """Time (end of step) of the last change of the candidate set, s."""
    last, prev = math.nan, None
    for t, cands in zip(history["time"], history["candidates"], strict=True):
        key = tuple(cands)
        if key != prev:
            last, prev = float(t), key
    return last


#: Post-fault length [s] of the longest fault scenario: what a nominal run of a study
#: with ``pre_fault`` watches after its nominal window.
_LONGEST_AFTER_FAULT: float = max(s.duration - s.time for s in SCENARIOS.values()
                                  if s.fault is not None)


def _timing(spec: RunSpec) -> dict[str, float]:
    """``duration`` and ``fault_time`` overrides of the run (empty: the scenario's)."""
    sc = SCENARIOS[spec.scenario]
    kw: dict[str, float] = {}
    if spec.pre_fault is not None:
        if sc.fault is None:
            kw["duration"] = spec.pre_fault + _LONGEST_AFTER_FAULT
        else:
            kw["fault_time"] = spec.pre_fault
            kw["duration"] = sc.duration + spec.pre_fault - sc.time
    if spec.duration is not None:
        kw["duration"] = spec.duration
    return kw


def _clean_deviations(spec: RunSpec, kw: dict[str, Any]) -> dict[str, np.ndarray]:
    """Each sensor's noise-free, median-filtered deviation after the fault, per sample.

    The run's own plant and fault simulated without noise (the plant trajectory is the
    testbed's cached one), passed through the monitor's median filter (so a transient
    shorter than the filter's reach, such as the inertance ringing of
    docs/cooling_model.md section 10, counts as what the monitor can see of it), minus
    the reading at the fault time, from the fault on.
    """
    clean = simulate(spec.scenario, seed=0, **{**kw, "noise_scale": 0.0})
    k = int(np.searchsorted(clean.time, float(clean.fault["time"])))
    out = {}
    for spec_s in SENSORS:
        if spec_s.name in clean.frame:
            y = median_filter(clean.frame[spec_s.name].to_numpy(), MonitorConfig.median_length)
            out[spec_s.name] = y[k:] - y[k]
    return out


def effect_snr(deviations: dict[str, np.ndarray], noise: float) -> float:
    """Largest noise-free deviation of a sensor, in its noise sigmas (``noise x sigma``).

    Below about 0.5 (the monitor's smallest detectable shift for the default GLR
    window) an alarm cannot be the fault's doing.

    >>> effect_snr({'P1': np.array([0.0, -0.6, -1.2])}, noise=2.0)
    2.0
    """
    sig = {s.name: s.sigma for s in SENSORS}
    return max((float(np.max(np.abs(d))) / (noise * sig[m]) for m, d in deviations.items()
                if d.size), default=0.0)


def effect_h(deviations: dict[str, np.ndarray], sigma: dict[str, float], threshold: float,
             window: int | None, clip: float | None = None) -> float:
    """The GLR statistic the noise-free effect reaches, as a multiple of the threshold.

    The monitor's decision function (``transcend_lab.signals.glr.glr``, its window, its
    clipping at ``clip`` sigma) applied to each sensor's noise-free deviation with the
    noise sigma the monitor estimated for that sensor; the largest value over sensors and
    samples, divided by ``threshold``.  Below 1 the fault's effect alone does not reach
    the threshold: a size the monitor is not designed to detect (noise may still carry
    it over, or hide a larger one).  A transient of a few samples can have a large
    ``effect_snr`` and a small ``effect_h``: a change in mean needs a lasting shift.

    >>> effect_h({'P1': np.full(50, 1.0)}, {'P1': 0.5}, threshold=20.0, window=250)
    5.0
    """
    best = 0.0
    for m, d in deviations.items():
        sg = sigma.get(m)
        if sg is None or not sg > 0 or d.size == 0:
            continue
        r = d if clip is None else np.clip(d, -clip * sg, clip * sg)
        stat = glr(r, 0.0, sg, threshold, window=window).statistic
        best = max(best, float(np.nanmax(stat)))
    return best / threshold


def _empty_row(spec: RunSpec) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(COLUMNS)
    row.update(spec.to_dict())
    return row


def run_one(spec: RunSpec, model: TemporalCausalGraph | None = None,
            config: MonitorConfig | None = None, assumptions: str = "robust",
            identify: bool = False) -> dict[str, Any]:
    """Simulate, diagnose and score one run; one row of the runs table (:data:`COLUMNS`).

    Parameters
    ----------
    spec : RunSpec
        The run (scenario, size factor, noise, seed, draw, mismatch, duration).
    model : TemporalCausalGraph, optional
        The diagnosis model, default :func:`~transcend_lab.systems.cooling.model.cooling_model`
        of the nominal plant (never re-derived for the draw).
    config : MonitorConfig, optional
        Monitor settings (default: :class:`~transcend_lab.monitor.MonitorConfig`).
    assumptions : {'robust', 'paper'}
        The diagnosis assumptions (:class:`~transcend_lab.pipeline.Assumptions`); also
        choose the default model.
    identify : bool, default False
        Also run fault identification (docs/identification.md; about 2 s per
        detected run) and record ``top_fault`` and the size estimate.

    Returns
    -------
    dict
        ``status`` 'ok', 'error' (then ``error_stage`` 'simulate' or 'diagnose' and
        ``error`` the exception's type and message on one line) or 'n/a' (the fault
        cannot be injected in this plant, :func:`not_applicable`; ``error`` says why);
        ``x0`` the drawn plant's regulated thermostat opening (1 or ``x_min``:
        saturated); ``outcome`` 'TP' (detected after the fault), 'FP' (an alarm before
        the fault, or any alarm in a nominal run), 'FN' (a fault never detected) or
        'TN'; times in s from the fault's start; ``candidates`` space-separated;
        ``lost_*`` where a detected run lost its true fault.
    """
    t0 = time.perf_counter()
    row = _empty_row(spec)
    sc = SCENARIOS[spec.scenario]
    row["fault"] = sc.fault
    row["size_unit"] = sc.size_unit
    tcg = _default_model(assumptions) if model is None else model
    try:
        plant = spec.plant()
        row["x0"] = steady_state(replace(PlantParams(), **plant)).outputs["x"]
        kw: dict[str, Any] = {"noise_scale": spec.noise, **plant, **_timing(spec)}
        if sc.fault is not None:
            kw["fault_size"] = fault_size(spec.scenario, float(spec.size_factor), plant)
            row["size"] = kw["fault_size"]
            reason = not_applicable(spec.scenario, kw["fault_size"], row["x0"])
            if reason is not None:
                row.update(status="n/a", error=reason, wall_time_s=time.perf_counter() - t0)
                return row
        rec = simulate(spec.scenario, seed=spec.noise_seed, **kw)
        deviations = None
        if sc.fault is not None:
            deviations = _clean_deviations(spec, kw)
            row["effect_snr"] = effect_snr(deviations, spec.noise)
        elif spec.pre_fault is not None:  # the fault runs' nominal window
            rec = Recording(rec.frame, {**rec.meta,
                                        "nominal_window": list(fault_free_window(spec.pre_fault))})
    except (ValueError, RuntimeError, ArithmeticError) as exc:
        row.update(status="error", error_stage="simulate", error=_first_line(exc),
                   wall_time_s=time.perf_counter() - t0)
        return row
    row["duration"] = float(rec.duration)
    fault_time = None if rec.fault is None else float(rec.fault["time"])
    row["fault_time"] = fault_time
    try:
        run = diagnose_recording(rec, model=tcg, config=config, assumptions=assumptions,
                                 identify=identify)
    except (ValueError, RuntimeError, ArithmeticError) as exc:
        row.update(status="error", error_stage="diagnose", error=_first_line(exc),
                   wall_time_s=time.perf_counter() - t0)
        return row
    res = run.result
    row["status"] = "ok"
    if deviations is not None:
        cfg = run.config.at(rec.sample_time)
        row["effect_h"] = effect_h(deviations, run.trace.sigma, float(run.trace.threshold),
                                   cfg.glr_window, cfg.glr_clip)
    true = None if sc.fault is None else Fault.parse(sc.fault)
    row["covered"] = None if true is None else true.param in tcg.params()
    cands = [str(c) for c in res.candidates]
    detected = res.detected_at is not None
    row["detected"] = detected
    row["detected_at"] = res.detected_at
    if not detected:
        row["outcome"] = "TN" if true is None else "FN"
    elif true is None or res.detected_at < fault_time:
        row["outcome"] = "FP"
    else:
        row["outcome"] = "TP"
    truth = None if true is None else str(true)
    row["candidates"] = " ".join(cands)
    row["n_candidates"] = len(cands)
    row["classification_error"] = classification_error(cands, truth)
    row["utility"] = utility(cands, truth, n_faults=2 * len(tcg.params()))
    row["final_step"] = res.final_step
    if detected and len(res.history):
        first = int(res.history["step"].iloc[0])
        row["first_symbols"] = " ".join(f"{m}:{f}" for m, f in res.features[first].items())
    if row["outcome"] == "TP":
        row["detection_time_s"] = float(res.detected_at) - fault_time
        row["isolation_time_s"] = _isolation_time(res.history) - fault_time
        row["generated"] = true in res.generated
        row["kept"] = truth in cands
        row["exact"] = cands == [truth]
        if row["covered"] and not row["kept"]:
            _record_loss(row, res, true)
    _record_identification(row, res)
    if identify and row["outcome"] == "TP" and cands and row["top_fault"] is None:
        row["top_fault"] = NOT_IDENTIFIED  # counted as a miss of the top-1 rate
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def _record_loss(row: dict[str, Any], res: Any, true: Fault) -> None:
    """Where and why a detected run lost its (modelled) true fault."""
    ref = next((r for r in res.refuted if r.fault == true), None)
    if ref is None:  # never generated at the first alarm
        first = int(res.history["step"].iloc[0])
        feats = res.features[first]
        dev = [m for m, f in feats.items() if f.magnitude.is_deviation]
        row.update(lost_step=first, lost_time=float(res.history["time"].iloc[0]),
                   lost_signal=" ".join(dev), lost_symbol=" ".join(str(feats[m]) for m in dev),
                   lost_rule="not-generated",
                   lost_reason="hypothesis generation at the first alarm did not produce it")
        return
    feat = res.features.get(ref.step, {}).get(ref.signal)
    row.update(lost_step=int(ref.step), lost_time=float(ref.time), lost_signal=ref.signal,
               lost_symbol=None if feat is None else str(feat),
               lost_rule=refutation_rule(ref), lost_reason=ref.reason)


def _record_identification(row: dict[str, Any], res: Any) -> None:
    """Top-ranked identified fault and its size estimate, when the result carries them."""
    ident = getattr(res, "identification", None)
    if not ident:
        return
    top = ident[0]
    row["top_fault"] = str(top.get("fault"))
    row["ranking"] = " ".join(str(e.get("fault")) for e in ident)   # best first
    row["rejected"] = " ".join(sorted(str(e.get("fault")) for e in ident if e.get("rejected")))
    # the top fault and the candidates the recording cannot tell from it
    row["top_group"] = " ".join(sorted([row["top_fault"]] + [
        str(f) for f in top.get("indistinguishable_from") or []]))
    est = top.get("size_estimate", top.get("estimate"))
    row["size_estimate"] = None if est is None else float(est)
    interval = top.get("size_interval", top.get("interval"))
    if interval is not None and len(interval) == 2:
        row["size_lo"], row["size_hi"] = float(interval[0]), float(interval[1])


def run_batch(specs: Sequence[RunSpec], model: TemporalCausalGraph | None = None,
              config: MonitorConfig | None = None,
              assumptions: str = "robust", identify: bool = False) -> list[dict[str, Any]]:
    """:func:`run_one` of each spec, in order (one task of the Dask runner).

    The runner batches specs that share a plant trajectory (same scenario, size and
    draw; the noise seed and level only change the sensors), so the testbed's
    trajectory cache serves the batch.

    >>> from transcend_lab.lab.evaluation.grid import build_grid
    >>> rows = run_batch(build_grid(['nominal'], seeds=1, sizes=(1.0,), draws=1,
    ...                             pre_fault=30.0))
    >>> [(r['scenario'], r['outcome']) for r in rows]
    [('nominal', 'TN')]
    """
    return [run_one(s, model, config, assumptions, identify) for s in specs]
