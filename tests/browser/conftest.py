"""Real-browser tests of the notebooks: JupyterLab driven by Playwright and the system chromium.

Needs ``/usr/bin/chromium`` (``apt-get install -y --no-install-recommends chromium``)
and the ``playwright`` package in the venv (``.venv/bin/python -m pip install
playwright``; never ``playwright install``, the system chromium is used).  Without
them every test of this folder is skipped with the reason.

Run: ``make test-browser`` (``.venv/bin/python -m pytest tests/browser -q``); ``make test``
runs it too.  ``make setup`` installs playwright (the ``browser`` extra); ``.ci/run``
installs chromium when it is missing.

* One session-wide ``jupyter lab`` (from ``.venv/bin``) serves a temporary copy of
  ``notebooks/`` and ``data/`` (see :func:`lab.prepare_root`) with temporary settings;
  at the end every session is deleted through ``/api/sessions`` and the server and
  its kernels are stopped by PID.
* The tests of a notebook are run together (this file orders them): its page runs Run
  All once, then each explorer control is moved; the page and its kernel are closed
  when the next notebook starts.  Meanwhile the next notebook in that order is loaded
  and its Run All clicked as soon as its kernel is ready (``TRANSCEND_BROWSER_LOOKAHEAD``,
  default 1; 0: one notebook at a time, 2 measured no faster on 2 cores), and the
  first notebook and the long :data:`START_EARLY` ones start while the dashboard and
  report tests run: two kernels work while the browser waits for one.  On 2 cores
  this took the suite from 265 s to 180 s (``results.json`` has the timings).
* Timings per notebook (open, Run All, control moves, screenshots) and per move go
  into ``results.json``.
* Environment: ``TRANSCEND_BROWSER_REPORTS`` (screenshots and ``results.json``;
  default ``reports/browser/``), ``TRANSCEND_BROWSER_ROOT`` (serve another tree's
  notebooks and import its package, e.g. an export of HEAD), ``TRANSCEND_BROWSER_FULL=1``
  (full Monte-Carlo sizes instead of ``smoke = True``).
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path
from typing import Any

import pytest

from . import lab

HERE = Path(__file__).resolve().parent


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "browser: drives JupyterLab in a real browser (chromium + playwright)")
    config.addinivalue_line(
        "markers", "uses_notebook(stem): the test opens this notebook through the "
        "``notebooks`` fixture (so it is started ahead, like the parametrized ones)")


def _in_this_folder(item: pytest.Item) -> bool:
    return HERE in Path(str(item.path)).resolve().parents


def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config,
                                  items: list[pytest.Item]) -> None:
    # Under pytest-xdist (``make test`` runs two workers) every test of this folder goes
    # to one worker (``--dist loadgroup``): they share one JupyterLab, one browser and the
    # notebook order below.
    for it in items:
        if _in_this_folder(it):
            it.add_marker(pytest.mark.xdist_group("browser"))
    mine = [i for i, it in enumerate(items) if _in_this_folder(it)
            and hasattr(it, "callspec") and "notebook" in it.callspec.params]
    if not mine:
        return
    why = lab.playwright_missing()
    if why:
        skip = pytest.mark.skip(reason=f"browser tests skipped: {why}")
        for i in mine:
            items[i].add_marker(skip)
        return
    # Keep each notebook's tests together (one page, one Run All per notebook), in the
    # order the test functions are defined within a notebook.
    kinds = ("test_run_all", "test_explorer_inventory", "test_explorer_summary", "test_slider",
             "test_control")

    def key(it: pytest.Item) -> tuple[str, int]:
        name = getattr(it, "originalname", it.name)
        kind = next((k for k, p in enumerate(kinds) if name.startswith(p)), len(kinds))
        return it.callspec.params["notebook"], kind  # type: ignore[attr-defined]

    ordered = sorted((items[i] for i in mine), key=key)  # stable: parametrize order kept
    for i, it in zip(mine, ordered, strict=True):
        items[i] = it


@pytest.fixture(scope="session")
def lab_server(tmp_path_factory: pytest.TempPathFactory):
    """A ``jupyter lab`` serving a temporary copy of the notebooks (see :mod:`lab`)."""
    why = lab.playwright_missing()
    if why:
        pytest.skip(f"browser tests skipped: {why}")
    base = tmp_path_factory.mktemp("browser-lab")
    root = base / "root"
    lab.prepare_root(root)
    server = lab.LabServer(root, base / "work").start()
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="session")
def browser():
    """Playwright's chromium, the system build (``executable_path``), headless."""
    why = lab.playwright_missing()
    if why:
        pytest.skip(f"browser tests skipped: {why}")
    from playwright.sync_api import sync_playwright

    pw = sync_playwright().start()
    try:
        b = pw.chromium.launch(executable_path=lab.chromium_path(), args=lab.CHROMIUM_ARGS,
                               headless=True)
        try:
            yield b
        finally:
            b.close()
    finally:
        pw.stop()


