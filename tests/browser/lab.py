"""Drive JupyterLab in a real browser: a throw-away server, Run All, widget explorers.

Used by ``conftest.py`` and ``test_notebooks_in_browser.py`` in this folder.  Three parts:

* :func:`prepare_root` and :class:`LabServer` -- a temporary copy of ``notebooks/``
  (plus ``data/``), served by ``jupyter lab`` from the project's venv on
  127.0.0.1 with a random token and temporary settings (no news or update checks,
  no autosave, every cell attached to the DOM), stopped by PID with its kernels.
* :class:`NotebookPage` -- one notebook open in a Playwright page: wait for a
  connected idle kernel (the execution indicator says "idle" before the kernel is
  connected, and a Run All clicked then is lost, so the click is confirmed and
  retried), Run All Cells through the Run menu, wait for completion (idle and no
  ``[*]`` prompt), :meth:`~NotebookPage.problems` (tracebacks, "Error displaying
  widget", widgets stuck at "Loading widget...").
* Explorers: :meth:`NotebookPage.explorers` lists every ``.widget-interact`` and
  its controls; :meth:`NotebookPage.exercise_slider` moves a slider's handle to its
  end (focus + End) and start (Home), waits for the redraw (new output in the page,
  the kernel idle again, the new figure shown: DOM conditions, no fixed sleeps), reports
  whether the displayed figure (the last ``img`` of the explorer's
  ``.widget-output``) changed each time, then types the original value back into
  the readout.  Dropdowns, checkboxes and multiple selections get
  :meth:`NotebookPage.exercise_control`.  Screenshots of each explorer go into
  :data:`SHOTS_DIR`.

Nothing here imports Playwright at import time, so pytest's doctest collection
of this file works where Playwright is missing.
"""

from __future__ import annotations

import atexit
import dataclasses
import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
VENV_BIN = REPO / ".venv" / "bin"

#: The tree whose ``notebooks/`` and ``data/`` are served (default: this repository).
#: Another tree (e.g. ``git archive HEAD | tar -x -C /tmp/head``) is also put first on
#: the kernel's ``PYTHONPATH``, so its own ``transcend_lab`` is the one imported.
SOURCE_ROOT = Path(os.environ.get("TRANSCEND_BROWSER_ROOT", REPO)).resolve()
#: Screenshots and ``results.json``.
SHOTS_DIR = Path(os.environ.get("TRANSCEND_BROWSER_REPORTS", REPO / "reports" / "browser"))
#: Run the notebooks with ``smoke = True`` (small Monte-Carlo sizes, as the papermill
#: tests do); ``TRANSCEND_BROWSER_FULL=1`` runs them as a reader would in JupyterLab.
SMOKE = os.environ.get("TRANSCEND_BROWSER_FULL", "") in ("", "0")

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]

# Timeouts, seconds.  Measured here (2 cores): Lab ready 2-4 s, page to idle kernel
# 3-7 s, Run All 5-30 s, a redraw 0.2-4 s.  Each is several times the measured value.
SERVER_START_TIMEOUT = 60
KERNEL_READY_TIMEOUT = 60
RUN_ALL_START_TIMEOUT = 10  # Run All clicked, no cell queued after this: the click was lost
RUN_ALL_ATTEMPTS = 3
RUN_ALL_TIMEOUT = float(os.environ.get("TRANSCEND_BROWSER_RUN_TIMEOUT", 300))
WIDGETS_RENDER_TIMEOUT = 20
REDRAW_TIMEOUT = 60  # kernel busy after a knob moved
VALUE_CHANGE_TIMEOUT = 1.5  # the readout follows a key press at once
DISPLAY_SETTLE_TIMEOUT = 1.0  # kernel idle (REST) -> its figure in the page: measured < 0.2 s

TRACEBACK = "Traceback (most recent call last)"
WIDGET_ERROR = "Error displaying widget"
WIDGET_LOADING = "Loading widget..."

# Settings written into a temporary JUPYTERLAB_SETTINGS_DIR.
LAB_SETTINGS: dict[str, dict[str, Any]] = {
    "@jupyterlab/apputils-extension/notification": {"fetchNews": "false",
                                                    "checkForUpdates": False},
    # with autosave on, Run All writes the outputs into the .ipynb that was opened
    "@jupyterlab/docmanager-extension/plugin": {"autosave": False},
    # attach every cell to the DOM, so offscreen outputs render and can be read
    "@jupyterlab/notebook-extension/tracker": {"windowingMode": "none"},
}


# --------------------------------------------------------------------------- the server
def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def inject_parameters(nb: dict[str, Any], params: dict[str, Any]) -> None:
    """Insert a code cell tagged ``injected-parameters`` after the ``parameters`` cell.

    What papermill does for ``transcend-lab reproduce``; the notebook's own cells are
    untouched.

    >>> nb = {"cells": [{"cell_type": "code", "metadata": {"tags": ["parameters"]},
    ...                  "source": "seed = 0", "outputs": [], "execution_count": None}]}
    >>> inject_parameters(nb, {"smoke": True, "report_dir": "/tmp/r"})
    >>> nb["cells"][1]["source"]
    "# Parameters injected by tests/browser\\nsmoke = True\\nreport_dir = '/tmp/r'\\n"
    """
    lines = ["# Parameters injected by tests/browser"]
    lines += [f"{k} = {v!r}" for k, v in params.items()]
    cell = {"cell_type": "code", "execution_count": None, "id": "injected-parameters",
            "metadata": {"tags": ["injected-parameters"]}, "outputs": [],
            "source": "\n".join(lines) + "\n"}
    at = 0
    for i, c in enumerate(nb["cells"]):
        if "parameters" in c.get("metadata", {}).get("tags", []):
            at = i + 1
            break
    nb["cells"].insert(at, cell)


