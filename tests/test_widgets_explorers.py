"""Every explorer shows its figure, states what its knobs did, and simulates only on release.

The real-browser suite (tests/browser) checks the same in JupyterLab; these tests check the
Python side without a browser: ``show_figure`` hands the figure, rendered to PNG, to
IPython's ``display`` (``ipywidgets.interactive`` never shows a returned bare Figure),
the summary lines of each figure, the fault-set checkbox, and
``continuous_update=False`` on sliders that simulate.
"""

from __future__ import annotations

import contextlib
import io

import ipywidgets as W
import matplotlib
import pytest
from matplotlib.figure import Figure

from transcend_lab.lab.widgets import diagnosis, model, signals, testbed
from transcend_lab.lab.widgets.explorer import (
    EXPLORER_CLASS,
    SUMMARY_CSS,
    add_summary,
    summary_lines,
)

matplotlib.use("Agg")


@pytest.fixture
def shown(monkeypatch):
    """Figures passed to IPython's display by the explorers."""
    import IPython.display

    got: list[object] = []
    monkeypatch.setattr(IPython.display, "display", lambda obj, **kw: got.append(obj))
    return got


def quiet():
    return contextlib.redirect_stdout(io.StringIO())


def test_signal_explorers_display_their_figure(shown) -> None:
    with quiet():
        w = signals.derivative_explorer()
        w.kwargs_widgets[0].value = 41
        g = signals.glr_explorer()
    # each redraw displays one PNG, rendered before the summary is printed
    from IPython.display import Image

    assert len(shown) == 3 and all(isinstance(f, Image) and f.data[:4] == b"\x89PNG"
                                   for f in shown)
    assert isinstance(w.result, Figure) and isinstance(g.result, Figure)
    assert summary_lines(w.result)[0].startswith("filter: N = 41, order 1")
    # the summary is printed above the image, not drawn into it a second time
    assert not any(t.get_visible() for t in w.result.texts if t.get_text().startswith("filter"))


def test_glr_summary_names_the_alarm_and_the_window_rule() -> None:
    lines = dict(line.split(": ", 1) for line in summary_lines(signals.show_glr(threshold=1.0)))
    assert lines["alarm"].startswith("false alarm: sample")
    short = dict(ln.split(": ", 1) for ln in summary_lines(signals.show_glr(window=1)))
    assert short["window"].startswith("M = 1 < 4h/snr^2")
    assert short["alarm"].startswith("missed")


def test_fault_set_checkbox_switches_to_every_fault_parameter() -> None:
    paper = diagnosis.run_scenario("large_leak", duration=20.0, paper_faults=True)
    full = diagnosis.run_scenario("large_leak", duration=20.0, paper_faults=False)
    assert [str(c) for c in paper.result.candidates] == ["Irad_out+", "Rleak-"]
    assert {"Crad+", "Rleak_up-"} <= {str(c) for c in full.result.candidates}


def test_diagnosis_summary_explains_a_band_below_the_noise_floor() -> None:
    low = diagnosis.knob_summary(diagnosis.run_scenario("large_leak", duration=20.0))
    assert "no effect there" in low["band"]
    assert low["alarm"].startswith("first at 10.04 s on P2")
    assert low["candidates"] == "Irad_out+, Rleak-"
    wide = diagnosis.knob_summary(diagnosis.run_scenario("large_leak", duration=20.0,
                                                         slope_threshold=100.0))
    assert "no effect" not in wide["band"]
    assert wide["symbols"] != low["symbols"]  # '--' at step 1 becomes '-0'


def test_rejected_setting_is_one_line_not_a_traceback(shown, capsys) -> None:
    w = diagnosis.diagnosis_explorer("large_leak")
    noise = next(c for c in w.kwargs_widgets if c.description == "noise ×")
    assert noise.min == diagnosis.NOISE_MIN > 0
    # a derivative filter of one tap (MonitorConfig wants >= 2): a ValueError inside
    result = w.f(scenario="large_leak", glr_threshold=13.8, slope_threshold=0.05,
                 slope_length=1, noise_scale=1.0, seed=0, paper_faults=True, duration=20.0)
    assert result is None
    assert "note: this setting cannot be run:" in capsys.readouterr().out


