"""Hypothesis generation: backward propagation on the temporal causal graph.

From a measurement observed to deviate with sign ``s`` (``'+'`` or ``'-'``)
the search walks the TCG against the edge directions (Mosterman & Biswas,
LIPN-97 Sec. 5.1; DX-97 Sec. 2.1):

* each visited variable gets the deviation sign that would explain the
  observation (the sign of its successor times the edge gain);
* every parameter acting on a labelled variable (the parameter of an edge into
  it, or a parameter declared on the node) is implicated with the direction
  ``label * effect``;
* a path ends where it meets a variable that already carries a label (a
  conflicting one, or the same one reached again): the search is a
  best-first search on the number of integrating edges crossed, so
  instantaneous edges are processed before first-order ones, and so on;
* observed-normal measurements do **not** stop the search (the signal may
  deviate below the detection threshold);
* ``max_integrations`` optionally cuts paths with more dt edges (DX-97 used 2);
* a parameter marked unresolved (its effect's direction cannot be observed,
  :meth:`~transcend_lab.model.tcg.TemporalCausalGraph.mark_unresolved`) is
  implicated in both directions;
* an edge of unknown sign (a coupling whose sign the nominal sensitivities
  cannot fix, :meth:`~transcend_lab.model.tcg.TemporalCausalGraph.mark_unknown_sign`)
  can carry a deviation of either sign: every fault upstream of its tail is
  implicated in both directions.

A parameter's own dt edge is not counted: its effect is a jump at order 0.

Examples
--------
>>> from transcend_lab.model.tcg import TemporalCausalGraph
>>> tank = TemporalCausalGraph.from_edges([
...     ('f_in', 'p', 1, True, 'C', -1), ('p', 'f_out', 1, False, 'R', -1),
...     ('f_out', 'p', -1, True, 'C', -1)], ['p'])
>>> sorted(str(f) for f in generate_hypotheses(tank, 'p', '+'))
['C-', 'R+']
"""

from __future__ import annotations

import heapq

from ..core.symbols import UNKNOWN_CODE, Fault, Sym
from ..model.tcg import TemporalCausalGraph

__all__ = ["generate_hypotheses", "backward_labels"]


def _deviation(deviation: object) -> int:
    try:
        d = Sym.parse(deviation, "deviation")
    except TypeError:
        raise ValueError(f"deviation: expected '+' or '-', got {deviation!r}") from None
    if not d.is_deviation:
        raise ValueError(f"deviation: expected '+' or '-', got {d.value!r}")
    return d.sign  # type: ignore[return-value]


def backward_labels(tcg: TemporalCausalGraph, measurement: str, deviation: str | Sym,
                    max_integrations: int | None = None) -> dict[str, tuple[int, int]]:
    """The labels of the backward search: ``node -> (sign, integrations crossed)``.

    >>> from transcend_lab.model.tcg import TemporalCausalGraph
    >>> t = TemporalCausalGraph.from_edges([('a', 'b', -1, True), ('b', 'c', 1)], ['c'])
    >>> backward_labels(t, 'c', '-')
    {'c': (-1, 0), 'b': (-1, 0), 'a': (1, 1)}
    """
    s = _deviation(deviation)
    _check_max(max_integrations)
    return _search(tcg, tcg.measured_node(measurement), s, max_integrations, 0)


def _check_max(max_integrations: object) -> None:
    if max_integrations is not None and (isinstance(max_integrations, bool) or
                                         not isinstance(max_integrations, int)
                                         or max_integrations < 0):
        raise ValueError(
            f"max_integrations: expected None or an int >= 0, got {max_integrations!r}")


def _search(tcg: TemporalCausalGraph, m: str, s: int, max_integrations: int | None,
            start: int) -> dict[str, tuple[int, int]]:
    """Best-first backward labelling from node ``m`` with sign ``s`` (``start`` dt edges)."""
    g = tcg.graph
    labels: dict[str, tuple[int, int]] = {}
    heap = [(start, 0, m, s)]
    count = 1
    while heap:
        ndt, _, v, sv = heapq.heappop(heap)
        if v in labels:  # conflict or revisit: this path ends
            continue
        labels[v] = (sv, ndt)
        for u, d in g.pred[v].items():
            if u in labels or d.get("unknown"):  # unknown sign: no explanation through it
                continue
            nd = ndt + (1 if d["integrating"] else 0)
            if max_integrations is not None and nd > max_integrations:
                continue
            heapq.heappush(heap, (nd, count, u, sv * d["gain"]))
            count += 1
    return labels


def _directions(label: int, effect: int) -> tuple[int, ...]:
    """The fault directions that explain ``label`` through ``effect``: both for an
    unresolved parameter (effect unknown)."""
    return (1, -1) if effect == UNKNOWN_CODE else (label * effect,)


def generate_hypotheses(tcg: TemporalCausalGraph, measurement: str, deviation: str | Sym,
                        max_integrations: int | None = None) -> set[Fault]:
    """Faults that can explain ``measurement`` deviating with sign ``deviation``.

    Parameters
    ----------
    tcg : TemporalCausalGraph
    measurement : str
        A measurement name of ``tcg``.
    deviation : str or Sym
        ``'+'`` or ``'-'``: the observed magnitude deviation.
    max_integrations : int, optional
        Largest number of dt edges between a parameter and the measurement
        (None: no limit).

    Returns
    -------
    set of Fault
        Faults of the model's parameters only: a fault outside the model (e.g.
        of a storage element declared fast, see
        :meth:`TemporalCausalGraph.fast_params`) is never included.

    Raises
    ------
    ValueError
        Unknown measurement, deviation not '+' or '-'.

    See Also
    --------
    predict_signatures : the forward direction.
    transcend_lab.diagnosis.engine.Transcend : hypotheses, prediction and refinement together.

    Examples
    --------
    >>> from transcend_lab.model.tcg import TemporalCausalGraph
    >>> t = TemporalCausalGraph.from_edges([('e', 'f', 1, False, 'R', -1),
    ...                                     ('f', 'p', 1, True, 'C', -1)], ['p'])
    >>> sorted(map(str, generate_hypotheses(t, 'p', '-')))
    ['C+', 'R+']
    >>> sorted(map(str, generate_hypotheses(t, 'p', '-', max_integrations=0)))
    ['C+']
    """
    labels = backward_labels(tcg, measurement, deviation, max_integrations)
    table = tcg.node_injection_table()
    found = {(p, sign) for node, lab in labels.items() for p, eff in table.get(node, ())
             for sign in _directions(lab[0], eff)}
    for u, v, d in tcg.graph.edges(data=True):  # unknown sign: either direction explains v
        if not d.get("unknown") or v not in labels:
            continue
        nd = labels[v][1] + (1 if d["integrating"] else 0)
        if max_integrations is not None and nd > max_integrations:
            continue
        if d["param"] is not None:
            found |= {(d["param"], 1), (d["param"], -1)}
        for sign in (1, -1):
            sub = _search(tcg, u, sign, max_integrations, nd)
            found |= {(p, sign) for node, lab in sub.items()
                      for p, eff in table.get(node, ()) for sign in _directions(lab[0], eff)}
    return {Fault(p, Sym.PLUS if s > 0 else Sym.MINUS) for p, s in found}
