"""Held-out check: the diagnosis on recordings of an independent simulator.

The recordings come from :mod:`bench.independent_plant`, a second implementation of
the cooling-system physics of docs/cooling_model.md written without the package's
plant code (its own states, BDF integrator, steady state, noise model and seeded
+-10 % plants; faults at 15 s).  Each recording is written as CSV + JSON sidecar
(docs/formats.md sections 1-2) and diagnosed from the CSV path by
:func:`transcend_lab.pipeline.diagnose_recording` twice: with the default
assumptions (robust, identification on) and with ``assumptions="paper"``,
``identify=False`` (candidates only).

Recorded per recording: scenario, seed, sample rate, the alarm delay after the
onset, whether the true fault is among the final candidates, the top-ranked fault
and the true fault's rank and verdict in the identification, its size estimate
against the injected size and whether the 95 % interval covers it; and the alarm
and candidates under the paper's assumptions.  Also: the independent plant's
nominal operating point against docs/cooling_model.md section 6
(:func:`bench.independent_plant.validate_steady_state`) and the signs of its first
noise-free deviations against section 8.

Full run (40 recordings): the eight fault scenarios x seeds 0-2 at 50 Hz, the slow
(20 s) radiator clog x2, the large leak and the pump slip at 10 Hz, nominal x3 at
50 Hz (60 s) and x3 at 10 Hz (120 s); and the two faults outside the paper's fault
set (:data:`ALL_FAULTS`: the upper-hose leak ``Rleak_up-`` and the air-charge loss
``Crad+``) x seeds 0-2 at 50 Hz, diagnosed the same two ways but with
``model="cooling_all"`` (the cooling model with ``faults='all'``, the only one that
has them).  ``--quick``: five of the first set.

Rows: the true fault kept (among the runs with an alarm; target >= 0.95), ranked
first (>= 0.85), interval coverage (>= 0.80), false alarms on the nominal runs (0),
the large leak's Rleak- ranked first (all), the same for the paper's assumptions,
and the plant checks; these are over the recordings diagnosed with the default
model, so that the ``cooling_all`` recordings leave them as they were.  The
``cooling_all`` recordings have their own rows: alarmed, true fault kept, ranked
first and accepted, covered, and each scenario's size estimates per seed.  The
per-recording table is written as markdown into ``out_dir``, in a file named after the
benchmark (``NAME`` with the suffix ``.md``).
"""

from __future__ import annotations

import math
import statistics
import tempfile
import time
import warnings
from pathlib import Path

from bench import independent_plant as ip
from bench.common import row
from transcend_lab.pipeline import diagnose_recording

NAME = "crosscheck"

#: the first deviations of docs/cooling_model.md section 8 (sign per sensor)
DOCUMENTED_FIRST_SIGNS: dict[str, dict[str, str]] = {
    "large_leak": {"P2": "-", "P1": "-", "T2": "+", "T1": "+"},
    "small_leak": {"P2": "-", "P1": "-", "T2": "+", "T1": "+"},
    "radiator_clog": {"P2": "-", "P1": "+", "T2": "+", "T1": "+"},
    "radiator_clog_slow": {"P2": "-", "P1": "+", "T2": "+", "T1": "+"},
    "thermostat_stuck_closed": {"P2": "+", "P1": "-", "T2": "+", "T1": "-"},
    "thermostat_stuck_open": {"P2": "-", "P1": "+", "T2": "-", "T1": "-"},
    "pump_slip": {"P2": "+", "P1": "-", "T2": "+", "T1": "-"},
    "upper_hose_blocked": {"P1": "+", "P2": "+", "T2": "+", "T1": "+"},
    "fan_failure": {"P1": "+", "P2": "+", "T2": "+", "T1": "+"},
    "upper_hose_leak": {"P1": "-", "P2": "-", "T2": "-", "T1": "-"},
    "air_charge_loss": {"P1": "-", "P2": "-"},            # T1, T2: never leave the band
}

FAULTS = ["large_leak", "small_leak", "radiator_clog", "pump_slip", "fan_failure",
          "thermostat_stuck_closed", "thermostat_stuck_open", "upper_hose_blocked"]

#: scenarios whose fault is outside the paper's fault set (docs/cooling_model.md section 8):
#: diagnosed with the model that has it, ``cooling_all``
ALL_FAULTS = ["upper_hose_leak", "air_charge_loss"]


def model_for(scenario: str) -> str:
    """The diagnosis model a scenario is diagnosed with: ``'cooling_all'`` or ``'cooling'``."""
    return "cooling_all" if scenario in ALL_FAULTS else "cooling"


