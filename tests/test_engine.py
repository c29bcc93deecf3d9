"""Transcend.diagnose on hand-written symbol traces."""

import json

import pandas as pd
import pytest
from test_signatures import two_tanks

import transcend_lab as tl
from transcend_lab.core.symbols import Fault
from transcend_lab.monitor import SymbolTrace
from transcend_lab.pipeline import PAPER, ROBUST
from transcend_lab.systems.cooling.model import FAULT_PARAMETERS, PAPER_FAULTS


def trace(rows):
    """rows: (step, signal, feature string like '?-', '--', '0')."""
    out = []
    for step, sig, f in rows:
        jump = f.startswith("?")
        f = f.lstrip("?")
        out.append({"step": step, "time": 10.0 + step, "signal": sig, "magnitude": f[0],
                    "slope": f[1] if len(f) > 1 else None, "jump": jump})
    return pd.DataFrame(out)


def large_leak(temps=("0", "0", "0")):
    """Fig. 5(b): '?-' on both pressures in step 0, slopes '-' from step 1, T flat."""
    rows = []
    for s, (p, t) in enumerate(zip(["?-", "--", "--"], temps, strict=True)):
        rows += [(s, "P1", p), (s, "P2", p), (s, "T1", "0" if s == 0 else "00"), (s, "T2", t)]
    return trace(rows)


def names(fs):
    return [str(f) for f in fs]


def test_large_leak_paper_faults():
    """Under the paper's assumptions (pipeline.PAPER).  Default fault set = the paper's
    fault components (no Crad, no Rleak_up candidate): jumps
    '-' at P1 and P2 leave faults acting on the solved hydraulic loop with a '-' sign at
    both: Rleak- , Irad_out+, Rhose_up- ; the slope '-' refutes Rhose_up- (its order-1
    pressure prediction is '+': the top tank refills); Rleak- and Irad_out+ predict '.' at
    order 1.  Passing PAPER_FAULTS explicitly or 'paper' is the same model."""
    for model in (PAPER.model(), PAPER.model(faults=PAPER_FAULTS),
                  PAPER.model(faults="paper")):
        res = PAPER.engine(model).diagnose(large_leak())
        assert names(res.candidates) == ["Irad_out+", "Rleak-"]
        assert res.detected_at == 10.0  # plain DataFrame: end of step 0
        assert names(res.history["candidates"].iloc[0]) == ["Irad_out+", "Rhose_up-", "Rleak-"]
        why = {str(r.fault): r for r in res.refuted}
        assert why["Rhose_up-"].step == 1 and "slope" in why["Rhose_up-"].reason


def test_large_leak_extended_model():
    """Under the paper's assumptions, every fault parameter (faults='all' or FAULT_PARAMETERS):
    Crad+ (p = V/C drops) and Rleak_up- (a leak at P1) make the same pressure symbols; they
    differ from Rleak- only at the temperatures (T2 '0-' against '0+'). Flat temperatures
    keep four candidates; the slow T2 rise of Fig. 5(a) leaves exactly {Rleak-,
    Irad_out+}."""
    for model in (PAPER.model(faults="all"), PAPER.model(faults=FAULT_PARAMETERS)):
        res = PAPER.engine(model).diagnose(large_leak())
        assert names(res.candidates) == ["Crad+", "Irad_out+", "Rleak-", "Rleak_up-"]
        res = PAPER.engine(model).diagnose(large_leak(temps=("0", "+", "++")))
        assert names(res.candidates) == ["Irad_out+", "Rleak-"]
    with pytest.raises(ValueError, match="faults"):
        tl.cooling_model(faults="some")


def test_detected_at_is_first_alarm_sample():
    """detected_at is the first alarm sample (SymbolTrace metadata, also trace.attrs),
    not the end of step 0 (11.0 here); a plain frame falls back to step 0."""
    tr = SymbolTrace(large_leak(), detected_at=10.02)
    res = tl.Transcend(tl.cooling_model()).diagnose(tr)
    assert res.detected_at == 10.02 and res.history["time"].iloc[0] == 10.0
    assert res.to_dict()["detected_at"] == 10.02
    plain = large_leak()
    plain.attrs["detected_at"] = 10.04
    assert tl.Transcend(tl.cooling_model()).diagnose(plain).detected_at == 10.04
    assert tl.Transcend(tl.cooling_model()).diagnose(large_leak()).detected_at == 10.0


