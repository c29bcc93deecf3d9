"""Fault identification for the cooling system: each candidate's size, fitted to T1 T2 P1 P2.

After refinement (:class:`~transcend_lab.diagnosis.engine.Transcend`) every
final candidate is a fault parameter and a direction.  :func:`identify` fits
each one quantitatively (docs/identification.md):

1. **Calibration** (:func:`calibrate`).  The recording's plant is not the
   model's.  From the nominal window it takes what that window can tell: the
   four steady readings and their noise sigmas.  The model's air-pocket volume
   ``V_air_cold`` is solved so that its steady pressure level matches the mean
   of P1 and P2, and the thermostat's ``T_open`` so that its steady T2
   matches; predictions are the measured nominal values plus the model's
   *deviation* from its own steady state, so the remaining level offsets
   (P2 - P1, T1 - T2) drop out.
2. **Simulation** of the candidate: the testbed plant
   (:func:`~transcend_lab.systems.cooling.testbed.plant.simulate_plant`) from the
   calibrated steady state, the fault applied as the testbed applies it
   (:data:`~transcend_lab.systems.cooling.constants.FAULT_PARAMETERS`: a leak
   as an orifice ``C_d A``, a resistance or inertance as a factor, the
   thermostat as a stuck opening, pump and fan as speed ratios), moving
   linearly over a fitted ramp from a fitted onset, then the sensor lags
   (:func:`~transcend_lab.systems.cooling.testbed.sensors.first_order_lag`).
3. **Least squares** (:func:`transcend_lab.diagnosis.identification.fit_least_squares`)
   of the size, the ramp and the onset (within one diagnosis step of the
   alarm) over the post-alarm window, each sensor weighted by its nominal
   noise sigma, spikes left out.  The onset costs no simulation: the plant
   starts in steady state, so moving the onset only shifts the response.
4. **Intervals**: the Jacobian's (Wald) 95 % interval with, added, the spread
   that the model's own parameter tolerance causes
   (:func:`transcend_lab.diagnosis.identification.model_error_covariance` over
   ``draws`` perturbed and recalibrated models, ``model_uncertainty`` = +-20 %).
5. **Scores and rejection**: AIC with the nominal sigma; rejected when the
   best fit leaves, on some sensor, more residual than noise and model error
   together explain.

Examples
--------
>>> import transcend_lab as tl
>>> from transcend_lab.pipeline import diagnose_recording
>>> run = diagnose_recording(tl.testbed.simulate('large_leak', seed=0, duration=20.0),
...                          identify=False)
>>> ident = identify(run.recording, run.result, trace=run.trace)
>>> [(e['fault'], e['rejected']) for e in ident]  # the robust assumptions' five candidates
[('Rleak-', False), ('Rrad+', True), ('Irad_out+', True), ('Rhose_up-', True), ('Irad_out-', True)]
>>> round(ident[0]['diameter_mm'], 1)
8.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
import pandas as pd
from scipy.integrate import odeint
from scipy.optimize import fsolve, least_squares, minimize_scalar

from ...core.recording import Recording
from ...core.symbols import Fault
from ...diagnosis import identification as gid
from .constants import CD_ORIFICE, FAULT_PARAMETERS, SENSORS, PlantParams, leak_area
from .testbed.plant import outputs as _outputs
from .testbed.plant import rhs, steady_state
from .testbed.sensors import first_order_lag

__all__ = ["CalibrationError", "Calibration", "FaultModel", "fault_model", "calibrate",
           "orifice_diameter_mm",
           "leak_resistance", "identify", "candidate_fit", "CandidateFit", "perturbed_params",
           "plant_response", "fitted_prediction", "cost_profile",
           "SIGNALS", "WINDOW", "DRAWS", "MODEL_UNCERTAINTY", "TEMPERATURE_UNCERTAINTY",
           "CALIBRATED", "NOT_PERTURBED"]

#: The measured signals, in the order of the residual blocks.
SIGNALS: tuple[str, ...] = tuple(s.name for s in SENSORS)
#: Longest post-alarm window [s] (shortened where refinement suspended a signal).
WINDOW: float = 30.0
#: Shortest post-alarm stretch [s] a recording must hold for identification.
MIN_POST_ALARM: float = 1.0
#: Perturbed models behind the model-error part of an interval.
DRAWS: int = 6
#: Relative tolerance of the model's physical coefficients (uniform +- this fraction).
MODEL_UNCERTAINTY: float = 0.2
#: Tolerance of the model's temperatures [K] per unit of ``model_uncertainty``:
#: T_amb, T_open, T_full, T_fill move by +- this times the fraction (+-2 K at 0.2).
TEMPERATURE_UNCERTAINTY: float = 10.0
#: Fields the calibration solves from the nominal window (``T_full`` moves with
#: ``T_open``, ``G_rad_nat`` in proportion to ``G_rad0``).
CALIBRATED: tuple[str, ...] = ("V_air_cold", "T_open", "G_rad0", "k_th_open")
#: Fields a perturbed model keeps: fault inputs and the bleed-hole opening, which
#: the stuck-closed scenario uses as its size.
NOT_PERTURBED: frozenset[str] = frozenset({"s_fan", "s_pump", "x_stuck", "a_leak",
                                           "a_leak_rad", "x_min"})
_TEMPERATURES = frozenset({"T_amb", "T_open", "T_full", "T_fill"})
_RTOL = 1e-5
#: Evaluations of the one-dimensional size search that starts each fit, and the ramps
#: [s] tried before it besides 0.5 s (a valve, a jammed part, a clog building up).
START_ITER: int = 8
START_RAMPS: tuple[float, ...] = (0.1, 2.0, 8.0)
#: Gauge factors (log of the atmospheric pressure's factor) a leak's start also tries.
START_GAUGES: tuple[float, ...] = (-0.1, 0.1)
#: Plant simulations of the trust-region fit of a candidate after its start.
FIT_SIMS: int = 30
#: A candidate whose starting point leaves more than this many times the squared
#: residuals of the best candidate's start (or of the number of residuals, if larger) is
#: rejected without a fit: its residual RMS is at least sqrt(25) = 5 times the best one's.
RELATIVE_REJECT: float = 25.0
#: Relative change of the cost at which a fit stops: 0.1 % of chi2, far below the AIC
#: differences that rank candidates.
FTOL: float = 1e-3
#: Length [s] of the blocks whose means the fit compares: longer than one period of the
#: loop's 14.6 Hz water-hammer mode (68 ms), whose frequency and damping the model knows
#: only roughly, so the fit weighs the flow and pressure transients, not the ringing.
BLOCK: float = 0.1
_SUB = 4                      # fine simulation grid: sample time / _SUB
_ONSET_GRID = 0.02            # s, grid of the onset search over its whole range
_ONSET_LOCAL = 0.1            # s, half-width of a local onset search
_RAMP0 = 0.05                 # s, the ramp is fitted as log(ramp + _RAMP0)
_ONSET_WALL = 1e-3            # s: an onset this far outside its range costs one sigma
_WALL = 1e8                   # residual returned where the plant cannot be integrated
_M2_PER_MM2 = 1e-6


# --------------------------------------------------------------------------- faults


def leak_resistance(area: float, rho: float) -> float:
    """Quadratic resistance ``rho / (2 a^2)`` [Pa/(m^3/s)^2] of an orifice of area ``a = C_d A``.

    ``dp = rho / (2 (C_d A)^2) q^2``, the sharp-orifice law of
    docs/cooling_model.md section 2.4; infinite for a closed valve.

    >>> f"{leak_resistance(leak_area(8.0), 1040.0):.3g}"
    '5.35e+11'
    """
    return math.inf if area <= 0 else rho / (2.0 * area * area)


def orifice_diameter_mm(area: float, cd: float = CD_ORIFICE) -> float:
    """Diameter [mm] of the sharp-edged hole with effective area ``C_d A = area`` [m^2].

    The inverse of :func:`~transcend_lab.systems.cooling.constants.leak_area`
    (``C_d = 0.62``): what a mechanic would measure.

    >>> round(orifice_diameter_mm(leak_area(8.0)), 6)
    8.0
    """
    if area < 0:
        raise ValueError(f"area: expected >= 0, got {area}")
    return 1e3 * math.sqrt(4.0 * area / (cd * math.pi))


class CalibrationError(ValueError):
    """The plant model cannot be brought to a recording's nominal levels (its plant is
    too far from the model's for the calibrated knobs, docs/identification.md section 3).

    A ValueError, so that :func:`identify` keeps its documented errors; the pipeline
    catches it, warns and leaves the diagnosis without identification.
    """


@dataclass(frozen=True)
class FaultModel:
    """How one candidate fault is simulated and how its size is reported.

    Attributes
    ----------
    fault : str
        ``PARAM+`` / ``PARAM-``.
    parameter, field, kind : str
        Diagnosis-model parameter, the plant field the testbed changes and how
        (``'leak'``, ``'factor'``, ``'level'``; see
        :data:`~transcend_lab.systems.cooling.constants.FAULT_PARAMETERS`).
    size_unit : str
        The unit of the scenario sizes (``tl.testbed.SCENARIOS[...].size_unit``).
    nominal : float
        The size that means "no fault" (0 mm, factor 1, the operating opening,
        speed ratio 1).
    lower, upper : float
        The sizes the fault's direction allows.
    ramped : bool
        Whether the change ramps with a fitted duration; inertances change as
        momentum-conserving steps and leaks open as steps (a hole opens at
        once; the fitted onset absorbs a short valve travel).
    """

    fault: str
    parameter: str
    field: str
    kind: str
    size_unit: str
    nominal: float
    lower: float
    upper: float
    ramped: bool

    # the optimiser's coordinate: the logarithm of the leak area, the factor or the
    # stuck opening (model errors act multiplicatively on them), a speed ratio itself
    def to_internal(self, size: float) -> float:
        """The optimiser's coordinate of a size."""
        if self.kind == "leak":
            return math.log(leak_area(max(size, MIN_DIAMETER_MM)) / _M2_PER_MM2)
        if self.kind == "factor" or self.field == "x_stuck":
            return math.log(size)
        return float(size)

    def from_internal(self, theta: float) -> float:
        """The size of an optimiser coordinate."""
        theta = min(max(float(theta), -700.0), 700.0)   # keeps exp() finite
        if self.kind == "leak":
            return orifice_diameter_mm(math.exp(theta) * _M2_PER_MM2)
        if self.kind == "factor" or self.field == "x_stuck":
            return math.exp(theta)
        return float(theta)

    def field_value(self, size: float, params: PlantParams) -> float:
        """The plant field's value for a fault of ``size``."""
        if self.kind == "leak":
            return leak_area(size)
        if self.kind == "factor":
            return getattr(params, self.field) * size
        return float(size)

    def parameter_value(self, size: float, params: PlantParams) -> tuple[float, str]:
        """The fault parameter's value and unit: a leak's quadratic resistance, a field value."""
        if self.kind == "leak":
            return leak_resistance(leak_area(size), params.rho), "Pa/(m^3/s)^2"
        if self.kind == "factor":
            return getattr(params, self.field) * size, PlantParams.unit(self.field)
        return float(size), PlantParams.unit(self.field)


