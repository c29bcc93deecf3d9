"""The cooling system's diagnosis model: bond graph and temporal causal graph.

A reconstruction of the testbed of Manders et al. (2000, Sec. III) from its
component list and sensor positions (the original bond graph of Feenstra et
al. is not public; docs/cooling_model.md section 9).  The bond graph is data
(:data:`HYDRAULIC`, :data:`THERMAL`, :data:`COUPLINGS`), read by
:func:`cooling_bond_graph`; every number the model needs (time constants,
coupling signs) is computed from the plant parameters of :mod:`.constants` at
the plant's operating point, so the diagnosis model and the simulator cannot
drift apart.  Hydraulic bond graph (effort = piezometric gauge
pressure, flow = volume flow):

* ``1_E`` (flow ``Q_e``): Se:Hpump, R:Rpump, R:Rhose_lo, R:Rblock, R:Rthermo
  (modulated by the wax temperature), I:Ipump;
* ``0_P1`` (effort ``P1``): the upper-hose leak as a flow source ``Leak_up``
  with parameter Rleak_up (nominally closed: an R = infinity whose flow does not
  depend on P1 to first order, so it is a source);
  ``1_UH`` (flow ``Q_uh``): R:Rhose_up;
* ``0_TOP`` (effort ``P_top``): C:Crad (air pocket, its effort also rises with
  the coolant temperatures: thermal expansion), R:Rleak_rad;
* ``1_RO`` (flow ``Q_ro``): I:Irad_out, R:Rrad;
* ``0_LH`` (effort ``P2``): C:Chose_lo, R:Rleak.

Thermal pseudo bond graph (effort = temperature above ambient, flow = heat
rate): ``0_M`` (``T_m``: Cm, Sf:Qin, R:Gme), ``1_J`` (R:Gj) to ``0_B``
(``T_b`` = T2: Cb), ``0_TH`` (``T_th`` = T1: Cth, R:Gth), ``0_R`` (``T_r``:
Cr, R:Grad), wax ``0_W`` (``T_wax``: Cwax).  Couplings: advection sources
MSf ``q_adv_b``, ``q_adv_th``, ``q_adv_r`` modulated by the flows ``Q_e``,
``Q_uh`` and the temperatures (signs from the nominal T_r < T_b, T_th > T_r),
the wax heat flow modulated by ``T_b - T_wax``, Rthermo modulated by
``T_wax`` (hotter wax opens the valve: -1) and the air-pocket pressure by
every coolant temperature (+1).

**Which storage elements are fast.**  Storage elements whose time constant is
below the 0.02 s sample time cannot be resolved by the sensors and are taken
to zero in the diagnosis model (Mosterman's parametrized causality; the paper's
Sec. V: "a parameter change that results in transients with dynamic effects
exceeding the measurement bandwidth ... should correspond to a structural
change in the model").  From the plant parameters at the operating point
(:func:`time_constants`, incremental resistances 2 k Q at Q = 0.53 L/s):
Ipump / R_E = 12.6 ms and
Chose_lo * R_E = 17.5 ms are below 20 ms; Irad_out / Rrad = 94 ms, the thermal
capacities (>= 0.57 s) and Crad are resolved.  ``fast='auto'`` (default)
therefore removes Chose_lo and Ipump (docs/cooling_model.md section 10).  With
only Chose_lo fast (the "hybrid" TCG) P1 cannot jump under Rleak-, so the large leak's
'?' on P1 would refute the true fault; with full causality (``fast=()``)
neither pressure can jump.

**Defaults of** :func:`cooling_model` **and why** (checked with the real pipeline
on every testbed scenario, seeds 0-2): ``fast='auto'`` (above);
``negligible='auto'`` drops the flow -> housing-advection edge
``Q_e -> q_adv_th`` (gain rho*cp*(T_b - T_th), 0.17 K: its sign is not what
T1 sees; docs/cooling_model.md section 11); ``lag=True`` (3 s thermocouples);
``expansion='mean'`` (thermal expansion through the coolant's mean
temperature, below); ``faults='paper'``.

**Thermal expansion through the mean coolant temperature.**  The air pocket
depends on the coolant temperatures only through their volume-weighted mean
T_bar = sum_i V_i T_i / V (docs/cooling_model.md section 4: V_air = V_air_cold -
q_top - beta V (T_bar - T_fill)).  Summing the storages Cb, Cth, Cr of the thermal
pseudo bond graph (:meth:`~transcend_lab.model.bondgraph.BondGraph.add_aggregate`),
rho cp V dT_bar/dt = q_j - q_thl - q_rej + (q_adv_b + q_adv_th + q_adv_r),
and the advection terms telescope: rho cp [Q_e (T_r - T_b) + Q_e (T_b - T_th)
+ Q_uh (T_th - T_r)] = 0 (Q_uh = Q_e with the upper-hose leak closed; equal
rho cp).  So ``T_bar`` is a node with integrating edges from the boundary heat
flows only (q_j +, q_thl -, q_rej -) and one instantaneous edge T_bar -> P_top
(+, +2.0 kPa/K).  Separate edges T_b, T_th, T_r -> P_top cannot see the
cancellation: a flow change cools the block coolant and warms the radiator
coolant with the mean unchanged, and the opposite-signed paths give spurious
'.' (with ``expansion=True`` Rhose_up- survives the large leak).

``expansion='mean'`` is the default on physical grounds; on the testbed
(pipeline, seeds 0-2) it keeps the same faults as the earlier
``('T_r',)``: 33 of 39 (``False``: 30, fan_failure 0/3), the large leak exactly
{Irad_out+, Rleak-} in 20/20 seeds and the small leak with Rleak- in 20/20.

Examples
--------
>>> tcg = cooling_model()
>>> sorted(tcg.measurements.items())
[('P1', 'P1'), ('P2', 'P2'), ('T1', 'T1m'), ('T2', 'T2m')]
>>> from transcend_lab.diagnosis.signatures import predict_signatures
>>> {m: str(s) for m, s in predict_signatures(tcg, 'Rleak-', order=2).items()}
{'P1': '-..', 'P2': '-..', 'T1': '000', 'T2': '00+'}
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from functools import lru_cache

import numpy as np

from ...model.bondgraph import BondGraph
from ...model.tcg import TemporalCausalGraph
from ...monitor.config import MonitorConfig
from .constants import FAULT_PARAMETERS, PAPER_FAULTS, SAMPLE_TIME, SENSORS, PlantParams
from .testbed.plant import steady_state

__all__ = ["cooling_bond_graph", "cooling_model", "time_constants", "coupling_delta_t",
           "TIME_CONSTANTS", "FAULT_PARAMETERS", "SAMPLE_TIME", "PAPER_FAULTS",
           "COUPLING_DELTA_T", "NEGLIGIBLE_DELTA_T", "NEGLIGIBLE_COUPLINGS", "HYDRAULIC",
           "THERMAL", "COUPLINGS", "JUMP_RESOLUTION", "NEGLIGIBLE_PRESSURE_DROP",
           "upper_hose_drop", "ringing_half_periods", "RINGING_HALF_PERIODS",
           "MEDIAN_REACH"]


# --------------------------------------------------------------------------- numbers


@lru_cache(maxsize=8)
def _operating_point(p: PlantParams) -> dict[str, float]:
    ss = steady_state(p)
    names = ("Q_e", "Q_ro", "q_top", "p2", "T_m", "T_b", "T_th", "T_r", "T_wax")
    return {**dict(zip(names, map(float, ss.state), strict=True)),
            "x": float(ss.outputs["x"])}


def time_constants(params: PlantParams | None = None) -> dict[str, float]:
    """Time constants [s] of the storage elements at the plant's operating point.

    Computed from the plant parameters (:class:`~.constants.PlantParams`) and
    the steady state the simulator computes for them, never re-typed:
    inertances and the lower-hose compliance against the incremental
    resistance ``R_E = 2 (k_hlo + k_block + k_th(x) + k_uh) Q + s R_pump`` of the
    engine branch, the radiator outflow against ``2 k_rad Q``, each coolant
    volume against its advection ``rho cp Q`` plus its conductances, the metal
    against its two conductances (docs/cooling_model.md section 10).

    >>> tc = time_constants()
    >>> round(tc['Ipump'] * 1e3, 1), round(tc['Chose_lo'] * 1e3, 1), round(tc['Irad_out'], 3)
    (12.6, 17.5, 0.094)
    """
    p = PlantParams() if params is None else params
    op = _operating_point(p)
    q, x = op["Q_e"], op["x"]
    k_th = p.k_th_open / (x * x)
    r_e = 2.0 * (p.k_hlo + p.k_block + k_th + p.k_uh) * q + p.s_pump * p.R_pump
    rho_c = p.rho * p.cp
    g_rad = p.G_rad_nat + (p.G_rad0 - p.G_rad_nat) * p.s_fan
    return {
        "Ipump": p.I_e / r_e,
        "Chose_lo": p.C_lh * r_e,
        "Irad_out": p.I_ro / (2.0 * p.k_rad * q),
        "Cth": p.V_th / q,
        "Cb": p.V_b * rho_c / (p.Gj + rho_c * q),
        "Cr": p.V_r * rho_c / (g_rad + rho_c * q),
        "Cm": p.Cm / (p.Gj + p.Gme),
        "Cwax": p.tau_wax,
        "Crad": float("inf"),  # no resistive path to atmosphere with the leaks closed
    }


def ringing_half_periods(params: PlantParams | None = None) -> dict[str, float]:
    """Half-period [s] of the lower-hose ringing, for each inertance that rings in it.

    The lower hose's compliance ``C_lh`` joins the radiator outflow inertance
    ``I_ro`` and the engine branch's ``I_e`` (docs/cooling_model.md section 2.3).
    Linearised at the plant's operating point, with the incremental resistances of
    :func:`time_constants` (``2 k_rad Q`` and ``R_E``), the three states
    ``(Q_ro, Q_e, p2)`` have one complex pair of eigenvalues ``-a +/- i w``: an
    under-damped mode of half-period ``pi / w``.  A change of either inertance
    (momentum conserved) shows at P1 and P2 as this ringing only; an inertance
    stores no coolant, so no steady state moves.  Empty if the mode is not
    under-damped.

    >>> {k: round(v * 1e3, 1) for k, v in ringing_half_periods().items()}
    {'Irad_out': 35.0, 'Ipump': 35.0}
    """
    p = PlantParams() if params is None else params
    op = _operating_point(p)
    q, x = op["Q_e"], op["x"]
    r_e = 2.0 * (p.k_hlo + p.k_block + p.k_th_open / (x * x) + p.k_uh) * q + p.s_pump * p.R_pump
    r_ro = 2.0 * p.k_rad * q
    a = np.array([[-r_ro / p.I_ro, 0.0, -1.0 / p.I_ro],
                  [0.0, -r_e / p.I_e, 1.0 / p.I_e],
                  [1.0 / p.C_lh, -1.0 / p.C_lh, 0.0]])
    w = float(np.max(np.linalg.eigvals(a).imag))
    if w <= 0.0:
        return {}
    return {"Irad_out": math.pi / w, "Ipump": math.pi / w}


def coupling_delta_t(params: PlantParams | None = None) -> dict[tuple[str, str], float]:
    """Temperature difference [K] that sets the gain ``rho cp dT`` of each flow -> advection edge.

    At the plant's operating point: ``T_r - T_b`` for the block inflow,
    ``T_b - T_th`` for the housing, ``T_th - T_r`` for the radiator inflow.

    >>> {k[1]: round(v, 2) for k, v in coupling_delta_t().items()}
    {'q_adv_b': -3.61, 'q_adv_th': 0.17, 'q_adv_r': 3.44}
    """
    op = _operating_point(PlantParams() if params is None else params)
    return {
        ("Q_e", "q_adv_b"): op["T_r"] - op["T_b"],
        ("Q_e", "q_adv_th"): op["T_b"] - op["T_th"],
        ("Q_uh", "q_adv_r"): op["T_th"] - op["T_r"],
    }


#: Storage-element time constants [s] at the nominal operating point (:func:`time_constants`).
TIME_CONSTANTS: dict[str, float] = time_constants()

#: :func:`ringing_half_periods` of the nominal plant [s].
RINGING_HALF_PERIODS: dict[str, float] = ringing_half_periods()

#: :func:`coupling_delta_t` of the nominal plant.
COUPLING_DELTA_T: dict[tuple[str, str], float] = coupling_delta_t()

#: Time resolution [s] of the '?' label: a first-order response faster than one
#: diagnosis step (Manders et al. 2000, Sec. IV: the '?' test is "designed to detect a
#: discontinuous change within one TRANSCEND step") cannot be told from a jump.
JUMP_RESOLUTION: float = 1.0

#: Shortest excursion [s] the monitor's default median filter passes at every
#: sampling phase: a lobe must hold (m + 1) / 2 = 3 of the m = 5 samples,
#: 3 x 20 ms (docs/signals.md section 3).  A ringing whose half-period is shorter
#: can lose its first lobe in the filter, and the sign of what remains depends on
#: the sampling phase.
MEDIAN_REACH: float = (MonitorConfig.median_length + 1) // 2 * SAMPLE_TIME

#: Bound (K) on |dT| below which a flow -> advection coupling is negligible.
#: Through such an edge a flow change dQ moves the downstream temperature by at
#: most |dT| * |dQ|/Q, i.e. < 0.5 K even if the flow stops, while the order-2
#: path through the upstream temperature (dT ~ 3.5 K) moves it by several K;
#: the order-1 sign is then not what the sensor sees (a sign that cannot be
#: fixed reliably is unknown: docs/cooling_model.md section 11).
NEGLIGIBLE_DELTA_T: float = 0.5


def negligible_couplings(params: PlantParams | None = None) -> tuple[tuple[str, str], ...]:
    """The flow -> advection couplings with ``|dT| <`` :data:`NEGLIGIBLE_DELTA_T`.

    >>> negligible_couplings()
    (('Q_e', 'q_adv_th'),)
    """
    return tuple(k for k, dt in coupling_delta_t(params).items()
                 if abs(dt) < NEGLIGIBLE_DELTA_T)


#: Pressure drop [kPa] below which a resistor cannot set the sign of a pressure
#: deviation: twice the pressure sensors' noise (docs/cooling_model.md section 7).
NEGLIGIBLE_PRESSURE_DROP: float = 2.0 * next(s.sigma for s in SENSORS if s.unit == "kPa")


def upper_hose_drop(params: PlantParams | None = None) -> float:
    """Pressure drop [kPa] over the upper hose at the operating point, ``k_uh Q^2``.

    In the diagnosis model (Chose_lo and Ipump fast) a change of the loop flow
    reaches P1 only through this drop, P1 = P_top + k_uh Q^2; at 0.28 kPa it is
    below the pressure noise, and the same flow change also fills or drains the
    top tank during the fast elements' 10-20 ms transients, which the reduced
    model cannot see (docs/cooling_model.md section 11).

    >>> round(upper_hose_drop(), 2)
    0.28
    """
    p = PlantParams() if params is None else params
    return p.k_uh * _operating_point(p)["Q_e"] ** 2 / 1e3


#: Couplings dropped by default (``negligible='auto'``): only Q_e -> q_adv_th
#: (|T_b - T_th| = 0.17 K; the other two have 3.4-3.6 K).
NEGLIGIBLE_COUPLINGS: tuple[tuple[str, str], ...] = negligible_couplings()


# --------------------------------------------------------------------------- the netlist

#: Hydraulic bond graph (effort: piezometric gauge pressure, flow: volume flow), in
#: build order.  Junctions ``(kind, name, label)`` with kind '0'/'1'; elements
#: ``(kind, name, fault parameter or None)``; then the bonds ``(tail, head)``
#: (power from tail to head).  ``Leak_up`` is the upper-hose leak as a flow
#: source into 0_P1 (nominally closed; Rleak_up+ raises its outflow).
HYDRAULIC: dict[str, tuple] = {
    "nodes": (
        ("1", "1_E", "Q_e"), ("Se", "Hpump", "Hpump"), ("R", "Rpump", None),
        ("R", "Rhose_lo", "Rhose_lo"), ("R", "Rblock", "Rblock"), ("R", "Rthermo", "Rthermo"),
        ("I", "Ipump", "Ipump"),
        ("0", "0_P1", "P1"), ("Sf", "Leak_up", "Rleak_up"),
        ("1", "1_UH", "Q_uh"), ("R", "Rhose_up", "Rhose_up"),
        ("0", "0_TOP", "P_top"), ("C", "Crad", "Crad"), ("R", "Rleak_rad", "Rleak_rad"),
        ("1", "1_RO", "Q_ro"), ("I", "Irad_out", "Irad_out"), ("R", "Rrad", "Rrad"),
        ("0", "0_LH", "P2"), ("C", "Chose_lo", None), ("R", "Rleak", "Rleak"),
    ),
    "bonds": (
        ("Hpump", "1_E"), ("1_E", "Rpump"), ("1_E", "Rhose_lo"), ("1_E", "Rblock"),
        ("1_E", "Rthermo"), ("1_E", "Ipump"), ("0_LH", "1_E"), ("1_E", "0_P1"),
        ("Leak_up", "0_P1"), ("0_P1", "1_UH"), ("1_UH", "Rhose_up"), ("1_UH", "0_TOP"),
        ("0_TOP", "Crad"), ("0_TOP", "Rleak_rad"), ("0_TOP", "1_RO"), ("1_RO", "Irad_out"),
        ("1_RO", "Rrad"), ("1_RO", "0_LH"), ("0_LH", "Chose_lo"), ("0_LH", "Rleak"),
    ),
}

#: Thermal pseudo bond graph (effort: temperature, flow: heat rate), same layout;
#: the R elements are heat conductances (their parameter is 1/R).
THERMAL: dict[str, tuple] = {
    "nodes": (
        ("0", "0_M", "T_m"), ("C", "Cm", None), ("Sf", "Qin", None), ("G", "Gme", None),
        ("1", "1_J", "q_j"), ("G", "Gj", None),
        ("0", "0_B", "T_b"), ("C", "Cb", None), ("Sf", "q_adv_b", None),
        ("0", "0_TH", "T_th"), ("C", "Cth", None), ("Sf", "q_adv_th", None), ("G", "Gth", None),
        ("0", "0_R", "T_r"), ("C", "Cr", None), ("Sf", "q_adv_r", None),
        ("G", "Grad", "Grad"),
        ("0", "0_W", "T_wax"), ("C", "Cwax", None), ("Sf", "q_wax", None),
    ),
    "bonds": (
        ("Qin", "0_M"), ("0_M", "Cm"), ("0_M", "Gme"), ("0_M", "1_J"), ("1_J", "Gj"),
        ("1_J", "0_B"), ("0_B", "Cb"), ("q_adv_b", "0_B"), ("q_adv_th", "0_TH"),
        ("0_TH", "Cth"), ("0_TH", "Gth"), ("q_adv_r", "0_R"), ("0_R", "Cr"), ("0_R", "Grad"),
        ("q_wax", "0_W"), ("0_W", "Cwax"),
    ),
}

#: Signal couplings ``(variable, modulated element, gain)``: advection
#: ``q = rho cp Q (T_upstream - T)`` (flow signs from the nominal T_r < T_b,
#: T_b > T_th, T_th > T_r), the wax pellet in the block outflow, and the
#: thermostat valve opened by hotter wax.
COUPLINGS: tuple[tuple[str, str, int], ...] = (
    ("Q_e", "q_adv_b", -1), ("T_r", "q_adv_b", +1), ("T_b", "q_adv_b", -1),
    ("Q_e", "q_adv_th", +1), ("T_b", "q_adv_th", +1), ("T_th", "q_adv_th", -1),
    ("Q_uh", "q_adv_r", +1), ("T_th", "q_adv_r", +1), ("T_r", "q_adv_r", -1),
    ("T_b", "q_wax", +1), ("T_wax", "q_wax", -1),
    ("T_wax", "Rthermo", -1),
)

#: Coolant temperatures whose thermal expansion compresses the air pocket.
COOLANT_TEMPERATURES: tuple[str, ...] = ("T_b", "T_th", "T_r")
#: Thermocouples: measured node, coolant temperature it lags behind.
THERMOCOUPLES: tuple[tuple[str, str, str], ...] = (("T1", "T1m", "T_th"), ("T2", "T2m", "T_b"))


def _check_faults(faults: Iterable[str] | None) -> set[str]:
    keep = set(FAULT_PARAMETERS if faults is None else faults)
    unknown = keep - set(FAULT_PARAMETERS)
    if unknown:
        raise ValueError(f"faults: unknown parameter(s) {sorted(unknown)}; known: "
                         f"{', '.join(FAULT_PARAMETERS)}")
    return keep


def _expansion_edges(expansion: str | bool | Iterable[str]) -> tuple[str, ...] | None:
    """Coolant temperatures with an expansion edge, or None for the mean-temperature form."""
    temps = COOLANT_TEMPERATURES
    if isinstance(expansion, str):
        if expansion == "mean":
            return None
        raise ValueError(f"expansion: expected 'mean', a bool or a subset of {temps}, "
                         f"got {expansion!r}")
    if expansion is True:
        return temps
    if expansion is False or expansion is None:
        return ()
    out = tuple(expansion)
    if not set(out) <= set(temps):
        raise ValueError(f"expansion: expected a bool or a subset of {temps}, got {expansion!r}")
    return out


def _add_netlist(bg: BondGraph, netlist: dict[str, tuple], keep: set[str]) -> None:
    for kind, name, label in netlist["nodes"]:
        if kind in ("0", "1"):
            bg.add_junction(kind, name, label)
        elif kind == "G":  # a heat conductance: an R element whose parameter is 1/R
            bg.add_element("R", name, label if label in keep else None, conductance=True)
        else:
            bg.add_element(kind, name, label if label in keep else None)
    for tail, head in netlist["bonds"]:
        bg.add_bond(tail, head)


def cooling_bond_graph(lag: bool = False, expansion: str | bool | Iterable[str] = True,
                       faults: Iterable[str] | None = None,
                       negligible: Iterable[tuple[str, str]] = ()) -> BondGraph:
    """The cooling system's bond graph (hydraulic + thermal pseudo bond graph + couplings).

    Parameters
    ----------
    lag : bool
        Add the thermocouples' first-order lag (tau 3 s, docs/cooling_model.md
        section 7) as storage elements ``T1m``/``T2m`` fed by the coolant
        temperatures, and measure those instead of the coolant temperatures.
    expansion : 'mean', bool or iterable of str
        Thermal-expansion couplings into the air-pocket pressure: ``'mean'`` =
        from the aggregate ``T_bar`` (the summed coolant storages Cb + Cth + Cr,
        advection internal; see :func:`cooling_model`), True = from every
        coolant temperature (``T_b``, ``T_th``, ``T_r``), or a subset.
    faults : iterable of str, optional
        Parameters that are fault candidates (default: every one of
        :data:`~.constants.FAULT_PARAMETERS`); the others stay in the graph
        without a fault label.
    negligible : iterable of (variable, element)
        Modulation edges left out (negligible nonlinear couplings, e.g.
        :data:`NEGLIGIBLE_COUPLINGS`).

    >>> bg = cooling_bond_graph()
    >>> sorted(bg.sensors)
    ['P1', 'P2', 'T1', 'T2']
    """
    keep = _check_faults(faults)
    drop = set()
    for pair in negligible:
        if not (isinstance(pair, tuple) and len(pair) == 2):
            raise ValueError(f"negligible: expected (variable, element) pairs, got {pair!r}")
        drop.add(pair)
    temps = _expansion_edges(expansion)
    bg = BondGraph()
    _add_netlist(bg, HYDRAULIC, keep)
    _add_netlist(bg, THERMAL, keep)
    couplings = list(COUPLINGS)
    if temps is None:
        # total coolant heat H = rho cp (V_b T_b + V_th T_th + V_r T_r) (Cb + Cth + Cr
        # summed); the advection terms telescope for Q_uh = Q_e, so only the boundary
        # flows q_j, q_thl, q_rej change T_bar = H / (rho cp V) (module docstring)
        bg.add_aggregate("T_bar", ("Cb", "Cth", "Cr"),
                         internal=("q_adv_b", "q_adv_th", "q_adv_r"))
        couplings.append(("T_bar", "Crad", +1))  # +2.0 kPa per K of mean coolant temperature
    else:
        couplings += [(t, "Crad", +1) for t in temps]
    if lag:
        for _, node, source in THERMOCOUPLES:
            bg.add_junction("0", f"0_{node}", node)
            bg.add_element("C", f"C_{node}")
            bg.add_element("Sf", f"q_{node}")
            bg.add_bond(f"q_{node}", f"0_{node}")
            bg.add_bond(f"0_{node}", f"C_{node}")
            couplings += [(source, f"q_{node}", +1), (node, f"q_{node}", -1)]
    dropped = {(var, el) for var, el, _ in couplings if (var, el) in drop}
    for var, el, gain in couplings:
        if (var, el) not in drop:
            bg.add_modulation(var, el, gain)
    bg.add_sensor("P1", "P1")
    bg.add_sensor("P2", "P2")
    for name, node, source in THERMOCOUPLES:
        bg.add_sensor(name, node if lag else source)
    if drop - dropped:
        raise ValueError(f"negligible: no such coupling(s) {sorted(drop - dropped)}")
    return bg


def cooling_model(fast: str | Iterable[str] = "auto", lag: bool = True,
                  expansion: str | bool | Iterable[str] = "mean",
                  faults: str | Iterable[str] | None = None,
                  sample_time: float = SAMPLE_TIME,
                  negligible: str | Iterable[tuple[str, str]] = "auto",
                  negligible_as: str = "drop",
                  jump_resolution: float | None = None,
                  ringing_resolution: float | None = None) -> TemporalCausalGraph:
    """The TCG of the cooling system's diagnosis model, measurements T1 T2 P1 P2.

    **Default fault set: the paper's components.**  Manders et al. (2000,
    Sec. III) name the components that can fail: the hoses, the radiator, the
    thermostat and the pump; :data:`PAPER_FAULTS` holds their parameters.  The
    paper's large-leak result (Sec. IV: exactly {Rleak-, Irad_out+} after
    step 2, temperatures still '0') is only possible with that model.  The
    extended set (``faults='all'`` or
    ``faults=FAULT_PARAMETERS``, docs/cooling_model.md section 8) adds ``Crad`` (air
    pocket) and ``Rleak_up``
    (upper-hose leak); ``Crad+`` and ``Rleak_up-`` have pressure signatures
    identical to ``Rleak-`` (abrupt drop of P1 and P2, then a recovering
    slope), so the large leak then leaves 4 candidates under the paper's
    assumptions (7 under the robust ones).  Their signs differ only later, in the
    slow T2 trend (outside the transient the paper refines on), or with an added
    ``P_top`` sensor (see :func:`transcend_lab.diagnosability`); fault
    identification separates them by magnitude (docs/identification.md section 7;
    the testbed simulates both, scenarios ``upper_hose_leak`` and
    ``air_charge_loss``; ``resolve_model('cooling_all')`` is this extended model).

    **Faults of fast elements are outside the model.**  A storage element
    declared fast (``Ipump`` by default, time constant 12.6 ms < one 20 ms
    sample) is removed from the TCG together with its parameter, so a change
    of it (e.g. the testbed scenario ``'pump_inertia'``, Ipump x3) is never
    a candidate: its transient lies beyond the measurement bandwidth, and the
    paper's conclusion (Sec. V) is that such a parameter change should
    correspond to a structural change of the model, not a parametric fault.
    Use ``fast=()`` to diagnose it with the full-causality model.

    Parameters
    ----------
    fast : 'auto' or iterable of str
        Storage elements taken to zero.  ``'auto'``: those whose nominal time
        constant (:data:`TIME_CONSTANTS`) is below ``sample_time`` (Chose_lo
        and Ipump).  ``('Chose_lo',)`` is the hybrid TCG (docs/cooling_model.md
        section 10), ``()`` the full-causality TCG.
    lag : bool
        Model the 3 s thermocouple lag (T1/T2 then measure lagged nodes
        ``T1m``/``T2m``, one integration further away).  On by default: the
        testbed's thermocouples have tau = 3 s (docs/cooling_model.md section 7), so
        what the sensors see is one integration behind the coolant; on the
        testbed (seeds 0-2) it keeps radiator_leak 3/3 (2/3 without) and
        changes no large/small-leak result.
    expansion : 'mean', bool or iterable of str
        Thermal expansion of the coolant into the air-pocket pressure
        (+2.0 kPa per K of mean coolant temperature, docs/cooling_model.md section 4).
        ``'mean'`` (default): through the heat-conserving mean temperature
        node ``T_bar`` (module docstring): advection does not enter it, only
        the heat crossing the coolant's boundary.  Without expansion
        ``fan_failure`` (Grad-) is never a candidate: its first alarm is the
        pressure rise of the expanding coolant (0/3 -> 3/3 seeds); Grad-
        predicts '+' on P1 and P2 at order 1.  ``True``: separate edges from
        ``T_b``, ``T_th`` and ``T_r`` (not heat-conserving: the opposite
        advection effects on the volumes give spurious '.', and Rhose_up-
        survives the large leak); a subset of those names keeps only those
        edges; ``False``: none.
    faults : 'paper', 'all' or iterable of str, optional
        Fault parameters.  None or ``'paper'`` (default): :data:`PAPER_FAULTS`;
        ``'all'``: :data:`FAULT_PARAMETERS` (docs/cooling_model.md section 8).  Parameters
        of fast elements are dropped in either case.
    sample_time : float
        Sample time (s) for ``fast='auto'``.
    negligible : 'auto' or iterable of (variable, element)
        Nonlinear couplings left out because their sign at the nominal point
        cannot be fixed reliably (docs/cooling_model.md section 11).  ``'auto'``:
        :data:`NEGLIGIBLE_COUPLINGS`, the flow -> advection edges whose
        driving temperature difference (:data:`COUPLING_DELTA_T`) is below
        :data:`NEGLIGIBLE_DELTA_T` = 0.5 K, i.e. ``Q_e -> q_adv_th``
        (gain rho*cp*(T_b - T_th), T_b - T_th = 0.17 K, 4.6 % of the
        3.6 K of ``Q_e -> q_adv_b``).  Kept, it predicts an order-1 T1 fall
        for every flow decrease, but a 50 % flow drop moves T_th by only
        0.08 K that way while T_b (T2) warms by ~2 K and carries T1 with it
        (tau 0.57 s), so T1 is seen rising: the hose, block, pump and
        thermostat faults were refuted on the testbed (0/3 seeds kept for
        the hose/block faults, 3/3 without the edge).  ``()`` keeps every
        coupling.
    jump_resolution : float or None, default None
        Storage elements resolved by the samples but with a time constant below
        this (s; :data:`JUMP_RESOLUTION` = 1 s in the pipeline's robust
        assumptions, :data:`transcend_lab.pipeline.ROBUST`) are marked *quick*
        (:meth:`~transcend_lab.model.tcg.TemporalCausalGraph.mark_quick`): their
        first-order response is over within one diagnosis step, which the '?'
        test cannot tell from a jump, so an observed '?' of that response's sign is
        consistent (docs/cooling_model.md section 10).  With the nominal plant this
        is Irad_out (94 ms) and the thermostat housing Cth (0.57 s).  Without it a
        radiator clog that develops within a second or two is refuted by its own
        '?' on P2.  None (the paper's model) turns it off.
    ringing_resolution : float or None, default None
        Inertances whose change shows only as a ringing of half-period below this
        (s; :data:`MEDIAN_REACH` = 60 ms in the robust assumptions) are marked
        *unresolved* (:meth:`~transcend_lab.model.tcg.TemporalCausalGraph.mark_unresolved`):
        the direction of their effect is unknown.  With the nominal plant this is
        Irad_out: its step rings the lower hose with a half-period of 35 ms
        (:func:`ringing_half_periods`), the 5-point median filter can remove the
        first lobe, and the sign of the first alarm then depends on the sampling
        phase (docs/cooling_model.md section 10).  None (the paper's model) keeps
        the model's signs.
    negligible_as : {'drop', 'unknown'}
        ``'drop'`` (default, the paper's model): leave the negligible couplings
        out; ``'unknown'`` (the pipeline's robust assumptions): keep them with an
        unknown sign, and also give an unknown sign to the relations from the
        loop flow to P1, which pass only through the upper-hose pressure drop
        (:func:`upper_hose_drop`, below :data:`NEGLIGIBLE_PRESSURE_DROP`).
        An unknown-sign edge
        (:meth:`~transcend_lab.model.tcg.TemporalCausalGraph.mark_unknown_sign`)
        gives '.' on its paths (never refuting) and lets the backward search
        implicate the faults upstream of it in both directions.

    Returns
    -------
    TemporalCausalGraph

    See Also
    --------
    cooling_bond_graph : the bond graph it is built from.
    time_constants : which storage elements are fast.
    transcend_lab.model.bondgraph.BondGraph.to_tcg

    Examples
    --------
    >>> sorted(cooling_model().params()) == sorted(set(PAPER_FAULTS) - {'Ipump'})
    True
    >>> sorted(set(cooling_model(faults='all').params()) - set(cooling_model().params()))
    ['Crad', 'Rleak_up']
    >>> 'Ipump' in cooling_model(fast=()).params()
    True
    """
    if faults is None:
        faults = PAPER_FAULTS
    elif isinstance(faults, str):
        if faults not in ("paper", "all"):
            raise ValueError(f"faults: expected 'paper', 'all' or an iterable of parameter "
                             f"names, got {faults!r}")
        faults = PAPER_FAULTS if faults == "paper" else tuple(FAULT_PARAMETERS)
    if isinstance(fast, str):
        if fast != "auto":
            raise ValueError(f"fast: expected 'auto' or an iterable of element names, got {fast!r}")
        if not sample_time > 0:
            raise ValueError(
                f"sample_time: expected a positive number of seconds, got {sample_time!r}")
        fast = [k for k, tau in TIME_CONSTANTS.items() if tau < sample_time]
    if isinstance(negligible, str):
        if negligible != "auto":
            raise ValueError(f"negligible: expected 'auto' or an iterable of (variable, element) "
                             f"pairs, got {negligible!r}")
        negligible = NEGLIGIBLE_COUPLINGS
    negligible = tuple(negligible)
    if negligible_as not in ("drop", "unknown"):
        raise ValueError(f"negligible_as: expected 'drop' or 'unknown', got {negligible_as!r}")
    if jump_resolution is not None and not jump_resolution > 0:
        raise ValueError(f"jump_resolution: expected None or a positive number of seconds, "
                         f"got {jump_resolution!r}")
    if ringing_resolution is not None and not ringing_resolution > 0:
        raise ValueError(f"ringing_resolution: expected None or a positive number of seconds, "
                         f"got {ringing_resolution!r}")
    quick = [] if jump_resolution is None else [
        k for k, tau in TIME_CONSTANTS.items() if k not in fast and tau < jump_resolution]
    if negligible_as == "drop":
        tcg = cooling_bond_graph(lag=lag, expansion=expansion, faults=faults,
                                 negligible=negligible).to_tcg(fast=fast)
    else:
        bg = cooling_bond_graph(lag=lag, expansion=expansion, faults=faults)
        known = {(var, el) for var, el, _ in bg.modulations}
        if set(negligible) - known:
            raise ValueError(f"negligible: no such coupling(s) "
                             f"{sorted(set(negligible) - known)}")
        tcg = bg.to_tcg(fast=fast)
        for var, el in negligible:
            head = next(w for u, w in tcg.graph.out_edges(var)
                        if w in (el, f"f_{el}", f"e_{el}"))
            tcg.mark_unknown_sign(var, head)
    tcg.mark_quick([k for k in quick
                    if any(d.get("element") == k for _, _, d in tcg.graph.edges(data=True))])
    if ringing_resolution is not None:
        params = set(tcg.params())
        tcg.mark_unresolved([k for k, half in RINGING_HALF_PERIODS.items()
                             if k in params and half < ringing_resolution])
    if negligible_as == "unknown" and upper_hose_drop() < NEGLIGIBLE_PRESSURE_DROP:
        for flow in ("Q_e", "Q_ro", "Q_uh"):  # flow -> P1 only through the upper hose
            if tcg.graph.has_edge(flow, "P1"):
                tcg.mark_unknown_sign(flow, "P1")
    return tcg