def test_fault_outside_model_pump_inertia():
    """Ipump is a fast element of the default model (12.6 ms < one 20 ms sample): its
    parameter is not in the TCG, so no backward search from any measurement and sign can
    return it, and asking for its signature says why.  The testbed's 'pump_inertia'
    scenario (Ipump x3 at 10 s) therefore never yields Ipump+.  Its effect is a brief P2
    dip, a few samples: the robust monitor's clipped GLR at one false alarm per signal per
    year does not alarm on it; the paper's GLR at one per day does, and the first alarm
    sample is what detected_at reports.  With full
    causality (fast=()) Ipump+ is a fault of the model again."""
    model = tl.cooling_model()
    tx = tl.Transcend(model)
    assert not tx.covers("Ipump+") and not tx.covers(Fault.parse("Ipump-"))
    assert tx.covers("Rleak-") and "Ipump" not in tx.parameters
    assert model.fast_params() == {"Ipump": "Ipump"}
    for m in model.measurements:
        for d in "+-":
            assert all(f.param != "Ipump" for f in tl.generate_hypotheses(model, m, d))
    with pytest.raises(ValueError, match="declared fast"):
        tl.predict_signatures(model, "Ipump+")
    with pytest.raises(ValueError, match="fault"):
        tx.covers("Ipump")
    assert tl.Transcend(tl.cooling_model(fast=())).covers("Ipump+")
    from transcend_lab.pipeline import diagnose_recording

    rec = tl.testbed.simulate("pump_inertia", seed=0)
    assert diagnose_recording(rec, model=model, identify=False).result.detected_at is None
    run = diagnose_recording(rec, model=model, identify=False, assumptions="paper",
                             config=tl.MonitorConfig(false_alarm_interval=86400.0))
    assert all(f.param != "Ipump" for f in run.result.candidates)
    assert all(f.param != "Ipump" for f in run.result.generated)
    assert run.result.detected_at == run.trace.detected_at
    assert run.result.detected_at < run.result.history["time"].iloc[0]


def test_small_leak_keeps_true_fault():
    """No jump, pressures fall smoothly, temperatures flat: Rleak- survives in a larger set
    (without the jump information the result is less specific, as in the paper)."""
    rows = []
    for s in range(4):
        for p in ("P1", "P2"):
            rows.append((s, p, "-" if s == 0 else "--"))
        rows += [(s, "T1", "0"), (s, "T2", "0")]
    res = tl.Transcend(tl.cooling_model()).diagnose(trace(rows))
    assert Fault.parse("Rleak-") in res.candidates
    assert len(res.candidates) > 2
    strict = tl.Transcend(tl.cooling_model(), strict_jumps=True).diagnose(trace(rows))
    assert Fault.parse("Rleak-") not in strict.candidates  # its predicted jump is not seen


def test_two_tanks_progressive_and_later_deviation():
    """Two tanks (signatures derived in test_signatures), p2 seen high first.
    Backward from p2 '+': C2- (jump), R2+ (order 1), and through f12: C1- (p1 jumps up,
    f12 rises, p2 order 1 '+'), R1- (f12 jumps up, p2 order 1 '+').
    Step 1, p2 slope '+': C2- predicts p2 '+-' (after the jump the outflow rises and
    the inflow f12 falls) and is refuted.  Step 2, p1 deviates '++' (a later deviation):
    R1- predicts p1 '0-' (magnitude refutes); C1- predicts p1 '+-' (the tank drains
    back after its jump: the slope refutes); R2+ (p1 '00+-', progressively '+++-') remains.
    """
    t = two_tanks()
    tr = trace([(0, "p2", "+"), (0, "p1", "0"), (1, "p2", "++"), (1, "p1", "0"),
                (2, "p2", "++"), (2, "p1", "++")])
    res = tl.Transcend(t, order=3, development_time=0, suspend_settled=False).diagnose(tr)
    assert names(res.history["candidates"].iloc[0]) == ["C1-", "C2-", "R1-", "R2+"]
    assert names(res.history["candidates"].iloc[1]) == ["C1-", "R1-", "R2+"]
    assert names(res.candidates) == ["R2+"]
    why = {str(r.fault): (r.step, r.signal) for r in res.refuted}
    assert why == {"C2-": (1, "p2"), "C1-": (2, "p1"), "R1-": (2, "p1")}
    # a falling p1 slope with a rising magnitude is an inverse response: p1 is suspended
    # at that step, so nothing is refuted there
    tr2 = tr.copy()
    tr2.loc[5, "slope"] = "-"
    res2 = tl.Transcend(t, order=3, development_time=0, suspend_settled=False).diagnose(tr2)
    assert res2.suspended == {"p1": 2} and names(res2.candidates) == ["C1-", "R1-", "R2+"]


