"""The evaluation study (docs/evaluation.md): plant draws, grid, one run, DXC metrics.

The metrics are checked on a hand-made runs table with one run of each outcome,
whose every aggregate is computed by hand below; the per-run recording on real
runs of the testbed (a kept fault, an error, a lost fault with its refuting rule).
"""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pandas as pd
import pytest

import transcend_lab as tl
from transcend_lab.core.symbols import Fault, Feature, Signature
from transcend_lab.diagnosis.engine import Refutation
from transcend_lab.diagnosis.refinement import refine_step
from transcend_lab.lab.evaluation import grid, metrics, run, runner
from transcend_lab.lab.evaluation.grid import RunSpec, build_grid, plant_draw
from transcend_lab.systems.cooling.constants import PlantParams

NOMINAL = PlantParams()


# --------------------------------------------------------------------------- plant draws


def test_every_plant_field_has_a_mismatch_rule() -> None:
    assert set(grid.MISMATCH_RULES) == {f.name for f in fields(PlantParams)}
    fixed = {k for k, v in grid.MISMATCH_RULES.items() if v.startswith("fixed")}
    assert {"s_fan", "s_pump", "x_stuck", "a_leak", "a_leak_rad"} <= fixed
    assert {"Qin", "T_amb"}.isdisjoint(fixed)  # heat input and ambient vary


@pytest.mark.parametrize("m", [0.05, 0.2, 0.9])
def test_draw_factors_are_within_the_mismatch_and_temperatures_are_shifted(m: float) -> None:
    span = NOMINAL.T_full - NOMINAL.T_open
    for d in range(25):
        p = plant_draw(d, m)
        for name, rule in grid.MISMATCH_RULES.items():
            x = getattr(NOMINAL, name)
            if rule.startswith("fixed"):
                assert name not in p
            elif rule == "factor":
                assert x * (1 - m) - 1e-12 <= p[name] <= x * (1 + m) + 1e-12, name
        for name in ("T_amb", "T_fill"):
            assert abs(p[name] - getattr(NOMINAL, name)) <= m * grid.ROOM_SPREAD_K + 1e-12
        assert abs(p["T_open"] - NOMINAL.T_open) <= m * span + 1e-12
        assert span * (1 - m) - 1e-9 <= p["T_full"] - p["T_open"] <= span * (1 + m) + 1e-9


def test_draws_are_deterministic_distinct_and_nominal_at_zero_mismatch() -> None:
    assert plant_draw(4, 0.2) == plant_draw(4, 0.2)
    assert plant_draw(4, 0.2) != plant_draw(5, 0.2)
    zero = plant_draw(7, 0.0)
    assert all(zero[k] == pytest.approx(getattr(NOMINAL, k), abs=1e-12) for k in zero)
    # the same variates at every mismatch: twice m is twice the excursion
    a, b = plant_draw(2, 0.1), plant_draw(2, 0.2)
    for k in ("Qin", "G_rad0", "k_rad", "T_amb"):
        assert b[k] - getattr(NOMINAL, k) == pytest.approx(2 * (a[k] - getattr(NOMINAL, k)))
    # uniform factors: over many draws they fill [1 - m, 1 + m]
    f = np.array([plant_draw(d, 0.2)["Qin"] / NOMINAL.Qin for d in range(400)])
    assert f.min() < 0.82 and f.max() > 1.18 and abs(f.mean() - 1.0) < 0.02


@pytest.mark.parametrize("bad", [-0.1, 0.95, float("nan"), True, "0.2"])
def test_mismatch_outside_its_range_is_refused(bad: object) -> None:
    with pytest.raises(ValueError, match="mismatch"):
        plant_draw(0, bad)  # type: ignore[arg-type]


# --------------------------------------------------------------------------- grid


