"""transcend_lab: model-based fault diagnosis by signal-to-symbol transformation.

A research workbench after the TRANSCEND method as used by Manders, Biswas,
Mosterman, Barford and Barnett, *Signal Interpretation for Monitoring and
Diagnosis, A Cooling System Testbed*, IEEE Trans. Instrum. Meas., 2000.

The public API is re-exported here (``import transcend_lab as tl``).  Names
are resolved on first use, so ``import transcend_lab`` stays quick and the
heavier dependencies (networkx, pandas, scipy.integrate) load only when the
stage that needs them is called.  The table ``_API`` below is the whole
public surface: each name and the module it lives in.

>>> import transcend_lab as tl
>>> str(tl.Fault.parse('Rleak-'))
'Rleak-'
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it (pipeline order: symbols, signals,
# monitor, model, diagnosis, testbed, on top: pipeline, reports)
_API: dict[str, str] = {
    # the alphabet
    "Sym": "symbols", "Fault": "symbols", "Signature": "symbols", "Feature": "symbols",
    "qualitative_sum": "symbols",
    # recordings
    "Recording": "recording", "read_csv": "recording",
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
    "cooling_model": "model.cooling",
    # diagnosis
    "generate_hypotheses": "diagnosis.hypotheses",
    "predict_signatures": "diagnosis.signatures",
    "Transcend": "diagnosis.engine", "DiagnosisResult": "diagnosis.engine",
    "diagnosability": "diagnosis.diagnosability",
    # whole pipeline
    "diagnose": "pipeline",
}
_SUBPACKAGES = ("signals", "model", "diagnosis", "testbed", "plots", "widgets", "reports", "paths")

__all__ = sorted(_API) + list(_SUBPACKAGES)


def __getattr__(name: str) -> Any:
    if name in _API:
        value = getattr(importlib.import_module(f".{_API[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in _SUBPACKAGES:
        module = importlib.import_module(f".{name}", __name__)
        globals()[name] = module
        return module
    raise AttributeError(f"module 'transcend_lab' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
