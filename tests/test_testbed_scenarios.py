"""Scenarios: the paper's leak experiments, the fault table, bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from transcend_lab import testbed
from transcend_lab.core.recording import read_csv
from transcend_lab.core.symbols import Fault
from transcend_lab.systems.cooling.testbed import (
    SCENARIOS,
    first_deviation_table,
    plant_trajectory,
    simulate,
)

ROOT = Path(__file__).resolve().parent.parent
T_F = 10.0
DT = 0.02


def _at(rec, name, t):
    return float(rec.frame[name].to_numpy()[int(round(t / DT))])


@pytest.fixture(scope="module")
def large():
    return simulate("large_leak", noise_scale=0.0)


@pytest.fixture(scope="module")
def small():
    return simulate("small_leak", noise_scale=0.0)


def test_scenario_names_and_faults():
    required = {"Rleak_rad-", "Rrad+", "Rthermo+", "Rthermo-", "Hpump-", "Rhose_up+",
                "Rhose_lo+", "Rblock+", "Grad-", "Irad_out+"}
    faults = {s.fault for s in SCENARIOS.values()}
    assert required <= faults
    assert {"nominal", "large_leak", "small_leak"} <= set(SCENARIOS)
    design7 = {"Rleak", "Irad_out", "Rrad", "Rleak_rad", "Rthermo", "Hpump", "Rhose_up",
               "Rhose_lo", "Rblock", "Rleak_up", "Grad", "Ipump", "Crad"}
    for s in SCENARIOS.values():
        if s.fault is not None:
            assert str(Fault.parse(s.fault)) == s.fault
            assert Fault.parse(s.fault).param in design7
            assert 0.0 < s.time < s.duration
            assert 60.0 <= s.duration <= 120.0


def test_large_leak(large):
    p2_0 = _at(large, "P2", T_F - DT)
    # the gate valve: at least 30 kPa within 1 s of opening
    assert p2_0 - _at(large, "P2", T_F + 1.0) >= 30.0
    # ... visibly abrupt within the first 1 s diagnosis step: > 5 kPa within 0.1 s
    assert p2_0 - _at(large, "P2", T_F + 0.1) > 5.0
    # the valve closes 2 s after opening, before the drain has reached atmospheric
    # pressure: P2 then stays put, above atmospheric and below its level at closing
    # plus the leak flow's pressure drop it no longer carries (a few kPa)
    p_close = _at(large, "P2", T_F + 2.0)
    assert 101.3 < _at(large, "P2", T_F + 20.0) < p_close + 5.0
    assert abs(_at(large, "P2", 59.0) - _at(large, "P2", T_F + 20.0)) < 0.5
    assert p_close < p2_0 - 50.0  # most of the drop happened while the valve was open
    for k in ("T1", "T2"):
        t0 = _at(large, k, T_F - DT)
        assert abs(_at(large, k, T_F + 10.0) - t0) < 1.0
        assert _at(large, k, 59.0) > _at(large, k, T_F + 10.0) + 0.05  # rises afterwards


def test_large_leak_noisy_jump_within_one_step():
    rec = simulate("large_leak", seed=5)
    p2 = rec.frame["P2"].to_numpy()
    pre = np.median(p2[: int(8 / DT)])
    post = np.median(p2[int((T_F + 0.9) / DT): int((T_F + 1.0) / DT)])
    assert pre - post > 30.0


def test_small_leak(small):
    p2 = small.frame["P2"].to_numpy()
    k = int(T_F / DT)
    p2_0 = p2[k - 1]
    assert abs(p2[k + 5] - p2_0) < 1.0  # no step in the first 0.1 s
    seg = p2[int((T_F + 1) / DT): int((T_F + 30) / DT)]
    assert np.all(np.diff(seg) < 0)  # a steady fall
    # rate by hand: f = Cd A sqrt(2 dp / rho) drains the air pocket, dP/dV = P/V
    from transcend_lab.systems.cooling.testbed.plant import PlantParams, leak_area, steady_state
    p = PlantParams()
    o = steady_state(p).outputs
    dp = (p2_0 - 101.3) * 1e3
    f = leak_area(1.5) * math.sqrt(2 * dp / p.rho)
    rate = o["P_top"] / o["V_air_L"] * f * 1e3  # kPa/s
    slope = (p2[int((T_F + 1.5) / DT)] - p2[int((T_F + 0.5) / DT)])
    assert slope == pytest.approx(-rate, rel=0.15)
    for s in ("T1", "T2"):
        y = small.frame[s].to_numpy()
        assert np.max(np.abs(y[k:int((T_F + 30) / DT)] - y[k - 1])) < 0.1


def test_first_deviation_table_matches_reference():
    ref = pd.read_csv(ROOT / "tests" / "reference" / "first_deviations.csv",
                      keep_default_na=False, na_values=[""])
    fresh = first_deviation_table()
    assert list(ref.columns) == ["scenario", "fault", "sensor", "sign", "delay_s", "tolerance"]
    assert ref[["scenario", "fault", "sensor", "sign"]].astype(str).values.tolist() == \
        fresh[["scenario", "fault", "sensor", "sign"]].astype(str).values.tolist()
    np.testing.assert_allclose(ref["delay_s"].to_numpy(float), fresh["delay_s"].to_numpy(float),
                               atol=1e-6)
    np.testing.assert_allclose(ref["tolerance"], fresh["tolerance"])
    n_faults = sum(s.fault is not None for s in SCENARIOS.values())
    assert len(ref) == 4 * n_faults


def test_first_deviation_signs_from_physics():
    tab = first_deviation_table().set_index(["scenario", "sensor"])["sign"]
    # a leak drains the air pocket: both pressures fall
    for sc in ("large_leak", "small_leak", "radiator_leak"):
        assert tab[sc, "P1"] == "-" and tab[sc, "P2"] == "-"
    # more resistance between P1 and P2 (radiator): P1 up, P2 down
    assert (tab["radiator_clog", "P1"], tab["radiator_clog", "P2"]) == ("+", "-")
    # more resistance downstream of P1 in the upper hose: P1 up
    assert tab["upper_hose_blocked", "P1"] == "+"
    # less pump head: the suction side (P2) rises, the outlet side (P1) falls
    assert (tab["pump_slip", "P1"], tab["pump_slip", "P2"]) == ("-", "+")
    # less heat rejection: everything heats up, expansion raises the pressures
    assert all(tab["fan_failure", s] == "+" for s in ("T1", "T2", "P1", "P2"))
    # a thermostat stuck closed: the block heats, the housing downstream cools
    assert (tab["thermostat_stuck_closed", "T2"], tab["thermostat_stuck_closed", "T1"]) == \
        ("+", "-")
    # a hole in the upper hose drains the pocket too; the hot coolant it loses no longer
    # reaches the radiator, which cools, and so does the block it feeds
    assert [tab["upper_hose_leak", s] for s in ("T1", "T2", "P1", "P2")] == ["-"] * 4
    # air lost from the pocket: the pressures fall at once, no flow or heat changes
    assert [tab["air_charge_loss", s] for s in ("T1", "T2", "P1", "P2")] == \
        ["0", "0", "-", "-"]


@pytest.mark.parametrize("kwargs, match", [
    ({"scenario": "no_such_thing"}, "scenario"),
    ({"scenario": "large_leak", "no_such_parameter": 1.0}, "no_such_parameter"),
    ({"scenario": "large_leak", "fault_size": -1.0}, "fault_size"),
    ({"scenario": "radiator_clog", "fault_size": 0.5}, "fault_size"),
    ({"scenario": "large_leak", "fault_time": 61.0}, "fault_time"),
    ({"scenario": "large_leak", "fault_time": -1.0}, "fault_time"),
    ({"scenario": "large_leak", "fault_time": 0.0}, "fault_time"),
    ({"scenario": "nominal", "fault_size": 1.0}, "fault_size"),
    ({"scenario": "large_leak", "noise_scale": -1.0}, "noise_scale"),
    ({"scenario": "large_leak", "k_rad": -1.0}, "k_rad"),
    ({"scenario": "large_leak", "sensors": ("T9",)}, "sensors"),
    ({"scenario": "thermostat_stuck_open", "fault_size": 0.1}, "fault_size"),
])
def test_simulate_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(**kwargs)


def test_seeds_redraw_noise_only():
    a = simulate("small_leak", seed=1)
    b = simulate("small_leak", seed=2)
    c = simulate("small_leak", seed=1)
    assert not np.array_equal(a.frame["P2"], b.frame["P2"])
    pd.testing.assert_frame_equal(a.frame, c.frame)
    d = simulate("small_leak", seed=1, sensors=("P2",))
    assert d.signals == ["P2"]
    np.testing.assert_array_equal(d.frame["P2"], a.frame["P2"])
    # noise statistics in the nominal window: sigma_P and the 84 Pa quantiser
    p1 = a.frame["P1"].to_numpy()[: int(8 / DT)]
    lsb = 345.0 / 4096
    assert np.allclose(np.round(p1 / lsb) * lsb, p1)
    resid = p1 - np.median(p1)
    resid = resid[np.abs(resid) < 3.0]  # drop spikes
    assert np.std(resid) == pytest.approx(0.3, rel=0.2)


def test_plant_override_changes_operating_point():
    hot = simulate("nominal", noise_scale=0.0, duration=20.0, Qin=9000.0)
    base = simulate("nominal", noise_scale=0.0, duration=20.0)
    assert hot.frame["T2"].iloc[0] > base.frame["T2"].iloc[0]
    assert hot.meta["plant_overrides"] == {"Qin": 9000.0}


@pytest.mark.parametrize("name", ["nominal", "large_leak", "small_leak"])
def test_shipped_data_regenerate(name, tmp_path):
    shipped = read_csv(ROOT / "data" / f"{name}.csv")
    fresh = read_csv(testbed.simulate(name, seed=shipped.meta["seed"]).to_csv(
        tmp_path / f"{name}.csv"))
    assert list(shipped.frame.columns) == list(fresh.frame.columns)
    assert shipped.meta == fresh.meta
    np.testing.assert_array_equal(shipped.time, fresh.time)
    # bit-identical on the machine that wrote them; across platforms the last bits of
    # the integrator may differ, which can flip a pressure by one 12-bit count (84 Pa)
    lsb = 345.0 / 4096
    for s in shipped.signals:
        d = np.abs(shipped.frame[s].to_numpy() - fresh.frame[s].to_numpy())
        if s.startswith("T"):
            assert d.max() < 1e-6, s
        else:
            assert d.max() <= lsb * 1.001 and np.count_nonzero(d) <= 5, s


RAMPED = [n for n, s in SCENARIOS.items() if s.ramp >= 1.0]


def test_large_resistance_faults_are_ramped_not_slammed():
    # docs/cooling_model.md section 8: a step of a large R is a water hammer; >= 1 s ramps
    assert set(RAMPED) >= {"radiator_clog", "thermostat_stuck_closed", "thermostat_stuck_open",
                           "pump_slip", "upper_hose_blocked", "lower_hose_blocked",
                           "block_scaled"}
    for name in RAMPED:
        sc = SCENARIOS[name]
        tr = plant_trajectory(name, duration=sc.time + sc.ramp + 2.0)
        k = int(round(sc.time / DT))
        for s in ("P1", "P2"):
            y = tr[s].to_numpy()
            excursion = np.max(np.abs(y[k:] - y[k]))
            # a step puts the whole change (and the hammer's overshoot) into one 20 ms
            # sample; spread over >= 50 samples no single one carries a quarter of it
            step = np.max(np.abs(np.diff(y[k - 1:])))
            assert step < 0.25 * excursion + 0.02 and step < 2.0, (name, s, step, excursion)


def test_thermostat_ramp_moves_the_valve_linearly_and_avoids_the_hammer():
    slam = plant_trajectory("thermostat_stuck_closed", duration=14.0, ramp=0.0)
    ramp = plant_trajectory("thermostat_stuck_closed", duration=14.0)
    k = int(round(T_F / DT))
    # the step version: P2 +27 kPa within one sample (docs/cooling_model.md section 8)
    assert slam["P2"].iloc[k + 1] - slam["P2"].iloc[k] > 15.0
    assert np.max(np.abs(np.diff(ramp["P2"].to_numpy()))) < 2.0
    x = ramp["x"].to_numpy()
    x0 = x[k - 1]
    assert 0.2 < x0 < 0.3
    # linear from the regulated opening to the bleed hole over 1 s
    assert x[k + 25] == pytest.approx(x0 + (0.03 - x0) * 0.5, abs=2e-3)
    assert x[k + 50] == pytest.approx(0.03) and x[-1] == pytest.approx(0.03)


def test_the_nominal_window_of_a_fault_recording_ends_before_the_fault():
    rec = simulate("radiator_leak", duration=12.0)
    assert rec.nominal_window == (0.0, 8.0) and rec.nominal_window[1] < rec.fault["time"]
