"""Run an evaluation grid serially or on Dask distributed, and write the study's files.

:func:`evaluate` is ``tl.evaluate`` and the body of ``transcend-lab evaluate``:

1. build the grid (:func:`~.grid.build_grid`; ``quick=True`` the small grid);
2. batch the runs that share a plant trajectory and execute the batches:
   ``scheduler=None`` starts a :class:`distributed.LocalCluster` of ``workers``
   single-threaded worker processes on 127.0.0.1 (default: the CPU count) and
   shuts it down afterwards; ``scheduler='tcp://HOST:PORT'`` submits to a running
   cluster (its workers must import this package); ``workers=0`` runs in this
   process without Dask;
3. sort the rows by ``run_id``: every run is seeded from its spec, so 1 and N
   workers give the same table (apart from ``wall_time_s``);
4. aggregate (:func:`~.metrics.summarize`) and, with ``out``, write
   ``runs.parquet`` (CSV without pyarrow), ``metrics.json``, ``draws.csv``,
   ``lost_runs.csv`` and the figures (docs/evaluation.md section 5).

A progress bar (tqdm) goes to stderr when ``progress=True``.

Examples
--------
>>> res = evaluate(scenarios=['nominal', 'large_leak'], sizes=(1.0,), noise=(1.0,),
...                seeds=1, draws=1, workers=0)
>>> len(res.runs), res.metrics['true_fault_kept_rate'], res.metrics['false_positive_rate']
(2, 1.0, 0.0)
"""

from __future__ import annotations

import json
import os
import re
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from ...core.jsonutil import to_jsonable
from ...model.tcg import TemporalCausalGraph
from ...monitor import MonitorConfig
from ...pipeline import Assumptions
from .grid import FULL, QUICK, RunSpec, build_grid, draw_table
from .metrics import lost_runs, scenario_table, summarize
from .run import COLUMNS, run_batch

__all__ = ["evaluate", "EvaluationResult", "run_specs", "batches", "read_runs",
           "SchedulerError", "check_scheduler_address", "format_summary", "draws_frame",
           "run_on_client", "warm_up", "local_cluster"]

_ADDRESS = re.compile(r"^tcp://[\w.\-\[\]:]+:\d{1,5}$")


class SchedulerError(OSError):
    """The Dask scheduler given by address cannot be reached."""


@dataclass
class EvaluationResult:
    """What :func:`evaluate` produced.

    Attributes
    ----------
    runs : DataFrame
        One row per run (columns :data:`~.run.COLUMNS`), sorted by ``run_id``.
    metrics : dict
        :func:`~.metrics.summarize` of ``runs`` plus ``settings`` (the grid and the
        engine) and ``elapsed_s``.
    out : Path or None
        The folder the files were written to.
    files : dict
        ``{name: path}`` of the files written.
    """

    runs: pd.DataFrame
    metrics: dict[str, Any]
    out: Path | None = None
    files: dict[str, Path] = field(default_factory=dict)


def check_scheduler_address(address: str) -> str:
    """``address`` if it is ``tcp://HOST:PORT``; ValueError otherwise.

    >>> check_scheduler_address('tcp://127.0.0.1:8786')
    'tcp://127.0.0.1:8786'
    """
    if not isinstance(address, str) or not _ADDRESS.match(address):
        raise ValueError(f"scheduler: expected an address tcp://HOST:PORT, got {address!r}")
    return address


def batches(specs: Sequence[RunSpec]) -> list[list[RunSpec]]:
    """Group the specs that share a plant trajectory, in grid order.

    Same scenario, size factor, draw, mismatch, duration and pre-fault time: only the
    noise seed and level differ, so the testbed's trajectory cache computes the plant
    once per batch.

    >>> from transcend_lab.lab.evaluation.grid import build_grid
    >>> [len(b) for b in batches(build_grid(['large_leak'], sizes=(0.5, 1.0), seeds=3,
    ...                                     draws=2, noise=(1.0, 2.0)))]
    [6, 6, 6, 6]
    """
    groups: dict[tuple[Any, ...], list[RunSpec]] = {}
    for s in specs:
        key = (s.scenario, s.size_factor, s.draw, s.mismatch, s.duration, s.pre_fault)
        groups.setdefault(key, []).append(s)
    return list(groups.values())


