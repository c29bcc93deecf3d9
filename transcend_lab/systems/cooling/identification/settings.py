"""Settings of the cooling system's fault identification, shared by its stages.

The measured signals, the post-alarm window, the model tolerance behind the
model-error draws, and the budgets and tolerances of the least-squares fits
(docs/identification.md sections 2-5).
"""

from __future__ import annotations

from ..constants import SENSORS, THERMOCOUPLE_OFFSET

__all__ = ["SIGNALS", "WINDOW", "MIN_POST_ALARM", "DRAWS", "MODEL_UNCERTAINTY",
           "CALIBRATED", "START_ITER",
           "START_RAMPS", "START_LEAK_RAMPS", "CLOSING_MIN_OPEN", "CLOSING_FIT_SIMS",
           "CLOSING_GRID", "CLOSING_BEFORE", "CLOSING_GAIN", "START_GAUGES", "FIT_SIMS",
           "RELATIVE_REJECT",
           "FTOL", "BLOCK", "COLOURED_NOISE", "THERMOCOUPLE_OFFSET"]


#: The measured signals, in the order of the residual blocks.
SIGNALS: tuple[str, ...] = tuple(s.name for s in SENSORS)
#: Longest post-alarm window [s] (shortened where refinement suspended a signal).
WINDOW: float = 30.0
#: Shortest post-alarm stretch [s] a recording must hold for identification.
MIN_POST_ALARM: float = 1.0
#: Perturbed models behind the model-error part of an interval.
DRAWS: int = 16
#: The model's tolerance ``m`` (:mod:`~transcend_lab.systems.cooling.tolerance`): its
#: physical coefficients uniform within +- this fraction, the room temperatures within
#: +- this times 25 K.
MODEL_UNCERTAINTY: float = 0.2
#: Fields the calibration solves from the nominal window (``T_full`` moves with
#: ``T_open``, ``G_rad_nat`` in proportion to ``G_rad0``).
CALIBRATED: tuple[str, ...] = ("V_air_cold", "T_open", "G_rad0", "k_th_open")
_RTOL = 1e-5
#: Evaluations of the one-dimensional size search that starts each fit, and the ramps
#: [s] tried before it besides 0.5 s (a valve, a jammed part, a clog building up).
START_ITER: int = 8
START_RAMPS: tuple[float, ...] = (0.1, 2.0, 8.0)
#: Opening times [s] a leak's start tries after its scan at 0 (a valve's travel, a crack
#: growing); a leak that opens over seconds is the slow start of a small leak.
START_LEAK_RAMPS: tuple[float, ...] = (0.1, 0.5)
#: Gauge factors (log of the atmospheric pressure's factor) a leak's start also tries.
START_GAUGES: tuple[float, ...] = (-0.1, 0.1)
#: A leak may close again inside the window (a valve shut after the experiment's drain,
#: the paper's large leak): the shortest opening [s]; the simulations of the open leak's
#: fit up to the bend of its residuals; the open times scanned there, from this many
#: seconds before the bend to one block after it; and the fall of chi2 the scan must
#: show before the open time is fitted.
CLOSING_MIN_OPEN: float = 0.1
CLOSING_FIT_SIMS: int = 15
CLOSING_GRID: int = 11
CLOSING_BEFORE: float = 0.4
CLOSING_GAIN: float = 10.0
#: Plant simulations the trust-region fit of a candidate may run after its start: a cost
#: bound, not a stopping rule.  A leak has four coordinates (size, ramp, gauge, onset), so
#: each Jacobian costs three simulations; unbounded, its fits on the shipped scenarios
#: (seeds 0 and 1) converged within 46 simulations for the true leak and 77 for the
#: other one, every other fault within 23.  With 30, the small leak's fit ended on its
#: way down the valley (1.74 mm for 1.5 mm, chi2 1136 where 1.5 mm leaves 861).
FIT_SIMS: int = 80
#: A candidate whose starting point leaves more than this many times the squared
#: residuals of the best candidate's start (or of the number of residuals, if larger) is
#: rejected without a fit: its residual RMS is at least sqrt(25) = 5 times the best one's.
RELATIVE_REJECT: float = 25.0
#: Relative change of the cost at which a fit stops: 0.1 % of chi2, far below the AIC
#: differences that rank candidates.
FTOL: float = 1e-3
#: Coloured noise.  The fit weighs each block mean by the per-sample sigma / sqrt(n), as if
#: a block's samples were independent; a logger's anti-alias filter or a slow sensor makes
#: neighbouring samples correlated, the block means then vary by more, and the true fault
#: would be rejected for noise.  Where the nominal window's block means vary by more than
#: this factor times what white noise of the per-sample sigma allows, the factor measured
#: there is applied (docs/identification.md section 2).  White noise gives 1.00 +- 0.08 on
#: the testbed's 80-block windows (at most 1.18 in 280).
COLOURED_NOISE: float = 1.3
#: Length [s] of the blocks whose means the fit compares: longer than one period of the
#: loop's 14.6 Hz water-hammer mode (68 ms), whose frequency and damping the model knows
#: only roughly, so the fit weighs the flow and pressure transients, not the ringing.
BLOCK: float = 0.1
_SUB = 4                      # fine simulation grid: sample time / _SUB
_ONSET_GRID = 0.02            # s, grid of the onset search over its whole range
_ONSET_LOCAL = 0.1            # s, half-width of a local onset search
#: s: an onset range at most this long is searched whole at every trial of the starting
#: size search (the profile over the onset); a longer one (a slow fault the GLR dates
#: seconds before its alarm) only near the scan's best onset (docs/identification.md
#: section 4)
PROFILE_ONSET_RANGE = 2.5
_RAMP0 = 0.05                 # s, the ramp is fitted as log(ramp + _RAMP0)
_ONSET_WALL = 1e-3            # s: an onset this far outside its range costs one sigma
_WALL = 1e8                   # residual returned where the plant cannot be integrated
_M2_PER_MM2 = 1e-6