_LEVEL_UNITS = {"x_stuck": "stuck opening x", "s_pump": "pump speed ratio",
                "s_fan": "fan speed ratio"}
#: Largest factor a resistance or inertance fault may reach, and the smallest.
FACTOR_RANGE: tuple[float, float] = (1e-3, 1e3)
#: Largest and smallest leak diameters [mm] the fit considers.
MAX_DIAMETER_MM: float = 30.0
MIN_DIAMETER_MM: float = 0.1
#: Upper ends of the speed ratios for Hpump+ and Grad+, and lower ends for Hpump- and
#: Grad- (a stopped fan still leaves natural draught; a pump below 5 % speed barely moves
#: the coolant and its simulation is very slow).
MAX_SPEED_RATIO: dict[str, float] = {"s_pump": 2.0, "s_fan": 3.0}
MIN_SPEED_RATIO: dict[str, float] = {"s_pump": 0.05, "s_fan": 0.0}


def fault_model(fault: Fault | str, opening: float | None = None) -> FaultModel:
    """The :class:`FaultModel` of a candidate, or ValueError saying why it has none.

    Parameters
    ----------
    fault : Fault or str
        E.g. ``'Rleak-'``.
    opening : float, optional
        The thermostat opening at the operating point (bounds of ``Rthermo``);
        default: the nominal plant's.

    Raises
    ------
    ValueError
        For a parameter the plant does not simulate (``Crad``, ``Rleak_up``), an
        unknown one, or a direction the nominal plant cannot take (a leak that
        is already closed cannot close further: ``Rleak+``).

    Examples
    --------
    >>> fm = fault_model('Rrad+')
    >>> fm.field, fm.size_unit, fm.nominal, fm.lower
    ('k_rad', 'factor on k_rad', 1.0, 1.0)
    >>> fault_model('Rleak+')
    Traceback (most recent call last):
    ...
    ValueError: Rleak+: the nominal plant has no open leak (Rleak is infinite), so Rleak ...
    """
    f = Fault.parse(fault) if isinstance(fault, str) else fault
    name = str(f)
    up = f.direction.value == "+"
    if f.param not in FAULT_PARAMETERS:
        raise ValueError(f"{name}: no plant parameter for {f.param!r}; the cooling plant "
                         f"knows {sorted(FAULT_PARAMETERS)}")
    fld, kind, _ = FAULT_PARAMETERS[f.param]
    if fld is None or kind is None:
        raise ValueError(f"{name}: the testbed plant does not simulate {f.param} "
                         f"(docs/cooling_model.md section 12)")
    if kind == "leak":
        if up:
            raise ValueError(f"{name}: the nominal plant has no open leak ({f.param} is "
                             f"infinite), so {f.param} cannot increase")
        # a hole opens at once (the onset absorbs a short valve travel): no ramp is fitted
        return FaultModel(name, f.param, fld, kind, "leak diameter [mm]", 0.0,
                          MIN_DIAMETER_MM, MAX_DIAMETER_MM, False)
    if kind == "factor":
        lo, hi = (1.0, FACTOR_RANGE[1]) if up else (FACTOR_RANGE[0], 1.0)
        return FaultModel(name, f.param, fld, kind, f"factor on {fld}", 1.0, lo, hi,
                          not fld.startswith("I_"))
    if fld == "x_stuck":
        p = PlantParams()
        x0 = steady_state(p).outputs["x"] if opening is None else float(opening)
        # a stuck-closed valve (Rthermo+) is more closed than at the operating point
        lo, hi = (p.x_min, x0) if up else (x0, 1.0)
        if hi - lo < 1e-3:
            state = "closed to its bleed hole" if up else "fully open"
            raise ValueError(f"{name}: the thermostat is already {state} at the operating "
                             f"point (x = {x0:.3f}), so it cannot move further that way")
        return FaultModel(name, f.param, fld, kind, _LEVEL_UNITS[fld], x0, lo, hi, True)
    # speed ratios: Hpump- / Grad- slow down (Grad is the heat-transfer parameter)
    lo, hi = (1.0, MAX_SPEED_RATIO[fld]) if up else (MIN_SPEED_RATIO[fld], 1.0)
    return FaultModel(name, f.param, fld, kind, _LEVEL_UNITS[fld], 1.0, lo, hi, True)


# --------------------------------------------------------------------------- calibration


@dataclass(frozen=True)
class Calibration:
    """The model at the recording's operating point.

    Attributes
    ----------
    params : PlantParams
        The model's parameters with :data:`CALIBRATED` solved.
    state : ndarray
        Its steady state (nine states).
    nominal, sigma : dict
        Per signal the mean of the nominal window (spikes left out) and the
        per-sample noise sigma (:func:`~transcend_lab.diagnosis.identification.noise_sigma`).
    model : dict
        The calibrated model's steady readings (T1 T2 [degC], P1 P2 [kPa]).
    opening : float
        Thermostat opening at the operating point.
    window : (float, float)
        The nominal window [s].
    """

    params: PlantParams
    state: np.ndarray
    nominal: dict[str, float]
    sigma: dict[str, float]
    model: dict[str, float]
    opening: float
    window: tuple[float, float]
    tolerance: np.ndarray = field(default_factory=lambda: np.ones(3))

    @property
    def calibrated(self) -> dict[str, float]:
        """The solved fields and their values."""
        return {f: float(getattr(self.params, f)) for f in CALIBRATED}


