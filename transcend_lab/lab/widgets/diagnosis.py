"""Diagnosis explorer: turn the monitor's knobs, watch the symbols and candidates change.

The widget wraps :func:`show_diagnosis`, which simulates a testbed scenario
(:func:`transcend_lab.systems.cooling.testbed.simulate`), runs the whole pipeline
(:func:`transcend_lab.pipeline.diagnose_recording`) with the chosen GLR
threshold, slope threshold, derivative-filter length and noise level, and
draws the same Fig. 5(b) table as the notebook's static figure
(:func:`transcend_lab.lab.plots.isolation.plot_symbol_table`).  Under the table
the figure states what the knobs did (:func:`knob_summary`): the first alarm, the
slope band actually used per signal (the monitor widens the paper's 0.05 to three
standard deviations of the slope estimate, so below that floor the knob has no
effect, and the summary says so), the noise level estimated on the nominal window,
the refinement's end and the candidates.  In a headless run
``ipywidgets.interactive`` still calls it once, so ``w.result`` holds the figure.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> fig = show_diagnosis('large_leak', duration=20.0)
>>> fig.axes[0].get_title().splitlines()[0]
'large_leak: Irad_out+, Rleak-'
>>> from transcend_lab.lab.widgets.explorer import summary_lines
>>> summary_lines(fig)[0]
'alarm: first at 10.04 s on P2 (GLR h = 19.9), detection step 0'
"""

from __future__ import annotations

import functools
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ...monitor import MonitorConfig, monitor_signal
from ...pipeline import PipelineRun, diagnose_recording
from ...systems.cooling.constants import SAMPLE_TIME
from ...systems.cooling.model import PAPER_FAULTS, cooling_model
from ...systems.cooling.testbed import SCENARIOS, simulate
from ...systems.cooling.testbed.scenarios import scaled_size
from ..plots.isolation import plot_symbol_table, plot_transient
from .explorer import add_summary, controls_beside, explorer

__all__ = ["run_scenario", "show_diagnosis", "diagnosis_explorer", "knob_summary", "slope_bands",
           "show_leak", "leak_dashboard", "DEFAULT_THRESHOLD", "NOISE_MIN", "DASHBOARD_FIGSIZE"]

#: GLR threshold of the default configuration (one false alarm per year per signal
#: at the testbed's 50 Hz, window 250; :class:`~transcend_lab.monitor.MonitorConfig`).
DEFAULT_THRESHOLD: float = MonitorConfig().glr_h(SAMPLE_TIME)
#: Smallest noise factor of the explorer: the monitor estimates the noise on the
#: nominal window and refuses a noise-free signal (``sigma`` must be > 0), so the
#: slider stops short of 0.
NOISE_MIN: float = 0.25


def run_scenario(scenario: str = "large_leak", glr_threshold: float | None = None,
                 slope_threshold: float = 0.05, slope_length: int = 25,
                 noise_scale: float = 1.0, seed: int = 0, paper_faults: bool = True,
                 duration: float | None = None, size_factor: float = 1.0) -> PipelineRun:
    """Simulate ``scenario`` and diagnose it with the given monitor settings.

    Parameters
    ----------
    scenario : str
        A key of :data:`~transcend_lab.systems.cooling.testbed.SCENARIOS`.
    glr_threshold : float, optional
        GLR threshold h (None: the default design, one false alarm per year per signal).
    slope_threshold : float
        Half-width of the '0' slope band [units/s] (the paper's 0.05); the
        monitor widens it to 3 slope-noise standard deviations where needed.
    slope_length : int
        Length of the minimum-variance derivative filter [samples] (the paper's 25).
    noise_scale : float
        Multiplies the sensor noise (1 = the testbed's sensor specification).
    seed : int
        Noise seed.
    paper_faults : bool
        Diagnose with the paper's fault set (True, ``faults=PAPER_FAULTS``) or with
        every fault parameter of the model (False, ``faults="all"``).
    duration : float, optional
        Length of the run [s] (default: the scenario's).
    size_factor : float
        Scales the fault's distance from nominal (a leak's diameter;
        :func:`~transcend_lab.systems.cooling.testbed.scenarios.scaled_size`).
    """
    over: dict[str, Any] = {"noise_scale": float(noise_scale)}
    if duration is not None:
        over["duration"] = float(duration)
    if size_factor != 1.0:
        over["fault_size"] = scaled_size(scenario, float(size_factor))
    rec = simulate(scenario, seed=seed, **over)
    cfg = MonitorConfig(threshold=glr_threshold, slope_threshold=float(slope_threshold),
                        slope_length=int(slope_length))
    model = cooling_model(faults=PAPER_FAULTS if paper_faults else "all")
    return diagnose_recording(rec, model=model, config=cfg, assumptions="paper",
                              identify=False)