def test_grid_counts_and_order() -> None:
    specs = build_grid(["large_leak", "nominal"], sizes=(1.0, 0.5), noise=(1.0, 2.0), seeds=3,
                       draws=2)
    by = pd.Series([s.scenario for s in specs]).value_counts().to_dict()
    # nominal: its size axis becomes more seeds, so it has as many runs as a fault scenario
    assert by == {"nominal": 2 * 2 * 3 * 2, "large_leak": 2 * 2 * 3 * 2}
    assert [s.run_id for s in specs] == list(range(len(specs)))
    assert specs[0].scenario == "nominal"  # SCENARIOS order, not argument order
    assert len(set(specs)) == len(specs)
    assert {s.seed for s in specs if s.scenario == "nominal"} == set(range(6))
    assert {s.size_factor for s in specs if s.scenario == "large_leak"} == {0.5, 1.0}


@pytest.mark.parametrize("kwargs, field", [
    ({"scenarios": ["no_such"]}, "scenarios"), ({"seeds": 0}, "seeds"),
    ({"draws": 0}, "draws"), ({"sizes": (0.0,)}, "sizes"), ({"noise": (-1.0,)}, "noise"),
    ({"mismatch": 1.0}, "mismatch"), ({"sizes": ()}, "sizes"), ({"scenarios": []}, "scenarios"),
    # a recording that ends before its fault: every run would be an error row
    ({"duration": 8.0}, "duration: expected more than the fault time 10 s"),
    ({"duration": 30.0, "pre_fault": 30.0}, "duration: expected more than the fault time 30 s"),
])
def test_bad_grid_arguments_name_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        build_grid(**kwargs)


def test_quick_grid_covers_every_scenario_of_the_models_faults() -> None:
    from transcend_lab.systems.cooling.constants import FAULT_PARAMETERS
    from transcend_lab.systems.cooling.testbed import SCENARIOS

    q = grid.QUICK
    specs = build_grid(None, sizes=q.sizes, noise=q.noise, seeds=q.seeds, draws=q.draws)
    extended = {"upper_hose_leak", "air_charge_loss"}   # faults outside the paper's set
    assert {s.scenario for s in specs} == set(SCENARIOS) - extended
    assert len(specs) == 112
    # the model with every fault the plant can take: every scenario
    specs = build_grid(None, sizes=q.sizes, noise=q.noise, seeds=q.seeds, draws=q.draws,
                       params=FAULT_PARAMETERS)
    assert {s.scenario for s in specs} == set(SCENARIOS) and len(specs) == 128
    # the default model's own parameters (Ipump declared fast) give the default set
    tcg = tl.cooling_model()
    own = {*tcg.params(), *tcg.fast_params()}
    assert grid.default_scenarios(own) == grid.default_scenarios()
    full = grid.FULL
    cell = full.seeds * full.draws
    assert cell >= 10 and len(full.noise) >= 3 and min(full.sizes) <= 0.1
    assert len(full.sizes) * len(full.noise) * cell >= 100  # nominal runs of the full sweep


# --------------------------------------------------------------------------- refuting rules


def _reason(sig: str, feature: Feature, first: bool = True, strict: bool = False,
            state: tuple | None = None, tail: str | None = None) -> str:
    s = Signature.parse(sig) if tail is None else Signature.parse(sig, tail=tail)
    st, why = refine_step(s, s.orders if state is None else state, feature, first, strict)
    assert why is not None
    return why


@pytest.mark.parametrize("reason, rule", [
    (_reason("0+-", Feature("+", None, True)), "jump-unpredicted"),
    (_reason("-+", Feature("+", None, True)), "jump-sign"),
    (_reason("-+", Feature("-", None, False), strict=True), "jump-missing"),
    (_reason("+", Feature("-", None, False)), "magnitude"),
    (_reason("0+-", Feature("+", "-", False), first=False,
             state=tuple(Signature.parse("++-").orders)), "slope"),
    (_reason("000", Feature("+", None, False)), "unaffected"),
    (_reason("+00", Feature("+", "+", False)), "unaffected"),
])
def test_refutation_rule_classifies_every_reason_of_the_refinement(reason: str,
                                                                   rule: str) -> None:
    ref = Refutation(Fault.parse("Rrad+"), 0, 11.0, "P2", reason)
    assert run.refutation_rule(ref) == rule
    assert rule in run.RULES


