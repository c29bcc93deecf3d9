"""Confusion matrices of the monitor's symbols per diagnosis step (issue 6, item 6).

Simulated one-channel recordings (``T1``, sigma = 0.1 degC white noise at 50 Hz, 40 s,
nominal window 0-10 s, fault at 15 s) with a step of delta sigma or a ramp of rate
``rate`` degC/s from the fault time, at several SNRs, go through
``signal_to_symbol(recording)`` with the default ``MonitorConfig``.  Truth per step
(the step's time ``t``): magnitude ``+`` when ``t >= t_f`` else ``0``; slope ``0`` for a
step (flat after the jump) and ``+`` for a ramp after ``t_f``, ``0`` before; jump
``?`` True only for a step after ``t_f``.  Rows are truth, columns the symbols seen
(``None`` = slope detection not started).  Steps inside the detection delay count as
errors, so the post-fault accuracy also measures the delay in units of steps.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import transcend_lab as tl
from bench.common import row

NAME = "symbols"
SEED = 20260617
DT, SIGMA, LENGTH_S, T_FAULT, NOMINAL = 0.02, 0.1, 40.0, 15.0, (0.0, 10.0)
STEPS = (0.5, 1.0, 2.0, 4.0)          # jump in sigma
RAMPS = (0.01, 0.05, 0.2, 1.0)        # degC / s (slope threshold 0.05, slope std 0.14)
MAG = ("0", "+", "-")
SLOPE = ("0", "+", "-", "None")
JUMP = ("False", "True")


def _recording(kind: str, level: float, seed: int):
    import pandas as pd

    n = int(round(LENGTH_S / DT))
    t = np.arange(n) * DT
    rng = np.random.default_rng(seed)
    x = 80.0 + SIGMA * rng.standard_normal(n)
    after = t >= T_FAULT
    if kind == "step":
        x[after] += level * SIGMA
    else:
        x[after] += level * (t[after] - T_FAULT)
    df = pd.DataFrame({"time": t, "T1": x})
    return tl.Recording.from_frame(df, sample_time=DT, nominal_window=list(NOMINAL),
                                   fault={"name": f"{kind}+", "time": T_FAULT})


def _sym(v: object) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "None"
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    s = str(getattr(v, "value", v))
    return s


def _one(kind: str, level: float, seeds: list[int]) -> dict:
    cm: dict[str, dict] = {"magnitude": {}, "slope": {}, "jump": {}}
    delays: list[float] = []
    false_alarms = 0
    for s in seeds:
        rec = _recording(kind, level, s)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tr = tl.signal_to_symbol(rec)
        det = getattr(tr, "detected_at", None)
        if det is None or (isinstance(det, float) and math.isnan(det)):
            delays.append(math.inf)
        else:
            delays.append(float(det) - T_FAULT)
            false_alarms += float(det) < T_FAULT
        df = getattr(tr, "frame", tr)
        df = df[df["signal"] == "T1"]
        if df.empty:
            continue
        t = df["time"].to_numpy(dtype=float)
        post = t > T_FAULT          # the step's end time: the step holds fault data
        truth = {"magnitude": np.where(post, "+", "0"),
                 "slope": np.where(post & (kind == "ramp"), "+", "0")}
        for col in ("magnitude", "slope"):
            seen = [_sym(v) for v in df[col].tolist()]
            for tt, ss in zip(truth[col], seen, strict=True):
                cm[col][(tt, ss)] = cm[col].get((tt, ss), 0) + 1
        # '?' is reported once, at the detection step: one count per run
        jt = "True" if kind == "step" else "False"
        js = "True" if any(_sym(v) == "True" for v in df["jump"].tolist()) else "False"
        cm["jump"][(jt, js)] = cm["jump"].get((jt, js), 0) + 1
    return {"cm": {k: {f"{a}|{b}": n for (a, b), n in v.items()} for k, v in cm.items()},
            "delays_s": delays, "false_alarms": false_alarms, "runs": len(seeds)}


def _matrix(cm: dict, truth: tuple, seen: tuple) -> list[list[int]]:
    return [[int(cm.get(f"{a}|{b}", 0)) for b in seen] for a in truth]


def _acc(cm: dict, labels: tuple, truth: str) -> float:
    tot = sum(v for k, v in cm.items() if k.split("|")[0] == truth)
    ok = cm.get(f"{truth}|{truth}", 0)
    return ok / tot if tot else math.nan


def run(quick: bool, out_dir: Path) -> dict:
    reps = 4 if quick else 20
    jobs = [("step", d) for d in STEPS] + [("ramp", r) for r in RAMPS]
    seeds = {j: [SEED + 1000 * i + k for k in range(reps)] for i, j in enumerate(jobs)}
    with ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("fork")) as ex:
        futs = {j: ex.submit(_one, j[0], j[1], seeds[j]) for j in jobs}
        parts = {j: f.result() for j, f in futs.items()}
    res: dict = {"reps": reps, "sigma": SIGMA, "fault_time": T_FAULT, "scenarios": {}}
    rows: list[dict] = []
    for (kind, level), p in parts.items():
        lbl = f"step {level:g} sigma" if kind == "step" else f"ramp {level:g} degC/s"
        cm = p["cm"]
        mats = {"magnitude": _matrix(cm["magnitude"], ("0", "+"), MAG),
                "slope": _matrix(cm["slope"], ("0", "+"), SLOPE),
                "jump": _matrix(cm["jump"], JUMP, JUMP)}
        dl = np.asarray(p["delays_s"])
        post_mag = _acc(cm["magnitude"], MAG, "+")
        st = "+" if kind == "ramp" else "0"
        tot = sum(v for k, v in cm["slope"].items() if k.split("|")[0] == st)
        none = cm["slope"].get(f"{st}|None", 0)
        ok = cm["slope"].get(f"{st}|{st}", 0)
        slope_ok = ok / (tot - none) if tot - none else math.nan
        jt = "True" if kind == "step" else "False"
        p_q = cm["jump"].get("True|True" if kind == "step" else "False|True", 0) / p["runs"]
        res["scenarios"][lbl] = {
            "confusion": mats, "rows_truth": {"magnitude": ["0", "+"], "slope": ["0", "+"],
                                              "jump": list(JUMP)},
            "cols_seen": {"magnitude": list(MAG), "slope": list(SLOPE), "jump": list(JUMP)},
            "truth_jump": jt, "magnitude_accuracy_after_fault": post_mag,
            f"slope_accuracy_truth_{st}_decided": slope_ok,
            "slope_undecided_fraction": none / tot if tot else math.nan,
            "P(?)": p_q, "detection_delay_s_median": float(np.median(dl)),
            "missed_runs": int(np.isinf(dl).sum()), "false_alarm_runs": p["false_alarms"]}
        rows.append(row(NAME, f"{lbl}: median detection delay (s), {int(np.isinf(dl).sum())} "
                        f"missed, {p['false_alarms']} early", float(np.median(dl))))
        rows.append(row(NAME, f"{lbl}: magnitude '+' per step after fault", post_mag))
        rows.append(row(NAME, f"{lbl}: slope '{st}' per decided step (truth '{st}')", slope_ok))
        rows.append(row(NAME, f"{lbl}: slope undecided (None) per step", none / tot if tot
                        else None))
        rows.append(row(NAME, f"{lbl}: P('?') per run" + (" (truth '?')" if kind == "step"
                                                          else " (truth no '?')"), p_q))
    res["summary"] = rows
    _plot(res, out_dir)
    return res


def _plot(res: dict, out_dir: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sc = res["scenarios"]
    fig, axes = plt.subplots(3, len(sc), figsize=(2.1 * len(sc), 6.5))
    for c, (lbl, s) in enumerate(sc.items()):
        for r, kind in enumerate(("magnitude", "slope", "jump")):
            ax = axes[r, c]
            m = np.asarray(s["confusion"][kind], dtype=float)
            ax.imshow(m / np.maximum(m.sum(axis=1, keepdims=True), 1), vmin=0, vmax=1,
                      cmap="Blues")
            for (i, j), v in np.ndenumerate(m):
                ax.text(j, i, f"{int(v)}", ha="center", va="center", fontsize=7)
            ax.set_xticks(range(m.shape[1]), s["cols_seen"][kind], fontsize=7)
            ax.set_yticks(range(m.shape[0]), s["rows_truth"][kind], fontsize=7)
            if r == 0:
                ax.set_title(lbl, fontsize=8)
            if c == 0:
                ax.set_ylabel(f"{kind}\ntruth", fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "symbols_confusion.png", dpi=100)
    plt.close(fig)
