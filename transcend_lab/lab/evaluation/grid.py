"""The evaluation grid: run specifications and the deterministic plant-parameter draws.

A study is a grid of runs, scenario x fault size x noise level x noise seed x
**plant draw** (docs/evaluation.md section 1).  Each run is one
:class:`RunSpec`: a small frozen record that says everything a worker needs, so a
run is a pure function of its spec (:func:`transcend_lab.lab.evaluation.run.run_one`)
and 1 or N workers give the same table.

Model mismatch (docs/evaluation.md section 2): the testbed that produces the
recording is not the one the diagnosis model was derived from.  Draw ``d`` with
mismatch ``m`` changes the plant as :data:`MISMATCH_RULES` says:

* every positive physical coefficient of
  :class:`~transcend_lab.systems.cooling.constants.PlantParams` (resistances,
  inertias, volumes, conductances, heat input, pump curve...) is multiplied by a
  factor ``1 + m v``, ``v`` uniform in [-1, 1];
* temperatures in degC are never multiplied (0 degC is no physical origin): the
  ambient and fill temperatures shift by ``m v`` times :data:`ROOM_SPREAD_K`, the
  thermostat's opening temperature by ``m v`` times its opening span, and the span
  itself is a coefficient (multiplied);
* fault inputs and definitions (``s_fan``, ``s_pump``, ``x_stuck``, ``a_leak``,
  ``a_leak_rad``), the atmosphere ``p_atm`` and the sensor-tap heights ``z_P1``,
  ``z_P2`` stay as they are.

The uniform variates of draw ``d`` do not depend on ``m`` (the factor is
``1 + m v``), so the same draw at a larger mismatch moves every parameter the
same way, only further; ``m = 0`` is the nominal plant.

Examples
--------
>>> d = plant_draw(0, 0.2)
>>> sorted(d)[:3], 0.8 <= d['k_rad'] / 1e10 <= 1.2
(['C_lh', 'Cm', 'G_cap'], True)
>>> plant_draw(0, 0.0)['Qin'], 'a_leak' in plant_draw(0, 0.2)
(8000.0, False)
>>> specs = build_grid(scenarios=('nominal', 'large_leak'), sizes=(1.0,), seeds=2, draws=1)
>>> [(s.scenario, s.size_factor, s.seed) for s in specs]
[('nominal', None, 0), ('nominal', None, 1), ('large_leak', 1.0, 0), ('large_leak', 1.0, 1)]
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core.symbols import Fault
from ...systems.cooling.constants import PAPER_FAULTS, PlantParams
from ...systems.cooling.testbed import SCENARIOS
from ...systems.cooling.tolerance import ROOM_SPREAD_K, TOLERANCE_RULES, VARIATE_FIELDS, toleranced

__all__ = ["default_scenarios", "RunSpec", "MISMATCH_RULES", "ROOM_SPREAD_K", "MAX_MISMATCH",
           "plant_draw", "draw_table", "build_grid", "GridSettings", "QUICK", "FULL", "PRE_FAULT",
           "check_scenarios"]

#: Largest accepted mismatch ``m``: a factor ``1 - m`` must stay positive with margin.
MAX_MISMATCH: float = 0.9
#: Entropy of the plant-draw stream; the noise seeds use ``numpy.random.default_rng(seed)``
#: (the testbed), so a draw and a noise seed never share a stream.
_DRAW_ENTROPY: int = 0x7E57BED
#: Entropy of the noise-seed hash (:attr:`RunSpec.noise_seed`).
_NOISE_ENTROPY: int = 0x5E115

#: How a draw changes each plant field (docs/evaluation.md section 2), the cooling
#: system's tolerance rules (:data:`~transcend_lab.systems.cooling.tolerance.TOLERANCE_RULES`,
#: which the identification's model-error draws share).
MISMATCH_RULES: dict[str, str] = TOLERANCE_RULES


def _check_mismatch(mismatch: float) -> float:
    if isinstance(mismatch, bool) or not isinstance(mismatch, (int, float)) \
            or not math.isfinite(mismatch) or not 0.0 <= mismatch <= MAX_MISMATCH:
        raise ValueError(f"mismatch: expected a number in [0, {MAX_MISMATCH}], got {mismatch!r}")
    return float(mismatch)


def _check_count(name: str, value: Any, minimum: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name}: expected an int >= {minimum}, got {value!r}")
    return int(value)


def plant_draw(draw: int, mismatch: float = 0.2) -> dict[str, float]:
    """The plant overrides of draw ``draw`` at mismatch ``mismatch`` (``PlantParams`` fields).

    Parameters
    ----------
    draw : int
        Index of the draw (>= 0); the variates come from
        ``numpy.random.default_rng((_DRAW_ENTROPY, draw))``, one per field of
        ``VARIATE_FIELDS`` (every plant field but two late fault inputs) in that order,
        uniform in [-1, 1].
    mismatch : float
        ``m`` in [0, :data:`MAX_MISMATCH`]: factors are uniform in [1 - m, 1 + m].

    Returns
    -------
    dict
        ``{field: value}`` for every field that :data:`MISMATCH_RULES` does not fix,
        ready for ``testbed.simulate(..., **overrides)``.

    Raises
    ------
    ValueError
        For a negative or non-integer draw, or a mismatch outside [0, 0.9].

    Examples
    --------
    >>> a, b = plant_draw(3, 0.1), plant_draw(3, 0.2)
    >>> round((b['Qin'] - 8000.0) / (a['Qin'] - 8000.0), 9)
    2.0
    >>> p = plant_draw(1, 0.2)
    >>> abs(p['T_amb'] - 25.0) <= 5.0, p['T_full'] > p['T_open']
    (True, True)
    """
    d = _check_count("draw", draw)
    m = _check_mismatch(mismatch)
    names = VARIATE_FIELDS
    v = dict(zip(names, np.random.default_rng((_DRAW_ENTROPY, d)).uniform(-1.0, 1.0,
                                                                            len(names)),
                 strict=True))
    return toleranced(PlantParams(), v, m)


def draw_table(draws: int | Iterable[int], mismatch: float = 0.2) -> Any:
    """One row per draw, one column per perturbed field (a pandas DataFrame).

    ``draws`` is a count (draws 0..n-1) or an iterable of draw indices.

    >>> draw_table(2, 0.2).shape
    (2, 36)
    """
    import pandas as pd

    idx = range(_check_count("draws", draws)) if isinstance(draws, (int, np.integer)) \
        else [int(d) for d in draws]
    rows = [{"draw": d, **plant_draw(d, mismatch)} for d in idx]
    return pd.DataFrame(rows).set_index("draw")


@dataclass(frozen=True, order=True)
class RunSpec:
    """One run of the evaluation: everything a worker needs, picklable.

    Attributes
    ----------
    run_id : int
        Position in the grid (the output table is sorted by it).
    scenario : str
        A key of :data:`transcend_lab.systems.cooling.testbed.SCENARIOS`.
    size_factor : float or None
        Fault size as a multiple of the scenario's documented size's distance from
        nominal (:func:`~transcend_lab.systems.cooling.testbed.scenarios.scaled_size`);
        None for the nominal scenario.
    noise : float
        ``noise_scale`` of the sensors (1 = the testbed's sensors).
    seed : int
        Index of the sensor-noise realisation; the testbed's seed is
        :attr:`noise_seed`, derived from ``(seed, draw)``.
    draw : int
        Plant draw (:func:`plant_draw`).
    mismatch : float
        ``m`` of the draw (0: the nominal plant).
    duration : float or None
        Length of the recording [s] (None: the scenario's, lengthened by
        ``pre_fault`` minus the scenario's own fault time).
    pre_fault : float or None
        Fault-free time before the fault [s] (None: the scenario's, 10 s); the
        recording's nominal window ends 2 s before the fault.  A nominal run gets
        the same nominal window and watches as long as the longest fault run
        after it, so its false alarms are measured under the fault runs' conditions.
    """

    run_id: int
    scenario: str
    size_factor: float | None
    noise: float
    seed: int
    draw: int
    mismatch: float
    duration: float | None = None
    pre_fault: float | None = None

    @property
    def noise_seed(self) -> int:
        """The testbed's noise seed: a hash of ``(seed, draw, noise)``.

        Each plant draw and noise level gets its own noise realisations, so a
        study of ``S`` seeds, ``D`` draws and ``Z`` levels sees ``S x D x Z`` noise
        records, not ``S`` reused ones (with reused noise, one unlucky realisation
        repeats its false alarm in every draw and at every level: the monitor
        scales its threshold with the estimated noise).  The scenario and the
        fault size are left out on purpose: runs that differ only there share
        the noise (common random numbers), which sharpens the comparisons across
        sizes and scenarios.

        >>> a, b = (RunSpec(0, 'nominal', None, 1.0, 0, d, 0.2) for d in (0, 1))
        >>> a.noise_seed != b.noise_seed, a.noise_seed == a.noise_seed
        (True, True)
        """
        level = int(round(self.noise * 1000))  # the level in thousandths
        state = np.random.SeedSequence([_NOISE_ENTROPY, self.seed, self.draw, level])
        return int(state.generate_state(1)[0])

    def plant(self) -> dict[str, float]:
        """The plant overrides of this run (:func:`plant_draw` of ``draw``, ``mismatch``)."""
        return plant_draw(self.draw, self.mismatch)

    def to_dict(self) -> dict[str, Any]:
        """The spec as plain columns (the first columns of the runs table)."""
        return {"run_id": self.run_id, "scenario": self.scenario,
                "size_factor": math.nan if self.size_factor is None else self.size_factor,
                "noise": self.noise, "seed": self.seed, "draw": self.draw,
                "mismatch": self.mismatch, "duration": self.duration,
                "pre_fault": self.pre_fault, "noise_seed": self.noise_seed}


@dataclass(frozen=True)
class GridSettings:
    """The axes of a study (the defaults of ``transcend-lab evaluate`` and ``--quick``).

    Nominal runs have no size axis; each size factor becomes a further block of
    noise seeds instead, so the nominal scenario gets as many runs as a fault
    scenario (``len(sizes) x len(noise) x seeds x draws``).
    """

    sizes: tuple[float, ...]
    noise: tuple[float, ...]
    seeds: int
    draws: int
    duration: float | None = None
    pre_fault: float | None = None


#: Fault-free time [s] before the fault in the studies: a 28 s nominal window, where
#: the scenarios' 10 s (an 8 s window) leaves the noise level too uncertain for the
#: design false-alarm rate (docs/evaluation.md section 1).
PRE_FAULT: float = 30.0

#: ``--quick``: every default scenario, the documented size and half of it, 2 seeds x 2
#: draws (112 runs; 128 with the two faults outside the paper's set).
QUICK = GridSettings(sizes=(0.5, 1.0), noise=(1.0,), seeds=2, draws=2, pre_fault=PRE_FAULT)
#: The full sweep: five sizes from a tenth of the documented size (below what the
#: monitor detects for most faults) to twice it, three noise levels, 4 seeds x 10 draws
#: = 40 runs per cell; 600 nominal runs; 8400 runs in all.
FULL = GridSettings(sizes=(0.1, 0.25, 0.5, 1.0, 2.0), noise=(0.5, 1.0, 2.0), seeds=4,
                    draws=10, pre_fault=PRE_FAULT)


def default_scenarios(params: Iterable[str] | None = None) -> tuple[str, ...]:
    """The scenarios a study runs by default: ``nominal`` and one per fault of the model.

    Every fault scenario whose fault parameter is one of ``params`` (the diagnosis
    model's fault parameters, the ones it declares fast included: their scenarios show
    that limitation); None: the default model's, the paper's fault set
    (:data:`~transcend_lab.systems.cooling.constants.PAPER_FAULTS`).  A scenario whose
    fault the model cannot name measures nothing of its diagnosis, so the two faults
    outside the paper's set (``upper_hose_leak``, ``air_charge_loss``) run by default only
    with a model that has them (``cooling_all``) or when named.

    >>> len(default_scenarios()), 'upper_hose_leak' in default_scenarios()
    (14, False)
    >>> from transcend_lab.systems.cooling.constants import FAULT_PARAMETERS
    >>> len(default_scenarios(FAULT_PARAMETERS))
    16
    """
    known = set(PAPER_FAULTS if params is None else params)
    return tuple(n for n, s in SCENARIOS.items()
                 if s.fault is None or Fault.parse(s.fault).param in known)


def check_scenarios(scenarios: Iterable[str] | None,
                    params: Iterable[str] | None = None) -> tuple[str, ...]:
    """The scenario names in :data:`SCENARIOS` order; :func:`default_scenarios` when None.

    >>> check_scenarios(['large_leak', 'nominal'])
    ('nominal', 'large_leak')
    """
    if scenarios is None:
        return default_scenarios(params)
    if isinstance(scenarios, str):
        scenarios = [scenarios]
    names = list(scenarios)
    if not names:
        raise ValueError("scenarios: expected at least one scenario")
    unknown = [s for s in names if s not in SCENARIOS]
    if unknown:
        raise ValueError(f"scenarios: unknown scenario {unknown[0]!r}; choose from "
                         f"{', '.join(SCENARIOS)}")
    return tuple(s for s in SCENARIOS if s in set(names))


def _check_positive(name: str, values: Sequence[float]) -> tuple[float, ...]:
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) \
                or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name}: expected positive numbers, got {v!r}")
        out.append(float(v))
    if not out:
        raise ValueError(f"{name}: expected at least one value")
    return tuple(sorted(set(out)))


def build_grid(scenarios: Iterable[str] | None = None, sizes: Sequence[float] = FULL.sizes,
               noise: Sequence[float] = (1.0,), seeds: int = 4, draws: int = 10,
               mismatch: float = 0.2, duration: float | None = None, first_seed: int = 0,
               first_draw: int = 0, pre_fault: float | None = None,
               params: Iterable[str] | None = None) -> list[RunSpec]:
    """Every run of a study, in a fixed order (scenario, size, noise, draw, seed).

    Parameters
    ----------
    scenarios : iterable of str, optional
        Default: :func:`default_scenarios` of ``params`` (``'nominal'`` included).
    sizes : sequence of float
        Size factors (> 0), see :class:`RunSpec`.
    noise : sequence of float
        Sensor noise scales (> 0).
    seeds : int
        Noise seeds per cell (>= 1); the nominal scenario uses ``len(sizes) x seeds``.
    draws : int
        Plant draws per cell (>= 1).
    mismatch : float
        ``m`` of the draws, in [0, 0.9].
    duration : float, optional
        Length of every recording [s] (default: each scenario's own, 60 or 120 s).
    first_seed, first_draw : int
        First noise seed and first draw index (default 0): another block of the same
        size, e.g. ``first_draw=5`` for draws 5-9.
    pre_fault : float, optional
        Fault-free time before the fault [s] (> 4; default: each scenario's 10 s);
        see :class:`RunSpec`.
    params : iterable of str, optional
        The diagnosis model's fault parameters, for the default ``scenarios``.

    Returns
    -------
    list of RunSpec
        ``run_id`` numbers them in this order.

    Raises
    ------
    ValueError
        Naming the bad argument: an unknown scenario, zero seeds or draws, a
        non-positive size or noise level, a mismatch outside [0, 0.9], a duration
        that ends before the fault.
    """
    names = check_scenarios(scenarios, params)
    size_list = _check_positive("sizes", sizes)
    noise_list = _check_positive("noise", noise)
    n_seeds = _check_count("seeds", seeds, 1)
    n_draws = _check_count("draws", draws, 1)
    s0 = _check_count("first_seed", first_seed)
    d0 = _check_count("first_draw", first_draw)
    m = _check_mismatch(mismatch)
    if duration is not None:
        duration = _check_positive("duration", [duration])[0]
    if pre_fault is not None:
        pre_fault = _check_positive("pre_fault", [pre_fault])[0]
        if pre_fault <= 4.0:
            raise ValueError(f"pre_fault: expected more than 4 s (a nominal window of at "
                             f"least 2 s before the fault), got {pre_fault}")
    if duration is not None and any(SCENARIOS[n].fault is not None for n in names):
        t_f = pre_fault if pre_fault is not None else max(
            SCENARIOS[n].time for n in names if SCENARIOS[n].fault is not None)
        if duration <= t_f:
            raise ValueError(f"duration: expected more than the fault time {t_f:g} s "
                             f"(pre_fault), got {duration:g}")
    specs: list[RunSpec] = []
    for name in names:
        nominal = SCENARIOS[name].fault is None
        factors: list[float | None] = [None] if nominal else list(size_list)
        n = n_seeds * (len(size_list) if nominal else 1)
        for f in factors:
            for z in noise_list:
                for d in range(d0, d0 + n_draws):
                    for s in range(s0, s0 + n):
                        specs.append(RunSpec(len(specs), name, f, z, s, d, m, duration,
                                             pre_fault))
    return specs
