"""Model error: plants within the model's tolerance, and what they do to a fit.

:func:`perturbed_params` draws a plant within the tolerance; the draws,
recalibrated to the nominal levels, move a candidate's residuals at its
estimate, and that spread widens its interval (docs/identification.md
section 5).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ....diagnosis import identification as gid
from ..constants import PlantParams
from ..tolerance import VARIATE_FIELDS, toleranced
from .calibration import Calibration, _cap_closed, _level_vector, _relieving, _solve_levels
from .fit import CandidateFit, _Problem
from .settings import MODEL_UNCERTAINTY, SIGNALS
from .window import _Data

__all__ = ["perturbed_params"]


def perturbed_params(params: PlantParams, rng: np.random.Generator,
                     uncertainty: float = MODEL_UNCERTAINTY) -> PlantParams:
    """One draw of a plant within the model's tolerance.

    The cooling system's tolerance rules
    (:data:`~transcend_lab.systems.cooling.tolerance.TOLERANCE_RULES`, the same
    that draw the evaluation's mismatched plants) at ``m = uncertainty``: every
    physical coefficient of ``params`` multiplied by a factor uniform in
    ``[1 - m, 1 + m]``, the room temperatures (``T_amb``, ``T_fill``) moved by up
    to ``m ROOM_SPREAD_K`` (+-5 K at 0.2), the thermostat's opening temperature by
    up to ``m`` of its span, and the fault inputs, the atmosphere and the sensor
    heights kept.  One variate per field of
    :data:`~transcend_lab.systems.cooling.tolerance.VARIATE_FIELDS`, in that order.

    Examples
    --------
    >>> import numpy as np
    >>> p = perturbed_params(PlantParams(), np.random.default_rng(0))
    >>> 0.8 <= p.k_rad / PlantParams().k_rad <= 1.2, p.a_leak, abs(p.T_amb - 25.0) <= 5.0
    (True, 0.0, True)
    """
    if not 0.0 <= uncertainty < 1.0:
        raise ValueError(f"uncertainty: expected a fraction in [0, 1), got {uncertainty}")
    v = dict(zip(VARIATE_FIELDS, rng.uniform(-1.0, 1.0, len(VARIATE_FIELDS)), strict=True))
    return replace(params, **toleranced(params, v, uncertainty))


def _ensemble(cal: Calibration, draws: int, uncertainty: float, seed: int
              ) -> list[tuple[PlantParams, np.ndarray, float]]:
    """Plausible models: perturbed within the tolerance, recalibrated to the levels.

    Each draw perturbs the calibrated model's coefficients
    (:func:`perturbed_params`, ``uncertainty``) and the nominal levels by their
    tolerances (``Calibration.tolerance``: standard errors, and for T2 - T1 the
    thermocouples' offsets too), then solves the calibration
    knobs again; draws whose levels the model cannot reach are left out.  A
    calibration at its cap (``cal.at_cap``) gives draws at their own caps.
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
            if cal.at_cap:
                p = _relieving(p, y)
        except (ValueError, np.linalg.LinAlgError):
            continue
        out.append((p, y, float(o["x"])))
    return out


def _model_error(cf: CandidateFit, cal: Calibration, data: _Data,
                 ensemble: list[tuple[PlantParams, np.ndarray, float]]) -> gid.ModelError:
    theta, ramp, onset, phi = (cf.fit.x[0], cf.ramp, cf.onset, cf.gauge)
    pad = cf.fit.residuals.size - data.ybar.size      # prior residuals do not move
    deltas = []
    for p, st, x in ensemble:
        prob = _Problem(cal, cf.model, data, params=p, state=st, opening=x,
                        closing=cf.close is not None)
        try:
            pred = prob.predict(theta, ramp, onset, phi, cf.close)
        except (ValueError, RuntimeError):
            continue
        d = ((data.block_means(cf.prediction) - data.block_means(pred)) * data.weight).ravel()
        deltas.append(np.concatenate([d, np.zeros(pad)]))
    n = data.blocks
    blocks = [slice(i * n, (i + 1) * n) for i in range(len(SIGNALS))]
    return gid.model_error_covariance(cf.fit, deltas, blocks)
