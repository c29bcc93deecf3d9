"""The Voila dashboard and the offline HTML reports, in chromium.

* ``test_dashboard_slider_draws_a_new_figure``: ``voila
  notebooks/dashboard/leak_dashboard.ipynb`` (what ``make dashboard`` serves) on a
  free port; the page shows the explorer without an error; the leak-size slider
  moved to its end and the experiment switched to the small leak each give a new
  figure and change the summary lines (the first alarm time, the candidates).
* ``test_dashboard_fits_1280x800``: in a 1280 x 800 window the four controls and the
  figure (the four sensors in 2 x 2) lie within the viewport, unscrolled, and the figure
  is not scaled below 0.9 of its size; again after switching to the small leak.
* ``test_reports_render_equations_offline``: every notebook of ``notebooks/`` is
  converted to HTML exactly as ``transcend-lab reproduce`` does
  (``reports._write_html``; executing it is not needed for its markdown), then
  opened from ``file://`` with every other request aborted: the page shows MathML
  equations and no ``$...$`` TeX source remains in its visible text.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from . import lab

# the notebooks' Run All (test_notebooks_in_browser.py) starts first and runs meanwhile
pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.usefixtures("notebooks_ahead")]

DASHBOARD = lab.SOURCE_ROOT / "notebooks" / "dashboard" / "leak_dashboard.ipynb"


def _load_dashboard(ctx, page, voila):
    """The dashboard loaded in ``page`` until its figure shows; the page that has it.

    Voila runs the notebook before it answers; a lost kernel message (see
    reports.run_notebook) stalls it, seen twice in a row on a loaded machine: up to three
    loads, each in a new page (a new kernel).
    """
    from playwright.sync_api import TimeoutError as PWTimeout

    for attempt in (1, 2, 3):
        try:
            page.goto(voila.base + "/", wait_until="domcontentloaded", timeout=90_000)
            page.wait_for_selector(".widget-output img", timeout=90_000)
            return page
        except PWTimeout:
            if attempt == 3:
                raise AssertionError("the dashboard did not show its figure in three "
                                     "loads of 90 s:\n" + voila.log_tail()) from None
            page.close()
            page = ctx.new_page()
    return page

def _offline_page(browser):
    ctx = browser.new_context(viewport={"width": 1200, "height": 1000})
    page = ctx.new_page()
    blocked: list[str] = []

    def route(r):
        if r.request.url.startswith(("file:", "data:")):
            r.continue_()
        else:
            blocked.append(r.request.url)
            r.abort()

    page.route("**/*", route)
    return ctx, page, blocked


@pytest.fixture(scope="module")
def voila(tmp_path_factory):
    why = lab.playwright_missing()
    if why:
        pytest.skip(f"browser tests skipped: {why}")
    if not (lab.VENV_BIN / "voila").exists():
        pytest.skip("voila is not installed (the notebooks extra: make setup)")
    server = lab.VoilaServer(DASHBOARD, tmp_path_factory.mktemp("voila")).start()
    try:
        yield server
    finally:
        server.stop()


def _summary(page) -> dict[str, str]:
    text = page.evaluate("() => Array.from(document.querySelectorAll('.widget-output'))"
                         ".map(o => o.textContent).join('\\n')")
    return lab.parse_summary(text)


def _figure_src(page) -> str | None:
    return page.evaluate("() => { const i = document.querySelectorAll('.widget-output img');"
                         " return i.length ? i[i.length - 1].src : null; }")


def _wait_new_figure(page, old: str | None, timeout_s: float = 60) -> str:
    """The src of the new figure, once shown; the explorer prints its summary lines
    before it displays the figure (widgets.explorer.show_figure), so they are there."""
    page.wait_for_function(
        "(old) => { const i = document.querySelectorAll('.widget-output img');"
        " return i.length && i[i.length - 1].src !== old; }", arg=old,
        timeout=timeout_s * 1000, polling=50)
    return _figure_src(page)


def test_dashboard_slider_draws_a_new_figure(browser, voila) -> None:
    ctx = browser.new_context(viewport={"width": 1200, "height": 1200})
    page = ctx.new_page()
    try:
        page = _load_dashboard(ctx, page, voila)
        body = page.evaluate("() => document.body.innerText")
        assert lab.TRACEBACK not in body and lab.WIDGET_ERROR not in body, body[-2000:]
        src0, sum0 = _figure_src(page), _summary(page)
        assert sum0.get("candidates") == "Irad_out+, Rleak-", sum0
        lab.SHOTS_DIR.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(lab.SHOTS_DIR / "dashboard__01_start.png"), full_page=True)

        slider = page.locator(".widget-slider", has_text="leak size").locator(".noUi-handle")
        slider.first.focus()
        page.keyboard.press("Home")  # 0.25 x the 8 mm gate valve
        src1 = _wait_new_figure(page, src0)
        sum1 = _summary(page)
        assert src1 != src0
        assert sum1.get("alarm") != sum0.get("alarm"), (sum0, sum1)  # a smaller leak: later
        page.screenshot(path=str(lab.SHOTS_DIR / "dashboard__02_leak-size-Home.png"),
                        full_page=True)

        page.locator(".widget-toggle-button", has_text="small_leak").click()
        src2 = _wait_new_figure(page, src1)
        sum2 = _summary(page)
        assert src2 != src1
        assert sum2.get("candidates") != sum1.get("candidates"), (sum1, sum2)
        assert "Rleak-" in sum2["candidates"]
        page.screenshot(path=str(lab.SHOTS_DIR / "dashboard__03_small-leak.png"),
                        full_page=True)
    finally:
        ctx.close()


#: The review's screen, and the legibility floor: the figure is drawn at 100 dpi with
#: its smallest labels at 8 pt (11 px), so shown at >= 0.9 of its size they stay >= 10 px.
REVIEW_VIEWPORT = {"width": 1280, "height": 800}
MIN_FIGURE_SCALE = 0.9

_JS_LAYOUT = """() => {
  const box = e => { const b = e.getBoundingClientRect();
                     return {top: b.top, bottom: b.bottom, left: b.left, right: b.right}; };
  const imgs = document.querySelectorAll('.widget-output img');
  const img = imgs[imgs.length - 1];
  return {figure: img ? box(img) : null,
          scale: img && img.naturalWidth ? img.clientWidth / img.naturalWidth : null,
          controls: Array.from(document.querySelectorAll(
              '.widget-slider, .widget-toggle-buttons')).map(e => ({
                  label: e.textContent.trim().slice(0, 20), ...box(e)})),
          width: window.innerWidth, height: window.innerHeight};
}"""


def _layout_failures(page, what: str) -> list[str]:
    got = page.evaluate(_JS_LAYOUT)
    out = []
    fig = got["figure"]
    if fig is None:
        return [f"{what}: no figure"]
    # the four sensor panels are the figure (2 x 2): all of it in view, unscrolled
    if fig["top"] < 0 or fig["bottom"] > got["height"] or fig["right"] > got["width"]:
        out.append(f"{what}: the figure {fig} is not within the {got['width']} x "
                   f"{got['height']} viewport")
    if got["scale"] is not None and got["scale"] < MIN_FIGURE_SCALE:
        out.append(f"{what}: the figure is shown at {got['scale']:.2f} of its size "
                   f"(labels under 10 px)")
    if len(got["controls"]) != 4:
        out.append(f"{what}: {len(got['controls'])} controls found, expected 4")
    for c in got["controls"]:
        if c["top"] < 0 or c["bottom"] > got["height"]:
            out.append(f"{what}: the control {c['label']!r} is below the fold: {c}")
    return out


def test_dashboard_fits_1280x800(browser, voila) -> None:
    """At 1280 x 800 the dashboard shows its controls and all four sensor panels without
    scrolling (they were a column of panels, P1 and P2 below the fold), at a legible
    size, also after a knob changed the summary above the figure."""
    ctx = browser.new_context(viewport=REVIEW_VIEWPORT)
    page = ctx.new_page()
    try:
        page = _load_dashboard(ctx, page, voila)
        page.wait_for_timeout(500)  # the image laid out
        lab.SHOTS_DIR.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(lab.SHOTS_DIR / "dashboard__1280x800_start.png"))
        failures = _layout_failures(page, "large leak")
        src = _figure_src(page)
        page.locator(".widget-toggle-button", has_text="small_leak").click()
        _wait_new_figure(page, src)
        page.wait_for_timeout(500)
        page.screenshot(path=str(lab.SHOTS_DIR / "dashboard__1280x800_small-leak.png"))
        failures += _layout_failures(page, "small leak")
        assert not failures, "\n  ".join(["the dashboard at 1280 x 800:", *failures])
    finally:
        ctx.close()


_TEX = re.compile(r"\$[^$\n]{1,200}\$")


def test_reports_render_equations_offline(browser, tmp_path: Path) -> None:
    import nbformat

    from transcend_lab.lab import reports

    notebooks = sorted((lab.SOURCE_ROOT / "notebooks").glob("*.ipynb"))
    assert notebooks
    ctx, page, blocked = _offline_page(browser)
    try:
        for path in notebooks:
            out = tmp_path / f"{path.stem}.html"
            reports._write_html(nbformat.read(path, as_version=4), out, path.stem)
            page.goto(out.as_uri(), wait_until="load")
            text = page.evaluate("() => document.body.innerText")
            raw = _TEX.findall(text)
            n_math = page.evaluate("() => document.querySelectorAll('math').length")
            n_dollars_in_md = sum(
                len(_TEX.findall(re.sub(r"`[^`]*`", "", c.source)))
                for c in nbformat.read(path, as_version=4).cells if c.cell_type == "markdown")
            assert not raw, f"{path.name}: raw TeX visible offline: {raw[:5]}"
            if n_dollars_in_md:
                assert n_math >= n_dollars_in_md, (
                    f"{path.name}: {n_dollars_in_md} equations in the markdown, "
                    f"{n_math} MathML elements in the page")
        if notebooks:
            page.screenshot(path=str(lab.SHOTS_DIR / "report_offline_equations.png"))
    finally:
        ctx.close()
