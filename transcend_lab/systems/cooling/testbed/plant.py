"""Lumped physical model of the Chevrolet V-8 cooling loop (the testbed's plant).

The model is the one of the project's docs/cooling_model.md
(sections 2-5): a series loop pump -> block -> thermostat -> upper hose ->
radiator top tank (air pocket, pressure cap) -> radiator core and outlet ->
lower hose (P2 tap, leak tee) -> pump, with nine states

* hydraulic (fast): engine-branch flow ``Q_e`` [m^3/s], radiator outflow
  ``Q_ro`` [m^3/s], top-tank stored volume ``q_top`` [m^3], lower-hose
  piezometric gauge pressure ``p2`` [Pa];
* thermal (slow): metal ``T_m``, block coolant ``T_b`` (= T2), thermostat
  housing ``T_th`` (= T1), radiator ``T_r``, thermostat wax ``T_wax`` [degC].

Pressures inside the equations are piezometric gauge pressures
``p* = p - p_atm + rho g z`` with z = 0 at the top tank (eq. 3.1); sensor
readings are absolute: ``P = p* - rho g z + p_atm``.

Equations (note eq. 3.2-3.5)::

    I_e  dQ_e/dt  = p2 + H(Q_e) - (k_hlo + k_block + k_th(x)) Q_e|Q_e| - P1*
    P1*           = P_top* + k_uh Q_uh|Q_uh|,   Q_uh = Q_e - f_leak_up(P1),
                    H(Q) = s^2 H0 - s R_pump Q
    I_ro dQ_ro/dt = P_top* - p2 - k_rad Q_ro|Q_ro|
    dq_top/dt     = Q_uh - Q_ro - f_cap - f_leak_rad
    C_lh dp2/dt   = Q_ro - Q_e - f_leak(p2 + rho g 0.5)
    V_air = V_air_cold - q_top - beta V_sys (Tbar - T_fill),
    P_top = p_atm V_air_cold / (c_air V_air)
    k_th(x) = k_th_open / x^2,  x = clip((T_wax - T_open)/(T_full - T_open), x_min, 1)

and the thermal balances of eq. 3.5 with upwind advection and the radiator's
wetted fraction ``wet(V_air)`` (the core uncovers when the coolant level falls
below the tube entries).  Leak orifices are ``f = C_d A sqrt(2 dp / rho)``
(outflow only), smoothly regularised near dp = 0.  The upper-hose leak at the P1
tap and P1 form a scalar algebraic loop (the leak's outflow lowers the upper
hose's flow and with it P1), solved by Newton's method at every call
(:func:`_upper_leak`).  ``c_air`` is the air pocket's compliance relative to the
cold fill's air charge: at a given air volume the isothermal pocket's compliance
``V_air / P_top`` is proportional to it, so ``c_air > 1`` (air let out at the
cap) lowers the top-tank pressure at an unchanged stored volume, as a
capacitance fault must (docs/cooling_model.md section 8).

Faults (docs/cooling_model.md section 8) are applied piecewise: the run is integrated
segment by segment between fault events; resistances, sources and valve areas
change linearly over a ramp (0 = step); an inertia change conserves momentum
(``Q(t_f+) = Q(t_f-) I_old / I_new``, docs/cooling_model.md section 8); a stuck
thermostat freezes its opening at ``x_stuck``.

Examples
--------
>>> from transcend_lab.systems.cooling.testbed.plant import PlantParams, steady_state
>>> ss = steady_state(PlantParams())
>>> round(ss.outputs["T2"]), round(ss.outputs["P2"]), round(ss.outputs["Q_lps"], 2)
(89, 179, 0.53)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

from ..constants import FAULT_PARAMETERS, SAMPLE_TIME, G, PlantParams, leak_area

__all__ = [
    "PlantParams", "FaultEvent", "SteadyState", "STATE_NAMES", "FAULT_PARAMETERS",
    "steady_state", "simulate_plant", "rhs", "rhs_for", "jac_for", "leak_area",
]

STATE_NAMES = ("Q_e", "Q_ro", "q_top", "p2", "T_m", "T_b", "T_th", "T_r", "T_wax")


@dataclass(frozen=True)
class FaultEvent:
    """A change of one plant field: from its current value to ``value``.

    Parameters
    ----------
    field : str
        A :class:`PlantParams` field name.
    value : float
        The new value.
    time : float
        Start of the change [s].
    ramp : float
        Duration of the linear change [s]; 0 = step.  Inertia changes are
        always steps that conserve momentum.  A ramped ``x_stuck`` moves the
        thermostat valve linearly from the opening it had at ``time`` (the
        regulated one) to ``value``.
    """

    field: str
    value: float
    time: float
    ramp: float = 0.0


@dataclass(frozen=True)
class SteadyState:
    """Steady state of the plant: the state vector and derived quantities."""

    state: np.ndarray
    outputs: dict[str, float]


def _smooth_pos(x: float, eps: float) -> float:
    return 0.5 * (x + math.sqrt(x * x + eps * eps))


def _orifice(a: float, dp: float, rho: float) -> float:
    """Outflow of an orifice of area ``a`` under gauge pressure ``dp``, regularised."""
    if a <= 0.0:
        return 0.0
    d = _smooth_pos(dp, 200.0)
    # sqrt(2 d / rho) with a smooth linear start below ~200 Pa
    return a * d * math.sqrt(2.0 / rho) / (d * d + 200.0 ** 2) ** 0.25


def _orifice_slope(a: float, dp: float, rho: float) -> float:
    """d :func:`_orifice` / d ``dp`` [m^3/(s Pa)]."""
    if a <= 0.0:
        return 0.0
    r = math.sqrt(dp * dp + 200.0 ** 2)
    d = 0.5 * (dp + r)
    e2 = d * d + 200.0 ** 2
    return a * math.sqrt(2.0 / rho) * (0.5 * d * d + 200.0 ** 2) / e2 ** 1.25 \
        * 0.5 * (1.0 + dp / r)


def _upper_leak(a: float, P_top: float, Q_e: float, k_uh: float, rho: float,
                g_z1: float) -> tuple[float, float]:
    """Outflow of the upper-hose hole and the piezometric P1* it leaves [m^3/s, Pa].

    Solves ``F(P1*) = P1* - P_top* - k_uh Q_uh|Q_uh| = 0`` with ``Q_uh = Q_e - f``
    and ``f = orifice(a, P1* - rho g z_P1)`` (the gauge pressure at the tap) by
    Newton's method from the P1* of a shut hole.  ``F' = 1 + 2 k_uh |Q_uh| f'`` is at
    least 1, so the root is unique; for holes small against the loop's flow ``F'`` is
    within 1e-3 of 1 and one or two steps suffice, a 30 mm hole that reverses the
    upper hose's flow takes a few more.  Stops when a step moves P1* by less than
    1e-6 Pa.  Where Newton does not settle in 50 steps (extreme states: a 30 mm hole
    behind a 20-fold upper-hose resistance), Brent's method finishes on the bracket
    ``[P_top* + k_uh q0|q0| - 1, P1*_shut]``, ``q0 = Q_e - f(P1*_shut)``: F is at least 0
    at the shut hole's P1* (the hole only lowers ``Q_uh``) and below 0 at the other end
    (the outflow grows with P1*).
    """
    shut = P_top + k_uh * Q_e * abs(Q_e)

    def F(P1: float) -> float:
        q = Q_e - _orifice(a, P1 - g_z1, rho)
        return P1 - P_top - k_uh * q * abs(q)

    P1 = shut
    for _ in range(50):
        q = Q_e - _orifice(a, P1 - g_z1, rho)
        step = (P1 - P_top - k_uh * q * abs(q)) / (
            1.0 + 2.0 * k_uh * abs(q) * _orifice_slope(a, P1 - g_z1, rho))
        P1 -= step
        if abs(step) < 1e-6:
            break
    else:
        q0 = Q_e - _orifice(a, shut - g_z1, rho)
        lo = P_top + k_uh * q0 * abs(q0) - 1.0
        P1 = shut if F(shut) <= 0.0 else brentq(F, lo, shut, xtol=1e-7, rtol=1e-15)
    return _orifice(a, P1 - g_z1, rho), P1


#: The fields a fault may ramp, in the order :func:`rhs_for` unpacks them.
_RAMP_ORDER = ("k_hlo", "k_block", "k_rad", "s_pump", "s_fan", "a_leak", "a_leak_rad", "k_uh",
               "x_stuck", "a_leak_up", "c_air")


class _Fields:
    """The plant's coefficients as read once by :func:`rhs_for` and :func:`jac_for`.

    ``fixed`` holds the fields of :data:`_RAMP_ORDER` (one of them may ramp), the
    other attributes the constants both closures use (SI units; ``pV`` is
    ``p_atm V_air_cold``, ``rc`` is ``rho cp``, ``g_z1``/``g_z2`` are ``rho g z`` of
    the two taps).
    """

    def __init__(self, p: PlantParams, ramp: tuple | None) -> None:
        self.fixed = tuple(getattr(p, f) for f in _RAMP_ORDER)
        self.ramp = None
        if ramp is not None:
            name, r0, r1, t0, t1 = ramp
            if name not in _RAMP_ORDER:
                raise ValueError(f"ramp: field {name!r} cannot be ramped")
            self.ramp = (_RAMP_ORDER.index(name), r0, r1, t0, t1 - t0)
        self.rho, self.cp = p.rho, p.cp
        self.g_z1, self.g_z2 = p.rho * G * p.z_P1, p.rho * G * p.z_P2
        self.V_b, self.V_th, self.V_r = p.V_b, p.V_th, p.V_r
        self.V_tot = p.V_b + p.V_th + p.V_r
        self.V_air_cold, self.bV, self.T_fill = p.V_air_cold, p.beta * p.V_sys, p.T_fill
        self.p_atm, self.pV = p.p_atm, p.p_atm * p.V_air_cold
        self.T_open, self.T_band, self.x_min = p.T_open, p.T_full - p.T_open, p.x_min
        self.k_th_open, self.H0, self.R_pump = p.k_th_open, p.H0, p.R_pump
        self.I_e, self.I_ro = p.I_e, p.I_ro
        self.G_cap, self.P_cap, self.C_lh = p.G_cap, p.P_cap, p.C_lh
        self.rc = p.rho * p.cp
        self.V_head, self.V_core, self.wet_min = p.V_head, p.V_core, p.wet_min
        self.G_nat, self.G_fan = p.G_rad_nat, p.G_rad0 - p.G_rad_nat
        self.Qin, self.Gj, self.Gme, self.T_amb = p.Qin, p.Gj, p.Gme, p.T_amb
        self.Cm, self.Gth, self.tau_wax = p.Cm, p.Gth, p.tau_wax
        self.rcV_b, self.rcV_th, self.rcV_r = (self.rc * p.V_b, self.rc * p.V_th,
                                               self.rc * p.V_r)


def _ramped(fixed: tuple, ramp: tuple, t: float) -> list[float]:
    """``fixed`` with the ramping field at its value at time ``t`` (``ramp`` of
    :class:`_Fields`: index, start and end values, start time, duration)."""
    j, r0, r1, t0, span = ramp
    v = list(fixed)
    u = (t - t0) / span
    u = 0.0 if 0.0 > u else u
    v[j] = r0 + (r1 - r0) * (1.0 if 1.0 < u else u)
    return v


def rhs_for(p: PlantParams, ramp: tuple | None = None) -> Callable[[float, Any], list[float]]:
    """The right-hand side ``f(t, y)`` of the nine states for the parameters ``p``.

    The model's equations (docs/cooling_model.md sections 2-4), with every
    parameter read once into the function's closure instead of at each call:
    LSODA evaluates the right-hand side thousands of times per run, and reading
    the parameters at every call cost more than the arithmetic (identification
    took 1.4 times as long that way, measured on the testbed's scenarios).

    Parameters
    ----------
    p : PlantParams
        Parameters (outside the ramp).
    ramp : (field, v0, v1, t0, t1) or None
        One field of :data:`_RAMP_ORDER` that changes linearly from ``v0`` at
        ``t0`` to ``v1`` at ``t1``.

    Returns
    -------
    callable
        ``f(t, y) -> list of 9 floats`` (SI units, degC per second).

    Examples
    --------
    >>> p = PlantParams()
    >>> y = steady_state(p).state
    >>> max(abs(d) for d in rhs_for(p)(0.0, y)) < 1e-9     # a steady state
    True
    """
    c = _Fields(p, ramp)
    fixed, rs = c.fixed, c.ramp
    rho, g_z1, g_z2, rc = c.rho, c.g_z1, c.g_z2, c.rc
    V_b, V_th, V_r, V_tot = c.V_b, c.V_th, c.V_r, c.V_tot
    V_air_cold, bV, T_fill, p_atm, pV = c.V_air_cold, c.bV, c.T_fill, c.p_atm, c.pV
    T_open, T_band, x_min = c.T_open, c.T_band, c.x_min
    k_th_open, H0, R_pump, I_e, I_ro = c.k_th_open, c.H0, c.R_pump, c.I_e, c.I_ro
    G_cap, P_cap, C_lh = c.G_cap, c.P_cap, c.C_lh
    V_head, V_core, wet_min, G_nat, G_fan = c.V_head, c.V_core, c.wet_min, c.G_nat, c.G_fan
    Qin, Gj, Gme, T_amb, Cm, Gth, tau_wax = c.Qin, c.Gj, c.Gme, c.T_amb, c.Cm, c.Gth, c.tau_wax
    rcV_b, rcV_th, rcV_r = c.rcV_b, c.rcV_th, c.rcV_r

    def f(t: float, y: Any) -> list[float]:
        # Python floats: arithmetic on numpy scalars costs LSODA's calls twice; min and
        # max are written out (``b if b > a else a`` is ``max(a, b)``, NaN included)
        Q_e, Q_ro, q_top, p2, T_m, T_b, T_th, T_r, T_wax = (
            y.tolist() if isinstance(y, np.ndarray) else y)
        k_hlo, k_block, k_rad, s, s_fan, a_leak, a_lrad, k_uh, xs, a_lup, c_air = (
            fixed if rs is None else _ramped(fixed, rs, t))
        tbar = (V_b * T_b + V_th * T_th + V_r * T_r) / V_tot
        V_air = V_air_cold - q_top - bV * (tbar - T_fill)
        V_air = 1e-5 if 1e-5 > V_air else V_air
        P_top = pV / (c_air * V_air) - p_atm  # piezometric gauge at z=0
        if xs == xs:  # not NaN: the thermostat is stuck
            x = xs
        else:
            x = (T_wax - T_open) / T_band
            x = x_min if x_min > x else x
            x = 1.0 if 1.0 < x else x
        if a_lup <= 0.0:
            Q_uh, P1 = Q_e, P_top + k_uh * Q_e * abs(Q_e)
        else:
            f_lup, P1 = _upper_leak(a_lup, P_top, Q_e, k_uh, rho, g_z1)
            Q_uh = Q_e - f_lup
        k_th = k_th_open / (x * x)
        H = s * s * H0 - s * R_pump * Q_e
        dQ_e = (p2 + H - (k_hlo + k_block + k_th) * Q_e * abs(Q_e) - P1) / I_e
        dQ_ro = (P_top - p2 - k_rad * Q_ro * abs(Q_ro)) / I_ro
        f_cap = G_cap * (0.0 if 0.0 > P_top - P_cap else P_top - P_cap)
        f_lrad = 0.0 if a_lrad <= 0.0 else _orifice(a_lrad, P_top, rho)
        f_leak = 0.0 if a_leak <= 0.0 else _orifice(a_leak, p2 - g_z2, rho)
        dq_top = Q_uh - Q_ro - f_cap - f_lrad
        dp2 = (Q_ro - Q_e - f_leak) / C_lh
        Qp = Q_e if Q_e > 0.0 else 0.0
        wet = 1.0 - (V_air - V_head) / V_core
        wet = wet_min if wet_min > wet else wet
        wet = 1.0 if 1.0 < wet else wet
        G_rad = (G_nat + G_fan * s_fan) * wet
        dT_m = (Qin - Gj * (T_m - T_b) - Gme * (T_m - T_amb)) / Cm
        dT_b = (Gj * (T_m - T_b) + rc * Qp * (T_r - T_b)) / rcV_b
        dT_th = (rc * Qp * (T_b - T_th) - Gth * (T_th - T_amb)) / rcV_th
        Qp_uh = Q_uh if Q_uh > 0.0 else 0.0  # what the upper hose carries into the radiator
        if Q_uh < 0.0 and a_lup > 0.0:
            # a hole that takes more than the pump delivers draws the radiator's coolant
            # back into the housing (the loop's own reversals keep upwind advection off)
            dT_th -= rc * Q_uh * (T_r - T_th) / rcV_th
        dT_r = (rc * Qp_uh * (T_th - T_r) - G_rad * (T_r - T_amb)) / rcV_r
        dT_wax = (T_b - T_wax) / tau_wax
        return [dQ_e, dQ_ro, dq_top, dp2, dT_m, dT_b, dT_th, dT_r, dT_wax]

    return f


def jac_for(p: PlantParams, ramp: tuple | None = None
            ) -> Callable[[float, Any], list[list[float]]] | None:
    """The Jacobian ``J(t, y)[i][j] = d f_i / d y_j`` of :func:`rhs_for`, or None.

    Written out from the same equations, so that a stiff integrator (LSODA) need not
    estimate it by nine extra right-hand-side calls per refactorisation.  The
    clipped quantities (the air volume's floor, the thermostat's and the wetted
    fraction's limits, the cap's relief, upwind advection) take the derivative of the
    branch they are on.  None for an upper-hose hole (``a_leak_up > 0``, or ramped):
    its loop with P1 is left to finite differences.

    Examples
    --------
    >>> p = PlantParams()
    >>> y = steady_state(p).state
    >>> J = np.array(jac_for(p)(0.0, y))
    >>> f, h = rhs_for(p), 1e-7 * np.maximum(np.abs(y), 1e-6)
    >>> fd = np.array([(np.array(f(0.0, y + h[j] * np.eye(9)[j])) - np.array(f(0.0, y)))
    ...                / h[j] for j in range(9)]).T
    >>> bool(np.allclose(J, fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max()))
    True
    """
    if p.a_leak_up > 0.0 or (ramp is not None and ramp[0] == "a_leak_up"):
        return None
    c = _Fields(p, ramp)
    fixed, rs = c.fixed, c.ramp
    rho, g_z2, rc = c.rho, c.g_z2, c.rc
    V_b, V_th, V_r, V_tot = c.V_b, c.V_th, c.V_r, c.V_tot
    V_air_cold, bV, T_fill, p_atm, pV = c.V_air_cold, c.bV, c.T_fill, c.p_atm, c.pV
    T_open, T_band, x_min = c.T_open, c.T_band, c.x_min
    k_th_open, R_pump, I_e, I_ro = c.k_th_open, c.R_pump, c.I_e, c.I_ro
    G_cap, P_cap, C_lh = c.G_cap, c.P_cap, c.C_lh
    V_head, V_core, wet_min, G_nat, G_fan = c.V_head, c.V_core, c.wet_min, c.G_nat, c.G_fan
    Gj, Gme, T_amb, Cm, Gth, tau_wax = c.Gj, c.Gme, c.T_amb, c.Cm, c.Gth, c.tau_wax
    rcV_b, rcV_th, rcV_r = c.rcV_b, c.rcV_th, c.rcV_r
    # d V_air / d (T_b, T_th, T_r)
    dV_T = (-bV * V_b / V_tot, -bV * V_th / V_tot, -bV * V_r / V_tot)

    def jac(t: float, y: Any) -> list[list[float]]:
        Q_e, Q_ro, q_top, p2, T_m, T_b, T_th, T_r, T_wax = (
            y.tolist() if isinstance(y, np.ndarray) else y)
        k_hlo, k_block, k_rad, s, s_fan, a_leak, a_lrad, k_uh, xs, _a_lup, c_air = (
            fixed if rs is None else _ramped(fixed, rs, t))
        tbar = (V_b * T_b + V_th * T_th + V_r * T_r) / V_tot
        V_air = V_air_cold - q_top - bV * (tbar - T_fill)
        floor = 1e-5 > V_air
        V_air = 1e-5 if floor else V_air
        P_top = pV / (c_air * V_air) - p_atm
        # d P_top / d V_air, and the air volume's own derivatives (0 on its floor)
        Pv = -pV / (c_air * V_air * V_air)
        dVq, dVb, dVth, dVr = (0.0, 0.0, 0.0, 0.0) if floor else (-1.0, *dV_T)
        if xs == xs:
            x, dx = xs, 0.0
        else:
            x = (T_wax - T_open) / T_band
            dx = 1.0 / T_band
            if x_min >= x:
                x, dx = x_min, 0.0
            elif x >= 1.0:
                x, dx = 1.0, 0.0
        aQe, aQro = abs(Q_e), abs(Q_ro)
        k_th = k_th_open / (x * x)
        # engine branch
        r0_ = [0.0] * 9
        r0_[0] = (-s * R_pump - 2.0 * (k_hlo + k_block + k_th) * aQe - 2.0 * k_uh * aQe) / I_e
        r0_[3] = 1.0 / I_e
        r0_[2] = -Pv * dVq / I_e
        r0_[5] = -Pv * dVb / I_e
        r0_[6] = -Pv * dVth / I_e
        r0_[7] = -Pv * dVr / I_e
        r0_[8] = 2.0 * k_th_open / (x * x * x) * dx * Q_e * aQe / I_e
        # radiator outflow
        r1_ = [0.0] * 9
        r1_[1] = -2.0 * k_rad * aQro / I_ro
        r1_[3] = -1.0 / I_ro
        r1_[2] = Pv * dVq / I_ro
        r1_[5] = Pv * dVb / I_ro
        r1_[6] = Pv * dVth / I_ro
        r1_[7] = Pv * dVr / I_ro
        # top tank: the outflows through the cap and a top-tank hole follow P_top
        dout = (G_cap if P_top > P_cap else 0.0) + (
            0.0 if a_lrad <= 0.0 else _orifice_slope(a_lrad, P_top, rho))
        r2_ = [1.0, -1.0, -dout * Pv * dVq, 0.0, 0.0, -dout * Pv * dVb, -dout * Pv * dVth,
               -dout * Pv * dVr, 0.0]
        # lower hose
        r3_ = [-1.0 / C_lh, 1.0 / C_lh, 0.0,
               -(0.0 if a_leak <= 0.0 else _orifice_slope(a_leak, p2 - g_z2, rho)) / C_lh,
               0.0, 0.0, 0.0, 0.0, 0.0]
        # thermal chain
        Qp, dQp = (Q_e, 1.0) if Q_e > 0.0 else (0.0, 0.0)
        wet = 1.0 - (V_air - V_head) / V_core
        dwet = -1.0 / V_core
        if wet_min > wet:
            wet, dwet = wet_min, 0.0
        elif wet > 1.0:
            wet, dwet = 1.0, 0.0
        G0 = G_nat + G_fan * s_fan
        G_rad = G0 * wet
        dG = G0 * dwet * (T_r - T_amb) / rcV_r          # d(G_rad (T_r - T_amb))/dV / rcV_r
        r4_ = [0.0, 0.0, 0.0, 0.0, -(Gj + Gme) / Cm, Gj / Cm, 0.0, 0.0, 0.0]
        r5_ = [rc * dQp * (T_r - T_b) / rcV_b, 0.0, 0.0, 0.0, Gj / rcV_b,
               (-Gj - rc * Qp) / rcV_b, 0.0, rc * Qp / rcV_b, 0.0]
        r6_ = [rc * dQp * (T_b - T_th) / rcV_th, 0.0, 0.0, 0.0, 0.0, rc * Qp / rcV_th,
               (-rc * Qp - Gth) / rcV_th, 0.0, 0.0]
        r7_ = [rc * dQp * (T_th - T_r) / rcV_r, 0.0, -dG * dVq, 0.0, 0.0, -dG * dVb,
               rc * Qp / rcV_r - dG * dVth, (-rc * Qp - G_rad) / rcV_r - dG * dVr, 0.0]
        r8_ = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0 / tau_wax, 0.0, 0.0, -1.0 / tau_wax]
        return [r0_, r1_, r2_, r3_, r4_, r5_, r6_, r7_, r8_]

    return jac


def rhs(t: float, y: np.ndarray, p: PlantParams, ramp: tuple | None = None) -> list[float]:
    """Time derivative of the nine states (docs/cooling_model.md sections 2-4).

    Parameters
    ----------
    t : float
        Time [s].
    y : array of 9 floats
        State in the order :data:`STATE_NAMES` (SI units, degC).
    p : PlantParams
        Parameters at ``t``.
    ramp : (field, v0, v1, t0, t1) or None
        One field that changes linearly from ``v0`` at ``t0`` to ``v1`` at ``t1``.

    Returns
    -------
    list of 9 floats

    Notes
    -----
    ``rhs(t, y, p, ramp)`` is ``rhs_for(p, ramp)(t, y)``; an integrator that calls
    it many times with the same parameters should take :func:`rhs_for` once.
    """
    return rhs_for(p, ramp)(t, y)


def outputs(y: np.ndarray, p: PlantParams,
            series: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
    """Sensor quantities (noise-free, lag-free) for states ``y`` (shape (9,) or (9, n)).

    T1 = T_th, T2 = T_b [degC]; P1, P2 absolute [kPa]; loop flow ``Q_lps`` [L/s];
    thermostat opening ``x``; air volume ``V_air_L`` [L].  ``series`` gives, per
    sample, the values of the fields that enter the outputs directly (``k_uh``,
    ``a_leak_up``, ``c_air``, ``x_stuck``) where they change during the run;
    the others are ``p``'s.
    """
    y = np.asarray(y, dtype=float)
    v = {k: getattr(p, k) for k in _OUTPUT_FIELDS}
    v.update(series or {})
    Q_e, Q_ro, q_top, p2, T_m, T_b, T_th, T_r, T_wax = y
    tbar = (p.V_b * T_b + p.V_th * T_th + p.V_r * T_r) / (p.V_b + p.V_th + p.V_r)
    V_air = np.maximum(p.V_air_cold - q_top - p.beta * p.V_sys * (tbar - p.T_fill), 1e-5)
    P_top = p.p_atm * p.V_air_cold / (v["c_air"] * V_air) - p.p_atm
    xs = np.broadcast_to(np.asarray(v["x_stuck"], float), np.shape(T_wax))
    x = np.where(xs == xs, xs,
                 np.clip((T_wax - p.T_open) / (p.T_full - p.T_open), p.x_min, 1.0))
    k_uh, a_up = v["k_uh"], np.asarray(v["a_leak_up"], float)
    P1 = P_top + k_uh * Q_e * np.abs(Q_e)
    if np.any(a_up > 0.0):  # the upper-hose hole's loop with P1 (_upper_leak)
        g_z1 = p.rho * G * p.z_P1
        shape = np.shape(Q_e)
        a_b, Pt, Qe, kb = (np.broadcast_to(np.asarray(v, float), shape).ravel()
                           for v in (a_up, P_top, Q_e, k_uh))
        P1 = np.array([_upper_leak(a_i, pt, qe, ku, p.rho, g_z1)[1]
                       for a_i, pt, qe, ku in zip(a_b, Pt, Qe, kb, strict=True)]
                      ).reshape(shape) if shape else _upper_leak(
                          float(a_up), float(P_top), float(Q_e), float(k_uh), p.rho, g_z1)[1]
    return {
        "T1": T_th, "T2": T_b,
        "P1": (P1 - p.rho * G * p.z_P1 + p.p_atm) / 1e3,
        "P2": (p2 - p.rho * G * p.z_P2 + p.p_atm) / 1e3,
        "Q_lps": Q_e * 1e3, "x": x, "V_air_L": V_air * 1e3, "T_m": T_m, "T_r": T_r,
        "P_top": (P_top + p.p_atm) / 1e3,
    }


#: The fields that enter :func:`outputs` directly, not only through the states.
_OUTPUT_FIELDS = ("k_uh", "a_leak_up", "c_air", "x_stuck")


_SCALE = np.array([1e-3, 1e-3, 1e-3, 1e3, 1.0, 1.0, 1.0, 1.0, 1.0])
#: fsolve's start for the nominal plant (scaled state: L/s, L/s, L, kPa, degC x 5)
_GUESS = np.array([0.53, 0.53, 0.0, 76.0, 93.7, 89.06, 88.9, 85.45, 89.06])


def _solve_steady(p: PlantParams, inventory: float, z0: np.ndarray) -> np.ndarray | None:
    """Scaled steady state of ``p`` by fsolve from ``z0``, or None if it does not converge."""
    rscale = np.array([1e-3 / p.I_e * 1e3, 1e-3 / p.I_ro * 1e3, 1.0, 1.0,
                       1e-3, 1e-3, 1e-3, 1e-3, 1e-3])

    f = rhs_for(p)

    def eqs(z: np.ndarray) -> np.ndarray:
        y = z * _SCALE
        r = np.array(f(0.0, y)) / rscale
        r[2] = (y[2] + p.C_lh * y[3] - inventory) / 1e-6  # inventory instead of dq_top
        return r

    z, _info, ier, _msg = fsolve(eqs, z0, full_output=True, xtol=1e-13)
    if ier != 1 or not np.all(np.isfinite(z)) or np.max(np.abs(eqs(z))) > 1e-6:
        return None
    return z


def _interpolate(a: PlantParams, b: PlantParams, lam: float) -> PlantParams:
    """The plant a fraction ``lam`` of the way from ``a`` to ``b`` (every float field)."""
    out = {}
    for f in fields(PlantParams):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        out[f.name] = vb if (va != va or vb != vb) else va + lam * (vb - va)
    return replace(a, **out)


def _continuation(p: PlantParams, inventory: float) -> np.ndarray | None:
    """Steady state of ``p`` by continuation from the nominal plant's.

    The plant is moved from the nominal parameters to ``p`` in steps, each solved from the
    previous solution; a failed step is halved (down to 1/1024 of the way).  This finds
    the operating point of strongly perturbed plants (e.g. +-20 % on every parameter,
    where the thermostat may end at a limit), which fsolve from the nominal guess misses.
    """
    nominal = PlantParams()
    z = _solve_steady(replace(nominal, x_stuck=p.x_stuck) if p.x_stuck == p.x_stuck
                      else nominal, 0.0, _GUESS)
    if z is None:  # pragma: no cover - the nominal plant always solves
        return None
    start = replace(nominal, x_stuck=p.x_stuck)
    lam, step = 0.0, 0.25
    while lam < 1.0:
        nxt = min(1.0, lam + step)
        inv = inventory * nxt
        trial = _solve_steady(_interpolate(start, p, nxt), inv, z)
        if trial is None:
            step /= 2.0
            if step < 1.0 / 1024:
                return None
            continue
        z, lam, step = trial, nxt, min(0.5, step * 2.0)
    return z


def _vent(p: PlantParams, inventory: float, z: np.ndarray) -> tuple[np.ndarray, float]:
    """The steady state after the pressure cap has vented, and the vented volume [m^3].

    At a fixed inventory a hot plant may sit above the cap's relief pressure
    ``P_cap``; it is then no steady state, since the cap vents coolant until the top
    tank is back at ``P_cap`` (a real radiator does this on its first warm-up).  The
    inventory is lowered by Newton steps on the air law (``P_top + p_atm`` inversely
    proportional to the air volume, convex in the inventory, so the steps approach
    from above) until the excess is below 1 Pa.
    """
    inv = inventory
    for _ in range(50):
        o = outputs(z * _SCALE, p)
        gauge = float(o["P_top"]) * 1e3 - p.p_atm
        excess = gauge - p.P_cap
        if excess <= 1.0:
            return z, inventory - inv
        step = excess * float(o["V_air_L"]) * 1e-3 / (gauge + p.p_atm)
        nxt = None
        for _halving in range(12):  # a failed solve: half the step, from the last state
            nxt = _solve_steady(p, inv - step, z)
            if nxt is not None:
                break
            step /= 2.0
        if nxt is None:
            break
        z, inv = nxt, inv - step
    raise ValueError(f"p: the top tank sits {excess / 1e3:.1f} kPa above the cap's relief "
                     f"pressure and no vented steady state was found")


def steady_state(p: PlantParams | None = None, inventory: float = 0.0) -> SteadyState:
    """Steady state with the coolant inventory ``q_top + C_lh p2`` fixed.

    docs/cooling_model.md section 6 gives the resulting operating point.  The nine
    balance equations are solved by ``scipy.optimize.fsolve`` from the nominal
    operating point; if that fails (a strongly perturbed plant, or a thermostat that
    ends at a limit), by continuation from the nominal plant to ``p``.

    Parameters
    ----------
    p : PlantParams, optional
        Parameters (nominal if None).  Leak areas must be zero.
    inventory : float
        Coolant stored in the top tank and lower hose relative to the cold fill
        [m^3] (0: the loop as filled cold).

    Returns
    -------
    SteadyState
        ``state`` (9 floats, :data:`STATE_NAMES`) and ``outputs`` (T1, T2, P1,
        P2 [kPa abs], Q_lps [L/s], x, V_air_L [L], heat flows [W], and
        ``vented_L`` [L]: the coolant the pressure cap let out, when the plant at
        the given inventory would sit above the cap's relief pressure ``P_cap``;
        the steady state is then the one at ``P_cap``, the inventory lowered by that).

    Raises
    ------
    ValueError
        If a leak is open or no steady state is found.

    Examples
    --------
    >>> from dataclasses import replace
    >>> ss = steady_state(replace(PlantParams(), Qin=6400.0))   # 20 % less heat
    >>> round(ss.outputs["T2"], 1), round(ss.outputs["x"], 3)    # thermostat near closed
    (86.5, 0.038)
    """
    p = PlantParams() if p is None else p
    if p.a_leak > 0 or p.a_leak_rad > 0 or p.a_leak_up > 0:
        raise ValueError("p: a steady state needs closed leaks "
                         "(a_leak = a_leak_rad = a_leak_up = 0)")
    z = _solve_steady(p, inventory, _GUESS)
    if z is None:
        z = _continuation(p, inventory)
    if z is None:
        raise ValueError("p: no steady state found (fsolve from the nominal point and "
                         "continuation from the nominal plant both failed)")
    z, vented = _vent(p, inventory, z)
    y = z * _SCALE
    o = {k: float(np.asarray(v)) for k, v in outputs(y, p).items()}
    o["vented_L"] = vented * 1e3
    G_rad = p.G_rad_nat + (p.G_rad0 - p.G_rad_nat) * p.s_fan
    o.update({
        "q_radiator_W": G_rad * (y[7] - p.T_amb), "q_block_surface_W": p.Gme * (y[4] - p.T_amb),
        "q_housing_W": p.Gth * (y[6] - p.T_amb),
        "pump_head_kPa": (p.s_pump ** 2 * p.H0 - p.s_pump * p.R_pump * y[0]) / 1e3,
    })
    return SteadyState(state=y, outputs=o)


_RAMPABLE = set(_RAMP_ORDER)
_INERTIA = {"I_e": 0, "I_ro": 1}


def simulate_plant(p: PlantParams, events: tuple[FaultEvent, ...], duration: float,
                   dt: float = SAMPLE_TIME, y0: np.ndarray | None = None,
                   rtol: float = 1e-7, atol: float | None = None) -> pd.DataFrame:
    """Integrate the plant from steady state through the fault ``events``.

    The run is split at every event start and ramp end; each segment is
    integrated with ``scipy.integrate.solve_ivp(method='LSODA')`` (stiff:
    14.6 Hz hydraulic mode against a 700 s thermal mode; docs/cooling_model.md section 8).

    Parameters
    ----------
    p : PlantParams
        Parameters before the first event.
    events : tuple of FaultEvent
        Parameter changes, applied in time order.
    duration : float
        Length of the run [s].
    dt : float
        Output sample time [s].
    y0 : array, optional
        Initial state (default: :func:`steady_state` of ``p``).

    Returns
    -------
    DataFrame
        ``time`` [s] on the grid ``k dt``, then T1, T2 [degC], P1, P2 [kPa abs],
        Q_lps, x, V_air_L, T_m, T_r, P_top and the raw states.

    Examples
    --------
    >>> df = simulate_plant(PlantParams(), (), duration=1.0)
    >>> len(df), round(float(df['T1'].iloc[-1]), 1)
    (51, 88.9)
    """
    if duration <= 0 or dt <= 0:
        raise ValueError(f"duration, dt: expected > 0, got {duration}, {dt}")
    names = {f.name for f in fields(PlantParams)}
    for e in events:
        if e.field not in names:
            raise ValueError(f"events: unknown plant field {e.field!r}")
        if e.ramp > 0 and e.field not in _RAMPABLE:
            raise ValueError(f"events: field {e.field!r} can only change as a step (ramp=0)")
        if not 0.0 <= e.time <= duration:
            raise ValueError(f"events: time {e.time} outside the run [0, {duration}]")
    n = int(round(duration / dt)) + 1
    tgrid = np.arange(n) * dt
    # a copy: an inertance step must never change the caller's y0
    y = steady_state(p).state if y0 is None else np.array(y0, dtype=float)
    if atol is None:
        atol_v = np.array([1e-10, 1e-10, 1e-10, 1e-2, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7])
    else:
        atol_v = atol
    # segments
    evs = sorted(events, key=lambda e: e.time)
    cuts: list[tuple[float, Any]] = []  # (time, action)
    for e in evs:
        cuts.append((e.time, ("start", e)))
        if e.ramp > 0:
            cuts.append((e.time + e.ramp, ("end", e)))
    cuts.sort(key=lambda c: c[0])
    out = np.empty((n, 9))
    filled = 0
    t = 0.0
    params = p
    ramp_spec = None
    bounds = [c[0] for c in cuts if c[0] < duration] + [duration]
    actions = [c[1] for c in cuts if c[0] < duration]
    for i, tb in enumerate(bounds):
        if tb > t:
            last = tb >= duration
            mask = (tgrid >= t - 1e-9) & ((tgrid < tb - 1e-9) | last)
            te = tgrid[mask]
            te_all = np.append(te, tb) if (len(te) == 0 or te[-1] < tb - 1e-12) else te
            te_all = np.clip(te_all, t, tb)
            sol = solve_ivp(rhs_for(params, ramp_spec), (t, tb), y, method="LSODA",
                            t_eval=te_all, rtol=rtol, atol=atol_v)
            if not sol.success:  # pragma: no cover
                raise RuntimeError(f"integration failed at t={t}: {sol.message}")
            k = len(te)
            out[filled:filled + k] = sol.y.T[:k]
            filled += k
            y = sol.y[:, -1].copy()
            t = tb
        if i >= len(actions):
            break
        kind, e = actions[i]
        if kind == "start":
            if e.ramp > 0:
                v0 = getattr(params, e.field)
                if e.field == "x_stuck" and v0 != v0:  # regulating: jam from the current x
                    v0 = float(outputs(y, params)["x"])
                ramp_spec = (e.field, v0, e.value, e.time, e.time + e.ramp)
            else:
                old = getattr(params, e.field)
                params = replace(params, **{e.field: e.value})
                if e.field in _INERTIA:
                    j = _INERTIA[e.field]
                    y[j] = y[j] * old / e.value
        else:  # end of ramp
            params = replace(params, **{e.field: e.value})
            ramp_spec = None
    if filled != n:  # pragma: no cover
        raise RuntimeError(f"internal error: {filled} of {n} samples")
    df = pd.DataFrame({"time": tgrid})
    # outputs use the parameters valid at each sample: recompute per segment
    o = _outputs_piecewise(out, p, evs, tgrid)
    for k, v in o.items():
        df[k] = v
    for j, name in enumerate(STATE_NAMES):
        df[name] = out[:, j]
    return df


def _outputs_piecewise(out: np.ndarray, p: PlantParams, evs: list[FaultEvent],
                       tgrid: np.ndarray) -> dict[str, np.ndarray]:
    """Outputs with the fields of :data:`_OUTPUT_FIELDS` valid at each sample.

    Each such field follows its events: a step at the event time, or a linear change
    over the ramp.  A ramped ``x_stuck`` moves the valve linearly from the opening it
    had at the fault time (the regulated one, or the stuck one before).
    """
    series: dict[str, np.ndarray] = {}
    for e in evs:
        if e.field not in _OUTPUT_FIELDS:
            continue
        cur = series.get(e.field)
        if cur is None:
            cur = np.full(len(tgrid), float(getattr(p, e.field)))
        i0 = int(np.searchsorted(tgrid, e.time - 1e-12))
        v0 = cur[i0] if i0 < len(cur) else cur[-1]
        if e.field == "x_stuck" and v0 != v0:  # regulating until now: its own opening
            x_before = outputs(out.T, p, series)["x"]
            v0 = float(x_before[min(i0, len(tgrid) - 1)])
            # before the fault the valve regulates: keep NaN there
        frac = np.clip((tgrid - e.time) / e.ramp, 0.0, 1.0) if e.ramp > 0 else \
            (tgrid >= e.time - 1e-12).astype(float)
        m = tgrid >= e.time - 1e-12
        cur = cur.copy()
        cur[m] = v0 + (e.value - v0) * frac[m]
        series[e.field] = cur
    return outputs(out.T, p, series)