_SS_SCALE = np.array([1e-3, 1e-3, 1e-3, 1e3, 1.0, 1.0, 1.0, 1.0, 1.0])


def _steady_near(p: PlantParams, near: np.ndarray | None) -> tuple[np.ndarray, dict[str, float]]:
    """Steady state of ``p`` (closed loop as filled cold), solved from a nearby state.

    The calibration moves the model in small steps, so fsolve started from the
    previous steady state converges in a few iterations; the testbed's
    :func:`~transcend_lab.systems.cooling.testbed.plant.steady_state` is the
    fallback (and the definition: the same nine balances, with the inventory
    condition ``q_top + C_lh p2 = 0`` in place of ``dq_top/dt = 0``).
    """
    if near is not None:
        rscale = np.array([1e-3 / p.I_e * 1e3, 1e-3 / p.I_ro * 1e3, 1.0, 1.0,
                           1e-3, 1e-3, 1e-3, 1e-3, 1e-3])

        def eqs(z: np.ndarray) -> np.ndarray:
            y = z * _SS_SCALE
            r = np.array(rhs(0.0, y, p)) / rscale
            r[2] = (y[2] + p.C_lh * y[3]) / 1e-6
            return r

        z, _, ier, _ = fsolve(eqs, np.asarray(near, float) / _SS_SCALE, full_output=True,
                              xtol=1e-12)
        if ier == 1 and np.all(np.isfinite(z)) and np.max(np.abs(eqs(z))) <= 1e-6:
            y = z * _SS_SCALE
            return y, {k: float(np.asarray(v)) for k, v in _outputs(y, p).items()}
    ss = steady_state(p)
    return np.asarray(ss.state, float), dict(ss.outputs)


#: What the calibration matches: the mean of P1 and P2 [kPa], T2 [degC] and T2 - T1 [K]
#: (the housing's heat loss over the loop flow, so a flow meter).
LEVELS: tuple[str, ...] = ("P", "T2", "T2-T1")


def _level_tolerance(sigma: dict[str, float], n: int) -> np.ndarray:
    """Standard errors of the three levels from ``n`` nominal samples (floors keep the
    least squares well scaled for near noise-free data)."""
    r = 1.0 / math.sqrt(max(n, 1))
    return np.array([max(0.5 * math.hypot(sigma["P1"], sigma["P2"]) * r, 1e-3),
                     max(sigma["T2"] * r, 1e-4),
                     max(math.hypot(sigma["T1"], sigma["T2"]) * r, 1e-4)])


def _level_vector(o: dict[str, float]) -> np.ndarray:
    return np.array([0.5 * (o["P1"] + o["P2"]), o["T2"], o["T2"] - o["T1"]])


def _with_knobs(base: PlantParams, z: np.ndarray) -> PlantParams:
    """``base`` with the calibration knobs ``z`` (log factors and a temperature shift)."""
    f_air, shift, f_rad, f_th = math.exp(z[0]), float(z[1]), math.exp(z[2]), math.exp(z[3])
    return replace(base, V_air_cold=base.V_air_cold * f_air, T_open=base.T_open + shift,
                   T_full=base.T_full + shift, G_rad0=base.G_rad0 * f_rad,
                   G_rad_nat=base.G_rad_nat * f_rad, k_th_open=base.k_th_open * f_th)


#: Prior spread of the calibration knobs: log factors of V_air_cold, G_rad0 and k_th_open
#: (+-20 % uniform has a standard deviation of 0.115) and the thermostat shift [K].
_KNOB_PRIOR = np.array([0.115, 2.0, 0.115, 0.115])


def _solve_levels(base: PlantParams, target: np.ndarray, tol: np.ndarray,
                  name: str = "recording", near: np.ndarray | None = None
                  ) -> tuple[PlantParams, np.ndarray, dict]:
    """The knobs that bring the steady levels to ``target``, closest to the prior model.

    Least squares of the level misfits (in their tolerances) plus the knobs'
    departures from the uncalibrated model (in their prior spreads): the
    levels decide what they can, the prior the rest (three levels, four
    knobs).  Raises ValueError when the model cannot come within ten
    tolerances of the pressure level or of T2.
    """
    state = {"y": near if near is not None else steady_state(base).state}

    def res(z: np.ndarray) -> np.ndarray:
        try:
            y, o = _steady_near(_with_knobs(base, z), state["y"])
        except ValueError:
            return np.full(len(LEVELS) + 4, _WALL)
        state["y"] = y
        return np.concatenate([(_level_vector(o) - target) / tol, z / _KNOB_PRIOR])

    lim = math.log(3.0)
    sol = least_squares(res, np.zeros(4), bounds=([-lim, -25.0, -lim, -lim],
                                                  [lim, 25.0, lim, lim]),
                        x_scale=[0.1, 1.0, 0.1, 0.1], diff_step=1e-4, xtol=1e-10,
                        ftol=1e-10, max_nfev=60)
    p = _with_knobs(base, sol.x)
    y, o = _steady_near(p, state["y"])
    miss = np.abs(_level_vector(o) - target) / tol
    if not np.all(miss[:2] <= 10.0):
        worst = LEVELS[int(np.argmax(miss[:2]))]
        raise CalibrationError(f"{name}: calibration failed: the model cannot reach the nominal "
                         f"levels (mean P {target[0]:.2f} kPa, T2 {target[1]:.2f} degC, "
                         f"T2-T1 {target[2]:.3f} K; worst {worst})")
    return p, y, o


def _nominal(recording: Recording, sigma: dict[str, float] | None = None
             ) -> tuple[dict[str, float], dict[str, float], int]:
    """Steady level and per-sample noise sigma of each signal in the nominal window.

    The level is the mean of the window without its spikes; if the two halves
    of the window differ by more than six standard errors on some signal (a
    start-up transient), only the later half is used.  Sigma comes from the
    first differences (:func:`~transcend_lab.diagnosis.identification.noise_sigma`)
    unless given.  Returns the levels, the sigmas and the samples averaged.
    """
    t = recording.time
    a, b = recording.nominal_window
    m = (t >= a - 1e-9) & (t <= b + 1e-9)
    late = t[m] >= 0.5 * (a + b)
    ys, sg, keep = {}, {}, {}
    for s in SIGNALS:
        y = recording.frame[s].to_numpy(dtype=float)[m]
        given = None if sigma is None else sigma.get(s)
        if given is not None:
            if isinstance(given, bool) or not isinstance(given, (int, float)) or not given > 0:
                raise ValueError(f"sigma: {s}: expected a number > 0, got {given!r}")
            sg[s] = float(given)
        else:
            sg[s] = gid.noise_sigma(y, name=s)
        ys[s], keep[s] = y, ~gid.outlier_mask(y, sg[s])
    unsteady = False
    for s in SIGNALS:
        e, l_ = ys[s][keep[s] & ~late], ys[s][keep[s] & late]
        if e.size and l_.size:
            se = sg[s] * math.sqrt(1.0 / e.size + 1.0 / l_.size)
            unsteady |= abs(float(e.mean()) - float(l_.mean())) > 6.0 * se
    use = late if unsteady else np.ones_like(late)
    mean = {s: float(np.mean(ys[s][keep[s] & use])) if (keep[s] & use).any()
            else float(np.median(ys[s])) for s in SIGNALS}
    return mean, sg, int(use.sum())


#: Margin [Pa] kept between the calibrated top-tank pressure and the cap's relief setting.
CAP_MARGIN: float = 5e3


def _cap_closed(p: PlantParams, y: np.ndarray) -> tuple[PlantParams, np.ndarray]:
    """Raise the cap's relief setting above the operating pressure if need be.

    The nominal window is steady, so the cap is not venting there; a model
    calibrated to a pressure level above its own cap setting would vent at
    once.  The setting is lifted to ``CAP_MARGIN`` above the top-tank
    pressure (the steady state does not change: the cap is closed).
    """
    p_top = float(_outputs(y, p)["P_top"]) * 1e3 - p.p_atm
    if p_top > p.P_cap - CAP_MARGIN:
        p = replace(p, P_cap=p_top + CAP_MARGIN)
    return p, y


