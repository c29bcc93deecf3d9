"""Temporal causal graph (TCG): the qualitative diagnosis model of TRANSCEND.

A TCG is a signed directed graph over the effort and flow variables of a
causal bond graph (Mosterman & Biswas, LIPN-97 Sec. 4; Manders et al. 2000,
Sec. I).  An edge ``u -> v`` says "v depends on u": its ``gain`` (+1 or -1) is
the sign of dv/du; an *integrating* edge (C and I elements, the "dt" edges)
acts on the first time derivative of ``v``.  A component parameter labels the
edge it scales; its ``effect`` is the sign of the change of ``v`` when the
parameter increases.  An abrupt parameter change acts on ``v`` at order 0 even
on an integrating edge (the stored quantity is conserved, so the effort or flow
jumps, LIPN-97 Sec. 3.4).

Parameters can also act on a node without an edge (sources, and the solved
form of an algebraic loop, see :mod:`transcend_lab.model.bondgraph`):
:meth:`TemporalCausalGraph.add_parameter`.

Examples
--------
>>> tcg = TemporalCausalGraph()
>>> tcg.add_edge('q', 'p', integrating=True, param='C', effect=-1)
>>> tcg.add_edge('p', 'q', gain=-1, param='R', effect=-1)
>>> tcg.add_measurement('p')
>>> [str(f) for f in tcg.faults()]
['C+', 'C-', 'R+', 'R-']
>>> tcg.injections('R')
(('q', -1),)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, NamedTuple

import networkx as nx

from ..core.symbols import UNKNOWN_CODE, Fault, Sym

__all__ = ["TemporalCausalGraph", "Injection", "Edge"]


class Edge(NamedTuple):
    """One dependency ``u -> v`` of a temporal causal graph (see the module docstring)."""

    u: str
    v: str
    gain: int = 1
    integrating: bool = False
    param: str | None = None
    effect: int | None = None


@dataclass(frozen=True)
class Injection:
    """Where an abrupt change of ``param`` acts: ``node`` moves with sign ``effect``
    (for an increase of the parameter) at order 0; ``effect`` is
    :data:`~transcend_lab.core.symbols.UNKNOWN_CODE` for a parameter marked
    unresolved (:meth:`TemporalCausalGraph.mark_unresolved`)."""

    param: str
    node: str
    effect: int
    edge: tuple[str, str] | None = None


def _pm1(value: object, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int,)) and type(value).__name__ not in (
        "int64", "int32"
    ):
        raise ValueError(f"{name}: expected the int +1 or -1, got {value!r}")
    if int(value) not in (1, -1):
        raise ValueError(f"{name}: expected the int +1 or -1, got {value!r}")
    return int(value)


class TemporalCausalGraph:
    """Signed, partly integrating causal graph with parameters and measurements.

    ``graph`` is a :class:`networkx.DiGraph`; edge attributes ``gain`` (+1/-1),
    ``integrating`` (bool), ``param`` (str or None), ``effect`` (+1/-1 or None).

    Examples
    --------
    >>> g = TemporalCausalGraph()
    >>> g.add_edge('f_in', 'h', integrating=True)
    >>> g.add_measurement('h')
    >>> g.measurements
    {'h': 'h'}
    """

    def __init__(self) -> None:
        self.graph: nx.DiGraph = nx.DiGraph()
        self.measurements: dict[str, str] = {}
        self._node_params: list[Injection] = []
        self._caches: dict[str, tuple[int, Any]] = {}

    # -- construction -------------------------------------------------------------------
    def add_node(self, node: str, **attrs: object) -> None:
        """Add a variable (a source or an isolated node)."""
        if not isinstance(node, str) or not node:
            raise ValueError(f"node: expected a non-empty string, got {node!r}")
        self.graph.add_node(node, **attrs)

    def add_edge(self, u: str, v: str, gain: int = 1, integrating: bool = False,
                 param: str | None = None, effect: int | None = None) -> None:
        """Add the dependency ``u -> v``.

        Raises
        ------
        ValueError
            If ``gain`` or ``effect`` is not the int +1/-1, a ``param`` comes
            without its ``effect`` sign (or an ``effect`` without ``param``), or
            the edge closes an algebraic loop (a cycle of instantaneous edges);
            the message names the edge or the cycle.
        """
        edge = f"edge {u!r} -> {v!r}"
        for n in (u, v):
            if not isinstance(n, str) or not n:
                raise ValueError(f"{edge}: node names must be non-empty strings")
        if u == v:
            raise ValueError(f"{edge}: self-loops are not allowed")
        gain = _pm1(gain, f"{edge}: gain")
        if param is not None:
            Fault(param, "+")  # validates the identifier
            if effect is None:
                raise ValueError(f"{edge}: parameter {param!r} needs its effect sign (+1 or -1)")
            effect = _pm1(effect, f"{edge}: effect")
        elif effect is not None:
            raise ValueError(f"{edge}: effect given without a parameter")
        if not integrating and self.graph.has_node(u) and self.graph.has_node(v):
            inst = self.instantaneous_subgraph()
            if nx.has_path(inst, v, u):
                cyc = nx.shortest_path(inst, v, u) + [v]
                raise ValueError(f"{edge}: closes the algebraic loop {' -> '.join(cyc)}")
        self.graph.add_edge(u, v, gain=gain, integrating=bool(integrating), param=param,
                            effect=effect)

    @classmethod
    def from_edges(cls, edges: Iterable[tuple], measurements: Iterable[str] = ()
                   ) -> TemporalCausalGraph:
        """Build from ``(u, v, gain, integrating, param, effect)`` tuples (trailing
        fields optional); the algebraic-loop check runs once at the end.

        >>> t = TemporalCausalGraph.from_edges([('a', 'b', 1), ('b', 'a', -1, True)], ['b'])
        >>> t.graph.number_of_edges(), t.measurements
        (2, {'b': 'b'})
        """
        t = cls()
        for e in edges:
            u, v, *rest = e
            kw = dict(zip(("gain", "integrating", "param", "effect"), rest, strict=False))
            t._add_edge_unchecked(u, v, **kw)
        t.check()
        for m in measurements:
            t.add_measurement(m)
        return t

    def _add_edge_unchecked(self, u: str, v: str, gain: int = 1, integrating: bool = False,
                            param: str | None = None, effect: int | None = None) -> None:
        self.add_edge(u, v, gain, True, param, effect)  # integrating=True skips the loop check
        self.graph[u][v]["integrating"] = bool(integrating)

    def add_parameter(self, param: str, node: str, effect: int) -> None:
        """Declare that ``param`` acts directly on ``node`` (sign ``effect`` for an increase)."""
        Fault(param, "+")
        if node not in self.graph:
            raise ValueError(f"node: unknown node {node!r} for parameter {param!r}")
        self._node_params.append(Injection(param, node, _pm1(effect, f"parameter {param}: effect")))

    def add_measurement(self, name: str, node: str | None = None) -> None:
        """Mark ``node`` (default: ``name``) as measured under ``name``."""
        node = name if node is None else node
        if node not in self.graph:
            raise ValueError(f"measurement {name!r}: unknown node {node!r}")
        self.measurements[name] = node

    # -- queries ------------------------------------------------------------------------
    @property
    def nodes(self) -> list[str]:
        return list(self.graph.nodes)

    def instantaneous_subgraph(self) -> nx.DiGraph:
        """The subgraph of instantaneous (non-integrating) edges, all nodes kept."""
        h = nx.DiGraph()
        h.add_nodes_from(self.graph.nodes)
        h.add_edges_from((u, v) for u, v, d in self.graph.edges(data=True) if not d["integrating"])
        return h

    def instantaneous_order(self) -> list[str]:
        """Topological order of the instantaneous subgraph (cached until the graph changes).

        Raises ValueError naming a cycle if there is an algebraic loop.
        """
        def build() -> list[str]:
            try:
                return list(nx.topological_sort(self.instantaneous_subgraph()))
            except nx.NetworkXUnfeasible:
                self.check()
                raise
        return self._cached("topo", build)

    def _key(self) -> int:
        """Fingerprint of everything the caches derive from: nodes, every edge with its
        attributes, the node parameters.  ``graph`` is a public networkx graph that a
        user may edit in place (add an edge, flip a gain), so the caches compare this
        fingerprint on every use instead of trusting a counter."""
        g = self.graph
        return hash((id(g), tuple(g.nodes),
                     tuple((u, v, d.get("gain"), d.get("integrating"), d.get("param"),
                            d.get("effect"), d.get("unknown", False), d.get("quick", False))
                           for u, v, d in g.edges(data=True)),
                     tuple(self._node_params), self.unresolved_params()))

    def _cached(self, name: str, build: Callable[[], Any]) -> Any:
        """``build()``, computed once per state of the graph (see :meth:`_key`)."""
        key = self._key()
        hit = self._caches.get(name)
        if hit is None or hit[0] != key:
            hit = (key, build())
            self._caches[name] = hit
        return hit[1]

    def mark_unknown_sign(self, u: str, v: str) -> None:
        """Declare the sign of the edge ``u -> v`` unknown (docs/cooling_model.md section 11,
        "Nonlinear edges": a sign that a sensitivity analysis at the nominal
        point cannot fix reliably).  Forward propagation then carries ``'.'``
        over it (never refutes) and the backward search does not cross it.

        >>> t = TemporalCausalGraph.from_edges([('a', 'b', 1, False, 'R', 1)], ['b'])
        >>> t.mark_unknown_sign('a', 'b'); t.graph.edges['a', 'b']['unknown']
        True
        """
        if not self.graph.has_edge(u, v):
            raise ValueError(f"edge {u!r} -> {v!r}: not in the graph")
        self.graph.edges[u, v]["unknown"] = True

    def mark_unresolved(self, params: Iterable[str]) -> None:
        """Declare the direction of each parameter's effect unresolved by the measurements.

        For a parameter whose change shows only as a transient the sampled and
        filtered signals cannot follow (e.g. an inertance whose ringing with a
        compliance declared fast is shorter than the median filter's reach),
        the model cannot say which way the measurements move.  Its injections
        then carry :data:`~transcend_lab.core.symbols.UNKNOWN_CODE`: forward
        propagation gives ``'.'`` wherever it acts (never refuting), and the
        backward search implicates it in both directions.

        >>> t = TemporalCausalGraph.from_edges([('e', 'f', 1, True, 'I', -1)], ['f'])
        >>> t.mark_unresolved(['I']); t.injections('I'), t.unresolved_params()
        ((('f', 2),), ('I',))
        """
        names = set(params)
        unknown = names - set(self.params())
        if unknown:
            raise ValueError(f"params: not parameters of this graph: {sorted(unknown)}")
        self.graph.graph["unresolved"] = tuple(sorted(names | set(self.unresolved_params())))

    def unresolved_params(self) -> tuple[str, ...]:
        """The parameters marked unresolved (:meth:`mark_unresolved`), sorted."""
        return tuple(self.graph.graph.get("unresolved", ()))

    def mark_quick(self, elements: Iterable[str]) -> list[tuple[str, str]]:
        """Declare storage elements *quick*: resolved by the samples, but faster than
        the '?' test can tell from a jump (their first-order response looks abrupt).

        Their integrating edges (edge attribute ``element``, set by
        :meth:`~transcend_lab.model.bondgraph.BondGraph.to_tcg`) get ``quick=True``;
        :func:`~transcend_lab.diagnosis.signatures.predict_signatures` then reports
        the sign such an edge carries at order 1 as the signature's ``quick`` response.
        Returns the marked edges.

        >>> t = TemporalCausalGraph.from_edges([('e', 'f', 1, True)], ['f'])
        >>> t.graph.edges['e', 'f']['element'] = 'I'
        >>> t.mark_quick(['I'])
        [('e', 'f')]
        """
        names = set(elements)
        marked = []
        for u, v, d in self.graph.edges(data=True):
            if d.get("integrating") and d.get("element") in names:
                d["quick"] = True
                marked.append((u, v))
        unknown = names - {d.get("element") for _, _, d in self.graph.edges(data=True)}
        if unknown:
            raise ValueError(f"elements: no integrating edge of {sorted(unknown)} in the graph")
        return marked

    def predecessor_lists(self) -> dict[str, list[tuple[str, int, bool]]]:
        """``node -> [(u, gain, integrating), ...]`` (cached until the graph changes);
        ``gain`` is :data:`~transcend_lab.core.symbols.UNKNOWN_CODE` for an edge of
        unknown sign (:meth:`mark_unknown_sign`)."""
        return self._cached("preds", lambda: {
            v: [(u, UNKNOWN_CODE if d.get("unknown") else d["gain"], d["integrating"])
                for u, d in self.graph.pred[v].items()]
            for v in self.graph})

    def quick_edges(self) -> frozenset[tuple[str, str]]:
        """The integrating edges marked quick (:meth:`mark_quick`); cached."""
        return self._cached("quick", lambda: frozenset(
            (u, v) for u, v, d in self.graph.edges(data=True) if d.get("quick")))

    def check(self) -> None:
        """Raise ValueError naming a cycle if the instantaneous subgraph has one."""
        try:
            cyc = nx.find_cycle(self.instantaneous_subgraph())
        except nx.NetworkXNoCycle:
            return
        path = [u for u, _ in cyc] + [cyc[0][0]]
        raise ValueError(f"algebraic loop {' -> '.join(path)}")

    def params(self) -> list[str]:
        """Sorted parameter names."""
        return sorted({i.param for i in self._injections()})

    def _injections(self) -> tuple[Injection, ...]:
        return tuple([Injection(d["param"], v, d["effect"], (u, v))
                      for u, v, d in self.graph.edges(data=True) if d["param"] is not None]
                     + self._node_params)

    def all_injections(self) -> list[Injection]:
        """Every place a parameter acts (edge parameters, then node parameters), the
        effect of an unresolved parameter unknown (:meth:`mark_unresolved`); cached."""
        def build() -> tuple[Injection, ...]:
            unresolved = set(self.unresolved_params())
            return tuple(Injection(i.param, i.node, UNKNOWN_CODE, i.edge)
                         if i.param in unresolved else i for i in self._injections())
        return list(self._cached("injections", build))

    def _table(self, key: str) -> dict[str, tuple[tuple[str, int], ...]]:
        def build() -> dict[str, tuple[tuple[str, int], ...]]:
            table: dict[str, list[tuple[str, int]]] = {}
            for i in self.all_injections():
                if key == "node":
                    table.setdefault(i.node, []).append((i.param, i.effect))
                else:
                    table.setdefault(i.param, []).append((i.node, i.effect))
            return {k: tuple(v) for k, v in table.items()}
        return self._cached(f"by_{key}", build)

    def node_injection_table(self) -> dict[str, tuple[tuple[str, int], ...]]:
        """``node -> ((param, effect), ...)``; cached."""
        return self._table("node")

    def injections(self, param: str) -> tuple[tuple[str, int], ...]:
        """``(node, effect)`` pairs where an increase of ``param`` acts at order 0.

        Raises ValueError for an unknown parameter.
        """
        out = self._table("param").get(param, ())
        if not out and param in self.fast_params():
            raise ValueError(
                f"fault: parameter {param!r} belongs to the storage element "
                f"{self.fast_params()[param]!r}, declared fast and removed from this model "
                f"(its transient is beyond the measurement bandwidth); build the model with "
                f"that element kept (e.g. cooling_model(fast=())) to diagnose it")
        if not out:
            raise ValueError(
                f"fault: unknown parameter {param!r}; known: {', '.join(self.params())}")
        return out

    def fast_params(self) -> dict[str, str]:
        """``{parameter: element}`` of the storage elements declared fast when the
        graph was built from a bond graph: such faults are outside the model."""
        return dict(self.graph.graph.get("fast_params", {}))

    def faults(self) -> list[Fault]:
        """Every fault: each parameter in both directions, sorted."""
        return sorted(Fault(p, d) for p in self.params() for d in (Sym.PLUS, Sym.MINUS))

    def measured_node(self, measurement: str) -> str:
        if measurement not in self.measurements:
            raise ValueError(f"measurement: unknown measurement {measurement!r}; known: "
                             f"{', '.join(self.measurements)}")
        return self.measurements[measurement]

    def copy(self) -> TemporalCausalGraph:
        t = TemporalCausalGraph()
        t.graph = self.graph.copy()
        t.measurements = dict(self.measurements)
        t._node_params = list(self._node_params)
        return t

    def with_measurements(self, names: Iterable[str]) -> TemporalCausalGraph:
        """A copy whose measurements are ``names`` (existing measurement names or nodes)."""
        t = self.copy()
        t.measurements = {}
        for n in names:
            t.add_measurement(n, self.measurements.get(n, n))
        return t

    def edge_list(self) -> list[Edge]:
        """Every edge as an :class:`Edge` ``(u, v, gain, integrating, param, effect)``, sorted."""
        return sorted(Edge(u, v, d["gain"], d["integrating"], d["param"], d["effect"])
                      for u, v, d in self.graph.edges(data=True))

    def __repr__(self) -> str:
        return (f"TemporalCausalGraph({self.graph.number_of_nodes()} nodes, "
                f"{self.graph.number_of_edges()} edges, {len(self.params())} parameters, "
                f"measurements={sorted(self.measurements)})")
