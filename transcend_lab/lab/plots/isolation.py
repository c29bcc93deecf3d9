"""Figures of the paper's two experiments (Manders et al. 2000, Fig. 5 and Fig. 6).

* :func:`plot_transient` -- Fig. 5(a)/6: the four signals through the transient
  (median-filtered, length 5, over the raw samples) with the TRANSCEND
  diagnosis steps marked as time points, the first alarm and the ground-truth
  fault time;
* :func:`plot_symbol_table` -- Fig. 5(b): the symbols per step and signal
  (``'?'`` abrupt change, magnitude, slope; suspended signals shaded) and the
  candidate set after each step;
* :func:`plot_isolation_table` -- Fig. 5(c): the observed symbols at the last
  refinement step and the signatures of the remaining candidates.

Every function takes the outputs of the pipeline
(:func:`transcend_lab.pipeline.diagnose_recording`: recording, symbol trace,
diagnosis result) and returns a matplotlib ``Figure``; nothing is recomputed
here except the median filter of the display
(:func:`transcend_lab.signals.median.median_filter`).

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import transcend_lab as tl
>>> from transcend_lab.pipeline import diagnose_recording
>>> run = diagnose_recording(tl.testbed.simulate('large_leak', duration=20.0), identify=False)
>>> len(plot_transient(run).axes), len(plot_symbol_table(run.result, run.trace).axes)
(4, 1)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ...diagnosis.engine import DiagnosisResult
from ...monitor.trace import SymbolTrace

__all__ = ["plot_transient", "plot_symbol_table", "plot_isolation_table", "symbol_frame",
           "experiment_figures"]

_COLORS = {"T1": "tab:red", "T2": "tab:orange", "P1": "tab:blue", "P2": "tab:cyan"}
_UNITS = {"degC": "°C", "kPa": "kPa"}


def symbol_frame(result: DiagnosisResult, trace: SymbolTrace | pd.DataFrame | None = None,
                 steps: Sequence[int] | None = None) -> pd.DataFrame:
    """The Fig. 5(b) table: :meth:`~transcend_lab.DiagnosisResult.symbol_table`.

    Signals in the trace's order (the recording's columns), ``steps`` a subset
    of the refinement steps (default: all).

    Examples
    --------
    >>> import pandas as pd
    >>> import transcend_lab as tl
    >>> trace = pd.DataFrame({'step': [0, 1], 'time': [11.0, 12.0], 'signal': ['P2', 'P2'],
    ...     'magnitude': ['-', '-'], 'slope': [None, '-'], 'jump': [True, False]})
    >>> res = tl.Transcend(tl.cooling_model()).diagnose(trace)
    >>> symbol_frame(res, trace)['P2'].tolist()
    ['?-', '--']
    """
    signals = None if trace is None else (SymbolTrace.coerce(trace).signals or None)
    table = result.symbol_table(signals)
    if steps is not None:
        table = table[table["step"].isin([int(s) for s in steps])].reset_index(drop=True)
    return table


def plot_transient(run: Any, window: tuple[float, float] | None = None, median: int = 5,
                   title: str | None = None, show_raw: bool = True, columns: int = 1,
                   figsize: tuple[float, float] | None = None) -> Figure:
    """Fig. 5(a) / Fig. 6: the four measurements with the diagnosis steps marked.

    Parameters
    ----------
    run : PipelineRun
        From :func:`transcend_lab.pipeline.diagnose_recording`.
    window : (float, float), optional
        Time range [s]; default from 5 s before the first alarm to 5 s after
        the last refinement step (or the whole record without an alarm).
    median : int
        Length of the display median filter (the paper's 5; 1 = raw only).
    title : str, optional
        Figure title (default: the recording's description).
    show_raw : bool
        Draw the raw samples in light grey under the filtered signal.
    columns : int
        Panels per row: 1 (a column, each panel's legend beside it) or more (a grid,
        e.g. 2 for the four sensors in 2 x 2 as the dashboard shows them, with one
        legend for all panels under them).
    figsize : (float, float), optional
        Figure size [in] (default: 9.5 wide, 1.7 per row of panels).

    Returns
    -------
    Figure
        One panel per signal.  Dotted vertical lines: the end of each
        diagnosis step (numbered, as the paper's time points); solid red: the
        first alarm; dashed black: the fault time (ground truth, if known);
        a grey triangle marks the step at which the signal was suspended.

    Raises
    ------
    ValueError
        If ``columns`` is smaller than 1.
    """
    from ...signals.median import median_filter

    if columns < 1:
        raise ValueError(f"columns: expected >= 1, got {columns!r}")
    rec, trace, result = run.recording, run.trace, run.result
    frame = rec.frame
    t = frame["time"].to_numpy(dtype=float)
    signals = [s for s in (trace.signals or rec.signals) if s in frame]
    hist = result.history
    step_t = dict(zip(hist["step"].astype(int), hist["time"].astype(float), strict=True))
    det = trace.detected_at
    if window is None:
        if det is not None and step_t:
            window = (max(t[0], det - 5.0), min(t[-1], max(step_t.values()) + 5.0))
        else:
            window = (float(t[0]), float(t[-1]))
    sel = (t >= window[0]) & (t <= window[1])
    grid = columns > 1
    n_cols = min(columns, max(len(signals), 1))
    n_rows = -(-max(len(signals), 1) // n_cols)
    fig, axes = plt.subplots(n_rows, n_cols, sharex=True, squeeze=False,
                             figsize=figsize or (9.5, 1.7 * n_rows + 0.8),
                             layout="constrained" if grid else None)
    panels = list(axes.flat)
    for ax in panels[len(signals):]:
        ax.set_visible(False)
    units = rec.units
    fault = rec.fault
    for ax, s in zip(panels, signals, strict=False):
        y = frame[s].to_numpy(dtype=float)
        yf = median_filter(y, length=median) if median > 1 else y
        if show_raw and median > 1:
            ax.plot(t[sel], y[sel], color="0.8", lw=0.6, label="raw")
        ax.plot(t[sel], yf[sel], color=_COLORS.get(s, "k"), lw=1.2,
                label=f"{s} (median {median})" if median > 1 else s)
        lo, hi = float(np.min(yf[sel])), float(np.max(yf[sel]))
        pad = max(0.1 * (hi - lo), 0.3)
        ax.set_ylim(lo - pad, hi + pad)
        for ts in step_t.values():
            ax.axvline(ts, color="0.45", ls=":", lw=0.9)
        if det is not None:
            ax.axvline(det, color="tab:red", lw=1.0, label=f"first alarm {det:.2f} s")
        if fault and fault.get("time") is not None:
            ax.axvline(float(fault["time"]), color="k", ls="--", lw=0.8,
                       label=f"fault {fault.get('name', '')} at {float(fault['time']):g} s")
        if s in result.suspended and result.suspended[s] in step_t:
            ts = step_t[result.suspended[s]]
            ax.plot([ts], [hi + 0.5 * pad], marker="v", color="0.3", ms=6, ls="none",
                    label="suspended")
        ax.set_ylabel(f"{s} [{_UNITS.get(units.get(s, ''), units.get(s, ''))}]")
        if not grid:  # the legend beside the panel, never on the data
            ax.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=7, frameon=False,
                      borderaxespad=0.0)
        ax.grid(alpha=0.25)
    if grid:
        _grid_legend(fig, panels[:len(signals)], median)
    shown = {k: ts for k, ts in step_t.items() if window[0] <= ts <= window[1]}
    every = max(1, -(-len(shown) // 15))  # at most about 15 step numbers on top
    labelled = [k for k in shown if k % every == 0]
    if shown and max(shown) not in labelled:
        # the last step is numbered too; it takes the place of a multiple too close to it
        if labelled and max(shown) - labelled[-1] < max(2, every // 2 + 1):
            labelled.pop()
        labelled.append(max(shown))
    for top in panels[:n_cols]:
        for k in labelled:
            top.annotate(str(k), (shown[k], 1.0), xycoords=("data", "axes fraction"),
                         ha="center", va="bottom", fontsize=8, color="0.3")
    xlabel = "time [s]  (dotted: end of diagnosis step n, numbered on top)"
    if grid:
        xlabel = "time [s]  (dotted: end of step n, numbered on top)"
    for ax in axes[-1, :]:
        ax.set_xlabel(xlabel, fontsize=9 if grid else None)
    axes[-1, 0].set_xlim(*window)
    fig.suptitle(title if title is not None else str(rec.meta.get("description", "")),
                 fontsize=10)
    if not grid:
        fig.tight_layout()
    return fig


def _grid_legend(fig: Figure, panels: list[Any], median: int) -> None:
    """One legend under a grid of :func:`plot_transient` panels, each entry once: the
    filtered signals as one entry (each panel has its colour, its y label names the
    signal), the raw samples, the first alarm, the fault and the suspension marker."""
    from matplotlib.lines import Line2D

    entries: dict[str, Any] = {}
    for ax in panels:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label.endswith(f"(median {median})"):
                label, handle = f"median {median}", Line2D([], [], color="0.25", lw=1.2)
            elif "(median" not in label and label not in ("raw", "suspended") \
                    and not label.startswith(("first alarm", "fault")):
                continue  # an unfiltered signal's own line (median 1): named by its y label
            entries.setdefault(label, handle)
    fig.legend(list(entries.values()), list(entries), loc="outside lower center",
               ncols=len(entries), fontsize=8, frameon=False)


def _table_figure(cells: list[list[str]], columns: list[str], rows: list[str] | None,
                  title: str, shade: list[list[bool]] | None = None,
                  col_widths: list[float] | None = None) -> Figure:
    n = max(len(cells), 1)
    extra = 0.22 * title.count("\n")        # a title of two lines needs room of its own
    fig, ax = plt.subplots(figsize=(min(2.0 + 1.2 * len(columns), 12),
                                    0.8 + extra + 0.32 * (n + 1)))
    ax.axis("off")
    if not cells:   # nothing to show (no alarm): one empty row under the header
        cells, rows = [["(no alarm)"] + [""] * (len(columns) - 1)], None if rows is None else [""]
    tab = ax.table(cellText=cells, colLabels=columns,
                   rowLabels=rows, loc="center", cellLoc="center", colWidths=col_widths)
    tab.auto_set_font_size(False)
    tab.set_fontsize(8)
    tab.scale(1.0, 1.25)
    if shade:
        for i, r in enumerate(shade):
            for j, on in enumerate(r):
                if on:
                    tab[i + 1, j].set_facecolor("0.88")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def plot_symbol_table(result: Any, trace: pd.DataFrame, steps: Sequence[int] | None = None,
                      title: str = "symbols per diagnosis step (Fig. 5(b))") -> Figure:
    """Fig. 5(b): the signal-to-symbol output per TRANSCEND step, with the candidates.

    Cells: ``'?'`` (abrupt change) then magnitude then slope; grey cells are
    suspended signals.  The last column is the candidate set after the step.
    """
    sf = symbol_frame(result, trace, steps)
    signals = [c for c in sf.columns if c not in ("step", "time", "candidates")]
    cols = ["time [s]", *signals, "candidates"]
    cells, shade = [], []
    for _, r in sf.iterrows():
        cells.append([f"{r['time']:.2f}", *[r[s].rstrip("*") for s in signals],
                      r["candidates"] or "(none)"])
        shade.append([False, *[r[s].endswith("*") for s in signals], False])
    widths = [0.09] + [0.07] * len(signals) + [max(0.25, 0.012 * max(
        [len(c[-1]) for c in cells] or [10]))]
    return _table_figure(cells, cols, [f"step {int(s)}" for s in sf["step"]], title, shade,
                         widths)


def plot_isolation_table(result: Any, step: int | None = None,
                         title: str | None = None) -> Figure:
    """Fig. 5(c): observed symbols at ``step`` and the remaining candidates' signatures.

    ``step`` defaults to the last refinement step.  Signatures list the
    predicted symbols of orders 0..k (``'.'`` unknown).
    """
    table = result.table(step)
    # the same column order as Fig. 5(b) (plot_symbol_table): the trace's signal order
    order = [c for c in ("T1", "T2", "P1", "P2") if c in table.columns]
    table = table[order + [c for c in table.columns if c not in order]]
    s = result.final_step if step is None else step
    cells = [[str(v) for v in row] for row in table.to_numpy()]
    return _table_figure(cells, [str(c) for c in table.columns], [str(i) for i in table.index],
                         title or f"observations at step {s} and candidate signatures "
                         "(Fig. 5(c))")


def experiment_figures(run: Any, **transient: Any) -> dict[str, Figure]:
    """The three figures of one experiment: ``{'transient', 'symbols', 'isolation'}``."""
    return {"transient": plot_transient(run, **transient),
            "symbols": plot_symbol_table(run.result, run.trace),
            "isolation": plot_isolation_table(run.result)}
