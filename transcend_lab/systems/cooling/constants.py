"""Every physical constant of the cooling system: one definition, its unit and its source.

Both halves of the cooling system read this module: the simulator
(:mod:`.testbed`) integrates the plant with :class:`PlantParams`, and the
diagnosis model (:mod:`.model`) derives its time constants, coupling signs and
fast elements from the same values at the plant's computed operating point.
The sensors' specifications and the thermocouples' offset that identification
allows for (:data:`THERMOCOUPLE_OFFSET`) are here too.  Nothing here is
re-typed anywhere else.  docs/cooling_model.md section 5 lists
every parameter with the reasoning behind it; the reference keys in square
brackets are defined in docs/cooling_model.md section 13.

Examples
--------
>>> p = PlantParams()
>>> p.k_rad, PlantParams.unit('k_rad')
(10000000000.0, 'Pa/(m^3/s)^2')
>>> FAULT_PARAMETERS['Rleak'].field, PAPER_FAULTS[:3]
('a_leak', ('Rleak', 'Irad_out', 'Rrad'))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, NamedTuple

import pandas as pd

__all__ = ["SAMPLE_TIME", "G", "CD_ORIFICE", "PlantParams", "leak_area", "FaultParameter",
           "FAULT_PARAMETERS", "PAPER_FAULTS", "SensorSpec", "SENSORS", "THERMOCOUPLE_OFFSET"]

#: Sample time of the testbed's data acquisition [s]: 50 Hz (Manders et al. 2000, Sec. III).
SAMPLE_TIME: float = 0.02
#: Gravitational acceleration [m/s^2].
G: float = 9.81
#: Discharge coefficient of a sharp-edged orifice [1], for the leak valves.
CD_ORIFICE: float = 0.62


def _p(value: float, unit: str, source: str) -> Any:
    return field(default=value, metadata={"unit": unit, "source": source})


@dataclass(frozen=True)
class PlantParams:
    """Nominal plant parameters of the cooling loop (docs/cooling_model.md section 5).

    Every field carries its unit and where its value comes from in
    ``dataclasses.fields(PlantParams)[i].metadata`` (keys ``unit``, ``source``);
    :meth:`table` lists them.  A source is a reference key of
    docs/cooling_model.md section 13 in square brackets, "estimate" (an
    engineering estimate for this reconstruction, reasoned in section 5),
    "tuned" (chosen to place the operating point) or "definition" (a fault
    input whose nominal value is a definition).  Leak valves are described by their effective
    orifice area ``C_d A`` [m^2] (0 = closed, i.e. ``Rleak`` = infinity).

    Examples
    --------
    >>> p = PlantParams()
    >>> p.k_rad, PlantParams.unit('k_rad')
    (10000000000.0, 'Pa/(m^3/s)^2')
    >>> from dataclasses import replace
    >>> replace(p, Qin=9000.0).Qin
    9000.0
    """

    rho: float = _p(1040.0, "kg/m^3",
                    "50/50 ethylene glycol-water near 90 degC [EG-water-properties]")
    cp: float = _p(3500.0, "J/(kg K)", "50/50 ethylene glycol-water [EG-water-properties]")
    beta: float = _p(6.5e-4, "1/K", "estimate: expansion of water at 80-90 degC")
    V_sys: float = _p(16e-3, "m^3",
                    "estimate: 15-17 L loop, 16 L taken (not checked against a manual)")
    V_b: float = _p(7.0e-3, "m^3", "estimate: block, heads and intake share of V_sys")
    V_th: float = _p(0.3e-3, "m^3", "estimate: size of a thermostat housing")
    V_r: float = _p(7.7e-3, "m^3", "estimate: radiator, hoses, pump (rest of V_sys)")
    Cm: float = _p(70e3, "J/K", "estimate: 150 kg cast iron x 460 J/(kg K)")
    Qin: float = _p(8e3, "W",
                    "idle fuel power 20-40 kW, ~30 % to coolant [Idle-fuel] [SuperChevy-cooling]")
    Gj: float = _p(1500.0, "W/K", "estimate: h 2000 W/(m^2 K) x 0.75 m^2 jacket")
    Gme: float = _p(15.0, "W/K", "estimate: block surface 1.5 m^2 x 10 W/(m^2 K)")
    Gth: float = _p(5.0, "W/K", "estimate: housing and probe fitting")
    G_rad0: float = _p(110.0, "W/K", "tuned: places the thermostat mid-range at idle")
    G_rad_nat: float = _p(35.0, "W/K", "tuned: natural draught, about a third of G_rad0")
    s_fan: float = _p(1.0, "1", "definition: fan speed ratio, 1 = nominal idle (fault input)")
    T_amb: float = _p(25.0, "degC", "estimate: indoor laboratory")
    T_open: float = _p(86.0, "degC",
                    "tuned: factory 195 degF [SuperChevy-cooling] lowered to run at 89 degC")
    T_full: float = _p(98.0, "degC", "12 K opening span [Thermostat-specs]")
    x_min: float = _p(0.03, "1", "estimate: bleed (jiggle) hole")
    tau_wax: float = _p(20.0, "s", "estimate: wax pellets respond in tens of seconds")
    x_stuck: float = _p(float("nan"), "1",
                    "definition: stuck opening; NaN = regulating (fault input)")
    k_th_open: float = _p(4e9, "Pa/(m^3/s)^2",
                    "estimate: 35 mm valve, 8-10 mm lift [Thermostat-specs], C_d 0.6")
    k_rad: float = _p(1e10, "Pa/(m^3/s)^2", "estimate: 10 kPa at 1 L/s")
    k_block: float = _p(5e9, "Pa/(m^3/s)^2", "estimate: 5 kPa at 1 L/s")
    k_uh: float = _p(1e9, "Pa/(m^3/s)^2", "38 mm hose [Hoses]; estimate: 1 kPa at 1 L/s")
    k_hlo: float = _p(1e9, "Pa/(m^3/s)^2", "38 mm hose [Hoses]; estimate: 1 kPa at 1 L/s")
    H0: float = _p(30e3, "Pa",
                    "pump curve form [MSL-FluidHeatFlow]; estimate consistent with [Pump-flow]")
    R_pump: float = _p(1.5e7, "Pa s/m^3",
                    "linear pump curve [MSL-FluidHeatFlow], free delivery 2 L/s at idle")
    s_pump: float = _p(1.0, "1", "definition: pump speed ratio, < 1 = belt slip (fault input)")
    I_e: float = _p(1.1e6, "Pa s^2/m^3", "estimate: rho L / A of the engine branch")
    I_ro: float = _p(1.0e6, "Pa s^2/m^3", "estimate: rho L / A of the radiator outflow")
    C_lh: float = _p(2e-10, "m^3/Pa", "estimate: reinforced rubber lower hose")
    V_air_cold: float = _p(1.6e-3, "m^3",
                    "fill level below the neck [Chevrolet-1971]; volume an estimate")
    T_fill: float = _p(20.0, "degC", "estimate: filled cold at room temperature")
    p_atm: float = _p(101.3e3, "Pa", "standard atmosphere [ISO-2533]")
    P_cap: float = _p(103e3, "Pa", "15 lb pressure cap, gauge [Chevrolet-1971]")
    G_cap: float = _p(1e-8, "m^3/(s Pa)",
                    "estimate: relief conductance; the cap stays shut at idle")
    V_head: float = _p(1.2e-3, "m^3", "estimate: top-tank headspace before the tubes uncover")
    V_core: float = _p(2.5e-3, "m^3", "estimate: coolant in the radiator tubes")
    wet_min: float = _p(0.3, "1", "estimate: smallest wetted fraction of the core")
    z_P1: float = _p(-0.1, "m", "estimate of the engine layout")
    z_P2: float = _p(-0.5, "m", "estimate of the engine layout")
    a_leak: float = _p(0.0, "m^2",
                    "definition: lower-hose leak valve C_d A, 0 = closed (fault input)")
    a_leak_rad: float = _p(0.0, "m^2",
                    "definition: radiator/top-tank hole C_d A, 0 = none (fault input)")
    a_leak_up: float = _p(0.0, "m^2",
                    "definition: upper-hose hole at the P1 tap, C_d A, 0 = none (fault input)")
    c_air: float = _p(1.0, "1",
                    "definition: air-pocket compliance relative to the cold fill's air "
                    "charge, 1 = as filled (fault input)")

    @classmethod
    def unit(cls, name: str) -> str:
        """Unit of field ``name``."""
        return cls.__dataclass_fields__[name].metadata["unit"]

    @classmethod
    def table(cls) -> pd.DataFrame:
        """Every parameter with its nominal value, unit and source."""
        p = cls()
        return pd.DataFrame(
            [{"name": f.name, "value": getattr(p, f.name), "unit": f.metadata["unit"],
              "source": f.metadata["source"]} for f in fields(cls)])


def leak_area(diameter_mm: float, cd: float = CD_ORIFICE) -> float:
    """Effective orifice area ``C_d A`` [m^2] of a hole of ``diameter_mm`` [mm].

    A sharp-edged orifice with discharge coefficient ``cd`` (docs/cooling_model.md
    section 2).

    >>> round(leak_area(8.0) * 1e6, 1)
    31.2
    """
    if diameter_mm < 0:
        raise ValueError(f"diameter_mm: expected >= 0, got {diameter_mm}")
    return cd * math.pi * (diameter_mm * 1e-3) ** 2 / 4.0



class FaultParameter(NamedTuple):
    """How a fault parameter of the diagnosis model maps onto the plant.

    ``field`` is the :class:`PlantParams` field the testbed changes (None: the
    fault is in the diagnosis model's vocabulary but not simulated); ``kind``
    says how a fault size is applied: ``'leak'`` (an orifice of that diameter
    [mm] opens: ``field`` is its C_d A), ``'factor'`` (``field`` is multiplied),
    ``'level'`` (``field`` is set to the size: a stuck opening or a speed
    ratio); ``meaning`` is the physical fault.
    """

    field: str | None
    kind: str | None
    meaning: str


#: Fault parameters (faults are ``PARAM+`` / ``PARAM-``; names are extended, never
#: renamed), in the order of docs/cooling_model.md section 8.
FAULT_PARAMETERS: dict[str, FaultParameter] = {
    "Rleak": FaultParameter("a_leak", "leak", "lower-hose leak valve (- = opened)"),
    "Irad_out": FaultParameter("I_ro", "factor", "radiator outflow inertia"),
    "Rrad": FaultParameter("k_rad", "factor", "radiator flow resistance (+ = clogged)"),
    "Rleak_rad": FaultParameter("a_leak_rad", "leak", "radiator/top-tank leak (- = hole)"),
    "Rthermo": FaultParameter("x_stuck", "level",
                    "thermostat (+ = stuck closed, - = stuck open)"),
    "Hpump": FaultParameter("s_pump", "level", "pump head (- = belt slip, impeller wear)"),
    "Rhose_up": FaultParameter("k_uh", "factor", "upper-hose resistance (+ = kinked)"),
    "Rhose_lo": FaultParameter("k_hlo", "factor", "lower-hose resistance (+ = collapsed)"),
    "Rblock": FaultParameter("k_block", "factor", "block passages (+ = scaled)"),
    "Rleak_up": FaultParameter("a_leak_up", "leak", "upper-hose leak at the P1 tap (- = hole)"),
    "Grad": FaultParameter("s_fan", "level", "radiator heat transfer (- = fan stopped)"),
    "Ipump": FaultParameter("I_e", "factor", "engine-branch (pump) inertia"),
    "Crad": FaultParameter("c_air", "factor",
                           "air-pocket compliance (+ = air let out at the radiator cap)"),
}

#: Fault parameters of the components the paper lists as able to fail (hoses,
#: radiator, thermostat, pump; Manders et al. 2000, Sec. III): the default fault
#: set of the diagnosis model.  ``Crad`` and ``Rleak_up`` are the two additions
#: whose pressure signatures equal Rleak-'s (docs/cooling_model.md section 11).
PAPER_FAULTS: tuple[str, ...] = tuple(p for p in FAULT_PARAMETERS
                                      if p not in ("Crad", "Rleak_up"))


@dataclass(frozen=True)
class SensorSpec:
    """One sensor channel.

    Parameters
    ----------
    name : str
        Column name (``'T1'``...).
    unit : str
        ``'degC'`` or ``'kPa'``.
    tau : float
        First-order lag time constant [s].
    sigma : float
        White-noise standard deviation [unit].
    spike_prob : float
        Probability of an outlier per sample.
    spike_range : (float, float)
        Outlier magnitude range [unit]; the sign is random.
    full_scale : (float, float) or None
        Quantiser range [unit] (None: not quantised).
    bits : int
        Quantiser resolution.
    """

    name: str
    unit: str
    tau: float
    sigma: float
    spike_prob: float
    spike_range: tuple[float, float]
    full_scale: tuple[float, float] | None = None
    bits: int = 12


#: The testbed's sensors in column order (docs/cooling_model.md section 7).
SENSORS: tuple[SensorSpec, ...] = (
    SensorSpec("T1", "degC", 3.0, 0.1, 0.001, (2.0, 10.0)),
    SensorSpec("T2", "degC", 3.0, 0.1, 0.001, (2.0, 10.0)),
    SensorSpec("P1", "kPa", 1.0 / (2 * math.pi * 50.0), 0.3, 0.003, (5.0, 30.0), (0.0, 345.0)),
    SensorSpec("P2", "kPa", 1.0 / (2 * math.pi * 50.0), 0.3, 0.003, (5.0, 30.0), (0.0, 345.0)),
)

#: Standard deviation [K] of each thermocouple's offset (T1, T2) that the other does not
#: share, as identification assumes it of a recording (the testbed's simulated sensors
#: have none).  The calibration reads the loop flow from T2 - T1, 0.17 K at the operating
#: point; two probes of one type and lot agree to a few tenths of a kelvin, not to the
#: 0.01 K that 400 samples average the noise down to, and a 0.2 K offset on T1 made the
#: flow, and with it every hydraulic fault's fit, wrong (docs/identification.md section 3).
THERMOCOUPLE_OFFSET: float = 0.3