def calibrate(recording: Recording, params: PlantParams | None = None,
              sigma: dict[str, float] | None = None) -> Calibration:
    """Calibrate the model's operating point on the recording's nominal window.

    The nominal window tells the four steady readings and their noise, not the
    flows or the plant's coefficients.  Two fields are solved from it
    (:data:`CALIBRATED`): the cold air volume of the top tank, which sets the
    pressure level of the whole loop (and the air pocket's compliance at that
    level, ``V_air / P_top`` with ``V_air = p_atm V_air_cold / P_top``), to the
    mean of P1 and P2; and the thermostat's start-to-open temperature (with
    ``T_full`` moved along), which sets the regulated coolant temperature, to
    T2.  Everything else is model error (docs/identification.md section 3).

    Parameters
    ----------
    recording : Recording
        With columns T1 T2 P1 P2 and a nominal window of at least 20 samples.
    params : PlantParams, optional
        The model before calibration (default: the nominal plant).
    sigma : dict, optional
        Per-sample noise sigma per signal (degC, kPa), instead of estimating it
        from the nominal window (needed for noise-free data).

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        A missing column, a too short window, or levels the model cannot reach.

    Examples
    --------
    >>> import transcend_lab as tl
    >>> rec = tl.testbed.simulate('nominal', duration=30.0, V_air_cold=1.8e-3, seed=1)
    >>> cal = calibrate(rec)
    >>> round(cal.calibrated['V_air_cold'] * 1e3, 2)
    1.8
    """
    missing = [s for s in SIGNALS if s not in recording.signals]
    if missing:
        raise ValueError(f"recording: missing column(s) {missing}: identification fits "
                         f"{list(SIGNALS)}")
    base = PlantParams() if params is None else params
    if not isinstance(base, PlantParams):
        raise TypeError(f"params: expected PlantParams, got {type(base).__name__}")
    mean, sigma, n = _nominal(recording, sigma)
    target = _level_vector(mean)
    src = str(recording.meta.get("origin") or recording.meta.get("path") or "recording")
    p, y, o = _solve_levels(base, target, _level_tolerance(sigma, n), src)
    p, y = _cap_closed(p, y)
    return Calibration(p, y, mean, sigma, {s: float(o[s]) for s in SIGNALS}, float(o["x"]),
                       tuple(map(float, recording.nominal_window)),
                       _level_tolerance(sigma, n))


def perturbed_params(params: PlantParams, rng: np.random.Generator,
                     uncertainty: float = MODEL_UNCERTAINTY) -> PlantParams:
    """One draw of a plant within the model's tolerance.

    Every physical coefficient of ``params`` is multiplied by a factor uniform
    in ``[1 - u, 1 + u]``; the temperatures (``T_amb``, ``T_open``,
    ``T_full``, ``T_fill``) move by ``u * TEMPERATURE_UNCERTAINTY`` K at most
    (+-2 K at u = 0.2), ``T_full`` never below ``T_open + 1``; the fault
    inputs and the bleed hole (:data:`NOT_PERTURBED`) stay.  The same rule
    draws the mismatched plants of notebook 08.

    Examples
    --------
    >>> import numpy as np
    >>> p = perturbed_params(PlantParams(), np.random.default_rng(0))
    >>> 0.8 <= p.k_rad / PlantParams().k_rad <= 1.2, p.a_leak, abs(p.T_amb - 25.0) <= 2.0
    (True, 0.0, True)
    """
    if not 0.0 <= uncertainty < 1.0:
        raise ValueError(f"uncertainty: expected a fraction in [0, 1), got {uncertainty}")
    kw: dict[str, float] = {}
    for f in fields(PlantParams):
        v = getattr(params, f.name)
        if f.name in NOT_PERTURBED or not math.isfinite(v):
            continue
        if f.name in _TEMPERATURES:
            kw[f.name] = v + uncertainty * TEMPERATURE_UNCERTAINTY * rng.uniform(-1.0, 1.0)
        else:
            kw[f.name] = v * rng.uniform(1.0 - uncertainty, 1.0 + uncertainty)
    kw["T_full"] = max(kw["T_full"], kw["T_open"] + 1.0)
    return replace(params, **kw)


def _ensemble(cal: Calibration, draws: int, uncertainty: float, seed: int
              ) -> list[tuple[PlantParams, np.ndarray, float]]:
    """Plausible models: perturbed within the tolerance, recalibrated to the levels.

    Each draw perturbs the calibrated model's coefficients
    (:func:`perturbed_params`, ``uncertainty``) and the nominal levels by their
    standard errors (the nominal window's noise), then solves the calibration
    knobs again; draws whose levels the model cannot reach are left out.
    """
    if draws <= 0:
        return []
    rng = np.random.default_rng(seed)
    target = _level_vector(cal.nominal)
    out = []
    tries = 0
    while len(out) < draws and tries < 4 * draws:
        tries += 1
        p = perturbed_params(cal.params, rng, uncertainty) if uncertainty > 0 else cal.params
        t = target + cal.tolerance * rng.standard_normal(target.size)
        try:
            p, y, o = _solve_levels(p, t, cal.tolerance, near=cal.state)
            p, y = _cap_closed(p, y)
        except (ValueError, np.linalg.LinAlgError):
            continue
        out.append((p, y, float(o["x"])))
    return out


# --------------------------------------------------------------------------- one candidate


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


@dataclass(frozen=True)
class _Data:
    """The fitted window: samples, spike mask, and the block means the fit compares."""

    t: np.ndarray                 # sample times of the window
    y: np.ndarray                 # (signals, n) measured
    keep: np.ndarray              # (signals, n) not a spike
    mu: np.ndarray                # (signals,) nominal means
    sigma: np.ndarray             # (signals,)
    onset: tuple[float, float]    # bounds of the onset
    window: tuple[float, float]
    h: float
    starts: np.ndarray            # first sample of each block
    count: np.ndarray             # (signals, blocks) samples kept per block
    ybar: np.ndarray              # (signals, blocks) block means of the kept samples
    weight: np.ndarray            # (signals, blocks) sqrt(count) / sigma

    def block_means(self, pred: np.ndarray) -> np.ndarray:
        """Means of ``pred`` (signals, samples) over the kept samples of each block."""
        s = np.add.reduceat(np.where(self.keep, pred, 0.0), self.starts, axis=1)
        return s / np.maximum(self.count, 1)

    def residuals(self, pred: np.ndarray) -> np.ndarray:
        """Weighted block residuals (signals x blocks, flattened), in noise sigmas."""
        return ((self.ybar - self.block_means(pred)) * self.weight).ravel()

    @property
    def blocks(self) -> int:
        return int(self.starts.size)


@dataclass(frozen=True)
class CandidateFit:
    """The fit of one candidate (what :func:`identify` reports, before ranking).

    Attributes
    ----------
    model : FaultModel
    fit : FitResult
        Parameters ``size`` (internal coordinate), ``ramp`` (if ramped) and
        ``onset``.
    size : float
        The estimate in ``model.size_unit``.
    ramp, onset : float
        [s].
    prediction : ndarray
        (signals, samples) of the best fit.
    """

    model: FaultModel
    fit: gid.FitResult
    size: float
    ramp: float
    onset: float
    prediction: np.ndarray
    sims: int
    gauge: float = 0.0
    p_atm: float = math.nan
    dshift: float = 0.0          # d(size coordinate) / d(gauge) at the estimate
    theta: float = math.nan      # the size coordinate of ``size``

    @property
    def parameters(self) -> int:
        return len(self.fit.x)


#: Prior spread of the fitted atmospheric-pressure factor of a leak candidate (log):
#: +-20 % uniform has a standard deviation of 0.115.
GAUGE_PRIOR: float = 0.115


