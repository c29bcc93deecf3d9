"""An independent simulator of the cooling-system testbed, for the cross-check benchmark.

What it is for
--------------
The package's own testbed and its diagnosis were written together: a check of the
diagnosis on recordings of that testbed cannot find an error the two share (a wrong
sign in an equation, an integrator artefact the monitor has been tuned around, a
noise model that is easier than it looks).  This module is a **second implementation
of the cooling-system physics described in docs/cooling_model.md**, written from that
document alone, without the package's plant code: nothing from ``transcend_lab`` is
imported here, and ``transcend_lab.systems`` was not read to write it.  It has its
own state variables, its own integrator (``scipy.integrate.solve_ivp``, BDF), its own
steady-state solve, its own noise, spike and quantisation model and seeded +-10 %
perturbations of the plant coefficients, so that :mod:`bench.bench_crosscheck` checks
the diagnosis on numerics and plants it was not built with.  It writes recordings in
the documented file format (docs/formats.md sections 1 and 2) and the benchmark reads
them back through the CSV path, so the reader is exercised too.

Where the equations come from (docs/cooling_model.md)
-----------------------------------------------------
* section 1: the loop, the sensor positions (T1 = housing, T2 = block coolant, P1
  between thermostat and upper hose, P2 at the lower-hose node with the leak tee);
* section 2.1: piezometric gauge pressures and the sensor heights ``z_P1``, ``z_P2``;
* section 2.2: mean coolant temperature, air pocket (Boyle, with the compliance
  factor ``c_air`` of the air-charge loss), pump curve, thermostat resistance
  ``k_th_open / x**2``;
* section 2.3: the four hydraulic state equations;
* section 2.4: pressure-cap relief, the lower-hose leak and the hole in the upper hose
  at the P1 tap (orifice law); with the upper-hose flow ``Q_uh = Q_e - f_lup`` of
  sections 2.2-2.3 (P1, top-tank balance) and 3 (radiator advection);
* section 3: the five thermal control volumes with upwind advection, the radiator
  conductance with fan and wetted fraction;
* section 4: thermostat lift from the wax temperature, thermal expansion;
* section 5: the parameter values (the defaults of :class:`PlantCoefficients`);
* section 6: the nominal operating point that :func:`validate_steady_state` compares
  with;
* section 7: sensor lags, white noise, spikes, 12-bit quantisation of the pressures;
* section 8: the faults (plant field, size, ramp) of the scenarios.

Deliberate differences from the package's testbed
-------------------------------------------------
* States: ``[Q_e, Q_ro]`` in L/s, ``q_top`` in L, the volume stored in the lower-hose
  compliance ``v_lh = C_lh p2*`` in L instead of the pressure ``p2*``, then
  ``T_m, T_b, T_th, T_r, T_wax`` in degC, then the four lagged sensor readings
  ``T1m, T2m`` (degC), ``P1m, P2m`` (kPa absolute) as continuous ODE states (the
  package filters the sampled outputs discretely).
* Integrator: ``solve_ivp(method='BDF', rtol=1e-7)``, split at every fault break
  point, ``max_step`` 5 ms from the fault on (50 ms before); the package uses LSODA.
* Steady state: a 3000 s BDF run of the (perturbed) plant, then ``fsolve`` on the
  eight non-inventory states with ``q_top = 0``: the inventory is chosen so that the
  top tank holds its cold-fill volume at the hot operating point (the package keeps
  the cold-fill inventory, ``q_top + C_lh p2* = 0``, and vents at the cap when needed).
* Thermal expansion counts the 1.0 L outside the mixed volumes (heater core) at
  ``T_b``; the package leaves it out of the mean temperature.
* Leak orifice: ``C_d A sqrt(2/rho) dp / sqrt(dp + 20 Pa)``, outflow only (linear
  below about 20 Pa); the package regularises at 200 Pa.  The same law for the hole in
  the upper hose; its algebraic loop (P1 depends on the hole's outflow, which depends
  on P1) is solved by bracketed ``scipy.optimize.brentq`` on the P1 residual, with a
  bracket that follows from the monotonicity of the residual (:func:`_solve_p1`); the
  package uses Newton steps.  Cap relief conductance
  ``G_cap = 1e-7 m^3/(s Pa)`` (never reached at idle either way).
* Scenarios: the fault starts at 15 s (nominal window ``[0, 13]`` s); the large-leak
  valve stays open 3 s, the small-leak one 20 s; the radiator clog is ramped over
  1 s (``radiator_clog``) or 20 s (``radiator_clog_slow``); nominal runs are 60 s.
  ``upper_hose_leak`` (3 mm hole, step) and ``air_charge_loss`` (``c_air`` 1 -> 1.25
  over 2 s) have the package's sizes and ramps.
* Plants: every coefficient in :data:`PERTURBED` is multiplied by its own factor
  drawn uniformly in ``[0.9, 1.1]``, ``T_open`` and ``T_full`` shift together by
  U[-1, 1] K and ``T_amb`` by U[-2, 2] K (seed ``[20240, seed]``).
* Noise: its own streams (seed ``[7331, seed, crc32(scenario)]``), drawn channel by
  channel in the order T1, T2, P1, P2: Gaussian (0.1 K, 0.3 kPa), spikes (p = 0.001,
  2-10 K on the temperatures; p = 0.003, 5-30 kPa on the pressures, random sign),
  then 12-bit quantisation of the pressures over 0-345 kPa with clipping.

Usage::

    frame, meta = simulate("large_leak", seed=0)
    csv_path = write_recording("out/large_leak_s0_50Hz", frame, meta)
"""

