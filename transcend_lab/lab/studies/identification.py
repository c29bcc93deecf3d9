"""How fault identification behaves on mismatched plants: the numbers of notebook 08.

A run simulates a testbed scenario on a *mismatched* plant -- the cooling
system's tolerance rules at ``m`` (:mod:`~transcend_lab.systems.cooling.tolerance`:
every physical coefficient multiplied by a factor uniform in ``[1 - m, 1 + m]``, the
room temperatures moved by up to ``25 m`` K, the fault inputs kept;
:func:`~transcend_lab.systems.cooling.identification.perturbed_params`, draw
``seed``) -- with a fault size scaled by ``size_factor``
(:func:`~transcend_lab.lab.evaluation.run.fault_size`, as the evaluation sweep does: a
stuck thermostat's level from the drawn plant's own opening and bleed hole), diagnoses
it with the nominal model and records what identification ranked first, its
estimate against the true size, and whether the 95 % interval covers it.

* :func:`mismatched_overrides` -- the plant overrides of one draw;
* :func:`identification_run` -- one run, one row;
* :func:`identification_sweep` -- a grid of runs, a DataFrame;
* :func:`sweep_metrics` -- ``top1_rate``, ``median_size_error``,
  ``interval_coverage`` and the large-leak figures of docs/identification.md
  section 8.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from dataclasses import fields, replace
from typing import Any

import numpy as np
import pandas as pd

from ...pipeline import diagnose_recording
from ...systems.cooling.constants import PlantParams
from ...systems.cooling.identification import perturbed_params
from ...systems.cooling.testbed import SCENARIOS, simulate
from ...systems.cooling.testbed.plant import steady_state
from ..evaluation.run import fault_size, not_applicable

__all__ = ["mismatched_overrides", "identification_run", "identification_sweep",
           "sweep_metrics", "relative_size_error", "cap_venting"]


def mismatched_overrides(draw: int, mismatch: float = 0.2) -> dict[str, float]:
    """The testbed overrides of mismatched plant number ``draw`` (seeded, reproducible).

    Examples
    --------
    >>> o = mismatched_overrides(0)
    >>> 0.8 <= o['k_rad'] / 1e10 <= 1.2, 'a_leak' in o
    (True, False)
    >>> mismatched_overrides(0, 0.0)
    {}
    """
    if mismatch == 0:
        return {}
    p = perturbed_params(PlantParams(), np.random.default_rng([7, int(draw)]), mismatch)
    base = PlantParams()
    return {f.name: float(getattr(p, f.name)) for f in fields(PlantParams)
            if getattr(p, f.name) == getattr(p, f.name)
            and getattr(p, f.name) != getattr(base, f.name)}


def cap_venting(overrides: dict[str, float]) -> bool | None:
    """Whether the plant's closed-loop steady top-tank pressure is above its cap setting.

    The testbed's steady state of such a plant has vented (``vented_L > 0``) and
    sits at the cap pressure, where every later pressure rise vents for good
    (docs/identification.md section 8).  None if no steady state is found.

    >>> cap_venting({}), cap_venting(mismatched_overrides(0))
    (False, True)
    """
    p = replace(PlantParams(), **overrides)
    try:
        ss = steady_state(p)
    except ValueError:
        return None
    return bool(ss.outputs["vented_L"] > 0.0)


def relative_size_error(estimate: float, true: float, nominal: float) -> float:
    """``|estimate - true| / |true - nominal|``: the error relative to the fault's magnitude.

    The magnitude is the distance of the true size from the no-fault value (a
    leak diameter from 0, a factor from 1, a speed ratio from 1, a stuck
    opening from the operating opening), so a stopped fan (size 0) has a
    relative error too.

    >>> relative_size_error(7.0, 8.0, 0.0), relative_size_error(4.6, 4.0, 1.0)
    (0.125, 0.2)
    """
    d = abs(true - nominal)
    return abs(estimate - true) / d if d > 0 else math.inf


def identification_run(scenario: str, seed: int = 0, *, draw: int | None = None,
                       size_factor: float = 1.0, mismatch: float = 0.2,
                       noise_scale: float = 1.0) -> dict[str, Any]:
    """Simulate, diagnose and identify one mismatched run; one row of results.

    Parameters
    ----------
    scenario : str
        A fault scenario of :data:`~transcend_lab.systems.cooling.testbed.SCENARIOS`.
    seed : int
        Sensor-noise seed.
    draw : int, optional
        Mismatched plant number (default: ``seed``).
    size_factor : float
        Scales the fault's distance from nominal (1 = the documented size).
    mismatch : float
        Plant mismatch ``m`` (0: the model's own plant).
    noise_scale : float
        Multiplies the sensor noise.

    Returns
    -------
    dict
        ``scenario, fault, size, size_unit, seed, draw, mismatch, noise_scale,
        status`` (``'ok'``, ``'error'`` with ``message``, or ``'n/a'``: a thermostat
        already at the level it would stick at), ``candidates``
        (final), ``true_kept``, ``ranking`` (faults best first), ``top``,
        ``top_rejected``, ``true_rank`` (1-based, None if absent),
        ``true_rejected``, ``estimate``, ``interval``, ``covered``,
        ``size_error`` (:func:`relative_size_error` of the true fault's
        entry), ``wall_s`` (identification included).

    Examples
    --------
    >>> row = identification_run('large_leak', seed=0, mismatch=0.0)
    >>> row['top'], row['covered'], round(row['estimate'], 1)
    ('Rleak-', True, 8.0)
    """
    sc = SCENARIOS[scenario]
    if sc.fault is None:
        raise ValueError(f"scenario: {scenario!r} has no fault")
    draw = int(seed) if draw is None else int(draw)
    over = mismatched_overrides(draw, mismatch)
    size = fault_size(scenario, size_factor, over)
    row: dict[str, Any] = {"scenario": scenario, "fault": sc.fault, "size": size,
                           "size_unit": sc.size_unit, "seed": int(seed), "draw": draw,
                           "mismatch": float(mismatch), "noise_scale": float(noise_scale),
                           "status": "ok", "message": ""}
    t0 = time.perf_counter()
    row["cap_venting"] = cap_venting(over)
    reason = not_applicable(scenario, size, steady_state(replace(PlantParams(), **over))
                            .outputs["x"])
    if reason is not None:   # a saturated thermostat: nothing left to stick
        row.update(status="n/a", message=reason, wall_s=time.perf_counter() - t0)
        return row
    try:
        rec = simulate(scenario, seed=int(seed), fault_size=size, noise_scale=noise_scale,
                       **over)
        run = diagnose_recording(rec)
    except (ValueError, RuntimeError) as exc:
        row.update(status="error", message=str(exc).splitlines()[0] if str(exc) else "")
        row["wall_s"] = time.perf_counter() - t0
        return row
    row["wall_s"] = time.perf_counter() - t0
    res = run.result
    ident = res.identification
    ranking = [e["fault"] for e in ident]
    row.update(candidates=[str(c) for c in res.candidates],
               true_kept=sc.fault in [str(c) for c in res.candidates], ranking=ranking,
               top=ranking[0] if ranking else None,
               top_rejected=bool(ident[0]["rejected"]) if ident else None)
    true = next((e for e in ident if e["fault"] == sc.fault), None)
    row["true_rank"] = ranking.index(sc.fault) + 1 if true is not None else None
    row["true_rejected"] = None if true is None else bool(true["rejected"])
    if true is not None and true["size_estimate"] is not None:
        lo, hi = true["size_interval"]
        nominal = float(true["nominal_size"])
        row.update(estimate=float(true["size_estimate"]), interval=[float(lo), float(hi)],
                   covered=bool(lo <= size <= hi),
                   size_error=relative_size_error(float(true["size_estimate"]), size,
                                                  nominal))
        if "diameter_mm" in true:
            row["diameter_mm"] = float(true["diameter_mm"])
    else:
        row.update(estimate=None, interval=None, covered=None, size_error=None)
    return row


def identification_sweep(scenarios: Iterable[str], seeds: Iterable[int] = range(3), *,
                         sizes: Iterable[float] = (1.0,), mismatch: float = 0.2,
                         noise_scale: float = 1.0) -> pd.DataFrame:
    """:func:`identification_run` over scenarios x size factors x seeds (draw = seed).

    Examples
    --------
    >>> df = identification_sweep(['large_leak'], seeds=[0], mismatch=0.0)
    >>> df[['scenario', 'top', 'covered']].values.tolist()
    [['large_leak', 'Rleak-', True]]
    """
    rows = [identification_run(sc, int(seed), size_factor=float(f), mismatch=mismatch,
                               noise_scale=noise_scale)
            for sc in scenarios for f in sizes for seed in seeds]
    return pd.DataFrame(rows)


def sweep_metrics(frame: pd.DataFrame) -> dict[str, Any]:
    """The identification figures of a sweep (docs/identification.md section 8).

    * ``top1_rate``: among runs whose true fault survived refinement, the
      fraction in which identification ranks it first;
    * ``median_size_error``: median :func:`relative_size_error` of the true
      fault's estimate, over the runs where it is ranked first;
    * ``interval_coverage``: fraction of those runs whose 95 % interval covers
      the true size;
    * ``runs``, ``not_applicable`` (saturated thermostats, left out), ``errors``
      (simulation or calibration failures, counted, not
      dropped silently), ``kept`` (runs with the true fault kept);
    * ``without_cap_venting``: the first three over the runs whose plant does
      not vent through its cap at the start (:func:`cap_venting`), and
      ``cap_venting_runs``;
    * for the large leak (when in the sweep): ``large_leak_top1_rate``,
      ``large_leak_irad_below_rate`` (Irad_out+ rejected or ranked below
      Rleak-), ``large_leak_diameter_within_25pct``;
    * ``per_scenario``: the first three per scenario, and ``mean_wall_s``.

    Examples
    --------
    >>> df = identification_sweep(['large_leak'], seeds=[0], mismatch=0.0)
    >>> m = sweep_metrics(df)
    >>> m['top1_rate'], m['interval_coverage'], m['large_leak_top1_rate']
    (1.0, 1.0, 1.0)
    """
    ok = frame[frame["status"] == "ok"] if len(frame) else frame
    out: dict[str, Any] = {"runs": int(len(frame)),
                           "errors": int((frame["status"] == "error").sum()) if len(frame) else 0,
                           "not_applicable": int((frame["status"] == "n/a").sum())
                           if len(frame) else 0}

    def block(df: pd.DataFrame) -> dict[str, Any]:
        kept = df[df["true_kept"].astype(bool)] if len(df) else df
        top1 = kept[kept["top"] == kept["fault"]] if len(kept) else kept
        err = pd.to_numeric(top1["size_error"], errors="coerce").dropna() if len(top1) else []
        cov = top1["covered"].dropna().astype(bool) if len(top1) else []
        return {"runs": int(len(df)), "kept": int(len(kept)),
                "top1_rate": float(len(top1) / len(kept)) if len(kept) else None,
                "median_size_error": float(np.median(err)) if len(err) else None,
                "interval_coverage": float(np.mean(cov)) if len(cov) else None}

    out.update(block(ok))
    if len(ok) and "cap_venting" in ok:
        out["without_cap_venting"] = block(ok[ok["cap_venting"] != True])  # noqa: E712
        out["cap_venting_runs"] = int((ok["cap_venting"] == True).sum())  # noqa: E712
    out["mean_wall_s"] = float(ok["wall_s"].mean()) if len(ok) else None
    out["per_scenario"] = {name: block(g) for name, g in ok.groupby("scenario", sort=True)}
    ll = ok[ok["scenario"] == "large_leak"] if len(ok) else ok
    if len(ll):
        rk = ll["ranking"].tolist()
        below = [("Irad_out+" not in r) or (r.index("Rleak-") < r.index("Irad_out+")
                                            if "Rleak-" in r else False) for r in rk]
        d = pd.to_numeric(ll.get("diameter_mm"), errors="coerce")
        within = (np.abs(d - ll["size"]) <= 0.25 * ll["size"]) & d.notna()
        out["large_leak_top1_rate"] = float(np.mean(ll["top"] == "Rleak-"))
        out["large_leak_irad_below_rate"] = float(np.mean(below))
        out["large_leak_diameter_within_25pct"] = float(np.mean(within))
    return out