def _units(run: PipelineRun) -> dict[str, str]:
    """Each signal's unit as the summaries write it (a temperature difference in K)."""
    return {s: u.replace("degC", "K") for s, u in run.recording.units.items()}


def _fmt(values: dict[str, float], units: dict[str, str], digits: int = 2) -> str:
    return ", ".join(f"{s} {v:.{digits}f} {units.get(s, '')}".rstrip() for s, v in values.items())


def slope_bands(run: PipelineRun) -> dict[str, dict[str, float]]:
    """The '0' slope band the monitor used on each signal of ``run`` (Sec. IV).

    The band is ``max(slope_threshold, slope_z * s)`` with ``s`` the standard
    deviation of the derivative estimate on the nominal window
    (:class:`~transcend_lab.monitor.MonitorConfig`): the paper's 0.05 /s unless the
    sensor noise makes the estimate noisier than that.

    Returns
    -------
    dict
        ``signal -> {"band": b, "floor": slope_z * s, "requested": threshold}``,
        units of the signal per second.
    """
    rec, cfg = run.recording, run.config
    dt = rec.sample_time
    t0, t1 = rec.nominal_window
    lo, hi = int(round(t0 / dt)), int(round(t1 / dt))
    out: dict[str, dict[str, float]] = {}
    for name in run.trace.signals:
        res = monitor_signal(rec.frame[name].to_numpy(), dt, (lo, hi), config=cfg, name=name)
        floor = cfg.slope_z * res.slope_sigma
        requested = float(cfg.slope_for(name))
        out[name] = {"band": max(requested, floor), "floor": floor, "requested": requested}
    return out


#: What the explorers of notebooks 04, 05 and the dashboard assume: the paper's method
#: (abrupt faults, every sign of the model holds; docs/signals.md section 10).
ASSUMPTIONS_LINE = "paper (abrupt faults, Figs. 5-6; 08 and tl.diagnose use 'robust')"


@functools.lru_cache(maxsize=2)
def _fault_params(paper_faults: bool) -> frozenset[str]:
    """The fault parameters of the explorers' model (fast storage elements are not)."""
    return frozenset(cooling_model(faults=PAPER_FAULTS if paper_faults else "all").params())


def _truth_line(run: PipelineRun, fault_params: set[str] | frozenset[str] | None
                ) -> str | None:
    """The injected fault and whether refinement kept it, or None for a fault-free run."""
    truth = run.recording.fault
    if not truth:
        return None
    name = str(truth["name"])
    if run.trace.detected_at is None:
        return f"{name}: not detected"
    if fault_params is not None and name[:-1] not in fault_params:
        return f"{name}: not a fault of this model's fault set (never a candidate)"
    kept = name in {str(c) for c in run.result.candidates}
    return f"{name}: {'kept' if kept else 'refuted (not among the candidates)'}"


