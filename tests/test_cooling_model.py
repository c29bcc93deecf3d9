"""The cooling system's diagnosis model: structure, oracle from docs/cooling_model.md section 9,
time-scale choice, and the physics check against the testbed's first deviations."""

from pathlib import Path

import pandas as pd
import pytest

import transcend_lab as tl
from transcend_lab.model.tcg import TemporalCausalGraph
from transcend_lab.systems.cooling.model import FAULT_PARAMETERS, PAPER_FAULTS, TIME_CONSTANTS

# docs/cooling_model.md section 9: a hand-derived edge list (hand list; only Chose_lo instantaneous)
J = None
HAND = [
    ("Q_ro", "f_leak", 1, J), ("Q_e", "f_leak", -1, J), ("f_leak", "P2", 1, "Rleak"),
    ("P_top", "e_Iro", 1, J), ("P2", "e_Iro", -1, J), ("e_Rrad", "e_Iro", -1, J),
    ("e_Iro", "Q_ro", 1, "1/Irad_out"), ("Q_ro", "e_Rrad", 1, "Rrad"),
    ("Q_e", "f_Ctop", 1, J), ("Q_ro", "f_Ctop", -1, J), ("f_lrad", "f_Ctop", -1, J),
    ("f_Ctop", "P_top", 1, "1/Crad"), ("P_top", "f_lrad", 1, "1/Rleak_rad"),
    ("P2", "e_Ie", 1, J), ("e_H", "e_Ie", 1, J), ("e_Rpump", "e_Ie", -1, J),
    ("e_Rhlo", "e_Ie", -1, J), ("e_Rblock", "e_Ie", -1, J), ("e_Rth", "e_Ie", -1, J),
    ("P1", "e_Ie", -1, J), ("e_Ie", "Q_e", 1, "1/Ipump"),
    ("Q_e", "e_Rpump", 1, J), ("Q_e", "e_Rhlo", 1, "Rhose_lo"),
    ("Q_e", "e_Rblock", 1, "Rblock"), ("Q_e", "e_Rth", 1, "Rthermo"),
    ("Q_e", "e_Ruh", 1, "Rhose_up"), ("P_top", "P1", 1, J), ("e_Ruh", "P1", 1, J),
    ("T_wax", "e_Rth", -1, J),
    ("q_in", "T_m", 1, "1/Cm"), ("q_j", "T_m", -1, "1/Cm"), ("q_me", "T_m", -1, "1/Cm"),
    ("T_m", "q_j", 1, J), ("T_b", "q_j", -1, J), ("T_m", "q_me", 1, J),
    ("q_j", "T_b", 1, "1/Cb"), ("q_adv_b", "T_b", 1, "1/Cb"),
    ("Q_e", "q_adv_b", -1, J), ("T_r", "q_adv_b", 1, J), ("T_b", "q_adv_b", -1, J),
    ("q_adv_th", "T_th", 1, "1/Cth"), ("q_thl", "T_th", -1, "1/Cth"),
    ("Q_e", "q_adv_th", 1, J), ("T_b", "q_adv_th", 1, J), ("T_th", "q_adv_th", -1, J),
    ("T_th", "q_thl", 1, J), ("q_adv_r", "T_r", 1, "1/Cr"), ("q_rej", "T_r", -1, "1/Cr"),
    ("Q_e", "q_adv_r", 1, J), ("T_th", "q_adv_r", 1, J), ("T_r", "q_adv_r", -1, J),
    ("T_r", "q_rej", 1, "Grad"),
    # the wax lag tau dT_wax/dt = T_b - T_wax written out (the note's single edge
    # T_b -> T_wax omits the lag's own feedback)
    ("T_b", "q_wax", 1, J), ("T_wax", "q_wax", -1, J), ("q_wax", "T_wax", 1, "1/tau_wax"),
    # upper-hose leak source (note: 'Rleak_up-: P1 - and f_lup +' through these edges)
    ("f_lup", "f_Ctop", -1, J), ("f_lup", "e_Ruh", -1, J), ("f_lup", "q_adv_r", -1, J),
    ("T_b", "P_top", 1, J), ("T_th", "P_top", 1, J), ("T_r", "P_top", 1, J),
]


