"""transcend_lab: model-based fault diagnosis by signal-to-symbol transformation.

A research workbench after the TRANSCEND method as used by Manders, Biswas,
Mosterman, Barford and Barnett, *Signal Interpretation for Monitoring and
Diagnosis, A Cooling System Testbed*, IEEE Trans. Instrum. Meas., 2000.

The public API is re-exported here (``import transcend_lab as tl``).  Names
are resolved on first use, so ``import transcend_lab`` stays quick and the
heavier dependencies (networkx, pandas, scipy.integrate) load only when the
stage that needs them is called.  The table ``_API`` below is the whole
public surface: each name and the module it lives in; ``_MODULES`` names the
subpackages reachable as attributes (``tl.pipeline``, ``tl.testbed``...).
docs/architecture.md describes the layers.

>>> import transcend_lab as tl
>>> str(tl.Fault.parse('Rleak-'))
'Rleak-'
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it (pipeline order: core, signals, monitor,
# model, diagnosis, systems, on top: pipeline)
_API: dict[str, str] = {
    # the alphabet
    "Sym": "core.symbols", "Fault": "core.symbols", "Signature": "core.symbols",
    "Feature": "core.symbols", "qualitative_sum": "core.symbols",
    # recordings
    "Recording": "core.recording", "read_csv": "core.recording",
    # signals: numbers in, numbers out
    "median_filter": "signals.median", "long_run_variance": "signals.median",
    "derivative_filter": "signals.derivative", "noise_gain": "signals.derivative",
    "estimate_derivative": "signals.derivative", "frequency_response": "signals.derivative",
    "ideal_response": "signals.derivative", "difference_response": "signals.derivative",
    "glr": "signals.glr", "GLRResult": "signals.glr", "GLRDetector": "signals.glr",
    "Alarm": "signals.glr", "cusum": "signals.glr",
    "glr_threshold": "signals.arl", "glr_arl": "signals.arl",
    "cusum_arl": "signals.arl", "cusum_threshold": "signals.arl",
    "siegmund_nu": "signals.arl",
    "discontinuity_test": "signals.discontinuity",
    # signal-to-symbol
    "MonitorConfig": "monitor", "SymbolTrace": "monitor", "monitor_signal": "monitor",
    "signal_to_symbol": "monitor",
    # diagnosis model
    "TemporalCausalGraph": "model.tcg", "BondGraph": "model.bondgraph",
    "cooling_model": "systems.cooling.model",
    # diagnosis
    "generate_hypotheses": "diagnosis.hypotheses",
    "predict_signatures": "diagnosis.signatures",
    "Transcend": "diagnosis.engine", "DiagnosisResult": "diagnosis.engine",
    "diagnosability": "diagnosis.diagnosability",
    # whole pipeline
    "diagnose": "pipeline",
    # evaluation study (issue 10)
    "evaluate": "lab.evaluation",
    # --- real data and systems declared in a file (docs/real_data.md) ---
    "load_model": "pipeline",
    # fault identification after isolation (the cooling system's quantitative model)
    "identify": "systems.cooling.identification",
}

# attribute -> subpackage or module
_MODULES: dict[str, str] = {
    "core": "core", "signals": "signals", "monitor": "monitor", "model": "model",
    "diagnosis": "diagnosis", "systems": "systems", "pipeline": "pipeline", "lab": "lab",
    "testbed": "systems.cooling.testbed", "reports": "lab.reports", "plots": "lab.plots",
    "widgets": "lab.widgets", "paths": "core.paths",
    # --- real data (docs/real_data.md) ---
    "datasets": "datasets",
}

# module paths of the first layout, still importable (notebooks and course material
# written against it): old dotted path below transcend_lab -> new one
_MOVED: dict[str, str] = {
    "symbols": "core.symbols", "recording": "core.recording", "responses": "core.responses",
    "paths": "core.paths", "model.cooling": "systems.cooling.model",
    "testbed": "systems.cooling.testbed", "testbed.plant": "systems.cooling.testbed.plant",
    "testbed.sensors": "systems.cooling.testbed.sensors",
    "testbed.scenarios": "systems.cooling.testbed.scenarios",
    "testbed.summary": "systems.cooling.testbed.summary",
    "reports": "lab.reports", "cli": "lab.cli", "experiments": "lab.studies.signals",
    "plots": "lab.plots", "plots.signals": "lab.plots.signals",
    "plots.testbed": "lab.plots.testbed", "plots.tcg": "lab.plots.tcg",
    "plots.diagnosis": "lab.plots.diagnosis", "plots.experiments": "lab.plots.isolation",
    "widgets": "lab.widgets", "widgets.signals": "lab.widgets.signals",
    "widgets.testbed": "lab.widgets.testbed", "widgets.diagnosis": "lab.widgets.diagnosis",
    "widgets.model": "lab.widgets.model",
}

__all__ = sorted(_API) + sorted(_MODULES)


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Resolve ``transcend_lab.<old path>`` to the module's new home (same object)."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> Any:
        prefix = __name__ + "."
        if fullname.startswith(prefix) and fullname[len(prefix):] in _MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec: Any) -> Any:
        return importlib.import_module(f"{__name__}.{_MOVED[spec.name[len(__name__) + 1:]]}")

    def exec_module(self, module: Any) -> None:
        pass


if not any(isinstance(f, _MovedModules) for f in sys.meta_path):
    sys.meta_path.insert(0, _MovedModules())


def __getattr__(name: str) -> Any:
    if name in _API:
        value = getattr(importlib.import_module(f".{_API[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in _MODULES:
        module = importlib.import_module(f".{_MODULES[name]}", __name__)
        globals()[name] = module
        return module
    raise AttributeError(f"module 'transcend_lab' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