class _Problem:
    """Residuals of one candidate as a function of its fitted parameters.

    The vector is (size, [ramp], [gauge], onset): ``ramp`` for faults that can
    ramp, ``gauge`` (the log factor on the atmospheric pressure, with a prior
    residual ``gauge / GAUGE_PRIOR``) for leaks, whose outflow and air-pocket
    compliance both depend on the gauge pressure (docs/identification.md
    section 4), and the onset relative to the start of its range.
    """

    def __init__(self, cal: Calibration, fm: FaultModel, data: _Data,
                 params: PlantParams | None = None, state: np.ndarray | None = None,
                 opening: float | None = None) -> None:
        self.cal, self.fm, self.data = cal, fm, data
        self.params = cal.params if params is None else params
        self.state = cal.state if state is None else state
        self.opening = cal.opening if opening is None else opening
        self.duration = data.window[1] - data.onset[0] + 2 * data.h
        self.gauge = fm.kind == "leak"
        self.cache: dict[tuple[float, ...], tuple[np.ndarray, np.ndarray]] = {}
        self.plants: dict[float, tuple[PlantParams, np.ndarray]] = {}
        self.budget: int | None = None      # simulations allowed before a fit must end
        # gauge pressure of the loop at the calibrated level [Pa]
        self.p_gauge = 0.5 * (cal.nominal["P1"] + cal.nominal["P2"]) * 1e3 - self.params.p_atm

    def shift(self, phi: float) -> float:
        """How far the gauge factor ``phi`` moves a leak's log area at a fixed drain rate.

        The air pocket drains at ``dP/dt = f / C`` with ``f ~ a sqrt(P - p_atm)`` and,
        at a fixed absolute level, ``C ~ p_atm / (P - p_atm)``: so
        ``log a + 1.5 log(P - p_atm) - log p_atm`` is what the first seconds fix.  The
        optimiser's size coordinate is that combination (equal to the log area at
        ``phi = 0``), which keeps size and gauge from trading off along a narrow
        curved valley.
        """
        if not self.gauge or phi == 0.0:
            return 0.0
        pg = self.p_gauge + self.params.p_atm * (1.0 - math.exp(phi))
        if pg <= 1e3 or self.p_gauge <= 1e3:
            return 0.0
        return phi - 1.5 * math.log(pg / self.p_gauge)

    def dshift(self, phi: float) -> float:
        """d shift / d phi (0 for faults without a gauge)."""
        if not self.gauge:
            return 0.0
        e = self.params.p_atm * math.exp(phi)
        pg = self.p_gauge + self.params.p_atm - e
        return 1.0 + 1.5 * e / pg if pg > 1e3 else 1.0

    def plant(self, phi: float) -> tuple[PlantParams, np.ndarray]:
        """The model with its atmospheric pressure times ``exp(phi)`` at the same levels.

        The cold air volume is re-solved so that the absolute top-tank pressure
        stays (Boyle: ``P V_air = p_atm V_air_cold``, with the same expansion
        volume ``V_air_cold - V_air``), then the steady state.
        """
        key = round(float(phi), 12)
        if key not in self.plants:
            if key == 0.0:
                self.plants[key] = (self.params, self.state)
            else:
                p = self.params
                o = _outputs(self.state, p)
                p_top = float(o["P_top"]) * 1e3
                v_air = float(o["V_air_L"]) * 1e-3
                p_atm = p.p_atm * math.exp(phi)
                if p_top - p_atm < 1e3:
                    raise RuntimeError("gauge: the top tank would be below atmospheric")
                v_cold = p_top * (p.V_air_cold - v_air) / (p_top - p_atm)
                q = replace(p, p_atm=p_atm, V_air_cold=v_cold)
                try:
                    y, _ = _steady_near(q, self.state)
                except ValueError as exc:
                    raise RuntimeError(str(exc)) from None
                self.plants[key] = (q, y)
        return self.plants[key]

    def response(self, theta: float, ramp: float, phi: float = 0.0
                 ) -> tuple[np.ndarray, np.ndarray]:
        key = (round(float(theta), 12), round(float(ramp), 12), round(float(phi), 12))
        if key not in self.cache:
            if self.budget is not None and len(self.cache) >= self.budget:
                raise gid.BudgetExceeded
            size = self.fm.from_internal(theta + self.shift(phi))
            p, y = self.plant(phi)
            self.cache[key] = _response(p, y, self.fm, size, ramp, self.duration,
                                        self.data.h, self.opening)
        return self.cache[key]

    def predict(self, theta: float, ramp: float, onset: float, phi: float = 0.0
                ) -> np.ndarray:
        tau, dev = self.response(theta, ramp, phi)
        d = self.data
        rel = d.t - onset
        return np.array([d.mu[i] + np.interp(rel, tau, dev[i], left=0.0)
                         for i in range(len(SIGNALS))])

    def weighted(self, pred: np.ndarray) -> np.ndarray:
        return self.data.residuals(pred)

    def split(self, x: np.ndarray) -> tuple[float, float, float, float]:
        """(size coordinate, ramp, onset, gauge) of an optimiser vector.

        The vector holds the size coordinate, ``log(ramp + 0.05 s)`` for a
        fault that can ramp, the gauge factor for a leak, and the *middle* of
        the ramp relative to the start of the onset range: the data fix the
        middle of a ramp well and its length less, so this keeps the fit
        well conditioned (onset and length alone trade off along a diagonal
        valley).
        """
        x = [float(v) for v in x]
        theta = x.pop(0)
        ramp = max(math.exp(x.pop(0)) - _RAMP0, 0.0) if self.fm.ramped else 0.0
        phi = x.pop(0) if self.gauge else 0.0
        return theta, ramp, x[0] + self.data.onset[0] - 0.5 * ramp, phi

    def vector(self, theta: float, ramp: float, onset: float, phi: float) -> np.ndarray:
        """The optimiser vector of (size coordinate, ramp, onset, gauge)."""
        ramp = ramp if self.fm.ramped else 0.0
        v = [theta] + ([math.log(ramp + _RAMP0)] if self.fm.ramped else []) + (
            [phi] if self.gauge else [])
        return np.array(v + [onset + 0.5 * ramp - self.data.onset[0]], float)

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """Data residuals, then the gauge prior (leaks) and the onset-range walls."""
        theta, ramp, onset, phi = self.split(x)
        lo, hi = self.data.onset
        extra = [phi / GAUGE_PRIOR] if self.gauge else []
        extra += [max(lo - onset, 0.0) / _ONSET_WALL, max(onset - hi, 0.0) / _ONSET_WALL]
        try:
            r = self.weighted(self.predict(theta, ramp, max(onset, lo - 1.0), phi))
        except RuntimeError:   # the plant cannot be integrated there: a wall for the fit
            r = np.full(self.data.ybar.size, _WALL)
        return np.concatenate([r, extra])

    def best_onset(self, theta: float, ramp: float, phi: float = 0.0,
                   near: float | None = None) -> float:
        """The best onset in its whole range, or within 0.1 s of ``near``."""
        d = self.data
        lo, hi = d.onset
        if near is not None:
            lo, hi = max(lo, near - _ONSET_LOCAL), min(hi, near + _ONSET_LOCAL)
        return gid.best_shift(lambda s: self.weighted(self.predict(theta, ramp, s, phi)),
                              lo, hi, _ONSET_GRID if near is None else _ONSET_GRID / 4)

    def parameters(self, theta0: float, ramp0: float, onset0: float, phi0: float = 0.0
                   ) -> list[gid.Parameter]:
        fm = self.fm
        lo, hi = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
        span = hi - lo
        logc = fm.kind in ("leak", "factor") or fm.field == "x_stuck"
        par = [gid.Parameter("size", lo, hi, theta0, 0.5 if logc else 0.1 * span)]
        if fm.ramped:
            rmax = max(self.data.window[1] - self.data.onset[0], 0.1)
            par.append(gid.Parameter("ramp", math.log(_RAMP0), math.log(rmax + _RAMP0),
                                     math.log(min(ramp0, rmax) + _RAMP0), 0.5))
        else:
            rmax = 0.0
        if self.gauge:   # within the +-20 % tolerance of the atmospheric pressure
            lo_g, hi_g = math.log(1.0 - MODEL_UNCERTAINTY), math.log(1.0 + MODEL_UNCERTAINTY)
            par.append(gid.Parameter("gauge", lo_g, hi_g, min(max(phi0, lo_g), hi_g),
                                     GAUGE_PRIOR))
        o0, o1 = self.data.onset
        mid = onset0 + 0.5 * (ramp0 if fm.ramped else 0.0) - o0
        par.append(gid.Parameter("middle", 0.0, o1 - o0 + 0.5 * rmax + 1e-9,
                                 min(max(mid, 0.0), o1 - o0 + 0.5 * rmax), 0.05))
        return par