class NotebookRun:
    """One notebook after Run All: its page, what went wrong, its explorers."""

    def __init__(self, page: lab.NotebookPage) -> None:
        self.page = page
        self.name = page.stem
        self.error: str | None = None  # the harness could not run it (timeout, ...)
        self.problems: list[dict[str, Any]] = []
        self.not_run: list[int] = []
        self.explorers: list[dict[str, Any]] = []
        self.seconds: dict[str, float] = {}
        self.reports: list[dict[str, Any]] = []
        self.t_load = time.monotonic()  # when its page started loading
        self.launched = False  # its kernel was awaited and Run All clicked (or failed)

    def explorer_control(self, explorer: int, kind: str, label: str) -> dict[str, Any] | None:
        if explorer >= len(self.explorers):
            return None
        return next((c for c in self.explorers[explorer]["controls"]
                     if c["kind"] == kind and c["label"] == label), None)

    def describe_failure(self) -> str:
        if self.error:
            return f"the notebook did not run in the browser: {self.error}"
        if self.problems:
            return "Run All reported: " + "; ".join(
                f"{p['kind']} in {p['where']}: {p['text']}" for p in self.problems)
        return "no Run All problem"


class NotebookRuns:
    """Opens each notebook and runs it; drives one notebook at a time.

    ``order`` is the sequence in which the tests will ask for the notebooks (see
    :func:`notebook_order`).  When a test first needs a notebook, the next one in
    ``order`` is loaded too (:data:`LOOKAHEAD`), and its Run All is clicked as soon as
    its kernel is ready (:meth:`tick`, called while this notebook waits for its
    kernel), so it runs while this one's explorers are exercised; the first test
    starts those of :data:`START_EARLY` as well.  A notebook's page and kernel are
    closed when the next notebook starts.  ``seconds["run_all"]`` runs from the click
    to the moment a test found Run All done (a notebook started ahead may have
    finished well before).
    """

    def __init__(self, browser: Any, server: lab.LabServer,
                 order: list[str] | None = None) -> None:
        self.browser = browser
        self.server = server
        self.order = list(order or [])
        self.current: NotebookRun | None = None
        self.pending: dict[str, NotebookRun] = {}  # loading, or Run All clicked
        self.done: dict[str, NotebookRun] = {}
        lab.SHOTS_DIR.mkdir(parents=True, exist_ok=True)
        for old in lab.SHOTS_DIR.glob("*__e*__*.png"):  # its own; the dashboard keeps its
            old.unlink()

    # ---- one notebook: load (returns at once), launch (kernel ready, Run All clicked),
    # ---- finish (Run All done)
    def _load(self, stem: str) -> NotebookRun:
        page = lab.NotebookPage(self.browser, self.server, f"{stem}.ipynb")
        run = NotebookRun(page)
        run.t_load = time.monotonic()
        try:
            page.open(wait=False)
        except Exception as exc:  # noqa: BLE001 - reported by the tests
            run.error = _describe(exc)
        return run

    def _launch(self, run: NotebookRun) -> None:
        if run.error is not None or run.launched:
            return
        run.launched = True
        try:
            run.page.wait_notebook_shown()
            run.page.wait_kernel_ready()
            run.seconds["open"] = round(time.monotonic() - run.t_load, 1)
            run.page.start_run_all()
        except Exception as exc:  # noqa: BLE001 - reported by the tests
            run.error = _describe(exc)

    def _finish(self, run: NotebookRun) -> None:
        self._launch(run)
        if run.error is None:
            run.page.idle = self.tick
            try:
                run.seconds["run_all"] = round(run.page.finish_run_all(), 1)
            except Exception as exc:  # noqa: BLE001 - reported by the tests
                run.error = _describe(exc)

    def tick(self) -> None:
        """Click Run All in every notebook loaded ahead whose kernel is ready (never
        waits for one that is not)."""
        for run in self.pending.values():
            if run.error is None and not run.launched:
                try:
                    ready = run.page.kernel_ready_now()
                except Exception:  # noqa: BLE001 - _launch reports it
                    ready = True
                if ready:
                    self._launch(run)

    def prefetch(self, after: str | None = None) -> None:
        """Load the notebooks that follow ``after`` in ``order``, up to
        :data:`LOOKAHEAD` of them beside the current one.  With None: the first ones and
        those of :data:`START_EARLY`, and their Run All is started before returning."""
        at = self.order.index(after) + 1 if after in self.order else 0
        stems = self.order[at:at + LOOKAHEAD]
        if after is None and LOOKAHEAD > 0:
            stems += [s for s in START_EARLY if s in self.order and s not in stems]
        new = [s for s in stems if s not in self.pending and s not in self.done
               and (self.current is None or self.current.name != s)]
        for stem in new:
            self.pending[stem] = self._load(stem)
        if after is None:
            for stem in new:
                self._launch(self.pending[stem])

    def get(self, stem: str) -> NotebookRun:
        if self.current is not None and self.current.name == stem:
            return self.current
        self.close_current()
        if not self.done and not self.pending and stem in self.order[:1]:
            self.prefetch()  # the first notebook: START_EARLY too
        run = self.pending.pop(stem, None) or self._load(stem)
        self.current = run
        self._launch(run)
        self.prefetch(after=stem)
        self._finish(run)
        if run.error is not None:  # a second, fresh page and kernel if the harness timed out
            first_error = run.error
            run.page.close()
            run = self._load(stem)
            self.current = run
            self._finish(run)
            run.error = run.error and f"{run.error} (attempt 2; attempt 1: {first_error})"
        page = run.page
        try:
            found = page.problems()
            run.problems, run.not_run = found["problems"], found["notRun"]
            run.explorers = page.explorers()
            for ex in run.explorers:
                page.screenshot(ex["index"], "after run all")
        except Exception as exc:  # noqa: BLE001
            run.error = run.error or f"{type(exc).__name__}: {exc}"
        return run

    def close_current(self) -> None:
        if self.current is not None:
            self.current.page.close()
            self.done[self.current.name] = self.current
            self.current = None

    def close_all(self) -> None:
        """Close the current page and any loaded ahead (their sessions and kernels)."""
        self.close_current()
        for stem, run in list(self.pending.items()):
            run.page.close()
            self.done.setdefault(stem, run)
        self.pending.clear()

    def results(self) -> dict[str, Any]:
        runs = dict(self.done)
        if self.current is not None:
            runs[self.current.name] = self.current
        return {name: {"error": r.error, "problems": r.problems, "cells_not_run": r.not_run,
                       "seconds": {**r.seconds, **{k: round(v, 1)
                                                   for k, v in r.page.timings.items()}},
                       "run_all_attempts": r.page.run_attempts,
                       "explorers": r.explorers, "controls": r.reports,
                       "console_errors": r.page.console_errors[:20]}
                for name, r in sorted(runs.items())}


