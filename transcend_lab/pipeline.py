"""The whole pipeline: a recording in, the step-by-step TRANSCEND diagnosis out.

``diagnose(recording)`` wires the two halves of Manders et al. (2000, Fig. 1):
the signal-to-symbol transformation (:func:`transcend_lab.monitor.signal_to_symbol`:
median filter, GLR detection, '?' label, FIR slope, suspension; one
:class:`~transcend_lab.core.symbols.Feature` per signal per 1 s diagnosis step) and
the fault-isolation engine (:class:`transcend_lab.diagnosis.engine.Transcend`:
hypothesis generation at the first alarm, prediction, progressive refinement)
on the cooling system's temporal causal graph
(:func:`transcend_lab.systems.cooling.model.cooling_model`) by default.

This module only wires: the stages live in their own packages, and the renderings
behind ``transcend-lab diagnose PATH.csv [--json]`` (docs/formats.md sections 4-5),
:func:`format_text` and :func:`to_json`, in :mod:`transcend_lab.diagnosis.report`
(re-exported here); ``transcend_lab.lab.cli.run_diagnose`` is the command itself.

Only the model's measurements are monitored (other sensor columns are
ignored); a recording without one of them is refused, naming the column.

Diagnose your own recording (text for the README)
-------------------------------------------------
1. Write ``NAME.csv`` with the header ``time,T1,T2,P1,P2`` (more columns are
   ignored): time in s, uniformly sampled and increasing; T1 (thermostat
   housing) and T2 (intake manifold) in degC; P1 (intake manifold) and P2
   (lower hose after the radiator) in kPa absolute; no empty cells, no text.
2. Put ``NAME.json`` beside it: ``{"sample_time": 0.02, "nominal_window":
   [0.0, 8.0]}`` -- the nominal window is a fault-free steady stretch from
   which the nominal values and noise levels are estimated.  Without the
   sidecar the sample time is inferred and the first 20 % of the record is
   taken as nominal (a warning says so): make sure it is fault-free.
3. Run ``transcend-lab diagnose NAME.csv`` (or ``--json`` for one JSON object,
   docs/formats.md sections 4-5).  A bad file exits with status 2 and one line naming
   the file, column and row.
4. Read the output: the first alarm time; then one line per 1 s diagnosis
   step (step 0 holds the first alarm) with each signal's symbols -- ``?``
   an abrupt change, then the magnitude (``+`` high, ``-`` low, ``0``
   normal) and, from step 1 on, the slope -- and the fault candidates still
   consistent after that step (``PARAM+``/``PARAM-``, docs/cooling_model.md section 8);
   ``*`` marks a signal whose transient monitoring has been suspended; the
   refuted hypotheses with the reason; the final candidates.  A single
   remaining candidate is a diagnosis; several mean these observations
   cannot separate them (e.g. ``Irad_out+`` next to ``Rleak-`` for a leak).

Examples
--------
>>> import transcend_lab as tl
>>> from transcend_lab.systems.cooling.model import PAPER_FAULTS
>>> rec = tl.testbed.simulate('large_leak', seed=0, duration=30.0)
>>> run = diagnose_recording(rec, assumptions='paper')       # the paper's Fig. 5
>>> run.trace.detected_at, [str(f) for f in run.result.candidates]
(10.04, ['Irad_out+', 'Rleak-'])
>>> [str(f) for f in diagnose_recording(rec).result.candidates]   # robust (default)
['Irad_out+', 'Irad_out-', 'Rhose_up-', 'Rleak-', 'Rrad+']
>>> to_json(run.result, run.trace)['steps'][0]['features']['P2']
{'magnitude': '-', 'slope': None, 'jump': True}
"""

from __future__ import annotations

import dataclasses
import difflib
import os
import warnings
from dataclasses import dataclass, replace
from typing import Any

import pandas as pd

from .core.recording import Recording, convert_units, read_csv
from .core.symbols import Fault
from .diagnosis.engine import DEVELOPMENT_TIME, DiagnosisResult, Transcend
from .diagnosis.report import format_text, to_json
from .diagnosis.signatures import jump_measurements as model_jump_signals
from .model.loader import ModelFile
from .model.loader import load_model as _read_model_file
from .model.tcg import TemporalCausalGraph
from .monitor import OUTLIER_CLIP, MonitorConfig, SymbolTrace, signal_to_symbol
from .systems import model_path
from .systems.cooling.constants import FAULT_PARAMETERS as _COOLING_FAULTS
from .systems.cooling.constants import SENSORS as _COOLING_SENSORS
from .systems.cooling.model import JUMP_RESOLUTION, MEDIAN_REACH, cooling_model