def _progress(total: int, enabled: bool) -> Any:
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="evaluate", unit="run", file=sys.stderr,
                disable=not enabled, smoothing=0.05)


def _run_serial(groups: list[list[RunSpec]], model: TemporalCausalGraph | None,
                config: MonitorConfig | None, bar: Any,
                assumptions: str = "robust", identify: bool = False) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for g in groups:
        rows.extend(run_batch(g, model, config, assumptions, identify))
        bar.update(len(g))
    return rows


def _run_on(client: Any, groups: list[list[RunSpec]], model: TemporalCausalGraph | None,
            config: MonitorConfig | None, bar: Any,
            assumptions: str = "robust", identify: bool = False) -> list[dict[str, Any]]:
    from distributed import as_completed

    futures = [client.submit(run_batch, g, model, config, assumptions, identify, pure=False)
               for g in groups]
    rows: list[dict[str, Any]] = []
    for fut in as_completed(futures, loop=client.loop):
        part = fut.result()
        rows.extend(part)
        bar.update(len(part))
    return rows


def _table(rows: list[dict[str, Any]]) -> pd.DataFrame:
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    return table.sort_values("run_id", kind="stable").reset_index(drop=True)


def run_on_client(client: Any, specs: Sequence[RunSpec], *,
                  model: TemporalCausalGraph | None = None,
                  config: MonitorConfig | None = None, progress: bool = False,
                  assumptions: str = "robust", identify: bool = False) -> pd.DataFrame:
    """Execute ``specs`` on the workers of a ``distributed.Client``; the sorted runs table.

    The client is left open (the caller owns the cluster); see :func:`run_specs`.
    """
    with _progress(len(specs), progress) as bar:
        return _table(_run_on(client, batches(specs), model, config, bar, assumptions,
                              identify))


def warm_up() -> bool:
    """Import the pipeline and build the default model in this process (``client.run``).

    The benchmark calls it on every worker before each timing: the timing then
    excludes the workers' first imports, and the testbed's trajectory cache is
    emptied so that every plant is integrated again.
    """
    from ...systems.cooling.testbed import scenarios
    from .grid import RunSpec
    from .run import run_one

    run_one(RunSpec(-1, "nominal", None, 1.0, 0, 0, 0.0, duration=5.0))
    scenarios._cached_plant.cache_clear()
    return True


def local_cluster(workers: int) -> Any:
    """A ``distributed.LocalCluster`` of ``workers`` single-threaded processes on 127.0.0.1.

    No dashboard, quiet logs; use it as a context manager so it shuts down. The
    scheduler's HTTP server (metrics, health) takes a free port, not 8787, so a second
    cluster on the machine (another sweep, a user's) neither clashes nor warns.
    """
    import logging

    from distributed import LocalCluster

    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                        host="127.0.0.1", dashboard_address=None, silence_logs=logging.ERROR,
                        scheduler_kwargs={"dashboard": False, "dashboard_address": ":0"})


def _connect(address: str, timeout: float) -> Any:
    from distributed import Client

    try:
        return Client(address, timeout=f"{timeout}s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise SchedulerError(f"scheduler: cannot reach {address} within {timeout:g} s "
                             f"({type(exc).__name__})") from None


