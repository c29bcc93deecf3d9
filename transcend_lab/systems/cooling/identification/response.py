"""The plant's response to a fault: the testbed plant integrated, then the sensor lags.

:func:`plant_response` integrates the testbed plant's right-hand side from a
steady state with the fault applied as the testbed applies it
(docs/identification.md section 4).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.integrate import odeint

from ..constants import SENSORS, PlantParams
from ..testbed.plant import _OUTPUT_FIELDS, jac_for, rhs_for, steady_state
from ..testbed.plant import outputs as _outputs
from ..testbed.sensors import first_order_lag
from .fault_models import FaultModel
from .settings import _RTOL, SIGNALS

__all__ = ["plant_response"]


_ATOL = np.array([1e-10, 1e-10, 1e-10, 1e-2, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7])
_STATE_INDEX = {"I_e": 0, "I_ro": 1}   # an inertance step rescales this flow (momentum)


def _odeint(y0: np.ndarray, t: np.ndarray, p: PlantParams, ramp: tuple | None) -> np.ndarray:
    # the written-out Jacobian (jac_for) spares LSODA nine right-hand sides per
    # refactorisation; None (an upper-hose hole) leaves it to finite differences
    y, info = odeint(rhs_for(p, ramp), y0, t, Dfun=jac_for(p, ramp), tfirst=True,
                     rtol=_RTOL, atol=_ATOL, full_output=True, mxstep=20000, mxords=2)
    if info["message"] != "Integration successful.":
        raise RuntimeError(f"plant integration failed: {info['message']}")
    return y


def _phases(params: PlantParams, field_name: str, v0: float, value: float, ramp: float,
            close: float | None, t_end: float
            ) -> list[tuple[float, float, PlantParams, tuple | None]]:
    """(start, end, parameters, ramp spec) of each stretch with one law of change.

    The field ramps from ``v0`` to ``value`` over ``ramp`` seconds (a step at 0
    when ``ramp`` is 0), stays, and, if ``close`` is given, starts back to
    ``v0`` at ``close`` (not before the opening ended) over the same ``ramp``.
    """
    new = replace(params, **{field_name: value})
    out: list[tuple[float, float, PlantParams, tuple | None]] = []
    if ramp > 1e-6:
        out.append((0.0, ramp, params, (field_name, v0, value, 0.0, ramp)))
    t = ramp if ramp > 1e-6 else 0.0
    c = None if close is None else max(float(close), t)
    if c is None or c >= t_end - 1e-9:
        out.append((t, math.inf, new, None))
        return out
    out.append((t, c, new, None))
    if ramp > 1e-6:
        out.append((c, c + ramp, new, (field_name, value, v0, c, c + ramp)))
        c += ramp
    out.append((c, math.inf, replace(params, **{field_name: v0}), None))
    return [ph for ph in out if ph[1] > ph[0] + 1e-9]


def plant_response(params: PlantParams, state: np.ndarray, field_name: str, value: float,
                   ramp: float, duration: float, h: float, opening: float | None = None,
                   close: float | None = None
                   ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Noise-free sensor readings after one plant field starts to change at time 0.

    The testbed plant's right-hand side
    (:func:`~transcend_lab.systems.cooling.testbed.plant.rhs_for`) integrated from
    a steady ``state`` with the fault applied as
    :func:`~transcend_lab.systems.cooling.testbed.plant.simulate_plant` applies
    it -- a linear ramp of ``ramp`` seconds (a ramped stuck thermostat starts
    from its ``opening`` at the operating point), an inertance as a step that
    conserves momentum, a valve that closes again over the same ramp -- but
    with ``scipy.integrate.odeint`` (the same LSODA without ``solve_ivp``'s
    per-step Python overhead, about 4 times faster; the fit needs dozens of
    runs).  ``tests/test_identification.py`` checks both paths give the same
    readings.  The sensor lags are then applied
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
    close : float, optional
        Time [s] at which the field starts back to its value in ``params``
        (a leak valve closed again); None: it stays.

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
    >>> t, y = plant_response(p, steady_state(p).state, 'a_leak', leak_area(8.0), 0.1,
    ...                       1.0, 0.02, close=0.5)
    >>> round(float(y['P2'][0] - y['P2'][-1]), 1)      # closed after half a second
    26.6
    """
    n = int(round(duration / h)) + 1
    t = np.arange(n) * h
    y = np.array(state, dtype=float)
    v0 = getattr(params, field_name)
    if field_name == "x_stuck" and v0 != v0 and ramp > 1e-6:
        v0 = float(opening) if opening is not None else float(
            steady_state(params).outputs["x"])
    if ramp <= 1e-6 and field_name in _STATE_INDEX:
        j = _STATE_INDEX[field_name]
        y[j] = y[j] * getattr(params, field_name) / value
    segments: list[tuple[np.ndarray, np.ndarray, PlantParams, tuple | None]] = []
    for t0, t1, p, spec in _phases(params, field_name, v0, value, ramp, close, t[-1]):
        # output points of the stretch, then its end (LSODA refuses output times closer
        # than its rounding to the start, so near-coincident ends merge)
        m = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
        pts = t[m]
        lead = not (pts.size and pts[0] <= t0 + 1e-9)
        grid = np.insert(pts, 0, t0) if lead else pts.copy()
        last = t1 > t[-1] + 1e-9          # the run ends inside this stretch
        if not last:
            grid = np.append(grid, t1)
        Y = _odeint(y, grid, p, spec)
        y = Y[-1]
        Y = Y[1:] if lead else Y
        Y = Y[:pts.size]
        segments.append((pts, Y, p, spec))
        if last:
            break
    out: dict[str, list[np.ndarray]] = {s: [] for s in SIGNALS}
    for tt, Y, p, spec in segments:
        if not tt.size:
            continue
        series = None
        if spec is not None and spec[0] in _OUTPUT_FIELDS:  # e.g. P1 sees a ramping hose
            frac = np.clip((tt - spec[3]) / (spec[4] - spec[3]), 0.0, 1.0)
            series = {spec[0]: spec[1] + (spec[2] - spec[1]) * frac}
        o = _outputs(Y.T, p, series)
        for s in SIGNALS:
            out[s].append(np.asarray(o[s], float))
    readings = {}
    for spec_ in SENSORS:
        u = np.concatenate(out[spec_.name])
        readings[spec_.name] = first_order_lag(u, h, spec_.tau)
    return t, readings


def _response(params: PlantParams, state: np.ndarray, fm: FaultModel, size: float,
              ramp: float, duration: float, h: float, opening: float | None,
              close: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lagged sensor deviations from the steady state after the fault starts at time 0.

    Returns the relative times (grid ``h``) and an array (signals, times).
    """
    t, r = plant_response(params, state, fm.field, fm.field_value(size, params),
                          ramp if fm.ramped else 0.0, duration, h, opening, close)
    return t, np.array([r[s] - r[s][0] for s in SIGNALS])
