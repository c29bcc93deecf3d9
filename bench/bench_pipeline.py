"""End-to-end speed: ``diagnose`` on 120 s recordings, as a ratio to recorded time.

Issue 5's benchmark.  Every testbed scenario (the fault-free run and each fault
scenario, its duration set to 120 s, seed 0) is written to a CSV file with its
JSON sidecar through ``testbed.simulate(...).to_csv`` -- the files
``transcend-lab diagnose`` reads -- and diagnosed the way the command does it,
from the path with the default cooling model.  Measured per recording (best of
``repeat`` runs, wall clock):

* the whole ``transcend_lab.diagnose(path, identify=False)``: the isolation
  pipeline of the paper (fault identification, on by default in the command, has
  its own benchmark, ``bench_identification``: about 1 to 4.5 s per recording);
* its stages, run one after the other as ``pipeline.diagnose_recording`` does:
  ``read`` (CSV + sidecar, validation), ``model`` (``cooling_model()``, the
  bond graph to the temporal causal graph), ``config`` (the monitor
  configuration incl. the model's jump signals), ``monitor``
  (``signal_to_symbol``: median filter, GLR, '?' test, slope, suspension),
  ``engine`` (``Transcend.diagnose``: hypotheses, signatures, refinement) and
  ``render`` (the text and JSON outputs of the command);
* inside the monitor, the share of its numerical kernels (cProfile cumulative
  time of ``median_filter``, ``nominal_statistics`` (noise level on the
  nominal window), ``glr``,
  ``estimate_derivative``, ``discontinuity_test``, ``suspension_event``; the
  rest is bookkeeping), from one profiled run over all recordings.

Goal (issue 5): at least 100 times faster than real time, i.e. recorded
seconds per wall second >= 100, for every 120 s recording.
"""

from __future__ import annotations

import cProfile
import pstats
import tempfile
import time
from pathlib import Path

from transcend_lab import pipeline, testbed
from transcend_lab.core.recording import read_csv
from transcend_lab.diagnosis.engine import Transcend
from transcend_lab.monitor import signal_to_symbol
from transcend_lab.systems.cooling.model import cooling_model

NAME = "pipeline"
TARGET = 100.0
DURATION = 120.0
STAGES = ("read", "model", "config", "monitor", "engine", "render")
KERNELS = {
    "median_filter": "signals/median.py", "nominal_statistics": "monitor.py",
    "glr": "signals/glr.py", "estimate_derivative": "signals/derivative.py",
    "discontinuity_test": "signals/discontinuity.py", "suspension_event": "responses.py",
}


def _stages(path: Path) -> dict[str, float]:
    """Wall time [s] of each stage of one diagnosis of ``path``."""
    t = {}
    t0 = time.perf_counter()
    rec = read_csv(path)
    t1 = time.perf_counter()
    model = cooling_model()
    t2 = time.perf_counter()
    cfg = pipeline.monitor_config_for(rec, model, None, source=str(path))
    t3 = time.perf_counter()
    trace = signal_to_symbol(rec, cfg)
    t4 = time.perf_counter()
    result = Transcend(model, order=2).diagnose(trace)
    t5 = time.perf_counter()
    pipeline.format_text(result, trace, source=str(path))
    pipeline.to_json(result, trace)
    t6 = time.perf_counter()
    for name, a, b in zip(STAGES, (t0, t1, t2, t3, t4, t5), (t1, t2, t3, t4, t5, t6),
                          strict=True):
        t[name] = b - a
    return t


def _kernel_shares(paths: list[Path]) -> dict[str, float]:
    """Share of the monitor's time spent in each numerical kernel (cProfile)."""
    recs = [read_csv(p) for p in paths]
    model = cooling_model()
    cfgs = [pipeline.monitor_config_for(r, model) for r in recs]
    prof = cProfile.Profile()
    prof.enable()
    for r, c in zip(recs, cfgs, strict=True):
        signal_to_symbol(r, c)
    prof.disable()
    st = pstats.Stats(prof).stats  # {(file, line, func): (cc, nc, tt, ct, callers)}
    total = sum(v[3] for k, v in st.items() if k[2] == "signal_to_symbol")
    out = {}
    for func, where in KERNELS.items():
        ct = sum(v[3] for k, v in st.items()
                 if k[2] == func and k[0].replace("\\", "/").endswith(where))
        out[func] = ct / total if total > 0 else float("nan")
    out["other (bookkeeping)"] = 1.0 - sum(out.values())
    return out


def run(quick: bool, out_dir: Path) -> dict:
    repeat = 1 if quick else 3
    names = (["nominal", "large_leak", "small_leak", "radiator_clog"] if quick
             else list(testbed.SCENARIOS))
    per: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for name in names:
            path = testbed.simulate(name, seed=0, duration=DURATION).to_csv(
                Path(tmp) / f"{name}.csv")
            paths.append(Path(path))
            recorded = read_csv(path).duration
            # the isolation pipeline of issue 5; fault identification has its own
            # benchmark (bench_identification)
            pipeline.diagnose(path, identify=False)  # warm-up (imports, caches)
            best = float("inf")
            stages = {s: float("inf") for s in STAGES}
            for _ in range(repeat):
                t0 = time.perf_counter()
                pipeline.diagnose(path, identify=False)
                best = min(best, time.perf_counter() - t0)
                for s, v in _stages(path).items():
                    stages[s] = min(stages[s], v)
            per[name] = {"recorded_s": recorded, "wall_s": best, "ratio": recorded / best,
                         "stages_s": stages}
        kernels = _kernel_shares(paths)
    tot = {s: sum(p["stages_s"][s] for p in per.values()) for s in STAGES}
    all_s = sum(tot.values())
    shares = {s: tot[s] / all_s for s in STAGES}
    ratios = [p["ratio"] for p in per.values()]
    worst = min(per, key=lambda n: per[n]["ratio"])
    recorded = sum(p["recorded_s"] for p in per.values())
    wall = sum(p["wall_s"] for p in per.values())
    rows = [
        {"benchmark": "pipeline", "metric": f"diagnose without identification, slowest 120 s "
                                            f"recording ({worst}): recorded s per wall s",
         "value": min(ratios), "target": f">= {TARGET:g}", "met": min(ratios) >= TARGET},
        {"benchmark": "pipeline", "metric": f"diagnose without identification, all {len(per)} "
                                            "recordings: recorded s per wall s",
         "value": recorded / wall, "target": f">= {TARGET:g}", "met": recorded / wall >= TARGET},
        {"benchmark": "pipeline",
         "metric": "diagnose without identification, mean wall time per 120 s recording [ms]",
         "value": 1e3 * wall / len(per), "target": None, "met": None},
    ]
    rows += [{"benchmark": "pipeline", "metric": f"share of stage '{s}' [%]",
              "value": 100.0 * shares[s], "target": None, "met": None} for s in STAGES]
    rows += [{"benchmark": "pipeline", "metric": f"share of the monitor in {k} [%]",
              "value": 100.0 * v, "target": None, "met": None} for k, v in kernels.items()]
    return {"summary": rows, "recordings": per, "stage_shares": shares,
            "monitor_kernel_shares": kernels, "duration_s": DURATION, "repeat": repeat}