@pytest.mark.parametrize("make", [
    signals.derivative_explorer, signals.glr_explorer, testbed.scenario_explorer,
    lambda: diagnosis.diagnosis_explorer("large_leak"), diagnosis.leak_dashboard,
    model.fault_explorer, model.sensor_explorer,
], ids=["derivative", "glr", "scenario", "diagnosis", "dashboard", "fault", "sensors"])
def test_sliders_update_on_release(make, shown) -> None:
    with quiet():
        w = make()
    sliders = [c for c in w.kwargs_widgets if isinstance(c, W.widgets.widget_float._Float)
               or isinstance(c, W.IntSlider) or isinstance(c, W.FloatLogSlider)]
    assert sliders
    assert all(s.continuous_update is False for s in sliders), \
        [s.description for s in sliders if s.continuous_update]
    assert isinstance(w.result, Figure) and summary_lines(w.result)


def test_explorers_carry_the_summary_wrapping_style(shown) -> None:
    # JupyterLab breaks output text anywhere (word-break: break-all); the explorer's own
    # style (tests/browser checks the rendered lines) wraps it between words
    with quiet():
        w = signals.derivative_explorer()
    assert EXPLORER_CLASS in w._dom_classes
    styles = [c for c in w.children if isinstance(c, W.HTML)]
    assert len(styles) == 1 and SUMMARY_CSS in styles[0].value
    assert "word-break: normal" in SUMMARY_CSS and styles[0].layout.display == "none"
    assert w.out in w.children and all(c in w.children for c in w.kwargs_widgets
                                       if isinstance(c, W.DOMWidget))


def test_leak_dashboard_has_its_controls_beside_a_2x2_figure(shown) -> None:
    with quiet():
        w = diagnosis.leak_dashboard()
    column, out = w.children[:2]
    assert isinstance(column, W.VBox) and list(column.children) == list(w.kwargs_widgets)
    assert out is w.out and w.layout.flex_flow == "row"
    panels = [ax for ax in w.result.axes if ax.get_visible()]
    assert [ax.get_ylabel().split()[0] for ax in panels] == ["T1", "T2", "P1", "P2"]
    assert {ax.get_subplotspec().get_geometry()[:2] for ax in panels} == {(2, 2)}
    assert tuple(w.result.get_size_inches()) == pytest.approx(diagnosis.DASHBOARD_FIGSIZE)


def test_leak_dashboard_size_moves_the_alarm() -> None:
    big = dict(ln.split(": ", 1) for ln in summary_lines(diagnosis.show_leak("large_leak")))
    small = dict(ln.split(": ", 1) for ln in summary_lines(
        diagnosis.show_leak("large_leak", size_factor=0.25)))
    assert big["alarm"] != small["alarm"]
    with pytest.raises(ValueError, match="scenario"):
        diagnosis.show_leak("radiator_clog")


def test_add_summary_rejects_keys_with_colons() -> None:
    with pytest.raises(ValueError, match="keys"):
        add_summary(Figure(), {"a: b": "c"})


def test_a_setting_without_an_alarm_draws_an_empty_table_not_an_error() -> None:
    # pump_inertia under 4 times the noise: nothing crosses the threshold
    fig = diagnosis.show_diagnosis("pump_inertia", noise_scale=4.0, duration=30.0)
    lines = dict(ln.split(": ", 1) for ln in summary_lines(fig))
    assert lines["alarm"].startswith("none") and lines["true fault"] == "Ipump+: not detected"
    assert "no alarm" in fig.axes[0].get_title()


def test_the_identification_explorer_diagnoses_a_fault_outside_the_papers_set_with_its_model():
    from transcend_lab.lab.widgets.explorer import summary_lines
    from transcend_lab.lab.widgets.identification import show_identification

    fig, ident = show_identification("air_charge_loss", duration=20.0)
    assert ident[0]["fault"] == "Crad+" and not ident[0]["rejected"]
    lines = summary_lines(fig)
    assert any(x.startswith("model: cooling_all") for x in lines), lines
    fig, ident = show_identification("large_leak", duration=14.0)
    assert any(x.startswith("model: cooling (the paper's") for x in summary_lines(fig))
