"""Fault identification after isolation (docs/identification.md).

Generic least squares, intervals, scores and rejection
(transcend_lab.diagnosis.identification) and the cooling system's part
(transcend_lab.systems.cooling.identification): noise-free recovery, interval
coverage over a seeded Monte Carlo, rejection, bad input, outputs.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import transcend_lab as tl
from transcend_lab.diagnosis import identification as gid
from transcend_lab.lab.cli import run_diagnose
from transcend_lab.pipeline import diagnose_recording
from transcend_lab.systems.cooling import identification as ci
from transcend_lab.systems.cooling.constants import (
    FAULT_PARAMETERS,
    SENSORS,
    FaultParameter,
    PlantParams,
    leak_area,
)
from transcend_lab.systems.cooling.testbed.plant import FaultEvent, simulate_plant, steady_state
from transcend_lab.systems.cooling.testbed.sensors import first_order_lag

SIGMA = {"T1": 0.1, "T2": 0.1, "P1": 0.3, "P2": 0.3}   # the testbed's sensor noise


def _run(scenario: str, seed: int = 0, **overrides):
    return diagnose_recording(tl.testbed.simulate(scenario, seed=seed, **overrides),
                              identify=False)


@pytest.fixture(scope="module")
def large():
    run = _run("large_leak", duration=20.0)
    return run, ci.identify(run.recording, run.result, trace=run.trace)


# --------------------------------------------------------------------------- generic part


def test_noise_sigma_ignores_spikes_quantisation_and_drift():
    rng = np.random.default_rng(1)
    y = 178.0 + 0.3 * rng.standard_normal(2000) + np.linspace(0.0, 1.0, 2000)
    y = np.round(y / 0.0842) * 0.0842          # the 12-bit pressure quantiser
    y[rng.choice(2000, 8, replace=False)] += 20.0
    assert gid.noise_sigma(y) == pytest.approx(0.3, rel=0.05)
    with pytest.raises(ValueError, match="constant"):
        gid.noise_sigma(np.full(50, 3.0), name="P1")
    with pytest.raises(ValueError, match="at least 20"):
        gid.noise_sigma(np.zeros(5))


def test_wald_and_profile_intervals_agree_for_a_linear_model():
    t = np.linspace(0.0, 1.0, 40)
    y = 1.5 * t + np.random.default_rng(2).normal(0.0, 0.1, t.size)
    par = [gid.Parameter("a", -5.0, 5.0, 0.0, 1.0)]
    f = lambda x: (y - x[0] * t) / 0.1  # noqa: E731
    fit = gid.fit_least_squares(f, par)
    values = np.linspace(fit.x[0] - 0.2, fit.x[0] + 0.2, 81)
    prof = gid.profile(f, par, fit, 0, values)
    lo, hi = gid.profile_interval(values, prof, fit.chi2)
    wlo, whi = gid.wald_interval(fit, 0)
    assert lo == pytest.approx(wlo, abs=2e-3) and hi == pytest.approx(whi, abs=2e-3)


def test_model_error_moves_the_estimate_and_leaves_the_rest():
    t = np.linspace(0.0, 1.0, 50)
    par = [gid.Parameter("a", -9.0, 9.0, 1.0, 1.0)]
    fit = gid.fit_least_squares(lambda x: (2.0 * t - x[0] * t) / 0.1, par)
    bump = np.sin(12.0 * t)
    bump -= (bump @ t) / (t @ t) * t              # orthogonal to the Jacobian's span
    me = gid.model_error_covariance(fit, [(0.3 * t + bump) / 0.1, (-0.3 * t - bump) / 0.1],
                                    [slice(0, 50)])
    assert math.sqrt(me.covariance[0, 0]) == pytest.approx(0.3, rel=1e-6)
    assert me.rms[0] > 1.0 and me.draws == 2


def test_rank_puts_accepted_first_and_rejection_names_the_worst_sensor():
    ranked = gid.rank([{"fault": "A", "score": 1.0, "rejected": True},
                       {"fault": "B", "score": 50.0, "rejected": False},
                       {"fault": "C", "score": None, "rejected": False},
                       {"fault": "D", "score": 20.0, "rejected": False}])
    assert [e["fault"] for e in ranked] == ["D", "B", "C", "A"]
    why = gid.rejection_reason({"P1": 2.0, "P2": 30.0}, {"P1": 1.0, "P2": 1.0})
    assert why is not None and "on P2" in why
    assert gid.rejection_reason({"P1": 2.0}, {"P1": 1.0}) is None


def test_budget_ends_a_fit_at_its_last_jacobian():
    calls = [0]

    def f(x):
        calls[0] += 1
        if calls[0] > 6:
            raise gid.BudgetExceeded
        return np.array([x[0] - 3.0, 0.1 * (x[0] - 3.0) ** 2])

    fit = gid.fit_least_squares(f, [gid.Parameter("a", -10.0, 10.0, 0.0, 1.0)])
    assert not fit.success and "budget" in fit.message and abs(fit.x[0] - 3.0) < 3.0


# --------------------------------------------------------------------------- the plant path


@pytest.mark.parametrize("field,value,ramp", [
    ("a_leak", leak_area(8.0), 0.0),            # a leak as a step
    ("k_uh", 20e9, 1.0),                         # P1 sees the ramping upper hose
    ("x_stuck", 0.03, 1.0),                      # a jammed thermostat from its opening
    ("I_ro", 3e6, 0.0),                          # momentum conserved
    ("s_fan", 0.0, 3.0),
    ("a_leak_up", leak_area(3.0), 0.0),          # the upper-hose hole's loop with P1
    ("c_air", 1.25, 2.0),                        # P1, P2 see the ramping air charge
])
def test_fast_plant_response_equals_the_testbed_simulator(field, value, ramp):
    p = PlantParams()
    ss = steady_state(p)
    t, fast = ci.plant_response(p, ss.state, field, value, ramp, 4.0, 0.02, ss.outputs["x"])
    df = simulate_plant(p, (FaultEvent(field, value, 0.0, ramp),), 4.0, 0.02,
                        y0=ss.state.copy())
    for spec in SENSORS:
        ref = first_order_lag(df[spec.name].to_numpy(), 0.02, spec.tau)
        tol = 0.05 if spec.unit == "kPa" else 2e-3      # kPa, K: far below the noise
        assert np.max(np.abs(fast[spec.name] - ref)) < tol, spec.name


@pytest.mark.parametrize("ramp,close", [(0.1, 2.0), (0.0, 1.3), (0.5, 0.2)])
def test_a_leak_that_closes_again_equals_the_testbed_simulator(ramp, close):
    # the valve opened and closed again as the large-leak experiment does; a closing
    # asked before the opening ended starts at its end
    p = PlantParams()
    ss = steady_state(p)
    a = leak_area(8.0)
    t, fast = ci.plant_response(p, ss.state, "a_leak", a, ramp, 4.0, 0.02, close=close)
    c = max(close, ramp)
    df = simulate_plant(p, (FaultEvent("a_leak", a, 0.0, ramp), FaultEvent("a_leak", 0.0, c, ramp)),
                        4.0, 0.02, y0=ss.state.copy())
    for spec in SENSORS:
        ref = first_order_lag(df[spec.name].to_numpy(), 0.02, spec.tau)
        tol = 0.05 if spec.unit == "kPa" else 2e-3
        assert np.max(np.abs(fast[spec.name] - ref)) < tol, spec.name
    _, kept = ci.plant_response(p, ss.state, "a_leak", a, ramp, 4.0, 0.02)
    assert fast["P2"][-1] - kept["P2"][-1] > 10.0       # closed: kPa no longer lost


# --------------------------------------------------------------------------- recovery


@pytest.mark.parametrize("scenario", ["large_leak", "radiator_clog", "pump_slip",
                                      "upper_hose_leak", "air_charge_loss"])
def test_noise_free_data_give_the_injected_size_to_one_percent(scenario):
    sc = tl.testbed.SCENARIOS[scenario]
    # the symbols of a noisy run, with every fault of the plant in the model
    run = diagnose_recording(tl.testbed.simulate(scenario, seed=0, duration=40.0),
                             model="cooling_all", identify=False)
    clean = tl.testbed.simulate(scenario, seed=0, duration=40.0, noise_scale=0.0)
    ident = ci.identify(clean, run.result, trace=run.trace, sigma=SIGMA, draws=0)
    top = ident[0]
    assert top["fault"] == sc.fault and not top["rejected"]
    assert top["size_unit"] == sc.size_unit
    assert top["size_estimate"] == pytest.approx(sc.size, rel=0.01)
    lo, hi = top["size_interval"]
    assert lo <= sc.size <= hi


@pytest.mark.slow
def test_intervals_cover_the_truth_at_the_nominal_rate(monkeypatch):
    """Ten noise seeds of the large leak on the model's own plant: the 95 % intervals
    (noise and the nominal levels' uncertainty) cover 8 mm in most runs, and their width
    matches the spread of the estimates (within a factor of two).  The model and the
    sensors exact: no parameter tolerance, no thermocouple offsets."""
    from transcend_lab.systems.cooling.identification import calibration

    monkeypatch.setattr(calibration, "THERMOCOUPLE_OFFSET", 0.0)
    est, covered, sd = [], [], []
    for seed in range(10):
        run = _run("large_leak", seed=seed, duration=14.0)
        e = ci.identify(run.recording, run.result, trace=run.trace, model_uncertainty=0.0,
                        seed=seed)[0]
        lo, hi = e["size_interval"]
        est.append(e["size_estimate"])
        covered.append(lo <= 8.0 <= hi)
        sd.append((hi - lo) / (2 * 1.96))
    assert sum(covered) >= 8                             # P(<= 7 of 10 | 95 %) < 0.2 %
    spread = float(np.std(est, ddof=1))
    assert 0.5 < spread / float(np.mean(sd)) < 2.0
    assert abs(float(np.mean(est)) - 8.0) < 3 * spread


# --------------------------------------------------------------------------- the large leak


def test_large_leak_keeps_rleak_and_rejects_irad_out(large):
    _, ident = large
    # the robust assumptions keep Rrad+, Rhose_up- and Irad_out- (an inertance's
    # direction is unresolved) next to the paper's pair: every candidate but the leak
    # is rejected by the fit
    faults = [e["fault"] for e in ident]
    assert faults[0] == "Rleak-" and set(faults) == {"Rleak-", "Irad_out+", "Irad_out-",
                                                     "Rrad+", "Rhose_up-"}
    leak, irad = ident[0], next(e for e in ident if e["fault"] == "Irad_out+")
    assert not leak["rejected"] and all(e["rejected"] for e in ident[1:])
    assert "P1" in irad["reason"] or "P2" in irad["reason"] or "times" in irad["reason"]
    assert leak["diameter_mm"] == pytest.approx(8.0, rel=0.05)
    assert leak["unit"] == "Pa/(m^3/s)^2"
    # the equivalent orifice: dp = rho / (2 (C_d A)^2) q^2 with C_d = 0.62, rho = 1040
    a = math.sqrt(1040.0 / (2.0 * leak["estimate"]))
    assert ci.orifice_diameter_mm(a) == pytest.approx(leak["diameter_mm"], rel=1e-9)
    assert leak["score"] < irad["score"] and leak["delta_score"] == 0.0
    assert irad["rms_sigma"]["P2"] > 10.0 > leak["rms_sigma"]["P2"]


def test_entries_carry_the_documented_keys_and_round_trip_through_json(large):
    _, ident = large
    keys = {"fault", "parameter", "estimate", "unit", "interval", "rms_sigma", "score",
            "rejected", "reason", "size_estimate", "size_interval", "size_unit"}
    for e in ident:
        assert keys <= set(e)
        assert set(e["rms_sigma"]) == {"T1", "T2", "P1", "P2"}
    assert "diameter_mm" in ident[0]
    out = tl.pipeline.to_json(replace(large[0].result, identification=ident), large[0].trace)
    assert json.loads(json.dumps(out, allow_nan=False)) == out


def test_a_candidate_that_cannot_explain_the_data_is_rejected(large):
    run, _ = large
    forced = replace(run.result, candidates=[tl.Fault.parse("Rrad+"),
                                             tl.Fault.parse("Rleak-")])
    ident = ci.identify(run.recording, forced, trace=run.trace, draws=2)
    by = {e["fault"]: e for e in ident}
    assert by["Rrad+"]["rejected"] and not by["Rleak-"]["rejected"]
    assert [e["fault"] for e in ident][0] == "Rleak-"


def test_faults_the_plant_cannot_take_are_listed_last_and_rejected(large, monkeypatch):
    run, _ = large
    # a parameter of the diagnosis model without a plant field (a system extended in its
    # model first), and a direction the plant cannot take
    monkeypatch.setitem(FAULT_PARAMETERS, "Crad", FaultParameter(None, None, "not simulated"))
    forced = replace(run.result, candidates=[tl.Fault.parse("Crad+"), tl.Fault.parse("Rleak+"),
                                             tl.Fault.parse("Rleak-")])
    ident = ci.identify(run.recording, forced, trace=run.trace, draws=0)
    assert [e["fault"] for e in ident][0] == "Rleak-"
    rest = {e["fault"]: e for e in ident[1:]}
    assert rest["Crad+"]["rejected"] and "does not simulate Crad" in rest["Crad+"]["reason"]
    assert "cannot increase" in rest["Rleak+"]["reason"]
    assert rest["Crad+"]["score"] is None


def test_the_extended_faults_are_fitted_and_rejected_on_the_large_leak(large):
    # the two faults outside the paper's set have the large leak's pressure signature
    # (docs/cooling_model.md section 11); their best fits cannot follow the drain
    run, _ = large
    forced = replace(run.result, candidates=[tl.Fault.parse("Crad+"),
                                             tl.Fault.parse("Rleak_up-"),
                                             tl.Fault.parse("Rleak-")])
    ident = ci.identify(run.recording, forced, trace=run.trace)
    assert ident[0]["fault"] == "Rleak-" and not ident[0]["rejected"]
    rest = {e["fault"]: e for e in ident[1:]}
    for f in ("Crad+", "Rleak_up-"):
        assert rest[f]["rejected"] and rest[f]["score"] is not None, rest[f]
        assert max(rest[f]["rms_sigma"].values()) > 5.0


def test_size_units_are_the_scenarios_units():
    for sc in tl.testbed.SCENARIOS.values():
        if sc.fault is None or sc.fault == "Ipump+":
            continue
        assert ci.fault_model(sc.fault).size_unit == sc.size_unit, sc.name


# --------------------------------------------------------------------------- bad input


def test_no_detection_and_no_candidates_give_an_empty_list(large):
    run, _ = large
    assert ci.identify(run.recording, replace(run.result, candidates=[])) == []
    nominal = _run("nominal", duration=30.0)
    assert ci.identify(nominal.recording, nominal.result) == []
    assert tl.diagnose(nominal.recording).identification == []


def test_a_recording_ending_right_after_the_alarm_is_a_clear_error():
    run = _run("large_leak", duration=11.0)             # alarm at 10.04 s, step 0 ends 11 s
    with pytest.raises(ValueError, match=r"ends 0\.\d+ s after the first alarm"):
        ci.identify(run.recording, run.result, trace=run.trace)
    with pytest.raises(ValueError, match="window"):
        ci.identify(run.recording, run.result, window=0.5)
    with pytest.raises(ValueError, match="draws"):
        ci.identify(run.recording, run.result, draws=-1)


def test_cli_reports_a_short_recording_in_one_line_and_skips_on_request(tmp_path, capsys):
    rec = tl.testbed.simulate("large_leak", seed=0, duration=11.0)
    path = rec.to_csv(tmp_path / "short.csv")
    assert run_diagnose(path) == 2
    err = capsys.readouterr().err
    assert err.startswith("transcend-lab: error: ") and err.count("\n") == 1
    assert "--no-identify" in err and "Traceback" not in err
    assert run_diagnose(path, identify=False) == 0
    assert "identification" not in capsys.readouterr().out


def test_pipeline_switch_and_other_models():
    rec = tl.testbed.simulate("large_leak", seed=0, duration=14.0)
    assert tl.diagnose(rec, identify=False).identification == []
    with_ident = tl.diagnose(rec)
    assert with_ident.identification[0]["fault"] == "Rleak-"
    text = tl.pipeline.format_text(with_ident, tl.signal_to_symbol(rec))
    assert "equivalent sharp orifice" in text and "rejected: Irad_out+" in text
    other = tl.TemporalCausalGraph()
    assert tl.pipeline.identify_candidates(rec, with_ident, model=other) == []


def test_calibration_reproduces_the_levels_and_keeps_the_cap_closed():
    rec = tl.testbed.simulate("nominal", duration=30.0, seed=3, V_air_cold=1.3e-3, Qin=8.8e3)
    cal = ci.calibrate(rec)
    for s in ("T2",):
        assert cal.model[s] == pytest.approx(cal.nominal[s], abs=0.05)
    assert 0.5 * (cal.model["P1"] + cal.model["P2"]) == pytest.approx(
        0.5 * (cal.nominal["P1"] + cal.nominal["P2"]), abs=0.2)
    p_top = ci._outputs(cal.state, cal.params)["P_top"] * 1e3 - cal.params.p_atm
    assert cal.params.P_cap > p_top
    with pytest.raises(ValueError, match="missing column"):
        ci.calibrate(tl.Recording.from_frame(rec.frame.drop(columns=["T1"]),
                                             nominal_window=[0.0, 8.0]))


def test_calibration_reaches_a_plant_that_sits_at_its_own_cap():
    # draw 3 of the evaluation's +-20 % set: hot (thermostat fully open) and vented to
    # its own cap, 222 kPa mean pressure; a capped model could not get there
    from transcend_lab.lab.evaluation.grid import RunSpec

    plant = RunSpec(0, "nominal", 1.0, 1.0, 0, 3, 0.2).plant()
    rec = tl.testbed.simulate("nominal", duration=30.0, seed=0, **plant)
    cal = ci.calibrate(rec)
    level = 0.5 * (cal.nominal["P1"] + cal.nominal["P2"])
    assert level > 220.0
    assert 0.5 * (cal.model["P1"] + cal.model["P2"]) == pytest.approx(level, abs=0.1)
    assert cal.model["T2"] == pytest.approx(cal.nominal["T2"], abs=0.05)
    p_top = ci._outputs(cal.state, cal.params)["P_top"] * 1e3 - cal.params.p_atm
    assert cal.params.P_cap > p_top


def test_perturbed_params_keep_fault_inputs_and_stay_in_tolerance():
    p = ci.perturbed_params(PlantParams(), np.random.default_rng(4), 0.2)
    base = PlantParams()
    assert p.a_leak == 0.0 and p.s_pump == 1.0 and math.isnan(p.x_stuck)
    assert p.p_atm == base.p_atm and p.z_P1 == base.z_P1   # known, as in the evaluation
    assert 0.8 <= p.x_min / base.x_min <= 1.2 and p.x_min != base.x_min
    assert 0.8 <= p.k_rad / base.k_rad <= 1.2 and abs(p.T_amb - base.T_amb) <= 5.0
    # the evaluation's plants follow the same rules
    from transcend_lab.lab.evaluation import grid
    from transcend_lab.systems.cooling import tolerance

    assert grid.MISMATCH_RULES is tolerance.TOLERANCE_RULES
    with pytest.raises(ValueError, match="uncertainty"):
        ci.perturbed_params(base, np.random.default_rng(0), 1.5)


@pytest.mark.parametrize("open_for", [1.0, 1.5])
def test_a_leak_that_closes_inside_the_window_is_fitted_with_its_closing(open_for):
    # the valve shuts long before refinement ends: the window holds the closing and 20 s
    # after it, and a leak fitted as open there was 3.4 mm (rejected) for the 8 mm hole
    run = _run("large_leak", seed=1, open_for=open_for, duration=30.0)
    ranked = ci.identify(run.recording, run.result, trace=run.trace)
    top = ranked[0]
    assert top["fault"] == "Rleak-" and not top["rejected"]
    assert top["window"][1] - 10.0 > open_for + 10.0          # the closing is inside
    assert abs(top["open_for"] - open_for) < 0.05
    assert abs(top["diameter_mm"] / 8.0 - 1.0) < 0.03
    assert top["size_interval"][0] <= 8.0 <= top["size_interval"][1]


def test_the_large_leak_sampled_at_10_hz_gives_the_same_diameter():
    # every fifth sample of the shipped recording.  The default monitor keeps the paper's
    # durations in seconds, so refinement ends at 12 s as at 50 Hz, before the valve closes
    rec = tl.read_csv(Path(__file__).parents[1] / "data" / "large_leak.csv")
    df = rec.frame.iloc[::5].reset_index(drop=True)
    tenth = tl.Recording.from_frame(df, nominal_window=[0.0, 8.0])
    run = diagnose_recording(tenth, identify=False)
    top = ci.identify(run.recording, run.result, trace=run.trace)[0]
    assert top["fault"] == "Rleak-" and not top["rejected"] and top["window"][1] < 12.1
    assert abs(top["diameter_mm"] / 8.0 - 1.0) < 0.03
    # the 50 Hz sample counts (a 25 s GLR window at 10 Hz) end the window three seconds
    # later, after the valve closed at 12 s: the leak is fitted with its closing
    run = diagnose_recording(tenth, config=tl.MonitorConfig.paper_counts(), identify=False)
    top = ci.identify(run.recording, run.result, trace=run.trace)[0]
    assert top["fault"] == "Rleak-" and not top["rejected"] and top["window"][1] > 12.5
    assert abs(top["diameter_mm"] / 8.0 - 1.0) < 0.03 and abs(top["open_for"] - 2.0) < 0.05
    df = ci.fitted_prediction(run.recording, top)       # the views redraw the closing fit
    assert float(np.nanmean(np.abs(df["P2_residual"]))) < 2.0


def test_shipped_large_leak_text_ranks_rleak_first():
    data = Path(__file__).parents[1] / "data" / "large_leak.csv"
    run = diagnose_recording(data)
    ident = run.result.identification
    assert ident[0]["fault"] == "Rleak-" and not ident[0]["rejected"]
    assert "Irad_out+" in [e["fault"] for e in ident[1:]]
    assert all(e["rejected"] for e in ident[1:])


def test_a_leak_estimate_does_not_depend_on_where_the_blocks_start():
    """The 8 mm valve opens in 0.1 s, within one 0.1 s block: fitted as a step, a one-sample
    shift of the alarm (hence of the blocks) moved the noise-free estimate from 7.98 to
    8.37 mm; with the fitted opening time every shift gives 8 mm within 1.5 %
    (docs/identification.md section 1)."""
    clean = tl.testbed.simulate("large_leak", seed=0, duration=40.0, noise_scale=0.0)
    run = _run("large_leak", duration=40.0)
    sizes = []
    for shift in (0.0, 0.02, 0.04):
        res = replace(run.result, detected_at=float(run.result.detected_at) + shift)
        top = ci.identify(clean, res, trace=run.trace, sigma=SIGMA, draws=0)[0]
        assert top["fault"] == "Rleak-"
        assert max(top["rms_sigma"].values()) < 1.0, top["rms_sigma"]
        sizes.append(top["size_estimate"])
    assert all(abs(v - 8.0) < 0.12 for v in sizes), sizes   # 1.5 %; the step fit was 5 % off


def test_the_table_names_what_the_best_candidate_cannot_be_told_from():
    from transcend_lab.diagnosis.report import format_identification

    rows = [{"fault": "Rblock+", "size_estimate": 10.2, "size_interval": [6.0, 17.0],
             "size_unit": "factor on k_block", "delta_score": 0.0, "rms_sigma": {"P1": 1.0},
             "rejected": False, "reason": "consistent", "window": [30.0, 45.0],
             "indistinguishable_from": ["Rhose_lo+"]},
            {"fault": "Rhose_lo+", "size_estimate": 51.0, "size_interval": [30.0, 86.0],
             "size_unit": "factor on k_hlo", "delta_score": 0.04, "rms_sigma": {"P1": 1.0},
             "rejected": False, "reason": "consistent", "indistinguishable_from": ["Rblock+"]}]
    lines = format_identification(rows, ["P1"])
    assert ("Rblock+ cannot be told from Rhose_lo+ on this recording (their best fits "
            "predict the same within noise)") in lines
    rows[0]["indistinguishable_from"] = []
    assert not any("cannot be told" in ln for ln in format_identification(rows, ["P1"]))


def test_structurally_equivalent_faults_are_indistinguishable():
    # Rhose_lo and Rblock enter the plant only as the sum k_hlo + k_block: fitted to the
    # same recording, their best fits coincide, and each names the other
    rec = tl.testbed.simulate("block_scaled", seed=1, duration=70.0)
    res = tl.diagnose(rec)
    ident = {e["fault"]: e for e in res.identification}
    assert "Rblock+" in ident and "Rhose_lo+" in ident
    assert not ident["Rblock+"]["rejected"] and not ident["Rhose_lo+"]["rejected"]
    assert "Rhose_lo+" in ident["Rblock+"]["indistinguishable_from"]
    assert "Rblock+" in ident["Rhose_lo+"]["indistinguishable_from"]
    assert abs(ident["Rblock+"]["chi2"] - ident["Rhose_lo+"]["chi2"]) < 3.84


def test_a_plant_at_its_own_cap_is_fitted_with_the_cap_relieving():
    """Draw 1 of the evaluation's +-20 % set vented on its warm-up and sits at its cap
    (91 kPa, within the cap's tolerance): a fan failure then vents coolant instead of
    raising the pressure. The data choose the model whose cap relieves there, and the
    true fault comes first, accepted, its interval holding the fan's 50 %."""
    from transcend_lab.lab.evaluation.grid import RunSpec

    plant = RunSpec(0, "nominal", 1.0, 1.0, 0, 1, 0.2).plant()
    rec = tl.testbed.simulate("fan_failure", seed=0, fault_size=0.5, **plant)
    run = diagnose_recording(rec)
    top = run.result.identification[0]
    assert top["fault"] == "Grad-" and not top["rejected"] and top["at_cap"]
    assert top["size_interval"][0] <= 0.5 <= top["size_interval"][1]
    cal = ci.calibrate(rec)
    assert ci.at_cap(cal, PlantParams().P_cap, 0.2).at_cap
    assert ci.at_cap(cal, 1.5 * PlantParams().P_cap, 0.2) is None


def test_a_thermostat_stuck_closed_on_a_mismatched_plant_is_ranked_first():
    """Plant draw 0 of the evaluation's +-20 % set, its thermostat jammed on its bleed hole.
    The model's equivalent opening is about 0.6 of the model's bleed hole (the plant's pump,
    block and valve are not the model's); with ``Rthermo+`` ending at 0.8 of the hole the fit
    stopped at that end, was rejected, and a weaker pump (``Hpump-``) came first. The range
    now ends where a plant within the tolerance can put the hole in the model's terms."""
    from transcend_lab.lab.evaluation.grid import PRE_FAULT, RunSpec
    from transcend_lab.lab.evaluation.run import run_one

    spec = RunSpec(0, "thermostat_stuck_closed", 1.0, 1.0, 0, 0, 0.2, pre_fault=PRE_FAULT)
    row = run_one(spec, identify=True)
    assert row["kept"] and row["top_fault"] == "Rthermo+"
    assert row["size_lo"] <= row["size"] <= row["size_hi"]
    fm = ci.fault_model("Rthermo+")
    assert fm.lower == pytest.approx(0.8 ** 2 / 1.2 * PlantParams().x_min) and fm.floor == 0.0


def test_a_stopped_pump_is_identified_as_stopped():
    """A pump that stops (a broken belt).  Stopped at 5 % speed, the fit left 64.5 sigma RMS
    on T1 and every candidate, the true one first, was rejected: with no flow at all the
    coolant leaving the engine heats up far faster than with 5 %."""
    run = _run("pump_slip", fault_size=0.0)
    top = ci.identify(run.recording, run.result, trace=run.trace)[0]
    assert top["fault"] == "Hpump-" and not top["rejected"]
    assert top["size_interval"][0] == 0.0 and top["size_estimate"] < 0.02
    assert max(top["rms_sigma"].values()) < 1.5


def test_a_jammed_thermostat_on_its_exact_plant_is_fitted_to_the_noise():
    """Plant draw 2 of the evaluation, thermostat jammed at 30 s, first alarm 4.3 s later.
    Fitted with the plant's own parameters, the true size, ramp and onset leave chi2 1396 on
    1416 residuals.  The fit used to end at 3104 (size 0.0342 for 0.0360, a 7.9 s ramp),
    below a wrong candidate: the ramps were compared at the coarse scan's size, the size
    search never ran for a fault that lowers its parameter, and the onset could not start
    before the alarm's step (33.3 s)."""
    from transcend_lab.lab.evaluation import run as ev
    from transcend_lab.lab.evaluation.grid import PRE_FAULT, RunSpec

    spec = RunSpec(0, "thermostat_stuck_closed", 1.0, 1.0, 0, 2, 0.2, pre_fault=PRE_FAULT)
    seen = {}

    def keep(rec, **kw):
        seen["run"] = out = diagnose_recording(rec, **kw)
        return out

    mp = pytest.MonkeyPatch()
    mp.setattr(ev, "diagnose_recording", keep)
    try:
        row = ev.run_one(spec)
    finally:
        mp.undo()
    run = seen["run"]
    plant = replace(PlantParams(), **spec.plant())
    ident = ci.identify(run.recording, run.result, trace=run.trace, params=plant,
                        model_uncertainty=0.0, draws=0)
    top = ident[0]
    # the change's middle (onset + ramp / 2; truth 30.0 s + 1.0 s / 2), which the data fix to
    # about a second for this slow fault, and well before the old range's start (33.3 s)
    assert top["fault"] == "Rthermo+" and top["onset"] < 32.0
    assert top["onset"] + top["ramp"] / 2 == pytest.approx(30.5, abs=1.0)
    assert top["size_estimate"] == pytest.approx(row["size"], rel=0.01)
    # on the noise: the true size, ramp and onset leave 1396 on these 1416 block residuals
    # (the fit before the mends ended at 3104)
    assert top["chi2"] < 1.1 * 1416


def test_a_small_leak_is_fitted_to_the_bottom_of_its_valley():
    """The testbed's small-leak scenario (1.5 mm ball valve; the shipped recording is its
    noise seed 0), here with noise seed 1, at the default 50 Hz.  The
    leak's fit starts far from its minimum (chi2 12 477) and used to end on its way down when
    its budget of 30 simulations ran out: 1.74 mm with the atmospheric pressure 9 % high,
    chi2 1136, where the true size leaves 861 on the same window."""
    from transcend_lab.systems.cooling.identification import fit as cfit
    from transcend_lab.systems.cooling.identification.calibration import calibrate
    from transcend_lab.systems.cooling.identification.fault_models import fault_model
    from transcend_lab.systems.cooling.identification.window import _data, _window

    run = _run("small_leak", seed=1)
    ident = ci.identify(run.recording, run.result, trace=run.trace)
    leak = next(e for e in ident if e["fault"] == "Rleak-")
    assert ident[0]["fault"] == "Rleak-" and not leak["rejected"]
    assert leak["diameter_mm"] == pytest.approx(1.5, rel=0.05)
    assert leak["p_atm_kPa"] == pytest.approx(101.325, rel=0.03)
    # the true size (gauge at its nominal value, the best of a few ramps and its best onset)
    onset, win, _ = _window(run.recording, run.result, run.trace, ci.WINDOW)
    cal = calibrate(run.recording)
    data = _data(run.recording, cal, onset, win)
    fm = fault_model("Rleak-", cal.opening)
    prob = cfit._Problem(cal, fm, data)
    theta = fm.to_internal(1.5)
    truth = min(float(r @ r) for r in (
        prob.residuals(prob.vector(theta, ramp, prob.best_onset(theta, ramp), 0.0))
        for ramp in (0.3, 0.5, 1.0)))
    assert leak["window"] == pytest.approx(list(win))
    assert leak["chi2"] <= truth


def test_the_onset_grid_costs_equal_one_interpolation_per_onset(monkeypatch):
    """The grid search of the onset moves one interpolated series by whole samples; the
    costs are those of interpolating every onset on its own, spikes left out included."""
    from transcend_lab.systems.cooling.identification import fit as cfit
    from transcend_lab.systems.cooling.identification.calibration import calibrate
    from transcend_lab.systems.cooling.identification.window import _data, _window

    run = _run("pump_slip", seed=1)
    rec = run.recording
    onset, win, _ = _window(rec, run.result, run.trace, 30.0)
    cal = calibrate(rec)
    data = _data(rec, cal, onset, win)
    assert not data.keep.all()                      # some spikes are left out
    prob = cfit._Problem(cal, ci.fault_model("Hpump-", cal.opening), data)
    whole = np.arange(onset[0], onset[1] + 1e-9, 0.02)        # a sample apart
    local = np.arange(onset[0] + 0.3, onset[0] + 0.5 + 1e-9, 0.005)   # a quarter
    fast = [prob.onset_costs(0.6, 0.5, g) for g in (whole, local)]
    monkeypatch.setattr(cfit, "_lags", lambda *a: None)
    monkeypatch.setattr(cfit, "_interleave", lambda *a: 1)
    for g, f in zip((whole, local), fast, strict=True):
        np.testing.assert_allclose(f, prob.onset_costs(0.6, 0.5, g), rtol=1e-10)


def _coloured(scenario: str, phi: float, seed: int) -> tl.Recording:
    """The scenario's noise-free readings plus AR(1) noise of the testbed's variance."""
    from scipy.signal import lfilter

    clean = tl.testbed.simulate(scenario, seed=seed, noise_scale=0.0)
    f = clean.frame.copy()
    rng = np.random.default_rng(seed)
    for s, sd in {"T1": 0.1, "T2": 0.1, "P1": 0.3, "P2": 0.3}.items():
        e = rng.standard_normal(len(f))
        f[s] = f[s] + sd * lfilter([np.sqrt(1 - phi ** 2)], [1, -phi], e)
    return tl.Recording.from_frame(f, sample_time=clean.sample_time,
                                nominal_window=clean.nominal_window, origin=scenario)


def test_white_noise_keeps_the_block_weights_of_independent_samples():
    """The coloured-noise factor stays off for the testbed's white noise (so a white
    recording is fitted as before) and is about 4 for AR(1) noise of coefficient 0.8."""
    from transcend_lab.systems.cooling.identification.calibration import calibrate

    for seed in range(3):
        assert set(calibrate(tl.testbed.simulate("large_leak", seed=seed)).colour.values()) == {1.0}
    colour = calibrate(_coloured("large_leak", 0.8, 0)).colour
    assert all(3.0 < c < 6.0 for c in colour.values()), colour


@pytest.mark.parametrize("phi", [0.8, 0.95])
def test_coloured_noise_does_not_reject_the_true_fault(phi):
    """With AR(1) sensor noise the block means vary by more than sigma / sqrt(n); without
    the factor the 8 mm leak was rejected at 3.7 to 10 sigma RMS."""
    rec = _coloured("large_leak", phi, 0)
    res = diagnose_recording(rec).result
    top = res.identification[0]
    assert top["fault"] == "Rleak-" and not top["rejected"], top["reason"]
    assert max(top["rms_sigma"].values()) < 2.5
    assert top["diameter_mm"] == pytest.approx(8.0, rel=0.05)
    assert top["interval"][0] <= top["estimate"] <= top["interval"][1]


def _pulsating(scenario: str, amplitude: float, seed: int = 0) -> tl.Recording:
    """The testbed's recording with the engine's firing pulsation on both pressures.

    Eight cylinders at 800 rpm fire at 53.3 Hz, which 50 Hz sampling aliases to 3.3 Hz:
    too slow for the 0.1 s blocks to average, and it delays the monitor's alarms."""
    rec = tl.testbed.simulate(scenario, seed=seed)
    f = rec.frame.copy()
    rng = np.random.default_rng(seed)
    for s in ("P1", "P2"):
        f[s] = f[s] + amplitude * np.sin(2 * np.pi * 8 * 800 / 120 * f["time"]
                                         + rng.uniform(0, 2 * np.pi))
    return tl.Recording.from_frame(f, sample_time=rec.sample_time,
                                nominal_window=rec.nominal_window, origin=scenario)


def test_a_late_alarm_is_fitted_again_from_the_nominal_window():
    """A failed fan under 1 kPa of pulsation alarms 8 s after the fan began to stop; held
    at the GLR's onset range (from 15.1 s) the best fit left 3.6 sigma RMS on T1 and every
    candidate was rejected.  Fitted again from the nominal window's end, the fan is
    accepted with its onset near the true 10 s (a 3 s spin-down)."""
    rec = _pulsating("fan_failure", 1.0)
    run = diagnose_recording(rec)
    top = run.result.identification[0]
    assert run.result.detected_at > 15.0
    assert top["fault"] == "Grad-" and not top["rejected"], top["reason"]
    assert top["window"][0] == pytest.approx(rec.nominal_window[1])
    assert 9.0 < top["onset"] < 13.0
    assert max(top["rms_sigma"].values()) < 2.0
    assert all(e["window"] == top["window"] for e in run.result.identification
               if e["score"] is not None)


def test_pulsation_keeps_the_large_leak_first():
    """The pulsation is coloured noise to the fit: the large leak stays accepted, first."""
    top = diagnose_recording(_pulsating("large_leak", 1.0)).result.identification[0]
    assert top["fault"] == "Rleak-" and not top["rejected"], top["reason"]
    assert top["diameter_mm"] == pytest.approx(8.0, rel=0.05)


@pytest.mark.parametrize("scenario, sensor, offset", [
    ("thermostat_stuck_closed", "T1", 0.3), ("pump_slip", "T1", 0.3),
    ("upper_hose_blocked", "T1", 0.3), ("pump_slip", "T2", -0.3)])
def test_a_thermocouple_offset_leaves_the_flow_and_the_fit_alone(scenario, sensor, offset):
    """T2 - T1 (0.17 K) is the calibration's flow meter.  Trusted to its 0.01 K standard
    error, an offset of 0.2 K on T1 (two probes of one lot agree to a few tenths) made the
    flow wrong: the jammed thermostat was rejected at 35 sigma RMS on P2, the pump slip at
    12 on T2, the clogged upper hose fitted at 7.5 times for 20."""
    rec = tl.testbed.simulate(scenario, seed=0)
    f = rec.frame.copy()
    f[sensor] = f[sensor] + offset
    rec_off = tl.Recording.from_frame(f, sample_time=rec.sample_time,
                                      nominal_window=rec.nominal_window, origin=scenario)
    top = diagnose_recording(rec_off).result.identification[0]
    truth = rec.meta["fault"]
    assert top["fault"] == truth["name"] and not top["rejected"], top["reason"]
    assert top["size_estimate"] == pytest.approx(truth["size"], rel=0.1)


def test_a_fault_still_building_up_over_the_window_is_fitted_whole():
    """A radiator clog that builds up over 30 s, as long as the fitted window.  The
    starting search compared ramps of 0.1, 2 and 8 s only; from 8 s the trust region spent
    its budget crawling along the valley of size and ramp, ended at 3.1 times over 17 s
    with 4 sigma RMS left on P2, and the clog was rejected behind an accepted `Hpump+`.
    When the longest ramp tried fits best, longer ones are tried until they stop helping."""
    rec = tl.testbed.simulate("radiator_clog", seed=0, ramp=30.0, duration=120.0)
    top = diagnose_recording(rec).result.identification[0]
    assert top["fault"] == "Rrad+" and not top["rejected"], top["reason"]
    assert top["size_estimate"] == pytest.approx(4.0, rel=0.1)
    assert top["ramp"] == pytest.approx(30.0, rel=0.2)
    assert max(top["rms_sigma"].values()) < 1.5


def test_a_leak_opened_over_half_a_second_is_not_fitted_as_a_step():
    """Evaluation plant draw 6, the 3 mm lower-hose leak opened over 0.5 s (noise seed 5).
    The start compared the opening times at the scan's coarse size, where a step won; the
    fit, started from a step, stayed there (ramps shorter than a 0.1 s block all give the
    same block means) at chi2 991, and the top-tank hole came first. Compared again at the
    refined size, the valve's own travel wins and the lower-hose leak is first."""
    from transcend_lab.lab.evaluation.grid import PRE_FAULT, RunSpec

    spec = RunSpec(0, "small_leak", 2.0, 1.0, 5, 6, 0.2, pre_fault=PRE_FAULT)
    rec = tl.testbed.simulate("small_leak", seed=spec.noise_seed, noise_scale=1.0,
                              fault_size=3.0, **spec.plant(),
                              duration=80.0, fault_time=PRE_FAULT)
    run = diagnose_recording(rec)
    best = run.result.identification[0]
    assert best["fault"] == "Rleak-" and not best["rejected"]
    assert 0.3 < best["ramp"] < 0.8 and best["chi2"] < 950.0
    assert best["size_interval"][0] <= 3.0 <= best["size_interval"][1]