def run_specs(specs: Sequence[RunSpec], *, workers: int | None = None,
              scheduler: str | None = None, model: TemporalCausalGraph | None = None,
              config: MonitorConfig | None = None, progress: bool = False,
              connect_timeout: float = 5.0, assumptions: str = "robust",
              identify: bool = False) -> pd.DataFrame:
    """Execute ``specs`` and return the runs table sorted by ``run_id``.

    Parameters
    ----------
    specs : sequence of RunSpec
    workers : int, optional
        Worker processes of the LocalCluster (default: ``os.cpu_count()``); 0 runs
        serially in this process without Dask.  Ignored with ``scheduler``.
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a running Dask scheduler.
    assumptions : {'robust', 'paper'}
        The diagnosis assumptions (:class:`~transcend_lab.pipeline.Assumptions`).
    identify : bool, default False
        Fault identification in every detected run (:func:`~.run.run_one`).
    model, config
        The diagnosis model and monitor settings (None: the defaults, built on the
        workers).
    progress : bool
        A tqdm progress bar on stderr.
    connect_timeout : float
        Seconds to wait for ``scheduler``.

    Raises
    ------
    ValueError
        For a bad ``workers`` or ``scheduler`` value.
    SchedulerError
        If the scheduler cannot be reached.
    """
    groups = batches(specs)
    n = len(specs)
    if scheduler is not None:
        check_scheduler_address(scheduler)
    elif workers is None:
        workers = os.cpu_count() or 1
    if scheduler is None and (isinstance(workers, bool) or not isinstance(workers, int)
                              or workers < 0):
        raise ValueError(f"workers: expected an int >= 0, got {workers!r}")
    with _progress(n, progress) as bar:
        if scheduler is not None:
            client = _connect(scheduler, connect_timeout)
            try:
                rows = _run_on(client, groups, model, config, bar, assumptions, identify)
            finally:
                client.close()
        elif workers == 0:
            rows = _run_serial(groups, model, config, bar, assumptions, identify)
        else:
            from distributed import Client

            with local_cluster(workers) as cluster, \
                    Client(cluster, set_as_default=False) as client:
                rows = _run_on(client, groups, model, config, bar, assumptions, identify)
    return _table(rows)


def draws_frame(draws: Iterable[int], mismatch: float) -> pd.DataFrame:
    """:func:`~.grid.draw_table` with each drawn plant's steady state (``draws.csv``).

    Added columns: ``steady_state`` ('ok' or the solver's message), ``x0`` (the
    regulated thermostat opening; 1 or ``x_min`` is a saturated thermostat), ``T2``
    [degC] and ``P2`` [kPa] at the operating point.

    >>> draws_frame([0], 0.0)[['steady_state', 'T2']].round(1).values.tolist()
    [['ok', 89.1]]
    """
    from dataclasses import replace

    from ...systems.cooling.constants import PlantParams
    from ...systems.cooling.testbed import steady_state

    table = draw_table(list(draws), mismatch)
    status, x0, t2, p2 = [], [], [], []
    for _, row in table.iterrows():
        try:
            o = steady_state(replace(PlantParams(), **row.to_dict())).outputs
        except ValueError as exc:
            status.append(str(exc).splitlines()[0])
            x0.append(float("nan"))
            t2.append(float("nan"))
            p2.append(float("nan"))
            continue
        status.append("ok")
        x0.append(o["x"])
        t2.append(o["T2"])
        p2.append(o["P2"])
    return table.assign(steady_state=status, x0=x0, T2=t2, P2=p2)


def _write_runs(table: pd.DataFrame, out: Path) -> Path:
    try:
        import pyarrow  # noqa: F401
    except ImportError:  # pragma: no cover - the evaluate extra installs it
        path = out / "runs.csv"
        table.to_csv(path, index=False)
        return path
    path = out / "runs.parquet"
    frame = table.copy()
    for c in ("covered", "detected", "generated", "kept", "exact"):
        frame[c] = frame[c].astype("boolean")
    for c in ("size", "duration", "fault_time", "x0", "detected_at", "detection_time_s",
              "isolation_time_s", "lost_time", "size_estimate", "size_lo", "size_hi",
              "classification_error", "utility", "n_candidates", "final_step", "lost_step"):
        frame[c] = pd.to_numeric(frame[c], errors="coerce").astype("float64")
    frame.to_parquet(path, index=False)
    return path


def read_runs(folder: str | os.PathLike[str]) -> pd.DataFrame:
    """The runs table a study wrote into ``folder`` (``runs.parquet`` or ``runs.csv``)."""
    folder = Path(folder)
    if (folder / "runs.parquet").exists():
        frame = pd.read_parquet(folder / "runs.parquet")
        return frame.astype({c: object for c in ("covered", "detected", "generated", "kept",
                                                 "exact")})
    if (folder / "runs.csv").exists():
        return pd.read_csv(folder / "runs.csv")
    raise FileNotFoundError(f"{folder}: no runs.parquet or runs.csv")


