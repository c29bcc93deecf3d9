"""The testbed's four sensors: lags, noise, quantisation and spikes.

Sensor models of the docs/cooling_model.md section 7 and the
paper (Sec. III-B):

* thermocouples T1, T2 (Omega TJ36): first-order lag ``tau_tc dTm/dt = T - Tm``
  with ``tau_tc = 3 s`` ("a few seconds"), white noise ``sigma_T = 0.1 K``, rare
  spikes (p = 0.001 per sample, 2-10 K);
* pressure transducers P1, P2 (Omega PX176, 0-345 kPa absolute, 50 Hz): lag
  ``tau_p = 1/(2 pi 50 Hz) = 3.2 ms``, white noise ``sigma_P = 0.3 kPa``,
  12-bit quantisation of 0-345 kPa (84 Pa per count), spikes (p = 0.003,
  5-30 kPa), which are what the length-5 median filter of the paper removes.

The lags are discretised exactly for an input that is linear between samples
(first-order hold), so a noise-free reading equals the continuous sensor
output at the sample instants.  Every random draw comes from
``numpy.random.default_rng(seed)``; each sensor draws from its own spawned
stream, so switching one sensor off leaves the others' noise unchanged.

Examples
--------
>>> import numpy as np
>>> y = first_order_lag(np.r_[np.zeros(5), np.ones(500)], dt=0.02, tau=3.0)
>>> float(y[4]), round(float(y[5 + 150]), 2)  # one time constant after the step
(0.0, 0.63)
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..constants import SENSORS, SensorSpec

__all__ = ["SensorSpec", "SENSORS", "first_order_lag", "quantise", "measure", "with_overrides"]


def first_order_lag(u: np.ndarray, dt: float, tau: float) -> np.ndarray:
    """Exact first-order-hold response of ``tau dy/dt = u - y``, starting at rest (y0 = u0).

    Parameters
    ----------
    u : 1-D array
        Input samples, ``dt`` apart.
    dt, tau : float
        Sample time and time constant [s]; ``tau = 0`` returns ``u``.

    Returns
    -------
    array of the same length
    """
    u = np.asarray(u, dtype=float)
    if tau < 0 or dt <= 0:
        raise ValueError(f"tau, dt: expected tau >= 0 and dt > 0, got {tau}, {dt}")
    if tau == 0 or len(u) == 0:
        return u.copy()
    a = math.exp(-dt / tau)
    b1 = 1.0 - tau / dt * (1.0 - a)
    b0 = (1.0 - a) - b1
    # y[n] = a y[n-1] + b1 u[n] + b0 u[n-1]; steady initial state y[-1] = u[0]
    # imported here: scipy.signal costs about half a second of start-up, which the
    # diagnosis of a recording (the CLI) does not need
    from scipy.signal import lfilter

    zi = np.array([a * u[0] + b0 * u[0]])
    y = lfilter([b1, b0], [1.0, -a], u, zi=zi)[0]
    return y


def quantise(x: np.ndarray, full_scale: tuple[float, float], bits: int = 12) -> np.ndarray:
    """Round to the nearest of ``2**bits`` levels spanning ``full_scale``, clipped.

    >>> float(quantise(np.array([100.0]), (0.0, 345.0))[0])  # 84.2 Pa per count
    99.979248046875
    """
    lo, hi = full_scale
    lsb = (hi - lo) / 2 ** bits
    return np.clip(lo + np.round((np.asarray(x, float) - lo) / lsb) * lsb, lo, hi)


def measure(truth: dict[str, np.ndarray], dt: float, seed: int = 0, noise_scale: float = 1.0,
            sensors: tuple[str, ...] | None = None,
            specs: tuple[SensorSpec, ...] = SENSORS) -> dict[str, np.ndarray]:
    """Sensor readings from noise-free physical signals.

    Parameters
    ----------
    truth : dict name -> array
        Physical values at the sample instants (T in degC, P in kPa abs).
    dt : float
        Sample time [s].
    seed : int
        Seed of ``numpy.random.default_rng``.
    noise_scale : float
        Multiplies the noise sigma and the spike probability; 0 gives the
        noise-free, unquantised, lagged sensor output.
    sensors : tuple of str, optional
        Channels to return (default all of ``specs``).

    Returns
    -------
    dict name -> array
    """
    if noise_scale < 0:
        raise ValueError(f"noise_scale: expected >= 0, got {noise_scale}")
    names = [s.name for s in specs]
    sensors = tuple(names) if sensors is None else tuple(sensors)
    for s in sensors:
        if s not in names:
            raise ValueError(f"sensors: unknown sensor {s!r}; expected some of {names}")
    streams = np.random.default_rng(seed).spawn(len(specs))
    out: dict[str, np.ndarray] = {}
    for spec, rng in zip(specs, streams, strict=True):
        if spec.name not in sensors:
            continue
        y = first_order_lag(truth[spec.name], dt, spec.tau)
        if noise_scale > 0:
            n = len(y)
            y = y + noise_scale * spec.sigma * rng.standard_normal(n)
            hit = rng.random(n) < min(1.0, noise_scale * spec.spike_prob)
            mag = rng.uniform(*spec.spike_range, size=n) * rng.choice([-1.0, 1.0], size=n)
            y = np.where(hit, y + mag, y)
            if spec.full_scale is not None:
                y = quantise(y, spec.full_scale, spec.bits)
        out[spec.name] = y
    return out


def with_overrides(specs: tuple[SensorSpec, ...] = SENSORS,
                   **changes: float) -> tuple[SensorSpec, ...]:
    """Copy of ``specs`` with fields changed on every channel of matching unit.

    Keys are ``tau_T``, ``tau_P``, ``sigma_T``, ``sigma_P``.
    """
    out = []
    for s in specs:
        kw = {}
        suffix = "T" if s.unit == "degC" else "P"
        for key, val in changes.items():
            fld, _, unit = key.partition("_")
            if unit not in ("T", "P") or fld not in ("tau", "sigma"):
                raise ValueError(f"{key}: expected one of tau_T, tau_P, sigma_T, sigma_P")
            if unit == suffix:
                kw[fld] = float(val)
        out.append(replace(s, **kw))
    return tuple(out)
