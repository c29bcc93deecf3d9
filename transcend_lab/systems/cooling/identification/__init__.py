"""Fault identification for the cooling system: each candidate's size, fitted to T1 T2 P1 P2.

After refinement (:class:`~transcend_lab.diagnosis.engine.Transcend`) every
final candidate is a fault parameter and a direction.  :func:`identify` fits
each one quantitatively (docs/identification.md):

1. **Calibration** (:func:`calibrate`).  The recording's plant is not the
   model's.  From the nominal window it takes what that window can tell: the
   four steady readings and their noise sigmas.  Four model fields
   (:data:`~.settings.CALIBRATED`) are solved so that the model's steady state
   matches three levels: the air-pocket volume ``V_air_cold`` the mean of P1
   and P2, the thermostat's ``T_open`` T2, and the radiator's ``G_rad0`` with
   the thermostat's ``k_th_open`` the difference T2 - T1 (a flow meter, as
   far as two thermocouples' offsets let it be:
   :data:`~transcend_lab.systems.cooling.constants.THERMOCOUPLE_OFFSET`), each
   within its prior spread; predictions are the measured nominal values plus
   the model's *deviation* from its own steady state, so the remaining level
   offsets (P2 - P1, T1 - T2) drop out.
2. **Simulation** of the candidate: the testbed plant
   (:func:`~transcend_lab.systems.cooling.testbed.plant.simulate_plant`) from the
   calibrated steady state, the fault applied as the testbed applies it
   (:data:`~transcend_lab.systems.cooling.constants.FAULT_PARAMETERS`: a leak
   as an orifice ``C_d A``, a resistance or inertance as a factor, the
   thermostat as a stuck opening, pump and fan as speed ratios), moving
   linearly over a fitted ramp from a fitted onset, then the sensor lags
   (:func:`~transcend_lab.systems.cooling.testbed.sensors.first_order_lag`).
3. **Least squares** (:func:`transcend_lab.diagnosis.identification.fit_least_squares`)
   of the size, the ramp and the onset (from before the GLR's estimate of
   the change time to one diagnosis step after the alarm, or from the
   nominal window's end when every candidate is rejected at that bound) over the
   post-alarm window, each sensor weighted by its nominal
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
[('Rleak-', False), ('Irad_out+', True), ('Rrad+', True), ('Rhose_up-', True), ('Irad_out-', True)]
>>> round(ident[0]['diameter_mm'], 1)
8.0
"""

from __future__ import annotations

# Besides the names of __all__, the package keeps the attributes of the single module it
# replaced (the marked imports): the fit's settings, the fault models' ranges, the
# calibration's levels and cap margin, start_cost, and the plant outputs that
# tests/test_identification.py reads as ``_outputs``.
from .calibration import (  # noqa: F401
    CAP_MARGIN,
    LEVELS,
    Calibration,
    CalibrationError,
    _outputs,
    at_cap,
    calibrate,
)
from .fault_models import (  # noqa: F401
    FACTOR_RANGE,
    MAX_DIAMETER_MM,
    MAX_SPEED_RATIO,
    MIN_DIAMETER_MM,
    MIN_SPEED_RATIO,
    FaultModel,
    fault_model,
    leak_resistance,
    orifice_diameter_mm,
)
from .fit import GAUGE_PRIOR, CandidateFit, candidate_fit, start_cost  # noqa: F401
from .model_error import perturbed_params
from .ranking import identify
from .response import plant_response
from .settings import (  # noqa: F401
    BLOCK,
    CALIBRATED,
    DRAWS,
    FIT_SIMS,
    FTOL,
    MIN_POST_ALARM,
    MODEL_UNCERTAINTY,
    RELATIVE_REJECT,
    SIGNALS,
    START_GAUGES,
    START_ITER,
    START_RAMPS,
    WINDOW,
)
from .views import cost_profile, fitted_prediction

__all__ = ["CalibrationError", "Calibration", "FaultModel", "fault_model", "calibrate",
           "orifice_diameter_mm",
           "leak_resistance", "identify", "candidate_fit", "CandidateFit", "perturbed_params",
           "plant_response", "fitted_prediction", "cost_profile",
           "SIGNALS", "WINDOW", "DRAWS", "MODEL_UNCERTAINTY",
           "CALIBRATED"]