def hand_tcg():
    """The note's hand list as a TCG: '1/X' labels are dt edges of C/I (or a
    conductance R), effect -1; 'X' an effort-out R, effect +1; Grad a conductance on a
    flow-out edge, effect +1.  Hpump acts on the source e_H.  Only the fault
    parameters are labelled; the upper-hose leak is the source f_lup (outflow)."""
    edges = []
    for u, v, g, lab in HAND:
        integ = lab is not None and lab.startswith("1/") and lab not in ("1/Rleak_rad",)
        p = None if lab is None else lab.lstrip("1/").lstrip("/")
        eff = None
        if p in FAULT_PARAMETERS:
            eff = -1 if (lab.startswith("1/")) else 1
        else:
            p = None
        edges.append((u, v, g, integ, p, eff))
    t = TemporalCausalGraph.from_edges(edges)
    t.add_parameter("Hpump", "e_H", 1)
    t.add_parameter("Rleak_up", "f_lup", -1)
    for m, n in {"T1": "T_th", "T2": "T_b", "P1": "P1", "P2": "P2"}.items():
        t.add_measurement(m, n)
    return t


def test_bond_graph_matches_hand_list_hybrid():
    """The bond-graph TCG with only Chose_lo fast and the expansion coupling is the hybrid
    TCG of docs/cooling_model.md sections 9 and 10: every fault's signatures at T1 T2 P1 P2
    agree."""
    ours = tl.cooling_model(fast=("Chose_lo",), expansion=True, lag=False, negligible=())
    hand = hand_tcg()
    params = sorted(set(hand.params()) & set(ours.params()))
    assert len(params) >= 11
    for f in [tl.Fault(p, d) for p in params for d in "+-"]:
        a = {m: str(s) for m, s in tl.predict_signatures(ours, f, 3).items()}
        b = {m: str(s) for m, s in tl.predict_signatures(hand, f, 3).items()}
        assert a == b, f


def test_parameters_measurements_and_fast_elements():
    t = tl.cooling_model()
    assert sorted(t.measurements) == ["P1", "P2", "T1", "T2"]
    # default faults: the paper's components (Sec. III); Ipump is fast
    assert set(t.params()) == set(PAPER_FAULTS) - {"Ipump"}
    assert set(PAPER_FAULTS) == set(FAULT_PARAMETERS) - {"Crad", "Rleak_up"}
    assert set(tl.cooling_model(faults="all").params()) == set(FAULT_PARAMETERS) - {"Ipump"}
    assert t.fast_params() == {"Ipump": "Ipump"}  # Chose_lo carries no fault parameter
    fast = sorted(k for k, tau in TIME_CONSTANTS.items() if tau < 0.02)
    assert fast == ["Chose_lo", "Ipump"]
    # Ipump/R_E = 1.1e6 / (2*6.85e10*0.53e-3 + 1.5e7) = 12.6 ms, Irad_out/Rrad = 94 ms
    assert TIME_CONSTANTS["Ipump"] == pytest.approx(0.0126, abs=2e-4)
    assert TIME_CONSTANTS["Irad_out"] == pytest.approx(0.0943, abs=1e-3)
    t.check()
    assert set(tl.cooling_model(fast=(), faults="all").params()) == set(FAULT_PARAMETERS)
    assert sorted(tl.cooling_model(lag=True).measurements.values()) == ["P1", "P2", "T1m", "T2m"]
    with pytest.raises(ValueError, match="faults"):
        tl.cooling_model(faults=["Nope"])
    with pytest.raises(ValueError, match="fast"):
        tl.cooling_model(fast="some")