def _start_sizes(fm: FaultModel) -> list[float]:
    """Sizes spread over the allowed range (log-spaced where the coordinate is a log)."""
    if fm.kind == "leak":
        return [0.7, 2.0, 5.0, 12.0]
    if fm.kind == "factor":
        return [1.3, 2.5, 8.0, 30.0] if fm.upper > 1 else [0.8, 0.5, 0.2, 0.05]
    lo, hi = fm.lower, fm.upper
    far, near = (lo, hi) if fm.nominal >= hi - 1e-12 else (hi, lo)
    if fm.field == "x_stuck":   # geometric towards the far end
        return [near * (far / near) ** q for q in (0.15, 0.35, 0.6, 1.0)]
    return [near + (far - near) * q for q in (0.15, 0.35, 0.6, 1.0)]


def _start(prob: _Problem) -> tuple[float, float, float, float]:
    """Starting size coordinate, ramp, onset and gauge of a fit.

    1. a scan of sizes over the allowed range, the ramp at 0.5 s;
    2. at the best size, the ramps of :data:`START_RAMPS` (a fast valve, a
       clog building up, a fan spinning down);
    3. a bounded 1-D search of the size at the best ramp;
    4. for a leak, the gauge factors of :data:`START_GAUGES` at that size, and
       if one is better, the size search again there (size and gauge trade
       off: a lower atmospheric pressure needs a smaller hole).

    The onset of every trial is found by a grid search (it needs no
    simulation): over its whole range in the scan, near the scan's best after.
    """
    fm = prob.fm
    seen: dict[tuple[float, float, float], float] = {}

    def cost(th: float, ramp: float, near: float | None = None, phi: float = 0.0) -> float:
        on = prob.best_onset(th, ramp, phi, near=near)
        seen[(th, ramp, phi)] = on
        r = prob.residuals(prob.vector(th, ramp, on, phi))
        return float(r[:prob.data.ybar.size] @ r[:prob.data.ybar.size])

    ramp0 = 0.5 if fm.ramped else 0.0
    grid = [fm.to_internal(min(max(s, fm.lower), fm.upper)) for s in _start_sizes(fm)]
    costs = [cost(th, ramp0) for th in grid]
    i = int(np.argmin(costs))
    th0, best = grid[i], (costs[i], ramp0)
    if fm.ramped:
        rmax = prob.data.window[1] - prob.data.onset[0]
        for rp in START_RAMPS:
            if rp < rmax:
                c = cost(th0, rp)
                if c < best[0]:
                    best = (c, rp)
    ramp = best[1]
    near = seen[(th0, ramp, 0.0)]
    lo_b, hi_b = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
    a = grid[i - 1] if i > 0 else lo_b
    b = grid[i + 1] if i + 1 < len(grid) else hi_b

    def size_search(phi: float, th: float, c0: float) -> tuple[float, float]:
        res = minimize_scalar(lambda t: cost(t, ramp, near, phi), bounds=(a, b),
                              method="bounded",
                              options={"xatol": 0.01 * (b - a), "maxiter": START_ITER})
        return (float(res.x), float(res.fun)) if res.fun < c0 else (th, c0)

    c_best = best[0]
    if b > a:
        th0, c_best = size_search(0.0, th0, c_best)
    phi0 = 0.0
    if prob.gauge:
        for g in START_GAUGES:
            c = cost(th0, ramp, near, g)
            if c < c_best:
                phi0, c_best = g, c
        if phi0 != 0.0 and b > a:
            th0, c_best = size_search(phi0, th0, c_best)
    return th0, ramp, seen.get((th0, ramp, phi0), near), phi0


def candidate_fit(cal: Calibration, fm: FaultModel, data: _Data, *, sims: int | None = 30,
                  max_nfev: int = 60) -> CandidateFit:
    """Least squares of one candidate: a starting search, then a trust-region fit.

    Parameters
    ----------
    cal, fm, data
        The calibrated model, the candidate and the fitted window.
    sims : int or None
        Plant simulations the trust-region fit may run after the start (its
        Jacobians included; a change of onset needs none); 0 keeps the start,
        with its Jacobian; None: no limit.

    After the fit the onset is searched once more, since the water-hammer
    oscillation gives the cost one basin per period.
    """
    prob = _Problem(cal, fm, data)
    th0, rp0, on0, ph0 = _start(prob)
    par = prob.parameters(th0, rp0, on0, ph0)
    x0 = prob.vector(th0, rp0, on0, ph0)
    if sims == 0:
        r0 = prob.residuals(x0)
        stub = gid.FitResult(tuple(p.name for p in par), x0, r0, np.zeros((r0.size, x0.size)),
                             float(r0 @ r0), 1, False, "start only", (),
                             np.array([p.lower for p in par]), np.array([p.upper for p in par]))
        fit = gid.jacobian_at(prob.residuals, stub, x0, scale=[p.scale for p in par])
    else:
        prob.budget = None if sims is None else len(prob.cache) + sims
        fit = gid.fit_least_squares(prob.residuals, par, max_nfev=max_nfev, xtol=1e-6,
                                    ftol=FTOL)
        prob.budget = None
    theta, ramp, onset, phi = prob.split(fit.x)
    if sims != 0:
        on2 = prob.best_onset(theta, ramp, phi)
        if abs(on2 - onset) > 1e-4:
            moved = gid.jacobian_at(prob.residuals, fit, prob.vector(theta, ramp, on2, phi),
                                    scale=[p.scale for p in par])
            if moved.chi2 < fit.chi2:
                fit = moved
                theta, ramp, onset, phi = prob.split(fit.x)
    pred = prob.predict(theta, ramp, onset, phi)
    return CandidateFit(fm, fit, fm.from_internal(theta + prob.shift(phi)), ramp, onset, pred,
                        len(prob.cache), phi, prob.plant(phi)[0].p_atm, prob.dshift(phi),
                        theta + prob.shift(phi))


def start_cost(cal: Calibration, fm: FaultModel, data: _Data) -> float:
    """Sum of squared data residuals at the starting point of :func:`candidate_fit`."""
    prob = _Problem(cal, fm, data)
    th0, rp0, on0, ph0 = _start(prob)
    r = prob.residuals(prob.vector(th0, rp0, on0, ph0))[:data.ybar.size]
    return float(r @ r)


# --------------------------------------------------------------------------- the window


def _step_time(result: Any, trace: Any) -> float:
    st = getattr(trace, "step_time", None) if trace is not None else None
    if st:
        return float(st)
    times = np.asarray(result.history["time"], float) if len(result.history) else np.zeros(0)
    if times.size >= 2:
        return float(np.median(np.diff(times)))
    return 1.0


def _settled_signals(trace: Any) -> set[str]:
    """Signals the monitor suspended on the *settled* response (none without a trace)."""
    frame = getattr(trace, "frame", None)
    if frame is None or "suspension" not in frame.columns:
        return set()
    return {str(m) for m in frame.loc[frame["suspension"] == "settled", "signal"]}


def _window(recording: Recording, result: Any, trace: Any, window: float
            ) -> tuple[tuple[float, float], tuple[float, float], float]:
    """(onset bounds, fit window, step) from the alarm and the suspension steps."""
    step = _step_time(result, trace)
    ta = float(result.detected_at)
    t = recording.time
    t_end = float(t[-1])
    nominal_end = float(recording.nominal_window[1])
    if t_end < ta + MIN_POST_ALARM - 1e-9:
        raise ValueError(f"recording: ends {t_end - ta:.2f} s after the first alarm at "
                         f"{ta:.2f} s; identification needs at least {MIN_POST_ALARM:.2f} s "
                         f"after it (identify=False, or --no-identify on the command line, "
                         f"skips it)")
    end = min(ta + window, t_end)
    # a suspended signal's transient is over (or feedback took over): stop there; not
    # at a *settled* signal (robust assumptions): it stepped to its new level within a
    # step, and that level is the best evidence of the fault's size
    times = dict(zip(result.history["step"], result.history["time"], strict=True))
    deviated = {m for f in result.features.values() for m, x in f.items()
                if x.magnitude.is_deviation}
    settled = _settled_signals(trace)
    starts = [float(times[s]) - step for m, s in result.suspended.items()
              if m in deviated and s in times and m not in settled]
    if starts:
        end = min(end, max(min(starts), ta + MIN_POST_ALARM))
    onset = (max(ta - step, nominal_end), ta + step)
    onset = (onset[0], min(onset[1], end - MIN_POST_ALARM / 2))
    if onset[1] < onset[0]:
        onset = (onset[0], onset[0])
    return onset, (onset[0], end), step


