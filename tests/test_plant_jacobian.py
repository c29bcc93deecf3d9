"""The plant's written-out Jacobian (``jac_for``) against central differences."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from transcend_lab.systems.cooling.constants import leak_area
from transcend_lab.systems.cooling.testbed.plant import (
    STATE_NAMES,
    PlantParams,
    jac_for,
    rhs_for,
)
from transcend_lab.systems.cooling.testbed.scenarios import plant_trajectory

#: Step scale per state for the differences (m^3/s, m^3/s, m^3, Pa, degC x 5).
_SCALE = np.array([1e-4, 1e-4, 1e-4, 1e3, 1.0, 1.0, 1.0, 1.0, 1.0])


def _central(f, y: np.ndarray) -> np.ndarray:
    h = 1e-6 * np.maximum(np.abs(y), _SCALE)
    cols = [(np.array(f(0.0, y + h[j] * e)) - np.array(f(0.0, y - h[j] * e))) / (2 * h[j])
            for j, e in enumerate(np.eye(9))]
    return np.array(cols).T


@pytest.mark.parametrize("scenario, field, value", [
    ("large_leak", "a_leak", leak_area(8.0)),          # the lower hose's orifice
    ("radiator_leak", "a_leak_rad", leak_area(3.0)),   # the top tank's orifice
    ("fan_failure", "s_fan", 0.0),                      # the core uncovers: wet below 1
    ("thermostat_stuck_closed", "x_stuck", 0.03),
    ("air_charge_loss", "c_air", 1.25),
])
def test_the_jacobian_is_the_right_hand_sides_derivative(scenario, field, value):
    traj = plant_trajectory(scenario)[list(STATE_NAMES)].to_numpy()
    p = replace(PlantParams(), **{field: value})
    f, jac = rhs_for(p), jac_for(p)
    for y in traj[500::250]:
        J, fd = np.array(jac(0.0, y)), _central(f, y)
        scale = np.abs(fd).max(axis=1, keepdims=True) + 1e-30
        assert np.max(np.abs(J - fd) / scale) < 1e-5


def test_the_jacobian_follows_a_ramp_and_leaves_an_upper_hose_hole_to_differences():
    p = PlantParams()
    y = plant_trajectory("radiator_clog")[list(STATE_NAMES)].to_numpy()[600]
    ramp = ("k_rad", p.k_rad, 4 * p.k_rad, 10.0, 20.0)
    J, fd = np.array(jac_for(p, ramp)(15.0, y)), _central(
        lambda t, x: rhs_for(p, ramp)(15.0, x), y)
    assert np.allclose(J, fd, rtol=1e-5, atol=1e-9 * np.abs(fd).max())
    assert jac_for(replace(p, a_leak_up=leak_area(3.0))) is None
    assert jac_for(p, ("a_leak_up", 0.0, leak_area(3.0), 0.0, 1.0)) is None