def jumps(tcg, fault):
    return {m: s.jump for m, s in tl.predict_signatures(tcg, fault, 2).items()}


def test_which_variant_lets_the_large_leak_jump():
    """Full causality: neither pressure jumps under Rleak- (Chose_lo integrates the leak
    flow).  Hybrid 4.2 (Chose_lo fast): P2 jumps, P1 does not (its paths cross Ipump's dt
    edge).  Default (Chose_lo and Ipump fast): both jump, as the monitor sees."""
    assert not any(jumps(tl.cooling_model(fast=()), "Rleak-").values())
    j = jumps(tl.cooling_model(fast=("Chose_lo",)), "Rleak-")
    assert j["P2"] and not j["P1"]
    j = jumps(tl.cooling_model(), "Rleak-")
    assert j == {"P1": True, "P2": True, "T1": False, "T2": False}


def test_thermocouple_lag_adds_one_order():
    a = tl.predict_signatures(tl.cooling_model(lag=False), "Rleak-", 3)
    b = tl.predict_signatures(tl.cooling_model(lag=True), "Rleak-", 3)
    assert str(a["T2"])[:3] == "0+-" and str(b["T2"])[:3] == "00+"
    assert str(a["P2"]) == str(b["P2"])


REF = Path(__file__).parent / "reference" / "first_deviations.csv"

#: (fault, sensor) -> why the earliest simulated deviation has the other sign.
EXPLAINED = {
    # T1 = housing temperature.  The default model drops the coupling Q_e -> q_adv_th
    # (gain rho*cp*(T_b - T_th), T_b - T_th = 0.17 K: negligible, cooling.NEGLIGIBLE_DELTA_T),
    # so the flow-reducing faults predict the order-2 warming via T_b at T1 (the 3 s
    # lag adds an order).  Under the two largest flow drops (pump at half speed,
    # thermostat nearly closed) the dropped coupling does win the first 0.01 K: the
    # noise-free housing first cools.  These are the price of the default.
    ("Hpump-", "T1"): "large flow drop: the dropped Q_e -> q_adv_th coupling wins at first",
    ("Rthermo+", "T1"): "same as Hpump- at T1",
    # radiator leak: the warm-up comes from the core uncovering (the 'wet' mode switch
    # of docs/cooling_model.md section 12), not in the nominal TCG
    ("Rleak_rad-", "T2"): "mode switch (core uncovering) outside the nominal TCG",
    # Rrad+ at P1: the order-1 path (less radiator outflow -> less pump flow -> lower
    # drop over the small upper-hose resistance) is weak; the air-pocket pressure rise
    # (order 2) dominates within the first 20 ms sample
    ("Rrad+", "P1"): "weak order-1 path through Rhose_up, order-2 air-pocket rise wins",
    # Irad_out+ at P1: the model has Ipump instantaneous, so Q_e follows the P2 drop at
    # once and P1 falls over Rhose_up; in the plant Q_e lags 12 ms while the top tank
    # fills, and P1 first rises by 0.8 kPa
    ("Irad_out+", "P1"): "Ipump taken as instantaneous; in the plant the top tank wins",
}


def _sign_mismatches(default: TemporalCausalGraph, full: TemporalCausalGraph
                     ) -> tuple[set[tuple[str, str]], int]:
    """(fault, sensor) pairs whose testbed first-deviation sign (REF) differs from the
    lowest-order definite prediction, and how many pairs had one; faults outside
    ``default`` (fast elements) are predicted with ``full``."""
    mismatches, checked = set(), 0
    for r in pd.read_csv(REF, dtype={"sign": str}).itertuples():
        if r.sign == "0":
            continue
        tcg = default if r.fault.rstrip("+-") in default.params() else full
        sig = tl.predict_signatures(tcg, r.fault, 3)[r.sensor]
        first = next((s.value for s in sig.orders if s.value != "0"), None)
        if first in (None, "."):
            continue
        checked += 1
        if first != r.sign:
            mismatches.add((r.fault, r.sensor))
    return mismatches, checked