def recording_set(quick: bool) -> list[tuple[str, int, float, float | None]]:
    """``(scenario, seed, sample_time [s], duration [s] or None)`` of the run."""
    if quick:
        return [("large_leak", 0, 0.02, None), ("small_leak", 1, 0.02, None),
                ("upper_hose_blocked", 0, 0.02, None), ("pump_slip", 0, 0.1, None),
                ("nominal", 0, 0.02, None)]
    jobs = [(sc, seed, 0.02, None) for sc in FAULTS for seed in (0, 1, 2)]
    jobs += [("radiator_clog_slow", 0, 0.02, None), ("radiator_clog_slow", 1, 0.02, None),
             ("large_leak", 0, 0.1, None), ("pump_slip", 0, 0.1, None)]
    jobs += [("nominal", seed, 0.02, None) for seed in (0, 1, 2)]
    jobs += [("nominal", seed, 0.1, 120.0) for seed in (0, 1, 2)]
    jobs += [(sc, seed, 0.02, None) for sc in ALL_FAULTS for seed in (0, 1, 2)]
    return jobs


def _diagnose(path: Path, **kw) -> tuple[dict | None, list[str], str | None, float]:
    """``(run.to_json(), warnings, error, seconds)`` of one diagnosis."""
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = diagnose_recording(path, **kw).to_json()
            err = None
        except Exception as exc:  # a failure is a result of the check, not of the bench
            out, err = None, f"{type(exc).__name__}: {exc}"
    return out, [str(w.message)[:200] for w in caught], err, time.perf_counter() - t0


def evaluate(scenario: str, seed: int, sample_time: float, duration: float | None,
             folder: Path) -> dict:
    """Simulate, write, and diagnose one recording; the per-recording result row."""
    t0 = time.perf_counter()
    frame, meta = ip.simulate(scenario, seed, sample_time, duration=duration)
    t_sim = time.perf_counter() - t0
    rate = round(1.0 / sample_time)
    path = ip.write_recording(folder / f"{scenario}_s{seed}_{rate}Hz", frame, meta)
    fault = meta["fault"]
    truth = fault["name"] if fault else None
    onset = fault["time"] if fault else None
    model = model_for(scenario)
    rec: dict = {"scenario": scenario, "seed": seed, "rate_Hz": rate, "model": model,
                 "duration_s": float(frame["time"].iloc[-1]), "truth": truth,
                 "size_true": fault["size"] if fault else None,
                 "size_unit": fault["size_unit"] if fault else None,
                 "simulate_s": t_sim, "first_deviations": meta["first_deviations"]}
    for tag, kw in (("robust", {}), ("paper", {"assumptions": "paper", "identify": False})):
        if model != "cooling":
            kw = {**kw, "model": model}
        out, warns, err, secs = _diagnose(path, **kw)
        rec[f"{tag}_seconds"] = secs
        rec[f"{tag}_warnings"] = warns
        rec[f"{tag}_error"] = err
        det = None if out is None else out["detected_at"]
        cands = [] if out is None else list(out["candidates"] or [])
        rec[f"{tag}_alarm"] = det is not None
        rec[f"{tag}_delay_s"] = None if det is None else det - (onset if onset is not None
                                                                else 0.0)
        rec[f"{tag}_candidates"] = cands
        rec[f"{tag}_kept"] = None if truth is None or det is None else truth in cands
        if tag != "robust":
            continue
        ident = [] if out is None else list(out["identification"] or [])
        rec["top"] = ident[0]["fault"] if ident else None
        rec["top_rejected"] = bool(ident[0]["rejected"]) if ident else None
        rec["rank"] = rec["accepted"] = rec["size_estimate"] = rec["size_interval"] = None
        rec["covered"] = None
        for i, e in enumerate(ident):
            if e["fault"] == truth:
                lo, hi = e["size_interval"] or (None, None)
                rec.update(rank=i + 1, accepted=not e["rejected"],
                           size_estimate=e["size_estimate"], size_interval=[lo, hi],
                           covered=(lo is not None and hi is not None
                                    and lo <= fault["size"] <= hi))
                break
    return rec


def _sign_agreement(runs: list[dict], scenarios: set[str] | None = None
                    ) -> tuple[int, int, list[str]]:
    agree = total = 0
    off = []
    for r in runs:
        doc = DOCUMENTED_FIRST_SIGNS.get(r["scenario"])
        if scenarios is not None and r["scenario"] not in scenarios:
            continue
        if doc is None or not r["first_deviations"]:
            continue
        for sensor, sign in doc.items():
            got = r["first_deviations"][sensor][0]
            if got == "0":           # never left the band in this run: nothing to compare
                continue
            total += 1
            if got == sign:
                agree += 1
            else:
                off.append(f"{r['scenario']} s{r['seed']} {sensor} {got} (docs {sign})")
    return agree, total, off


def _frac(flags: list[bool]) -> float:
    return sum(flags) / len(flags) if flags else math.nan