def knob_summary(run: PipelineRun, band_knob: bool = True,
                 fault_params: set[str] | frozenset[str] | None = None) -> dict[str, str]:
    """What the monitor settings of ``run`` did, as ``key: text`` lines.

    ``alarm`` (first alarm, signal, GLR h, detection step), ``band`` (the '0' slope
    band used per signal and, when the requested band lies below the noise floor of
    every signal and the explorer has that knob, ``band_knob``, that the knob has no
    effect there), ``noise`` (sigma estimated on the nominal window), ``symbols``
    (per signal, step by step), ``refinement`` (last step), ``candidates``, ``true
    fault`` (the injected one: kept, refuted or, when ``fault_params`` names the
    model's fault parameters, outside them) and ``assumptions``.
    """
    cfg, trace, result = run.config, run.trace, run.result
    units = _units(run)
    used = slope_bands(run)
    bands = {s: b["band"] for s, b in used.items()}
    floors = {s: b["floor"] for s, b in used.items()}
    lines: dict[str, str] = {}
    if trace.detected_at is None:
        lines["alarm"] = f"none (GLR h = {trace.threshold:.1f}): no fault detected"
    else:
        first = ", ".join(trace.first_alarm_signals())
        lines["alarm"] = (f"first at {trace.detected_at:.2f} s on {first} "
                          f"(GLR h = {trace.threshold:.1f}), detection step 0")
    requested = float(cfg.slope_for(trace.signals[0]))
    band_text = f"'0' if |slope| < {_fmt(bands, {s: u + '/s' for s, u in units.items()})}"
    if band_knob and all(requested < f for f in floors.values()):
        band_text += (f" (your {requested:g} is below 3 std of every slope estimate, "
                      f"N = {cfg.slope_length_for(trace.signals[0])}: no effect there)")
    lines["band"] = band_text
    lines["noise"] = "sigma " + _fmt(dict(trace.sigma), units, 3)
    steps = len(result.history) - 1 if len(result.history) else 0
    if trace.detected_at is not None:
        frame = trace.frame[trace.frame.step <= steps]
        per = {}
        for name in trace.signals:
            rows = frame[frame.signal == name].sort_values("step")
            cells = []
            for r in rows.itertuples():
                sym = ("?" if r.jump else "") + str(r.magnitude) + \
                    ("" if r.slope is None or (isinstance(r.slope, float) and np.isnan(r.slope))
                     else str(r.slope))
                cells.append(sym)
            per[name] = " ".join(cells[:8]) + (" ..." if len(cells) > 8 else "")
        lines["symbols"] = "; ".join(f"{k} {v}" for k, v in per.items())
        lines["refinement"] = f"ended at step {steps}"
    final = ", ".join(str(c) for c in result.candidates)
    lines["candidates"] = final or "(none)"
    truth = _truth_line(run, fault_params)
    if truth is not None:
        lines["true fault"] = truth
    lines["assumptions"] = ASSUMPTIONS_LINE
    return lines


#: A symbol table longer than this many steps shows its first :data:`TABLE_HEAD` and
#: last two steps (a fault that never settles runs refinement to the record's end).
TABLE_MAX_STEPS: int = 12
TABLE_HEAD: int = 8


def show_diagnosis(scenario: str = "large_leak", glr_threshold: float | None = None,
                   slope_threshold: float = 0.05, slope_length: int = 25,
                   noise_scale: float = 1.0, seed: int = 0, paper_faults: bool = True,
                   duration: float | None = None) -> Figure:
    """The Fig. 5(b) symbol table and candidates of :func:`run_scenario` (same arguments),
    with the :func:`knob_summary` lines under it."""
    run = run_scenario(scenario, glr_threshold, slope_threshold, slope_length, noise_scale,
                       seed, paper_faults, duration)
    plt.close("all")
    final = ", ".join(str(c) for c in run.result.candidates)
    if run.trace.detected_at is None:
        final = "no detection"
    steps = [int(k) for k in run.result.history["step"]] if len(run.result.history) else []
    title = f"{scenario}: {final or '(none)'}"
    # what the knobs set, in the figure too (the summary above it is text): the threshold,
    # the first alarm, the noise level the monitor estimated and the seed
    tr = run.trace
    units = _units(run)
    first = tr.first_alarm_signals()[0] if tr.detected_at is not None else tr.signals[-1]
    when = (f"first alarm {tr.detected_at:.2f} s on {first}" if tr.detected_at is not None
            else "no alarm")
    title += (f"\nh = {tr.threshold:.1f}, {when}; σ {first} = {tr.sigma[first]:.3g} "
              f"{units.get(first, '')}, seed {seed}, slope band {slope_threshold:g}, N = "
              f"{slope_length}")
    shown = None
    if len(steps) > TABLE_MAX_STEPS:
        shown = steps[:TABLE_HEAD] + steps[-2:]
        title += (f"\n(steps {steps[0]}-{steps[TABLE_HEAD - 1]} and {steps[-2]}-{steps[-1]} "
                  f"of {len(steps)}: refinement ran to the end of the record)")
    fig = plot_symbol_table(run.result, run.trace, steps=shown, title=title)
    add_summary(fig, knob_summary(run, fault_params=_fault_params(paper_faults)))
    return fig


