"""Fault models: how each candidate fault is simulated and how its size is reported.

A candidate ``PARAM+`` / ``PARAM-`` maps, through
:data:`~transcend_lab.systems.cooling.constants.FAULT_PARAMETERS`, to the
plant field the testbed changes and how (a leak as an orifice, a factor, a
level), with the sizes its direction allows (docs/identification.md
section 1); a leak's size is reported as the equivalent sharp-orifice
diameter (section 5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ....core.symbols import Fault
from ..constants import CD_ORIFICE, FAULT_PARAMETERS, PlantParams, leak_area
from ..testbed.plant import steady_state
from .settings import _M2_PER_MM2, MODEL_UNCERTAINTY

__all__ = ["leak_resistance", "orifice_diameter_mm", "FaultModel", "fault_model",
           "FACTOR_RANGE", "MAX_DIAMETER_MM", "MIN_DIAMETER_MM", "MAX_SPEED_RATIO",
           "MIN_SPEED_RATIO", "MIN_STUCK_OPENING"]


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
        momentum-conserving steps, everything else (leaks included: a valve's
        travel, a crack growing) over a fitted time that may be 0.
    floor : float or None
        The physical end of the range when the fit stops short of it: a
        thermostat stuck below its range's end (0: sealed), which these sensors
        cannot tell from the end, so an interval that reaches ``lower`` reaches
        ``floor``.  None: ``lower`` is the physical end (a pump's speed is
        fitted down to 0, stopped).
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
    floor: float | None = None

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
#: Grad-: down to stopped (a stopped fan still leaves natural draught; a stopped pump
#: leaves the coolant at rest, and T1 tells it from a pump at 5 % speed by tens of sigmas).
MAX_SPEED_RATIO: dict[str, float] = {"s_pump": 2.0, "s_fan": 3.0}
MIN_SPEED_RATIO: dict[str, float] = {"s_pump": 0.0, "s_fan": 0.0}
#: The physical lower ends of the speed ratios: stopped.
SPEED_FLOOR: float = 0.0
#: Lower end of a stuck-closed thermostat's opening (``Rthermo+``), as a fraction of the
#: model's bleed-hole opening ``x_min``: the smallest model opening that passes the flow
#: through the bleed hole of a plant within the model's tolerance ``m``.  That flow is
#: about ``x sqrt(H0 / k_th_open)``, so it is ``(1 - m)`` for the hole times
#: ``sqrt((1 - m) / (1 + m))`` for each of the pump head and the valve coefficient:
#: ``(1 - m)^2 / (1 + m)`` (docs/identification.md section 1).
MIN_STUCK_OPENING: float = (1.0 - MODEL_UNCERTAINTY) ** 2 / (1.0 + MODEL_UNCERTAINTY)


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
        For a parameter without a plant field (none of the cooling system's: the
        testbed simulates all thirteen), an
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
        # a hole opens over a valve's travel or a crack's growth (0 s: at once): the
        # pressure falls within a block, so a step model misfits the first 0.2 s by
        # several sigmas, by how much depending on where the blocks start
        return FaultModel(name, f.param, fld, kind, "leak diameter [mm]", 0.0,
                          MIN_DIAMETER_MM, MAX_DIAMETER_MM, True)
    if kind == "factor":
        lo, hi = (1.0, FACTOR_RANGE[1]) if up else (FACTOR_RANGE[0], 1.0)
        return FaultModel(name, f.param, fld, kind, f"factor on {fld}", 1.0, lo, hi,
                          not fld.startswith("I_"))
    if fld == "x_stuck":
        p = PlantParams()
        x0 = steady_state(p).outputs["x"] if opening is None else float(opening)
        # a stuck-closed valve (Rthermo+) is more closed than at the operating point, down
        # to the model's equivalent of the bleed hole of any plant within the tolerance;
        # an interval that reaches that end reaches a sealed valve (floor 0)
        lo, hi = (p.x_min * MIN_STUCK_OPENING, x0) if up else (x0, 1.0)
        if (x0 - p.x_min if up else hi - lo) < 1e-3:
            state = "closed to its bleed hole" if up else "fully open"
            raise ValueError(f"{name}: the thermostat is already {state} at the operating "
                             f"point (x = {x0:.3f}), so it cannot move further that way")
        return FaultModel(name, f.param, fld, kind, _LEVEL_UNITS[fld], x0, lo, hi, True,
                          0.0 if up else None)
    # speed ratios: Hpump- / Grad- slow down (Grad is the heat-transfer parameter)
    lo, hi = (1.0, MAX_SPEED_RATIO[fld]) if up else (MIN_SPEED_RATIO[fld], 1.0)
    floor = None if up or lo <= SPEED_FLOOR else SPEED_FLOOR
    return FaultModel(name, f.param, fld, kind, _LEVEL_UNITS[fld], 1.0, lo, hi, True, floor)
