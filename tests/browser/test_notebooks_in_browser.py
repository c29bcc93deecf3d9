"""Every notebook in JupyterLab, in a real browser: Run All, then every explorer knob.

* ``test_run_all_without_errors[NB]``: Run All Cells; no output with a traceback, no
  "Error displaying widget", no widget stuck at "Loading widget...", every code
  cell ran.
* ``test_explorer_inventory[NB]``: the explorers (``.widget-interact``) and their
  controls are those listed in ``explorers.json``, from which the tests below are
  generated (a knob added to an explorer fails here until it is listed, so it
  cannot go untested).
* ``test_explorer_summary_wraps_at_words[NB]``: at 1280 x 800 (and with the text
  narrowed so that it must wrap) the ``key: value`` lines an explorer prints break only
  between words, never inside one, and stay within the output area.
* ``test_slider_changes_figure[NB-eK-LABEL]``: the slider's handle to its end
  (End key), then to its start (Home): the figure shown under the explorer (the
  last ``img`` of its output) must change each time, without an error, and so
  must the summary lines ``explorers.json`` names for that move (the detection
  time, the symbols, the candidates, or the explorer's note on why a knob has no
  effect in a range): a new figure alone could be a re-render of the same result.  The
  original value is typed back afterwards, so each slider starts from the
  notebook's defaults.
* ``test_control_changes_figure[NB-eK-KIND-LABEL]``: the same for dropdowns
  (another option, then back), checkboxes (toggle, toggle back) and multiple
  selections (one item fewer, then back).

Known defects are not marked xfail: these tests exist to show them.  Screenshots of
each explorer (after Run All and after each move) and ``results.json`` go into
``reports/browser/`` (or ``$TRANSCEND_BROWSER_REPORTS``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from . import lab

pytestmark = [pytest.mark.browser, pytest.mark.slow]

HERE = Path(__file__).resolve().parent
NOTEBOOKS = sorted(p.stem for p in (lab.SOURCE_ROOT / "notebooks").glob("*.ipynb"))

def _load_expectations() -> tuple[dict[str, list[list[str]]], dict[str, list[dict]]]:
    raw = json.loads((HERE / "explorers.json").read_text(encoding="utf-8"))
    inventory, changes = {}, {}
    for nb, explorers in raw.items():
        if nb.startswith("_"):
            continue
        inventory[nb] = [e["controls"] if isinstance(e, dict) else e for e in explorers]
        changes[nb] = [e.get("changes", {}) if isinstance(e, dict) else {} for e in explorers]
    return inventory, changes


INVENTORY, CHANGES = _load_expectations()
_ASCII = str.maketrans({"σ": "sigma", "ν": "nu", "×": "x"})


def _controls(kinds: set[str]) -> list[pytest.param]:
    params = []
    for nb in NOTEBOOKS:
        for k, controls in enumerate(INVENTORY.get(nb, [])):
            for spec in controls:
                kind, label = spec.split(":", 1)
                if (kind == "slider") == ("slider" in kinds):
                    tag = label if kind == "slider" else f"{kind}-{label}"
                    params.append(pytest.param(nb, k, kind, label,
                                               id=f"{nb}-e{k}-{tag.translate(_ASCII)}"))
    return params


def _skip_without_data(notebook: str) -> None:
    """A notebook on benchmark files not in the data cache is skipped, with a message, as
    in tests/notebooks (nothing is downloaded in tests)."""
    missing = lab.skab_missing(notebook)
    if missing:
        from transcend_lab import datasets

        pytest.skip(f"{notebook}: SKAB file(s) {missing} not in the cache "
                    f"{datasets.cache_dir()} (set TRANSCEND_LAB_DATA)")


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_run_all_without_errors(notebooks, notebook: str) -> None:
    _skip_without_data(notebook)
    run = notebooks.get(notebook)
    assert run.error is None, f"{notebook}: {run.error}"
    lines = [f"{p['kind']} in {p['where']}: {p['text']}" for p in run.problems]
    if run.not_run:
        lines.append(f"code cells not run (Run All stopped): {run.not_run}")
    assert not lines, f"{notebook} in JupyterLab:\n  " + "\n  ".join(lines)


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_explorer_inventory(notebooks, notebook: str) -> None:
    _skip_without_data(notebook)
    run = notebooks.get(notebook)
    found = [[f"{c['kind']}:{c['label']}" for c in ex["controls"]] for ex in run.explorers]
    expected = INVENTORY.get(notebook)
    if expected is None:  # a notebook this suite does not know yet: Run All only
        pytest.skip(f"{notebook} has no entry in explorers.json (Run All tested only); "
                    f"JupyterLab shows: {json.dumps(found, ensure_ascii=False)}")
    assert found == expected, (
        f"{notebook}: explorers in JupyterLab differ from explorers.json "
        f"({run.describe_failure()}).\n  shown:    {json.dumps(found, ensure_ascii=False)}"
        f"\n  expected: {json.dumps(expected, ensure_ascii=False)}")


#: The review's screen: the summary must read cleanly in JupyterLab at this size.
REVIEW_VIEWPORT = {"width": 1280, "height": 800}
#: A width [px] at which every summary line of more than 70 characters must wrap (the
#: output's monospace is about 8 px a character).
NARROW_SUMMARY = 420


@pytest.mark.parametrize("notebook", [nb for nb in NOTEBOOKS if INVENTORY.get(nb)])
def test_explorer_summary_wraps_at_words(notebooks, notebook: str) -> None:
    """At 1280 x 800, the lines each explorer prints above its figure break only between
    words (JupyterLab's ``word-break: break-all`` for output text cut them inside a
    word), also when its text is narrowed to :data:`NARROW_SUMMARY` px so that long
    lines must wrap, and never run out of the output area."""
    _skip_without_data(notebook)
    run = notebooks.get(notebook)
    assert run.error is None, f"{notebook}: {run.error}"
    page = run.page.page
    size = page.viewport_size
    page.set_viewport_size(REVIEW_VIEWPORT)
    failures = []
    try:
        page.wait_for_timeout(300)  # JupyterLab lays the panels out again
        for ex in run.explorers:
            i = ex["index"]
            page.locator(f'[data-bt-explorer="{i}"] .widget-output').last \
                .scroll_into_view_if_needed()
            run.page.screenshot(i, "summary at 1280x800")
            for narrow in (None, NARROW_SUMMARY):
                pres = page.evaluate(lab.JS_SUMMARY_WRAP, [i, narrow])
                assert pres, f"{notebook} explorer {i}: no printed text in its output"
                for k, pre in enumerate(pres):
                    where = f"explorer {i} text {k}" + (f" at {narrow} px" if narrow else "")
                    if pre["splits"]:
                        failures.append(f"{where}: lines broken inside a word "
                                        f"({pre['wordBreak']}): {pre['splits'][:4]}")
                    if pre["scrollWidth"] > pre["clientWidth"] + 1:
                        failures.append(f"{where}: wider than its area "
                                        f"({pre['scrollWidth']} > {pre['clientWidth']} px)")
                    if narrow and pre["longest"] > NARROW_SUMMARY / 6 and not pre["wraps"]:
                        failures.append(f"{where}: a line of {pre['longest']} characters "
                                        "did not wrap (the check saw no line break)")
    finally:
        if size:
            page.set_viewport_size(size)
    assert not failures, f"{notebook}:\n  " + "\n  ".join(failures)


def _meaning_failures(notebook: str, explorer: int, kind: str, label: str, report) -> list[str]:
    """Summary lines that had to change with a move and did not (``changes`` in
    explorers.json)."""
    want = CHANGES.get(notebook, [{}] * (explorer + 1))[explorer].get(f"{kind}:{label}", {})
    out = []
    moves = [s for s in report.steps if s.action != "restore"]
    for i, step in enumerate(moves):
        name = step.action if kind == "slider" else ("first", "back")[min(i, 1)]
        keys = want.get(name, [])
        missing = step.summary_changed(keys) if step.value_changed else []
        if missing:
            out.append(f"{step.action} ({step.value_before} -> {step.value_after}): summary "
                       f"line(s) {missing} unchanged or missing; before "
                       f"{ {k: step.summary_before.get(k) for k in missing} }, after "
                       f"{ {k: step.summary_after.get(k) for k in missing} }")
    return out


def _exercise(notebooks, notebook: str, explorer: int, kind: str, label: str):
    run = notebooks.get(notebook)
    control = run.explorer_control(explorer, kind, label)
    if control is None:
        pytest.fail(f"{notebook}: explorer {explorer} has no {kind} {label!r} in JupyterLab "
                    f"({len(run.explorers)} explorers found; {run.describe_failure()})")
    if kind == "slider":
        report = run.page.exercise_slider(explorer, control)
    else:
        report = run.page.exercise_control(explorer, control)
    run.reports.append(report.as_dict())
    return report


@pytest.mark.parametrize(("notebook", "explorer", "kind", "label"), _controls({"slider"}))
def test_slider_changes_figure(notebooks, notebook: str, explorer: int, kind: str,
                               label: str) -> None:
    report = _exercise(notebooks, notebook, explorer, kind, label)
    ends = [s for s in report.steps if s.action in ("End", "Home")]
    assert any(s.value_changed for s in ends), f"{label!r}: neither End nor Home moved it"
    failures = report.failures(("End", "Home"))
    failures += _meaning_failures(notebook, explorer, kind, label, report)
    assert not failures, (f"{notebook} explorer {explorer}, slider {label!r}: the figure must "
                          "change at both ends:\n  " + "\n  ".join(failures)
                          + f"\n  (screenshots in {lab.SHOTS_DIR})")


@pytest.mark.parametrize(("notebook", "explorer", "kind", "label"), _controls(set()))
def test_control_changes_figure(notebooks, notebook: str, explorer: int, kind: str,
                                label: str) -> None:
    report = _exercise(notebooks, notebook, explorer, kind, label)
    assert report.steps, f"{kind} {label!r}: nothing to change"
    failures = report.failures() + _meaning_failures(notebook, explorer, kind, label, report)
    assert not failures, (f"{notebook} explorer {explorer}, {kind} {label!r}: the figure must "
                          "change with each setting:\n  " + "\n  ".join(failures)
                          + f"\n  (screenshots in {lab.SHOTS_DIR})")


EXERCISE = "exercises/ex1_derivative_filter"


@pytest.mark.skipif(not (lab.SOURCE_ROOT / "notebooks" / f"{EXERCISE}.ipynb").exists(),
                    reason="no exercise notebook")
@pytest.mark.uses_notebook(EXERCISE)
def test_exercise_runs_with_its_solution_hidden(notebooks) -> None:
    """One exercise as a student opens it: Run All works before any answer, the check
    says "not answered yet", and the solution cell shows no source until clicked."""
    run = notebooks.get(EXERCISE)
    assert run.error is None, run.error
    assert not run.problems, run.problems
    page = run.page.page
    hidden = page.evaluate("""() => Array.from(document.querySelectorAll('.jp-Notebook .jp-Cell'))
        .filter(c => c.querySelector('.jp-InputPlaceholder')).length""")
    assert hidden == 1, f"{hidden} cells with a hidden input (expected the solution only)"
    text = page.evaluate("() => document.querySelector('.jp-Notebook').innerText")
    assert "not answered yet" in text
    assert "answer = int(2 * 0.2 / 0.02 + 1)" not in text, "the solution is visible"