def prepare_root(dest: Path, source: Path = SOURCE_ROOT, smoke: bool = SMOKE) -> list[str]:
    """Copy ``source/notebooks/*.ipynb`` and ``source/data/`` into ``dest``.

    The normal runner (``reports.run_notebook``) runs a notebook with the project root
    as working directory; JupyterLab runs it in the notebook's folder, so ``data/`` is
    copied beside the notebooks to keep relative paths valid.  Each copy gets the
    parameters ``report_dir`` (a folder under ``dest/_reports``: ``open_report``
    resolves a relative ``report_dir`` against the package's root, so without this a
    browser run would write into the repository's ``reports/``) and ``smoke``.
    The exercises (``notebooks/exercises/``) go into ``dest/exercises/`` the same way.
    Returns the notebook file names (not the exercises).
    """
    dest.mkdir(parents=True, exist_ok=True)
    names = []
    for nb_path in sorted((source / "notebooks").glob("*.ipynb")):
        nb = json.loads(nb_path.read_text(encoding="utf-8"))
        inject_parameters(nb, {"smoke": bool(smoke),
                               "report_dir": str(dest / "_reports" / nb_path.stem)})
        (dest / nb_path.name).write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n",
                                         encoding="utf-8")
        names.append(nb_path.name)
    for nb_path in sorted((source / "notebooks" / "exercises").glob("*.ipynb")):
        nb = json.loads(nb_path.read_text(encoding="utf-8"))
        inject_parameters(nb, {"smoke": bool(smoke),
                               "report_dir": str(dest / "_reports" / "exercises" / nb_path.stem)})
        (dest / "exercises").mkdir(exist_ok=True)
        (dest / "exercises" / nb_path.name).write_text(
            json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    if (source / "data").is_dir():
        shutil.copytree(source / "data", dest / "data", dirs_exist_ok=True)
    return names


def _die_with_parent() -> None:
    """In the server's child process: SIGTERM it when the test process dies (Linux), so a
    killed pytest leaves no server; on SIGTERM the server shuts its kernels down."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except Exception:  # noqa: BLE001 - not Linux: teardown and atexit still stop it
        pass


class _Server:
    """A server process of the venv on 127.0.0.1: launched with its log in ``log_path``,
    polled until :meth:`_ready`, ended by PID with every process it left (its kernels)."""

    label = "server"
    proc: subprocess.Popen[bytes] | None = None
    log_path: Path

    def _ready(self) -> None:
        """Raise OSError/URLError while the server does not answer yet."""
        raise NotImplementedError

    def _before_stop(self) -> None:
        """Polite shutdown through the server's own API (nothing by default)."""

    def _launch(self, cmd: list[str], cwd: Path, env: dict[str, str]) -> None:
        log = self.log_path.open("wb")
        self.proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=log,
                                     stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                     start_new_session=True, preexec_fn=_die_with_parent)
        log.close()
        atexit.register(self.stop)  # also when pytest ends without running the teardown
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"{self.label} exited with {self.proc.returncode}:\n"
                                   + self.log_tail())
            try:
                self._ready()
                return
            except (OSError, urllib.error.URLError):
                time.sleep(0.2)
        self.stop()
        raise RuntimeError(f"{self.label} did not answer within {SERVER_START_TIMEOUT} s:\n"
                           + self.log_tail())

    def log_tail(self, n: int = 40) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return "(no log)"

    def stop(self) -> None:
        """:meth:`_before_stop`, then end the server by PID and any process it left by PID."""
        if self.proc is None:
            return
        children: list[Any] = []
        try:
            import psutil  # installed with ipykernel

            children = psutil.Process(self.proc.pid).children(recursive=True)
        except Exception:  # noqa: BLE001 - psutil missing or the server already gone
            pass
        if self.proc.poll() is None:
            self._before_stop()
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        for child in children:
            try:
                if child.is_running():
                    child.kill()
            except Exception:  # noqa: BLE001 - already ended
                pass
        self.proc = None