# --- fault identification (docs/identification.md) ---------------------------------------


def identify_candidates(recording: Recording, result: DiagnosisResult,
                        trace: SymbolTrace | None = None,
                        model: TemporalCausalGraph | None = None) -> list[dict[str, Any]]:
    """Fault identification of the final candidates (:func:`transcend_lab.identify`).

    Only the cooling system has a quantitative model: for a diagnosis model
    that does not measure T1, T2, P1, P2 the list is empty.  ``[]`` also when
    nothing was detected or no candidate remains.

    Examples
    --------
    >>> import transcend_lab as tl
    >>> run = diagnose_recording(tl.testbed.simulate('nominal', duration=20.0), identify=False)
    >>> identify_candidates(run.recording, run.result, run.trace)
    []
    """
    if not _has_plant_model(model):
        return []
    # imported here: the plant model and scipy.stats cost a diagnosis without one 0.5 s
    from .systems.cooling.identification import identify

    return identify(recording, result, trace=trace)


def _has_plant_model(model: TemporalCausalGraph | None) -> bool:
    """Whether identification has a quantitative model: the cooling system's sensors."""
    return model is None or set(model.measurements) == {s.name for s in _COOLING_SENSORS}
# -------------------------------------------------------------------------------------------

__all__ = ["diagnose", "diagnose_recording", "PipelineRun", "load_recording", "format_text",
           "to_json", "monitor_config_for", "model_jump_signals", "Assumptions", "ROBUST",
           "PAPER", "resolve_model", "read_for_model", "model_monitor_config", "load_model",
           "identify_candidates"]


# --------------------------------------------------------------------------- input


def load_recording(recording: Recording | str | os.PathLike[str] | pd.DataFrame) -> Recording:
    """A validated :class:`~transcend_lab.core.recording.Recording` from any accepted input.

    Parameters
    ----------
    recording : Recording, path or DataFrame
        A Recording is returned as is; a path (``str`` or ``PathLike``) is read
        with :func:`~transcend_lab.core.recording.read_csv` (its JSON sidecar
        beside it); a DataFrame (``time`` first) goes through
        :meth:`Recording.from_frame` (sample time inferred, nominal window the
        first 20 %).

    Raises
    ------
    TypeError
        For any other type.
    ValueError, FileNotFoundError
        From the recording validation (file, column and row named).

    Examples
    --------
    >>> import pandas as pd
    >>> import warnings
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter('ignore')
    ...     rec = load_recording(pd.DataFrame({'time': [0.0, 0.5, 1.0], 'P2': [1.0, 1.0, 1.0]}))
    >>> rec.sample_time, rec.nominal_window
    (0.5, (0.0, 0.2))
    """
    if isinstance(recording, Recording):
        return recording
    if isinstance(recording, (str, os.PathLike)):
        return read_csv(recording)
    if isinstance(recording, pd.DataFrame):
        rec = Recording.from_frame(recording)
        warnings.warn(f"recording: a bare DataFrame has no metadata; sample time inferred as "
                      f"{rec.sample_time:.6g} s, nominal window = first 20 % "
                      f"{list(rec.nominal_window)} s", UserWarning, stacklevel=3)
        return rec
    raise TypeError(f"recording: expected a Recording, a path to a CSV file or a DataFrame, "
                    f"got {type(recording).__name__}")


def _source(rec: Recording) -> str:
    return str(rec.origin or rec.meta.get("origin") or rec.meta.get("path") or "recording")


def _naming(exc: ValueError, src: str | None) -> ValueError:
    """``exc`` with the file's name in front (in place of a generic ``recording:``)."""
    msg = str(exc)
    if src is None or msg.startswith(src):
        return exc
    if msg.startswith("recording: "):
        msg = msg[len("recording: "):]
    return ValueError(f"{src}: {msg}")


