"""The plant's response to a fault: the testbed plant integrated, then the sensor lags.

:func:`plant_response` integrates the testbed plant's right-hand side from a
steady state with the fault applied as the testbed applies it
(docs/identification.md section 4).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.integrate import odeint

from ..constants import SENSORS, PlantParams
from ..testbed.plant import outputs as _outputs
from ..testbed.plant import rhs, steady_state
from ..testbed.sensors import first_order_lag
from .fault_models import FaultModel
from .settings import _RTOL, SIGNALS

__all__ = ["plant_response"]


_ATOL = np.array([1e-10, 1e-10, 1e-10, 1e-2, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7])
_STATE_INDEX = {"I_e": 0, "I_ro": 1}   # an inertance step rescales this flow (momentum)


def _odeint(y0: np.ndarray, t: np.ndarray, p: PlantParams, ramp: tuple | None) -> np.ndarray:
    y, info = odeint(rhs, y0, t, args=(p, ramp), tfirst=True, rtol=_RTOL, atol=_ATOL,
                     full_output=True, mxstep=20000, mxords=2)
    if info["message"] != "Integration successful.":
        raise RuntimeError(f"plant integration failed: {info['message']}")
    return y


def plant_response(params: PlantParams, state: np.ndarray, field_name: str, value: float,
                   ramp: float, duration: float, h: float, opening: float | None = None
                   ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Noise-free sensor readings after one plant field starts to change at time 0.

    The testbed plant's right-hand side
    (:func:`~transcend_lab.systems.cooling.testbed.plant.rhs`) integrated from
    a steady ``state`` with the fault applied as
    :func:`~transcend_lab.systems.cooling.testbed.plant.simulate_plant` applies
    it -- a linear ramp of ``ramp`` seconds (a ramped stuck thermostat starts
    from its ``opening`` at the operating point), an inertance as a step that
    conserves momentum -- but with ``scipy.integrate.odeint`` (the same LSODA
    without ``solve_ivp``'s per-step Python overhead, about 4 times faster;
    the fit needs dozens of runs).  ``tests/test_identification.py`` checks
    both paths give the same readings.  The sensor lags are then applied
    (:func:`~transcend_lab.systems.cooling.testbed.sensors.first_order_lag`).

    Parameters
    ----------
    params : PlantParams
        Parameters before the change; ``state`` their steady state.
    field_name : str
        The plant field that changes, to ``value``.
    ramp : float
        Duration of the change [s] (0: a step).
    duration, h : float
        Length of the run and its output grid [s].
    opening : float, optional
        Thermostat opening at ``state`` (for a ramped ``x_stuck``).

    Returns
    -------
    times, readings
        ``times`` (grid ``h`` from 0); ``readings`` per signal, lagged, in degC
        and kPa absolute.

    Examples
    --------
    >>> from transcend_lab.systems.cooling.testbed.plant import steady_state
    >>> from transcend_lab.systems.cooling.constants import leak_area
    >>> p = PlantParams()
    >>> t, y = plant_response(p, steady_state(p).state, 'a_leak', leak_area(8.0), 0.1,
    ...                       1.0, 0.02)
    >>> round(float(y['P2'][0] - y['P2'][-1]), 1)      # kPa lost in the first second
    44.2
    """
    n = int(round(duration / h)) + 1
    t = np.arange(n) * h
    y0 = np.array(state, dtype=float)
    new = replace(params, **{field_name: value})
    segments: list[tuple[np.ndarray, PlantParams, tuple | None]] = []
    if ramp > 1e-6:
        v0 = getattr(params, field_name)
        if field_name == "x_stuck" and v0 != v0:
            v0 = float(opening) if opening is not None else float(
                steady_state(params).outputs["x"])
        spec = (field_name, v0, value, 0.0, ramp)
        # grid points strictly inside the ramp, then the ramp's end (LSODA refuses output
        # times closer than its rounding to the start, so near-coincident ends merge)
        m = t < ramp - 1e-9
        if ramp >= t[-1] - 1e-9:
            segments.append((_odeint(y0, t, params, spec), params, spec))
        else:
            Y1 = _odeint(y0, np.append(t[m], ramp), params, spec)
            segments.append((Y1[:-1], params, spec))
            t2 = t[~m]
            lead = bool(t2[0] > ramp + 1e-9)
            if lead:
                t2 = np.insert(t2, 0, ramp)
            Y2 = _odeint(Y1[-1], t2, new, None)
            segments.append((Y2[1:] if lead else Y2, new, None))
    else:
        if field_name in _STATE_INDEX:
            j = _STATE_INDEX[field_name]
            y0[j] = y0[j] * getattr(params, field_name) / value
        segments.append((_odeint(y0, t, new, None), new, None))
    out: dict[str, list[np.ndarray]] = {s: [] for s in SIGNALS}
    start = 0
    for Y, p, spec in segments:
        o = _outputs(Y.T, p)
        if spec is not None and spec[0] == "k_uh":   # P1 sees the ramping upper hose
            tt = t[start:start + len(Y)]
            kuh = spec[1] + (spec[2] - spec[1]) * np.clip(tt / spec[4], 0.0, 1.0)
            Q = Y[:, 0]
            dk = (kuh - p.k_uh) * Q * np.abs(Q) / 1e3
            o["P1"] = o["P1"] + dk
        for s in SIGNALS:
            out[s].append(np.asarray(o[s], float))
        start += len(Y)
    readings = {}
    for spec_ in SENSORS:
        u = np.concatenate(out[spec_.name])
        readings[spec_.name] = first_order_lag(u, h, spec_.tau)
    return t, readings


def _response(params: PlantParams, state: np.ndarray, fm: FaultModel, size: float,
              ramp: float, duration: float, h: float, opening: float | None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Lagged sensor deviations from the steady state after the fault starts at time 0.

    Returns the relative times (grid ``h``) and an array (signals, times).
    """
    t, r = plant_response(params, state, fm.field, fm.field_value(size, params),
                          ramp if fm.ramped else 0.0, duration, h, opening)
    return t, np.array([r[s] - r[s][0] for s in SIGNALS])