def _write_figures(table: pd.DataFrame, metrics: dict[str, Any], out: Path) -> dict[str, Path]:
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import evaluation as figs
    from ..reports import PNG_METADATA

    files = {}
    for name, fig in figs.study_figures(table, metrics).items():
        path = out / f"{name}.png"
        fig.savefig(path, dpi=110, metadata=PNG_METADATA)
        plt.close(fig)
        files[name] = path
    return files


def evaluate(scenarios: Iterable[str] | None = None, *, quick: bool = False,
             sizes: Sequence[float] | None = None, noise: Sequence[float] | None = None,
             seeds: int | None = None, draws: int | None = None, mismatch: float = 0.2,
             duration: float | None = None, workers: int | None = None,
             scheduler: str | None = None, out: str | os.PathLike[str] | None = None,
             model: TemporalCausalGraph | str | None = None,
             config: MonitorConfig | None = None, progress: bool = False,
             figures: bool = True, first_seed: int = 0, first_draw: int = 0,
             assumptions: str = "robust", identify: bool = False,
             pre_fault: float | None = None) -> EvaluationResult:
    """Run the evaluation study with model mismatch (docs/evaluation.md).

    Parameters
    ----------
    scenarios : iterable of str, optional
        Default: nominal and every scenario of a fault of the model
        (:func:`~.grid.default_scenarios`).
    quick : bool
        The small grid :data:`~.grid.QUICK` instead of :data:`~.grid.FULL` for the
        axes not given.
    sizes, noise, seeds, draws, duration, pre_fault
        Axes of the grid (:func:`~.grid.build_grid`); None: the chosen grid's
        (``pre_fault`` 30 s in both: :data:`~.grid.PRE_FAULT`).
    first_seed, first_draw : int
        Start of the seed and draw blocks (default 0).
    mismatch : float
        ``m`` in [0, 0.9]: plant coefficients are multiplied by factors uniform in
        [1 - m, 1 + m] (docs/evaluation.md section 2).
    workers, scheduler
        Where the runs execute (:func:`run_specs`).
    out : path, optional
        Folder for ``runs.parquet``, ``metrics.json``, ``draws.csv``,
        ``lost_runs.csv`` and the figures (None: write nothing).
    model, config
        Diagnosis model and monitor settings (default: the package's defaults); the
        model may also be named: ``'cooling'`` or ``'cooling_all'`` (every fault the
        plant can take, :func:`~transcend_lab.pipeline.resolve_model`).
    identify : bool, default False
        Fault identification in every detected run (about 2 s each; the
        ``top_fault`` and size columns, docs/identification.md).
    assumptions : {'robust', 'paper'}
        The diagnosis assumptions (:class:`~transcend_lab.pipeline.Assumptions`;
        default ``'robust'``, the default of ``tl.diagnose``); ``'paper'`` measures
        the paper's method on the same grid.
    progress : bool
        tqdm progress bar on stderr.
    figures : bool
        Write the figures into ``out``.

    Returns
    -------
    EvaluationResult

    Raises
    ------
    ValueError
        For a bad argument (named); SchedulerError if ``scheduler`` is unreachable.
    """
    base = QUICK if quick else FULL
    grid = {"sizes": base.sizes if sizes is None else tuple(sizes),
            "noise": base.noise if noise is None else tuple(noise),
            "seeds": base.seeds if seeds is None else seeds,
            "draws": base.draws if draws is None else draws,
            "mismatch": mismatch,
            "duration": base.duration if duration is None else duration,
            "pre_fault": base.pre_fault if pre_fault is None else pre_fault}
    Assumptions.named(assumptions)  # a bad name fails before any run
    model_name = model if isinstance(model, str) else "cooling" if model is None else "custom"
    if isinstance(model, str):
        from ...pipeline import resolve_model

        if model not in ("cooling", "cooling_all"):
            raise ValueError(f"model: the evaluation simulates the cooling system; expected "
                             f"'cooling', 'cooling_all' or a TemporalCausalGraph, got {model!r}")
        model = resolve_model(model, assumptions)
    params = None if model is None else {*map(str, model.params()),
                                         *map(str, model.fast_params())}
    specs = build_grid(scenarios, **grid, first_seed=first_seed, first_draw=first_draw,
                       params=params)
    folder = None if out is None else Path(out)
    if folder is not None and folder.exists() and not folder.is_dir():
        raise ValueError(f"out: {folder} exists and is not a folder")
    t0 = time.perf_counter()
    table = run_specs(specs, workers=workers, scheduler=scheduler, model=model, config=config,
                      progress=progress, assumptions=assumptions, identify=identify)
    elapsed = time.perf_counter() - t0
    metrics = summarize(table)
    metrics["settings"] = {
        "scenarios": sorted(set(table["scenario"]), key=list(table["scenario"]).index),
        **{k: (list(v) if isinstance(v, tuple) else v) for k, v in grid.items()},
        "quick": bool(quick), "first_seed": first_seed, "first_draw": first_draw,
        "assumptions": assumptions, "identify": bool(identify), "model": model_name,
        "engine": ("serial" if scheduler is None and workers == 0 else
                   scheduler or f"LocalCluster({workers or os.cpu_count()} workers)"),
    }
    metrics["elapsed_s"] = elapsed
    metrics["runs_per_second"] = len(table) / elapsed if elapsed > 0 else None
    result = EvaluationResult(table, metrics, folder)
    if folder is None:
        return result
    folder.mkdir(parents=True, exist_ok=True)
    result.files["runs"] = _write_runs(table, folder)
    draws_used = sorted(set(int(d) for d in table["draw"]))
    path = folder / "draws.csv"
    draws_frame(draws_used, mismatch).to_csv(path)
    result.files["draws"] = path
    path = folder / "lost_runs.csv"
    lost_runs(table).to_csv(path, index=False)
    result.files["lost_runs"] = path
    path = folder / "metrics.json"
    path.write_text(json.dumps(to_jsonable(metrics), indent=1, sort_keys=False) + "\n")
    result.files["metrics"] = path
    if figures:
        result.files.update(_write_figures(table, metrics, folder))
    return result