def monitor_config_for(recording: Recording, model: TemporalCausalGraph,
                       config: MonitorConfig | None = None,
                       source: str | None = None) -> MonitorConfig:
    """The monitor configuration restricted to the model's measurements.

    ``config.signals`` None (the default) becomes the model's measurements in
    the recording's column order; every measurement of the model must be a
    column of the recording.  ``config.jump_signals`` None (the default)
    becomes :func:`model_jump_signals` of the model (the '?' test runs only
    where a modelled fault can change a measurement abruptly; P1 and P2 for
    the cooling model); a tuple set by the user is kept as given (pass every
    signal to test them all).

    Raises
    ------
    ValueError
        Naming the recording and the missing column(s).
    TypeError
        If ``config`` is not a MonitorConfig.

    Examples
    --------
    >>> import transcend_lab as tl
    >>> rec = tl.testbed.simulate('nominal', duration=5.0)
    >>> cfg = monitor_config_for(rec, tl.cooling_model())
    >>> cfg.signals, cfg.jump_signals
    (('T1', 'T2', 'P1', 'P2'), ('P1', 'P2'))
    """
    cfg = config if config is not None else MonitorConfig.paper_seconds()
    if not isinstance(cfg, MonitorConfig):
        raise TypeError(f"config: expected a MonitorConfig, got {type(cfg).__name__}")
    meas = list(model.measurements)
    missing = [m for m in meas if m not in recording.signals]
    if missing:
        raise ValueError(f"{source or _source(recording)}: missing column(s) {missing}: the "
                         f"diagnosis model measures {meas}, the recording has "
                         f"{recording.signals}")
    if cfg.signals is None:
        cfg = replace(cfg, signals=tuple(s for s in recording.signals if s in meas))
    if cfg.jump_signals is None:
        js = set(model_jump_signals(model))
        cfg = replace(cfg, jump_signals=tuple(s for s in cfg.signals if s in js))
    return cfg


# --------------------------------------------------------------------------- pipeline


@dataclass(frozen=True)
class PipelineRun:
    """Everything one run of the pipeline produced.

    Attributes
    ----------
    recording : Recording
        The validated input.
    trace : SymbolTrace
        The monitor's symbols (one row per step and signal).
    result : DiagnosisResult
        The engine's output (candidates per step, final candidates).
    config : MonitorConfig
        The monitor configuration used (restricted to the model's measurements).
    """

    recording: Recording
    trace: SymbolTrace
    result: DiagnosisResult
    config: MonitorConfig

    def text(self) -> str:
        """:func:`format_text` of this run."""
        return format_text(self.result, self.trace, source=_source(self.recording))

    def to_json(self) -> dict[str, Any]:
        """:func:`to_json` of this run."""
        return to_json(self.result, self.trace)


