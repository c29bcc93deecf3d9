"""The ``transcend-lab`` command line (docs/formats.md sections 4-5).

Subcommands
-----------
``reproduce [--smoke] [NAME ...]``
    Run the notebooks into ``reports/NAME/`` and write ``reports/index.html``
    (:func:`transcend_lab.lab.reports.run_notebooks`); exit 1 listing any failure.
``simulate SCENARIO -o PATH.csv [--seed N]``
    Write a simulated recording (``PATH.csv`` and its ``PATH.json`` sidecar).
``diagnose PATH.csv [--json] [--model NAME_OR_FILE] [--sep CHAR] [--no-identify]``
    Run the whole pipeline on a recording (:func:`run_diagnose`):
    the symbol table per step, the candidate set after each step and the
    ranked fault identification of the final candidates, or with ``--json``
    exactly one JSON object on stdout (everything else on stderr).
``evaluate [--quick] [--scenarios ...] [--seeds N] [--sizes ...] [--mismatch M] ... -o DIR``
    The evaluation sweep (``--workers N`` or ``--scheduler ADDRESS``) with model mismatch on Dask
    (:func:`transcend_lab.lab.evaluation.evaluate`, docs/evaluation.md).

Each subcommand is one ``add_<name>(subparsers)`` function that declares its
arguments and sets ``handler`` to a ``cmd_<name>(args) -> int`` function; to add
one, write the pair and append ``add_<name>`` to
:data:`SUBCOMMANDS`.  Mistakes in the user's input (an unknown notebook or
scenario, a bad path) exit with status 2 and one line on stderr, no traceback:
handlers raise :class:`UsageError` (or ``ValueError``/``OSError`` from the
library, which name the bad argument) and :func:`main` turns them into that line.

Examples
--------
>>> main(["simulate", "nominal", "-o", "recording.txt"])
2
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, NoReturn

__all__ = ["main", "build_parser", "UsageError", "SUBCOMMANDS", "cmd_reproduce", "cmd_simulate",
           "cmd_diagnose", "cmd_evaluate"]

PROG = "transcend-lab"


class UsageError(Exception):
    """A mistake in the command-line input: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, but errors are one line (``transcend-lab: error: ...``), status 2."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: error: {message}")


def _err(message: str) -> None:
    print(message, file=sys.stderr)


# --------------------------------------------------------------------------- reproduce
def add_reproduce(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="run the notebooks and write reports/",
                       description="Run the notebooks with papermill into reports/NAME/ "
                       "(executed notebook, HTML, PNG figures, metrics.json) and write "
                       "reports/index.html. Exit status 1 if any notebook fails. A notebook "
                       "on benchmark data whose files are not in the data cache is skipped "
                       "with the reason (exit status 0), unless --download fetches them.")
    p.add_argument("names", nargs="*", metavar="NAME",
                   help="notebook names or unique prefixes, e.g. 02 (default: all)")
    p.add_argument("--smoke", action="store_true", help="small, fast runs (under 60 s each)")
    p.add_argument("--seed", type=int, default=0, help="the notebooks' seed (default 0)")
    p.add_argument("--reports-dir", type=Path, default=None,
                   help="output folder (default: the project's reports/)")
    p.add_argument("--download", action="store_true",
                   help="fetch the benchmark files a notebook needs (SKAB, GPL-3.0, from its "
                   "repository at the pinned commit, SHA-256 checked) into the data cache "
                   "($TRANSCEND_LAB_DATA, else pooch's user cache) before running it")
    p.set_defaults(handler=cmd_reproduce)