from __future__ import annotations

import json
import math
import zlib
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

__all__ = [
    "PlantCoefficients",
    "PERTURBED",
    "perturbed_plant",
    "FaultInjection",
    "Scenario",
    "SCENARIOS",
    "SteadyState",
    "steady_state",
    "integrate",
    "add_sensor_noise",
    "simulate",
    "write_recording",
    "first_deviations",
    "validate_steady_state",
    "DOCUMENTED_OPERATING_POINT",
]

#: gravitational acceleration [m/s^2]
G = 9.81
#: atmospheric pressure [Pa]
P_ATM = 101325.0
#: 12-bit pressure range of the transducers [kPa absolute]
P_RANGE_KPA = 345.0

_SENSORS = ("T1", "T2", "P1", "P2")
#: index of each state in the state vector
_QE, _QRO, _QTOP, _VLH, _TM, _TB, _TTH, _TR, _TW, _T1M, _T2M, _P1M, _P2M = range(13)
#: absolute tolerances of the states (L/s, L/s, L, L, degC x 5, degC x 2, kPa x 2)
_ATOL = np.array([1e-7, 1e-7, 1e-7, 1e-9, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6,
                  1e-5, 1e-5])


@dataclass
class PlantCoefficients:
    """Coefficients of the plant (docs/cooling_model.md section 5), SI units.

    Attributes
    ----------
    rho, cp, beta
        Coolant density [kg/m^3], specific heat [J/(kg K)], volumetric expansion [1/K].
    V_sys, V_b, V_th, V_r, V_rest
        Total coolant volume and the volumes at ``T_b``, ``T_th``, ``T_r`` and the
        unmixed rest (counted at ``T_b`` for expansion only) [m^3].
    Cm, Qin, Gj, Gme, Gth
        Metal heat capacity [J/K], heat input [W], jacket, block-surface and housing
        conductances [W/K].
    G_rad0, G_rad_nat
        Radiator conductance with the fan running and with natural draught [W/K].
    T_amb, T_open, T_full
        Ambient, thermostat start-to-open and fully-open temperatures [degC].
    x_min, tau_wax
        Bleed-hole opening [1] and wax time constant [s].
    k_th_open, k_rad, k_block, k_uh, k_hlo
        Quadratic resistances ``dp = k Q|Q|`` [Pa/(m^3/s)^2].
    H0, R_pump, s_pump, s_fan
        Pump shut-off head [Pa], pump-curve slope [Pa s/m^3], pump and fan speed
        ratios [1].
    I_e, I_ro, C_lh
        Inertances [Pa s^2/m^3] and lower-hose compliance [m^3/Pa].
    V_air_cold, T_fill, P_cap, G_cap
        Cold air pocket [m^3], fill temperature [degC], cap setting (gauge) [Pa],
        cap relief conductance [m^3/(s Pa)].
    V_head, V_core, wet_min
        Air volume where the tubes uncover, core volume [m^3], least wetted
        fraction [1].
    z_P1, z_P2
        Heights of the pressure taps below the top tank [m].
    Cd
        Discharge coefficient of the leak valve [1].
    tau_tc, tau_p
        Lags of the thermocouples and the pressure transducers [s].
    """

    rho: float = 1040.0
    cp: float = 3500.0
    beta: float = 6.5e-4
    V_sys: float = 16e-3
    V_b: float = 7.0e-3
    V_th: float = 0.3e-3
    V_r: float = 7.7e-3
    V_rest: float = 1.0e-3
    Cm: float = 70e3
    Qin: float = 8e3
    Gj: float = 1500.0
    Gme: float = 15.0
    Gth: float = 5.0
    G_rad0: float = 110.0
    G_rad_nat: float = 35.0
    T_amb: float = 25.0
    T_open: float = 86.0
    T_full: float = 98.0
    x_min: float = 0.03
    tau_wax: float = 20.0
    k_th_open: float = 4e9
    k_rad: float = 1e10
    k_block: float = 5e9
    k_uh: float = 1e9
    k_hlo: float = 1e9
    H0: float = 30e3
    R_pump: float = 1.5e7
    s_pump: float = 1.0
    s_fan: float = 1.0
    I_e: float = 1.1e6
    I_ro: float = 1.0e6
    C_lh: float = 2e-10
    V_air_cold: float = 1.6e-3
    T_fill: float = 20.0
    P_cap: float = 103e3
    G_cap: float = 1e-7
    V_head: float = 1.2e-3
    V_core: float = 2.5e-3
    wet_min: float = 0.3
    z_P1: float = -0.1
    z_P2: float = -0.5
    Cd: float = 0.62
    tau_tc: float = 3.0
    tau_p: float = 1.0 / (2 * math.pi * 50.0)


#: coefficients that :func:`perturbed_plant` multiplies by U[1 - spread, 1 + spread]
PERTURBED = ("Cm", "Qin", "Gj", "Gme", "Gth", "G_rad0", "G_rad_nat", "tau_wax",
             "k_th_open", "k_rad", "k_block", "k_uh", "k_hlo", "H0", "R_pump",
             "I_e", "I_ro", "C_lh", "V_air_cold", "V_core", "V_head")