def test_a_structured_rule_wins_over_the_reason_text() -> None:
    @__import__("dataclasses").dataclass(frozen=True)
    class WithRule:
        fault: Fault
        step: int
        time: float
        signal: str
        reason: str
        rule: str

    r = WithRule(Fault.parse("Rrad+"), 0, 11.0, "P2", "slope '-' contradicts ...", "magnitude")
    assert run.refutation_rule(r) == "magnitude"


# --------------------------------------------------------------------------- metrics by hand

_BASE = {"status": "ok", "covered": True, "kept": None, "exact": None, "detection_time_s": None,
         "isolation_time_s": None, "wall_time_s": 0.1, "top_fault": None,
         "size_estimate": None, "size_lo": None, "size_hi": None, "size": 8.0,
         "size_factor": 1.0, "noise": 1.0, "seed": 0, "draw": 0, "first_symbols": None,
         "lost_step": None, "lost_signal": None, "lost_symbol": None, "lost_rule": None,
         "lost_reason": None, "error_stage": None, "error": None}
N = 22  # faults of the default cooling model: 11 parameters x 2 directions


def _row(run_id: int, scenario: str, fault: str | None, outcome: str | None,
         cands: list[str], **kw: object) -> dict:
    row = {**_BASE, "run_id": run_id, "scenario": scenario, "fault": fault,
           "outcome": outcome, "candidates": " ".join(cands), "n_candidates": len(cands),
           "classification_error": metrics.classification_error(cands, fault),
           "utility": metrics.utility(cands, fault, N)}
    row.update(kw)
    return row


@pytest.fixture()
def hand_table() -> pd.DataFrame:
    """One run of each outcome."""
    rows = [
        _row(0, "nominal", None, "TN", [], covered=None, size=None, size_factor=None),
        _row(1, "nominal", None, "FP", ["Rrad+"], covered=None, size=None, size_factor=None),
        # exact
        _row(2, "large_leak", "Rleak-", "TP", ["Rleak-"], kept=True, exact=True,
             detection_time_s=0.2, isolation_time_s=2.0),
        # kept, not exact
        _row(3, "large_leak", "Rleak-", "TP", ["Irad_out+", "Rleak-"], kept=True, exact=False,
             detection_time_s=0.4, isolation_time_s=4.0),
        # lost: refuted at step 0 by a '?' on P2
        _row(4, "radiator_clog", "Rrad+", "TP", ["Irad_out+", "Rleak-"], kept=False,
             exact=False, detection_time_s=0.6, isolation_time_s=0.0, lost_step=0,
             lost_signal="P2", lost_symbol="?-", lost_rule="jump-unpredicted",
             lost_reason="jump '?-' observed, predicted order 0 is '0'"),
        # a fault never detected
        _row(5, "radiator_clog", "Rrad+", "FN", [], detected=False),
        # an alarm before the fault: false positive in a faulty scenario
        _row(6, "radiator_clog", "Rrad+", "FP", ["Rleak-"]),
        # a fault outside the model, detected: not counted in the kept rate
        _row(7, "pump_inertia", "Ipump+", "TP", ["Irad_out+"], covered=False, kept=False,
             exact=False, detection_time_s=0.8, isolation_time_s=1.0),
        # the simulation raised
        {**_row(8, "radiator_clog", "Rrad+", None, []), "status": "error",
         "error_stage": "simulate", "error": "ValueError: p: steady state not found",
         "classification_error": None, "utility": None, "n_candidates": None,
         "candidates": None},
    ]
    return pd.DataFrame(rows)