def diagnosis_explorer(scenario: str = "large_leak") -> Any:
    """``ipywidgets.interactive`` around :func:`show_diagnosis`.

    Knobs: the scenario, GLR threshold, slope band, derivative length, noise level,
    seed and the fault set (paper's / ``"all"``); every slider runs a simulation, so
    they update on release (``continuous_update=False``).  ``w.result`` is the figure
    of the current setting.
    """
    import ipywidgets as W

    slow = {"continuous_update": False}
    return explorer(
        show_diagnosis,
        scenario=W.Dropdown(options=[n for n, s in SCENARIOS.items() if s.fault is not None],
                            value=scenario, description="scenario"),
        glr_threshold=W.FloatSlider(value=round(DEFAULT_THRESHOLD, 1), min=4.0, max=40.0,
                                    step=0.2, description="GLR h", **slow),
        slope_threshold=W.FloatLogSlider(value=0.05, base=10, min=-2, max=2, step=0.1,
                                         description="slope band", **slow),
        slope_length=W.IntSlider(value=25, min=5, max=75, step=2, description="deriv. N",
                                 **slow),
        noise_scale=W.FloatSlider(value=1.0, min=NOISE_MIN, max=4.0, step=0.25,
                                  description="noise ×", **slow),
        seed=W.IntSlider(value=0, min=0, max=19, description="seed", **slow),
        paper_faults=W.Checkbox(value=True, description="paper's fault set"),
        duration=W.fixed(None),
    )


#: The two experiments of the paper (Sec. IV), the dashboard's choices.
LEAKS: tuple[str, ...] = ("large_leak", "small_leak")


#: The dashboard's figure [in]: the four sensors in 2 x 2, drawn at 100 dpi about as wide
#: as the output beside the controls at 1280 x 800 (so it is not scaled down), and low
#: enough for the controls, the summary lines and all four panels to fit without scrolling.
DASHBOARD_FIGSIZE: tuple[float, float] = (9.0, 4.7)


def show_leak(scenario: str = "large_leak", size_factor: float = 1.0,
              noise_scale: float = 1.0, seed: int = 0) -> Figure:
    """One leak experiment for the dashboard: the four signals, in 2 x 2, with the
    diagnosis steps (Fig. 5(a) / 6(a), :func:`~transcend_lab.lab.plots.isolation.plot_transient`)
    and the :func:`knob_summary` lines (alarm, symbols, candidates).

    Parameters
    ----------
    scenario : {'large_leak', 'small_leak'}
    size_factor : float
        Leak diameter relative to the documented one (8 mm gate valve, 1.5 mm ball valve).
    noise_scale, seed
        As in :func:`run_scenario`.

    Raises
    ------
    ValueError
        For a scenario that is not one of :data:`LEAKS`.
    """
    if scenario not in LEAKS:
        raise ValueError(f"scenario: expected one of {LEAKS}, got {scenario!r}")
    run = run_scenario(scenario, noise_scale=noise_scale, seed=seed, size_factor=size_factor)
    plt.close("all")
    rec = run.recording
    size = float(rec.meta["fault"]["size"])
    fig = plot_transient(run, title=f"{scenario}: {rec.meta['fault']['name']}, "
                                    f"{size:.2g} mm leak, seed {seed}",
                         columns=2, figsize=DASHBOARD_FIGSIZE)
    add_summary(fig, knob_summary(run, band_knob=False, fault_params=_fault_params(True)))
    return fig


def leak_dashboard() -> Any:
    """The large-leak / small-leak explorer served by ``make dashboard`` (Voila).

    Knobs: the experiment, the leak size (× the documented diameter), the noise
    level and the seed; every slider updates on release.  The knobs stand in a column
    left of the summary lines and the 2 x 2 figure (:func:`show_leak`), so that at
    1280 x 800 all of it is in view without scrolling.
    """
    import ipywidgets as W

    slow = {"continuous_update": False}
    style = {"description_width": "initial"}
    w = explorer(
        show_leak,
        scenario=W.ToggleButtons(options=list(LEAKS), value="large_leak",
                                 description="experiment",
                                 style={**style, "button_width": "110px"}),
        size_factor=W.FloatSlider(value=1.0, min=0.25, max=2.0, step=0.25,
                                  description="leak size ×", style=style, **slow),
        noise_scale=W.FloatSlider(value=1.0, min=NOISE_MIN, max=4.0, step=0.25,
                                  description="noise ×", style=style, **slow),
        seed=W.IntSlider(value=0, min=0, max=19, description="seed", style=style, **slow),
    )
    return controls_beside(w, width="300px")