@pytest.mark.skipif(not REF.exists(), reason="testbed reference not committed yet")
def test_physics_first_deviation_signs():
    """For every testbed fault the sign of the earliest noise-free deviation at each sensor
    matches the lowest-order definite prediction of the default model with the extended
    fault set, except the explained cases (EXPLAINED); Ipump is fast in the default model
    and is checked on the full-causality model; sensors that never leave the tolerance
    are not checked."""
    assert set(pd.read_csv(REF, dtype={"sign": str}).columns) >= {
        "scenario", "fault", "sensor", "sign"}
    mismatches, checked = _sign_mismatches(tl.cooling_model(faults="all"),
                                           tl.cooling_model(fast=(), faults="all"))
    assert checked >= 35
    assert mismatches == set(EXPLAINED)
    # the fan failure's pressure sign comes from the expansion coupling
    sig = tl.predict_signatures(tl.cooling_model(), "Grad-", 3)["P2"]
    assert sig.first_nonzero()[1].value == "+"


def test_physics_first_deviation_signs_robust_model():
    """The robust model (unknown-sign couplings, quick elements) removes four of the five
    disagreements: T1 under the large flow drops and P1 under the radiator-side faults
    become unknown.  Left: Rleak_rad- at T2 (a mode switch, order 3: beyond the
    pipeline's order 2)."""
    from transcend_lab.pipeline import ROBUST

    default = ROBUST.model(faults="all")
    mismatches, _ = _sign_mismatches(default, ROBUST.model(fast=(), faults="all"))
    assert mismatches == {("Rleak_rad-", "T2")}
    assert str(tl.predict_signatures(default, "Rleak_rad-", 2)["T2"]) == "000"


def test_negligible_coupling_is_the_housing_advection():
    """The gain of a flow -> advection edge is rho*cp*dT.  From the testbed plant's own
    steady state (independent of the model's constants): T_b - T_th = 0.17 K, far below
    the 0.5 K bound, the other two differences 3.4-3.6 K."""
    from transcend_lab.model import cooling
    from transcend_lab.systems.cooling.testbed import PlantParams, steady_state
    out = steady_state(PlantParams()).outputs
    assert abs(out["T2"] - out["T1"]) == pytest.approx(0.166, abs=0.02)
    assert abs(out["T_r"] - out["T2"]) > 3 and abs(out["T1"] - out["T_r"]) > 3
    assert cooling.NEGLIGIBLE_COUPLINGS == (("Q_e", "q_adv_th"),)
    for key, dt in cooling.COUPLING_DELTA_T.items():
        assert (abs(dt) < cooling.NEGLIGIBLE_DELTA_T) == (key == ("Q_e", "q_adv_th"))


def test_negligible_coupling_changes_the_t1_prediction():
    """Rhose_lo+ lowers Q_e.  Kept (no lag), Q_e -> q_adv_th (+1) -> T_th (dt) gives T1 '-'
    at order 1.  Dropped, only Q_e -> q_adv_b (-1) -> T_b (dt) -> q_adv_th (+1) -> T_th (dt)
    remains: '+' at order 2; with the 3 s lag one order later.  As an unknown-sign edge it
    gives '.' at order 1 (never refutes)."""
    def t1(**kw):
        return str(tl.predict_signatures(tl.cooling_model(**kw), "Rhose_lo+", 3)["T1"])
    assert t1(lag=False, negligible=())[:2] == "0-"
    assert t1(lag=False)[:3] == "00+"
    assert t1() == "000+"
    assert t1(lag=False, negligible_as="unknown")[:2] == "0."