def _num(v: float | None, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}g}"


def table(runs: list[dict]) -> list[str]:
    """The per-recording markdown table."""
    lines = ["| scenario | seed | Hz | alarm after onset [s] | true kept (n cand.) | top-ranked "
             "| true rank, verdict | size [95 % interval] vs injected | covered | paper: alarm "
             "[s], true kept (n cand.) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    def kept(r: dict, tag: str) -> str:
        k = r[f"{tag}_kept"]
        flag = "-" if k is None else ("yes" if k else "**no**")
        return f"{flag} ({len(r[f'{tag}_candidates'])})"

    for r in runs:
        delay = "none" if r["robust_delay_s"] is None else f"{r['robust_delay_s']:+.2f}"
        pdelay = "none" if r["paper_delay_s"] is None else f"{r['paper_delay_s']:+.2f}"
        top = "-" if r["top"] is None else r["top"] + (" (rej.)" if r["top_rejected"] else "")
        rank = "-" if r["rank"] is None else f"{r['rank']}, " + (
            "accepted" if r["accepted"] else "rejected")
        size = "-"
        if r["size_estimate"] is not None:
            lo, hi = r["size_interval"]
            size = f"{_num(r['size_estimate'])} [{_num(lo)}, {_num(hi)}] vs {r['size_true']:g}"
        cov = "-" if r["covered"] is None else ("yes" if r["covered"] else "**no**")
        err = " (error: " + r["robust_error"] + ")" if r["robust_error"] else ""
        name = r["scenario"] + ("" if r["model"] == "cooling" else f" (`{r['model']}`)")
        lines.append(f"| {name} | {r['seed']} | {r['rate_Hz']} | {delay}{err} | "
                     f"{kept(r, 'robust')} | {top} | {rank} | {size} | {cov} | {pdelay}, "
                     f"{kept(r, 'paper')} |")
    return lines


def _outcome_rows(b: str, fault_runs: list[dict], pre: str = "") -> list[dict]:
    """Alarm, kept, first, accepted and coverage rows of ``fault_runs`` (robust)."""
    det = [r for r in fault_runs if r["robust_alarm"]]
    kept = [r for r in det if r["robust_kept"]]
    covered = [r["covered"] for r in kept if r["covered"] is not None]
    kept_frac = _frac([bool(r["robust_kept"]) for r in det])
    top1 = _frac([r["top"] == r["truth"] for r in kept])
    cov = _frac(covered)
    return [
        row(b, f"{pre}fault runs with an alarm ({len(det)} of {len(fault_runs)})",
            _frac([r["robust_alarm"] for r in fault_runs])),
        row(b, f"{pre}true fault among final candidates ({len(kept)} of {len(det)} with an "
               "alarm)", kept_frac, ">= 0.95", None if not det else kept_frac >= 0.95),
        row(b, f"{pre}true fault ranked first ({sum(r['top'] == r['truth'] for r in kept)} of "
               f"{len(kept)} kept)", top1, ">= 0.85", None if not kept else top1 >= 0.85),
        row(b, f"{pre}true fault accepted ({sum(bool(r['accepted']) for r in kept)} of "
               f"{len(kept)} kept)", _frac([bool(r["accepted"]) for r in kept])),
        row(b, f"{pre}95 % interval covers the injected size ({sum(covered)} of "
               f"{len(covered)})", cov, ">= 0.80", None if not covered else cov >= 0.80),
    ]


def _extra_rows(b: str, extra: list[dict], agree: int, total: int) -> list[dict]:
    """The rows of the recordings diagnosed with ``cooling_all`` (none on a quick run)."""
    if not extra:
        return []
    pre = "cooling_all scenarios (" + ", ".join(sorted({r["scenario"] for r in extra})) + ")"
    rows = [
        *_outcome_rows(b, extra, pre + ": "),
        row(b, f"{pre}: first-deviation signs as in docs section 8, on the +-10 % plants "
               f"({agree} of {total})", agree / total if total else None),
    ]
    for sc in sorted({r["scenario"] for r in extra}):
        rs = [r for r in extra if r["scenario"] == sc]
        sizes = ", ".join(
            f"s{r['seed']} " + ("-" if r["size_estimate"] is None else
                                f"{r['size_estimate']:.3g} [{_num(r['size_interval'][0])}, "
                                f"{_num(r['size_interval'][1])}]") for r in rs)
        rows.append(row(b, f"{sc} (cooling_all): size estimate of {rs[0]['truth']} per seed "
                           f"[95 % interval], {rs[0]['size_unit']}, injected "
                           f"{rs[0]['size_true']:g}", sizes))
    return rows


def run(quick: bool, out_dir: Path) -> dict:
    b = NAME
    validation = ip.validate_steady_state()
    runs = []
    with tempfile.TemporaryDirectory(prefix="crosscheck_") as tmp:
        for scenario, seed, dt, duration in recording_set(quick):
            runs.append(evaluate(scenario, seed, dt, duration, Path(tmp)))
    # the default model's recordings; the cooling_all ones have their own rows below
    base = [r for r in runs if r["model"] == "cooling"]
    extra = [r for r in runs if r["model"] != "cooling"]
    fault_runs = [r for r in base if r["truth"] is not None]
    nominal_runs = [r for r in base if r["truth"] is None]
    detected = [r for r in fault_runs if r["robust_alarm"]]
    large = [r for r in fault_runs if r["scenario"] == "large_leak"]
    p_detected = [r for r in fault_runs if r["paper_alarm"]]
    agree, total, off = _sign_agreement(runs, {r["scenario"] for r in base})
    x_agree, x_total, x_off = _sign_agreement(runs, {r["scenario"] for r in extra})
    off += x_off
    delays = [r["robust_delay_s"] for r in detected]
    errors = [f"{r['scenario']} s{r['seed']} {r['rate_Hz']} Hz: {r[t + '_error']}"
              for r in runs for t in ("robust", "paper") if r[t + "_error"]]

    checks = validation["checks"]
    n_ok = sum(c["ok"] for c in checks.values())
    sn = validation["numbers"]
    false_alarms = sum(r["robust_alarm"] for r in nominal_runs)
    large_top = _frac([r["top"] == "Rleak-" and not r["top_rejected"] for r in large])
    p_kept = _frac([bool(r["paper_kept"]) for r in p_detected])
    p_false = sum(r["paper_alarm"] for r in nominal_runs)
    rows = [
        row(b, f"independent plant: operating point within tolerance of docs/cooling_model.md "
               f"section 6 ({n_ok} of {len(checks)} quantities)", n_ok / len(checks), "1",
            n_ok == len(checks)),
        row(b, "independent plant: nominal T2 [degC]", sn["T2"]),
        row(b, "independent plant: nominal P1 / P2 [kPa abs]",
            f"{sn['P1']:.2f} / {sn['P2']:.2f}"),
        row(b, "independent plant: nominal flow [L/s]", sn["Q_Lps"]),
        # informational: docs section 8 is the unperturbed plant of the package; on a
        # +-10 % plant a slow, nearly cancelling response may start the other way
        row(b, f"independent plant: first-deviation signs as in docs section 8, on the "
               f"+-10 % plants ({agree} of {total})", agree / total if total else None),
        *_outcome_rows(b, fault_runs),
        row(b, "median alarm delay after onset [s]",
            statistics.median(delays) if delays else None),
        row(b, f"false alarms on nominal runs ({len(nominal_runs)} runs)", false_alarms, "0",
            false_alarms == 0),
        row(b, f"large leak: Rleak- ranked first and accepted ({len(large)} runs)", large_top,
            "1", None if not large else large_top == 1.0),
        row(b, f"paper assumptions: true fault among candidates "
               f"({sum(bool(r['paper_kept']) for r in p_detected)} of {len(p_detected)} with "
               f"an alarm; {len(p_detected)} of {len(fault_runs)} fault runs alarmed)", p_kept),
        row(b, f"paper assumptions: false alarms on nominal runs ({len(nominal_runs)} runs)",
            p_false, "0", p_false == 0),
        *_extra_rows(b, extra, x_agree, x_total),
        row(b, "diagnosis errors", len(errors), "0", not errors),
    ]
    md = [f"# Cross-check on the independent simulator ({'quick' if quick else 'full'} run, "
          f"{len(runs)} recordings)", "",
          "Recordings of bench/independent_plant.py (faults at 15 s, plants +-10 %), diagnosed "
          "from their CSV files with the default (robust) assumptions and identification, and "
          "with `assumptions=\"paper\"`, `identify=False`; the scenarios marked `cooling_all` "
          "(faults outside the paper's set) both times with `model=\"cooling_all\"`.", "",
          *table(runs), "",
          "| metric | value | target | met |", "|---|---|---|---|"]
    for r in rows:
        v = r["value"]
        md.append(f"| {r['metric']} | {f'{v:.3g}' if isinstance(v, float) else v} | "
                  f"{r['target'] or ''} | {({True: 'yes', False: '**no**', None: ''})[r['met']]} |")
    if off:
        md += ["", "First noise-free deviations whose sign differs from docs/cooling_model.md "
               "section 8 (that table is for the unperturbed plant): " + "; ".join(off)]
    if errors:
        md += ["", "Errors: " + "; ".join(errors)]
    (out_dir / f"{NAME}.md").write_text("\n".join(md) + "\n")
    return {"validation": validation, "runs": runs, "sign_mismatches": off, "errors": errors,
            "summary": rows}
