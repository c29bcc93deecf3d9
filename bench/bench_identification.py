"""Fault identification: its cost per recording, and how it ranks on mismatched plants.

Issue 11's benchmark, two parts.

* **Cost.**  Every fault scenario of the default model's faults (seed 0, its own
  duration; ``lab.evaluation.grid.default_scenarios``) is
  diagnosed without identification, then
  :func:`transcend_lab.systems.cooling.identification.identify` is timed on the
  result (best of ``repeat`` runs, wall clock, one process).  Rows: the slowest
  and the mean identification per recording [s] (target <= 5 s on one core),
  and identification over the rest of the pipeline (monitor and engine) as a
  ratio, measured in the same run; and the slowest and mean on a plant that sits
  at its own cap (evaluation draw 1), where every start is computed twice.
* **Ranking on mismatched plants** (:mod:`transcend_lab.lab.studies.identification`):
  every fault scenario x ``seeds`` noise seeds, each on its own plant with
  every coefficient drawn within +-20 % (draw = seed).  Rows: ``top1_rate``
  (true fault ranked first, among the runs where refinement kept it; target
  >= 0.85), ``median_size_error`` (relative to the fault's magnitude),
  ``interval_coverage`` (target 0.80-0.99), and the large leak's top-1 rate
  (>= 0.95), Irad_out+ rejected or ranked below (>= 0.95) and diameter within
  +-25 % (>= 0.90); each also without the plants that vent through their cap
  at the start (a testbed artefact, docs/identification.md section 8).
  The study runs in ``workers`` processes; it measures quality, not speed.

``python -m bench identification`` (``--quick``: 3 scenarios x 2 seeds, no
repeat) prints the rows and writes ``reports/benchmarks/identification.json``.
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd

from bench.common import row
from transcend_lab.lab.evaluation.grid import RunSpec, default_scenarios
from transcend_lab.lab.studies.identification import identification_run, sweep_metrics
from transcend_lab.pipeline import diagnose_recording
from transcend_lab.systems.cooling import identification as ci
from transcend_lab.systems.cooling.testbed import SCENARIOS, simulate

NAME = "identification"
TARGET_S = 5.0


def _one(spec: tuple[str, int]) -> dict:
    return identification_run(spec[0], spec[1], mismatch=0.2)


def _cost(names: list[str], repeat: int, plant: dict | None = None
          ) -> dict[str, dict[str, float]]:
    out = {}
    for name in names:
        rec = simulate(name, seed=0, **(plant or {}))
        t0 = time.perf_counter()
        run = diagnose_recording(rec, identify=False)
        t_pipe = time.perf_counter() - t0
        best = float("inf")
        n = 0
        for _ in range(repeat):
            t0 = time.perf_counter()
            ident = ci.identify(rec, run.result, trace=run.trace)
            best = min(best, time.perf_counter() - t0)
            n = len(ident)
        out[name] = {"identify_s": best, "pipeline_s": t_pipe, "candidates": n}
    return out


def run(quick: bool, out_dir: Path, workers: int = 2) -> dict:
    # the scenarios of the default model's faults (the evaluation's default set): the
    # two faults outside the paper's set have no name in that model
    faults = [n for n in default_scenarios() if SCENARIOS[n].fault is not None]
    names = ["large_leak", "small_leak", "radiator_clog"] if quick else faults
    cost = _cost(names, 1 if quick else 2)
    slow = max(cost, key=lambda n: cost[n]["identify_s"])
    mean = sum(c["identify_s"] for c in cost.values()) / len(cost)
    ratio = sum(c["identify_s"] for c in cost.values()) / sum(
        c["pipeline_s"] for c in cost.values())
    # a plant at its own cap: every start is computed twice (docs/identification.md
    # section 3); draw 1 of the evaluation's +-20 % plants vented on its warm-up
    capped = _cost(names, 1, RunSpec(0, "nominal", 1.0, 1.0, 0, 1, 0.2).plant())
    slow_c = max(capped, key=lambda n: capped[n]["identify_s"])
    mean_c = sum(c["identify_s"] for c in capped.values()) / len(capped)
    seeds = range(2 if quick else 10)
    specs = [(n, k) for n in names for k in seeds]
    with ProcessPoolExecutor(workers) as ex:
        rows_ = list(ex.map(_one, specs))
    frame = pd.DataFrame(rows_)
    m = sweep_metrics(frame)
    b = "identification"
    rows = [
        row(b, f"identify, slowest recording ({slow}, {cost[slow]['candidates']} candidates) "
               "[s]", cost[slow]["identify_s"], f"<= {TARGET_S:g}",
            cost[slow]["identify_s"] <= TARGET_S),
        row(b, f"identify, mean over {len(cost)} recordings [s]", mean, f"<= {TARGET_S:g}",
            mean <= TARGET_S),
        row(b, "identify / (monitor + engine), same recordings", ratio),
        row(b, f"identify on a plant at its cap (evaluation draw 1), slowest recording "
               f"({slow_c}) [s]", capped[slow_c]["identify_s"], f"<= {TARGET_S:g}",
            capped[slow_c]["identify_s"] <= TARGET_S),
        row(b, f"identify on a plant at its cap, mean over {len(capped)} recordings [s]",
            mean_c, f"<= {TARGET_S:g}", mean_c <= TARGET_S),
    ]

    def fig(prefix: str, block: dict) -> None:
        t1, cov = block.get("top1_rate"), block.get("interval_coverage")
        rows.append(row(b, f"{prefix}top-1 rate ({block.get('kept')} runs with the true "
                           "fault kept)", t1, ">= 0.85", None if t1 is None else t1 >= 0.85))
        rows.append(row(b, f"{prefix}median relative size error", block.get("median_size_error")))
        rows.append(row(b, f"{prefix}95 % interval coverage", cov, "0.80-0.99",
                        None if cov is None else 0.80 <= cov <= 0.99))

    fig(f"mismatch +-20 %, {m['runs']} runs ({m['errors']} errors, {m['not_applicable']} n/a): ", m)
    if "without_cap_venting" in m:
        fig(f"same, without the {m['cap_venting_runs']} cap-venting plants: ",
            m["without_cap_venting"])
    for key, lab in (("large_leak_top1_rate", "large leak: Rleak- ranked first"),
                     ("large_leak_irad_below_rate", "large leak: Irad_out+ rejected or below"),
                     ("large_leak_diameter_within_25pct", "large leak: diameter within 25 %")):
        if key in m:
            tgt = 0.90 if "diameter" in key else 0.95
            rows.append(row(b, lab, m[key], f">= {tgt:g}", m[key] >= tgt))
    frame.to_csv(out_dir / "identification_runs.csv", index=False)
    return {"cost": cost, "cost_at_cap": capped, "metrics": m, "summary": rows}