def test_metrics_of_a_hand_made_table(hand_table: pd.DataFrame) -> None:
    m = metrics.summarize(hand_table)
    assert m["runs"] == 9 and m["errors"] == 1
    assert m["nominal_runs"] == 2 and m["faulty_runs"] == 6
    assert m["detected_faulty_runs"] == 4 and m["out_of_model_runs"] == 1
    # kept among the 3 detected runs of modelled faults (2, 3 kept; 4 lost)
    assert m["true_fault_kept_rate"] == pytest.approx(2 / 3)
    assert m["exact_rate"] == pytest.approx(1 / 3)
    # false positives over the 8 successful runs: the nominal alarm and the early alarm
    assert m["false_positive_rate"] == pytest.approx(2 / 8)
    assert m["nominal_false_positive_rate"] == pytest.approx(1 / 2)
    assert m["false_negative_rate"] == pytest.approx(1 / 6)
    assert m["detection_accuracy"] == pytest.approx(5 / 8)  # TN + 4 TP
    assert m["mean_candidates"] == pytest.approx((1 + 2 + 2 + 1) / 4)
    assert m["mean_detection_time_s"] == pytest.approx(0.5)
    assert m["mean_isolation_time_s"] == pytest.approx(7.0 / 4)
    # classification errors: TN 0, FP 1, exact 0, pair 1, lost pair 2, FN 1, FP 2, out 2
    assert m["classification_error"] == pytest.approx((0 + 1 + 0 + 1 + 2 + 1 + 2 + 2) / 8)
    assert 0.0 < m["utility"] < 1.0
    assert set(m["per_scenario"]) == {"nominal", "large_leak", "radiator_clog", "pump_inertia"}
    clog = m["per_scenario"]["radiator_clog"]
    assert clog["runs"] == 4 and clog["errors"] == 1 and clog["true_fault_kept_rate"] == 0.0
    assert clog["false_negative_rate"] == pytest.approx(1 / 3)
    assert m["per_scenario"]["pump_inertia"]["true_fault_kept_rate"] is None
    assert m["per_scenario"]["nominal"]["false_negative_rate"] is None
    assert m["lost"] == {"radiator_clog": {"jump-unpredicted@P2": 1}}
    assert m["errors_by_scenario"] == {
        "radiator_clog": {"simulate: ValueError: p: steady state not found": 1}}
    for key in ("top1_rate", "median_size_error", "interval_coverage"):
        assert m[key] is None  # no identification in the table: present, and null


def test_confusion_matrix_of_a_hand_made_table(hand_table: pd.DataFrame) -> None:
    c = metrics.confusion(hand_table)
    assert list(c) == ["Ipump+", "Rleak-", "Rrad+", "nominal"]
    assert c["Rleak-"] == {"Irad_out+": 0.5, "Rleak-": 1.0}
    assert c["Rrad+"] == {"(none)": pytest.approx(1 / 3), "Irad_out+": pytest.approx(1 / 3),
                          "Rleak-": pytest.approx(2 / 3)}
    assert c["nominal"] == {"(none)": 0.5, "Rrad+": 0.5}


def test_identification_metrics_when_present(hand_table: pd.DataFrame) -> None:
    t = hand_table.copy()
    t.loc[2, ["top_fault", "size_estimate", "size_lo", "size_hi"]] = ["Rleak-", 9.0, 7.0, 10.0]
    t.loc[3, ["top_fault", "size_estimate", "size_lo", "size_hi"]] = ["Irad_out+", 4.0, 3.0,
                                                                      5.0]
    m = metrics.summarize(t)
    assert m["top1_rate"] == 0.5
    assert "top_group_rate" not in m   # a table without the column
    t["top_group"] = t["top_fault"]
    t.loc[3, "top_group"] = "Irad_out+ Rleak-"   # the true fault tied with the top one
    g = metrics.summarize(t)
    assert g["top1_rate"] == 0.5 and g["top_group_rate"] == 1.0
    assert g["mean_top_group_size"] == 1.5
    assert "large_leak_top1_rate" not in g   # no ranking column
    t["ranking"], t["rejected"] = None, None
    t.loc[2, ["ranking", "rejected"]] = ["Rleak- Irad_out+", "Irad_out+"]
    t.loc[3, ["ranking", "rejected"]] = ["Irad_out+ Rleak-", ""]
    ll = metrics.summarize(t)
    assert ll["large_leak_top1_rate"] == 0.5          # run 3 ranks Irad_out+ first
    assert ll["large_leak_spurious_below_rate"] == 0.5
    assert ll["large_leak_diameter_within_25pct"] == 0.5   # 9.0 mm for 8 mm: within
    # the size figures only over the run ranked right: Irad_out+'s estimate is an
    # inertance factor, not a leak diameter
    assert m["median_size_error"] == pytest.approx(1 / 8)
    assert m["interval_coverage"] == 1.0