def test_empty_and_normal_trace():
    res = tl.Transcend(tl.cooling_model()).diagnose(trace([]).reindex(
        columns=["step", "time", "signal", "magnitude", "slope", "jump"]))
    assert res.detected_at is None and res.candidates == [] and len(res.history) == 0
    res = tl.Transcend(tl.cooling_model()).diagnose(trace([(0, "P1", "0"), (1, "P1", "00")]))
    assert res.detected_at is None and res.candidates == []


def test_suspension_column_and_derived():
    """A compensatory response (slope back to '0') suspends the signal: later symbols that
    would refute are ignored.  Derived when the column is absent; taken from it when given."""
    rows = [(0, "P2", "?-"), (1, "P2", "--"), (2, "P2", "-0"), (3, "P2", "+-")]
    tr = trace(rows)
    res = tl.Transcend(tl.cooling_model()).diagnose(tr)
    assert res.suspended == {"P2": 2}
    assert Fault.parse("Rleak-") in res.candidates
    assert list(res.history["step"]) == [0, 1, 2]
    tr2 = tr.assign(suspended=[False, True, True, True])
    res2 = tl.Transcend(tl.cooling_model()).diagnose(tr2)
    assert res2.suspended == {"P2": 1} and res2.final_step == 1


def test_table_and_to_dict():
    res = PAPER.engine(PAPER.model(faults=PAPER_FAULTS)).diagnose(large_leak())
    tab = res.table()
    assert list(tab.index) == ["observed", "Irad_out+", "Rleak-"]
    assert list(tab.columns) == ["P1", "P2", "T1", "T2"]
    assert tab.loc["observed", "P1"] == "--" and tab.loc["Rleak-", "P2"].startswith("-")
    assert list(res.table(0).index) == ["observed", "Irad_out+", "Rhose_up-", "Rleak-"]
    assert res.table(0).loc["observed", "P2"] == "?-"
    d = json.loads(json.dumps(res.to_dict()))
    assert d["candidates"] == ["Irad_out+", "Rleak-"] and d["detected_at"] == 10.0
    assert d["steps"][0]["features"]["P2"] == {"magnitude": "-", "slope": None, "jump": True}
    assert {r["fault"] for r in d["refuted"]} >= {"Rhose_up-"}
    with pytest.raises(ValueError, match="step"):
        res.table(99)


def test_bad_trace():
    tx = tl.Transcend(tl.cooling_model())
    with pytest.raises(ValueError, match="unknown measurement 'P9'"):
        tx.diagnose(trace([(0, "P9", "-")]))
    with pytest.raises(ValueError, match="magnitude"):
        tx.diagnose(trace([(0, "P1", "x")]))
    with pytest.raises(ValueError, match="missing column"):
        tx.diagnose(pd.DataFrame({"step": [0]}))
    with pytest.raises(TypeError):
        tx.diagnose([1, 2])
    with pytest.raises(ValueError, match="order"):
        tl.Transcend(tl.cooling_model(), order=0)


def test_robust_assumptions_keep_what_the_paper_refutes_for_reasons():
    """The pipeline's robust assumptions, on the paper's large-leak symbols:

    * a radiator clog (Rrad+) reaches P2 through the radiator outflow inertia, whose
      time constant (94 ms) is below the '?' test's resolution: its quick response
      explains the '?-' on both pressures;
    * Rhose_up- predicts the pressures to recover after the jump (slope '+'); the
      continued fall at step 1 is within the 2 s a developing fault needs, so it does
      not refute;
    * the true fault and the paper's spurious candidate are kept."""
    res = ROBUST.engine(ROBUST.model()).diagnose(large_leak())
    assert {"Irad_out+", "Rleak-"} <= set(names(res.candidates))
    assert {"Rrad+", "Rhose_up-"} <= set(names(res.candidates))
    strict = tl.Transcend(ROBUST.model()).diagnose(large_leak())
    assert "Rhose_up-" not in names(strict.candidates)
    assert "Rrad+" not in names(PAPER.engine(PAPER.model()).diagnose(large_leak()).candidates)