def _data(recording: Recording, cal: Calibration, onset: tuple[float, float],
          win: tuple[float, float]) -> _Data:
    t = recording.time
    m = (t >= win[0] - 1e-9) & (t <= win[1] + 1e-9)
    y = np.array([recording.frame[s].to_numpy(dtype=float)[m] for s in SIGNALS])
    sig = np.array([cal.sigma[s] for s in SIGNALS])
    keep = np.array([~gid.outlier_mask(y[i], sig[i]) for i in range(len(SIGNALS))])
    k = max(1, int(round(BLOCK / recording.sample_time)))
    starts = np.arange(0, y.shape[1], k)
    count = np.add.reduceat(keep.astype(float), starts, axis=1)
    ybar = np.add.reduceat(np.where(keep, y, 0.0), starts, axis=1) / np.maximum(count, 1)
    weight = np.sqrt(count) / sig[:, None]
    return _Data(t[m], y, keep, np.array([cal.nominal[s] for s in SIGNALS]), sig, onset, win,
                 recording.sample_time / _SUB, starts, count, ybar, weight)


# --------------------------------------------------------------------------- identify


def _model_error(cf: CandidateFit, cal: Calibration, data: _Data,
                 ensemble: list[tuple[PlantParams, np.ndarray, float]]) -> gid.ModelError:
    theta, ramp, onset, phi = (cf.fit.x[0], cf.ramp, cf.onset, cf.gauge)
    pad = cf.fit.residuals.size - data.ybar.size      # prior residuals do not move
    deltas = []
    for p, st, x in ensemble:
        prob = _Problem(cal, cf.model, data, params=p, state=st, opening=x)
        try:
            pred = prob.predict(theta, ramp, onset, phi)
        except (ValueError, RuntimeError):
            continue
        d = ((data.block_means(cf.prediction) - data.block_means(pred)) * data.weight).ravel()
        deltas.append(np.concatenate([d, np.zeros(pad)]))
    n = data.blocks
    blocks = [slice(i * n, (i + 1) * n) for i in range(len(SIGNALS))]
    return gid.model_error_covariance(cf.fit, deltas, blocks)


def _size_interval(fm: FaultModel, lo_t: float, hi_t: float) -> tuple[float, float]:
    a, b = fm.from_internal(lo_t), fm.from_internal(hi_t)
    return (min(a, b), max(a, b))


def _entry(cf: CandidateFit, cal: Calibration, data: _Data, me: gid.ModelError,
           level: float) -> dict[str, Any]:
    fm = cf.model
    fit = cf.fit
    n = data.blocks
    blocks = {s: slice(i * n, (i + 1) * n) for i, s in enumerate(SIGNALS)}
    used = data.count > 0
    rms = {}
    for i, s in enumerate(SIGNALS):
        r = fit.residuals[blocks[s]][used[i]]
        rms[s] = float(math.sqrt(float(np.mean(r ** 2)))) if r.size else 0.0
    frac = [max(float(used[i].mean()), 1e-9) for i in range(len(SIGNALS))]
    model_sigma = {s: float(me.rms[i] / math.sqrt(frac[i])) if me.draws else 0.0
                   for i, s in enumerate(SIGNALS)}
    grad = np.zeros(len(fit.x))      # the size coordinate: theta + shift(gauge)
    grad[0] = 1.0
    if "gauge" in fit.names:
        grad[fit.names.index("gauge")] = cf.dshift
    lo_t, hi_t = gid.delta_interval(fit, grad, cf.theta, level, me.covariance,
                                    extra_dof=me.draws or None)
    ends_t = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
    lo_t, hi_t = max(lo_t, ends_t[0]), min(hi_t, ends_t[1])
    size_iv = _size_interval(fm, lo_t, hi_t)
    est, unit = fm.parameter_value(cf.size, cal.params)
    iv_par = [fm.parameter_value(v, cal.params)[0] for v in size_iv]
    k = len(fit.x)
    chi2 = float(np.sum(fit.residuals[:data.ybar.size] ** 2))   # the data, not the prior
    reason = gid.rejection_reason(rms, model_sigma)
    # the fit stayed at the no-fault end of the allowed range
    ends = sorted((fm.to_internal(fm.lower), fm.to_internal(fm.upper)))
    nom_end = fm.to_internal(fm.lower if abs(fm.lower - fm.nominal) <= abs(fm.upper - fm.nominal)
                             else fm.upper)
    at_nominal = abs(float(cf.theta) - nom_end) <= 2e-3 * (ends[1] - ends[0])
    if reason is None and at_nominal:
        reason = (f"best fit is no fault at all ({fm.size_unit} = {fm.nominal:g}, the "
                  f"nominal value)")
    rejected = reason is not None
    if not rejected:
        worst = max(rms, key=lambda s: rms[s] / math.sqrt(1 + model_sigma[s] ** 2))
        q = rms[worst] / math.sqrt(1 + model_sigma[worst] ** 2)
        reason = (f"consistent: worst sensor {worst} at {q:.1f} times what noise and model "
                  f"error explain (limit {gid.REJECT_RMS:g})")
    out: dict[str, Any] = {
        "fault": fm.fault, "parameter": fm.parameter, "field": fm.field,
        "estimate": float(est), "unit": unit, "interval": sorted(float(v) for v in iv_par),
        "size_estimate": float(cf.size), "size_interval": [float(size_iv[0]),
                                                           float(size_iv[1])],
        "size_unit": fm.size_unit, "nominal_size": float(fm.nominal),
        "onset": float(cf.onset), "ramp": float(cf.ramp),
        "p_atm_kPa": float(cf.p_atm) / 1e3 if cf.model.kind == "leak" else None,
        "rms_sigma": rms, "model_sigma": model_sigma,
        "chi2": chi2, "samples": int(data.keep.sum()), "parameters": k,
        "score": gid.aic(chi2, k), "rejected": rejected, "reason": reason,
        "window": [float(data.window[0]), float(data.window[1])],
    }
    if fm.kind == "leak":
        out["diameter_mm"] = float(cf.size)
    return out


def _unfitted(fault: str, reason: str) -> dict[str, Any]:
    return {"fault": fault, "parameter": Fault.parse(fault).param, "field": None,
            "estimate": None, "unit": None, "interval": [None, None], "size_estimate": None,
            "size_interval": [None, None], "size_unit": None, "nominal_size": None,
            "onset": None, "ramp": None,
            "rms_sigma": {}, "model_sigma": {}, "chi2": None, "samples": 0, "parameters": 0,
            "score": None, "rejected": True, "reason": f"not identified: {reason}",
            "window": None}