def perturbed_plant(seed: int, spread: float = 0.10) -> tuple[PlantCoefficients, dict[str, float]]:
    """A plant with every coefficient of :data:`PERTURBED` off by a seeded factor.

    Parameters
    ----------
    seed : int
        Plant draw; the stream is ``numpy.random.default_rng([20240, seed])``.
    spread : float, default 0.10
        Half-width of the uniform factor [1]; 0 gives the unperturbed plant.

    Returns
    -------
    plant : PlantCoefficients
    factors : dict
        The factor of each perturbed coefficient [1], and ``T_open_shift_K``,
        ``T_amb_shift_K`` [K].
    """
    if spread == 0:
        return PlantCoefficients(), {}
    rng = np.random.default_rng([20240, seed])
    plant = PlantCoefficients()
    factors: dict[str, float] = {}
    for name in PERTURBED:
        f = float(rng.uniform(1 - spread, 1 + spread))
        factors[name] = f
        setattr(plant, name, getattr(plant, name) * f)
    d_open = float(rng.uniform(-1, 1))
    plant.T_open += d_open
    plant.T_full += d_open
    d_amb = float(rng.uniform(-2, 2))
    plant.T_amb += d_amb
    factors["T_open_shift_K"] = d_open
    factors["T_amb_shift_K"] = d_amb
    return plant, factors


@dataclass(frozen=True)
class FaultInjection:
    """One fault as the testbed injects it (docs/cooling_model.md section 8).

    Attributes
    ----------
    name : str
        Fault name of the diagnosis model (``'Rleak-'``...), ``'none'`` for no fault.
    kind : str
        What changes: ``'leak'`` (``value`` = valve diameter [m]), ``'leak_up'`` (a
        hole in the upper hose at the P1 tap, ``value`` = its diameter [m]),
        ``'k_rad'`` or ``'k_uh'`` (``value`` = factor on the resistance [1]),
        ``'s_pump'`` or ``'s_fan'`` (``value`` = new speed ratio [1]), ``'x_stuck'``
        (``value`` = the opening the thermostat moves to [1]), ``'c_air'`` (``value`` =
        the air pocket's compliance factor it moves to [1]), or ``'none'``.
    t0 : float
        Fault start [s].
    ramp : float
        Linear ramp time [s]; 0 = step.
    value : float
        Fault size, see ``kind``.
    open_for : float or None
        Leak only: the valve closes again (same ramp) this long after ``t0`` [s].
    """

    name: str = "none"
    kind: str = "none"
    t0: float = 15.0
    ramp: float = 1.0
    value: float = 0.0
    open_for: float | None = None

    def fraction(self, t: float) -> float:
        """How far the fault has gone at time ``t`` [s]: 0 before, 1 at full size."""
        if self.kind == "none" or t <= self.t0:
            return 0.0
        r = 1.0 if self.ramp <= 0 else min(max((t - self.t0) / self.ramp, 0.0), 1.0)
        if self.open_for is not None:
            tc = self.t0 + self.open_for
            if t >= tc:
                c = 1.0 if self.ramp <= 0 else min(max((t - tc) / self.ramp, 0.0), 1.0)
                r *= 1.0 - c
        return r

    def breaks(self) -> list[float]:
        """Times [s] where the right-hand side has a kink: the integrator stops there."""
        if self.kind == "none":
            return []
        b = [self.t0, self.t0 + max(self.ramp, 0.0)]
        if self.open_for is not None:
            b += [self.t0 + self.open_for, self.t0 + self.open_for + max(self.ramp, 0.0)]
        return sorted(set(b))


class _Algebra(NamedTuple):
    """Algebraic quantities at one instant (docs/cooling_model.md sections 2.2-2.4, 3, 4)."""

    p2s: float        # piezometric gauge pressure at the lower-hose node [Pa]
    Ptop_s: float     # top-tank gauge pressure [Pa]
    V_air: float      # air pocket [m^3]
    x: float          # thermostat opening [1]
    k_th: float       # thermostat resistance [Pa/(m^3/s)^2]
    k_rad: float      # radiator resistance [Pa/(m^3/s)^2]
    H: float          # pump head [Pa]
    P1s: float        # piezometric gauge pressure at P1 [Pa]
    Q_uh: float       # upper-hose flow into the top tank [m^3/s]
    f_leak: float     # leak outflow [m^3/s]
    f_lup: float      # outflow of the hole in the upper hose [m^3/s]
    f_cap: float      # cap relief outflow [m^3/s]
    G_rad: float      # radiator conductance [W/K]
    P1_abs: float     # P1 reading without lag [Pa absolute]
    P2_abs: float     # P2 reading without lag [Pa absolute]


def _orifice(area: float, dp: float, rho: float) -> float:
    """Outflow [m^3/s] of an orifice of effective area ``area`` [m^2] under gauge ``dp`` [Pa].

    ``area sqrt(2/rho) dp / sqrt(dp + 20 Pa)``: the sharp-orifice law of
    docs/cooling_model.md section 2.4, linear below about 20 Pa, zero for ``dp <= 0``
    (outflow only) or ``area <= 0``.
    """
    if area <= 0 or dp <= 0:
        return 0.0
    return area * math.sqrt(2.0 / rho) * dp / math.sqrt(dp + 20.0)