@dataclass(frozen=True)
class Assumptions:
    """What the diagnosis assumes about faults and about its own resolution.

    The paper's method assumes abrupt faults and a model whose every sign holds.
    Measured over plants that differ from the model and faults that develop over
    seconds (the evaluation sweep), the attributes below decide whether the true
    fault survives and whether fault-free data stay silent; :data:`ROBUST` (the
    default of :func:`diagnose`, :func:`diagnose_recording`, the command line and
    the evaluation) relaxes each on physical grounds; :data:`PAPER` keeps the
    paper's, under which its
    Fig. 5 and Fig. 6 results come out exactly (docs/signals.md section 10).
    The components themselves (``cooling_model``, ``Transcend``,
    ``MonitorConfig``) default to the paper's method, so that each reproduces
    the paper on its own.

    Attributes
    ----------
    jump_resolution : float or None
        Storage elements faster than this [s] are *quick*: a '?' of the sign of
        their first-order response is consistent (``cooling_model(jump_resolution=)``).
    ringing_resolution : float or None
        Inertances whose change shows only as a ringing with a half-period below
        this [s] have an unresolved direction (``cooling_model(ringing_resolution=)``).
    negligible_as : {'unknown', 'drop'}
        Couplings whose sign the nominal sensitivities cannot fix: kept with an
        unknown sign, or dropped (``cooling_model(negligible_as=)``).
    development_time : float
        Seconds after the first alarm during which a slope that continues the
        deviation does not refute (``Transcend(development_time=)``).
    suspend_settled : bool
        Suspend a signal whose first slope is already '0'
        (``MonitorConfig(suspend_settled=)``).
    reference_correction : bool
        The two-sample GLR: the nominal mean is an estimate from the nominal window
        (``MonitorConfig(reference_correction=)``).
    outlier_clip : float or None
        The GLR decides on residuals clipped at this many noise sigmas, so that
        an outlier the median filter lets through cannot raise an alarm alone
        (``MonitorConfig(glr_clip=)``).

    Examples
    --------
    >>> PAPER.development_time, ROBUST.development_time
    (0.0, 2.0)
    >>> sorted(map(str, PAPER.model().params()))[:3]
    ['Grad', 'Hpump', 'Irad_out']
    """

    jump_resolution: float | None = JUMP_RESOLUTION
    ringing_resolution: float | None = MEDIAN_REACH
    negligible_as: str = "unknown"
    development_time: float = DEVELOPMENT_TIME
    suspend_settled: bool = True
    reference_correction: bool = True
    outlier_clip: float | None = OUTLIER_CLIP

    def model(self, **options: Any) -> TemporalCausalGraph:
        """The cooling model under these assumptions (other options passed through)."""
        return cooling_model(jump_resolution=self.jump_resolution,
                             ringing_resolution=self.ringing_resolution,
                             negligible_as=self.negligible_as, **options)

    def engine(self, tcg: TemporalCausalGraph, **options: Any) -> Transcend:
        """A :class:`~transcend_lab.diagnosis.engine.Transcend` under these assumptions."""
        return Transcend(tcg, development_time=self.development_time,
                         suspend_settled=self.suspend_settled, **options)

    @classmethod
    def named(cls, value: Assumptions | str) -> Assumptions:
        """``'robust'``, ``'paper'`` or an :class:`Assumptions` instance."""
        if isinstance(value, Assumptions):
            return value
        presets = {"robust": ROBUST, "paper": PAPER}
        if value not in presets:
            raise ValueError(f"assumptions: expected 'robust', 'paper' or an Assumptions, "
                             f"got {value!r}")
        return presets[value]


#: The default: relaxed where the evaluation sweep showed the paper's assumptions
#: lose the true fault (docs/signals.md section 10).
ROBUST = Assumptions()
#: The paper's: abrupt faults, every coupling sign trusted, suspension only on the
#: compensatory, inverse and reverse responses.
PAPER = Assumptions(jump_resolution=None, ringing_resolution=None, negligible_as="drop",
                    development_time=0.0,
                    suspend_settled=False, reference_correction=False, outlier_clip=None)


