"""Fault signatures by forward propagation on the temporal causal graph.

Forward propagation (Mosterman & Biswas, LIPN-97 Sec. 5.2): the fault's
parameter change enters at order 0 at the head of each edge it labels, with
the sign ``direction * effect``.  Instantaneous edges carry a value to the
same derivative order, multiplied by the edge gain; an integrating (dt) edge
feeds order ``n`` of its head from order ``n - 1`` of its tail.  Influences
that reach one variable at one order are combined with the qualitative sum
(:func:`~transcend_lab.core.symbols.qualitative_sum`): opposite signs give ``'.'``
(ambiguous, never used to refute).  Feedback needs no special case: state
loops show up as sign changes at higher orders.

A measurement whose first effect lies above the computed order ``k`` is
*not reached within k*: its signature is all ``'0'`` with ``tail='.'``,
which is not the same as "never affected" (``tail='0'``).

Examples
--------
>>> from transcend_lab.model.tcg import TemporalCausalGraph
>>> tank = TemporalCausalGraph.from_edges([
...     ('f_in', 'p', 1, True, 'C', -1), ('p', 'f_out', 1, False, 'R', -1),
...     ('f_out', 'p', -1, True, 'C', -1)], ['p'])
>>> {str(f): str(predict_signatures(tank, f)['p']) for f in ('R+', 'C+')}
{'R+': '0+-+', 'C+': '-+-+'}
"""

from __future__ import annotations

import networkx as nx

from ..core.symbols import UNKNOWN_CODE, Fault, Signature, Sym, sign_add, sign_mul
from ..model.tcg import TemporalCausalGraph

__all__ = ["predict_signatures", "propagate", "quick_response", "jump_measurements"]



def _check_order(order: object) -> int:
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise ValueError(f"order: expected an int >= 1, got {order!r}")
    return order


def _parse_fault(tcg: TemporalCausalGraph, fault: Fault | str) -> Fault:
    f = Fault.parse(fault)
    tcg.injections(f.param)  # raises for an unknown parameter
    return f


def _topo(tcg: TemporalCausalGraph) -> list[str]:
    return tcg.instantaneous_order()


def propagate(tcg: TemporalCausalGraph, fault: Fault | str, order: int = 3,
              topo: list[str] | None = None) -> dict[str, list[int]]:
    """Qualitative values of every reached node for orders 0..order.

    Returns a dict ``node -> [v_0, ..., v_k]`` with the codes of the sign algebra
    (1, -1, 0 and :data:`~transcend_lab.core.symbols.UNKNOWN_CODE` for ``'.'``);
    nodes the fault never reaches are absent.

    See Also
    --------
    predict_signatures : the same values read at the measurements.
    transcend_lab.core.symbols.sign_add, transcend_lab.core.symbols.sign_mul

    >>> from transcend_lab.model.tcg import TemporalCausalGraph
    >>> t = TemporalCausalGraph.from_edges([('a', 'b', -1, False, 'R', 1)])
    >>> propagate(t, 'R+', order=1)
    {'b': [1, 0]}
    """
    order = _check_order(order)
    f = _parse_fault(tcg, fault)
    g = tcg.graph
    inj: dict[str, int] = {}
    for node, eff in tcg.injections(f.param):
        inj[node] = sign_add(inj.get(node, 0), sign_mul(eff, f.sign))
    reach: set[str] = set(inj)
    for n in list(inj):
        reach |= nx.descendants(g, n)
    if topo is None:
        topo = _topo(tcg)
    nodes = [v for v in topo if v in reach]
    val: dict[str, list[int]] = {v: [0] * (order + 1) for v in nodes}
    allpreds = tcg.predecessor_lists()
    preds = {v: [(val[u], gain, integ) for u, gain, integ in allpreds[v] if u in val]
             for v in nodes}
    for n in range(order + 1):
        for v in nodes:
            c = inj.get(v, 0) if n == 0 else 0
            for vu, gain, integ in preds[v]:
                if integ and n == 0:
                    continue  # a dt edge feeds order n from order n - 1 of its tail
                c = sign_add(c, sign_mul(gain, vu[n - 1] if integ else vu[n]))
                if c == UNKNOWN_CODE:
                    break
            val[v][n] = c
    return val