def _solve_p1(Ptop_s: float, Qe: float, k_uh: float, area: float, dh: float,
              rho: float) -> tuple[float, float]:
    """P1 and the upper-hose hole's outflow: the algebraic loop of docs section 2.2.

    Solves ``F(P1) = P1 - Ptop_s - k_uh Q_uh |Q_uh| = 0`` with ``Q_uh = Qe - f(P1 + dh)``,
    ``f`` the hole's orifice outflow and ``dh = -rho g z_P1`` the hydrostatic head that
    turns the piezometric P1 into the gauge pressure at the tap.  ``F`` increases
    strictly in P1 (``f`` does not decrease), so the root is unique, and it is
    bracketed by ``hi = Ptop_s + k_uh Qe|Qe|`` (``f >= 0`` gives ``F(hi) >= 0``) and
    ``lo = Ptop_s + k_uh (Qe - f(hi + dh)) |Qe - f(hi + dh)|`` (below ``hi``, ``f`` is at
    most ``f(hi + dh)``, so ``F(lo) <= 0``); ``brentq`` finds it to 1e-9 Pa.

    Returns
    -------
    P1s : float
        Piezometric gauge pressure at P1 [Pa].
    f_lup : float
        The hole's outflow [m^3/s].
    """
    hi = Ptop_s + k_uh * Qe * abs(Qe)
    if area <= 0:
        return hi, 0.0
    q_lo = Qe - _orifice(area, hi + dh, rho)
    lo = Ptop_s + k_uh * q_lo * abs(q_lo)

    def residual(P1: float) -> float:
        q = Qe - _orifice(area, P1 + dh, rho)
        return P1 - Ptop_s - k_uh * q * abs(q)

    if hi - lo <= 1e-9:
        P1s = hi
    else:
        P1s = brentq(residual, lo, hi, xtol=1e-9, rtol=1e-14, maxiter=200)
    return P1s, _orifice(area, P1s + dh, rho)


class _Model:
    """Right-hand side of the 13 states for one plant and one fault."""

    def __init__(self, plant: PlantCoefficients, fault: FaultInjection) -> None:
        self.p = plant
        self.f = fault
        self.x_at_fault: float | None = None   # opening frozen by a stuck thermostat

    def opening(self, t: float, T_wax: float) -> float:
        """Thermostat opening [1] (docs/cooling_model.md section 4, item 2)."""
        p, f = self.p, self.f
        x = min(max((T_wax - p.T_open) / (p.T_full - p.T_open), p.x_min), 1.0)
        if f.kind == "x_stuck" and t > f.t0 and self.x_at_fault is not None:
            x = self.x_at_fault + (f.value - self.x_at_fault) * f.fraction(t)
        return x

    def algebra(self, t: float, y: np.ndarray) -> _Algebra:
        p, f = self.p, self.f
        Qe_s = y[_QE] * 1e-3
        r = f.fraction(t)
        k_rad = p.k_rad * (1 + (f.value - 1) * r) if f.kind == "k_rad" else p.k_rad
        k_uh = p.k_uh * (1 + (f.value - 1) * r) if f.kind == "k_uh" else p.k_uh
        s = p.s_pump + (f.value - p.s_pump) * r if f.kind == "s_pump" else p.s_pump
        s_fan = p.s_fan + (f.value - p.s_fan) * r if f.kind == "s_fan" else p.s_fan
        A_leak = math.pi * f.value ** 2 / 4 * r if f.kind == "leak" else 0.0
        A_up = math.pi * f.value ** 2 / 4 * r if f.kind == "leak_up" else 0.0
        c_air = 1.0 + (f.value - 1.0) * r if f.kind == "c_air" else 1.0
        p2s = y[_VLH] * 1e-3 / p.C_lh
        T_mean = (((p.V_b + p.V_rest) * y[_TB] + p.V_th * y[_TTH] + p.V_r * y[_TR])
                  / (p.V_b + p.V_th + p.V_r + p.V_rest))
        V_air = max(p.V_air_cold - y[_QTOP] * 1e-3 - p.beta * p.V_sys * (T_mean - p.T_fill),
                    1e-6)
        # Boyle's law with the compliance factor c_air (docs section 2.2): at the same
        # air volume (stored coolant unchanged), 1/c_air of the absolute pressure
        Ptop_s = P_ATM * p.V_air_cold / (c_air * V_air) - P_ATM
        x = self.opening(t, y[_TW])
        H = s * s * p.H0 - s * p.R_pump * Qe_s
        # P1 and the hole at the P1 tap (docs sections 2.2, 2.4): a scalar algebraic loop
        P1s, f_lup = _solve_p1(Ptop_s, Qe_s, k_uh, p.Cd * A_up, -p.rho * G * p.z_P1, p.rho)
        dp_leak = p2s - p.rho * G * p.z_P2          # gauge pressure at the leak tee
        f_leak = (p.Cd * A_leak * math.sqrt(2.0 / p.rho) * dp_leak / math.sqrt(dp_leak + 20.0)
                  if A_leak > 0 and dp_leak > 0 else 0.0)
        f_cap = p.G_cap * max(0.0, Ptop_s - p.P_cap)
        wet = min(max(1 - (V_air - p.V_head) / p.V_core, p.wet_min), 1.0)
        G_rad = (p.G_rad_nat + (p.G_rad0 - p.G_rad_nat) * s_fan) * wet
        return _Algebra(p2s=p2s, Ptop_s=Ptop_s, V_air=V_air, x=x,
                        k_th=p.k_th_open / x ** 2, k_rad=k_rad, H=H, P1s=P1s,
                        Q_uh=Qe_s - f_lup, f_leak=f_leak, f_lup=f_lup, f_cap=f_cap,
                        G_rad=G_rad,
                        P1_abs=P1s - p.rho * G * p.z_P1 + P_ATM,
                        P2_abs=p2s - p.rho * G * p.z_P2 + P_ATM)

    def rhs(self, t: float, y: np.ndarray) -> list[float]:
        """Time derivatives of the 13 states (units of the state per second)."""
        p = self.p
        a = self.algebra(t, y)
        Qe_s, Qro_s = y[_QE] * 1e-3, y[_QRO] * 1e-3
        Tm, Tb, Tth, Tr = y[_TM], y[_TB], y[_TTH], y[_TR]
        # docs/cooling_model.md section 2.3
        dQe = (a.p2s + a.H - (p.k_hlo + p.k_block + a.k_th) * Qe_s * abs(Qe_s) - a.P1s) / p.I_e
        dQro = (a.Ptop_s - a.p2s - a.k_rad * Qro_s * abs(Qro_s)) / p.I_ro
        dqtop = a.Q_uh - Qro_s - a.f_cap            # the top tank gets the upper hose's flow
        dvlh = Qro_s - Qe_s - a.f_leak
        # docs/cooling_model.md section 3
        rc = p.rho * p.cp
        Qp = max(Qe_s, 0.0)
        dTm = (p.Qin - p.Gj * (Tm - Tb) - p.Gme * (Tm - p.T_amb)) / p.Cm
        dTb = (p.Gj * (Tm - Tb) + rc * Qp * (Tr - Tb)) / (rc * p.V_b)
        dTth = (rc * Qp * (Tb - Tth) - p.Gth * (Tth - p.T_amb)) / (rc * p.V_th)
        # the radiator gets the upper hose's flow; a hole's outflow leaves at T_th
        dTr = (rc * max(a.Q_uh, 0.0) * (Tth - Tr) - a.G_rad * (Tr - p.T_amb)) / (rc * p.V_r)
        dTw = (Tb - y[_TW]) / p.tau_wax
        # docs/cooling_model.md section 7, item 1 (continuous lags)
        dT1m = (Tth - y[_T1M]) / p.tau_tc
        dT2m = (Tb - y[_T2M]) / p.tau_tc
        dP1m = (a.P1_abs / 1e3 - y[_P1M]) / p.tau_p
        dP2m = (a.P2_abs / 1e3 - y[_P2M]) / p.tau_p
        return [dQe * 1e3, dQro * 1e3, dqtop * 1e3, dvlh * 1e3, dTm, dTb, dTth, dTr, dTw,
                dT1m, dT2m, dP1m, dP2m]