def test_accuracy_against_size(hand_table: pd.DataFrame) -> None:
    t = hand_table.copy()
    t.loc[5, "size_factor"] = 0.1  # the missed fault was the small one
    a = metrics.accuracy_by(t, "size_factor").set_index(["scenario", "size_factor"])
    assert a.loc[("radiator_clog", 0.1), "detection_rate"] == 0.0
    assert a.loc[("radiator_clog", 1.0), "detection_rate"] == 0.5  # TP and early FP
    assert a.loc[("large_leak", 1.0), "kept_rate"] == 1.0
    with pytest.raises(ValueError, match="column"):
        metrics.accuracy_by(t, "nope")


def test_summarize_names_missing_columns() -> None:
    with pytest.raises(ValueError, match="missing column"):
        metrics.summarize(pd.DataFrame({"scenario": ["x"]}))


@pytest.mark.parametrize("cands, truth, err", [
    (["Rleak-"], "Rleak-", 0.0), (["Rrad+"], "Rleak-", 2.0), ([], "Rleak-", 1.0),
    (["Rleak-", "Irad_out+"], "Rleak-", 1.0), (["Rrad+", "Grad+"], "Rleak-", 2.0),
    ([], None, 0.0), (["Rrad+", "Grad+"], None, 1.0)])
def test_classification_error(cands: list[str], truth: str | None, err: float) -> None:
    assert metrics.classification_error(cands, truth) == err


def test_utility_orders_diagnoses_by_repair_effort() -> None:
    u = lambda c, t: metrics.utility(c, t, N)  # noqa: E731
    assert u(["Rleak-"], "Rleak-") == 1.0 and u([], None) == 1.0
    # more spurious candidates cost more; a wrong set costs more than a kept one
    assert u(["Rleak-"], "Rleak-") > u(["Rleak-", "Irad_out+"], "Rleak-") \
        > u(["Rleak-", "Irad_out+", "Rrad+"], "Rleak-") > u(["Rrad+"], "Rleak-")
    # missing the fault: the technician searches all 22 faults, (22 + 1) / 2 inspections
    assert u([], "Rleak-") == pytest.approx(1 - 11.5 / 22)
    assert u(["Rrad+"], None) == pytest.approx(1 - 1 / 22)
    with pytest.raises(ValueError, match="n_faults"):
        metrics.utility([], None, 0)


# --------------------------------------------------------------------------- one run


def test_a_run_records_its_outcome_and_is_a_function_of_its_spec() -> None:
    spec = RunSpec(3, "large_leak", 1.0, 1.0, 2, 1, 0.2, duration=30.0)
    a, b = run.run_one(spec), run.run_one(spec)
    assert set(a) == set(run.COLUMNS)
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b
    assert a["status"] == "ok" and a["outcome"] == "TP" and a["kept"] is True
    assert a["fault"] == "Rleak-" and a["size"] == 8.0 and a["size_unit"] == "leak diameter [mm]"
    assert 0 <= a["detection_time_s"] < 1 and a["isolation_time_s"] >= a["detection_time_s"]
    assert "Rleak-" in a["candidates"].split() and a["n_candidates"] >= 1
    assert a["first_symbols"].startswith("T1:")


def test_a_nominal_run_is_a_true_negative() -> None:
    row = run.run_one(RunSpec(0, "nominal", None, 1.0, 0, 0, 0.2, pre_fault=30.0))
    assert row["status"] == "ok" and row["outcome"] == "TN" and row["candidates"] == ""
    assert row["fault"] is None and row["classification_error"] == 0.0 and row["utility"] == 1.0
    # the fault runs' conditions: their nominal window, the longest fault run's watch
    assert row["duration"] == pytest.approx(30.0 + 110.0) and row["effect_snr"] is None


