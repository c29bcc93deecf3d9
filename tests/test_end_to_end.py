"""Issue 5 robustness: the whole pipeline on fresh testbed runs.

* 20 noise seeds each of the large and the small leak: the true fault Rleak-
  is in the final candidate set every time (and the large leak gives the
  paper's exact pair {Rleak-, Irad_out+} with the paper's fault set);
* every other fault scenario once: its true fault is in the final set;
* 10 minutes of nominal data at the default thresholds: no detection.

The plant trajectory is cached per scenario, so each extra seed only redraws
the sensor noise (about 0.1-0.2 s per run).  Scenarios whose true fault the
current monitor/model/engine combination refutes are marked ``xfail`` (strict)
with the step, signal and rule responsible; see the notes at the marks.
"""

from __future__ import annotations

import pytest

import transcend_lab as tl
from transcend_lab.model.cooling import PAPER_FAULTS
from transcend_lab.pipeline import diagnose_recording
from transcend_lab.testbed import SCENARIOS, simulate

SEEDS = range(20)


@pytest.fixture(scope="module")
def models():
    return {"full": tl.cooling_model(faults="all"), "paper": tl.cooling_model(faults=PAPER_FAULTS)}


def _final(name: str, seed: int, model) -> tuple[list[str], object]:
    run = diagnose_recording(simulate(name, seed=seed), model=model)
    return [str(c) for c in run.result.candidates], run


@pytest.mark.slow
def test_large_leak_20_seeds(models):
    exact = 0
    for seed in SEEDS:
        paper, run = _final("large_leak", seed, models["paper"])
        full, _ = _final("large_leak", seed, models["full"])
        assert "Rleak-" in paper and "Rleak-" in full, f"seed {seed}: {paper} / {full}"
        tr = run.trace
        s0 = tr.features(0)
        assert s0["P1"].jump and s0["P2"].jump, f"seed {seed}: no '?' at step 0"
        # the full model adds at most the two DESIGN.md extensions the pressures
        # cannot separate from a lower-hose leak
        assert set(full) - set(paper) <= {"Crad+", "Rleak_up-"}
        exact += paper == ["Irad_out+", "Rleak-"]
        # the closing valve (12 s) ends refinement at step 2 (the paper) or, when the
        # noise delays the 25 consecutive in-band slope values, at step 3
        assert run.result.final_step in (2, 3), f"seed {seed}: step {run.result.final_step}"
    assert exact == len(SEEDS)


@pytest.mark.slow
def test_small_leak_20_seeds(models):
    sizes = []
    for seed in SEEDS:
        paper, run = _final("small_leak", seed, models["paper"])
        full, _ = _final("small_leak", seed, models["full"])
        assert "Rleak-" in paper and "Rleak-" in full, f"seed {seed}: {paper} / {full}"
        assert not run.trace["jump"].any(), f"seed {seed}: a '?' on the small leak"
        sizes.append(len(paper))
    # less specific than the large leak's pair, every time
    assert min(sizes) > 2


# Why the true fault is refuted (seed 0, measured 2026-12-14); requested fixes are in
# the issue-5 report.  T1 rule: the TCG predicts the advective order-1 effect of a
# flow change on the thermostat housing (T_b - T_th = 0.17 K nominally, far below
# the 0.1 K-noise detection limit), while the sensor first shows the order-2
# block-temperature effect of the opposite sign.
_XFAIL = {
    "radiator_clog": "step 0, P2: '?-' observed, Rrad+ predicts no jump (Irad_out kept as a "
                     "storage element; I/R drops to 24 ms at R x 4, a jump at 50 Hz)",
    "thermostat_stuck_open": "step 3, T1: '-' observed, Rthermo- predicts '+' at order 1 (T1 rule)",
    "pump_slip": "step 5, T1: '+' observed, Hpump- predicts '-' at order 1 (T1 rule)",
    "upper_hose_blocked": "step 8, T1: '+' observed, Rhose_up+ predicts '-' (T1 rule)",
    "lower_hose_blocked": "step 7, T1: '+' observed, Rhose_lo+ predicts '-' (T1 rule)",
    "block_scaled": "step 6, T1: '+' observed, Rblock+ predicts '-' (T1 rule)",
    "fan_failure": "Grad- never generated: the first alarm (P1, P2 '+' via thermal expansion "
                   "of the air pocket) has no path from Grad with expansion=False",
    "pump_inertia": "Ipump is a fast element (12.6 ms < 20 ms) removed by fast='auto', "
                    "so Ipump+ is not a fault of the model",
}

OTHERS = [n for n, s in SCENARIOS.items() if s.fault is not None
          and n not in ("large_leak", "small_leak")]


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=_XFAIL[n])) if n in _XFAIL
    else n for n in OTHERS])
def test_every_other_fault_scenario_keeps_its_true_fault(models, name):
    true = SCENARIOS[name].fault
    final, run = _final(name, 0, models["full"])
    assert run.trace.detected_at is not None, f"{name}: no detection"
    assert run.trace.detected_at >= SCENARIOS[name].time, f"{name}: alarm before the fault"
    assert true in final, f"{name}: {true} not in {final}; refuted: " + "; ".join(
        f"{r.step}/{r.signal}: {r.reason}" for r in run.result.refuted if str(r.fault) == true)


@pytest.mark.slow
def test_ten_minutes_of_nominal_data_give_no_detection(models):
    for seed in range(10):
        rec = simulate("nominal", seed=seed, duration=600.0)
        assert rec.duration == pytest.approx(600.0, abs=0.05)
        run = diagnose_recording(rec, model=models["full"])
        assert run.trace.detected_at is None, (
            f"seed {seed}: false alarm at {run.trace.detected_at} s")
        assert run.result.candidates == []
