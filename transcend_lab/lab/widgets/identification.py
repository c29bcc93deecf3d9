"""Identification explorer: change the fault size and the noise, watch the ranking.

:func:`show_identification` simulates a scenario with its fault size scaled
(:func:`~transcend_lab.systems.cooling.testbed.scenarios.scaled_size`) and the
sensor noise scaled, runs the pipeline with identification and draws the
ranking (:func:`transcend_lab.lab.plots.identification.plot_ranking`), the
same figure as notebook 08's static one.  :func:`identification_explorer`
wraps it in ``ipywidgets.interactive`` (sliders for the size factor and the
noise, a scenario menu); each change runs the identification again, about a
second.  A scenario whose fault lies outside the paper's fault set (the upper-hose
leak, the air charge) is diagnosed with the model that has it, ``cooling_all``, and the
summary's ``model`` line says so.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> fig, ident = show_identification('large_leak', size_factor=0.5, duration=14.0)
>>> ident[0]['fault'], round(ident[0]['diameter_mm'])
('Rleak-', 4)
>>> from transcend_lab.lab.widgets.explorer import summary_lines
>>> summary_lines(fig)[1].startswith('top: Rleak- 3.9')
True
"""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure

from ...core.symbols import Fault
from ...pipeline import diagnose_recording
from ...systems.cooling.constants import PAPER_FAULTS
from ...systems.cooling.testbed import SCENARIOS, simulate
from ...systems.cooling.testbed.scenarios import scaled_size
from ..plots.identification import plot_ranking
from .explorer import add_summary, explorer

__all__ = ["show_identification", "identification_explorer"]


def show_identification(scenario: str = "large_leak", size_factor: float = 1.0,
                        noise_scale: float = 1.0, seed: int = 0,
                        duration: float | None = None) -> tuple[Figure, list[dict[str, Any]]]:
    """Simulate, diagnose and identify; the ranking figure and the entries.

    Parameters
    ----------
    scenario : str
        A fault scenario.
    size_factor : float
        Scales the fault's distance from nominal (1 = the documented size).
    noise_scale : float
        Multiplies the sensor noise.
    seed : int
        Noise seed.
    duration : float, optional
        Length of the run [s].
    """
    over: dict[str, Any] = {"noise_scale": float(noise_scale),
                            "fault_size": scaled_size(scenario, float(size_factor))}
    if duration is not None:
        over["duration"] = float(duration)
    # the model that can name the scenario's fault: the paper's set, else every fault
    wide = Fault.parse(SCENARIOS[scenario].fault).param not in PAPER_FAULTS
    run = diagnose_recording(simulate(scenario, seed=int(seed), **over),
                             model="cooling_all" if wide else None)
    ident = run.result.identification
    size = over["fault_size"]
    fig = plot_ranking(ident, title=f"{scenario}: true {SCENARIOS[scenario].fault}, size "
                                    f"{size:.3g} ({SCENARIOS[scenario].size_unit})")
    lines = _summary(ident, size, run.result.detected_at is not None,
                     SCENARIOS[scenario].size_unit)
    if size_factor != 1.0 and abs(size - SCENARIOS[scenario].size) < 1e-12:
        lines["true size"] += f" (× {size_factor:g} gives the same: the end of its range)"
    lines["model"] = ("cooling_all (this fault is outside the paper's fault set)" if wide
                      else "cooling (the paper's fault set)")
    lines["assumptions"] = "robust (tl.diagnose's default; 04 and 05 use the paper's)"
    add_summary(fig, lines)
    return fig, ident


def _summary(ident: list[dict[str, Any]], size: float, detected: bool = True,
             unit: str = "") -> dict[str, str]:
    """The explorer's ``key: value`` lines: the truth, the top fault, the ranking.

    >>> lines = _summary([], 2.0, detected=False, unit='leak diameter [mm]')
    >>> lines['true size'], lines['ranking']
    ('2 leak diameter [mm]', '(no alarm: nothing to identify)')
    """
    lines = {"true size": f"{size:.3g} {unit}".rstrip()}
    if not ident:
        lines["top"] = "(nothing identified)"
        lines["ranking"] = ("(no candidates left to fit)" if detected
                            else "(no alarm: nothing to identify)")
        return lines
    top = ident[0]
    est, lo_hi = top.get("size_estimate"), top.get("size_interval")
    lines["top"] = (f"{top['fault']} {est:.3g}" if est is not None else str(top["fault"]))
    if lo_hi is not None:
        lines["top"] += f" [{lo_hi[0]:.3g}, {lo_hi[1]:.3g}] {top.get('size_unit', '')}".rstrip()
    lines["ranking"] = ", ".join(f"{e['fault']}{' (rejected)' if e['rejected'] else ''}"
                                 for e in ident)
    return lines


def identification_explorer(scenario: str = "large_leak") -> Any:  # pragma: no cover - UI
    """Sliders for the size factor and the noise; the ranking redrawn on release.

    Built on :func:`~transcend_lab.lab.widgets.explorer.explorer`, so the figure is
    displayed (a bare ``interactive`` shows nothing for a returned figure) and its
    summary lines (true size, top fault with its interval, ranking) are printed.
    """
    import ipywidgets as w

    names = [n for n, s in SCENARIOS.items() if s.fault is not None]
    return explorer(
        lambda scenario, size_factor, noise_scale, seed: show_identification(
            scenario, size_factor, noise_scale, seed)[0],
        scenario=w.Dropdown(options=names, value=scenario),
        size_factor=w.FloatSlider(value=1.0, min=0.2, max=2.0, step=0.1,
                                  continuous_update=False, description="size x"),
        noise_scale=w.FloatSlider(value=1.0, min=0.25, max=4.0, step=0.25,
                                  continuous_update=False, description="noise x"),
        seed=w.IntSlider(value=0, min=0, max=19, continuous_update=False,
                         description="seed"))
