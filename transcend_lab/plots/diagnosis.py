"""Figures of the diagnosis stage: the Fig. 5(c) table, the candidate history and
the signature matrix.

>>> import matplotlib
>>> matplotlib.use('Agg')
>>> import pandas as pd
>>> fig = plot_candidate_history(pd.DataFrame({'step': [0, 1], 'time': [1.0, 2.0],
...                                            'candidates': [['A+', 'B-'], ['A+']]}))
>>> len(fig.axes)
1
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.figure import Figure

__all__ = ["plot_table", "plot_candidate_history", "plot_signature_matrix"]


def plot_table(table: pd.DataFrame, title: str = "observed symbols and candidate signatures",
               ax=None) -> Figure:
    """Render a :meth:`DiagnosisResult.table` (the paper's Fig. 5(c)) as a figure."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(1.2 + 1.1 * len(table.columns),
                                        0.6 + 0.35 * (len(table) + 1)))
    else:
        fig = ax.figure
    ax.set_axis_off()
    cells = table.fillna("").astype(str).values.tolist()
    tab = ax.table(cellText=cells, rowLabels=list(table.index), colLabels=list(table.columns),
                   loc="center", cellLoc="center")
    tab.auto_set_font_size(False)
    tab.set_fontsize(9)
    for (r, _c), cell in tab.get_celld().items():
        if r == 1:
            cell.set_facecolor("#fdebd0")
    ax.set_title(title, fontsize=9)
    return fig


def plot_candidate_history(history: pd.DataFrame, ax=None) -> Figure:
    """Which hypotheses are alive at each step (dots) until refinement ends."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 3))
    else:
        fig = ax.figure
    faults = sorted({c for cs in history["candidates"] for c in cs})
    y = {f: i for i, f in enumerate(faults)}
    for _, row in history.iterrows():
        ax.scatter([row["step"]] * len(row["candidates"]), [y[c] for c in row["candidates"]],
                   color="k", s=25)
    ax.set_yticks(range(len(faults)))
    ax.set_yticklabels(faults, fontsize=8)
    ax.set_xticks(list(history["step"]))
    ax.set_xlabel("diagnosis step")
    ax.set_title(f"candidates per step ({len(faults)} generated)", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_signature_matrix(matrix: pd.DataFrame, groups=(), ax=None) -> Figure:
    """Fault x measurement signature strings; rows of one indistinguishable group share
    a background colour."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(1.5 + 1.0 * len(matrix.columns), 0.4 + 0.24 * len(matrix)))
    else:
        fig = ax.figure
    ax.set_axis_off()
    tab = ax.table(cellText=matrix.values.tolist(), rowLabels=list(matrix.index),
                   colLabels=list(matrix.columns), loc="center", cellLoc="center")
    tab.auto_set_font_size(False)
    tab.set_fontsize(8)
    colors = ["#d6eaf8", "#d5f5e3", "#fcf3cf", "#fadbd8", "#e8daef", "#f6ddcc", "#d1f2eb"]
    index = list(matrix.index)
    for i, grp in enumerate(groups):
        for f in grp:
            r = index.index(str(f)) + 1
            for c in range(-1, len(matrix.columns)):
                if (r, c) in tab.get_celld():
                    tab.get_celld()[(r, c)].set_facecolor(colors[i % len(colors)])
    ax.set_title("signatures (orders 0..k); shaded: indistinguishable groups", fontsize=9)
    return fig
