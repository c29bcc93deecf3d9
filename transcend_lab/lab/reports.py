"""Reports: figures and numbers out of the notebooks, and the runner that rebuilds them.

Two halves (docs/formats.md sections 6 and 7):

* **Inside a notebook** -- :func:`open_report` makes a folder the active report,
  :func:`savefig` writes a figure into it as a deterministic PNG (no timestamp or
  software version in the file, so a rerun gives identical bytes for identical
  pixels), and :func:`record` merges one JSON value into its ``metrics.json``.
* **From the command line** (``transcend-lab reproduce``) -- :func:`run_notebooks`
  executes every notebook of ``notebooks/`` with papermill (parameters ``seed``,
  ``smoke`` and ``report_dir``) into ``reports/NAME/NAME.ipynb``, converts it to
  ``NAME.html`` and writes ``reports/index.html`` with every report's figures and
  key numbers.  All notebooks run; failures are collected, not raised.

Offline HTML: figures are plain ``image/png`` outputs embedded as data URIs, so they
show without a network.  Widget outputs need JavaScript from a CDN, so the HTML
replaces them by a note (the same figure is drawn statically just above each widget
in our notebooks).  Equations in markdown cells (``$...$``, ``$$...$$``) are turned
into MathML by ``latex2mathml`` when the HTML is written (:func:`tex_to_mathml`), which
every current browser renders natively: no MathJax, no network, and the page still
works when the folder is copied elsewhere (a local MathJax would need its 20 MB of
files next to every report and JavaScript to run).  Labels inside figures use
matplotlib's mathtext and always render.

Examples
--------
>>> import tempfile, json
>>> from pathlib import Path
>>> import numpy as np
>>> from transcend_lab import reports
>>> folder = reports.open_report(Path(tempfile.mkdtemp()) / "demo")
>>> reports.record("noise_gain", np.float64(0.5))
0.5
>>> reports.record("delays", np.array([3, 2]))
[3, 2]
>>> json.loads((folder / "metrics.json").read_text())
{'delays': [3, 2], 'noise_gain': 0.5}
"""

from __future__ import annotations

import contextlib
import html
import json
import os
import re as _re
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.jsonutil import to_jsonable
from ..core.paths import NOTEBOOKS_DIR, PROJ_ROOT, REPORTS_DIR

__all__ = [
    "open_report", "active_report", "savefig", "record", "load_metrics", "to_jsonable",
    "NotebookResult", "notebook_names", "run_notebook", "run_notebooks", "write_index",
    "compare_metrics", "PNG_METADATA", "tex_to_mathml", "PaperFigure", "PAPER_FIGURES",
]

#: Metadata written into every PNG: matplotlib's default adds ``Software:
#: matplotlib version ...``; ``None`` drops it so the bytes depend on the pixels only.
PNG_METADATA: dict[str, None] = {"Software": None}
#: Resolution of saved figures (dots per inch).
DPI = 110

_active: Path | None = None


# --------------------------------------------------------------------------- inside a notebook
def open_report(report_dir: str | os.PathLike[str]) -> Path:
    """Create ``report_dir`` and make it the active report.

    A relative path is taken relative to the project root (not the working
    directory, which is ``notebooks/`` in JupyterLab), so the parameters-cell
    default ``"reports/NAME"`` lands in the project's ``reports/`` folder.
    Any ``metrics.json`` already there is emptied, so the report holds only
    the numbers of this run.

    Parameters
    ----------
    report_dir : str or path-like
        The folder for this notebook's figures and ``metrics.json``.

    Returns
    -------
    pathlib.Path
        The absolute folder.

    Raises
    ------
    TypeError
        If ``report_dir`` is not a string or path.
    ValueError
        If ``report_dir`` is empty or names an existing file.
    """
    global _active
    if not isinstance(report_dir, (str, os.PathLike)):
        raise TypeError(f"report_dir: expected a str or path, got {type(report_dir).__name__}")
    if str(report_dir).strip() == "":
        raise ValueError("report_dir: expected a folder path, got an empty string")
    folder = Path(report_dir).expanduser()
    if not folder.is_absolute():
        folder = PROJ_ROOT / folder
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"report_dir: {folder} exists and is not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "metrics.json").write_text("{}\n")
    _active = folder.resolve()
    return _active


def active_report() -> Path:
    """The folder set by :func:`open_report`.

    Raises
    ------
    RuntimeError
        If no report is open.
    """
    if _active is None:
        raise RuntimeError("no active report: call reports.open_report(report_dir) first")
    return _active


