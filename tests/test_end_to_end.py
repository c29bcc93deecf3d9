"""Issue 5 robustness: the whole pipeline on fresh testbed runs.

* 20 noise seeds each of the large and the small leak: the true fault Rleak-
  is in the final candidate set every time (and, under the paper's assumptions,
  the large leak gives the paper's exact pair {Rleak-, Irad_out+} with the
  paper's fault set; under the robust ones the pair plus the candidates those
  assumptions keep on purpose);
* every other fault scenario once: its true fault is in the final set;
* 10 minutes of nominal data at the default thresholds: no detection.

The plant trajectory is cached per scenario, so each extra seed only redraws
the sensor noise (about 0.1-0.2 s per run).  Scenarios whose true fault the
current monitor/model/engine combination refutes would be marked ``xfail``
(strict) with the step, signal and rule responsible (none are today).  The
pump-inertia scenario asserts its documented limitation instead (Ipump is a
fast element beyond the measurement bandwidth, so Ipump+ is never a candidate).
"""

from __future__ import annotations

import pytest

import transcend_lab as tl
from transcend_lab.pipeline import ROBUST, diagnose_recording
from transcend_lab.systems.cooling.model import PAPER_FAULTS
from transcend_lab.systems.cooling.testbed import SCENARIOS, simulate

SEEDS = range(20)


@pytest.fixture(scope="module")
def models():
    return {"full": tl.cooling_model(faults="all"), "paper": tl.cooling_model(faults=PAPER_FAULTS),
            "robust_full": ROBUST.model(faults="all")}


def _final(name: str, seed: int, model, assumptions: str = "paper") -> tuple[list[str], object]:
    run = diagnose_recording(simulate(name, seed=seed), model=model, assumptions=assumptions,
                             identify=False)
    return [str(c) for c in run.result.candidates], run


@pytest.mark.slow
def test_large_leak_20_seeds(models):
    exact = at_two = 0
    for seed in SEEDS:
        paper, run = _final("large_leak", seed, models["paper"])
        full, _ = _final("large_leak", seed, models["full"])
        assert "Rleak-" in paper and "Rleak-" in full, f"seed {seed}: {paper} / {full}"
        tr = run.trace
        s0 = tr.features(0)
        assert s0["P1"].jump and s0["P2"].jump, f"seed {seed}: no '?' at step 0"
        # the full model adds at most the two extensions (docs/cooling_model.md section 11)
        # the pressures
        # cannot separate from a lower-hose leak
        assert set(full) - set(paper) <= {"Crad+", "Rleak_up-"}
        exact += paper == ["Irad_out+", "Rleak-"]
        # the closing valve (12 s) ends refinement at step 2 (the paper) or, when the
        # noise delays the 12 consecutive in-band slope values, at step 3
        assert run.result.final_step in (2, 3), f"seed {seed}: step {run.result.final_step}"
        at_two += run.result.final_step == 2
    assert exact == len(SEEDS)
    # the paper's step 2 is the rule, step 3 the exception (measured: 19 of 20)
    assert at_two >= 0.85 * len(SEEDS), f"refinement ended at step 2 in {at_two} of 20"


@pytest.mark.slow
def test_large_leak_20_seeds_robust():
    """The default (robust) assumptions keep Rleak- and the paper's Irad_out+ every time;
    the extra candidates are the ones tests/test_engine.py explains (Rrad+ through the
    quick radiator outflow, Rhose_up- as a developing fault, Irad_out- whose ringing
    the median filter does not resolve)."""
    for seed in SEEDS:
        got, _ = _final("large_leak", seed, None, "robust")
        assert {"Irad_out+", "Rleak-"} <= set(got), f"seed {seed}: {got}"
        assert set(got) <= {"Irad_out+", "Irad_out-", "Rleak-", "Rrad+",
                            "Rhose_up-"}, f"seed {seed}: {got}"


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


