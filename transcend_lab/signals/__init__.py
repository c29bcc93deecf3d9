"""signals: numbers in, numbers out (no symbols).

The numeric toolkit of the signal-to-symbol stage (Manders et al. 2000,
Sec. III): the median filter that removes outliers (:mod:`.median`), the
minimum-variance FIR derivative filters (:mod:`.derivative`), the GLR and
CUSUM change detectors (:mod:`.glr`), their false-alarm rates and thresholds
(:mod:`.arl`) and the discontinuity test (:mod:`.discontinuity`).  Names are
resolved on first use, like the top-level package.

>>> from transcend_lab import signals
>>> round(signals.noise_gain(signals.derivative_filter(3)), 12)
0.5
"""

from __future__ import annotations

import importlib
from typing import Any

# The function ``glr`` shares its name with the submodule ``glr.py``.  Importing it
# here binds the package attribute to the function once and for all (a later
# ``import transcend_lab.signals.glr`` does not rebind it), so
# ``from transcend_lab.signals import glr`` is always the function.
from .glr import glr as glr

_API: dict[str, str] = {
    "median_filter": "median", "long_run_variance": "median",
    "derivative_filter": "derivative", "noise_gain": "derivative",
    "frequency_response": "derivative", "ideal_response": "derivative",
    "difference_response": "derivative", "estimate_derivative": "derivative",
    "glr": "glr", "GLRResult": "glr", "GLRDetector": "glr", "Alarm": "glr", "cusum": "glr",
    "glr_arl": "arl", "glr_threshold": "arl", "cusum_arl": "arl", "cusum_threshold": "arl",
    "discontinuity_test": "discontinuity",
}

__all__ = sorted(_API)


def __getattr__(name: str) -> Any:
    if name in _API:
        value = getattr(importlib.import_module(f".{_API[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'transcend_lab.signals' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