#: Per-cell timeout (s) for ``reproduce``: the slowest full-mode cell takes well under a
#: minute, so a cell past this lost its kernel message and the notebook is run again.
REPRODUCE_CELL_TIMEOUT = 600.0


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Run the notebooks; 0 when all succeed or are skipped for missing benchmark data
    (listed), 1 (listing them) when any fails."""
    from ..core.paths import REPORTS_DIR
    from . import reports

    reports_dir = args.reports_dir or REPORTS_DIR
    results = reports.run_notebooks(args.names or None, smoke=args.smoke,
                                    reports_dir=reports_dir, seed=args.seed, log=_err,
                                    timeout=REPRODUCE_CELL_TIMEOUT, download=args.download)
    index = Path(reports_dir) / "index.html"
    skipped = [r for r in results if getattr(r, "skipped", None)]
    failed = [r for r in results if not r.ok and r not in skipped]
    ok = len(results) - len(failed) - len(skipped)
    print(f"{ok} of {len(results)} notebooks ok"
          + (f", {len(skipped)} skipped (benchmark data not in the cache)" if skipped else "")
          + f"; see {index}")
    for r in skipped:
        _err(f"skipped {r.name}: {r.skipped}")
    if failed:
        _err("failed notebooks:")
        for r in failed:
            _err(f"  {r.name}: {r.error} (see {r.folder / (r.name + '.ipynb')})")
        return 1
    return 0


# --------------------------------------------------------------------------- simulate
def add_simulate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="write a simulated testbed recording",
                       description="Simulate a testbed scenario and write PATH.csv with its "
                       "PATH.json sidecar.")
    p.add_argument("scenario", metavar="SCENARIO",
                   help="scenario name, e.g. nominal, large_leak, small_leak")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="PATH.csv",
                   help="CSV file to write (the JSON sidecar goes beside it)")
    p.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    p.set_defaults(handler=cmd_simulate)


def cmd_simulate(args: argparse.Namespace) -> int:
    """Write ``testbed.simulate(scenario, seed=seed)`` to ``args.output``."""
    out: Path = args.output
    if out.suffix.lower() != ".csv":
        raise UsageError(f"-o: expected a path ending in .csv, got {str(out)!r}")
    if out.exists() and out.is_dir():
        raise UsageError(f"-o: {out} is a folder")
    from ..systems.cooling import testbed

    scenarios = getattr(testbed, "SCENARIOS", None)
    if scenarios is not None and args.scenario not in scenarios:
        raise UsageError(f"SCENARIO: unknown scenario {args.scenario!r}; choose from "
                         f"{', '.join(sorted(scenarios))}")
    out.parent.mkdir(parents=True, exist_ok=True)
    recording = testbed.simulate(args.scenario, seed=args.seed)
    recording.to_csv(out)
    print(f"wrote {out} and {out.with_suffix('.json')}")
    return 0


# --------------------------------------------------------------------------- diagnose
def add_diagnose(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("diagnose", help="diagnose a recording (CSV + JSON sidecar)",
                       description="Run the whole TRANSCEND pipeline on PATH.csv (and its "
                       "PATH.json sidecar, docs/formats.md sections 1-3): the symbol table per "
                       "diagnosis step and the candidate set after each step.")
    p.add_argument("path", type=Path, metavar="PATH.csv", help="the recording to diagnose")
    p.add_argument("--json", action="store_true", dest="as_json",
                   help="print exactly one JSON object on stdout (anything else on stderr)")
    p.add_argument("--assumptions", choices=("robust", "paper"), default="robust",
                   help="robust (default): faults may develop over seconds, quick storage "
                   "elements may look like jumps, uncertain coupling signs are unknown; "
                   "paper: the paper's abrupt-fault method (docs/signals.md section 10)")
    # --- real data (docs/real_data.md) ---
    p.add_argument("--model", default="cooling", metavar="NAME_OR_FILE",
                   help="diagnosis model: cooling (default: the paper's fault set), "
                   "cooling_all (every fault the plant can take, the upper-hose leak and the "
                   "air pocket too), skab, three_tank, or a .toml model file")
    p.add_argument("--sep", default=None, metavar="CHAR",
                   help="field separator of the CSV file (default: detected from the header)")
    p.add_argument("--no-identify", action="store_false", dest="identify",
                   help="skip fault identification (the ranked fit of each final candidate)")
    p.set_defaults(handler=cmd_diagnose)


def run_diagnose(path: str | os.PathLike[str], as_json: bool = False, *,
                 stdout: IO[str] | None = None, stderr: IO[str] | None = None,
                 assumptions: str = "robust", model: str = "cooling",
                 sep: str | None = None, identify: bool = True) -> int:
    """``transcend-lab diagnose PATH.csv [--json]``: print the diagnosis of a recording file.

    Parameters
    ----------
    path : str or PathLike
        The CSV file (its JSON sidecar beside it); only read, never modified.
    as_json : bool
        Print exactly one JSON object (:func:`transcend_lab.pipeline.to_json`) instead of the text
        table (:func:`transcend_lab.pipeline.format_text`).
    stdout, stderr : file, optional
        Where the output and the error line go (default ``sys.stdout``,
        ``sys.stderr``).
    model : str
        ``cooling`` (default), a shipped model name (``skab``, ``three_tank``) or a
        ``.toml`` model file (docs/real_data.md section 4).
    sep : str, optional
        Field separator (default: detected).  Warnings (e.g. a missing sidecar) go to stderr as
        ``transcend-lab: warning: ...`` lines, only when the run succeeds.
    identify : bool
        Fault identification of the final candidates (``--no-identify`` turns
        it off): the ranked table after the final candidates, the
        ``"identification"`` key of the JSON object.

    Returns
    -------
    int
        0 on success (also when nothing is detected); 2 for a bad file (one
        line ``transcend-lab: error: ...`` on stderr naming the file, column
        and row, no traceback).
    """
    import dataclasses
    import json
    import warnings

    from .. import pipeline
    from ..core.recording import read_csv
    from ..model.loader import ModelFile

    out = sys.stdout if stdout is None else stdout
    err = sys.stderr if stderr is None else stderr
    p = Path(path)
    if sep in ("\\t", "tab"):       # a shell passes --sep '\t' as two characters
        sep = "\t"
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if p.is_dir():
                raise ValueError(f"{p}: is a folder, expected a CSV file")
            if p.suffix.lower() in (".json", ".toml"):
                raise ValueError(f"{p}: expected the recording's CSV file, not a "
                                 f"{p.suffix.lower()[1:].upper()} file (a sidecar NAME.json "
                                 f"is read beside NAME.csv, a model file goes to --model)")
            spec = pipeline.resolve_model(model, assumptions)
            if isinstance(spec, ModelFile):
                if sep is not None:
                    spec = dataclasses.replace(spec, recording={**spec.recording, "sep": sep})
                run = pipeline.diagnose_recording(p, model=spec, assumptions=assumptions,
                                                  identify=identify)
            elif sep is not None:
                rec = read_csv(p, sep=sep)          # its origin names p in errors
                run = pipeline.diagnose_recording(rec, model=spec,
                                                  assumptions=assumptions,
                                                  identify=identify)
            else:
                run = pipeline.diagnose_recording(p, model=spec, assumptions=assumptions,
                                                  identify=identify)
    except (ValueError, TypeError, OSError, UnicodeDecodeError) as exc:
        text = str(exc).strip().splitlines()
        print(f"{PROG}: error: {text[0] if text else type(exc).__name__}", file=err)
        return 2
    for w in caught:
        lines = str(w.message).strip().splitlines()
        print(f"{PROG}: warning: {lines[0] if lines else w.category.__name__}", file=err)
    if as_json:
        out.write(json.dumps(run.to_json()) + "\n")
    else:
        out.write(pipeline.format_text(run.result, run.trace, source=str(p)) + "\n")
    return 0


def cmd_diagnose(args: argparse.Namespace) -> int:
    """:func:`run_diagnose`; 0 on success, 2 (one line on stderr) for a bad file.

    The real stdout is handed to ``run_diagnose`` and everything else that
    would be printed while it runs is sent to stderr, so that with ``--json``
    stdout holds exactly one JSON object.
    """
    out, err = sys.stdout, sys.stderr
    with contextlib.redirect_stdout(err):
        extra = {}  # only what differs from the defaults (the call stays as before)
        if args.model != "cooling":
            extra["model"] = args.model
        if args.sep is not None:
            extra["sep"] = args.sep
        if args.assumptions != "robust":
            extra["assumptions"] = args.assumptions
        if not args.identify:
            extra["identify"] = False
        return run_diagnose(args.path, args.as_json, stdout=out, stderr=err, **extra)


# --------------------------------------------------------------------------- evaluate
# (issue 10: the evaluation study; transcend_lab.lab.evaluation, docs/evaluation.md)
def add_evaluate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluation sweep with model mismatch (Dask)",
                       description="Simulate every run of a grid (scenario x fault size x "
                       "noise level x seed x plant-parameter draw) on a testbed whose plant "
                       "parameters are perturbed, diagnose it with the unchanged model, and "
                       "write DIR/runs.parquet, DIR/metrics.json, DIR/lost_runs.csv, "
                       "DIR/draws.csv and the figures (docs/evaluation.md).")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="DIR",
                   help="folder for the study's files")
    p.add_argument("--quick", action="store_true",
                   help="the small grid: every default scenario, sizes 0.5 and 1, 2 seeds x 2 "
                   "draws")
    p.add_argument("--scenarios", nargs="+", metavar="NAME", default=None,
                   help="scenario names (default: nominal and one per fault of the model)")
    p.add_argument("--seeds", type=int, default=None, metavar="N",
                   help="noise seeds per cell (default 4; --quick 2)")
    p.add_argument("--draws", type=int, default=None, metavar="N",
                   help="plant-parameter draws per cell (default 10; --quick 2)")
    p.add_argument("--first-seed", type=int, default=0, metavar="K",
                   help="first noise seed (default 0): --first-seed 4 --seeds 4 runs seeds 4-7")
    p.add_argument("--first-draw", type=int, default=0, metavar="K",
                   help="first plant draw (default 0): --first-draw 5 --draws 5 runs draws "
                   "5-9, plants not used before")
    p.add_argument("--sizes", type=float, nargs="+", default=None, metavar="F",
                   help="fault sizes as factors of each scenario's documented size "
                   "(default 0.1 0.25 0.5 1 2; --quick 0.5 1)")
    p.add_argument("--noise", type=float, nargs="+", default=None, metavar="S",
                   help="sensor noise scales (default 0.5 1 2; --quick 1)")
    p.add_argument("--mismatch", type=float, default=0.2, metavar="M",
                   help="plant coefficients x U[1-M, 1+M], M in [0, 0.9] (default 0.2)")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="length of every recording [s] (default: each scenario's)")
    p.add_argument("--pre-fault", type=float, default=None, metavar="S",
                   help="fault-free time before the fault [s]; the nominal window ends "
                   "2 s before it (default 30)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="worker processes of a local Dask cluster on 127.0.0.1 "
                       "(default: the CPU count; 0: serially in this process)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="tcp://HOST:PORT of a running Dask scheduler")
    p.add_argument("--assumptions", choices=("robust", "paper"), default="robust",
                   help="diagnosis assumptions (default robust; paper: the paper's method, "
                   "docs/signals.md section 10)")
    p.add_argument("--model", choices=("cooling", "cooling_all"), default="cooling",
                   help="diagnosis model: cooling (default: the paper's fault set) or "
                   "cooling_all (every fault the plant can take); the default scenarios are "
                   "those of the model's faults")
    p.add_argument("--identify", action="store_true",
                   help="also fit the final candidates (fault identification, about 2 s per "
                   "detected run; docs/identification.md): metrics.json's top1_rate, "
                   "median_size_error and interval_coverage are null without it")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(handler=cmd_evaluate)


def cmd_evaluate(args: argparse.Namespace) -> int:
    """Run :func:`transcend_lab.lab.evaluation.evaluate`; print the per-scenario table."""
    from .evaluation import grid as _grid
    from .evaluation import runner

    out: Path = args.output
    if out.exists() and not out.is_dir():
        raise UsageError(f"-o: {out} exists and is not a folder")
    if args.scheduler is not None:
        runner.check_scheduler_address(args.scheduler)
    if args.workers is not None and args.workers < 0:
        raise UsageError(f"--workers: expected an int >= 0, got {args.workers}")
    # check the grid before any cluster starts
    base = _grid.QUICK if args.quick else _grid.FULL
    params = None
    if args.model != "cooling":
        from ..systems.cooling.constants import FAULT_PARAMETERS

        params = FAULT_PARAMETERS
    _grid.build_grid(args.scenarios, sizes=args.sizes or base.sizes,
                     noise=args.noise or base.noise,
                     seeds=base.seeds if args.seeds is None else args.seeds,
                     draws=base.draws if args.draws is None else args.draws,
                     mismatch=args.mismatch, duration=args.duration,
                     pre_fault=base.pre_fault if args.pre_fault is None else args.pre_fault,
                     first_seed=args.first_seed, first_draw=args.first_draw, params=params)
    extra = {} if args.model == "cooling" else {"model": args.model}
    res = runner.evaluate(args.scenarios, quick=args.quick, sizes=args.sizes, noise=args.noise,
                          seeds=args.seeds, draws=args.draws, mismatch=args.mismatch,
                          duration=args.duration, pre_fault=args.pre_fault,
                          first_seed=args.first_seed, first_draw=args.first_draw,
                          workers=args.workers,
                          scheduler=args.scheduler, out=out, progress=not args.no_progress,
                          assumptions=args.assumptions, identify=args.identify, **extra)
    print(runner.format_summary(res.metrics))
    print(f"wrote {', '.join(str(p) for p in res.files.values())}")
    return 0


# --------------------------------------------------------------------------- main
#: One entry per subcommand, in help order.
SUBCOMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [add_reproduce, add_simulate,
                                                                    add_diagnose]
SUBCOMMANDS.append(add_evaluate)  # issue 10


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand of :data:`SUBCOMMANDS`."""
    parser = _Parser(prog=PROG, description="TRANSCEND workbench: reproduce the paper's "
                     "figures, simulate recordings, diagnose faults.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``transcend-lab``; returns the exit status.

    0 success, 1 a task failed (e.g. a notebook), 2 bad input (one line on stderr).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(None if argv is None else list(argv))
        return int(args.handler(args))
    except UsageError as exc:
        msg = str(exc)
        _err(msg if msg.startswith(PROG) else f"{PROG}: error: {msg}")
        return 2
    except (ValueError, OSError) as exc:
        text = str(exc).strip().splitlines()
        _err(f"{PROG}: error: {text[0] if text else type(exc).__name__}")
        return 2
    except KeyboardInterrupt:
        _err(f"{PROG}: interrupted")
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