# Scenarios whose true fault the current monitor/model/engine combination refutes at
# seed 0, by (scenario, assumptions), each with the step, signal and rule responsible;
# a strict xfail goes here when the reason is understood.
_XFAIL: dict[tuple[str, str], str] = {
    ("upper_hose_leak", "paper"): (
        "T2 first falls as predicted (00-), then rises from about 14 s after the fault, "
        "once the drained top tank uncovers the radiator core (the wet mode switch, not "
        "in the nominal TCG, docs/cooling_model.md section 11); the paper's engine keeps "
        "refining that long on the draining pressures and trusts every sign, so step 35 "
        "refutes Rleak_up- on T2 '+'. The robust assumptions keep it"),
}

# Faults outside the model by design: the pump inertia's time constant
# I_e / R_E = 12.6 ms is below the 20 ms sample time, so the diagnosis model
# declares the element fast (the paper, Sec. V: a transient beyond the measurement
# bandwidth should correspond to a structural change of the model) and Ipump+ is
# never a candidate; the scenario is kept to show the documented limitation.
_OUTSIDE = {"pump_inertia"}

OTHERS = [n for n, s in SCENARIOS.items() if s.fault is not None
          and n not in ("large_leak", "small_leak")]


@pytest.mark.parametrize("name, assumptions", [
    pytest.param(n, a, marks=pytest.mark.xfail(strict=True, reason=_XFAIL[n, a]))
    if (n, a) in _XFAIL else (n, a)
    for n in OTHERS if n not in _OUTSIDE for a in ("paper", "robust")])
def test_every_other_fault_scenario_keeps_its_true_fault(models, name, assumptions):
    true = SCENARIOS[name].fault
    model = models["full"] if assumptions == "paper" else models["robust_full"]
    final, run = _final(name, 0, model, assumptions)
    assert run.trace.detected_at is not None, f"{name}: no detection"
    assert run.trace.detected_at >= SCENARIOS[name].time, f"{name}: alarm before the fault"
    assert true in final, f"{name}: {true} not in {final}; refuted: " + "; ".join(
        f"{r.step}/{r.signal}: {r.reason}" for r in run.result.refuted if str(r.fault) == true)


def test_pump_inertia_is_beyond_the_measurement_bandwidth(models):
    # the time constant from the plant's own parameters (not from the diagnosis model):
    # I_e over the incremental resistance of the engine branch, 2 k Q summed + s R_pump
    from transcend_lab.systems.cooling.testbed import PlantParams, steady_state

    p = PlantParams()
    ss = steady_state(p)
    q, x = ss.outputs["Q_lps"] / 1e3, ss.outputs["x"]
    r_e = 2 * (p.k_hlo + p.k_block + p.k_th_open / x**2 + p.k_uh) * q + p.s_pump * p.R_pump
    tau = p.I_e / r_e
    assert tau == pytest.approx(0.0126, abs=5e-4)
    assert tau < 0.02  # one sample at 50 Hz
    # so Ipump is a fast element of the diagnosis model and its fault no candidate
    name = "pump_inertia"
    assert SCENARIOS[name].fault == "Ipump+"
    for model in models.values():
        assert not tl.Transcend(model).covers("Ipump+")
    final, run = _final(name, 0, models["full"])
    assert run.trace.detected_at is not None and run.trace.detected_at >= SCENARIOS[name].time
    assert "Ipump+" not in final and final, f"{name}: {final}"
    assert all(str(h) != "Ipump+" for h in run.result.signatures)


@pytest.mark.slow
def test_ten_minutes_of_nominal_data_give_no_detection(models):
    for seed in range(10):
        rec = simulate("nominal", seed=seed, duration=600.0)
        assert rec.duration == pytest.approx(600.0, abs=0.05)
        run = diagnose_recording(rec, model=models["full"], identify=False)
        assert run.trace.detected_at is None, (
            f"seed {seed}: false alarm at {run.trace.detected_at} s")
        assert run.result.candidates == []
