"""Text and JSON renderings of a diagnosis: what ``transcend-lab diagnose`` prints.

:func:`format_text` is the per-step symbol table of the paper's Fig. 5(b)
(:meth:`~transcend_lab.diagnosis.engine.DiagnosisResult.symbol_table`) with the
candidate set after each step, the refutations and the final candidates;
:func:`to_json` the machine-readable form.  Both are specified in
docs/formats.md sections 4 and 5.
"""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from ..core.jsonutil import to_jsonable
from ..monitor.trace import SymbolTrace
from .engine import DiagnosisResult

__all__ = ["format_text", "to_json", "format_identification"]


def to_json(result: DiagnosisResult, trace: SymbolTrace | pd.DataFrame | None = None
            ) -> dict[str, Any]:
    """The ``--json`` output of ``transcend-lab diagnose`` (docs/formats.md section 5).

    ``{"detected_at": float|null, "steps": [{"step": int, "time": float,
    "features": {signal: {"magnitude": str, "slope": str|null, "jump": bool}},
    "candidates": [str, ...]}, ...], "candidates": [str, ...],
    "identification": [{...}, ...]}``: one entry per refinement step (step 0
    to the last one), the candidate set after that step, the final
    candidates, and the fault identification of the final candidates, best
    first (``[]`` when it was not run or nothing was detected;
    docs/formats.md section 5, non-finite numbers as ``null``).  ``detected_at``
    is the recording time (s) of the first alarm sample (the trace's, not the end of step 0).  It is
    :meth:`DiagnosisResult.to_dict` without ``refuted``; ``trace`` is accepted
    for symmetry with :func:`format_text` and not needed.

    Examples
    --------
    >>> import pandas as pd
    >>> import transcend_lab as tl
    >>> trace = pd.DataFrame({'step': [0, 1], 'time': [11.0, 12.0], 'signal': ['P2', 'P2'],
    ...     'magnitude': ['-', '-'], 'slope': [None, '-'], 'jump': [True, False]})
    >>> out = to_json(tl.Transcend(tl.cooling_model()).diagnose(trace), trace)
    >>> sorted(out)
    ['candidates', 'detected_at', 'identification', 'steps']
    >>> out['steps'][1]['features']
    {'P2': {'magnitude': '-', 'slope': '-', 'jump': False}}
    """
    out = result.to_dict()
    del out["refuted"]
    out["identification"] = to_jsonable(list(result.identification), warn_nonfinite=False)
    return out


# --- fault identification table (docs/formats.md section 4) -------------------------------


