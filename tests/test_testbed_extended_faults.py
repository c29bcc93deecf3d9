"""The plant's upper-hose leak (Rleak_up) and air-pocket compliance (Crad) faults.

Both are in the diagnosis model's extended fault set (``faults='all'``, the model
``cooling_all``); the testbed simulates them (docs/cooling_model.md sections 2 and 8).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import transcend_lab as tl
from transcend_lab.lab.cli import main
from transcend_lab.systems.cooling.constants import G, PlantParams, leak_area
from transcend_lab.systems.cooling.testbed.plant import (
    FaultEvent,
    _orifice,
    _upper_leak,
    outputs,
    rhs_for,
    simulate_plant,
    steady_state,
)

P = PlantParams()


def test_the_upper_leak_solves_its_loop_with_p1():
    ss = steady_state(P)
    Q_e = ss.state[0]
    P_top = ss.outputs["P_top"] * 1e3 - P.p_atm
    g_z1 = P.rho * G * P.z_P1
    for d in (0.1, 1.0, 8.0, 30.0):
        a = leak_area(d)
        f, P1 = _upper_leak(a, P_top, Q_e, P.k_uh, P.rho, g_z1)
        q = Q_e - f
        assert P1 == pytest.approx(P_top + P.k_uh * q * abs(q), rel=1e-12, abs=1e-9)
        assert f == pytest.approx(_orifice(a, P1 - g_z1, P.rho), rel=1e-9)
        assert f > 0.0
    # a 30 mm hole takes more than the pump delivers: the upper hose flows backwards
    assert _upper_leak(leak_area(30.0), P_top, Q_e, P.k_uh, P.rho, g_z1)[0] > Q_e
    # near the atmosphere (the regularised orifice) the root is still found
    for gauge in (-500.0, 0.0, 150.0, 2000.0):
        f, P1 = _upper_leak(leak_area(30.0), gauge, Q_e, P.k_uh, P.rho, g_z1)
        q = Q_e - f
        assert P1 == pytest.approx(gauge + P.k_uh * q * abs(q), abs=1e-6)
        assert f == pytest.approx(_orifice(leak_area(30.0), P1 - g_z1, P.rho), rel=1e-9)


def test_the_upper_leak_loses_exactly_what_flows_out_of_the_hole():
    a = leak_area(3.0)
    df = simulate_plant(P, (FaultEvent("a_leak_up", a, 1.0),), 20.0, 0.02)
    pp = replace(P, a_leak_up=a)
    g_z1 = P.rho * G * P.z_P1
    f = []
    for row in df[["Q_e", "Q_ro", "q_top", "p2", "T_m", "T_b", "T_th", "T_r", "T_wax"]]\
            .to_numpy()[50:]:
        o = outputs(row, pp)
        P_top = float(o["P_top"]) * 1e3 - P.p_atm
        f.append(_upper_leak(a, P_top, row[0], P.k_uh, P.rho, g_z1)[0])
    lost = np.trapezoid(f, dx=0.02)
    inventory = df["q_top"].to_numpy() + P.C_lh * df["p2"].to_numpy()
    assert inventory[50] - inventory[-1] == pytest.approx(lost, rel=2e-3)
    # the pressures drain towards the atmosphere and the hose reads it
    assert df["P1"].iloc[-1] < df["P1"].iloc[0] - 40.0


def test_the_upper_leak_is_a_steady_state_only_when_shut():
    with pytest.raises(ValueError, match="a_leak_up"):
        steady_state(replace(P, a_leak_up=leak_area(1.0)))


def test_an_air_charge_loss_keeps_the_stored_coolant_and_obeys_the_gas_law():
    df = simulate_plant(P, (FaultEvent("c_air", 1.25, 1.0, 2.0),), 10.0, 0.02)
    before, after = df.iloc[49], df.iloc[-1]
    # a capacitance change conserves the stored volume: no coolant leaves the loop (the
    # lower hose's wall gives back what its lower pressure no longer holds)
    inventory = df["q_top"] + P.C_lh * df["p2"]
    assert np.ptp(inventory.to_numpy()) < 1e-9                                # m^3
    # isothermal pocket: P_top c_air V_air = p_atm V_air_cold before and after
    for row, c in ((before, 1.0), (after, 1.25)):
        assert row["P_top"] * 1e3 * c * row["V_air_L"] * 1e-3 == pytest.approx(
            P.p_atm * P.V_air_cold, rel=1e-9)
    assert after["P_top"] == pytest.approx(before["P_top"] / 1.25, rel=0.01)
    # nothing thermal or hydraulic changes but the pressure level
    assert abs(after["T1"] - before["T1"]) < 0.01 and abs(after["Q_lps"] - before["Q_lps"]) < 2e-3


def test_c_air_one_is_the_plant_as_before():
    y = steady_state(P).state
    assert max(abs(d) for d in rhs_for(replace(P, c_air=1.0))(0.0, y)) < 1e-9
    o = outputs(y, P)
    assert float(o["P_top"]) == pytest.approx(P.p_atm * P.V_air_cold
                                              / (float(o["V_air_L"]) * 1e-3) / 1e3)


@pytest.mark.parametrize("scenario, true", [("upper_hose_leak", "Rleak_up-"),
                                            ("air_charge_loss", "Crad+")])
def test_cooling_all_diagnoses_and_identifies_the_extended_faults(scenario, true):
    rec = tl.testbed.simulate(scenario, seed=0, duration=30.0)
    with pytest.warns(UserWarning, match="cooling_all"):
        paper_set = tl.diagnose(rec, identify=False)
    assert true not in map(str, paper_set.candidates)       # not in the paper's fault set
    res = tl.diagnose(rec, model="cooling_all")
    assert true in map(str, res.candidates)
    top = res.identification[0]
    assert top["fault"] == true and not top["rejected"]
    size = tl.testbed.SCENARIOS[scenario].size
    assert top["size_estimate"] == pytest.approx(size, rel=0.05)
    lo, hi = top["size_interval"]
    assert lo <= size <= hi


def test_the_cli_takes_cooling_all(tmp_path, capsys):
    path = tmp_path / "uhl.csv"
    tl.testbed.simulate("upper_hose_leak", seed=1, duration=30.0).to_csv(path)
    assert main(["diagnose", str(path), "--model", "cooling_all", "--json"]) == 0
    import json

    doc = json.loads(capsys.readouterr().out)
    assert "Rleak_up-" in doc["candidates"]
    assert doc["identification"][0]["fault"] == "Rleak_up-"
    assert math.isclose(doc["identification"][0]["diameter_mm"], 3.0, rel_tol=0.05)
    with pytest.raises(ValueError, match="built in Python"):
        tl.load_model("cooling_all")


def test_every_fault_parameter_has_a_scenario_that_changes_it_in_the_plant():
    # DESIGN's contract: one testbed scenario per fault of the cooling system's parameter
    # names, each injecting a change of that parameter's plant field
    from transcend_lab.systems.cooling.constants import FAULT_PARAMETERS

    by_param = {tl.Fault.parse(s.fault).param for s in tl.testbed.SCENARIOS.values() if s.fault}
    assert by_param == set(FAULT_PARAMETERS)
    assert all(fp.field is not None for fp in FAULT_PARAMETERS.values())


def test_the_upper_leak_root_is_found_at_extreme_states():
    # Newton, and Brent's method where Newton does not settle (a 30 mm hole behind a
    # twenty-fold upper-hose resistance, near the atmosphere)
    Q_e = steady_state(P).state[0]
    g_z1 = P.rho * G * P.z_P1
    for k_uh in (P.k_uh, 20 * P.k_uh, 100 * P.k_uh):
        for P_top in np.linspace(-20e3, 100e3, 25):
            for q_e in (0.0, 0.1 * Q_e, Q_e, 2 * Q_e):
                f, P1 = _upper_leak(leak_area(30.0), P_top, q_e, k_uh, P.rho, g_z1)
                q = q_e - f
                assert abs(P1 - P_top - k_uh * q * abs(q)) < 1e-5


def test_a_hole_wider_than_the_pumps_flow_keeps_the_housing_between_its_sources():
    # 30 mm takes more than the pump delivers: the upper hose flows back from the radiator
    df = simulate_plant(P, (FaultEvent("a_leak_up", leak_area(30.0), 1.0),), 4.0, 0.02)
    assert df["P1"].min() > 90.0 and np.isfinite(df.to_numpy()).all()
    lo = np.minimum(df["T_b"], df["T_r"]) - 1e-6
    hi = np.maximum(df["T_b"], df["T_r"]) + 1e-6
    assert ((df["T_th"] >= lo - 0.2) & (df["T_th"] <= hi + 0.2)).all()


@pytest.mark.parametrize("scenario, kwargs, match", [
    ("air_charge_loss", {"fault_size": 2.0}, "venting stops at the atmosphere"),
    ("air_charge_loss", {"fault_size": 0.9}, "needs a factor > 1"),
    ("air_charge_loss", {"c_air": 0.0}, "c_air: expected > 0"),
    ("upper_hose_leak", {"fault_size": 50.0}, "hoses' bore"),
    ("upper_hose_leak", {"fault_size": -1.0}, "expected >= 0"),
])
def test_sizes_the_plant_cannot_take_are_refused(scenario, kwargs, match):
    with pytest.raises(ValueError, match=match):
        tl.testbed.simulate(scenario, duration=12.0, **kwargs)