def identify(recording: Recording, result: Any, *, trace: Any = None,
             params: PlantParams | None = None, window: float = WINDOW,
             level: float = 0.95, model_uncertainty: float = MODEL_UNCERTAINTY,
             draws: int = DRAWS, seed: int = 0,
             sigma: dict[str, float] | None = None) -> list[dict[str, Any]]:
    """Fit every final candidate of a diagnosis; ranked best first.

    Parameters
    ----------
    recording : Recording
        The diagnosed recording (T1 T2 P1 P2, a nominal window before the fault).
    result : DiagnosisResult
        Its diagnosis (``detected_at``, ``candidates``, ``history``,
        ``suspended``).
    trace : SymbolTrace, optional
        The symbol trace (for the step length; else taken from the history).
    params : PlantParams, optional
        The model's parameters before calibration (default nominal).
    window : float
        Longest post-alarm stretch fitted [s]; the fit ends earlier at the
        first diagnosis step in which refinement suspended a deviating signal
        (its transient is over, or feedback or a new event took over), but
        never less than 1 s after the alarm.
    level : float
        Confidence level of the intervals.
    model_uncertainty : float
        Relative tolerance of the model's coefficients (0 = exact model: noise
        only).
    draws : int
        Perturbed models for the model-error part (0 = noise only).
    seed : int
        Seed of the perturbed models.
    sigma : dict, optional
        Noise sigma per signal instead of the nominal window's (noise-free data).

    Returns
    -------
    list of dict
        One entry per final candidate, accepted ones by ascending ``score``,
        then the rejected ones (docs/identification.md section 6 lists the
        keys); ``[]`` when nothing was detected or no candidate remains.

    Raises
    ------
    ValueError
        A recording that ends less than 1 s after the alarm, lacks a sensor,
        or whose levels the model cannot be calibrated to.

    Examples
    --------
    The module's example fits the large leak; with nothing detected the list is empty:

    >>> import transcend_lab as tl
    >>> from transcend_lab.pipeline import diagnose_recording
    >>> run = diagnose_recording(tl.testbed.simulate('nominal', duration=20.0), identify=False)
    >>> identify(run.recording, run.result)
    []
    """
    if result.detected_at is None or not result.candidates:
        return []
    if not isinstance(recording, Recording):
        raise TypeError(f"recording: expected a Recording, got {type(recording).__name__}")
    for name, v, lo in (("window", window, MIN_POST_ALARM), ("level", level, 0.0)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > lo:
            raise ValueError(f"{name}: expected a number > {lo}, got {v!r}")
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 0:
        raise ValueError(f"draws: expected an int >= 0, got {draws!r}")
    onset, win, _ = _window(recording, result, trace, float(window))
    cal = calibrate(recording, params, sigma)
    data = _data(recording, cal, onset, win)
    ensemble = _ensemble(cal, draws, model_uncertainty, seed)
    entries: list[dict[str, Any]] = []
    models: list[FaultModel] = []
    for c in sorted(str(c) for c in result.candidates):
        try:
            models.append(fault_model(c, cal.opening))
        except ValueError as exc:
            entries.append(_unfitted(c, str(exc).split(": ", 1)[-1]))
    starts = [start_cost(cal, fm, data) for fm in models]
    if models:
        best = min(starts)
        n = data.ybar.size
        for fm, c0 in zip(models, starts, strict=True):
            if c0 > RELATIVE_REJECT * max(best, n):
                # hopeless next to the best candidate: no fit, no model error
                cf = candidate_fit(cal, fm, data, sims=0)
                e = _entry(cf, cal, data, gid.ModelError(np.zeros((len(cf.fit.x),) * 2),
                                                         np.zeros(len(SIGNALS)), 0), level)
                worst = max(e["rms_sigma"], key=e["rms_sigma"].get)
                e.update(rejected=True, reason=(
                    f"not fitted: its best start already leaves "
                    f"{e['rms_sigma'][worst]:.1f} sigma RMS on {worst}, "
                    f"{c0 / max(best, 1e-300):.3g} times the squared residuals of the best "
                    f"candidate's start (limit {RELATIVE_REJECT:g})"))
                entries.append(e)
                continue
            cf = candidate_fit(cal, fm, data, sims=FIT_SIMS)
            me = _model_error(cf, cal, data, ensemble)
            entries.append(_entry(cf, cal, data, me, level))
    ranked = gid.rank(entries)
    best = next((e["score"] for e in ranked if e["score"] is not None), None)
    for e in ranked:
        e["delta_score"] = None if e["score"] is None or best is None else e["score"] - best
    return ranked


# --------------------------------------------------------------------------- views


def _rebuild(recording: Recording, entry: dict[str, Any], params: PlantParams | None,
             sigma: dict[str, float] | None, result: Any = None, trace: Any = None
             ) -> tuple[Calibration, FaultModel, _Data]:
    cal = calibrate(recording, params, sigma)
    fm = fault_model(entry["fault"], cal.opening)
    win = tuple(entry["window"])
    if result is not None:
        onset, _, _ = _window(recording, result, trace, win[1] - float(result.detected_at))
    else:
        onset = (win[0], max(win[0], float(entry["onset"])) + 1.0)
    return cal, fm, _data(recording, cal, onset, (float(win[0]), float(win[1])))


def fitted_prediction(recording: Recording, entry: dict[str, Any], *,
                      params: PlantParams | None = None,
                      sigma: dict[str, float] | None = None) -> pd.DataFrame:
    """The best fit of one identification entry, sample by sample over its window.

    Parameters
    ----------
    recording : Recording
        The recording the entry was fitted to.
    entry : dict
        One element of :func:`identify`'s list (a fitted one: ``score`` not None).
    params, sigma
        As given to :func:`identify`.

    Returns
    -------
    DataFrame
        ``time`` [s], then per signal the measured value, the prediction and
        the residual in noise sigmas (columns ``T1``, ``T1_fit``,
        ``T1_residual``, ...).

    Examples
    --------
    >>> import transcend_lab as tl
    >>> from transcend_lab.pipeline import diagnose_recording
    >>> run = diagnose_recording(tl.testbed.simulate('large_leak', duration=14.0))
    >>> df = fitted_prediction(run.recording, run.result.identification[0])
    >>> bool(abs(df['P2_residual']).mean() < 2.0)
    True
    """
    if entry.get("score") is None:
        raise ValueError(f"entry: {entry.get('fault')} was not fitted ({entry.get('reason')})")
    cal, fm, data = _rebuild(recording, entry, params, sigma)
    prob = _Problem(cal, fm, data)
    phi = _gauge_phi(entry, cal)
    pred = prob.predict(fm.to_internal(entry["size_estimate"]) - prob.shift(phi),
                        float(entry["ramp"]), float(entry["onset"]), phi)
    out = {"time": data.t}
    for i, s in enumerate(SIGNALS):
        out[s] = data.y[i]
        out[f"{s}_fit"] = pred[i]
        out[f"{s}_residual"] = np.where(data.keep[i], (data.y[i] - pred[i]) / data.sigma[i],
                                        np.nan)
    return pd.DataFrame(out)


def _gauge_phi(entry: dict[str, Any], cal: Any) -> float:
    """Log ratio of the entry's fitted atmospheric pressure to the calibration's (0 if none)."""
    if entry.get("p_atm_kPa") is None:
        return 0.0
    return math.log(entry["p_atm_kPa"] * 1e3 / cal.params.p_atm)


def cost_profile(recording: Recording, result: Any, entry: dict[str, Any],
                 sizes: Any, *, trace: Any = None, params: PlantParams | None = None,
                 sigma: dict[str, float] | None = None, sims: int = 12) -> np.ndarray:
    """The profile of the cost over the fault's size: chi2 with the other parameters refitted.

    For each size (in the entry's ``size_unit``) the ramp, gauge and onset are
    fitted again (``sims`` simulations each), starting from the entry's best
    fit; the minimum over the profile is the entry's ``chi2`` and the
    profile-likelihood 95 % interval is where it stays within
    ``chi2_1(0.95) = 3.84`` of it
    (:func:`~transcend_lab.diagnosis.identification.profile_interval`).

    Returns
    -------
    ndarray
        chi2 (data residuals only) at each size.
    """
    cal, fm, data = _rebuild(recording, entry, params, sigma, result, trace)
    prob = _Problem(cal, fm, data)
    phi = _gauge_phi(entry, cal)
    x0 = prob.vector(fm.to_internal(entry["size_estimate"]) - prob.shift(phi),
                     float(entry["ramp"]), float(entry["onset"]), phi)
    par = prob.parameters(float(x0[0]), float(entry["ramp"]), float(entry["onset"]), phi)
    others = [p for p in par[1:]]
    out = []
    n = data.ybar.size
    for v in np.asarray(sizes, float):
        th = fm.to_internal(float(v)) - prob.shift(phi)
        sub = [gid.Parameter(p.name, p.lower, p.upper, float(x0[j + 1]), p.scale)
               for j, p in enumerate(others)]

        def g(y: np.ndarray, th: float = th) -> np.ndarray:
            return prob.residuals(np.concatenate([[th], y]))

        prob.budget = len(prob.cache) + sims
        fit = gid.fit_least_squares(g, sub, max_nfev=40, ftol=FTOL)
        prob.budget = None
        out.append(float(np.sum(fit.residuals[:n] ** 2)))
    return np.asarray(out, float)
