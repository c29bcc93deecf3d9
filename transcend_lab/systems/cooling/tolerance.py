"""How far a real cooling system may differ from its model: one rule per plant field.

A model built from handbook values and estimates (docs/cooling_model.md) is
right only to within a tolerance.  :data:`TOLERANCE_RULES` says, for every
field of :class:`~transcend_lab.systems.cooling.constants.PlantParams`, how a
plant within a tolerance ``m`` may differ, and :func:`toleranced` applies the
rules to given variates.  Two users share them, so that what the diagnosis
assumes about model error is what the evaluation measures it against:

* the evaluation's mismatched plants (``lab.evaluation.grid.plant_draw``,
  docs/evaluation.md section 2), around the nominal plant;
* the identification's model-error draws (``identification.perturbed_params``,
  docs/identification.md section 5), around the calibrated model.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields

from .constants import PlantParams

__all__ = ["TOLERANCE_RULES", "ROOM_SPREAD_K", "VARIATE_FIELDS", "toleranced"]

#: Spread [K] of the room temperatures (ambient, cold fill) at ``m = 1``: at ``m = 0.2``
#: they move by up to 5 K, an indoor laboratory between 20 and 30 degC.
ROOM_SPREAD_K: float = 25.0

#: How a plant within tolerance ``m`` differs in each field: ``'factor'`` (multiplied by
#: ``1 + m v``), ``'room'`` (shifted by ``m v ROOM_SPREAD_K``), ``'thermostat'``
#: (``T_open`` shifted by ``m v`` spans; ``T_full`` follows with the span multiplied by its
#: own factor), ``'fixed'`` (never changed, with the reason); ``v`` uniform in [-1, 1].
#: Temperatures in degC are never multiplied: 0 degC is no physical origin.
TOLERANCE_RULES: dict[str, str] = {
    **{f.name: "factor" for f in fields(PlantParams)},
    "T_amb": "room", "T_fill": "room", "T_open": "thermostat", "T_full": "thermostat",
    "s_fan": "fixed: fault input (fan speed ratio, 1 = nominal by definition)",
    "s_pump": "fixed: fault input (pump speed ratio, 1 = nominal by definition)",
    "x_stuck": "fixed: fault input (NaN = the thermostat regulates)",
    "a_leak": "fixed: fault input (leak valve closed)",
    "a_leak_rad": "fixed: fault input (no radiator hole)",
    "a_leak_up": "fixed: fault input (no upper-hose hole)",
    "c_air": "fixed: fault input (the air charge as filled, 1 by definition)",
    "p_atm": "fixed: the standard atmosphere (weather moves it by about 3 %, not 20 %)",
    "z_P1": "fixed: sensor-tap height, known installation geometry",
    "z_P2": "fixed: sensor-tap height, known installation geometry",
}


#: The fields that take one variate each, in this order, when a plant is drawn
#: (``plant_draw``, ``perturbed_params``): every field but the fault inputs added
#: after the first draws were published (the upper-hose hole ``a_leak_up`` and the
#: air charge ``c_air``, both fixed), so every earlier draw stays the same plant.
VARIATE_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(PlantParams)
                                        if f.name not in ("a_leak_up", "c_air"))


def toleranced(params: PlantParams, variates: Mapping[str, float], m: float
               ) -> dict[str, float]:
    """The fields of a plant within tolerance ``m`` of ``params``, by :data:`TOLERANCE_RULES`.

    Parameters
    ----------
    params : PlantParams
        The plant the tolerance is around (the nominal plant, or a calibrated model).
    variates : mapping
        One number in [-1, 1] per field (``v`` of the rules); fields without one
        are left as they are.
    m : float
        The tolerance: factors lie in ``[1 - m, 1 + m]``, room temperatures within
        ``m ROOM_SPREAD_K`` kelvin, the thermostat's opening temperature within
        ``m`` spans.

    Returns
    -------
    dict
        ``{field: value}`` for every field the rules change (not the fixed ones, nor
        non-finite values), ready for ``dataclasses.replace`` or
        ``testbed.simulate(**overrides)``.

    Examples
    --------
    >>> p = PlantParams()
    >>> out = toleranced(p, {'k_rad': 1.0, 'T_amb': -1.0, 'p_atm': 1.0}, 0.2)
    >>> round(out['k_rad'] / p.k_rad, 3), round(out['T_amb'] - p.T_amb, 3), 'p_atm' in out
    (1.2, -5.0, False)
    """
    out: dict[str, float] = {}
    for name, v in variates.items():
        rule = TOLERANCE_RULES.get(name)
        x = float(getattr(params, name))
        if rule is None or not math.isfinite(x):
            continue
        if rule == "factor":
            out[name] = x * (1.0 + m * float(v))
        elif rule == "room":
            out[name] = x + m * float(v) * ROOM_SPREAD_K
    if "T_open" in variates:
        span = params.T_full - params.T_open
        t_open = params.T_open + m * float(variates["T_open"]) * span
        out["T_open"] = t_open
        out["T_full"] = t_open + span * (1.0 + m * float(variates.get("T_full", 0.0)))
    return out