class LabServer(_Server):
    """``jupyter lab`` on 127.0.0.1:PORT serving ``root``; :meth:`stop` ends it and its kernels."""

    label = "jupyter lab"

    def __init__(self, root: Path, workdir: Path, source: Path = SOURCE_ROOT) -> None:
        self.root = root
        self.workdir = workdir
        self.source = source
        self.port = free_port()
        self.token = secrets.token_hex(24)
        self.base = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen[bytes] | None = None
        self.log_path = workdir / "jupyter-lab.log"

    # ---- process
    def _env(self) -> dict[str, str]:
        env = dict(os.environ)
        # an inherited Agg hides inline figures (reports.run_notebook drops it too)
        env.pop("MPLBACKEND", None)
        settings = self.workdir / "lab-settings"
        for plugin, values in LAB_SETTINGS.items():
            f = settings / f"{plugin}.jupyterlab-settings"
            f.parent.mkdir(parents=True, exist_ok=True)
            f.write_text(json.dumps(values))
        for var, sub in (("JUPYTERLAB_SETTINGS_DIR", "lab-settings"),
                         ("JUPYTERLAB_WORKSPACES_DIR", "lab-workspaces"),
                         ("JUPYTER_CONFIG_DIR", "jupyter-config"),
                         ("JUPYTER_RUNTIME_DIR", "jupyter-runtime"),
                         ("IPYTHONDIR", "ipython")):
            (self.workdir / sub).mkdir(parents=True, exist_ok=True)
            env[var] = str(self.workdir / sub)
        env["TRANSCEND_REPORTS"] = str(self.root / "_reports")
        if self.source != REPO:
            env["PYTHONPATH"] = os.pathsep.join(
                [str(self.source)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
        return env

    def start(self) -> LabServer:
        cmd = [str(VENV_BIN / "jupyter-lab"), "--no-browser", "--ip=127.0.0.1",
               f"--port={self.port}", "--port-retries=0",
               f"--IdentityProvider.token={self.token}",
               f"--ServerApp.root_dir={self.root}",
               "--ServerApp.terminals_enabled=False",
               # the settings already stop the page from asking; this stops the server too
               "--LabApp.news_url=None",
               "--LabApp.check_for_updates_class="
               "jupyterlab.handlers.announcements.NeverCheckForUpdate"]
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            cmd.append("--allow-root")
        self.workdir.mkdir(parents=True, exist_ok=True)
        self._launch(cmd, self.root, self._env())
        return self

    def _ready(self) -> None:
        self.api("GET", "/api/status")
        self.api("GET", "/lab")  # the page itself is served

    def _before_stop(self) -> None:
        """Delete every session and kernel through the REST API."""
        for path in ("/api/sessions", "/api/kernels"):
            try:
                for item in self.api("GET", path):
                    self.api("DELETE", f"{path}/{item['id']}")
            except (OSError, urllib.error.URLError, ValueError):
                pass

    # ---- REST
    def api(self, method: str, path: str, body: Any = None, timeout: float = 10) -> Any:
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(req, timeout=timeout) as r:
            raw = r.read()
        if not raw or not r.headers.get("Content-Type", "").startswith("application/json"):
            return raw.decode(errors="replace")
        return json.loads(raw)

    def session(self, name: str) -> dict[str, Any] | None:
        for s in self.api("GET", "/api/sessions"):
            if s.get("path") == name or s.get("path", "").endswith("/" + name):
                return s
        return None

    def delete_session(self, name: str) -> None:
        s = self.session(name)
        if s is not None:
            self.api("DELETE", f"/api/sessions/{s['id']}")

    def kernel(self, kernel_id: str) -> dict[str, Any]:
        return self.api("GET", f"/api/kernels/{kernel_id}")

    def url(self, name: str) -> str:
        # ?reset: start from an empty workspace, so no other notebook is reopened
        return f"{self.base}/lab/tree/{name}?reset&token={self.token}"


# --------------------------------------------------------------------------- results
@dataclass
class Step:
    """One move of a knob: the value before and after, and what the figure did."""

    action: str  # "End", "Home", "restore", "option 'x'", "toggle", ...
    value_before: str | None
    value_after: str | None
    value_changed: bool
    kernel_ran: bool = False
    kernel_seconds: float | None = None  # from the change to the kernel idle again (REST)
    seconds: float | None = None  # the whole step, from the change to the figure read back
    figure_before: str | None = None  # a short digest of the img src (None: no figure shown)
    figure_after: str | None = None
    redrawn: bool = False  # a new output node appeared in the explorer's output
    traceback: str | None = None  # the error shown in the explorer's output
    #: the ``key: value`` lines the explorer printed above its figure
    #: (``transcend_lab.lab.widgets.explorer``), before and after the move
    summary_before: dict[str, str] = field(default_factory=dict)
    summary_after: dict[str, str] = field(default_factory=dict)

    def summary_changed(self, keys: list[str]) -> list[str]:
        """The ``keys`` whose summary line is missing or did not change."""
        return [k for k in keys if k not in self.summary_after
                or self.summary_after.get(k) == self.summary_before.get(k)]

    @property
    def figure_changed(self) -> bool:
        return self.figure_after is not None and self.figure_after != self.figure_before

    def verdict(self) -> str:
        if not self.value_changed:
            return "value did not change (already there)"
        if self.traceback:
            return f"error in the explorer: {self.traceback}"
        if not self.kernel_ran:
            return "the kernel never ran (the change was not sent)"
        if self.figure_after is None:
            return "no figure displayed"
        if self.figure_changed:
            return "figure changed"
        if self.redrawn:
            return "redrawn, byte-identical figure"
        return "figure not redrawn"

    def ok(self) -> bool:
        return not self.value_changed or (self.figure_changed and not self.traceback)


@dataclass
class ControlReport:
    notebook: str
    explorer: int
    kind: str
    label: str
    steps: list[Step] = field(default_factory=list)
    screenshots: list[str] = field(default_factory=list)

    def failures(self, actions: tuple[str, ...] | None = None) -> list[str]:
        return [f"{s.action} ({s.value_before} -> {s.value_after}): {s.verdict()}"
                for s in self.steps
                if (actions is None or s.action in actions) and not s.ok()]

    def summary(self) -> str:
        return "; ".join(f"{s.action} {s.value_before}->{s.value_after}: {s.verdict()}"
                         for s in self.steps)

    def as_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        for s, step in zip(d["steps"], self.steps, strict=True):
            s["figure_changed"] = step.figure_changed
            s["verdict"] = step.verdict()
        return d


def _digest(src: str | None) -> str | None:
    if src is None:
        return None
    import hashlib

    return hashlib.sha1(src.encode()).hexdigest()[:12]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-")[:40] or "control"


# --------------------------------------------------------------------------- page scripts
_JS_KERNEL_READY = r"""() => {
  const item = Array.from(document.querySelectorAll('.jp-StatusBar-TextItem'))
      .find(e => (e.getAttribute('title') || '').startsWith('Change kernel'));
  const ind = document.querySelector('.jp-NotebookPanel .jp-Notebook-ExecutionIndicator');
  if (!item || !ind) return false;
  const text = item.textContent.trim();
  return !text.startsWith('No Kernel') && /\|\s*Idle$/.test(text) && ind.dataset.status === 'idle';
}"""

_JS_STARTED = r"""() => Array.from(document.querySelectorAll('.jp-Notebook .jp-InputPrompt'))
    .some(e => /\[(\*|\d+)\]/.test(e.textContent))"""

_JS_DONE = r"""() => {
  const ind = document.querySelector('.jp-NotebookPanel .jp-Notebook-ExecutionIndicator');
  return ind && ind.dataset.status === 'idle' &&
    !Array.from(document.querySelectorAll('.jp-Notebook .jp-InputPrompt'))
      .some(e => e.textContent.includes('[*]'));
}"""

_JS_PROBLEMS = r"""([tb, err, loading]) => {
  const cells = Array.from(document.querySelectorAll('.jp-Notebook .jp-Cell'));
  const out = [];
  let code = 0, notRun = [], stoppedAt = null;
  cells.forEach((cell, i) => {
    if (!cell.classList.contains('jp-CodeCell')) return;
    code += 1;
    const prompt = (cell.querySelector('.jp-InputPrompt') || {}).textContent || '';
    if (!/\[\d+\]/.test(prompt)) notRun.push(i);
    for (const o of cell.querySelectorAll('.jp-OutputArea-output')) {
      const t = o.textContent || '';
      const where = `cell ${i} ${prompt.trim()}`;
      if (t.includes(tb)) {
        const lines = t.trim().split('\n').map(s => s.trim()).filter(Boolean);
        out.push({kind: 'traceback', where, text: lines.slice(-3).join(' | ').slice(0, 600)});
        if (stoppedAt === null) stoppedAt = i;
      }
      if (t.includes(err)) out.push({kind: 'widget error', where, text: t.trim().slice(0, 300)});
      if (t.includes(loading))
        out.push({kind: 'widget stuck loading', where, text: t.trim().slice(0, 100)});
    }
  });
  return {problems: out, codeCells: code, notRun};
}"""

_JS_EXPLORERS = r"""() => {
  const cells = Array.from(document.querySelectorAll('.jp-Notebook .jp-Cell'));
  const label = el => ((el.querySelector(':scope > .widget-label') || {}).textContent || '')
      .replace(/\u200b/g, '').trim();
  return Array.from(document.querySelectorAll('.jp-Notebook .widget-interact')).map((w, i) => {
    w.dataset.btExplorer = String(i);
    const controls = [];
    const kinds = [['slider', '.widget-slider'], ['dropdown', '.widget-dropdown'],
                   ['checkbox', '.widget-checkbox'], ['select-multiple', '.widget-select-multiple'],
                   ['select', '.widget-select:not(.widget-select-multiple)'],
                   ['toggle-buttons', '.widget-toggle-buttons'], ['text', '.widget-text']];
    const seen = new Set();
    for (const el of w.querySelectorAll('.jupyter-widgets')) {
      if (el.closest('.widget-output')) continue;
      const k = kinds.find(([, sel]) => el.matches(sel));
      if (!k || seen.has(el)) continue;
      seen.add(el);
      let lab = label(el);
      if (k[0] === 'checkbox') lab = (el.textContent || '').replace(/\u200b/g, '').trim();
      const id = `e${i}-c${controls.length}`;
      el.dataset.btControl = id;
      const handles = el.querySelectorAll('.noUi-handle').length;
      const readout = (el.querySelector('.widget-readout') || {}).textContent;
      controls.push({id, kind: k[0], label: lab, handles,
                     readout: readout === undefined ? null : readout.trim()});
    }
    const cell = w.closest('.jp-Cell');
    return {index: i, cell: cells.indexOf(cell), controls};
  });
}"""

_JS_FIGURE = r"""(i) => {
  const w = document.querySelector(`[data-bt-explorer="${i}"]`);
  if (!w) return {src: null, fresh: false, text: '', missing: true};
  const outs = w.querySelectorAll('.widget-output');
  const o = outs[outs.length - 1];
  const imgs = o ? o.querySelectorAll('img') : [];
  const img = imgs.length ? imgs[imgs.length - 1] : null;
  const text = o ? (o.textContent || '') : '';
  return {src: img ? img.src : null, fresh: !!img && !img.dataset.btSeen, text, missing: false};
}"""

_JS_MARK = r"""(i) => {
  const w = document.querySelector(`[data-bt-explorer="${i}"]`);
  if (!w) return;
  for (const img of w.querySelectorAll('.widget-output img')) img.dataset.btSeen = '1';
  for (const o of w.querySelectorAll('.widget-output .jp-OutputArea-output'))
    o.dataset.btSeen = '1';
}"""

_JS_OUTPUT_NODES_FRESH = r"""(i) => {
  const w = document.querySelector(`[data-bt-explorer="${i}"]`);
  if (!w) return false;
  return Array.from(w.querySelectorAll('.widget-output .jp-OutputArea-output'))
      .some(o => !o.dataset.btSeen);
}"""

_JS_VALUE = r"""(id) => {
  const el = document.querySelector(`[data-bt-control="${id}"]`);
  if (!el) return null;
  const r = el.querySelector('.widget-readout');
  if (r) return r.textContent.trim();
  const cb = el.querySelector('input[type=checkbox]');
  if (cb) return String(cb.checked);
  const sel = el.querySelector('select');
  if (sel) return Array.from(sel.selectedOptions).map(o => o.textContent).join(',');
  return null;
}"""


_JS_VALUE_CHANGED = "([id, before]) => (" + _JS_VALUE + ")(id) !== before"

# An explorer's output area has new nodes (the kernel ran the change) and the kernel
# indicator is idle (it goes busy before the first output of a run and idle after its
# last one), or the explorer is gone.
_JS_OUTPUT_SETTLED = r"""(i) => {
  const w = document.querySelector(`[data-bt-explorer="${i}"]`);
  const ind = document.querySelector('.jp-NotebookPanel .jp-Notebook-ExecutionIndicator');
  if (!w) return true;
  const fresh = Array.from(w.querySelectorAll('.widget-output .jp-OutputArea-output'))
      .some(o => !o.dataset.btSeen);
  return fresh && !!ind && ind.dataset.status === 'idle';
}"""

# The explorer shows a figure drawn after the last _JS_MARK.
_JS_FIGURE_FRESH = "(i) => { const f = (" + _JS_FIGURE + ")(i); return f.missing || f.fresh; }"


# Where the lines of an explorer's printed text (its output's ``pre``) break inside a
# word: a line box ends between two letters or digits although the text has no newline
# there (JupyterLab's ``word-break: break-all`` does that; breaks at spaces and after
# punctuation are fine).  With ``narrow``, the ``pre`` is first made that many px wide,
# so that lines must wrap, and restored after.  Returns one entry per ``pre``.
JS_SUMMARY_WRAP = r"""([i, narrow]) => {
  const w = document.querySelector(`[data-bt-explorer="${i}"]`);
  if (!w) return null;
  const word = /[\p{L}\p{N}_]/u;
  const out = [];
  for (const pre of w.querySelectorAll('.widget-output .jp-OutputArea-output pre')) {
    const old = pre.style.maxWidth;
    if (narrow) pre.style.maxWidth = `${narrow}px`;
    const chars = [];
    const walker = document.createTreeWalker(pre, NodeFilter.SHOW_TEXT);
    while (walker.nextNode()) {
      const n = walker.currentNode;
      for (let k = 0; k < n.data.length; k++) chars.push([n, k]);
    }
    const text = chars.map(([n, k]) => n.data[k]).join('');
    const range = document.createRange();
    const splits = [];
    let prevTop = null, prev = null, wraps = 0;
    chars.forEach(([n, k], j) => {
      const ch = n.data[k];
      if (ch === '\n') { prevTop = null; prev = ch; return; }
      range.setStart(n, k); range.setEnd(n, k + 1);
      const rects = range.getClientRects();
      if (!rects.length) return;
      const top = rects[0].top;
      if (prevTop !== null && top > prevTop + 2) {
        wraps += 1;
        if (word.test(prev) && word.test(ch))
          splits.push(text.slice(Math.max(0, j - 20), j) + '|' + text.slice(j, j + 20));
      }
      prevTop = top; prev = ch;
    });
    const cs = getComputedStyle(pre);
    const longest = Math.max(0, ...text.split('\n').map(l => l.length));
    out.push({splits, wraps, longest, wordBreak: cs.wordBreak, whiteSpace: cs.whiteSpace,
              scrollWidth: pre.scrollWidth, clientWidth: pre.clientWidth});
    pre.style.maxWidth = old;
  }
  return out;
}"""


_SUMMARY_LINE = re.compile(r"^([a-z][a-z ]{0,30}): (.+)$")


def parse_summary(text: str) -> dict[str, str]:
    """The ``key: value`` lines an explorer prints above its figure.

    >>> parse_summary("alarm: first at 10.02 s\\ncandidates: Rleak-\\n<Figure>")
    {'alarm': 'first at 10.02 s', 'candidates': 'Rleak-'}
    """
    out: dict[str, str] = {}
    for line in text.splitlines():
        m = _SUMMARY_LINE.match(line.strip())
        if m:
            out[m.group(1)] = m.group(2).strip()
    return out


def _traceback_summary(text: str) -> str | None:
    if TRACEBACK not in text:
        return None
    lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
    return lines[-1][:400]  # the exception line


# --------------------------------------------------------------------------- one notebook
class NotebookPage:
    """One notebook open in its own browser context."""

    def __init__(self, browser: Any, server: LabServer, name: str,
                 shots_dir: Path = SHOTS_DIR) -> None:
        self.server = server
        self.name = name
        self.stem = Path(name).stem
        self.shots_dir = shots_dir
        self.context = browser.new_context(viewport={"width": 1400, "height": 1200})
        self.page = self.context.new_page()
        self.page.set_default_timeout(30_000)
        self.console_errors: list[str] = []
        self.page.on("console", lambda m: self.console_errors.append(m.text)
                     if m.type == "error" else None)
        self.kernel_id: str | None = None
        self.run_seconds: float | None = None
        self.run_attempts = 0
        self._run_started: float | None = None
        #: called while this page waits for its kernel (Run All, a redraw), so the caller
        #: can meanwhile drive other pages (start their Run All)
        self.idle: Callable[[], None] | None = None
        #: wall seconds spent per phase on this page ("steps", "screenshots")
        self.timings: dict[str, float] = {"steps": 0.0, "screenshots": 0.0}
        self._shot = 0

    # ---- open, run
    def open(self, wait: bool = True) -> NotebookPage:
        """Load the notebook in JupyterLab; with ``wait``, until the notebook is shown
        (else the browser goes on loading it while the caller drives another page)."""
        self.page.goto(self.server.url(self.name), wait_until="domcontentloaded")
        if wait:
            self.wait_notebook_shown()
        return self

    def wait_notebook_shown(self) -> None:
        self.page.wait_for_selector(".jp-NotebookPanel .jp-Notebook", timeout=60_000)

    def kernel_ready_now(self) -> bool:
        """Whether :meth:`wait_kernel_ready` would return at once (checks, never waits)."""
        if not self.page.evaluate(_JS_KERNEL_READY):
            return False
        s = self.server.session(self.name)
        return bool(s and s["kernel"].get("connections", 0) >= 1
                    and s["kernel"].get("execution_state") == "idle")

    def wait_kernel_ready(self, timeout: float = KERNEL_READY_TIMEOUT) -> str:
        """A connected, idle kernel: the status bar's kernel item says Idle (not "No
        Kernel | Initializing"), the execution indicator is idle, and the server sees
        the page's websocket on the notebook's kernel."""
        deadline = time.monotonic() + timeout
        self.page.wait_for_function(_JS_KERNEL_READY, timeout=timeout * 1000, polling=100)
        while time.monotonic() < deadline:
            s = self.server.session(self.name)
            if s and s["kernel"].get("connections", 0) >= 1 \
                    and s["kernel"].get("execution_state") == "idle":
                self.kernel_id = s["kernel"]["id"]
                return self.kernel_id
            time.sleep(0.1)
        raise TimeoutError(f"{self.name}: no connected idle kernel after {timeout} s")

    def _click_run_all(self) -> None:
        page = self.page
        page.keyboard.press("Escape")
        page.locator(".jp-NotebookPanel .jp-Notebook").first.click(position={"x": 5, "y": 5})
        page.locator(".lm-MenuBar-item", has_text=re.compile(r"^Run$")).click()
        page.locator(".lm-Menu-item[data-command='runmenu:run-all']").click()

    def start_run_all(self) -> None:
        """Click Run All Cells and return once a cell is queued; retried when none is (the
        click raced the kernel).  :meth:`finish_run_all` waits for the end, so another
        page can be driven meanwhile."""
        from playwright.sync_api import TimeoutError as PWTimeout

        for attempt in range(1, RUN_ALL_ATTEMPTS + 1):
            self.run_attempts = attempt
            self.wait_kernel_ready()
            self._run_started = time.monotonic()
            self._click_run_all()
            try:
                self.page.wait_for_function(_JS_STARTED, timeout=RUN_ALL_START_TIMEOUT * 1000,
                                            polling=100)
                return
            except PWTimeout:
                if attempt == RUN_ALL_ATTEMPTS:
                    raise TimeoutError(f"{self.name}: Run All never started "
                                       f"({RUN_ALL_ATTEMPTS} attempts)") from None

    def finish_run_all(self, timeout: float = RUN_ALL_TIMEOUT) -> float:
        """Wait until the Run All begun by :meth:`start_run_all` is done and its widgets
        are rendered, calling :attr:`idle` about every half second meanwhile.  Returns
        the seconds from the click to completion."""
        from playwright.sync_api import TimeoutError as PWTimeout

        assert self._run_started is not None, "start_run_all first"
        deadline = time.monotonic() + timeout
        while True:
            try:
                self.page.wait_for_function(_JS_DONE, timeout=500 if self.idle else timeout * 1000,
                                            polling=100)
                break
            except PWTimeout:
                if self.idle is None or time.monotonic() > deadline:
                    raise
                self.idle()
        self.run_seconds = time.monotonic() - self._run_started
        self.wait_widgets_rendered()
        return self.run_seconds

    def run_all(self, timeout: float = RUN_ALL_TIMEOUT) -> float:
        """Run All Cells and wait for completion (:meth:`start_run_all`, then
        :meth:`finish_run_all`).  Returns the seconds from the click to completion."""
        self.start_run_all()
        return self.finish_run_all(timeout)

    def wait_widgets_rendered(self, timeout: float = WIDGETS_RENDER_TIMEOUT) -> bool:
        """Wait until no output says "Loading widget..."; False if some still does."""
        from playwright.sync_api import TimeoutError as PWTimeout

        try:
            self.page.wait_for_function(
                "(t) => !Array.from(document.querySelectorAll("
                "'.jp-Notebook .jp-OutputArea-output'))"
                ".some(o => (o.textContent || '').includes(t))", arg=WIDGET_LOADING,
                timeout=timeout * 1000, polling=250)
            return True
        except PWTimeout:
            return False

    def problems(self) -> dict[str, Any]:
        """``{"problems": [{kind, where, text}], "codeCells": n, "notRun": [cell indexes]}``."""
        return self.page.evaluate(_JS_PROBLEMS, [TRACEBACK, WIDGET_ERROR, WIDGET_LOADING])

    # ---- explorers
    def explorers(self) -> list[dict[str, Any]]:
        """Every ``.widget-interact`` with its controls (tags them for later look-ups)."""
        return self.page.evaluate(_JS_EXPLORERS)

    def screenshot(self, explorer: int, what: str) -> str | None:
        self.shots_dir.mkdir(parents=True, exist_ok=True)
        self._shot += 1
        path = self.shots_dir / f"{self.stem}__e{explorer}__{self._shot:02d}_{_slug(what)}.png"
        t0 = time.monotonic()
        try:
            self.page.locator(f'[data-bt-explorer="{explorer}"]').screenshot(
                path=str(path), timeout=10_000, animations="disabled")
        except Exception:  # noqa: BLE001 - a screenshot is evidence, never the verdict
            return None
        finally:
            self.timings["screenshots"] += time.monotonic() - t0
        return str(path.relative_to(self.shots_dir))

    def _figure(self, explorer: int) -> dict[str, Any]:
        return self.page.evaluate(_JS_FIGURE, explorer)

    def _value(self, control_id: str) -> str | None:
        return self.page.evaluate(_JS_VALUE, control_id)

    def _wait_js(self, script: str, arg: Any, timeout: float, polling: int = 50) -> bool:
        """Wait until ``script(arg)`` is truthy in the page; False after ``timeout`` s."""
        from playwright.sync_api import TimeoutError as PWTimeout

        try:
            self.page.wait_for_function(script, arg=arg, timeout=timeout * 1000,
                                        polling=polling)
            return True
        except PWTimeout:
            return False

    def _wait_value_change(self, control_id: str, before: str | None) -> str | None:
        """The control's value once it differs from ``before`` (or after
        :data:`VALUE_CHANGE_TIMEOUT`, unchanged)."""
        self._wait_js(_JS_VALUE_CHANGED, [control_id, before], VALUE_CHANGE_TIMEOUT, polling=20)
        return self._value(control_id)

    def _last_activity(self) -> str | None:
        assert self.kernel_id is not None
        return self.server.kernel(self.kernel_id).get("last_activity")

    def _step(self, explorer: int, control_id: str, action: str, do: Any) -> Step:
        """Do one change of a control and wait for the explorer to settle."""
        t0 = time.monotonic()
        step = self._do_step(explorer, control_id, action, do)
        step.seconds = round(time.monotonic() - t0, 2)
        self.timings["steps"] += step.seconds
        return step

    def _do_step(self, explorer: int, control_id: str, action: str, do: Any) -> Step:
        before_value = self._value(control_id)
        fig = self._figure(explorer)
        self.page.evaluate(_JS_MARK, explorer)
        activity = self._last_activity()
        do()
        # 1. the control shows the new value at once (else nothing was sent)
        value = self._wait_value_change(control_id, before_value)
        step = Step(action, before_value, value, value != before_value,
                    figure_before=_digest(fig["src"]),
                    summary_before=parse_summary(fig["text"]))
        if not step.value_changed:
            step.figure_after = step.figure_before
            return step
        t0 = time.monotonic()
        if self.idle is not None:  # the kernel is busy with the change
            self.idle()
        # 2. new output in the explorer and the page's kernel indicator idle again
        self._wait_js(_JS_OUTPUT_SETTLED, explorer, REDRAW_TIMEOUT)
        # 3. the kernel did receive the change and is idle (REST: iopub activity)
        while True:
            k = self.server.kernel(self.kernel_id)  # type: ignore[arg-type]
            if k.get("last_activity") != activity and k.get("execution_state") == "idle":
                step.kernel_ran = True
                step.kernel_seconds = round(time.monotonic() - t0, 2)
                break
            if time.monotonic() - t0 > REDRAW_TIMEOUT:
                break
            time.sleep(0.05)
        # 4. the new figure is in the page (an img follows the summary text it prints)
        self._wait_js(_JS_FIGURE_FRESH, explorer, DISPLAY_SETTLE_TIMEOUT)
        now = self._figure(explorer)
        fresh_nodes = self.page.evaluate(_JS_OUTPUT_NODES_FRESH, explorer)
        step.redrawn = bool(now["fresh"] or fresh_nodes)
        step.figure_after = _digest(now["src"])
        step.traceback = _traceback_summary(now["text"])
        step.summary_after = parse_summary(now["text"])
        return step

    def exercise_slider(self, explorer: int, control: dict[str, Any]) -> ControlReport:
        """End, then Home, then type the original value back into the readout."""
        cid = control["id"]
        rep = ControlReport(self.stem, explorer, control["kind"], control["label"])
        el = self.page.locator(f'[data-bt-control="{cid}"]')
        handle = el.locator(".noUi-handle").first
        original = self._value(cid)

        def press(key: str) -> Any:
            def do() -> None:
                handle.focus()
                self.page.keyboard.press(key)
            return do

        for key in ("End", "Home"):
            rep.steps.append(self._step(explorer, cid, key, press(key)))
            rep.screenshots.append(self.screenshot(explorer, f"{control['label']} {key}") or "")
        if original is not None and self._value(cid) != original:
            readout = el.locator(".widget-readout").first

            def restore() -> None:
                readout.evaluate("e => { e.focus(); window.getSelection().selectAllChildren(e); }")
                self.page.keyboard.type(original)
                self.page.keyboard.press("Enter")
            rep.steps.append(self._step(explorer, cid, "restore", restore))
        return rep

    def exercise_control(self, explorer: int, control: dict[str, Any]) -> ControlReport:
        """A dropdown: another option, then the original one; a checkbox: toggle twice;
        a multiple selection: drop the last selected item, then select them all again."""
        cid, kind = control["id"], control["kind"]
        rep = ControlReport(self.stem, explorer, kind, control["label"])
        el = self.page.locator(f'[data-bt-control="{cid}"]')
        if kind in ("dropdown", "select", "select-multiple"):
            sel = el.locator("select").first
            options = sel.evaluate("s => Array.from(s.options).map(o => o.value)")
            chosen = sel.evaluate("s => Array.from(s.selectedOptions).map(o => o.value)")
            if kind == "select-multiple":
                if len(chosen) > 1:
                    first: list[str] = chosen[:-1]
                else:
                    first = [o for o in options if o not in chosen][:1] + chosen
                plan = [(f"select {first}", first), (f"select {chosen}", chosen)]
            else:
                other = next((o for o in reversed(options) if o not in chosen), None)
                plan = [] if other is None else [(f"option {other!r}", [other]),
                                                  (f"option {chosen[0]!r}", chosen)]
            for action, values in plan:
                rep.steps.append(self._step(explorer, cid, action,
                                            lambda v=values: sel.select_option(value=v)))
                rep.screenshots.append(self.screenshot(explorer, f"{control['label']} {action}")
                                       or "")
        elif kind == "checkbox":
            box = el.locator("input[type=checkbox]").first
            for action in ("toggle", "toggle back"):
                rep.steps.append(self._step(explorer, cid, action, box.click))
                rep.screenshots.append(self.screenshot(explorer, f"{control['label']} {action}")
                                       or "")
        return rep

    # ---- close
    def close(self) -> None:
        """Delete the notebook's session (its kernel outlives the page), close the page."""
        try:
            self.server.delete_session(self.name)
        except (OSError, urllib.error.URLError):
            pass
        try:
            self.context.close()
        except Exception:  # noqa: BLE001 - the browser may already be gone
            pass


def write_results(results: dict[str, Any], shots_dir: Path = SHOTS_DIR) -> Path:
    shots_dir.mkdir(parents=True, exist_ok=True)
    path = shots_dir / "results.json"
    path.write_text(json.dumps(results, indent=1, ensure_ascii=False, default=str) + "\n",
                    encoding="utf-8")
    return path


def chromium_path() -> str | None:
    """The system chromium, or None."""
    for cand in ("/usr/bin/chromium", shutil.which("chromium"), shutil.which("chromium-browser")):
        if cand and Path(cand).exists():
            return cand
    return None


def skab_missing(stem: str) -> list[str]:
    """The benchmark (SKAB) files notebook ``stem`` needs that are not in the data cache
    (``transcend_lab.datasets.missing_for_notebook``); [] for the other notebooks."""
    from transcend_lab import datasets

    return datasets.missing_for_notebook(SOURCE_ROOT / "notebooks" / f"{stem}.ipynb")


def playwright_missing() -> str | None:
    """Why the browser suite cannot run here, or None."""
    reasons = []
    if chromium_path() is None:
        reasons.append("no system chromium (/usr/bin/chromium): "
                       "apt-get install -y --no-install-recommends chromium")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        reasons.append(f"the playwright package is missing: {sys.executable} -m pip install "
                       "playwright (never `playwright install`: the system chromium is used)")
    if not (VENV_BIN / "jupyter-lab").exists():
        reasons.append(f"no {VENV_BIN / 'jupyter-lab'} (make setup)")
    return "; ".join(reasons) or None


# --------------------------------------------------------------------------- the dashboard
class VoilaServer(_Server):
    """``voila NOTEBOOK`` on 127.0.0.1:PORT from the venv (``make dashboard``); :meth:`stop`
    ends it and its kernels by PID."""

    label = "voila"

    def __init__(self, notebook: Path, workdir: Path) -> None:
        self.notebook = notebook
        self.workdir = workdir
        self.port = free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen[bytes] | None = None
        self.log_path = workdir / "voila.log"

    def start(self) -> VoilaServer:
        self.workdir.mkdir(parents=True, exist_ok=True)
        env = dict(os.environ)
        env.pop("MPLBACKEND", None)
        for var, sub in (("JUPYTER_CONFIG_DIR", "jupyter-config"),
                         ("JUPYTER_RUNTIME_DIR", "jupyter-runtime"), ("IPYTHONDIR", "ipython")):
            (self.workdir / sub).mkdir(parents=True, exist_ok=True)
            env[var] = str(self.workdir / sub)
        cmd = [str(VENV_BIN / "voila"), "--no-browser", f"--port={self.port}",
               "--Voila.ip=127.0.0.1", str(self.notebook)]
        self._launch(cmd, self.notebook.parent, env)
        return self

    def _ready(self) -> None:
        with urllib.request.urlopen(self.base + "/", timeout=5):
            pass