def diagnose_recording(recording: Recording | str | os.PathLike[str] | pd.DataFrame,
                       model: TemporalCausalGraph | None = None,
                       config: MonitorConfig | None = None, *, order: int = 2,
                       strict_jumps: bool = False, horizon: int | None = None,
                       assumptions: Assumptions | str = "robust",
                       identify: bool = True) -> PipelineRun:
    """Run monitor and engine on a recording; return input, symbols and diagnosis.

    Parameters
    ----------
    recording : Recording, path or DataFrame
        See :func:`load_recording`.
    model : TemporalCausalGraph, ModelFile, str or path, optional
        The diagnosis model; default :func:`~transcend_lab.systems.cooling.model.cooling_model`
        (under ``assumptions``).  A name (``'cooling'``, ``'skab'``, ``'three_tank'``)
        or a ``.toml`` path is read as ``--model`` reads it (:func:`resolve_model`); a
        model file also says how to read the recording (:func:`read_for_model`) and
        how to monitor it.
    config : MonitorConfig, optional
        Monitor settings (default: the paper's durations in seconds at the
        recording's sample rate, :meth:`~transcend_lab.monitor.MonitorConfig.paper_seconds`,
        at 50 Hz exactly ``MonitorConfig()``; for a model file its ``[monitor]``
        table, :func:`model_monitor_config`).
    order : int, default 2
        Highest derivative order of the signatures; the paper's Fig. 5(c)
        "include[s] up to the second order derivatives" (Sec. IV).
    strict_jumps, horizon
        Passed to :class:`~transcend_lab.diagnosis.engine.Transcend`.
    assumptions : Assumptions, 'robust' or 'paper', default 'robust'
        The default model when ``model`` is None, the engine's
        ``development_time`` and the monitor's ``suspend_settled`` and
        ``reference_correction`` (see
        :class:`Assumptions`; ``'paper'`` reproduces the paper's experiments).
    identify : bool, default True
        Fit every final candidate's fault parameter to the recording after
        refinement (:func:`identify_candidates`; ``result.identification``,
        docs/identification.md); one to a few seconds per recording.  If the cooling
        model cannot be calibrated to the recording's nominal levels (its plant is
        too far from the model's), a RuntimeWarning says so and
        ``result.identification`` stays empty: the diagnosis is kept.

    Returns
    -------
    PipelineRun

    Raises
    ------
    ValueError
        Bad input (see :func:`load_recording`); a recording that ends before
        the end of the diagnosis step holding its first alarm (no symbols to
        diagnose); with ``identify``, also one that ends less than 1 s after
        the first alarm.

    See Also
    --------
    diagnose : only the result.
    transcend_lab.monitor.signal_to_symbol, transcend_lab.diagnosis.engine.Transcend
    """
    a = Assumptions.named(assumptions)
    src = str(recording) if isinstance(recording, (str, os.PathLike)) else None
    spec = resolve_model(model, a)
    if isinstance(spec, ModelFile):
        rec = read_for_model(recording, spec)
        tcg = spec.tcg
        if config is None:
            config = model_monitor_config(spec)
    else:
        rec = load_recording(recording)
        tcg = spec
        if isinstance(tcg, TemporalCausalGraph) and _has_plant_model(tcg):
            # the cooling model reads degC and kPa (slope bands, identification levels)
            rec = convert_units(rec, {s.name: s.unit for s in _COOLING_SENSORS},
                                source=src or _source(rec))
    if not isinstance(tcg, TemporalCausalGraph):
        raise TypeError(f"model: expected a TemporalCausalGraph, got {type(tcg).__name__}")
    src = src or rec.origin or rec.meta.get("origin")
    _check_truth(rec, tcg, src)
    cfg = monitor_config_for(rec, tcg, config, source=src)
    cfg = replace(cfg, suspend_settled=a.suspend_settled,
                  reference_correction=a.reference_correction, glr_clip=a.outlier_clip)
    with warnings.catch_warnings():    # said below as an error, with the file's name
        warnings.filterwarnings("ignore", "signal_to_symbol: the first alarm falls after")
        try:
            trace = signal_to_symbol(rec, cfg)
        except ValueError as exc:
            raise _naming(exc, src) from None
    if trace.detected_at is not None and trace.frame.empty:
        ta, t_end = float(trace.detected_at), float(rec.time[-1])
        raise ValueError(f"{src or _source(rec)}: ends {t_end - ta:.2f} s after the first "
                         f"alarm at {ta:.2f} s, before the end of the diagnosis step that "
                         f"holds it ({trace.step_time:g} s steps): no symbols to diagnose")
    engine = Transcend(tcg, order=order, strict_jumps=strict_jumps, horizon=horizon,
                       development_time=a.development_time,
                       suspend_settled=a.suspend_settled)
    result = engine.diagnose(trace)
    if identify and result.candidates and _has_plant_model(tcg):
        from .systems.cooling.identification import CalibrationError

        try:
            ident = identify_candidates(rec, result, trace, tcg)
        except CalibrationError as exc:  # the diagnosis stands; only the fit is impossible
            warnings.warn(f"identification skipped: {exc}", RuntimeWarning, stacklevel=2)
            ident = []
        except ValueError as exc:
            raise _naming(exc, src) from None
        result = replace(result, identification=ident)
    return PipelineRun(rec, trace, result, cfg)


def _check_truth(rec: Recording, tcg: TemporalCausalGraph, src: str | None) -> None:
    """Warn if the sidecar's ground-truth fault is not a parameter of the model.

    The diagnosis never reads it; an evaluation that compares the candidates with it
    would count a misspelt name (``Rleek-``) or a fault of another model as never
    found.  A fault of a storage element the model declares fast is outside the
    model on purpose (:meth:`~transcend_lab.model.tcg.TemporalCausalGraph.fast_params`)
    and is not said.
    """
    truth = rec.fault
    if not truth:
        return
    param = Fault.parse(truth["name"]).param
    known = set(tcg.params())
    if param in known or param in tcg.fast_params():
        return
    if param in _COOLING_FAULTS and known <= set(_COOLING_FAULTS):
        # a cooling fault outside the paper's set: the extended model has it
        said = " (the model 'cooling_all', --model cooling_all, has it)"
    else:
        hint = difflib.get_close_matches(param, sorted(known), n=1)
        said = f" (did you mean {hint[0]!r}?)" if hint else ""
    warnings.warn(f"{src or _source(rec)}: the sidecar's fault {truth['name']!r} (ground "
                  f"truth) is not a fault of this model" + said
                  + f"; its fault parameters: {', '.join(sorted(known))}", UserWarning,
                  stacklevel=3)