def savefig(fig: Any, name: str) -> Path:
    """Save a matplotlib figure into the active report, deterministically.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (pyplot figures and plain ``Figure`` objects alike).
    name : str
        File name such as ``"fig2.png"`` (no folders). ``.png`` is added when
        there is no suffix; ``.png``, ``.svg`` and ``.pdf`` are accepted, each
        saved without timestamps or software versions.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    TypeError
        If ``fig`` has no ``savefig`` method or ``name`` is not a string.
    ValueError
        If ``name`` contains a folder or has an unsupported suffix.
    RuntimeError
        If no report is open.
    """
    if not hasattr(fig, "savefig"):
        raise TypeError(f"fig: expected a matplotlib Figure, got {type(fig).__name__}")
    if not isinstance(name, str) or not name:
        raise TypeError(f"name: expected a file name such as 'fig2.png', got {name!r}")
    if Path(name).name != name or name in {".", ".."}:
        raise ValueError(f"name: expected a plain file name without folders, got {name!r}")
    path = Path(name)
    if path.suffix == "":
        path = path.with_suffix(".png")
    suffix = path.suffix.lower()
    metadata: dict[str, None]
    if suffix == ".png":
        metadata = dict(PNG_METADATA)
    elif suffix == ".svg":
        metadata = {"Date": None, "Creator": None}
    elif suffix == ".pdf":
        metadata = {"CreationDate": None, "ModDate": None, "Creator": None, "Producer": None}
    else:
        raise ValueError(f"name: expected a .png, .svg or .pdf file, got {name!r}")
    out = active_report() / path.name
    import matplotlib

    with matplotlib.rc_context({"svg.hashsalt": "transcend_lab"}):
        fig.savefig(out, dpi=DPI, metadata=metadata, bbox_inches="tight", facecolor="white")
    return out


def record(key: str, value: Any) -> Any:
    """Store ``value`` under ``key`` in the active report's ``metrics.json``.

    The file is read, updated and rewritten (sorted keys, 2-space indent), so
    each call is a merge; recording a key again replaces its value.

    Parameters
    ----------
    key : str
        A non-empty name, e.g. ``"noise_gain_N25"``.
    value : JSON-like
        Numbers, strings, booleans, None, lists and dicts of them, numpy
        scalars and arrays (see :func:`to_jsonable`).

    Returns
    -------
    The converted value, as written.

    Raises
    ------
    TypeError
        If ``key`` is not a string or ``value`` cannot be converted.
    ValueError
        If ``key`` is empty.
    RuntimeError
        If no report is open.
    """
    if not isinstance(key, str):
        raise TypeError(f"key: expected a str, got {type(key).__name__}")
    if not key.strip():
        raise ValueError("key: expected a non-empty name")
    converted = to_jsonable(value, _key=key)
    path = active_report() / "metrics.json"
    metrics = load_metrics(path.parent)
    metrics[key] = converted
    _write_json(path, metrics)
    return converted