@dataclass(frozen=True)
class SteadyState:
    """The operating point of one plant.

    Attributes
    ----------
    y : ndarray
        The 13 states (units as in the module docstring).
    numbers : dict
        Readable quantities: ``Q_Lps`` [L/s], ``x`` [1], ``H_kPa`` [kPa], ``T_m``,
        ``T2`` (= ``T_b``), ``T1`` (= ``T_th``), ``T_r`` [degC], ``P_top_kPa``,
        ``P1``, ``P2`` [kPa absolute], ``V_air_L`` [L], the heat flows
        ``Q_rad_W``, ``Q_block_W``, ``Q_housing_W``, ``Q_jacket_W`` [W] and
        ``max_abs_rhs``, the largest derivative of the nine plant states (units/s).
    """

    y: np.ndarray
    numbers: dict[str, float]


def steady_state(plant: PlantCoefficients) -> SteadyState:
    """Operating point of ``plant`` with ``q_top = 0`` (inventory set by the hot fill).

    A 3000 s BDF run from a rough guess brings the plant near its operating point;
    ``fsolve`` then zeroes the eight derivatives other than ``q_top``'s (which
    follows from them) with ``q_top = 0``, and the sensor states are set to their
    inputs.

    Raises
    ------
    RuntimeError
        If ``fsolve`` does not converge.
    """
    m = _Model(plant, FaultInjection())
    y0 = np.array([0.53, 0.53, 0.0, 0.0, 93.7, 89.06, 88.9, 85.45, 89.06, 88.9, 89.06,
                   181.5, 182.5])
    y0[_VLH] = 76e3 * plant.C_lh * 1e3       # lower hose at about 76 kPa gauge [L]
    sol = solve_ivp(m.rhs, (0.0, 3000.0), y0, method="BDF", rtol=1e-8, atol=_ATOL * 0.1)
    y = sol.y[:, -1].copy()
    y[_VLH] += y[_QTOP]
    y[_QTOP] = 0.0
    idx = [_QE, _QRO, _VLH, _TM, _TB, _TTH, _TR, _TW]
    scale = np.array([1, 1, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3])

    def residual(z: np.ndarray) -> np.ndarray:
        yy = y.copy()
        yy[idx] = z
        return np.asarray(m.rhs(0.0, yy))[idx] / scale

    z, _, ier, msg = fsolve(residual, y[idx], full_output=True, xtol=1e-13)
    if ier != 1:
        raise RuntimeError(f"steady state: {msg}")
    y[idx] = z
    a = m.algebra(0.0, y)
    y[_T1M], y[_T2M] = y[_TTH], y[_TB]
    y[_P1M], y[_P2M] = a.P1_abs / 1e3, a.P2_abs / 1e3
    d = np.asarray(m.rhs(0.0, y))
    p = plant
    numbers = {
        "Q_Lps": float(y[_QE]), "x": a.x, "H_kPa": a.H / 1e3, "T_m": float(y[_TM]),
        "T2": float(y[_TB]), "T1": float(y[_TTH]), "T_r": float(y[_TR]),
        "P_top_kPa": (a.Ptop_s + P_ATM) / 1e3, "P1": a.P1_abs / 1e3, "P2": a.P2_abs / 1e3,
        "V_air_L": a.V_air * 1e3,
        "Q_rad_W": a.G_rad * (y[_TR] - p.T_amb), "Q_block_W": p.Gme * (y[_TM] - p.T_amb),
        "Q_housing_W": p.Gth * (y[_TTH] - p.T_amb), "Q_jacket_W": p.Gj * (y[_TM] - y[_TB]),
        "max_abs_rhs": float(np.max(np.abs(d[:_T1M]))),
    }
    return SteadyState(y=y, numbers={k: float(v) for k, v in numbers.items()})


