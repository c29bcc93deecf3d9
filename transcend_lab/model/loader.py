"""A system declared in a file: :func:`load_model` reads a TOML system description.

The file states a bond graph as data, the way ``systems/cooling/model.py`` does in
Python (docs/real_data.md section 4 specifies every key):

* ``[system]``: ``name``, ``description``, ``source`` (free text);
* ``junctions``: ``{kind = "0" | "1", name, label}`` (the label names the common
  effort of a 0-junction or flow of a 1-junction: a TCG variable);
* ``elements``: ``{kind = "Se" | "Sf" | "R" | "C" | "I" | "TF" | "GY", name,
  param, conductance}``; ``param`` names the element's fault parameter (absent:
  not a fault candidate), ``conductance = true`` if it is 1/R;
* ``bonds``: ``[tail, head]`` pairs, power from tail to head;
* ``fast``: storage elements beyond the measurement bandwidth (taken to zero,
  Manders et al. 2000, Sec. V);
* ``couplings``: ``{variable, element, gain}`` signal edges (modulations);
* ``aggregates``: ``{label, storages, internal}`` summed storages;
* ``sensors``: ``{name, variable, column, unit, resolution}``: the measurement
  ``name`` of the TCG variable, read from the recording's ``column`` (default:
  the name), its unit and, optionally, its resolution;
* ``faults``: the fault parameters kept as candidates (default: every ``param``);
* ``[recording]``: how the system's logger files are read (``sep``,
  ``nominal_rows``);
* ``[monitor]``: fields of ``MonitorConfig`` for this system's sensors (e.g.
  durations in seconds); the pipeline applies them.

Keys written after the ``[system]`` header (which TOML puts inside that table) are
taken as the top-level keys they were meant to be.  The loader is generic: it
knows no system.  It builds the
:class:`~transcend_lab.model.bondgraph.BondGraph` and its temporal causal graph
and returns both with the sensor and monitor settings.

Examples
--------
>>> import tempfile, pathlib
>>> text = '''
... [system]
... name = "tank"
... junctions = [{kind = "0", name = "0_t", label = "p"}]
... elements = [{kind = "Sf", name = "q_in"}, {kind = "C", name = "C", param = "C"},
...             {kind = "R", name = "R", param = "R"}]
... bonds = [["q_in", "0_t"], ["0_t", "C"], ["0_t", "R"]]
... sensors = [{name = "level", variable = "p", unit = "m"}]
... '''
>>> path = pathlib.Path(tempfile.mkdtemp()) / "tank.toml"
>>> _ = path.write_text(text)
>>> m = load_model(path)
>>> m.name, m.tcg.measurements, sorted(str(f) for f in m.tcg.faults())
('tank', {'level': 'p'}, ['C+', 'C-', 'R+', 'R-'])
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.recording import KNOWN_UNITS, UNIT_ALIASES
from .bondgraph import BondGraph
from .tcg import TemporalCausalGraph

__all__ = ["load_model", "ModelFile", "model_from_dict"]

_TOP_KEYS = {"system", "junctions", "elements", "bonds", "fast", "couplings", "aggregates",
             "sensors", "faults", "recording", "monitor"}
_SENSOR_KEYS = {"name", "variable", "column", "unit", "resolution"}
_ENTRY_KEYS = {"junctions": {"kind", "name", "label"},
               "elements": {"kind", "name", "param", "conductance"},
               "couplings": {"variable", "element", "gain"},
               "aggregates": {"label", "storages", "internal"},
               "sensors": _SENSOR_KEYS}
_SYSTEM_KEYS = {"name", "description", "source"}
_RECORDING_KEYS = {"sep", "nominal_rows"}


@dataclass(frozen=True)
class ModelFile:
    """A system read from a model file.

    Attributes
    ----------
    name, description, source : str
        From ``[system]``.
    tcg : TemporalCausalGraph
        The diagnosis model (measurements named after the sensors).
    bond_graph : BondGraph
        What it was built from.
    fast : tuple of str
        The storage elements taken to zero.
    columns : dict
        Sensor name -> recording column.
    units : dict
        Sensor name -> unit.
    resolution : dict
        Sensor name -> resolution (only the sensors that declare one).
    recording : dict
        The ``[recording]`` table (``sep``, ``nominal_rows``).
    monitor : dict
        The ``[monitor]`` table: ``MonitorConfig`` fields.
    path : Path or None
        The file.
    """

    name: str
    tcg: TemporalCausalGraph
    bond_graph: BondGraph
    fast: tuple[str, ...] = ()
    columns: Mapping[str, str] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)
    resolution: Mapping[str, float] = field(default_factory=dict)
    recording: Mapping[str, Any] = field(default_factory=dict)
    monitor: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""
    source: str = ""
    path: Path | None = None

    @property
    def sensors(self) -> list[str]:
        """The measurement names, in file order."""
        return list(self.columns)


def _where(origin: str, key: str) -> str:
    return f"{origin}: {key}"


def _table_list(data: Mapping[str, Any], key: str, origin: str) -> list[dict[str, Any]]:
    """The list of tables under ``key``; an entry's unknown key is an error (a typo
    such as ``parm`` would otherwise drop a fault candidate without a word)."""
    v = data.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
        raise ValueError(f"{_where(origin, key)}: expected a list of tables "
                         f"({{kind = ..., name = ...}}), got {v!r}")
    allowed = _ENTRY_KEYS[key]
    for i, entry in enumerate(v):
        extra = set(entry) - allowed
        if extra:
            raise ValueError(f"{origin}: {key}[{i}]: unknown key(s) {sorted(extra)}; "
                             f"expected {sorted(allowed)}")
    return v


def _recording_table(table: Mapping[str, Any], origin: str) -> dict[str, Any]:
    """The ``[recording]`` table, checked: ``sep`` one character, ``nominal_rows`` >= 2."""
    extra = set(table) - _RECORDING_KEYS
    if extra:
        raise ValueError(f"{origin}: [recording]: unknown key(s) {sorted(extra)}; expected "
                         f"{sorted(_RECORDING_KEYS)}")
    sep = table.get("sep")
    if sep is not None and not (isinstance(sep, str) and len(sep) == 1):
        raise ValueError(f"{origin}: [recording]: 'sep' expected one character, got {sep!r}")
    rows = table.get("nominal_rows")
    if rows is not None and (isinstance(rows, bool) or not isinstance(rows, int) or rows < 2):
        raise ValueError(f"{origin}: [recording]: 'nominal_rows' expected an integer >= 2, "
                         f"got {rows!r}")
    return dict(table)


def _string(entry: Mapping[str, Any], key: str, where: str, required: bool = True) -> str | None:
    v = entry.get(key)
    if v is None and not required:
        return None
    if not isinstance(v, str) or not v:
        raise ValueError(f"{where}: '{key}' expected a non-empty string, got {v!r}")
    return v


def _named(where: str, add: Any, *args: Any, **kwargs: Any) -> None:
    """Call a BondGraph builder; its ValueError names the file entry."""
    try:
        add(*args, **kwargs)
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None


def model_from_dict(data: Mapping[str, Any], origin: str = "<model>") -> ModelFile:
    """Build a :class:`ModelFile` from the parsed TOML document (see the module docstring).

    Raises
    ------
    ValueError
        Naming ``origin`` and the key (and entry) at fault, for an unknown key
        (at the top, in ``[system]``, ``[recording]`` or any entry), a missing
        field, a bond to an unknown element, a causal conflict, a sensor on an
        unknown variable or in an unknown unit, a fault parameter no element
        carries, a bad ``[recording]`` value.  The ``[monitor]`` fields are
        checked by :func:`transcend_lab.load_model`, which knows the monitor.
    """
    system = data.get("system", {})
    if isinstance(system, dict) and set(system) & (_TOP_KEYS - {"system"}):
        # keys written after the [system] header belong to it in TOML: take them as the
        # top-level keys they were meant to be
        hoisted = {k: v for k, v in system.items() if k in _TOP_KEYS}
        both = sorted(set(hoisted) & set(data))
        if both:
            raise ValueError(f"{origin}: {both} given both at the top and inside [system]")
        data = {**data, **hoisted,
                "system": {k: v for k, v in system.items() if k not in _TOP_KEYS}}
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise ValueError(f"{origin}: unknown key(s) {sorted(unknown)}; expected "
                         f"{sorted(_TOP_KEYS)}")
    system = data.get("system", {})
    if not isinstance(system, dict):
        raise ValueError(f"{origin}: [system] expected a table")
    extra = set(system) - _SYSTEM_KEYS
    if extra:
        raise ValueError(f"{origin}: [system]: unknown key(s) {sorted(extra)}; expected "
                         f"{sorted(_SYSTEM_KEYS)}")
    name = _string(system, "name", f"{origin}: [system]")
    bg = BondGraph()
    try:
        for i, j in enumerate(_table_list(data, "junctions", origin)):
            where = f"{origin}: junctions[{i}]"
            _named(where, bg.add_junction, str(_string(j, "kind", where)),
                   str(_string(j, "name", where)), label=_string(j, "label", where, required=False))
        params: set[str] = set()
        for i, e in enumerate(_table_list(data, "elements", origin)):
            where = f"{origin}: elements[{i}]"
            p = _string(e, "param", where, required=False)
            cond = e.get("conductance", False)
            if not isinstance(cond, bool):
                raise ValueError(f"{where}: 'conductance' expected true or false, got {cond!r}")
            _named(where, bg.add_element, str(_string(e, "kind", where)),
                   str(_string(e, "name", where)), param=p, conductance=cond)
            if p:
                params.add(p)
        bonds = data.get("bonds", [])
        if not isinstance(bonds, list):
            raise ValueError(f"{origin}: bonds: expected a list of [tail, head] pairs")
        for i, b in enumerate(bonds):
            if not (isinstance(b, list) and len(b) == 2 and all(isinstance(x, str) for x in b)):
                raise ValueError(f"{origin}: bonds[{i}]: expected [tail, head], got {b!r}")
            _named(f"{origin}: bonds[{i}]", bg.add_bond, b[0], b[1])
        for i, c in enumerate(_table_list(data, "couplings", origin)):
            where = f"{origin}: couplings[{i}]"
            _named(where, bg.add_modulation, str(_string(c, "variable", where)),
                   str(_string(c, "element", where)), c.get("gain"))
        for i, a in enumerate(_table_list(data, "aggregates", origin)):
            where = f"{origin}: aggregates[{i}]"
            _named(where, bg.add_aggregate, str(_string(a, "label", where)),
                   a.get("storages", ()), a.get("internal", ()))
    except ValueError as err:
        msg = str(err)
        raise ValueError(msg if msg.startswith(origin) else f"{origin}: {msg}") from None
    columns: dict[str, str] = {}
    units: dict[str, str] = {}
    resolution: dict[str, float] = {}
    sensors = _table_list(data, "sensors", origin)
    if not sensors:
        raise ValueError(f"{origin}: sensors: expected at least one sensor")
    for i, s in enumerate(sensors):
        where = f"{origin}: sensors[{i}]"
        sname = str(_string(s, "name", where))
        if sname in columns:
            raise ValueError(f"{where}: sensor {sname!r} declared twice")
        bg.add_sensor(sname, str(_string(s, "variable", where)))
        columns[sname] = _string(s, "column", where, required=False) or sname
        unit = _string(s, "unit", where, required=False) or "1"
        if UNIT_ALIASES.get(unit, unit) not in KNOWN_UNITS:
            raise ValueError(f"{where}: unknown unit {unit!r}; expected one of "
                             f"{sorted(KNOWN_UNITS)}")
        units[sname] = unit
        if "resolution" in s:
            r = s["resolution"]
            if isinstance(r, bool) or not isinstance(r, (int, float)) or not r > 0:
                raise ValueError(f"{where}: 'resolution' expected a number > 0, got {r!r}")
            resolution[sname] = float(r)
    faults = data.get("faults")
    if faults is not None:
        if not isinstance(faults, list) or not all(isinstance(f, str) for f in faults):
            raise ValueError(f"{origin}: faults: expected a list of parameter names")
        if not faults:
            raise ValueError(f"{origin}: faults: expected at least one parameter name (an "
                             f"empty list leaves no fault candidates; leave the key out to "
                             f"keep every param)")
        bad = sorted(set(faults) - params)
        if bad:
            raise ValueError(f"{origin}: faults: {bad} are not the param of any element "
                             f"(params: {sorted(params)})")
        keep = set(faults)
        for n, el in list(bg.elements.items()):
            if el.param is not None and el.param not in keep:
                bg.elements[n] = type(el)(el.name, el.kind, None, el.conductance, el.label)
    fast = data.get("fast", [])
    if not isinstance(fast, list) or not all(isinstance(f, str) for f in fast):
        raise ValueError(f"{origin}: fast: expected a list of element names, got {fast!r}")
    try:
        tcg = bg.to_tcg(fast=fast)
    except ValueError as err:
        raise ValueError(f"{origin}: {err}") from None
    for key in ("recording", "monitor"):
        if not isinstance(data.get(key, {}), dict):
            raise ValueError(f"{origin}: [{key}] expected a table")
    recording = _recording_table(data.get("recording", {}), origin)
    return ModelFile(name=str(name), tcg=tcg, bond_graph=bg, fast=tuple(fast), columns=columns,
                     units=units, resolution=resolution, recording=recording,
                     monitor=dict(data.get("monitor", {})),
                     description=str(system.get("description", "")),
                     source=str(system.get("source", "")))


def load_model(path: str | Path) -> ModelFile:
    """Read a TOML system description (module docstring; docs/real_data.md section 4).

    Parameters
    ----------
    path : str or Path
        The ``.toml`` file.

    Returns
    -------
    ModelFile
        ``.tcg`` is the diagnosis model; ``.columns``, ``.units``,
        ``.recording`` and ``.monitor`` say how to read and monitor the
        system's recordings.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        For invalid TOML or an invalid description, naming the file and the key.

    See Also
    --------
    transcend_lab.model.bondgraph.BondGraph : what the file describes.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a folder, expected a .toml model file")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such model file")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: not valid TOML ({err})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a UTF-8 text file") from None
    m = model_from_dict(data, str(path))
    return ModelFile(**{**m.__dict__, "path": path})
