"""Plant: nominal steady state from first principles and the no-drift property."""

from __future__ import annotations

import numpy as np
import pytest

from transcend_lab.systems.cooling.testbed import plant_trajectory, simulate
from transcend_lab.systems.cooling.testbed.plant import PlantParams, rhs, steady_state


@pytest.fixture(scope="module")
def ss():
    return steady_state(PlantParams())


def test_nominal_ranges(ss):
    o = ss.outputs
    for k in ("P1", "P2"):
        assert 170.0 <= o[k] <= 195.0, (k, o[k])
    for k in ("T1", "T2"):
        assert 85.0 <= o[k] <= 95.0, (k, o[k])
    # T2 (upstream of the thermostat, hottest coolant) above T1
    assert o["T2"] > o["T1"]


def test_steady_state_balances_by_hand(ss):
    p = PlantParams()
    Q, _, q_top, p2, T_m, T_b, T_th, T_r, T_wax = ss.state
    # energy: Qin leaves through radiator, block surface and housing
    G = p.G_rad0
    out = G * (T_r - p.T_amb) + p.Gme * (T_m - p.T_amb) + p.Gth * (T_th - p.T_amb)
    assert out == pytest.approx(p.Qin, rel=1e-6)
    # radiator: advected heat equals rejected heat
    rc = p.rho * p.cp
    assert rc * Q * (T_th - T_r) == pytest.approx(G * (T_r - p.T_amb), rel=1e-6)
    # loop: pump head equals the sum of the quadratic losses, x from the wax law
    x = (T_wax - p.T_open) / (p.T_full - p.T_open)
    head = p.H0 - p.R_pump * Q
    loss = (p.k_hlo + p.k_block + p.k_th_open / x**2 + p.k_uh + p.k_rad) * Q**2
    assert head == pytest.approx(loss, rel=1e-6)
    # coolant inventory as filled cold
    assert q_top + p.C_lh * p2 == pytest.approx(0.0, abs=1e-12)
    # gas law in the air pocket
    Vb, Vt, Vr = p.V_b, p.V_th, p.V_r
    tbar = (Vb * T_b + Vt * T_th + Vr * T_r) / (Vb + Vt + Vr)
    V_air = p.V_air_cold - q_top - p.beta * p.V_sys * (tbar - p.T_fill)
    assert ss.outputs["P_top"] == pytest.approx(101.3 * p.V_air_cold / V_air, rel=1e-9)
    np.testing.assert_allclose(rhs(0.0, ss.state, p)[4:], 0.0, atol=1e-9)


def test_nominal_run_does_not_drift():
    clean = plant_trajectory("nominal", duration=120.0)
    for k, tol in (("T1", 1e-3), ("T2", 1e-3), ("P1", 1e-2), ("P2", 1e-2)):
        y = clean[k].to_numpy()
        assert np.ptp(y) < tol, (k, np.ptp(y))
    rec = simulate("nominal", seed=3, duration=120.0)
    f = rec.frame
    sigma = {"T1": 0.1, "T2": 0.1, "P1": 0.3, "P2": 0.3}
    for k in rec.signals:
        y = f[k].to_numpy()
        blocks = np.median(y[:6000].reshape(12, -1), axis=1)  # 10 s blocks, robust to spikes
        assert np.ptp(blocks) < sigma[k], (k, blocks)
        lo, hi = ((85, 95) if k[0] == "T" else (170, 195))
        assert lo <= blocks.min() and blocks.max() <= hi


def test_lsoda_agrees_with_brute_force_radau(monkeypatch):
    """The fast integrator against Radau with 2 ms steps (docs/cooling_model.md section 8)."""
    import scipy.integrate as si

    from transcend_lab.systems.cooling.testbed import plant as P
    from transcend_lab.systems.cooling.testbed.plant import FaultEvent, leak_area

    p = PlantParams()
    ev = (FaultEvent("a_leak", leak_area(8.0), 2.0, 0.1), FaultEvent("a_leak", 0.0, 5.0, 0.1))
    fast = P.simulate_plant(p, ev, 8.0)
    orig = si.solve_ivp

    def radau(f, span, y0, method=None, rtol=None, atol=None, **kw):
        return orig(f, span, y0, method="Radau", rtol=1e-9, atol=1e-12, max_step=0.002, **kw)

    monkeypatch.setattr(P, "solve_ivp", radau)
    ref = P.simulate_plant(p, ev, 8.0)
    for k, tol in (("T1", 1e-4), ("T2", 1e-4), ("P1", 1e-2), ("P2", 1e-2)):
        assert np.max(np.abs(fast[k] - ref[k])) < tol, k