def test_cooling_model_bad_options():
    with pytest.raises(ValueError, match="negligible"):
        tl.cooling_model(negligible=[("Q_e", "nope")])
    with pytest.raises(ValueError, match="negligible"):
        tl.cooling_model(negligible="none")
    with pytest.raises(ValueError, match="negligible_as"):
        tl.cooling_model(negligible_as="ignore")
    with pytest.raises(ValueError, match="expansion"):
        tl.cooling_model(expansion=("T_m",))
    with pytest.raises(ValueError, match="expansion"):
        tl.cooling_model(expansion="median")


def test_mean_expansion_node_sees_only_boundary_heat():
    """Hand derivation (docs/cooling_model.md sections 3 and 4).
    With H = rho*cp*(V_b T_b + V_th T_th +
    V_r T_r), dH/dt = q_j + q_adv_b - (q_thl - q_adv_th) + q_adv_r - q_rej, and
    q_adv_b + q_adv_th + q_adv_r = rho*cp*[Q_e (T_r - T_b) + Q_e (T_b - T_th)
    + Q_e (T_th - T_r)] = 0.  So T_bar = H/(rho*cp*V) has exactly three integrating
    in-edges: q_j (+, metal -> block coolant), f_Gth (-, housing loss q_thl), f_Grad
    (-, radiator rejection q_rej), none from advection or flows, and one instantaneous
    out-edge to the air pocket P_top (+: expansion compresses the air).  No coolant
    temperature T_b/T_th/T_r feeds P_top directly."""
    t = tl.cooling_model()
    g = t.graph
    ins = {u: (g.edges[u, "T_bar"]["gain"], g.edges[u, "T_bar"]["integrating"])
           for u in g.predecessors("T_bar")}
    assert ins == {"q_j": (1, True), "f_Gth": (-1, True), "f_Grad": (-1, True)}
    assert list(g.successors("T_bar")) == ["P_top"]
    assert g.edges["T_bar", "P_top"]["gain"] == 1
    assert not g.edges["T_bar", "P_top"]["integrating"]
    assert not {"T_b", "T_th", "T_r", "Q_e", "Q_uh"} & set(g.predecessors("P_top"))
    # the same holds without the lag and with every coupling kept
    t2 = tl.cooling_model(lag=False, negligible=())
    assert set(t2.graph.predecessors("T_bar")) == {"q_j", "f_Gth", "f_Grad"}


def test_fan_failure_raises_both_pressures_at_order_1():
    """Grad- (fan failure): q_rej falls at order 0 (conductance edge T_r -> f_Grad, effect
    +1); f_Grad -> T_bar (-1, dt) makes T_bar rise at order 1; T_bar -> P_top -> P1 and
    P2 (+1, +1, instantaneous with Chose_lo and Ipump fast) gives '0+' on both pressures.
    Without expansion the pressures see nothing before order 3 (via T_r -> advection ->
    T_wax -> Rthermo), and the separate-edge variant reaches P_top from T_r at order 1 too."""
    sig = tl.predict_signatures(tl.cooling_model(), "Grad-", 3)
    assert str(sig["P1"])[:2] == "0+"
    assert str(sig["P2"])[:2] == "0+"
    none = tl.predict_signatures(tl.cooling_model(expansion=False), "Grad-", 3)
    assert str(none["P2"])[:2] == "00"


def test_mean_expansion_keeps_flow_faults_definite():
    """The spurious '.' of the separate edges: Rhose_up- raises Q_e (order 0), which cools
    T_b (q_adv_b gain -1: T_r < T_b) and warms T_r (q_adv_r gain +1) at order 1, so
    T_b -> P_top and T_r -> P_top give opposite signs at order 1 of P1/P2.  Through T_bar
    the advection cancels and the first two orders are the hydraulic ones: '-+'."""
    sep = tl.predict_signatures(tl.cooling_model(expansion=True), "Rhose_up-", 2)
    mean = tl.predict_signatures(tl.cooling_model(), "Rhose_up-", 2)
    assert str(sep["P2"])[:2] == "-."
    assert str(mean["P2"])[:2] == "-+"