def diagnose(recording: Recording | str | os.PathLike[str] | pd.DataFrame,
             model: TemporalCausalGraph | None = None, config: MonitorConfig | None = None,
             *, identify: bool = True, **engine: Any) -> DiagnosisResult:
    """Diagnose a recording: signal-to-symbol transformation, then TRANSCEND.

    The whole pipeline of docs/architecture.md section 3 in one call.

    Parameters
    ----------
    recording : Recording, path or DataFrame
        The measurements (``time`` in s, sensor columns; see
        :func:`load_recording`).
    model : TemporalCausalGraph, ModelFile, str or path, optional
        Default (None or ``'cooling'``): the cooling model as the ``assumptions``
        keyword builds it (:meth:`Assumptions.model`).  Under the default
        ``assumptions='robust'`` that is
        :func:`~transcend_lab.systems.cooling.model.cooling_model` with the
        jumps and ringing the sensors cannot resolve and the couplings the
        paper drops left open (docs/signals.md section 10), so it keeps more
        candidates than ``model=tl.cooling_model()``, the paper's model, which
        is what ``assumptions='paper'`` uses (the paper's Fig. 5: ``Irad_out+``,
        ``Rleak-``).  Names and ``.toml`` paths as in :func:`diagnose_recording`.
    config : MonitorConfig, optional
        Monitor settings; default the paper's durations in seconds
        (:meth:`~transcend_lab.monitor.MonitorConfig.paper_seconds`).
    identify : bool, default True
        Fault identification of the final candidates after refinement
        (``result.identification``, best first; docs/identification.md).
    **engine
        ``order`` (default 2), ``strict_jumps``, ``horizon``, ``assumptions``: see
        :func:`diagnose_recording`.

    Returns
    -------
    DiagnosisResult
        ``candidates`` (final), ``history`` (candidates after each step),
        ``table()`` (Fig. 5(c)), ``identification`` (ranked fits).  Use
        :func:`diagnose_recording` to keep the symbol trace too.

    See Also
    --------
    diagnose_recording : also the recording, the symbol trace and the configuration.

    Examples
    --------
    >>> import transcend_lab as tl
    >>> res = tl.diagnose(tl.testbed.simulate('nominal', duration=30.0))
    >>> res.detected_at, res.candidates
    (None, [])
    """
    return diagnose_recording(recording, model, config, identify=identify, **engine).result


# --------------------------------------------------------------------------- model files
# (docs/real_data.md section 4: any system declared in a file)


def resolve_model(model: Any = None, assumptions: Assumptions | str = "robust"
                  ) -> TemporalCausalGraph | ModelFile:
    """The diagnosis model behind ``--model NAME_OR_FILE``.

    None or ``'cooling'``: the cooling model under ``assumptions``
    (:meth:`Assumptions.model`, :func:`~transcend_lab.systems.cooling.model.cooling_model`);
    ``'cooling_all'``: the same with every fault parameter of the plant
    (``faults='all'``: the upper-hose leak and the air pocket too); another name: the
    shipped model file of that system (:func:`transcend_lab.systems.model_path`); a path
    ending in ``.toml``: :func:`~transcend_lab.model.loader.load_model`; a TCG or a
    ModelFile is returned as is.

    Examples
    --------
    >>> resolve_model('skab').tcg.measurements
    {'Flow': 'Q_out', 'Pressure': 'P'}
    >>> sorted(map(str, resolve_model('cooling_all').params()))[:3]
    ['Crad', 'Grad', 'Hpump']
    """
    if model is None or (isinstance(model, str) and model == "cooling"):
        return Assumptions.named(assumptions).model()
    if isinstance(model, str) and model == "cooling_all":
        return Assumptions.named(assumptions).model(faults="all")
    if isinstance(model, (TemporalCausalGraph, ModelFile)):
        return model
    if isinstance(model, (str, os.PathLike)):
        text = os.fspath(model)
        if text.lower().endswith(".toml") or os.sep in text:
            return load_model(text)
        return load_model(model_path(text))
    raise TypeError(f"model: expected a model name, a .toml path, a TemporalCausalGraph or a "
                    f"ModelFile, got {type(model).__name__}")


