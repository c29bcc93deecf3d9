"""systems: concrete physical systems, each a diagnosis model and a simulator.

A system imports the generic machinery (``model``, ``diagnosis``, ``core``);
the generic machinery never imports a system.  :mod:`.cooling` is the
automobile cooling system of Manders et al. (2000), built in Python: ``cooling``
with the paper's fault set, ``cooling_all`` with every fault parameter of the
plant (the upper-hose leak ``Rleak_up`` and the air pocket ``Crad`` too).  Systems
declared in a file (docs/real_data.md section 4) are a folder with a
``model.toml``: :mod:`.skab` (the SKAB water-circulation testbed) and
:mod:`.three_tank` (the classic three-tank system); :func:`model_names` lists
them and :func:`model_path` finds one by name.

>>> model_names()
['cooling', 'cooling_all', 'skab', 'three_tank']
>>> model_path('skab').name
'model.toml'
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["model_names", "model_path", "SYSTEMS_DIR", "BUILTIN_MODELS"]

#: The folder of the shipped systems.
SYSTEMS_DIR: Path = Path(__file__).resolve().parent


#: The models built in Python, not read from a file: the cooling system with the
#: paper's fault set and with every fault parameter.
BUILTIN_MODELS: tuple[str, ...] = ("cooling", "cooling_all")


def model_names() -> list[str]:
    """Names of the shipped systems: :data:`BUILTIN_MODELS` and every ``model.toml`` folder."""
    files = sorted(p.parent.name for p in SYSTEMS_DIR.glob("*/model.toml"))
    return sorted({*BUILTIN_MODELS, *files})


def model_path(name: str) -> Path:
    """The ``model.toml`` of a shipped system declared in a file.

    Raises
    ------
    ValueError
        For a name that is not a shipped model file (``cooling`` is built in Python).
    """
    path = SYSTEMS_DIR / name / "model.toml"
    if not isinstance(name, str) or "/" in name or not path.is_file():
        raise ValueError(f"model: unknown model {name!r}; choose from "
                         f"{', '.join(model_names())} or give a .toml file")
    return path