def _num(v: Any) -> str:
    """Three significant digits: 8.00, 0.0300, 874, 2.94e+06."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    a = abs(float(v))
    if a >= 1e4 or (0 < a < 1e-3):
        return f"{v:.3g}"
    if a >= 100:
        return f"{v:.0f}"
    return f"{v:#.3g}".rstrip(".")


def format_identification(identification: list[dict[str, Any]],
                          signals: list[str] | None = None) -> list[str]:
    """The ranked identification table of ``transcend-lab diagnose`` (text lines).

    One row per candidate, best first: rank, fault, the size estimate and its
    95 % interval in the size unit, the AIC difference to the best
    (``dAIC``), the residual RMS per sensor in noise sigmas and the verdict;
    then the candidates the best one cannot be told from (its
    ``indistinguishable_from``), per leak the equivalent sharp-orifice
    diameter, and the reason of each rejection (docs/formats.md section 4).

    Examples
    --------
    >>> rows = [{'fault': 'Rleak-', 'size_estimate': 8.02, 'size_interval': [7.1, 9.0],
    ...          'size_unit': 'leak diameter [mm]', 'delta_score': 0.0, 'diameter_mm': 8.02,
    ...          'rms_sigma': {'P2': 1.1}, 'rejected': False, 'reason': 'consistent',
    ...          'window': [9.0, 12.0]}]
    >>> for line in format_identification(rows, ['P2']):  # doctest: +NORMALIZE_WHITESPACE
    ...     print(line)
    identification (least squares over 9.00-12.00 s; residual RMS in noise sigmas):
    rank  fault       size   95 % interval    unit                dAIC     P2     result
       1  Rleak-      8.02   [7.10, 9.00]     leak diameter [mm]  0.00     1.1    accepted
    Rleak-: equivalent sharp orifice 8.02 mm (C_d = 0.62)
    """
    if not identification:
        return []
    win = next((e["window"] for e in identification if e.get("window")), None)
    over = f"least squares over {win[0]:.2f}-{win[1]:.2f} s; " if win else ""
    sig = list(signals) if signals else sorted({s for e in identification
                                                for s in e.get("rms_sigma", {})})
    lines = [f"identification ({over}residual RMS in noise sigmas):"]
    sizes = [_num(e.get("size_estimate")) for e in identification]
    ivals = []
    for e in identification:
        iv = e.get("size_interval") or [None, None]
        ivals.append(f"[{_num(iv[0])}, {_num(iv[1])}]" if iv[0] is not None else "-")
    # column widths: the usual ones, wider where a number needs it (0.00117 [0.00100, 1.00])
    unit_w = max([4] + [len(e.get("size_unit") or "-") for e in identification])
    fault_w = max([10] + [len(e["fault"]) for e in identification])
    size_w = max([6] + [len(v) for v in sizes])
    iv_w = max([16] + [len(v) for v in ivals])
    head = (f"rank  {'fault':<{fault_w}}  {'size':<{size_w}} {'95 % interval':<{iv_w}} "
            f"{'unit':<{unit_w}}  {'dAIC':<8} " + "".join(f"{s:<6} " for s in sig) + "result")
    lines.append(head)
    for i, e in enumerate(identification, 1):
        rms = e.get("rms_sigma", {})
        cells = "".join(f"{(f'{rms[s]:.1f}' if s in rms else '-'):<6} " for s in sig)
        verdict = "rejected" if e.get("rejected") else "accepted"
        lines.append(f"{i:>4}  {e['fault']:<{fault_w}}  {sizes[i - 1]:<{size_w}} "
                     f"{ivals[i - 1]:<{iv_w}} {(e.get('size_unit') or '-'):<{unit_w}}  "
                     f"{_num(e.get('delta_score')):<8} {cells}{verdict}")
    top = identification[0]
    if top.get("indistinguishable_from") and not top.get("rejected"):
        lines.append(f"{top['fault']} cannot be told from "
                     f"{', '.join(top['indistinguishable_from'])} on this recording "
                     f"(their best fits predict the same within noise)")
    for e in identification:
        if e.get("diameter_mm") is not None and not e.get("rejected"):
            closed = (f", closed again {_num(e['open_for'])} s after it opened"
                      if e.get("open_for") is not None else "")
            lines.append(f"{e['fault']}: equivalent sharp orifice {_num(e['diameter_mm'])} mm "
                         f"(C_d = 0.62){closed}")
    for e in identification:
        if e.get("rejected"):
            lines.append(f"rejected: {e['fault']}: {e.get('reason')}")
    return lines


def _fmt_time(t: float) -> str:
    return f"{t:.2f}" if math.isfinite(t) else "-"


def format_text(result: DiagnosisResult, trace: SymbolTrace | pd.DataFrame,
                source: str | None = None) -> str:
    """The text output of ``transcend-lab diagnose``: Fig. 5(b) plus the candidates.

    One line per refinement step (:meth:`DiagnosisResult.symbol_table`): the
    step number, its end time (s), each signal's symbols (``'?'`` abrupt
    change, then magnitude, then slope, as in the paper's Fig. 5(b); ``'*'``
    once the signal's transient monitoring is suspended) and the candidate set
    after the step; then the hypotheses refuted with the reason, the final
    candidates and, when identification ran, the ranked table of
    :func:`format_identification` (docs/formats.md section 4).

    Examples
    --------
    >>> import pandas as pd
    >>> import transcend_lab as tl
    >>> from transcend_lab.systems.cooling.model import PAPER_FAULTS
    >>> trace = pd.DataFrame({'step': [0, 0, 1, 1], 'time': [11.0, 11.0, 12.0, 12.0],
    ...     'signal': ['P1', 'P2'] * 2, 'magnitude': ['-'] * 4,
    ...     'slope': [None, None, '-', '-'], 'jump': [True, True, False, False]})
    >>> res = tl.Transcend(tl.cooling_model(faults=PAPER_FAULTS)).diagnose(trace)
    >>> print(format_text(res, trace))  # doctest: +NORMALIZE_WHITESPACE +ELLIPSIS
    first alarm at 11.00 s
    step  time [s]  P1   P2   candidates
       0     11.00  ?-   ?-   Irad_out+ Rhose_up- Rleak-
       1     12.00  --   --   Irad_out+ Rleak-
    symbols: '?' abrupt change, then magnitude and slope (+ high, - low, 0 normal); * suspended
    ...
    refuted: Rhose_up- at step 1 on P1: slope '-' contradicts predicted '+' (order 1)
    final candidates after step 1 (end of the record): Irad_out+, Rleak-
    """
    tr = SymbolTrace.coerce(trace)
    lines: list[str] = []
    if source:
        lines.append(f"recording: {source}")
    signals = list(tr.signals) or list(result.measurements)
    h = tr.threshold
    hs = f" (GLR threshold h = {h:.1f})" if isinstance(h, float) and math.isfinite(h) else ""
    if result.detected_at is None or result.history.empty:
        lines.append(f"no alarm on any of {', '.join(signals)}{hs}: no fault detected")
        return "\n".join(lines)
    first = tr.first_alarm_signals()
    on = f" on {', '.join(first)}" if first else ""
    lines.append(f"first alarm at {result.detected_at:.2f} s{on}{hs}")
    width = max([4] + [len(s) for s in signals])
    head = "step  time [s]  " + "".join(f"{s:<{width + 1}}" for s in signals) + "candidates"
    lines.append(head.rstrip())
    for _, row in result.symbol_table(signals).iterrows():
        cells = "".join(f"{row[m]:<{width + 1}}" for m in signals)
        lines.append(f"{int(row['step']):>4}  {_fmt_time(float(row['time'])):>8}  " + cells
                     + (row["candidates"] or "(none)"))
    lines.append("symbols: '?' abrupt change, then magnitude and slope "
                 "(+ high, - low, 0 normal); * suspended")
    for r in result.refuted:
        lines.append(f"refuted: {r.fault} at step {r.step} on {r.signal}: {r.reason}")
    steps = tr.steps()
    why = result.stop_reason(steps[-1] if steps else None)
    final = ", ".join(str(c) for c in result.candidates) or "(none)"
    lines.append(f"final candidates after step {result.final_step} ({why}): {final}")
    lines.extend(format_identification(list(result.identification), signals))
    return "\n".join(lines)