def test_steady_state_of_strongly_perturbed_plants():
    """Every parameter off by up to 20 % (the evaluation sweep's mismatch): the steady
    state is found (fsolve from the nominal point, else continuation), it balances, and a
    plant that needs no continuation gives the same point either way."""
    from dataclasses import fields, replace

    from transcend_lab.systems.cooling.testbed import plant as P

    rng = np.random.default_rng(7)
    fixed = {"s_fan", "s_pump", "x_stuck", "a_leak", "a_leak_rad", "p_atm", "T_amb", "T_open",
             "T_full", "T_fill", "z_P1", "z_P2"}
    p0 = PlantParams()
    for _ in range(40):
        p = replace(p0, **{f.name: getattr(p0, f.name) * rng.uniform(0.8, 1.2)
                           for f in fields(PlantParams) if f.name not in fixed})
        ss = steady_state(p)
        r = np.array(rhs(0.0, ss.state, p))
        assert np.max(np.abs(r[4:])) < 1e-6 and abs(r[0]) < 1e-6 and abs(r[1]) < 1e-6
    direct = P._solve_steady(p0, 0.0, P._GUESS)
    assert np.allclose(P._continuation(p0, 0.0), direct, rtol=1e-8, atol=1e-10)


def test_a_plant_above_the_cap_pressure_starts_vented_and_steady() -> None:
    # draw 3 of the evaluation (+-20 %) is too hot for its cap at the cold-fill inventory:
    # without the vented steady state its pressures fell by 100 kPa in the first 2 s,
    # inside the nominal window
    from dataclasses import replace

    from transcend_lab.lab.evaluation.grid import plant_draw
    from transcend_lab.systems.cooling.constants import SENSORS
    from transcend_lab.systems.cooling.testbed import PlantParams, simulate, steady_state

    draw = plant_draw(3, 0.2)
    plant = replace(PlantParams(), **draw)
    ss = steady_state(plant)
    assert ss.outputs["vented_L"] > 0.05
    assert ss.outputs["P_top"] * 1e3 - plant.p_atm == pytest.approx(plant.P_cap, abs=2.0)
    rec = simulate("nominal", seed=0, noise_scale=0.0, duration=30.0, **draw)
    for s in SENSORS:
        assert np.ptp(rec.frame[s.name].to_numpy()) < 0.01 * s.sigma, s.name
    assert steady_state().outputs["vented_L"] == 0.0  # the nominal plant's cap stays shut


@pytest.mark.parametrize("field, v1", [("k_rad", 3.0e8), ("s_pump", 0.7), ("a_leak", 2e-6),
                                       ("x_stuck", 0.2)])
def test_a_ramp_of_the_right_hand_side_runs_between_its_two_plants(ss, field, v1) -> None:
    """``rhs_for(p, ramp)``: the plant before the ramp at its start, the plant after it at
    its end, and at its middle the plant with the field half-way (every rampable kind:
    a resistance, the pump, a leak, the thermostat)."""
    from dataclasses import replace

    from transcend_lab.systems.cooling.testbed.plant import rhs_for

    p = PlantParams()
    v0 = 0.6 if field == "x_stuck" else getattr(p, field)
    y = ss.state + np.array([1e-5, -1e-5, 1e-5, 300.0, 0.2, -0.1, 0.3, -0.2, 0.1])
    f = rhs_for(p, (field, v0, v1, 2.0, 6.0))
    for t, v in ((0.0, v0), (2.0, v0), (4.0, 0.5 * (v0 + v1)), (6.0, v1), (9.0, v1)):
        ref = rhs(t, y, replace(p, **{field: v}))
        assert np.allclose(f(t, y), ref, rtol=1e-12, atol=0.0), (field, t)
    assert not np.allclose(f(0.0, y), f(9.0, y))


def test_only_the_rampable_fields_ramp() -> None:
    from transcend_lab.systems.cooling.testbed.plant import rhs_for

    with pytest.raises(ValueError, match="'I_e' cannot be ramped"):
        rhs_for(PlantParams(), ("I_e", 1.0, 2.0, 0.0, 1.0))
