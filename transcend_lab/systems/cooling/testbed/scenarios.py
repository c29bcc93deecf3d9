"""Fault scenarios of the cooling-system testbed and the one way to simulate them.

:data:`SCENARIOS` maps a scenario name to a :class:`Scenario`; scenario names
are snake-case descriptions of the physical fault (e.g. ``'radiator_clog'``),
and each record's ``fault`` is the fault string (docs/cooling_model.md section 8)
(``'Rrad+'``).  :func:`scenario_for_fault` goes the other way.

==========================  ============  ====================================  ========  ========
scenario                    fault         size (meaning)                        ramp      duration
==========================  ============  ====================================  ========  ========
nominal                     --            --                                    --        120 s
large_leak                  Rleak-        8 mm gate valve, open 2 s             0.1 s     60 s
small_leak                  Rleak-        1.5 mm ball valve, left open          0.5 s     60 s
radiator_leak               Rleak_rad-    3 mm hole in the top tank             step      60 s
radiator_clog               Rrad+         k_rad x 4                             10 s      60 s
thermostat_stuck_closed     Rthermo+      opening x -> 0.03 (bleed hole)        1 s       120 s
thermostat_stuck_open       Rthermo-      opening x -> 1                        1 s       120 s
pump_slip                   Hpump-        pump speed ratio -> 0.5               1 s       120 s
upper_hose_blocked          Rhose_up+     k_uh x 20                             1 s       60 s
lower_hose_blocked          Rhose_lo+     k_hlo x 30                            1 s       60 s
block_scaled                Rblock+       k_block x 10                          10 s      60 s
fan_failure                 Grad-         fan speed -> 0 (natural draught)      3 s       120 s
radiator_outflow_inertia    Irad_out+     I_ro x 3, momentum conserved          step      60 s
pump_inertia                Ipump+        I_e x 3, momentum conserved           step      60 s
upper_hose_leak             Rleak_up-     3 mm hole at the P1 tap               step      60 s
air_charge_loss             Crad+         air-pocket compliance x 1.25          2 s       60 s
==========================  ============  ====================================  ========  ========

Every fault is injected at 10 s after the plant has been started in its
steady state; the nominal window is [0, 8] s (the fault-free runs: the first
20 % of the run, [0, 24] s for the 120 s nominal scenario).  The noise-free plant
trajectory is cached per (scenario, overrides), so runs with different seeds
only redraw the sensor noise.

Fault timing (column ``ramp``: the parameter changes linearly over that time;
override with ``ramp=``):

* The two leaks open on the valve ramps of the paper's experiments (Sec. IV):
  the gate valve in 0.1 s, the ball valve in 0.5 s.  The gate valve closes
  2 s after it opened, while the coolant is still draining (P2 falling
  ~15 kPa/s): the paper's "monitoring is suspended earlier because of the
  dynamics that result from closing the valve" (refinement complete at
  step 2).  Closed after 3 s, the drain would already have ended at
  atmospheric pressure and the closing would have no visible effect.
* Abrupt large resistance and source changes are ramped, because a step of
  them is not physical and excites the loop's lightly damped 14.6 Hz water
  hammer: a step of the thermostat from x = 0.26 to 0.03 moves P2 by
  +27 kPa within one 20 ms sample, which a feature extractor must call a
  discontinuity although the temporal causal graph predicts a slope
  (docs/cooling_model.md section 8).  A thermostat that jams
  (spring-closed or wedged open), a hose that kinks or collapses and a
  slipping pump belt change over about a second: 1 s.  The clogs (radiator
  core, scaled block passages) build up over minutes in service; the testbed
  emulates them with a throttle valve closed by hand over 10 s.  A 1-2 s
  clog still reads as a jump on the monitor's 6 s discontinuity look-ahead
  (``MonitorConfig.jump_post``; '?' on P2 in 3 of 3 seeds at 1 s and 2 s).
  The radiator fan spins down over 3 s.  A ramped thermostat fault moves the
  valve linearly from the opening it had at the fault time.
* The 3 mm top-tank hole is a rupture (a step of a small area; no water
  hammer: -0.2 kPa in the first sample).  Inertia faults are steps that
  conserve momentum (docs/cooling_model.md section 8): a change of inertance has no physical valve
  to ramp.

Examples
--------
>>> rec = simulate('large_leak', seed=1, duration=12.0)
>>> rec.fault['name'], rec.nominal_window, rec.signals
('Rleak-', (0.0, 8.0), ['T1', 'T2', 'P1', 'P2'])
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from functools import lru_cache
from typing import Any

import numpy as np
import pandas as pd

from ....core.recording import NOMINAL_FRACTION, Recording
from ....core.symbols import Fault
from ..constants import FAULT_PARAMETERS, SAMPLE_TIME, PlantParams, leak_area
from . import sensors as _sensors
from .plant import FaultEvent, simulate_plant, steady_state

__all__ = ["Scenario", "SCENARIOS", "simulate", "fault_free_window", "scenario_for_fault",
           "plant_trajectory",
           "first_deviations", "first_deviation_table", "FIRST_DEVIATION_TOLERANCE",
           "OVERRIDES", "scaled_size"]


#: Time at which every scenario injects its fault [s] (the plant starts in steady state).
FAULT_TIME: float = 10.0
#: Inner diameter of the radiator hoses [mm] ([Hoses], docs/cooling_model.md section 5):
#: no hole in them is wider.
HOSE_BORE_MM: float = 38.0


@dataclass(frozen=True)
class Scenario:
    """One testbed experiment.

    Attributes
    ----------
    name : str
        Scenario name (a key of :data:`SCENARIOS`).
    fault : str or None
        Fault string (docs/cooling_model.md section 8), e.g. ``'Rleak-'``; None for nominal.
    time : float or None
        Fault time [s].
    size : float or None
        Fault size in ``size_unit`` (see the module table).
    size_unit : str
        What ``size`` means.
    duration : float
        Length of the run [s].
    description : str
        One line for the sidecar.
    ramp : float
        Valve or parameter ramp [s] (0 = step).
    open_for : float or None
        Leak valves: time from the start of opening to the start of closing
        [s]; None = left open.
    """

    name: str
    fault: str | None
    time: float | None
    size: float | None
    size_unit: str
    duration: float
    description: str
    ramp: float = 0.0
    open_for: float | None = None


def _sc(name: str, fault: str, size: float, unit: str, duration: float, desc: str,
        ramp: float = 0.0, open_for: float | None = None) -> Scenario:
    return Scenario(name, fault, FAULT_TIME, size, unit, duration, desc, ramp, open_for)


#: Every scenario by name (see the module table).
SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario("nominal", None, None, None, "", 120.0,
             "nominal idle, no load, thermostat regulating"),
    _sc("large_leak", "Rleak-", 8.0, "leak diameter [mm]", 60.0,
        "large leak, lower hose, gate valve 8 mm opened in 0.1 s, closed after 2 s",
        ramp=0.1, open_for=2.0),
    _sc("small_leak", "Rleak-", 1.5, "leak diameter [mm]", 60.0,
        "small leak, lower hose, ball valve 1.5 mm opened in 0.5 s, left open", ramp=0.5),
    _sc("radiator_leak", "Rleak_rad-", 3.0, "leak diameter [mm]", 60.0,
        "radiator top-tank leak, 3 mm hole"),
    _sc("radiator_clog", "Rrad+", 4.0, "factor on k_rad", 60.0,
        "radiator core clogged internally, flow resistance x 4 over 10 s", ramp=10.0),
    _sc("thermostat_stuck_closed", "Rthermo+", PlantParams().x_min, "stuck opening x", 120.0,
        "thermostat stuck closed (bleed hole only, x = 0.03), valve closing in 1 s",
        ramp=1.0),
    _sc("thermostat_stuck_open", "Rthermo-", 1.0, "stuck opening x", 120.0,
        "thermostat stuck fully open (x = 1), valve opening in 1 s", ramp=1.0),
    _sc("pump_slip", "Hpump-", 0.5, "pump speed ratio", 120.0,
        "water-pump belt slip: pump at 50 % speed within 1 s, fan unaffected", ramp=1.0),
    _sc("upper_hose_blocked", "Rhose_up+", 20.0, "factor on k_uh", 60.0,
        "upper hose kinked or blocked, resistance x 20 within 1 s", ramp=1.0),
    _sc("lower_hose_blocked", "Rhose_lo+", 30.0, "factor on k_hlo", 60.0,
        "lower hose collapsed, resistance x 30 within 1 s", ramp=1.0),
    _sc("block_scaled", "Rblock+", 10.0, "factor on k_block", 60.0,
        "block passages blocked by scale, resistance x 10 over 10 s", ramp=10.0),
    _sc("fan_failure", "Grad-", 0.0, "fan speed ratio", 120.0,
        "radiator fan stopped (natural draught only), spinning down in 3 s", ramp=3.0),
    _sc("radiator_outflow_inertia", "Irad_out+", 3.0, "factor on I_ro", 60.0,
        "radiator outflow inertia x 3 (momentum conserved)"),
    _sc("pump_inertia", "Ipump+", 3.0, "factor on I_e", 60.0,
        "engine-branch (pump) inertia x 3 (momentum conserved)"),
    _sc("upper_hose_leak", "Rleak_up-", 3.0, "leak diameter [mm]", 60.0,
        "upper hose split at the thermostat housing (the P1 tap), 3 mm hole"),
    _sc("air_charge_loss", "Crad+", 1.25, "factor on c_air", 60.0,
        "pressure released at the radiator cap (turned to its safety stop for 2 s and "
        "closed): a fifth of the air out, air-pocket compliance x 1.25, stored coolant "
        "unchanged", ramp=2.0),
)}

#: Override keywords of :func:`simulate` besides the plant fields.
OVERRIDES = ("fault_size", "fault_time", "duration", "noise_scale", "sensors", "ramp",
             "open_for", "sample_time", "tau_T", "tau_P", "sigma_T", "sigma_P")

_PLANT_FIELDS = {f.name for f in fields(PlantParams)}


def scenario_for_fault(fault: str | Fault) -> list[str]:
    """Names of the scenarios that inject ``fault`` (e.g. ``'Rleak-'``).

    >>> scenario_for_fault('Rleak-'), scenario_for_fault('Rrad+')
    (['large_leak', 'small_leak'], ['radiator_clog'])
    """
    f = str(Fault.parse(fault) if isinstance(fault, str) else fault)
    return [n for n, s in SCENARIOS.items() if s.fault == f]


def _events(sc: Scenario, p: PlantParams, size: float, t_f: float, ramp: float,
            open_for: float | None, duration: float) -> tuple[FaultEvent, ...]:
    f = Fault.parse(sc.fault)
    up = f.direction.value == "+"
    fld, kind, _ = FAULT_PARAMETERS[f.param]
    if kind == "leak":
        if size > HOSE_BORE_MM:
            raise ValueError(f"fault_size: {sc.fault} needs a hole of at most the hoses' bore, "
                             f"{HOSE_BORE_MM:g} mm, got {size:g} mm")
        ev = [FaultEvent(fld, leak_area(size), t_f, ramp)]
        if open_for is not None and t_f + open_for < duration:
            ev.append(FaultEvent(fld, getattr(p, fld), t_f + open_for, ramp))
        return tuple(ev)
    if kind == "factor":
        if size <= 0 or (up and size <= 1) or (not up and size >= 1):
            raise ValueError(f"fault_size: {sc.fault} needs a factor "
                             f"{'> 1' if up else 'in (0, 1)'}, got {size}")
        if fld == "c_air":
            # air let out at the cap ends at the atmosphere: P_top,abs / c_air >= p_atm
            top = steady_state(p).outputs["P_top"] * 1e3
            most = top / p.p_atm
            if size > most:
                raise ValueError(f"fault_size: {sc.fault} lets air out of a top tank at "
                                 f"{top / 1e3:.1f} kPa absolute; venting stops at the "
                                 f"atmosphere, a factor of at most {most:.3f}, got {size:g}")
        # an inertance has no valve to ramp: a step that conserves momentum
        return (FaultEvent(fld, getattr(p, fld) * size, t_f,
                           0.0 if fld.startswith("I_") else ramp),)
    if fld == "x_stuck":
        x0 = steady_state(p).outputs["x"]
        if not p.x_min <= size <= 1.0 or (up and size >= x0) or (not up and size <= x0):
            raise ValueError(f"fault_size: {sc.fault} needs a stuck opening "
                             f"{'below' if up else 'above'} the nominal x = {x0:.3f} "
                             f"within [{p.x_min}, 1], got {size}")
        return (FaultEvent(fld, size, t_f, ramp),)
    if size >= getattr(p, fld):
        raise ValueError(f"fault_size: {sc.fault} needs {fld} below its nominal "
                         f"{getattr(p, fld)}, got {size}")
    return (FaultEvent(fld, size, t_f, ramp),)


def scaled_size(scenario: str, factor: float) -> float:
    """The fault size of ``scenario`` with its distance from nominal scaled by ``factor``.

    Leaks scale their diameter; factor faults their excess over 1
    (``1 + (size - 1) factor``); level faults (thermostat opening, pump and
    fan speed) their distance from the nominal level, clipped to the valid
    range.  ``factor = 1`` returns the documented size.

    >>> scaled_size('radiator_clog', 2.0), scaled_size('large_leak', 0.5)
    (7.0, 4.0)
    >>> scaled_size('pump_slip', 0.5)
    0.75
    """
    sc = SCENARIOS[scenario]
    if sc.fault is None:
        raise ValueError(f"scenario: {scenario!r} has no fault")
    if factor < 0:
        raise ValueError(f"factor: expected >= 0, got {factor}")
    fld, kind, _ = FAULT_PARAMETERS[Fault.parse(sc.fault).param]
    if kind == "leak":
        return sc.size * factor
    if kind == "factor":
        return 1.0 + (sc.size - 1.0) * factor
    p = PlantParams()
    if fld == "x_stuck":
        x0 = steady_state(p).outputs["x"]
        return float(min(max(x0 + (sc.size - x0) * factor, p.x_min), 1.0))
    nominal = getattr(p, fld)
    return float(max(nominal + (sc.size - nominal) * factor, 0.0))


@lru_cache(maxsize=128)
def _cached_plant(name: str, size: float | None, t_f: float | None, duration: float,
                  ramp: float, open_for: float | None, dt: float,
                  plant: tuple[tuple[str, float], ...]) -> pd.DataFrame:
    sc = SCENARIOS[name]
    p = replace(PlantParams(), **dict(plant))
    events: tuple[FaultEvent, ...] = ()
    if sc.fault is not None:
        events = _events(sc, p, size, t_f, ramp, open_for, duration)
    df = simulate_plant(p, events, duration, dt)
    return df  # shared by the cache: callers copy or only read


def _resolve(scenario: str | Scenario, overrides: dict[str, Any]) -> tuple[Scenario, dict]:
    if isinstance(scenario, Scenario):
        sc = scenario
        if sc.name not in SCENARIOS:
            raise ValueError(f"scenario: unknown scenario {sc.name!r}")
    elif isinstance(scenario, str):
        if scenario not in SCENARIOS:
            raise ValueError(f"scenario: unknown scenario {scenario!r}; expected one of "
                             f"{sorted(SCENARIOS)}")
        sc = SCENARIOS[scenario]
    else:
        raise TypeError(f"scenario: expected a name or a Scenario, got {type(scenario).__name__}")
    unknown = [k for k in overrides if k not in OVERRIDES and k not in _PLANT_FIELDS]
    if unknown:
        raise ValueError(f"overrides: unknown name(s) {unknown}; expected plant fields of "
                         f"PlantParams or {list(OVERRIDES)}")
    o = dict(overrides)
    num = {k: v for k, v in o.items() if k not in ("sensors", "open_for", "fault_size")}
    for k, v in num.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise ValueError(f"{k}: expected a finite number, got {v!r}")
    duration = float(o.get("duration", sc.duration))
    dt = float(o.get("sample_time", SAMPLE_TIME))
    if duration <= 0 or dt <= 0 or dt > duration:
        raise ValueError(f"duration, sample_time: expected 0 < sample_time <= duration, "
                         f"got {dt}, {duration}")
    r = {"duration": duration, "dt": dt, "noise_scale": float(o.get("noise_scale", 1.0)),
         "sensors": o.get("sensors"), "size": None, "t_f": None, "ramp": 0.0, "open_for": None}
    if r["noise_scale"] < 0:
        raise ValueError(f"noise_scale: expected >= 0, got {r['noise_scale']}")
    if sc.fault is not None:
        size = o.get("fault_size", sc.size)
        if isinstance(size, bool) or not isinstance(size, (int, float)) or not math.isfinite(size):
            raise ValueError(f"fault_size: expected a finite number, got {size!r}")
        if size < 0:
            raise ValueError(f"fault_size: expected >= 0, got {size}")
        t_f = float(o.get("fault_time", sc.time))
        if not 0.0 < t_f < duration:
            raise ValueError(f"fault_time: expected inside the run (0, {duration}) s, got {t_f}")
        ramp = float(o.get("ramp", sc.ramp))
        if ramp < 0:
            raise ValueError(f"ramp: expected >= 0, got {ramp}")
        of = o.get("open_for", sc.open_for)
        if of is not None and (not isinstance(of, (int, float)) or of <= ramp):
            raise ValueError(f"open_for: expected None or a number > ramp ({ramp}), got {of!r}")
        r.update(size=float(size), t_f=t_f, ramp=ramp,
                 open_for=None if of is None else float(of))
    else:
        for k in ("fault_size", "fault_time", "ramp", "open_for"):
            if k in o:
                raise ValueError(f"{k}: the scenario {sc.name!r} has no fault")
    plant = []
    for k in sorted(o):
        if k in _PLANT_FIELDS:
            v = float(o[k])
            if v < 0 and k not in ("z_P1", "z_P2", "T_amb", "T_fill", "T_open", "T_full"):
                raise ValueError(f"{k}: expected >= 0, got {v}")
            if v == 0 and k == "c_air":
                raise ValueError("c_air: expected > 0 (the air pocket's compliance relative "
                                 "to its fill), got 0")
            plant.append((k, v))
    r["plant"] = tuple(plant)
    r["sensor_overrides"] = {k: o[k] for k in ("tau_T", "tau_P", "sigma_T", "sigma_P") if k in o}
    return sc, r


def plant_trajectory(scenario: str | Scenario, **overrides: Any) -> pd.DataFrame:
    """Noise-free, lag-free plant variables of a scenario (cached; returns a copy).

    Columns: ``time`` [s], T1, T2 [degC], P1, P2 [kPa abs], ``Q_lps`` [L/s],
    thermostat opening ``x``, ``V_air_L`` [L], ``T_m``, ``T_r`` [degC],
    ``P_top`` [kPa abs] and the nine raw states.  Accepts the overrides of
    :func:`simulate` (the sensor ones are ignored).
    """
    sc, r = _resolve(scenario, overrides)
    return _cached_plant(sc.name, r["size"], r["t_f"], r["duration"], r["ramp"],
                         r["open_for"], r["dt"], r["plant"]).copy()


def fault_free_window(fault_time: float) -> tuple[float, float]:
    """The nominal window [s] a recording with a fault at ``fault_time`` carries.

    The fault-free stretch before the fault, less 2 s of margin (the sensor lags
    and the median filter must not carry the fault into it); 80 % of it when the
    stretch is 4 s or shorter.

    >>> fault_free_window(10.0), fault_free_window(3.0)
    ((0.0, 8.0), (0.0, 2.4000000000000004))
    """
    t_f = float(fault_time)
    return (0.0, t_f - 2.0) if t_f > 4.0 else (0.0, 0.8 * t_f)


def simulate(scenario: str | Scenario, seed: int = 0, **overrides: Any) -> Recording:
    """Run a testbed scenario and return what the data logger records.

    Parameters
    ----------
    scenario : str or Scenario
        A key of :data:`SCENARIOS`.
    seed : int
        Seed of ``numpy.random.default_rng`` for the sensor noise and spikes.
    **overrides
        ``fault_size`` (in the scenario's ``size_unit``), ``fault_time`` [s],
        ``duration`` [s], ``noise_scale`` (0 = noise-free, unquantised,
        lagged readings), ``sensors`` (tuple of the channels to keep),
        ``ramp`` [s], ``open_for`` [s], ``sample_time`` [s], sensor
        ``tau_T``, ``tau_P`` [s], ``sigma_T`` [K], ``sigma_P`` [kPa], and any
        :class:`~transcend_lab.systems.cooling.testbed.plant.PlantParams` field by name
        (the plant then starts at its own steady state).

    Returns
    -------
    Recording
        ``time``, T1, T2 [degC], P1, P2 [kPa abs] and the docs/formats.md sections 1-3
        metadata (``fault`` is ground truth: name, time, size, size_unit).

    Raises
    ------
    ValueError
        For an unknown scenario or override, a negative or wrong-direction
        fault size, or a fault time outside the run.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed: expected an int, got {seed!r}")
    sc, r = _resolve(scenario, overrides)
    traj = _cached_plant(sc.name, r["size"], r["t_f"], r["duration"], r["ramp"],
                         r["open_for"], r["dt"], r["plant"])
    specs = _sensors.with_overrides(_sensors.SENSORS, **r["sensor_overrides"])
    truth = {s.name: traj[s.name].to_numpy() for s in specs}
    meas = _sensors.measure(truth, r["dt"], seed=int(seed), noise_scale=r["noise_scale"],
                            sensors=r["sensors"], specs=specs)
    frame = pd.DataFrame({"time": traj["time"].to_numpy().copy(), **meas})
    if r["t_f"] is not None:
        t_f = r["t_f"]
        win = fault_free_window(t_f)
        fault = {"name": sc.fault, "time": t_f, "size": r["size"], "size_unit": sc.size_unit,
                 "ramp": r["ramp"], "open_for": r["open_for"]}
    else:
        # fault-free run: the first 20 % (the default of a recording without a window);
        # an 8 s window leaves the GLR sigma too uncertain (5 of 40 ten-minute runs
        # false-alarmed)
        win, fault = (0.0, NOMINAL_FRACTION * r["duration"]), None
    units = {s.name: s.unit for s in specs if s.name in meas}
    description = sc.description
    if fault is not None and sc.size is not None and not np.isclose(r["size"], sc.size):
        # the documented description names the documented size (an 8 mm gate valve)
        description += f" (here at size {r['size']:.3g} {sc.size_unit or ''}".rstrip() + ")"
    meta = {"units": units, "fault": fault, "source": "simulated",
            "description": description, "scenario": sc.name, "seed": int(seed),
            "noise_scale": r["noise_scale"], "plant_overrides": dict(r["plant"]),
            "sensor_overrides": r["sensor_overrides"],
            "generator": "transcend_lab.testbed.simulate"}
    return Recording.from_frame(frame, sample_time=r["dt"], nominal_window=list(win),
                                origin=f"<simulated {sc.name}>", **meta)


#: Deviation beyond which a noise-free reading counts as deviating, per unit.
FIRST_DEVIATION_TOLERANCE: dict[str, float] = {"degC": 0.01, "kPa": 0.05}


def first_deviations(scenario: str | Scenario, **overrides: Any) -> pd.DataFrame:
    """Sign and delay of the first noise-free deviation at each sensor after the fault.

    The readings are the noise-free sensor outputs (lags included, no noise,
    no quantisation); a sample deviates when it differs from the last
    pre-fault sample by more than :data:`FIRST_DEVIATION_TOLERANCE` (0.01 K,
    0.05 kPa).  ``sign`` is '+' or '-', or '0' with ``delay_s`` NaN when the
    sensor never deviates within the run.

    Returns
    -------
    DataFrame
        Columns ``scenario, fault, sensor, sign, delay_s, tolerance``.

    Examples
    --------
    >>> first_deviations('large_leak', duration=20.0)[['sensor', 'sign']].values.tolist()
    [['T1', '+'], ['T2', '+'], ['P1', '-'], ['P2', '-']]
    """
    sc, _ = _resolve(scenario, overrides)
    if sc.fault is None:
        raise ValueError(f"scenario: {sc.name!r} has no fault")
    rec = simulate(sc, seed=0, **{**overrides, "noise_scale": 0.0})
    t = rec.time
    t_f = rec.fault["time"]
    k0 = int(np.flatnonzero(t < t_f - 1e-9)[-1])
    rows = []
    for s in rec.signals:
        tol = FIRST_DEVIATION_TOLERANCE[rec.units[s]]
        y = rec.frame[s].to_numpy()
        d = y[k0 + 1:] - y[k0]
        hit = np.flatnonzero(np.abs(d) > tol)
        if len(hit):
            i = int(hit[0])
            sign, delay = ("+" if d[i] > 0 else "-"), round(float(t[k0 + 1 + i] - t_f), 6)
        else:
            sign, delay = "0", float("nan")
        rows.append({"scenario": sc.name, "fault": sc.fault, "sensor": s, "sign": sign,
                     "delay_s": delay, "tolerance": tol})
    return pd.DataFrame(rows)


def first_deviation_table() -> pd.DataFrame:
    """:func:`first_deviations` of every fault scenario, one row per scenario and sensor.

    This is ``tests/reference/first_deviations.csv``.
    """
    return pd.concat([first_deviations(n) for n, s in SCENARIOS.items() if s.fault is not None],
                     ignore_index=True)
