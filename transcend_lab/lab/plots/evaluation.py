"""Figures of an evaluation study (docs/evaluation.md section 5).

Every function takes the runs table of :func:`transcend_lab.lab.evaluation.evaluate`
(or the metrics computed from it) and returns a matplotlib ``Figure``:

* :func:`plot_kept_and_size` -- true-fault-kept rate and mean final set size per
  scenario (the two headline numbers of soundness and specificity);
* :func:`plot_times` -- distributions of detection and isolation time per scenario;
* :func:`plot_confusion` -- ``P(candidate j | fault i)`` as a heat map;
* :func:`plot_accuracy` -- detection and kept rate against fault size or noise level;
* :func:`plot_lost` -- the lost runs counted by scenario and refuting rule;
* :func:`plot_scaling` -- runs per second against Dask workers (the benchmark).

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from transcend_lab.lab.evaluation import evaluate
>>> res = evaluate(['nominal', 'large_leak'], sizes=(1.0,), noise=(1.0,),
...                seeds=1, draws=1, duration=45.0, workers=0)
>>> sorted(study_figures(res.runs, res.metrics))[:3]
['accuracy_vs_noise', 'accuracy_vs_size', 'confusion']
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ..evaluation.metrics import accuracy_by, detection_by_effect, lost_runs

__all__ = ["plot_kept_and_size", "plot_times", "plot_confusion", "plot_accuracy", "plot_lost",
           "plot_detectability",
           "plot_scaling", "study_figures"]


def _scenarios(per_scenario: Mapping[str, Mapping[str, Any]], faulty: bool = True) -> list[str]:
    return [s for s, m in per_scenario.items() if not faulty or m.get("faulty_runs", 0)]


def plot_kept_and_size(metrics: Mapping[str, Any], target: float = 0.97) -> Figure:
    """True fault kept (detected runs of modelled faults) and mean final set size per scenario.

    ``target`` draws the per-scenario soundness goal as a dashed line.  A scenario
    whose fault is outside the diagnosis model has no kept rate (grey "n/a").
    """
    per = metrics["per_scenario"]
    names = _scenarios(per)
    kept = [per[n]["true_fault_kept_rate"] for n in names]
    size = [per[n]["mean_candidates"] for n in names]
    y = np.arange(len(names))
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 0.38 * len(names) + 1.6), sharey=True)
    a.barh(y, [np.nan if k is None else k for k in kept], color="tab:green")
    for i, k in enumerate(kept):
        if k is None:
            a.text(0.02, i, "n/a (fault outside the model)", va="center", color="0.4",
                   fontsize=8)
        else:
            a.text(min(k, 1.0) - 0.01, i, f"{k:.2f}", va="center", ha="right", color="white",
                   fontsize=8)
    a.axvline(target, ls="--", color="k", lw=1)
    a.set_xlim(0, 1.0)
    a.set_yticks(y, names)
    a.invert_yaxis()
    a.set_xlabel("true fault kept (detected runs)")
    b.barh(y, [np.nan if s is None else s for s in size], color="tab:blue")
    b.axvline(3.0, ls="--", color="k", lw=1)
    b.set_xlabel("mean final candidate-set size")
    fig.suptitle(f"soundness and specificity per scenario ({metrics['runs']} runs)")
    fig.tight_layout()
    return fig


def plot_times(runs: pd.DataFrame) -> Figure:
    """Detection and isolation time [s after the fault starts] per scenario (box plots)."""
    tp = runs[(runs["status"] == "ok") & (runs["outcome"] == "TP")]
    names = list(dict.fromkeys(tp["scenario"]))
    fig, axes = plt.subplots(1, 2, figsize=(10, 0.38 * max(len(names), 1) + 1.6), sharey=True)
    for ax, col, label in zip(axes, ("detection_time_s", "isolation_time_s"),
                              ("detection time [s]", "isolation time [s]"), strict=True):
        data = [pd.to_numeric(tp.loc[tp["scenario"] == n, col], errors="coerce").dropna()
                for n in names]
        if names:
            ax.boxplot([d.to_numpy() if len(d) else np.array([np.nan]) for d in data],
                       orientation="horizontal", tick_labels=names, showfliers=True,
                       flierprops={"markersize": 2})
        ax.set_xlabel(label)
        ax.grid(axis="x", alpha=0.3)
    axes[0].invert_yaxis()
    fig.suptitle("detection (first alarm) and isolation (last change of the set)")
    fig.tight_layout()
    return fig


def plot_confusion(confusion: Mapping[str, Mapping[str, float]]) -> Figure:
    """``P(candidate j | fault i)`` heat map (rows: true fault, columns: candidates)."""
    rows = list(confusion)
    cols = sorted({c for r in confusion.values() for c in r}, key=lambda c: (c == "(none)", c))
    if not rows:  # every run failed: an empty figure that says so
        fig, ax = plt.subplots(figsize=(4, 2))
        ax.text(0.5, 0.5, "no successful run", ha="center", va="center")
        ax.set_axis_off()
        return fig
    mat = np.array([[confusion[r].get(c, 0.0) for c in cols] for r in rows])
    fig, ax = plt.subplots(figsize=(0.45 * len(cols) + 3, 0.4 * len(rows) + 2))
    im = ax.imshow(mat, vmin=0, vmax=1, cmap="viridis", aspect="auto")
    ax.set_xticks(range(len(cols)), cols, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(rows)), rows, fontsize=8)
    for i in range(len(rows)):
        for j in range(len(cols)):
            if mat[i, j] >= 0.005:
                ax.text(j, i, f"{mat[i, j]:.2f}"[1:] if mat[i, j] < 1 else "1",
                        ha="center", va="center", fontsize=6,
                        color="white" if mat[i, j] < 0.6 else "black")
    ax.set_xlabel("candidate j in the final set")
    ax.set_ylabel("true fault i")
    fig.colorbar(im, ax=ax, label="P(candidate j | fault i)")
    fig.tight_layout()
    return fig


def plot_accuracy(runs: pd.DataFrame, column: str = "size_factor") -> Figure:
    """Detection rate and true-fault-kept rate against ``column`` (size factor or noise)."""
    table = accuracy_by(runs, column)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    colors = plt.get_cmap("tab20").colors
    styles = ("-", "--", ":")
    markers = ("o", "s", "^", "D")
    for i, (name, g) in enumerate(table.groupby("scenario", sort=False)):
        g = g.sort_values(column)
        kw = {"color": colors[(2 * i) % 20 + (i // 10) % 2], "ls": styles[i % 3],
              "marker": markers[i % 4], "ms": 3, "label": name}
        a.plot(g[column], g["detection_rate"].astype(float), **kw)
        b.plot(g[column], g["kept_rate"].astype(float), **kw)
    label = "fault size (x documented size)" if column == "size_factor" else "noise scale"
    for ax, title in ((a, "detected (true positives)"), (b, "true fault kept | detected")):
        ax.set_xscale("log")
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(label)
        ax.set_title(title)
        ax.grid(alpha=0.3)
    b.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    fig.tight_layout()
    return fig


def plot_detectability(runs: pd.DataFrame) -> Figure:
    """Detection rate against ``effect_h``, the noise-free effect over the threshold.

    Every successful run of a fault the model contains, one point per run (jittered
    vertically: detected at 1, missed at 0) and the detection rate per bin of
    ``effect_h`` (:data:`~transcend_lab.lab.evaluation.metrics.EFFECT_H_BINS`).  Right of
    the dashed line the fault's effect alone reaches the monitor's threshold.
    """
    fig, ax = plt.subplots(figsize=(8, 3.8))
    if "effect_h" not in runs:
        ax.text(0.5, 0.5, "no effect_h column", ha="center", va="center")
        ax.set_axis_off()
        return fig
    ok = runs[(runs["status"] == "ok") & runs["fault"].notna()]
    ok = ok[ok["covered"].fillna(False).astype(bool) & ok["effect_h"].notna()]
    e = np.clip(ok["effect_h"].astype(float).to_numpy(), 1e-3, None)
    det = (ok["outcome"] == "TP").to_numpy()
    rng = np.random.default_rng(0)
    ax.scatter(e, det + rng.uniform(-0.04, 0.04, det.size), s=3, alpha=0.25, color="0.4",
               label="runs (detected 1, missed 0)")
    bins = detection_by_effect(ok)
    xs = [math.sqrt(max(b["low"], 1e-2) * min(b["high"], 1e3)) for b in bins if b["runs"]]
    ys = [b["detection_rate"] for b in bins if b["runs"]]
    ax.plot(xs, ys, "o-", color="C0", label="detection rate per bin")
    for x, b in zip(xs, [b for b in bins if b["runs"]], strict=True):
        ax.annotate(f"{b['missed']}/{b['runs']} missed", (x, b["detection_rate"]),
                    textcoords="offset points", xytext=(4, -12), fontsize=7)
    ax.axvline(1.0, color="k", ls="--", lw=1, label="effect reaches the threshold")
    ax.set_xscale("log")
    ax.set_ylim(-0.1, 1.1)
    ax.set_xlabel("effect_h: noise-free GLR statistic of the fault's effect / threshold h")
    ax.set_ylabel("detected")
    ax.set_title("detection against detectability (faults in the model)")
    ax.legend(fontsize=7, loc="center right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_lost(runs: pd.DataFrame) -> Figure:
    """Lost runs (a detected modelled fault refuted) by scenario and refuting rule@signal."""
    lost = lost_runs(runs)
    fig, ax = plt.subplots(figsize=(9, 3.5))
    if lost.empty:
        ax.text(0.5, 0.5, "no lost runs: every detected modelled fault was kept",
                ha="center", va="center")
        ax.set_axis_off()
        return fig
    key = lost["lost_rule"].astype(str) + "@" + lost["lost_signal"].astype(str)
    counts = pd.crosstab(lost["scenario"], key)
    counts.plot.barh(stacked=True, ax=ax, width=0.7)
    ax.invert_yaxis()
    ax.set_xlabel("lost runs")
    ax.set_ylabel("")
    ax.legend(title="rule@signal", fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    ax.set_title(f"{len(lost)} detected runs lost their true fault")
    fig.set_size_inches(9, 0.4 * len(counts) + 2.0)
    fig.tight_layout()
    return fig


def plot_scaling(workers: Sequence[int], runs_per_second: Sequence[float]) -> Figure:
    """Throughput against Dask workers, with the ideal linear scaling from one worker.

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> len(plot_scaling([1, 2], [10.0, 19.0]).axes)
    1
    """
    w = np.asarray(workers, float)
    r = np.asarray(runs_per_second, float)
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(w, r, "o-", label="measured")
    ax.plot(w, r[0] * w / w[0], "k--", lw=1, label="linear")
    for x, y in zip(w, r, strict=True):
        ax.annotate(f"{y:.1f}/s ({y / r[0]:.2f}x)", (x, y), textcoords="offset points",
                    xytext=(5, -12), fontsize=8)
    ax.set_xlabel("Dask workers (processes)")
    ax.set_ylabel("runs per second")
    ax.set_xticks(w)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def study_figures(runs: pd.DataFrame, metrics: Mapping[str, Any]) -> dict[str, Figure]:
    """Every figure of a study by file stem (what ``evaluate(out=...)`` writes)."""
    return {
        "kept_and_size": plot_kept_and_size(metrics),
        "times": plot_times(runs),
        "confusion": plot_confusion(metrics["confusion"]),
        "accuracy_vs_size": plot_accuracy(runs, "size_factor"),
        "accuracy_vs_noise": plot_accuracy(runs, "noise"),
        "detection_vs_effect": plot_detectability(runs),
        "lost_by_rule": plot_lost(runs),
    }