def integrate(plant: PlantCoefficients, fault: FaultInjection, t_end: float,
              sample_time: float) -> tuple[np.ndarray, np.ndarray, SteadyState]:
    """Noise-free run from the steady state, sampled every ``sample_time`` [s].

    Returns
    -------
    t : ndarray
        Sample times ``0, sample_time, ..., t_end`` [s].
    states : ndarray, shape (len(t), 13)
        The states at the samples; columns 9-12 are the lagged readings T1, T2 [degC],
        P1, P2 [kPa absolute].
    start : SteadyState
    """
    start = steady_state(plant)
    m = _Model(plant, fault)
    t_grid = np.round(np.arange(0.0, t_end + 1e-9, sample_time) / sample_time) * sample_time
    cuts = sorted({0.0, t_end, *(b for b in fault.breaks() if 0 < b < t_end)})
    out = np.empty((len(t_grid), 13))
    y = start.y
    for ta, tb in zip(cuts[:-1], cuts[1:], strict=True):
        if fault.kind == "x_stuck" and m.x_at_fault is None and ta >= fault.t0:
            m.x_at_fault = m.opening(ta - 1e-9, y[_TW])
        mask = (t_grid >= ta - 1e-12) & (t_grid <= tb + 1e-12)
        t_eval = np.unique(np.append(np.clip(t_grid[mask], ta, tb), tb))
        after = fault.kind != "none" and ta >= fault.t0 - 1e-9
        sol = solve_ivp(m.rhs, (ta, tb), y, method="BDF", rtol=1e-7, atol=_ATOL,
                        max_step=0.005 if after else 0.05, t_eval=t_eval)
        if not sol.success:
            raise RuntimeError(f"integration {ta}-{tb} s: {sol.message}")
        keep = np.isin(sol.t, np.clip(t_grid[mask], ta, tb))
        out[mask] = sol.y[:, keep].T
        y = sol.y[:, -1]
    return t_grid, out, start


def add_sensor_noise(clean: np.ndarray, seed: int, tag: str,
                     noise_scale: float = 1.0) -> np.ndarray:
    """Noise, spikes and quantisation on noise-free readings (docs/cooling_model.md section 7).

    Parameters
    ----------
    clean : ndarray, shape (n, 4)
        T1, T2 [degC], P1, P2 [kPa absolute].
    seed : int
        Noise draw; with ``tag`` it seeds ``SeedSequence([7331, seed, crc32(tag)])``.
    tag : str
        Scenario name, so that scenarios of one seed get different noise.
    noise_scale : float, default 1.0
        Multiplies the noise sigmas and the spike probabilities.

    Returns
    -------
    ndarray, shape (n, 4)
        The readings: Gaussian noise (0.1 K, 0.3 kPa), spikes (0.001 per sample of
        2-10 K, 0.003 per sample of 5-30 kPa, random sign), pressures quantised to
        345/4096 kPa and clipped to 0-345 kPa.
    """
    ss = np.random.SeedSequence([7331, seed, zlib.crc32(tag.encode())])
    rng = np.random.Generator(np.random.PCG64(ss))
    n = clean.shape[0]
    y = clean.copy()
    sigma = (0.1, 0.1, 0.3, 0.3)
    for j in range(4):
        y[:, j] += noise_scale * sigma[j] * rng.standard_normal(n)
        prob, lo, hi = (0.001, 2.0, 10.0) if j < 2 else (0.003, 5.0, 30.0)
        hit = rng.random(n) < prob * noise_scale
        mag = rng.uniform(lo, hi, n) * rng.choice([-1, 1], n)
        y[hit, j] += mag[hit]
    lsb = P_RANGE_KPA / 4096
    y[:, 2:] = np.clip(np.round(y[:, 2:] / lsb) * lsb, 0.0, P_RANGE_KPA)
    return y


@dataclass(frozen=True)
class Scenario:
    """A fault scenario: the fault, the run length and the ground-truth size.

    ``size`` is in the unit the diagnosis' identification reports (``size_unit``);
    ``value`` is what the plant changes (see :class:`FaultInjection`).
    """

    fault: str
    kind: str
    value: float
    ramp: float
    open_for: float | None
    duration: float
    size: float | None
    size_unit: str
    description: str