def quick_response(tcg: TemporalCausalGraph, values: dict[str, list[int]]) -> dict[str, int]:
    """Order-1 effect carried through quick storage elements only, at every reached node.

    ``values`` is :func:`propagate`'s output.  An integrating edge marked quick
    (:meth:`~transcend_lab.model.tcg.TemporalCausalGraph.mark_quick`) feeds its
    head's order 1 from its tail's order 0; instantaneous edges carry order 1 as
    usual; other integrating edges carry nothing.  The result is the first-order
    response that is faster than the '?' test's resolution.

    >>> from transcend_lab.model.tcg import TemporalCausalGraph
    >>> t = TemporalCausalGraph.from_edges([('R', 'e', 1, False, 'R', 1),
    ...     ('e', 'q', -1, True), ('q', 'p', 1)], ['p'])
    >>> t.graph.edges['e', 'q']['element'] = 'I'; _ = t.mark_quick(['I'])
    >>> quick_response(t, propagate(t, 'R+', order=1))['p']
    -1
    """
    quick = tcg.quick_edges()
    out: dict[str, int] = {}
    if not quick:
        return out
    allpreds = tcg.predecessor_lists()
    for v in _topo(tcg):
        if v not in values:
            continue
        c = 0
        for u, gain, integ in allpreds[v]:
            if u not in values:
                continue
            if integ:
                if (u, v) not in quick:
                    continue
                x = values[u][0]
            else:
                x = out.get(u, 0)
            c = sign_add(c, sign_mul(gain, x))
        out[v] = c
    return out


def predict_signatures(tcg: TemporalCausalGraph, fault: Fault | str, order: int = 3,
                       measurements: list[str] | None = None) -> dict[str, Signature]:
    """Predicted signature of ``fault`` at every measurement, orders 0..``order``.

    Parameters
    ----------
    tcg : TemporalCausalGraph
    fault : Fault or str
        e.g. ``'Rleak-'``.
    order : int
        Highest derivative order k (>= 1; the sodium loop of LIPN-97 used 3).
    measurements : list of str, optional
        Measurement names (default: all of ``tcg.measurements``).

    Returns
    -------
    dict
        ``{measurement: Signature}``; ``tail='.'`` marks "reached only above k".

    Raises
    ------
    ValueError
        Unknown fault parameter or measurement, bad fault string, ``order < 1``.

    See Also
    --------
    propagate : the values at every node.
    transcend_lab.diagnosis.hypotheses.generate_hypotheses : the backward direction.

    Examples
    --------
    >>> from transcend_lab.model.tcg import TemporalCausalGraph
    >>> t = TemporalCausalGraph.from_edges([('x', 'y', 1, True, 'C', -1),
    ...                                     ('y', 'z', 1, True)], ['y', 'z'])
    >>> s = predict_signatures(t, 'C+', order=1)
    >>> str(s['y']), str(s['z']), s['z'].tail
    ('-0', '0-', <Sym.ZERO: '0'>)
    >>> predict_signatures(t, 'C+', order=1, measurements=['y'])['y'].jump
    True
    """
    order = _check_order(order)
    names = list(tcg.measurements) if measurements is None else list(measurements)
    nodes = {m: tcg.measured_node(m) for m in names}
    val = propagate(tcg, fault, order)
    quick = quick_response(tcg, val)
    out = {}
    for m, node in nodes.items():
        v = val.get(node)
        if v is None:
            out[m] = Signature(tuple([Sym.ZERO] * (order + 1)), Sym.ZERO)
        else:
            tail = Sym.UNKNOWN if all(x == 0 for x in v) else Sym.ZERO
            out[m] = Signature(tuple(Sym.from_code(x) for x in v), tail,
                               Sym.from_code(quick.get(node, 0)))
    return out


def jump_measurements(model: TemporalCausalGraph) -> tuple[str, ...]:
    """Measurements at which some fault of ``model`` predicts an abrupt (order-0) change.

    The paper (Sec. V): "abrupt change detection should only be applied to
    those signals where discontinuous changes can occur in the model".  A
    measurement qualifies when the order-0 symbol of at least one fault's
    signature, or its quick response, is a deviation or ``'?'``
    (:attr:`~transcend_lab.core.symbols.Signature.apparent_jump`, forward propagation on the
    temporal causal graph, :func:`~transcend_lab.diagnosis.signatures.predict_signatures`).

    Returns
    -------
    tuple of str
        In the model's measurement order.

    Examples
    --------
    >>> import transcend_lab as tl
    >>> jump_measurements(tl.cooling_model())
    ('P1', 'P2')
    """
    if not isinstance(model, TemporalCausalGraph):
        raise TypeError(f"model: expected a TemporalCausalGraph, got {type(model).__name__}")
    meas = list(model.measurements)
    jumps: set[str] = set()
    for fault in model.faults():
        sig = predict_signatures(model, fault, order=1, measurements=meas)
        jumps.update(m for m, sg in sig.items() if sg.apparent_jump)
        if len(jumps) == len(meas):
            break
    return tuple(m for m in meas if m in jumps)