def format_summary(metrics: dict[str, Any]) -> str:
    """The per-scenario table of a study as text (what ``transcend-lab evaluate`` prints).

    Rates as fractions, times in s after the fault starts; '-' where nothing was
    counted (e.g. no kept rate for the nominal scenario).  Followed by the lost runs
    by scenario and rule@signal, the runs that raised and the runs whose fault the
    drawn plant cannot have (column n/a).
    """
    table = scenario_table(metrics)

    def cell(v: Any, col: str) -> str:
        if v is None or (isinstance(v, float) and v != v):
            return "-"
        if col in ("runs", "errors", "n/a"):
            return str(int(v))
        return f"{v:.3f}" if col in ("kept", "FP", "FN", "exact", "utility") else f"{v:.2f}"

    cols = list(table.columns)
    width = max(len(str(i)) for i in table.index)
    lines = [f"{'scenario':<{width}}  " + "  ".join(f"{c:>9}" for c in cols)]
    for name, row in table.iterrows():
        lines.append(f"{name:<{width}}  " + "  ".join(f"{cell(row[c], c):>9}" for c in cols))
    lost = metrics.get("lost") or {}
    n_lost = sum(sum(v.values()) for v in lost.values())
    lines.append(f"lost runs (true fault refuted in a detected run): {n_lost}")
    for sc, rules in lost.items():
        lines.append(f"  {sc}: " + ", ".join(f"{k} x{v}" for k, v in rules.items()))
    errors = metrics.get("errors_by_scenario") or {}
    if errors:
        lines.append(f"runs that raised: {metrics.get('errors', 0)}")
        for sc, msgs in errors.items():
            for msg, n in msgs.items():
                lines.append(f"  {sc}: {n} x {msg}")
    na = metrics.get("not_applicable_by_scenario") or {}
    if na:
        lines.append(f"runs not applicable (left out of every rate): "
                     f"{metrics.get('not_applicable', 0)}")
        for sc, msgs in na.items():
            for msg, n in msgs.items():
                lines.append(f"  {sc}: {n} x {msg}")
    return "\n".join(lines)