#: the scenarios, named as the package's testbed names them (docs/cooling_model.md section 8)
SCENARIOS: dict[str, Scenario] = {
    "large_leak": Scenario("Rleak-", "leak", 8e-3, 0.1, 3.0, 60.0, 8.0,
                           "leak diameter [mm]",
                           "8 mm lower-hose valve opened in 0.1 s, closed after 3 s"),
    "small_leak": Scenario("Rleak-", "leak", 1.5e-3, 0.5, 20.0, 60.0, 1.5,
                           "leak diameter [mm]",
                           "1.5 mm lower-hose valve opened in 0.5 s, closed after 20 s"),
    "radiator_clog": Scenario("Rrad+", "k_rad", 4.0, 1.0, None, 60.0, 4.0,
                              "factor on k_rad", "radiator resistance x4 over 1 s"),
    "radiator_clog_slow": Scenario("Rrad+", "k_rad", 4.0, 20.0, None, 90.0, 4.0,
                                   "factor on k_rad", "radiator resistance x4 over 20 s"),
    "pump_slip": Scenario("Hpump-", "s_pump", 0.5, 1.0, None, 120.0, 0.5,
                          "pump speed ratio", "pump speed ratio 1 -> 0.5 over 1 s"),
    "fan_failure": Scenario("Grad-", "s_fan", 0.0, 2.0, None, 120.0, 0.0,
                            "fan speed ratio", "fan speed ratio 1 -> 0 over 2 s"),
    "thermostat_stuck_closed": Scenario("Rthermo+", "x_stuck", 0.03, 1.0, None, 120.0, 0.03,
                                        "thermostat opening",
                                        "thermostat driven to 0.03 over 1 s and stuck"),
    "thermostat_stuck_open": Scenario("Rthermo-", "x_stuck", 1.0, 1.0, None, 120.0, 1.0,
                                      "thermostat opening",
                                      "thermostat driven fully open over 1 s and stuck"),
    "upper_hose_blocked": Scenario("Rhose_up+", "k_uh", 20.0, 1.0, None, 60.0, 20.0,
                                   "factor on k_uh", "upper-hose resistance x20 over 1 s"),
    "upper_hose_leak": Scenario("Rleak_up-", "leak_up", 3e-3, 0.0, None, 60.0, 3.0,
                                "leak diameter [mm]",
                                "3 mm hole in the upper hose at the P1 tap, opened at once"),
    "air_charge_loss": Scenario("Crad+", "c_air", 1.25, 2.0, None, 60.0, 1.25,
                                "factor on c_air",
                                "air-pocket compliance x1.25 over 2 s (air let out at the "
                                "cap), stored coolant unchanged"),
    "nominal": Scenario("none", "none", 0.0, 0.0, None, 60.0, None, "", "no fault"),
}


def first_deviations(t: np.ndarray, clean: np.ndarray, t0: float) -> dict[str, list]:
    """Sign and delay of each sensor's first noise-free deviation after ``t0``.

    As in docs/cooling_model.md section 8: the first sample after ``t0`` [s] that
    differs from the last sample before it by more than 0.01 K (T1, T2) or 0.05 kPa
    (P1, P2).  Returns ``{sensor: [sign, delay_s]}``, ``sign`` ``'+'``/``'-'``, or
    ``['0', None]`` if the sensor never leaves the band.
    """
    i0 = int(np.searchsorted(t, t0 + 1e-9)) - 1
    out: dict[str, list] = {}
    for j, name in enumerate(_SENSORS):
        band = 0.01 if name.startswith("T") else 0.05
        dev = clean[i0 + 1:, j] - clean[i0, j]
        hit = np.flatnonzero(np.abs(dev) > band)
        if hit.size == 0:
            out[name] = ["0", None]
        else:
            k = int(hit[0])
            out[name] = ["+" if dev[k] > 0 else "-", round(float(t[i0 + 1 + k] - t0), 9)]
    return out


def simulate(scenario: str, seed: int, sample_time: float = 0.02, *,
             duration: float | None = None, fault_time: float = 15.0,
             noise_scale: float = 1.0, spread: float = 0.10
             ) -> tuple[pd.DataFrame, dict]:
    """One recording of a scenario on a seeded, perturbed plant.

    Parameters
    ----------
    scenario : str
        A key of :data:`SCENARIOS`.
    seed : int
        Plant draw (:func:`perturbed_plant`) and noise draw (:func:`add_sensor_noise`).
    sample_time : float, default 0.02
        Sample time [s] (0.02 = 50 Hz, 0.1 = 10 Hz).
    duration : float, optional
        Run length [s]; default the scenario's.
    fault_time : float, default 15.0
        Fault start [s]; the nominal window is ``[0, fault_time - 2]``.
    noise_scale : float, default 1.0
        See :func:`add_sensor_noise`.
    spread : float, default 0.10
        Plant perturbation, see :func:`perturbed_plant`.

    Returns
    -------
    frame : DataFrame
        Columns ``time`` [s], ``T1``, ``T2`` [degC], ``P1``, ``P2`` [kPa absolute].
    meta : dict
        The sidecar (docs/formats.md section 2): ``sample_time``, ``units``,
        ``nominal_window``, ``fault`` (ground truth ``{"name", "time", "size",
        "size_unit", "ramp", "open_for"}``, ``None`` for ``nominal``), ``source``,
        ``description``; and ``scenario``, ``seed``, ``plant_factors``,
        ``steady_state`` (:attr:`SteadyState.numbers`) and ``first_deviations``
        (:func:`first_deviations` of the noise-free readings).
    """
    sc = SCENARIOS[scenario]
    t_end = sc.duration if duration is None else float(duration)
    plant, factors = perturbed_plant(seed, spread)
    fault = FaultInjection(name=sc.fault, kind=sc.kind, t0=fault_time, ramp=sc.ramp,
                           value=sc.value, open_for=sc.open_for)
    t, states, start = integrate(plant, fault, t_end, sample_time)
    clean = states[:, _T1M:]
    noisy = add_sensor_noise(clean, seed, scenario, noise_scale)
    frame = pd.DataFrame({"time": t, **{c: noisy[:, j] for j, c in enumerate(_SENSORS)}})
    rate = 1.0 / sample_time
    meta = {
        "sample_time": sample_time,
        "units": {"T1": "degC", "T2": "degC", "P1": "kPa", "P2": "kPa"},
        "nominal_window": [0.0, fault_time - 2.0],
        "fault": None if sc.fault == "none" else {
            "name": sc.fault, "time": fault_time, "size": sc.size, "size_unit": sc.size_unit,
            "ramp": sc.ramp, "open_for": sc.open_for},
        "source": "independent simulator bench/independent_plant.py",
        "description": f"{scenario}: {sc.description}; seed {seed}, {rate:g} Hz, "
                       f"plant coefficients +-{spread:.0%}",
        "scenario": scenario,
        "seed": seed,
        "noise_scale": noise_scale,
        "plant_factors": factors,
        "steady_state": start.numbers,
        "first_deviations": first_deviations(t, clean, fault_time) if sc.fault != "none"
        else None,
        "generator": "bench.independent_plant.simulate",
    }
    return frame, meta