#: How many notebooks run ahead of the one being tested (each has its own kernel).
LOOKAHEAD = int(os.environ.get("TRANSCEND_BROWSER_LOOKAHEAD", 1))
#: Notebooks whose Run All takes several times the others' (on 2 cores: 08 about 30 s,
#: the others 2-12 s), started with the first notebook so that they are done by their
#: turn instead of holding up the suite.
START_EARLY = ("08_fault_identification",)


def _describe(exc: BaseException) -> str:
    first = str(exc).splitlines()[0] if str(exc) else ""
    return f"{type(exc).__name__}: {first}"


def notebook_order(items: list[pytest.Item]) -> list[str]:
    """The notebooks the selected tests of this folder will open, in run order, without
    those a test skips (a skip mark, or benchmark files not in the data cache)."""
    order: list[str] = []
    for it in items:
        if not _in_this_folder(it) or it.get_closest_marker("skip") is not None \
                or any(m.args and m.args[0] is True for m in it.iter_markers("skipif")):
            continue
        params = getattr(it, "callspec", None)
        stem = params.params.get("notebook") if params is not None else None
        mark = it.get_closest_marker("uses_notebook")
        stem = stem or (mark.args[0] if mark is not None else None)
        if stem and stem not in order and not lab.skab_missing(stem):
            order.append(stem)
    return order


@pytest.fixture(scope="session")
def notebooks(request: pytest.FixtureRequest, browser: Any, lab_server: lab.LabServer):
    runs = NotebookRuns(browser, lab_server, notebook_order(request.session.items))
    try:
        yield runs
    finally:
        runs.close_all()
        lab.write_results({"source": str(lab.SOURCE_ROOT), "smoke": lab.SMOKE,
                           "chromium": lab.chromium_path(), "notebooks": runs.results()})


@pytest.fixture(scope="session")
def notebooks_ahead(request: pytest.FixtureRequest) -> None:
    """Start the first notebooks' Run All now, when notebook tests are selected, so their
    kernels run while other tests (the dashboard, the reports) use the browser."""
    if notebook_order(request.session.items):
        request.getfixturevalue("notebooks").prefetch()


def pytest_report_header(config: pytest.Config) -> list[str]:
    return [f"browser tests: chromium {shutil.which('chromium') or 'missing'}, "
            f"notebooks from {lab.SOURCE_ROOT}, smoke={lab.SMOKE}, shots in {lab.SHOTS_DIR}"]