def test_the_tcg_is_the_one_of_the_reference_file():
    """tests/reference/cooling_tcg.json holds the edges, node parameters and measurements
    of four variants of the cooling model as built before the bond graph became data and
    ``to_tcg`` was split into its steps; the rebuilt model must give the same graph."""
    import json
    from pathlib import Path

    ref = json.loads((Path(__file__).parent / "reference" / "cooling_tcg.json").read_text())
    variants = {"default": {}, "full_causality": {"fast": ()}, "all_faults": {"faults": "all"},
                "no_lag_expansion_true": {"lag": False, "expansion": True}}
    for name, kw in variants.items():
        t = tl.cooling_model(**kw)
        assert [list(e) for e in t.edge_list()] == ref[name]["edges"], name
        assert sorted([i.param, i.node, i.effect] for i in t.all_injections()
                      if i.edge is None) == ref[name]["node_parameters"], name
        assert dict(sorted(t.measurements.items())) == ref[name]["measurements"], name
        assert t.fast_params() == ref[name]["fast_params"], name


# ------------------------------------------------- the inertance's unresolved direction


def test_ringing_half_period_is_computed_from_the_plant():
    """The lower-hose mode of C_lh with I_ro and I_e: 35 ms at the nominal point, and it
    scales as sqrt(I C) (both inertances and the compliance x 4: twice as long)."""
    from dataclasses import replace

    from transcend_lab.systems.cooling.constants import PlantParams
    from transcend_lab.systems.cooling.model import MEDIAN_REACH, ringing_half_periods

    nominal = ringing_half_periods()
    assert nominal["Irad_out"] == pytest.approx(0.035, abs=5e-4)
    p = PlantParams()
    slow = ringing_half_periods(replace(p, I_ro=4 * p.I_ro, I_e=4 * p.I_e, C_lh=4 * p.C_lh))
    assert slow["Irad_out"] == pytest.approx(4 * nominal["Irad_out"], rel=0.15)
    assert MEDIAN_REACH == pytest.approx(0.06)  # 3 of the 5 median samples at 50 Hz


def test_robust_model_leaves_the_inertance_direction_open():
    from transcend_lab.pipeline import PAPER, ROBUST

    assert ROBUST.model().unresolved_params() == ("Irad_out",)
    assert PAPER.model().unresolved_params() == ()
    assert tl.cooling_model(ringing_resolution=0.01).unresolved_params() == ()
    sig = tl.predict_signatures(ROBUST.model(), "Irad_out+", 3)
    assert str(sig["P2"]) == "...." and str(sig["T1"])[:2] == "00"
    assert sig == tl.predict_signatures(ROBUST.model(), "Irad_out-", 3)
    with pytest.raises(ValueError, match="ringing_resolution"):
        tl.cooling_model(ringing_resolution=0.0)


def test_the_median_filtered_inertance_response_has_no_fixed_sign():
    """Why the direction is open: on the +-20 % plants the step of I_ro (x 1.75,
    noise-free) rings P2 with a half-period below the median filter's reach; after the
    filter, the largest deviation of P2 in the first 0.3 s is a rise on some plants and a
    fall on others, while the model (before the ringing was considered) predicted a fall."""
    import numpy as np
    from scipy.signal import medfilt

    from transcend_lab.lab.evaluation.grid import plant_draw
    from transcend_lab.systems.cooling.testbed.scenarios import simulate

    signs = set()
    for draw in range(10):
        rec = simulate("radiator_outflow_inertia", seed=0, noise_scale=0.0, fault_time=5.0,
                       duration=6.0, fault_size=1.75, **plant_draw(draw, 0.2))
        p2 = rec.frame["P2"].to_numpy()
        k = int(np.searchsorted(rec.time, 5.0))
        dev = medfilt(p2, 5)[k:k + 15] - p2[k - 1]
        signs.add(int(np.sign(dev[np.argmax(np.abs(dev))])))
    assert signs == {-1, 1}