def write_recording(path: str | Path, frame: pd.DataFrame, meta: dict) -> Path:
    """Write ``PATH.csv`` and its sidecar ``PATH.json`` (docs/formats.md sections 1-2).

    Parameters
    ----------
    path : str or Path
        The stem (a ``.csv`` or ``.json`` suffix is replaced).
    frame : DataFrame
        Columns ``time, T1, T2, P1, P2``.
    meta : dict
        The sidecar.

    Returns
    -------
    Path
        The CSV file.  Every value is written as the shortest decimal that reads back
        to the same float, one line per sample, ``\\n`` line endings.
    """
    stem = Path(path)
    if stem.suffix in (".csv", ".json"):
        stem = stem.with_suffix("")
    stem.parent.mkdir(parents=True, exist_ok=True)
    cols = ["time", *_SENSORS]
    values = frame[cols].to_numpy(dtype=float)
    lines = [",".join(cols)]
    lines += [",".join(repr(float(v)) for v in r) for r in values]
    csv_path = stem.with_name(stem.name + ".csv")
    csv_path.write_text("\n".join(lines) + "\n")
    stem.with_name(stem.name + ".json").write_text(json.dumps(meta, indent=2) + "\n")
    return csv_path


#: the nominal operating point of docs/cooling_model.md section 6 (the package's plant)
#: and how far this implementation may be from it; the tolerances allow for its
#: deliberate differences (inventory at q_top = 0, heater volume in the expansion)
DOCUMENTED_OPERATING_POINT: dict[str, tuple[float, float]] = {
    # quantity: (documented value, tolerance)
    "T1": (88.90, 0.5),            # degC
    "T2": (89.06, 0.5),            # degC
    "T_r": (85.45, 0.5),           # degC
    "T_m": (93.71, 0.5),           # degC
    "Q_Lps": (0.530, 0.02),        # L/s
    "x": (0.255, 0.02),            # 1
    "H_kPa": (22.04, 0.5),         # kPa
    "P1": (178.32, 4.0),           # kPa absolute
    "P2": (179.30, 4.0),           # kPa absolute
    "P_top_kPa": (177.02, 4.0),    # kPa absolute
    "P2_minus_P1": (0.99, 0.2),    # kPa
    "V_air_L": (0.916, 0.05),      # L
    "Q_rad_W": (6649.9, 100.0),    # W
}


def validate_steady_state(plant: PlantCoefficients | None = None) -> dict:
    """Compare the operating point with docs/cooling_model.md section 6.

    Parameters
    ----------
    plant : PlantCoefficients, optional
        Default the unperturbed plant.

    Returns
    -------
    dict
        ``numbers`` (:attr:`SteadyState.numbers` plus ``P2_minus_P1`` [kPa] and
        ``heat_balance_W``, ``Qin`` minus the three heat losses), ``checks``
        (``{quantity: {"value", "documented", "tolerance", "ok"}}``, plus a heat
        balance within 1 W and derivatives below 1e-6) and ``ok`` (all checks pass).
    """
    plant = PlantCoefficients() if plant is None else replace(plant)
    ss = steady_state(plant)
    n = dict(ss.numbers)
    n["P2_minus_P1"] = n["P2"] - n["P1"]
    n["heat_balance_W"] = plant.Qin - n["Q_rad_W"] - n["Q_block_W"] - n["Q_housing_W"]
    checks = {}
    for key, (doc, tol) in DOCUMENTED_OPERATING_POINT.items():
        checks[key] = {"value": n[key], "documented": doc, "tolerance": tol,
                       "ok": abs(n[key] - doc) <= tol}
    checks["heat_balance_W"] = {"value": n["heat_balance_W"], "documented": 0.0,
                                "tolerance": 1.0, "ok": abs(n["heat_balance_W"]) <= 1.0}
    checks["max_abs_rhs"] = {"value": n["max_abs_rhs"], "documented": 0.0,
                             "tolerance": 1e-6, "ok": n["max_abs_rhs"] <= 1e-6}
    return {"numbers": n, "checks": checks, "ok": all(c["ok"] for c in checks.values()),
            "coefficients": {f.name: getattr(plant, f.name) for f in fields(plant)}}