def test_pre_fault_moves_the_fault_and_keeps_the_post_fault_length() -> None:
    row = run.run_one(RunSpec(0, "large_leak", 1.0, 1.0, 0, 0, 0.2, pre_fault=20.0))
    assert row["fault_time"] == 20.0 and row["duration"] == pytest.approx(70.0)
    assert row["effect_snr"] > 10  # the large leak: tens of noise sigmas
    assert row["noise_seed"] == RunSpec(9, "nominal", None, 1.0, 0, 0, 0.2).noise_seed
    assert row["noise_seed"] != RunSpec(9, "nominal", None, 2.0, 0, 0, 0.2).noise_seed
    with pytest.raises(ValueError, match="pre_fault"):
        build_grid(["large_leak"], pre_fault=3.0)


def test_noise_seeds_differ_between_draws_and_seeds() -> None:
    specs = build_grid(["large_leak"], sizes=(1.0,), seeds=3, draws=4)
    assert len({s.noise_seed for s in specs}) == 12


def test_a_failing_simulation_is_recorded_as_an_error_not_dropped(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # as the testbed's solver does for some +-20 % plants (e.g. Qin = 6400 W)
    def no_steady_state(*args: object, **kwargs: object) -> None:
        raise ValueError("p: steady state not found (The iteration is not making good\n"
                         "progress)")

    monkeypatch.setattr(run, "steady_state", no_steady_state)
    row = run.run_one(RunSpec(5, "large_leak", 1.0, 1.0, 0, 2, 0.2, duration=30.0))
    assert row["status"] == "error" and row["error_stage"] == "simulate"
    assert row["error"] == "ValueError: p: steady state not found (The iteration is not " \
        "making good progress)"
    assert row["outcome"] is None and row["kept"] is None
    assert (row["run_id"], row["scenario"], row["draw"]) == (5, "large_leak", 2)


def test_a_diagnosis_that_raises_is_recorded(monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(*args: object, **kwargs: object) -> None:
        raise ValueError("monitor: something impossible")

    monkeypatch.setattr(run, "diagnose_recording", boom)
    row = run.run_one(RunSpec(0, "nominal", None, 1.0, 0, 0, 0.0, duration=30.0))
    assert row["status"] == "error" and row["error_stage"] == "diagnose"
    assert row["error"] == "ValueError: monitor: something impossible"


def test_a_lost_run_records_the_refuting_step_signal_and_rule() -> None:
    # the case: a fast radiator clog labelled '?' on P2; the model allows no jump
    # there for Rrad+, so it is refuted at step 0
    from transcend_lab.diagnosis.engine import Transcend
    from transcend_lab.systems.cooling.model import cooling_model

    trace = pd.DataFrame({"step": [0, 0, 0, 0], "time": [11.0] * 4,
                          "signal": ["T1", "T2", "P1", "P2"],
                          "magnitude": ["0", "0", "-", "-"], "slope": [None] * 4,
                          "jump": [False, False, False, True]})
    res = Transcend(cooling_model()).diagnose(trace)
    true = Fault.parse("Rrad+")
    assert true in res.generated and true not in res.candidates
    row: dict = dict.fromkeys(run.COLUMNS)
    run._record_loss(row, res, true)
    assert (row["lost_step"], row["lost_time"], row["lost_signal"], row["lost_symbol"],
            row["lost_rule"]) == (0, 11.0, "P2", "?-", "jump-unpredicted")
    assert row["lost_reason"] == "jump '?-' observed, predicted order 0 is '0'"
    # a fault never generated at the first alarm (P1 up, P2 down: no Rrad+ hypothesis)
    up = trace.assign(magnitude=["0", "0", "+", "-"])
    res = Transcend(cooling_model()).diagnose(up)
    assert true not in res.generated
    row = dict.fromkeys(run.COLUMNS)
    run._record_loss(row, res, true)
    assert row["lost_rule"] == "not-generated" and row["lost_signal"] == "P1 P2"
    assert row["lost_symbol"] == "+ ?-"


def test_identification_is_recorded_when_the_result_carries_it() -> None:
    class Result:
        identification = [{"fault": "Rleak-", "size_estimate": 7.5, "size_interval": [6.0, 9.0],
                           "rejected": False}, {"fault": "Irad_out+"}]

    row: dict = {}
    run._record_identification(row, Result())
    assert row == {"top_fault": "Rleak-", "top_group": "Rleak-", "size_estimate": 7.5,
                   "size_lo": 6.0, "size_hi": 9.0, "ranking": "Rleak- Irad_out+",
                   "rejected": ""}
    Result.identification[0]["indistinguishable_from"] = ["Rblock+"]
    run._record_identification(row, Result())
    assert row["top_group"] == "Rblock+ Rleak-"
    empty: dict = {}
    run._record_identification(empty, object())
    assert empty == {}


def test_thermostat_sizes_are_relative_to_the_drawn_plant() -> None:
    p = plant_draw(0, 0.2)
    assert run.fault_size("thermostat_stuck_open", 1.0, p) == 1.0
    # stuck closed is the bleed hole of this plant
    assert run.fault_size("thermostat_stuck_closed", 1.0, p) == pytest.approx(p["x_min"])
    # half-way between this plant's regulated opening and fully open
    from transcend_lab.systems.cooling.testbed import steady_state

    x0 = steady_state(replace(NOMINAL, **p)).outputs["x"]
    assert run.fault_size("thermostat_stuck_open", 0.5, p) == pytest.approx((x0 + 1) / 2)
    x0_nom = steady_state(NOMINAL).outputs["x"]
    assert run.fault_size("thermostat_stuck_open", 0.5, {}) == pytest.approx((x0_nom + 1) / 2)
    # the other faults scale as the testbed's scaled_size
    assert run.fault_size("radiator_clog", 0.5, p) == 2.5


def test_a_stuck_thermostat_on_a_saturated_plant_is_not_applicable() -> None:
    # draw 3 of the +-20 % set: the drawn plant runs with its thermostat fully open
    row = run.run_one(RunSpec(0, "thermostat_stuck_open", 1.0, 1.0, 0, 3, 0.2, duration=30.0))
    assert row["x0"] == 1.0 and row["status"] == "n/a" and row["outcome"] is None
    assert "changes nothing" in row["error"] and row["error_stage"] is None
    table = pd.DataFrame([row, run.run_one(RunSpec(1, "nominal", None, 1.0, 0, 0, 0.2,
                                                   duration=30.0))])
    m = metrics.summarize(table)
    assert m["not_applicable"] == 1 and m["errors"] == 0 and m["faulty_runs"] == 0
    assert m["false_negative_rate"] is None  # left out of every rate
    assert list(m["not_applicable_by_scenario"]) == ["thermostat_stuck_open"]
    assert "runs not applicable (left out of every rate): 1" in runner.format_summary(m)


def test_a_run_whose_plant_cannot_be_calibrated_counts_as_not_identified(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from transcend_lab.systems.cooling.identification import calibration, ranking

    def fail(recording, *args, **kwargs):
        raise calibration.CalibrationError("recording: calibration failed: (test)")

    monkeypatch.setattr(ranking, "calibrate", fail)
    spec = RunSpec(0, "large_leak", 1.0, 1.0, 0, 3, 0.2, pre_fault=30.0)
    with pytest.warns(RuntimeWarning, match="identification skipped"):
        row = run.run_one(spec, identify=True)
    assert row["status"] == "ok" and row["outcome"] == "TP" and row["kept"] is True
    assert row["top_fault"] == run.NOT_IDENTIFIED and row["size_estimate"] is None
    m = metrics.summarize(pd.DataFrame([row]))
    assert m["top1_rate"] == 0.0


def test_the_docs_list_exactly_the_multiplied_fields() -> None:
    import re

    from transcend_lab.core.paths import PROJ_ROOT

    doc = (PROJ_ROOT / "docs/evaluation.md").read_text(encoding="utf-8")
    listed = re.search(r"\| factor \| every positive physical coefficient: `([^`]+)`", doc)
    assert listed is not None
    factor = {k for k, v in grid.MISMATCH_RULES.items() if v == "factor"}
    assert set(listed.group(1).split()) == factor