def load_metrics(report_dir: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``metrics.json`` of a report folder as a dict (empty if there is none).

    Raises
    ------
    ValueError
        If the file exists but is not a JSON object.
    """
    path = Path(report_dir) / "metrics.json"
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text() or "{}")
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def _write_json(path: Path, data: Any) -> None:
    text = json.dumps(data, indent=2, sort_keys=True, allow_nan=False)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text + "\n")
    tmp.replace(path)


# --------------------------------------------------------------------------- reference checks
def compare_metrics(metrics: Mapping[str, Any], reference: Mapping[str, Any]) -> list[str]:
    """Check metrics against a reference; return one message per mismatch.

    ``reference`` maps each key to one of ``{"value": v, "rel": r}``,
    ``{"value": v, "abs": a}`` (numbers, or lists of numbers compared
    element-wise), ``{"equals": v}`` (exact JSON equality) or
    ``{"min": a, "max": b}`` (either bound may be omitted; lists are checked
    element-wise).  A key missing from ``metrics`` is a mismatch; extra keys
    in ``metrics`` are allowed.  Keys starting with ``_`` are comments.

    Examples
    --------
    >>> compare_metrics({"g": 0.0154, "n": 3}, {"g": {"value": 0.01538, "rel": 0.01},
    ...                                          "n": {"equals": 3}})
    []
    >>> compare_metrics({"g": 2.5}, {"g": {"min": 0, "max": 2}, "h": {"equals": 1}})
    ['g: 2.5 above max 2', 'h: missing from metrics.json']

    Raises
    ------
    ValueError
        If a reference entry has none of the recognised forms.
    """
    problems: list[str] = []
    for key, spec in reference.items():
        if key.startswith("_"):
            continue
        if not isinstance(spec, Mapping):
            raise ValueError(f"reference {key!r}: expected a mapping, got {spec!r}")
        if key not in metrics:
            problems.append(f"{key}: missing from metrics.json")
            continue
        got = metrics[key]
        if "equals" in spec:
            if to_jsonable(got) != spec["equals"]:
                problems.append(f"{key}: {got!r} != {spec['equals']!r}")
        elif "value" in spec and ("rel" in spec or "abs" in spec):
            problems += _compare_close(key, got, spec["value"], spec.get("rel"), spec.get("abs"))
        elif "min" in spec or "max" in spec:
            values = got if isinstance(got, list) else [got]
            for i, v in enumerate(values):
                where = f"{key}[{i}]" if isinstance(got, list) else key
                if not isinstance(v, (int, float)) or isinstance(v, bool):
                    problems.append(f"{where}: expected a number, got {v!r}")
                elif "min" in spec and v < spec["min"]:
                    problems.append(f"{where}: {v:.6g} below min {spec['min']}")
                elif "max" in spec and v > spec["max"]:
                    problems.append(f"{where}: {v:.6g} above max {spec['max']}")
        else:
            raise ValueError(f"reference {key!r}: expected value+rel, value+abs, equals or "
                             f"min/max, got keys {sorted(spec)}")
    return problems


def _compare_close(key: str, got: Any, want: Any, rel: float | None,
                   abs_: float | None) -> list[str]:
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f"{key}: expected a list of {len(want)} numbers, got {got!r}"]
        out: list[str] = []
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            out += _compare_close(f"{key}[{i}]", g, w, rel, abs_)
        return out
    if not isinstance(got, (int, float)) or isinstance(got, bool):
        return [f"{key}: expected a number, got {got!r}"]
    tol = (abs_ or 0.0) + (rel or 0.0) * abs(want)
    if not abs(got - want) <= tol:
        kind = f"rel {rel}" if rel is not None else f"abs {abs_}"
        return [f"{key}: {got:.6g} differs from {want:.6g} by more than {kind}"]
    return []


# --------------------------------------------------------------------------- the runner
@dataclass(frozen=True)
class NotebookResult:
    """What happened when one notebook ran.

    Attributes
    ----------
    name : str
        Notebook stem, e.g. ``"02_glr_noisy_steps"``.
    ok : bool
        True when every cell ran and the HTML was written.
    seconds : float
        Wall time of execution and conversion.
    folder : pathlib.Path
        The report folder ``reports/NAME``.
    error : str or None
        One line saying what failed (exception type and message, cell number).
    figures : tuple of str
        Image files in the folder after the run.
    metrics : dict
        The report's ``metrics.json``.
    smoke : bool
        Whether it ran in smoke mode.
    skipped : str or None
        Why the notebook was not run (benchmark files it needs are not in the data
        cache); then ``ok`` is False and ``error`` None.
    """

    name: str
    ok: bool
    seconds: float
    folder: Path
    error: str | None = None
    figures: tuple[str, ...] = ()
    metrics: dict[str, Any] = field(default_factory=dict)
    smoke: bool = False
    skipped: str | None = None


def notebook_names(notebooks_dir: str | os.PathLike[str] = NOTEBOOKS_DIR) -> list[str]:
    """Stems of every ``*.ipynb`` in ``notebooks_dir``, sorted (checkpoints excluded)."""
    return sorted(p.stem for p in Path(notebooks_dir).glob("*.ipynb"))


def _resolve_names(names: Iterable[str] | None, notebooks_dir: Path) -> list[str]:
    available = notebook_names(notebooks_dir)
    if names is None:
        return available
    if isinstance(names, str):
        names = [names]
    chosen: list[str] = []
    for raw in names:
        stem = Path(raw).name.removesuffix(".ipynb")
        if stem in available:
            match = stem
        else:
            prefixed = [n for n in available if n.startswith(stem)]
            if len(prefixed) != 1:
                what = "matches several notebooks" if prefixed else "is not a notebook"
                raise ValueError(f"{raw!r} {what} in {notebooks_dir}; available: "
                                 f"{', '.join(available) or 'none'}")
            match = prefixed[0]
        if match not in chosen:
            chosen.append(match)
    return chosen


@contextlib.contextmanager
def _kernel_environment() -> Iterator[None]:
    """Drop ``MPLBACKEND`` for the kernel: an inherited ``Agg`` hides inline figures."""
    saved = os.environ.pop("MPLBACKEND", None)
    try:
        yield
    finally:
        if saved is not None:
            os.environ["MPLBACKEND"] = saved


_WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
_WIDGET_NOTE = ('<p class="transcend-widget-note"><em>Interactive widget: open the notebook '
                "in JupyterLab (<code>make lab</code>) to use the sliders; the figure above "
                "is the same plot at the default settings.</em></p>")


# code fences and code spans are left alone; then $$display$$ before $inline$
_CODE = _re.compile(r"(```.*?```|~~~.*?~~~|`[^`\n]*`)", _re.S)
_MATH = _re.compile(r"\$\$(.+?)\$\$|(?<![\\$])\$(?!\s)([^$\n]+?)(?<!\s)\$(?!\d)", _re.S)


def tex_to_mathml(markdown: str) -> str:
    r"""Replace the ``$...$`` and ``$$...$$`` equations of a markdown text by MathML.

    Code spans and fenced code blocks are kept as they are; an escaped ``\$`` is
    not a delimiter.  Characters that markdown would read as emphasis are written
    as character references inside the MathML.

    Parameters
    ----------
    markdown : str
        The source of a markdown cell.

    Returns
    -------
    str
        The same text with every equation as an inline ``<math>`` element
        (``display="block"`` for ``$$...$$``).

    Raises
    ------
    TypeError
        If ``markdown`` is not a string.

    Examples
    --------
    >>> tex_to_mathml("alarm when $g_k \\ge h$, see `x = $y$`")[:34]
    'alarm when <math display="inline">'
    >>> "`x = $y$`" in tex_to_mathml("alarm when $g_k \\ge h$, see `x = $y$`")
    True
    >>> "$" in tex_to_mathml("$$h = A (A^T A)^{-1} c$$")
    False
    """
    if not isinstance(markdown, str):
        raise TypeError(f"markdown: expected a str, got {type(markdown).__name__}")
    from latex2mathml.converter import convert

    def one(m: _re.Match[str]) -> str:
        display = m.group(1) is not None
        tex = (m.group(1) if display else m.group(2)).strip()
        out = convert(tex, display="block" if display else "inline")
        # HTML5 puts <math> in the MathML namespace by itself; an explicit xmlns makes
        # nbconvert's heading-anchor pass (ElementTree) write it as <ns0:math>, which
        # no browser renders
        out = out.replace(' xmlns="http://www.w3.org/1998/Math/MathML"', "")
        return out.replace("*", "&#42;").replace("_", "&#95;").replace("\n", " ")

    parts = _CODE.split(markdown)
    return "".join(p if i % 2 else _MATH.sub(one, p) for i, p in enumerate(parts))


def _offline_notebook(nb: Any) -> Any:
    """Copy of ``nb`` for offline HTML: widget views replaced by a note, widget state
    dropped, equations as MathML (:func:`tex_to_mathml`)."""
    import copy

    nb = copy.deepcopy(nb)
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = tex_to_mathml(cell.source)
        for out in cell.get("outputs", []):
            data = out.get("data")
            if data and _WIDGET_MIME in data:
                data.clear()
                data["text/html"] = _WIDGET_NOTE
    return nb


def _write_html(nb: Any, out: Path, title: str) -> None:
    from nbconvert import HTMLExporter

    exporter = HTMLExporter()
    body, _ = exporter.from_notebook_node(_offline_notebook(nb), resources={
        "metadata": {"name": title}})
    out.write_text(body, encoding="utf-8")


def _figures(folder: Path) -> tuple[str, ...]:
    return tuple(sorted(p.name for p in folder.iterdir()
                        if p.suffix.lower() in {".png", ".svg"} and p.is_file()))


def _clean_folder(folder: Path, name: str) -> None:
    """Remove what a previous run wrote (only the file types the runner produces)."""
    if not folder.exists():
        return
    for p in folder.iterdir():
        if p.is_file() and (p.suffix.lower() in {".png", ".svg", ".pdf"} or p.name in {
                "metrics.json", "run.json", f"{name}.ipynb", f"{name}.html"}):
            p.unlink()


def _error_line(exc: BaseException) -> str:
    from papermill.exceptions import PapermillExecutionError

    if isinstance(exc, PapermillExecutionError):
        evalue = str(exc.evalue).strip().splitlines()
        return (f"cell {exc.exec_count}: {exc.ename}: "
                f"{evalue[0] if evalue else ''}").rstrip(": ")
    msg = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {msg[0] if msg else ''}".rstrip(": ")


def run_notebook(path: str | os.PathLike[str], folder: str | os.PathLike[str], *,
                 seed: int = 0, smoke: bool = False, timeout: float | None = None,
                 retries: int = 1, parameters: Mapping[str, Any] | None = None
                 ) -> NotebookResult:
    """Execute one notebook with papermill into ``folder`` and convert it to HTML.

    The notebook gets the parameters ``seed``, ``smoke`` and ``report_dir``
    (the absolute ``folder``), runs on the ``python3`` kernel with the project
    root as working directory, and is written to ``folder/NAME.ipynb`` (also
    when a cell fails: papermill marks the failing cell) and ``folder/NAME.html``.
    Exceptions are caught and reported in the result.

    Parameters
    ----------
    path : path-like
        The ``.ipynb`` to run.
    folder : path-like
        Output folder (created); previous outputs of this notebook are removed.
    seed : int
        Passed to the notebook's ``seed`` parameter.
    smoke : bool
        Passed to the notebook's ``smoke`` parameter (small sizes, < 60 s).
    timeout : float or None
        Per-cell execution timeout in seconds (None: no limit).
    retries : int
        How often to run the notebook again after a *kernel* failure: a cell
        timeout or a dead kernel.  The Jupyter messaging stack occasionally
        loses a cell's completion message, so the kernel sits idle while the
        client waits (papermill #711, jupyter_client #922); a fresh kernel then
        runs the notebook normally.  Errors raised by the notebook's own code are
        never retried.  ``run.json`` records the number of attempts.
    parameters : mapping, optional
        Further parameters for the notebook's ``parameters`` cell (e.g. the
        exercises' ``show_solution``); ``seed``, ``smoke`` and ``report_dir``
        cannot be overridden here.

    Returns
    -------
    NotebookResult
    """
    import nbformat
    import papermill

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"path: no notebook at {path}")
    name = path.stem
    folder = Path(folder).resolve()
    _clean_folder(folder, name)
    folder.mkdir(parents=True, exist_ok=True)
    out_nb = folder / f"{name}.ipynb"
    params = {**dict(parameters or {}),
              "seed": int(seed), "smoke": bool(smoke), "report_dir": str(folder)}
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise ValueError(f"retries: expected an int >= 0, got {retries!r}")
    t0 = time.perf_counter()
    error: str | None = None
    for attempt in range(1, retries + 2):
        error = None
        try:
            with _kernel_environment(), warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                papermill.execute_notebook(
                    str(path), str(out_nb), parameters=params, kernel_name="python3",
                    cwd=str(PROJ_ROOT), progress_bar=False, log_output=False,
                    execution_timeout=timeout)
        except Exception as exc:  # noqa: BLE001 - every failure is reported, none stops the run
            error = _error_line(exc)
            if _kernel_failure(exc) and attempt <= retries:
                _clean_folder(folder, name)
                folder.mkdir(parents=True, exist_ok=True)
                continue
        break
    if out_nb.exists():
        try:
            _write_html(nbformat.read(out_nb, as_version=4), folder / f"{name}.html", name)
        except Exception as exc:  # noqa: BLE001
            error = error or f"HTML conversion: {_error_line(exc)}"
    elif error is None:
        error = "papermill wrote no executed notebook"
    seconds = time.perf_counter() - t0
    try:
        metrics = load_metrics(folder)
    except ValueError as exc:
        metrics, error = {}, error or str(exc)
    result = NotebookResult(name=name, ok=error is None, seconds=seconds, folder=folder,
                            error=error, figures=_figures(folder), metrics=metrics,
                            smoke=bool(smoke))
    _write_json(folder / "run.json", {"name": name, "ok": result.ok, "error": error,
                                      "seconds": round(seconds, 1), "smoke": bool(smoke),
                                      "seed": int(seed), "attempts": attempt})
    return result


def _kernel_failure(exc: BaseException) -> bool:
    """True for failures of the kernel or its messaging, not of the notebook's code."""
    names = {type(e).__name__ for e in (exc, exc.__cause__, exc.__context__) if e is not None}
    return bool(names & {"CellTimeoutError", "DeadKernelError", "TimeoutError"})


def run_notebooks(names: Iterable[str] | None = None, smoke: bool = False,
                  reports_dir: str | os.PathLike[str] = REPORTS_DIR, *,
                  notebooks_dir: str | os.PathLike[str] = NOTEBOOKS_DIR, seed: int = 0,
                  timeout: float | None = None,
                  log: Callable[[str], None] | None = None,
                  download: bool = False) -> list[NotebookResult]:
    """Run notebooks into ``reports_dir/NAME/`` and write ``reports_dir/index.html``.

    Every requested notebook runs even if an earlier one fails; look at
    ``result.ok`` and ``result.error``.  A notebook on benchmark data (SKAB, its
    metadata ``transcend_lab.requires_skab``) whose files are not in the data cache
    (:func:`transcend_lab.datasets.cache_dir`) is fetched first with ``download``
    and otherwise, or when the fetch fails, not run: ``result.skipped`` says why,
    and so do its ``run.json`` and the index.  Notebooks never touch the network
    themselves.

    Parameters
    ----------
    names : iterable of str or None
        Notebook stems (``"02_glr_noisy_steps"``), file names, or unique
        prefixes (``"02"``); None runs every notebook in ``notebooks_dir``.
    smoke : bool
        Small, fast runs (the notebooks' ``smoke`` parameter).
    reports_dir : path-like
        Where the report folders and ``index.html`` go.
    notebooks_dir : path-like
        Where the notebooks are.
    seed : int
        The notebooks' ``seed`` parameter.
    timeout : float or None
        Per-cell timeout in seconds.
    log : callable or None
        Called with one progress line per notebook (the CLI prints them).
    download : bool, default False
        Fetch the benchmark files a notebook needs (:func:`transcend_lab.datasets.skab`:
        pooch, the pinned commit, SHA-256 checked) before running it.

    Returns
    -------
    list of NotebookResult
        In the order run.

    Raises
    ------
    ValueError
        If a name matches no notebook (before anything runs).
    """
    notebooks_dir = Path(notebooks_dir)
    reports_dir = Path(reports_dir).resolve()
    chosen = _resolve_names(names, notebooks_dir)
    results: list[NotebookResult] = []
    for name in chosen:
        why = _missing_data(notebooks_dir / f"{name}.ipynb", download, log)
        if why:
            res = _skipped(name, reports_dir / name, why, smoke, seed)
            results.append(res)
            if log:
                log(f"  {name}: skipped: {why}")
            continue
        if log:
            log(f"running {name} ({'smoke' if smoke else 'full'}) ...")
        try:
            res = run_notebook(notebooks_dir / f"{name}.ipynb", reports_dir / name,
                               seed=seed, smoke=smoke, timeout=timeout)
        except Exception as exc:  # noqa: BLE001
            res = NotebookResult(name=name, ok=False, seconds=0.0, folder=reports_dir / name,
                                 error=_error_line(exc), smoke=smoke)
            if log:
                log("".join(traceback.format_exception_only(type(exc), exc)).strip())
        results.append(res)
        if log:
            status = "ok" if res.ok else f"FAILED: {res.error}"
            log(f"  {name}: {status} ({res.seconds:.1f} s, {len(res.figures)} figures)")
    write_index(reports_dir)
    return results


def _missing_data(path: Path, download: bool, log: Callable[[str], None] | None
                  ) -> str | None:
    """None when the benchmark files ``path`` needs are in the cache (fetched first
    with ``download``); else one line saying which are missing and how to get them."""
    from .. import datasets

    missing = datasets.missing_for_notebook(path)
    if missing and download:
        if log:
            log(f"fetching SKAB file(s) {missing} into {datasets.cache_dir()} ...")
        for n in missing:
            try:
                datasets.skab(n, download=True)
            except Exception as exc:  # noqa: BLE001 - no network, a bad hash: reported
                return (f"SKAB file {n!r} could not be fetched into "
                        f"{datasets.cache_dir()}: {_error_line(exc)}")
        missing = datasets.missing_for_notebook(path)
    if not missing:
        return None
    return (f"SKAB file(s) {missing} not in the data cache {datasets.cache_dir()}: set "
            f"TRANSCEND_LAB_DATA to a copy of the benchmark, or run "
            f"'transcend-lab reproduce --download' (docs/real_data.md section 3)")


def _skipped(name: str, folder: Path, why: str, smoke: bool, seed: int) -> NotebookResult:
    """The result and ``run.json`` of a notebook not run (its data are missing)."""
    folder = folder.resolve()
    _clean_folder(folder, name)
    folder.mkdir(parents=True, exist_ok=True)
    _write_json(folder / "run.json", {"name": name, "ok": False, "error": None,
                                      "skipped": why, "seconds": 0.0, "smoke": bool(smoke),
                                      "seed": int(seed), "attempts": 0})
    return NotebookResult(name=name, ok=False, seconds=0.0, folder=folder, smoke=bool(smoke),
                          skipped=why)


# --------------------------------------------------------------------------- index.html
def _fmt(value: Any, depth: int = 0) -> str:
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        shown = ", ".join(_fmt(v, depth + 1) for v in value[:8])
        return f"[{shown}{', ...' if len(value) > 8 else ''}]"
    if isinstance(value, dict):
        items = list(value.items())
        shown = ", ".join(f"{k}: {_fmt(v, depth + 1)}" for k, v in items[:8])
        return "{" + shown + (", ..." if len(items) > 8 else "") + "}"
    return str(value)


_CSS = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
h2{border-bottom:1px solid #ccc;padding-bottom:.2em}.ok{color:#1a7f37}.fail{color:#c62828}
figure{display:inline-block;margin:.5em;vertical-align:top}figure img{max-width:560px;
border:1px solid #ddd}figcaption{font-size:.85em;color:#555}table{border-collapse:collapse;
font-size:.85em}td,th{border:1px solid #ddd;padding:2px 6px;text-align:left;vertical-align:top}
td.v{font-family:monospace}details{margin:.5em 0}
.paperfig{margin:1em 0 2em}.paperfig img{max-width:760px;border:1px solid #ddd}
.paperfig p{margin:.3em 0;max-width:760px}"""


@dataclass(frozen=True)
class PaperFigure:
    """One figure of the paper and where the workbench rebuilds it (``reports/index.html``).

    Attributes
    ----------
    label : str
        ``"Fig. 5(a)"``.
    notebook : str
        Report folder (notebook stem) holding the image.
    image : str
        File name in that folder.
    paper : str
        What the paper's figure shows (Manders et al. 2000).
    measured : callable
        ``metrics -> str``: what the workbench measured, from the report's
        ``metrics.json``; an empty string when the numbers are missing.
    """

    label: str
    notebook: str
    image: str
    paper: str
    measured: Callable[[Mapping[str, Any]], str]


def _get(m: Mapping[str, Any], key: str, fmt: str = "{}") -> str:
    if key not in m or m[key] is None:
        return "?"
    v = m[key]
    if isinstance(v, list) and fmt == "{}":
        return "[" + ", ".join(str(x) for x in v) + "]"
    return fmt.format(v)


def _other(m: Mapping[str, Any], notebook: str) -> Mapping[str, Any]:
    """The metrics of another report (``m["_reports"]``, set by :func:`write_index`)."""
    return m.get("_reports", {}).get(notebook, {})


def _symbols0(m: Mapping[str, Any]) -> str:
    sym = m.get("step0_symbols") or {}
    return ", ".join(f"{k} {v}" for k, v in sym.items()) or "?"


#: The paper's figures in order, each with the notebook figure that rebuilds it.
PAPER_FIGURES: tuple[PaperFigure, ...] = (
    PaperFigure("Fig. 1", "04_large_leak", "fig1_architecture.png",
                "The monitoring and diagnosis architecture: observer and residuals, fault "
                "detection, symbol generation, then hypothesis generation and refinement on "
                "the temporal causal graph.",
                lambda m: "The same stages; each box names the workbench function that runs "
                          "it (notebook 04 runs them all on the large leak)."),
    PaperFigure("Fig. 2", "02_glr_noisy_steps", "fig2.png",
                "The GLR decision function on noisy steps: the lower the signal-to-noise "
                "ratio, the later the alarm.",
                lambda m: f"Same noise, steps of {_get(m, 'fig2_snrs')} sigma: alarms "
                          f"{_get(m, 'fig2_delays')} samples after the change."),
    PaperFigure("Fig. 3", "01_derivative_filters", "fig3.png",
                "Derivative estimates of the first difference and the minimum-variance FIR "
                "filter on a signal without and with noise.",
                lambda m: f"N = 25 cuts the first difference's noise variance "
                          f"{_get(m, 'variance_reduction_N25_vs_first_difference', '{:.0f}')}-fold"
                          f" for a delay of {_get(m, 'delay_samples_N25', '{:g}')} samples; "
                          f"Monte-Carlo variance / Cramer-Rao bound "
                          f"{_get(m, 'mc_variance_over_crlb_N25', '{:.3f}')}."),
    PaperFigure("Fig. 4", "03_cooling_testbed", "fig4_cooling_system.png",
                "The cooling system of the engine testbed and the locations of the sensors "
                "T1, T2, P1, P2.",
                lambda m: f"The simulated loop at its operating point: T1 "
                          f"{_get(m, 'nominal_T1', '{:.1f}')} degC, P1 "
                          f"{_get(m, 'nominal_P1', '{:.0f}')} kPa, P2 "
                          f"{_get(m, 'nominal_P2', '{:.0f}')} kPa absolute."),
    PaperFigure("Fig. 5(a)", "04_large_leak", "fig5a_transient.png",
                "The large leak: a rapid decrease in pressure and a slower increase in "
                "temperature.",
                lambda m: f"First alarm at {_get(m, 'detected_at', '{:.2f}')} s; the pressures "
                          "drop within a step. The temperatures rise only "
                          + _get(_other(m, "03_cooling_testbed"), "large_leak_T_rise_10s",
                                 "{:.3f}")
                          + " K in the first 10 s, under 0.1 K of noise: the testbed's thermal "
                          "response is slower than the paper's engine (fig5a_long.png shows "
                          "the rise over minutes)."),
    PaperFigure("Fig. 5(b)", "04_large_leak", "fig5b_symbols.png",
                "The symbols per diagnosis step: an abrupt change on both pressures at step 0, "
                "slopes from step 1, refinement complete at step 2.",
                lambda m: f"Step 0: {_symbols0(m)}; refinement ends at step "
                          f"{_get(m, 'final_step')}."),
    PaperFigure("Fig. 5(c)", "04_large_leak", "fig5c_isolation.png",
                "The isolation result: the true fault Rleak- and the spurious Irad_out+, which "
                "the observations cannot separate.",
                lambda m: f"Final candidates {_get(m, 'final_candidates')}; the true fault kept "
                          f"in {_get(m, 'robustness_true_fault_share', '{:.0%}')} of the noise "
                          "seeds."),
    PaperFigure("Fig. 6(a)", "05_small_leak", "fig6a_transient.png",
                "The small leak: no discontinuity, a slow pressure decline, no significant "
                "temperature change.",
                lambda m: f"First alarm at {_get(m, 'detected_at', '{:.2f}')} s, no '?' "
                          f"(jump signals {_get(m, 'jump_signals')})."),
    PaperFigure("Fig. 6(b)", "05_small_leak", "fig6b_symbols.png",
                "The symbols per step; the first '0' slope at step 15.",
                lambda m: f"First '0' slope at step {_get(m, 'first_zero_slope')} for seed 0 "
                          f"(median {_get(m, 'first_zero_slope_median', '{:g}')} over seeds)."),
    PaperFigure("Fig. 6(c)", "05_small_leak", "fig6c_isolation.png",
                "A less specific candidate set that still contains the true fault.",
                lambda m: f"{_get(m, 'n_candidates')} candidates "
                          f"{_get(m, 'final_candidates')}."),
)


def _cell_anchor(folder: Path, name: str, image: str) -> str:
    """``NAME.html#cell-id=...`` of the cell that saves ``image`` (or the page itself)."""
    page = f"{name}/{name}.html"
    nb_path = folder / f"{name}.ipynb"
    if not nb_path.exists():
        return page
    try:
        cells = json.loads(nb_path.read_text(encoding="utf-8")).get("cells", [])
    except (ValueError, OSError):
        return page
    for cell in cells:
        src = cell.get("source", "")
        src = "".join(src) if isinstance(src, list) else src
        if cell.get("cell_type") == "code" and f'"{image}"' in src and cell.get("id"):
            return f"{page}#cell-id={cell['id']}"
    return page


def write_index(reports_dir: str | os.PathLike[str] = REPORTS_DIR) -> Path:
    """Write ``reports_dir/index.html``: a companion to the paper, then every report.

    The first part follows the paper's figures (:data:`PAPER_FIGURES`, Fig. 1 to
    Fig. 6): each image with a caption saying what the paper shows and what the
    workbench measured (from the report's ``metrics.json``) and a link to the
    notebook cell that draws it.  Then every report folder (any subfolder holding
    ``run.json`` or ``metrics.json``, also notebooks this list does not know) with
    its remaining figures ("extras"), its numbers and links.  The page uses relative
    links and no scripts, so it works offline and when the folder is copied elsewhere.

    Returns
    -------
    pathlib.Path
        The index file.
    """
    reports_dir = Path(reports_dir)
    reports_dir.mkdir(parents=True, exist_ok=True)
    esc = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             "<title>transcend_lab reports</title>", f"<style>{_CSS}</style></head><body>",
             "<h1>transcend_lab: a companion to Manders et al. (2000)</h1>",
             "<p>Rebuilt by <code>make reproduce</code> (<code>transcend-lab reproduce</code>)"
             " from the notebooks in <code>notebooks/</code>. First the paper's figures in "
             "order, each with what the paper shows, what the workbench measured and a link "
             "to the notebook cell that draws it; then every report with its other figures "
             "and numbers.</p>"]
    folders = sorted(p for p in reports_dir.iterdir() if p.is_dir() and (
        (p / "run.json").exists() or (p / "metrics.json").exists()))
    metrics_of: dict[str, dict[str, Any]] = {}
    for folder in folders:
        try:
            metrics_of[folder.name] = load_metrics(folder)
        except ValueError:
            metrics_of[folder.name] = {}
    used: set[tuple[str, str]] = set()
    paper_parts = []
    for pf in PAPER_FIGURES:
        folder = reports_dir / pf.notebook
        if not (folder / pf.image).exists():
            continue
        used.add((pf.notebook, pf.image))
        try:
            measured = pf.measured({**metrics_of.get(pf.notebook, {}), "_reports": metrics_of})
        except Exception:  # noqa: BLE001 - a caption never breaks the index
            measured = ""
        link = _cell_anchor(folder, pf.notebook, pf.image)
        paper_parts.append(
            f'<div class="paperfig" id="{esc(pf.label)}"><h3>{esc(pf.label)}</h3>'
            f'<a href="{esc(pf.notebook)}/{esc(pf.image)}"><img src="{esc(pf.notebook)}/'
            f'{esc(pf.image)}" alt="{esc(pf.label)}"></a><p><b>The paper:</b> {esc(pf.paper)}'
            f"</p><p><b>The workbench:</b> {esc(measured)}</p><p><a href=\"{esc(link)}\">"
            f"the notebook cell ({esc(pf.notebook)})</a></p></div>")
    if paper_parts:
        parts.append('<h2 id="paper">The paper\'s figures</h2>')
        parts += paper_parts
    toc = []
    for folder in folders:
        name = folder.name
        run: dict[str, Any] = {}
        if (folder / "run.json").exists():
            with contextlib.suppress(ValueError):
                run = json.loads((folder / "run.json").read_text())
        metrics = metrics_of.get(name, {})
        ok = run.get("ok", True)
        skipped = run.get("skipped")
        word = "ok" if ok else "skipped" if skipped else "failed"
        toc.append(f'<li><a href="#{esc(name)}">{esc(name)}</a> '
                   f'<span class="{"ok" if ok else "fail"}">{word}</span></li>')
        parts.append(f'<h2 id="{esc(name)}">{esc(name)}</h2>')
        status = ('<span class="ok">ok</span>' if ok else
                  f'<span class="fail">skipped: {esc(str(skipped))}</span>' if skipped else
                  f'<span class="fail">failed: {esc(str(run.get("error")))}</span>')
        mode = "" if not run else (f" &middot; {'smoke' if run.get('smoke') else 'full'} run, "
                                   f"seed {run.get('seed')}, {run.get('seconds')} s")
        links = [f'<a href="{esc(name)}/{esc(f)}">{esc(f)}</a>'
                 for f in (f"{name}.html", f"{name}.ipynb", "metrics.json")
                 if (folder / f).exists()]
        parts.append(f"<p>{status}{mode} &middot; {' &middot; '.join(links)}</p>")
        extras = [f for f in _figures(folder) if (name, f) not in used]
        if extras:
            parts.append("<p><b>Extras</b> (figures beyond the paper's):</p>")
        for fig in extras:
            link = _cell_anchor(folder, name, fig)
            parts.append(f'<figure><a href="{esc(name)}/{esc(fig)}"><img src="{esc(name)}/'
                         f'{esc(fig)}" alt="{esc(fig)}"></a><figcaption><a href="{esc(link)}">'
                         f"{esc(fig)}</a></figcaption></figure>")
        if metrics:
            rows = "".join(f"<tr><td>{esc(k)}</td><td class=\"v\">{esc(_fmt(v))}</td></tr>"
                           for k, v in sorted(metrics.items()))
            parts.append(f"<details><summary>Key numbers ({len(metrics)})</summary>"
                         f"<table><tr><th>metric</th><th>value</th></tr>{rows}</table>"
                         "</details>")
    if (reports_dir / "benchmarks" / "summary.md").exists():
        parts.append('<h2 id="benchmarks">benchmarks</h2><p><a href="benchmarks/summary.md">'
                     "benchmarks/summary.md</a> (written by <code>make bench</code>)</p>")
    if not folders:
        parts.append("<p>No reports yet: run <code>make reproduce</code>.</p>")
    else:
        parts.insert(6, "<p>Reports:</p><ul>" + "".join(toc) + "</ul>")
    parts.append("</body></html>")
    out = reports_dir / "index.html"
    out.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return out