def load_model(path: str | os.PathLike[str]) -> ModelFile:
    """Read a TOML system description, ``[monitor]`` included (docs/real_data.md section 4).

    :func:`transcend_lab.model.loader.load_model` checks the system (elements,
    bonds, sensors, ``[recording]``); this also builds the monitor settings
    (:func:`model_monitor_config`), so an unknown or bad ``[monitor]`` field fails
    when the file is read, not when a recording is first diagnosed.

    Parameters
    ----------
    path : str or Path
        The ``.toml`` file, or the name of a shipped one (``'skab'``,
        ``'three_tank'``: :func:`transcend_lab.systems.model_path`).

    Returns
    -------
    ModelFile

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        For invalid TOML or an invalid description, naming the file and the key.

    Examples
    --------
    >>> from transcend_lab.systems import model_path
    >>> load_model(model_path('three_tank')).sensors
    ['h1', 'h2', 'h3']
    >>> load_model('skab').sensors            # a shipped system by its name, as --model
    ['Flow', 'Pressure']
    """
    if isinstance(path, str) and not os.path.exists(path) and not path.lower().endswith(
            ".toml") and os.sep not in path and "/" not in path:
        if path in ("cooling", "cooling_all"):
            raise ValueError(f"model: {path!r} is built in Python, not read from a file: "
                             "tl.cooling_model()" + (" with faults='all'"
                                                     if path == "cooling_all" else ""))
        path = model_path(path)
    spec = _read_model_file(path)
    model_monitor_config(spec)
    return spec


def read_for_model(recording: Recording | str | os.PathLike[str] | pd.DataFrame,
                   spec: ModelFile) -> Recording:
    """Read a recording the way a model file says (docs/real_data.md section 4).

    From a path: only the sensor columns are read (a benchmark's label columns,
    such as SKAB's ``anomaly`` and ``changepoint``, never are), renamed to the
    sensor names, with the sensors' units and resolutions and the file's
    ``[recording]`` settings (``sep``, ``nominal_rows``).  A Recording or a
    DataFrame must already use the sensor names.
    """
    if not isinstance(recording, (str, os.PathLike)):
        return load_recording(recording)
    opts = dict(spec.recording)
    unknown = set(opts) - {"sep", "nominal_rows"}
    if unknown:
        raise ValueError(f"{spec.path or spec.name}: [recording]: unknown key(s) "
                         f"{sorted(unknown)}; expected ['nominal_rows', 'sep']")
    cols = dict(spec.columns)
    rec = read_csv(recording, sep=opts.get("sep"), columns=list(cols.values()),
                   units={c: spec.units[s] for s, c in cols.items()},
                   nominal_rows=opts.get("nominal_rows"),
                   rename={c: s for s, c in cols.items() if c != s})
    if spec.resolution:
        meta = dict(rec.meta)
        meta["resolution"] = {**spec.resolution, **(meta.get("resolution") or {})}
        rec = Recording(rec.frame, meta, rec.origin)
    return rec


def model_monitor_config(spec: ModelFile) -> MonitorConfig:
    """The ``[monitor]`` table over the paper's durations in seconds; errors name the file.

    ``MonitorConfig.paper_seconds(**spec.monitor)``: a field the table leaves out
    keeps the paper's value, a duration the paper gives keeps its length in
    seconds at the recording's rate, and a sample count in the table replaces
    that duration.
    """
    where = f"{spec.path or spec.name}: [monitor]"
    known = {f.name for f in dataclasses.fields(MonitorConfig)}
    for key in spec.monitor:
        if key not in known:
            near = difflib.get_close_matches(key, sorted(known), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else " (see MonitorConfig)"
            raise ValueError(f"{where}: unknown field {key!r}{hint}")
    try:
        return MonitorConfig.paper_seconds(**dict(spec.monitor))
    except TypeError as err:
        raise ValueError(f"{where}: {err}") from None
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None
